//! Tracker parameters, owned by the tracking module; the world schema composes them under
//! `tracker`. Every field is documented in `docs/world-format.md`.

use serde::{Deserialize, Serialize};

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
    /// Weight w3 on (v − v_ref)² [s²/m²], v_ref the speed profile ([`super::mpc::profile`]).
    pub w_speed: f64,
    /// Weight on speed changes between ticks [s²/m²].
    pub w_smooth: f64,
    /// Lateral-acceleration limit of the speed profile [m/s²] (0: none; the steering-rate limit
    /// of the profile always holds).
    pub max_lateral_accel: f64,
    /// Footprint clearance to an obstacle below which the speed profile slows down [m]
    /// (0: never).
    pub slow_clearance: f64,
    /// Speed the profile allows at zero clearance, rising linearly to the top speed at
    /// `slow_clearance` [m/s].
    pub slow_speed: f64,
}

impl Default for TrackerConfig {
    fn default() -> Self {
        Self {
            stanley_k: 1.5,
            stanley_soft: 1.0,
            horizon: 20,
            control_horizon: 15,
            w_position: 1.0,
            w_curvature: 0.0,
            w_speed: 1.0,
            w_smooth: 0.5,
            max_lateral_accel: 2.0,
            slow_clearance: 1.0,
            slow_speed: 1.5,
        }
    }
}
