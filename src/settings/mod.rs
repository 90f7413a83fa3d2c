//! User settings of the simulation: [`OceanSettings`] and its parts.
//!
//! Takes what a user, a panel or a preset file sets; produces the settings every stage starts
//! from, each field with a unit, a range and a default. The files of this module:
//!
//! - `mod.rs`: the types ([`OceanSettings`], [`OceanCascade`], [`OceanFoamSettings`], …) and
//!   their defaults;
//! - [`ranges`]: the table of every numeric setting's range, default, unit and slider, one list
//!   per settings type ([`OceanSettings::RANGES`] and those of the other owners);
//! - [`validation`]: [`OceanSettings::validate`], which clamps an impossible value into its range
//!   (NaN becomes the default) with one [`OceanWarning`] naming the field, and the checker every
//!   other settings type validates with: nothing a user can type panics or puts NaN on screen;
//! - `presets.rs`: the shipped presets ([`PRESETS`], [`OceanSettings::preset`]) and RON
//!   ([`OceanSettings::from_ron`], [`OceanSettings::to_ron`]).
//!
//! What the settings describe (the spectrum, the cascades' bands, the fields to transform) is
//! derived once per change by [`crate::sea::OceanSea`], and only there.

use bevy::prelude::*;
use serde::{Deserialize, Serialize};

mod presets;
pub mod ranges;
pub mod validation;

pub use presets::PRESETS;
pub use ranges::{OceanRange, OceanScale};
pub(crate) use validation::Checker;
pub use validation::OceanWarning;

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

/// Foam from breaking waves: where the Jacobian J₁ of the physical surface falls below a
/// threshold, foam grows there and decays everywhere at a rate per second (the same at any
/// frame rate). By default the threshold follows the sea state so that the share of the sea in
/// whitecaps is Monahan & O'Muircheartaigh's (1980) (docs/physics.md, *Foam*;
/// [`crate::sea::OceanBreaking`]).
#[derive(Clone, Copy, Debug, PartialEq, Reflect, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OceanFoamSettings {
    /// Compute foam at all. Default true. Off clears the foam texture once and then skips the
    /// foam update and the foam texture with its mips (its Jacobian channel keeps the value of
    /// that last step); with [`OceanFields`] below `All` the Jacobian's transform is skipped too.
    pub enabled: bool,
    /// Share of the sea in whitecaps, as a multiple of Monahan & O'Muircheartaigh's (1980)
    /// fraction 3.84·10⁻⁶ U₁₀^3.41 for the wind, in [0, 4]. Default 1 (the measured sea; none
    /// below U₁₀ = 3.7 m/s, the onset of whitecapping). Not used with `fixed_threshold`.
    pub whitecaps: f32,
    /// Use `threshold` as the Jacobian threshold instead of the one derived from the sea state
    /// and `whitecaps`. Default false.
    pub fixed_threshold: bool,
    /// With `fixed_threshold`: the Jacobian of the physical surface (all cascades summed, at
    /// λ = 1 whatever `choppiness`: `foam::breaking_jacobian`) below which foam forms,
    /// dimensionless, in [-1, 2] (1 is a flat sea, 0 a fold; 2 foams everywhere, −1 nowhere).
    /// Default 0.78.
    pub threshold: f32,
    /// Growth rate, foam coverage per second per standard deviation of J₁ below the
    /// threshold, in [0, 100]. Default 1.6 (the whitecaps' calibration holds at the default
    /// growth and decay).
    pub growth: f32,
    /// Decay rate ζ, 1/s, in [0, 100]: foam is multiplied by e^{−ζ Δt} each step. Default 0.1
    /// (whitecaps fade in about 10 s).
    pub decay: f32,
}

impl Default for OceanFoamSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            whitecaps: ranges::FOAM_WHITECAPS.default,
            fixed_threshold: false,
            threshold: ranges::FOAM_THRESHOLD.default,
            growth: ranges::FOAM_GROWTH.default,
            decay: ranges::FOAM_DECAY.default,
        }
    }
}

/// How the cascades' tiles are chosen ([`OceanSettings::cascades`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect, Serialize, Deserialize)]
pub enum OceanCascadeLayout {
    /// Derived from the sea once per settings change: the first tile holds three peak
    /// wavelengths (at least 500 m), the finest is 12.5 m where the cascades reach it, and no
    /// two tiles have a ratio near a fraction of small whole numbers, so their repetition is
    /// hidden (docs/physics.md, *Cascades*).
    #[default]
    Auto,
    /// The tiles of [`OceanSettings::cascades`] as given.
    Explicit,
}

/// The GPU FFT algorithm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect, Serialize, Deserialize)]
pub enum OceanFftAlgorithm {
    /// Radix-2 Stockham in workgroup memory, one dispatch per axis, evolution fused into the
    /// first pass (the default, and the fast one).
    #[default]
    Stockham,
    /// The multi-pass radix-2 FFT with a butterfly table, one dispatch per stage per axis (the
    /// textbook GPU FFT of ocean simulations), kept as the benchmark baseline.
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
    /// Speed of a uniform current (a tidal stream, a river's outflow), m/s, in [0, 5]. Default
    /// 0. The whole wave field rides on it: every wave's frequency gains the Doppler shift k⃗·U⃗
    /// (ω = ω₀(k) + k⃗·U⃗), so waves travel c₀ + U cos θ. The wind sea is the one that grows on
    /// the moving water: `wind_speed` is the wind relative to it.
    pub current_speed: f32,
    /// Direction the current flows toward, degrees, measured from +X toward +Z; any value
    /// (wrapped to [-180, 180)). Default 0.
    pub current_direction: f32,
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
    /// (fewer shows the texel grid as lines in the foam).
    pub samples_per_wavelength: f32,
    /// The cascades, 1 to 4, longest tile first. With [`OceanCascadeLayout::Auto`] (the
    /// default) only their number counts (the quality level sets it): the tiles are derived from
    /// the sea ([`crate::sea::OceanSea::bands`]). With [`OceanCascadeLayout::Explicit`] every
    /// tile is used, rounded to the first tile divided by a whole number, so the summed surface
    /// repeats exactly over the first tile (foam follows the folding of that sum). Default
    /// three, 500 m, 83.3 m, 12.5 m.
    pub cascades: Vec<OceanCascade>,
    /// How the cascades' tiles are chosen. Default [`OceanCascadeLayout::Auto`].
    pub cascade_layout: OceanCascadeLayout,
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
            current_speed: ranges::CURRENT_SPEED.default,
            current_direction: ranges::CURRENT_DIRECTION.default,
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
            cascade_layout: OceanCascadeLayout::Auto,
            fft_algorithm: OceanFftAlgorithm::Stockham,
            fields: OceanFields::All,
            cascades_per_frame: 0,
            skip_unresolved_cascades: true,
            foam: OceanFoamSettings::default(),
        }
    }
}

impl OceanSettings {
    /// Every range of the settings, in the order of the README's table ([`ranges::SETTINGS`]).
    pub const RANGES: &[OceanRange] = &ranges::SETTINGS;

    /// The peak enhancement γ the user chose, or `None` for the fetch law's
    /// (`peak_enhancement` = 0): the field read with its special value. The γ in effect, the
    /// fetch law's where this is `None`, is [`crate::sea::OceanSea::peak_enhancement`].
    pub fn peak_enhancement(&self) -> Option<f64> {
        (self.peak_enhancement != 0.0).then_some(f64::from(self.peak_enhancement))
    }
}
