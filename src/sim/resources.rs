//! GPU resources of the simulation: uniforms, buffers, pipelines, bind groups, and the prepare
//! systems that create them. Allocation happens here and only when a size changes.

use bevy::{
    asset::load_embedded_asset,
    prelude::*,
    render::{
        render_asset::RenderAssets,
        render_resource::{
            binding_types::{
                storage_buffer_read_only_sized, storage_buffer_sized, texture_2d_array,
                texture_storage_2d_array, uniform_buffer,
            },
            *,
        },
        renderer::{RenderDevice, RenderQueue},
        texture::GpuImage,
    },
    shader::ShaderDefVal,
};

use super::{ExtractedOcean, OceanTexturePrecision};
use crate::{
    fft::{twiddles, workgroup_size},
    settings::{MAX_CASCADES, OceanFftAlgorithm, OceanSettings},
    spectrum::{
        dispersion::TANH_SATURATION,
        jonswap::JONSWAP_BETA,
        noise::SECOND_UNIFORM_SALT,
        phase::{TICKS_PER_PERIOD, frequency_index_table, frequency_table_len, time_ticks},
        spreading::MIN_BETA,
    },
};

/// Edge of the 2D workgroups of the per-texel passes (initial spectrum, assembly, mips).
pub const TEXEL_WORKGROUP_SIZE: u32 = 8;

/// One cascade as the shaders see it (`OceanCascade` in `types.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuOceanCascade {
    /// Tile side, m.
    pub tile_length: f32,
    /// Wavenumber spacing 2π/L, rad/m.
    pub delta_k: f32,
    /// Band start as a squared integer radius n² + m² (inclusive), from
    /// [`crate::spectrum::CascadeBand::r2_bounds`].
    pub r2_min: u32,
    /// Band end as a squared integer radius (exclusive).
    pub r2_max: u32,
}

/// Everything the initial spectrum depends on (`OceanSpectrumParams` in `types.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuOceanSpectrumParams {
    /// Cascades; entries past `cascade_count` are zero.
    pub cascades: [GpuOceanCascade; MAX_CASCADES],
    /// m/s².
    pub gravity: f32,
    /// m; negative for deep water.
    pub depth: f32,
    /// σ/ρ, m³/s².
    pub surface_tension_over_density: f32,
    /// JONSWAP α.
    pub alpha: f32,
    /// JONSWAP ω_p, rad/s; 0 for a calm.
    pub peak_omega: f32,
    /// JONSWAP γ.
    pub gamma: f32,
    /// Horvath's ξ.
    pub swell: f32,
    /// Spread blend.
    pub spread_blend: f32,
    /// rad.
    pub wind_direction: f32,
    /// m.
    pub short_wave_fade: f32,
    /// Seed of the wave phases.
    pub seed: u32,
    /// Number of cascades.
    pub cascade_count: u32,
    /// Entries per cascade of the frequency-index table.
    pub frequency_table_len: u32,
    /// [`crate::spectrum::dispersion::TANH_SATURATION`].
    pub tanh_saturation: f32,
    /// [`crate::spectrum::jonswap::JONSWAP_BETA`].
    pub jonswap_beta: f32,
    /// [`crate::spectrum::spreading::MIN_BETA`].
    pub min_spreading_beta: f32,
    /// 2π / [`crate::spectrum::phase::TICKS_PER_PERIOD`]: radians per phase tick.
    pub turn_to_radians: f32,
}

impl GpuOceanSpectrumParams {
    /// The shader view of validated settings.
    pub fn from_settings(settings: &OceanSettings) -> Self {
        let p = settings.spectrum_params();
        let bands = settings.cascade_bands();
        let mut cascades = [GpuOceanCascade::default(); MAX_CASCADES];
        for (gpu, band) in cascades.iter_mut().zip(&bands) {
            let (r2_min, r2_max) = band.r2_bounds();
            *gpu = GpuOceanCascade {
                tile_length: band.tile_length as f32,
                delta_k: band.delta_k() as f32,
                r2_min,
                r2_max,
            };
        }
        let frequency_table_len = bands
            .iter()
            .map(|band| frequency_table_len(band, settings.fft_size))
            .max()
            .unwrap_or(1);
        Self {
            cascades,
            gravity: p.dispersion.gravity as f32,
            depth: if p.dispersion.depth.is_finite() {
                p.dispersion.depth as f32
            } else {
                -1.0
            },
            surface_tension_over_density: p.dispersion.surface_tension_over_density as f32,
            alpha: p.jonswap.alpha as f32,
            peak_omega: if p.jonswap.peak_omega.is_finite() {
                p.jonswap.peak_omega as f32
            } else {
                0.0
            },
            gamma: p.jonswap.gamma as f32,
            swell: p.spreading.swell as f32,
            spread_blend: p.spreading.spread_blend as f32,
            wind_direction: p.wind_direction as f32,
            short_wave_fade: p.short_wave_fade as f32,
            seed: settings.seed,
            cascade_count: bands.len() as u32,
            frequency_table_len,
            tanh_saturation: TANH_SATURATION as f32,
            jonswap_beta: JONSWAP_BETA as f32,
            min_spreading_beta: MIN_BETA as f32,
            turn_to_radians: (std::f64::consts::TAU / TICKS_PER_PERIOD) as f32,
        }
    }
}

/// Per-step values (`OceanFrame` in `types.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuOceanFrame {
    /// ⌊frac(t/T)·2³²⌋.
    pub ticks: u32,
    /// λ.
    pub choppiness: f32,
    /// Jacobian below which foam grows.
    pub foam_threshold: f32,
    /// 1 when foam is simulated.
    pub foam_enabled: u32,
    /// Packed complex fields the FFT computes, 1 to 4 ([`OceanSettings::packed_field_count`]).
    pub field_count: u32,
    /// Cascades updated this step (the first entries of `cascade_list`); the dispatches cover
    /// only these.
    pub update_count: u32,
    /// 1 when the foam texture and its mips are written this step: while foam is on, and once
    /// more after it is turned off, to clear it.
    pub write_foam: u32,
    /// The cascades updated this step, ascending.
    pub cascade_list: UVec4,
    /// Per cascade: growth rate × its Δt since its last update.
    pub foam_growth: Vec4,
    /// Per cascade: e^{−ζΔt} for its Δt since its last update.
    pub foam_decay: Vec4,
}

impl GpuOceanFrame {
    /// The frame values of validated settings at simulated time `seconds`, updating the
    /// cascades of `steps`, each `(cascade, Δt since its last update)`, in ascending order.
    pub fn new(
        settings: &OceanSettings,
        seconds: f64,
        steps: &[(u32, f64)],
        write_foam: bool,
    ) -> Self {
        let foam = &settings.foam;
        let mut frame = Self {
            ticks: time_ticks(seconds, f64::from(settings.loop_period)),
            choppiness: settings.choppiness,
            foam_threshold: foam.threshold,
            foam_enabled: u32::from(foam.enabled),
            field_count: settings.packed_field_count(),
            update_count: steps.len().min(MAX_CASCADES) as u32,
            write_foam: u32::from(write_foam || foam.enabled),
            ..default()
        };
        for (slot, &(cascade, delta)) in steps.iter().take(MAX_CASCADES).enumerate() {
            let c = cascade as usize % MAX_CASCADES;
            let dt = delta.abs();
            frame.cascade_list[slot] = cascade;
            frame.foam_growth[c] = (f64::from(foam.growth) * dt) as f32;
            frame.foam_decay[c] = (-f64::from(foam.decay) * dt).exp() as f32;
        }
        frame
    }
}

/// The passes, for pipeline specialisation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OceanPass {
    /// `initial_spectrum.wgsl`.
    InitialSpectrum,
    /// `fft.wgsl`, `fft_rows`.
    FftRows,
    /// `fft.wgsl`, `fft_columns`.
    FftColumns,
    /// `assemble.wgsl`.
    Assemble,
    /// `mips.wgsl`.
    Mips,
    /// `fft_radix2.wgsl`, `evolve` (baseline FFT).
    Radix2Evolve,
    /// `fft_radix2.wgsl`, `butterfly` (baseline FFT).
    Radix2Butterfly,
}

/// Mip levels one mips dispatch writes.
pub const MIP_LEVELS_PER_DISPATCH: u32 = 3;

/// One dispatch of the mips pass (`MipGroup` in `mips.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuMipGroup {
    /// Levels written, 1 to [`MIP_LEVELS_PER_DISPATCH`].
    pub levels: u32,
    /// Texels per side of the first level written.
    pub size: u32,
}

/// The bind groups of one group of mip levels: one per texture (displacement, derivatives,
/// foam).
pub struct OceanMipGroup {
    /// Per texture: its level below the group as the source, the group's levels as targets.
    pub textures: [BindGroup; 3],
    /// Texels per side of the group's first level.
    pub size: u32,
}

/// One stage of the baseline radix-2 FFT (`RadixStage` in `fft_radix2.wgsl`).
#[derive(Clone, Copy, Debug, Default, PartialEq, ShaderType)]
pub struct GpuRadixStage {
    /// Stage, 0..log₂N.
    pub stage: u32,
    /// 0: along x, 1: along z.
    pub axis: u32,
}

/// Key of a specialised simulation pipeline.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct OceanPipelineKey {
    /// The pass.
    pub pass: OceanPass,
    /// FFT size N.
    pub fft_size: u32,
}

/// Bind group layouts and shaders of the simulation passes.
#[derive(Resource)]
pub struct OceanPipelines {
    /// `initial_spectrum.wgsl`.
    pub initial_spectrum_layout: BindGroupLayoutDescriptor,
    /// `fft.wgsl`.
    pub fft_layout: BindGroupLayoutDescriptor,
    /// `assemble.wgsl`.
    pub assemble_layout: BindGroupLayoutDescriptor,
    /// `mips.wgsl`.
    pub mips_layout: BindGroupLayoutDescriptor,
    /// `fft_radix2.wgsl`.
    pub radix2_layout: BindGroupLayoutDescriptor,
    radix2_shader: Handle<Shader>,
    initial_spectrum_shader: Handle<Shader>,
    fft_shader: Handle<Shader>,
    assemble_shader: Handle<Shader>,
    mips_shader: Handle<Shader>,
    precision: OceanTexturePrecision,
}

impl FromWorld for OceanPipelines {
    fn from_world(world: &mut World) -> Self {
        let precision = *world.resource::<OceanTexturePrecision>();
        let storage = |access| texture_storage_2d_array(precision.format(), access);
        Self {
            precision,
            initial_spectrum_layout: BindGroupLayoutDescriptor::new(
                "ocean_initial_spectrum_layout",
                &BindGroupLayoutEntries::sequential(
                    ShaderStages::COMPUTE,
                    (
                        uniform_buffer::<GpuOceanSpectrumParams>(false),
                        storage_buffer_sized(false, None),
                    ),
                ),
            ),
            fft_layout: BindGroupLayoutDescriptor::new(
                "ocean_fft_layout",
                &BindGroupLayoutEntries::sequential(
                    ShaderStages::COMPUTE,
                    (
                        uniform_buffer::<GpuOceanSpectrumParams>(false),
                        uniform_buffer::<GpuOceanFrame>(false),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_sized(false, None),
                    ),
                ),
            ),
            assemble_layout: BindGroupLayoutDescriptor::new(
                "ocean_assemble_layout",
                &BindGroupLayoutEntries::sequential(
                    ShaderStages::COMPUTE,
                    (
                        uniform_buffer::<GpuOceanSpectrumParams>(false),
                        uniform_buffer::<GpuOceanFrame>(false),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_sized(false, None),
                        storage(StorageTextureAccess::WriteOnly),
                        storage(StorageTextureAccess::WriteOnly),
                        storage(StorageTextureAccess::WriteOnly),
                    ),
                ),
            ),
            mips_layout: BindGroupLayoutDescriptor::new(
                "ocean_mips_layout",
                &BindGroupLayoutEntries::sequential(
                    ShaderStages::COMPUTE,
                    (
                        texture_2d_array(TextureSampleType::Float { filterable: false }),
                        storage(StorageTextureAccess::WriteOnly),
                        storage(StorageTextureAccess::WriteOnly),
                        storage(StorageTextureAccess::WriteOnly),
                        uniform_buffer::<GpuOceanFrame>(false),
                        uniform_buffer::<GpuMipGroup>(false),
                    ),
                ),
            ),
            radix2_layout: BindGroupLayoutDescriptor::new(
                "ocean_fft_radix2_layout",
                &BindGroupLayoutEntries::sequential(
                    ShaderStages::COMPUTE,
                    (
                        uniform_buffer::<GpuOceanSpectrumParams>(false),
                        uniform_buffer::<GpuOceanFrame>(false),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_read_only_sized(false, None),
                        storage_buffer_sized(false, None),
                        uniform_buffer::<GpuRadixStage>(true),
                    ),
                ),
            ),
            radix2_shader: load_embedded_asset!(world, "fft_radix2.wgsl"),
            initial_spectrum_shader: load_embedded_asset!(world, "initial_spectrum.wgsl"),
            fft_shader: load_embedded_asset!(world, "fft.wgsl"),
            assemble_shader: load_embedded_asset!(world, "assemble.wgsl"),
            mips_shader: load_embedded_asset!(world, "mips.wgsl"),
        }
    }
}

impl SpecializedComputePipeline for OceanPipelines {
    type Key = OceanPipelineKey;

    fn specialize(&self, key: Self::Key) -> ComputePipelineDescriptor {
        let n = key.fft_size;
        // Constants defined once, here, and handed to WGSL.
        let mut shader_defs = vec![
            ShaderDefVal::UInt("FFT_SIZE".into(), n),
            ShaderDefVal::UInt("LOG2_FFT_SIZE".into(), n.ilog2()),
            ShaderDefVal::UInt("FFT_WORKGROUP_SIZE".into(), workgroup_size(n)),
            ShaderDefVal::UInt("MAX_CASCADES".into(), MAX_CASCADES as u32),
            ShaderDefVal::UInt("TEXEL_WORKGROUP_SIZE".into(), TEXEL_WORKGROUP_SIZE),
            ShaderDefVal::UInt("SECOND_UNIFORM_SALT".into(), SECOND_UNIFORM_SALT),
        ];
        if self.precision == OceanTexturePrecision::Full {
            // `#ifdef` tests presence, not value: the def exists only for full precision.
            shader_defs.push("FULL_PRECISION".into());
        }
        let (label, layout, shader, entry_point) = match key.pass {
            OceanPass::InitialSpectrum => (
                "ocean_initial_spectrum",
                &self.initial_spectrum_layout,
                &self.initial_spectrum_shader,
                "main",
            ),
            OceanPass::FftRows => (
                "ocean_fft_rows",
                &self.fft_layout,
                &self.fft_shader,
                "fft_rows",
            ),
            OceanPass::FftColumns => (
                "ocean_fft_columns",
                &self.fft_layout,
                &self.fft_shader,
                "fft_columns",
            ),
            OceanPass::Assemble => (
                "ocean_assemble",
                &self.assemble_layout,
                &self.assemble_shader,
                "main",
            ),
            OceanPass::Mips => ("ocean_mips", &self.mips_layout, &self.mips_shader, "main"),
            OceanPass::Radix2Evolve => (
                "ocean_fft_radix2_evolve",
                &self.radix2_layout,
                &self.radix2_shader,
                "evolve",
            ),
            OceanPass::Radix2Butterfly => (
                "ocean_fft_radix2_butterfly",
                &self.radix2_layout,
                &self.radix2_shader,
                "butterfly",
            ),
        };
        ComputePipelineDescriptor {
            label: Some(label.into()),
            layout: vec![layout.clone()],
            shader: shader.clone(),
            shader_defs,
            entry_point: Some(entry_point.into()),
            // Every pass writes its workgroup memory before reading it.
            zero_initialize_workgroup_memory: false,
            ..default()
        }
    }
}

/// The specialised pipelines for the current FFT size.
#[derive(Resource, Clone, Copy, Debug)]
pub struct OceanPipelineIds {
    /// FFT size they were specialised for.
    pub fft_size: u32,
    /// Initial spectrum.
    pub initial_spectrum: CachedComputePipelineId,
    /// FFT along x.
    pub fft_rows: CachedComputePipelineId,
    /// FFT along z.
    pub fft_columns: CachedComputePipelineId,
    /// Assembly.
    pub assemble: CachedComputePipelineId,
    /// Mips.
    pub mips: CachedComputePipelineId,
    /// Baseline FFT: evolution.
    pub radix2_evolve: CachedComputePipelineId,
    /// Baseline FFT: one butterfly stage.
    pub radix2_butterfly: CachedComputePipelineId,
}

impl OceanPipelineIds {
    /// Whether every pipeline the chosen FFT algorithm uses has compiled.
    pub fn ready(&self, cache: &PipelineCache, algorithm: OceanFftAlgorithm) -> bool {
        let fft = match algorithm {
            OceanFftAlgorithm::Stockham => [self.fft_rows, self.fft_columns],
            OceanFftAlgorithm::Radix2Baseline => [self.radix2_evolve, self.radix2_butterfly],
        };
        [self.initial_spectrum, self.assemble, self.mips]
            .into_iter()
            .chain(fft)
            .all(|id| cache.get_compute_pipeline(id).is_some())
    }
}

/// Specialises (or looks up) the pipelines for the current FFT size.
pub fn queue_ocean_pipelines(
    mut commands: Commands,
    ocean: Option<Res<ExtractedOcean>>,
    pipelines: Res<OceanPipelines>,
    mut specialized: ResMut<SpecializedComputePipelines<OceanPipelines>>,
    cache: Res<PipelineCache>,
    ids: Option<Res<OceanPipelineIds>>,
) {
    let Some(ocean) = ocean else {
        return;
    };
    let fft_size = ocean.settings.fft_size;
    if ids.is_some_and(|ids| ids.fft_size == fft_size) {
        return;
    }
    let mut id =
        |pass| specialized.specialize(&cache, &pipelines, OceanPipelineKey { pass, fft_size });
    commands.insert_resource(OceanPipelineIds {
        fft_size,
        initial_spectrum: id(OceanPass::InitialSpectrum),
        fft_rows: id(OceanPass::FftRows),
        fft_columns: id(OceanPass::FftColumns),
        assemble: id(OceanPass::Assemble),
        mips: id(OceanPass::Mips),
        radix2_evolve: id(OceanPass::Radix2Evolve),
        radix2_butterfly: id(OceanPass::Radix2Butterfly),
    });
}

/// Buffers of the simulation, sized for one FFT size and cascade count.
#[derive(Resource)]
pub struct OceanBuffers {
    /// FFT size N.
    pub fft_size: u32,
    /// Cascades.
    pub cascades: u32,
    /// Entries per cascade of the frequency-index table.
    pub frequency_table_len: u32,
    /// Spectrum parameters (rewritten when they change).
    pub spectrum_params: UniformBuffer<GpuOceanSpectrumParams>,
    /// Per-step values (rewritten every frame).
    pub frame: UniformBuffer<GpuOceanFrame>,
    /// h₀(k⃗) and conj(h₀(−k⃗)), `vec4<f32>` per bin per cascade.
    pub h0: Buffer,
    /// Frequency index per squared radius per cascade, u32.
    pub frequency_index: Buffer,
    /// Twiddles e^{+2πi m/N}, `vec2<f32>`, m < N/2.
    pub twiddles: Buffer,
    /// Packed complex fields, `vec2<f32>` per texel per field per cascade.
    pub fields: Buffer,
    /// Foam coverage, f32 per texel per cascade.
    pub foam_state: Buffer,
    /// Buffers of the baseline radix-2 FFT, only while it is selected.
    pub radix2: Option<Radix2Buffers>,
    /// The initial spectrum must be (re)computed: set when its inputs change, cleared on the
    /// frame the passes can run.
    pub spectrum_pending: bool,
    /// Run the initial-spectrum pass this frame.
    pub run_initial_spectrum: bool,
    /// Run the simulation this frame ([`super::OceanDemand`]).
    pub simulate: bool,
    /// Per cascade, the simulated time of its last update, s (`None`: not since the spectrum
    /// changed). The next update's foam advances from it, so a paused or skipped cascade
    /// resumes with the foam of the elapsed time; the most stale cascades update first.
    pub cascade_steps: [Option<f64>; MAX_CASCADES],
    /// The values of the last step recorded (cascades, fields, foam), for the pass system.
    pub step: GpuOceanFrame,
    /// The foam texture may hold foam: turning foam off then clears it once.
    foam_written: bool,
    last_params: Option<GpuOceanSpectrumParams>,
    last_frequency_key: Option<FrequencyKey>,
    settings_revision: Option<u64>,
}

/// Buffers of the baseline radix-2 FFT.
pub struct Radix2Buffers {
    /// Ping-pong partner of `fields`.
    pub scratch: Buffer,
    /// The butterfly table (`fft::butterfly_table`), 16 bytes per entry.
    pub butterflies: Buffer,
    /// One [`GpuRadixStage`] per dispatch (rows then columns), at dynamic offsets.
    pub stages: DynamicUniformBuffer<GpuRadixStage>,
    /// The dynamic offset of each dispatch, in order.
    pub offsets: Vec<u32>,
}

impl Radix2Buffers {
    fn new(device: &RenderDevice, queue: &RenderQueue, n: u32, fields_size: u64) -> Self {
        let table: Vec<u8> = crate::fft::butterfly_table(n)
            .iter()
            .flat_map(|b| [b.twiddle[0].to_bits(), b.twiddle[1].to_bits(), b.a, b.b])
            .flat_map(u32::to_le_bytes)
            .collect();
        let butterflies = device.create_buffer_with_data(&BufferInitDescriptor {
            label: Some("ocean_fft_radix2_butterflies"),
            contents: &table,
            usage: BufferUsages::STORAGE,
        });
        let mut stages = DynamicUniformBuffer::default();
        let mut offsets = Vec::new();
        for axis in 0..2 {
            for stage in 0..n.ilog2() {
                offsets.push(stages.push(&GpuRadixStage { stage, axis }));
            }
        }
        stages.write_buffer(device, queue);
        Self {
            scratch: storage(device, "ocean_fft_radix2_scratch", fields_size),
            butterflies,
            stages,
            offsets,
        }
    }
}

/// What the frequency-index table depends on.
#[derive(Clone, Debug, PartialEq)]
struct FrequencyKey {
    gravity: f32,
    depth: crate::settings::OceanDepth,
    capillary_waves: bool,
    loop_period: f32,
    tiles: Vec<f32>,
    fft_size: u32,
    samples_per_wavelength: f32,
}

impl FrequencyKey {
    fn new(s: &OceanSettings) -> Self {
        Self {
            gravity: s.gravity,
            depth: s.depth,
            capillary_waves: s.capillary_waves,
            loop_period: s.loop_period,
            tiles: s.cascades.iter().map(|c| c.tile_length).collect(),
            fft_size: s.fft_size,
            samples_per_wavelength: s.samples_per_wavelength,
        }
    }
}

fn storage(device: &RenderDevice, label: &'static str, size: u64) -> Buffer {
    device.create_buffer(&BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage: BufferUsages::STORAGE | BufferUsages::COPY_DST | BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

impl OceanBuffers {
    fn new(device: &RenderDevice, n: u32, cascades: u32, frequency_table_len: u32) -> Self {
        let texels = u64::from(n) * u64::from(n) * u64::from(cascades);
        let twiddle_bytes: Vec<u8> = twiddles(n)
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let twiddles = device.create_buffer_with_data(&BufferInitDescriptor {
            label: Some("ocean_twiddles"),
            contents: &twiddle_bytes,
            usage: BufferUsages::STORAGE,
        });
        Self {
            fft_size: n,
            cascades,
            frequency_table_len,
            spectrum_params: UniformBuffer::default(),
            frame: UniformBuffer::default(),
            h0: storage(device, "ocean_h0", texels * 16),
            frequency_index: storage(
                device,
                "ocean_frequency_index",
                u64::from(frequency_table_len) * u64::from(cascades) * 4,
            ),
            twiddles,
            fields: storage(device, "ocean_fields", texels * 4 * 8),
            // Zeroed by wgpu: a new ocean starts without foam.
            foam_state: storage(device, "ocean_foam_state", texels * 4),
            radix2: None,
            spectrum_pending: true,
            run_initial_spectrum: false,
            simulate: true,
            cascade_steps: [None; MAX_CASCADES],
            step: GpuOceanFrame::default(),
            foam_written: false,
            last_params: None,
            last_frequency_key: None,
            settings_revision: None,
        }
    }
}

/// Creates the buffers (when the FFT size, cascade count or table size changes), uploads the
/// spectrum parameters and the frequency table when they change, and the frame values always.
/// A frame without a settings change allocates nothing.
pub fn prepare_ocean_buffers(
    mut commands: Commands,
    ocean: Option<Res<ExtractedOcean>>,
    buffers: Option<ResMut<OceanBuffers>>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let Some(ocean) = ocean else {
        return;
    };
    let settings = &ocean.settings;
    let mut fresh = None;
    let buffers = match buffers {
        // Settings unchanged since the last frame: only the frame values change.
        Some(b) if b.settings_revision == Some(ocean.revision) => b.into_inner(),
        existing => {
            let params = GpuOceanSpectrumParams::from_settings(settings);
            let n = settings.fft_size;
            let cascades = params.cascade_count;
            let buffers = match existing {
                Some(b)
                    if b.fft_size == n
                        && b.cascades == cascades
                        && b.frequency_table_len == params.frequency_table_len =>
                {
                    b.into_inner()
                }
                _ => fresh.insert(OceanBuffers::new(
                    &device,
                    n,
                    cascades,
                    params.frequency_table_len,
                )),
            };
            update_spectrum_inputs(buffers, settings, params, &device, &queue);
            buffers.settings_revision = Some(ocean.revision);
            buffers
        }
    };

    buffers.simulate = ocean.simulate;
    if ocean.simulate {
        let steps = choose_cascade_updates(buffers, &ocean);
        let clear_foam = !settings.foam.enabled && buffers.foam_written;
        let frame = GpuOceanFrame::new(settings, ocean.clock.seconds, &steps, clear_foam);
        if frame.update_count > 0 {
            buffers.foam_written = settings.foam.enabled;
        }
        for &(c, _) in &steps {
            buffers.cascade_steps[c as usize] = Some(ocean.clock.seconds);
        }
        buffers.step = frame;
        buffers.frame.set(frame);
        buffers.frame.write_buffer(&device, &queue);
    } else {
        buffers.step.update_count = 0;
    }

    // Decided once the bind groups exist (`prepare_ocean_bind_groups`).
    buffers.run_initial_spectrum = false;

    if let Some(fresh) = fresh {
        commands.insert_resource(fresh);
    }
}

/// The cascades this step updates, each with the simulated time since its last update.
///
/// Every cascade on a spectrum change and on the step that clears foam; otherwise those
/// [`ExtractedOcean::needed_cascades`] marks, at most `cascades_per_frame` of them (0: all),
/// the most stale first (round-robin). After skipped frames a cascade's step spans the time
/// since its last update, capped at five foam decay times (foam older than that is gone, e^-5)
/// so one long step does not saturate the growth term.
fn choose_cascade_updates(buffers: &OceanBuffers, ocean: &ExtractedOcean) -> Vec<(u32, f64)> {
    let settings = &ocean.settings;
    let count = (buffers.cascades as usize).min(MAX_CASCADES);
    let now = ocean.clock.seconds;
    let force_all = buffers.spectrum_pending || (!settings.foam.enabled && buffers.foam_written);
    let mut chosen: Vec<usize> = (0..count)
        .filter(|&c| force_all || c == 0 || ocean.needed_cascades & (1 << c) != 0)
        .collect();
    let quota = settings.cascades_per_frame as usize;
    if !force_all && quota > 0 && quota < chosen.len() {
        // Longest wait first; never updated counts as forever; ties by index.
        let wait = |c: usize| buffers.cascade_steps[c].map_or(f64::INFINITY, |t| (now - t).abs());
        chosen.sort_by(|&a, &b| wait(b).total_cmp(&wait(a)).then(a.cmp(&b)));
        chosen.truncate(quota);
        chosen.sort_unstable();
    }
    let cap = (5.0 / f64::from(settings.foam.decay)).max(ocean.clock.delta.abs());
    chosen
        .into_iter()
        .map(|c| {
            let elapsed = buffers.cascade_steps[c].map_or(ocean.clock.delta, |last| now - last);
            (c as u32, elapsed.clamp(-cap, cap))
        })
        .collect()
}

/// Uploads what changed of the spectrum parameters and the frequency table, and creates or
/// drops the baseline FFT's buffers: on a settings change only.
fn update_spectrum_inputs(
    buffers: &mut OceanBuffers,
    settings: &OceanSettings,
    params: GpuOceanSpectrumParams,
    device: &RenderDevice,
    queue: &RenderQueue,
) {
    if buffers.last_params != Some(params) {
        buffers.spectrum_params.set(params);
        buffers.spectrum_params.write_buffer(device, queue);
        buffers.last_params = Some(params);
        buffers.spectrum_pending = true;
        buffers.cascade_steps = [None; MAX_CASCADES];
    }

    let key = FrequencyKey::new(settings);
    if buffers.last_frequency_key.as_ref() != Some(&key) {
        let p = settings.spectrum_params();
        let len = params.frequency_table_len as usize;
        let mut table = Vec::with_capacity(len * params.cascade_count as usize);
        for band in settings.cascade_bands() {
            let mut cascade_table = frequency_index_table(
                &p.dispersion,
                &band,
                settings.fft_size,
                f64::from(settings.loop_period),
            );
            cascade_table.resize(len, 0);
            table.extend(cascade_table);
        }
        let bytes: Vec<u8> = table.iter().flat_map(|v| v.to_le_bytes()).collect();
        queue.write_buffer(&buffers.frequency_index, 0, &bytes);
        buffers.last_frequency_key = Some(key);
    }

    let use_radix2 = settings.fft_algorithm == OceanFftAlgorithm::Radix2Baseline;
    if use_radix2 && buffers.radix2.is_none() {
        buffers.radix2 = Some(Radix2Buffers::new(
            device,
            queue,
            settings.fft_size,
            buffers.fields.size(),
        ));
    } else if !use_radix2 {
        buffers.radix2 = None;
    }
}

/// Bind groups of the simulation passes.
#[derive(Resource)]
pub struct OceanBindGroups {
    /// Initial spectrum.
    pub initial_spectrum: BindGroup,
    /// Both FFT passes.
    pub fft: BindGroup,
    /// Assembly.
    pub assemble: BindGroup,
    /// The mip levels ≥ 1 in groups of [`MIP_LEVELS_PER_DISPATCH`], in order.
    pub mips: Vec<OceanMipGroup>,
    /// Baseline FFT: (source `fields`, target scratch) and (source scratch, target `fields`).
    pub radix2: Option<[BindGroup; 2]>,
    /// FFT size of the buffers and textures they bind.
    pub fft_size: u32,
    key: BindGroupKey,
}

/// What the bind groups bind: they are rebuilt only when one of these changes.
#[derive(Clone, Debug, PartialEq)]
struct BindGroupKey {
    buffers: [BufferId; 7],
    textures: [TextureId; 3],
    radix2: Option<[BufferId; 3]>,
}

/// Creates the bind groups when a buffer or texture they bind was replaced, and decides
/// whether the initial spectrum runs this frame: on the first frame after a change on which
/// every pipeline, buffer and texture is ready.
#[allow(
    clippy::too_many_arguments,
    reason = "a prepare system takes what it binds"
)]
pub fn prepare_ocean_bind_groups(
    mut commands: Commands,
    ocean: Option<Res<ExtractedOcean>>,
    buffers: Option<ResMut<OceanBuffers>>,
    existing: Option<Res<OceanBindGroups>>,
    pipelines: Res<OceanPipelines>,
    ids: Option<Res<OceanPipelineIds>>,
    cache: Res<PipelineCache>,
    gpu_images: Res<RenderAssets<GpuImage>>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let (Some(ocean), Some(buffers)) = (ocean, buffers) else {
        commands.remove_resource::<OceanBindGroups>();
        return;
    };
    let images = &ocean.images;
    let (Some(displacement), Some(derivatives), Some(foam)) = (
        gpu_images.get(&images.displacement),
        gpu_images.get(&images.derivatives),
        gpu_images.get(&images.foam),
    ) else {
        commands.remove_resource::<OceanBindGroups>();
        return;
    };
    let (Some(params_buffer), Some(frame_buffer)) =
        (buffers.spectrum_params.buffer(), buffers.frame.buffer())
    else {
        commands.remove_resource::<OceanBindGroups>();
        return;
    };
    let textures = [displacement, derivatives, foam];
    if buffers.fft_size != ocean.settings.fft_size
        || textures.iter().any(|t| {
            t.texture_descriptor.size.width != buffers.fft_size
                || t.texture_descriptor.size.depth_or_array_layers != buffers.cascades
        })
    {
        // Buffers or images of another size are still in flight: no stale bind group may
        // survive until the new ones exist.
        commands.remove_resource::<OceanBindGroups>();
        return;
    }

    let key = BindGroupKey {
        buffers: [
            params_buffer.id(),
            frame_buffer.id(),
            buffers.h0.id(),
            buffers.frequency_index.id(),
            buffers.twiddles.id(),
            buffers.fields.id(),
            buffers.foam_state.id(),
        ],
        textures: textures.map(|t| t.texture.id()),
        radix2: buffers
            .radix2
            .as_ref()
            .and_then(|r| Some([r.scratch.id(), r.butterflies.id(), r.stages.buffer()?.id()])),
    };
    if !existing.is_some_and(|groups| groups.key == key) {
        commands.insert_resource(create_bind_groups(
            &device, &queue, &cache, &pipelines, &buffers, textures, key,
        ));
    }

    let algorithm = ocean.settings.fft_algorithm;
    if buffers.simulate
        && ids.is_some_and(|ids| ids.fft_size == buffers.fft_size && ids.ready(&cache, algorithm))
    {
        let buffers = buffers.into_inner();
        buffers.run_initial_spectrum = buffers.spectrum_pending;
        buffers.spectrum_pending = false;
    }
}

fn create_bind_groups(
    device: &RenderDevice,
    queue: &RenderQueue,
    cache: &PipelineCache,
    pipelines: &OceanPipelines,
    buffers: &OceanBuffers,
    textures: [&GpuImage; 3],
    key: BindGroupKey,
) -> OceanBindGroups {
    let view = |image: &GpuImage, mip: u32| {
        image.texture.create_view(&TextureViewDescriptor {
            label: Some("ocean_mip_view"),
            dimension: Some(TextureViewDimension::D2Array),
            base_mip_level: mip,
            mip_level_count: Some(1),
            ..default()
        })
    };
    let params = || {
        buffers
            .spectrum_params
            .binding()
            .expect("written before binding")
    };
    let frame = || buffers.frame.binding().expect("written before binding");
    let initial_spectrum = device.create_bind_group(
        "ocean_initial_spectrum",
        &cache.get_bind_group_layout(&pipelines.initial_spectrum_layout),
        &BindGroupEntries::sequential((params(), buffers.h0.as_entire_binding())),
    );
    let fft = device.create_bind_group(
        "ocean_fft",
        &cache.get_bind_group_layout(&pipelines.fft_layout),
        &BindGroupEntries::sequential((
            params(),
            frame(),
            buffers.h0.as_entire_binding(),
            buffers.frequency_index.as_entire_binding(),
            buffers.twiddles.as_entire_binding(),
            buffers.fields.as_entire_binding(),
        )),
    );
    let mip0 = textures.map(|t| view(t, 0));
    let assemble = device.create_bind_group(
        "ocean_assemble",
        &cache.get_bind_group_layout(&pipelines.assemble_layout),
        &BindGroupEntries::sequential((
            params(),
            frame(),
            buffers.fields.as_entire_binding(),
            buffers.foam_state.as_entire_binding(),
            &mip0[0],
            &mip0[1],
            &mip0[2],
        )),
    );
    let levels = textures[0].texture_descriptor.mip_level_count;
    // Bound where a group at the end of the chain has fewer than three levels; never written.
    let unused = device.create_texture(&TextureDescriptor {
        label: Some("ocean_mips_unused_level"),
        size: Extent3d {
            width: 1,
            height: 1,
            depth_or_array_layers: buffers.cascades,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: TextureDimension::D2,
        format: textures[0].texture_descriptor.format,
        usage: TextureUsages::STORAGE_BINDING,
        view_formats: &[],
    });
    let unused = unused.create_view(&TextureViewDescriptor {
        label: Some("ocean_mips_unused_level"),
        dimension: Some(TextureViewDimension::D2Array),
        ..default()
    });
    let mut mips = Vec::new();
    let mut first = 1;
    while first < levels {
        let count = (levels - first).min(MIP_LEVELS_PER_DISPATCH);
        let size = (buffers.fft_size >> first).max(1);
        let mut group_uniform = UniformBuffer::from(GpuMipGroup {
            levels: count,
            size,
        });
        group_uniform.set_label(Some("ocean_mip_group"));
        group_uniform.write_buffer(device, queue);
        let group_binding = group_uniform.binding().expect("just written");
        let bind = |t: &GpuImage| {
            let target = |i: u32| (i < count).then(|| view(t, first + i));
            let (a, b, c) = (target(0), target(1), target(2));
            device.create_bind_group(
                "ocean_mips",
                &cache.get_bind_group_layout(&pipelines.mips_layout),
                &BindGroupEntries::sequential((
                    &view(t, first - 1),
                    a.as_ref().unwrap_or(&unused),
                    b.as_ref().unwrap_or(&unused),
                    c.as_ref().unwrap_or(&unused),
                    frame(),
                    group_binding.clone(),
                )),
            )
        };
        mips.push(OceanMipGroup {
            textures: textures.map(bind),
            size,
        });
        first += count;
    }
    let radix2 = buffers.radix2.as_ref().and_then(|radix2| {
        let stages = radix2.stages.binding()?;
        let group = |source: &Buffer, target: &Buffer| {
            device.create_bind_group(
                "ocean_fft_radix2",
                &cache.get_bind_group_layout(&pipelines.radix2_layout),
                &BindGroupEntries::sequential((
                    params(),
                    frame(),
                    buffers.h0.as_entire_binding(),
                    buffers.frequency_index.as_entire_binding(),
                    radix2.butterflies.as_entire_binding(),
                    source.as_entire_binding(),
                    target.as_entire_binding(),
                    stages.clone(),
                )),
            )
        };
        Some([
            group(&buffers.fields, &radix2.scratch),
            group(&radix2.scratch, &buffers.fields),
        ])
    });
    OceanBindGroups {
        initial_spectrum,
        fft,
        assemble,
        mips,
        radix2,
        fft_size: buffers.fft_size,
        key,
    }
}
