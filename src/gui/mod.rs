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
//!   and wavelength, Beaufort number; N, the cascades, their tiles and wavelength bands (read
//!   from the [`OceanSea`]).
//! - **Presets**: the shipped presets (`assets/ocean/*.ron`, compiled in), reset, load and save
//!   settings as RON files.
//! - Every field of [`OceanSettings`] (wind and waves, simulation, cascades on/off, foam:
//!   [`ocean_settings_editor`], which games can draw into their own `egui::Ui`) and of
//!   [`OceanMaterial`] (sliders with input boxes and units from the table of ranges,
//!   checkboxes, colour pickers).
//! - **Quality**: the level ([`crate::quality::OceanQuality`]), and the automatic controller with its GPU-time
//!   budget ([`OceanQualityController`]).
//! - **Sky**: Bevy's atmosphere or an EXR/HDR image loaded at run time from a path, typed or
//!   chosen in a file dialog (`file_dialog.rs`).
//! - **Spray**: [`crate::spray::OceanSpray`] and the particles it throws, when the app has it
//!   (feature `spray`).
//! - **Debug**: the material's debug views, and any output texture of any cascade or its
//!   initial spectrum ([`crate::debug_texture`]) drawn in the panel.
//!
//! Widgets edit copies: a resource or asset is written (and marked changed) only when a value
//! really changed, so an open panel costs the simulation nothing. Values the widgets cannot
//! reach are validated by the plugin as everywhere else. F1 shows or hides the window.
//!
//! Files: `mod.rs` (plugin, state, the window), `settings_editor.rs`, `read_outs.rs`,
//! `files.rs` (presets, load, save), `quality.rs`, `material.rs`, `sky.rs`,
//! `file_dialog.rs`, `spray.rs`, `debug.rs`, `widgets.rs` (sliders from [`crate::settings::ranges`]).

mod debug;
mod file_dialog;
mod files;
mod material;
mod quality;
mod read_outs;
mod settings_editor;
mod sky;
mod spray;
mod widgets;

pub use settings_editor::{OceanEditorContext, ocean_settings_editor};

use bevy::{
    diagnostic::{DiagnosticsStore, FrameTimeDiagnosticsPlugin},
    prelude::*,
    render::diagnostic::RenderDiagnosticsPlugin,
    time::TimeUpdateStrategy,
};
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, EguiTextureHandle, egui};

use crate::{
    debug_texture::{OceanDebugTexture, OceanDebugTexturePlugin},
    device::OceanDeviceLimits,
    fft::MAX_FFT_SIZE,
    material::OceanMaterial,
    quality::OceanQualityController,
    sea::OceanSea,
    settings::{OceanRange, OceanSettings, ranges},
    sim::{OceanClock, OceanImages, OceanPassTiming, OceanTexturePrecision},
    sky::OceanSky,
    spray::{OceanSpray, OceanSprayStats},
    surface::{OceanSurface, OceanViewCosts, OceanViews},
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
        order_egui_after_post_processing(app);
        if !app.is_plugin_added::<FrameTimeDiagnosticsPlugin>() {
            app.add_plugins(FrameTimeDiagnosticsPlugin::default());
        }
        if !app.is_plugin_added::<RenderDiagnosticsPlugin>() {
            app.add_plugins(RenderDiagnosticsPlugin);
        }
        // The panel shows the GPU time of every pass (unless the app chose a timing itself).
        if let Some(render_app) = app.get_sub_app_mut(bevy::render::RenderApp)
            && !render_app.world().contains_resource::<OceanPassTiming>()
        {
            render_app.insert_resource(OceanPassTiming::PerPass);
        }
        if !app.is_plugin_added::<OceanDebugTexturePlugin>() {
            app.add_plugins(OceanDebugTexturePlugin);
        }
        app.init_resource::<OceanEguiState>()
            .add_systems(Update, toggle_ocean_panel)
            .add_systems(EguiPrimaryContextPass, ocean_panel);
    }
}

/// Orders egui's pass after the 3D cameras' post-processing (tonemapping, bloom) in the render
/// world. bevy_egui 0.40 orders it after `Core3dSystems::EarlyPostProcess` only, so the
/// post-processing of an HDR camera draws over every egui window; 0.41 and 0.42 order it after
/// `Core3dSystems::PostProcess` themselves, which this repeats harmlessly. [`OceanEguiPlugin`]
/// calls it; an app whose egui windows are drawn without the panel may call it too.
pub fn order_egui_after_post_processing(app: &mut App) {
    if let Some(render_app) = app.get_sub_app_mut(bevy::render::RenderApp) {
        render_app.configure_sets(
            bevy::core_pipeline::Core3d,
            bevy::core_pipeline::Core3dSystems::PostProcess.before(bevy_egui::render::egui_pass),
        );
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
    /// Luminance of a sky image value of 1, cd/m², for loaded skies, in [1, 10⁶]. Default 1000
    /// ([`ranges::SKY_BRIGHTNESS`]).
    pub sky_brightness: f32,
    /// Last result of a load or save: text, and whether it is an error.
    pub status: Option<(String, bool)>,
    /// The debug image as egui knows it.
    debug_texture: Option<(AssetId<Image>, egui::TextureId)>,
    /// The debug texture was on when the panel closed.
    debug_paused: bool,
    /// The sea state read-out's rows, formatted for one sea revision and texture precision.
    sea_state: Option<SeaStateRows>,
    /// The sky's file dialog, while it is open.
    sky_dialog: Option<file_dialog::FileDialog>,
}

/// The formatted sea state of one sea revision and texture precision.
#[derive(Debug)]
struct SeaStateRows {
    key: (u64, Option<OceanTexturePrecision>),
    rows: Vec<read_outs::SeaStateRow>,
}

impl OceanEguiState {
    /// Every range of the panel's own state ([`ranges::PANEL`]).
    pub const RANGES: &[OceanRange] = &ranges::PANEL;
}

impl Default for OceanEguiState {
    fn default() -> Self {
        Self {
            open: true,
            settings_path: "ocean.ron".into(),
            sky_path: String::new(),
            sky_brightness: ranges::SKY_BRIGHTNESS.default,
            status: None,
            debug_texture: None,
            debug_paused: false,
            sea_state: None,
            sky_dialog: None,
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
struct PanelInputs<'w, 's> {
    diagnostics: Res<'w, DiagnosticsStore>,
    sea: Res<'w, OceanSea>,
    clock: Res<'w, OceanClock>,
    images: Option<Res<'w, OceanImages>>,
    limits: Option<Res<'w, OceanDeviceLimits>>,
    precision: Option<Res<'w, OceanTexturePrecision>>,
    time_strategy: Option<Res<'w, TimeUpdateStrategy>>,
    views: Option<Res<'w, OceanViews>>,
    view_costs: Option<Res<'w, OceanViewCosts>>,
    cameras: Query<'w, 's, (&'static Camera, Option<&'static Name>)>,
    spray_stats: Option<Res<'w, OceanSprayStats>>,
}

/// The panel.
#[expect(
    clippy::too_many_arguments,
    reason = "the panel edits every resource and asset of the ocean"
)]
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
    mut spray: Option<ResMut<OceanSpray>>,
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
    // The sea state's text changes with the sea only: formatted once per revision.
    let sea_key = (inputs.sea.revision, inputs.precision.as_deref().copied());
    if state.sea_state.as_ref().is_none_or(|s| s.key != sea_key) {
        state.sea_state = Some(SeaStateRows {
            key: sea_key,
            rows: read_outs::sea_state_rows(&inputs.sea, sea_key.1),
        });
    }

    let mut edited = settings.clone();
    let mut edited_debug = debug.clone();
    let material_id = surfaces.iter().next().map(|m| m.id());
    let mut edited_material = material_id.and_then(|id| materials.get(id).cloned());
    let mut material_changed = false;
    let mut new_sky: Option<OceanSky> = None;
    let mut edited_quality: Option<OceanQualityController> = None;
    let mut edited_spray: Option<OceanSpray> = None;
    let mut open = state.open;
    let editor = OceanEditorContext {
        max_fft_size: inputs
            .limits
            .as_ref()
            .map_or(MAX_FFT_SIZE, |l| l.max_fft_size),
        quality_owns_size: quality.is_some(),
        sea: Some(&inputs.sea),
        seconds: Some(inputs.clock.seconds),
    };

    egui::Window::new("Ocean")
        .open(&mut open)
        .default_width(360.0)
        .default_pos([8.0, 8.0])
        .vscroll(true)
        .show(ctx, |ui| {
            read_outs::performance(ui, &inputs);
            if let Some(sea_state) = &state.sea_state {
                read_outs::sea_state(ui, &sea_state.rows);
            }
            files::presets(ui, &mut state, &mut edited);
            edited_quality = quality::quality_panel(ui, quality.as_deref(), &mut commands, &inputs);
            ocean_settings_editor(ui, &mut edited, &editor);
            if let Some(material) = edited_material.as_mut() {
                material_changed = material::material_panel(ui, material);
            } else {
                ui.label("No OceanSurface with an OceanMaterial in the scene.");
            }
            new_sky = sky::sky(ui, &mut state, &mut image_assets);
            if let Some(spray) = spray.as_deref() {
                edited_spray = spray::spray_panel(ui, spray, inputs.spray_stats.as_deref());
            }
            debug::debug_panel(
                ui,
                &mut edited_debug,
                edited_material.as_mut().map(|m| &mut m.debug_view),
                &mut material_changed,
                texture_id,
                &inputs.sea,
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
    if let (Some(edited), Some(spray)) = (edited_spray, spray.as_mut()) {
        **spray = edited;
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
