//! Tests of the harness itself: adapter choice, frame stepping with a fixed time step, compute in
//! the `RenderGraph` schedule, readback of every layer of 2D-array textures in two float formats,
//! and readback of a camera's render target.

use std::time::Duration;

use bevy::{
    asset::RenderAssetUsages,
    camera::{ClearColorConfig, RenderTarget},
    core_pipeline::{
        schedule::camera_driver,
        tonemapping::{DebandDither, Tonemapping},
    },
    prelude::*,
    render::{
        Render, RenderApp, RenderStartup, RenderSystems,
        extract_resource::{ExtractResource, ExtractResourcePlugin},
        render_asset::RenderAssets,
        render_resource::{
            binding_types::{texture_storage_2d_array, uniform_buffer},
            *,
        },
        renderer::{RenderContext, RenderDevice, RenderGraph, RenderQueue},
        texture::GpuImage,
        view::Msaa,
    },
    shader::ShaderDefVal,
};

use bevy_ocean_dev::harness::{GpuApp, GpuAppOptions, chosen_adapter, f16_to_f32};

/// Workgroup edge of the pattern shader; handed to WGSL as the `WORKGROUP_SIZE` shader def.
const WORKGROUP_SIZE: u32 = 8;
/// Deliberately not multiples of the workgroup size, and not square, to catch swapped axes and
/// missing bounds checks.
const PATTERN_SIZE: Extent3d = Extent3d {
    width: 20,
    height: 11,
    depth_or_array_layers: 3,
};

#[test]
fn f16_decoding_is_exact() {
    assert_eq!(f16_to_f32(0x0000), 0.0);
    assert_eq!(f16_to_f32(0x3c00), 1.0);
    assert_eq!(f16_to_f32(0xc000), -2.0);
    assert_eq!(f16_to_f32(0x3555), 0.333_251_95);
    assert_eq!(f16_to_f32(0x7bff), 65504.0);
    assert_eq!(f16_to_f32(0x0001), 2f32.powi(-24));
    assert_eq!(f16_to_f32(0x8001), -(2f32.powi(-24)));
    assert_eq!(f16_to_f32(0x03ff), 1023.0 * 2f32.powi(-24));
    assert_eq!(f16_to_f32(0x7c00), f32::INFINITY);
    assert_eq!(f16_to_f32(0xfc00), f32::NEG_INFINITY);
    assert!(f16_to_f32(0x7e00).is_nan());
}

#[test]
fn render_world_uses_the_chosen_adapter() {
    let chosen = chosen_adapter();
    let app = GpuApp::new(|_| {});
    let info = app.adapter_info();
    assert_eq!(info.name, chosen.name);
    assert_eq!(info.backend, wgpu::Backend::Vulkan);
    eprintln!(
        "GPU tests run on {} ({:?}, {})",
        chosen.name, chosen.device_type, chosen.driver
    );
}

/// Many apps in one process, one after another, all render: they share one device instead of
/// each creating its own (an NVIDIA driver ran out of devices after about 19 of them).
#[test]
fn many_apps_in_one_process_share_one_device() {
    let first = GpuApp::new(|_| {});
    let device = first
        .render_world()
        .resource::<bevy::render::renderer::RenderDevice>()
        .wgpu_device()
        .clone();
    drop(first);
    for i in 0..25 {
        let mut app = GpuApp::new(|_| {});
        app.step(1);
        let same = app
            .render_world()
            .resource::<bevy::render::renderer::RenderDevice>()
            .wgpu_device()
            == &device;
        assert!(same, "app {i} has a device of its own");
    }
}

// ---------------------------------------------------------------------------------------------
// Compute: a pattern written into every layer of two storage texture arrays.

#[derive(Resource, Clone)]
struct PatternImages {
    f32_array: Handle<Image>,
    f16_array: Handle<Image>,
    shader: Handle<Shader>,
}

#[derive(Resource, Clone, Default, ExtractResource, ShaderType)]
struct PatternParams {
    elapsed: f32,
    frame: u32,
}

#[derive(Resource)]
struct PatternPipeline {
    layout: BindGroupLayoutDescriptor,
    pipeline: CachedComputePipelineId,
}

#[derive(Resource, Default)]
struct PatternUniform(UniformBuffer<PatternParams>);

#[derive(Resource)]
struct PatternBindGroup(BindGroup);

/// Writes the pattern into `PatternImages` every frame (handles known at build time, so the
/// render world has them from `RenderStartup` on).
struct PatternPlugin(PatternImages);

impl Plugin for PatternPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins(ExtractResourcePlugin::<PatternParams>::default())
            .init_resource::<PatternParams>()
            .add_systems(Update, update_pattern_params);
        app.sub_app_mut(RenderApp)
            .insert_resource(self.0.clone())
            .init_resource::<PatternUniform>()
            .add_systems(RenderStartup, init_pattern_pipeline)
            .add_systems(
                Render,
                prepare_pattern_bind_group.in_set(RenderSystems::PrepareBindGroups),
            )
            .add_systems(RenderGraph, write_pattern.before(camera_driver));
    }
}

fn update_pattern_params(time: Res<Time>, mut params: ResMut<PatternParams>) {
    params.elapsed = time.elapsed_secs();
    params.frame += 1;
}

fn storage_array_image(format: TextureFormat) -> Image {
    let mut image = Image::new_uninit(
        PATTERN_SIZE,
        TextureDimension::D2,
        format,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_descriptor.usage |= TextureUsages::STORAGE_BINDING | TextureUsages::COPY_SRC;
    image.texture_view_descriptor = Some(TextureViewDescriptor {
        dimension: Some(TextureViewDimension::D2Array),
        ..default()
    });
    image
}

fn init_pattern_pipeline(
    mut commands: Commands,
    images: Res<PatternImages>,
    pipeline_cache: Res<PipelineCache>,
) {
    let layout = BindGroupLayoutDescriptor::new(
        "pattern",
        &BindGroupLayoutEntries::sequential(
            ShaderStages::COMPUTE,
            (
                texture_storage_2d_array(
                    TextureFormat::Rgba32Float,
                    StorageTextureAccess::WriteOnly,
                ),
                texture_storage_2d_array(
                    TextureFormat::Rgba16Float,
                    StorageTextureAccess::WriteOnly,
                ),
                uniform_buffer::<PatternParams>(false),
            ),
        ),
    );
    let pipeline = pipeline_cache.queue_compute_pipeline(ComputePipelineDescriptor {
        label: Some("pattern".into()),
        layout: vec![layout.clone()],
        shader: images.shader.clone(),
        shader_defs: vec![ShaderDefVal::UInt("WORKGROUP_SIZE".into(), WORKGROUP_SIZE)],
        entry_point: Some("main".into()),
        ..default()
    });
    commands.insert_resource(PatternPipeline { layout, pipeline });
}

#[expect(
    clippy::too_many_arguments,
    reason = "a prepare system takes what it binds"
)]
fn prepare_pattern_bind_group(
    mut commands: Commands,
    pipeline: Res<PatternPipeline>,
    pipeline_cache: Res<PipelineCache>,
    images: Res<PatternImages>,
    params: Res<PatternParams>,
    gpu_images: Res<RenderAssets<GpuImage>>,
    mut uniform: ResMut<PatternUniform>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let (Some(f32_array), Some(f16_array)) = (
        gpu_images.get(&images.f32_array),
        gpu_images.get(&images.f16_array),
    ) else {
        return;
    };
    uniform.0.set(params.clone());
    uniform.0.write_buffer(&device, &queue);
    let bind_group = device.create_bind_group(
        "pattern",
        &pipeline_cache.get_bind_group_layout(&pipeline.layout),
        &BindGroupEntries::sequential((
            &f32_array.texture_view,
            &f16_array.texture_view,
            &uniform.0,
        )),
    );
    commands.insert_resource(PatternBindGroup(bind_group));
}

fn write_pattern(
    mut render_context: RenderContext,
    pipeline_cache: Res<PipelineCache>,
    pipeline: Res<PatternPipeline>,
    bind_group: Option<Res<PatternBindGroup>>,
) {
    let (Some(compute), Some(bind_group)) = (
        pipeline_cache.get_compute_pipeline(pipeline.pipeline),
        bind_group,
    ) else {
        return;
    };
    let mut pass = render_context
        .command_encoder()
        .begin_compute_pass(&ComputePassDescriptor {
            label: Some("pattern"),
            ..default()
        });
    pass.set_pipeline(compute);
    pass.set_bind_group(0, &bind_group.0, &[]);
    pass.dispatch_workgroups(
        PATTERN_SIZE.width.div_ceil(WORKGROUP_SIZE),
        PATTERN_SIZE.height.div_ceil(WORKGROUP_SIZE),
        PATTERN_SIZE.depth_or_array_layers,
    );
}

#[test]
fn compute_pass_writes_every_layer_of_storage_texture_arrays() {
    let dt = Duration::from_millis(25);
    let mut images = None;
    let mut app = GpuApp::with_options(GpuAppOptions { time_step: dt }, |app| {
        let shader = app
            .world_mut()
            .resource_mut::<Assets<Shader>>()
            .add(Shader::from_wgsl(
                include_str!("shaders/pattern.wgsl"),
                "tests/gpu/shaders/pattern.wgsl",
            ));
        let mut assets = app.world_mut().resource_mut::<Assets<Image>>();
        let pattern = PatternImages {
            f32_array: assets.add(storage_array_image(TextureFormat::Rgba32Float)),
            f16_array: assets.add(storage_array_image(TextureFormat::Rgba16Float)),
            shader,
        };
        images = Some(pattern.clone());
        app.add_plugins(PatternPlugin(pattern));
    });
    let images = images.unwrap();

    app.step(3);
    let first = app.read_texture(&images.f32_array);
    let time_first = app.app.world().resource::<Time>().elapsed_secs();
    app.step(4);
    let f32_data = app.read_texture(&images.f32_array);
    let f16_data = app.read_texture(&images.f16_array);
    let time_now = app.app.world().resource::<Time>().elapsed_secs();

    for data in [&first, &f32_data, &f16_data] {
        assert_eq!(
            (data.width, data.height, data.layers, data.channels),
            (
                PATTERN_SIZE.width,
                PATTERN_SIZE.height,
                PATTERN_SIZE.depth_or_array_layers,
                4
            )
        );
        assert!(data.all_finite());
    }
    let mut checked = 0;
    for layer in 0..PATTERN_SIZE.depth_or_array_layers {
        for y in 0..PATTERN_SIZE.height {
            for x in 0..PATTERN_SIZE.width {
                let (xf, yf, lf) = (x as f32, y as f32, layer as f32);
                let got = |c| f32_data.get(x, y, layer, c);
                assert_eq!(got(0), xf + 100.0 * yf, "f32 r at ({x}, {y}, {layer})");
                assert_eq!(got(1), lf, "f32 g at ({x}, {y}, {layer})");
                assert_eq!(got(2), time_now, "f32 b (time) at ({x}, {y}, {layer})");
                assert_eq!(got(3), 7.0, "f32 a (frame) at ({x}, {y}, {layer})");
                assert_eq!(first.get(x, y, layer, 3), 3.0);
                let expected_f16 = [0.125 * xf, 0.125 * yf, lf + 0.5, -1.0 - xf - yf];
                for (c, expected) in expected_f16.into_iter().enumerate() {
                    assert_eq!(
                        f16_data.get(x, y, layer, c as u32),
                        expected,
                        "f16 channel {c} at ({x}, {y}, {layer})"
                    );
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 20 * 11 * 3);
    // The fixed time step: four steps between the readbacks advance simulated time by 4·dt.
    let advanced = f64::from(time_now - time_first);
    assert!(
        (advanced - 4.0 * dt.as_secs_f64()).abs() < 1e-6,
        "time advanced {advanced} s in 4 steps of {dt:?}"
    );
    assert_eq!(first.get(0, 0, 0, 2), time_first);
}

// ---------------------------------------------------------------------------------------------
// Render targets: a camera clears an image to a known colour, read back as RGBA8.

#[test]
fn camera_render_target_reads_back_as_rgba8() {
    let mut target = None;
    let mut app = GpuApp::new(|app| {
        let mut image = Image::new_uninit(
            Extent3d {
                width: 32,
                height: 16,
                depth_or_array_layers: 1,
            },
            TextureDimension::D2,
            TextureFormat::Rgba8UnormSrgb,
            RenderAssetUsages::RENDER_WORLD,
        );
        image.texture_descriptor.usage |=
            TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
        let handle = app.world_mut().resource_mut::<Assets<Image>>().add(image);
        target = Some(handle.clone());
        app.world_mut().spawn((
            Camera3d::default(),
            Camera {
                clear_color: ClearColorConfig::Custom(Color::srgb(1.0, 0.5, 0.0)),
                ..default()
            },
            RenderTarget::Image(handle.into()),
            Tonemapping::None,
            DebandDither::Disabled,
            Msaa::Off,
        ));
    });
    let target = target.unwrap();
    app.step(2);
    let image = app.read_rgba8(&target);
    assert_eq!((image.width, image.height), (32, 16));
    for (i, pixel) in image.pixels.iter().enumerate() {
        let expected = [255, 128, 0, 255];
        let close = pixel
            .iter()
            .zip(expected)
            .all(|(&a, b)| (i32::from(a) - b).abs() <= 1);
        assert!(close, "pixel {i}: {pixel:?}, expected {expected:?}");
    }
}
