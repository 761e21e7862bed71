//! When the closed loop replans, how long it waits after a failed plan, when it gives up,
//! and what it does when the car's own start is invalid under the safety radius.

use crate::planning::Problem;
use crate::planning::validity::{Checker, Hit};

/// The decisions of the loop's replanning (the loop itself replans when there is no path or
/// the remaining path hits a detected obstacle at r_s).
pub trait ReplanPolicy: Send {
    /// Ticks to wait after a failed plan before the next attempt.
    fn retry_ticks(&self) -> usize;
    /// Whether to end the episode as `no_path` after `consecutive_failures` failed plans;
    /// `has_path`: the car still holds an earlier (now blocked) path.
    fn give_up(&self, consecutive_failures: usize, has_path: bool) -> bool;
    /// The start is invalid under the problem's safety radius (tracking error brought the
    /// car inside its margin): the radius to plan at instead, or `None` to count a failed
    /// plan. Every such plan is counted in the summary's `escape_plans`.
    fn escape_radius(&self, problem: &Problem) -> Option<f64>;
}

/// The default policy: retry every [`RETRY_TICKS`]; give up after [`MAX_FAILED_REPLANS`]
/// consecutive failures (3 without any path); escape a start that violates an obstacle's
/// margin at zero margin beside the car (r = w/2 < r_s), still avoiding contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultPolicy {
    /// Ticks between attempts after a failed plan.
    pub retry_ticks: usize,
    /// Consecutive failures that end the episode while the car holds a blocked path.
    pub max_failed_replans: usize,
    /// Consecutive failures that end the episode while the car has no path at all.
    pub max_failed_without_path: usize,
    /// Escape a start inside an obstacle's margin at r = w/2 (false: the plan fails).
    pub escape_at_zero_margin: bool,
}

/// Consecutive failed replans after which the episode ends as `no_path` (with
/// [`RETRY_TICKS`] between attempts: about 10 s of being blocked).
pub const MAX_FAILED_REPLANS: usize = 20;

/// Ticks to wait after a failed replan before the next attempt.
pub const RETRY_TICKS: usize = 5;

impl Default for DefaultPolicy {
    fn default() -> Self {
        DefaultPolicy {
            retry_ticks: RETRY_TICKS,
            max_failed_replans: MAX_FAILED_REPLANS,
            max_failed_without_path: 3,
            escape_at_zero_margin: true,
        }
    }
}

impl ReplanPolicy for DefaultPolicy {
    fn retry_ticks(&self) -> usize {
        self.retry_ticks
    }

    fn give_up(&self, consecutive_failures: usize, has_path: bool) -> bool {
        consecutive_failures >= self.max_failed_replans
            || !has_path && consecutive_failures >= self.max_failed_without_path
    }

    fn escape_radius(&self, problem: &Problem) -> Option<f64> {
        let r = problem.vehicle.width / 2.0;
        if !self.escape_at_zero_margin || r >= problem.safety_radius {
            return None;
        }
        // only an obstacle's margin shrinks with the radius: a start on a curb, out of
        // bounds or violating the problem's constraint stays invalid at w/2
        matches!(
            Checker::all(problem).hit(&problem.start),
            Some(Hit::Obstacle(_))
        )
        .then_some(r)
    }
}
