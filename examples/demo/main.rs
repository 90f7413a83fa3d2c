//! The ocean demo: the sea to the horizon under Bevy's atmosphere, a pan-orbit camera, and the
//! live panel of `OceanEguiPlugin` over every parameter, with a scene window for the time of
//! day, bloom, tonemapping, fog and exposure.
//!
//! `cargo run --release --example demo [-- --size 1280x720]` opens a window ("bevy_ocean demo",
//! 1280×720 logical pixels unless `--size` says otherwise; resizable, and it may be minimised).
//! Camera: left drag orbits, right or middle drag pans, the wheel or a pinch zooms; keys: arrows
//! or A/D/W/S orbit, Q/E zoom, I/J/K/L pan; Esc quits; F1 hides the panel. `scripts/test-window`
//! drives this window under Xvfb as a person would.
//!
//! `cargo run --release --example demo -- --frames 120 --screenshot demo.png [--size 1280x720]
//! [--preset storm] [--sky atmosphere|gradient|PATH] [--quality low|medium|high|ultra]
//! [--budget MS] [--no-ocean] [--views 2] [--pip] [--hide-panel] [--no-spray]` renders 120
//! frames headless, panel included unless hidden, and writes the last one.
//!
//! Built with feature `spray` (as `scripts/demo` builds it), breaking crests throw spray
//! (`OceanSprayPlugin`) unless `--no-spray`; in light winds there is none.
//!
//! `--views 2` splits the screen between two players, each orbiting on their own (the mouse and
//! keys drive the one under the cursor), 2 km apart on the same sea; `--pip` adds a chart view
//! from 400 m above the first, rendered to a texture and shown in an egui window. Every camera
//! draws its own ocean surface, refined around itself; the simulation is shared.
//!
//! `--no-ocean` draws the same scene without the ocean, as a baseline to measure the ocean
//! against: the camera, the sky of `--sky` (through bevy_ocean's sky plugin alone, so it is set
//! up exactly as with the ocean), the sun with its shadows, exposure, tonemapping, bloom and
//! fog, egui with the Scene window and the diagnostics the Ocean panel adds; no simulation,
//! surface, material, wave queries or Ocean panel (`--preset`, `--quality` and `--budget` then
//! have no effect).
//!
//! Files: `main.rs` (the app and its headless run), `args.rs` (the command line), `scene.rs`
//! (the scene and its window), `camera.rs` (the pan-orbit camera), `sky.rs` (the start sky),
//! `views.rs` (split screen and the picture in picture).

mod args;
mod camera;
mod scene;
mod sky;
mod views;

use bevy::{
    diagnostic::{DiagnosticsStore, FrameTimeDiagnosticsPlugin},
    prelude::*,
    render::diagnostic::RenderDiagnosticsPlugin,
};
use bevy_egui::{EguiGlobalSettings, EguiPlugin, EguiPrimaryContextPass, input::EguiWantsInput};
use bevy_ocean::{
    headless::{self, HeadlessRun},
    prelude::*,
    sky::OceanSkyPlugin,
};

use args::{Options, parse_args};
use scene::Scene;
use sky::StartSky;
use views::DemoViews;

fn main() -> std::process::ExitCode {
    let options = match parse_args(std::env::args().skip(1)) {
        Ok(options) => options,
        Err(message) => {
            eprintln!("demo: {message}");
            return std::process::ExitCode::from(2);
        }
    };
    let mut app = build_app(&options);
    if options.frames.is_none() {
        app.run();
        return std::process::ExitCode::SUCCESS;
    }
    match run_headless(&mut app, &options) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("demo: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The demo's app: a window, or (with `--frames`) an image target stepped by hand.
pub fn build_app(options: &Options) -> App {
    let mut app = App::new();
    if options.frames.is_some() {
        // A steady 60 frames per simulated second, whatever the machine.
        headless::add_headless_plugins(&mut app, 1.0 / 60.0);
        headless::add_screenshot_target(&mut app, options.size);
    } else {
        app.add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_ocean demo".into(),
                // Logical pixels (Bevy scales them by the monitor's scale factor).
                resolution: options.size.into(),
                ..default()
            }),
            ..default()
        }));
    }
    let settings = options
        .preset
        .as_deref()
        .and_then(OceanSettings::preset)
        .unwrap_or_default();
    let sky = sky::start_sky(
        &options.sky,
        &mut app.world_mut().resource_mut::<Assets<Image>>(),
    );
    let sky = sky.unwrap_or_else(|e| {
        error!("demo: {e}; using the atmosphere");
        OceanSky::Atmosphere
    });
    if options.no_ocean {
        // The baseline: the sky exactly as the ocean's plugin sets it up (its own small
        // plugin), egui for the Scene window, and the diagnostics the Ocean panel would add.
        app.add_plugins((
            OceanSkyPlugin,
            EguiPlugin::default(),
            FrameTimeDiagnosticsPlugin::default(),
            RenderDiagnosticsPlugin,
        ));
    } else {
        if let Some(quality) = &options.quality {
            app.insert_resource(quality.clone());
        }
        app.insert_resource(settings)
            .add_plugins((OceanPlugin, OceanEguiPlugin));
        #[cfg(feature = "spray")]
        if !options.no_spray {
            app.add_plugins(bevy_ocean::spray::hanabi::OceanSprayPlugin);
        }
        if options.hide_panel {
            app.world_mut()
                .resource_mut::<bevy_ocean::gui::OceanEguiState>()
                .open = false;
        }
    }
    // The Scene window is drawn with or without the ocean's panel (`--no-ocean`).
    bevy_ocean::gui::order_egui_after_post_processing(&mut app);
    let views = DemoViews {
        players: options.views,
        picture_in_picture: options.picture_in_picture,
    };
    if views.players > 1 {
        // egui goes on a camera of its own over the whole window (`views::ui_camera`).
        app.world_mut()
            .resource_mut::<EguiGlobalSettings>()
            .auto_create_primary_context = false;
    }
    app.insert_resource(StartSky(sky))
        .insert_resource(views)
        .init_resource::<Scene>()
        .add_systems(Startup, scene::setup)
        .add_systems(
            Update,
            (
                camera::pan_orbit_camera,
                quit_on_escape,
                views::follow_first_player.after(camera::pan_orbit_camera),
            ),
        )
        .add_systems(
            EguiPrimaryContextPass,
            (scene::scene_window, views::picture_window),
        )
        .add_systems(
            PostUpdate,
            (
                scene::apply_scene,
                views::lay_out_split_screen.before(bevy::camera::CameraUpdateSystems),
            ),
        );
    app
}

/// Runs the frames and writes the last one as a PNG.
pub fn run_headless(app: &mut App, options: &Options) -> Result<(), String> {
    let path = options.screenshot.as_ref().ok_or("no --screenshot path")?;
    let run = HeadlessRun {
        frames: options.frames.unwrap_or(120),
        screenshot: Some(path.clone()),
        ..default()
    };
    let times = run.run(app)?;
    if let Some(per_frame) = times.ms_per_frame() {
        let gpu = app
            .world()
            .get_resource::<DiagnosticsStore>()
            .and_then(bevy_ocean::quality::ocean_gpu_time_ms);
        let ocean = app.world().get_resource::<OceanSettings>().map_or(
            "no ocean".to_string(),
            |settings| {
                format!(
                    "ocean GPU time {}; N = {}, {} cascade(s)",
                    gpu.map_or("not measured".into(), |ms| format!("{:.1} µs", ms * 1e3)),
                    settings.fft_size,
                    settings.cascades.len(),
                )
            },
        );
        println!(
            "{} frames in {:.1} s; last {} frames {per_frame:.2} ms each (wall, CPU+GPU, no \
             vsync); {ocean}",
            times.frames,
            times.elapsed.as_secs_f64(),
            times.timed_frames,
        );
    }
    println!("wrote {}", path.display());
    Ok(())
}

/// Esc quits, unless egui has the keyboard.
fn quit_on_escape(
    keys: Res<ButtonInput<KeyCode>>,
    egui_input: Option<Res<EguiWantsInput>>,
    mut exit: MessageWriter<AppExit>,
) {
    let keys_free = egui_input.is_none_or(|e| !e.wants_any_keyboard_input());
    if keys_free && keys.just_pressed(KeyCode::Escape) {
        exit.write(AppExit::Success);
    }
}

#[cfg(test)]
mod tests {
    //! The demo's app (scene, camera, `OceanEguiPlugin` panel) run headless for some frames,
    //! also without the ocean (`--no-ocean`, the baseline), and at ultra quality with wave
    //! queries under a watchdog (this example is a test target: `cargo test --example demo`;
    //! its arguments and its sun are tested in `args.rs` and `scene.rs`).

    use super::*;
    use bevy::{pbr::DistanceFog, post_process::bloom::Bloom};
    use bevy_ocean::{gui::OceanEguiState, settings::OceanSettings};

    use crate::scene::Sun;

    /// Frames in which `OceanSettings` was marked changed.
    #[derive(Resource, Default)]
    struct SettingsChanges(u32);

    fn count_settings_changes(settings: Res<OceanSettings>, mut changes: ResMut<SettingsChanges>) {
        if settings.is_changed() {
            changes.0 += 1;
        }
    }

    fn args(list: &[&str]) -> Result<Options, String> {
        parse_args(list.iter().map(std::string::ToString::to_string))
    }

    /// A headless run of `frames` frames at 480×270 of `preset` under the gradient sky (Bevy's
    /// atmosphere crashes lavapipe, see the README), with `extra` arguments; its options and
    /// the screenshot's path (named after `name`).
    fn headless_options(
        name: &str,
        frames: u32,
        preset: &str,
        extra: &[&str],
    ) -> (Options, std::path::PathBuf) {
        let path =
            std::env::temp_dir().join(format!("bevy_ocean_demo_{name}_{}.png", std::process::id()));
        let frames = frames.to_string();
        let mut list = vec![
            "--frames",
            &frames,
            "--screenshot",
            path.to_str().unwrap(),
            "--size",
            "480x270",
            "--sky",
            "gradient",
            "--preset",
            preset,
        ];
        list.extend_from_slice(extra);
        (args(&list).unwrap(), path)
    }

    /// Runs the demo headless; returns the screenshot's RGBA8 pixels.
    fn run(panel: bool, name: &str) -> (image::RgbaImage, std::path::PathBuf) {
        let (options, path) = headless_options(name, 8, "moderate_breeze", &[]);
        let mut app = build_app(&options);
        app.world_mut().resource_mut::<OceanEguiState>().open = panel;
        app.init_resource::<SettingsChanges>()
            .add_systems(Last, count_settings_changes);
        run_headless(&mut app, &options).unwrap();
        // Without feature `spray` nothing plans or emits spray.
        #[cfg(not(feature = "spray"))]
        assert!(
            app.world()
                .get_resource::<bevy_ocean::spray::OceanSprayStats>()
                .is_none()
                && app
                    .world()
                    .get_resource::<bevy_ocean::spray::OceanSprayPlan>()
                    .is_none(),
            "spray without the feature"
        );
        // An open panel does not touch the settings (the first frame sees them inserted).
        let changes = app.world().resource::<SettingsChanges>().0;
        assert_eq!(changes, 1, "OceanSettings changed in {changes} frames");
        let image = image::open(&path).expect("the screenshot").to_rgba8();
        (image, path)
    }

    #[test]
    fn the_demo_runs_headless_with_its_panel() {
        let (with_panel, path) = run(true, "panel");
        let (without, _) = run(false, "bare");
        assert_eq!(with_panel.dimensions(), (480, 270));
        // The scene: sea below, sky above, not one colour.
        let luma = |p: &image::Rgba<u8>| {
            0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
        };
        let column: Vec<f64> = (0..270).map(|y| luma(without.get_pixel(470, y))).collect();
        let spread = column.iter().copied().fold(f64::MIN, f64::max)
            - column.iter().copied().fold(f64::MAX, f64::min);
        assert!(spread > 20.0, "the scene is flat: luma spread {spread}");
        // The panel (top left, the egui window) changes what is drawn there, and only there.
        let region = |image: &image::RgbaImage, x0: u32, x1: u32| {
            let mut sum = 0.0;
            for y in 40..200 {
                for x in x0..x1 {
                    sum += (luma(image.get_pixel(x, y)) - luma(without.get_pixel(x, y))).abs();
                }
            }
            sum / f64::from((x1 - x0) * 160)
        };
        let inside = region(&with_panel, 40, 300);
        assert!(
            inside > 10.0,
            "no panel drawn: mean difference {inside:.1} ({})",
            path.display()
        );
        let _ = std::fs::remove_file(&path);
    }

    /// Split screen with a picture in picture: every camera has its own surface and both halves
    /// show the sky over the sea.
    #[test]
    fn the_demo_splits_the_screen_and_shows_a_picture_in_picture() {
        use bevy_ocean::surface::{OceanViewSurface, OceanViews};
        let path =
            std::env::temp_dir().join(format!("bevy_ocean_demo_split_{}.png", std::process::id()));
        let options = args(&[
            "--frames",
            "6",
            "--screenshot",
            path.to_str().unwrap(),
            "--size",
            "320x180",
            "--sky",
            "gradient",
            "--views",
            "2",
            "--pip",
        ])
        .unwrap();
        let mut app = build_app(&options);
        app.world_mut().resource_mut::<OceanEguiState>().open = false;
        run_headless(&mut app, &options).unwrap();
        let world = app.world_mut();
        let views = world.resource::<OceanViews>().cameras.clone();
        assert_eq!(views.len(), 3, "two players and the chart view");
        let mut surfaces = world.query::<&OceanViewSurface>();
        let mut cameras: Vec<_> = surfaces.iter(world).map(|v| v.camera).collect();
        cameras.sort();
        let mut others = views[1..].to_vec();
        others.sort();
        assert_eq!(
            cameras, others,
            "a surface of its own for every view but the first"
        );
        let image = image::open(&path).expect("the screenshot").to_rgba8();
        // Each half: sky above, sea below, not one colour.
        for (half, x) in [("left", 80), ("right", 240)] {
            let luma: Vec<f64> = (0..180)
                .map(|y| {
                    let p = image.get_pixel(x, y);
                    0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
                })
                .collect();
            let spread = luma.iter().copied().fold(f64::MIN, f64::max)
                - luma.iter().copied().fold(f64::MAX, f64::min);
            assert!(spread > 10.0, "{half} half is flat: luma spread {spread}");
        }
        let _ = std::fs::remove_file(&path);
    }

    /// The baseline scene: sky, sun, camera, egui with the Scene window; nothing of the ocean
    /// but its sky plugin.
    /// The storm headless with and without `--no-spray`: its stats, and its last frame.
    #[cfg(feature = "spray")]
    fn storm(spray: bool) -> (image::RgbaImage, Option<bevy_ocean::spray::OceanSprayStats>) {
        let (name, extra): (_, &[&str]) = if spray {
            ("spray", &["--hide-panel"])
        } else {
            ("no_spray", &["--hide-panel", "--no-spray"])
        };
        let (options, path) = headless_options(name, 40, "storm", extra);
        let mut app = build_app(&options);
        if spray {
            // Sprites big enough to cover whole pixels at this size.
            app.insert_resource(bevy_ocean::spray::OceanSpray {
                size: 1.5,
                ..default()
            });
        }
        run_headless(&mut app, &options).unwrap();
        let stats = app
            .world()
            .get_resource::<bevy_ocean::spray::OceanSprayStats>()
            .copied();
        let image = image::open(&path).expect("the screenshot").to_rgba8();
        let _ = std::fs::remove_file(&path);
        (image, stats)
    }

    /// The storm throws spray: particles are handed to the GPU and drawn (bright pixels that
    /// the same frame without spray lacks); with `--no-spray` nothing plans or emits any.
    #[cfg(feature = "spray")]
    #[test]
    fn the_storm_throws_spray_and_draws_it() {
        let (with, stats) = storm(true);
        let (without, none) = storm(false);
        let stats = stats.expect("the spray's stats");
        println!("spray: {stats:?}");
        assert!(stats.emitted > 0, "no particle emitted: {stats:?}");
        assert!(none.is_none(), "--no-spray planned spray: {none:?}");
        let luma = |p: &image::Rgba<u8>| {
            0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
        };
        let brighter = with
            .enumerate_pixels()
            .filter(|(x, y, p)| luma(p) > luma(without.get_pixel(*x, *y)) + 8.0)
            .count();
        let darker = with
            .enumerate_pixels()
            .filter(|(x, y, p)| luma(p) + 8.0 < luma(without.get_pixel(*x, *y)))
            .count();
        // (Where a puff covers sun glitter or sky brighter than itself, it darkens.)
        println!("spray: {brighter} pixels brighter, {darker} darker");
        assert!(
            brighter >= 20,
            "spray not drawn: {brighter} pixels brighter"
        );
    }

    #[test]
    fn the_demo_runs_without_the_ocean() {
        let path = std::env::temp_dir().join(format!(
            "bevy_ocean_demo_no_ocean_{}.png",
            std::process::id()
        ));
        let options = args(&[
            "--frames",
            "4",
            "--screenshot",
            path.to_str().unwrap(),
            "--size",
            "160x90",
            "--sky",
            "gradient",
            "--no-ocean",
        ])
        .unwrap();
        let mut app = build_app(&options);
        run_headless(&mut app, &options).unwrap();
        let world = app.world_mut();
        assert!(world.get_resource::<OceanSettings>().is_none());
        assert!(world.get_resource::<OceanWaves>().is_none());
        assert_eq!(world.query::<&OceanSurface>().iter(world).count(), 0);
        // The scene is there: the sky (with its cubemap once loaded), the sun, fog and bloom.
        let mut cameras = world.query::<(&OceanSky, Has<DistanceFog>, Has<Bloom>)>();
        let (sky, fog, bloom) = cameras.single(world).unwrap();
        assert!(matches!(sky, OceanSky::Equirectangular { .. }) && fog && bloom);
        assert_eq!(world.query::<&Sun>().iter(world).count(), 1);
        let image = image::open(&path).expect("the screenshot").to_rgba8();
        let luma: Vec<f64> = (0..90)
            .map(|y| {
                let p = image.get_pixel(80, y);
                0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
            })
            .collect();
        let spread = luma.iter().copied().fold(f64::MIN, f64::max)
            - luma.iter().copied().fold(f64::MAX, f64::min);
        assert!(spread > 10.0, "the baseline is flat: luma spread {spread}");
        let _ = std::fs::remove_file(&path);
    }

    /// Ultra quality (512², the default's three cascades) with the camera sampling the waves
    /// every frame, three apps one after another: every frame finishes, the background queries
    /// answer, and a watchdog fails the test binary if a run hangs instead of letting CI wait
    /// forever (the queries once blocked a frame on Bevy's task pools).
    #[test]
    fn ultra_quality_with_wave_queries_runs_repeatedly_within_a_time_limit() {
        use std::sync::atomic::Ordering;
        // Lavapipe renders an ultra frame in about a second on two cores; a hung run never ends.
        const LIMIT: std::time::Duration = std::time::Duration::from_secs(900);
        const RUNS: u32 = 3;
        const FRAMES: u32 = 15;
        let watchdog = headless::Watchdog::start(LIMIT, |frame| {
            format!(
                "ultra_quality_with_wave_queries: not done after {LIMIT:?} (run {}, frame {}): \
                 a frame hangs",
                frame / 1000,
                frame % 1000
            )
        });
        let progress = watchdog.progress();
        for run in 0..RUNS {
            let path = std::env::temp_dir().join(format!(
                "bevy_ocean_demo_ultra_{run}_{}.png",
                std::process::id()
            ));
            let options = args(&[
                "--frames",
                &FRAMES.to_string(),
                "--screenshot",
                path.to_str().unwrap(),
                "--size",
                "64x36",
                "--sky",
                "gradient",
                "--quality",
                "ultra",
            ])
            .unwrap();
            let mut app = build_app(&options);
            watchdog.count_frames(&mut app);
            progress.store(run * 1000, Ordering::SeqCst);
            let start = std::time::Instant::now();
            run_headless(&mut app, &options).unwrap();
            println!(
                "run {run}: {FRAMES} frames in {:.1} s",
                start.elapsed().as_secs_f64()
            );
            let world = app.world();
            let settings = world.resource::<OceanSettings>();
            // Ultra: 512², and up to four cascades of the user's (the default's three).
            let cascades = OceanSettings::default().cascades.len();
            assert_eq!(
                (settings.fft_size, settings.cascades.len()),
                (512, cascades)
            );
            // The camera (3.6 m above the sea) sampled every frame, and the background
            // evaluation answered.
            let waves = world.resource::<OceanWaves>();
            assert!(waves.is_evaluating(), "run {run}: the queries stopped");
            assert!(
                waves.fields().is_some() && waves.stats().evaluations > 0,
                "run {run}: no fields evaluated in {FRAMES} frames"
            );
            assert_eq!(progress.load(Ordering::SeqCst), run * 1000 + FRAMES);
            let _ = std::fs::remove_file(&path);
        }
        drop(watchdog);
    }
}
