//! The demo example, compiled into this binary: its arguments, and its app (scene, camera,
//! `OceanEguiPlugin` panel) run headless for some frames.

#[allow(dead_code, reason = "the example's main is not called here")]
#[allow(
    clippy::duplicate_mod,
    reason = "bake and demo each include the examples' headless module"
)]
#[path = "../../examples/demo.rs"]
mod demo_example;

use bevy::prelude::*;
use bevy_ocean::gui::OceanEguiState;
use bevy_ocean::settings::OceanSettings;
use demo_example::{Options, Scene, SkyChoice, build_app, parse_args, run_headless};

/// Frames in which `OceanSettings` was marked changed.
#[derive(Resource, Default)]
struct SettingsChanges(u32);

fn count_settings_changes(settings: Res<OceanSettings>, mut changes: ResMut<SettingsChanges>) {
    if settings.is_changed() {
        changes.0 += 1;
    }
}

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

fn args(list: &[&str]) -> Result<Options, String> {
    parse_args(list.iter().map(|s| s.to_string()))
}

#[test]
fn bad_arguments_give_one_line_errors() {
    for (list, expected) in [
        (
            &["--frames", "x", "--screenshot", "a.png"][..],
            "--frames x: not a whole number",
        ),
        (
            &["--frames", "0", "--screenshot", "a.png"],
            "--frames must be at least 1",
        ),
        (&["--frames", "3"], "--frames needs --screenshot PATH"),
        (
            &["--size", "12x9000"],
            "--size 12x9000: expected WIDTHxHEIGHT",
        ),
        (&["--size", "wide"], "--size wide: expected WIDTHxHEIGHT"),
        (&["--preset", "hurricane"], "--preset hurricane: unknown"),
        (
            &["--sky", "/nonexistent.exr"],
            "--sky /nonexistent.exr: not atmosphere",
        ),
        (&["--screenshot"], "--screenshot needs a value"),
        (&["--bogus"], "unknown argument --bogus"),
        (&["--quality", "insane"], "--quality insane: expected low"),
        (&["--budget", "0"], "--budget 0: expected milliseconds"),
    ] {
        let error = args(list)
            .err()
            .unwrap_or_else(|| panic!("{list:?} was accepted"));
        assert!(error.starts_with(expected), "{list:?}: {error}");
        assert!(!error.contains('\n'), "{list:?}: not one line: {error}");
    }
    let options = args(&[
        "--screenshot",
        "a.png",
        "--size",
        "640x360",
        "--preset",
        "storm",
    ])
    .unwrap();
    assert_eq!(options.frames, Some(120));
    assert_eq!(options.size, UVec2::new(640, 360));
    assert_eq!(options.preset.as_deref(), Some("storm"));
    assert_eq!(args(&[]).unwrap().sky, SkyChoice::Atmosphere);
    let quality = args(&["--quality", "low", "--budget", "0.3"])
        .unwrap()
        .quality
        .unwrap();
    assert!(quality.enabled && quality.budget_ms == 0.3);
    assert_eq!(quality.level, bevy_ocean::quality::OceanQuality::Low);
    let fixed = args(&["--quality", "Ultra"]).unwrap().quality.unwrap();
    assert!(!fixed.enabled);
}

/// Runs the demo headless; returns the screenshot's RGBA8 pixels.
fn run(panel: bool, name: &str) -> (image::RgbaImage, std::path::PathBuf) {
    let path =
        std::env::temp_dir().join(format!("bevy_ocean_demo_{name}_{}.png", std::process::id()));
    // The gradient sky: Bevy's atmosphere crashes lavapipe (see the README).
    let options = args(&[
        "--frames",
        "8",
        "--screenshot",
        path.to_str().unwrap(),
        "--size",
        "480x270",
        "--sky",
        "gradient",
        "--preset",
        "moderate_breeze",
    ])
    .unwrap();
    let mut app = build_app(&options);
    app.world_mut().resource_mut::<OceanEguiState>().open = panel;
    app.init_resource::<SettingsChanges>()
        .add_systems(Last, count_settings_changes);
    run_headless(&mut app, &options).unwrap();
    // An open panel does not touch the settings (the first frame sees them inserted).
    let changes = app.world().resource::<SettingsChanges>().0;
    assert_eq!(changes, 1, "OceanSettings changed in {changes} frames");
    let image = image::open(&path).expect("the screenshot").to_rgba8();
    (image, path)
}

#[test]
fn the_demo_runs_headless_with_its_panel() {
    let _gpu = crate::harness::gpu_lock();
    let (with_panel, path) = run(true, "panel");
    let (without, _) = run(false, "bare");
    assert_eq!(with_panel.dimensions(), (480, 270));
    // The scene: sea below, sky above, not one colour.
    let luma = |p: &image::Rgba<u8>| {
        0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
    };
    let column: Vec<f64> = (0..270).map(|y| luma(without.get_pixel(470, y))).collect();
    let spread = column.iter().cloned().fold(f64::MIN, f64::max)
        - column.iter().cloned().fold(f64::MAX, f64::min);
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
