//! Sampling-based planners: RRT, pRRT, RRT-Connect and the paper's pRRT-Connect with
//! intermediate goals (`prrtc`); Hybrid A* ([`hybrid_astar`], a deterministic search, for
//! comparison); plus piecewise Bezier smoothing.
//!
//! The split follows OMPL: a [`Problem`] (ProblemDefinition) says what is known, a
//! [`Checker`](validity::Checker) (StateValidityChecker / MotionValidator) says which states
//! and motions are valid, a stateful [`Planner`] (setup / solve / clear) turns a problem into
//! a [`Solution`] until a [`Termination`] (PlannerTerminationCondition) says stop, and a
//! [`PathSimplifier`] smooths the result; [`Pipeline`] runs the three. Planners are found by
//! name in a [`Registry`]; a [`PlannerSpec`] is what episodes, comparisons and studies take,
//! so a planner written outside the crate runs wherever a built-in one does. [`Run`] is the
//! shared machinery any planner may use. Outcomes are values ([`PlanStatus::NoPath`]), never
//! panics. Planning knows nothing of rapier or of the world file format; it uses parry2d for
//! geometry.
//!
//! **Iterations** are counted as in the paper's table: one iteration is one sample drawn and
//! one extension attempted, summed over every tree grown for the plan, failed attempts
//! included. A greedy *connect* step (RRT-Connect) counts one iteration per extension
//! attempt. Hybrid A* draws no samples: its iteration is one node expansion.

pub mod bezier;
pub mod hybrid_astar;
pub mod join;
pub mod lanes;
pub mod params;
pub mod pipeline;
pub mod planner;
pub mod ppm;
pub mod problem;
pub mod prrtc;
pub mod registry;
pub mod rrt;
pub mod rrt_connect;
pub mod run;
pub mod sampling;
pub mod simplify;
pub mod smooth_cc;
pub mod solution;
pub mod tangent;
pub mod termination;
pub mod tree;
pub mod validity;

pub use params::{JOIN_HEADING_TOL, PlannerConfig, PlannerKind, SigmaUnits, Smoothing};
pub use pipeline::{Pipeline, plan};
pub use planner::Planner;
pub use problem::{Obstacle, Problem, Target};
pub use registry::{PlannerFactory, PlannerSpec, Registry, RegistryError};
pub use run::Run;
pub use sampling::{DrivableCache, PlanRng, RRT_GOAL_BIAS, SampleSource, Sampler};
pub use simplify::{PathSimplifier, PiecewiseBezier, SMOOTH_SPACING, piece_valid, polyline_states};
pub use solution::{Details, PlanStatus, Solution, Stats, TreeRecord};
pub use termination::Termination;

#[cfg(test)]
mod tests;
