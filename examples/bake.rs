//! Bakes ocean maps for other tools: runs the simulation headless and writes, for every frame f
//! and cascade c, `DIR/frame_{f:04}_cascade_{c}.exr` with float channels `dx`, `h`, `dz`,
//! `dhdx`, `dhdz`, `dxdx`, `dzdz`, `dxdz`, `jacobian` and `foam` (the displacement and its
//! derivatives with the choppiness applied, as the GPU writes them), and `DIR/manifest.json`
//! with every setting (SI units), each cascade's tile length, N and wavenumber band, the loop
//! period and each frame's time.
//!
//! ```sh
//! cargo run --release --example bake -- --settings assets/ocean/gale.ron \
//!     --frames 100 --dt 0.1 --out baked [--seed 7]
//! ```
//!
//! Frames start at t = 0. The ocean repeats exactly after the loop period T (`loop_period`,
//! default 1000 s): choose `frames × dt = T` for maps that loop seamlessly.

use std::{path::PathBuf, process::ExitCode};

use bevy::{prelude::*, render::RenderApp};
use bevy_ocean::{
    headless,
    prelude::*,
    readback::{OceanTextureData, read_texture},
};
use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, SmallVec, WritableImage,
};
use serde::Serialize;

const USAGE: &str = "usage: bake --settings FILE.ron --frames F --dt SECONDS --out DIR [--seed S]";

/// Frames the simulation may take to load its shaders before the bake gives up.
const MAX_WARM_UP_FRAMES: u32 = 600;

/// The command line.
pub struct Args {
    /// Settings file (RON).
    pub settings: PathBuf,
    /// Frames to bake.
    pub frames: u32,
    /// Simulated seconds between frames.
    pub dt: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Seed overriding the settings file's.
    pub seed: Option<u32>,
}

/// Parses the arguments after the program name; the error is one line.
pub fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Args, String> {
    let (mut settings, mut frames, mut dt, mut out, mut seed) = (None, None, None, None, None);
    while let Some(flag) = args.next() {
        let mut value = |name: &str| {
            args.next()
                .ok_or_else(|| format!("{name} needs a value; {USAGE}"))
        };
        match flag.as_str() {
            "--settings" => settings = Some(PathBuf::from(value("--settings")?)),
            "--frames" => {
                let text = value("--frames")?;
                let n: u32 = text
                    .parse()
                    .map_err(|_| format!("--frames {text}: not a whole number"))?;
                if n == 0 {
                    return Err("--frames must be at least 1".into());
                }
                frames = Some(n);
            }
            "--dt" => {
                let text = value("--dt")?;
                let v: f64 = text
                    .parse()
                    .map_err(|_| format!("--dt {text}: not a number"))?;
                if !(v.is_finite() && v > 0.0 && v <= 3600.0) {
                    return Err(format!("--dt {text}: must be in (0, 3600] seconds"));
                }
                dt = Some(v);
            }
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--seed" => {
                let text = value("--seed")?;
                seed = Some(
                    text.parse()
                        .map_err(|_| format!("--seed {text}: not a 32-bit unsigned integer"))?,
                );
            }
            "--help" | "-h" => return Err(USAGE.into()),
            other => return Err(format!("unknown argument {other}; {USAGE}")),
        }
    }
    Ok(Args {
        settings: settings.ok_or_else(|| format!("--settings is required; {USAGE}"))?,
        frames: frames.ok_or_else(|| format!("--frames is required; {USAGE}"))?,
        dt: dt.ok_or_else(|| format!("--dt is required; {USAGE}"))?,
        out: out.ok_or_else(|| format!("--out is required; {USAGE}"))?,
        seed,
    })
}

#[derive(Serialize)]
struct Manifest {
    generator: &'static str,
    settings: OceanSettings,
    fft_size: u32,
    loop_period_s: f64,
    significant_wave_height_m: f64,
    channels: [&'static str; 10],
    cascades: Vec<ManifestCascade>,
    frames: Vec<ManifestFrame>,
}

#[derive(Serialize)]
struct ManifestCascade {
    index: usize,
    tile_length_m: f64,
    k_min_rad_per_m: f64,
    k_max_rad_per_m: f64,
}

#[derive(Serialize)]
struct ManifestFrame {
    index: u32,
    time_s: f64,
    files: Vec<String>,
}

/// The channels of every EXR, in this order in the manifest.
pub const CHANNELS: [&str; 10] = [
    "dx", "h", "dz", "dhdx", "dhdz", "dxdx", "dzdz", "dxdz", "jacobian", "foam",
];

fn main() -> ExitCode {
    let args = match parse_args(std::env::args().skip(1)) {
        Ok(args) => args,
        Err(message) => {
            eprintln!("bake: {message}");
            return ExitCode::from(2);
        }
    };
    match bake(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("bake: {message}");
            ExitCode::FAILURE
        }
    }
}

/// Runs the bake; the error is one line.
pub fn bake(args: &Args) -> Result<(), String> {
    let text = std::fs::read_to_string(&args.settings)
        .map_err(|e| format!("{}: {e}", args.settings.display()))?;
    let mut settings =
        OceanSettings::from_ron(&text).map_err(|e| format!("{}: {e}", args.settings.display()))?;
    if let Some(seed) = args.seed {
        settings.seed = seed;
    }
    for warning in settings.validate() {
        eprintln!("bake: warning: {warning}");
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;

    let mut app = headless_app(settings.clone(), args.dt);
    headless::wait_for_ocean(&mut app, MAX_WARM_UP_FRAMES)?;
    let sea = app.world().resource::<OceanSea>().clone();
    let n = sea.fft_size();
    // The next update advances the clock by dt·time_scale to t = 0.
    app.world_mut().resource_mut::<OceanClock>().seconds =
        -args.dt * f64::from(settings.time_scale);

    let bands = &sea.bands;
    let mut frames = Vec::new();
    for frame in 0..args.frames {
        app.update();
        let time = app.world().resource::<OceanClock>().seconds;
        let images = app.world().resource::<OceanImages>().clone();
        let render_world = app.sub_app(RenderApp).world();
        let displacement = read_texture(render_world, &images.displacement, 0)?;
        let derivatives = read_texture(render_world, &images.derivatives, 0)?;
        let foam = read_texture(render_world, &images.foam, 0)?;
        let mut files = Vec::new();
        for cascade in 0..bands.len() as u32 {
            let name = format!("frame_{frame:04}_cascade_{cascade}.exr");
            write_exr(
                &args.out.join(&name),
                cascade,
                [&displacement, &derivatives, &foam],
            )?;
            files.push(name);
        }
        frames.push(ManifestFrame {
            index: frame,
            time_s: time,
            files,
        });
    }

    let manifest = Manifest {
        generator: concat!(
            "bevy_ocean ",
            env!("CARGO_PKG_VERSION"),
            " examples/bake.rs"
        ),
        fft_size: n,
        loop_period_s: f64::from(settings.loop_period),
        significant_wave_height_m: sea.significant_wave_height,
        settings: sea.settings.clone(),
        channels: CHANNELS,
        cascades: bands
            .iter()
            .enumerate()
            .map(|(index, band)| ManifestCascade {
                index,
                tile_length_m: band.tile_length,
                k_min_rad_per_m: band.k_min,
                k_max_rad_per_m: band.k_max,
            })
            .collect(),
        frames,
    };
    let json = serde_json::to_string_pretty(&manifest).map_err(|e| e.to_string())?;
    let path = args.out.join("manifest.json");
    std::fs::write(&path, json).map_err(|e| format!("{}: {e}", path.display()))?;
    println!(
        "bake: wrote {} frames × {} cascades of {n}² to {}",
        args.frames,
        bands.len(),
        args.out.display()
    );
    Ok(())
}

/// One cascade's ten channels as a float EXR.
fn write_exr(
    path: &std::path::Path,
    cascade: u32,
    [displacement, derivatives, foam]: [&OceanTextureData; 3],
) -> Result<(), String> {
    let sources = [
        (displacement, 0),
        (displacement, 1),
        (displacement, 2),
        (derivatives, 0),
        (derivatives, 1),
        (derivatives, 2),
        (derivatives, 3),
        (displacement, 3),
        (foam, 1),
        (foam, 0),
    ];
    let channels = CHANNELS
        .iter()
        .zip(sources)
        .map(|(name, (texture, channel))| {
            AnyChannel::new(*name, FlatSamples::F32(texture.channel(cascade, channel)))
        })
        .collect::<SmallVec<_>>();
    let size = (displacement.width as usize, displacement.height as usize);
    let layer = Layer::new(
        size,
        LayerAttributes::named(format!("cascade_{cascade}").as_str()),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels),
    );
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_file(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// A Bevy app with the render plugin and no window, stepped by hand with a fixed time step.
fn headless_app(settings: OceanSettings, dt: f64) -> App {
    let mut app = App::new();
    headless::add_headless_plugins(&mut app, dt);
    app.insert_resource(settings).add_plugins(OceanPlugin);
    headless::finish(&mut app);
    app
}

#[cfg(test)]
mod tests {
    //! The bake's arguments, and a bake checked against the simulation's reference (this
    //! example is a test target: `cargo test --example bake`).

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
        bake(&parsed).unwrap();

        let manifest: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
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
            exr::prelude::read_all_flat_layers_from_file(out.join("frame_0002_cascade_0.exr"))
                .unwrap();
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
        let mut read =
            OceanSettings::from_ron(&std::fs::read_to_string(&settings).unwrap()).unwrap();
        read.seed = 5;
        let sea = OceanSea::new(&read);
        let reference = bevy_ocean::reference::ReferenceCascade::new(
            &sea.spectrum,
            sea.bands[0],
            64,
            5,
            0,
            sea.loop_period(),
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
}
