//! The GPU FFT's plan: sizes, the kernel's layout on the device, f64 twiddles, and a CPU mirror
//! of the kernel.
//!
//! Takes an FFT size N (a power of two, [`MIN_FFT_SIZE`]..=[`MAX_FFT_SIZE`]), the packed fields F
//! the step transforms and the device's workgroup memory, and produces what the `fft.wgsl`
//! passes need ([`OceanFftKernel`]): the radices of the stages, the lines per workgroup, how many
//! fields cross workgroup memory at once, and the twiddle table `e^{+2πi m/N}` for m < N,
//! computed in f64 and rounded once to f32 (hardware `sin`/`cos` would triple the FFT error:
//! docs/physics.md, *FFT*).
//!
//! The kernel is a mixed-radix Stockham autosort FFT (Stockham 1966; the formulation of
//! Bainville, *OpenCL Fast Fourier Transform*, 2010; radices in registers as in Govindaraju et
//! al., *High performance discrete Fourier transforms on graphics processors*, SC 2008). Each
//! invocation owns [`ELEMENTS`] = 8 elements of a line, elements `t + e·N/8` of invocation t,
//! of every packed field at once, in registers. A stage of radix r and span p (the product of
//! the radices before it) is, for each of the invocation's 8/r butterflies b = t + i·N/8:
//!
//! ```text
//! k = b mod p
//! x_j = src[b + j·N/r] · w(j·k·N/(p·r))      for j in 0..r   (w(m) = e^{+2πi m/N})
//! y = the r-point inverse DFT of x
//! dst[(b − k)·r + k + m·p] = y_m             for m in 0..r
//! ```
//!
//! `src[b + j·N/r]` is element `i + j·8/r` of the invocation, and in the last stage (p = N/r)
//! `dst[b + m·N/r]` is its element `i + m·8/r`: the first stage reads the invocation's own
//! elements and the last writes them, so a line is loaded from memory once, in natural order,
//! and stored once. Only between stages do the elements cross workgroup memory (one store, one
//! barrier, one load, one barrier per stage after the first): one exchange at N = 64 (8·8), two
//! at 128 to 512, three at 1024. The twiddles of a stage are loaded once and serve every field.
//!
//! [`stockham_inverse`] runs exactly this, invocation by invocation, on the CPU; its tests prove
//! the indexing against rustfft before any GPU is involved.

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
/// Elements of a line each invocation of the FFT kernel owns (the largest radix).
pub const ELEMENTS: u32 = 8;
/// Invocations per workgroup of the FFT kernel are at least this for every N (lines are
/// grouped until they are), so small transforms still fill a GPU's SIMD width.
pub const MIN_INVOCATIONS: u32 = 32;
/// Workgroup memory the FFT kernel uses at most, bytes, when the device allows it (more would
/// cost occupancy for no fewer barriers).
pub const MAX_WORKGROUP_STORAGE: u32 = 32 * 1024;
/// WebGPU's default `max_compute_workgroup_storage_size`, bytes: every device has this much.
pub const MIN_WORKGROUP_STORAGE: u32 = 16 * 1024;

/// The radices of the stages for size `n`: as many 8s as fit, then one 4 or 2 first (the first
/// stage needs no twiddles).
pub fn radices(n: u32) -> Vec<u32> {
    assert!(
        n.is_power_of_two() && n >= ELEMENTS * ELEMENTS / 8,
        "n = {n}"
    );
    let bits = n.ilog2();
    let mut radices = Vec::new();
    if !bits.is_multiple_of(3) {
        radices.push(1 << (bits % 3));
    }
    radices.extend(std::iter::repeat_n(ELEMENTS, (bits / 3) as usize));
    radices
}

/// Lines (rows or columns) one workgroup of the FFT kernel transforms at size `n`: enough for
/// [`MIN_INVOCATIONS`]. A dispatch has N / lines workgroups per cascade.
pub fn lines_per_workgroup(n: u32) -> u32 {
    (MIN_INVOCATIONS * ELEMENTS / n).max(1)
}

/// Workgroup-memory index of line element `i`: one padding word every eight, so that the
/// strided stores of a stage fall in distinct banks.
pub const fn padded_index(i: u32) -> u32 {
    i + (i >> PAD_SHIFT)
}

/// log₂ of the words between two padding words of [`padded_index`].
pub const PAD_SHIFT: u32 = 3;

/// The FFT kernel's layout for one FFT size and field count on one device (shader defs of
/// `fft.wgsl`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OceanFftKernel {
    /// FFT size N.
    pub n: u32,
    /// Packed complex fields transformed together, 1..=4.
    pub fields: u32,
    /// Radices of the stages, first to last (product N).
    pub radices: Vec<u32>,
    /// Lines (rows or columns) per workgroup.
    pub lines: u32,
    /// Fields that cross workgroup memory together in an exchange.
    pub field_chunk: u32,
}

impl OceanFftKernel {
    /// The layout for size `n` and `fields` packed fields within `max_storage` bytes of
    /// workgroup memory (the device's limit; [`MAX_WORKGROUP_STORAGE`] is used at most). At
    /// least one field crosses at a time: a device with less memory than that cannot run this
    /// size ([`crate::device::OceanDeviceCapabilities::fits`]).
    pub fn new(n: u32, fields: u32, max_storage: u32) -> Self {
        let fields = fields.clamp(1, 4);
        let lines = lines_per_workgroup(n);
        let budget = max_storage.min(MAX_WORKGROUP_STORAGE);
        let per_field = lines * padded_index(n) * 8;
        // As few exchanges as fit, then as even as possible (4 = 2 + 2, not 3 + 1).
        let fit = (budget / per_field).clamp(1, fields);
        let rounds = fields.div_ceil(fit);
        let field_chunk = fields.div_ceil(rounds);
        Self {
            n,
            fields,
            radices: radices(n),
            lines,
            field_chunk,
        }
    }

    /// Invocations per line, N/8.
    pub fn invocations_per_line(&self) -> u32 {
        self.n / ELEMENTS
    }

    /// Invocations per workgroup.
    pub fn workgroup_size(&self) -> u32 {
        self.invocations_per_line() * self.lines
    }

    /// f32 words of each of the two workgroup arrays (real and imaginary parts).
    pub fn scratch_words(&self) -> u32 {
        self.field_chunk * self.lines * padded_index(self.n)
    }

    /// Workgroup memory used, bytes.
    pub fn storage_bytes(&self) -> u32 {
        2 * 4 * self.scratch_words()
    }

    /// Exchanges through workgroup memory per line: (stages − 1) × rounds of fields.
    pub fn exchanges(&self) -> u32 {
        (self.radices.len() as u32 - 1) * self.fields.div_ceil(self.field_chunk)
    }
}

/// The twiddle table `e^{+2πi m/N}` for m in 0..N, from f64, rounded once to f32.
pub fn twiddles(n: u32) -> Vec<[f32; 2]> {
    twiddles_f64(n)
        .iter()
        .map(|w| [w.re as f32, w.im as f32])
        .collect()
}

/// The twiddles of [`twiddles`] in f64 (for the f64 mirror).
pub fn twiddles_f64(n: u32) -> Vec<Complex64> {
    (0..n)
        .map(|m| {
            let (s, c) = (TAU * f64::from(m) / f64::from(n)).sin_cos();
            Complex64::new(c, s)
        })
        .collect()
}

/// The r-point inverse DFT (r = 2, 4 or 8) of `x`, in place, as the kernel computes it: radix-2
/// splits with the constants ±1, ±i and (±1 + i)/√2.
fn small_inverse_dft<T: FftNum>(x: &mut [Complex<T>]) {
    let i_times = |z: Complex<T>| Complex::new(-z.im, z.re);
    match x.len() {
        2 => {
            let (a, b) = (x[0], x[1]);
            x[0] = a + b;
            x[1] = a - b;
        }
        4 => {
            let (a0, a1) = (x[0] + x[2], x[0] - x[2]);
            let (a2, a3) = (x[1] + x[3], i_times(x[1] - x[3]));
            x[0] = a0 + a2;
            x[1] = a1 + a3;
            x[2] = a0 - a2;
            x[3] = a1 - a3;
        }
        8 => {
            let mut even = [x[0], x[2], x[4], x[6]];
            let mut odd = [x[1], x[3], x[5], x[7]];
            small_inverse_dft(&mut even);
            small_inverse_dft(&mut odd);
            let h = T::from_f64(std::f64::consts::FRAC_1_SQRT_2).expect("a float");
            let w = [
                odd[0],
                Complex::new(odd[1].re - odd[1].im, odd[1].re + odd[1].im) * h,
                i_times(odd[2]),
                Complex::new(-odd[3].re - odd[3].im, odd[3].re - odd[3].im) * h,
            ];
            for m in 0..4 {
                x[m] = even[m] + w[m];
                x[m + 4] = even[m] - w[m];
            }
        }
        r => panic!("no radix {r}"),
    }
}

/// Unnormalised inverse FFT (`x_j = Σ_k X_k e^{+2πi jk/N}`) of one line by the GPU kernel's
/// algorithm (see the module docs), invocation by invocation, with its twiddle table of N
/// entries, in the precision of `T`.
pub fn stockham_inverse<T: FftNum>(line: &mut [Complex<T>], twiddles: &[Complex<T>]) {
    let n = line.len() as u32;
    assert!(twiddles.len() == n as usize);
    let e_count = ELEMENTS as usize;
    let per_line = n / ELEMENTS;
    // Each invocation's registers: element t + e·N/8.
    let mut registers: Vec<Vec<Complex<T>>> = (0..per_line)
        .map(|t| {
            (0..ELEMENTS)
                .map(|e| line[(t + e * per_line) as usize])
                .collect()
        })
        .collect();
    let radices = radices(n);
    let mut span = 1;
    for (stage, &r) in radices.iter().enumerate() {
        let butterflies = ELEMENTS / r;
        let mut memory = vec![Complex::new(T::zero(), T::zero()); n as usize];
        for (t, v) in registers.iter_mut().enumerate() {
            let t = t as u32;
            for i in 0..butterflies {
                let b = t + i * per_line;
                let k = b % span;
                let mut x: Vec<Complex<T>> = (0..r)
                    .map(|j| {
                        let e = (i + j * butterflies) as usize;
                        v[e] * twiddles[(j * k * (n / (span * r))) as usize]
                    })
                    .collect();
                small_inverse_dft(&mut x);
                for (m, y) in x.into_iter().enumerate() {
                    let m = m as u32;
                    v[(i + m * butterflies) as usize] = y;
                    memory[((b - k) * r + k + m * span) as usize] = y;
                }
            }
        }
        span *= r;
        if stage + 1 < radices.len() {
            // The exchange: every invocation reloads its elements in natural order.
            for (t, v) in registers.iter_mut().enumerate() {
                for (e, value) in v.iter_mut().enumerate().take(e_count) {
                    *value = memory[t + e * per_line as usize];
                }
            }
        }
    }
    for (t, v) in registers.iter().enumerate() {
        for (e, value) in v.iter().enumerate() {
            line[t + e * per_line as usize] = *value;
        }
    }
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
/// "butterfly texture" of most GPU FFT oceans):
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
        for n in FFT_SIZES.iter().copied().chain([8, 16, 32]) {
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
    fn the_last_stage_writes_each_invocations_own_elements() {
        // The property the kernel relies on to store a line straight from registers.
        for n in FFT_SIZES {
            let r = *radices(n).last().expect("a stage");
            let (span, per_line) = (n / r, n / ELEMENTS);
            for t in 0..per_line {
                for i in 0..ELEMENTS / r {
                    let b = t + i * per_line;
                    let k = b % span;
                    for m in 0..r {
                        let e = i + m * (ELEMENTS / r);
                        assert_eq!((b - k) * r + k + m * span, t + e * per_line, "n = {n}");
                    }
                }
            }
        }
    }

    #[test]
    fn layouts_fit_every_device_and_use_the_memory_they_are_given() {
        for n in FFT_SIZES {
            assert_eq!(radices(n).iter().product::<u32>(), n);
            for fields in 1..=4 {
                for storage in [MIN_WORKGROUP_STORAGE, 48 * 1024] {
                    let k = OceanFftKernel::new(n, fields, storage);
                    assert!(
                        k.storage_bytes() <= storage.min(MAX_WORKGROUP_STORAGE),
                        "{k:?}"
                    );
                    assert!(k.workgroup_size() >= MIN_INVOCATIONS && k.workgroup_size() <= 256);
                    assert!((1..=fields).contains(&k.field_chunk));
                    assert_eq!(n % k.lines, 0);
                }
            }
        }
        // 512² with four fields: one exchange round per stage with 32 KiB, two with 16 KiB.
        assert_eq!(OceanFftKernel::new(512, 4, 48 * 1024).field_chunk, 4);
        assert_eq!(
            OceanFftKernel::new(512, 4, MIN_WORKGROUP_STORAGE).field_chunk,
            2
        );
        assert_eq!(OceanFftKernel::new(1024, 4, 48 * 1024).exchanges(), 6);
    }

    #[test]
    fn padding_spreads_a_stages_strided_stores_over_the_banks() {
        // The stores of a warp's 32 invocations for one output m, at the first two stages of
        // 512 (span 1 and 8, radix 8): 32 distinct banks of 32.
        for span in [1u32, 8] {
            for m in 0..8 {
                let banks: std::collections::BTreeSet<u32> = (0..32u32)
                    .map(|t| {
                        let k = t % span;
                        padded_index((t - k) * 8 + k + m * span) % 32
                    })
                    .collect();
                assert_eq!(banks.len(), 32, "span {span}, m {m}");
            }
        }
    }
}
