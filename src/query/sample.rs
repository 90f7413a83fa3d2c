//! One sample of the water: [`OceanWaterSample`], the fields it is computed from
//! ([`OceanWaveFields`]: each cascade's grid of interleaved texels, sampled bilinearly and
//! periodically) and the Newton inversion of the horizontal displacement that finds the surface
//! point above a query point.
//!
//! Takes fields evaluated at one time ([`super::evaluate`]); produces the water above any world
//! point at that time or near it (the fields moved with their time derivatives).

use bevy::math::{DVec2, DVec3};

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
    /// Jacobian determinant of the choppy displacement there: how the drawn surface is
    /// stretched (below 0: folded).
    pub jacobian: f64,
    /// Jacobian determinant of the physical displacement there (choppiness 1): what the
    /// breaking criterion reads (foam grows where it is below
    /// [`OceanBreaking::threshold`](crate::sea::OceanBreaking::threshold)), at the queries'
    /// resolution rather than the foam grid's.
    pub breaking_jacobian: f64,
    /// Velocity of the water surface there (the orbital velocity of the surface particle),
    /// m/s: (λ ∂D_x/∂t, ∂h/∂t, λ ∂D_z/∂t).
    pub velocity: DVec3,
    /// The undisplaced grid position x⃗₀ whose surface point lies above the query point, m.
    pub source: DVec2,
    /// |x⃗₀ + λD(x⃗₀) − x⃗|, m: how far from the query point the found surface point lies.
    pub residual: f64,
    /// Newton steps taken.
    pub iterations: u32,
    /// The simulated time of the fields the sample was computed from, s; the sample was moved
    /// from there to the time asked with the fields' time derivatives. `None` before any
    /// fields exist ([`OceanWaves`](super::OceanWaves) just started): the sample is then the
    /// still sea level.
    pub fields_time: Option<f64>,
}

impl OceanWaterSample {
    /// Still water at sea level (what [`OceanWaves`](super::OceanWaves) answers before its first
    /// fields).
    pub fn still(point: DVec2) -> Self {
        Self {
            height: 0.0,
            normal: DVec3::Y,
            jacobian: 1.0,
            breaking_jacobian: 1.0,
            velocity: DVec3::ZERO,
            source: point,
            residual: 0.0,
            iterations: 0,
            fields_time: None,
        }
    }
}

/// Every field of every cascade, summed at a world point.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct PointFields {
    pub(super) height: f64,
    pub(super) displacement: DVec2,
    pub(super) slope: DVec2,
    pub(super) dx_dx: f64,
    pub(super) dz_dz: f64,
    pub(super) dx_dz: f64,
    pub(super) velocity: DVec3,
}

/// The eleven real fields of one texel, interleaved (one cache line per texel, so a bilinear
/// sample of every field touches four lines, not forty-four): h, ∂D_x/∂z, ∂h/∂x, ∂h/∂z, D_x,
/// D_z, ∂D_x/∂x, ∂D_z/∂z, ∂h/∂t, ∂D_x/∂t, ∂D_z/∂t and padding; aligned to 64 bytes so no texel
/// straddles two lines.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub(super) struct Texel(pub(super) [f32; 12]);

/// One cascade's fields at one time on its query grid, stored transposed (`texels[i·n + j]` is
/// column i, row j).
#[derive(Clone, Debug)]
pub(super) struct FieldGrid {
    pub(super) n: usize,
    pub(super) tile_length: f64,
    pub(super) texels: Vec<Texel>,
}

/// Points [`OceanWaveFields::sample_many`] steps together: the texel loads of different points
/// do not depend on each other, so touched first, one after another, their cache misses overlap
/// instead of each stalling its point's Newton step.
const BATCH: usize = 16;

/// The four texels under a point of one cascade and their bilinear weights.
#[derive(Clone, Copy, Debug, Default)]
struct Footprint {
    at: [usize; 4],
    weights: [f64; 4],
}

impl FieldGrid {
    /// The texels (bilinear, periodic) under world point `world`.
    fn footprint(&self, world: DVec2) -> Footprint {
        let n = self.n;
        let t = world * (n as f64 / self.tile_length);
        let (i0, j0) = (t.x.floor(), t.y.floor());
        let (fx, fz) = (t.x - i0, t.y - j0);
        // N is a power of two: wrap with a mask (an f64 remainder costs more than the lookups).
        let mask = n as i64 - 1;
        let wrap = |v: f64| (v as i64 & mask) as usize;
        let (i0, j0) = (wrap(i0), wrap(j0));
        let (i1, j1) = ((i0 + 1) & mask as usize, (j0 + 1) & mask as usize);
        Footprint {
            at: [i0 * n + j0, i1 * n + j0, i0 * n + j1, i1 * n + j1],
            weights: [
                (1.0 - fx) * (1.0 - fz),
                fx * (1.0 - fz),
                (1.0 - fx) * fz,
                fx * fz,
            ],
        }
    }

    /// Adds this cascade's fields over `footprint`, moved `dt` seconds forward with their time
    /// derivatives, to `sum`.
    fn add_fields(&self, footprint: &Footprint, dt: f64, choppiness: f64, sum: &mut PointFields) {
        // In f32, like the GPU's sampler, all twelve lanes at once (the compiler's SIMD); the
        // sums' rounding (10⁻⁷ relative) is far below the fields' own f32 rounding.
        let mut lanes = [0.0f32; 12];
        for (&at, &w) in footprint.at.iter().zip(&footprint.weights) {
            let texel = &self.texels[at];
            let w = w as f32;
            for (sum, &value) in lanes.iter_mut().zip(&texel.0) {
                *sum += value * w;
            }
        }
        let f = lanes.map(f64::from);
        sum.height += f[0] + dt * f[8];
        sum.dx_dz += f[1];
        sum.slope += DVec2::new(f[2], f[3]);
        sum.displacement += DVec2::new(f[4] + dt * f[9], f[5] + dt * f[10]);
        sum.dx_dx += f[6];
        sum.dz_dz += f[7];
        sum.velocity += DVec3::new(choppiness * f[9], f[8], choppiness * f[10]);
    }

    /// Loads one word of every texel under the footprints of `points` (the loads are
    /// independent: their misses overlap), and returns them summed (kept by the caller, so the
    /// loads stay).
    fn touch(&self, footprints: &[Footprint]) -> f32 {
        footprints
            .iter()
            .flat_map(|footprint| footprint.at)
            .map(|at| self.texels[at].0[0])
            .sum()
    }
}

/// A point of the water surface: where a surface particle is and the water there
/// ([`OceanWaveFields::surface_points`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OceanSurfacePoint {
    /// Where the point lies (world x, z), m.
    pub position: DVec2,
    /// The water there; its `source` is the point's undisplaced position, its residual 0.
    pub water: OceanWaterSample,
}

/// Every cascade's fields at one time: what samples are computed from.
#[derive(Clone, Debug)]
pub struct OceanWaveFields {
    /// The simulated time of the fields, s.
    pub time: f64,
    pub(super) choppiness: f64,
    pub(super) cascades: Vec<FieldGrid>,
}

/// One point's Newton inversion in progress.
#[derive(Clone, Copy, Debug, Default)]
struct Inversion {
    target: DVec2,
    source: DVec2,
    fields: PointFields,
    residual: f64,
    iterations: u32,
    /// Stepped since its fields were last evaluated.
    stepped: bool,
}

impl Inversion {
    fn new(target: DVec2) -> Self {
        Self {
            target,
            source: target,
            ..Default::default()
        }
    }

    /// Whether it needs another step.
    fn running(&self) -> bool {
        self.residual > TOLERANCE && self.iterations < MAX_ITERATIONS
    }

    /// The residual of the fields just evaluated at `source`.
    fn measure(&mut self, lambda: f64) {
        self.residual = (self.source + lambda * self.fields.displacement - self.target).length();
    }

    /// One Newton step: J Δ = −r with J = I + λ∇D; a fold (det ≤ 0) falls back to a damped
    /// step.
    fn step(&mut self, lambda: f64) {
        let fields = &self.fields;
        let r = self.source + lambda * fields.displacement - self.target;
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
        self.source -= step;
        self.iterations += 1;
        self.stepped = true;
    }

    /// The sample of the found surface point, from fields at `fields_time`.
    fn sample(&self, lambda: f64, fields_time: f64) -> OceanWaterSample {
        let fields = &self.fields;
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
        let breaking_jacobian = (1.0 + fields.dx_dx) * (1.0 + fields.dz_dz) - fields.dx_dz.powi(2);
        OceanWaterSample {
            height: fields.height,
            normal: tangent_z.cross(tangent_x).normalize_or(DVec3::Y),
            jacobian,
            breaking_jacobian,
            velocity: fields.velocity,
            source: self.source,
            residual: self.residual,
            iterations: self.iterations,
            fields_time: Some(fields_time),
        }
    }
}

impl OceanWaveFields {
    /// Every field summed over the cascades at `world`, moved `dt` seconds forward.
    pub(super) fn fields_at(&self, world: DVec2, dt: f64) -> PointFields {
        let mut sum = PointFields::default();
        for cascade in &self.cascades {
            cascade.add_fields(&cascade.footprint(world), dt, self.choppiness, &mut sum);
        }
        sum
    }

    /// Evaluates the fields of the inversions of `batch` that stepped (all when `first`) at
    /// their sources and measures their residuals, cascade by cascade: every texel a cascade
    /// needs is touched before any is summed.
    fn evaluate(&self, batch: &mut [Inversion], dt: f64, first: bool) {
        let mut footprints = [Footprint::default(); BATCH];
        let mut running = [0usize; BATCH];
        let mut count = 0;
        for (k, inversion) in batch.iter_mut().enumerate() {
            if first || inversion.stepped {
                inversion.fields = PointFields::default();
                running[count] = k;
                count += 1;
            }
        }
        let running = &running[..count];
        let mut touched = 0.0;
        for cascade in &self.cascades {
            for (footprint, &k) in footprints.iter_mut().zip(running) {
                *footprint = cascade.footprint(batch[k].source);
            }
            touched += cascade.touch(&footprints[..count]);
            for (footprint, &k) in footprints.iter().zip(running) {
                cascade.add_fields(footprint, dt, self.choppiness, &mut batch[k].fields);
            }
        }
        std::hint::black_box(touched);
        for &k in running {
            batch[k].measure(self.choppiness);
            batch[k].stepped = false;
        }
    }

    /// The water above `target` (world x, z in m) at `time` (s): these fields moved to it with
    /// their time derivatives.
    pub fn sample(&self, target: DVec2, time: f64) -> OceanWaterSample {
        let dt = time - self.time;
        let lambda = self.choppiness;
        let mut inversion = Inversion::new(target);
        inversion.fields = self.fields_at(inversion.source, dt);
        inversion.measure(lambda);
        while inversion.running() {
            inversion.step(lambda);
            inversion.fields = self.fields_at(inversion.source, dt);
            inversion.measure(lambda);
        }
        inversion.sample(lambda, self.time)
    }

    /// The surface points that start from each of `sources` (undisplaced positions x⃗₀, world
    /// x, z in m) at `time`: where each lies, x⃗₀ + λD(x⃗₀), and the water there, from one
    /// evaluation of the fields per point (no inversion: [`Self::sample`] searches for the
    /// source under a given point). Uniform sources sample the sea as its foam grid does, per
    /// unit of undisplaced area.
    pub fn surface_points(&self, sources: &[DVec2], time: f64) -> Vec<OceanSurfacePoint> {
        let dt = time - self.time;
        let lambda = self.choppiness;
        sources
            .iter()
            .map(|&source| {
                let mut inversion = Inversion::new(source);
                inversion.fields = self.fields_at(source, dt);
                let position = source + lambda * inversion.fields.displacement;
                inversion.target = position;
                OceanSurfacePoint {
                    position,
                    water: inversion.sample(lambda, self.time),
                }
            })
            .collect()
    }

    /// The water above each of `targets` at `time`: [`Self::sample`] of each, to the bit,
    /// [`BATCH`] points stepped together (their cache misses overlap).
    pub fn sample_many(&self, targets: &[DVec2], time: f64) -> Vec<OceanWaterSample> {
        let dt = time - self.time;
        let lambda = self.choppiness;
        let mut samples = Vec::with_capacity(targets.len());
        let mut batch = [Inversion::default(); BATCH];
        for chunk in targets.chunks(BATCH) {
            let batch = &mut batch[..chunk.len()];
            for (inversion, &target) in batch.iter_mut().zip(chunk) {
                *inversion = Inversion::new(target);
            }
            self.evaluate(batch, dt, true);
            while batch.iter().any(Inversion::running) {
                for inversion in batch.iter_mut().filter(|i| i.running()) {
                    inversion.step(lambda);
                }
                self.evaluate(batch, dt, false);
            }
            samples.extend(batch.iter().map(|i| i.sample(lambda, self.time)));
        }
        samples
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        query::{OceanWaveQuery, tests::settings},
        sea::OceanSea,
    };

    #[test]
    fn the_found_surface_point_lies_above_the_query() {
        let mut query = OceanWaveQuery::new(&OceanSea::new(&settings()));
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

    /// A surface point is where the search finds it: the water above its position starts from
    /// its source, with its height; the physical Jacobian is the drawn one at choppiness 1.
    #[test]
    fn surface_points_are_what_the_search_finds_above_them() {
        let mut s = settings();
        s.choppiness = 1.4;
        let mut query = OceanWaveQuery::new(&OceanSea::new(&s));
        query.sample(DVec2::ZERO, 7.0);
        let fields = query.fields().expect("prepared").clone();
        let sources: Vec<DVec2> = (0..200)
            .map(|i| DVec2::new(f64::from(i) * 5.3 - 500.0, f64::from(i % 23) * 9.1 - 90.0))
            .collect();
        let mut folded = 0;
        for point in fields.surface_points(&sources, 7.0) {
            let found = fields.sample(point.position, 7.0);
            assert_eq!(point.water.residual, 0.0);
            if point.water.jacobian > 0.1 {
                assert!(
                    (found.source - point.water.source).length() < 1e-3,
                    "{point:?}"
                );
                assert!(
                    (found.height - point.water.height).abs() < 1e-3,
                    "{point:?}"
                );
            } else {
                folded += 1;
            }
            assert!(point.water.breaking_jacobian.is_finite());
        }
        assert!(folded < 20, "{folded} of 200 folded");
        s.choppiness = 1.0;
        let mut query = OceanWaveQuery::new(&OceanSea::new(&s));
        let sample = query.sample(DVec2::new(12.0, -3.0), 7.0);
        assert!(
            (sample.jacobian - sample.breaking_jacobian).abs() < 1e-12,
            "{sample:?}"
        );
    }

    /// Stepping points together changes nothing: every sample is the single point's, to the
    /// bit, for a count that is not a multiple of the batch.
    #[test]
    fn samples_stepped_together_are_each_points_own() {
        let mut query = OceanWaveQuery::new(&OceanSea::new(&settings()));
        let points: Vec<DVec2> = (0..3 * BATCH + 5)
            .map(|i| {
                DVec2::new(
                    f64::from(i as u32) * 5.9 - 90.0,
                    (i as f64 * 0.7).sin() * 40.0,
                )
            })
            .collect();
        let together = query.sample_many(&points, 17.5);
        let mut iterations = 0;
        for (p, sample) in points.iter().zip(&together) {
            assert_eq!(*sample, query.sample(*p, 17.5));
            iterations += sample.iterations;
        }
        assert!(
            iterations > points.len() as u32,
            "no point needed a Newton step"
        );
        eprintln!(
            "mean Newton steps {:.2}",
            f64::from(iterations) / points.len() as f64
        );
    }
}
