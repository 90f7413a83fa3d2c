// Mips pass: the mip chains of the simulation textures (the dispatch plan is src/sim/mips.rs).
//
// A dispatch writes levels s .. s + mip_group.levels − 1 (s ≥ 1) of one texture set from level
// s − 1: both textures of every updated cascade (workgroup z = 2 × slot + texture, slot
// indexing `frame.cascade_list`), or layer 0 of the single-layer foam texture. A TILE×TILE
// workgroup reads one BLOCK×BLOCK block of level s − 1 (4×4 texels per invocation) once and
// writes, from registers and workgroup memory,
// - level s: 2×2 texels per invocation, the box filter of its 4×4;
// - level s + 1: one texel per invocation, the mean of those 2×2;
// - levels s + 2 .. s + 5: 8×8, 4×4, 2×2 and 1×1 texels per workgroup, reduced in `tile`.
// A dispatch of more levels continues in the last workgroup of each layer to finish (in the
// manner of AMD's FidelityFX single-pass downsampler): every workgroup stores its level-(s + 5)
// texel in `mip_tail` as u32 atomics (coherent across workgroups on every backend), a storage
// barrier (device scope) orders those stores before its atomic increment of the layer's
// counter, and the workgroup whose increment completes the count reads every block's texel (at
// most TILE×TILE, one per invocation), resets the counter for the next dispatch, and reduces
// them to the remaining levels.
//
// Level m texel (x, y) is the mean of the 2×2 texels (2x..2x+1, 2y..2y+1) of level m − 1,
// computed in f32 from the unrounded level below (each stored level is one rounding of the box
// filter of level s − 1): exact for the linear fields (displacement, slopes, derivatives), so
// far water shows their average, and the mean foam coverage.

#import bevy_ocean::bindings::{frame, mip_group, mip_source_a, mip_source_b, mip_tail}

#ifdef FULL_PRECISION
alias MipTarget = texture_storage_2d_array<rgba32float, write>;
#else
alias MipTarget = texture_storage_2d_array<rgba16float, write>;
#endif
// Level j of the dispatch (j = 0 is level s) of texture A and B.
@group(0) @binding(#{BINDING_MIP_A_0}) var mip_a_0: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_0}) var mip_b_0: MipTarget;
#if MIP_LEVELS_PER_DISPATCH > 1
@group(0) @binding(#{BINDING_MIP_A_1}) var mip_a_1: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_1}) var mip_b_1: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 2
@group(0) @binding(#{BINDING_MIP_A_2}) var mip_a_2: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_2}) var mip_b_2: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 3
@group(0) @binding(#{BINDING_MIP_A_3}) var mip_a_3: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_3}) var mip_b_3: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 4
@group(0) @binding(#{BINDING_MIP_A_4}) var mip_a_4: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_4}) var mip_b_4: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 5
@group(0) @binding(#{BINDING_MIP_A_5}) var mip_a_5: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_5}) var mip_b_5: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 6
@group(0) @binding(#{BINDING_MIP_A_6}) var mip_a_6: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_6}) var mip_b_6: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 7
@group(0) @binding(#{BINDING_MIP_A_7}) var mip_a_7: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_7}) var mip_b_7: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 8
@group(0) @binding(#{BINDING_MIP_A_8}) var mip_a_8: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_8}) var mip_b_8: MipTarget;
#endif
#if MIP_LEVELS_PER_DISPATCH > 9
@group(0) @binding(#{BINDING_MIP_A_9}) var mip_a_9: MipTarget;
@group(0) @binding(#{BINDING_MIP_B_9}) var mip_b_9: MipTarget;
#endif

const TILE: u32 = #{MIP_TILE}u;
const BLOCK: u32 = #{MIP_BLOCK}u;
// Levels a workgroup writes from its block.
const BLOCK_LEVELS: u32 = #{MIP_LEVELS_PER_BLOCK}u;
const TAIL_SLOTS: u32 = #{MIP_TAIL_SLOTS}u;
const TAIL_TEXELS: u32 = #{MIP_TAIL_TEXELS}u;
const MAX_CASCADES: u32 = #{MAX_CASCADES}u;

var<workgroup> tile: array<vec4<f32>, #{MIP_TAIL_TEXELS}>;
var<workgroup> is_last: u32;

fn load(t: u32, texel: vec2<u32>, layer: i32) -> vec4<f32> {
    if t == 0u {
        return textureLoad(mip_source_a, vec2<i32>(texel), layer, 0);
    }
    return textureLoad(mip_source_b, vec2<i32>(texel), layer, 0);
}

// The mean of the source's 2×2 texels from `texel` (even coordinates).
fn box_filter(t: u32, texel: vec2<u32>, layer: i32) -> vec4<f32> {
    return 0.25 * (load(t, texel, layer) + load(t, texel + vec2(1u, 0u), layer)
        + load(t, texel + vec2(0u, 1u), layer) + load(t, texel + vec2(1u, 1u), layer));
}

// Stores texel `texel` of level j of the dispatch, texture t.
fn store(t: u32, j: u32, texel: vec2<u32>, layer: i32, value: vec4<f32>) {
    let p = vec2<i32>(texel);
    if t == 0u {
        switch j {
            case 0u: { textureStore(mip_a_0, p, layer, value); }
#if MIP_LEVELS_PER_DISPATCH > 1
            case 1u: { textureStore(mip_a_1, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 2
            case 2u: { textureStore(mip_a_2, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 3
            case 3u: { textureStore(mip_a_3, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 4
            case 4u: { textureStore(mip_a_4, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 5
            case 5u: { textureStore(mip_a_5, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 6
            case 6u: { textureStore(mip_a_6, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 7
            case 7u: { textureStore(mip_a_7, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 8
            case 8u: { textureStore(mip_a_8, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 9
            case 9u: { textureStore(mip_a_9, p, layer, value); }
#endif
            default: {}
        }
    } else {
        switch j {
            case 0u: { textureStore(mip_b_0, p, layer, value); }
#if MIP_LEVELS_PER_DISPATCH > 1
            case 1u: { textureStore(mip_b_1, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 2
            case 2u: { textureStore(mip_b_2, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 3
            case 3u: { textureStore(mip_b_3, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 4
            case 4u: { textureStore(mip_b_4, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 5
            case 5u: { textureStore(mip_b_5, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 6
            case 6u: { textureStore(mip_b_6, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 7
            case 7u: { textureStore(mip_b_7, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 8
            case 8u: { textureStore(mip_b_8, p, layer, value); }
#endif
#if MIP_LEVELS_PER_DISPATCH > 9
            case 9u: { textureStore(mip_b_9, p, layer, value); }
#endif
            default: {}
        }
    }
}

// Stores level j's texel when the dispatch writes level j and the level has that texel
// (level j is (size >> (j + 1))² texels).
fn store_if_written(t: u32, j: u32, texel: vec2<u32>, layer: i32, value: vec4<f32>) {
    let side = mip_group.size >> (j + 1u);
    if j < mip_group.levels && all(texel < vec2(side)) {
        store(t, j, texel, layer, value);
    }
}

// Mean of the 2×2 entries of `tile` at (2x, 2y) (rows of TILE).
fn reduce(x: u32, y: u32) -> vec4<f32> {
    let base = 2u * y * TILE + 2u * x;
    return 0.25 * (tile[base] + tile[base + 1u] + tile[base + TILE] + tile[base + TILE + 1u]);
}

// Reduces the span×span entries of `tile`, texels origin·span + (x, y) of level j0, to the
// levels above it that the dispatch writes, down to one texel; every invocation calls it.
fn reduce_levels(t: u32, layer: i32, j0: u32, span: u32, origin: vec2<u32>, local: vec2<u32>) {
    var k = 1u;
    loop {
        let part = span >> k;
        let j = j0 + k;
        if part == 0u || j >= mip_group.levels {
            break;
        }
        let inside = all(local < vec2(part));
        var value = vec4(0.0);
        if inside {
            value = reduce(local.x, local.y);
        }
        workgroupBarrier();
        if inside {
            tile[local.y * TILE + local.x] = value;
            store_if_written(t, j, origin * part + local, layer, value);
        }
        workgroupBarrier();
        k++;
    }
}

@compute @workgroup_size(#{MIP_TILE}, #{MIP_TILE}, 1)
fn main(
    @builtin(local_invocation_id) local_id: vec3<u32>,
    @builtin(local_invocation_index) index: u32,
    @builtin(workgroup_id) group: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
) {
    // Workgroup-uniform: the whole workgroup leaves, no barrier is skipped by part of it.
    let t = group.z % mip_group.textures;
    let slot = group.z / mip_group.textures;
    var layer = 0;
    if mip_group.single_layer != 0u {
        if slot > 0u {
            return;
        }
    } else {
        if slot >= frame.update_count {
            return;
        }
        layer = i32(frame.cascade_list[slot]);
    }
    let size = mip_group.size;
    let local = local_id.xy;

    // Levels s and s + 1 from the invocation's 4×4 source texels.
    let base = group.xy * BLOCK + 4u * local;
    var sum = vec4(0.0);
    for (var q = 0u; q < 4u; q++) {
        let source = base + 2u * vec2(q & 1u, q >> 1u);
        if all(source < vec2(size)) {
            let value = box_filter(t, source, layer);
            store_if_written(t, 0u, source / 2u, layer, value);
            sum += value;
        }
    }
    let mean = 0.25 * sum;
    store_if_written(t, 1u, group.xy * TILE + local, layer, mean);
    tile[local.y * TILE + local.x] = mean;
    workgroupBarrier();
    // Levels s + 2 .. s + 5.
    reduce_levels(t, layer, 1u, TILE, group.xy, local);
    if mip_group.levels <= BLOCK_LEVELS {
        return;
    }

    // The continuation: the last workgroup of the layer writes levels s + 6 and up.
    let tail = mip_group.tail_slot + t * MAX_CASCADES + u32(layer);
    let blocks = groups.x * groups.y;
    if index == 0u {
        let top = tile[0];
        let at = TAIL_SLOTS + (tail * TAIL_TEXELS + group.y * groups.x + group.x) * 4u;
        atomicStore(&mip_tail[at], bitcast<u32>(top.x));
        atomicStore(&mip_tail[at + 1u], bitcast<u32>(top.y));
        atomicStore(&mip_tail[at + 2u], bitcast<u32>(top.z));
        atomicStore(&mip_tail[at + 3u], bitcast<u32>(top.w));
    }
    storageBarrier();
    if index == 0u {
        is_last = u32(atomicAdd(&mip_tail[tail], 1u) == blocks - 1u);
    }
    if workgroupUniformLoad(&is_last) == 0u {
        return;
    }
    storageBarrier();
    if index == 0u {
        atomicStore(&mip_tail[tail], 0u);
    }
    let span = groups.x;
    var top = vec4(0.0);
    if all(local < vec2(span)) {
        let at = TAIL_SLOTS + (tail * TAIL_TEXELS + local.y * span + local.x) * 4u;
        top = vec4(
            bitcast<f32>(atomicLoad(&mip_tail[at])),
            bitcast<f32>(atomicLoad(&mip_tail[at + 1u])),
            bitcast<f32>(atomicLoad(&mip_tail[at + 2u])),
            bitcast<f32>(atomicLoad(&mip_tail[at + 3u])),
        );
    }
    tile[local.y * TILE + local.x] = top;
    workgroupBarrier();
    reduce_levels(t, layer, BLOCK_LEVELS - 1u, span, vec2(0u), local);
}
