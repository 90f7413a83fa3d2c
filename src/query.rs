//! CPU wave queries: the water surface at any world point and any time, consistent with the GPU.
//!
//! Takes validated [`OceanSettings`] and produces, for a world position (x, z) and a simulated
//! time t, the height of the water above (x, z), its normal, its velocity and the Jacobian of
//! the choppy displacement there ([`OceanWaterSample`]).
//!
//! How: each cascade's eight fields and three time derivatives are evaluated at t from the
//! same initial spectrum, seed, integer frequencies and phase ticks as the GPU (built by the
//! f64 reference, [`crate::reference`]; phases in f64, the six packed inverse FFTs in f32 like
//! the GPU's, one task per cascade on Bevy's compute pool) and cached until t changes. A field
//! at a world point is the bilinear interpolation of its periodic N×N grid, as a linear sampler
//! of the GPU textures gives it when sampled at `world_xz / L + 0.5 / N`
//! ([`texture_coordinate`]); the eleven fields of a texel are interleaved so a lookup touches
//! four cache lines per cascade. Because the surface point above texel x⃗₀ is x⃗₀ + λD(x⃗₀), the
//! water above (x, z) is found by Newton's method on x⃗₀ + λD(x⃗₀) = (x, z) with the Jacobian of
//! the map, starting from x⃗₀ = (x, z), at most [`MAX_ITERATIONS`] steps, stopping when the
//! residual is below [`TOLERANCE`] m (reported in every sample).
//!
//! Cost (BENCHMARKS.md): a new time costs a full evaluation of every cascade (N² log N per
//! field); [`OceanWaves`] does it in the background for the next frame while the current one
//! renders. Coarser query grids were measured and rejected: each cascade's band ends at its own
//! Nyquist wavenumber, so dropping the top of a band removes real waves (at 64² instead of 256²,
//! 0.56 m worst height error on a 1.75 m sea).

use bevy::{
    math::{DVec2, DVec3},
    prelude::*,
    tasks::{AsyncComputeTaskPool, ComputeTaskPool, Task, TaskPool, block_on},
};

use std::sync::Arc;

use rustfft::{
    Fft, FftPlanner,
    num_complex::{Complex32, Complex64},
};

use crate::{
    reference::ReferenceCascade,
    settings::OceanSettings,
    sim::{OceanClock, OceanSystems},
    spectrum::{
        self,
        phase::{phase, time_ticks},
    },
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

/// Packed complex transforms per cascade: eight fields and three time derivatives, two real
/// fields per transform (each field's spectrum is Hermitian): (h, ∂D_x/∂z), (∂h/∂x, ∂h/∂z),
/// (D_x, D_z), (∂D_x/∂x, ∂D_z/∂z), (∂h/∂t, ∂D_x/∂t), (∂D_z/∂t, 0).
const GRIDS: usize = 6;

/// The eleven real fields of one texel, interleaved (one cache line per texel, so a bilinear
/// sample of every field touches four lines, not forty-four): h, ∂D_x/∂z, ∂h/∂x, ∂h/∂z, D_x,
/// D_z, ∂D_x/∂x, ∂D_z/∂z, ∂h/∂t, ∂D_x/∂t, ∂D_z/∂t and padding; aligned to 64 bytes so no texel
/// straddles two lines.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
struct Texel([f32; 12]);

/// One active bin of a cascade's spectrum, with everything its evolution needs.
#[derive(Clone, Copy, Debug)]
struct QueryBin {
    /// Row-major index j·n + i.
    at: u32,
    /// h₀(k⃗), m.
    h0: Complex64,
    /// conj(h₀(−k⃗)), m.
    partner: Complex64,
    /// Quantised frequency index (ω = index · 2π/T).
    frequency_index: u32,
    /// k⃗, rad/m.
    k: DVec2,
    /// 1/|k⃗|, m.
    inverse_k: f64,
}

/// One cascade prepared for evaluation at any time: its non-zero bins and FFT plan, scratch
/// grids, and the fields of the cached time, stored transposed (`texels[i·n + j]` is column i,
/// row j: the second transform's output order, so no transpose back).
struct QueryCascade {
    n: usize,
    tile_length: f64,
    bins: Vec<QueryBin>,
    fft: Arc<dyn Fft<f32>>,
    grids: [Vec<Complex32>; GRIDS],
    transposed: Vec<Complex32>,
    scratch: Vec<Complex32>,
    texels: Vec<Texel>,
}

impl QueryCascade {
    fn new(reference: ReferenceCascade) -> Self {
        let n = reference.n;
        let mut bins = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let at = (j * n + i) as usize;
                let partner = (((n - j) % n) * n + (n - i) % n) as usize;
                let (h0, h0_partner) = (reference.h0[at], reference.h0[partner]);
                if h0 == Complex64::ZERO && h0_partner == Complex64::ZERO {
                    continue;
                }
                let k = spectrum::wave_vector(i, j, n, reference.band.tile_length);
                bins.push(QueryBin {
                    at: at as u32,
                    h0,
                    partner: h0_partner.conj(),
                    frequency_index: reference.frequency_index[at],
                    k,
                    inverse_k: if k == DVec2::ZERO {
                        0.0
                    } else {
                        k.length().recip()
                    },
                });
            }
        }
        let fft = FftPlanner::new().plan_fft_inverse(n as usize);
        let len = (n * n) as usize;
        Self {
            n: n as usize,
            tile_length: reference.band.tile_length,
            bins,
            scratch: vec![Complex32::ZERO; fft.get_inplace_scratch_len()],
            fft,
            grids: std::array::from_fn(|_| vec![Complex32::ZERO; len]),
            transposed: vec![Complex32::ZERO; len],
            texels: vec![Texel::default(); len],
        }
    }

    /// Evaluates the fields at `time` (s) (the reference's conventions, [`crate::reference`]):
    /// phases in f64 exactly as the reference, transforms in f32 as on the GPU.
    fn evaluate(&mut self, time: f64, period: f64) {
        let ticks = time_ticks(time, period);
        let omega0 = std::f64::consts::TAU / period;
        for grid in &mut self.grids {
            grid.fill(Complex32::ZERO);
        }
        let f32s = |c: Complex64| Complex32::new(c.re as f32, c.im as f32);
        for bin in &self.bins {
            let rotation = Complex64::from_polar(1.0, phase(bin.frequency_index, ticks));
            let (forward, backward) = (bin.h0 * rotation.conj(), bin.partner * rotation);
            let h = forward + backward;
            let rate =
                Complex64::new(0.0, f64::from(bin.frequency_index) * omega0) * (backward - forward);
            let (kx, kz, r) = (bin.k.x, bin.k.y, bin.inverse_k);
            let at = bin.at as usize;
            self.grids[0][at] = f32s(h * Complex64::new(1.0, -kx * kz * r));
            self.grids[1][at] = f32s(h * Complex64::new(-kz, kx));
            self.grids[2][at] = f32s(h * Complex64::new(-kz * r, kx * r));
            self.grids[3][at] = f32s(h * Complex64::new(-kx * kx * r, -kz * kz * r));
            self.grids[4][at] = f32s(rate * Complex64::new(1.0 - kx * r, 0.0));
            self.grids[5][at] = f32s(rate * Complex64::new(0.0, kz * r));
        }
        let n = self.n;
        for (g, grid) in self.grids.iter_mut().enumerate() {
            // Rows (along x), transpose, rows again (along z); the result stays transposed.
            self.fft.process_with_scratch(grid, &mut self.scratch);
            transpose(grid, &mut self.transposed, n);
            self.fft
                .process_with_scratch(&mut self.transposed, &mut self.scratch);
            for (texel, value) in self.texels.iter_mut().zip(&self.transposed) {
                texel.0[2 * g] = value.re;
                texel.0[2 * g + 1] = value.im;
            }
        }
    }

    /// Adds this cascade's fields at world point `world` (bilinear, periodic) to `sum`.
    fn add_fields(&self, world: DVec2, choppiness: f64, sum: &mut PointFields) {
        let n = self.n;
        let t = world * (n as f64 / self.tile_length);
        let (i0, j0) = (t.x.floor(), t.y.floor());
        let (fx, fz) = (t.x - i0, t.y - j0);
        // N is a power of two: wrap with a mask (an f64 remainder costs more than the lookups).
        let mask = n as i64 - 1;
        let wrap = |v: f64| (v as i64 & mask) as usize;
        let (i0, j0) = (wrap(i0), wrap(j0));
        let (i1, j1) = ((i0 + 1) & mask as usize, (j0 + 1) & mask as usize);
        let mut f = [0.0f64; 11];
        for (at, w) in [
            (i0 * n + j0, (1.0 - fx) * (1.0 - fz)),
            (i1 * n + j0, fx * (1.0 - fz)),
            (i0 * n + j1, (1.0 - fx) * fz),
            (i1 * n + j1, fx * fz),
        ] {
            let texel = &self.texels[at];
            for (sum, &value) in f.iter_mut().zip(&texel.0) {
                *sum += f64::from(value) * w;
            }
        }
        sum.height += f[0];
        sum.dx_dz += f[1];
        sum.slope += DVec2::new(f[2], f[3]);
        sum.displacement += DVec2::new(f[4], f[5]);
        sum.dx_dx += f[6];
        sum.dz_dz += f[7];
        sum.velocity += DVec3::new(choppiness * f[9], f[8], choppiness * f[10]);
    }
}

/// `to[i·n + j] = from[j·n + i]`, in cache-sized blocks.
fn transpose(from: &[Complex32], to: &mut [Complex32], n: usize) {
    const BLOCK: usize = 16;
    for jb in (0..n).step_by(BLOCK) {
        for ib in (0..n).step_by(BLOCK) {
            for j in jb..(jb + BLOCK).min(n) {
                for i in ib..(ib + BLOCK).min(n) {
                    to[i * n + j] = from[j * n + i];
                }
            }
        }
    }
}

/// CPU wave queries for one set of settings (see the module docs).
pub struct OceanWaveQuery {
    cascades: Vec<QueryCascade>,
    choppiness: f64,
    period: f64,
    cached_time: Option<f64>,
}

impl OceanWaveQuery {
    /// Builds the queries for validated settings (the initial spectrum of every cascade, in f64,
    /// as the GPU's): the answers agree with the GPU textures to f32 rounding.
    pub fn new(settings: &OceanSettings) -> Self {
        Self {
            cascades: ReferenceCascade::all(settings)
                .into_iter()
                .map(QueryCascade::new)
                .collect(),
            choppiness: f64::from(settings.choppiness),
            period: f64::from(settings.loop_period),
            cached_time: None,
        }
    }

    /// Evaluates the fields at `time` (s) unless they are cached for it.
    pub fn prepare(&mut self, time: f64) {
        if self.cached_time == Some(time) {
            return;
        }
        let period = self.period;
        if self.cascades.len() > 1 {
            // One task per cascade on Bevy's compute pool (all cores of the machine).
            ComputeTaskPool::get_or_init(TaskPool::default).scope(|scope| {
                for cascade in &mut self.cascades {
                    scope.spawn(async move { cascade.evaluate(time, period) });
                }
            });
        } else {
            for cascade in &mut self.cascades {
                cascade.evaluate(time, period);
            }
        }
        self.cached_time = Some(time);
    }

    /// [`prepare`](Self::prepare) inside a task of Bevy's `AsyncComputeTaskPool`: each cascade
    /// is another task of that pool, awaited. Not the compute pool, which runs the systems: a
    /// system sampling [`OceanWaves`] blocks its thread until this evaluation is done, and a scope
    /// or tasks on the compute pool could then wait for that very thread (a scope runs other
    /// tasks, systems among them, while it waits): the windowed demo froze both ways on a 2-core
    /// machine, where the compute pool has one thread.
    async fn prepare_in_task(&mut self, time: f64) {
        if self.cached_time == Some(time) {
            return;
        }
        let period = self.period;
        if self.cascades.len() > 1 {
            let pool = AsyncComputeTaskPool::get_or_init(TaskPool::default);
            let tasks: Vec<_> = std::mem::take(&mut self.cascades)
                .into_iter()
                .map(|mut cascade| {
                    pool.spawn(async move {
                        cascade.evaluate(time, period);
                        cascade
                    })
                })
                .collect();
            for task in tasks {
                self.cascades.push(task.await);
            }
        } else {
            for cascade in &mut self.cascades {
                cascade.evaluate(time, period);
            }
        }
        self.cached_time = Some(time);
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
        debug_assert!(self.cached_time.is_some(), "prepare() before sampling");
        let mut sum = PointFields::default();
        for cascade in &self.cascades {
            cascade.add_fields(world, self.choppiness, &mut sum);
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
/// advances.
///
/// Costs nothing until sampled. Once an app samples, every new clock time is evaluated in the
/// background (one task per cascade on Bevy's `AsyncComputeTaskPool`, never on the compute pool
/// that runs the systems, one of which may be waiting for them) while the frame renders, so the
/// next frame's samples find their fields ready and cost only the bilinear lookups and Newton
/// steps (BENCHMARKS.md). An app that stops sampling stops the background work after one frame.
/// The initial spectrum is rebuilt only after a settings change.
#[derive(Resource)]
pub struct OceanWaves {
    settings: OceanSettings,
    state: WavesState,
    time: f64,
    /// Sampled since the last update: keep evaluating new times ahead.
    sampled: bool,
}

/// Where the fields of [`OceanWaves`] are.
enum WavesState {
    /// Not built (never sampled, or the settings changed).
    Empty,
    /// Built; fields cached for some time.
    Ready(Box<OceanWaveQuery>),
    /// Being built or evaluated in the background.
    Pending(Task<Box<OceanWaveQuery>>),
}

impl OceanWaves {
    /// Queries for `settings` (validated by the caller) at simulated time `time` (s).
    pub fn new(settings: &OceanSettings, time: f64) -> Self {
        Self {
            settings: settings.clone(),
            state: WavesState::Empty,
            time,
            sampled: false,
        }
    }

    /// The simulated time [`sample`](Self::sample) answers for, s (the ocean clock's at the last
    /// update).
    pub fn time(&self) -> f64 {
        self.time
    }

    fn query(&mut self) -> &mut OceanWaveQuery {
        self.sampled = true;
        let state = std::mem::replace(&mut self.state, WavesState::Empty);
        self.state = WavesState::Ready(match state {
            WavesState::Ready(query) => query,
            WavesState::Pending(task) => block_on(task),
            WavesState::Empty => Box::new(OceanWaveQuery::new(&self.settings)),
        });
        match &mut self.state {
            WavesState::Ready(query) => query,
            _ => unreachable!("just set"),
        }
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

    /// Whether the fields of the current time are being evaluated in the background.
    pub fn is_evaluating(&self) -> bool {
        matches!(self.state, WavesState::Pending(_))
    }

    /// Starts evaluating the current time in the background (after a sample since the last
    /// call), building the queries first if the settings changed.
    fn prefetch(&mut self) {
        if !std::mem::take(&mut self.sampled) {
            return;
        }
        let time = self.time;
        let query = match std::mem::replace(&mut self.state, WavesState::Empty) {
            WavesState::Ready(query) => Some(query),
            WavesState::Empty => None,
            pending @ WavesState::Pending(_) => {
                self.state = pending;
                return;
            }
        };
        let settings = self.settings.clone();
        self.state = WavesState::Pending(
            AsyncComputeTaskPool::get_or_init(TaskPool::default).spawn(async move {
                let mut query = query.unwrap_or_else(|| Box::new(OceanWaveQuery::new(&settings)));
                query.prepare_in_task(time).await;
                query
            }),
        );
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

/// Drops the spectrum of [`OceanWaves`] when the settings change, sets its time to the clock's
/// and, if it was sampled this frame, starts evaluating that time in the background.
pub fn update_ocean_waves(
    settings: Res<OceanSettings>,
    clock: Res<OceanClock>,
    mut waves: ResMut<OceanWaves>,
) {
    if settings.is_changed() {
        // Validated here too: a system may change the settings after this frame's validation.
        let mut validated = settings.clone();
        validated.validate();
        if waves.settings != validated {
            waves.settings = validated;
            waves.state = WavesState::Empty;
        }
    }
    if waves.time != clock.seconds {
        waves.time = clock.seconds;
        waves.prefetch();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{reference::Field, settings::OceanCascade};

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
            assert!((sample.height - (first + second)).abs() < 1e-5);
            assert_eq!(sample.iterations, 0);
        }
    }

    #[test]
    fn every_field_at_texel_points_is_the_reference_field() {
        let mut s = settings();
        s.cascades.truncate(1);
        s.validate();
        let mut query = OceanWaveQuery::new(&s);
        let reference = &ReferenceCascade::all(&s)[0];
        let time = 7.25;
        let (fields, velocity) = (reference.fields(time), reference.velocity_fields(time));
        query.prepare(time);
        let lambda = f64::from(s.choppiness);
        let spacing = reference.band.tile_length / 64.0;
        for (i, j) in [(0u32, 0u32), (5, 9), (63, 17), (31, 32)] {
            let at = (j * 64 + i) as usize;
            let got = query.fields_at(DVec2::new(f64::from(i), f64::from(j)) * spacing);
            let want = |f: Field| fields.get(f)[at];
            let pairs = [
                (got.height, want(Field::Height)),
                (got.displacement.x, want(Field::DisplacementX)),
                (got.displacement.y, want(Field::DisplacementZ)),
                (got.slope.x, want(Field::SlopeX)),
                (got.slope.y, want(Field::SlopeZ)),
                (got.dx_dx, want(Field::DxDx)),
                (got.dz_dz, want(Field::DzDz)),
                (got.dx_dz, want(Field::DxDz)),
                (got.velocity.y, velocity[0][at]),
                (got.velocity.x, lambda * velocity[1][at]),
                (got.velocity.z, lambda * velocity[2][at]),
            ];
            for (k, (a, b)) in pairs.into_iter().enumerate() {
                // f32 transforms (as on the GPU) against the f64 reference.
                assert!(
                    (a - b).abs() < 1e-5 * (1.0 + b.abs()),
                    "field {k} at ({i}, {j}): {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn velocity_moves_the_surface_point() {
        // The surface point of a fixed source x⃗₀ moves with the sampled velocity.
        let s = settings();
        let mut query = OceanWaveQuery::new(&s);
        // ε balances f32 rounding of the fields (~1e-7 m / ε) against the O((ωε)²) truncation.
        let (t, eps) = (20.0, 1e-2);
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
                (fd - sample.velocity).length() < 2e-3 * sample.velocity.length().max(0.1),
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
    fn sampled_waves_evaluate_the_next_time_in_the_background() {
        let mut app = App::new();
        app.init_resource::<OceanClock>()
            .insert_resource(settings())
            .add_plugins(OceanWavesPlugin);
        app.update();
        let point = DVec2::new(-3.0, 11.0);
        // Not sampled yet: a new time starts nothing.
        app.world_mut().resource_mut::<OceanClock>().seconds = 1.0;
        app.update();
        assert!(!app.world().resource::<OceanWaves>().is_evaluating());
        app.world_mut().resource_mut::<OceanWaves>().sample(point);
        for (frame, time) in [2.0, 3.0].into_iter().enumerate() {
            app.world_mut().resource_mut::<OceanClock>().seconds = time;
            app.update();
            let mut waves = app.world_mut().resource_mut::<OceanWaves>();
            assert!(waves.is_evaluating(), "frame {frame}");
            let expected = OceanWaveQuery::new(&settings()).sample(point, time);
            assert_eq!(waves.sample(point), expected);
        }
        // Frames without samples (the first still evaluates ahead), then a sample: the fields of
        // the stale background time are not used for the new one.
        for time in [4.0, 5.0, 6.0] {
            app.world_mut().resource_mut::<OceanClock>().seconds = time;
            app.update();
        }
        let expected = OceanWaveQuery::new(&settings()).sample(point, 6.0);
        let mut waves = app.world_mut().resource_mut::<OceanWaves>();
        assert_eq!(waves.sample(point), expected);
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
