//! CPU benchmarks (criterion): the f64 spectrum, the CPU reference simulation, and the CPU mirror
//! of the GPU's Stockham FFT against rustfft. `cargo bench --bench cpu`.

use std::hint::black_box;

use bevy_ocean::{
    fft::{stockham_inverse, twiddles_f64},
    reference::ReferenceCascade,
    settings::OceanSettings,
    spectrum::initial_spectrum,
};
use criterion::{Criterion, criterion_group, criterion_main};
use rustfft::{FftPlanner, num_complex::Complex64};

fn spectrum(c: &mut Criterion) {
    let settings = OceanSettings::default();
    let params = settings.spectrum_params();
    let band = settings.cascade_bands()[0];
    for n in [64, 256] {
        c.bench_function(&format!("initial_spectrum N={n}"), |b| {
            b.iter(|| initial_spectrum(black_box(&params), &band, n, 1, 0));
        });
    }
}

fn reference(c: &mut Criterion) {
    let settings = OceanSettings::default();
    let params = settings.spectrum_params();
    let band = settings.cascade_bands()[0];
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

criterion_group!(benches, spectrum, reference, fft_line);
criterion_main!(benches);
