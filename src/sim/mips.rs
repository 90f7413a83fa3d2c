//! The mip chains' dispatches: how the mips pass (`mips.wgsl`) splits a texture's levels ≥ 1
//! into dispatches, and what each dispatch covers.
//!
//! Takes a chain's level count and the levels one dispatch can write on this device (the
//! storage textures it may bind, [`crate::device::OceanDeviceLimits::mip_levels_per_dispatch`]);
//! produces the dispatch groups ([`mip_groups`]) and their workgroup grids
//! ([`OceanMipGroup::workgroups`]). Plain Rust, unit-tested; the bind groups and the pass system
//! both follow it, so the dispatches recorded are the ones counted here.
//!
//! The kernel is a single-pass downsampler in the manner of AMD's FidelityFX SPD: a workgroup
//! of [`MIP_TILE`]² invocations reads a [`MIP_BLOCK`]² block of the source level once and writes
//! the [`MIP_LEVELS_PER_BLOCK`] levels above it from registers and workgroup memory; the last
//! workgroup of a layer to finish (an atomic counter per layer) reads the blocks' top texels
//! back and writes the rest of the chain. Every level is the 2×2 box filter of the level below
//! (within a dispatch computed in f32 from the unrounded level below, so each stored level is one
//! rounding of the box filter of the dispatch's source level). On a device that binds every level of both textures (20
//! storage textures for N = 1024) a texture set's whole chain is one dispatch; a device with
//! fewer takes one dispatch per [`crate::device::OceanDeviceLimits::mip_levels_per_dispatch`]
//! levels, each depending on the one before.

pub use crate::device::{MAX_MIP_LEVELS, mip_levels_per_dispatch};
use crate::{fft::MAX_FFT_SIZE, foam::MAX_FOAM_SIZE, settings::MAX_CASCADES};

/// Invocations per side of a mips workgroup.
pub const MIP_TILE: u32 = 16;
/// Source texels per side one workgroup reads: each invocation reads 4×4.
pub const MIP_BLOCK: u32 = 4 * MIP_TILE;
/// Levels one workgroup writes from its block (log₂ [`MIP_BLOCK`]); a dispatch that writes
/// more continues in the last workgroup of each layer.
pub const MIP_LEVELS_PER_BLOCK: u32 = MIP_BLOCK.ilog2();
/// The continuation's slots: one per texture and layer of the cascades' two textures, then the
/// foam's.
pub const MIP_TAIL_SLOTS: u32 = 2 * MAX_CASCADES as u32 + 1;
/// The foam texture's continuation slot.
pub const FOAM_TAIL_SLOT: u32 = 2 * MAX_CASCADES as u32;
/// Texels a continuation reads at most: the blocks of the largest source, [`MIP_TILE`]² (one
/// per invocation of the last workgroup).
pub const MIP_TAIL_TEXELS: u32 = MIP_TILE * MIP_TILE;
/// 32-bit words of the continuation buffer: a counter per slot, then four channels per texel
/// per slot.
pub const MIP_TAIL_WORDS: u32 = MIP_TAIL_SLOTS * (1 + 4 * MIP_TAIL_TEXELS);

// The continuation holds one texel per block of the largest source, one per invocation.
const _: () = assert!((MAX_FFT_SIZE / MIP_BLOCK) * (MAX_FFT_SIZE / MIP_BLOCK) <= MIP_TAIL_TEXELS);
const _: () = assert!((MAX_FOAM_SIZE / MIP_BLOCK) * (MAX_FOAM_SIZE / MIP_BLOCK) <= MIP_TAIL_TEXELS);

/// One dispatch of the mips pass: levels `first .. first + count` of a chain, from level
/// `first − 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OceanMipGroup {
    /// The first level written (≥ 1).
    pub first: u32,
    /// Levels written.
    pub count: u32,
    /// Texels per side of the source level (`first − 1`).
    pub source_size: u32,
}

impl OceanMipGroup {
    /// Workgroups per side of its dispatch: one per [`MIP_BLOCK`]² block of the source.
    pub fn workgroups(&self) -> u32 {
        self.source_size.div_ceil(MIP_BLOCK)
    }
}

/// The dispatches of the chain of an `size`² texture (levels 1..=log₂ size), at most
/// `per_dispatch` levels each, in order (each reads the level the one before wrote last).
pub fn mip_groups(size: u32, per_dispatch: u32) -> Vec<OceanMipGroup> {
    let levels = size.max(1).ilog2();
    let per_dispatch = per_dispatch.clamp(1, MAX_MIP_LEVELS);
    let mut groups = Vec::new();
    let mut first = 1;
    while first <= levels {
        let count = (levels + 1 - first).min(per_dispatch);
        groups.push(OceanMipGroup {
            first,
            count,
            source_size: size >> (first - 1),
        });
        first += count;
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_device_that_binds_every_level_writes_a_chain_in_one_dispatch() {
        for size in [64, 128, 256, 512, 1024] {
            let groups = mip_groups(size, mip_levels_per_dispatch(32));
            assert_eq!(
                groups,
                [OceanMipGroup {
                    first: 1,
                    count: size.ilog2(),
                    source_size: size
                }]
            );
        }
        // 512²: 8 × 8 workgroups, the last of each layer writes levels 7 to 9.
        assert_eq!(mip_groups(512, 10)[0].workgroups(), 8);
        assert_eq!(mip_groups(64, 10)[0].workgroups(), 1);
    }

    #[test]
    fn fewer_storage_textures_take_more_dispatches_in_order() {
        // WebGPU's default 4 storage textures: two levels of both textures per dispatch.
        assert_eq!(mip_levels_per_dispatch(4), 2);
        let groups = mip_groups(512, 2);
        assert_eq!(groups.len(), 5);
        let mut next = 1;
        for group in &groups {
            assert_eq!(group.first, next);
            assert_eq!(group.source_size, 512 >> (group.first - 1));
            next += group.count;
        }
        assert_eq!(next, 10);
        assert_eq!(groups[4].count, 1);
        assert_eq!(mip_levels_per_dispatch(0), 1);
        assert_eq!(mip_levels_per_dispatch(1000), MAX_MIP_LEVELS);
    }
}
