//! Plain 2-D geometry in f64 shared by worlds, planning, tracking and rendering.
//!
//! Nothing here names rapier2d or parry2d; the simulator and the planners convert these
//! shapes at their boundaries.

use nalgebra::{Point2, Vector2};

mod bvh;
mod weld;

/// A point [m].
pub type P = Point2<f64>;
/// A vector [m].
pub type V = Vector2<f64>;

/// A shape in world coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A disc.
    Circle {
        /// Centre [m].
        center: P,
        /// Radius [m].
        radius: f64,
    },
    /// A convex polygon, counter-clockwise.
    Polygon(Vec<P>),
}

/// The finest spacing of outline points [m] (`sensing.outline_spacing`'s lower bound).
pub const MIN_OUTLINE_SPACING: f64 = 1e-3;

impl Shape {
    /// Axis-aligned bounding box (min, max) [m].
    pub fn aabb(&self) -> (P, P) {
        match self {
            Shape::Circle { center, radius } => (
                P::new(center.x - radius, center.y - radius),
                P::new(center.x + radius, center.y + radius),
            ),
            Shape::Polygon(pts) => aabb_of(pts),
        }
    }

    /// Whether the point is inside or on the shape.
    pub fn contains(&self, p: &P) -> bool {
        match self {
            Shape::Circle { center, radius } => (p - center).norm() <= *radius,
            Shape::Polygon(pts) => convex_contains(pts, p),
        }
    }

    /// Points along the outline spaced at most `spacing` [m] apart (polygon vertices are
    /// always included), counter-clockwise; a spacing below [`MIN_OUTLINE_SPACING`] (which
    /// a world cannot ask for) counts as that.
    pub fn outline_points(&self, spacing: f64) -> Vec<P> {
        let spacing = if spacing.is_finite() && spacing > MIN_OUTLINE_SPACING {
            spacing
        } else {
            MIN_OUTLINE_SPACING
        };
        match self {
            Shape::Circle { center, radius } => {
                let n = ((std::f64::consts::TAU * radius / spacing).ceil() as usize).clamp(6, 4096);
                (0..n)
                    .map(|k| {
                        let a = std::f64::consts::TAU * k as f64 / n as f64;
                        P::new(center.x + radius * a.cos(), center.y + radius * a.sin())
                    })
                    .collect()
            }
            Shape::Polygon(pts) => {
                let mut out = Vec::new();
                for k in 0..pts.len() {
                    let a = pts[k];
                    let b = pts[(k + 1) % pts.len()];
                    let len = (b - a).norm();
                    let n = ((len / spacing).ceil() as usize).clamp(1, 4096);
                    for j in 0..n {
                        out.push(a + (b - a) * (j as f64 / n as f64));
                    }
                }
                out
            }
        }
    }

    /// Signed distance from `p` to the shape's boundary, negative inside [m].
    pub fn signed_distance(&self, p: &P) -> f64 {
        match self {
            Shape::Circle { center, radius } => (p - center).norm() - radius,
            Shape::Polygon(pts) => {
                let n = pts.len();
                let d = (0..n)
                    .map(|i| point_segment_distance(*p, pts[i], pts[(i + 1) % n]))
                    .fold(f64::INFINITY, f64::min);
                if convex_contains(pts, p) { -d } else { d }
            }
        }
    }

    /// Centre of the shape (centroid of the vertices for polygons) [m].
    pub fn center(&self) -> P {
        match self {
            Shape::Circle { center, .. } => *center,
            Shape::Polygon(pts) => {
                let s = pts.iter().fold(V::zeros(), |acc, p| acc + p.coords);
                P::from(s / pts.len().max(1) as f64)
            }
        }
    }
}

/// Bounding box of a point set.
pub fn aabb_of(pts: &[P]) -> (P, P) {
    let mut lo = P::new(f64::INFINITY, f64::INFINITY);
    let mut hi = P::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in pts {
        lo.x = lo.x.min(p.x);
        lo.y = lo.y.min(p.y);
        hi.x = hi.x.max(p.x);
        hi.y = hi.y.max(p.y);
    }
    (lo, hi)
}

/// Twice the signed area of a polygon (positive when counter-clockwise) [m²].
pub fn signed_area2(pts: &[P]) -> f64 {
    let n = pts.len();
    (0..n)
        .map(|i| {
            let a = pts[i];
            let b = pts[(i + 1) % n];
            a.x * b.y - b.x * a.y
        })
        .sum()
}

/// 2-D cross product.
pub fn cross(a: V, b: V) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Whether a polygon is strictly convex after removing repeated and collinear vertices,
/// with non-zero area and no self-intersection.
pub fn is_convex(pts: &[P]) -> bool {
    let p = simplify(pts);
    if p.len() < 3 {
        return false;
    }
    let n = p.len();
    let mut sign = 0.0;
    let mut turn = 0.0;
    for i in 0..n {
        let a = p[i];
        let b = p[(i + 1) % n];
        let c = p[(i + 2) % n];
        let z = cross(b - a, c - b);
        if sign == 0.0 {
            sign = z.signum();
        } else if z.signum() != sign {
            return false;
        }
        let e1 = b - a;
        let e2 = c - b;
        turn += cross(e1, e2).atan2(e1.dot(&e2));
    }
    // total turning of a simple convex polygon is ±2π
    (turn.abs() - std::f64::consts::TAU).abs() < 1e-6
}

/// Removes repeated and collinear vertices.
pub fn simplify(pts: &[P]) -> Vec<P> {
    let mut p: Vec<P> = Vec::with_capacity(pts.len());
    for q in pts {
        if p.last().is_none_or(|l: &P| (l - q).norm() > 1e-9) {
            p.push(*q);
        }
    }
    while p.len() > 1 && (p[0] - p[p.len() - 1]).norm() <= 1e-9 {
        p.pop();
    }
    let mut changed = true;
    while changed && p.len() >= 3 {
        changed = false;
        let n = p.len();
        for i in 0..n {
            let a = p[(i + n - 1) % n];
            let b = p[i];
            let c = p[(i + 1) % n];
            let scale = (b - a).norm().max((c - b).norm()).max(1e-12);
            if cross(b - a, c - b).abs() <= 1e-12 * scale * scale {
                p.remove(i);
                changed = true;
                break;
            }
        }
    }
    p
}

/// A convex polygon in counter-clockwise order (simplified).
pub fn ccw(pts: &[P]) -> Vec<P> {
    let mut p = simplify(pts);
    if signed_area2(&p) < 0.0 {
        p.reverse();
    }
    p
}

/// Whether `p` lies inside or on the convex counter-clockwise polygon.
pub fn convex_contains(poly: &[P], p: &P) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    (0..n).all(|i| {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        cross(b - a, p - a) >= -1e-9
    })
}

/// Rigid transform of local points by a pose.
pub fn transform(local: &[(f64, f64)], x: f64, y: f64, heading: f64) -> Vec<P> {
    let (s, c) = heading.sin_cos();
    local
        .iter()
        .map(|&(a, b)| P::new(x + a * c - b * s, y + a * s + b * c))
        .collect()
}

/// Parameter t ∈ [0,1] along `a→b` where it crosses segment `c→d`, if it does.
pub fn segment_intersection(a: P, b: P, c: P, d: P) -> Option<f64> {
    let r = b - a;
    let s = d - c;
    let den = cross(r, s);
    if den.abs() < 1e-12 {
        return None;
    }
    let t = cross(c - a, s) / den;
    let u = cross(c - a, r) / den;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then_some(t)
}

/// The curb computation would take more than its work budget.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OverBudget {
    /// The budget [vertex tests].
    pub budget: usize,
}

/// Boundary segments of a union of convex counter-clockwise polygons: every piece of a
/// polygon edge whose outside neighbourhood is covered by no other polygon. These become
/// the curbs of the simulation.
pub fn union_boundary(polys: &[Vec<P>]) -> Vec<(P, P)> {
    match union_boundary_bounded(polys, usize::MAX) {
        Ok(v) => v,
        Err(_) => unreachable!("an unlimited budget is never exceeded"),
    }
}

/// [`union_boundary`] within `budget` vertex tests (one test: an edge of one polygon
/// against one vertex or edge of a nearby polygon), or [`OverBudget`]. Each edge meets only
/// the polygons whose bounding boxes come within 1 µm of it.
pub fn union_boundary_bounded(polys: &[Vec<P>], budget: usize) -> Result<Vec<(P, P)>, OverBudget> {
    let boxes: Vec<(P, P)> = polys.iter().map(|q| aabb_of(q)).collect();
    let piece_index = bvh::Bvh::new(&boxes);
    // every edge, as (polygon, first vertex), and their boxes
    let mut edges: Vec<(u32, u32)> = Vec::new();
    let mut edge_boxes: Vec<(P, P)> = Vec::new();
    for (qi, q) in polys.iter().enumerate() {
        for j in 0..q.len() {
            let (c, d) = (q[j], q[(j + 1) % q.len()]);
            edges.push((qi as u32, j as u32));
            edge_boxes.push((
                P::new(c.x.min(d.x), c.y.min(d.y)),
                P::new(c.x.max(d.x), c.y.max(d.y)),
            ));
        }
    }
    let edge_index = bvh::Bvh::new(&edge_boxes);
    let mut work = 0usize;
    let mut charge = |n: usize| -> Result<(), OverBudget> {
        work = work.saturating_add(n);
        if work > budget {
            Err(OverBudget { budget })
        } else {
            Ok(())
        }
    };
    let mut out = Vec::new();
    let mut near: Vec<u32> = Vec::new();
    let mut near_edges: Vec<u32> = Vec::new();
    for (pi, poly) in polys.iter().enumerate() {
        let n = poly.len();
        for k in 0..n {
            let a = poly[k];
            let b = poly[(k + 1) % n];
            let len = (b - a).norm();
            if len < 1e-9 {
                continue;
            }
            let dir = (b - a) / len;
            let outward = V::new(dir.y, -dir.x); // right of a ccw edge is outside
            let eps = 1e-6_f64.max(1e-9 * len);
            let pad = eps + 1e-6;
            let (lo, hi) = (
                P::new(a.x.min(b.x) - pad, a.y.min(b.y) - pad),
                P::new(a.x.max(b.x) + pad, a.y.max(b.y) + pad),
            );
            // the other polygons' edges near this one: where it crosses or runs along them
            near_edges.clear();
            edge_index.query(lo, hi, &mut near_edges);
            near_edges.retain(|&e| edges[e as usize].0 as usize != pi);
            near_edges.sort_unstable();
            charge(near_edges.len() + 1)?;
            let mut ts = vec![0.0, 1.0];
            for &e in &near_edges {
                let (qi, j) = edges[e as usize];
                let q = &polys[qi as usize];
                let c = q[j as usize];
                let d = q[(j as usize + 1) % q.len()];
                if let Some(t) = segment_intersection(a, b, c, d) {
                    ts.push(t);
                }
                // collinear overlaps: project the other edge's ends
                for e in [c, d] {
                    let t = (e - a).dot(&(b - a)) / (len * len);
                    let foot = a + (b - a) * t;
                    if (0.0..=1.0).contains(&t) && (foot - e).norm() < 1e-9 {
                        ts.push(t);
                    }
                }
            }
            ts.sort_by(f64::total_cmp);
            ts.dedup_by(|x, y| (*x - *y).abs() < 1e-12);
            // the other polygons that may cover a part of it
            near.clear();
            piece_index.query(lo, hi, &mut near);
            near.retain(|&q| q as usize != pi);
            near.sort_unstable();
            let mut run: Option<P> = None;
            for w in ts.windows(2) {
                let (t0, t1) = (w[0], w[1]);
                if t1 - t0 < 1e-12 {
                    continue;
                }
                let mid = a + (b - a) * ((t0 + t1) / 2.0) + outward * eps;
                let mut covered = false;
                for &qi in &near {
                    let (qlo, qhi) = boxes[qi as usize];
                    let m = 1e-6 + 1e-12 * (mid.x.abs() + mid.y.abs());
                    if mid.x < qlo.x - m
                        || mid.x > qhi.x + m
                        || mid.y < qlo.y - m
                        || mid.y > qhi.y + m
                    {
                        continue;
                    }
                    let q = &polys[qi as usize];
                    charge(q.len())?;
                    if convex_contains(q, &mid) {
                        covered = true;
                        break;
                    }
                }
                let p0 = a + (b - a) * t0;
                let p1 = a + (b - a) * t1;
                match (covered, run) {
                    (false, None) => run = Some(p0),
                    (true, Some(s)) => {
                        out.push((s, p0));
                        run = None;
                    }
                    _ => {}
                }
                if !covered && (t1 - 1.0).abs() < 1e-12 {
                    out.push((run.take().unwrap_or(p0), p1));
                }
            }
        }
    }
    Ok(out)
}

/// [`union_boundary_bounded`], then *welded*: every part of a boundary segment with another
/// polygon within `weld` [m] straight outside it is dropped (near-coincident edges, a piece
/// stopping just short of another at a T-junction, thin gaps), and so are the stubs shorter
/// than `weld` this leaves with a free end. `weld` = 0 is the exact boundary. The welding
/// has its own `budget` of tests (one polygon against one point or polygon).
pub fn union_boundary_welded(
    polys: &[Vec<P>],
    weld: f64,
    budget: usize,
) -> Result<Vec<(P, P)>, OverBudget> {
    let segs = union_boundary_bounded(polys, budget)?;
    if weld <= 0.0 || !weld.is_finite() {
        return Ok(segs);
    }
    let mut work = 0usize;
    let mut charge = |n: usize| -> Result<(), weld::Spent> {
        work = work.saturating_add(n);
        if work > budget {
            Err(weld::Spent)
        } else {
            Ok(())
        }
    };
    weld::weld_boundary(polys, segs, weld, &mut charge).map_err(|_| OverBudget { budget })
}

/// Distance from point `p` to segment `a→b` [m].
pub fn point_segment_distance(p: P, a: P, b: P) -> f64 {
    let ab = b - a;
    let l2 = ab.norm_squared();
    let t = if l2 < 1e-18 {
        0.0
    } else {
        ((p - a).dot(&ab) / l2).clamp(0.0, 1.0)
    };
    (p - (a + ab * t)).norm()
}

/// Distance from `q` to the polyline `pts` [m] (∞ for fewer than two points).
pub fn point_polyline_distance(q: P, pts: &[P]) -> f64 {
    pts.windows(2)
        .map(|w| point_segment_distance(q, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

/// A Dijkstra frontier entry for [`std::collections::BinaryHeap`]: the smallest cost pops
/// first, ties by the smaller index (so the order is deterministic).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinCost(pub f64, pub usize);
impl Eq for MinCost {}
impl Ord for MinCost {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}
impl PartialOrd for MinCost {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

/// The part of the convex polygon `poly` inside the box `lo`..`hi` (Sutherland–Hodgman
/// against the four sides); empty when they do not overlap.
pub fn clip_convex_to_box(poly: &[P], lo: P, hi: P) -> Vec<P> {
    let mut out: Vec<P> = poly.to_vec();
    // each side as (axis, bound, keep the side with coordinate >= bound?)
    for (axis, bound, above) in [
        (0usize, lo.x, true),
        (0, hi.x, false),
        (1, lo.y, true),
        (1, hi.y, false),
    ] {
        if out.is_empty() {
            break;
        }
        let inside = |q: &P| {
            let c = if axis == 0 { q.x } else { q.y };
            if above { c >= bound } else { c <= bound }
        };
        let input = std::mem::take(&mut out);
        for k in 0..input.len() {
            let (a, b) = (input[k], input[(k + 1) % input.len()]);
            let (ia, ib) = (inside(&a), inside(&b));
            if ia {
                out.push(a);
            }
            if ia != ib {
                let (ca, cb) = if axis == 0 { (a.x, b.x) } else { (a.y, b.y) };
                let t = (bound - ca) / (cb - ca);
                out.push(a + (b - a) * t);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests;
