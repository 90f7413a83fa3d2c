//! Ceilings the simulation's passes are measured against (issue #6): the device's copy
//! bandwidth, by a buffer-to-buffer copy (wall clock over many copies in one submission) and by
//! a compute kernel copying vec4s (timestamp queries), and the cost of an empty dispatch.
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

    Ceilings {
        bytes,
        copy_gbps: copy_bandwidth,
        kernel_copy_gbps: kernel_copy.map(|ms| 2.0 * bytes as f64 / (ms * 1e-3) / 1e9),
        empty_dispatch_us: empty_dispatch.map(|ms| ms * 1e3),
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
