// Initial spectrum pass: h₀(k⃗) and conj(h₀(−k⃗)) of every bin of every cascade.
// Runs only when a setting the spectrum depends on changes.
//
// Output `h0[texel_index(c, i, j)] = vec4(h₀(k⃗), conj(h₀(−k⃗)))`, m, with
// h₀ = (ξ_r + iξ_i)/√2 · √(Ψ(k⃗) Δk² / 2) on active bins (not DC, not the Nyquist row or column,
// inside the cascade's band) and 0 elsewhere: src/spectrum/mod.rs, `initial_spectrum`.

#import bevy_ocean::types::{N, signed_index, texel_index}
#import bevy_ocean::bindings::{params, h0}
#import bevy_ocean::spectrum::{directional_spectrum, gaussian_pair}

fn amplitude(c: u32, n: i32, m: i32) -> vec2<f32> {
    let cascade = params.cascades[c];
    // |n| = N/2 is the Nyquist row or column (the partner of −N/2 is +N/2, outside the grid).
    let nyquist = i32(N / 2u);
    if (n == 0 && m == 0) || abs(n) >= nyquist || abs(m) >= nyquist {
        return vec2(0.0);
    }
    let r2 = u32(n * n + m * m);
    if r2 < cascade.r2_min || r2 >= cascade.r2_max {
        return vec2(0.0);
    }
    let k = vec2(f32(n), f32(m)) * cascade.delta_k;
    let dk = cascade.delta_k;
    let a = sqrt(directional_spectrum(k, params) * dk * dk * 0.5);
    return gaussian_pair(params.seed, c, n, m) * (a * 0.7071067811865476);
}

@compute @workgroup_size(#{TEXEL_WORKGROUP_SIZE}, #{TEXEL_WORKGROUP_SIZE}, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= N || id.y >= N || id.z >= params.cascade_count {
        return;
    }
    let n = signed_index(id.x);
    let m = signed_index(id.y);
    let here = amplitude(id.z, n, m);
    let partner = amplitude(id.z, -n, -m);
    h0[texel_index(id.z, id.x, id.y)] = vec4(here, partner.x, -partner.y);
}
