//! The report of a hardware run: takes the results folder `benches/hardware_run.sh` writes and
//! produces a short Markdown report (no GPU): the device, the targets against what was
//! measured (met, missed, not measured, or measured on a device the target is not for), the
//! bench's rows, the demo's frame times, the CPU wave queries and every step's exit status and
//! time. `hardware_report RESULTS_DIR > report.md` (`src/bin/hardware_report.rs`) is its
//! command line; the script runs it last.
//!
//! What it reads, relative to the results folder (every file is optional: a missing or
//! unreadable one makes the rows that need it "not measured", with the reason, never an
//! error):
//!
//! - [`STEPS_FILE`]: one line per step, tab-separated `step status seconds note` after a
//!   header line; `status` is the step's exit status (124: its time limit ran out) or
//!   `skipped`;
//! - [`GPU_FILE`] (`nvidia-smi --query-gpu=name,driver_version,memory.total
//!   --format=csv,noheader`), [`NPROC_FILE`], [`LSCPU_FILE`]: the machine; [`RUN_FILE`]: the
//!   date and the commit;
//! - [`BENCH_CSV`] and [`CEILINGS_CSV`]: the GPU bench's CSV and its ceilings (the adapter it
//!   ran on), read with [`bench_report::Table`]; [`CUFFT_CSV`] (`benches/cufft.py`), merged
//!   with [`bench_report::merge_cufft`] when the bench's CSV has no cuFFT columns;
//!   [`BASELINE_CSV`]: the same bench of another build;
//! - `logs/STEP.log`, each step's output: the demo's frame-time line (`examples/demo/main.rs`:
//!   "`F` frames in `S` s; last `T` frames `MS` ms each (wall, CPU+GPU, no vsync); ocean GPU
//!   time `US` µs; N = `N`, `C` cascade(s)", or "; no ocean"), the adapter Bevy logs
//!   (`AdapterInfo { name: "…"`), libtest's summary of the GPU tests ("test result: ok. N
//!   passed; M failed; …"), criterion's and the CPU bench's lines of the `OceanWaves` frame
//!   queries;
//! - [`TRACES_DIR`]: the demo's Chrome traces (listed).
//!
//! The targets are [`TARGETS`], each with the rows and columns it reads. A target for an H100
//! is judged only when the device that measured it (the bench's adapter, the demo's adapter,
//! else nvidia-smi's GPU) is an H100 or an H200; elsewhere the report says "measured on
//! DEVICE, target is for H100". Ratios to the same device's cuFFT or copy bandwidth are judged
//! on any hardware adapter, but not where the adapter's timestamps do not time its work
//! (a software rasteriser, the bench's `method_basis` = `wall`).
//!
//! Files: `hardware_report.rs` (the files read, [`Results::load`], the command line),
//! `hardware_report/targets.rs` ([`TARGETS`] and their evaluation), `hardware_report/logs.rs`
//! (the steps file and the logs: frame times, adapters, libtest's summary, criterion's rows),
//! `hardware_report/markdown.rs` (the report), `hardware_report/tests.rs` (synthetic results
//! folders, the lavapipe bench CSV of `benches/results/`, the command line).

mod logs;
mod markdown;
mod targets;
#[cfg(test)]
mod tests;

use std::{
    collections::BTreeMap,
    path::{Path, PathBuf},
};

pub use logs::{
    FrameTime, QueryRow, Status, Step, TestLog, exit_text, parse_adapter, parse_frame_time,
    parse_query_rows, parse_steps, parse_test_log,
};
pub use markdown::report;
pub use targets::{Limit, Outcome, Reads, Scope, TARGETS, Target, Unit, Verdict, evaluate};

use crate::bench_report::{self, CufftTime, Table};

/// The steps' exit statuses and times, written by the script.
pub const STEPS_FILE: &str = "steps.tsv";
/// nvidia-smi's GPUs, one per line: name, driver version, memory.
pub const GPU_FILE: &str = "system/gpu.csv";
/// `nproc`.
pub const NPROC_FILE: &str = "system/nproc.txt";
/// `lscpu`.
pub const LSCPU_FILE: &str = "system/lscpu.txt";
/// The run's date and the commit of the repository it ran in, `key: value` lines.
pub const RUN_FILE: &str = "system/run.txt";
/// The GPU bench's CSV (`--out bench`).
pub const BENCH_CSV: &str = "bench/gpu_bench.csv";
/// The GPU bench's ceilings: the adapter, the copy bandwidths, the fixed cost per dispatch.
pub const CEILINGS_CSV: &str = "bench/gpu_bench_ceilings.csv";
/// The bench of the baseline build (`--out baseline`).
pub const BASELINE_CSV: &str = "baseline/gpu_bench.csv";
/// `benches/cufft.py`'s CSV.
pub const CUFFT_CSV: &str = "cufft.csv";
/// Each step's output, `logs/STEP.log`.
pub const LOGS_DIR: &str = "logs";
/// The demo's Chrome traces.
pub const TRACES_DIR: &str = "traces";

/// The demo's runs at 1920×1080: the step (and its log) and what it runs.
pub const DEMO_RUNS: [(&str, &str); 7] = [
    ("frame_low", "`--quality low`"),
    ("frame_medium", "`--quality medium`"),
    ("frame_high", "`--quality high`"),
    ("frame_ultra", "`--quality ultra`"),
    ("frame_no_ocean", "`--no-ocean`"),
    ("frame_storm_spray", "`--preset storm` (spray)"),
    ("frame_storm_no_spray", "`--preset storm --no-spray`"),
];

/// The step of the GPU test binary.
pub const GPU_TESTS_STEP: &str = "gpu_tests";

/// Everything the report needs from a results folder.
#[derive(Clone, Debug, Default)]
pub struct Results {
    /// The folder.
    pub dir: PathBuf,
    /// [`STEPS_FILE`].
    pub steps: Vec<Step>,
    /// nvidia-smi's GPUs: name, driver, memory (the fields as written).
    pub gpus: Vec<Vec<String>>,
    /// lscpu's model name.
    pub cpu: Option<String>,
    /// `nproc`.
    pub cores: Option<u32>,
    /// [`RUN_FILE`]'s lines.
    pub run: Vec<String>,
    /// The bench's CSV (cuFFT merged in where it was not).
    pub bench: Option<Table>,
    /// The bench's ceilings.
    pub ceilings: Option<Table>,
    /// The baseline build's bench CSV.
    pub baseline: Option<Table>,
    /// `benches/cufft.py`'s times.
    pub cufft: Option<Vec<CufftTime>>,
    /// Each step's log, by step.
    pub logs: BTreeMap<String, String>,
    /// The traces: file name and bytes.
    pub traces: Vec<(String, u64)>,
    /// Files that are there but do not parse, with the error.
    pub problems: Vec<String>,
}

impl Results {
    /// Reads the results folder. Missing files are left empty; files that do not parse are
    /// listed in [`Results::problems`].
    pub fn load(dir: &Path) -> Self {
        let read = |name: &str| {
            std::fs::read(dir.join(name))
                .ok()
                .map(|bytes| String::from_utf8_lossy(&bytes).into_owned())
        };
        let mut problems = Vec::new();
        let mut table = |name: &str| {
            let text = read(name)?;
            Table::parse(&text)
                .map_err(|e| problems.push(format!("`{name}`: {e}")))
                .ok()
        };
        let mut bench = table(BENCH_CSV);
        let ceilings = table(CEILINGS_CSV);
        let baseline = table(BASELINE_CSV);
        let cufft = read(CUFFT_CSV).and_then(|text| {
            bench_report::parse_cufft(&text)
                .map_err(|e| problems.push(format!("`{CUFFT_CSV}`: {e}")))
                .ok()
        });
        if let (Some(bench), Some(cufft)) = (bench.as_mut(), cufft.as_ref())
            && bench.column("step_over_cufft").is_none()
        {
            bench_report::merge_cufft(bench, cufft);
        }
        let gpus = read(GPU_FILE)
            .map(|text| {
                text.lines()
                    .filter(|l| !l.trim().is_empty())
                    .map(|l| l.split(',').map(|f| f.trim().to_string()).collect())
                    .collect()
            })
            .unwrap_or_default();
        let cpu = read(LSCPU_FILE).and_then(|text| {
            text.lines().find_map(|l| {
                l.trim()
                    .strip_prefix("Model name:")
                    .map(|m| m.trim().to_string())
            })
        });
        let mut logs = BTreeMap::new();
        if let Ok(entries) = std::fs::read_dir(dir.join(LOGS_DIR)) {
            for entry in entries.flatten() {
                let path = entry.path();
                if let (Some(stem), Some("log")) = (
                    path.file_stem().and_then(|s| s.to_str()),
                    path.extension().and_then(|e| e.to_str()),
                ) && let Ok(bytes) = std::fs::read(&path)
                {
                    logs.insert(
                        stem.to_string(),
                        String::from_utf8_lossy(&bytes).into_owned(),
                    );
                }
            }
        }
        let mut traces: Vec<(String, u64)> = std::fs::read_dir(dir.join(TRACES_DIR))
            .map(|entries| {
                entries
                    .flatten()
                    .filter_map(|e| {
                        let size = e.metadata().ok().filter(std::fs::Metadata::is_file)?.len();
                        Some((e.file_name().to_string_lossy().into_owned(), size))
                    })
                    .collect()
            })
            .unwrap_or_default();
        traces.sort();
        Self {
            dir: dir.to_path_buf(),
            steps: read(STEPS_FILE)
                .map(|t| parse_steps(&t))
                .unwrap_or_default(),
            gpus,
            cpu,
            cores: read(NPROC_FILE).and_then(|t| t.trim().parse().ok()),
            run: read(RUN_FILE)
                .map(|t| {
                    t.lines()
                        .map(str::trim)
                        .filter(|l| !l.is_empty())
                        .map(str::to_string)
                        .collect()
                })
                .unwrap_or_default(),
            bench,
            ceilings,
            baseline,
            cufft,
            logs,
            traces,
            problems,
        }
    }

    /// A step's line, the last where it ran twice.
    pub fn step(&self, name: &str) -> Option<&Step> {
        self.steps.iter().rev().find(|s| s.name == name)
    }

    /// Why a step's output is missing: "`cufft` skipped: CuPy not found", "`bench`: exit 124
    /// (timed out)", or that it is not in the steps file.
    pub(crate) fn why_missing(&self, name: &str) -> String {
        match self.step(name) {
            Some(Step {
                status: Status::Skipped,
                note,
                ..
            }) => format!("step `{name}` skipped: {note}"),
            Some(Step {
                status: Status::Exit(code),
                ..
            }) => format!("step `{name}`: {}", exit_text(*code)),
            None => format!("no step `{name}` in `{STEPS_FILE}`"),
        }
    }

    /// nvidia-smi's first GPU's name.
    pub fn gpu_name(&self) -> Option<&str> {
        self.gpus
            .first()
            .and_then(|g| g.first())
            .map(String::as_str)
    }

    /// The adapter the bench ran on (its ceilings' `device`), else nvidia-smi's GPU.
    pub fn bench_device(&self) -> Option<String> {
        self.ceilings
            .as_ref()
            .and_then(|c| c.get(0, "device"))
            .map(str::to_string)
            .or_else(|| self.gpu_name().map(str::to_string))
    }

    /// The adapter a demo run logged, else nvidia-smi's GPU.
    pub fn demo_device(&self, run: &str) -> Option<String> {
        self.logs
            .get(run)
            .and_then(|log| parse_adapter(log))
            .or_else(|| self.gpu_name().map(str::to_string))
    }

    /// The device line: nvidia-smi's GPU(s), the bench's adapter, the CPU.
    pub fn device_line(&self) -> String {
        let mut parts = Vec::new();
        if let Some(gpu) = self.gpus.first() {
            let count = if self.gpus.len() > 1 {
                format!(" ({} GPUs, the first one used)", self.gpus.len())
            } else {
                String::new()
            };
            let mut fields = gpu.iter();
            let name = fields.next().cloned().unwrap_or_default();
            let rest: Vec<&String> = fields.collect();
            let details = match rest.as_slice() {
                [driver, memory, ..] => format!(", driver {driver}, {memory}"),
                [driver] => format!(", driver {driver}"),
                [] => String::new(),
            };
            parts.push(format!("{name}{details}{count} (nvidia-smi)"));
        } else {
            parts.push("no NVIDIA GPU recorded (no nvidia-smi output)".into());
        }
        if let Some(c) = &self.ceilings
            && let Some(device) = c.get(0, "device")
        {
            let driver = c
                .get(0, "driver")
                .map_or(String::new(), |d| format!(", {d}"));
            parts.push(format!("the bench's Vulkan adapter: {device}{driver}"));
        }
        match (&self.cpu, self.cores) {
            (Some(cpu), Some(n)) => parts.push(format!("CPU: {cpu}, {n} threads")),
            (Some(cpu), None) => parts.push(format!("CPU: {cpu}")),
            (None, Some(n)) => parts.push(format!("CPU: {n} threads")),
            (None, None) => {}
        }
        parts.join("; ")
    }
}

/// The command line: `RESULTS_DIR` → the report, or a one-line error.
pub fn cli(args: &[String]) -> Result<String, String> {
    const USAGE: &str =
        "usage: hardware_report RESULTS_DIR (the OUT_DIR of benches/hardware_run.sh)";
    let [dir] = args else {
        return Err(format!(
            "expected one argument, got {}; {USAGE}",
            args.len()
        ));
    };
    if dir.starts_with('-') {
        return Err(format!("unknown option {dir}; {USAGE}"));
    }
    let path = Path::new(dir);
    if !path.is_dir() {
        return Err(format!("{dir}: not a directory; {USAGE}"));
    }
    Ok(report(&Results::load(path)))
}
