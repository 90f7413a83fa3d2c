// Bandwidth and dispatch ceilings (`bevy_ocean_dev::ceilings`, tests/gpu/ceilings.rs): a vec4 copy
// by a compute kernel, an empty kernel, and a kernel that reads and writes one storage buffer (a
// dependent chain: wgpu puts a barrier between two of its dispatches).

@group(0) @binding(0) var<storage, read> source: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> destination: array<vec4<f32>>;
// Its own binding: no entry point uses it together with the two above.
@group(0) @binding(2) var<storage, read_write> chain: array<u32>;

@compute @workgroup_size(256)
fn copy(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = id.x + id.y * groups.x * 256u;
    if i < arrayLength(&source) {
        destination[i] = source[i];
    }
}

@compute @workgroup_size(64)
fn empty() {}

// One workgroup; one invocation increments the counter that the previous dispatch wrote.
@compute @workgroup_size(64)
fn chained(@builtin(local_invocation_index) i: u32) {
    if i == 0u {
        chain[0] = chain[0] + 1u;
    }
}
