//! Quality levels, and an automatic controller that keeps the ocean's GPU time under a budget.
//!
//! Takes an [`OceanQuality`] level (or an [`OceanQualityController`] with a budget in
//! milliseconds and the GPU time of the ocean's passes from Bevy's render diagnostics) and
//! produces the FFT size, the cascade count and the cascade update rate
//! (`cascades_per_frame`) of [`OceanSettings`]: the level owns those three fields, every other
//! setting stays the user's.
//!
//! The controller lowers the level when the smoothed GPU time stays above the budget for
//! [`OceanQualityController::patience`] seconds, and raises it only when the time predicted for
//! the next level (the measured time scaled by the ratio of N² log₂N × cascades) stays below
//! [`OceanQualityController::headroom`] × budget; a level it had to leave for being over budget
//! is never tried again until the budget changes, so it cannot oscillate between two levels.
//! Every decision is logged.

use bevy::{diagnostic::DiagnosticsStore, prelude::*, reflect::GetPath};

use crate::{
    OceanSystems,
    device::OceanDeviceLimits,
    settings::{Checker, OceanCascade, OceanRange, OceanSettings, OceanWarning, ranges},
    sim::{OceanDemand, OceanPass, STEP_SPAN_PATH},
};

/// Quality levels of the simulation: the FFT size, the most cascades and how many of them are
/// updated per frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Reflect)]
pub enum OceanQuality {
    /// 64² texels, 2 cascades updated in turn (one per frame): low-end and integrated GPUs.
    Low,
    /// 128², 3 cascades.
    Medium,
    /// 256², 3 cascades (the default settings).
    #[default]
    High,
    /// 512², 4 cascades.
    Ultra,
}

impl OceanQuality {
    /// Every level, lowest first.
    pub const ALL: [Self; 4] = [Self::Low, Self::Medium, Self::High, Self::Ultra];

    /// FFT size N of the level.
    pub fn fft_size(self) -> u32 {
        match self {
            Self::Low => 64,
            Self::Medium => 128,
            Self::High => 256,
            Self::Ultra => 512,
        }
    }

    /// Most cascades of the level.
    pub fn max_cascades(self) -> usize {
        match self {
            Self::Low => 2,
            Self::Medium | Self::High => 3,
            Self::Ultra => 4,
        }
    }

    /// Cascades updated per frame (`OceanSettings::cascades_per_frame`; 0: all).
    pub fn cascades_per_frame(self) -> u32 {
        match self {
            Self::Low => 1,
            Self::Medium | Self::High | Self::Ultra => 0,
        }
    }

    /// The relative GPU cost of the level with `cascades` cascades: N² log₂N per cascade
    /// updated per frame (the FFT's work; the per-texel passes scale with N² and are in the
    /// same proportion).
    pub fn relative_cost(self, cascades: usize) -> f64 {
        let n = f64::from(self.fft_size());
        let kept = cascades.min(self.max_cascades()).max(1);
        let updated = match self.cascades_per_frame() {
            0 => kept,
            k => kept.min(k as usize),
        };
        n * n * n.log2() * updated as f64
    }

    /// The level below, if any.
    pub fn lower(self) -> Option<Self> {
        Self::ALL.get((self as usize).checked_sub(1)?).copied()
    }

    /// The level above, if any.
    pub fn higher(self) -> Option<Self> {
        Self::ALL.get(self as usize + 1).copied()
    }

    /// Writes the level into `settings`: the FFT size, the update rate, and at most [`Self::max_cascades`]
    /// cascades (the shortest tiles are dropped first: they hold the finest detail). `full` is
    /// the user's own cascade list, restored as far as the level allows.
    /// `max_fft_size` is the device's limit (`OceanDeviceLimits`), which the level never
    /// exceeds. An empty `full` keeps the settings' cascades.
    pub fn apply(self, settings: &mut OceanSettings, full: &[OceanCascade], max_fft_size: u32) {
        settings.fft_size = self
            .fft_size()
            .min(max_fft_size.max(crate::fft::MIN_FFT_SIZE));
        settings.cascades_per_frame = self.cascades_per_frame();
        if full.is_empty() {
            return;
        }
        let keep = full.len().min(self.max_cascades());
        settings.cascades = full[..keep].to_vec();
    }
}

/// Picks the quality level. Insert it to use quality levels (with `enabled: false` the level is
/// fixed at `level`); [`crate::OceanPlugin`] applies it.
#[derive(Resource, Clone, Debug, Reflect)]
#[reflect(Resource)]
pub struct OceanQualityController {
    /// Adjust the level automatically to the budget. Default true.
    pub enabled: bool,
    /// The level in use (the starting level when `enabled`). Default [`OceanQuality::High`].
    pub level: OceanQuality,
    /// GPU time the ocean's simulation may take per frame, ms, in [0.01, 100]. Default 0.5.
    pub budget_ms: f32,
    /// Seconds over budget before a step down, in [0.1, 60]. Default 1.
    pub patience: f32,
    /// A step up needs the next level's predicted time below this share of the budget, in
    /// [0.1, 0.95]. Default 0.6.
    pub headroom: f32,
    /// Seconds after a change before the next decision (new pipelines, warm-up), in [0, 60].
    /// Default 2.
    pub settle: f32,
    /// The last decision, for GUIs and logs.
    pub last_decision: Option<String>,
    ceiling: Option<OceanQuality>,
    over_since: Option<f64>,
    under_since: Option<f64>,
    changed_at: f64,
    budget_of_ceiling: f32,
}

impl Default for OceanQualityController {
    fn default() -> Self {
        Self {
            enabled: true,
            level: OceanQuality::High,
            budget_ms: ranges::BUDGET_MS.default,
            patience: ranges::PATIENCE.default,
            headroom: ranges::HEADROOM.default,
            settle: ranges::SETTLE.default,
            last_decision: None,
            ceiling: None,
            over_since: None,
            under_since: None,
            changed_at: f64::NEG_INFINITY,
            budget_of_ceiling: f32::NAN,
        }
    }
}

impl OceanQualityController {
    /// A controller fixed at `level` (no automatic changes).
    pub fn fixed(level: OceanQuality) -> Self {
        Self {
            enabled: false,
            level,
            ..default()
        }
    }

    /// An automatic controller starting at `level` within `budget_ms` of GPU time per frame.
    pub fn automatic(level: OceanQuality, budget_ms: f32) -> Self {
        Self {
            enabled: true,
            level,
            budget_ms,
            ..default()
        }
    }

    /// Every range of the controller ([`ranges::QUALITY`]): its tuning fields.
    pub const RANGES: &[OceanRange] = &ranges::QUALITY;

    /// Clamps the tuning fields into their ranges and returns one warning per field that
    /// changed (NaN gives the default). [`Self::decide`] validates first and logs them.
    pub fn validate(&mut self) -> Vec<OceanWarning> {
        let mut c = Checker::new("OceanQualityController");
        // Every range names an `f32` field (tested).
        for range in Self::RANGES {
            if let Ok(value) = self.path_mut::<f32>(range.field) {
                c.clamp(range, value);
            }
        }
        c.finish()
    }

    /// One decision from the smoothed GPU time `gpu_ms` of the level in use (None: not
    /// measured) at time `now` (s), with `cascades` cascades configured; returns the new level
    /// when it changes.
    pub fn decide(
        &mut self,
        gpu_ms: Option<f64>,
        now: f64,
        cascades: usize,
    ) -> Option<OceanQuality> {
        for warning in self.validate() {
            warn!("bevy_ocean: {warning}");
        }
        if !self.enabled {
            return None;
        }
        if self.budget_ms != self.budget_of_ceiling {
            // A new budget: every level may be tried again.
            self.ceiling = None;
            self.budget_of_ceiling = self.budget_ms;
        }
        let gpu_ms = gpu_ms.filter(|t| t.is_finite() && *t >= 0.0)?;
        if now - self.changed_at < f64::from(self.settle) {
            return None;
        }
        let budget = f64::from(self.budget_ms);
        let level = self.level;
        if gpu_ms > budget {
            self.under_since = None;
            let since = *self.over_since.get_or_insert(now);
            if now - since >= f64::from(self.patience)
                && let Some(lower) = level.lower()
            {
                self.ceiling = Some(lower);
                return Some(self.change(
                    lower,
                    now,
                    format!(
                        "{gpu_ms:.3} ms > budget {budget:.3} ms at {level:?}: down to {lower:?}"
                    ),
                ));
            }
            return None;
        }
        self.over_since = None;
        let higher = level
            .higher()
            .filter(|h| self.ceiling.is_none_or(|c| *h <= c))?;
        let predicted = gpu_ms * higher.relative_cost(cascades) / level.relative_cost(cascades);
        if predicted >= f64::from(self.headroom) * budget {
            self.under_since = None;
            return None;
        }
        let since = *self.under_since.get_or_insert(now);
        if now - since < f64::from(self.patience) {
            return None;
        }
        Some(self.change(
            higher,
            now,
            format!(
                "{gpu_ms:.3} ms at {level:?}, {higher:?} predicted {predicted:.3} ms < {:.0} % of \
                 {budget:.3} ms: up to {higher:?}",
                self.headroom * 100.0
            ),
        ))
    }

    fn change(&mut self, to: OceanQuality, now: f64, why: String) -> OceanQuality {
        info!("bevy_ocean quality: {why}");
        self.level = to;
        self.changed_at = now;
        self.over_since = None;
        self.under_since = None;
        self.last_decision = Some(why);
        to
    }
}

/// Applies [`OceanQualityController`] to the settings. Added by [`crate::OceanPlugin`].
pub struct OceanQualityPlugin;

impl Plugin for OceanQualityPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<OceanQualityController>()
            .add_systems(PostUpdate, apply_ocean_quality.before(OceanSystems::Derive));
    }
}

/// The user's cascades before a quality level trimmed them, and the list last written.
#[derive(Default)]
struct UserCascades {
    user: Vec<OceanCascade>,
    applied: Option<Vec<OceanCascade>>,
}

/// The GPU time of every ocean pass in the newest batch of render diagnostics, ms (smoothed
/// `render/ocean/<pass>/elapsed_gpu`), sorted by name. Bevy stamps every render diagnostic of a
/// frame with the same instant and keeps a diagnostic after its pass stops, so passes missing
/// from the newest batch (the other FFT algorithm's, the initial spectrum's, a skipped
/// simulation's) are left out.
pub fn ocean_pass_times_ms(store: &DiagnosticsStore) -> Vec<(String, f64)> {
    let newest = newest_render_time(store);
    let mut passes: Vec<(String, f64)> = store
        .iter()
        .filter_map(|d| {
            let pass = ocean_pass_of(d.path().as_str())?;
            (Some(d.measurement()?.time) == newest).then_some(())?;
            Some((pass.to_string(), d.smoothed()?))
        })
        .collect();
    passes.sort_by(|a, b| a.0.cmp(&b.0));
    passes
}

/// The ocean simulation's GPU time per frame, ms: the sum of [`ocean_pass_times_ms`] without
/// the initial spectrum (it runs only on changes), or the whole step's span where passes are not
/// timed ([`crate::sim::OceanPassTiming::Step`]); None when nothing was measured. Allocates
/// nothing (the quality controller reads it every frame).
pub fn ocean_gpu_time_ms(store: &DiagnosticsStore) -> Option<f64> {
    let newest = newest_render_time(store);
    let mut per_frame: Option<f64> = None;
    for diagnostic in store.iter() {
        let Some(pass) = ocean_pass_of(diagnostic.path().as_str()) else {
            continue;
        };
        if pass == OceanPass::InitialSpectrum.name()
            || diagnostic.measurement().map(|m| m.time) != newest
        {
            continue;
        }
        if let Some(ms) = diagnostic.smoothed() {
            *per_frame.get_or_insert(0.0) += ms;
        }
    }
    if per_frame.is_some() {
        return per_frame;
    }
    // `OceanPassTiming::Step`: only the span around the whole step.
    store
        .iter()
        .find(|d| {
            d.path()
                .as_str()
                .strip_prefix(STEP_SPAN_PATH)
                .is_some_and(|rest| rest == "/elapsed_gpu")
        })
        .and_then(bevy::diagnostic::Diagnostic::smoothed)
}

/// The instant of the newest render diagnostic: Bevy stamps every render diagnostic of a frame
/// with the same one.
fn newest_render_time(store: &DiagnosticsStore) -> Option<bevy::platform::time::Instant> {
    store
        .iter()
        .filter(|d| d.path().as_str().starts_with("render/"))
        .filter_map(|d| d.measurement().map(|m| m.time))
        .max()
}

/// The ocean pass a diagnostic path `render/ocean/<pass>/elapsed_gpu` times, if it is one.
fn ocean_pass_of(path: &str) -> Option<&str> {
    path.strip_prefix(STEP_SPAN_PATH)?
        .strip_prefix('/')?
        .strip_suffix("/elapsed_gpu")
}

fn apply_ocean_quality(
    controller: Option<ResMut<OceanQualityController>>,
    mut settings: ResMut<OceanSettings>,
    diagnostics: Option<Res<DiagnosticsStore>>,
    demand: Option<Res<OceanDemand>>,
    limits: Option<Res<OceanDeviceLimits>>,
    time: Res<Time<Real>>,
    mut user: Local<UserCascades>,
) {
    let Some(mut controller) = controller else {
        return;
    };
    let first = user.applied.is_none();
    let limits_changed = limits.as_ref().is_some_and(Res::is_changed);
    // Cascades that differ from the ones last written are the user's: remember them all, so a
    // higher level restores those a lower one dropped. An edit of the kept ones (same count)
    // keeps the dropped ones behind them. Settings nobody wrote since the last frame hold the
    // cascades last written.
    if first {
        user.user = settings.cascades.clone();
    } else if settings.is_changed()
        && let Some(applied) = &user.applied
        && *applied != settings.cascades
    {
        user.user = if settings.cascades.len() == applied.len() && !applied.is_empty() {
            let mut merged = settings.cascades.clone();
            merged.extend_from_slice(user.user.get(applied.len()..).unwrap_or_default());
            merged
        } else {
            settings.cascades.clone()
        };
    }
    // Only fresh timings of a simulation that runs (an unseen ocean measures nothing), and only
    // for the automatic controller (a fixed level reads none).
    let simulating = demand.is_none_or(|d| d.simulate);
    let measured = diagnostics
        .as_deref()
        .filter(|_| controller.enabled && simulating)
        .and_then(ocean_gpu_time_ms);
    let cascades = user.user.len();
    // Deciding touches the controller's timers every frame: mark it changed only on a new level.
    let before = controller.level;
    controller
        .bypass_change_detection()
        .decide(measured, time.elapsed_secs_f64(), cascades);
    if controller.level != before {
        controller.set_changed();
    }
    // The settings hold the level's values unless the level, the controller, the settings or
    // the device changed since the last frame: then nothing is cloned or compared.
    if !first && !controller.is_changed() && !settings.is_changed() && !limits_changed {
        return;
    }
    let max_fft_size = limits.map_or(crate::fft::MAX_FFT_SIZE, |l| l.max_fft_size);
    let mut wanted = settings.clone();
    controller
        .level
        .apply(&mut wanted, &user.user, max_fft_size);
    user.applied = Some(wanted.cascades.clone());
    if wanted.fft_size != settings.fft_size || wanted.cascades != settings.cascades {
        *settings = wanted;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ranges::checks;

    /// A GPU whose ocean costs `per_unit` ms per unit of relative cost, with ±10 % noise.
    fn run(
        controller: &mut OceanQualityController,
        per_unit: f64,
        seconds: f64,
    ) -> Vec<OceanQuality> {
        let mut levels = Vec::new();
        let mut t = 0.0;
        let mut noise = 0.37f64;
        while t < seconds {
            noise = (noise * 3.9 * (1.0 - noise)).clamp(0.01, 0.99);
            let cost = controller.level.relative_cost(3) * per_unit * (0.9 + 0.2 * noise);
            controller.decide(Some(cost), t, 3);
            levels.push(controller.level);
            t += 1.0 / 60.0;
        }
        levels
    }

    /// A new `f32` field without a range, or a range that `validate` misses, fails here.
    #[test]
    fn every_f32_field_has_a_range_and_every_range_is_validated() {
        checks::assert_every_f32_is_ranged(
            "OceanQualityController",
            &OceanQualityController::default(),
            OceanQualityController::RANGES,
            &[],
            &[(
                "budget_of_ceiling",
                "internal: the budget the ceiling was found under",
            )],
        );
        checks::assert_every_range_is_validated(
            "OceanQualityController",
            OceanQualityController::RANGES,
            &[],
            OceanQualityController::validate,
        );
    }

    #[test]
    fn levels_scale_the_grid_and_keep_the_longest_tiles() {
        let full: Vec<OceanCascade> = [2000.0, 300.0, 50.0, 8.0]
            .map(|tile_length| OceanCascade { tile_length })
            .to_vec();
        let mut s = OceanSettings::default();
        OceanQuality::Low.apply(&mut s, &full, 1024);
        assert_eq!((s.fft_size, s.cascades.len()), (64, 2));
        assert_eq!(s.cascades[0].tile_length, 2000.0);
        OceanQuality::Ultra.apply(&mut s, &full, 1024);
        assert_eq!((s.fft_size, s.cascades.len()), (512, 4));
        assert!(s.validate().is_empty());
        // Never beyond the device, and an empty list is left alone (no panic).
        OceanQuality::Ultra.apply(&mut s, &[], 256);
        assert_eq!((s.fft_size, s.cascades.len()), (256, 4));
        let costs: Vec<f64> = OceanQuality::ALL
            .iter()
            .map(|q| q.relative_cost(4))
            .collect();
        assert!(costs.windows(2).all(|w| w[0] < w[1]), "{costs:?}");
        assert_eq!(OceanQuality::Low.lower(), None);
        assert_eq!(OceanQuality::Ultra.higher(), None);
    }

    #[test]
    fn the_controller_settles_under_the_budget_and_never_oscillates() {
        // High costs 1 ms (3 cascades), Medium about 0.21 ms, Ultra about 4.5 ms.
        let per_unit = 1.0 / OceanQuality::High.relative_cost(3);
        for budget in [0.1, 0.5, 2.0, 20.0] {
            let mut c = OceanQualityController {
                budget_ms: budget,
                ..default()
            };
            let levels = run(&mut c, per_unit, 60.0);
            let changes = levels.windows(2).filter(|w| w[0] != w[1]).count();
            let last = *levels.last().unwrap();
            let cost = last.relative_cost(3) * per_unit * 1.1;
            assert!(changes <= 3, "budget {budget}: {changes} changes");
            // The last ten seconds at one level.
            assert!(
                levels[levels.len() - 600..].iter().all(|l| *l == last),
                "budget {budget}"
            );
            // Under budget unless even Low is over it; the next level up would not fit.
            assert!(
                cost <= f64::from(budget) || last == OceanQuality::Low,
                "budget {budget}: {last:?}"
            );
            if let Some(higher) = last.higher() {
                assert!(
                    higher.relative_cost(3) * per_unit * 0.9 > 0.6 * f64::from(budget),
                    "budget {budget}: {last:?} could go up"
                );
            }
        }
    }

    #[test]
    fn the_plugin_applies_the_level_and_restores_dropped_cascades() {
        let mut app = App::new();
        let full: Vec<OceanCascade> = [2000.0, 300.0, 50.0, 8.0]
            .map(|tile_length| OceanCascade { tile_length })
            .to_vec();
        app.init_resource::<Time<Real>>()
            .insert_resource(OceanSettings {
                cascades: full.clone(),
                ..default()
            })
            .insert_resource(OceanQualityController::fixed(OceanQuality::Low))
            .add_plugins(OceanQualityPlugin);
        app.update();
        let s = app.world().resource::<OceanSettings>();
        assert_eq!((s.fft_size, s.cascades.len()), (64, 2));
        app.world_mut()
            .resource_mut::<OceanQualityController>()
            .level = OceanQuality::Ultra;
        app.update();
        let s = app.world().resource::<OceanSettings>();
        assert_eq!((s.fft_size, &s.cascades), (512, &full));
        // Unchanged level: the settings are not touched again.
        let tick = app.world().resource_ref::<OceanSettings>().last_changed();
        app.update();
        assert_eq!(
            app.world().resource_ref::<OceanSettings>().last_changed(),
            tick
        );
    }

    /// A controller inserted while the app runs (the panel's button) takes the user's cascades
    /// as they are, and frames without a change touch neither the settings nor the controller
    /// (change detection stays quiet, nothing is cloned or re-applied).
    #[test]
    fn a_controller_inserted_later_applies_its_level_then_stays_quiet() {
        let mut app = App::new();
        app.init_resource::<Time<Real>>()
            .init_resource::<OceanSettings>()
            .add_plugins(OceanQualityPlugin);
        app.update();
        app.update();
        let full = OceanSettings::default().cascades;
        app.insert_resource(OceanQualityController::fixed(OceanQuality::Low));
        app.update();
        let s = app.world().resource::<OceanSettings>();
        assert_eq!((s.fft_size, s.cascades.len()), (64, 2));
        app.world_mut()
            .resource_mut::<OceanQualityController>()
            .level = OceanQuality::High;
        app.update();
        let s = app.world().resource::<OceanSettings>();
        assert_eq!((s.fft_size, &s.cascades), (256, &full));
        let ticks = |app: &App| {
            (
                app.world().resource_ref::<OceanSettings>().last_changed(),
                app.world()
                    .resource_ref::<OceanQualityController>()
                    .last_changed(),
            )
        };
        let before = ticks(&app);
        for _ in 0..3 {
            app.update();
        }
        assert_eq!(ticks(&app), before);
    }

    #[test]
    fn only_passes_of_the_newest_render_batch_count() {
        use bevy::diagnostic::{Diagnostic, DiagnosticMeasurement, DiagnosticPath};
        use bevy::platform::time::Instant;
        let mut store = DiagnosticsStore::default();
        let (old, new) = (
            Instant::now(),
            Instant::now() + std::time::Duration::from_millis(16),
        );
        for (path, time, value) in [
            ("render/ocean/fft_rows/elapsed_gpu", new, 0.02),
            ("render/ocean/mips/elapsed_gpu", new, 0.03),
            ("render/ocean/initial_spectrum/elapsed_gpu", new, 0.5),
            // The other FFT algorithm, last measured a frame earlier.
            ("render/ocean/fft_radix2_stages/elapsed_gpu", old, 0.9),
            ("render/main_opaque_pass_3d/elapsed_gpu", new, 1.0),
        ] {
            let path = DiagnosticPath::new(path);
            store.add(Diagnostic::new(path.clone()));
            store
                .get_mut(&path)
                .unwrap()
                .add_measurement(DiagnosticMeasurement { time, value });
        }
        let passes = ocean_pass_times_ms(&store);
        let names: Vec<&str> = passes.iter().map(|(p, _)| p.as_str()).collect();
        assert_eq!(names, ["fft_rows", "initial_spectrum", "mips"]);
        assert!((ocean_gpu_time_ms(&store).unwrap() - 0.05).abs() < 1e-12);
        assert_eq!(ocean_gpu_time_ms(&DiagnosticsStore::default()), None);

        // `OceanPassTiming::Step`: only the span around the whole step, which is no pass.
        let mut step_only = DiagnosticsStore::default();
        let path = DiagnosticPath::new("render/ocean/elapsed_gpu");
        step_only.add(Diagnostic::new(path.clone()));
        step_only
            .get_mut(&path)
            .unwrap()
            .add_measurement(DiagnosticMeasurement {
                time: new,
                value: 0.07,
            });
        assert!(ocean_pass_times_ms(&step_only).is_empty());
        assert!((ocean_gpu_time_ms(&step_only).unwrap() - 0.07).abs() < 1e-12);
    }

    #[test]
    fn a_fixed_level_or_no_measurement_changes_nothing() {
        let mut fixed = OceanQualityController::fixed(OceanQuality::Medium);
        assert_eq!(fixed.decide(Some(100.0), 10.0, 3), None);
        let mut auto = OceanQualityController::default();
        for i in 0..600 {
            assert_eq!(auto.decide(None, f64::from(i) / 60.0, 3), None);
        }
        auto.budget_ms = f32::NAN;
        auto.decide(None, 20.0, 3);
        assert_eq!(auto.budget_ms, 0.5);
    }
}
