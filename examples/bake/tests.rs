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
    bake_sea_into(
        name,
        "(fft_size: 64, wind_speed: 12.0, loop_period: 200.0, \
         cascade_layout: Explicit, cascades: [(tile_length: 90.0), (tile_length: 15.0)])",
        extra,
    )
}

/// Bakes the sea of the RON `sea` with `extra` arguments (seed 5) into a fresh directory.
fn bake_sea_into(name: &str, sea: &str, extra: &[&str]) -> (PathBuf, serde_json::Value) {
    let dir = std::env::temp_dir().join(format!("bevy_ocean_bake_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let settings = dir.join("sea.ron");
    std::fs::write(&settings, sea).unwrap();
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

/// The complex amplitude of bin (n, m) of an N×N field (row = z, column = x):
/// (1/N²) Σ h e^{−2πi(n x + m z)/N}, the inverse FFT's coefficient.
fn bin_amplitude(field: &[f32], n_side: usize, n: i32, m: i32) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for z in 0..n_side {
        for x in 0..n_side {
            let angle =
                -std::f64::consts::TAU * f64::from(n * x as i32 + m * z as i32) / n_side as f64;
            let h = f64::from(field[z * n_side + x]);
            re += h * angle.cos();
            im += h * angle.sin();
        }
    }
    let scale = (n_side * n_side) as f64;
    (re / scale, im / scale)
}

#[test]
fn a_current_carries_the_waves() {
    // One 90 m cascade, wind along +x, Horvath's swell (a narrow spread: a wave's partner −k⃗
    // is negligible), a 1000 s loop (frequency steps of 2π/1000 s). Two frames 1 s apart: a
    // bin's amplitude turns by −ω Δt, so its phase speed is ω/|k|.
    let sea = |current: &str| {
        format!(
            "(fft_size: 64, wind_speed: 12.0, swell: 1.0, loop_period: 1000.0, {current} \
             cascade_layout: Explicit, cascades: [(tile_length: 90.0)])"
        )
    };
    let frames = ["--frames", "2", "--dt", "1", "--start", "10"];
    let h =
        |dir: &PathBuf, f: &str| channel(&dir.join(format!("out/frame_{f}_cascade_0.exr")), "h");
    let bake_fields = |name: &str, current: &str| {
        let (dir, _) = bake_sea_into(name, &sea(current), &frames);
        let fields = [h(&dir, "0000"), h(&dir, "0001")];
        let cascade =
            |f: &str, ch: &str| channel(&dir.join(format!("out/frame_{f}_cascade_0.exr")), ch);
        let all: Vec<Vec<f32>> = ["0000", "0001"]
            .iter()
            .flat_map(|f| ["h", "dx", "dz"].map(|ch| cascade(f, ch)))
            .collect();
        std::fs::remove_dir_all(&dir).unwrap();
        (fields, all)
    };
    let (still, still_all) = bake_fields("still", "");
    // A zero current is no current, to the bit.
    assert_eq!(
        bake_fields(
            "zero_current",
            "current_speed: 0.0, current_direction: 70.0,"
        )
        .1,
        still_all
    );

    // The measured bins: those whose wave outweighs its partner −k⃗ 300-fold in the seed's h₀
    // (a partner of relative amplitude ε turns the phase by up to ε per frame), 14 m to 45 m
    // long.
    let (tile, g, speed) = (90.0, 9.81, 1.5);
    let reference_sea = OceanSea::new(&OceanSettings {
        seed: 5,
        ..OceanSettings::from_ron(&sea("")).unwrap()
    });
    let h0 = bevy_ocean::reference::ReferenceCascade::new(
        &reference_sea.spectrum,
        reference_sea.bands[0],
        64,
        5,
        0,
        1000.0,
    )
    .h0;
    let index = |n: i32, m: i32| (m.rem_euclid(64) * 64 + n.rem_euclid(64)) as usize;
    let mut bins = Vec::new();
    for n in -6i32..=6 {
        for m in -6i32..=6 {
            let k = f64::from(n * n + m * m).sqrt() * std::f64::consts::TAU / tile;
            let (wave, partner) = (h0[index(n, m)].norm(), h0[index(-n, -m)].norm());
            if (2.0..=6.5).contains(&(k * tile / std::f64::consts::TAU)) && wave > 300.0 * partner {
                bins.push((n, m, k));
            }
        }
    }
    assert!(bins.len() >= 4, "{bins:?}");
    let speed_of = |fields: &[Vec<f32>; 2], (n, m, k): (i32, i32, f64)| {
        let (a, b) = (
            bin_amplitude(&fields[0], 64, n, m),
            bin_amplitude(&fields[1], 64, n, m),
        );
        // arg(b / a) = −ω Δt
        -(b.1 * a.0 - b.0 * a.1).atan2(b.0 * a.0 + b.1 * a.1) / k
    };
    // Along the current, across it and against it.
    for direction in [0.0f64, 90.0, 180.0] {
        let (moved, _) = bake_fields(
            &format!("current_{direction}"),
            &format!("current_speed: {speed}, current_direction: {direction},"),
        );
        for &bin in &bins {
            let (n, m, k) = bin;
            // Deep water with capillarity (the default): c₀ = √(g/k + σk/ρ).
            let c0 = (g / k + 0.074 / 1025.0 * k).sqrt();
            let theta = f64::from(m).atan2(f64::from(n)) - direction.to_radians();
            let (c_still, c_current) = (speed_of(&still, bin), speed_of(&moved, bin));
            let expected = c0 + speed * theta.cos();
            eprintln!(
                "({n}, {m}), {:.0}° to the current: c₀ {c0:.3} m/s, baked {c_still:.3}; on \
                 the current {c_current:.3}, expected {expected:.3}",
                theta.to_degrees()
            );
            assert!(
                (c_still / c0 - 1.0).abs() < 0.01,
                "({n}, {m}): {c_still} against c₀ {c0}"
            );
            assert!(
                (c_current / expected - 1.0).abs() < 0.01,
                "({n}, {m}): {c_current} against c₀ + U cos θ = {expected}"
            );
        }
    }
}
