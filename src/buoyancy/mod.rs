//! Buoyancy: the water's push on a floating body, from the CPU wave queries.
//!
//! Takes a body's sample points ([`OceanBuoyancyPoint`]: body-space positions, each carrying a
//! share of the body's volume as a vertical slab), the points' world positions and velocities,
//! and the water above each point ([`OceanWaterSample`], from [`crate::query::OceanWaves`]);
//! produces the force the water exerts at each point ([`OceanBuoyancy::force_at`]):
//!
//! - **Pressure** (Archimedes, and its Froude–Krylov form in waves): ρ g V f along the surface
//!   normal n, where V is the point's volume and f the submerged fraction of its slab (a
//!   vertical prism of the point's height h centred on it: f = clamp((η − y + h/2) / h, 0, 1),
//!   η the water height above the point). In a linear wave the pressure is constant along the
//!   surface, so near the surface its gradient is normal to it (the Froude–Krylov force of linear
//!   wave theory; Faltinsen, *Sea Loads on Ships and Offshore Structures*, 1990, ch. 2–3); in
//!   calm water n is vertical and the force is Archimedes'. The wave part of the pressure decays
//!   with depth, so a point deeper than its slab is pushed along a direction that turns from n
//!   to the vertical within one more slab height.
//! - **Drag**: ρ V f c (u − v), the water's linear drag on the point's velocity v relative to the
//!   water's u, with one coefficient c for vertical and one for horizontal motion (1/s). It lumps
//!   the damping of the waves a moving hull radiates with viscous drag; acting at the points, it
//!   also damps pitch and roll. Added mass is not modelled: the drag sets the damping such a term
//!   would add, not the lengthening of a body's heave period.
//! - **Angular drag**: an angular deceleration c_ω ω f̄, f̄ the submerged share of the volume.
//!
//! With upright slabs (a box floating level) the submerged volume is exact, so a body floats at
//! its density ratio: a box of density ρ_b sinks to ρ_b / ρ_w of its height (tested on Avian,
//! [`avian`]). Points are given, or made from a shape's volume ([`OceanBuoyancy::points_in`]:
//! cells of its bounds, each with the volume and centroid of the part inside the shape).
//!
//! The engine's side (a rigid body's pose, velocities and force API, the physics step's time) is
//! [`avian`]'s (feature `avian`); this module is plain math, unit-tested without one.

#[cfg(feature = "avian")]
pub mod avian;

use bevy::prelude::*;

use crate::{
    query::OceanWaterSample,
    settings::{Checker, OceanRange, OceanWarning, ranges},
};

/// A sample point of a floating body: a share of its volume, as a vertical slab.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
pub struct OceanBuoyancyPoint {
    /// Position in the body's space (relative to its origin, in its axes), m.
    pub position: Vec3,
    /// The volume the point stands for, m³ (positive).
    pub volume: f32,
    /// Height of the point's slab, m (positive): the point is fully submerged when the water is
    /// half of it above the point, dry when it is half of it below.
    pub height: f32,
}

impl OceanBuoyancyPoint {
    /// The submerged fraction of the slab, in [0, 1], of a point at world height `y` under water
    /// at height `water_height` (m).
    pub fn submerged_fraction(&self, y: f32, water_height: f32) -> f32 {
        ((water_height - y + 0.5 * self.height) / self.height).clamp(0.0, 1.0)
    }
}

/// Makes a body float on the ocean: its sample points and the water's density and drag. With
/// feature `avian`, put it on an Avian rigid body and add
/// [`OceanAvianPlugin`](avian::OceanAvianPlugin).
#[derive(Component, Clone, Debug, PartialEq, Reflect)]
#[reflect(Component, Default)]
pub struct OceanBuoyancy {
    /// Sample points in the body's space. Empty (the default): made from the body's collider,
    /// `resolution` cells per axis of its bounds.
    pub points: Vec<OceanBuoyancyPoint>,
    /// Cells along the longest side of the collider's bounds when the points are made from it
    /// ([`Self::points_in`]), in [1, 8]. Default 3 (a cube: 27 points).
    pub resolution: u32,
    /// Density of the water, kg/m³, in [500, 1500]. Default 1025 (sea water; fresh water 1000).
    pub water_density: f32,
    /// Drag on a submerged point's vertical velocity relative to the water, 1/s, in [0, 20].
    /// Default 2 (about a fifth of critical damping for a box floating 0.5 m deep).
    pub vertical_drag: f32,
    /// Drag on its horizontal velocity relative to the water, 1/s, in [0, 20]. Default 0.5.
    pub horizontal_drag: f32,
    /// Damping of the body's rotation when fully submerged, 1/s, in [0, 20]. Default 1.
    pub angular_drag: f32,
}

impl Default for OceanBuoyancy {
    fn default() -> Self {
        Self {
            points: Vec::new(),
            resolution: ranges::BUOYANCY_RESOLUTION.default as u32,
            water_density: ranges::BUOYANCY_WATER_DENSITY.default,
            vertical_drag: ranges::BUOYANCY_VERTICAL_DRAG.default,
            horizontal_drag: ranges::BUOYANCY_HORIZONTAL_DRAG.default,
            angular_drag: ranges::BUOYANCY_ANGULAR_DRAG.default,
        }
    }
}

/// Sub-samples per axis of a cell when points are made from a shape.
const SUBSAMPLES: u32 = 4;

impl OceanBuoyancy {
    /// Every range of this type, for tests and tools.
    pub const RANGES: &[OceanRange] = &ranges::BUOYANCY;

    /// Buoyancy with the given sample points and default water.
    pub fn with_points(points: Vec<OceanBuoyancyPoint>) -> Self {
        Self {
            points,
            ..default()
        }
    }

    /// Clamps every field into its range and drops sample points that are not finite or have
    /// no volume or height, one warning per field.
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let mut c = Checker::new("OceanBuoyancy");
        c.clamp(&ranges::BUOYANCY_WATER_DENSITY, &mut self.water_density);
        c.clamp(&ranges::BUOYANCY_VERTICAL_DRAG, &mut self.vertical_drag);
        c.clamp(&ranges::BUOYANCY_HORIZONTAL_DRAG, &mut self.horizontal_drag);
        c.clamp(&ranges::BUOYANCY_ANGULAR_DRAG, &mut self.angular_drag);
        c.fix_count(
            &ranges::BUOYANCY_RESOLUTION,
            &mut self.resolution,
            "is outside",
            |r| r,
        );
        let before = self.points.len();
        self.points.retain(|p| {
            p.position.is_finite()
                && p.volume.is_finite()
                && p.volume > 0.0
                && p.height.is_finite()
                && p.height > 0.0
        });
        if self.points.len() < before {
            c.warn(
                "points",
                format!(
                    "{} of {before} points are not finite or have no volume or height; dropped",
                    before - self.points.len()
                ),
            );
        }
        c.finish()
    }

    /// Sample points of the shape inside the box `min`..`max` (body space, m) for which
    /// `contains` is true: cells of about equal sides, `resolution` along the box's longest
    /// side and as many as fit along the others (at least two across each horizontal side, so
    /// that the points resist pitch and roll; one vertically is enough for the submerged
    /// volume of an upright body). Each cell's point is the centroid of its part inside the
    /// shape with that part's volume (both from 4³ sub-samples), and the cell's height is its
    /// slab. A box's own bounds give exact, equal cells.
    pub fn points_in(
        min: Vec3,
        max: Vec3,
        resolution: u32,
        contains: impl Fn(Vec3) -> bool,
    ) -> Vec<OceanBuoyancyPoint> {
        let size = max - min;
        if !size.is_finite() || size.min_element() <= 0.0 {
            return Vec::new();
        }
        let resolution = resolution.max(1);
        let side = size.max_element() / resolution as f32;
        let across = resolution.min(2);
        let count = |extent: f32, least: u32| ((extent / side).round() as u32).max(least);
        let cells = UVec3::new(
            count(size.x, across),
            count(size.y, 1),
            count(size.z, across),
        );
        let cell = size / cells.as_vec3();
        let sub = cell / SUBSAMPLES as f32;
        let sub_volume = sub.x * sub.y * sub.z;
        let mut points = Vec::new();
        for i in 0..cells.x {
            for j in 0..cells.y {
                for k in 0..cells.z {
                    let corner = min + cell * UVec3::new(i, j, k).as_vec3();
                    let (mut sum, mut inside) = (Vec3::ZERO, 0u32);
                    for a in 0..SUBSAMPLES {
                        for b in 0..SUBSAMPLES {
                            for d in 0..SUBSAMPLES {
                                let p = corner
                                    + sub * (UVec3::new(a, b, d).as_vec3() + Vec3::splat(0.5));
                                if contains(p) {
                                    sum += p;
                                    inside += 1;
                                }
                            }
                        }
                    }
                    if inside > 0 {
                        points.push(OceanBuoyancyPoint {
                            position: sum / inside as f32,
                            volume: sub_volume * inside as f32,
                            height: cell.y,
                        });
                    }
                }
            }
        }
        points
    }

    /// The water's force at one sample point, N, and the point's submerged volume, m³: `at` and
    /// `velocity` are the point's world position (m) and velocity (m/s), `water` the water above
    /// it, `gravity` the acceleration of gravity (m/s², pointing down). Zero for a point out of
    /// the water or a sample that is not finite.
    pub fn force_at(
        &self,
        point: &OceanBuoyancyPoint,
        at: Vec3,
        velocity: Vec3,
        water: &OceanWaterSample,
        gravity: f32,
    ) -> (Vec3, f32) {
        let height = water.height as f32;
        let normal = water.normal.as_vec3();
        let flow = water.velocity.as_vec3();
        if !(height.is_finite() && normal.is_finite() && flow.is_finite()) {
            return (Vec3::ZERO, 0.0);
        }
        let submerged = point.submerged_fraction(at.y, height);
        if submerged <= 0.0 {
            return (Vec3::ZERO, 0.0);
        }
        let displaced = self.water_density * point.volume * submerged;
        // Below its slab the push turns from the surface's normal to the vertical.
        let depth = (height - at.y) / point.height - 0.5;
        let direction = normal
            .lerp(Vec3::Y, depth.clamp(0.0, 1.0))
            .normalize_or(Vec3::Y);
        let relative = flow - velocity;
        let drag = Vec3::new(
            self.horizontal_drag * relative.x,
            self.vertical_drag * relative.y,
            self.horizontal_drag * relative.z,
        );
        let force = displaced * (gravity * direction + drag);
        (force, point.volume * submerged)
    }
}

#[cfg(test)]
mod tests {
    use bevy::math::{DVec2, DVec3};

    use super::*;
    use crate::settings::ranges::checks;

    #[test]
    fn every_f32_field_has_a_range_and_every_range_is_validated() {
        checks::assert_every_f32_is_ranged(
            "OceanBuoyancy",
            &OceanBuoyancy::default(),
            OceanBuoyancy::RANGES,
            &[],
            &[],
        );
        checks::assert_every_range_is_validated(
            "OceanBuoyancy",
            OceanBuoyancy::RANGES,
            &[],
            OceanBuoyancy::validate,
        );
    }

    #[test]
    fn bad_buoyancy_is_clamped_with_one_warning_per_field() {
        let point = OceanBuoyancyPoint {
            position: Vec3::ZERO,
            volume: 1.0,
            height: 1.0,
        };
        let mut b = OceanBuoyancy {
            points: vec![
                point,
                OceanBuoyancyPoint {
                    volume: -1.0,
                    ..point
                },
                OceanBuoyancyPoint {
                    position: Vec3::NAN,
                    ..point
                },
            ],
            resolution: 0,
            water_density: f32::NAN,
            vertical_drag: -3.0,
            horizontal_drag: f32::INFINITY,
            angular_drag: 1.0,
        };
        let warnings = b.validate();
        let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
        assert_eq!(
            fields,
            [
                "water_density",
                "vertical_drag",
                "horizontal_drag",
                "resolution",
                "points"
            ],
            "{warnings:?}"
        );
        assert_eq!(b.points, [point]);
        assert_eq!(
            (
                b.resolution,
                b.water_density,
                b.vertical_drag,
                b.horizontal_drag
            ),
            (1, 1025.0, 0.0, 20.0)
        );
        assert!(b.validate().is_empty());
    }

    /// The water at rest at height `height`.
    fn still(height: f64) -> OceanWaterSample {
        OceanWaterSample {
            height,
            ..OceanWaterSample::still(DVec2::ZERO)
        }
    }

    #[test]
    fn a_box_made_of_points_displaces_its_submerged_volume() {
        let size = Vec3::new(2.0, 1.0, 3.0);
        // Cells of 1 m: 2 × 1 × 3.
        let points = OceanBuoyancy::points_in(-size / 2.0, size / 2.0, 3, |_| true);
        assert_eq!(points.len(), 6);
        let total: f32 = points.iter().map(|p| p.volume).sum();
        assert!((total - 6.0).abs() < 1e-5, "{total}");
        let b = OceanBuoyancy::with_points(points);
        // The box's centre at 0.2 m below the water: 0.7 of it under water.
        for draft in [0.0f32, 0.1, 0.35, 0.5, 0.7, 0.93, 1.0] {
            let water = still(f64::from(draft) - 0.5);
            let (mut force, mut volume) = (Vec3::ZERO, 0.0);
            for p in &b.points {
                let (f, v) = b.force_at(p, p.position, Vec3::ZERO, &water, 9.81);
                force += f;
                volume += v;
            }
            let expected = 6.0 * draft;
            assert!((volume - expected).abs() < 1e-5, "{draft}: {volume}");
            let lift = 1025.0 * 9.81 * expected;
            assert!((force.y - lift).abs() < 1e-3 * lift.max(1.0), "{force}");
            assert!(force.xz().length() < 1e-3, "{force}");
        }
    }

    #[test]
    fn a_sphere_made_of_points_has_its_volume() {
        let r = 1.5f32;
        let points =
            OceanBuoyancy::points_in(Vec3::splat(-r), Vec3::splat(r), 4, |p| p.length() <= r);
        let total: f32 = points.iter().map(|p| p.volume).sum();
        let exact = 4.0 / 3.0 * std::f32::consts::PI * r * r * r;
        // 4³ cells of 4³ sub-samples: within 2 % of its volume.
        assert!(
            (total / exact - 1.0).abs() < 0.02,
            "{total} against {exact}"
        );
        // Symmetric: the centroid at the centre.
        let centroid: Vec3 = points.iter().map(|p| p.position * p.volume).sum::<Vec3>() / total;
        assert!(centroid.length() < 1e-4, "{centroid}");
        // A degenerate box has no points (no NaN).
        assert!(OceanBuoyancy::points_in(Vec3::ZERO, Vec3::ZERO, 3, |_| true).is_empty());
        assert!(OceanBuoyancy::points_in(Vec3::ZERO, Vec3::NAN, 3, |_| true).is_empty());
    }

    #[test]
    fn the_push_follows_the_normal_at_the_surface_and_the_vertical_below() {
        let b = OceanBuoyancy {
            vertical_drag: 0.0,
            horizontal_drag: 0.0,
            ..default()
        };
        let point = OceanBuoyancyPoint {
            position: Vec3::ZERO,
            volume: 1.0,
            height: 1.0,
        };
        let tilted = DVec3::new(0.3, 1.0, 0.0).normalize();
        let water = |height| OceanWaterSample {
            normal: tilted,
            ..still(height)
        };
        let (f, _) = b.force_at(&point, Vec3::ZERO, Vec3::ZERO, &water(0.5), 9.81);
        assert!(f.normalize().angle_between(tilted.as_vec3()) < 1e-5, "{f}");
        let (f, _) = b.force_at(&point, Vec3::ZERO, Vec3::ZERO, &water(2.0), 9.81);
        assert!(f.normalize().angle_between(Vec3::Y) < 1e-5, "{f}");
        assert!((f.length() - 1025.0 * 9.81).abs() < 1e-2, "{f}");
        // Above the water, a NaN sample: nothing.
        let (f, v) = b.force_at(&point, Vec3::Y * 5.0, Vec3::ZERO, &water(0.0), 9.81);
        assert_eq!((f, v), (Vec3::ZERO, 0.0));
        let (f, v) = b.force_at(&point, Vec3::ZERO, Vec3::ZERO, &water(f64::NAN), 9.81);
        assert_eq!((f, v), (Vec3::ZERO, 0.0));
    }

    #[test]
    fn drag_opposes_the_motion_relative_to_the_water() {
        let b = OceanBuoyancy::default();
        let point = OceanBuoyancyPoint {
            position: Vec3::ZERO,
            volume: 2.0,
            height: 1.0,
        };
        let water = OceanWaterSample {
            velocity: DVec3::new(1.0, 0.5, 0.0),
            ..still(1.0)
        };
        let (f, _) = b.force_at(&point, Vec3::ZERO, Vec3::new(1.0, -0.5, 2.0), &water, 0.0);
        let mass = 1025.0 * 2.0;
        let expected = mass * Vec3::new(0.0, 2.0 * 1.0, 0.5 * -2.0);
        assert!((f - expected).length() < 1e-2, "{f} against {expected}");
    }
}
