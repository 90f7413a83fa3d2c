//! GPU benchmark: run time against error of the simulation (issue #6).
//!
//! `cargo bench --bench gpu [-- --quick] [--out DIR] [--steps N] [--only NAME,NAME]`
//!
//! Runs the simulation headless (the GPU test harness's app: `tests/gpu/harness.rs`) over FFT
//! sizes N, cascade counts, the field sets of [`OceanFields`] (height; + slopes; + choppy
//! displacement; everything with the Jacobian and foam), the radix-2 baseline FFT and the
//! update-rate and skip options of issue #7. For every configuration it measures:
//!
//! - **GPU time per pass**: timestamp queries through Bevy's render diagnostics, median and p95
//!   over the timed steps (500 by default, after 50 of warm-up), and the wall-clock time of a
//!   step including Bevy's CPU work and the wait for the GPU (the only meaningful time on a
//!   software rasteriser, whose timestamps do not measure its work);
//! - **bytes per pass** from the byte model below, as achieved GB/s and as a ratio to the copy
//!   bandwidth measured in the same run (`tests/gpu/ceilings.rs`), and the step's time against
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
//! Byte model, per updated cascade, N² texels, F packed fields, B bytes per output texel (16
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

#[path = "../tests/gpu/ceilings.rs"]
mod ceilings;
// The test harness re-exports more than the bench uses.
#[allow(unused_imports)]
#[path = "../tests/gpu/harness.rs"]
mod harness;

use std::{fmt::Write as _, path::PathBuf, process::ExitCode, time::Instant};

use bevy::{diagnostic::DiagnosticsStore, prelude::*, render::diagnostic::RenderDiagnosticsPlugin};
use bevy_ocean::{
    prelude::*,
    reference::{Field, ReferenceCascade, ReferenceFields},
    settings::OceanFields,
    sim::{OceanBuffers, OceanFrameStats, OceanImages, OceanPassTiming},
    spectrum::{self, dispersion::dispersion, phase::quantised_omega},
};
use harness::{GpuApp, GpuAppOptions, TextureData, chosen_adapter};
use rustfft::{FftPlanner, num_complex::Complex64};

/// Tiles of 1 to 4 cascades: the first `c` of these, m.
const TILES: [f32; 4] = [1000.0, 160.0, 26.0, 4.3];
/// The simulated time at which every configuration's fields are compared, s.
const EVAL_TIME: f64 = 37.25;
/// Step of the simulated clock, s: a power of two, so that steps from `EVAL_TIME − k·step`
/// land on `EVAL_TIME` exactly.
const TIME_STEP: f64 = 1.0 / 64.0;
/// Bytes of each copy of the clock-keeping load (`ceilings::GpuLoad`): larger than any L2.
const LOAD_BYTES: u64 = 256 << 20;
/// Steps run into `EVAL_TIME`: round-robin cascades are then as stale as in a running app.
const STEPS_INTO_EVAL: u32 = 8;

#[derive(Clone, Debug)]
struct Options {
    quick: bool,
    out: PathBuf,
    steps: Option<u32>,
    /// Run only configurations whose name contains one of these.
    only: Vec<String>,
}

fn parse_args() -> Result<Options, String> {
    let target =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| "target".into(), PathBuf::from);
    let mut options = Options {
        quick: false,
        out: target.join("gpu-bench"),
        steps: None,
        only: Vec::new(),
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--quick" => options.quick = true,
            // `cargo bench` passes `--bench` to every bench binary.
            "--bench" => {}
            "--out" => {
                options.out = args.next().ok_or("--out needs a directory")?.into();
            }
            "--only" => {
                let value = args.next().ok_or("--only needs comma-separated names")?;
                options.only = value.split(',').map(|v| v.trim().to_string()).collect();
            }
            "--steps" => {
                let value = args.next().ok_or("--steps needs a number")?;
                let steps: u32 = value
                    .parse()
                    .map_err(|_| format!("--steps {value}: not a whole number"))?;
                if !(10..=100_000).contains(&steps) {
                    return Err(format!("--steps {steps}: must be in [10, 100000]"));
                }
                options.steps = Some(steps);
            }
            other => {
                return Err(format!(
                    "unknown argument {other:?} (expected --quick, --out DIR, --steps N, --only NAMES)"
                ));
            }
        }
    }
    Ok(options)
}

/// One configuration of the sweep.
#[derive(Clone, Debug)]
struct Config {
    n: u32,
    cascades: usize,
    fields: OceanFields,
    algorithm: OceanFftAlgorithm,
    cascades_per_frame: u32,
    /// A quality level applied to the default settings instead of the fields above.
    quality: Option<OceanQuality>,
    /// Time only the whole step (`OceanPassTiming::Step`), no span per pass.
    step_timing_only: bool,
}

impl Config {
    fn settings(&self) -> OceanSettings {
        if let Some(level) = self.quality {
            let mut settings = OceanSettings::default();
            let full = settings.cascades.clone();
            level.apply(&mut settings, &full, bevy_ocean::fft::MAX_FFT_SIZE);
            settings.validate();
            return settings;
        }
        let mut settings = OceanSettings {
            fft_size: self.n,
            cascades: TILES[..self.cascades]
                .iter()
                .map(|&tile_length| OceanCascade { tile_length })
                .collect(),
            fields: self.fields,
            fft_algorithm: self.algorithm,
            cascades_per_frame: self.cascades_per_frame,
            // Foam only with the full field set (it needs the Jacobian).
            foam: OceanFoamSettings {
                enabled: self.fields == OceanFields::All,
                ..default()
            },
            ..default()
        };
        settings.validate();
        settings
    }

    fn name(&self) -> String {
        if let Some(level) = self.quality {
            return format!("level {level:?} ({}x{}²)", self.cascades, self.n);
        }
        let fields = match self.fields {
            OceanFields::Height => "h",
            OceanFields::Slopes => "h+slopes",
            OceanFields::Displacement => "h+slopes+D",
            OceanFields::All => "all+foam",
        };
        let mut name = format!("{}x{}² {fields}", self.cascades, self.n);
        if self.algorithm == OceanFftAlgorithm::Radix2Baseline {
            name.push_str(" radix2");
        }
        if self.cascades_per_frame > 0 {
            let _ = write!(name, " rr{}", self.cascades_per_frame);
        }
        if self.step_timing_only {
            name.push_str(" step-span");
        }
        name
    }
}

fn sweep(quick: bool) -> Vec<Config> {
    let sizes: &[u32] = if quick {
        &[64, 128]
    } else {
        &[64, 128, 256, 512, 1024]
    };
    let counts: &[usize] = if quick { &[1, 4] } else { &[1, 2, 3, 4] };
    let base = |n, cascades, fields| Config {
        n,
        cascades,
        fields,
        algorithm: OceanFftAlgorithm::Stockham,
        cascades_per_frame: 0,
        quality: None,
        step_timing_only: false,
    };
    let mut configs = Vec::new();
    for &n in sizes {
        for &cascades in counts {
            for fields in [
                OceanFields::Height,
                OceanFields::Slopes,
                OceanFields::Displacement,
                OceanFields::All,
            ] {
                configs.push(base(n, cascades, fields));
            }
        }
        // The baseline FFT, and round-robin updates (issue #7), on four cascades.
        configs.push(Config {
            algorithm: OceanFftAlgorithm::Radix2Baseline,
            ..base(n, 4, OceanFields::All)
        });
        for per_frame in [1, 2] {
            configs.push(Config {
                cascades_per_frame: per_frame,
                ..base(n, 4, OceanFields::All)
            });
        }
    }
    // What the per-pass spans (and their pipeline-statistics queries) cost: the same steps timed
    // by one span around the whole step only.
    let spans: &[(u32, usize)] = if quick {
        &[(64, 4)]
    } else {
        &[(64, 4), (256, 3), (512, 4), (1024, 4)]
    };
    for &(n, cascades) in spans {
        configs.push(Config {
            step_timing_only: true,
            ..base(n, cascades, OceanFields::All)
        });
    }
    // The quality levels, on the default sea (tiles 500, 85, 13 m).
    let levels: &[OceanQuality] = if quick {
        &[OceanQuality::Low, OceanQuality::Medium]
    } else {
        &OceanQuality::ALL
    };
    for &level in levels {
        configs.push(Config {
            quality: Some(level),
            cascades_per_frame: level.cascades_per_frame(),
            ..base(
                level.fft_size(),
                level.max_cascades().min(3),
                OceanFields::All,
            )
        });
    }
    configs
}

/// Median and 95th percentile.
fn median_p95(mut values: Vec<f64>) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    values.sort_by(f64::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    (at(0.5), at(0.95))
}

/// Passes of the algorithm, as named in the render diagnostics (`render/ocean/<pass>`).
fn passes(algorithm: OceanFftAlgorithm) -> [&'static str; 4] {
    match algorithm {
        OceanFftAlgorithm::Stockham => ["fft_rows", "fft_columns", "assemble", "mips"],
        OceanFftAlgorithm::Radix2Baseline => {
            ["fft_radix2_evolve", "fft_radix2_stages", "assemble", "mips"]
        }
    }
}

/// Bytes each pass moves per step, and the step's analytic minimum (see the module docs).
fn pass_bytes(config: &Config, stats: &OceanFrameStats, texel_bytes: f64) -> ([f64; 4], f64) {
    let n2 = f64::from(config.n) * f64::from(config.n);
    let c = f64::from(stats.cascades);
    let f = f64::from(stats.fields);
    let t = f64::from(stats.textures);
    let foam = if stats.textures == 3 { 8.0 } else { 0.0 };
    let packed = 8.0 * f * n2 * c;
    let first = 16.0 * n2 * c + packed;
    let second = match config.algorithm {
        OceanFftAlgorithm::Stockham => 2.0 * packed,
        OceanFftAlgorithm::Radix2Baseline => 2.0 * f64::from(config.n.ilog2()) * 2.0 * packed,
    };
    let assemble = packed + t * texel_bytes * n2 * c + foam * n2 * c;
    let mut mips = 0.0;
    let mut size = config.n / 2;
    while size >= 1 {
        let texels = f64::from(size) * f64::from(size);
        mips += 5.0 * texels * t * texel_bytes * c;
        size /= 2;
    }
    let minimum = 16.0 * n2 * c + t * texel_bytes * n2 * c * 4.0 / 3.0 + foam * n2 * c;
    ([first, second, assemble, mips], minimum)
}

struct Readback {
    displacement: TextureData,
    derivatives: TextureData,
    time: f64,
}

fn read(app: &GpuApp) -> Readback {
    let images = app.app.world().resource::<OceanImages>().clone();
    Readback {
        displacement: app.read_texture(&images.displacement),
        derivatives: app.read_texture(&images.derivatives),
        time: app.app.world().resource::<OceanClock>().seconds,
    }
}

/// Steps once so that the simulation runs at exactly `time`.
fn step_to(app: &mut GpuApp, time: f64) {
    app.app.world_mut().resource_mut::<OceanClock>().seconds = time - TIME_STEP;
    app.step(1);
}

/// The eight output channels: (texture, channel, reference field, scale by λ).
const CHANNELS: [(bool, u32, Field, bool); 8] = [
    (true, 0, Field::DisplacementX, true),
    (true, 1, Field::Height, false),
    (true, 2, Field::DisplacementZ, true),
    (true, 3, Field::DxDz, true),
    (false, 0, Field::SlopeX, false),
    (false, 1, Field::SlopeZ, false),
    (false, 2, Field::DxDx, true),
    (false, 3, Field::DzDz, true),
];

/// Whether the field set computes a channel (by its reference field).
fn computed(settings: &OceanSettings, field: Field) -> bool {
    let count = settings.packed_field_count();
    match field {
        Field::Height => true,
        // Rides along with h in packed field 0.
        Field::DxDz => settings.choppiness > 0.0,
        Field::SlopeX | Field::SlopeZ => count >= 2,
        Field::DisplacementX | Field::DisplacementZ => count >= 3,
        Field::DxDx | Field::DzDz => count >= 4,
    }
}

struct Errors {
    /// Worst relative L2 of a computed channel against the f64 reference.
    numerical: f64,
    /// RMS over the eight channels of their relative L2 against the full reference.
    field_loss: f64,
    hs_gpu: f64,
    hs_expected: f64,
    hs_continuous: f64,
    mss_gpu: f64,
    mss_continuous: f64,
}

fn relative_l2(gpu: &[f32], reference: &[f64], scale: f64) -> f64 {
    let (mut err, mut norm) = (0.0, 0.0);
    for (&g, &r) in gpu.iter().zip(reference) {
        err += (f64::from(g) - scale * r).powi(2);
        norm += (scale * r).powi(2);
    }
    if norm == 0.0 {
        0.0
    } else {
        (err / norm).sqrt()
    }
}

fn field_errors(
    settings: &OceanSettings,
    readback: &Readback,
    reference: &[ReferenceFields],
) -> Errors {
    let lambda = f64::from(settings.choppiness);
    let (mut numerical, mut loss_sum, mut channels) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut var_h, mut mss) = (0.0, 0.0);
    for (c, fields) in reference.iter().enumerate() {
        let c = c as u32;
        for (in_displacement, channel, field, chop) in CHANNELS {
            let texture = if in_displacement {
                &readback.displacement
            } else {
                &readback.derivatives
            };
            let scale = if chop { lambda } else { 1.0 };
            let gpu = texture.channel(c, channel);
            let error = relative_l2(&gpu, fields.get(field), scale);
            if scale == 0.0 {
                continue;
            }
            if computed(settings, field) {
                numerical = numerical.max(error);
            }
            loss_sum += error * error;
            channels += 1.0;
        }
        let h = readback.displacement.channel(c, 1);
        let mean = h.iter().map(|&v| f64::from(v)).sum::<f64>() / h.len() as f64;
        var_h += h
            .iter()
            .map(|&v| (f64::from(v) - mean).powi(2))
            .sum::<f64>()
            / h.len() as f64;
        let (sx, sz) = (
            readback.derivatives.channel(c, 0),
            readback.derivatives.channel(c, 1),
        );
        mss += sx
            .iter()
            .zip(&sz)
            .map(|(&x, &z)| f64::from(x).powi(2) + f64::from(z).powi(2))
            .sum::<f64>()
            / sx.len() as f64;
    }
    let params = settings.spectrum_params();
    Errors {
        numerical,
        field_loss: (loss_sum / channels.max(1.0)).sqrt(),
        hs_gpu: spectrum::significant_wave_height(var_h),
        hs_expected: settings.significant_wave_height(),
        hs_continuous: spectrum::significant_wave_height(spectrum::band_variance(
            &params, 1e-4, 1e4,
        )),
        mss_gpu: mss,
        mss_continuous: spectrum::band_slope_variance(&params, 1e-4, 1e4),
    }
}

/// 2D forward FFT of one real N×N layer.
fn forward_fft(planner: &mut FftPlanner<f64>, values: &[f32], n: usize) -> Vec<Complex64> {
    let mut data: Vec<Complex64> = values
        .iter()
        .map(|&v| Complex64::new(f64::from(v), 0.0))
        .collect();
    let fft = planner.plan_fft_forward(n);
    for row in data.chunks_exact_mut(n) {
        fft.process(row);
    }
    let mut column = vec![Complex64::new(0.0, 0.0); n];
    for x in 0..n {
        for y in 0..n {
            column[y] = data[y * n + x];
        }
        fft.process(&mut column);
        for y in 0..n {
            data[y * n + x] = column[y];
        }
    }
    data
}

/// Energy-weighted relative error of ω measured from the height fields at three equally spaced
/// times, against the continuous dispersion relation and against the quantised ω the
/// simulation uses. Steps the app.
fn dispersion_errors(app: &mut GpuApp, settings: &OceanSettings) -> (f64, f64) {
    // Every cascade at every one of the three times.
    app.app.insert_resource(OceanSettings {
        cascades_per_frame: 0,
        ..settings.clone()
    });
    let result = measure_dispersion(app, settings);
    app.app.insert_resource(settings.clone());
    result
}

fn measure_dispersion(app: &mut GpuApp, settings: &OceanSettings) -> (f64, f64) {
    let n = settings.fft_size as usize;
    let params = settings.spectrum_params();
    let period = f64::from(settings.loop_period);
    let bands = settings.cascade_bands();
    let mut planner = FftPlanner::new();
    let (mut weighted, mut weighted_quantised, mut weights) = (0.0, 0.0, 0.0);
    for (c, band) in bands.iter().enumerate() {
        // ωΔ ≤ 1 at the band's top: unambiguous, and well conditioned at its energetic part.
        let delta = 1.0 / dispersion(band.k_max.max(band.delta_k()), &params.dispersion);
        let mut spectra = Vec::new();
        for i in 0..3 {
            step_to(app, EVAL_TIME + delta * f64::from(i));
            let h = read(app).displacement.channel(c as u32, 1);
            spectra.push(forward_fft(&mut planner, &h, n));
        }
        let triples = spectra[0].iter().zip(&spectra[1]).zip(&spectra[2]);
        for (bin, ((&s0, &s1), &s2)) in triples.enumerate() {
            let energy = (s0.norm_sqr() + s1.norm_sqr() + s2.norm_sqr()) / 3.0;
            if energy == 0.0 || s1.norm_sqr() < 1e-6 * energy {
                continue;
            }
            let (i, j) = ((bin % n) as u32, (bin / n) as u32);
            if !spectrum::bin_is_active(i, j, n as u32, band) {
                continue;
            }
            let k = spectrum::wave_vector(i, j, n as u32, band.tile_length).length();
            let omega = dispersion(k, &params.dispersion);
            let omega_q = quantised_omega(omega, period);
            let ratio = ((s0 + s2) / (s1 * 2.0)).re.clamp(-1.0, 1.0);
            let measured = ratio.acos() / delta;
            weighted += energy * (measured - omega).abs() / omega;
            weighted_quantised += energy * (measured - omega_q).abs() / omega_q.max(1e-12);
            weights += energy;
        }
    }
    if weights == 0.0 {
        return (f64::NAN, f64::NAN);
    }
    (weighted / weights, weighted_quantised / weights)
}

struct Row {
    config: Config,
    pass_median_us: [f64; 4],
    pass_p95_us: [f64; 4],
    step_median_us: f64,
    step_p95_us: f64,
    wall_ms: f64,
    update_ms: f64,
    /// Median of the span around the whole step (`render/ocean`), µs.
    span_us: f64,
    stats: OceanFrameStats,
    bytes: [f64; 4],
    minimum_bytes: f64,
    errors: Errors,
    dispersion: (f64, f64),
    pareto_error: f64,
    pareto: bool,
}

fn wait_until_ready(app: &mut GpuApp, settings: &OceanSettings) {
    let (n, cascades) = (settings.fft_size, settings.cascades.len() as u32);
    app.step_until("the ocean simulation", 600, |app| {
        app.render_world()
            .get_resource::<OceanBuffers>()
            .is_some_and(|b| b.fft_size == n && b.cascades == cascades && !b.spectrum_pending)
    });
}

/// How every configuration is run.
struct Run<'a> {
    warm_up: u32,
    steps: u32,
    /// Bytes per output texel.
    texel_bytes: f64,
    /// The clock-keeping load and its copies per frame (hardware only).
    load: Option<(&'a ceilings::GpuLoad, u32)>,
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
    wait_until_ready(app, &settings);
    for _ in 0..warm_up {
        if let Some((load, copies)) = load {
            load.submit(copies);
        }
        app.step(1);
    }
    let names = passes(config.algorithm);
    let paths: Vec<String> = names
        .iter()
        .map(|p| format!("render/ocean/{p}/elapsed_gpu"))
        .collect();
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
            .find(|d| d.path().as_str() == "render/ocean/elapsed_gpu")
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
    let readback = read(app);
    assert!(
        (readback.time - EVAL_TIME).abs() < 1e-9,
        "clock at {}",
        readback.time
    );
    let errors = field_errors(&settings, &readback, reference);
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

/// The x axis of the plot: GPU time where timestamps measure the GPU, else wall time.
fn time_axis(row: &Row, timestamps: bool) -> f64 {
    if timestamps && row.step_median_us.is_finite() {
        row.step_median_us
    } else if timestamps && row.span_us.is_finite() {
        row.span_us
    } else {
        row.wall_ms * 1e3
    }
}

fn mark_pareto(rows: &mut [Row], timestamps: bool) {
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (time_axis(r, timestamps), r.pareto_error))
        .collect();
    for (i, row) in rows.iter_mut().enumerate() {
        let (t, e) = points[i];
        row.pareto = !points
            .iter()
            .enumerate()
            .any(|(j, &(tj, ej))| j != i && tj <= t && ej <= e && (tj < t || ej < e));
    }
}

/// The copy bandwidth the passes are compared with: the faster of the buffer copy (copy engine,
/// wall clock) and the compute copy (timestamps), GB/s.
fn bandwidth_ceiling(ceilings: &ceilings::Ceilings) -> f64 {
    ceilings
        .copy_gbps
        .max(ceilings.kernel_copy_gbps.unwrap_or(0.0))
}

fn csv(rows: &[Row], ceilings: &ceilings::Ceilings) -> String {
    let ceiling = bandwidth_ceiling(ceilings);
    let mut out = String::from(
        "config,n,cascades,fields,algorithm,cascades_per_frame,updated_cascades,packed_fields,textures,dispatches,\
         pass1_us,pass1_p95_us,pass2_us,pass2_p95_us,assemble_us,assemble_p95_us,mips_us,mips_p95_us,\
         step_us,step_p95_us,step_span_us,wall_ms,update_cpu_ms,pass1_gbps,pass2_gbps,assemble_gbps,mips_gbps,\
         pass1_copy_ratio,pass2_copy_ratio,assemble_copy_ratio,mips_copy_ratio,minimum_mb,minimum_time_ratio,\
         numerical_l2,field_loss,hs_gpu_m,hs_expected_m,hs_continuous_m,mss_gpu,mss_continuous,\
         dispersion_error,dispersion_error_quantised,pareto_error,pareto\n",
    );
    for r in rows {
        let c = &r.config;
        let _ = write!(
            out,
            "{},{},{},{:?},{:?},{},{},{},{},{},",
            r.config.name(),
            c.n,
            c.cascades,
            c.fields,
            c.algorithm,
            c.cascades_per_frame,
            r.stats.cascades,
            r.stats.fields,
            r.stats.textures,
            r.stats.dispatches
        );
        for i in 0..4 {
            let _ = write!(out, "{:.2},{:.2},", r.pass_median_us[i], r.pass_p95_us[i]);
        }
        let _ = write!(
            out,
            "{:.2},{:.2},{:.2},{:.3},{:.3},",
            r.step_median_us, r.step_p95_us, r.span_us, r.wall_ms, r.update_ms
        );
        let gbps: Vec<f64> = (0..4)
            .map(|i| r.bytes[i] / (r.pass_median_us[i] * 1e-6) / 1e9)
            .collect();
        for g in &gbps {
            let _ = write!(out, "{g:.1},");
        }
        for g in &gbps {
            let _ = write!(out, "{:.3},", g / ceiling);
        }
        let minimum_us = r.minimum_bytes / (ceiling * 1e9) * 1e6;
        let _ = writeln!(
            out,
            "{:.3},{:.3},{:.3e},{:.4},{:.4},{:.4},{:.4},{:.6},{:.6},{:.3e},{:.3e},{:.4e},{}",
            r.minimum_bytes / 1e6,
            r.step_median_us / minimum_us,
            r.errors.numerical,
            r.errors.field_loss,
            r.errors.hs_gpu,
            r.errors.hs_expected,
            r.errors.hs_continuous,
            r.errors.mss_gpu,
            r.errors.mss_continuous,
            r.dispersion.0,
            r.dispersion.1,
            r.pareto_error,
            r.pareto
        );
    }
    out
}

/// A log–log scatter of time against error; non-dominated configurations in red, joined.
fn svg(rows: &[Row], timestamps: bool, title: &str) -> String {
    let (width, height, margin) = (960.0, 640.0, 80.0);
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (time_axis(r, timestamps).max(1e-3), r.pareto_error.max(1e-7)))
        .collect();
    let (mut tx0, mut tx1) = (f64::MAX, f64::MIN);
    let (mut ey0, mut ey1) = (f64::MAX, f64::MIN);
    for &(t, e) in &points {
        tx0 = tx0.min(t.log10());
        tx1 = tx1.max(t.log10());
        ey0 = ey0.min(e.log10());
        ey1 = ey1.max(e.log10());
    }
    let (tx0, tx1) = (tx0.floor(), tx1.ceil().max(tx0.floor() + 1.0));
    let (ey0, ey1) = (ey0.floor(), ey1.ceil().max(ey0.floor() + 1.0));
    let x = |t: f64| margin + (t.log10() - tx0) / (tx1 - tx0) * (width - 2.0 * margin);
    let y = |e: f64| height - margin - (e.log10() - ey0) / (ey1 - ey0) * (height - 2.0 * margin);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" font-family=\"sans-serif\" font-size=\"11\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{title}</text>\n",
        width / 2.0
    );
    for decade in tx0 as i32..=tx1 as i32 {
        let px = x(10f64.powi(decade));
        let _ = writeln!(
            s,
            "<line x1=\"{px}\" y1=\"{margin}\" x2=\"{px}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{px}\" y=\"{}\" text-anchor=\"middle\">10^{decade} µs</text>",
            height - margin,
            height - margin + 18.0
        );
    }
    for decade in ey0 as i32..=ey1 as i32 {
        let py = y(10f64.powi(decade));
        let _ = writeln!(
            s,
            "<line x1=\"{margin}\" y1=\"{py}\" x2=\"{}\" y2=\"{py}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{py}\" text-anchor=\"end\">10^{decade}</text>",
            width - margin,
            margin - 6.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{} per step (log)</text>\n\
         <text x=\"20\" y=\"{}\" transform=\"rotate(-90 20 {})\" text-anchor=\"middle\">error: max(H_s, mean-square slope, field-set loss), relative (log)</text>",
        width / 2.0,
        height - 30.0,
        if timestamps { "GPU time" } else { "wall time" },
        height / 2.0,
        height / 2.0
    );
    let mut front: Vec<(f64, f64)> = rows
        .iter()
        .zip(&points)
        .filter(|(r, _)| r.pareto)
        .map(|(_, &p)| p)
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let path: Vec<String> = front
        .iter()
        .map(|&(t, e)| format!("{:.1},{:.1}", x(t), y(e)))
        .collect();
    let _ = writeln!(
        s,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#c00\" stroke-width=\"1.5\"/>",
        path.join(" ")
    );
    for (row, &(t, e)) in rows.iter().zip(&points) {
        let (colour, radius) = if row.pareto {
            ("#c00", 4.5)
        } else {
            ("#357", 3.0)
        };
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{radius}\" fill=\"{colour}\"><title>{}: {t:.1} µs, {e:.2e}</title></circle>",
            x(t),
            y(e),
            row.config.name()
        );
        if row.pareto {
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#c00\">{}</text>",
                x(t) + 6.0,
                y(e) - 6.0,
                row.config.name()
            );
        }
    }
    s.push_str("</svg>\n");
    s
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
    let mut load = (!adapter.is_software()).then(|| ceilings::GpuLoad::new(&app, LOAD_BYTES));
    if let Some(load) = &load {
        // Clocks up before the ceilings are measured.
        load.submit(200);
        app.wait_idle();
    }
    let ceilings = ceilings::measure(&app);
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
            let fields = ReferenceCascade::all(&settings)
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
