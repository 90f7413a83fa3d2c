//! The simulation's pass system: records the dispatches, allocates nothing.

use bevy::{
    prelude::*,
    render::{
        diagnostic::RecordDiagnostics,
        render_resource::{
            BindGroup, ComputePass, ComputePassDescriptor, ComputePipeline, PipelineCache,
        },
        renderer::RenderContext,
    },
};

use super::{
    OceanFrameStats, OceanPassTiming,
    resources::{OceanBindGroups, OceanBuffers, OceanPipelineIds, TEXEL_WORKGROUP_SIZE},
};

/// A compute pass that counts its dispatches (for [`OceanFrameStats`]).
struct Dispatcher<'a, 'b> {
    pass: &'a mut ComputePass<'b>,
    dispatches: u32,
}

impl Dispatcher<'_, '_> {
    fn set_pipeline(&mut self, pipeline: &ComputePipeline) {
        self.pass.set_pipeline(pipeline);
    }

    fn set_bind_group(&mut self, index: u32, group: &BindGroup, offsets: &[u32]) {
        self.pass.set_bind_group(index, group, offsets);
    }

    fn dispatch_workgroups(&mut self, x: u32, y: u32, z: u32) {
        self.pass.dispatch_workgroups(x, y, z);
        self.dispatches += 1;
    }
}

/// The FFT pipelines of the algorithm in use, resolved before anything is recorded.
enum FftPipelines<'a> {
    Stockham {
        rows: &'a ComputePipeline,
        columns: &'a ComputePipeline,
    },
    Radix2 {
        evolve: &'a ComputePipeline,
        butterfly: &'a ComputePipeline,
        offsets: &'a [u32],
        to_scratch: &'a BindGroup,
        to_fields: &'a BindGroup,
    },
}

/// Initial spectrum (when pending), FFT rows, FFT columns, assembly and mips: one compute pass
/// each, in this order (wgpu synchronises their storage dependencies). With Bevy's render
/// diagnostics the whole step is the span `ocean` (timestamps on the encoder) and, with
/// [`OceanPassTiming::PerPass`], every pass a span inside it, `ocean/<pass>`.
#[allow(
    clippy::too_many_arguments,
    reason = "a pass system takes what it records"
)]
pub fn ocean_simulation(
    mut ctx: RenderContext,
    ids: Option<Res<OceanPipelineIds>>,
    buffers: Option<Res<OceanBuffers>>,
    bind_groups: Option<Res<OceanBindGroups>>,
    cache: Res<PipelineCache>,
    timing: Option<Res<OceanPassTiming>>,
    mut stats: ResMut<OceanFrameStats>,
) {
    *stats = OceanFrameStats::default();
    let (Some(ids), Some(buffers), Some(bind_groups)) = (ids, buffers, bind_groups) else {
        return;
    };
    // Nobody sees the ocean (`OceanDemand`): no work this frame.
    if !buffers.simulate {
        return;
    }
    if ids.fft_size != buffers.fft_size || bind_groups.fft_size != buffers.fft_size {
        return;
    }
    let pipeline = |id| cache.get_compute_pipeline(id);
    let (Some(initial_spectrum), Some(assemble), Some(mips)) = (
        pipeline(ids.initial_spectrum),
        pipeline(ids.assemble),
        pipeline(ids.mips),
    ) else {
        return;
    };
    // The spectrum has never been computed for these buffers: nothing to transform yet.
    if buffers.spectrum_pending {
        return;
    }
    let fft = match (&buffers.radix2, &bind_groups.radix2) {
        (Some(radix2), Some([to_scratch, to_fields])) => {
            let (Some(evolve), Some(butterfly)) =
                (pipeline(ids.radix2_evolve), pipeline(ids.radix2_butterfly))
            else {
                return;
            };
            FftPipelines::Radix2 {
                evolve,
                butterfly,
                offsets: &radix2.offsets,
                to_scratch,
                to_fields,
            }
        }
        _ => {
            let (Some(rows), Some(columns)) = (pipeline(ids.fft_rows), pipeline(ids.fft_columns))
            else {
                return;
            };
            FftPipelines::Stockham { rows, columns }
        }
    };

    let n = buffers.fft_size;
    let cascades = buffers.cascades;
    // The cascades this step updates (round-robin, or skipped as unresolved): every dispatch
    // but the initial spectrum's covers only these.
    let step = buffers.step;
    let updated = step.update_count;
    if updated == 0 && !buffers.run_initial_spectrum {
        return;
    }
    let texel_groups = n.div_ceil(TEXEL_WORKGROUP_SIZE);
    if updated > 0 {
        stats.cascades = updated;
        stats.fields = step.field_count;
        stats.textures = 2 + step.write_foam;
    }
    let per_pass = timing.as_deref().copied().unwrap_or_default() == OceanPassTiming::PerPass;

    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let encoder = ctx.command_encoder();
    let step_span = diagnostics.time_span(encoder, "ocean");
    {
        let stats = &mut *stats;
        let mut stage = |name: &'static str, record: &mut dyn FnMut(&mut Dispatcher)| {
            let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
                label: Some(name),
                timestamp_writes: None,
            });
            // Nested in the step's span: reported as `ocean/<pass>`.
            let span = per_pass.then(|| {
                diagnostics.pass_span(&mut pass, name.strip_prefix("ocean/").unwrap_or(name))
            });
            let mut dispatcher = Dispatcher {
                pass: &mut pass,
                dispatches: 0,
            };
            record(&mut dispatcher);
            stats.passes += 1;
            stats.dispatches += dispatcher.dispatches;
            if let Some(span) = span {
                span.end(&mut pass);
            }
        };

        if buffers.run_initial_spectrum {
            stage("ocean/initial_spectrum", &mut |pass| {
                pass.set_pipeline(initial_spectrum);
                pass.set_bind_group(0, &bind_groups.initial_spectrum, &[]);
                pass.dispatch_workgroups(texel_groups, texel_groups, cascades);
            });
        }
        if updated > 0 {
            record_step(&mut stage, &fft, step, &bind_groups, assemble, mips, n);
        }
    }
    step_span.end(encoder);
}

/// Records one compute pass: its name and what it dispatches.
type Stage<'s> = dyn FnMut(&'static str, &mut dyn FnMut(&mut Dispatcher)) + 's;

/// The FFT, assembly and mips passes of the updated cascades.
fn record_step(
    stage: &mut Stage,
    fft: &FftPipelines,
    step: super::GpuOceanFrame,
    bind_groups: &OceanBindGroups,
    assemble: &ComputePipeline,
    mips: &ComputePipeline,
    n: u32,
) {
    let updated = step.update_count;
    let texel_groups = n.div_ceil(TEXEL_WORKGROUP_SIZE);
    match *fft {
        FftPipelines::Radix2 {
            evolve,
            butterfly,
            offsets,
            to_scratch,
            to_fields,
        } => {
            // The baseline: evolve, then one dispatch per stage per axis, ping-ponging.
            stage("ocean/fft_radix2_evolve", &mut |pass| {
                pass.set_pipeline(evolve);
                pass.set_bind_group(0, to_fields, &[offsets[0]]);
                pass.dispatch_workgroups(texel_groups, texel_groups, step.field_count * updated);
            });
            stage("ocean/fft_radix2_stages", &mut |pass| {
                pass.set_pipeline(butterfly);
                for (i, &offset) in offsets.iter().enumerate() {
                    let group = if i % 2 == 0 { to_scratch } else { to_fields };
                    pass.set_bind_group(0, group, &[offset]);
                    pass.dispatch_workgroups(
                        texel_groups,
                        texel_groups,
                        step.field_count * updated,
                    );
                }
            });
        }
        FftPipelines::Stockham { rows, columns } => {
            stage("ocean/fft_rows", &mut |pass| {
                pass.set_pipeline(rows);
                pass.set_bind_group(0, &bind_groups.fft, &[]);
                pass.dispatch_workgroups(n, updated, 1);
            });
            stage("ocean/fft_columns", &mut |pass| {
                pass.set_pipeline(columns);
                pass.set_bind_group(0, &bind_groups.fft, &[]);
                pass.dispatch_workgroups(n, updated, 1);
            });
        }
    }
    stage("ocean/assemble", &mut |pass| {
        pass.set_pipeline(assemble);
        pass.set_bind_group(0, &bind_groups.assemble, &[]);
        pass.dispatch_workgroups(texel_groups, texel_groups, updated);
    });
    stage("ocean/mips", &mut |pass| {
        pass.set_pipeline(mips);
        // Group-major: the three textures' dispatches of one group do not depend on each
        // other; the foam texture's are skipped on steps that do not write it.
        let textures = if step.write_foam != 0 { 3 } else { 2 };
        for group in &bind_groups.mips {
            let groups = group.size.div_ceil(TEXEL_WORKGROUP_SIZE);
            for bind_group in &group.textures[..textures] {
                pass.set_bind_group(0, bind_group, &[]);
                pass.dispatch_workgroups(groups, groups, updated);
            }
        }
    });
}
