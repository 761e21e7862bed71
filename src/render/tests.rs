use super::legend::nice_length;
use super::style::MARGIN;
use super::*;
use crate::world::World;

const MINIMAL: &str = r#"(
    bounds: (min: (-20.0, -20.0), max: (20.0, 20.0)),
    roads: [Rect(min: (-20.0, -4.0), max: (20.0, 4.0)), Rect(min: (-5.0, -20.0), max: (5.0, 20.0))],
    start: (x: -15.0, y: -2.0, heading: 0.0),
    destination: (x: 15.0, y: -2.0),
    obstacles: [
        (name: "van", kind: Vehicle(length: 4.5, width: 1.8), pose: (x: 0.0, y: -2.0)),
        (name: "hole", kind: Pothole(Circle(radius: 0.6)), pose: (x: 5.0, y: 2.0)),
        (name: "late", kind: Block([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]), pose: (x: 8.0, y: 1.0),
         appear_at: 3.5),
        (name: "mover", kind: Vehicle(length: 4.0, width: 1.8), pose: (x: -10.0, y: 2.0),
         motion: Velocity(vx: 1.0, vy: 0.0)),
    ],
)"#;

fn world(src: &str) -> World {
    World::from_ron_str(src).unwrap()
}

/// Parses the map group's `matrix(a b c d e f)`.
fn map_matrix(svg: &str) -> [f64; 6] {
    let i = svg.find("id=\"map\" transform=\"matrix(").unwrap();
    let rest = &svg[i + "id=\"map\" transform=\"matrix(".len()..];
    let end = rest.find(')').unwrap();
    let v: Vec<f64> = rest[..end]
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// A crude well-formedness check: tags balance (ignoring self-closing and declarations).
fn assert_balanced(svg: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        let j = rest[i..].find('>').expect("unterminated tag") + i;
        let tag = &rest[i + 1..j];
        assert!(!tag.contains('<'), "'<' inside a tag: {tag}");
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().unwrap_or_else(|| panic!("stray </{name}>"));
            assert_eq!(open, name.trim(), "mismatched close tag");
        } else if !tag.ends_with('/') && !tag.starts_with('?') && !tag.starts_with('!') {
            let name = tag.split_whitespace().next().unwrap().to_string();
            stack.push(name);
        }
        rest = &rest[j + 1..];
    }
    assert!(stack.is_empty(), "unclosed: {stack:?}");
    // no raw ampersands that are not entities
    for (k, _) in svg.match_indices('&') {
        let tail = &svg[k..svg.len().min(k + 7)];
        assert!(
            ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                .iter()
                .any(|e| tail.starts_with(e)),
            "raw & at {k}: {tail}"
        );
    }
}

#[test]
fn base_layer_is_complete_svg() {
    let w = world(MINIMAL);
    let scene = Scene::new(&w);
    let svg = scene.to_svg();
    assert!(svg.starts_with("<svg"));
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.contains("viewBox=\"0 0 "));
    assert_balanced(&svg);
    for (i, o) in w.spec.obstacles.iter().enumerate() {
        assert_eq!(
            svg.matches(&format!("id=\"obstacle-{i}\"")).count(),
            1,
            "{}",
            o.name
        );
        assert_eq!(
            svg.matches(&format!("<title>{}</title>", o.name)).count(),
            1
        );
    }
    assert!(svg.contains("late (appears at 3.5 s)"));
    assert!(svg.contains("id=\"legend\""));
    assert!(svg.contains("id=\"scale-bar\""));
    assert!(svg.contains("id=\"outline-points\""));
    assert!(svg.contains("id=\"obstacle-motion\""));
    assert!(svg.contains("obstacle appearing later"));
    // the picture is about MAP_PX on its longer side
    assert!((scene.px_per_m() * 40.0 - MAP_PX).abs() < 1e-9);
    let (wpx, hpx) = scene.size_px();
    assert!(wpx > MAP_PX && hpx > MAP_PX && wpx < 1400.0 && hpx < 1100.0);
}

#[test]
fn drawn_to_scale() {
    let w = world(MINIMAL);
    let scene = Scene::new(&w);
    let svg = scene.to_svg();
    let m = map_matrix(&svg);
    assert!((m[0] - scene.px_per_m()).abs() < 1e-9);
    assert!((m[3] + scene.px_per_m()).abs() < 1e-9, "y is flipped");
    // second road: x from -5 to 5 (10 m), relative to the bounds' min x = -20
    let roads = &svg[svg.find("id=\"roads\"").unwrap()..];
    let second = roads.match_indices("<polygon points=\"").nth(1).unwrap().0;
    let pts = &roads[second + "<polygon points=\"".len()..];
    let pts = &pts[..pts.find('"').unwrap()];
    let xs: Vec<f64> = pts
        .split_whitespace()
        .map(|p| p.split(',').next().unwrap().parse().unwrap())
        .collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    let px_width = (hi - lo) * m[0];
    assert!(
        (px_width - 10.0 * scene.px_per_m()).abs() < 1e-6,
        "{px_width}"
    );
    // its left edge at world x = -5 lands at pixel MARGIN + 15 m × s
    assert!((lo * m[0] + m[4] - (MARGIN + 15.0 * scene.px_per_m())).abs() < 1e-6);
}

#[test]
fn names_are_escaped() {
    let src = MINIMAL
        .replace("\"van\"", "\"<van> & \\\"co\\\"\"")
        .replace("bounds:", "name: \"a<b & c\", bounds:");
    let w = world(&src);
    let mut scene = Scene::new(&w);
    scene.markers(
        &[(P::new(0.0, 0.0), "hit <van> & stop".to_string())],
        "incidents & <stuff>",
        "#f00",
    );
    let svg = scene.to_svg();
    assert_balanced(&svg);
    assert!(svg.contains("&lt;van&gt; &amp; &quot;co&quot;"));
    assert!(svg.contains("<title>a&lt;b &amp; c</title>"));
    assert!(svg.contains("hit &lt;van&gt; &amp; stop"));
    assert!(svg.contains("incidents &amp; &lt;stuff&gt;"));
    assert!(!svg.contains("<van>"));
}

#[test]
fn layers_in_insertion_order_with_legend_entries() {
    let w = world(MINIMAL);
    let mut scene = Scene::new(&w);
    let a = P::new(-15.0, -2.0);
    let b = P::new(0.0, 3.0);
    let c = P::new(15.0, -2.0);
    scene.tree(&[(a, b), (b, c), (a, c)], "start tree", "#1f77b4");
    scene.path(&[a, b, c], "smoothed path", "#e377c2", 0.2, false);
    scene.points(&[b], "points of interest", "#000000", 0.15);
    scene.circles(&[b], w.safety_radius(), "safety circles", "#9467bd");
    scene.segments(&[(a, b)], "tangents", "#8c564b", true);
    scene.trajectory(&[(a, 0.0), (b, 2.0), (c, 4.47)], 4.47, "tracked trajectory");
    let fp = w.spec.ego.footprint_corners(0.0, 0.0, 0.3);
    let fp = fp.map(|(x, y)| P::new(x, y));
    scene.footprints(&[fp], "ego footprints", "#2ca02c");
    scene.markers(&[(b, "collision".into())], "incidents", "#d62728");
    scene.obstacles_at(&w, 5.0);
    let svg = scene.to_svg();
    assert_balanced(&svg);
    let ids = [
        "layer1-start-tree",
        "layer2-smoothed-path",
        "layer3-points-of-interest",
        "layer4-safety-circles",
        "layer5-tangents",
        "layer6-tracked-trajectory",
        "layer7-ego-footprints",
        "layer8-incidents",
        "layer9-obstacles-at-t-5-s",
    ];
    let mut last = svg.find("id=\"base\"").unwrap();
    for id in ids {
        let k = svg
            .find(&format!("<g id=\"{id}\">"))
            .unwrap_or_else(|| panic!("{id} missing"));
        assert!(k > last, "{id} out of order");
        last = k;
    }
    let legend = &svg[svg.find("id=\"legend\"").unwrap()..];
    let mut last = 0;
    for label in [
        "start tree",
        "smoothed path",
        "points of interest",
        "safety circles",
        "tangents",
        "tracked trajectory (speed)",
        "ego footprints",
        "incidents",
        "obstacles at t = 5 s",
    ] {
        let k = legend
            .find(&format!(">{label}<"))
            .unwrap_or_else(|| panic!("legend lacks {label}"));
        assert!(k > last, "legend order at {label}");
        last = k;
    }
    assert!(legend.contains("4.47 m/s"));
    // a tree is one path element however many edges it has
    let tree = &svg[svg.find("layer1-start-tree").unwrap()..svg.find("layer2-").unwrap()];
    assert_eq!(tree.matches("<path").count(), 1);
    // moved or appeared obstacles are labelled at t, unchanged ones are not
    assert!(svg.contains("mover @ 5 s"));
    // the late block appeared at 3.5 s and is present at 5 s
    assert!(svg.contains("late @ 5 s"));
    assert!(!svg.contains("van @ 5 s"));
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let src = r#"(
        bounds: (min: (9.9e6, 9.9e6), max: (9.90001e6, 9.90002e6)),
        roads: [Rect(min: (9.9e6, 9.9e6), max: (9.90001e6, 9.90002e6))],
        start: (x: 9.900002e6, y: 9.900002e6),
        destination: (x: 9.900008e6, y: 9.900018e6),
    )"#;
    let w = world(src);
    let mut scene = Scene::new(&w);
    let nan = P::new(f64::NAN, 0.0);
    let inf = P::new(f64::INFINITY, f64::NEG_INFINITY);
    let p = P::new(9.900003e6, 9.900003e6);
    scene.tree(&[], "empty tree", "red");
    scene.tree(&[(nan, p), (p, p)], "odd tree", "red");
    scene.path(&[], "empty path", "blue", 0.1, true);
    scene.path(&[p], "one-point path", "blue", f64::NAN, false);
    scene.path(&[p, nan, p, inf, p], "split path", "blue", -1.0, true);
    scene.points(&[nan, inf, p], "pts", "black", f64::INFINITY);
    scene.circles(&[nan, p], f64::NAN, "circles", "purple");
    scene.segments(&[(nan, p), (p, p)], "segs", "brown", false);
    scene.trajectory(&[], f64::NAN, "empty traj");
    scene.trajectory(&[(p, f64::NAN), (nan, 1.0), (p, -3.0)], 0.0, "odd traj");
    scene.footprints(&[[nan, p, p, p]], "fp", "green");
    scene.markers(&[(nan, "x".into()), (p, String::new())], "marks", "red");
    scene.obstacles_at(&w, f64::NAN);
    scene.obstacles_at(&w, 1e300);
    let svg = scene.to_svg();
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
    assert_balanced(&svg);
    // coordinates are relative to the bounds, so they stay small
    assert!(!svg.contains("990000"));
    // the world is 10 m × 20 m: 45 px/m
    assert!((scene.px_per_m() - 45.0).abs() < 1e-9);
}

#[test]
fn colour_ramp_is_hex_and_monotone_in_ends() {
    for k in 0..=20 {
        let c = colour_ramp(k as f64 / 20.0);
        assert_eq!(c.len(), 7);
        assert!(c.starts_with('#') && c[1..].chars().all(|h| h.is_ascii_hexdigit()));
    }
    assert_eq!(colour_ramp(-1.0), colour_ramp(0.0));
    assert_eq!(colour_ramp(2.0), colour_ramp(1.0));
    assert_eq!(colour_ramp(f64::NAN), colour_ramp(0.0));
    assert_ne!(colour_ramp(0.0), colour_ramp(1.0));
}

#[test]
fn nice_scale_lengths() {
    assert_eq!(nice_length(12.0), 10.0);
    assert_eq!(nice_length(3.0), 2.0);
    assert_eq!(nice_length(0.07), 0.05);
    assert_eq!(nice_length(f64::NAN), 1.0);
}

#[test]
#[ignore = "writes /tmp/scene.svg for a visual check"]
fn render_left_turn_world() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/one_lane_left_turn.ron");
    let w = World::load(path).unwrap();
    let mut scene = Scene::new(&w);
    let s = P::new(w.spec.start.x, w.spec.start.y);
    let d = P::new(w.spec.destination.x, w.spec.destination.y);
    let mid = P::new(-8.0, -1.0);
    let mut edges = Vec::new();
    let mut prev = s;
    for k in 1..30 {
        let t = k as f64 / 30.0;
        let q = P::new(2.0 - 10.0 * t * t, -24.0 + 23.0 * t);
        edges.push((prev, q));
        edges.push((q, P::new(q.x + 1.5, q.y + 0.8)));
        prev = q;
    }
    scene.tree(&edges, "start tree", "#1f77b4");
    scene.tree(
        &[(d, P::new(-15.0, 0.5)), (P::new(-15.0, 0.5), mid)],
        "destination tree",
        "#ff7f0e",
    );
    scene.points(
        &[P::new(-9.0, 0.5), P::new(-6.75, 1.1)],
        "points of interest",
        "#000000",
        0.15,
    );
    scene.circles(
        &[P::new(-9.0, 0.5)],
        w.safety_radius(),
        "safety circles",
        "#9467bd",
    );
    scene.segments(
        &[(s, P::new(-8.0, -1.3)), (d, P::new(-9.5, -1.3))],
        "tangents",
        "#8c564b",
        true,
    );
    scene.points(&[mid], "intermediate goals", "#17becf", 0.35);
    let path_pts: Vec<P> = (0..=40)
        .map(|k| {
            let t = k as f64 / 40.0;
            let a = s.coords * (1.0 - t) * (1.0 - t)
                + mid.coords * 2.0 * t * (1.0 - t) * 1.4
                + d.coords * t * t;
            P::from(a - mid.coords * 0.4 * 2.0 * t * (1.0 - t))
        })
        .collect();
    scene.path(&path_pts, "smoothed path", "#e377c2", 0.15, false);
    let traj: Vec<(P, f64)> = path_pts
        .iter()
        .enumerate()
        .map(|(k, p)| {
            (
                P::new(p.x + 0.2, p.y),
                4.47 * (k as f64 / 40.0 * 3.0).min(1.0),
            )
        })
        .collect();
    scene.trajectory(&traj, w.spec.ego.max_speed, "tracked trajectory");
    let fps: Vec<[P; 4]> = path_pts
        .windows(2)
        .step_by(8)
        .map(|p| {
            let h = (p[1].y - p[0].y).atan2(p[1].x - p[0].x);
            w.spec
                .ego
                .footprint_corners(p[0].x, p[0].y, h)
                .map(|(x, y)| P::new(x, y))
        })
        .collect();
    scene.footprints(&fps, "ego footprints", "#2ca02c");
    scene.markers(
        &[(P::new(-10.0, 4.0), "near miss 0.3 m".into())],
        "incidents",
        "#d62728",
    );
    std::fs::write("/tmp/scene.svg", scene.to_svg()).unwrap();
}

#[test]
#[ignore = "writes /tmp/scene_minimal.svg for a visual check"]
fn render_minimal_world() {
    let w = world(MINIMAL);
    let mut scene = Scene::new(&w);
    scene.obstacles_at(&w, 5.0);
    std::fs::write("/tmp/scene_minimal.svg", scene.to_svg()).unwrap();
}

#[test]
fn lanes_are_drawn_with_markings_by_direction_and_arrows() {
    // a road with two eastbound lanes and one westbound lane
    let src = r#"(
        bounds: (min: (0.0, -8.0), max: (60.0, 8.0)),
        roads: [Rect(min: (0.0, -5.25), max: (60.0, 5.25))],
        lanes: [
            (id: "eb_right", road: Some("main"), centre: [(0.0, -3.5), (60.0, -3.5)], width: 3.5),
            (id: "eb_left", road: Some("main"), centre: [(0.0, 0.0), (60.0, 0.0)], width: 3.5),
            (id: "wb", road: Some("main"), centre: [(60.0, 3.5), (0.0, 3.5)], width: 3.5),
        ],
        start: (x: 5.0, y: -3.5),
        destination: (x: 55.0, y: -3.5),
    )"#;
    let svg = Scene::new(&world(src)).to_svg();
    assert_balanced(&svg);
    let lanes = &svg[svg.find("<g id=\"lanes\">").expect("a lanes group")..];
    let lanes = &lanes[..lanes.find("</g>").unwrap()];
    // one solid line (eb_left | wb) and one dashed (eb_right | eb_left), and arrows
    assert_eq!(lanes.matches("stroke=\"#e8c930\"").count(), 1, "{lanes}");
    assert_eq!(lanes.matches("stroke-dasharray").count(), 1, "{lanes}");
    assert!(lanes.contains("fill=\"#ffffff\""));
    // 60 m lanes: arrows at 7.5, 22.5, 37.5 and 52.5 m, so 4 per lane
    assert_eq!(lanes.matches('Z').count(), 12, "{lanes}");
    for label in [
        "lane line, opposite directions",
        "lane line, same direction",
        "lane direction of travel",
    ] {
        assert!(svg.contains(label), "legend lacks {label}");
    }
    // a world without lanes draws none and lists none
    let svg = Scene::new(&world(MINIMAL)).to_svg();
    assert!(!svg.contains("id=\"lanes\""));
    assert!(!svg.contains("lane direction"));
}
