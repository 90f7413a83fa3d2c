//! The ocean's panel beside bevy-inspector-egui's world inspector, in one app with one
//! `bevy_egui`: what a game that already uses the inspector (or bevy_panorbit_camera, which
//! needs the same bevy_egui 0.40) gets when it adds [`OceanEguiPlugin`].
//!
//! `cargo run --release --example inspector`
//!
//! bevy_ocean accepts bevy_egui 0.40 to 0.42. Cargo may still pick 0.42 for bevy_ocean and 0.40
//! for the inspector, two copies that do not share a context; `cargo tree -d -i bevy_egui`
//! shows it, and `cargo update -p bevy_egui@0.42.0 --precise 0.40.1` makes them one.

use bevy::{camera::Exposure, light::light_consts::lux, prelude::*};
use bevy_inspector_egui::quick::WorldInspectorPlugin;
use bevy_ocean::prelude::*;

fn main() {
    App::new()
        .add_plugins(DefaultPlugins)
        .add_plugins(inspector_plugins)
        .add_systems(Startup, setup)
        .run();
}

/// The ocean, its panel and the world inspector, in the order they need: the inspector checks
/// that `EguiPlugin` is there, which [`OceanEguiPlugin`] adds.
fn inspector_plugins(app: &mut App) {
    app.add_plugins((OceanPlugin, OceanEguiPlugin, WorldInspectorPlugin::new()));
}

fn setup(mut commands: Commands) {
    commands.spawn(OceanSurface::default());
    commands.spawn((
        Camera3d::default(),
        OceanSky::Atmosphere,
        Exposure { ev100: 13.0 },
        Transform::from_xyz(0.0, 6.0, 0.0).looking_to(Vec3::new(1.0, -0.12, 0.3), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: lux::RAW_SUNLIGHT,
            ..default()
        },
        Transform::default().looking_to(Vec3::new(-0.8, -0.35, -0.4), Vec3::Y),
    ));
}
