//! Headless apps: the ocean rendered or simulated without a window, stepped by hand with a fixed
//! time step, for tools (bake, screenshots), tests and benchmarks.
//!
//! Takes an `App` and produces one with Bevy's default plugins minus the window and winit,
//! synchronous pipeline compilation and the render world run inside `App::update` (so a frame's
//! GPU work is queued when `update` returns); optionally an RGBA8 render target written to a
//! PNG ([`OceanScreenshotTarget`]); and [`ocean_simulates`], true once the GPU shows the sea of
//! the current settings.
//!
//! [`HeadlessRun`] runs such an app: it waits for the ocean if asked, steps a number of frames,
//! times the second half of them and writes the last one as a PNG. [`Watchdog`] aborts a process
//! whose run hangs, so that CI fails instead of waiting forever.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_ocean::{headless, prelude::*};
//!
//! let mut app = App::new();
//! // 60 frames per simulated second, whatever the machine.
//! headless::add_headless_plugins(&mut app, 1.0 / 60.0);
//! headless::add_screenshot_target(&mut app, UVec2::new(1280, 720));
//! app.add_plugins(OceanPlugin).add_systems(
//!     Startup,
//!     |mut commands: Commands, target: Res<headless::OceanScreenshotTarget>| {
//!         commands.spawn(OceanSurface::default());
//!         commands.spawn((Camera3d::default(), target.render_target()));
//!     },
//! );
//! let run = headless::HeadlessRun {
//!     frames: 120,
//!     screenshot: Some("sea.png".into()),
//!     ..default()
//! };
//! let times = run.run(&mut app).expect("a GPU");
//! println!("{:?} ms a frame", times.ms_per_frame());
//! ```

use std::{
    path::PathBuf,
    sync::{
        Arc,
        atomic::{AtomicU32, Ordering},
        mpsc,
    },
    thread::JoinHandle,
    time::{Duration, Instant},
};

use bevy::{
    app::PluginsState,
    asset::RenderAssetUsages,
    camera::RenderTarget,
    prelude::*,
    render::{
        RenderApp, RenderPlugin,
        pipelined_rendering::PipelinedRenderingPlugin,
        render_resource::{Extent3d, TextureDimension, TextureFormat, TextureUsages},
    },
    time::TimeUpdateStrategy,
    window::ExitCondition,
    winit::WinitPlugin,
};

use crate::{readback::read_texture, sea::OceanSea, sim::OceanSimulationStatus};

/// Adds Bevy's default plugins without a window or winit, with synchronous pipeline compilation
/// and the render world run inside `App::update`, and a fixed time step of `dt` seconds.
pub fn add_headless_plugins(app: &mut App, dt: f64) {
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                close_when_requested: false,
                ..default()
            })
            .set(RenderPlugin {
                synchronous_pipeline_compilation: true,
                ..default()
            })
            .disable::<WinitPlugin>()
            .disable::<PipelinedRenderingPlugin>(),
    )
    .insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_secs_f64(
        dt,
    )));
}

/// Finishes building an app that will be stepped with `App::update` instead of `App::run`
/// (nothing more for an app already finished).
pub fn finish(app: &mut App) {
    while app.plugins_state() == PluginsState::Adding {
        bevy::tasks::tick_global_task_pools_on_main_thread();
    }
    if app.plugins_state() == PluginsState::Ready {
        app.finish();
    }
    if app.plugins_state() == PluginsState::Finished {
        app.cleanup();
    }
}

/// Whether the GPU simulates the app's current sea: its spectrum is computed and its fields are
/// written from this frame on (false while shaders load, or without a GPU).
pub fn ocean_simulates(app: &App) -> bool {
    let Some(sea) = app.world().get_resource::<OceanSea>() else {
        return false;
    };
    app.get_sub_app(RenderApp)
        .and_then(|render| render.world().get_resource::<OceanSimulationStatus>())
        .is_some_and(|status| status.simulates(sea))
}

/// Steps `app` until [`ocean_simulates`], at most `max_frames` frames; the error is one line.
pub fn wait_for_ocean(app: &mut App, max_frames: u32) -> Result<u32, String> {
    for frame in 0..max_frames {
        if ocean_simulates(app) {
            return Ok(frame);
        }
        app.update();
    }
    if ocean_simulates(app) {
        return Ok(max_frames);
    }
    Err(format!(
        "the simulation did not start within {max_frames} frames: is there a Vulkan, Metal or \
         DX12 GPU?"
    ))
}

/// The image a headless camera renders into (its [`RenderTarget`]).
#[derive(Resource, Clone, Debug)]
pub struct OceanScreenshotTarget(pub Handle<Image>);

impl OceanScreenshotTarget {
    /// The render target of a camera drawing into this image.
    pub fn render_target(&self) -> RenderTarget {
        RenderTarget::Image(self.0.clone().into())
    }
}

/// Adds an RGBA8 sRGB render target of `size` pixels as the [`OceanScreenshotTarget`] resource.
pub fn add_screenshot_target(app: &mut App, size: UVec2) {
    let mut image = Image::new_uninit(
        Extent3d {
            width: size.x,
            height: size.y,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        TextureFormat::Rgba8UnormSrgb,
        RenderAssetUsages::RENDER_WORLD,
    );
    image.texture_descriptor.usage |= TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC;
    let target = app.world_mut().resource_mut::<Assets<Image>>().add(image);
    app.insert_resource(OceanScreenshotTarget(target));
}

/// Reads the [`OceanScreenshotTarget`] back and writes it to `path` as a PNG.
pub fn save_screenshot(app: &App, path: &std::path::Path) -> Result<(), String> {
    let target = &app
        .world()
        .get_resource::<OceanScreenshotTarget>()
        .ok_or("the app has no OceanScreenshotTarget")?
        .0;
    let data = read_texture(app.sub_app(RenderApp).world(), target, 0)?;
    let bytes: Vec<u8> = data
        .layer(0)
        .iter()
        .map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect();
    image::save_buffer(
        path,
        &bytes,
        data.width,
        data.height,
        image::ColorType::Rgba8,
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}

/// A headless run of an app built with [`add_headless_plugins`]: [`finish`]es it, steps until
/// the ocean simulates if asked, steps `frames` frames, and writes the last one to `screenshot`
/// ([`save_screenshot`]). The default does nothing but finish the app.
#[derive(Clone, Debug, Default)]
pub struct HeadlessRun {
    /// Before the frames, step until [`ocean_simulates`], at most this many frames (an error
    /// after them); `None`: no wait.
    pub wait_for_ocean: Option<u32>,
    /// Frames to step (after the wait), at the app's fixed time step.
    pub frames: u32,
    /// Where the last frame is written as a PNG (the app needs an [`OceanScreenshotTarget`]);
    /// `None`: nowhere.
    pub screenshot: Option<PathBuf>,
}

/// How long a [`HeadlessRun`] took (wall-clock time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadlessRunTimes {
    /// Frames stepped waiting for the ocean.
    pub warm_up_frames: u32,
    /// Frames stepped after the wait.
    pub frames: u32,
    /// The whole run, the wait included, the screenshot not.
    pub elapsed: Duration,
    /// Frames timed: the second half of `frames` (the first half warms up pipelines and
    /// environment maps).
    pub timed_frames: u32,
    /// Time of the timed frames.
    pub timed: Duration,
}

impl HeadlessRunTimes {
    /// Milliseconds per timed frame (CPU and GPU, no vsync); `None` without timed frames.
    pub fn ms_per_frame(&self) -> Option<f64> {
        (self.timed_frames > 0)
            .then(|| self.timed.as_secs_f64() * 1e3 / f64::from(self.timed_frames))
    }
}

impl HeadlessRun {
    /// Runs `app` (see [`HeadlessRun`]); the error is one line.
    pub fn run(&self, app: &mut App) -> Result<HeadlessRunTimes, String> {
        finish(app);
        let start = Instant::now();
        let warm_up_frames = match self.wait_for_ocean {
            Some(max_frames) => wait_for_ocean(app, max_frames)?,
            None => 0,
        };
        let first_timed = self.frames / 2;
        let mut timed_from = start;
        for frame in 0..self.frames {
            if frame == first_timed {
                timed_from = Instant::now();
            }
            app.update();
        }
        let times = HeadlessRunTimes {
            warm_up_frames,
            frames: self.frames,
            elapsed: start.elapsed(),
            timed_frames: self.frames - first_timed,
            timed: if self.frames > 0 {
                timed_from.elapsed()
            } else {
                Duration::ZERO
            },
        };
        if let Some(path) = &self.screenshot {
            save_screenshot(app, path)?;
        }
        Ok(times)
    }
}

/// Aborts the process when a headless run hangs (a frame that never returns, a GPU that never
/// answers), so that CI fails instead of waiting forever: unless it is dropped within its time
/// limit, it prints a line to stderr and calls `std::process::abort`.
///
/// It keeps a progress counter ([`Watchdog::progress`]), which the line reports; the run sets
/// it, or counts its frames into it ([`Watchdog::count_frames`]).
#[derive(Debug)]
pub struct Watchdog {
    progress: Arc<AtomicU32>,
    done: Option<mpsc::Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl Watchdog {
    /// Starts watching: unless dropped within `limit`, prints `report(progress)` and aborts.
    pub fn start(limit: Duration, report: impl Fn(u32) -> String + Send + 'static) -> Self {
        let progress = Arc::new(AtomicU32::new(0));
        let (done, finished) = mpsc::channel::<()>();
        let watched = Arc::clone(&progress);
        let thread = std::thread::spawn(move || {
            if finished.recv_timeout(limit) == Err(mpsc::RecvTimeoutError::Timeout) {
                eprintln!("{}", report(watched.load(Ordering::SeqCst)));
                std::process::abort();
            }
        });
        Self {
            progress,
            done: Some(done),
            thread: Some(thread),
        }
    }

    /// The progress counter the report is given.
    pub fn progress(&self) -> Arc<AtomicU32> {
        Arc::clone(&self.progress)
    }

    /// Adds one to the progress counter at the end of every frame of `app` (in `Last`).
    pub fn count_frames(&self, app: &mut App) {
        let counter = self.progress();
        app.add_systems(Last, move || {
            counter.fetch_add(1, Ordering::SeqCst);
        });
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        drop(self.done.take());
        if let Some(thread) = self.thread.take() {
            // The thread ends as soon as its channel closes; it never panics.
            let _ = thread.join();
        }
    }
}
