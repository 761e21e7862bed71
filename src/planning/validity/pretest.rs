//! The f64 pre-test of the footprint distance: exact convex-polygon geometry that decides
//! most queries before parry2d's f32 GJK is asked, with slack for parry's tolerance.

/// Polygons with more vertices skip the pre-test (its overlap test is quadratic in them).
pub(super) const PRETEST_MAX_VERTICES: usize = 32;

/// Slack of the pre-test [m]: far more than the f32 rounding of parry's geometry.
pub(super) const PRETEST_ABS: f64 = 1e-3;
/// Relative slack of the pre-test: parry's GJK stops once its upper bound is within
/// √(10·ε_f32) ≈ 1.1e-3 of the distance, so parry may report up to that much more.
pub(super) const PRETEST_REL: f64 = 1e-2;

#[inline]
pub(super) fn sub(a: &[f64; 2], b: &[f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Squared distance from `p` to the segment `a`–`b`.
#[inline]
pub(super) fn point_segment_distance_sq(p: &[f64; 2], a: &[f64; 2], b: &[f64; 2]) -> f64 {
    let ab = sub(b, a);
    let ap = sub(p, a);
    let l2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if l2 > 0.0 {
        ((ap[0] * ab[0] + ap[1] * ab[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = [ap[0] - t * ab[0], ap[1] - t * ab[1]];
    d[0] * d[0] + d[1] * d[1]
}

/// Distance from `p` to the convex polygon `poly` (0 inside).
#[inline]
pub(super) fn point_polygon_distance(p: &[f64; 2], poly: &[[f64; 2]]) -> f64 {
    if convex_overlap(&[*p], poly) {
        return 0.0;
    }
    edges(poly)
        .map(|(a, b)| point_segment_distance_sq(p, &a, &b))
        .fold(f64::INFINITY, f64::min)
        .sqrt()
}

/// Whether two convex point sets (polygons, segments or points; vertices in order) overlap:
/// no edge normal of either separates them.
#[inline]
pub(super) fn convex_overlap(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    #[inline]
    fn separated(axes_of: &[[f64; 2]], a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
        let n = axes_of.len();
        if n < 2 {
            return false;
        }
        let edges = if n == 2 { 1 } else { n };
        (0..edges).any(|i| {
            let e = sub(&axes_of[next(i, n)], &axes_of[i]);
            let ax = [-e[1], e[0]];
            let proj = |pts: &[[f64; 2]]| {
                pts.iter()
                    .map(|p| p[0] * ax[0] + p[1] * ax[1])
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    })
            };
            let (a0, a1) = proj(a);
            let (b0, b1) = proj(b);
            a1 < b0 || b1 < a0
        })
    }
    !separated(a, a, b) && !separated(b, a, b)
}

/// `(i + 1) % n` for i < n, without the division.
#[inline]
fn next(i: usize, n: usize) -> usize {
    if i + 1 >= n { 0 } else { i + 1 }
}

/// The edges of a convex point set in order (one for a segment).
#[inline]
pub(super) fn edges(v: &[[f64; 2]]) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + '_ {
    let n = v.len();
    let m = if n == 2 { 1 } else { n };
    (0..m).map(move |i| (v[i], v[next(i, n)]))
}

/// Distance between two convex point sets in order (0 when they overlap).
#[inline]
pub(super) fn convex_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    if convex_overlap(a, b) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for (p, q) in edges(b) {
        for c in a {
            d = d.min(point_segment_distance_sq(c, &p, &q));
        }
    }
    for (p, q) in edges(a) {
        for c in b {
            d = d.min(point_segment_distance_sq(c, &p, &q));
        }
    }
    d.sqrt()
}
