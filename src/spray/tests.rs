//! The spray planner against the foam model's growth and the whitecap law, its gates (wind,
//! quality, off) and its settings; with the wave queries the game uses (default resolution).

use std::time::{Duration, Instant};

use super::*;
use crate::{
    query::OceanWaveQuerySettings,
    sea::{OceanSeaPlugin, monahan_whitecap_fraction},
    settings::{OceanSettings, ranges::checks},
};

/// Frames of the tests, s.
const FRAME: f64 = 1.0 / 60.0;

/// What the planner made of `frames` frames at each of `times` of the sea of `settings`,
/// from the queries the game uses at their default resolution: the stats, and the frame
/// totals' sum.
fn plan_over(
    settings: &OceanSettings,
    spray: &OceanSpray,
    times: impl Iterator<Item = f64>,
    frames: u32,
) -> (OceanSprayStats, u64, OceanSea) {
    let sea = OceanSea::new(settings);
    let mut planner = OceanSprayPlanner::new(7);
    let mut sum = 0;
    let (mut spent, mut calls) = (Duration::ZERO, 0u32);
    for time in times {
        let mut waves = OceanWaves::new(&sea, time, OceanWaveQuerySettings::default());
        assert!(waves.wait_for_current_fields(Duration::from_secs(60)));
        for _ in 0..frames {
            let start = Instant::now();
            let plan = planner.plan(
                spray,
                &sea,
                DVec2::new(30.0, -40.0),
                FRAME,
                |sources| waves.surface_points_at(sources, time),
                |at, height| Vec3::new(at.x as f32, height as f32, at.y as f32),
            );
            spent += start.elapsed();
            calls += 1;
            assert!(plan.sites.len() <= SPRAY_SITES);
            assert_eq!(plan.total, plan.sites.iter().map(|s| s.count).sum::<u32>());
            assert!(
                plan.sites
                    .iter()
                    .all(|s| s.count > 0 && s.position.is_finite() && s.velocity.is_finite())
            );
            sum += u64::from(plan.total);
        }
    }
    println!(
        "planning: {:.3} ms per frame ({} points)",
        1e3 * spent.as_secs_f64() / f64::from(calls.max(1)),
        spray.samples
    );
    (*planner.stats(), sum, sea)
}

/// The standard normal's E[max(0, X − z)] = φ(z) − z (1 − Φ(z)).
fn normal_excess(z: f64) -> f64 {
    let phi = (-0.5 * z * z).exp() / (2.0 * PI).sqrt();
    // Φ by the complementary error function's Abramowitz–Stegun 7.1.26 fit (|ε| < 1.5e-7).
    let x = z / 2f64.sqrt();
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let poly = t
        * (0.254_829_592
            + t * (-0.284_496_736
                + t * (1.421_413_741 + t * (-1.453_152_027 + t * 1.061_405_429))));
    let erfc = poly * (-x * x).exp();
    let upper = if x >= 0.0 {
        0.5 * erfc
    } else {
        1.0 - 0.5 * erfc
    };
    phi - z * upper
}

/// Particles per square metre per second of a plan's stats over the ring `spray` samples.
fn per_area(stats: &OceanSprayStats, spray: &OceanSpray) -> f64 {
    let area = PI * (f64::from(spray.radius).powi(2) - f64::from(spray.clearance).powi(2));
    stats.planned as f64 / (stats.seconds * area)
}

/// In the storm, the spray per square metre is the breaking criterion's mean foam growth
/// (G σ_J E[max(0, X − z)], X standard normal: J₁ taken as Gaussian) times the density within
/// 30 % (J₁'s tail is not quite Gaussian), and of the order of the whitecap turnover ζ·W of
/// Monahan's law (within ×[0.5, 3]: the settled foam's growth is ζ times its mean coverage,
/// which exceeds the fraction W above ½ coverage, plus what the clamp at full coverage loses).
#[test]
fn storm_spray_follows_the_foam_growth_and_the_whitecap_turnover() {
    let _heavy = crate::cpu_heavy_test();
    let settings = OceanSettings::preset("storm").expect("the storm preset");
    let spray = OceanSpray::default();
    let (stats, sum, sea) = plan_over(&settings, &spray, (0..24).map(|i| 3.1 * f64::from(i)), 8);
    assert_eq!(stats.planned, sum);
    let measured = per_area(&stats, &spray);
    let b = sea.breaking;
    let factor = spray.wind_factor(f64::from(settings.wind_speed));
    let density = f64::from(spray.density) * factor;
    let growth = b.growth * b.jacobian_deviation * normal_excess(b.deviations);
    let model = density * growth;
    let turnover = density
        * f64::from(settings.foam.decay)
        * monahan_whitecap_fraction(f64::from(settings.wind_speed));
    println!(
        "storm: {measured:.4} particles/m²/s; the model's growth {model:.4}, ζW {turnover:.4}; \
         σ_q {:.4} against the foam grid's σ_J {:.4}, z {:.3}; {} particles over {:.2} s",
        stats.jacobian_deviation, b.jacobian_deviation, b.deviations, stats.planned, stats.seconds
    );
    assert_eq!(stats.clipped, 0, "{stats:?}");
    assert!(
        (measured / model - 1.0).abs() < 0.3,
        "{measured} against the growth's {model}"
    );
    assert!(
        (0.5..3.0).contains(&(measured / turnover)),
        "{measured} against ζW = {turnover}"
    );
}

/// More wind, more spray; at 3 m/s none, even with the wind gate open (no wave breaks), and
/// none under `min_wind`.
#[test]
fn spray_grows_with_the_wind_and_is_none_in_light_air() {
    let _heavy = crate::cpu_heavy_test();
    let spray = OceanSpray {
        min_wind: 0.0,
        ..default()
    };
    let sea_at = |wind: f32| OceanSettings {
        wind_speed: wind,
        ..OceanSettings::preset("storm").expect("the storm preset")
    };
    let rate = |wind: f32, spray: &OceanSpray| {
        let (stats, ..) = plan_over(&sea_at(wind), spray, (0..6).map(|i| 5.3 * f64::from(i)), 4);
        per_area(&stats, spray)
    };
    assert_eq!(rate(3.0, &spray), 0.0);
    let rates: Vec<f64> = [12.0, 18.0, 25.0].map(|w| rate(w, &spray)).to_vec();
    println!("spray per m² and s at 12, 18, 25 m/s: {rates:?}");
    assert!(
        rates[0] > 0.0 && rates[0] < rates[1] && rates[1] < rates[2],
        "{rates:?}"
    );
    let gated = OceanSpray::default();
    assert_eq!(gated.wind_factor(6.9), 0.0);
    assert_eq!(rate(6.9, &gated), 0.0);
    assert!((gated.wind_factor(9.0) - 0.5).abs() < 1e-6);
}

/// The cap on particles alive holds, and counts what it leaves out.
#[test]
fn the_cap_limits_the_particles_per_lifetime() {
    let spray = OceanSpray {
        density: 100.0,
        max_particles: 1024,
        ..default()
    };
    let settings = OceanSettings::preset("storm").expect("the storm preset");
    let (stats, ..) = plan_over(&settings, &spray, [4.0].into_iter(), 30);
    let cap = f64::from(spray.max_particles) / f64::from(spray.lifetime);
    assert!(
        stats.planned as f64 <= cap * stats.seconds + 1.0,
        "{stats:?}"
    );
    assert!(stats.clipped > 0, "{stats:?}");
}

/// An app with the sea of `settings`, its clock, queries, a camera as the primary view and the
/// planner.
fn app(settings: OceanSettings) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        OceanSeaPlugin,
        crate::query::OceanWavesPlugin,
    ))
    .init_resource::<OceanClock>()
    .insert_resource(settings)
    .init_resource::<OceanSpray>()
    .init_resource::<OceanSprayPlan>()
    .init_resource::<OceanSprayStats>()
    .add_systems(
        PostUpdate,
        plan_ocean_spray.after(crate::query::update_ocean_waves),
    );
    let camera = app
        .world_mut()
        .spawn(GlobalTransform::from_translation(Vec3::new(0.0, 20.0, 0.0)))
        .id();
    app.insert_resource(OceanViews {
        cameras: vec![camera],
        cascades: vec![u32::MAX],
    });
    app
}

/// Runs `frames` frames of `app`, each advancing the ocean clock a 60th of a second and
/// waiting for its fields; the particles planned.
fn run(app: &mut App, frames: u32) -> u64 {
    for _ in 0..frames {
        {
            let mut clock = app.world_mut().resource_mut::<OceanClock>();
            clock.seconds += FRAME;
            clock.delta = FRAME;
        }
        app.update();
        let mut waves = app.world_mut().resource_mut::<OceanWaves>();
        waves.wait_for_current_fields(Duration::from_secs(60));
    }
    app.world().resource::<OceanSprayStats>().planned
}

/// Through the system: the storm plans spray around the camera; at the low quality level, with
/// `enabled` off or without a camera, none.
#[test]
fn the_system_plans_spray_unless_it_is_off() {
    let storm = OceanSettings::preset("storm").expect("the storm preset");
    let mut on = app(storm.clone());
    let planned = run(&mut on, 30);
    assert!(planned > 0, "the storm planned no spray");
    let plan = on.world().resource::<OceanSprayPlan>();
    let near = |s: &OceanSpraySite| s.position.xz().length() <= ranges::SPRAY_RADIUS.default + 30.0;
    assert!(plan.sites.iter().all(near), "{plan:?}");

    let mut low = app(storm.clone());
    low.insert_resource(OceanQualityController::fixed(OceanQuality::Low));
    assert_eq!(run(&mut low, 30), 0);

    let mut off = app(storm.clone());
    off.world_mut().resource_mut::<OceanSpray>().enabled = false;
    assert_eq!(run(&mut off, 30), 0);
    assert!(off.world().resource::<OceanSprayPlan>().sites.is_empty());

    let mut blind = app(storm);
    blind.insert_resource(OceanViews::default());
    assert_eq!(run(&mut blind, 30), 0);
}

/// A puff under a noon sun is the foam's colour lit by it and the sky, times the exposure; it
/// fades out, opacity too, as the sun sets; without a sun it is its albedo; bad light draws
/// nothing.
#[test]
fn spray_is_lit_like_foam_and_vanishes_at_night() {
    let albedo = Vec3::new(0.8, 0.85, 0.87);
    let exposure = bevy::camera::Exposure { ev100: 15.0 }.exposure();
    let noon = spray_radiance(albedo, Some((Vec3::splat(100_000.0), Vec3::Y)), exposure);
    let expected = albedo * 100_000.0 * (0.5 + SKY_SHARE) / std::f32::consts::PI * exposure;
    assert!(
        (noon.truncate() - expected).length() < 1e-4 * expected.length(),
        "{noon}"
    );
    assert_eq!(noon.w, 1.0);
    let low = Vec3::new(1.0, 0.02, 0.0).normalize();
    let dusk = spray_radiance(albedo, Some((Vec3::splat(100_000.0), low)), exposure);
    assert!(dusk.w > 0.0 && dusk.w < 1.0 && dusk.x < noon.x, "{dusk}");
    let night = Vec3::new(1.0, -0.2, 0.0).normalize();
    let dark = spray_radiance(albedo, Some((Vec3::splat(100_000.0), night)), exposure);
    assert_eq!(dark, Vec4::ZERO);
    assert_eq!(spray_radiance(albedo, None, exposure), albedo.extend(1.0));
    let bad = spray_radiance(albedo, Some((Vec3::splat(f32::NAN), Vec3::Y)), exposure);
    assert_eq!(bad, Vec4::ZERO);
}

/// Bad settings are clamped with one warning naming the field; the planner stays finite.
#[test]
fn bad_settings_are_clamped_with_a_warning() {
    let mut spray = OceanSpray {
        radius: f32::NAN,
        density: -1.0,
        samples: 0,
        lifetime: f32::INFINITY,
        ..default()
    };
    let warnings = spray.validate();
    let fields: Vec<&str> = warnings.iter().map(|w| w.field.as_str()).collect();
    assert_eq!(
        fields,
        ["density", "radius", "lifetime", "samples"],
        "{warnings:?}"
    );
    assert!(spray.radius.is_finite() && spray.density > 0.0 && spray.samples >= 16);
    assert!(spray.validate().is_empty());
}

#[test]
fn every_f32_field_has_a_range_and_every_range_is_validated() {
    checks::assert_every_f32_is_ranged(
        "OceanSpray",
        &OceanSpray::default(),
        OceanSpray::RANGES,
        &[],
        &[],
    );
    checks::assert_every_range_is_validated(
        "OceanSpray",
        OceanSpray::RANGES,
        &[],
        OceanSpray::validate,
    );
}
