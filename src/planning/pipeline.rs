//! One plan from problem to followable path: planner setup, solve under a termination
//! condition, then the path simplifier. The plan's wall time covers all three stages.

use std::time::Instant;

use super::planner::Planner;
use super::problem::Problem;
use super::registry::PlannerSpec;
use super::sampling::PlanRng;
use super::simplify::{PathSimplifier, PiecewiseBezier};
use super::solution::Solution;
use super::termination::Termination;
use super::validity::Checker;

/// A planner and the simplifier after it; keeps the planner's state across plans (e.g. the
/// replans of one episode).
pub struct Pipeline {
    planner: Box<dyn Planner>,
    simplifier: Box<dyn PathSimplifier>,
}

impl Pipeline {
    /// `planner` followed by [`PiecewiseBezier`] smoothing.
    pub fn new(planner: Box<dyn Planner>) -> Self {
        Pipeline {
            planner,
            simplifier: Box::new(PiecewiseBezier),
        }
    }

    /// A pipeline of a new instance of `spec` with the problem's parameters.
    pub fn of(spec: &PlannerSpec, problem: &Problem) -> Self {
        Self::new(spec.build(&problem.config))
    }

    /// Replaces the simplifier.
    pub fn with_simplifier(mut self, simplifier: Box<dyn PathSimplifier>) -> Self {
        self.simplifier = simplifier;
        self
    }

    /// The planner's name.
    pub fn name(&self) -> &str {
        self.planner.name()
    }

    /// Plans `problem` with the RNG seeded from `seed`, until the problem's own budget
    /// ([`Termination::from_config`]) runs out.
    pub fn plan(&mut self, problem: &Problem, seed: u64) -> Solution {
        self.plan_until(problem, seed, &Termination::from_config(&problem.config))
    }

    /// Plans `problem` with the RNG seeded from `seed` until `ptc` says stop.
    pub fn plan_until(&mut self, problem: &Problem, seed: u64, ptc: &Termination) -> Solution {
        let t0 = Instant::now();
        let mut rng = <PlanRng as rand::SeedableRng>::seed_from_u64(seed);
        self.planner.setup(problem);
        let checker = Checker::all(problem);
        let mut sol = self.planner.solve(problem, &checker, ptc, &mut rng);
        self.simplifier.simplify(problem, &checker, &mut sol);
        // the plan's wall time includes smoothing and the reference path
        sol.stats.wall_time_s = t0.elapsed().as_secs_f64();
        sol
    }

    /// Forgets the planner's cached state.
    pub fn clear(&mut self) {
        self.planner.clear();
    }
}

/// Plans once with a new planner instance and a fresh RNG seeded from `seed`.
pub fn plan(planner: impl Into<PlannerSpec>, problem: &Problem, seed: u64) -> Solution {
    Pipeline::of(&planner.into(), problem).plan(problem, seed)
}
