//! Closed-loop episodes: planner + Stanley/MPC + rapier.

use prrtc::episode::{EpisodeConfig, Outcome, run_episode};
use prrtc::io::output;
use prrtc::world::World;

fn shipped_worlds() -> Vec<World> {
    prrtc::world::world_files(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds"))
        .unwrap()
        .iter()
        .map(|p| World::load(p).unwrap())
        .collect()
}

#[test]
fn every_shipped_world_is_reached_without_incident_at_defaults() {
    for w in shipped_worlds() {
        // worlds that expect another outcome (e.g. narrow_passage_no_path) are covered by
        // tests/worlds.rs
        if w.spec
            .expect
            .as_ref()
            .and_then(|x| x.outcome.as_deref())
            .is_some_and(|o| o != "reached")
        {
            continue;
        }
        let cfg = EpisodeConfig::from_world(&w);
        let r = run_episode(&w, &cfg);
        let s = &r.summary;
        assert_eq!(s.outcome, Outcome::Reached, "{}: {:?}", w.name, s.incidents);
        assert!(s.incidents.is_empty(), "{}", w.name);
        assert!(s.min_clearance_m > 0.0, "{}", w.name);
        assert!(s.time_to_goal_s.unwrap() < w.spec.sim.time_limit);
        assert!(!r.ticks.is_empty());
    }
}

/// A road whose only passage beside a block is barely wider than the car.
const SQUEEZE: &str = r#"(
    name: "squeeze",
    bounds: (min: (0.0, 0.0), max: (70.0, 10.0)),
    roads: [Rect(min: (0.0, 0.0), max: (70.0, 10.0))],
    start: (x: 5.0, y: 2.0, heading: 0.0),
    destination: (x: 62.0, y: 2.0, heading: 0.0),
    obstacles: [
        (name: "barrier", kind: Block([(-6.0, -3.4), (6.0, -3.4), (6.0, 3.4), (-6.0, 3.4)]), pose: (x: 35.0, y: 6.6)),
    ],
    planner: (curb_margin: 0.2),
    sim: (disturbances: (steer_noise: 0.04, steer_bias: 0.04, delay: true)),
)"#;

#[test]
fn zero_margin_with_disturbances_collides_as_rapier_reports() {
    let w = World::from_ron_str(SQUEEZE).unwrap();
    let mut collided = 0;
    for seed in 0..4 {
        let cfg = EpisodeConfig {
            safety_radius: w.spec.ego.width / 2.0, // r_s = w/2: no margin beside the car
            seed,
            ..EpisodeConfig::from_world(&w)
        };
        let r = run_episode(&w, &cfg);
        if r.summary.outcome == Outcome::Collision {
            collided += 1;
            let i = &r.summary.incidents[0];
            assert_eq!(i.obstacle, "barrier");
            assert!(i.x > 20.0 && i.x < 45.0, "incident at x = {}", i.x);
        }
    }
    assert!(collided >= 1, "no seed collided");
}

const BREAKDOWN: &str = r#"(
    name: "breakdown",
    bounds: (min: (0.0, 0.0), max: (90.0, 10.0)),
    roads: [Rect(min: (0.0, 0.0), max: (90.0, 10.0))],
    start: (x: 5.0, y: 2.5, heading: 0.0),
    destination: (x: 82.0, y: 2.5, heading: 0.0),
    obstacles: [
        (name: "van", kind: Vehicle(length: 5.0, width: 2.0), pose: (x: 45.0, y: 2.5), appear_at: 3.0),
    ],
    sensing: (range: 30.0),
)"#;

#[test]
fn a_vehicle_appearing_mid_route_triggers_a_replan_and_is_passed() {
    let w = World::from_ron_str(BREAKDOWN).unwrap();
    let r = run_episode(&w, &EpisodeConfig::from_world(&w));
    let s = &r.summary;
    assert_eq!(s.outcome, Outcome::Reached, "{:?}", s.incidents);
    assert!(s.replans >= 1);
    assert!(
        s.replan_causes.iter().any(|c| c == "van"),
        "{:?}",
        s.replan_causes
    );
    // the car went around: beside the van its rear axle was off the lane centre line
    let beside = r
        .ticks
        .iter()
        .filter(|t| (t.x - 45.0).abs() < 2.0)
        .map(|t| (t.y - 2.5).abs())
        .fold(0.0, f64::max);
    assert!(beside > 1.5, "max lateral offset beside the van {beside}");
}

#[test]
fn same_world_and_seed_give_identical_outputs() {
    let mut w = World::from_ron_str(BREAKDOWN).unwrap();
    w.spec.sim.disturbances.steer_noise = 0.02;
    w.spec.sim.disturbances.speed_noise = 0.1;
    let cfg = EpisodeConfig {
        seed: 11,
        ..EpisodeConfig::from_world(&w)
    };
    let a = run_episode(&w, &cfg);
    let b = run_episode(&w, &cfg);
    assert_eq!(output::trajectory_csv(&a), output::trajectory_csv(&b));
    let strip = |r: &prrtc::episode::EpisodeResult| {
        let mut v = serde_json::to_value(&r.summary).unwrap();
        v.as_object_mut().unwrap().remove("timing");
        v
    };
    assert_eq!(strip(&a), strip(&b));
    // and a different seed gives a different trajectory (disturbances are seeded)
    let c = run_episode(&w, &EpisodeConfig { seed: 12, ..cfg });
    assert_ne!(output::trajectory_csv(&a), output::trajectory_csv(&c));
}

#[test]
fn outputs_are_written_complete() {
    let w = World::from_ron_str(BREAKDOWN).unwrap();
    let r = run_episode(&w, &EpisodeConfig::from_world(&w));
    let dir = std::env::temp_dir().join(format!("prrtc-episode-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    prrtc::io::episode_dir::write_episode(&dir, &w, &r).unwrap();
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    // header, the initial state at t = 0, one row per tick
    assert_eq!(csv.lines().count(), r.ticks.len() + 2);
    assert!(csv.starts_with(
        "t_s,x_m,y_m,heading_rad,speed_mps,steer_rad,cmd_speed_mps,cmd_steer_rad,cross_track_error_m,heading_error_rad,clearance_m\n0.000,"
    ));
    for f in ["path.csv", "plans.csv", "scene.svg", "replay.html"] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for k in [
        "world",
        "planner",
        "seed",
        "safety_radius_m",
        "outcome",
        "time_to_goal_s",
        "cross_track_error_max_m",
        "cross_track_error_rms_m",
        "min_clearance_m",
        "incidents",
        "replans",
        "planning_iterations",
        "path_length_m",
        "driven_length_m",
    ] {
        assert!(json.get(k).is_some(), "summary.json lacks {k}");
    }
    for k in [
        "planning_ms_total",
        "planning_ms_max",
        "mpc_solve_ms_median",
        "mpc_solve_ms_max",
        "wall_ms",
    ] {
        assert!(json["timing"].get(k).is_some(), "timing lacks {k}");
    }
    let svg = std::fs::read_to_string(dir.join("scene.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
    assert!(svg.trim_end().ends_with("</svg>"));
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_episode_never_drives_at_w_half_while_reporting_a_larger_r_s() {
    use prrtc::episode::{DefaultPolicy, Episode};
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/comparison.ron"
    ))
    .unwrap();
    // r_s = 100 m: every obstacle, once sensed, is deep inside the margin: no escape (it used
    // to escape at w/2 and report `reached` at r_s 100), the plans fail, the car brakes
    let cfg = EpisodeConfig {
        safety_radius: 100.0,
        ..EpisodeConfig::from_world(&w)
    };
    let r = run_episode(&w, &cfg);
    assert_eq!(r.summary.escape_plans, 0, "{:?}", r.summary);
    assert!(
        matches!(r.summary.outcome, Outcome::NoPath | Outcome::InvalidStart),
        "{:?}",
        r.summary.outcome
    );
    assert!(r.summary.failed_plans >= 1);
    assert_eq!(r.summary.safety_radius_m, 100.0);
    let json = serde_json::to_value(&r.summary).unwrap();
    assert_eq!(json["escape_plans"], r.summary.escape_plans);
    // with escapes forbidden by the policy: the same
    let mut ep = Episode::new(&w, &cfg).unwrap();
    ep.set_policy(Box::new(DefaultPolicy {
        escape_at_zero_margin: false,
        ..DefaultPolicy::default()
    }));
    let r2 = ep.run();
    assert_eq!(r2.summary.escape_plans, 0);
    assert_eq!(r2.summary.outcome, r.summary.outcome);
    // at the world's own radius nothing escapes
    let r = run_episode(&w, &EpisodeConfig::from_world(&w));
    assert_eq!(r.summary.escape_plans, 0);
}

#[test]
fn a_start_on_the_curb_margin_or_at_r_s_equal_w_half_is_no_escape() {
    // the start's footprint edge is 0.1 m from the curb, inside the 0.5 m curb margin: no
    // radius helps; the first plan's start is invalid, so the episode ends at t = 0 as
    // `invalid_start` after one plan, and nothing counts as an escape
    // (the loader refuses such a start, so the world is built from a valid one's spec)
    let text = "(bounds: (min: (0.0, -6.0), max: (60.0, 6.0)),
        roads: [Rect(min: (0.0, -4.0), max: (60.0, 4.0))],
        start: (x: 5.0, y: 0.0, heading: 0.0), destination: (x: 50.0, y: 2.0, tolerance: 1.5))";
    let mut spec = World::from_ron_str(text).unwrap().spec;
    spec.start.y = 3.0;
    let w = World::from_spec(spec);
    for r_s in [0.9, 1.8] {
        let cfg = EpisodeConfig {
            safety_radius: r_s,
            ..EpisodeConfig::from_world(&w)
        };
        let r = run_episode(&w, &cfg);
        assert_eq!(r.summary.outcome, Outcome::InvalidStart, "r_s {r_s}");
        assert_eq!(r.summary.failed_plans, 1, "r_s {r_s}");
        assert!(r.ticks.is_empty(), "r_s {r_s}");
        assert_eq!(r.summary.escape_plans, 0, "r_s {r_s}");
    }
    // inside an obstacle's margin at r_s = w/2 there is no smaller radius to escape to
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/comparison.ron"
    ))
    .unwrap();
    let cfg = EpisodeConfig {
        safety_radius: w.spec.ego.width / 2.0,
        ..EpisodeConfig::from_world(&w)
    };
    assert_eq!(run_episode(&w, &cfg).summary.escape_plans, 0);
}

/// Every outcome an episode can end with may be expected by a world (`invalid_start` was
/// refused: the loader's list lacked it).
#[test]
fn every_outcome_can_be_expected() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/open_field.ron");
    let text = std::fs::read_to_string(path).unwrap();
    let from = "expect: (outcome: \"reached\",";
    assert!(text.contains(from));
    for o in Outcome::ALL {
        let t = text.replace(from, &format!("expect: (outcome: {:?},", o.name()));
        let w = World::from_ron_str(&t).unwrap_or_else(|e| panic!("{}: {e}", o.name()));
        assert_eq!(w.spec.expect.unwrap().outcome.as_deref(), Some(o.name()));
    }
    let bad = text.replace(from, "expect: (outcome: \"crashed\",");
    let e = World::from_ron_str(&bad).unwrap_err().to_string();
    assert!(e.contains("invalid_start") && e.contains("crashed"), "{e}");
}
