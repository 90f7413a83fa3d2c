// Debug texture: one channel of one cascade of a simulation output, or of the initial
// spectrum, as colour (`debug_texture.rs`).
//
// Input: the simulation texture (array layer = cascade) or the h₀ buffer
// (`h0[(c·N + j)·N + i] = vec4(h₀(k⃗), conj(h₀(−k⃗)))`, `initial_spectrum.wgsl`).
// Output: an RGBA8 image of N×N texels. A texture value v maps to t = ½ + ½ (v − offset)/scale,
// clamped, through the diverging map `diverging` (blue, white, red); the spectrum maps
// log₁₀|h₀| over [offset − scale, offset] to black..white, shifted so k⃗ = 0 is in the centre.

struct DebugTexture {
    n: u32,
    cascade: u32,
    channel: u32,
    // 0: a texture channel; MODE_SPECTRUM (a shader def from `debug_texture.rs`): the spectrum.
    mode: u32,
    offset: f32,
    scale: f32,
}

@group(0) @binding(0) var<uniform> debug: DebugTexture;
@group(0) @binding(1) var source: texture_2d_array<f32>;
@group(0) @binding(2) var<storage, read> h0: array<vec4<f32>>;
@group(0) @binding(3) var target_image: texture_storage_2d<rgba8unorm, write>;

// Blue at 0, white at ½, red at 1 (its CPU mirror is diverging() in debug_texture.rs).
fn diverging(t: f32) -> vec3<f32> {
    let blue = vec3(0.10, 0.25, 0.85);
    let red = vec3(0.85, 0.15, 0.10);
    if t < 0.5 {
        return mix(blue, vec3(1.0), 2.0 * t);
    }
    return mix(vec3(1.0), red, 2.0 * t - 1.0);
}

@compute @workgroup_size(#{DEBUG_WORKGROUP_SIZE}, #{DEBUG_WORKGROUP_SIZE}, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = debug.n;
    if id.x >= n || id.y >= n {
        return;
    }
    var colour: vec3<f32>;
    if debug.mode == #{MODE_SPECTRUM}u {
        // Bin (i, j) shown at ((i + N/2) mod N, (j + N/2) mod N).
        let i = (id.x + n / 2u) % n;
        let j = (id.y + n / 2u) % n;
        let amplitude = length(h0[(debug.cascade * n + j) * n + i].xy);
        let level = log(max(amplitude, 1e-30)) / log(10.0);
        colour = vec3(clamp((level - (debug.offset - debug.scale)) / debug.scale, 0.0, 1.0));
    } else {
        let value = textureLoad(source, vec2<i32>(id.xy), i32(debug.cascade), 0)[debug.channel];
        let t = clamp(0.5 + 0.5 * (value - debug.offset) / debug.scale, 0.0, 1.0);
        // NaN fails every comparison: show it magenta, never as a plausible value.
        colour = select(vec3(1.0, 0.0, 1.0), diverging(t), value == value);
    }
    textureStore(target_image, vec2<i32>(id.xy), vec4(colour, 1.0));
}
