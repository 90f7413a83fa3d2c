//! The ocean demo: the sea to the horizon under Bevy's atmosphere, a pan-orbit camera, and the
//! live panel of `OceanEguiPlugin` over every parameter, with a scene window for the time of
//! day, bloom, tonemapping, fog and exposure.
//!
//! `cargo run --release --example demo [-- --size 1280x720]` opens a window ("bevy_ocean demo",
//! 1280×720 logical pixels unless `--size` says otherwise; resizable, and it may be minimised).
//! Camera: left drag orbits, right or middle drag pans, the wheel or a pinch zooms; keys: arrows
//! or A/D/W/S orbit, Q/E zoom, I/J/K/L pan; Esc quits; F1 hides the panel. `scripts/test-window`
//! drives this window under Xvfb as a person would.
//!
//! `cargo run --release --example demo -- --frames 120 --screenshot demo.png [--size 1280x720]
//! [--preset storm] [--sky atmosphere|gradient|PATH] [--quality low|medium|high|ultra]
//! [--budget MS] [--no-ocean]` renders 120 frames headless, panel included, and writes the last
//! one.
//!
//! `--no-ocean` draws the same scene without the ocean, as a baseline to measure the ocean
//! against: the camera, the sky of `--sky` (through bevy_ocean's sky plugin alone, so it is set
//! up exactly as with the ocean), the sun with its shadows, exposure, tonemapping, bloom and
//! fog, egui with the Scene window and the diagnostics the Ocean panel adds; no simulation,
//! surface, material, wave queries or Ocean panel (`--preset`, `--quality` and `--budget` then
//! have no effect).

use std::{f32::consts::PI, path::PathBuf};

use bevy::{
    camera::{Exposure, RenderTarget},
    core_pipeline::tonemapping::Tonemapping,
    diagnostic::FrameTimeDiagnosticsPlugin,
    input::{
        gestures::PinchGesture,
        mouse::{AccumulatedMouseMotion, AccumulatedMouseScroll, MouseScrollUnit},
    },
    light::light_consts::lux,
    math::DVec2,
    pbr::{DistanceFog, FogFalloff},
    post_process::bloom::Bloom,
    prelude::*,
    render::diagnostic::RenderDiagnosticsPlugin,
};
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui, input::EguiWantsInput};
use bevy_ocean::{
    headless,
    prelude::*,
    settings::PRESETS,
    sky::{OceanSkyPlugin, equirectangular_image, load_sky_image},
};

/// The command line.
#[derive(Clone, Debug)]
pub struct Options {
    /// Frames to render headless (None: open a window).
    pub frames: Option<u32>,
    /// Where the headless run writes its last frame (PNG).
    pub screenshot: Option<PathBuf>,
    /// Size of the window (logical pixels) or of the headless image (pixels).
    pub size: UVec2,
    /// A preset to start from (one of `PRESETS`).
    pub preset: Option<String>,
    /// The sky.
    pub sky: SkyChoice,
    /// A quality level, or automatic quality within a GPU budget (`--quality`, `--budget`).
    pub quality: Option<OceanQualityController>,
    /// The scene without the ocean (`--no-ocean`): the baseline.
    pub no_ocean: bool,
}

/// The sky the demo starts with (`--sky`).
#[derive(Clone, Debug, PartialEq)]
pub enum SkyChoice {
    /// Bevy's atmosphere (`atmosphere`, the default).
    Atmosphere,
    /// A procedural gradient sky with a sun disc, as an equirectangular image (`gradient`).
    Gradient,
    /// An equirectangular EXR/HDR file.
    Image(PathBuf),
}

/// Parses the arguments after the program name; errors are one line.
pub fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Options, String> {
    let mut options = Options {
        frames: None,
        screenshot: None,
        size: UVec2::new(1280, 720),
        preset: None,
        sky: SkyChoice::Atmosphere,
        quality: None,
        no_ocean: false,
    };
    while let Some(arg) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        match arg.as_str() {
            "--frames" => {
                let v = value("--frames")?;
                let frames: u32 = v
                    .parse()
                    .map_err(|_| format!("--frames {v}: not a whole number"))?;
                if frames == 0 {
                    return Err("--frames must be at least 1".into());
                }
                options.frames = Some(frames);
            }
            "--screenshot" => options.screenshot = Some(value("--screenshot")?.into()),
            "--size" => {
                let v = value("--size")?;
                let size = v
                    .split_once('x')
                    .and_then(|(w, h)| Some(UVec2::new(w.parse().ok()?, h.parse().ok()?)))
                    .filter(|s| (16..=8192).contains(&s.x) && (16..=8192).contains(&s.y))
                    .ok_or(format!(
                        "--size {v}: expected WIDTHxHEIGHT, each 16 to 8192"
                    ))?;
                options.size = size;
            }
            "--preset" => {
                let v = value("--preset")?;
                if !PRESETS.contains(&v.as_str()) {
                    return Err(format!(
                        "--preset {v}: unknown (one of {})",
                        PRESETS.join(", ")
                    ));
                }
                options.preset = Some(v);
            }
            "--quality" => {
                let v = value("--quality")?;
                let level = OceanQuality::ALL
                    .into_iter()
                    .find(|l| format!("{l:?}").eq_ignore_ascii_case(&v))
                    .ok_or(format!(
                        "--quality {v}: expected low, medium, high or ultra"
                    ))?;
                let budget = options
                    .quality
                    .as_ref()
                    .filter(|q| q.enabled)
                    .map(|q| q.budget_ms);
                options.quality = Some(match budget {
                    Some(budget) => OceanQualityController::automatic(level, budget),
                    None => OceanQualityController::fixed(level),
                });
            }
            "--budget" => {
                let v = value("--budget")?;
                let budget: f32 = v
                    .parse()
                    .ok()
                    .filter(|b: &f32| (0.01..=100.0).contains(b))
                    .ok_or(format!(
                        "--budget {v}: expected milliseconds in [0.01, 100]"
                    ))?;
                let level = options
                    .quality
                    .as_ref()
                    .map_or(OceanQuality::High, |q| q.level);
                options.quality = Some(OceanQualityController::automatic(level, budget));
            }
            "--no-ocean" => options.no_ocean = true,
            "--sky" => {
                options.sky = match value("--sky")?.as_str() {
                    "atmosphere" => SkyChoice::Atmosphere,
                    "gradient" => SkyChoice::Gradient,
                    path => {
                        let path = PathBuf::from(path);
                        if !path.is_file() {
                            return Err(format!(
                                "--sky {}: not atmosphere, gradient or an existing EXR/HDR file",
                                path.display()
                            ));
                        }
                        SkyChoice::Image(path)
                    }
                };
            }
            other => {
                return Err(format!(
                    "unknown argument {other} (use --frames N --screenshot PATH --size WxH \
                     --preset NAME --sky atmosphere|gradient|PATH --quality LEVEL --budget MS \
                     --no-ocean)"
                ));
            }
        }
    }
    match (options.frames, &options.screenshot) {
        (Some(_), None) => Err("--frames needs --screenshot PATH".into()),
        (None, Some(_)) => {
            options.frames = Some(120);
            Ok(options)
        }
        _ => Ok(options),
    }
}

fn main() -> std::process::ExitCode {
    let options = match parse_args(std::env::args().skip(1)) {
        Ok(options) => options,
        Err(message) => {
            eprintln!("demo: {message}");
            return std::process::ExitCode::from(2);
        }
    };
    let mut app = build_app(&options);
    if options.frames.is_none() {
        app.run();
        return std::process::ExitCode::SUCCESS;
    }
    match run_headless(&mut app, &options) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("demo: {message}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The demo's app: a window, or (with `--frames`) an image target stepped by hand.
pub fn build_app(options: &Options) -> App {
    let mut app = App::new();
    if options.frames.is_some() {
        // A steady 60 frames per simulated second, whatever the machine.
        headless::add_headless_plugins(&mut app, 1.0 / 60.0);
        headless::add_screenshot_target(&mut app, options.size);
    } else {
        app.add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_ocean demo".into(),
                // Logical pixels (Bevy scales them by the monitor's scale factor).
                resolution: options.size.into(),
                ..default()
            }),
            ..default()
        }));
    }
    let settings = options
        .preset
        .as_deref()
        .and_then(OceanSettings::preset)
        .unwrap_or_default();
    let sky = start_sky(
        &options.sky,
        &mut app.world_mut().resource_mut::<Assets<Image>>(),
    );
    let sky = sky.unwrap_or_else(|e| {
        error!("demo: {e}; using the atmosphere");
        OceanSky::Atmosphere
    });
    if options.no_ocean {
        // The baseline: the sky exactly as the ocean's plugin sets it up (its own small
        // plugin), egui for the Scene window, and the diagnostics the Ocean panel would add.
        app.add_plugins((
            OceanSkyPlugin,
            EguiPlugin::default(),
            FrameTimeDiagnosticsPlugin::default(),
            RenderDiagnosticsPlugin,
        ));
    } else {
        if let Some(quality) = &options.quality {
            app.insert_resource(quality.clone());
        }
        app.insert_resource(settings)
            .add_plugins((OceanPlugin, OceanEguiPlugin));
    }
    app.insert_resource(StartSky(sky))
        .init_resource::<Scene>()
        .add_systems(Startup, setup)
        .add_systems(Update, (pan_orbit_camera, quit_on_escape))
        .add_systems(EguiPrimaryContextPass, scene_window)
        .add_systems(PostUpdate, apply_scene);
    app
}

/// Runs the frames and writes the last one as a PNG.
pub fn run_headless(app: &mut App, options: &Options) -> Result<(), String> {
    headless::finish(app);
    let frames = options.frames.unwrap_or(120);
    let start = std::time::Instant::now();
    let mut timed_from = None;
    for frame in 0..frames {
        // The first half warms up (pipelines, environment maps); the second half is timed.
        if frame == frames / 2 {
            timed_from = Some((std::time::Instant::now(), frame));
        }
        app.update();
    }
    if let Some((from, frame)) = timed_from {
        let per_frame = from.elapsed().as_secs_f64() * 1e3 / f64::from(frames - frame);
        let gpu = app
            .world()
            .get_resource::<bevy::diagnostic::DiagnosticsStore>()
            .and_then(bevy_ocean::quality::ocean_gpu_time_ms);
        let ocean = app.world().get_resource::<OceanSettings>().map_or(
            "no ocean".to_string(),
            |settings| {
                format!(
                    "ocean GPU time {}; N = {}, {} cascade(s)",
                    gpu.map_or("not measured".into(), |ms| format!("{:.1} µs", ms * 1e3)),
                    settings.fft_size,
                    settings.cascades.len(),
                )
            },
        );
        println!(
            "{} frames in {:.1} s; last {} frames {per_frame:.2} ms each (wall, CPU+GPU, no \
             vsync); {ocean}",
            frames,
            start.elapsed().as_secs_f64(),
            frames - frame,
        );
    }
    let path = options.screenshot.as_ref().ok_or("no --screenshot path")?;
    headless::save_screenshot(app, path)?;
    println!("wrote {}", path.display());
    Ok(())
}

/// The scene around the ocean, edited in the "Scene" window.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Scene {
    /// Local solar time, hours, in [4.5, 19.5] (sunrise about 6, sunset about 18).
    pub time_of_day: f32,
    /// Highest sun elevation (at noon), degrees, in [5, 90].
    pub noon_elevation: f32,
    /// Camera exposure, EV100, in [8, 16].
    pub exposure: f32,
    /// The tonemapper.
    pub tonemapping: Tonemapping,
    /// Bloom on.
    pub bloom: bool,
    /// Bloom intensity, in [0, 1].
    pub bloom_intensity: f32,
    /// Distance fog on.
    pub fog: bool,
    /// Fog visibility (distance at which contrast falls to 5 %), m, in [100, 1 000 000].
    pub fog_visibility: f32,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            time_of_day: 16.5,
            noon_elevation: 60.0,
            exposure: 13.0,
            tonemapping: Tonemapping::AgX,
            bloom: true,
            bloom_intensity: 0.15,
            fog: true,
            fog_visibility: 60_000.0,
        }
    }
}

impl Scene {
    /// Direction toward the sun: it rises in the east (+X), culminates in the south (−Z) at
    /// `noon_elevation` and sets in the west, below the horizon outside 6–18 h.
    pub fn sun_direction(&self) -> Vec3 {
        let hour_angle = (self.time_of_day - 12.0) / 12.0 * PI;
        let elevation = (self.noon_elevation.to_radians().sin() * hour_angle.cos()).asin();
        let azimuth = hour_angle; // 0 at noon (south), −π/2 in the morning (east).
        Vec3::new(
            -azimuth.sin() * elevation.cos(),
            elevation.sin(),
            -azimuth.cos() * elevation.cos(),
        )
        .normalize()
    }
}

/// The orbit camera's state: it looks at `focus` from `radius` metres at `yaw`/`pitch`.
#[derive(Component, Clone, Copy, Debug)]
pub struct PanOrbit {
    /// The point looked at, m.
    pub focus: Vec3,
    /// Distance from the focus, m, in [2, 20 000].
    pub radius: f32,
    /// Rotation about +Y, rad.
    pub yaw: f32,
    /// Angle below the horizontal of the view, rad, in [−0.2, 1.5].
    pub pitch: f32,
}

impl PanOrbit {
    fn transform(&self) -> Transform {
        let rotation = Quat::from_euler(EulerRot::YXZ, self.yaw, -self.pitch, 0.0);
        let eye = self.focus + rotation * Vec3::new(0.0, 0.0, self.radius);
        Transform::from_translation(eye).looking_at(self.focus, Vec3::Y)
    }
}

/// The sun.
#[derive(Component)]
struct Sun;

/// The sky chosen on the command line.
#[derive(Resource)]
struct StartSky(OceanSky);

/// The sky of `--sky`, or an error for an unreadable image.
fn start_sky(choice: &SkyChoice, images: &mut Assets<Image>) -> Result<OceanSky, String> {
    Ok(match choice {
        SkyChoice::Atmosphere => OceanSky::Atmosphere,
        SkyChoice::Gradient => OceanSky::Equirectangular {
            image: images.add(gradient_sky(Scene::default().sun_direction())),
            brightness: 4000.0,
        },
        SkyChoice::Image(path) => OceanSky::Equirectangular {
            image: images.add(load_sky_image(path)?),
            brightness: 1000.0,
        },
    })
}

/// A clear blue sky brightening toward the horizon, with a sun disc toward `sun`.
fn gradient_sky(sun: Vec3) -> Image {
    equirectangular_image(512, 256, |d| {
        let up = d.y.max(0.0);
        let sky = Vec3::new(0.25, 0.45, 0.95).lerp(Vec3::new(0.75, 0.82, 0.92), (1.0 - up).powi(5));
        let disc = if d.dot(sun) > 0.9995 { 2000.0 } else { 0.0 };
        let below = if d.y < 0.0 { 0.3 } else { 1.0 };
        sky * below + Vec3::splat(disc)
    })
}

fn setup(
    mut commands: Commands,
    headless: Option<Res<headless::OceanScreenshotTarget>>,
    scene: Res<Scene>,
    sky: Res<StartSky>,
    ocean: Option<Res<OceanSea>>,
) {
    // Without `OceanPlugin` (`--no-ocean`) there is no sea to draw.
    if ocean.is_some() {
        commands.spawn(OceanSurface::default());
    }
    let orbit = PanOrbit {
        focus: Vec3::new(0.0, 0.0, 0.0),
        radius: 30.0,
        yaw: 0.6,
        pitch: 0.12,
    };
    debug!("camera orbit radius {:.2} m", orbit.radius);
    let mut camera = commands.spawn((
        Camera3d::default(),
        OceanCamera,
        sky.0.clone(),
        Exposure {
            ev100: scene.exposure,
        },
        scene.tonemapping,
        Bloom::NATURAL,
        orbit.transform(),
        orbit,
    ));
    if let Some(headless) = headless {
        camera.insert(RenderTarget::Image(headless.0.clone().into()));
    }
    commands.spawn((
        Sun,
        DirectionalLight {
            illuminance: lux::RAW_SUNLIGHT,
            shadow_maps_enabled: true,
            ..default()
        },
        Transform::default().looking_to(-scene.sun_direction(), Vec3::Y),
    ));
}

/// Orbit, pan and zoom from the mouse, touch pinch and keyboard, unless egui has the input;
/// the eye stays above the water under it.
#[expect(
    clippy::too_many_arguments,
    reason = "the camera reads every input device and the water under it"
)]
fn pan_orbit_camera(
    mut cameras: Query<(&mut PanOrbit, &mut Transform)>,
    buttons: Res<ButtonInput<MouseButton>>,
    keys: Res<ButtonInput<KeyCode>>,
    motion: Res<AccumulatedMouseMotion>,
    scroll: Res<AccumulatedMouseScroll>,
    mut pinch: MessageReader<PinchGesture>,
    egui_input: Option<Res<EguiWantsInput>>,
    time: Res<Time>,
    mut waves: Option<ResMut<OceanWaves>>,
) {
    let pointer_free = egui_input
        .as_ref()
        .is_none_or(|e| !e.wants_any_pointer_input());
    let keys_free = egui_input
        .as_ref()
        .is_none_or(|e| !e.wants_any_keyboard_input());
    let dt = time.delta_secs();
    let pinched: f32 = pinch.read().map(|p| p.0).sum();
    for (mut orbit, mut transform) in &mut cameras {
        let mut orbit_delta = Vec2::ZERO;
        let mut pan_delta = Vec2::ZERO;
        let mut zoom = 0.0;
        if pointer_free {
            if buttons.pressed(MouseButton::Left) {
                orbit_delta += motion.delta * 0.005;
            }
            if buttons.pressed(MouseButton::Right) || buttons.pressed(MouseButton::Middle) {
                pan_delta += motion.delta;
            }
            zoom -= match scroll.unit {
                MouseScrollUnit::Line => scroll.delta.y * 0.1,
                MouseScrollUnit::Pixel => scroll.delta.y * 0.002,
            };
            zoom -= pinched;
        }
        if keys_free {
            let axis = |neg: &[KeyCode], pos: &[KeyCode]| {
                let down = |ks: &[KeyCode]| ks.iter().any(|k| keys.pressed(*k));
                f32::from(down(pos)) - f32::from(down(neg))
            };
            orbit_delta += Vec2::new(
                axis(
                    &[KeyCode::ArrowLeft, KeyCode::KeyA],
                    &[KeyCode::ArrowRight, KeyCode::KeyD],
                ),
                axis(
                    &[KeyCode::ArrowUp, KeyCode::KeyW],
                    &[KeyCode::ArrowDown, KeyCode::KeyS],
                ),
            ) * (1.5 * dt);
            zoom += axis(&[KeyCode::KeyQ], &[KeyCode::KeyE]) * 1.5 * dt;
            pan_delta += Vec2::new(
                axis(&[KeyCode::KeyJ], &[KeyCode::KeyL]),
                axis(&[KeyCode::KeyI], &[KeyCode::KeyK]),
            ) * (400.0 * dt);
        }
        orbit.yaw -= orbit_delta.x;
        orbit.pitch = (orbit.pitch + orbit_delta.y).clamp(-0.2, 1.5);
        let radius = (orbit.radius * (1.0 + zoom).clamp(0.5, 2.0)).clamp(2.0, 20_000.0);
        if radius != orbit.radius {
            // What scripts/test-window reads to check the zoom (RUST_LOG=demo=debug).
            debug!("camera orbit radius {radius:.2} m");
            orbit.radius = radius;
        }
        // Pan in the horizontal plane, faster when far.
        let right = Vec3::new(orbit.yaw.cos(), 0.0, -orbit.yaw.sin());
        let forward = Vec3::new(-orbit.yaw.sin(), 0.0, -orbit.yaw.cos());
        let scale = orbit.radius * 0.002;
        orbit.focus += (-pan_delta.x * right + pan_delta.y * forward) * scale;
        let mut next = orbit.transform();
        // Above the water: sample the sea under the eye only when it is close to it (without
        // the ocean, a flat sea at y = 0).
        let eye = next.translation;
        if eye.y < 40.0 {
            let water = waves.as_mut().map_or(0.0, |waves| {
                waves
                    .sample(DVec2::new(f64::from(eye.x), f64::from(eye.z)))
                    .height as f32
            });
            let floor = water + 1.0;
            if eye.y < floor {
                // Raise the eye (the orbit's pitch follows, so it stays consistent).
                let lift = floor - orbit.focus.y;
                orbit.pitch = (lift / orbit.radius)
                    .clamp(-1.0, 1.0)
                    .asin()
                    .max(orbit.pitch);
                next = orbit.transform();
                next.translation.y = next.translation.y.max(floor);
            }
        }
        *transform = next;
    }
}

fn quit_on_escape(
    keys: Res<ButtonInput<KeyCode>>,
    egui_input: Option<Res<EguiWantsInput>>,
    mut exit: MessageWriter<AppExit>,
) {
    let keys_free = egui_input.is_none_or(|e| !e.wants_any_keyboard_input());
    if keys_free && keys.just_pressed(KeyCode::Escape) {
        exit.write(AppExit::Success);
    }
}

/// The "Scene" window.
fn scene_window(mut contexts: EguiContexts, mut scene: ResMut<Scene>) -> Result {
    let ctx = contexts.ctx_mut()?;
    let mut edited = scene.clone();
    egui::Window::new("Scene")
        .default_open(false)
        .anchor(egui::Align2::RIGHT_TOP, [-8.0, 8.0])
        .show(ctx, |ui| {
            ui.add(
                egui::Slider::new(&mut edited.time_of_day, 4.5..=19.5)
                    .text("time of day")
                    .suffix(" h"),
            );
            ui.add(
                egui::Slider::new(&mut edited.noon_elevation, 5.0..=90.0)
                    .text("noon sun elevation")
                    .suffix("°"),
            );
            ui.add(
                egui::Slider::new(&mut edited.exposure, 8.0..=16.0)
                    .text("exposure")
                    .suffix(" EV100"),
            );
            egui::ComboBox::from_label("tonemapping")
                .selected_text(format!("{:?}", edited.tonemapping))
                .show_ui(ui, |ui| {
                    for t in [
                        Tonemapping::None,
                        Tonemapping::Reinhard,
                        Tonemapping::ReinhardLuminance,
                        Tonemapping::AcesFitted,
                        Tonemapping::AgX,
                        Tonemapping::SomewhatBoringDisplayTransform,
                        Tonemapping::TonyMcMapface,
                        Tonemapping::BlenderFilmic,
                        Tonemapping::KhronosPbrNeutral,
                    ] {
                        ui.selectable_value(&mut edited.tonemapping, t, format!("{t:?}"));
                    }
                });
            ui.horizontal(|ui| {
                ui.checkbox(&mut edited.bloom, "bloom");
                ui.add_enabled(
                    edited.bloom,
                    egui::Slider::new(&mut edited.bloom_intensity, 0.0..=1.0),
                );
            });
            ui.horizontal(|ui| {
                ui.checkbox(&mut edited.fog, "fog");
                ui.add_enabled(
                    edited.fog,
                    egui::Slider::new(&mut edited.fog_visibility, 100.0..=1.0e6)
                        .suffix(" m")
                        .logarithmic(true),
                );
            });
        });
    if edited != *scene {
        *scene = edited;
    }
    Ok(())
}

/// Applies the scene to the sun and the cameras when it changes.
fn apply_scene(
    scene: Res<Scene>,
    mut commands: Commands,
    mut suns: Query<&mut Transform, With<Sun>>,
    mut cameras: Query<(Entity, &mut Exposure, &mut Tonemapping), With<PanOrbit>>,
) {
    if !scene.is_changed() {
        return;
    }
    for mut sun in &mut suns {
        *sun = Transform::default().looking_to(-scene.sun_direction(), Vec3::Y);
    }
    for (entity, mut exposure, mut tonemapping) in &mut cameras {
        exposure.ev100 = scene.exposure;
        *tonemapping = scene.tonemapping;
        let mut camera = commands.entity(entity);
        if scene.bloom {
            camera.insert(Bloom {
                intensity: scene.bloom_intensity,
                ..Bloom::NATURAL
            });
        } else {
            camera.remove::<Bloom>();
        }
        if scene.fog {
            camera.insert(DistanceFog {
                color: Color::srgb(0.62, 0.70, 0.80),
                falloff: FogFalloff::from_visibility(scene.fog_visibility),
                ..default()
            });
        } else {
            camera.remove::<DistanceFog>();
        }
    }
}

#[cfg(test)]
mod tests {
    //! The demo's arguments, its sun, and its app (scene, camera, `OceanEguiPlugin` panel) run
    //! headless for some frames, also without the ocean (`--no-ocean`, the baseline), and at
    //! ultra quality with wave queries under a watchdog (this example is a test target:
    //! `cargo test --example demo`).

    use super::*;
    use bevy_ocean::{gui::OceanEguiState, settings::OceanSettings};

    /// Frames in which `OceanSettings` was marked changed.
    #[derive(Resource, Default)]
    struct SettingsChanges(u32);

    fn count_settings_changes(settings: Res<OceanSettings>, mut changes: ResMut<SettingsChanges>) {
        if settings.is_changed() {
            changes.0 += 1;
        }
    }

    #[test]
    fn the_sun_rises_culminates_and_sets() {
        let at = |hour: f32| {
            Scene {
                time_of_day: hour,
                ..default()
            }
            .sun_direction()
        };
        let noon = at(12.0);
        assert!((noon.y.asin().to_degrees() - Scene::default().noon_elevation).abs() < 1e-3);
        assert!(
            noon.z < 0.0 && noon.x.abs() < 1e-5,
            "noon sun due south (-Z): {noon}"
        );
        assert!(
            at(6.0).y.abs() < 1e-5 && at(6.0).x > 0.99,
            "sunrise in the east: {}",
            at(6.0)
        );
        assert!(
            at(18.0).y.abs() < 1e-5 && at(18.0).x < -0.99,
            "sunset in the west: {}",
            at(18.0)
        );
        assert!(at(5.0).y < 0.0 && at(19.0).y < 0.0);
        for hour in [4.5, 9.0, 16.5, 19.5] {
            assert!((at(hour).length() - 1.0).abs() < 1e-5);
        }
    }

    fn args(list: &[&str]) -> Result<Options, String> {
        parse_args(list.iter().map(std::string::ToString::to_string))
    }

    #[test]
    fn bad_arguments_give_one_line_errors() {
        for (list, expected) in [
            (
                &["--frames", "x", "--screenshot", "a.png"][..],
                "--frames x: not a whole number",
            ),
            (
                &["--frames", "0", "--screenshot", "a.png"],
                "--frames must be at least 1",
            ),
            (&["--frames", "3"], "--frames needs --screenshot PATH"),
            (
                &["--size", "12x9000"],
                "--size 12x9000: expected WIDTHxHEIGHT",
            ),
            (&["--size", "wide"], "--size wide: expected WIDTHxHEIGHT"),
            (&["--preset", "hurricane"], "--preset hurricane: unknown"),
            (
                &["--sky", "/nonexistent.exr"],
                "--sky /nonexistent.exr: not atmosphere",
            ),
            (&["--screenshot"], "--screenshot needs a value"),
            (&["--bogus"], "unknown argument --bogus"),
            (&["--quality", "insane"], "--quality insane: expected low"),
            (&["--budget", "0"], "--budget 0: expected milliseconds"),
        ] {
            let error = args(list)
                .err()
                .unwrap_or_else(|| panic!("{list:?} was accepted"));
            assert!(error.starts_with(expected), "{list:?}: {error}");
            assert!(!error.contains('\n'), "{list:?}: not one line: {error}");
        }
        let options = args(&[
            "--screenshot",
            "a.png",
            "--size",
            "640x360",
            "--preset",
            "storm",
        ])
        .unwrap();
        assert_eq!(options.frames, Some(120));
        assert_eq!(options.size, UVec2::new(640, 360));
        assert_eq!(options.preset.as_deref(), Some("storm"));
        assert_eq!(args(&[]).unwrap().sky, SkyChoice::Atmosphere);
        let quality = args(&["--quality", "low", "--budget", "0.3"])
            .unwrap()
            .quality
            .unwrap();
        assert!(quality.enabled && quality.budget_ms == 0.3);
        assert_eq!(quality.level, bevy_ocean::quality::OceanQuality::Low);
        let fixed = args(&["--quality", "Ultra"]).unwrap().quality.unwrap();
        assert!(!fixed.enabled);
        assert!(!args(&[]).unwrap().no_ocean);
        let baseline = args(&["--no-ocean", "--sky", "gradient"]).unwrap();
        assert!(baseline.no_ocean && baseline.sky == SkyChoice::Gradient);
    }

    /// Runs the demo headless; returns the screenshot's RGBA8 pixels.
    fn run(panel: bool, name: &str) -> (image::RgbaImage, std::path::PathBuf) {
        let path =
            std::env::temp_dir().join(format!("bevy_ocean_demo_{name}_{}.png", std::process::id()));
        // The gradient sky: Bevy's atmosphere crashes lavapipe (see the README).
        let options = args(&[
            "--frames",
            "8",
            "--screenshot",
            path.to_str().unwrap(),
            "--size",
            "480x270",
            "--sky",
            "gradient",
            "--preset",
            "moderate_breeze",
        ])
        .unwrap();
        let mut app = build_app(&options);
        app.world_mut().resource_mut::<OceanEguiState>().open = panel;
        app.init_resource::<SettingsChanges>()
            .add_systems(Last, count_settings_changes);
        run_headless(&mut app, &options).unwrap();
        // An open panel does not touch the settings (the first frame sees them inserted).
        let changes = app.world().resource::<SettingsChanges>().0;
        assert_eq!(changes, 1, "OceanSettings changed in {changes} frames");
        let image = image::open(&path).expect("the screenshot").to_rgba8();
        (image, path)
    }

    #[test]
    fn the_demo_runs_headless_with_its_panel() {
        let (with_panel, path) = run(true, "panel");
        let (without, _) = run(false, "bare");
        assert_eq!(with_panel.dimensions(), (480, 270));
        // The scene: sea below, sky above, not one colour.
        let luma = |p: &image::Rgba<u8>| {
            0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
        };
        let column: Vec<f64> = (0..270).map(|y| luma(without.get_pixel(470, y))).collect();
        let spread = column.iter().copied().fold(f64::MIN, f64::max)
            - column.iter().copied().fold(f64::MAX, f64::min);
        assert!(spread > 20.0, "the scene is flat: luma spread {spread}");
        // The panel (top left, the egui window) changes what is drawn there, and only there.
        let region = |image: &image::RgbaImage, x0: u32, x1: u32| {
            let mut sum = 0.0;
            for y in 40..200 {
                for x in x0..x1 {
                    sum += (luma(image.get_pixel(x, y)) - luma(without.get_pixel(x, y))).abs();
                }
            }
            sum / f64::from((x1 - x0) * 160)
        };
        let inside = region(&with_panel, 40, 300);
        assert!(
            inside > 10.0,
            "no panel drawn: mean difference {inside:.1} ({})",
            path.display()
        );
        let _ = std::fs::remove_file(&path);
    }

    /// The baseline scene: sky, sun, camera, egui with the Scene window; nothing of the ocean
    /// but its sky plugin.
    #[test]
    fn the_demo_runs_without_the_ocean() {
        let path = std::env::temp_dir().join(format!(
            "bevy_ocean_demo_no_ocean_{}.png",
            std::process::id()
        ));
        let options = args(&[
            "--frames",
            "4",
            "--screenshot",
            path.to_str().unwrap(),
            "--size",
            "160x90",
            "--sky",
            "gradient",
            "--no-ocean",
        ])
        .unwrap();
        let mut app = build_app(&options);
        run_headless(&mut app, &options).unwrap();
        let world = app.world_mut();
        assert!(world.get_resource::<OceanSettings>().is_none());
        assert!(world.get_resource::<OceanWaves>().is_none());
        assert_eq!(world.query::<&OceanSurface>().iter(world).count(), 0);
        // The scene is there: the sky (with its cubemap once loaded), the sun, fog and bloom.
        let mut cameras = world.query::<(&OceanSky, Has<DistanceFog>, Has<Bloom>)>();
        let (sky, fog, bloom) = cameras.single(world).unwrap();
        assert!(matches!(sky, OceanSky::Equirectangular { .. }) && fog && bloom);
        assert_eq!(world.query::<&Sun>().iter(world).count(), 1);
        let image = image::open(&path).expect("the screenshot").to_rgba8();
        let luma: Vec<f64> = (0..90)
            .map(|y| {
                let p = image.get_pixel(80, y);
                0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2])
            })
            .collect();
        let spread = luma.iter().copied().fold(f64::MIN, f64::max)
            - luma.iter().copied().fold(f64::MAX, f64::min);
        assert!(spread > 10.0, "the baseline is flat: luma spread {spread}");
        let _ = std::fs::remove_file(&path);
    }

    /// Ultra quality (512², the default's three cascades) with the camera sampling the waves
    /// every frame, three apps one after another: every frame finishes, the background queries
    /// answer, and a watchdog fails the test binary if a run hangs instead of letting CI wait
    /// forever (the queries once blocked a frame on Bevy's task pools).
    #[test]
    fn ultra_quality_with_wave_queries_runs_repeatedly_within_a_time_limit() {
        use std::sync::{
            Arc,
            atomic::{AtomicU32, Ordering},
            mpsc,
        };
        // Lavapipe renders an ultra frame in about a second on two cores; a hung run never ends.
        const LIMIT: std::time::Duration = std::time::Duration::from_secs(900);
        const RUNS: u32 = 3;
        const FRAMES: u32 = 15;
        let progress = Arc::new(AtomicU32::new(0));
        let (done, finished) = mpsc::channel::<()>();
        let watched = Arc::clone(&progress);
        let watchdog = std::thread::spawn(move || {
            if finished.recv_timeout(LIMIT) == Err(mpsc::RecvTimeoutError::Timeout) {
                let frame = watched.load(Ordering::SeqCst);
                eprintln!(
                    "ultra_quality_with_wave_queries: not done after {LIMIT:?} (run {}, frame {}): \
                     a frame hangs",
                    frame / 1000,
                    frame % 1000
                );
                std::process::abort();
            }
        });
        for run in 0..RUNS {
            let path = std::env::temp_dir().join(format!(
                "bevy_ocean_demo_ultra_{run}_{}.png",
                std::process::id()
            ));
            let options = args(&[
                "--frames",
                &FRAMES.to_string(),
                "--screenshot",
                path.to_str().unwrap(),
                "--size",
                "64x36",
                "--sky",
                "gradient",
                "--quality",
                "ultra",
            ])
            .unwrap();
            let mut app = build_app(&options);
            let counter = Arc::clone(&progress);
            app.add_systems(Last, move || {
                counter.fetch_add(1, Ordering::SeqCst);
            });
            progress.store(run * 1000, Ordering::SeqCst);
            let start = std::time::Instant::now();
            run_headless(&mut app, &options).unwrap();
            println!(
                "run {run}: {FRAMES} frames in {:.1} s",
                start.elapsed().as_secs_f64()
            );
            let world = app.world();
            let settings = world.resource::<OceanSettings>();
            // Ultra: 512², and up to four cascades of the user's (the default's three).
            let cascades = OceanSettings::default().cascades.len();
            assert_eq!(
                (settings.fft_size, settings.cascades.len()),
                (512, cascades)
            );
            // The camera (3.6 m above the sea) sampled every frame, and the background
            // evaluation answered.
            let waves = world.resource::<OceanWaves>();
            assert!(waves.is_evaluating(), "run {run}: the queries stopped");
            assert!(
                waves.fields().is_some() && waves.stats().evaluations > 0,
                "run {run}: no fields evaluated in {FRAMES} frames"
            );
            assert_eq!(progress.load(Ordering::SeqCst), run * 1000 + FRAMES);
            let _ = std::fs::remove_file(&path);
        }
        drop(done);
        watchdog.join().unwrap();
    }
}
