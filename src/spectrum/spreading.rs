//! Directional spreading: Donelan–Banner, with Horvath's swell and a spread blend
//! (docs/physics.md, *Directional spreading*; Donelan, Hamilton & Hui 1985; Horvath 2015 §5).
//!
//! Takes an angular frequency ω (rad/s) and a direction θ relative to the wind (rad) and produces
//! the spreading D(ω, θ) (1/rad), normalised so that `∫_{-π}^{π} D dθ = 1` for every ω.
//!
//! - Donelan–Banner: `D = β / (2 tanh(βπ)) · sech²(βθ)` with β piecewise in ω/ω_p. Its limit as
//!   β → 0 is the uniform 1/(2π), used below β = 10⁻⁶ (the formula is 0/0 at β = 0).
//! - Swell (Horvath eq. 44): Horvath elongates a cos-2s spreading by adding
//!   `s_ξ = 16 tanh(ω_p/ω) ξ²` to its exponent s, so long waves (ω < ω_p) narrow the most. We add
//!   s_ξ in the same currency to Donelan–Banner by matching angular variances: sech²(βθ) has
//!   variance π²/(12β²) and cos^{2s}(θ/2) ≈ e^{-sθ²/4} has 2/s, so s ≙ 24β²/π² and the swollen
//!   spread is Donelan–Banner at `β' = √(β² + π² s_ξ / 24)`. It stays exactly normalised.
//! - Spread blend b ∈ [0, 1]: `D = (1 − b)/(2π) + b · D_DB(β')`, from omnidirectional (0) to
//!   fully wind-aligned (1). Also exactly normalised.

use std::f64::consts::{PI, TAU};

use super::dispersion::{TANH_SATURATION, sech2};

/// Below this β, Donelan–Banner is replaced by its limit 1/(2π).
pub const MIN_BETA: f64 = 1e-6;

/// Parameters of the directional spreading (the peak frequency comes from the frequency spectrum).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpreadingParams {
    /// Horvath's swell ξ, dimensionless, ≥ 0 (0: pure wind sea; 1: long, aligned swell).
    pub swell: f64,
    /// Spread blend b in [0, 1] (0: omnidirectional, 1: Donelan–Banner).
    pub spread_blend: f64,
}

/// Donelan–Banner's β(ω/ω_p): 2.61 r^1.3 below r = 0.95, 2.28 r^-1.3 below 1.6, then 10^ε with
/// ε = −0.4 + 0.8393 exp(−0.567 ln r²).
pub fn donelan_banner_beta(ratio: f64) -> f64 {
    let r = ratio.max(0.0);
    if r < 0.95 {
        2.61 * r.powf(1.3)
    } else if r < 1.6 {
        2.28 * r.powf(-1.3)
    } else {
        let epsilon = -0.4 + 0.8393 * (-0.567 * (r * r).ln()).exp();
        10f64.powf(epsilon)
    }
}

/// Donelan–Banner's `β / (2 tanh(βπ)) · sech²(βθ)` for a given β, with θ wrapped to [-π, π].
pub fn donelan_banner_with_beta(beta: f64, theta: f64) -> f64 {
    if beta.is_nan() || beta < MIN_BETA {
        return 1.0 / TAU;
    }
    let theta = wrap_angle(theta);
    beta / (2.0 * (beta * PI).tanh()) * sech2(beta * theta)
}

/// Donelan–Banner spreading D(ω, θ), 1/rad.
pub fn donelan_banner(omega: f64, peak_omega: f64, theta: f64) -> f64 {
    donelan_banner_with_beta(donelan_banner_beta(omega / peak_omega), theta)
}

/// Horvath's swell exponent `s_ξ = 16 tanh(ω_p/ω) ξ²`.
pub fn swell_exponent(omega: f64, peak_omega: f64, swell: f64) -> f64 {
    if omega.is_nan() || omega <= 0.0 {
        return 16.0 * swell * swell;
    }
    16.0 * (peak_omega / omega).min(TANH_SATURATION).tanh() * swell * swell
}

/// The full spreading D(ω, θ) of the crate: Donelan–Banner widened by swell and blended with the
/// uniform spread (see the module docs), 1/rad. θ is relative to the wind direction.
pub fn spreading(omega: f64, theta: f64, peak_omega: f64, p: &SpreadingParams) -> f64 {
    let beta = donelan_banner_beta(omega / peak_omega);
    let s_swell = swell_exponent(omega, peak_omega, p.swell);
    let beta = (beta * beta + PI * PI * s_swell / 24.0).sqrt();
    let b = p.spread_blend.clamp(0.0, 1.0);
    (1.0 - b) / TAU + b * donelan_banner_with_beta(beta, theta)
}

/// θ wrapped to [-π, π].
pub fn wrap_angle(theta: f64) -> f64 {
    if (-PI..=PI).contains(&theta) {
        theta
    } else {
        (theta + PI).rem_euclid(TAU) - PI
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫_{-π}^{π} f dθ, composite Simpson.
    fn integrate_circle(f: impl Fn(f64) -> f64) -> f64 {
        let n = 4000;
        let h = TAU / n as f64;
        let mut sum = f(-PI) + f(PI);
        for i in 1..n {
            sum += if i % 2 == 1 { 4.0 } else { 2.0 } * f(-PI + h * i as f64);
        }
        sum * h / 3.0
    }

    #[test]
    fn donelan_banner_integrates_to_one() {
        for ratio in [0.0, 1e-8, 0.1, 0.5, 0.95, 1.0, 1.3, 1.6, 3.0, 30.0, 1e4] {
            let integral = integrate_circle(|t| donelan_banner(ratio, 1.0, t));
            assert!(
                (integral - 1.0).abs() < 1e-10,
                "ω/ω_p = {ratio}: {integral}"
            );
        }
    }

    #[test]
    fn swell_and_blend_stay_normalised() {
        for swell in [0.0, 0.3, 1.0, 3.0] {
            for spread_blend in [0.0, 0.5, 1.0] {
                let p = SpreadingParams {
                    swell,
                    spread_blend,
                };
                for omega in [0.2, 0.9, 2.0, 10.0] {
                    let integral = integrate_circle(|t| spreading(omega, t, 0.9, &p));
                    assert!(
                        (integral - 1.0).abs() < 1e-9,
                        "ξ {swell}, b {spread_blend}, ω {omega}: {integral}"
                    );
                }
            }
        }
    }

    #[test]
    fn swell_narrows_long_waves_most() {
        let wind = SpreadingParams {
            swell: 0.0,
            spread_blend: 1.0,
        };
        let swell = SpreadingParams { swell: 1.0, ..wind };
        // More energy straight downwind, for long waves more than for short ones.
        let gain =
            |omega: f64| spreading(omega, 0.0, 1.0, &swell) / spreading(omega, 0.0, 1.0, &wind);
        assert!(gain(0.5) > gain(3.0) && gain(3.0) > 1.0);
    }

    #[test]
    fn zero_blend_is_uniform_and_beta_limit_is_continuous() {
        let p = SpreadingParams {
            swell: 0.5,
            spread_blend: 0.0,
        };
        assert!((spreading(1.3, 2.0, 1.0, &p) - 1.0 / TAU).abs() < 1e-15);
        let near = donelan_banner_with_beta(1.0001 * MIN_BETA, 1.0);
        assert!((near - 1.0 / TAU).abs() < 1e-9);
    }

    #[test]
    fn peaks_downwind_and_wraps() {
        let d0 = donelan_banner(1.0, 1.0, 0.0);
        assert!(d0 > donelan_banner(1.0, 1.0, 0.5));
        assert!(
            (donelan_banner(1.0, 1.0, 0.3) - donelan_banner(1.0, 1.0, 0.3 + TAU)).abs() < 1e-14
        );
        assert!((wrap_angle(3.0 * PI + 0.1) - (-PI + 0.1)).abs() < 1e-12);
    }
}
