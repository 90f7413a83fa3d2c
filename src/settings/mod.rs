//! User settings of the simulation: [`OceanSettings`] and its parts, with validation.
//!
//! Takes what a user or a preset file sets and produces a valid sea: every field has a unit, a
//! range and a default; [`OceanSettings::validate`] clamps an impossible value into its range
//! (NaN becomes the default) and reports one warning naming the field. Nothing a user can type
//! panics or puts NaN on screen.

use bevy::{prelude::*, reflect::GetPath};
use serde::{Deserialize, Serialize};

pub mod ranges;

pub use ranges::{OceanRange, OceanScale};

use crate::fft::{FFT_SIZES, MAX_FFT_SIZE, MIN_FFT_SIZE};
use crate::spectrum::{
    self, CascadeBand, DispersionParams, JonswapParams, ShortWaveParams, SpectrumParams,
    SpreadingParams,
    dispersion::{WATER_DENSITY, WATER_SURFACE_TENSION},
    jonswap::{dimensionless_fetch, fetch_peak},
};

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

/// The loop period is at least this many peak periods (see `OceanSettings::loop_period`).
pub const MIN_LOOPS_PER_PEAK: f64 = 32.0;

/// Most cascades an ocean can have.
pub const MAX_CASCADES: usize = 4;

/// The default FFT size N.
pub const DEFAULT_FFT_SIZE: u32 = 256;

/// Tile lengths of the default cascades, m, longest first.
pub const DEFAULT_TILE_LENGTHS: [f32; 3] = [500.0, 500.0 / 6.0, 500.0 / 40.0];

/// The default cascades ([`DEFAULT_TILE_LENGTHS`]).
pub fn default_cascades() -> Vec<OceanCascade> {
    DEFAULT_TILE_LENGTHS
        .map(|tile_length| OceanCascade { tile_length })
        .to_vec()
}

/// Water depth.
#[derive(Clone, Copy, Debug, PartialEq, Reflect, Serialize, Deserialize)]
pub enum OceanDepth {
    /// Deep water: waves do not feel the bottom.
    Deep,
    /// A flat bottom at this depth, m, in [0.1, 10 000].
    Finite(f32),
}

impl OceanDepth {
    /// Depth in metres, `f64::INFINITY` for deep water.
    pub fn metres(self) -> f64 {
        match self {
            OceanDepth::Deep => f64::INFINITY,
            OceanDepth::Finite(depth) => f64::from(depth),
        }
    }
}

/// One cascade: a square tile of waves repeated over the ocean, simulating its own band of
/// wavelengths.
#[derive(Clone, Copy, Debug, PartialEq, Reflect, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OceanCascade {
    /// Side of the tile, m, in [1, 100 000]. Default 250 (a new cascade; the default settings
    /// have [`DEFAULT_TILE_LENGTHS`]). Cascades are ordered from the longest tile down.
    /// The cascade simulates wavelengths from the previous cascade's shortest down to
    /// `samples_per_wavelength · tile_length / fft_size`.
    pub tile_length: f32,
}

impl Default for OceanCascade {
    fn default() -> Self {
        Self {
            tile_length: ranges::TILE_LENGTH.default,
        }
    }
}

/// Foam from breaking waves: where the Jacobian J of the choppy displacement falls below the
/// threshold the surface folds over, foam grows there and decays everywhere at a rate per second
/// (the same at any frame rate).
#[derive(Clone, Copy, Debug, PartialEq, Reflect, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OceanFoamSettings {
    /// Compute foam at all. Default true. Off clears the foam texture once and then skips the
    /// foam update and the foam texture with its mips (its Jacobian channel keeps the value of
    /// that last step); with [`OceanFields`] below `All` the Jacobian's transform is skipped too.
    pub enabled: bool,
    /// Jacobian of the physical surface (all cascades summed, at λ = 1 whatever `choppiness`:
    /// `foam::breaking_jacobian`) below which foam forms, dimensionless, in [-1, 2]. Default 0.78 (1 is a flat sea, 0 a fold; calibrated with
    /// `growth` and `decay` to Monahan & O'Muircheartaigh's whitecap fraction, README).
    pub threshold: f32,
    /// Growth rate, foam coverage per second per unit of `threshold − J`, in [0, 1000].
    /// Default 16.
    pub growth: f32,
    /// Decay rate ζ, 1/s, in [0, 100]: foam is multiplied by e^{−ζ Δt} each step. Default 0.1
    /// (whitecaps fade in about 10 s).
    pub decay: f32,
}

impl Default for OceanFoamSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            threshold: ranges::FOAM_THRESHOLD.default,
            growth: ranges::FOAM_GROWTH.default,
            decay: ranges::FOAM_DECAY.default,
        }
    }
}

/// The GPU FFT algorithm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect, Serialize, Deserialize)]
pub enum OceanFftAlgorithm {
    /// Radix-2 Stockham in workgroup memory, one dispatch per axis, evolution fused into the
    /// first pass (the default, and the fast one).
    #[default]
    Stockham,
    /// The multi-pass radix-2 FFT with a butterfly table, one dispatch per stage per axis: the
    /// design's own implementation, kept as the benchmark baseline.
    Radix2Baseline,
}

/// The outputs an app samples: the simulation computes no more than these (and what foam needs).
///
/// `OceanMaterial` samples [`All`](Self::All), the default; an app that only reads heights
/// (buoyancy, a height-map material of its own) chooses less and saves FFTs. Outputs not
/// computed are zero in [`crate::sim::OceanImages`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect, Serialize, Deserialize)]
pub enum OceanFields {
    /// The height h (`displacement.g`): one packed FFT per cascade.
    Height,
    /// The height and the slopes ∂h/∂x, ∂h/∂z (`derivatives.rg`), for normals of a height
    /// field: two.
    Slopes,
    /// Height, slopes, the choppy horizontal displacement λD (`displacement.rb`) and
    /// λ∂D_x/∂z (`displacement.a`): three.
    Displacement,
    /// Everything, with the displacement derivatives λ∂D_x/∂x, λ∂D_z/∂z (`derivatives.ba`):
    /// the exact normal of the choppy surface and its Jacobian: four. The default.
    #[default]
    All,
}

/// Every parameter of the wave simulation. Insert it as a resource before or after adding
/// `OceanPlugin`; change it at any time: what depends on a change is rebuilt, nothing else.
#[derive(Resource, Clone, Debug, PartialEq, Reflect, Serialize, Deserialize)]
#[reflect(Resource, Default)]
#[serde(default, deny_unknown_fields)]
pub struct OceanSettings {
    /// Gravitational acceleration g, m/s², in [0.1, 100]. Default 9.81.
    pub gravity: f32,
    /// Water depth. Default deep water.
    pub depth: OceanDepth,
    /// Wind speed U₁₀ at 10 m above the sea, m/s, in [0, 60]. Default 10 (a fresh breeze).
    pub wind_speed: f32,
    /// Direction the wind blows toward, degrees, measured from +X toward +Z; any value (wrapped
    /// to [-180, 180)). Default 0.
    pub wind_direction: f32,
    /// Fetch F, the distance over which the wind has blown, m, in [10, 10 000 000]. Default
    /// 100 000. The sea grows with gF/U₁₀² as Kahma & Calkoen (1992) measured and is fully
    /// developed (Pierson–Moskowitz) beyond about 4·10⁴.
    pub fetch: f32,
    /// JONSWAP peak enhancement γ, in [1, 10], or 0 for the fetch law's (Donelan et al. 1985:
    /// about 5 for young seas, 3.4 at gF/U₁₀² = 10³, 1 fully developed). Default 0. The energy
    /// is the fetch law's for any γ (a larger γ narrows the peak, it adds no energy).
    pub peak_enhancement: f32,
    /// Horvath's swell ξ, in [0, 1]: narrows the spread of long waves. Default 0.
    pub swell: f32,
    /// Spread blend, in [0, 1]: 0 spreads waves in every direction, 1 follows Donelan–Banner's
    /// wind-aligned spread. Default 1.
    pub spread_blend: f32,
    /// Short-wave fade length l, m, in [0, 10]: waves are scaled by e^{−k²l²}, an artistic
    /// control (it removes the short waves Cox & Munk's slopes need). Default 0.
    pub short_wave_fade: f32,
    /// Include surface tension (capillary waves, σ = 0.074 N/m) in the dispersion. Default true.
    pub capillary_waves: bool,
    /// Choppiness λ of the horizontal displacement, in [0, 3]; 0 gives pure height waves and
    /// skips the displacement transforms (and so the foam). It changes the look, not how much
    /// foam forms: foam follows the surface at λ = 1. Default 1.
    pub choppiness: f32,
    /// Random seed of the wave phases. Default 1.
    pub seed: u32,
    /// Simulated seconds per real second, in [-10, 10]; 0 freezes the sea. Default 1.
    pub time_scale: f32,
    /// Loop period T, s, in [60, 1 000 000] and at least 32 peak periods of the sea (raised with a
    /// warning otherwise): the ocean repeats exactly after T. Wave frequencies are rounded to
    /// multiples of 2π/T (error ≤ π/(T ω), 0.5 % for a 10 s wave at the default). Default 1000.
    pub loop_period: f32,
    /// Texels per side of every cascade (FFT size N): 64, 128, 256, 512 or 1024. Default 256.
    pub fft_size: u32,
    /// Texels per wavelength of the shortest wave each cascade simulates, in [2, 16]. Default 4
    /// (fewer shows grid lines in foam, design-notes §2).
    pub samples_per_wavelength: f32,
    /// The cascades, 1 to 4, longest tile first. Default 500 m, 83.3 m, 12.5 m. Every tile is
    /// rounded to the first tile divided by a whole number, so the summed surface repeats
    /// exactly over the first tile (foam follows the folding of that sum).
    pub cascades: Vec<OceanCascade>,
    /// The GPU FFT algorithm. Default [`OceanFftAlgorithm::Stockham`].
    pub fft_algorithm: OceanFftAlgorithm,
    /// The outputs the app samples. Default [`OceanFields::All`] (what `OceanMaterial` needs).
    /// Foam needs the Jacobian, so with foam on and choppiness > 0 everything is computed;
    /// with choppiness 0 the displacement is zero and never computed.
    pub fields: OceanFields,
    /// Cascades updated per frame, in [0, 4]: 0 updates every cascade every frame (the
    /// default); k updates the k cascades that have waited longest (round-robin). An updated
    /// cascade shows the exact sea of the current time, the others that of their last update.
    pub cascades_per_frame: u32,
    /// Skip a cascade whose longest waves are shorter than two pixels at the nearest water any
    /// camera sees (they are only seen as the mip average): it keeps its last state. Default
    /// true. The first cascade is never skipped.
    pub skip_unresolved_cascades: bool,
    /// Foam.
    pub foam: OceanFoamSettings,
}

impl Default for OceanSettings {
    fn default() -> Self {
        Self {
            gravity: ranges::GRAVITY.default,
            depth: OceanDepth::Deep,
            wind_speed: ranges::WIND_SPEED.default,
            wind_direction: ranges::WIND_DIRECTION.default,
            fetch: ranges::FETCH.default,
            peak_enhancement: ranges::PEAK_ENHANCEMENT.default,
            swell: ranges::SWELL.default,
            spread_blend: ranges::SPREAD_BLEND.default,
            short_wave_fade: ranges::SHORT_WAVE_FADE.default,
            capillary_waves: true,
            choppiness: ranges::CHOPPINESS.default,
            seed: 1,
            time_scale: ranges::TIME_SCALE.default,
            loop_period: ranges::LOOP_PERIOD.default,
            fft_size: DEFAULT_FFT_SIZE,
            samples_per_wavelength: ranges::SAMPLES_PER_WAVELENGTH.default,
            cascades: default_cascades(),
            fft_algorithm: OceanFftAlgorithm::Stockham,
            fields: OceanFields::All,
            cascades_per_frame: 0,
            skip_unresolved_cascades: true,
            foam: OceanFoamSettings::default(),
        }
    }
}

/// A setting that was out of range and was clamped (or reset), naming the field.
#[derive(Clone, Debug, PartialEq)]
pub struct OceanSettingsWarning {
    /// Path of the field, e.g. `wind_speed` or `cascades[2].tile_length`.
    pub field: String,
    /// What was wrong and what was done.
    pub message: String,
}

impl std::fmt::Display for OceanSettingsWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "OceanSettings.{}: {}", self.field, self.message)
    }
}

/// Collects one warning per clamped field: the validation of the settings, the material and the
/// surface.
#[derive(Default)]
pub(crate) struct Checker(pub(crate) Vec<OceanSettingsWarning>);

impl Checker {
    pub(crate) fn warn(&mut self, field: impl Into<String>, message: String) {
        self.0.push(OceanSettingsWarning {
            field: field.into(),
            message,
        });
    }

    /// Clamps `value` into `range` (NaN: its default), warning under the range's field name
    /// when it changes.
    pub(crate) fn clamp(&mut self, range: &OceanRange, value: &mut f32) {
        self.clamp_named(range.field, range, value);
    }

    /// [`Self::clamp`] under another field name (e.g. `cascades[2].tile_length`).
    pub(crate) fn clamp_named(&mut self, field: &str, range: &OceanRange, value: &mut f32) {
        if value.is_nan() {
            self.warn(
                field,
                format!("NaN is not a value; using the default {}", range.default),
            );
            *value = range.default;
        } else if !range.contains(*value) {
            let clamped = range.clamp(*value);
            self.warn(
                field,
                format!(
                    "{value} is outside [{}, {}]; clamped to {clamped}",
                    range.min, range.max
                ),
            );
            *value = clamped;
        }
    }
}

impl OceanSettings {
    /// Clamps every field into its range (the table of [`ranges`]) and returns one warning per
    /// field that was changed. Valid settings are left untouched and return no warning.
    pub fn validate(&mut self) -> Vec<OceanSettingsWarning> {
        let mut c = Checker::default();
        // The table's order, which is the README's.
        for range in &ranges::SETTINGS {
            if ranges::SCALAR_SETTINGS.contains(range) {
                if range == &ranges::SAMPLES_PER_WAVELENGTH {
                    self.validate_fft_size(&mut c);
                }
                // Every path of the table is an f32 field (tested below).
                if let Ok(value) = self.path_mut::<f32>(range.field) {
                    c.clamp(range, value);
                }
            } else if range == &ranges::DEPTH {
                if let OceanDepth::Finite(depth) = &mut self.depth {
                    c.clamp(&ranges::DEPTH, depth);
                }
            } else if range == &ranges::WIND_DIRECTION {
                self.validate_wind_direction(&mut c);
            }
        }
        if self.cascades.is_empty() {
            c.warn(
                "cascades",
                "an ocean needs at least one cascade; using the default three".into(),
            );
            self.cascades = default_cascades();
        } else if self.cascades.len() > MAX_CASCADES {
            c.warn(
                "cascades",
                format!(
                    "{} cascades, at most {MAX_CASCADES}; dropping the shortest",
                    self.cascades.len()
                ),
            );
        }
        for (i, cascade) in self.cascades.iter_mut().enumerate() {
            c.clamp_named(
                &format!("cascades[{i}].tile_length"),
                &ranges::TILE_LENGTH,
                &mut cascade.tile_length,
            );
        }
        let sorted = self
            .cascades
            .windows(2)
            .all(|pair| pair[0].tile_length > pair[1].tile_length);
        if !sorted {
            c.warn(
                "cascades",
                "tile lengths must decrease strictly; sorted longest first, duplicates removed"
                    .into(),
            );
            self.cascades
                .sort_by(|a, b| b.tile_length.total_cmp(&a.tile_length));
            self.cascades
                .dedup_by(|a, b| a.tile_length == b.tile_length);
        }
        self.cascades.truncate(MAX_CASCADES);
        self.make_tiles_commensurate();
        if self.cascades_per_frame > MAX_CASCADES as u32 {
            c.warn(
                "cascades_per_frame",
                format!(
                    "{} is outside [0, {MAX_CASCADES}]; using 0 (every cascade every frame)",
                    self.cascades_per_frame
                ),
            );
            self.cascades_per_frame = 0;
        }
        // The loop period must resolve the sea's frequencies: quantised to 2π/T, the peak is off
        // by at most T_p / (2T); at least MIN_LOOPS_PER_PEAK peak periods keep that under 1.6 %
        // (a too-short loop freezes the longest waves at frequency 0).
        let chi = dimensionless_fetch(
            f64::from(self.wind_speed),
            f64::from(self.fetch),
            f64::from(self.gravity),
        );
        let peak = if self.wind_speed > 0.0 {
            fetch_peak(chi) * f64::from(self.gravity) / f64::from(self.wind_speed)
        } else {
            f64::INFINITY
        };
        if peak.is_finite() {
            let needed = (MIN_LOOPS_PER_PEAK * std::f64::consts::TAU / peak)
                .min(f64::from(ranges::LOOP_PERIOD.max)) as f32;
            if self.loop_period < needed {
                c.warn(
                    "loop_period",
                    format!(
                        "{} s is too short for this sea (peak period {:.1} s); using {needed:.0} s",
                        self.loop_period,
                        std::f64::consts::TAU / peak
                    ),
                );
                self.loop_period = needed.ceil();
            }
        }
        c.0
    }

    /// Rounds every tile after the first to the first tile over a whole number (at least one
    /// more than the tile before's), so all cascades repeat over the first tile. Not a warning:
    /// like wrapping an angle, it keeps the sea the user described.
    fn make_tiles_commensurate(&mut self) {
        let Some(first) = self.cascades.first().map(|c| c.tile_length) else {
            return;
        };
        let mut divisor = 1.0_f32;
        for cascade in self.cascades.iter_mut().skip(1) {
            divisor = (first / cascade.tile_length).round().max(divisor + 1.0);
            cascade.tile_length = first / divisor;
        }
        // A tile below the range's minimum would have been clamped: the divisors stay ≤ first.
        self.cascades
            .retain(|c| c.tile_length >= ranges::TILE_LENGTH.min);
    }

    /// Wraps the wind direction into [−180, 180) (no warning: wrapping is not clamping);
    /// warns and resets a non-finite one.
    fn validate_wind_direction(&mut self, c: &mut Checker) {
        let range = &ranges::WIND_DIRECTION;
        if !self.wind_direction.is_finite() {
            c.warn(
                range.field,
                format!("{} is not an angle; using 0", self.wind_direction),
            );
            self.wind_direction = range.default;
        } else if !(range.min..range.max).contains(&self.wind_direction) {
            self.wind_direction = (self.wind_direction + 180.0).rem_euclid(360.0) - 180.0;
        }
    }

    /// Rounds an FFT size that is not one of [`FFT_SIZES`] up to the next one.
    fn validate_fft_size(&mut self, c: &mut Checker) {
        if !FFT_SIZES.contains(&self.fft_size) {
            let clamped = self
                .fft_size
                .clamp(MIN_FFT_SIZE, MAX_FFT_SIZE)
                .checked_next_power_of_two()
                .unwrap_or(MAX_FFT_SIZE)
                .min(MAX_FFT_SIZE);
            c.warn(
                "fft_size",
                format!(
                    "{} is not one of {FFT_SIZES:?}; using {clamped}",
                    self.fft_size
                ),
            );
            self.fft_size = clamped;
        }
    }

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

    /// The spectrum these settings describe (assumes validated settings). Derived once per
    /// settings change by [`crate::sea::OceanSea`]: read it there.
    pub(crate) fn spectrum_params(&self) -> SpectrumParams {
        let gravity = f64::from(self.gravity);
        let wind_speed = f64::from(self.wind_speed);
        SpectrumParams::new(
            DispersionParams {
                gravity,
                depth: self.depth.metres(),
                surface_tension_over_density: if self.capillary_waves {
                    WATER_SURFACE_TENSION / WATER_DENSITY
                } else {
                    0.0
                },
            },
            JonswapParams::from_wind(
                wind_speed,
                f64::from(self.fetch),
                gravity,
                self.peak_enhancement(),
            ),
            SpreadingParams {
                swell: f64::from(self.swell),
                spread_blend: f64::from(self.spread_blend),
            },
            f64::from(self.wind_direction).to_radians(),
            f64::from(self.short_wave_fade),
            ShortWaveParams::from_wind(wind_speed),
        )
    }

    /// The peak enhancement γ the user chose, or `None` for the fetch law's
    /// (`peak_enhancement` = 0).
    pub fn peak_enhancement(&self) -> Option<f64> {
        (self.peak_enhancement != 0.0).then_some(f64::from(self.peak_enhancement))
    }

    /// The wavenumber band of every cascade (assumes validated settings). Derived once per
    /// settings change by [`crate::sea::OceanSea`]: read it there.
    pub(crate) fn cascade_bands(&self) -> Vec<CascadeBand> {
        let lengths: Vec<f64> = self
            .cascades
            .iter()
            .map(|c| f64::from(c.tile_length))
            .collect();
        spectrum::cascade_bands(
            &lengths,
            self.fft_size,
            f64::from(self.samples_per_wavelength),
        )
    }

    /// Packed complex fields the GPU transforms per cascade and step, 1 to 4 (see
    /// [`OceanFields`]): h + iλ∂D_x/∂z, the slopes, the displacement, its derivatives. Read it
    /// from [`crate::sea::OceanSea::packed_field_count`].
    pub(crate) fn packed_field_count(&self) -> u32 {
        let requested = match self.fields {
            OceanFields::Height => 1,
            OceanFields::Slopes => 2,
            OceanFields::Displacement => 3,
            OceanFields::All => 4,
        };
        if self.choppiness == 0.0 {
            // No displacement: fields 2 and 3 are zero.
            requested.min(2)
        } else if self.foam.enabled {
            // Foam grows where the Jacobian falls: it needs fields 0 and 3.
            4
        } else {
            requested
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sea::{OceanSea, beaufort_number};

    #[test]
    fn every_scalar_range_names_an_f32_field_with_its_default() {
        let mut settings = OceanSettings::default();
        for range in &ranges::SCALAR_SETTINGS {
            let value = settings
                .path_mut::<f32>(range.field)
                .unwrap_or_else(|e| panic!("{}: {e}", range.field));
            assert_eq!(*value, range.default, "{}", range.field);
            assert!(
                !range.section.is_empty(),
                "{} has no panel section",
                range.field
            );
            // Out of range: clamped, with one warning naming the field.
            *value = range.max + 1.0;
            let warnings = settings.clone().validate();
            assert!(
                warnings.iter().any(|w| w.field == range.field),
                "{}: {warnings:?}",
                range.field
            );
            *settings.path_mut::<f32>(range.field).unwrap() = range.default;
        }
    }

    #[test]
    fn defaults_are_valid() {
        let mut settings = OceanSettings::default();
        assert!(settings.validate().is_empty());
        assert_eq!(settings, OceanSettings::default());
        assert!(spectrum::band_gaps(&settings.cascade_bands()).is_empty());
    }

    #[test]
    fn packed_fields_follow_the_field_set_chop_and_foam() {
        let with = |fields, choppiness, foam| {
            let mut s = OceanSettings {
                choppiness,
                fields,
                ..default()
            };
            s.foam.enabled = foam;
            s.packed_field_count()
        };
        use OceanFields::*;
        assert_eq!(with(Height, 1.0, false), 1);
        assert_eq!(with(Slopes, 1.0, false), 2);
        assert_eq!(with(Displacement, 1.0, false), 3);
        assert_eq!(with(All, 1.0, false), 4);
        // Foam needs the Jacobian.
        assert_eq!(with(Height, 1.0, true), 4);
        // No chop: no displacement, and J = 1 needs no transform.
        assert_eq!(with(All, 0.0, true), 2);
        assert_eq!(with(Height, 0.0, true), 1);
    }

    #[test]
    fn cascades_per_frame_beyond_the_cascade_limit_warns_once() {
        let mut s = OceanSettings {
            cascades_per_frame: 9,
            ..default()
        };
        let warnings = s.validate();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert_eq!(warnings[0].field, "cascades_per_frame");
        assert_eq!(s.cascades_per_frame, 0);
    }

    #[test]
    fn impossible_values_are_clamped_with_one_warning_each() {
        let mut s = OceanSettings {
            gravity: -3.0,
            depth: OceanDepth::Finite(0.0),
            wind_speed: f32::NAN,
            wind_direction: 540.0,
            fetch: 0.0,
            peak_enhancement: 0.5,
            choppiness: 7.0,
            fft_size: 300,
            cascades: vec![
                OceanCascade { tile_length: 10.0 },
                OceanCascade { tile_length: 100.0 },
            ],
            ..Default::default()
        };
        let warnings = s.validate();
        let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
        assert_eq!(
            fields,
            [
                "gravity",
                "depth",
                "wind_speed",
                "fetch",
                "peak_enhancement",
                "choppiness",
                "fft_size",
                "cascades",
                // g = 0.1 m/s² makes the peak period 46 s: the loop is raised to 32 of them.
                "loop_period"
            ]
        );
        assert_eq!(s.gravity, 0.1);
        assert_eq!(s.depth, OceanDepth::Finite(0.1));
        assert_eq!(s.wind_speed, 10.0);
        assert_eq!(s.wind_direction, -180.0);
        assert_eq!(s.fft_size, 512);
        assert_eq!(s.cascades[0].tile_length, 100.0);
        // Validating again changes nothing and warns about nothing.
        let again = s.clone();
        assert!(s.validate().is_empty());
        assert_eq!(s, again);
        assert!(
            warnings[0]
                .to_string()
                .starts_with("OceanSettings.gravity: ")
        );
    }

    #[test]
    fn sea_state_read_outs() {
        assert_eq!(beaufort_number(0.0), 0);
        assert_eq!(beaufort_number(10.0), 5);
        assert_eq!(beaufort_number(20.0), 8);
        assert_eq!(beaufort_number(60.0), 12);
        let state = OceanSea::new(&OceanSettings::default());
        assert_eq!(state.beaufort(), 5);
        // The cascades simulate most of the spectrum's energy.
        let ratio = state.significant_wave_height / state.continuous_wave_height;
        assert!((0.9..=1.01).contains(&ratio), "{state:?}");
        // Deep water: λ_p = g T_p² / 2π (capillarity is negligible at the peak).
        let deep = 9.81 * state.peak_period * state.peak_period / std::f64::consts::TAU;
        assert!(
            (state.peak_wavelength - deep).abs() / deep < 1e-3,
            "{state:?}"
        );
        let calm = OceanSea::new(&OceanSettings {
            wind_speed: 0.0,
            ..Default::default()
        });
        assert_eq!(calm.significant_wave_height, 0.0);
        assert_eq!(calm.peak_period, 0.0);
    }

    #[test]
    fn loop_period_resolves_the_peak() {
        let mut s = OceanSettings {
            wind_speed: 60.0,
            loop_period: 100.0,
            ..Default::default()
        };
        let warnings = s.validate();
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert_eq!(warnings[0].field, "loop_period");
        let peak_period = std::f64::consts::TAU / s.spectrum_params().jonswap.peak_omega;
        assert!(f64::from(s.loop_period) >= MIN_LOOPS_PER_PEAK * peak_period);
        assert!(s.validate().is_empty());
    }

    #[test]
    fn cascade_count_is_bounded() {
        let mut s = OceanSettings {
            cascades: Vec::new(),
            ..Default::default()
        };
        s.validate();
        assert_eq!(s.cascades.len(), 3);
        s.cascades = (0..6)
            .map(|i| OceanCascade {
                tile_length: 1000.0 / (i + 1) as f32,
            })
            .collect();
        assert_eq!(s.validate().len(), 1);
        assert_eq!(s.cascades.len(), MAX_CASCADES);
    }

    #[test]
    fn every_validated_setting_gives_a_finite_sea() {
        let extremes = [f32::NAN, f32::INFINITY, -f32::INFINITY, -1e30, 0.0, 1e30];
        for &v in &extremes {
            let mut s = OceanSettings {
                gravity: v,
                depth: OceanDepth::Finite(v),
                wind_speed: v,
                fetch: v,
                peak_enhancement: v,
                swell: v,
                spread_blend: v,
                short_wave_fade: v,
                choppiness: v,
                cascades: vec![OceanCascade { tile_length: v }],
                fft_size: 64,
                ..Default::default()
            };
            s.validate();
            let hs = OceanSea::new(&s).significant_wave_height;
            assert!(hs.is_finite() && hs >= 0.0, "value {v}: H_s = {hs}");
        }
    }

    #[test]
    fn moderate_sea_has_a_plausible_wave_height() {
        // 10 m/s over 100 km: a fetch-limited sea of about 1.4 m significant height
        // (fully developed it would be ~2.1 m).
        let hs = OceanSea::new(&OceanSettings::default()).significant_wave_height;
        assert!((1.0..2.2).contains(&hs), "H_s = {hs}");
    }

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
            assert!(
                spectrum::band_gaps(&settings.cascade_bands()).is_empty(),
                "{name}: cascades leave gaps"
            );
            heights.push((name, OceanSea::new(&settings).significant_wave_height));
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
