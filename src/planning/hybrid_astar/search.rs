//! One Hybrid A* plan: nodes, open set, closed cells, the search loop, expansion by motion
//! primitives, the analytic expansion and path assembly (see [`super`] for the algorithm).

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::sync::Arc;

use super::analytic::{self, Analytic};
use super::heuristic::{Holonomic, dubins_length, dubins_to_point};
use super::params::HybridAStarParams;
use super::trace::{Ending, Trace};
use crate::geometry::P;
use crate::planning::join::join_radius;
use crate::planning::problem::Problem;
use crate::planning::run::Run;
use crate::planning::solution::{PlanStatus, Solution};
use crate::planning::tree::{Steering, Tree};
use crate::planning::validity::Checker;
use crate::planning::validity::seq::SeqCheck;
use crate::vehicle::{State, wrap_angle};

/// A search node.
#[derive(Debug, Clone)]
struct Node {
    state: State,
    parent: Option<usize>,
    /// Steering of the motion from the parent [rad] (the start's: `start_steer`).
    steer: f64,
    /// Cost from the start [m].
    g: f64,
    /// For goal nodes: how the destination is reached from the parent.
    tail: Option<Tail>,
}

/// The motion of a goal node from its parent.
#[derive(Debug, Clone)]
struct Tail {
    /// Raw-path nodes after the parent (the goal node's state last).
    nodes: Vec<State>,
    /// Dense states after the parent.
    dense: Vec<State>,
    /// An analytic expansion (else a primitive cut at the destination disc).
    analytic: bool,
}

/// An open-set entry: smallest f first, then smallest h (deeper), then oldest.
#[derive(PartialEq)]
struct Open {
    f: f64,
    h: f64,
    id: usize,
}
impl Eq for Open {}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f)
            .then_with(|| o.h.total_cmp(&self.h))
            .then_with(|| o.id.cmp(&self.id))
    }
}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The best node of a cell and whether the cell is closed.
struct CellEntry {
    g: f64,
    node: usize,
    closed: bool,
}

/// The search of one plan.
pub(super) struct Search<'p> {
    p: HybridAStarParams,
    problem: &'p Problem,
    checker: &'p Checker,
    steering: Steering,
    grid: Holonomic,
    goal: State,
    /// Dubins radius of the heuristic (L/tan δ_max) and of analytic expansions [m].
    rho_h: f64,
    rho_a: f64,
    nodes: Vec<Node>,
    open: BinaryHeap<Open>,
    cells: HashMap<(i64, i64, usize), CellEntry>,
    /// Expanded nodes in order (the explored tree for pictures).
    expanded: Vec<usize>,
    /// Cheapest goal node found.
    best_goal: Option<(f64, usize)>,
    trace: Trace,
    scratch: Vec<State>,
}

impl<'p> Search<'p> {
    /// A search of `problem` with `params`, checking with `checker`; builds the primitives
    /// and the 2-D heuristic grid.
    pub(super) fn new(
        params: HybridAStarParams,
        problem: &'p Problem,
        checker: &'p Checker,
        stop: &dyn Fn() -> bool,
    ) -> Self {
        let steering = primitives(&params, problem);
        let grid = Holonomic::build_until(problem, params.heuristic_cell, stop);
        let v = &problem.vehicle;
        Search {
            p: params,
            problem,
            checker,
            rho_h: v.min_turning_radius(),
            rho_a: join_radius(v, &steering),
            steering,
            trace: Trace {
                heuristic_cells: (grid.free_cells(), grid.cell()),
                ..Trace::default()
            },
            grid,
            goal: problem.goal_state(),
            nodes: Vec::new(),
            open: BinaryHeap::new(),
            cells: HashMap::new(),
            expanded: Vec::new(),
            best_goal: None,
            scratch: Vec::new(),
        }
    }

    fn cell_of(&self, s: &State) -> (i64, i64, usize) {
        let lo = self.problem.bounds.0;
        let n = self.p.headings.max(1);
        let t = (wrap_angle(s.heading) + std::f64::consts::PI) / std::f64::consts::TAU;
        (
            ((s.x - lo.x) / self.p.cell).floor() as i64,
            ((s.y - lo.y) / self.p.cell).floor() as i64,
            ((t * n as f64).floor() as usize).min(n - 1),
        )
    }

    fn heuristic(&self, s: &State) -> f64 {
        let h2 = self.grid.estimate(s.x, s.y);
        if !h2.is_finite() {
            return f64::INFINITY;
        }
        // the goal is the destination disc at any heading (see `push_goal`)
        let g = &self.problem.goal;
        h2.max(dubins_to_point(s, g.pos, g.radius, self.rho_h))
    }

    /// Cost of driving `len` [m] with steering `steer` after steering `prev` [rad]. A change
    /// beyond what the car follows at full speed over the primitive (the lattice's
    /// max_steer_rate · δT) is a slow manoeuvre and pays `slow_penalty` on top.
    fn cost(&self, len: f64, steer: f64, prev: f64) -> f64 {
        let dmax = self.problem.vehicle.max_steer.max(1e-9);
        let change = (steer - prev).abs();
        let full_speed = self.problem.vehicle.max_steer_rate * len / self.steering.speed.max(1e-9);
        len * (1.0
            + self.p.turn_penalty * steer.abs() / dmax
            + self.p.change_penalty * change / dmax
            + self.p.slow_penalty * (change - full_speed).max(0.0) / dmax)
    }

    /// Cost of the part of a motion of length `len` [m] through `states` that lies in a
    /// lane of the opposite direction (every fifth state is looked at).
    fn lane_cost(&self, states: &[State], len: f64) -> f64 {
        let Some(g) = self.problem.lane_guide() else {
            return 0.0;
        };
        if states.is_empty() || self.p.wrong_lane_penalty <= 0.0 {
            return 0.0;
        }
        let (mut n, mut wrong) = (0usize, 0usize);
        for s in states.iter().step_by(5) {
            n += 1;
            if g.wrong_way(P::new(s.x, s.y), s.heading) {
                wrong += 1;
            }
        }
        self.p.wrong_lane_penalty * len * wrong as f64 / n as f64
    }

    fn push_goal(&mut self, parent: usize, steer: f64, g: f64, tail: Tail) {
        if self.best_goal.is_some_and(|(bg, _)| bg <= g) {
            return;
        }
        let id = self.nodes.len();
        self.nodes.push(Node {
            state: *tail.nodes.last().expect("a goal node has an end"),
            parent: Some(parent),
            steer,
            g,
            tail: Some(tail),
        });
        self.best_goal = Some((g, id));
        self.trace.generated += 1;
        self.open.push(Open { f: g, h: 0.0, id });
    }

    /// Pushes the start; false when it cannot reach the destination at all.
    fn start(&mut self) -> bool {
        let s = self.problem.start;
        let h = self.heuristic(&s);
        if !h.is_finite() {
            return false;
        }
        self.nodes.push(Node {
            state: s,
            parent: None,
            steer: self.problem.start_steer,
            g: 0.0,
            tail: None,
        });
        let c = self.cell_of(&s);
        self.cells.insert(
            c,
            CellEntry {
                g: 0.0,
                node: 0,
                closed: false,
            },
        );
        self.trace.generated += 1;
        self.open.push(Open {
            f: self.p.heuristic_weight * h,
            h,
            id: 0,
        });
        true
    }

    /// Records the explored tree and ends `run` with the path to `found`, or without one
    /// (`Infeasible` when the 2-D grid proved there is none, `Exhausted` when there is none at
    /// its finest resolution, `NoPath` when
    /// the budget ran out), the [`Trace`] in the solution's details; `before` are the
    /// expansions of coarser searches that came first.
    fn finish(mut self, found: Option<usize>, mut run: Run, before: usize) -> Solution {
        let tree = self.tree();
        run.record(&tree, "hybrid-astar explored".to_string());
        self.trace.expansions += before;
        let mut trace = self.trace.clone();
        let mut sol = match found {
            Some(id) => {
                let (raw, dense) = self.path(id);
                trace.analytic_from = self.nodes[id]
                    .tail
                    .as_ref()
                    .filter(|t| t.analytic)
                    .map(|t| raw.len() - 1 - t.nodes.len());
                run.finish(raw, dense, self.checker)
            }
            None => run.fail(match trace.ending {
                Ending::Unreachable => PlanStatus::Infeasible,
                Ending::Exhausted => PlanStatus::Exhausted,
                _ => PlanStatus::NoPath,
            }),
        };
        sol.details = Some(Arc::new(trace));
        sol
    }

    /// Runs the search: expands nodes (one iteration each) until a goal node is popped, a
    /// valid analytic expansion ends it, the open set empties or `run`'s budget is spent.
    /// Returns the goal node, if any; [`Trace::ending`] says why it ended.
    fn search(&mut self, run: &mut Run) -> Option<usize> {
        if !self.grid.complete() {
            // the wall-time budget ran out while the heuristic grid was built
            self.trace.ending = Ending::Budget;
            return None;
        }
        if !self.start() {
            self.trace.ending = Ending::Unreachable;
            return None;
        }
        self.trace.ending = Ending::Exhausted;
        while let Some(Open { id, .. }) = self.open.pop() {
            if self.nodes[id].tail.is_some() {
                self.trace.ending = Ending::Solved;
                return Some(id);
            }
            let c = self.cell_of(&self.nodes[id].state);
            match self.cells.get_mut(&c) {
                Some(e) if e.node == id && !e.closed => e.closed = true,
                _ => continue, // replaced by a cheaper node, or closed already
            }
            if run.exhausted() {
                self.trace.ending = match self.best_goal {
                    Some(_) => Ending::BudgetWithPath,
                    None => Ending::Budget,
                };
                return self.best_goal.map(|(_, g)| g);
            }
            run.iterations += 1;
            self.trace.expansions += 1;
            self.expanded.push(id);
            let near = {
                let n = &self.nodes[id].state;
                (n.x - self.goal.x).hypot(n.y - self.goal.y) <= self.p.analytic_near
            };
            let due = (self.trace.expansions - 1).is_multiple_of(self.p.analytic_every.max(1));
            if (near || due) && self.analytic(id) {
                // Dolgov et al.: a collision-free analytic expansion ends the search (with
                // the cheapest goal node: a plain arrival may be cheaper)
                self.trace.ending = Ending::Solved;
                return self.best_goal.map(|(_, g)| g);
            }
            self.expand(id);
        }
        None
    }

    /// Tries the analytic expansion from node `id`; true when it was valid and is now the
    /// cheapest goal node.
    fn analytic(&mut self, id: usize) -> bool {
        let n = &self.nodes[id];
        let (s, g, steer) = (n.state, n.g, n.steer);
        if let Some((bg, _)) = self.best_goal
            && g + dubins_length(&s, &self.goal, self.rho_h) >= bg
        {
            return false;
        }
        self.trace.analytic_tried += 1;
        let spacing = self.steering.speed * self.steering.dt;
        let Ok(Analytic {
            dense,
            nodes,
            length,
            arc_length,
        }) = analytic::expand(
            &s,
            steer,
            &self.goal,
            self.rho_a,
            self.p.analytic_max_turn,
            // the analytic curve keeps the full-speed steering limit at its switches
            self.problem.vehicle.max_steer_rate * self.steering.dt,
            spacing,
            self.checker,
        )
        else {
            return false;
        };
        self.trace.analytic_valid += 1;
        let before = self.best_goal;
        let arc_steer = (self.problem.vehicle.wheelbase / self.rho_a).atan();
        let straight = length - arc_length;
        let cost = self.cost(straight, 0.0, 0.0)
            + self.cost(arc_length, arc_steer, arc_steer)
            + self.lane_cost(&dense, length);
        let tail = Tail {
            nodes,
            dense,
            analytic: true,
        };
        self.push_goal(id, 0.0, g + cost, tail);
        self.best_goal != before
    }

    /// Generates the successors of node `id`.
    fn expand(&mut self, id: usize) {
        let (from, g, prev) = {
            let n = &self.nodes[id];
            (n.state, n.g, n.steer)
        };
        let allowed = self.steering.allowed_mask(prev);
        let (v, dt) = (self.steering.speed, self.steering.dt);
        let len = v * dt;
        for k in 0..self.steering.steers.len().min(64) {
            if allowed & (1u64 << k) == 0 {
                continue;
            }
            let d = self.steering.steers[k];
            let mut states = std::mem::take(&mut self.scratch);
            states.clear();
            let (mut ok, mut arrived) = (true, false);
            let arc = self.checker.arc_iter(&from, v, d, dt);
            let total = arc.len();
            let mut seq = SeqCheck::new(self.checker);
            for (q, sc) in arc {
                if !seq.valid_sc(&q, sc) {
                    ok = false;
                    break;
                }
                states.push(q);
                if self.problem.goal.contains(&q) {
                    arrived = true;
                    break;
                }
            }
            if ok && arrived {
                let frac = states.len() as f64 / total.max(1) as f64;
                let end = *states.last().expect("arrived at a state");
                let g2 = g + self.cost(len * frac, d, prev) + self.lane_cost(&states, len * frac);
                let tail = Tail {
                    nodes: vec![end],
                    dense: states.clone(),
                    analytic: false,
                };
                self.push_goal(id, d, g2, tail);
            } else if ok {
                let end = *states.last().expect("an arc has states");
                let g2 = g + self.cost(len, d, prev) + self.lane_cost(&states, len);
                self.successor(id, end, d, g2);
            }
            self.scratch = states;
        }
    }

    /// Adds a successor at `end` unless its cell is closed or has a cheaper node.
    fn successor(&mut self, parent: usize, end: State, steer: f64, g: f64) {
        let c = self.cell_of(&end);
        if let Some(e) = self.cells.get(&c)
            && (e.closed || e.g <= g)
        {
            return;
        }
        let h = self.heuristic(&end);
        if !h.is_finite() || self.best_goal.is_some_and(|(bg, _)| g + h >= bg) {
            return;
        }
        let id = self.nodes.len();
        self.nodes.push(Node {
            state: end,
            parent: Some(parent),
            steer,
            g,
            tail: None,
        });
        self.cells.insert(
            c,
            CellEntry {
                g,
                node: id,
                closed: false,
            },
        );
        self.trace.generated += 1;
        self.open.push(Open {
            f: g + self.p.heuristic_weight * h,
            h,
            id,
        });
    }

    /// The raw and dense path to node `id`.
    fn path(&self, id: usize) -> (Vec<State>, Vec<State>) {
        let mut chain = vec![id];
        while let Some(p) = self.nodes[*chain.last().expect("non-empty")].parent {
            chain.push(p);
        }
        chain.reverse();
        let root = self.nodes[chain[0]].state;
        let (mut raw, mut dense) = (vec![root], vec![root]);
        for w in chain.windows(2) {
            let (a, b) = (&self.nodes[w[0]], &self.nodes[w[1]]);
            match &b.tail {
                Some(t) => {
                    raw.extend_from_slice(&t.nodes);
                    dense.extend_from_slice(&t.dense);
                }
                None => {
                    let (v, dt) = (self.steering.speed, self.steering.dt);
                    dense.extend(self.checker.arc_states(&a.state, v, b.steer, dt));
                    raw.push(b.state);
                }
            }
        }
        for s in raw.iter_mut().chain(dense.iter_mut()) {
            s.speed = self.steering.speed;
        }
        (raw, dense)
    }

    /// The explored tree: every expanded node and its parent edge.
    fn tree(&self) -> Tree {
        let mut tree = Tree::with_steer(self.problem.start, false, self.problem.start_steer);
        let mut at: HashMap<usize, usize> = HashMap::new();
        for &id in &self.expanded {
            let n = &self.nodes[id];
            match n.parent {
                None => {
                    at.insert(id, 0);
                }
                Some(p) => {
                    if let Some(&tp) = at.get(&p) {
                        let t = tree.attach(tp, n.state, n.steer, self.steering.dt, &self.steering);
                        at.insert(id, t);
                    }
                }
            }
        }
        tree
    }
}

/// Searches `problem` at the resolution of `params` and, while the open set empties without
/// a path, again at finer ones: cells and primitive duration halved, up to
/// `params.refinements` times, within one budget. The coarser searches' trees are kept for
/// pictures.
pub(super) fn solve(
    params: HybridAStarParams,
    problem: &Problem,
    checker: &Checker,
    mut run: Run,
) -> Solution {
    let mut p = params;
    let mut before = 0;
    for level in 0.. {
        let mut search = Search::new(p, problem, checker, &|| run.interrupted());
        search.trace.refinements = level;
        let found = search.search(&mut run);
        if found.is_some()
            || search.trace.ending != Ending::Exhausted
            || level >= params.refinements
            || run.exhausted()
        {
            return search.finish(found, run, before);
        }
        run.record(
            &search.tree(),
            format!("hybrid-astar explored, {} m cells (exhausted)", p.cell),
        );
        before += search.trace.expansions;
        p.cell /= 2.0;
        p.step_time /= 2.0;
    }
    unreachable!("the loop returns at the last level")
}

/// The primitives' steering set and duration for `params` on `problem`.
pub(super) fn primitives(params: &HybridAStarParams, problem: &Problem) -> Steering {
    let mut steering = Steering::from_problem(problem);
    let n = (params.steers.max(3)) | 1;
    let dmax = problem.vehicle.max_steer;
    steering.steers = (0..n)
        .map(|k| -dmax + 2.0 * dmax * k as f64 / (n - 1) as f64)
        .collect();
    let min_len = 1.1 * params.cell * std::f64::consts::SQRT_2;
    let speed = steering.speed.max(1e-3);
    steering.speed = speed;
    steering.dt = params.step_time.max(min_len / speed);
    // the steering may change by max_steer_rate / manoeuvre_speed per metre of primitive
    // (a car slowed to the manoeuvre speed follows it; the change penalty prices it)
    steering.max_change = steering.per_metre * speed * steering.dt;
    steering
}
