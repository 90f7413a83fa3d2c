//! The panel's debug section: the material's debug views, and any simulation texture of any
//! cascade or its initial spectrum ([`crate::debug_texture`]).
//!
//! Takes the debug texture's settings, the material's debug view and the sea; produces their
//! edited copies and the debug image drawn in the panel.

use bevy_egui::egui::{self, RichText, Ui};

use super::widgets::section;
use crate::{
    debug_texture::{OceanDebugSource, OceanDebugTexture},
    material::OceanDebugView,
    sea::OceanSea,
    settings::ranges,
    sim::OceanImages,
};

/// The debug section: the material's view, and any texture of any cascade.
pub(super) fn debug_panel(
    ui: &mut Ui,
    debug: &mut OceanDebugTexture,
    view: Option<&mut OceanDebugView>,
    material_changed: &mut bool,
    texture: egui::TextureId,
    sea: &OceanSea,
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
                        OceanDebugView::Height,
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
                .default_range(debug.channel, sea.significant_wave_height as f32);
        }
        ui.add(
            egui::DragValue::new(&mut debug.offset)
                .speed(0.01)
                .range(ranges::DEBUG_OFFSET.min..=ranges::DEBUG_OFFSET.max)
                .prefix("offset "),
        );
        ui.add(
            egui::DragValue::new(&mut debug.scale)
                .speed(0.01)
                .range(ranges::DEBUG_SCALE.min..=ranges::DEBUG_SCALE.max)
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
