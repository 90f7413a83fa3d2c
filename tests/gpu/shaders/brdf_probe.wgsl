// Evaluates bevy_ocean::brdf on a grid of view and light angles for four roughnesses.
// Texel (x, y) of layer 3r: (specular_ggx, specular_blinn_phong, fresnel(V·H), G₂);
// layer 3r + 1: (subsurface rgb, D(N·H)); layer 3r + 2: (specular_beckmann, Beckmann D,
// Beckmann G₂, 0). Inputs as in tests/gpu/brdf.rs.

#import bevy_ocean::brdf::{
    fresnel_f0, fresnel_schlick, ggx_alpha, ggx_distribution, smith_g2, specular_ggx,
    specular_blinn_phong, subsurface_atlas, SubsurfaceParams, specular_beckmann,
    beckmann_distribution, beckmann_g2,
}

@group(0) @binding(0) var out: texture_storage_2d_array<rgba32float, write>;

const SIZE: u32 = #{PROBE_SIZE}u;
const HALF_PI: f32 = 1.5707963267948966;

fn direction(theta: f32, phi: f32) -> vec3<f32> {
    return vec3(sin(theta) * cos(phi), cos(theta), sin(theta) * sin(phi));
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= SIZE || id.y >= SIZE || id.z >= 12u {
        return;
    }
    let roughnesses = array<f32, 4>(0.0, 0.05, 0.3, 1.0);
    let roughness = roughnesses[id.z / 3u];
    let n = vec3(0.0, 1.0, 0.0);
    let v = direction(f32(id.x) / f32(SIZE - 1u) * HALF_PI, 0.0);
    let l = direction(f32(id.y) / f32(SIZE - 1u) * HALF_PI, 2.5);
    let f0 = fresnel_f0(1.0, 1.333);
    let alpha = ggx_alpha(roughness);
    var h = normalize(v + l);
    var value: vec4<f32>;
    let part = id.z % 3u;
    if part == 0u {
        value = vec4(
            specular_ggx(n, v, l, roughness, f0),
            specular_blinn_phong(n, v, l, 2.0 / (alpha * alpha) - 2.0),
            fresnel_schlick(dot(v, h), f0),
            smith_g2(dot(n, v), dot(n, l), alpha),
        );
    } else if part == 1u {
        let p = SubsurfaceParams(1.0, 0.2, 0.05, 0.1, vec3(0.0, 0.4, 0.5), 0.3, vec3(1.0));
        value = vec4(subsurface_atlas(n, v, l, 1.5, roughness, p), ggx_distribution(dot(n, h), alpha));
    } else {
        value = vec4(
            specular_beckmann(n, v, l, roughness, f0),
            beckmann_distribution(dot(n, h), alpha),
            beckmann_g2(dot(n, v), dot(n, l), alpha),
            0.0,
        );
    }
    textureStore(out, id.xy, id.z, value);
}
