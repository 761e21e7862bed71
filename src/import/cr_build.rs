//! Builds the prrtc world of a parsed CommonRoad scenario: lanelets → lanes and convex road
//! pieces, the planning problem → start (rear axle) and destination, obstacles
//! (`cr_obstacles`), and writes and loads it.

use std::collections::HashMap;

use super::ImportError;
use super::cr_model::{CrShape, Imported, Lanelet, Options, Position, Problem, Scenario};
use super::cr_obstacles::{self, mid_angle, shape_centre, state_point};
use super::cr_origin::{Origin, Origins};
use super::emit::{self, LaneOut, WorldOut, r4};
use crate::geometry::{self, P, V};
use crate::planning::params::PlannerConfig;
use crate::vehicle::VehicleParams;
use crate::world::World;

/// Lanelet bound points closer than this are merged into one before the road pieces are
/// built [m], so neighbouring lanelets share their boundary exactly (the loader's curbs
/// also merge edges this close: `world::ROAD_WELD`).
pub const VERTEX_WELD: f64 = 0.05;

/// Margin the ego footprint keeps from the end of a lanelet with no predecessor
/// (start) or successor (destination) beyond the curb margin, before the lanelet is
/// extended [m].
const END_MARGIN: f64 = 0.5;

/// A point this close to a lanelet's outline is on the lanelet [m] (a goal centred exactly
/// on its end edge).
const ON_EDGE: f64 = 1e-3;

/// Smallest destination tolerance written [m] (a smaller goal region is enlarged).
const MIN_TOLERANCE: f64 = 0.5;

/// A lanelet with bounds of equal point count.
struct Lane {
    id: String,
    left: Vec<P>,
    right: Vec<P>,
    has_pred: bool,
    has_succ: bool,
    adjacent: Vec<String>,
}

impl Lane {
    fn centre(&self) -> Vec<P> {
        self.left
            .iter()
            .zip(&self.right)
            .map(|(l, r)| P::from((l.coords + r.coords) / 2.0))
            .collect()
    }

    fn quads(&self) -> impl Iterator<Item = [P; 4]> + '_ {
        (0..self.left.len() - 1).map(|i| {
            [
                self.right[i],
                self.right[i + 1],
                self.left[i + 1],
                self.left[i],
            ]
        })
    }

    fn contains(&self, p: &P) -> bool {
        self.quads().any(|q| in_polygon(&q, p))
    }

    /// Whether `p` is inside the lanelet or on its outline (within [`ON_EDGE`]): a goal
    /// centred exactly on a lanelet's end edge is on it.
    fn holds(&self, p: &P) -> bool {
        self.contains(p)
            || self.quads().any(|q| {
                (0..4)
                    .any(|i| geometry::point_segment_distance(*p, q[i], q[(i + 1) % 4]) <= ON_EDGE)
            })
    }

    /// Arc length of the projection of `p` on the centre line, the centre line's length and
    /// its direction there.
    fn project(&self, p: &P) -> (f64, f64, V) {
        let c = self.centre();
        let (mut best, mut s_best, mut dir) = (f64::INFINITY, 0.0, V::new(1.0, 0.0));
        let mut s = 0.0;
        for w in c.windows(2) {
            let d = w[1] - w[0];
            let l = d.norm();
            if l < 1e-9 {
                continue;
            }
            let t = ((p - w[0]).dot(&d) / (l * l)).clamp(0.0, 1.0);
            let dist = (w[0] + d * t - p).norm();
            if dist < best {
                (best, s_best, dir) = (dist, s + t * l, d / l);
            }
            s += l;
        }
        (s_best, s, dir)
    }

    fn end_dir(&self, front: bool) -> V {
        let c = self.centre();
        let d = if front {
            c[c.len() - 1] - c[c.len() - 2]
        } else {
            c[1] - c[0]
        };
        if d.norm() > 1e-9 {
            d.normalize()
        } else {
            V::new(1.0, 0.0)
        }
    }

    /// Extends the lanelet by `ext` [m] at its start (`front` false) or its end.
    fn extend(&mut self, ext: f64, front: bool) {
        let d = self.end_dir(front) * ext;
        if front {
            let (l, r) = (
                self.left[self.left.len() - 1],
                self.right[self.right.len() - 1],
            );
            self.left.push(l + d);
            self.right.push(r + d);
        } else {
            let (l, r) = (self.left[0], self.right[0]);
            self.left.insert(0, l - d);
            self.right.insert(0, r - d);
        }
    }
}

/// Even-odd point in polygon.
fn in_polygon(poly: &[P], p: &P) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
            if p.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// `pts` resampled to `n` points at equal arc-length fractions.
fn resample(pts: &[P], n: usize) -> Vec<P> {
    let mut cum = vec![0.0];
    for w in pts.windows(2) {
        cum.push(cum[cum.len() - 1] + (w[1] - w[0]).norm());
    }
    let total = cum[cum.len() - 1].max(1e-12);
    (0..n)
        .map(|k| {
            let s = total * k as f64 / (n - 1) as f64;
            let i = cum.partition_point(|&c| c < s).clamp(1, pts.len() - 1);
            let l = cum[i] - cum[i - 1];
            let t = if l > 1e-12 { (s - cum[i - 1]) / l } else { 0.0 };
            pts[i - 1] + (pts[i] - pts[i - 1]) * t.clamp(0.0, 1.0)
        })
        .collect()
}

/// Merges points closer than [`VERTEX_WELD`] into the first one seen.
struct Welder {
    cells: HashMap<(i64, i64), Vec<P>>,
}

impl Welder {
    fn weld(&mut self, p: P) -> P {
        let key = |p: &P| {
            (
                (p.x / VERTEX_WELD).floor() as i64,
                (p.y / VERTEX_WELD).floor() as i64,
            )
        };
        let (cx, cy) = key(&p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(v) = self.cells.get(&(cx + dx, cy + dy))
                    && let Some(q) = v.iter().find(|q| (*q - p).norm() <= VERTEX_WELD)
                {
                    return *q;
                }
            }
        }
        let p = P::new(r4(p.x), r4(p.y));
        self.cells.entry((cx, cy)).or_default().push(p);
        p
    }
}

/// The convex road pieces of one quad (rounded as written): the quad when convex, else
/// its two triangles; degenerate parts are left out.
fn pieces(q: &[P; 4]) -> Vec<Vec<P>> {
    let quad = geometry::ccw(q);
    if quad.len() >= 3 && geometry::is_convex(&quad) {
        return vec![quad];
    }
    // split along the diagonal whose triangles have the same orientation
    let tri = |a: P, b: P, c: P| geometry::signed_area2(&[a, b, c]);
    let (t1, t2) = if tri(q[0], q[1], q[2]).signum() == tri(q[0], q[2], q[3]).signum() {
        ([q[0], q[1], q[2]], [q[0], q[2], q[3]])
    } else {
        ([q[0], q[1], q[3]], [q[1], q[2], q[3]])
    };
    [t1, t2]
        .iter()
        .map(|t| geometry::ccw(t))
        .filter(|t| {
            t.len() == 3 && geometry::signed_area2(t).abs() > 2e-6 && geometry::is_convex(t)
        })
        .collect()
}

/// The CommonRoad pose of the vehicle centre → the prrtc rear axle (x, y) [m].
fn rear_axle(c: P, heading: f64, ego: &VehicleParams) -> P {
    c - V::new(heading.cos(), heading.sin()) * ego.centre_offset()
}

struct Goal {
    centre: P,
    heading: Option<f64>,
    tolerance: f64,
}

fn goal(
    pp: &Problem,
    lanes: &[Lane],
    notes: &mut Vec<String>,
    file: &str,
) -> Result<Goal, ImportError> {
    if pp.goals.len() > 1 {
        notes.push(format!(
            "planning problem {}: {} goal states; the first is imported",
            pp.id,
            pp.goals.len()
        ));
    }
    let g = &pp.goals[0];
    let lane_at = |p: &P| {
        lanes
            .iter()
            .find(|l| l.contains(p))
            .or_else(|| lanes.iter().find(|l| l.holds(p)))
    };
    let (centre, tol, mut heading) = match &g.position {
        Some(Position::Point(p)) => (*p, MIN_TOLERANCE, None),
        Some(Position::Shapes(v)) => {
            if v.len() > 1 {
                notes.push(format!("goal: {} shapes; the first is imported", v.len()));
            }
            let s = &v[0];
            let tol = match s {
                CrShape::Rect { length, width, .. } => length.min(*width) / 2.0,
                CrShape::Circle { radius, .. } => *radius,
                CrShape::Polygon(pts) => {
                    let p = geometry::ccw(pts);
                    let c = shape_centre(s);
                    (0..p.len())
                        .map(|i| geometry::point_segment_distance(c, p[i], p[(i + 1) % p.len()]))
                        .fold(f64::INFINITY, f64::min)
                }
            };
            (shape_centre(s), tol, None)
        }
        Some(Position::Lanelets(ids)) => {
            let Some(l) = lanes.iter().find(|l| l.id == ids[0]) else {
                return Err(ImportError::Scenario {
                    file: file.into(),
                    message: format!("goal: lanelet {} does not exist", ids[0]),
                });
            };
            if ids.len() > 1 {
                notes.push(format!(
                    "goal: {} lanelets; the first ({}) is imported",
                    ids.len(),
                    ids[0]
                ));
            }
            // the middle of its centre line, within half its width
            let c = l.centre();
            let mid = resample(&c, 3)[1];
            let w = (l.left[l.left.len() / 2] - l.right[l.right.len() / 2]).norm();
            let (_, _, dir) = l.project(&mid);
            (mid, w / 2.0, Some(dir.y.atan2(dir.x)))
        }
        None => {
            return Err(ImportError::Scenario {
                file: file.into(),
                message: format!(
                    "planning problem {}: the goal state has no position (a survival scenario); prrtc needs a destination",
                    pp.id
                ),
            });
        }
    };
    if let Some(o) = g.orientation {
        heading = Some(mid_angle(o));
    } else if heading.is_none()
        && let Some(l) = lane_at(&centre)
    {
        let (_, _, dir) = l.project(&centre);
        heading = Some(dir.y.atan2(dir.x));
        notes.push(format!(
            "goal: no orientation; the destination heading is lanelet {}'s direction",
            l.id
        ));
    }
    let tolerance = if tol < MIN_TOLERANCE {
        notes.push(format!(
            "goal: region {tol:.2} m across its inscribed circle's radius, enlarged to {MIN_TOLERANCE} m"
        ));
        MIN_TOLERANCE
    } else {
        tol
    };
    Ok(Goal {
        centre,
        heading,
        tolerance,
    })
}

/// Extends the lanelet holding `c` when the ego footprint centred there (heading `h`)
/// would leave the mapped road at its open start (`front` false) or end.
fn fit(
    lanes: &mut [Lane],
    c: P,
    ego: &VehicleParams,
    margin: f64,
    front: bool,
    what: &str,
    notes: &mut Vec<String>,
) {
    let k = lanes
        .iter()
        .position(|l| l.contains(&c))
        .or_else(|| lanes.iter().position(|l| l.holds(&c)));
    let Some(l) = k.map(|k| &mut lanes[k]) else {
        return;
    };
    let need = ego.length / 2.0 + margin + END_MARGIN;
    let (s, len, _) = l.project(&c);
    let have = if front { len - s } else { s };
    let open = if front { !l.has_succ } else { !l.has_pred };
    if open && have < need {
        let ext = need - have;
        l.extend(ext, front);
        notes.push(format!(
            "lanelet {} extended {} by {ext:.2} m so the ego footprint at the {what} is on the road",
            l.id,
            if front { "forwards" } else { "backwards" }
        ));
    }
}

/// The world of `sc`.
pub(crate) fn build(
    sc: &Scenario,
    file: &str,
    source_name: &str,
    opts: &Options,
) -> Result<Imported, ImportError> {
    let scen_err = |message: String| ImportError::Scenario {
        file: file.into(),
        message,
    };
    let pp = match &opts.planning_problem {
        Some(id) => sc.problems.iter().find(|p| &p.id == id).ok_or_else(|| {
            scen_err(format!(
                "no planning problem {id}; the file has: {}",
                sc.problems
                    .iter()
                    .map(|p| p.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?,
        None => sc
            .problems
            .first()
            .ok_or_else(|| scen_err("the scenario has no <planningProblem>".into()))?,
    };
    if sc.lanelets.is_empty() {
        return Err(scen_err(
            "the scenario has no <lanelet>: no road to drive on".into(),
        ));
    }
    let mut notes: Vec<String> = sc.skipped.clone();
    if sc.problems.len() > 1 {
        notes.push(format!(
            "{} planning problems; {} is imported (--planning-problem ID picks another)",
            sc.problems.len(),
            pp.id
        ));
    }
    let ego = VehicleParams::default();
    let margin = PlannerConfig::default().curb_margin;
    let ids: std::collections::HashSet<&str> = sc.lanelets.iter().map(|l| l.id.as_str()).collect();
    let mut lanes: Vec<Lane> = sc.lanelets.iter().map(|l| lane(l, &ids)).collect();

    // the planning problem
    let c0 = state_point(&pp.initial).unwrap_or(P::origin());
    let h0 = match pp.initial.orientation {
        Some(o) => mid_angle(o),
        None => {
            notes.push("initial state: no orientation; heading 0".into());
            0.0
        }
    };
    let t0 = pp.initial.time.map(|t| t.0).unwrap_or(0.0);
    let g = goal(pp, &lanes, &mut notes, file)?;
    fit(&mut lanes, c0, &ego, margin, false, "start", &mut notes);
    if g.heading.is_some() {
        fit(
            &mut lanes,
            g.centre,
            &ego,
            margin,
            true,
            "destination",
            &mut notes,
        );
    }
    // welded bounds, then pieces and lanes
    let mut welder = Welder {
        cells: HashMap::new(),
    };
    for l in &mut lanes {
        for p in l.left.iter_mut().chain(l.right.iter_mut()) {
            *p = welder.weld(*p);
        }
    }
    let mut roads: Vec<Vec<P>> = Vec::new();
    let mut road_origins = Vec::new();
    for (l, src) in lanes.iter().zip(&sc.lanelets) {
        for q in l.quads() {
            roads.extend(pieces(&q));
        }
        road_origins.resize_with(roads.len(), || Origin {
            at: src.at,
            what: format!("lanelet {}", src.id),
        });
    }
    let lanes_out = lanes_of(&lanes, &mut notes);
    let (obstacles, obstacle_origins) = cr_obstacles::convert(sc, t0, &mut notes);
    let origins = Origins {
        start: Origin {
            at: pp.initial.at,
            what: format!("planningProblem {}: initialState", pp.id),
        },
        destination: Origin {
            at: pp.goals[0].at,
            what: format!("planningProblem {}: goalState", pp.id),
        },
        obstacles: obstacle_origins,
        roads: road_origins,
    };

    let start = rear_axle(c0, h0, &ego);
    let dest = match g.heading {
        Some(h) => rear_axle(g.centre, h, &ego),
        None => g.centre,
    };
    // bounds: everything recorded, with room around it
    let mut all: Vec<P> = roads.iter().flatten().copied().collect();
    all.extend([start, dest, c0, g.centre]);
    for o in &obstacles {
        all.push(P::new(o.pose.x, o.pose.y));
        if let crate::world::Motion::Trajectory { states, .. } = &o.motion {
            all.extend(states.iter().map(|s| P::new(s.1, s.2)));
        }
    }
    let (lo, hi) = geometry::aabb_of(&all);
    let pad = 10.0;
    let bounds = (
        P::new((lo.x - pad).floor(), (lo.y - pad).floor()),
        P::new((hi.x + pad).ceil(), (hi.y + pad).ceil()),
    );
    let max_time_to_goal = pp.goals[0].time.map(|(_, hi)| (hi - t0) * sc.dt);
    if pp.goals[0].velocity.is_some() {
        notes.push("goal: the velocity window is not imported (prrtc's goal is a position)".into());
    }
    if pp.goals[0].orientation.is_some() {
        notes.push("goal: the orientation window's midpoint is the destination heading (the window itself is not checked)".into());
    }
    if let Some(v) = pp
        .initial
        .velocity
        .map(|v| (v.0 + v.1) / 2.0)
        .filter(|v| v.abs() > 1e-6)
    {
        notes.push(format!(
            "initial velocity {v:.2} m/s not imported: the ego starts at rest"
        ));
    }
    let time_limit = max_time_to_goal.map_or(60.0, |t| t.max(60.0));
    // a start closer to the road's edge than the planner's curb margin (CommonRoad starts
    // need not be centred in the lane): a smaller margin, so the world loads
    let config = PlannerConfig::default();
    let clearance = start_curb_clearance(&roads, &ego, start, h0);
    let need = config.curb_margin + config.check_resolution / 2.0;
    let curb_margin = (clearance < need + 0.01).then(|| {
        let m = ((clearance - config.check_resolution / 2.0 - 0.02) * 100.0).floor() / 100.0;
        let m = m.max(0.0);
        notes.push(format!(
            "the start's footprint is {clearance:.2} m from the road's edge: planner.curb_margin {m:.2} m instead of {:.2} m",
            config.curb_margin
        ));
        m
    });
    let licence = opts
        .licence
        .clone()
        .or_else(|| sc.licence.clone())
        .unwrap_or_else(|| "not stated in the file".into());
    let mut header = vec![
        format!(
            "Imported from {source_name} by `prrtc import commonroad` (prrtc {}).",
            env!("CARGO_PKG_VERSION")
        ),
        format!(
            "Source: CommonRoad {} scenario {:?} by {} ({}), {}, {}.",
            sc.version, sc.benchmark_id, sc.author, sc.affiliation, sc.source, sc.date
        ),
        format!("Licence of the source scenario: {licence}."),
        format!(
            "Planning problem {}; start and destination are the rear axle ({:.2} m behind CommonRoad's vehicle centre).",
            pp.id,
            ego.centre_offset()
        ),
    ];
    header.extend(notes.iter().map(|n| format!("note: {n}")));
    let name = if sc.benchmark_id.is_empty() {
        source_name.trim_end_matches(".xml").to_string()
    } else {
        sc.benchmark_id.clone()
    };
    let out = WorldOut {
        header,
        name,
        bounds,
        roads,
        lanes: lanes_out,
        start: (start.x, start.y, h0),
        destination: (dest.x, dest.y, g.heading, g.tolerance),
        obstacles,
        time_limit,
        max_time_to_goal,
        curb_margin,
    };
    let ron = emit::ron(&out);
    let world = World::from_ron_named(&ron, &format!("<imported {file}>"))
        .map_err(|e| origins.world_error(file, e))?;
    Ok(Imported { ron, world, notes })
}

/// Distance of the ego footprint at rear-axle pose `start`, `heading` from the curbs of
/// `roads` [m] (0 when it crosses one).
fn start_curb_clearance(roads: &[Vec<P>], ego: &VehicleParams, start: P, heading: f64) -> f64 {
    let Ok(curbs) = geometry::union_boundary_welded(
        roads,
        crate::world::ROAD_WELD,
        crate::world::MAX_CURB_WORK,
    ) else {
        return f64::INFINITY;
    };
    let fp: Vec<P> = ego
        .footprint_corners(start.x, start.y, heading)
        .iter()
        .map(|&(x, y)| P::new(x, y))
        .collect();
    let mut d = f64::INFINITY;
    for (a, b) in &curbs {
        for k in 0..4 {
            let (c, e) = (fp[k], fp[(k + 1) % 4]);
            if geometry::segment_intersection(*a, *b, c, e).is_some() {
                return 0.0;
            }
            d = d
                .min(geometry::point_segment_distance(*a, c, e))
                .min(geometry::point_segment_distance(*b, c, e))
                .min(geometry::point_segment_distance(c, *a, *b))
                .min(geometry::point_segment_distance(e, *a, *b));
        }
    }
    d
}

fn lane(l: &Lanelet, ids: &std::collections::HashSet<&str>) -> Lane {
    let n = l.left.len().max(l.right.len());
    let resampled = |v: &Vec<P>| {
        if v.len() == n {
            v.clone()
        } else {
            resample(v, n)
        }
    };
    Lane {
        id: l.id.clone(),
        left: resampled(&l.left),
        right: resampled(&l.right),
        has_pred: l.predecessors.iter().any(|p| ids.contains(p.as_str())),
        has_succ: l.successors.iter().any(|p| ids.contains(p.as_str())),
        adjacent: l
            .adjacent
            .iter()
            .filter(|a| ids.contains(a.as_str()))
            .cloned()
            .collect(),
    }
}

/// Lanes: centre line (at most the loader's 1000 points), median width, and the road of
/// the lanelets joined by adjacency.
fn lanes_of(lanes: &[Lane], notes: &mut Vec<String>) -> Vec<LaneOut> {
    // union-find over adjacency
    let index: HashMap<&str, usize> = lanes
        .iter()
        .enumerate()
        .map(|(i, l)| (l.id.as_str(), i))
        .collect();
    let mut parent: Vec<usize> = (0..lanes.len()).collect();
    fn root(p: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for (i, l) in lanes.iter().enumerate() {
        for a in &l.adjacent {
            if let Some(&j) = index.get(a.as_str()) {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut size = vec![0usize; lanes.len()];
    for i in 0..lanes.len() {
        let r = root(&mut parent, i);
        size[r] += 1;
    }
    let mut out = Vec::new();
    for (i, l) in lanes.iter().enumerate() {
        let mut c: Vec<P> = Vec::new();
        for p in l.centre() {
            let p = P::new(r4(p.x), r4(p.y));
            if c.last().is_none_or(|q| (q - p).norm() > 1e-3) {
                c.push(p);
            }
        }
        if c.len() < 2 {
            notes.push(format!(
                "lanelet {}: centre line shorter than 1 mm: no lane",
                l.id
            ));
            continue;
        }
        if c.len() > crate::world::MAX_VERTICES {
            let last = c[c.len() - 1];
            let step = c.len().div_ceil(crate::world::MAX_VERTICES - 1);
            c = c.iter().step_by(step).copied().collect();
            c.push(last);
        }
        let mut w: Vec<f64> = l
            .left
            .iter()
            .zip(&l.right)
            .map(|(a, b)| (a - b).norm())
            .collect();
        w.sort_by(f64::total_cmp);
        let width = w[w.len() / 2].max(0.1);
        let r = root(&mut parent, i);
        out.push(LaneOut {
            id: format!("l{}", l.id),
            road: (size[r] > 1).then(|| format!("road{}", lanes[r].id)),
            centre: c,
            width,
        });
    }
    out
}
