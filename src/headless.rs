//! Headless apps: the ocean rendered or simulated without a window, stepped by hand with a fixed
//! time step, for tools (bake, screenshots), tests and benchmarks.
//!
//! Takes an `App` and produces one with Bevy's default plugins minus the window and winit,
//! synchronous pipeline compilation and the render world run inside `App::update` (so a frame's
//! GPU work is queued when `update` returns); optionally an RGBA8 render target written to a
//! PNG ([`OceanScreenshotTarget`]); and [`ocean_simulates`], true once the GPU shows the sea of
//! the current settings.

use std::time::Duration;

use bevy::{
    app::PluginsState,
    asset::RenderAssetUsages,
    prelude::*,
    render::{
        RenderApp, RenderPlugin,
        pipelined_rendering::PipelinedRenderingPlugin,
        render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages},
    },
    time::TimeUpdateStrategy,
    window::ExitCondition,
    winit::WinitPlugin,
};

use crate::{readback::read_texture, sea::OceanSea, sim::OceanSimulationStatus};

/// Adds Bevy's default plugins without a window or winit, with synchronous pipeline compilation
/// and the render world run inside `App::update`, and a fixed time step of `dt` seconds.
pub fn add_headless_plugins(app: &mut App, dt: f64) {
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                close_when_requested: false,
                ..default()
            })
            .set(RenderPlugin {
                synchronous_pipeline_compilation: true,
                ..default()
            })
            .disable::<WinitPlugin>()
            .disable::<PipelinedRenderingPlugin>(),
    )
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        dt,
    )));
}

/// Finishes building an app that will be stepped with `App::update` instead of `App::run`.
pub fn finish(app: &mut App) {
    while app.plugins_state() == PluginsState::Adding {
        bevy::tasks::tick_global_task_pools_on_main_thread();
    }
    app.finish();
    app.cleanup();
}

/// Whether the GPU simulates the app's current sea: its spectrum is computed and its fields are
/// written from this frame on (false while shaders load, or without a GPU).
pub fn ocean_simulates(app: &App) -> bool {
    let Some(sea) = app.world().get_resource::<OceanSea>() else {
        return false;
    };
    app.get_sub_app(RenderApp)
        .and_then(|render| render.world().get_resource::<OceanSimulationStatus>())
        .is_some_and(|status| status.simulates(sea))
}

/// Steps `app` until [`ocean_simulates`], at most `max_frames` frames; the error is one line.
pub fn wait_for_ocean(app: &mut App, max_frames: u32) -> Result<u32, String> {
    for frame in 0..max_frames {
        if ocean_simulates(app) {
            return Ok(frame);
        }
        app.update();
    }
    if ocean_simulates(app) {
        return Ok(max_frames);
    }
    Err(format!(
        "the simulation did not start within {max_frames} frames: is there a Vulkan, Metal or \
         DX12 GPU?"
    ))
}

/// The image a headless camera renders into (`Camera::target`).
#[derive(Resource, Clone, Debug)]
pub struct OceanScreenshotTarget(pub Handle<Image>);

/// Adds an RGBA8 sRGB render target of `size` pixels as the [`OceanScreenshotTarget`] resource.
pub fn add_screenshot_target(app: &mut App, size: UVec2) {
    let mut image = Image::new_uninit(
        Extent3d {
            width: size.x,
            height: size.y,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_descriptor.usage |= TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
    let target = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    app.insert_resource(OceanScreenshotTarget(target));
}

/// Reads the [`OceanScreenshotTarget`] back and writes it to `path` as a PNG.
pub fn save_screenshot(app: &App, path: &std::path::Path) -> Result<(), String> {
    let target = &app
        .world()
        .get_resource::<OceanScreenshotTarget>()
        .ok_or("the app has no OceanScreenshotTarget")?
        .0;
    let data = read_texture(app.sub_app(RenderApp).world(), target, 0)?;
    let bytes: Vec<u8> = data
        .layer(0)
        .iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    image::save_buffer(
        path,
        &bytes,
        data.width,
        data.height,
        image::ColorType::Rgba8,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}
