// Foam pass: foam from the folding of the drawn surface, on one grid over the first cascade's
// tile (src/foam.rs is its CPU mirror, `summed_jacobian` and `OceanFoamStep`).
//
// Reads every cascade's displacement derivatives (all mips, after the mips pass) and writes mip
// 0 of the single-layer foam texture, (foam coverage in [0, 1], J of the summed surface, 0, 0),
// and the coverage in `foam_state`. At foam texel (i, j), world x = (i, j) · L₀/N_f; each
// cascade is sampled by hand-made trilinear filtering (`bevy_ocean::sampling`: exact f32
// arithmetic, as the CPU mirror) at uv = x/L_c + ½/N and the level `params.foam_lods[c]` whose
// texel is a foam texel's, so waves shorter than a foam texel are averaged out; then
// J = (1 + ΣDxx)(1 + ΣDzz) − (ΣDxz)² (written), J₁ the same of the sums over λ (the physical
// surface's, λ = 1), and foam ← foam · e^{−ζΔt} + gain · max(0, T − J₁) with
// gain = (G/ζ)(1 − e^{−ζΔt}), clamped to [0, 1]: exact for a constant J over the step, the same
// at any frame rate. With foam off (the one clearing step) coverage and state are set to 0.

#import bevy_ocean::types::N
#import bevy_ocean::bindings::{
    params, frame, foam_state, foam, sampled_displacement, sampled_derivatives,
}
#import bevy_ocean::sampling::{texture_coordinate, trilinear}

// The Jacobian (1 + xx)(1 + zz) − xz² of a surface from its derivative sums.
fn jacobian_of(xx: f32, zz: f32, xz: f32) -> f32 {
    return (1.0 + xx) * (1.0 + zz) - xz * xz;
}

@compute @workgroup_size(#{TEXEL_WORKGROUP_SIZE}, #{TEXEL_WORKGROUP_SIZE}, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = params.foam_size;
    if id.x >= size || id.y >= size {
        return;
    }
    let x = vec2<f32>(id.xy) * (params.cascades[0].tile_length / f32(size));
    var xx = 0.0;
    var zz = 0.0;
    var xz = 0.0;
    for (var c = 0u; c < params.cascade_count; c++) {
        let uv = texture_coordinate(x, params.cascades[c].tile_length, f32(N));
        let lod = params.foam_lods[c];
        let d = trilinear(sampled_derivatives, uv, c, lod);
        xx += d.z;
        zz += d.w;
        xz += trilinear(sampled_displacement, uv, c, lod).w;
    }
    let jacobian = jacobian_of(xx, zz, xz);
    let at = id.y * size + id.x;
    var coverage = 0.0;
    if frame.foam_enabled != 0u {
        // Foam grows from the physical surface's Jacobian (λ = 1): the choppiness changes the
        // look, not how much of the sea breaks (foam::breaking_jacobian). No displacement at
        // λ = 0: no foam.
        var breaking = 1.0;
        if frame.choppiness > 0.0 {
            let inverse = 1.0 / frame.choppiness;
            breaking = jacobian_of(xx * inverse, zz * inverse, xz * inverse);
        }
        let grown = frame.foam_gain * max(0.0, frame.foam_threshold - breaking);
        coverage = clamp(foam_state[at] * frame.foam_retain + grown, 0.0, 1.0);
    }
    foam_state[at] = coverage;
    textureStore(foam, vec2<i32>(id.xy), 0, vec4(coverage, jacobian, 0.0, 0.0));
}
