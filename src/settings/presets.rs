//! The shipped presets and the RON form of [`OceanSettings`].
//!
//! Takes RON text (a preset of `assets/ocean/`, compiled in, or any file); produces settings,
//! and settings back as RON. Parsing does not validate; [`OceanSettings::preset`] does.

use super::OceanSettings;

/// Names of the presets shipped in `assets/ocean/<name>.ron`.
pub const PRESETS: [&str; 6] = [
    "calm",
    "moderate_breeze",
    "gale",
    "storm",
    "shallow_coast",
    "long_swell",
];

/// The RON text of every preset, compiled in (see [`OceanSettings::preset`]).
const PRESET_FILES: [(&str, &str); 6] = [
    ("calm", include_str!("../../assets/ocean/calm.ron")),
    (
        "moderate_breeze",
        include_str!("../../assets/ocean/moderate_breeze.ron"),
    ),
    ("gale", include_str!("../../assets/ocean/gale.ron")),
    ("storm", include_str!("../../assets/ocean/storm.ron")),
    (
        "shallow_coast",
        include_str!("../../assets/ocean/shallow_coast.ron"),
    ),
    (
        "long_swell",
        include_str!("../../assets/ocean/long_swell.ron"),
    ),
];

impl OceanSettings {
    /// Parses settings from RON text (as in the presets of `assets/ocean/`); fields that are
    /// not given take their defaults. The result is not validated yet.
    pub fn from_ron(text: &str) -> Result<Self, String> {
        ron::from_str(text).map_err(|e| format!("invalid ocean settings: {e}"))
    }

    /// A shipped preset by name (one of [`PRESETS`]), from `assets/ocean/<name>.ron` compiled
    /// into the crate (so it works in any game, whatever its asset folder holds), validated.
    pub fn preset(name: &str) -> Option<Self> {
        let text = PRESET_FILES
            .iter()
            .find(|(preset, _)| *preset == name)
            .map(|(_, text)| *text)?;
        let mut settings = Self::from_ron(text).ok()?;
        settings.validate();
        Some(settings)
    }

    /// The settings as pretty RON text, every field written.
    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())
            .expect("OceanSettings always serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{sea::OceanSea, settings::OceanDepth, spectrum};

    #[test]
    fn settings_round_trip_through_ron() {
        let settings = OceanSettings {
            depth: OceanDepth::Finite(12.5),
            ..Default::default()
        };
        let back = OceanSettings::from_ron(&settings.to_ron()).unwrap();
        assert_eq!(back, settings);
        // Missing fields take their defaults.
        let partial = OceanSettings::from_ron("(wind_speed: 20.0)").unwrap();
        assert_eq!(partial.wind_speed, 20.0);
        assert_eq!(partial.fft_size, 256);
        let error = OceanSettings::from_ron("(wind_sped: 20.0)").unwrap_err();
        assert!(error.starts_with("invalid ocean settings"), "{error}");
    }

    #[test]
    fn presets_in_assets_are_valid_and_distinct() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/ocean");
        let mut heights = Vec::new();
        for name in PRESETS {
            let path = dir.join(format!("{name}.ron"));
            let text = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let mut settings = OceanSettings::from_ron(&text)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let warnings = settings.validate();
            assert!(warnings.is_empty(), "{name}: {warnings:?}");
            let sea = OceanSea::new(&settings);
            assert!(
                spectrum::band_gaps(&sea.bands).is_empty(),
                "{name}: cascades leave gaps"
            );
            heights.push((name, sea.significant_wave_height));
        }
        // The compiled-in copies are these files.
        for name in PRESETS {
            let text = std::fs::read_to_string(dir.join(format!("{name}.ron"))).unwrap();
            let mut from_file = OceanSettings::from_ron(&text).unwrap();
            from_file.validate();
            assert_eq!(OceanSettings::preset(name), Some(from_file), "{name}");
        }
        assert_eq!(OceanSettings::preset("hurricane"), None);
        // Calm < moderate breeze < gale < storm.
        let h = |n: &str| heights.iter().find(|(name, _)| *name == n).unwrap().1;
        assert!(h("calm") < h("moderate_breeze"), "{heights:?}");
        assert!(h("moderate_breeze") < h("gale"), "{heights:?}");
        assert!(h("gale") < h("storm"), "{heights:?}");
    }
}
