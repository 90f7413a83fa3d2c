//! The binding map: one binding index per resource of the simulation, the same in every pass.
//!
//! [`OceanBinding`] gives each buffer and texture the passes bind a fixed index in bind group 0;
//! the indices reach WGSL as shader defs (`BINDING_<NAME>`, [`OceanBinding::shader_defs`]) and
//! `bindings.wgsl` declares every resource once at its index. A pass's layout lists the subset
//! it uses ([`super::pipelines`]); its shader imports the same declarations, so binding 1 is the
//! frame uniform in every pass that has one.

use bevy::{
    render::render_resource::{
        BindGroupLayoutDescriptor, BindGroupLayoutEntry, BindGroupLayoutEntryBuilder, ShaderStages,
        StorageTextureAccess, TextureFormat, TextureSampleType,
        binding_types::{
            storage_buffer_read_only_sized, storage_buffer_sized, texture_2d_array,
            texture_storage_2d_array, uniform_buffer,
        },
    },
    shader::ShaderDefVal,
};

use super::{
    gpu_types::{GpuMipGroup, GpuOceanFrame, GpuOceanSpectrumParams, GpuRadixStage},
    mips::MAX_MIP_LEVELS,
};

/// A resource the simulation binds, by its index in bind group 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum OceanBinding {
    /// `OceanSpectrumParams` uniform.
    Params = 0,
    /// `OceanFrame` uniform.
    Frame = 1,
    /// h₀(k⃗), conj(h₀(−k⃗)) per bin.
    H0 = 2,
    /// Frequency index per squared radius.
    FrequencyIndex = 3,
    /// FFT twiddles.
    Twiddles = 4,
    /// The packed complex fields.
    Fields = 5,
    /// Foam coverage per texel.
    FoamState = 6,
    /// Mip 0 of the displacement texture (storage).
    Displacement = 7,
    /// Mip 0 of the derivatives texture (storage).
    Derivatives = 8,
    /// Mip 0 of the foam texture (storage).
    Foam = 9,
    /// The level a mips dispatch reads of its first texture (sampled).
    MipSourceA = 10,
    /// The level a mips dispatch reads of its second texture (sampled).
    MipSourceB = 11,
    /// The mips pass's continuation: a counter per layer and the blocks' top texels
    /// (`mips.rs`).
    MipTail = 12,
    /// `MipGroup` uniform.
    MipGroup = 13,
    /// The baseline FFT's butterfly table.
    Radix2Butterflies = 14,
    /// The buffer a baseline FFT stage reads.
    Radix2Source = 15,
    /// The buffer a baseline FFT stage writes.
    Radix2Target = 16,
    /// `RadixStage` uniform (dynamic offset).
    Radix2Stage = 17,
    /// Every mip of the displacement texture (sampled by the foam pass).
    SampledDisplacement = 18,
    /// Every mip of the derivatives texture (sampled by the foam pass).
    SampledDerivatives = 19,
    /// The levels a mips dispatch writes (storage): a block of 2 × [`MAX_MIP_LEVELS`] indices
    /// from this one, level j of texture t at [`OceanBinding::mip_level`]`(t, j)`; a pass binds
    /// the first [`crate::device::OceanDeviceLimits::mip_levels_per_dispatch`] of each texture.
    MipLevels = 20,
}

impl OceanBinding {
    /// Every binding, in index order.
    pub const ALL: [Self; 21] = [
        Self::Params,
        Self::Frame,
        Self::H0,
        Self::FrequencyIndex,
        Self::Twiddles,
        Self::Fields,
        Self::FoamState,
        Self::Displacement,
        Self::Derivatives,
        Self::Foam,
        Self::MipSourceA,
        Self::MipSourceB,
        Self::MipTail,
        Self::MipGroup,
        Self::Radix2Butterflies,
        Self::Radix2Source,
        Self::Radix2Target,
        Self::Radix2Stage,
        Self::SampledDisplacement,
        Self::SampledDerivatives,
        Self::MipLevels,
    ];

    /// Its index in bind group 0.
    pub const fn index(self) -> u32 {
        self as u32
    }

    /// Name of its shader def.
    pub const fn def_name(self) -> &'static str {
        match self {
            Self::Params => "BINDING_PARAMS",
            Self::Frame => "BINDING_FRAME",
            Self::H0 => "BINDING_H0",
            Self::FrequencyIndex => "BINDING_FREQUENCY_INDEX",
            Self::Twiddles => "BINDING_TWIDDLES",
            Self::Fields => "BINDING_FIELDS",
            Self::FoamState => "BINDING_FOAM_STATE",
            Self::Displacement => "BINDING_DISPLACEMENT",
            Self::Derivatives => "BINDING_DERIVATIVES",
            Self::Foam => "BINDING_FOAM",
            Self::MipSourceA => "BINDING_MIP_SOURCE_A",
            Self::MipSourceB => "BINDING_MIP_SOURCE_B",
            Self::MipTail => "BINDING_MIP_TAIL",
            Self::MipGroup => "BINDING_MIP_GROUP",
            Self::Radix2Butterflies => "BINDING_RADIX2_BUTTERFLIES",
            Self::Radix2Source => "BINDING_RADIX2_SOURCE",
            Self::Radix2Target => "BINDING_RADIX2_TARGET",
            Self::Radix2Stage => "BINDING_RADIX2_STAGE",
            Self::SampledDisplacement => "BINDING_SAMPLED_DISPLACEMENT",
            Self::SampledDerivatives => "BINDING_SAMPLED_DERIVATIVES",
            Self::MipLevels => "BINDING_MIP_LEVELS",
        }
    }

    /// Its layout entry: the one place that says what kind of resource it is. `format` is the
    /// simulation textures' format.
    pub fn layout_entry(self, format: TextureFormat) -> BindGroupLayoutEntryBuilder {
        let storage_texture = texture_storage_2d_array(format, StorageTextureAccess::WriteOnly);
        match self {
            Self::Params => uniform_buffer::<GpuOceanSpectrumParams>(false),
            Self::Frame => uniform_buffer::<GpuOceanFrame>(false),
            Self::MipGroup => uniform_buffer::<GpuMipGroup>(false),
            Self::Radix2Stage => uniform_buffer::<GpuRadixStage>(true),
            Self::FrequencyIndex
            | Self::Twiddles
            | Self::Radix2Butterflies
            | Self::Radix2Source => storage_buffer_read_only_sized(false, None),
            Self::H0 | Self::Fields | Self::FoamState | Self::Radix2Target | Self::MipTail => {
                storage_buffer_sized(false, None)
            }
            Self::Displacement | Self::Derivatives | Self::Foam | Self::MipLevels => {
                storage_texture
            }
            Self::MipSourceA
            | Self::MipSourceB
            | Self::SampledDisplacement
            | Self::SampledDerivatives => {
                texture_2d_array(TextureSampleType::Float { filterable: false })
            }
        }
    }

    /// Index of level j (0-based within a dispatch) of texture t (0 or 1) of a mips dispatch,
    /// in the [`Self::MipLevels`] block.
    pub const fn mip_level(texture: u32, j: u32) -> u32 {
        Self::MipLevels.index() + texture * MAX_MIP_LEVELS + j
    }

    /// The texture and level (within a dispatch) of index `index` of the [`Self::MipLevels`]
    /// block: the inverse of [`Self::mip_level`].
    pub const fn mip_level_of(index: u32) -> (u32, u32) {
        let offset = index - Self::MipLevels.index();
        (offset / MAX_MIP_LEVELS, offset % MAX_MIP_LEVELS)
    }

    /// The binding indices `binding` stands for: its own, or for [`Self::MipLevels`] the first
    /// `mip_levels` of each texture's block.
    pub fn indices(self, mip_levels: u32) -> Vec<u32> {
        match self {
            Self::MipLevels => (0..2)
                .flat_map(|t| (0..mip_levels).map(move |j| Self::mip_level(t, j)))
                .collect(),
            other => vec![other.index()],
        }
    }

    /// The layout of a pass that binds `bindings`, for textures of `format`, with
    /// `mip_levels` levels per texture in a mips dispatch.
    pub fn layout(
        label: &'static str,
        bindings: &[Self],
        format: TextureFormat,
        mip_levels: u32,
    ) -> BindGroupLayoutDescriptor {
        let entries: Vec<BindGroupLayoutEntry> = bindings
            .iter()
            .flat_map(|b| {
                b.indices(mip_levels)
                    .into_iter()
                    .map(|index| b.layout_entry(format).build(index, ShaderStages::COMPUTE))
            })
            .collect();
        BindGroupLayoutDescriptor::new(label, &entries)
    }

    /// The shader defs of every binding index (`BINDING_MIP_A_j`, `BINDING_MIP_B_j` for the
    /// mips dispatch's levels).
    pub fn shader_defs() -> impl Iterator<Item = ShaderDefVal> {
        let levels = (0..MAX_MIP_LEVELS).flat_map(|j| {
            ["A", "B"].into_iter().zip(0..).map(move |(name, t)| {
                ShaderDefVal::UInt(format!("BINDING_MIP_{name}_{j}"), Self::mip_level(t, j))
            })
        });
        Self::ALL
            .into_iter()
            .map(|b| ShaderDefVal::UInt(b.def_name().into(), b.index()))
            .chain(levels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_are_distinct_and_in_order() {
        for (i, binding) in OceanBinding::ALL.into_iter().enumerate() {
            assert_eq!(binding.index(), i as u32);
        }
        let mut names: Vec<&str> = OceanBinding::ALL.iter().map(|b| b.def_name()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), OceanBinding::ALL.len());
        // The mip levels' block is last: no binding follows it.
        let block: Vec<u32> = OceanBinding::MipLevels.indices(MAX_MIP_LEVELS);
        assert_eq!(block.len() as u32, 2 * MAX_MIP_LEVELS);
        assert_eq!(block[0], OceanBinding::MipLevels.index());
        assert!(block.windows(2).all(|w| w[1] == w[0] + 1));
        assert_eq!(OceanBinding::MipLevels.indices(2), [20, 21, 30, 31]);
        for (t, j) in [(0, 0), (0, 9), (1, 0), (1, 7)] {
            assert_eq!(
                OceanBinding::mip_level_of(OceanBinding::mip_level(t, j)),
                (t, j)
            );
        }
    }
}
