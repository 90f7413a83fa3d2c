// Bandwidth and dispatch ceilings (tests/gpu/ceilings.rs): a vec4 copy by a compute kernel, and
// an empty kernel.

@group(0) @binding(0) var<storage, read> source: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> destination: array<vec4<f32>>;

@compute @workgroup_size(256)
fn copy(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = id.x + id.y * groups.x * 256u;
    if i < arrayLength(&source) {
        destination[i] = source[i];
    }
}

@compute @workgroup_size(64)
fn empty() {}
