//! The footprint clearance along a path (the tracker's speed profile, Hybrid A*'s cost).

use parry2d::math::{Pose, Vector};
use parry2d::query;

use super::pretest::{PRETEST_ABS, PRETEST_REL};
use super::{Checker, Entry, Hit};
use crate::vehicle::State;

impl Checker {
    /// Smallest distance from the footprint at `s` to any considered obstacle [m]
    /// (curbs excluded; `f64::INFINITY` when there is none).
    pub fn clearance(&self, s: &State) -> f64 {
        let (cx, cy) = self.vehicle.footprint_centre(s.x, s.y, s.heading);
        let pose = Pose::new(
            Vector::new((cx - self.origin.x) as f32, (cy - self.origin.y) as f32),
            s.heading as f32,
        );
        let dist = |e: &Entry| {
            query::distance(&pose, self.footprint.as_ref(), &e.pose, e.shape.as_ref())
                .map(|d| d.distance as f64)
                .unwrap_or(0.0)
        };
        // The minimum over the entries, asked nearest box first: an entry whose bounding
        // box is farther from the footprint's box than the smallest distance found so far
        // (plus far more than parry's f32 rounding) cannot be the minimum, so parry is not
        // asked for it. The minimum is the same as over every entry.
        let (sn, cs) = s.heading.sin_cos();
        let (hx, hy) = self.half_extents;
        let (ex, ey) = (hx * cs.abs() + hy * sn.abs(), hx * sn.abs() + hy * cs.abs());
        // the entries' boxes are relative to the origin, like the parry poses
        let (fx, fy) = (pose.translation.x as f64, pose.translation.y as f64);
        let gap = |e: &Entry| {
            let gx = (e.lo[0] - (fx + ex)).max((fx - ex) - e.hi[0]).max(0.0);
            let gy = (e.lo[1] - (fy + ey)).max((fy - ey) - e.hi[1]).max(0.0);
            gx.hypot(gy)
        };
        let mut near: Vec<(f64, usize)> = self
            .entries
            .iter()
            .enumerate()
            .filter(|(k, e)| {
                self.mask.as_ref().is_none_or(|m| m[*k]) && matches!(e.hit, Hit::Obstacle(_))
            })
            .map(|(k, e)| (gap(e), k))
            .collect();
        near.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut best = f64::INFINITY;
        for &(lower, k) in &near {
            let slack = 10.0 * PRETEST_ABS + PRETEST_REL * best + 1e-6 * fx.abs().max(fy.abs());
            if lower > best + slack {
                break;
            }
            best = best.min(dist(&self.entries[k]));
        }
        best
    }
}
