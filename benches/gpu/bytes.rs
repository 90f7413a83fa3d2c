//! The byte model in the bench's columns: takes a configuration, its frame statistics, the bytes
//! per output texel and the device's mip levels per dispatch, and produces the bytes of each
//! column (first FFT pass, second, assembly, mips, foam) and the step's analytic minimum, from
//! the crate's model (`OceanStepShape::bytes`, whose docs define it); and `--bytes`, the table of
//! the key configurations' bytes against their floor and their dispatches (no GPU).

use std::fmt::Write as _;

use bevy_ocean::{
    prelude::OceanSea,
    settings::{OceanFftAlgorithm, OceanFields},
    sim::{OceanFrameStats, OceanPass, OceanStepShape},
};

use crate::{PASSES, sweep::Config};

/// The bench's byte columns, in order.
const COLUMNS: [&[OceanPass]; PASSES] = [
    &[OceanPass::FftRows, OceanPass::Radix2Evolve],
    &[OceanPass::FftColumns, OceanPass::Radix2Butterfly],
    &[OceanPass::Assemble],
    &[OceanPass::Mips],
    &[OceanPass::Foam],
];

/// Bytes each column moves per step, and the step's analytic minimum.
pub(crate) fn pass_bytes(
    config: &Config,
    stats: &OceanFrameStats,
    texel_bytes: f64,
    mip_levels_per_dispatch: u32,
) -> ([f64; PASSES], f64) {
    let sea = OceanSea::new(&config.settings());
    let bytes = OceanStepShape::of(&sea, mip_levels_per_dispatch).bytes(
        &sea,
        stats.cascades,
        stats.fields,
        texel_bytes,
        stats.textures == 3,
    );
    let columns = COLUMNS.map(|passes| passes.iter().map(|&pass| bytes.of(pass)).sum());
    (columns, bytes.minimum)
}

/// The Markdown table of `--bytes`: for 4×64², 3×256², 4×512² and 4×1024² all + foam with
/// either FFT, at both precisions, on a device that binds every mip level and on one with
/// WebGPU's default four storage textures per stage: the step's MB, its floor's, their ratio and
/// the dispatches.
pub(crate) fn table() -> String {
    let mut out = String::from(
        "| configuration | texel | mip levels per dispatch | step MB | floor MB | step / floor | \
         analytic minimum MB | dispatches |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for (n, cascades) in [(64, 4), (256, 3), (512, 4), (1024, 4)] {
        for algorithm in [
            OceanFftAlgorithm::Stockham,
            OceanFftAlgorithm::Radix2Baseline,
        ] {
            let config = Config {
                n,
                cascades,
                fields: OceanFields::All,
                algorithm,
                cascades_per_frame: 0,
                quality: None,
                step_timing_only: false,
            };
            let sea = OceanSea::new(&config.settings());
            for (texel, texel_bytes) in [("rgba16f", 8.0), ("rgba32f", 16.0)] {
                for levels in [10, 2] {
                    let shape = OceanStepShape::of(&sea, levels);
                    let bytes = shape.bytes(&sea, cascades as u32, 4, texel_bytes, true);
                    let _ = writeln!(
                        out,
                        "| {} | {texel} | {levels} | {:.2} | {:.2} | {:.2} | {:.2} | {} |",
                        config.name(),
                        bytes.total() / 1e6,
                        bytes.floor / 1e6,
                        bytes.total() / bytes.floor,
                        bytes.minimum / 1e6,
                        shape.dispatch_count(true),
                    );
                }
            }
        }
    }
    out
}
