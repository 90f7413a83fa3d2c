//! The CPU cost of a frame: takes a headless app (or builds two, with and without the ocean)
//! and produces the median CPU time of `app.update()`, the GPU's work excluded, in ms.

use std::time::Instant;

use bevy::prelude::*;
use bevy_ocean::prelude::*;
use bevy_ocean_dev::harness::GpuApp;

use crate::report::median_p95;

/// Median CPU time of `app.update()` (main and render world, the GPU's work excluded: the app
/// waits for the GPU after each timed update), ms.
pub(crate) fn update_cpu_ms(app: &mut GpuApp, frames: u32) -> f64 {
    app.step(10);
    let mut times = Vec::new();
    for _ in 0..frames {
        let start = Instant::now();
        app.app.update();
        times.push(start.elapsed().as_secs_f64() * 1e3);
        app.wait_idle();
    }
    median_p95(times).0
}

/// The ocean's CPU cost per frame: the same headless app with and without `OceanPlugin`
/// (default settings, an `OceanSurface` in view of a camera rendering to a 256×144 image, the
/// simulation running), over `frames` frames: (with the ocean, without), ms.
pub(crate) fn ocean_cpu_cost_ms(frames: u32) -> (f64, f64) {
    use bevy::render::render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages};
    let scene = |app: &mut App, ocean: bool| {
        let mut image = Image::new_uninit(
            Extent3d {
                width: 256,
                height: 144,
                depth_or_array_layers: 1,
            },
            TextureDimension::D2,
            TextureFormat::Rgba8UnormSrgb,
            bevy::asset::RenderAssetUsages::RENDER_WORLD,
        );
        image.texture_descriptor.usage |=
            TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
        let target = app.world_mut().resource_mut::<Assets<Image>>().add(image);
        app.world_mut().spawn((
            Camera3d::default(),
            bevy::camera::RenderTarget::Image(target.into()),
            Transform::from_xyz(0.0, 8.0, 0.0).looking_to(Vec3::new(1.0, -0.3, 0.0), Vec3::Y),
        ));
        if ocean {
            let material = app
                .world_mut()
                .resource_mut::<Assets<OceanMaterial>>()
                .add(OceanMaterial::default());
            app.world_mut()
                .spawn((OceanSurface::default(), MeshMaterial3d(material)));
        }
    };
    let with = {
        let mut app = GpuApp::new(|app| {
            app.add_plugins(OceanPlugin);
        });
        scene(&mut app.app, true);
        update_cpu_ms(&mut app, frames)
    };
    let without = {
        let mut app = GpuApp::new(|_| {});
        scene(&mut app.app, false);
        update_cpu_ms(&mut app, frames)
    };
    (with, without)
}
