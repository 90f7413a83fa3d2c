//! What the GPU can run: the device's limits as the ocean needs them.
//!
//! Takes the adapter's capabilities (compute shaders, storage formats, workgroup memory and
//! invocations, storage bindings and buffer sizes) and produces [`OceanDeviceLimits`]: the
//! largest FFT size whose kernel and buffers fit, or why the simulation cannot run at all. The
//! arithmetic is plain Rust ([`OceanDeviceCapabilities::max_fft_size`]), tested without a GPU;
//! the simulation plugin fills it from the render device at start-up, and
//! [`crate::sea::OceanSea`] clamps the settings to it.

use bevy::prelude::*;

use crate::{
    fft::{FFT_SIZES, MAX_FFT_SIZE, OceanFftKernel},
    foam::MAX_FOAM_SIZE,
    settings::MAX_CASCADES,
};

/// Anisotropic filtering of the simulation textures on hardware adapters (the surface shader's
/// LEADR table assumes the level an 8× anisotropic filter picks).
pub const ANISOTROPY: u16 = 8;

/// Mip levels above level 0 of the largest simulation texture.
pub const MAX_MIP_LEVELS: u32 = if MAX_FFT_SIZE > MAX_FOAM_SIZE {
    MAX_FFT_SIZE.ilog2()
} else {
    MAX_FOAM_SIZE.ilog2()
};

/// The levels one dispatch of the mips pass writes on a device that binds `storage_textures`
/// storage textures per shader stage: two per level (both textures of the cascades), every level
/// when it can.
pub fn mip_levels_per_dispatch(storage_textures: u32) -> u32 {
    (storage_textures / 2).clamp(1, MAX_MIP_LEVELS)
}

/// Storage textures a device must bind per stage: the FFT's column pass writes two, a mips
/// dispatch two per level (at least one level).
pub const STORAGE_TEXTURES_PER_STAGE: u32 = 2;
/// Storage buffers one simulation stage binds at most.
pub const STORAGE_BUFFERS_PER_STAGE: u32 = 5;

/// The largest FFT size this device can simulate (chosen at startup from its limits); larger
/// `fft_size` settings are clamped to it with a warning.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Resource)]
pub struct OceanDeviceLimits {
    /// Largest supported FFT size N.
    pub max_fft_size: u32,
    /// Anisotropic filtering of the simulation textures' samplers: [`ANISOTROPY`], or 1 on a
    /// software adapter (llvmpipe filters anisotropically sample by sample: minutes per frame
    /// for views toward the horizon).
    pub anisotropy: u16,
    /// Mip levels one dispatch of the mips pass writes, of both textures of the cascades: every
    /// level (one dispatch per chain) where the device binds two storage textures per level,
    /// fewer on a device with fewer storage textures per stage ([`mip_levels_per_dispatch`]).
    pub mip_levels_per_dispatch: u32,
}

/// What the simulation needs to know of a device, read from wgpu's adapter and limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OceanDeviceCapabilities {
    /// The device runs compute shaders.
    pub compute_shaders: bool,
    /// The simulation's texture format can be a storage texture.
    pub storage_format: bool,
    /// `max_storage_textures_per_shader_stage`.
    pub storage_textures_per_stage: u32,
    /// `max_storage_buffers_per_shader_stage`.
    pub storage_buffers_per_stage: u32,
    /// `max_compute_workgroup_storage_size`, bytes.
    pub workgroup_storage_bytes: u32,
    /// `max_compute_invocations_per_workgroup`.
    pub invocations_per_workgroup: u32,
    /// `max_storage_buffer_binding_size`, bytes.
    pub storage_binding_bytes: u64,
    /// `max_buffer_size`, bytes.
    pub buffer_bytes: u64,
    /// A software rasteriser (lavapipe).
    pub software: bool,
}

impl OceanDeviceCapabilities {
    /// Bytes of the packed FFT fields of [`MAX_CASCADES`] cascades of size `n`: four complex
    /// f32 fields per texel.
    pub fn fields_bytes(n: u32) -> u64 {
        u64::from(n) * u64::from(n) * MAX_CASCADES as u64 * 4 * 8
    }

    /// Whether the FFT kernel of size `n` (at its leanest: one field through workgroup memory
    /// at a time) and its field buffer fit this device.
    pub fn fits(&self, n: u32) -> bool {
        let fields = Self::fields_bytes(n);
        let kernel = OceanFftKernel::new(n, 4, self.workgroup_storage_bytes);
        kernel.storage_bytes() <= self.workgroup_storage_bytes
            && kernel.workgroup_size() <= self.invocations_per_workgroup
            && fields <= self.storage_binding_bytes
            && fields <= self.buffer_bytes
    }

    /// The largest FFT size the device can simulate, or why it cannot simulate at all.
    pub fn max_fft_size(&self) -> Result<u32, String> {
        if !self.compute_shaders {
            return Err("the GPU has no compute shaders".into());
        }
        if !self.storage_format {
            return Err("the simulation's texture format cannot be a storage texture".into());
        }
        if self.storage_textures_per_stage < STORAGE_TEXTURES_PER_STAGE
            || self.storage_buffers_per_stage < STORAGE_BUFFERS_PER_STAGE
        {
            return Err(format!(
                "device limits too low: storage textures per stage {} (needs \
                 {STORAGE_TEXTURES_PER_STAGE}), storage buffers per stage {} (needs \
                 {STORAGE_BUFFERS_PER_STAGE})",
                self.storage_textures_per_stage, self.storage_buffers_per_stage,
            ));
        }
        FFT_SIZES
            .iter()
            .copied()
            .filter(|&n| self.fits(n))
            .max()
            .ok_or_else(|| {
                format!(
                    "device limits too low for the smallest FFT: workgroup storage {} B, \
                     invocations {}",
                    self.workgroup_storage_bytes, self.invocations_per_workgroup
                )
            })
    }

    /// The ocean's limits on this device, or why it cannot run the simulation.
    pub fn limits(&self) -> Result<OceanDeviceLimits, String> {
        Ok(OceanDeviceLimits {
            max_fft_size: self.max_fft_size()?,
            anisotropy: if self.software { 1 } else { ANISOTROPY },
            mip_levels_per_dispatch: mip_levels_per_dispatch(self.storage_textures_per_stage),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fft::{MAX_FFT_SIZE, MIN_FFT_SIZE};

    /// WebGPU's default limits.
    fn webgpu_defaults() -> OceanDeviceCapabilities {
        OceanDeviceCapabilities {
            compute_shaders: true,
            storage_format: true,
            storage_textures_per_stage: 4,
            storage_buffers_per_stage: 8,
            workgroup_storage_bytes: 16 << 10,
            invocations_per_workgroup: 256,
            storage_binding_bytes: 128 << 20,
            buffer_bytes: 256 << 20,
            software: false,
        }
    }

    #[test]
    fn webgpu_default_limits_run_every_size() {
        let limits = webgpu_defaults().limits().unwrap();
        assert_eq!(limits.max_fft_size, MAX_FFT_SIZE);
        assert_eq!(limits.anisotropy, ANISOTROPY);
        // Four storage textures: two levels of both textures per mips dispatch.
        assert_eq!(limits.mip_levels_per_dispatch, 2);
        // 4 cascades of 1024² × 4 packed complex f32 fields: exactly 128 MiB.
        assert_eq!(OceanDeviceCapabilities::fields_bytes(1024), 128 << 20);
    }

    #[test]
    fn smaller_limits_lower_the_largest_size() {
        let small_memory = OceanDeviceCapabilities {
            workgroup_storage_bytes: 3 << 10,
            ..webgpu_defaults()
        };
        assert_eq!(small_memory.max_fft_size(), Ok(256));
        let small_buffers = OceanDeviceCapabilities {
            storage_binding_bytes: 32 << 20,
            ..webgpu_defaults()
        };
        assert_eq!(small_buffers.max_fft_size(), Ok(512));
        let software = OceanDeviceCapabilities {
            software: true,
            ..webgpu_defaults()
        };
        assert_eq!(software.limits().unwrap().anisotropy, 1);
    }

    #[test]
    fn a_device_that_cannot_simulate_says_why() {
        let cases = [
            OceanDeviceCapabilities {
                compute_shaders: false,
                ..webgpu_defaults()
            },
            OceanDeviceCapabilities {
                storage_format: false,
                ..webgpu_defaults()
            },
            OceanDeviceCapabilities {
                storage_buffers_per_stage: 4,
                ..webgpu_defaults()
            },
            OceanDeviceCapabilities {
                workgroup_storage_bytes: OceanFftKernel::new(MIN_FFT_SIZE, 1, 0).storage_bytes()
                    - 1,
                ..webgpu_defaults()
            },
        ];
        for caps in cases {
            let reason = caps.max_fft_size().unwrap_err();
            assert!(!reason.is_empty() && !reason.contains('\n'), "{reason}");
        }
    }
}
