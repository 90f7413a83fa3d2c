//! Precision far from the origin: where the sea's coordinates are, and how the surface's
//! shaders reach them without `f32` loss.
//!
//! Takes the [`OceanOrigin`] (the sea coordinates of Bevy's world origin, `f64`), each surface's
//! followed camera and layout, and the cascades' tile lengths; produces each surface material's
//! [`OceanPlacement`]: an *anchor* near the camera (its sea position rounded to a ring cell of
//! about a kilometre, [`crate::material::ANCHOR_CELL`]) given to the GPU in world coordinates,
//! each coarser ring's *lattice offset* from it, and each cascade's *tile phase*, the anchor's
//! sea position modulo the tile length, all computed in `f64` on the CPU.
//!
//! The vertex shader then works in positions relative to the anchor (under a kilometre near the
//! camera): it snaps each ring to its cells, on its lattice offset, around the camera's offset
//! from the anchor, and samples cascade `i` at `phase_i + x / L_i`. A sea point 10⁶ m from the
//! origin is sampled with the `f32` error of a point 700 m away (under 0.1 mm), where `x / L_i`
//! at `x = 10⁶ m` loses centimetres. Every ring keeps the sea's absolute lattice whatever the
//! anchor, so no vertex moves when the anchor does.
//!
//! A game with a floating origin (it shifts the world back toward Bevy's origin as the player
//! travels) adds the shift to [`OceanOrigin::offset`] in the same frame: the sea stays where it
//! was. The CPU queries ([`crate::query::OceanWaves`]) take sea coordinates in `f64`
//! ([`OceanOrigin::to_sea`] converts a world position).

use bevy::{math::DVec2, prelude::*};

use super::{OceanSurface, OceanViewSurface};
use crate::{
    material::{OceanMaterial, OceanPlacement},
    sea::OceanSea,
    settings::MAX_CASCADES,
};

/// The sea coordinates of Bevy's world origin: sea = world + `offset` (horizontal, m).
///
/// Zero by default (the sea's coordinates are the world's). A game that re-centres its world
/// (floating origin) adds the distance it moved the world by (the old origin's position in the
/// new world's coordinates, negated) to `offset`, and the waves stay put.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Reflect)]
#[reflect(Resource, Default)]
pub struct OceanOrigin {
    /// Sea coordinates (x, z) of the world's origin, m. Any finite value; default (0, 0). A
    /// non-finite value is ignored with a warning (the last finite one is kept).
    pub offset: DVec2,
}

impl OceanOrigin {
    /// The sea coordinates (x, z) of world position `world`, m.
    pub fn to_sea(&self, world: Vec3) -> DVec2 {
        self.offset + DVec2::new(f64::from(world.x), f64::from(world.z))
    }

    /// The world position of sea point `sea` (x, z) at height `y`, m (rounded to `f32`).
    pub fn to_world(&self, sea: DVec2, y: f32) -> Vec3 {
        let p = sea - self.offset;
        Vec3::new(p.x as f32, y, p.y as f32)
    }
}

/// Checks [`OceanOrigin`]: a non-finite offset is replaced by the last finite one, with one
/// warning per bad value.
pub fn validate_ocean_origin(mut origin: ResMut<OceanOrigin>, mut last: Local<Option<DVec2>>) {
    if !origin.is_changed() && last.is_some() {
        return;
    }
    if origin.offset.is_finite() {
        *last = Some(origin.offset);
    } else {
        let kept = last.unwrap_or(DVec2::ZERO);
        warn!(
            "bevy_ocean: OceanOrigin.offset: {} is not finite; using {kept}",
            origin.offset
        );
        origin.bypass_change_detection().offset = kept;
        *last = Some(kept);
    }
}

/// Writes each surface's [`OceanPlacement`] into its material when it changes (the camera
/// crossed an anchor cell, the origin moved, the tiles changed): the [`OceanSurface`]s' and
/// every [`OceanViewSurface`]'s (which has a material of its own). A material shared by several
/// surfaces is placed by the first: the others still sample the right sea (a placement is
/// correct for any camera), with the precision of their distance to its anchor.
pub fn place_ocean_surfaces(
    origin: Res<OceanOrigin>,
    sea: Res<OceanSea>,
    surfaces: Query<(
        &OceanSurface,
        &GlobalTransform,
        &MeshMaterial3d<OceanMaterial>,
    )>,
    view_surfaces: Query<(
        &OceanViewSurface,
        &GlobalTransform,
        &MeshMaterial3d<OceanMaterial>,
    )>,
    mut materials: ResMut<Assets<OceanMaterial>>,
    mut placed: Local<Vec<AssetId<OceanMaterial>>>,
) {
    placed.clear();
    let mut tiles = [0.0; MAX_CASCADES];
    for (tile, band) in tiles.iter_mut().zip(&sea.bands) {
        *tile = band.tile_length;
    }
    let tiles = &tiles[..sea.bands.len().min(MAX_CASCADES)];
    let views = view_surfaces
        .iter()
        .filter_map(|(view, transform, material)| {
            let (surface, _, _) = surfaces.get(view.source).ok()?;
            Some((surface, transform, material))
        });
    for (surface, transform, material) in surfaces.iter().chain(views) {
        let id = material.id();
        if placed.contains(&id) {
            continue;
        }
        placed.push(id);
        let camera = transform.translation().xz();
        if !camera.is_finite() {
            continue;
        }
        let layout = surface.layout();
        let placement = OceanPlacement::new(
            camera,
            origin.offset,
            layout.base_spacing,
            layout.levels,
            tiles,
        );
        if materials.get(id).is_some_and(|m| m.placement != placement)
            && let Some(mut m) = materials.get_mut(id)
        {
            m.placement = placement;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        material::ANCHOR_CELL,
        surface::clipmap::{ClipmapLayout, place_vertex_on},
    };

    fn layout() -> ClipmapLayout {
        OceanSurface::default().layout()
    }

    fn place(camera: Vec2, origin: DVec2, tiles: &[f64]) -> OceanPlacement {
        let layout = layout();
        OceanPlacement::new(camera, origin, layout.base_spacing, layout.levels, tiles)
    }

    /// Where the shader puts a vertex of ring `level` with local offset `local` (in cells).
    fn drawn(p: &OceanPlacement, camera: Vec2, level: u32, local: [f32; 2]) -> Vec2 {
        let s = layout().spacing(level);
        let offset = p.lattice_offsets[p.ring(s)];
        place_vertex_on([local[0] * s, s, local[1] * s], camera - p.anchor, offset)
    }

    #[test]
    fn every_ring_keeps_the_seas_lattice_whatever_the_anchor() {
        let layout = layout();
        for origin in [DVec2::ZERO, DVec2::new(3.0e6, -7.77e5)] {
            for camera in [
                Vec2::ZERO,
                Vec2::new(1e6, -1e6),
                Vec2::new(12345.6, 98765.4),
            ] {
                let p = place(camera, origin, &[250.0]);
                assert!((p.anchor - camera).abs().max_element() <= 513.0);
                let anchor_sea = origin + p.anchor.as_dvec2();
                for level in 0..layout.levels {
                    assert_eq!(p.ring(layout.spacing(level)), level as usize);
                    let s = f64::from(layout.spacing(level));
                    let sea = anchor_sea + drawn(&p, camera, level, [0.0, 0.0]).as_dvec2();
                    let off = sea / s - (sea / s).round();
                    assert!(
                        off.abs().max_element() < 1e-6,
                        "{camera} ring {level}: {off}"
                    );
                }
            }
        }
    }

    /// At 10⁶ m the tile position of every vertex near the camera is the exact one to a tenth
    /// of a millimetre; sampling at `x / L` in f32 there misses by centimetres.
    #[test]
    fn tile_positions_far_from_the_origin_are_exact_to_a_tenth_of_a_millimetre() {
        let tiles = [1000.0_f64, 233.0, 47.3, 9.1];
        let camera = Vec2::new(1.0e6 + 123.4, -1.0e6 + 56.7);
        let p = place(camera, DVec2::ZERO, &tiles);
        let mut naive_error = 0.0_f64;
        let mut worst = 0.0_f64;
        for (level, local) in [
            (0, [0.0, 0.0]),
            (0, [3.0, -7.0]),
            (4, [15.0, 31.0]),
            (7, [-30.0, 2.0]),
        ] {
            let relative = drawn(&p, camera, level, local);
            let sea = p.anchor.as_dvec2() + relative.as_dvec2();
            for (i, &tile) in tiles.iter().enumerate() {
                let ours = p.tile_position(relative, i, tile as f32).as_dvec2();
                let want = sea / tile;
                // Whole periods apart are the same point.
                let miss = ((ours - want) - (ours - want).round()).abs().max_element() * tile;
                worst = worst.max(miss);
                let naive = (sea.as_vec2() / tile as f32).as_dvec2();
                naive_error = naive_error.max(((naive - want) * tile).abs().max_element());
            }
        }
        assert!(worst < 1e-4, "{worst} m");
        assert!(
            naive_error > 0.01,
            "the unanchored f32 error: {naive_error} m"
        );
    }

    /// A fixed sea point under a moving camera is sampled at the same tile position whichever
    /// camera position draws it, at the origin and 10⁶ m away: bit for bit while the anchor
    /// stays, within 0.1 mm when the camera crosses an anchor cell and the anchor moves.
    #[test]
    fn a_fixed_point_keeps_its_tile_position_as_the_camera_moves() {
        let layout = layout();
        // The default finest cell, 0.25 m, times 2¹².
        let step = ANCHOR_CELL;
        let tile = 500.0_f64;
        for origin in [DVec2::ZERO, DVec2::new(1e6, 1e6)] {
            for level in [6, 14] {
                let s = layout.spacing(level);
                // The ring's lattice point nearest a boundary between two anchors' cells (on
                // it for ring 6, 512 m away for ring 14), and cameras around it crossing the
                // boundary.
                let boundary = ((origin / step).floor() + 0.5) * step;
                let point = ((boundary / f64::from(s)).round() * f64::from(s) - origin).as_vec2();
                let reach = if level == 6 { 100.0 } else { 600.0 };
                let mut anchors = Vec::new();
                let mut first_at = Vec::new();
                for k in 0..400 {
                    let t = k as f32 / 400.0 * 2.0 - 1.0;
                    let camera = point + Vec2::new(t * reach, t * reach * 0.74);
                    let p = place(camera, origin, &[tile]);
                    let ring = drawn(&p, camera, level, [0.0, 0.0]);
                    // The vertex of that ring on the point (within the ring's reach).
                    let local = (point - p.anchor - ring) / s;
                    let at_point = drawn(&p, camera, level, [local.x, local.y]);
                    assert_eq!(
                        at_point,
                        point - p.anchor,
                        "ring {level}: the vertex lands on it"
                    );
                    let at = p.tile_position(at_point, 0, tile as f32);
                    match anchors.iter().position(|a| *a == p.anchor) {
                        Some(i) => assert_eq!(at, first_at[i], "moved under one anchor"),
                        None => {
                            anchors.push(p.anchor);
                            first_at.push(at);
                        }
                    }
                }
                assert!(anchors.len() > 1, "the camera crossed an anchor cell");
                for at in &first_at {
                    let d = at.as_dvec2() - first_at[0].as_dvec2();
                    let d = (d - d.round()).abs().max_element() * tile;
                    assert!(d < 1e-4, "origin {origin} ring {level}: jumped {d} m");
                }
            }
        }
    }

    #[test]
    fn a_floating_origin_shift_leaves_the_sea_in_place() {
        let tiles = [321.0_f64, 77.0];
        let camera_sea = DVec2::new(5.0e5 + 3.3, 2.0e5 - 8.8);
        let before = place(camera_sea.as_vec2(), DVec2::ZERO, &tiles);
        // The game moves its world so the camera is near Bevy's origin again.
        let shift = DVec2::new(5.0e5, 2.0e5);
        let after = place((camera_sea - shift).as_vec2(), shift, &tiles);
        assert_eq!(before.phases, after.phases);
        assert_eq!(before.lattice_offsets, after.lattice_offsets);
        assert_eq!(
            before.anchor.as_dvec2() - after.anchor.as_dvec2(),
            shift,
            "the anchor moved with the world"
        );
        let origin = OceanOrigin { offset: shift };
        let p = origin.to_sea(Vec3::new(3.3, 0.0, -8.8));
        assert!((p - camera_sea).length() < 1e-6);
        assert_eq!(origin.to_world(p, 2.0), Vec3::new(3.3, 2.0, -8.8));
    }

    #[test]
    fn a_non_finite_origin_keeps_the_last_finite_one() {
        let mut app = App::new();
        app.init_resource::<OceanOrigin>()
            .add_systems(Update, validate_ocean_origin);
        app.world_mut().resource_mut::<OceanOrigin>().offset = DVec2::new(7.0, 8.0);
        app.update();
        app.world_mut().resource_mut::<OceanOrigin>().offset = DVec2::new(f64::NAN, 1.0);
        app.update();
        assert_eq!(
            app.world().resource::<OceanOrigin>().offset,
            DVec2::new(7.0, 8.0)
        );
    }
}
