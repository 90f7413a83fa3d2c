//! Finite-depth dispersion with capillary waves (docs/physics.md, *Dispersion*).
//!
//! ω(k) = √((g k + (σ/ρ) k³) · tanh(k h))
//!
//! Takes a wavenumber k (rad/m) and produces the angular frequency ω (rad/s) and the group
//! velocity dω/dk (m/s). The same relation feeds the initial spectrum, the Jacobian (dω/dk)/k of
//! the wavenumber spectrum and the time evolution, so the three never disagree.
//!
//! The derivative differentiates both factors, `g k + (σ/ρ) k³` and `tanh(k h)`:
//! `dω/dk = [(g + 3(σ/ρ)k²) tanh(kh) + (g k + (σ/ρ)k³) h sech²(kh)] / (2ω)`.
//!
//! Numerical care (docs/physics.md, *Numerical safeguards*): `tanh` is evaluated at
//! `min(kh, 20)` and `sech²` from `e^{-2kh}` so neither overflows for deep water; an infinite
//! depth is the deep-water limit.

/// Surface tension of clean sea water against air, N/m (σ of the dispersion relation).
pub const WATER_SURFACE_TENSION: f64 = 0.074;
/// Density of water, kg/m³ (ρ of the dispersion relation).
pub const WATER_DENSITY: f64 = 1000.0;
/// Argument beyond which tanh is 1 to f64 precision (tanh(20) = 1 − 8.5·10⁻¹⁸): `kh` beyond it
/// is deep water, and every `tanh` of the crate is evaluated at `min(x, TANH_SATURATION)`.
pub const TANH_SATURATION: f64 = 20.0;

/// Parameters of the dispersion relation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DispersionParams {
    /// Gravitational acceleration g, m/s². Earth: 9.81.
    pub gravity: f64,
    /// Water depth h, m, > 0; `f64::INFINITY` for deep water.
    pub depth: f64,
    /// Surface tension over density σ/ρ, m³/s²; 7.4·10⁻⁵ for water, 0 to drop capillary waves.
    pub surface_tension_over_density: f64,
}

impl Default for DispersionParams {
    fn default() -> Self {
        Self {
            gravity: 9.81,
            depth: f64::INFINITY,
            surface_tension_over_density: WATER_SURFACE_TENSION / WATER_DENSITY,
        }
    }
}

/// tanh(kh), saturated at kh = [`TANH_SATURATION`].
fn tanh_kh(kh: f64) -> f64 {
    kh.min(TANH_SATURATION).tanh()
}

/// sech²(x) for x ≥ 0 without overflow: 4e^{-2x} / (1 + e^{-2x})².
pub fn sech2(x: f64) -> f64 {
    let e = (-2.0 * x.abs()).exp();
    4.0 * e / ((1.0 + e) * (1.0 + e))
}

/// Angular frequency ω(k), rad/s. Zero for k ≤ 0 and for non-finite k.
pub fn dispersion(k: f64, p: &DispersionParams) -> f64 {
    if !k.is_finite() || k <= 0.0 {
        return 0.0;
    }
    let s = p.surface_tension_over_density;
    ((p.gravity * k + s * k * k * k) * tanh_kh(k * p.depth)).sqrt()
}

/// Group velocity dω/dk, m/s. Zero for k ≤ 0 (where every spectrum of this crate is zero) and
/// for non-finite k.
pub fn dispersion_derivative(k: f64, p: &DispersionParams) -> f64 {
    if !k.is_finite() || k <= 0.0 {
        return 0.0;
    }
    let s = p.surface_tension_over_density;
    let kh = k * p.depth;
    let force = p.gravity * k + s * k * k * k;
    let tanh = tanh_kh(kh);
    let depth_term = if kh >= TANH_SATURATION {
        0.0
    } else {
        force * p.depth * sech2(kh)
    };
    let omega = (force * tanh).sqrt();
    ((p.gravity + 3.0 * s * k * k) * tanh + depth_term) / (2.0 * omega)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn relative(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn deep_water_limit_is_sqrt_gk() {
        let p = DispersionParams {
            surface_tension_over_density: 0.0,
            ..Default::default()
        };
        for k in [1e-4, 0.01, 0.1, 1.0, 10.0, 1e3] {
            assert!(
                relative(dispersion(k, &p), (9.81 * k).sqrt()) < 1e-14,
                "k = {k}"
            );
            assert!(
                relative(dispersion_derivative(k, &p), 0.5 * (9.81 / k).sqrt()) < 1e-14,
                "k = {k}"
            );
        }
        // A finite depth of many wavelengths is deep water too.
        let deep = DispersionParams { depth: 4000.0, ..p };
        assert!(relative(dispersion(0.1, &deep), (9.81f64 * 0.1).sqrt()) < 1e-15);
    }

    #[test]
    fn shallow_water_limit_is_k_sqrt_gh() {
        let p = DispersionParams {
            depth: 2.0,
            surface_tension_over_density: 0.0,
            ..Default::default()
        };
        let k = 1e-4;
        let c = (9.81f64 * 2.0).sqrt();
        assert!(relative(dispersion(k, &p), k * c) < 1e-7);
        assert!(relative(dispersion_derivative(k, &p), c) < 1e-7);
    }

    #[test]
    fn capillary_waves_dominate_at_millimetre_wavelengths() {
        let p = DispersionParams::default();
        // σ/ρ k³ = g k at k = √(gρ/σ) ≈ 364 rad/m (λ ≈ 1.7 cm): ω² doubles there.
        let k = (9.81 / p.surface_tension_over_density).sqrt();
        assert!(relative(dispersion(k, &p), (2.0 * 9.81 * k).sqrt()) < 1e-12);
    }

    #[test]
    fn derivative_matches_finite_differences() {
        for depth in [0.5, 3.0, 40.0, f64::INFINITY] {
            for s in [0.0, WATER_SURFACE_TENSION / WATER_DENSITY] {
                let p = DispersionParams {
                    depth,
                    surface_tension_over_density: s,
                    ..Default::default()
                };
                for k in [0.003, 0.05, 0.7, 2.0, 15.0, 300.0, 5000.0] {
                    let h = k * 1e-6;
                    let fd = (dispersion(k + h, &p) - dispersion(k - h, &p)) / (2.0 * h);
                    let exact = dispersion_derivative(k, &p);
                    assert!(
                        relative(exact, fd) < 1e-7,
                        "depth {depth}, σ/ρ {s}, k {k}: {exact} vs {fd}"
                    );
                }
            }
        }
    }

    #[test]
    fn finite_for_every_input() {
        for depth in [1e-3, 1.0, 1e6, f64::INFINITY] {
            let p = DispersionParams {
                depth,
                ..Default::default()
            };
            for k in [0.0, -1.0, f64::NAN, 1e-12, 1e12, f64::INFINITY] {
                let w = dispersion(k, &p);
                let dw = dispersion_derivative(k, &p);
                assert!(
                    !w.is_nan() && !dw.is_nan(),
                    "depth {depth}, k {k}: {w}, {dw}"
                );
            }
        }
        assert_eq!(sech2(1e6), 0.0);
        assert_eq!(sech2(0.0), 1.0);
    }
}
