//! Planner parameters, owned by the planning module (as rapier owns its
//! `IntegrationParameters`); the world schema composes them under `planner`.
//! Every field is documented in `docs/world-format.md`.

use serde::{Deserialize, Serialize};

/// Which planning algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum PlannerKind {
    /// Uniform-sampling RRT.
    Rrt,
    /// RRT with position-probability-map sampling.
    Prrt,
    /// Bidirectional RRT-Connect.
    RrtConnect,
    /// The paper's pRRT-Connect with intermediate goals.
    #[default]
    Prrtc,
}

impl PlannerKind {
    /// Every planner, in table order.
    pub const ALL: [PlannerKind; 4] = [Self::Rrt, Self::Prrt, Self::RrtConnect, Self::Prrtc];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Rrt => "rrt",
            Self::Prrt => "prrt",
            Self::RrtConnect => "rrt-connect",
            Self::Prrtc => "prrtc",
        }
    }
}

/// Units of the PPM's σ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum SigmaUnits {
    /// σ is a fraction of the map diagonal (normalised map coordinates, as in the paper).
    #[default]
    MapFraction,
    /// σ is in metres.
    Metres,
}

/// The path simplifier after every planner.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Smoothing {
    /// Shortcuts plus a continuous-curvature B-spline ([`super::smooth_cc`]).
    #[default]
    ContinuousCurvature,
    /// The paper's piecewise quadratic Bezier curves ([`super::simplify`]).
    Bezier,
}

/// Planner parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Algorithm used by `run` when the command line does not choose one.
    pub algorithm: PlannerKind,
    /// Sampling-iteration budget of one plan, summed over all trees.
    pub max_iterations: usize,
    /// Optional wall-time budget of one plan [ms].
    pub max_time_ms: Option<f64>,
    /// Integration time δT of one extension [s].
    pub step_time: f64,
    /// Number of steering inputs tried per lattice extension (odd, spread over ±δ_max).
    pub steer_samples: usize,
    /// Speed at which an exploring motion's steering change must be trackable [m/s]: the
    /// steering may change by max_steer_rate / `manoeuvre_speed` per metre of path (capped
    /// at the tree speed), a car slowed to this speed can follow it.
    pub manoeuvre_speed: f64,
    /// Probability that an iteration's extension explores with a random control and
    /// duration instead of the steering lattice (in [0, 1]; 0 = lattice only, which gives up
    /// probabilistic completeness).
    pub explore_fraction: f64,
    /// Speed used to grow the trees [m/s]; `None`: the ego max speed.
    pub tree_speed: Option<f64>,
    /// PPM goal bias λ (0 = uniform sampling).
    pub bias: f64,
    /// PPM goal standard deviation σ, in `sigma_units`.
    pub sigma: f64,
    /// Units of `sigma`.
    pub sigma_units: SigmaUnits,
    /// PPM grid cell size [m].
    pub ppm_cell: f64,
    /// PPM: width of the band around obstacles whose density is lowered [m].
    pub ppm_obstacle_band: f64,
    /// PPM: factor applied to the density inside that band (0 < f ≤ 1).
    pub ppm_obstacle_factor: f64,
    /// Collision-check resolution along an edge [m].
    pub check_resolution: f64,
    /// Clearance the footprint keeps from curbs (road edges) [m].
    pub curb_margin: f64,
    /// Distance at which two trees (or a tree and a goal point) are joined [m].
    pub connect_distance: f64,
    /// Sampling iterations of one sub-tree inside pRRT-Connect before giving that goal up.
    pub subtree_iterations: usize,
    /// Guide pRRT and pRRT-Connect along the world's route and its lanes (route following
    /// and a lane prior in the probability map, [`super::lanes`]); Hybrid A* prices the
    /// oncoming lane. No effect in a world without lanes. `false`: the paper's planners.
    pub lane_prior: bool,
    /// The path simplifier after the planner.
    pub smoothing: Smoothing,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            algorithm: PlannerKind::Prrtc,
            max_iterations: 6000,
            max_time_ms: None,
            step_time: 0.4,
            steer_samples: 7,
            manoeuvre_speed: 1.5,
            explore_fraction: 0.01,
            tree_speed: None,
            bias: 1000.0,
            sigma: 0.05,
            sigma_units: SigmaUnits::MapFraction,
            ppm_cell: 1.0,
            ppm_obstacle_band: 1.0,
            ppm_obstacle_factor: 0.1,
            check_resolution: 0.1,
            curb_margin: 0.5,
            connect_distance: 1.0,
            subtree_iterations: 200,
            lane_prior: true,
            smoothing: Smoothing::ContinuousCurvature,
        }
    }
}

/// Largest heading difference accepted where two trees (or path parts) join [rad].
pub const JOIN_HEADING_TOL: f64 = 0.35;
