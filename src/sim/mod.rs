//! The GPU wave simulation (Tessendorf 2004; the model and its corrections: `docs/physics.md`).
//!
//! Takes the [`OceanSea`](crate::sea::OceanSea) (the validated settings and everything derived
//! from them) and the simulated time of [`OceanClock`] and produces, every frame, the textures
//! of [`OceanImages`]: per cascade (one array layer each) the choppy displacement, the slopes
//! and displacement derivatives, the Jacobian and the foam coverage, with mips.
//!
//! Passes ([`OceanPass`], `pass.rs`), each recorded by the pass system in the `RenderGraph`
//! schedule before `camera_driver` (`node.rs`), one WGSL file each:
//! 1. `initial_spectrum.wgsl`: h₀(k⃗) of every bin, only when a setting it depends on changes;
//! 2. `fft.wgsl`, `fft_rows`: the evolved spectrum with exact phases, packed into four complex
//!    fields and transformed along x, one workgroup per row (evolution fused into the load);
//! 3. `fft.wgsl`, `fft_columns`: the transform along z, one workgroup per column, writing the
//!    displacement and derivatives textures' level 0 (`assemble.wgsl` does that for the radix-2
//!    baseline);
//! 4. `mips.wgsl`: the mip chains of both textures of every updated cascade, in one dispatch
//!    where the device binds every level (a single-pass downsampler, `mips.rs`);
//! 5. `foam.wgsl`: the Jacobian of the summed cascades on the foam grid over the first tile,
//!    the foam update ([`crate::foam`] is its CPU mirror), and the foam's mips (`mips.wgsl`).
//!
//! A step of the Stockham FFT with foam is five dispatches, each depending on the one before
//! ([`OceanStepShape::dispatches`]); its bytes against their floor are [`OceanStepShape::bytes`]
//! (`cost.rs`).
//!
//! Shared WGSL lives in import libraries: `types.wgsl` (structs, constants), `bindings.wgsl`
//! (every resource at its index of the binding map, `bindings.rs`), `spectrum.wgsl`,
//! `evolve.wgsl`, and `sampling.wgsl` (`bevy_ocean::sampling`: texture coordinates and filtering
//! by hand of the output textures, shared with the material's `surface.wgsl`).
//!
//! The main world: the clock (`clock.rs`) and the textures (`images.rs`), in
//! [`crate::OceanSystems::Simulate`]. The render world, in the order of [`OceanRenderSystems`]:
//! extraction (`extract.rs`: the sea when its revision changes, the clock and the demand every
//! frame); pipelines specialised by N (`pipelines.rs`); buffers created and filled when the sea
//! changes (`buffers.rs`); bind groups rebuilt when a buffer or texture is replaced
//! (`bind_groups.rs`, which also publishes [`OceanGpuOutputs`]); the step plan (`plan.rs`: what
//! runs this frame, the only writer of the step state, unit-tested); the pass system
//! (`node.rs`), which only records. Public resources are in `resources.rs`. The CPU reference of
//! every pass is [`crate::reference`].
//!
//! Files import each other one way: `mod.rs` (the plugin) uses every stage; `plan.rs` uses
//! `buffers.rs`, `bind_groups.rs`, `pipelines.rs`; `node.rs` uses those and `plan.rs`; no stage
//! uses `mod.rs` or a later stage.

mod bind_groups;
mod bindings;
mod buffers;
mod clock;
mod cost;
mod extract;
mod gpu_types;
mod images;
mod mips;
mod node;
mod pass;
mod pipelines;
mod plan;
mod resources;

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

pub use bind_groups::OceanGpuOutputs;
pub use clock::{OceanClock, OceanClockSource, advance_ocean_clock};
pub use cost::OceanStepBytes;
pub use images::{OceanImages, OceanTexturePrecision};
pub use mips::{MAX_MIP_LEVELS, MIP_BLOCK, OceanMipGroup, mip_groups, mip_levels_per_dispatch};
pub use pass::{OceanPass, OceanStepShape, STEP_SPAN, STEP_SPAN_PATH};
pub use resources::{
    ALL_CASCADES, OceanDemand, OceanFrameStats, OceanPassTiming, OceanSimulationStatus,
    OceanStepRepeat, OceanUpdatePolicy,
};

use crate::{
    OceanSystems,
    device::{OceanDeviceCapabilities, OceanDeviceLimits},
    fft::MAX_FFT_SIZE,
    sea::derive_ocean_sea,
};

/// System sets of the simulation in the render world, in this order (the main world's are
/// [`crate::OceanSystems`]). Order a render-world system against them, e.g. a pass that reads
/// [`OceanGpuOutputs`] `.after(OceanRenderSystems::Simulate)` in the `RenderGraph` schedule.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum OceanRenderSystems {
    /// `ExtractSchedule`: copies the sea, the clock, the textures' handles and the demand into
    /// the render world.
    Extract,
    /// `Render` schedule: specialises the pipelines (in [`RenderSystems::Queue`]), creates and
    /// fills the buffers ([`RenderSystems::PrepareResources`]), builds the bind groups and
    /// publishes [`OceanGpuOutputs`] ([`RenderSystems::PrepareBindGroups`]).
    Prepare,
    /// `Render` schedule, after [`Self::Prepare`] in [`RenderSystems::PrepareBindGroups`]: plans
    /// the step (what runs this frame), writes the frame uniform and publishes
    /// [`OceanSimulationStatus`].
    Plan,
    /// `RenderGraph` schedule, in [`RenderGraphSystems::Render`] before `camera_driver`: records
    /// the compute passes that write the textures of [`OceanImages`].
    Simulate,
}

/// Runs the wave simulation on the GPU. Added by [`crate::OceanPlugin`] (after
/// [`crate::sea::OceanSeaPlugin`], whose [`OceanSea`](crate::sea::OceanSea) it simulates).
pub struct OceanSimulationPlugin;

impl Plugin for OceanSimulationPlugin {
    fn build(&self, app: &mut App) {
        load_shader_library!(app, "types.wgsl");
        load_shader_library!(app, "bindings.wgsl");
        load_shader_library!(app, "spectrum.wgsl");
        load_shader_library!(app, "evolve.wgsl");
        load_shader_library!(app, "sampling.wgsl");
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
        render_app.add_systems(
            ExtractSchedule,
            extract::extract_ocean.in_set(OceanRenderSystems::Extract),
        );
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
            .configure_sets(
                Render,
                (
                    OceanRenderSystems::Prepare,
                    OceanRenderSystems::Plan.in_set(RenderSystems::PrepareBindGroups),
                )
                    .chain(),
            )
            .configure_sets(
                RenderGraph,
                OceanRenderSystems::Simulate
                    // Inside the Render set, so diagnostic spans land in the frame's recording.
                    .in_set(RenderGraphSystems::Render)
                    .before(camera_driver),
            )
            .add_systems(
                Render,
                (
                    (
                        pipelines::queue_ocean_pipelines.in_set(RenderSystems::Queue),
                        buffers::prepare_ocean_buffers.in_set(RenderSystems::PrepareResources),
                        bind_groups::prepare_ocean_bind_groups
                            .in_set(RenderSystems::PrepareBindGroups),
                    )
                        .in_set(OceanRenderSystems::Prepare),
                    plan::prepare_ocean_step.in_set(OceanRenderSystems::Plan),
                ),
            )
            .add_systems(
                RenderGraph,
                node::ocean_simulation.in_set(OceanRenderSystems::Simulate),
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
