//! Reference paths: a polyline with arclength, heading and signed curvature per point,
//! interpolation by arclength and projection of a point onto the path.
//!
//! Shared by the planner (its smoothed output) and by tracking (Stanley and the MPC).
//! Conventions: headings are measured counter-clockwise from +x [rad]; curvature is signed,
//! positive for a left (counter-clockwise) turn [1/m]; the cross-track error of a
//! [`Projection`] is positive when the point is **left** of the path direction [m].

use crate::geometry::{P, V};
use crate::vehicle::wrap_angle;

/// Consecutive points closer than this are treated as repeated and dropped [m].
pub const MIN_POINT_SPACING: f64 = 1e-6;

/// Curvatures are clamped to ±this value so that cusps stay finite [1/m].
pub const MAX_CURVATURE: f64 = 1e3;

/// Arclength searched behind the hint point in a hinted projection [m].
const HINT_WINDOW_BACK: f64 = 3.0;
/// Arclength searched ahead of the hint point in a hinted projection [m].
const HINT_WINDOW_AHEAD: f64 = 12.0;
/// A hinted projection farther than this from the path falls back to the full search [m].
const HINT_MAX_DISTANCE: f64 = 4.0;

/// A path sampled at points, each with arclength s [m], heading [rad] and signed
/// curvature κ [1/m].
///
/// Invariants: at least two points, strictly increasing arclength, all values finite.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferencePath {
    pts: Vec<P>,
    s: Vec<f64>,
    heading: Vec<f64>,
    kappa: Vec<f64>,
    /// Footprint clearance to the obstacles known when the path was planned, per point [m]
    /// (`None`: not known).
    clearance: Option<Vec<f64>>,
}

/// The projection of a point onto a [`ReferencePath`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Index of the first point of the segment the point projects onto; use it as the
    /// hint of the next projection.
    pub index: usize,
    /// Arclength of the projected point, clamped to [0, length] [m].
    pub s: f64,
    /// The projected (closest) point on the path [m].
    pub point: P,
    /// Path heading at the projected point (interpolated between vertex headings) [rad].
    pub heading: f64,
    /// Signed lateral offset of the point from the path [m]: positive when the point is
    /// LEFT of the path direction. For a projection inside a segment it is the signed
    /// distance; before the start or past the end it is the offset from the extended
    /// first/last segment.
    pub cross_track: f64,
    /// Signed curvature of the path at the projected point [1/m].
    pub curvature: f64,
}

impl Projection {
    /// Heading error ψ_e = wrap(path heading − `psi`) for a vehicle heading `psi` [rad];
    /// positive when the path points to the left of the vehicle.
    pub fn heading_error_for(&self, psi: f64) -> f64 {
        wrap_angle(self.heading - psi)
    }
}

/// Menger (three-point circle) curvature of a → b → c, signed positive for a left turn
/// [1/m]; 0 for degenerate triples.
fn menger(a: &P, b: &P, c: &P) -> f64 {
    let ab = b - a;
    let bc = c - b;
    let ac = c - a;
    let den = ab.norm() * bc.norm() * ac.norm();
    let cross = ab.x * bc.y - ab.y * bc.x;
    if den <= f64::MIN_POSITIVE {
        return 0.0;
    }
    let k = 2.0 * cross / den;
    if k.is_finite() {
        k.clamp(-MAX_CURVATURE, MAX_CURVATURE)
    } else {
        0.0
    }
}

/// Interpolates an angle from `a` towards `b` by the fraction `t`, the short way [rad].
fn lerp_angle(a: f64, b: f64, t: f64) -> f64 {
    wrap_angle(a + t * wrap_angle(b - a))
}

impl ReferencePath {
    /// Builds a path through `pts`, dropping repeated points (closer than
    /// [`MIN_POINT_SPACING`] to the previous kept point) and non-finite points.
    ///
    /// Heading at a vertex is the bisector of the adjacent segment headings (the segment
    /// heading at the ends). Curvature is the three-point-circle curvature at interior
    /// vertices (copied to the ends), smoothed once with the kernel [¼, ½, ¼].
    /// Returns `None` if fewer than two distinct points remain.
    pub fn from_points(pts: &[P]) -> Option<ReferencePath> {
        let mut kept: Vec<P> = Vec::with_capacity(pts.len());
        for p in pts {
            if !(p.x.is_finite() && p.y.is_finite()) {
                continue;
            }
            match kept.last() {
                Some(q) if (p - q).norm() < MIN_POINT_SPACING => {}
                _ => kept.push(*p),
            }
        }
        let n = kept.len();
        if n < 2 {
            return None;
        }
        let mut s = Vec::with_capacity(n);
        s.push(0.0);
        for i in 1..n {
            s.push(s[i - 1] + (kept[i] - kept[i - 1]).norm());
        }
        let seg: Vec<f64> = (0..n - 1)
            .map(|i| {
                let d = kept[i + 1] - kept[i];
                d.y.atan2(d.x)
            })
            .collect();
        let mut heading = Vec::with_capacity(n);
        heading.push(seg[0]);
        for i in 1..n - 1 {
            heading.push(lerp_angle(seg[i - 1], seg[i], 0.5));
        }
        heading.push(seg[n - 2]);

        let mut raw = vec![0.0; n];
        for i in 1..n - 1 {
            raw[i] = menger(&kept[i - 1], &kept[i], &kept[i + 1]);
        }
        if n >= 3 {
            raw[0] = raw[1];
            raw[n - 1] = raw[n - 2];
        }
        let kappa: Vec<f64> = (0..n)
            .map(|i| {
                let a = raw[i.saturating_sub(1)];
                let c = raw[(i + 1).min(n - 1)];
                0.25 * a + 0.5 * raw[i] + 0.25 * c
            })
            .collect();
        Some(ReferencePath {
            pts: kept,
            s,
            heading,
            kappa,
            clearance: None,
        })
    }

    /// Total arclength [m].
    pub fn length(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// The points of the path [m].
    pub fn points(&self) -> &[P] {
        &self.pts
    }

    /// Arclength of every point [m].
    pub fn arclengths(&self) -> &[f64] {
        &self.s
    }

    /// Heading at every point [rad].
    pub fn headings(&self) -> &[f64] {
        &self.heading
    }

    /// Signed curvature at every point [1/m].
    pub fn curvatures(&self) -> &[f64] {
        &self.kappa
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.pts.len()
    }

    /// Always false: a path has at least two points (present for API symmetry).
    pub fn is_empty(&self) -> bool {
        self.pts.is_empty()
    }

    /// Index of the segment [i, i+1] containing arclength `s` (clamped to the path).
    fn segment_at(&self, s: f64) -> usize {
        let n = self.s.len();
        // first index with self.s[idx] > s, minus one
        let idx = self.s.partition_point(|&v| v <= s);
        idx.saturating_sub(1).min(n - 2)
    }

    /// The segment and the fraction along it of arclength `s` [m], clamped to [0, length]
    /// (NaN reads as 0): what every interpolated per-point value is read at.
    fn locate(&self, s: f64) -> (usize, f64) {
        let s = if s.is_nan() {
            0.0
        } else {
            s.clamp(0.0, self.length())
        };
        let i = self.segment_at(s);
        let ds = self.s[i + 1] - self.s[i];
        (i, ((s - self.s[i]) / ds).clamp(0.0, 1.0))
    }

    /// Position, heading [rad] and signed curvature [1/m] at arclength `s` [m], linearly
    /// interpolated; `s` is clamped to [0, length] (NaN reads as 0).
    pub fn sample(&self, s: f64) -> (P, f64, f64) {
        let (i, t) = self.locate(s);
        let p = self.pts[i] + (self.pts[i + 1] - self.pts[i]) * t;
        let h = lerp_angle(self.heading[i], self.heading[i + 1], t);
        let k = self.kappa[i] + t * (self.kappa[i + 1] - self.kappa[i]);
        (p, h, k)
    }

    /// The path with a footprint clearance per point [m] (one value per point of
    /// [`Self::points`]; non-finite values read as unlimited). A list of another length is
    /// ignored.
    pub fn with_clearance(mut self, clearance: Vec<f64>) -> Self {
        if clearance.len() == self.pts.len() {
            self.clearance = Some(clearance);
        }
        self
    }

    /// Footprint clearance at arclength `s` [m], linearly interpolated; `f64::INFINITY`
    /// when the path carries none ([`Self::with_clearance`]).
    pub fn clearance_at(&self, s: f64) -> f64 {
        let Some(c) = self.clearance.as_ref() else {
            return f64::INFINITY;
        };
        let (i, t) = self.locate(s);
        let (a, b) = (c[i], c[i + 1]);
        if !(a.is_finite() && b.is_finite()) {
            return a.min(b);
        }
        a + t * (b - a)
    }

    /// Unsigned curvature |κ| at arclength `s` [1/m], clamped like [`Self::sample`].
    pub fn abs_curvature(&self, s: f64) -> f64 {
        self.sample(s).2.abs()
    }

    /// The same path sampled every `spacing` [m] (the last step may be shorter; both ends
    /// are kept). Headings and curvatures are interpolated from this path rather than
    /// recomputed, so resampling a coarse polyline does not create curvature spikes, and
    /// the arclengths are this path's (so `s` means the same on both; the new chords can be
    /// marginally shorter where they cut a vertex).
    /// A non-finite or non-positive spacing returns a clone.
    pub fn resample(&self, spacing: f64) -> ReferencePath {
        let len = self.length();
        if !(spacing.is_finite() && spacing > MIN_POINT_SPACING) {
            return self.clone();
        }
        let steps = (len / spacing).ceil().max(1.0);
        if steps > 1e7 {
            return self.clone();
        }
        let steps = steps as usize;
        let mut out = ReferencePath {
            pts: Vec::with_capacity(steps + 1),
            s: Vec::with_capacity(steps + 1),
            heading: Vec::with_capacity(steps + 1),
            kappa: Vec::with_capacity(steps + 1),
            clearance: self
                .clearance
                .as_ref()
                .map(|_| Vec::with_capacity(steps + 1)),
        };
        for k in 0..=steps {
            let sk = if k == steps {
                len
            } else {
                (k as f64 * spacing).min(len)
            };
            let (p, h, c) = self.sample(sk);
            if let Some(q) = out.pts.last()
                && (p - q).norm() < MIN_POINT_SPACING
            {
                continue;
            }
            if out.s.last().is_some_and(|&sl| sk <= sl) {
                continue;
            }
            out.pts.push(p);
            out.s.push(sk);
            out.heading.push(h);
            out.kappa.push(c);
            if let Some(cl) = out.clearance.as_mut() {
                cl.push(self.clearance_at(sk));
            }
        }
        if out.pts.len() < 2 {
            return self.clone();
        }
        out
    }

    /// Closest point of segment `i` to `p`: (squared distance, parameter t ∈ [0, 1]).
    fn segment_closest(&self, i: usize, p: &P) -> (f64, f64) {
        let a = self.pts[i];
        let d: V = self.pts[i + 1] - a;
        let l2 = d.norm_squared();
        let t = if l2 > 0.0 {
            ((p - a).dot(&d) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let q = a + d * t;
        ((p - q).norm_squared(), t)
    }

    /// Best segment over the index range [lo, hi] (inclusive): (index, squared distance, t).
    fn search(&self, lo: usize, hi: usize, p: &P) -> (usize, f64, f64) {
        let mut best = (lo, f64::INFINITY, 0.0);
        for i in lo..=hi {
            let (d2, t) = self.segment_closest(i, p);
            if d2 < best.1 {
                best = (i, d2, t);
            }
        }
        best
    }

    /// Projects `p` onto the path (onto segments, not only vertices).
    ///
    /// With a `hint` (the `index` of a previous projection) only the segments from
    /// 3 m behind to 12 m ahead of the hint are searched; the search falls back to the whole
    /// path when the best hit lies on the window's edge or farther than 4 m from the path.
    /// Without a hint the whole path is searched. A non-finite `p` projects onto the start.
    pub fn project(&self, p: P, hint: Option<usize>) -> Projection {
        let last_seg = self.pts.len() - 2;
        let p = if p.x.is_finite() && p.y.is_finite() {
            p
        } else {
            self.pts[0]
        };
        let full = |me: &Self| me.search(0, last_seg, &p);
        let (i, _d2, t) = match hint {
            Some(h) => {
                let h = h.min(last_seg);
                let sh = self.s[h];
                let lo = self.segment_at(sh - HINT_WINDOW_BACK);
                let hi = self.segment_at(sh + HINT_WINDOW_AHEAD).max(h);
                let best = self.search(lo, hi, &p);
                let on_edge = (best.0 == lo && lo > 0 && best.2 <= 0.0)
                    || (best.0 == hi && hi < last_seg && best.2 >= 1.0);
                if on_edge || best.1 > HINT_MAX_DISTANCE * HINT_MAX_DISTANCE {
                    let global = full(self);
                    if global.1 < best.1 { global } else { best }
                } else {
                    best
                }
            }
            None => full(self),
        };
        let a = self.pts[i];
        let d: V = self.pts[i + 1] - a;
        let seg_len = d.norm();
        let tangent = d / seg_len;
        let point = a + d * t;
        let rel = p - point;
        let cross_track = tangent.x * rel.y - tangent.y * rel.x;
        let s = self.s[i] + t * (self.s[i + 1] - self.s[i]);
        let heading = lerp_angle(self.heading[i], self.heading[i + 1], t);
        let curvature = self.kappa[i] + t * (self.kappa[i + 1] - self.kappa[i]);
        Projection {
            index: i,
            s,
            point,
            heading,
            cross_track,
            curvature,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn line(n: usize, dx: f64) -> ReferencePath {
        let pts: Vec<P> = (0..n).map(|i| P::new(i as f64 * dx, 0.0)).collect();
        ReferencePath::from_points(&pts).unwrap()
    }

    #[test]
    fn straight_line_length_heading_curvature() {
        let p = line(11, 1.0);
        assert!((p.length() - 10.0).abs() < 1e-12);
        assert!(p.headings().iter().all(|h| h.abs() < 1e-12));
        assert!(p.curvatures().iter().all(|k| k.abs() < 1e-12));
        // diagonal two-point line
        let d = ReferencePath::from_points(&[P::new(0.0, 0.0), P::new(3.0, 4.0)]).unwrap();
        assert!((d.length() - 5.0).abs() < 1e-12);
    }

    #[test]
    fn repeated_points_dropped_and_degenerate_rejected() {
        let pts = [
            P::new(0.0, 0.0),
            P::new(0.0, 0.0),
            P::new(1.0, 0.0),
            P::new(1.0, 0.0),
            P::new(2.0, 0.0),
        ];
        let p = ReferencePath::from_points(&pts).unwrap();
        assert_eq!(p.len(), 3);
        assert!(ReferencePath::from_points(&[P::new(1.0, 1.0), P::new(1.0, 1.0)]).is_none());
        assert!(ReferencePath::from_points(&[P::new(1.0, 1.0)]).is_none());
        assert!(ReferencePath::from_points(&[]).is_none());
        assert!(ReferencePath::from_points(&[P::new(f64::NAN, 0.0), P::new(1.0, 0.0)]).is_none());
    }

    #[test]
    fn circle_curvature_is_inverse_radius() {
        // Counter-clockwise circle of radius R sampled every 5°: interior curvature ≈ +1/R
        // to within 1 % (Menger curvature is exact for points on a circle; the ends are
        // copies of their neighbours). Clockwise gives −1/R.
        for r in [2.0, 5.0, 20.0] {
            let ccw: Vec<P> = (0..=60)
                .map(|i| {
                    let a = (i as f64 * 5.0).to_radians();
                    P::new(r * a.cos(), r * a.sin())
                })
                .collect();
            let p = ReferencePath::from_points(&ccw).unwrap();
            for k in p.curvatures() {
                assert!((k - 1.0 / r).abs() < 0.01 / r, "R={r}: κ={k}");
            }
            let (_, _, k) = p.sample(p.length() * 0.37);
            assert!((k - 1.0 / r).abs() < 0.01 / r);
            let cw: Vec<P> = ccw.iter().map(|q| P::new(q.x, -q.y)).collect();
            let p = ReferencePath::from_points(&cw).unwrap();
            for k in p.curvatures() {
                assert!((k + 1.0 / r).abs() < 0.01 / r, "R={r}: κ={k}");
            }
        }
    }

    #[test]
    fn projection_sign_left_positive_right_negative() {
        let p = line(11, 1.0);
        let left = p.project(P::new(4.3, 1.5), None);
        assert!((left.cross_track - 1.5).abs() < 1e-12);
        let right = p.project(P::new(4.3, -0.7), None);
        assert!((right.cross_track + 0.7).abs() < 1e-12);
        // reversed path (heading −x): the point above is now on its RIGHT
        let rev: Vec<P> = (0..11).rev().map(|i| P::new(i as f64, 0.0)).collect();
        let rp = ReferencePath::from_points(&rev).unwrap();
        let q = rp.project(P::new(4.3, 1.5), None);
        assert!((q.cross_track + 1.5).abs() < 1e-12);
        assert!((q.heading.abs() - PI).abs() < 1e-12);
        assert!((q.heading_error_for(PI) - 0.0).abs() < 1e-12);
    }

    #[test]
    fn projection_onto_segment_interior() {
        // two coarse segments: the closest point is inside a segment, not a vertex
        let p =
            ReferencePath::from_points(&[P::new(0.0, 0.0), P::new(10.0, 0.0), P::new(10.0, 10.0)])
                .unwrap();
        let q = p.project(P::new(3.25, -2.0), None);
        assert_eq!(q.index, 0);
        assert!((q.s - 3.25).abs() < 1e-12);
        assert!((q.point - P::new(3.25, 0.0)).norm() < 1e-12);
        assert!((q.cross_track + 2.0).abs() < 1e-12);
        let q = p.project(P::new(11.0, 6.5), Some(0));
        assert_eq!(q.index, 1);
        assert!((q.s - 16.5).abs() < 1e-12);
        // left of the +y segment is −x: x = 11 is on the right
        assert!((q.cross_track + 1.0).abs() < 1e-12);
    }

    #[test]
    fn hinted_projection_matches_full_and_recovers_from_bad_hint() {
        let pts: Vec<P> = (0..=400)
            .map(|i| {
                let x = i as f64 * 0.1;
                P::new(x, (x * 0.3).sin() * 3.0)
            })
            .collect();
        let p = ReferencePath::from_points(&pts).unwrap();
        let mut hint = None;
        for k in 0..200 {
            let x = k as f64 * 0.2;
            let q = P::new(x, (x * 0.3).sin() * 3.0 + 0.4);
            let a = p.project(q, hint);
            let b = p.project(q, None);
            assert!((a.s - b.s).abs() < 1e-9, "{} vs {}", a.s, b.s);
            hint = Some(a.index);
        }
        // a hint far from the truth still finds the right place
        let a = p.project(P::new(35.0, (35.0f64 * 0.3).sin() * 3.0), Some(3));
        assert!((a.point.x - 35.0).abs() < 0.2);
    }

    #[test]
    fn sample_and_resample() {
        let r = 5.0;
        let ccw: Vec<P> = (0..=18)
            .map(|i| {
                let a = (i as f64 * 5.0).to_radians();
                P::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let p = ReferencePath::from_points(&ccw).unwrap();
        let q = p.resample(0.1);
        assert!((q.length() - p.length()).abs() < 1e-6);
        assert!(q.len() > 70);
        // interpolated curvature stays ≈ 1/R (no chord spikes)
        for k in q.curvatures() {
            assert!((k - 0.2).abs() < 0.002, "{k}");
        }
        let (pt, h, _) = p.sample(0.0);
        assert!((pt - P::new(5.0, 0.0)).norm() < 1e-12);
        assert!((h - std::f64::consts::FRAC_PI_2).abs() < 0.05, "{h}");
        let (pt, _, _) = p.sample(1e9);
        assert!((pt - *p.points().last().unwrap()).norm() < 1e-12);
        let (pt, _, _) = p.sample(f64::NAN);
        assert!((pt - p.points()[0]).norm() < 1e-12);
        assert_eq!(p.resample(f64::NAN), p);
    }
}
