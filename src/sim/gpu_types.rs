//! The simulation's uniforms as the shaders see them (`types.wgsl`, `mips.wgsl`,
//! `fft_radix2.wgsl`): declarations only, and the spectrum parameters derived from the
//! [`OceanSea`]. The per-step [`GpuOceanFrame`] is filled by the step plan (`plan.rs`), the only
//! place that decides what a step does.

use bevy::{prelude::*, render::render_resource::ShaderType};

use crate::{
    foam::foam_lod,
    sea::OceanSea,
    settings::MAX_CASCADES,
    spectrum::{
        capillary::{CAPILLARY_PHASE_SPEED, CAPILLARY_WAVENUMBER, SHORT_WAVE_ONSET},
        dispersion::TANH_SATURATION,
        jonswap::JONSWAP_BETA,
        phase::{TICKS_PER_PERIOD, frequency_table_len},
        spreading::MIN_BETA,
    },
};

/// Edge of the 2D workgroups of the per-texel passes (initial spectrum, assembly, foam).
pub const TEXEL_WORKGROUP_SIZE: u32 = 8;

/// One cascade as the shaders see it (`OceanCascade` in `types.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuOceanCascade {
    /// Tile side, m.
    pub tile_length: f32,
    /// Wavenumber spacing 2π/L, rad/m.
    pub delta_k: f32,
    /// Band start as a squared integer radius n² + m² (inclusive), from
    /// [`crate::spectrum::CascadeBand::r2_bounds`].
    pub r2_min: u32,
    /// Band end as a squared integer radius (exclusive).
    pub r2_max: u32,
}

/// Everything the initial spectrum depends on (`OceanSpectrumParams` in `types.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuOceanSpectrumParams {
    /// Cascades; entries past `cascade_count` are zero.
    pub cascades: [GpuOceanCascade; MAX_CASCADES],
    /// m/s².
    pub gravity: f32,
    /// m; negative for deep water.
    pub depth: f32,
    /// σ/ρ, m³/s².
    pub surface_tension_over_density: f32,
    /// JONSWAP α.
    pub alpha: f32,
    /// JONSWAP ω_p, rad/s; 0 for a calm.
    pub peak_omega: f32,
    /// JONSWAP γ.
    pub gamma: f32,
    /// Horvath's ξ.
    pub swell: f32,
    /// Spread blend.
    pub spread_blend: f32,
    /// rad.
    pub wind_direction: f32,
    /// m.
    pub short_wave_fade: f32,
    /// κk_p, where the JONSWAP tail fades, rad/m (0 for a calm).
    pub tail_wavenumber: f32,
    /// k_p, rad/m (0 for a calm).
    pub peak_wavenumber: f32,
    /// c_p = ω_p/k_p, m/s (0 for a calm).
    pub peak_phase_speed: f32,
    /// Elfouhaily's α_m.
    pub short_alpha: f32,
    /// The wind's friction velocity u*, m/s.
    pub friction_velocity: f32,
    /// Seed of the wave phases.
    pub seed: u32,
    /// Number of cascades.
    pub cascade_count: u32,
    /// Entries per cascade of the frequency-index table.
    pub frequency_table_len: u32,
    /// [`crate::spectrum::dispersion::TANH_SATURATION`].
    pub tanh_saturation: f32,
    /// [`crate::spectrum::jonswap::JONSWAP_BETA`].
    pub jonswap_beta: f32,
    /// [`crate::spectrum::spreading::MIN_BETA`].
    pub min_spreading_beta: f32,
    /// 2π / [`crate::spectrum::phase::TICKS_PER_PERIOD`]: radians per phase tick.
    pub turn_to_radians: f32,
    /// [`crate::spectrum::capillary::CAPILLARY_WAVENUMBER`].
    pub capillary_wavenumber: f32,
    /// [`crate::spectrum::capillary::CAPILLARY_PHASE_SPEED`].
    pub capillary_phase_speed: f32,
    /// [`crate::spectrum::capillary::SHORT_WAVE_ONSET`].
    pub short_wave_onset: f32,
    /// Texels per side of the foam grid ([`OceanSea::foam_size`]).
    pub foam_size: u32,
    /// Per cascade, the mip level whose texel is a foam texel's ([`crate::foam::foam_lod`]).
    pub foam_lods: Vec4,
}

impl GpuOceanSpectrumParams {
    /// The shader view of the sea.
    pub fn from_sea(sea: &OceanSea) -> Self {
        let p = &sea.spectrum;
        let mut cascades = [GpuOceanCascade::default(); MAX_CASCADES];
        for (gpu, band) in cascades.iter_mut().zip(&sea.bands) {
            let (r2_min, r2_max) = band.r2_bounds();
            *gpu = GpuOceanCascade {
                tile_length: band.tile_length as f32,
                delta_k: band.delta_k() as f32,
                r2_min,
                r2_max,
            };
        }
        Self {
            cascades,
            gravity: p.dispersion.gravity as f32,
            depth: if p.dispersion.depth.is_finite() {
                p.dispersion.depth as f32
            } else {
                -1.0
            },
            surface_tension_over_density: p.dispersion.surface_tension_over_density as f32,
            alpha: p.jonswap.alpha as f32,
            peak_omega: if p.jonswap.peak_omega.is_finite() {
                p.jonswap.peak_omega as f32
            } else {
                0.0
            },
            gamma: p.jonswap.gamma as f32,
            swell: p.spreading.swell as f32,
            spread_blend: p.spreading.spread_blend as f32,
            wind_direction: p.wind_direction as f32,
            short_wave_fade: p.short_wave_fade as f32,
            tail_wavenumber: finite_or_zero(p.tail_wavenumber()),
            peak_wavenumber: finite_or_zero(p.peak_wavenumber),
            peak_phase_speed: finite_or_zero(p.peak_phase_speed()),
            short_alpha: p.short.alpha as f32,
            friction_velocity: p.short.friction_velocity as f32,
            seed: sea.settings.seed,
            cascade_count: sea.cascade_count(),
            frequency_table_len: Self::frequency_table_len(sea),
            tanh_saturation: TANH_SATURATION as f32,
            jonswap_beta: JONSWAP_BETA as f32,
            min_spreading_beta: MIN_BETA as f32,
            turn_to_radians: (std::f64::consts::TAU / TICKS_PER_PERIOD) as f32,
            capillary_wavenumber: CAPILLARY_WAVENUMBER as f32,
            capillary_phase_speed: CAPILLARY_PHASE_SPEED as f32,
            short_wave_onset: SHORT_WAVE_ONSET as f32,
            foam_size: sea.foam_size,
            foam_lods: Vec4::from_array(std::array::from_fn(|c| {
                sea.bands.get(c).map_or(0.0, |band| {
                    foam_lod(
                        sea.first_tile(),
                        sea.foam_size,
                        band.tile_length,
                        sea.fft_size(),
                    ) as f32
                })
            })),
        }
    }

    /// Entries per cascade of the frequency-index table: the longest cascade's table.
    pub fn frequency_table_len(sea: &OceanSea) -> u32 {
        sea.bands
            .iter()
            .map(|band| frequency_table_len(band, sea.fft_size()))
            .max()
            .unwrap_or(1)
    }
}

/// `value` as f32, 0 where it is not finite (a calm's infinite peak wavenumber).
fn finite_or_zero(value: f64) -> f32 {
    if value.is_finite() { value as f32 } else { 0.0 }
}

/// Per-step values (`OceanFrame` in `types.wgsl`), filled from the step plan
/// (`OceanStepPlan::frame` in `plan.rs`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuOceanFrame {
    /// ⌊frac(t/T)·2³²⌋.
    pub ticks: u32,
    /// λ.
    pub choppiness: f32,
    /// Jacobian below which foam grows.
    pub foam_threshold: f32,
    /// 1 when foam is simulated.
    pub foam_enabled: u32,
    /// Packed complex fields the FFT computes, 1 to 4 ([`OceanSea::packed_field_count`]).
    pub field_count: u32,
    /// Cascades updated this step (the first entries of `cascade_list`); the dispatches cover
    /// only these.
    pub update_count: u32,
    /// 1 when the foam texture and its mips are written this step: while foam is on, and once
    /// more after it is turned off, to clear it.
    pub write_foam: u32,
    /// The cascades updated this step, ascending.
    pub cascade_list: UVec4,
    /// e^{−ζΔt} over the foam's step ([`crate::foam::OceanFoamStep`]).
    pub foam_retain: f32,
    /// (G/ζ)(1 − e^{−ζΔt}) over the foam's step.
    pub foam_gain: f32,
    /// Per cascade, the current's Doppler steps
    /// ([`crate::spectrum::phase::OceanDopplerSteps::packed`]): whole indices per unit of n
    /// and m, then the fractions.
    pub doppler: [IVec4; MAX_CASCADES],
}

/// One dispatch of the mips pass (`MipGroup` in `mips.wgsl`; [`super::mips::OceanMipGroup`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuMipGroup {
    /// Levels written, 1 to the device's
    /// [`crate::device::OceanDeviceLimits::mip_levels_per_dispatch`].
    pub levels: u32,
    /// Texels per side of the source level (the one below the first written).
    pub size: u32,
    /// 1 for a single-layer texture (the foam): layer 0 only; 0 for the cascades' layers.
    pub single_layer: u32,
    /// Textures of the dispatch: 2 (displacement and derivatives, workgroup z = 2 × slot +
    /// texture) or 1 (the foam).
    pub textures: u32,
    /// The continuation slot of texture 0 of layer 0 (`mips.rs`): 0 for the cascades,
    /// [`super::mips::FOAM_TAIL_SLOT`] for the foam.
    pub tail_slot: u32,
}

/// One stage of the baseline radix-2 FFT (`RadixStage` in `fft_radix2.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuRadixStage {
    /// Stage, 0..log₂N.
    pub stage: u32,
    /// 0: along x, 1: along z.
    pub axis: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spectrum_params_follow_the_sea() {
        let sea = OceanSea::default();
        let params = GpuOceanSpectrumParams::from_sea(&sea);
        assert_eq!(params.foam_size, 256);
        assert_eq!(params.foam_lods.x, 0.0);
        // The automatic layout: 500 m, 500/9 m, 500/40 m.
        assert!((params.foam_lods.y - 9f32.log2()).abs() < 1e-6);
        assert!((params.foam_lods.z - 40f32.log2()).abs() < 1e-5);
        assert_eq!(params.cascade_count, 3);
        assert_eq!(params.depth, -1.0);
        assert_eq!(params.cascades[3], GpuOceanCascade::default());
        let (r2_min, r2_max) = sea.bands[1].r2_bounds();
        assert_eq!(
            (params.cascades[1].r2_min, params.cascades[1].r2_max),
            (r2_min, r2_max)
        );
    }
}
