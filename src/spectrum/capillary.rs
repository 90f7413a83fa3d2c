//! Short gravity and capillary waves: the short-wave curvature spectrum of Elfouhaily et al.
//! (1997, *A unified directional spectrum for long and short wind-driven waves*, JGR 102), and
//! the fade of the JONSWAP tail that hands the short waves over to it.
//!
//! Takes a wavenumber k (rad/m), its phase speed c = ω/k, the peak's k_p and c_p and the wind's
//! friction velocity u*, and produces the curvature spectrum B_h(k) = k³ S_h(k)
//! ([`short_wave_curvature`]) and its directional spreading ([`short_wave_spreading`]).
//!
//! - `B_h = ½ α_m (c_m/c) exp(−1.25 (4k_p/k)²) exp(−¼ (k/k_m − 1)²)`, k_m = 370 rad/m, c_m =
//!   0.23 m/s, α_m = 0.01 (1 + ln(u*/c_m)) for u* ≤ c_m, 0.01 (1 + 3 ln(u*/c_m)) above, at
//!   least 0. Departure from the paper: its long-wave factor L_PM J_p is evaluated at 4 k_p and
//!   without J_p, so the short waves add at most 0.8 % to m₀ instead of 6.5 % (the energy is
//!   the fetch law's, [`crate::spectrum::jonswap`]).
//! - u* = √C_D U₁₀ with Wu's (1982) drag coefficient C_D = (0.8 + 0.065 U₁₀)·10⁻³, capped at
//!   2.5·10⁻³ (Powell et al. 2003).
//! - The spreading is Elfouhaily's: `[1 + b Δ(k) cos 2θ]/2π`, Δ = tanh(ln2/4 + 4 (c/c_p)^2.5
//!   \+ 0.13 (u*/c_m)(c_m/c)^2.5), b the spread blend. It gives an upwind/crosswind slope ratio
//!   near Cox & Munk's 1.4 (Donelan–Banner's limit gives 1.06).
//! - The JONSWAP saturation tail (B = α/2 for ever) is faded by `exp(−(k/κk_p)²)`, κ =
//!   max(20, exp(2M/α)), M = 0.020: the tail may add slope variance M ≈ (α/2) ln κ, as
//!   Elfouhaily's long-wave curvature does fully developed (κ = 134 then).
//!
//! Together (tested in [`crate::spectrum`]): the total mean-square slope up to 1 mm waves is
//! within 15 % of Cox & Munk's (1954) clean sea, 0.003 + 5.12·10⁻³ U₁₀, for U₁₀ from 3 to
//! 14 m/s.

use std::f64::consts::{LN_2, TAU};

use super::positive;

/// k_m of Elfouhaily's short-wave spectrum: the gravity–capillary minimum of the phase speed,
/// rad/m.
pub const CAPILLARY_WAVENUMBER: f64 = 370.0;
/// c_m, the phase speed at k_m, m/s.
pub const CAPILLARY_PHASE_SPEED: f64 = 0.23;
/// B_h starts at this many peak wavenumbers: its Pierson–Moskowitz factor is
/// `exp(−1.25 (SHORT_WAVE_ONSET k_p/k)²)`.
pub const SHORT_WAVE_ONSET: f64 = 4.0;
/// M, the slope variance the JONSWAP tail may contribute beyond the peak.
pub const TAIL_SLOPE_VARIANCE: f64 = 0.020;
/// Least κ of the tail's fade: the tail is kept to at least 20 k_p.
pub const MIN_TAIL_FADE: f64 = 20.0;
/// Largest drag coefficient (saturation above about 26 m/s, Powell et al. 2003).
pub const MAX_DRAG_COEFFICIENT: f64 = 2.5e-3;

/// Parameters of the short-wave spectrum of one sea.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShortWaveParams {
    /// α_m, dimensionless, ≥ 0.
    pub alpha: f64,
    /// The wind's friction velocity u*, m/s.
    pub friction_velocity: f64,
}

impl ShortWaveParams {
    /// The short waves of wind speed U₁₀ (m/s).
    pub fn from_wind(wind_speed: f64) -> Self {
        let friction_velocity = friction_velocity(wind_speed);
        Self {
            alpha: capillary_alpha(friction_velocity),
            friction_velocity,
        }
    }
}

/// Wu's drag coefficient C_D(U₁₀), capped at [`MAX_DRAG_COEFFICIENT`].
pub fn drag_coefficient(wind_speed: f64) -> f64 {
    ((0.8 + 0.065 * wind_speed.max(0.0)) * 1e-3).min(MAX_DRAG_COEFFICIENT)
}

/// The friction velocity u* = √C_D U₁₀, m/s.
pub fn friction_velocity(wind_speed: f64) -> f64 {
    drag_coefficient(wind_speed).sqrt() * wind_speed.max(0.0)
}

/// Elfouhaily's α_m(u*), clamped at 0 (negative below u* = c_m/e).
pub fn capillary_alpha(friction_velocity: f64) -> f64 {
    if !positive(friction_velocity) {
        return 0.0;
    }
    let log = (friction_velocity / CAPILLARY_PHASE_SPEED).ln();
    let alpha = if friction_velocity <= CAPILLARY_PHASE_SPEED {
        0.01 * (1.0 + log)
    } else {
        0.01 * (1.0 + 3.0 * log)
    };
    alpha.max(0.0)
}

/// κ of the JONSWAP tail's fade for a Phillips constant α: max(20, exp(2M/α)).
pub fn tail_fade(alpha: f64) -> f64 {
    if !positive(alpha) {
        return MIN_TAIL_FADE;
    }
    (2.0 * TAIL_SLOPE_VARIANCE / alpha)
        .min(700.0)
        .exp()
        .max(MIN_TAIL_FADE)
}

/// The tail's fade `exp(−(k/κk_p)²)`.
pub fn tail_fade_factor(k: f64, tail_wavenumber: f64) -> f64 {
    if !positive(tail_wavenumber) || !tail_wavenumber.is_finite() {
        return 0.0;
    }
    let x = k / tail_wavenumber;
    (-x * x).exp()
}

/// Elfouhaily's short-wave curvature B_h(k) (dimensionless) at wavenumber k with phase speed
/// `phase_speed` = ω/k, for a sea peaking at `peak_wavenumber`.
pub fn short_wave_curvature(
    k: f64,
    phase_speed: f64,
    peak_wavenumber: f64,
    p: &ShortWaveParams,
) -> f64 {
    if !positive(k) || !positive(phase_speed) || !peak_wavenumber.is_finite() || p.alpha == 0.0 {
        return 0.0;
    }
    let onset = SHORT_WAVE_ONSET * peak_wavenumber / k;
    let capillary = k / CAPILLARY_WAVENUMBER - 1.0;
    0.5 * p.alpha
        * (CAPILLARY_PHASE_SPEED / phase_speed)
        * (-1.25 * onset * onset).exp()
        * (-0.25 * capillary * capillary).exp()
}

/// Elfouhaily's spreading `[1 + b Δ cos 2θ]/2π` (1/rad) of a short wave of phase speed
/// `phase_speed`, θ from the wind; `peak_phase_speed` is c_p, `blend` the spread blend b in
/// [0, 1]. Normalised: `∫ D dθ = 1` over the circle.
pub fn short_wave_spreading(
    theta: f64,
    phase_speed: f64,
    peak_phase_speed: f64,
    friction_velocity: f64,
    blend: f64,
) -> f64 {
    let delta = short_wave_anisotropy(phase_speed, peak_phase_speed, friction_velocity);
    (1.0 + blend.clamp(0.0, 1.0) * delta * (2.0 * theta).cos()) / TAU
}

/// Elfouhaily's Δ(k) in [0, 1): how much more slope the short waves have upwind than across.
pub fn short_wave_anisotropy(
    phase_speed: f64,
    peak_phase_speed: f64,
    friction_velocity: f64,
) -> f64 {
    if !positive(phase_speed) || !positive(peak_phase_speed) {
        return 0.0;
    }
    let long = (phase_speed / peak_phase_speed).powf(2.5).min(1e3);
    let short = (friction_velocity / CAPILLARY_PHASE_SPEED)
        * (CAPILLARY_PHASE_SPEED / phase_speed).powf(2.5).min(1e3);
    (LN_2 / 4.0 + 4.0 * long + 0.13 * short).tanh()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn friction_velocity_and_alpha_grow_with_the_wind() {
        // 10 m/s: C_D = 1.45·10⁻³, u* = 0.38 m/s.
        assert!((drag_coefficient(10.0) - 1.45e-3).abs() < 1e-12);
        assert!((friction_velocity(10.0) - 0.3808).abs() < 1e-3);
        assert_eq!(drag_coefficient(60.0), MAX_DRAG_COEFFICIENT);
        let mut last = 0.0;
        for wind in [0.0, 2.0, 3.0, 5.0, 10.0, 20.0, 60.0] {
            let a = capillary_alpha(friction_velocity(wind));
            assert!(a >= last && a.is_finite(), "U {wind}: α_m {a}");
            last = a;
        }
        assert_eq!(capillary_alpha(friction_velocity(1.0)), 0.0);
    }

    #[test]
    fn the_curvature_peaks_near_the_capillary_wavenumber() {
        let p = ShortWaveParams::from_wind(10.0);
        let kp = 0.05;
        let c = |k: f64| (9.81 / k + 7.4e-5 * k).sqrt();
        let at = |k: f64| short_wave_curvature(k, c(k), kp, &p);
        assert!(at(370.0) > at(100.0) && at(370.0) > at(1500.0));
        // Nothing near the peak of the sea.
        assert!(at(kp) < 1e-12 && at(2.0 * kp) < 0.01 * at(370.0));
        assert_eq!(short_wave_curvature(1.0, 1.0, f64::INFINITY, &p), 0.0);
    }

    #[test]
    fn the_spreading_integrates_to_one_and_favours_the_wind_axis() {
        let n = 2000;
        let h = 2.0 * PI / f64::from(n);
        for c in [0.23, 1.0, 5.0] {
            let sum: f64 = (0..n)
                .map(|i| short_wave_spreading(-PI + h * (f64::from(i) + 0.5), c, 10.0, 0.4, 1.0))
                .sum::<f64>()
                * h;
            assert!((sum - 1.0).abs() < 1e-12, "{sum}");
            let along = short_wave_spreading(0.0, c, 10.0, 0.4, 1.0);
            let across = short_wave_spreading(PI / 2.0, c, 10.0, 0.4, 1.0);
            assert!(along > across);
        }
        assert!((short_wave_spreading(0.3, 1.0, 10.0, 0.4, 0.0) - 1.0 / TAU).abs() < 1e-15);
    }

    #[test]
    fn the_tail_fade_keeps_twenty_peak_wavenumbers_at_least() {
        assert_eq!(tail_fade(0.1), MIN_TAIL_FADE);
        assert!((tail_fade(0.0081) - (2.0 * 0.02 / 0.0081f64).exp()).abs() < 1e-9);
        assert_eq!(tail_fade(0.0), MIN_TAIL_FADE);
        assert!(tail_fade(1e-9).is_finite());
        assert_eq!(tail_fade_factor(1.0, 0.0), 0.0);
        assert!((tail_fade_factor(2.0, 2.0) - (-1.0f64).exp()).abs() < 1e-15);
    }
}
