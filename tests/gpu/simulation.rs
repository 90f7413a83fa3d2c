//! The GPU simulation against the f64 CPU reference (`bevy_ocean::reference`): every output
//! field of every cascade at full and half precision and with either FFT kernel, settings
//! changes from one frame to the next, exact periodic time, the mips, and what runs when (field
//! sets, zero choppiness, round-robin cascades, the initial spectrum rebuilt only when its
//! settings change). Its settings, app, readback and comparison helpers serve the other GPU test
//! modules.

use std::time::Duration;

use bevy::prelude::*;
use bevy_ocean::{
    headless::ocean_simulates,
    prelude::*,
    reference::{Field, ReferenceCascade, ReferenceFields},
    sim::{OceanFrameStats, OceanImages, OceanSimulationStatus, OceanTexturePrecision},
};

use bevy_ocean_dev::{
    harness::{GpuApp, GpuAppOptions},
    metrics::{FIELD_CHANNELS, relative_l2},
};

/// Small but complete: two cascades, swell, finite depth, capillary waves, strong chop.
pub(crate) fn test_settings() -> OceanSettings {
    OceanSettings {
        fft_size: 64,
        depth: OceanDepth::Finite(30.0),
        wind_speed: 14.0,
        wind_direction: 30.0,
        fetch: 200_000.0,
        swell: 0.3,
        spread_blend: 0.9,
        choppiness: 1.2,
        seed: 42,
        cascade_layout: bevy_ocean::settings::OceanCascadeLayout::Explicit,
        cascades: vec![
            OceanCascade { tile_length: 120.0 },
            OceanCascade { tile_length: 21.0 },
        ],
        ..default()
    }
}

pub(crate) fn ocean_app(settings: OceanSettings, time_step: Duration) -> GpuApp {
    ocean_app_with(settings, time_step, None)
}

fn ocean_app_with(
    settings: OceanSettings,
    time_step: Duration,
    precision: Option<OceanTexturePrecision>,
) -> GpuApp {
    let mut app = GpuApp::with_options(GpuAppOptions { time_step }, |app| {
        if let Some(precision) = precision {
            app.insert_resource(precision);
        }
        app.insert_resource(settings).add_plugins(OceanPlugin);
    });
    wait_for_simulation(&mut app);
    app
}

/// Steps until the simulation has run for the current settings (shaders load asynchronously).
pub(crate) fn wait_for_simulation(app: &mut GpuApp) {
    app.step_until("the ocean simulation", 300, |app| ocean_simulates(&app.app));
}

fn reference_fields(settings: &OceanSettings, time: f64) -> Vec<ReferenceFields> {
    ReferenceCascade::all(&OceanSea::new(settings))
        .iter()
        .map(|cascade| cascade.fields(time))
        .collect()
}

pub(crate) use bevy_ocean_dev::metrics::Readback;

pub(crate) fn read(app: &GpuApp) -> Readback {
    Readback::of(app)
}

/// Every channel of every texture of every cascade within `tolerance` (relative L2) of the
/// reference; returns the worst error.
pub(crate) fn compare_with_reference(
    readback: &Readback,
    settings: &OceanSettings,
    tolerance: f64,
) -> f64 {
    let lambda = f64::from(settings.choppiness);
    let reference = reference_fields(settings, readback.time);
    let mut worst: f64 = 0.0;
    for (c, fields) in reference.iter().enumerate() {
        let c = c as u32;
        for channel in &FIELD_CHANNELS {
            let name = channel.name;
            let error = relative_l2(
                &readback.channel(channel, c),
                &channel.expected(fields, lambda),
            );
            eprintln!("cascade {c} {name}: relative L2 {error:.2e}");
            assert!(
                error < tolerance,
                "cascade {c} {name}: relative L2 error {error:.2e} ≥ {tolerance:.0e}"
            );
            worst = worst.max(error);
        }
    }
    worst
}

/// Full precision (rgba32float): f32 spectrum, f32 FFT with f64 twiddles, exact integer
/// phases. Measured on lavapipe (2026-12-16): 4.1e-6 for the mixed-radix kernel and 4.0e-6 for
/// the radix-2 baseline (the f32 spectrum and phases dominate, not the transform); the bound is
/// the accuracy target of the FFT (docs/physics.md, *FFT*).
pub(crate) const REFERENCE_TOLERANCE: f64 = 5e-6;
/// Half precision (rgba16float): the 11-bit mantissa (ε/2 = 2.4e-4) dominates. Measured: 4.4e-4.
const HALF_TOLERANCE: f64 = 1e-3;

#[test]
fn fields_match_the_cpu_reference_at_n_64_and_256() {
    for fft_size in [64, 256] {
        let settings = OceanSettings {
            fft_size,
            ..test_settings()
        };
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
        assert_eq!(
            *app.app.world().resource::<OceanTexturePrecision>(),
            OceanTexturePrecision::Full,
            "the test adapter cannot filter f32 textures: install a current Mesa (lavapipe)"
        );
        app.step(3);
        let readback = read(&app);
        assert_eq!(readback.displacement.layers, 2);
        assert_eq!(readback.displacement.width, fft_size);
        for texture in [
            &readback.displacement,
            &readback.derivatives,
            &readback.foam,
        ] {
            assert!(texture.all_finite());
        }
        let worst = compare_with_reference(&readback, &settings, REFERENCE_TOLERANCE);
        eprintln!("N = {fft_size}: worst relative L2 error against the f64 reference: {worst:.2e}");
        // The fields are not trivially small: the sea has its expected height.
        let h = readback.displacement.channel(0, 1);
        let rms = (h.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>() / h.len() as f64).sqrt();
        assert!(rms > 0.1, "rms height {rms}");
    }
}

/// On a current (here across the wind and strong enough to run the short waves against it
/// backwards), the GPU's Doppler-shifted phases are the reference's: the same tolerance as
/// without one, on both FFT algorithms, and the fields differ from the sea without the current.
#[test]
fn fields_on_a_current_match_the_cpu_reference() {
    for fft_algorithm in [
        OceanFftAlgorithm::Stockham,
        OceanFftAlgorithm::Radix2Baseline,
    ] {
        let settings = OceanSettings {
            current_speed: 4.0,
            current_direction: 150.0,
            fft_algorithm,
            ..test_settings()
        };
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
        app.step(40);
        let readback = read(&app);
        assert!(readback.time > 0.5, "time {}", readback.time);
        let worst = compare_with_reference(&readback, &settings, REFERENCE_TOLERANCE);
        eprintln!("{fft_algorithm:?} on a 4 m/s current: worst relative L2 {worst:.2e}");
        let still = reference_fields(&test_settings(), readback.time);
        let h = readback.displacement.channel(0, 1);
        let moved = relative_l2(&h, still[0].get(bevy_ocean::reference::Field::Height));
        assert!(moved > 0.1, "the current moved nothing: {moved:.2e}");
    }
}

#[test]
fn radix2_baseline_matches_the_reference_and_switches_live() {
    let settings = OceanSettings {
        fft_algorithm: OceanFftAlgorithm::Radix2Baseline,
        ..test_settings()
    };
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    app.step(2);
    let worst = compare_with_reference(&read(&app), &settings, REFERENCE_TOLERANCE);
    eprintln!("radix-2 baseline: worst relative L2 error {worst:.2e}");
    for algorithm in [
        OceanFftAlgorithm::Stockham,
        OceanFftAlgorithm::Radix2Baseline,
    ] {
        let switched = OceanSettings {
            fft_algorithm: algorithm,
            fft_size: 128,
            ..settings.clone()
        };
        app.app.insert_resource(switched.clone());
        wait_for_simulation(&mut app);
        app.step(1);
        compare_with_reference(&read(&app), &switched, REFERENCE_TOLERANCE);
    }
}

#[test]
fn zero_choppiness_skips_the_displacement_transforms() {
    let settings = OceanSettings {
        choppiness: 0.0,
        ..test_settings()
    };
    for algorithm in [
        OceanFftAlgorithm::Stockham,
        OceanFftAlgorithm::Radix2Baseline,
    ] {
        let settings = OceanSettings {
            fft_algorithm: algorithm,
            ..settings.clone()
        };
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
        app.step(1);
        let frame = app.render_world().resource::<OceanFrameStats>().fields;
        assert_eq!(frame, 2, "{algorithm:?}: {frame} packed fields transformed");
        let readback = read(&app);
        // No displacement, J = 1 exactly, the height still the reference's.
        for c in 0..2 {
            assert!(
                readback
                    .displacement
                    .channel(c, 0)
                    .iter()
                    .all(|&v| v == 0.0)
            );
            assert!(
                readback
                    .displacement
                    .channel(c, 2)
                    .iter()
                    .all(|&v| v == 0.0)
            );
        }
        // The summed surface does not fold either: J = 1 on the whole foam grid.
        assert!(readback.foam.channel(0, 1).iter().all(|&j| j == 1.0));
        let reference = reference_fields(&settings, readback.time);
        let h = readback.displacement.channel(0, 1);
        let error = relative_l2(&h, reference[0].get(Field::Height));
        assert!(
            error < REFERENCE_TOLERANCE,
            "{algorithm:?}: h error {error:.2e}"
        );
    }
}

#[test]
fn half_precision_fields_match_within_f16_rounding() {
    let settings = test_settings();
    let mut app = ocean_app_with(
        settings.clone(),
        Duration::from_secs_f64(1.0 / 60.0),
        Some(OceanTexturePrecision::Half),
    );
    app.step(2);
    let readback = read(&app);
    assert_eq!(
        readback.displacement.format,
        OceanTexturePrecision::Half.format()
    );
    let worst = compare_with_reference(&readback, &settings, HALF_TOLERANCE);
    eprintln!("half precision: worst relative L2 error {worst:.2e}");
}

#[test]
fn a_settings_change_shows_on_the_next_frame() {
    let settings = test_settings();
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    for change in [
        OceanSettings {
            wind_speed: 5.0,
            ..settings.clone()
        },
        OceanSettings {
            choppiness: 0.4,
            seed: 3,
            ..settings.clone()
        },
        OceanSettings {
            depth: OceanDepth::Deep,
            cascade_layout: bevy_ocean::settings::OceanCascadeLayout::Explicit,
            cascades: vec![
                OceanCascade { tile_length: 300.0 },
                OceanCascade { tile_length: 40.0 },
            ],
            ..settings.clone()
        },
    ] {
        app.app.insert_resource(change.clone());
        app.step(1);
        compare_with_reference(&read(&app), &change, REFERENCE_TOLERANCE);
    }
}

#[test]
fn exact_time_after_thirty_days_and_one_loop_period() {
    let settings = test_settings();
    let period = f64::from(settings.loop_period);
    let thirty_days = 30.0 * 86_400.0;
    let mut readbacks = Vec::new();
    for start in [thirty_days, thirty_days + period] {
        let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(0.02));
        app.step(1);
        app.app.world_mut().resource_mut::<OceanClock>().seconds = start;
        app.step(2);
        let readback = read(&app);
        compare_with_reference(&readback, &settings, REFERENCE_TOLERANCE);
        readbacks.push(readback);
    }
    // Same phase ticks at t and t + T: identical to the last bit.
    assert_eq!(
        readbacks[0].displacement.texels, readbacks[1].displacement.texels,
        "the ocean at t and t + T differ"
    );
    assert_eq!(
        readbacks[0].derivatives.texels,
        readbacks[1].derivatives.texels
    );
}

/// Every level of every chain is the box filter of the level below, at 64² (one workgroup per
/// layer writes the whole chain) and at 256² (16 workgroups per layer, the last of which
/// writes levels 7 and 8 from the others' top texels), and with two levels per dispatch (a
/// device with WebGPU's default four storage textures per stage: dependent dispatches); and a
/// step records the dispatches the step's shape says (one for the chains of both textures on
/// a device that binds every level).
#[test]
fn mips_are_box_filtered_levels() {
    use bevy_ocean::{device::OceanDeviceLimits, sim::OceanStepShape};
    for (n, levels_per_dispatch) in [(64, None), (256, None), (256, Some(2))] {
        let settings = OceanSettings {
            fft_size: n,
            ..test_settings()
        };
        let mut app = GpuApp::with_options(GpuAppOptions::default(), |app| {
            app.insert_resource(settings).add_plugins(OceanPlugin);
        });
        // Before the first frame: the pipelines and bind groups follow the render world's
        // limits from their creation on.
        if let Some(levels) = levels_per_dispatch {
            app.render_world_mut()
                .resource_mut::<OceanDeviceLimits>()
                .mip_levels_per_dispatch = levels;
        }
        wait_for_simulation(&mut app);
        app.step(3);
        let images = app.app.world().resource::<OceanImages>().clone();
        for handle in [&images.displacement, &images.derivatives, &images.foam] {
            let mut previous = app.read_texture_mip(handle, 0);
            let levels = previous.width.ilog2();
            for mip in 1..=levels {
                let level = app.read_texture_mip(handle, mip);
                assert_eq!(level.width, previous.width / 2);
                for layer in 0..level.layers {
                    for y in 0..level.height {
                        for x in 0..level.width {
                            for c in 0..4 {
                                let mean = 0.25
                                    * (previous.get(2 * x, 2 * y, layer, c)
                                        + previous.get(2 * x + 1, 2 * y, layer, c)
                                        + previous.get(2 * x, 2 * y + 1, layer, c)
                                        + previous.get(2 * x + 1, 2 * y + 1, layer, c));
                                let got = level.get(x, y, layer, c);
                                // One f16 rounding of the mean, and the f16 roundings of the
                                // level below it (each level is filtered from the unrounded
                                // one below).
                                assert!(
                                    (got - mean).abs() <= 1e-3 * mean.abs().max(1e-2),
                                    "N = {n}, mip {mip} ({x}, {y}, {layer}) channel {c}: \
                                     {got} vs {mean}"
                                );
                            }
                        }
                    }
                }
                previous = level;
            }
        }
        let sea = app.app.world().resource::<OceanSea>().clone();
        let limits = *app.render_world().resource::<OceanDeviceLimits>();
        let shape = OceanStepShape::of(&sea, limits.mip_levels_per_dispatch);
        let stats = *app.render_world().resource::<OceanFrameStats>();
        assert_eq!(stats.dispatches, shape.dispatch_count(true), "N = {n}");
        println!(
            "N = {n}: {} dispatches per step, {} mip levels per dispatch",
            stats.dispatches, limits.mip_levels_per_dispatch
        );
    }
}

#[test]
fn initial_spectrum_runs_only_when_its_settings_change() {
    let settings = test_settings();
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    let ran = |app: &GpuApp| {
        app.render_world()
            .resource::<OceanFrameStats>()
            .initial_spectrum
    };
    // It ran on the frame the simulation became ready, and not since.
    assert!(ran(&app));
    let mut runs = 0;
    for _ in 0..6 {
        app.step(1);
        runs += u32::from(ran(&app));
    }
    assert_eq!(
        runs, 0,
        "the initial spectrum ran {runs} times in 6 frames without a change"
    );

    // Choppiness and foam are applied after the FFT: no rebuild.
    let mut changed = settings.clone();
    changed.choppiness = 0.5;
    changed.foam.decay = 3.0;
    app.app.insert_resource(changed.clone());
    app.step(1);
    assert!(!ran(&app), "a choppiness change rebuilt the spectrum");

    // Wind does change the spectrum: one rebuild, then none.
    changed.wind_speed = 6.0;
    app.app.insert_resource(changed.clone());
    app.step(1);
    assert!(ran(&app), "a wind change did not rebuild the spectrum");
    app.step(2);
    assert!(!ran(&app));
    let readback = read(&app);
    compare_with_reference(&readback, &changed, REFERENCE_TOLERANCE);

    // A new FFT size replaces the textures; the sea is still the reference's.
    changed.fft_size = 128;
    app.app.insert_resource(changed.clone());
    wait_for_simulation(&mut app);
    app.step(1);
    let readback = read(&app);
    assert_eq!(readback.displacement.width, 128);
    compare_with_reference(&readback, &changed, REFERENCE_TOLERANCE);
}

/// Relative L2 of h, λD_x, ∂h/∂x and λ∂D_x/∂x of cascade `c` against `reference`, or of
/// their magnitude where `computed` is false (they must then be zero).
fn cascade_errors(
    readback: &Readback,
    c: u32,
    reference: &ReferenceFields,
    lambda: f64,
    fields: u32,
) -> f64 {
    let checks = [
        (&readback.displacement, 1, Field::Height, 1.0, 1),
        (&readback.derivatives, 0, Field::SlopeX, 1.0, 2),
        (&readback.displacement, 0, Field::DisplacementX, lambda, 3),
        (&readback.derivatives, 2, Field::DxDx, lambda, 4),
    ];
    let mut worst: f64 = 0.0;
    for (texture, channel, field, scale, needs) in checks {
        let gpu = texture.channel(c, channel);
        if fields >= needs {
            let expected: Vec<f64> = reference.get(field).iter().map(|v| v * scale).collect();
            worst = worst.max(relative_l2(&gpu, &expected));
        } else {
            assert!(
                gpu.iter().all(|&v| v == 0.0),
                "cascade {c}: {field:?} not computed but not zero"
            );
        }
    }
    worst
}

#[test]
fn field_sets_compute_only_their_fields_and_foam_off_clears_once() {
    let stats = |app: &GpuApp| *app.render_world().resource::<OceanFrameStats>();
    let mut settings = OceanSettings {
        foam: OceanFoamSettings {
            enabled: false,
            ..default()
        },
        ..test_settings()
    };
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    for (fields, transforms) in [
        (OceanFields::Height, 1),
        (OceanFields::Slopes, 2),
        (OceanFields::Displacement, 3),
        (OceanFields::All, 4),
    ] {
        settings.fields = fields;
        app.app.insert_resource(settings.clone());
        app.step(1);
        let seen = stats(&app);
        assert_eq!(
            (seen.fields, seen.textures),
            (transforms, 2),
            "{fields:?}: {seen:?}"
        );
        let readback = read(&app);
        let reference = reference_fields(&settings, readback.time);
        for (c, cascade) in reference.iter().enumerate() {
            let error = cascade_errors(&readback, c as u32, cascade, 1.2, transforms);
            assert!(
                error < REFERENCE_TOLERANCE,
                "{fields:?} cascade {c}: {error:.2e}"
            );
        }
    }

    // Foam needs the Jacobian: with foam on even `Height` computes everything, and writes the
    // foam texture; a threshold above 1 grows foam everywhere.
    settings.fields = OceanFields::Height;
    settings.foam.enabled = true;
    settings.foam.fixed_threshold = true;
    settings.foam.threshold = 2.0;
    app.app.insert_resource(settings.clone());
    app.step(10);
    let seen = stats(&app);
    assert_eq!((seen.fields, seen.textures), (4, 3), "{seen:?}");
    let foam = read(&app).foam.channel(0, 0);
    let covered = foam.iter().filter(|&&f| f > 0.0).count();
    assert!(
        covered * 10 > foam.len() * 9,
        "{covered} of {} texels",
        foam.len()
    );

    // Foam off: one step clears the foam texture (and every cascade's state), then neither is
    // touched.
    settings.foam.enabled = false;
    app.app.insert_resource(settings.clone());
    app.step(1);
    assert_eq!((stats(&app).fields, stats(&app).textures), (1, 3));
    let cleared = read(&app);
    assert!(cleared.foam.channel(0, 0).iter().all(|&f| f == 0.0));
    app.step(1);
    assert_eq!((stats(&app).fields, stats(&app).textures), (1, 2));
    // Back on without growth: no old foam comes back (the state was cleared too).
    settings.foam.growth = 0.0;
    settings.foam.enabled = true;
    app.app.insert_resource(settings.clone());
    app.step(1);
    assert!(read(&app).foam.channel(0, 0).iter().all(|&f| f == 0.0));
}

#[test]
fn round_robin_updates_the_most_stale_cascade_at_the_exact_time() {
    let settings = OceanSettings {
        cascade_layout: bevy_ocean::settings::OceanCascadeLayout::Explicit,
        cascades: [120.0, 21.0, 4.0]
            .map(|tile_length| OceanCascade { tile_length })
            .to_vec(),
        cascades_per_frame: 1,
        ..test_settings()
    };
    let mut app = ocean_app(settings.clone(), Duration::from_secs_f64(1.0 / 60.0));
    let cascades = ReferenceCascade::all(&OceanSea::new(&settings));
    let mut order = Vec::new();
    for _ in 0..6 {
        app.step(1);
        let seen = *app.render_world().resource::<OceanFrameStats>();
        assert_eq!(seen.cascades, 1, "{seen:?}");
        let times = app
            .render_world()
            .resource::<OceanSimulationStatus>()
            .cascade_times;
        let now = app.app.world().resource::<OceanClock>().seconds;
        let updated: Vec<usize> = (0..3).filter(|&c| times[c] == Some(now)).collect();
        assert_eq!(updated.len(), 1, "{times:?} at {now}");
        order.push(updated[0]);
        // Every cascade shows the exact sea of its own last update.
        let readback = read(&app);
        for (c, cascade) in cascades.iter().enumerate() {
            let time = times[c].expect("updated once at least");
            let error = cascade_errors(&readback, c as u32, &cascade.fields(time), 1.2, 4);
            assert!(
                error < REFERENCE_TOLERANCE,
                "cascade {c} at {time}: {error:.2e}"
            );
        }
    }
    // In turn: each cascade waits two frames.
    assert_eq!(order[..3], order[3..], "{order:?}");
    let mut first = order[..3].to_vec();
    first.sort_unstable();
    assert_eq!(first, [0, 1, 2]);
}
