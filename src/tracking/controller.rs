//! The controller interfaces: a lateral controller (steering) and a longitudinal one
//! (speed). Stanley ([`super::stanley`]) and the MPC ([`super::mpc`]) implement them; a new
//! controller (pure pursuit, LQR, ...) is one file implementing one trait, handed to
//! [`super::Tracker::with_controllers`].

use super::mpc::{Mpc, MpcStatus};
use crate::path::ReferencePath;
use crate::vehicle::State;

/// The reference a controller tracks: the planned path of the rear axle (the ego reference
/// point) and the same path shifted forward by the wheelbase along its heading (what the
/// front axle must follow for the rear axle to follow the plan).
#[derive(Debug, Clone, Copy)]
pub struct Reference<'a> {
    /// The planned path of the rear axle.
    pub rear: &'a ReferencePath,
    /// The front-axle path.
    pub front: &'a ReferencePath,
}

/// One steering decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralOutput {
    /// Steering command δ, positive = left, within ±max_steer [rad].
    pub steer: f64,
    /// Signed cross-track error of the point the controller tracks, positive = left [m].
    pub cross_track: f64,
    /// Heading error wrap(path − vehicle) at the tracked point [rad].
    pub heading_error: f64,
}

/// A steering controller.
pub trait LateralController: Send {
    /// Name, for reports.
    fn name(&self) -> &str;
    /// The path changed: forget projection hints (the default does nothing).
    fn reset(&mut self) {}
    /// The steering command for the rear-axle `state`.
    fn steer(&mut self, reference: Reference<'_>, state: &State) -> LateralOutput;
}

/// One speed decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LongitudinalOutput {
    /// Speed command for this tick [m/s].
    pub speed: f64,
    /// Solved or fell back to braking.
    pub status: MpcStatus,
    /// Wall time of the decision [s].
    pub solve_time_s: f64,
}

/// A speed controller.
pub trait LongitudinalController: Send {
    /// Name, for reports.
    fn name(&self) -> &str;
    /// The speed command at progress `s` [m] along `path` at speed `v` [m/s], stopping by
    /// `s_stop` [m] (infinite: no stop).
    fn speed(&mut self, path: &ReferencePath, s: f64, v: f64, s_stop: f64) -> LongitudinalOutput;
    /// Ticks that fell back to braking so far.
    fn failures(&self) -> u64 {
        0
    }
}

/// The MPC as the tracker's longitudinal controller.
impl LongitudinalController for Mpc {
    fn name(&self) -> &str {
        "mpc"
    }

    fn speed(&mut self, path: &ReferencePath, s: f64, v: f64, s_stop: f64) -> LongitudinalOutput {
        let out = self.solve(path, s, v, s_stop);
        LongitudinalOutput {
            speed: out.speed_cmd,
            status: out.status,
            solve_time_s: out.solve_time_s,
        }
    }

    fn failures(&self) -> u64 {
        Mpc::failures(self)
    }
}
