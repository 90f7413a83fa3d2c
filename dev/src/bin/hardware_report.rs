//! `hardware_report RESULTS_DIR > report.md`: the Markdown report of a hardware run, from the
//! results folder `benches/hardware_run.sh` writes (its OUT_DIR): the device, the targets
//! against the measurements, the bench's rows, the demo's frame times, the CPU wave queries and
//! the steps. See `bevy_ocean_dev::hardware_report`. A bad command line: one line on stderr,
//! exit code 2; missing results are "not measured" in the report, not errors.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match bevy_ocean_dev::hardware_report::cli(&args) {
        Ok(report) => {
            print!("{report}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("hardware_report: {message}");
            ExitCode::from(2)
        }
    }
}
