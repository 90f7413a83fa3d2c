//! What the examples' headless modes share: Bevy's plugins with the renderer and no window,
//! stepped by hand with a fixed time step. Included with `#[path]`; not an example itself.

use std::time::Duration;

use bevy::{
    app::PluginsState,
    prelude::*,
    render::{RenderPlugin, pipelined_rendering::PipelinedRenderingPlugin},
    time::TimeUpdateStrategy,
    window::ExitCondition,
    winit::WinitPlugin,
};

/// Adds Bevy's default plugins without a window or winit, with synchronous pipeline compilation
/// and the render world run inside `App::update` (so a frame's GPU work is queued when it
/// returns), and a fixed time step of `dt` seconds.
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
