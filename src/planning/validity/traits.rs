//! The validity interfaces (OMPL's `StateValidityChecker` and `MotionValidator`), and the
//! constraint a caller injects into a [`Problem`](crate::planning::Problem).

use std::sync::Arc;

use crate::vehicle::State;

/// What makes a state invalid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hit {
    /// Obstacle with this index in `Problem::obstacles`.
    Obstacle(usize),
    /// A curb (road edge).
    Curb,
    /// The map bounds.
    Bounds,
    /// The caller's injected [`Constraint`].
    Constraint,
}

/// Says whether a state is valid.
pub trait StateValidityChecker: Send + Sync {
    /// `None` when `s` is valid, else what it hits.
    fn hit(&self, s: &State) -> Option<Hit>;
    /// Whether `s` is valid.
    fn is_valid(&self, s: &State) -> bool {
        self.hit(s).is_none()
    }
}

/// Says whether a motion, given as its dense states at the checker's resolution, is valid.
pub trait MotionValidator: Send + Sync {
    /// The first invalid state of the motion and what it hits.
    fn first_invalid(&self, states: &[State]) -> Option<(usize, Hit)>;
    /// Whether every state of the motion is valid.
    fn check_motion(&self, states: &[State]) -> bool {
        self.first_invalid(states).is_none()
    }
}

/// A state constraint the caller adds to a problem (a lane to keep, a region to avoid):
/// every planner's checker consults it after the geometric checks, and the smoothed path is
/// re-checked against it like against every obstacle.
#[derive(Clone)]
pub struct Constraint(Arc<dyn Fn(&State) -> bool + Send + Sync>);

impl Constraint {
    /// A constraint that holds where `valid` returns true.
    pub fn new(valid: impl Fn(&State) -> bool + Send + Sync + 'static) -> Self {
        Constraint(Arc::new(valid))
    }

    /// Whether `s` satisfies it.
    pub fn holds(&self, s: &State) -> bool {
        (self.0)(s)
    }
}

impl std::fmt::Debug for Constraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Constraint")
    }
}
