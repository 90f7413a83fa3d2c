//! The panel's read-outs: what the ocean costs, and what sea it simulates.
//!
//! Takes Bevy's diagnostics, the [`OceanSea`] and the texture precision; produces rows of text
//! (the sea state's formatted once per sea revision) drawn in the panel.

use bevy::{diagnostic::FrameTimeDiagnosticsPlugin, ecs::entity::Entity, time::TimeUpdateStrategy};
use bevy_egui::egui::{self, RichText, Ui};

use super::{PanelInputs, widgets::section};
use crate::{
    quality::{ocean_gpu_time_ms, ocean_pass_times_ms},
    sea::OceanSea,
    sim::OceanTexturePrecision,
    surface::OceanViewCost,
};

/// Frame rate and the GPU time of every ocean pass.
pub(super) fn performance(ui: &mut Ui, inputs: &PanelInputs) {
    section(ui, "Performance", true, |ui| {
        let store = &inputs.diagnostics;
        let fps = store
            .get(&FrameTimeDiagnosticsPlugin::FPS)
            .and_then(bevy::diagnostic::Diagnostic::smoothed);
        let frame = store
            .get(&FrameTimeDiagnosticsPlugin::FRAME_TIME)
            .and_then(bevy::diagnostic::Diagnostic::smoothed);
        let manual_time = inputs
            .time_strategy
            .as_ref()
            .is_some_and(|s| !matches!(**s, TimeUpdateStrategy::Automatic));
        ui.label(match (fps, frame) {
            // A hand-stepped app (headless) advances time by a fixed step: no frame rate.
            _ if manual_time => "frame rate: fixed time step (stepped by hand)".to_string(),
            (Some(fps), Some(ms)) => format!("{fps:.0} FPS, {ms:.2} ms per frame"),
            _ => "FPS: measuring…".into(),
        });
        let passes = ocean_pass_times_ms(store);
        if passes.is_empty() {
            ui.label(RichText::new("GPU time per pass: not reported").weak())
                .on_hover_text(
                    "Bevy's render diagnostics time the passes with timestamp queries, which \
                     this adapter does not have",
                );
        } else {
            egui::Grid::new("ocean_gpu_times")
                .num_columns(2)
                .show(ui, |ui| {
                    for (pass, ms) in &passes {
                        ui.label(pass);
                        ui.label(format!("{:.1} µs", ms * 1000.0));
                        ui.end_row();
                    }
                    if let Some(total) = ocean_gpu_time_ms(store) {
                        ui.label(RichText::new("simulation per frame, GPU").strong());
                        ui.label(RichText::new(format!("{:.1} µs", total * 1000.0)).strong());
                        ui.end_row();
                    }
                });
        }
        views(ui, inputs);
    });
}

/// The views: each one's size, the cascades it needs (the simulation updates their union) and
/// what its passes cost the render thread and the GPU (the ocean's surface and the rest of its
/// scene; the shared simulation is in the rows above).
fn views(ui: &mut Ui, inputs: &PanelInputs) {
    let Some(views) = inputs.views.as_deref().filter(|v| !v.cameras.is_empty()) else {
        return;
    };
    let cost = |camera: &Entity| inputs.view_costs.as_deref().and_then(|c| c.get(*camera));
    const COST_HOVER: &str = "the view's passes: GPU time (timestamp queries, where the adapter \
        has them; a software rasteriser's do not contain its rasterisation) and the render \
        thread's time recording them";
    if let [camera] = views.cameras.as_slice() {
        ui.label(format!("view: {}", view_cost_text(cost(camera))))
            .on_hover_text(COST_HOVER);
        return;
    }
    ui.label(format!(
        "{} views: each draws its own surface, the simulation is shared",
        views.cameras.len()
    ));
    egui::Grid::new("ocean_views")
        .num_columns(4)
        .show(ui, |ui| {
            for (i, camera) in views.cameras.iter().enumerate() {
                let Ok((c, name)) = inputs.cameras.get(*camera) else {
                    continue;
                };
                ui.label(name.map_or_else(|| format!("camera {camera}"), ToString::to_string));
                ui.label(
                    c.physical_viewport_size()
                        .map_or("size unknown".into(), |s| format!("{}×{} px", s.x, s.y)),
                );
                let cascades = views.cascades.get(i).copied().unwrap_or(0);
                ui.label(format!("{} cascade(s)", cascades.count_ones()));
                ui.label(view_cost_text(cost(camera)))
                    .on_hover_text(COST_HOVER);
                ui.end_row();
            }
        });
}

/// A view's cost as the panel writes it.
fn view_cost_text(cost: Option<&OceanViewCost>) -> String {
    match cost {
        None => "cost: measuring…".into(),
        Some(OceanViewCost {
            gpu_ms: Some(gpu),
            cpu_ms,
            ..
        }) => format!("GPU {gpu:.2} ms, CPU {cpu_ms:.2} ms"),
        Some(OceanViewCost { cpu_ms, .. }) => format!("GPU not timed, CPU {cpu_ms:.2} ms"),
    }
}

/// One row of the sea state section: a label, its value and, for the figures that follow a
/// published law or need a word of explanation, what the figure is (shown on hover). The values
/// stay short so that the panel keeps its width in a small window.
#[derive(Debug)]
pub(super) struct SeaStateRow {
    /// The row's label.
    pub label: String,
    /// The figure.
    pub value: String,
    /// What the figure is, or the law it follows.
    pub hover: Option<&'static str>,
}

/// The rows of the sea state section: wave heights, slopes and whitecaps beside the measured
/// ocean, peak, Beaufort, the grid and the bands of `sea` (and the texture precision, when
/// known). The panel formats them once per sea revision, not every frame.
pub(super) fn sea_state_rows(
    sea: &OceanSea,
    precision: Option<OceanTexturePrecision>,
) -> Vec<SeaStateRow> {
    let mut rows = Vec::new();
    let mut row = |label: &str, value: String, hover: Option<&'static str>| {
        rows.push(SeaStateRow {
            label: label.to_string(),
            value,
            hover,
        });
    };
    row(
        "significant wave height",
        format!(
            "{:.2} m ({:.2} m full)",
            sea.significant_wave_height, sea.continuous_wave_height
        ),
        Some(
            "4 σ of the simulated cascades' surface; in brackets, of the continuous spectrum \
             integrated over every wavelength",
        ),
    );
    row(
        "  measured ocean",
        format!("{:.2} m", sea.law_wave_height),
        Some(
            "Kahma & Calkoen (1992) for a fetch-limited sea, Pierson–Moskowitz (1964) when \
             fully developed",
        ),
    );
    row(
        "mean-square slope",
        format!("{:.4}", sea.rendered_slope_variance()),
        Some(
            "what the material renders: the simulated waves' slopes plus the roughness it adds \
             for the shorter, unresolved waves",
        ),
    );
    row(
        "  simulated + roughness",
        format!(
            "{:.4} + {:.4}",
            sea.simulated_slope_variance, sea.unresolved_slope_variance
        ),
        None,
    );
    row(
        "  measured ocean",
        format!("{:.4}", sea.cox_munk_slope_variance()),
        Some("Cox & Munk (1954), clean surface: 0.003 + 5.12·10⁻³ U₁₀"),
    );
    row(
        "whitecaps, measured",
        format!(
            "{:.2} % of the sea",
            100.0 * sea.monahan_whitecap_fraction()
        ),
        Some("Monahan & O'Muircheartaigh (1980): W = 3.84·10⁻⁶ U₁₀^3.41"),
    );
    let breaking = &sea.breaking;
    row(
        "  breaking where J₁ <",
        if breaking.deviations.is_finite() {
            format!(
                "{:.3} ({:.2} σ_J below 1, σ_J {:.3})",
                breaking.threshold, breaking.deviations, breaking.jacobian_deviation
            )
        } else {
            format!("{:.3} (no whitecaps)", breaking.threshold)
        },
        Some(
            "the foam threshold from the sea state: as many standard deviations of the \
             physical surface's Jacobian below 1 as make the law's share of whitecaps",
        ),
    );
    row(
        "peak enhancement γ",
        format!("{:.2}", sea.peak_enhancement()),
        None,
    );
    row("peak period", format!("{:.1} s", sea.peak_period), None);
    row(
        "peak wavelength",
        format!("{:.1} m", sea.peak_wavelength),
        None,
    );
    row("Beaufort", format!("{}", sea.beaufort()), None);
    row(
        "grid",
        format!("N = {}, {} cascade(s)", sea.fft_size(), sea.cascade_count()),
        None,
    );
    for (i, (band, longest)) in sea.bands.iter().zip(&sea.longest_wavelengths).enumerate() {
        let longest = if longest.is_finite() {
            format!("{longest:.2} m")
        } else {
            "∞".into()
        };
        row(
            &format!("cascade {i}"),
            format!(
                "tile {:.1} m, waves {longest} – {:.2} m",
                band.tile_length,
                std::f64::consts::TAU / band.k_max
            ),
            None,
        );
    }
    if let Some(precision) = precision {
        row(
            "texture precision",
            format!("{precision:?}"),
            Some(
                "chosen at start-up: Full where the device can filter 32-bit float textures, else \
                 Half (or as the app inserted it)",
            ),
        );
    }
    rows
}

/// The sea state section, from [`sea_state_rows`].
pub(super) fn sea_state(ui: &mut Ui, rows: &[SeaStateRow]) {
    section(ui, "Sea state", true, |ui| {
        egui::Grid::new("ocean_sea_state")
            .num_columns(2)
            .show(ui, |ui| {
                for row in rows {
                    ui.label(&row.label);
                    let value = ui.label(&row.value);
                    if let Some(hover) = row.hover {
                        value.on_hover_text(hover);
                    }
                    ui.end_row();
                }
            });
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sea_state_has_a_row_per_cascade_and_the_precision() {
        let sea = OceanSea::default();
        let rows = sea_state_rows(&sea, Some(OceanTexturePrecision::Full));
        let labels: Vec<&str> = rows.iter().map(|row| row.label.as_str()).collect();
        assert_eq!(labels[0], "significant wave height");
        for i in 0..sea.bands.len() {
            assert!(
                labels.contains(&format!("cascade {i}").as_str()),
                "{labels:?}"
            );
        }
        assert_eq!(rows.last().unwrap().value, "Full");
        // Short values keep the panel narrow in a small window (the window test finds the
        // horizon right of it at 800×450).
        for row in &rows {
            assert!(row.value.chars().count() <= 36, "{:?} is long", row.value);
        }
        assert_eq!(sea_state_rows(&sea, None).len(), rows.len() - 1);
    }
}
