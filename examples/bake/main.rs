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

mod args;
mod surface;
#[cfg(test)]
mod tests;

use std::process::ExitCode;

use bevy::{prelude::*, render::RenderApp};
use bevy_ocean::{
    foam::whitecap_fraction, headless, prelude::*, readback::read_texture,
    reference::significant_wave_height_of, sim::OceanClockSource,
};
use serde::Serialize;

pub use args::{Args, MAX_SETTLE, parse_args};
use surface::{Surface, write_cascade_exr, write_exr};

/// Frames the simulation may take to load its shaders before the bake gives up.
const MAX_WARM_UP_FRAMES: u32 = 600;
/// Foam settles for this many decay times before frame 0 by default (e⁻⁵: under 1 % of the
/// foam before the settling is left).
const FOAM_SETTLING_DECAYS: f64 = 5.0;
/// The last this many decay times of the settling of a looping bake run on the bake's own time
/// grid: its frame 0 then has the foam history its next loop's frame 0 has, within e⁻⁵.
const LOOP_SETTLING_DECAYS: f64 = 5.0;
/// At most this many steps are run before frame 0 to settle the foam.
const MAX_SETTLING_STEPS: u32 = 4000;
/// Wall time between progress lines on long work, s.
const PROGRESS_SECONDS: f64 = 5.0;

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
        generator: concat!("bevy_ocean ", env!("CARGO_PKG_VERSION"), " examples/bake"),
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
