//! CPU benchmarks (criterion): the f64 spectrum, the CPU reference simulation, the CPU mirror of
//! the GPU's Stockham FFT against rustfft, CPU wave queries, alone and in a game's frame at
//! each quality level, and the spray's planning of a storm frame. `cargo bench --bench cpu [-- FILTER]` takes criterion's command line and
//! produces criterion's timings (printed, and saved under `criterion/` in the target
//! directory), with the frame queries' update and background-thread times printed after each
//! level.

use std::{
    hint::black_box,
    time::{Duration, Instant},
};

use bevy::{math::DVec2, prelude::App};
use bevy_ocean::{
    fft::{MAX_FFT_SIZE, stockham_inverse, twiddles_f64},
    quality::OceanQuality,
    query::{OceanWaveQuery, OceanWaves, OceanWavesPlugin},
    reference::ReferenceCascade,
    sea::{OceanSea, OceanSeaPlugin},
    settings::OceanSettings,
    sim::OceanClock,
    spectrum::initial_spectrum,
    spray::{OceanSpray, OceanSprayPlanner},
};
use criterion::{Criterion, criterion_group, criterion_main};
use rustfft::{FftPlanner, num_complex::Complex64};

/// The initial spectrum h₀ of the default sea's first cascade, N = 64 and 256.
fn spectrum(c: &mut Criterion) {
    let sea = OceanSea::default();
    let (params, band) = (sea.spectrum, sea.bands[0]);
    for n in [64, 256] {
        c.bench_function(&format!("initial_spectrum N={n}"), |b| {
            b.iter(|| initial_spectrum(black_box(&params), &band, n, 1, 0));
        });
    }
}

/// The CPU reference's eight fields of one cascade at one time, N = 64 and 256.
fn reference(c: &mut Criterion) {
    let sea = OceanSea::default();
    let (params, band) = (sea.spectrum, sea.bands[0]);
    for n in [64, 256] {
        let cascade = ReferenceCascade::new(&params, band, n, 1, 0, 1000.0);
        c.bench_function(&format!("reference 8 fields N={n}"), |b| {
            b.iter(|| cascade.fields(black_box(12.5)));
        });
    }
}

/// One inverse FFT of a 256-point line: the CPU mirror of the GPU's Stockham FFT, and rustfft.
fn fft_line(c: &mut Criterion) {
    let n = 256;
    let line: Vec<Complex64> = (0..n)
        .map(|i| Complex64::new((i as f64 * 0.1).sin(), 0.0))
        .collect();
    let table = twiddles_f64(n as u32);
    c.bench_function("stockham mirror N=256", |b| {
        b.iter(|| {
            let mut data = line.clone();
            stockham_inverse(black_box(&mut data), &table);
            data
        });
    });
    let fft = FftPlanner::<f64>::new().plan_fft_inverse(n);
    c.bench_function("rustfft N=256", |b| {
        b.iter(|| {
            let mut data = line.clone();
            fft.process(black_box(&mut data));
            data
        });
    });
}

/// `OceanWaveQuery` on the default sea: evaluating its fields at a new time, and sampling 300
/// points with the fields cached.
fn queries(c: &mut Criterion) {
    let mut query = OceanWaveQuery::new(&OceanSea::default());
    let points: Vec<DVec2> = (0..300)
        .map(|i| {
            DVec2::new(
                (i as f64 * 7.31).sin() * 500.0,
                (i as f64 * 3.17).cos() * 500.0,
            )
        })
        .collect();
    let mut time = 0.0;
    c.bench_function("query fields of 3 cascades N=256 at a new time", |b| {
        b.iter(|| {
            time += 0.016;
            query.prepare(black_box(time));
        });
    });
    query.prepare(1.0);
    c.bench_function("query 300 points (fields cached)", |b| {
        b.iter(|| query.sample_many(black_box(&points), 1.0));
    });
}

/// What a game's frame pays for 300 queries through `OceanWaves` at each quality level: the
/// clock advances and the app updates (the plugin hands the new time to its background thread),
/// the frame renders (modelled by a 12 ms sleep), then the game samples. Criterion times the 300
/// samples on the main thread; printed after each level: the app update's time per frame (the
/// plugin's system and the sea's, on the main thread) and the background thread's busy time
/// per frame (`OceanWaves::stats`): their sum is the queries' whole CPU per frame.
fn frame_queries(c: &mut Criterion) {
    let points: Vec<DVec2> = (0..300)
        .map(|i| DVec2::new(f64::from(i) * 1.7 - 250.0, f64::from(i % 17) * 9.1))
        .collect();
    let mut group = c.benchmark_group("OceanWaves frame");
    group.sample_size(20);
    for level in OceanQuality::ALL {
        let mut settings = OceanSettings::default();
        let full = settings.cascades.clone();
        level.apply(&mut settings, &full, MAX_FFT_SIZE);
        let (n, cascades) = (settings.fft_size, settings.cascades.len());
        let mut app = App::new();
        app.init_resource::<OceanClock>()
            .insert_resource(settings)
            .add_plugins((OceanSeaPlugin, OceanWavesPlugin));
        app.update();
        app.world_mut()
            .resource_mut::<OceanWaves>()
            .sample(points[0]);
        let before = app.world().resource::<OceanWaves>().stats();
        let (mut frames_run, mut updates) = (0u64, Duration::ZERO);
        let name = format!("300 samples, {level:?} ({cascades}x{n}²)");
        group.bench_function(&name, |b| {
            b.iter_custom(|frames| {
                let mut total = Duration::ZERO;
                for _ in 0..frames {
                    let start = Instant::now();
                    app.world_mut().resource_mut::<OceanClock>().seconds += 1.0 / 60.0;
                    app.update();
                    updates += start.elapsed();
                    std::thread::sleep(Duration::from_millis(12));
                    let start = Instant::now();
                    black_box(
                        app.world_mut()
                            .resource_mut::<OceanWaves>()
                            .sample_many(&points),
                    );
                    total += start.elapsed();
                }
                frames_run += frames;
                total
            });
        });
        let after = app.world().resource::<OceanWaves>().stats();
        let evaluations = after.evaluations - before.evaluations;
        let busy = after.busy_seconds - before.busy_seconds;
        let frames = frames_run.max(1) as f64;
        println!(
            "{name}: update {:.3} ms per frame; background thread {:.3} ms per frame \
             ({evaluations} evaluations of {:.2} ms over {frames_run} frames)",
            1e3 * updates.as_secs_f64() / frames,
            1e3 * busy / frames,
            1e3 * busy / evaluations.max(1) as f64,
        );
    }
    group.finish();
}

/// The spray's main-thread cost per frame in the storm: the default 256 surface points sampled
/// from the queries' fields (default resolution) and rated, and the frame's sites chosen.
fn spray_plan(c: &mut Criterion) {
    let settings = OceanSettings::preset("storm").expect("the storm preset");
    let sea = OceanSea::new(&settings);
    let mut waves = OceanWaves::new(&sea, 10.0, Default::default());
    assert!(waves.wait_for_current_fields(Duration::from_secs(120)));
    let spray = OceanSpray::default();
    let mut planner = OceanSprayPlanner::new(1);
    c.bench_function("spray plan of a storm frame (256 points)", |b| {
        b.iter(|| {
            black_box(planner.plan(
                &spray,
                &sea,
                DVec2::ZERO,
                1.0 / 60.0,
                |sources| waves.surface_points_at(sources, 10.0),
                |at, height| bevy::math::Vec3::new(at.x as f32, height as f32, at.y as f32),
            ))
        });
    });
}

criterion_group!(
    benches,
    spectrum,
    reference,
    fft_line,
    queries,
    frame_queries,
    spray_plan
);
criterion_main!(benches);
