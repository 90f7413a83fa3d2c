//! Floating bodies driven by the CPU wave queries ([`OceanWaves`]), no physics engine: moored
//! buoys and a simple boat hull, each sampled at several points, bob, pitch and roll on the
//! waves.
//!
//! Each body is a rigid body with mass and inertia, integrated here; its sample points
//! ([`OceanBuoyancy`]) each carry a share of its volume, and the water pushes at them with
//! [`OceanBuoyancy::force_at`]: pressure along the surface normal (`ρ g V_i f_i`, f_i the
//! submerged fraction of the point's slab) and drag. The forces act at the points, so a hull on
//! a slope pitches and rolls. The same forces on Avian rigid bodies are `buoyancy_avian`.
//!
//! Far from the origin: `--far KM` puts the scene KM km out along both axes of the sea, and
//! `--sail` sets the boat on a steady course (3 m/s along +x; heave, pitch and roll free) with
//! the camera following it. The
//! example keeps Bevy's coordinates small with a floating origin: when the boat is more than
//! [`Voyage::recentre_beyond`] from the world's origin, every entity moves back by the boat's
//! position and [`OceanOrigin`] takes the shift, so the sea stays put. `--no-floating-origin`
//! places the scene at its f32 world position instead, as a game without one would: at 1000 km
//! the f32 positions step by 6 cm, and the boat jerks and stalls.
//!
//! `cargo run --release --example buoyancy` opens a window;
//! `cargo run --release --example buoyancy -- --far 1000 --sail` sails 1000 km out;
//! `cargo run --release --example buoyancy -- --frames 300 --screenshot buoys.png` renders 300
//! frames headless and writes the last one.

use bevy::{camera::Exposure, light::light_consts::lux, math::DVec2, prelude::*};
use bevy_ocean::{buoyancy::OceanBuoyancyPoint, headless, prelude::*};

/// The farthest `--far` accepts, km (10⁸ m: f64 sea positions stay exact to 10⁻⁸ m).
const MAX_FAR_KM: f64 = 100_000.0;
/// The sailing boat's speed over the ground, m/s, along +x.
const SAILING_SPEED: f32 = 3.0;

/// The acceleration of gravity, m/s².
const GRAVITY: f32 = 9.81;

/// A floating rigid body.
#[derive(Component)]
struct Floater {
    mass: f32,
    /// Principal moments of inertia (body axes), kg m².
    inertia: Vec3,
    /// Sample points in body space and the water's density and drag.
    buoyancy: OceanBuoyancy,
    velocity: Vec3,
    angular_velocity: Vec3,
    /// How it moves horizontally: moored or on a course.
    hold: Hold,
}

/// A floating body's horizontal motion (heave, pitch and roll are free in both).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Hold {
    /// Moored at a world position (x, z), m: a slack line.
    Moored(Vec2),
    /// On a steady course at a velocity (x, z), m/s: a motor boat holding its speed.
    Course(Vec2),
}

/// Marks the boat (the camera follows it when it sails).
#[derive(Component)]
struct Boat;

/// Where the scene is and how the world keeps its coordinates small.
#[derive(Resource, Clone, Copy, Debug)]
struct Voyage {
    /// Sea coordinates of the scene's centre, m.
    start: DVec2,
    /// Whether the boat sails.
    sail: bool,
    /// With a floating origin, the boat's largest distance from the world's origin before the
    /// world re-centres on it, m; `None`: the scene sits at its world position `start`.
    recentre_beyond: Option<f32>,
}

impl Voyage {
    /// The world position of the scene's centre, and the [`OceanOrigin`] that goes with it.
    fn placement(&self) -> (Vec3, OceanOrigin) {
        match self.recentre_beyond {
            Some(_) => (Vec3::ZERO, OceanOrigin { offset: self.start }),
            None => (
                Vec3::new(self.start.x as f32, 0.0, self.start.y as f32),
                OceanOrigin::default(),
            ),
        }
    }
}

struct Options {
    frames: Option<u32>,
    screenshot: Option<std::path::PathBuf>,
    voyage: Voyage,
}

fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Options, String> {
    let mut options = Options {
        frames: None,
        screenshot: None,
        voyage: Voyage {
            start: DVec2::ZERO,
            sail: false,
            recentre_beyond: Some(200.0),
        },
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
            "--far" => {
                let value = args.next().ok_or("--far needs a distance in km")?;
                let km: f64 = value
                    .parse()
                    .ok()
                    .filter(|km: &f64| (0.0..=MAX_FAR_KM).contains(km))
                    .ok_or_else(|| {
                        format!("--far: '{value}' is not a distance in [0, {MAX_FAR_KM}] km")
                    })?;
                options.voyage.start = DVec2::splat(km * 1000.0);
            }
            "--sail" => options.voyage.sail = true,
            "--no-floating-origin" => options.voyage.recentre_beyond = None,
            other => {
                return Err(format!(
                    "unknown argument '{other}' (use --frames N --screenshot PATH --far KM \
                     --sail --no-floating-origin)"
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
    app.add_plugins(OceanPlugin).insert_resource(OceanSettings {
        wind_speed: 12.0,
        ..default()
    });
    add_voyage(&mut app, options.voyage);
    if !headless {
        app.run();
        return;
    }
    if let Err(message) = run_headless(&mut app, &options) {
        eprintln!("buoyancy: {message}");
        std::process::exit(1);
    }
}

/// The scene and its systems: bodies float, the boat sails, the camera follows, the world
/// re-centres.
fn add_voyage(app: &mut App, voyage: Voyage) {
    app.insert_resource(voyage)
        .insert_resource(voyage.placement().1)
        .add_systems(Startup, setup)
        .add_systems(Update, (float, recentre_world, follow_boat).chain());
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
    voyage: Res<Voyage>,
) {
    let (centre, _) = voyage.placement();
    commands.spawn((OceanSurface::default(), Transform::from_translation(centre)));
    let mut camera = commands.spawn((
        Camera3d::default(),
        OceanSky::Atmosphere,
        Exposure { ev100: 13.0 },
        Transform::from_translation(centre + Vec3::new(-14.0, 6.0, 16.0))
            .looking_at(centre + Vec3::new(2.0, 0.0, 0.0), Vec3::Y),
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
        .map(|position| OceanBuoyancyPoint {
            position,
            volume,
            height: slab,
        })
        .to_vec();
        commands.spawn((
            Mesh3d(buoy_mesh.clone()),
            MeshMaterial3d(red.clone()),
            Transform::from_translation(centre + Vec3::new(x, 0.5, z)),
            Floater {
                mass: 300.0,
                inertia: Vec3::new(80.0, 40.0, 80.0),
                buoyancy: OceanBuoyancy::with_points(points),
                velocity: Vec3::ZERO,
                angular_velocity: Vec3::ZERO,
                hold: Hold::Moored(centre.xz() + Vec2::new(x, z)),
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
            points.push(OceanBuoyancyPoint {
                position: p,
                volume: hull.x * hull.y * hull.z / 6.0,
                height: hull.y,
            });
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
        Transform::from_translation(centre + Vec3::new(3.0, 0.3, 0.0)),
        Floater {
            mass,
            inertia: mass / 12.0
                * Vec3::new(
                    hull.y * hull.y + hull.z * hull.z,
                    hull.x * hull.x + hull.z * hull.z,
                    hull.x * hull.x + hull.y * hull.y,
                ),
            buoyancy: OceanBuoyancy::with_points(points),
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            hold: if voyage.sail {
                Hold::Course(Vec2::X * SAILING_SPEED)
            } else {
                Hold::Moored(centre.xz() + Vec2::new(3.0, 0.0))
            },
        },
        Boat,
        Name::new("boat"),
    ));
}

/// The water's forces and gravity, integrated with semi-implicit Euler in sub-steps.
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
            .buoyancy
            .points
            .iter()
            .map(|p| transform.transform_point(p.position))
            .collect();
        // Sea coordinates: the world's, unless the app moves its origin.
        let xz: Vec<DVec2> = world_points.iter().map(|p| origin.to_sea(*p)).collect();
        let water = waves.sample_many(&xz);
        for _ in 0..steps {
            let mut force = Vec3::new(0.0, -body.mass * GRAVITY, 0.0);
            let mut torque = Vec3::ZERO;
            for (point, water) in body.buoyancy.points.iter().zip(&water) {
                let p = transform.transform_point(point.position);
                let point_velocity =
                    body.velocity + body.angular_velocity.cross(p - transform.translation);
                let (f, _) = body
                    .buoyancy
                    .force_at(point, p, point_velocity, water, GRAVITY);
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
            // The horizontal motion is held: moored in place, or on course.
            match body.hold {
                Hold::Moored(at) => {
                    transform.translation.x = at.x;
                    transform.translation.z = at.y;
                    body.velocity.x = 0.0;
                    body.velocity.z = 0.0;
                }
                Hold::Course(velocity) => {
                    transform.translation += (velocity - body.velocity.xz()).extend(0.0).xzy() * h;
                    body.velocity.x = velocity.x;
                    body.velocity.z = velocity.y;
                }
            }
        }
        if !transform.translation.is_finite() || !transform.rotation.is_finite() {
            // Never leave a body in NaN: put it back on the water.
            let at = match body.hold {
                Hold::Moored(at) => at,
                Hold::Course(_) => transform.translation.xz(),
            };
            let at = if at.is_finite() { at } else { Vec2::ZERO };
            transform.translation = Vec3::new(at.x, 0.0, at.y);
            transform.rotation = Quat::IDENTITY;
            body.velocity = Vec3::ZERO;
            body.angular_velocity = Vec3::ZERO;
        }
    }
}

/// The floating origin: when the boat is farther than [`Voyage::recentre_beyond`] from the
/// world's origin, every entity moves back by its horizontal position and [`OceanOrigin`] takes
/// the shift (the sea stays where it was).
fn recentre_world(
    voyage: Res<Voyage>,
    mut origin: ResMut<OceanOrigin>,
    boat: Query<Entity, With<Boat>>,
    mut roots: Query<&mut Transform, Without<ChildOf>>,
    mut bodies: Query<&mut Floater>,
) {
    let (Some(beyond), Ok(boat)) = (voyage.recentre_beyond, boat.single()) else {
        return;
    };
    let Ok(at) = roots.get(boat).map(|t| t.translation.xz()) else {
        return;
    };
    if at.length() <= beyond {
        return;
    }
    for mut transform in &mut roots {
        transform.translation -= Vec3::new(at.x, 0.0, at.y);
    }
    for mut body in &mut bodies {
        if let Hold::Moored(mooring) = &mut body.hold {
            *mooring -= at;
        }
    }
    origin.offset += at.as_dvec2();
}

/// The camera keeps its place beside the sailing boat.
fn follow_boat(
    voyage: Res<Voyage>,
    boat: Query<&Transform, With<Boat>>,
    mut cameras: Query<&mut Transform, (With<Camera3d>, Without<Boat>)>,
    mut offset: Local<Option<Vec3>>,
) {
    let (true, Ok(boat)) = (voyage.sail, boat.single()) else {
        return;
    };
    let at = boat.translation.with_y(0.0);
    for mut camera in &mut cameras {
        let offset = *offset.get_or_insert(camera.translation - at);
        camera.translation = at + offset;
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use bevy::{math::DVec3, time::TimeUpdateStrategy};
    use bevy_ocean::{
        query::{OceanWaveQuerySettings, OceanWavesPlugin},
        sea::OceanSeaPlugin,
        settings::{OceanCascade, OceanCascadeLayout},
        sim::OceanClock,
    };

    use super::*;

    fn parse(list: &[&str]) -> Result<Options, String> {
        parse_args(list.iter().map(ToString::to_string))
    }

    #[test]
    fn arguments_are_checked() {
        let options = parse(&["--far", "1000", "--sail"]).unwrap();
        assert_eq!(options.voyage.start, DVec2::splat(1e6));
        assert!(options.voyage.sail && options.voyage.recentre_beyond.is_some());
        let options = parse(&["--no-floating-origin"]).unwrap();
        assert!(options.voyage.recentre_beyond.is_none() && !options.voyage.sail);
        for bad in [
            &["--far"][..],
            &["--far", "-1"],
            &["--far", "NaN"],
            &["--far", "inf"],
            &["--far", "1e9"],
            &["--far", "ten"],
            &["--frames", "0"],
            &["--sails"],
        ] {
            let error = parse(bad)
                .err()
                .unwrap_or_else(|| panic!("{bad:?} accepted"));
            assert!(!error.contains('\n'), "{error}");
        }
    }

    /// The boat's sea position (x, height, z), m, every frame of `seconds` of a voyage at 30
    /// frames per second, with the example's systems and the CPU queries (no renderer).
    fn sail(voyage: Voyage, seconds: f64) -> Vec<DVec3> {
        let dt = 1.0 / 30.0;
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, TransformPlugin, AssetPlugin::default()))
            .init_asset::<Mesh>()
            .init_asset::<StandardMaterial>()
            .init_resource::<OceanClock>()
            .insert_resource(OceanSettings {
                wind_speed: 12.0,
                cascade_layout: OceanCascadeLayout::Explicit,
                cascades: [512.0, 64.0, 8.0]
                    .map(|tile_length| OceanCascade { tile_length })
                    .to_vec(),
                ..default()
            })
            // The whole of a core for the queries: each frame waits for its fields.
            .insert_resource(OceanWaveQuerySettings {
                cpu_share: 1.0,
                ..default()
            })
            .add_plugins((OceanSeaPlugin, OceanWavesPlugin))
            .add_systems(PreUpdate, bevy_ocean::sim::advance_ocean_clock);
        add_voyage(&mut app, voyage);
        // The first frame takes no time: every voyage starts on the same sea at the same time.
        app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::ZERO));
        app.update();
        app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            dt,
        )));
        let mut boat = app.world_mut().query_filtered::<&Transform, With<Boat>>();
        let mut track = Vec::new();
        for _ in 0..(seconds / dt) as usize {
            // Every frame reads the fields of the frame before, so that two voyages are the
            // same voyage (the background evaluation's timing would otherwise decide which
            // fields a frame reads, and the bodies' motion amplifies the difference).
            let mut waves = app.world_mut().resource_mut::<OceanWaves>();
            assert!(
                waves.wait_for_current_fields(Duration::from_secs(20)),
                "no fields"
            );
            app.update();
            let world = app.world_mut();
            let at = boat.single(world).unwrap().translation;
            let offset = world.resource::<OceanOrigin>().offset;
            track.push(DVec3::new(
                offset.x + f64::from(at.x),
                f64::from(at.y),
                offset.y + f64::from(at.z),
            ));
        }
        track
    }

    /// The largest distance between two tracks of the same length, m.
    fn deviation(a: &[DVec3], b: &[DVec3], shift: DVec3) -> f64 {
        a.iter()
            .zip(b)
            .map(|(p, q)| (*q - shift - *p).length())
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_boat_sails_a_thousand_kilometres_out_as_steadily_as_at_the_origin() {
        // 1000 km out to a whole number of the sea's repeat (its first tile: the tiles are
        // 512, 64 and 8 m, exact in f32), so the boat meets the very waves it meets at the
        // origin: the voyages must be the same voyage.
        let far = (1e6f64 / 512.0).round() * 512.0;
        let voyage = |start: f64, floating: bool| Voyage {
            start: DVec2::splat(start),
            sail: true,
            recentre_beyond: floating.then_some(50.0),
        };
        let seconds = 40.0;
        let home = sail(voyage(0.0, true), seconds);
        let away = sail(voyage(far, true), seconds);
        let naive = sail(voyage(far, false), seconds);
        let shift = DVec3::new(far, 0.0, far);
        let sailed = (home[home.len() - 1] - home[0]).with_y(0.0).length();
        let (away_off, naive_off) = (
            deviation(&home, &away, shift),
            deviation(&home, &naive, shift),
        );
        eprintln!(
            "sailed {sailed:.1} m; {far:.0} m out the track is the origin's to {away_off:.2e} m \
             with a floating origin, {naive_off:.2e} m without"
        );
        // It sails (several re-centrings of the world on the way).
        assert!(sailed > 100.0, "{sailed}");
        // Measured: 2.2·10⁻⁶ m (the f32 world positions' rounding).
        assert!(
            away_off < 1e-4,
            "1000 km out the voyage differs by {away_off} m"
        );
        // The world re-centred without a jump in the boat's sea position.
        let largest_step = away
            .windows(2)
            .map(|w| (w[1] - w[0]).with_y(0.0).length())
            .fold(0.0, f64::max);
        assert!(largest_step < 0.5, "{largest_step} m in one frame");
        // The test sees precision loss: the same voyage in f32 world coordinates is another.
        assert!(
            naive_off > 0.1 && naive_off > 10.0 * away_off,
            "without a floating origin the voyage differs by only {naive_off} m"
        );
    }
}
