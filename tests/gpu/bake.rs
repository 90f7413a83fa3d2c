//! The bake example, compiled into this binary: arguments, EXR channels against the simulation's
//! textures, the manifest.

#[allow(dead_code, reason = "the example's main is not called here")]
#[path = "../../examples/bake.rs"]
mod bake_example;

use bake_example::{Args, CHANNELS, bake, parse_args};

fn args(list: &[&str]) -> Result<Args, String> {
    parse_args(list.iter().map(|s| s.to_string()))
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
        (
            &["--seed", "-3"],
            "--seed -3: not a 32-bit unsigned integer",
        ),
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
}

#[test]
fn bake_writes_every_channel_and_a_manifest() {
    let dir = std::env::temp_dir().join(format!("bevy_ocean_bake_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let settings = dir.join("sea.ron");
    std::fs::write(
        &settings,
        "(fft_size: 64, wind_speed: 12.0, cascades: [(tile_length: 90.0), (tile_length: 16.0)])",
    )
    .unwrap();
    let out = dir.join("out");
    let parsed = args(&[
        "--settings",
        settings.to_str().unwrap(),
        "--frames",
        "3",
        "--dt",
        "0.25",
        "--out",
        out.to_str().unwrap(),
        "--seed",
        "5",
    ])
    .unwrap();
    // The bake builds its own app: fail with the harness's install hint if there is no GPU,
    // and hold the harness's lock so GPU tests run one at a time.
    crate::harness::chosen_adapter();
    let lock = crate::harness::gpu_lock();
    bake(&parsed).unwrap();
    drop(lock);

    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["fft_size"], 64);
    assert_eq!(manifest["settings"]["seed"], 5);
    assert_eq!(manifest["cascades"].as_array().unwrap().len(), 2);
    let frames = manifest["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 3);
    for (f, frame) in frames.iter().enumerate() {
        let time = frame["time_s"].as_f64().unwrap();
        assert!((time - 0.25 * f as f64).abs() < 1e-9, "frame {f} at {time}");
    }

    // Every channel of the last frame's first cascade: finite, the height matches the f64
    // reference at the frame's time.
    let image =
        exr::prelude::read_all_flat_layers_from_file(out.join("frame_0002_cascade_0.exr")).unwrap();
    let layer = &image.layer_data[0];
    assert_eq!(layer.size.width(), 64);
    let names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    for channel in CHANNELS {
        assert!(
            names.iter().any(|n| n == channel),
            "{channel} missing in {names:?}"
        );
    }
    let samples = |name: &str| -> Vec<f32> {
        let channel = layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == name)
            .unwrap();
        channel.sample_data.values_as_f32().collect()
    };
    for channel in CHANNELS {
        assert!(samples(channel).iter().all(|v| v.is_finite()), "{channel}");
    }
    let mut sea =
        bevy_ocean::settings::OceanSettings::from_ron(&std::fs::read_to_string(&settings).unwrap())
            .unwrap();
    sea.seed = 5;
    sea.validate();
    let band = sea.cascade_bands()[0];
    let reference = bevy_ocean::reference::ReferenceCascade::new(
        &sea.spectrum_params(),
        band,
        64,
        5,
        0,
        f64::from(sea.loop_period),
    )
    .fields(frames[2]["time_s"].as_f64().unwrap());
    let h = samples("h");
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
    std::fs::remove_dir_all(&dir).unwrap();
}
