//! The scene around the ocean: [`Scene`] (time of day, exposure, tonemapping, bloom, fog),
//! edited in the "Scene" window and applied to the sun and the camera; [`setup`] spawns them.

use std::f32::consts::PI;

use bevy::{
    camera::Exposure,
    core_pipeline::tonemapping::Tonemapping,
    light::light_consts::lux,
    pbr::{DistanceFog, FogFalloff},
    post_process::bloom::Bloom,
    prelude::*,
};
use bevy_egui::{EguiContexts, egui};
use bevy_ocean::{headless, prelude::*};

use crate::{
    camera::PanOrbit,
    sky::StartSky,
    views::{self, DemoViews, PictureInPicture, Player},
};

/// The scene around the ocean, edited in the "Scene" window.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Scene {
    /// Local solar time, hours, in [4.5, 19.5] (sunrise about 6, sunset about 18).
    pub time_of_day: f32,
    /// Highest sun elevation (at noon), degrees, in [5, 90].
    pub noon_elevation: f32,
    /// Camera exposure, EV100, in [8, 16].
    pub exposure: f32,
    /// The tonemapper.
    pub tonemapping: Tonemapping,
    /// Bloom on.
    pub bloom: bool,
    /// Bloom intensity, in [0, 1].
    pub bloom_intensity: f32,
    /// Distance fog on.
    pub fog: bool,
    /// Fog visibility (distance at which contrast falls to 5 %), m, in [100, 1 000 000].
    pub fog_visibility: f32,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            time_of_day: 16.5,
            noon_elevation: 60.0,
            exposure: 13.0,
            tonemapping: Tonemapping::AgX,
            bloom: true,
            bloom_intensity: 0.15,
            fog: true,
            fog_visibility: 60_000.0,
        }
    }
}

impl Scene {
    /// Direction toward the sun: it rises in the east (+X), culminates in the south (−Z) at
    /// `noon_elevation` and sets in the west, below the horizon outside 6–18 h.
    pub fn sun_direction(&self) -> Vec3 {
        let hour_angle = (self.time_of_day - 12.0) / 12.0 * PI;
        let elevation = (self.noon_elevation.to_radians().sin() * hour_angle.cos()).asin();
        let azimuth = hour_angle; // 0 at noon (south), −π/2 in the morning (east).
        Vec3::new(
            -azimuth.sin() * elevation.cos(),
            elevation.sin(),
            -azimuth.cos() * elevation.cos(),
        )
        .normalize()
    }
}

/// The sun.
#[derive(Component)]
pub struct Sun;

/// Spawns the surface (with the ocean), the camera (into the screenshot target when headless)
/// and the sun.
pub fn setup(
    mut commands: Commands,
    headless: Option<Res<headless::OceanScreenshotTarget>>,
    scene: Res<Scene>,
    sky: Res<StartSky>,
    ocean: Option<Res<OceanSea>>,
    views: Res<DemoViews>,
    mut images: ResMut<Assets<Image>>,
) {
    // Without `OceanPlugin` (`--no-ocean`) there is no sea to draw.
    if ocean.is_some() {
        commands.spawn(OceanSurface::default());
    }
    let orbit = PanOrbit {
        focus: Vec3::new(0.0, 0.0, 0.0),
        radius: 30.0,
        yaw: 0.6,
        pitch: 0.12,
    };
    debug!("camera orbit radius {:.2} m", orbit.radius);
    let orbits = [orbit, views::second_player_orbit()];
    for (player, orbit) in orbits.into_iter().take(views.players as usize).enumerate() {
        let mut camera = commands.spawn((
            Camera3d::default(),
            Camera {
                order: player as isize,
                ..default()
            },
            sky.0.clone(),
            Exposure {
                ev100: scene.exposure,
            },
            scene.tonemapping,
            Bloom::NATURAL,
            orbit.transform(),
            orbit,
            Player(player as u32),
            Name::new(format!("player {}", player + 1)),
        ));
        if player == 0 {
            camera.insert(OceanCamera);
        }
        if let Some(headless) = &headless {
            camera.insert(headless.render_target());
        }
    }
    if views.players > 1 {
        let mut ui = commands.spawn(views::ui_camera());
        if let Some(headless) = &headless {
            ui.insert(headless.render_target());
        }
    }
    if views.picture_in_picture {
        commands.spawn((views::picture_camera(&mut images, &scene), sky.0.clone()));
    }
    commands.spawn((
        Sun,
        DirectionalLight {
            illuminance: lux::RAW_SUNLIGHT,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::default().looking_to(-scene.sun_direction(), Vec3::Y),
    ));
}

/// The "Scene" window.
pub fn scene_window(mut contexts: EguiContexts, mut scene: ResMut<Scene>) -> Result {
    let ctx = contexts.ctx_mut()?;
    let mut edited = scene.clone();
    egui::Window::new("Scene")
        .default_open(false)
        .anchor(egui::Align2::RIGHT_TOP, [-8.0, 8.0])
        .show(ctx, |ui| {
            ui.add(
                egui::Slider::new(&mut edited.time_of_day, 4.5..=19.5)
                    .text("time of day")
                    .suffix(" h"),
            );
            ui.add(
                egui::Slider::new(&mut edited.noon_elevation, 5.0..=90.0)
                    .text("noon sun elevation")
                    .suffix("°"),
            );
            ui.add(
                egui::Slider::new(&mut edited.exposure, 8.0..=16.0)
                    .text("exposure")
                    .suffix(" EV100"),
            );
            egui::ComboBox::from_label("tonemapping")
                .selected_text(format!("{:?}", edited.tonemapping))
                .show_ui(ui, |ui| {
                    for t in [
                        Tonemapping::None,
                        Tonemapping::Reinhard,
                        Tonemapping::ReinhardLuminance,
                        Tonemapping::AcesFitted,
                        Tonemapping::AgX,
                        Tonemapping::SomewhatBoringDisplayTransform,
                        Tonemapping::TonyMcMapface,
                        Tonemapping::BlenderFilmic,
                        Tonemapping::KhronosPbrNeutral,
                    ] {
                        ui.selectable_value(&mut edited.tonemapping, t, format!("{t:?}"));
                    }
                });
            ui.horizontal(|ui| {
                ui.checkbox(&mut edited.bloom, "bloom");
                ui.add_enabled(
                    edited.bloom,
                    egui::Slider::new(&mut edited.bloom_intensity, 0.0..=1.0),
                );
            });
            ui.horizontal(|ui| {
                ui.checkbox(&mut edited.fog, "fog");
                ui.add_enabled(
                    edited.fog,
                    egui::Slider::new(&mut edited.fog_visibility, 100.0..=1.0e6)
                        .suffix(" m")
                        .logarithmic(true),
                );
            });
        });
    if edited != *scene {
        *scene = edited;
    }
    Ok(())
}

/// The cameras the scene applies to: the players' and the picture in picture's.
type SceneCamera = Or<(With<PanOrbit>, With<PictureInPicture>)>;

/// Applies the scene to the sun and the cameras (the players' and the picture in picture's) when
/// it changes.
pub fn apply_scene(
    scene: Res<Scene>,
    mut commands: Commands,
    mut suns: Query<&mut Transform, With<Sun>>,
    mut cameras: Query<(Entity, &mut Exposure, &mut Tonemapping), SceneCamera>,
) {
    if !scene.is_changed() {
        return;
    }
    for mut sun in &mut suns {
        *sun = Transform::default().looking_to(-scene.sun_direction(), Vec3::Y);
    }
    for (entity, mut exposure, mut tonemapping) in &mut cameras {
        exposure.ev100 = scene.exposure;
        *tonemapping = scene.tonemapping;
        let mut camera = commands.entity(entity);
        if scene.bloom {
            camera.insert(Bloom {
                intensity: scene.bloom_intensity,
                ..Bloom::NATURAL
            });
        } else {
            camera.remove::<Bloom>();
        }
        if scene.fog {
            camera.insert(DistanceFog {
                color: Color::srgb(0.62, 0.70, 0.80),
                falloff: FogFalloff::from_visibility(scene.fog_visibility),
                ..default()
            });
        } else {
            camera.remove::<DistanceFog>();
        }
    }
}

#[cfg(test)]
mod tests {
    //! The sun's path over the day.

    use super::*;

    #[test]
    fn the_sun_rises_culminates_and_sets() {
        let at = |hour: f32| {
            Scene {
                time_of_day: hour,
                ..default()
            }
            .sun_direction()
        };
        let noon = at(12.0);
        assert!((noon.y.asin().to_degrees() - Scene::default().noon_elevation).abs() < 1e-3);
        assert!(
            noon.z < 0.0 && noon.x.abs() < 1e-5,
            "noon sun due south (-Z): {noon}"
        );
        assert!(
            at(6.0).y.abs() < 1e-5 && at(6.0).x > 0.99,
            "sunrise in the east: {}",
            at(6.0)
        );
        assert!(
            at(18.0).y.abs() < 1e-5 && at(18.0).x < -0.99,
            "sunset in the west: {}",
            at(18.0)
        );
        assert!(at(5.0).y < 0.0 && at(19.0).y < 0.0);
        for hour in [4.5, 9.0, 16.5, 19.5] {
            assert!((at(hour).length() - 1.0).abs() < 1e-5);
        }
    }
}
