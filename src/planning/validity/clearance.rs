//! The footprint clearance along a path (the tracker's speed profile, Hybrid A*'s cost).

use parry2d::math::{Pose, Vector};
use parry2d::query;

use super::pretest::{PRETEST_ABS, PRETEST_REL};
use super::{Checker, Entry, Hit};
use crate::vehicle::State;

/// Entries up to which [`Checker::clearance`] scans them all (beyond: rings of grid cells).
const LINEAR_CLEARANCE_MAX: usize = 256;

/// Whether a squared box gap `g2` is not beyond `reach` (NaN is not beyond).
fn not_beyond(g2: f64, reach: f64) -> bool {
    g2.partial_cmp(&(reach * reach)) != Some(std::cmp::Ordering::Greater)
}

impl Checker {
    /// Smallest distance from the footprint at `s` to any considered obstacle [m]
    /// (curbs excluded; `f64::INFINITY` when there is none).
    pub fn clearance(&self, s: &State) -> f64 {
        self.clearance_by(s, self.entries.len() > LINEAR_CLEARANCE_MAX)
    }

    /// [`Checker::clearance`] by the grid-ring search (`rings`) or the linear scan.
    pub(super) fn clearance_by(&self, s: &State, rings: bool) -> f64 {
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
        // The minimum over the entries without asking parry for those that cannot hold
        // it: first parry's distance to the entry with the nearest bounding box, then to
        // every entry whose box is within that distance (plus far more than parry's f32
        // rounding); an entry beyond it is farther than the minimum. The same minimum as
        // over every entry, in two passes over the boxes (no sorting, no allocation).
        // parry turns the footprint by the f32 heading (far from 0 it differs from the f64
        // one by up to 0.03 rad at 10⁶ rad): the box is the one parry sees
        let (sn, cs) = (s.heading as f32 as f64).sin_cos();
        let (hx, hy) = self.half_extents;
        let (ex, ey) = (hx * cs.abs() + hy * sn.abs(), hx * sn.abs() + hy * cs.abs());
        // the entries' boxes are relative to the origin, like the parry poses
        let (fx, fy) = (pose.translation.x as f64, pose.translation.y as f64);
        let gap2 = |e: &Entry| {
            let gx = (e.lo[0] - (fx + ex)).max((fx - ex) - e.hi[0]).max(0.0);
            let gy = (e.lo[1] - (fy + ey)).max((fy - ey) - e.hi[1]).max(0.0);
            gx * gx + gy * gy
        };
        let considered = |k: usize, e: &Entry| {
            self.mask.as_ref().is_none_or(|m| m[k]) && matches!(e.hit, Hit::Obstacle(_))
        };
        let slack =
            |best: f64| 10.0 * PRETEST_ABS + PRETEST_REL * best + 1e-6 * fx.abs().max(fy.abs());
        if rings {
            return self.clearance_by_rings(fx, fy, ex, ey, &gap2, &considered, &dist, &slack);
        }
        let nearest = self
            .entries
            .iter()
            .enumerate()
            .filter(|&(k, e)| considered(k, e))
            .map(|(k, e)| (gap2(e), k))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((_, first)) = nearest else {
            return f64::INFINITY;
        };
        let mut best = dist(&self.entries[first]);
        let reach = best + slack(best);
        for (k, e) in self.entries.iter().enumerate() {
            // NaN gaps (a non-finite state) are asked too, as every entry was before
            if k != first && considered(k, e) && not_beyond(gap2(e), reach) {
                best = best.min(dist(e));
            }
        }
        best
    }

    /// [`Checker::clearance`] over many entries: the grid cells of the footprint's box,
    /// then rings of cells around them, until every entry not yet seen is farther than the
    /// minimum found (an entry's grid box is its box grown by its margin + 1 mm, so an
    /// entry outside the cells visited is beyond their outer boundary; where they reach the
    /// grid's edge, entries beyond it are clamped into the edge cells and were seen).
    #[allow(clippy::too_many_arguments)]
    fn clearance_by_rings(
        &self,
        fx: f64,
        fy: f64,
        ex: f64,
        ey: f64,
        gap2: &dyn Fn(&Entry) -> f64,
        considered: &dyn Fn(usize, &Entry) -> bool,
        dist: &dyn Fn(&Entry) -> f64,
        slack: &dyn Fn(f64) -> f64,
    ) -> f64 {
        let (ox, oy) = (self.origin.x, self.origin.y);
        let (wx0, wy0, wx1, wy1) = (fx - ex + ox, fy - ey + oy, fx + ex + ox, fy + ey + oy);
        let (i0, j0, i1, j1) = self.cell_range(wx0, wy0, wx1, wy1);
        let (nx, ny, cell, lo) = (self.nx, self.ny, self.cell, self.grid_lo);
        let range = |r: usize| {
            (
                i0.saturating_sub(r),
                j0.saturating_sub(r),
                (i1 + r).min(nx - 1),
                (j1 + r).min(ny - 1),
            )
        };
        let mut best = f64::INFINITY;
        let visit = |i: usize, j: usize, best: &mut f64| {
            for &k in &self.grid[j * nx + i] {
                let e = &self.entries[k as usize];
                if !considered(k as usize, e) {
                    continue;
                }
                let reach = *best + slack(*best);
                if not_beyond(gap2(e), reach) {
                    *best = best.min(dist(e));
                }
            }
        };
        let mut r = 0;
        loop {
            let (a0, b0, a1, b1) = range(r);
            let prev = (r > 0).then(|| range(r - 1));
            for j in b0..=b1 {
                match prev {
                    // rows through the previous range: only the columns beside it are new
                    Some((p0, q0, p1, q1)) if j >= q0 && j <= q1 => {
                        for i in (a0..p0).chain(p1 + 1..=a1) {
                            visit(i, j, &mut best);
                        }
                    }
                    _ => {
                        for i in a0..=a1 {
                            visit(i, j, &mut best);
                        }
                    }
                }
            }
            let side = |edge: bool, g: f64| if edge { f64::INFINITY } else { g };
            let outside = side(a0 == 0, wx0 - (lo.x + a0 as f64 * cell))
                .min(side(b0 == 0, wy0 - (lo.y + b0 as f64 * cell)))
                .min(side(a1 + 1 >= nx, lo.x + (a1 + 1) as f64 * cell - wx1))
                .min(side(b1 + 1 >= ny, lo.y + (b1 + 1) as f64 * cell - wy1));
            let whole = a0 == 0 && b0 == 0 && a1 + 1 >= nx && b1 + 1 >= ny;
            if whole || outside > best + slack(best) {
                return best;
            }
            r += 1;
        }
    }
}
