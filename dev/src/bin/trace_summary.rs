//! `trace_summary TRACE.json [--skip-frames N] [--app-crate NAME]...`: the CPU profile of the
//! frame from a Chrome trace of a Bevy app (`--features profile`, `TRACE_CHROME=TRACE.json`),
//! as Markdown on stdout: every system's mean time per frame by world (main, render) and group
//! (bevy_ocean, bevy_egui, the app, Bevy, other), the totals, the schedules. See
//! `bevy_ocean_dev::trace`. Bad arguments or an unreadable trace: one line on stderr, exit
//! code 2.

use std::process::ExitCode;

use bevy_ocean_dev::trace::{parse_args, read_trace};

fn main() -> ExitCode {
    let options = match parse_args(std::env::args().skip(1)) {
        Ok(options) => options,
        Err(message) => {
            eprintln!("trace_summary: {message}");
            return ExitCode::from(2);
        }
    };
    let file = match std::fs::File::open(&options.path) {
        Ok(file) => file,
        Err(e) => {
            eprintln!("trace_summary: {}: {e}", options.path.display());
            return ExitCode::from(2);
        }
    };
    match read_trace(file, options.skip_frames, &options.app_crates) {
        Ok(profile) => {
            print!("{}", profile.markdown(&options.path.display().to_string()));
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("trace_summary: {}: {message}", options.path.display());
            ExitCode::from(2)
        }
    }
}
