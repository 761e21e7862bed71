//! RRT (LaValle 1998) and pRRT (Wu et al. 2021; the paper's Algorithm 1).
//!
//! One forward tree from the start with the kinematic bicycle extension of [`super::tree`].
//! RRT samples uniformly over the drivable area with a 5 % goal bias (OMPL's default, since
//! a kinodynamic tree almost never lands in a small goal disc by chance); pRRT samples the
//! position probability map ([`super::ppm`]) with bias λ and spread σ toward the goal, and no
//! extra goal bias. Both stop when a node lands in the destination disc (the paper's
//! `dist(x_new, x_goal) ≤ r_goal`).

use super::planner::Planner;
use super::problem::Problem;
use super::run::Run;
use super::sampling::{DrivableCache, PlanRng};
use super::solution::{PlanStatus, Solution};
use super::termination::Termination;
use super::tree::Tree;
use super::validity::Checker;

/// Parameters of RRT and pRRT.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtParams {
    /// Sample from the position probability map (pRRT) instead of uniformly with
    /// [`super::RRT_GOAL_BIAS`] (RRT).
    pub probability_map: bool,
}

impl RrtParams {
    /// Plain RRT.
    pub const RRT: RrtParams = RrtParams {
        probability_map: false,
    };

    /// pRRT (the map's λ, σ and cell come from the problem's `PlannerConfig`).
    pub const PRRT: RrtParams = RrtParams {
        probability_map: true,
    };
}

/// RRT or pRRT.
#[derive(Debug)]
pub struct Rrt {
    params: RrtParams,
    drivable: DrivableCache,
}

impl Rrt {
    /// A planner with `params`.
    pub fn new(params: RrtParams) -> Self {
        Rrt {
            params,
            drivable: DrivableCache::default(),
        }
    }

    fn prob(&self) -> bool {
        self.params.probability_map
    }
}

impl Planner for Rrt {
    fn name(&self) -> &str {
        if self.prob() { "prrt" } else { "rrt" }
    }

    fn solve(
        &mut self,
        problem: &Problem,
        checker: &Checker,
        ptc: &Termination,
        rng: &mut PlanRng,
    ) -> Solution {
        let prob = self.prob();
        let name = self.name().to_string();
        let mut run = Run::new(problem, rng, ptc).with_cache(&self.drivable);
        run.guided = prob;
        let all: Vec<usize> = (0..problem.obstacles.len()).collect();
        if let Some(s) = run.precheck(checker) {
            return run.fail(s);
        }
        let sampler = run.sampler(problem.goal.pos, &all, prob);
        let mut tree = Tree::with_steer(problem.start, false, problem.start_steer);
        let budget = run.budget();
        let reached = run.grow(&mut tree, checker, &sampler, &problem.goal, budget);
        run.record(&tree, format!("{name} start→destination"));
        match reached {
            Some(id) => {
                let (raw, dense) = tree.path(id, checker, &run.steering);
                run.finish(raw, dense, checker)
            }
            None => run.fail(PlanStatus::NoPath),
        }
    }

    fn clear(&mut self) {
        self.drivable = DrivableCache::default();
    }
}
