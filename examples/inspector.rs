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

#[cfg(test)]
mod tests {
    //! The app of this example run headless on the GPU (lavapipe in CI) under a watchdog: the
    //! world inspector and the ocean's panel are laid out in the one egui context and drawn on
    //! top of the rendered frame (this example is a test target: `cargo test --example
    //! inspector`).

    use std::{any::TypeId, sync::atomic::Ordering, time::Duration};

    use bevy::camera::Hdr;
    use bevy_egui::{EguiContext, PrimaryEguiContext, egui};
    use bevy_ocean::headless;

    use super::*;

    /// The scene headless: the surface, and an HDR camera (as the atmosphere makes the example's,
    /// so that tonemapping runs as a pass) drawing into the screenshot target under the
    /// material's own sky (Bevy's atmosphere crashes lavapipe, see the README).
    fn headless_scene(mut commands: Commands, target: Res<headless::OceanScreenshotTarget>) {
        commands.spawn(OceanSurface::default());
        commands.spawn((
            Camera3d::default(),
            Hdr,
            Exposure { ev100: 13.0 },
            target.render_target(),
            Transform::from_xyz(0.0, 6.0, 0.0).looking_to(Vec3::new(1.0, -0.12, 0.3), Vec3::Y),
        ));
    }

    #[test]
    fn the_inspector_and_the_ocean_panel_draw_in_one_egui_context() {
        // Lavapipe renders such a frame in seconds on two cores; a hung run never ends.
        const LIMIT: Duration = Duration::from_secs(600);
        const FRAMES: u32 = 6;
        let watchdog = headless::Watchdog::start(LIMIT, |frame| {
            format!("inspector: not done after {LIMIT:?} (frame {frame}): a frame hangs")
        });
        // One bevy_egui: the inspector's is bevy_ocean's (two copies are two types).
        assert_eq!(
            TypeId::of::<bevy_inspector_egui::bevy_egui::EguiContext>(),
            TypeId::of::<EguiContext>(),
            "two bevy_egui in one app: bevy-inspector-egui's is not bevy_ocean's"
        );

        let path =
            std::env::temp_dir().join(format!("bevy_ocean_inspector_{}.png", std::process::id()));
        let mut app = App::new();
        headless::add_headless_plugins(&mut app, 1.0 / 60.0);
        headless::add_screenshot_target(&mut app, UVec2::new(640, 360));
        app.add_plugins(inspector_plugins)
            .add_systems(Startup, headless_scene);
        watchdog.count_frames(&mut app);
        let run = headless::HeadlessRun {
            frames: FRAMES,
            screenshot: Some(path.clone()),
            ..default()
        };
        run.run(&mut app).unwrap();
        assert_eq!(watchdog.progress().load(Ordering::SeqCst), FRAMES);
        let image = image::open(&path).expect("the screenshot").to_rgba8();
        let _ = std::fs::remove_file(&path);

        let world = app.world_mut();
        let mut contexts = world.query::<(&mut EguiContext, Has<PrimaryEguiContext>)>();
        assert_eq!(contexts.iter(world).count(), 1, "not one egui context");
        let (mut context, primary) = contexts.single_mut(world).unwrap();
        assert!(primary, "the one egui context is not the primary one");
        let ctx = context.get_mut().clone();
        let screen = ctx.content_rect();
        assert_eq!(
            (screen.width(), screen.height()),
            (640.0, 360.0),
            "egui's screen is not the image"
        );
        let fill = ctx.global_style().visuals.window_fill;
        for title in ["World Inspector", "Ocean"] {
            // An egui window is the area of its title's id, on the middle layer.
            let id = egui::Id::new(title);
            let layer = egui::LayerId::new(egui::Order::Middle, id);
            let (shown, rect) =
                ctx.memory(|m| (m.areas().visible_last_frame(&layer), m.area_rect(id)));
            assert!(shown, "no {title:?} window in the last frame");
            let rect = rect
                .unwrap_or_else(|| panic!("no {title:?} window in the context"))
                .intersect(screen)
                .shrink(6.0);
            assert!(
                rect.width() > 50.0 && rect.height() > 50.0,
                "the {title:?} window on screen is {rect:?}"
            );
            // Drawn over the frame: most of the window is its fill colour (the rest is text and
            // widgets), which the sea and the sky are not.
            let (mut filled, mut pixels) = (0u32, 0u32);
            for y in rect.min.y as u32..rect.max.y as u32 {
                for x in rect.min.x as u32..rect.max.x as u32 {
                    let p = image.get_pixel(x, y);
                    let near = |a: u8, b: u8| a.abs_diff(b) <= 6;
                    filled += u32::from(
                        near(p[0], fill.r()) && near(p[1], fill.g()) && near(p[2], fill.b()),
                    );
                    pixels += 1;
                }
            }
            let fraction = f64::from(filled) / f64::from(pixels);
            assert!(
                fraction > 0.3,
                "the {title:?} window is not drawn: {:.0} % of {rect:?} has its fill {fill:?}",
                100.0 * fraction
            );
        }
        drop(watchdog);
    }
}
