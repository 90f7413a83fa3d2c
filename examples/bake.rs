//! Bakes ocean maps for other tools: runs the simulation headless and writes, for every frame f,
//!
//! - `DIR/frame_{f:04}_cascade_{c}.exr` per cascade c, float channels `dx`, `h`, `dz`, `dhdx`,
//!   `dhdz`, `dxdx`, `dzdz`, `dxdz` and `jacobian` (the displacement and its derivatives with
//!   the choppiness applied, as the GPU writes them, and the Jacobian of that cascade alone);
//! - `DIR/frame_{f:04}_surface.exr`, the surface as the material combines the cascades, over the
//!   first cascade's tile at its N (the summed surface repeats over it): channels `h`, `dx`,
//!   `dz`, `jacobian` (of the summed derivatives) and `foam` (the foam texture there);
//! - `DIR/manifest.json`: every setting (SI units), each cascade's tile length, N and
//!   wavenumber band, the loop period, and for each frame its time, the surface's significant
//!   wave height, mean-square slope (simulated, and with the unresolved slopes the material
//!   adds) and whitecap fraction (foam above ½), beside the laws they follow.
//!
//! ```sh
//! cargo run --release --example bake -- --settings assets/ocean/gale.ron \
//!     --frames 100 --dt 0.1 --out baked [--start 0] [--seed 7]
//! ```
//!
//! Frame f is the sea at exactly `start + f·dt` (any `dt` up to an hour: the bake sets the
//! clock itself, it does not go through Bevy's virtual clock and its 250 ms cap). The ocean
//! repeats exactly after the loop period T (`loop_period`, default 1000 s): `frames × dt = T`
//! gives maps that loop seamlessly. Foam has a memory: the bake first settles it for five foam
//! decay times before `start` (`--settle SECONDS` sets the time, 0 skips it) on whole multiples
//! of `dt`, in steps of up to a second and then, for the last decay time, half a second
//! (`bevy_ocean::foam::settling_times`: the foam this leaves is that of steps of 0.1 s within
//! 5 %, tested), and for a looping bake its last five decay times step by step on its own grid,
//! so frame 0 shows settled foam and the foam loops too. Long work prints its progress.

use std::{path::PathBuf, process::ExitCode};

use bevy::{prelude::*, render::RenderApp};
use bevy_ocean::{
    foam::whitecap_fraction,
    headless,
    prelude::*,
    readback::{OceanTextureData, read_texture},
    reference::significant_wave_height_of,
    sim::OceanClockSource,
};
use exr::prelude::{
    AnyChannel, AnyChannels, Encoding, FlatSamples, Layer, LayerAttributes, SmallVec, WritableImage,
};
use serde::Serialize;

const USAGE: &str = "usage: bake --settings FILE.ron --frames F --dt SECONDS --out DIR \
[--start SECONDS] [--seed S] [--settle SECONDS (default: five foam decay times; 0: none)]";

/// Frames the simulation may take to load its shaders before the bake gives up.
const MAX_WARM_UP_FRAMES: u32 = 600;
/// Largest time step, s.
const MAX_DT: f64 = 3600.0;
/// Foam settles for this many decay times before frame 0 by default (e⁻⁵: under 1 % of the
/// foam before the settling is left).
const FOAM_SETTLING_DECAYS: f64 = 5.0;
/// The last this many decay times of the settling of a looping bake run on the bake's own time
/// grid: its frame 0 then has the foam history its next loop's frame 0 has, within e⁻⁵.
const LOOP_SETTLING_DECAYS: f64 = 5.0;
/// At most this many steps are run before frame 0 to settle the foam.
const MAX_SETTLING_STEPS: u32 = 4000;
/// Longest settling, s.
const MAX_SETTLE: f64 = 86_400.0;
/// Wall time between progress lines on long work, s.
const PROGRESS_SECONDS: f64 = 5.0;

/// The command line.
#[derive(Debug)]
pub struct Args {
    /// Settings file (RON).
    pub settings: PathBuf,
    /// Frames to bake.
    pub frames: u32,
    /// Simulated seconds between frames.
    pub dt: f64,
    /// Simulated time of frame 0, s.
    pub start: f64,
    /// Output folder.
    pub out: PathBuf,
    /// Seed overriding the settings file's.
    pub seed: Option<u32>,
    /// Simulated seconds the foam settles before frame 0 (`None`: five foam decay times).
    pub settle: Option<f64>,
}

/// Parses the arguments after the program name; the error is one line.
pub fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Args, String> {
    let (mut settings, mut frames, mut dt, mut out, mut seed) = (None, None, None, None, None);
    let mut settle = None;
    let mut start = 0.0;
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
                if !(v.is_finite() && v > 0.0 && v <= MAX_DT) {
                    return Err(format!("--dt {text}: must be in (0, {MAX_DT}] seconds"));
                }
                dt = Some(v);
            }
            "--start" => {
                let text = value("--start")?;
                start = text
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite() && v.abs() <= 1e9)
                    .ok_or_else(|| format!("--start {text}: not a time within ±10⁹ seconds"))?;
            }
            "--out" => out = Some(PathBuf::from(value("--out")?)),
            "--seed" => {
                let text = value("--seed")?;
                seed = Some(
                    text.parse()
                        .map_err(|_| format!("--seed {text}: not a 32-bit unsigned integer"))?,
                );
            }
            "--settle" => {
                let text = value("--settle")?;
                settle = Some(
                    text.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite() && (0.0..=MAX_SETTLE).contains(v))
                        .ok_or_else(|| {
                            format!("--settle {text}: must be in [0, {MAX_SETTLE}] seconds")
                        })?,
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
        start,
        out: out.ok_or_else(|| format!("--out is required; {USAGE}"))?,
        seed,
        settle,
    })
}

#[derive(Serialize)]
struct Manifest {
    generator: &'static str,
    settings: OceanSettings,
    fft_size: u32,
    foam_size: u32,
    loop_period_s: f64,
    start_s: f64,
    dt_s: f64,
    significant_wave_height_m: f64,
    law_wave_height_m: f64,
    cox_munk_slope_variance: f64,
    monahan_whitecap_fraction: f64,
    unresolved_slope_variance: f64,
    cascade_channels: [&'static str; 9],
    surface_channels: [&'static str; 5],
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

/// One frame of the bake and what its surface measures.
#[derive(Clone, Debug, Serialize)]
pub struct ManifestFrame {
    /// Frame index.
    pub index: u32,
    /// Simulated time, s.
    pub time_s: f64,
    /// 4 × the standard deviation of the surface's height, m.
    pub significant_wave_height_m: f64,
    /// Mean-square slope of the simulated surface (both axes).
    pub simulated_slope_variance: f64,
    /// The same with the unresolved slopes the material adds as roughness.
    pub total_slope_variance: f64,
    /// Fraction of the surface whose foam exceeds ½.
    pub whitecap_fraction: f64,
    /// The files of the frame.
    pub files: Vec<String>,
}

/// The channels of every cascade's EXR, in this order in the manifest.
pub const CASCADE_CHANNELS: [&str; 9] = [
    "dx", "h", "dz", "dhdx", "dhdz", "dxdx", "dzdz", "dxdz", "jacobian",
];

/// The channels of every surface EXR.
pub const SURFACE_CHANNELS: [&str; 5] = ["h", "dx", "dz", "jacobian", "foam"];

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

/// The simulated times of the steps that settle the foam before frame 0, ascending, each on the
/// bake's grid `start − j·dt` (so the sea's phases are the bake's): for `--settle` seconds
/// (default [`FOAM_SETTLING_DECAYS`] decay times), coarse first
/// ([`bevy_ocean::foam::settling_times`]: steps of up to a second, then up to half a second for
/// the last decay time). A looping bake (`frames × dt` a whole number of loop periods) runs its
/// last [`LOOP_SETTLING_DECAYS`] decay times on the grid itself, step by step as its frames, so
/// that its frame 0 has the foam history its next loop's frame 0 has. `decay_rate` is ζ (1/s);
/// none without decay (the foam would never settle) or with `--settle 0`.
pub fn settling_times(args: &Args, decay_rate: f64, loop_period: f64) -> Vec<f64> {
    if decay_rate <= 0.0 || !decay_rate.is_finite() {
        return Vec::new();
    }
    let settle = args
        .settle
        .unwrap_or(FOAM_SETTLING_DECAYS / decay_rate)
        .min(MAX_SETTLE);
    let loops = f64::from(args.frames) * args.dt / loop_period;
    let looping = loops >= 1.0 - 1e-9 && (loops - loops.round()).abs() < 1e-9;
    let exact = if looping {
        settle.min(LOOP_SETTLING_DECAYS / decay_rate)
    } else {
        0.0
    };
    let steps = (exact / args.dt - 1e-9).ceil().max(0.0) as u32;
    let mut times = bevy_ocean::foam::settling_times(
        args.start - f64::from(steps) * args.dt,
        args.dt,
        settle - exact,
        decay_rate,
    );
    times.extend(
        (1..=steps)
            .rev()
            .map(|j| args.start - f64::from(j) * args.dt),
    );
    // The cap keeps the steps nearest frame 0.
    let skip = times.len().saturating_sub(MAX_SETTLING_STEPS as usize);
    times.split_off(skip)
}

/// Progress lines on stderr for long work: one at most every [`PROGRESS_SECONDS`] of wall time,
/// none for work that ends sooner.
struct Progress {
    last: std::time::Instant,
}

impl Progress {
    fn new() -> Self {
        Self {
            last: std::time::Instant::now(),
        }
    }

    fn report(&mut self, line: impl FnOnce() -> String) {
        if self.last.elapsed().as_secs_f64() >= PROGRESS_SECONDS {
            eprintln!("bake: {}", line());
            self.last = std::time::Instant::now();
        }
    }
}

/// Steps the app once with the sea at exactly `time` (s), `delta` after the previous frame.
fn step_to(app: &mut App, time: f64, delta: f64) {
    let mut clock = app.world_mut().resource_mut::<OceanClock>();
    clock.seconds = time;
    clock.delta = delta;
    app.update();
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

    let mut app = headless_app(settings.clone());
    let warm_up = headless::HeadlessRun {
        wait_for_ocean: Some(MAX_WARM_UP_FRAMES),
        ..default()
    };
    warm_up.run(&mut app)?;
    let sea = app.world().resource::<OceanSea>().clone();
    let n = sea.fft_size();

    let settling = if sea.settings.foam.enabled {
        settling_times(args, f64::from(sea.settings.foam.decay), sea.loop_period())
    } else {
        Vec::new()
    };
    let mut progress = Progress::new();
    let mut previous = settling
        .first()
        .map_or(args.start - args.dt, |t| t - args.dt);
    for (k, &time) in settling.iter().enumerate() {
        step_to(&mut app, time, time - previous);
        previous = time;
        progress.report(|| format!("settling the foam: step {} of {}", k + 1, settling.len()));
    }

    let bands = &sea.bands;
    let mut frames = Vec::new();
    for frame in 0..args.frames {
        let time = args.start + f64::from(frame) * args.dt;
        step_to(&mut app, time, time - previous);
        previous = time;
        progress.report(|| format!("frame {} of {}", frame + 1, args.frames));
        let images = app.world().resource::<OceanImages>().clone();
        let render_world = app.sub_app(RenderApp).world();
        let displacement = read_texture(render_world, &images.displacement, 0)?;
        let derivatives = read_texture(render_world, &images.derivatives, 0)?;
        let foam = read_texture(render_world, &images.foam, 0)?;
        let mut files = Vec::new();
        for cascade in 0..bands.len() as u32 {
            let name = format!("frame_{frame:04}_cascade_{cascade}.exr");
            write_cascade_exr(&args.out.join(&name), cascade, &displacement, &derivatives)?;
            files.push(name);
        }
        let surface = Surface::combine(&sea, &displacement, &derivatives, &foam);
        let name = format!("frame_{frame:04}_surface.exr");
        write_exr(
            &args.out.join(&name),
            "surface",
            (n as usize, n as usize),
            SURFACE_CHANNELS
                .iter()
                .zip(surface.channels())
                .map(|(name, values)| (*name, values))
                .collect(),
        )?;
        files.push(name);
        let simulated_slope_variance = surface.slope_variance();
        frames.push(ManifestFrame {
            index: frame,
            time_s: time,
            significant_wave_height_m: significant_wave_height_of(
                &surface
                    .height
                    .iter()
                    .map(|&h| f64::from(h))
                    .collect::<Vec<_>>(),
            ),
            simulated_slope_variance,
            total_slope_variance: simulated_slope_variance + sea.unresolved_slope_variance,
            whitecap_fraction: whitecap_fraction(
                &surface
                    .foam
                    .iter()
                    .map(|&f| f64::from(f))
                    .collect::<Vec<_>>(),
            ),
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
        foam_size: sea.foam_size,
        loop_period_s: sea.loop_period(),
        start_s: args.start,
        dt_s: args.dt,
        significant_wave_height_m: sea.significant_wave_height,
        law_wave_height_m: sea.law_wave_height,
        cox_munk_slope_variance: sea.cox_munk_slope_variance(),
        monahan_whitecap_fraction: sea.monahan_whitecap_fraction(),
        unresolved_slope_variance: sea.unresolved_slope_variance,
        settings: sea.settings.clone(),
        cascade_channels: CASCADE_CHANNELS,
        surface_channels: SURFACE_CHANNELS,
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
    let mean = |f: fn(&ManifestFrame) -> f64| {
        manifest.frames.iter().map(f).sum::<f64>() / manifest.frames.len() as f64
    };
    println!(
        "bake: wrote {} frames × {} cascades of {n}² to {}; mean H_s {:.2} m (law {:.2} m), \
         mss {:.4} (Cox–Munk {:.4}), whitecaps {:.2} % (Monahan {:.2} %)",
        args.frames,
        bands.len(),
        args.out.display(),
        mean(|f| f.significant_wave_height_m),
        manifest.law_wave_height_m,
        mean(|f| f.total_slope_variance),
        manifest.cox_munk_slope_variance,
        100.0 * mean(|f| f.whitecap_fraction),
        100.0 * manifest.monahan_whitecap_fraction,
    );
    Ok(())
}

/// The surface as the material combines the cascades, on the first cascade's grid: each
/// cascade's tile divides the first, so the grid points are texels of every cascade.
struct Surface {
    height: Vec<f32>,
    dx: Vec<f32>,
    dz: Vec<f32>,
    slope_x: Vec<f32>,
    slope_z: Vec<f32>,
    jacobian: Vec<f32>,
    foam: Vec<f32>,
}

impl Surface {
    fn combine(
        sea: &OceanSea,
        displacement: &OceanTextureData,
        derivatives: &OceanTextureData,
        foam: &OceanTextureData,
    ) -> Self {
        let n = sea.fft_size();
        let texels = (n * n) as usize;
        let mut s = Self {
            height: vec![0.0; texels],
            dx: vec![0.0; texels],
            dz: vec![0.0; texels],
            slope_x: vec![0.0; texels],
            slope_z: vec![0.0; texels],
            jacobian: vec![0.0; texels],
            foam: vec![0.0; texels],
        };
        let (mut xx, mut zz, mut xz) = (vec![0.0f32; texels], vec![0.0; texels], vec![0.0; texels]);
        for (c, band) in sea.bands.iter().enumerate() {
            // Texel i of the first cascade is texel i·m of cascade c (m = L₀/L_c, whole).
            let m = (sea.first_tile() / band.tile_length).round() as u32;
            for j in 0..n {
                for i in 0..n {
                    let (x, z) = ((i * m) % n, (j * m) % n);
                    let at = (j * n + i) as usize;
                    let get = |t: &OceanTextureData, channel| t.get(x, z, c as u32, channel);
                    s.dx[at] += get(displacement, 0);
                    s.height[at] += get(displacement, 1);
                    s.dz[at] += get(displacement, 2);
                    xz[at] += get(displacement, 3);
                    s.slope_x[at] += get(derivatives, 0);
                    s.slope_z[at] += get(derivatives, 1);
                    xx[at] += get(derivatives, 2);
                    zz[at] += get(derivatives, 3);
                }
            }
        }
        for at in 0..texels {
            s.jacobian[at] = (1.0 + xx[at]) * (1.0 + zz[at]) - xz[at] * xz[at];
        }
        // The foam texture at the grid points, bilinear (it may have another size).
        let foam_size = foam.width;
        for j in 0..n {
            for i in 0..n {
                let scale = f64::from(foam_size) / f64::from(n);
                let (u, v) = (f64::from(i) * scale, f64::from(j) * scale);
                let (u0, v0) = (u.floor(), v.floor());
                let (fu, fv) = ((u - u0) as f32, (v - v0) as f32);
                let wrap = |k: f64| (k as u32) % foam_size;
                let at = |a: f64, b: f64| foam.get(wrap(a), wrap(b), 0, 0);
                let top = at(u0, v0) + (at(u0 + 1.0, v0) - at(u0, v0)) * fu;
                let bottom = at(u0, v0 + 1.0) + (at(u0 + 1.0, v0 + 1.0) - at(u0, v0 + 1.0)) * fu;
                s.foam[(j * n + i) as usize] = top + (bottom - top) * fv;
            }
        }
        s
    }

    fn channels(&self) -> [Vec<f32>; 5] {
        [
            self.height.clone(),
            self.dx.clone(),
            self.dz.clone(),
            self.jacobian.clone(),
            self.foam.clone(),
        ]
    }

    /// Mean of (∂h/∂x)² + (∂h/∂z)² over the grid.
    fn slope_variance(&self) -> f64 {
        self.slope_x
            .iter()
            .zip(&self.slope_z)
            .map(|(&x, &z)| f64::from(x).powi(2) + f64::from(z).powi(2))
            .sum::<f64>()
            / self.slope_x.len().max(1) as f64
    }
}

/// One cascade's nine channels as a float EXR.
fn write_cascade_exr(
    path: &std::path::Path,
    cascade: u32,
    displacement: &OceanTextureData,
    derivatives: &OceanTextureData,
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
    ];
    let mut channels: Vec<(&str, Vec<f32>)> = CASCADE_CHANNELS
        .iter()
        .zip(sources)
        .map(|(name, (texture, channel))| (*name, texture.channel(cascade, channel)))
        .collect();
    let jacobian: Vec<f32> = (0..channels[5].1.len())
        .map(|at| {
            let (xx, zz, xz) = (channels[5].1[at], channels[6].1[at], channels[7].1[at]);
            (1.0 + xx) * (1.0 + zz) - xz * xz
        })
        .collect();
    channels.push(("jacobian", jacobian));
    let size = (displacement.width as usize, displacement.height as usize);
    write_exr(path, &format!("cascade_{cascade}"), size, channels)
}

/// Float channels as one EXR layer.
fn write_exr(
    path: &std::path::Path,
    layer_name: &str,
    size: (usize, usize),
    channels: Vec<(&str, Vec<f32>)>,
) -> Result<(), String> {
    let channels = channels
        .into_iter()
        .map(|(name, values)| AnyChannel::new(name, FlatSamples::F32(values)))
        .collect::<SmallVec<_>>();
    let layer = Layer::new(
        size,
        LayerAttributes::named(layer_name),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(channels),
    );
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_file(path)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// A Bevy app with the render plugin and no window, its ocean clock set by the bake.
fn headless_app(settings: OceanSettings) -> App {
    let mut app = App::new();
    // Bevy's own time step is irrelevant: the bake sets the ocean's clock (any dt, exactly).
    headless::add_headless_plugins(&mut app, 1.0 / 60.0);
    app.insert_resource(settings)
        .insert_resource(OceanClockSource::Manual)
        .add_plugins(OceanPlugin);
    app
}

#[cfg(test)]
mod tests {
    //! The bake's arguments, exact frame times, a looping bake, and a bake checked against the
    //! simulation's reference (this example is a test target: `cargo test --example bake`).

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
        let dir =
            std::env::temp_dir().join(format!("bevy_ocean_bake_{name}_{}", std::process::id()));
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
            serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap())
                .unwrap();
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
        let read = OceanSettings::from_ron(&std::fs::read_to_string(dir.join("sea.ron")).unwrap())
            .unwrap();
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
}
