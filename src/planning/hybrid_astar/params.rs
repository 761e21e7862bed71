//! Parameters of Hybrid A* ([`super::HybridAStar`]).

use crate::planning::params::PlannerConfig;

/// Parameters of Hybrid A*. [`HybridAStarParams::from_config`] takes the steering set and
/// the motion duration from the world's planner parameters; the rest are the defaults below.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridAStarParams {
    /// Side of the (x, y) cells of the closed set [m]. Default 1.0.
    pub cell: f64,
    /// Number of heading bins of the closed set over 2π. Default 72 (5°).
    pub headings: usize,
    /// Number of steering values of the motion primitives, spread evenly over ±δ_max
    /// (made odd so that straight driving is one of them, at least 3). Default: the
    /// world's `steer_samples` (7).
    pub steers: usize,
    /// Duration of one motion primitive at the tree speed [s]. Default: the world's
    /// `step_time` (0.4 s, 1.79 m at 10 mph); lengthened where needed so that a primitive
    /// is at least 1.1 cell diagonals long and always leaves its cell.
    pub step_time: f64,
    /// Side of the cells of the 2-D distance grid of the heuristic [m]. Default 0.5.
    pub heuristic_cell: f64,
    /// An analytic expansion (a Dubins curve to the destination pose) is tried at every
    /// `analytic_every`-th expansion. Default 5.
    pub analytic_every: usize,
    /// ... and at every expansion of a node this close to the destination [m]. Default 10.
    pub analytic_near: f64,
    /// Largest total turning of an analytic expansion [rad] (no loops). Default π.
    pub analytic_max_turn: f64,
    /// Cost of steering: a motion of length ℓ with steering δ costs
    /// ℓ · (1 + `turn_penalty` · |δ|/δ_max + `change_penalty` · |δ − δ_prev|/δ_max).
    /// Default 0.05.
    pub turn_penalty: f64,
    /// Cost of changing the steering (see `turn_penalty`). Default 0.1.
    pub change_penalty: f64,
    /// Extra cost of a slow manoeuvre: a steering change larger than the car follows at
    /// full speed over the primitive (max_steer_rate · its duration) costs ℓ ·
    /// `slow_penalty` · (excess)/δ_max on top (see `turn_penalty`). Default 1.0.
    pub slow_penalty: f64,
    /// Extra cost of driving in a lane against its direction of travel (the oncoming lane;
    /// [`crate::planning::lanes`]): a metre there costs 1 + this on top of the steering
    /// terms. Allowed, not banned: the own lane may be blocked. Only in worlds with lanes
    /// and `planner.lane_prior`. Default 1.0.
    pub wrong_lane_penalty: f64,
    /// Weight w of the heuristic in the open set's order f = g + w·h (weighted A*; w = 1
    /// is plain A*). Default 2.0.
    pub heuristic_weight: f64,
    /// How often the search is repeated at a finer resolution (cells and primitives halved)
    /// when the open set empties without a path. Default 2 (cells 1, 0.5, 0.25 m).
    pub refinements: usize,
}

impl Default for HybridAStarParams {
    fn default() -> Self {
        Self::from_config(&PlannerConfig::default())
    }
}

impl HybridAStarParams {
    /// The parameters for a world's planner configuration.
    pub fn from_config(c: &PlannerConfig) -> Self {
        HybridAStarParams {
            cell: 1.0,
            headings: 72,
            steers: c.steer_samples,
            step_time: c.step_time,
            heuristic_cell: 0.5,
            analytic_every: 5,
            analytic_near: 10.0,
            analytic_max_turn: std::f64::consts::PI,
            turn_penalty: 0.05,
            change_penalty: 0.1,
            slow_penalty: 1.0,
            wrong_lane_penalty: 1.0,
            heuristic_weight: 2.0,
            refinements: 2,
        }
    }
}
