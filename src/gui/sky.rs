//! The panel's sky section: Bevy's atmosphere, or an EXR/HDR image loaded from a path, typed or
//! chosen in a file dialog.
//!
//! Takes the panel's sky path and brightness; produces an [`OceanSky`] for every camera when
//! a button is pressed or a file is chosen.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_egui::egui::Ui;

use super::{
    OceanEguiState,
    file_dialog::FileDialog,
    widgets::{range_slider, section},
};
use crate::{
    settings::ranges,
    sky::{OceanSky, load_sky_image},
};

/// The extensions the sky's file dialog lists.
const SKY_EXTENSIONS: &[&str] = &["exr", "hdr"];

/// The sky section; returns a sky to apply to every camera.
pub(super) fn sky(
    ui: &mut Ui,
    state: &mut OceanEguiState,
    images: &mut Assets<Image>,
) -> Option<OceanSky> {
    let mut sky = None;
    let mut load = false;
    section(ui, "Sky", false, |ui| {
        if ui.button("Bevy's atmosphere").clicked() {
            sky = Some(OceanSky::Atmosphere);
        }
        ui.horizontal(|ui| {
            ui.label("EXR/HDR");
            ui.text_edit_singleline(&mut state.sky_path);
            if ui.button("browse…").clicked() {
                state.sky_dialog = Some(FileDialog::open(&state.sky_path, SKY_EXTENSIONS));
            }
        });
        range_slider(ui, &ranges::SKY_BRIGHTNESS, &mut state.sky_brightness);
        load = ui.button("load sky image").clicked();
    });
    if let Some(dialog) = &mut state.sky_dialog {
        let (chosen, open) = dialog.show(ui.ctx(), "Choose a sky (EXR/HDR)");
        if let Some(path) = chosen {
            state.sky_path = path.display().to_string();
            load = true;
        }
        if !open {
            state.sky_dialog = None;
        }
    }
    if load {
        // A file from the dialog and a typed path get the same checks and messages.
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
    sky
}
