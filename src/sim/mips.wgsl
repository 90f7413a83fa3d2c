// Mip pass: one level of the mip chain of the three simulation textures, every layer.
//
// Level m texel (x, y) = mean of the 2×2 texels (2x..2x+1, 2y..2y+1) of level m − 1: a box
// filter, exact for the linear fields (displacement, slopes, derivatives) so far water
// shows their average, and the mean foam coverage. Dispatched once per level ≥ 1.

@group(0) @binding(0) var source_displacement: texture_2d_array<f32>;
@group(0) @binding(1) var source_derivatives: texture_2d_array<f32>;
@group(0) @binding(2) var source_foam: texture_2d_array<f32>;
#ifdef FULL_PRECISION
@group(0) @binding(3) var displacement: texture_storage_2d_array<rgba32float, write>;
#else
@group(0) @binding(3) var displacement: texture_storage_2d_array<rgba16float, write>;
#endif
#ifdef FULL_PRECISION
@group(0) @binding(4) var derivatives: texture_storage_2d_array<rgba32float, write>;
#else
@group(0) @binding(4) var derivatives: texture_storage_2d_array<rgba16float, write>;
#endif
#ifdef FULL_PRECISION
@group(0) @binding(5) var foam: texture_storage_2d_array<rgba32float, write>;
#else
@group(0) @binding(5) var foam: texture_storage_2d_array<rgba16float, write>;
#endif

fn box(source: texture_2d_array<f32>, texel: vec2<i32>, layer: i32) -> vec4<f32> {
    let base = texel * 2;
    return 0.25 * (textureLoad(source, base, layer, 0)
        + textureLoad(source, base + vec2(1, 0), layer, 0)
        + textureLoad(source, base + vec2(0, 1), layer, 0)
        + textureLoad(source, base + vec2(1, 1), layer, 0));
}

@compute @workgroup_size(#{TEXEL_WORKGROUP_SIZE}, #{TEXEL_WORKGROUP_SIZE}, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(displacement);
    if id.x >= size.x || id.y >= size.y || id.z >= textureNumLayers(displacement) {
        return;
    }
    let texel = vec2<i32>(id.xy);
    let layer = i32(id.z);
    textureStore(displacement, texel, layer, box(source_displacement, texel, layer));
    textureStore(derivatives, texel, layer, box(source_derivatives, texel, layer));
    textureStore(foam, texel, layer, box(source_foam, texel, layer));
}
