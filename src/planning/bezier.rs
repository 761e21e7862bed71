//! Bezier curves and piecewise path smoothing.
//!
//! Patel & Eskandarian, *Probabilistic RRT Connect with intermediate goal selection*, §2.3
//! ("Path Smoothing", Eqs. 2–3, after Farin's *CAGD*): `P(t) = Σ B_i^n(t)·P_i`, with the tree
//! node positions as control points.
//!
//! Deviations from the paper:
//! - The paper's Bernstein polynomial `C(n,i)(1−t)^(n−1) t^i` is a typo; the basis is
//!   `B_i^n(t) = C(n,i)(1−t)^(n−i) t^i` ([`bernstein`]), and a degree-`n` curve has `n + 1`
//!   control points (the paper says `n` control points).
//! - One Bezier curve of high degree over all nodes stays inside the control polygon's convex
//!   hull only, so it can cut far across corners and into obstacles. [`smooth`] is therefore
//!   **piecewise**: one **quadratic** (degree 2) Bezier per interior corner of the raw
//!   polyline, with control points `(A, V, B)`: `V` the vertex, `A` on the incoming segment
//!   and `B` on the outgoing one, by default at the segments' midpoints (so with midpoints
//!   everywhere the result is the uniform quadratic B-spline of the polyline, clamped at its
//!   ends). Straight runs of the polyline join the pieces. Each piece is tangent to both
//!   segments at `A` and `B`, so the path is **C1** at every join; it starts exactly at
//!   `raw[0]` and ends exactly at `raw[last]`.
//! - Every point of a piece lies within `(|VA| + |VB|)/4` of the polyline (the curve point
//!   `(1−t)X + tY` with `X ∈ AV`, `Y ∈ VB` is within `min(t, 1−t)·|XY|` of it), so the
//!   deviation is at most a quarter of the longer adjacent segment, and at most
//!   `max_cut_m / 2` with [`SmoothOptions::max_cut_m`].
//! - Smoothed pieces are re-checked by the caller: each piece's samples go to `accept` (the
//!   caller checks collisions at the safety radius). A rejected piece is retried with `A` and
//!   `B` moved halfway toward `V` (a tighter curve closer to the polyline), up to
//!   [`SmoothOptions::tighten_steps`] times, and finally the raw corner is kept (C0 there).
//!   The straight runs are sub-segments of the raw polyline, assumed collision-free already
//!   (tree edges), and are not passed to `accept`.

use crate::geometry::{P, V, cross};

/// Smallest output spacing [m]; smaller requests are raised to it.
pub const MIN_SPACING: f64 = 1e-3;

/// Output-size budget of one [`smooth`] call: the spacing is widened so that the path needs
/// at most about this many points (plus a few per raw vertex).
pub const MAX_POINTS: usize = 1_000_000;

/// Consecutive raw points closer than this [m] are merged.
const DUP_EPS: f64 = 1e-9;

/// Vertices turning by less than this [rad] (|sin|) are treated as straight.
const STRAIGHT_EPS: f64 = 1e-9;

/// Bernstein basis polynomial `B_i^n(t) = C(n,i)(1−t)^(n−i) t^i` [dimensionless].
///
/// `t` is clamped to `[0, 1]`; NaN `t` or `i > n` gives 0. Degrees above 60 are evaluated in
/// log space, so the result is finite for every `n`.
pub fn bernstein(n: usize, i: usize, t: f64) -> f64 {
    if i > n || t.is_nan() {
        return 0.0;
    }
    let t = t.clamp(0.0, 1.0);
    if t == 0.0 {
        return if i == 0 { 1.0 } else { 0.0 };
    }
    if t == 1.0 {
        return if i == n { 1.0 } else { 0.0 };
    }
    let m = i.min(n - i);
    if n <= 60 {
        let mut c = 1.0;
        for k in 1..=m {
            c = c * (n - m + k) as f64 / k as f64;
        }
        c * (1.0 - t).powi((n - i) as i32) * t.powi(i as i32)
    } else {
        let ln_c: f64 = (1..=m).map(|k| ((n - m + k) as f64 / k as f64).ln()).sum();
        let v = (ln_c + (n - i) as f64 * (-t).ln_1p() + i as f64 * t.ln()).exp();
        if v.is_finite() { v } else { 0.0 }
    }
}

/// Point [m] of the Bezier curve with control points `ctrl` [m] at parameter `t`, by de
/// Casteljau's algorithm (repeated convex combinations: numerically stable, stays in the
/// control points' convex hull). `t` is clamped to `[0, 1]`; None for empty `ctrl` or NaN
/// `t`. `t = 0` and `t = 1` return the first and last control points exactly.
pub fn de_casteljau(ctrl: &[P], t: f64) -> Option<P> {
    let mut buf = Vec::with_capacity(ctrl.len());
    de_casteljau_buf(ctrl, t, &mut buf)
}

fn de_casteljau_buf(ctrl: &[P], t: f64, buf: &mut Vec<V>) -> Option<P> {
    if ctrl.is_empty() || t.is_nan() {
        return None;
    }
    let t = t.clamp(0.0, 1.0);
    if t == 0.0 {
        return Some(ctrl[0]);
    }
    if t == 1.0 {
        return Some(ctrl[ctrl.len() - 1]);
    }
    buf.clear();
    buf.extend(ctrl.iter().map(|p| p.coords));
    for len in (1..buf.len()).rev() {
        for k in 0..len {
            buf[k] = buf[k] * (1.0 - t) + buf[k + 1] * t;
        }
    }
    Some(P::from(buf[0]))
}

/// `samples` points [m] of the Bezier curve with control points `ctrl`, at evenly spaced
/// parameters `t = k/(samples−1)`; the first and last are exactly `ctrl[0]` and
/// `ctrl[last]`. `samples = 1` gives `[ctrl[0]]`; empty for empty `ctrl` or `samples = 0`.
pub fn bezier_points(ctrl: &[P], samples: usize) -> Vec<P> {
    if ctrl.is_empty() || samples == 0 {
        return Vec::new();
    }
    if samples == 1 {
        return vec![ctrl[0]];
    }
    let mut buf = Vec::with_capacity(ctrl.len());
    let last = (samples - 1) as f64;
    (0..samples)
        .filter_map(|k| de_casteljau_buf(ctrl, k as f64 / last, &mut buf))
        .collect()
}

/// Options of [`smooth_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothOptions {
    /// Approximate spacing of the output points [m] (raised to [`MIN_SPACING`]).
    pub spacing_m: f64,
    /// Largest distance of a piece's end control points from its vertex [m]; the default
    /// `f64::INFINITY` uses the segment midpoints.
    pub max_cut_m: f64,
    /// How many times a rejected piece is tightened (cut halved) before the raw corner is
    /// kept.
    pub tighten_steps: usize,
}

impl Default for SmoothOptions {
    fn default() -> Self {
        Self {
            spacing_m: 0.25,
            max_cut_m: f64::INFINITY,
            tighten_steps: 3,
        }
    }
}

/// Result of [`smooth`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Smoothed {
    /// The smoothed path [m], from exactly `raw[0]` to exactly `raw[last]`.
    pub points: Vec<P>,
    /// Number of corners replaced by an accepted quadratic piece (full or tightened).
    pub pieces: usize,
    /// Number of corners whose full-size piece was rejected by `accept`.
    pub fallbacks: usize,
    /// Number of corners kept as raw polyline vertices after every attempt was rejected.
    pub raw_corners: usize,
}

/// Smooths the raw polyline `raw` [m] (tree-node positions) with midpoint quadratic pieces,
/// output spaced ≈ `spacing_m` [m]; see the module doc and [`smooth_with`].
pub fn smooth(raw: &[P], spacing_m: f64, accept: &mut dyn FnMut(&[P]) -> bool) -> Smoothed {
    smooth_with(
        raw,
        &SmoothOptions {
            spacing_m,
            ..SmoothOptions::default()
        },
        accept,
    )
}

/// Piecewise quadratic smoothing of `raw` [m]. `accept(piece)` receives each candidate
/// piece's sampled points [m] and returns whether it is collision-free.
///
/// Empty output for empty `raw`, any non-finite point, or a non-finite or non-positive
/// spacing; `raw` with one distinct point gives that point.
pub fn smooth_with(
    raw: &[P],
    opts: &SmoothOptions,
    accept: &mut dyn FnMut(&[P]) -> bool,
) -> Smoothed {
    let mut out = Smoothed::default();
    if raw.is_empty()
        || !raw.iter().all(|p| p.x.is_finite() && p.y.is_finite())
        || !opts.spacing_m.is_finite()
        || opts.spacing_m <= 0.0
        || opts.max_cut_m.is_nan()
    {
        return out;
    }
    // Merge duplicates; the last kept point becomes raw[last] exactly.
    let mut v: Vec<P> = vec![raw[0]];
    for &p in &raw[1..] {
        if (p - v[v.len() - 1]).norm() > DUP_EPS {
            v.push(p);
        }
    }
    let last = raw[raw.len() - 1];
    if v.len() == 1 {
        out.points = if last == raw[0] {
            vec![raw[0]]
        } else {
            vec![raw[0], last]
        };
        return out;
    }
    let nv = v.len();
    v[nv - 1] = last;
    let lens: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let total: f64 = lens.iter().sum();
    let mut spacing = opts.spacing_m.max(MIN_SPACING);
    if total / spacing > MAX_POINTS as f64 / 2.0 {
        spacing = total / (MAX_POINTS as f64 / 2.0);
    }
    let max_cut = opts.max_cut_m.max(0.0);

    out.points.push(v[0]);
    // End of the previous piece (start of the next straight run).
    let mut cursor = v[0];
    for i in 1..nv - 1 {
        let (vert, u_in, u_out) = (
            v[i],
            (v[i] - v[i - 1]) / lens[i - 1],
            (v[i + 1] - v[i]) / lens[i],
        );
        let straight = cross(u_in, u_out).abs() <= STRAIGHT_EPS && u_in.dot(&u_out) > 0.0;
        if straight {
            continue;
        }
        let d_in = (lens[i - 1] / 2.0).min(max_cut);
        let d_out = (lens[i] / 2.0).min(max_cut);
        let mut chosen: Option<Vec<P>> = None;
        let mut scale = 1.0;
        for k in 0..=opts.tighten_steps {
            let a = vert - u_in * (d_in * scale);
            let b = vert + u_out * (d_out * scale);
            let ctrl = [a, vert, b];
            let n = ((d_in + d_out) * scale / spacing)
                .ceil()
                .clamp(2.0, 10_000.0) as usize
                + 1;
            let pts = bezier_points(&ctrl, n);
            if accept(&pts) {
                chosen = Some(pts);
                break;
            }
            if k == 0 {
                out.fallbacks += 1;
            }
            scale *= 0.5;
        }
        match chosen {
            Some(pts) => {
                out.pieces += 1;
                push_run(&mut out.points, cursor, pts[0], spacing);
                out.points.extend_from_slice(&pts[1..]);
                cursor = pts[pts.len() - 1];
            }
            None => {
                out.raw_corners += 1;
                push_run(&mut out.points, cursor, vert, spacing);
                cursor = vert;
            }
        }
    }
    push_run(&mut out.points, cursor, last, spacing);
    if let Some(p) = out.points.last_mut() {
        *p = last;
    }
    out
}

/// Appends the straight run `a → b` (excluding `a`, which is already in `out`) at ≈ `spacing`.
fn push_run(out: &mut Vec<P>, a: P, b: P, spacing: f64) {
    let len = (b - a).norm();
    if len <= DUP_EPS {
        return;
    }
    let k = (len / spacing).ceil().max(1.0) as usize;
    for j in 1..k {
        out.push(a + (b - a) * (j as f64 / k as f64));
    }
    out.push(b);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    fn seg_dist(q: P, a: P, b: P) -> f64 {
        let d = b - a;
        let t = ((q - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
        (q - (a + d * t)).norm()
    }

    fn poly_dist(q: P, poly: &[P]) -> f64 {
        poly.windows(2)
            .map(|w| seg_dist(q, w[0], w[1]))
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn bernstein_partition_symmetry_and_values() {
        for n in [0usize, 1, 2, 3, 5, 10, 30, 60, 61, 200, 500] {
            for k in 0..=20 {
                let t = k as f64 / 20.0;
                let s: f64 = (0..=n).map(|i| bernstein(n, i, t)).sum();
                assert!((s - 1.0).abs() < 1e-9, "n={n} t={t} sum={s}");
                for i in 0..=n {
                    let a = bernstein(n, i, t);
                    let b = bernstein(n, n - i, 1.0 - t);
                    assert!(
                        (a - b).abs() < 1e-12 + 1e-9 * a.abs(),
                        "symmetry n={n} i={i}"
                    );
                    assert!(a.is_finite() && a >= 0.0);
                }
            }
        }
        assert!((bernstein(3, 1, 0.5) - 0.375).abs() < 1e-15);
        assert!((bernstein(2, 1, 0.25) - 2.0 * 0.75 * 0.25).abs() < 1e-15);
        assert_eq!(bernstein(2, 3, 0.5), 0.0);
        assert_eq!(bernstein(2, 1, f64::NAN), 0.0);
        // Matches the n ≤ 60 direct form across the log-space switch.
        let direct: f64 = 61.0 * 0.3 * 0.7f64.powi(60);
        assert!((bernstein(61, 1, 0.3) - direct).abs() < 1e-12 * direct.max(1e-300) + 1e-300);
    }

    #[test]
    fn de_casteljau_matches_bernstein() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(9);
        for deg in 0..10 {
            let ctrl: Vec<P> = (0..=deg)
                .map(|_| P::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0)))
                .collect();
            for k in 0..=50 {
                let t = k as f64 / 50.0;
                let q = de_casteljau(&ctrl, t).unwrap();
                let s = ctrl.iter().enumerate().fold(V::zeros(), |acc, (i, p)| {
                    acc + p.coords * bernstein(deg, i, t)
                });
                assert!((q.coords - s).norm() < 1e-10, "deg {deg} t {t}");
            }
            assert_eq!(de_casteljau(&ctrl, 0.0), Some(ctrl[0]));
            assert_eq!(de_casteljau(&ctrl, 1.0), Some(ctrl[deg]));
            let pts = bezier_points(&ctrl, 17);
            assert_eq!(pts.len(), 17);
            assert_eq!((pts[0], pts[16]), (ctrl[0], ctrl[deg]));
        }
        assert_eq!(de_casteljau(&[], 0.5), None);
        assert_eq!(de_casteljau(&[P::origin()], f64::NAN), None);
        assert!(bezier_points(&[], 5).is_empty());
        assert!(bezier_points(&[P::origin()], 0).is_empty());
    }

    fn zigzag() -> Vec<P> {
        vec![
            P::new(0.0, 0.0),
            P::new(4.0, 0.0),
            P::new(6.0, 3.0),
            P::new(10.0, 3.0),
            P::new(10.0, 8.0),
            P::new(3.0, 8.5),
        ]
    }

    #[test]
    fn smooth_endpoints_bound_spacing_and_c1() {
        let raw = zigzag();
        let mut calls = 0;
        let s = smooth(&raw, 0.05, &mut |_| {
            calls += 1;
            true
        });
        assert_eq!(s.points[0], raw[0]);
        assert_eq!(*s.points.last().unwrap(), *raw.last().unwrap());
        assert_eq!((s.pieces, s.fallbacks, s.raw_corners, calls), (4, 0, 0, 4));
        let max_seg = raw
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .fold(0.0, f64::max);
        for q in &s.points {
            assert!(poly_dist(*q, &raw) <= max_seg / 4.0 + 1e-9);
        }
        // Spacing ≈ 0.05: no gap much larger, no zero-length steps.
        let mut max_turn: f64 = 0.0;
        for w in s.points.windows(2) {
            let d = (w[1] - w[0]).norm();
            assert!(d > 1e-9 && d <= 0.05 * 1.5, "step {d}");
        }
        for w in s.points.windows(3) {
            let (a, b) = (w[1] - w[0], w[2] - w[1]);
            max_turn = max_turn.max(cross(a, b).atan2(a.dot(&b)).abs());
        }
        assert!(max_turn < 0.1, "path not C1-like: turn {max_turn}");
    }

    #[test]
    fn max_cut_bounds_deviation() {
        let raw = vec![P::new(0.0, 0.0), P::new(40.0, 0.0), P::new(40.0, 40.0)];
        let opts = SmoothOptions {
            spacing_m: 0.1,
            max_cut_m: 2.0,
            tighten_steps: 3,
        };
        let s = smooth_with(&raw, &opts, &mut |_| true);
        assert_eq!(s.pieces, 1);
        let dev = s
            .points
            .iter()
            .map(|q| poly_dist(*q, &raw))
            .fold(0.0, f64::max);
        assert!(dev <= 1.0 + 1e-9 && dev > 0.1, "{dev}");
    }

    #[test]
    fn rejected_pieces_fall_back_and_are_counted() {
        let raw = zigzag();
        // Reject everything: every corner stays raw.
        let s = smooth(&raw, 0.1, &mut |_| false);
        assert_eq!((s.pieces, s.fallbacks, s.raw_corners), (0, 4, 4));
        for v in &raw {
            assert!(
                s.points.iter().any(|q| (q - v).norm() < 1e-12),
                "vertex {v} missing"
            );
        }
        for q in &s.points {
            assert!(poly_dist(*q, &raw) < 1e-9);
        }
        // Reject the full-size piece only (first call per corner): tightened pieces used.
        let mut attempt = 0;
        let s = smooth(&raw, 0.1, &mut |_| {
            attempt += 1;
            attempt % 2 == 0
        });
        assert_eq!((s.pieces, s.fallbacks, s.raw_corners), (4, 4, 0));
        // Reject pieces that come within 0.6 m of vertex (6, 3): that corner stays raw.
        let c = P::new(6.0, 3.0);
        let s = smooth(&raw, 0.1, &mut |pts| {
            pts.iter().all(|q| (q - c).norm() > 0.6)
        });
        assert_eq!((s.fallbacks, s.pieces, s.raw_corners), (1, 3, 1));
        assert!(s.points.contains(&c));
        // An obstacle at the full piece's apex: the tightened piece (halved cut) passes.
        let (u_in, u_out) = ((c - raw[1]).normalize(), (raw[3] - c).normalize());
        let ctrl = [c - u_in * ((c - raw[1]).norm() / 2.0), c, c + u_out * 2.0];
        let x = de_casteljau(&ctrl, 0.5).unwrap();
        let s = smooth(&raw, 0.1, &mut |pts| {
            pts.iter().all(|q| (q - x).norm() > 0.1)
        });
        assert_eq!((s.fallbacks, s.pieces, s.raw_corners), (1, 4, 0));
        assert!(s.points.iter().all(|q| (q - x).norm() > 0.1));
    }

    #[test]
    fn straight_path_stays_straight() {
        let raw: Vec<P> = (0..8)
            .map(|k| P::new(k as f64 * 1.5, k as f64 * 0.75))
            .collect();
        let mut calls = 0;
        let s = smooth(&raw, 0.2, &mut |_| {
            calls += 1;
            true
        });
        assert_eq!((calls, s.pieces), (0, 0));
        let (a, b) = (raw[0], raw[7]);
        for q in &s.points {
            assert!(cross(b - a, q - a).abs() < 1e-9);
        }
        for w in s.points.windows(2) {
            assert!((w[1] - w[0]).dot(&(b - a)) > 0.0);
        }
        assert_eq!((s.points[0], *s.points.last().unwrap()), (a, b));
    }

    #[test]
    fn degenerate_inputs() {
        let ok = &mut |_: &[P]| true;
        assert!(smooth(&[], 0.1, ok).points.is_empty());
        assert_eq!(
            smooth(&[P::new(1.0, 2.0)], 0.1, ok).points,
            vec![P::new(1.0, 2.0)]
        );
        let dup = [P::new(1.0, 2.0), P::new(1.0, 2.0), P::new(1.0, 2.0)];
        assert_eq!(smooth(&dup, 0.1, ok).points, vec![P::new(1.0, 2.0)]);
        let raw = [
            P::new(0.0, 0.0),
            P::new(1.0, 0.0),
            P::new(1.0, 0.0),
            P::new(1.0, 1.0),
        ];
        let s = smooth(&raw, 0.1, ok);
        assert_eq!(s.pieces, 1);
        assert!(s.points.iter().all(|q| q.x.is_finite() && q.y.is_finite()));
        assert!(smooth(&raw, f64::NAN, ok).points.is_empty());
        assert!(smooth(&raw, 0.0, ok).points.is_empty());
        assert!(
            smooth(&[P::new(f64::INFINITY, 0.0), P::origin()], 0.1, ok)
                .points
                .is_empty()
        );
        // U-turn: finite, ends exact.
        let u = [P::new(0.0, 0.0), P::new(5.0, 0.0), P::new(0.0, 0.0)];
        let s = smooth(&u, 0.1, ok);
        assert_eq!((s.points[0], *s.points.last().unwrap()), (u[0], u[2]));
        assert!(s.points.iter().all(|q| q.x.is_finite() && q.y.is_finite()));
        // Tiny spacing on a huge path is capped.
        let far = [P::new(0.0, 0.0), P::new(1e9, 0.0)];
        let s = smooth(&far, 1e-9, ok);
        assert!(s.points.len() <= MAX_POINTS);
    }
}
