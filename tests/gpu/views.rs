//! Every camera sees its own ocean: two cameras 2 km apart, one high and one low, each
//! rendering to its own target, in one headless app.

use std::any::TypeId;

use bevy::{
    camera::{RenderTarget, visibility::VisibleEntities},
    prelude::*,
    render::render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages},
};
use bevy_ocean::{
    prelude::*,
    sim::OceanDemand,
    surface::{OceanViewCosts, OceanViewSurface, OceanViews},
};

use bevy_ocean_dev::harness::{GpuApp, RgbaImage};

const CLEAR: Color = Color::srgb(1.0, 0.0, 1.0);

fn target(app: &mut App) -> Handle<Image> {
    let mut image = Image::new_uninit(
        Extent3d {
            width: 64,
            height: 48,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        TextureFormat::Rgba8UnormSrgb,
        default(),
    );
    image.texture_descriptor.usage |= TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
    app.world_mut().resource_mut::<Assets<Image>>().add(image)
}

/// The share of pixels below the middle row that are not the clear colour (the sea drawn to the
/// horizon, which the cameras put near the middle).
fn sea_share(image: &RgbaImage) -> f64 {
    let (w, h) = (image.width, image.height);
    let mut drawn = 0;
    for y in h / 2 + 2..h {
        for x in 0..w {
            let [r, g, b, _] = image.get(x, y);
            if !(r > 240 && g < 15 && b > 240) {
                drawn += 1;
            }
        }
    }
    f64::from(drawn) / f64::from(w * (h - h / 2 - 2))
}

fn ocean_in(app: &GpuApp, camera: Entity) -> Vec<Entity> {
    let world = app.app.world();
    let visible = world.get::<VisibleEntities>(camera).unwrap();
    visible
        .get(TypeId::of::<Mesh3d>())
        .iter()
        .copied()
        .filter(|e| {
            world.get::<OceanSurface>(*e).is_some() || world.get::<OceanViewSurface>(*e).is_some()
        })
        .collect()
}

#[test]
fn two_cameras_two_kilometres_apart_each_see_their_own_ocean() {
    let mut targets = Vec::new();
    let mut cameras = Vec::new();
    let mut source = None;
    let mut app = GpuApp::new(|app| {
        app.insert_resource(OceanSettings {
            fft_size: 64,
            time_scale: 0.0,
            ..default()
        })
        .add_plugins(OceanPlugin);
        let a = target(app);
        let b = target(app);
        targets = vec![a.clone(), b.clone()];
        let world = app.world_mut();
        source = Some(
            world
                .spawn(OceanSurface {
                    base_spacing: 0.5,
                    ring_cells: 16,
                    levels: 14,
                })
                .id(),
        );
        // High over the origin, looking at the horizon; low over (2 km, 0), likewise.
        for (i, (handle, eye)) in [
            (a, Vec3::new(0.0, 400.0, 0.0)),
            (b, Vec3::new(2000.0, 3.0, 0.0)),
        ]
        .into_iter()
        .enumerate()
        {
            let camera = world
                .spawn((
                    Camera3d::default(),
                    Camera {
                        order: i as isize,
                        clear_color: ClearColorConfig::Custom(CLEAR),
                        ..default()
                    },
                    RenderTarget::Image(handle.into()),
                    Transform::from_translation(eye)
                        .looking_to(Vec3::new(1.0, -0.02, 0.3), Vec3::Y),
                    Msaa::Off,
                ))
                .id();
            cameras.push(camera);
        }
    });
    app.step_until("the ocean simulation", 300, |app| {
        bevy_ocean::headless::ocean_simulates(&app.app)
    });
    app.step(4);
    assert!(app.render_errors().is_empty(), "{:?}", app.render_errors());
    let source = source.unwrap();
    let [high, low] = [cameras[0], cameras[1]];

    let world = app.app.world_mut();
    assert_eq!(world.resource::<OceanViews>().cameras, [high, low]);
    let mut views = world.query::<(Entity, &OceanViewSurface, &GlobalTransform)>();
    let view_surfaces: Vec<_> = views
        .iter(world)
        .map(|(e, v, t)| (e, *v, t.translation()))
        .collect();
    assert_eq!(view_surfaces.len(), 1, "one surface for the second camera");
    let (second, view, at) = view_surfaces[0];
    assert_eq!(
        view,
        OceanViewSurface {
            source,
            camera: low
        }
    );
    assert_eq!(at.xz(), Vec2::new(2000.0, 0.0), "centred under its camera");
    let source_at = world.get::<GlobalTransform>(source).unwrap().translation();
    assert_eq!(
        source_at.xz(),
        Vec2::ZERO,
        "the surface itself follows the primary view"
    );

    // Each camera's visible entities hold its own surface and not the other's.
    assert_eq!(ocean_in(&app, high), [source]);
    assert_eq!(ocean_in(&app, low), [second]);

    // Both targets show the sea to their horizon.
    for (i, handle) in targets.iter().enumerate() {
        let image = app.read_rgba8(handle);
        let share = sea_share(&image);
        assert!(
            share > 0.97,
            "camera {i}: {share:.3} of the lower half is sea"
        );
    }

    // The demand is the union: the low camera needs the finest cascade, the high one alone not.
    let all = app.app.world().resource::<OceanDemand>().cascades;
    app.app
        .world_mut()
        .get_mut::<Camera>(low)
        .unwrap()
        .is_active = false;
    app.step(2);
    let high_only = app.app.world().resource::<OceanDemand>().cascades;
    assert!(
        all & !high_only != 0,
        "the low camera adds cascades: {all:b} against {high_only:b}"
    );
    let world = app.app.world_mut();
    assert_eq!(
        world.query::<&OceanViewSurface>().iter(world).count(),
        0,
        "despawned with its view"
    );

    // Excluded: no surface of its own, and the primary's is not in its view.
    world.get_mut::<Camera>(low).unwrap().is_active = true;
    world.entity_mut(low).insert(OceanExcludeCamera);
    app.step(2);
    let world = app.app.world_mut();
    assert_eq!(world.query::<&OceanViewSurface>().iter(world).count(), 0);
    assert!(ocean_in(&app, low).is_empty());
    assert_eq!(ocean_in(&app, high), [source]);
}

/// Each 3D camera's cost is measured and kept apart: a camera that draws the ocean and one that
/// is excluded from it both get a render-thread time and, where the adapter has timestamp
/// queries, a GPU time; a camera switched off leaves the figures.
#[test]
fn each_view_has_its_own_cost() {
    let mut cameras = Vec::new();
    let mut app = GpuApp::new(|app| {
        app.insert_resource(OceanSettings {
            fft_size: 64,
            time_scale: 0.0,
            ..default()
        })
        .add_plugins(OceanPlugin);
        let targets = [target(app), target(app)];
        let world = app.world_mut();
        world.spawn(OceanSurface {
            base_spacing: 0.5,
            ring_cells: 16,
            levels: 14,
        });
        for (i, handle) in targets.into_iter().enumerate() {
            let mut camera = world.spawn((
                Camera3d::default(),
                Camera {
                    order: i as isize,
                    clear_color: ClearColorConfig::Custom(CLEAR),
                    ..default()
                },
                RenderTarget::Image(handle.into()),
                Transform::from_xyz(0.0, 5.0, 0.0).looking_to(Vec3::new(1.0, -0.2, 0.3), Vec3::Y),
                Msaa::Off,
            ));
            if i == 1 {
                camera.insert(OceanExcludeCamera);
            }
            cameras.push(camera.id());
        }
    });
    app.step_until("the ocean simulation", 300, |app| {
        bevy_ocean::headless::ocean_simulates(&app.app)
    });
    let timestamps = app
        .render_world()
        .resource::<bevy::render::renderer::RenderDevice>()
        .features()
        .contains(bevy::render::render_resource::WgpuFeatures::TIMESTAMP_QUERY);
    app.step_until("every view's cost", 30, |app| {
        let costs = app.app.world().resource::<OceanViewCosts>();
        cameras.iter().all(|c| {
            costs
                .get(*c)
                .is_some_and(|cost| !timestamps || cost.gpu_ms.is_some())
        })
    });
    app.step(10);
    assert!(app.render_errors().is_empty(), "{:?}", app.render_errors());
    let costs = app.app.world().resource::<OceanViewCosts>().clone();
    eprintln!("timestamps: {timestamps}; {costs:?}");
    assert_eq!(costs.views.len(), 2, "{costs:?}");
    for camera in &cameras {
        let cost = costs.get(*camera).unwrap();
        assert!(
            cost.cpu_ms.is_finite() && cost.cpu_ms > 0.0 && cost.cpu_ms < 10_000.0,
            "{cost:?}"
        );
        match cost.gpu_ms {
            Some(gpu) => assert!(
                gpu.is_finite() && (0.0..10_000.0).contains(&gpu),
                "{cost:?}"
            ),
            None => assert!(!timestamps, "timed views without a GPU time: {cost:?}"),
        }
    }

    // The view that draws the ocean costs the GPU more than the one that draws nothing
    // (measured on lavapipe: 103 ms against 2.0 ms; its timestamps do contain the vertex
    // shading, which is most of a view there).
    if let (Some(ocean), Some(empty)) = (
        costs.get(cameras[0]).unwrap().gpu_ms,
        costs.get(cameras[1]).unwrap().gpu_ms,
    ) {
        assert!(
            ocean > 3.0 * empty,
            "ocean view {ocean} ms, empty view {empty} ms"
        );
    }

    // A camera switched off leaves the figures.
    app.app
        .world_mut()
        .get_mut::<Camera>(cameras[1])
        .unwrap()
        .is_active = false;
    app.step(3);
    let costs = app.app.world().resource::<OceanViewCosts>();
    assert!(costs.get(cameras[1]).is_none(), "{costs:?}");
    assert!(costs.get(cameras[0]).is_some(), "{costs:?}");
}
