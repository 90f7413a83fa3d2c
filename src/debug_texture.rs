//! Debug texture: any output texture of any cascade, or its initial spectrum, as an image a GUI
//! can show (the panel of `OceanEguiPlugin` does).
//!
//! Takes an [`OceanDebugTexture`] resource (what to show) and the simulation's outputs on the
//! GPU ([`OceanGpuOutputs`]: the textures of [`OceanImages`] and the h₀ buffer, while
//! [`OceanSimulationStatus`] says they are the current sea's) and produces, every frame after
//! the simulation ([`OceanRenderSystems::Simulate`]), the RGBA8 image
//! [`OceanDebugTexture::image`] of N×N texels (`debug_texture.wgsl`): a channel value v maps to
//! t = ½ + ½ (v − offset)/scale through [`diverging`] (blue, white, red); the spectrum shows
//! log₁₀|h₀(k⃗)| over [offset − scale, offset] in grey, k⃗ = 0 in the centre. Nothing runs while
//! [`OceanDebugTexture::enabled`] is false.

use bevy::{
    asset::{RenderAssetUsages, embedded_asset, load_embedded_asset},
    core_pipeline::schedule::camera_driver,
    prelude::*,
    render::{
        GpuResourceAppExt, Render, RenderApp, RenderSystems,
        extract_resource::{ExtractResource, ExtractResourcePlugin},
        render_asset::RenderAssets,
        render_resource::{
            binding_types::{
                storage_buffer_read_only_sized, texture_2d_array, texture_storage_2d,
                uniform_buffer,
            },
            *,
        },
        renderer::{RenderContext, RenderDevice, RenderGraph, RenderGraphSystems, RenderQueue},
        texture::GpuImage,
    },
    shader::ShaderDefVal,
};

use crate::{
    OceanSystems,
    settings::{Checker, OceanRange, OceanWarning, ranges},
    sim::{OceanGpuOutputs, OceanImages, OceanRenderSystems, OceanSimulationStatus},
};

/// Edge of the debug pass's 2D workgroups.
pub const DEBUG_WORKGROUP_SIZE: u32 = 8;

/// What the debug texture shows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Reflect)]
pub enum OceanDebugSource {
    /// `OceanImages::displacement`: λD_x, h, λD_z, λ∂D_x/∂z (m, m, m, 1).
    #[default]
    Displacement,
    /// `OceanImages::derivatives`: ∂h/∂x, ∂h/∂z, λ∂D_x/∂x, λ∂D_z/∂z.
    Derivatives,
    /// `OceanImages::foam`: foam coverage, Jacobian J of the summed surface (one layer over the
    /// first tile; the cascade is ignored).
    Foam,
    /// The initial spectrum |h₀(k⃗)|, m (log scale; the channel is ignored).
    InitialSpectrum,
}

impl OceanDebugSource {
    /// Every source, in declaration order.
    pub const ALL: [Self; 4] = [
        Self::Displacement,
        Self::Derivatives,
        Self::Foam,
        Self::InitialSpectrum,
    ];

    /// Texels per side of this source's image.
    pub fn size(self, images: &OceanImages) -> u32 {
        if self == Self::Foam {
            images.foam_size
        } else {
            images.fft_size
        }
    }

    /// The array layer this source shows for `cascade`.
    pub fn layer(self, cascade: u32) -> u32 {
        if self == Self::Foam { 0 } else { cascade }
    }

    /// The names of the channels (r, g, b, a) of this source.
    pub fn channels(self) -> &'static [&'static str] {
        match self {
            Self::Displacement => &["λ·Dx (m)", "height (m)", "λ·Dz (m)", "λ·∂Dx/∂z"],
            Self::Derivatives => &["∂h/∂x", "∂h/∂z", "λ·∂Dx/∂x", "λ·∂Dz/∂z"],
            Self::Foam => &["foam", "Jacobian"],
            Self::InitialSpectrum => &["log₁₀ |h₀| (m)"],
        }
    }

    /// A readable offset and scale for `channel` of this source, on a sea of significant wave
    /// height `hs` (m): heights over ±H_s/2, slopes over ±0.5, J over 1 ± 1, foam over 0..1,
    /// the spectrum over six decades below `hs`/100.
    pub fn default_range(self, channel: u32, hs: f32) -> (f32, f32) {
        let hs = if hs.is_finite() && hs > 1e-3 { hs } else { 1.0 };
        match (self, channel) {
            (Self::Displacement, 0..=2) => (0.0, 0.5 * hs),
            (Self::Foam, 0) => (0.5, 0.5),
            (Self::Foam, _) => (1.0, 1.0),
            (Self::InitialSpectrum, _) => ((0.01 * hs).log10(), 6.0),
            _ => (0.0, 0.5),
        }
    }
}

/// What the debug texture shows, and the image it is drawn into. Insert or edit it at any
/// time; [`OceanDebugTexturePlugin`] (added by `OceanEguiPlugin`) keeps the image sized to the
/// simulation.
#[derive(Resource, Clone, Debug, Reflect, ExtractResource)]
#[reflect(Resource)]
pub struct OceanDebugTexture {
    /// Draw it at all. Default false (the pass costs nothing then).
    pub enabled: bool,
    /// Which texture. Default [`OceanDebugSource::Displacement`].
    pub source: OceanDebugSource,
    /// Cascade (array layer), in [0, cascades − 1] (clamped). Default 0.
    pub cascade: u32,
    /// Channel 0–3 (r, g, b, a; clamped to the source's channels). Default 1 (height).
    pub channel: u32,
    /// Value shown white (textures), or the top of the log₁₀ range (spectrum), in [−10⁶, 10⁶].
    /// Default 0.
    pub offset: f32,
    /// Value distance from `offset` shown fully blue or red (textures), or the decades shown
    /// (spectrum), in [10⁻⁶, 10⁶]. Default 1.
    pub scale: f32,
    /// The RGBA8 image, N×N texels, created on the first enabled frame and replaced when N
    /// changes. Set by the plugin.
    pub image: Handle<Image>,
}

impl Default for OceanDebugTexture {
    fn default() -> Self {
        Self {
            enabled: false,
            source: OceanDebugSource::Displacement,
            cascade: 0,
            channel: 1,
            offset: ranges::DEBUG_OFFSET.default,
            scale: ranges::DEBUG_SCALE.default,
            image: Handle::default(),
        }
    }
}

impl OceanDebugTexture {
    /// Every range of this type ([`Self::scale`], [`Self::offset`]), for tests and tools.
    pub const RANGES: &[OceanRange] = &ranges::DEBUG_TEXTURE;

    /// Clamps `scale` and `offset` into their ranges, one warning per changed field (`cascade`
    /// and `channel` follow the simulation: the plugin clamps them every frame).
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let mut c = Checker::new("OceanDebugTexture");
        c.clamp(&ranges::DEBUG_SCALE, &mut self.scale);
        c.clamp(&ranges::DEBUG_OFFSET, &mut self.offset);
        c.finish()
    }
}

/// The colour (linear RGB, 0..1) of t ∈ [0, 1] in the debug view: blue at 0, white at ½, red
/// at 1 (the CPU mirror of `diverging` in `debug_texture.wgsl`).
pub fn diverging(t: f32) -> [f32; 3] {
    let t = t.clamp(0.0, 1.0);
    let (blue, red) = ([0.10, 0.25, 0.85], [0.85, 0.15, 0.10]);
    let mix = |a: [f32; 3], b: [f32; 3], s: f32| std::array::from_fn(|i| a[i] + (b[i] - a[i]) * s);
    if t < 0.5 {
        mix(blue, [1.0; 3], 2.0 * t)
    } else {
        mix([1.0; 3], red, 2.0 * t - 1.0)
    }
}

/// The debug texture pass. Added by `OceanEguiPlugin`; add it yourself to show the texture in
/// your own GUI.
pub struct OceanDebugTexturePlugin;

impl Plugin for OceanDebugTexturePlugin {
    fn build(&self, app: &mut App) {
        embedded_asset!(app, "debug_texture.wgsl");
        app.init_resource::<OceanDebugTexture>()
            .register_type::<OceanDebugTexture>()
            .add_plugins(ExtractResourcePlugin::<OceanDebugTexture>::default())
            .add_systems(
                PostUpdate,
                update_debug_texture_image.after(OceanSystems::Simulate),
            );
        let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
            return;
        };
        render_app
            .add_systems(
                Render,
                prepare_debug_texture
                    .in_set(RenderSystems::PrepareBindGroups)
                    .after(OceanRenderSystems::Plan),
            )
            .add_systems(
                RenderGraph,
                draw_debug_texture
                    .in_set(RenderGraphSystems::Render)
                    .after(OceanRenderSystems::Simulate)
                    .before(camera_driver),
            );
    }

    fn finish(&self, app: &mut App) {
        if let Some(render_app) = app.get_sub_app_mut(RenderApp) {
            render_app.init_gpu_resource::<DebugTexturePipeline>();
        }
    }
}

/// Keeps the image N×N and `cascade`/`channel` in range.
fn update_debug_texture_image(
    mut debug: ResMut<OceanDebugTexture>,
    ocean: Option<Res<OceanImages>>,
    mut images: ResMut<Assets<Image>>,
) {
    // Nothing to draw: no image either.
    let (Some(ocean), true) = (ocean, debug.enabled) else {
        return;
    };
    let n = debug.source.size(&ocean);
    let fits = images
        .get(&debug.image)
        .is_some_and(|image| image.width() == n && image.height() == n);
    if !fits {
        let mut image = Image::new_fill(
            Extent3d {
                width: n,
                height: n,
                depth_or_array_layers: 1,
            },
            TextureDimension::D2,
            &[0, 0, 0, 255],
            TextureFormat::Rgba8Unorm,
            RenderAssetUsages::RENDER_WORLD,
        );
        image.texture_descriptor.usage = TextureUsages::STORAGE_BINDING
            | TextureUsages::TEXTURE_BINDING
            | TextureUsages::COPY_SRC;
        debug.image = images.add(image);
    }
    let channels = debug.source.channels().len() as u32;
    let (cascade, channel) = (
        debug.cascade.min(ocean.cascades.saturating_sub(1)),
        debug.channel.min(channels - 1),
    );
    if debug.cascade != cascade || debug.channel != channel {
        debug.cascade = cascade;
        debug.channel = channel;
    }
    // A warning is a changed field: only then is the resource marked changed.
    let warnings = debug.bypass_change_detection().validate();
    if !warnings.is_empty() {
        debug.set_changed();
    }
    for warning in warnings {
        warn!("bevy_ocean: {warning}");
    }
}

/// The uniform of `debug_texture.wgsl`.
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
struct GpuDebugTexture {
    n: u32,
    cascade: u32,
    channel: u32,
    mode: u32,
    offset: f32,
    scale: f32,
}

const MODE_TEXTURE: u32 = 0;
const MODE_SPECTRUM: u32 = 1;

/// The debug pass's layout and pipeline.
#[derive(Resource)]
struct DebugTexturePipeline {
    layout: BindGroupLayoutDescriptor,
    pipeline: CachedComputePipelineId,
}

impl FromWorld for DebugTexturePipeline {
    fn from_world(world: &mut World) -> Self {
        let layout = BindGroupLayoutDescriptor::new(
            "ocean_debug_texture_layout",
            &BindGroupLayoutEntries::sequential(
                ShaderStages::COMPUTE,
                (
                    uniform_buffer::<GpuDebugTexture>(false),
                    texture_2d_array(TextureSampleType::Float { filterable: false }),
                    storage_buffer_read_only_sized(false, None),
                    texture_storage_2d(TextureFormat::Rgba8Unorm, StorageTextureAccess::WriteOnly),
                ),
            ),
        );
        let shader = load_embedded_asset!(world, "debug_texture.wgsl");
        let pipeline =
            world
                .resource::<PipelineCache>()
                .queue_compute_pipeline(ComputePipelineDescriptor {
                    label: Some("ocean_debug_texture".into()),
                    layout: vec![layout.clone()],
                    shader,
                    shader_defs: vec![
                        ShaderDefVal::UInt("DEBUG_WORKGROUP_SIZE".into(), DEBUG_WORKGROUP_SIZE),
                        ShaderDefVal::UInt("MODE_SPECTRUM".into(), MODE_SPECTRUM),
                    ],
                    entry_point: Some("main".into()),
                    ..default()
                });
        Self { layout, pipeline }
    }
}

/// This frame's bind group and grid size.
#[derive(Resource)]
struct DebugTextureBindGroup {
    bind_group: BindGroup,
    n: u32,
    uniform: UniformBuffer<GpuDebugTexture>,
    /// What the bind group binds: the source texture, the h₀ buffer, the image.
    key: (TextureViewId, BufferId, TextureViewId),
}

/// Drops the bind group (nothing is drawn), queueing a command only when there is one.
fn drop_debug_bind_group(commands: &mut Commands, existing: Option<&DebugTextureBindGroup>) {
    if existing.is_some() {
        commands.remove_resource::<DebugTextureBindGroup>();
    }
}

/// Writes the uniform and binds the chosen texture, the h₀ buffer and the image: only when one
/// of them changes (a frame that shows the same texture the same way writes nothing). Runs after
/// the step plan, whose [`OceanSimulationStatus`] says whether the outputs are the current sea's.
#[expect(
    clippy::too_many_arguments,
    reason = "a prepare system takes what it binds"
)]
fn prepare_debug_texture(
    mut commands: Commands,
    debug: Option<Res<OceanDebugTexture>>,
    outputs: Option<Res<OceanGpuOutputs>>,
    status: Option<Res<OceanSimulationStatus>>,
    pipeline: Option<Res<DebugTexturePipeline>>,
    gpu_images: Res<RenderAssets<GpuImage>>,
    cache: Res<PipelineCache>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    existing: Option<ResMut<DebugTextureBindGroup>>,
) {
    let (Some(debug), Some(outputs), Some(pipeline)) = (debug, outputs, pipeline) else {
        drop_debug_bind_group(&mut commands, existing.as_deref());
        return;
    };
    let request = &*debug;
    let images = &outputs.images;
    // The outputs exist for the extracted sea's buffers and textures; their fields are that
    // sea's once the plan says so (nonzero revision).
    if !request.enabled
        || status.is_none_or(|status| status.sea_revision == 0)
        || request.cascade >= images.cascades
    {
        drop_debug_bind_group(&mut commands, existing.as_deref());
        return;
    }
    let source = match request.source {
        OceanDebugSource::Displacement | OceanDebugSource::InitialSpectrum => &outputs.displacement,
        OceanDebugSource::Derivatives => &outputs.derivatives,
        OceanDebugSource::Foam => &outputs.foam,
    };
    let Some(target) = gpu_images.get(&request.image) else {
        drop_debug_bind_group(&mut commands, existing.as_deref());
        return;
    };
    let n = request.source.size(images);
    if target.texture_descriptor.size.width != n {
        drop_debug_bind_group(&mut commands, existing.as_deref());
        return;
    }
    let value = GpuDebugTexture {
        n,
        cascade: request.source.layer(request.cascade),
        channel: request.channel.min(3),
        mode: if request.source == OceanDebugSource::InitialSpectrum {
            MODE_SPECTRUM
        } else {
            MODE_TEXTURE
        },
        offset: request.offset,
        scale: request.scale,
    };
    let key = (
        source.id(),
        outputs.initial_spectrum.id(),
        target.texture_view.id(),
    );
    if let Some(mut existing) = existing
        && existing.key == key
        && existing.n == n
    {
        // The same bindings: write the uniform only when it changes.
        if *existing.uniform.get() != value {
            existing.uniform.set(value);
            existing.uniform.write_buffer(&device, &queue);
        }
        return;
    }
    let mut uniform = UniformBuffer::from(value);
    uniform.write_buffer(&device, &queue);
    let Some(binding) = uniform.binding() else {
        return;
    };
    let bind_group = device.create_bind_group(
        "ocean_debug_texture",
        &cache.get_bind_group_layout(&pipeline.layout),
        &BindGroupEntries::sequential((
            binding,
            source,
            outputs.initial_spectrum.as_entire_binding(),
            &target.texture_view,
        )),
    );
    commands.insert_resource(DebugTextureBindGroup {
        bind_group,
        n,
        uniform,
        key,
    });
}

/// Draws the debug texture (after the simulation, before the cameras).
fn draw_debug_texture(
    mut ctx: RenderContext,
    bind_group: Option<Res<DebugTextureBindGroup>>,
    pipeline: Option<Res<DebugTexturePipeline>>,
    cache: Res<PipelineCache>,
) {
    let (Some(bind_group), Some(pipeline)) = (bind_group, pipeline) else {
        return;
    };
    let Some(compute) = cache.get_compute_pipeline(pipeline.pipeline) else {
        return;
    };
    let groups = bind_group.n.div_ceil(DEBUG_WORKGROUP_SIZE);
    let mut pass = ctx
        .command_encoder()
        .begin_compute_pass(&ComputePassDescriptor {
            label: Some("ocean/debug_texture"),
            timestamp_writes: None,
        });
    pass.set_pipeline(compute);
    pass.set_bind_group(0, &bind_group.bind_group, &[]);
    pass.dispatch_workgroups(groups, groups, 1);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_diverging_map_runs_blue_white_red() {
        let close = |a: [f32; 3], b: [f32; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6);
        assert!(close(diverging(0.0), [0.10, 0.25, 0.85]));
        assert!(close(diverging(0.5), [1.0; 3]));
        assert!(close(diverging(1.0), [0.85, 0.15, 0.10]));
        assert_eq!(diverging(-3.0), diverging(0.0));
        // Monotone in red from the blue end to the middle, in blue from the middle to the red end.
        for i in 0..50 {
            let (a, b) = (i as f32 / 100.0, (i + 1) as f32 / 100.0);
            assert!(diverging(b)[0] >= diverging(a)[0]);
            assert!(diverging(b + 0.5)[2] <= diverging(a + 0.5)[2]);
        }
    }

    #[test]
    fn validation_clamps_scale_and_offset_into_their_ranges() {
        let mut debug = OceanDebugTexture::default();
        assert!(debug.validate().is_empty());
        assert_eq!(OceanDebugTexture::RANGES[0].field, "scale");
        assert_eq!(OceanDebugTexture::RANGES[1].field, "offset");
        debug.scale = 0.0;
        debug.offset = f32::NAN;
        let warnings = debug.validate();
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings.iter().all(|w| w.owner == "OceanDebugTexture"));
        assert_eq!(debug.scale, ranges::DEBUG_SCALE.min);
        assert_eq!(debug.offset, ranges::DEBUG_OFFSET.default);
        assert!(debug.validate().is_empty());
    }

    #[test]
    fn default_ranges_are_finite_and_positive() {
        for source in OceanDebugSource::ALL {
            for channel in 0..source.channels().len() as u32 {
                for hs in [0.0, f32::NAN, 0.3, 12.0] {
                    let (offset, scale) = source.default_range(channel, hs);
                    assert!(
                        offset.is_finite() && scale > 0.0,
                        "{source:?} {channel} {hs}"
                    );
                }
            }
        }
    }
}
