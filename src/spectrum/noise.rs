//! Deterministic Gaussian pairs for the initial spectrum (docs/physics.md, *Initial spectrum and
//! noise*; Box & Muller 1958).
//!
//! Takes (seed, cascade, signed wavenumber index n, m) and produces two independent standard
//! normal numbers (ξr, ξi). The pair depends on the *signed* index, not on the texel, so raising
//! the FFT size N adds short waves and keeps every long wave a user has tuned exactly as it was.
//!
//! Only 32-bit integer operations feed the uniforms (WGSL has no 64-bit integers), so the GPU's
//! initial-spectrum pass computes bit-identical uniforms; they are multiples of 2⁻²³ offset by
//! 2⁻²⁴, exact in f32, never 0 (Box–Muller's `ln(0)`) and never 1.

use std::f64::consts::TAU;

/// Chris Wellons' `lowbias32` integer hash (bias 0.17, full avalanche).
pub const fn lowbias32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Salt that separates the second uniform's hash from the first.
pub const SECOND_UNIFORM_SALT: u32 = 0x68e3_1da4;

/// The 32-bit hash of (seed, cascade, n, m) from which both uniforms derive.
pub const fn wave_hash(seed: u32, cascade: u32, n: i32, m: i32) -> u32 {
    let h = lowbias32(m as u32);
    let h = lowbias32(h ^ (n as u32));
    let h = lowbias32(h ^ cascade);
    lowbias32(h ^ seed)
}

/// A uniform in (0, 1) from the top 23 bits of a hash: `(bits + ½) / 2²³`, exact in f32.
pub fn unit_uniform(hash: u32) -> f64 {
    ((hash >> 9) as f64 + 0.5) * (1.0 / 8_388_608.0)
}

/// The two uniforms of (seed, cascade, n, m).
pub fn wave_uniforms(seed: u32, cascade: u32, n: i32, m: i32) -> (f64, f64) {
    let h1 = wave_hash(seed, cascade, n, m);
    let h2 = lowbias32(h1 ^ SECOND_UNIFORM_SALT);
    (unit_uniform(h1), unit_uniform(h2))
}

/// Two independent standard normal numbers by Box–Muller.
pub fn gaussian_pair(seed: u32, cascade: u32, n: i32, m: i32) -> (f64, f64) {
    let (u1, u2) = wave_uniforms(seed, cascade, n, m);
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (TAU * u2).sin_cos();
    (r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_is_fixed_across_platforms_and_versions() {
        // Changing these changes every ocean every user has tuned: do not, without a major release.
        assert_eq!(lowbias32(0), 0);
        assert_eq!(lowbias32(1), 0x6889_90c0);
        assert_eq!(wave_hash(0, 0, 0, 0), 0);
        assert_eq!(wave_hash(1, 2, -3, 4), 0xfc53_9b4d);
    }

    #[test]
    fn uniforms_are_open_interval_and_f32_exact() {
        for hash in [0, 1, 511, 512, u32::MAX - 1, u32::MAX] {
            let u = unit_uniform(hash);
            assert!(u > 0.0 && u < 1.0);
            assert_eq!(u as f32 as f64, u);
        }
    }

    #[test]
    fn gaussian_moments() {
        let mut sum = [0.0; 2];
        let mut sum2 = [0.0; 2];
        let mut cross = 0.0;
        let mut count = 0.0;
        for n in -64..64 {
            for m in -64..64 {
                let (a, b) = gaussian_pair(7, 1, n, m);
                sum[0] += a;
                sum[1] += b;
                sum2[0] += a * a;
                sum2[1] += b * b;
                cross += a * b;
                count += 1.0;
            }
        }
        // 16384 samples: standard errors 0.008 (mean), 0.011 (variance).
        for c in 0..2 {
            assert!((sum[c] / count).abs() < 0.04, "mean {}", sum[c] / count);
            assert!(
                (sum2[c] / count - 1.0).abs() < 0.05,
                "variance {}",
                sum2[c] / count
            );
        }
        assert!(
            (cross / count).abs() < 0.04,
            "correlation {}",
            cross / count
        );
    }

    #[test]
    fn pairs_depend_on_every_input() {
        let base = gaussian_pair(1, 0, 3, 5);
        assert_ne!(base, gaussian_pair(2, 0, 3, 5));
        assert_ne!(base, gaussian_pair(1, 1, 3, 5));
        assert_ne!(base, gaussian_pair(1, 0, -3, 5));
        assert_ne!(base, gaussian_pair(1, 0, 5, 3));
    }
}
