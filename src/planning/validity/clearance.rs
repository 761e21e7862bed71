//! The footprint clearance along a path (the tracker's speed profile, Hybrid A*'s cost).

use std::cell::Cell;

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
            // the same test for every entry the rings reach; they stop once every entry not
            // yet seen is beyond the minimum found
            let best = Cell::new(f64::INFINITY);
            let (ox, oy) = (self.origin.x, self.origin.y);
            self.visit_rings(
                [fx - ex + ox, fy - ey + oy, fx + ex + ox, fy + ey + oy],
                &mut |k| {
                    let (e, b) = (&self.entries[k], best.get());
                    if considered(k, e) && not_beyond(gap2(e), b + slack(b)) {
                        best.set(b.min(dist(e)));
                    }
                },
                &|outside| outside > best.get() + slack(best.get()),
            );
            return best.get();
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

    /// The entries of the grid cells of the world box `aabb`, then of rings of cells
    /// around them, each cell once (an entry may come more than once), until `done` says so
    /// of how far every entry not yet visited is ([`Checker::beyond_cells`]) or the whole
    /// grid is visited ([`Checker::clearance`] on maps with many entries).
    fn visit_rings(
        &self,
        aabb: [f64; 4],
        visit: &mut dyn FnMut(usize),
        done: &dyn Fn(f64) -> bool,
    ) {
        let [x0, y0, x1, y1] = aabb;
        let (i0, j0, i1, j1) = self.cell_range(x0, y0, x1, y1);
        let (nx, ny) = (self.nx, self.ny);
        let range = |r: usize| {
            (
                i0.saturating_sub(r),
                j0.saturating_sub(r),
                (i1 + r).min(nx - 1),
                (j1 + r).min(ny - 1),
            )
        };
        let mut cell = |i: usize, j: usize| {
            for &k in &self.grid[j * nx + i] {
                visit(k as usize);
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
                            cell(i, j);
                        }
                    }
                    _ => {
                        for i in a0..=a1 {
                            cell(i, j);
                        }
                    }
                }
            }
            let whole = a0 == 0 && b0 == 0 && a1 + 1 >= nx && b1 + 1 >= ny;
            if whole || done(self.beyond_cells(aabb, (a0, b0, a1, b1))) {
                return;
            }
            r += 1;
        }
    }
}
