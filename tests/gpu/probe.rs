//! A compute "probe": runs a test shader every frame that writes one rgba32float storage texture
//! array (binding 0), so WGSL libraries can be evaluated on the GPU and compared with their Rust
//! mirrors. Dispatch: 8×8 workgroups over width × height, one z per layer.

use bevy::{
    asset::RenderAssetUsages,
    core_pipeline::schedule::camera_driver,
    prelude::*,
    render::{
        Render, RenderApp, RenderStartup, RenderSystems,
        render_asset::RenderAssets,
        render_resource::{binding_types::texture_storage_2d_array, *},
        renderer::{RenderContext, RenderDevice, RenderGraph},
        texture::GpuImage,
    },
    shader::ShaderDefVal,
};

/// Workgroup edge of probe shaders (`@workgroup_size(8, 8, 1)`).
pub const PROBE_WORKGROUP: u32 = 8;

/// What a probe runs and where it writes.
#[derive(Resource, Clone)]
pub struct Probe {
    /// The output texture (rgba32float, `size` texels, every layer).
    pub output: Handle<Image>,
    shader: Handle<Shader>,
    shader_defs: Vec<ShaderDefVal>,
    size: Extent3d,
}

/// Adds a probe running `source` (entry point `main`) to the app; returns its output handle.
pub fn add_probe(
    app: &mut App,
    source: &'static str,
    path: &'static str,
    shader_defs: Vec<ShaderDefVal>,
    size: Extent3d,
) -> Handle<Image> {
    let shader = app
        .world_mut()
        .resource_mut::<Assets<Shader>>()
        .add(Shader::from_wgsl(source, path));
    let mut image = Image::new_uninit(
        size,
        TextureDimension::D2,
        TextureFormat::Rgba32Float,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_descriptor.usage |= TextureUsages::STORAGE_BINDING | TextureUsages::COPY_SRC;
    image.texture_view_descriptor = Some(TextureViewDescriptor {
        dimension: Some(TextureViewDimension::D2Array),
        ..default()
    });
    let output = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    let probe = Probe {
        output: output.clone(),
        shader,
        shader_defs,
        size,
    };
    app.sub_app_mut(RenderApp)
        .insert_resource(probe)
        .add_systems(RenderStartup, init_probe)
        .add_systems(
            Render,
            prepare_probe.in_set(RenderSystems::PrepareBindGroups),
        )
        .add_systems(RenderGraph, run_probe.before(camera_driver));
    output
}

#[derive(Resource)]
struct ProbePipeline {
    layout: BindGroupLayoutDescriptor,
    pipeline: CachedComputePipelineId,
}

#[derive(Resource)]
struct ProbeBindGroup(BindGroup);

fn init_probe(mut commands: Commands, probe: Res<Probe>, cache: Res<PipelineCache>) {
    let layout = BindGroupLayoutDescriptor::new(
        "probe",
        &BindGroupLayoutEntries::single(
            ShaderStages::COMPUTE,
            texture_storage_2d_array(TextureFormat::Rgba32Float, StorageTextureAccess::WriteOnly),
        ),
    );
    let pipeline = cache.queue_compute_pipeline(ComputePipelineDescriptor {
        label: Some("probe".into()),
        layout: vec![layout.clone()],
        shader: probe.shader.clone(),
        shader_defs: probe.shader_defs.clone(),
        entry_point: Some("main".into()),
        ..default()
    });
    commands.insert_resource(ProbePipeline { layout, pipeline });
}

fn prepare_probe(
    mut commands: Commands,
    probe: Res<Probe>,
    pipeline: Res<ProbePipeline>,
    cache: Res<PipelineCache>,
    images: Res<RenderAssets<GpuImage>>,
    device: Res<RenderDevice>,
) {
    let Some(output) = images.get(&probe.output) else {
        return;
    };
    let group = device.create_bind_group(
        "probe",
        &cache.get_bind_group_layout(&pipeline.layout),
        &BindGroupEntries::single(&output.texture_view),
    );
    commands.insert_resource(ProbeBindGroup(group));
}

fn run_probe(
    mut ctx: RenderContext,
    probe: Res<Probe>,
    pipeline: Res<ProbePipeline>,
    cache: Res<PipelineCache>,
    group: Option<Res<ProbeBindGroup>>,
) {
    let (Some(compute), Some(group)) = (cache.get_compute_pipeline(pipeline.pipeline), group)
    else {
        return;
    };
    let mut pass = ctx
        .command_encoder()
        .begin_compute_pass(&ComputePassDescriptor {
            label: Some("probe"),
            ..default()
        });
    pass.set_pipeline(compute);
    pass.set_bind_group(0, &group.0, &[]);
    pass.dispatch_workgroups(
        probe.size.width.div_ceil(PROBE_WORKGROUP),
        probe.size.height.div_ceil(PROBE_WORKGROUP),
        probe.size.depth_or_array_layers,
    );
}
