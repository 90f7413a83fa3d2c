//! The steps file and the logs of a hardware run: takes their text and produces the steps'
//! exit statuses and times, the demo's frame-time line, the adapter Bevy logs, libtest's
//! summary and criterion's rows of the `OceanWaves` frame queries.

/// A step's outcome in [`STEPS_FILE`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// It ran and exited with this status (124: its time limit ran out).
    Exit(i32),
    /// It did not run (too little time left, a binary or a tool missing: the note says).
    Skipped,
}

/// One line of [`STEPS_FILE`].
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The step's name (its log is `logs/NAME.log`).
    pub name: String,
    /// How it ended.
    pub status: Status,
    /// Its wall time, s.
    pub seconds: Option<f64>,
    /// Why it was skipped, or what it ran.
    pub note: String,
}

/// Parses [`STEPS_FILE`]: a header line (`step…`), then `step status seconds note`,
/// tab-separated. Lines that do not parse are left out.
pub fn parse_steps(text: &str) -> Vec<Step> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("step\t"))
        .filter_map(|line| {
            let mut fields = line.split('\t');
            let name = fields.next()?.trim().to_string();
            let status = match fields.next()?.trim() {
                "skipped" => Status::Skipped,
                code => Status::Exit(code.parse().ok()?),
            };
            let seconds = fields.next().and_then(|s| s.trim().parse().ok());
            let note = fields.collect::<Vec<_>>().join(" ").trim().to_string();
            Some(Step {
                name,
                status,
                seconds,
                note,
            })
        })
        .collect()
}

/// An exit status in words: 124 is `timeout`'s, 128 + N a signal's.
pub fn exit_text(code: i32) -> String {
    let why = match code {
        124 => " (timed out)",
        134 => " (SIGABRT)",
        137 => " (killed)",
        139 => " (SIGSEGV)",
        143 => " (SIGTERM)",
        _ => "",
    };
    format!("exit {code}{why}")
}

/// The demo's frame-time line (`examples/demo/main.rs`, `run_headless`).
#[derive(Clone, Debug, PartialEq)]
pub struct FrameTime {
    /// Frames rendered.
    pub frames: u32,
    /// The last frames, which were timed.
    pub timed_frames: u32,
    /// Wall time per timed frame, CPU and GPU, ms.
    pub ms_per_frame: f64,
    /// The ocean's GPU time per frame (render diagnostics), µs, where measured.
    pub ocean_gpu_us: Option<f64>,
    /// "N = 256, 3 cascade(s)", or "no ocean".
    pub simulation: String,
}

/// The last frame-time line of a demo log.
pub fn parse_frame_time(log: &str) -> Option<FrameTime> {
    log.lines().rev().find_map(|line| {
        let (frames, rest) = line.trim().split_once(" frames in ")?;
        let (_, rest) = rest.split_once("; last ")?;
        let (timed, rest) = rest.split_once(" frames ")?;
        let (ms, rest) = rest.split_once(" ms each")?;
        let ocean = rest.split_once("); ").map_or("", |(_, o)| o.trim());
        let ocean_gpu_us = ocean
            .strip_prefix("ocean GPU time ")
            .and_then(|o| o.split_once(" µs"))
            .and_then(|(us, _)| us.parse().ok());
        let simulation = match ocean.split_once("; ") {
            Some((_, simulation)) => simulation.to_string(),
            None => ocean.to_string(),
        };
        Some(FrameTime {
            frames: frames.trim().parse().ok()?,
            timed_frames: timed.trim().parse().ok()?,
            ms_per_frame: ms.trim().parse().ok()?,
            ocean_gpu_us,
            simulation,
        })
    })
}

/// The adapter Bevy's renderer logs (`AdapterInfo { name: "…"`), the first in the log.
pub fn parse_adapter(log: &str) -> Option<String> {
    let (_, rest) = log.split_once("AdapterInfo { name: \"")?;
    let (name, _) = rest.split_once('"')?;
    Some(name.to_string())
}

/// What libtest printed of a test binary's run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TestLog {
    /// The last summary line's counts (`passed`, `failed`, `ignored`), `ok` for "test result:
    /// ok."; `None` without a summary line.
    pub summary: Option<(bool, u32, u32, u32)>,
    /// Tests reported `... ok` so far (the summary's count where it came).
    pub passed_so_far: u32,
    /// The tests reported `... FAILED`.
    pub failures: Vec<String>,
}

/// Parses a libtest log: its summary line ("test result:") and the failed tests. A test that
/// runs the binary again in a child process prints the child's run inside the binary's: the
/// summary counted is the one whose total (passed, failed, ignored, measured) is the count of
/// the first "running N tests" line, the binary's own.
pub fn parse_test_log(log: &str) -> TestLog {
    let mut out = TestLog::default();
    let mut running: Option<u32> = None;
    for line in log.lines().map(str::trim) {
        if let Some(rest) = line.strip_prefix("running ") {
            let count = rest.split_whitespace().next().and_then(|n| n.parse().ok());
            running = running.or(count);
        } else if let Some(rest) = line.strip_prefix("test result: ") {
            let ok = rest.starts_with("ok.");
            let count = |word: &str| -> u32 {
                rest.split(['.', ';'])
                    .find_map(|part| part.trim().strip_suffix(word)?.trim().parse().ok())
                    .unwrap_or(0)
            };
            let (passed, failed, ignored) = (count(" passed"), count(" failed"), count(" ignored"));
            if running.is_none_or(|n| n == passed + failed + ignored + count(" measured")) {
                out.summary = Some((ok, passed, failed, ignored));
            }
        } else if let Some(test) = line.strip_prefix("test ") {
            if let Some(name) = test.strip_suffix(" ... FAILED") {
                out.failures.push(name.to_string());
            } else if test.ends_with(" ... ok") {
                out.passed_so_far += 1;
            }
        }
    }
    out
}

/// One level of the CPU bench's `OceanWaves` frame queries.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct QueryRow {
    /// The criterion id after `OceanWaves frame/`, e.g. "300 samples, Low (2x64²)".
    pub name: String,
    /// Criterion's middle estimate of the 300 samples, with its unit.
    pub samples: Option<String>,
    /// The app update's time per frame, ms (printed by the bench).
    pub update_ms: Option<f64>,
    /// The background thread's busy time per frame, ms (printed by the bench).
    pub background_ms: Option<f64>,
}

/// The `OceanWaves frame` rows of the CPU bench's log: criterion's "time: [low mid high]"
/// (on the id's line, or on the line after it) and the bench's "NAME: update X ms per frame;
/// background thread Y ms per frame" line.
pub fn parse_query_rows(log: &str) -> Vec<QueryRow> {
    const GROUP: &str = "OceanWaves frame/";
    fn row(rows: &mut Vec<QueryRow>, name: &str) -> usize {
        if let Some(i) = rows.iter().position(|r| r.name == name) {
            return i;
        }
        rows.push(QueryRow {
            name: name.to_string(),
            ..QueryRow::default()
        });
        rows.len() - 1
    }
    let mut rows: Vec<QueryRow> = Vec::new();
    let mut id: Option<String> = None;
    let mut found = Vec::new();
    for line in log.lines() {
        let text = line.trim();
        if text.starts_with("Benchmarking ") {
            continue;
        }
        let (head, time) = match text.split_once("time:") {
            Some((head, time)) => (head.trim(), Some(time)),
            None => (text, None),
        };
        if let Some(name) = head.strip_prefix(GROUP) {
            id = Some(name.trim().to_string());
        }
        if let Some(time) = time
            && let Some(name) = id.take()
        {
            let values: Vec<&str> = time
                .trim()
                .trim_start_matches('[')
                .trim_end_matches(']')
                .split_whitespace()
                .collect();
            if values.len() == 6 {
                found.push((name, format!("{} {}", values[2], values[3])));
            }
            continue;
        }
        if let Some((name, rest)) = text.split_once(": update ")
            && let Some((update, rest)) = rest.split_once(" ms per frame; background thread ")
            && let Some((background, _)) = rest.split_once(" ms per frame")
        {
            let i = row(&mut rows, name);
            rows[i].update_ms = update.trim().parse().ok();
            rows[i].background_ms = background.trim().parse().ok();
        }
    }
    for (name, samples) in found {
        let i = row(&mut rows, &name);
        rows[i].samples = Some(samples);
    }
    rows
}
