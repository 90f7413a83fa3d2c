//! The trace's events read into spans.
//!
//! Takes the text of a Chrome trace (one event per line, or one JSON document) and produces a
//! [`Reader`]: the frames and the windows of both worlds, every closed system, commands and
//! schedule span with its self time and the world enclosing it on its thread, and the labels
//! of the systems and schedules. Span names are classified once each ([`Kind`]), without the
//! ANSI colours of their fields.

use std::{
    borrow::Cow,
    collections::HashMap,
    io::{BufRead, Read},
};

use serde::Deserialize;

use super::World;

/// One event of the trace as written (other fields are ignored).
#[derive(Deserialize)]
struct RawEvent<'a> {
    /// The phase: `B` (a span begins), `E` (it ends), `X` (a complete span); others are
    /// ignored.
    #[serde(borrow)]
    ph: Cow<'a, str>,
    /// The time stamp, µs.
    #[serde(default)]
    ts: Option<f64>,
    /// The duration of an `X` span, µs.
    #[serde(default)]
    dur: Option<f64>,
    /// The span's name, its fields included (`system: name="…"`).
    #[serde(default, borrow)]
    name: Option<Cow<'a, str>>,
    /// The process: a number (a string in some writers).
    #[serde(default)]
    pid: Option<serde_json::Value>,
    /// The thread: a number (a string in some writers).
    #[serde(default)]
    tid: Option<serde_json::Value>,
}

/// A whole trace in one document: an array of events or an object with `traceEvents`.
#[derive(Deserialize)]
#[serde(untagged)]
enum Document<'a> {
    /// A JSON array of events.
    #[serde(borrow)]
    Events(Vec<RawEvent<'a>>),
    /// An object whose `traceEvents` are the events (other fields are ignored).
    Object {
        /// The events.
        #[serde(borrow, rename = "traceEvents")]
        trace_events: Vec<RawEvent<'a>>,
    },
}

/// What a span name means here.
#[derive(Clone, Debug, PartialEq)]
enum Kind {
    /// `update`: a frame.
    Frame,
    /// `main app`: the main world's window.
    MainApp,
    /// `sub app: name=RenderApp`: a window of the render world.
    RenderApp,
    /// `ExtractSchedule`: a schedule and a window of the render world.
    Extract(u32),
    /// `system: name=…`: a run of the system of this label.
    System(u32),
    /// `system_commands: name=…`: the commands of the system of this label being applied.
    Commands(u32),
    /// `schedule: name=…`: a run of the schedule of this label.
    Schedule(u32),
    /// Any other span: its time is that of the span enclosing it.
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
    /// Its name ([`Reader::name`]).
    name: u32,
    /// When it began, µs.
    start: f64,
    /// The world of the nearest world span enclosing it on this thread (itself included).
    world: Option<World>,
    /// Durations of the system, commands and schedule spans nested in it (through other
    /// spans): not its own time.
    accounted_children: f64,
}

/// A closed system or commands span.
#[derive(Clone, Copy, Debug)]
pub(super) struct SystemSpan {
    /// The system's label ([`Reader::labels`]).
    pub(super) system: u32,
    /// Its commands being applied, not a run of the system.
    pub(super) commands: bool,
    /// When it began, µs.
    pub(super) start: f64,
    /// When it ended, µs.
    pub(super) end: f64,
    /// Its duration less the systems, commands and schedules nested in it on its thread, µs.
    pub(super) self_time: f64,
    /// The world of the nearest world span enclosing it on its thread.
    pub(super) nested_world: Option<World>,
}

/// A closed schedule span.
#[derive(Clone, Copy, Debug)]
pub(super) struct ScheduleSpan {
    /// The schedule's label ([`Reader::labels`]).
    pub(super) schedule: u32,
    /// When it began, µs.
    pub(super) start: f64,
    /// When it ended, µs.
    pub(super) end: f64,
    /// The world of the nearest world span enclosing it on its thread.
    pub(super) nested_world: Option<World>,
}

/// Reads a trace's events into spans.
#[derive(Default)]
pub(super) struct Reader {
    /// The id of every span name as written (its fields included, colours and all).
    names: HashMap<String, u32>,
    /// What each span name means (the ids of `names` index it).
    kinds: Vec<Kind>,
    /// System and schedule names (`Kind::System` etc. index it).
    pub(super) labels: Vec<String>,
    /// The index of every label in `labels`.
    label_ids: HashMap<String, u32>,
    /// The spans still open on each thread (process and thread id), innermost last.
    stacks: HashMap<(Option<u64>, Option<u64>), Vec<Open>>,
    /// Keys for process and thread ids that are not numbers (the top bit set).
    thread_keys: HashMap<String, u64>,
    /// Every frame (`update`): start and end, µs.
    pub(super) frames: Vec<(f64, f64)>,
    /// Every window of the main world (`main app`): start and end, µs.
    pub(super) main_apps: Vec<(f64, f64)>,
    /// Every window of the render world (the render app and the extraction): start and end,
    /// µs.
    pub(super) render_windows: Vec<(f64, f64)>,
    /// Every closed system and commands span, in the order they closed.
    pub(super) systems: Vec<SystemSpan>,
    /// Every closed schedule span, in the order they closed.
    pub(super) schedules: Vec<ScheduleSpan>,
    /// Trace events read.
    pub(super) events: usize,
}

impl Reader {
    /// Reads a trace from `input`: line by line as Bevy writes it (one event per line, a file
    /// cut short by a crash loses only its last line), else as one JSON document.
    pub(super) fn from_trace(input: impl Read) -> Result<Self, String> {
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
            eprintln!(
                "trace_summary: line {bad} is cut short (ignored): the app did not exit cleanly"
            );
        }
        Ok(reader)
    }

    /// The index of `label` in [`Self::labels`], added if new.
    fn label(&mut self, label: &str) -> u32 {
        if let Some(&id) = self.label_ids.get(label) {
            return id;
        }
        let id = self.labels.len() as u32;
        self.labels.push(label.to_string());
        self.label_ids.insert(label.to_string(), id);
        id
    }

    /// The id of span name `raw` as written, its [`Kind`] recorded if new.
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

    /// A process or thread id as a number (ids that are not numbers get keys of their own).
    fn thread_key(&mut self, id: Option<&serde_json::Value>) -> Option<u64> {
        let id = id?;
        if let Some(n) = id.as_u64() {
            return Some(n);
        }
        let next = self.thread_keys.len() as u64 | (1 << 63);
        Some(*self.thread_keys.entry(id.to_string()).or_insert(next))
    }

    /// Reads one event: opens or closes a span on its thread.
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
