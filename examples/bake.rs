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

#[path = "support/headless.rs"]
mod headless;

use std::{path::PathBuf, process::ExitCode};

use bevy::{prelude::*, render::RenderApp};
use bevy_ocean::{
    prelude::*,
    readback::{OceanTextureData, read_texture},
    sim::OceanBuffers,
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
    let n = settings.fft_size;
    let mut warm_up = 0;
    while !app
        .sub_app(RenderApp)
        .world()
        .get_resource::<OceanBuffers>()
        .is_some_and(|b| b.fft_size == n && !b.spectrum_pending)
    {
        warm_up += 1;
        if warm_up > MAX_WARM_UP_FRAMES {
            return Err("the simulation did not start: is there a Vulkan/Metal/DX12 GPU?".into());
        }
        app.update();
    }
    // The next update advances the clock by dt·time_scale to t = 0.
    app.world_mut().resource_mut::<OceanClock>().seconds =
        -args.dt * f64::from(settings.time_scale);

    let bands = settings.cascade_bands();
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
        significant_wave_height_m: settings.significant_wave_height(),
        settings,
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
