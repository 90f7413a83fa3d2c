// The wave spectrum in f32: a line-by-line port of src/spectrum (f64, the reference the GPU tests
// compare with). Import-only library. See the Rust docs for the formulas and their papers, and
// `docs/physics.md` for the model as a whole.

#define_import_path bevy_ocean::spectrum

#import bevy_ocean::types::{OceanSpectrumParams, TAU}

const PI: f32 = 3.141592653589793;
const SECOND_UNIFORM_SALT: u32 = #{SECOND_UNIFORM_SALT}u;

// sech²(x) = 4e^{-2|x|} / (1 + e^{-2|x|})², no overflow.
fn sech2(x: f32) -> f32 {
    let e = exp(-2.0 * abs(x));
    return 4.0 * e / ((1.0 + e) * (1.0 + e));
}

fn tanh_kh(k: f32, p: OceanSpectrumParams) -> f32 {
    if p.depth < 0.0 {
        return 1.0;
    }
    return tanh(min(k * p.depth, p.tanh_saturation));
}

// ω(k), rad/s.
fn dispersion(k: f32, p: OceanSpectrumParams) -> f32 {
    if !(k > 0.0) {
        return 0.0;
    }
    let s = p.surface_tension_over_density;
    return sqrt((p.gravity * k + s * k * k * k) * tanh_kh(k, p));
}

// dω/dk, m/s.
fn dispersion_derivative(k: f32, p: OceanSpectrumParams) -> f32 {
    if !(k > 0.0) {
        return 0.0;
    }
    let s = p.surface_tension_over_density;
    let force = p.gravity * k + s * k * k * k;
    let t = tanh_kh(k, p);
    var depth_term = 0.0;
    if p.depth >= 0.0 && k * p.depth < p.tanh_saturation {
        depth_term = force * p.depth * sech2(k * p.depth);
    }
    let omega = sqrt(force * t);
    return ((p.gravity + 3.0 * s * k * k) * t + depth_term) / (2.0 * omega);
}

// JONSWAP S(ω), m²·s.
fn jonswap(omega: f32, p: OceanSpectrumParams) -> f32 {
    if !(omega > 0.0) || !(p.peak_omega > 0.0) {
        return 0.0;
    }
    let ratio = p.peak_omega / omega;
    let ratio2 = ratio * ratio;
    let cutoff = exp(-p.jonswap_beta * ratio2 * ratio2);
    if cutoff == 0.0 {
        return 0.0;
    }
    let sigma = select(0.09, 0.07, omega <= p.peak_omega);
    let d = (omega - p.peak_omega) / (sigma * p.peak_omega);
    let r = exp(-0.5 * d * d);
    let omega2 = omega * omega;
    return p.alpha * p.gravity * p.gravity / (omega2 * omega2 * omega) * cutoff * pow(p.gamma, r);
}

// Kitaigorodskii's Φ(ω, h).
fn tma_attenuation(omega: f32, p: OceanSpectrumParams) -> f32 {
    if p.depth < 0.0 {
        return 1.0;
    }
    let omega_h = max(omega, 0.0) * sqrt(p.depth / p.gravity);
    if omega_h <= 1.0 {
        return 0.5 * omega_h * omega_h;
    }
    if omega_h < 2.0 {
        return 1.0 - 0.5 * (2.0 - omega_h) * (2.0 - omega_h);
    }
    return 1.0;
}

fn donelan_banner_beta(ratio: f32) -> f32 {
    let r = max(ratio, 0.0);
    if r < 0.95 {
        return 2.61 * pow(r, 1.3);
    }
    if r < 1.6 {
        return 2.28 * pow(r, -1.3);
    }
    let epsilon = -0.4 + 0.8393 * exp(-0.567 * log(r * r));
    return pow(10.0, epsilon);
}

fn wrap_angle(theta: f32) -> f32 {
    return theta - TAU * floor((theta + PI) / TAU);
}

fn donelan_banner_with_beta(beta: f32, theta: f32, min_beta: f32) -> f32 {
    if !(beta >= min_beta) {
        return 1.0 / TAU;
    }
    return beta / (2.0 * tanh(beta * PI)) * sech2(beta * wrap_angle(theta));
}

// The full spreading: Donelan–Banner widened by swell, blended with the uniform spread.
fn spreading(omega: f32, theta: f32, p: OceanSpectrumParams) -> f32 {
    var ratio = 0.0;
    var s_swell = 16.0 * p.swell * p.swell;
    if p.peak_omega > 0.0 && omega > 0.0 {
        ratio = omega / p.peak_omega;
        s_swell = 16.0 * tanh(min(p.peak_omega / omega, p.tanh_saturation)) * p.swell * p.swell;
    }
    let beta0 = donelan_banner_beta(ratio);
    let beta = sqrt(beta0 * beta0 + PI * PI * s_swell / 24.0);
    let b = clamp(p.spread_blend, 0.0, 1.0);
    return (1.0 - b) / TAU + b * donelan_banner_with_beta(beta, theta, p.min_spreading_beta);
}

// Elfouhaily's short-wave curvature B_h(k) at phase speed c (src/spectrum/capillary.rs).
fn short_wave_curvature(k: f32, c: f32, p: OceanSpectrumParams) -> f32 {
    if !(p.peak_wavenumber > 0.0) || !(c > 0.0) || p.short_alpha == 0.0 {
        return 0.0;
    }
    let onset = p.short_wave_onset * p.peak_wavenumber / k;
    let capillary = k / p.capillary_wavenumber - 1.0;
    return 0.5 * p.short_alpha * (p.capillary_phase_speed / c)
        * exp(-1.25 * onset * onset) * exp(-0.25 * capillary * capillary);
}

// Elfouhaily's spreading [1 + b Δ cos 2θ] / 2π of a short wave of phase speed c.
fn short_wave_spreading(theta: f32, c: f32, p: OceanSpectrumParams) -> f32 {
    var delta = 0.0;
    if c > 0.0 && p.peak_phase_speed > 0.0 {
        let long = min(pow(c / p.peak_phase_speed, 2.5), 1e3);
        let short = (p.friction_velocity / p.capillary_phase_speed)
            * min(pow(p.capillary_phase_speed / c, 2.5), 1e3);
        delta = tanh(0.17328679513998632 + 4.0 * long + 0.13 * short);
    }
    return (1.0 + clamp(p.spread_blend, 0.0, 1.0) * delta * cos(2.0 * theta)) / TAU;
}

// Ψ(k⃗), m⁴: JONSWAP gravity waves with their tail faded at κk_p and Donelan–Banner spreading,
// plus Elfouhaily's short waves with their own spreading, both times TMA, over k, faded.
fn directional_spectrum(k: vec2<f32>, p: OceanSpectrumParams) -> f32 {
    let k_len = length(k);
    if !(k_len > 0.0) {
        return 0.0;
    }
    let omega = dispersion(k_len, p);
    if !(omega > 0.0) {
        return 0.0;
    }
    let tma = tma_attenuation(omega, p);
    let theta = atan2(k.y, k.x) - p.wind_direction;
    var psi = 0.0;
    if p.tail_wavenumber > 0.0 {
        let x = k_len / p.tail_wavenumber;
        let gravity = jonswap(omega, p) * dispersion_derivative(k_len, p) * exp(-x * x);
        psi = gravity * spreading(omega, theta, p);
    }
    let c = omega / k_len;
    let short = short_wave_curvature(k_len, c, p) / (k_len * k_len * k_len);
    if short > 0.0 {
        psi += short * short_wave_spreading(theta, c, p);
    }
    let fade = exp(-(k_len * p.short_wave_fade) * (k_len * p.short_wave_fade));
    return psi * tma / k_len * fade;
}

// Chris Wellons' lowbias32, as src/spectrum/noise.rs.
fn lowbias32(v: u32) -> u32 {
    var x = v;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

fn wave_hash(seed: u32, cascade: u32, n: i32, m: i32) -> u32 {
    var h = lowbias32(bitcast<u32>(m));
    h = lowbias32(h ^ bitcast<u32>(n));
    h = lowbias32(h ^ cascade);
    return lowbias32(h ^ seed);
}

fn unit_uniform(hash: u32) -> f32 {
    return (f32(hash >> 9u) + 0.5) * (1.0 / 8388608.0);
}

// Two independent standard normal numbers by Box–Muller.
fn gaussian_pair(seed: u32, cascade: u32, n: i32, m: i32) -> vec2<f32> {
    let h1 = wave_hash(seed, cascade, n, m);
    let h2 = lowbias32(h1 ^ SECOND_UNIFORM_SALT);
    let u1 = unit_uniform(h1);
    let u2 = unit_uniform(h2);
    let r = sqrt(-2.0 * log(u1));
    let angle = TAU * u2;
    return r * vec2(cos(angle), sin(angle));
}
