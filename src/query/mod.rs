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
//! residual is below [`TOLERANCE`] m (reported in every sample). Where the question is not "the
//! water above this point" but "where are the surface's points" (spray from a sampled patch of
//! sea), [`OceanWaves::surface_points_at`] evaluates the fields once at given sources, no search.
//!
//! Two ways to ask, by what they cost and what they give:
//!
//! - [`OceanWaves`] (a resource, for gameplay: buoys, boats, a camera above the water): never
//!   blocks a frame. A background thread evaluates the clock's time within a share of one core
//!   ([`OceanWaveQuerySettings::cpu_share`], default 4.5 %: 0.75 ms of a 60 fps frame) at a bounded
//!   resolution ([`OceanWaveQuerySettings::max_resolution`], default 128 texels per cascade, so
//!   the cost does not grow with the GPU's quality level); a sample reads the newest fields and
//!   moves them to the requested time with their time derivatives (first order). Accuracy
//!   against the drawn surface (tested here): at full resolution, the fields' f32 rounding plus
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
//!
//! Files, one job each: `sample.rs` (a sample, the fields' texel layout, the bilinear lookup and
//! the Newton inversion), `evaluate.rs` (the rustfft evaluator), `exact.rs` ([`OceanWaveQuery`]),
//! `settings.rs` ([`OceanWaveQuerySettings`]), `worker.rs` (the background thread); this file
//! holds [`OceanWaves`] and its plugin, `tests.rs` the tests of [`OceanWaves`] as a whole.

mod evaluate;
mod exact;
mod sample;
mod settings;
#[cfg(test)]
mod tests;
mod worker;

use std::sync::Arc;

use bevy::{math::DVec2, prelude::*};

pub use exact::OceanWaveQuery;
pub use sample::{
    MAX_ITERATIONS, OceanSurfacePoint, OceanWaterSample, OceanWaveFields, TOLERANCE,
    texture_coordinate,
};
pub use settings::OceanWaveQuerySettings;
pub use worker::OceanWaveQueryStats;

use crate::{OceanSystems, sea::OceanSea, sim::OceanClock};
use worker::Worker;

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

    /// The water above `point` now: never blocks. `point` is in sea coordinates (x, z, m, in
    /// `f64`): the world's unless the app moves its origin (a floating origin), whose
    /// [`OceanOrigin::to_sea`](crate::surface::OceanOrigin::to_sea) converts a world position.
    /// Exact at any distance from the origin (10⁶ m as at 0).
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
        self.sample_many_at(points, self.time)
    }

    /// The water above each of `points` at `time` (s), as [`sample_at`](Self::sample_at) moves
    /// the newest fields (a physics step's time between two frames).
    pub fn sample_many_at(&mut self, points: &[DVec2], time: f64) -> Vec<OceanWaterSample> {
        self.sampled = true;
        match &self.fields {
            Some(fields) => fields.sample_many(points, time),
            None => points.iter().map(|&p| OceanWaterSample::still(p)).collect(),
        }
    }

    /// The surface points that start from each of `sources` (undisplaced positions, sea
    /// coordinates) at `time` (s), from the newest fields moved to it
    /// ([`OceanWaveFields::surface_points`]: one evaluation per point, no search); before any
    /// fields, still water at the sources.
    pub fn surface_points_at(&mut self, sources: &[DVec2], time: f64) -> Vec<OceanSurfacePoint> {
        self.sampled = true;
        match &self.fields {
            Some(fields) => fields.surface_points(sources, time),
            None => sources
                .iter()
                .map(|&p| OceanSurfacePoint {
                    position: p,
                    water: OceanWaterSample::still(p),
                })
                .collect(),
        }
    }

    /// Waits until the fields of the current time are in, at most `timeout`, and says whether
    /// they came: for tools, tests and lockstep replays, where each frame's water must be that
    /// frame's whatever the machine's speed (a game never needs it: it blocks the frame for one
    /// evaluation, milliseconds). Starts the background thread if it is not running.
    pub fn wait_for_current_fields(&mut self, timeout: std::time::Duration) -> bool {
        self.sampled = true;
        self.idle_updates = 0;
        let current = |waves: &Self| waves.fields.as_ref().is_some_and(|f| f.time == waves.time);
        if current(self) {
            return true;
        }
        if self.worker.is_none() {
            self.worker = Some(Worker::start(self.settings.cpu_share));
        }
        let start = std::time::Instant::now();
        self.trade(true);
        while !current(self) {
            if start.elapsed() > timeout {
                return false;
            }
            std::thread::sleep(std::time::Duration::from_micros(200));
            self.trade(false);
        }
        true
    }

    /// Whether the background thread is running.
    pub fn is_evaluating(&self) -> bool {
        self.worker.is_some()
    }

    /// What the background evaluation has cost so far.
    pub fn stats(&self) -> OceanWaveQueryStats {
        self.worker
            .as_ref()
            .and_then(Worker::stats)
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
        self.trade(true);
    }

    /// Takes the worker's newest fields of this sea, first asking it for the current time if
    /// `ask`.
    fn trade(&mut self, ask: bool) {
        let Some(worker) = &self.worker else {
            return;
        };
        let (cap, share) = (self.settings.cap(), self.settings.cpu_share);
        let request = ask.then(|| (Arc::clone(&self.sea), cap, self.time));
        let newest = worker.with(|exchange| {
            if let Some(request) = request {
                exchange.request = Some(request);
                exchange.cpu_share = share;
            }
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
