//! The measuring of one configuration: takes the headless app, a [`Config`], how to run it
//! ([`Run`]: warm-up, timed steps, the clock-keeping load, method 2's K) and the f64 reference
//! fields at [`EVAL_TIME`], and produces its [`Row`]: method 1's per-pass and step spans, the
//! step span alone, method 2's K steps per submission, the wall and CPU times, the bytes per
//! pass and the errors.

use std::time::Instant;

use bevy::{diagnostic::DiagnosticsStore, prelude::*};
use bevy_ocean::{
    headless::ocean_simulates,
    prelude::*,
    reference::ReferenceFields,
    sim::{OceanFrameStats, OceanPass, OceanPassTiming, OceanStepRepeat, STEP_SPAN_PATH},
};
use bevy_ocean_dev::{ceilings::GpuLoad, harness::GpuApp, metrics::Readback};

use crate::{
    EVAL_TIME, PASSES, STEPS_INTO_EVAL, TIME_STEP,
    bytes::pass_bytes,
    errors::{Errors, dispersion_errors, field_errors, step_to},
    report::median_p95,
    sweep::Config,
};

/// The measurements of one configuration: a row of the table, the CSV and the plot.
pub(crate) struct Row {
    /// The configuration measured.
    pub(crate) config: Config,
    /// Median GPU time of each pass (method 1), µs: the two FFT passes, assembly, mips, foam
    /// (NaN where the pass does not run).
    pub(crate) pass_median_us: [f64; PASSES],
    /// The 95th percentile of each pass's GPU time (method 1), µs, in the same columns.
    pub(crate) pass_p95_us: [f64; PASSES],
    /// Method 1: the sum of a step's pass spans, median, µs.
    pub(crate) step_median_us: f64,
    /// Method 1: the sum of a step's pass spans, 95th percentile, µs.
    pub(crate) step_p95_us: f64,
    /// Median wall time of a method 1 frame (the update and the wait for the GPU), ms.
    pub(crate) wall_ms: f64,
    /// Median CPU time of a method 1 frame's `app.update()` (before the wait for the GPU), ms.
    pub(crate) update_ms: f64,
    /// Median of the span around the whole step (`render/ocean`), µs: with the per-pass spans
    /// inside it (method 1's frames).
    pub(crate) span_us: f64,
    /// The step's span without per-pass spans, one step per frame, the load as in method 1
    /// (median, µs).
    pub(crate) step_only_span_us: f64,
    /// The wall time of those frames (median, ms).
    pub(crate) step_only_wall_ms: f64,
    /// Method 2: K steps in one submission, no load (`None`: not run).
    pub(crate) repeated: Option<Repeated>,
    /// The frame statistics of the method 1 step that updated the most cascades.
    pub(crate) stats: OceanFrameStats,
    /// Bytes each pass moves per step (the byte model, `bytes.rs`), in the per-pass columns.
    pub(crate) bytes: [f64; PASSES],
    /// Bytes the step must move at least (the byte model's analytic minimum).
    pub(crate) minimum_bytes: f64,
    /// The errors against the reference and the spectrum.
    pub(crate) errors: Errors,
    /// The dispersion error: against the continuous ω(k), and against the quantised ω.
    pub(crate) dispersion: (f64, f64),
    /// The largest of the wave-height error, the slope error and the field-set loss.
    pub(crate) pareto_error: f64,
    /// Non-dominated in (time, Pareto error), set by `report::mark_pareto`.
    pub(crate) pareto: bool,
}

/// Method 2 of a configuration: `OceanStepRepeat(k)`, `OceanPassTiming::Step`, no load.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Repeated {
    /// Steps recorded per frame.
    pub(crate) k: u32,
    /// The step span of a frame (all K steps): median, µs.
    pub(crate) span_us: f64,
    /// The step span of a frame: 95th percentile, µs.
    pub(crate) span_p95_us: f64,
    /// Wall time of a frame of K steps, median, ms.
    pub(crate) wall_ms: f64,
}

/// The column of a pass in the per-pass times: the first FFT pass, the second, the assembly,
/// the mips, the foam.
fn pass_slot(pass: OceanPass) -> usize {
    match pass {
        OceanPass::FftRows | OceanPass::Radix2Evolve | OceanPass::InitialSpectrum => 0,
        OceanPass::FftColumns | OceanPass::Radix2Butterfly => 1,
        OceanPass::Assemble => 2,
        OceanPass::Mips => 3,
        OceanPass::Foam => 4,
    }
}

/// Steps the app (at most 600 frames) until the GPU simulates its current sea: the spectrum
/// computed, the fields written every frame.
fn wait_until_ready(app: &mut GpuApp) {
    app.step_until("the ocean simulation", 600, |app| ocean_simulates(&app.app));
}

/// How method 2 picks K, the steps recorded per frame.
#[derive(Clone, Copy, Debug)]
pub(crate) enum RepeatPlan {
    /// Method 2 is not run.
    Off,
    /// This K for every configuration.
    Fixed(u32),
    /// K = clamp(ceil(target / estimate), min, max), the estimate from method 1.
    Target {
        /// The span a frame's K steps aim at, µs.
        us: f64,
        /// The smallest K.
        min: u32,
        /// The largest K.
        max: u32,
    },
}

impl RepeatPlan {
    /// K for a configuration whose step method 1 measured at `estimate_us` (`None`: no
    /// method 2).
    pub(crate) fn k(self, estimate_us: f64) -> Option<u32> {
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
pub(crate) struct Run<'a> {
    /// Untimed steps after the simulation is ready.
    pub(crate) warm_up: u32,
    /// Timed steps of method 1.
    pub(crate) steps: u32,
    /// Bytes per output texel.
    pub(crate) texel_bytes: f64,
    /// The clock-keeping load and its copies per frame (hardware only).
    pub(crate) load: Option<(&'a GpuLoad, u32)>,
    /// Frames of the step-only (method 1, no per-pass spans) and repeated (method 2) phases.
    pub(crate) phase_frames: u32,
    /// How method 2 picks K.
    pub(crate) repeat: RepeatPlan,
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
    /// The step span of every frame that reported a new one, µs.
    spans: Vec<f64>,
    /// The wall time of every frame, ms.
    walls: Vec<f64>,
    /// The frame statistics of the last frame.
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

/// Measures one configuration: method 1 (`run.steps` frames, per-pass spans unless
/// `config.step_timing_only`), the step span alone, method 2, then the errors at
/// [`EVAL_TIME`] against `reference` and the dispersion (measured unless `dispersion` is given:
/// it depends only on N, the cascades and the quality level).
pub(crate) fn run_config(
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
    let mip_levels = app
        .render_world()
        .resource::<bevy_ocean::device::OceanDeviceLimits>()
        .mip_levels_per_dispatch;
    let (bytes, minimum_bytes) = pass_bytes(config, &stats, texel_bytes, mip_levels);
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
