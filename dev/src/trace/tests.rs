//! The trace's unit tests: synthetic traces as tracing-chrome writes them (a headless frame,
//! pipelined rendering, nested systems, coloured fields, whole documents, traces cut short),
//! read into profiles and checked against their known times, worlds and groups; and the groups
//! and the command line on their own.

use super::*;

/// A trace as tracing-chrome writes it: `[`, one event per line, `]`.
struct Trace(Vec<String>);

impl Trace {
    /// An empty trace.
    fn new() -> Self {
        Self(Vec::new())
    }

    /// Adds an event of phase `ph` at `ts` µs on thread `tid`.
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

    /// The trace as the file's text.
    fn text(&self) -> String {
        format!("[\n{}\n]", self.0.join(",\n"))
    }
}

/// The span name of a run of system `name`.
fn system(name: &str) -> String {
    format!("system: name=\"{name}\"")
}

/// The application's crates: `demo`.
fn crates() -> Vec<String> {
    vec!["demo".into()]
}

/// The profile of trace `text`, the first `skip` frames skipped.
fn profile(text: &str, skip: usize) -> Profile {
    read_trace(text.as_bytes(), skip, &crates()).unwrap()
}

/// The row of system `name` in `world`.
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
