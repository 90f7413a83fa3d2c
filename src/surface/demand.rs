//! What the cameras need of the simulation: [`decide_ocean_demand`] writes the simulation's
//! [`OceanDemand`] from the surfaces the active cameras see and how finely they see them.
//!
//! Takes the [`OceanUpdatePolicy`], the [`OceanSea`] (its significant wave height and each
//! cascade's longest wave), the [`OceanSurface`] entities and the cameras (their visible
//! entities, height above the sea, projection and viewport) and produces whether the GPU passes
//! run this frame and which cascades they update (the union of the views' needs), and each
//! view's own in [`OceanViews::cascades`]. A cascade is needed when, for some camera
//! that sees a surface, its longest wave spans at least [`UNRESOLVED_PIXELS`] pixels at the
//! nearest water that camera can see ([`pixel_footprint`]): below the screen's Nyquist limit a
//! wave is only its mip average, which the cascade's last state still shows.

use std::any::TypeId;

use bevy::{camera::visibility::VisibleEntities, prelude::*};

use super::{OceanSurface, OceanViewSurface, OceanViews};
use crate::{
    sea::OceanSea,
    settings::MAX_CASCADES,
    sim::{OceanDemand, OceanUpdatePolicy},
};

/// A cascade is skipped when its longest wave spans fewer than this many pixels at the nearest
/// water a camera sees: the screen's Nyquist limit, below which a wave is only its mip average.
pub const UNRESOLVED_PIXELS: f64 = 2.0;

/// The nearest water a camera can see is at least this far below it, m (a camera in the waves
/// still sees them at a finite size).
pub const MIN_WATER_DISTANCE: f64 = 0.5;

/// Pixels of the viewport's height assumed for a camera whose viewport is not known yet.
pub const DEFAULT_VIEWPORT_PIXELS: f64 = 1080.0;

/// How a camera projects.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OceanProjection {
    /// Perspective, vertical field of view in radians.
    Perspective(f64),
    /// Orthographic, height of the view volume in metres.
    Orthographic(f64),
    /// Anything else: every cascade is assumed resolved.
    Other,
}

/// Size of one pixel at the nearest water a camera sees, m: the camera is `height` above the
/// sea, whose crests reach up to `wave_height` (H_s); `pixels` is its viewport's height. Zero
/// for a projection of unknown shape (everything resolved).
pub fn pixel_footprint(
    height: f64,
    wave_height: f64,
    projection: OceanProjection,
    pixels: f64,
) -> f64 {
    let nearest = (height.abs() - wave_height).max(MIN_WATER_DISTANCE);
    let pixels = pixels.max(1.0);
    match projection {
        OceanProjection::Perspective(fov) => nearest * 2.0 * (fov * 0.5).tan() / pixels,
        OceanProjection::Orthographic(view_height) => view_height / pixels,
        OceanProjection::Other => 0.0,
    }
}

/// The cascades resolved at pixel footprint `footprint` (m): bit c set when cascade c's longest
/// wave spans at least [`UNRESOLVED_PIXELS`] pixels; the first cascade always. With `skip` off,
/// or an unknown footprint (no camera, or a custom projection), every cascade.
pub fn resolved_cascades(longest_wavelengths: &[f64], footprint: f64, skip: bool) -> u32 {
    let count = longest_wavelengths.len().min(MAX_CASCADES);
    let mut cascades = (1u32 << count) - 1;
    if skip && footprint.is_finite() && footprint > 0.0 {
        for (c, &longest) in longest_wavelengths.iter().enumerate().take(count).skip(1) {
            if longest < UNRESOLVED_PIXELS * footprint {
                cascades &= !(1 << c);
            }
        }
    }
    cascades
}

/// A drawn surface: an [`OceanSurface`] or one of its [`OceanViewSurface`]s.
type AnySurface = Or<(With<OceanSurface>, With<OceanViewSurface>)>;

/// Decides [`OceanDemand`] from the policy and what the active cameras see. Cameras only: a
/// light's shadow view also marks the surface visible, and shadows of an unseen sea need no
/// simulation.
pub fn decide_ocean_demand(
    policy: Option<Res<OceanUpdatePolicy>>,
    sea: Res<OceanSea>,
    surfaces: Query<(Entity, &GlobalTransform), AnySurface>,
    cameras: Query<(
        Entity,
        &Camera,
        &VisibleEntities,
        &GlobalTransform,
        Option<&Projection>,
    )>,
    mut demand: ResMut<OceanDemand>,
    mut views: ResMut<OceanViews>,
    mut per_view: Local<Vec<u32>>,
) {
    let policy = policy.as_deref().copied().unwrap_or_default();
    let mut simulate = policy == OceanUpdatePolicy::Always || surfaces.is_empty();
    let skip = sea.settings.skip_unresolved_cascades;
    per_view.clear();
    per_view.resize(views.cameras.len(), 0);
    // The smallest pixel footprint at the nearest visible water over all cameras, m.
    let mut footprint = f64::INFINITY;
    for (entity, camera, visible, transform, projection) in &cameras {
        if !camera.is_active {
            continue;
        }
        let Some(surface_y) = visible
            .get(TypeId::of::<Mesh3d>())
            .iter()
            .find_map(|e| surfaces.get(*e).ok())
            .map(|(_, t)| t.translation().y)
        else {
            continue;
        };
        simulate = true;
        let pixels = camera
            .physical_viewport_size()
            .map_or(DEFAULT_VIEWPORT_PIXELS, |size| f64::from(size.y));
        let projection = match projection {
            Some(Projection::Perspective(p)) => OceanProjection::Perspective(f64::from(p.fov)),
            Some(Projection::Orthographic(o)) => {
                OceanProjection::Orthographic(f64::from(o.area.height()))
            }
            _ => OceanProjection::Other,
        };
        let height = f64::from(transform.translation().y - surface_y);
        let own = pixel_footprint(height, sea.continuous_wave_height, projection, pixels);
        footprint = footprint.min(own);
        if let Some(i) = views.cameras.iter().position(|c| *c == entity) {
            per_view[i] = resolved_cascades(&sea.longest_wavelengths, own, skip);
        }
    }
    let decided = OceanDemand {
        simulate,
        cascades: resolved_cascades(&sea.longest_wavelengths, footprint, skip),
    };
    if *demand != decided {
        *demand = decided;
    }
    if views.cascades != *per_view {
        views.cascades.clone_from(&per_view);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_footprint_grows_with_height_and_field_of_view() {
        let fov = std::f64::consts::FRAC_PI_4;
        let low = pixel_footprint(10.0, 2.0, OceanProjection::Perspective(fov), 1080.0);
        let high = pixel_footprint(1000.0, 2.0, OceanProjection::Perspective(fov), 1080.0);
        assert!((low - 8.0 * 2.0 * (fov / 2.0).tan() / 1080.0).abs() < 1e-12);
        assert!((high / low - 998.0 / 8.0).abs() < 1e-9);
        // Below the crests: the nearest water is still half a metre away.
        let inside = pixel_footprint(1.0, 2.0, OceanProjection::Perspective(fov), 1080.0);
        assert!((inside - MIN_WATER_DISTANCE * 2.0 * (fov / 2.0).tan() / 1080.0).abs() < 1e-15);
        assert_eq!(
            pixel_footprint(50.0, 1.0, OceanProjection::Orthographic(108.0), 1080.0),
            0.1
        );
        assert_eq!(
            pixel_footprint(50.0, 1.0, OceanProjection::Other, 1080.0),
            0.0
        );
    }

    #[test]
    fn cascades_whose_longest_wave_is_under_two_pixels_are_skipped() {
        let longest = [f64::INFINITY, 80.0, 12.0, 2.0];
        assert_eq!(resolved_cascades(&longest, 0.01, true), 0b1111);
        assert_eq!(resolved_cascades(&longest, 1.5, true), 0b0111);
        assert_eq!(resolved_cascades(&longest, 10.0, true), 0b0011);
        // The first cascade is never skipped.
        assert_eq!(resolved_cascades(&longest, 1e6, true), 0b0001);
        // Switched off, no camera, a custom projection: everything.
        assert_eq!(resolved_cascades(&longest, 1e6, false), 0b1111);
        assert_eq!(resolved_cascades(&longest, f64::INFINITY, true), 0b1111);
        assert_eq!(resolved_cascades(&longest, 0.0, true), 0b1111);
        assert_eq!(resolved_cascades(&longest[..2], 0.01, true), 0b0011);
    }
}
