//! The spans of a trace summed into a profile of the frame.
//!
//! Takes the [`Reader`]'s spans and produces [`Profile`]: each system span assigned to a world
//! (the world enclosing it on its thread, else the world whose window holds it, else the world
//! the same system ran in elsewhere), the self times of the counted frames summed per system
//! and world ([`SystemRow`], with medians) and the schedules' wall times ([`ScheduleRow`]), and
//! the whole as Markdown ([`Profile::markdown`]).

use std::{collections::HashMap, fmt::Write as _};

use super::{
    Group, World, group_of,
    reader::{Reader, SystemSpan},
};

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

/// Sorted, merged intervals: whether one holds a given interval.
struct Windows(Vec<(f64, f64)>);

impl Windows {
    /// The windows `intervals`, sorted and merged where they overlap.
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

    /// Whether one window holds the whole of `[start, end]`.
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

/// The profile of the spans `reader` read: the frames after the first `skip_frames`, the
/// systems grouped by `app_crates`; errors are one line.
pub(super) fn summarise(
    reader: Reader,
    skip_frames: usize,
    app_crates: &[String],
) -> Result<Profile, String> {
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
