// The displaced ocean surface for Bevy's prepasses: depth, normals, motion vectors and the
// shadow maps see the same waves as the forward pass (vertex stage only; Bevy's prepass
// fragment shader writes the normal and motion vector from this output).

#import bevy_ocean::surface::place_vertex
#import bevy_pbr::{
    prepass_io::VertexOutput,
    view_transformations::position_world_to_clip,
}

struct Vertex {
    @builtin(instance_index) instance_index: u32,
    @location(0) position: vec3<f32>,
}

@vertex
fn vertex(vertex: Vertex) -> VertexOutput {
    let placed = place_vertex(vertex.position, vertex.instance_index);
    var out: VertexOutput;
    out.world_position = vec4(placed.world_position, 1.0);
    out.position = position_world_to_clip(placed.world_position);
#ifdef UNCLIPPED_DEPTH_ORTHO_EMULATION
    out.unclipped_depth = out.position.z;
    out.position.z = min(out.position.z, 1.0);
#endif
#ifdef NORMAL_PREPASS_OR_DEFERRED_PREPASS
    // The normal of the surface filtered to the ring's cells (the forward pass shades with
    // per-pixel normals).
    out.world_normal = placed.normal;
#endif
#ifdef MOTION_VECTOR_PREPASS
    // The textures hold only this frame: the surface's own motion is not tracked.
    out.previous_world_position = out.world_position;
#endif
#ifdef VERTEX_OUTPUT_INSTANCE_INDEX
    out.instance_index = vertex.instance_index;
#endif
    return out;
}
