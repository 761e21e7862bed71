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
    /// Which probability-map cells are drivable, kept across the plans of this problem
    /// (share one between problems in the same world, e.g. the replans of an episode, by
    /// cloning the `Arc`).
    pub drivable_cache: std::sync::Arc<DrivableCache>,
}

/// Which cells of the probability-map grid lie on the road, computed by the first plan of a
/// problem and reused by the next ones (the roads and the grid do not change between them;
/// the entry is keyed by both, so a changed grid or road set is recomputed).
#[derive(Debug, Clone, Default)]
pub struct DrivableCache(std::sync::OnceLock<(u64, Vec<bool>)>);

impl DrivableCache {
    /// The cached cells for `key`, if any.
    pub(crate) fn get(&self, key: u64) -> Option<&[bool]> {
        self.0
            .get()
            .filter(|(k, _)| *k == key)
            .map(|(_, v)| v.as_slice())
    }

    /// Stores `cells` for `key` unless something is stored already.
    pub(crate) fn offer(&self, key: u64, cells: Vec<bool>) {
        let _ = self.0.set((key, cells));
    }

    /// The key of a grid (bounds and cell size [m]) over `roads`.
    pub(crate) fn key(min: P, max: P, cell: f64, roads: &[Vec<P>]) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for v in [min.x, min.y, max.x, max.y, cell] {
            v.to_bits().hash(&mut h);
        }
        for r in roads {
            r.len().hash(&mut h);
            for q in r {
                q.x.to_bits().hash(&mut h);
                q.y.to_bits().hash(&mut h);
            }
        }
        h.finish()
    }
}

impl Problem {
    /// The state at the destination used as the root of reversed trees.
    pub fn goal_state(&self) -> State {
        State {
            x: self.goal.pos.x,
            y: self.goal.pos.y,
            heading: self.goal_heading,
            speed: 0.0,
        }
    }

    /// Footprint clearance the safety radius implies, r_s − w/2 [m].
    pub fn margin(&self) -> f64 {
        (self.safety_radius - self.vehicle.width / 2.0).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drivable_cache_answers_only_for_its_own_grid_and_roads() {
        let roads = vec![vec![P::new(0.0, 0.0), P::new(1.0, 0.0), P::new(1.0, 1.0)]];
        let (lo, hi) = (P::new(0.0, 0.0), P::new(10.0, 10.0));
        let k = DrivableCache::key(lo, hi, 1.0, &roads);
        let c = DrivableCache::default();
        assert!(c.get(k).is_none());
        c.offer(k, vec![true, false]);
        assert_eq!(c.get(k), Some(&[true, false][..]));
        // another cell size, other bounds or other roads: a different key, no answer
        assert!(c.get(DrivableCache::key(lo, hi, 0.5, &roads)).is_none());
        assert!(
            c.get(DrivableCache::key(lo, P::new(10.0, 11.0), 1.0, &roads))
                .is_none()
        );
        let mut moved = roads.clone();
        moved[0][1].x = 1.5;
        assert!(c.get(DrivableCache::key(lo, hi, 1.0, &moved)).is_none());
        // the first entry stays
        c.offer(k, vec![false]);
        assert_eq!(c.get(k), Some(&[true, false][..]));
    }
}
