// The lit ocean surface (forward pass): the clipmap displaced by the simulation, shaded with
// L_eye = (1 − F) L_scatter + L_specular + F L_env, lerped toward foam (docs/physics.md, *Water
// shading (Fresnel, GGX/Beckmann/Blinn–Phong, subsurface)*), then Bevy's fog and in-shader
// tonemapping.

#import bevy_ocean::surface::{material, place_vertex, sample_surface}
#import bevy_ocean::brdf
#import bevy_pbr::{
    mesh_bindings::mesh,
    mesh_types::MESH_FLAGS_SHADOW_RECEIVER_BIT,
    mesh_view_bindings as view_bindings,
    mesh_view_bindings::view,
    mesh_view_types::DIRECTIONAL_LIGHT_FLAGS_SHADOWS_ENABLED_BIT,
    pbr_functions::main_pass_post_lighting_processing,
    pbr_types::{pbr_input_new, STANDARD_MATERIAL_FLAGS_FOG_ENABLED_BIT},
    shadows::fetch_directional_shadow,
    view_transformations::position_world_to_clip,
}

#ifdef ATMOSPHERE
#import bevy_pbr::atmosphere::{
    functions::{calculate_visible_sun_ratio, clamp_to_surface},
    bruneton_functions::transmittance_lut_r_mu_to_uv,
}
#endif

const PI: f32 = 3.141592653589793;

struct Vertex {
    @builtin(instance_index) instance_index: u32,
    @location(0) position: vec3<f32>,
}

struct VertexOutput {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) world_position: vec3<f32>,
    @location(1) lagrangian: vec2<f32>,
    @location(2) wave_height: f32,
    @location(3) @interpolate(flat) instance_index: u32,
}

@vertex
fn vertex(vertex: Vertex) -> VertexOutput {
    let placed = place_vertex(vertex.position, vertex.instance_index);
    var out: VertexOutput;
    out.clip_position = position_world_to_clip(placed.world_position);
    out.world_position = placed.world_position;
    out.lagrangian = placed.lagrangian;
    out.wave_height = placed.wave_height;
    out.instance_index = vertex.instance_index;
    return out;
}

fn rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

// Radiance of the environment toward direction `r`, blurred for `perceptual_roughness`
// (Bevy's split-sum mip choice), cd/m²; the material's fallback gradient without a map.
fn environment_radiance(r: vec3<f32>, perceptual_roughness: f32) -> vec3<f32> {
#ifdef ENVIRONMENT_MAP
    let probes = view_bindings::light_probes;
    if probes.view_cubemap_index >= 0 {
        var dir = rotate(probes.view_rotation, r);
        dir.z = -dir.z;
        let level = perceptual_roughness * f32(probes.smallest_specular_mip_level_for_view);
#ifdef MULTIPLE_LIGHT_PROBES_IN_ARRAY
        let texel = textureSampleLevel(
            view_bindings::specular_environment_maps[probes.view_cubemap_index],
            view_bindings::environment_map_sampler, dir, level);
#else
        let texel = textureSampleLevel(
            view_bindings::specular_environment_map, view_bindings::environment_map_sampler, dir, level);
#endif
        return texel.rgb * probes.intensity_for_view * material.environment_intensity;
    }
#endif
    let up = clamp(r.y, 0.0, 1.0);
    return mix(material.sky_horizon.rgb, material.sky_zenith.rgb, sqrt(up)) * material.environment_intensity;
}

// Cosine-weighted irradiance of the environment at normal `n`, divided by π (Bevy's diffuse
// maps), cd/m².
fn environment_irradiance(n: vec3<f32>) -> vec3<f32> {
#ifdef ENVIRONMENT_MAP
    let probes = view_bindings::light_probes;
    if probes.view_cubemap_index >= 0 {
        var dir = rotate(probes.view_rotation, n);
        dir.z = -dir.z;
#ifdef MULTIPLE_LIGHT_PROBES_IN_ARRAY
        let texel = textureSampleLevel(
            view_bindings::diffuse_environment_maps[probes.view_cubemap_index],
            view_bindings::environment_map_sampler, dir, 0.0);
#else
        let texel = textureSampleLevel(
            view_bindings::diffuse_environment_map, view_bindings::environment_map_sampler, dir, 0.0);
#endif
        return texel.rgb * probes.intensity_for_view * material.environment_intensity;
    }
#endif
    return mix(material.sky_horizon.rgb, material.sky_zenith.rgb, 0.5) * material.environment_intensity;
}

// Illuminance of directional light `i` reaching `p`, lux: its colour times illuminance, times
// the atmosphere's transmittance when the view has one.
fn sun_illuminance(i: u32, p: vec3<f32>) -> vec3<f32> {
    let light = &view_bindings::lights.directional_lights[i];
    var e = (*light).color.rgb;
#ifdef ATMOSPHERE
    let atmosphere = view_bindings::atmosphere;
    let p_as = (atmosphere.world_to_atmosphere * vec4(p, 1.0)).xyz;
    let p_clamped = clamp_to_surface(atmosphere, p_as);
    let r = length(p_clamped);
    let mu = dot((*light).direction_to_light, normalize(p_clamped));
    let uv = transmittance_lut_r_mu_to_uv(atmosphere, r, mu);
    let transmittance = textureSampleLevel(
        view_bindings::atmosphere_transmittance_texture,
        view_bindings::atmosphere_transmittance_sampler, uv, 0.0).rgb;
    e *= transmittance * calculate_visible_sun_ratio(atmosphere, r, mu, (*light).sun_disk_angular_size);
#endif
    return e;
}

@fragment
fn fragment(in: VertexOutput) -> @location(0) vec4<f32> {
    let s = sample_surface(in.lagrangian);
    let v = normalize(view.world_position.xyz - in.world_position);
    var n = s.normal;
    // Interpolated normals can face away from the eye at grazing angles: bend them back.
    let n_dot_v_raw = dot(n, v);
    if n_dot_v_raw < 1e-3 {
        n = normalize(n + v * (1e-3 - n_dot_v_raw));
    }
    let n_dot_v = max(dot(n, v), 1e-3);

    // Roughness: base, plus the slope variance of filtered and unresolved waves (α² adds as a
    // variance), then foam.
    let foam = clamp(s.foam * material.foam_strength, 0.0, 1.0);
    let alpha = material.roughness * material.roughness;
    let alpha2 = alpha * alpha + material.roughness_filter * s.filtered_slope_variance;
    var roughness = clamp(sqrt(sqrt(alpha2)), material.roughness, 1.0);
    roughness = mix(roughness, material.foam.a, foam);

    let fresnel = brdf::fresnel_schlick(n_dot_v, material.normal_reflectance);
    var r = reflect(-v, n);
    r.y = abs(r.y);
    let environment = environment_radiance(r, roughness);
    let irradiance = environment_irradiance(n);

    var params: brdf::SubsurfaceParams;
    params.crest_strength = material.scatter.a;
    params.view_strength = material.view_scatter;
    params.lambert_strength = material.lambert_scatter;
    params.bubble_strength = material.bubble_scatter;
    params.scatter_color = material.scatter.rgb;
    params.bubble_density = clamp(material.bubbles.a + foam, 0.0, 1.0);
    params.bubble_color = material.bubbles.rgb;

    let view_z = dot(vec4<f32>(
        view.view_from_world[0].z,
        view.view_from_world[1].z,
        view.view_from_world[2].z,
        view.view_from_world[3].z
    ), vec4(in.world_position, 1.0));
    let receives_shadows = (mesh[in.instance_index].flags & MESH_FLAGS_SHADOW_RECEIVER_BIT) != 0u;

    var specular = vec3<f32>(0.0);
    var scatter = material.ambient_scatter * material.scatter.rgb * irradiance;
    var foam_light = irradiance;
    for (var i = 0u; i < view_bindings::lights.n_directional_lights; i += 1u) {
        let light = &view_bindings::lights.directional_lights[i];
        let l = (*light).direction_to_light;
        var shadow = 1.0;
        if receives_shadows && ((*light).flags & DIRECTIONAL_LIGHT_FLAGS_SHADOWS_ENABLED_BIT) != 0u {
            shadow = fetch_directional_shadow(i, vec4(in.world_position, 1.0), n, view_z, in.clip_position.xy);
        }
        let e = sun_illuminance(i, in.world_position) * shadow;
        let n_dot_l = max(dot(n, l), 0.0);
        var lobe = 0.0;
        if material.specular_model == 1u {
            let h = normalize(l + v);
            lobe = brdf::specular_blinn_phong(n, v, l, material.shininess)
                * brdf::fresnel_schlick(dot(v, h), material.normal_reflectance);
        } else if material.specular_model == 2u {
            lobe = brdf::specular_beckmann(n, v, l, roughness, material.normal_reflectance);
        } else {
            lobe = brdf::specular_ggx(n, v, l, roughness, material.normal_reflectance);
        }
        specular += lobe * n_dot_l * e;
        scatter += brdf::subsurface_atlas(n, v, l, in.wave_height, roughness, params) * e;
        foam_light += e * n_dot_l / PI;
    }

    let water = (1.0 - fresnel) * scatter + specular + fresnel * environment;
    let foam_radiance = material.foam.rgb * foam_light;
    var color = mix(water, foam_radiance, foam) * view.exposure;

    switch material.debug_view {
        case 1u: { color = 0.5 + 0.5 * n; }
        case 2u: { color = vec3(max(foam, clamp(1.0 - s.jacobian, 0.0, 1.0) * 0.5), foam, foam); }
        case 3u: { color = vec3(roughness); }
        case 4u: { color = vec3(fresnel); }
        case 5u: {
            let w = s.cascade_slopes / max(dot(s.cascade_slopes, vec4(1.0)), 1e-6);
            color = vec3(w.x + w.w, w.y + w.w, w.z + w.w);
        }
        case 6u: { color = vec3(max(in.wave_height, 0.0), max(-in.wave_height, 0.0), 0.0); }
        default: {}
    }
    if !all(color == color) || any(abs(color) > vec3(3.0e38)) {
        color = vec3(0.0);
    }

    var pbr_input = pbr_input_new();
    pbr_input.material.flags = STANDARD_MATERIAL_FLAGS_FOG_ENABLED_BIT;
    pbr_input.world_position = vec4(in.world_position, 1.0);
    pbr_input.frag_coord = in.clip_position;
    if material.debug_view != 0u {
        pbr_input.material.flags = 0u;
    }
    return main_pass_post_lighting_processing(pbr_input, vec4(color, 1.0));
}
