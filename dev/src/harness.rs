//! Headless GPU test harness.
//!
//! Builds a Bevy [`App`] with the render plugin and no window (no winit, no pipelined rendering, so
//! one [`GpuApp::step`] runs the main world *and* the render world to completion), picks a Vulkan
//! adapter, steps frames with a fixed simulated time step, and reads textures (every layer of a 2D
//! array, any mip) and render targets back to the CPU.
//!
//! Adapter choice: a real GPU when there is one (discrete, then integrated, then virtual), Mesa's
//! lavapipe (`llvmpipe`) otherwise. `BEVY_OCEAN_TEST_ADAPTER=<substring>` forces the adapter whose
//! name contains the substring (case-insensitive), e.g. `llvmpipe` or `nvidia`. When no Vulkan
//! adapter exists the tests fail with a message saying what to install: they never skip.
//!
//! Every wgpu validation or out-of-memory error raised while stepping is captured and turns into a
//! test failure at the next [`GpuApp::step`] (see [`GpuApp::render_errors`]).
//!
//! Every app of a process shares one render device ([`shared_render_resources`]): a test binary
//! creates dozens of apps, and drivers run out of devices when each makes its own.

use std::sync::{Mutex, MutexGuard, Once, OnceLock};
use std::time::Duration;

pub use bevy_ocean::readback::{OceanTextureData as TextureData, f16_to_f32};

use bevy::{
    app::PluginsState,
    log::LogPlugin,
    prelude::*,
    render::{
        RenderApp, RenderPlugin,
        error_handler::{RenderErrorHandler, RenderErrorPolicy},
        pipelined_rendering::PipelinedRenderingPlugin,
        render_resource::{PollType, TextureFormat},
        renderer::{RenderAdapterInfo, RenderDevice, initialize_renderer},
        settings::{Backends, RenderCreation, RenderResources, WgpuSettings},
    },
    time::TimeUpdateStrategy,
    window::ExitCondition,
    winit::WinitPlugin,
};

/// Environment variable that forces an adapter by (case-insensitive) name substring.
pub const ADAPTER_ENV: &str = "BEVY_OCEAN_TEST_ADAPTER";

/// What to install when no adapter is found (kept in one place: README and CI say the same).
pub const INSTALL_HINT: &str = "install the Vulkan loader and a Vulkan driver; on a machine \
without a GPU, Mesa's software driver lavapipe: `sudo apt-get install libvulkan1 \
mesa-vulkan-drivers` (or run `scripts/test`, which installs them)";

/// The adapter the harness renders with, chosen once per process.
#[derive(Clone, Debug)]
pub struct ChosenAdapter {
    /// Adapter name as reported by the driver, e.g. `llvmpipe (LLVM 15.0.6, 256 bits)`.
    pub name: String,
    /// Discrete, integrated, virtual or CPU.
    pub device_type: wgpu::DeviceType,
    /// Driver name and version string.
    pub driver: String,
}

impl ChosenAdapter {
    /// True for software rasterisers (lavapipe): tests use this to pick smaller sizes.
    pub fn is_software(&self) -> bool {
        self.device_type == wgpu::DeviceType::Cpu
    }
}

fn rank(device_type: wgpu::DeviceType) -> u8 {
    match device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

/// Picks the adapter (see the module docs). Panics, with what to install, when there is none.
pub fn chosen_adapter() -> &'static ChosenAdapter {
    static CHOSEN: OnceLock<Result<ChosenAdapter, String>> = OnceLock::new();
    let chosen = CHOSEN.get_or_init(|| {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapters = bevy::tasks::block_on(instance.enumerate_adapters(Backends::VULKAN));
        let mut infos: Vec<wgpu::AdapterInfo> =
            adapters.iter().map(wgpu::Adapter::get_info).collect();
        if infos.is_empty() {
            return Err(format!("no Vulkan adapter found: {INSTALL_HINT}"));
        }
        infos.sort_by_key(|info| rank(info.device_type));
        let info = match std::env::var(ADAPTER_ENV) {
            Ok(wanted) if !wanted.is_empty() => {
                let wanted_lower = wanted.to_lowercase();
                let names: Vec<&str> = infos.iter().map(|i| i.name.as_str()).collect();
                infos
                    .iter()
                    .find(|i| i.name.to_lowercase().contains(&wanted_lower))
                    .cloned()
                    .ok_or_else(|| {
                        format!("{ADAPTER_ENV}={wanted} matches none of the adapters {names:?}")
                    })?
            }
            _ => infos[0].clone(),
        };
        Ok(ChosenAdapter {
            name: info.name,
            device_type: info.device_type,
            driver: format!("{} {}", info.driver, info.driver_info),
        })
    });
    match chosen {
        Ok(chosen) => chosen,
        Err(message) => panic!("GPU test harness: {message}"),
    }
}

/// The render device every [`GpuApp`] of the process uses, created on first use on the
/// [`chosen_adapter`]; waits until the previous app's work and deferred frees are done, so each
/// app starts from an idle device (the stress test counts live resources).
pub fn shared_render_resources() -> RenderResources {
    static SHARED: OnceLock<RenderResources> = OnceLock::new();
    let resources = SHARED.get_or_init(|| {
        let adapter = chosen_adapter();
        let settings = WgpuSettings {
            backends: Some(Backends::VULKAN),
            adapter_name: Some(adapter.name.to_lowercase()),
            ..default()
        };
        bevy::tasks::block_on(initialize_renderer(Backends::VULKAN, None, &settings))
    });
    resources
        .0
        .poll(PollType::Wait {
            submission_index: None,
            timeout: None,
        })
        .expect("the shared GPU device is lost");
    resources.clone()
}

/// One GPU test at a time: lavapipe already uses every core, and parallel devices only thrash.
pub fn gpu_lock() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    // A test that panicked while holding the lock poisons it; the next test may still run.
    LOCK.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Render errors captured by the harness's [`RenderErrorHandler`], in the main world.
#[derive(Resource, Default)]
struct CapturedRenderErrors(Vec<String>);

/// A headless Bevy app driven frame by frame.
pub struct GpuApp {
    /// The app. Tests add their plugins, resources and entities through it.
    pub app: App,
    frames: u64,
    _lock: MutexGuard<'static, ()>,
}

/// Options of a [`GpuApp`].
#[derive(Clone, Debug)]
pub struct GpuAppOptions {
    /// Simulated time added by every step (fixed, independent of wall-clock time).
    pub time_step: Duration,
}

impl Default for GpuAppOptions {
    fn default() -> Self {
        Self {
            time_step: Duration::from_secs_f64(1.0 / 60.0),
        }
    }
}

impl GpuApp {
    /// Builds a headless app with default options; `setup` adds the plugins under test.
    pub fn new(setup: impl FnOnce(&mut App)) -> Self {
        Self::with_options(GpuAppOptions::default(), setup)
    }

    /// Builds a headless app; `setup` runs after the default plugins are added and before the
    /// app is finished, so it may add plugins.
    pub fn with_options(options: GpuAppOptions, setup: impl FnOnce(&mut App)) -> Self {
        let lock = gpu_lock();
        let plugins = DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                close_when_requested: false,
                ..default()
            })
            .set(RenderPlugin {
                // Every app of the process renders with one device: drivers do not free a
                // device for good when an app drops it (an NVIDIA driver found no GPU after
                // about 19 apps of one test binary, each with its own instance and device).
                render_creation: RenderCreation::Manual(shared_render_resources()),
                // Pipelines are ready on the frame that queues them: no waiting loops in tests.
                synchronous_pipeline_compilation: true,
                ..default()
            })
            .disable::<WinitPlugin>()
            // The render world runs inside `App::update`, so a step ends with its GPU work queued.
            .disable::<PipelinedRenderingPlugin>();

        // Only the first app of the process may install the global tracing subscriber.
        static LOG_ONCE: Once = Once::new();
        let mut first = false;
        LOG_ONCE.call_once(|| first = true);
        let plugins = if first {
            plugins.set(LogPlugin {
                filter: "wgpu=error,naga=warn,bevy_render=warn,bevy_ocean=debug".into(),
                ..default()
            })
        } else {
            plugins.disable::<LogPlugin>()
        };

        let mut app = App::new();
        app.add_plugins(plugins)
            .insert_resource(TimeUpdateStrategy::ManualDuration(options.time_step))
            .init_resource::<CapturedRenderErrors>()
            .insert_resource(RenderErrorHandler(|error, main_world, _render_world| {
                let message = format!("{:?}: {}", error.ty, error.description);
                main_world
                    .resource_mut::<CapturedRenderErrors>()
                    .0
                    .push(message);
                RenderErrorPolicy::StopRendering
            }));
        setup(&mut app);

        while app.plugins_state() == PluginsState::Adding {
            bevy::tasks::tick_global_task_pools_on_main_thread();
        }
        app.finish();
        app.cleanup();

        Self {
            app,
            frames: 0,
            _lock: lock,
        }
    }

    /// The adapter the render world actually got (checked against the harness's choice).
    pub fn adapter_info(&self) -> wgpu::AdapterInfo {
        (*self.render_world().resource::<RenderAdapterInfo>().0).clone()
    }

    /// Frames stepped so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The render world (read-only).
    pub fn render_world(&self) -> &World {
        self.app.sub_app(RenderApp).world()
    }

    /// The render world, mutably.
    pub fn render_world_mut(&mut self) -> &mut World {
        self.app.sub_app_mut(RenderApp).world_mut()
    }

    /// Render errors (wgpu validation, out of memory, device lost) captured so far.
    pub fn render_errors(&self) -> &[String] {
        &self.app.world().resource::<CapturedRenderErrors>().0
    }

    /// Steps `n` frames of fixed simulated time and waits until the GPU has finished them.
    /// Panics on the first render error.
    pub fn step(&mut self, n: u32) {
        for _ in 0..n {
            self.app.update();
            self.frames += 1;
            self.wait_idle();
            let errors = self.render_errors();
            assert!(
                errors.is_empty(),
                "render error(s) in frame {}: {errors:#?}",
                self.frames
            );
        }
    }

    /// Steps until `ready` holds (checked after each step), at most `max_frames` frames: for
    /// what becomes ready asynchronously, such as shaders loaded by the asset server. Panics,
    /// naming `what`, when it never does.
    pub fn step_until(&mut self, what: &str, max_frames: u32, ready: impl Fn(&GpuApp) -> bool) {
        for _ in 0..max_frames {
            self.step(1);
            if ready(self) {
                return;
            }
        }
        panic!("{what}: not ready after {max_frames} frames");
    }

    /// Waits until the GPU has finished everything submitted so far.
    pub fn wait_idle(&self) {
        self.render_world()
            .resource::<RenderDevice>()
            .poll(PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .expect("GPU did not finish the frame");
    }

    /// Reads mip 0 of every layer of `image` back as `f32` (see [`Self::read_texture_mip`]).
    pub fn read_texture(&self, image: &Handle<Image>) -> TextureData {
        self.read_texture_mip(image, 0)
    }

    /// Reads one mip level of every layer of `image` back to the CPU (see
    /// [`bevy_ocean::readback::read_texture`]). Panics if the image is not on the GPU yet.
    pub fn read_texture_mip(&self, image: &Handle<Image>, mip: u32) -> TextureData {
        bevy_ocean::readback::read_texture(self.render_world(), image, mip)
            .unwrap_or_else(|e| panic!("readback: {e}"))
    }

    /// Reads an 8-bit colour image (a render target) as RGBA8, layer 0, mip 0. BGRA formats are
    /// swizzled to RGBA; sRGB formats are returned as stored (gamma-encoded), as a PNG holds them.
    pub fn read_rgba8(&self, image: &Handle<Image>) -> RgbaImage {
        let data = self.read_texture(image);
        assert!(
            matches!(
                data.format,
                TextureFormat::Rgba8Unorm
                    | TextureFormat::Rgba8UnormSrgb
                    | TextureFormat::Bgra8Unorm
                    | TextureFormat::Bgra8UnormSrgb
            ),
            "read_rgba8 needs an 8-bit RGBA/BGRA image, got {:?}",
            data.format
        );
        let pixels = data
            .layer(0)
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]].map(|v| (v * 255.0).round() as u8))
            .collect();
        RgbaImage {
            width: data.width,
            height: data.height,
            pixels,
        }
    }
}

/// An 8-bit RGBA image read back from a render target.
#[derive(Clone, Debug)]
pub struct RgbaImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major pixels.
    pub pixels: Vec<[u8; 4]>,
}

impl RgbaImage {
    /// Pixel (x, y).
    pub fn get(&self, x: u32, y: u32) -> [u8; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Mean of each channel over the image, 0..=255.
    pub fn mean(&self) -> [f64; 4] {
        let mut sum = [0.0; 4];
        for p in &self.pixels {
            for c in 0..4 {
                sum[c] += f64::from(p[c]);
            }
        }
        sum.map(|s| s / self.pixels.len() as f64)
    }

    /// Writes the image as a PNG (for golden images and for looking at failures).
    pub fn save_png(&self, path: impl AsRef<std::path::Path>) {
        let path = path.as_ref();
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).expect("create the PNG's folder");
        }
        let flat: Vec<u8> = self.pixels.iter().flatten().copied().collect();
        image::save_buffer(
            path,
            &flat,
            self.width,
            self.height,
            image::ExtendedColorType::Rgba8,
        )
        .unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
    }
}
