//! The GPU wave simulation (design §1.2.4–1.2.5; Tessendorf 2004).
//!
//! Takes [`OceanSettings`] and the simulated time of [`OceanClock`] and produces, every frame,
//! the textures of [`OceanImages`]: per cascade (one array layer each) the choppy displacement,
//! the slopes and displacement derivatives, the Jacobian and the foam coverage, with mips.
//!
//! Passes, each a system in the `RenderGraph` schedule before `camera_driver` (`passes.rs`),
//! one WGSL file each:
//! 1. `initial_spectrum.wgsl`: h₀(k⃗) of every bin, only when a setting it depends on changes;
//! 2. `fft.wgsl`, `fft_rows`: the evolved spectrum with exact phases, packed into four complex
//!    fields and transformed along x, one workgroup per row (evolution fused into the load);
//! 3. `fft.wgsl`, `fft_columns`: the transform along z, one workgroup per column;
//! 4. `assemble.wgsl`: the output textures, the Jacobian and the foam update;
//! 5. `mips.wgsl`: three mip levels of one texture per dispatch.
//!
//! Buffers, pipelines and bind groups are created by prepare systems (`resources.rs`); the pass
//! system only records commands. The CPU reference of every pass is [`crate::reference`].

mod passes;
mod resources;

use bevy::{
    asset::{RenderAssetUsages, embedded_asset},
    camera::visibility::{VisibilitySystems, VisibleEntities},
    core_pipeline::schedule::camera_driver,
    image::{ImageAddressMode, ImageFilterMode, ImageSampler, ImageSamplerDescriptor},
    prelude::*,
    render::{
        Extract, ExtractSchedule, GpuResourceAppExt, Render, RenderApp, RenderSystems,
        render_resource::{
            DownlevelFlags, Extent3d, SpecializedComputePipelines, TextureDimension, TextureFormat,
            TextureUsages, TextureViewDescriptor, TextureViewDimension, WgpuFeatures,
        },
        renderer::{RenderAdapter, RenderDevice, RenderGraph, RenderGraphSystems},
    },
    shader::load_shader_library,
};

use std::any::TypeId;

pub use passes::ocean_simulation;
pub use resources::{
    GpuMipGroup, GpuOceanCascade, GpuOceanFrame, GpuOceanSpectrumParams, MIP_LEVELS_PER_DISPATCH,
    OceanBindGroups, OceanBuffers, OceanMipGroup, OceanPipelineIds,
};

use crate::{
    fft::{FFT_SIZES, MAX_FFT_SIZE, workgroup_size, workgroup_storage_bytes},
    settings::{MAX_CASCADES, OceanSettings},
    surface::OceanSurface,
};

/// Precision of the simulation's output textures.
///
/// Chosen when the plugin starts: [`Full`](Self::Full) where the device can filter 32-bit float
/// textures (`FLOAT32_FILTERABLE`: desktop GPUs, lavapipe), else [`Half`](Self::Half). Insert
/// the resource before adding the plugin to choose yourself (e.g. `Half` to halve the
/// simulation's memory traffic on a low-end GPU).
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Hash, Reflect)]
#[reflect(Resource)]
pub enum OceanTexturePrecision {
    /// `Rgba32Float`: the fields as the f32 FFT computed them (relative error ~10⁻⁶).
    Full,
    /// `Rgba16Float`: filterable everywhere; relative error ~4·10⁻⁴ (11-bit mantissa).
    Half,
}

impl OceanTexturePrecision {
    /// The texture format of this precision.
    pub fn format(self) -> TextureFormat {
        match self {
            OceanTexturePrecision::Full => TextureFormat::Rgba32Float,
            OceanTexturePrecision::Half => TextureFormat::Rgba16Float,
        }
    }
}

/// The textures the simulation writes every frame, each a 2D array with one layer per cascade,
/// `fft_size`² texels per layer, a full mip chain, in the format of [`OceanTexturePrecision`];
/// a texel (x, z)
/// of cascade i covers world position `(x, z) · L_i / N` (repeating). Materials sample them at
/// `world_xz / L_i` with a linear, repeating sampler.
///
/// | texture | r | g | b | a |
/// | --- | --- | --- | --- | --- |
/// | `displacement` | λ D_x (m) | h (m) | λ D_z (m) | λ ∂D_x/∂z |
/// | `derivatives` | ∂h/∂x | ∂h/∂z | λ ∂D_x/∂x | λ ∂D_z/∂z |
/// | `foam` | foam coverage, 0..1 | Jacobian J | 0 | 0 |
///
/// The surface point above texel x⃗ is `x⃗ + (λD_x, h, λD_z)`; its tangents are
/// `(1 + λ∂D_x/∂x, ∂h/∂x, λ∂D_x/∂z)` and `(λ∂D_x/∂z, ∂h/∂z, 1 + λ∂D_z/∂z)`.
/// Replaced (new handles) when the FFT size or the cascade count changes; the format is fixed
/// when the plugin starts.
#[derive(Resource, Clone, Debug, Reflect)]
#[reflect(Resource)]
pub struct OceanImages {
    /// Choppy displacement and height.
    pub displacement: Handle<Image>,
    /// Slopes and displacement derivatives.
    pub derivatives: Handle<Image>,
    /// Foam coverage and Jacobian.
    pub foam: Handle<Image>,
    /// Texels per side (the FFT size N).
    pub fft_size: u32,
    /// Array layers (cascades).
    pub cascades: u32,
    /// Their format.
    pub format: TextureFormat,
}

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

/// System sets of the simulation in the main world's `PostUpdate`.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum OceanSystems {
    /// Validates settings, advances the clock, replaces the textures when their size changes.
    Simulate,
}

/// The render world's copy of what the simulation needs this frame.
#[derive(Resource, Clone, Debug)]
pub struct ExtractedOcean {
    /// Validated settings.
    pub settings: OceanSettings,
    /// The clock.
    pub clock: OceanClock,
    /// The output textures.
    pub images: OceanImages,
    /// Incremented whenever settings or images change; prepare systems redo their work only
    /// then.
    pub revision: u64,
    /// Run the simulation this frame ([`OceanDemand`]).
    pub simulate: bool,
    /// Bit c set: cascade c is resolved by some camera ([`OceanDemand::cascades`]).
    pub needed_cascades: u32,
}

/// When the GPU simulation runs.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq, Reflect)]
#[reflect(Resource, Default)]
pub enum OceanUpdatePolicy {
    /// While some [`OceanSurface`] is visible to an active camera, or when the app has no
    /// `OceanSurface` at all (it reads [`OceanImages`] itself, as the bake example does). The
    /// default: an ocean nobody sees costs no GPU time, and when it is seen again it shows the
    /// exact sea of that time (the waves are a function of time; foam advances by the whole
    /// time elapsed).
    #[default]
    WhenVisible,
    /// Every frame, seen or not.
    Always,
}

/// Whether the simulation runs this frame, decided in `PostUpdate` after Bevy's visibility
/// checks from [`OceanUpdatePolicy`].
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Resource)]
pub struct OceanDemand {
    /// Run the GPU passes this frame.
    pub simulate: bool,
    /// Bit c set: some camera resolves waves of cascade c (see
    /// [`OceanSettings::skip_unresolved_cascades`]); only bits of existing cascades are set, the
    /// first cascade's always.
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

/// A cascade is skipped when its longest wave spans fewer than this many pixels at the nearest
/// water a camera sees: the screen's Nyquist limit, below which a wave is only its mip average.
pub const UNRESOLVED_PIXELS: f64 = 2.0;

/// What the simulation's pass system recorded in the last frame (render world), for tests and
/// GUIs.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OceanFrameStats {
    /// Compute passes recorded.
    pub passes: u32,
    /// Dispatches recorded.
    pub dispatches: u32,
    /// Cascades updated.
    pub cascades: u32,
    /// Packed complex fields transformed per updated cascade (1 to 4).
    pub fields: u32,
    /// Output textures written (with their mips): displacement, derivatives, and foam while
    /// foam is on.
    pub textures: u32,
}

/// How finely the simulation's GPU time is measured, with Bevy's `RenderDiagnosticsPlugin`. A
/// render-world resource: insert it into the render app (`app.sub_app_mut(RenderApp)`).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OceanPassTiming {
    /// A span per pass (`render/ocean/<pass>`), and the whole step (`render/ocean`). The
    /// default (the panel shows every pass). A pass span also opens a pipeline-statistics query
    /// where the GPU has them, which costs GPU time of its own.
    #[default]
    PerPass,
    /// Only the whole step, `render/ocean`: timestamps on the command encoder around the
    /// passes, nothing inside them.
    Step,
}

/// Decides [`OceanDemand`] from the policy and what the active cameras see. Cameras only: a
/// light's shadow view also marks the surface visible, and shadows of an unseen sea need no
/// simulation. A cascade is needed when, for some camera that sees a surface, its longest wave
/// spans at least [`UNRESOLVED_PIXELS`] pixels at the nearest water that camera can see (its
/// height above the surface less the significant wave height, at least 0.5 m).
#[allow(
    clippy::type_complexity,
    reason = "one query of what decides the pixel footprint"
)]
pub fn decide_ocean_demand(
    policy: Option<Res<OceanUpdatePolicy>>,
    settings: Res<OceanSettings>,
    surfaces: Query<(Entity, &GlobalTransform), With<OceanSurface>>,
    cameras: Query<(
        &Camera,
        &VisibleEntities,
        &GlobalTransform,
        Option<&Projection>,
    )>,
    mut sea: Local<Option<(f64, Vec<f64>)>>,
    mut demand: ResMut<OceanDemand>,
) {
    let policy = policy.as_deref().copied().unwrap_or_default();
    let mut simulate = policy == OceanUpdatePolicy::Always || surfaces.is_empty();
    // The smallest pixel footprint at the nearest visible water over all cameras, m.
    let mut footprint = f64::INFINITY;
    // What the decision needs of the sea, recomputed only when the settings change: H_s of the
    // continuous spectrum and the longest wavelength of every cascade.
    if settings.is_changed() || sea.is_none() {
        let params = settings.spectrum_params();
        let wave_height = crate::spectrum::significant_wave_height(crate::spectrum::band_variance(
            &params, 1e-4, 1e4,
        ));
        let longest = settings
            .cascade_bands()
            .iter()
            .map(|band| std::f64::consts::TAU / band.k_min.max(1e-9))
            .collect();
        *sea = Some((wave_height, longest));
    }
    let Some((crest, longest_waves)) = sea.as_ref() else {
        return;
    };
    let crest = *crest;
    for (camera, visible, transform, projection) in &cameras {
        if !camera.is_active {
            continue;
        }
        let Some(surface_y) = visible
            .get(TypeId::of::<Mesh3d>())
            .iter()
            .find_map(|e| surfaces.get(*e).ok())
            .map(|(_, t)| t.translation().y)
        else {
            continue;
        };
        simulate = true;
        let pixels = camera
            .physical_viewport_size()
            .map_or(1080.0, |size| f64::from(size.y.max(1)));
        let nearest = (f64::from((transform.translation().y - surface_y).abs()) - crest).max(0.5);
        footprint = footprint.min(match projection {
            Some(Projection::Perspective(p)) => {
                nearest * 2.0 * (f64::from(p.fov) * 0.5).tan() / pixels
            }
            Some(Projection::Orthographic(o)) => f64::from(o.area.height()) / pixels,
            // A custom projection: assume every cascade is resolved.
            _ => 0.0,
        });
    }
    let mut cascades = (1u32 << settings.cascades.len().min(MAX_CASCADES)) - 1;
    if settings.skip_unresolved_cascades && footprint.is_finite() && footprint > 0.0 {
        for (c, &longest) in longest_waves.iter().enumerate().skip(1) {
            if longest < UNRESOLVED_PIXELS * footprint {
                cascades &= !(1 << c);
            }
        }
    }
    let decided = OceanDemand { simulate, cascades };
    if *demand != decided {
        *demand = decided;
    }
}

/// Runs the wave simulation on the GPU. Added by [`crate::OceanPlugin`].
pub struct OceanSimulationPlugin;

impl Plugin for OceanSimulationPlugin {
    fn build(&self, app: &mut App) {
        load_shader_library!(app, "types.wgsl");
        load_shader_library!(app, "spectrum.wgsl");
        load_shader_library!(app, "evolve.wgsl");
        embedded_asset!(app, "initial_spectrum.wgsl");
        embedded_asset!(app, "fft.wgsl");
        embedded_asset!(app, "fft_radix2.wgsl");
        embedded_asset!(app, "assemble.wgsl");
        embedded_asset!(app, "mips.wgsl");

        app.init_resource::<OceanSettings>()
            .init_resource::<OceanClock>()
            .init_resource::<OceanDemand>()
            .register_type::<OceanUpdatePolicy>()
            .register_type::<OceanDemand>()
            .register_type::<OceanSettings>()
            .register_type::<OceanClock>()
            .register_type::<OceanImages>()
            .register_type::<OceanTexturePrecision>()
            .register_type::<OceanDeviceLimits>()
            .add_systems(
                PostUpdate,
                (
                    validate_ocean_settings,
                    advance_ocean_clock,
                    update_ocean_images,
                )
                    .chain()
                    .in_set(OceanSystems::Simulate),
            )
            .add_systems(
                PostUpdate,
                decide_ocean_demand.after(VisibilitySystems::CheckVisibility),
            );

        let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
            return;
        };
        render_app.add_systems(ExtractSchedule, extract_ocean);
    }

    fn finish(&self, app: &mut App) {
        let precision = match app.world().get_resource::<OceanTexturePrecision>() {
            Some(chosen) => *chosen,
            None => {
                let filterable = app
                    .world()
                    .get_resource::<RenderDevice>()
                    .is_some_and(|d| d.features().contains(WgpuFeatures::FLOAT32_FILTERABLE));
                if !filterable {
                    info!(
                        "bevy_ocean: no FLOAT32_FILTERABLE; simulation textures in half precision"
                    );
                }
                if filterable {
                    OceanTexturePrecision::Full
                } else {
                    OceanTexturePrecision::Half
                }
            }
        };
        app.insert_resource(precision);
        if let Some(limits) = Self::start_render_world(app, precision) {
            app.insert_resource(limits);
        }
        // The textures exist from the first frame on, for materials built at startup (blank
        // when the simulation cannot run on this device).
        app.world_mut()
            .run_system_cached(validate_ocean_settings)
            .ok();
        app.world_mut().run_system_cached(update_ocean_images).ok();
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
        let max_fft_size = match check_device_support(render_app.world(), precision) {
            Ok(max_fft_size) => max_fft_size,
            Err(reason) => {
                warn!("bevy_ocean: the wave simulation is disabled: {reason}");
                return None;
            }
        };
        if max_fft_size < MAX_FFT_SIZE {
            info!("bevy_ocean: this device simulates FFT sizes up to {max_fft_size}");
        }
        let software = render_app
            .world()
            .resource::<RenderAdapter>()
            .get_info()
            .device_type
            == wgpu::DeviceType::Cpu;
        let limits = OceanDeviceLimits {
            max_fft_size,
            anisotropy: if software { 1 } else { ANISOTROPY },
        };
        if software {
            info!(
                "bevy_ocean: software adapter; simulation textures without anisotropic filtering"
            );
        }
        render_app
            .insert_resource(limits)
            .insert_resource(precision)
            .init_resource::<OceanFrameStats>()
            .init_gpu_resource::<resources::OceanPipelines>()
            .init_resource::<SpecializedComputePipelines<resources::OceanPipelines>>()
            .add_systems(
                Render,
                (
                    resources::queue_ocean_pipelines.in_set(RenderSystems::Queue),
                    resources::prepare_ocean_buffers.in_set(RenderSystems::PrepareResources),
                    resources::prepare_ocean_bind_groups.in_set(RenderSystems::PrepareBindGroups),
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

/// What the simulation needs of the device: compute shaders, storage textures of its format, 3
/// storage textures and 5 storage buffers per stage; returns the largest FFT size whose kernel
/// fits the workgroup memory and invocations and whose field buffer (4 cascades) fits one
/// storage binding. WebGPU's default limits (16 KiB, 256 invocations, 128 MiB) allow 1024.
fn check_device_support(
    render_world: &World,
    precision: OceanTexturePrecision,
) -> Result<u32, String> {
    let adapter = render_world.resource::<RenderAdapter>();
    if !adapter
        .get_downlevel_capabilities()
        .flags
        .contains(DownlevelFlags::COMPUTE_SHADERS)
    {
        return Err("the GPU has no compute shaders".into());
    }
    let format = precision.format();
    if !adapter
        .get_texture_format_features(format)
        .allowed_usages
        .contains(TextureUsages::STORAGE_BINDING)
    {
        return Err(format!("{format:?} cannot be a storage texture"));
    }
    let limits = render_world.resource::<RenderDevice>().limits();
    if limits.max_storage_textures_per_shader_stage < 3
        || limits.max_storage_buffers_per_shader_stage < 5
    {
        return Err(format!(
            "device limits too low: storage textures per stage {} (needs 3), storage buffers \
             per stage {} (needs 5)",
            limits.max_storage_textures_per_shader_stage,
            limits.max_storage_buffers_per_shader_stage,
        ));
    }
    let fits = |n: u32| {
        let fields_bytes = u64::from(n) * u64::from(n) * MAX_CASCADES as u64 * 4 * 8;
        workgroup_storage_bytes(n) <= limits.max_compute_workgroup_storage_size
            && workgroup_size(n) <= limits.max_compute_invocations_per_workgroup
            && fields_bytes <= limits.max_storage_buffer_binding_size
            && fields_bytes <= limits.max_buffer_size
    };
    FFT_SIZES
        .iter()
        .copied()
        .filter(|&n| fits(n))
        .max()
        .ok_or_else(|| {
            format!(
                "device limits too low for the smallest FFT: workgroup storage {} B, \
                 invocations {}",
                limits.max_compute_workgroup_storage_size,
                limits.max_compute_invocations_per_workgroup
            )
        })
}

/// The largest FFT size this device can simulate (chosen at startup from its limits); larger
/// `fft_size` settings are clamped to it with a warning.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Resource)]
pub struct OceanDeviceLimits {
    /// Largest supported FFT size N.
    pub max_fft_size: u32,
    /// Anisotropic filtering of the simulation textures' samplers: [`ANISOTROPY`], or 1 on a
    /// software adapter (llvmpipe filters anisotropically sample by sample: minutes per frame
    /// for views toward the horizon).
    pub anisotropy: u16,
}

/// Anisotropic filtering of the simulation textures on hardware adapters (the surface shader's
/// LEADR table assumes the level an 8× anisotropic filter picks).
pub const ANISOTROPY: u16 = 8;

/// Clamps impossible settings in place (one `warn!` per field) whenever they change.
pub fn validate_ocean_settings(
    mut settings: ResMut<OceanSettings>,
    limits: Option<Res<OceanDeviceLimits>>,
) {
    if !settings.is_changed() {
        return;
    }
    // Writing the clamped values back must not count as a new change.
    let settings = settings.bypass_change_detection();
    for warning in validated(settings, limits.as_deref()) {
        warn!("{warning}");
    }
}

/// `OceanSettings::validate` plus the device's FFT size limit.
fn validated(
    settings: &mut OceanSettings,
    limits: Option<&OceanDeviceLimits>,
) -> Vec<crate::settings::OceanSettingsWarning> {
    let mut warnings = settings.validate();
    if let Some(limits) = limits
        && settings.fft_size > limits.max_fft_size
    {
        warnings.push(crate::settings::OceanSettingsWarning {
            field: "fft_size".into(),
            message: format!(
                "{} exceeds this device's limit; using {}",
                settings.fft_size, limits.max_fft_size
            ),
        });
        settings.fft_size = limits.max_fft_size;
    }
    warnings
}

/// Advances the simulated time by the frame's delta times the time scale.
pub fn advance_ocean_clock(
    time: Res<Time>,
    settings: Res<OceanSettings>,
    mut clock: ResMut<OceanClock>,
) {
    let delta = time.delta_secs_f64() * f64::from(settings.time_scale);
    clock.delta = delta;
    clock.seconds += delta;
}

/// Creates the output textures, and replaces them when the FFT size or the cascade count
/// changes (allocation happens only then).
pub fn update_ocean_images(
    mut commands: Commands,
    settings: Res<OceanSettings>,
    precision: Res<OceanTexturePrecision>,
    images: Option<Res<OceanImages>>,
    limits: Option<Res<OceanDeviceLimits>>,
    mut assets: ResMut<Assets<Image>>,
) {
    let n = settings.fft_size;
    let cascades = settings.cascades.len() as u32;
    // The render world's pipelines were built for the precision chosen at startup: keep it.
    let format = match &images {
        Some(existing) => {
            if precision.is_changed() && precision.format() != existing.format {
                warn!(
                    "bevy_ocean: OceanTexturePrecision can only be chosen before the plugin \
                     starts; keeping {:?}",
                    existing.format
                );
            }
            existing.format
        }
        None => precision.format(),
    };
    if images
        .as_ref()
        .is_some_and(|i| i.fft_size == n && i.cascades == cascades)
    {
        return;
    }
    let anisotropy = limits.map_or(ANISOTROPY, |l| l.anisotropy);
    let mut image = |label| assets.add(simulation_image(n, cascades, format, anisotropy, label));
    commands.insert_resource(OceanImages {
        displacement: image("ocean_displacement"),
        derivatives: image("ocean_derivatives"),
        foam: image("ocean_foam"),
        fft_size: n,
        cascades,
        format,
    });
}

fn simulation_image(
    n: u32,
    layers: u32,
    format: TextureFormat,
    anisotropy: u16,
    label: &'static str,
) -> Image {
    let mut image = Image::new_uninit(
        Extent3d {
            width: n,
            height: n,
            depth_or_array_layers: layers,
        },
        TextureDimension::D2,
        format,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_descriptor.label = Some(label);
    image.texture_descriptor.mip_level_count = n.ilog2() + 1;
    image.texture_descriptor.usage =
        TextureUsages::TEXTURE_BINDING | TextureUsages::STORAGE_BINDING | TextureUsages::COPY_SRC;
    image.texture_view_descriptor = Some(TextureViewDescriptor {
        label: Some(label),
        dimension: Some(TextureViewDimension::D2Array),
        ..default()
    });
    image.sampler = ImageSampler::Descriptor(ImageSamplerDescriptor {
        label: Some(label.into()),
        address_mode_u: ImageAddressMode::Repeat,
        address_mode_v: ImageAddressMode::Repeat,
        mag_filter: ImageFilterMode::Linear,
        min_filter: ImageFilterMode::Linear,
        mipmap_filter: ImageFilterMode::Linear,
        anisotropy_clamp: anisotropy,
        ..default()
    });
    image
}

/// Copies the clock into the render world every frame, and settings (validated) and texture
/// handles when they change.
pub fn extract_ocean(
    mut commands: Commands,
    extracted: Option<ResMut<ExtractedOcean>>,
    settings: Extract<Res<OceanSettings>>,
    clock: Extract<Res<OceanClock>>,
    images: Extract<Option<Res<OceanImages>>>,
    limits: Extract<Option<Res<OceanDeviceLimits>>>,
    demand: Extract<Option<Res<OceanDemand>>>,
) {
    let simulate = demand.as_ref().is_none_or(|d| d.simulate);
    let needed_cascades = demand.as_ref().map_or(ALL_CASCADES, |d| d.cascades);
    let Some(images) = images.as_ref() else {
        return;
    };
    let changed = settings.is_changed()
        || images.is_changed()
        || limits.as_ref().is_some_and(|l| l.is_changed());
    let fresh = |revision| {
        // Settings changed after this frame's validation (by a later system) reach the render
        // world validated too; the warnings were or will be logged by `validate_ocean_settings`.
        let mut validated_settings = settings.clone();
        validated(&mut validated_settings, limits.as_deref());
        ExtractedOcean {
            settings: validated_settings,
            clock: **clock,
            images: (**images).clone(),
            revision,
            simulate,
            needed_cascades,
        }
    };
    match extracted {
        Some(mut extracted) if !changed => {
            extracted.clock = **clock;
            extracted.simulate = simulate;
            extracted.needed_cascades = needed_cascades;
        }
        Some(mut extracted) => {
            let revision = extracted.revision + 1;
            *extracted = fresh(revision);
        }
        None => commands.insert_resource(fresh(0)),
    }
}
