//! The least code a game needs for an ocean: the plugin, the surface, a camera with a sky,
//! and a sun.
//!
//! `cargo run --release --example minimal`

use bevy::{camera::Exposure, light::light_consts::lux, prelude::*};
use bevy_ocean::prelude::*;

fn main() {
    App::new()
        .add_plugins((DefaultPlugins, OceanPlugin))
        .add_systems(Startup, setup)
        .run();
}

fn setup(mut commands: Commands) {
    // The sea surface, to the horizon, with the default material and settings.
    commands.spawn(OceanSurface::default());
    commands.spawn((
        Camera3d::default(),
        // Bevy's atmosphere: the sky, and what the water reflects.
        OceanSky::Atmosphere,
        // The atmosphere expects the raw sun below and a matching exposure.
        Exposure { ev100: 13.0 },
        Transform::from_xyz(0.0, 4.0, 0.0).looking_to(Vec3::new(1.0, -0.1, 0.3), Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: lux::RAW_SUNLIGHT,
            ..default()
        },
        Transform::default().looking_to(Vec3::new(-0.8, -0.35, -0.4), Vec3::Y),
    ));
}
