//! Ceilings the simulation's passes are measured against (BENCHMARKS.md): the device's copy
//! bandwidth, by a buffer-to-buffer copy (wall clock over many copies in one submission) and by
//! a compute kernel copying vec4s (timestamp queries), the cost of an empty dispatch, and what a
//! dispatch costs in a chain of dependent passes with and without per-pass queries
//! ([`DispatchCosts`]: the fixed cost per pass of tiny steps).
//!
//! `cargo test --test gpu ceilings -- --nocapture` prints them (`tests/gpu/ceilings.rs`). On hardware the copies move
//! 256 MiB (larger than any GPU's L2 cache); on a software adapter 8 MiB, and only finiteness is
//! checked (lavapipe's timestamps do not measure its work).

use std::time::Instant;

use bevy::render::renderer::{RenderDevice, RenderQueue};
use wgpu::util::DeviceExt;

use crate::harness::{GpuApp, chosen_adapter};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The measured ceilings of one device.
#[derive(Clone, Copy, Debug)]
pub struct Ceilings {
    /// Bytes each copy moved (read, and as many written).
    pub bytes: u64,
    /// Buffer-to-buffer copy bandwidth, read + write, GB/s (wall clock).
    pub copy_gbps: f64,
    /// A compute kernel's vec4 copy, read + write, GB/s (timestamps; `None` without them).
    pub kernel_copy_gbps: Option<f64>,
    /// GPU time of an empty dispatch in its own pass, µs (timestamps).
    pub empty_dispatch_us: Option<f64>,
    /// The fixed cost of a dispatch, alone, in a dependent chain and under per-pass queries
    /// (timestamps; `None` without them).
    pub dispatch_costs: Option<DispatchCosts>,
}

/// GPU time per dispatch, µs, of [`DispatchCosts::dispatches`] tiny dispatches recorded between
/// two timestamps on the command encoder (median over several submissions, divided by the
/// count): what each layer of a step's recording adds to a pass that does almost no work. The
/// simulation's step is a chain of this kind: one compute pass per stage, each reading what the
/// previous one wrote.
#[derive(Clone, Copy, Debug)]
pub struct DispatchCosts {
    /// Dispatches per measurement (K).
    pub dispatches: u32,
    /// (1) K empty dispatches (no bindings) in one compute pass: no dependency, no barrier; the
    /// front end's issue rate.
    pub one_pass_us: f64,
    /// (1b) K dispatches of a kernel that reads and writes one storage buffer, in one compute
    /// pass: wgpu puts a barrier between each two (a dependent chain without pass boundaries).
    pub one_pass_chain_us: f64,
    /// (2) The same kernel, each dispatch in its own compute pass: the chain of passes a step
    /// records (method 2 of the bench, `OceanPassTiming::Step`).
    pub pass_chain_us: f64,
    /// (3) (2) with a timestamp at the beginning and the end of every pass, as Bevy's pass span
    /// writes them (inside the pass where the adapter can, else the pass's timestamp writes):
    /// what per-pass timing (method 1, `OceanPassTiming::PerPass`) adds.
    pub pass_chain_timestamps_us: f64,
    /// (4) (3) with a pipeline-statistics query around every pass, as Bevy's pass span opens one
    /// where the adapter has `PIPELINE_STATISTICS_QUERY`; `None` where it has not.
    pub pass_chain_statistics_us: Option<f64>,
    /// Whether (3) and (4) wrote their timestamps inside the passes
    /// (`TIMESTAMP_QUERY_INSIDE_PASSES`, as Bevy does) rather than as the passes' timestamp
    /// writes.
    pub timestamps_inside_passes: bool,
}

/// Measures the ceilings on the app's device: 256 MiB copies on hardware (larger than any
/// GPU's L2 cache), 8 MiB on a software adapter.
pub fn measure(app: &GpuApp) -> Ceilings {
    let world = app.render_world();
    let device = world.resource::<RenderDevice>().wgpu_device().clone();
    let queue: &wgpu::Queue = &world.resource::<RenderQueue>().0;
    let bytes: u64 = if chosen_adapter().is_software() {
        8 << 20
    } else {
        256 << 20
    };
    let usage =
        wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    let source = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("ceiling_source"),
        contents: &vec![1u8; bytes as usize],
        usage,
    });
    let destination = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ceiling_destination"),
        size: bytes,
        usage,
        mapped_at_creation: false,
    });
    let wait = || {
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .expect("the GPU finished");
    };

    // 1. Buffer-to-buffer copies, wall clock: 20 copies per submission, best of 5.
    let copies = 20;
    let mut per_copy = Vec::new();
    for _ in 0..6 {
        let mut encoder = device.create_command_encoder(&Default::default());
        for _ in 0..copies {
            encoder.copy_buffer_to_buffer(&source, 0, &destination, 0, bytes);
        }
        let start = Instant::now();
        queue.submit([encoder.finish()]);
        wait();
        per_copy.push(start.elapsed().as_secs_f64() / f64::from(copies));
    }
    per_copy.remove(0); // first submission: warm-up
    let copy_seconds = per_copy.iter().copied().fold(f64::MAX, f64::min);
    // A copy reads and writes every byte.
    let copy_bandwidth = 2.0 * bytes as f64 / copy_seconds / 1e9;

    // 2. and 3. A compute copy and an empty dispatch, timed by timestamp queries.
    let (copy, empty) = (pipeline(&device, "copy"), pipeline(&device, "empty"));
    let bind_group = copy_bind_group(&device, &copy, &source, &destination);
    let timestamps = device.features().contains(wgpu::Features::TIMESTAMP_QUERY);
    if !timestamps {
        eprintln!("ceilings: no timestamp queries on this adapter; buffer copy only");
    }
    let runs = 50u32;
    let (gx, gy) = copy_dispatch(bytes);
    let kernel_ms =
        |pipeline: &wgpu::ComputePipeline, dispatch: (u32, u32), bind: bool| -> Option<f64> {
            if !timestamps {
                return None;
            }
            let set = device.create_query_set(&wgpu::QuerySetDescriptor {
                label: None,
                ty: wgpu::QueryType::Timestamp,
                count: 2 * runs,
            });
            let resolve = device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: u64::from(2 * runs) * 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let read = device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: u64::from(2 * runs) * 8,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let mut encoder = device.create_command_encoder(&Default::default());
            for r in 0..runs {
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: None,
                    timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                        query_set: &set,
                        beginning_of_pass_write_index: Some(2 * r),
                        end_of_pass_write_index: Some(2 * r + 1),
                    }),
                });
                pass.set_pipeline(pipeline);
                if bind {
                    pass.set_bind_group(0, &bind_group, &[]);
                }
                pass.dispatch_workgroups(dispatch.0, dispatch.1, 1);
            }
            encoder.resolve_query_set(&set, 0..2 * runs, &resolve, 0);
            encoder.copy_buffer_to_buffer(&resolve, 0, &read, 0, u64::from(2 * runs) * 8);
            queue.submit([encoder.finish()]);
            read.slice(..).map_async(wgpu::MapMode::Read, |_| {});
            wait();
            let ticks: Vec<u64> = read
                .slice(..)
                .get_mapped_range()
                .chunks_exact(8)
                .map(|b| u64::from_le_bytes(b.try_into().unwrap()))
                .collect();
            let period = f64::from(queue.get_timestamp_period());
            let times: Vec<f64> = ticks
                .chunks_exact(2)
                .skip(5) // warm-up
                .map(|t| t[1].saturating_sub(t[0]) as f64 * period * 1e-6)
                .collect();
            Some(median(times))
        };
    let kernel_copy = kernel_ms(&copy, (gx, gy), true);
    let empty_dispatch = kernel_ms(&empty, (1, 1), false);
    let dispatch_costs = timestamps.then(|| dispatch_costs(&device, queue, DISPATCH_CHAIN));

    Ceilings {
        bytes,
        copy_gbps: copy_bandwidth,
        kernel_copy_gbps: kernel_copy.map(|ms| 2.0 * bytes as f64 / (ms * 1e-3) / 1e9),
        empty_dispatch_us: empty_dispatch.map(|ms| ms * 1e3),
        dispatch_costs,
    }
}

/// The CSV columns of [`DispatchCosts::columns`], in order.
pub const DISPATCH_COST_COLUMNS: [&str; 5] = [
    "dispatch_one_pass_us",
    "dispatch_one_pass_chain_us",
    "dispatch_pass_chain_us",
    "dispatch_pass_timestamps_us",
    "dispatch_pass_statistics_us",
];

impl DispatchCosts {
    /// Each measurement as (CSV column, short description, µs per dispatch).
    pub fn columns(&self) -> [(&'static str, &'static str, Option<f64>); 5] {
        let [one, one_chain, chain, timestamps, statistics] = DISPATCH_COST_COLUMNS;
        [
            (
                one,
                "(1) empty dispatches, one pass, no dependency",
                Some(self.one_pass_us),
            ),
            (
                one_chain,
                "(1b) dependent dispatches (barrier), one pass",
                Some(self.one_pass_chain_us),
            ),
            (
                chain,
                "(2) dependent dispatches, a pass each",
                Some(self.pass_chain_us),
            ),
            (
                timestamps,
                "(3) (2) + per-pass timestamps",
                Some(self.pass_chain_timestamps_us),
            ),
            (
                statistics,
                "(4) (3) + a pipeline-statistics query per pass",
                self.pass_chain_statistics_us,
            ),
        ]
    }

    /// One line: µs per dispatch of each measurement, and what the per-pass queries add.
    pub fn summary(&self) -> String {
        let mut parts: Vec<String> = self
            .columns()
            .iter()
            .map(|(_, what, us)| {
                format!(
                    "{what} {}",
                    us.map_or("n/a".into(), |us| format!("{us:.2} µs"))
                )
            })
            .collect();
        parts.push(format!(
            "K = {} per measurement, timestamps {} the passes",
            self.dispatches,
            if self.timestamps_inside_passes {
                "inside"
            } else {
                "as timestamp writes of"
            }
        ));
        parts.join("; ")
    }
}

/// Dispatches per [`DispatchCosts`] measurement: enough that the two timestamps around them
/// (a few µs) are under 1 % of the total.
pub const DISPATCH_CHAIN: u32 = 200;

/// How the passes of a [`DispatchCosts`] measurement are recorded.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Chain {
    /// K empty dispatches in one pass.
    OnePassEmpty,
    /// K dependent dispatches in one pass.
    OnePass,
    /// K dependent dispatches, one pass each.
    Passes,
    /// Passes with timestamps at their beginning and end.
    PassesTimed,
    /// Timed passes, each inside a pipeline-statistics query.
    PassesTimedStatistics,
}

/// Measures [`DispatchCosts`] with `k` dispatches per measurement (needs `TIMESTAMP_QUERY`).
fn dispatch_costs(device: &wgpu::Device, queue: &wgpu::Queue, k: u32) -> DispatchCosts {
    let features = device.features();
    let inside_encoders = features.contains(wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS);
    let inside_passes = features.contains(wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES);
    let statistics = features.contains(wgpu::Features::PIPELINE_STATISTICS_QUERY);
    let (empty, chained) = (pipeline(device, "empty"), pipeline(device, "chained"));
    let counter = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("ceiling_chain"),
        size: 256,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
    let chain_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &chained.get_bind_group_layout(0),
        entries: &[wgpu::BindGroupEntry {
            binding: 2,
            resource: counter.as_entire_binding(),
        }],
    });
    // Queries: 0 and 1 the outer pair, then a begin and an end per pass.
    let count = 2 + 2 * k;
    let timestamps = device.create_query_set(&wgpu::QuerySetDescriptor {
        label: Some("ceiling_chain_timestamps"),
        ty: wgpu::QueryType::Timestamp,
        count,
    });
    let statistics_set = statistics.then(|| {
        device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("ceiling_chain_statistics"),
            ty: wgpu::QueryType::PipelineStatistics(wgpu::PipelineStatisticsTypes::all()),
            count: k,
        })
    });
    let buffer = |usage| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: u64::from(count) * 8,
            usage,
            mapped_at_creation: false,
        })
    };
    let resolve = buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC);
    let read = buffer(wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST);
    // Pipeline statistics are resolved as Bevy resolves them (after the timed passes).
    let statistics_resolve = statistics.then(|| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: u64::from(k) * 5 * 8,
            usage: wgpu::BufferUsages::QUERY_RESOLVE,
            mapped_at_creation: false,
        })
    });
    let period = f64::from(queue.get_timestamp_period());

    // Total GPU time of the K dispatches, µs (one submission).
    let measure_once = |chain: Chain| -> f64 {
        let mut encoder = device.create_command_encoder(&Default::default());
        // The outer pair: on the encoder (Bevy's step span), else as the timestamp writes of
        // an empty pass before and after.
        let outer = |encoder: &mut wgpu::CommandEncoder, index: u32| {
            if inside_encoders {
                encoder.write_timestamp(&timestamps, index);
            } else {
                let writes = wgpu::ComputePassTimestampWrites {
                    query_set: &timestamps,
                    beginning_of_pass_write_index: (index == 0).then_some(0),
                    end_of_pass_write_index: (index == 1).then_some(1),
                };
                drop(encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: None,
                    timestamp_writes: Some(writes),
                }));
            }
        };
        outer(&mut encoder, 0);
        match chain {
            Chain::OnePassEmpty | Chain::OnePass => {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                if chain == Chain::OnePassEmpty {
                    pass.set_pipeline(&empty);
                } else {
                    pass.set_pipeline(&chained);
                    pass.set_bind_group(0, &chain_group, &[]);
                }
                for _ in 0..k {
                    pass.dispatch_workgroups(1, 1, 1);
                }
            }
            Chain::Passes | Chain::PassesTimed | Chain::PassesTimedStatistics => {
                let timed = chain != Chain::Passes;
                for i in 0..k {
                    let (begin, end) = (2 + 2 * i, 3 + 2 * i);
                    let writes =
                        (timed && !inside_passes).then_some(wgpu::ComputePassTimestampWrites {
                            query_set: &timestamps,
                            beginning_of_pass_write_index: Some(begin),
                            end_of_pass_write_index: Some(end),
                        });
                    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                        label: None,
                        timestamp_writes: writes,
                    });
                    // Bevy's pass span: a timestamp, then the statistics query opens; at the
                    // end a timestamp, then the query closes.
                    if timed && inside_passes {
                        pass.write_timestamp(&timestamps, begin);
                    }
                    let statistics = statistics_set
                        .as_ref()
                        .filter(|_| chain == Chain::PassesTimedStatistics);
                    if let Some(set) = statistics {
                        pass.begin_pipeline_statistics_query(set, i);
                    }
                    pass.set_pipeline(&chained);
                    pass.set_bind_group(0, &chain_group, &[]);
                    pass.dispatch_workgroups(1, 1, 1);
                    if timed && inside_passes {
                        pass.write_timestamp(&timestamps, end);
                    }
                    if statistics.is_some() {
                        pass.end_pipeline_statistics_query();
                    }
                }
            }
        }
        outer(&mut encoder, 1);
        // Only the outer pair is read; the per-pass queries are resolved to keep them defined.
        let resolved = if chain == Chain::PassesTimed || chain == Chain::PassesTimedStatistics {
            count
        } else {
            2
        };
        encoder.resolve_query_set(&timestamps, 0..resolved, &resolve, 0);
        if let (Some(set), Some(buffer), Chain::PassesTimedStatistics) =
            (&statistics_set, &statistics_resolve, chain)
        {
            encoder.resolve_query_set(set, 0..k, buffer, 0);
        }
        encoder.copy_buffer_to_buffer(&resolve, 0, &read, 0, 16);
        queue.submit([encoder.finish()]);
        read.slice(..16).map_async(wgpu::MapMode::Read, |_| {});
        device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .expect("the GPU finished");
        let ticks: Vec<u64> = read
            .slice(..16)
            .get_mapped_range()
            .chunks_exact(8)
            .map(|b| u64::from_le_bytes(b.try_into().unwrap()))
            .collect();
        read.unmap();
        ticks[1].saturating_sub(ticks[0]) as f64 * period * 1e-3
    };
    // Per dispatch: the median of 6 submissions after one of warm-up.
    let per_dispatch = |chain: Chain| {
        measure_once(chain);
        let times: Vec<f64> = (0..6).map(|_| measure_once(chain)).collect();
        median(times) / f64::from(k)
    };
    DispatchCosts {
        dispatches: k,
        one_pass_us: per_dispatch(Chain::OnePassEmpty),
        one_pass_chain_us: per_dispatch(Chain::OnePass),
        pass_chain_us: per_dispatch(Chain::Passes),
        pass_chain_timestamps_us: per_dispatch(Chain::PassesTimed),
        pass_chain_statistics_us: statistics.then(|| per_dispatch(Chain::PassesTimedStatistics)),
        timestamps_inside_passes: inside_passes,
    }
}

/// Streaming GPU work that keeps a GPU at the clocks it runs a game frame at: an idle GPU between
/// short bursts drops to its lowest clocks (an H200's SMs idle at 345 MHz against 1980 MHz
/// loaded), and a benchmark of a 0.1 ms step between idle frames would measure that, not the
/// ocean. Each `submit` queues compute copies ahead of the next frame.
pub struct GpuLoad {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::ComputePipeline,
    bind_group: wgpu::BindGroup,
    dispatch: (u32, u32),
}

impl GpuLoad {
    /// Allocates two buffers of `bytes` (a multiple of 16) and the copy pipeline on the app's
    /// device.
    pub fn new(app: &GpuApp, bytes: u64) -> Self {
        let world = app.render_world();
        let device = world.resource::<RenderDevice>().wgpu_device().clone();
        let queue: &wgpu::Queue = &world.resource::<RenderQueue>().0;
        let queue = queue.clone();
        let buffer = |label| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        let (source, destination) = (buffer("load_source"), buffer("load_destination"));
        let pipeline = pipeline(&device, "copy");
        let bind_group = copy_bind_group(&device, &pipeline, &source, &destination);
        Self {
            device,
            queue,
            pipeline,
            bind_group,
            dispatch: copy_dispatch(bytes),
        }
    }

    /// Queues `copies` copies (returns at once).
    pub fn submit(&self, copies: u32) {
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            for _ in 0..copies {
                pass.dispatch_workgroups(self.dispatch.0, self.dispatch.1, 1);
            }
        }
        self.queue.submit([encoder.finish()]);
    }
}

/// A pipeline of `shaders/ceilings.wgsl` (`copy` or `empty`).
fn pipeline(device: &wgpu::Device, entry: &str) -> wgpu::ComputePipeline {
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("ceilings"),
        source: wgpu::ShaderSource::Wgsl(include_str!("../shaders/ceilings.wgsl").into()),
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: None,
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// The `copy` kernel's bindings: `source` into `destination`.
fn copy_bind_group(
    device: &wgpu::Device,
    copy: &wgpu::ComputePipeline,
    source: &wgpu::Buffer,
    destination: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &copy.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: source.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: destination.as_entire_binding(),
            },
        ],
    })
}

/// Workgroups (x, y) of the `copy` kernel over `bytes` (vec4s, 256 per workgroup).
fn copy_dispatch(bytes: u64) -> (u32, u32) {
    let groups = (bytes / 16).div_ceil(256) as u32;
    (groups.min(4096), groups.div_ceil(4096))
}
