//! The GPU wave simulation (design §1.2.4–1.2.5; Tessendorf 2004).
//!
//! Takes the [`OceanSea`] (the validated settings and everything derived from them) and the
//! simulated time of [`OceanClock`] and produces, every frame, the textures of [`OceanImages`]:
//! per cascade (one array layer each) the choppy displacement, the slopes and displacement
//! derivatives, the Jacobian and the foam coverage, with mips.
//!
//! Passes ([`OceanPass`]), each recorded by the pass system in the `RenderGraph` schedule
//! before `camera_driver` (`passes.rs`), one WGSL file each:
//! 1. `initial_spectrum.wgsl`: h₀(k⃗) of every bin, only when a setting it depends on changes;
//! 2. `fft.wgsl`, `fft_rows`: the evolved spectrum with exact phases, packed into four complex
//!    fields and transformed along x, one workgroup per row (evolution fused into the load);
//! 3. `fft.wgsl`, `fft_columns`: the transform along z, one workgroup per column;
//! 4. `assemble.wgsl`: the displacement and derivatives textures;
//! 5. `mips.wgsl`: three mip levels of one texture per dispatch;
//! 6. `foam.wgsl`: the Jacobian of the summed cascades on the foam grid over the first tile,
//!    the foam update ([`crate::foam`] is its CPU mirror), and the foam's mips.
//!
//! Shared WGSL lives in import libraries: `types.wgsl` (structs, constants), `bindings.wgsl`
//! (every resource at its index of the binding map, `bindings.rs`), `spectrum.wgsl`,
//! `evolve.wgsl`.
//!
//! The render world, in order: extraction (`extract.rs`: the sea when its revision changes,
//! the clock and the demand every frame); pipelines specialised by N (`pipelines.rs`); buffers
//! created and filled when the sea changes (`buffers.rs`); bind groups rebuilt when a buffer or
//! texture is replaced (`bind_groups.rs`); the step plan (`plan.rs`: what runs this frame,
//! unit-tested); the pass system, which only records. The CPU reference of every pass is
//! [`crate::reference`].

mod bind_groups;
mod bindings;
mod buffers;
mod extract;
mod gpu_types;
mod images;
mod pass;
mod passes;
mod pipelines;
mod plan;

use bevy::{
    asset::embedded_asset,
    core_pipeline::schedule::camera_driver,
    prelude::*,
    render::{
        ExtractSchedule, GpuResourceAppExt, Render, RenderApp, RenderSystems,
        render_resource::{
            DownlevelFlags, SpecializedComputePipelines, TextureUsages, WgpuFeatures,
        },
        renderer::{RenderAdapter, RenderDevice, RenderGraph, RenderGraphSystems},
    },
    shader::load_shader_library,
};

pub use images::{OceanImages, OceanTexturePrecision};
pub use pass::{OceanPass, STEP_SPAN, STEP_SPAN_PATH};
pub(crate) use {buffers::OceanBuffers, extract::ExtractedOcean, passes::ocean_simulation};

use crate::{
    OceanSystems,
    device::{OceanDeviceCapabilities, OceanDeviceLimits},
    fft::MAX_FFT_SIZE,
    sea::{OceanSea, derive_ocean_sea},
    settings::MAX_CASCADES,
};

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

/// When the GPU simulation runs.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Resource, Default)]
pub enum OceanUpdatePolicy {
    /// While some `OceanSurface` is visible to an active camera, or when the app has no
    /// `OceanSurface` at all (it reads [`OceanImages`] itself, as the bake example does). The
    /// default: an ocean nobody sees costs no GPU time, and when it is seen again it shows the
    /// exact sea of that time (the waves are a function of time; foam advances by the whole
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
/// show, and when each cascade was last updated.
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
/// without per-pass queries or a load to hold the clocks. Values are clamped to [1, 1000].
/// [`OceanFrameStats`] then counts the passes and dispatches of all K.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct OceanStepRepeat(pub u32);

impl Default for OceanStepRepeat {
    fn default() -> Self {
        Self(1)
    }
}

/// Runs the wave simulation on the GPU. Added by [`crate::OceanPlugin`] (after
/// [`crate::sea::OceanSeaPlugin`], whose [`OceanSea`] it simulates).
pub struct OceanSimulationPlugin;

impl Plugin for OceanSimulationPlugin {
    fn build(&self, app: &mut App) {
        load_shader_library!(app, "types.wgsl");
        load_shader_library!(app, "bindings.wgsl");
        load_shader_library!(app, "spectrum.wgsl");
        load_shader_library!(app, "evolve.wgsl");
        embedded_asset!(app, "initial_spectrum.wgsl");
        embedded_asset!(app, "fft.wgsl");
        embedded_asset!(app, "fft_radix2.wgsl");
        embedded_asset!(app, "assemble.wgsl");
        embedded_asset!(app, "mips.wgsl");
        embedded_asset!(app, "foam.wgsl");

        app.init_resource::<OceanClock>()
            .init_resource::<OceanDemand>()
            .register_type::<OceanUpdatePolicy>()
            .register_type::<OceanDemand>()
            .register_type::<OceanClock>()
            .register_type::<OceanClockSource>()
            .register_type::<OceanImages>()
            .register_type::<OceanTexturePrecision>()
            .register_type::<OceanDeviceLimits>()
            .add_systems(
                PostUpdate,
                (advance_ocean_clock, images::update_ocean_images)
                    .chain()
                    .in_set(OceanSystems::Simulate)
                    // New images reach the render world in the frame that creates them (no
                    // frame drawn with textures missing on the GPU).
                    .before(bevy::asset::AssetEventSystems),
            );

        let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
            return;
        };
        render_app.add_systems(ExtractSchedule, extract::extract_ocean);
    }

    fn finish(&self, app: &mut App) {
        let precision = match app.world().get_resource::<OceanTexturePrecision>() {
            Some(chosen) => *chosen,
            None => {
                let filterable = app
                    .world()
                    .get_resource::<RenderDevice>()
                    .is_some_and(|d| d.features().contains(WgpuFeatures::FLOAT32_FILTERABLE));
                if filterable {
                    OceanTexturePrecision::Full
                } else {
                    info!(
                        "bevy_ocean: no FLOAT32_FILTERABLE; simulation textures in half precision"
                    );
                    OceanTexturePrecision::Half
                }
            }
        };
        app.insert_resource(precision);
        if let Some(limits) = Self::start_render_world(app, precision) {
            app.insert_resource(limits);
        }
        // The sea and the textures exist from the first frame on, for materials built at
        // startup (blank when the simulation cannot run on this device).
        app.world_mut().run_system_cached(derive_ocean_sea).ok();
        app.world_mut()
            .run_system_cached(images::update_ocean_images)
            .ok();
    }
}

impl OceanSimulationPlugin {
    /// Adds the render-world resources and systems; returns the device's limits, or `None`
    /// (with a warning) when the device cannot run the simulation.
    fn start_render_world(
        app: &mut App,
        precision: OceanTexturePrecision,
    ) -> Option<OceanDeviceLimits> {
        let render_app = app.get_sub_app_mut(RenderApp)?;
        let limits = match device_capabilities(render_app.world(), precision).limits() {
            Ok(limits) => limits,
            Err(reason) => {
                warn!("bevy_ocean: the wave simulation is disabled: {reason}");
                return None;
            }
        };
        if limits.max_fft_size < MAX_FFT_SIZE {
            info!(
                "bevy_ocean: this device simulates FFT sizes up to {}",
                limits.max_fft_size
            );
        }
        if limits.anisotropy == 1 {
            info!(
                "bevy_ocean: software adapter; simulation textures without anisotropic filtering"
            );
        }
        render_app
            .insert_resource(limits)
            .insert_resource(precision)
            .init_resource::<OceanFrameStats>()
            .init_resource::<OceanSimulationStatus>()
            .init_resource::<plan::OceanStepState>()
            .init_resource::<plan::OceanStepPlan>()
            .init_gpu_resource::<pipelines::OceanPipelines>()
            .init_resource::<SpecializedComputePipelines<pipelines::OceanPipelines>>()
            .add_systems(
                Render,
                (
                    pipelines::queue_ocean_pipelines.in_set(RenderSystems::Queue),
                    buffers::prepare_ocean_buffers.in_set(RenderSystems::PrepareResources),
                    (
                        bind_groups::prepare_ocean_bind_groups,
                        plan::prepare_ocean_step,
                    )
                        .chain()
                        .in_set(RenderSystems::PrepareBindGroups),
                ),
            )
            .add_systems(
                RenderGraph,
                passes::ocean_simulation
                    // Inside the Render set, so diagnostic spans land in the frame's recording.
                    .in_set(RenderGraphSystems::Render)
                    .before(camera_driver),
            );
        Some(limits)
    }
}

/// What the render device offers the simulation.
fn device_capabilities(
    render_world: &World,
    precision: OceanTexturePrecision,
) -> OceanDeviceCapabilities {
    let adapter = render_world.resource::<RenderAdapter>();
    let limits = render_world.resource::<RenderDevice>().limits();
    OceanDeviceCapabilities {
        compute_shaders: adapter
            .get_downlevel_capabilities()
            .flags
            .contains(DownlevelFlags::COMPUTE_SHADERS),
        storage_format: adapter
            .get_texture_format_features(precision.format())
            .allowed_usages
            .contains(TextureUsages::STORAGE_BINDING),
        storage_textures_per_stage: limits.max_storage_textures_per_shader_stage,
        storage_buffers_per_stage: limits.max_storage_buffers_per_shader_stage,
        workgroup_storage_bytes: limits.max_compute_workgroup_storage_size,
        invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
        storage_binding_bytes: limits.max_storage_buffer_binding_size,
        buffer_bytes: limits.max_buffer_size,
        software: adapter.get_info().device_type == wgpu::DeviceType::Cpu,
    }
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
