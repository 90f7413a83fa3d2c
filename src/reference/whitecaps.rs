//! The whitecaps of the foam pass's mirror ([`super::ReferenceFoam`]) against the measured
//! ocean: Monahan & O'Muircheartaigh's (1980) fraction along the wind curve, over seeds and
//! fetches, and the stormy presets (docs/physics.md, *Foam* and *Laws the tests check*).

use super::ReferenceFoam;

/// The whitecap fraction of a sea's settled foam (the GPU's foam pass, on the CPU in f64),
/// averaged over 10 s, and Monahan & O'Muircheartaigh's for its wind. Prints the mean
/// coverage beside it (what the eye sees as white; not a law's quantity).
fn settled_whitecaps(settings: &crate::settings::OceanSettings) -> (f64, f64) {
    let sea = crate::sea::OceanSea::new(settings);
    let mut foam = ReferenceFoam::new(&sea);
    // 10 steps a second: the foam settles (1.5/ζ = 15 s) and is averaged over 10 s.
    let (dt, settle, average) = (0.1, 300, 100);
    let (mut sum, mut coverage) = (0.0, 0.0);
    for step in 0..settle + average {
        foam.step(f64::from(step) * dt, dt);
        if step >= settle {
            sum += crate::foam::whitecap_fraction(&foam.coverage);
            coverage += foam.coverage.iter().sum::<f64>() / foam.coverage.len() as f64;
        }
    }
    eprintln!(
        "U {} m/s: mean foam coverage {:.2} %",
        settings.wind_speed,
        100.0 * coverage / f64::from(average)
    );
    (sum / f64::from(average), sea.monahan_whitecap_fraction())
}

/// [`settled_whitecaps`] of every sea, on as many threads as the machine has.
fn settled_whitecaps_of(seas: &[crate::settings::OceanSettings]) -> Vec<(f64, f64)> {
    let _load = crate::cpu_heavy_test();
    let threads = std::thread::available_parallelism().map_or(2, std::num::NonZero::get);
    let mut results = vec![(0.0, 0.0); seas.len()];
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t..seas.len())
                        .step_by(threads)
                        .map(|i| (i, settled_whitecaps(&seas[i])))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for handle in handles {
            for (i, result) in handle.join().expect("a run") {
                results[i] = result;
            }
        }
    });
    results
}

/// Callaghan, de Leeuw, Cohen & O'Dowd's (2008) whitecap fraction (reported beside Monahan's, not
/// tested): in per cent, 3.18·10⁻³ (U − 3.70)³ for 3.70 < U ≤ 11.25 m/s and
/// 4.82·10⁻⁴ (U + 1.98)³ above (fitted up to 23.09 m/s); here as a fraction.
fn callaghan_whitecap_fraction(wind: f64) -> f64 {
    if wind <= 3.7 {
        0.0
    } else if wind <= 11.25 {
        3.18e-3 * (wind - 3.7).powi(3) / 100.0
    } else {
        4.82e-4 * (wind + 1.98).powi(3) / 100.0
    }
}

/// Monahan & O'Muircheartaigh's (1980) whitecap fraction, W = 3.84·10⁻⁶ U^3.41, against
/// the foam of fully developed seas (fetch 10⁷ m) on the default settings at nine winds,
/// three seeds each (the CPU mirror of the GPU's foam pass, 30 s of settling and 10 s of
/// averaging at 10 steps a second):
///
/// - from 7 m/s up, the mean over the seeds within ×[0.67, 1.5] of the law (5 m/s
///   reported), and the slope d ln W / d ln U₁₀ fitted over 7–26 m/s within 3.41 ± 0.5;
/// - one sea's fraction stable: the seeds within 20 % of their mean from 10 m/s up, and
///   the fetch of 10⁶ m (99 % developed) within 20 % of 10⁷ m at 10, 15, 20 and 26 m/s;
/// - no whitecaps at 3 m/s, below the onset of breaking.
#[test]
fn whitecaps_follow_monahan_along_the_wind_curve() {
    let winds = [5.0, 7.0, 10.0, 13.0, 15.0, 18.0, 20.0, 23.0, 26.0];
    let sea = |wind: f32, fetch: f32, seed: u32| crate::settings::OceanSettings {
        wind_speed: wind,
        fetch,
        seed,
        ..crate::settings::OceanSettings::default()
    };
    let mut seas: Vec<_> = winds
        .iter()
        .flat_map(|&w| (1..=3).map(move |seed| sea(w, 1e7, seed)))
        .collect();
    let shorter = [10.0, 15.0, 20.0, 26.0];
    seas.extend(shorter.iter().map(|&w| sea(w, 1e6, 1)));
    seas.push(sea(3.0, 1e7, 1));
    let results = settled_whitecaps_of(&seas);
    let (mut log_u, mut log_w) = (Vec::new(), Vec::new());
    let mut failures = Vec::new();
    eprintln!("U m/s | seeds 1–3 % | mean % | Monahan % | ×Monahan | Callaghan %");
    for (i, &wind) in winds.iter().enumerate() {
        let runs: Vec<f64> = results[3 * i..3 * i + 3].iter().map(|r| r.0).collect();
        let mean = runs.iter().sum::<f64>() / 3.0;
        let law = results[3 * i].1;
        eprintln!(
            "{wind} | {:.3} {:.3} {:.3} | {:.3} | {:.3} | {:.2} | {:.3}",
            100.0 * runs[0],
            100.0 * runs[1],
            100.0 * runs[2],
            100.0 * mean,
            100.0 * law,
            mean / law,
            100.0 * callaghan_whitecap_fraction(f64::from(wind))
        );
        if wind >= 7.0 {
            log_u.push(f64::from(wind).ln());
            log_w.push(mean.ln());
            if !(0.67..=1.5).contains(&(mean / law)) {
                failures.push(format!("{wind} m/s: ×{:.2} of Monahan", mean / law));
            }
        }
        let spread = runs
            .iter()
            .map(|r| (r / mean - 1.0).abs())
            .fold(0.0, f64::max);
        if wind >= 10.0 && spread >= 0.2 {
            failures.push(format!(
                "{wind} m/s: seeds {:.0} % from their mean",
                100.0 * spread
            ));
        }
    }
    for (j, &wind) in shorter.iter().enumerate() {
        let developed = results[3 * winds.iter().position(|&w| w == wind).expect("a wind")].0;
        let short = results[3 * winds.len() + j].0;
        eprintln!(
            "{wind} m/s, fetch 10⁶ m: {:.3} % (10⁷ m: {:.3} %)",
            100.0 * short,
            100.0 * developed
        );
        if (short / developed - 1.0).abs() >= 0.2 {
            failures.push(format!(
                "{wind} m/s: fetch 10⁶ m ×{:.2} of 10⁷ m",
                short / developed
            ));
        }
    }
    let n = log_u.len() as f64;
    let (mu, mw) = (log_u.iter().sum::<f64>() / n, log_w.iter().sum::<f64>() / n);
    let slope = log_u
        .iter()
        .zip(&log_w)
        .map(|(u, w)| (u - mu) * (w - mw))
        .sum::<f64>()
        / log_u.iter().map(|u| (u - mu) * (u - mu)).sum::<f64>();
    eprintln!("slope d ln W / d ln U over 7–26 m/s: {slope:.2} (Monahan 3.41)");
    if (slope - 3.41).abs() > 0.5 {
        failures.push(format!("slope {slope:.2}"));
    }
    let calm = results[results.len() - 1].0;
    if calm != 0.0 {
        failures.push(format!("3 m/s: {:.4} % whitecaps", 100.0 * calm));
    }
    assert!(failures.is_empty(), "{failures:?}");
}

/// The stormy presets' foam (their own cascades and choppiness) against Monahan, within
/// ×[0.67, 1.5] as on the default settings, and against their comments ("whitecaps on
/// about 9 % of the sea", "about 23 %"), within 20 %. Foam follows the physical surface:
/// the presets' choppiness (1.2, 1.3) does not multiply it.
#[test]
fn the_stormy_presets_whitecaps_follow_monahan() {
    let seas: Vec<_> = ["gale", "storm"]
        .map(|name| crate::settings::OceanSettings::preset(name).expect("a built-in preset"))
        .to_vec();
    let results = settled_whitecaps_of(&seas);
    for ((name, (ours, law)), comment) in ["gale", "storm"].iter().zip(results).zip([0.09, 0.23]) {
        eprintln!(
            "{name}: whitecaps {:.2} %, Monahan {:.2} % (×{:.2})",
            100.0 * ours,
            100.0 * law,
            ours / law
        );
        assert!(
            (0.67..=1.5).contains(&(ours / law)),
            "{name}: {:.2} % against Monahan's {:.2} %",
            100.0 * ours,
            100.0 * law
        );
        assert!(
            (ours / comment - 1.0).abs() < 0.2,
            "{name}: {:.2} %, not about {:.0} % as its comment says",
            100.0 * ours,
            100.0 * comment
        );
    }
}

/// The breaking criterion's σ_J, derived from the spectrum through the foam pass's sampling
/// response (`OceanSea::breaking`), against the spatial deviation of J₁ on the mirror's foam
/// grid of one realisation (seed 1, t = 0) at 5, 10 and 26 m/s: within 3 % (measured 1.7 %
/// at most).
#[test]
fn the_derived_jacobian_deviation_is_the_mirrors() {
    for wind in [5.0, 10.0, 26.0] {
        let sea = crate::sea::OceanSea::new(&crate::settings::OceanSettings {
            wind_speed: wind,
            fetch: 1e7,
            ..crate::settings::OceanSettings::default()
        });
        let mut foam = ReferenceFoam::new(&sea);
        let sums = crate::foam::summed_derivatives(
            &foam.derivatives(0.0),
            sea.first_tile(),
            sea.foam_size,
        );
        let lambda = f64::from(sea.settings.choppiness);
        let j: Vec<f64> = sums
            .iter()
            .map(|&s| crate::foam::breaking_jacobian(s, lambda))
            .collect();
        let mean = j.iter().sum::<f64>() / j.len() as f64;
        let spatial = (j.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / j.len() as f64).sqrt();
        let derived = sea.breaking.jacobian_deviation;
        assert!(
            (derived / spatial - 1.0).abs() < 0.03,
            "{wind} m/s: derived σ_J {derived:.4}, the mirror's {spatial:.4}"
        );
    }
}

/// The foam a settling leaves: the default sea's foam stepped through `times` and then to
/// `end`, its mean coverage and whitecap fraction.
fn settled_through(sea: &crate::sea::OceanSea, times: &[f64], end: f64) -> (f64, f64) {
    let mut foam = ReferenceFoam::new(sea);
    let mut previous = times[0] - (times[1] - times[0]);
    for &t in times.iter().chain([&end]) {
        foam.step(t, t - previous);
        previous = t;
    }
    (
        foam.coverage.iter().sum::<f64>() / foam.coverage.len() as f64,
        crate::foam::whitecap_fraction(&foam.coverage),
    )
}

/// The default sea's foam settled for five decay times through the step times `times_of(end)`
/// before `end`: mean coverage and whitecap fraction, averaged over three end times; and the
/// same for steps of 0.1 s, the reference.
fn settled_against_fine(times_of: &dyn Fn(f64, f64, f64) -> Vec<f64>) -> ((f64, f64), (f64, f64)) {
    let sea = crate::sea::OceanSea::default();
    let zeta = f64::from(sea.settings.foam.decay);
    let settle = 5.0 / zeta;
    let ends = [40.0, 55.0, 70.0];
    let mean = |times: &dyn Fn(f64) -> Vec<f64>| {
        let (mut coverage, mut whitecaps) = (0.0, 0.0);
        for end in ends {
            let (c, w) = settled_through(&sea, &times(end), end);
            coverage += c / ends.len() as f64;
            whitecaps += w / ends.len() as f64;
        }
        (coverage, whitecaps)
    };
    (
        mean(&|end| uniform_steps(end, settle, 0.1)),
        mean(&|end| times_of(end, settle, zeta)),
    )
}

/// Steps of `step` seconds for `settle` seconds before `end`.
fn uniform_steps(end: f64, settle: f64, step: f64) -> Vec<f64> {
    let count = (settle / step).round() as u32;
    (0..count)
        .map(|j| end - settle + f64::from(j) * step)
        .collect()
}

/// A settling of coarse steps, then fine ones for the last decay time
/// ([`crate::foam::settling_times`]), leaves the foam that steps of 0.1 s leave: the mean
/// coverage and the whitecap fraction of the default sea, averaged over three end times, within
/// 5 %.
#[test]
fn a_coarse_settling_leaves_the_foam_of_a_fine_one() {
    let _load = crate::cpu_heavy_test();
    let (fine, settled) = settled_against_fine(&|end, settle, zeta| {
        crate::foam::settling_times(end, 0.1, settle, zeta)
    });
    eprintln!(
        "steps of 0.1 s: coverage {:.5}, whitecaps {:.5}; the settling's steps: ×{:.3}, ×{:.3}",
        fine.0,
        fine.1,
        settled.0 / fine.0,
        settled.1 / fine.1
    );
    assert!(fine.1 > 1e-3, "no whitecaps to compare");
    for (got, want, what) in [
        (settled.0, fine.0, "coverage"),
        (settled.1, fine.1, "whitecaps"),
    ] {
        assert!(
            (got / want - 1.0).abs() < 0.05,
            "{what}: {got} against {want}"
        );
    }
}

/// What one step length all the way does to the settled foam (the figures of
/// [`crate::foam::FINE_FOAM_STEP`]'s docs): `cargo test --lib -- --ignored settling_step`.
#[test]
#[ignore = "prints the foam of uniform step lengths; about two minutes"]
fn settling_step_lengths_and_the_foam_they_leave() {
    for step in [0.5, 1.0, 2.5] {
        let (fine, uniform) =
            settled_against_fine(&|end, settle, _| uniform_steps(end, settle, step));
        eprintln!(
            "steps of {step} s: coverage ×{:.3}, whitecaps ×{:.3}",
            uniform.0 / fine.0,
            uniform.1 / fine.1
        );
    }
}
