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

use std::{
    borrow::Cow,
    collections::HashMap,
    fmt::Write as _,
    io::{BufRead, Read},
};

use serde::Deserialize;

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

/// One event of the trace as written (other fields are ignored).
#[derive(Deserialize)]
struct RawEvent<'a> {
    #[serde(borrow)]
    ph: Cow<'a, str>,
    #[serde(default)]
    ts: Option<f64>,
    #[serde(default)]
    dur: Option<f64>,
    #[serde(default, borrow)]
    name: Option<Cow<'a, str>>,
    /// A number (a string in some writers).
    #[serde(default)]
    pid: Option<serde_json::Value>,
    #[serde(default)]
    tid: Option<serde_json::Value>,
}

/// A whole trace in one document: an array of events or an object with `traceEvents`.
#[derive(Deserialize)]
#[serde(untagged)]
enum Document<'a> {
    #[serde(borrow)]
    Events(Vec<RawEvent<'a>>),
    Object {
        #[serde(borrow, rename = "traceEvents")]
        trace_events: Vec<RawEvent<'a>>,
    },
}

/// What a span name means here.
#[derive(Clone, Debug, PartialEq)]
enum Kind {
    Frame,
    MainApp,
    RenderApp,
    /// `ExtractSchedule`: a schedule and a window of the render world.
    Extract(u32),
    System(u32),
    Commands(u32),
    Schedule(u32),
    Other,
}

/// `name` without ANSI escape sequences (the fields of spans are formatted by the log's fmt
/// layer, with colours when it has them).
fn strip_ansi(name: &str) -> Cow<'_, str> {
    if !name.contains('\u{1b}') {
        return Cow::Borrowed(name);
    }
    let mut out = String::with_capacity(name.len());
    let mut chars = name.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            // CSI: ESC [ parameters… final byte in @..~.
            if chars.next() == Some('[') {
                for c in chars.by_ref() {
                    if ('@'..='~').contains(&c) {
                        break;
                    }
                }
            }
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// The value of the `name` field of a span name such as `system: name="a::b"` or
/// `schedule: name=Main` (quotes removed).
fn field_name<'a>(name: &'a str, span: &str) -> Option<&'a str> {
    let rest = name.strip_prefix(span)?.strip_prefix(": name=")?;
    Some(
        rest.strip_prefix('"')
            .and_then(|r| r.strip_suffix('"'))
            .unwrap_or(rest),
    )
}

/// A span that is still open on a thread.
struct Open {
    name: u32,
    start: f64,
    /// The world of the nearest world span enclosing it on this thread (itself included).
    world: Option<World>,
    /// Durations of the system, commands and schedule spans nested in it (through other
    /// spans): not its own time.
    accounted_children: f64,
}

/// A closed system or commands span.
#[derive(Clone, Copy, Debug)]
struct SystemSpan {
    system: u32,
    commands: bool,
    start: f64,
    end: f64,
    self_time: f64,
    nested_world: Option<World>,
}

/// A closed schedule span.
#[derive(Clone, Copy, Debug)]
struct ScheduleSpan {
    schedule: u32,
    start: f64,
    end: f64,
    nested_world: Option<World>,
}

/// Reads a trace's events into spans.
#[derive(Default)]
struct Reader {
    names: HashMap<String, u32>,
    kinds: Vec<Kind>,
    /// System and schedule names (`Kind::System` etc. index it).
    labels: Vec<String>,
    label_ids: HashMap<String, u32>,
    stacks: HashMap<(Option<u64>, Option<u64>), Vec<Open>>,
    thread_keys: HashMap<String, u64>,
    frames: Vec<(f64, f64)>,
    main_apps: Vec<(f64, f64)>,
    render_windows: Vec<(f64, f64)>,
    systems: Vec<SystemSpan>,
    schedules: Vec<ScheduleSpan>,
    events: usize,
}

impl Reader {
    fn label(&mut self, label: &str) -> u32 {
        if let Some(&id) = self.label_ids.get(label) {
            return id;
        }
        let id = self.labels.len() as u32;
        self.labels.push(label.to_string());
        self.label_ids.insert(label.to_string(), id);
        id
    }

    fn name(&mut self, raw: &str) -> u32 {
        if let Some(&id) = self.names.get(raw) {
            return id;
        }
        let clean = strip_ansi(raw);
        // A span without fields is written `name: ` (its empty fields after the colon).
        let clean = clean.trim_end();
        let clean = clean.strip_suffix(':').unwrap_or(clean);
        let kind = match clean {
            "update" => Kind::Frame,
            "main app" => Kind::MainApp,
            "sub app: name=RenderApp" => Kind::RenderApp,
            "schedule: name=ExtractSchedule" => Kind::Extract(self.label("ExtractSchedule")),
            name => {
                if let Some(system) = field_name(name, "system") {
                    Kind::System(self.label(system))
                } else if let Some(system) = field_name(name, "system_commands") {
                    Kind::Commands(self.label(system))
                } else if let Some(schedule) = field_name(name, "schedule") {
                    Kind::Schedule(self.label(schedule))
                } else {
                    Kind::Other
                }
            }
        };
        let id = self.kinds.len() as u32;
        self.kinds.push(kind);
        self.names.insert(raw.to_string(), id);
        id
    }

    fn thread_key(&mut self, id: Option<&serde_json::Value>) -> Option<u64> {
        let id = id?;
        if let Some(n) = id.as_u64() {
            return Some(n);
        }
        let next = self.thread_keys.len() as u64 | (1 << 63);
        Some(*self.thread_keys.entry(id.to_string()).or_insert(next))
    }

    fn event(&mut self, event: &RawEvent) {
        self.events += 1;
        let (Some(ts), Some(name)) = (event.ts, event.name.as_deref()) else {
            return;
        };
        let key = (
            self.thread_key(event.pid.as_ref()),
            self.thread_key(event.tid.as_ref()),
        );
        match event.ph.as_ref() {
            "B" => {
                let name = self.name(name);
                let stack = self.stacks.entry(key).or_default();
                let world = match self.kinds[name as usize] {
                    Kind::MainApp => Some(World::Main),
                    Kind::RenderApp | Kind::Extract(_) => Some(World::Render),
                    _ => stack.last().and_then(|open| open.world),
                };
                stack.push(Open {
                    name,
                    start: ts,
                    world,
                    accounted_children: 0.0,
                });
            }
            "E" => {
                let name = self.name(name);
                let stack = self.stacks.entry(key).or_default();
                // The innermost open span of this name (spans on one thread nest).
                let Some(at) = stack.iter().rposition(|open| open.name == name) else {
                    return;
                };
                // Spans opened after it and never closed are dropped with it.
                stack.truncate(at + 1);
                let open = stack.pop().expect("found above");
                let parent = stack.last().map(|p| p.world);
                let accounted = self.close(&open, ts, parent.flatten());
                // A system's own time leaves out the systems, commands and schedules nested in
                // it (an exclusive system running a schedule is charged only for its own work:
                // the schedule's systems, on any thread, are charged to themselves).
                let passed_up = if accounted {
                    ts - open.start
                } else {
                    open.accounted_children
                };
                if let Some(parent) = self.stacks.get_mut(&key).and_then(|s| s.last_mut()) {
                    parent.accounted_children += passed_up;
                }
            }
            "X" => {
                // A complete span: no nesting is known, so it is its own self time.
                let Some(dur) = event.dur else {
                    return;
                };
                let name = self.name(name);
                let open = Open {
                    name,
                    start: ts,
                    world: match self.kinds[name as usize] {
                        Kind::MainApp => Some(World::Main),
                        Kind::RenderApp | Kind::Extract(_) => Some(World::Render),
                        _ => None,
                    },
                    accounted_children: 0.0,
                };
                self.close(&open, ts + dur, None);
            }
            _ => {}
        }
    }

    /// Records a closed span; returns whether it is a system, commands or schedule span (whose
    /// time is not that of the span enclosing it).
    fn close(&mut self, open: &Open, end: f64, parent_world: Option<World>) -> bool {
        let interval = (open.start, end);
        match self.kinds[open.name as usize] {
            Kind::Frame => self.frames.push(interval),
            Kind::MainApp => self.main_apps.push(interval),
            Kind::RenderApp => self.render_windows.push(interval),
            Kind::Extract(schedule) => {
                self.render_windows.push(interval);
                self.schedules.push(ScheduleSpan {
                    schedule,
                    start: open.start,
                    end,
                    nested_world: Some(World::Render),
                });
                return true;
            }
            Kind::System(system) | Kind::Commands(system) => {
                let commands = matches!(self.kinds[open.name as usize], Kind::Commands(_));
                self.systems.push(SystemSpan {
                    system,
                    commands,
                    start: open.start,
                    end,
                    self_time: (end - open.start - open.accounted_children).max(0.0),
                    nested_world: open.world.or(parent_world),
                });
                return true;
            }
            Kind::Schedule(schedule) => {
                self.schedules.push(ScheduleSpan {
                    schedule,
                    start: open.start,
                    end,
                    nested_world: open.world.or(parent_world),
                });
                return true;
            }
            Kind::Other => {}
        }
        false
    }
}

/// Sorted, merged intervals: whether one holds a given interval.
struct Windows(Vec<(f64, f64)>);

impl Windows {
    fn new(mut intervals: Vec<(f64, f64)>) -> Self {
        intervals.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut merged: Vec<(f64, f64)> = Vec::with_capacity(intervals.len());
        for (start, end) in intervals {
            match merged.last_mut() {
                Some(last) if start <= last.1 => last.1 = last.1.max(end),
                _ => merged.push((start, end)),
            }
        }
        Self(merged)
    }

    fn holds(&self, start: f64, end: f64) -> bool {
        let i = self.0.partition_point(|w| w.0 <= start);
        i > 0 && end <= self.0[i - 1].1
    }

    /// Total length of the windows that start in `[from, to)`.
    fn length_in(&self, from: f64, to: f64) -> f64 {
        self.0
            .iter()
            .filter(|w| w.0 >= from && w.0 < to)
            .map(|w| w.1 - w.0)
            .sum()
    }
}

/// One row of the system table.
#[derive(Clone, Debug, PartialEq)]
pub struct SystemRow {
    /// The world it ran in.
    pub world: World,
    /// Its group.
    pub group: Group,
    /// The system's name.
    pub name: String,
    /// Runs per counted frame.
    pub runs: f64,
    /// Mean self time of its runs per counted frame, ms.
    pub run_ms: f64,
    /// Median self time of one run, ms (a run the OS preempted is long; the median is not).
    pub median_run_ms: f64,
    /// Applications of its commands per counted frame.
    pub applies: f64,
    /// Mean self time of its commands per counted frame, ms.
    pub commands_ms: f64,
    /// Median self time of one application of its commands, ms.
    pub median_commands_ms: f64,
}

impl SystemRow {
    /// Run and commands, ms per frame.
    pub fn total_ms(&self) -> f64 {
        self.run_ms + self.commands_ms
    }

    /// Run and commands from the medians, ms per frame: robust to the runs a loaded machine
    /// preempts.
    pub fn typical_ms(&self) -> f64 {
        self.runs * self.median_run_ms + self.applies * self.median_commands_ms
    }
}

/// One row of the schedule table.
#[derive(Clone, Debug, PartialEq)]
pub struct ScheduleRow {
    /// The world it ran in.
    pub world: World,
    /// The schedule's label.
    pub name: String,
    /// Runs per counted frame.
    pub runs: f64,
    /// Mean wall time per counted frame, ms.
    pub wall_ms: f64,
}

/// The profile of a trace.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// Frames in the trace.
    pub frames: usize,
    /// Frames counted (after the skipped ones).
    pub counted: usize,
    /// Mean wall time of a counted frame (`update`), ms.
    pub frame_ms: f64,
    /// Mean wall time of the main world's schedules per counted frame (`main app`), ms.
    pub main_ms: f64,
    /// Mean wall time of the render world (extraction and render schedule) per counted frame,
    /// ms.
    pub render_ms: f64,
    /// The render world ran on a thread of its own (pipelined rendering).
    pub pipelined: bool,
    /// Every system that ran in the counted frames, by world, group and time (longest first).
    pub systems: Vec<SystemRow>,
    /// Every schedule that ran in the counted frames, by world and time.
    pub schedules: Vec<ScheduleRow>,
    /// Trace events read.
    pub events: usize,
}

/// Reads a trace from `input`: line by line as Bevy writes it (one event per line, a file cut
/// short by a crash loses only its last line), else as one JSON document.
pub fn read_trace(
    input: impl Read,
    skip_frames: usize,
    app_crates: &[String],
) -> Result<Profile, String> {
    let mut reader = Reader::default();
    let mut input = std::io::BufReader::with_capacity(1 << 20, input);
    let mut line = String::new();
    let mut line_number = 0;
    let mut bad_line: Option<usize> = None;
    let mut whole: Option<String> = None;
    loop {
        line.clear();
        let read = input
            .read_line(&mut line)
            .map_err(|e| format!("reading the trace: {e}"))?;
        if read == 0 {
            break;
        }
        line_number += 1;
        if let Some(bad) = bad_line {
            return Err(format!("line {bad}: not a trace event"));
        }
        let entry = line
            .trim()
            .trim_start_matches('[')
            .trim_end_matches(']')
            .trim_end_matches(',')
            .trim();
        if entry.is_empty() {
            continue;
        }
        match serde_json::from_str::<RawEvent>(entry) {
            Ok(event) => reader.event(&event),
            Err(_) if reader.events == 0 => {
                // Not one event per line: the whole document at once.
                let mut rest = std::mem::take(&mut line);
                input
                    .read_to_string(&mut rest)
                    .map_err(|e| format!("reading the trace: {e}"))?;
                whole = Some(rest);
                break;
            }
            // Tolerated as the very last line only (a trace cut short).
            Err(_) => bad_line = Some(line_number),
        }
    }
    if let Some(text) = whole {
        let document: Document = serde_json::from_str(&text)
            .map_err(|e| format!("not a Chrome trace (JSON array of events): {e}"))?;
        let events = match document {
            Document::Events(events)
            | Document::Object {
                trace_events: events,
            } => events,
        };
        for event in &events {
            reader.event(event);
        }
    }
    if let Some(bad) = bad_line {
        eprintln!("trace_summary: line {bad} is cut short (ignored): the app did not exit cleanly");
    }
    summarise(reader, skip_frames, app_crates)
}

fn summarise(reader: Reader, skip_frames: usize, app_crates: &[String]) -> Result<Profile, String> {
    let mut frames = if reader.frames.is_empty() {
        reader.main_apps.clone()
    } else {
        reader.frames.clone()
    };
    if frames.is_empty() {
        return Err(format!(
            "no frames ('update' or 'main app' spans) in {} events: was the app built with \
             Bevy's trace_chrome feature (bevy_ocean's `profile`)?",
            reader.events
        ));
    }
    frames.sort_by(|a, b| a.0.total_cmp(&b.0));
    if skip_frames >= frames.len() {
        return Err(format!(
            "the trace has {} frames: --skip-frames {skip_frames} leaves none",
            frames.len()
        ));
    }
    let counted = frames.len() - skip_frames;
    let from = frames[skip_frames].0;
    let starts: Vec<f64> = frames.iter().map(|f| f.0).collect();
    let in_counted_frame = |t: f64| starts.partition_point(|&s| s <= t) > skip_frames;

    let main = Windows::new(reader.main_apps.clone());
    let render = Windows::new(reader.render_windows.clone());
    // Pipelined: some render window overlaps a main window in time.
    let pipelined = render.0.iter().any(|r| {
        let i = main.0.partition_point(|m| m.0 < r.1);
        i > 0 && main.0[i - 1].1 > r.0
    });
    let world_of = |nested: Option<World>, start: f64, end: f64| -> Option<World> {
        if nested.is_some() {
            return nested;
        }
        match (main.holds(start, end), render.holds(start, end)) {
            (true, false) => Some(World::Main),
            (false, true) => Some(World::Render),
            (true, true) => Some(World::Unknown),
            (false, false) => None,
        }
    };

    // Systems a worker ran while both worlds were running: the world the same system ran in
    // elsewhere.
    let mut seen: HashMap<u32, [usize; 2]> = HashMap::new();
    let mut assigned: Vec<(SystemSpan, World)> = Vec::with_capacity(reader.systems.len());
    for span in &reader.systems {
        let Some(world) = world_of(span.nested_world, span.start, span.end) else {
            continue;
        };
        match world {
            World::Main => seen.entry(span.system).or_default()[0] += 1,
            World::Render => seen.entry(span.system).or_default()[1] += 1,
            World::Unknown => {}
        }
        assigned.push((*span, world));
    }
    // Per world and system: the self time of every run, and of every application of its
    // commands.
    let mut totals: HashMap<(World, u32), (Vec<f64>, Vec<f64>)> = HashMap::new();
    for (span, world) in assigned {
        if !in_counted_frame(span.start) {
            continue;
        }
        let world = match (world, seen.get(&span.system)) {
            (World::Unknown, Some([m, r])) if m > r => World::Main,
            (World::Unknown, Some([m, r])) if r > m => World::Render,
            (world, _) => world,
        };
        let entry = totals.entry((world, span.system)).or_default();
        if span.commands {
            entry.1.push(span.self_time);
        } else {
            entry.0.push(span.self_time);
        }
    }
    let per_frame = |us: f64| us / 1000.0 / counted as f64;
    let mut systems: Vec<SystemRow> = totals
        .into_iter()
        .map(|((world, system), (mut runs, mut commands))| {
            let name = reader.labels[system as usize].clone();
            let sum = |times: &[f64]| times.iter().fold(0.0, |sum, us| sum + us);
            let median = |times: &mut Vec<f64>| {
                times.sort_by(f64::total_cmp);
                let n = times.len();
                match n {
                    0 => 0.0,
                    _ if n % 2 == 1 => times[n / 2] / 1000.0,
                    _ => (times[n / 2 - 1] + times[n / 2]) / 2000.0,
                }
            };
            SystemRow {
                world,
                group: group_of(&name, app_crates),
                runs: runs.len() as f64 / counted as f64,
                run_ms: per_frame(sum(&runs)),
                median_run_ms: median(&mut runs),
                applies: commands.len() as f64 / counted as f64,
                commands_ms: per_frame(sum(&commands)),
                median_commands_ms: median(&mut commands),
                name,
            }
        })
        .collect();
    systems.sort_by(|a, b| {
        (a.world, a.group)
            .cmp(&(b.world, b.group))
            .then(b.total_ms().total_cmp(&a.total_ms()))
            .then(a.name.cmp(&b.name))
    });

    let mut schedule_totals: HashMap<(World, u32), (usize, f64)> = HashMap::new();
    for span in &reader.schedules {
        if !in_counted_frame(span.start) {
            continue;
        }
        let world = world_of(span.nested_world, span.start, span.end).unwrap_or(World::Unknown);
        let entry = schedule_totals.entry((world, span.schedule)).or_default();
        entry.0 += 1;
        entry.1 += span.end - span.start;
    }
    let mut schedules: Vec<ScheduleRow> = schedule_totals
        .into_iter()
        .map(|((world, schedule), (runs, wall))| ScheduleRow {
            world,
            name: reader.labels[schedule as usize].clone(),
            runs: runs as f64 / counted as f64,
            wall_ms: per_frame(wall),
        })
        .collect();
    schedules.sort_by(|a, b| {
        a.world
            .cmp(&b.world)
            .then(b.wall_ms.total_cmp(&a.wall_ms))
            .then(a.name.cmp(&b.name))
    });

    let frame_us: f64 = frames[skip_frames..].iter().map(|f| f.1 - f.0).sum();
    let main_apps = Windows::new(reader.main_apps.clone());
    let render_apps = Windows::new(reader.render_windows.clone());
    Ok(Profile {
        frames: frames.len(),
        counted,
        frame_ms: per_frame(frame_us),
        main_ms: per_frame(main_apps.length_in(from, f64::INFINITY)),
        render_ms: per_frame(render_apps.length_in(from, f64::INFINITY)),
        pipelined,
        systems,
        schedules,
        events: reader.events,
    })
}

impl Profile {
    /// The sum of the systems' times of `world` (all worlds: None) and `group` (all: None), ms
    /// per frame, and how many systems.
    pub fn total(&self, world: Option<World>, group: Option<Group>) -> (f64, usize) {
        let (ms, _, n) = self.totals(world, group);
        (ms, n)
    }

    /// [`Self::total`] with the sum of [`SystemRow::typical_ms`] beside it.
    pub fn totals(&self, world: Option<World>, group: Option<Group>) -> (f64, f64, usize) {
        let rows = self
            .systems
            .iter()
            .filter(|r| world.is_none_or(|w| r.world == w) && group.is_none_or(|g| r.group == g));
        rows.fold((0.0, 0.0, 0), |(ms, typical, n), r| {
            (ms + r.total_ms(), typical + r.typical_ms(), n + 1)
        })
    }

    /// The profile as Markdown: the frame, the totals per world and group, every system, the
    /// schedules.
    pub fn markdown(&self, title: &str) -> String {
        let mut out = String::new();
        let skipped = self.frames - self.counted;
        let _ = writeln!(out, "## CPU profile of the frame: {title}\n");
        let _ = writeln!(
            out,
            "{} frames, {} counted (the first {skipped} skipped). Wall time per frame: {:.3} ms \
             (`update`); main world {:.3} ms (`main app`); render world {:.3} ms (extraction and \
             render schedule, {}).\n",
            self.frames,
            self.counted,
            self.frame_ms,
            self.main_ms,
            self.render_ms,
            if self.pipelined {
                "on its own thread: pipelined rendering"
            } else {
                "inside the frame, after the main world"
            },
        );
        let _ = writeln!(
            out,
            "Systems: mean CPU time per frame, ms: each run's self time (the systems, commands \
             and schedules nested in it subtracted) plus its commands (`system_commands`). \
             Typical: the same from the median run and the median application of its commands \
             (a run the OS preempts counts its wait in the mean, not in the median). Systems run \
             on several threads at once: the sums are CPU time, not wall time.\n"
        );
        let _ = writeln!(out, "### Totals\n");
        let _ = writeln!(
            out,
            "| world | group | systems | ms per frame | typical ms per frame |"
        );
        let _ = writeln!(out, "| --- | --- | ---: | ---: | ---: |");
        let mut worlds: Vec<World> = self.systems.iter().map(|r| r.world).collect();
        worlds.dedup();
        let mut line = |world: String, group: String, (ms, typical, n): (f64, f64, usize)| {
            let _ = writeln!(out, "| {world} | {group} | {n} | {ms:.4} | {typical:.4} |");
        };
        for &world in &worlds {
            for group in Group::ALL {
                let totals = self.totals(Some(world), Some(group));
                if totals.2 > 0 {
                    line(world.label().into(), group.label().into(), totals);
                }
            }
            let totals = self.totals(Some(world), None);
            line(format!("**{}**", world.label()), "**all**".into(), totals);
        }
        for group in Group::ALL {
            let totals = self.totals(None, Some(group));
            if totals.2 > 0 {
                line("both".into(), group.label().into(), totals);
            }
        }
        line("**both**".into(), "**all**".into(), self.totals(None, None));
        let _ = writeln!(out, "\n### Systems\n");
        let _ = writeln!(
            out,
            "| world | group | system | runs per frame | run ms | commands ms | total ms | \
             median run ms | typical ms |"
        );
        let _ = writeln!(
            out,
            "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"
        );
        for row in &self.systems {
            let _ = writeln!(
                out,
                "| {} | {} | `{}` | {:.2} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} |",
                row.world.label(),
                row.group.label(),
                row.name,
                row.runs,
                row.run_ms,
                row.commands_ms,
                row.total_ms(),
                row.median_run_ms,
                row.typical_ms(),
            );
        }
        let _ = writeln!(
            out,
            "\n### Schedules\n\nWall time, ms per frame. Schedules nest (`Main` holds `Update`, \
             a schedule holds its systems): not summed, and not part of the totals above.\n"
        );
        let _ = writeln!(out, "| world | schedule | runs per frame | wall ms |");
        let _ = writeln!(out, "| --- | --- | ---: | ---: |");
        for row in &self.schedules {
            let _ = writeln!(
                out,
                "| {} | `{}` | {:.2} | {:.4} |",
                row.world.label(),
                row.name,
                row.runs,
                row.wall_ms
            );
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace as tracing-chrome writes it: `[`, one event per line, `]`.
    struct Trace(Vec<String>);

    impl Trace {
        fn new() -> Self {
            Self(Vec::new())
        }

        fn event(&mut self, ph: &str, ts: f64, tid: u64, name: &str) -> &mut Self {
            let name = serde_json::to_string(name).unwrap();
            self.0.push(format!(
                r#"{{"ph":"{ph}","pid":1,"ts":{ts},"name":{name},"cat":"bevy","tid":{tid},".file":"x.rs",".line":1}}"#
            ));
            self
        }

        /// A span from `start` to `end` µs.
        fn span(&mut self, tid: u64, start: f64, end: f64, name: &str) -> &mut Self {
            self.event("B", start, tid, name).event("E", end, tid, name)
        }

        fn text(&self) -> String {
            format!("[\n{}\n]", self.0.join(",\n"))
        }
    }

    fn system(name: &str) -> String {
        format!("system: name=\"{name}\"")
    }

    fn crates() -> Vec<String> {
        vec!["demo".into()]
    }

    fn profile(text: &str, skip: usize) -> Profile {
        read_trace(text.as_bytes(), skip, &crates()).unwrap()
    }

    fn row<'a>(profile: &'a Profile, world: World, name: &str) -> &'a SystemRow {
        profile
            .systems
            .iter()
            .find(|r| r.world == world && r.name == name)
            .unwrap_or_else(|| panic!("no {world:?} row {name}: {:#?}", profile.systems))
    }

    /// Frame k from 1000k µs: the main world [0, 400), the render world [500, 900), the
    /// systems on the main thread (0) and a worker (1).
    fn headless_frame(trace: &mut Trace, k: u64, ocean_us: f64) {
        let t = 1000.0 * k as f64;
        // Out of order on purpose: the begin events of the enclosing spans first.
        trace
            .event("B", t, 0, "update: ")
            .event("B", t, 0, "main app: ")
            .event("B", t + 1.0, 0, "schedule: name=Main")
            .span(
                0,
                t + 10.0,
                t + 10.0 + ocean_us,
                &system("bevy_ocean::sea::derive_ocean_sea"),
            )
            .span(1, t + 20.0, t + 120.0, &system("demo::pan_orbit_camera"))
            .span(
                1,
                t + 130.0,
                t + 140.0,
                &system("bevy_render::extract_resource::extract_resource<bevy_ocean::debug_texture::OceanDebugTexture>"),
            )
            // A sync point applying the ocean's commands: 30 µs of it are the commands.
            .event("B", t + 200.0, 0, &system("bevy_ecs::schedule::executor::ApplyDeferred"))
            .span(0, t + 210.0, t + 240.0, "system_commands: name=\"bevy_ocean::surface::build_ocean_surfaces\"")
            .event("E", t + 250.0, 0, &system("bevy_ecs::schedule::executor::ApplyDeferred"))
            // An exclusive system running a schedule, whose system runs on the worker.
            .event("B", t + 300.0, 0, &system("bevy_egui::run_egui_context_pass_loop_system"))
            .event("B", t + 310.0, 0, "schedule: name=EguiPrimaryContextPass")
            .span(1, t + 320.0, t + 360.0, &system("bevy_ocean::gui::ocean_panel"))
            .event("E", t + 370.0, 0, "schedule: name=EguiPrimaryContextPass")
            .event("E", t + 380.0, 0, &system("bevy_egui::run_egui_context_pass_loop_system"))
            .event("E", t + 399.0, 0, "schedule: name=Main")
            .event("E", t + 400.0, 0, "main app: ")
            .event("B", t + 500.0, 0, "sub app: name=RenderApp")
            .event("B", t + 501.0, 0, "schedule: name=ExtractSchedule")
            .span(1, t + 510.0, t + 515.0, &system("bevy_ocean::sim::extract::extract_ocean"))
            .event("E", t + 520.0, 0, "schedule: name=ExtractSchedule")
            .event("B", t + 530.0, 0, "schedule: name=Render")
            .span(1, t + 540.0, t + 740.0, &system("bevy_egui::render::prepare_egui"))
            .span(0, t + 550.0, t + 560.0, &system("bevy_ocean::sim::plan::prepare_ocean_step"))
            .event("E", t + 890.0, 0, "schedule: name=Render")
            .event("E", t + 900.0, 0, "sub app: name=RenderApp")
            .event("E", t + 950.0, 0, "update: ");
    }

    #[test]
    fn systems_are_assigned_to_their_world_grouped_and_averaged_over_the_counted_frames() {
        let mut trace = Trace::new();
        // The first frame (skipped) is slow: compiling pipelines.
        headless_frame(&mut trace, 0, 300.0);
        headless_frame(&mut trace, 1, 40.0);
        headless_frame(&mut trace, 2, 60.0);
        let profile = profile(&trace.text(), 1);
        assert_eq!((profile.frames, profile.counted), (3, 2));
        assert!(!profile.pipelined);
        assert!((profile.frame_ms - 0.950).abs() < 1e-9);
        assert!((profile.main_ms - 0.400).abs() < 1e-9);
        assert!((profile.render_ms - 0.400).abs() < 1e-9);
        let derive = row(&profile, World::Main, "bevy_ocean::sea::derive_ocean_sea");
        assert_eq!(derive.group, Group::Ocean);
        assert!((derive.run_ms - 0.050).abs() < 1e-9, "{derive:?}");
        assert_eq!(derive.runs, 1.0);
        // Bevy's generic system for an ocean type is the ocean's work.
        let extract_resource = profile
            .systems
            .iter()
            .find(|r| r.name.starts_with("bevy_render::extract_resource"))
            .unwrap();
        assert_eq!(
            (extract_resource.world, extract_resource.group),
            (World::Main, Group::Ocean)
        );
        // A worker's system lies in the render world's window.
        let extract = row(
            &profile,
            World::Render,
            "bevy_ocean::sim::extract::extract_ocean",
        );
        assert!((extract.run_ms - 0.005).abs() < 1e-9);
        assert_eq!(
            row(&profile, World::Render, "bevy_egui::render::prepare_egui").group,
            Group::Egui
        );
        assert_eq!(
            row(&profile, World::Main, "demo::pan_orbit_camera").group,
            Group::App
        );
        // Commands count for the system that queued them, not twice.
        let apply = row(
            &profile,
            World::Main,
            "bevy_ecs::schedule::executor::ApplyDeferred",
        );
        assert!((apply.run_ms - 0.020).abs() < 1e-9, "{apply:?}");
        let build = row(
            &profile,
            World::Main,
            "bevy_ocean::surface::build_ocean_surfaces",
        );
        assert_eq!(build.runs, 0.0);
        assert!((build.commands_ms - 0.030).abs() < 1e-9);
        // The system that runs a schedule is charged for its own time only.
        let pass_loop = row(
            &profile,
            World::Main,
            "bevy_egui::run_egui_context_pass_loop_system",
        );
        assert!((pass_loop.run_ms - 0.020).abs() < 1e-9, "{pass_loop:?}");
        assert!((pass_loop.median_run_ms - 0.020).abs() < 1e-9);
        let panel = row(&profile, World::Main, "bevy_ocean::gui::ocean_panel");
        assert!((panel.run_ms - 0.040).abs() < 1e-9);
        // Totals: 50 + 10 + 30 + 40 µs of the ocean in the main world, 5 + 10 in the render
        // world.
        let (main_ocean, n) = profile.total(Some(World::Main), Some(Group::Ocean));
        assert!(
            (main_ocean - 0.130).abs() < 1e-9 && n == 4,
            "{main_ocean} {n}"
        );
        let (render_ocean, _) = profile.total(Some(World::Render), Some(Group::Ocean));
        assert!((render_ocean - 0.015).abs() < 1e-9);
        let (all, _) = profile.total(None, None);
        assert!((all - (0.130 + 0.100 + 0.020 + 0.020 + 0.015 + 0.200)).abs() < 1e-9);
        // Schedules are reported apart, by world.
        let main_schedule = profile.schedules.iter().find(|s| s.name == "Main").unwrap();
        assert_eq!(main_schedule.world, World::Main);
        assert!((main_schedule.wall_ms - 0.398).abs() < 1e-9);
        let render_schedule = profile
            .schedules
            .iter()
            .find(|s| s.name == "Render")
            .unwrap();
        assert_eq!(render_schedule.world, World::Render);
        let extract_schedule = profile
            .schedules
            .iter()
            .find(|s| s.name == "ExtractSchedule")
            .unwrap();
        assert!((extract_schedule.wall_ms - 0.019).abs() < 1e-9);
        let text = profile.markdown("test");
        assert!(
            text.contains("| main | bevy_ocean | 4 | 0.1300 | 0.1300 |"),
            "{text}"
        );
        assert!(text.contains("| **both** | **all** | 10 |"), "{text}");
        assert!(text.contains("`bevy_ocean::sea::derive_ocean_sea`"));
    }

    #[test]
    fn pipelined_rendering_is_assigned_by_thread_then_by_name() {
        let mut trace = Trace::new();
        for k in 0..3u64 {
            let t = 1000.0 * k as f64;
            // Main thread 0: the frame, then the extraction.
            trace
                .event("B", t, 0, "update: ")
                .event("B", t, 0, "main app: ")
                .span(0, t + 10.0, t + 20.0, &system("demo::pan_orbit_camera"))
                .event("E", t + 600.0, 0, "main app: ")
                .event("B", t + 610.0, 0, "sub app: name=RenderExtractApp")
                .event("B", t + 650.0, 0, "schedule: name=ExtractSchedule")
                .span(
                    2,
                    t + 660.0,
                    t + 670.0,
                    &system("bevy_ocean::sim::extract::extract_ocean"),
                )
                .event("E", t + 680.0, 0, "schedule: name=ExtractSchedule")
                .event("E", t + 690.0, 0, "sub app: name=RenderExtractApp")
                .event("E", t + 700.0, 0, "update: ");
            // Render thread 1, overlapping the next frame's main world; worker 2 runs a render
            // system in the overlap too (learnt from thread 1's runs).
            let r = t + 700.0;
            trace
                .event("B", r, 1, "sub app: name=RenderApp")
                .span(
                    1,
                    r + 10.0,
                    r + 30.0,
                    &system("bevy_ocean::sim::plan::prepare_ocean_step"),
                )
                .span(
                    2,
                    r + 400.0,
                    r + 450.0,
                    &system("bevy_ocean::sim::plan::prepare_ocean_step"),
                )
                .event("E", r + 800.0, 1, "sub app: name=RenderApp");
        }
        // In frame 2's overlap a worker runs a main-world system (seen on thread 0 above).
        trace.span(2, 2030.0, 2040.0, &system("demo::pan_orbit_camera"));
        let profile = profile(&trace.text(), 0);
        assert!(profile.pipelined);
        let plan = row(
            &profile,
            World::Render,
            "bevy_ocean::sim::plan::prepare_ocean_step",
        );
        assert!((plan.runs - 2.0).abs() < 1e-9);
        assert!((plan.run_ms - 0.070).abs() < 1e-9, "{plan:?}");
        let camera = row(&profile, World::Main, "demo::pan_orbit_camera");
        assert!((camera.runs - 4.0 / 3.0).abs() < 1e-9, "{camera:?}");
        assert!(profile.systems.iter().all(|r| r.world != World::Unknown));
        let extract = row(
            &profile,
            World::Render,
            "bevy_ocean::sim::extract::extract_ocean",
        );
        assert!((extract.run_ms - 0.010).abs() < 1e-9);
    }

    #[test]
    fn nested_systems_count_once_and_colours_and_documents_are_read() {
        let mut trace = Trace::new();
        let coloured = "system: \u{1b}[3mname\u{1b}[0m\u{1b}[2m=\u{1b}[0m\"bevy_ocean::a\"";
        trace
            .event("B", 0.0, 0, "update")
            .event("B", 0.0, 0, "main app")
            .event("B", 10.0, 0, coloured)
            // A task of another system run inside it, through an unrelated span.
            .event("B", 20.0, 0, "par_iter")
            .span(0, 30.0, 70.0, &system("bevy_transform::propagate"))
            .event("E", 80.0, 0, "par_iter")
            .event("E", 110.0, 0, coloured)
            .event("E", 200.0, 0, "main app")
            .event("E", 210.0, 0, "update");
        let lines = trace.text();
        // One document on one line, as other writers do.
        let one_line = lines.replace('\n', "");
        let wrapped = format!("{{\"traceEvents\": {one_line}}}");
        for text in [&lines, &one_line, &wrapped] {
            let profile = profile(text, 0);
            let a = row(&profile, World::Main, "bevy_ocean::a");
            assert!((a.run_ms - 0.060).abs() < 1e-9, "{a:?}");
            let p = row(&profile, World::Main, "bevy_transform::propagate");
            assert!((p.run_ms - 0.040).abs() < 1e-9);
            assert_eq!(p.group, Group::Bevy);
        }
        // Cut short by a crash: the last line is lost, the rest counts.
        let cut = &lines[..lines.len() - 20];
        assert_eq!(profile(cut, 0).counted, 1);
        // Not a trace, no frames, too many skipped: one-line errors.
        for (text, skip, expected) in [
            ("hello\nworld\n", 0, "not a Chrome trace"),
            ("[\n]", 0, "no frames"),
            (
                lines.as_str(),
                1,
                "the trace has 1 frames: --skip-frames 1 leaves none",
            ),
        ] {
            let error = read_trace(text.as_bytes(), skip, &crates()).unwrap_err();
            assert!(error.starts_with(expected), "{error}");
            assert!(!error.contains('\n'), "{error}");
        }
    }

    #[test]
    fn groups_follow_the_crate_of_the_name() {
        let app = crates();
        for (name, group) in [
            ("bevy_ocean::sim::extract::extract_ocean", Group::Ocean),
            (
                "bevy_render::render_asset::prepare_assets<bevy_pbr::material::PreparedMaterial<bevy_ocean::material::OceanMaterial>>",
                Group::Ocean,
            ),
            ("my_bevy_ocean::x", Group::Other),
            ("bevy_egui::systems::process_input", Group::Egui),
            ("egui::x", Group::Egui),
            ("demo::setup", Group::App),
            ("demo::build_app::{{closure}}", Group::App),
            ("bevy_ecs::schedule::executor::ApplyDeferred", Group::Bevy),
            ("wgpu::x", Group::Other),
            ("<closure>", Group::Other),
        ] {
            assert_eq!(group_of(name, &app), group, "{name}");
        }
    }

    #[test]
    fn arguments_are_checked() {
        let args = |list: &[&str]| parse_args(list.iter().map(|s| (*s).to_string()));
        let options = args(&["t.json", "--skip-frames", "10"]).unwrap();
        assert_eq!(options.skip_frames, 10);
        assert_eq!(options.app_crates, ["demo"]);
        assert_eq!(
            args(&["--app-crate", "game", "t.json"]).unwrap().app_crates,
            ["game"]
        );
        for (list, expected) in [
            (&[][..], "no trace given"),
            (&["t.json", "--skip-frames"], "--skip-frames needs a value"),
            (
                &["t.json", "--skip-frames", "x"],
                "--skip-frames x: not a whole number",
            ),
            (&["t.json", "--bogus"], "unknown argument --bogus"),
            (&["a.json", "b.json"], "a second trace b.json"),
        ] {
            let error = args(list).unwrap_err();
            assert!(error.starts_with(expected), "{list:?}: {error}");
            assert!(!error.contains('\n'));
        }
    }
}
