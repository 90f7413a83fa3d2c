#![warn(missing_docs)]
#![cfg_attr(docsrs, feature(doc_cfg))]
//! # bevy_ocean
//!
//! A real-time, physically based ocean for Bevy.
//!
//! ## Technique
//!
//! The sea surface is a sum of random waves whose energy follows an empirical spectrum
//! (Tessendorf, *Simulating Ocean Water*, 2004):
//!
//! - **Spectrum** ([`spectrum`]): JONSWAP with a fetch clamp at the fully developed sea,
//!   Kitaigorodskii's depth attenuation (TMA), Donelan–Banner directional spreading with
//!   Horvath's swell (*Empirical directional wave spectra for computer graphics*, 2015), and
//!   finite-depth dispersion with capillary waves. Every cascade simulates a disjoint
//!   wavenumber band; initial amplitudes come from deterministic Gaussian pairs keyed by the
//!   signed wavenumber index, so changing the FFT size keeps the long waves.
//! - **Evolution**: exact, periodic phases (frequencies quantised to the loop period, time
//!   reduced in integer ticks), so the ocean never drifts, even after days.
//! - **Fields**: height, choppy horizontal displacement, slopes and displacement derivatives
//!   through inverse FFTs, eight real fields packed into four complex transforms; the Jacobian
//!   of the displacement drives foam.
//! - **Reference** ([`mod@reference`]): the whole simulation in f64 on the CPU (rustfft), the
//!   ground truth of the GPU tests.
//!
//! Corrections to the design document are listed in each module's documentation.
//!
//! ## Quick start
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_ocean::prelude::*;
//!
//! App::new()
//!     .add_plugins((DefaultPlugins, OceanPlugin))
//!     // Optional: every field has a default (a 10 m/s wind over 100 km).
//!     .insert_resource(OceanSettings {
//!         wind_speed: 15.0,
//!         ..default()
//!     })
//!     .run();
//! ```
//!
//! The simulation's output textures are in [`sim::OceanImages`]; their layout is documented
//! there.

pub mod debug_texture;
pub mod fft;
#[cfg(feature = "egui")]
pub mod gui;
pub mod material;
pub mod quality;
pub mod query;
pub mod readback;
pub mod reference;
pub mod settings;
pub mod sim;
pub mod sky;
pub mod spectrum;
pub mod surface;

use bevy::prelude::*;

/// Everything most apps need: `use bevy_ocean::prelude::*`.
pub mod prelude {
    pub use crate::OceanPlugin;
    #[cfg(feature = "egui")]
    pub use crate::gui::OceanEguiPlugin;
    pub use crate::material::{OceanDebugView, OceanMaterial, OceanSpecularModel};
    pub use crate::quality::{OceanQuality, OceanQualityController};
    pub use crate::query::{OceanWaterSample, OceanWaves};
    pub use crate::settings::{
        OceanCascade, OceanDepth, OceanFftAlgorithm, OceanFields, OceanFoamSettings, OceanSettings,
    };
    pub use crate::sim::{OceanClock, OceanImages, OceanTexturePrecision, OceanUpdatePolicy};
    pub use crate::sky::OceanSky;
    pub use crate::surface::{OceanCamera, OceanSurface};
}

/// The ocean: adds the GPU wave simulation driven by the [`settings::OceanSettings`] resource
/// (inserted with defaults if absent), writing the textures of [`sim::OceanImages`].
pub struct OceanPlugin;

impl Plugin for OceanPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins((
            sim::OceanSimulationPlugin,
            material::OceanMaterialPlugin,
            surface::OceanSurfacePlugin,
            sky::OceanSkyPlugin,
            query::OceanWavesPlugin,
            quality::OceanQualityPlugin,
        ));
    }
}
