//! Lane guidance of the sampling planners: the route to follow and the lanes whose
//! direction of travel a path must respect (the lanes issue, item 3). An extension of the
//! paper, which plans on the drivable area without lanes.
//!
//! - **Route following.** A forward tree aiming at the destination first follows the
//!   route's centre line with its own lattice motions ([`super::tree::follow::follow`]): from the node, the
//!   lattice motion that ends nearest to the route point [`LOOKAHEAD_STEPS`] tree motions
//!   ahead, until the destination is reached or no motion toward the route is valid. Every
//!   motion costs one iteration, like an extension. A tree node that lies on the route
//!   again — within a quarter lane width of the centre line, heading within
//!   [`REJOIN_HEADING`] of the route's — is followed from once more, so a path that swerved
//!   around an obstacle returns to its lane as soon as it is clear of it.
//! - **Lane prior.** The position probability map adds a Gaussian ridge along the route
//!   (σ = a quarter of the route lane's width) carrying as much mass as the paper's goal
//!   term, so half of the biased samples fall along the route ([`LaneGuide::prior`]).
//!
//! Neither is a hard rule: where the own lane is blocked the trees grow wherever the
//! drivable area allows (the oncoming lane included), as a driver overtaking a stopped car
//! does. Plain RRT and RRT-Connect stay unguided (the paper's baselines); Hybrid A* prices
//! the oncoming lane instead (its `wrong_lane_cost`).

use crate::geometry::P;
use crate::vehicle::wrap_angle;

/// Route point the follower steers toward, in tree motions ahead of the node's projection.
pub const LOOKAHEAD_STEPS: f64 = 2.0;
/// Largest heading difference to the route at which a node counts as back on it [rad].
pub const REJOIN_HEADING: f64 = 0.35;

/// A lane with its direction of travel (the direction of its centre line).
#[derive(Debug, Clone, PartialEq)]
pub struct GuideLane {
    /// Centre line in the direction of travel [m].
    pub centre: Vec<P>,
    /// Width [m].
    pub width: f64,
}

/// The route and the lanes, as the planners see them.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneGuide {
    route: Vec<P>,
    /// Arc length at every route vertex [m].
    cum: Vec<f64>,
    /// Per route segment: its vector, squared length, length [m] and heading [rad],
    /// computed once (the same expressions the queries used to evaluate per call).
    segs: Vec<RouteSeg>,
    /// Narrowest width of the route's lanes [m].
    width: f64,
    lanes: Vec<GuideLane>,
    /// Uniform grid over the route's segments ([`SegGrid`]).
    grid: SegGrid,
    /// Every lane segment as (lane, segment), and, for many of them, a grid over their
    /// boxes grown by half the lane's width (indices into `lane_segs`).
    lane_segs: Vec<(u32, u32)>,
    lane_grid: Option<SegGrid>,
    /// Per lane segment, its box grown by half the lane's width and a rounding slack
    /// ([`box_slack`]): a point outside it is not in that lane segment.
    lane_boxes: Vec<(P, P)>,
    /// Per route segment, its bounding box (for [`LaneGuide::best_of`]'s lower bounds).
    seg_boxes: Vec<(P, P)>,
}

/// A slack that covers the rounding of a point–segment distance near coordinates of
/// magnitude `mag` [m]: far more than f64 rounding (≈ 1e-16 relative), far less than any
/// lane geometry.
fn box_slack(mag: f64) -> f64 {
    1e-6 + 1e-9 * mag
}

/// Distance from `q` to the box (lo, hi), squared [m²]; 0 inside.
fn box_dist2(q: P, (lo, hi): (P, P)) -> f64 {
    let dx = (lo.x - q.x).max(q.x - hi.x).max(0.0);
    let dy = (lo.y - q.y).max(q.y - hi.y).max(0.0);
    dx * dx + dy * dy
}

/// One route segment's constants ([`LaneGuide::on_segment`], [`LaneGuide::best_of`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct RouteSeg {
    /// `route[k + 1] − route[k]` [m].
    ab: nalgebra::Vector2<f64>,
    /// |ab|² [m²].
    l2: f64,
    /// |ab| as `l2.sqrt()` [m].
    len: f64,
    /// atan2 of ab [rad].
    heading: f64,
}

/// Lane segments above which [`LaneGuide::wrong_way`] looks them up in a grid.
const LANE_GRID_MIN: usize = 64;

/// Side of the cells of the route's segment grid, at least [m].
const GRID_CELL: f64 = 4.0;
/// Most cells of the route's segment grid (coarser cells beyond).
const GRID_MAX_CELLS: usize = 1 << 20;

/// A dense uniform grid over the route's bounding box: per cell, the segments whose bounding
/// box touches it.
#[derive(Debug, Clone, PartialEq)]
struct SegGrid {
    lo: P,
    cell: f64,
    nx: i64,
    ny: i64,
    cells: Vec<Vec<u32>>,
}

impl SegGrid {
    fn new(pts: &[P]) -> Self {
        let boxes: Vec<(P, P)> = pts
            .windows(2)
            .map(|s| {
                (
                    P::new(s[0].x.min(s[1].x), s[0].y.min(s[1].y)),
                    P::new(s[0].x.max(s[1].x), s[0].y.max(s[1].y)),
                )
            })
            .collect();
        Self::of_boxes(&boxes)
    }

    /// A grid whose cell lists hold the index of every box (lo, hi) that touches the cell.
    fn of_boxes(boxes: &[(P, P)]) -> Self {
        let (mut lo, mut hi) = boxes[0];
        for (a, b) in boxes {
            lo = P::new(lo.x.min(a.x), lo.y.min(a.y));
            hi = P::new(hi.x.max(b.x), hi.y.max(b.y));
        }
        let (w, h) = (hi.x - lo.x, hi.y - lo.y);
        let mut cell = GRID_CELL;
        while ((w / cell).floor() + 1.0) * ((h / cell).floor() + 1.0) > GRID_MAX_CELLS as f64 {
            cell *= 2.0;
        }
        let nx = (w / cell).floor() as i64 + 1;
        let ny = (h / cell).floor() as i64 + 1;
        let mut g = SegGrid {
            lo,
            cell,
            nx,
            ny,
            cells: vec![Vec::new(); (nx * ny) as usize],
        };
        for (k, (blo, bhi)) in boxes.iter().enumerate() {
            let (a, b) = (g.at(*blo), g.at(*bhi));
            for cx in a.0..=b.0 {
                for cy in a.1..=b.1 {
                    g.cells[(cy * nx + cx) as usize].push(k as u32);
                }
            }
        }
        g
    }

    /// Whether `p` lies in the grid's box.
    fn contains(&self, p: P) -> bool {
        p.x >= self.lo.x
            && p.y >= self.lo.y
            && p.x <= self.lo.x + self.cell * self.nx as f64
            && p.y <= self.lo.y + self.cell * self.ny as f64
    }

    /// The cell of `p`, clamped into the grid.
    fn at(&self, p: P) -> (i64, i64) {
        // `as` truncates, which is the floor once the value is non-negative (and avoids a
        // call to libm's `floor`)
        let c = |v: f64, n: i64| ((v / self.cell).max(0.0) as i64).min(n - 1);
        (c(p.x - self.lo.x, self.nx), c(p.y - self.lo.y, self.ny))
    }
}

/// A point's projection onto the route.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length along the route [m].
    pub s: f64,
    /// Distance to the route [m].
    pub offset: f64,
    /// Heading of the route there [rad].
    pub heading: f64,
}

impl LaneGuide {
    /// A guide along `route` (a polyline of ≥ 2 distinct points) whose lanes are at least
    /// `width` [m] wide, with every lane of the world; `None` for a degenerate route.
    pub fn new(route: Vec<P>, width: f64, lanes: Vec<GuideLane>) -> Option<Self> {
        let mut pts: Vec<P> = Vec::with_capacity(route.len());
        for p in route {
            if !(p.x.is_finite() && p.y.is_finite()) {
                return None;
            }
            if pts.last().is_none_or(|q: &P| (p - q).norm() > 1e-9) {
                pts.push(p);
            }
        }
        if pts.len() < 2 || !(width.is_finite() && width > 0.0) {
            return None;
        }
        let mut cum = vec![0.0];
        for w in pts.windows(2) {
            let l = cum.last().copied().unwrap_or(0.0) + (w[1] - w[0]).norm();
            cum.push(l);
        }
        let segs = pts
            .windows(2)
            .map(|w| {
                let ab = w[1] - w[0];
                let l2 = ab.norm_squared();
                RouteSeg {
                    ab,
                    l2,
                    len: l2.sqrt(),
                    heading: ab.y.atan2(ab.x),
                }
            })
            .collect();
        let grid = SegGrid::new(&pts);
        let mut lane_segs = Vec::new();
        let mut boxes = Vec::new();
        for (l, lane) in lanes.iter().enumerate() {
            let h = if lane.width.is_finite() {
                lane.width / 2.0
            } else {
                0.0
            };
            for (k, w) in lane.centre.windows(2).enumerate() {
                lane_segs.push((l as u32, k as u32));
                boxes.push((
                    P::new(w[0].x.min(w[1].x) - h, w[0].y.min(w[1].y) - h),
                    P::new(w[0].x.max(w[1].x) + h, w[0].y.max(w[1].y) + h),
                ));
            }
        }
        let lane_grid = (lane_segs.len() > LANE_GRID_MIN).then(|| SegGrid::of_boxes(&boxes));
        let lane_boxes = boxes
            .iter()
            .map(|&(lo, hi)| {
                let e = box_slack(lo.x.abs().max(lo.y.abs()).max(hi.x.abs()).max(hi.y.abs()));
                (P::new(lo.x - e, lo.y - e), P::new(hi.x + e, hi.y + e))
            })
            .collect();
        let seg_boxes = pts
            .windows(2)
            .map(|w| {
                (
                    P::new(w[0].x.min(w[1].x), w[0].y.min(w[1].y)),
                    P::new(w[0].x.max(w[1].x), w[0].y.max(w[1].y)),
                )
            })
            .collect();
        Some(LaneGuide {
            route: pts,
            cum,
            segs,
            width,
            lanes,
            grid,
            lane_segs,
            lane_grid,
            lane_boxes,
            seg_boxes,
        })
    }

    /// The route polyline [m].
    pub fn route(&self) -> &[P] {
        &self.route
    }

    /// Route length [m].
    pub fn length(&self) -> f64 {
        self.cum.last().copied().unwrap_or(0.0)
    }

    /// Narrowest route lane width [m].
    pub fn width(&self) -> f64 {
        self.width
    }

    fn seg_heading(&self, k: usize) -> f64 {
        self.segs[k].heading
    }

    /// The projection of `q` onto segment `k`: (s, offset).
    fn on_segment(&self, k: usize, q: P) -> (f64, f64) {
        let a = self.route[k];
        let RouteSeg { ab, l2, len, .. } = self.segs[k];
        let t = if l2 > 0.0 {
            ((q - a).dot(&ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (self.cum[k] + t * len, (q - (a + ab * t)).norm())
    }

    /// Segment `k`'s projection of `q` and its ranking key: the offset, plus 10⁶ when the
    /// segment's heading is more than 90° from `heading`.
    fn keyed(&self, k: usize, q: P, heading: f64) -> (f64, Projection) {
        let (s, offset) = self.on_segment(k, q);
        let h = self.seg_heading(k);
        let against = wrap_angle(heading - h).abs() > std::f64::consts::FRAC_PI_2;
        let key = offset + if against { 1e6 } else { 0.0 };
        let p = Projection {
            s,
            offset,
            heading: h,
        };
        (key, p)
    }

    /// The best projection of `q` (heading `heading`) onto the route segments `segs`: the
    /// nearest whose heading is within 90° of `heading`, else the nearest at all; among
    /// equal keys the first in `segs`.
    ///
    /// `bound` is a key some segment of `segs` attains (∞ for none known): a segment whose
    /// bounding box is farther from `q` than that (plus a rounding slack) cannot rank
    /// first, so it is skipped without its projection; the answer is the same.
    fn best_of(
        &self,
        q: P,
        heading: f64,
        segs: impl Iterator<Item = usize>,
        bound: f64,
    ) -> Option<Projection> {
        let mut best: Option<(f64, Projection)> = None;
        for k in segs {
            let b = best.map_or(bound, |(b, _)| b.min(bound));
            // the rounding of both distances grows with the coordinates and the distance
            let slack = box_slack(q.x.abs().max(q.y.abs()) + b);
            if b.is_finite() && box_dist2(q, self.seg_boxes[k]) > (b + slack) * (b + slack) {
                continue;
            }
            let (key, p) = self.keyed(k, q, heading);
            if best.is_none_or(|(b, _)| key < b) {
                best = Some((key, p));
            }
        }
        best.map(|(_, p)| p)
    }

    /// The projection of `q`, heading `heading`, onto the route: the nearest point whose
    /// route heading is within 90° of `heading` (the nearest point at all when none is).
    pub fn project(&self, q: P, heading: f64) -> Projection {
        // a key some segment attains, from the segments of q's grid cell (q clamped into
        // the grid), bounds the search over all of them
        let mut bound = f64::INFINITY;
        if q.x.is_finite() && q.y.is_finite() {
            let g = &self.grid;
            let (cx, cy) = g.at(q);
            let cell = &g.cells[(cy * g.nx + cx) as usize];
            // the segment with the nearest box usually gives a tight bound; should it run
            // against `heading` (a key above 10⁶), every segment of the cell is asked
            let nearest = cell.iter().min_by(|&&a, &&b| {
                box_dist2(q, self.seg_boxes[a as usize])
                    .total_cmp(&box_dist2(q, self.seg_boxes[b as usize]))
            });
            if let Some(&k) = nearest {
                bound = self.keyed(k as usize, q, heading).0;
            }
            if bound >= 1e6 {
                for &k in cell {
                    bound = bound.min(self.keyed(k as usize, q, heading).0);
                }
            }
        }
        // only segments whose boxes come within that key of q can rank first: those in the
        // grid cells the disc of that radius touches, visited in index order
        let near = if bound.is_finite() {
            self.segments_near(q, bound + box_slack(q.x.abs().max(q.y.abs()) + bound))
        } else {
            None
        };
        match near {
            Some(segs) => self.best_of(q, heading, segs.into_iter().map(|k| k as usize), bound),
            None => self.best_of(q, heading, 0..self.route.len() - 1, bound),
        }
        .unwrap_or(Projection {
            s: 0.0,
            offset: f64::INFINITY,
            heading: 0.0,
        })
    }

    /// [`LaneGuide::project`] over the route segments within about `r` [m] of `q` only
    /// (those in the grid cells the disc of radius `r` touches); `None` when there are none
    /// or the nearest is farther than `r`.
    pub fn project_near(&self, q: P, heading: f64, r: f64) -> Option<Projection> {
        if !(q.x.is_finite() && q.y.is_finite() && r.is_finite() && r >= 0.0) {
            return None;
        }
        let best = match self.segments_near(q, r) {
            Some(segs) => self.best_of(
                q,
                heading,
                segs.into_iter().map(|k| k as usize),
                f64::INFINITY,
            ),
            None => self.best_of(q, heading, 0..self.route.len() - 1, f64::INFINITY),
        };
        best.filter(|p| p.offset <= r)
    }

    /// The route segments in the grid cells the disc of radius `r` around `q` touches;
    /// `None` when that is more cells than the route has segments (then every segment is
    /// cheaper to visit), so a query costs at most O(segments).
    fn segments_near(&self, q: P, r: f64) -> Option<Vec<u32>> {
        let g = &self.grid;
        let (lo, hi) = (
            g.at(P::new(q.x - r, q.y - r)),
            g.at(P::new(q.x + r, q.y + r)),
        );
        let cells = (hi.0 - lo.0 + 1).saturating_mul(hi.1 - lo.1 + 1);
        if cells > self.route.len() as i64 {
            return None;
        }
        let mut segs: Vec<u32> = Vec::new();
        for cx in lo.0..=hi.0 {
            for cy in lo.1..=hi.1 {
                segs.extend_from_slice(&g.cells[(cy * g.nx + cx) as usize]);
            }
        }
        segs.sort_unstable();
        segs.dedup();
        Some(segs)
    }

    /// The route point at arc length `s` (clamped to the route) [m].
    pub fn point_at(&self, s: f64) -> P {
        let s = s.clamp(0.0, self.length());
        let k = self
            .cum
            .partition_point(|&c| c <= s)
            .clamp(1, self.cum.len() - 1)
            - 1;
        let l = self.cum[k + 1] - self.cum[k];
        let t = if l > 0.0 { (s - self.cum[k]) / l } else { 0.0 };
        self.route[k] + (self.route[k + 1] - self.route[k]) * t
    }

    /// Whether `q` lies in a lane whose direction of travel there is more than 90° from
    /// `heading` (the oncoming lane of a car heading that way).
    pub fn wrong_way(&self, q: P, heading: f64) -> bool {
        let against = |&(l, k): &(u32, u32)| {
            let lane = &self.lanes[l as usize];
            let (a, b) = (lane.centre[k as usize], lane.centre[k as usize + 1]);
            against_segment(a, b, lane.width, q, heading)
        };
        match &self.lane_grid {
            // a box test first: the exact test holds only inside the segment's grown box
            None => self
                .lane_segs
                .iter()
                .zip(&self.lane_boxes)
                .any(|(ls, &(lo, hi))| {
                    q.x >= lo.x && q.x <= hi.x && q.y >= lo.y && q.y <= hi.y && against(ls)
                }),
            Some(g) => {
                if !(q.x.is_finite() && q.y.is_finite() && g.contains(q)) {
                    return false;
                }
                let (cx, cy) = g.at(q);
                g.cells[(cy * g.nx + cx) as usize]
                    .iter()
                    .any(|&i| against(&self.lane_segs[i as usize]))
            }
        }
    }

    /// The lane prior's density at `c` relative to its peak, in [0, 1]: a Gaussian in the
    /// distance to the route with σ = [`LaneGuide::sigma`], 0 beyond 6σ. The maps use
    /// [`LaneGuide::prior_grid`], which computes the same over a whole grid at once.
    pub fn prior(&self, c: P) -> f64 {
        let s = self.sigma();
        // beyond 6σ the ridge is below 1.6e-8 of its peak: segments farther away are skipped
        let reach = 6.0 * s;
        let d = crate::geometry::point_polyline_distance(c, &self.route);
        if d > reach {
            return 0.0;
        }
        (-(d * d) / (2.0 * s * s)).exp()
    }

    /// [`LaneGuide::prior`] at the centres of an `nx` × `ny` grid of `cw` × `ch` [m] cells
    /// from `min` (row-major, `iy·nx + ix`), computed segment by segment over the cells
    /// within 6σ of each, so the cost grows with the route's length, not the grid's size.
    pub fn prior_grid(&self, min: P, cw: f64, ch: f64, nx: usize, ny: usize) -> Vec<f64> {
        let s = self.sigma();
        let reach = 6.0 * s;
        let mut d2 = vec![f64::INFINITY; nx * ny];
        if !(cw > 0.0 && ch > 0.0 && reach.is_finite()) || nx == 0 || ny == 0 {
            return vec![0.0; nx * ny];
        }
        let col = |x: f64| ((x - min.x) / cw - 0.5).floor();
        let row = |y: f64| ((y - min.y) / ch - 0.5).floor();
        let clamp = |v: f64, n: usize| v.clamp(0.0, (n - 1) as f64) as usize;
        for w in self.route.windows(2) {
            let (a, b) = (w[0], w[1]);
            let (x0, x1) = (a.x.min(b.x) - reach, a.x.max(b.x) + reach);
            let (y0, y1) = (a.y.min(b.y) - reach, a.y.max(b.y) + reach);
            let (c0, c1) = (col(x0), col(x1) + 1.0);
            let (r0, r1) = (row(y0), row(y1) + 1.0);
            if c1 < 0.0 || r1 < 0.0 || c0 > (nx - 1) as f64 || r0 > (ny - 1) as f64 {
                continue;
            }
            for iy in clamp(r0, ny)..=clamp(r1, ny) {
                for ix in clamp(c0, nx)..=clamp(c1, nx) {
                    let c = P::new(
                        min.x + (ix as f64 + 0.5) * cw,
                        min.y + (iy as f64 + 0.5) * ch,
                    );
                    let d = crate::geometry::point_segment_distance(c, a, b);
                    let k = iy * nx + ix;
                    d2[k] = d2[k].min(d * d);
                }
            }
        }
        d2.into_iter()
            .map(|v| {
                if v > reach * reach {
                    0.0
                } else {
                    (-v / (2.0 * s * s)).exp()
                }
            })
            .collect()
    }

    /// Spread of the lane prior across the route, a quarter of the lane width [m].
    pub fn sigma(&self) -> f64 {
        0.25 * self.width
    }

    /// Peak weight of the lane prior that gives the ridge the mass of a goal term of bias
    /// `bias` and spread `sigma_goal` [m]: λ·2πσ_g² = λ_r·L·√(2π)·σ_r.
    pub fn prior_weight(&self, bias: f64, sigma_goal: f64) -> f64 {
        let l = self.length();
        if l <= 0.0 || sigma_goal <= 0.0 {
            return 0.0;
        }
        let two_pi = std::f64::consts::TAU;
        bias * two_pi * sigma_goal * sigma_goal / (l * two_pi.sqrt() * self.sigma())
    }
}

/// Whether `q` lies within half of `width` [m] of the lane segment `a`→`b` (projecting onto
/// it) while `heading` is more than 90° from the segment's direction: driving against that
/// lane. The one definition of "wrong way" for planning and for the driving metrics.
pub fn against_segment(a: P, b: P, width: f64, q: P, heading: f64) -> bool {
    let ab = b - a;
    let l2 = ab.norm_squared();
    if l2 <= 0.0 {
        return false;
    }
    let t = (q - a).dot(&ab) / l2;
    (0.0..=1.0).contains(&t)
        && (q - (a + ab * t)).norm() <= width / 2.0
        && wrap_angle(heading - ab.y.atan2(ab.x)).abs() > std::f64::consts::FRAC_PI_2
}

/// Whether a node at `q` with `heading` is back on the route: within a quarter lane width
/// of its centre line and heading within [`REJOIN_HEADING`] of it.
pub fn on_route(guide: &LaneGuide, q: P, heading: f64) -> Option<Projection> {
    let pr = guide.project_near(q, heading, 0.25 * guide.width())?;
    (pr.offset <= 0.25 * guide.width() && wrap_angle(heading - pr.heading).abs() <= REJOIN_HEADING)
        .then_some(pr)
}

#[cfg(test)]
mod tests;
