//! The GPU FFT's plan: sizes, device limits, f64 twiddles, and a CPU mirror of the kernel.
//!
//! Takes an FFT size N (a power of two, [`MIN_FFT_SIZE`]..=[`MAX_FFT_SIZE`]) and produces what
//! the `fft.wgsl` pass needs: the twiddle table `e^{+2πi m/N}` for m < N/2, computed in f64 and
//! rounded once to f32 (hardware `sin`/`cos` would triple the FFT error, design-notes §2), the
//! workgroup size, and the workgroup memory the kernel uses.
//!
//! The kernel is a radix-2 Stockham autosort FFT (Stockham 1966; the formulation of Bainville,
//! *OpenCL Fast Fourier Transform*, 2010) run entirely in workgroup memory: one workgroup
//! transforms one line (a row or a column) of one packed field of one cascade, so a 2D inverse
//! FFT of every field of every cascade is two dispatches. Each of the log₂N stages reads one
//! ping-pong buffer and writes the other, so no bit reversal is needed:
//!
//! ```text
//! for p in 1, 2, 4, …, N/2:            // stage
//!   for t in 0..N/2:                   // butterfly, spread over the workgroup's invocations
//!     k = t mod p
//!     a = src[t]; b = src[t + N/2] · w(k · N/(2p))
//!     dst[2t − k] = a + b; dst[2t − k + p] = a − b
//! ```
//!
//! [`stockham_inverse`] runs exactly this on the CPU; its tests prove the indexing against
//! rustfft before any GPU is involved.

use std::f64::consts::TAU;

use rustfft::{
    FftNum,
    num_complex::{Complex, Complex64},
};

/// Smallest supported FFT size.
pub const MIN_FFT_SIZE: u32 = 64;
/// Largest supported FFT size.
pub const MAX_FFT_SIZE: u32 = 1024;
/// The FFT sizes the simulation supports.
pub const FFT_SIZES: [u32; 5] = [64, 128, 256, 512, 1024];
/// Invocations per workgroup are at most this (WebGPU's default
/// `max_compute_invocations_per_workgroup`); each handles N/2 / size butterflies per stage.
pub const MAX_WORKGROUP_SIZE: u32 = 256;

/// Workgroup size of the FFT kernel for size `n`: min(N/2, 256).
pub fn workgroup_size(n: u32) -> u32 {
    (n / 2).min(MAX_WORKGROUP_SIZE)
}

/// Workgroup memory of the FFT kernel for size `n`, bytes: two ping-pong lines of N complex f32.
/// 16 KiB at N = 1024, exactly WebGPU's default `max_compute_workgroup_storage_size`.
pub fn workgroup_storage_bytes(n: u32) -> u32 {
    2 * n * 8
}

/// The twiddle table `e^{+2πi m/N}` for m in 0..N/2, from f64, rounded once to f32.
pub fn twiddles(n: u32) -> Vec<[f32; 2]> {
    (0..n / 2)
        .map(|m| {
            let (s, c) = (TAU * f64::from(m) / f64::from(n)).sin_cos();
            [c as f32, s as f32]
        })
        .collect()
}

/// Unnormalised inverse FFT (`x_j = Σ_k X_k e^{+2πi jk/N}`) of one line by the GPU kernel's
/// Stockham algorithm, with its twiddle table, in the precision of `T`.
pub fn stockham_inverse<T: FftNum>(line: &mut [Complex<T>], twiddles: &[Complex<T>]) {
    let n = line.len();
    assert!(n.is_power_of_two() && twiddles.len() == n / 2);
    let half = n / 2;
    let mut src = line.to_vec();
    let mut dst = vec![src[0]; n];
    let mut p = 1;
    while p < n {
        for t in 0..half {
            let k = t % p;
            let w = twiddles[k * (n / (2 * p))];
            let a = src[t];
            let b = src[t + half] * w;
            let out = 2 * t - k;
            dst[out] = a + b;
            dst[out + p] = a - b;
        }
        std::mem::swap(&mut src, &mut dst);
        p *= 2;
    }
    line.copy_from_slice(&src);
}

/// One entry of the radix-2 butterfly table: `out[i] = in[a] + w · in[b]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Butterfly {
    /// The signed twiddle w (the bottom half of a butterfly carries −w), from f64.
    pub twiddle: [f32; 2],
    /// Index of the term without twiddle.
    pub a: u32,
    /// Index of the term with twiddle.
    pub b: u32,
}

fn bit_reverse(i: u32, bits: u32) -> u32 {
    i.reverse_bits() >> (32 - bits)
}

/// The butterfly table of the baseline multi-pass radix-2 FFT (decimation in time, the
/// "butterfly texture" of the design's own implementation and of most GPU FFT oceans):
/// `log₂N` stages × N entries, stage-major. Stage 0 reads the input in bit-reversed order, so
/// the result comes out in natural order. One dispatch per stage per axis.
///
/// This is the baseline the Stockham kernel is measured against, not the default: it moves
/// every field through memory once per stage instead of twice per axis.
pub fn butterfly_table(n: u32) -> Vec<Butterfly> {
    let bits = n.ilog2();
    let mut table = Vec::with_capacity((n * bits) as usize);
    for stage in 0..bits {
        let span = 1u32 << stage;
        for i in 0..n {
            let k = i % (2 * span);
            let group = i - k;
            let (a, b, m, sign) = if k < span {
                (group + k, group + k + span, k, 1.0)
            } else {
                (group + k - span, group + k, k - span, -1.0)
            };
            let angle = TAU * f64::from(m) / f64::from(2 * span);
            let (s, c) = angle.sin_cos();
            let (a, b) = if stage == 0 {
                (bit_reverse(a, bits), bit_reverse(b, bits))
            } else {
                (a, b)
            };
            table.push(Butterfly {
                twiddle: [(sign * c) as f32, (sign * s) as f32],
                a,
                b,
            });
        }
    }
    table
}

/// Unnormalised inverse FFT of one line by the baseline radix-2 passes and their table.
pub fn radix2_inverse(line: &mut [Complex64], table: &[Butterfly]) {
    let n = line.len();
    let mut src = line.to_vec();
    let mut dst = vec![Complex64::new(0.0, 0.0); n];
    for stage in table.chunks_exact(n) {
        for (out, butterfly) in dst.iter_mut().zip(stage) {
            let w = Complex64::new(
                f64::from(butterfly.twiddle[0]),
                f64::from(butterfly.twiddle[1]),
            );
            *out = src[butterfly.a as usize] + w * src[butterfly.b as usize];
        }
        std::mem::swap(&mut src, &mut dst);
    }
    line.copy_from_slice(&src);
}

/// The twiddles of [`twiddles`] as f64 complex numbers (for the f64 mirror).
pub fn twiddles_f64(n: u32) -> Vec<Complex64> {
    (0..n / 2)
        .map(|m| Complex64::from_polar(1.0, TAU * f64::from(m) / f64::from(n)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustfft::FftPlanner;

    fn signal(n: usize) -> Vec<Complex64> {
        (0..n)
            .map(|i| {
                let x = i as f64;
                Complex64::new((0.37 * x).sin() + 0.1 * x.cos(), (1.3 * x).cos() - 0.05 * x)
            })
            .collect()
    }

    #[test]
    fn stockham_matches_rustfft_for_every_size() {
        let mut planner = FftPlanner::<f64>::new();
        for n in FFT_SIZES.iter().copied().chain([2, 4, 8, 16, 32]) {
            let input = signal(n as usize);
            let mut expected = input.clone();
            planner.plan_fft_inverse(n as usize).process(&mut expected);
            let mut got = input;
            stockham_inverse(&mut got, &twiddles_f64(n));
            for (a, b) in got.iter().zip(&expected) {
                assert!((a - b).norm() < 1e-9 * f64::from(n), "n = {n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn f32_twiddles_from_f64_keep_the_error_near_rounding() {
        // The same transform in f32 with the uploaded f32 table: relative L2 error close to
        // f32 rounding times log₂N, the bound the GPU test asserts.
        let mut planner = FftPlanner::<f64>::new();
        for n in FFT_SIZES {
            let input = signal(n as usize);
            let mut expected = input.clone();
            planner.plan_fft_inverse(n as usize).process(&mut expected);
            let table: Vec<Complex<f32>> = twiddles(n)
                .iter()
                .map(|t| Complex::new(t[0], t[1]))
                .collect();
            let mut got: Vec<Complex<f32>> = input
                .iter()
                .map(|c| Complex::new(c.re as f32, c.im as f32))
                .collect();
            stockham_inverse(&mut got, &table);
            let err: f64 = got
                .iter()
                .zip(&expected)
                .map(|(a, b)| (Complex64::new(f64::from(a.re), f64::from(a.im)) - b).norm_sqr())
                .sum();
            let norm: f64 = expected
                .iter()
                .map(rustfft::num_complex::Complex::norm_sqr)
                .sum();
            let relative = (err / norm).sqrt();
            let bound = f64::from(f32::EPSILON) * f64::from(n.ilog2());
            assert!(
                relative < bound,
                "n = {n}: relative L2 {relative:e} ≥ {bound:e}"
            );
        }
    }

    #[test]
    fn radix2_baseline_matches_rustfft() {
        let mut planner = FftPlanner::<f64>::new();
        for n in FFT_SIZES.iter().copied().chain([2, 4, 8, 16, 32]) {
            let input = signal(n as usize);
            let mut expected = input.clone();
            planner.plan_fft_inverse(n as usize).process(&mut expected);
            let mut got = input;
            radix2_inverse(&mut got, &butterfly_table(n));
            for (a, b) in got.iter().zip(&expected) {
                // The table's twiddles are f32: error ~ ε_f32 · log₂N relative.
                assert!((a - b).norm() < 1e-5 * f64::from(n), "n = {n}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn limits_fit_webgpu_defaults() {
        for n in FFT_SIZES {
            assert!(workgroup_size(n) <= 256);
            assert!(workgroup_storage_bytes(n) <= 16 * 1024);
            assert_eq!((n / 2) % workgroup_size(n), 0);
        }
    }
}
