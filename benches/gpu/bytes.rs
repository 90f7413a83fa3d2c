//! The byte model: bytes each pass moves per step, and the step's analytic minimum (see the
//! bench's module docs).

use bevy_ocean::{settings::OceanFftAlgorithm, sim::OceanFrameStats};

use crate::sweep::Config;

/// Bytes each pass moves per step, and the step's analytic minimum (see the module docs).
pub(crate) fn pass_bytes(
    config: &Config,
    stats: &OceanFrameStats,
    texel_bytes: f64,
) -> ([f64; 4], f64) {
    let n2 = f64::from(config.n) * f64::from(config.n);
    let c = f64::from(stats.cascades);
    let f = f64::from(stats.fields);
    let t = f64::from(stats.textures);
    let foam = if stats.textures == 3 { 8.0 } else { 0.0 };
    let packed = 8.0 * f * n2 * c;
    let first = 16.0 * n2 * c + packed;
    let second = match config.algorithm {
        OceanFftAlgorithm::Stockham => 2.0 * packed,
        OceanFftAlgorithm::Radix2Baseline => 2.0 * f64::from(config.n.ilog2()) * 2.0 * packed,
    };
    let assemble = packed + t * texel_bytes * n2 * c + foam * n2 * c;
    let mut mips = 0.0;
    let mut size = config.n / 2;
    while size >= 1 {
        let texels = f64::from(size) * f64::from(size);
        mips += 5.0 * texels * t * texel_bytes * c;
        size /= 2;
    }
    let minimum = 16.0 * n2 * c + t * texel_bytes * n2 * c * 4.0 / 3.0 + foam * n2 * c;
    ([first, second, assemble, mips], minimum)
}
