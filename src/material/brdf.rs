//! The water BRDF in plain Rust (docs/physics.md, *Water shading (Fresnel, GGX/Beckmann/Blinn–
//! Phong, subsurface)*): the CPU mirror of the shader's lighting, unit-tested without a GPU.
//!
//! Takes unit vectors — surface normal N, toward the viewer V, toward the sun L — a roughness
//! and optical constants, and produces reflectances:
//! - Schlick Fresnel (Schlick 1994) with `F0 = ((n₁ − n₂)/(n₁ + n₂))²` ≈ 0.020 for air/water;
//! - the GGX (Trowbridge–Reitz) distribution with α = roughness², roughness clamped to
//!   [`MIN_ROUGHNESS`] so a mirror-flat setting does not make D a delta function;
//! - Smith masking–shadowing for GGX with the angle θ_ω of each direction to the surface
//!   normal, `Λ(ω) = (−1 + √(1 + α² tan²θ_ω))/2`, height-correlated `G₂ = 1/(1 + Λ(V) + Λ(L))`
//!   (Heitz 2014);
//! - the microfacet specular `F G₂ D / (4 N·L N·V)`, finite at grazing angles;
//! - normalised Blinn–Phong `(s + 8)/(8π) (N·H)^s` with the unit half vector
//!   `H = normalize(L + V)`, the switchable alternative;
//! - the empirical subsurface scattering of Atlas (Mihelich & Tcheblokov, GDC 2019).

use std::f32::consts::PI;

use bevy::math::Vec3;

use crate::settings::ranges;

/// Smallest roughness; below it GGX's D becomes too peaked to sample or shade stably (the
/// lower end of [`ranges::ROUGHNESS`]).
pub const MIN_ROUGHNESS: f32 = ranges::ROUGHNESS.min;
/// Refractive index of air ([`ranges::AIR_IOR`]'s default).
pub const AIR_IOR: f32 = ranges::AIR_IOR.default;
/// Refractive index of sea water ([`ranges::WATER_IOR`]'s default).
pub const WATER_IOR: f32 = ranges::WATER_IOR.default;
/// Smallest cosine used in denominators (grazing angles stay finite).
pub const MIN_COSINE: f32 = 1e-4;

/// The shader defs `brdf.wgsl` needs: this module's constants as f32 bit patterns, so they are
/// defined once, here.
pub fn brdf_shader_defs() -> Vec<bevy::shader::ShaderDefVal> {
    use bevy::shader::ShaderDefVal::UInt;
    vec![
        UInt("BRDF_MIN_ROUGHNESS_BITS".into(), MIN_ROUGHNESS.to_bits()),
        UInt("BRDF_MIN_COSINE_BITS".into(), MIN_COSINE.to_bits()),
    ]
}

/// Reflectance at normal incidence between media of refractive indices n₁ and n₂.
pub fn fresnel_f0(n1: f32, n2: f32) -> f32 {
    let r = (n1 - n2) / (n1 + n2);
    r * r
}

/// Schlick's Fresnel: `F0 + (1 − F0)(1 − cos θ)⁵`, cos θ clamped to [0, 1].
pub fn fresnel_schlick(cos_theta: f32, f0: f32) -> f32 {
    let m = 1.0 - cos_theta.clamp(0.0, 1.0);
    let m2 = m * m;
    f0 + (1.0 - f0) * m2 * m2 * m
}

/// α = roughness², with roughness clamped to [[`MIN_ROUGHNESS`], 1].
pub fn ggx_alpha(roughness: f32) -> f32 {
    let r = if roughness.is_nan() {
        1.0
    } else {
        roughness.clamp(MIN_ROUGHNESS, 1.0)
    };
    r * r
}

/// GGX normal distribution D(N·H), 1/sr: `α² / (π ((α² − 1)(N·H)² + 1)²)`.
pub fn ggx_distribution(n_dot_h: f32, alpha: f32) -> f32 {
    let c = n_dot_h.clamp(0.0, 1.0);
    let a2 = alpha * alpha;
    let d = (a2 - 1.0) * c * c + 1.0;
    a2 / (PI * d * d)
}

/// Smith's Λ for GGX at a direction with cosine `n_dot_w` to the surface normal.
pub fn smith_lambda(n_dot_w: f32, alpha: f32) -> f32 {
    let c = n_dot_w.clamp(MIN_COSINE, 1.0);
    let tan2 = (1.0 - c * c) / (c * c);
    0.5 * (-1.0 + (1.0 + alpha * alpha * tan2).sqrt())
}

/// Height-correlated Smith masking–shadowing `G₂ = 1 / (1 + Λ(V) + Λ(L))`, in [0, 1].
pub fn smith_g2(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    1.0 / (1.0 + smith_lambda(n_dot_v, alpha) + smith_lambda(n_dot_l, alpha))
}

/// The GGX microfacet specular BRDF `F G₂ D / (4 N·L N·V)`, 1/sr; 0 when L or V is below the
/// surface. Multiply by N·L and the sun's irradiance for radiance.
pub fn specular_ggx(n: Vec3, v: Vec3, l: Vec3, roughness: f32, f0: f32) -> f32 {
    let n_dot_l = n.dot(l);
    let n_dot_v = n.dot(v);
    if n_dot_l <= 0.0 || n_dot_v <= 0.0 {
        return 0.0;
    }
    let h = (l + v).normalize_or(n);
    let alpha = ggx_alpha(roughness);
    let f = fresnel_schlick(v.dot(h), f0);
    let g = smith_g2(n_dot_v, n_dot_l, alpha);
    let d = ggx_distribution(n.dot(h), alpha);
    f * g * d / (4.0 * n_dot_l.max(MIN_COSINE) * n_dot_v.max(MIN_COSINE))
}

/// Beckmann's normal distribution D(N·H), 1/sr: `exp(−tan²θ/α²) / (π α² cos⁴θ)`, θ the angle of
/// H to N. α is the RMS slope of the microfacets: their slopes are Gaussian with variance α²/2
/// per axis, so a slope variance σ² (both axes, as LEADR filters it) is exactly α² = σ².
pub fn beckmann_distribution(n_dot_h: f32, alpha: f32) -> f32 {
    let c = n_dot_h.clamp(MIN_COSINE, 1.0);
    let c2 = c * c;
    let a2 = alpha * alpha;
    let tan2 = (1.0 - c2) / c2;
    (-tan2 / a2).exp() / (PI * a2 * c2 * c2)
}

/// Smith's Λ for Beckmann at a direction with cosine `n_dot_w` to the normal, by the rational
/// approximation of Walter et al. (2007, *Microfacet models for refraction through rough
/// surfaces*): with a = 1/(α tan θ), `(1 − 1.259a + 0.396a²)/(3.535a + 2.181a²)` below a = 1.6,
/// else 0 (its masking 1/(1 + Λ) within 0.5 % of the exact Λ's,
/// `(erf(a) − 1)/2 + e^{−a²}/(2a√π)`).
pub fn beckmann_lambda(n_dot_w: f32, alpha: f32) -> f32 {
    let c = n_dot_w.clamp(MIN_COSINE, 1.0);
    let tan = (1.0 - c * c).max(0.0).sqrt() / c;
    let a = 1.0 / (alpha * tan).max(1e-12);
    if a >= 1.6 {
        return 0.0;
    }
    (1.0 - 1.259 * a + 0.396 * a * a) / (3.535 * a + 2.181 * a * a)
}

/// Height-correlated Smith G₂ for Beckmann, in [0, 1].
pub fn beckmann_g2(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    1.0 / (1.0 + beckmann_lambda(n_dot_v, alpha) + beckmann_lambda(n_dot_l, alpha))
}

/// The Beckmann microfacet specular BRDF `F G₂ D / (4 N·L N·V)`, 1/sr, with α = roughness² as
/// for GGX; 0 when L or V is below the surface.
pub fn specular_beckmann(n: Vec3, v: Vec3, l: Vec3, roughness: f32, f0: f32) -> f32 {
    let n_dot_l = n.dot(l);
    let n_dot_v = n.dot(v);
    if n_dot_l <= 0.0 || n_dot_v <= 0.0 {
        return 0.0;
    }
    let h = (l + v).normalize_or(n);
    let alpha = ggx_alpha(roughness);
    let f = fresnel_schlick(v.dot(h), f0);
    let g = beckmann_g2(n_dot_v, n_dot_l, alpha);
    let d = beckmann_distribution(n.dot(h), alpha);
    f * g * d / (4.0 * n_dot_l.max(MIN_COSINE) * n_dot_v.max(MIN_COSINE))
}

/// Normalised Blinn–Phong `(s + 8)/(8π) (N·H)^s`, 1/sr, with `H = normalize(L + V)`; 0 when L
/// is below the surface. `shininess` s ≥ 0 (the smaller, the rougher).
pub fn specular_blinn_phong(n: Vec3, v: Vec3, l: Vec3, shininess: f32) -> f32 {
    if n.dot(l) <= 0.0 {
        return 0.0;
    }
    let s = shininess.max(0.0);
    let h = (l + v).normalize_or(n);
    (s + 8.0) / (8.0 * PI) * n.dot(h).max(0.0).powf(s)
}

/// Artistic constants of the Atlas subsurface term.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubsurfaceParams {
    /// k₁: light through wave crests toward the viewer.
    pub k1: f32,
    /// k₂: light scattered up toward the viewer.
    pub k2: f32,
    /// k₃: Lambert term.
    pub k3: f32,
    /// k₄: air bubbles.
    pub k4: f32,
    /// Scatter colour C_ss (linear RGB).
    pub scatter_color: Vec3,
    /// Bubble colour C_f (linear RGB).
    pub bubble_color: Vec3,
    /// Bubble density P_f, 0..1.
    pub bubble_density: f32,
}

/// The Atlas empirical subsurface scattering, linear RGB radiance per unit of sun radiance:
/// `(k₁ W ⟨L, −V⟩⁴ (½ − ½ L·N)³ + k₂ ⟨V, N⟩²) C_ss / (1 + Λ(L)) + k₃ ⟨L, N⟩ C_ss + k₄ P_f C_f`,
/// W = max(0, wave height) (m), ⟨a, b⟩ = max(0, a·b), Λ the Smith term of the sun direction.
pub fn subsurface_atlas(
    n: Vec3,
    v: Vec3,
    l: Vec3,
    wave_height: f32,
    roughness: f32,
    p: &SubsurfaceParams,
) -> Vec3 {
    let towards = l.dot(-v).max(0.0);
    let back = (0.5 - 0.5 * l.dot(n)).max(0.0);
    let view_up = v.dot(n).max(0.0);
    let lambda = smith_lambda(l.dot(n), ggx_alpha(roughness));
    let crest = p.k1 * wave_height.max(0.0) * towards.powi(4) * back * back * back;
    let scatter = (crest + p.k2 * view_up * view_up) / (1.0 + lambda);
    p.scatter_color * (scatter + p.k3 * l.dot(n).max(0.0))
        + p.bubble_color * (p.k4 * p.bubble_density)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn direction(theta: f32, phi: f32) -> Vec3 {
        Vec3::new(
            theta.sin() * phi.cos(),
            theta.cos(),
            theta.sin() * phi.sin(),
        )
    }

    #[test]
    fn fresnel_of_water() {
        let f0 = fresnel_f0(AIR_IOR, WATER_IOR);
        assert!((f0 - 0.0204).abs() < 1e-4, "{f0}");
        assert_eq!(fresnel_schlick(1.0, f0), f0);
        assert!((fresnel_schlick(0.0, f0) - 1.0).abs() < 1e-6);
        assert!(fresnel_schlick(0.3, f0) > fresnel_schlick(0.6, f0));
    }

    #[test]
    fn ggx_projected_distribution_integrates_to_one() {
        // ∫ D(h) (N·h) dω_h over the hemisphere = 1.
        for roughness in [0.1, 0.3, 0.6, 1.0] {
            let alpha = ggx_alpha(roughness);
            let steps = 20_000;
            let dt = (PI / 2.0) / steps as f32;
            let mut sum = 0.0f64;
            for i in 0..steps {
                let theta = (i as f32 + 0.5) * dt;
                let c = theta.cos();
                sum += f64::from(ggx_distribution(c, alpha) * c * theta.sin() * dt);
            }
            let integral = sum * std::f64::consts::TAU;
            assert!(
                (integral - 1.0).abs() < 2e-3,
                "roughness {roughness}: {integral}"
            );
        }
    }

    #[test]
    fn beckmann_projected_distribution_integrates_to_one_and_lambda_is_near_exact() {
        for roughness in [0.15, 0.3, 0.6] {
            let alpha = ggx_alpha(roughness);
            let steps = 20_000;
            let dt = (PI / 2.0) / steps as f32;
            let mut sum = 0.0f64;
            for i in 0..steps {
                let theta = (i as f32 + 0.5) * dt;
                let c = theta.cos();
                sum += f64::from(beckmann_distribution(c, alpha) * c * theta.sin() * dt);
            }
            let integral = sum * std::f64::consts::TAU;
            assert!(
                (integral - 1.0).abs() < 3e-3,
                "roughness {roughness}: {integral}"
            );
        }
        // Λ against the exact formula, erf by its series (f64).
        let erf = |x: f64| {
            let mut term = x;
            let mut sum = x;
            for n in 1..60 {
                term *= -x * x / f64::from(n);
                sum += term / f64::from(2 * n + 1);
            }
            2.0 / std::f64::consts::PI.sqrt() * sum
        };
        for a in [0.2f64, 0.5, 1.0, 1.5] {
            let exact =
                (erf(a) - 1.0) / 2.0 + (-a * a).exp() / (2.0 * a * std::f64::consts::PI.sqrt());
            // cos θ for a = 1/(α tan θ) at α = 0.5.
            let tan = 1.0 / (0.5 * a);
            let c = (1.0 / (1.0 + tan * tan)).sqrt();
            let approx = f64::from(beckmann_lambda(c as f32, 0.5));
            // The masking G₁ = 1/(1 + Λ) it gives, within 0.5 %.
            let (g_approx, g_exact) = (1.0 / (1.0 + approx), 1.0 / (1.0 + exact));
            assert!(
                (g_approx - g_exact).abs() < 0.005 * g_exact,
                "a {a}: Λ {approx} vs {exact}"
            );
        }
        for i in 0..=20 {
            for j in 0..=20 {
                let g = beckmann_g2(i as f32 / 20.0, j as f32 / 20.0, 0.3);
                assert!((0.0..=1.0).contains(&g), "{g}");
            }
        }
    }

    #[test]
    fn g2_is_a_fraction() {
        for roughness in [0.0, 0.05, 0.3, 1.0] {
            let alpha = ggx_alpha(roughness);
            for i in 0..=50 {
                for j in 0..=50 {
                    let g = smith_g2(i as f32 / 50.0, j as f32 / 50.0, alpha);
                    assert!((0.0..=1.0).contains(&g), "{g}");
                }
            }
            assert!(smith_g2(1.0, 1.0, alpha) > 0.999);
        }
    }

    #[test]
    fn specular_is_finite_at_grazing_and_clamps_zero_roughness() {
        let n = Vec3::Y;
        let f0 = fresnel_f0(AIR_IOR, WATER_IOR);
        for roughness in [0.0, 1e-6, MIN_ROUGHNESS, 0.2, 1.0, f32::NAN] {
            for theta_v in [0.0, 0.5, 1.4, 1.57, PI / 2.0] {
                for theta_l in [0.0, 0.7, 1.57, PI / 2.0] {
                    let v = direction(theta_v, 0.0);
                    let l = direction(theta_l, PI);
                    let s = specular_ggx(n, v, l, roughness, f0);
                    assert!(
                        s.is_finite() && s >= 0.0,
                        "r {roughness}, θv {theta_v}, θl {theta_l}: {s}"
                    );
                    let b = specular_blinn_phong(n, v, l, 200.0);
                    assert!(b.is_finite() && b >= 0.0);
                    let k = specular_beckmann(n, v, l, roughness, f0);
                    assert!(k.is_finite() && k >= 0.0, "Beckmann r {roughness}: {k}");
                }
            }
        }
        let v = direction(0.4, 0.0);
        let l = direction(0.4, PI);
        assert_eq!(
            specular_ggx(n, v, l, 0.0, f0),
            specular_ggx(n, v, l, MIN_ROUGHNESS, f0)
        );
    }

    #[test]
    fn specular_conserves_energy() {
        // With F = 1, ∫ f cos θ_l dω_l ≤ 1 for every view: a white furnace bound.
        let n = Vec3::Y;
        for roughness in [0.1, 0.5, 1.0] {
            for theta_v in [0.1, 0.8, 1.4] {
                let v = direction(theta_v, 0.0);
                let (nt, np) = (400, 400);
                let mut sum = 0.0;
                let mut beckmann = 0.0;
                for i in 0..nt {
                    let theta = (i as f32 + 0.5) / nt as f32 * PI / 2.0;
                    for j in 0..np {
                        let phi = (j as f32 + 0.5) / np as f32 * 2.0 * PI;
                        let l = direction(theta, phi);
                        sum += specular_ggx(n, v, l, roughness, 1.0) * theta.cos() * theta.sin();
                        beckmann +=
                            specular_beckmann(n, v, l, roughness, 1.0) * theta.cos() * theta.sin();
                    }
                }
                let albedo = sum * (PI / 2.0 / nt as f32) * (2.0 * PI / np as f32);
                let beckmann = beckmann * (PI / 2.0 / nt as f32) * (2.0 * PI / np as f32);
                // Beckmann's lobe is narrower than the grid at roughness 0.1 (α = 0.01).
                assert!(
                    beckmann <= 1.01 && (roughness < 0.5 || beckmann > 0.3),
                    "Beckmann, roughness {roughness}, θv {theta_v}: {beckmann}"
                );
                assert!(
                    albedo <= 1.01,
                    "roughness {roughness}, θv {theta_v}: {albedo}"
                );
                assert!(
                    albedo > 0.3,
                    "roughness {roughness}, θv {theta_v}: {albedo}"
                );
            }
        }
    }

    #[test]
    fn subsurface_glows_through_crests_against_the_sun() {
        let p = SubsurfaceParams {
            k1: 1.0,
            k2: 0.1,
            k3: 0.05,
            k4: 0.1,
            scatter_color: Vec3::new(0.0, 0.4, 0.5),
            bubble_color: Vec3::ONE,
            bubble_density: 0.2,
        };
        let n = Vec3::Y;
        // A low sun on the −x side; a viewer on the +x side looks into it, one on the −x side
        // has it at their back.
        let sun = direction(1.3, PI);
        let into_sun = direction(1.3, 0.0);
        let sun_behind = direction(1.3, PI);
        let facing = subsurface_atlas(n, into_sun, sun, 2.0, 0.2, &p);
        let away = subsurface_atlas(n, sun_behind, sun, 2.0, 0.2, &p);
        assert!(facing.y > away.y, "{facing} vs {away}");
        let flat = subsurface_atlas(n, into_sun, sun, 0.0, 0.2, &p);
        assert!(facing.y > flat.y, "higher crests transmit more");
        assert!(facing.is_finite());
    }
}
