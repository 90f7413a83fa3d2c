//! The drawn sea far from the origin: heights and normals at 10⁶ m, with the world there and
//! with a floating origin, against those at the equivalent point near the origin (the same sea
//! shifted by whole periods of every cascade); and an origin shift moving the sea as the world.

use bevy::{
    camera::{Hdr, RenderTarget, ScalingMode},
    core_pipeline::tonemapping::{DebandDither, Tonemapping},
    math::{Affine3A, DVec2, Mat3A, Vec3A},
    prelude::*,
    render::render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages},
};
use bevy_ocean::{
    material::OceanDebugView,
    prelude::*,
    settings::{OceanCascade, OceanCascadeLayout},
};

use bevy_ocean_dev::harness::GpuApp;

/// Pixels per side of the top-down view (0.5 m each).
const SIZE: u32 = 64;

/// A whole number of periods of every cascade (250, 62.5 and 15.625 m), 1.007·10⁶ m: not a
/// multiple of the anchor's cell (16 384 m), so the far views sample 7.6 km from their anchor.
const FAR: f32 = 1_007_000.0;

/// Where the near view looks (world x, z), m: off the lattice of every cascade's texels.
const NEAR: Vec2 = Vec2::new(13.5, -6.25);

struct View {
    app: GpuApp,
    target: Handle<Image>,
}

impl View {
    fn new() -> Self {
        let mut target = None;
        let app = GpuApp::new(|app| {
            let mut image = Image::new_uninit(
                Extent3d {
                    width: SIZE,
                    height: SIZE,
                    depth_or_array_layers: 1,
                },
                TextureDimension::D2,
                TextureFormat::Rgba32Float,
                default(),
            );
            image.texture_descriptor.usage |=
                TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
            let handle = app.world_mut().resource_mut::<Assets<Image>>().add(image);
            target = Some(handle.clone());
            let settings = OceanSettings {
                fft_size: 64,
                time_scale: 0.0,
                wind_speed: 9.0,
                // Heights only: the vertices stay on their lattice, so both views rasterise the
                // same triangles and differ only in what they sample.
                choppiness: 0.0,
                cascade_layout: OceanCascadeLayout::Explicit,
                cascades: [250.0, 62.5, 15.625]
                    .map(|tile_length| OceanCascade { tile_length })
                    .to_vec(),
                ..default()
            };
            app.insert_resource(settings)
                .insert_resource(OceanClock {
                    seconds: 20.0,
                    delta: 0.0,
                })
                .add_plugins(OceanPlugin);
            let world = app.world_mut();
            let material = world
                .resource_mut::<Assets<OceanMaterial>>()
                .add(OceanMaterial {
                    debug_view: OceanDebugView::Height,
                    ..default()
                });
            world.spawn((
                OceanSurface {
                    base_spacing: 0.5,
                    ring_cells: 16,
                    levels: 16,
                },
                MeshMaterial3d(material),
            ));
            world.spawn((
                Camera3d::default(),
                Projection::Orthographic(OrthographicProjection {
                    scaling_mode: ScalingMode::Fixed {
                        width: SIZE as f32 * 0.5,
                        height: SIZE as f32 * 0.5,
                    },
                    ..OrthographicProjection::default_3d()
                }),
                RenderTarget::Image(handle.into()),
                Transform::from_xyz(NEAR.x, 40.0, NEAR.y).looking_to(Vec3::NEG_Y, Vec3::Z),
                Hdr,
                Tonemapping::None,
                DebandDither::Disabled,
                Msaa::Off,
            ));
        });
        let mut view = Self {
            app,
            target: target.unwrap(),
        };
        view.app.step_until("the ocean simulation", 300, |app| {
            bevy_ocean::headless::ocean_simulates(&app.app)
        });
        view.app.step(4);
        view
    }

    /// Renders from world (x, z) `camera` with the world's origin at sea position `origin`,
    /// showing `debug`; returns rgb per pixel.
    fn render(&mut self, camera: Vec2, origin: DVec2, debug: OceanDebugView) -> Vec<[f32; 3]> {
        self.render_frames(camera, origin, debug, 3)
    }

    /// [`Self::render`] after `frames` frames (1: the first frame that sees the change).
    fn render_frames(
        &mut self,
        camera: Vec2,
        origin: DVec2,
        debug: OceanDebugView,
        frames: u32,
    ) -> Vec<[f32; 3]> {
        let world = self.app.app.world_mut();
        world.resource_mut::<OceanOrigin>().offset = origin;
        // The camera's world matrix is set exactly (axis-aligned, looking down): a Transform's
        // quaternion for a quarter turn leaves 6·10⁻⁸ in the matrix's zeros, which at 10⁶ m moves
        // the rasterised pixels by centimetres, Bevy's own f32 limit, not the sea's.
        let mut cameras = world.query_filtered::<&mut GlobalTransform, With<Camera3d>>();
        *cameras.single_mut(world).unwrap() = GlobalTransform::from(Affine3A {
            matrix3: Mat3A::from_cols(Vec3A::NEG_X, Vec3A::Z, Vec3A::Y),
            translation: Vec3A::new(camera.x, 40.0, camera.y),
        });
        let ids: Vec<_> = world.resource::<Assets<OceanMaterial>>().ids().collect();
        for id in ids {
            world
                .resource_mut::<Assets<OceanMaterial>>()
                .get_mut(id)
                .unwrap()
                .debug_view = debug;
        }
        self.app.step(frames);
        assert!(
            self.app.render_errors().is_empty(),
            "{:?}",
            self.app.render_errors()
        );
        let data = self.app.read_texture(&self.target);
        data.layer(0)
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2]])
            .collect()
    }
}

fn largest_difference(a: &[f32], b: &[f32]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

#[test]
fn the_sea_a_thousand_kilometres_out_is_the_sea_at_the_origin() {
    let mut view = View::new();
    let far = NEAR + Vec2::splat(FAR);
    let heights = |rgb: &[[f32; 3]]| rgb.iter().map(|p| p[0] - p[1]).collect::<Vec<f32>>();

    let near = heights(&view.render(NEAR, DVec2::ZERO, OceanDebugView::Height));
    let mean = near.iter().sum::<f32>() / near.len() as f32;
    let spread = (near.iter().map(|h| (h - mean).powi(2)).sum::<f32>() / near.len() as f32).sqrt();
    assert!(spread > 0.02, "the view shows waves: {spread} m");

    // The world itself at 10⁶ m (no floating origin), and a floating origin there with the
    // camera at the world's origin: the same heights to a millimetre.
    let world_far = heights(&view.render(far, DVec2::ZERO, OceanDebugView::Height));
    let floating =
        heights(&view.render(NEAR, DVec2::splat(f64::from(FAR)), OceanDebugView::Height));
    let worst_far = largest_difference(&near, &world_far);
    let worst_floating = largest_difference(&near, &floating);
    println!(
        "height spread {spread:.3} m; largest difference at 10⁶ m {worst_far:.2e} m, with a \
         floating origin {worst_floating:.2e} m"
    );
    assert!(worst_far < 1e-3, "world at 10⁶ m: {worst_far} m");
    assert!(worst_floating < 1e-3, "floating origin: {worst_floating} m");

    // A floating origin moves the sea with the world: the world's origin at sea position Δ
    // shows what a camera Δ further out shows without it (Δ is not a period of any cascade).
    let shift = Vec2::new(37.5, -11.5);
    let moved_camera = heights(&view.render(NEAR + shift, DVec2::ZERO, OceanDebugView::Height));
    let moved_origin = heights(&view.render(NEAR, shift.as_dvec2(), OceanDebugView::Height));
    let worst_moved = largest_difference(&moved_camera, &moved_origin);
    assert!(
        worst_moved < 1e-3,
        "an origin shift of {shift}: {worst_moved} m"
    );
    assert!(
        largest_difference(&near, &moved_origin) > 0.05,
        "the shifted origin shows another part of the sea"
    );
    // The frame a floating origin re-centres the world (the camera moves back by Δ and the
    // origin forward by Δ in one frame) already shows the same sea: nothing lags a frame.
    view.render(NEAR + shift, DVec2::ZERO, OceanDebugView::Height);
    let recentred = heights(&view.render_frames(NEAR, shift.as_dvec2(), OceanDebugView::Height, 1));
    let worst_recentred = largest_difference(&moved_camera, &recentred);
    assert!(
        worst_recentred < 1e-3,
        "the re-centring frame: {worst_recentred} m"
    );

    // The per-pixel normals (the fragment shader's sampling) too.
    let normals = |rgb: Vec<[f32; 3]>| rgb.into_iter().flatten().collect::<Vec<f32>>();
    let near = normals(view.render(NEAR, DVec2::ZERO, OceanDebugView::Normal));
    let far = normals(view.render(far, DVec2::ZERO, OceanDebugView::Normal));
    let worst = largest_difference(&near, &far);
    assert!(worst < 2e-3, "normals at 10⁶ m: {worst}");
}
