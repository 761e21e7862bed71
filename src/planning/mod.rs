//! Sampling-based planners: RRT, pRRT, RRT-Connect and the paper's pRRT-Connect with
//! intermediate goals (`prrtc`), plus piecewise Bezier smoothing.
//!
//! The split follows OMPL: a [`Problem`] (ProblemDefinition) says what is known, a
//! [`Checker`](validity::Checker) (StateValidityChecker) says which states are valid, and a
//! [`Planner`] turns a problem into a [`Solution`]. Outcomes are values
//! ([`PlanStatus::NoPath`]), never panics. Planning knows nothing of rapier; it uses parry2d
//! for geometry.
//!
//! **Iterations** are counted as in the paper's table: one iteration is one sample drawn and
//! one extension attempted, summed over every tree grown for the plan, failed attempts
//! included. A greedy *connect* step (RRT-Connect) counts one iteration per extension
//! attempt.

pub mod bezier;
pub mod join;
pub mod params;
pub mod ppm;
pub mod problem;
pub mod prrtc;
pub mod rrt;
pub mod rrt_connect;
pub mod tangent;
pub mod tree;
pub mod validity;

use std::time::Instant;

pub use problem::{Obstacle, Problem, Target};
use rand::RngExt;
use tree::{Extend, Steering, Tree};
use validity::Checker;

use crate::geometry::P;
use crate::path::ReferencePath;
use crate::vehicle::State;
use params::PlannerKind;

/// The random generator every planner takes: seeded, portable, no global state.
pub type PlanRng = rand::rngs::Xoshiro256PlusPlus;

/// Outcome of a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// A valid path was found.
    Solved,
    /// The iteration (or time) budget ran out.
    NoPath,
    /// The start state is invalid (collides, off the road).
    InvalidStart,
    /// The destination is unusable (inside an obstacle or off the road).
    InvalidGoal,
}

impl PlanStatus {
    /// Name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            PlanStatus::Solved => "solved",
            PlanStatus::NoPath => "no_path",
            PlanStatus::InvalidStart => "invalid_start",
            PlanStatus::InvalidGoal => "invalid_goal",
        }
    }
}

/// A grown tree, kept for pictures.
#[derive(Debug, Clone)]
pub struct TreeRecord {
    /// What the tree was for, e.g. `start→goal 1`.
    pub label: String,
    /// Grown from the destination side (reversed model).
    pub reversed: bool,
    /// Edges (parent, child) [m].
    pub edges: Vec<(P, P)>,
}

/// Statistics of one plan.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct Stats {
    /// Sampling iterations over all trees (see the module docs).
    pub iterations: usize,
    /// Node count of every tree grown.
    pub tree_sizes: Vec<usize>,
    /// Wall time of the whole plan [s], smoothing and the reference path included.
    pub wall_time_s: f64,
    /// Smoothing pieces that failed the re-check and fell back.
    pub smoothing_fallbacks: usize,
    /// pRRT-Connect only: iterations of its first, obstacle-free pRRT tree.
    pub initial_iterations: Option<usize>,
}

/// The intermediate-goal construction of pRRT-Connect, for pictures and reports.
#[derive(Debug, Clone, Default)]
pub struct PrrtcTrace {
    /// The first, obstacle-free pRRT path.
    pub initial_path: Vec<P>,
    /// Names of the hindering obstacles, in the order they were found.
    pub hindering: Vec<String>,
    /// Points of interest of the hindering obstacles.
    pub points_of_interest: Vec<P>,
    /// Safety circles (centre, radius) [m].
    pub safety_circles: Vec<(P, f64)>,
    /// Tangent lines (from, tangent point) [m].
    pub tangents: Vec<(P, P)>,
    /// Every candidate intermediate goal.
    pub intermediate_goals: Vec<P>,
    /// The intermediate goals that were used.
    pub chosen_goals: Vec<P>,
}

/// What a planner returns.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Outcome.
    pub status: PlanStatus,
    /// Every tree grown.
    pub trees: Vec<TreeRecord>,
    /// The raw path: tree-node states, forward-driving order.
    pub raw_path: Vec<State>,
    /// Dense states along the raw path at the check resolution.
    pub dense_path: Vec<State>,
    /// The smoothed path positions [m].
    pub smoothed: Vec<P>,
    /// Reference path (arclength, heading, curvature) over the smoothed path.
    pub reference: Option<ReferencePath>,
    /// Statistics.
    pub stats: Stats,
    /// pRRT-Connect construction details (empty for the other planners).
    pub trace: PrrtcTrace,
}

impl Solution {
    fn failed(status: PlanStatus, run: Run<'_>) -> Self {
        let stats = run.stats();
        Solution {
            status,
            trees: run.trees,
            raw_path: Vec::new(),
            dense_path: Vec::new(),
            smoothed: Vec::new(),
            reference: None,
            stats,
            trace: run.trace,
        }
    }

    /// Length of the smoothed path [m] (0 when unsolved).
    pub fn path_length(&self) -> f64 {
        self.smoothed.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }
}

/// A planning algorithm.
pub trait Planner {
    /// Command-line name.
    fn name(&self) -> &'static str;
    /// Plans; deterministic given the RNG state.
    fn solve(&self, problem: &Problem, rng: &mut PlanRng) -> Solution;
}

/// The planner of a kind.
pub fn planner(kind: PlannerKind) -> Box<dyn Planner + Send + Sync> {
    match kind {
        PlannerKind::Rrt => Box::new(rrt::Rrt { prob: false }),
        PlannerKind::Prrt => Box::new(rrt::Rrt { prob: true }),
        PlannerKind::RrtConnect => Box::new(rrt_connect::RrtConnect),
        PlannerKind::Prrtc => Box::new(prrtc::Prrtc),
    }
}

/// Plans once with a fresh RNG seeded from `seed`.
pub fn plan(kind: PlannerKind, problem: &Problem, seed: u64) -> Solution {
    let mut rng = <PlanRng as rand::SeedableRng>::seed_from_u64(seed);
    planner(kind).solve(problem, &mut rng)
}

/// Goal bias of plain RRT: the fraction of samples drawn at the goal (OMPL's default).
pub const RRT_GOAL_BIAS: f64 = 0.05;

/// Largest heading difference accepted where two trees (or path parts) join [rad].
pub const JOIN_HEADING_TOL: f64 = 0.35;

/// How samples are drawn.
pub(crate) enum Sampler {
    /// Uniform over the drivable area, with goal bias toward `goal`.
    Uniform {
        map: ppm::Ppm,
        goal: P,
        goal_bias: f64,
    },
    /// The position probability map.
    Ppm(ppm::Ppm),
}

impl Sampler {
    pub(crate) fn sample(&self, rng: &mut PlanRng) -> Option<P> {
        match self {
            Sampler::Uniform {
                map,
                goal,
                goal_bias,
            } => {
                if rng.random::<f64>() < *goal_bias {
                    Some(*goal)
                } else {
                    map.sample(rng)
                }
            }
            Sampler::Ppm(m) => m.sample(rng),
        }
    }
}

/// Per-cell PPM inputs of one planning call, by row-major cell index (`None`: not yet
/// computed).
#[derive(Default)]
struct PpmCache {
    /// Whether the cell centre lies on a road polygon.
    drivable: Vec<Option<bool>>,
    /// Per obstacle index, its signed distance at each drivable cell centre [m].
    dist: Vec<Vec<Option<f64>>>,
}

/// State shared by one planning call: budget, RNG, trees grown.
pub(crate) struct Run<'a> {
    pub problem: &'a Problem,
    pub steering: Steering,
    pub rng: &'a mut PlanRng,
    pub iterations: usize,
    pub budget: usize,
    pub trees: Vec<TreeRecord>,
    pub tree_sizes: Vec<usize>,
    pub trace: PrrtcTrace,
    /// Iterations of pRRT-Connect's obstacle-free first tree, once grown.
    pub initial_iterations: Option<usize>,
    ppm_cache: PpmCache,
    started: Instant,
    deadline: Option<f64>,
}

impl<'a> Run<'a> {
    pub(crate) fn new(problem: &'a Problem, rng: &'a mut PlanRng) -> Self {
        Run {
            problem,
            steering: Steering::from_problem(problem),
            rng,
            iterations: 0,
            budget: problem.config.max_iterations,
            trees: Vec::new(),
            tree_sizes: Vec::new(),
            trace: PrrtcTrace::default(),
            initial_iterations: None,
            ppm_cache: PpmCache::default(),
            started: Instant::now(),
            deadline: problem.config.max_time_ms.map(|ms| ms / 1000.0),
        }
    }

    pub(crate) fn exhausted(&self) -> bool {
        self.iterations >= self.budget
            || self
                .deadline
                .is_some_and(|d| self.started.elapsed().as_secs_f64() > d)
    }

    pub(crate) fn stats(&self) -> Stats {
        Stats {
            iterations: self.iterations,
            tree_sizes: self.tree_sizes.clone(),
            wall_time_s: self.started.elapsed().as_secs_f64(),
            smoothing_fallbacks: 0,
            initial_iterations: self.initial_iterations,
        }
    }

    pub(crate) fn record(&mut self, tree: &Tree, label: String) {
        self.tree_sizes.push(tree.len());
        self.trees.push(TreeRecord {
            label,
            reversed: tree.reversed,
            edges: tree.edges(),
        });
    }

    /// A sampler toward `goal` over the obstacles in `considered`.
    pub(crate) fn sampler(&mut self, goal: P, considered: &[usize], biased: bool) -> Sampler {
        let p = self.problem;
        let c = p.config;
        let (min, max) = p.bounds;
        let params = ppm::PpmParams {
            min,
            max,
            cell: c.ppm_cell,
            goal,
            bias: if biased { c.bias } else { 0.0 },
            sigma_m: ppm::sigma_metres(c.sigma, c.sigma_units, min, max),
            band: c.ppm_obstacle_band,
            factor: c.ppm_obstacle_factor,
        };
        // Per-cell values depend on the cell only (every map of a run has the same grid),
        // so they are computed once per run: whether the centre is drivable, and each
        // obstacle's signed distance at drivable centres.
        let cache = &mut self.ppm_cache;
        let key = problem::DrivableCache::key(min, max, c.ppm_cell, &p.roads);
        if cache.drivable.is_empty()
            && let Some(cells) = p.drivable_cache.get(key)
        {
            cache.drivable = cells.iter().map(|&b| Some(b)).collect();
        }
        for &i in considered {
            if i < p.obstacles.len() && cache.dist.len() <= i {
                cache.dist.resize_with(i + 1, Vec::new);
            }
        }
        let mut cell = |k: usize, q: &P| -> Option<f64> {
            if cache.drivable.len() <= k {
                cache.drivable.resize(k + 1, None);
            }
            let on_road = *cache.drivable[k].get_or_insert_with(|| {
                p.roads
                    .iter()
                    .any(|r| crate::geometry::convex_contains(r, q))
            });
            if !on_road {
                return None;
            }
            let mut d = f64::INFINITY;
            for &i in considered {
                let Some(o) = p.obstacles.get(i) else {
                    continue;
                };
                let col = &mut cache.dist[i];
                if col.len() <= k {
                    col.resize(k + 1, None);
                }
                d = d.min(*col[k].get_or_insert_with(|| o.shape.signed_distance(q)));
            }
            Some(d)
        };
        let map = ppm::Ppm::build_cells(params, &mut cell);
        if let Some(cells) = cache
            .drivable
            .iter()
            .copied()
            .collect::<Option<Vec<bool>>>()
        {
            p.drivable_cache.offer(key, cells);
        }
        if biased {
            Sampler::Ppm(map)
        } else {
            Sampler::Uniform {
                map,
                goal,
                goal_bias: RRT_GOAL_BIAS,
            }
        }
    }

    /// Grows `tree` toward `target` for at most `max_iters` iterations (and within the
    /// overall budget); returns the node that reached the target.
    pub(crate) fn grow(
        &mut self,
        tree: &mut Tree,
        checker: &Checker,
        sampler: &Sampler,
        target: &Target,
        max_iters: usize,
    ) -> Option<usize> {
        let mut local = 0;
        while local < max_iters && !self.exhausted() && !tree.stuck() {
            local += 1;
            self.iterations += 1;
            let sample = sampler.sample(self.rng)?;
            if let Extend::Reached(id) = tree.extend(sample, checker, &self.steering, target) {
                return Some(id);
            }
        }
        None
    }

    /// Start and goal checks shared by every planner.
    pub(crate) fn precheck(&self, checker: &Checker) -> Option<PlanStatus> {
        let p = self.problem;
        if !checker.valid(&p.start) {
            return Some(PlanStatus::InvalidStart);
        }
        let g = p.goal.pos;
        let on_road = p
            .roads
            .iter()
            .any(|r| crate::geometry::convex_contains(r, &g));
        let inside = p
            .obstacles
            .iter()
            .any(|o| o.shape.signed_distance(&g) < p.margin().max(1e-6));
        if !on_road || inside {
            return Some(PlanStatus::InvalidGoal);
        }
        None
    }

    /// Smooths a raw path, re-checks it with `checker` and builds the solution.
    pub(crate) fn finish(
        mut self,
        raw: Vec<State>,
        dense: Vec<State>,
        checker: &Checker,
    ) -> Solution {
        // Last line of defence: every planner assembles its dense path from checked pieces;
        // should any state still be invalid, the plan is not returned as solved.
        if !dense.iter().all(|s| checker.valid(s)) {
            return Solution::failed(PlanStatus::NoPath, self);
        }
        let speed = self.steering.speed;
        let mut stats = self.stats();
        let (smoothed, fallbacks) = smooth_spliced(&raw, &dense, checker, speed);
        stats.smoothing_fallbacks = fallbacks;
        let reference = ReferencePath::from_points(&smoothed);
        // the plan's wall time includes smoothing and the reference path
        stats.wall_time_s = self.started.elapsed().as_secs_f64();
        Solution {
            status: PlanStatus::Solved,
            trees: std::mem::take(&mut self.trees),
            raw_path: raw,
            dense_path: dense,
            smoothed,
            reference,
            stats,
            trace: std::mem::take(&mut self.trace),
        }
    }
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
/// [`MAX_SPLICE_ROUNDS`] times, after which the whole dense raw path is the reference.
/// Returns the path and its fallback count: corners whose full-size piece was rejected,
/// plus raw segments spliced in, plus one if the whole dense raw path was used.
fn smooth_spliced(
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
        let bad: Vec<P> = polyline_states(&points, speed, checker)
            .into_iter()
            .filter(|s| !checker.valid(s))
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
fn node_dense_index(pts: &[P], dense: &[State]) -> Vec<usize> {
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

fn push_distinct(out: &mut Vec<P>, p: P) {
    if out.last().is_none_or(|q: &P| (p - q).norm() > 1e-9) {
        out.push(p);
    }
}

/// Whether a polyline of positions is valid for the footprint, heading along the polyline,
/// checked at the checker's resolution (rotation at the vertices included).
pub fn piece_valid(piece: &[P], checker: &Checker, speed: f64) -> bool {
    polyline_states(piece, speed, checker)
        .iter()
        .all(|s| checker.valid(s))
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
    let seg_dir = |k: usize| {
        let d = pts[k + 1] - pts[k];
        d.y.atan2(d.x)
    };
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

#[cfg(test)]
mod tests;
