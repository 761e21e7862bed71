//! Hybrid A* (Dolgov, Thrun, Montemerlo & Diebel 2008): A* over a 3-D grid of
//! (x, y, heading) cells whose nodes keep the continuous state that reached them.
//!
//! - **Motion primitives.** From a node, the car drives forward for one motion of
//!   [`HybridAStarParams::step_time`] at the tree speed (1.79 m with the defaults) with one
//!   of [`HybridAStarParams::steers`] steering values spread evenly over ±δ_max (7: 0,
//!   ±0.2, ±0.4, ±0.6 rad) — the kinematic bicycle's exact arcs ([`Checker::arc_states`]),
//!   every state at the check resolution checked with the problem's [`Checker`] (all
//!   detected obstacles, curbs, bounds, the caller's constraint). The **steering-rate
//!   limit** holds between consecutive primitives as in the trees
//!   ([`Steering::allowed_mask`](crate::planning::tree::Steering::allowed_mask):
//!   a change of at most max_steer_rate · δT, 0.48 rad); the start uses
//!   [`Problem::start_steer`]. Forward driving only.
//! - **Closed set.** Cells of [`HybridAStarParams::cell`] (1 m) × 72 headings. The first node
//!   expanded in a cell closes it; a node reaching an open cell replaces the cell's node only
//!   when it is cheaper. A primitive is at least 1.1 cell diagonals long, so it always
//!   leaves its cell.
//! - **Cost.** Length, with small steering penalties (see
//!   [`HybridAStarParams::turn_penalty`]); every cost is at least the length driven.
//! - **Heuristic.** max(non-holonomic, holonomic): the shortest forward Dubins length to the
//!   destination pose ([`Problem::goal_state`], heading `goal_heading`) at the minimum
//!   turning radius L/tan δ_max, ignoring obstacles; and the 2-D grid distance to the
//!   destination over the cells the rear axle can occupy ([`heuristic::Holonomic`]).
//!   Admissibility: the Dubins term is a lower bound of the cost to the destination *pose*
//!   (what an analytic expansion reaches), but not of a plain arrival in the destination
//!   disc at another heading; the grid term is a lower bound in open space and a close
//!   estimate around obstacles. Hybrid A* is not optimal anyway (one continuous state per
//!   cell), so the heuristic steers rather than proves.
//! - **Analytic expansion.** At every [`HybridAStarParams::analytic_every`]-th expansion,
//!   and at every expansion within [`HybridAStarParams::analytic_near`] of the destination,
//!   a curve–straight–curve Dubins curve from the node to the destination pose is tried
//!   ([`analytic::expand`]) with the joins' radius
//!   ([`join_radius`](crate::planning::join::join_radius), 5.19 m: entering or leaving an
//!   arc is a steering change no larger than one motion's), whose first segment must be
//!   reachable from the node's steering, turning at most π in total; densified at
//!   the check resolution and checked. As in Dolgov et al., a valid one ends the search
//!   (unless a cheaper plain arrival is already known, which then wins).
//! - **Goal test.** A primitive whose checked states enter the destination disc
//!   (`problem.goal.contains`, no heading window) is cut at the first state inside and
//!   becomes a goal node in the open set; the search ends when it is popped (no open node
//!   promises less). When the budget runs out after a goal node was found, that path is
//!   returned.
//! - **Path.** The raw path is the node states (and, along an analytic expansion, points at
//!   most one motion apart); the dense path is every checked state in driving order, and
//!   [`Run::finish`] checks it once more.
//!
//! One **iteration** is one node expansion ([`Run::iterations`], so `max_iterations` and
//! the wall-time budget apply). The planner ignores the RNG: the same problem always gives
//! the same path.
//!
//! **`NoPath`** means one of three things: (1) the start's cell cannot reach the
//! destination in the 2-D grid — a proof that no path exists at all, since every valid
//! rear-axle position lies in a free cell (0 iterations); (2) the open set emptied — every
//! cell reachable with the primitives was expanded once, a proof that no path exists *at
//! this resolution* (of primitives and cells: the pruning keeps one continuous state per
//! cell, so a path needing a state that was pruned can be missed); (3) the budget ran out.
//! [`Trace`] in [`Solution::details`] says which.

pub mod analytic;
pub mod heuristic;
pub mod params;
mod search;
pub mod trace;

use std::sync::Arc;

pub use self::params::HybridAStarParams;
pub use self::trace::{Ending, Trace};
use super::planner::Planner;
use super::problem::Problem;
use super::run::Run;
use super::sampling::PlanRng;
use super::solution::Solution;
use super::termination::Termination;
use super::validity::Checker;

/// Hybrid A*.
#[derive(Debug)]
pub struct HybridAStar {
    params: HybridAStarParams,
}

impl HybridAStar {
    /// A planner with `params`.
    pub fn new(params: HybridAStarParams) -> Self {
        HybridAStar { params }
    }

    /// Its parameters.
    pub fn params(&self) -> &HybridAStarParams {
        &self.params
    }
}

impl Planner for HybridAStar {
    fn name(&self) -> &str {
        "hybrid-astar"
    }

    fn solve(
        &mut self,
        problem: &Problem,
        checker: &Checker,
        ptc: &Termination,
        rng: &mut PlanRng,
    ) -> Solution {
        let run = Run::new(problem, rng, ptc);
        if let Some(status) = run.precheck(checker) {
            let trace = Trace {
                ending: Ending::Precheck,
                ..Trace::default()
            };
            let mut sol = run.fail(status);
            sol.details = Some(Arc::new(trace));
            return sol;
        }
        search::solve(self.params, problem, checker, run)
    }
}

#[cfg(test)]
mod tests;
