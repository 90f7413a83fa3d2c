//! The bake's arguments, exact frame times, a looping bake, and a bake checked against the
//! simulation's reference (this example is a test target: `cargo test --example bake`).

use std::path::PathBuf;

use super::*;

fn args(list: &[&str]) -> Result<Args, String> {
    parse_args(list.iter().map(std::string::ToString::to_string))
}

#[test]
fn bad_arguments_give_one_line_errors() {
    for (list, expected) in [
        (&[][..], "--settings is required"),
        (
            &["--settings", "a.ron", "--frames", "x"],
            "--frames x: not a whole number",
        ),
        (
            &["--settings", "a.ron", "--frames", "0"],
            "--frames must be at least 1",
        ),
        (&["--dt", "-1"], "--dt -1: must be in (0, 3600] seconds"),
        (&["--dt", "nan"], "--dt nan: must be in"),
        (&["--dt", "3601"], "--dt 3601: must be in"),
        (&["--start", "soon"], "--start soon: not a time"),
        (&["--start", "inf"], "--start inf: not a time"),
        (
            &["--seed", "-3"],
            "--seed -3: not a 32-bit unsigned integer",
        ),
        (
            &["--settle", "-1"],
            "--settle -1: must be in [0, 86400] seconds",
        ),
        (&["--settle", "nan"], "--settle nan: must be in"),
        (&["--bogus"], "unknown argument --bogus"),
        (&["--out"], "--out needs a value"),
    ] {
        let error = args(list)
            .err()
            .unwrap_or_else(|| panic!("{list:?} was accepted"));
        assert!(error.starts_with(expected), "{list:?}: {error}");
        assert!(!error.contains('\n'), "{list:?}: not one line: {error}");
    }
    let dir = std::env::temp_dir().join("bevy_ocean_bake_missing");
    let missing = args(&[
        "--settings",
        "/nonexistent/x.ron",
        "--frames",
        "1",
        "--dt",
        "0.1",
        "--out",
        dir.to_str().unwrap(),
    ])
    .unwrap();
    let error = bake(&missing).unwrap_err();
    assert!(error.starts_with("/nonexistent/x.ron"), "{error}");
    let parsed = args(&[
        "--settings",
        "a.ron",
        "--frames",
        "2",
        "--dt",
        "3600",
        "--start",
        "-12.5",
        "--out",
        "o",
    ])
    .unwrap();
    assert_eq!((parsed.dt, parsed.start), (3600.0, -12.5));
}

fn settle_args(frames: u32, dt: f64, settle: Option<f64>) -> Args {
    Args {
        settings: "sea.ron".into(),
        frames,
        dt,
        start: 3.0,
        out: "out".into(),
        seed: None,
        settle,
    }
}

/// Every settling step lies on the bake's grid, ascending, before frame 0; a bake that does
/// not loop settles on coarse steps (65 instead of 250 at dt = 0.2 s and a 10 s decay time),
/// a looping one on its own grid for its last five decay times; `--settle 0` and a foam
/// without decay settle nothing.
#[test]
fn the_foam_settles_on_coarse_steps_of_the_bakes_grid() {
    let on_grid = |args: &Args, times: &[f64]| {
        for pair in times.windows(2) {
            assert!(pair[1] > pair[0]);
        }
        for &t in times {
            let j = (args.start - t) / args.dt;
            assert!((j - j.round()).abs() < 1e-6 && j >= 1.0 - 1e-9, "{t}");
        }
    };
    let zeta = 0.1;
    // 3 frames: no loop of 1000 s.
    let short = settle_args(3, 0.2, None);
    let times = settling_times(&short, zeta, 1000.0);
    on_grid(&short, &times);
    assert_eq!(times.len(), 40 + 25);
    assert!(
        (times[0] - (short.start - 50.0)).abs() < 1e-9,
        "{}",
        times[0]
    );
    // 5000 frames of 0.2 s: one loop of 1000 s.
    let looping = settle_args(5000, 0.2, None);
    let times = settling_times(&looping, zeta, 1000.0);
    on_grid(&looping, &times);
    assert_eq!(times.len(), 250);
    assert!((times[249] - (looping.start - 0.2)).abs() < 1e-9);
    // A longer settling: coarse steps first, then the loop's five decay times on its grid.
    let longer = settle_args(5000, 0.2, Some(200.0));
    let times = settling_times(&longer, zeta, 1000.0);
    on_grid(&longer, &times);
    assert_eq!(times.len(), 140 + 25 + 250);
    assert!(settling_times(&settle_args(3, 0.2, Some(0.0)), zeta, 1000.0).is_empty());
    assert!(settling_times(&short, 0.0, 1000.0).is_empty());
    // Steps longer than a second: every grid step.
    let coarse = settle_args(3, 5.0, None);
    assert_eq!(settling_times(&coarse, zeta, 1000.0).len(), 10);
}

/// A small sea, baked into a fresh folder; returns the folder and the manifest.
fn bake_into(name: &str, extra: &[&str]) -> (PathBuf, serde_json::Value) {
    let dir = std::env::temp_dir().join(format!("bevy_ocean_bake_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let settings = dir.join("sea.ron");
    std::fs::write(
        &settings,
        "(fft_size: 64, wind_speed: 12.0, loop_period: 200.0, \
         cascade_layout: Explicit, cascades: [(tile_length: 90.0), (tile_length: 15.0)])",
    )
    .unwrap();
    let out = dir.join("out");
    let mut list = vec![
        "--settings",
        settings.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "5",
    ];
    list.extend_from_slice(extra);
    bake(&args(&list).unwrap()).unwrap();
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    (dir, manifest)
}

fn channel(path: &std::path::Path, name: &str) -> Vec<f32> {
    let image = exr::prelude::read_all_flat_layers_from_file(path).unwrap();
    let layer = &image.layer_data[0];
    layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == name)
        .unwrap_or_else(|| panic!("no channel {name} in {}", path.display()))
        .sample_data
        .values_as_f32()
        .collect()
}

#[test]
fn frames_are_at_start_plus_f_dt_for_any_step() {
    for (dt, start) in [("0.25", "3"), ("1", "0"), ("1000", "-20")] {
        let (dir, manifest) = bake_into(
            &format!("times_{dt}"),
            &["--frames", "3", "--dt", dt, "--start", start],
        );
        let (dt, start): (f64, f64) = (dt.parse().unwrap(), start.parse().unwrap());
        for (f, frame) in manifest["frames"].as_array().unwrap().iter().enumerate() {
            let time = frame["time_s"].as_f64().unwrap();
            assert_eq!(time, start + f as f64 * dt, "frame {f}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn a_bake_of_one_loop_period_loops() {
    // 200 s in 4 frames of 50 s: frame 4 (the next loop's frame 0) is frame 0 again.
    let (dir, manifest) = bake_into("loop", &["--frames", "5", "--dt", "50"]);
    let out = dir.join("out");
    for name in [
        "frame_{f}_cascade_0.exr",
        "frame_{f}_cascade_1.exr",
        "frame_{f}_surface.exr",
    ] {
        let first = out.join(name.replace("{f}", "0000"));
        let next_loop = out.join(name.replace("{f}", "0004"));
        for ch in ["h", "dx", "dz"] {
            assert_eq!(channel(&first, ch), channel(&next_loop, ch), "{name} {ch}");
        }
    }
    // Foam remembers: settled on the same time grid, it loops within a percent.
    let (a, b) = (
        channel(&out.join("frame_0000_surface.exr"), "foam"),
        channel(&out.join("frame_0004_surface.exr"), "foam"),
    );
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max);
    assert!(worst < 0.01, "foam differs by {worst} after one loop");
    assert_eq!(manifest["frames"].as_array().unwrap().len(), 5);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bake_writes_every_channel_and_a_manifest() {
    let (dir, manifest) = bake_into("channels", &["--frames", "3", "--dt", "0.25"]);
    let out = dir.join("out");
    assert_eq!(manifest["fft_size"], 64);
    assert_eq!(manifest["settings"]["seed"], 5);
    assert_eq!(manifest["cascades"].as_array().unwrap().len(), 2);
    let frames = manifest["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    for frame in frames {
        let hs = frame["significant_wave_height_m"].as_f64().unwrap();
        let mss = frame["simulated_slope_variance"].as_f64().unwrap();
        let total = frame["total_slope_variance"].as_f64().unwrap();
        let whitecaps = frame["whitecap_fraction"].as_f64().unwrap();
        assert!(hs > 0.3 && hs < 5.0, "H_s {hs}");
        assert!(mss > 0.0 && total > mss, "mss {mss}, total {total}");
        assert!((0.0..=1.0).contains(&whitecaps));
    }
    // Every channel of the last frame: finite; cascade 0's height matches the f64
    // reference at the frame's time; the surface is the cascades' sum.
    let cascade_0 = out.join("frame_0002_cascade_0.exr");
    for name in CASCADE_CHANNELS {
        assert!(
            channel(&cascade_0, name).iter().all(|v| v.is_finite()),
            "{name}"
        );
    }
    let surface = out.join("frame_0002_surface.exr");
    for name in SURFACE_CHANNELS {
        assert!(
            channel(&surface, name).iter().all(|v| v.is_finite()),
            "{name}"
        );
    }
    let read =
        OceanSettings::from_ron(&std::fs::read_to_string(dir.join("sea.ron")).unwrap()).unwrap();
    let sea = OceanSea::new(&OceanSettings { seed: 5, ..read });
    let reference = bevy_ocean::reference::ReferenceCascade::new(
        &sea.spectrum,
        sea.bands[0],
        64,
        5,
        0,
        sea.loop_period(),
    )
    .fields(frames[2]["time_s"].as_f64().unwrap());
    let h = channel(&cascade_0, "h");
    let expected = reference.get(bevy_ocean::reference::Field::Height);
    let err: f64 = h
        .iter()
        .zip(expected)
        .map(|(&a, &b)| (f64::from(a) - b).powi(2))
        .sum();
    let norm: f64 = expected.iter().map(|b| b * b).sum();
    assert!(
        (err / norm).sqrt() < 1e-5,
        "baked h differs from the reference"
    );
    // The surface at texel (i, j) is cascade 0 at (i, j) plus cascade 1 at 6·(i, j).
    let h1 = channel(&out.join("frame_0002_cascade_1.exr"), "h");
    let sum = channel(&surface, "h");
    for (i, j) in [(0usize, 0usize), (5, 9), (63, 40)] {
        let expected = h[j * 64 + i] + h1[((j * 6) % 64) * 64 + (i * 6) % 64];
        assert!((sum[j * 64 + i] - expected).abs() < 1e-6, "({i}, {j})");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
