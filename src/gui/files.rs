//! The panel's presets and files: the shipped presets, reset, load and save as RON.
//!
//! Takes the edited settings and the panel's file path; produces the settings of a preset, of
//! the defaults or of a loaded file (validated, one `warn!` per clamped field), a saved file,
//! and the status line.

use std::path::PathBuf;

use bevy::log::warn;
use bevy_egui::egui::{Color32, RichText, Ui};

use super::{OceanEguiState, widgets::section};
use crate::settings::{OceanSettings, PRESETS};

/// The shipped presets, reset, and loading and saving settings as RON files.
pub(super) fn presets(ui: &mut Ui, state: &mut OceanEguiState, settings: &mut OceanSettings) {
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
                            for warning in &warnings {
                                warn!("bevy_ocean: {}: {warning}", path.display());
                            }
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
