//! The spray's bevy_hanabi effect (feature `spray`) against the plan it is handed: a fixed plan
//! of two launch sites, seen from straight above, draws its particles around the two sites
//! only, in the proportion of their counts (9:3 per frame): each particle takes its site's slot
//! on the GPU.

use bevy::{camera::ScalingMode, core_pipeline::tonemapping::Tonemapping, prelude::*};
use bevy_hanabi::{EffectSystems, HanabiPlugin};
use bevy_ocean::{
    headless::{OceanScreenshotTarget, add_screenshot_target},
    spray::{
        OceanSpray, OceanSprayPlan, OceanSpraySite, OceanSprayStats,
        hanabi::{emit_ocean_spray, sync_ocean_spray_effect},
    },
};

use bevy_ocean_dev::harness::GpuApp;

/// Pixels per side of the target; metres per side of the view.
const SIZE: u32 = 256;
const VIEW: f32 = 64.0;

/// The two sites: (x, count per frame).
const SITES: [(f32, u32); 2] = [(-14.0, 9), (14.0, 3)];
/// The camera, straight above the origin.
const EYE: Vec3 = Vec3::new(0.0, 50.0, 0.0);
/// The spread of a site's particles, m.
const SPACING: f32 = 16.0;

#[test]
fn the_effect_draws_each_site_s_particles_around_it() {
    let mut image = None;
    let mut app = GpuApp::new(|app| {
        app.add_plugins(HanabiPlugin)
            .insert_resource(OceanSpray {
                size: 0.3,
                opacity: 1.0,
                drag: 0.0,
                lift: 0.0,
                ..default()
            })
            .insert_resource(OceanSprayPlan {
                sites: SITES
                    .map(|(x, count)| OceanSpraySite {
                        position: Vec3::new(x, 0.0, 0.0),
                        // Up and back down in 0.8 s.
                        velocity: Vec3::Y * 4.0,
                        count,
                    })
                    .to_vec(),
                total: SITES.iter().map(|s| s.1).sum(),
                spacing: SPACING,
                wind: Vec3::ZERO,
                gravity: 9.81,
                camera: EYE,
                // White at full opacity (no tonemapping).
                light: Vec4::ONE,
            })
            .init_resource::<OceanSprayStats>()
            .add_systems(
                PostUpdate,
                (sync_ocean_spray_effect, emit_ocean_spray)
                    .chain()
                    .after(EffectSystems::TickSpawners),
            );
        add_screenshot_target(app, UVec2::splat(SIZE));
        let target = app.world().resource::<OceanScreenshotTarget>().clone();
        image = Some(target.0.clone());
        app.world_mut().spawn((
            Camera3d::default(),
            Camera {
                clear_color: ClearColorConfig::Custom(Color::BLACK),
                ..default()
            },
            Projection::Orthographic(OrthographicProjection {
                scaling_mode: ScalingMode::Fixed {
                    width: VIEW,
                    height: VIEW,
                },
                ..OrthographicProjection::default_3d()
            }),
            Tonemapping::None,
            target.render_target(),
            Transform::from_translation(EYE).looking_at(Vec3::ZERO, Vec3::Z),
            Msaa::Off,
        ));
    });
    app.step(90);
    let stats = *app.app.world().resource::<OceanSprayStats>();
    assert!(stats.emitted > 500, "{stats:?}");
    let image = app.read_rgba8(image.as_ref().unwrap());
    // Lit pixels by side, and those farther from both sites than their spread allows.
    let metres = |p: u32| (p as f32 + 0.5) / SIZE as f32 * VIEW - VIEW / 2.0;
    let (mut strong, mut weak, mut astray) = (0u32, 0u32, 0u32);
    for y in 0..SIZE {
        for x in 0..SIZE {
            let [r, g, b, _] = image.get(x, y);
            if u32::from(r) + u32::from(g) + u32::from(b) < 90 {
                continue;
            }
            let (u, v) = (metres(x), metres(y));
            let near = SITES
                .iter()
                .any(|&(sx, _)| (u.abs() - sx.abs()).abs() < SPACING && v.abs() < SPACING);
            // (The spread is ±half the spacing, the scatter a few decimetres more.)
            if !near {
                astray += 1;
            }
            // Looking down with +Z up the image, world +X is the image's left: the 3-count site.
            if u < 0.0 {
                weak += 1;
            } else {
                strong += 1;
            }
        }
    }
    println!(
        "spray effect: {strong} lit pixels at the 9-count site, {weak} at the 3-count site, \
         {astray} astray; {stats:?}"
    );
    assert!(weak > 50, "the 3-count site drew {weak} pixels");
    // About 430 and 140 particles alive over 16 × 16 m each, a pixel or so apiece: few overlap.
    let ratio = f64::from(strong) / f64::from(weak);
    assert!(
        (2.3..3.8).contains(&ratio),
        "lit pixels {strong}:{weak}, counts 9:3"
    );
    assert!(
        astray * 50 <= strong + weak,
        "{astray} pixels away from the sites"
    );
}
