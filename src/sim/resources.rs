//! The simulation's public resources: what steers it ([`OceanUpdatePolicy`], [`OceanDemand`],
//! and in the render world [`OceanPassTiming`], [`OceanStepRepeat`]) and what it reports
//! ([`OceanFrameStats`], [`OceanSimulationStatus`]). Plain data, no systems: the stages read and
//! write them (`extract.rs`, `plan.rs`, `node.rs`).

use bevy::prelude::*;

use crate::{
    sea::OceanSea,
    settings::{MAX_CASCADES, OceanRange, ranges},
};

/// When the GPU simulation runs.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Resource, Default)]
pub enum OceanUpdatePolicy {
    /// While some `OceanSurface` is visible to an active camera, or when the app has no
    /// `OceanSurface` at all (it reads [`super::OceanImages`] itself, as the bake example does).
    /// The default: an ocean nobody sees costs no GPU time, and when it is seen again it shows
    /// the exact sea of that time (the waves are a function of time; foam advances by the whole
    /// time elapsed).
    #[default]
    WhenVisible,
    /// Every frame, seen or not.
    Always,
}

/// What the simulation must compute this frame: decided in `PostUpdate` after Bevy's
/// visibility checks by the surface's camera footprint ([`crate::surface::demand`]) from
/// [`OceanUpdatePolicy`]; the default, for apps without surfaces, is everything.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Resource)]
pub struct OceanDemand {
    /// Run the GPU passes this frame.
    pub simulate: bool,
    /// Bit c set: some camera resolves waves of cascade c (see
    /// [`crate::settings::OceanSettings::skip_unresolved_cascades`]); only bits of existing
    /// cascades are set, the first cascade's always.
    pub cascades: u32,
}

impl Default for OceanDemand {
    fn default() -> Self {
        Self {
            simulate: true,
            cascades: ALL_CASCADES,
        }
    }
}

/// [`OceanDemand::cascades`] with every cascade needed.
pub const ALL_CASCADES: u32 = (1 << MAX_CASCADES) - 1;

/// What the simulation's pass system recorded in the last frame (render world), for tests and
/// GUIs.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OceanFrameStats {
    /// Compute passes recorded.
    pub passes: u32,
    /// Dispatches recorded.
    pub dispatches: u32,
    /// The initial-spectrum pass ran.
    pub initial_spectrum: bool,
    /// Cascades updated.
    pub cascades: u32,
    /// Packed complex fields transformed per updated cascade (1 to 4).
    pub fields: u32,
    /// Output textures written (with their mips): displacement, derivatives, and foam while
    /// foam is on (the foam pass ran).
    pub textures: u32,
}

/// Where the simulation stands (render world), for tools and tests: which sea its textures
/// show, and when each cascade was last updated. Written every frame by the step plan
/// ([`super::OceanRenderSystems::Plan`]).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct OceanSimulationStatus {
    /// [`OceanSea::revision`] of the sea whose spectrum the GPU holds and steps (0: none yet).
    pub sea_revision: u64,
    /// FFT size N of that sea.
    pub fft_size: u32,
    /// Its cascade count.
    pub cascades: u32,
    /// Per cascade, the simulated time of its last update, s (`None`: not since the spectrum
    /// changed).
    pub cascade_times: [Option<f64>; MAX_CASCADES],
}

impl OceanSimulationStatus {
    /// Whether the GPU simulates `sea` (its spectrum computed, its fields written from this
    /// frame on).
    pub fn simulates(&self, sea: &OceanSea) -> bool {
        self.sea_revision == sea.revision && sea.revision != 0
    }
}

/// How finely the simulation's GPU time is measured, with Bevy's `RenderDiagnosticsPlugin`. A
/// render-world resource: insert it into the render app (`app.sub_app_mut(RenderApp)`).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OceanPassTiming {
    /// A span per pass (`render/ocean/<pass>`), and the whole step (`render/ocean`). A pass span
    /// also opens a pipeline-statistics query where the GPU has them, and writes two
    /// timestamps: GPU time of its own between passes. The panel (`OceanEguiPlugin`, which
    /// shows every pass) turns it on.
    PerPass,
    /// Only the whole step, `render/ocean`: timestamps on the command encoder around the
    /// passes, nothing inside them. The default: what the quality controller's budget needs.
    #[default]
    Step,
}

/// How many times the simulation step is recorded per frame: 1 (the default) for a game. A
/// render-world resource for benchmarks: K identical steps back to back inside the step's span
/// keep the GPU busy between two timestamps, so the span / K is the time of one step measured
/// without per-pass queries or a load to hold the clocks. Values are clamped to the range
/// [`ranges::STEP_REPEAT`], [1, 1000]. [`OceanFrameStats`] then counts the passes and
/// dispatches of all K.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct OceanStepRepeat(pub u32);

impl OceanStepRepeat {
    /// Every range of this type ([`ranges::STEP`]), for tests and tools.
    pub const RANGES: &[OceanRange] = &ranges::STEP;

    /// The steps recorded: the value clamped into [`ranges::STEP_REPEAT`].
    pub fn steps(self) -> u32 {
        let range = &ranges::STEP_REPEAT;
        self.0.clamp(range.min as u32, range.max as u32)
    }
}

impl Default for OceanStepRepeat {
    fn default() -> Self {
        Self(ranges::STEP_REPEAT.default as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_repeat_is_clamped_into_its_range() {
        assert_eq!(OceanStepRepeat::default(), OceanStepRepeat(1));
        assert_eq!(OceanStepRepeat(0).steps(), 1);
        assert_eq!(OceanStepRepeat(7).steps(), 7);
        assert_eq!(OceanStepRepeat(1000).steps(), 1000);
        assert_eq!(OceanStepRepeat(u32::MAX).steps(), 1000);
    }
}
