//! Exact, periodic wave phases (docs/physics.md, *Time and looping*).
//!
//! Takes a wave's angular frequency ω (rad/s), the loop period T (s) and the simulated time t (s)
//! and produces its phase ω t in [−π, π), exactly periodic in T and free of drift at any t.
//!
//! `ω t` in f32 loses phase after hours (0.16 rad at ω = 20 rad/s after a day) and GPU `sin`/`cos`
//! are only accurate on [−π, π]. So every ω is quantised to the nearest multiple n·ω₀ of
//! ω₀ = 2π/T (rounded, not floored: the relative error is at most ω₀/(2ω)), time is reduced on
//! the CPU in f64 to `ticks = ⌊frac(t/T) · 2³²⌋`, and the phase is the wrapping product
//! `n · ticks mod 2³²` of two u32, read as a signed fraction of a turn. The GPU does the same
//! integer product, so CPU and GPU phases agree to the last bit before the final conversion.

use std::f64::consts::TAU;

use super::{CascadeBand, DispersionParams, dispersion};

/// 2³², the number of ticks in one loop period.
pub const TICKS_PER_PERIOD: f64 = 4_294_967_296.0;

/// The quantised frequency index n = round(ω / ω₀), ω₀ = 2π/T; saturates at `u32::MAX`.
pub fn frequency_index(omega: f64, period: f64) -> u32 {
    let n = (omega * period / TAU).round();
    if n.is_nan() || n <= 0.0 {
        0
    } else if n >= f64::from(u32::MAX) {
        u32::MAX
    } else {
        n as u32
    }
}

/// The quantised angular frequency n·ω₀, rad/s.
pub fn quantised_omega(omega: f64, period: f64) -> f64 {
    f64::from(frequency_index(omega, period)) * TAU / period
}

/// Length of a cascade's frequency-index table: one entry per squared integer wavenumber radius
/// r² = n² + m² of the band, capped at the grid's largest, N²/2.
pub fn frequency_table_len(band: &CascadeBand, n: u32) -> u32 {
    let max_r2 = n * n / 2;
    band.r2_bounds().1.min(max_r2 + 1)
}

/// The frequency index of every squared integer radius r² = n² + m² of a cascade:
/// `table[r²] = round(ω(√r² · Δk) · T / 2π)`, computed once in f64.
///
/// The GPU looks its indices up in this table instead of evaluating ω in f32, so CPU reference,
/// CPU wave queries and GPU use the very same integer frequencies: their phases agree exactly at
/// every time, where an index off by one would drift apart by 2π t/T.
pub fn frequency_index_table(
    dispersion_params: &DispersionParams,
    band: &CascadeBand,
    n: u32,
    period: f64,
) -> Vec<u32> {
    let dk = band.delta_k();
    (0..frequency_table_len(band, n))
        .map(|r2| {
            let k = f64::from(r2).sqrt() * dk;
            frequency_index(dispersion(k, dispersion_params), period)
        })
        .collect()
}

/// Fraction bits of a cascade's Doppler steps ([`OceanDopplerSteps`]).
pub const DOPPLER_FRACTION_BITS: u32 = 19;

/// A cascade's Doppler shift on a uniform current U⃗, in exact integers: bin (n, m) (signed
/// indices; k⃗ = (n, m)·Δk) moves by d(n, m) ≈ (k⃗·U⃗)·T/2π frequency indices, so that its
/// frequency is ω = (n₀(|k⃗|) + d)·2π/T: the dispersion relation's ω₀ plus the Doppler shift
/// k⃗·U⃗, and still a whole multiple of 2π/T (the sea still loops exactly in T).
///
/// d is linear in the whole steps and rounds only the fraction, symmetrically, so that
/// d(−n, −m) = −d(n, m) exactly: the spectrum stays Hermitian (every field real). Its error
/// against (k⃗·U⃗)·T/2π is at most half an index (2⁻²⁰ of an index per unit of n and m from the
/// steps' own rounding). The GPU computes the same integers in 32 bits (the whole part wraps,
/// as the phases do; the fraction's products stay below 2²⁹ for |n|, |m| ≤ 512), so CPU and GPU
/// phases agree exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OceanDopplerSteps {
    /// Whole frequency indices per unit of n and of m (truncated toward zero).
    pub whole: [i32; 2],
    /// The rest, in 2^−[`DOPPLER_FRACTION_BITS`] indices, each of magnitude below
    /// 2^[`DOPPLER_FRACTION_BITS`].
    pub fraction: [i32; 2],
}

impl OceanDopplerSteps {
    /// The steps of a cascade of wavenumber spacing `delta_k` (rad/m) on current `current`
    /// (m/s, x and z) with loop period `period` (s). Zero for a zero or non-finite current.
    pub fn new(current: [f64; 2], delta_k: f64, period: f64) -> Self {
        let scale = f64::from(1u32 << DOPPLER_FRACTION_BITS);
        let mut steps = Self::default();
        for (axis, velocity) in current.into_iter().enumerate() {
            // Indices per unit of the bin index, in fixed point.
            let fixed = (velocity * delta_k * period / TAU * scale).round();
            if !fixed.is_finite() || fixed.abs() >= f64::from(i32::MAX) * scale {
                return Self::default();
            }
            let fixed = fixed as i64;
            let whole = fixed / (1i64 << DOPPLER_FRACTION_BITS);
            steps.whole[axis] = whole as i32;
            steps.fraction[axis] = (fixed - (whole << DOPPLER_FRACTION_BITS)) as i32;
        }
        steps
    }

    /// Whether every shift is zero.
    pub fn is_zero(&self) -> bool {
        *self == Self::default()
    }

    /// d(n, m), exact (not wrapped): the whole steps times (n, m) plus the fraction's
    /// product rounded half away from zero.
    pub fn shift(&self, n: i32, m: i32) -> i64 {
        let whole =
            i64::from(n) * i64::from(self.whole[0]) + i64::from(m) * i64::from(self.whole[1]);
        let x =
            i64::from(n) * i64::from(self.fraction[0]) + i64::from(m) * i64::from(self.fraction[1]);
        let half = 1i64 << (DOPPLER_FRACTION_BITS - 1);
        whole + x.signum() * ((x.abs() + half) >> DOPPLER_FRACTION_BITS)
    }

    /// The steps as the GPU reads them: (whole n, whole m, fraction n, fraction m).
    pub fn packed(&self) -> [i32; 4] {
        [
            self.whole[0],
            self.whole[1],
            self.fraction[0],
            self.fraction[1],
        ]
    }
}

/// A frequency index (possibly negative: a wave carried backwards by a current stronger than
/// its phase speed) as the phases use it, modulo 2³².
pub fn wrapped_index(index: i64) -> u32 {
    index as u32
}

/// Simulated time reduced to ticks of the loop period: ⌊frac(t/T) · 2³²⌋. Negative times wrap.
pub fn time_ticks(time: f64, period: f64) -> u32 {
    let fraction = (time / period).rem_euclid(1.0);
    if !fraction.is_finite() {
        return 0;
    }
    // `as u64` then `as u32`: a fraction that rounds up to 1.0 wraps to tick 0.
    ((fraction * TICKS_PER_PERIOD).floor() as u64) as u32
}

/// The phase of frequency index `n` at `ticks`, as the signed 32-bit fraction of a turn.
pub fn phase_turns(n: u32, ticks: u32) -> i32 {
    n.wrapping_mul(ticks) as i32
}

/// The phase of frequency index `n` at `ticks`, rad, in [−π, π).
pub fn phase(n: u32, ticks: u32) -> f64 {
    f64::from(phase_turns(n, ticks)) * (TAU / TICKS_PER_PERIOD)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn phase_is_exactly_periodic_also_after_thirty_days() {
        let period = 1000.0;
        let thirty_days = 30.0 * 86_400.0;
        for n in [1, 17, 3183, 40_000] {
            for t in [0.0, 12.345, thirty_days + 0.25] {
                let a = phase(n, time_ticks(t, period));
                let b = phase(n, time_ticks(t + period, period));
                assert_eq!(a, b, "n {n}, t {t}");
            }
        }
    }

    #[test]
    fn phase_matches_omega_t_for_short_times() {
        let period = 1000.0;
        let omega = quantised_omega(2.5, period);
        for t in [0.0, 0.016, 1.0, 37.7] {
            let expected = (omega * t + PI).rem_euclid(TAU) - PI;
            let got = phase(frequency_index(2.5, period), time_ticks(t, period));
            // One tick of a 1000 s period is 2.3e-7 s: ω·tick ≈ 6e-7 rad.
            assert!((got - expected).abs() < 2e-6, "t {t}: {got} vs {expected}");
        }
    }

    #[test]
    fn quantisation_rounds_to_nearest() {
        let period = 1000.0;
        let w0 = TAU / period;
        assert_eq!(frequency_index(2.4 * w0, period), 2);
        assert_eq!(frequency_index(2.6 * w0, period), 3);
        assert_eq!(frequency_index(0.0, period), 0);
        assert_eq!(frequency_index(f64::NAN, period), 0);
        // Relative error at most ω₀/(2ω): under 0.5 % for a 10 s wave at T = 1000 s.
        let omega = TAU / 10.0;
        assert!((quantised_omega(omega, period) - omega).abs() / omega <= w0 / (2.0 * omega));
    }

    #[test]
    fn doppler_shifts_are_k_dot_u_and_antisymmetric() {
        let (period, delta_k) = (1000.0, TAU / 90.0);
        for current in [
            [1.5, 0.0],
            [0.75, 1.299],
            [-5.0, 0.3],
            [0.0, 0.0],
            [1e-7, -2e-7],
        ] {
            let steps = OceanDopplerSteps::new(current, delta_k, period);
            assert_eq!(steps.is_zero(), current == [0.0, 0.0]);
            for (n, m) in [(1, 0), (0, 1), (31, -7), (-512, 511), (300, 300), (0, 0)] {
                let d = steps.shift(n, m);
                assert_eq!(steps.shift(-n, -m), -d, "({n}, {m})");
                let exact =
                    (f64::from(n) * current[0] + f64::from(m) * current[1]) * delta_k * period
                        / TAU;
                assert!(
                    (d as f64 - exact).abs() <= 0.5 + 1e-3,
                    "{current:?} ({n}, {m}): {d} vs {exact}"
                );
            }
        }
        // The fraction's products fit 32 bits for every bin of the largest grid (the GPU's).
        let steps = OceanDopplerSteps::new([5.0, -5.0], TAU / 1.0, 1.0e6);
        let bound = 512 * (i64::from(steps.fraction[0].abs()) + i64::from(steps.fraction[1].abs()));
        assert!(bound < 1 << 30);
        assert!(OceanDopplerSteps::new([f64::NAN, 0.0], delta_k, period).is_zero());
        assert_eq!(wrapped_index(-1), u32::MAX);
    }

    #[test]
    fn table_covers_the_band() {
        let p = DispersionParams::default();
        let band = crate::spectrum::cascade_bands(&[100.0], 64, 4.0)[0];
        let table = frequency_index_table(&p, &band, 64, 1000.0);
        // k_max / Δk = N / samples_per_wavelength = 16: the band ends before r² = 256.
        assert_eq!(table.len(), 256);
        let k = 10f64.sqrt() * band.delta_k();
        assert_eq!(table[10], frequency_index(dispersion(k, &p), 1000.0));
        let full = CascadeBand {
            k_max: f64::INFINITY,
            ..band
        };
        assert_eq!(frequency_table_len(&full, 64), 64 * 64 / 2 + 1);
    }

    #[test]
    fn negative_and_huge_times_are_finite() {
        assert_eq!(time_ticks(-250.0, 1000.0), time_ticks(750.0, 1000.0));
        assert_eq!(time_ticks(f64::NAN, 1000.0), 0);
        let _ = time_ticks(1e300, 1000.0);
        assert!(phase(u32::MAX, u32::MAX).abs() <= PI);
    }
}
