//! One closed-loop episode: sense → (re)plan → Stanley + MPC → rapier step → metrics.
//!
//! Every tick (dt = `sim.dt`, 10 Hz by default):
//! 1. **Sense**: the obstacles the simulator's sensor reports (range, field of view), with
//!    their current shapes and outline points.
//! 2. **Check**: the remaining part of the current reference path (from the ego's progress
//!    on) is checked at the safety radius r_s against the detected obstacles — moving ones at
//!    their current pose and, with `predict_horizon_s`, at their constant-velocity predictions
//!    over that horizon.
//! 3. **Replan** (the prrtc recursion, or the chosen planner) from the current state when
//!    there is no plan or the remaining path collides. Planning runs inside the tick; its wall
//!    time and iterations are recorded. When a replan fails the car **brakes** (its
//!    remaining path is blocked, e.g. by crossing traffic) and the plan is retried every
//!    `RETRY_TICKS`; should the path clear meanwhile (the traffic passed) the car drives on.
//!    After `MAX_FAILED_REPLANS` consecutive failures (3 without any path) the episode ends
//!    as `no_path`.
//! 4. **Track**: Stanley steering + MPC speed (stopping at the destination).
//! 5. **Step** the rapier world with that command; record the rapier incidents, clearance,
//!    cross-track error and profiles. The episode ends at the first incident, when the
//!    destination is reached, or at the time limit.
//!
//! Each replan k uses the planner seed `mix(seed, k)`, so the episode is deterministic for a
//! given world and seed (wall-clock figures are kept apart in [`Timing`]).

use serde::Serialize;

use crate::geometry::{P, Shape};
use crate::planning::validity::Checker;
use crate::planning::{self, Obstacle, PlanStatus, Solution};
use crate::sim::{Command, Incident, IncidentKind, Sim};
use crate::tracking::Tracker;
use crate::vehicle::State;
use crate::world::{PlannerKind, World};

use super::stats::percentile;

/// Consecutive failed replans after which the episode ends as `no_path` (with
/// [`RETRY_TICKS`] between attempts: about 10 s of being blocked).
pub const MAX_FAILED_REPLANS: usize = 20;

/// Ticks to wait after a failed replan before the next attempt.
pub const RETRY_TICKS: usize = 5;

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeConfig {
    /// Planner.
    pub planner: PlannerKind,
    /// Seed for the planner and the disturbances.
    pub seed: u64,
    /// Safety radius r_s [m].
    pub safety_radius: f64,
    /// Predict moving obstacles at constant velocity over this horizon [s] when checking.
    pub predict_horizon_s: Option<f64>,
}

impl EpisodeConfig {
    /// The world's defaults: its planner, seed and safety radius; prediction over 3 s.
    pub fn from_world(world: &World) -> Self {
        EpisodeConfig {
            planner: world.spec.planner.algorithm,
            seed: world.spec.sim.seed,
            safety_radius: world.safety_radius(),
            predict_horizon_s: Some(3.0),
        }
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
}

impl Outcome {
    /// Report name.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::Collision => "collision",
            Outcome::Pothole => "pothole",
            Outcome::OffRoad => "off_road",
            Outcome::Timeout => "timeout",
            Outcome::NoPath => "no_path",
        }
    }
}

/// One row of `trajectory.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Time after the step [s].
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
    /// Commanded speed [m/s].
    pub cmd_speed: f64,
    /// Commanded steering [rad].
    pub cmd_steer: f64,
    /// Signed cross-track error of the front axle to the reference (+ left) [m].
    pub cross_track_error: f64,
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

/// The episode summary (`summary.json`).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// World name.
    pub world: String,
    /// Planner name.
    pub planner: String,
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
    /// Largest |cross-track error| [m].
    pub cross_track_error_max_m: f64,
    /// RMS cross-track error [m].
    pub cross_track_error_rms_m: f64,
    /// 95th percentile of |cross-track error| [m].
    pub cross_track_error_p95_m: f64,
    /// Largest |heading error| [rad].
    pub heading_error_max_rad: f64,
    /// RMS heading error [rad].
    pub heading_error_rms_rad: f64,
    /// Smallest footprint clearance to any obstacle over the episode [m].
    pub min_clearance_m: f64,
    /// Incidents reported by rapier.
    pub collisions: Vec<Incident>,
    /// Plans made after the first.
    pub replans: usize,
    /// Planning calls that returned no path.
    pub failed_plans: usize,
    /// Sampling iterations over all plans.
    pub planning_iterations: usize,
    /// Length of the first planned (smoothed) path [m].
    pub path_length_m: f64,
    /// Distance the rear axle drove [m].
    pub driven_length_m: f64,
    /// MPC ticks that fell back to braking.
    pub mpc_failures: u64,
    /// Names of obstacles that caused a replan, in order.
    pub replan_causes: Vec<String>,
    /// Wall-clock figures.
    pub timing: Timing,
}

/// Everything an episode produced.
pub struct EpisodeResult {
    /// The summary.
    pub summary: Summary,
    /// One row per tick.
    pub ticks: Vec<Tick>,
    /// The last successful plan.
    pub last_plan: Option<Solution>,
    /// Every reference path driven, in order.
    pub references: Vec<Vec<P>>,
}

/// Mixes a seed and a counter into a new seed (splitmix64).
pub fn mix(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Runs one episode.
pub fn run_episode(world: &World, cfg: &EpisodeConfig) -> EpisodeResult {
    let wall = std::time::Instant::now();
    let spec = &world.spec;
    let v = spec.ego;
    let dt = spec.sim.dt;
    let mut sim = Sim::new(world, cfg.seed);
    let mut tracker = Tracker::new(&spec.tracker, &v, dt)
        .expect("tracker parameters were validated with the world");
    let dest = P::new(spec.destination.x, spec.destination.y);
    let mut ticks = Vec::new();
    let mut references = Vec::new();
    let mut last_plan: Option<Solution> = None;
    let mut plans = 0usize;
    let mut failed = 0usize;
    let mut consecutive_failures = 0usize;
    let mut iterations = 0usize;
    let mut path_length = None;
    // which map cells are drivable does not change between replans: computed once
    let drivable = std::sync::Arc::new(planning::problem::DrivableCache::default());
    let mut causes = Vec::new();
    let mut timing = Timing::default();
    let mut mpc_times = Vec::new();
    let mut xte = Vec::new();
    let mut hdg = Vec::new();
    let mut min_clearance = sim.clearance();
    let mut driven = 0.0;
    let mut incidents: Vec<Incident> = Vec::new();
    let mut outcome = Outcome::Timeout;
    let mut time_to_goal = None;
    let mut checked_clear: Option<Vec<Obstacle>> = None;
    let steps = (spec.sim.time_limit / dt).ceil() as usize;
    let mut blocked;
    let mut next_attempt = 0usize;
    for tick in 0..steps {
        let ego = sim.ego();
        let state = ego.to_state();
        if (P::new(ego.x, ego.y) - dest).norm() <= spec.destination.tolerance {
            outcome = Outcome::Reached;
            time_to_goal = Some(sim.time());
            break;
        }
        // sense
        let detected = sim.detected_obstacles();
        let obstacles: Vec<Obstacle> = detected
            .iter()
            .flat_map(|d| predicted(d, cfg.predict_horizon_s, spec.sensing.outline_spacing))
            .collect();
        // check the remaining path
        let mut need = tracker.path().is_none();
        // The remaining path only shrinks as the car drives, so while the sensed obstacles
        // are exactly those of the last clean check, the check cannot fail: skip it.
        if !need && checked_clear.as_ref() != Some(&obstacles) {
            match remaining_hit(world, &tracker, &state, &obstacles, cfg.safety_radius) {
                Some(name) => {
                    need = true;
                    causes.push(name);
                }
                None => checked_clear = Some(obstacles.clone()),
            }
        }
        if need {
            checked_clear = None;
        }
        // the remaining path is blocked: brake until a replan succeeds or it clears
        blocked = need && tracker.path().is_some();
        if need && tick < next_attempt {
            // waiting after a failed replan
        } else if need {
            let mut problem = world.problem(state, obstacles.clone(), cfg.safety_radius);
            problem.start_steer = ego.steer;
            problem.drivable_cache = std::sync::Arc::clone(&drivable);
            let t0 = std::time::Instant::now();
            let mut sol = planning::plan(cfg.planner, &problem, mix(cfg.seed, plans as u64));
            if sol.status == PlanStatus::InvalidStart {
                // tracking error brought the car inside the safety margin: plan with no
                // margin beside the car to get away (still avoiding contact)
                problem.safety_radius = v.width / 2.0;
                iterations += sol.stats.iterations;
                sol = planning::plan(cfg.planner, &problem, mix(cfg.seed, plans as u64));
            }
            let ms = t0.elapsed().as_secs_f64() * 1000.0;
            timing.planning_ms_total += ms;
            timing.planning_ms_max = timing.planning_ms_max.max(ms);
            iterations += sol.stats.iterations;
            plans += 1;
            match (&sol.status, &sol.reference) {
                (PlanStatus::Solved, Some(r)) => {
                    consecutive_failures = 0;
                    blocked = false;
                    path_length.get_or_insert(sol.path_length());
                    tracker.set_path(r.clone());
                    references.push(sol.smoothed.clone());
                    last_plan = Some(sol);
                }
                _ => {
                    failed += 1;
                    consecutive_failures += 1;
                    next_attempt = tick + RETRY_TICKS;
                    if consecutive_failures >= MAX_FAILED_REPLANS
                        || tracker.path().is_none() && consecutive_failures >= 3
                    {
                        outcome = Outcome::NoPath;
                        break;
                    }
                }
            }
        }
        // track
        let out = tracker.command(&state, true);
        mpc_times.push(out.mpc_solve_time_s * 1000.0);
        xte.push(out.cross_track);
        hdg.push(out.heading_error);
        let cmd = Command {
            steer: out.steer,
            speed: if tracker.path().is_some() && !blocked {
                out.speed
            } else {
                0.0
            },
        };
        // step
        let report = sim.step(cmd);
        let e = report.ego;
        driven += ((e.x - ego.x).powi(2) + (e.y - ego.y).powi(2)).sqrt();
        let clearance = sim.clearance();
        min_clearance = min_clearance.min(clearance);
        ticks.push(Tick {
            t: report.time,
            x: e.x,
            y: e.y,
            heading: e.heading,
            speed: e.speed,
            steer: e.steer,
            cmd_speed: cmd.speed,
            cmd_steer: cmd.steer,
            cross_track_error: out.cross_track,
            clearance,
        });
        if !report.incidents.is_empty() {
            outcome = match report.incidents[0].kind {
                IncidentKind::Collision => Outcome::Collision,
                IncidentKind::Pothole => Outcome::Pothole,
                IncidentKind::Curb => Outcome::OffRoad,
            };
            incidents.extend(report.incidents);
            break;
        }
    }
    if outcome == Outcome::Timeout {
        // the last step may have reached the destination
        let e = sim.ego();
        if (P::new(e.x, e.y) - dest).norm() <= spec.destination.tolerance {
            outcome = Outcome::Reached;
            time_to_goal = Some(sim.time());
        }
    }
    let mut abs_x: Vec<f64> = xte.iter().map(|e: &f64| e.abs()).collect();
    abs_x.sort_by(f64::total_cmp);
    let rms = |v: &[f64]| {
        if v.is_empty() {
            0.0
        } else {
            (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt()
        }
    };
    mpc_times.sort_by(f64::total_cmp);
    timing.mpc_solve_ms_median = percentile(&mpc_times, 0.5);
    timing.mpc_solve_ms_max = mpc_times.last().copied().unwrap_or(0.0);
    timing.wall_ms = wall.elapsed().as_secs_f64() * 1000.0;
    let summary = Summary {
        world: world.name.clone(),
        planner: cfg.planner.name().into(),
        seed: cfg.seed,
        safety_radius_m: cfg.safety_radius,
        outcome,
        time_to_goal_s: time_to_goal,
        sim_time_s: sim.time(),
        cross_track_error_max_m: abs_x.last().copied().unwrap_or(0.0),
        cross_track_error_rms_m: rms(&xte),
        cross_track_error_p95_m: percentile(&abs_x, 0.95),
        heading_error_max_rad: hdg.iter().map(|h: &f64| h.abs()).fold(0.0, f64::max),
        heading_error_rms_rad: rms(&hdg),
        min_clearance_m: if min_clearance.is_finite() {
            min_clearance
        } else {
            -1.0
        },
        collisions: incidents,
        replans: plans.saturating_sub(1),
        failed_plans: failed,
        planning_iterations: iterations,
        path_length_m: path_length.unwrap_or(0.0),
        driven_length_m: driven,
        mpc_failures: tracker.mpc().failures(),
        replan_causes: causes,
        timing,
    };
    EpisodeResult {
        summary,
        ticks,
        last_plan,
        references,
    }
}

/// A detected obstacle as planner obstacles: its current shape and, when it moves and a
/// horizon is given, its shapes predicted at constant velocity every 0.5 s over the horizon.
fn predicted(
    d: &crate::sim::DetectedObstacle,
    horizon: Option<f64>,
    spacing: f64,
) -> Vec<Obstacle> {
    let mut out = vec![Obstacle {
        name: d.name.clone(),
        shape: d.shape.clone(),
        outline: d.outline.clone(),
    }];
    let (vx, vy) = d.velocity;
    if let Some(h) = horizon
        && vx.hypot(vy) > 0.05
    {
        let n = (h / 0.5).ceil() as usize;
        for k in 1..=n {
            let t = k as f64 * 0.5;
            let shape = translate(&d.shape, vx * t, vy * t);
            let outline = shape.outline_points(spacing);
            out.push(Obstacle {
                name: d.name.clone(),
                shape,
                outline,
            });
        }
    }
    out
}

fn translate(s: &Shape, dx: f64, dy: f64) -> Shape {
    let d = crate::geometry::V::new(dx, dy);
    match s {
        Shape::Circle { center, radius } => Shape::Circle {
            center: center + d,
            radius: *radius,
        },
        Shape::Polygon(pts) => Shape::Polygon(pts.iter().map(|p| p + d).collect()),
    }
}

/// The name of the first obstacle the remaining reference path hits at the safety radius.
fn remaining_hit(
    world: &World,
    tracker: &Tracker,
    state: &State,
    obstacles: &[Obstacle],
    safety_radius: f64,
) -> Option<String> {
    if obstacles.is_empty() {
        return None;
    }
    let path = tracker.path()?;
    let proj = path.project(P::new(state.x, state.y), None);
    let pts: Vec<P> = path
        .points()
        .iter()
        .zip(path.arclengths())
        .filter(|(_, s)| **s >= proj.s + 0.5)
        .map(|(p, _)| *p)
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let problem = world.problem(*state, obstacles.to_vec(), safety_radius);
    let all: Vec<usize> = (0..obstacles.len()).collect();
    let checker = Checker::new(&problem, &all);
    let states = planning::polyline_states(&pts, state.speed, &checker);
    states.iter().find_map(|s| match checker.hit(s) {
        Some(planning::validity::Hit::Obstacle(i)) => Some(obstacles[i].name.clone()),
        _ => None,
    })
}

/// One evaluated expectation of a world's `expect` section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExpectationResult {
    /// What was expected, e.g. `outcome == reached`.
    pub expectation: String,
    /// What was measured.
    pub measured: String,
    /// Whether it holds.
    pub pass: bool,
}

/// Evaluates the world's `expect` section against a summary (empty without one).
pub fn check_expectations(world: &World, s: &Summary) -> Vec<ExpectationResult> {
    let Some(x) = &world.spec.expect else {
        return Vec::new();
    };
    let mut out = Vec::new();
    if let Some(o) = &x.outcome {
        out.push(ExpectationResult {
            expectation: format!("outcome == {o}"),
            measured: s.outcome.name().into(),
            pass: s.outcome.name() == o,
        });
    }
    if let Some(m) = x.max_cross_track_error {
        out.push(ExpectationResult {
            expectation: format!("cross_track_error_max_m <= {m}"),
            measured: format!("{:.3}", s.cross_track_error_max_m),
            pass: s.cross_track_error_max_m <= m,
        });
    }
    if let Some(m) = x.min_clearance {
        out.push(ExpectationResult {
            expectation: format!("min_clearance_m >= {m}"),
            measured: format!("{:.3}", s.min_clearance_m),
            pass: s.min_clearance_m >= m,
        });
    }
    if let Some(m) = x.max_replans {
        out.push(ExpectationResult {
            expectation: format!("replans <= {m}"),
            measured: s.replans.to_string(),
            pass: s.replans <= m,
        });
    }
    if let Some(m) = x.max_time_to_goal {
        out.push(ExpectationResult {
            expectation: format!("time_to_goal_s <= {m}"),
            measured: s
                .time_to_goal_s
                .map_or("not reached".into(), |t| format!("{t:.1}")),
            pass: s.time_to_goal_s.is_some_and(|t| t <= m),
        });
    }
    out
}
