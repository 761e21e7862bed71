//! pRRT-Connect with intermediate goals: the paper's Algorithm 2.
//!
//! 1. Plan pRRT from the start to the destination considering **no** obstacles (only the
//!    drivable area), then collision-check that path against the detected obstacles.
//! 2. For the first hindering obstacle: its *points of interest* — its outline points,
//!    keeping only those more than half the ego width apart — and for each a *safety circle*
//!    of radius r_s (the safety radius, default one ego width).
//! 3. Tangents from the segment's start P and from its destination D to each circle; the
//!    start-side and destination-side tangents on the same side of the circle intersect in
//!    an *intermediate goal*: two per point of interest ([`super::tangent`]).
//! 4. Candidate goals are tried **shortest detour first** (|P−G| + |G−D|); for each, pRRT
//!    grows a forward tree from P to G and a reversed tree from D to G, now considering the
//!    hindering obstacle(s); the first goal for which both succeed is kept.
//! 5. Both partial paths are checked against the remaining detected obstacles. A colliding
//!    part is broken and the procedure recurses on it: the new start is the leaf of the
//!    unbroken tree's side and the destination the broken tree's root (here: the broken
//!    part's own end points), with every obstacle found so far considered.
//! 6. The parts are concatenated and smoothed piecewise ([`super::bezier`]).
//!
//! Deviations from the paper, each for a stated reason:
//! - The two leaves that reached G are joined by a checked straight segment when they are
//!   within 2·r_goal of each other with headings within [`super::JOIN_HEADING_TOL`];
//!   otherwise the destination tree *connects* greedily to the start tree's leaf (the
//!   RRT-Connect step), so that the parts join into a drivable path rather than two
//!   branches that merely end near G.
//! - The destination tree grows with the reversed bicycle model (the paper's Algorithm 2
//!   grows `PRRT(x_d, x_g1)` forward, which would produce a path driving away from D).
//! - Recursion depth is bounded (8) and every tree shares the plan's iteration budget; each
//!   sub-tree gets at most `subtree_iterations`.
//! - When the intermediate-goal search fails — every goal of a hindering obstacle failed, or
//!   the search used half of the iteration budget — the plan falls back to pRRT from the
//!   start with every detected obstacle considered, on the remaining budget (the paper does
//!   not say what happens then; without it the planner would give up while a path exists).
//! - Candidate goals that fall inside an obstacle's inflated region or off the road are
//!   skipped before any tree is grown.

use super::tangent;
use super::tree::Tree;
use super::validity::{Checker, Hit};
use super::{JOIN_HEADING_TOL, PlanRng, PlanStatus, Planner, Problem, Run, Solution, Target};
use crate::geometry::P;
use crate::vehicle::State;

/// The paper's planner.
pub struct Prrtc;

/// Deepest recursion on broken parts.
const MAX_DEPTH: usize = 8;
/// Share of the iteration budget the intermediate-goal search may use; the rest is kept
/// for the all-obstacles fallback.
const SEARCH_SHARE: f64 = 0.5;

/// At most this many intermediate goals are tried per hindering obstacle.
const MAX_CANDIDATES: usize = 16;

/// A path part: node states and dense states, forward-driving.
struct Part {
    nodes: Vec<State>,
    dense: Vec<State>,
}

impl Planner for Prrtc {
    fn name(&self) -> &'static str {
        "prrtc"
    }

    fn solve(&self, problem: &Problem, rng: &mut PlanRng) -> Solution {
        let mut run = Run::new(problem, rng);
        let all = Checker::all(problem);
        if let Some(s) = run.precheck(&all) {
            return Solution::failed(s, run);
        }
        let goal_root = problem.goal_state();
        let mut ctx = Ctx {
            all: &all,
            all_ids: (0..problem.obstacles.len()).collect(),
            first: true,
            search_limit: (problem.config.max_iterations as f64 * SEARCH_SHARE) as usize,
            searching: true,
        };
        match ctx.segment(
            &mut run,
            problem.start,
            problem.goal,
            goal_root,
            Vec::new(),
            0,
        ) {
            Some(part) => run.finish(part.nodes, part.dense, &all),
            None => {
                // the intermediate-goal search gave up (or used its share of the budget):
                // plain pRRT with every detected obstacle on what is left
                ctx.searching = false;
                match ctx.direct(&mut run, problem.start, problem.goal, goal_root) {
                    Some(part) => run.finish(part.nodes, part.dense, &all),
                    None => Solution::failed(PlanStatus::NoPath, run),
                }
            }
        }
    }
}

struct Ctx<'c> {
    all: &'c Checker,
    all_ids: Vec<usize>,
    first: bool,
    /// Iterations the intermediate-goal search may use before the fallback takes over.
    search_limit: usize,
    searching: bool,
}

impl Ctx<'_> {
    /// Plans a forward path from `start` into `goal` whose end can be continued from
    /// `goal_root` (the root of reversed trees), avoiding every detected obstacle; obstacles
    /// in `considered` are avoided from the outset.
    fn segment(
        &mut self,
        run: &mut Run<'_>,
        start: State,
        goal: Target,
        goal_root: State,
        considered: Vec<usize>,
        depth: usize,
    ) -> Option<Part> {
        if depth > MAX_DEPTH || run.exhausted() || self.over_limit(run) {
            return None;
        }
        let problem = run.problem;
        let checker = Checker::new(problem, &considered);
        let sampler = run.sampler(goal.pos, &considered, true);
        let mut tree = Tree::with_steer(start, false, start_steer(problem, &start));
        let budget = if self.first {
            problem
                .config
                .subtree_iterations
                .max(problem.config.max_iterations / 4)
        } else {
            problem.config.subtree_iterations
        };
        let reached = run.grow(&mut tree, &checker, &sampler, &goal, budget);
        run.record(
            &tree,
            format!(
                "pRRT {} obstacle(s) considered, depth {depth}",
                considered.len()
            ),
        );
        let id = reached?;
        let (nodes, dense) = tree.path(id, &checker, &run.steering);
        let mut part = Part { nodes, dense };
        if self.first {
            run.trace.initial_path = part.dense.iter().map(|s| P::new(s.x, s.y)).collect();
            self.first = false;
        }
        if goal.heading.is_some() {
            // a posed sub-goal: join exactly onto the goal root
            self.append_join(&mut part, &goal_root, &checker)?;
        }
        let Some(hit) = self.first_obstacle(&part.dense, &considered) else {
            return Some(part);
        };
        // the part is hindered by obstacle `hit`: go around it via intermediate goals
        let mut cons = considered.clone();
        cons.push(hit);
        let name = problem.obstacles[hit].name.clone();
        if !run.trace.hindering.contains(&name) {
            run.trace.hindering.push(name);
        }
        let cons_checker = Checker::new(problem, &cons);
        let goals = self.candidate_goals(run, &start, &goal, hit);
        for g in goals {
            if run.exhausted() || self.over_limit(run) {
                return None;
            }
            if let Some(p) = self.via(run, start, goal, goal_root, g, &cons, &cons_checker, depth) {
                run.trace.chosen_goals.push(g);
                return Some(p);
            }
        }
        None
    }

    /// Whether the intermediate-goal search has used its share of the budget.
    fn over_limit(&self, run: &Run<'_>) -> bool {
        self.searching && run.iterations >= self.search_limit
    }

    /// Last resort when every intermediate goal failed: pRRT from `start` into `goal` with
    /// every detected obstacle considered, on the remaining budget.
    fn direct(
        &mut self,
        run: &mut Run<'_>,
        start: State,
        goal: Target,
        goal_root: State,
    ) -> Option<Part> {
        if run.exhausted() {
            return None;
        }
        let problem = run.problem;
        let sampler = run.sampler(goal.pos, &self.all_ids, true);
        let mut tree = Tree::with_steer(start, false, start_steer(problem, &start));
        let budget = run.budget.saturating_sub(run.iterations);
        let reached = run.grow(&mut tree, self.all, &sampler, &goal, budget);
        run.record(&tree, "pRRT all obstacles considered (fallback)".into());
        let id = reached?;
        let (nodes, dense) = tree.path(id, self.all, &run.steering);
        let mut part = Part { nodes, dense };
        if goal.heading.is_some() {
            self.append_join(&mut part, &goal_root, self.all)?;
        }
        Some(part)
    }

    /// Tries one intermediate goal `g`: forward tree start → g, reversed tree goal_root →
    /// forward leaf, then repairs broken parts recursively.
    #[allow(clippy::too_many_arguments)]
    fn via(
        &mut self,
        run: &mut Run<'_>,
        start: State,
        goal: Target,
        goal_root: State,
        g: P,
        cons: &[usize],
        checker: &Checker,
        depth: usize,
    ) -> Option<Part> {
        let problem = run.problem;
        let sub = problem.config.subtree_iterations;
        let t1_target = Target {
            pos: g,
            radius: problem.config.connect_distance.max(1.0),
            heading: None,
        };
        let s1 = run.sampler(g, cons, true);
        let mut t1 = Tree::with_steer(start, false, start_steer(problem, &start));
        let r1 = run.grow(&mut t1, checker, &s1, &t1_target, sub);
        run.record(
            &t1,
            format!("start→intermediate goal ({:.1}, {:.1})", g.x, g.y),
        );
        let leaf1 = r1?;
        let leaf1_state = t1.nodes()[leaf1].state;
        // the destination tree grows (reversed) toward the same intermediate goal, sampling
        // the same map (a sampler is immutable, and rebuilding it would give the same one)
        let mut t2 = Tree::new(goal_root, true);
        let mut r2 = run.grow(&mut t2, checker, &s1, &t1_target, sub);
        if let Some(l2) = r2 {
            let s2 = t2.nodes()[l2].state;
            let close = ((s2.x - leaf1_state.x).powi(2) + (s2.y - leaf1_state.y).powi(2)).sqrt()
                <= 2.0 * t1_target.radius;
            let aligned = crate::vehicle::wrap_angle(s2.heading - leaf1_state.heading).abs()
                <= JOIN_HEADING_TOL;
            if !(close && aligned && joinable(&leaf1_state, &s2, checker)) {
                // RRT-Connect step: the destination tree connects greedily to the start leaf
                r2 = super::rrt_connect::connect(run, &mut t2, &leaf1_state, checker);
            }
        }
        run.record(
            &t2,
            format!("destination→intermediate goal ({:.1}, {:.1})", g.x, g.y),
        );
        let leaf2 = r2?;
        let (n1, d1) = t1.path(leaf1, checker, &run.steering);
        let (n2, d2) = t2.path(leaf2, checker, &run.steering);
        let mut p1 = Part {
            nodes: n1,
            dense: d1,
        };
        let p2 = Part {
            nodes: n2,
            dense: d2,
        };
        let leaf2_state = p2.nodes[0];
        // join leaf1 → leaf2
        self.append_join(&mut p1, &leaf2_state, checker)?;
        let p1_broken = self.first_obstacle(&p1.dense, cons).is_some();
        let p2_broken = self.first_obstacle(&p2.dense, cons).is_some();
        let p1 = if p1_broken {
            let t = Target {
                pos: P::new(leaf2_state.x, leaf2_state.y),
                radius: problem.config.connect_distance,
                heading: Some((leaf2_state.heading, JOIN_HEADING_TOL)),
            };
            self.segment(run, start, t, leaf2_state, cons.to_vec(), depth + 1)?
        } else {
            p1
        };
        let p2 = if p2_broken {
            let from = *p1.nodes.last()?;
            self.segment(run, from, goal, goal_root, cons.to_vec(), depth + 1)?
        } else {
            p2
        };
        Some(concat(p1, p2))
    }

    /// Appends a checked straight join from the part's last state to `to`.
    fn append_join(&self, part: &mut Part, to: &State, checker: &Checker) -> Option<()> {
        let last = *part.nodes.last()?;
        let d = ((to.x - last.x).powi(2) + (to.y - last.y).powi(2)).sqrt();
        if d < 1e-9 {
            return Some(());
        }
        let js = checker.join_states(&last, to);
        if !Checker::join_is_forward(&last, to) || !js.iter().all(|s| checker.valid(s)) {
            return None;
        }
        part.dense.extend(js);
        let mut t = *to;
        t.speed = last.speed;
        part.nodes.push(t);
        Some(())
    }

    /// The first obstacle not in `considered` that the dense path hits.
    fn first_obstacle(&self, dense: &[State], considered: &[usize]) -> Option<usize> {
        dense.iter().find_map(|s| match self.all.hit(s) {
            Some(Hit::Obstacle(i)) if !considered.contains(&i) => Some(i),
            _ => None,
        })
    }

    /// Intermediate goals around obstacle `o`, shortest detour first.
    fn candidate_goals(&self, run: &mut Run<'_>, start: &State, goal: &Target, o: usize) -> Vec<P> {
        let problem = run.problem;
        let r = problem.safety_radius;
        let w = problem.vehicle.width;
        let pois = points_of_interest(&problem.obstacles[o].outline, w / 2.0);
        let s = P::new(start.x, start.y);
        let d = goal.pos;
        let mut goals: Vec<(f64, P)> = Vec::new();
        for &c in &pois {
            run.trace.points_of_interest.push(c);
            run.trace.safety_circles.push((c, r));
            for from in [s, d] {
                if let Some(ts) = tangent::tangent_points(from, c, r) {
                    for t in ts {
                        run.trace.tangents.push((from, t));
                    }
                }
            }
            for g in tangent::intermediate_goals(s, d, c, r) {
                run.trace.intermediate_goals.push(g);
                if !goal_usable(&g, problem) {
                    continue;
                }
                let cost = (g - s).norm() + (d - g).norm();
                goals.push((cost, g));
            }
        }
        goals.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out: Vec<P> = Vec::new();
        for (_, g) in goals {
            if out.iter().all(|q| (q - g).norm() > 0.5) {
                out.push(g);
            }
            if out.len() >= MAX_CANDIDATES {
                break;
            }
        }
        out
    }
}

/// Outline points kept as points of interest: greedily, each more than `min_gap` [m] from
/// every point kept before (the paper keeps points "with a distance more than half the width
/// of the ego vehicle").
pub fn points_of_interest(outline: &[P], min_gap: f64) -> Vec<P> {
    let mut out: Vec<P> = Vec::new();
    for p in outline {
        if out.iter().all(|q| (q - p).norm() > min_gap) {
            out.push(*p);
        }
    }
    out
}

/// An intermediate goal is usable when it is on the road, inside the bounds and at least
/// the footprint margin r_s − w/2 (but at least half the width) away from every detected
/// obstacle. The tangent construction only keeps a goal outside the safety circle of *its*
/// point of interest; next to a long edge it can lie closer than r_s to the neighbouring
/// edge points. Such goals are kept (the trees only need to come within `connect_distance`
/// of a goal, with the footprint checked at the full margin), goals inside or touching an
/// obstacle are not.
fn goal_usable(g: &P, problem: &Problem) -> bool {
    let (lo, hi) = problem.bounds;
    if !(g.x.is_finite() && g.y.is_finite()) || g.x < lo.x || g.x > hi.x || g.y < lo.y || g.y > hi.y
    {
        return false;
    }
    if !problem
        .roads
        .iter()
        .any(|r| crate::geometry::convex_contains(r, g))
    {
        return false;
    }
    let need = problem.margin().max(problem.vehicle.width / 2.0);
    problem
        .obstacles
        .iter()
        .all(|o| o.shape.signed_distance(g) >= need)
}

/// Whether a straight join from `a` to `b` is valid.
fn joinable(a: &State, b: &State, checker: &Checker) -> bool {
    Checker::join_is_forward(a, b) && checker.join_states(a, b).iter().all(|s| checker.valid(s))
}

/// The steering at a segment start: the problem's for its own start, else 0.
fn start_steer(problem: &Problem, s: &State) -> f64 {
    if s == &problem.start {
        problem.start_steer
    } else {
        0.0
    }
}

fn concat(mut a: Part, b: Part) -> Part {
    // b starts where a ends (a's last node is b's first)
    a.nodes.extend(b.nodes.into_iter().skip(1));
    a.dense.extend(b.dense.into_iter().skip(1));
    a
}
