//! Errors building a tracker.

/// Errors building a tracker.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackingError {
    /// A Stanley gain or the vehicle geometry is out of range.
    #[error(
        "invalid Stanley parameters: k = {k} (>= 0), k_soft = {k_soft} (> 0), \
         wheelbase = {wheelbase} (> 0), max_steer = {max_steer} (> 0)"
    )]
    InvalidStanley {
        /// Cross-track gain [1/s].
        k: f64,
        /// Softening speed [m/s].
        k_soft: f64,
        /// Wheelbase [m].
        wheelbase: f64,
        /// Steering limit [rad].
        max_steer: f64,
    },
    /// An MPC parameter is out of range.
    #[error("invalid MPC parameter {name} = {value}: must be {expected}")]
    InvalidMpc {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The accepted range.
        expected: &'static str,
    },
    /// clarabel rejected the solver settings.
    #[error("clarabel rejected the MPC solver settings")]
    SolverSettings,
}
