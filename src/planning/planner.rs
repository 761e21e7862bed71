//! The planner interface (OMPL's `Planner`): stateful, with setup / solve / clear.

use super::problem::Problem;
use super::sampling::PlanRng;
use super::solution::Solution;
use super::termination::Termination;
use super::validity::Checker;

/// A planning algorithm.
///
/// A planner may keep state across plans — caches of what does not change between the
/// replans of one episode (the built-in ones keep which probability-map cells are drivable).
/// The caller calls [`setup`](Planner::setup) with each problem before
/// [`solve`](Planner::solve), and [`clear`](Planner::clear) to forget everything (a new
/// world). Results must be deterministic given the RNG state and the problem.
///
/// A planner returns the raw path (tree-node states, forward driving) and its dense states
/// at the check resolution; smoothing is the next stage ([`super::simplify`]), run by
/// [`super::Pipeline`]. [`super::Run`] gives any planner the shared machinery: the
/// termination condition, sampling, tree growth, the pre-check and the final re-check.
pub trait Planner: Send {
    /// Name, as on the command line and in reports.
    fn name(&self) -> &str;
    /// Prepares for `problem` (the default does nothing).
    fn setup(&mut self, _problem: &Problem) {}
    /// Plans until a path is found or `ptc` says stop. `checker` is the problem's validity
    /// (every obstacle, the curbs, the bounds and the problem's constraint), built once by
    /// the caller and used again by the path simplifier's re-check; a planner that needs a
    /// subset of the obstacles takes a view of it ([`Checker::considering`]).
    fn solve(
        &mut self,
        problem: &Problem,
        checker: &Checker,
        ptc: &Termination,
        rng: &mut PlanRng,
    ) -> Solution;
    /// Forgets every cached state (the default does nothing).
    fn clear(&mut self) {}
}
