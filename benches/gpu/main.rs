//! GPU benchmark: run time against error of the simulation (issue #6).
//!
//! `cargo bench --bench gpu [-- --quick] [--out DIR] [--steps N] [--only NAME,NAME] [--repeat K]
//! [--repeat-ms MS] [--cufft CUFFT.csv]`, or `-- --report BENCH.csv [--cufft CUFFT.csv]` to
//! re-write an earlier run's report (merging a cuFFT CSV) without a GPU.
//!
//! Runs the simulation headless (the GPU test harness's app: `bevy_ocean_dev::harness`) over FFT
//! sizes N, cascade counts, the field sets of [`OceanFields`] (height; + slopes; + choppy
//! displacement; everything with the Jacobian and foam), the radix-2 baseline FFT and the
//! update-rate and skip options of issue #7. For every configuration it measures:
//!
//! - **GPU time per pass** (method 1): timestamp queries through Bevy's render diagnostics
//!   (`OceanPassTiming::PerPass`), a streaming load queued ahead of every frame on hardware
//!   (`GpuLoad`), median and p95 over the timed steps (500 by default, after 50 of warm-up); the
//!   step is the sum of its pass spans (the foam pass included); and the wall-clock time of a
//!   step including Bevy's CPU work and the wait for the GPU (the only meaningful time on a
//!   software rasteriser, whose timestamps do not measure its work);
//! - **the step span without per-pass spans** (`OceanPassTiming::Step`), loaded as method 1,
//!   one step per frame, over `max(steps / 10, 20)` frames (8 with `--quick`);
//! - **method 2**, the confirmation by a second method that needs no load: `OceanStepRepeat(K)`
//!   records K identical steps in one submission inside the step's span, no load; time per step =
//!   span / K, with K = clamp(ceil(2 ms / method 1's step), 8, 200) (`--repeat-ms` sets the 2
//!   ms, `--repeat K` fixes K, `--repeat 0` leaves method 2 out; `--quick`: 4–50). On a software
//!   adapter, whose timestamps do not measure its work, K = 3 (8 without `--quick`) and method 2
//!   is the marginal wall time of a step, (frame of K steps − frame of one) / (K − 1). The ratio
//!   of the methods is reported and rows that differ by more than 10 % flagged, with notes on
//!   why (`bevy_ocean_dev::bench_report`);
//! - **bytes per pass** from the byte model below, as achieved GB/s and as a ratio to the copy
//!   bandwidth measured in the same run (`bevy_ocean_dev::ceilings`), and the step's time against
//!   the time its analytic minimum traffic would take at that bandwidth;
//! - **error**: the relative L2 of every computed channel against the f64 CPU reference
//!   (`bevy_ocean::reference`) at the same time (numerical error); the output lost by the field
//!   set (RMS over the eight channels of the relative L2 against the full reference, missing
//!   channels counting fully); the significant wave height 4√var(h) of the GPU's height fields
//!   and their mean-square slope against the continuous spectrum's m0 and ∫k²S (band-limit
//!   and realisation error); and the dispersion error, measured from the height fields at three
//!   equally spaced times per cascade: for each bin ĥ(t) = a e^{−iωt} + b e^{iωt}, so
//!   cos ωΔ = (ĥ₀ + ĥ₂) / 2ĥ₁ whatever a and b are (Prony), energy-weighted against ω(k).
//!
//! The Pareto error of a configuration is the largest of the wave-height error, the slope error
//! and the field-set loss. It prints a table and writes `gpu_bench.csv` and `gpu_bench.svg`
//! (time against error, log–log, non-dominated configurations marked) into `--out` (default
//! `$CARGO_TARGET_DIR/gpu-bench`, else `target/gpu-bench`), with the ceilings (bandwidths, the
//! fixed cost per dispatch: `bevy_ocean_dev::ceilings::DispatchCosts`) in
//! `gpu_bench_ceilings.csv`, and `gpu_bench.md`: the ceilings, the two methods per
//! configuration and the notes on their difference, and with `--cufft` the time of cuFFT for the
//! same batch of inverse 2D FFTs (`benches/cufft.py`) and ours against it. CSV columns are only
//! appended, so older files (and readers) keep theirs.
//!
//! Files: `args.rs` (the command line), `sweep.rs` (the configurations), `bytes.rs` (the byte
//! model), `errors.rs` (errors against the reference and the spectrum, dispersion),
//! `report.rs` (percentiles, the Pareto front, the methods' times, CSV and SVG); `main.rs` runs
//! them; the Markdown report and the cuFFT merge are `bevy_ocean_dev::bench_report` (tested
//! without a GPU in `tests/gpu/bench_report.rs`).
//!
//! Byte model (`bytes.rs`), per updated cascade, N² texels, F packed fields, B bytes per output
//! texel (16 for Rgba32Float), two output textures (displacement, derivatives):
//! - `fft_rows`: reads h₀ (16 B per bin), writes F × 8 B; `fft_columns`: reads F × 8 B, writes
//!   2 × B (it assembles the textures);
//! - radix-2 baseline: evolution as `fft_rows`; each of the 2 log₂N stages reads and writes
//!   F × 8 B (the butterfly table is not counted); then `assemble` reads F × 8 B, writes 2 × B;
//! - `mips`: per level ℓ ≥ 1, reads the 4 texels of level ℓ − 1 and writes one, 2 × B each;
//! - `foam` (once per step, N_f² foam texels): per cascade the two mip levels it is sampled at
//!   (at most N_f² texels each) of both textures, the foam state read and written (4 + 4 B), the
//!   foam texture (B) and its mips;
//! - analytic minimum of a step: read h₀ once, write the outputs with their mip chains once
//!   (2 × B × 4/3), the foam state's read and write and the foam texture with its mips: what any
//!   implementation must move.
//!
//! `--quick` (a few minutes on lavapipe): N ∈ {64, 128}, 1 and 4 cascades, 30 timed steps.

mod args;
mod bytes;
mod errors;
mod report;
mod sweep;

use std::{process::ExitCode, time::Instant};

use bevy::{diagnostic::DiagnosticsStore, prelude::*, render::diagnostic::RenderDiagnosticsPlugin};
use bevy_ocean::{
    headless::ocean_simulates,
    prelude::*,
    reference::{ReferenceCascade, ReferenceFields},
    sim::{OceanFrameStats, OceanPass, OceanPassTiming, OceanStepRepeat, STEP_SPAN_PATH},
};
use bevy_ocean_dev::{
    bench_report::{self, Table},
    ceilings::{Ceilings, GpuLoad, measure},
    harness::{GpuApp, GpuAppOptions, chosen_adapter},
    metrics::Readback,
};

use args::parse_args;
use bytes::pass_bytes;
use errors::{Errors, dispersion_errors, field_errors, step_to};
use report::{csv, mark_pareto, median_p95, method_times, svg};
use sweep::{Config, sweep};

/// The simulated time at which every configuration's fields are compared, s.
pub(crate) const EVAL_TIME: f64 = 37.25;
/// Step of the simulated clock, s: a power of two, so that steps from `EVAL_TIME − k·step`
/// land on `EVAL_TIME` exactly.
pub(crate) const TIME_STEP: f64 = 1.0 / 64.0;
/// Bytes of each copy of the clock-keeping load (`ceilings::GpuLoad`): larger than any L2.
pub(crate) const LOAD_BYTES: u64 = 256 << 20;
/// Steps run into `EVAL_TIME`: round-robin cascades are then as stale as in a running app.
pub(crate) const STEPS_INTO_EVAL: u32 = 8;

/// Passes of a step in the bench's columns: the two FFT passes, assembly, mips, foam.
pub(crate) const PASSES: usize = 5;

pub(crate) struct Row {
    pub(crate) config: Config,
    /// Median GPU time of each pass (method 1), µs: the two FFT passes, assembly, mips, foam
    /// (NaN where the pass does not run).
    pub(crate) pass_median_us: [f64; PASSES],
    pass_p95_us: [f64; PASSES],
    /// Method 1: the sum of a step's pass spans, median and p95, µs.
    pub(crate) step_median_us: f64,
    step_p95_us: f64,
    pub(crate) wall_ms: f64,
    pub(crate) update_ms: f64,
    /// Median of the span around the whole step (`render/ocean`), µs: with the per-pass spans
    /// inside it (method 1's frames).
    pub(crate) span_us: f64,
    /// The step's span without per-pass spans, one step per frame, the load as in method 1
    /// (median, µs), and that frame's wall time (ms).
    pub(crate) step_only_span_us: f64,
    pub(crate) step_only_wall_ms: f64,
    /// Method 2: K steps in one submission, no load (`None`: not run).
    pub(crate) repeated: Option<Repeated>,
    pub(crate) stats: OceanFrameStats,
    pub(crate) bytes: [f64; PASSES],
    pub(crate) minimum_bytes: f64,
    pub(crate) errors: Errors,
    pub(crate) dispersion: (f64, f64),
    pub(crate) pareto_error: f64,
    pub(crate) pareto: bool,
}

/// Method 2 of a configuration: `OceanStepRepeat(k)`, `OceanPassTiming::Step`, no load.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Repeated {
    pub(crate) k: u32,
    /// The step span of a frame (all K steps): median and p95, µs.
    pub(crate) span_us: f64,
    pub(crate) span_p95_us: f64,
    /// Wall time of a frame of K steps, median, ms.
    pub(crate) wall_ms: f64,
}

/// The column of a pass in the per-pass times: the first FFT pass, the second, the assembly,
/// the mips, the foam.
pub(crate) fn pass_slot(pass: OceanPass) -> usize {
    match pass {
        OceanPass::FftRows | OceanPass::Radix2Evolve | OceanPass::InitialSpectrum => 0,
        OceanPass::FftColumns | OceanPass::Radix2Butterfly => 1,
        OceanPass::Assemble => 2,
        OceanPass::Mips => 3,
        OceanPass::Foam => 4,
    }
}

fn wait_until_ready(app: &mut GpuApp) {
    app.step_until("the ocean simulation", 600, |app| ocean_simulates(&app.app));
}

/// How method 2 picks K, the steps recorded per frame.
#[derive(Clone, Copy, Debug)]
enum RepeatPlan {
    /// Method 2 is not run.
    Off,
    /// This K for every configuration.
    Fixed(u32),
    /// K = clamp(ceil(target / estimate), min, max), the estimate from method 1.
    Target { us: f64, min: u32, max: u32 },
}

impl RepeatPlan {
    fn k(self, estimate_us: f64) -> Option<u32> {
        match self {
            Self::Off => None,
            Self::Fixed(k) => Some(k),
            Self::Target { us, min, max } => {
                Some(if estimate_us.is_finite() && estimate_us > 0.0 {
                    ((us / estimate_us).ceil() as u32).clamp(min, max)
                } else {
                    min
                })
            }
        }
    }
}

/// How every configuration is run.
struct Run<'a> {
    warm_up: u32,
    steps: u32,
    /// Bytes per output texel.
    texel_bytes: f64,
    /// The clock-keeping load and its copies per frame (hardware only).
    load: Option<(&'a GpuLoad, u32)>,
    /// Frames of the step-only (method 1, no per-pass spans) and repeated (method 2) phases.
    phase_frames: u32,
    repeat: RepeatPlan,
}

/// The newest value of a diagnostic (ms) and when the store got it.
fn latest(app: &GpuApp, path: &str) -> Option<(Instant, f64)> {
    let store = app.app.world().resource::<DiagnosticsStore>();
    store
        .iter()
        .find(|d| d.path().as_str() == path)
        .and_then(|d| d.measurement())
        .map(|m| (m.time, m.value))
}

/// Samples of a phase: the step span (µs) of every frame that reported a new one, the wall time
/// of every frame (ms), and the frame statistics of the last frame.
struct Phase {
    spans: Vec<f64>,
    walls: Vec<f64>,
    stats: OceanFrameStats,
}

/// Runs `frames` timed frames after 3 untimed ones (the diagnostics of the previous phase are
/// read back a frame or two late), the load (if any) queued ahead of each.
fn run_phase(app: &mut GpuApp, name: &str, frames: u32, load: Option<(&GpuLoad, u32)>) -> Phase {
    let step_span = format!("{STEP_SPAN_PATH}/elapsed_gpu");
    let mut phase = Phase {
        spans: Vec::new(),
        walls: Vec::new(),
        stats: OceanFrameStats::default(),
    };
    for _ in 0..3 {
        if let Some((load, copies)) = load {
            load.submit(copies);
        }
        app.step(1);
    }
    let mut seen = latest(app, &step_span).map(|(time, _)| time);
    for _ in 0..frames {
        if let Some((load, copies)) = load {
            load.submit(copies);
        }
        let start = Instant::now();
        app.app.update();
        app.wait_idle();
        phase.walls.push(start.elapsed().as_secs_f64() * 1e3);
        let errors = app.render_errors();
        assert!(errors.is_empty(), "{name}: render errors {errors:?}");
        phase.stats = *app.render_world().resource::<OceanFrameStats>();
        if let Some((time, value)) = latest(app, &step_span)
            && seen != Some(time)
        {
            seen = Some(time);
            phase.spans.push(value * 1e3);
        }
    }
    phase
}

fn run_config(
    app: &mut GpuApp,
    config: &Config,
    run: &Run,
    reference: &[ReferenceFields],
    dispersion: Option<(f64, f64)>,
) -> Row {
    let Run {
        warm_up,
        steps,
        texel_bytes,
        load,
        phase_frames,
        repeat,
    } = *run;
    let settings = config.settings();
    app.app.insert_resource(settings.clone());
    app.render_world_mut()
        .insert_resource(if config.step_timing_only {
            OceanPassTiming::Step
        } else {
            OceanPassTiming::PerPass
        });
    app.render_world_mut().insert_resource(OceanStepRepeat(1));
    wait_until_ready(app);
    for _ in 0..warm_up {
        if let Some((load, copies)) = load {
            load.submit(copies);
        }
        app.step(1);
    }

    // Method 1: per-pass spans, the load ahead of every frame. Each pass has its column
    // (`pass_slot`); a step without a pass (the Stockham step has no assembly) leaves it empty.
    let mut paths: [Option<String>; PASSES] = Default::default();
    for &pass in OceanPass::step(config.algorithm) {
        paths[pass_slot(pass)] = Some(pass.gpu_time_path());
    }
    let step_span = format!("{STEP_SPAN_PATH}/elapsed_gpu");
    let mut samples: [Vec<f64>; PASSES] = Default::default();
    let mut frames_fresh: Vec<[Option<f64>; PASSES]> = Vec::new();
    let mut span_samples = Vec::new();
    // Measurements already in the store are earlier frames' (or configurations'): not fresh.
    let mut span_seen = latest(app, &step_span).map(|(time, _)| time);
    let mut last_seen: [Option<Instant>; PASSES] = std::array::from_fn(|i| {
        paths[i]
            .as_ref()
            .and_then(|path| latest(app, path))
            .map(|(time, _)| time)
    });
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    let mut stats = OceanFrameStats::default();
    for _ in 0..steps {
        if let Some((load, copies)) = load {
            load.submit(copies);
        }
        let start = Instant::now();
        app.app.update();
        cpu.push(start.elapsed().as_secs_f64() * 1e3);
        app.wait_idle();
        wall.push(start.elapsed().as_secs_f64() * 1e3);
        let errors = app.render_errors();
        assert!(
            errors.is_empty(),
            "{}: render errors {errors:?}",
            config.name()
        );
        // Round-robin varies per step: keep the step that updated the most cascades.
        let step_stats = *app.render_world().resource::<OceanFrameStats>();
        if step_stats.cascades > stats.cascades {
            stats = step_stats;
        }
        let mut fresh = [None; PASSES];
        for (i, path) in paths.iter().enumerate() {
            let Some((time, value)) = path.as_ref().and_then(|path| latest(app, path)) else {
                continue;
            };
            if last_seen[i] != Some(time) {
                last_seen[i] = Some(time);
                fresh[i] = Some(value * 1e3);
                samples[i].push(value * 1e3);
            }
        }
        frames_fresh.push(fresh);
        if let Some((time, value)) = latest(app, &step_span)
            && span_seen != Some(time)
        {
            span_seen = Some(time);
            span_samples.push(value * 1e3);
        }
    }
    // A step is the sum of the passes that ran: the foam pass only with foam (3 textures).
    let foam = stats.textures == 3;
    let mut step_samples: Vec<f64> = frames_fresh
        .iter()
        .filter_map(|fresh| {
            // Every pass of the step but foam, in the columns it has.
            let core: Option<f64> = (0..4)
                .filter(|&i| paths[i].is_some())
                .map(|i| fresh[i])
                .sum();
            match (core, fresh[4]) {
                (Some(core), Some(foam_us)) if foam => Some(core + foam_us),
                (Some(core), _) if !foam => Some(core),
                _ => None,
            }
        })
        .collect();
    let mut pass_median_us = [f64::NAN; PASSES];
    let mut pass_p95_us = [f64::NAN; PASSES];
    if config.step_timing_only {
        // No per-pass spans in this configuration's frames.
        samples = Default::default();
        step_samples.clear();
    }
    for i in 0..PASSES {
        (pass_median_us[i], pass_p95_us[i]) = median_p95(std::mem::take(&mut samples[i]));
    }
    let (step_median_us, step_p95_us) = median_p95(step_samples);
    let (wall_ms, _) = median_p95(wall);
    let (update_ms, _) = median_p95(cpu);
    let (span_us, _) = median_p95(span_samples);

    // The step's span without per-pass spans, loaded as in method 1, one step per frame.
    let (step_only_span_us, step_only_wall_ms) = if config.step_timing_only {
        (span_us, wall_ms)
    } else {
        app.render_world_mut()
            .insert_resource(OceanPassTiming::Step);
        let phase = run_phase(app, &config.name(), phase_frames, load);
        (median_p95(phase.spans).0, median_p95(phase.walls).0)
    };

    // Method 2: K steps in one submission, no load.
    let estimate = [step_median_us, step_only_span_us, span_us]
        .into_iter()
        .filter(|t| t.is_finite())
        .fold(f64::NAN, f64::min);
    let repeated = repeat.k(estimate).filter(|&k| k > 0).map(|k| {
        app.render_world_mut()
            .insert_resource(OceanPassTiming::Step);
        app.render_world_mut().insert_resource(OceanStepRepeat(k));
        let phase = run_phase(app, &config.name(), phase_frames, None);
        app.render_world_mut().insert_resource(OceanStepRepeat(1));
        // Every one of the K steps recorded the same passes (round-robin: the same cascades).
        if phase.stats.cascades == stats.cascades && stats.dispatches > 0 {
            let per_step = f64::from(phase.stats.dispatches) / f64::from(k);
            if (per_step - f64::from(stats.dispatches)).abs() > 1.0 {
                eprintln!(
                    "gpu bench: {}: {} dispatches in a frame of {k} steps, {} in one step",
                    config.name(),
                    phase.stats.dispatches,
                    stats.dispatches
                );
            }
        }
        let (span_us, span_p95_us) = median_p95(phase.spans);
        Repeated {
            k,
            span_us,
            span_p95_us,
            wall_ms: median_p95(phase.walls).0,
        }
    });

    // Errors at one common time, reached by running steps (round-robin: each cascade as last
    // updated by then, as in a running app).
    step_to(app, EVAL_TIME - f64::from(STEPS_INTO_EVAL - 1) * TIME_STEP);
    app.step(STEPS_INTO_EVAL - 1);
    let readback = Readback::of(app);
    assert!(
        (readback.time - EVAL_TIME).abs() < 1e-9,
        "clock at {}",
        readback.time
    );
    let errors = field_errors(&OceanSea::new(&settings), &readback, reference);
    let dispersion = dispersion.unwrap_or_else(|| dispersion_errors(app, &settings));
    let (bytes, minimum_bytes) = pass_bytes(config, &stats, texel_bytes);
    let hs_error = (errors.hs_gpu - errors.hs_continuous).abs() / errors.hs_continuous;
    let mss_error = (errors.mss_gpu - errors.mss_continuous).abs() / errors.mss_continuous;
    Row {
        config: config.clone(),
        pass_median_us,
        pass_p95_us,
        step_median_us,
        step_p95_us,
        wall_ms,
        update_ms,
        span_us,
        step_only_span_us,
        step_only_wall_ms,
        repeated,
        stats,
        bytes,
        minimum_bytes,
        pareto_error: hs_error.max(mss_error).max(errors.field_loss),
        errors,
        dispersion,
        pareto: false,
    }
}

/// Median CPU time of `app.update()` (main and render world, the GPU's work excluded: the app
/// waits for the GPU after each timed update), ms.
fn update_cpu_ms(app: &mut GpuApp, frames: u32) -> f64 {
    app.step(10);
    let mut times = Vec::new();
    for _ in 0..frames {
        let start = Instant::now();
        app.app.update();
        times.push(start.elapsed().as_secs_f64() * 1e3);
        app.wait_idle();
    }
    median_p95(times).0
}

/// The ocean's CPU cost per frame: the same headless app with and without `OceanPlugin`
/// (default settings, an `OceanSurface` in view of a camera, the simulation running), ms.
fn ocean_cpu_cost_ms(frames: u32) -> (f64, f64) {
    use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages};
    let scene = |app: &mut App, ocean: bool| {
        let mut image = Image::new_uninit(
            Extent3d {
                width: 256,
                height: 144,
                depth_or_array_layers: 1,
            },
            TextureDimension::D2,
            TextureFormat::Rgba8UnormSrgb,
            bevy::asset::RenderAssetUsages::RENDER_WORLD,
        );
        image.texture_descriptor.usage |=
            TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
        let target = app.world_mut().resource_mut::<Assets<Image>>().add(image);
        app.world_mut().spawn((
            Camera3d::default(),
            bevy::camera::RenderTarget::Image(target.into()),
            Transform::from_xyz(0.0, 8.0, 0.0).looking_to(Vec3::new(1.0, -0.3, 0.0), Vec3::Y),
        ));
        if ocean {
            let material = app
                .world_mut()
                .resource_mut::<Assets<OceanMaterial>>()
                .add(OceanMaterial::default());
            app.world_mut()
                .spawn((OceanSurface::default(), MeshMaterial3d(material)));
        }
    };
    let with = {
        let mut app = GpuApp::new(|app| {
            app.add_plugins(OceanPlugin);
        });
        scene(&mut app.app, true);
        update_cpu_ms(&mut app, frames)
    };
    let without = {
        let mut app = GpuApp::new(|_| {});
        scene(&mut app.app, false);
        update_cpu_ms(&mut app, frames)
    };
    (with, without)
}

/// The ceilings CSV: the device, the bandwidths, the empty dispatch, the fixed costs per
/// dispatch (`DispatchCosts`) and the ocean's CPU cost.
fn ceilings_csv(info: &wgpu::AdapterInfo, ceilings: &Ceilings, cpu_ms: (f64, f64)) -> String {
    let (with_ocean, without) = cpu_ms;
    let optional =
        |v: Option<f64>, digits: usize| v.map_or(String::new(), |v| format!("{v:.digits$}"));
    let costs = ceilings.dispatch_costs;
    let mut header = String::from(
        "device,driver,copy_bytes,buffer_copy_gbps,compute_copy_gbps,empty_dispatch_us,cpu_ms_with_ocean,cpu_ms_without,dispatch_count",
    );
    let mut values = format!(
        "{},{} {},{},{:.1},{},{},{with_ocean:.4},{without:.4},{}",
        info.name.replace(',', " "),
        info.driver.replace(',', " "),
        info.driver_info.replace(',', " "),
        ceilings.bytes,
        ceilings.copy_gbps,
        optional(ceilings.kernel_copy_gbps, 1),
        optional(ceilings.empty_dispatch_us, 2),
        costs.map_or(String::new(), |c| c.dispatches.to_string()),
    );
    let columns = costs.map(|c| c.columns());
    for (i, name) in bevy_ocean_dev::ceilings::DISPATCH_COST_COLUMNS
        .iter()
        .enumerate()
    {
        header.push(',');
        header.push_str(name);
        values.push(',');
        values.push_str(&optional(columns.and_then(|c| c[i].2), 3));
    }
    header.push_str(",dispatch_timestamps_inside_passes");
    values.push(',');
    values.push_str(&costs.map_or(String::new(), |c| c.timestamps_inside_passes.to_string()));
    format!("{header}\n{values}\n")
}

/// Merges the cuFFT CSV (if any) into the bench CSV and writes `gpu_bench.csv`,
/// `gpu_bench_ceilings.csv` and `gpu_bench.md` into `out`.
fn write_report(
    out: &std::path::Path,
    title: &str,
    bench_csv: &str,
    ceilings: &str,
    cufft: Option<&std::path::Path>,
) -> Result<(), String> {
    let mut table = Table::parse(bench_csv).map_err(|e| format!("bench CSV: {e}"))?;
    let ceilings = Table::parse(ceilings).map_err(|e| format!("ceilings CSV: {e}"))?;
    if let Some(path) = cufft {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let times =
            bench_report::parse_cufft(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let matched = bench_report::merge_cufft(&mut table, &times);
        println!(
            "cuFFT: {} timings from {}, {matched} of {} rows matched",
            times.len(),
            path.display(),
            table.rows.len()
        );
    }
    let markdown = bench_report::markdown(title, &table, Some(&ceilings));
    for (name, text) in [
        ("gpu_bench.csv", table.to_csv()),
        ("gpu_bench_ceilings.csv", ceilings.to_csv()),
        ("gpu_bench.md", markdown),
    ] {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// `--report CSV`: the report of an earlier run's CSV (and its `_ceilings.csv` beside it),
/// with `--cufft`, without a GPU.
fn rewrite_report(csv_path: &std::path::Path, options: &args::Options) -> ExitCode {
    let read = |path: &std::path::Path| {
        std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
    };
    let result = read(csv_path).and_then(|bench| {
        let ceilings_path = bench_report::ceilings_path(csv_path);
        let ceilings = read(&ceilings_path).unwrap_or_else(|_| "ceilings\n".into());
        let title = format!("bevy_ocean GPU simulation — {}", csv_path.display());
        write_report(
            &options.out,
            &title,
            &bench,
            &ceilings,
            options.cufft.as_deref(),
        )
    });
    match result {
        Ok(()) => {
            println!(
                "wrote gpu_bench.csv, gpu_bench_ceilings.csv, gpu_bench.md to {}",
                options.out.display()
            );
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("gpu bench: {message}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let options = match parse_args() {
        Ok(options) => options,
        Err(message) => {
            eprintln!("gpu bench: {message}");
            return ExitCode::from(2);
        }
    };
    if let Err(e) = std::fs::create_dir_all(&options.out) {
        eprintln!("gpu bench: cannot create {}: {e}", options.out.display());
        return ExitCode::from(2);
    }
    if let Some(path) = options.cufft.as_deref()
        && !path.is_file()
    {
        eprintln!("gpu bench: --cufft {}: no such file", path.display());
        return ExitCode::from(2);
    }
    if let Some(path) = &options.report {
        return rewrite_report(path, &options);
    }
    let adapter = chosen_adapter();
    let (warm_up, steps) = if options.quick { (5, 30) } else { (50, 500) };
    let steps = options.steps.unwrap_or(steps);
    let mut app = GpuApp::with_options(
        GpuAppOptions {
            time_step: std::time::Duration::from_secs_f64(TIME_STEP),
        },
        |app| {
            app.insert_resource(OceanSettings::default())
                .add_plugins((OceanPlugin, RenderDiagnosticsPlugin));
        },
    );
    let info = app.adapter_info();
    let mut load = (!adapter.is_software()).then(|| GpuLoad::new(&app, LOAD_BYTES));
    if let Some(load) = &load {
        // Clocks up before the ceilings are measured.
        load.submit(200);
        app.wait_idle();
    }
    let ceilings = measure(&app);
    let timestamps = !adapter.is_software()
        && app
            .render_world()
            .resource::<bevy::render::renderer::RenderDevice>()
            .features()
            .contains(bevy::render::render_resource::WgpuFeatures::TIMESTAMP_QUERY);
    let texel_bytes = match *app.app.world().resource::<OceanTexturePrecision>() {
        OceanTexturePrecision::Full => 16.0,
        OceanTexturePrecision::Half => 8.0,
    };
    println!(
        "device: {} ({:?}), driver {} {}; ceilings: buffer copy {:.0} GB/s over {} MiB, compute copy {}, empty dispatch {}",
        info.name,
        info.device_type,
        info.driver,
        info.driver_info,
        ceilings.copy_gbps,
        ceilings.bytes >> 20,
        ceilings
            .kernel_copy_gbps
            .map_or("n/a".into(), |g| format!("{g:.0} GB/s")),
        ceilings
            .empty_dispatch_us
            .map_or("n/a".into(), |u| format!("{u:.2} µs")),
    );
    match &ceilings.dispatch_costs {
        Some(costs) => println!("fixed cost per dispatch: {}", costs.summary()),
        None => println!("fixed cost per dispatch: not measured (no timestamp queries)"),
    }
    if !timestamps {
        println!(
            "note: {} — GPU times below are timestamps that do not measure a software rasteriser's work; the plot uses wall time",
            info.name
        );
    }

    // On hardware, streaming copies queued ahead of every timed frame keep the GPU at the clocks
    // it runs a game at (see `GpuLoad`): enough to outlast the frame's CPU work.
    let load = load.take().map(|load| {
        let copy_ms = ceilings
            .kernel_copy_gbps
            .map_or(1.0, |gbps| 2.0 * LOAD_BYTES as f64 / (gbps * 1e9) * 1e3);
        let frame_ms = update_cpu_ms(&mut app, 30);
        let copies = ((1.5 * frame_ms / copy_ms).ceil() as u32).clamp(1, 400);
        println!(
            "GPU load: {copies} copies of 256 MiB ({:.2} ms) queued ahead of each timed frame (frame CPU {frame_ms:.2} ms)",
            f64::from(copies) * copy_ms
        );
        (load, copies)
    });
    let mut configs = sweep(options.quick);
    if !options.only.is_empty() {
        configs.retain(|c| options.only.iter().any(|o| c.name().contains(o.as_str())));
        if configs.is_empty() {
            eprintln!(
                "gpu bench: --only {:?} matches no configuration",
                options.only
            );
            return ExitCode::from(2);
        }
    }
    let mut rows: Vec<Row> = Vec::new();
    // Keyed by (N, cascades, quality level): what the reference and dispersion depend on.
    type Key = (u32, usize, bool);
    let mut reference: Option<(Key, Vec<ReferenceFields>)> = None;
    let mut dispersion_cache: Option<(Key, (f64, f64))> = None;
    let run = Run {
        warm_up,
        steps,
        texel_bytes,
        load: load.as_ref().map(|(load, copies)| (load, *copies)),
        phase_frames: (steps / 10).max(if options.quick { 8 } else { 20 }),
        repeat: match options.repeat {
            Some(0) => RepeatPlan::Off,
            Some(k) => RepeatPlan::Fixed(k),
            // A software rasteriser's timestamps measure nothing: a few steps for the marginal
            // wall time of one.
            None if !timestamps => RepeatPlan::Fixed(if options.quick { 3 } else { 8 }),
            None => RepeatPlan::Target {
                us: options.repeat_ms * 1e3,
                min: if options.quick { 4 } else { 8 },
                max: if options.quick { 50 } else { 200 },
            },
        },
    };
    println!(
        "method 2: {} ({} frames per configuration, no load)",
        match run.repeat {
            RepeatPlan::Off => "off".to_string(),
            RepeatPlan::Fixed(k) => format!("K = {k} steps per frame"),
            RepeatPlan::Target { us, min, max } => format!(
                "K = clamp(ceil({:.1} ms / method 1's step), {min}, {max}) steps per frame",
                us * 1e-3
            ),
        },
        run.phase_frames
    );
    let started = Instant::now();
    println!(
        "{:<30} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9} {:>9} {:>9} {:>4} {:>9} {:>6} {:>9} {:>9} {:>9} {:>9}",
        "config",
        "pass1 µs",
        "pass2 µs",
        "asm µs",
        "mips µs",
        "foam µs",
        "step µs",
        "p95 µs",
        "span µs",
        "only µs",
        "wall ms",
        "K",
        "m2 µs",
        "m1/m2",
        "num L2",
        "Hs err",
        "mss err",
        "disp err"
    );
    for config in &configs {
        let key = (config.n, config.cascades, config.quality.is_some());
        let settings = config.settings();
        if reference.as_ref().is_none_or(|(k, _)| *k != key) {
            let fields = ReferenceCascade::all(&OceanSea::new(&settings))
                .iter()
                .map(|cascade| cascade.fields(EVAL_TIME))
                .collect();
            reference = Some((key, fields));
        }
        let cached = dispersion_cache
            .as_ref()
            .filter(|(k, _)| *k == key)
            .map(|(_, d)| *d);
        let row = run_config(
            &mut app,
            config,
            &run,
            &reference.as_ref().expect("computed above").1,
            cached,
        );
        if cached.is_none() {
            dispersion_cache = Some((key, row.dispersion));
        }
        let e = &row.errors;
        let methods = method_times(&row, timestamps);
        println!(
            "{:<30} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>10.1} {:>9.1} {:>9.1} {:>9.1} {:>9.2} {:>4} {:>9.1} {:>6.2}{} {:>9.1e} {:>9.4} {:>9.4} {:>9.1e}",
            config.name(),
            row.pass_median_us[0],
            row.pass_median_us[1],
            row.pass_median_us[2],
            row.pass_median_us[3],
            row.pass_median_us[4],
            row.step_median_us,
            row.step_p95_us,
            row.span_us,
            row.step_only_span_us,
            row.wall_ms,
            row.repeated.map_or("-".into(), |r| r.k.to_string()),
            methods.method2_us,
            methods.ratio,
            if methods.differs { "!" } else { " " },
            e.numerical,
            (e.hs_gpu - e.hs_continuous).abs() / e.hs_continuous,
            (e.mss_gpu - e.mss_continuous).abs() / e.mss_continuous,
            row.dispersion.0,
        );
        let finite = e.numerical.is_finite() && e.hs_gpu.is_finite() && e.mss_gpu.is_finite();
        if !finite {
            eprintln!("gpu bench: {}: non-finite error", config.name());
            return ExitCode::FAILURE;
        }
        rows.push(row);
    }
    drop(app);
    let (with_ocean, without) = ocean_cpu_cost_ms(if options.quick { 60 } else { 600 });
    println!(
        "CPU per frame (app.update, median): {with_ocean:.3} ms with the ocean, {without:.3} ms without: the ocean costs {:.3} ms{}",
        with_ocean - without,
        if adapter.is_software() {
            " (a software rasteriser renders inside app.update: not the ocean's CPU cost)"
        } else {
            ""
        }
    );
    mark_pareto(&mut rows, timestamps);
    println!(
        "non-dominated (time, error): {}",
        rows.iter()
            .filter(|r| r.pareto)
            .map(|r| r.config.name())
            .collect::<Vec<_>>()
            .join("; ")
    );

    let title = format!(
        "bevy_ocean GPU simulation: time against error — {}{}",
        info.name,
        if options.quick { " (quick)" } else { "" }
    );
    let ceilings_csv = ceilings_csv(&info, &ceilings, (with_ocean, without));
    let svg_path = options.out.join("gpu_bench.svg");
    if let Err(e) = std::fs::write(&svg_path, svg(&rows, timestamps, &title)) {
        eprintln!("gpu bench: cannot write {}: {e}", svg_path.display());
        return ExitCode::FAILURE;
    }
    let bench_csv = csv(&rows, &ceilings, timestamps);
    if let Err(message) = write_report(
        &options.out,
        &title,
        &bench_csv,
        &ceilings_csv,
        options.cufft.as_deref(),
    ) {
        eprintln!("gpu bench: {message}");
        return ExitCode::FAILURE;
    }
    println!(
        "{} configurations in {:.0} s; wrote gpu_bench.csv, gpu_bench.svg, gpu_bench_ceilings.csv, gpu_bench.md to {}",
        rows.len(),
        started.elapsed().as_secs_f64(),
        options.out.display()
    );
    ExitCode::SUCCESS
}
