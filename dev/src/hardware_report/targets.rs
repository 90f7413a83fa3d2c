//! The targets of the hardware run ([`TARGETS`], the only place their numbers are written)
//! and their evaluation: takes the [`Results`] and produces an [`Outcome`] per target, the
//! value and the verdict.

use std::fmt::Write as _;

use super::{
    BENCH_CSV, CUFFT_CSV, GPU_TESTS_STEP, LOGS_DIR, Results, STEPS_FILE, Status, Step, exit_text,
    parse_frame_time, parse_test_log,
};
use crate::bench_report::{self, Table};

/// The bound a target sets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// The measured value must be at most this.
    AtMost(f64),
    /// The measured value must be at least this.
    AtLeast(f64),
    /// Every run or test must pass.
    All,
}

/// The unit a target's value is written in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unit {
    /// Microseconds.
    Us,
    /// Milliseconds.
    Ms,
    /// A ratio of two times, written `2.00×`.
    Ratio,
    /// A fraction, written as a percentage.
    Share,
    /// Runs or tests.
    Count,
}

impl Unit {
    /// A value in this unit, as the report writes it.
    pub fn show(self, v: f64) -> String {
        match self {
            Self::Us => format!("{v:.1} µs"),
            Self::Ms => format!("{v:.2} ms"),
            Self::Ratio => format!("{v:.2}×"),
            Self::Share => format!("{:.0} %", v * 100.0),
            Self::Count => format!("{v:.0}"),
        }
    }

    /// The limit as written in the target (no needless digits).
    fn show_limit(self, v: f64) -> String {
        let short = |v: f64| {
            let text = format!("{v:.3}");
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        };
        match self {
            Self::Us => format!("{} µs", short(v)),
            Self::Ms => format!("{} ms", short(v)),
            Self::Ratio => format!("{}×", short(v)),
            Self::Share => format!("{} %", short(v * 100.0)),
            Self::Count => short(v),
        }
    }
}

/// Which devices a target is judged on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scope {
    /// An absolute time set for an NVIDIA H100 (judged on an H100 or H200 only).
    H100,
    /// A ratio to the same device's cuFFT or copy bandwidth: any adapter whose timestamps time
    /// its work.
    Hardware,
    /// Any device.
    Any,
}

/// What a target reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reads {
    /// The step time of the bench row of this configuration: `method2_us`, else `method1_us`,
    /// else `step_us` ([`bench_report::step_time_us`]).
    BenchStep(&'static str),
    /// These columns of the bench rows of these configurations; the worst value counts.
    BenchColumns {
        /// The rows' `config`.
        configs: &'static [&'static str],
        /// The columns.
        columns: &'static [&'static str],
    },
    /// The frame time of a demo run's log; with `near`, a frame within `near.1` ms of the
    /// frame of the run `near.0` meets the target too.
    DemoFrame {
        /// The run's step.
        run: &'static str,
        /// The baseline run and the margin, ms.
        near: Option<(&'static str, f64)>,
    },
    /// The steps `PREFIX1` … `PREFIXruns`: each must exit 0 and print its frame-time line.
    DemoRuns {
        /// The steps' name before their number.
        prefix: &'static str,
        /// How many.
        runs: u32,
    },
    /// libtest's summary in the log of [`GPU_TESTS_STEP`].
    GpuTests,
}

/// A target of the hardware run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// What is measured.
    pub what: &'static str,
    /// The bound.
    pub limit: Limit,
    /// The unit of the value and the limit.
    pub unit: Unit,
    /// The devices it is judged on.
    pub scope: Scope,
    /// Where the value comes from.
    pub reads: Reads,
}

/// The bench rows the step targets name.
const KEY_STEPS: [&str; 3] = ["3x256² all+foam", "4x512² all+foam", "4x1024² all+foam"];

/// The targets, each with what it reads: the only place their numbers are written.
pub const TARGETS: [Target; 9] = [
    Target {
        what: "4×512² all + foam, one step",
        limit: Limit::AtMost(80.0),
        unit: Unit::Us,
        scope: Scope::H100,
        reads: Reads::BenchStep("4x512² all+foam"),
    },
    Target {
        what: "3×256² all + foam, one step",
        limit: Limit::AtMost(30.0),
        unit: Unit::Us,
        scope: Scope::H100,
        reads: Reads::BenchStep("3x256² all+foam"),
    },
    Target {
        what: "4×1024² all + foam, one step",
        limit: Limit::AtMost(350.0),
        unit: Unit::Us,
        scope: Scope::H100,
        reads: Reads::BenchStep("4x1024² all+foam"),
    },
    Target {
        what: "a step over cuFFT's inverse FFTs of its batch (worst of 3×256², 4×512², 4×1024²)",
        limit: Limit::AtMost(2.0),
        unit: Unit::Ratio,
        scope: Scope::Hardware,
        reads: Reads::BenchColumns {
            configs: &KEY_STEPS,
            columns: &["step_over_cufft"],
        },
    },
    Target {
        what: "each FFT pass's share of the copy bandwidth, 4×1024² (beyond L2)",
        limit: Limit::AtLeast(0.6),
        unit: Unit::Share,
        scope: Scope::Hardware,
        reads: Reads::BenchColumns {
            configs: &["4x1024² all+foam"],
            columns: &["pass1_copy_ratio", "pass2_copy_ratio"],
        },
    },
    Target {
        what: "the demo's frame at low, 1920×1080",
        limit: Limit::AtMost(4.0),
        unit: Unit::Ms,
        scope: Scope::H100,
        reads: Reads::DemoFrame {
            run: "frame_low",
            near: None,
        },
    },
    Target {
        what: "the demo's frame at ultra, 1920×1080 (or within 1 ms of `--no-ocean`)",
        limit: Limit::AtMost(6.0),
        unit: Unit::Ms,
        scope: Scope::H100,
        reads: Reads::DemoFrame {
            run: "frame_ultra",
            near: Some(("frame_no_ocean", 1.0)),
        },
    },
    Target {
        what: "20 consecutive ultra runs of the demo start, render and exit 0",
        limit: Limit::All,
        unit: Unit::Count,
        scope: Scope::Any,
        reads: Reads::DemoRuns {
            prefix: "ultra_",
            runs: 20,
        },
    },
    Target {
        what: "the GPU test binary in one process: every test passes",
        limit: Limit::All,
        unit: Unit::Count,
        scope: Scope::Any,
        reads: Reads::GpuTests,
    },
];

impl Target {
    /// The target as one line: what, the bound, the device it is for.
    pub fn text(&self) -> String {
        let bound = match self.limit {
            Limit::AtMost(v) => format!(" ≤ {}", self.unit.show_limit(v)),
            Limit::AtLeast(v) => format!(" ≥ {}", self.unit.show_limit(v)),
            Limit::All => String::new(),
        };
        let device = if self.scope == Scope::H100 {
            " on an H100"
        } else {
            ""
        };
        format!("{}{bound}{device}", self.what)
    }

    /// Where the value comes from, as the report's last column.
    pub fn source(&self) -> String {
        let quoted = |names: &[&str]| {
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self.reads {
            Reads::BenchStep(config) => {
                format!("`{BENCH_CSV}` row `{config}`: `method2_us`, else `method1_us`, `step_us`")
            }
            Reads::BenchColumns { configs, columns } => format!(
                "`{BENCH_CSV}` row{} {}: {}",
                if configs.len() > 1 { "s" } else { "" },
                quoted(configs),
                quoted(columns)
            ),
            Reads::DemoFrame { run, near } => format!(
                "`{LOGS_DIR}/{run}.log`{}: the frame-time line",
                near.map_or(String::new(), |(b, _)| format!(", `{LOGS_DIR}/{b}.log`"))
            ),
            Reads::DemoRuns { prefix, runs } => {
                format!("`{STEPS_FILE}` and the logs of `{prefix}1` … `{prefix}{runs}`")
            }
            Reads::GpuTests => format!("`{LOGS_DIR}/{GPU_TESTS_STEP}.log`: libtest's summary"),
        }
    }
}

/// How a target came out.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Within its bound.
    Met,
    /// Outside it, by this much or for this reason.
    Missed(String),
    /// No value: why.
    NotMeasured(String),
    /// A value, from a device the target is not judged on: which and why.
    NotJudged(String),
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Met => write!(f, "met"),
            Self::Missed(why) => write!(f, "missed ({why})"),
            Self::NotMeasured(why) => write!(f, "not measured: {why}"),
            Self::NotJudged(why) => write!(f, "{why}"),
        }
    }
}

/// A target's outcome: the value as text and the verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// What was measured ("–" where nothing was).
    pub measured: String,
    /// The verdict.
    pub verdict: Verdict,
}

fn not_measured(why: String) -> Outcome {
    Outcome {
        measured: "–".into(),
        verdict: Verdict::NotMeasured(why),
    }
}

fn is_h100_class(device: &str) -> bool {
    let device = device.to_lowercase();
    device.contains("h100") || device.contains("h200")
}

pub(super) fn is_software(device: &str) -> bool {
    let device = device.to_lowercase();
    ["llvmpipe", "lavapipe", "swiftshader"]
        .iter()
        .any(|s| device.contains(s))
}

/// The verdict of a value against a bound.
fn judge(limit: Limit, unit: Unit, value: f64) -> Verdict {
    let (met, by) = match limit {
        Limit::AtMost(v) => (value <= v, value / v),
        Limit::AtLeast(v) => (value >= v, v / value),
        Limit::All => (true, 1.0),
    };
    match (met, unit) {
        (true, _) => Verdict::Met,
        (false, _) if by.is_finite() => Verdict::Missed(format!("{by:.2}× the bound")),
        (false, _) => Verdict::Missed("no finite ratio to the bound".into()),
    }
}

/// The device check of a target measured on `device` (`basis`: the bench row's
/// `method_basis`); `None` where the target is judged.
fn out_of_scope(scope: Scope, device: Option<&str>, basis: Option<&str>) -> Option<String> {
    match scope {
        Scope::Any => None,
        Scope::H100 => match device {
            Some(d) if is_h100_class(d) => None,
            Some(d) => Some(format!("measured on {d}, target is for H100")),
            None => Some("measured on a device not recorded, target is for H100".into()),
        },
        Scope::Hardware => {
            let device = device.unwrap_or("a device not recorded");
            (basis == Some("wall") || is_software(device)).then(|| {
                format!("measured on {device}, whose timestamps do not time its work: not judged")
            })
        }
    }
}

pub(super) fn row_of(table: &Table, config: &str) -> Option<usize> {
    (0..table.rows.len()).find(|&r| table.get(r, "config") == Some(config))
}

/// Which of the step's columns [`bench_report::step_time_us`] took.
pub(super) fn step_basis(table: &Table, row: usize) -> &'static str {
    if table.number(row, "method2_us").is_some() {
        "method 2"
    } else if table.number(row, "method1_us").is_some() {
        "method 1"
    } else {
        "sum of the pass spans"
    }
}

/// A target's outcome from the results.
pub fn evaluate(target: &Target, results: &Results) -> Outcome {
    match target.reads {
        Reads::BenchStep(config) => bench_values(target, results, &[config], &[]),
        Reads::BenchColumns { configs, columns } => bench_values(target, results, configs, columns),
        Reads::DemoFrame { run, near } => demo_frame(target, results, run, near),
        Reads::DemoRuns { prefix, runs } => demo_runs(results, prefix, runs),
        Reads::GpuTests => gpu_tests(results),
    }
}

/// The worst of `columns` (none: the step time) over the rows of `configs`.
fn bench_values(target: &Target, results: &Results, configs: &[&str], columns: &[&str]) -> Outcome {
    let Some(table) = &results.bench else {
        return not_measured(format!(
            "no `{BENCH_CSV}` ({})",
            results.why_missing("bench")
        ));
    };
    // (configuration, what the value is, the value)
    let mut values: Vec<(&str, String, f64)> = Vec::new();
    let mut missing = Vec::new();
    let mut basis = None;
    for &config in configs {
        let Some(row) = row_of(table, config) else {
            missing.push(format!("no row `{config}`"));
            continue;
        };
        basis = basis.or(table.get(row, "method_basis"));
        if columns.is_empty() {
            match bench_report::step_time_us(table, row) {
                Some(v) => values.push((config, step_basis(table, row).into(), v)),
                None => missing.push(format!("row `{config}` has no step time")),
            }
        }
        for &column in columns {
            match table.number(row, column) {
                Some(v) => values.push((config, format!("`{column}`"), v)),
                None => missing.push(format!("row `{config}` has no `{column}`")),
            }
        }
    }
    if values.is_empty() {
        let mut why = format!("{} in `{BENCH_CSV}`", missing.join("; "));
        if columns.contains(&"step_over_cufft") && results.cufft.is_none() {
            let _ = write!(why, "; no `{CUFFT_CSV}` ({})", results.why_missing("cufft"));
        }
        return not_measured(why);
    }
    let worst = values
        .iter()
        .map(|v| v.2)
        .reduce(|a, b| match target.limit {
            Limit::AtLeast(_) => a.min(b),
            _ => a.max(b),
        })
        .unwrap_or(f64::NAN);
    let mut measured = values
        .iter()
        .map(|(config, what, v)| {
            let value = target.unit.show(*v);
            match (configs.len() > 1, columns.len() > 1) {
                (true, _) => format!("{config}: {value}"),
                (false, true) => format!("{what} {value}"),
                (false, false) if columns.is_empty() => format!("{value} ({what})"),
                (false, false) => value,
            }
        })
        .collect::<Vec<_>>()
        .join("; ");
    if !missing.is_empty() {
        let _ = write!(measured, "; {}", missing.join("; "));
    }
    let verdict = match out_of_scope(target.scope, results.bench_device().as_deref(), basis) {
        Some(why) => Verdict::NotJudged(why),
        None if !missing.is_empty() && judge(target.limit, target.unit, worst) == Verdict::Met => {
            Verdict::NotMeasured(format!("{} of {} rows", missing.len(), configs.len()))
        }
        None => judge(target.limit, target.unit, worst),
    };
    Outcome { measured, verdict }
}

fn demo_frame(target: &Target, results: &Results, run: &str, near: Option<(&str, f64)>) -> Outcome {
    let Some(frame) = results.logs.get(run).and_then(|l| parse_frame_time(l)) else {
        return not_measured(format!(
            "no frame-time line in `{LOGS_DIR}/{run}.log` ({})",
            results.why_missing(run)
        ));
    };
    let ms = frame.ms_per_frame;
    let mut measured = Unit::Ms.show(ms);
    let mut verdict = judge(target.limit, target.unit, ms);
    if let (Some((baseline, margin)), Verdict::Missed(_)) = (near, &verdict) {
        match results.logs.get(baseline).and_then(|l| parse_frame_time(l)) {
            Some(base) => {
                let over = ms - base.ms_per_frame;
                let _ = write!(
                    measured,
                    "; `{baseline}` {} ({over:+.2} ms)",
                    Unit::Ms.show(base.ms_per_frame)
                );
                if over <= margin {
                    verdict = Verdict::Met;
                }
            }
            None => {
                verdict = Verdict::NotMeasured(format!(
                    "over the bound, and no `{baseline}` frame to compare with ({})",
                    results.why_missing(baseline)
                ));
            }
        }
    }
    if let Some(why) = out_of_scope(target.scope, results.demo_device(run).as_deref(), None) {
        verdict = Verdict::NotJudged(why);
    }
    Outcome { measured, verdict }
}

fn demo_runs(results: &Results, prefix: &str, runs: u32) -> Outcome {
    let (mut ran, mut passed) = (0, 0);
    let mut failed = Vec::new();
    for i in 1..=runs {
        let name = format!("{prefix}{i}");
        let Some(Step {
            status: Status::Exit(code),
            ..
        }) = results.step(&name)
        else {
            continue;
        };
        ran += 1;
        let rendered = results
            .logs
            .get(&name)
            .and_then(|l| parse_frame_time(l))
            .is_some();
        match (*code, rendered) {
            (0, true) => passed += 1,
            (0, false) => failed.push(format!("`{name}` exit 0 without its frame-time line")),
            (code, _) => failed.push(format!("`{name}` {}", exit_text(code))),
        }
    }
    if ran == 0 {
        return not_measured(format!(
            "none of `{prefix}1` … `{prefix}{runs}` ran ({})",
            results.why_missing(&format!("{prefix}1"))
        ));
    }
    let measured = format!("{passed} of {runs} passed ({ran} ran)");
    let verdict = if !failed.is_empty() {
        Verdict::Missed(failed.join(", "))
    } else if passed == runs {
        Verdict::Met
    } else {
        Verdict::NotMeasured(format!("only {ran} of {runs} ran"))
    };
    Outcome { measured, verdict }
}

fn gpu_tests(results: &Results) -> Outcome {
    let Some(log) = results.logs.get(GPU_TESTS_STEP) else {
        return not_measured(format!(
            "no `{LOGS_DIR}/{GPU_TESTS_STEP}.log` ({})",
            results.why_missing(GPU_TESTS_STEP)
        ));
    };
    let tests = parse_test_log(log);
    let code = match results.step(GPU_TESTS_STEP) {
        Some(Step {
            status: Status::Exit(code),
            ..
        }) => Some(*code),
        _ => None,
    };
    let timed_out = matches!(code, Some(124 | 137));
    let mut failures = tests.failures.clone();
    failures.truncate(6);
    let mut failed_text = failures.join(", ");
    if tests.failures.len() > failures.len() {
        failed_text.push_str(", …");
    }
    // render::golden_image reads tests/golden/ at the checkout the binary was built in.
    if log.contains("No such file or directory") {
        failed_text.push_str(
            "; a test did not find a file of the checkout it was built in (BUILD_ROOT, the \
             script's header)",
        );
    }
    match tests.summary {
        Some((ok, passed, failed, ignored)) if !timed_out => {
            let measured = format!("{passed} passed, {failed} failed, {ignored} ignored");
            let verdict = match code {
                _ if !ok || failed > 0 => Verdict::Missed(failed_text),
                Some(code) if code != 0 => {
                    Verdict::Missed(format!("{} after a passing summary", exit_text(code)))
                }
                _ => Verdict::Met,
            };
            Outcome { measured, verdict }
        }
        _ => {
            let measured = format!(
                "{} passed, {} failed before it stopped",
                tests.passed_so_far,
                tests.failures.len()
            );
            let how = code.map_or_else(|| "no exit status".into(), exit_text);
            let verdict = if !tests.failures.is_empty() {
                Verdict::Missed(failed_text)
            } else if timed_out {
                Verdict::NotMeasured(format!("{how} before libtest's summary"))
            } else {
                Verdict::Missed(format!("{how} before libtest's summary"))
            };
            Outcome { measured, verdict }
        }
    }
}
