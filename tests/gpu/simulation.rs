//! The GPU simulation against the f64 CPU reference (`bevy_ocean::reference`): every output
//! field of every cascade, the mips, exact periodic time, foam per second, and that the initial
//! spectrum is rebuilt only when its settings change.

use std::time::Duration;

use bevy::prelude::*;
use bevy_ocean::{
    foam::{CascadeDerivatives, MipChain, summed_jacobian},
    headless::ocean_simulates,
    prelude::*,
    reference::{Field, ReferenceCascade, ReferenceFields, ReferenceFoam},
    sim::{OceanFrameStats, OceanImages, OceanPass, OceanSimulationStatus, OceanTexturePrecision},
};

use bevy_ocean_dev::{
    harness::{GpuApp, GpuAppOptions, TextureData},
    metrics::{FIELD_CHANNELS, relative_l2},
};

/// Small but complete: two cascades, swell, finite depth, capillary waves, strong chop.
fn test_settings() -> OceanSettings {
    OceanSettings {
        fft_size: 64,
        depth: OceanDepth::Finite(30.0),
        wind_speed: 14.0,
        wind_direction: 30.0,
        fetch: 200_000.0,
        swell: 0.3,
        spread_blend: 0.9,
        choppiness: 1.2,
        seed: 42,
        cascades: vec![
            OceanCascade { tile_length: 120.0 },
            OceanCascade { tile_length: 21.0 },
        ],
        ..default()
    }
}

fn ocean_app(settings: OceanSettings, time_step: Duration) -> GpuApp {
    ocean_app_with(settings, time_step, None)
}

fn ocean_app_with(
    settings: OceanSettings,
    time_step: Duration,
    precision: Option<OceanTexturePrecision>,
) -> GpuApp {
    let mut app = GpuApp::with_options(GpuAppOptions { time_step }, |app| {
        if let Some(precision) = precision {
            app.insert_resource(precision);
        }
        app.insert_resource(settings).add_plugins(OceanPlugin);
    });
    wait_for_simulation(&mut app);
    app
}

/// Steps until the simulation has run for the current settings (shaders load asynchronously).
fn wait_for_simulation(app: &mut GpuApp) {
    app.step_until("the ocean simulation", 300, |app| ocean_simulates(&app.app));
}

fn reference_fields(settings: &OceanSettings, time: f64) -> Vec<ReferenceFields> {
    ReferenceCascade::all(&OceanSea::new(settings))
        .iter()
        .map(|cascade| cascade.fields(time))
        .collect()
}

pub(crate) use bevy_ocean_dev::metrics::Readback;

pub(crate) fn read(app: &GpuApp) -> Readback {
    Readback::of(app)
}

/// Every channel of every texture of every cascade within `tolerance` (relative L2) of the
/// reference; returns the worst error.
pub(crate) fn compare_with_reference(
    readback: &Readback,
    settings: &OceanSettings,
    tolerance: f64,
) -> f64 {
    let lambda = f64::from(settings.choppiness);
    let reference = reference_fields(settings, readback.time);
    let mut worst: f64 = 0.0;
    for (c, fields) in reference.iter().enumerate() {
        let c = c as u32;
        for channel in &FIELD_CHANNELS {
            let name = channel.name;
            let error = relative_l2(
                &readback.channel(channel, c),
                &channel.expected(fields, lambda),
            );
            eprintln!("cascade {c} {name}: relative L2 {error:.2e}");
            assert!(
                error < tolerance,
                "cascade {c} {name}: relative L2 error {error:.2e} ≥ {tolerance:.0e}"
            );
            worst = worst.max(error);
        }
    }
    worst
}

/// Full precision (rgba32float): f32 spectrum, f32 FFT with f64 twiddles, exact integer
/// phases. Measured on lavapipe (2026-12-16): 4.1e-6 for the mixed-radix kernel and 4.0e-6 for
/// the radix-2 baseline (the f32 spectrum and phases dominate, not the transform); the bound is
/// the accuracy target of the FFT (docs/physics.md, *FFT*).
pub(crate) const REFERENCE_TOLERANCE: f64 = 5e-6;
/// Half precision (rgba16float): the 11-bit mantissa (ε/2 = 2.4e-4) dominates. Measured: 4.4e-4.
const HALF_TOLERANCE: f64 = 1e-3;

#[test]
fn fields_match_the_cpu_reference_at_n_64_and_256() {
    for fft_size in [64, 256] {
        let settings = OceanSettings {
            fft_size,
            ..test_settings()
        };
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
        assert_eq!(
            *app.app.world().resource::<OceanTexturePrecision>(),
            OceanTexturePrecision::Full,
            "the test adapter cannot filter f32 textures: install a current Mesa (lavapipe)"
        );
        app.step(3);
        let readback = read(&app);
        assert_eq!(readback.displacement.layers, 2);
        assert_eq!(readback.displacement.width, fft_size);
        for texture in [
            &readback.displacement,
            &readback.derivatives,
            &readback.foam,
        ] {
            assert!(texture.all_finite());
        }
        let worst = compare_with_reference(&readback, &settings, REFERENCE_TOLERANCE);
        eprintln!("N = {fft_size}: worst relative L2 error against the f64 reference: {worst:.2e}");
        // The fields are not trivially small: the sea has its expected height.
        let h = readback.displacement.channel(0, 1);
        let rms = (h.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>() / h.len() as f64).sqrt();
        assert!(rms > 0.1, "rms height {rms}");
    }
}

#[test]
fn radix2_baseline_matches_the_reference_and_switches_live() {
    let settings = OceanSettings {
        fft_algorithm: OceanFftAlgorithm::Radix2Baseline,
        ..test_settings()
    };
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    app.step(2);
    let worst = compare_with_reference(&read(&app), &settings, REFERENCE_TOLERANCE);
    eprintln!("radix-2 baseline: worst relative L2 error {worst:.2e}");
    for algorithm in [
        OceanFftAlgorithm::Stockham,
        OceanFftAlgorithm::Radix2Baseline,
    ] {
        let switched = OceanSettings {
            fft_algorithm: algorithm,
            fft_size: 128,
            ..settings.clone()
        };
        app.app.insert_resource(switched.clone());
        wait_for_simulation(&mut app);
        app.step(1);
        compare_with_reference(&read(&app), &switched, REFERENCE_TOLERANCE);
    }
}

#[test]
fn zero_choppiness_skips_the_displacement_transforms() {
    let settings = OceanSettings {
        choppiness: 0.0,
        ..test_settings()
    };
    for algorithm in [
        OceanFftAlgorithm::Stockham,
        OceanFftAlgorithm::Radix2Baseline,
    ] {
        let settings = OceanSettings {
            fft_algorithm: algorithm,
            ..settings.clone()
        };
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
        app.step(1);
        let frame = app.render_world().resource::<OceanFrameStats>().fields;
        assert_eq!(frame, 2, "{algorithm:?}: {frame} packed fields transformed");
        let readback = read(&app);
        // No displacement, J = 1 exactly, the height still the reference's.
        for c in 0..2 {
            assert!(
                readback
                    .displacement
                    .channel(c, 0)
                    .iter()
                    .all(|&v| v == 0.0)
            );
            assert!(
                readback
                    .displacement
                    .channel(c, 2)
                    .iter()
                    .all(|&v| v == 0.0)
            );
        }
        // The summed surface does not fold either: J = 1 on the whole foam grid.
        assert!(readback.foam.channel(0, 1).iter().all(|&j| j == 1.0));
        let reference = reference_fields(&settings, readback.time);
        let h = readback.displacement.channel(0, 1);
        let error = relative_l2(&h, reference[0].get(Field::Height));
        assert!(
            error < REFERENCE_TOLERANCE,
            "{algorithm:?}: h error {error:.2e}"
        );
    }
}

#[test]
fn half_precision_fields_match_within_f16_rounding() {
    let settings = test_settings();
    let mut app = ocean_app_with(
        settings.clone(),
        Duration::from_secs_f64(1.0 / 60.0),
        Some(OceanTexturePrecision::Half),
    );
    app.step(2);
    let readback = read(&app);
    assert_eq!(
        readback.displacement.format,
        OceanTexturePrecision::Half.format()
    );
    let worst = compare_with_reference(&readback, &settings, HALF_TOLERANCE);
    eprintln!("half precision: worst relative L2 error {worst:.2e}");
}

#[test]
fn a_settings_change_shows_on_the_next_frame() {
    let settings = test_settings();
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    for change in [
        OceanSettings {
            wind_speed: 5.0,
            ..settings.clone()
        },
        OceanSettings {
            choppiness: 0.4,
            seed: 3,
            ..settings.clone()
        },
        OceanSettings {
            depth: OceanDepth::Deep,
            cascades: vec![
                OceanCascade { tile_length: 300.0 },
                OceanCascade { tile_length: 40.0 },
            ],
            ..settings.clone()
        },
    ] {
        app.app.insert_resource(change.clone());
        app.step(1);
        compare_with_reference(&read(&app), &change, REFERENCE_TOLERANCE);
    }
}

#[test]
fn parameter_fuzz_never_puts_nan_or_inf_in_any_texture() {
    // A small deterministic generator (no dependency): xorshift64*.
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut app = ocean_app(test_settings(), Duration::from_secs_f64(1.0 / 30.0));
    let sizes = [64, 128, 256, 512, 1024];
    for round in 0..12 {
        let mut pick = |lo: f64, hi: f64| lo + (hi - lo) * next();
        let fft_size = sizes[round % sizes.len()];
        let cascade_count = if fft_size >= 512 { 1 } else { 1 + round % 4 };
        let depth = match round % 3 {
            0 => OceanDepth::Deep,
            1 => OceanDepth::Finite(pick(0.0, 5.0) as f32),
            _ => OceanDepth::Finite(pick(0.0, 1e5) as f32),
        };
        let settings = OceanSettings {
            wind_speed: [0.0, 60.0, pick(0.0, 60.0)][round % 3] as f32,
            fetch: [0.0, 1e8, pick(0.0, 1e8)][(round / 3) % 3] as f32,
            depth,
            peak_enhancement: pick(1.0, 7.0) as f32,
            choppiness: pick(0.0, 3.0) as f32,
            swell: pick(0.0, 1.0) as f32,
            fft_size,
            cascades: (0..cascade_count)
                .map(|_| OceanCascade {
                    tile_length: 10f64.powf(pick(-1.0, 4.0)) as f32,
                })
                .collect(),
            seed: round as u32,
            ..test_settings()
        };
        app.app.insert_resource(settings.clone());
        wait_for_simulation(&mut app);
        app.step(2);
        let readback = read(&app);
        for (name, texture) in [
            ("displacement", &readback.displacement),
            ("derivatives", &readback.derivatives),
            ("foam", &readback.foam),
        ] {
            assert!(
                texture.all_finite(),
                "round {round}: NaN or Inf in {name} for {settings:?}"
            );
        }
    }
}

#[test]
fn exact_time_after_thirty_days_and_one_loop_period() {
    let settings = test_settings();
    let period = f64::from(settings.loop_period);
    let thirty_days = 30.0 * 86_400.0;
    let mut readbacks = Vec::new();
    for start in [thirty_days, thirty_days + period] {
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(0.02));
        app.step(1);
        app.app.world_mut().resource_mut::<OceanClock>().seconds = start;
        app.step(2);
        let readback = read(&app);
        compare_with_reference(&readback, &settings, REFERENCE_TOLERANCE);
        readbacks.push(readback);
    }
    // Same phase ticks at t and t + T: identical to the last bit.
    assert_eq!(
        readbacks[0].displacement.texels, readbacks[1].displacement.texels,
        "the ocean at t and t + T differ"
    );
    assert_eq!(
        readbacks[0].derivatives.texels,
        readbacks[1].derivatives.texels
    );
}

#[test]
fn mips_are_box_filtered_levels() {
    let settings = test_settings();
    let mut app = ocean_app(settings, Duration::from_secs_f64(1.0 / 60.0));
    app.step(3);
    let images = app.app.world().resource::<OceanImages>().clone();
    for handle in [&images.displacement, &images.derivatives, &images.foam] {
        let mut previous = app.read_texture_mip(handle, 0);
        for mip in 1..=6 {
            let level = app.read_texture_mip(handle, mip);
            assert_eq!(level.width, 64 >> mip);
            for layer in 0..level.layers {
                for y in 0..level.height {
                    for x in 0..level.width {
                        for c in 0..4 {
                            let mean = 0.25
                                * (previous.get(2 * x, 2 * y, layer, c)
                                    + previous.get(2 * x + 1, 2 * y, layer, c)
                                    + previous.get(2 * x, 2 * y + 1, layer, c)
                                    + previous.get(2 * x + 1, 2 * y + 1, layer, c));
                            let got = level.get(x, y, layer, c);
                            // One f16 rounding of the mean.
                            assert!(
                                (got - mean).abs() <= 1e-3 * mean.abs().max(1e-2),
                                "mip {mip} ({x}, {y}, {layer}) channel {c}: {got} vs {mean}"
                            );
                        }
                    }
                }
            }
            previous = level;
        }
    }
}

#[test]
fn foam_grows_and_decays_per_second_not_per_frame() {
    // Phase 1: threshold 2 (every J < 2) and a huge growth fill the sea with foam in one step.
    // Phase 2: no growth (threshold −1); foam decays as e^{−ζt} whatever the frame rate.
    let decay: f32 = 1.5;
    let mut finals = Vec::new();
    for fps in [30.0, 144.0] {
        let mut settings = test_settings();
        // Gentle chop keeps every J in (0, 2).
        settings.choppiness = 0.3;
        settings.foam = OceanFoamSettings {
            enabled: true,
            threshold: 2.0,
            growth: 1000.0,
            decay,
        };
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / fps));
        app.step(4);
        let full = read(&app).foam;
        assert!(
            full.channel(0, 0).iter().all(|&f| f == 1.0),
            "foam did not fill"
        );
        settings.foam.threshold = -1.0;
        app.app.insert_resource(settings);
        let start = app.app.world().resource::<OceanClock>().seconds;
        let steps = fps as u32; // one simulated second
        app.step(steps);
        let elapsed = app.app.world().resource::<OceanClock>().seconds - start;
        let expected = (-f64::from(decay) * elapsed).exp();
        let foam = read(&app).foam.channel(0, 0);
        for &f in &foam {
            assert!(
                (f64::from(f) - expected).abs() < 2e-3,
                "{fps} fps: foam {f}, expected e^(-{decay}·{elapsed:.4}) = {expected:.4}"
            );
        }
        finals.push(f64::from(foam[0]) / expected);
    }
    assert!((finals[0] - finals[1]).abs() < 5e-3, "{finals:?}");
}

/// Every cascade's λ∂D_x/∂x, λ∂D_z/∂z, λ∂D_x/∂z as the GPU wrote them, with its mips.
fn gpu_derivatives(app: &GpuApp, sea: &OceanSea) -> Vec<CascadeDerivatives> {
    let images = app.app.world().resource::<OceanImages>().clone();
    let n = sea.fft_size();
    let levels = n.ilog2() + 1;
    let read_all = |handle| -> Vec<TextureData> {
        (0..levels)
            .map(|mip| app.read_texture_mip(handle, mip))
            .collect()
    };
    let (derivatives, displacement) = (
        read_all(&images.derivatives),
        read_all(&images.displacement),
    );
    sea.bands
        .iter()
        .enumerate()
        .map(|(c, band)| {
            let levels = derivatives
                .iter()
                .zip(&displacement)
                .map(|(d, x)| {
                    let (xx, zz, xz) = (
                        d.channel(c as u32, 2),
                        d.channel(c as u32, 3),
                        x.channel(c as u32, 3),
                    );
                    (0..xx.len())
                        .map(|at| [f64::from(xx[at]), f64::from(zz[at]), f64::from(xz[at])])
                        .collect()
                })
                .collect();
            CascadeDerivatives {
                tile: band.tile_length,
                chain: MipChain { levels, n },
            }
        })
        .collect()
}

#[test]
fn foam_follows_the_jacobian_of_the_summed_cascades() {
    // Enough wind and chop that the summed surface compresses below the threshold in places.
    let mut settings = test_settings();
    settings.foam.threshold = 0.95;
    let sea = OceanSea::new(&settings);
    let fps = 30.0;
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / fps));
    let mut reference = ReferenceFoam::new(&sea);
    // The CPU mirror starts from no foam at the GPU's first step after the spectrum.
    let start = app.app.world().resource::<OceanClock>().seconds;
    reference.step(start, 1.0 / fps);
    for _ in 0..20 {
        app.step(1);
        let time = app.app.world().resource::<OceanClock>().seconds;
        reference.step(time, 1.0 / fps);
    }
    let readback = read(&app);
    let (size, layers) = (readback.foam.width, readback.foam.layers);
    assert_eq!((size, layers), (sea.foam_size, 1));
    // The foam pass against its CPU mirror on the GPU's own textures: the same arithmetic.
    let mirrored = summed_jacobian(&gpu_derivatives(&app, &sea), sea.first_tile(), size);
    let gpu_jacobian = readback.foam.channel(0, 1);
    let worst = mirrored
        .iter()
        .zip(&gpu_jacobian)
        .map(|(a, &b)| (a - f64::from(b)).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-5,
        "J of the summed cascades: {worst:.2e} from the CPU mirror"
    );
    // Against the f64 reference of the whole pipeline (fields, mips, sampling, foam ODE).
    let reference_jacobian = summed_jacobian(
        &reference.derivatives(readback.time),
        sea.first_tile(),
        size,
    );
    let excess: Vec<f64> = reference_jacobian.iter().map(|j| j - 1.0).collect();
    let gpu_excess: Vec<f32> = gpu_jacobian.iter().map(|j| j - 1.0).collect();
    let error = relative_l2(&gpu_excess, &excess);
    assert!(
        error < 1e-4,
        "J − 1 against the reference: relative L2 {error:.2e}"
    );
    let coverage = readback.foam.channel(0, 0);
    let foamy = coverage.iter().filter(|&&f| f > 0.0).count();
    assert!(
        foamy > 0 && foamy < coverage.len(),
        "{foamy} of {} texels foam",
        coverage.len()
    );
    let rms = (coverage
        .iter()
        .zip(&reference.coverage)
        .map(|(&g, r)| (f64::from(g) - r).powi(2))
        .sum::<f64>()
        / coverage.len() as f64)
        .sqrt();
    assert!(
        rms < 1e-3,
        "foam coverage against the reference: RMS {rms:.2e}"
    );
}

#[test]
fn initial_spectrum_runs_only_when_its_settings_change() {
    let settings = test_settings();
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    let ran = |app: &GpuApp| {
        app.render_world()
            .resource::<OceanFrameStats>()
            .initial_spectrum
    };
    // It ran on the frame the simulation became ready, and not since.
    assert!(ran(&app));
    let mut runs = 0;
    for _ in 0..6 {
        app.step(1);
        runs += u32::from(ran(&app));
    }
    assert_eq!(
        runs, 0,
        "the initial spectrum ran {runs} times in 6 frames without a change"
    );

    // Choppiness and foam are applied after the FFT: no rebuild.
    let mut changed = settings.clone();
    changed.choppiness = 0.5;
    changed.foam.decay = 3.0;
    app.app.insert_resource(changed.clone());
    app.step(1);
    assert!(!ran(&app), "a choppiness change rebuilt the spectrum");

    // Wind does change the spectrum: one rebuild, then none.
    changed.wind_speed = 6.0;
    app.app.insert_resource(changed.clone());
    app.step(1);
    assert!(ran(&app), "a wind change did not rebuild the spectrum");
    app.step(2);
    assert!(!ran(&app));
    let readback = read(&app);
    compare_with_reference(&readback, &changed, REFERENCE_TOLERANCE);

    // A new FFT size replaces the textures; the sea is still the reference's.
    changed.fft_size = 128;
    app.app.insert_resource(changed.clone());
    wait_for_simulation(&mut app);
    app.step(1);
    let readback = read(&app);
    assert_eq!(readback.displacement.width, 128);
    compare_with_reference(&readback, &changed, REFERENCE_TOLERANCE);
}

#[test]
fn every_stage_reports_its_time_to_render_diagnostics() {
    // Small on a software rasteriser; the H100 target configuration on a real GPU.
    let software = bevy_ocean_dev::harness::chosen_adapter().is_software();
    let (fft_size, tiles, frames) = if software {
        (64, vec![120.0, 21.0], 20)
    } else {
        (512, vec![1000.0, 160.0, 26.0, 4.3], 300)
    };
    let settings = OceanSettings {
        fft_size,
        cascades: tiles
            .into_iter()
            .map(|tile_length| OceanCascade { tile_length })
            .collect(),
        ..test_settings()
    };
    for algorithm in [
        OceanFftAlgorithm::Stockham,
        OceanFftAlgorithm::Radix2Baseline,
    ] {
        let settings = OceanSettings {
            fft_algorithm: algorithm,
            ..settings.clone()
        };
        stage_times(settings, frames, None);
    }
    if !software {
        // Half-precision outputs, and the default settings (3 cascades of 256²).
        stage_times(settings, frames, Some(OceanTexturePrecision::Half));
        let mut defaults = OceanSettings::default();
        defaults.validate();
        stage_times(defaults, frames, None);
    }
}

fn stage_times(settings: OceanSettings, frames: u32, precision: Option<OceanTexturePrecision>) {
    use bevy::{diagnostic::DiagnosticsStore, render::diagnostic::RenderDiagnosticsPlugin};
    let fft_size = settings.fft_size;
    let algorithm = settings.fft_algorithm;
    let mut app = GpuApp::new(|app| {
        if let Some(precision) = precision {
            app.insert_resource(precision);
        }
        app.insert_resource(settings)
            .add_plugins((OceanPlugin, RenderDiagnosticsPlugin));
    });
    app.render_world_mut()
        .insert_resource(bevy_ocean::sim::OceanPassTiming::PerPass);
    let precision = *app.app.world().resource::<OceanTexturePrecision>();
    wait_for_simulation(&mut app);
    let timestamps = app
        .render_world()
        .resource::<bevy::render::renderer::RenderDevice>()
        .features()
        .contains(bevy::render::render_resource::WgpuFeatures::TIMESTAMP_QUERY);
    let stages = OceanPass::step(algorithm);
    let mut gpu_ms: Vec<Vec<f64>> = vec![Vec::new(); stages.len()];
    for _ in 0..frames {
        app.step(1);
        let store = app.app.world().resource::<DiagnosticsStore>();
        for (i, stage) in stages.iter().enumerate() {
            let path = stage.gpu_time_path();
            if let Some(value) = store
                .iter()
                .find(|d| d.path().as_str() == path)
                .and_then(|d| d.measurement())
            {
                gpu_ms[i].push(value.value);
            }
        }
    }
    let store = app.app.world().resource::<DiagnosticsStore>();
    let paths: Vec<&str> = store.iter().map(|d| d.path().as_str()).collect();
    for stage in stages {
        let cpu = stage.cpu_time_path();
        assert!(
            paths.contains(&cpu.as_str()),
            "no {cpu} diagnostic in {paths:?}"
        );
    }
    if timestamps {
        let mut total = 0.0;
        for (stage, samples) in stages.iter().zip(&mut gpu_ms) {
            let stage = stage.name();
            assert!(!samples.is_empty(), "no GPU time for {stage}");
            samples.sort_by(f64::total_cmp);
            let median = samples[samples.len() / 2];
            let p95 = samples[samples.len() * 95 / 100];
            total += median;
            eprintln!(
                "{algorithm:?} {precision:?} GPU time {stage}: median {:.1} µs, p95 {:.1} µs ({} samples, N = {fft_size}, {} cascades, {})",
                median * 1000.0,
                p95 * 1000.0,
                samples.len(),
                app.app.world().resource::<OceanSettings>().cascades.len(),
                bevy_ocean_dev::harness::chosen_adapter().name
            );
        }
        eprintln!(
            "{algorithm:?} {precision:?} N = {fft_size} GPU time per step (sum of medians): {:.1} µs",
            total * 1000.0
        );
    } else {
        eprintln!("the adapter has no TIMESTAMP_QUERY: GPU times not measured");
    }
}

/// Relative L2 of h, λD_x, ∂h/∂x and λ∂D_x/∂x of cascade `c` against `reference`, or of
/// their magnitude where `computed` is false (they must then be zero).
fn cascade_errors(
    readback: &Readback,
    c: u32,
    reference: &ReferenceFields,
    lambda: f64,
    fields: u32,
) -> f64 {
    let checks = [
        (&readback.displacement, 1, Field::Height, 1.0, 1),
        (&readback.derivatives, 0, Field::SlopeX, 1.0, 2),
        (&readback.displacement, 0, Field::DisplacementX, lambda, 3),
        (&readback.derivatives, 2, Field::DxDx, lambda, 4),
    ];
    let mut worst: f64 = 0.0;
    for (texture, channel, field, scale, needs) in checks {
        let gpu = texture.channel(c, channel);
        if fields >= needs {
            let expected: Vec<f64> = reference.get(field).iter().map(|v| v * scale).collect();
            worst = worst.max(relative_l2(&gpu, &expected));
        } else {
            assert!(
                gpu.iter().all(|&v| v == 0.0),
                "cascade {c}: {field:?} not computed but not zero"
            );
        }
    }
    worst
}

#[test]
fn field_sets_compute_only_their_fields_and_foam_off_clears_once() {
    let stats = |app: &GpuApp| *app.render_world().resource::<OceanFrameStats>();
    let mut settings = OceanSettings {
        foam: OceanFoamSettings {
            enabled: false,
            ..default()
        },
        ..test_settings()
    };
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    for (fields, transforms) in [
        (OceanFields::Height, 1),
        (OceanFields::Slopes, 2),
        (OceanFields::Displacement, 3),
        (OceanFields::All, 4),
    ] {
        settings.fields = fields;
        app.app.insert_resource(settings.clone());
        app.step(1);
        let seen = stats(&app);
        assert_eq!(
            (seen.fields, seen.textures),
            (transforms, 2),
            "{fields:?}: {seen:?}"
        );
        let readback = read(&app);
        let reference = reference_fields(&settings, readback.time);
        for (c, cascade) in reference.iter().enumerate() {
            let error = cascade_errors(&readback, c as u32, cascade, 1.2, transforms);
            assert!(
                error < REFERENCE_TOLERANCE,
                "{fields:?} cascade {c}: {error:.2e}"
            );
        }
    }

    // Foam needs the Jacobian: with foam on even `Height` computes everything, and writes the
    // foam texture; a threshold above 1 grows foam everywhere.
    settings.fields = OceanFields::Height;
    settings.foam.enabled = true;
    settings.foam.threshold = 2.0;
    app.app.insert_resource(settings.clone());
    app.step(10);
    let seen = stats(&app);
    assert_eq!((seen.fields, seen.textures), (4, 3), "{seen:?}");
    let foam = read(&app).foam.channel(0, 0);
    let covered = foam.iter().filter(|&&f| f > 0.0).count();
    assert!(
        covered * 10 > foam.len() * 9,
        "{covered} of {} texels",
        foam.len()
    );

    // Foam off: one step clears the foam texture (and every cascade's state), then neither is
    // touched.
    settings.foam.enabled = false;
    app.app.insert_resource(settings.clone());
    app.step(1);
    assert_eq!((stats(&app).fields, stats(&app).textures), (1, 3));
    let cleared = read(&app);
    assert!(cleared.foam.channel(0, 0).iter().all(|&f| f == 0.0));
    app.step(1);
    assert_eq!((stats(&app).fields, stats(&app).textures), (1, 2));
    // Back on without growth: no old foam comes back (the state was cleared too).
    settings.foam.growth = 0.0;
    settings.foam.enabled = true;
    app.app.insert_resource(settings.clone());
    app.step(1);
    assert!(read(&app).foam.channel(0, 0).iter().all(|&f| f == 0.0));
}

#[test]
fn round_robin_updates_the_most_stale_cascade_at_the_exact_time() {
    let settings = OceanSettings {
        cascades: [120.0, 21.0, 4.0]
            .map(|tile_length| OceanCascade { tile_length })
            .to_vec(),
        cascades_per_frame: 1,
        ..test_settings()
    };
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    let cascades = ReferenceCascade::all(&OceanSea::new(&settings));
    let mut order = Vec::new();
    for _ in 0..6 {
        app.step(1);
        let seen = *app.render_world().resource::<OceanFrameStats>();
        assert_eq!(seen.cascades, 1, "{seen:?}");
        let times = app
            .render_world()
            .resource::<OceanSimulationStatus>()
            .cascade_times;
        let now = app.app.world().resource::<OceanClock>().seconds;
        let updated: Vec<usize> = (0..3).filter(|&c| times[c] == Some(now)).collect();
        assert_eq!(updated.len(), 1, "{times:?} at {now}");
        order.push(updated[0]);
        // Every cascade shows the exact sea of its own last update.
        let readback = read(&app);
        for (c, cascade) in cascades.iter().enumerate() {
            let time = times[c].expect("updated once at least");
            let error = cascade_errors(&readback, c as u32, &cascade.fields(time), 1.2, 4);
            assert!(
                error < REFERENCE_TOLERANCE,
                "cascade {c} at {time}: {error:.2e}"
            );
        }
    }
    // In turn: each cascade waits two frames.
    assert_eq!(order[..3], order[3..], "{order:?}");
    let mut first = order[..3].to_vec();
    first.sort_unstable();
    assert_eq!(first, [0, 1, 2]);
}

/// Live wgpu buffers, texture views, and buffer and texture memory (bytes), from wgpu's
/// internal counters (the `counters` feature of the dev-dependency). Not the texture count:
/// wgpu-hal 29's Vulkan backend decrements it on every destruction but increments it only for
/// imported textures; texture memory stands for the textures.
fn live_gpu_resources(app: &GpuApp) -> [isize; 4] {
    let counters = app
        .render_world()
        .resource::<bevy::render::renderer::RenderDevice>()
        .wgpu_device()
        .get_internal_counters();
    let hal = &counters.hal;
    [
        hal.buffers.read(),
        hal.texture_views.read(),
        hal.buffer_memory.read(),
        hal.texture_memory.read(),
    ]
}

#[test]
fn stress_random_changes_long_times_and_no_resource_growth() {
    use bevy::render::{render_asset::RenderAssets, texture::GpuImage};
    // Bounded for CI: 2000 steps on lavapipe with a change every 5 steps.
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let base = OceanSettings {
        fft_size: 64,
        ..test_settings()
    };
    let mut app = ocean_app(base.clone(), Duration::from_secs_f64(1.0 / 60.0));
    app.step(3);
    let counters_at_start = live_gpu_resources(&app);
    let images_at_start = app.app.world().resource::<Assets<Image>>().len();
    let gpu_images_at_start = app
        .render_world()
        .resource::<RenderAssets<GpuImage>>()
        .iter()
        .count();
    for step in 0..2000u32 {
        if step % 5 == 0 {
            let mut pick = |lo: f64, hi: f64| lo + (hi - lo) * next();
            let mut settings = base.clone();
            settings.wind_speed = pick(0.0, 60.0) as f32;
            settings.wind_direction = pick(-720.0, 720.0) as f32;
            settings.choppiness = pick(0.0, 3.0) as f32;
            settings.peak_enhancement = pick(1.0, 7.0) as f32;
            settings.depth = if pick(0.0, 1.0) < 0.5 {
                OceanDepth::Deep
            } else {
                OceanDepth::Finite(pick(0.0, 200.0) as f32)
            };
            settings.fft_size = if pick(0.0, 1.0) < 0.2 { 128 } else { 64 };
            settings.foam.decay = pick(0.0, 100.0) as f32;
            settings.time_scale = pick(-10.0, 10.0) as f32;
            settings.fields = [
                OceanFields::Height,
                OceanFields::Slopes,
                OceanFields::Displacement,
                OceanFields::All,
            ][(pick(0.0, 4.0) as usize).min(3)];
            settings.cascades_per_frame = (pick(0.0, 5.0) as u32).min(4);
            settings.foam.enabled = pick(0.0, 1.0) < 0.7;
            settings.fft_algorithm = if pick(0.0, 1.0) < 0.3 {
                OceanFftAlgorithm::Radix2Baseline
            } else {
                OceanFftAlgorithm::Stockham
            };
            app.app.insert_resource(settings);
            // Jump around in time, up to 30 days.
            app.app.world_mut().resource_mut::<OceanClock>().seconds = pick(0.0, 30.0 * 86_400.0);
        }
        app.step(1);
        if step % 100 == 99 {
            let readback = read(&app);
            for texture in [
                &readback.displacement,
                &readback.derivatives,
                &readback.foam,
            ] {
                assert!(texture.all_finite(), "NaN or Inf at step {step}");
            }
        }
    }
    // Back to the starting settings: as many live GPU buffers and textures, and as much GPU
    // memory, as at the start (wgpu's own counters: nothing leaked by the replacements).
    app.app.insert_resource(base.clone());
    app.step(5);
    let counters_at_end = live_gpu_resources(&app);
    eprintln!("live GPU resources at start {counters_at_start:?}, at end {counters_at_end:?}");
    assert_eq!(counters_at_end, counters_at_start, "GPU resources leaked");
    // Replaced textures are freed: as many images as at the start, main and render world.
    assert_eq!(
        app.app.world().resource::<Assets<Image>>().len(),
        images_at_start,
        "main-world images leaked"
    );
    assert_eq!(
        app.render_world()
            .resource::<RenderAssets<GpuImage>>()
            .iter()
            .count(),
        gpu_images_at_start,
        "GPU images leaked"
    );
}
