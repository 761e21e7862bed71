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
//! - *Connect(T1, T2)* is a join ([`super::join`]): a short, curvature-bounded Dubins
//!   curve, collision-checked, from a node of the start tree to a node of the destination
//!   tree. Two bicycle trees never meet exactly in position and heading, so the trees are
//!   joined as soon as *any* pair of their nodes within [`join::REACH`] tree motions can be
//!   joined, not only the two leaves at G; the start tree stops growing when it reaches G
//!   or meets the destination tree, the destination tree when it meets the start tree.
//!   G steers both trees (it is the centre of the map they sample), it need not lie on the
//!   joined path.
//! - *Tree reuse.* The hindered path is the branch of a tree that already cost iterations;
//!   its motions that stay valid with the hindering obstacle considered seed the new trees:
//!   its longest valid prefix seeds the start tree, its longest valid suffix (read backwards,
//!   each forward motion being a reversed motion of the destination tree) seeds the
//!   destination tree when the segment ends in the destination region. Seeded nodes cost
//!   no iterations; every iteration spent growing from them is counted. Likewise a broken
//!   part under repair is itself the first plan of its segment: it already ignores the
//!   obstacles not yet considered, so no new tree is grown just to find what hinders it.
//! - Hopeless work is cut short: a segment whose start (or posed sub-goal root) has no
//!   valid motion with the hindering obstacle considered, or whose posed root violates its
//!   margin, fails at once; during the intermediate-goal search the trees use the lattice
//!   only and a tree whose lattice is stuck stops growing ([`Tree::stuck`],
//!   [`Run::stop_when_stuck`]; the all-obstacles fallback explores, so pRRT-Connect stays
//!   complete); joins must end on a state valid against every detected obstacle
//!   (the join point lies on the final path whichever part is repaired later); intermediate
//!   goals inside any safety circle of the hindering obstacle are dropped; a segment whose
//!   search already failed (same start, goal root and considered obstacles) is not searched
//!   again.
//! - *Chained goals* ([`chain`]): a first path hindered by several obstacles is repaired in
//!   one pass — one tree through each obstacle's intermediate goal in driving order, every
//!   detected obstacle considered — instead of one recursion per obstacle (with one
//!   hindering obstacle the paper's two-tree search is kept; measured in docs/results.md).
//! - The destination tree grows with the reversed bicycle model (the paper's Algorithm 2
//!   grows `PRRT(x_d, x_g1)` forward, which would produce a path driving away from D).
//! - Recursion depth is bounded (8) and every tree shares the plan's iteration budget; each
//!   sub-tree gets at most `subtree_iterations`.
//! - When the intermediate-goal search fails — every goal of a hindering obstacle failed, or
//!   the search used a tenth of the iteration budget — the plan falls back to pRRT from the
//!   start with every detected obstacle considered, on the remaining budget (the paper does
//!   not say what happens then; without it the planner would give up while a path exists).
//! - Candidate goals that fall inside an obstacle's inflated region or off the road are
//!   skipped before any tree is grown.

use std::sync::Arc;

mod chain;
mod part;
mod trace;

use part::{Part, concat, find_join, seeded_join};
pub use trace::Trace;

use super::join;
use super::params::{JOIN_HEADING_TOL, PlannerConfig};
use super::planner::Planner;
use super::problem::{Problem, Target};
use super::run::Run;
use super::sampling::{DrivableCache, PlanRng};
use super::solution::{PlanStatus, Solution};
use super::tangent;
use super::termination::Termination;
use super::tree::{NodeIndex, Steering, Tree, can_move};
use super::validity::seq::SeqCheck;
use super::validity::{Checker, Hit};
use crate::geometry::P;
use crate::vehicle::State;

/// Parameters of pRRT-Connect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrrtcParams {
    /// Sampling iterations of one sub-tree before that goal is given up.
    pub subtree_iterations: usize,
    /// Distance at which two trees (or a tree and a goal point) are joined [m].
    pub connect_distance: f64,
}

impl PrrtcParams {
    /// From the world's planner parameters (`subtree_iterations`, `connect_distance`).
    pub fn from_config(c: &PlannerConfig) -> Self {
        PrrtcParams {
            subtree_iterations: c.subtree_iterations,
            connect_distance: c.connect_distance,
        }
    }
}

/// The paper's planner.
#[derive(Debug)]
pub struct Prrtc {
    params: PrrtcParams,
    drivable: DrivableCache,
}

impl Prrtc {
    /// A planner with `params`.
    pub fn new(params: PrrtcParams) -> Self {
        Prrtc {
            params,
            drivable: DrivableCache::default(),
        }
    }
}

/// Deepest recursion on broken parts.
const MAX_DEPTH: usize = 8;
/// Share of the iteration budget the intermediate-goal search may use (the obstacle-free
/// first tree included); the rest is kept for the all-obstacles fallback. 0.1 (600 of the
/// default 6000): a search that fails, fails slowly, and the fallback costs about what pRRT
/// does — measured on the paper-method benchmark against 0.25 and 0.5 (docs/results.md).
const SEARCH_SHARE: f64 = 0.1;

/// At most this many intermediate goals are tried per hindering obstacle.
const MAX_CANDIDATES: usize = 16;

impl Planner for Prrtc {
    fn name(&self) -> &str {
        "prrtc"
    }

    fn clear(&mut self) {
        self.drivable = DrivableCache::default();
    }

    fn solve(
        &mut self,
        problem: &Problem,
        all: &Checker,
        ptc: &Termination,
        rng: &mut PlanRng,
    ) -> Solution {
        let mut run = Run::new(problem, rng, ptc).with_cache(&self.drivable);
        run.guided = true;
        if let Some(s) = run.precheck(all) {
            return run.fail(s);
        }
        let goal_root = problem.goal_state();
        // the intermediate-goal search is the paper's heuristic stage: lattice extensions
        // only, and a stuck tree is given up; the fallback below explores, so it is complete
        let explore = run.steering.explore;
        run.steering.explore = 0.0;
        run.stop_when_stuck = true;
        let mut ctx = Ctx {
            all,
            all_ids: (0..problem.obstacles.len()).collect(),
            first: true,
            search_limit: (run.budget() as f64 * SEARCH_SHARE) as usize,
            params: self.params,
            trace: Trace::default(),
            searching: true,
            failed: Vec::new(),
        };
        let mut sol = match ctx.segment(
            &mut run,
            problem.start,
            problem.goal,
            goal_root,
            Vec::new(),
            0,
            None,
        ) {
            Some(part) => run.finish(part.nodes, part.dense, all),
            None => {
                // the intermediate-goal search gave up (or used its share of the budget):
                // plain pRRT with every detected obstacle on what is left
                ctx.searching = false;
                run.stop_when_stuck = false;
                run.steering.explore = explore;
                match ctx.direct(&mut run, problem.start, problem.goal, goal_root) {
                    Some(part) => run.finish(part.nodes, part.dense, all),
                    None => run.fail(PlanStatus::NoPath),
                }
            }
        };
        sol.details = Some(Arc::new(ctx.trace));
        sol
    }
}

struct Ctx<'c> {
    all: &'c Checker,
    params: PrrtcParams,
    /// The construction, for pictures.
    trace: Trace,
    all_ids: Vec<usize>,
    first: bool,
    /// Iterations the intermediate-goal search may use before the fallback takes over.
    search_limit: usize,
    searching: bool,
    /// Segments whose intermediate-goal search already failed, as (start, goal root,
    /// considered obstacles): the same search is not repeated.
    failed: Vec<(State, State, Vec<usize>)>,
}

impl Ctx<'_> {
    /// Plans a forward path from `start` into `goal` whose end can be continued from
    /// `goal_root` (the root of reversed trees), avoiding every detected obstacle; obstacles
    /// in `considered` are avoided from the outset. `initial`, when given, is the first plan
    /// of the segment (a broken part under repair) instead of a new tree.
    #[allow(clippy::too_many_arguments)]
    fn segment(
        &mut self,
        run: &mut Run<'_>,
        start: State,
        goal: Target,
        goal_root: State,
        considered: Vec<usize>,
        depth: usize,
        initial: Option<Part>,
    ) -> Option<Part> {
        if depth > MAX_DEPTH || run.exhausted() || self.over_limit(run) {
            return None;
        }
        let key = (start, goal_root, considered.clone());
        if self.failed.contains(&key) {
            return None;
        }
        let problem = run.problem;
        let checker = self.all.considering(&considered);
        let part = match initial {
            // a broken part being repaired is already a plan that ignores the obstacles
            // not yet considered: no new tree is needed to find what hinders it
            Some(p) => p,
            None => {
                let sampler = run.sampler(goal.pos, &considered, true);
                let mut tree = Tree::with_steer(start, false, start_steer(problem, &start));
                let budget = if self.first {
                    self.params.subtree_iterations.max(run.budget() / 4)
                } else {
                    self.params.subtree_iterations
                };
                let reached = run.grow(&mut tree, &checker, &sampler, &goal, budget);
                run.record(
                    &tree,
                    format!(
                        "pRRT {} obstacle(s) considered, depth {depth}",
                        considered.len()
                    ),
                );
                let mut part = Part::of_tree(&tree, reached?, &checker, &run.steering);
                if self.first {
                    self.trace.initial_path = part.dense.iter().map(|s| P::new(s.x, s.y)).collect();
                    run.initial_iterations = Some(run.iterations);
                    self.first = false;
                }
                if goal.heading.is_some() {
                    // a posed sub-goal: join exactly onto the goal root
                    self.append_join(&mut part, &goal_root, &checker, &run.steering)?;
                }
                part
            }
        };
        let Some(hit) = self.first_obstacle(&part.dense, &considered) else {
            return Some(part);
        };
        if depth == 0 && considered.is_empty() && goal.heading.is_none() {
            let hits = self.hindering(&part.dense);
            if let Some(p) = self.chain(run, start, goal, goal_root, &part, &hits) {
                return Some(p);
            }
        }
        // the part is hindered by obstacle `hit`: go around it via intermediate goals
        let mut cons = considered.clone();
        cons.push(hit);
        let name = problem.obstacles[hit].name.clone();
        if !self.trace.hindering.contains(&name) {
            self.trace.hindering.push(name);
        }
        let cons_checker = self.all.considering(&cons);
        // a posed sub-goal's root is where the reversed trees start: if it violates the
        // hindering obstacle's margin, no intermediate goal can help
        if goal.heading.is_some() && !cons_checker.valid(&goal_root) {
            return None;
        }
        // likewise when the segment's start, or a posed sub-goal's root, has no valid motion
        // at all with the hindering obstacle considered
        let steering = &run.steering;
        if !can_move(
            &start,
            start_steer(problem, &start),
            false,
            &cons_checker,
            steering,
        ) || (goal.heading.is_some()
            && !can_move(&goal_root, 0.0, true, &cons_checker, steering))
        {
            return None;
        }
        let goals = self.candidate_goals(run, &start, &goal, hit);
        for (k, g) in goals.into_iter().enumerate() {
            if run.exhausted() || self.over_limit(run) {
                return None;
            }
            // the seeded trees are the same for every goal: whether they join as they are
            // is asked once, with the first
            if let Some((p, steered)) = self.via(
                run,
                start,
                goal,
                goal_root,
                g,
                &cons,
                &cons_checker,
                &part,
                k == 0,
                depth,
            ) {
                if steered {
                    self.trace.chosen_goals.push(g);
                }
                return Some(p);
            }
        }
        if !run.exhausted() && !self.over_limit(run) {
            self.failed.push(key);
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
        let budget = run.budget().saturating_sub(run.iterations);
        let reached = run.grow(&mut tree, self.all, &sampler, &goal, budget);
        run.record(&tree, "pRRT all obstacles considered (fallback)".into());
        let id = reached?;
        let mut part = Part::of_tree(&tree, id, self.all, &run.steering);
        if goal.heading.is_some() {
            self.append_join(&mut part, &goal_root, self.all, &run.steering)?;
        }
        Some(part)
    }

    /// Tries one intermediate goal `g`: a forward tree from `start` grows toward g, then a
    /// reversed tree from the destination grows toward g until one of its nodes can be
    /// joined onto the forward tree; broken parts are then repaired recursively. Both trees
    /// start from the parts of the hindered path `hindered` that stay valid (see the module
    /// docs); with `try_seeded`, those seeded parts are first tried for a join as they are.
    /// Returns the part and whether it depends on g (false when the seeded parts joined
    /// without growing).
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
        hindered: &Part,
        try_seeded: bool,
        depth: usize,
    ) -> Option<(Part, bool)> {
        let problem = run.problem;
        let sub = self.params.subtree_iterations;
        let t1_target = Target {
            pos: g,
            radius: self.params.connect_distance.max(1.0),
            heading: None,
        };
        let join_r = join::reach(&run.steering);
        // on a route, the seeded parts end where the swerve around the hindering obstacle
        // must begin: two join radii away from it (an S-bend of two such arcs shifts the car
        // by up to 2ρ), so the trees leave the lane early enough to swerve smoothly
        let swerve = 2.0 * join::join_radius(&problem.vehicle, &run.steering);
        let hit_shape = cons.last().map(|&i| &problem.obstacles[i].shape);
        let keep = |s: &State| {
            problem.lane_guide().is_none()
                || hit_shape.is_none_or(|o| o.signed_distance(&P::new(s.x, s.y)) >= swerve)
        };
        let mut t1 = Tree::with_steer(start, false, start_steer(problem, &start));
        hindered.prefix_into(&mut t1, checker, &run.steering, &keep);
        // (a posed sub-goal must be joined at its root exactly, so only a destination
        // region lets the reversed tree start from the seed's end)
        let seeded = goal
            .heading
            .is_none()
            .then(|| hindered.suffix_tree(checker, &run.steering, &keep))
            .flatten();
        let mut t2 = match seeded {
            Some(t) => t,
            // an unseeded reversed tree starts at the goal root, which is then the path's
            // last state: it must itself be valid (extension checks leave out a motion's
            // start)
            None if checker.valid(&goal_root) => Tree::new(goal_root, true),
            None => return None,
        };
        // the start tree grows toward g; it may meet the (seeded) destination tree first
        let s1 = run.sampler(g, cons, true);
        let idx2 = NodeIndex::new(&t2);
        let steering = run.steering.clone();
        let checkers = (checker, self.all);
        let seeded_pair = if try_seeded {
            seeded_join(&t1, &t2, &idx2, join_r, checkers, &steering)
        } else {
            None
        };
        let steered = seeded_pair.is_none();
        let end1 = seeded_pair.map(|(i, j)| (i, Some(j))).or_else(|| {
            run.grow_joining(&mut t1, checker, &s1, &t1_target, sub, |t, i| {
                find_join(t, i, &t2, &idx2, join_r, checkers, &steering)
            })
        });
        run.record(
            &t1,
            format!("start→intermediate goal ({:.1}, {:.1})", g.x, g.y),
        );
        let Some((leaf1, partner)) = end1 else {
            run.record(
                &t2,
                format!("destination→intermediate goal ({:.1}, {:.1})", g.x, g.y),
            );
            return None;
        };
        // the destination tree grows (reversed) toward the same goal, sampling the same map,
        // until one of its nodes can be joined onto the start tree
        let (leaf1, leaf2) = match partner {
            Some(j) => (leaf1, Some(j)),
            None => {
                let idx1 = NodeIndex::new(&t1);
                let nowhere = Target::nowhere();
                match seeded_join(&t2, &t1, &idx1, join_r, checkers, &steering) {
                    Some((j, i)) => (i, Some(j)),
                    None => {
                        let r = run.grow_joining(&mut t2, checker, &s1, &nowhere, sub, |t, j| {
                            find_join(t, j, &t1, &idx1, join_r, checkers, &steering)
                        });
                        match r {
                            Some((j, Some(i))) => (i, Some(j)),
                            _ => (leaf1, None),
                        }
                    }
                }
            }
        };
        run.record(
            &t2,
            format!("destination→intermediate goal ({:.1}, {:.1})", g.x, g.y),
        );
        let leaf2 = leaf2?;
        let mut p1 = Part::of_tree(&t1, leaf1, checker, &run.steering);
        let p2 = Part::of_tree(&t2, leaf2, checker, &run.steering);
        let leaf2_state = p2.nodes[0];
        // the join point is on the final path whichever part gets repaired
        if !self.all.valid(&leaf2_state) {
            return None;
        }
        // join leaf1 → leaf2
        self.append_join(&mut p1, &leaf2_state, checker, &run.steering)?;
        let p1_broken = self.first_obstacle(&p1.dense, cons).is_some();
        let p2_broken = self.first_obstacle(&p2.dense, cons).is_some();
        let p1 = if p1_broken {
            let t = Target {
                pos: P::new(leaf2_state.x, leaf2_state.y),
                radius: self.params.connect_distance,
                heading: Some((leaf2_state.heading, JOIN_HEADING_TOL)),
            };
            self.segment(
                run,
                start,
                t,
                leaf2_state,
                cons.to_vec(),
                depth + 1,
                Some(p1),
            )?
        } else {
            p1
        };
        let p2 = if p2_broken {
            let from = *p1.nodes.last()?;
            self.segment(
                run,
                from,
                goal,
                goal_root,
                cons.to_vec(),
                depth + 1,
                Some(p2),
            )?
        } else {
            p2
        };
        Some((concat(p1, p2), steered))
    }

    /// Appends a checked join from the part's last state to `to`
    /// ([`join::join_or_straight`]).
    fn append_join(
        &self,
        part: &mut Part,
        to: &State,
        checker: &Checker,
        steering: &Steering,
    ) -> Option<()> {
        let last = *part.nodes.last()?;
        let d = ((to.x - last.x).powi(2) + (to.y - last.y).powi(2)).sqrt();
        if d < 1e-9 {
            return Some(());
        }
        let j = join::join_or_straight(&last, to, checker, steering)?;
        part.dense.extend(j.dense);
        part.motions.extend(j.nodes.iter().map(|_| None));
        part.nodes.extend(j.nodes);
        Some(())
    }

    /// The first obstacle not in `considered` that the dense path hits.
    fn first_obstacle(&self, dense: &[State], considered: &[usize]) -> Option<usize> {
        let mut seq = SeqCheck::new(self.all);
        dense.iter().find_map(|s| match seq.hit(s) {
            Some(Hit::Obstacle(i)) if !considered.contains(&i) => Some(i),
            _ => None,
        })
    }

    /// Intermediate goals around obstacle `o`, shortest detour first.
    fn candidate_goals(
        &mut self,
        run: &mut Run<'_>,
        start: &State,
        goal: &Target,
        o: usize,
    ) -> Vec<P> {
        let problem = run.problem;
        let r = problem.safety_radius;
        let w = problem.vehicle.width;
        let pois = points_of_interest(&problem.obstacles[o].outline, w / 2.0);
        let s = P::new(start.x, start.y);
        let d = goal.pos;
        let mut goals: Vec<(f64, P)> = Vec::new();
        for &c in &pois {
            self.trace.points_of_interest.push(c);
            self.trace.safety_circles.push((c, r));
            for from in [s, d] {
                if let Some(ts) = tangent::tangent_points(from, c, r) {
                    for t in ts {
                        self.trace.tangents.push((from, t));
                    }
                }
            }
            for g in tangent::intermediate_goals(s, d, c, r) {
                self.trace.intermediate_goals.push(g);
                // outside every safety circle of the obstacle, not only its own
                let outside = pois.iter().all(|q| (g - q).norm() >= r - 1e-6);
                if !outside || !goal_usable(&g, problem) {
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
/// obstacle. (Goals inside any safety circle of the hindering obstacle — next to a long
/// edge the tangent construction can put a goal inside a neighbouring point's circle — are
/// dropped before this check, in [`Ctx::candidate_goals`].)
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

/// The steering at a segment start: the problem's for its own start, else 0.
fn start_steer(problem: &Problem, s: &State) -> f64 {
    if s == &problem.start {
        problem.start_steer
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests;
