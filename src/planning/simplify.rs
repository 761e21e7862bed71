//! Path simplification, a stage after the planner (OMPL's `PathSimplifier`): any planner's
//! raw path is smoothed by piecewise Bezier curves (the paper's Section III-D, with the
//! corrected Bernstein basis) and the assembled result is re-checked.

use super::bezier;
use super::problem::Problem;
use super::solution::{PlanStatus, Solution};
use super::tree::Steering;
use super::validity::Checker;
use super::validity::seq::SeqCheck;
use crate::geometry::P;
use crate::path::ReferencePath;
use crate::vehicle::State;

/// A stage that turns a solved plan's raw path into the path the car follows.
pub trait PathSimplifier: Send + Sync {
    /// Name, for reports.
    fn name(&self) -> &str;
    /// Fills `smoothed` and `reference` of a solved `solution` (and its
    /// `stats.smoothing_fallbacks`), re-checking with the problem's `checker`; leaves an
    /// unsolved one as it is.
    fn simplify(&self, problem: &Problem, checker: &Checker, solution: &mut Solution);
}

/// Piecewise quadratic Bezier smoothing with splicing of the raw arcs where the re-check
/// fails ([`smooth_spliced`]), checked against every obstacle of the problem.
#[derive(Debug, Clone, Copy, Default)]
pub struct PiecewiseBezier;

impl PathSimplifier for PiecewiseBezier {
    fn name(&self) -> &str {
        "piecewise-bezier"
    }

    fn simplify(&self, problem: &Problem, checker: &Checker, solution: &mut Solution) {
        if solution.status != PlanStatus::Solved {
            return;
        }
        let speed = Steering::from_problem(problem).speed;
        let (smoothed, fallbacks) =
            smooth_spliced(&solution.raw_path, &solution.dense_path, checker, speed);
        solution.stats.smoothing_fallbacks = fallbacks;
        solution.reference = ReferencePath::from_points(&smoothed);
        solution.smoothed = smoothed;
    }
}

/// The reference of a solved `solution` without smoothing: the tree's dense, checked arcs
/// (counted as one smoothing fallback). Used when a wall-time budget ran out before
/// smoothing, so the budget holds in that phase too.
pub fn raw_reference(solution: &mut Solution) {
    if solution.status != PlanStatus::Solved {
        return;
    }
    let mut pts: Vec<P> = Vec::with_capacity(solution.dense_path.len());
    for s in &solution.dense_path {
        push_distinct(&mut pts, P::new(s.x, s.y));
    }
    solution.stats.smoothing_fallbacks += 1;
    solution.reference = ReferencePath::from_points(&pts);
    solution.smoothed = pts;
}

/// Spacing of the smoothed path's points [m]: the quadratic pieces' chords deviate from the
/// curves by ≤ spacing²/(8 R) (8 mm at R = 3.95 m), and the path is checked along its
/// chords.
pub const SMOOTH_SPACING: f64 = 0.5;

/// Rounds of local repair before the whole dense raw path is used ([`smooth_spliced`]).
const MAX_SPLICE_ROUNDS: usize = 4;

/// Smooths the raw path (tree-node positions) piecewise ([`bezier::smooth`]) and re-checks
/// the assembled result, since the straight runs between pieces (and at the ends) are chords
/// of the tree's arcs that no piece check covered. Where the assembled path fails, the raw
/// segments near each failing state (and their neighbours) are replaced by the dense raw
/// states of those motions — the exact, checked arcs — and the rest is smoothed again
/// between the spliced segments, whose end points are raw nodes; this is repeated up to
/// `MAX_SPLICE_ROUNDS` (4) times, after which the whole dense raw path is the reference.
/// Returns the path and its fallback count: corners whose full-size piece was rejected,
/// plus raw segments spliced in, plus one if the whole dense raw path was used.
pub fn smooth_spliced(
    raw: &[State],
    dense: &[State],
    checker: &Checker,
    speed: f64,
) -> (Vec<P>, usize) {
    let pts: Vec<P> = raw.iter().map(|s| P::new(s.x, s.y)).collect();
    let n = pts.len();
    let dense_pts = || {
        let mut out: Vec<P> = Vec::with_capacity(dense.len());
        for s in dense {
            push_distinct(&mut out, P::new(s.x, s.y));
        }
        out
    };
    if n < 2 || dense.is_empty() {
        return (dense_pts(), 0);
    }
    let map = node_dense_index(&pts, dense);
    let mut use_raw = vec![false; n - 1];
    let mut piece_fallbacks = 0;
    for round in 0..=MAX_SPLICE_ROUNDS {
        let (points, fb) = assemble_spliced(&pts, dense, &map, &use_raw, checker, speed);
        if round == 0 {
            piece_fallbacks = fb;
        }
        let mut seq = SeqCheck::new(checker);
        let bad: Vec<P> = polyline_states(&points, speed, checker)
            .into_iter()
            .filter(|s| !seq.valid(s))
            .map(|s| P::new(s.x, s.y))
            .collect();
        if bad.is_empty() {
            let spliced = use_raw.iter().filter(|&&b| b).count();
            return (points, piece_fallbacks + spliced);
        }
        let mut changed = false;
        for q in bad {
            let k = nearest_segment(&pts, q);
            for flag in &mut use_raw[k.saturating_sub(1)..=(k + 1).min(n - 2)] {
                changed |= !*flag;
                *flag = true;
            }
        }
        if !changed {
            break;
        }
    }
    (dense_pts(), piece_fallbacks + 1)
}

/// The smoothed path with the segments flagged in `use_raw` taken from the dense raw path;
/// also returns the pieces' fallback count.
fn assemble_spliced(
    pts: &[P],
    dense: &[State],
    map: &[usize],
    use_raw: &[bool],
    checker: &Checker,
    speed: f64,
) -> (Vec<P>, usize) {
    let mut accept = |piece: &[P]| piece_valid(piece, checker, speed);
    let mut out: Vec<P> = Vec::new();
    let mut fallbacks = 0;
    let mut k = 0;
    while k < use_raw.len() {
        if use_raw[k] {
            for s in &dense[map[k]..=map[k + 1]] {
                push_distinct(&mut out, P::new(s.x, s.y));
            }
            k += 1;
        } else {
            let first = k;
            while k < use_raw.len() && !use_raw[k] {
                k += 1;
            }
            let sm = bezier::smooth(&pts[first..=k], SMOOTH_SPACING, &mut accept);
            fallbacks += sm.fallbacks;
            for p in sm.points {
                push_distinct(&mut out, p);
            }
        }
    }
    (out, fallbacks)
}

/// For each raw node, the index of the dense state at it: the first exact match, else the
/// nearest, searching forward from the previous node's index (so the map is monotone).
pub(crate) fn node_dense_index(pts: &[P], dense: &[State]) -> Vec<usize> {
    let mut map = Vec::with_capacity(pts.len());
    let mut j = 0;
    for p in pts {
        let mut best = (f64::INFINITY, j);
        for (i, s) in dense.iter().enumerate().skip(j) {
            let d = (P::new(s.x, s.y) - p).norm();
            if d < best.0 {
                best = (d, i);
            }
            if d < 1e-9 || i > best.1 + 400 {
                break;
            }
        }
        map.push(best.1);
        j = best.1;
    }
    map
}

/// Index of the raw segment (`pts[k]` → `pts[k + 1]`) nearest to `q`.
fn nearest_segment(pts: &[P], q: P) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (k, w) in pts.windows(2).enumerate() {
        let (a, b) = (w[0], w[1]);
        let ab = b - a;
        let t = if ab.norm_squared() > 0.0 {
            ((q - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let d = (a + ab * t - q).norm();
        if d < best.0 {
            best = (d, k);
        }
    }
    best.1
}

/// Appends `p` unless it repeats the last point.
pub fn push_distinct(out: &mut Vec<P>, p: P) {
    if out.last().is_none_or(|q: &P| (p - q).norm() > 1e-9) {
        out.push(p);
    }
}

/// Whether a polyline of positions is valid for the footprint, heading along the polyline,
/// checked at the checker's resolution (rotation at the vertices included).
pub fn piece_valid(piece: &[P], checker: &Checker, speed: f64) -> bool {
    let mut seq = SeqCheck::new(checker);
    polyline_states(piece, speed, checker)
        .iter()
        .all(|s| seq.valid(s))
}

/// States along a polyline with the tangent heading at each vertex (the mean direction of
/// its two segments), densified between vertices so that no footprint point moves more than
/// the checker's resolution (translation plus rotation, as for tree motions).
pub fn polyline_states(pts: &[P], speed: f64, checker: &Checker) -> Vec<State> {
    let mut clean: Vec<P> = Vec::with_capacity(pts.len());
    for p in pts.iter().filter(|p| p.x.is_finite() && p.y.is_finite()) {
        push_distinct(&mut clean, *p);
    }
    let pts = clean;
    let n = pts.len();
    if n < 2 {
        return pts
            .iter()
            .map(|p| State {
                x: p.x,
                y: p.y,
                heading: 0.0,
                speed,
            })
            .collect();
    }
    // each segment's direction once (the vertices between two use both)
    let dirs: Vec<f64> = pts
        .windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            d.y.atan2(d.x)
        })
        .collect();
    let seg_dir = |k: usize| dirs[k];
    let mut headings = Vec::with_capacity(n);
    for k in 0..n {
        let h = if k == 0 {
            seg_dir(0)
        } else if k == n - 1 {
            seg_dir(n - 2)
        } else {
            let a = seg_dir(k - 1);
            a + crate::vehicle::wrap_angle(seg_dir(k) - a) / 2.0
        };
        headings.push(h);
    }
    let mut out = vec![State {
        x: pts[0].x,
        y: pts[0].y,
        heading: headings[0],
        speed,
    }];
    for k in 1..n {
        let b = State {
            x: pts[k].x,
            y: pts[k].y,
            heading: headings[k],
            speed,
        };
        let a = *out.last().expect("non-empty");
        checker.join_states_into(&a, &b, &mut out);
    }
    out
}
