//! The step plan: what the simulation runs this frame, decided in one place.
//!
//! Takes the extracted sea and clock, the demand (is the ocean seen, which cascades are
//! resolved), what the buffers system changed ([`OceanBuffersRevision`]) and whether the GPU
//! resources are ready, and produces an [`OceanStepPlan`]: whether the initial spectrum runs,
//! which cascades are updated with what time step (for foam), how many packed fields are
//! transformed, and whether the foam texture is written; from it the frame uniform
//! ([`OceanStepPlan::frame`]) and [`OceanSimulationStatus`]. [`OceanStepState`] is written here
//! only. [`plan_step`] is plain Rust, unit-tested below; [`prepare_ocean_step`] runs it once per
//! frame in the render world ([`super::OceanRenderSystems::Plan`]), so the pass system only
//! records what the plan says.

use bevy::prelude::*;

use super::{
    bind_groups::OceanBindGroups,
    buffers::{OceanBuffers, OceanBuffersRevision},
    extract::ExtractedOcean,
    gpu_types::GpuOceanFrame,
    pipelines::OceanPipelineIds,
    resources::OceanSimulationStatus,
};
use crate::{sea::OceanSea, settings::MAX_CASCADES, spectrum::phase::time_ticks};
use bevy::render::{
    render_resource::PipelineCache,
    renderer::{RenderDevice, RenderQueue},
};

/// After skipped frames a cascade's foam step spans the time since its last update, capped at
/// this many foam decay times (foam older than that is gone, e⁻⁵), so one long step does not
/// saturate the growth term.
pub const MAX_FOAM_STEP_DECAYS: f64 = 5.0;

/// What the simulation remembers between steps (render world).
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct OceanStepState {
    /// The initial spectrum must be (re)computed: set when its inputs change.
    pub spectrum_pending: bool,
    /// Per cascade, the simulated time of its last update, s (`None`: not since the spectrum
    /// changed). The next update's foam advances from it, so a paused or skipped cascade
    /// resumes with the foam of the elapsed time; the most stale cascades update first.
    pub cascade_times: [Option<f64>; MAX_CASCADES],
    /// The foam texture may hold foam: turning foam off then clears it once.
    pub foam_written: bool,
    /// The simulated time of the foam's last update, s (`None`: not since the spectrum
    /// changed): its next step spans the time since.
    pub foam_time: Option<f64>,
    /// The buffers' revision this state last followed ([`Self::follow_buffers`]).
    pub buffers: OceanBuffersRevision,
}

impl OceanStepState {
    /// Follows what the buffers system changed since the last frame: new spectrum parameters
    /// make the initial spectrum pending and forget every cascade's and the foam's last update
    /// (the fields start again from the new spectrum); new buffers hold no foam.
    pub fn follow_buffers(&mut self, revision: OceanBuffersRevision) {
        if revision.spectrum != self.buffers.spectrum {
            self.spectrum_pending = true;
            self.cascade_times = [None; MAX_CASCADES];
            self.foam_time = None;
        }
        if revision.allocation != self.buffers.allocation {
            self.foam_written = false;
        }
        self.buffers = revision;
    }
}

/// What runs this frame.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct OceanStepPlan {
    /// Run the initial-spectrum pass first.
    pub initial_spectrum: bool,
    /// The cascades updated, ascending, each with the simulated time since its last update, s.
    pub cascades: Vec<(u32, f64)>,
    /// Packed complex fields transformed per updated cascade.
    pub field_count: u32,
    /// The foam pass runs (foam on, or the one step that clears it): the foam texture and its
    /// mips are written.
    pub write_foam: bool,
    /// The foam's time step: the simulated time since its last update, capped (s).
    pub foam_step: f64,
}

impl OceanStepPlan {
    /// Nothing runs.
    pub fn is_empty(&self) -> bool {
        !self.initial_spectrum && self.cascades.is_empty()
    }

    /// The frame uniform of this step of `sea` at simulated time `seconds`: the time in phase
    /// ticks, the updated cascades, and the foam's decay and growth over its step.
    pub fn frame(&self, sea: &OceanSea, seconds: f64) -> GpuOceanFrame {
        let settings = &sea.settings;
        let foam = &settings.foam;
        let foam_step = sea.foam_step(self.foam_step);
        let mut frame = GpuOceanFrame {
            ticks: time_ticks(seconds, sea.loop_period()),
            choppiness: settings.choppiness,
            foam_threshold: sea.breaking.threshold as f32,
            foam_enabled: u32::from(foam.enabled),
            field_count: self.field_count,
            update_count: self.cascades.len().min(MAX_CASCADES) as u32,
            write_foam: u32::from(self.write_foam),
            foam_retain: foam_step.retain as f32,
            foam_gain: foam_step.gain as f32,
            ..default()
        };
        for (slot, &(cascade, _)) in self.cascades.iter().take(MAX_CASCADES).enumerate() {
            frame.cascade_list[slot] = cascade;
        }
        for (packed, steps) in frame.doppler.iter_mut().zip(&sea.doppler) {
            *packed = IVec4::from_array(steps.packed());
        }
        frame
    }
}

/// What a plan is decided from.
#[derive(Clone, Copy, Debug)]
pub struct OceanStepInput<'a> {
    /// The sea.
    pub sea: &'a OceanSea,
    /// Simulated time now, s.
    pub now: f64,
    /// Simulated time of the last frame, s.
    pub delta: f64,
    /// Someone sees the ocean ([`super::OceanDemand::simulate`]).
    pub simulate: bool,
    /// Bit c: cascade c is resolved by some camera ([`super::OceanDemand::cascades`]).
    pub needed_cascades: u32,
    /// Pipelines, buffers and bind groups of this sea are ready.
    pub ready: bool,
}

/// Decides this frame's step and advances `state`.
///
/// Nothing runs while the ocean is unseen or its GPU resources are not ready (the state is kept,
/// so the next step resumes with the elapsed time). Otherwise the initial spectrum runs when
/// pending; every cascade is updated on a spectrum change and on the step that clears foam;
/// else those the demand marks (the first always), at most `cascades_per_frame` of them (0:
/// all), the most stale first.
///
/// The plan is written into `plan` (last frame's): its cascade list is reused, so a frame
/// allocates nothing.
pub fn plan_step(state: &mut OceanStepState, input: OceanStepInput, plan: &mut OceanStepPlan) {
    let mut cascades = std::mem::take(&mut plan.cascades);
    cascades.clear();
    *plan = OceanStepPlan {
        cascades,
        ..default()
    };
    if !input.simulate || !input.ready {
        return;
    }
    let settings = &input.sea.settings;
    let foam = &settings.foam;
    let initial_spectrum = std::mem::take(&mut state.spectrum_pending);
    let clear_foam = !foam.enabled && state.foam_written;
    let force_all = initial_spectrum || clear_foam;
    let count = (input.sea.cascade_count() as usize).min(MAX_CASCADES);
    let mut candidates = [0usize; MAX_CASCADES];
    let mut len = 0;
    for c in 0..count {
        if force_all || c == 0 || input.needed_cascades & (1 << c) != 0 {
            candidates[len] = c;
            len += 1;
        }
    }
    let quota = settings.cascades_per_frame as usize;
    let now = input.now;
    if !force_all && quota > 0 && quota < len {
        // Longest wait first; never updated counts as forever; ties by index.
        let wait = |c: usize| state.cascade_times[c].map_or(f64::INFINITY, |t| (now - t).abs());
        candidates[..len].sort_by(|&a, &b| wait(b).total_cmp(&wait(a)).then(a.cmp(&b)));
        len = quota;
        candidates[..len].sort_unstable();
    }
    let cap = (MAX_FOAM_STEP_DECAYS / f64::from(foam.decay)).max(input.delta.abs());
    plan.cascades.extend(candidates[..len].iter().map(|&c| {
        let elapsed = state.cascade_times[c].map_or(input.delta, |last| now - last);
        state.cascade_times[c] = Some(now);
        (c as u32, elapsed.clamp(-cap, cap))
    }));
    let updated = !plan.cascades.is_empty();
    plan.write_foam = updated && (foam.enabled || clear_foam);
    if updated {
        state.foam_written = foam.enabled;
    }
    if plan.write_foam {
        plan.foam_step = state
            .foam_time
            .map_or(input.delta, |last| now - last)
            .clamp(-cap, cap);
        state.foam_time = Some(now);
    }
    plan.initial_spectrum = initial_spectrum;
    plan.field_count = input.sea.packed_field_count;
}

/// Follows the buffers' changes ([`OceanStepState::follow_buffers`]), plans this frame's step
/// ([`plan_step`]), writes the frame uniform ([`OceanStepPlan::frame`]), and publishes
/// [`OceanSimulationStatus`].
#[expect(
    clippy::too_many_arguments,
    reason = "a prepare system takes what it reads and writes"
)]
pub fn prepare_ocean_step(
    ocean: Option<Res<ExtractedOcean>>,
    buffers: Option<ResMut<OceanBuffers>>,
    bind_groups: Option<Res<OceanBindGroups>>,
    ids: Option<Res<OceanPipelineIds>>,
    cache: Res<PipelineCache>,
    mut state: ResMut<OceanStepState>,
    mut plan: ResMut<OceanStepPlan>,
    mut status: ResMut<OceanSimulationStatus>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let (Some(ocean), Some(mut buffers)) = (ocean, buffers) else {
        if !plan.is_empty() {
            *plan = OceanStepPlan::default();
        }
        return;
    };
    state.follow_buffers(buffers.revision);
    let sea = &ocean.sea;
    let algorithm = sea.settings.fft_algorithm;
    let ready = buffers.sea_revision == Some(sea.revision)
        && bind_groups.is_some_and(|groups| groups.is_complete(algorithm))
        && ids.is_some_and(|ids| ids.fft_size == sea.fft_size() && ids.ready(&cache, algorithm));
    plan_step(
        &mut state,
        OceanStepInput {
            sea,
            now: ocean.clock.seconds,
            delta: ocean.clock.delta,
            simulate: ocean.simulate,
            needed_cascades: ocean.needed_cascades,
            ready,
        },
        &mut plan,
    );
    if !plan.cascades.is_empty() {
        buffers.frame.set(plan.frame(sea, ocean.clock.seconds));
        buffers.frame.write_buffer(&device, &queue);
    }
    // This frame's passes leave the fields of this sea once its spectrum is not pending.
    let current = buffers.sea_revision == Some(sea.revision) && !state.spectrum_pending;
    let new_status = OceanSimulationStatus {
        sea_revision: if current { sea.revision } else { 0 },
        fft_size: sea.fft_size(),
        cascades: sea.cascade_count(),
        cascade_times: state.cascade_times,
    };
    if *status != new_status {
        *status = new_status;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::OceanSettings;

    fn input(sea: &OceanSea, now: f64) -> OceanStepInput<'_> {
        OceanStepInput {
            sea,
            now,
            delta: 1.0 / 60.0,
            simulate: true,
            needed_cascades: crate::sim::ALL_CASCADES,
            ready: true,
        }
    }

    /// The plan of a step, planned into a new plan.
    fn fresh_plan(state: &mut OceanStepState, input: OceanStepInput) -> OceanStepPlan {
        let mut plan = OceanStepPlan::default();
        plan_step(state, input, &mut plan);
        plan
    }

    fn pending() -> OceanStepState {
        OceanStepState {
            spectrum_pending: true,
            ..default()
        }
    }

    #[test]
    fn the_frame_lists_the_planned_cascades_with_their_foam_steps() {
        let sea = OceanSea::default();
        let plan = OceanStepPlan {
            initial_spectrum: false,
            cascades: vec![(0, 0.5), (2, -0.25)],
            field_count: 4,
            write_foam: true,
            foam_step: -0.25,
        };
        let frame = plan.frame(&sea, 250.0);
        assert_eq!(frame.update_count, 2);
        assert_eq!(frame.cascade_list.truncate(), UVec2::new(0, 2).extend(0));
        // A quarter of the default 1000 s loop.
        assert_eq!(frame.ticks, 1 << 30);
        let foam = &sea.settings.foam;
        // Time running backward still decays foam.
        assert!((frame.foam_retain - (-foam.decay * 0.25).exp()).abs() < 1e-6);
        let growth = sea.breaking.growth as f32;
        let gain = growth / foam.decay * (1.0 - (-foam.decay * 0.25).exp());
        assert!((frame.foam_gain - gain).abs() < 1e-5 * gain.max(1.0));
        assert_eq!(frame.foam_threshold, sea.breaking.threshold as f32);
        assert_eq!(frame.write_foam, 1);
    }

    /// New buffers and new spectra reach the state once each, as the buffers system counts them.
    #[test]
    fn the_state_follows_the_buffers() {
        let sea = OceanSea::default();
        let mut state = OceanStepState::default();
        // The first buffers: allocated, spectrum uploaded.
        let first = OceanBuffersRevision {
            allocation: 1,
            spectrum: 1,
        };
        state.follow_buffers(first);
        assert!(state.spectrum_pending && !state.foam_written);
        fresh_plan(&mut state, input(&sea, 0.0));
        assert!(!state.spectrum_pending && state.foam_written);
        assert!(state.cascade_times.iter().take(3).all(Option::is_some));
        // The same revision again: nothing changes.
        let before = state.clone();
        state.follow_buffers(first);
        assert_eq!(state, before);
        // A new spectrum in the same buffers: pending, times forgotten, the foam kept.
        state.follow_buffers(OceanBuffersRevision {
            spectrum: 2,
            ..first
        });
        assert!(state.spectrum_pending && state.foam_written);
        assert!(state.cascade_times.iter().all(Option::is_none) && state.foam_time.is_none());
        // New buffers: no foam in them.
        state.follow_buffers(OceanBuffersRevision {
            allocation: 2,
            spectrum: 3,
        });
        assert!(state.spectrum_pending && !state.foam_written);
    }

    #[test]
    fn the_first_ready_step_computes_the_spectrum_and_every_cascade() {
        let sea = OceanSea::default();
        let mut state = pending();
        // Not ready, or unseen: nothing runs and the state waits.
        for (ready, simulate) in [(false, true), (true, false)] {
            let plan = fresh_plan(
                &mut state,
                OceanStepInput {
                    simulate,
                    ready,
                    ..input(&sea, 1.0)
                },
            );
            assert!(plan.is_empty());
            assert_eq!(state, pending());
        }
        let plan = fresh_plan(&mut state, input(&sea, 1.0));
        assert!(plan.initial_spectrum && plan.write_foam);
        assert_eq!(
            plan.cascades,
            [(0, 1.0 / 60.0), (1, 1.0 / 60.0), (2, 1.0 / 60.0)]
        );
        assert_eq!(plan.field_count, 4);
        assert!(!state.spectrum_pending && state.foam_written);
        // The next step: only the step, each cascade by the time since its update.
        let plan = fresh_plan(&mut state, input(&sea, 1.5));
        assert!(!plan.initial_spectrum);
        assert_eq!(plan.cascades, [(0, 0.5), (1, 0.5), (2, 0.5)]);
        // Foam steps from its own last update.
        assert_eq!(plan.foam_step, 0.5);
    }

    /// Planning into last frame's plan gives what planning into a new one gives, and reuses
    /// its list.
    #[test]
    fn a_reused_plan_is_the_fresh_plan() {
        let sea = OceanSea::new(&OceanSettings {
            cascades_per_frame: 2,
            ..default()
        });
        let (mut fresh_state, mut reused_state) = (pending(), pending());
        let mut reused = OceanStepPlan::default();
        for frame in 0..8 {
            let mut step = input(&sea, f64::from(frame) * 0.1);
            step.simulate = frame != 3;
            step.needed_cascades = if frame == 5 { 0b001 } else { 0b111 };
            let fresh = fresh_plan(&mut fresh_state, step);
            plan_step(&mut reused_state, step, &mut reused);
            assert_eq!(reused, fresh, "frame {frame}");
            assert_eq!(reused_state, fresh_state);
        }
        assert!(reused.cascades.capacity() >= 2);
    }

    #[test]
    fn round_robin_updates_the_most_stale_cascades_first() {
        let sea = OceanSea::new(&OceanSettings {
            cascades_per_frame: 1,
            ..default()
        });
        let mut state = pending();
        fresh_plan(&mut state, input(&sea, 0.0));
        let mut order = Vec::new();
        for frame in 1..=6 {
            let plan = fresh_plan(&mut state, input(&sea, f64::from(frame)));
            assert_eq!(plan.cascades.len(), 1);
            let (c, dt) = plan.cascades[0];
            order.push(c);
            // Its foam advances by the whole time since its own last update.
            assert_eq!(dt, if frame <= 3 { f64::from(frame) } else { 3.0 });
        }
        assert_eq!(order, [0, 1, 2, 0, 1, 2]);
    }

    #[test]
    fn unresolved_cascades_wait_and_resume_with_the_elapsed_time() {
        let sea = OceanSea::default();
        let mut state = pending();
        fresh_plan(&mut state, input(&sea, 0.0));
        let plan = fresh_plan(
            &mut state,
            OceanStepInput {
                needed_cascades: 0b001,
                ..input(&sea, 0.1)
            },
        );
        assert_eq!(plan.cascades, [(0, 0.1)]);
        let plan = fresh_plan(&mut state, input(&sea, 0.3));
        let cascades: Vec<u32> = plan.cascades.iter().map(|&(c, _)| c).collect();
        assert_eq!(cascades, [0, 1, 2]);
        assert!((plan.cascades[1].1 - 0.3).abs() < 1e-12);
        // A long pause is capped at five decay times.
        let plan = fresh_plan(&mut state, input(&sea, 1e6));
        let cap = MAX_FOAM_STEP_DECAYS / f64::from(sea.settings.foam.decay);
        assert!(plan.cascades.iter().all(|&(_, dt)| dt == cap));
        assert_eq!(plan.foam_step, cap);
    }

    #[test]
    fn foam_off_clears_the_foam_texture_once() {
        let mut settings = OceanSettings::default();
        let sea = OceanSea::new(&settings);
        let mut state = pending();
        fresh_plan(&mut state, input(&sea, 0.0));
        settings.foam.enabled = false;
        settings.cascades_per_frame = 1;
        let sea = OceanSea::new(&settings);
        let clear = fresh_plan(&mut state, input(&sea, 0.1));
        assert!(clear.write_foam);
        assert_eq!(clear.cascades.len(), 3, "every cascade is cleared");
        let after = fresh_plan(&mut state, input(&sea, 0.2));
        assert!(!after.write_foam);
        assert_eq!(after.cascades.len(), 1);
    }
}
