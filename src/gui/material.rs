//! The panel's material section: every field of the surface's [`OceanMaterial`].
//!
//! Takes a copy of the material; produces it edited (sliders from the table of ranges, colour
//! pickers) and whether anything changed.

use bevy_egui::egui::Ui;

use super::widgets::{colour, range_slider, scaled_colour, section};
use crate::{
    material::{OceanMaterial, OceanSpecularModel},
    settings::ranges,
};

/// Every field of the material; true when one changed.
pub(super) fn material_panel(ui: &mut Ui, m: &mut OceanMaterial) -> bool {
    let mut c = false;
    section(ui, "Water material", false, |ui| {
        ui.horizontal(|ui| {
            for (model, label) in [
                (OceanSpecularModel::Ggx, "GGX (PBR)"),
                (OceanSpecularModel::BlinnPhong, "Blinn–Phong"),
                (OceanSpecularModel::Beckmann, "Beckmann"),
            ] {
                c |= ui
                    .radio_value(&mut m.specular_model, model, label)
                    .changed();
            }
        });
        c |= range_slider(ui, &ranges::ROUGHNESS, &mut m.roughness);
        c |= range_slider(ui, &ranges::ROUGHNESS_FILTER, &mut m.roughness_filter);
        if m.specular_model == OceanSpecularModel::BlinnPhong {
            c |= range_slider(ui, &ranges::SHININESS, &mut m.shininess);
        }
        c |= range_slider(ui, &ranges::WATER_IOR, &mut m.water_ior);
        c |= range_slider(ui, &ranges::AIR_IOR, &mut m.air_ior);
        c |= range_slider(
            ui,
            &ranges::ENVIRONMENT_INTENSITY,
            &mut m.environment_intensity,
        );
        ui.separator();
        c |= colour(ui, "scatter colour", &mut m.scatter_color);
        c |= range_slider(ui, &ranges::CREST_SCATTER, &mut m.crest_scatter);
        c |= range_slider(ui, &ranges::VIEW_SCATTER, &mut m.view_scatter);
        c |= range_slider(ui, &ranges::LAMBERT_SCATTER, &mut m.lambert_scatter);
        c |= range_slider(ui, &ranges::BUBBLE_SCATTER, &mut m.bubble_scatter);
        c |= colour(ui, "bubble colour", &mut m.bubble_color);
        c |= range_slider(ui, &ranges::BUBBLE_DENSITY, &mut m.bubble_density);
        c |= range_slider(ui, &ranges::AMBIENT_SCATTER, &mut m.ambient_scatter);
        ui.separator();
        c |= colour(ui, "foam colour", &mut m.foam_color);
        c |= range_slider(ui, &ranges::FOAM_ROUGHNESS, &mut m.foam_roughness);
        c |= range_slider(ui, &ranges::FOAM_STRENGTH, &mut m.foam_strength);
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
        c |= range_slider(ui, &ranges::PLANET_RADIUS, &mut m.planet_radius);
        c |= range_slider(
            ui,
            &ranges::DISPLACEMENT_LOD_BIAS,
            &mut m.displacement_lod_bias,
        );
    });
    c
}
