//! Ocean geometry: a camera-following clipmap that reaches the horizon.
//!
//! Takes an entity with [`OceanSurface`] and produces its mesh (a [`clipmap`] of concentric
//! rings, finest at the camera), keeps the entity's horizontal position on the followed camera
//! ([`OceanCamera`], else the first active 3D camera) and gives it bounds that contain the
//! displaced, curved surface, so visible waves are never culled. The vertex shader of
//! [`crate::material::OceanMaterial`] snaps every ring to its own cell size (no swimming) and
//! displaces it by the simulation; the technique is the geometry clipmap of Losasso and Hoppe
//! (*Geometry clipmaps*, SIGGRAPH 2004) with the rings joined by zipper strips instead of
//! Asirvatham and Hoppe's trims (GPU Gems 2, ch. 2), so one static mesh serves every camera
//! position.
//!
//! The surface's `Transform` gives the sea level (its y); x and z are overwritten every frame,
//! rotation and scale are ignored. Every other camera gets a surface of its own ([`views`]), and
//! the shaders sample the sea relative to an anchor near the camera, exact far from the origin
//! ([`origin`]). What the cameras see of the surfaces also decides what the simulation computes
//! ([`demand`]), and what each view costs is measured ([`view_cost`]).

#[cfg(feature = "big_space")]
pub mod big_space_origin;
pub mod clipmap;
pub mod demand;
pub mod origin;
pub mod view_cost;
pub mod views;

#[cfg(feature = "big_space")]
pub use big_space_origin::OceanBigSpacePlugin;
pub use origin::OceanOrigin;
pub use view_cost::{OceanViewCost, OceanViewCosts};
pub use views::{OceanExcludeCamera, OceanViewSurface, OceanViews};

use bevy::{
    asset::RenderAssetUsages,
    camera::{
        primitives::Aabb,
        visibility::{NoAutoAabb, VisibilitySystems},
    },
    light::SimulationLightSystems,
    mesh::{Indices, PrimitiveTopology},
    prelude::*,
};

use crate::{
    OceanSystems,
    material::OceanMaterial,
    sea::OceanSea,
    settings::{Checker, OceanRange, OceanWarning, ranges},
    sim::OceanDemand,
};
use clipmap::{ClipmapLayout, build_clipmap};

/// The ocean surface: spawn an entity with it (and optionally a `Transform` for the sea level
/// and a [`MeshMaterial3d<OceanMaterial>`]; a default material is added if none is given).
///
/// The default reaches 1 000 km from the camera (beyond the horizon from 10 km up) with
/// 57 537 vertices, 25 cm apart at the camera.
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[reflect(Component, Default)]
#[require(Transform, Visibility)]
pub struct OceanSurface {
    /// Cell side of the finest ring, m, in [0.01, 100]. Default 0.25. Each ring doubles it.
    pub base_spacing: f32,
    /// Half-size of every ring in its own cells, an even number in [4, 128]. Default 32 (a
    /// finer or coarser mesh at the same reach: vertices grow as its square).
    pub ring_cells: u32,
    /// Number of rings, in [1, 24]. Default 18. The mesh reaches
    /// `ring_cells · base_spacing · 2^(levels − 1)` from the camera.
    pub levels: u32,
}

impl Default for OceanSurface {
    fn default() -> Self {
        Self {
            base_spacing: ranges::BASE_SPACING.default,
            ring_cells: ranges::RING_CELLS.default as u32,
            levels: ranges::RING_LEVELS.default as u32,
        }
    }
}

impl OceanSurface {
    /// Every range of the surface ([`ranges::SURFACE`]).
    pub const RANGES: &[OceanRange] = &ranges::SURFACE;

    /// Clamps every field into its range, one warning per changed field.
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let mut c = Checker::new("OceanSurface");
        c.clamp(&ranges::BASE_SPACING, &mut self.base_spacing);
        c.fix_count(
            &ranges::RING_CELLS,
            &mut self.ring_cells,
            "must be even and in",
            |cells| cells / 2 * 2,
        );
        c.fix_count(
            &ranges::RING_LEVELS,
            &mut self.levels,
            "is outside",
            |levels| levels,
        );
        c.finish()
    }

    /// The mesh layout of these (validated) settings.
    pub fn layout(&self) -> ClipmapLayout {
        ClipmapLayout {
            base_spacing: self.base_spacing,
            ring_cells: self.ring_cells,
            levels: self.levels,
        }
    }

    /// The clipmap as a Bevy mesh (positions only: `[x, cell side, z]`, see [`clipmap`]).
    pub fn mesh(&self) -> Mesh {
        let clipmap = build_clipmap(&self.layout());
        Mesh::new(
            PrimitiveTopology::TriangleList,
            RenderAssetUsages::RENDER_WORLD,
        )
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, clipmap.vertices)
        .with_inserted_indices(Indices::U32(clipmap.indices))
    }
}

/// Marks the primary view: the camera the [`OceanSurface`] entities themselves follow (every
/// other view camera gets an [`OceanViewSurface`] of its own, see [`views`]). Without it, the
/// active 3D camera of lowest order.
#[derive(Component, Clone, Copy, Debug, Default, Reflect)]
#[reflect(Component, Default)]
pub struct OceanCamera;

/// Ordering of the surface systems in `PostUpdate`.
#[derive(SystemSet, Debug, Clone, PartialEq, Eq, Hash)]
pub enum OceanSurfaceSystems {
    /// Builds the meshes, decides the views and spawns their surfaces (before transform
    /// propagation).
    Place,
    /// Moves every surface onto its camera's position of this frame and writes the materials'
    /// placements (after transform propagation, before the visibility checks).
    Follow,
    /// Keeps each camera's own surfaces in its visible entities (after Bevy's visibility and
    /// light visibility checks); the demand is decided after it.
    Visibility,
}

/// Adds the surface systems. Added by [`crate::OceanPlugin`].
pub struct OceanSurfacePlugin;

impl Plugin for OceanSurfacePlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins(view_cost::OceanViewCostPlugin)
            .register_type::<OceanSurface>()
            .register_type::<OceanCamera>()
            .register_type::<OceanOrigin>()
            .register_type::<OceanExcludeCamera>()
            .register_type::<OceanViewSurface>()
            .init_resource::<OceanDemand>()
            .init_resource::<OceanOrigin>()
            .init_resource::<OceanViews>()
            .configure_sets(
                PostUpdate,
                (
                    OceanSurfaceSystems::Place
                        .after(OceanSystems::Derive)
                        .before(TransformSystems::Propagate),
                    OceanSurfaceSystems::Follow
                        .after(TransformSystems::Propagate)
                        .before(VisibilitySystems::CheckVisibility),
                    OceanSurfaceSystems::Visibility
                        .after(VisibilitySystems::CheckVisibility)
                        .after(SimulationLightSystems::CheckLightVisibility),
                ),
            )
            .add_systems(
                PostUpdate,
                (
                    (
                        origin::validate_ocean_origin,
                        build_ocean_surfaces,
                        views::decide_ocean_views,
                        update_ocean_surface_bounds,
                        views::sync_ocean_view_surfaces,
                    )
                        .chain()
                        .in_set(OceanSurfaceSystems::Place),
                    (views::follow_ocean_cameras, origin::place_ocean_surfaces)
                        .chain()
                        .in_set(OceanSurfaceSystems::Follow),
                    (
                        views::keep_each_views_own_surfaces,
                        demand::decide_ocean_demand,
                    )
                        .chain()
                        .in_set(OceanSurfaceSystems::Visibility),
                ),
            );
    }
}

/// A surface whose settings changed, and whether it has a material.
type ChangedSurface<'a> = (
    Entity,
    &'a mut OceanSurface,
    Has<MeshMaterial3d<OceanMaterial>>,
);

/// Validates new or changed [`OceanSurface`]s and gives them their mesh, and a default material
/// when they have none.
pub fn build_ocean_surfaces(
    mut commands: Commands,
    mut surfaces: Query<ChangedSurface, Changed<OceanSurface>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<OceanMaterial>>,
) {
    for (entity, mut surface, has_material) in &mut surfaces {
        let mut validated = surface.clone();
        for warning in validated.validate() {
            warn!("bevy_ocean: {warning}");
        }
        if validated != *surface {
            // Written back without retriggering this system next frame.
            *surface.bypass_change_detection() = validated.clone();
        }
        let mut entity = commands.entity(entity);
        entity.insert((Mesh3d(meshes.add(validated.mesh())), NoAutoAabb));
        if !has_material {
            entity.insert(MeshMaterial3d(materials.add(OceanMaterial::default())));
        }
    }
}

/// The largest vertical displacement of the sea drawn, m: 2.5 H_s (10 standard deviations of
/// the height, exceeded with probability below 10⁻²⁰ at any point).
pub fn displacement_bound(sea: &OceanSea) -> f32 {
    2.5 * sea.significant_wave_height as f32
}

/// Gives every surface an axis-aligned box (local to its transform) around its mesh displaced
/// by the sea and bent by the planet's curvature (valid for radii ≥ the mesh's reach): when the
/// sea or a surface changes.
pub fn update_ocean_surface_bounds(
    mut commands: Commands,
    sea: Res<OceanSea>,
    surfaces: Query<(Entity, &OceanSurface, Option<&Aabb>)>,
    changed: Query<(), Changed<OceanSurface>>,
) {
    if !sea.is_changed() && changed.is_empty() {
        return;
    }
    let vertical = displacement_bound(&sea);
    let horizontal = vertical * sea.settings.choppiness.max(0.0);
    for (entity, surface, aabb) in &surfaces {
        let layout = surface.layout();
        // The vertices stay within half the coarsest cell of the camera's snapped position.
        let reach = layout.extent() + layout.spacing(layout.levels - 1) + horizontal;
        let drop = layout.extent();
        let bounds = Aabb::from_min_max(
            Vec3::new(-reach, -drop - vertical, -reach),
            Vec3::new(reach, vertical, reach),
        );
        if aabb != Some(&bounds) {
            commands.entity(entity).insert(bounds);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ranges::checks;

    /// A new `f32` field without a range, or a range that `validate` misses, fails here.
    #[test]
    fn every_f32_field_has_a_range_and_every_range_is_validated() {
        checks::assert_every_f32_is_ranged(
            "OceanSurface",
            &OceanSurface::default(),
            OceanSurface::RANGES,
            &[],
            &[],
        );
        checks::assert_every_range_is_validated(
            "OceanSurface",
            OceanSurface::RANGES,
            &[],
            OceanSurface::validate,
        );
    }

    #[test]
    fn the_defaults_are_valid_and_an_odd_ring_is_made_even() {
        let mut surface = OceanSurface::default();
        assert!(surface.validate().is_empty());
        surface.ring_cells = 33;
        let warnings = surface.validate();
        assert_eq!(surface.ring_cells, 32);
        assert_eq!(
            warnings.iter().map(ToString::to_string).collect::<Vec<_>>(),
            ["OceanSurface.ring_cells: 33 must be even and in [4, 128]; using 32"]
        );
    }
}
