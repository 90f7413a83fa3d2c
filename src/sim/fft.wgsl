// FFT pass: the spatial fields of every cascade, by a 2D inverse FFT of the evolved spectrum.
//
// Two entry points, one dispatch each, one workgroup per line of one cascade:
// - `fft_rows` (dispatch N × updated cascades): evolves the spectrum of its row in registers,
//   ĥ(k⃗, t) = h₀(k⃗) e^{−iφ} + conj(h₀(−k⃗)) e^{iφ}, φ exact from integer ticks (see
//   src/spectrum/phase.rs), builds each packed field A + iB, transforms along x and writes
//   `fields[fft_index(c, f, x, row)]`;
// - `fft_columns` (dispatch N × updated cascades): transforms every packed field along z in place.
//
// Packed fields f (src/reference.rs, PACKED_FIELDS): 0 = h + i ∂D_x/∂z, 1 = ∂h/∂x + i ∂h/∂z,
// 2 = D_x + i D_z, 3 = ∂D_x/∂x + i ∂D_z/∂z. Only the first `frame.field_count` are computed,
// and only for the cascades of `frame.cascade_list` (workgroup y indexes that list).
//
// The transform is the radix-2 Stockham autosort FFT of src/fft.rs (`stockham_inverse`, its CPU
// mirror), in two ping-pong lines of workgroup memory, with f64-derived twiddles e^{+2πi m/N}.

#import bevy_ocean::types::{N, HALF_N, fft_index, complex_mul}
#import bevy_ocean::bindings::{frame, twiddles, fields}
#import bevy_ocean::evolve::{evolved_amplitude, wave_vector, packed_field}

const WORKGROUP: u32 = #{FFT_WORKGROUP_SIZE}u;
const LOG2_N: u32 = #{LOG2_FFT_SIZE}u;
// Elements of a line each invocation owns.
const PER_INVOCATION: u32 = #{FFT_SIZE}u / #{FFT_WORKGROUP_SIZE}u;

var<workgroup> line_a: array<vec2<f32>, #{FFT_SIZE}>;
var<workgroup> line_b: array<vec2<f32>, #{FFT_SIZE}>;

// Inverse FFT of `line_a`; the result is in `line_a` when log₂N is even, else in `line_b`.
fn transform_line(local: u32) {
    for (var stage = 0u; stage < LOG2_N; stage++) {
        let p = 1u << stage;
        let even = (stage & 1u) == 0u;
        for (var t = local; t < HALF_N; t += WORKGROUP) {
            let k = t & (p - 1u);
            let w = twiddles[k * (HALF_N >> stage)];
            var a: vec2<f32>;
            var b: vec2<f32>;
            if even {
                a = line_a[t];
                b = line_a[t + HALF_N];
            } else {
                a = line_b[t];
                b = line_b[t + HALF_N];
            }
            b = complex_mul(b, w);
            let out = 2u * t - k;
            if even {
                line_b[out] = a + b;
                line_b[out + p] = a - b;
            } else {
                line_a[out] = a + b;
                line_a[out + p] = a - b;
            }
        }
        workgroupBarrier();
    }
}

fn result(i: u32) -> vec2<f32> {
    if (LOG2_N & 1u) == 0u {
        return line_a[i];
    }
    return line_b[i];
}

@compute @workgroup_size(#{FFT_WORKGROUP_SIZE}, 1, 1)
fn fft_rows(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(local_invocation_id) local_id: vec3<u32>,
) {
    let row = group.x;
    let c = frame.cascade_list[group.y];
    let local = local_id.x;

    // Evolve the invocation's bins once; keep ĥ and k⃗ in registers for every field.
    var h: array<vec2<f32>, PER_INVOCATION>;
    var k: array<vec2<f32>, PER_INVOCATION>;
    for (var e = 0u; e < PER_INVOCATION; e++) {
        let x = local + e * WORKGROUP;
        h[e] = evolved_amplitude(c, x, row);
        k[e] = wave_vector(c, x, row);
    }

    for (var f = 0u; f < frame.field_count; f++) {
        for (var e = 0u; e < PER_INVOCATION; e++) {
            line_a[local + e * WORKGROUP] = packed_field(f, h[e], k[e]);
        }
        workgroupBarrier();
        transform_line(local);
        for (var e = 0u; e < PER_INVOCATION; e++) {
            let x = local + e * WORKGROUP;
            fields[fft_index(c, f, x, row)] = result(x);
        }
        // line_a is refilled by the next field only after every invocation read its result.
        workgroupBarrier();
    }
}

@compute @workgroup_size(#{FFT_WORKGROUP_SIZE}, 1, 1)
fn fft_columns(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(local_invocation_id) local_id: vec3<u32>,
) {
    let column = group.x;
    let c = frame.cascade_list[group.y];
    let local = local_id.x;
    for (var f = 0u; f < frame.field_count; f++) {
        for (var e = 0u; e < PER_INVOCATION; e++) {
            let y = local + e * WORKGROUP;
            line_a[y] = fields[fft_index(c, f, column, y)];
        }
        workgroupBarrier();
        transform_line(local);
        for (var e = 0u; e < PER_INVOCATION; e++) {
            let y = local + e * WORKGROUP;
            fields[fft_index(c, f, column, y)] = result(y);
        }
        workgroupBarrier();
    }
}
