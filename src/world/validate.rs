//! Semantic validation of a parsed world. Every problem names its field path.

use super::locate::Seg;
use super::schema::*;
use crate::geometry::{self, P};

/// A semantic problem before it is located in the source.
/// Most lanes a world may have (the route's lane graph compares every pair).
pub const MAX_LANES: usize = 1000;

#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub path: Vec<Seg>,
    pub context: Option<String>,
    pub message: String,
}

/// Largest coordinate magnitude accepted [m].
pub const MAX_COORD: f64 = 1.0e7;
/// Most obstacles accepted in one world.
pub const MAX_OBSTACLES: usize = 100_000;
/// The largest `planner.max_time_ms` [ms]: one hour per plan.
pub const MAX_TIME_MS: f64 = 3_600_000.0;
/// Most vertices in one polygon.
pub const MAX_VERTICES: usize = 1_000;
/// Most road pieces accepted in one world.
pub const MAX_ROAD_PIECES: usize = 100_000;

struct Checker {
    problems: Vec<Problem>,
    path: Vec<Seg>,
    context: Option<String>,
}

impl Checker {
    fn at<R>(&mut self, seg: Seg, f: impl FnOnce(&mut Self) -> R) -> R {
        self.path.push(seg);
        let r = f(self);
        self.path.pop();
        r
    }

    fn field<R>(&mut self, name: &str, f: impl FnOnce(&mut Self) -> R) -> R {
        self.at(Seg::Field(name.into()), f)
    }

    fn fail(&mut self, message: String) {
        self.problems.push(Problem {
            path: self.path.clone(),
            context: self.context.clone(),
            message,
        });
    }

    fn fail_at(&mut self, name: &str, message: String) {
        self.field(name, |c| c.fail(message));
    }

    fn finite(&mut self, name: &str, v: f64) -> bool {
        if !v.is_finite() {
            self.fail_at(name, format!("must be a finite number, got {v}"));
            return false;
        }
        if v.abs() > MAX_COORD {
            self.fail_at(
                name,
                format!(
                    "magnitude must be at most {MAX_COORD:e}, got {}",
                    show_number(v)
                ),
            );
            return false;
        }
        true
    }

    fn positive(&mut self, name: &str, v: f64) {
        if self.finite(name, v) && v <= 0.0 {
            self.fail_at(name, format!("must be > 0, got {v}"));
        }
    }

    fn non_negative(&mut self, name: &str, v: f64) {
        if self.finite(name, v) && v < 0.0 {
            self.fail_at(name, format!("must be >= 0, got {v}"));
        }
    }

    fn point(&mut self, name: &str, p: P2) -> bool {
        self.field(name, |c| {
            let a = c.at(Seg::Index(0), |c| c.finite_here(p.0));
            let b = c.at(Seg::Index(1), |c| c.finite_here(p.1));
            a && b
        })
    }

    fn finite_here(&mut self, v: f64) -> bool {
        if !v.is_finite() || v.abs() > MAX_COORD {
            self.fail(format!(
                "must be a finite number of magnitude at most {MAX_COORD:e}, got {}",
                show_number(v)
            ));
            return false;
        }
        true
    }

    fn polygon(&mut self, pts: &[P2], what: &str) -> bool {
        if pts.len() > MAX_VERTICES {
            self.fail(format!(
                "{what} has {} vertices, at most {MAX_VERTICES} allowed",
                pts.len()
            ));
            return false;
        }
        let mut ok = true;
        for (i, &(x, y)) in pts.iter().enumerate() {
            ok &= self.at(Seg::Index(i), |c| {
                let a = c.at(Seg::Index(0), |c| c.finite_here(x));
                let b = c.at(Seg::Index(1), |c| c.finite_here(y));
                a && b
            });
        }
        if !ok {
            return false;
        }
        let p: Vec<P> = pts.iter().map(|&(x, y)| P::new(x, y)).collect();
        if geometry::simplify(&p).len() < 3 {
            self.fail(format!(
                "{what} needs at least 3 distinct, non-collinear vertices (non-zero area), got {}",
                pts.len()
            ));
            return false;
        }
        if !geometry::is_convex(&p) {
            self.fail(format!("{what} must be convex"));
            return false;
        }
        true
    }
}

/// `v` for a message: in exponent form from 10¹⁶ on (the plain form of 1e300 is 301
/// digits), else as Rust prints it.
pub fn show_number(v: f64) -> String {
    if v.is_finite() && v.abs() >= 1e16 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Longest simulation step accepted [s] (the paper's loop runs at 10 Hz: 0.1 s).
const MAX_DT: f64 = 1.0;

pub(crate) fn validate(w: &WorldSpec) -> Vec<Problem> {
    let mut c = Checker {
        problems: Vec::new(),
        path: Vec::new(),
        context: None,
    };
    if w.name.as_deref().is_some_and(|n| n.trim().is_empty()) {
        c.fail_at(
            "name",
            "must not be empty (leave it out for the file's name)".into(),
        );
    }
    // bounds
    let b = w.bounds;
    let bounds_ok = c.field("bounds", |c| {
        let ok = c.point("min", b.min) & c.point("max", b.max);
        if ok && (b.min.0 >= b.max.0 || b.min.1 >= b.max.1) {
            c.fail(format!(
                "min {:?} must be below and left of max {:?}",
                b.min, b.max
            ));
            return false;
        }
        ok
    });
    // roads
    let mut roads_ok = true;
    c.field("roads", |c| {
        if w.roads.is_empty() {
            c.fail("must contain at least one road piece".into());
            roads_ok = false;
        }
        if w.roads.len() > MAX_ROAD_PIECES {
            c.fail(format!(
                "{} road pieces, at most {MAX_ROAD_PIECES} allowed",
                w.roads.len()
            ));
            roads_ok = false;
            return;
        }
        for (i, r) in w.roads.iter().enumerate() {
            roads_ok &= c.at(Seg::Index(i), |c| match r {
                RoadPiece::Rect { min, max } => {
                    let ok = c.point("min", *min) & c.point("max", *max);
                    if ok && (min.0 >= max.0 || min.1 >= max.1) {
                        c.fail(format!(
                            "Rect min {min:?} must be below and left of max {max:?} (zero-area road)"
                        ));
                        return false;
                    }
                    ok
                }
                RoadPiece::Polygon(pts) => c.polygon(pts, "road polygon"),
            });
        }
    });
    // lanes
    c.field("lanes", |c| {
        // the route compares every pair of lanes: bounded so that loading stays fast
        if w.lanes.len() > MAX_LANES {
            c.fail(format!(
                "{} lanes, at most {MAX_LANES} allowed",
                w.lanes.len()
            ));
            return;
        }
        let mut seen: Vec<&str> = Vec::new();
        for (i, l) in w.lanes.iter().enumerate() {
            c.at(Seg::Index(i), |c| {
                if l.id.trim().is_empty() {
                    c.fail_at("id", "must not be empty".into());
                } else if seen.contains(&l.id.as_str()) {
                    c.fail_at("id", format!("{:?} is used by another lane", l.id));
                }
                seen.push(&l.id);
                c.positive("width", l.width);
                c.field("centre", |c| {
                    if l.centre.len() > MAX_VERTICES {
                        c.fail(format!(
                            "{} points, at most {MAX_VERTICES} allowed",
                            l.centre.len()
                        ));
                        return;
                    }
                    let mut ok = true;
                    for (k, &(x, y)) in l.centre.iter().enumerate() {
                        ok &= c.at(Seg::Index(k), |c| {
                            let a = c.at(Seg::Index(0), |c| c.finite_here(x));
                            let b = c.at(Seg::Index(1), |c| c.finite_here(y));
                            a && b
                        });
                    }
                    let distinct = l
                        .centre
                        .windows(2)
                        .filter(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1) > 1e-6)
                        .count();
                    if ok && distinct == 0 {
                        c.fail(format!(
                            "needs at least 2 distinct points, got {} point(s), all at one place",
                            l.centre.len()
                        ));
                    }
                });
            });
        }
    });
    // ego
    let e = w.ego;
    let ego_ok = c.field("ego", |c| {
        let before = c.problems.len();
        for (n, v) in [
            ("length", e.length),
            ("width", e.width),
            ("wheelbase", e.wheelbase),
            ("max_speed", e.max_speed),
            ("max_accel", e.max_accel),
            ("max_decel", e.max_decel),
            ("max_steer_rate", e.max_steer_rate),
        ] {
            c.positive(n, v);
        }
        if c.finite("max_steer", e.max_steer)
            && !(e.max_steer > 0.0 && e.max_steer < std::f64::consts::FRAC_PI_2)
        {
            c.fail_at(
                "max_steer",
                format!("must be in (0, π/2) rad, got {}", e.max_steer),
            );
        }
        if c.problems.len() == before && e.wheelbase >= e.length {
            c.fail_at(
                "wheelbase",
                format!(
                    "must be shorter than length {}, got {}",
                    e.length, e.wheelbase
                ),
            );
        }
        if let Some(o) = e.rear_overhang
            && c.finite("rear_overhang", o)
            && (o < 0.0 || o + e.wheelbase > e.length)
        {
            c.fail_at(
                "rear_overhang",
                format!(
                    "must be in [0, length − wheelbase] = [0, {}], got {o}",
                    e.length - e.wheelbase
                ),
            );
        }
        c.problems.len() == before
    });
    // obstacles
    if w.obstacles.len() > MAX_OBSTACLES {
        c.fail_at(
            "obstacles",
            format!(
                "{} obstacles, at most {MAX_OBSTACLES} allowed",
                w.obstacles.len()
            ),
        );
    }
    let mut names = std::collections::HashMap::new();
    let mut obstacles_ok = true;
    for (i, o) in w.obstacles.iter().enumerate().take(MAX_OBSTACLES) {
        c.path = vec![Seg::Field("obstacles".into()), Seg::Index(i)];
        c.context = Some(format!("obstacles[{i}] {:?}", o.name));
        let before = c.problems.len();
        if o.name.trim().is_empty() {
            c.fail_at("name", "must not be empty".into());
        } else if let Some(j) = names.insert(o.name.as_str(), i) {
            c.fail_at(
                "name",
                format!(
                    "duplicate name {:?}, already used by obstacles[{j}]",
                    o.name
                ),
            );
        }
        c.field("kind", |c| match &o.kind {
            ObstacleKind::Vehicle { length, width } => {
                c.positive("length", *length);
                c.positive("width", *width);
            }
            ObstacleKind::Pothole(PotholeShape::Circle { radius }) => c.positive("radius", *radius),
            ObstacleKind::Pothole(PotholeShape::Polygon(pts)) => {
                c.polygon(pts, "pothole polygon");
            }
            ObstacleKind::Block(pts) => {
                c.polygon(pts, "block polygon");
            }
        });
        c.field("pose", |c| {
            c.finite("x", o.pose.x);
            c.finite("y", o.pose.y);
            c.finite("heading", o.pose.heading);
        });
        c.field("motion", |c| match &o.motion {
            Motion::Static => {}
            Motion::Route {
                waypoints, speed, ..
            } => {
                c.positive("speed", *speed);
                c.field("waypoints", |c| {
                    if waypoints.len() < 2 {
                        c.fail(format!(
                            "a route needs at least two waypoints, got {}",
                            waypoints.len()
                        ));
                    }
                    if waypoints.len() > MAX_VERTICES {
                        c.fail(format!("at most {MAX_VERTICES} waypoints allowed"));
                    }
                    for (k, p) in waypoints.iter().enumerate().take(MAX_VERTICES) {
                        c.at(Seg::Index(k), |c| {
                            c.at(Seg::Index(0), |c| c.finite_here(p.0));
                            c.at(Seg::Index(1), |c| c.finite_here(p.1));
                        });
                    }
                });
            }
            Motion::Trajectory { states, .. } => {
                c.field("states", |c| {
                    if states.is_empty() {
                        c.fail("a trajectory needs at least one state".to_string());
                    }
                    if states.len() > MAX_VERTICES {
                        c.fail(format!("at most {MAX_VERTICES} states allowed"));
                    }
                    let mut prev = f64::NEG_INFINITY;
                    for (k, s) in states.iter().enumerate().take(MAX_VERTICES) {
                        c.at(Seg::Index(k), |c| {
                            for (j, v) in [s.0, s.1, s.2, s.3].into_iter().enumerate() {
                                c.at(Seg::Index(j), |c| c.finite_here(v));
                            }
                            if s.0.is_finite() && (s.0 < 0.0 || s.0 <= prev) {
                                c.at(Seg::Index(0), |c| {
                                    c.fail(format!(
                                        "state times must be >= 0 and strictly increasing, got {} after {prev}",
                                        s.0
                                    ))
                                });
                            }
                        });
                        prev = s.0;
                    }
                });
            }
            Motion::Velocity { vx, vy } => {
                c.finite("vx", *vx);
                c.finite("vy", *vy);
            }
        });
        if let Some(a) = o.appear_at {
            c.non_negative("appear_at", a);
        }
        if let Some(v) = o.vanish_at {
            c.positive("vanish_at", v);
            if let Some(a) = o.appear_at
                && a.is_finite()
                && v.is_finite()
                && v <= a
            {
                c.fail_at(
                    "vanish_at",
                    format!("must be after appear_at ({a}), got {v}"),
                );
            }
        }
        obstacles_ok &= c.problems.len() == before;
    }
    c.path.clear();
    c.context = None;
    // start / destination
    let world_ok = bounds_ok && roads_ok && ego_ok && obstacles_ok;
    let polys: Vec<Vec<P>> = if roads_ok {
        w.roads.iter().map(road_polygon).collect()
    } else {
        Vec::new()
    };
    let on_road = |p: &P| polys.iter().any(|r| geometry::convex_contains(r, p));
    let in_bounds = |p: &P| p.x >= b.min.0 && p.x <= b.max.0 && p.y >= b.min.1 && p.y <= b.max.1;
    let blocked_by = |p: &P| -> Option<&str> {
        w.obstacles.iter().take(MAX_OBSTACLES).find_map(|o| {
            if o.appear_at.is_some_and(|a| a > 0.0) {
                return None;
            }
            let s = o.shape_at_pose(&o.pose_at(0.0));
            s.contains(p).then_some(o.name.as_str())
        })
    };
    c.field("start", |c| {
        let s = w.start;
        let ok = c.finite("x", s.x) & c.finite("y", s.y) & c.finite("heading", s.heading);
        if !(ok && world_ok) {
            return;
        }
        let corners = e.footprint_corners(s.x, s.y, s.heading);
        let mut pts: Vec<P> = corners.iter().map(|&(x, y)| P::new(x, y)).collect();
        pts.push(P::new(s.x, s.y));
        if let Some(p) = pts.iter().find(|p| !in_bounds(p)) {
            c.fail(format!(
                "ego footprint at the start leaves the bounds at ({:.2}, {:.2})",
                p.x, p.y
            ));
        } else if let Some(p) = pts.iter().find(|p| !on_road(p)) {
            c.fail(format!(
                "ego footprint at the start is off the roads at ({:.2}, {:.2})",
                p.x, p.y
            ));
        } else if let Some(n) = pts.iter().find_map(&blocked_by) {
            c.fail(format!(
                "ego footprint at the start is inside obstacle {n:?}"
            ));
        }
    });
    c.field("destination", |c| {
        let d = w.destination;
        let ok = c.finite("x", d.x) & c.finite("y", d.y);
        if let Some(h) = d.heading {
            c.finite("heading", h);
        }
        c.positive("tolerance", d.tolerance);
        if !(ok && world_ok) {
            return;
        }
        let p = P::new(d.x, d.y);
        if !in_bounds(&p) {
            c.fail(format!("({}, {}) is outside the bounds", d.x, d.y));
        } else if !on_road(&p) {
            c.fail(format!("({}, {}) is off the roads", d.x, d.y));
        } else if let Some(n) = blocked_by(&p) {
            c.fail(format!("({}, {}) is inside obstacle {n:?}", d.x, d.y));
        }
    });
    // sensing
    c.field("sensing", |c| {
        let s = w.sensing;
        c.positive("range", s.range);
        c.positive("outline_spacing", s.outline_spacing);
        let min = crate::geometry::MIN_OUTLINE_SPACING;
        if s.outline_spacing > 0.0 && s.outline_spacing < min {
            c.fail_at(
                "outline_spacing",
                format!(
                    "must be at least {min} m (the finest outline the sensor makes), got {}",
                    s.outline_spacing
                ),
            );
        }
        if let Some(f) = s.fov
            && c.finite("fov", f)
            && !(f > 0.0 && f <= std::f64::consts::TAU)
        {
            c.fail_at("fov", format!("must be in (0, 2π] rad, got {f}"));
        }
    });
    // planner
    c.field("planner", |c| {
        let p = w.planner;
        if p.max_iterations == 0 {
            c.fail_at("max_iterations", "must be at least 1".into());
        }
        if p.max_iterations > 10_000_000 {
            c.fail_at("max_iterations", "must be at most 10000000".into());
        }
        if let Some(t) = p.max_time_ms {
            // a budget [ms]: say so, rather than the generic bound on coordinates
            if !(t > 0.0 && t <= MAX_TIME_MS) {
                c.fail_at(
                    "max_time_ms",
                    format!(
                        "the wall-time budget per plan must be a number of milliseconds in (0, {MAX_TIME_MS}] (one hour), got {}",
                        if t.abs() >= 1e9 { format!("{t:e}") } else { t.to_string() }
                    ),
                );
            }
        }
        c.positive("step_time", p.step_time);
        if p.steer_samples == 0 || p.steer_samples > 64 {
            c.fail_at(
                "steer_samples",
                format!("must be in 1..=64, got {}", p.steer_samples),
            );
        }
        if let Some(v) = p.tree_speed {
            c.positive("tree_speed", v);
        }
        c.positive("manoeuvre_speed", p.manoeuvre_speed);
        if !(0.0..=1.0).contains(&p.explore_fraction) {
            c.fail_at(
                "explore_fraction",
                format!("must be in [0, 1], got {}", p.explore_fraction),
            );
        }
        c.non_negative("bias", p.bias);
        c.positive("sigma", p.sigma);
        c.positive("ppm_cell", p.ppm_cell);
        c.non_negative("ppm_obstacle_band", p.ppm_obstacle_band);
        if c.finite("ppm_obstacle_factor", p.ppm_obstacle_factor)
            && !(p.ppm_obstacle_factor > 0.0 && p.ppm_obstacle_factor <= 1.0)
        {
            c.fail_at(
                "ppm_obstacle_factor",
                format!("must be in (0, 1], got {}", p.ppm_obstacle_factor),
            );
        }
        c.positive("check_resolution", p.check_resolution);
        c.non_negative("curb_margin", p.curb_margin);
        c.positive("connect_distance", p.connect_distance);
        if p.subtree_iterations == 0 {
            c.fail_at("subtree_iterations", "must be at least 1".into());
        }
    });
    // tracker
    c.field("tracker", |c| {
        let t = w.tracker;
        c.non_negative("stanley_k", t.stanley_k);
        c.positive("stanley_soft", t.stanley_soft);
        if t.horizon == 0 || t.horizon > 200 {
            c.fail_at("horizon", format!("must be in 1..=200, got {}", t.horizon));
        }
        if t.control_horizon == 0 || t.control_horizon > t.horizon {
            c.fail_at(
                "control_horizon",
                format!(
                    "must be in 1..=horizon ({}), got {}",
                    t.horizon, t.control_horizon
                ),
            );
        }
        c.non_negative("w_position", t.w_position);
        c.non_negative("w_curvature", t.w_curvature);
        c.non_negative("w_speed", t.w_speed);
        c.non_negative("w_smooth", t.w_smooth);
        c.non_negative("max_lateral_accel", t.max_lateral_accel);
        c.non_negative("slow_clearance", t.slow_clearance);
        c.non_negative("slow_speed", t.slow_speed);
    });
    // sim
    c.field("sim", |c| {
        let s = w.sim;
        c.positive("dt", s.dt);
        if s.dt > MAX_DT {
            c.fail_at(
                "dt",
                format!("must be at most {MAX_DT} s (a physics step of the car), got {}", s.dt),
            );
        }
        c.positive("time_limit", s.time_limit);
        if s.time_limit.is_finite() && s.dt.is_finite() && s.dt > 0.0 && s.time_limit / s.dt > 1.0e6
        {
            c.fail_at(
                "time_limit",
                format!(
                    "{} s at dt {} s is over a million steps",
                    s.time_limit, s.dt
                ),
            );
        }
        if let Some(r) = s.safety_radius
            && c.finite("safety_radius", r)
            && e.width.is_finite()
            && r < e.width / 2.0
        {
            c.fail_at(
                "safety_radius",
                format!(
                    "must be at least half the ego width ({} m): the safety circle is measured from the centre line, got {r}",
                    e.width / 2.0
                ),
            );
        }
        c.field("disturbances", |c| {
            let d = s.disturbances;
            c.non_negative("steer_noise", d.steer_noise);
            c.non_negative("speed_noise", d.speed_noise);
            c.finite("steer_bias", d.steer_bias);
        });
    });
    if let Some(x) = &w.expect {
        c.field("expect", |c| {
            if let Some(o) = &x.outcome {
                // every `episode::Outcome::name` (a test there checks the two agree)
                const OUTCOMES: [&str; 7] = [
                    "reached",
                    "collision",
                    "pothole",
                    "off_road",
                    "timeout",
                    "no_path",
                    "invalid_start",
                ];
                if !OUTCOMES.contains(&o.as_str()) {
                    c.fail_at("outcome", format!("must be one of {OUTCOMES:?}, got {o:?}"));
                }
            }
            if let Some(v) = x.max_cross_track_error {
                c.non_negative("max_cross_track_error", v);
            }
            if let Some(v) = x.min_clearance {
                c.finite("min_clearance", v);
            }
            if let Some(v) = x.max_time_to_goal {
                c.positive("max_time_to_goal", v);
            }
        });
    }
    c.problems
}
