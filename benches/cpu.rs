//! CPU benchmarks (criterion): the f64 spectrum, the CPU reference simulation, the CPU mirror of
//! the GPU's Stockham FFT against rustfft, and CPU wave queries. `cargo bench --bench cpu`.

use std::{
    hint::black_box,
    time::{Duration, Instant},
};

use bevy::{math::DVec2, prelude::App};
use bevy_ocean::{
    fft::{stockham_inverse, twiddles_f64},
    query::{OceanWaveQuery, OceanWaves, OceanWavesPlugin},
    reference::ReferenceCascade,
    sea::{OceanSea, OceanSeaPlugin},
    settings::OceanSettings,
    sim::OceanClock,
    spectrum::initial_spectrum,
};
use criterion::{Criterion, criterion_group, criterion_main};
use rustfft::{FftPlanner, num_complex::Complex64};

fn spectrum(c: &mut Criterion) {
    let sea = OceanSea::default();
    let (params, band) = (sea.spectrum, sea.bands[0]);
    for n in [64, 256] {
        c.bench_function(&format!("initial_spectrum N={n}"), |b| {
            b.iter(|| initial_spectrum(black_box(&params), &band, n, 1, 0));
        });
    }
}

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

/// What a game's frame pays on its main thread for 300 queries through `OceanWaves`: the clock
/// advances (the plugin starts evaluating the new time in the background), the frame renders
/// (modelled by a 12 ms sleep), then the game samples. Only the samples are timed.
fn frame_queries(c: &mut Criterion) {
    let mut app = App::new();
    app.init_resource::<OceanClock>()
        .insert_resource(OceanSettings::default())
        .add_plugins((OceanSeaPlugin, OceanWavesPlugin));
    app.update();
    let points: Vec<DVec2> = (0..300)
        .map(|i| DVec2::new(f64::from(i) * 1.7 - 250.0, f64::from(i % 17) * 9.1))
        .collect();
    app.world_mut()
        .resource_mut::<OceanWaves>()
        .sample(points[0]);
    let mut group = c.benchmark_group("OceanWaves frame");
    group.sample_size(30);
    group.bench_function("300 samples on the main thread, new time prefetched", |b| {
        b.iter_custom(|frames| {
            let mut total = Duration::ZERO;
            for _ in 0..frames {
                app.world_mut().resource_mut::<OceanClock>().seconds += 1.0 / 60.0;
                app.update();
                std::thread::sleep(Duration::from_millis(12));
                let start = Instant::now();
                black_box(
                    app.world_mut()
                        .resource_mut::<OceanWaves>()
                        .sample_many(&points),
                );
                total += start.elapsed();
            }
            total
        });
    });
    group.finish();
}

criterion_group!(
    benches,
    spectrum,
    reference,
    fft_line,
    queries,
    frame_queries
);
criterion_main!(benches);
