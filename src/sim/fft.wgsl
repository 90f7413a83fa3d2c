// FFT passes: the spatial fields of every cascade by a 2D inverse FFT of the evolved spectrum,
// and the output textures.
//
// Two entry points, one dispatch each, LINES lines (rows or columns) of one cascade per
// workgroup, N/8 invocations per line:
// - `fft_rows` (dispatch N/LINES × updated cascades): evolves the spectrum of its rows in
//   registers, ĥ(k⃗, t) = h₀(k⃗) e^{−iφ} + conj(h₀(−k⃗)) e^{iφ}, φ exact from integer ticks (see
//   src/spectrum/phase.rs), builds the F packed fields A + iB, transforms them along x and
//   writes them texel-interleaved, `fields[((c·N + z)·N + x)·F + f]` (a texel's F fields are
//   one 8F-byte run, so the column pass reads whole memory sectors);
// - `fft_columns` (dispatch N/LINES × updated cascades): transforms the fields along z and
//   assembles mip 0 of the textures materials sample (layout documented on `OceanImages`):
//   displacement (λ D_x, h, λ D_z, λ ∂D_x/∂z) and derivatives (∂h/∂x, ∂h/∂z, λ ∂D_x/∂x,
//   λ ∂D_z/∂z), layer c. Fields beyond F (not transformed this step) are zero.
//
// Packed fields f (src/reference.rs, PACKED_FIELDS): 0 = h + i ∂D_x/∂z, 1 = ∂h/∂x + i ∂h/∂z,
// 2 = D_x + i D_z, 3 = ∂D_x/∂x + i ∂D_z/∂z; the first F (a pipeline per F), only for the
// cascades of `frame.cascade_list` (workgroup y indexes that list).
//
// The transform is the mixed-radix Stockham FFT of src/fft.rs (`stockham_inverse` is its CPU
// mirror; the module docs derive the indexing): each invocation holds elements t + e·N/8 of
// every field in registers, a stage does radix-r butterflies on them with f64-derived twiddles
// e^{+2πi m/N} loaded once for all fields, and between stages the elements cross workgroup
// memory (FIELD_CHUNK fields at a time, padded against bank conflicts).

#import bevy_ocean::types::{N, complex_mul}
#import bevy_ocean::bindings::{frame, twiddles, fields, displacement, derivatives}
#import bevy_ocean::evolve::{evolved_amplitude, wave_vector, packed_field}

// Elements per invocation and invocations per line.
const E: u32 = #{FFT_ELEMENTS}u;
const T: u32 = #{FFT_LINE_INVOCATIONS}u;
const LINES: u32 = #{FFT_LINES}u;
const F: u32 = #{FFT_FIELDS}u;
const FIELD_CHUNK: u32 = #{FFT_FIELD_CHUNK}u;
// Padded length of a line in workgroup memory (src/fft.rs `padded_index`).
const PADDED: u32 = #{FFT_PADDED}u;
const SQRT_HALF: f32 = 0.70710678118654752;

// The invocation's elements: field f, element e at v[f * E + e].
var<private> v: array<vec2<f32>, #{FFT_REGISTERS}>;

var<workgroup> scratch_re: array<f32, #{FFT_SCRATCH}>;
var<workgroup> scratch_im: array<f32, #{FFT_SCRATCH}>;

fn times_i(z: vec2<f32>) -> vec2<f32> {
    return vec2(-z.y, z.x);
}

fn padded(i: u32) -> u32 {
    return i + (i >> #{FFT_PAD_SHIFT}u);
}

// Inverse radix-2, -4 and -8 DFTs of the elements of butterfly i of field f (inputs at
// v[f·E + i + j·E/r], outputs in place), as src/fft.rs `small_inverse_dft`.
fn dft2(base: u32, stride: u32) {
    let a = v[base];
    let b = v[base + stride];
    v[base] = a + b;
    v[base + stride] = a - b;
}

fn dft4(base: u32, stride: u32) {
    let x0 = v[base];
    let x1 = v[base + stride];
    let x2 = v[base + 2u * stride];
    let x3 = v[base + 3u * stride];
    let a0 = x0 + x2;
    let a1 = x0 - x2;
    let a2 = x1 + x3;
    let a3 = times_i(x1 - x3);
    v[base] = a0 + a2;
    v[base + stride] = a1 + a3;
    v[base + 2u * stride] = a0 - a2;
    v[base + 3u * stride] = a1 - a3;
}

fn dft8(base: u32) {
    // stride 1: the one butterfly of a radix-8 stage holds all eight elements.
    let e0 = v[base] + v[base + 4u];
    let e1 = v[base] - v[base + 4u];
    let e2 = v[base + 2u] + v[base + 6u];
    let e3 = times_i(v[base + 2u] - v[base + 6u]);
    let o0 = v[base + 1u] + v[base + 5u];
    let o1 = v[base + 1u] - v[base + 5u];
    let o2 = v[base + 3u] + v[base + 7u];
    let o3 = times_i(v[base + 3u] - v[base + 7u]);
    let even = array(e0 + e2, e1 + e3, e0 - e2, e1 - e3);
    let odd = array(o0 + o2, o1 + o3, o0 - o2, o1 - o3);
    let w1 = vec2(odd[1].x - odd[1].y, odd[1].x + odd[1].y) * SQRT_HALF;
    let w2 = times_i(odd[2]);
    let w3 = vec2(-odd[3].x - odd[3].y, odd[3].x - odd[3].y) * SQRT_HALF;
    v[base] = even[0] + odd[0];
    v[base + 4u] = even[0] - odd[0];
    v[base + 1u] = even[1] + w1;
    v[base + 5u] = even[1] - w1;
    v[base + 2u] = even[2] + w2;
    v[base + 6u] = even[2] - w2;
    v[base + 3u] = even[3] + w3;
    v[base + 7u] = even[3] - w3;
}

// The butterflies of one stage of radix r and span p on every field, in registers: twiddles
// (loaded once per butterfly, for all fields), then the r-point DFTs in place.
fn butterflies(t: u32, r: u32, p: u32) {
    let count = E / r;
    for (var i = 0u; i < count; i++) {
        let k = (t + i * T) % p;
        if p > 1u {
            let step = k * (#{FFT_SIZE}u / (p * r));
            for (var j = 1u; j < r; j++) {
                let w = twiddles[j * step];
                for (var f = 0u; f < F; f++) {
                    let e = f * E + i + j * count;
                    v[e] = complex_mul(v[e], w);
                }
            }
        }
        for (var f = 0u; f < F; f++) {
            switch r {
                case 8u: {
                    dft8(f * E);
                }
                case 4u: {
                    dft4(f * E + i, count);
                }
                default: {
                    dft2(f * E + i, count);
                }
            }
        }
    }
}

// After a stage of radix r and span p: every element to its Stockham position in workgroup
// memory and back in natural order, FIELD_CHUNK fields at a time.
fn exchange(t: u32, line: u32, r: u32, p: u32) {
    let count = E / r;
    let base = line * PADDED;
    for (var first = 0u; first < F; first += FIELD_CHUNK) {
        for (var f = first; f < min(first + FIELD_CHUNK, F); f++) {
            let slot = (f - first) * LINES * PADDED + base;
            for (var i = 0u; i < count; i++) {
                let b = t + i * T;
                let k = b % p;
                for (var m = 0u; m < r; m++) {
                    let at = slot + padded((b - k) * r + k + m * p);
                    let value = v[f * E + i + m * count];
                    scratch_re[at] = value.x;
                    scratch_im[at] = value.y;
                }
            }
        }
        workgroupBarrier();
        for (var f = first; f < min(first + FIELD_CHUNK, F); f++) {
            let slot = (f - first) * LINES * PADDED + base;
            for (var e = 0u; e < E; e++) {
                let at = slot + padded(t + e * T);
                v[f * E + e] = vec2(scratch_re[at], scratch_im[at]);
            }
        }
        workgroupBarrier();
    }
}

// The whole inverse transform of the invocation's line: the stages of src/fft.rs `radices`,
// exchanging between them.
fn transform(t: u32, line: u32) {
    butterflies(t, #{FFT_RADIX_0}u, 1u);
#if FFT_STAGES >= 2
    exchange(t, line, #{FFT_RADIX_0}u, 1u);
    butterflies(t, #{FFT_RADIX_1}u, #{FFT_SPAN_1}u);
#endif
#if FFT_STAGES >= 3
    exchange(t, line, #{FFT_RADIX_1}u, #{FFT_SPAN_1}u);
    butterflies(t, #{FFT_RADIX_2}u, #{FFT_SPAN_2}u);
#endif
#if FFT_STAGES >= 4
    exchange(t, line, #{FFT_RADIX_2}u, #{FFT_SPAN_2}u);
    butterflies(t, #{FFT_RADIX_3}u, #{FFT_SPAN_3}u);
#endif
}

// Index of packed field f of texel (x, z) of cascade c in `fields` (texel-interleaved).
fn field_index(c: u32, x: u32, z: u32, f: u32) -> u32 {
    return ((c * N + z) * N + x) * F + f;
}

@compute @workgroup_size(#{FFT_INVOCATIONS}, 1, 1)
fn fft_rows(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(local_invocation_id) local_id: vec3<u32>,
) {
    // Invocations of a line are adjacent: its loads and stores are contiguous.
    let t = local_id.x % T;
    let line = local_id.x / T;
    let row = group.x * LINES + line;
    let c = frame.cascade_list[group.y];
    for (var e = 0u; e < E; e++) {
        let x = t + e * T;
        let h = evolved_amplitude(c, x, row);
        let k = wave_vector(c, x, row);
        for (var f = 0u; f < F; f++) {
            v[f * E + e] = packed_field(f, h, k);
        }
    }
    transform(t, line);
    for (var e = 0u; e < E; e++) {
        let x = t + e * T;
        for (var f = 0u; f < F; f++) {
            fields[field_index(c, x, row, f)] = v[f * E + e];
        }
    }
}

@compute @workgroup_size(#{FFT_INVOCATIONS}, 1, 1)
fn fft_columns(
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(local_invocation_id) local_id: vec3<u32>,
) {
    // Adjacent invocations take adjacent columns: a warp's loads are runs of LINES texels.
    let line = local_id.x % LINES;
    let t = local_id.x / LINES;
    let column = group.x * LINES + line;
    let c = frame.cascade_list[group.y];
    for (var e = 0u; e < E; e++) {
        let z = t + e * T;
        for (var f = 0u; f < F; f++) {
            v[f * E + e] = fields[field_index(c, column, z, f)];
        }
    }
    transform(t, line);
    let lambda = frame.choppiness;
    let layer = i32(c);
    for (var e = 0u; e < E; e++) {
        let z = t + e * T;
        var packed = array<vec2<f32>, 4>(vec2(0.0), vec2(0.0), vec2(0.0), vec2(0.0));
        for (var f = 0u; f < F; f++) {
            packed[f] = v[f * E + e];
        }
        let texel = vec2(i32(column), i32(z));
        let d = lambda * packed[2];
        textureStore(displacement, texel, layer, vec4(d.x, packed[0].x, d.y, lambda * packed[0].y));
        textureStore(derivatives, texel, layer, vec4(packed[1], lambda * packed[3]));
    }
}
