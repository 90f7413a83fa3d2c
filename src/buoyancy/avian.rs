//! Buoyancy of Avian rigid bodies ([`OceanAvianPlugin`], feature `avian`).
//!
//! Takes every Avian rigid body with an [`OceanBuoyancy`]: its collider (for its sample points),
//! pose, velocities and mass, and the water of [`OceanWaves`] at the time of each physics step;
//! produces the water's forces at the points through Avian's [`Forces`], before Avian's step
//! (in [`PhysicsSystems::First`] of the physics schedule, `FixedPostUpdate` unless the app runs
//! Avian elsewhere), and each body's [`OceanBuoyancyState`].
//!
//! The step's time: a fixed step runs behind the frame's clock by the fixed clock's lag, so the
//! water is sampled at the ocean clock's time less that lag (times the sea's time scale), the
//! time at the start of the step: the positions Avian integrates from.
//!
//! The sea level is the first [`OceanSurface`]'s height (0 without one); gravity is Avian's
//! [`Gravity`] (its length: the water pushes against it). Entities that are not rigid bodies,
//! bodies without mass, and bodies with neither points nor a collider on their entity are
//! skipped with one warning naming them.

use avian3d::prelude::*;
use bevy::{ecs::schedule::ScheduleLabel, math::DVec2, prelude::*};

use super::{OceanBuoyancy, OceanBuoyancyPoint};
use crate::{
    query::OceanWaves,
    sea::OceanSea,
    sim::OceanClock,
    surface::{OceanOrigin, OceanSurface},
};

/// What the buoyancy of a body is doing, updated every physics step (read it for splashes,
/// sounds or a boat's trim).
#[derive(Component, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Default)]
pub struct OceanBuoyancyState {
    /// The sample points in use, body space: [`OceanBuoyancy::points`], or those made from the
    /// collider.
    pub points: Vec<OceanBuoyancyPoint>,
    /// The volume the points stand for, m³.
    pub volume: f32,
    /// Their volume under water at the last step, m³.
    pub submerged_volume: f32,
    /// A warning about this body was given (it is skipped until its buoyancy or collider
    /// changes).
    warned: bool,
}

/// The buoyancy systems, in the physics schedule's [`PhysicsSystems::First`], in this order.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum OceanBuoyancySystems {
    /// Validates changed [`OceanBuoyancy`] and makes sample points from colliders.
    Prepare,
    /// Samples the water and applies the forces.
    Apply,
}

/// Buoyancy for Avian rigid bodies with [`OceanBuoyancy`]. Add it with Avian's
/// `PhysicsPlugins` and [`crate::OceanPlugin`] (or at least the sea and the wave queries).
pub struct OceanAvianPlugin {
    schedule: bevy::ecs::intern::Interned<dyn ScheduleLabel>,
}

impl OceanAvianPlugin {
    /// In the schedule Avian runs in (`PhysicsPlugins::new(schedule)`).
    pub fn new(schedule: impl ScheduleLabel) -> Self {
        Self {
            schedule: schedule.intern(),
        }
    }
}

impl Default for OceanAvianPlugin {
    /// In `FixedPostUpdate`, Avian's default.
    fn default() -> Self {
        Self::new(FixedPostUpdate)
    }
}

impl Plugin for OceanAvianPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<OceanBuoyancy>()
            .register_type::<OceanBuoyancyState>()
            .configure_sets(
                self.schedule,
                (OceanBuoyancySystems::Prepare, OceanBuoyancySystems::Apply)
                    .chain()
                    .in_set(PhysicsSystems::First),
            )
            .add_systems(
                self.schedule,
                (
                    prepare_ocean_buoyancy.in_set(OceanBuoyancySystems::Prepare),
                    apply_ocean_buoyancy.in_set(OceanBuoyancySystems::Apply),
                ),
            );
    }
}

/// A body's name in a warning.
fn label(entity: Entity, name: Option<&Name>) -> String {
    name.map_or_else(|| format!("{entity}"), |n| format!("'{n}' ({entity})"))
}

/// What [`prepare_ocean_buoyancy`] reads of a body.
type PreparedBody = (
    Entity,
    &'static mut OceanBuoyancy,
    Option<&'static mut OceanBuoyancyState>,
    Option<&'static Collider>,
    Option<&'static Name>,
    Has<RigidBody>,
);

/// Bodies whose buoyancy, or collider, is new or changed.
type ChangedBuoyancy = Or<(
    Changed<OceanBuoyancy>,
    Changed<Collider>,
    Without<OceanBuoyancyState>,
)>;

/// Validates new or changed [`OceanBuoyancy`] (clamped in place, one warning per field) and
/// makes the points of bodies that give none from their collider.
pub fn prepare_ocean_buoyancy(
    mut commands: Commands,
    mut bodies: Query<PreparedBody, ChangedBuoyancy>,
) {
    for (entity, mut buoyancy, state, collider, name, rigid) in &mut bodies {
        let mut valid = buoyancy.clone();
        for warning in valid.validate() {
            warn!("bevy_ocean: {}: {warning}", label(entity, name));
        }
        if valid != *buoyancy {
            *buoyancy.bypass_change_detection() = valid;
        }
        let points = if !buoyancy.points.is_empty() {
            buoyancy.points.clone()
        } else if let Some(collider) = collider {
            let bounds = collider.aabb(Vec3::ZERO, Quat::IDENTITY);
            OceanBuoyancy::points_in(bounds.min, bounds.max, buoyancy.resolution, |p| {
                collider.contains_point(Vec3::ZERO, Quat::IDENTITY, p)
            })
        } else {
            Vec::new()
        };
        let mut new = OceanBuoyancyState {
            volume: points.iter().map(|p| p.volume).sum(),
            points,
            ..default()
        };
        if !rigid {
            warn!(
                "bevy_ocean: OceanBuoyancy on {}: not an Avian rigid body (no RigidBody); it \
                 does not float",
                label(entity, name)
            );
            new.warned = true;
        } else if new.points.is_empty() {
            warn!(
                "bevy_ocean: OceanBuoyancy on {}: no points and no collider with volume on the \
                 entity; it does not float",
                label(entity, name)
            );
            new.warned = true;
        }
        match state {
            Some(mut state) => *state = new,
            None => {
                commands.entity(entity).insert(new);
            }
        }
    }
}

/// The ocean clock's time at the start of the running step, s.
fn step_time(time: &Time, frame: &Time<Virtual>, clock: &OceanClock, sea: &OceanSea) -> f64 {
    let start = time.elapsed_secs_f64() - time.delta_secs_f64();
    let lag = (frame.elapsed_secs_f64() - start).max(0.0);
    clock.seconds - lag * f64::from(sea.settings.time_scale)
}

/// What [`apply_ocean_buoyancy`] reads and writes of a body.
type FloatingBody = (
    Entity,
    Forces,
    &'static ComputedMass,
    &'static OceanBuoyancy,
    &'static mut OceanBuoyancyState,
    Option<&'static Name>,
);

/// Samples the water under every body's points at the step's time and applies its forces.
#[expect(clippy::too_many_arguments, reason = "a system's parameters")]
pub fn apply_ocean_buoyancy(
    time: Res<Time>,
    frame: Res<Time<Virtual>>,
    clock: Res<OceanClock>,
    sea: Res<OceanSea>,
    gravity: Res<Gravity>,
    origin: Option<Res<OceanOrigin>>,
    surfaces: Query<&GlobalTransform, With<OceanSurface>>,
    mut waves: ResMut<OceanWaves>,
    mut bodies: Query<FloatingBody>,
) {
    let origin = origin.map(|o| *o).unwrap_or_default();
    let sea_level = surfaces.iter().next().map_or(0.0, |t| t.translation().y);
    let g = gravity.0.length();
    let t = step_time(&time, &frame, &clock, &sea);
    // No crest of the sea reaches higher (eight standard deviations of the surface).
    let highest = sea_level + 2.0 * sea.significant_wave_height as f32;
    let mut world_points = Vec::new();
    let mut sea_points: Vec<DVec2> = Vec::new();
    for (entity, mut forces, mass, buoyancy, mut state, name) in &mut bodies {
        if state.warned || state.points.is_empty() {
            continue;
        }
        let m = mass.value();
        if !(m.is_finite() && m > 0.0) {
            warn!(
                "bevy_ocean: OceanBuoyancy on {}: the body has no mass (a dynamic rigid body \
                 with a collider or a Mass needs one); it does not float",
                label(entity, name)
            );
            state.warned = true;
            continue;
        }
        let (position, rotation) = (forces.position().0, forces.rotation().0);
        if !(position.is_finite() && rotation.is_finite()) {
            continue;
        }
        world_points.clear();
        world_points.extend(
            state
                .points
                .iter()
                .map(|p| position + rotation * p.position),
        );
        let lowest = state
            .points
            .iter()
            .zip(&world_points)
            .map(|(p, at)| at.y - 0.5 * p.height)
            .fold(f32::INFINITY, f32::min);
        if lowest > highest {
            state.submerged_volume = 0.0;
            continue;
        }
        sea_points.clear();
        sea_points.extend(world_points.iter().map(|&at| origin.to_sea(at)));
        let water = waves.sample_many_at(&sea_points, t);
        let mut submerged = 0.0;
        for ((point, &at), sample) in state.points.iter().zip(&world_points).zip(&water) {
            let mut sample = *sample;
            sample.height += f64::from(sea_level);
            let velocity = forces.velocity_at_point(at);
            let (force, volume) = buoyancy.force_at(point, at, velocity, &sample, g);
            if volume > 0.0 && force.is_finite() {
                forces.apply_force_at_point(force, at);
                submerged += volume;
            }
        }
        state.submerged_volume = submerged;
        if submerged > 0.0 && state.volume > 0.0 {
            let share = (submerged / state.volume).min(1.0);
            let spin = forces.angular_velocity();
            forces.apply_angular_acceleration(-buoyancy.angular_drag * share * spin);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use bevy::time::TimeUpdateStrategy;

    use super::*;
    use crate::{
        query::{OceanWaveQuerySettings, OceanWavesPlugin},
        sea::OceanSeaPlugin,
        settings::{OceanCascade, OceanCascadeLayout, OceanSettings},
        sim::advance_ocean_clock,
    };

    /// Frames of the tests, s.
    const FRAME: f64 = 1.0 / 60.0;

    /// A headless app with Avian, the sea of `settings`, its wave queries and buoyancy.
    fn app(settings: OceanSettings) -> App {
        let mut app = App::new();
        app.add_plugins((
            MinimalPlugins,
            TransformPlugin,
            AssetPlugin::default(),
            PhysicsPlugins::default(),
        ))
        .init_resource::<OceanClock>()
        .insert_resource(settings)
        // The whole of a core for the queries: the fields keep up with the frames.
        .insert_resource(OceanWaveQuerySettings {
            cpu_share: 1.0,
            ..default()
        })
        .add_plugins((
            OceanSeaPlugin,
            OceanWavesPlugin,
            OceanAvianPlugin::default(),
        ))
        .add_systems(PreUpdate, advance_ocean_clock)
        .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
            FRAME,
        )));
        // Avian registers some of its resources when the app is finished.
        crate::headless::finish(&mut app);
        app.update();
        wait_for_fields(&mut app);
        app
    }

    /// Waits for the fields of the frame's time, so that the water does not depend on the
    /// machine's speed.
    fn wait_for_fields(app: &mut App) {
        let mut waves = app.world_mut().resource_mut::<OceanWaves>();
        assert!(
            waves.wait_for_current_fields(Duration::from_secs(20)),
            "no fields"
        );
    }

    /// Runs `seconds` of frames, each with the fields of its time, then `each`.
    fn run(app: &mut App, seconds: f64, mut each: impl FnMut(&mut World)) {
        for _ in 0..(seconds / FRAME).round() as usize {
            app.update();
            wait_for_fields(app);
            each(app.world_mut());
        }
    }

    /// Calm water: no wind, no waves.
    fn calm() -> OceanSettings {
        OceanSettings {
            wind_speed: 0.0,
            ..default()
        }
    }

    /// A dynamic box of `size` (m) and density `density` (kg/m³) at `at`, floating.
    fn spawn_box(app: &mut App, size: Vec3, density: f32, at: Vec3) -> Entity {
        app.world_mut()
            .spawn((
                RigidBody::Dynamic,
                Collider::cuboid(size.x, size.y, size.z),
                ColliderDensity(density),
                Transform::from_translation(at),
                OceanBuoyancy::default(),
            ))
            .id()
    }

    fn position(world: &World, body: Entity) -> Vec3 {
        world.get::<Position>(body).expect("a body").0
    }

    #[test]
    fn a_light_box_floats_at_its_density_ratio_and_a_heavy_one_sinks() {
        let mut app = app(calm());
        // Flat, so that it floats level: a cube this light would roll over (its metacentre is
        // below its centre of mass), and so does a cube of Avian's.
        let size = Vec3::new(2.0, 0.5, 2.0);
        let light = spawn_box(&mut app, size, 500.0, Vec3::new(0.0, 0.3, 0.0));
        let heavy = spawn_box(&mut app, size, 1100.0, Vec3::new(5.0, 0.0, 0.0));
        let mut drafts = Vec::new();
        run(&mut app, 20.0, |world| {
            drafts.push(size.y / 2.0 - position(world, light).y);
        });
        let world = app.world();
        // The last second: settled.
        let last = &drafts[drafts.len() - 60..];
        let draft = last.iter().sum::<f32>() / last.len() as f32;
        let expected = 500.0 / 1025.0 * size.y;
        let spread = last.iter().fold(0.0f32, |m, d| m.max((d - draft).abs()));
        eprintln!(
            "draft {draft:.4} m against {expected:.4} m (ρ_b/ρ_w of its height), ±{spread:.1e} m"
        );
        assert!((draft - expected).abs() < 0.02 * size.y, "draft {draft}");
        assert!(spread < 0.005, "still moving: ±{spread}");
        let tilt = world.get::<Rotation>(light).unwrap().0 * Vec3::Y;
        assert!(tilt.angle_between(Vec3::Y) < 0.01, "tilted to {tilt}");
        let state = world.get::<OceanBuoyancyState>(light).unwrap();
        // Cells of 2/3 m: 3 × 1 × 3.
        assert_eq!(state.points.len(), 9);
        assert!((state.volume - 2.0).abs() < 1e-5, "{}", state.volume);
        // The heavy box goes down at its terminal speed in the drag, and keeps going.
        let sunk = position(world, heavy).y;
        let speed = world.get::<LinearVelocity>(heavy).unwrap().0.y;
        eprintln!("the heavy box is at {sunk:.2} m, going {speed:.3} m/s");
        assert!(sunk < -2.0 && speed < -0.1, "{sunk} m, {speed} m/s");
        let state = world.get::<OceanBuoyancyState>(heavy).unwrap();
        assert!((state.submerged_volume - state.volume).abs() < 1e-5);
    }

    #[test]
    fn a_buoy_stands_upright_only_when_its_metacentre_is_above_its_centre_of_mass() {
        // A cylinder 1 m across and 1.6 m tall at 240 kg/m³ floats 0.375 m deep: its
        // metacentre KM = KB + BM = d/2 + r²/(4d) = 0.35 m above the keel. With its centre of
        // mass at its middle (KG = 0.8 m) it is unstable upright, ballasted to KG = 0.2 m it is
        // stable (GM = 0.15 m). Both start 10° off the vertical.
        let mut app = app(calm());
        let tilt = Quat::from_rotation_z(10f32.to_radians());
        let buoy = |app: &mut App, x: f32, ballast: f32| {
            app.world_mut()
                .spawn((
                    RigidBody::Dynamic,
                    Collider::cylinder(0.5, 1.6),
                    ColliderDensity(240.0),
                    CenterOfMass::new(0.0, -ballast, 0.0),
                    Transform::from_xyz(x, 0.4, 0.0).with_rotation(tilt),
                    OceanBuoyancy::default(),
                ))
                .id()
        };
        let plain = buoy(&mut app, 0.0, 0.0);
        let ballasted = buoy(&mut app, 5.0, 0.6);
        run(&mut app, 20.0, |_| {});
        let world = app.world();
        let lean = |e| {
            let axis = world.get::<Rotation>(e).unwrap().0 * Vec3::Y;
            axis.angle_between(Vec3::Y).to_degrees()
        };
        let (plain, ballasted) = (lean(plain), lean(ballasted));
        eprintln!("after 20 s: {plain:.1}° without ballast, {ballasted:.2}° with");
        assert!(plain > 60.0, "the unstable buoy leans {plain}°");
        assert!(ballasted < 2.0, "the ballasted buoy leans {ballasted}°");
    }

    #[test]
    fn a_small_buoy_heaves_with_a_long_swell() {
        // One cascade, 1024 m at 64²: every wave is 32 m or longer, the buoy 0.5 m wide; a
        // swell's narrow spreading, the peak near 100 m.
        let mut app = app(OceanSettings {
            wind_speed: 15.0,
            swell: 1.0,
            cascade_layout: OceanCascadeLayout::Explicit,
            cascades: vec![OceanCascade {
                tile_length: 1024.0,
            }],
            fft_size: 64,
            ..default()
        });
        let buoy = app
            .world_mut()
            .spawn((
                RigidBody::Dynamic,
                Collider::cylinder(0.25, 0.6),
                ColliderDensity(400.0),
                Transform::default(),
                OceanBuoyancy::default(),
            ))
            .id();
        // Settle, then record the buoy's height and the water's under it.
        run(&mut app, 5.0, |_| {});
        let (mut heave, mut surface) = (Vec::new(), Vec::new());
        run(&mut app, 60.0, |world| {
            let at = position(world, buoy);
            let water = world
                .resource_mut::<OceanWaves>()
                .sample(DVec2::new(f64::from(at.x), f64::from(at.z)));
            heave.push(f64::from(at.y));
            surface.push(water.height);
        });
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (mh, ms) = (mean(&heave), mean(&surface));
        let covariance: f64 = heave
            .iter()
            .zip(&surface)
            .map(|(h, s)| (h - mh) * (s - ms))
            .sum();
        let variance: f64 = surface.iter().map(|s| (s - ms).powi(2)).sum();
        let heave_variance: f64 = heave.iter().map(|h| (h - mh).powi(2)).sum();
        let ratio = covariance / variance;
        let correlation = covariance / (variance * heave_variance).sqrt();
        let amplitude = (variance / surface.len() as f64).sqrt();
        eprintln!(
            "heave on surface: amplitude ratio {ratio:.3}, correlation {correlation:.4}, \
             surface σ {amplitude:.2} m"
        );
        assert!(amplitude > 0.3, "no swell: σ {amplitude} m");
        assert!((ratio - 1.0).abs() < 0.1, "amplitude ratio {ratio}");
        assert!(correlation > 0.98, "correlation {correlation}");
    }

    #[test]
    fn bodies_above_the_water_fall_freely_and_bodies_without_volume_or_mass_are_skipped() {
        let mut app = app(calm());
        let high = spawn_box(&mut app, Vec3::ONE, 500.0, Vec3::new(0.0, 100.0, 0.0));
        // Neither points nor a collider.
        let hollow = app
            .world_mut()
            .spawn((
                RigidBody::Dynamic,
                Mass(10.0),
                Transform::from_xyz(3.0, 0.0, 0.0),
                OceanBuoyancy::default(),
            ))
            .id();
        // Points but no mass: Avian gives a body without a collider or a mass none.
        let massless = app
            .world_mut()
            .spawn((
                RigidBody::Dynamic,
                Transform::from_xyz(6.0, 0.0, 0.0),
                OceanBuoyancy::with_points(OceanBuoyancy::points_in(
                    Vec3::splat(-0.5),
                    Vec3::splat(0.5),
                    2,
                    |_| true,
                )),
            ))
            .id();
        // Not a rigid body.
        let loose = app
            .world_mut()
            .spawn((
                Collider::cuboid(1.0, 1.0, 1.0),
                Transform::from_xyz(12.0, 0.0, 0.0),
                OceanBuoyancy::default(),
            ))
            .id();
        // Bad settings are clamped on the body.
        let clamped = app
            .world_mut()
            .spawn((
                RigidBody::Dynamic,
                Collider::cuboid(1.0, 1.0, 1.0),
                ColliderDensity(500.0),
                Transform::from_xyz(9.0, 0.0, 0.0),
                OceanBuoyancy {
                    water_density: f32::NAN,
                    vertical_drag: -1.0,
                    ..default()
                },
            ))
            .id();
        let seconds = 1.0;
        run(&mut app, seconds, |_| {});
        let world = app.world();
        let fallen = 100.0 - position(world, high).y;
        let free = 0.5 * 9.81 * seconds as f32 * seconds as f32;
        // Avian integrates gravity in its fixed steps: within a few percent of ½gt².
        assert!(
            (fallen / free - 1.0).abs() < 0.05,
            "{fallen} m against {free}"
        );
        let state = |e| world.get::<OceanBuoyancyState>(e).unwrap();
        assert_eq!(state(high).submerged_volume, 0.0);
        assert!(state(hollow).warned && state(hollow).points.is_empty());
        assert!(state(massless).warned && state(massless).points.len() == 8);
        assert!(!state(clamped).warned && state(loose).warned);
        let b = world.get::<OceanBuoyancy>(clamped).unwrap();
        assert_eq!((b.water_density, b.vertical_drag), (1025.0, 0.0));
        for e in [high, hollow, massless, clamped] {
            assert!(position(world, e).is_finite());
        }
    }
}
