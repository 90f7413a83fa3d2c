// The ocean surface's shared code: the material's bindings, the placement and displacement of
// the clipmap's vertices (mirrored by src/surface/clipmap.rs `place_vertex`), and the per-pixel
// sampling of every cascade (normal, foam, filtered-out slope variance). Import-only library;
// its constants come from Rust as shader defs (`surface_shader_defs`). Texture coordinates and
// filtering by hand come from the simulation's `bevy_ocean::sampling` (src/sim/sampling.wgsl).

#define_import_path bevy_ocean::surface

#import bevy_pbr::mesh_functions::get_world_from_local
#import bevy_ocean::sampling::{texture_coordinate, trilinear_any_lod}

// `GpuOceanMaterial` in src/material/mod.rs, field for field.
struct OceanMaterial {
    tile_lengths: vec4<f32>,
    anchor: vec4<f32>,
    phase_x: vec4<f32>,
    phase_z: vec4<f32>,
    ring_offsets: array<vec4<f32>, #{OCEAN_RING_OFFSET_VECTORS}>,
    finest_cell: f32,
    slope_variance: array<vec4<f32>, #{SLOPE_VARIANCE_LEVELS}>,
    scatter: vec4<f32>,
    bubbles: vec4<f32>,
    foam: vec4<f32>,
    sky_zenith: vec4<f32>,
    sky_horizon: vec4<f32>,
    cascade_count: u32,
    fft_size: f32,
    unresolved_slope_variance: f32,
    roughness_filter: f32,
    roughness: f32,
    normal_reflectance: f32,
    specular_model: u32,
    shininess: f32,
    view_scatter: f32,
    lambert_scatter: f32,
    bubble_scatter: f32,
    ambient_scatter: f32,
    foam_strength: f32,
    environment_intensity: f32,
    planet_radius: f32,
    displacement_lod_bias: f32,
    debug_view: u32,
}

@group(#{MATERIAL_BIND_GROUP}) @binding(100) var<uniform> material: OceanMaterial;
@group(#{MATERIAL_BIND_GROUP}) @binding(101) var displacement_texture: texture_2d_array<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(102) var surface_sampler: sampler;
@group(#{MATERIAL_BIND_GROUP}) @binding(103) var derivatives_texture: texture_2d_array<f32>;
@group(#{MATERIAL_BIND_GROUP}) @binding(104) var foam_texture: texture_2d_array<f32>;

struct SurfaceVertex {
    // Displaced world position, m.
    world_position: vec3<f32>,
    // Undisplaced position (x, z) relative to the placement's anchor, m: where the textures are
    // sampled (`cascade_coordinate`).
    lagrangian: vec2<f32>,
    // Height above sea level of the displaced point, m.
    wave_height: f32,
    // Unit normal of the surface filtered to the ring's cells (prepass normals).
    normal: vec3<f32>,
}

// Where cascade `i`'s textures (of `size` texels) hold the point `x` relative to the anchor: the
// anchor's tile phase plus the point's coordinate from the anchor, exact far from the origin
// (`OceanPlacement::tile_position` in src/material/placement.rs).
fn cascade_coordinate(x: vec2<f32>, i: u32, size: f32) -> vec2<f32> {
    let phase = vec2(material.phase_x[i], material.phase_z[i]);
    return phase + texture_coordinate(x, material.tile_lengths[i], size);
}

// Where the lattice of the ring of cell `spacing` lies relative to the anchor, m
// (`OceanPlacement::ring` and `lattice_offsets`).
fn ring_offset(spacing: f32) -> vec2<f32> {
    let ring = min(u32(max(round(log2(spacing / material.finest_cell)), 0.0)), 2u * #{OCEAN_RING_OFFSET_VECTORS}u - 1u);
    let pair = material.ring_offsets[ring / 2u];
    return select(pair.xy, pair.zw, ring % 2u == 1u);
}

// A clipmap vertex (`[x, cell side, z]`, m) around the followed camera, whose position is the
// mesh's translation (y: sea level): snapped to its ring's cells, displaced by every cascade at
// the mip whose texel matches the cell, and bent down by the planet's curvature. Positions are
// taken relative to the placement's anchor (near the camera, each ring's lattice offset from it
// known) so that they stay small and exact far from the world's origin (src/surface/origin.rs;
// CPU mirror `clipmap::place_vertex_on`).
fn place_vertex(local: vec3<f32>, instance_index: u32) -> SurfaceVertex {
    let surface = get_world_from_local(instance_index)[3].xyz;
    let anchor = material.anchor.xy;
    let camera = surface.xz - anchor;
    let spacing = local.y;
    let lattice = ring_offset(spacing);
    let origin = floor((camera - lattice) / spacing + 0.5) * spacing + lattice;
    let x0 = origin + local.xz;

    var displacement = vec3<f32>(0.0);
    var derivatives = vec4<f32>(0.0);
    var cross_term = 0.0;
    for (var i = 0u; i < material.cascade_count; i += 1u) {
        let tile = material.tile_lengths[i];
        let lod = max(log2(spacing * material.fft_size / tile) + material.displacement_lod_bias, 0.0);
        let uv = cascade_coordinate(x0, i, material.fft_size);
        // The lod differs between vertices: every level is read with a uniform index.
        let d = trilinear_any_lod(displacement_texture, uv, i, lod);
        displacement += d.xyz;
        cross_term += d.w;
        derivatives += trilinear_any_lod(derivatives_texture, uv, i, lod);
    }

    var drop = 0.0;
    if material.planet_radius > 0.0 {
        let d = x0 - camera;
        drop = dot(d, d) / (2.0 * material.planet_radius);
    }
    let world = anchor + x0;
    var out: SurfaceVertex;
    out.world_position = vec3(world.x + displacement.x, surface.y + displacement.y - drop, world.y + displacement.z);
    out.lagrangian = x0;
    out.wave_height = displacement.y;
    out.normal = surface_normal(derivatives, cross_term);
    return out;
}

// The unit normal of the displaced surface from the summed derivatives (∂h/∂x, ∂h/∂z, λ∂Dx/∂x,
// λ∂Dz/∂z) and λ∂Dx/∂z: the cross product of its tangents along z and x; the height field's
// normal where the surface folds (J < 0) or the input is not finite.
fn surface_normal(derivatives: vec4<f32>, cross_term: f32) -> vec3<f32> {
    let tangent_x = vec3(1.0 + derivatives.z, derivatives.x, cross_term);
    let tangent_z = vec3(cross_term, derivatives.y, 1.0 + derivatives.w);
    var n = cross(tangent_z, tangent_x);
    if !(n.y > 1e-3) {
        n = vec3(-derivatives.x, 1.0, -derivatives.y);
    }
    n = normalize(n);
    if !all(n == n) {
        n = vec3(0.0, 1.0, 0.0);
    }
    return n;
}

struct SurfaceSample {
    // Unit normal of the displaced surface.
    normal: vec3<f32>,
    // Foam coverage of the drawn surface, 0..1 (before `foam_strength`).
    foam: f32,
    // Jacobian of the summed cascades at the pixel.
    jacobian: f32,
    // Slope variance (both axes) the mips and the simulation leave out, before the filter scale.
    filtered_slope_variance: f32,
    // Slope magnitude per cascade (debug view).
    cascade_slopes: vec4<f32>,
}

// Every cascade at the pixel, with hardware mips; the slope variance the chosen mip removed comes
// from the table computed from the spectrum, at the level an 8× anisotropic filter picks.
fn sample_surface(lagrangian: vec2<f32>) -> SurfaceSample {
    var hx = 0.0;
    var hz = 0.0;
    var dxx = 0.0;
    var dzz = 0.0;
    var dxz = 0.0;
    var variance = material.unresolved_slope_variance;
    var slopes = vec4<f32>(0.0);
    let top = f32(#{SLOPE_VARIANCE_LEVELS}u - 1u);
    for (var i = 0u; i < material.cascade_count; i += 1u) {
        let uv = cascade_coordinate(lagrangian, i, material.fft_size);
        let d = textureSample(derivatives_texture, surface_sampler, uv, i);
        let cross_term = textureSample(displacement_texture, surface_sampler, uv, i).w;
        hx += d.x;
        hz += d.y;
        dxx += d.z;
        dzz += d.w;
        dxz += cross_term;
        slopes[i] = length(d.xy);

        let texels = uv * material.fft_size;
        let major = max(length(dpdx(texels)), length(dpdy(texels)));
        let minor = min(length(dpdx(texels)), length(dpdy(texels)));
        let lod = clamp(log2(max(max(minor, major / 8.0), 1e-6)), 0.0, top);
        let m0 = u32(floor(lod));
        let m1 = min(m0 + 1u, #{SLOPE_VARIANCE_LEVELS}u - 1u);
        variance += mix(material.slope_variance[m0][i], material.slope_variance[m1][i], fract(lod));
    }
    // Foam lives on one grid over the first cascade's tile (the summed surface repeats there).
    let foam_size = f32(textureDimensions(foam_texture).x);
    let foam_uv = cascade_coordinate(lagrangian, 0u, foam_size);
    let foam = textureSample(foam_texture, surface_sampler, foam_uv, 0).x;
    var out: SurfaceSample;
    out.normal = surface_normal(vec4(hx, hz, dxx, dzz), dxz);
    out.foam = clamp(foam, 0.0, 1.0);
    out.jacobian = (1.0 + dxx) * (1.0 + dzz) - dxz * dxz;
    out.filtered_slope_variance = variance;
    out.cascade_slopes = slopes;
    return out;
}
