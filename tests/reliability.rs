//! Reliability: bad inputs give clear errors, random inputs never panic or hang, outputs
//! stay finite and within limits. Case counts are fixed so CI stays fast.

use std::path::Path;

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use prrtc::geometry::P;
use prrtc::planning::validity::Checker;
use prrtc::planning::{self, PlanStatus, polyline_states, tangent};
use prrtc::sim::{Command, Sim};
use prrtc::tracking::mpc::Mpc;
use prrtc::world::{PlannerKind, World, WorldError};

/// Every file in `tests/bad_worlds/` starts with `// expect: <text>`; loading it must fail
/// with an error whose message contains that text and names the file.
#[test]
fn bad_world_corpus_gives_the_paired_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_worlds");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|x| x != "ron") {
            continue;
        }
        n += 1;
        let text = std::fs::read_to_string(&path).unwrap();
        let want = text
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("// expect: "))
            .unwrap_or_else(|| panic!("{} has no `// expect:` line", path.display()))
            .trim()
            .to_string();
        let err = World::load(&path).expect_err(&format!("{} loaded", path.display()));
        let msg = err.to_string();
        assert!(
            msg.contains(&want),
            "{}:\n  want {want:?}\n  got  {msg:?}",
            path.display()
        );
        assert!(msg.starts_with(&path.display().to_string()), "{msg}");
        // every message carries a line:column after the file name (except size/io errors)
        let rest = &msg[path.display().to_string().len()..];
        let loc: Vec<&str> = rest.trim_start_matches(':').splitn(3, ':').collect();
        assert!(
            loc.len() == 3 && loc[0].parse::<usize>().is_ok() && loc[1].parse::<usize>().is_ok(),
            "no line:column in {msg}"
        );
    }
    assert!(n >= 20, "corpus has only {n} files");
}

#[test]
fn oversized_file_is_refused_with_a_clear_message() {
    let text = format!("({})", " ".repeat(9 * 1024 * 1024));
    let err = World::from_ron_named(&text, "big.ron").unwrap_err();
    assert!(matches!(err, WorldError::TooLarge { .. }));
    assert!(err.to_string().contains("over the"), "{err}");
}

#[test]
fn missing_file_is_an_io_error_naming_it() {
    let err = World::load("no/such/world.ron").unwrap_err();
    assert!(
        err.to_string()
            .starts_with("no/such/world.ron: cannot read"),
        "{err}"
    );
}

fn shipped_texts() -> Vec<String> {
    prrtc::world::world_files(Path::new(env!("CARGO_MANIFEST_DIR")).join("worlds"))
        .unwrap()
        .iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, rng_seed: RngSeed::Fixed(0x5eed_2026), ..ProptestConfig::default() })]

    /// Arbitrary bytes: `Ok` or a clear error, never a panic.
    #[test]
    fn loader_never_panics_on_arbitrary_text(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = World::from_ron_str(&text);
    }

    /// Mutations of the shipped worlds (byte replacements, deletions, insertions).
    #[test]
    fn loader_never_panics_on_mutated_worlds(
        which in 0usize..64,
        edits in proptest::collection::vec((any::<usize>(), 0u8..3, any::<u8>()), 1..8),
    ) {
        let texts = shipped_texts();
        let mut b = texts[which % texts.len()].clone().into_bytes();
        for (pos, op, byte) in edits {
            if b.is_empty() { break; }
            let i = pos % b.len();
            match op {
                0 => b[i] = byte,
                1 => { b.remove(i); }
                _ => b.insert(i, byte),
            }
        }
        let text = String::from_utf8_lossy(&b);
        if let Err(e) = World::from_ron_named(&text, "m.ron") {
            prop_assert!(e.to_string().starts_with("m.ron"));
        }
    }

    /// Tangent and intermediate-goal construction never returns a non-finite point.
    #[test]
    fn tangent_construction_is_finite(
        sx in -1e4f64..1e4, sy in -1e4f64..1e4, dx in -1e4f64..1e4, dy in -1e4f64..1e4,
        ox in -1e4f64..1e4, oy in -1e4f64..1e4, r in 0.0f64..50.0,
    ) {
        let (s, d, o) = (P::new(sx, sy), P::new(dx, dy), P::new(ox, oy));
        for g in tangent::intermediate_goals(s, d, o, r) {
            prop_assert!(g.x.is_finite() && g.y.is_finite());
        }
        if let Some(ts) = tangent::tangent_points(s, o, r) {
            for t in ts { prop_assert!(t.x.is_finite() && t.y.is_finite()); }
        }
    }
}

/// A random open-field world with a few obstacles.
fn random_world(obstacles: &[(f64, f64, f64, u8)]) -> Option<World> {
    let mut obs = String::new();
    for (k, &(x, y, size, kind)) in obstacles.iter().enumerate() {
        let shape = match kind % 3 {
            0 => format!(
                "Vehicle(length: {:.2}, width: {:.2})",
                2.0 + size,
                1.0 + size / 2.0
            ),
            1 => format!("Pothole(Circle(radius: {:.2}))", 0.3 + size / 3.0),
            _ => format!(
                "Block([(-{s:.2}, -{s:.2}), ({s:.2}, -{s:.2}), ({s:.2}, {s:.2}), (-{s:.2}, {s:.2})])",
                s = 0.5 + size / 2.0
            ),
        };
        obs.push_str(&format!(
            "(name: \"o{k}\", kind: {shape}, pose: (x: {x:.2}, y: {y:.2}, heading: {:.2})),\n",
            size
        ));
    }
    let text = format!(
        "(bounds: (min: (0.0, 0.0), max: (60.0, 30.0)),
          roads: [Rect(min: (0.0, 0.0), max: (60.0, 30.0))],
          start: (x: 4.0, y: 15.0, heading: 0.0),
          destination: (x: 55.0, y: 15.0),
          obstacles: [{obs}],
          planner: (max_iterations: 1500))"
    );
    World::from_ron_str(&text).ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, rng_seed: RngSeed::Fixed(0x5eed_2027), ..ProptestConfig::default() })]

    /// Every planner returns a path valid at 4x finer resolution, or `NoPath` within its
    /// budget; it never panics.
    #[test]
    fn planners_return_valid_paths_or_no_path(
        obstacles in proptest::collection::vec((10.0f64..50.0, 2.0f64..28.0, 0.0f64..3.0, any::<u8>()), 0..8),
        seed in any::<u64>(),
    ) {
        let Some(w) = random_world(&obstacles) else { return Ok(()) };
        let problem = w.problem_at_start();
        let all: Vec<usize> = (0..problem.obstacles.len()).collect();
        let fine = Checker::with_resolution(&problem, &all, problem.config.check_resolution / 4.0);
        for kind in PlannerKind::ALL {
            let sol = planning::plan(kind, &problem, seed);
            prop_assert!(sol.stats.iterations <= problem.config.max_iterations);
            match sol.status {
                PlanStatus::Solved => {
                    for s in polyline_states(&sol.smoothed, 1.0, &fine) {
                        prop_assert!(fine.valid(&s), "{} smoothed path invalid at {:?}", kind.name(), s);
                    }
                }
                PlanStatus::NoPath | PlanStatus::Infeasible | PlanStatus::Exhausted | PlanStatus::InvalidGoal | PlanStatus::InvalidStart => {}
            }
        }
    }

    /// The simulation never produces a non-finite state, whatever the commands.
    #[test]
    fn sim_state_stays_finite(cmds in proptest::collection::vec((prop_oneof![-2.0f64..2.0, Just(f64::NAN), Just(f64::INFINITY)], prop_oneof![-5.0f64..10.0, Just(f64::NAN), Just(f64::NEG_INFINITY)]), 1..200)) {
        let w = World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/open_field.ron")).unwrap();
        let mut sim = Sim::new(&w, 3);
        let v = w.spec.ego;
        for (steer, speed) in cmds {
            let r = sim.step(Command { steer, speed });
            let e = r.ego;
            prop_assert!(e.x.is_finite() && e.y.is_finite() && e.heading.is_finite());
            prop_assert!(e.speed.is_finite() && e.steer.is_finite());
            prop_assert!(e.speed >= 0.0 && e.speed <= v.max_speed + 1e-9);
            prop_assert!(e.steer.abs() <= v.max_steer + 1e-9);
        }
    }

    /// The MPC never commands a speed outside [0, v_max] nor a change beyond its limits.
    #[test]
    fn mpc_commands_stay_within_limits(
        s_now in -5.0f64..80.0, v_now in prop_oneof![-1.0f64..6.0, Just(f64::NAN)],
        s_stop in prop_oneof![0.0f64..80.0, Just(f64::INFINITY)], bend in -0.3f64..0.3,
    ) {
        let w = World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/open_field.ron")).unwrap();
        let v = w.spec.ego;
        let pts: Vec<P> = (0..=60).map(|i| {
            let x = i as f64;
            P::new(x, bend * x * x / 10.0)
        }).collect();
        let path = prrtc::path::ReferencePath::from_points(&pts).unwrap();
        let mut mpc = Mpc::new(&w.spec.tracker, &v, 0.1).unwrap();
        let out = mpc.solve(&path, s_now, v_now, s_stop);
        prop_assert!(out.speed_cmd.is_finite());
        prop_assert!(out.speed_cmd >= 0.0 && out.speed_cmd <= v.max_speed + 1e-9);
        let v0 = if v_now.is_finite() { v_now.clamp(0.0, v.max_speed) } else { 0.0 };
        let mut prev = v0;
        for &u in &out.speeds {
            prop_assert!(u >= -1e-9 && u <= v.max_speed + 1e-9);
            prop_assert!(u - prev <= v.max_accel * 0.1 + 1e-6, "accel {} -> {}", prev, u);
            prop_assert!(prev - u <= v.max_decel * 0.1 + 1e-6, "decel {} -> {}", prev, u);
            prev = u;
        }
    }
}

#[test]
fn ten_kilometre_world_loads_and_plans() {
    let text = "(bounds: (min: (0.0, 0.0), max: (10000.0, 10000.0)),
        roads: [Rect(min: (0.0, 4990.0), max: (10000.0, 5010.0))],
        start: (x: 100.0, y: 5000.0), destination: (x: 160.0, y: 5000.0))";
    let w = World::from_ron_str(text).unwrap();
    let sol = planning::plan(PlannerKind::Prrtc, &w.problem_at_start(), 0);
    assert_eq!(sol.status, PlanStatus::Solved);
}

#[test]
fn coordinates_near_ten_million_metres_keep_working() {
    let text = "(bounds: (min: (9999900.0, -50.0), max: (10000000.0, 50.0)),
        roads: [Rect(min: (9999900.0, -10.0), max: (10000000.0, 10.0))],
        start: (x: 9999910.0, y: 0.0), destination: (x: 9999980.0, y: 0.0),
        obstacles: [(name: \"van\", kind: Vehicle(length: 4.5, width: 1.8), pose: (x: 9999945.0, y: 0.0))])";
    let w = World::from_ron_str(text).unwrap();
    let r = prrtc::episode::run_episode(&w, &prrtc::episode::EpisodeConfig::from_world(&w));
    assert_eq!(
        r.summary.outcome,
        prrtc::episode::Outcome::Reached,
        "{:?}",
        r.summary.incidents
    );
}

#[test]
fn ten_thousand_obstacles_load_and_run_with_bounded_sensing() {
    let mut obs = String::new();
    for k in 0..10_000 {
        // potholes in a grid far from the driving corridor y ∈ [0, 20]
        let x = (k % 100) as f64 * 10.0 + 5.0;
        let y = 100.0 + (k / 100) as f64 * 10.0;
        obs.push_str(&format!(
            "(name: \"p{k}\", kind: Pothole(Circle(radius: 0.5)), pose: (x: {x}, y: {y})),"
        ));
    }
    let text = format!(
        "(bounds: (min: (0.0, 0.0), max: (1000.0, 1100.0)),
          roads: [Rect(min: (0.0, 0.0), max: (1000.0, 1100.0))],
          start: (x: 5.0, y: 10.0), destination: (x: 60.0, y: 10.0),
          obstacles: [{obs}], sensing: (range: 30.0), sim: (time_limit: 40.0))"
    );
    let w = World::from_ron_str(&text).unwrap();
    assert_eq!(w.spec.obstacles.len(), 10_000);
    let mut sim = Sim::new(&w, 0);
    // sensing returns only the obstacles in range (none near the corridor start)
    assert!(sim.detected_obstacles().len() < 50);
    sim.step(Command {
        steer: 0.0,
        speed: 1.0,
    });
    let r = prrtc::episode::run_episode(&w, &prrtc::episode::EpisodeConfig::from_world(&w));
    assert_eq!(r.summary.outcome, prrtc::episode::Outcome::Reached);
}

#[test]
fn touching_and_overlapping_obstacles_are_accepted() {
    let text = "(bounds: (min: (0.0, 0.0), max: (60.0, 20.0)),
        roads: [Rect(min: (0.0, 0.0), max: (60.0, 20.0))],
        start: (x: 5.0, y: 10.0), destination: (x: 55.0, y: 10.0),
        obstacles: [
            (name: \"a\", kind: Vehicle(length: 4.0, width: 2.0), pose: (x: 30.0, y: 4.0)),
            (name: \"b\", kind: Vehicle(length: 4.0, width: 2.0), pose: (x: 34.0, y: 4.0)),
            (name: \"c\", kind: Pothole(Circle(radius: 1.0)), pose: (x: 31.0, y: 4.5)),
        ])";
    let w = World::from_ron_str(text).unwrap();
    let r = prrtc::episode::run_episode(&w, &prrtc::episode::EpisodeConfig::from_world(&w));
    assert_eq!(r.summary.outcome, prrtc::episode::Outcome::Reached);
}

#[test]
fn walled_off_destination_ends_the_episode_as_no_path() {
    let text = "(bounds: (min: (0.0, 0.0), max: (60.0, 10.0)),
        roads: [Rect(min: (0.0, 0.0), max: (60.0, 10.0))],
        start: (x: 5.0, y: 5.0), destination: (x: 50.0, y: 5.0),
        obstacles: [(name: \"wall\", kind: Block([(-0.5, -6.0), (0.5, -6.0), (0.5, 6.0), (-0.5, 6.0)]), pose: (x: 30.0, y: 5.0))],
        planner: (max_iterations: 800))";
    let w = World::from_ron_str(text).unwrap();
    let r = prrtc::episode::run_episode(&w, &prrtc::episode::EpisodeConfig::from_world(&w));
    assert_eq!(r.summary.outcome, prrtc::episode::Outcome::NoPath);
    assert!(r.summary.incidents.is_empty());
}

#[test]
fn failed_output_write_leaves_previous_results_intact() {
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/open_field.ron"
    ))
    .unwrap();
    let r = prrtc::episode::run_episode(&w, &prrtc::episode::EpisodeConfig::from_world(&w));
    let dir = std::env::temp_dir().join(format!("prrtc-safe-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    prrtc::io::episode_dir::write_episode(&dir, &w, &r).unwrap();
    let before = std::fs::read(dir.join("summary.json")).unwrap();
    let traj_before = std::fs::read(dir.join("trajectory.csv")).unwrap();
    // make staging one file fail: a non-empty directory where scene.svg was (refused before
    // any file is renamed)
    let blocker = dir.join("scene.svg");
    std::fs::remove_file(&blocker).unwrap();
    std::fs::create_dir_all(blocker.join("in-the-way")).unwrap();
    let mut r2 = r;
    r2.summary.seed = 999;
    assert!(prrtc::io::episode_dir::write_episode(&dir, &w, &r2).is_err());
    assert_eq!(std::fs::read(dir.join("summary.json")).unwrap(), before);
    assert_eq!(
        std::fs::read(dir.join("trajectory.csv")).unwrap(),
        traj_before,
        "no file of the failed write replaced an old one"
    );
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp") && e.path() != blocker)
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `compare` refuses zero runs, more runs than a study's seeds, a planner listed twice and an
/// empty planner name as bad input (exit 2, a message on stderr naming `--planners`),
/// instead of printing an empty or doubled table or running for days.
#[test]
fn compare_refuses_zero_runs_and_repeated_planners() {
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    for (args, want) in [
        (vec!["--runs", "0"], "--runs 0: must be in 1..=1000000"),
        (
            vec!["--runs", "100000000"],
            "--runs 100000000: must be in 1..=1000000",
        ),
        (
            vec!["--runs", "1", "--planners", "prrt,rrt,prrt"],
            "--planners: prrt is listed twice",
        ),
        (
            vec!["--runs", "1", "--planners", "prrt,"],
            "--planners: unknown planner \"\"",
        ),
        // closed-loop options without --closed-loop were ignored
        (
            vec!["--runs", "1", "--disturbance", "heavy"],
            "--closed-loop",
        ),
        (vec!["--runs", "1", "--jobs", "2"], "--closed-loop"),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
            .arg("compare")
            .arg(world)
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}: printed a table");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// A world file that cannot be read is named once with the OS's reason once (exit 2).
#[test]
fn an_unreadable_world_is_reported_once() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
        .args(["run", "/nonexistent/nothere.ron"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("nothere.ron").count(), 1, "{err}");
    assert_eq!(err.matches("os error 2").count(), 1, "{err}");
}

/// Exit codes: an output that cannot be written is 3 (not 1, the "no path" code) with the OS
/// reason once; a picture name that is not `.svg` is bad input (2) and nothing is written;
/// `run --check --json` prints one JSON document with the expectations in it.
#[test]
fn output_failures_svg_names_and_check_json() {
    let bin = env!("CARGO_BIN_EXE_prrtc");
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    // a missing directory, and one that exists but takes no new file: the reason, once
    for (path, reason) in [
        ("/nonexistent/dir/x.svg", "does not exist"),
        ("/proc/x.svg", "os error"),
    ] {
        let out = std::process::Command::new(bin)
            .args(["plan", world, "-o", path])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(3));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.matches(reason).count(), 1, "{err}");
    }
    let dir = std::env::temp_dir().join(format!("prrtc-svgname-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("x.png");
    let out = std::process::Command::new(bin)
        .args(["render", world, "-o"])
        .arg(&png)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!png.exists(), "nothing written under a .png name");
    std::fs::remove_dir_all(&dir).unwrap();
    let out = std::process::Command::new(bin)
        .args(["run", world, "--check", "--json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON document");
    assert_eq!(doc["check_passed"], serde_json::Value::Bool(true));
    let list = doc["expectations"].as_array().unwrap();
    assert!(!list.is_empty() && list.iter().all(|e| e["pass"] == true));
    assert_eq!(doc["outcome"], "reached");
    let help = std::process::Command::new(bin)
        .args(["run", "--help"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&help.stdout).contains("3 an output could not be written"));
    // `check`: errors on stderr, the per-file ok lines on stdout
    let bad = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/bad_worlds/bad_expected_outcome.ron"
    );
    let out = std::process::Command::new(bin)
        .args(["check", bad, world])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(
        stdout.contains("ok  ") && !stdout.contains("error"),
        "{stdout}"
    );
    assert!(stderr.contains("bad_expected_outcome.ron:7:23"), "{stderr}");
}

/// `plan` takes its planner and seed from the world when the command line does not, as
/// `run` does (it used prrtc and seed 0 whatever the world said), and its JSON names both.
#[test]
fn plan_defaults_to_the_worlds_planner_and_seed() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    let text = std::fs::read_to_string(path).unwrap();
    let from = "    sensing: (";
    assert!(text.contains(from));
    let edited = text.replacen(
        from,
        "    planner: (algorithm: Rrt),\n    sim: (seed: 5),\n    sensing: (",
        1,
    );
    let dir = tempfile::tempdir().unwrap();
    let world = dir.path().join("w.ron");
    std::fs::write(&world, edited).unwrap();
    let json = |extra: &[&str]| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
            .arg("plan")
            .arg(&world)
            .arg("--json")
            .args(extra)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{extra:?}");
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let v = json(&[]);
    assert_eq!(
        (v["planner"].as_str(), v["seed"].as_u64()),
        (Some("rrt"), Some(5))
    );
    let v = json(&["--planner", "prrt", "--seed", "2"]);
    assert_eq!(
        (v["planner"].as_str(), v["seed"].as_u64()),
        (Some("prrt"), Some(2))
    );
}

/// `study --out` naming a regular file says so (it said "File exists (os error 17)") and
/// leaves the file alone, with the exit code of an output that cannot be written, as
/// `run --out`.
#[test]
fn a_study_out_that_is_a_file_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("afile");
    std::fs::write(&file, "kept").unwrap();
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    for args in [
        vec![
            "study",
            "safety-radius",
            world,
            "--radius",
            "1.8",
            "--seeds",
            "1",
            "--out",
        ],
        vec!["run", world, "--out"],
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
            .args(&args)
            .arg(&file)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {err}");
        assert!(
            err.contains("exists and is not a directory"),
            "{args:?}: {err}"
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "kept");
    }
}

/// A file output in a directory that does not exist is refused before any work (exit 3,
/// naming the directory): `run --check --junit` used to run every episode first.
#[test]
fn a_file_output_in_a_missing_directory_is_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope");
    let m = |f: &str| missing.join(f).to_str().unwrap().to_string();
    let root = env!("CARGO_MANIFEST_DIR");
    let world = format!("{root}/worlds/comparison.ron");
    let cases: Vec<Vec<String>> = vec![
        vec![
            "run".into(),
            format!("{root}/worlds"),
            "--check".into(),
            "--junit".into(),
            m("j.xml"),
        ],
        vec!["plan".into(), world.clone(), "-o".into(), m("p.svg")],
        vec!["render".into(), world.clone(), "-o".into(), m("r.svg")],
        vec![
            "compare".into(),
            world.clone(),
            "--runs".into(),
            "1".into(),
            "--plot".into(),
            m("c.svg"),
        ],
        vec![
            "compare".into(),
            world.clone(),
            "--runs".into(),
            "1".into(),
            "--ompl-log".into(),
            m("l.log"),
        ],
        vec![
            "import".into(),
            "commonroad".into(),
            format!("{root}/tests/commonroad/parked_car.xml"),
            "-o".into(),
            m("w.ron"),
        ],
    ];
    for args in cases {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(3), "{args:?}: {err}");
        assert!(
            err.contains("does not exist") && err.contains("nope"),
            "{args:?}: {err}"
        );
        assert!(out.stdout.is_empty(), "{args:?}: worked before refusing");
        assert!(!missing.exists());
    }
}

/// `run` says what an invalid start hits, as `plan` does (it gave a generic note).
#[test]
fn run_names_what_an_invalid_start_hits() {
    let world = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/roads/start_before_obstacle.ron"
    );
    for cmd in ["run", "plan"] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
            .args([cmd, world, "--safety-radius", "4.5"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("invalid_start"), "{cmd}: {text}");
        assert!(text.contains("obstacle \"stopped_car\""), "{cmd}: {text}");
    }
}
