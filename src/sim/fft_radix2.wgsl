// Baseline FFT pass: the multi-pass radix-2 FFT with a butterfly table, one dispatch per stage
// per axis, as most GPU FFT oceans do. Selected by `OceanSettings::fft_algorithm =
// Radix2Baseline`; it exists so the gain of the Stockham kernel (fft.wgsl) is measured, not
// claimed. Produces the same packed fields in `fields`.
//
// - `evolve` (dispatch N/8 × N/8 × fields·updated cascades): the packed spectra into `fields`;
// - `butterfly` (the same grid, 2 log₂N dispatches): one stage along the axis of `stage`,
//   `destination[i] = source[a] + w · source[b]` with (w, a, b) from src/fft.rs `butterfly_table`.
//   Stages ping-pong between `fields` and a scratch buffer; the count is even, so the result
//   ends in `fields`.

#import bevy_ocean::types::{N, fft_index, complex_mul}
#import bevy_ocean::bindings::{frame, butterflies, radix2_source, radix2_target, radix2_stage}
#import bevy_ocean::evolve::{evolved_amplitude, wave_vector, packed_field}

@compute @workgroup_size(#{TEXEL_WORKGROUP_SIZE}, #{TEXEL_WORKGROUP_SIZE}, 1)
fn evolve(@builtin(global_invocation_id) id: vec3<u32>) {
    let f = id.z % frame.field_count;
    let slot = id.z / frame.field_count;
    if id.x >= N || id.y >= N || slot >= frame.update_count {
        return;
    }
    let c = frame.cascade_list[slot];
    let h = evolved_amplitude(c, id.x, id.y);
    radix2_target[fft_index(c, f, id.x, id.y)] = packed_field(f, h, wave_vector(c, id.x, id.y));
}

@compute @workgroup_size(#{TEXEL_WORKGROUP_SIZE}, #{TEXEL_WORKGROUP_SIZE}, 1)
fn butterfly(@builtin(global_invocation_id) id: vec3<u32>) {
    let f = id.z % frame.field_count;
    let slot = id.z / frame.field_count;
    if id.x >= N || id.y >= N || slot >= frame.update_count {
        return;
    }
    let c = frame.cascade_list[slot];
    if radix2_stage.axis == 0u {
        let fly = butterflies[radix2_stage.stage * N + id.x];
        radix2_target[fft_index(c, f, id.x, id.y)] = radix2_source[fft_index(c, f, fly.a, id.y)]
            + complex_mul(fly.twiddle, radix2_source[fft_index(c, f, fly.b, id.y)]);
    } else {
        let fly = butterflies[radix2_stage.stage * N + id.y];
        radix2_target[fft_index(c, f, id.x, id.y)] = radix2_source[fft_index(c, f, id.x, fly.a)]
            + complex_mul(fly.twiddle, radix2_source[fft_index(c, f, id.x, fly.b)]);
    }
}
