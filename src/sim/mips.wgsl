// Mip pass: three levels of the mip chain of one simulation texture per dispatch, every
// updated layer.
//
// A dispatch of group g writes levels s, s + 1, s + 2 (s = 3g + 1; fewer at the end of the
// chain, `mip_group.levels`) from level s − 1: each 8×8 workgroup box-filters 8×8 texels of
// level s from the 16×16 below them, then reduces those in workgroup memory to 4×4 texels of
// level s + 1 and 2×2 of level s + 2. Level m texel (x, y) = mean of the 2×2 texels
// (2x..2x+1, 2y..2y+1) of level m − 1: a box filter, exact for the linear fields
// (displacement, slopes, derivatives) so far water shows their average, and the mean foam
// coverage. Three levels per dispatch read every level but every third once only, and need a
// third of the dependent dispatches of one level per dispatch.
//
// Only the cascades this step updated (`frame.cascade_list`, workgroup z indexes it), or layer 0
// of the single-layer foam texture (`mip_group.single_layer`), dispatched by the foam pass.

#import bevy_ocean::bindings::{frame, mip_group, mip_source, mip_level_a, mip_level_b, mip_level_c}

const TILE: u32 = #{TEXEL_WORKGROUP_SIZE}u;

var<workgroup> tile: array<vec4<f32>, #{TEXEL_WORKGROUP_SIZE} * #{TEXEL_WORKGROUP_SIZE}>;

// Mean of the 2×2 entries of `tile` at (2x, 2y) (row length TILE).
fn reduce(x: u32, y: u32) -> vec4<f32> {
    let base = 2u * y * TILE + 2u * x;
    return 0.25 * (tile[base] + tile[base + 1u] + tile[base + TILE] + tile[base + TILE + 1u]);
}

@compute @workgroup_size(#{TEXEL_WORKGROUP_SIZE}, #{TEXEL_WORKGROUP_SIZE}, 1)
fn main(
    @builtin(global_invocation_id) id: vec3<u32>,
    @builtin(local_invocation_id) local: vec3<u32>,
    @builtin(workgroup_id) group: vec3<u32>,
) {
    // Workgroup-uniform: the whole workgroup leaves, no barrier is skipped by part of it.
    var layer = 0;
    if mip_group.single_layer != 0u {
        if group.z > 0u {
            return;
        }
    } else {
        if group.z >= frame.update_count {
            return;
        }
        layer = i32(frame.cascade_list[group.z]);
    }
    let size = mip_group.size;

    // Level s.
    var value = vec4(0.0);
    if id.x < size && id.y < size {
        let base = vec2<i32>(id.xy) * 2;
        value = 0.25 * (textureLoad(mip_source, base, layer, 0)
            + textureLoad(mip_source, base + vec2(1, 0), layer, 0)
            + textureLoad(mip_source, base + vec2(0, 1), layer, 0)
            + textureLoad(mip_source, base + vec2(1, 1), layer, 0));
        textureStore(mip_level_a, vec2<i32>(id.xy), layer, value);
    }
    if mip_group.levels < 2u {
        return;
    }
    tile[local.y * TILE + local.x] = value;
    workgroupBarrier();

    // Level s + 1: 4×4 texels per workgroup.
    let half = TILE / 2u;
    var reduced = vec4(0.0);
    let in_b = local.x < half && local.y < half;
    if in_b {
        reduced = reduce(local.x, local.y);
        let texel = group.xy * half + local.xy;
        if texel.x < size / 2u && texel.y < size / 2u {
            textureStore(mip_level_b, vec2<i32>(texel), layer, reduced);
        }
    }
    if mip_group.levels < 3u {
        return;
    }
    workgroupBarrier();
    if in_b {
        tile[local.y * TILE + local.x] = reduced;
    }
    workgroupBarrier();

    // Level s + 2: 2×2 texels per workgroup.
    let quarter = TILE / 4u;
    if local.x < quarter && local.y < quarter {
        let texel = group.xy * quarter + local.xy;
        if texel.x < size / 4u && texel.y < size / 4u {
            textureStore(mip_level_c, vec2<i32>(texel), layer, reduce(local.x, local.y));
        }
    }
}
