//! Spray: water torn from breaking crests and thrown into the wind.
//!
//! Takes the sea ([`OceanSea`]: the wind and the breaking criterion), the newest wave fields
//! (through [`OceanWaves::surface_points_at`]), the primary camera ([`OceanViews`]) and
//! [`OceanSpray`]; produces, every frame, [`OceanSprayPlan`]: up to [`SPRAY_SITES`] launch
//! sites with their particle counts, which feature `spray`'s bevy_hanabi effect ([`hanabi`])
//! spawns on the GPU.
//!
//! - **Where.** Spray comes from where foam is being made, not from where it lingers: at each
//!   sampled surface point the rate is the foam model's growth G·max(0, T − J₁) (coverage per
//!   second; [`crate::foam`], [`OceanBreaking`]). The points are surface particles whose
//!   undisplaced positions fill a disc of `radius` around the primary camera uniformly
//!   (`samples` per frame on a sunflower pattern turned and shifted at random every frame;
//!   none within `clearance` of the camera, where a sprite would fill the view),
//!   so they weigh the sea as the foam grid does, per unit of undisplaced area.
//! - **At the queries' resolution.** The queries resolve another band than the foam grid
//!   (their own grid per cascade, no foam-texel filter), so their J₁ spreads more or less than
//!   the foam grid's. The threshold and growth are therefore applied in standard deviations:
//!   a point breaks at (1 − J₁)/σ_q > z, with z the criterion's
//!   [`OceanBreaking::deviations`] and σ_q the deviation of J₁ measured over the samples
//!   (a running mean over frames), and grows foam at G σ_J per standard deviation past it.
//!   Spray then lies in the same share of the sea's tail as the foam, whatever the resolution.
//! - **How much.** `density` particles per square metre of new whitecap: a frame's expected
//!   count is the sum over the points of density × ramp × growth × area per point × the
//!   frame's simulated seconds; its fraction carries to the next frame, so the count over any
//!   number of frames is the integral to one particle. In a settled sea the growth balances
//!   the decay, so the rate per square metre is about density × ζ × the mean coverage
//!   (ζ the foam's decay rate): it follows Monahan & O'Muircheartaigh's whitecap law as the
//!   foam does (measured in this module's tests).
//! - **The wind.** Spray is spume, the drops the wind tears from crests, which observations
//!   find from about 7–9 m/s upward (Monahan, Spiel & Davidson 1986; Andreas 1998): none below
//!   `min_wind` (default 7 m/s), rising linearly to the full density `wind_ramp` m/s above it.
//!   Below 3.7 m/s no wave breaks at all ([`crate::sea::WHITECAP_ONSET`]).
//! - **Flight** (the effect's, [`hanabi`]): launched from the crest with the water's velocity,
//!   `wind_share` of the wind and an upward speed up to `lift`; gravity and a linear drag
//!   toward the wind (rate `drag`); the particle dies when it falls back to the height it left
//!   (the water), or at `lifetime`, fading in and out over its flight.
//! - **Off** when `enabled` is false, at the low quality level ([`OceanQuality::Low`]), under
//!   `min_wind`, without a camera or before the first wave fields: no points are sampled and
//!   nothing is spawned.
//!
//! The most particles alive are `max_particles`; a frame asks for no more than that many per
//! lifetime, and [`OceanSprayStats::clipped`] counts what the cap left out.

#[cfg(feature = "spray")]
pub mod hanabi;

use std::f64::consts::PI;

use bevy::{
    camera::Exposure,
    math::{DVec2, DVec3},
    prelude::*,
};

use crate::{
    material::OceanMaterial,
    quality::{OceanQuality, OceanQualityController},
    query::{OceanSurfacePoint, OceanWaves},
    sea::{OceanBreaking, OceanSea},
    settings::{Checker, OceanRange, OceanWarning, ranges},
    sim::OceanClock,
    surface::{OceanOrigin, OceanSurface, OceanViews},
};

/// Launch sites per frame: the effect's slots (each a position and a velocity property).
pub const SPRAY_SITES: usize = 16;

/// Spray from breaking crests: where and how much the ocean throws, and how it flies. A
/// resource; with feature `spray`, [`OceanSprayPlugin`](hanabi::OceanSprayPlugin) inserts it
/// and draws it.
#[derive(Resource, Clone, Debug, PartialEq, Reflect)]
#[reflect(Resource, Default)]
pub struct OceanSpray {
    /// Throw spray at all. Default true (it is also off at the low quality level).
    pub enabled: bool,
    /// Wind speed U₁₀ below which there is no spray, m/s, in [0, 60]. Default 7.
    pub min_wind: f32,
    /// Wind speed above `min_wind` at which the spray reaches its full density, m/s, in
    /// [0.1, 30]. Default 4.
    pub wind_ramp: f32,
    /// Particles per square metre of new whitecap, in [0.01, 100]. Default 3.
    pub density: f32,
    /// Radius of the disc around the primary camera where spray is made, m, in [10, 2000].
    /// Default 150.
    pub radius: f32,
    /// Distance from the camera within which no spray is launched and any flying spray
    /// vanishes (at half of it), so that no sprite fills the view, m, in [0, 100]. Default 6.
    pub clearance: f32,
    /// Surface points sampled per frame over the disc, in [16, 4096]. Default 256.
    pub samples: u32,
    /// Most particles alive, in [1024, 262144]. Default 65536 (changing it rebuilds the effect).
    pub max_particles: u32,
    /// Largest upward launch speed, m/s, in [0, 20]. Default 4.
    pub lift: f32,
    /// Share of the wind's speed a particle is launched with, in [0, 1]. Default 0.3.
    pub wind_share: f32,
    /// Rate at which the air drags a particle toward the wind's velocity, 1/s, in [0, 20].
    /// Default 1.5.
    pub drag: f32,
    /// Longest flight, s, in [0.1, 10]. Default 2.5.
    pub lifetime: f32,
    /// Diameter of a particle's sprite (a puff of drops), m, in [0.01, 2]. Default 0.3.
    pub size: f32,
    /// Opacity of a particle at the height of its flight, in [0, 1]. Default 0.7.
    pub opacity: f32,
}

impl Default for OceanSpray {
    fn default() -> Self {
        Self {
            enabled: true,
            min_wind: ranges::SPRAY_MIN_WIND.default,
            wind_ramp: ranges::SPRAY_WIND_RAMP.default,
            density: ranges::SPRAY_DENSITY.default,
            radius: ranges::SPRAY_RADIUS.default,
            clearance: ranges::SPRAY_CLEARANCE.default,
            samples: ranges::SPRAY_SAMPLES.default as u32,
            max_particles: ranges::SPRAY_MAX_PARTICLES.default as u32,
            lift: ranges::SPRAY_LIFT.default,
            wind_share: ranges::SPRAY_WIND_SHARE.default,
            drag: ranges::SPRAY_DRAG.default,
            lifetime: ranges::SPRAY_LIFETIME.default,
            size: ranges::SPRAY_SIZE.default,
            opacity: ranges::SPRAY_OPACITY.default,
        }
    }
}

impl OceanSpray {
    /// Every range of this type, for tests and tools.
    pub const RANGES: &[OceanRange] = &ranges::SPRAY;

    /// Clamps every field into its range, one warning per changed field.
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let mut c = Checker::new("OceanSpray");
        c.clamp(&ranges::SPRAY_MIN_WIND, &mut self.min_wind);
        c.clamp(&ranges::SPRAY_WIND_RAMP, &mut self.wind_ramp);
        c.clamp(&ranges::SPRAY_DENSITY, &mut self.density);
        c.clamp(&ranges::SPRAY_RADIUS, &mut self.radius);
        c.clamp(&ranges::SPRAY_CLEARANCE, &mut self.clearance);
        c.clamp(&ranges::SPRAY_LIFT, &mut self.lift);
        c.clamp(&ranges::SPRAY_WIND_SHARE, &mut self.wind_share);
        c.clamp(&ranges::SPRAY_DRAG, &mut self.drag);
        c.clamp(&ranges::SPRAY_LIFETIME, &mut self.lifetime);
        c.clamp(&ranges::SPRAY_SIZE, &mut self.size);
        c.clamp(&ranges::SPRAY_OPACITY, &mut self.opacity);
        c.fix_count(
            &ranges::SPRAY_SAMPLES,
            &mut self.samples,
            "is outside",
            |n| n,
        );
        c.fix_count(
            &ranges::SPRAY_MAX_PARTICLES,
            &mut self.max_particles,
            "is outside",
            |n| n,
        );
        c.finish()
    }

    /// The share of the full density the wind `wind_speed` (m/s) gives: 0 below `min_wind`,
    /// rising linearly to 1 at `min_wind + wind_ramp`.
    pub fn wind_factor(&self, wind_speed: f64) -> f64 {
        ((wind_speed - f64::from(self.min_wind)) / f64::from(self.wind_ramp)).clamp(0.0, 1.0)
    }
}

/// One launch site of a frame: where particles leave the water and how fast.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OceanSpraySite {
    /// The crest point, world space, m.
    pub position: Vec3,
    /// The water's velocity there plus the wind's share, m/s (the effect adds the lift).
    pub velocity: Vec3,
    /// Particles launched from it this frame.
    pub count: u32,
}

/// The frame's spray: the launch sites and what they add up to. Written by
/// [`plan_ocean_spray`] every frame.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct OceanSprayPlan {
    /// The sites with particles, strongest first, at most [`SPRAY_SITES`].
    pub sites: Vec<OceanSpraySite>,
    /// Particles this frame: the sum of the sites' counts.
    pub total: u32,
    /// Spacing of the sampled points, m: the effect spreads a site's particles over it.
    pub spacing: f32,
    /// The wind's velocity at 10 m, world space, m/s: what the drag pulls toward.
    pub wind: Vec3,
    /// The sea's gravitational acceleration g, m/s² (the settings' `gravity`): what the
    /// particles fall with.
    pub gravity: f32,
    /// The primary camera's position, world space, m: flying spray vanishes near it.
    pub camera: Vec3,
    /// The radiance of a puff at full opacity, times the camera's exposure (what the sprite
    /// draws), and in alpha the share of its opacity the light leaves (0 at night):
    /// [`spray_radiance`].
    pub light: Vec4,
}

/// Share of the sun's illuminance the clear sky adds on a puff (its irradiance from the whole
/// sky over the sun's: about a fifth on a clear day).
pub const SKY_SHARE: f32 = 0.2;

/// The radiance of a puff of spray, times `exposure` (the camera's, `Exposure::exposure`): a
/// cloud of drops of albedo `albedo` (the foam's colour, [`crate::material::OceanMaterial::foam_color`])
/// lit by the sun, `sun` = its illuminance (lux, times its linear colour) and the unit
/// direction toward it. A puff is seen half lit by the sun on average (a sphere's mean lit
/// share) and lit all round by the sky (`SKY_SHARE` of the sun): L = ρ E (½ + s) / π, fading
/// out as the sun sets (from 6° above the horizon to 3° below), puffs and all: the alpha is
/// that daylight share, so that spray in the dark is not drawn as black dots. Without a sun,
/// the albedo itself (an unlit sprite). A non-finite input gives nothing drawn.
pub fn spray_radiance(albedo: Vec3, sun: Option<(Vec3, Vec3)>, exposure: f32) -> Vec4 {
    let Some((illuminance, toward)) = sun else {
        return albedo.extend(1.0);
    };
    let daylight = ((toward.y + 0.05) / 0.15).clamp(0.0, 1.0);
    let light = albedo * illuminance * (0.5 + SKY_SHARE) / std::f32::consts::PI;
    let radiance = (light * daylight * exposure).extend(daylight);
    if radiance.is_finite() {
        radiance
    } else {
        Vec4::ZERO
    }
}

/// What the spray has done so far, for tests, GUIs and logs.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct OceanSprayStats {
    /// Particles planned since the start (every frame's [`OceanSprayPlan::total`]).
    pub planned: u64,
    /// Particles handed to the GPU effect since the start (planned while it was ready).
    pub emitted: u64,
    /// Particles the `max_particles` cap left out since the start.
    pub clipped: u64,
    /// Simulated seconds of sea the planning has covered (calm ones included).
    pub seconds: f64,
    /// Deviation σ_q of the sampled points' Jacobian J₁ (the running mean).
    pub jacobian_deviation: f64,
    /// Whether the last frame made spray (false: off, calm, or nothing breaking in reach).
    pub active: bool,
}

/// The planner's state between frames.
#[derive(Debug, Default)]
pub struct OceanSprayPlanner {
    /// The fraction of a particle carried to the next frame.
    carry: f64,
    /// Running mean of the sampled J₁'s variance, and the sea revision it belongs to.
    variance: Option<(u64, f64)>,
    /// The frame's random state (SplitMix64).
    random: u64,
    /// What it has planned so far.
    stats: OceanSprayStats,
    /// Scratch: the frame's sources and their rates.
    sources: Vec<DVec2>,
    rates: Vec<(f64, usize)>,
}

/// Weight of a new frame in the running mean of σ_q².
const VARIANCE_WEIGHT: f64 = 0.05;

impl OceanSprayPlanner {
    /// A planner whose random pattern starts from `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            random: seed,
            ..default()
        }
    }

    /// What the planner has planned so far (`emitted` is the effect's to count).
    pub fn stats(&self) -> &OceanSprayStats {
        &self.stats
    }

    /// A uniform number in [0, 1) (SplitMix64).
    fn uniform(random: &mut u64) -> f64 {
        *random = random.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *random;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Plans one frame of `dt` simulated seconds around `centre` (sea x, z): samples the
    /// surface through `surface` (sources → surface points), rates every point and spreads the
    /// frame's particles over the strongest [`SPRAY_SITES`]. `to_world` turns a surface point
    /// (sea x, z and height) into world space. [`Self::stats`] gathers the totals.
    pub fn plan(
        &mut self,
        spray: &OceanSpray,
        sea: &OceanSea,
        centre: DVec2,
        dt: f64,
        surface: impl FnOnce(&[DVec2]) -> Vec<OceanSurfacePoint>,
        to_world: impl Fn(DVec2, f64) -> Vec3,
    ) -> OceanSprayPlan {
        let stats = &mut self.stats;
        let wind = f64::from(sea.settings.wind_speed);
        let factor = spray.wind_factor(wind);
        let breaking: &OceanBreaking = &sea.breaking;
        let direction = sea.spectrum.wind_direction;
        let wind_velocity = DVec3::new(direction.cos(), 0.0, direction.sin()) * wind;
        let radius = f64::from(spray.radius);
        let clearance = f64::from(spray.clearance).min(radius);
        let n = spray.samples.max(1) as usize;
        let area = PI * (radius * radius - clearance * clearance) / n as f64;
        let mut plan = OceanSprayPlan {
            spacing: area.sqrt() as f32,
            wind: wind_velocity.as_vec3(),
            gravity: sea.spectrum.dispersion.gravity as f32,
            ..default()
        };
        let rate = f64::from(spray.density) * factor * breaking.growth;
        if spray.enabled && dt > 0.0 {
            stats.seconds += dt;
        }
        if !(spray.enabled
            && dt > 0.0
            && rate > 0.0
            && area > 0.0
            && breaking.deviations.is_finite())
        {
            self.carry = 0.0;
            stats.active = false;
            return plan;
        }
        // A sunflower over the ring between the clearance and the radius, turned and shifted at
        // random: uniform per unit area.
        let (turn, shift) = (
            Self::uniform(&mut self.random) * 2.0 * PI,
            Self::uniform(&mut self.random),
        );
        let golden = PI * (3.0 - 5f64.sqrt());
        let inner = clearance * clearance;
        self.sources.clear();
        for i in 0..n {
            let u = (i as f64 + shift) / n as f64;
            let r = (inner + (radius * radius - inner) * u).sqrt();
            let angle = i as f64 * golden + turn;
            self.sources
                .push(centre + r * DVec2::new(angle.cos(), angle.sin()));
        }
        let points = surface(&self.sources);
        // σ_q² of J₁ over the samples, a running mean over frames of one sea.
        let (sum, sum2) = points.iter().fold((0.0, 0.0), |(s, s2), p| {
            let d = 1.0 - p.water.breaking_jacobian;
            (s + d, s2 + d * d)
        });
        let count = points.len().max(1) as f64;
        let frame_variance = (sum2 / count - (sum / count).powi(2)).max(0.0);
        let variance = match self.variance {
            Some((revision, v)) if revision == sea.revision => {
                v + VARIANCE_WEIGHT * (frame_variance - v)
            }
            _ => frame_variance,
        };
        self.variance = Some((sea.revision, variance));
        let deviation = variance.sqrt();
        stats.jacobian_deviation = deviation;
        if deviation <= crate::sea::MIN_DEVIATION {
            stats.active = false;
            return plan;
        }
        // Growth per standard deviation past the criterion's depth into the tail, per second.
        let per_deviation = rate * breaking.jacobian_deviation * area * dt;
        self.rates.clear();
        let mut expected = 0.0;
        for (k, p) in points.iter().enumerate() {
            let past = (1.0 - p.water.breaking_jacobian) / deviation - breaking.deviations;
            if past > 0.0 && p.water.height.is_finite() {
                let e = per_deviation * past;
                expected += e;
                self.rates.push((e, k));
            }
        }
        // The cap: no more than `max_particles` per lifetime.
        let cap = f64::from(spray.max_particles) * dt / f64::from(spray.lifetime);
        let wanted = self.carry + expected;
        let total = wanted.min(cap.max(0.0)).floor();
        stats.clipped += (wanted.floor() - total).max(0.0) as u64;
        self.carry = if wanted > cap { 0.0 } else { wanted - total };
        let total = total as u32;
        stats.planned += u64::from(total);
        stats.active = total > 0;
        if total == 0 {
            return plan;
        }
        // The strongest sites share the frame's particles in proportion, largest remainder.
        self.rates
            .sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        self.rates.truncate(SPRAY_SITES);
        let weight: f64 = self.rates.iter().map(|r| r.0).sum();
        let mut shares: Vec<(u32, f64)> = self
            .rates
            .iter()
            .map(|&(e, _)| {
                let exact = f64::from(total) * e / weight;
                (exact.floor() as u32, exact.fract())
            })
            .collect();
        // The fractions sum to the particles the floors left out, fewer than the sites.
        let left = total - shares.iter().map(|s| s.0).sum::<u32>();
        let mut order: Vec<usize> = (0..shares.len()).collect();
        order.sort_by(|&a, &b| shares[b].1.total_cmp(&shares[a].1).then(a.cmp(&b)));
        for &k in order.iter().take(left as usize) {
            shares[k].0 += 1;
        }
        let share = f64::from(spray.wind_share);
        for (&(_, k), &(count, _)) in self.rates.iter().zip(&shares) {
            if count == 0 {
                continue;
            }
            let p = &points[k];
            let velocity = p.water.velocity + share * wind_velocity;
            plan.sites.push(OceanSpraySite {
                position: to_world(p.position, p.water.height),
                velocity: velocity.as_vec3(),
                count,
            });
        }
        plan.total = plan.sites.iter().map(|s| s.count).sum();
        plan
    }
}

/// Whether spray is off for the quality level (it is at [`OceanQuality::Low`]).
pub fn spray_allowed_at(level: OceanQuality) -> bool {
    level != OceanQuality::Low
}

/// Plans the frame's spray ([`OceanSprayPlanner::plan`]) around the primary camera, after the
/// wave queries take the frame's fields. Validates [`OceanSpray`] when it changes.
#[expect(clippy::too_many_arguments, reason = "a system's parameters")]
pub fn plan_ocean_spray(
    mut spray: ResMut<OceanSpray>,
    sea: Res<OceanSea>,
    clock: Res<OceanClock>,
    views: Res<OceanViews>,
    quality: Option<Res<OceanQualityController>>,
    origin: Option<Res<OceanOrigin>>,
    cameras: Query<(&GlobalTransform, Option<&Exposure>)>,
    surfaces: Query<(&GlobalTransform, &MeshMaterial3d<OceanMaterial>), With<OceanSurface>>,
    materials: Option<Res<Assets<OceanMaterial>>>,
    suns: Query<(&DirectionalLight, &GlobalTransform)>,
    mut waves: ResMut<OceanWaves>,
    mut plan: ResMut<OceanSprayPlan>,
    mut stats: ResMut<OceanSprayStats>,
    mut planner: Local<Option<OceanSprayPlanner>>,
) {
    if spray.is_changed() {
        for warning in spray.bypass_change_detection().validate() {
            warn!("bevy_ocean: {warning}");
        }
    }
    let planner = planner.get_or_insert_with(|| OceanSprayPlanner::new(0x5eed_5eed));
    let camera = views.primary().and_then(|c| cameras.get(c).ok());
    let level_allows = quality.is_none_or(|q| spray_allowed_at(q.level));
    let wind_allows = spray.wind_factor(f64::from(sea.settings.wind_speed)) > 0.0;
    let (Some((camera, exposure)), true, true, true) =
        (camera, spray.enabled, level_allows, wind_allows)
    else {
        *plan = OceanSprayPlan::default();
        stats.active = false;
        return;
    };
    if waves.fields().is_none() {
        // Keep the queries evaluating; spray starts with the first fields.
        waves.sample(DVec2::ZERO);
        *plan = OceanSprayPlan::default();
        return;
    }
    let origin = origin.map(|o| *o).unwrap_or_default();
    let surface = surfaces.iter().next();
    let sea_level = surface.map_or(0.0, |(t, _)| t.translation().y);
    let centre = origin.to_sea(camera.translation());
    let time = clock.seconds;
    *plan = planner.plan(
        &spray,
        &sea,
        centre,
        clock.delta.abs(),
        |sources| waves.surface_points_at(sources, time),
        |at, height| origin.to_world(at, sea_level + height as f32),
    );
    // The planner's totals; what was emitted is the effect's count.
    *stats = OceanSprayStats {
        emitted: stats.emitted,
        ..*planner.stats()
    };
    plan.camera = camera.translation();
    let albedo = surface
        .zip(materials.as_deref())
        .and_then(|((_, m), materials)| materials.get(&m.0))
        .map_or(Vec3::splat(0.8), |m| m.foam_color.to_vec3());
    let sun = suns.iter().next().map(|(light, at)| {
        (
            light.illuminance * light.color.to_linear().to_vec3(),
            at.back().as_vec3(),
        )
    });
    let exposure = exposure.copied().unwrap_or_default().exposure();
    plan.light = spray_radiance(albedo, sun, exposure);
}

#[cfg(test)]
mod tests;
