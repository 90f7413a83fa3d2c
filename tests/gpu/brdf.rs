//! `brdf.wgsl` on the GPU against its Rust mirror `bevy_ocean::material::brdf`.

use bevy::{render::render_resource::Extent3d, shader::ShaderDefVal};
use bevy_ocean::{
    OceanPlugin,
    material::brdf::{self, SubsurfaceParams},
};

use crate::probe::add_probe;
use bevy_ocean_dev::harness::GpuApp;

const SIZE: u32 = 24;

fn direction(theta: f32, phi: f32) -> bevy::math::Vec3 {
    bevy::math::Vec3::new(
        theta.sin() * phi.cos(),
        theta.cos(),
        theta.sin() * phi.sin(),
    )
}

#[test]
fn wgsl_brdf_matches_the_rust_mirror() {
    let mut output = None;
    let mut app = GpuApp::new(|app| {
        // The plugin registers the `bevy_ocean::brdf` library.
        app.add_plugins(OceanPlugin);
        let mut defs = brdf::brdf_shader_defs();
        defs.push(ShaderDefVal::UInt("PROBE_SIZE".into(), SIZE));
        output = Some(add_probe(
            app,
            include_str!("shaders/brdf_probe.wgsl"),
            "tests/gpu/shaders/brdf_probe.wgsl",
            defs,
            Extent3d {
                width: SIZE,
                height: SIZE,
                depth_or_array_layers: 12,
            },
        ));
    });
    let output = output.unwrap();
    app.step_until("the BRDF probe", 300, |app| {
        app.read_texture(&output).texels.iter().any(|v| *v != 0.0)
    });
    app.step(1);
    let gpu = app.read_texture(&output);
    assert!(gpu.all_finite(), "NaN or Inf from brdf.wgsl");

    let n = bevy::math::Vec3::Y;
    let f0 = brdf::fresnel_f0(1.0, 1.333);
    let p = SubsurfaceParams {
        k1: 1.0,
        k2: 0.2,
        k3: 0.05,
        k4: 0.1,
        scatter_color: bevy::math::Vec3::new(0.0, 0.4, 0.5),
        bubble_color: bevy::math::Vec3::ONE,
        bubble_density: 0.3,
    };
    let mut worst: f32 = 0.0;
    for (r, roughness) in [0.0f32, 0.05, 0.3, 1.0].into_iter().enumerate() {
        let alpha = brdf::ggx_alpha(roughness);
        for y in 0..SIZE {
            for x in 0..SIZE {
                let v = direction(
                    x as f32 / (SIZE - 1) as f32 * std::f32::consts::FRAC_PI_2,
                    0.0,
                );
                let l = direction(
                    y as f32 / (SIZE - 1) as f32 * std::f32::consts::FRAC_PI_2,
                    2.5,
                );
                let h = (v + l).normalize();
                let sss = brdf::subsurface_atlas(n, v, l, 1.5, roughness, &p);
                let expected = [
                    [
                        brdf::specular_ggx(n, v, l, roughness, f0),
                        brdf::specular_blinn_phong(n, v, l, 2.0 / (alpha * alpha) - 2.0),
                        brdf::fresnel_schlick(v.dot(h), f0),
                        brdf::smith_g2(n.dot(v), n.dot(l), alpha),
                    ],
                    [sss.x, sss.y, sss.z, brdf::ggx_distribution(n.dot(h), alpha)],
                    [
                        brdf::specular_beckmann(n, v, l, roughness, f0),
                        brdf::beckmann_distribution(n.dot(h), alpha),
                        brdf::beckmann_g2(n.dot(v), n.dot(l), alpha),
                        0.0,
                    ],
                ];
                for (part, values) in expected.iter().enumerate() {
                    let layer = (3 * r + part) as u32;
                    for (c, &want) in values.iter().enumerate() {
                        let got = gpu.get(x, y, layer, c as u32);
                        let error = (got - want).abs() / (want.abs() + 1e-3);
                        worst = worst.max(error);
                        assert!(
                            error < 2e-3,
                            "roughness {roughness}, texel ({x}, {y}), layer {layer}, \
                             channel {c}: GPU {got} vs Rust {want}"
                        );
                    }
                }
            }
        }
    }
    eprintln!("brdf.wgsl vs brdf.rs: worst relative error {worst:.2e}");
}
