//! Driving metrics that say whether a trajectory looks like a person drove it (the lanes
//! issue, item 6), accumulated tick by tick from the rear-axle positions:
//!
//! - `wrong_lane_m`: metres driven with the rear-axle centre inside a lane (within half its
//!   width of its centre line, projecting onto it) whose direction of travel there is more
//!   than 90° from the ego's heading. `None` for a world without lanes.
//! - `lane_offset_rms_m`: RMS distance of the rear axle to the route's path
//!   ([`crate::world::World::route`]) over the ticks at which no obstacle is within 10 m of
//!   the footprint (the tick's `clearance` > 10 m), where a driver keeps to the lane centre.
//!   `None` without a route or without such ticks.
//! - `steer_reversals_per_100m`: sign changes of the actual steering angle, ignoring
//!   |δ| < 0.02 rad, per 100 m driven (0 when nothing was driven).
//! - `mean_speed_mps`: distance driven / simulated time.

use crate::geometry::P;
use crate::world::World;
use crate::world::lanes::Lane;

/// Steering angles below this magnitude have no sign for reversals [rad].
pub const STEER_DEADBAND: f64 = 0.02;
/// Clearance above which a tick counts for the lane offset [m].
pub const FREE_CLEARANCE: f64 = 10.0;

/// The lane metrics of one episode.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LaneSummary {
    /// Metres driven in a lane of the opposite direction [m].
    pub wrong_lane_m: Option<f64>,
    /// RMS distance to the route away from obstacles [m].
    pub lane_offset_rms_m: Option<f64>,
    /// Steering reversals per 100 m driven.
    pub steer_reversals_per_100m: f64,
    /// Mean speed [m/s].
    pub mean_speed_mps: f64,
}

/// Accumulates [`LaneSummary`] over the ticks.
#[derive(Debug, Clone, Default)]
pub struct LaneMetrics {
    lanes: Vec<Lane>,
    route: Option<Vec<P>>,
    wrong: f64,
    offset_sq: f64,
    offset_n: usize,
    reversals: usize,
    last_sign: f64,
    driven: f64,
}

/// Whether `q` is inside `lane` with a direction of travel there more than 90° from
/// `heading`.
fn against(lane: &Lane, q: P, heading: f64) -> bool {
    lane.centre
        .windows(2)
        .any(|w| crate::planning::lanes::against_segment(w[0], w[1], lane.width, q, heading))
}

impl LaneMetrics {
    /// The metrics of an episode in `world`, from its lanes and route.
    pub fn new(world: &World) -> Self {
        LaneMetrics {
            lanes: world.lanes(),
            route: world.route().map(|r| r.path),
            ..Self::default()
        }
    }

    /// Metrics over explicit lanes and route (for tests and outside loops).
    pub fn with(lanes: Vec<Lane>, route: Option<Vec<P>>) -> Self {
        LaneMetrics {
            lanes,
            route,
            ..Self::default()
        }
    }

    /// One step from `from` to the rear axle at `to` with `heading` [rad], actual steering
    /// `steer` [rad] and footprint clearance `clearance` [m] at `to`.
    pub fn step(&mut self, from: P, to: P, heading: f64, steer: f64, clearance: f64) {
        let ds = (to - from).norm();
        self.driven += ds;
        if self.lanes.iter().any(|l| against(l, to, heading)) {
            self.wrong += ds;
        }
        if let Some(r) = &self.route
            && r.len() >= 2
            && clearance > FREE_CLEARANCE
        {
            let d = crate::geometry::point_polyline_distance(to, r);
            self.offset_sq += d * d;
            self.offset_n += 1;
        }
        if steer.abs() >= STEER_DEADBAND {
            let s = steer.signum();
            if self.last_sign != 0.0 && s != self.last_sign {
                self.reversals += 1;
            }
            self.last_sign = s;
        }
    }

    /// The summary after `sim_time_s` [s] of simulation.
    pub fn finish(&self, sim_time_s: f64) -> LaneSummary {
        LaneSummary {
            wrong_lane_m: (!self.lanes.is_empty()).then_some(self.wrong),
            lane_offset_rms_m: (self.offset_n > 0)
                .then(|| (self.offset_sq / self.offset_n as f64).sqrt()),
            steer_reversals_per_100m: if self.driven > 0.0 {
                self.reversals as f64 * 100.0 / self.driven
            } else {
                0.0
            },
            mean_speed_mps: if sim_time_s > 0.0 {
                self.driven / sim_time_s
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lanes() -> Vec<Lane> {
        // a 100 m road: eastbound y = -1.75, westbound y = 1.75, 3.5 m wide
        vec![
            Lane {
                id: "eb".into(),
                centre: vec![P::new(0.0, -1.75), P::new(100.0, -1.75)],
                width: 3.5,
            },
            Lane {
                id: "wb".into(),
                centre: vec![P::new(100.0, 1.75), P::new(0.0, 1.75)],
                width: 3.5,
            },
        ]
    }

    /// Drives `pts` at 1 m per tick, heading east, with the given steering and clearance.
    fn drive(m: &mut LaneMetrics, pts: &[P], steer: impl Fn(usize) -> f64, clear: f64) {
        for k in 1..pts.len() {
            m.step(pts[k - 1], pts[k], 0.0, steer(k), clear);
        }
    }

    #[test]
    fn a_swerve_into_the_oncoming_lane_is_measured_in_metres() {
        let route = vec![P::new(0.0, -1.75), P::new(100.0, -1.75)];
        let mut m = LaneMetrics::with(lanes(), Some(route));
        // 40 m in lane, 20 m in the oncoming lane (y = 1.5), 40 m back in lane
        let pts: Vec<P> = (0..=100)
            .map(|x| {
                let y = if (41..=60).contains(&x) { 1.5 } else { -1.75 };
                P::new(x as f64, y)
            })
            .collect();
        drive(&mut m, &pts, |_| 0.0, 50.0);
        let s = m.finish(25.0);
        // the 20 steps ending in the oncoming lane, and the lateral jump in adds its length
        let wrong = s.wrong_lane_m.unwrap();
        let jump = (1.0f64 + 3.25 * 3.25).sqrt();
        assert!((wrong - (19.0 + jump)).abs() < 1e-9, "{wrong}");
        // offset: 20 of 100 ticks 3.25 m off, the rest on the centre line
        let rms = s.lane_offset_rms_m.unwrap();
        assert!(
            (rms - (20.0 * 3.25f64.powi(2) / 100.0).sqrt()).abs() < 1e-9,
            "{rms}"
        );
        assert!((s.mean_speed_mps - m.driven / 25.0).abs() < 1e-12);
    }

    #[test]
    fn offsets_near_obstacles_are_not_counted_and_reversals_need_a_sign_change() {
        let route = vec![P::new(0.0, -1.75), P::new(100.0, -1.75)];
        let mut m = LaneMetrics::with(lanes(), Some(route));
        let pts: Vec<P> = (0..=100).map(|x| P::new(x as f64, -1.0)).collect();
        // near an obstacle throughout: no offset sample; steering +, small, −, −, +
        let steer = |k: usize| match k % 50 {
            0..=9 => 0.1,
            10..=19 => 0.01,
            20..=39 => -0.1,
            _ => 0.1,
        };
        drive(&mut m, &pts, steer, 5.0);
        let s = m.finish(50.0);
        assert_eq!(s.lane_offset_rms_m, None);
        assert_eq!(s.wrong_lane_m, Some(0.0));
        // signs per 50-tick block: +, (ignored), −, + : 2 reversals in the first block, then
        // + → (ignored) → − → + again: 2 more, plus the + of tick 100
        assert!((s.steer_reversals_per_100m - 4.0).abs() < 1e-9, "{s:?}");
        // no lanes: no wrong-lane figure; no route: no offset
        let mut none = LaneMetrics::with(Vec::new(), None);
        drive(&mut none, &pts, |_| 0.0, 50.0);
        let s = none.finish(10.0);
        assert_eq!((s.wrong_lane_m, s.lane_offset_rms_m), (None, None));
        assert_eq!(s.steer_reversals_per_100m, 0.0);
    }
}
