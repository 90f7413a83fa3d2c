// Types shared by the ocean simulation passes. Import-only library.
//
// Constants come from Rust as shader defs (src/sim/pipelines.rs, `simulation_shader_defs`):
// FFT_SIZE, LOG2_FFT_SIZE, FFT_WORKGROUP_SIZE, MAX_CASCADES, TEXEL_WORKGROUP_SIZE.

#define_import_path bevy_ocean::types

// One cascade: tile side (m), grid spacing Δk (rad/m), and its band as squared integer radii:
// bin (n, m) is in the band when r2_min ≤ n² + m² < r2_max.
struct OceanCascade {
    tile_length: f32,
    delta_k: f32,
    r2_min: u32,
    r2_max: u32,
}

// Everything the initial spectrum depends on; rewritten only when it changes.
struct OceanSpectrumParams {
    cascades: array<OceanCascade, #{MAX_CASCADES}>,
    // m/s²
    gravity: f32,
    // m; negative for deep water
    depth: f32,
    // σ/ρ, m³/s²
    surface_tension_over_density: f32,
    // JONSWAP α
    alpha: f32,
    // JONSWAP ω_p, rad/s; 0 for a calm (no wind sea)
    peak_omega: f32,
    // JONSWAP γ
    gamma: f32,
    // Horvath's ξ
    swell: f32,
    // 0 omnidirectional .. 1 Donelan–Banner
    spread_blend: f32,
    // rad, from +x toward +z
    wind_direction: f32,
    // m
    short_wave_fade: f32,
    // κk_p, where the JONSWAP tail fades, rad/m (0: a calm)
    tail_wavenumber: f32,
    // k_p, rad/m (0: a calm)
    peak_wavenumber: f32,
    // c_p, m/s
    peak_phase_speed: f32,
    // Elfouhaily's α_m
    short_alpha: f32,
    // u*, m/s
    friction_velocity: f32,
    seed: u32,
    cascade_count: u32,
    // entries per cascade of the frequency-index table
    frequency_table_len: u32,
    // Constants of src/spectrum, defined there once.
    tanh_saturation: f32,
    jonswap_beta: f32,
    min_spreading_beta: f32,
    // radians per phase tick, 2π / 2³²
    turn_to_radians: f32,
    // Constants of src/spectrum/capillary.rs: k_m, c_m, the short waves' onset in k_p.
    capillary_wavenumber: f32,
    capillary_phase_speed: f32,
    short_wave_onset: f32,
    // texels per side of the foam grid over the first tile
    foam_size: u32,
    // per cascade, the mip level whose texel is a foam texel's
    foam_lods: vec4<f32>,
}

// Per-step values.
struct OceanFrame {
    // ⌊frac(t/T)·2³²⌋
    ticks: u32,
    // λ
    choppiness: f32,
    foam_threshold: f32,
    // 1 when foam is simulated
    foam_enabled: u32,
    // packed complex fields the FFT computes, 1..4 (OceanSettings::packed_field_count)
    field_count: u32,
    // cascades updated this step: the first entries of cascade_list; dispatches cover only these
    update_count: u32,
    // 1 when the foam texture and its mips are written this step
    write_foam: u32,
    // the cascades updated this step, ascending
    cascade_list: vec4<u32>,
    // e^{−ζ Δt} over the foam's step
    foam_retain: f32,
    // (G/ζ)(1 − e^{−ζ Δt}), per unit of threshold − J
    foam_gain: f32,
    // per cascade, the current's Doppler steps (OceanDopplerSteps::packed): whole frequency
    // indices per unit of n and m, then the fractions in 2^−DOPPLER_FRACTION_BITS
    doppler: array<vec4<i32>, #{MAX_CASCADES}>,
}

// One dispatch of the mips pass (`GpuMipGroup`).
struct MipGroup {
    // levels written: 1..MIP_LEVELS_PER_DISPATCH
    levels: u32,
    // texels per side of the source level (the one below the first written)
    size: u32,
    // 1: a single-layer texture (the foam), layer 0 only; 0: the updated cascades' layers
    single_layer: u32,
    // 2: displacement and derivatives (workgroup z = 2 × slot + texture); 1: the foam
    textures: u32,
    // the continuation slot of texture 0, layer 0
    tail_slot: u32,
}

// One entry of the baseline FFT's butterfly table (src/fft.rs `butterfly_table`).
struct Butterfly {
    twiddle: vec2<f32>,
    a: u32,
    b: u32,
}

// One stage of the baseline FFT (`GpuRadixStage`).
struct RadixStage {
    // 0..log₂N
    stage: u32,
    // 0: along x (rows), 1: along z (columns)
    axis: u32,
}

const TAU: f32 = 6.283185307179586;
const N: u32 = #{FFT_SIZE}u;
const HALF_N: u32 = #{FFT_SIZE}u / 2u;

// Signed frequency index of FFT bin i: 0..N/2-1, then -N/2..-1.
fn signed_index(i: u32) -> i32 {
    return select(i32(i) - i32(N), i32(i), i < HALF_N);
}

// Index of element (x, y) of cascade c, packed field f, in the FFT buffer.
fn fft_index(c: u32, f: u32, x: u32, y: u32) -> u32 {
    return ((c * 4u + f) * N + y) * N + x;
}

// Index of texel (x, y) of cascade c in a per-texel buffer.
fn texel_index(c: u32, x: u32, y: u32) -> u32 {
    return (c * N + y) * N + x;
}

fn complex_mul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}
