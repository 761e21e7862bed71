//! Lanes and routes: the lane graph of a world's lanes and the route over it from the
//! start's lane to the destination's lane (the lanes issue, item 2).
//!
//! A lane *continues* into another whose centre line starts within [`CONTINUE_GAP`] of its
//! end, and *connects through a junction* to one that starts within [`JUNCTION_REACH`] of its
//! end when the turn between the two is at most [`MAX_TURN`] (no U-turns) and the connector —
//! a cubic Hermite curve from the end along its direction to the start along its direction —
//! stays on the road. The route is the shortest lane sequence by length along the centre
//! lines and connectors (Dijkstra), drawn as one polyline from the start's projection onto
//! its lane to the destination's projection onto its lane.

use std::collections::BinaryHeap;

use super::World;
use crate::geometry::{MinCost, P, convex_contains};
use crate::planning::lanes::{GuideLane, LaneGuide};
use crate::vehicle::wrap_angle;

/// Largest gap between one lane's end and the next one's start that counts as the same
/// road going on [m].
pub const CONTINUE_GAP: f64 = 0.5;
/// Largest distance across a junction between a lane's end and a lane it connects to [m].
pub const JUNCTION_REACH: f64 = 30.0;
/// Largest change of direction between a lane's end and a lane it connects to [rad] (120°:
/// left and right turns, no U-turns).
pub const MAX_TURN: f64 = 2.0 * std::f64::consts::FRAC_PI_3;

/// A lane as the route sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Lane {
    /// Its name.
    pub id: String,
    /// Centre line in the direction of travel [m].
    pub centre: Vec<P>,
    /// Width [m].
    pub width: f64,
}

/// The route: the lanes from the start's to the destination's and the path along them.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Lane ids in driving order.
    pub lanes: Vec<String>,
    /// The route as a polyline [m]: from the start's projection onto its lane, along the
    /// centre lines and the junction connectors, to the destination's projection.
    pub path: Vec<P>,
}

impl Route {
    /// Length of [`Route::path`] [m].
    pub fn length(&self) -> f64 {
        self.path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }
}

/// Heading of a polyline's segment `k` [rad].
fn seg_heading(pts: &[P], k: usize) -> f64 {
    let d = pts[k + 1] - pts[k];
    d.y.atan2(d.x)
}

/// The projection of `q` onto the polyline: (segment index, point, distance [m]).
fn project(pts: &[P], q: P) -> (usize, P, f64) {
    let mut best = (0, pts[0], f64::INFINITY);
    for k in 0..pts.len() - 1 {
        let (a, b) = (pts[k], pts[k + 1]);
        let ab = b - a;
        let l2 = ab.norm_squared();
        let t = if l2 > 0.0 {
            ((q - a).dot(&ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let p = a + ab * t;
        let d = (q - p).norm();
        if d < best.2 {
            best = (k, p, d);
        }
    }
    best
}

fn polyline_length(pts: &[P]) -> f64 {
    pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// The cubic Hermite curve from `a` (heading `ha`) to `b` (heading `hb`), tangents scaled by
/// their distance, as `n` + 1 points.
fn connector(a: P, ha: f64, b: P, hb: f64, n: usize) -> Vec<P> {
    let d = (b - a).norm();
    let (ta, tb) = (
        P::new(ha.cos(), ha.sin()).coords * d,
        P::new(hb.cos(), hb.sin()).coords * d,
    );
    (0..=n)
        .map(|k| {
            let t = k as f64 / n as f64;
            let (t2, t3) = (t * t, t * t * t);
            let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
            let h10 = t3 - 2.0 * t2 + t;
            let h01 = -2.0 * t3 + 3.0 * t2;
            let h11 = t3 - t2;
            P::from(a.coords * h00 + ta * h10 + b.coords * h01 + tb * h11)
        })
        .collect()
}

impl World {
    /// The world's lanes (with at least two points each).
    pub fn lanes(&self) -> Vec<Lane> {
        self.spec
            .lanes
            .iter()
            .map(|l| {
                // repeated points (a zero-length segment has no direction) are dropped
                let mut centre: Vec<P> = Vec::with_capacity(l.centre.len());
                for &(x, y) in &l.centre {
                    let p = P::new(x, y);
                    if centre.last().is_none_or(|q: &P| (p - q).norm() > 1e-6) {
                        centre.push(p);
                    }
                }
                Lane {
                    id: l.id.clone(),
                    centre,
                    width: l.width,
                }
            })
            .filter(|l| l.centre.len() >= 2)
            .collect()
    }

    /// The lane the pose (`p`, `heading`) is in: within half the lane's width of its centre
    /// line and, when a heading is given, driving along it (less than 90° off); the nearest
    /// such lane.
    fn lane_at(lanes: &[Lane], p: P, heading: Option<f64>) -> Option<usize> {
        lanes
            .iter()
            .enumerate()
            .filter_map(|(i, l)| {
                let (k, _, d) = project(&l.centre, p);
                let along =
                    heading.is_none_or(|h| wrap_angle(h - seg_heading(&l.centre, k)).abs() < 1.5);
                (d <= l.width / 2.0 + 1e-9 && along).then_some((d, i))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, i)| i)
    }

    /// The connector from the end of lane `a` to the start of lane `b`, if `b` follows `a`
    /// (see the module docs).
    fn link(&self, a: &Lane, b: &Lane) -> Option<Vec<P>> {
        let na = a.centre.len();
        let (end, start) = (a.centre[na - 1], b.centre[0]);
        let d = (start - end).norm();
        let (ha, hb) = (seg_heading(&a.centre, na - 2), seg_heading(&b.centre, 0));
        // no U-turns, also where one lane continues into the next
        if wrap_angle(hb - ha).abs() > MAX_TURN {
            return None;
        }
        if d <= CONTINUE_GAP {
            return Some(vec![end, start]);
        }
        if d > JUNCTION_REACH {
            return None;
        }
        let n = ((d / 0.5).ceil() as usize).max(4);
        let curve = connector(end, ha, start, hb, n);
        let on_road = |q: &P| self.road_polygons.iter().any(|r| convex_contains(r, q));
        curve.iter().all(on_road).then_some(curve)
    }

    /// The route from the start's lane to the destination's lane on the lane graph, or `None`
    /// when the world has no lanes, the start or the destination is in none, or no lane
    /// sequence joins them.
    pub fn route(&self) -> Option<Route> {
        let lanes = self.lanes();
        if lanes.is_empty() {
            return None;
        }
        let s = self.spec.start;
        let d = self.spec.destination;
        let from = Self::lane_at(&lanes, P::new(s.x, s.y), Some(s.heading))?;
        let to = Self::lane_at(&lanes, P::new(d.x, d.y), d.heading)
            .or_else(|| Self::lane_at(&lanes, P::new(d.x, d.y), None))?;
        let n = lanes.len();
        let start_p = P::new(s.x, s.y);
        let dest_p = P::new(d.x, d.y);
        // edges (lane, cost); the connectors are recomputed for the route's own edges only,
        // so memory stays linear in the edges
        let mut links: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
        for (i, a) in lanes.iter().enumerate() {
            for (j, b) in lanes.iter().enumerate() {
                if i != j
                    && let Some(c) = self.link(a, b)
                {
                    links[i].push((j, polyline_length(&c) + polyline_length(&b.centre)));
                }
            }
        }
        // a destination behind the start in the start's own lane is reached round a loop
        // of lanes (or not at all), not by driving backwards
        let along = |q: P, lane: usize| {
            let c = &lanes[lane].centre;
            let (k, p, _) = project(c, q);
            polyline_length(&c[..=k]) + (p - c[k]).norm()
        };
        let cycle = from == to && along(dest_p, to) < along(start_p, from);
        let mut dist = vec![f64::INFINITY; n];
        let mut prev: Vec<Option<(usize, usize)>> = vec![None; n];
        let mut heap = BinaryHeap::new();
        if cycle {
            for (e, &(j, w)) in links[from].iter().enumerate() {
                if w < dist[j] {
                    dist[j] = w;
                    prev[j] = Some((from, e));
                    heap.push(MinCost(w, j));
                }
            }
        } else {
            dist[from] = 0.0;
            heap.push(MinCost(0.0, from));
        }
        while let Some(MinCost(c, i)) = heap.pop() {
            if c > dist[i] || i == to {
                continue;
            }
            for (e, &(j, w)) in links[i].iter().enumerate() {
                if c + w < dist[j] {
                    dist[j] = c + w;
                    prev[j] = Some((i, e));
                    heap.push(MinCost(c + w, j));
                }
            }
        }
        if !dist[to].is_finite() && (from != to || cycle) {
            return None;
        }
        // chain[i] = (lane, the edge of `links[lane]` that leaves it for chain[i + 1])
        let mut chain = vec![(to, None)];
        let mut k = to;
        for _ in 0..=n {
            if k == from && (chain.len() > 1 || !cycle) {
                break;
            }
            let Some((p, e)) = prev[k] else {
                break;
            };
            chain.push((p, Some(e)));
            k = p;
        }
        if chain.last().map(|c| c.0) != Some(from) {
            return None;
        }
        chain.reverse();
        let mut path = Vec::new();
        for (idx, &(lane, edge)) in chain.iter().enumerate() {
            let c = &lanes[lane].centre;
            let (k0, p0) = if idx == 0 {
                let (k, p, _) = project(c, start_p);
                (k + 1, Some(p))
            } else {
                (0, None)
            };
            let last = idx + 1 == chain.len();
            let (k1, p1) = if last {
                let (k, p, _) = project(c, dest_p);
                (k + 1, Some(p))
            } else {
                (c.len(), None)
            };
            if let Some(p) = p0 {
                path.push(p);
            }
            path.extend(c[k0.min(k1)..k1].iter().copied());
            if let Some(p) = p1 {
                path.push(p);
            }
            if !last
                && let Some(e) = edge
                && let Some(conn) = self.link(&lanes[lane], &lanes[links[lane][e].0])
            {
                path.extend(conn[1..conn.len().saturating_sub(1)].iter().copied());
            }
        }
        path.dedup_by(|a, b| (*a - *b).norm() < 1e-9);
        Some(Route {
            lanes: chain.iter().map(|&(l, _)| lanes[l].id.clone()).collect(),
            path,
        })
    }

    /// The route and every lane as the planners see them ([`LaneGuide`]); `None` without a
    /// route.
    pub fn lane_guide(&self) -> Option<LaneGuide> {
        let route = self.route()?;
        let lanes = self.lanes();
        let width = lanes
            .iter()
            .filter(|l| route.lanes.contains(&l.id))
            .map(|l| l.width)
            .fold(f64::INFINITY, f64::min);
        let all = lanes
            .into_iter()
            .map(|l| GuideLane {
                centre: l.centre,
                width: l.width,
            })
            .collect();
        LaneGuide::new(route.path, width, all)
    }
}
