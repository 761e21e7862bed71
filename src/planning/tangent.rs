//! Tangents to a safety circle and the intermediate goals built from them.
//!
//! Patel & Eskandarian, *Probabilistic RRT Connect with intermediate goal selection*, §2.3
//! ("Get Intermediate Goals", Eq. 1): around each obstacle point of interest `O` a safety
//! circle of radius `r` (one vehicle width) is drawn; the tangent from a point `P` touches it
//! at
//!
//! ```text
//! h = √(L² − r²),  L = |O − P|
//! β = atan2(O_y − P_y, O_x − P_x)
//! α = atan2(r, h)
//! T = P + h·(cos(β ∓ α), sin(β ∓ α))
//! ```
//!
//! and the intersection of a start-side tangent with a destination-side tangent is an
//! intermediate goal; "the other set of tangents" gives the second goal.
//!
//! **Pairing rule** (the paper leaves it implicit). A tangent line from `P` through `T(β+α)`
//! has the circle on its right when travelled away from `P`; through `T(β−α)` on its left.
//! A detour `start → G → dest` that wraps the circle consistently needs the circle on the
//! same hand along both legs, so the pairs are
//!
//! - [`Side::Left`]: start's `β+α` with the destination's `β−α` (the circle stays on the
//!   vehicle's right: the detour passes left of the obstacle, clockwise about `O`);
//! - [`Side::Right`]: start's `β−α` with the destination's `β+α`.
//!
//! When the circle crosses the segment start→dest (the case the planner meets: the obstacle
//! hinders the path), the Left goal lies left of the directed line start→dest, i.e.
//! `cross(dest − start, G − start) > 0`, and the Right goal right of it (checked in tests).
//!
//! **Degenerate cases** (not covered by the paper), each documented by [`GoalMethod`]:
//! - `start` or `dest` inside or on the circle (`L ≤ r`, no tangent exists), or
//!   `start == dest` (no direction to detour from): both goals are placed at
//!   `O ± FALLBACK_CLEARANCE·r·n`, with `n` the unit left normal of start→dest (or of
//!   start→O when start == dest, or of +x when all three coincide).
//! - Near-parallel tangent lines (|sin of their angle| < `PARALLEL_EPS`), an intersection
//!   behind `start` or behind `dest` along its tangent, an intersection farther than
//!   `GOAL_CAP × (L_start + L_dest)` from `O`, or one inside the circle: that side's goal
//!   falls back to `O ± FALLBACK_CLEARANCE·r·n` on its own side.
//!
//! All outputs are finite; non-finite input or `r ≤ 0` gives no goals.

use crate::geometry::{P, V, cross};

/// Fallback goals are placed this many radii from the obstacle point [× r].
pub const FALLBACK_CLEARANCE: f64 = 1.2;

/// Tangent lines with |sin(angle between them)| below this are treated as parallel.
pub const PARALLEL_EPS: f64 = 1e-9;

/// A tangent intersection farther than `GOAL_CAP × (L_start + L_dest)` from the obstacle
/// point is rejected as a near-parallel artefact.
pub const GOAL_CAP: f64 = 10.0;

/// Which way an intermediate goal takes the detour around the safety circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Clockwise about the obstacle point: passes it on the left of start→dest.
    Left,
    /// Counter-clockwise about the obstacle point: passes it on the right of start→dest.
    Right,
}

/// How an intermediate goal was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GoalMethod {
    /// Intersection of the two tangent lines (the paper's construction).
    Tangents,
    /// `start` or `dest` is inside or on the circle: perpendicular fallback.
    InsideCircle,
    /// `start == dest`, or the tangent lines are near-parallel / meet behind an endpoint /
    /// meet too far away: perpendicular fallback.
    Degenerate,
}

/// One intermediate goal with its provenance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntermediateGoal {
    /// Goal position [m].
    pub point: P,
    /// Detour side.
    pub side: Side,
    /// Construction used.
    pub method: GoalMethod,
}

/// Tangent points [m] on the circle of centre `o` [m] and radius `r` [m] seen from `p` [m]
/// (paper Eq. 1). Element 0 is `T(β−α)`, right of the ray p→o; element 1 is `T(β+α)`, left
/// of it. None when `p` is inside or on the circle (`L ≤ r`), `r < 0`, or input is not
/// finite. `r = 0` gives `[o, o]`.
pub fn tangent_points(p: P, o: P, r: f64) -> Option<[P; 2]> {
    if !(finite_p(p) && finite_p(o) && r.is_finite()) || r < 0.0 {
        return None;
    }
    let d = o - p;
    let l = d.norm();
    if !l.is_finite() || l <= r {
        return None;
    }
    let h = ((l - r) * (l + r)).sqrt();
    let beta = d.y.atan2(d.x);
    let alpha = r.atan2(h);
    let t = |a: f64| P::new(p.x + h * a.cos(), p.y + h * a.sin());
    let out = [t(beta - alpha), t(beta + alpha)];
    out.iter().all(|q| finite_p(*q)).then_some(out)
}

/// Intersection [m] of the lines `p1 + t·d1` and `p2 + s·d2`; None when either direction is
/// zero, the lines are parallel (|sin angle| < [`PARALLEL_EPS`]) or input is not finite.
pub fn line_intersection(p1: P, d1: V, p2: P, d2: V) -> Option<P> {
    let (t, _) = line_params(p1, d1, p2, d2)?;
    let q = p1 + d1 * t;
    finite_p(q).then_some(q)
}

/// Parameters `(t, s)` of the intersection `p1 + t·d1 = p2 + s·d2`.
fn line_params(p1: P, d1: V, p2: P, d2: V) -> Option<(f64, f64)> {
    if !(finite_p(p1) && finite_p(p2) && finite_v(d1) && finite_v(d2)) {
        return None;
    }
    let den = cross(d1, d2);
    let scale = d1.norm() * d2.norm();
    if !scale.is_finite() || scale <= 0.0 || den.is_nan() || den.abs() <= PARALLEL_EPS * scale {
        return None;
    }
    let w = p2 - p1;
    let t = cross(w, d2) / den;
    let s = cross(w, d1) / den;
    (t.is_finite() && s.is_finite()).then_some((t, s))
}

/// The two intermediate goals [m] for the obstacle point `o` [m] with safety radius `r` [m]
/// between `start` and `dest` [m]: `[Left, Right]` (see the module doc for the pairing rule
/// and fallbacks). Empty for non-finite input or `r ≤ 0`.
pub fn intermediate_goals(start: P, dest: P, o: P, r: f64) -> Vec<P> {
    intermediate_goals_detailed(start, dest, o, r)
        .into_iter()
        .map(|g| g.point)
        .collect()
}

/// Like [`intermediate_goals`] but reports each goal's side and construction.
pub fn intermediate_goals_detailed(start: P, dest: P, o: P, r: f64) -> Vec<IntermediateGoal> {
    if !(finite_p(start) && finite_p(dest) && finite_p(o) && r.is_finite()) || r <= 0.0 {
        return Vec::new();
    }
    let ls = (o - start).norm();
    let ld = (o - dest).norm();
    if !(ls.is_finite() && ld.is_finite()) {
        return Vec::new();
    }
    let u = dest - start;
    let scale = ls + ld + r;
    let tiny = 1e-12 * scale;
    let dir = if u.norm() > tiny {
        u.normalize()
    } else if ls > tiny {
        (o - start) / ls
    } else {
        V::new(1.0, 0.0)
    };
    let n_left = V::new(-dir.y, dir.x);
    let fallback = |side: Side, method: GoalMethod| {
        let sign = if side == Side::Left { 1.0 } else { -1.0 };
        let point = o + n_left * (sign * FALLBACK_CLEARANCE * r);
        IntermediateGoal {
            point,
            side,
            method,
        }
    };
    let both = |method| vec![fallback(Side::Left, method), fallback(Side::Right, method)];
    let (Some(ts), Some(td)) = (tangent_points(start, o, r), tangent_points(dest, o, r)) else {
        return both(GoalMethod::InsideCircle);
    };
    if u.norm() <= tiny {
        return both(GoalMethod::Degenerate);
    }
    let pair = |side: Side, t_s: P, t_d: P| {
        let (ds, dd) = (t_s - start, t_d - dest);
        let ok = line_params(start, ds, dest, dd).and_then(|(t, s)| {
            let g = start + ds * t;
            let dist = (g - o).norm();
            (t > 0.0 && s > 0.0 && finite_p(g) && dist >= r && dist <= GOAL_CAP * (ls + ld))
                .then_some(g)
        });
        match ok {
            Some(point) => IntermediateGoal {
                point,
                side,
                method: GoalMethod::Tangents,
            },
            None => fallback(side, GoalMethod::Degenerate),
        }
    };
    vec![
        pair(Side::Left, ts[1], td[0]),
        pair(Side::Right, ts[0], td[1]),
    ]
}

fn finite_p(p: P) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

fn finite_v(v: V) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    /// Distance from `q` to the line through `a` and `b`.
    fn line_dist(q: P, a: P, b: P) -> f64 {
        let d = b - a;
        cross(d, q - a).abs() / d.norm()
    }

    #[test]
    fn tangent_points_on_circle_and_perpendicular() {
        let cases = [
            (P::new(0.0, 0.0), P::new(5.0, 0.0), 1.0),
            (P::new(-3.0, 2.0), P::new(4.0, -1.0), 2.5),
            (P::new(10.0, 10.0), P::new(10.1, 10.0), 0.05),
        ];
        for (p, o, r) in cases {
            let ts = tangent_points(p, o, r).unwrap();
            for t in ts {
                assert!(((t - o).norm() - r).abs() < 1e-9, "|OT| != r");
                assert!((t - p).dot(&(t - o)).abs() < 1e-9, "PT not ⟂ OT");
            }
            assert!(cross(o - p, ts[0] - p) < 0.0, "T0 must be right of p→o");
            assert!(cross(o - p, ts[1] - p) > 0.0, "T1 must be left of p→o");
        }
        assert!(tangent_points(P::new(0.0, 0.0), P::new(0.5, 0.0), 1.0).is_none());
        assert!(tangent_points(P::new(1.0, 0.0), P::new(0.0, 0.0), 1.0).is_none());
        assert!(tangent_points(P::new(f64::NAN, 0.0), P::new(3.0, 0.0), 1.0).is_none());
        assert!(tangent_points(P::new(0.0, 0.0), P::new(3.0, 0.0), -1.0).is_none());
        let o = P::new(3.0, 0.0);
        assert_eq!(tangent_points(P::new(0.0, 0.0), o, 0.0), Some([o, o]));
    }

    #[test]
    fn goals_on_both_tangents_outside_and_on_each_side() {
        let cases = [
            (P::new(0.0, 0.0), P::new(20.0, 0.0), P::new(8.0, 0.5), 2.0),
            (P::new(0.0, 0.0), P::new(20.0, 5.0), P::new(10.0, 2.0), 1.8),
            (P::new(-5.0, 3.0), P::new(7.0, -9.0), P::new(1.5, -2.5), 1.0),
            (P::new(0.0, 0.0), P::new(10.0, 0.0), P::new(9.0, -0.3), 0.9),
        ];
        for (s, d, o, r) in cases {
            let g = intermediate_goals_detailed(s, d, o, r);
            assert_eq!(g.len(), 2);
            let ts = tangent_points(s, o, r).unwrap();
            let td = tangent_points(d, o, r).unwrap();
            let lines = [(ts[1], td[0]), (ts[0], td[1])];
            for (k, goal) in g.iter().enumerate() {
                assert_eq!(goal.method, GoalMethod::Tangents);
                let q = goal.point;
                assert!((q - o).norm() > r, "goal inside the circle");
                let (a, b) = lines[k];
                assert!(line_dist(q, s, a) < 1e-9, "not on start tangent");
                assert!(line_dist(q, d, b) < 1e-9, "not on dest tangent");
            }
            assert_eq!(g[0].side, Side::Left);
            assert!(cross(d - s, g[0].point - s) > 0.0, "Left goal not left");
            assert!(cross(d - s, g[1].point - s) < 0.0, "Right goal not right");
        }
    }

    #[test]
    fn collinear_is_symmetric() {
        let (s, d, o, r) = (P::new(0.0, 0.0), P::new(10.0, 0.0), P::new(4.0, 0.0), 1.5);
        let g = intermediate_goals(s, d, o, r);
        assert_eq!(g.len(), 2);
        assert!((g[0].x - g[1].x).abs() < 1e-12);
        assert!((g[0].y + g[1].y).abs() < 1e-12 && g[0].y > r);
        // Analytic: tangent from start at angle asin(r/4) meets dest tangent at asin(r/6).
        let (a1, a2) = ((r / 4.0f64).asin(), (r / 6.0f64).asin());
        let x = 10.0 * a2.tan() / (a1.tan() + a2.tan());
        assert!((g[0].x - x).abs() < 1e-9 && (g[0].y - x * a1.tan()).abs() < 1e-9);
    }

    #[test]
    fn degenerate_cases_are_finite() {
        let r = 1.0;
        let o = P::new(5.0, 0.0);
        // Start inside the circle.
        let g = intermediate_goals_detailed(P::new(5.3, 0.2), P::new(10.0, 0.0), o, r);
        assert_eq!(g.len(), 2);
        assert!(g.iter().all(|g| g.method == GoalMethod::InsideCircle));
        assert!(
            g.iter()
                .all(|g| ((g.point - o).norm() - 1.2 * r).abs() < 1e-9)
        );
        let u = P::new(10.0, 0.0) - P::new(5.3, 0.2);
        assert!(cross(u, g[0].point - o) > 0.0 && cross(u, g[1].point - o) < 0.0);
        // Destination on the circle.
        let g = intermediate_goals_detailed(P::new(0.0, 0.0), P::new(6.0, 0.0), o, r);
        assert!(g.iter().all(|g| g.method == GoalMethod::InsideCircle));
        // start == dest.
        let g = intermediate_goals_detailed(P::new(0.0, 0.0), P::new(0.0, 0.0), o, r);
        assert_eq!(g.len(), 2);
        assert!(g.iter().all(|g| g.method == GoalMethod::Degenerate));
        assert!(g.iter().all(|g| (g.point - o).norm() > r));
        // Everything coincides.
        let g = intermediate_goals(o, o, o, r);
        assert_eq!(g.len(), 2);
        assert!(g.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
        // Centre far off to the side and beyond the destination: tangents meet behind.
        let g =
            intermediate_goals_detailed(P::new(0.0, 0.0), P::new(10.0, 0.0), P::new(20.0, 0.5), r);
        assert_eq!(g.len(), 2);
        assert!(
            g.iter()
                .all(|g| g.point.x.is_finite() && (g.point - P::new(20.0, 0.5)).norm() >= r)
        );
        // Both endpoints just outside the circle on opposite sides: near-parallel tangents.
        let g = intermediate_goals_detailed(P::new(4.0 - 1e-9, 0.0), P::new(6.0 + 1e-9, 0.0), o, r);
        assert!(
            g.iter().all(|g| g.method == GoalMethod::Degenerate),
            "{g:?}"
        );
        assert!(g[0].point.y > r && g[1].point.y < -r);
        // Exactly parallel outer tangents: start, dest on a common tangent line.
        let g = intermediate_goals_detailed(P::new(0.0, 1.0), P::new(10.0, 1.0), o, r);
        assert!(
            g.iter()
                .all(|g| g.point.x.is_finite() && (g.point - o).norm() >= r)
        );
        // Invalid input.
        assert!(intermediate_goals(P::new(f64::NAN, 0.0), P::new(1.0, 0.0), o, r).is_empty());
        assert!(intermediate_goals(P::new(0.0, 0.0), P::new(1.0, 0.0), o, 0.0).is_empty());
        assert!(
            intermediate_goals(P::new(0.0, 0.0), P::new(1.0, 0.0), o, f64::INFINITY).is_empty()
        );
    }

    #[test]
    fn line_intersection_cases() {
        let q = line_intersection(
            P::new(0.0, 0.0),
            V::new(1.0, 1.0),
            P::new(2.0, 0.0),
            V::new(0.0, 1.0),
        );
        assert_eq!(q, Some(P::new(2.0, 2.0)));
        assert!(
            line_intersection(
                P::new(0.0, 0.0),
                V::new(1.0, 0.0),
                P::new(0.0, 1.0),
                V::new(2.0, 0.0)
            )
            .is_none()
        );
        assert!(
            line_intersection(
                P::new(0.0, 0.0),
                V::zeros(),
                P::new(0.0, 1.0),
                V::new(2.0, 0.0)
            )
            .is_none()
        );
        assert!(
            line_intersection(
                P::new(0.0, 0.0),
                V::new(f64::NAN, 0.0),
                P::new(0.0, 1.0),
                V::new(0.0, 1.0)
            )
            .is_none()
        );
    }

    #[test]
    fn random_inputs_are_finite() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(42);
        let mut tangents = 0;
        for k in 0..10_000 {
            let pt = |rng: &mut Xoshiro256PlusPlus| {
                P::new(rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0))
            };
            let s = pt(&mut rng);
            let mut d = pt(&mut rng);
            let mut o = pt(&mut rng);
            let r: f64 = rng.random_range(0.01..20.0);
            match k % 10 {
                0 => d = s,
                1 => o = s + (d - s) * rng.random_range(-0.5..1.5),
                2 => o = s,
                _ => {}
            }
            let g = intermediate_goals_detailed(s, d, o, r);
            assert_eq!(g.len(), 2);
            for goal in &g {
                let q = goal.point;
                assert!(q.x.is_finite() && q.y.is_finite(), "{s} {d} {o} {r}");
                assert!((q - o).norm() >= r * (1.0 - 1e-9), "goal inside circle");
                if goal.method == GoalMethod::Tangents {
                    tangents += 1;
                }
            }
        }
        assert!(tangents > 5_000, "{tangents}");
    }
}
