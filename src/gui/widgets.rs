//! The panel's widgets: sliders drawn from the table of ranges, colour pickers, sections.
//!
//! Takes a value and its [`OceanRange`] (label, bounds, unit, scale, special value); produces
//! the widget and whether the value changed.

use bevy::prelude::*;
use bevy_egui::egui::{self, Ui};

use crate::settings::{OceanRange, OceanScale};

/// A slider over `range` (its label, unit and scale from the table), with an input box, and a
/// checkbox for the range's special value if it has one (the slider shows only without it).
/// Drawing never rewrites a value outside the range (validation owns the ranges); true when it
/// changed.
pub fn range_slider(ui: &mut Ui, range: &OceanRange, value: &mut f32) -> bool {
    let Some((special, meaning, manual)) = range.special else {
        return labelled_slider(ui, range.label, range, value);
    };
    ui.horizontal(|ui| {
        let mut on = *value == special;
        let mut changed = false;
        if ui
            .checkbox(&mut on, format!("{}: {meaning}", range.label))
            .changed()
        {
            *value = if on { special } else { manual };
            changed = true;
        }
        if !on {
            changed |= labelled_slider(ui, "", range, value);
        }
        changed
    })
    .inner
}

/// [`range_slider`] with another label (e.g. a cascade's).
pub fn labelled_slider(ui: &mut Ui, label: &str, range: &OceanRange, value: &mut f32) -> bool {
    let suffix = if range.unit.is_empty() || range.unit == "×" || range.unit == "°" {
        range.unit.to_string()
    } else {
        format!(" {}", range.unit)
    };
    let mut slider = egui::Slider::new(value, range.min..=range.max)
        .text(label)
        .suffix(suffix)
        .clamping(egui::SliderClamping::Edits);
    if range.scale == OceanScale::Logarithmic {
        slider = slider.logarithmic(true);
    }
    ui.add(slider).changed()
}

/// A linear colour picker for the RGB of a `LinearRgba`.
pub fn colour(ui: &mut Ui, label: &str, value: &mut LinearRgba) -> bool {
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

/// A colour picker for a radiance of about `scale` (the picker edits 0..1).
pub fn scaled_colour(ui: &mut Ui, label: &str, value: &mut LinearRgba, scale: f32) -> bool {
    let mut shown = LinearRgba::rgb(value.red, value.green, value.blue) / scale;
    let changed = colour(ui, label, &mut shown);
    if changed {
        (value.red, value.green, value.blue) =
            (shown.red * scale, shown.green * scale, shown.blue * scale);
    }
    changed
}

/// A collapsing section.
pub fn section(ui: &mut Ui, title: &str, open: bool, body: impl FnOnce(&mut Ui)) {
    egui::CollapsingHeader::new(title)
        .default_open(open)
        .show(ui, body);
}
