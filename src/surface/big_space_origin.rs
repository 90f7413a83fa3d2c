//! The sea in a [big_space](https://crates.io/crates/big_space) world (feature `big_space`).
//!
//! Takes the root [`Grid`] of the first [`BigSpace`] (its floating origin's cell, which
//! big_space computes during transform propagation); produces [`OceanOrigin`]: the root grid's
//! position (x, z, f64) of the point big_space renders at Bevy's world origin. The sea's
//! coordinates are then the root grid's, so the waves stay where they are as the floating
//! origin moves from cell to cell, and the CPU queries take root-grid positions. The ocean's
//! own entities (the surfaces) stay outside the big space: they follow their cameras' rendered
//! positions. A root grid rotated against the sea, and nested grids' rotations, are not
//! supported: the sea lies in the root grid's x–z plane.

use bevy::{math::DVec2, prelude::*};
use big_space::prelude::{BigSpace, Grid};

use super::{OceanOrigin, OceanSurfaceSystems, origin::place_ocean_surfaces};

/// Keeps [`OceanOrigin`] on big_space's floating origin. Add it beside big_space's plugins and
/// [`crate::OceanPlugin`].
pub struct OceanBigSpacePlugin;

impl Plugin for OceanBigSpacePlugin {
    fn build(&self, app: &mut App) {
        app.add_systems(
            PostUpdate,
            follow_big_space_origin
                .in_set(OceanSurfaceSystems::Follow)
                .before(place_ocean_surfaces),
        );
    }
}

/// Sets [`OceanOrigin::offset`] to where the first [`BigSpace`]'s root grid has its floating
/// origin's cell (the point rendered at Bevy's world origin), when that changes.
pub fn follow_big_space_origin(
    spaces: Query<&Grid, With<BigSpace>>,
    mut origin: ResMut<OceanOrigin>,
) {
    let Some(grid) = spaces.iter().next() else {
        return;
    };
    let local = grid.local_floating_origin();
    let cell = grid.cell_to_float(&local.cell());
    let at = cell + local.translation().as_dvec3();
    let offset = DVec2::new(at.x, at.z);
    if origin.offset != offset {
        origin.offset = offset;
    }
}

#[cfg(test)]
mod tests {
    use big_space::prelude::{BigSpaceCommands, BigSpaceDefaultPlugins, CellCoord, FloatingOrigin};

    use super::*;

    /// A camera-like floating origin in cell (1000, 0, −300) of a grid of 1 km cells: the sea's
    /// origin follows it to (10⁶ m, −3·10⁵ m), and back when it moves.
    #[test]
    fn the_ocean_origin_follows_big_spaces_floating_origin() {
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, BigSpaceDefaultPlugins))
            .init_resource::<OceanOrigin>()
            .configure_sets(
                PostUpdate,
                OceanSurfaceSystems::Follow.after(TransformSystems::Propagate),
            )
            .add_systems(
                PostUpdate,
                follow_big_space_origin.in_set(OceanSurfaceSystems::Follow),
            );
        let mut origin_entity = None;
        app.world_mut()
            .commands()
            .spawn_big_space(Grid::new(1000.0, 0.0), |root| {
                origin_entity = Some(
                    root.spawn_spatial((CellCoord::new(1000, 0, -300), FloatingOrigin))
                        .id(),
                );
            });
        app.update();
        app.update();
        assert_eq!(
            app.world().resource::<OceanOrigin>().offset,
            DVec2::new(1.0e6, -3.0e5)
        );
        let entity = origin_entity.unwrap();
        *app.world_mut().get_mut::<CellCoord>(entity).unwrap() = CellCoord::new(-2, 0, 5);
        app.update();
        assert_eq!(
            app.world().resource::<OceanOrigin>().offset,
            DVec2::new(-2000.0, 5000.0)
        );
    }
}
