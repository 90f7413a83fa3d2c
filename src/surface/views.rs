//! Every camera sees its own ocean: one surface per view, all sampling the one simulation.
//!
//! Takes the active 3D cameras (those without [`OceanExcludeCamera`]) and the [`OceanSurface`]
//! entities; produces, for every view camera but the primary (the [`OceanCamera`], else the
//! one of lowest order), an [`OceanViewSurface`] per surface: an entity with the surface's mesh,
//! a copy of its material (kept in step with it, with its own placement) and bounds, centred
//! under that camera. After Bevy's visibility checks each camera's visible entities (and its
//! directional lights' shadow cascades) keep only its own surfaces, so a view draws the
//! clipmap refined around itself and no other. The simulation's demand is the union of the
//! views' ([`super::demand`]): a near camera keeps the short waves a far one would drop.
//!
//! The cost of a view is one more draw of the clipmap (its vertex and fragment shading) and its
//! shadow cascades' draws; the simulation is shared. Point and spot lights' shadow maps are not
//! per view: every view's surface is drawn into them.

use std::any::TypeId;

use bevy::{
    camera::{
        RenderTarget,
        primitives::Aabb,
        visibility::{CascadesVisibleEntities, NoAutoAabb, RenderLayers, VisibleEntities},
    },
    ecs::entity::EntityHashSet,
    light::{NotShadowCaster, NotShadowReceiver},
    prelude::*,
};

use super::{OceanCamera, OceanSurface};
use crate::material::OceanMaterial;

/// A camera with it draws no ocean: it gets no surface of its own and sees no other's.
#[derive(Component, Clone, Copy, Debug, Default, Reflect)]
#[reflect(Component, Default)]
pub struct OceanExcludeCamera;

/// A surface drawn for one more camera, spawned and despawned by the plugin for every view
/// camera other than the primary one (which the [`OceanSurface`] itself follows). Do not add
/// it yourself; change the source surface, its material or its visibility instead, and this
/// follows.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Component)]
pub struct OceanViewSurface {
    /// The [`OceanSurface`] entity this is a view of.
    pub source: Entity,
    /// The camera it is drawn for and follows.
    pub camera: Entity,
}

/// The cameras that draw the ocean this frame, the primary first.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct OceanViews {
    /// The camera entities; the first is followed by the [`OceanSurface`] entities themselves.
    pub cameras: Vec<Entity>,
    /// Per camera of `cameras`, the cascades it resolves (bit c: cascade c; 0 when it sees no
    /// surface), as [`super::demand`] decides them; the simulation updates their union.
    pub cascades: Vec<u32>,
}

impl OceanViews {
    /// The camera the surfaces themselves follow.
    pub fn primary(&self) -> Option<Entity> {
        self.cameras.first().copied()
    }
}

/// A camera as [`decide_ocean_views`] reads it.
type ViewCamera<'a> = (
    Entity,
    &'a Camera,
    &'a GlobalTransform,
    Option<&'a RenderTarget>,
    Has<OceanCamera>,
    Has<OceanExcludeCamera>,
);

/// Decides [`OceanViews`]: every active 3D camera without [`OceanExcludeCamera`], primary first.
/// A camera that cannot draw the ocean (a zero-size viewport, no colour target, a non-finite
/// position) is skipped, with one warning per camera.
pub fn decide_ocean_views(
    cameras: Query<ViewCamera, With<Camera3d>>,
    mut views: ResMut<OceanViews>,
    mut warned: Local<EntityHashSet>,
    mut chosen: Local<Vec<(bool, isize, Entity)>>,
) {
    chosen.clear();
    for (entity, camera, transform, target, marked, excluded) in &cameras {
        if !camera.is_active || excluded {
            continue;
        }
        let problem = if !transform.translation().is_finite() {
            Some("its position is not finite")
        } else if camera
            .physical_viewport_size()
            .is_some_and(|size| size.x == 0 || size.y == 0)
        {
            Some("its viewport has zero size")
        } else if matches!(target, Some(RenderTarget::None { .. })) {
            Some("it has no colour target")
        } else {
            None
        };
        if let Some(problem) = problem {
            if warned.insert(entity) {
                warn!("bevy_ocean: camera {entity} draws no ocean: {problem}");
            }
            continue;
        }
        warned.remove(&entity);
        chosen.push((!marked, camera.order, entity));
    }
    chosen.sort();
    let cameras = chosen.iter().map(|(_, _, e)| *e);
    if !views.cameras.iter().copied().eq(cameras.clone()) {
        views.cameras.clear();
        views.cameras.extend(cameras);
    }
}

/// What a view surface copies from its source.
type Source<'a> = (
    &'a Mesh3d,
    &'a MeshMaterial3d<OceanMaterial>,
    &'a Transform,
    &'a InheritedVisibility,
    Flags<'a>,
);

/// The components a view surface has exactly when its source has them.
type Flags<'a> = (
    Option<&'a Aabb>,
    Option<&'a RenderLayers>,
    Has<NotShadowCaster>,
    Has<NotShadowReceiver>,
);

/// [`Flags`] as read: bounds, render layers, whether it casts no shadow, receives none.
type FlagValues<'a> = (Option<&'a Aabb>, Option<&'a RenderLayers>, bool, bool);

/// A view surface as [`sync_ocean_view_surfaces`] updates it.
type ViewSurface<'a> = (
    Entity,
    &'a OceanViewSurface,
    &'a mut Mesh3d,
    &'a MeshMaterial3d<OceanMaterial>,
    &'a mut Transform,
    &'a mut Visibility,
    Flags<'a>,
);

/// Spawns a view surface for every (surface, non-primary view) pair that lacks one, despawns
/// those whose camera or source is gone, and keeps each in step with its source: mesh, sea
/// level, visibility, bounds, render layers and shadow flags, and a copy of its material
/// (every field but the placement) whenever the source's changes.
pub fn sync_ocean_view_surfaces(
    mut commands: Commands,
    views: Res<OceanViews>,
    sources: Query<(Entity, Source), With<OceanSurface>>,
    mut view_surfaces: Query<ViewSurface, Without<OceanSurface>>,
    mut materials: ResMut<Assets<OceanMaterial>>,
    mut events: MessageReader<AssetEvent<OceanMaterial>>,
    mut modified: Local<Vec<AssetId<OceanMaterial>>>,
) {
    modified.clear();
    modified.extend(events.read().filter_map(|e| match e {
        AssetEvent::Modified { id } | AssetEvent::LoadedWithDependencies { id } => Some(*id),
        _ => None,
    }));
    let others = views.cameras.get(1..).unwrap_or_default();
    let mut present = Vec::new();
    for (entity, view, mut mesh, material, mut transform, mut visibility, flags) in
        &mut view_surfaces
    {
        let source = sources.get(view.source).ok().map(|(_, s)| s);
        let Some((source_mesh, source_material, source_transform, inherited, source_flags)) =
            source.filter(|_| others.contains(&view.camera))
        else {
            commands.entity(entity).despawn();
            continue;
        };
        present.push((view.source, view.camera));
        if mesh.0 != source_mesh.0 {
            mesh.0 = source_mesh.0.clone();
        }
        if transform.translation.y != source_transform.translation.y {
            transform.translation.y = source_transform.translation.y;
        }
        visibility.set_if_neq(if inherited.get() {
            Visibility::Inherited
        } else {
            Visibility::Hidden
        });
        if modified.contains(&source_material.id()) || !materials.contains(material.id()) {
            copy_material(&mut materials, source_material.id(), material.id());
        }
        copy_flags(&mut commands.entity(entity), source_flags, Some(flags));
    }
    for (source, (mesh, material, transform, _, flags)) in &sources {
        for &camera in others {
            if present.contains(&(source, camera)) {
                continue;
            }
            let Some(copy) = materials.get(material.id()).cloned() else {
                continue;
            };
            let mut entity = commands.spawn((
                OceanViewSurface { source, camera },
                Name::new("ocean view surface"),
                mesh.clone(),
                MeshMaterial3d(materials.add(copy)),
                Transform::from_xyz(0.0, transform.translation.y, 0.0),
                Visibility::Inherited,
                NoAutoAabb,
            ));
            copy_flags(&mut entity, flags, None);
        }
    }
}

/// Gives `entity` the source's bounds, render layers and shadow flags where its own (`has`,
/// `None` for a new entity) differ.
fn copy_flags(entity: &mut EntityCommands, source: FlagValues, has: Option<FlagValues>) {
    let (aabb, layers, no_cast, no_receive) = source;
    let (has_aabb, has_layers, has_no_cast, has_no_receive) = has.unwrap_or_default();
    if aabb != has_aabb {
        match aabb {
            Some(aabb) => entity.insert(*aabb),
            None => entity.remove::<Aabb>(),
        };
    }
    if layers != has_layers {
        match layers {
            Some(layers) => entity.insert(layers.clone()),
            None => entity.remove::<RenderLayers>(),
        };
    }
    if no_cast != has_no_cast {
        if no_cast {
            entity.insert(NotShadowCaster);
        } else {
            entity.remove::<NotShadowCaster>();
        }
    }
    if no_receive != has_no_receive {
        if no_receive {
            entity.insert(NotShadowReceiver);
        } else {
            entity.remove::<NotShadowReceiver>();
        }
    }
}

/// Copies material `from` into `to`, keeping `to`'s placement (its own camera's).
fn copy_material(
    materials: &mut Assets<OceanMaterial>,
    from: AssetId<OceanMaterial>,
    to: AssetId<OceanMaterial>,
) {
    let Some(source) = materials.get(from).cloned() else {
        return;
    };
    if let Some(mut target) = materials.get_mut(to) {
        let placement = target.placement;
        *target = source;
        target.placement = placement;
    }
}

/// Keeps, in every camera's visible entities and its directional lights' shadow cascades, only
/// the surfaces drawn for it: the [`OceanSurface`]s for the primary view, its own
/// [`OceanViewSurface`]s for another, none for a camera that is not a view.
pub fn keep_each_views_own_surfaces(
    views: Res<OceanViews>,
    sources: Query<(), With<OceanSurface>>,
    view_surfaces: Query<&OceanViewSurface>,
    mut cameras: Query<(Entity, &mut VisibleEntities), With<Camera3d>>,
    mut lights: Query<&mut CascadesVisibleEntities>,
) {
    if sources.is_empty() {
        return;
    }
    let primary = views.primary();
    let belongs = |camera: Entity, entity: Entity| -> Option<bool> {
        if sources.contains(entity) {
            Some(primary == Some(camera))
        } else {
            view_surfaces.get(entity).ok().map(|v| v.camera == camera)
        }
    };
    let keep = |camera: Entity, entity: &Entity| belongs(camera, *entity).unwrap_or(true);
    // With one view (no view surfaces) the primary keeps everything: not scanned.
    let scan = |camera: Entity| !view_surfaces.is_empty() || primary != Some(camera);
    for (camera, mut visible) in &mut cameras {
        if !scan(camera) {
            continue;
        }
        if visible
            .get(TypeId::of::<Mesh3d>())
            .iter()
            .any(|e| !keep(camera, e))
        {
            visible
                .get_mut(TypeId::of::<Mesh3d>())
                .retain(|e| keep(camera, e));
        }
    }
    for mut light in &mut lights {
        let foreign = light.entities.iter().any(|(camera, cascades)| {
            scan(*camera)
                && cascades
                    .iter()
                    .any(|c| c.entities.iter().any(|e| !keep(*camera, e)))
        });
        if foreign {
            for (camera, cascades) in &mut light.entities {
                for cascade in cascades {
                    cascade.entities.retain(|e| keep(*camera, e));
                }
            }
        }
    }
}

/// What a [`Followed`] query yields.
type FollowedItem<'a> = (Mut<'a, Transform>, Mut<'a, GlobalTransform>, bool);

/// A 3D camera (no surface: the surfaces' transforms are written beside the cameras' reads).
type NotASurface = (
    With<Camera3d>,
    Without<OceanSurface>,
    Without<OceanViewSurface>,
);

/// A surface as [`follow_ocean_cameras`] moves it.
type Followed<'a> = (&'a mut Transform, &'a mut GlobalTransform, Has<ChildOf>);

/// Moves every surface horizontally onto its camera's position of this frame (keeping its sea
/// level): the [`OceanSurface`]s onto the primary view, each [`OceanViewSurface`] onto its own.
/// Runs after transform propagation and writes the `GlobalTransform` of a surface without a
/// parent too, so the surface, its placement and the camera agree within the frame (also in the
/// frame where a floating origin re-centres the world).
pub fn follow_ocean_cameras(
    views: Res<OceanViews>,
    cameras: Query<&GlobalTransform, NotASurface>,
    mut surfaces: Query<Followed, (With<OceanSurface>, Without<OceanViewSurface>)>,
    mut view_surfaces: Query<(&OceanViewSurface, Followed), Without<OceanSurface>>,
) {
    let follow = |(mut transform, mut global, parented): FollowedItem, camera: Entity| {
        let Ok(camera) = cameras.get(camera) else {
            return;
        };
        let p = camera.translation();
        if transform.translation.x != p.x || transform.translation.z != p.z {
            transform.translation.x = p.x;
            transform.translation.z = p.z;
            if !parented {
                *global = GlobalTransform::from(transform.compute_affine());
            }
        }
    };
    if let Some(primary) = views.primary() {
        for surface in &mut surfaces {
            follow(surface, primary);
        }
    }
    for (view, surface) in &mut view_surfaces {
        follow(surface, view.camera);
    }
}

#[cfg(test)]
mod tests {
    use bevy::camera::Viewport;

    use super::*;

    #[test]
    fn views_are_the_active_drawable_cameras_primary_first() {
        let mut app = App::new();
        app.init_resource::<OceanViews>()
            .add_systems(Update, decide_ocean_views);
        let world = app.world_mut();
        let camera = |order: isize| Camera { order, ..default() };
        let placed = |x: f32| GlobalTransform::from_xyz(x, 10.0, 0.0);
        let late = world
            .spawn((Camera3d::default(), camera(3), placed(0.0)))
            .id();
        let first = world
            .spawn((Camera3d::default(), camera(1), placed(2000.0)))
            .id();
        let marked = world
            .spawn((Camera3d::default(), camera(2), placed(-5.0), OceanCamera))
            .id();
        world.spawn((
            Camera3d::default(),
            camera(0),
            placed(1.0),
            OceanExcludeCamera,
        ));
        world.spawn((
            Camera3d::default(),
            Camera {
                is_active: false,
                ..default()
            },
            placed(0.0),
        ));
        world.spawn((Camera3d::default(), camera(0), placed(f32::NAN)));
        world.spawn((
            Camera3d::default(),
            Camera {
                viewport: Some(Viewport {
                    physical_size: UVec2::new(0, 300),
                    ..default()
                }),
                ..default()
            },
            placed(0.0),
        ));
        world.spawn((
            Camera3d::default(),
            camera(0),
            placed(0.0),
            RenderTarget::None { size: UVec2::ONE },
        ));
        app.update();
        app.update();
        let views = app.world().resource::<OceanViews>();
        assert_eq!(views.cameras, [marked, first, late]);
        assert_eq!(views.primary(), Some(marked));
    }
}
