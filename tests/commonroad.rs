//! The CommonRoad importer (`prrtc import commonroad`, docs/commonroad.md): every test
//! scenario in `tests/commonroad/` (written for these tests) round-trips through
//! import → `check` → `plan` → `run --check`; what each part of a scenario becomes is
//! checked on the imported world; bad input is refused with a located error.

use std::path::{Path, PathBuf};
use std::process::Command;

use prrtc::import::ImportError;
use prrtc::import::commonroad::{Imported, Options, import_file, import_str};
use prrtc::world::{Motion, ObstacleKind, World};

const BIN: &str = env!("CARGO_BIN_EXE_prrtc");

fn scenario(name: &str) -> PathBuf {
    PathBuf::from(format!(
        "{}/tests/commonroad/{name}.xml",
        env!("CARGO_MANIFEST_DIR")
    ))
}

fn import(name: &str) -> Imported {
    import_file(&scenario(name), &Options::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// A path `name` in a fresh temporary directory, removed with it when dropped.
struct Tmp {
    path: PathBuf,
    _dir: tempfile::TempDir,
}

impl std::ops::Deref for Tmp {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Tmp {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

fn tmp(name: &str) -> Tmp {
    let dir = tempfile::Builder::new()
        .prefix("prrtc-commonroad-")
        .tempdir()
        .unwrap();
    Tmp {
        path: dir.path().join(name),
        _dir: dir,
    }
}

fn prrtc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(BIN).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const SCENARIOS: [&str; 4] = ["two_lane_road", "t_junction", "parked_car", "moving_car"];

/// import → check → plan → run --check, through the binary, for every test scenario.
#[test]
fn every_test_scenario_round_trips() {
    for name in SCENARIOS {
        let xml = scenario(name);
        let ron = tmp(&format!("{name}.ron"));
        let (code, out, err) = prrtc(&[
            "import",
            "commonroad",
            xml.to_str().unwrap(),
            "-o",
            ron.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{name}: import: {out}{err}");
        assert!(out.contains("road pieces"), "{name}: {out}");
        let r = ron.to_str().unwrap();
        let (code, out, err) = prrtc(&["check", r]);
        assert_eq!(code, 0, "{name}: check: {out}{err}");
        let (code, out, err) = prrtc(&["plan", r, "--planner", "prrtc"]);
        assert_eq!(code, 0, "{name}: plan: {out}{err}");
        assert!(out.contains("solved"), "{name}: {out}");
        let (code, out, err) = prrtc(&["run", r, "--check"]);
        assert_eq!(code, 0, "{name}: run --check: {out}{err}");
        assert!(out.contains("PASS  outcome == reached"), "{name}: {out}");
    }
}

/// The header comment names the source file and its licence (from the file's SPDX comment,
/// or --licence).
#[test]
fn the_header_names_the_source_and_its_licence() {
    let im = import("two_lane_road");
    let head: Vec<&str> = im.ron.lines().take(4).collect();
    assert!(
        head[0].starts_with("// Imported from two_lane_road.xml"),
        "{head:?}"
    );
    assert!(head[1].contains("ZAM_PrrtcTwoLane-1_1_T-1"), "{head:?}");
    assert_eq!(
        head[2],
        "// Licence of the source scenario: MIT OR Apache-2.0."
    );
    let opts = Options {
        licence: Some("CC BY-NC-SA 4.0".into()),
        ..Options::default()
    };
    let im = import_file(&scenario("two_lane_road"), &opts).unwrap();
    assert!(
        im.ron
            .contains("// Licence of the source scenario: CC BY-NC-SA 4.0.")
    );
}

/// Two lanelets whose shared boundary is 3 mm apart make one road: no curb runs between the
/// lanes, only along the outer edges and the ends.
#[test]
fn a_shared_boundary_3_mm_apart_is_no_curb() {
    let w = import("two_lane_road").world;
    assert!(!w.curbs.is_empty());
    for (a, b) in &w.curbs {
        let m = (a.coords + b.coords) / 2.0;
        let outer = (m.y.abs() - 3.5).abs() < 0.01;
        let end = m.x < 0.01 || (m.x - 100.0).abs() < 0.01;
        assert!(outer || end, "curb inside the road: {a} - {b}");
    }
    // and the lanes keep their directions
    let lanes = &w.spec.lanes;
    assert_eq!(lanes.len(), 2);
    assert!(lanes[0].centre[0].0 < lanes[0].centre[1].0, "eastbound");
    assert!(lanes[1].centre[0].0 > lanes[1].centre[1].0, "westbound");
    assert_eq!(lanes[0].road, lanes[1].road);
    assert!(lanes[0].road.is_some());
    assert!((lanes[0].width - 3.5).abs() < 1e-6);
}

/// CommonRoad's position is the vehicle centre, prrtc's the rear axle: 1.35 m behind it for
/// the default ego (length 4.5 m, wheelbase 2.7 m). The start 1 m into its lanelet leaves
/// the rear overhang off the map, so the lanelet is extended backwards.
#[test]
fn the_start_is_the_rear_axle_and_its_overhang_is_on_the_road() {
    let im = import("two_lane_road");
    let w = &im.world;
    let off = w.spec.ego.centre_offset();
    assert!((off - 1.35).abs() < 1e-9);
    assert!(
        (w.spec.start.x - (1.0 - off)).abs() < 1e-9,
        "{:?}",
        w.spec.start
    );
    assert!((w.spec.start.y + 1.75).abs() < 1e-9);
    // the footprint's rear corners are on the road (the world loaded, which checks it), on a
    // piece added behind x = 0
    let rear = w.spec.start.x - w.spec.ego.rear_overhang();
    assert!(rear < 0.0);
    assert!(w.on_road(&prrtc::geometry::P::new(rear + 0.01, -1.75)));
    assert!(
        im.notes
            .iter()
            .any(|n| n.contains("lanelet 1 extended backwards")),
        "{:?}",
        im.notes
    );
}

/// Each goal shape becomes a destination (rear axle) with the inscribed radius as tolerance;
/// a time window's end becomes `expect.max_time_to_goal`, an orientation window's midpoint
/// the destination heading.
#[test]
fn every_goal_shape_becomes_a_destination() {
    let off = 1.35;
    // rectangle 10 x 3.5 centred (85, -1.75): heading of its lanelet (east)
    let d = import("two_lane_road").world.spec.destination;
    assert!(
        (d.x - (85.0 - off)).abs() < 1e-6 && (d.y + 1.75).abs() < 1e-6,
        "{d:?}"
    );
    assert!((d.tolerance - 1.75).abs() < 1e-6);
    assert_eq!(d.heading, Some(0.0));
    // circle r = 2 at (95, -1.75)
    let d = import("parked_car").world.spec.destination;
    assert!((d.x - (95.0 - off)).abs() < 1e-6, "{d:?}");
    assert!((d.tolerance - 2.0).abs() < 1e-6);
    // polygon 10 x 3.1 centred (95, -1.75), orientation window [-0.3, 0.3], time window [0, 400]
    let w = import("moving_car").world;
    let d = w.spec.destination;
    assert!(
        (d.x - (95.0 - off)).abs() < 1e-6 && (d.y + 1.75).abs() < 1e-6,
        "{d:?}"
    );
    assert!((d.tolerance - 1.55).abs() < 1e-6);
    assert_eq!(d.heading, Some(0.0));
    let e = w.spec.expect.clone().unwrap();
    assert_eq!(e.outcome.as_deref(), Some("reached"));
    assert_eq!(e.max_time_to_goal, Some(40.0));
    // lanelet 7 (southbound, x in [-3.5, 0], y from -12 to -60): the middle of its centre line
    let d = import("t_junction").world.spec.destination;
    let h = d.heading.unwrap();
    // (headings are written to 0.1 mrad)
    assert!((h + std::f64::consts::FRAC_PI_2).abs() < 1e-4, "{d:?}");
    assert!(
        (d.x + 1.75).abs() < 1e-6 && (d.y - (-36.0 + off)).abs() < 1e-6,
        "{d:?}"
    );
    assert!((d.tolerance - 1.75).abs() < 1e-6);
}

/// The T-junction's overlapping turn lanelets leave no curb inside the junction: every curb
/// lies on the outline of the drivable area (a point just outside it is off the road).
#[test]
fn the_t_junction_has_curbs_only_on_its_outline() {
    let w = import("t_junction").world;
    assert_eq!(w.spec.lanes.len(), 12);
    for (a, b) in &w.curbs {
        let m = prrtc::geometry::P::from((a.coords + b.coords) / 2.0);
        let d = (b - a).normalize();
        let n = prrtc::geometry::V::new(-d.y, d.x) * 0.05;
        let off = [m + n, m - n].iter().filter(|p| !w.on_road(p)).count();
        assert_eq!(off, 1, "curb {a} - {b} has road on both sides (or none)");
    }
    // the route turns right: from the eastbound lanelet into the side road
    let route = w.route().expect("a route");
    let ids: Vec<&str> = route.lanes.iter().map(String::as_str).collect();
    assert_eq!(ids.first(), Some(&"l1"), "{ids:?}");
    assert_eq!(ids.last(), Some(&"l7"), "{ids:?}");
}

/// A parked car is a static vehicle; a recorded car replays its states in time (it slows
/// down, stops for 2 s and drives on: no constant-speed route could).
#[test]
fn parked_and_moving_cars_keep_their_recorded_motion() {
    let w = import("parked_car").world;
    let o = &w.spec.obstacles[0];
    assert_eq!(o.name, "parkedVehicle-50");
    assert_eq!(o.motion, Motion::Static);
    assert_eq!(
        o.kind,
        ObstacleKind::Vehicle {
            length: 4.5,
            width: 1.8
        }
    );
    assert!((o.pose.x - 50.0).abs() < 1e-9 && (o.pose.y + 1.75).abs() < 1e-9);

    let w = import("moving_car").world;
    let o = &w.spec.obstacles[0];
    assert_eq!(o.name, "car-60");
    let Motion::Trajectory {
        states,
        continue_at_end,
    } = &o.motion
    else {
        panic!("{:?}", o.motion)
    };
    assert!(!*continue_at_end);
    assert_eq!(states.len(), 151);
    assert_eq!(states[0].0, 0.0);
    assert!((states[150].0 - 15.0).abs() < 1e-9);
    // between the states: interpolated; the stop from 5 s to 7 s is kept
    let (p55, p65) = (o.pose_at(5.5), o.pose_at(6.5));
    assert!((p55.x - p65.x).abs() < 1e-9, "{p55:?} {p65:?}");
    let (p1, p2) = (o.pose_at(1.0), o.pose_at(2.0));
    assert!(
        p1.x - p2.x > 3.0,
        "moving west at about 4 m/s: {p1:?} {p2:?}"
    );
    let mid = o.pose_at(1.05);
    assert!((mid.x - (states[10].1 + states[11].1) / 2.0).abs() < 1e-9);
    assert!((mid.heading - std::f64::consts::PI).abs() < 1e-4);
    // after the recording: it leaves the scene one time step after its last state
    assert_eq!(o.vanish_at, Some(15.1));
    assert!(o.present_at(15.0) && !o.present_at(15.1));
    assert!(w.obstacle_shape_at(0, 15.05).is_some());
    assert!(w.obstacle_shape_at(0, 16.0).is_none());
}

fn import_text(xml: &str) -> Result<Imported, ImportError> {
    import_str(xml, "bad.xml", "bad.xml", &Options::default())
}

/// Replaces `from` (which must occur) in the two-lane scenario's text.
fn edited(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(scenario("parked_car")).unwrap();
    assert!(text.contains(from), "{from}");
    text.replacen(from, to, 1)
}

/// Unknown elements, unsupported predictions and broken values are errors with their
/// line:column; nothing is dropped silently.
#[test]
fn bad_scenarios_are_refused_with_located_errors() {
    let cases = [
        (
            edited(
                "<laneletType>urban</laneletType>",
                "<laneletKind>urban</laneletKind>",
            ),
            "unknown element <laneletKind> in <lanelet>",
        ),
        (
            edited("<staticObstacle id=\"50\">", "<movingObstacle id=\"50\">")
                .replace("</staticObstacle>", "</movingObstacle>"),
            "unknown element <movingObstacle> in <commonRoad>",
        ),
        (
            edited("<length>4.5</length>", "<length>-4.5</length>"),
            "<length>: must be > 0, got -4.5",
        ),
        (
            edited("<x>50.0</x>", "<x>fifty</x>"),
            "<x>: expected a finite number, got \"fifty\"",
        ),
        (
            edited(
                "    <initialState>\n      <position>\n        <point>\n          <x>50.0</x>",
                "    <occupancySet/>\n    <initialState>\n      <position>\n        <point>\n          <x>50.0</x>",
            ),
            "an <occupancySet> prediction is not supported",
        ),
        (
            edited("commonRoadVersion=\"2020a\"", "commonRoadVersion=\"2025a\""),
            "commonRoadVersion \"2025a\" is not supported",
        ),
        (edited("<lanelet id=\"1\">", "<lanelet id=1>"), "XML:"),
    ];
    for (xml, want) in &cases {
        let e = import_text(xml).map(|_| ()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(want), "{msg}\nwanted: {want}");
        assert!(
            matches!(e, ImportError::Located { line, .. } if line > 1),
            "not located: {msg}"
        );
    }
    // no planning problem; a planning problem that does not exist
    let xml = std::fs::read_to_string(scenario("parked_car")).unwrap();
    let cut = xml.find("  <planningProblem").unwrap();
    let none = format!("{}</commonRoad>\n", &xml[..cut]);
    let e = import_text(&none).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("no <planningProblem>"), "{e}");
    let opts = Options {
        planning_problem: Some("999".into()),
        ..Options::default()
    };
    let e = import_str(&xml, "x.xml", "x.xml", &opts)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no planning problem 999; the file has: 300"),
        "{e}"
    );
    // the imported world does not load, and says why — at the scenario's element the
    // failing field came from (the generated RON is never written): a parked car on the
    // start, a goal off the roads
    for (from, to, want) in [
        (
            "<x>50.0</x>",
            "<x>15.0</x>",
            "bad.xml:269:5: planningProblem 300: initialState: the imported world does not load: start",
        ),
        (
            "<x>95.0</x>",
            "<x>9500.0</x>",
            "bad.xml:292:5: planningProblem 300: goalState: the imported world does not load: destination",
        ),
    ] {
        let e = import_text(&edited(from, to)).map(|_| ()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with(want), "{msg}\nwanted: {want}");
        assert!(!msg.contains("<imported"), "{msg}");
    }
}

/// Exit codes: 2 for a bad scenario, 3 for an output that cannot be written; nothing is
/// written on bad input.
#[test]
fn import_exit_codes() {
    let bad = tmp("bad.xml");
    std::fs::write(&bad, "<commonRoad>").unwrap();
    let out = tmp("bad.ron");
    let (code, _, err) = prrtc(&[
        "import",
        "commonroad",
        bad.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad.xml:1:"), "{err}");
    assert!(!out.exists());
    let xml = scenario("parked_car");
    let unwritable = Path::new("/nonexistent-dir/w.ron");
    let (code, _, err) = prrtc(&[
        "import",
        "commonroad",
        xml.to_str().unwrap(),
        "-o",
        unwritable.to_str().unwrap(),
    ]);
    assert_eq!(code, 3, "{err}");
    let (code, _, err) = prrtc(&[
        "import",
        "commonroad",
        xml.to_str().unwrap(),
        "--planning-problem",
        "7",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no planning problem 7"), "{err}");
}

/// `Trajectory` motion in a hand-written world: validated like every field, and worlds
/// without it load as before.
#[test]
fn trajectory_motion_is_validated() {
    let world = |states: &str| {
        format!(
            "(bounds: (min: (0.0, -10.0), max: (100.0, 10.0)), roads: [Rect(min: (0.0, -5.0), max: (100.0, 5.0))],
              start: (x: 5.0, y: 0.0), destination: (x: 90.0, y: 0.0),
              obstacles: [(name: \"c\", kind: Vehicle(length: 4.0, width: 1.8),
                 motion: Trajectory(states: [{states}]))])"
        )
    };
    let w = World::from_ron_str(&world("(0.0, 60.0, 2.5, 3.14), (2.0, 50.0, 2.5, 3.14)")).unwrap();
    let p = w.spec.obstacles[0].pose_at(1.0);
    assert!((p.x - 55.0).abs() < 1e-9, "{p:?}");
    // after the last state, without continue_at_end: it stays
    assert!((w.spec.obstacles[0].pose_at(9.0).x - 50.0).abs() < 1e-9);
    let e = World::from_ron_str(&world("(0.0, 60.0, 2.5, 3.14), (0.0, 50.0, 2.5, 3.14)"))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("motion.states[1][0]: state times must be >= 0 and strictly increasing"),
        "{e}"
    );
    let e = World::from_ron_str(&world(""))
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("a trajectory needs at least one state"), "{e}");
}

/// 2018b's `<obstacle>` with its `<role>` reads like 2020a's `<staticObstacle>`.
#[test]
fn a_2018b_obstacle_is_read_by_its_role() {
    let xml = edited("commonRoadVersion=\"2020a\"", "commonRoadVersion=\"2018b\"")
        .replace(
            "<staticObstacle id=\"50\">",
            "<obstacle id=\"50\">\n    <role>static</role>",
        )
        .replace("</staticObstacle>", "</obstacle>");
    let w = import_text(&xml).unwrap_or_else(|e| panic!("{e}")).world;
    assert_eq!(w.spec.obstacles.len(), 1);
    assert_eq!(w.spec.obstacles[0].name, "parkedVehicle-50");
    assert_eq!(w.spec.obstacles[0].motion, Motion::Static);
}

/// Circles, non-convex polygons, environment obstacles, a dynamic obstacle without a
/// trajectory and a phantom obstacle: each becomes something, or a note, never nothing.
#[test]
fn every_obstacle_kind_becomes_an_obstacle_or_a_note() {
    let extra = r#"  <environmentObstacle id="70">
    <type>building</type>
    <shape>
      <polygon>
        <point><x>20.0</x><y>10.0</y></point>
        <point><x>30.0</x><y>10.0</y></point>
        <point><x>30.0</x><y>12.0</y></point>
        <point><x>22.0</x><y>12.0</y></point>
        <point><x>22.0</x><y>20.0</y></point>
        <point><x>20.0</x><y>20.0</y></point>
      </polygon>
    </shape>
  </environmentObstacle>
  <staticObstacle id="71">
    <type>pillar</type>
    <shape><circle><radius>0.4</radius></circle></shape>
    <initialState>
      <position><point><x>70.0</x><y>3.0</y></point></position>
      <orientation><exact>0.0</exact></orientation>
      <time><exact>0</exact></time>
    </initialState>
  </staticObstacle>
  <dynamicObstacle id="72">
    <type>car</type>
    <shape><rectangle><length>4.0</length><width>1.8</width></rectangle></shape>
    <initialState>
      <position><point><x>115.0</x><y>1.75</y></point></position>
      <orientation><exact>3.14159</exact></orientation>
      <time><exact>0</exact></time>
      <velocity><exact>2.0</exact></velocity>
    </initialState>
  </dynamicObstacle>
  <phantomObstacle id="73">
    <type>unknown</type>
  </phantomObstacle>
  <planningProblem"#;
    let xml = edited("  <planningProblem", extra);
    let im = import_text(&xml).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = im
        .world
        .spec
        .obstacles
        .iter()
        .map(|o| o.name.as_str())
        .collect();
    // the L-shaped building: ear-clipped into 4 triangles, merged into 2 convex pieces
    let building: Vec<_> = im
        .world
        .spec
        .obstacles
        .iter()
        .filter(|o| o.name.starts_with("building-70"))
        .collect();
    assert_eq!(building.len(), 2, "{names:?}");
    let area: f64 = building
        .iter()
        .map(|o| match &o.kind {
            ObstacleKind::Block(v) => {
                let p: Vec<prrtc::geometry::P> = v
                    .iter()
                    .map(|&(x, y)| prrtc::geometry::P::new(x, y))
                    .collect();
                prrtc::geometry::signed_area2(&p).abs() / 2.0
            }
            k => panic!("{k:?}"),
        })
        .sum();
    assert!((area - 36.0).abs() < 1e-6, "L area {area}");
    // the pillar: a 16-gon block of radius 0.4
    let pillar = im
        .world
        .spec
        .obstacles
        .iter()
        .find(|o| o.name == "pillar-71")
        .unwrap();
    let ObstacleKind::Block(v) = &pillar.kind else {
        panic!("{:?}", pillar.kind)
    };
    assert_eq!(v.len(), 16);
    // the car without a trajectory: its initial velocity along its orientation
    let car = im
        .world
        .spec
        .obstacles
        .iter()
        .find(|o| o.name == "car-72")
        .unwrap();
    let Motion::Velocity { vx, vy } = car.motion else {
        panic!("{:?}", car.motion)
    };
    assert!((vx + 2.0).abs() < 1e-4 && vy.abs() < 1e-4, "{vx} {vy}");
    // the phantom obstacle: a note, in the header too
    assert!(
        im.notes
            .iter()
            .any(|n| n.contains("phantomObstacle 73 skipped"))
    );
    assert!(im.ron.contains("// note: phantomObstacle 73 skipped"));
    assert!(
        im.notes
            .iter()
            .any(|n| n.contains("dynamic obstacle 72: no trajectory"))
    );
}

/// Bounds of different point counts are resampled to the larger count: the lane keeps its
/// centre and width, the road its outline.
#[test]
fn bounds_of_different_lengths_are_resampled() {
    let text = std::fs::read_to_string(scenario("two_lane_road")).unwrap();
    let point =
        "      <point>\n        <x>10.000000</x>\n        <y>0.000000</y>\n      </point>\n";
    assert!(text.contains(point));
    let xml = text.replacen(point, "", 1);
    let w = import_text(&xml).unwrap_or_else(|e| panic!("{e}")).world;
    let lane = &w.spec.lanes[0];
    // 11 points again (the left bound's 10 resampled to the right bound's 11), after the
    // point the start's extension adds
    assert_eq!(lane.centre.len(), 12, "{:?}", lane.centre);
    for (k, p) in lane.centre[1..].iter().enumerate() {
        assert!((p.0 - 10.0 * k as f64).abs() < 1e-9, "{:?}", lane.centre);
    }
    assert!(
        lane.centre.iter().all(|p| (p.1 + 1.75).abs() < 1e-9),
        "{:?}",
        lane.centre
    );
    assert!((lane.width - 3.5).abs() < 1e-9);
    for (a, b) in &w.curbs {
        let m = (a.coords + b.coords) / 2.0;
        assert!(
            (m.y.abs() - 3.5).abs() < 0.01 || m.x < 0.01 || (m.x - 100.0).abs() < 0.01,
            "curb inside the road: {a} - {b}"
        );
    }
}

#[cfg(unix)]
#[test]
fn an_endless_input_is_read_only_to_the_limit_and_refused() {
    let out = std::env::temp_dir().join(format!("prrtc-cr-zero-{}.ron", std::process::id()));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
        .args(["import", "commonroad", "/dev/zero", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("limit"));
    assert!(!out.exists());
}

/// The parked car's rectangle replaced by a polygon of `pts` (in the car's frame).
fn with_polygon(pts: &[(f64, f64)]) -> String {
    let body: String = pts
        .iter()
        .map(|(x, y)| format!("<point><x>{x}</x><y>{y}</y></point>"))
        .collect();
    edited(
        "<rectangle>\n        <length>4.5</length>\n        <width>1.8</width>\n      </rectangle>",
        &format!("<polygon>{body}</polygon>"),
    )
}

fn area2(p: &[(f64, f64)]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum()
}

/// A non-convex polygon obstacle becomes convex pieces covering all of it; one over the
/// vertex limit, a degenerate one and a self-intersecting one are located errors naming the
/// obstacle (they were a hang, a silently dropped interior and silently dropped obstacles).
#[test]
fn polygon_obstacles_are_covered_whole_or_refused() {
    let star = |n: usize| -> Vec<(f64, f64)> {
        (0..2 * n)
            .map(|k| {
                let a = std::f64::consts::PI * k as f64 / n as f64;
                let r = if k % 2 == 0 { 0.9 } else { 0.4 };
                (r * a.cos(), r * a.sin())
            })
            .collect()
    };
    let pts = star(20);
    let im = import_text(&with_polygon(&pts)).unwrap_or_else(|e| panic!("{e}"));
    let blocks: Vec<_> = im
        .world
        .spec
        .obstacles
        .iter()
        .filter(|o| o.name.starts_with("parkedVehicle-50"))
        .collect();
    assert!(blocks.len() > 1, "{}", blocks.len());
    let covered: f64 = blocks
        .iter()
        .map(|o| match &o.kind {
            ObstacleKind::Block(p) => area2(p).abs() / 2.0,
            k => panic!("{k:?}"),
        })
        .sum();
    let want = area2(&pts).abs() / 2.0;
    assert!((covered - want).abs() < 1e-3 * want, "{covered} vs {want}");
    let n = blocks.len();
    let note = format!(
        "parkedVehicle-50, parkedVehicle-50.1 .. parkedVehicle-50.{}",
        n - 1
    );
    assert!(im.notes.iter().any(|s| s.contains(&note)), "{:?}", im.notes);
    assert!(
        blocks
            .iter()
            .any(|o| o.name == format!("parkedVehicle-50.{}", n - 1))
    );

    let cases = [
        (star(501), "<polygon> has 1002 points, at most 1000 allowed"),
        (
            vec![(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)],
            "degenerate <polygon>",
        ),
        (
            vec![(0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0)],
            "degenerate <polygon>",
        ),
        (
            vec![(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)],
            "intersects itself",
        ),
    ];
    for (pts, want) in cases {
        let t = std::time::Instant::now();
        let e = import_text(&with_polygon(&pts)).map(|_| ()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(want), "{msg}\nwanted: {want}");
        assert!(msg.contains("obstacle 50: "), "{msg}");
        assert!(
            matches!(e, ImportError::Located { line, .. } if line > 1),
            "{msg}"
        );
        assert!(t.elapsed().as_secs() < 5);
    }
}

/// A goal centred exactly on the last lanelet's end edge (x = 120 m) gets the same lanelet
/// extension and heading as one just inside it (it was on no lanelet: an unreachable world).
#[test]
fn a_goal_on_the_lanelets_end_edge_is_on_the_lanelet() {
    let at = |x: &str| {
        let xml = edited("<x>95.0</x>", &format!("<x>{x}</x>"));
        import_text(&xml).unwrap_or_else(|e| panic!("{x}: {e}"))
    };
    let (edge, inside) = (at("120.0"), at("119.99"));
    for im in [&edge, &inside] {
        assert!(
            im.notes
                .iter()
                .any(|n| n.contains("lanelet 1 extended forwards")),
            "{:?}",
            im.notes
        );
        assert!(
            im.notes.iter().any(|n| n.contains("lanelet 1's direction")),
            "{:?}",
            im.notes
        );
    }
    let (a, b) = (&edge.world.spec.destination, &inside.world.spec.destination);
    assert!((a.x - b.x - 0.01).abs() < 1e-3, "{a:?} vs {b:?}");
    assert_eq!(a.heading, b.heading);
    let ron = tmp("goal_at_end.ron");
    std::fs::write(&ron, &edge.ron).unwrap();
    let (code, out, err) = prrtc(&["plan", ron.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("solved"), "{out}");
}

/// Newlines and other control characters in the fields the header comment names (author,
/// source, `--licence`) are escaped on their comment line: the world loads
/// (they ended the comment: a baffling RON error).
#[test]
fn control_characters_in_header_fields_stay_in_the_comment() {
    let xml = edited("author=\"prrtc tests\"", "author=\"a&#10;b&#13;(\"")
        .replace("source=\"hand-crafted\"", "source=\"x&#10;q\"");
    let opts = Options {
        licence: Some("MIT\n)\u{1b}".into()),
        ..Options::default()
    };
    let im = import_str(&xml, "x.xml", "x.xml", &opts).unwrap_or_else(|e| panic!("{e}"));
    assert!(im.ron.contains("by a\\nb\\r( (prrtc)"), "{}", im.ron);
    assert!(im.ron.contains(", x\\nq, "), "{}", im.ron);
    assert!(
        im.ron.contains("source scenario: MIT\\n)\\u{1b}."),
        "{}",
        im.ron
    );
    let header: Vec<&str> = im.ron.lines().take_while(|l| l.starts_with("//")).collect();
    assert!(header.len() >= 4, "{header:?}");
    assert_eq!(im.ron.lines().nth(header.len()), Some("("));
    let ron = tmp("ctrl.ron");
    std::fs::write(&ron, &im.ron).unwrap();
    World::load(&ron).unwrap_or_else(|e| panic!("{e}"));
}

/// Schema violations the importer accepted silently are located errors.
#[test]
fn schema_violations_are_located_errors() {
    let lanelet2 = "<lanelet id=\"2\">";
    let traj = r#"  <dynamicObstacle id="60">
    <type>car</type>
    <shape><rectangle><length>4.0</length><width>1.8</width></rectangle></shape>
    <initialState>
      <position><point><x>115.0</x><y>1.75</y></point></position>
      <orientation><exact>3.14</exact></orientation>
      <time><exact>0</exact></time>
    </initialState>
    <trajectory>
      <state><position><point><x>114.0</x><y>1.75</y></point></position><orientation><exact>3.14</exact></orientation><time><exact>2</exact></time></state>
      <state><position><point><x>113.0</x><y>1.75</y></point></position><orientation><exact>3.14</exact></orientation><time><exact>STEP</exact></time></state>
    </trajectory>
  </dynamicObstacle>
  <planningProblem"#;
    let pp = std::fs::read_to_string(scenario("parked_car")).unwrap();
    let pp = &pp[pp.find("  <planningProblem").unwrap()..pp.find("</commonRoad>").unwrap()];
    let cases = [
        (
            edited(lanelet2, &format!("{lanelet2}<successor ref=\"999\"/>")),
            "lanelet 2: <successor> refers to lanelet 999, which is not in the file",
        ),
        (
            edited(
                lanelet2,
                &format!("{lanelet2}<adjacentRight ref=\"7\" drivingDir=\"same\"/>"),
            ),
            "<adjacentRight> refers to lanelet 7",
        ),
        (
            edited(lanelet2, &format!("{lanelet2}<predecessor ref=\"one\"/>")),
            "<predecessor> ref: expected an integer id, got \"one\"",
        ),
        (
            edited("<lanelet id=\"2\"", "<lanelet id=\"2.5\""),
            "<lanelet> id: expected an integer id, got \"2.5\"",
        ),
        (
            edited("</commonRoad>", &format!("{pp}</commonRoad>")),
            "a second planningProblem with id 300",
        ),
        (
            edited("    <goalState>", "    <initialState/>\n    <goalState>"),
            "a second <initialState>",
        ),
        (
            edited(
                "<intervalEnd>600</intervalEnd>",
                "<intervalEnd>600.5</intervalEnd>",
            ),
            "<time>: time steps are integers, got 0..600.5",
        ),
        (
            edited(
                "<intervalStart>0</intervalStart>",
                "<intervalStart>700</intervalStart>",
            ),
            "<time>: intervalStart 700 is after intervalEnd 600",
        ),
        (
            edited("  <planningProblem", &traj.replace("STEP", "2")),
            "obstacle 60: trajectory time step 2 is not after the previous state's (2)",
        ),
        (
            edited("  <planningProblem", &traj.replace("STEP", "1")),
            "obstacle 60: trajectory time step 1 is not after",
        ),
        (
            edited("<lanelet id=\"2\"", "<lanelet id=\"1\""),
            "a second lanelet with id 1",
        ),
        (
            edited(
                "  <planningProblem",
                &traj.replace("STEP", "3").replace("\"60\"", "\"50\""),
            ),
            "a second obstacle with id 50",
        ),
        (
            edited("<type>parkedVehicle</type>", "<type>spaceship</type>"),
            "obstacle 50: unknown obstacle <type> \"spaceship\"",
        ),
    ];
    for (xml, want) in &cases {
        let e = import_text(xml).map(|_| ()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(want), "{msg}\nwanted: {want}");
        assert!(
            matches!(e, ImportError::Located { line, .. } if line > 1),
            "not located: {msg}"
        );
    }
    // the same trajectory in time order imports
    import_text(&edited("  <planningProblem", &traj.replace("STEP", "3")))
        .unwrap_or_else(|e| panic!("{e}"));
}

/// A number split by a comment is read whole; an element inside a number, a number over
/// the world format's magnitude, a goal window before the start and a file that is not
/// UTF-8 are located errors at the XML (not at the generated world), with long numbers cut.
#[test]
fn numbers_are_read_whole_and_checked_at_the_xml() {
    let im = import_text(&edited("<x>50.0</x>", "<x>4<!-- split -->0.0</x>"))
        .unwrap_or_else(|e| panic!("{e}"));
    let car = &im.world.spec.obstacles[0];
    assert_eq!(car.pose.x, 40.0, "{:?}", car.pose);
    let long = format!("1{}", "0".repeat(300));
    let cases = [
        (
            edited("<x>50.0</x>", "<x>5<b/>0.0</x>"),
            "<x> is a number: it cannot hold the element <b>".to_string(),
        ),
        (
            edited("<x>50.0</x>", &format!("<x>{long}</x>")),
            format!(
                "<x>: \"{}…\" is over the world format's magnitude limit",
                &long[..40]
            ),
        ),
        (
            edited(
                "<intervalEnd>600</intervalEnd>",
                "<intervalEnd>99999999</intervalEnd>",
            ),
            "magnitude limit".to_string(),
        ),
        (
            edited(
                "<intervalEnd>600</intervalEnd>",
                "<intervalEnd>200000</intervalEnd>",
            ),
            "the goal's time window ends 2.000e4 s after the start".to_string(),
        ),
    ];
    for (xml, want) in &cases {
        let e = import_text(xml).map(|_| ()).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(want.as_str()), "{msg}\nwanted: {want}");
        assert!(msg.len() < 300, "{msg}");
        assert!(
            matches!(e, ImportError::Located { line, .. } if line > 1),
            "not located: {msg}"
        );
    }
    // Latin-1: line and column of the first byte that is not UTF-8
    let mut bytes = std::fs::read(scenario("parked_car")).unwrap();
    let at = bytes.windows(11).position(|w| w == b"prrtc tests").unwrap();
    bytes[at + 1] = 0xfc;
    let f = tmp("latin1.xml");
    std::fs::write(&f, &bytes).unwrap();
    let e = import_file(&f, &Options::default())
        .map(|_| ())
        .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("not UTF-8 text (byte 0xfc"), "{msg}");
    assert!(matches!(e, ImportError::Located { line: 5, .. }), "{msg}");
}

/// `-o` naming the scenario itself is refused (exit 2) and the scenario kept; `-o` onto a
/// symlink replaces the link with the world and leaves its target alone (io::atomic, like
/// every prrtc output); an output that cannot be written says which (exit 3).
#[test]
fn the_output_is_never_the_scenario_and_a_link_is_replaced() {
    let xml = tmp("self.xml");
    std::fs::copy(scenario("parked_car"), &xml).unwrap();
    let before = std::fs::read(&xml).unwrap();
    let dotted = xml.parent().unwrap().join(".").join("self.xml");
    let (code, _, err) = prrtc(&[
        "import",
        "commonroad",
        xml.to_str().unwrap(),
        "-o",
        dotted.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the output is the scenario itself"), "{err}");
    assert_eq!(std::fs::read(&xml).unwrap(), before);

    let target = tmp("link_target.ron");
    std::fs::write(&target, "kept").unwrap();
    let link = tmp("link.ron");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let (code, _, err) = prrtc(&[
        "import",
        "commonroad",
        xml.to_str().unwrap(),
        "-o",
        link.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        !std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    World::load(&link).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "kept");

    let (code, _, err) = prrtc(&[
        "import",
        "commonroad",
        xml.to_str().unwrap(),
        "-o",
        "/proc/version",
    ]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("cannot write the world to /proc/version"),
        "{err}"
    );
}
