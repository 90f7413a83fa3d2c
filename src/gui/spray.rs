//! The panel's spray section: [`OceanSpray`] live, and what it throws.
//!
//! Takes the app's [`OceanSpray`] (inserted by feature `spray`'s plugin; no section without it)
//! and its [`OceanSprayStats`]; produces the edited settings when a widget changed them.

use bevy_egui::egui::{RichText, Ui};

use super::widgets::{range_slider, section};
use crate::{
    settings::{OceanRange, ranges},
    spray::{OceanSpray, OceanSprayStats},
};

/// A whole-number field on a slider of its range.
fn count_slider(ui: &mut Ui, range: &OceanRange, value: &mut u32) {
    let mut shown = *value as f32;
    if range_slider(ui, range, &mut shown) {
        *value = shown.round() as u32;
    }
}

/// The spray section; returns the settings when a widget changed them.
pub(super) fn spray_panel(
    ui: &mut Ui,
    spray: &OceanSpray,
    stats: Option<&OceanSprayStats>,
) -> Option<OceanSpray> {
    let mut edited = spray.clone();
    section(ui, "Spray", false, |ui| {
        ui.checkbox(
            &mut edited.enabled,
            "spray from breaking crests (off at the low level)",
        );
        for (range, value) in [
            (&ranges::SPRAY_MIN_WIND, &mut edited.min_wind),
            (&ranges::SPRAY_WIND_RAMP, &mut edited.wind_ramp),
            (&ranges::SPRAY_DENSITY, &mut edited.density),
            (&ranges::SPRAY_RADIUS, &mut edited.radius),
            (&ranges::SPRAY_CLEARANCE, &mut edited.clearance),
            (&ranges::SPRAY_LIFT, &mut edited.lift),
            (&ranges::SPRAY_WIND_SHARE, &mut edited.wind_share),
            (&ranges::SPRAY_DRAG, &mut edited.drag),
            (&ranges::SPRAY_LIFETIME, &mut edited.lifetime),
            (&ranges::SPRAY_SIZE, &mut edited.size),
            (&ranges::SPRAY_OPACITY, &mut edited.opacity),
        ] {
            range_slider(ui, range, value);
        }
        count_slider(ui, &ranges::SPRAY_SAMPLES, &mut edited.samples);
        count_slider(ui, &ranges::SPRAY_MAX_PARTICLES, &mut edited.max_particles);
        if let Some(stats) = stats.filter(|s| s.seconds > 0.0) {
            let rate = stats.planned as f64 / stats.seconds;
            ui.label(
                RichText::new(format!(
                    "{rate:.0} particles per simulated second on average; {} emitted, {} over the cap",
                    stats.emitted, stats.clipped
                ))
                .weak(),
            );
        }
    });
    (edited != *spray).then_some(edited)
}
