//! RRT-Connect (Kuffner & LaValle 2000) with kinodynamic trees.
//!
//! One tree grows forward from the start, the other with the **reversed** bicycle model from
//! the destination (rooted at the destination with its heading), so that the joined path
//! drives forward. Each iteration extends one tree toward a uniform sample and then lets the
//! other tree *connect*: extend greedily toward the new node until one of its nodes can be
//! joined to it, or it is trapped.
//! The trees swap roles every iteration. The two branches are joined by a short checked
//! curve ([`super::join`]: a curvature-bounded Dubins curve within three tree motions, else
//! a straight segment). The forward tree reaching the destination disc on its own also
//! ends the search.
//!
//! Deviation from the holonomic original: the trees "meet" when a checked join exists
//! rather than at exactly the same state, since two bicycle trees never meet exactly.

use super::join;
use super::params::{JOIN_HEADING_TOL, PlannerConfig};
use super::planner::Planner;
use super::problem::{Problem, Target};
use super::run::Run;
use super::sampling::{DrivableCache, PlanRng};
use super::solution::{PlanStatus, Solution};
use super::termination::Termination;
use super::tree::{Extend, Steering, Tree};
use super::validity::Checker;
use crate::geometry::P;
use crate::vehicle::State;

/// Parameters of RRT-Connect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtConnectParams {
    /// Distance at which a connecting tree's node counts as reaching the other tree's new
    /// node [m].
    pub connect_distance: f64,
    /// Greedy connect steps per iteration at most.
    pub connect_steps: usize,
}

impl RrtConnectParams {
    /// From the world's planner parameters (`connect_distance`).
    pub fn from_config(c: &PlannerConfig) -> Self {
        RrtConnectParams {
            connect_distance: c.connect_distance,
            connect_steps: 40,
        }
    }
}

/// Bidirectional RRT-Connect.
#[derive(Debug)]
pub struct RrtConnect {
    params: RrtConnectParams,
    drivable: DrivableCache,
}

impl RrtConnect {
    /// A planner with `params`.
    pub fn new(params: RrtConnectParams) -> Self {
        RrtConnect {
            params,
            drivable: DrivableCache::default(),
        }
    }
}

impl Planner for RrtConnect {
    fn name(&self) -> &str {
        "rrt-connect"
    }

    fn clear(&mut self) {
        self.drivable = DrivableCache::default();
    }

    fn solve(
        &mut self,
        problem: &Problem,
        checker: &Checker,
        ptc: &Termination,
        rng: &mut PlanRng,
    ) -> Solution {
        let params = self.params;
        let mut run = Run::new(problem, rng, ptc).with_cache(&self.drivable);
        let all: Vec<usize> = (0..problem.obstacles.len()).collect();
        if let Some(s) = run.precheck(checker) {
            return run.fail(s);
        }
        // the destination tree's root: the destination at `goal_heading`, or at the valid
        // heading nearest to it; when no heading is valid there the destination disc may
        // still be reachable elsewhere, and only the start tree grows (plain RRT)
        let root = goal_root(problem, checker);
        let two_way = root.is_some();
        let sampler = run.sampler(problem.goal.pos, &all, false);
        let mut fwd = Tree::with_steer(problem.start, false, problem.start_steer);
        let mut bwd = Tree::new(root.unwrap_or_else(|| problem.goal_state()), true);
        let mut forward_turn = true;
        let nowhere = Target::nowhere();
        let mut found: Option<(usize, usize)> = None;
        while !run.exhausted() {
            run.iterations += 1;
            let Some(sample) = sampler.sample(run.rng) else {
                break;
            };
            let (a, b) = if forward_turn {
                (&mut fwd, &mut bwd)
            } else {
                (&mut bwd, &mut fwd)
            };
            let goal_t = if forward_turn { problem.goal } else { nowhere };
            match a.step(
                sample,
                &run.explorer,
                checker,
                &run.steering,
                &goal_t,
                run.rng,
            ) {
                Extend::Trapped => {}
                Extend::Reached(id) => {
                    // the forward tree landed in the destination disc
                    let (raw, dense) = fwd.path(id, checker, &run.steering);
                    run.record(&fwd, "rrt-connect start".into());
                    run.record(&bwd, "rrt-connect destination".into());
                    return run.finish(raw, dense, checker);
                }
                Extend::Advanced(_) if !two_way => {}
                Extend::Advanced(new) => {
                    let ns = a.nodes()[new].state;
                    if let Some(j) = connect(&mut run, &params, b, &ns, checker) {
                        found = Some(if forward_turn { (new, j) } else { (j, new) });
                        break;
                    }
                }
            }
            forward_turn = !forward_turn || !two_way;
        }
        run.record(&fwd, "rrt-connect start".into());
        run.record(&bwd, "rrt-connect destination".into());
        let Some((i, j)) = found else {
            return run.fail(PlanStatus::NoPath);
        };
        let (mut raw, mut dense) = fwd.path(i, checker, &run.steering);
        let (raw2, dense2) = bwd.path(j, checker, &run.steering);
        // the join found by `connect` (deterministic, so it is found again)
        let join = raw
            .last()
            .zip(raw2.first())
            .and_then(|(a, b)| join::join_or_straight(a, b, checker, &run.steering));
        let Some(join) = join else {
            return run.fail(PlanStatus::NoPath);
        };
        dense.extend(join.dense);
        raw.extend(join.nodes);
        raw.extend(raw2.into_iter().skip(1));
        dense.extend(dense2.into_iter().skip(1));
        run.finish(raw, dense, checker)
    }
}

/// Extends `tree` greedily toward `to` until one of its nodes can be joined to it (returns
/// that node) or it is trapped. Each extension attempt is one iteration.
fn connect(
    run: &mut Run<'_>,
    params: &RrtConnectParams,
    tree: &mut Tree,
    to: &State,
    checker: &Checker,
) -> Option<usize> {
    let target = Target {
        pos: P::new(to.x, to.y),
        radius: params.connect_distance,
        heading: Some((to.heading, JOIN_HEADING_TOL)),
    };
    let mut near = tree.nearest(target.pos);
    if joinable(tree, near, to, checker, &run.steering) {
        return Some(near);
    }
    let mut best = f64::INFINITY;
    for _ in 0..params.connect_steps {
        if run.exhausted() {
            return None;
        }
        run.iterations += 1;
        match tree.extend_from(near, target.pos, checker, &run.steering, &target) {
            Extend::Trapped => return None,
            Extend::Reached(id) => {
                return joinable(tree, id, to, checker, &run.steering).then_some(id);
            }
            Extend::Advanced(id) => {
                if joinable(tree, id, to, checker, &run.steering) {
                    return Some(id);
                }
                let s = tree.nodes()[id].state;
                let d = (P::new(s.x, s.y) - target.pos).norm();
                if d >= best - 1e-6 {
                    return None; // no longer getting closer
                }
                best = d;
                near = id;
            }
        }
    }
    None
}

/// Whether node `i` of `tree` and the state `to` are within [`join::reach`] of each other
/// and can be joined ([`join::join_or_straight`], in driving order).
fn joinable(tree: &Tree, i: usize, to: &State, checker: &Checker, steering: &Steering) -> bool {
    let s = tree.nodes()[i].state;
    if (s.x - to.x).hypot(s.y - to.y) > join::reach(steering) {
        return false;
    }
    let (a, b) = if tree.reversed { (*to, s) } else { (s, *to) };
    join::join_or_straight(&a, &b, checker, steering).is_some()
}

/// The root of the destination tree: the destination at `goal_heading` if valid, else at the
/// valid heading nearest to it (32 headings tried), else `None`.
fn goal_root(problem: &Problem, checker: &Checker) -> Option<State> {
    let g = problem.goal_state();
    (0..32)
        .map(|k| {
            // 0, +1, −1, +2, −2, … steps of 2π/32 from goal_heading
            let j = (k + 1) / 2;
            let sign = if k % 2 == 1 { 1.0 } else { -1.0 };
            State {
                heading: g.heading + sign * j as f64 * std::f64::consts::TAU / 32.0,
                ..g
            }
        })
        .find(|s| checker.valid(s))
}
