//! The live parameter panel: [`OceanEguiPlugin`] (feature `egui`, on by default).
//!
//! Takes the app's [`OceanSettings`], the [`OceanMaterial`] of every [`OceanSurface`], the
//! [`OceanSky`] of the cameras, Bevy's diagnostics and the simulation's outputs, and produces an
//! egui window that edits all of them live and reads out what the ocean costs and what sea it
//! simulates:
//!
//! - **Performance**: frame rate and time; the GPU time of every ocean pass (Bevy's
//!   `RenderDiagnosticsPlugin` with timestamp queries, where the adapter has them).
//! - **Sea state**: significant wave height (simulated and of the full spectrum), peak period
//!   and wavelength, Beaufort number; N, the cascades, their tiles and wavelength bands.
//! - **Presets**: the shipped presets (`assets/ocean/*.ron`, compiled in), reset, load and save
//!   settings as RON files.
//! - Every field of [`OceanSettings`] (wind and waves, simulation, cascades on/off, foam) and of
//!   [`OceanMaterial`] (sliders with input boxes and units, checkboxes, colour pickers).
//! - **Quality**: the level ([`OceanQuality`]), and the automatic controller with its GPU-time
//!   budget ([`OceanQualityController`]).
//! - **Sky**: Bevy's atmosphere or an EXR/HDR image loaded from a path at run time.
//! - **Debug**: the material's debug views, and any output texture of any cascade or its
//!   initial spectrum ([`crate::debug_texture`]) drawn in the panel.
//!
//! Widgets edit copies: a resource or asset is written (and marked changed) only when a value
//! really changed, so an open panel costs the simulation nothing. Values the widgets cannot
//! reach are validated by the plugin as everywhere else. F1 shows or hides the window.

use std::path::PathBuf;

use bevy::{
    diagnostic::{DiagnosticsStore, FrameTimeDiagnosticsPlugin},
    prelude::*,
    render::diagnostic::RenderDiagnosticsPlugin,
    time::TimeUpdateStrategy,
};
use bevy_egui::{
    EguiContexts, EguiPlugin, EguiPrimaryContextPass, EguiTextureHandle,
    egui::{self, Color32, RichText, Ui},
};

use crate::{
    debug_texture::{OceanDebugSource, OceanDebugTexture, OceanDebugTexturePlugin},
    fft::FFT_SIZES,
    material::{OceanDebugView, OceanMaterial, OceanSpecularModel},
    quality::{OceanQuality, OceanQualityController, ocean_gpu_time_ms, ocean_pass_times_ms},
    settings::{
        MAX_CASCADES, OceanCascade, OceanDepth, OceanFftAlgorithm, OceanFields, OceanSeaState,
        OceanSettings, PRESETS,
    },
    sim::{OceanClock, OceanDeviceLimits, OceanImages, OceanTexturePrecision},
    sky::{OceanSky, load_sky_image},
    surface::OceanSurface,
};

/// The ocean's egui panel (see the module docs). Adds `EguiPlugin`, Bevy's frame-time and
/// render diagnostics and the debug texture pass if the app has not. Add it after
/// [`crate::OceanPlugin`].
pub struct OceanEguiPlugin;

impl Plugin for OceanEguiPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<EguiPlugin>() {
            app.add_plugins(EguiPlugin::default());
        }
        if !app.is_plugin_added::<FrameTimeDiagnosticsPlugin>() {
            app.add_plugins(FrameTimeDiagnosticsPlugin::default());
        }
        if !app.is_plugin_added::<RenderDiagnosticsPlugin>() {
            app.add_plugins(RenderDiagnosticsPlugin);
        }
        if !app.is_plugin_added::<OceanDebugTexturePlugin>() {
            app.add_plugins(OceanDebugTexturePlugin);
        }
        app.init_resource::<OceanEguiState>()
            .add_systems(Update, toggle_ocean_panel)
            .add_systems(EguiPrimaryContextPass, ocean_panel);
    }
}

/// The panel's own state.
#[derive(Resource, Debug)]
pub struct OceanEguiState {
    /// The window is shown. Default true; F1 toggles it.
    pub open: bool,
    /// Path of the settings file the Load and Save buttons use. Default `ocean.ron`.
    pub settings_path: String,
    /// Path of the EXR/HDR sky the Load button uses. Default empty.
    pub sky_path: String,
    /// Luminance of a sky image value of 1, cd/m², for loaded skies, in [0, 10⁶]. Default 1000.
    pub sky_brightness: f32,
    /// Last result of a load or save: text, and whether it is an error.
    pub status: Option<(String, bool)>,
    /// Every cascade slot: on, and its tile (kept while off).
    cascades: [(bool, f32); MAX_CASCADES],
    /// Read-outs: the settings they were computed for, those settings validated, the sea state
    /// (recomputed only when the settings change).
    sea_state: Option<(OceanSettings, OceanSettings, OceanSeaState)>,
    /// The debug image as egui knows it.
    debug_texture: Option<(AssetId<Image>, egui::TextureId)>,
    /// The debug texture was on when the panel closed.
    debug_paused: bool,
}

impl Default for OceanEguiState {
    fn default() -> Self {
        Self {
            open: true,
            settings_path: "ocean.ron".into(),
            sky_path: String::new(),
            sky_brightness: 1000.0,
            status: None,
            cascades: [(false, 250.0); MAX_CASCADES],
            sea_state: None,
            debug_texture: None,
            debug_paused: false,
        }
    }
}

impl OceanEguiState {
    /// Keeps the cascade slots in step with settings changed elsewhere (a preset, a file).
    fn sync_cascades(&mut self, settings: &OceanSettings) {
        let enabled: Vec<f32> = self
            .cascades
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, l)| *l)
            .collect();
        let current: Vec<f32> = settings.cascades.iter().map(|c| c.tile_length).collect();
        if enabled == current {
            return;
        }
        let defaults = [2000.0, 400.0, 60.0, 10.0];
        for (slot, default) in self.cascades.iter_mut().zip(defaults) {
            *slot = (false, if slot.0 { default } else { slot.1 });
        }
        for (slot, length) in self.cascades.iter_mut().zip(current) {
            *slot = (true, length);
        }
    }
}

/// F1 shows or hides the panel.
fn toggle_ocean_panel(keys: Res<ButtonInput<KeyCode>>, mut state: ResMut<OceanEguiState>) {
    if keys.just_pressed(KeyCode::F1) {
        state.open = !state.open;
    }
}

/// Resources the panel reads.
#[derive(bevy::ecs::system::SystemParam)]
struct PanelInputs<'w> {
    diagnostics: Res<'w, DiagnosticsStore>,
    clock: Res<'w, OceanClock>,
    images: Option<Res<'w, OceanImages>>,
    limits: Option<Res<'w, OceanDeviceLimits>>,
    precision: Option<Res<'w, OceanTexturePrecision>>,
    time_strategy: Option<Res<'w, TimeUpdateStrategy>>,
}

/// The panel.
#[allow(clippy::too_many_arguments)]
fn ocean_panel(
    mut contexts: EguiContexts,
    mut state: ResMut<OceanEguiState>,
    mut settings: ResMut<OceanSettings>,
    mut materials: ResMut<Assets<OceanMaterial>>,
    surfaces: Query<&MeshMaterial3d<OceanMaterial>, With<OceanSurface>>,
    mut skies: Query<&mut OceanSky>,
    mut image_assets: ResMut<Assets<Image>>,
    mut debug: ResMut<OceanDebugTexture>,
    mut quality: Option<ResMut<OceanQualityController>>,
    mut commands: Commands,
    inputs: PanelInputs,
) -> Result {
    if !state.open {
        // Nothing to draw: the debug pass stops too, and resumes when the panel reopens.
        if debug.enabled {
            debug.enabled = false;
            state.debug_paused = true;
        }
        return Ok(());
    }
    if std::mem::take(&mut state.debug_paused) {
        debug.enabled = true;
    }
    // The debug image as an egui texture (registered once per image).
    let debug_image = debug.image.id();
    let texture_id = match state.debug_texture {
        Some((id, texture)) if id == debug_image => texture,
        _ => {
            let texture = contexts.add_image(EguiTextureHandle::Weak(debug_image));
            state.debug_texture = Some((debug_image, texture));
            texture
        }
    };
    let ctx = contexts.ctx_mut()?;
    state.sync_cascades(&settings);

    let mut edited = settings.clone();
    let mut edited_debug = debug.clone();
    let material_id = surfaces.iter().next().map(|m| m.id());
    let mut edited_material = material_id.and_then(|id| materials.get(id).cloned());
    let mut material_changed = false;
    let mut new_sky: Option<OceanSky> = None;
    let mut edited_quality: Option<OceanQualityController> = None;
    let mut open = state.open;

    egui::Window::new("Ocean")
        .open(&mut open)
        .default_width(360.0)
        .default_pos([8.0, 8.0])
        .vscroll(true)
        .show(ctx, |ui| {
            performance(ui, &inputs);
            sea_state(ui, &mut state, &edited);
            presets(ui, &mut state, &mut edited);
            wind_and_waves(ui, &mut edited);
            edited_quality = quality_panel(ui, quality.as_deref(), &mut commands, &inputs);
            let owned = quality.is_some();
            simulation(ui, &mut state, &mut edited, &inputs, owned);
            foam(ui, &mut edited);
            if let Some(material) = edited_material.as_mut() {
                material_changed = material_panel(ui, material);
            } else {
                ui.label("No OceanSurface with an OceanMaterial in the scene.");
            }
            new_sky = sky(ui, &mut state, &mut image_assets);
            debug_panel(
                ui,
                &mut edited_debug,
                edited_material.as_mut().map(|m| &mut m.debug_view),
                &mut material_changed,
                texture_id,
                &edited,
                inputs.images.as_deref(),
            );
        });
    state.open = open;

    if let (Some(edited), Some(controller)) = (edited_quality, quality.as_mut()) {
        **controller = edited;
    }
    if edited != *settings {
        *settings = edited;
    }
    if edited_debug.enabled != debug.enabled
        || edited_debug.source != debug.source
        || edited_debug.cascade != debug.cascade
        || edited_debug.channel != debug.channel
        || edited_debug.offset != debug.offset
        || edited_debug.scale != debug.scale
    {
        *debug = edited_debug;
    }
    if let (true, Some(id), Some(material)) = (material_changed, material_id, edited_material)
        && let Some(mut asset) = materials.get_mut(id)
    {
        *asset = material;
    }
    if let Some(sky) = new_sky {
        if skies.is_empty() {
            state.status = Some(("No camera has an OceanSky component.".into(), true));
        }
        for mut camera_sky in &mut skies {
            *camera_sky = sky.clone();
        }
    }
    Ok(())
}

/// A slider with an input box, a unit and a range.
fn slider(ui: &mut Ui, label: &str, value: &mut f32, range: (f32, f32), unit: &str) -> bool {
    ui.add(
        egui::Slider::new(value, range.0..=range.1)
            .text(label)
            .suffix(unit)
            // Drawing never rewrites a value outside the slider's range (validation owns ranges).
            .clamping(egui::SliderClamping::Edits),
    )
    .changed()
}

/// A logarithmic slider (for quantities spanning decades).
fn log_slider(ui: &mut Ui, label: &str, value: &mut f32, range: (f32, f32), unit: &str) -> bool {
    ui.add(
        egui::Slider::new(value, range.0..=range.1)
            .text(label)
            .suffix(unit)
            .logarithmic(true)
            .clamping(egui::SliderClamping::Edits),
    )
    .changed()
}

/// A linear colour picker for the RGB of a `LinearRgba`.
fn colour(ui: &mut Ui, label: &str, value: &mut LinearRgba) -> bool {
    ui.horizontal(|ui| {
        let mut rgb = [value.red, value.green, value.blue];
        let changed = ui.color_edit_button_rgb(&mut rgb).changed();
        ui.label(label);
        if changed {
            (value.red, value.green, value.blue) = (rgb[0], rgb[1], rgb[2]);
        }
        changed
    })
    .inner
}

fn section(ui: &mut Ui, title: &str, open: bool, body: impl FnOnce(&mut Ui)) {
    egui::CollapsingHeader::new(title)
        .default_open(open)
        .show(ui, body);
}

fn performance(ui: &mut Ui, inputs: &PanelInputs) {
    section(ui, "Performance", true, |ui| {
        let store = &inputs.diagnostics;
        let fps = store
            .get(&FrameTimeDiagnosticsPlugin::FPS)
            .and_then(|d| d.smoothed());
        let frame = store
            .get(&FrameTimeDiagnosticsPlugin::FRAME_TIME)
            .and_then(|d| d.smoothed());
        let manual_time = inputs
            .time_strategy
            .as_ref()
            .is_some_and(|s| !matches!(**s, TimeUpdateStrategy::Automatic));
        ui.label(match (fps, frame) {
            // A hand-stepped app (headless) advances time by a fixed step: no frame rate.
            _ if manual_time => "frame rate: fixed time step (stepped by hand)".to_string(),
            (Some(fps), Some(ms)) => format!("{fps:.0} FPS, {ms:.2} ms per frame"),
            _ => "FPS: measuring…".into(),
        });
        let passes = ocean_pass_times_ms(store);
        if passes.is_empty() {
            ui.label(
                RichText::new(
                    "GPU time per pass: needs timestamp queries (not reported by this adapter)",
                )
                .weak(),
            );
        } else {
            egui::Grid::new("ocean_gpu_times")
                .num_columns(2)
                .show(ui, |ui| {
                    for (pass, ms) in &passes {
                        ui.label(pass);
                        ui.label(format!("{:.1} µs", ms * 1000.0));
                        ui.end_row();
                    }
                    if let Some(total) = ocean_gpu_time_ms(store) {
                        ui.label(RichText::new("simulation per frame, GPU").strong());
                        ui.label(RichText::new(format!("{:.1} µs", total * 1000.0)).strong());
                        ui.end_row();
                    }
                });
        }
    });
}

fn sea_state(ui: &mut Ui, state: &mut OceanEguiState, settings: &OceanSettings) {
    if state
        .sea_state
        .as_ref()
        .is_none_or(|(raw, _, _)| raw != settings)
    {
        let mut validated = settings.clone();
        validated.validate();
        let sea = validated.sea_state();
        state.sea_state = Some((settings.clone(), validated, sea));
    }
    let Some((_, validated, sea)) = &state.sea_state else {
        return;
    };
    section(ui, "Sea state", true, |ui| {
        egui::Grid::new("ocean_sea_state")
            .num_columns(2)
            .show(ui, |ui| {
                let mut row = |label: &str, value: String| {
                    ui.label(label);
                    ui.label(value);
                    ui.end_row();
                };
                row(
                    "significant wave height",
                    format!(
                        "{:.2} m simulated, {:.2} m full spectrum",
                        sea.significant_wave_height, sea.continuous_wave_height
                    ),
                );
                row("peak period", format!("{:.1} s", sea.peak_period));
                row("peak wavelength", format!("{:.1} m", sea.peak_wavelength));
                row("Beaufort", format!("{}", sea.beaufort));
                row(
                    "grid",
                    format!(
                        "N = {}, {} cascade(s)",
                        validated.fft_size,
                        validated.cascades.len()
                    ),
                );
                for (i, band) in validated.cascade_bands().iter().enumerate() {
                    let longest = if band.k_min > 0.0 {
                        format!("{:.2} m", std::f64::consts::TAU / band.k_min)
                    } else {
                        "∞".into()
                    };
                    row(
                        &format!("cascade {i}"),
                        format!(
                            "tile {:.1} m, waves {longest} – {:.2} m",
                            band.tile_length,
                            std::f64::consts::TAU / band.k_max
                        ),
                    );
                }
            });
    });
}

fn presets(ui: &mut Ui, state: &mut OceanEguiState, settings: &mut OceanSettings) {
    section(ui, "Presets and files", true, |ui| {
        ui.horizontal_wrapped(|ui| {
            for name in PRESETS {
                if ui.button(name.replace('_', " ")).clicked()
                    && let Some(preset) = OceanSettings::preset(name)
                {
                    *settings = preset;
                    state.status = Some((format!("preset {name}"), false));
                }
            }
            if ui.button("reset to default").clicked() {
                *settings = OceanSettings::default();
                state.status = Some(("default settings".into(), false));
            }
        });
        ui.horizontal(|ui| {
            ui.label("file");
            ui.text_edit_singleline(&mut state.settings_path);
        });
        ui.horizontal(|ui| {
            let path = PathBuf::from(&state.settings_path);
            if ui.button("load").clicked() {
                state.status = Some(
                    match std::fs::read_to_string(&path)
                        .map_err(|e| e.to_string())
                        .and_then(|text| OceanSettings::from_ron(&text))
                    {
                        Ok(mut loaded) => {
                            let warnings = loaded.validate();
                            *settings = loaded;
                            if warnings.is_empty() {
                                (format!("loaded {}", path.display()), false)
                            } else {
                                (
                                    format!(
                                        "loaded {} ({} value(s) clamped)",
                                        path.display(),
                                        warnings.len()
                                    ),
                                    true,
                                )
                            }
                        }
                        Err(e) => (format!("{}: {e}", path.display()), true),
                    },
                );
            }
            if ui.button("save").clicked() {
                state.status = Some(match std::fs::write(&path, settings.to_ron()) {
                    Ok(()) => (format!("saved {}", path.display()), false),
                    Err(e) => (format!("{}: {e}", path.display()), true),
                });
            }
        });
        if let Some((text, error)) = &state.status {
            let colour = if *error {
                Color32::LIGHT_RED
            } else {
                Color32::LIGHT_GREEN
            };
            ui.label(RichText::new(text).color(colour));
        }
    });
}

fn wind_and_waves(ui: &mut Ui, s: &mut OceanSettings) {
    section(ui, "Wind and waves", true, |ui| {
        slider(ui, "wind speed U₁₀", &mut s.wind_speed, (0.0, 60.0), " m/s");
        slider(
            ui,
            "wind direction",
            &mut s.wind_direction,
            (-180.0, 180.0),
            "°",
        );
        log_slider(ui, "fetch", &mut s.fetch, (10.0, 1.0e7), " m");
        slider(
            ui,
            "peak enhancement γ",
            &mut s.peak_enhancement,
            (1.0, 10.0),
            "",
        );
        slider(ui, "swell ξ", &mut s.swell, (0.0, 1.0), "");
        slider(ui, "spread blend", &mut s.spread_blend, (0.0, 1.0), "");
        slider(
            ui,
            "short-wave fade l",
            &mut s.short_wave_fade,
            (0.0, 10.0),
            " m",
        );
        slider(ui, "choppiness λ", &mut s.choppiness, (0.0, 3.0), "");
        let mut finite = matches!(s.depth, OceanDepth::Finite(_));
        let mut depth = match s.depth {
            OceanDepth::Finite(d) => d,
            OceanDepth::Deep => 50.0,
        };
        ui.horizontal(|ui| {
            ui.checkbox(&mut finite, "finite depth");
            if finite {
                ui.add(
                    egui::Slider::new(&mut depth, 0.1..=10_000.0)
                        .suffix(" m")
                        .logarithmic(true),
                );
            }
        });
        s.depth = if finite {
            OceanDepth::Finite(depth)
        } else {
            OceanDepth::Deep
        };
        ui.checkbox(&mut s.capillary_waves, "capillary waves (surface tension)");
        slider(ui, "gravity g", &mut s.gravity, (0.1, 100.0), " m/s²");
        ui.horizontal(|ui| {
            ui.add(egui::DragValue::new(&mut s.seed));
            ui.label("seed");
        });
    });
}

/// `owned`: a quality level sets N and the cascade count (their widgets are disabled).
fn simulation(
    ui: &mut Ui,
    state: &mut OceanEguiState,
    s: &mut OceanSettings,
    inputs: &PanelInputs,
    owned: bool,
) {
    section(ui, "Simulation", false, |ui| {
        let max = inputs.limits.as_ref().map_or(1024, |l| l.max_fft_size);
        if owned {
            ui.label(RichText::new("N and the cascade count follow the quality level").weak());
        }
        ui.add_enabled_ui(!owned, |ui| {
            egui::ComboBox::from_label("waves per cascade side N")
                .selected_text(format!("{0} × {0}", s.fft_size))
                .show_ui(ui, |ui| {
                    for n in FFT_SIZES.into_iter().filter(|&n| n <= max) {
                        ui.selectable_value(&mut s.fft_size, n, format!("{n} × {n}"));
                    }
                });
            ui.label("cascades (longest tile first)");
            let enabled = state.cascades.iter().filter(|(on, _)| *on).count();
            let mut changed = false;
            for (i, (on, length)) in state.cascades.iter_mut().enumerate() {
                ui.horizontal(|ui| {
                    // The last cascade that is on cannot be switched off.
                    ui.add_enabled_ui(!(*on && enabled == 1), |ui| {
                        changed |= ui.checkbox(on, format!("{i}")).changed();
                    });
                    changed |= ui
                        .add_enabled(
                            *on,
                            egui::Slider::new(length, 1.0..=100_000.0)
                                .suffix(" m")
                                .logarithmic(true),
                        )
                        .changed();
                });
            }
            if changed {
                s.cascades = state
                    .cascades
                    .iter()
                    .filter(|(on, _)| *on)
                    .map(|&(_, tile_length)| OceanCascade { tile_length })
                    .collect();
            }
        });
        slider(
            ui,
            "texels per shortest wave",
            &mut s.samples_per_wavelength,
            (2.0, 16.0),
            "",
        );
        egui::ComboBox::from_label("GPU FFT")
            .selected_text(format!("{:?}", s.fft_algorithm))
            .show_ui(ui, |ui| {
                ui.selectable_value(
                    &mut s.fft_algorithm,
                    OceanFftAlgorithm::Stockham,
                    "Stockham (shared memory)",
                );
                ui.selectable_value(
                    &mut s.fft_algorithm,
                    OceanFftAlgorithm::Radix2Baseline,
                    "radix-2 baseline (one dispatch per stage)",
                );
            });
        egui::ComboBox::from_label("outputs computed")
            .selected_text(format!("{:?}", s.fields))
            .show_ui(ui, |ui| {
                for (fields, text) in [
                    (OceanFields::Height, "height"),
                    (OceanFields::Slopes, "+ slopes"),
                    (OceanFields::Displacement, "+ choppy displacement"),
                    (OceanFields::All, "+ derivatives, Jacobian (OceanMaterial)"),
                ] {
                    ui.selectable_value(&mut s.fields, fields, text);
                }
            });
        ui.label(format!(
            "packed FFTs per cascade: {} of 4",
            s.packed_field_count()
        ));
        ui.horizontal(|ui| {
            ui.add(
                egui::Slider::new(&mut s.cascades_per_frame, 0..=4)
                    .text("cascades updated per frame (0: all)"),
            );
        });
        ui.checkbox(
            &mut s.skip_unresolved_cascades,
            "skip cascades finer than the camera resolves",
        );
        slider(ui, "time scale", &mut s.time_scale, (-10.0, 10.0), "×");
        ui.horizontal(|ui| {
            if ui
                .button(if s.time_scale == 0.0 {
                    "resume"
                } else {
                    "pause"
                })
                .clicked()
            {
                s.time_scale = if s.time_scale == 0.0 { 1.0 } else { 0.0 };
            }
            ui.label(format!("t = {:.2} s", inputs.clock.seconds));
        });
        log_slider(ui, "loop period T", &mut s.loop_period, (60.0, 1.0e6), " s");
        if let Some(precision) = &inputs.precision {
            ui.label(format!(
                "texture precision: {:?} (chosen at start-up)",
                **precision
            ));
        }
    });
}

/// Quality levels and the GPU-time budget ([`OceanQualityController`]).
/// Returns the controller when a widget changed it.
fn quality_panel(
    ui: &mut Ui,
    controller: Option<&OceanQualityController>,
    commands: &mut Commands,
    inputs: &PanelInputs,
) -> Option<OceanQualityController> {
    let mut changed = None;
    section(ui, "Quality", false, |ui| {
        let Some(controller) = controller else {
            if ui
                .button("use quality levels (sets N and the cascade count)")
                .clicked()
            {
                commands.insert_resource(OceanQualityController::fixed(OceanQuality::High));
            }
            return;
        };
        let mut edited = controller.clone();
        ui.horizontal(|ui| {
            for level in OceanQuality::ALL {
                ui.selectable_value(&mut edited.level, level, format!("{level:?}"));
            }
        });
        ui.checkbox(&mut edited.enabled, "automatic, within a GPU budget");
        if edited.enabled {
            log_slider(ui, "budget", &mut edited.budget_ms, (0.01, 100.0), " ms");
            match ocean_gpu_time_ms(&inputs.diagnostics) {
                Some(ms) => ui.label(format!("ocean GPU time now: {ms:.3} ms")),
                None => ui.label(
                    RichText::new("no GPU timings on this adapter: the level stays put").weak(),
                ),
            };
        }
        if let Some(why) = &controller.last_decision {
            ui.label(RichText::new(format!("last decision: {why}")).weak());
        }
        if ui.button("stop using quality levels").clicked() {
            commands.remove_resource::<OceanQualityController>();
        }
        if edited.level != controller.level
            || edited.enabled != controller.enabled
            || edited.budget_ms != controller.budget_ms
        {
            changed = Some(edited);
        }
    });
    changed
}

fn foam(ui: &mut Ui, s: &mut OceanSettings) {
    section(ui, "Foam", false, |ui| {
        let foam = &mut s.foam;
        ui.checkbox(&mut foam.enabled, "foam");
        slider(
            ui,
            "Jacobian threshold",
            &mut foam.threshold,
            (-1.0, 2.0),
            "",
        );
        log_slider(ui, "growth", &mut foam.growth, (0.01, 1000.0), " /s");
        log_slider(ui, "decay ζ", &mut foam.decay, (0.001, 100.0), " /s");
    });
}

/// Every field of the material; true when one changed.
fn material_panel(ui: &mut Ui, m: &mut OceanMaterial) -> bool {
    let mut c = false;
    section(ui, "Water material", false, |ui| {
        ui.horizontal(|ui| {
            c |= ui
                .radio_value(&mut m.specular_model, OceanSpecularModel::Ggx, "GGX (PBR)")
                .changed();
            c |= ui
                .radio_value(
                    &mut m.specular_model,
                    OceanSpecularModel::BlinnPhong,
                    "Blinn–Phong",
                )
                .changed();
        });
        c |= slider(ui, "roughness", &mut m.roughness, (0.03, 1.0), "");
        c |= slider(
            ui,
            "roughness filter",
            &mut m.roughness_filter,
            (0.0, 4.0),
            "×",
        );
        if m.specular_model == OceanSpecularModel::BlinnPhong {
            c |= log_slider(ui, "shininess", &mut m.shininess, (1.0, 100_000.0), "");
        }
        c |= slider(ui, "water IOR", &mut m.water_ior, (1.0, 3.0), "");
        c |= slider(ui, "air IOR", &mut m.air_ior, (1.0, 3.0), "");
        c |= slider(
            ui,
            "environment",
            &mut m.environment_intensity,
            (0.0, 100.0),
            "×",
        );
        ui.separator();
        c |= colour(ui, "scatter colour", &mut m.scatter_color);
        c |= slider(ui, "k₁ crest", &mut m.crest_scatter, (0.0, 100.0), " /m");
        c |= slider(ui, "k₂ view", &mut m.view_scatter, (0.0, 100.0), "");
        c |= slider(ui, "k₃ Lambert", &mut m.lambert_scatter, (0.0, 100.0), "");
        c |= slider(ui, "k₄ bubbles", &mut m.bubble_scatter, (0.0, 100.0), "");
        c |= colour(ui, "bubble colour", &mut m.bubble_color);
        c |= slider(ui, "bubble density", &mut m.bubble_density, (0.0, 1.0), "");
        c |= slider(ui, "sky ambient", &mut m.ambient_scatter, (0.0, 10.0), "");
        ui.separator();
        c |= colour(ui, "foam colour", &mut m.foam_color);
        c |= slider(ui, "foam roughness", &mut m.foam_roughness, (0.03, 1.0), "");
        c |= slider(ui, "foam strength", &mut m.foam_strength, (0.0, 10.0), "×");
        ui.separator();
        c |= scaled_colour(
            ui,
            "fallback sky zenith (×10⁴)",
            &mut m.fallback_sky_zenith,
            1.0e4,
        );
        c |= scaled_colour(
            ui,
            "fallback sky horizon (×10⁴)",
            &mut m.fallback_sky_horizon,
            1.0e4,
        );
        let mut curved = m.planet_radius > 0.0;
        ui.horizontal(|ui| {
            c |= ui.checkbox(&mut curved, "curved planet").changed();
            if curved {
                if m.planet_radius <= 0.0 {
                    m.planet_radius = 6_360_000.0;
                }
                c |= ui
                    .add(
                        egui::Slider::new(&mut m.planet_radius, 1.0e6..=1.0e8)
                            .suffix(" m")
                            .logarithmic(true)
                            .clamping(egui::SliderClamping::Edits),
                    )
                    .changed();
            } else {
                m.planet_radius = 0.0;
            }
        });
        c |= slider(
            ui,
            "displacement mip bias",
            &mut m.displacement_lod_bias,
            (-4.0, 4.0),
            "",
        );
    });
    c
}

/// A colour picker for a radiance of about `scale` (the picker edits 0..1).
fn scaled_colour(ui: &mut Ui, label: &str, value: &mut LinearRgba, scale: f32) -> bool {
    let mut shown = LinearRgba::rgb(value.red, value.green, value.blue) / scale;
    let changed = colour(ui, label, &mut shown);
    if changed {
        (value.red, value.green, value.blue) =
            (shown.red * scale, shown.green * scale, shown.blue * scale);
    }
    changed
}

/// The sky section; returns a sky to apply to every camera.
fn sky(ui: &mut Ui, state: &mut OceanEguiState, images: &mut Assets<Image>) -> Option<OceanSky> {
    let mut sky = None;
    section(ui, "Sky", false, |ui| {
        if ui.button("Bevy's atmosphere").clicked() {
            sky = Some(OceanSky::Atmosphere);
        }
        ui.horizontal(|ui| {
            ui.label("EXR/HDR");
            ui.text_edit_singleline(&mut state.sky_path);
        });
        log_slider(
            ui,
            "brightness",
            &mut state.sky_brightness,
            (1.0, 1.0e6),
            " cd/m²",
        );
        if ui.button("load sky image").clicked() {
            let path = PathBuf::from(state.sky_path.trim());
            match load_sky_image(&path) {
                Ok(image) => {
                    sky = Some(OceanSky::Equirectangular {
                        image: images.add(image),
                        brightness: state.sky_brightness,
                    });
                    state.status = Some((format!("sky {}", path.display()), false));
                }
                Err(e) => state.status = Some((e, true)),
            }
        }
    });
    sky
}

/// The debug section: the material's view, and any texture of any cascade.
fn debug_panel(
    ui: &mut Ui,
    debug: &mut OceanDebugTexture,
    view: Option<&mut OceanDebugView>,
    material_changed: &mut bool,
    texture: egui::TextureId,
    settings: &OceanSettings,
    images: Option<&OceanImages>,
) {
    section(ui, "Debug", false, |ui| {
        if let Some(view) = view {
            egui::ComboBox::from_label("surface shows")
                .selected_text(format!("{view:?}"))
                .show_ui(ui, |ui| {
                    for option in [
                        OceanDebugView::Shaded,
                        OceanDebugView::Normal,
                        OceanDebugView::Foam,
                        OceanDebugView::Roughness,
                        OceanDebugView::Fresnel,
                        OceanDebugView::Cascades,
                    ] {
                        *material_changed |= ui
                            .selectable_value(view, option, format!("{option:?}"))
                            .changed();
                    }
                });
        }
        ui.checkbox(&mut debug.enabled, "show a simulation texture");
        if !debug.enabled {
            return;
        }
        let mut range_changed = false;
        egui::ComboBox::from_label("texture")
            .selected_text(format!("{:?}", debug.source))
            .show_ui(ui, |ui| {
                for source in OceanDebugSource::ALL {
                    range_changed |= ui
                        .selectable_value(&mut debug.source, source, format!("{source:?}"))
                        .changed();
                }
            });
        let cascades = images.map_or(1, |i| i.cascades);
        ui.horizontal(|ui| {
            for c in 0..cascades {
                ui.selectable_value(&mut debug.cascade, c, format!("cascade {c}"));
            }
        });
        let channels = debug.source.channels();
        if channels.len() > 1 {
            ui.horizontal(|ui| {
                for (i, name) in channels.iter().enumerate() {
                    range_changed |= ui
                        .selectable_value(&mut debug.channel, i as u32, *name)
                        .changed();
                }
            });
        }
        if range_changed {
            (debug.offset, debug.scale) = debug
                .source
                .default_range(debug.channel, settings.significant_wave_height() as f32);
        }
        ui.add(
            egui::DragValue::new(&mut debug.offset)
                .speed(0.01)
                .prefix("offset "),
        );
        ui.add(
            egui::DragValue::new(&mut debug.scale)
                .speed(0.01)
                .range(1.0e-6..=1.0e6)
                .prefix("scale "),
        );
        let side = ui.available_width().clamp(64.0, 320.0);
        ui.image(egui::load::SizedTexture::new(
            texture,
            egui::vec2(side, side),
        ));
        ui.label(
            RichText::new(if debug.source == OceanDebugSource::InitialSpectrum {
                "log₁₀|h₀| from offset − scale (black) to offset (white); k = 0 in the centre"
            } else {
                "blue = offset − scale, white = offset, red = offset + scale"
            })
            .weak(),
        );
    });
}
