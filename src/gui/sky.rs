//! The panel's sky section: Bevy's atmosphere, or an EXR/HDR image loaded from a path.
//!
//! Takes the panel's sky path and brightness; produces an [`OceanSky`] for every camera when
//! a button is pressed.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_egui::egui::Ui;

use super::{
    OceanEguiState,
    widgets::{range_slider, section},
};
use crate::{
    settings::ranges,
    sky::{OceanSky, load_sky_image},
};

/// The sky section; returns a sky to apply to every camera.
pub(super) fn sky(
    ui: &mut Ui,
    state: &mut OceanEguiState,
    images: &mut Assets<Image>,
) -> Option<OceanSky> {
    let mut sky = None;
    section(ui, "Sky", false, |ui| {
        if ui.button("Bevy's atmosphere").clicked() {
            sky = Some(OceanSky::Atmosphere);
        }
        ui.horizontal(|ui| {
            ui.label("EXR/HDR");
            ui.text_edit_singleline(&mut state.sky_path);
        });
        range_slider(ui, &ranges::SKY_BRIGHTNESS, &mut state.sky_brightness);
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
