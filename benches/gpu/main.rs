//! GPU benchmark: run time against error of the simulation (issue #6).
//!
//! `cargo bench --bench gpu [-- --quick] [--out DIR] [--steps N] [--only NAME,NAME]`
//!
//! Runs the simulation headless (the GPU test harness's app: `bevy_ocean_dev::harness`) over FFT
//! sizes N, cascade counts, the field sets of [`OceanFields`] (height; + slopes; + choppy
//! displacement; everything with the Jacobian and foam), the radix-2 baseline FFT and the
//! update-rate and skip options of issue #7. For every configuration it measures:
//!
//! - **GPU time per pass**: timestamp queries through Bevy's render diagnostics, median and p95
//!   over the timed steps (500 by default, after 50 of warm-up), and the wall-clock time of a
//!   step including Bevy's CPU work and the wait for the GPU (the only meaningful time on a
//!   software rasteriser, whose timestamps do not measure its work);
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
//! `$CARGO_TARGET_DIR/gpu-bench`, else `target/gpu-bench`), with the ceilings in
//! `gpu_bench_ceilings.csv`.
//!
//! Files: `args.rs` (the command line), `sweep.rs` (the configurations), `bytes.rs` (the byte
//! model), `errors.rs` (errors against the reference and the spectrum, dispersion),
//! `report.rs` (percentiles, the Pareto front, CSV and SVG); `main.rs` runs them.
//!
//! Byte model (`bytes.rs`), per updated cascade, N² texels, F packed fields, B bytes per output texel (16
//! for Rgba32Float), T output textures (2, or 3 with foam):
//! - `fft_rows`: reads h₀ (16 B per bin), writes F × 8 B; `fft_columns`: reads and writes
//!   F × 8 B;
//! - `assemble`: reads F × 8 B, writes T × B, reads and writes the foam state (4 + 4 B) with
//!   foam;
//! - `mips`: per level ℓ ≥ 1, reads the 4 texels of level ℓ − 1 and writes one, T × B each;
//! - radix-2 baseline: evolution as `fft_rows`; each of the 2 log₂N stages reads and writes
//!   F × 8 B (the butterfly table is not counted);
//! - analytic minimum of a step: read h₀ once, write the outputs with their mip chains once
//!   (T × B × 4/3), and the foam state's read and write: what any implementation must move.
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
    sim::{OceanFrameStats, OceanPass, OceanPassTiming, STEP_SPAN_PATH},
};
use bevy_ocean_dev::{
    ceilings::{GpuLoad, measure},
    harness::{GpuApp, GpuAppOptions, chosen_adapter},
    metrics::Readback,
};

use args::parse_args;
use bytes::pass_bytes;
use errors::{Errors, dispersion_errors, field_errors, step_to};
use report::{csv, mark_pareto, median_p95, svg};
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

pub(crate) struct Row {
    pub(crate) config: Config,
    pub(crate) pass_median_us: [f64; 4],
    pass_p95_us: [f64; 4],
    pub(crate) step_median_us: f64,
    step_p95_us: f64,
    pub(crate) wall_ms: f64,
    pub(crate) update_ms: f64,
    /// Median of the span around the whole step (`render/ocean`), µs.
    pub(crate) span_us: f64,
    pub(crate) stats: OceanFrameStats,
    pub(crate) bytes: [f64; 4],
    pub(crate) minimum_bytes: f64,
    pub(crate) errors: Errors,
    pub(crate) dispersion: (f64, f64),
    pub(crate) pareto_error: f64,
    pub(crate) pareto: bool,
}

fn wait_until_ready(app: &mut GpuApp) {
    app.step_until("the ocean simulation", 600, |app| ocean_simulates(&app.app));
}

/// How every configuration is run.
struct Run<'a> {
    warm_up: u32,
    steps: u32,
    /// Bytes per output texel.
    texel_bytes: f64,
    /// The clock-keeping load and its copies per frame (hardware only).
    load: Option<(&'a GpuLoad, u32)>,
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
    } = *run;
    let settings = config.settings();
    app.app.insert_resource(settings.clone());
    app.render_world_mut()
        .insert_resource(if config.step_timing_only {
            OceanPassTiming::Step
        } else {
            OceanPassTiming::PerPass
        });
    wait_until_ready(app);
    for _ in 0..warm_up {
        if let Some((load, copies)) = load {
            load.submit(copies);
        }
        app.step(1);
    }
    let paths: Vec<String> = OceanPass::step(config.algorithm)
        .iter()
        .map(|pass| pass.gpu_time_path())
        .collect();
    let step_span = format!("{STEP_SPAN_PATH}/elapsed_gpu");
    let mut samples: [Vec<f64>; 4] = Default::default();
    let mut span_samples = Vec::new();
    let mut span_seen: Option<Instant> = None;
    let mut step_samples = Vec::new();
    let mut last_seen: [Option<Instant>; 4] = [None; 4];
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
        let store = app.app.world().resource::<DiagnosticsStore>();
        let mut fresh = [None; 4];
        for (i, path) in paths.iter().enumerate() {
            let Some(measurement) = store
                .iter()
                .find(|d| d.path().as_str() == path.as_str())
                .and_then(|d| d.measurement())
            else {
                continue;
            };
            if last_seen[i] != Some(measurement.time) {
                last_seen[i] = Some(measurement.time);
                fresh[i] = Some(measurement.value * 1e3);
                samples[i].push(measurement.value * 1e3);
            }
        }
        if let [Some(a), Some(b), Some(c), Some(d)] = fresh {
            step_samples.push(a + b + c + d);
        }
        if let Some(measurement) = store
            .iter()
            .find(|d| d.path().as_str() == step_span)
            .and_then(|d| d.measurement())
            && span_seen != Some(measurement.time)
        {
            span_seen = Some(measurement.time);
            span_samples.push(measurement.value * 1e3);
        }
    }
    let mut pass_median_us = [f64::NAN; 4];
    let mut pass_p95_us = [f64::NAN; 4];
    if config.step_timing_only {
        // The store keeps the per-pass diagnostics of earlier configurations: not this one's.
        samples = Default::default();
        step_samples.clear();
    }
    for i in 0..4 {
        (pass_median_us[i], pass_p95_us[i]) = median_p95(std::mem::take(&mut samples[i]));
    }
    let (step_median_us, step_p95_us) = median_p95(step_samples);
    let (wall_ms, _) = median_p95(wall);
    let (update_ms, _) = median_p95(cpu);
    let (span_us, _) = median_p95(span_samples);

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
    };
    let started = Instant::now();
    println!(
        "{:<30} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "config",
        "pass1 µs",
        "pass2 µs",
        "asm µs",
        "mips µs",
        "step µs",
        "p95 µs",
        "span µs",
        "wall ms",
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
        println!(
            "{:<30} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>10.1} {:>9.1} {:>9.1} {:>9.2} {:>9.1e} {:>9.4} {:>9.4} {:>9.1e}",
            config.name(),
            row.pass_median_us[0],
            row.pass_median_us[1],
            row.pass_median_us[2],
            row.pass_median_us[3],
            row.step_median_us,
            row.step_p95_us,
            row.span_us,
            row.wall_ms,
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
    let ceilings_csv = format!(
        "device,driver,copy_bytes,buffer_copy_gbps,compute_copy_gbps,empty_dispatch_us,cpu_ms_with_ocean,cpu_ms_without\n{},{} {},{},{:.1},{},{},{with_ocean:.4},{without:.4}\n",
        info.name.replace(',', " "),
        info.driver.replace(',', " "),
        info.driver_info.replace(',', " "),
        ceilings.bytes,
        ceilings.copy_gbps,
        ceilings
            .kernel_copy_gbps
            .map_or("".into(), |g| format!("{g:.1}")),
        ceilings
            .empty_dispatch_us
            .map_or("".into(), |u| format!("{u:.2}")),
    );
    for (name, text) in [
        ("gpu_bench.csv", csv(&rows, &ceilings)),
        ("gpu_bench.svg", svg(&rows, timestamps, &title)),
        ("gpu_bench_ceilings.csv", ceilings_csv),
    ] {
        let path = options.out.join(name);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("gpu bench: cannot write {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    println!(
        "{} configurations in {:.0} s; wrote gpu_bench.csv, gpu_bench.svg, gpu_bench_ceilings.csv to {}",
        rows.len(),
        started.elapsed().as_secs_f64(),
        options.out.display()
    );
    ExitCode::SUCCESS
}
