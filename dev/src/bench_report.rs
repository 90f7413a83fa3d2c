//! The GPU bench's report as tables of text (no GPU): its CSV read back by column name (older
//! runs' files too: a missing column reads as empty), the cuFFT anchor of `benches/cufft.py`
//! merged into it, and the Markdown report (ceilings, the fixed cost per dispatch, the two
//! measuring methods side by side with notes on their difference, cuFFT).
//!
//! Used by `benches/gpu` (after a run, or `--report CSV` on an earlier run's file) and tested in
//! `tests/gpu/bench_report.rs`.
//!
//! CSV: comma-separated, one header line; fields are not quoted by the bench (configuration
//! names hold no comma); a field in double quotes is read without them.

use std::fmt::Write as _;

/// A CSV table: a header and rows of text fields, addressed by column name.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<String>>,
}

fn unquote(field: &str) -> String {
    let field = field.trim();
    match field.strip_prefix('"').and_then(|f| f.strip_suffix('"')) {
        Some(inner) => inner.replace("\"\"", "\""),
        None => field.to_string(),
    }
}

impl Table {
    /// Parses CSV text. Blank lines are skipped; a row shorter than the header is padded with
    /// empty fields, a longer one is an error.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text
            .lines()
            .map(|l| l.trim_end_matches('\r'))
            .filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or("empty CSV: no header")?
            .split(',')
            .map(unquote)
            .collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let mut row: Vec<String> = line.split(',').map(unquote).collect();
            if row.len() > header.len() {
                return Err(format!(
                    "CSV line {}: {} fields, the header has {}",
                    i + 2,
                    row.len(),
                    header.len()
                ));
            }
            row.resize(header.len(), String::new());
            rows.push(row);
        }
        Ok(Self { header, rows })
    }

    /// The CSV text (header, then one line per row).
    pub fn to_csv(&self) -> String {
        let mut out = self.header.join(",");
        out.push('\n');
        for row in &self.rows {
            out.push_str(&row.join(","));
            out.push('\n');
        }
        out
    }

    /// Index of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// A field; `None` where the column is missing or the field empty.
    pub fn get(&self, row: usize, name: &str) -> Option<&str> {
        let value = self.rows.get(row)?.get(self.column(name)?)?.as_str();
        (!value.is_empty()).then_some(value)
    }

    /// A field as a finite number; `None` where it is missing, not a number, NaN or infinite.
    pub fn number(&self, row: usize, name: &str) -> Option<f64> {
        self.get(row, name)?
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
    }

    /// Sets a field, appending the column (empty in every other row) when it is missing.
    pub fn set(&mut self, row: usize, name: &str, value: String) {
        let column = self.column(name).unwrap_or_else(|| {
            self.header.push(name.to_string());
            for r in &mut self.rows {
                r.push(String::new());
            }
            self.header.len() - 1
        });
        self.rows[row][column] = value;
    }
}

/// One row of `benches/cufft.py`'s CSV: `cupy.fft.ifft2` of a complex64 batch (C·F, N, N).
#[derive(Clone, Debug, PartialEq)]
pub struct CufftTime {
    /// The bench configuration it stands for, e.g. `4x512² all+foam`.
    pub config: String,
    /// N.
    pub n: u32,
    /// Cascades C.
    pub cascades: u32,
    /// Packed complex fields per cascade F.
    pub fields: u32,
    /// Bytes of the batch (C·F·N²·8).
    pub bytes: f64,
    /// Median GPU time of one inverse 2D FFT of the batch, µs.
    pub median_us: f64,
    /// Its 95th percentile, µs.
    pub p95_us: f64,
    /// Read + write of the batch at the median time, GB/s.
    pub gbps: f64,
    /// A device-to-device copy of the same bytes, median µs, where measured.
    pub copy_us: Option<f64>,
}

/// Parses the CSV of `benches/cufft.py`.
pub fn parse_cufft(text: &str) -> Result<Vec<CufftTime>, String> {
    let table = Table::parse(text)?;
    for column in ["config", "n", "cascades", "fields", "median_us"] {
        if table.column(column).is_none() {
            return Err(format!("cuFFT CSV: no column {column:?}"));
        }
    }
    (0..table.rows.len())
        .map(|r| {
            let whole = |name: &str| -> Result<u32, String> {
                table
                    .get(r, name)
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| format!("cuFFT CSV row {}: {name} is not a whole number", r + 1))
            };
            let median_us = table
                .number(r, "median_us")
                .ok_or_else(|| format!("cuFFT CSV row {}: no median_us", r + 1))?;
            Ok(CufftTime {
                config: table.get(r, "config").unwrap_or_default().to_string(),
                n: whole("n")?,
                cascades: whole("cascades")?,
                fields: whole("fields")?,
                bytes: table.number(r, "bytes").unwrap_or(f64::NAN),
                median_us,
                p95_us: table.number(r, "p95_us").unwrap_or(f64::NAN),
                gbps: table.number(r, "gbps").unwrap_or(f64::NAN),
                copy_us: table.number(r, "copy_median_us"),
            })
        })
        .collect()
}

/// The bench row's FFT time, µs: its two FFT passes (Stockham rows, with the spectrum's
/// evolution, and columns; or the radix-2 baseline's evolution and butterflies).
pub fn fft_us(table: &Table, row: usize) -> Option<f64> {
    Some(table.number(row, "pass1_us")? + table.number(row, "pass2_us")?)
}

/// The bench row's best time per step, µs: method 2 where measured, else method 1, else the
/// per-pass step time of older files.
pub fn step_time_us(table: &Table, row: usize) -> Option<f64> {
    table
        .number(row, "method2_us")
        .or_else(|| table.number(row, "method1_us"))
        .or_else(|| table.number(row, "step_us"))
}

/// Adds the cuFFT columns to the bench's rows: `cufft_config`, `cufft_us`, `cufft_p95_us`,
/// `cufft_gbps`, `cufft_copy_us`, `fft_us`, `fft_over_cufft` (our two FFT passes against the
/// transform alone) and `step_over_cufft` (our whole step). A row matches the cuFFT row of the
/// same configuration name, else the one of its work: the same N, updated cascades and packed
/// fields (so round-robin, radix-2 and quality-level rows find the batch they transform).
/// Returns how many rows matched.
pub fn merge_cufft(table: &mut Table, cufft: &[CufftTime]) -> usize {
    let mut matched = 0;
    for r in 0..table.rows.len() {
        let name = table.get(r, "config").unwrap_or_default().to_string();
        let whole = |name: &str| table.number(r, name).map(|v| v as u32);
        let work = (
            whole("n"),
            whole("updated_cascades").or_else(|| whole("cascades")),
            whole("packed_fields"),
        );
        let found = cufft.iter().find(|c| c.config == name).or_else(|| {
            cufft
                .iter()
                .find(|c| (Some(c.n), Some(c.cascades), Some(c.fields)) == work && work.0.is_some())
        });
        let Some(found) = found else { continue };
        matched += 1;
        let fft = fft_us(table, r);
        let step = step_time_us(table, r);
        let number =
            |v: Option<f64>, digits: usize| v.map_or(String::new(), |v| format!("{v:.digits$}"));
        table.set(r, "cufft_config", found.config.clone());
        table.set(r, "cufft_us", number(Some(found.median_us), 2));
        table.set(
            r,
            "cufft_p95_us",
            number(Some(found.p95_us).filter(|v| v.is_finite()), 2),
        );
        table.set(
            r,
            "cufft_gbps",
            number(Some(found.gbps).filter(|v| v.is_finite()), 1),
        );
        table.set(r, "cufft_copy_us", number(found.copy_us, 2));
        table.set(r, "fft_us", number(fft, 2));
        table.set(
            r,
            "fft_over_cufft",
            number(fft.map(|f| f / found.median_us), 3),
        );
        table.set(
            r,
            "step_over_cufft",
            number(step.map(|s| s / found.median_us), 3),
        );
    }
    matched
}

fn median(mut values: Vec<f64>) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    Some(values[values.len() / 2])
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |v| format!("{v:.digits$}"))
}

/// The ceilings block: every column of the ceilings CSV, then what the fixed costs per dispatch
/// say about a pass.
fn ceilings_block(out: &mut String, ceilings: &Table) {
    let _ = writeln!(out, "## Ceilings\n");
    let _ = writeln!(out, "| ceiling | value |\n| --- | --- |");
    for (i, name) in ceilings.header.iter().enumerate() {
        let value = ceilings.rows.first().map_or("", |r| r[i].as_str());
        let _ = writeln!(
            out,
            "| {name} | {} |",
            if value.is_empty() { "–" } else { value }
        );
    }
    let d = |name: &str| ceilings.number(0, name);
    let (Some(one), Some(barrier), Some(chain), Some(timed)) = (
        d("dispatch_one_pass_us"),
        d("dispatch_one_pass_chain_us"),
        d("dispatch_pass_chain_us"),
        d("dispatch_pass_timestamps_us"),
    ) else {
        return;
    };
    let k = d("dispatch_count").map_or(String::new(), |k| format!(" (K = {k:.0})"));
    let _ = writeln!(
        out,
        "\nFixed cost per dispatch{k}: (1) alone {one:.2} µs; (1b) with a barrier to the previous \
         one, same pass, {barrier:.2} µs (+{:.2}: the barrier); (2) each in its own pass, a \
         dependent chain as a step records it, {chain:.2} µs (+{:.2}: the pass boundary); (3) with \
         per-pass timestamps {timed:.2} µs (+{:.2}: the timestamps){}.",
        barrier - one,
        chain - barrier,
        timed - chain,
        d("dispatch_pass_statistics_us").map_or_else(
            || "; (4) no pipeline-statistics queries on this adapter".into(),
            |s| format!(
                "; (4) with a pipeline-statistics query per pass as well {s:.2} µs (+{:.2}: the query)",
                s - timed
            )
        ),
    );
}

/// Notes on the difference between the two methods, from the rows' own numbers.
fn method_notes(out: &mut String, table: &Table, ceilings: Option<&Table>) {
    let rows = 0..table.rows.len();
    let wall = table.get(0, "method_basis") == Some("wall");
    let ratios: Vec<f64> = rows
        .clone()
        .filter_map(|r| table.number(r, "method_ratio"))
        .collect();
    let flagged: Vec<&str> = rows
        .clone()
        .filter(|&r| table.get(r, "method_differs") == Some("true"))
        .filter_map(|r| table.get(r, "config"))
        .collect();
    let _ = writeln!(out, "\n### Why the methods differ\n");
    let Some(ratio) = median(ratios.clone()) else {
        let _ = writeln!(
            out,
            "- Method 2 was not run (`--repeat 0`), or no row has both times."
        );
        return;
    };
    let _ = writeln!(
        out,
        "- Method 1 / method 2: median {ratio:.2} over {} rows (range {:.2}–{:.2}); {} of them \
         differ by more than 10 %{}.",
        ratios.len(),
        ratios.iter().copied().fold(f64::MAX, f64::min),
        ratios.iter().copied().fold(f64::MIN, f64::max),
        flagged.len(),
        if flagged.is_empty() || flagged.len() == ratios.len() {
            String::new()
        } else {
            format!(" ({})", flagged.join(", "))
        }
    );
    if wall {
        let fixed: Vec<f64> = rows
            .clone()
            .filter_map(|r| Some(table.number(r, "method1_us")? - table.number(r, "method2_us")?))
            .collect();
        let _ = writeln!(
            out,
            "- This adapter's timestamps do not measure its work (a software rasteriser runs the \
             commands at submission), so both methods are wall clock here: method 1 is the wall \
             time of a frame with one step (Bevy's update, extraction, recording, submission and \
             the wait), method 2 the marginal wall time of a step, (frame with K steps − frame \
             with one) / (K − 1). Their difference, median {:.0} µs, is the frame's fixed cost, \
             not the step's; on a GPU it would be CPU time overlapping the GPU's.",
            median(fixed).unwrap_or(f64::NAN)
        );
        return;
    }
    // Per-pass queries: the step's span with and without the per-pass spans, both loaded.
    let per_passes: Vec<f64> = rows
        .clone()
        .filter_map(|r| {
            let passes = table.number(r, "passes")?;
            Some(
                (table.number(r, "step_span_us")? - table.number(r, "step_only_span_us")?) / passes,
            )
        })
        .collect();
    if let Some(per_pass) = median(per_passes.clone()) {
        let predicted = ceilings.and_then(|c| {
            let timed = c
                .number(0, "dispatch_pass_statistics_us")
                .or_else(|| c.number(0, "dispatch_pass_timestamps_us"))?;
            Some(timed - c.number(0, "dispatch_pass_chain_us")?)
        });
        let _ = writeln!(
            out,
            "- Per-pass query overhead: the step's span with per-pass spans minus without (both \
             loaded, one step per frame) is {per_pass:.1} µs per pass (median over {} rows){}.",
            per_passes.len(),
            predicted.map_or(String::new(), |p| format!(
                "; the dispatch chain of the ceilings predicts {p:.1} µs per pass from its \
                 timestamps and statistics queries alone"
            ))
        );
    }
    // Load overlap and clocks: one loaded step against K back to back without load.
    let loads: Vec<f64> = rows
        .clone()
        .filter_map(|r| {
            Some(table.number(r, "step_only_span_us")? / table.number(r, "method2_us")?)
        })
        .collect();
    if let Some(load) = median(loads.clone()) {
        let reading = if load > 1.1 {
            "a step timed alone under the load takes longer than one of K back to back: the \
             load's last copy still running when the step's first timestamp is written (it \
             overlaps the timed work), and the launch latency of the step's first pass, which \
             back-to-back steps hide behind the previous step"
        } else if load < 0.9 {
            "K steps back to back without the load run slower than one loaded step: the clocks \
             fall without the load (the frame's CPU work leaves the GPU idle between the bursts), \
             so method 2 should be read with a longer burst (`--repeat-ms`)"
        } else {
            "the load, its overlap and the clocks change the step's time by less than 10 %"
        };
        let _ = writeln!(
            out,
            "- Load overlap and clocks: the step span of one loaded step without per-pass spans \
             over method 2 (K steps in one submission, no load) is {load:.2} (median over {} \
             rows): {reading}.",
            loads.len()
        );
    }
    let _ = writeln!(
        out,
        "- Method 1's step is the sum of its pass spans: it leaves out the gaps between the \
         passes, which method 2's single span includes; method 2 includes the barrier between \
         the K steps (each reads what the previous one wrote), as a running game's frames do."
    );
}

/// The Markdown report: title, the ceilings block, the methods table (with cuFFT where merged)
/// and the notes on the methods' difference.
pub fn markdown(title: &str, table: &Table, ceilings: Option<&Table>) -> String {
    let mut out = format!("# {title}\n\n");
    if let Some(ceilings) = ceilings {
        ceilings_block(&mut out, ceilings);
        out.push('\n');
    }
    let wall = table.get(0, "method_basis") == Some("wall");
    let cufft = table.column("cufft_us").is_some();
    let _ = writeln!(
        out,
        "## Time per step, two methods\n\n\
         Method 1: the sum of the per-pass spans (`OceanPassTiming::PerPass`, Bevy's render \
         diagnostics), a 256 MiB compute copy queued ahead of every frame on hardware. Method 2: \
         `OceanStepRepeat(K)`, K steps in one submission inside the step's span \
         (`OceanPassTiming::Step`), no load; time per step = span / K. {}Times in µs; bandwidths \
         use one step's bytes and one step's time.\n",
        if wall {
            "On this adapter both are wall clock (see the notes). "
        } else {
            ""
        }
    );
    let mut header = vec![
        "configuration",
        "passes / dispatches",
        "method 1: step (p95)",
        "step span, passes timed",
        "step span, passes not timed",
        "K",
        "method 2: span / K",
        "method 1 / 2",
        "> 10 %",
    ];
    if cufft {
        header.extend(["our FFT passes", "cuFFT µs", "ours / cuFFT"]);
    }
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let _ = writeln!(out, "|{}", " --- |".repeat(header.len()));
    for r in 0..table.rows.len() {
        let n = |name: &str| table.number(r, name);
        let count = |name: &str| cell(n(name), 0);
        let mut cells = vec![
            table.get(r, "config").unwrap_or_default().to_string(),
            format!("{} / {}", count("passes"), count("dispatches")),
            // The p95 is the per-pass spans' (GPU basis only).
            match (n("method1_us").or(n("step_us")), n("step_p95_us")) {
                (m1, Some(p95)) if !wall => format!("{} ({p95:.1})", cell(m1, 1)),
                (m1, _) => cell(m1, 1),
            },
            cell(n("step_span_us"), 1),
            cell(n("step_only_span_us"), 1),
            count("repeat_k"),
            cell(n("method2_us"), 1),
            cell(n("method_ratio"), 2),
            if table.get(r, "method_differs") == Some("true") {
                "●".into()
            } else {
                String::new()
            },
        ];
        if cufft {
            cells.push(cell(fft_us(table, r), 1));
            cells.push(cell(n("cufft_us"), 1));
            cells.push(cell(n("fft_over_cufft"), 2));
        }
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    method_notes(&mut out, table, ceilings);
    if cufft {
        let _ = writeln!(
            out,
            "- cuFFT (`benches/cufft.py`): `cupy.fft.ifft2` of the complex64 batch (C·F, N, N) \
             that a step transforms, CUDA events, median of at least 200 runs; \"ours\" is the \
             two FFT passes (the row pass includes the spectrum's evolution); `step_over_cufft` \
             in the CSV compares the whole step. Rows match by name, else by N, updated cascades \
             and packed fields."
        );
    }
    out
}

/// The ceilings CSV beside a bench CSV: `X.csv` → `X_ceilings.csv`.
pub fn ceilings_path(bench_csv: &std::path::Path) -> std::path::PathBuf {
    let stem = bench_csv
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    bench_csv.with_file_name(format!("{stem}_ceilings.csv"))
}
