//! The sea the settings describe: [`OceanSea`], derived once per settings change.
//!
//! Takes [`OceanSettings`] and the device's [`OceanDeviceLimits`] and produces, in one system
//! ([`derive_ocean_sea`], the first of the ocean's systems in `PostUpdate`), everything the rest
//! of the crate derives from the settings: the validated settings clamped to the device, the
//! spectrum parameters, the cascades' wavenumber bands, the significant wave height of the
//! simulated sea and of the full spectrum, the peak, the longest and shortest simulated waves,
//! the packed field count, the current's Doppler shift per cascade
//! ([`spectrum::phase::OceanDopplerSteps`]), the automatic cascade layout ([`layout`]), the foam's breaking
//! criterion ([`OceanBreaking`]) and a revision counter. The simulation's prepare systems, the
//! camera-footprint demand, the material, the surface bounds, the wave queries, the panel and
//! the bake read it; none of them validates or derives again. The derivations are private
//! functions of this module, so reading [`OceanSea`] is the only way to get them.
//!
//! Validation clamps the user's [`OceanSettings`] in place, with one `warn!` per field that was
//! out of range (without marking the settings changed again), so what a user reads back is
//! what is simulated.

mod breaking;
pub mod layout;

use std::f64::consts::TAU;

use bevy::{math::DVec2, prelude::*};

use crate::{
    OceanSystems,
    device::OceanDeviceLimits,
    settings::{
        Checker, OceanCascade, OceanCascadeLayout, OceanFields, OceanSettings, OceanWarning, ranges,
    },
    spectrum::{
        self, CascadeBand, DispersionParams, JonswapParams, ShortWaveParams, SpectrumParams,
        SpreadingParams,
        dispersion::{WATER_DENSITY, WATER_SURFACE_TENSION},
        phase::OceanDopplerSteps,
    },
};

pub use breaking::{
    MIN_DEVIATION, NO_BREAKING, OceanBreaking, RESPONSE, WHITECAP_ONSET, deviations_for,
    jacobian_deviation,
};

/// The sea of the current settings: what every stage of the ocean reads instead of deriving it
/// again from [`OceanSettings`]. A resource, replaced whenever the validated settings change;
/// its `Default` is the sea of the default settings, before the first derivation (revision 0).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct OceanSea {
    /// The settings, validated and clamped to the device's limits, with the automatic
    /// layout's tiles in `cascades` ([`OceanCascadeLayout::Auto`]).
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
    /// The measured ocean's wave height for this wind and fetch, m: Kahma & Calkoen (1992)
    /// fetch-limited, capped at Pierson–Moskowitz fully developed (deep water, no depth limit).
    pub law_wave_height: f64,
    /// Mean-square slope (both axes) of the simulated cascades' bands (continuous spectrum).
    pub simulated_slope_variance: f64,
    /// Mean-square slope of the waves shorter than the finest cascade, down to
    /// [`spectrum::SHORTEST_RENDERED_WAVELENGTH`]: what the material adds as roughness.
    pub unresolved_slope_variance: f64,
    /// Texels per side of the foam grid over the first cascade's tile
    /// ([`crate::foam::foam_grid_size`]).
    pub foam_size: u32,
    /// Packed complex fields the GPU transforms per cascade and step, 1 to 4
    /// ([`crate::settings::OceanFields`], choppiness and foam decide).
    pub packed_field_count: u32,
    /// Where foam forms: the Jacobian threshold and growth ([`OceanBreaking`]).
    pub breaking: OceanBreaking,
    /// The current's velocity (x, z), m/s, from `current_speed` and `current_direction`.
    pub current: DVec2,
    /// Each cascade's Doppler shift on the current, in whole frequency indices: what the GPU,
    /// the reference and the queries add to every wave's frequency.
    pub doppler: Vec<OceanDopplerSteps>,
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
    ) -> (Self, Vec<OceanWarning>) {
        let mut settings = settings.clone();
        let mut warnings = settings.validate();
        if let Some(limits) = limits
            && settings.fft_size > limits.max_fft_size
        {
            let mut c = Checker::new("OceanSettings");
            c.warn(
                "fft_size",
                format!(
                    "{} exceeds this device's limit; using {}",
                    settings.fft_size, limits.max_fft_size
                ),
            );
            warnings.extend(c.finish());
            settings.fft_size = limits.max_fft_size;
        }
        (Self::of_valid(settings), warnings)
    }

    /// The sea of `settings`, validated without warnings (for tools and tests).
    pub fn new(settings: &OceanSettings) -> Self {
        Self::derive(settings, None).0
    }

    /// Everything derived from settings that are already valid.
    fn of_valid(mut settings: OceanSettings) -> Self {
        let spectrum = spectrum_params(&settings);
        if settings.cascade_layout == OceanCascadeLayout::Auto {
            settings.cascades = auto_cascades(&settings, &spectrum);
        }
        let bands = cascade_bands(&settings);
        let foam_size = crate::foam::foam_grid_size(
            bands.first().map_or(0.0, |b| b.tile_length),
            settings.fft_size,
            bands.len(),
        );
        // One pass over every simulated mode: the height variance and J₁'s covariances.
        let first_tile = bands.first().map_or(0.0, |b| b.tile_length);
        let (mut discrete, mut covariances) = (0.0, [0.0; 5]);
        for band in &bands {
            let (variance, sums) = breaking::band_statistics(
                &spectrum,
                band,
                settings.fft_size,
                first_tile,
                foam_size,
            );
            discrete += variance;
            for (sum, add) in covariances.iter_mut().zip(sums) {
                *sum += add;
            }
        }
        let wind_speed = f64::from(settings.wind_speed);
        let gravity = f64::from(settings.gravity);
        let law_wave_height = spectrum::jonswap::kahma_calkoen_wave_height(
            wind_speed,
            f64::from(settings.fetch),
            gravity,
        )
        .min(spectrum::jonswap::pierson_moskowitz_wave_height(
            wind_speed, gravity,
        ));
        let simulated_slope_variance = bands
            .iter()
            .map(|band| {
                spectrum::band_slope_variance(&spectrum, band.k_min.max(band.delta_k()), band.k_max)
            })
            .sum();
        let unresolved_slope_variance = bands.last().map_or(0.0, |band| {
            spectrum::band_slope_variance(
                &spectrum,
                band.k_max,
                TAU / spectrum::SHORTEST_RENDERED_WAVELENGTH,
            )
        });
        let direction = f64::from(settings.current_direction).to_radians();
        let current =
            f64::from(settings.current_speed) * DVec2::new(direction.cos(), direction.sin());
        let period = f64::from(settings.loop_period);
        let doppler = bands
            .iter()
            .map(|band| OceanDopplerSteps::new(current.to_array(), band.delta_k(), period))
            .collect();
        Self {
            current,
            doppler,
            law_wave_height,
            simulated_slope_variance,
            unresolved_slope_variance,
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
            packed_field_count: packed_field_count(&settings),
            foam_size,
            breaking: breaking(&settings, breaking::jacobian_deviation(covariances)),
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

    /// Side of the first cascade's tile, over which the summed surface and its foam repeat, m.
    pub fn first_tile(&self) -> f64 {
        self.bands.first().map_or(0.0, |b| b.tile_length)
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

    /// The peak enhancement γ in effect: the user's
    /// ([`OceanSettings::peak_enhancement`], at least 1), or the fetch law's (Donelan et al.
    /// 1985) where the user left it at 0.
    pub fn peak_enhancement(&self) -> f64 {
        self.spectrum.jonswap.gamma
    }

    /// The Beaufort number of the wind, 0–12.
    pub fn beaufort(&self) -> u8 {
        beaufort_number(f64::from(self.settings.wind_speed))
    }

    /// The mean-square slope the material renders: the simulated bands and the unresolved
    /// waves it adds as roughness.
    pub fn rendered_slope_variance(&self) -> f64 {
        self.simulated_slope_variance + self.unresolved_slope_variance
    }

    /// Cox & Munk's (1954) mean-square slope of a clean sea in this wind, 0.003 + 5.12·10⁻³ U₁₀
    /// (measured ± 0.004).
    pub fn cox_munk_slope_variance(&self) -> f64 {
        cox_munk_slope_variance(f64::from(self.settings.wind_speed))
    }

    /// The foam's step over `dt` seconds: growth from [`Self::breaking`], the settings' decay.
    pub fn foam_step(&self, dt: f64) -> crate::foam::OceanFoamStep {
        crate::foam::OceanFoamStep::new(
            self.breaking.growth,
            f64::from(self.settings.foam.decay),
            dt,
        )
    }

    /// Monahan & O'Muircheartaigh's (1980) whitecap fraction in this wind, 3.84·10⁻⁶ U₁₀^3.41.
    pub fn monahan_whitecap_fraction(&self) -> f64 {
        monahan_whitecap_fraction(f64::from(self.settings.wind_speed))
    }
}

impl Default for OceanSea {
    fn default() -> Self {
        Self::new(&OceanSettings::default())
    }
}

/// The spectrum valid `settings` describe: [`OceanSea::spectrum`].
fn spectrum_params(settings: &OceanSettings) -> SpectrumParams {
    let gravity = f64::from(settings.gravity);
    let wind_speed = f64::from(settings.wind_speed);
    SpectrumParams::new(
        DispersionParams {
            gravity,
            depth: settings.depth.metres(),
            surface_tension_over_density: if settings.capillary_waves {
                WATER_SURFACE_TENSION / WATER_DENSITY
            } else {
                0.0
            },
        },
        JonswapParams::from_wind(
            wind_speed,
            f64::from(settings.fetch),
            gravity,
            settings.peak_enhancement(),
        ),
        SpreadingParams {
            swell: f64::from(settings.swell),
            spread_blend: f64::from(settings.spread_blend),
        },
        f64::from(settings.wind_direction).to_radians(),
        f64::from(settings.short_wave_fade),
        ShortWaveParams::from_wind(wind_speed),
    )
}

/// The cascades of the automatic layout for valid `settings` of spectrum `spectrum` (as many
/// as `settings.cascades`): [`layout`].
fn auto_cascades(settings: &OceanSettings, spectrum: &SpectrumParams) -> Vec<OceanCascade> {
    let first = layout::first_tile(
        spectrum::peak_wavelength(spectrum),
        f64::from(ranges::TILE_LENGTH.max),
    );
    layout::tile_lengths(
        first,
        settings.cascades.len(),
        settings.fft_size,
        f64::from(settings.samples_per_wavelength),
    )
    .into_iter()
    .map(|tile| OceanCascade {
        tile_length: tile as f32,
    })
    .collect()
}

/// The breaking criterion of valid `settings` ([`OceanSea::breaking`]) for J₁'s deviation
/// `deviation` on the foam grid: the threshold the law or the fixed setting asks for.
fn breaking(settings: &OceanSettings, deviation: f64) -> OceanBreaking {
    let foam = &settings.foam;
    breaking::criterion(
        f64::from(settings.wind_speed),
        deviation,
        f64::from(foam.whitecaps),
        f64::from(foam.growth),
        foam.fixed_threshold.then_some(f64::from(foam.threshold)),
    )
}

/// The wavenumber band of every cascade of valid `settings`, longest tile first:
/// [`OceanSea::bands`].
fn cascade_bands(settings: &OceanSettings) -> Vec<CascadeBand> {
    let lengths: Vec<f64> = settings
        .cascades
        .iter()
        .map(|c| f64::from(c.tile_length))
        .collect();
    spectrum::cascade_bands(
        &lengths,
        settings.fft_size,
        f64::from(settings.samples_per_wavelength),
    )
}

/// Packed complex fields the GPU transforms per cascade and step, 1 to 4 (see
/// [`OceanFields`]): h + iλ∂D_x/∂z, the slopes, the displacement, its derivatives:
/// [`OceanSea::packed_field_count`].
fn packed_field_count(settings: &OceanSettings) -> u32 {
    let requested = match settings.fields {
        OceanFields::Height => 1,
        OceanFields::Slopes => 2,
        OceanFields::Displacement => 3,
        OceanFields::All => 4,
    };
    if settings.choppiness == 0.0 {
        // No displacement: fields 2 and 3 are zero.
        requested.min(2)
    } else if settings.foam.enabled {
        // Foam grows where the Jacobian falls: it needs fields 0 and 3.
        4
    } else {
        requested
    }
}

/// Cox & Munk's (1954) mean-square slope of a clean sea, both axes: 0.003 + 5.12·10⁻³ U₁₀
/// (U₁₀ in m/s; they measured U₁₂.₅, within 2 % of U₁₀).
pub fn cox_munk_slope_variance(wind_speed: f64) -> f64 {
    0.003 + 5.12e-3 * wind_speed.max(0.0)
}

/// Monahan & O'Muircheartaigh's (1980) whitecap fraction (0–1): 3.84·10⁻⁶ U₁₀^3.41, at most 1.
pub fn monahan_whitecap_fraction(wind_speed: f64) -> f64 {
    (3.84e-6 * wind_speed.max(0.0).powf(3.41)).min(1.0)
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
    fn moderate_sea_has_a_plausible_wave_height() {
        // 10 m/s over 100 km: a fetch-limited sea of about 1.4 m significant height
        // (fully developed it would be ~2.1 m).
        let hs = OceanSea::new(&OceanSettings::default()).significant_wave_height;
        assert!((1.0..2.2).contains(&hs), "H_s = {hs}");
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
            packed_field_count(&s)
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
    fn the_peak_enhancement_in_effect() {
        // 0: the fetch law's γ, between Pierson–Moskowitz's 1 and a young sea's 5.6.
        let gamma = OceanSea::default().peak_enhancement();
        assert!((1.0..=5.6).contains(&gamma), "{gamma}");
        let chosen = OceanSea::new(&OceanSettings {
            peak_enhancement: 7.0,
            ..default()
        });
        assert_eq!(chosen.peak_enhancement(), 7.0);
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
            mip_levels_per_dispatch: 10,
        };
        let (sea, warnings) = OceanSea::derive(&settings, Some(&limits));
        let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
        assert_eq!(fields, ["wind_speed", "fft_size"]);
        assert!(
            warnings[1]
                .to_string()
                .starts_with("OceanSettings.fft_size: ")
        );
        assert_eq!(sea.fft_size(), 256);
        assert_eq!(sea.settings.wind_speed, OceanSettings::default().wind_speed);
    }

    #[test]
    fn the_defaults_and_every_preset_follow_the_measured_ocean() {
        let presets = crate::settings::PRESETS
            .iter()
            .map(|name| (*name, OceanSettings::preset(name).expect("a preset")));
        for (name, settings) in
            std::iter::once(("default", OceanSettings::default())).chain(presets)
        {
            let sea = OceanSea::new(&settings);
            if sea.spectrum.dispersion.depth.is_finite() {
                // Depth-limited (the breaker limit is tested in `spectrum`).
                continue;
            }
            let chi = spectrum::jonswap::dimensionless_fetch(
                f64::from(settings.wind_speed),
                f64::from(settings.fetch),
                f64::from(settings.gravity),
            );
            // ±10 % of Kahma–Calkoen fetch-limited, ±5 % of Pierson–Moskowitz fully developed;
            // the smooth cap joins them (within 10 % everywhere).
            let tolerance = if chi > 1e5 { 0.05 } else { 0.10 };
            let ratio = sea.continuous_wave_height / sea.law_wave_height;
            assert!(
                (ratio - 1.0).abs() < tolerance,
                "{name}: H_s {:.2} m, the law {:.2} m (χ {chi:.0})",
                sea.continuous_wave_height,
                sea.law_wave_height
            );
            // The cascades simulate the spectrum's energy.
            assert!(
                sea.significant_wave_height / sea.continuous_wave_height > 0.85,
                "{name}: the cascades hold {:.2} of {:.2} m",
                sea.significant_wave_height,
                sea.continuous_wave_height
            );
            // Cox–Munk's slopes within 15 % (their fit covers 3–14 m/s).
            if (3.0..=14.0).contains(&settings.wind_speed) {
                let ratio = sea.rendered_slope_variance() / sea.cox_munk_slope_variance();
                assert!(
                    (ratio - 1.0).abs() < 0.15,
                    "{name}: mss ×{ratio:.2} of Cox–Munk"
                );
            }
        }
    }

    /// The sea states of BENCHMARKS.md: the default cascades (three 256² tiles) at winds from
    /// 3 to 26 m/s, fetch-limited (100 km) and fully developed, against Kahma–Calkoen /
    /// Pierson–Moskowitz and Cox–Munk. Printed as Markdown (`--nocapture`); the tolerances are
    /// those of the spectrum's own tests (10 % on H_s, 15 % on the slopes within Cox–Munk's
    /// measured range, 3–14 m/s).
    #[test]
    fn the_sea_states_against_the_published_laws() {
        println!(
            "| U₁₀ (m/s) | fetch | Beaufort | H_s simulated | H_s continuous | law (KC/PM) \
             | ratio | mss simulated + unresolved | Cox–Munk | ratio |"
        );
        println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
        for fetch in [1e5, 1e7] {
            for wind in [3.0, 5.0, 7.0, 10.0, 14.0, 15.0, 20.0, 26.0] {
                let sea = OceanSea::new(&OceanSettings {
                    wind_speed: wind,
                    fetch,
                    ..default()
                });
                let height = sea.continuous_wave_height / sea.law_wave_height;
                let slope = sea.rendered_slope_variance() / sea.cox_munk_slope_variance();
                println!(
                    "| {wind} | {} | {} | {:.2} m | {:.2} m | {:.2} m | {height:.3} | {:.4} + \
                     {:.4} = {:.4} | {:.4} | {slope:.3} |",
                    if fetch < 1e6 {
                        "100 km"
                    } else {
                        "fully developed"
                    },
                    sea.beaufort(),
                    sea.significant_wave_height,
                    sea.continuous_wave_height,
                    sea.law_wave_height,
                    sea.simulated_slope_variance,
                    sea.unresolved_slope_variance,
                    sea.rendered_slope_variance(),
                    sea.cox_munk_slope_variance(),
                );
                assert!(
                    (height - 1.0).abs() < 0.10,
                    "U {wind}, F {fetch}: H_s ×{height}"
                );
                if (3.0..=14.0).contains(&wind) {
                    assert!(
                        (slope - 1.0).abs() < 0.15,
                        "U {wind}, F {fetch}: mss ×{slope}"
                    );
                }
                // The cascades simulate most of the energy.
                assert!(sea.significant_wave_height > 0.8 * sea.continuous_wave_height);
            }
        }
    }

    #[test]
    fn the_laws_at_the_published_points() {
        // Monahan: 1.0 %, 3.9 %, 10.5 %, 26 % at 10, 15, 20, 26 m/s.
        for (wind, w) in [(10.0, 0.0099), (15.0, 0.0394), (20.0, 0.105), (26.0, 0.257)] {
            assert!(
                (monahan_whitecap_fraction(wind) / w - 1.0).abs() < 0.02,
                "{wind}"
            );
        }
        assert!((cox_munk_slope_variance(10.0) - 0.0542).abs() < 1e-9);
        let sea = OceanSea::default();
        // 10 m/s over 100 km: Kahma–Calkoen's 1.84 m.
        assert!(
            (sea.law_wave_height - 1.84).abs() < 0.01,
            "{}",
            sea.law_wave_height
        );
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
