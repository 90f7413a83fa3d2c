//! GPU benchmark: run time against error of the ocean simulation.
//!
//! `cargo bench --bench gpu [-- --quick] [--out DIR] [--steps N] [--only NAME,NAME] [--repeat K]
//! [--repeat-ms MS] [--cufft CUFFT.csv]`, or `-- --report BENCH.csv [--cufft CUFFT.csv]` to
//! re-write an earlier run's report (merging a cuFFT CSV) without a GPU, or `-- --bytes` to print
//! the byte model's table (each key configuration's bytes against its floor, and its dispatches)
//! without a GPU.
//!
//! Runs the simulation headless (the GPU test harness's app: `bevy_ocean_dev::harness`) over FFT
//! sizes N, cascade counts, the field sets of [`OceanFields`] (height; + slopes; + choppy
//! displacement; everything with the Jacobian and foam), the radix-2 baseline FFT, round-robin
//! cascade updates (`cascades_per_frame`), the step timed by one span alone and the quality
//! levels. For every configuration it measures:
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
//! Files: `args.rs` (the command line), `sweep.rs` (the configurations), `measure.rs` (the
//! measuring of one configuration: the two methods, the step span alone, the errors),
//! `bytes.rs` (the byte model), `errors.rs` (errors against the reference and the spectrum,
//! dispersion), `cpu.rs` (the CPU cost of a frame, with and without the ocean), `report.rs`
//! (percentiles, the Pareto front, the methods' times, the printed table, CSV and SVG),
//! `output.rs` (the ceilings CSV, the cuFFT merge and the files written, `--report`); `main.rs`
//! parses the command line, sets up the app, the ceilings and the load, runs the sweep and
//! writes the files. The Markdown report and the cuFFT merge are `bevy_ocean_dev::bench_report`
//! (tested without a GPU in `tests/gpu/bench_report.rs`).
//!
//! Byte model: the crate's (`OceanStepShape::bytes`, `src/sim/cost.rs`, which defines it and
//! its floor), in the bench's columns (`bytes.rs`).
//!
//! `--quick` (a few minutes on lavapipe): N ∈ {64, 128}, 1 and 4 cascades, 30 timed steps.

mod args;
mod bytes;
mod cpu;
mod errors;
mod measure;
mod output;
mod report;
mod sweep;

use std::{process::ExitCode, time::Instant};

use bevy::{prelude::*, render::diagnostic::RenderDiagnosticsPlugin};
use bevy_ocean::{
    prelude::*,
    reference::{ReferenceCascade, ReferenceFields},
};
use bevy_ocean_dev::{
    ceilings::{GpuLoad, measure},
    harness::{GpuApp, GpuAppOptions, chosen_adapter},
};

use args::parse_args;
use cpu::{ocean_cpu_cost_ms, update_cpu_ms};
use measure::{RepeatPlan, Row, Run, run_config};
use report::{csv, mark_pareto, print_table_header, print_table_row, svg};
use sweep::sweep;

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

/// Parses the command line (or re-writes an earlier run's report with `--report`), measures every
/// configuration of the sweep on the chosen adapter, prints the table and writes the files.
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
        return output::rewrite_report(path, &options);
    }
    if options.bytes {
        print!("{}", bytes::table());
        return ExitCode::SUCCESS;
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
    print_table_header();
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
        print_table_row(&row, timestamps);
        let e = &row.errors;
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
    let ceilings_csv = output::ceilings_csv(&info, &ceilings, (with_ocean, without));
    let svg_path = options.out.join("gpu_bench.svg");
    if let Err(e) = std::fs::write(&svg_path, svg(&rows, timestamps, &title)) {
        eprintln!("gpu bench: cannot write {}: {e}", svg_path.display());
        return ExitCode::FAILURE;
    }
    let bench_csv = csv(&rows, &ceilings, timestamps);
    if let Err(message) = output::write_report(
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
