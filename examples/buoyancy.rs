//! Floating bodies driven by the CPU wave queries ([`OceanWaves`]), no physics engine: moored
//! buoys and a simple boat hull, each sampled at several points, bob, pitch and roll on the
//! waves.
//!
//! Each body is a rigid body with mass and inertia; every sample point carries a share of its
//! volume and pushes up with Archimedes' force `ρ g V_i f_i` (f_i: the submerged fraction of the
//! point's slab, from the water height above it), with linear and angular damping from the
//! water. The forces act at the points, so a hull on a slope pitches and rolls.
//!
//! `cargo run --release --example buoyancy` opens a window;
//! `cargo run --release --example buoyancy -- --frames 300 --screenshot buoys.png` renders 300
//! frames headless and writes the last one.

use bevy::{camera::Exposure, light::light_consts::lux, math::DVec2, prelude::*};
use bevy_ocean::{headless, prelude::*};

/// Density of sea water, kg/m³.
const WATER_DENSITY: f32 = 1025.0;
const GRAVITY: f32 = 9.81;

/// A floating rigid body.
#[derive(Component)]
struct Floater {
    mass: f32,
    /// Principal moments of inertia (body axes), kg m².
    inertia: Vec3,
    /// Sample points in body space, m, each with its volume share, m³, and slab height, m.
    points: Vec<(Vec3, f32, f32)>,
    velocity: Vec3,
    angular_velocity: Vec3,
    /// Where it is moored (horizontal position kept).
    mooring: Vec2,
}

struct Options {
    frames: Option<u32>,
    screenshot: Option<std::path::PathBuf>,
}

fn parse_args() -> Result<Options, String> {
    let mut options = Options {
        frames: None,
        screenshot: None,
    };
    let mut args = std::env::args().skip(1);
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
            other => {
                return Err(format!(
                    "unknown argument '{other}' (use --frames N --screenshot PATH)"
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
    let options = match parse_args() {
        Ok(options) => options,
        Err(message) => {
            eprintln!("buoyancy: {message}");
            std::process::exit(2);
        }
    };
    let mut app = App::new();
    let headless = options.screenshot.is_some();
    if headless {
        // A steady 60 frames per simulated second, whatever the machine.
        headless::add_headless_plugins(&mut app, 1.0 / 60.0);
        headless::add_screenshot_target(&mut app, UVec2::new(1280, 720));
    } else {
        app.add_plugins(DefaultPlugins);
    }
    app.add_plugins(OceanPlugin)
        .insert_resource(OceanSettings {
            wind_speed: 12.0,
            ..default()
        })
        .add_systems(Startup, setup)
        .add_systems(Update, float);
    if !headless {
        app.run();
        return;
    }
    if let Err(message) = run_headless(&mut app, &options) {
        eprintln!("buoyancy: {message}");
        std::process::exit(1);
    }
}

/// Runs `frames` frames and writes the last one as a PNG.
fn run_headless(app: &mut App, options: &Options) -> Result<(), String> {
    let path = options.screenshot.as_ref().expect("headless has a path");
    let run = headless::HeadlessRun {
        frames: options.frames.unwrap_or(120),
        screenshot: Some(path.clone()),
        ..default()
    };
    run.run(app)?;
    println!("wrote {}", path.display());
    Ok(())
}

fn setup(
    mut commands: Commands,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
    headless: Option<Res<headless::OceanScreenshotTarget>>,
) {
    commands.spawn(OceanSurface::default());
    let mut camera = commands.spawn((
        Camera3d::default(),
        OceanSky::Atmosphere,
        Exposure { ev100: 13.0 },
        Transform::from_xyz(-14.0, 6.0, 16.0).looking_at(Vec3::new(2.0, 0.0, 0.0), Vec3::Y),
    ));
    if let Some(headless) = headless {
        camera.insert(headless.render_target());
    }
    commands.spawn((
        DirectionalLight {
            illuminance: lux::RAW_SUNLIGHT,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::default().looking_to(Vec3::new(-0.5, -0.6, -0.6), Vec3::Y),
    ));

    // Buoys: cylinders 1 m across, 1.6 m tall, 300 kg (float about 0.37 m deep).
    let buoy_mesh = meshes.add(Cylinder::new(0.5, 1.6));
    let red = materials.add(StandardMaterial {
        base_color: Color::srgb(0.85, 0.15, 0.1),
        perceptual_roughness: 0.6,
        ..default()
    });
    for (i, x) in [-6.0f32, 0.0, 6.0, 12.0].into_iter().enumerate() {
        let z = if i % 2 == 0 { -3.0 } else { 3.0 };
        let r = 0.5f32;
        let slab = 1.6;
        let volume = std::f32::consts::PI * r * r * slab / 5.0;
        let points = [
            Vec3::ZERO,
            Vec3::X * r,
            -Vec3::X * r,
            Vec3::Z * r,
            -Vec3::Z * r,
        ]
        .map(|p| (p - Vec3::Y * 0.0, volume, slab))
        .to_vec();
        commands.spawn((
            Mesh3d(buoy_mesh.clone()),
            MeshMaterial3d(red.clone()),
            Transform::from_xyz(x, 0.5, z),
            Floater {
                mass: 300.0,
                inertia: Vec3::new(80.0, 40.0, 80.0),
                points,
                velocity: Vec3::ZERO,
                angular_velocity: Vec3::ZERO,
                mooring: Vec2::new(x, z),
            },
            Name::new(format!("buoy {i}")),
        ));
    }

    // A boat hull: a 6 × 1.2 × 2.2 m box, 3 t, sampled at 3 × 2 points along and across.
    let hull = Vec3::new(6.0, 1.2, 2.2);
    let mut points = Vec::new();
    for i in 0..3 {
        for j in 0..2 {
            let p = Vec3::new(
                (i as f32 - 1.0) * hull.x / 3.0,
                0.0,
                (j as f32 - 0.5) * hull.z / 2.0,
            );
            points.push((p, hull.x * hull.y * hull.z / 6.0, hull.y));
        }
    }
    let mass = 3000.0;
    commands.spawn((
        Mesh3d(meshes.add(Cuboid::new(hull.x, hull.y, hull.z))),
        MeshMaterial3d(materials.add(StandardMaterial {
            base_color: Color::srgb(0.9, 0.9, 0.85),
            perceptual_roughness: 0.5,
            ..default()
        })),
        Transform::from_xyz(3.0, 0.3, 0.0),
        Floater {
            mass,
            inertia: mass / 12.0
                * Vec3::new(
                    hull.y * hull.y + hull.z * hull.z,
                    hull.x * hull.x + hull.z * hull.z,
                    hull.x * hull.x + hull.y * hull.y,
                ),
            points,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            mooring: Vec2::new(3.0, 0.0),
        },
        Name::new("boat"),
    ));
}

/// Buoyancy, gravity and water damping, integrated with semi-implicit Euler in sub-steps.
fn float(
    time: Res<Time>,
    mut waves: ResMut<OceanWaves>,
    origin: Res<OceanOrigin>,
    mut bodies: Query<(&mut Transform, &mut Floater)>,
) {
    let dt = time.delta_secs().min(0.05);
    if dt <= 0.0 {
        return;
    }
    let steps = 4;
    let h = dt / steps as f32;
    for (mut transform, mut body) in &mut bodies {
        // The water under every point this frame (one query batch per body).
        let world_points: Vec<Vec3> = body
            .points
            .iter()
            .map(|(p, _, _)| transform.transform_point(*p))
            .collect();
        // Sea coordinates: the world's, unless the app moves its origin.
        let xz: Vec<DVec2> = world_points.iter().map(|p| origin.to_sea(*p)).collect();
        let water = waves.sample_many(&xz);
        for _ in 0..steps {
            let mut force = Vec3::new(0.0, -body.mass * GRAVITY, 0.0);
            let mut torque = Vec3::ZERO;
            for (k, (local, volume, slab)) in body.points.iter().enumerate() {
                let p = transform.transform_point(*local);
                let depth = water[k].height as f32 - (p.y - slab / 2.0);
                let submerged = (depth / slab).clamp(0.0, 1.0);
                if submerged <= 0.0 {
                    continue;
                }
                let lift = Vec3::Y * WATER_DENSITY * GRAVITY * volume * submerged;
                // Water drag on the point's vertical motion relative to the surface.
                let point_velocity =
                    body.velocity + body.angular_velocity.cross(p - transform.translation);
                let water_velocity = water[k].velocity.as_vec3();
                let drag = (water_velocity - point_velocity) * (600.0 * submerged * volume);
                let f = lift + drag;
                force += f;
                torque += (p - transform.translation).cross(f);
            }
            let acceleration = force / body.mass;
            body.velocity += acceleration * h;
            // Inertia in body axes.
            let rotation = transform.rotation;
            let local_torque = rotation.inverse() * torque;
            let local_alpha = local_torque / body.inertia;
            body.angular_velocity += rotation * local_alpha * h;
            body.angular_velocity *= 1.0 - (0.8 * h).min(1.0);
            let velocity = body.velocity;
            transform.translation += velocity * h;
            let w = body.angular_velocity;
            if w.length_squared() > 0.0 {
                transform.rotation =
                    (Quat::from_scaled_axis(w * h) * transform.rotation).normalize();
            }
            // Moored: the horizontal position stays (a slack line), yaw does not drift.
            let mooring = body.mooring;
            transform.translation.x = mooring.x;
            transform.translation.z = mooring.y;
            body.velocity.x = 0.0;
            body.velocity.z = 0.0;
        }
        if !transform.translation.is_finite() || !transform.rotation.is_finite() {
            // Never leave a body in NaN: put it back on the water.
            transform.translation = Vec3::new(body.mooring.x, 0.0, body.mooring.y);
            transform.rotation = Quat::IDENTITY;
            body.velocity = Vec3::ZERO;
            body.angular_velocity = Vec3::ZERO;
        }
    }
}
