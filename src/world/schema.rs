//! The RON world schema. Every field is documented in `docs/world-format.md`.
//!
//! Units are SI throughout: metres [m], seconds [s], radians [rad].

use serde::{Deserialize, Serialize};

use crate::vehicle::VehicleParams;

/// A 2-D point or vector `(x, y)` [m].
pub type P2 = (f64, f64);

/// A whole world file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// Optional human-readable name; defaults to the file stem.
    #[serde(default)]
    pub name: Option<String>,
    /// Axis-aligned map bounds [m].
    pub bounds: Bounds,
    /// The drivable area as a union of convex pieces.
    pub roads: Vec<RoadPiece>,
    /// The ego vehicle's dimensions and limits.
    #[serde(default)]
    pub ego: VehicleParams,
    /// Start pose of the ego rear axle.
    pub start: Pose,
    /// Destination region.
    pub destination: Destination,
    /// Static and moving obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// What the ego perceives.
    #[serde(default)]
    pub sensing: Sensing,
    /// Planner parameters.
    #[serde(default)]
    pub planner: PlannerConfig,
    /// Tracker (Stanley + MPC) parameters.
    #[serde(default)]
    pub tracker: TrackerConfig,
    /// Simulation parameters.
    #[serde(default)]
    pub sim: SimConfig,
    /// Optional expectations checked by `prrtc run --check`.
    #[serde(default)]
    pub expect: Option<Expect>,
}

/// Axis-aligned rectangle `min`..`max` [m].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower-left corner [m].
    pub min: P2,
    /// Upper-right corner [m].
    pub max: P2,
}

/// A pose: position [m] and heading [rad] (counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x [m].
    pub x: f64,
    /// y [m].
    pub y: f64,
    /// Heading [rad].
    #[serde(default)]
    pub heading: f64,
}

/// One convex piece of the drivable area.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum RoadPiece {
    /// Axis-aligned rectangle between two corners [m].
    Rect {
        /// Lower-left corner [m].
        min: P2,
        /// Upper-right corner [m].
        max: P2,
    },
    /// Convex polygon, vertices in order (either orientation) [m].
    Polygon(Vec<P2>),
}

/// Destination: a position with a tolerance radius, optionally a heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Destination {
    /// x of the rear axle at the destination [m].
    pub x: f64,
    /// y of the rear axle at the destination [m].
    pub y: f64,
    /// Desired final heading [rad]; used as the root heading of trees grown from the
    /// destination. `None`: the direction from start to destination.
    #[serde(default)]
    pub heading: Option<f64>,
    /// The destination is reached when the rear axle is within this distance [m].
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

fn default_tolerance() -> f64 {
    1.5
}

/// An obstacle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Unique name, used in incident reports.
    pub name: String,
    /// Shape and kind.
    pub kind: ObstacleKind,
    /// Pose of the shape's origin (its centre for `Vehicle` and circles) [m, rad]. Ignored
    /// for `Route` motion, whose first waypoint and first segment give the pose.
    #[serde(default)]
    pub pose: Pose,
    /// How it moves.
    #[serde(default)]
    pub motion: Motion,
    /// Time at which it joins the world [s]; `None`: present from the start.
    #[serde(default)]
    pub appear_at: Option<f64>,
}

/// Obstacle kinds. Shapes are given in the obstacle's own frame (origin at `pose`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ObstacleKind {
    /// Another car: an oriented box centred on the pose.
    Vehicle {
        /// Length along the heading [m].
        length: f64,
        /// Width across the heading [m].
        width: f64,
    },
    /// A pothole: driving over it is an incident, but it does not stop the car.
    Pothole(PotholeShape),
    /// Any solid convex polygon, vertices in the obstacle frame [m].
    Block(Vec<P2>),
}

/// Shape of a pothole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PotholeShape {
    /// A disc of the given radius centred on the pose.
    Circle {
        /// Radius [m].
        radius: f64,
    },
    /// A convex polygon in the obstacle frame [m].
    Polygon(Vec<P2>),
}

/// Motion of an obstacle.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Motion {
    /// Does not move.
    #[default]
    Static,
    /// Follows the waypoints [m] at `speed` [m/s], heading along each segment. At the last
    /// waypoint it stops, or starts over from the first when `repeat` is true.
    Route {
        /// At least two waypoints [m].
        waypoints: Vec<P2>,
        /// Speed along the route [m/s], > 0.
        speed: f64,
        /// Loop back to the first waypoint at the end.
        #[serde(default)]
        repeat: bool,
    },
    /// Moves with a constant velocity [m/s] from its pose, keeping its heading.
    Velocity {
        /// x velocity [m/s].
        vx: f64,
        /// y velocity [m/s].
        vy: f64,
    },
}

/// What the ego perceives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Sensing {
    /// Detection range from the ego rear axle [m].
    pub range: f64,
    /// Optional field of view centred on the heading [rad]; `None`: all around.
    pub fov: Option<f64>,
    /// Spacing of the outline points that describe a detected obstacle [m].
    pub outline_spacing: f64,
}

impl Default for Sensing {
    fn default() -> Self {
        Self {
            range: 40.0,
            fov: None,
            outline_spacing: 0.5,
        }
    }
}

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

    /// Parses a command-line name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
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
    /// Number of steering inputs tried per extension (odd, spread over ±δ_max).
    pub steer_samples: usize,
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
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            algorithm: PlannerKind::Prrtc,
            max_iterations: 6000,
            max_time_ms: None,
            step_time: 0.4,
            steer_samples: 7,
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
        }
    }
}

/// Tracker parameters: Stanley lateral control and MPC speed control.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrackerConfig {
    /// Stanley cross-track gain k [1/s].
    pub stanley_k: f64,
    /// Stanley softening speed k_soft [m/s].
    pub stanley_soft: f64,
    /// MPC prediction horizon [ticks].
    pub horizon: usize,
    /// MPC control horizon [ticks]; inputs after it are held.
    pub control_horizon: usize,
    /// Weight w1 on the progress error to the reference [1/m²].
    pub w_position: f64,
    /// Weight w2 on curvature-weighted speed K·v² [m·s²/m²].
    pub w_curvature: f64,
    /// Weight w3 on (v − v_max)² [s²/m²].
    pub w_speed: f64,
    /// Weight on speed changes between ticks [s²/m²].
    pub w_smooth: f64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            stanley_k: 1.5,
            stanley_soft: 1.0,
            horizon: 20,
            control_horizon: 15,
            w_position: 1.0,
            w_curvature: 20.0,
            w_speed: 1.0,
            w_smooth: 0.5,
        }
    }
}

/// Simulation parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Step length [s] (10 Hz).
    pub dt: f64,
    /// Episode time limit [s].
    pub time_limit: f64,
    /// Default random seed.
    pub seed: u64,
    /// Safety radius r_s from the ego centre line [m]; `None`: the ego width.
    pub safety_radius: Option<f64>,
    /// Actuation disturbances.
    pub disturbances: Disturbances,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt: 0.1,
            time_limit: 60.0,
            seed: 0,
            safety_radius: None,
            disturbances: Disturbances::default(),
        }
    }
}

/// Seeded actuation disturbances (all off by default).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Disturbances {
    /// Standard deviation of additive steering noise [rad].
    pub steer_noise: f64,
    /// Standard deviation of additive speed noise [m/s].
    pub speed_noise: f64,
    /// Constant steering bias [rad].
    pub steer_bias: f64,
    /// Apply each command one tick late.
    pub delay: bool,
}

/// Expectations of a world, checked by `prrtc run --check`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Expect {
    /// Expected outcome name (`reached`, `collision`, `no_path`, ...).
    pub outcome: Option<String>,
    /// Largest allowed cross-track error [m].
    pub max_cross_track_error: Option<f64>,
    /// Smallest allowed clearance [m].
    pub min_clearance: Option<f64>,
    /// Largest allowed number of replans.
    pub max_replans: Option<usize>,
    /// Largest allowed time to goal [s].
    pub max_time_to_goal: Option<f64>,
}
