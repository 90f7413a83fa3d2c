//! What each view costs: the render thread's and the GPU's time for every 3D camera's passes.
//!
//! Takes, in the render world, every camera whose passes run in Bevy's `Core3d` schedule (every
//! [`Camera3d`], whether it draws the ocean or not); produces [`OceanViewCosts`] in the main world:
//! per camera, the CPU time the render thread spends recording its passes and, where the adapter
//! has timestamp queries, the GPU time from the start of its first pass to the end of its last
//! (prepass, shadows drawn for it, the main passes and post-processing: everything the view
//! draws, the ocean and the scene). The shared simulation runs before the views and is in
//! neither; the panel shows it apart.
//!
//! The timestamps are read back without stalling (three buffers in flight), so the figures are
//! a few frames old, and both are smoothed (an exponential mean over about ten frames). A
//! rasteriser that shades at submission rather than when the commands execute (Mesa's
//! lavapipe) gives timestamps that do not contain its rasterisation: the GPU figure is only
//! meaningful on a hardware GPU.

use std::{
    sync::{
        Arc, Mutex,
        atomic::{AtomicU8, Ordering},
    },
    time::Instant,
};

use bevy::{
    core_pipeline::{Core3d, Core3dSystems, schedule::camera_driver},
    pbr::clear_indirect_parameters_metadata,
    prelude::*,
    render::{
        Render, RenderApp, RenderSystems,
        render_resource::{
            Buffer, BufferDescriptor, BufferUsages, CommandEncoder, ComputePassDescriptor, MapMode,
            WgpuFeatures,
        },
        renderer::{
            CurrentView, RenderContext, RenderDevice, RenderGraph, RenderGraphSystems, RenderQueue,
        },
        sync_world::MainEntity,
    },
};
use wgpu::{ComputePassTimestampWrites, QuerySet, QuerySetDescriptor, QueryType};

/// The most views timed in one frame; views beyond it are not timed.
pub const MAX_TIMED_VIEWS: usize = 16;

/// Readback buffers in flight: a buffer mapped for reading is not written again until read.
const READBACKS: usize = 3;

/// Weight of a new frame in the smoothed figures (an exponential mean over about ten frames).
const SMOOTHING: f32 = 0.1;

/// The cost of one view, smoothed.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
pub struct OceanViewCost {
    /// The camera (main world).
    pub camera: Entity,
    /// Render-thread time recording the view's passes, ms, ≥ 0.
    pub cpu_ms: f32,
    /// GPU time of the view's passes, ms, ≥ 0; `None` where the adapter has no timestamp
    /// queries or no frame's timestamps have been read back yet.
    pub gpu_ms: Option<f32>,
}

/// What each 3D camera's passes cost, a few frames late (see the [module docs](self)). A camera
/// enters it at its first drawn frame and leaves it at the first frame it is not drawn.
#[derive(Resource, Clone, Debug, Default, PartialEq, Reflect)]
#[reflect(Resource, Default)]
pub struct OceanViewCosts {
    /// One entry per drawn camera.
    pub views: Vec<OceanViewCost>,
}

impl OceanViewCosts {
    /// The cost of `camera`'s view, if it is drawn.
    pub fn get(&self, camera: Entity) -> Option<&OceanViewCost> {
        self.views.iter().find(|v| v.camera == camera)
    }
}

/// One frame's measurements, handed from the render world to the main world.
#[derive(Default)]
struct Measured {
    /// Frames measured so far (the main world reads each once).
    cpu_frame: u64,
    /// The render thread's time per camera of the newest frame, ms.
    cpu: Vec<(Entity, f32)>,
    /// Readbacks completed so far.
    gpu_frame: u64,
    /// The GPU time per camera of the newest frame read back, ms.
    gpu: Vec<(Entity, f32)>,
}

/// The measurements shared by both worlds.
#[derive(Resource, Clone, Default)]
struct SharedMeasurements(Arc<Mutex<Measured>>);

/// A readback buffer's state: free, written by a submitted frame, mapped and ready to read.
const FREE: u8 = 0;
const IN_FLIGHT: u8 = 1;
const MAPPED: u8 = 2;

struct Readback {
    buffer: Buffer,
    state: Arc<AtomicU8>,
    /// The cameras whose timestamps it holds, in query order.
    cameras: Vec<Entity>,
}

/// The timestamp queries and their readbacks (render world), made by
/// [`prepare_view_timestamps`] where the adapter has timestamp queries.
struct Timestamps {
    queries: QuerySet,
    resolve: Buffer,
    readbacks: Vec<Readback>,
    inside_encoders: bool,
}

/// The render world's state of this frame's views.
#[derive(Resource, Default)]
struct ViewTimer {
    timestamps: Option<Timestamps>,
    /// Whether the device was checked for timestamps (done once).
    checked: bool,
    /// Frames prepared so far (the first has no views of a frame before it to publish).
    prepared_frames: u64,
    /// This frame's cameras (main world), in render order, and when each began recording.
    cameras: Vec<(Entity, Instant)>,
    /// Their render-thread times, ms.
    cpu: Vec<(Entity, f32)>,
}

/// Adds [`OceanViewCosts`] and its render-world systems. Added by [`super::OceanSurfacePlugin`].
pub(super) struct OceanViewCostPlugin;

impl Plugin for OceanViewCostPlugin {
    fn build(&self, app: &mut App) {
        let shared = SharedMeasurements::default();
        app.register_type::<OceanViewCosts>()
            .init_resource::<OceanViewCosts>()
            .insert_resource(shared.clone())
            .add_systems(PreUpdate, update_ocean_view_costs);
        let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
            return;
        };
        render_app
            .insert_resource(shared)
            .init_resource::<ViewTimer>()
            .add_systems(
                Render,
                prepare_view_timestamps.in_set(RenderSystems::PrepareResources),
            )
            .add_systems(
                Core3d,
                (
                    // Bevy's GPU preprocessing runs before the prepass set, outside it.
                    begin_view
                        .before(Core3dSystems::Prepass)
                        .before(clear_indirect_parameters_metadata),
                    end_view.after(Core3dSystems::PostProcess),
                ),
            )
            .add_systems(
                RenderGraph,
                resolve_view_timestamps
                    .in_set(RenderGraphSystems::Render)
                    .after(camera_driver),
            );
    }
}

/// Makes the queries once (where the adapter has timestamps), reads back the buffers that have
/// been mapped since, and starts the frame's list of views.
fn prepare_view_timestamps(
    mut timer: ResMut<ViewTimer>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    shared: Res<SharedMeasurements>,
) {
    let timer = &mut *timer;
    if !timer.checked {
        timer.checked = true;
        timer.timestamps = make_timestamps(&device);
        timer.cameras.reserve(MAX_TIMED_VIEWS);
        timer.cpu.reserve(MAX_TIMED_VIEWS);
    }
    if timer.prepared_frames > 0 {
        let mut measured = shared
            .0
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        measured.cpu_frame += 1;
        measured.cpu.clear();
        measured.cpu.extend_from_slice(&timer.cpu);
    }
    timer.prepared_frames += 1;
    timer.cameras.clear();
    timer.cpu.clear();
    let Some(timestamps) = &mut timer.timestamps else {
        return;
    };
    let tick_ms = f64::from(queue.get_timestamp_period()) * 1e-6;
    for readback in &mut timestamps.readbacks {
        if readback.state.load(Ordering::Acquire) != MAPPED {
            continue;
        }
        let slice = readback.buffer.slice(..);
        {
            let bytes = slice.get_mapped_range();
            let mut measured = shared
                .0
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            measured.gpu_frame += 1;
            measured.gpu.clear();
            for (i, camera) in readback.cameras.iter().enumerate() {
                let tick = |j: usize| {
                    let at = (2 * i + j) * 8;
                    u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap_or_default())
                };
                let (begin, end) = (tick(0), tick(1));
                // A timestamp that went backwards (a device that resets its counter) is no
                // measurement.
                if end >= begin {
                    measured
                        .gpu
                        .push((*camera, ((end - begin) as f64 * tick_ms) as f32));
                }
            }
        }
        readback.buffer.unmap();
        readback.state.store(FREE, Ordering::Release);
    }
}

/// The queries, the resolve buffer and the readbacks, or `None` without timestamp queries.
fn make_timestamps(device: &RenderDevice) -> Option<Timestamps> {
    let features = device.features();
    if !features.contains(WgpuFeatures::TIMESTAMP_QUERY) {
        return None;
    }
    let count = 2 * MAX_TIMED_VIEWS as u32;
    let size = u64::from(count) * 8;
    let queries = device.wgpu_device().create_query_set(&QuerySetDescriptor {
        label: Some("ocean_view_timestamps"),
        ty: QueryType::Timestamp,
        count,
    });
    let resolve = device.create_buffer(&BufferDescriptor {
        label: Some("ocean_view_timestamps_resolve"),
        size,
        usage: BufferUsages::QUERY_RESOLVE | BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readbacks = (0..READBACKS)
        .map(|_| Readback {
            buffer: device.create_buffer(&BufferDescriptor {
                label: Some("ocean_view_timestamps_readback"),
                size,
                usage: BufferUsages::COPY_DST | BufferUsages::MAP_READ,
                mapped_at_creation: false,
            }),
            state: Arc::new(AtomicU8::new(FREE)),
            cameras: Vec::with_capacity(MAX_TIMED_VIEWS),
        })
        .collect();
    Some(Timestamps {
        queries,
        resolve,
        readbacks,
        inside_encoders: features.contains(WgpuFeatures::TIMESTAMP_QUERY_INSIDE_ENCODERS),
    })
}

/// Writes timestamp `index` into `encoder`: directly where the adapter allows it, else as an
/// empty compute pass's beginning or end.
fn write_timestamp(timestamps: &Timestamps, encoder: &mut CommandEncoder, index: u32, end: bool) {
    if timestamps.inside_encoders {
        encoder.write_timestamp(&timestamps.queries, index);
        return;
    }
    let (beginning, end) = if end {
        (None, Some(index))
    } else {
        (Some(index), None)
    };
    encoder.begin_compute_pass(&ComputePassDescriptor {
        label: Some("ocean_view_timestamp"),
        timestamp_writes: Some(ComputePassTimestampWrites {
            query_set: &timestamps.queries,
            beginning_of_pass_write_index: beginning,
            end_of_pass_write_index: end,
        }),
    });
}

/// Before a 3D view's first pass: notes the view and writes its first timestamp.
fn begin_view(
    view: Res<CurrentView>,
    cameras: Query<&MainEntity>,
    mut timer: ResMut<ViewTimer>,
    mut ctx: RenderContext,
) {
    let Ok(camera) = cameras.get(view.0) else {
        return;
    };
    let timer = &mut *timer;
    let index = timer.cameras.len();
    if index >= MAX_TIMED_VIEWS {
        return;
    }
    timer.cameras.push((camera.id(), Instant::now()));
    if let Some(timestamps) = &timer.timestamps {
        write_timestamp(timestamps, ctx.command_encoder(), 2 * index as u32, false);
    }
}

/// After a 3D view's last pass: writes its second timestamp and its render-thread time.
fn end_view(
    view: Res<CurrentView>,
    cameras: Query<&MainEntity>,
    mut timer: ResMut<ViewTimer>,
    mut ctx: RenderContext,
) {
    let Ok(camera) = cameras.get(view.0) else {
        return;
    };
    let timer = &mut *timer;
    let Some(index) = timer.cameras.iter().position(|(c, _)| *c == camera.id()) else {
        return;
    };
    if let Some(timestamps) = &timer.timestamps {
        write_timestamp(
            timestamps,
            ctx.command_encoder(),
            2 * index as u32 + 1,
            true,
        );
    }
    let elapsed = timer.cameras[index].1.elapsed().as_secs_f32() * 1e3;
    timer.cpu.push((camera.id(), elapsed));
}

/// After every view: resolves the frame's timestamps into a free readback buffer, mapped when
/// the frame's commands complete. A frame without a free buffer is not timed.
fn resolve_view_timestamps(mut timer: ResMut<ViewTimer>, mut ctx: RenderContext) {
    let timer = &mut *timer;
    let count = timer.cameras.len();
    let Some(timestamps) = &mut timer.timestamps else {
        return;
    };
    if count == 0 {
        return;
    }
    let Some(readback) = timestamps
        .readbacks
        .iter_mut()
        .find(|r| r.state.load(Ordering::Acquire) == FREE)
    else {
        return;
    };
    readback.cameras.clear();
    readback
        .cameras
        .extend(timer.cameras.iter().map(|(camera, _)| *camera));
    readback.state.store(IN_FLIGHT, Ordering::Release);
    let bytes = count as u64 * 16;
    let encoder = ctx.command_encoder();
    encoder.resolve_query_set(
        &timestamps.queries,
        0..2 * count as u32,
        &timestamps.resolve,
        0,
    );
    encoder.copy_buffer_to_buffer(&timestamps.resolve, 0, &readback.buffer, 0, Some(bytes));
    let state = readback.state.clone();
    encoder.map_buffer_on_submit(&readback.buffer, MapMode::Read, .., move |result| {
        state.store(
            if result.is_ok() { MAPPED } else { FREE },
            Ordering::Release,
        );
    });
}

/// Folds the newest measurements into [`OceanViewCosts`] (main world).
fn update_ocean_view_costs(
    shared: Res<SharedMeasurements>,
    mut costs: ResMut<OceanViewCosts>,
    mut seen: Local<(u64, u64)>,
) {
    let measured = shared
        .0
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if measured.cpu_frame != seen.0 {
        seen.0 = measured.cpu_frame;
        // Cameras no longer drawn leave; new ones start at their first figure.
        costs
            .views
            .retain(|v| measured.cpu.iter().any(|(c, _)| *c == v.camera));
        for &(camera, ms) in &measured.cpu {
            match costs.views.iter_mut().find(|v| v.camera == camera) {
                Some(view) => view.cpu_ms += SMOOTHING * (ms - view.cpu_ms),
                None => costs.views.push(OceanViewCost {
                    camera,
                    cpu_ms: ms,
                    gpu_ms: None,
                }),
            }
        }
    }
    if measured.gpu_frame != seen.1 {
        seen.1 = measured.gpu_frame;
        for &(camera, ms) in &measured.gpu {
            if let Some(view) = costs.views.iter_mut().find(|v| v.camera == camera) {
                view.gpu_ms = Some(match view.gpu_ms {
                    Some(old) => old + SMOOTHING * (ms - old),
                    None => ms,
                });
            }
        }
    }
}
