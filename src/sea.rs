//! The sea the settings describe: [`OceanSea`], derived once per settings change.
//!
//! Takes [`OceanSettings`] and the device's [`OceanDeviceLimits`] and produces, in one system
//! ([`derive_ocean_sea`], the first of the ocean's systems in `PostUpdate`), everything the rest
//! of the crate derives from the settings: the validated settings clamped to the device, the
//! spectrum parameters, the cascades' wavenumber bands, the significant wave height of the
//! simulated sea and of the full spectrum, the peak, the longest and shortest simulated waves,
//! the packed field count and a revision counter. The simulation's prepare systems, the
//! camera-footprint demand, the material, the surface bounds, the wave queries, the panel and
//! the bake read it; none of them validates or derives again.
//!
//! Validation clamps the user's [`OceanSettings`] in place, with one `warn!` per field that was
//! out of range (without marking the settings changed again), so what a user reads back is
//! what is simulated.

use std::f64::consts::TAU;

use bevy::prelude::*;

use crate::{
    OceanSystems,
    device::OceanDeviceLimits,
    settings::{OceanSettings, OceanSettingsWarning},
    spectrum::{self, CascadeBand, DispersionParams, SpectrumParams},
};

/// The sea of the current settings: what every stage of the ocean reads instead of deriving it
/// again from [`OceanSettings`]. A resource, replaced whenever the validated settings change;
/// its `Default` is the sea of the default settings, before the first derivation (revision 0).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct OceanSea {
    /// The settings, validated and clamped to the device's limits.
    pub settings: OceanSettings,
    /// The spectrum they describe.
    pub spectrum: SpectrumParams,
    /// Each cascade's wavenumber band, longest tile first.
    pub bands: Vec<CascadeBand>,
    /// Significant wave height 4√m₀ of the simulated sea (the discrete, band-limited spectrum
    /// of the cascades), m.
    pub significant_wave_height: f64,
    /// Significant wave height of the continuous spectrum over all wavelengths, m (what the sea
    /// would have with every wave simulated).
    pub continuous_wave_height: f64,
    /// Peak period 2π/ω_p of the wind sea, s (0 in a calm).
    pub peak_period: f64,
    /// Wavelength of the peak, m (0 in a calm).
    pub peak_wavelength: f64,
    /// Longest wave each cascade simulates, 2π/k_min, m (infinite for the first cascade, which
    /// reaches down to its tile's fundamental).
    pub longest_wavelengths: Vec<f64>,
    /// Shortest wave of the finest cascade, 2π/k_max, m.
    pub shortest_wavelength: f64,
    /// Packed complex fields the GPU transforms per cascade and step, 1 to 4
    /// ([`crate::settings::OceanFields`], choppiness and foam decide).
    pub packed_field_count: u32,
    /// Incremented on every change; 0 before the first derivation.
    pub revision: u64,
}

/// What the frequency-index table ([`spectrum::phase::frequency_index_table`]) is computed
/// from: the table is rebuilt exactly when one of these changes.
#[derive(Clone, Debug, PartialEq)]
pub struct OceanFrequencyInputs {
    /// The dispersion relation.
    pub dispersion: DispersionParams,
    /// Every cascade's band.
    pub bands: Vec<CascadeBand>,
    /// FFT size N.
    pub fft_size: u32,
    /// Loop period T, s.
    pub loop_period: f64,
}

impl OceanSea {
    /// The sea of `settings`, validated (the warnings are returned) and clamped to `limits`.
    pub fn derive(
        settings: &OceanSettings,
        limits: Option<&OceanDeviceLimits>,
    ) -> (Self, Vec<OceanSettingsWarning>) {
        let mut settings = settings.clone();
        let mut warnings = settings.validate();
        if let Some(limits) = limits
            && settings.fft_size > limits.max_fft_size
        {
            warnings.push(OceanSettingsWarning {
                field: "fft_size".into(),
                message: format!(
                    "{} exceeds this device's limit; using {}",
                    settings.fft_size, limits.max_fft_size
                ),
            });
            settings.fft_size = limits.max_fft_size;
        }
        (Self::of_valid(settings), warnings)
    }

    /// The sea of `settings`, validated without warnings (for tools and tests).
    pub fn new(settings: &OceanSettings) -> Self {
        Self::derive(settings, None).0
    }

    /// Everything derived from settings that are already valid.
    fn of_valid(settings: OceanSettings) -> Self {
        let spectrum = settings.spectrum_params();
        let bands = settings.cascade_bands();
        let discrete: f64 = bands
            .iter()
            .map(|band| spectrum::discrete_variance(&spectrum, band, settings.fft_size))
            .sum();
        Self {
            significant_wave_height: spectrum::significant_wave_height(discrete),
            continuous_wave_height: spectrum::significant_wave_height(spectrum::total_variance(
                &spectrum,
            )),
            peak_period: spectrum::peak_period(&spectrum),
            peak_wavelength: spectrum::peak_wavelength(&spectrum),
            longest_wavelengths: bands
                .iter()
                .map(|band| {
                    if band.k_min > 0.0 {
                        TAU / band.k_min
                    } else {
                        f64::INFINITY
                    }
                })
                .collect(),
            shortest_wavelength: bands.last().map_or(0.0, |band| TAU / band.k_max),
            packed_field_count: settings.packed_field_count(),
            spectrum,
            bands,
            settings,
            revision: 0,
        }
    }

    /// FFT size N of every cascade.
    pub fn fft_size(&self) -> u32 {
        self.settings.fft_size
    }

    /// Number of cascades.
    pub fn cascade_count(&self) -> u32 {
        self.bands.len() as u32
    }

    /// Loop period T, s.
    pub fn loop_period(&self) -> f64 {
        f64::from(self.settings.loop_period)
    }

    /// The inputs of the frequency-index table.
    pub fn frequency_inputs(&self) -> OceanFrequencyInputs {
        OceanFrequencyInputs {
            dispersion: self.spectrum.dispersion,
            bands: self.bands.clone(),
            fft_size: self.fft_size(),
            loop_period: self.loop_period(),
        }
    }

    /// The Beaufort number of the wind, 0–12.
    pub fn beaufort(&self) -> u8 {
        beaufort_number(f64::from(self.settings.wind_speed))
    }
}

impl Default for OceanSea {
    fn default() -> Self {
        Self::new(&OceanSettings::default())
    }
}

/// Beaufort number of a wind speed U₁₀ (m/s): `round((U / 0.836 m/s)^(2/3))`, 0–12.
pub fn beaufort_number(wind_speed: f64) -> u8 {
    (wind_speed.max(0.0) / 0.836)
        .powf(2.0 / 3.0)
        .round()
        .min(12.0) as u8
}

/// Validates [`OceanSettings`] and derives [`OceanSea`] from them, when the settings or the
/// device's limits change: the clamped values are written back without marking the settings
/// changed again, one `warn!` per clamped field, and the sea's revision rises only when the
/// validated settings differ (or on the first derivation).
pub fn derive_ocean_sea(
    mut settings: ResMut<OceanSettings>,
    limits: Option<Res<OceanDeviceLimits>>,
    mut sea: ResMut<OceanSea>,
) {
    let limits_changed = limits.as_ref().is_some_and(Res::is_changed);
    if sea.revision != 0 && !settings.is_changed() && !limits_changed {
        return;
    }
    let (derived, warnings) = OceanSea::derive(&settings, limits.as_deref());
    for warning in warnings {
        warn!("{warning}");
    }
    if derived.settings != *settings {
        *settings.bypass_change_detection() = derived.settings.clone();
    }
    if sea.revision == 0 || sea.settings != derived.settings {
        let revision = sea.revision + 1;
        *sea = OceanSea {
            revision,
            ..derived
        };
    }
}

/// Derives [`OceanSea`] from [`OceanSettings`] (inserted with defaults if absent) first thing in
/// `PostUpdate` ([`OceanSystems::Derive`]). Added by [`crate::OceanPlugin`].
pub struct OceanSeaPlugin;

impl Plugin for OceanSeaPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<OceanSettings>()
            .init_resource::<OceanSea>()
            .register_type::<OceanSettings>()
            .configure_sets(
                PostUpdate,
                (OceanSystems::Derive, OceanSystems::Simulate).chain(),
            )
            .add_systems(PostUpdate, derive_ocean_sea.in_set(OceanSystems::Derive));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::OceanCascade;

    #[test]
    fn the_sea_of_the_defaults() {
        let sea = OceanSea::default();
        assert_eq!(sea.bands.len(), 3);
        assert_eq!(sea.longest_wavelengths[0], f64::INFINITY);
        for (band, longest) in sea.bands.iter().zip(&sea.longest_wavelengths).skip(1) {
            assert!((longest * band.k_min - TAU).abs() < 1e-9);
        }
        assert!(sea.shortest_wavelength > 0.0 && sea.shortest_wavelength < 1.0);
        assert_eq!(sea.packed_field_count, 4);
        // The cascades simulate most of the spectrum's energy.
        let ratio = sea.significant_wave_height / sea.continuous_wave_height;
        assert!((0.9..=1.01).contains(&ratio), "{ratio}");
        assert_eq!(sea.beaufort(), 5);
    }

    #[test]
    fn derivation_validates_and_clamps_to_the_device() {
        let settings = OceanSettings {
            fft_size: 1024,
            wind_speed: f32::NAN,
            ..default()
        };
        let limits = OceanDeviceLimits {
            max_fft_size: 256,
            anisotropy: 1,
        };
        let (sea, warnings) = OceanSea::derive(&settings, Some(&limits));
        let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
        assert_eq!(fields, ["wind_speed", "fft_size"]);
        assert_eq!(sea.fft_size(), 256);
        assert_eq!(sea.settings.wind_speed, OceanSettings::default().wind_speed);
    }

    #[test]
    fn the_system_derives_once_per_change_and_writes_the_clamped_settings_back() {
        let mut app = App::new();
        app.insert_resource(OceanSettings {
            wind_speed: 99.0,
            ..default()
        })
        .init_resource::<OceanSea>()
        .add_systems(Update, derive_ocean_sea);
        app.update();
        let first = app.world().resource::<OceanSea>().clone();
        assert_eq!(first.revision, 1);
        assert_eq!(app.world().resource::<OceanSettings>().wind_speed, 60.0);
        // Nothing changed: no new revision.
        app.update();
        assert_eq!(app.world().resource::<OceanSea>().revision, 1);
        // A change that validates to the same settings keeps the revision too.
        app.world_mut().resource_mut::<OceanSettings>().wind_speed = 70.0;
        app.update();
        assert_eq!(app.world().resource::<OceanSea>().revision, 1);
        app.world_mut().resource_mut::<OceanSettings>().cascades =
            vec![OceanCascade { tile_length: 100.0 }];
        app.update();
        let sea = app.world().resource::<OceanSea>();
        assert_eq!(sea.revision, 2);
        assert_eq!(sea.bands.len(), 1);
    }
}
