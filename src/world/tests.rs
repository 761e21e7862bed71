use super::*;

pub(crate) const MINIMAL: &str = r#"(
    bounds: (min: (-20.0, -20.0), max: (20.0, 20.0)),
    roads: [Rect(min: (-20.0, -4.0), max: (20.0, 4.0))],
    start: (x: -15.0, y: -2.0, heading: 0.0),
    destination: (x: 15.0, y: -2.0),
    obstacles: [
        (name: "van", kind: Vehicle(length: 4.5, width: 1.8), pose: (x: 0.0, y: -2.0)),
        (name: "hole", kind: Pothole(Circle(radius: 0.6)), pose: (x: 5.0, y: 2.0)),
    ],
)"#;

fn err(src: &str) -> String {
    World::from_ron_named(src, "w.ron").unwrap_err().to_string()
}

#[test]
fn minimal_world_loads_with_defaults() {
    let w = World::from_ron_str(MINIMAL).unwrap();
    assert_eq!(w.spec.obstacles.len(), 2);
    assert_eq!(w.spec.sim.dt, 0.1);
    assert_eq!(w.safety_radius(), w.spec.ego.width);
    assert_eq!(w.spec.destination.tolerance, 1.5);
    assert!((w.spec.ego.max_speed - 4.4704).abs() < 1e-9);
    assert_eq!(w.curbs.len(), 4);
}

#[test]
fn syntax_error_names_line_and_column() {
    let src = MINIMAL.replace("(x: 15.0, y: -2.0)", "(x: 15.0 y: -2.0)");
    let e = err(&src);
    assert!(e.starts_with("w.ron:5:"), "{e}");
}

#[test]
fn unknown_field_is_rejected_with_its_name() {
    let src = MINIMAL.replace("heading: 0.0)", "heading: 0.0, speeed: 1.0)");
    let e = err(&src);
    assert!(e.starts_with("w.ron:4:"), "{e}");
    assert!(e.contains("speeed"), "{e}");
}

#[test]
fn negative_size_names_obstacle_field_and_position() {
    let src = MINIMAL.replace("width: 1.8", "width: -1.0");
    let e = err(&src);
    assert_eq!(
        e,
        "w.ron:7:57: obstacles[0] \"van\": kind.width: must be > 0, got -1"
    );
}

#[test]
fn non_finite_number_is_rejected() {
    let src = MINIMAL.replace("radius: 0.6", "radius: NaN");
    let e = err(&src);
    assert!(e.contains("kind.radius") && e.contains("finite"), "{e}");
    assert!(e.starts_with("w.ron:8:53:"), "{e}");
    let src = MINIMAL.replace("x: 15.0", "x: inf");
    assert!(err(&src).contains("destination.x"));
}

#[test]
fn wheelbase_must_be_shorter_than_length() {
    let src = MINIMAL.replace(
        "start:",
        "ego: (length: 3.0, width: 1.8, wheelbase: 3.5),\n    start:",
    );
    let e = err(&src);
    assert!(e.contains("ego.wheelbase") && e.contains("shorter"), "{e}");
}

#[test]
fn start_off_road_inside_obstacle_or_out_of_bounds() {
    let e = err(&MINIMAL.replace("x: -15.0, y: -2.0", "x: -15.0, y: 10.0"));
    assert!(e.contains("start") && e.contains("off the roads"), "{e}");
    let e = err(&MINIMAL.replace("x: -15.0, y: -2.0", "x: -40.0, y: -2.0"));
    assert!(e.contains("start") && e.contains("bounds"), "{e}");
    let e = err(&MINIMAL.replace("x: -15.0, y: -2.0", "x: -1.0, y: -2.0"));
    assert!(e.contains("start") && e.contains("\"van\""), "{e}");
    let e = err(&MINIMAL.replace("(x: 15.0, y: -2.0)", "(x: 5.0, y: 2.0)"));
    assert!(e.contains("destination") && e.contains("\"hole\""), "{e}");
}

#[test]
fn duplicate_names_rejected() {
    let e = err(&MINIMAL.replace("\"hole\"", "\"van\""));
    assert!(e.contains("obstacles[1]") && e.contains("duplicate"), "{e}");
}

#[test]
fn empty_roads_and_zero_area_roads_rejected() {
    let e = err(&MINIMAL.replace("[Rect(min: (-20.0, -4.0), max: (20.0, 4.0))]", "[]"));
    assert!(e.contains("roads") && e.contains("at least one"), "{e}");
    let e = err(&MINIMAL.replace("max: (20.0, 4.0)", "max: (20.0, -4.0)"));
    assert!(e.contains("roads[0]"), "{e}");
}

#[test]
fn short_route_rejected() {
    let src = MINIMAL.replace(
        "pose: (x: 0.0, y: -2.0)",
        "pose: (x: 0.0, y: -2.0), motion: Route(waypoints: [(0.0, -2.0)], speed: 1.0)",
    );
    let e = err(&src);
    assert!(e.contains("motion.waypoints") && e.contains("two"), "{e}");
}

#[test]
fn non_convex_polygon_rejected() {
    let src = MINIMAL.replace(
        "Pothole(Circle(radius: 0.6))",
        "Block([(0.0, 0.0), (2.0, 1.0), (0.0, 2.0), (1.0, 1.0)])",
    );
    let e = err(&src);
    assert!(e.contains("kind") && e.contains("convex"), "{e}");
}

#[test]
fn safety_radius_below_half_width_rejected() {
    let src = MINIMAL.replace("obstacles:", "sim: (safety_radius: 0.5),\n    obstacles:");
    let e = err(&src);
    assert!(
        e.contains("sim.safety_radius") && e.contains("half the ego width"),
        "{e}"
    );
}

#[test]
fn implicit_some_and_explicit_some_both_work() {
    let a = MINIMAL.replace("(x: 15.0, y: -2.0)", "(x: 15.0, y: -2.0, heading: 0.5)");
    let b = MINIMAL.replace(
        "(x: 15.0, y: -2.0)",
        "(x: 15.0, y: -2.0, heading: Some(0.5))",
    );
    assert_eq!(
        World::from_ron_str(&a).unwrap().spec.destination.heading,
        Some(0.5)
    );
    assert_eq!(
        World::from_ron_str(&b).unwrap().spec.destination.heading,
        Some(0.5)
    );
}

#[test]
fn route_pose_moves_along_waypoints() {
    let src = MINIMAL.replace(
        "pose: (x: 0.0, y: -2.0)",
        "motion: Route(waypoints: [(0.0, 10.0), (10.0, 10.0), (10.0, 0.0)], speed: 2.0)",
    );
    let w = World::from_ron_str(&src).unwrap();
    let p = w.obstacle_pose_at(0, 2.5);
    assert!((p.x - 5.0).abs() < 1e-9 && (p.y - 10.0).abs() < 1e-9 && p.heading.abs() < 1e-9);
    let p = w.obstacle_pose_at(0, 7.5);
    assert!((p.x - 10.0).abs() < 1e-9 && (p.y - 5.0).abs() < 1e-9);
    let p = w.obstacle_pose_at(0, 100.0);
    assert!((p.x - 10.0).abs() < 1e-9 && p.y.abs() < 1e-9);
}

#[test]
fn documented_example_loads() {
    let doc = include_str!("../../docs/world-format.md");
    let start = doc.find("```ron\n").expect("example block") + 7;
    let end = start + doc[start..].find("```").unwrap();
    let w = World::from_ron_str(&doc[start..end]).unwrap();
    assert_eq!(w.spec.obstacles.len(), 5);
    assert_eq!(w.moving_count(), 1);
}

#[test]
fn lanes_load_with_their_road_and_default_to_none() {
    let src = r#"(
        bounds: (min: (0.0, -5.0), max: (50.0, 5.0)),
        roads: [Rect(min: (0.0, -3.5), max: (50.0, 3.5))],
        lanes: [
            (id: "eb", road: Some("main"), centre: [(0.0, -1.75), (25.0, -1.75), (50.0, -1.75)], width: 3.5),
            (id: "wb", centre: [(50.0, 1.75), (0.0, 1.75)], width: 3.5),
        ],
        start: (x: 5.0, y: -1.75),
        destination: (x: 45.0, y: -1.75),
    )"#;
    let w = World::from_ron_str(src).unwrap();
    assert_eq!(w.spec.lanes.len(), 2);
    assert_eq!(w.spec.lanes[0].road.as_deref(), Some("main"));
    assert_eq!(w.spec.lanes[0].centre.len(), 3);
    assert_eq!(w.spec.lanes[1].road, None);
    assert_eq!(w.spec.lanes[1].width, 3.5);
    let bare = src.replace(
        &src[src.find("lanes:").unwrap()..src.find("start:").unwrap()],
        "",
    );
    assert!(World::from_ron_str(&bare).unwrap().spec.lanes.is_empty());
}

#[test]
fn routes_follow_the_lane_graph() {
    let load = |name: &str| {
        World::load(format!("{}/worlds/{name}.ron", env!("CARGO_MANIFEST_DIR"))).unwrap()
    };
    let ids = |w: &World| w.route().map(|r| r.lanes);
    // a left turn through a junction, a straight drive on one lane, a three-street route
    assert_eq!(
        ids(&load("one_lane_left_turn")),
        Some(vec!["south_nb".to_string(), "west_wb".to_string()])
    );
    assert_eq!(ids(&load("breakdown_ahead")), Some(vec!["eb1".to_string()]));
    assert_eq!(
        ids(&load("roads/long_route_500m")),
        Some(vec!["a_eb".into(), "b_nb".into(), "c_eb".into()])
    );
    assert_eq!(
        ids(&load("roads/t_junction_cross_traffic")),
        Some(vec!["side_nb".into(), "main_west_wb".into()])
    );
    // the route's path starts at the start, ends at the destination, and its length is
    // the drive along the lanes: 502 m on the 500 m route
    let w = load("roads/long_route_500m");
    let r = w.route().unwrap();
    let (s, d) = (w.spec.start, w.spec.destination);
    assert!((r.path[0] - P::new(s.x, s.y)).norm() < 1e-6);
    assert!((r.path.last().unwrap() - P::new(d.x, d.y)).norm() < 1e-6);
    assert!((r.length() - 502.0).abs() < 8.0, "{}", r.length());
    // every point of the path is on the road
    for q in &r.path {
        assert!(
            w.road_polygons
                .iter()
                .any(|p| crate::geometry::convex_contains(p, q)),
            "{q:?} off the road"
        );
    }
    // no lanes, or a start in no lane: no route
    assert!(load("open_field").route().is_none());
    let mut w = load("breakdown_ahead");
    w.spec.start.heading = std::f64::consts::PI; // facing against the lane
    assert!(w.route().is_none());
}

/// Regressions of a hostile test of the route (2026-12-16).
#[test]
fn route_edges_connectors_repeated_points_and_u_turns() {
    let world = |lanes: &str, start: &str, dest: &str| {
        World::from_ron_str(&format!(
            "(bounds: (min: (0, -10), max: (100, 10)), \
             roads: [Rect(min: (0, -10), max: (100, 10))], lanes: [{lanes}], \
             ego: (length: 4.5, width: 1.8, wheelbase: 2.7), start: {start}, destination: {dest})"
        ))
        .unwrap()
    };
    // a lane with several successors: the edge leaving each lane is its own (this panicked
    // with an index out of bounds when a later lane had fewer edges)
    let w = world(
        r#"(id: "a", centre: [(0, 0), (20, 0)], width: 3.5),
           (id: "b", centre: [(20, 0), (60, 0)], width: 3.5),
           (id: "spur1", centre: [(60, 0), (70, 2)], width: 3.5),
           (id: "spur2", centre: [(60, 0), (70, -2)], width: 3.5),
           (id: "c", centre: [(60, 0), (100, 0)], width: 3.5)"#,
        "(x: 5, y: 0, heading: 0)",
        "(x: 90, y: 0)",
    );
    let r = w.route().unwrap();
    assert_eq!(r.lanes, vec!["a", "b", "c"]);
    assert!((r.length() - 85.0).abs() < 1e-6, "{}", r.length());
    // the junction connector is the Hermite curve of the turn, not a chord: the left turn of
    // one_lane_left_turn bends through the junction
    let w = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/one_lane_left_turn.ron"
    ))
    .unwrap();
    let r = w.route().unwrap();
    let chord = (P::new(-10.0, 2.5) - P::new(2.5, -10.0)).norm();
    let inside: Vec<&P> = r.path.iter().filter(|p| p.x > -10.0 && p.y < 2.5).collect();
    assert!(inside.len() > 5, "the connector has its points");
    let bulge = inside
        .iter()
        .map(|p| {
            crate::geometry::point_segment_distance(**p, P::new(2.5, -10.0), P::new(-10.0, 2.5))
        })
        .fold(0.0, f64::max);
    assert!(
        bulge > 1.0,
        "the connector bulges {bulge} m from the {chord} m chord"
    );
    // a repeated end point keeps the route
    let w = world(
        r#"(id: "a", centre: [(0, 0), (40, 0), (40, 0)], width: 3.5),
           (id: "b", centre: [(40, 0), (100, 0)], width: 3.5)"#,
        "(x: 5, y: 0, heading: 0)",
        "(x: 90, y: 0)",
    );
    assert_eq!(w.route().unwrap().lanes, vec!["a", "b"]);
    // no U-turn where two opposite lanes meet end to start
    let w = world(
        r#"(id: "eb", centre: [(0, -2), (100, -2)], width: 3.5),
           (id: "wb", centre: [(100, -2.3), (0, -2.3)], width: 3.5)"#,
        "(x: 5, y: -2, heading: 0)",
        "(x: 50, y: -2.3, heading: 3.14159)",
    );
    assert!(w.route().is_none(), "{:?}", w.route().map(|r| r.lanes));
    // a destination behind the start in the start's lane: no route backwards
    let w = world(
        r#"(id: "eb", centre: [(0, 0), (100, 0)], width: 3.5)"#,
        "(x: 50, y: 0, heading: 0)",
        "(x: 10, y: 0)",
    );
    assert!(w.route().is_none(), "{:?}", w.route().map(|r| r.length()));
}

/// A hand-written world whose two lanes are separate pieces 3 mm apart (and whose side
/// road stops 1 cm short): one road, with no curb between the lanes, and the planner
/// crosses from one lane to the other.
#[test]
fn near_coincident_road_pieces_are_one_road() {
    let src = r#"(
        bounds: (min: (-40.0, -30.0), max: (40.0, 10.0)),
        roads: [
            Rect(min: (-40.0, -3.5), max: (40.0, 0.0)),
            Rect(min: (-40.0, 0.003), max: (40.0, 3.5)),
            Rect(min: (-3.5, -30.0), max: (3.5, -3.51)),
        ],
        start: (x: -30.0, y: -1.75, heading: 0.0),
        destination: (x: 30.0, y: 1.75),
    )"#;
    let w = World::from_ron_str(src).unwrap();
    for (a, b) in &w.curbs {
        let m = (a.coords + b.coords) / 2.0;
        assert!(
            (m.y.abs() - 3.5).abs() < 0.02 || m.x.abs() > 39.99 || m.y < -3.6,
            "curb inside the road: {a} - {b}"
        );
    }
    let sol = crate::planning::pipeline::plan(PlannerKind::RrtConnect, &w.problem_at_start(), 1);
    assert_eq!(sol.status, crate::planning::PlanStatus::Solved);
    // ... and drives in the second lane at the end
    assert!(sol.smoothed.last().is_some_and(|p| p.y > 0.5));
}

/// Numbers in messages: a 1e300 is not 301 digits.
#[test]
fn huge_numbers_are_shown_in_exponent_form() {
    use super::show_number;
    assert_eq!(show_number(1e300), "1e300");
    assert_eq!(show_number(-2.5e16), "-2.5e16");
    assert_eq!(show_number(12345678.5), "12345678.5");
    assert_eq!(show_number(f64::NAN), "NaN");
}

/// A file that starts with a UTF-8 byte-order mark loads like the same file without it, and
/// its errors keep their lines.
#[test]
fn a_byte_order_mark_is_not_part_of_the_world() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    let text = std::fs::read_to_string(path).unwrap();
    let plain = World::from_ron_str(&text).unwrap();
    let bom = World::from_ron_str(&format!("\u{feff}{text}")).unwrap();
    assert_eq!(format!("{:?}", plain.spec), format!("{:?}", bom.spec));
    let bad = text.replacen("heading", "headng", 1);
    let (a, b) = (
        World::from_ron_str(&bad).unwrap_err().to_string(),
        World::from_ron_str(&format!("\u{feff}{bad}"))
            .unwrap_err()
            .to_string(),
    );
    assert_eq!(a, b);
}
