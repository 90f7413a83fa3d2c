//! The simulation's bind groups, built from the binding map: each pass binds the resources its
//! [`OceanPass::bindings`] lists, at their [`OceanBinding`] indices. Rebuilt only when a buffer
//! or texture they bind is replaced.
//!
//! Takes the extracted sea and images, the buffers and the GPU images, and produces
//! [`OceanBindGroups`] and, with them, [`OceanGpuOutputs`]: the output textures' views and the
//! h₀ buffer for other render-world passes (the debug texture).

use bevy::{
    prelude::*,
    render::{
        render_asset::RenderAssets,
        render_resource::{
            BindGroup, BindGroupEntry, BindingResource, Buffer, BufferId, Extent3d, PipelineCache,
            TextureDescriptor, TextureDimension, TextureId, TextureUsages, TextureView,
            TextureViewDescriptor, TextureViewDimension, UniformBuffer,
        },
        renderer::{RenderDevice, RenderQueue},
        texture::GpuImage,
    },
};

use super::{
    bindings::OceanBinding,
    buffers::OceanBuffers,
    extract::ExtractedOcean,
    gpu_types::GpuMipGroup,
    images::OceanImages,
    mips::{FOAM_TAIL_SLOT, OceanMipGroup, mip_groups},
    pass::OceanPass,
    pipelines::OceanPipelines,
};
use crate::settings::OceanFftAlgorithm;

/// The simulation's outputs on the GPU (render world), for render-world passes that read them
/// after [`super::OceanRenderSystems::Simulate`]: the textures of [`OceanImages`] as views, and
/// the initial spectrum. Present while the simulation's bind groups exist (its buffers and
/// textures are those of the extracted sea), absent otherwise; replaced, in
/// [`super::OceanRenderSystems::Prepare`], when a texture or the h₀ buffer is. Whether this
/// frame's fields are those of the current sea is [`super::OceanSimulationStatus`]'s
/// `sea_revision` (nonzero).
#[derive(Resource, Clone)]
pub struct OceanGpuOutputs {
    /// The main world's textures and their sizes (layout: [`OceanImages`]).
    pub images: OceanImages,
    /// Every mip and layer of [`OceanImages::displacement`] (a sampled 2D-array view).
    pub displacement: TextureView,
    /// Every mip and layer of [`OceanImages::derivatives`].
    pub derivatives: TextureView,
    /// Every mip of [`OceanImages::foam`] (one layer).
    pub foam: TextureView,
    /// The initial spectrum: `vec4<f32>(h₀(k⃗), conj(h₀(−k⃗)))` of bin (i, j) of cascade c at
    /// index (c·N + j)·N + i, written by the initial-spectrum pass.
    pub initial_spectrum: Buffer,
}

/// Drops the bind groups and the outputs: nothing may bind stale resources.
fn remove_bind_groups(commands: &mut Commands) {
    commands.remove_resource::<OceanBindGroups>();
    commands.remove_resource::<OceanGpuOutputs>();
}

/// One dispatch of the mips pass: its levels and its bind group.
pub struct OceanMipDispatch {
    /// The level below its first as the source, its levels as targets, of both textures (or
    /// the foam's one).
    pub bind_group: BindGroup,
    /// Its levels ([`mip_groups`]).
    pub group: OceanMipGroup,
    /// Textures it filters: 2 (the cascades' displacement and derivatives) or 1 (the foam).
    pub textures: u32,
}

/// Bind groups of the simulation passes.
#[derive(Resource)]
pub struct OceanBindGroups {
    /// Initial spectrum.
    pub initial_spectrum: BindGroup,
    /// Both FFT passes.
    pub fft: BindGroup,
    /// Assembly.
    pub assemble: BindGroup,
    /// Foam.
    pub foam: BindGroup,
    /// The dispatches of the displacement and derivatives textures' mip levels ≥ 1, in order
    /// (one where the device binds every level).
    pub mips: Vec<OceanMipDispatch>,
    /// The foam texture's mip dispatches, in order.
    pub foam_mips: Vec<OceanMipDispatch>,
    /// Baseline FFT: `[to_scratch, to_fields]`, (source `fields`, target scratch) and (source
    /// scratch, target `fields`).
    pub radix2: Option<[BindGroup; 2]>,
    key: BindGroupKey,
}

impl OceanBindGroups {
    /// Whether every bind group `algorithm` needs exists.
    pub fn is_complete(&self, algorithm: OceanFftAlgorithm) -> bool {
        algorithm != OceanFftAlgorithm::Radix2Baseline || self.radix2.is_some()
    }
}

/// What the bind groups bind: they are rebuilt only when one of these changes.
#[derive(Clone, Debug, PartialEq)]
struct BindGroupKey {
    buffers: [BufferId; 8],
    textures: [TextureId; 3],
    radix2: Option<[BufferId; 3]>,
}

/// Creates the bind groups, and publishes [`OceanGpuOutputs`], when a buffer or texture they
/// bind was replaced.
#[expect(
    clippy::too_many_arguments,
    reason = "a prepare system takes what it binds"
)]
pub fn prepare_ocean_bind_groups(
    mut commands: Commands,
    ocean: Option<Res<ExtractedOcean>>,
    buffers: Option<Res<OceanBuffers>>,
    existing: Option<Res<OceanBindGroups>>,
    pipelines: Res<OceanPipelines>,
    cache: Res<PipelineCache>,
    gpu_images: Res<RenderAssets<GpuImage>>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let (Some(ocean), Some(buffers)) = (ocean, buffers) else {
        remove_bind_groups(&mut commands);
        return;
    };
    let images = &ocean.images;
    let (Some(displacement), Some(derivatives), Some(foam)) = (
        gpu_images.get(&images.displacement),
        gpu_images.get(&images.derivatives),
        gpu_images.get(&images.foam),
    ) else {
        remove_bind_groups(&mut commands);
        return;
    };
    let (Some(params_buffer), Some(frame_buffer)) =
        (buffers.spectrum_params.buffer(), buffers.frame.buffer())
    else {
        remove_bind_groups(&mut commands);
        return;
    };
    let textures = [displacement, derivatives, foam];
    if buffers.sea_revision != Some(ocean.sea.revision)
        || [displacement, derivatives].iter().any(|t| {
            t.texture_descriptor.size.width != buffers.fft_size
                || t.texture_descriptor.size.depth_or_array_layers != buffers.cascades
        })
        || foam.texture_descriptor.size.width != buffers.foam_size
    {
        // Buffers or images of another size are still in flight: no stale bind group may
        // survive until the new ones exist.
        remove_bind_groups(&mut commands);
        return;
    }

    let key = BindGroupKey {
        buffers: [
            params_buffer.id(),
            frame_buffer.id(),
            buffers.h0.id(),
            buffers.frequency_index.id(),
            buffers.twiddles.id(),
            buffers.fields.id(),
            buffers.foam_state.id(),
            buffers.mip_tail.id(),
        ],
        textures: textures.map(|t| t.texture.id()),
        radix2: buffers
            .radix2
            .as_ref()
            .and_then(|r| Some([r.scratch.id(), r.butterflies.id(), r.stages.buffer()?.id()])),
    };
    if !existing.is_some_and(|groups| groups.key == key) {
        commands.insert_resource(create_bind_groups(
            &device, &queue, &cache, &pipelines, &buffers, textures, key,
        ));
        commands.insert_resource(OceanGpuOutputs {
            images: images.clone(),
            displacement: displacement.texture_view.clone(),
            derivatives: derivatives.texture_view.clone(),
            foam: foam.texture_view.clone(),
            initial_spectrum: buffers.h0.clone(),
        });
    }
}

/// A view of one mip level of a simulation texture, every layer.
fn mip_view(image: &GpuImage, mip: u32) -> TextureView {
    image.texture.create_view(&TextureViewDescriptor {
        label: Some("ocean_mip_view"),
        dimension: Some(TextureViewDimension::D2Array),
        base_mip_level: mip,
        mip_level_count: Some(1),
        ..default()
    })
}

/// The bind group of `pass`, each of its bindings resolved by `resource`; a binding that stands
/// for several indices ([`OceanBinding::indices`]: the mips pass's levels) is resolved by
/// [`bind_indexed`]'s resolver.
fn bind<'a>(
    device: &RenderDevice,
    cache: &PipelineCache,
    pipelines: &OceanPipelines,
    pass: OceanPass,
    resource: impl Fn(OceanBinding) -> BindingResource<'a>,
) -> BindGroup {
    bind_indexed(device, cache, pipelines, pass, |binding, _| {
        resource(binding)
    })
}

/// The bind group of `pass`, each binding index resolved by `resource(binding, index)`.
fn bind_indexed<'a>(
    device: &RenderDevice,
    cache: &PipelineCache,
    pipelines: &OceanPipelines,
    pass: OceanPass,
    resource: impl Fn(OceanBinding, u32) -> BindingResource<'a>,
) -> BindGroup {
    let entries: Vec<BindGroupEntry> = pass
        .bindings()
        .iter()
        .flat_map(|&binding| {
            binding
                .indices(pipelines.mip_levels())
                .into_iter()
                .map(move |index| (binding, index))
        })
        .map(|(binding, index)| BindGroupEntry {
            binding: index,
            resource: resource(binding, index),
        })
        .collect();
    device.create_bind_group(
        pass.label(),
        &cache.get_bind_group_layout(pipelines.layout(pass)),
        &entries,
    )
}

fn create_bind_groups(
    device: &RenderDevice,
    queue: &RenderQueue,
    cache: &PipelineCache,
    pipelines: &OceanPipelines,
    buffers: &OceanBuffers,
    textures: [&GpuImage; 3],
    key: BindGroupKey,
) -> OceanBindGroups {
    let mip0 = textures.map(|t| mip_view(t, 0));
    // The resources every step binds at the same index.
    let common = |binding: OceanBinding| -> Option<BindingResource> {
        Some(match binding {
            OceanBinding::Params => buffers.spectrum_params.binding()?,
            OceanBinding::Frame => buffers.frame.binding()?,
            OceanBinding::H0 => buffers.h0.as_entire_binding(),
            OceanBinding::FrequencyIndex => buffers.frequency_index.as_entire_binding(),
            OceanBinding::Twiddles => buffers.twiddles.as_entire_binding(),
            OceanBinding::Fields => buffers.fields.as_entire_binding(),
            OceanBinding::FoamState => buffers.foam_state.as_entire_binding(),
            OceanBinding::Displacement => BindingResource::TextureView(&mip0[0]),
            OceanBinding::Derivatives => BindingResource::TextureView(&mip0[1]),
            OceanBinding::Foam => BindingResource::TextureView(&mip0[2]),
            _ => return None,
        })
    };
    let resolved = |binding| common(binding).expect("bound by every step");
    let pass_group = |pass| bind(device, cache, pipelines, pass, resolved);
    let initial_spectrum = pass_group(OceanPass::InitialSpectrum);
    let fft = pass_group(OceanPass::FftRows);
    let assemble = pass_group(OceanPass::Assemble);
    let foam = bind(
        device,
        cache,
        pipelines,
        OceanPass::Foam,
        |binding| match binding {
            OceanBinding::SampledDisplacement => {
                BindingResource::TextureView(&textures[0].texture_view)
            }
            OceanBinding::SampledDerivatives => {
                BindingResource::TextureView(&textures[1].texture_view)
            }
            other => resolved(other),
        },
    );

    // Bound where a dispatch writes fewer levels than the layout binds; never written.
    let unused = device
        .create_texture(&TextureDescriptor {
            label: Some("ocean_mips_unused_level"),
            size: Extent3d {
                width: 1,
                height: 1,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: TextureDimension::D2,
            format: textures[0].texture_descriptor.format,
            usage: TextureUsages::STORAGE_BINDING,
            view_formats: &[],
        })
        .create_view(&TextureViewDescriptor {
            label: Some("ocean_mips_unused_level"),
            dimension: Some(TextureViewDimension::D2Array),
            ..default()
        });
    let per_dispatch = pipelines.mip_levels();
    // The dispatches of the chains of `set` (one texture, or two of the same size), from the
    // plan of `mips.rs`.
    let mip_dispatches = |set: &[&GpuImage], tail_slot: u32| -> Vec<OceanMipDispatch> {
        let width = set[0].texture_descriptor.size.width;
        mip_groups(width, per_dispatch)
            .into_iter()
            .map(|group| {
                let mut group_uniform = UniformBuffer::from(GpuMipGroup {
                    levels: group.count,
                    size: group.source_size,
                    single_layer: u32::from(set.len() == 1),
                    textures: set.len() as u32,
                    tail_slot,
                });
                group_uniform.set_label(Some("ocean_mip_group"));
                group_uniform.write_buffer(device, queue);
                let group_binding = group_uniform.binding().expect("just written");
                // A single texture reads its level as both sources (two sampled bindings of one
                // view) and writes only texture A's levels.
                let sources: Vec<TextureView> = set
                    .iter()
                    .map(|texture| mip_view(texture, group.first - 1))
                    .collect();
                let targets: Vec<Vec<Option<TextureView>>> = set
                    .iter()
                    .map(|texture| {
                        (0..per_dispatch)
                            .map(|j| (j < group.count).then(|| mip_view(texture, group.first + j)))
                            .collect()
                    })
                    .collect();
                let target = |index: u32| {
                    let (t, j) = OceanBinding::mip_level_of(index);
                    targets
                        .get(t as usize)
                        .and_then(|levels| levels[j as usize].as_ref())
                        .unwrap_or(&unused)
                };
                let bind_group = bind_indexed(
                    device,
                    cache,
                    pipelines,
                    OceanPass::Mips,
                    |binding, index| match binding {
                        OceanBinding::MipSourceA => BindingResource::TextureView(&sources[0]),
                        OceanBinding::MipSourceB => {
                            BindingResource::TextureView(sources.last().expect("a texture"))
                        }
                        OceanBinding::MipTail => buffers.mip_tail.as_entire_binding(),
                        OceanBinding::MipGroup => group_binding.clone(),
                        OceanBinding::MipLevels => BindingResource::TextureView(target(index)),
                        other => resolved(other),
                    },
                );
                OceanMipDispatch {
                    bind_group,
                    group,
                    textures: set.len() as u32,
                }
            })
            .collect()
    };
    let mips = mip_dispatches(&textures[..2], 0);
    let foam_mips = mip_dispatches(&textures[2..], FOAM_TAIL_SLOT);
    let radix2 = buffers.radix2.as_ref().and_then(|radix2| {
        let stages = radix2.stages.binding()?;
        let group = |source: &'_ bevy::render::render_resource::Buffer,
                     target: &'_ bevy::render::render_resource::Buffer| {
            bind(
                device,
                cache,
                pipelines,
                OceanPass::Radix2Butterfly,
                |binding| match binding {
                    OceanBinding::Radix2Butterflies => radix2.butterflies.as_entire_binding(),
                    OceanBinding::Radix2Source => source.as_entire_binding(),
                    OceanBinding::Radix2Target => target.as_entire_binding(),
                    OceanBinding::Radix2Stage => stages.clone(),
                    other => resolved(other),
                },
            )
        };
        Some([
            group(&buffers.fields, &radix2.scratch),
            group(&radix2.scratch, &buffers.fields),
        ])
    });
    OceanBindGroups {
        initial_spectrum,
        fft,
        assemble,
        foam,
        mips,
        foam_mips,
        radix2,
        key,
    }
}
