//! The simulation's pass system, in the `RenderGraph` schedule before `camera_driver`
//! ([`super::OceanRenderSystems::Simulate`]): records what the step plan says, allocates
//! nothing.
//!
//! Takes the step plan, the pipelines, buffers and bind groups, and [`OceanPassTiming`] and
//! [`OceanStepRepeat`]; produces the frame's compute passes on the render context's command
//! encoder, with their diagnostic spans, and [`OceanFrameStats`].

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

use crate::fft::lines_per_workgroup;

use super::{
    bind_groups::OceanBindGroups,
    buffers::OceanBuffers,
    gpu_types::TEXEL_WORKGROUP_SIZE,
    pass::{OceanPass, STEP_SPAN},
    pipelines::OceanPipelineIds,
    plan::OceanStepPlan,
    resources::{OceanFrameStats, OceanPassTiming, OceanStepRepeat},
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

/// Records one compute pass: which pass it is and what it dispatches.
type Stage<'s> = dyn FnMut(OceanPass, &mut dyn FnMut(&mut Dispatcher)) + 's;

/// The pipelines a step uses, resolved before anything is recorded.
struct StepPipelines<'a> {
    initial_spectrum: &'a ComputePipeline,
    fft: [&'a ComputePipeline; 2],
    assemble: &'a ComputePipeline,
    mips: &'a ComputePipeline,
    foam: &'a ComputePipeline,
    /// Lines per workgroup of the FFT passes.
    fft_lines: u32,
}

/// Initial spectrum (when planned), the FFT (the baseline's with an assembly pass), mips and
/// foam: one compute pass each, in this order (wgpu synchronises their storage dependencies).
/// With Bevy's render diagnostics the whole step is the span `ocean` (timestamps on the
/// encoder) and, with [`OceanPassTiming::PerPass`], every pass a span inside it,
/// `ocean/<pass>`.
#[expect(
    clippy::too_many_arguments,
    reason = "a pass system takes what it records"
)]
pub fn ocean_simulation(
    mut ctx: RenderContext,
    plan: Res<OceanStepPlan>,
    ids: Option<Res<OceanPipelineIds>>,
    buffers: Option<Res<OceanBuffers>>,
    bind_groups: Option<Res<OceanBindGroups>>,
    cache: Res<PipelineCache>,
    timing: Option<Res<OceanPassTiming>>,
    repeat: Option<Res<OceanStepRepeat>>,
    mut stats: ResMut<OceanFrameStats>,
) {
    *stats = OceanFrameStats::default();
    // The plan runs only on ready pipelines, buffers and bind groups (`plan.rs`).
    if plan.is_empty() {
        return;
    }
    let (Some(ids), Some(buffers), Some(bind_groups)) = (ids, buffers, bind_groups) else {
        return;
    };
    let radix2 = match (&buffers.radix2, &bind_groups.radix2) {
        (Some(buffers), Some(groups)) => Some((&buffers.offsets[..], groups)),
        _ => None,
    };
    let fft_passes = if radix2.is_some() {
        [OceanPass::Radix2Evolve, OceanPass::Radix2Butterfly]
    } else {
        [OceanPass::FftRows, OceanPass::FftColumns]
    };
    let pipeline = |pass| cache.get_compute_pipeline(ids.id(pass, plan.field_count));
    let (Some(initial_spectrum), Some(fft0), Some(fft1), Some(assemble), Some(mips), Some(foam)) = (
        pipeline(OceanPass::InitialSpectrum),
        pipeline(fft_passes[0]),
        pipeline(fft_passes[1]),
        pipeline(OceanPass::Assemble),
        pipeline(OceanPass::Mips),
        pipeline(OceanPass::Foam),
    ) else {
        return;
    };
    let pipelines = StepPipelines {
        initial_spectrum,
        fft: [fft0, fft1],
        assemble,
        mips,
        foam,
        fft_lines: lines_per_workgroup(buffers.fft_size),
    };

    let n = buffers.fft_size;
    let texel_groups = n.div_ceil(TEXEL_WORKGROUP_SIZE);
    let updated = plan.cascades.len() as u32;
    if updated > 0 {
        stats.cascades = updated;
        stats.fields = plan.field_count;
        stats.textures = 2 + u32::from(plan.write_foam);
    }
    stats.initial_spectrum = plan.initial_spectrum;
    let per_pass = timing.as_deref().copied().unwrap_or_default() == OceanPassTiming::PerPass;

    let diagnostics = ctx.diagnostic_recorder();
    let diagnostics = diagnostics.as_deref();
    let encoder = ctx.command_encoder();
    let step_span = diagnostics.time_span(encoder, STEP_SPAN);
    {
        let stats = &mut *stats;
        let mut stage = |pass_name: OceanPass, record: &mut dyn FnMut(&mut Dispatcher)| {
            let mut pass = encoder.begin_compute_pass(&ComputePassDescriptor {
                label: Some(pass_name.label()),
                timestamp_writes: None,
            });
            // Nested in the step's span: reported as `ocean/<pass>`.
            let span = per_pass.then(|| diagnostics.pass_span(&mut pass, pass_name.name()));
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

        if plan.initial_spectrum {
            stage(OceanPass::InitialSpectrum, &mut |pass| {
                pass.set_pipeline(pipelines.initial_spectrum);
                pass.set_bind_group(0, &bind_groups.initial_spectrum, &[]);
                pass.dispatch_workgroups(texel_groups, texel_groups, buffers.cascades);
            });
        }
        // Benchmarks record K identical steps (`OceanStepRepeat`, clamped into
        // `ranges::STEP_REPEAT`); a game records one.
        let repeat = repeat.as_deref().copied().unwrap_or_default().steps();
        for _ in 0..if updated > 0 { repeat } else { 0 } {
            record_step(
                &mut stage,
                &pipelines,
                radix2,
                &plan,
                &bind_groups,
                [n, buffers.foam_size],
            );
        }
    }
    step_span.end(encoder);
}

/// The FFT, assembly and mips passes of the updated cascades, then the foam of the summed
/// surface; `[n, foam_size]` are the cascades' and the foam's texels per side.
fn record_step(
    stage: &mut Stage,
    pipelines: &StepPipelines,
    radix2: Option<(&[u32], &[BindGroup; 2])>,
    plan: &OceanStepPlan,
    bind_groups: &OceanBindGroups,
    [n, foam_size]: [u32; 2],
) {
    let updated = plan.cascades.len() as u32;
    let fields = plan.field_count;
    let texel_groups = n.div_ceil(TEXEL_WORKGROUP_SIZE);
    let [first, second] = pipelines.fft;
    match radix2 {
        Some((offsets, [to_scratch, to_fields])) => {
            // The baseline: evolve, then one dispatch per stage per axis, ping-ponging.
            stage(OceanPass::Radix2Evolve, &mut |pass| {
                pass.set_pipeline(first);
                pass.set_bind_group(0, to_fields, &[offsets[0]]);
                pass.dispatch_workgroups(texel_groups, texel_groups, fields * updated);
            });
            stage(OceanPass::Radix2Butterfly, &mut |pass| {
                pass.set_pipeline(second);
                for (i, &offset) in offsets.iter().enumerate() {
                    let group = if i % 2 == 0 { to_scratch } else { to_fields };
                    pass.set_bind_group(0, group, &[offset]);
                    pass.dispatch_workgroups(texel_groups, texel_groups, fields * updated);
                }
            });
            // The baseline's fields are assembled into the textures by their own pass.
            stage(OceanPass::Assemble, &mut |pass| {
                pass.set_pipeline(pipelines.assemble);
                pass.set_bind_group(0, &bind_groups.assemble, &[]);
                pass.dispatch_workgroups(texel_groups, texel_groups, updated);
            });
        }
        None => {
            // The column pass writes the textures.
            for (pass_name, pipeline) in
                [(OceanPass::FftRows, first), (OceanPass::FftColumns, second)]
            {
                stage(pass_name, &mut |pass| {
                    pass.set_pipeline(pipeline);
                    pass.set_bind_group(0, &bind_groups.fft, &[]);
                    pass.dispatch_workgroups(n / pipelines.fft_lines, updated, 1);
                });
            }
        }
    }
    stage(OceanPass::Mips, &mut |pass| {
        pass.set_pipeline(pipelines.mips);
        // Both textures of every updated cascade per dispatch (workgroup z = 2 × slot +
        // texture); one dispatch for the whole chain where the device binds every level.
        for dispatch in &bind_groups.mips {
            let groups = dispatch.group.workgroups();
            pass.set_bind_group(0, &dispatch.bind_group, &[]);
            pass.dispatch_workgroups(groups, groups, dispatch.textures * updated);
        }
    });
    if plan.write_foam {
        // After the mips: the foam samples every cascade at its foam texel's level.
        stage(OceanPass::Foam, &mut |pass| {
            let groups = foam_size.div_ceil(TEXEL_WORKGROUP_SIZE);
            pass.set_pipeline(pipelines.foam);
            pass.set_bind_group(0, &bind_groups.foam, &[]);
            pass.dispatch_workgroups(groups, groups, 1);
            pass.set_pipeline(pipelines.mips);
            for dispatch in &bind_groups.foam_mips {
                let groups = dispatch.group.workgroups();
                pass.set_bind_group(0, &dispatch.bind_group, &[]);
                pass.dispatch_workgroups(groups, groups, dispatch.textures);
            }
        });
    }
}
