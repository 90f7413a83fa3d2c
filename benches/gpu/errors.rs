//! The errors of a configuration: takes the fields read back from the GPU (and, for the
//! dispersion, the running app) and produces the error against the f64 reference (numerical),
//! against the full field set (what a reduced set loses), H_s and mean-square slope against the
//! continuous spectrum, and the dispersion measured from three times (Prony).

use bevy::prelude::*;
use bevy_ocean::{
    prelude::*,
    reference::ReferenceFields,
    spectrum::{self, dispersion::dispersion, phase::quantised_omega},
};
use bevy_ocean_dev::{
    harness::GpuApp,
    metrics::{FIELD_CHANNELS, Readback, relative_l2},
};
use rustfft::{FftPlanner, num_complex::Complex64};

use crate::{EVAL_TIME, TIME_STEP};

/// Steps once so that the simulation runs at exactly `time`.
pub(crate) fn step_to(app: &mut GpuApp, time: f64) {
    app.app.world_mut().resource_mut::<OceanClock>().seconds = time - TIME_STEP;
    app.step(1);
}

/// The errors of a configuration's fields at one time.
pub(crate) struct Errors {
    /// Worst relative L2 of a computed channel against the f64 reference.
    pub(crate) numerical: f64,
    /// RMS over the eight channels of their relative L2 against the full reference.
    pub(crate) field_loss: f64,
    /// Significant wave height 4√var(h) of the GPU's height fields, m.
    pub(crate) hs_gpu: f64,
    /// Significant wave height of the simulated sea (the discrete, band-limited spectrum of the
    /// cascades, `OceanSea`), m.
    pub(crate) hs_expected: f64,
    /// Significant wave height 4√m₀ of the continuous spectrum over all wavelengths, m.
    pub(crate) hs_continuous: f64,
    /// Mean-square slope of the GPU's fields, summed over the cascades.
    pub(crate) mss_gpu: f64,
    /// Mean-square slope of the continuous spectrum over all wavelengths, ∫k²S
    /// (`spectrum::SPECTRUM_WAVENUMBERS`).
    pub(crate) mss_continuous: f64,
}

/// The errors of `readback` (every cascade's fields at [`EVAL_TIME`]) against `reference` (the
/// f64 fields of every cascade at that time) and against `sea`'s spectrum.
pub(crate) fn field_errors(
    sea: &OceanSea,
    readback: &Readback,
    reference: &[ReferenceFields],
) -> Errors {
    let lambda = f64::from(sea.settings.choppiness);
    let (mut numerical, mut loss_sum, mut channels) = (0.0_f64, 0.0_f64, 0.0_f64);
    let (mut var_h, mut mss) = (0.0, 0.0);
    for (c, fields) in reference.iter().enumerate() {
        let c = c as u32;
        for channel in &FIELD_CHANNELS {
            if channel.choppy && lambda == 0.0 {
                continue;
            }
            let error = relative_l2(
                &readback.channel(channel, c),
                &channel.expected(fields, lambda),
            );
            if channel.computed(sea) {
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
    let (k_min, k_max) = spectrum::SPECTRUM_WAVENUMBERS;
    Errors {
        numerical,
        field_loss: (loss_sum / channels.max(1.0)).sqrt(),
        hs_gpu: spectrum::significant_wave_height(var_h),
        hs_expected: sea.significant_wave_height,
        hs_continuous: sea.continuous_wave_height,
        mss_gpu: mss,
        mss_continuous: spectrum::band_slope_variance(&sea.spectrum, k_min, k_max),
    }
}

/// 2D forward FFT of one real N×N layer.
pub(crate) fn forward_fft(
    planner: &mut FftPlanner<f64>,
    values: &[f32],
    n: usize,
) -> Vec<Complex64> {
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
pub(crate) fn dispersion_errors(app: &mut GpuApp, settings: &OceanSettings) -> (f64, f64) {
    // Every cascade at every one of the three times.
    app.app.insert_resource(OceanSettings {
        cascades_per_frame: 0,
        ..settings.clone()
    });
    let result = measure_dispersion(app, settings);
    app.app.insert_resource(settings.clone());
    result
}

/// [`dispersion_errors`] with the app's settings already set: steps the app to three times per
/// cascade and reads its height fields back.
pub(crate) fn measure_dispersion(app: &mut GpuApp, settings: &OceanSettings) -> (f64, f64) {
    let sea = OceanSea::new(settings);
    let n = sea.fft_size() as usize;
    let params = &sea.spectrum;
    let period = sea.loop_period();
    let bands = &sea.bands;
    let mut planner = FftPlanner::new();
    let (mut weighted, mut weighted_quantised, mut weights) = (0.0, 0.0, 0.0);
    for (c, band) in bands.iter().enumerate() {
        // ωΔ ≤ 1 at the band's top: unambiguous, and well conditioned at its energetic part.
        let delta = 1.0 / dispersion(band.k_max.max(band.delta_k()), &params.dispersion);
        let mut spectra = Vec::new();
        for i in 0..3 {
            step_to(app, EVAL_TIME + delta * f64::from(i));
            let h = Readback::of(app).displacement.channel(c as u32, 1);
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
