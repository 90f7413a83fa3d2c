//! JONSWAP frequency spectrum with an energy-consistent fetch law, and Kitaigorodskii's depth
//! attenuation (TMA) (docs/physics.md, *Spectrum (JONSWAP, TMA)*; Hasselmann et al. 1973,
//! Bouws et al. 1985, Horvath 2015).
//!
//! Takes an angular frequency ω (rad/s) and produces the one-sided variance density S(ω)
//! (m²·s), with `∫ S dω = m0`, the variance of the surface height.
//!
//! ## The fetch law
//!
//! With the dimensionless fetch χ = gF/U₁₀², energy ε = m₀g²/U⁴ and peak ν = ω_p U/g:
//!
//! - the energy follows Kahma & Calkoen (1992), ε_KC = 5.2·10⁻⁷ χ^0.9, capped smoothly at the
//!   fully developed sea of Pierson & Moskowitz (1964), ε_PM = (0.21·1.026²/4)² (H_s =
//!   0.21 U₁₉.₅²/g with U₁₉.₅ = 1.026 U₁₀): `ε = ε_PM x / (1 + x⁴)^¼`, x = ε_KC/ε_PM
//!   ([`fetch_energy`]);
//! - the peak follows Kahma & Calkoen, ν_KC = 13.7 χ^−0.27 (ω_p, so 2π · 2.18 for f_p), with the
//!   Pierson–Moskowitz floor ν_PM = 0.855: `ν = (ν_KC⁸ + ν_PM⁸)^⅛` ([`fetch_peak`]);
//! - the default peak enhancement follows the inverse wave age Ω = ν (Donelan et al. 1985,
//!   γ = 1.7 + 6 log₁₀ Ω, shifted so that γ = 1 at full development), `γ = 1 + 6 log₁₀(ν/ν_PM)`
//!   in [1, 5.6] ([`default_peak_enhancement`]); a user's γ replaces it;
//! - α is whatever makes the spectrum's m₀ the law's ε for that γ and the tail fade of
//!   [`crate::spectrum::capillary`]: `α = 5 ε ν⁴ / G(γ, κ)` with the shape integral G
//!   ([`shape_integral`]), so the energy is the law's for any γ.
//!
//! Against the laws (tested below): within 2.5 % of Kahma–Calkoen's H_s for χ from 10² to 10⁴,
//! within 0.1 % of Pierson–Moskowitz fully developed for U₁₀ from 3 to 30 m/s; the energy
//! reaches 99 % of Pierson–Moskowitz by χ ≈ 4·10⁴. Hasselmann's α(χ), ω_p(χ) with a fixed
//! γ = 3.3 are not energy-consistent (27 % above Pierson–Moskowitz fully developed at 7 m/s)
//! and never saturate, so they are not used.
//!
//! Kitaigorodskii's Φ rises to 1 at ω_h = 2 and stays there: the quadratic branch
//! 1 − ½(2 − ω_h)² is used only up to its maximum.

use super::integrate_log;

/// ω_p U₁₀ / g of a fully developed (Pierson–Moskowitz) sea.
pub const PIERSON_MOSKOWITZ_PEAK: f64 = 0.855;
/// m₀ g²/U₁₀⁴ of a fully developed sea: H_s = 0.21 U₁₉.₅²/g with U₁₉.₅ = 1.026 U₁₀.
pub const PIERSON_MOSKOWITZ_ENERGY: f64 =
    (0.21 * 1.026 * 1.026 / 4.0) * (0.21 * 1.026 * 1.026 / 4.0);
/// Kahma & Calkoen (1992): ε = a χ^b, (a, b).
pub const KAHMA_CALKOEN_ENERGY: (f64, f64) = (5.2e-7, 0.9);
/// Kahma & Calkoen (1992): ω_p U/g = a χ^b, (a, b).
pub const KAHMA_CALKOEN_PEAK: (f64, f64) = (13.7, -0.27);
/// Exponent of the smooth energy cap.
pub const ENERGY_CAP_EXPONENT: f64 = 4.0;
/// Exponent of the smooth peak-frequency floor.
pub const PEAK_CAP_EXPONENT: f64 = 8.0;
/// Lower clamp of χ (a 10 m fetch in a 10 m/s wind).
pub const MIN_DIMENSIONLESS_FETCH: f64 = 1.0;
/// Upper clamp of χ, a numerical guard only: both caps have saturated long before.
pub const MAX_DIMENSIONLESS_FETCH: f64 = 1e8;
/// Largest default γ: Donelan et al. fitted their law up to U/c_p = 5.
pub const MAX_DEFAULT_PEAK_ENHANCEMENT: f64 = 5.6;
/// JONSWAP shape factor β of `exp(-β (ω_p/ω)⁴)`.
pub const JONSWAP_BETA: f64 = 1.25;

/// Parameters of one JONSWAP spectrum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JonswapParams {
    /// Phillips constant α, dimensionless.
    pub alpha: f64,
    /// Peak angular frequency ω_p, rad/s; `f64::INFINITY` for no wind (a flat wind sea).
    pub peak_omega: f64,
    /// Peak enhancement γ ≥ 1 (1 gives Pierson–Moskowitz's shape).
    pub gamma: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity: f64,
    /// κ of the gravity tail's fade `exp(−(k/κk_p)²)` ([`crate::spectrum::capillary`]); the
    /// fade's loss of m₀ is already in α.
    pub tail_fade: f64,
}

impl JonswapParams {
    /// The sea of wind speed U₁₀ (m/s, ≥ 0) over fetch F (m, > 0) under gravity g, with the
    /// peak enhancement γ of the fetch law, or `gamma` when given (clamped to ≥ 1): energy and
    /// peak from the fetch law of the module docs, α from the energy.
    pub fn from_wind(wind_speed: f64, fetch: f64, gravity: f64, gamma: Option<f64>) -> Self {
        let chi = dimensionless_fetch(wind_speed, fetch, gravity);
        let nu = fetch_peak(chi);
        let gamma = gamma
            .filter(|g| g.is_finite())
            .map_or_else(|| default_peak_enhancement(nu), |g| g.max(1.0));
        let energy = fetch_energy(chi);
        // κ from the α of the unfaded shape, then α so that the faded shape has the energy.
        let tail_fade = super::capillary::tail_fade(
            5.0 * energy * nu.powi(4) / shape_integral(gamma, f64::INFINITY),
        );
        let alpha = 5.0 * energy * nu.powi(4) / shape_integral(gamma, tail_fade);
        let peak_omega = if wind_speed > 0.0 {
            nu * gravity / wind_speed
        } else {
            f64::INFINITY
        };
        Self {
            alpha,
            peak_omega,
            gamma,
            gravity,
            tail_fade,
        }
    }

    /// The variance m₀ this spectrum's gravity part holds in deep water, m².
    pub fn variance(&self) -> f64 {
        if !self.peak_omega.is_finite() {
            return 0.0;
        }
        self.alpha * self.gravity * self.gravity / (5.0 * self.peak_omega.powi(4))
            * shape_integral(self.gamma, self.tail_fade)
    }
}

/// χ = gF/U₁₀², clamped to [[`MIN_DIMENSIONLESS_FETCH`], [`MAX_DIMENSIONLESS_FETCH`]]; a calm
/// (U₁₀ = 0) is fully developed.
pub fn dimensionless_fetch(wind_speed: f64, fetch: f64, gravity: f64) -> f64 {
    let chi = if wind_speed > 0.0 {
        gravity * fetch / (wind_speed * wind_speed)
    } else {
        MAX_DIMENSIONLESS_FETCH
    };
    if chi.is_nan() {
        return MAX_DIMENSIONLESS_FETCH;
    }
    chi.clamp(MIN_DIMENSIONLESS_FETCH, MAX_DIMENSIONLESS_FETCH)
}

/// Kahma & Calkoen's dimensionless energy ε = m₀g²/U⁴ at dimensionless fetch χ (no cap).
pub fn kahma_calkoen_energy(chi: f64) -> f64 {
    KAHMA_CALKOEN_ENERGY.0 * chi.powf(KAHMA_CALKOEN_ENERGY.1)
}

/// Kahma & Calkoen's dimensionless peak ω_p U/g at dimensionless fetch χ (no floor).
pub fn kahma_calkoen_peak(chi: f64) -> f64 {
    KAHMA_CALKOEN_PEAK.0 * chi.powf(KAHMA_CALKOEN_PEAK.1)
}

/// The fetch law's energy ε: Kahma–Calkoen with a smooth cap at Pierson–Moskowitz.
pub fn fetch_energy(chi: f64) -> f64 {
    let x = kahma_calkoen_energy(chi) / PIERSON_MOSKOWITZ_ENERGY;
    PIERSON_MOSKOWITZ_ENERGY * x
        / (1.0 + x.powf(ENERGY_CAP_EXPONENT)).powf(1.0 / ENERGY_CAP_EXPONENT)
}

/// The fetch law's peak ν = ω_p U/g: Kahma–Calkoen with a smooth floor at Pierson–Moskowitz.
pub fn fetch_peak(chi: f64) -> f64 {
    let q = PEAK_CAP_EXPONENT;
    (kahma_calkoen_peak(chi).powf(q) + PIERSON_MOSKOWITZ_PEAK.powf(q)).powf(1.0 / q)
}

/// The default peak enhancement of a sea of inverse wave age ν (Donelan et al. 1985, shifted to
/// 1 at full development), in [1, [`MAX_DEFAULT_PEAK_ENHANCEMENT`]].
pub fn default_peak_enhancement(nu: f64) -> f64 {
    (1.0 + 6.0 * (nu.max(PIERSON_MOSKOWITZ_PEAK) / PIERSON_MOSKOWITZ_PEAK).log10())
        .clamp(1.0, MAX_DEFAULT_PEAK_ENHANCEMENT)
}

/// Significant wave height of a fully developed sea, m: 0.21 (1.026 U₁₀)²/g.
pub fn pierson_moskowitz_wave_height(wind_speed: f64, gravity: f64) -> f64 {
    4.0 * (PIERSON_MOSKOWITZ_ENERGY).sqrt() * wind_speed * wind_speed / gravity
}

/// Significant wave height of Kahma & Calkoen's fetch-limited sea (uncapped), m.
pub fn kahma_calkoen_wave_height(wind_speed: f64, fetch: f64, gravity: f64) -> f64 {
    let chi = dimensionless_fetch(wind_speed, fetch, gravity);
    4.0 * kahma_calkoen_energy(chi).sqrt() * wind_speed * wind_speed / gravity
}

/// The JONSWAP shape integral `G(γ, κ) = 5 ∫₀^∞ x⁻⁵ e^{−β x⁻⁴} γ^{r(x)} e^{−x⁴/κ²} dx` in
/// x = ω/ω_p, so that m₀ = α g² ω_p⁻⁴ G / 5 (G(1, ∞) = 1 exactly). The fade e^{−x⁴/κ²} is
/// the gravity tail's `exp(−(k/κk_p)²)` in deep water (k/k_p = x²). By Simpson's rule on a log
/// grid from x = 0.3 (below, the integrand is under 10⁻¹⁰⁰) to where the fade or x⁻⁵ vanish;
/// relative error below 10⁻⁷.
pub fn shape_integral(gamma: f64, tail_fade: f64) -> f64 {
    let gamma = if gamma.is_finite() {
        gamma.max(1.0)
    } else {
        1.0
    };
    let inverse_kappa2 = if tail_fade.is_finite() && tail_fade > 0.0 {
        1.0 / (tail_fade * tail_fade)
    } else {
        0.0
    };
    let f = |x: f64| {
        let x2 = x * x;
        let x4 = x2 * x2;
        let sigma = if x <= 1.0 { 0.07 } else { 0.09 };
        let d = (x - 1.0) / sigma;
        let r = (-0.5 * d * d).exp();
        5.0 / (x4 * x) * (-JONSWAP_BETA / x4).exp() * gamma.powf(r) * (-x4 * inverse_kappa2).exp()
    };
    // Beyond x = 10⁴ the tail's share is under 5·10⁻¹⁷ (∫ 5x⁻⁵ = x⁻⁴ · 5/4).
    let top = if inverse_kappa2 > 0.0 {
        (40.0 / inverse_kappa2).powf(0.25).min(1e4)
    } else {
        1e4
    };
    // The peak (x = 1, width 0.07) needs fine steps; the tail is smooth on the log grid.
    integrate_log(f, 0.3, 1.5, 1200) + integrate_log(f, 1.5, top.max(1.6), 2000)
}

/// The JONSWAP variance density S(ω), m²·s:
/// `α g² ω⁻⁵ exp(-β (ω_p/ω)⁴) γ^r`, `r = exp(-(ω - ω_p)² / (2 σ² ω_p²))`, σ = 0.07 below the
/// peak and 0.09 above. Zero for ω ≤ 0 and for a windless sea. (The gravity tail's fade is in
/// k and applied by [`crate::spectrum::directional_spectrum`].)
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

/// `∫₀^∞ S(ω) dω` of a JONSWAP spectrum numerically (for tests), m².
pub fn integrated_variance(p: &JonswapParams) -> f64 {
    if !p.peak_omega.is_finite() {
        return 0.0;
    }
    integrate_log(
        |w| jonswap(w, p),
        0.3 * p.peak_omega,
        1e4 * p.peak_omega,
        40_000,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 9.81;

    #[test]
    fn the_shape_integral_is_one_for_pierson_moskowitz_and_matches_brute_force() {
        assert!((shape_integral(1.0, f64::INFINITY) - 1.0).abs() < 1e-7);
        for gamma in [1.0, 2.0, 3.3, 7.0, 10.0] {
            let p = JonswapParams {
                alpha: 0.01,
                peak_omega: 0.8,
                gamma,
                gravity: G,
                tail_fade: f64::INFINITY,
            };
            let exact = integrated_variance(&p);
            let via_g = p.variance();
            assert!(
                (via_g - exact).abs() / exact < 1e-5,
                "γ {gamma}: {via_g} vs {exact}"
            );
        }
        // A fade removes energy, less the farther out it is.
        let near = shape_integral(1.0, 20.0);
        let far = shape_integral(1.0, 140.0);
        assert!(near < far && far < 1.0 && near > 0.97, "{near} {far}");
    }

    #[test]
    fn fetch_limited_seas_follow_kahma_calkoen_within_ten_percent() {
        for chi in [1e2, 2e2, 5e2, 1e3, 2e3, 5e3, 1e4] {
            for wind in [5.0, 10.0, 20.0] {
                let fetch = chi * wind * wind / G;
                let p = JonswapParams::from_wind(wind, fetch, G, None);
                let hs = 4.0 * p.variance().sqrt();
                let law = kahma_calkoen_wave_height(wind, fetch, G);
                assert!(
                    (hs / law - 1.0).abs() < 0.10,
                    "χ {chi}, U {wind}: H_s {hs:.3} m, Kahma–Calkoen {law:.3} m"
                );
                let nu = p.peak_omega * wind / G;
                assert!(
                    (nu / kahma_calkoen_peak(chi) - 1.0).abs() < 0.05,
                    "χ {chi}: ν {nu}"
                );
            }
        }
    }

    #[test]
    fn fully_developed_seas_follow_pierson_moskowitz_within_five_percent() {
        for wind in [3.0, 5.0, 7.0, 10.0, 15.0, 20.0, 26.0, 30.0] {
            // Any fetch beyond full development: the maximum the settings allow.
            let p = JonswapParams::from_wind(wind, 1e7, G, None);
            let hs = 4.0 * p.variance().sqrt();
            let law = pierson_moskowitz_wave_height(wind, G);
            assert!(
                (hs / law - 1.0).abs() < 0.05,
                "U {wind}: {hs:.3} vs PM {law:.3}"
            );
            assert!((p.peak_omega * wind / G / PIERSON_MOSKOWITZ_PEAK - 1.0).abs() < 0.01);
            assert!((p.gamma - 1.0).abs() < 0.05, "γ {}", p.gamma);
            // 2.25 m at 10 m/s.
            if wind == 10.0 {
                assert!((law - 2.25).abs() < 0.01, "{law}");
            }
        }
    }

    #[test]
    fn energy_is_the_law_s_for_any_peak_enhancement() {
        for gamma in [1.0, 2.0, 3.3, 6.0, 10.0] {
            let p = JonswapParams::from_wind(10.0, 50_000.0, G, Some(gamma));
            let default = JonswapParams::from_wind(10.0, 50_000.0, G, None);
            assert!(
                (p.variance() / default.variance() - 1.0).abs() < 1e-9,
                "γ {gamma}"
            );
            assert_eq!(p.gamma, gamma);
        }
        // The default γ falls from young seas to 1 at full development.
        let young = JonswapParams::from_wind(10.0, 1_000.0, G, None).gamma;
        let mature = JonswapParams::from_wind(10.0, 1e7, G, None).gamma;
        assert!(young > 3.0 && young <= MAX_DEFAULT_PEAK_ENHANCEMENT && mature < 1.05);
    }

    #[test]
    fn the_law_is_continuous_and_monotonic_in_fetch() {
        let mut last = (0.0, f64::INFINITY);
        for i in 0..=400 {
            let chi = 10f64.powf(f64::from(i) * 0.02);
            let (e, nu) = (fetch_energy(chi), fetch_peak(chi));
            assert!(e > last.0 && nu < last.1, "χ {chi}");
            assert!(e <= PIERSON_MOSKOWITZ_ENERGY && nu >= PIERSON_MOSKOWITZ_PEAK);
            last = (e, nu);
        }
        // 99 % of the Pierson–Moskowitz energy by χ = 4·10⁴.
        assert!(fetch_energy(4e4) > 0.99 * PIERSON_MOSKOWITZ_ENERGY);
    }

    #[test]
    fn peak_enhancement_multiplies_the_peak_by_gamma() {
        let base = JonswapParams::from_wind(10.0, 100_000.0, G, Some(1.0));
        let peaked = JonswapParams { gamma: 3.3, ..base };
        let w = base.peak_omega;
        assert!((jonswap(w, &peaked) / jonswap(w, &base) - 3.3).abs() < 1e-12);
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
            for gamma in [None, Some(1.0), Some(10.0), Some(f64::NAN)] {
                let p = JonswapParams::from_wind(u, f, G, gamma);
                assert!(
                    p.alpha.is_finite() && !p.peak_omega.is_nan() && p.gamma >= 1.0,
                    "{u}, {f}: {p:?}"
                );
                for w in [0.0, 1e-3, 0.5, 3.0, 100.0, 1e4] {
                    let s = jonswap(w, &p);
                    assert!(s.is_finite() && s >= 0.0, "U {u}, F {f}, ω {w}: {s}");
                }
            }
        }
        let calm = JonswapParams::from_wind(0.0, 1e5, G, None);
        assert_eq!(jonswap(1.0, &calm), 0.0);
        assert_eq!(calm.variance(), 0.0);
    }

    #[test]
    fn tma_rises_to_one_and_stays() {
        let depth: f64 = 10.0;
        let at = |omega_h: f64| tma_attenuation(omega_h / (depth / G).sqrt(), depth, G);
        assert!((at(0.5) - 0.125).abs() < 1e-12);
        assert!((at(1.0) - 0.5).abs() < 1e-12);
        assert!((at(1.5) - 0.875).abs() < 1e-12);
        for omega_h in [2.0, 2.5, 3.0, 10.0] {
            assert_eq!(at(omega_h), 1.0, "ω_h = {omega_h}");
        }
        // Continuous and monotonic.
        let mut last = 0.0;
        for i in 0..=400 {
            let v = at(f64::from(i) * 0.01);
            assert!(v >= last && v - last < 0.02);
            last = v;
        }
        assert_eq!(tma_attenuation(1.0, f64::INFINITY, G), 1.0);
    }
}
