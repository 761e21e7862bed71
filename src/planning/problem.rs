//! The planning problem (OMPL's ProblemDefinition): what is known when a plan is asked for.

use super::params::PlannerConfig;
use crate::geometry::{P, Shape};
use crate::vehicle::{State, VehicleParams};

/// Trees must end within this fraction of the destination tolerance, so that the car, which
/// stops a little short of the path end, still comes to rest inside the tolerance disc.
pub const GOAL_RADIUS_FRACTION: f64 = 0.7;

/// An obstacle as the planner sees it: its shape and the outline points that describe it
/// (the paper describes every obstacle by its outline points).
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Name, for reports.
    pub name: String,
    /// Current world-frame shape.
    pub shape: Shape,
    /// Outline points at the sensing spacing [m].
    pub outline: Vec<P>,
}

/// A region a tree tries to reach: a disc around `pos`, optionally with a heading window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Centre [m].
    pub pos: P,
    /// Radius [m].
    pub radius: f64,
    /// Required heading and tolerance [rad], if any.
    pub heading: Option<(f64, f64)>,
}

impl Target {
    /// A target no state satisfies, for trees that grow until something else stops them.
    pub fn nowhere() -> Self {
        Target {
            pos: P::new(f64::NAN, f64::NAN),
            radius: -1.0,
            heading: None,
        }
    }

    /// Whether a state satisfies the target.
    pub fn contains(&self, s: &State) -> bool {
        let d = (P::new(s.x, s.y) - self.pos).norm();
        d <= self.radius
            && self
                .heading
                .is_none_or(|(h, tol)| crate::vehicle::wrap_angle(s.heading - h).abs() <= tol)
    }
}

/// Margin of the sampling region around the start and the destination [m] (at least; half
/// their distance when that is more).
pub const REGION_MARGIN: f64 = 80.0;

/// Everything a planner needs.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Map bounds (min, max) [m].
    pub bounds: (P, P),
    /// Drivable area: convex counter-clockwise polygons [m].
    pub roads: Vec<Vec<P>>,
    /// Road edges: the ego footprint may not touch them [m].
    pub curbs: Vec<(P, P)>,
    /// Obstacles known to the planner (detected ones).
    pub obstacles: Vec<Obstacle>,
    /// Ego dimensions and limits.
    pub vehicle: VehicleParams,
    /// Start state (rear axle).
    pub start: State,
    /// Steering angle at the start [rad] (the first motion respects the steering rate).
    pub start_steer: f64,
    /// Destination region.
    pub goal: Target,
    /// Heading of the root of trees grown from the destination [rad].
    pub goal_heading: f64,
    /// Safety radius r_s from the ego centre line [m]; footprint clearance is r_s − w/2.
    pub safety_radius: f64,
    /// Planner parameters (budgets, steering, PPM).
    pub config: PlannerConfig,
    /// A state constraint the caller injects (OMPL's StateValidityChecker): every
    /// planner's checker consults it after the geometric checks.
    pub constraint: Option<super::validity::traits::Constraint>,
    /// The route and lanes of the world, when it has a route ([`super::lanes`]); used by
    /// the guided planners when `config.lane_prior` is set.
    pub guide: Option<std::sync::Arc<super::lanes::LaneGuide>>,
}

impl Problem {
    /// The region the sampling map and the validity broad phase cover: the box around the problem's start and
    /// destination, grown by [`REGION_MARGIN`] (or half their distance, if more) and clipped to
    /// the bounds. σ given as a map fraction is a fraction of this region's diagonal, and the
    /// grid's size is bounded by the problem, not by the map: a 60 m drive on a 2 km map gets a
    /// 220 × 160 m grid.
    pub fn region(&self) -> (P, P) {
        let (lo, hi) = self.bounds;
        let a = P::new(self.start.x, self.start.y);
        let g = self.goal.pos;
        let m = REGION_MARGIN.max(0.5 * (a - g).norm());
        if !m.is_finite() || !a.x.is_finite() || !g.x.is_finite() {
            return (lo, hi);
        }
        (
            P::new((a.x.min(g.x) - m).max(lo.x), (a.y.min(g.y) - m).max(lo.y)),
            P::new((a.x.max(g.x) + m).min(hi.x), (a.y.max(g.y) + m).min(hi.y)),
        )
    }

    /// The state at the destination used as the root of reversed trees.
    pub fn goal_state(&self) -> State {
        State {
            x: self.goal.pos.x,
            y: self.goal.pos.y,
            heading: self.goal_heading,
            speed: 0.0,
        }
    }

    /// The lane guide, when the world has a route and the config uses it.
    pub fn lane_guide(&self) -> Option<&super::lanes::LaneGuide> {
        self.guide.as_deref().filter(|_| self.config.lane_prior)
    }

    /// Footprint clearance the safety radius implies, r_s − w/2 [m].
    pub fn margin(&self) -> f64 {
        (self.safety_radius - self.vehicle.width / 2.0).max(0.0)
    }
}
