//! The tests of [`OceanWaves`] as a whole: with its plugin in an app (on a clock, within the
//! background thread's CPU share, in a multi-threaded schedule) and, at its default resolution,
//! against the drawn surface; and the small sea every test of the queries uses.

use std::time::{Duration, Instant};

use bevy::{math::DVec2, prelude::*};

use super::*;
use crate::{
    sea::OceanSeaPlugin,
    settings::{OceanCascade, OceanSettings},
};

/// The small sea of every query test: two 64² cascades (150 and 26 m), a 12 m/s wind.
pub(super) fn settings() -> OceanSettings {
    let mut s = OceanSettings {
        fft_size: 64,
        wind_speed: 12.0,
        choppiness: 1.0,
        cascade_layout: crate::settings::OceanCascadeLayout::Explicit,
        cascades: vec![
            OceanCascade { tile_length: 150.0 },
            OceanCascade { tile_length: 26.0 },
        ],
        ..Default::default()
    };
    s.validate();
    s
}

/// An app with the sea of `settings()`, its clock and the wave queries.
fn waves_app() -> App {
    let mut app = App::new();
    app.init_resource::<OceanClock>()
        .insert_resource(settings())
        .add_plugins((OceanSeaPlugin, OceanWavesPlugin));
    app.update();
    app
}

/// Steps `app` one 60th of a second of clock and wall time, sampling `point`, until the
/// queries have fields (at most 10 s); returns the sample.
fn sample_until_ready(app: &mut App, point: DVec2) -> OceanWaterSample {
    let start = Instant::now();
    loop {
        let sample = app.world_mut().resource_mut::<OceanWaves>().sample(point);
        if sample.fields_time.is_some() {
            return sample;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no fields after 10 s"
        );
        app.world_mut().resource_mut::<OceanClock>().seconds += 1.0 / 60.0;
        std::thread::sleep(Duration::from_millis(16));
        app.update();
    }
}

#[test]
fn samples_never_wait_and_are_the_exact_sea_moved_to_the_clock() {
    // Timed (an answer within 50 ms): not beside the tests that load every core.
    let _quiet = crate::cpu_heavy_test();
    let mut app = waves_app();
    let point = DVec2::new(-3.0, 11.0);
    // Not sampled yet: nothing runs.
    assert!(!app.world().resource::<OceanWaves>().is_evaluating());
    // The first sample answers at once, with still water.
    let start = Instant::now();
    let first = app.world_mut().resource_mut::<OceanWaves>().sample(point);
    assert!(start.elapsed() < Duration::from_millis(50));
    assert_eq!(first, OceanWaterSample::still(point));
    let sample = sample_until_ready(&mut app, point);
    let waves = app.world().resource::<OceanWaves>();
    assert!(waves.is_evaluating());
    let fields_time = sample.fields_time.expect("ready");
    // The fields are the exact sea of their time (this sea's N is under the cap).
    let mut exact = OceanWaveQuery::new(&OceanSea::new(&settings()));
    let at_fields = waves.fields().expect("ready").sample(point, fields_time);
    assert_eq!(at_fields, exact.sample(point, fields_time));
    // Moved 50 ms with their time derivatives: within 5 mm of the exact sea then.
    let later = waves
        .fields()
        .expect("ready")
        .sample(point, fields_time + 0.05);
    let truth = exact.sample(point, fields_time + 0.05);
    assert!(
        (later.height - truth.height).abs() < 5e-3,
        "{} vs {}",
        later.height,
        truth.height
    );
}

#[test]
fn waiting_gives_every_frame_the_fields_of_its_time() {
    let mut app = waves_app();
    let mut exact = OceanWaveQuery::new(&OceanSea::new(&settings()));
    let points = [DVec2::new(1.0, 2.0), DVec2::new(-40.0, 7.5)];
    for frame in 1..=5 {
        // Frames far faster than the worker: each waits for its own time's fields.
        app.world_mut().resource_mut::<OceanClock>().seconds = f64::from(frame) * 0.25;
        app.update();
        let mut waves = app.world_mut().resource_mut::<OceanWaves>();
        assert!(waves.wait_for_current_fields(Duration::from_secs(10)));
        let now = waves.time();
        assert_eq!(waves.fields().map(|f| f.time), Some(now));
        // Many points at a time near the clock's: the fields moved there, point by point.
        let at = now - 0.01;
        let many = waves.sample_many_at(&points, at);
        let fields = waves.fields().expect("waited");
        for (point, sample) in points.iter().zip(&many) {
            assert_eq!(*sample, fields.sample(*point, at));
        }
        // This sea's N is under the cap: the fields are the exact sea of their time.
        let truth = exact.sample(points[0], now);
        assert_eq!(fields.sample(points[0], now), truth);
    }
}

#[test]
fn a_new_sea_drops_the_old_fields_and_the_worker_stops_unsampled() {
    let mut app = waves_app();
    let point = DVec2::new(4.0, -7.0);
    sample_until_ready(&mut app, point);
    let mut windier = settings();
    windier.wind_speed = 20.0;
    app.insert_resource(windier.clone());
    app.update();
    // The old sea's fields are gone at once; the new sea's arrive.
    let sample = app.world_mut().resource_mut::<OceanWaves>().sample(point);
    assert_eq!(sample.fields_time, None);
    let sample = sample_until_ready(&mut app, point);
    let time = sample.fields_time.expect("ready");
    let truth = OceanWaveQuery::new(&OceanSea::new(&windier)).sample(point, time);
    let waves = app.world().resource::<OceanWaves>();
    assert_eq!(waves.fields().expect("ready").sample(point, time), truth);
    // Unsampled for long enough, the thread stops.
    for _ in 0..=IDLE_UPDATES + 1 {
        app.update();
    }
    assert!(!app.world().resource::<OceanWaves>().is_evaluating());
}

#[test]
fn the_background_thread_stays_within_its_cpu_share() {
    // Not beside the tests that load every core: they would stretch each evaluation.
    let _quiet = crate::cpu_heavy_test();
    let mut app = waves_app();
    app.insert_resource(OceanWaveQuerySettings {
        cpu_share: 0.1,
        ..default()
    });
    let point = DVec2::new(1.0, 2.0);
    sample_until_ready(&mut app, point);
    let before = app.world().resource::<OceanWaves>().stats();
    let start = Instant::now();
    while start.elapsed() < Duration::from_millis(1500) {
        app.world_mut().resource_mut::<OceanWaves>().sample(point);
        app.world_mut().resource_mut::<OceanClock>().seconds += 1.0 / 60.0;
        std::thread::sleep(Duration::from_millis(5));
        app.update();
    }
    let after = app.world().resource::<OceanWaves>().stats();
    let share = (after.busy_seconds - before.busy_seconds) / start.elapsed().as_secs_f64();
    assert!(after.evaluations > before.evaluations, "{after:?}");
    // Within its share, give or take one evaluation in flight.
    let per = after.busy_seconds / after.evaluations as f64;
    assert!(
        share <= 0.1 + per / start.elapsed().as_secs_f64() + 0.02,
        "the worker used {:.1} % of a core",
        share * 100.0
    );
}

#[test]
fn the_default_resolution_is_within_centimetres_of_the_drawn_surface() {
    // The default sea (three 256² cascades) drawn, against what OceanWaves answers by
    // default: its fields at 128² and 50 ms old, moved to the time asked. Printed: the
    // figures of BENCHMARKS.md.
    let sea = OceanSea::default();
    let cap = OceanWaveQuerySettings::default().cap();
    let mut drawn = OceanWaveQuery::new(&sea);
    let mut capped = OceanWaveQuery::with_resolution(&sea, cap);
    let points: Vec<DVec2> = (0..400)
        .map(|i| DVec2::new(f64::from(i) * 3.7 - 700.0, f64::from(i % 23) * 11.3))
        .collect();
    let time = 40.0;
    for (label, age, rms_bound, worst_bound) in
        [("fresh", 0.0, 0.05, 0.2), ("50 ms old", 0.05, 0.05, 0.2)]
    {
        capped.prepare(time - age);
        let fields = capped.fields().expect("prepared");
        let (mut worst, mut sum2) = (0.0f64, 0.0);
        for &p in &points {
            let d = fields.sample(p, time).height - drawn.sample(p, time).height;
            worst = worst.max(d.abs());
            sum2 += d * d;
        }
        let rms = (sum2 / points.len() as f64).sqrt();
        println!(
            "default queries ({cap}², {label}) vs drawn: RMS {rms:.4} m, worst {worst:.4} m \
             (H_s {:.2} m)",
            sea.significant_wave_height
        );
        assert!(
            rms < rms_bound && worst < worst_bound,
            "{label}: {rms} {worst}"
        );
    }
}

#[test]
fn a_multi_threaded_app_sampling_every_frame_never_hangs() {
    // The demo's camera at ultra: a system of the multi-threaded schedule samples every
    // frame while four 512² cascades are evaluated in the background. Bounded in time.
    let (done, finished) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut app = App::new();
        app.add_plugins(bevy::app::TaskPoolPlugin::default())
            .init_resource::<OceanClock>()
            .insert_resource(OceanSettings {
                fft_size: 512,
                cascade_layout: crate::settings::OceanCascadeLayout::Explicit,
                cascades: [1000.0, 1000.0 / 6.0, 1000.0 / 40.0, 1000.0 / 240.0]
                    .map(|tile_length| OceanCascade { tile_length })
                    .to_vec(),
                ..default()
            })
            .add_plugins((OceanSeaPlugin, OceanWavesPlugin))
            .add_systems(
                Update,
                |mut waves: ResMut<OceanWaves>, mut clock: ResMut<OceanClock>| {
                    clock.seconds += 1.0 / 60.0;
                    waves.sample(DVec2::new(clock.seconds, 3.0));
                },
            );
        for run in 0..3 {
            for _ in 0..100 {
                app.update();
            }
            let _ = done.send(run);
        }
    });
    for run in 0..3 {
        let finished_run = finished
            .recv_timeout(Duration::from_secs(60))
            .unwrap_or_else(|_| panic!("run {run} of 100 frames did not finish in 60 s"));
        assert_eq!(finished_run, run);
    }
}

/// A thousand kilometres out (a whole number of the 150 m common period away) the queries
/// answer what they answer near the origin: their positions are f64 sea coordinates.
#[test]
fn queries_a_thousand_kilometres_out_match_the_origin() {
    let mut query = OceanWaveQuery::new(&OceanSea::new(&settings()));
    let shift = DVec2::new(150.0 * 6667.0, -150.0 * 6667.0);
    let time = 7.25;
    for point in [DVec2::new(3.3, 4.4), DVec2::new(-71.2, 18.9)] {
        let near = query.sample(point, time);
        let far = query.sample(point + shift, time);
        assert!((near.height - far.height).abs() < 1e-6, "{near:?} {far:?}");
        assert!((near.normal - far.normal).length() < 1e-6);
        assert!((near.source + shift - far.source).length() < 1e-6);
    }
    // Through a floating origin: a world position near Bevy's origin, the origin far out.
    let origin = crate::surface::OceanOrigin { offset: shift };
    let world = Vec3::new(3.3, 0.0, 4.4);
    let far = query.sample(origin.to_sea(world), time);
    let near = query.sample(DVec2::new(3.3, 4.4), time);
    assert!((near.height - far.height).abs() < 1e-6);
}
