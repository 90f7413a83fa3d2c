//! A CPU profile of the frame from a Chrome trace written by Bevy (`trace_chrome`): which
//! systems run each frame, in which world, and how long they take.
//!
//! Takes the JSON a Bevy app built with the `trace_chrome` feature writes to the path in
//! `TRACE_CHROME` when it exits (the crate's `profile` feature turns it on) and produces
//! [`Profile`]: per system and world the mean CPU time per frame, grouped by crate
//! ([`Group`]), the totals per world and group, the frame's wall time and the schedules' wall
//! times, as Markdown ([`Profile::markdown`]). `trace_summary` (`src/bin/trace_summary.rs`) is
//! its command line.
//!
//! The spans it reads (bevy_app, bevy_ecs and bevy_render 0.19):
//!
//! - `update`: one `App::update`, a frame (else `main app`, if the trace has no `update`);
//!   spans without fields are written with a colon (`update: `), which is ignored;
//! - `main app`: the main world's schedules;
//! - `sub app: name=RenderApp` and `schedule: name=ExtractSchedule`: the render world, the
//!   extraction included (in a headless app without pipelined rendering both run inside
//!   `update`, after `main app`; with pipelined rendering the render app runs on its own thread
//!   while the main world runs the next frame, and the extraction on the main thread);
//! - `system: name="…"`: one run of a system; `system_commands: name="…"`: its commands being
//!   applied (at a sync point or at the end of its schedule);
//! - `schedule: name=…`: one run of a schedule (they nest: `Main` holds `Update`).
//!
//! A system span belongs to the world whose span encloses it on the same thread; a system a
//! worker thread ran belongs to the world whose window (in time) holds it, and where the
//! windows of both worlds hold it (pipelined rendering) to the world the same system ran in
//! elsewhere in the trace. A system's time is its self time plus the self time of its
//! commands; the spans of systems, commands and schedules nested in a span on its thread are
//! not its own time (an exclusive system that runs a schedule, such as egui's context pass
//! loop or the render graph's, is charged only for its own work, and the schedule's systems,
//! on whatever thread, for theirs), so nothing counts twice. Threads run in parallel: sums are
//! CPU time, not wall time.
//!
//! Files: `mod.rs` (the worlds, the groups by crate, the command line and [`read_trace`], which
//! takes the trace and produces the [`Profile`]), `reader.rs` (takes the trace's events and
//! produces spans: frames, the worlds' windows, systems, commands and schedules with their self
//! times), `summary.rs` (takes the spans and produces the [`Profile`] and its Markdown),
//! `tests.rs` (synthetic traces: headless and pipelined frames, nesting, colours, documents,
//! errors, groups, arguments).

use std::io::Read;

mod reader;
mod summary;
#[cfg(test)]
mod tests;

use reader::Reader;
pub use summary::{Profile, ScheduleRow, SystemRow};

/// The world a span ran in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum World {
    /// The main world (`main app`).
    Main,
    /// The render world (`sub app: name=RenderApp`, the extraction included).
    Render,
    /// Both worlds' windows hold it and the trace does not say which (pipelined rendering, a
    /// system seen nowhere else).
    Unknown,
}

impl World {
    /// Its name in the tables.
    fn label(self) -> &'static str {
        match self {
            World::Main => "main",
            World::Render => "render",
            World::Unknown => "unassigned",
        }
    }
}

/// Who a system belongs to, by the crate in its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Group {
    /// `bevy_ocean::…`, and Bevy's generic systems run for bevy_ocean's types (e.g.
    /// `bevy_render::…::extract_resource<bevy_ocean::…>`, the material's prepare systems).
    Ocean,
    /// `bevy_egui::…` and `egui::…`.
    Egui,
    /// The application's crate (the example, `demo` unless told otherwise).
    App,
    /// `bevy::…`, `bevy_*::…`.
    Bevy,
    /// Anything else.
    Other,
}

impl Group {
    /// Every group, in the order of the tables.
    pub const ALL: [Group; 5] = [
        Group::Ocean,
        Group::Egui,
        Group::App,
        Group::Bevy,
        Group::Other,
    ];

    /// Its name in the tables.
    fn label(self) -> &'static str {
        match self {
            Group::Ocean => "bevy_ocean",
            Group::Egui => "bevy_egui",
            Group::App => "app",
            Group::Bevy => "Bevy",
            Group::Other => "other",
        }
    }
}

/// Whether `name` contains the path `krate::…` as a whole crate name (not `my_krate::`).
fn mentions_crate(name: &str, krate: &str) -> bool {
    let pattern = format!("{krate}::");
    name.match_indices(&pattern).any(|(at, _)| {
        name[..at]
            .chars()
            .next_back()
            .is_none_or(|c| !(c.is_alphanumeric() || c == '_'))
    })
}

/// The group of system `name`; `app_crates` are the application's crate names.
pub fn group_of(name: &str, app_crates: &[String]) -> Group {
    if mentions_crate(name, "bevy_ocean") {
        return Group::Ocean;
    }
    let first = name
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .next()
        .unwrap_or_default();
    if first == "bevy_egui" || first == "egui" {
        Group::Egui
    } else if app_crates.iter().any(|c| c == first) {
        Group::App
    } else if first == "bevy" || first.starts_with("bevy_") {
        Group::Bevy
    } else {
        Group::Other
    }
}

/// The command line of `trace_summary`.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// The trace.
    pub path: std::path::PathBuf,
    /// Frames left out at the start (pipeline compilation, warm-up).
    pub skip_frames: usize,
    /// Crate names of the application's own systems (default `demo`).
    pub app_crates: Vec<String>,
}

/// The usage line.
pub const USAGE: &str = "usage: trace_summary TRACE.json [--skip-frames N] [--app-crate NAME]...";

/// Parses the arguments after the program name; errors are one line.
pub fn parse_args(mut args: impl Iterator<Item = String>) -> Result<Options, String> {
    let mut path = None;
    let mut skip_frames = 0;
    let mut app_crates = Vec::new();
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--skip-frames" => {
                let v = args.next().ok_or("--skip-frames needs a value")?;
                skip_frames = v
                    .parse()
                    .map_err(|_| format!("--skip-frames {v}: not a whole number"))?;
            }
            "--app-crate" => app_crates.push(args.next().ok_or("--app-crate needs a value")?),
            "-h" | "--help" => return Err(USAGE.into()),
            other if other.starts_with("--") => {
                return Err(format!("unknown argument {other} ({USAGE})"));
            }
            other => {
                if path.is_some() {
                    return Err(format!("a second trace {other} ({USAGE})"));
                }
                path = Some(std::path::PathBuf::from(other));
            }
        }
    }
    if app_crates.is_empty() {
        app_crates.push("demo".into());
    }
    Ok(Options {
        path: path.ok_or(format!("no trace given ({USAGE})"))?,
        skip_frames,
        app_crates,
    })
}

/// Reads a trace from `input`: line by line as Bevy writes it (one event per line, a file cut
/// short by a crash loses only its last line), else as one JSON document.
pub fn read_trace(
    input: impl Read,
    skip_frames: usize,
    app_crates: &[String],
) -> Result<Profile, String> {
    let reader = Reader::from_trace(input)?;
    summary::summarise(reader, skip_frames, app_crates)
}
