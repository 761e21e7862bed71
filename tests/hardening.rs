//! Hardening: the closed loop, the outputs and the binary on hostile use (closed pipes, a
//! safety radius the start cannot take, budgets, names that are markup).

use std::io::Read as _;
use std::path::Path;
use std::process::{Command, Stdio};

const BIN: &str = env!("CARGO_BIN_EXE_prrtc");

fn root() -> &'static str {
    env!("CARGO_MANIFEST_DIR")
}

/// `prrtc check worlds | head -c 1`: the reader goes away; prrtc ends quietly (killed by
/// SIGPIPE), never a panic with exit code 101.
#[test]
fn a_closed_pipe_ends_quietly() {
    // the shipped worlds 20 times: lines keep coming long after the reader has gone
    let worlds = format!("{}/worlds", root());
    let mut child = Command::new(BIN)
        .arg("check")
        .args(std::iter::repeat_n(&worlds, 20))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 1];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(status.code(), Some(101), "{err}");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt as _;
        assert_eq!(status.signal(), Some(13), "{status:?} {err}");
    }
}

/// A plan stopped from the start (a spent wall-time budget) by every planner does no
/// iteration and never claims a proof (`infeasible`) it did not finish. That the set-up
/// phases themselves stop is checked where they live
/// (`ppm::tests::an_interrupted_build_is_empty_and_stops_within_a_row`,
/// `hybrid_astar::tests::an_interrupted_heuristic_grid_proves_nothing`); the wall times (a
/// 100 ms budget on a 2 km map with a 1000-vertex disc took 23.9 s at `9fa144f`) are in
/// docs/performance.md, not asserted here.
#[test]
fn a_stop_holds_in_every_phase_of_every_planner() {
    use prrtc::planning::termination::Termination;
    use prrtc::planning::{Pipeline, PlanStatus, Registry};
    let pts: Vec<String> = (0..1000)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 1000.0;
            format!(
                "({:.4}, {:.4})",
                200.0 + 20.0 * a.cos(),
                200.0 + 20.0 * a.sin()
            )
        })
        .collect();
    let text = format!(
        "(bounds: (min: (0.0, 0.0), max: (400.0, 400.0)),
         roads: [Rect(min: (0.0, 0.0), max: (400.0, 400.0))],
         start: (x: 10.0, y: 10.0, heading: 0.78), destination: (x: 390.0, y: 390.0, tolerance: 2.0),
         obstacles: [(name: \"disc\", kind: Block([{}]), pose: (x: 0.0, y: 0.0, heading: 0.0))],
         sensing: (range: 3000.0))",
        pts.join(", ")
    );
    let w = prrtc::world::World::from_ron_str(&text).unwrap();
    let p = w.problem_at_start();
    for spec in Registry::builtin().specs() {
        let calls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let c = std::sync::Arc::clone(&calls);
        let stop = Termination::when(move || {
            c.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            true
        });
        let sol = Pipeline::of(spec, &p).plan_until(&p, 0, &stop);
        assert_eq!(sol.status, PlanStatus::NoPath, "{}", spec.name());
        assert_eq!(sol.stats.iterations, 0, "{}", spec.name());
        // a budget spent before the search (here: at once) skips the search and says so
        assert!(
            sol.reason
                .as_deref()
                .is_some_and(|r| r.contains("spent before the search began")),
            "{}: {:?}",
            spec.name(),
            sol.reason
        );
        assert!(calls.load(std::sync::atomic::Ordering::Relaxed) >= 1);
    }
}

/// Names are text, never markup: a world called `x<!--<script>y` and an obstacle called
/// `</script><script>alert(1)</script>&"` leave the replay page and the scene picture with
/// exactly the markup of a plainly named world (the page used to break).
#[test]
fn names_that_look_like_markup_stay_text_in_every_output() {
    use prrtc::episode::{EpisodeConfig, run_episode};
    use prrtc::world::World;
    let plain = std::fs::read_to_string(format!("{}/worlds/breakdown_ahead.ron", root())).unwrap();
    let hostile = plain
        .replace("name: \"breakdown_ahead\"", "name: \"x<!--<script>y\"")
        .replace(
            "name: \"broken_down_car\"",
            "name: \"</script><script>alert(1)</script>&\\\"\"",
        );
    assert_ne!(plain, hostile);
    let outputs = |text: &str| {
        let w = World::from_ron_str(text).unwrap();
        let r = run_episode(&w, &EpisodeConfig::from_world(&w));
        (
            prrtc::io::replay::replay_html(&w, &r),
            prrtc::io::output::scene(&w, &r).to_svg(),
        )
    };
    let (html_a, svg_a) = outputs(&plain);
    let (html_b, svg_b) = outputs(&hostile);
    for tag in ["<script", "</script", "<!--", "<title", "<text"] {
        assert_eq!(
            html_a.matches(tag).count(),
            html_b.matches(tag).count(),
            "replay.html: {tag}"
        );
        assert_eq!(
            svg_a.matches(tag).count(),
            svg_b.matches(tag).count(),
            "scene.svg: {tag}"
        );
    }
    assert!(html_b.contains("x&lt;!--&lt;script&gt;y"));
}

/// `prrtc check` exits 0 when every world is valid (and 2 on any error:
/// `reliability::output_failures_svg_names_and_check_json`).
#[test]
fn check_exits_0_on_the_shipped_worlds() {
    let out = Command::new(BIN)
        .args(["check", &format!("{}/worlds", root())])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stderr.is_empty());
    assert!(
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .all(|l| l.starts_with("ok "))
    );
}

/// An episode whose time limit passes before the destination ends as `timeout` at that
/// limit (the loop cannot run on).
#[test]
fn an_episode_ends_by_its_time_limit() {
    use prrtc::episode::{EpisodeConfig, Outcome, run_episode};
    let text = "(bounds: (min: (0.0, -6.0), max: (200.0, 6.0)),
        roads: [Rect(min: (0.0, -4.0), max: (200.0, 4.0))],
        start: (x: 5.0, y: 0.0, heading: 0.0), destination: (x: 190.0, y: 0.0, tolerance: 1.5),
        sim: (time_limit: 3.0))";
    let w = prrtc::world::World::from_ron_str(text).unwrap();
    let r = run_episode(&w, &EpisodeConfig::from_world(&w));
    assert_eq!(r.summary.outcome, Outcome::Timeout);
    assert!(
        r.summary.sim_time_s <= 3.0 + 1e-9,
        "{}",
        r.summary.sim_time_s
    );
    assert_eq!(r.ticks.len(), 30);
}

/// A tiny world (one block, about 10 ms an episode) written into a fresh directory.
fn tiny_world(
    tag: &str,
    edit: impl Fn(&str) -> String,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let d = std::env::temp_dir().join(format!("prrtc-hard-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let text = r#"(
    name: "tiny",
    bounds: (min: (0.0, 0.0), max: (30.0, 12.0)),
    roads: [Rect(min: (0.0, 0.0), max: (30.0, 12.0))],
    start: (x: 3.0, y: 6.0, heading: 0.0),
    destination: (x: 25.0, y: 6.0, heading: 0.0),
    obstacles: [
        (name: "block", kind: Block([(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]), pose: (x: 14.0, y: 6.5, heading: 0.0)),
    ],
    sim: (time_limit: 20.0),
)
"#;
    let w = d.join("tiny.ron");
    std::fs::write(&w, edit(text)).unwrap();
    (d, w)
}

fn run_bin(args: &[&str]) -> std::process::Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Standard output or error that cannot be written (`>/dev/full`) is an output error in
/// every subcommand: exit 3 with the reason on the other stream, never a panic (exit 101).
#[test]
fn an_unwritable_stdout_or_stderr_exits_3_in_every_subcommand() {
    if !Path::new("/dev/full").exists() {
        eprintln!("skipped: no /dev/full");
        return;
    }
    let (d, w) = tiny_world("full", |t| t.to_string());
    let w = w.to_str().unwrap();
    let svg = d.join("x.svg");
    let (s1, s2, m) = (d.join("s1"), d.join("s2"), d.join("m"));
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    let prrt = ["--planner", "prrt"];
    let study = |out: &Path| -> Vec<String> {
        [
            "study",
            "safety-radius",
            w,
            "--radius",
            "1",
            "--seeds",
            "1",
            "--planner",
            "prrt",
            "-q",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
    };
    // s2 exists for merge and rerun
    assert!(
        run_bin(&study(&s2).iter().map(String::as_str).collect::<Vec<_>>())
            .status
            .success()
    );
    let cases: Vec<Vec<String>> = vec![
        vec!["check".into(), w.into()],
        vec![
            "render".into(),
            w.into(),
            "-o".into(),
            svg.display().to_string(),
        ],
        [
            vec!["plan".into(), w.into()],
            prrt.map(String::from).to_vec(),
        ]
        .concat(),
        [
            vec!["plan".into(), w.into(), "--json".into()],
            prrt.map(String::from).to_vec(),
        ]
        .concat(),
        [
            vec!["run".into(), w.into()],
            prrt.map(String::from).to_vec(),
        ]
        .concat(),
        vec![
            "compare".into(),
            w.into(),
            "--runs".into(),
            "1".into(),
            "--planners".into(),
            "prrt".into(),
        ],
        study(&s1),
        vec![
            "study".into(),
            "merge".into(),
            s2.display().to_string(),
            "--out".into(),
            m.display().to_string(),
        ],
        vec![
            "study".into(),
            "rerun".into(),
            s2.display().to_string(),
            "1".into(),
        ],
        vec!["--help".into()],
        vec!["check".into(), "--help".into()],
    ];
    for args in &cases {
        let out = Command::new(BIN)
            .args(args)
            .stdout(full())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    // stderr full: the error message of a bad input cannot be written either
    for args in [
        vec!["run", "/nonexistent/world.ron"],
        vec!["check", "/nonexistent/world.ron"],
    ] {
        let out = Command::new(BIN)
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(full())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(3), "{args:?}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// An output that cannot be written exits 3 in every subcommand that writes one, with the
/// OS's reason printed once (`study` and `study merge` used to exit 1 and print it twice).
#[test]
fn unwritable_outputs_exit_3_with_the_reason_once_in_every_subcommand() {
    let (d, w) = tiny_world("out3", |t| t.to_string());
    let w = w.to_str().unwrap();
    let s = d.join("s");
    let s = s.to_str().unwrap();
    assert!(
        run_bin(&[
            "study",
            "safety-radius",
            w,
            "--radius",
            "1",
            "--seeds",
            "1",
            "--planner",
            "prrt",
            "-q",
            "--out",
            s
        ])
        .status
        .success()
    );
    let cases: Vec<Vec<&str>> = vec![
        vec!["render", w, "-o", "/nonexistent/dir/x.svg"],
        vec![
            "plan",
            w,
            "--planner",
            "prrt",
            "-o",
            "/nonexistent/dir/x.svg",
        ],
        vec!["run", w, "--planner", "prrt", "--out", "/proc/nope/run"],
        vec![
            "run",
            w,
            "--planner",
            "prrt",
            "--check",
            "--seeds",
            "1",
            "--junit",
            "/nonexistent/dir/j.xml",
        ],
        vec![
            "compare",
            w,
            "--runs",
            "1",
            "--planners",
            "prrt",
            "--ompl-log",
            "/nonexistent/dir/x.log",
        ],
        vec![
            "study",
            "safety-radius",
            w,
            "--radius",
            "1",
            "--seeds",
            "1",
            "-q",
            "--out",
            "/proc/nope",
        ],
        vec!["study", "merge", s, "--out", "/proc/nope"],
        vec!["study", "rerun", s, "1", "--out", "/proc/nope/r"],
    ];
    for args in &cases {
        let out = run_bin(args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {err}");
        let reason = err.lines().next().unwrap_or("").to_string();
        let os = reason
            .rsplit_once(": ")
            .map(|x| x.1)
            .unwrap_or("")
            .to_string();
        assert!(
            !os.is_empty() && reason.matches(&os).count() == 1,
            "{args:?}: {err}"
        );
        assert!(err.matches("(os error").count() <= 1, "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Every `--help` (the top level, every subcommand, every study subcommand) lists the exit
/// codes.
#[test]
fn every_help_lists_the_exit_codes() {
    let cmds: [&[&str]; 10] = [
        &[],
        &["check"],
        &["render"],
        &["plan"],
        &["run"],
        &["figures"],
        &["compare"],
        &["study"],
        &["study", "safety-radius"],
        &["study", "rerun"],
    ];
    for c in cmds.iter().chain([&["study", "merge"][..]].iter()) {
        let out = run_bin(&[c.to_vec(), vec!["--help"]].concat());
        let help = text(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{c:?}");
        assert!(
            help.contains(
                "Exit codes: 0 success; 1 a plan, episode or expectation failed; 2 bad input"
            ) && help.contains("3 an output could not be written"),
            "{c:?}: {help}"
        );
    }
}

/// Pictures are SVG: `render -o x.png` and `plan -o x.PNG` are bad input (exit 2) and write
/// nothing; `.SVG` is accepted.
#[test]
fn pictures_are_written_only_under_an_svg_name() {
    let (d, w) = tiny_world("svg", |t| t.to_string());
    let w = w.to_str().unwrap();
    for (cmd, name) in [("render", "a.png"), ("plan", "b.PNG"), ("plan", "c")] {
        let p = d.join(name);
        let out = run_bin(&[cmd, w, "-o", p.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{cmd} {name}");
        assert!(text(&out.stderr).contains("name the output *.svg"));
        assert!(!p.exists(), "{cmd} wrote {name}");
    }
    let p = d.join("d.SVG");
    assert!(
        run_bin(&["plan", w, "--planner", "prrt", "-o", p.to_str().unwrap()])
            .status
            .success()
    );
    assert!(std::fs::read_to_string(&p).unwrap().starts_with("<svg"));
    let _ = std::fs::remove_dir_all(&d);
}

/// The write end of a pipe whose read end is already closed (the reader has gone before
/// anything is written, whatever the scheduling).
#[cfg(unix)]
fn closed_pipe() -> Stdio {
    use std::os::fd::FromRawFd as _;
    let mut fds = [0; 2];
    // SAFETY: `fds` has room for the two descriptors pipe(2) writes.
    assert_eq!(unsafe { libc::pipe(fds.as_mut_ptr()) }, 0);
    // SAFETY: fds[0] is the read end just created and owned by nobody else; fds[1] is
    // handed over to the `Stdio` exactly once.
    unsafe {
        libc::close(fds[0]);
        Stdio::from(std::os::fd::OwnedFd::from_raw_fd(fds[1]))
    }
}

/// A reader that has closed the pipe ends every printing subcommand quietly (SIGPIPE, as
/// `cat` ends), never a panic.
#[cfg(unix)]
#[test]
fn a_closed_pipe_ends_every_printing_subcommand_quietly() {
    let (d, w) = tiny_world("pipe", |t| t.to_string());
    let w = w.to_str().unwrap();
    let s = d.join("s");
    let s = s.to_str().unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["plan", w, "--planner", "prrt", "--json"],
        vec!["run", w, "--planner", "prrt", "--json"],
        vec!["run", w, "--planner", "prrt", "--check", "--seeds", "4"],
        vec![
            "compare",
            w,
            "--runs",
            "3",
            "--planners",
            "prrt,rrt",
            "--json",
        ],
        vec![
            "study",
            "safety-radius",
            w,
            "--radius",
            "1:2:0.5",
            "--seeds",
            "2",
            "--planner",
            "prrt",
            "--out",
            s,
        ],
        vec!["--help"],
    ];
    for args in &cases {
        let mut child = Command::new(BIN)
            .args(args)
            .stdout(closed_pipe())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        let status = child.wait().unwrap();
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        {
            use std::os::unix::process::ExitStatusExt as _;
            assert_eq!(status.signal(), Some(13), "{args:?}: {status:?} {err}");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Names are text in the terminal and in the OMPL log too: a world, obstacle and planner
/// name holding a newline, `|>>>` or ANSI escapes is printed with its control characters
/// escaped (`io::text::plain_name`), so it forges no line and drives no terminal.
#[test]
fn names_with_control_characters_stay_one_line_of_plain_text() {
    let evil = "x\\n|>>>\\n7 planners\\n<<<|\\u{1b}[31mRED\\u{202e}";
    let (d, w) = tiny_world("ctl", |t| {
        t.replace("name: \"tiny\"", &format!("name: \"{evil}\""))
            .replace("name: \"block\"", "name: \"b\\u{1b}[2J\\nok  fake.ron\"")
    });
    let w = w.to_str().unwrap();
    let log = d.join("x.log");
    let outs = [
        run_bin(&["plan", w, "--planner", "prrt"]),
        run_bin(&["run", w, "--planner", "prrt"]),
        run_bin(&["run", w, "--planner", "prrt", "--check", "--seeds", "1"]),
        run_bin(&[
            "compare",
            w,
            "--runs",
            "1",
            "--planners",
            "prrt",
            "--ompl-log",
            log.to_str().unwrap(),
        ]),
        run_bin(&[
            "study",
            "safety-radius",
            w,
            "--radius",
            "1",
            "--seeds",
            "1",
            "--planner",
            "prrt",
            "--out",
            d.join("s").to_str().unwrap(),
        ]),
    ];
    for o in &outs {
        for stream in [&o.stdout, &o.stderr] {
            let t = text(stream);
            assert!(!t.contains('\u{1b}') && !t.contains('\u{202e}'), "{t}");
            assert!(
                !t.lines()
                    .any(|l| l.starts_with("|>>>") || l.starts_with("ok  fake")),
                "{t}"
            );
        }
    }
    assert!(
        text(&outs[0].stdout).contains("x\\n|>>>\\n7 planners"),
        "{}",
        text(&outs[0].stdout)
    );
    // a JSON document stays valid (the escapes are JSON's own) and carries the name as is
    let out = run_bin(&["run", w, "--planner", "prrt", "--json"]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    assert_eq!(
        doc["world"],
        "x\n|>>>\n7 planners\n<<<|\u{1b}[31mRED\u{202e}"
    );
    let log = std::fs::read_to_string(&log).unwrap();
    assert_eq!(log.lines().filter(|l| *l == "|>>>").count(), 2, "{log}");
    assert_eq!(
        log.lines().filter(|l| l.ends_with(" planners")).count(),
        1,
        "{log}"
    );
    assert!(!log.contains('\u{1b}'));
    let _ = std::fs::remove_dir_all(&d);
}

/// `check` (and `run --check`) of a directory with no `*.ron` file checked nothing: exit 2
/// saying so (naming the `*.RON` files it skipped), not 0.
#[test]
fn a_directory_without_world_files_is_an_error_not_a_pass() {
    let (d, _) = tiny_world("empty", |t| t.to_string());
    let empty = d.join("empty");
    let upper = d.join("upper");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::create_dir_all(&upper).unwrap();
    std::fs::copy(d.join("tiny.ron"), upper.join("TINY.RON")).unwrap();
    for dir in [&empty, &upper] {
        for args in [vec!["check"], vec!["run", "--check"]] {
            let out = run_bin(&[args, vec![dir.to_str().unwrap()]].concat());
            let err = text(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{dir:?}: {err}");
            assert!(err.contains("no world files (*.ron)"), "{err}");
        }
    }
    assert!(text(&run_bin(&["check", upper.to_str().unwrap()]).stderr).contains(".RON"));
    assert_eq!(
        run_bin(&["check", d.to_str().unwrap()]).status.code(),
        Some(0)
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// `--safety-radius` is capped as the world caps `sim.safety_radius` (1e7 m), and a study's
/// `--seeds` at 10⁶ (and worlds × radii × seeds at 10⁶ episodes) before anything is
/// allocated: exit 2 naming the limit, nothing written (`--seeds 100000000` used to take
/// about 6 GB).
#[test]
fn radius_and_seed_limits_are_bad_input_naming_the_limit() {
    let (d, w) = tiny_world("limits", |t| t.to_string());
    let w = w.to_str().unwrap();
    for cmd in ["run", "plan"] {
        let out = run_bin(&[cmd, w, "--safety-radius", "1e8"]);
        assert_eq!(out.status.code(), Some(2));
        assert!(
            text(&out.stderr).contains("at most 1e7 m"),
            "{}",
            text(&out.stderr)
        );
    }
    let out_dir = d.join("big");
    let o = out_dir.to_str().unwrap();
    let t0 = std::time::Instant::now();
    let out = run_bin(&[
        "study",
        "safety-radius",
        w,
        "--radius",
        "1",
        "--seeds",
        "100000000",
        "-q",
        "--out",
        o,
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("at most 1000000 seeds"),
        "{}",
        text(&out.stderr)
    );
    let out = run_bin(&[
        "study",
        "safety-radius",
        w,
        "--radius",
        "1:5000:1",
        "--seeds",
        "1000",
        "-q",
        "--out",
        o,
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("5000000 episodes, too many: a study has at most 1000000"),
        "{}",
        text(&out.stderr)
    );
    let out = run_bin(&["run", w, "--check", "--seeds", "100000000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("at most 1000000"));
    assert!(t0.elapsed().as_secs() < 20, "refused before allocating");
    assert!(!out_dir.exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&d);
}

/// A world with `planner.max_time_ms` makes every JSON result say `machine_dependent: true`
/// (`plan --json`, `run --json`, `compare --json`); without one they say `false`.
#[test]
fn json_results_flag_a_wall_time_budget_as_machine_dependent() {
    let (d, plain) = tiny_world("md", |t| t.to_string());
    let timed = d.join("timed.ron");
    std::fs::write(
        &timed,
        std::fs::read_to_string(&plain)
            .unwrap()
            .replace("sim: (", "planner: (max_time_ms: 50.0),\n    sim: ("),
    )
    .unwrap();
    for (w, want) in [
        (plain.to_str().unwrap(), false),
        (timed.to_str().unwrap(), true),
    ] {
        for args in [
            vec!["plan", w, "--planner", "prrt", "--json"],
            vec!["run", w, "--planner", "prrt", "--json"],
            vec!["compare", w, "--runs", "1", "--planners", "prrt", "--json"],
        ] {
            let out = run_bin(&args);
            let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            assert_eq!(doc["machine_dependent"], want, "{args:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// With no obstacle ever in the world, min clearance is "none": `null` in the JSON, "none" in
/// the text (it used to print −1.00 m), and a `min_clearance` expectation holds (the
/// clearance is unbounded) instead of failing against the sentinel.
#[test]
fn no_obstacle_in_range_is_no_clearance_and_passes_a_clearance_expectation() {
    let (d, w) = tiny_world("noobs", |t| {
        let t = t.replace(
            r#"(name: "block", kind: Block([(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]), pose: (x: 14.0, y: 6.5, heading: 0.0)),"#,
            "",
        );
        t.replace(
            "sim: (",
            "expect: (outcome: \"reached\", min_clearance: 0.3),\n    sim: (",
        )
    });
    let w = w.to_str().unwrap();
    let out = run_bin(&["run", w, "--check"]);
    let t = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{t}");
    assert!(
        t.contains("min clearance none") && !t.contains("-1.00"),
        "{t}"
    );
    assert!(t.contains("PASS  min_clearance_m >= 0.3"), "{t}");
    let out = run_bin(&["run", w, "--check", "--json"]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["min_clearance_m"].is_null(), "{doc}");
    assert_eq!(doc["check_passed"], true);
    let _ = std::fs::remove_dir_all(&d);
}

/// A plan whose wall-time budget is spent when its path is found skips smoothing: the same
/// search (the stop predicate answers "go on" to every check the search makes) then one
/// "stop" at the check after it gives the tree's own checked arcs as the path, counted as
/// one more smoothing fallback.
#[test]
fn a_budget_spent_when_the_path_is_found_skips_smoothing() {
    use prrtc::planning::termination::Termination;
    use prrtc::planning::{Pipeline, PlanStatus, Registry};
    use std::sync::Arc;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let (d, w) = tiny_world("smooth", |t| t.to_string());
    let w = prrtc::world::World::load(&w).unwrap();
    let p = w.problem_at_start();
    let spec = Registry::builtin().resolve("prrtc").unwrap();
    let counting = |stop_from: usize| {
        let calls = Arc::new(AtomicUsize::new(0));
        let c = Arc::clone(&calls);
        let stop =
            Termination::iterations(p.config.max_iterations).or(Termination::when(move || {
                c.fetch_add(1, Ordering::Relaxed) >= stop_from
            }));
        let sol = Pipeline::of(&spec, &p).plan_until(&p, 3, &stop);
        (sol, calls.load(Ordering::Relaxed))
    };
    let (normal, n) = counting(usize::MAX);
    assert_eq!(normal.status, PlanStatus::Solved);
    // the last check is the pipeline's, after the search: stop there only
    let (cut, _) = counting(n - 1);
    assert_eq!(cut.status, PlanStatus::Solved);
    assert_eq!(
        cut.stats.iterations, normal.stats.iterations,
        "the same search"
    );
    assert_eq!(
        cut.stats.smoothing_fallbacks,
        normal.stats.smoothing_fallbacks + 1
    );
    assert_ne!(cut.smoothed, normal.smoothed, "not smoothed");
    assert!(
        cut.smoothed
            .iter()
            .all(|q| cut.dense_path.iter().any(|s| s.x == q.x && s.y == q.y)),
        "the tree's own states"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn figures_outside_the_repository_exit_2_and_create_nothing() {
    let dir = std::env::temp_dir().join(format!("prrtc-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let o = Command::new(BIN)
        .arg("figures")
        .current_dir(&dir)
        .output()
        .unwrap();
    let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("worlds/"), "{}", text(&o.stderr));
    assert!(left.is_empty(), "figures created {} entries", left.len());
}
