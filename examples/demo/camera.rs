//! The pan-orbit camera: [`PanOrbit`] and the system that drives it from the mouse, touch
//! pinch and keyboard, keeping the eye above the water.

use bevy::{
    input::{
        gestures::PinchGesture,
        mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll, MouseScrollUnit},
    },
    prelude::*,
};
use bevy_egui::input::EguiWantsInput;
use bevy_ocean::prelude::*;

use crate::views::{Player, PrimaryWindowQuery, player_under_cursor};

/// The orbit camera's state: it looks at `focus` from `radius` metres at `yaw`/`pitch`.
#[derive(Component, Clone, Copy, Debug)]
pub struct PanOrbit {
    /// The point looked at, m.
    pub focus: Vec3,
    /// Distance from the focus, m, in [2, 20 000].
    pub radius: f32,
    /// Rotation about +Y, rad.
    pub yaw: f32,
    /// Angle below the horizontal of the view, rad, in [−0.2, 1.5].
    pub pitch: f32,
}

impl PanOrbit {
    /// The camera's transform: at `radius` from `focus`, looking at it.
    pub fn transform(&self) -> Transform {
        let rotation = Quat::from_euler(EulerRot::YXZ, self.yaw, -self.pitch, 0.0);
        let eye = self.focus + rotation * Vec3::new(0.0, 0.0, self.radius);
        Transform::from_translation(eye).looking_at(self.focus, Vec3::Y)
    }
}

/// Orbit, pan and zoom from the mouse, touch pinch and keyboard, unless egui has the input;
/// the eye stays above the water under it.
#[expect(
    clippy::too_many_arguments,
    reason = "the camera reads every input device and the water under it"
)]
pub fn pan_orbit_camera(
    mut cameras: Query<(&mut PanOrbit, &mut Transform, &Camera, Option<&Player>)>,
    window: PrimaryWindowQuery,
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    mut pinch: MessageReader<PinchGesture>,
    egui_input: Option<Res<EguiWantsInput>>,
    time: Res<Time>,
    mut waves: Option<ResMut<OceanWaves>>,
    origin: Option<Res<OceanOrigin>>,
) {
    let pointer_free = egui_input
        .as_ref()
        .is_none_or(|e| !e.wants_any_pointer_input());
    let keys_free = egui_input
        .as_ref()
        .is_none_or(|e| !e.wants_any_keyboard_input());
    let dt = time.delta_secs();
    let pinched: f32 = pinch.read().map(|p| p.0).sum();
    // In split screen the input drives the player whose half is under the cursor.
    let player = |p: Option<&Player>| p.map_or(0, |p| p.0);
    let active = player_under_cursor(
        window.single().ok(),
        cameras
            .iter()
            .map(|(_, _, camera, p)| (player(p), camera.physical_viewport_rect())),
    );
    for (mut orbit, mut transform, _, p) in &mut cameras {
        let driven = player(p) == active;
        let (pointer_free, keys_free) = (pointer_free && driven, keys_free && driven);
        let mut orbit_delta = Vec2::ZERO;
        let mut pan_delta = Vec2::ZERO;
        let mut zoom = 0.0;
        if pointer_free {
            if buttons.pressed(MouseButton::Left) {
                orbit_delta += motion.delta * 0.005;
            }
            if buttons.pressed(MouseButton::Right) || buttons.pressed(MouseButton::Middle) {
                pan_delta += motion.delta;
            }
            zoom -= match scroll.unit {
                MouseScrollUnit::Line => scroll.delta.y * 0.1,
                MouseScrollUnit::Pixel => scroll.delta.y * 0.002,
            };
            zoom -= pinched;
        }
        if keys_free {
            let axis = |neg: &[KeyCode], pos: &[KeyCode]| {
                let down = |ks: &[KeyCode]| ks.iter().any(|k| keys.pressed(*k));
                f32::from(down(pos)) - f32::from(down(neg))
            };
            orbit_delta += Vec2::new(
                axis(
                    &[KeyCode::ArrowLeft, KeyCode::KeyA],
                    &[KeyCode::ArrowRight, KeyCode::KeyD],
                ),
                axis(
                    &[KeyCode::ArrowUp, KeyCode::KeyW],
                    &[KeyCode::ArrowDown, KeyCode::KeyS],
                ),
            ) * (1.5 * dt);
            zoom += axis(&[KeyCode::KeyQ], &[KeyCode::KeyE]) * 1.5 * dt;
            pan_delta += Vec2::new(
                axis(&[KeyCode::KeyJ], &[KeyCode::KeyL]),
                axis(&[KeyCode::KeyI], &[KeyCode::KeyK]),
            ) * (400.0 * dt);
        }
        orbit.yaw -= orbit_delta.x;
        orbit.pitch = (orbit.pitch + orbit_delta.y).clamp(-0.2, 1.5);
        let radius = (orbit.radius * (1.0 + zoom).clamp(0.5, 2.0)).clamp(2.0, 20_000.0);
        if radius != orbit.radius {
            // What scripts/test-window reads to check the zoom (RUST_LOG=demo=debug).
            debug!("camera orbit radius {radius:.2} m");
            orbit.radius = radius;
        }
        // Pan in the horizontal plane, faster when far.
        let right = Vec3::new(orbit.yaw.cos(), 0.0, -orbit.yaw.sin());
        let forward = Vec3::new(-orbit.yaw.sin(), 0.0, -orbit.yaw.cos());
        let scale = orbit.radius * 0.002;
        orbit.focus += (-pan_delta.x * right + pan_delta.y * forward) * scale;
        let mut next = orbit.transform();
        // Above the water: sample the sea under the eye only when it is close to it (without
        // the ocean, a flat sea at y = 0).
        let eye = next.translation;
        if eye.y < 40.0 {
            let water = waves.as_mut().map_or(0.0, |waves| {
                let origin = origin.as_deref().copied().unwrap_or_default();
                waves.sample(origin.to_sea(eye)).height as f32
            });
            let floor = water + 1.0;
            if eye.y < floor {
                // Raise the eye (the orbit's pitch follows, so it stays consistent).
                let lift = floor - orbit.focus.y;
                orbit.pitch = (lift / orbit.radius)
                    .clamp(-1.0, 1.0)
                    .asin()
                    .max(orbit.pitch);
                next = orbit.transform();
                next.translation.y = next.translation.y.max(floor);
            }
        }
        *transform = next;
    }
}
