// Assembly pass: the textures materials sample, from the transformed fields.
//
// Reads the four packed fields of texel (x, z) of cascade c (fft.wgsl) and writes mip 0 of two
// 2D-array textures, layer c, rgba32float (FULL_PRECISION) or rgba16float (layout documented on
// `OceanImages`):
// - displacement: (λ D_x, h, λ D_z, λ ∂D_x/∂z), m;
// - derivatives:  (∂h/∂x, ∂h/∂z, λ ∂D_x/∂x, λ ∂D_z/∂z).
// Only the cascades of `frame.cascade_list` (workgroup z indexes it). Foam follows the Jacobian
// of the summed cascades, after the mips (foam.wgsl).

#import bevy_ocean::types::{N, fft_index}
#import bevy_ocean::bindings::{frame, fields, displacement, derivatives}

@compute @workgroup_size(#{TEXEL_WORKGROUP_SIZE}, #{TEXEL_WORKGROUP_SIZE}, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= N || id.y >= N || id.z >= frame.update_count {
        return;
    }
    // Workgroup z indexes the cascades this step updates.
    let c = frame.cascade_list[id.z];
    let lambda = frame.choppiness;
    // Fields that were not transformed this step are zero (e.g. no displacement at λ = 0).
    var packed = array<vec2<f32>, 4>(vec2(0.0), vec2(0.0), vec2(0.0), vec2(0.0));
    for (var f = 0u; f < frame.field_count; f++) {
        packed[f] = fields[fft_index(c, f, id.x, id.y)];
    }
    let height = packed[0].x;
    let dx_dz = lambda * packed[0].y;
    let slope = packed[1];
    let displacement_xz = lambda * packed[2];
    let dx_dx = lambda * packed[3].x;
    let dz_dz = lambda * packed[3].y;

    let texel = vec2<i32>(id.xy);
    let layer = i32(c);
    textureStore(displacement, texel, layer, vec4(displacement_xz.x, height, displacement_xz.y, dx_dz));
    textureStore(derivatives, texel, layer, vec4(slope, dx_dx, dz_dz));
}
