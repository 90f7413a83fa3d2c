//! The byte model of a step: what each pass reads and writes, against the floor and the
//! analytic minimum.
//!
//! Takes a step's [`OceanStepShape`], the sea (its foam grid and the levels the foam samples)
//! and what the step updates; produces [`OceanStepBytes`]. Plain Rust, unit-tested; the GPU
//! bench divides its measured times by these bytes (achieved bandwidth) and prints the table of
//! BENCHMARKS.md (`--bytes`). Per updated cascade, N² texels, F packed fields, B bytes per
//! output texel (8 for `Rgba16Float`, 16 for `Rgba32Float`), two output textures:
//!
//! - the Stockham FFT's rows read h₀ (16 B per bin) and write F × 8 B; its columns read them
//!   and write the two textures' level 0 (2 × B);
//! - the radix-2 baseline: the evolution as the rows, each of its 2 log₂N stages reads and
//!   writes F × 8 B (its butterfly table is not counted), then the assembly as the columns;
//! - the mips: each dispatch reads the level below its first once and writes its levels
//!   (`mips.rs`), both textures;
//! - the foam (N_f² foam texels, once per step): per cascade the two levels it is sampled at
//!   (at most N_f² texels each) of both textures, the foam state read and written (4 + 4 B), the
//!   foam texture (B) and its mips as above.
//!
//! The **floor** is every buffer and texture of the step read once and written once: h₀ read,
//! the packed fields written and read (the FFT's one round trip between its passes), the
//! output textures and every mip level written, the foam's sampled levels read, the foam state
//! read and written and the foam texture with its mips written. What the step moves beyond the
//! floor is the mips reading a level already written (level 0 of each chain, once) and, for the
//! baseline, its stages. The **analytic minimum** leaves out the FFT's round trip too (what any
//! implementation, one pass included, must move).

use super::{OceanPass, OceanStepShape, mips::mip_groups};
use crate::{foam::foam_lod, sea::OceanSea, settings::OceanFftAlgorithm};

/// Bytes of one step by the byte model (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct OceanStepBytes {
    /// Bytes each pass reads and writes, in the step's order.
    pub passes: Vec<(OceanPass, f64)>,
    /// Every buffer and texture read once and written once, bytes.
    pub floor: f64,
    /// The analytic minimum: the floor without the FFT's round trip, bytes.
    pub minimum: f64,
}

impl OceanStepBytes {
    /// Bytes of the whole step.
    pub fn total(&self) -> f64 {
        self.passes.iter().map(|(_, bytes)| bytes).sum()
    }

    /// Bytes of `pass` (0 when the step does not run it).
    pub fn of(&self, pass: OceanPass) -> f64 {
        self.passes
            .iter()
            .filter(|(p, _)| *p == pass)
            .map(|(_, bytes)| bytes)
            .sum()
    }
}

/// Texels of the levels `first .. first + count` of an `size`² chain.
fn level_texels(size: u32, first: u32, count: u32) -> f64 {
    (first..first + count)
        .map(|level| f64::from(size >> level).powi(2))
        .sum()
}

/// Bytes the mips dispatches of one `size`² texture move (B bytes per texel): each reads its
/// source level once and writes its levels.
fn chain_bytes(size: u32, per_dispatch: u32, texel_bytes: f64) -> f64 {
    mip_groups(size, per_dispatch)
        .iter()
        .map(|group| {
            texel_bytes
                * (f64::from(group.source_size).powi(2)
                    + level_texels(size, group.first, group.count))
        })
        .sum()
}

impl OceanStepShape {
    /// The bytes of a step of `sea` that updates `cascades` cascades of `fields` packed fields,
    /// with output texels of `texel_bytes` bytes and the foam pass when `write_foam`.
    pub fn bytes(
        &self,
        sea: &OceanSea,
        cascades: u32,
        fields: u32,
        texel_bytes: f64,
        write_foam: bool,
    ) -> OceanStepBytes {
        let n = self.fft_size;
        let n2 = f64::from(n).powi(2);
        let c = f64::from(cascades);
        let h0 = 16.0 * n2 * c;
        let packed = 8.0 * f64::from(fields) * n2 * c;
        let outputs = 2.0 * texel_bytes * n2 * c;
        let chain_writes = 2.0 * texel_bytes * level_texels(n, 1, n.ilog2()) * c;
        let mut passes = match self.algorithm {
            OceanFftAlgorithm::Stockham => vec![
                (OceanPass::FftRows, h0 + packed),
                (OceanPass::FftColumns, packed + outputs),
            ],
            OceanFftAlgorithm::Radix2Baseline => vec![
                (OceanPass::Radix2Evolve, h0 + packed),
                (
                    OceanPass::Radix2Butterfly,
                    2.0 * f64::from(n.ilog2()) * 2.0 * packed,
                ),
                (OceanPass::Assemble, packed + outputs),
            ],
        };
        passes.push((
            OceanPass::Mips,
            2.0 * chain_bytes(n, self.mip_levels_per_dispatch, texel_bytes) * c,
        ));
        let mut floor = h0 + 2.0 * packed + outputs + chain_writes;
        let mut minimum = h0 + outputs + chain_writes;
        if write_foam {
            let nf = self.foam_size;
            let foam_texels = f64::from(nf).powi(2);
            // Per cascade, the two levels it is sampled at, of both textures.
            let sampled: f64 = sea
                .bands
                .iter()
                .map(|band| {
                    let lod = foam_lod(sea.first_tile(), nf, band.tile_length, n).floor() as u32;
                    (lod..=lod + 1)
                        .map(|level| f64::from((n >> level.min(n.ilog2())).max(1)).powi(2))
                        .map(|texels| texels.min(foam_texels))
                        .sum::<f64>()
                        * 2.0
                        * texel_bytes
                })
                .sum();
            let state = 8.0 * foam_texels;
            let texture = texel_bytes * (foam_texels + level_texels(nf, 1, nf.ilog2()));
            passes.push((
                OceanPass::Foam,
                sampled
                    + state
                    + texel_bytes * foam_texels
                    + chain_bytes(nf, self.mip_levels_per_dispatch, texel_bytes),
            ));
            floor += sampled + state + texture;
            minimum += state + texture;
        }
        OceanStepBytes {
            passes,
            floor,
            minimum,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::{OceanCascade, OceanCascadeLayout, OceanSettings};

    fn sea(n: u32, cascades: usize) -> OceanSea {
        OceanSea::new(&OceanSettings {
            fft_size: n,
            cascade_layout: OceanCascadeLayout::Explicit,
            cascades: [1000.0, 160.0, 26.0, 4.3][..cascades]
                .iter()
                .map(|&tile_length| OceanCascade { tile_length })
                .collect(),
            ..Default::default()
        })
    }

    /// At 4 × 512², all eight fields and foam, the step moves at most 1.5 × its floor in at
    /// most five dispatches, at either precision, on a device that binds every level.
    #[test]
    fn the_step_moves_little_more_than_its_floor() {
        for (n, cascades) in [(64, 4), (256, 3), (512, 4), (1024, 4)] {
            let sea = sea(n, cascades);
            let shape = OceanStepShape::of(&sea, 10);
            for texel_bytes in [8.0, 16.0] {
                let bytes = shape.bytes(&sea, cascades as u32, 4, texel_bytes, true);
                let ratio = bytes.total() / bytes.floor;
                assert!(
                    (1.0..=1.5).contains(&ratio),
                    "{cascades}×{n}², B = {texel_bytes}: {ratio}"
                );
                assert!(bytes.minimum < bytes.floor);
            }
            assert!(shape.dispatch_count(true) <= 5);
        }
    }

    /// The mips read each chain's level 0 once and write every level once: at 512², one
    /// dispatch moves (1 + 1/3 − 1/(3·512²)) N² texels per texture.
    #[test]
    fn one_dispatch_reads_level_zero_once() {
        let per_texture = chain_bytes(512, 10, 1.0);
        let written = (1.0 - 1.0 / (512.0 * 512.0)) / 3.0;
        assert!((per_texture / (512.0 * 512.0) - (1.0 + written)).abs() < 1e-12);
        // Two levels per dispatch: levels 2, 4, 6 and 8 are read again.
        let again: f64 = [2, 4, 6, 8]
            .map(|level| f64::from(512u32 >> level).powi(2))
            .iter()
            .sum();
        assert_eq!(chain_bytes(512, 2, 1.0), per_texture + again);
        // The model's passes are the shape's dispatches'.
        let sea = sea(512, 4);
        let shape = OceanStepShape::of(&sea, 10);
        let bytes = shape.bytes(&sea, 4, 4, 16.0, true);
        let passes: Vec<OceanPass> = bytes.passes.iter().map(|(p, _)| *p).collect();
        let dispatched: Vec<OceanPass> = shape.dispatches(true).iter().map(|(p, _)| *p).collect();
        assert_eq!(passes, dispatched);
    }
}
