//! Where the surface's shaders sample the sea from: the anchor, the rings' lattice offsets and
//! the cascades' tile phases that keep the clipmap exact far from the origin (computed by
//! [`crate::surface::origin::place_ocean_surfaces`], whose module explains the scheme).

use bevy::{math::DVec2, prelude::*};

use crate::settings::{MAX_CASCADES, ranges};

/// The most rings a surface has ([`ranges::RING_LEVELS`]): the length of the lattice offsets.
pub const MAX_RING_LEVELS: usize = ranges::RING_LEVELS.max as usize;

// The uniform packs two rings' offsets per vector.
const _: () = assert!(MAX_RING_LEVELS.is_multiple_of(2));

/// The anchor moves in steps of the ring cell nearest this, m: a camera is at most about
/// 700 m from it, so positions relative to it keep 0.1 mm in `f32`.
pub const ANCHOR_CELL: f64 = 1024.0;

/// Where a surface's shaders sample the sea from. Written into
/// [`OceanMaterial::placement`](super::OceanMaterial::placement) by the plugin; the default (all
/// zero) is the world's origin with no offsets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Reflect)]
pub struct OceanPlacement {
    /// The anchor's world position (x, z), m: a point of the finer rings' lattices near the
    /// camera.
    pub anchor: Vec2,
    /// Cell side of the finest ring, m (which ring a vertex is on follows from its cell).
    pub finest_cell: f32,
    /// Per ring, where its lattice lies relative to the anchor, m, in (−s/2, s/2] for cell s:
    /// zero for rings whose cell divides the anchor's step, so that every ring keeps the
    /// sea's absolute lattice whatever the anchor.
    pub lattice_offsets: [Vec2; MAX_RING_LEVELS],
    /// The anchor's sea position modulo each cascade's tile length, divided by it, per axis, in
    /// [0, 1) (unused cascades 0).
    pub phases: [Vec2; MAX_CASCADES],
}

impl OceanPlacement {
    /// The placement for a camera at world position (x, z) `camera`, with the world's origin at
    /// sea position `origin`, for a clipmap of `levels` rings whose finest cell is
    /// `finest_cell` m (each ring doubles it), over cascades of `tile_lengths` (m).
    ///
    /// The anchor is the camera's sea position rounded to the ring cell nearest
    /// [`ANCHOR_CELL`], so it moves only when the camera crosses one.
    pub fn new(
        camera: Vec2,
        origin: DVec2,
        finest_cell: f32,
        levels: u32,
        tile_lengths: &[f64],
    ) -> Self {
        let finest = if finest_cell.is_finite() && finest_cell > 0.0 {
            f64::from(finest_cell)
        } else {
            1.0
        };
        let levels = (levels as usize).clamp(1, MAX_RING_LEVELS);
        let step_level = (ANCHOR_CELL / finest).log2().round().clamp(0.0, 62.0);
        let step = finest * step_level.exp2();
        let sea = origin + camera.as_dvec2();
        let anchor_sea = (sea / step).round() * step;
        let mut lattice_offsets = [Vec2::ZERO; MAX_RING_LEVELS];
        for (level, offset) in lattice_offsets.iter_mut().enumerate().take(levels) {
            let cell = finest * (level as f64).exp2();
            if cell > step {
                // The lattice point nearest the anchor, relative to it (exact in f64: both
                // are multiples of the finest cell).
                let o = (-anchor_sea).rem_euclid(DVec2::splat(cell));
                *offset = DVec2::select(o.cmpgt(DVec2::splat(cell / 2.0)), o - cell, o).as_vec2();
            }
        }
        let mut phases = [Vec2::ZERO; MAX_CASCADES];
        for (phase, &tile) in phases.iter_mut().zip(tile_lengths) {
            if tile > 0.0 {
                // rem_euclid is exact; the division rounds once.
                let p = (anchor_sea.rem_euclid(DVec2::splat(tile)) / tile).as_vec2();
                // A remainder just below the tile rounds to 1.0 in f32: the same point as 0.
                *phase = Vec2::select(p.cmpge(Vec2::ONE), Vec2::ZERO, p);
            }
        }
        Self {
            anchor: (anchor_sea - origin).as_vec2(),
            finest_cell: finest as f32,
            lattice_offsets,
            phases,
        }
    }

    /// Where the point `relative` to the anchor (m) lies on cascade `cascade`'s tile, in tiles
    /// (the integer part is whole periods): `phase + relative / L` in `f32`, as the shaders
    /// compute it.
    pub fn tile_position(&self, relative: Vec2, cascade: usize, tile_length: f32) -> Vec2 {
        self.phases[cascade] + relative / tile_length
    }

    /// The ring a vertex of cell `spacing` (m) is on, as the shaders find it.
    pub fn ring(&self, spacing: f32) -> usize {
        ((spacing / self.finest_cell).log2().round().max(0.0) as usize).min(MAX_RING_LEVELS - 1)
    }
}
