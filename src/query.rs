//! CPU wave queries: the water surface at any world point and any time, consistent with the GPU.
//!
//! Takes the [`OceanSea`] and produces, for a world position (x, z) and a simulated time t, the
//! height of the water above (x, z), its normal, its velocity and the Jacobian of the choppy
//! displacement there ([`OceanWaterSample`]).
//!
//! How: each cascade's eight fields and three time derivatives are evaluated at t from the
//! same initial spectrum, seed, integer frequencies and phase ticks as the GPU (built by the
//! f64 reference, [`crate::reference`]; phases in f64, the six packed inverse FFTs in f32 like
//! the GPU's). A field at a world point is the bilinear interpolation of its periodic grid, as a
//! linear sampler of the GPU textures gives it when sampled at `world_xz / L + 0.5 / N`
//! ([`texture_coordinate`]); the eleven fields of a texel are interleaved so a lookup touches
//! four cache lines per cascade. Because the surface point above texel x⃗₀ is x⃗₀ + λD(x⃗₀), the
//! water above (x, z) is found by Newton's method on x⃗₀ + λD(x⃗₀) = (x, z) with the Jacobian of
//! the map, starting from x⃗₀ = (x, z), at most [`MAX_ITERATIONS`] steps, stopping when the
//! residual is below [`TOLERANCE`] m (reported in every sample).
//!
//! Two ways to ask, by what they cost and what they give:
//!
//! - [`OceanWaves`] (a resource, for gameplay: buoys, boats, a camera above the water): never
//!   blocks a frame. A background thread evaluates the clock's time within a share of one core
//!   ([`OceanWaveQuerySettings::cpu_share`], default 6 %: 1 ms of a 60 fps frame) at a bounded
//!   resolution ([`OceanWaveQuerySettings::max_resolution`], default 128 texels per cascade, so
//!   the cost does not grow with the GPU's quality level); a sample reads the newest fields and
//!   moves them to the requested time with their time derivatives (first order). Accuracy
//!   against the drawn surface (tests below): at full resolution, the fields' f32 rounding plus
//!   the extrapolation over their age (under a millimetre at a 50 ms age on the default sea);
//!   at the default 128, the waves each cascade's grid leaves out too (a few centimetres RMS on
//!   the default 256² sea, BENCHMARKS.md).
//! - [`OceanWaveQuery`] (a plain struct): exact at any time (the GPU's fields to f32 rounding,
//!   tested against the GPU), at the price of evaluating every cascade at its own N whenever the
//!   time changes: for tools, tests and one-off questions, not for every frame.
//!
//! Coarser grids were measured: each cascade's band ends at its own Nyquist wavenumber, so
//! dropping the top of a band removes real waves (at 64² instead of 256², 0.56 m worst height
//! error on a 1.75 m sea; at 128², 0.12 m).

use bevy::{
    math::{DVec2, DVec3},
    prelude::*,
};

use std::{
    sync::{Arc, Condvar, Mutex},
    thread::JoinHandle,
    time::Instant,
};

use rustfft::{
    Fft, FftPlanner,
    num_complex::{Complex32, Complex64},
};

use crate::{
    OceanSystems,
    reference::ReferenceCascade,
    sea::OceanSea,
    settings::{Checker, ranges},
    sim::OceanClock,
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
    /// The simulated time of the fields the sample was computed from, s; the sample was moved
    /// from there to the time asked with the fields' time derivatives. `None` before any
    /// fields exist ([`OceanWaves`] just started): the sample is then the still sea level.
    pub fields_time: Option<f64>,
}

impl OceanWaterSample {
    /// Still water at sea level (what [`OceanWaves`] answers before its first fields).
    pub fn still(point: DVec2) -> Self {
        Self {
            height: 0.0,
            normal: DVec3::Y,
            jacobian: 1.0,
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
    /// Row-major index j·n + i in the query grid.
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

/// One cascade's fields at one time on its query grid, stored transposed (`texels[i·n + j]` is
/// column i, row j).
#[derive(Clone, Debug)]
struct FieldGrid {
    n: usize,
    tile_length: f64,
    texels: Vec<Texel>,
}

impl FieldGrid {
    /// Adds this cascade's fields at world point `world` (bilinear, periodic), moved `dt`
    /// seconds forward with their time derivatives, to `sum`.
    fn add_fields(&self, world: DVec2, dt: f64, choppiness: f64, sum: &mut PointFields) {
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
        sum.height += f[0] + dt * f[8];
        sum.dx_dz += f[1];
        sum.slope += DVec2::new(f[2], f[3]);
        sum.displacement += DVec2::new(f[4] + dt * f[9], f[5] + dt * f[10]);
        sum.dx_dx += f[6];
        sum.dz_dz += f[7];
        sum.velocity += DVec3::new(choppiness * f[9], f[8], choppiness * f[10]);
    }
}

/// Every cascade's fields at one time: what samples are computed from.
#[derive(Clone, Debug)]
pub struct OceanWaveFields {
    /// The simulated time of the fields, s.
    pub time: f64,
    choppiness: f64,
    cascades: Vec<FieldGrid>,
}

impl OceanWaveFields {
    fn fields_at(&self, world: DVec2, dt: f64) -> PointFields {
        let mut sum = PointFields::default();
        for cascade in &self.cascades {
            cascade.add_fields(world, dt, self.choppiness, &mut sum);
        }
        sum
    }

    /// The water above `target` (world x, z in m) at `time` (s): these fields moved to it with
    /// their time derivatives.
    pub fn sample(&self, target: DVec2, time: f64) -> OceanWaterSample {
        let dt = time - self.time;
        let lambda = self.choppiness;
        let mut source = target;
        let mut fields = self.fields_at(source, dt);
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
            fields = self.fields_at(source, dt);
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
            fields_time: Some(self.time),
        }
    }
}

/// One cascade prepared for evaluation at any time: its non-zero bins on its query grid, the
/// FFT plan and scratch grids.
struct QueryCascade {
    n: usize,
    tile_length: f64,
    bins: Vec<QueryBin>,
    fft: Arc<dyn Fft<f32>>,
    grids: [Vec<Complex32>; GRIDS],
    transposed: Vec<Complex32>,
    scratch: Vec<Complex32>,
}

impl QueryCascade {
    /// The cascade on a grid of `resolution` texels per side (its own N when that is smaller):
    /// bins beyond the grid's Nyquist wavenumber are left out.
    fn new(reference: &ReferenceCascade, resolution: u32) -> Self {
        let n = reference.n;
        let q = resolution.clamp(2, n).next_power_of_two().min(n);
        let half = (q / 2) as i32;
        let mut bins = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (si, sj) = (spectrum::signed_index(i, n), spectrum::signed_index(j, n));
                // The query grid's Nyquist row and column have no partner on it.
                if q < n && (si.abs() >= half || sj.abs() >= half) {
                    continue;
                }
                let at = (j * n + i) as usize;
                let partner = (((n - j) % n) * n + (n - i) % n) as usize;
                let (h0, h0_partner) = (reference.h0[at], reference.h0[partner]);
                if h0 == Complex64::ZERO && h0_partner == Complex64::ZERO {
                    continue;
                }
                let k = spectrum::wave_vector(i, j, n, reference.band.tile_length);
                let (qi, qj) = (
                    si.rem_euclid(q as i32) as u32,
                    sj.rem_euclid(q as i32) as u32,
                );
                bins.push(QueryBin {
                    at: qj * q + qi,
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
        let fft = FftPlanner::new().plan_fft_inverse(q as usize);
        let len = (q * q) as usize;
        Self {
            n: q as usize,
            tile_length: reference.band.tile_length,
            bins,
            scratch: vec![Complex32::ZERO; fft.get_inplace_scratch_len()],
            fft,
            grids: std::array::from_fn(|_| vec![Complex32::ZERO; len]),
            transposed: vec![Complex32::ZERO; len],
        }
    }

    /// The fields at `time` (s) (the reference's conventions, [`crate::reference`]): phases in
    /// f64 exactly as the reference, transforms in f32 as on the GPU.
    fn evaluate(&mut self, time: f64, period: f64) -> FieldGrid {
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
        let mut texels = vec![Texel::default(); n * n];
        for (g, grid) in self.grids.iter_mut().enumerate() {
            // Rows (along x), transpose, rows again (along z); the result stays transposed.
            self.fft.process_with_scratch(grid, &mut self.scratch);
            transpose(grid, &mut self.transposed, n);
            self.fft
                .process_with_scratch(&mut self.transposed, &mut self.scratch);
            for (texel, value) in texels.iter_mut().zip(&self.transposed) {
                texel.0[2 * g] = value.re;
                texel.0[2 * g + 1] = value.im;
            }
        }
        FieldGrid {
            n,
            tile_length: self.tile_length,
            texels,
        }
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

/// Evaluates a sea's fields at any time: every cascade, at a bounded resolution.
struct Evaluator {
    cascades: Vec<QueryCascade>,
    choppiness: f64,
    period: f64,
}

impl Evaluator {
    fn new(sea: &OceanSea, resolution: u32) -> Self {
        Self {
            cascades: ReferenceCascade::all(sea)
                .iter()
                .map(|reference| QueryCascade::new(reference, resolution))
                .collect(),
            choppiness: f64::from(sea.settings.choppiness),
            period: sea.loop_period(),
        }
    }

    /// Every cascade at `time`, one after another on this thread.
    fn evaluate(&mut self, time: f64) -> OceanWaveFields {
        let period = self.period;
        OceanWaveFields {
            time,
            choppiness: self.choppiness,
            cascades: self
                .cascades
                .iter_mut()
                .map(|c| c.evaluate(time, period))
                .collect(),
        }
    }

    /// Every cascade at `time`, one thread each (plain threads: no task pool is blocked on).
    fn evaluate_parallel(&mut self, time: f64) -> OceanWaveFields {
        let period = self.period;
        let cascades = std::thread::scope(|scope| {
            let handles: Vec<_> = self
                .cascades
                .iter_mut()
                .map(|c| scope.spawn(move || c.evaluate(time, period)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a cascade's evaluation"))
                .collect()
        });
        OceanWaveFields {
            time,
            choppiness: self.choppiness,
            cascades,
        }
    }
}

/// CPU wave queries for one sea, exact at any time: every cascade at its own N (see the module
/// docs). Evaluating a new time costs a full CPU transform of every cascade.
pub struct OceanWaveQuery {
    evaluator: Evaluator,
    fields: Option<OceanWaveFields>,
}

impl OceanWaveQuery {
    /// Builds the queries for a sea (the initial spectrum of every cascade, in f64, as the
    /// GPU's): the answers agree with the GPU textures to f32 rounding.
    pub fn new(sea: &OceanSea) -> Self {
        Self::with_resolution(sea, u32::MAX)
    }

    /// The queries at `resolution` texels per cascade at most (its own N when smaller): fewer
    /// waves, cheaper times.
    pub fn with_resolution(sea: &OceanSea, resolution: u32) -> Self {
        Self {
            evaluator: Evaluator::new(sea, resolution),
            fields: None,
        }
    }

    /// Evaluates the fields at `time` (s) unless they are cached for it.
    pub fn prepare(&mut self, time: f64) {
        if self.fields.as_ref().is_some_and(|f| f.time == time) {
            return;
        }
        self.fields = Some(self.evaluator.evaluate_parallel(time));
    }

    /// The fields of the last prepared time.
    pub fn fields(&self) -> Option<&OceanWaveFields> {
        self.fields.as_ref()
    }

    /// The water above each of `points` (world x, z in m) at `time` (s).
    pub fn sample_many(&mut self, points: &[DVec2], time: f64) -> Vec<OceanWaterSample> {
        self.prepare(time);
        let fields = self.fields.as_ref().expect("just prepared");
        points.iter().map(|&p| fields.sample(p, time)).collect()
    }

    /// The water above `point` (world x, z in m) at `time` (s).
    pub fn sample(&mut self, point: DVec2, time: f64) -> OceanWaterSample {
        self.prepare(time);
        self.fields
            .as_ref()
            .expect("just prepared")
            .sample(point, time)
    }

    #[cfg(test)]
    fn fields_at(&self, world: DVec2) -> PointFields {
        self.fields
            .as_ref()
            .expect("prepare() before sampling")
            .fields_at(world, 0.0)
    }
}

/// How [`OceanWaves`] evaluates the sea. A resource; change it at any time.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Resource)]
pub struct OceanWaveQuerySettings {
    /// Texels per side of each cascade's query fields, at most: a power of two in [16, 1024],
    /// or 0 for every cascade at its own N (exact to the drawn surface, but the cost grows with
    /// the quality level: four 512² cascades take about 25 ms of one core per new time).
    /// Default 128.
    pub max_resolution: u32,
    /// Share of one CPU core the background evaluation may take, in [0.01, 1]. Default 0.06
    /// (1 ms of every 16.7 ms frame); a new time is evaluated as often as that allows.
    pub cpu_share: f32,
}

impl Default for OceanWaveQuerySettings {
    fn default() -> Self {
        Self {
            max_resolution: 128,
            cpu_share: ranges::QUERY_CPU_SHARE.default,
        }
    }
}

impl OceanWaveQuerySettings {
    /// Clamps the fields into their ranges, warning once per changed field.
    pub fn validate(&mut self) -> Vec<String> {
        let mut c = Checker::default();
        c.clamp(&ranges::QUERY_CPU_SHARE, &mut self.cpu_share);
        let mut warnings: Vec<String> =
            c.0.into_iter()
                .map(|w| format!("OceanWaveQuerySettings.{}: {}", w.field, w.message))
                .collect();
        if self.max_resolution != 0 {
            let fixed = self.max_resolution.clamp(16, 1024).next_power_of_two();
            if fixed != self.max_resolution {
                warnings.push(format!(
                    "OceanWaveQuerySettings.max_resolution: {} is not a power of two in \
                     [16, 1024] (or 0); using {fixed}",
                    self.max_resolution
                ));
                self.max_resolution = fixed;
            }
        }
        warnings
    }

    /// The resolution cap as texels (0: none).
    fn cap(&self) -> u32 {
        if self.max_resolution == 0 {
            u32::MAX
        } else {
            self.max_resolution
        }
    }
}

/// What the worker thread shares with [`OceanWaves`].
#[derive(Default)]
struct Exchange {
    /// The newest time asked for, with its sea and resolution.
    request: Option<(Arc<OceanSea>, u32, f64)>,
    /// The newest fields evaluated, with their sea's revision and resolution.
    result: Option<(u64, u32, Arc<OceanWaveFields>)>,
    /// The share of a core the worker may use.
    cpu_share: f32,
    /// Seconds spent evaluating, and evaluations done, since the start.
    busy: f64,
    evaluations: u64,
    stop: bool,
}

/// The background thread of [`OceanWaves`]: evaluates the newest requested time, then rests
/// long enough to stay within its CPU share. Nothing ever waits on it but its own drop.
struct Worker {
    shared: Arc<(Mutex<Exchange>, Condvar)>,
    handle: Option<JoinHandle<()>>,
}

impl Worker {
    fn start(cpu_share: f32) -> Self {
        let shared = Arc::new((
            Mutex::new(Exchange {
                cpu_share,
                ..Exchange::default()
            }),
            Condvar::new(),
        ));
        let thread_shared = Arc::clone(&shared);
        let handle = std::thread::Builder::new()
            .name("bevy_ocean waves".into())
            .spawn(move || Self::run(&thread_shared))
            .ok();
        if handle.is_none() {
            warn!("bevy_ocean: no thread for the wave queries; OceanWaves answers still water");
        }
        Self { shared, handle }
    }

    fn run(shared: &(Mutex<Exchange>, Condvar)) {
        let (lock, wake) = shared;
        let mut evaluator: Option<(u64, u32, Evaluator)> = None;
        loop {
            // The newest request, once there is one.
            let (sea, resolution, time, share) = {
                let Ok(mut exchange) = lock.lock() else {
                    return;
                };
                loop {
                    if exchange.stop {
                        return;
                    }
                    if let Some(request) = exchange.request.take() {
                        break (request.0, request.1, request.2, exchange.cpu_share);
                    }
                    exchange = match wake.wait(exchange) {
                        Ok(guard) => guard,
                        Err(_) => return,
                    };
                }
            };
            let start = Instant::now();
            if evaluator
                .as_ref()
                .is_none_or(|(revision, r, _)| *revision != sea.revision || *r != resolution)
            {
                evaluator = Some((sea.revision, resolution, Evaluator::new(&sea, resolution)));
            }
            let fields = evaluator
                .as_mut()
                .map(|(_, _, e)| (sea.revision, resolution, Arc::new(e.evaluate(time))));
            let busy = start.elapsed();
            let Ok(mut exchange) = lock.lock() else {
                return;
            };
            exchange.result = fields;
            exchange.busy += busy.as_secs_f64();
            exchange.evaluations += 1;
            // Rest so that busy / (busy + rest) ≤ share.
            let share = f64::from(share.clamp(0.01, 1.0));
            let rest = busy.mul_f64(1.0 / share - 1.0);
            let deadline = Instant::now() + rest;
            while !exchange.stop {
                let now = Instant::now();
                if now >= deadline {
                    break;
                }
                exchange = match wake.wait_timeout(exchange, deadline - now) {
                    Ok((guard, _)) => guard,
                    Err(_) => return,
                };
            }
        }
    }

    fn with<R>(&self, f: impl FnOnce(&mut Exchange) -> R) -> Option<R> {
        let (lock, wake) = &*self.shared;
        let mut exchange = lock.lock().ok()?;
        let result = f(&mut exchange);
        wake.notify_all();
        Some(result)
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.with(|exchange| exchange.stop = true);
        if let Some(handle) = self.handle.take() {
            // It stops within one evaluation (its rest is interrupted).
            let _ = handle.join();
        }
    }
}

/// How much CPU [`OceanWaves`]' background evaluation has used ([`OceanWaves::stats`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OceanWaveQueryStats {
    /// Times evaluated since the queries started.
    pub evaluations: u64,
    /// CPU seconds spent evaluating them (one thread).
    pub busy_seconds: f64,
}

/// The wave queries of the app's current [`OceanSea`] and [`OceanClock`], for gameplay
/// systems: take `ResMut<OceanWaves>` and [`sample`](Self::sample) the water under any point
/// now. Kept up to date by [`OceanWavesPlugin`] (part of [`crate::OceanPlugin`]) in
/// `PostUpdate`, after the clock advances.
///
/// Never blocks a frame (see the module docs): costs nothing until sampled; from the first
/// sample on, a background thread evaluates the clock's time within
/// [`OceanWaveQuerySettings`]' CPU share and resolution, and samples read the newest fields,
/// moved to the time asked. Until the first fields exist (a few milliseconds after the first
/// sample, or after a sea change) samples are still water with `fields_time: None`. The worker
/// stops when the app stops sampling.
#[derive(Resource)]
pub struct OceanWaves {
    sea: Arc<OceanSea>,
    settings: OceanWaveQuerySettings,
    time: f64,
    fields: Option<Arc<OceanWaveFields>>,
    worker: Option<Worker>,
    /// Sampled since the last update: keep evaluating new times.
    sampled: bool,
    /// Updates since the last sample.
    idle_updates: u32,
}

/// Updates without a sample after which the background thread stops.
const IDLE_UPDATES: u32 = 120;

impl OceanWaves {
    /// Queries for `sea` at simulated time `time` (s).
    pub fn new(sea: &OceanSea, time: f64, settings: OceanWaveQuerySettings) -> Self {
        Self {
            sea: Arc::new(sea.clone()),
            settings,
            time,
            fields: None,
            worker: None,
            sampled: false,
            idle_updates: 0,
        }
    }

    /// The simulated time [`sample`](Self::sample) answers for, s (the ocean clock's at the last
    /// update).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The newest fields samples are computed from, if any.
    pub fn fields(&self) -> Option<&OceanWaveFields> {
        self.fields.as_deref()
    }

    /// The water above `point` (world x, z in m) now: never blocks.
    pub fn sample(&mut self, point: DVec2) -> OceanWaterSample {
        self.sample_at(point, self.time)
    }

    /// The water above `point` at `time` (s), from the newest fields moved to it (accurate for
    /// times near the clock's; for any time exactly, use [`OceanWaveQuery`]).
    pub fn sample_at(&mut self, point: DVec2, time: f64) -> OceanWaterSample {
        self.sampled = true;
        match &self.fields {
            Some(fields) => fields.sample(point, time),
            None => OceanWaterSample::still(point),
        }
    }

    /// The water above each of `points` now.
    pub fn sample_many(&mut self, points: &[DVec2]) -> Vec<OceanWaterSample> {
        let time = self.time;
        points.iter().map(|&p| self.sample_at(p, time)).collect()
    }

    /// Whether the background thread is running.
    pub fn is_evaluating(&self) -> bool {
        self.worker.is_some()
    }

    /// What the background evaluation has cost so far.
    pub fn stats(&self) -> OceanWaveQueryStats {
        self.worker
            .as_ref()
            .and_then(|w| {
                w.with(|e| OceanWaveQueryStats {
                    evaluations: e.evaluations,
                    busy_seconds: e.busy,
                })
            })
            .unwrap_or_default()
    }

    /// Takes the newest fields of the worker and asks it for the current time.
    fn exchange(&mut self) {
        let sampled = std::mem::take(&mut self.sampled);
        self.idle_updates = if sampled { 0 } else { self.idle_updates + 1 };
        if self.idle_updates > IDLE_UPDATES {
            self.worker = None;
            return;
        }
        if sampled && self.worker.is_none() {
            self.worker = Some(Worker::start(self.settings.cpu_share));
        }
        let Some(worker) = &self.worker else {
            return;
        };
        let (cap, share) = (self.settings.cap(), self.settings.cpu_share);
        let request = (Arc::clone(&self.sea), cap, self.time);
        let newest = worker.with(|exchange| {
            exchange.request = Some(request);
            exchange.cpu_share = share;
            exchange.result.clone()
        });
        // Fields of an older sea or another resolution belong to another ocean.
        if let Some(Some((revision, resolution, fields))) = newest
            && revision == self.sea.revision
            && resolution == cap
        {
            self.fields = Some(fields);
        }
    }
}

/// Keeps [`OceanWaves`] on the current sea and clock. Added by [`crate::OceanPlugin`].
pub struct OceanWavesPlugin;

impl Plugin for OceanWavesPlugin {
    fn build(&self, app: &mut App) {
        app.init_resource::<OceanWaveQuerySettings>()
            .register_type::<OceanWaveQuerySettings>()
            .init_resource::<OceanWaves>()
            .add_systems(PostUpdate, update_ocean_waves.after(OceanSystems::Simulate));
    }
}

impl FromWorld for OceanWaves {
    /// From the world's sea, clock and query settings, or their defaults.
    fn from_world(world: &mut World) -> Self {
        let sea = world
            .get_resource::<OceanSea>()
            .cloned()
            .unwrap_or_default();
        let time = world
            .get_resource::<OceanClock>()
            .map_or(0.0, |c| c.seconds);
        let settings = world
            .get_resource::<OceanWaveQuerySettings>()
            .copied()
            .unwrap_or_default();
        Self::new(&sea, time, settings)
    }
}

/// Follows the sea (a new sea drops the old fields), the query settings (validated) and the
/// clock, and exchanges fields and the next time with the background thread.
pub fn update_ocean_waves(
    sea: Res<OceanSea>,
    clock: Res<OceanClock>,
    mut query_settings: ResMut<OceanWaveQuerySettings>,
    mut waves: ResMut<OceanWaves>,
) {
    if query_settings.is_changed() {
        let mut validated = *query_settings;
        for warning in validated.validate() {
            warn!("bevy_ocean: {warning}");
        }
        if validated != *query_settings {
            *query_settings.bypass_change_detection() = validated;
        }
        if waves.settings != validated {
            // A new resolution: the old fields are of other grids.
            if waves.settings.max_resolution != validated.max_resolution {
                waves.fields = None;
            }
            waves.settings = validated;
        }
    }
    if waves.sea.revision != sea.revision {
        waves.sea = Arc::new(sea.clone());
        waves.fields = None;
    }
    waves.time = clock.seconds;
    waves.exchange();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        reference::Field,
        sea::OceanSeaPlugin,
        settings::{OceanCascade, OceanSettings},
    };
    use std::time::Duration;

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

    #[test]
    fn at_texel_points_without_chop_the_height_is_the_reference_field() {
        let mut s = settings();
        s.choppiness = 0.0;
        let sea = OceanSea::new(&s);
        let mut query = OceanWaveQuery::new(&sea);
        let band = sea.bands[0];
        let reference =
            ReferenceCascade::new(&sea.spectrum, band, 64, s.seed, 0, f64::from(s.loop_period));
        // Cascade 0 alone at its texel points: subtract cascade 1 by sampling it separately.
        let fields = reference.fields(3.0);
        let other = ReferenceCascade::new(
            &sea.spectrum,
            sea.bands[1],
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
            let t = x0 * (64.0 / sea.bands[1].tile_length);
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
        let sea = OceanSea::new(&s);
        let mut query = OceanWaveQuery::new(&sea);
        let reference = &ReferenceCascade::all(&sea)[0];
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
        let mut query = OceanWaveQuery::new(&OceanSea::new(&s));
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
        let mut query = OceanWaveQuery::new(&OceanSea::new(&s));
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

    /// An app with the sea of `settings()`, its clock and the wave queries.
    fn waves_app() -> App {
        let mut app = App::new();
        app.init_resource::<OceanClock>()
            .insert_resource(settings())
            .add_plugins((OceanSeaPlugin, OceanWavesPlugin));
        app.update();
        app
    }

    /// Steps `app` one 60th of a second of clock and wall time, sampling `point`, until the
    /// queries have fields (at most 10 s); returns the sample.
    fn sample_until_ready(app: &mut App, point: DVec2) -> OceanWaterSample {
        let start = Instant::now();
        loop {
            let sample = app.world_mut().resource_mut::<OceanWaves>().sample(point);
            if sample.fields_time.is_some() {
                return sample;
            }
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "no fields after 10 s"
            );
            app.world_mut().resource_mut::<OceanClock>().seconds += 1.0 / 60.0;
            std::thread::sleep(Duration::from_millis(16));
            app.update();
        }
    }

    #[test]
    fn samples_never_wait_and_are_the_exact_sea_moved_to_the_clock() {
        let mut app = waves_app();
        let point = DVec2::new(-3.0, 11.0);
        // Not sampled yet: nothing runs.
        assert!(!app.world().resource::<OceanWaves>().is_evaluating());
        // The first sample answers at once, with still water.
        let start = Instant::now();
        let first = app.world_mut().resource_mut::<OceanWaves>().sample(point);
        assert!(start.elapsed() < Duration::from_millis(50));
        assert_eq!(first, OceanWaterSample::still(point));
        let sample = sample_until_ready(&mut app, point);
        let waves = app.world().resource::<OceanWaves>();
        assert!(waves.is_evaluating());
        let fields_time = sample.fields_time.expect("ready");
        // The fields are the exact sea of their time (this sea's N is under the cap).
        let mut exact = OceanWaveQuery::new(&OceanSea::new(&settings()));
        let at_fields = waves.fields().expect("ready").sample(point, fields_time);
        assert_eq!(at_fields, exact.sample(point, fields_time));
        // Moved 50 ms with their time derivatives: within 5 mm of the exact sea then.
        let later = waves
            .fields()
            .expect("ready")
            .sample(point, fields_time + 0.05);
        let truth = exact.sample(point, fields_time + 0.05);
        assert!(
            (later.height - truth.height).abs() < 5e-3,
            "{} vs {}",
            later.height,
            truth.height
        );
    }

    #[test]
    fn a_new_sea_drops_the_old_fields_and_the_worker_stops_unsampled() {
        let mut app = waves_app();
        let point = DVec2::new(4.0, -7.0);
        sample_until_ready(&mut app, point);
        let mut windier = settings();
        windier.wind_speed = 20.0;
        app.insert_resource(windier.clone());
        app.update();
        // The old sea's fields are gone at once; the new sea's arrive.
        let sample = app.world_mut().resource_mut::<OceanWaves>().sample(point);
        assert_eq!(sample.fields_time, None);
        let sample = sample_until_ready(&mut app, point);
        let time = sample.fields_time.expect("ready");
        let truth = OceanWaveQuery::new(&OceanSea::new(&windier)).sample(point, time);
        let waves = app.world().resource::<OceanWaves>();
        assert_eq!(waves.fields().expect("ready").sample(point, time), truth);
        // Unsampled for long enough, the thread stops.
        for _ in 0..=IDLE_UPDATES + 1 {
            app.update();
        }
        assert!(!app.world().resource::<OceanWaves>().is_evaluating());
    }

    #[test]
    fn the_background_thread_stays_within_its_cpu_share() {
        let mut app = waves_app();
        app.insert_resource(OceanWaveQuerySettings {
            cpu_share: 0.1,
            ..default()
        });
        let point = DVec2::new(1.0, 2.0);
        sample_until_ready(&mut app, point);
        let before = app.world().resource::<OceanWaves>().stats();
        let start = Instant::now();
        while start.elapsed() < Duration::from_millis(1500) {
            app.world_mut().resource_mut::<OceanWaves>().sample(point);
            app.world_mut().resource_mut::<OceanClock>().seconds += 1.0 / 60.0;
            std::thread::sleep(Duration::from_millis(5));
            app.update();
        }
        let after = app.world().resource::<OceanWaves>().stats();
        let share = (after.busy_seconds - before.busy_seconds) / start.elapsed().as_secs_f64();
        assert!(after.evaluations > before.evaluations, "{after:?}");
        // Within its share, give or take one evaluation in flight.
        let per = after.busy_seconds / after.evaluations as f64;
        assert!(
            share <= 0.1 + per / start.elapsed().as_secs_f64() + 0.02,
            "the worker used {:.1} % of a core",
            share * 100.0
        );
    }

    #[test]
    fn a_capped_resolution_leaves_out_only_short_waves() {
        // 256² cascades queried at 64²: the long waves are the same, the heights close.
        let settings = OceanSettings {
            fft_size: 256,
            ..settings()
        };
        let sea = OceanSea::new(&settings);
        let mut full = OceanWaveQuery::new(&sea);
        let mut capped = OceanWaveQuery::with_resolution(&sea, 64);
        let (mut worst, mut sum2) = (0.0f64, 0.0);
        for i in 0..200 {
            let p = DVec2::new(f64::from(i) * 5.3, f64::from(i % 17) * 9.1);
            let d = capped.sample(p, 12.0).height - full.sample(p, 12.0).height;
            worst = worst.max(d.abs());
            sum2 += d * d;
        }
        let rms = (sum2 / 200.0).sqrt();
        assert!(rms < 0.1 * sea.significant_wave_height && worst < sea.significant_wave_height);
        assert!(worst > 0.0, "the cap left nothing out");
    }

    #[test]
    fn the_default_resolution_is_within_centimetres_of_the_drawn_surface() {
        // The default sea (three 256² cascades) drawn, against what OceanWaves answers by
        // default: its fields at 128² and 50 ms old, moved to the time asked. Printed: the
        // figures of BENCHMARKS.md.
        let sea = OceanSea::default();
        let cap = OceanWaveQuerySettings::default().cap();
        let mut drawn = OceanWaveQuery::new(&sea);
        let mut capped = OceanWaveQuery::with_resolution(&sea, cap);
        let points: Vec<DVec2> = (0..400)
            .map(|i| DVec2::new(f64::from(i) * 3.7 - 700.0, f64::from(i % 23) * 11.3))
            .collect();
        let time = 40.0;
        for (label, age, rms_bound, worst_bound) in
            [("fresh", 0.0, 0.05, 0.2), ("50 ms old", 0.05, 0.05, 0.2)]
        {
            capped.prepare(time - age);
            let fields = capped.fields().expect("prepared");
            let (mut worst, mut sum2) = (0.0f64, 0.0);
            for &p in &points {
                let d = fields.sample(p, time).height - drawn.sample(p, time).height;
                worst = worst.max(d.abs());
                sum2 += d * d;
            }
            let rms = (sum2 / points.len() as f64).sqrt();
            println!(
                "default queries ({cap}², {label}) vs drawn: RMS {rms:.4} m, worst {worst:.4} m \
                 (H_s {:.2} m)",
                sea.significant_wave_height
            );
            assert!(
                rms < rms_bound && worst < worst_bound,
                "{label}: {rms} {worst}"
            );
        }
    }

    #[test]
    fn a_multi_threaded_app_sampling_every_frame_never_hangs() {
        // The demo's camera at ultra: a system of the multi-threaded schedule samples every
        // frame while four 512² cascades are evaluated in the background. Bounded in time.
        let (done, finished) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut app = App::new();
            app.add_plugins(bevy::app::TaskPoolPlugin::default())
                .init_resource::<OceanClock>()
                .insert_resource(OceanSettings {
                    fft_size: 512,
                    cascades: [1000.0, 1000.0 / 6.0, 1000.0 / 40.0, 1000.0 / 240.0]
                        .map(|tile_length| OceanCascade { tile_length })
                        .to_vec(),
                    ..default()
                })
                .add_plugins((OceanSeaPlugin, OceanWavesPlugin))
                .add_systems(
                    Update,
                    |mut waves: ResMut<OceanWaves>, mut clock: ResMut<OceanClock>| {
                        clock.seconds += 1.0 / 60.0;
                        waves.sample(DVec2::new(clock.seconds, 3.0));
                    },
                );
            for run in 0..3 {
                for _ in 0..100 {
                    app.update();
                }
                let _ = done.send(run);
            }
        });
        for run in 0..3 {
            let finished_run = finished
                .recv_timeout(Duration::from_secs(60))
                .unwrap_or_else(|_| panic!("run {run} of 100 frames did not finish in 60 s"));
            assert_eq!(finished_run, run);
        }
    }

    #[test]
    fn query_settings_are_validated() {
        let mut s = OceanWaveQuerySettings {
            max_resolution: 100,
            cpu_share: 2.0,
        };
        let warnings = s.validate();
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert_eq!((s.max_resolution, s.cpu_share), (128, 1.0));
        assert!(s.validate().is_empty());
        let mut exact = OceanWaveQuerySettings {
            max_resolution: 0,
            ..default()
        };
        assert!(exact.validate().is_empty());
        assert_eq!(exact.cap(), u32::MAX);
    }
}
