//! RRT (LaValle 1998) and pRRT (Wu et al. 2021; the paper's Algorithm 1).
//!
//! One forward tree from the start with the kinematic bicycle extension of [`super::tree`].
//! RRT samples uniformly over the drivable area with a 5 % goal bias (OMPL's default, since
//! a kinodynamic tree almost never lands in a small goal disc by chance); pRRT samples the
//! position probability map ([`super::ppm`]) with bias λ and spread σ toward the goal, and no
//! extra goal bias. Both stop when a node lands in the destination disc (the paper's
//! `dist(x_new, x_goal) ≤ r_goal`).

use super::tree::Tree;
use super::validity::Checker;
use super::{PlanRng, PlanStatus, Planner, Problem, Run, Solution};

/// RRT (`prob: false`) or pRRT (`prob: true`).
pub struct Rrt {
    /// Sample from the position probability map (pRRT) instead of uniformly.
    pub prob: bool,
}

impl Planner for Rrt {
    fn name(&self) -> &'static str {
        if self.prob { "prrt" } else { "rrt" }
    }

    fn solve(&self, problem: &Problem, rng: &mut PlanRng) -> Solution {
        let mut run = Run::new(problem, rng);
        let checker = Checker::all(problem);
        let all: Vec<usize> = (0..problem.obstacles.len()).collect();
        if let Some(s) = run.precheck(&checker) {
            return Solution::failed(s, run);
        }
        let sampler = run.sampler(problem.goal.pos, &all, self.prob);
        let mut tree = Tree::with_steer(problem.start, false, problem.start_steer);
        let budget = run.budget;
        let reached = run.grow(&mut tree, &checker, &sampler, &problem.goal, budget);
        run.record(&tree, format!("{} start→destination", self.name()));
        match reached {
            Some(id) => {
                let (raw, dense) = tree.path(id, &checker, &run.steering);
                run.finish(raw, dense, &checker)
            }
            None => Solution::failed(PlanStatus::NoPath, run),
        }
    }
}
