//! The simulation's output textures in the main world: [`OceanImages`], created when the
//! plugin starts and replaced when the FFT size or the cascade count changes.

use bevy::{
    asset::RenderAssetUsages,
    image::{ImageAddressMode, ImageFilterMode, ImageSampler, ImageSamplerDescriptor},
    prelude::*,
    render::render_resource::{
        Extent3d, TextureDimension, TextureFormat, TextureUsages, TextureViewDescriptor,
        TextureViewDimension,
    },
};

use crate::{
    device::{ANISOTROPY, OceanDeviceLimits},
    sea::OceanSea,
};

/// Precision of the simulation's output textures.
///
/// Chosen when the plugin starts: [`Full`](Self::Full) where the device can filter 32-bit float
/// textures (`FLOAT32_FILTERABLE`: desktop GPUs, lavapipe), else [`Half`](Self::Half). Insert
/// the resource before adding the plugin to choose yourself (e.g. `Half` to halve the
/// simulation's memory traffic on a low-end GPU).
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Hash, Reflect)]
#[reflect(Resource)]
pub enum OceanTexturePrecision {
    /// `Rgba32Float`: the fields as the f32 FFT computed them (relative error ~10⁻⁶).
    Full,
    /// `Rgba16Float`: filterable everywhere; relative error ~4·10⁻⁴ (11-bit mantissa).
    Half,
}

impl OceanTexturePrecision {
    /// The texture format of this precision.
    pub fn format(self) -> TextureFormat {
        match self {
            OceanTexturePrecision::Full => TextureFormat::Rgba32Float,
            OceanTexturePrecision::Half => TextureFormat::Rgba16Float,
        }
    }
}

/// The textures the simulation writes every frame, with full mip chains, in the format of
/// [`OceanTexturePrecision`]: `displacement` and `derivatives` are 2D arrays with one layer per
/// cascade, `fft_size`² texels per layer, a texel (x, z) of cascade i at world position
/// `(x, z) · L_i / N` (repeating); `foam` has one layer of `foam_size`² texels over the first
/// cascade's tile L₀ (the summed surface repeats over it). Materials sample them at
/// `world_xz / L + ½/N` with a linear, repeating sampler.
///
/// | texture | r | g | b | a |
/// | --- | --- | --- | --- | --- |
/// | `displacement` | λ D_x (m) | h (m) | λ D_z (m) | λ ∂D_x/∂z |
/// | `derivatives` | ∂h/∂x | ∂h/∂z | λ ∂D_x/∂x | λ ∂D_z/∂z |
/// | `foam` | foam coverage, 0..1 | Jacobian J of the summed cascades | 0 | 0 |
///
/// The surface point above texel x⃗ is `x⃗ + (λD_x, h, λD_z)`; its tangents are
/// `(1 + λ∂D_x/∂x, ∂h/∂x, λ∂D_x/∂z)` and `(λ∂D_x/∂z, ∂h/∂z, 1 + λ∂D_z/∂z)`.
/// Replaced (new handles) when the FFT size, the cascade count or the foam grid changes; the
/// format is fixed when the plugin starts.
#[derive(Resource, Clone, Debug, Reflect)]
#[reflect(Resource)]
pub struct OceanImages {
    /// Choppy displacement and height.
    pub displacement: Handle<Image>,
    /// Slopes and displacement derivatives.
    pub derivatives: Handle<Image>,
    /// Foam coverage and the Jacobian of the drawn surface, one layer over the first tile.
    pub foam: Handle<Image>,
    /// Texels per side of the cascades (the FFT size N).
    pub fft_size: u32,
    /// Texels per side of the foam.
    pub foam_size: u32,
    /// Array layers (cascades).
    pub cascades: u32,
    /// Their format.
    pub format: TextureFormat,
}

/// Creates the output textures, and replaces them when the FFT size or the cascade count
/// changes (allocation happens only then).
pub fn update_ocean_images(
    mut commands: Commands,
    sea: Res<OceanSea>,
    precision: Res<OceanTexturePrecision>,
    images: Option<Res<OceanImages>>,
    limits: Option<Res<OceanDeviceLimits>>,
    mut assets: ResMut<Assets<Image>>,
) {
    let n = sea.fft_size();
    let cascades = sea.cascade_count();
    let foam_size = sea.foam_size;
    // The render world's pipelines were built for the precision chosen at startup: keep it.
    let format = match &images {
        Some(existing) => {
            if precision.is_changed() && precision.format() != existing.format {
                warn!(
                    "bevy_ocean: OceanTexturePrecision can only be chosen before the plugin \
                     starts; keeping {:?}",
                    existing.format
                );
            }
            existing.format
        }
        None => precision.format(),
    };
    if images
        .as_ref()
        .is_some_and(|i| i.fft_size == n && i.cascades == cascades && i.foam_size == foam_size)
    {
        return;
    }
    let anisotropy = limits.map_or(ANISOTROPY, |l| l.anisotropy);
    let mut image =
        |size, layers, label| assets.add(simulation_image(size, layers, format, anisotropy, label));
    commands.insert_resource(OceanImages {
        displacement: image(n, cascades, "ocean_displacement"),
        derivatives: image(n, cascades, "ocean_derivatives"),
        foam: image(foam_size, 1, "ocean_foam"),
        fft_size: n,
        foam_size,
        cascades,
        format,
    });
}

fn simulation_image(
    n: u32,
    layers: u32,
    format: TextureFormat,
    anisotropy: u16,
    label: &'static str,
) -> Image {
    let mut image = Image::new_uninit(
        Extent3d {
            width: n,
            height: n,
            depth_or_array_layers: layers,
        },
        TextureDimension::D2,
        format,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_descriptor.label = Some(label);
    image.texture_descriptor.mip_level_count = n.ilog2() + 1;
    image.texture_descriptor.usage =
        TextureUsages::TEXTURE_BINDING | TextureUsages::STORAGE_BINDING | TextureUsages::COPY_SRC;
    image.texture_view_descriptor = Some(TextureViewDescriptor {
        label: Some(label),
        dimension: Some(TextureViewDimension::D2Array),
        ..default()
    });
    image.sampler = ImageSampler::Descriptor(ImageSamplerDescriptor {
        label: Some(label.into()),
        address_mode_u: ImageAddressMode::Repeat,
        address_mode_v: ImageAddressMode::Repeat,
        mag_filter: ImageFilterMode::Linear,
        min_filter: ImageFilterMode::Linear,
        mipmap_filter: ImageFilterMode::Linear,
        anisotropy_clamp: anisotropy,
        ..default()
    });
    image
}
