//! The files of a run: takes the bench CSV (`report::csv`), the ceilings and the ocean's CPU
//! cost, and an optional cuFFT CSV (`benches/cufft.py`), and writes `gpu_bench.csv`,
//! `gpu_bench_ceilings.csv` and `gpu_bench.md` (`bevy_ocean_dev::bench_report`); with
//! `--report`, the same files from an earlier run's CSVs, without a GPU.

use std::{path::Path, process::ExitCode};

use bevy_ocean_dev::{
    bench_report::{self, Table},
    ceilings::{Ceilings, DISPATCH_COST_COLUMNS},
};

use crate::args::Options;

/// The ceilings CSV: the device, the bandwidths, the empty dispatch, the fixed costs per
/// dispatch (`DispatchCosts`) and the ocean's CPU cost (`cpu_ms`: with the ocean, without, ms).
pub(crate) fn ceilings_csv(
    info: &wgpu::AdapterInfo,
    ceilings: &Ceilings,
    cpu_ms: (f64, f64),
) -> String {
    let (with_ocean, without) = cpu_ms;
    let optional =
        |v: Option<f64>, digits: usize| v.map_or(String::new(), |v| format!("{v:.digits$}"));
    let costs = ceilings.dispatch_costs;
    let mut header = String::from(
        "device,driver,copy_bytes,buffer_copy_gbps,compute_copy_gbps,empty_dispatch_us,cpu_ms_with_ocean,cpu_ms_without,dispatch_count",
    );
    let mut values = format!(
        "{},{} {},{},{:.1},{},{},{with_ocean:.4},{without:.4},{}",
        info.name.replace(',', " "),
        info.driver.replace(',', " "),
        info.driver_info.replace(',', " "),
        ceilings.bytes,
        ceilings.copy_gbps,
        optional(ceilings.kernel_copy_gbps, 1),
        optional(ceilings.empty_dispatch_us, 2),
        costs.map_or(String::new(), |c| c.dispatches.to_string()),
    );
    let columns = costs.map(|c| c.columns());
    for (i, name) in DISPATCH_COST_COLUMNS.iter().enumerate() {
        header.push(',');
        header.push_str(name);
        values.push(',');
        values.push_str(&optional(columns.and_then(|c| c[i].2), 3));
    }
    header.push_str(",dispatch_timestamps_inside_passes");
    values.push(',');
    values.push_str(&costs.map_or(String::new(), |c| c.timestamps_inside_passes.to_string()));
    format!("{header}\n{values}\n")
}

/// Merges the cuFFT CSV (if any) into the bench CSV and writes `gpu_bench.csv`,
/// `gpu_bench_ceilings.csv` and `gpu_bench.md` into `out`.
pub(crate) fn write_report(
    out: &Path,
    title: &str,
    bench_csv: &str,
    ceilings: &str,
    cufft: Option<&Path>,
) -> Result<(), String> {
    let mut table = Table::parse(bench_csv).map_err(|e| format!("bench CSV: {e}"))?;
    let ceilings = Table::parse(ceilings).map_err(|e| format!("ceilings CSV: {e}"))?;
    if let Some(path) = cufft {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let times =
            bench_report::parse_cufft(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let matched = bench_report::merge_cufft(&mut table, &times);
        println!(
            "cuFFT: {} timings from {}, {matched} of {} rows matched",
            times.len(),
            path.display(),
            table.rows.len()
        );
    }
    let markdown = bench_report::markdown(title, &table, Some(&ceilings));
    for (name, text) in [
        ("gpu_bench.csv", table.to_csv()),
        ("gpu_bench_ceilings.csv", ceilings.to_csv()),
        ("gpu_bench.md", markdown),
    ] {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// `--report CSV`: the report of an earlier run's CSV (and its `_ceilings.csv` beside it),
/// with `--cufft`, without a GPU.
pub(crate) fn rewrite_report(csv_path: &Path, options: &Options) -> ExitCode {
    let read = |path: &Path| {
        std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
    };
    let result = read(csv_path).and_then(|bench| {
        let ceilings_path = bench_report::ceilings_path(csv_path);
        let ceilings = read(&ceilings_path).unwrap_or_else(|_| "ceilings\n".into());
        let title = format!("bevy_ocean GPU simulation — {}", csv_path.display());
        write_report(
            &options.out,
            &title,
            &bench,
            &ceilings,
            options.cufft.as_deref(),
        )
    });
    match result {
        Ok(()) => {
            println!(
                "wrote gpu_bench.csv, gpu_bench_ceilings.csv, gpu_bench.md to {}",
                options.out.display()
            );
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("gpu bench: {message}");
            ExitCode::FAILURE
        }
    }
}
