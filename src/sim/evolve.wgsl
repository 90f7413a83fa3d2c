// The evolved spectrum of one bin and the spectra of the packed fields. Import-only library,
// shared by the Stockham FFT (fft.wgsl) and the baseline radix-2 FFT (fft_radix2.wgsl).
//
// ĥ(k⃗, t) = h₀(k⃗) e^{−iφ} + conj(h₀(−k⃗)) e^{iφ'}, φ = (n₀ + d)·ticks and φ' = (n₀ − d)·ticks
// (mod 2³², exact; d the current's Doppler shift, zero without one): see src/spectrum/phase.rs
// and src/reference.rs, the CPU reference.

#define_import_path bevy_ocean::evolve

#import bevy_ocean::types::{signed_index, texel_index, complex_mul}
#import bevy_ocean::bindings::{params, frame, h0, frequency_index}

// k⃗ of bin (x, y) of cascade c, rad/m.
fn wave_vector(c: u32, x: u32, y: u32) -> vec2<f32> {
    return vec2(f32(signed_index(x)), f32(signed_index(y))) * params.cascades[c].delta_k;
}

// The current's Doppler shift of bin (n, m) of cascade c, in frequency indices mod 2³²: the
// whole steps times (n, m), wrapping, plus the fraction's product rounded half away from zero
// (src/spectrum/phase.rs, OceanDopplerSteps::shift; d(−n, −m) = −d(n, m) exactly).
fn doppler_shift(c: u32, n: i32, m: i32) -> u32 {
    let steps = frame.doppler[c];
    let whole = bitcast<u32>(n) * bitcast<u32>(steps.x) + bitcast<u32>(m) * bitcast<u32>(steps.y);
    let x = n * steps.z + m * steps.w;
    let rounded = sign(x) * ((abs(x) + (1 << (#{DOPPLER_FRACTION_BITS}u - 1u))) >> #{DOPPLER_FRACTION_BITS}u);
    return whole + bitcast<u32>(rounded);
}

// e^{iφ} of frequency index `index` at this frame's ticks.
fn rotation(index: u32) -> vec2<f32> {
    let phase = f32(bitcast<i32>(index * frame.ticks)) * params.turn_to_radians;
    return vec2(cos(phase), sin(phase));
}

// ĥ(k⃗, t) of bin (x, y) of cascade c at this frame's ticks. On a current the bin and its
// partner −k⃗ have the frequency indices n₀ ± d(k⃗).
fn evolved_amplitude(c: u32, x: u32, y: u32) -> vec2<f32> {
    let n = signed_index(x);
    let m = signed_index(y);
    let r2 = u32(n * n + m * m);
    var index = 0u;
    if r2 < params.frequency_table_len {
        index = frequency_index[c * params.frequency_table_len + r2];
    }
    let d = doppler_shift(c, n, m);
    let forward = rotation(index + d);
    var backward = forward;
    if d != 0u {
        backward = rotation(index - d);
    }
    let spectrum = h0[texel_index(c, x, y)];
    // h₀ e^{−iφ} + conj(h₀(−k)) e^{iφ'}
    return complex_mul(spectrum.xy, vec2(forward.x, -forward.y)) + complex_mul(spectrum.zw, backward);
}

// The spectrum of packed field f (0 = h + i ∂D_x/∂z, 1 = ∂h/∂x + i ∂h/∂z, 2 = D_x + i D_z,
// 3 = ∂D_x/∂x + i ∂D_z/∂z) from ĥ at wave vector k.
fn packed_field(f: u32, h: vec2<f32>, k: vec2<f32>) -> vec2<f32> {
    let k_len = length(k);
    let inv_k = select(0.0, 1.0 / k_len, k_len > 0.0);
    // i·z = (−z.y, z.x)
    let ih = vec2(-h.y, h.x);
    switch f {
        case 0u: {
            // h + i(−k_x k_z / k) ĥ
            return h + ih * (-k.x * k.y * inv_k);
        }
        case 1u: {
            // i k_x ĥ + i (i k_z ĥ) = i k_x ĥ − k_z ĥ
            return ih * k.x - h * k.y;
        }
        case 2u: {
            // i (k_x/k) ĥ − (k_z/k) ĥ
            return (ih * k.x - h * k.y) * inv_k;
        }
        default: {
            // (−k_x²/k) ĥ + i (−k_z²/k) ĥ
            return h * (-k.x * k.x * inv_k) + ih * (-k.y * k.y * inv_k);
        }
    }
}
