//! The panel's quality section: the level and the automatic controller's GPU-time budget.
//!
//! Takes the [`OceanQualityController`] if there is one and the measured GPU time; produces
//! the edited controller, or the command that inserts or removes it.

use bevy::prelude::*;
use bevy_egui::egui::{RichText, Ui};

use super::{
    PanelInputs,
    widgets::{range_slider, section},
};
use crate::{
    quality::{OceanQuality, OceanQualityController, ocean_gpu_time_ms},
    settings::ranges,
};

/// Quality levels and the GPU-time budget ([`OceanQualityController`]).
/// Returns the controller when a widget changed it.
pub(super) fn quality_panel(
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
            range_slider(ui, &ranges::BUDGET_MS, &mut edited.budget_ms);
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
