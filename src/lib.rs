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
//! The physics the code follows, formula by formula with its papers, is in `docs/physics.md`
//! in the repository; each module's documentation cites the papers it follows.
//!
//! ## Data flow
//!
//! Every arrow points one way; no module uses one to its right.
//!
//! ```text
//! OceanSettings ──► OceanSea ──► simulation (GPU) ──► OceanImages ──► material ──► surface
//!  (settings)        (sea)        (sim)                               (material)   (surface)
//!      ▲               │                ▲                                              │
//!      │               ├──► wave queries (query), bake, panel (gui)                   │
//!      │               └──► surface bounds, camera demand ──► OceanDemand ─────────────┘
//!   quality levels (quality)                                  (read by sim)
//! ```
//!
//! - [`settings`]: what a user sets, with the table of ranges ([`settings::ranges`]).
//! - [`sea`]: [`sea::OceanSea`], derived once per change: the validated settings clamped to the
//!   device ([`device`]), the spectrum ([`spectrum`]), the bands, the wave heights.
//! - [`sim`]: the GPU passes, from the sea and the clock to [`sim::OceanImages`]; the cameras'
//!   needs reach it as [`sim::OceanDemand`], written by [`surface::demand`].
//! - [`material`] samples the images; [`surface`] draws them on the clipmap; [`gui`] edits and
//!   reads out everything; [`query`] answers height queries on the CPU from the sea;
//!   [`buoyancy`] turns them into the forces on floating bodies (on Avian with feature `avian`).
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

pub mod buoyancy;
pub mod debug_texture;
pub mod device;
pub mod fft;
pub mod foam;
#[cfg(feature = "egui")]
pub mod gui;
pub mod headless;
pub mod material;
pub mod quality;
pub mod query;
pub mod readback;
pub mod reference;
pub mod sea;
pub mod settings;
pub mod sim;
pub mod sky;
pub mod spectrum;
pub mod spray;
pub mod surface;

use bevy::prelude::*;

/// Everything most apps need: `use bevy_ocean::prelude::*`.
pub mod prelude {
    pub use crate::OceanPlugin;
    pub use crate::buoyancy::OceanBuoyancy;
    #[cfg(feature = "avian")]
    pub use crate::buoyancy::avian::{OceanAvianPlugin, OceanBuoyancyState};
    #[cfg(feature = "egui")]
    pub use crate::gui::OceanEguiPlugin;
    pub use crate::material::{OceanDebugView, OceanMaterial, OceanSpecularModel};
    pub use crate::quality::{OceanQuality, OceanQualityController};
    pub use crate::query::{OceanWaterSample, OceanWaves};
    pub use crate::sea::OceanSea;
    pub use crate::settings::{
        OceanCascade, OceanDepth, OceanFftAlgorithm, OceanFields, OceanFoamSettings, OceanSettings,
    };
    pub use crate::sim::{
        OceanClock, OceanImages, OceanRenderSystems, OceanTexturePrecision, OceanUpdatePolicy,
    };
    pub use crate::sky::OceanSky;
    pub use crate::spray::OceanSpray;
    #[cfg(feature = "spray")]
    pub use crate::spray::hanabi::OceanSprayPlugin;
    pub use crate::surface::{OceanCamera, OceanExcludeCamera, OceanOrigin, OceanSurface};
}

pub use settings::OceanWarning;
pub use sim::OceanRenderSystems;

/// System sets of the ocean in the main world's `PostUpdate`, in this order; the render world's
/// are [`OceanRenderSystems`].
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum OceanSystems {
    /// Validates the settings and derives [`sea::OceanSea`].
    Derive,
    /// Advances the clock, replaces the textures when their size changes.
    Simulate,
}

/// The ocean: adds the GPU wave simulation driven by the [`settings::OceanSettings`] resource
/// (inserted with defaults if absent), writing the textures of [`sim::OceanImages`].
pub struct OceanPlugin;

impl Plugin for OceanPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins((
            sea::OceanSeaPlugin,
            sim::OceanSimulationPlugin,
            material::OceanMaterialPlugin,
            surface::OceanSurfacePlugin,
            sky::OceanSkyPlugin,
            query::OceanWavesPlugin,
            quality::OceanQualityPlugin,
        ));
    }
}

#[cfg(test)]
mod doc_files;

/// Held by the unit tests that load every core for minutes (the whitecap laws' many foam runs)
/// and by those that measure CPU time (the wave queries' worker share), so the measurement
/// does not run beside the load.
#[cfg(test)]
pub(crate) static CPU_HEAVY_TESTS: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Locks [`CPU_HEAVY_TESTS`] (a panicking holder does not poison it for the others).
#[cfg(test)]
pub(crate) fn cpu_heavy_test() -> std::sync::MutexGuard<'static, ()> {
    CPU_HEAVY_TESTS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::{Path, PathBuf};

    /// Every `.rs` file below `dir`.
    fn files(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("src is readable") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                files(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }

    /// A source file's code: comments and unit tests (from `#[cfg(test)]` on: they may reach
    /// across) left out.
    fn code_of(path: &Path) -> String {
        std::fs::read_to_string(path)
            .expect("a source file")
            .lines()
            .take_while(|line| line.trim() != "#[cfg(test)]")
            .filter(|line| !line.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// The first path segment after each `prefix` in `code` (`crate::a::x` and
    /// `crate::{a::x, b}` give `a` and `b` for the prefix `crate::`).
    fn first_segments(code: &str, prefix: &str) -> Vec<String> {
        let mut found = Vec::new();
        let mut rest = code;
        while let Some(at) = rest.find(prefix) {
            rest = &rest[at + prefix.len()..];
            let names: Vec<String> = if let Some(group) = rest.strip_prefix('{') {
                // The first segment of each item at depth 0.
                let (mut depth, mut items, mut item) = (0, Vec::new(), String::new());
                for c in group.chars() {
                    match c {
                        '{' => depth += 1,
                        '}' if depth == 0 => break,
                        '}' => depth -= 1,
                        ',' if depth == 0 => items.push(std::mem::take(&mut item)),
                        _ => {}
                    }
                    if depth == 0 && c != ',' {
                        item.push(c);
                    }
                }
                items.push(item);
                items
            } else {
                vec![rest.to_string()]
            };
            for name in names {
                let first: String = name
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !first.is_empty() {
                    found.push(first);
                }
            }
        }
        found
    }

    /// Panics with the cycle if a module of `graph` depends on itself through others.
    fn assert_acyclic(graph: &BTreeMap<String, BTreeSet<String>>) {
        // Depth-first search; a module on the current path reached again is a cycle.
        fn visit<'a>(
            module: &'a str,
            graph: &'a BTreeMap<String, BTreeSet<String>>,
            path: &mut Vec<&'a str>,
            done: &mut BTreeSet<&'a str>,
        ) {
            if done.contains(module) {
                return;
            }
            if let Some(start) = path.iter().position(|m| *m == module) {
                panic!("module cycle: {} -> {module}", path[start..].join(" -> "));
            }
            path.push(module);
            for next in graph.get(module).into_iter().flatten() {
                visit(next, graph, path, done);
            }
            path.pop();
            done.insert(module);
        }
        let mut done = BTreeSet::new();
        for module in graph.keys() {
            visit(module, graph, &mut Vec::new(), &mut done);
        }
    }

    fn src() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
    }

    /// The top-level modules each top-level module's code uses (`crate::<module>`).
    fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
        let src = src();
        let mut paths = Vec::new();
        files(&src, &mut paths);
        let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for path in paths {
            let relative = path.strip_prefix(&src).expect("under src");
            let module = relative
                .components()
                .next()
                .and_then(|c| c.as_os_str().to_str())
                .map(|name| name.trim_end_matches(".rs").to_string())
                .expect("a module");
            if module == "lib" {
                continue;
            }
            let uses = graph.entry(module.clone()).or_default();
            for first in first_segments(&code_of(&path), "crate::") {
                if first != module && first != "prelude" {
                    uses.insert(first);
                }
            }
        }
        graph
    }

    /// The data flow of the crate docs: no module depends on itself through others.
    #[test]
    fn the_module_graph_has_no_cycle() {
        let graph = module_graph();
        assert!(graph.contains_key("sim") && graph.contains_key("surface"));
        assert_acyclic(&graph);
        // The arrows the docs draw.
        let uses = |a: &str, b: &str| graph.get(a).is_some_and(|set| set.contains(b));
        assert!(uses("material", "sim") && uses("surface", "material") && uses("sim", "sea"));
        assert!(!uses("sim", "surface") && !uses("sim", "material") && !uses("sea", "sim"));
    }

    /// The files of `sim/` use each other (`super::<file>`, `crate::sim::<file>`) one way:
    /// the stages import what came before them, never back.
    #[test]
    fn the_simulation_files_import_each_other_without_a_cycle() {
        let dir = src().join("sim");
        let stems: BTreeSet<String> = std::fs::read_dir(&dir)
            .expect("src/sim is readable")
            .filter_map(|entry| {
                let path = entry.expect("an entry").path();
                let stem = path.file_stem()?.to_str()?.to_string();
                (path.extension().is_some_and(|e| e == "rs") && stem != "mod").then_some(stem)
            })
            .collect();
        assert!(stems.contains("plan") && stems.contains("node") && stems.contains("buffers"));
        let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for stem in &stems {
            let code = code_of(&dir.join(format!("{stem}.rs")));
            let uses = graph.entry(stem.clone()).or_default();
            for first in first_segments(&code, "super::")
                .into_iter()
                .chain(first_segments(&code, "crate::sim::"))
            {
                if stems.contains(&first) && &first != stem {
                    uses.insert(first);
                }
            }
        }
        assert_acyclic(&graph);
        let uses = |a: &str, b: &str| graph.get(a).is_some_and(|set| set.contains(b));
        assert!(uses("node", "plan") && uses("plan", "buffers"));
        assert!(!uses("buffers", "plan") && !uses("gpu_types", "plan"));
    }

    /// The step state has one writer, the plan: no other file of the crate takes it mutably.
    #[test]
    fn only_the_plan_writes_the_step_state() {
        let src = src();
        let mut paths = Vec::new();
        files(&src, &mut paths);
        let writers: Vec<String> = paths
            .iter()
            .filter(|path| {
                let code = code_of(path).replace(char::is_whitespace, "");
                code.contains("ResMut<OceanStepState>")
                    || code.contains("ResMut<plan::OceanStepState>")
                    || code.contains("&mutOceanStepState")
            })
            .map(|path| {
                path.strip_prefix(&src)
                    .expect("under src")
                    .display()
                    .to_string()
            })
            .collect();
        assert_eq!(
            writers,
            ["sim/plan.rs"],
            "the files that write the step state"
        );
    }
}
