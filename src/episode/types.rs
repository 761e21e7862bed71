//! What an episode is asked to do and what it reports.

use std::sync::Arc;

use serde::Serialize;

use crate::geometry::P;
use crate::planning::{PlannerSpec, Solution};
use crate::sim::Incident;
use crate::tracking::{Tracker, TrackingError};
use crate::world::World;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeConfig {
    /// Planner (any registered or user-defined one).
    pub planner: PlannerSpec,
    /// Seed for the planner and the disturbances.
    pub seed: u64,
    /// Safety radius r_s [m].
    pub safety_radius: f64,
    /// Predict moving obstacles at constant velocity over this horizon [s] when checking.
    pub predict_horizon_s: Option<f64>,
    /// The tracker's controllers (any built-in or user-defined ones).
    pub tracker: TrackerSpec,
}

impl EpisodeConfig {
    /// The world's defaults: its planner, seed and safety radius; prediction over 3 s;
    /// Stanley + MPC.
    pub fn from_world(world: &World) -> Self {
        EpisodeConfig {
            planner: world.spec.planner.algorithm.into(),
            seed: world.spec.sim.seed,
            safety_radius: world.safety_radius(),
            predict_horizon_s: Some(3.0),
            tracker: TrackerSpec::default(),
        }
    }
}

/// Builds an episode's tracker from its world.
pub type TrackerFactory = Arc<dyn Fn(&World) -> Result<Tracker, TrackingError> + Send + Sync>;

/// A named tracker factory: what episodes, `compare --closed-loop` and studies take, so a
/// controller written outside the crate runs wherever Stanley + MPC does.
#[derive(Clone)]
pub struct TrackerSpec {
    name: String,
    factory: TrackerFactory,
}

impl TrackerSpec {
    /// A tracker named `name` built by `factory`.
    pub fn new(
        name: impl Into<String>,
        factory: impl Fn(&World) -> Result<Tracker, TrackingError> + Send + Sync + 'static,
    ) -> Self {
        TrackerSpec {
            name: name.into(),
            factory: Arc::new(factory),
        }
    }

    /// The name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A new tracker for `world`.
    pub fn build(&self, world: &World) -> Result<Tracker, TrackingError> {
        (self.factory)(world)
    }
}

impl Default for TrackerSpec {
    /// Stanley steering + MPC speed with the world's tracker parameters (`stanley+mpc`).
    fn default() -> Self {
        TrackerSpec::new("stanley+mpc", |w: &World| {
            Tracker::new(&w.spec.tracker, &w.spec.ego, w.spec.sim.dt)
        })
    }
}

impl PartialEq for TrackerSpec {
    /// Trackers are known by name.
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl std::fmt::Debug for TrackerSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "TrackerSpec({})", self.name)
    }
}

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Destination reached with no incident.
    Reached,
    /// Rapier reported contact with a vehicle or block.
    Collision,
    /// Rapier reported the ego over a pothole.
    Pothole,
    /// Rapier reported contact with a curb.
    OffRoad,
    /// The time limit passed.
    Timeout,
    /// The planner found no path.
    NoPath,
    /// The start is invalid at the safety radius r_s (the footprint inflated to r_s overlaps
    /// an obstacle, a curb or the bounds before the car moved): the episode cannot run at the
    /// radius it reports and ends at t = 0.
    InvalidStart,
}

impl Outcome {
    /// Every outcome, in report order.
    pub const ALL: [Outcome; 7] = [
        Outcome::Reached,
        Outcome::Collision,
        Outcome::Pothole,
        Outcome::OffRoad,
        Outcome::Timeout,
        Outcome::NoPath,
        Outcome::InvalidStart,
    ];

    /// The outcome of a report name (`None` for any other text).
    pub fn from_name(name: &str) -> Option<Outcome> {
        Outcome::ALL.into_iter().find(|o| o.name() == name)
    }

    /// Report name.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Collision => "collision",
            Outcome::Pothole => "pothole",
            Outcome::OffRoad => "off_road",
            Outcome::Timeout => "timeout",
            Outcome::NoPath => "no_path",
            Outcome::InvalidStart => "invalid_start",
        }
    }
}

/// One row of `trajectory.csv`: the state at time `t`, the command that led to it and its
/// tracking errors (see docs/tracking.md, "trajectory.csv").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Time of the state [s] (after the step; 0 for the initial state).
    pub t: f64,
    /// Rear-axle x [m].
    pub x: f64,
    /// Rear-axle y [m].
    pub y: f64,
    /// Heading [rad].
    pub heading: f64,
    /// Speed [m/s].
    pub speed: f64,
    /// Actual steering angle [rad].
    pub steer: f64,
    /// Commanded speed of the step that ended at `t` [m/s] (NaN for the initial state:
    /// no command led to it).
    pub cmd_speed: f64,
    /// Commanded steering of the step that ended at `t` [rad] (NaN for the initial state).
    pub cmd_steer: f64,
    /// Signed cross-track error of this state's rear axle to the reference path tracked
    /// at `t` (+ left) [m]; 0 without a path.
    pub cross_track_error: f64,
    /// Heading error of this state, wrap(heading − path tangent heading) at the same
    /// rear-axle projection as `cross_track_error` (+ = pointing left of the path) [rad];
    /// 0 without a path.
    pub heading_error: f64,
    /// Clearance of the footprint to the nearest obstacle [m].
    pub clearance: f64,
}

/// Wall-clock figures (the only non-deterministic part of a summary).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Timing {
    /// Total planning wall time [ms].
    pub planning_ms_total: f64,
    /// Longest single plan [ms].
    pub planning_ms_max: f64,
    /// Median MPC tick [ms].
    pub mpc_solve_ms_median: f64,
    /// Longest MPC tick [ms].
    pub mpc_solve_ms_max: f64,
    /// Whole episode [ms].
    pub wall_ms: f64,
}

/// Writes a clearance, or `null` for the "nothing in range" value −1.
fn clearance_or_null<S: serde::Serializer>(c: &f64, s: S) -> Result<S::Ok, S::Error> {
    if *c >= 0.0 {
        s.serialize_f64(*c)
    } else {
        s.serialize_none()
    }
}

impl Summary {
    /// The smallest clearance [m], `None` when no obstacle was ever in the world (it is
    /// measured to every obstacle the simulation holds, sensed or not).
    pub fn min_clearance(&self) -> Option<f64> {
        (self.min_clearance_m >= 0.0).then_some(self.min_clearance_m)
    }
}

/// The episode summary (`summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// World name.
    pub world: String,
    /// Planner name.
    pub planner: String,
    /// Tracker name: its controllers' names joined by `+` (`stanley+mpc` by default).
    pub tracker: String,
    /// Seed.
    pub seed: u64,
    /// Safety radius r_s [m].
    pub safety_radius_m: f64,
    /// Outcome.
    pub outcome: Outcome,
    /// Time at which the destination was reached [s] (None unless reached).
    pub time_to_goal_s: Option<f64>,
    /// Simulated time [s].
    pub sim_time_s: f64,
    /// Largest |cross-track error| over the rows of `trajectory.csv` [m].
    pub cross_track_error_max_m: f64,
    /// RMS cross-track error over the rows of `trajectory.csv` [m].
    pub cross_track_error_rms_m: f64,
    /// 95th percentile of |cross-track error| over the rows of `trajectory.csv` [m].
    pub cross_track_error_p95_m: f64,
    /// Largest |heading error| over the rows of `trajectory.csv` (rear-axle projection,
    /// see [`Tick::heading_error`]) [rad].
    pub heading_error_max_rad: f64,
    /// RMS heading error over the rows of `trajectory.csv` [rad].
    pub heading_error_rms_rad: f64,
    /// Smallest footprint clearance to any obstacle over the episode [m]; −1 when no
    /// obstacle was ever in the world (read it with [`Summary::min_clearance`]). `summary.json`
    /// writes that case as `null`.
    #[serde(serialize_with = "clearance_or_null")]
    pub min_clearance_m: f64,
    /// Incidents reported by rapier, each with its `kind` (`collision`, `pothole` or
    /// `off_road`); named `collisions` before 0.2 (see CHANGELOG).
    pub incidents: Vec<Incident>,
    /// Plans made after the first.
    pub replans: usize,
    /// Planning calls that returned no path.
    pub failed_plans: usize,
    /// Plans made at the policy's escape radius (w/2 by default) because tracking error
    /// brought the start inside an obstacle's margin under r_s (see
    /// [`super::ReplanPolicy`]). Each is a counted event, never a silent change of r_s.
    pub escape_plans: usize,
    /// Sampling iterations over all plans.
    pub planning_iterations: usize,
    /// Length of the first planned (smoothed) path [m].
    pub path_length_m: f64,
    /// Distance the rear axle drove [m].
    pub driven_length_m: f64,
    /// Metres driven in a lane of the opposite direction [m] (`None`: the world has no
    /// lanes; see [`super::lane_metrics`]).
    pub wrong_lane_m: Option<f64>,
    /// RMS distance of the rear axle to the route where no obstacle is within 10 m [m]
    /// (`None`: no route, or no such tick).
    pub lane_offset_rms_m: Option<f64>,
    /// Sign changes of the steering angle per 100 m driven.
    pub steer_reversals_per_100m: f64,
    /// Distance driven / simulated time [m/s].
    pub mean_speed_mps: f64,
    /// MPC ticks that fell back to braking.
    pub mpc_failures: u64,
    /// Names of obstacles that caused a replan, in order.
    pub replan_causes: Vec<String>,
    /// Whether the outcome depends on the machine, its load and the thread count: the world
    /// sets a wall-time budget per plan (`planner.max_time_ms`), so a plan ends when the
    /// clock says (see docs/reliability.md, "Determinism").
    pub machine_dependent: bool,
    /// Wall-clock figures.
    pub timing: Timing,
}

/// Everything an episode produced.
pub struct EpisodeResult {
    /// The summary.
    pub summary: Summary,
    /// The initial state (t = 0), the first row of `trajectory.csv`.
    pub start: Tick,
    /// One row per tick (the state after each step).
    pub ticks: Vec<Tick>,
    /// Every planning call, in order (`plans.csv`; the solved ones' paths in `path.csv`).
    pub plans: Vec<PlanRecord>,
    /// The last successful plan.
    pub last_plan: Option<Solution>,
    /// Every reference path driven, in order.
    pub references: Vec<Vec<P>>,
}

/// One planning call of an episode (a row of `plans.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRecord {
    /// Simulated time of the call [s].
    pub time: f64,
    /// Plan status name (`solved`, `no_path`, …).
    pub status: String,
    /// Why it failed or what it fell back to (empty when none).
    pub reason: String,
    /// Iterations, every attempt included.
    pub iterations: usize,
    /// Wall time of the call [ms] (not deterministic).
    pub wall_ms: f64,
    /// The obstacle whose hit on the remaining path caused this (re)plan (empty: the first
    /// plan, or a retry after a failed plan).
    pub cause: String,
    /// The safety radius planned at [m] (the escape radius w/2 for an escape plan).
    pub safety_radius_m: f64,
    /// The reference path driven when solved: (x, y, heading, curvature) per point.
    pub path: Vec<[f64; 4]>,
}

/// Mixes a seed and a counter into a new seed (splitmix64).
pub fn mix(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
