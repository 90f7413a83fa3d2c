//! The byte model: takes a configuration, its frame statistics and the bytes per output texel,
//! and produces the bytes each pass moves per step and the step's analytic minimum (the model
//! is in the bench's module docs, `main.rs`).

use bevy_ocean::{prelude::OceanSea, settings::OceanFftAlgorithm, sim::OceanFrameStats};

use crate::{PASSES, sweep::Config};

/// Texels of a full mip chain above level 0 of an `n`² texture, in units of texels.
fn mip_texels(n: u32) -> f64 {
    let mut texels = 0.0;
    let mut size = n / 2;
    while size >= 1 {
        texels += f64::from(size) * f64::from(size);
        size /= 2;
    }
    texels
}

/// Bytes each pass moves per step, in the bench's columns (first FFT pass, second, assembly,
/// mips, foam), and the step's analytic minimum (see the module docs).
pub(crate) fn pass_bytes(
    config: &Config,
    stats: &OceanFrameStats,
    texel_bytes: f64,
) -> ([f64; PASSES], f64) {
    let n2 = f64::from(config.n) * f64::from(config.n);
    let c = f64::from(stats.cascades);
    let f = f64::from(stats.fields);
    let foam = stats.textures == 3;
    // The displacement and derivatives textures of every updated cascade.
    let outputs = 2.0 * texel_bytes * n2 * c;
    let packed = 8.0 * f * n2 * c;
    let h0 = 16.0 * n2 * c;
    let (first, second, assemble) = match config.algorithm {
        // Rows: h₀ in, the packed fields out; columns: the fields in, the textures out.
        OceanFftAlgorithm::Stockham => (h0 + packed, packed + outputs, 0.0),
        // Evolution, 2 log₂N stages each reading and writing every field, then the assembly.
        OceanFftAlgorithm::Radix2Baseline => (
            h0 + packed,
            2.0 * f64::from(config.n.ilog2()) * 2.0 * packed,
            packed + outputs,
        ),
    };
    // Each level reads the four texels under each of its texels and writes it.
    let mips = 5.0 * 2.0 * texel_bytes * mip_texels(config.n) * c;
    let (foam_bytes, foam_minimum) = if foam {
        let sea = OceanSea::new(&config.settings());
        let nf = sea.foam_size;
        let foam_texels = f64::from(nf) * f64::from(nf);
        // Per cascade, the two levels it is sampled at (at most the foam grid's texels each),
        // of both textures; the foam state read and written; the foam texture and its mips.
        let sampled: f64 = (0..sea.cascade_count())
            .map(|layer| {
                let lod = sea
                    .bands
                    .get(layer as usize)
                    .map_or(0.0, |band| {
                        bevy_ocean::foam::foam_lod(sea.first_tile(), nf, band.tile_length, config.n)
                    })
                    .floor() as u32;
                (lod..=lod + 1)
                    .map(|level| {
                        let side = f64::from((config.n >> level.min(config.n.ilog2())).max(1));
                        (side * side).min(foam_texels)
                    })
                    .sum::<f64>()
                    * 2.0
                    * texel_bytes
            })
            .sum();
        let written = 8.0 * foam_texels + texel_bytes * (foam_texels + 5.0 * mip_texels(nf));
        (
            sampled + written,
            8.0 * foam_texels + texel_bytes * foam_texels * 4.0 / 3.0,
        )
    } else {
        (0.0, 0.0)
    };
    let minimum = h0 + outputs * 4.0 / 3.0 + foam_minimum;
    ([first, second, assemble, mips, foam_bytes], minimum)
}
