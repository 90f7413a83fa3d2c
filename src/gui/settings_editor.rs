//! The editor of every [`OceanSettings`] field, for any `egui::Ui`: [`ocean_settings_editor`].
//!
//! Takes a copy of the settings and an [`OceanEditorContext`] (the device's FFT limit, whether
//! a quality level owns the size, the sea); produces the settings edited with widgets drawn
//! from the table of ranges.

use bevy::reflect::GetPath;
use bevy_egui::egui::{self, RichText, Ui};

use super::widgets::{labelled_slider, range_slider, section};
use crate::{
    fft::{FFT_SIZES, MAX_FFT_SIZE},
    sea::OceanSea,
    settings::{
        DEFAULT_TILE_LENGTHS, MAX_CASCADES, OceanCascade, OceanCascadeLayout, OceanDepth,
        OceanFftAlgorithm, OceanFields, OceanSettings, ranges,
    },
};

/// What the settings editor needs to know besides the settings.
#[derive(Clone, Copy, Debug)]
pub struct OceanEditorContext<'a> {
    /// The largest FFT size the device runs (`OceanDeviceLimits`). Default [`MAX_FFT_SIZE`].
    pub max_fft_size: u32,
    /// A quality level owns N and the cascade count: their widgets are disabled.
    pub quality_owns_size: bool,
    /// The derived sea, for the read-outs next to the widgets (packed FFTs), if known.
    pub sea: Option<&'a OceanSea>,
    /// Simulated time now, s (shown next to the pause button), if known.
    pub seconds: Option<f64>,
}

impl Default for OceanEditorContext<'_> {
    fn default() -> Self {
        Self {
            max_fft_size: MAX_FFT_SIZE,
            quality_owns_size: false,
            sea: None,
            seconds: None,
        }
    }
}

/// Draws the editor of every field of `settings` into `ui` (sections "Wind and waves",
/// "Simulation" and "Foam"): sliders with units and input boxes from the table of ranges,
/// checkboxes, N and each cascade on/off with its tile (kept while off, in egui's memory).
/// Returns true when a value changed; the caller writes the settings back (validation happens
/// where it always does, in the plugin). Games embed it in their own windows.
pub fn ocean_settings_editor(
    ui: &mut Ui,
    settings: &mut OceanSettings,
    context: &OceanEditorContext,
) -> bool {
    let before = settings.clone();
    wind_and_waves(ui, settings);
    simulation(ui, settings, context);
    foam(ui, settings);
    *settings != before
}

/// A slider for every field of [`ranges::SCALAR_SETTINGS`] in `section`, in the table's order.
fn table_sliders(ui: &mut Ui, s: &mut OceanSettings, section: &str) {
    for range in ranges::SCALAR_SETTINGS
        .iter()
        .filter(|range| range.section == section)
    {
        if let Ok(value) = s.path_mut::<f32>(range.field) {
            range_slider(ui, range, value);
        }
    }
}

fn wind_and_waves(ui: &mut Ui, s: &mut OceanSettings) {
    section(ui, ranges::WAVES, true, |ui| {
        table_sliders(ui, s, ranges::WAVES);
        range_slider(ui, &ranges::WIND_DIRECTION, &mut s.wind_direction);
        range_slider(ui, &ranges::CURRENT_DIRECTION, &mut s.current_direction);
        let mut finite = matches!(s.depth, OceanDepth::Finite(_));
        let mut depth = match s.depth {
            OceanDepth::Finite(d) => d,
            OceanDepth::Deep => ranges::DEPTH.default,
        };
        ui.horizontal(|ui| {
            ui.checkbox(&mut finite, "finite depth");
            if finite {
                range_slider(ui, &ranges::DEPTH, &mut depth);
            }
        });
        s.depth = if finite {
            OceanDepth::Finite(depth)
        } else {
            OceanDepth::Deep
        };
        ui.checkbox(&mut s.capillary_waves, "capillary waves (surface tension)");
        ui.horizontal(|ui| {
            ui.add(egui::DragValue::new(&mut s.seed));
            ui.label("seed");
        });
    });
}

/// Every cascade slot: on, and its tile (kept while off).
#[derive(Clone, Debug, PartialEq)]
struct CascadeSlots([(bool, f32); MAX_CASCADES]);

impl Default for CascadeSlots {
    /// The default cascades, then each further slot a sixth of the one before.
    fn default() -> Self {
        let mut tile = DEFAULT_TILE_LENGTHS[0];
        Self(std::array::from_fn(|i| {
            tile = DEFAULT_TILE_LENGTHS.get(i).copied().unwrap_or(tile / 6.0);
            (false, tile)
        }))
    }
}

impl CascadeSlots {
    /// Keeps the slots in step with settings changed elsewhere (a preset, a file).
    fn sync(&mut self, settings: &OceanSettings) {
        let enabled: Vec<f32> = self
            .0
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, l)| *l)
            .collect();
        let current: Vec<f32> = settings.cascades.iter().map(|c| c.tile_length).collect();
        if enabled == current {
            return;
        }
        let defaults = Self::default();
        for (slot, default) in self.0.iter_mut().zip(defaults.0) {
            *slot = (false, if slot.0 { default.1 } else { slot.1 });
        }
        for (slot, length) in self.0.iter_mut().zip(current) {
            *slot = (true, length);
        }
    }

    fn cascades(&self) -> Vec<OceanCascade> {
        self.0
            .iter()
            .filter(|(on, _)| *on)
            .map(|&(_, tile_length)| OceanCascade { tile_length })
            .collect()
    }
}

/// The cascade layout: automatic (the count, and the derived tiles with why) or explicit.
/// Returns true when the layout is automatic (no tiles to edit). Switching to explicit starts
/// from the derived tiles.
fn cascade_layout(ui: &mut Ui, s: &mut OceanSettings, context: &OceanEditorContext) -> bool {
    let sea = context.sea;
    let before = s.cascade_layout;
    egui::ComboBox::from_label("cascade layout")
        .selected_text(format!("{:?}", s.cascade_layout))
        .show_ui(ui, |ui| {
            ui.selectable_value(
                &mut s.cascade_layout,
                OceanCascadeLayout::Auto,
                "Auto (tiles follow the sea)",
            );
            ui.selectable_value(
                &mut s.cascade_layout,
                OceanCascadeLayout::Explicit,
                "Explicit (tiles as given)",
            );
        });
    if before == OceanCascadeLayout::Auto
        && s.cascade_layout == OceanCascadeLayout::Explicit
        && let Some(sea) = sea
    {
        s.cascades = sea.settings.cascades.clone();
    }
    if s.cascade_layout != OceanCascadeLayout::Auto {
        return false;
    }
    let mut count = s.cascades.len().clamp(1, MAX_CASCADES);
    let changed = ui
        .add_enabled(
            !context.quality_owns_size,
            egui::Slider::new(&mut count, 1..=MAX_CASCADES).text("cascades"),
        )
        .changed();
    if changed {
        let defaults = CascadeSlots::default().0;
        s.cascades = (0..count)
            .map(|i| OceanCascade {
                tile_length: defaults[i].1,
            })
            .collect();
    }
    if let Some(sea) = sea {
        let tiles: Vec<f64> = sea.bands.iter().map(|b| b.tile_length).collect();
        let list: Vec<String> = tiles.iter().map(|t| format!("{t:.1} m")).collect();
        ui.label(format!("tiles {}", list.join(", ")));
        for line in crate::sea::layout::describe(
            &tiles,
            sea.peak_wavelength,
            sea.fft_size(),
            f64::from(sea.settings.samples_per_wavelength),
        ) {
            ui.label(RichText::new(line).weak());
        }
    }
    true
}

fn simulation(ui: &mut Ui, s: &mut OceanSettings, context: &OceanEditorContext) {
    section(ui, ranges::SIMULATION, false, |ui| {
        if context.quality_owns_size {
            ui.label(RichText::new("N and the cascade count follow the quality level").weak());
        }
        let automatic = cascade_layout(ui, s, context);
        ui.add_enabled_ui(!context.quality_owns_size, |ui| {
            egui::ComboBox::from_label("waves per cascade side N")
                .selected_text(format!("{0} × {0}", s.fft_size))
                .show_ui(ui, |ui| {
                    for n in FFT_SIZES.into_iter().filter(|&n| n <= context.max_fft_size) {
                        ui.selectable_value(&mut s.fft_size, n, format!("{n} × {n}"));
                    }
                });
            if automatic {
                return;
            }
            ui.label("cascades (longest tile first)");
            let id = ui.id().with("ocean_cascade_slots");
            let mut slots: CascadeSlots = ui.data_mut(|d| d.get_temp(id)).unwrap_or_default();
            slots.sync(s);
            let enabled = slots.0.iter().filter(|(on, _)| *on).count();
            let mut changed = false;
            for (i, (on, length)) in slots.0.iter_mut().enumerate() {
                ui.horizontal(|ui| {
                    // The last cascade that is on cannot be switched off.
                    ui.add_enabled_ui(!(*on && enabled == 1), |ui| {
                        changed |= ui.checkbox(on, format!("{i}")).changed();
                    });
                    ui.add_enabled_ui(*on, |ui| {
                        changed |= labelled_slider(ui, "", &ranges::TILE_LENGTH, length);
                    });
                });
            }
            if changed {
                s.cascades = slots.cascades();
            }
            ui.data_mut(|d| d.insert_temp(id, slots));
        });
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
        if let Some(sea) = context.sea {
            ui.label(format!(
                "packed FFTs per cascade: {} of 4",
                sea.packed_field_count
            ));
        }
        ui.add(
            egui::Slider::new(&mut s.cascades_per_frame, 0..=MAX_CASCADES as u32)
                .text("cascades updated per frame (0: all)"),
        );
        ui.checkbox(
            &mut s.skip_unresolved_cascades,
            "skip cascades finer than the camera resolves",
        );
        table_sliders(ui, s, ranges::SIMULATION);
        ui.horizontal(|ui| {
            let paused = s.time_scale == 0.0;
            if ui.button(if paused { "resume" } else { "pause" }).clicked() {
                s.time_scale = if paused {
                    ranges::TIME_SCALE.default
                } else {
                    0.0
                };
            }
            if let Some(seconds) = context.seconds {
                ui.label(format!("t = {seconds:.2} s"));
            }
        });
    });
}

fn foam(ui: &mut Ui, s: &mut OceanSettings) {
    section(ui, ranges::FOAM, false, |ui| {
        ui.checkbox(&mut s.foam.enabled, "foam");
        ui.checkbox(
            &mut s.foam.fixed_threshold,
            "fixed Jacobian threshold (off: whitecaps follow the law)",
        );
        table_sliders(ui, s, ranges::FOAM);
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_slots_start_with_the_default_cascades() {
        let slots = CascadeSlots::default();
        for (slot, tile) in slots.0.iter().zip(DEFAULT_TILE_LENGTHS) {
            assert_eq!(slot.1, tile);
        }
        let last = DEFAULT_TILE_LENGTHS[DEFAULT_TILE_LENGTHS.len() - 1];
        assert_eq!(slots.0[DEFAULT_TILE_LENGTHS.len()].1, last / 6.0);
        let mut synced = slots.clone();
        synced.sync(&OceanSettings::default());
        assert_eq!(synced.cascades(), OceanSettings::default().cascades);
    }
}
