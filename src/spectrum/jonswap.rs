//! JONSWAP frequency spectrum with the fetch clamp, and Kitaigorodskii's depth attenuation (TMA)
//! (design §1.2.3.2–1.2.3.3; Hasselmann et al. 1973, Bouws et al. 1985, Horvath 2015).
//!
//! Takes an angular frequency ω (rad/s) and produces the one-sided variance density S(ω)
//! (m²·s), with `∫ S dω = m0`, the variance of the surface height.
//!
//! Corrections to the design document:
//! - α and ω_p come from the dimensionless fetch χ = gF/U₁₀², and the fit never saturates: at
//!   U₁₀ = 10 m/s, F = 1000 km it would give a sea far above the fully developed one. χ is
//!   clamped to [`FULLY_DEVELOPED_FETCH`], where ω_p reaches the Pierson–Moskowitz peak
//!   0.855 g/U₁₀ (design-notes §1), and from below to [`MIN_DIMENSIONLESS_FETCH`].
//! - Kitaigorodskii's Φ rises to 1 at ω_h = 2 and stays there; the design's piecewise formula
//!   falls again above ω_h = 2.

/// ω_p U₁₀ / g of a fully developed (Pierson–Moskowitz) sea.
pub const PIERSON_MOSKOWITZ_PEAK: f64 = 0.855;
/// The dimensionless fetch χ = gF/U₁₀² at which JONSWAP's ω_p = 22 (g/U₁₀) χ^(-1/3) reaches the
/// Pierson–Moskowitz peak: (22 / 0.855)³ ≈ 1.70·10⁴. Longer fetches give the same sea.
pub const FULLY_DEVELOPED_FETCH: f64 = (22.0 / PIERSON_MOSKOWITZ_PEAK)
    * (22.0 / PIERSON_MOSKOWITZ_PEAK)
    * (22.0 / PIERSON_MOSKOWITZ_PEAK);
/// Lower clamp of χ: below it the fit's α grows without bound (χ = 1 is a 10 m fetch in a
/// 10 m/s wind).
pub const MIN_DIMENSIONLESS_FETCH: f64 = 1.0;
/// JONSWAP shape factor β of `exp(-β (ω_p/ω)⁴)`.
pub const JONSWAP_BETA: f64 = 1.25;

/// Parameters of one JONSWAP spectrum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JonswapParams {
    /// Phillips constant α, dimensionless.
    pub alpha: f64,
    /// Peak angular frequency ω_p, rad/s; `f64::INFINITY` for no wind (a flat wind sea).
    pub peak_omega: f64,
    /// Peak enhancement γ ≥ 1 (3.3 for the mean JONSWAP sea; 1 gives Pierson–Moskowitz's shape).
    pub gamma: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity: f64,
}

impl JonswapParams {
    /// α and ω_p from the wind speed U₁₀ (m/s, ≥ 0), the fetch F (m, > 0) and gravity, with the
    /// dimensionless fetch clamped to [[`MIN_DIMENSIONLESS_FETCH`], [`FULLY_DEVELOPED_FETCH`]].
    pub fn from_wind(wind_speed: f64, fetch: f64, gravity: f64, gamma: f64) -> Self {
        let chi = dimensionless_fetch(wind_speed, fetch, gravity);
        let alpha = 0.076 * chi.powf(-0.22);
        let peak_omega = if wind_speed > 0.0 {
            22.0 * (gravity / wind_speed) * chi.powf(-1.0 / 3.0)
        } else {
            f64::INFINITY
        };
        Self {
            alpha,
            peak_omega,
            gamma,
            gravity,
        }
    }
}

/// χ = gF/U₁₀², clamped to [[`MIN_DIMENSIONLESS_FETCH`], [`FULLY_DEVELOPED_FETCH`]]; a calm
/// (U₁₀ = 0) is fully developed.
pub fn dimensionless_fetch(wind_speed: f64, fetch: f64, gravity: f64) -> f64 {
    let chi = if wind_speed > 0.0 {
        gravity * fetch / (wind_speed * wind_speed)
    } else {
        FULLY_DEVELOPED_FETCH
    };
    if chi.is_nan() {
        return FULLY_DEVELOPED_FETCH;
    }
    chi.clamp(MIN_DIMENSIONLESS_FETCH, FULLY_DEVELOPED_FETCH)
}

/// The JONSWAP variance density S(ω), m²·s:
/// `α g² ω⁻⁵ exp(-β (ω_p/ω)⁴) γ^r`, `r = exp(-(ω - ω_p)² / (2 σ² ω_p²))`, σ = 0.07 below the
/// peak and 0.09 above. Zero for ω ≤ 0 and for a windless sea.
pub fn jonswap(omega: f64, p: &JonswapParams) -> f64 {
    if omega.is_nan() || omega <= 0.0 || !p.peak_omega.is_finite() {
        return 0.0;
    }
    let ratio = p.peak_omega / omega;
    let ratio2 = ratio * ratio;
    let cutoff = (-JONSWAP_BETA * ratio2 * ratio2).exp();
    if cutoff == 0.0 {
        return 0.0;
    }
    let sigma = if omega <= p.peak_omega { 0.07 } else { 0.09 };
    let d = (omega - p.peak_omega) / (sigma * p.peak_omega);
    let r = (-0.5 * d * d).exp();
    let omega2 = omega * omega;
    p.alpha * p.gravity * p.gravity / (omega2 * omega2 * omega) * cutoff * p.gamma.powf(r)
}

/// Kitaigorodskii's depth attenuation Φ(ω, h) of the TMA spectrum, in [0, 1]:
/// with ω_h = ω √(h/g), ½ω_h² up to ω_h = 1, 1 − ½(2 − ω_h)² up to ω_h = 2, then 1. Deep
/// water (h = ∞) gives 1.
pub fn tma_attenuation(omega: f64, depth: f64, gravity: f64) -> f64 {
    if depth == f64::INFINITY {
        return 1.0;
    }
    let omega_h = omega.max(0.0) * (depth.max(0.0) / gravity).sqrt();
    if omega_h <= 1.0 {
        0.5 * omega_h * omega_h
    } else if omega_h < 2.0 {
        1.0 - 0.5 * (2.0 - omega_h) * (2.0 - omega_h)
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::integrate_log;

    #[test]
    fn gamma_one_integrates_to_alpha_g2_over_5_wp4() {
        let p = JonswapParams {
            alpha: 0.0081,
            peak_omega: 0.8,
            gamma: 1.0,
            gravity: 9.81,
        };
        let m0 = integrate_log(|w| jonswap(w, &p), 0.05, 200.0, 20_000);
        let exact = p.alpha * p.gravity * p.gravity / (5.0 * p.peak_omega.powi(4));
        assert!((m0 - exact).abs() / exact < 1e-6, "{m0} vs {exact}");
    }

    #[test]
    fn peak_enhancement_multiplies_the_peak_by_gamma() {
        let base = JonswapParams::from_wind(10.0, 100_000.0, 9.81, 1.0);
        let peaked = JonswapParams { gamma: 3.3, ..base };
        let w = base.peak_omega;
        assert!((jonswap(w, &peaked) / jonswap(w, &base) - 3.3).abs() < 1e-12);
    }

    #[test]
    fn fetch_clamp_gives_the_pierson_moskowitz_peak() {
        for fetch in [1e6, 1e9] {
            let p = JonswapParams::from_wind(10.0, fetch, 9.81, 3.3);
            let pm = PIERSON_MOSKOWITZ_PEAK * 9.81 / 10.0;
            assert!((p.peak_omega - pm).abs() < 1e-12, "{}", p.peak_omega);
        }
        // Below the clamp, a longer fetch lowers the peak frequency and alpha.
        let short = JonswapParams::from_wind(10.0, 10_000.0, 9.81, 3.3);
        let long = JonswapParams::from_wind(10.0, 100_000.0, 9.81, 3.3);
        assert!(long.peak_omega < short.peak_omega && long.alpha < short.alpha);
    }

    #[test]
    fn calm_and_degenerate_inputs_are_finite() {
        for (u, f) in [
            (0.0, 1e5),
            (1e-9, 1e5),
            (10.0, 0.0),
            (10.0, 1e-9),
            (80.0, 1e9),
        ] {
            let p = JonswapParams::from_wind(u, f, 9.81, 3.3);
            assert!(
                p.alpha.is_finite() && !p.peak_omega.is_nan(),
                "{u}, {f}: {p:?}"
            );
            for w in [0.0, 1e-3, 0.5, 3.0, 100.0, 1e4] {
                let s = jonswap(w, &p);
                assert!(s.is_finite() && s >= 0.0, "U {u}, F {f}, ω {w}: {s}");
            }
        }
        let calm = JonswapParams::from_wind(0.0, 1e5, 9.81, 3.3);
        assert_eq!(jonswap(1.0, &calm), 0.0);
    }

    #[test]
    fn tma_rises_to_one_and_stays() {
        let g: f64 = 9.81;
        let depth: f64 = 10.0;
        let at = |omega_h: f64| tma_attenuation(omega_h / (depth / g).sqrt(), depth, g);
        assert!((at(0.5) - 0.125).abs() < 1e-12);
        assert!((at(1.0) - 0.5).abs() < 1e-12);
        assert!((at(1.5) - 0.875).abs() < 1e-12);
        for omega_h in [2.0, 2.5, 3.0, 10.0] {
            assert_eq!(at(omega_h), 1.0, "ω_h = {omega_h}");
        }
        // Continuous and monotonic.
        let mut last = 0.0;
        for i in 0..=400 {
            let v = at(i as f64 * 0.01);
            assert!(v >= last && v - last < 0.02);
            last = v;
        }
        assert_eq!(tma_attenuation(1.0, f64::INFINITY, g), 1.0);
    }
}
