//! The report: takes the [`Results`] and produces the Markdown: the device, the targets, the
//! bench's rows, the demo's frame times, the CPU wave queries, the traces, the steps.

use std::{collections::BTreeMap, fmt::Write as _};

use super::{
    BENCH_CSV, DEMO_RUNS, LOGS_DIR, Results, STEPS_FILE, Status, Step, TARGETS, TRACES_DIR, Unit,
    evaluate, exit_text, parse_adapter, parse_frame_time, parse_query_rows,
    targets::{is_software, row_of, step_basis},
};
use crate::bench_report;

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |v| format!("{v:.digits$}"))
}

/// The bench's rows: step, FFT passes, their share of the copy bandwidth, cuFFT, baseline.
fn bench_section(out: &mut String, results: &Results) {
    let _ = writeln!(out, "\n## The bench's rows\n");
    let Some(table) = &results.bench else {
        let _ = writeln!(out, "No `{BENCH_CSV}` ({}).", results.why_missing("bench"));
        return;
    };
    let baseline = results.baseline.as_ref();
    let device = results
        .bench_device()
        .unwrap_or_else(|| "a device not recorded".into());
    let software = is_software(&device) || table.get(0, "method_basis") == Some("wall");
    let _ = writeln!(
        out,
        "Times per step in µs (method 2 where measured, else method 1, else the sum of the pass \
         spans), on {device}{}; the full report is `bench/gpu_bench.md`.\n",
        if software {
            ", whose timestamps do not time its work (the pass times and their shares of \
             the copy bandwidth say nothing of it)"
        } else {
            ""
        }
    );
    let mut header = vec![
        "configuration",
        "step",
        "basis",
        "FFT passes",
        "FFT rows / columns, of copy",
        "step / cuFFT",
    ];
    if baseline.is_some() {
        header.extend(["baseline step", "step / baseline"]);
    }
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}", " --- |".repeat(header.len()));
    for r in 0..table.rows.len() {
        let config = table.get(r, "config").unwrap_or_default();
        let step = bench_report::step_time_us(table, r);
        let share = |c: &str| table.number(r, c).map(|v| Unit::Share.show(v));
        let shares = match (share("pass1_copy_ratio"), share("pass2_copy_ratio")) {
            (Some(a), Some(b)) => format!("{a} / {b}"),
            _ => "–".into(),
        };
        let mut cells = vec![
            config.to_string(),
            cell(step, 1),
            if step.is_some() {
                step_basis(table, r).to_string()
            } else {
                "–".into()
            },
            cell(bench_report::fft_us(table, r), 1),
            shares,
            cell(table.number(r, "step_over_cufft"), 2),
        ];
        if let Some(base) = baseline {
            let base_step = row_of(base, config).and_then(|b| bench_report::step_time_us(base, b));
            cells.push(cell(base_step, 1));
            cells.push(cell(step.zip(base_step).map(|(s, b)| s / b), 2));
        }
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
}

fn demo_section(out: &mut String, results: &Results) {
    let _ = writeln!(
        out,
        "\n## The demo at 1920×1080\n\nWall time per frame of the last frames, CPU and GPU \
         together, no vsync.\n\n| run | frame | ocean GPU time | simulation | exit | adapter |\n| --- | --- | --- | --- | --- | --- |"
    );
    for (run, what) in DEMO_RUNS {
        let frame = results.logs.get(run).and_then(|l| parse_frame_time(l));
        let exit = match results.step(run) {
            Some(Step {
                status: Status::Exit(code),
                ..
            }) => exit_text(*code),
            Some(_) => "skipped".into(),
            None => "–".into(),
        };
        let adapter = results
            .logs
            .get(run)
            .and_then(|l| parse_adapter(l))
            .unwrap_or_else(|| "–".into());
        let _ = match frame {
            Some(f) => writeln!(
                out,
                "| {what} | {} ({} of {} frames timed) | {} | {} | {exit} | {adapter} |",
                Unit::Ms.show(f.ms_per_frame),
                f.timed_frames,
                f.frames,
                f.ocean_gpu_us.map_or("–".into(), |us| Unit::Us.show(us)),
                f.simulation,
            ),
            None => writeln!(out, "| {what} | – | – | – | {exit} | {adapter} |"),
        };
    }
}

fn queries_section(out: &mut String, results: &Results) {
    let rows = results
        .logs
        .get("cpu_bench")
        .map(|l| parse_query_rows(l))
        .unwrap_or_default();
    let _ = writeln!(out, "\n## CPU wave queries (`OceanWaves` in a frame)\n");
    if rows.is_empty() {
        let _ = writeln!(
            out,
            "No `OceanWaves frame` rows in `{LOGS_DIR}/cpu_bench.log` ({}).",
            results.why_missing("cpu_bench")
        );
        return;
    }
    let _ = writeln!(
        out,
        "| queries | 300 samples (criterion) | app update per frame | background thread per \
         frame |\n| --- | --- | --- | --- |"
    );
    for row in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            row.name,
            row.samples.as_deref().unwrap_or("–"),
            row.update_ms.map_or("–".into(), |v| format!("{v:.3} ms")),
            row.background_ms
                .map_or("–".into(), |v| format!("{v:.3} ms")),
        );
    }
}

fn steps_section(out: &mut String, results: &Results) {
    let _ = writeln!(out, "\n## Steps\n");
    if results.steps.is_empty() {
        let _ = writeln!(out, "No `{STEPS_FILE}`.");
        return;
    }
    let total: f64 = results.steps.iter().filter_map(|s| s.seconds).sum();
    let _ = writeln!(
        out,
        "{} steps, {total:.0} s in all; each step's output is `{LOGS_DIR}/STEP.log`.\n\n| step \
         | outcome | s | note |\n| --- | --- | --- | --- |",
        results.steps.len()
    );
    let mut ultra: Vec<&Step> = Vec::new();
    for step in &results.steps {
        if step.name.starts_with("ultra_") {
            ultra.push(step);
            continue;
        }
        let outcome = match step.status {
            Status::Exit(code) => exit_text(code),
            Status::Skipped => "skipped".into(),
        };
        let _ = writeln!(
            out,
            "| {} | {outcome} | {} | {} |",
            step.name,
            cell(step.seconds, 0),
            step.note
        );
    }
    if !ultra.is_empty() {
        let mut counts: BTreeMap<String, u32> = BTreeMap::new();
        for step in &ultra {
            let key = match step.status {
                Status::Exit(code) => exit_text(code),
                Status::Skipped => format!("skipped: {}", step.note),
            };
            *counts.entry(key).or_default() += 1;
        }
        let seconds: f64 = ultra.iter().filter_map(|s| s.seconds).sum();
        let outcomes: Vec<String> = counts.iter().map(|(k, n)| format!("{k} ×{n}")).collect();
        let _ = writeln!(
            out,
            "| ultra_1 … ultra_{} | {} | {seconds:.0} | |",
            ultra.len(),
            outcomes.join(", ")
        );
    }
}

/// The Markdown report of a results folder.
pub fn report(results: &Results) -> String {
    let title = results
        .gpu_name()
        .map(str::to_string)
        .or_else(|| results.bench_device())
        .unwrap_or_else(|| "device not recorded".into());
    let mut out = format!(
        "# Hardware run: {title}\n\nDevice: {}.\n",
        results.device_line()
    );
    if !results.run.is_empty() {
        let _ = writeln!(out, "\nRun: {}.", results.run.join("; "));
    }
    let _ = writeln!(
        out,
        "\n## Targets\n\n| target | measured | result | from |\n| --- | --- | --- | --- |"
    );
    for target in &TARGETS {
        let outcome = evaluate(target, results);
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} |",
            target.text(),
            outcome.measured,
            outcome.verdict,
            target.source()
        );
    }
    bench_section(&mut out, results);
    demo_section(&mut out, results);
    queries_section(&mut out, results);
    if !results.traces.is_empty() {
        let _ = writeln!(
            out,
            "\n## Traces\n\nChrome traces of the demo's frame (summarise one with \
             `trace_summary FILE`):\n"
        );
        for (name, bytes) in &results.traces {
            let _ = writeln!(
                out,
                "- `{TRACES_DIR}/{name}`, {:.1} MB",
                *bytes as f64 / 1e6
            );
        }
    }
    steps_section(&mut out, results);
    if !results.problems.is_empty() {
        let _ = writeln!(out, "\nFiles that did not parse:\n");
        for problem in &results.problems {
            let _ = writeln!(out, "- {problem}");
        }
    }
    out
}
