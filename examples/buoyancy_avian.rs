//! Floating bodies in a physics engine: a field of moored buoys and a boat you drive, all Avian
//! rigid bodies floated by [`OceanBuoyancy`] (feature `avian`).
//!
//! Each body has a collider and a density (Avian gives it its mass and inertia); its
//! [`OceanBuoyancy`] makes sample points from the collider and, every physics step, the water's
//! pressure and drag push at them ([`OceanAvianPlugin`]). The buoys hang on slack lines to
//! anchors on the sea bed (Avian distance joints with a maximum length); the boat is free.
//!
//! Keys: W / ↑ and S / ↓ push the boat ahead and astern, A / ← and D / → turn it. The camera
//! follows it.
//!
//! `cargo run --release --example buoyancy_avian --features avian` opens a window;
//! `… -- --frames 300 --screenshot boat.png` renders 300 frames headless and writes the last;
//! `--sky clear` draws a procedural clear sky instead of Bevy's atmosphere (which crashes Mesa's
//! software Vulkan, lavapipe).
//! The example without a physics engine (its own small integrator, and a voyage far from the
//! origin) is `buoyancy`.

use avian3d::prelude::*;
use bevy::{camera::Exposure, light::light_consts::lux, prelude::*};
use bevy_ocean::{headless, prelude::*, sky::clear_sky_image};

/// The boat's hull, m: length (along its x), height, beam.
const HULL: Vec3 = Vec3::new(6.0, 1.2, 2.2);
/// The hull's density, kg/m³: 3.6 t, floating about 0.27 m deep.
const HULL_DENSITY: f32 = 230.0;
/// The propeller's push at full throttle, N (about 5 m/s, 10 knots, against the water's drag).
const THRUST: f32 = 9000.0;
/// The rudder's turning moment at full helm, N m.
const HELM: f32 = 9000.0;
/// Depth of the buoys' anchors below the sea level, m, and the length of their lines.
const ANCHOR_DEPTH: f32 = 12.0;
const LINE_LENGTH: f32 = 13.0;

/// The buoys' places (x, z), m: a field of three rows.
const BUOYS: [Vec2; 9] = [
    Vec2::new(-12.0, -8.0),
    Vec2::new(-12.0, 0.0),
    Vec2::new(-12.0, 8.0),
    Vec2::new(0.0, -10.0),
    Vec2::new(0.0, 10.0),
    Vec2::new(12.0, -8.0),
    Vec2::new(12.0, 0.0),
    Vec2::new(12.0, 8.0),
    Vec2::new(24.0, 0.0),
];

/// Marks the boat.
#[derive(Component)]
struct Boat;

/// What the helm asks of the boat, each in [−1, 1]: throttle (ahead +) and helm (to port +).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
struct Helm {
    throttle: f32,
    turn: f32,
}

struct Options {
    frames: Option<u32>,
    screenshot: Option<std::path::PathBuf>,
    /// Bevy's atmosphere (`false`: the procedural clear sky).
    atmosphere: bool,
}

/// The sun's direction (toward it).
const SUN: Vec3 = Vec3::new(0.5, 0.6, 0.6);

fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Options, String> {
    let mut options = Options {
        frames: None,
        screenshot: None,
        atmosphere: true,
    };
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--frames" => {
                let value = args.next().ok_or("--frames needs a number")?;
                let frames: u32 = value
                    .parse()
                    .map_err(|_| format!("--frames: '{value}' is not a positive integer"))?;
                if frames == 0 {
                    return Err("--frames must be at least 1".into());
                }
                options.frames = Some(frames);
            }
            "--screenshot" => {
                let value = args.next().ok_or("--screenshot needs a file path")?;
                options.screenshot = Some(value.into());
            }
            "--sky" => match args.next().as_deref() {
                Some("atmosphere") => options.atmosphere = true,
                Some("clear") => options.atmosphere = false,
                Some(other) => return Err(format!("--sky: '{other}' is not atmosphere or clear")),
                None => return Err("--sky needs atmosphere or clear".into()),
            },
            other => {
                return Err(format!(
                    "unknown argument '{other}' (use --frames N --screenshot PATH \
                     --sky atmosphere|clear)"
                ));
            }
        }
    }
    if options.screenshot.is_some() && options.frames.is_none() {
        options.frames = Some(120);
    }
    Ok(options)
}

fn main() {
    let options = match parse_args(std::env::args().skip(1)) {
        Ok(options) => options,
        Err(message) => {
            eprintln!("buoyancy_avian: {message}");
            std::process::exit(2);
        }
    };
    let mut app = App::new();
    let headless = options.screenshot.is_some();
    if headless {
        headless::add_headless_plugins(&mut app, 1.0 / 60.0);
        headless::add_screenshot_target(&mut app, UVec2::new(1280, 720));
    } else {
        app.add_plugins(DefaultPlugins);
    }
    app.add_plugins(OceanPlugin).insert_resource(OceanSettings {
        wind_speed: 12.0,
        ..default()
    });
    add_harbour(&mut app);
    app.insert_resource(SkyChoice(options.atmosphere))
        .add_systems(Startup, add_camera)
        .add_systems(Update, (read_keys, follow_boat));
    if !headless {
        app.run();
        return;
    }
    let path = options.screenshot.clone().expect("headless has a path");
    let run = headless::HeadlessRun {
        frames: options.frames.unwrap_or(120),
        screenshot: Some(path.clone()),
        ..default()
    };
    if let Err(message) = run.run(&mut app) {
        eprintln!("buoyancy_avian: {message}");
        std::process::exit(1);
    }
    println!("wrote {}", path.display());
}

/// Avian, the buoyancy, the bodies and the boat's engine (no keys, no camera: the test drives
/// the helm itself).
fn add_harbour(app: &mut App) {
    app.add_plugins((PhysicsPlugins::default(), OceanAvianPlugin::default()))
        .init_resource::<Helm>()
        .add_systems(Startup, setup)
        .add_systems(FixedUpdate, drive_boat);
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    commands.spawn(OceanSurface::default());
    commands.spawn((
        DirectionalLight {
            illuminance: lux::RAW_SUNLIGHT,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::default().looking_to(-SUN, Vec3::Y),
    ));

    // Buoys: cylinders 1 m across and 1.6 m tall, 300 kg (240 kg/m³), on slack lines. Ballast
    // low in each keeps it upright: with its mass at its middle a buoy this light lies down (its
    // metacentre, 0.35 m above its keel, is below the 0.8 m of its centre of mass).
    let (radius, height) = (0.5, 1.6);
    let buoy_mesh = meshes.add(Cylinder::new(radius, height));
    let red = materials.add(StandardMaterial {
        base_color: Color::srgb(0.85, 0.15, 0.1),
        perceptual_roughness: 0.6,
        ..default()
    });
    for (i, at) in BUOYS.into_iter().enumerate() {
        let anchor = commands
            .spawn((
                RigidBody::Static,
                Transform::from_xyz(at.x, -ANCHOR_DEPTH, at.y),
            ))
            .id();
        let buoy = commands
            .spawn((
                Mesh3d(buoy_mesh.clone()),
                MeshMaterial3d(red.clone()),
                RigidBody::Dynamic,
                Collider::cylinder(radius, height),
                ColliderDensity(240.0),
                CenterOfMass::new(0.0, -0.6, 0.0),
                Transform::from_xyz(at.x, 0.3, at.y),
                OceanBuoyancy::default(),
                Name::new(format!("buoy {i}")),
            ))
            .id();
        commands.spawn(
            DistanceJoint::new(anchor, buoy)
                .with_local_anchor2(Vec3::Y * (-height / 2.0))
                .with_limits(0.0, LINE_LENGTH),
        );
    }

    // The boat: a box hull with a cabin (the cabin is only drawn).
    let hull = commands
        .spawn((
            Mesh3d(meshes.add(Cuboid::new(HULL.x, HULL.y, HULL.z))),
            MeshMaterial3d(materials.add(StandardMaterial {
                base_color: Color::srgb(0.9, 0.9, 0.85),
                perceptual_roughness: 0.5,
                ..default()
            })),
            RigidBody::Dynamic,
            Collider::cuboid(HULL.x, HULL.y, HULL.z),
            ColliderDensity(HULL_DENSITY),
            Transform::from_xyz(3.0, 0.2, 0.0),
            OceanBuoyancy {
                // Cells of 1 m: six along the hull, two across, one deep (12 points).
                resolution: 6,
                ..default()
            },
            Boat,
            Name::new("boat"),
        ))
        .id();
    commands.entity(hull).with_child((
        Mesh3d(meshes.add(Cuboid::new(2.0, 1.0, 1.8))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.2, 0.3, 0.45),
            perceptual_roughness: 0.4,
            ..default()
        })),
        Transform::from_xyz(-0.8, HULL.y / 2.0 + 0.5, 0.0),
    ));
}

/// Whether the camera's sky is Bevy's atmosphere (else the procedural clear sky).
#[derive(Resource)]
struct SkyChoice(bool);

/// The camera, with its sky (and the headless target when there is one).
fn add_camera(
    mut commands: Commands,
    mut images: ResMut<Assets<Image>>,
    sky: Res<SkyChoice>,
    headless: Option<Res<headless::OceanScreenshotTarget>>,
) {
    let sky = if sky.0 {
        OceanSky::Atmosphere
    } else {
        OceanSky::Equirectangular {
            image: images.add(clear_sky_image(SUN.normalize())),
            brightness: 4000.0,
        }
    };
    let mut camera = commands.spawn((
        Camera3d::default(),
        sky,
        Exposure { ev100: 13.0 },
        Transform::from_xyz(-16.0, 7.0, 18.0).looking_at(Vec3::new(2.0, 0.0, 0.0), Vec3::Y),
    ));
    if let Some(headless) = headless {
        camera.insert(headless.render_target());
    }
}

/// The keys set the helm.
fn read_keys(keys: Res<ButtonInput<KeyCode>>, mut helm: ResMut<Helm>) {
    let axis = |plus: [KeyCode; 2], minus: [KeyCode; 2]| {
        f32::from(u8::from(keys.any_pressed(plus))) - f32::from(u8::from(keys.any_pressed(minus)))
    };
    let new = Helm {
        throttle: axis(
            [KeyCode::KeyW, KeyCode::ArrowUp],
            [KeyCode::KeyS, KeyCode::ArrowDown],
        ),
        turn: axis(
            [KeyCode::KeyA, KeyCode::ArrowLeft],
            [KeyCode::KeyD, KeyCode::ArrowRight],
        ),
    };
    helm.set_if_neq(new);
}

/// The propeller pushes along the hull and the rudder turns it, while the hull is in the water.
fn drive_boat(helm: Res<Helm>, mut boat: Query<(Forces, &OceanBuoyancyState), With<Boat>>) {
    let Ok((mut forces, state)) = boat.single_mut() else {
        return;
    };
    if state.submerged_volume <= 0.0 {
        return;
    }
    let rotation = forces.rotation().0;
    let ahead = (rotation * Vec3::X).with_y(0.0).normalize_or_zero();
    let (throttle, turn) = (helm.throttle.clamp(-1.0, 1.0), helm.turn.clamp(-1.0, 1.0));
    forces.apply_force(ahead * THRUST * throttle);
    forces.apply_torque(Vec3::Y * HELM * turn);
}

/// The camera keeps its offset from the boat, turning to look at it.
fn follow_boat(
    boat: Query<&Transform, With<Boat>>,
    mut cameras: Query<&mut Transform, (With<Camera3d>, Without<Boat>)>,
    mut offset: Local<Option<Vec3>>,
) {
    let Ok(boat) = boat.single() else {
        return;
    };
    let at = boat.translation.with_y(0.0);
    for mut camera in &mut cameras {
        let offset = *offset.get_or_insert(camera.translation - at);
        *camera = Transform::from_translation(at + offset).looking_at(at, Vec3::Y);
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use bevy::time::TimeUpdateStrategy;
    use bevy_ocean::{
        query::{OceanWaveQuerySettings, OceanWavesPlugin},
        sea::OceanSeaPlugin,
        sim::OceanClock,
    };

    use super::*;

    #[test]
    fn arguments_are_checked() {
        let options = parse_args(["--screenshot", "a.png"].map(String::from).into_iter());
        let options = options.unwrap();
        assert_eq!(options.frames, Some(120));
        for bad in [
            &["--frames"][..],
            &["--frames", "0"],
            &["--frames", "-3"],
            &["--screenshot"],
            &["--far", "10"],
            &["--sky"],
            &["--sky", "gradient"],
        ] {
            let error = parse_args(bad.iter().map(ToString::to_string))
                .err()
                .unwrap_or_else(|| panic!("{bad:?} accepted"));
            assert!(!error.contains('\n'), "{error}");
        }
    }

    /// The harbour without a renderer: `seconds` of frames at 60 fps with the helm at `helm`,
    /// each frame on the fields of its time; the boat's and the buoys' positions at the end.
    fn harbour(helm: Helm, seconds: f64) -> (Vec3, Vec3, Vec<Vec3>) {
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, TransformPlugin, AssetPlugin::default()))
            .init_asset::<Mesh>()
            .init_asset::<StandardMaterial>()
            .init_resource::<OceanClock>()
            .insert_resource(OceanSettings {
                wind_speed: 12.0,
                ..default()
            })
            .insert_resource(OceanWaveQuerySettings {
                cpu_share: 1.0,
                ..default()
            })
            .add_plugins((OceanSeaPlugin, OceanWavesPlugin))
            .add_systems(PreUpdate, bevy_ocean::sim::advance_ocean_clock)
            .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
                1.0 / 60.0,
            )));
        add_harbour(&mut app);
        app.insert_resource(helm);
        // Avian registers some of its resources when the app is finished.
        headless::finish(&mut app);
        let boat_at = |world: &mut World| {
            world
                .query_filtered::<&Position, With<Boat>>()
                .single(world)
                .unwrap()
                .0
        };
        let mut start = None;
        for _ in 0..(seconds * 60.0) as usize {
            app.update();
            let mut waves = app.world_mut().resource_mut::<OceanWaves>();
            assert!(
                waves.wait_for_current_fields(Duration::from_secs(20)),
                "no fields"
            );
            start.get_or_insert(boat_at(app.world_mut()));
        }
        let world = app.world_mut();
        let boat = boat_at(world);
        let buoys = world
            .query_filtered::<&Position, (With<OceanBuoyancy>, Without<Boat>)>()
            .iter(world)
            .map(|p| p.0)
            .collect();
        (start.unwrap_or(boat), boat, buoys)
    }

    #[test]
    fn the_buoys_ride_their_moorings_and_the_boat_answers_the_helm() {
        let (start, still, buoys) = harbour(Helm::default(), 20.0);
        let (_, driven, _) = harbour(
            Helm {
                throttle: 1.0,
                turn: 0.0,
            },
            20.0,
        );
        eprintln!(
            "boat adrift {:.1} m, under way {:.1} m; buoy heights {:?}",
            (still - start).xz().length(),
            (driven - start).xz().length(),
            buoys
                .iter()
                .map(|b| (b.y * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
        assert_eq!(buoys.len(), BUOYS.len());
        for buoy in &buoys {
            assert!(buoy.is_finite());
            // Afloat (the sea's crests and troughs are within ±2.5 m), on its line.
            assert!(buoy.y.abs() < 3.0, "{buoy}");
            let line = BUOYS
                .iter()
                .map(|at| (*buoy - Vec3::new(at.x, -ANCHOR_DEPTH, at.y)).length())
                .fold(f32::INFINITY, f32::min);
            assert!(line < LINE_LENGTH + 1.0, "{buoy}: {line} m from its anchor");
        }
        assert!(still.is_finite() && driven.is_finite());
        assert!(
            still.y.abs() < 3.0 && driven.y.abs() < 3.0,
            "{still} {driven}"
        );
        // Under way it goes ahead (+x), tens of metres in 20 s; adrift it stays near.
        assert!(driven.x - start.x > 15.0, "{start} → {driven}");
        assert!((still - start).xz().length() < 8.0, "{start} → {still}");
    }
}
