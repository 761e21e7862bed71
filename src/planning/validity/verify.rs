//! The verifying mode's judge ([`Checker::verifying`], always on in debug builds): every
//! verdict of the f64 pre-test is compared with parry's, and where the two disagree an
//! independent f64 distance decides which one is right. A query panics only when the
//! pre-test is the wrong one.
//!
//! parry's f32 GJK is not always the right one: on a 1500 m × 2 m block
//! (worlds/hard/z02_long_block.ron) it reported ≥ 0.05 m for a footprint whose corner lies
//! 1.9 cm inside the block (its stopping rule is relative to the size of the shapes'
//! Minkowski difference). Release builds decide by the pre-test there, which is the exact
//! verdict; this module keeps the debug builds and the verifying tests from panicking on it.
//!
//! The judge shares no code with the pre-test: overlap by segment crossings and
//! point-in-polygon orientation tests (the pre-test separates by axes), distances by its own
//! point–segment formula.

use parry2d::math::Pose;

use super::{Checker, Entry, Foot, Geom, Measured};
use crate::vehicle::State;

impl Checker {
    /// Panics unless the pre-test's verdict `bad` for entry `e` at the footprint `f` of `s`
    /// (parry's `pose` of it; having measured `m`, against the threshold `thr` [m]) is
    /// parry's verdict or, where parry says otherwise, the independent distance's.
    pub(super) fn verify_verdict(
        &self,
        pose: &Pose,
        s: &State,
        f: &Foot,
        e: &Entry,
        thr: f32,
        (bad, m): (bool, Measured),
    ) {
        if bad == self.parry_bad(pose, e, thr) {
            return;
        }
        let judged = reference_distance(&f.rect, &e.geom);
        assert!(
            judged.is_some_and(|d| (d < thr as f64) == bad),
            "pre-test disagrees with parry and with the reference distance {judged:?}: \
             {m:?} against threshold {thr} for {:?} at {s:?}",
            e.hit
        );
    }
}

/// The distance between the footprint `rect` and `g` [m] (0 when they overlap), computed
/// independently of the pre-test; `None` for a polygon of fewer than 3 vertices.
pub(super) fn reference_distance(rect: &[[f64; 2]; 4], g: &Geom) -> Option<f64> {
    match g {
        Geom::Ball(c, r) => Some((set_distance(rect, &[*c]) - r).max(0.0)),
        Geom::Seg(a, b) => Some(set_distance(rect, &[*a, *b])),
        Geom::Poly(v) if v.len() >= 3 => Some(set_distance(rect, v)),
        Geom::Poly(_) => None,
    }
}

/// Cross product of `b − a` and `c − a`.
fn orient(a: &[f64; 2], b: &[f64; 2], c: &[f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// The edges of a convex point set in order: one for a segment, none for a point.
fn sides(v: &[[f64; 2]]) -> Vec<([f64; 2], [f64; 2])> {
    match v.len() {
        0 | 1 => Vec::new(),
        2 => vec![(v[0], v[1])],
        n => (0..n).map(|i| (v[i], v[(i + 1) % n])).collect(),
    }
}

/// Whether the closed segments `p`–`q` and `a`–`b` share a point.
fn segments_cross(p: &[f64; 2], q: &[f64; 2], a: &[f64; 2], b: &[f64; 2]) -> bool {
    let (o1, o2) = (orient(p, q, a), orient(p, q, b));
    let (o3, o4) = (orient(a, b, p), orient(a, b, q));
    if o1 == 0.0 && o2 == 0.0 {
        // collinear: the boxes overlap on both axes
        return (0..2)
            .all(|k| p[k].min(q[k]) <= a[k].max(b[k]) && a[k].min(b[k]) <= p[k].max(q[k]));
    }
    o1 * o2 <= 0.0 && o3 * o4 <= 0.0
}

/// Whether `p` lies in the convex polygon `poly` (≥ 3 vertices in order, either turn).
fn inside(p: &[f64; 2], poly: &[[f64; 2]]) -> bool {
    if poly.len() < 3 {
        return false;
    }
    let o: Vec<f64> = sides(poly).iter().map(|(a, b)| orient(a, b, p)).collect();
    o.iter().all(|&x| x >= 0.0) || o.iter().all(|&x| x <= 0.0)
}

/// Distance from `p` to the segment `a`–`b`.
fn to_segment(p: &[f64; 2], a: &[f64; 2], b: &[f64; 2]) -> f64 {
    let (ux, uy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = ux * ux + uy * uy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - (a[0] + t * ux)).hypot(p[1] - (a[1] + t * uy))
}

/// Distance between two convex point sets (vertices in order; 0 when they overlap).
fn set_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let (ea, eb) = (sides(a), sides(b));
    let crossing = ea
        .iter()
        .any(|(p, q)| eb.iter().any(|(u, w)| segments_cross(p, q, u, w)));
    if crossing || a.iter().any(|p| inside(p, b)) || b.iter().any(|p| inside(p, a)) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for p in a {
        for (u, w) in &eb {
            d = d.min(to_segment(p, u, w));
        }
    }
    for p in b {
        for (u, w) in &ea {
            d = d.min(to_segment(p, u, w));
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x: f64, y: f64, h: f64) -> Vec<[f64; 2]> {
        vec![
            [x - h, y - h],
            [x + h, y - h],
            [x + h, y + h],
            [x - h, y + h],
        ]
    }

    #[test]
    fn reference_distances_of_simple_shapes() {
        let r: [[f64; 2]; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]];
        let near = |g: Geom| reference_distance(&r, &g).unwrap();
        assert_eq!(near(Geom::Poly(square(4.0, 0.5, 1.0))), 1.0);
        assert_eq!(near(Geom::Poly(square(1.0, 0.5, 0.1))), 0.0); // inside
        assert_eq!(near(Geom::Poly(square(1.0, 0.5, 10.0))), 0.0); // around
        assert_eq!(near(Geom::Poly(square(2.5, 0.5, 0.5))), 0.0); // touching
        assert_eq!(near(Geom::Seg([3.0, -1.0], [3.0, 5.0])), 1.0);
        assert_eq!(near(Geom::Seg([-1.0, 0.5], [3.0, 0.5])), 0.0); // through
        assert_eq!(near(Geom::Seg([2.0, 3.0], [4.0, 3.0])), 2.0); // collinear with nothing
        assert!((near(Geom::Ball([5.0, 5.0], 1.0)) - 4.0).abs() < 1e-12);
        assert_eq!(near(Geom::Ball([1.0, 0.5], 0.1)), 0.0);
        assert_eq!(reference_distance(&r, &Geom::Poly(vec![[0.0, 0.0]])), None);
        // a corner 1.9 cm inside a 1500 m × 2 m block (the case parry got wrong)
        let block = vec![[20.0, -3.5], [1520.0, -3.5], [1520.0, -1.5], [20.0, -1.5]];
        let foot = [
            [86.96144020446654, -1.3621694872780676],
            [88.7546131387429, -1.5187926904719753],
            [89.14617114672767, 2.964139645218917],
            [87.35299821245131, 3.1207628484128245],
        ];
        assert_eq!(reference_distance(&foot, &Geom::Poly(block)), Some(0.0));
    }
}
