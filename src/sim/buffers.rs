//! The simulation's buffers and the prepare system that creates and fills them.
//!
//! Takes the extracted sea and produces [`OceanBuffers`]: allocation happens here, only when the
//! FFT size, the cascade count, the frequency table's length or the foam grid changes; uploads
//! only when the sea changes. What it changed is published as [`OceanBuffers::revision`]
//! ([`OceanBuffersRevision`]); the step plan (`plan.rs`) follows it, so the step state has one
//! writer.

use bevy::{
    prelude::*,
    render::{
        render_resource::{
            Buffer, BufferDescriptor, BufferInitDescriptor, BufferUsages, DynamicUniformBuffer,
            UniformBuffer,
        },
        renderer::{RenderDevice, RenderQueue},
    },
};

use super::{
    extract::ExtractedOcean,
    gpu_types::{GpuOceanFrame, GpuOceanSpectrumParams, GpuRadixStage},
};
use crate::{
    fft::twiddles,
    sea::{OceanFrequencyInputs, OceanSea},
    settings::OceanFftAlgorithm,
    spectrum::phase::frequency_index_table,
};

/// What [`prepare_ocean_buffers`] changed so far, as counts that grow by one per change; the
/// step plan compares them with the ones it last followed (`OceanStepState::follow_buffers`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OceanBuffersRevision {
    /// Allocations: each a new set of buffers, zeroed (no spectrum, no foam).
    pub allocation: u64,
    /// Uploads of new spectrum parameters: the initial spectrum must be computed again.
    pub spectrum: u64,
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
    /// Texels per side of the foam grid.
    pub foam_size: u32,
    /// The sea revision whose inputs the buffers hold (`None`: not filled yet).
    pub sea_revision: Option<u64>,
    /// What the buffers system changed, up to this frame.
    pub revision: OceanBuffersRevision,
    /// Spectrum parameters (rewritten when they change).
    pub spectrum_params: UniformBuffer<GpuOceanSpectrumParams>,
    /// Per-step values (written by the step plan, `plan.rs`, on every step).
    pub frame: UniformBuffer<GpuOceanFrame>,
    /// h₀(k⃗) and conj(h₀(−k⃗)), `vec4<f32>` per bin per cascade.
    pub h0: Buffer,
    /// Frequency index per squared radius per cascade, u32.
    pub frequency_index: Buffer,
    /// Twiddles e^{+2πi m/N}, `vec2<f32>`, m < N.
    pub twiddles: Buffer,
    /// Packed complex fields, `vec2<f32>` per texel per field per cascade (the Stockham
    /// kernel's texel-interleaved layout, or the baseline's field-major one).
    pub fields: Buffer,
    /// Foam coverage, f32 per foam texel.
    pub foam_state: Buffer,
    /// The mips pass's continuation: a counter per slot (zero between dispatches: the last
    /// workgroup resets it), then each block's top texel, u32 ([`super::mips::MIP_TAIL_WORDS`]).
    pub mip_tail: Buffer,
    /// Buffers of the baseline radix-2 FFT, only while it is selected.
    pub radix2: Option<Radix2Buffers>,
    last_params: Option<GpuOceanSpectrumParams>,
    last_frequency_inputs: Option<OceanFrequencyInputs>,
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

fn storage(device: &RenderDevice, label: &'static str, size: u64) -> Buffer {
    device.create_buffer(&BufferDescriptor {
        label: Some(label),
        size: size.max(16),
        usage: BufferUsages::STORAGE | BufferUsages::COPY_DST | BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

impl OceanBuffers {
    fn new(
        device: &RenderDevice,
        queue: &RenderQueue,
        n: u32,
        cascades: u32,
        frequency_table_len: u32,
        foam_size: u32,
    ) -> Self {
        let texels = u64::from(n) * u64::from(n) * u64::from(cascades);
        let foam_texels = u64::from(foam_size) * u64::from(foam_size);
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
        let mut frame = UniformBuffer::<GpuOceanFrame>::default();
        frame.set_label(Some("ocean_frame"));
        // Written once here so its binding exists before the first step writes it.
        frame.write_buffer(device, queue);
        Self {
            fft_size: n,
            cascades,
            frequency_table_len,
            foam_size,
            sea_revision: None,
            revision: OceanBuffersRevision::default(),
            spectrum_params: UniformBuffer::default(),
            frame,
            h0: storage(device, "ocean_h0", texels * 16),
            frequency_index: storage(
                device,
                "ocean_frequency_index",
                u64::from(frequency_table_len) * u64::from(cascades) * 4,
            ),
            twiddles,
            fields: storage(device, "ocean_fields", texels * 4 * 8),
            // Zeroed by wgpu: a new ocean starts without foam.
            foam_state: storage(device, "ocean_foam_state", foam_texels * 4),
            // Zeroed by wgpu: every counter starts at zero.
            mip_tail: storage(
                device,
                "ocean_mip_tail",
                u64::from(super::mips::MIP_TAIL_WORDS) * 4,
            ),
            radix2: None,
            last_params: None,
            last_frequency_inputs: None,
        }
    }

    /// Whether these buffers were allocated for `sea`'s sizes.
    fn fits(&self, sea: &OceanSea, frequency_table_len: u32) -> bool {
        self.fft_size == sea.fft_size()
            && self.cascades == sea.cascade_count()
            && self.frequency_table_len == frequency_table_len
            && self.foam_size == sea.foam_size
    }

    /// Uploads what changed of the spectrum parameters and the frequency table, and creates or
    /// drops the baseline FFT's buffers; returns whether new spectrum parameters were uploaded.
    fn fill(&mut self, sea: &OceanSea, device: &RenderDevice, queue: &RenderQueue) -> bool {
        let params = GpuOceanSpectrumParams::from_sea(sea);
        let new_spectrum = self.last_params != Some(params);
        if new_spectrum {
            self.spectrum_params.set(params);
            self.spectrum_params.write_buffer(device, queue);
            self.last_params = Some(params);
        }

        let inputs = sea.frequency_inputs();
        if self.last_frequency_inputs.as_ref() != Some(&inputs) {
            let len = params.frequency_table_len as usize;
            let mut table = Vec::with_capacity(len * inputs.bands.len());
            for band in &inputs.bands {
                let mut cascade_table = frequency_index_table(
                    &inputs.dispersion,
                    band,
                    inputs.fft_size,
                    inputs.loop_period,
                );
                cascade_table.resize(len, 0);
                table.extend(cascade_table);
            }
            let bytes: Vec<u8> = table.iter().flat_map(|v| v.to_le_bytes()).collect();
            queue.write_buffer(&self.frequency_index, 0, &bytes);
            self.last_frequency_inputs = Some(inputs);
        }

        let use_radix2 = sea.settings.fft_algorithm == OceanFftAlgorithm::Radix2Baseline;
        if use_radix2 && self.radix2.is_none() {
            self.radix2 = Some(Radix2Buffers::new(
                device,
                queue,
                self.fft_size,
                self.fields.size(),
            ));
        } else if !use_radix2 {
            self.radix2 = None;
        }
        self.sea_revision = Some(sea.revision);
        new_spectrum
    }
}

/// Creates the buffers (when the FFT size, cascade count or table size changes) and uploads
/// the spectrum parameters and the frequency table when they change: on a sea change only. A
/// frame without one allocates and uploads nothing here (the step's frame values are written by
/// the step plan, `prepare_ocean_step`). Every allocation and every new spectrum counts in
/// [`OceanBuffers::revision`] (counted in the local `revision`, which outlives the buffers).
pub fn prepare_ocean_buffers(
    mut commands: Commands,
    ocean: Option<Res<ExtractedOcean>>,
    buffers: Option<ResMut<OceanBuffers>>,
    mut revision: Local<OceanBuffersRevision>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let Some(ocean) = ocean else {
        return;
    };
    let sea = &ocean.sea;
    if buffers
        .as_ref()
        .is_some_and(|b| b.sea_revision == Some(sea.revision))
    {
        return;
    }
    let table_len = GpuOceanSpectrumParams::frequency_table_len(sea);
    match buffers {
        Some(mut buffers) if buffers.fits(sea, table_len) => {
            if buffers.fill(sea, &device, &queue) {
                revision.spectrum += 1;
            }
            buffers.revision = *revision;
        }
        _ => {
            let mut fresh = OceanBuffers::new(
                &device,
                &queue,
                sea.fft_size(),
                sea.cascade_count(),
                table_len,
                sea.foam_size,
            );
            // New buffers: no foam in them yet, and a spectrum to compute.
            revision.allocation += 1;
            if fresh.fill(sea, &device, &queue) {
                revision.spectrum += 1;
            }
            fresh.revision = *revision;
            commands.insert_resource(fresh);
        }
    }
}
