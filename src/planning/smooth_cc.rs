//! Shortcutting plus continuous-curvature smoothing (the lanes issue, item 4): the default
//! path simplifier; the paper's piecewise Bezier ([`super::simplify::PiecewiseBezier`])
//! stays selectable with `planner.smoothing: Bezier`.
//!
//! 1. **Shortcut.** From each raw node, the farthest of the nodes [`WINDOW`], [`WINDOW`]/2,
//!    …, 2 ahead that a [`join::join`] reaches — a curvature-bounded Dubins curve whose turning radius
//!    needs no more steering change than one tree motion, collision-checked with the safety
//!    margin — replaces the nodes in between, provided it is shorter and (in a world with
//!    lanes) drives no more metres against a lane's direction than the part it replaces
//!    and strays no farther (by more than 0.1 m) from the route's centre line.
//!    This removes the tree's detours and wiggles (the S-bends of a random tree).
//! 2. **Continuous curvature.** The shortcut path is resampled every [`KNOT`] metres and
//!    those points are the control points of a uniform cubic B-spline, clamped at both
//!    ends: the curve is C² (curvature continuous), stays within the control polygon's convex
//!    hull, and spreads every curvature step of the arcs and straights over three knot
//!    spans, so the curvature changes at most ≈ κ_max / (3·[`KNOT`]) per metre — a bounded
//!    curvature rate. It is sampled every [`super::simplify::SMOOTH_SPACING`].
//! 3. **Re-check.** The curve is checked with the footprint and the safety margin at 4×
//!    the checker's resolution (it is new geometry between checked tree states), and for being followable ([`followable`]: curvature within the
//!    steering limit, steering change per metre within max_steer_rate / manoeuvre_speed).
//!    If it is not followable, the knots are halved once; the first collision-free curve is
//!    kept when neither is followable (counted as a smoothing fallback; the speed profile
//!    slows the car for it). If neither is collision-free within the curvature limit, the
//!    shortcut path goes through the paper's Bezier smoothing with its local splicing
//!    ([`super::simplify::smooth_spliced`]), and should that exceed the curvature limit, the
//!    shortcut path's own curvature-bounded arcs are the path (when they pass the 4× check).
//!
//! Deviation from Fraichard & Scheuer's CC-steer: the curvature rate is bounded by the
//! spline's construction, not by exact clothoid arcs, and the bound is not enforced as a
//! constraint; the MPC's speed profile limits the steering rate the car is asked for
//! ([`crate::tracking::mpc::profile`]).

use super::join;
use super::problem::Problem;
use super::simplify::{
    PathSimplifier, SMOOTH_SPACING, node_dense_index, piece_valid, push_distinct, smooth_spliced,
};
use super::solution::{PlanStatus, Solution};
use super::tree::Steering;
use super::validity::Checker;
use crate::geometry::P;
use crate::path::ReferencePath;
use crate::vehicle::State;

/// Farthest node a shortcut from a node is tried to, in raw nodes (then half as far, …).
pub const WINDOW: usize = 16;
/// Spacing of the B-spline's control points [m].
pub const KNOT: f64 = 1.0;
/// Slack on the distance from the route's centre line a shortcut may add [m].
const OFFSET_SLACK: f64 = 0.1;
/// Slack on the wrong-way metres a shortcut may add [m] (the states are 0.1 m apart).
const WRONG_WAY_SLACK: f64 = 0.25;

/// Shortcutting and continuous-curvature smoothing (see the module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct ContinuousCurvature;

impl PathSimplifier for ContinuousCurvature {
    fn name(&self) -> &str {
        "shortcut-cc"
    }

    fn simplify(&self, problem: &Problem, checker: &Checker, solution: &mut Solution) {
        if solution.status != PlanStatus::Solved {
            return;
        }
        let steering = Steering::from_problem(problem);
        // the curve is new geometry between the tree's checked states: it is checked at 4×
        // the planner's resolution, so that no thin violation slips between check points
        let all: Vec<usize> = (0..problem.obstacles.len()).collect();
        let fine = Checker::with_resolution(problem, &all, checker.resolution() / 4.0);
        let (raw, dense) = shortcut(
            problem,
            &solution.raw_path,
            &solution.dense_path,
            checker,
            &steering,
        );
        // a spline the car cannot follow exactly counts as one fallback; without a spline,
        // the paper's Bezier smoothing, or — should its curvature exceed the car's — the
        // shortcut path's own arcs (one more fallback)
        let v = checker.vehicle();
        let (smoothed, fallbacks) = match cc_smooth(&dense, &fine, &steering) {
            Some((p, ok)) => (p, usize::from(!ok)),
            None => {
                let (p, fb) = smooth_spliced(&raw, &dense, checker, steering.speed);
                let mut pts = Vec::with_capacity(dense.len());
                for s in &dense {
                    push_distinct(&mut pts, P::new(s.x, s.y));
                }
                if curvature_ok(&p, v.wheelbase, v.max_steer)
                    || !piece_valid(&pts, &fine, steering.speed)
                {
                    (p, fb)
                } else {
                    (pts, fb + 1)
                }
            }
        };
        solution.stats.smoothing_fallbacks = fallbacks;
        solution.reference = ReferencePath::from_points(&smoothed);
        solution.smoothed = smoothed;
    }
}

/// Metres of `states` (spaced `step` [m]) driven against a lane's direction.
fn wrong_way_m(problem: &Problem, states: &[State]) -> f64 {
    let Some(g) = problem.lane_guide() else {
        return 0.0;
    };
    let mut m = 0.0;
    for w in states.windows(2) {
        let s = &w[1];
        if g.wrong_way(P::new(s.x, s.y), s.heading) {
            m += (w[1].x - w[0].x).hypot(w[1].y - w[0].y);
        }
    }
    m
}

/// Largest distance of `states` (every fifth) from the route's centre line [m]; 0 without
/// a route.
fn max_offset(problem: &Problem, states: &[State]) -> f64 {
    let Some(g) = problem.lane_guide() else {
        return 0.0;
    };
    states
        .iter()
        .step_by(5)
        .chain(states.last())
        .map(|s| g.project(P::new(s.x, s.y), s.heading).offset)
        .fold(0.0, f64::max)
}

fn length(states: &[State]) -> f64 {
    states
        .windows(2)
        .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
        .sum()
}

/// The raw path with shortcuts (see the module docs): (nodes, dense states).
pub fn shortcut(
    problem: &Problem,
    raw: &[State],
    dense: &[State],
    checker: &Checker,
    steering: &Steering,
) -> (Vec<State>, Vec<State>) {
    let n = raw.len();
    if n < 3 || dense.len() < 2 {
        return (raw.to_vec(), dense.to_vec());
    }
    let pts: Vec<P> = raw.iter().map(|s| P::new(s.x, s.y)).collect();
    let map = node_dense_index(&pts, dense);
    let mut nodes = vec![raw[0]];
    let mut out = vec![dense[0]];
    let mut i = 0;
    while i + 1 < n {
        let mut next = None;
        // farthest first, halving the reach: WINDOW, WINDOW/2, …, 2 nodes ahead
        let mut reach = WINDOW;
        let mut tries = Vec::new();
        while reach >= 2 {
            let j = (i + reach).min(n - 1);
            if j >= i + 2 && tries.last() != Some(&j) {
                tries.push(j);
            }
            reach /= 2;
        }
        for j in tries {
            let old = &dense[map[i]..=map[j]];
            // no curve is shorter than the chord: a part that is (nearly) straight already
            // cannot be shortened; then the length and turning bounds, without collision
            // checks
            let chord = (raw[j].x - raw[i].x).hypot(raw[j].y - raw[i].y);
            let old_len = length(old);
            if old_len <= chord + 1e-3 || !join::plausible(&raw[i], &raw[j], checker, steering) {
                continue;
            }
            let Some(jn) = join::join(&raw[i], &raw[j], checker, steering) else {
                continue;
            };
            let mut new = Vec::with_capacity(jn.dense.len() + 1);
            new.push(raw[i]);
            new.extend_from_slice(&jn.dense);
            if length(&new) >= old_len - 1e-6
                || wrong_way_m(problem, &new) > wrong_way_m(problem, old) + WRONG_WAY_SLACK
                || max_offset(problem, &new) > max_offset(problem, old) + OFFSET_SLACK
            {
                continue;
            }
            next = Some((j, jn));
            break;
        }
        match next {
            Some((j, jn)) => {
                nodes.extend(jn.nodes);
                out.extend(jn.dense);
                if let Some(last) = nodes.last_mut() {
                    *last = raw[j];
                }
                i = j;
            }
            None => {
                nodes.push(raw[i + 1]);
                out.extend_from_slice(&dense[map[i] + 1..=map[i + 1]]);
                i += 1;
            }
        }
    }
    (nodes, out)
}

/// Points every `spacing` [m] along the polyline of `states`, both ends kept.
fn resample(states: &[State], spacing: f64) -> Vec<P> {
    let mut pts: Vec<P> = Vec::new();
    for s in states {
        push_distinct(&mut pts, P::new(s.x, s.y));
    }
    if pts.len() < 2 {
        return pts;
    }
    let mut out = vec![pts[0]];
    let mut carry = 0.0;
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let l = (b - a).norm();
        let mut t = spacing - carry;
        while t < l {
            out.push(a + (b - a) * (t / l));
            t += spacing;
        }
        carry = l - (t - spacing);
    }
    let last = *pts.last().expect("two points");
    if (last - *out.last().expect("non-empty")).norm() < 0.5 * spacing && out.len() > 1 {
        out.pop();
    }
    out.push(last);
    out
}

/// The uniform cubic B-spline with control points `c` (each end repeated so the curve
/// starts and ends at them), sampled `per_span` times per knot span.
pub fn bspline(c: &[P], per_span: usize) -> Vec<P> {
    if c.len() < 2 {
        return c.to_vec();
    }
    let mut cp = vec![c[0], c[0]];
    cp.extend_from_slice(c);
    let last = *c.last().expect("two points");
    cp.push(last);
    cp.push(last);
    let mut out = Vec::new();
    for w in cp.windows(4) {
        for k in 0..per_span {
            let t = k as f64 / per_span as f64;
            let (t2, t3) = (t * t, t * t * t);
            let b0 = (1.0 - t).powi(3) / 6.0;
            let b1 = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
            let b2 = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
            let b3 = t3 / 6.0;
            let p = w[0].coords * b0 + w[1].coords * b1 + w[2].coords * b2 + w[3].coords * b3;
            push_distinct(&mut out, P::from(p));
        }
    }
    push_distinct(&mut out, last);
    out
}

/// Whether the curvature of `curve` stays within the steering limit, |κ| ≤ tan(δ_max)/L.
pub fn curvature_ok(curve: &[P], wheelbase: f64, max_steer: f64) -> bool {
    let Some(path) = ReferencePath::from_points(curve) else {
        return curve.len() < 2;
    };
    let k_max = max_steer.tan() / wheelbase;
    path.curvatures().iter().all(|k| k.abs() <= k_max + 1e-9)
}

/// Whether the car can follow `curve` exactly: [`curvature_ok`], and a steering angle
/// δ = atan(L·κ) that changes by at most `per_metre` [rad/m] over any window of ±0.5 m (the
/// steering-rate limit at the manoeuvre speed).
pub fn followable(curve: &[P], wheelbase: f64, max_steer: f64, per_metre: f64) -> bool {
    let Some(path) = ReferencePath::from_points(curve) else {
        return curve.len() < 2;
    };
    if !curvature_ok(curve, wheelbase, max_steer) {
        return false;
    }
    let delta = |s: f64| (wheelbase * path.sample(s).2).atan();
    let (h, len) = (0.5, path.length());
    let mut s = 0.0;
    while s + 2.0 * h <= len {
        if (delta(s + 2.0 * h) - delta(s)).abs() > per_metre * 2.0 * h + 1e-9 {
            return false;
        }
        s += SMOOTH_SPACING;
    }
    true
}

/// The continuous-curvature curve through the dense path, collision-free and within the
/// curvature limit, and whether it is also [`followable`]: the first such spline that is
/// followable, else the first such one (the MPC's speed profile then slows the car for
/// it); `None` when neither knot spacing gives one.
pub fn cc_smooth(
    dense: &[State],
    checker: &Checker,
    steering: &Steering,
) -> Option<(Vec<P>, bool)> {
    let v = checker.vehicle();
    let mut first_valid = None;
    for knot in [KNOT, 0.5 * KNOT] {
        let ctrl = resample(dense, knot);
        if ctrl.len() < 2 {
            return None;
        }
        let per_span = ((knot / SMOOTH_SPACING).round() as usize).max(1);
        let curve = bspline(&ctrl, per_span);
        if !curvature_ok(&curve, v.wheelbase, v.max_steer)
            || !piece_valid(&curve, checker, steering.speed)
        {
            continue;
        }
        if followable(&curve, v.wheelbase, v.max_steer, steering.per_metre) {
            return Some((curve, true));
        }
        first_valid.get_or_insert(curve);
    }
    first_valid.map(|c| (c, false))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bspline_is_clamped_and_keeps_straight_lines() {
        let c: Vec<P> = (0..=10).map(|i| P::new(i as f64, 0.0)).collect();
        let s = bspline(&c, 2);
        assert_eq!(s[0], P::new(0.0, 0.0));
        assert_eq!(*s.last().unwrap(), P::new(10.0, 0.0));
        assert!(s.iter().all(|p| p.y.abs() < 1e-12));
        // monotone along the line
        assert!(s.windows(2).all(|w| w[1].x > w[0].x));
    }

    #[test]
    fn a_corner_gets_continuous_curvature() {
        // a right angle: the polyline's curvature is a spike, the spline's is spread out
        let mut c: Vec<P> = (0..=10).map(|i| P::new(i as f64, 0.0)).collect();
        c.extend((1..=10).map(|i| P::new(10.0, i as f64)));
        let s = bspline(&c, 4);
        let path = ReferencePath::from_points(&s).unwrap();
        let k = path.curvatures();
        let peak = k.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        // a right angle over 1 m knots: a finite peak of about 2 1/m (radius ≈ 0.5 m)
        assert!(peak.is_finite() && peak < 2.5, "{peak}");
        // curvature changes in small steps between neighbouring samples (0.25 m apart)
        let jump = k.windows(2).fold(0.0f64, |a, w| a.max((w[1] - w[0]).abs()));
        assert!(jump < 0.5 * peak, "{jump} {peak}");
        let resampled = resample(
            &c.iter()
                .map(|p| State {
                    x: p.x,
                    y: p.y,
                    heading: 0.0,
                    speed: 1.0,
                })
                .collect::<Vec<_>>(),
            0.5,
        );
        assert_eq!(resampled.len(), 41);
    }
}
