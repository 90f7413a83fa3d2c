//! The panel's read-outs: what the ocean costs, and what sea it simulates.

use bevy::{diagnostic::FrameTimeDiagnosticsPlugin, time::TimeUpdateStrategy};
use bevy_egui::egui::{self, RichText, Ui};

use super::{PanelInputs, widgets::section};
use crate::{
    quality::{ocean_gpu_time_ms, ocean_pass_times_ms},
    sea::OceanSea,
    sim::OceanTexturePrecision,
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
            ui.label(
                RichText::new(
                    "GPU time per pass: needs timestamp queries (not reported by this adapter)",
                )
                .weak(),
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
    });
}

/// The rows of the sea state section: wave heights, peak, Beaufort, the grid and the bands of
/// `sea` (and the texture precision, when known). The panel formats them once per sea
/// revision, not every frame.
pub(super) fn sea_state_rows(
    sea: &OceanSea,
    precision: Option<OceanTexturePrecision>,
) -> Vec<(String, String)> {
    let mut rows = Vec::new();
    let mut row = |label: &str, value: String| rows.push((label.to_string(), value));
    row(
        "significant wave height",
        format!(
            "{:.2} m simulated, {:.2} m full spectrum",
            sea.significant_wave_height, sea.continuous_wave_height
        ),
    );
    row(
        "  measured ocean",
        format!(
            "{:.2} m (Kahma–Calkoen 1992, Pierson–Moskowitz fully developed)",
            sea.law_wave_height
        ),
    );
    row(
        "mean-square slope",
        format!(
            "{:.4} ({:.4} simulated + {:.4} roughness)",
            sea.rendered_slope_variance(),
            sea.simulated_slope_variance,
            sea.unresolved_slope_variance
        ),
    );
    row(
        "  measured ocean",
        format!("{:.4} (Cox & Munk 1954)", sea.cox_munk_slope_variance()),
    );
    row(
        "whitecaps, measured",
        format!(
            "{:.2} % of the sea (Monahan & O'Muircheartaigh 1980)",
            100.0 * sea.monahan_whitecap_fraction()
        ),
    );
    row(
        "peak enhancement γ",
        format!("{:.2}", sea.spectrum.jonswap.gamma),
    );
    row("peak period", format!("{:.1} s", sea.peak_period));
    row("peak wavelength", format!("{:.1} m", sea.peak_wavelength));
    row("Beaufort", format!("{}", sea.beaufort()));
    row(
        "grid",
        format!("N = {}, {} cascade(s)", sea.fft_size(), sea.cascade_count()),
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
        );
    }
    if let Some(precision) = precision {
        row(
            "texture precision",
            format!("{precision:?} (chosen at start-up)"),
        );
    }
    rows
}

/// The sea state section, from [`sea_state_rows`].
pub(super) fn sea_state(ui: &mut Ui, rows: &[(String, String)]) {
    section(ui, "Sea state", true, |ui| {
        egui::Grid::new("ocean_sea_state")
            .num_columns(2)
            .show(ui, |ui| {
                for (label, value) in rows {
                    ui.label(label);
                    ui.label(value);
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
        let labels: Vec<&str> = rows.iter().map(|(label, _)| label.as_str()).collect();
        assert_eq!(labels[0], "significant wave height");
        for i in 0..sea.bands.len() {
            assert!(
                labels.contains(&format!("cascade {i}").as_str()),
                "{labels:?}"
            );
        }
        assert_eq!(rows.last().unwrap().1, "Full (chosen at start-up)");
        assert_eq!(sea_state_rows(&sea, None).len(), rows.len() - 1);
    }
}
