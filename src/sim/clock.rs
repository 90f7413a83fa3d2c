//! The simulated time (main world).
//!
//! Takes Bevy's `Time` and the sea's `time_scale` and produces [`OceanClock`], advanced every
//! frame in `PostUpdate` ([`crate::OceanSystems::Simulate`]) unless the app steps it itself
//! ([`OceanClockSource::Manual`]).

use bevy::prelude::*;

use crate::sea::OceanSea;

/// Simulated time of the ocean, advanced every frame by `Time::delta × time_scale`.
///
/// Set `seconds` to jump to any time: the ocean is exactly periodic in the loop period, so any
/// time, also days ahead, gives the exact sea.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Reflect)]
#[reflect(Resource, Default)]
pub struct OceanClock {
    /// Simulated time, s.
    pub seconds: f64,
    /// Simulated time of the last step, s (negative when time runs backward).
    pub delta: f64,
}

/// What advances [`OceanClock`].
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Resource, Default)]
pub enum OceanClockSource {
    /// Bevy's `Time` times `time_scale`, every frame (the default). Bevy's virtual clock caps
    /// one step at its `max_delta` (250 ms by default).
    #[default]
    Time,
    /// The app sets `OceanClock::seconds` and `delta` itself (tools that step time by hand,
    /// such as the bake: any step, exactly).
    Manual,
}

/// Advances the simulated time by the frame's delta times the time scale (unless the clock is
/// [`OceanClockSource::Manual`]).
pub fn advance_ocean_clock(
    time: Res<Time>,
    sea: Res<OceanSea>,
    source: Option<Res<OceanClockSource>>,
    mut clock: ResMut<OceanClock>,
) {
    if source.is_some_and(|s| *s == OceanClockSource::Manual) {
        return;
    }
    let delta = time.delta_secs_f64() * f64::from(sea.settings.time_scale);
    clock.delta = delta;
    clock.seconds += delta;
}
