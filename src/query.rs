//! CPU wave queries: the water surface at any world point and any time, consistent with the GPU.
//!
//! Takes validated [`OceanSettings`] and produces, for a world position (x, z) and a simulated
//! time t, the height of the water above (x, z), its normal, its velocity and the Jacobian of
//! the choppy displacement there ([`OceanWaterSample`]).
//!
//! How: each cascade's eight fields are evaluated at t by the f64 CPU reference
//! ([`crate::reference`]: the same spectrum, seed, integer frequencies and phase ticks as the GPU,
//! so the texels agree to f32 rounding) and cached until t changes; a field at a world point is
//! the bilinear interpolation of its periodic N×N grid, as a linear sampler of the GPU textures
//! gives it when sampled at `world_xz / L + 0.5 / N` ([`texture_coordinate`]). Because the
//! surface point above texel x⃗₀ is x⃗₀ + λD(x⃗₀), the water above (x, z) is found by Newton's
//! method on x⃗₀ + λD(x⃗₀) = (x, z) with the Jacobian of the map, starting from x⃗₀ = (x, z), at
//! most [`MAX_ITERATIONS`] steps, stopping when the residual is below [`TOLERANCE`] m (reported
//! in every sample).

use bevy::{
    math::{DVec2, DVec3},
    prelude::*,
};

use crate::{
    reference::{Field, ReferenceCascade, ReferenceFields},
    settings::OceanSettings,
    sim::{OceanClock, OceanSystems},
};

/// Most Newton steps of the displacement inversion.
pub const MAX_ITERATIONS: u32 = 12;
/// Residual |x⃗₀ + λD(x⃗₀) − x⃗| at which the inversion stops, m.
pub const TOLERANCE: f64 = 1e-6;

/// The texture coordinate at which a linear sampler of a cascade's textures (tile `tile_length`,
/// `n` texels) returns the field at world position `world`: texel i holds the field at
/// x = i·L/N, and texel centres are at (i + ½)/N.
pub fn texture_coordinate(world: DVec2, tile_length: f64, n: u32) -> DVec2 {
    world / tile_length + DVec2::splat(0.5 / f64::from(n))
}

/// The water surface above one world point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OceanWaterSample {
    /// Height of the water surface above the query point, m.
    pub height: f64,
    /// Unit surface normal there.
    pub normal: DVec3,
    /// Jacobian determinant of the choppy displacement there (below the foam threshold: foam).
    pub jacobian: f64,
    /// Velocity of the water surface there (the orbital velocity of the surface particle),
    /// m/s: (λ ∂D_x/∂t, ∂h/∂t, λ ∂D_z/∂t).
    pub velocity: DVec3,
    /// The undisplaced grid position x⃗₀ whose surface point lies above the query point, m.
    pub source: DVec2,
    /// |x⃗₀ + λD(x⃗₀) − x⃗|, m: how far from the query point the found surface point lies.
    pub residual: f64,
    /// Newton steps taken.
    pub iterations: u32,
}

/// Every field of every cascade, summed at a world point.
#[derive(Clone, Copy, Debug, Default)]
struct PointFields {
    height: f64,
    displacement: DVec2,
    slope: DVec2,
    dx_dx: f64,
    dz_dz: f64,
    dx_dz: f64,
    velocity: DVec3,
}

/// CPU wave queries for one set of settings (see the module docs).
pub struct OceanWaveQuery {
    cascades: Vec<ReferenceCascade>,
    choppiness: f64,
    cached: Option<(f64, Vec<CascadeFields>)>,
}

/// One cascade's fields and their time derivatives at the cached time.
struct CascadeFields {
    fields: ReferenceFields,
    /// ∂h/∂t, ∂D_x/∂t, ∂D_z/∂t.
    velocity: [Vec<f64>; 3],
}

impl OceanWaveQuery {
    /// Builds the queries for validated settings (the initial spectrum of every cascade, in f64).
    pub fn new(settings: &OceanSettings) -> Self {
        Self {
            cascades: ReferenceCascade::all(settings),
            choppiness: f64::from(settings.choppiness),
            cached: None,
        }
    }

    /// Evaluates the fields at `time` (s) unless they are cached for it.
    pub fn prepare(&mut self, time: f64) {
        if self.cached.as_ref().is_some_and(|(t, _)| *t == time) {
            return;
        }
        let fields = self
            .cascades
            .iter()
            .map(|c| CascadeFields {
                fields: c.fields(time),
                velocity: c.velocity_fields(time),
            })
            .collect();
        self.cached = Some((time, fields));
    }

    /// The water above each of `points` (world x, z in m) at `time` (s).
    pub fn sample_many(&mut self, points: &[DVec2], time: f64) -> Vec<OceanWaterSample> {
        self.prepare(time);
        points.iter().map(|&p| self.invert(p)).collect()
    }

    /// The water above `point` (world x, z in m) at `time` (s).
    pub fn sample(&mut self, point: DVec2, time: f64) -> OceanWaterSample {
        self.prepare(time);
        self.invert(point)
    }

    fn fields_at(&self, world: DVec2) -> PointFields {
        let (_, fields) = self.cached.as_ref().expect("prepare() before sampling");
        let mut sum = PointFields::default();
        for (cascade, cached) in self.cascades.iter().zip(fields) {
            let f = &cached.fields;
            let n = cascade.n;
            let t = world * (f64::from(n) / cascade.band.tile_length);
            let (i0, j0) = (t.x.floor(), t.y.floor());
            let (fx, fz) = (t.x - i0, t.y - j0);
            let wrap = |v: f64| v.rem_euclid(f64::from(n)) as u32;
            let (i0, j0) = (wrap(i0), wrap(j0));
            let (i1, j1) = ((i0 + 1) % n, (j0 + 1) % n);
            let sample = |grid: &[f64]| {
                let at = |i: u32, j: u32| grid[(j * n + i) as usize];
                (at(i0, j0) * (1.0 - fx) + at(i1, j0) * fx) * (1.0 - fz)
                    + (at(i0, j1) * (1.0 - fx) + at(i1, j1) * fx) * fz
            };
            let bilinear = |field: Field| sample(f.get(field));
            let [dh, ddx, ddz] = &cached.velocity;
            sum.velocity += DVec3::new(
                self.choppiness * sample(ddx),
                sample(dh),
                self.choppiness * sample(ddz),
            );
            sum.height += bilinear(Field::Height);
            sum.displacement += DVec2::new(
                bilinear(Field::DisplacementX),
                bilinear(Field::DisplacementZ),
            );
            sum.slope += DVec2::new(bilinear(Field::SlopeX), bilinear(Field::SlopeZ));
            sum.dx_dx += bilinear(Field::DxDx);
            sum.dz_dz += bilinear(Field::DzDz);
            sum.dx_dz += bilinear(Field::DxDz);
        }
        sum
    }

    fn invert(&self, target: DVec2) -> OceanWaterSample {
        let lambda = self.choppiness;
        let mut source = target;
        let mut fields = self.fields_at(source);
        let mut iterations = 0;
        let mut residual = (source + lambda * fields.displacement - target).length();
        while residual > TOLERANCE && iterations < MAX_ITERATIONS {
            let r = source + lambda * fields.displacement - target;
            // Newton: J Δ = −r with J = I + λ∇D; a fold (det ≤ 0) falls back to a damped step.
            let (a, b, d) = (
                1.0 + lambda * fields.dx_dx,
                lambda * fields.dx_dz,
                1.0 + lambda * fields.dz_dz,
            );
            let det = a * d - b * b;
            let step = if det > 0.05 {
                DVec2::new(d * r.x - b * r.y, a * r.y - b * r.x) / det
            } else {
                0.5 * r
            };
            source -= step;
            fields = self.fields_at(source);
            residual = (source + lambda * fields.displacement - target).length();
            iterations += 1;
        }
        let tangent_x = DVec3::new(
            1.0 + lambda * fields.dx_dx,
            fields.slope.x,
            lambda * fields.dx_dz,
        );
        let tangent_z = DVec3::new(
            lambda * fields.dx_dz,
            fields.slope.y,
            1.0 + lambda * fields.dz_dz,
        );
        let jacobian = (1.0 + lambda * fields.dx_dx) * (1.0 + lambda * fields.dz_dz)
            - (lambda * fields.dx_dz).powi(2);
        OceanWaterSample {
            height: fields.height,
            normal: tangent_z.cross(tangent_x).normalize_or(DVec3::Y),
            jacobian,
            velocity: fields.velocity,
            source,
            residual,
            iterations,
        }
    }
}

/// The wave queries of the app's current [`OceanSettings`] and [`OceanClock`], for gameplay
/// systems: take `ResMut<OceanWaves>` and [`sample`](Self::sample) the water under any point
/// now, or at any other time with [`sample_at`](Self::sample_at). Kept up to date by
/// [`OceanWavesPlugin`] (part of [`crate::OceanPlugin`]) in `PostUpdate`, after the clock
/// advances; costs nothing until sampled, and the initial spectrum is rebuilt only on the first
/// sample after the settings change.
#[derive(Resource)]
pub struct OceanWaves {
    settings: OceanSettings,
    query: Option<OceanWaveQuery>,
    time: f64,
}

impl OceanWaves {
    /// Queries for `settings` (validated by the caller) at simulated time `time` (s).
    pub fn new(settings: &OceanSettings, time: f64) -> Self {
        Self {
            settings: settings.clone(),
            query: None,
            time,
        }
    }

    /// The simulated time [`sample`](Self::sample) answers for, s (the ocean clock's at the last
    /// update).
    pub fn time(&self) -> f64 {
        self.time
    }

    fn query(&mut self) -> &mut OceanWaveQuery {
        let settings = &self.settings;
        self.query
            .get_or_insert_with(|| OceanWaveQuery::new(settings))
    }

    /// The water above `point` (world x, z in m) now.
    pub fn sample(&mut self, point: DVec2) -> OceanWaterSample {
        let time = self.time;
        self.query().sample(point, time)
    }

    /// The water above `point` (world x, z in m) at `time` (s), past or future.
    pub fn sample_at(&mut self, point: DVec2, time: f64) -> OceanWaterSample {
        self.query().sample(point, time)
    }

    /// The water above each of `points` now.
    pub fn sample_many(&mut self, points: &[DVec2]) -> Vec<OceanWaterSample> {
        let time = self.time;
        self.query().sample_many(points, time)
    }
}

/// Keeps [`OceanWaves`] on the current settings and clock. Added by [`crate::OceanPlugin`].
pub struct OceanWavesPlugin;

impl Plugin for OceanWavesPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<OceanWaves>()
            .add_systems(PostUpdate, update_ocean_waves.after(OceanSystems::Simulate));
    }
}

impl FromWorld for OceanWaves {
    /// From the world's settings (validated) and clock, or their defaults.
    fn from_world(world: &mut World) -> Self {
        let mut settings = world
            .get_resource::<OceanSettings>()
            .cloned()
            .unwrap_or_default();
        settings.validate();
        let time = world
            .get_resource::<OceanClock>()
            .map_or(0.0, |c| c.seconds);
        Self::new(&settings, time)
    }
}

/// Drops the spectrum of [`OceanWaves`] when the settings change, and sets its time to the
/// clock's.
pub fn update_ocean_waves(
    settings: Res<OceanSettings>,
    clock: Res<OceanClock>,
    mut waves: ResMut<OceanWaves>,
) {
    if settings.is_changed() && waves.settings != *settings {
        waves.settings = settings.clone();
        waves.query = None;
    }
    if waves.time != clock.seconds {
        waves.time = clock.seconds;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::OceanCascade;

    fn settings() -> OceanSettings {
        let mut s = OceanSettings {
            fft_size: 64,
            wind_speed: 12.0,
            choppiness: 1.0,
            cascades: vec![
                OceanCascade { tile_length: 150.0 },
                OceanCascade { tile_length: 26.0 },
            ],
            ..Default::default()
        };
        s.validate();
        s
    }

    #[test]
    fn the_found_surface_point_lies_above_the_query() {
        let mut query = OceanWaveQuery::new(&settings());
        let mut worst: f64 = 0.0;
        for i in 0..400 {
            let p = DVec2::new(f64::from(i) * 3.7 - 700.0, f64::from(i % 37) * 11.3 - 200.0);
            let sample = query.sample(p, 42.0);
            assert!(sample.height.is_finite() && sample.normal.is_finite());
            assert!(sample.normal.y > 0.0 && (sample.normal.length() - 1.0).abs() < 1e-12);
            worst = worst.max(sample.residual);
        }
        assert!(worst <= TOLERANCE * 10.0, "worst residual {worst} m");
    }

    #[test]
    fn at_texel_points_without_chop_the_height_is_the_reference_field() {
        let mut s = settings();
        s.choppiness = 0.0;
        let mut query = OceanWaveQuery::new(&s);
        let band = s.cascade_bands()[0];
        let reference = ReferenceCascade::new(
            &s.spectrum_params(),
            band,
            64,
            s.seed,
            0,
            f64::from(s.loop_period),
        );
        // Cascade 0 alone at its texel points: subtract cascade 1 by sampling it separately.
        let fields = reference.fields(3.0);
        let other = ReferenceCascade::new(
            &s.spectrum_params(),
            s.cascade_bands()[1],
            64,
            s.seed,
            1,
            f64::from(s.loop_period),
        )
        .fields(3.0);
        for (i, j) in [(0u32, 0u32), (5, 9), (63, 17)] {
            let x0 = DVec2::new(f64::from(i), f64::from(j)) * (band.tile_length / 64.0);
            let sample = query.sample(x0, 3.0);
            // Cascade 1's contribution at x0, bilinear on its own grid.
            let t = x0 * (64.0 / s.cascade_bands()[1].tile_length);
            let (ci, cj) = (t.x.floor(), t.y.floor());
            let (fx, fz) = (t.x - ci, t.y - cj);
            let h1 = other.get(Field::Height);
            let at = |a: f64, b: f64| {
                let (a, b) = (a.rem_euclid(64.0) as usize, b.rem_euclid(64.0) as usize);
                h1[b * 64 + a]
            };
            let second = (at(ci, cj) * (1.0 - fx) + at(ci + 1.0, cj) * fx) * (1.0 - fz)
                + (at(ci, cj + 1.0) * (1.0 - fx) + at(ci + 1.0, cj + 1.0) * fx) * fz;
            let first = fields.get(Field::Height)[(j * 64 + i) as usize];
            assert!((sample.height - (first + second)).abs() < 1e-12);
            assert_eq!(sample.iterations, 0);
        }
    }

    #[test]
    fn velocity_moves_the_surface_point() {
        // The surface point of a fixed source x⃗₀ moves with the sampled velocity.
        let s = settings();
        let mut query = OceanWaveQuery::new(&s);
        let (t, eps) = (20.0, 1e-3);
        let lambda = f64::from(s.choppiness);
        for i in 0..20 {
            let p = DVec2::new(f64::from(i) * 13.1, f64::from(i) * -7.7);
            let sample = query.sample(p, t);
            let x0 = sample.source;
            query.prepare(t + eps);
            let ahead = query.fields_at(x0);
            query.prepare(t - eps);
            let behind = query.fields_at(x0);
            let fd = DVec3::new(
                lambda * (ahead.displacement.x - behind.displacement.x),
                ahead.height - behind.height,
                lambda * (ahead.displacement.y - behind.displacement.y),
            ) / (2.0 * eps);
            assert!(
                (fd - sample.velocity).length() < 1e-4 * sample.velocity.length().max(0.1),
                "{fd} vs {}",
                sample.velocity
            );
        }
    }

    #[test]
    fn queries_repeat_with_the_loop_period_and_the_tiles() {
        let s = settings();
        let mut query = OceanWaveQuery::new(&s);
        let p = DVec2::new(12.3, -45.6);
        let a = query.sample(p, 10.0);
        let b = query.sample(p, 10.0 + f64::from(s.loop_period));
        assert!((a.height - b.height).abs() < 1e-9);
        // Shifting by the least common tile period (150 and 26 m: 1950 m) changes nothing.
        let c = query.sample(p + DVec2::new(1950.0, 0.0), 10.0);
        assert!(
            (a.height - c.height).abs() < 1e-9,
            "{} vs {}",
            a.height,
            c.height
        );
    }

    #[test]
    fn ocean_waves_follow_the_settings_and_the_clock() {
        let mut app = App::new();
        app.init_resource::<OceanClock>()
            .insert_resource(settings())
            .add_plugins(OceanWavesPlugin);
        app.world_mut().resource_mut::<OceanClock>().seconds = 3.5;
        app.update();
        let point = DVec2::new(4.0, -7.0);
        let expected = OceanWaveQuery::new(&settings()).sample(point, 3.5);
        let mut waves = app.world_mut().resource_mut::<OceanWaves>();
        assert_eq!(waves.time(), 3.5);
        assert_eq!(waves.sample(point).height, expected.height);
        assert_eq!(waves.sample_many(&[point])[0].height, expected.height);

        // New settings: the next sample uses them.
        let mut windier = settings();
        windier.wind_speed = 20.0;
        windier.validate();
        app.insert_resource(windier.clone());
        app.world_mut().resource_mut::<OceanClock>().seconds = 9.0;
        app.update();
        let expected = OceanWaveQuery::new(&windier).sample(point, 9.0);
        let mut waves = app.world_mut().resource_mut::<OceanWaves>();
        assert_eq!(waves.sample(point).height, expected.height);
        assert_eq!(
            waves.sample_at(point, 3.5).height,
            OceanWaveQuery::new(&windier).sample(point, 3.5).height
        );
    }
}
