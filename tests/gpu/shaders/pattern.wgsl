// Test fixture: writes a known pattern into every texel of every layer of two storage texture
// arrays, one rgba32float and one rgba16float. WORKGROUP_SIZE comes from Rust as a shader def.

struct PatternParams {
    // Simulated seconds since startup, from the main world's `Time`.
    elapsed: f32,
    // Frames stepped so far.
    frame: u32,
}

@group(0) @binding(0) var out_f32: texture_storage_2d_array<rgba32float, write>;
@group(0) @binding(1) var out_f16: texture_storage_2d_array<rgba16float, write>;
@group(0) @binding(2) var<uniform> params: PatternParams;

@compute @workgroup_size(#{WORKGROUP_SIZE}, #{WORKGROUP_SIZE}, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(out_f32);
    if id.x >= size.x || id.y >= size.y || id.z >= textureNumLayers(out_f32) {
        return;
    }
    let x = f32(id.x);
    let y = f32(id.y);
    let layer = f32(id.z);
    textureStore(out_f32, id.xy, id.z, vec4(x + 100.0 * y, layer, params.elapsed, f32(params.frame)));
    // Every value is exactly representable in binary16.
    textureStore(out_f16, id.xy, id.z, vec4(0.125 * x, 0.125 * y, layer + 0.5, -1.0 - x - y));
}
