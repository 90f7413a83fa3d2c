// The water BRDF: a line-by-line port of src/material/brdf.rs (its CPU mirror and unit tests).
// Import-only library. Its constants come from Rust as shader defs (`brdf_shader_defs`), as f32
// bit patterns: BRDF_MIN_ROUGHNESS_BITS, BRDF_MIN_COSINE_BITS.

#define_import_path bevy_ocean::brdf

const PI: f32 = 3.141592653589793;

fn min_roughness() -> f32 {
    return bitcast<f32>(#{BRDF_MIN_ROUGHNESS_BITS}u);
}

fn min_cosine() -> f32 {
    return bitcast<f32>(#{BRDF_MIN_COSINE_BITS}u);
}

// Reflectance at normal incidence between refractive indices n1 and n2.
fn fresnel_f0(n1: f32, n2: f32) -> f32 {
    let r = (n1 - n2) / (n1 + n2);
    return r * r;
}

// Schlick: F0 + (1 − F0)(1 − cos θ)⁵.
fn fresnel_schlick(cos_theta: f32, f0: f32) -> f32 {
    let m = 1.0 - clamp(cos_theta, 0.0, 1.0);
    let m2 = m * m;
    return f0 + (1.0 - f0) * m2 * m2 * m;
}

// α = roughness², roughness clamped to [min_roughness, 1] (NaN → 1).
fn ggx_alpha(roughness: f32) -> f32 {
    var r = 1.0;
    if roughness == roughness {
        r = clamp(roughness, min_roughness(), 1.0);
    }
    return r * r;
}

// GGX D(N·H), 1/sr.
fn ggx_distribution(n_dot_h: f32, alpha: f32) -> f32 {
    let c = clamp(n_dot_h, 0.0, 1.0);
    let a2 = alpha * alpha;
    let d = (a2 - 1.0) * c * c + 1.0;
    return a2 / (PI * d * d);
}

// Smith Λ for GGX, from the angle to the surface normal.
fn smith_lambda(n_dot_w: f32, alpha: f32) -> f32 {
    let c = clamp(n_dot_w, min_cosine(), 1.0);
    let tan2 = (1.0 - c * c) / (c * c);
    return 0.5 * (-1.0 + sqrt(1.0 + alpha * alpha * tan2));
}

// Height-correlated Smith G₂ = 1 / (1 + Λ(V) + Λ(L)).
fn smith_g2(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    return 1.0 / (1.0 + smith_lambda(n_dot_v, alpha) + smith_lambda(n_dot_l, alpha));
}

// F G₂ D / (4 N·L N·V), 1/sr; 0 below the surface.
fn specular_ggx(n: vec3<f32>, v: vec3<f32>, l: vec3<f32>, roughness: f32, f0: f32) -> f32 {
    let n_dot_l = dot(n, l);
    let n_dot_v = dot(n, v);
    if n_dot_l <= 0.0 || n_dot_v <= 0.0 {
        return 0.0;
    }
    var h = l + v;
    let h_len = length(h);
    h = select(n, h / h_len, h_len > 0.0);
    let alpha = ggx_alpha(roughness);
    let f = fresnel_schlick(dot(v, h), f0);
    let g = smith_g2(n_dot_v, n_dot_l, alpha);
    let d = ggx_distribution(dot(n, h), alpha);
    return f * g * d / (4.0 * max(n_dot_l, min_cosine()) * max(n_dot_v, min_cosine()));
}

// Beckmann D(N·H), 1/sr: exp(−tan²θ/α²) / (π α² cos⁴θ).
fn beckmann_distribution(n_dot_h: f32, alpha: f32) -> f32 {
    let c = clamp(n_dot_h, min_cosine(), 1.0);
    let c2 = c * c;
    let a2 = alpha * alpha;
    let tan2 = (1.0 - c2) / c2;
    return exp(-tan2 / a2) / (PI * a2 * c2 * c2);
}

// Smith Λ for Beckmann, Walter et al.'s rational approximation.
fn beckmann_lambda(n_dot_w: f32, alpha: f32) -> f32 {
    let c = clamp(n_dot_w, min_cosine(), 1.0);
    let t = sqrt(max(1.0 - c * c, 0.0)) / c;
    let a = 1.0 / max(alpha * t, 1e-12);
    if a >= 1.6 {
        return 0.0;
    }
    return (1.0 - 1.259 * a + 0.396 * a * a) / (3.535 * a + 2.181 * a * a);
}

fn beckmann_g2(n_dot_v: f32, n_dot_l: f32, alpha: f32) -> f32 {
    return 1.0 / (1.0 + beckmann_lambda(n_dot_v, alpha) + beckmann_lambda(n_dot_l, alpha));
}

// F G₂ D / (4 N·L N·V) with Beckmann's D and G₂, α = roughness²; 0 below the surface.
fn specular_beckmann(n: vec3<f32>, v: vec3<f32>, l: vec3<f32>, roughness: f32, f0: f32) -> f32 {
    let n_dot_l = dot(n, l);
    let n_dot_v = dot(n, v);
    if n_dot_l <= 0.0 || n_dot_v <= 0.0 {
        return 0.0;
    }
    var h = l + v;
    let h_len = length(h);
    h = select(n, h / h_len, h_len > 0.0);
    let alpha = ggx_alpha(roughness);
    let f = fresnel_schlick(dot(v, h), f0);
    let g = beckmann_g2(n_dot_v, n_dot_l, alpha);
    let d = beckmann_distribution(dot(n, h), alpha);
    return f * g * d / (4.0 * max(n_dot_l, min_cosine()) * max(n_dot_v, min_cosine()));
}

// Normalised Blinn–Phong (s + 8)/(8π) (N·H)^s, H = normalize(L + V).
fn specular_blinn_phong(n: vec3<f32>, v: vec3<f32>, l: vec3<f32>, shininess: f32) -> f32 {
    if dot(n, l) <= 0.0 {
        return 0.0;
    }
    let s = max(shininess, 0.0);
    var h = l + v;
    let h_len = length(h);
    h = select(n, h / h_len, h_len > 0.0);
    return (s + 8.0) / (8.0 * PI) * pow(max(dot(n, h), 0.0), s);
}

// k₁..k₄ of Atlas's subsurface term (naga_oil forbids identifiers ending in digits in libraries).
struct SubsurfaceParams {
    // k₁
    crest_strength: f32,
    // k₂
    view_strength: f32,
    // k₃
    lambert_strength: f32,
    // k₄
    bubble_strength: f32,
    scatter_color: vec3<f32>,
    bubble_density: f32,
    bubble_color: vec3<f32>,
}

// Atlas subsurface scattering per unit of sun radiance (linear RGB).
fn subsurface_atlas(
    n: vec3<f32>,
    v: vec3<f32>,
    l: vec3<f32>,
    wave_height: f32,
    roughness: f32,
    p: SubsurfaceParams,
) -> vec3<f32> {
    let towards = max(dot(l, -v), 0.0);
    let back = max(0.5 - 0.5 * dot(l, n), 0.0);
    let view_up = max(dot(v, n), 0.0);
    let lambda = smith_lambda(dot(l, n), ggx_alpha(roughness));
    let towards2 = towards * towards;
    let crest = p.crest_strength * max(wave_height, 0.0) * towards2 * towards2 * back * back * back;
    let scatter = (crest + p.view_strength * view_up * view_up) / (1.0 + lambda);
    return p.scatter_color * (scatter + p.lambert_strength * max(dot(l, n), 0.0))
        + p.bubble_color * (p.bubble_strength * p.bubble_density);
}
