// Sampling of the simulation's output textures (`OceanImages` in src/sim/images.rs): where a
// texture holds a world point, and filtering by hand with textureLoad and f32 arithmetic. Shared
// by the foam pass (src/sim/foam.wgsl) and the ocean surface (src/material/surface.wgsl).
// Import-only library, no shader defs; registered by the simulation plugin (src/sim/mod.rs).
//
// CPU mirrors: `texture_coordinate` is `query::texture_coordinate`; `bilinear` and `trilinear`
// are `foam::MipChain::bilinear` and `trilinear`, operation for operation.

#define_import_path bevy_ocean::sampling

// Where a texture of `size` texels per side over a tile of side `tile` (m) holds world point `x`
// (m): texel i holds the field at x = i·L/size and texel centres are at (i + ½)/size, so the
// coordinate is x/L + ½/size; box-filtered mips keep that mapping at every level.
fn texture_coordinate(x: vec2<f32>, tile: f32, size: f32) -> vec2<f32> {
    return x / tile + vec2(0.5 / size);
}

// Bilinear sample of mip `level` of layer `layer` at `uv` (repeating).
fn bilinear(t: texture_2d_array<f32>, uv: vec2<f32>, layer: u32, level: u32) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t, level));
    let p = fract(uv) * vec2<f32>(size) - 0.5;
    let base = floor(p);
    let f = p - base;
    let i0 = (vec2<i32>(base) + size) % size;
    let i1 = (i0 + 1) % size;
    let a = textureLoad(t, vec2(i0.x, i0.y), layer, level);
    let b = textureLoad(t, vec2(i1.x, i0.y), layer, level);
    let c = textureLoad(t, vec2(i0.x, i1.y), layer, level);
    let d = textureLoad(t, vec2(i1.x, i1.y), layer, level);
    let top = a + (b - a) * f.x;
    let bottom = c + (d - c) * f.x;
    return top + (bottom - top) * f.y;
}

// Trilinear sample at mip `lod` (clamped to the chain), for a `lod` that is the same for every
// invocation (the foam pass: one level per cascade).
fn trilinear(t: texture_2d_array<f32>, uv: vec2<f32>, layer: u32, lod: f32) -> vec4<f32> {
    let top = f32(textureNumLevels(t) - 1u);
    let l = clamp(lod, 0.0, top);
    let l0 = floor(l);
    let w = l - l0;
    let a = bilinear(t, uv, layer, u32(l0));
    if w == 0.0 {
        return a;
    }
    return a + (bilinear(t, uv, layer, min(u32(l0) + 1u, u32(top))) - a) * w;
}

// Trilinear sample at mip `lod` (clamped to the chain), for a `lod` that differs between
// invocations (the surface's vertices): every mip level is read with a level index that is the
// same for every invocation (the loop counter). With hardware filtering, or a level that differs
// between the vertices a GPU shades together, llvmpipe returns batch-dependent values for the
// same vertex, which opens cracks between triangles.
fn trilinear_any_lod(t: texture_2d_array<f32>, uv: vec2<f32>, layer: u32, lod: f32) -> vec4<f32> {
    let levels = textureNumLevels(t);
    let l = clamp(lod, 0.0, f32(levels - 1u));
    let l0 = u32(floor(l));
    let l1 = min(l0 + 1u, levels - 1u);
    let w = l - floor(l);
    var out = vec4<f32>(0.0);
    for (var m = 0u; m < levels; m += 1u) {
        if m == l0 {
            out += (1.0 - w) * bilinear(t, uv, layer, m);
        }
        if m == l1 {
            out += w * bilinear(t, uv, layer, m);
        }
    }
    return out;
}
