//! Stanley lateral controller evaluated at the front axle.
//!
//! δ = ψ_e − atan(k·e / (k_soft + |v|)), clamped to ±δ_max, where
//! ψ_e = wrap(path heading − vehicle heading) and e is the cross-track error of the front
//! axle, positive when the front axle is LEFT of the path. δ > 0 turns left, so a car left of
//! the path (e > 0) steers right (δ < 0) and a car right of it steers left.

use crate::path::ReferencePath;
use crate::tracking::params::TrackerConfig;
use crate::vehicle::{State, VehicleParams};

use super::error::TrackingError;

/// The Stanley controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stanley {
    /// Cross-track gain k [1/s].
    pub k: f64,
    /// Softening speed k_soft [m/s].
    pub k_soft: f64,
    /// Wheelbase L: the front axle is this far ahead of the rear-axle pose [m].
    pub wheelbase: f64,
    /// Steering limit δ_max [rad].
    pub max_steer: f64,
}

/// One Stanley evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanleyOutput {
    /// Steering command δ, positive = left turn, clamped to ±max_steer [rad].
    pub steer: f64,
    /// Signed cross-track error e of the front axle, positive = left of the path [m].
    pub cross_track: f64,
    /// Heading error ψ_e = wrap(path heading − vehicle heading) [rad].
    pub heading_error: f64,
    /// Segment index of the front-axle projection (hint for the next call).
    pub index: usize,
    /// Arclength of the front-axle projection [m].
    pub s: f64,
}

impl Stanley {
    /// A controller from the tracker config and the vehicle.
    ///
    /// Errors if a gain, the wheelbase or the steering limit is non-finite or out of range
    /// (k ≥ 0, k_soft > 0, L > 0, δ_max > 0).
    pub fn new(cfg: &TrackerConfig, vehicle: &VehicleParams) -> Result<Self, TrackingError> {
        let ok = cfg.stanley_k.is_finite()
            && cfg.stanley_k >= 0.0
            && cfg.stanley_soft.is_finite()
            && cfg.stanley_soft > 0.0
            && vehicle.wheelbase.is_finite()
            && vehicle.wheelbase > 0.0
            && vehicle.max_steer.is_finite()
            && vehicle.max_steer > 0.0;
        if !ok {
            return Err(TrackingError::InvalidStanley {
                k: cfg.stanley_k,
                k_soft: cfg.stanley_soft,
                wheelbase: vehicle.wheelbase,
                max_steer: vehicle.max_steer,
            });
        }
        Ok(Self {
            k: cfg.stanley_k,
            k_soft: cfg.stanley_soft,
            wheelbase: vehicle.wheelbase,
            max_steer: vehicle.max_steer,
        })
    }

    /// Steering for `state` (a rear-axle pose) on `path`, searching the whole path.
    pub fn steer(&self, path: &ReferencePath, state: &State) -> StanleyOutput {
        self.steer_hinted(path, state, None)
    }

    /// Steering with a projection hint (the `index` of the previous output).
    ///
    /// A non-finite state gives zero steering (the projection of a non-finite point is the
    /// path start).
    pub fn steer_hinted(
        &self,
        path: &ReferencePath,
        state: &State,
        hint: Option<usize>,
    ) -> StanleyOutput {
        let (sn, cs) = state.heading.sin_cos();
        let front =
            crate::geometry::P::new(state.x + self.wheelbase * cs, state.y + self.wheelbase * sn);
        let proj = path.project(front, hint);
        let heading_error = proj.heading_error_for(state.heading);
        let e = proj.cross_track;
        let v = state.speed.abs();
        let raw = heading_error - (self.k * e / (self.k_soft + v)).atan();
        let steer = if raw.is_finite() {
            raw.clamp(-self.max_steer, self.max_steer)
        } else {
            0.0
        };
        StanleyOutput {
            steer,
            cross_track: e,
            heading_error,
            index: proj.index,
            s: proj.s,
        }
    }
}

/// Stanley as the tracker's lateral controller: it steers the front axle onto the
/// front-axle reference and keeps the projection hint between ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanleyLateral {
    /// The control law.
    pub stanley: Stanley,
    hint: Option<usize>,
}

impl StanleyLateral {
    /// The controller of `stanley`, with no hint yet.
    pub fn new(stanley: Stanley) -> Self {
        StanleyLateral {
            stanley,
            hint: None,
        }
    }
}

impl crate::tracking::controller::LateralController for StanleyLateral {
    fn name(&self) -> &str {
        "stanley"
    }

    fn reset(&mut self) {
        self.hint = None;
    }

    fn steer(
        &mut self,
        reference: crate::tracking::controller::Reference<'_>,
        state: &State,
    ) -> crate::tracking::controller::LateralOutput {
        let st = self.stanley.steer_hinted(reference.front, state, self.hint);
        self.hint = Some(st.index);
        crate::tracking::controller::LateralOutput {
            steer: st.steer,
            cross_track: st.cross_track,
            heading_error: st.heading_error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::P;
    use crate::vehicle::bicycle_step;

    fn straight() -> ReferencePath {
        let pts: Vec<P> = (0..=200).map(|i| P::new(i as f64 * 0.5, 0.0)).collect();
        ReferencePath::from_points(&pts).unwrap()
    }

    fn run(y0: f64) -> (f64, f64) {
        let veh = VehicleParams::default();
        let st = Stanley::new(&TrackerConfig::default(), &veh).unwrap();
        let path = straight();
        let mut s = State {
            x: 0.0,
            y: y0,
            heading: 0.0,
            speed: 3.0,
        };
        let mut hint = None;
        let mut first = None;
        for _ in 0..300 {
            let out = st.steer_hinted(&path, &s, hint);
            hint = Some(out.index);
            first.get_or_insert(out.steer);
            assert!(out.steer.abs() <= veh.max_steer + 1e-12);
            s = bicycle_step(&s, 3.0, out.steer, veh.wheelbase, 0.1);
        }
        let e = path.project(P::new(s.x, s.y), None).cross_track;
        (first.unwrap(), e)
    }

    #[test]
    fn converges_from_left_steering_right() {
        let (first, e) = run(2.0);
        assert!(
            first < 0.0,
            "left of the path must steer right, got {first}"
        );
        assert!(e.abs() < 0.1, "final e = {e}");
    }

    #[test]
    fn converges_from_right_steering_left() {
        let (first, e) = run(-2.0);
        assert!(
            first > 0.0,
            "right of the path must steer left, got {first}"
        );
        assert!(e.abs() < 0.1, "final e = {e}");
    }

    #[test]
    fn heading_error_term_sign() {
        let st = Stanley::new(&TrackerConfig::default(), &VehicleParams::default()).unwrap();
        let path = straight();
        // on the line but pointing right of the path (ψ < 0): steer left
        let s = State {
            x: 5.0,
            y: 0.0,
            heading: -0.2,
            speed: 2.0,
        };
        let out = st.steer(&path, &s);
        assert!(out.heading_error > 0.0 && out.steer > 0.0);
        // front axle is right of the line, so the cross-track term also steers left
        assert!(out.cross_track < 0.0);
    }

    #[test]
    fn non_finite_state_gives_zero_steer_and_bad_config_errors() {
        let st = Stanley::new(&TrackerConfig::default(), &VehicleParams::default()).unwrap();
        let s = State {
            x: f64::NAN,
            y: 0.0,
            heading: f64::NAN,
            speed: 1.0,
        };
        assert_eq!(st.steer(&straight(), &s).steer, 0.0);
        let cfg = TrackerConfig {
            stanley_soft: 0.0,
            ..TrackerConfig::default()
        };
        assert!(Stanley::new(&cfg, &VehicleParams::default()).is_err());
    }
}
