//! Joining two path parts with a forward, curvature-bounded curve.
//!
//! Where two trees meet (pRRT-Connect's start and destination trees, the paper's
//! `Connect(T1, T2)`), their nodes never coincide in position *and* heading. A join is the
//! shortest Dubins path (Dubins 1957; the `dubins_paths` crate) of the
//! curve–straight–curve family from one node to the other, with turning radius
//! [`join_radius`]: large enough that entering an arc needs no more steering change than
//! one tree motion may make (max_steer_rate·δT), and never below the vehicle's minimum
//! turning radius. A join is accepted only when it is short — at most
//! [`MAX_LENGTH_FACTOR`] times the straight distance, turning at most [`MAX_TURN`] in total
//! (no loops) — and every state along it, at the checker's resolution, is valid. The
//! curve–curve–curve words are not used: they only win for poses too close to join without
//! a loop.

use dubins_paths::PathType;
use dubins_paths::f64::{DubinsPath, DubinsPathSampler, PosRot};

use super::tree::Steering;
use super::validity::Checker;
use super::validity::seq::SeqCheck;
use crate::vehicle::{State, VehicleParams, wrap_angle};

/// Longest accepted join, as a multiple of the straight distance between its ends.
pub const MAX_LENGTH_FACTOR: f64 = 1.5;

/// Trees are joined across at most this many tree motions: the search radius for join
/// partners is `REACH · v · δT`.
pub const REACH: f64 = 3.0;

/// Largest total turning of a join [rad].
pub const MAX_TURN: f64 = std::f64::consts::FRAC_PI_2;

/// A checked join: the states along it (its start excluded, its end included) at the
/// checker's resolution, and path nodes spaced at most one tree motion apart (end included).
#[derive(Debug, Clone)]
pub struct Join {
    /// Dense states for checking and drawing.
    pub dense: Vec<State>,
    /// Nodes for the raw path (and the smoothing over it).
    pub nodes: Vec<State>,
}

/// Search radius for join partners [m] ([`REACH`] tree motions).
pub fn reach(steering: &Steering) -> f64 {
    REACH * steering.speed * steering.dt
}

/// Turning radius of joins [m]: the radius whose steering angle equals the largest
/// steering change of one tree motion, but at least the minimum turning radius.
pub fn join_radius(v: &VehicleParams, steering: &Steering) -> f64 {
    let by_rate = if steering.max_change > 1e-9 && steering.max_change < v.max_steer {
        v.wheelbase / steering.max_change.tan()
    } else {
        0.0
    };
    by_rate.max(v.min_turning_radius())
}

/// A cheap pre-test of [`join`]: whether the shortest curve–straight–curve path from `a` to
/// `b` meets the length and turning bounds (no collision checks).
pub fn plausible(a: &State, b: &State, checker: &Checker, steering: &Steering) -> bool {
    shortest(a, b, join_radius(checker.vehicle(), steering)).is_some()
}

/// A join's geometry.
enum Curve {
    /// The crate's sampler: the segment ends computed once (the same values as
    /// `DubinsPath::sample` computes on every call).
    Dubins(DubinsPathSampler),
    /// A straight segment from `from` along `heading` [rad].
    Straight { from: State, heading: f64 },
}

impl Curve {
    /// Position [m] and heading [rad] at arclength `t` [m].
    fn sample(&self, t: f64) -> (f64, f64, f64) {
        match self {
            Curve::Dubins(p) => {
                let q = p.sample(t);
                (q.x(), q.y(), wrap_angle(q.rot()))
            }
            Curve::Straight { from, heading } => (
                from.x + t * heading.cos(),
                from.y + t * heading.sin(),
                *heading,
            ),
        }
    }
}

/// Bearing mismatch below which `a → b` counts as one straight line [rad].
const ALIGNED: f64 = 1e-6;

/// The shortest curve–straight–curve path from `a` to `b` with radius `rho` [m] when it
/// meets the length and turning bounds, with its length [m] and total turning [rad]. Two
/// poses on one straight line join by that line (the crate can report a zero-length arc
/// there as a full turn).
fn shortest(a: &State, b: &State, rho: f64) -> Option<(Curve, f64, f64)> {
    let d = (b.x - a.x).hypot(b.y - a.y);
    if !(d.is_finite() && rho.is_finite() && d >= 1e-9) {
        return None;
    }
    let bearing = (b.y - a.y).atan2(b.x - a.x);
    if wrap_angle(bearing - a.heading).abs() < ALIGNED
        && wrap_angle(bearing - b.heading).abs() < ALIGNED
    {
        let line = Curve::Straight {
            from: *a,
            heading: bearing,
        };
        return Some((line, d, 0.0));
    }
    let q0 = PosRot::from_floats(a.x, a.y, a.heading);
    let q1 = PosRot::from_floats(b.x, b.y, b.heading);
    let path = DubinsPath::shortest_in(q0, q1, rho, &PathType::CSC).ok()?;
    let len = path.length();
    let turn = (path.segment_length(0) + path.segment_length(2)) / rho;
    (len.is_finite() && len <= MAX_LENGTH_FACTOR * d && turn <= MAX_TURN).then_some((
        Curve::Dubins(path.get_path_sampler()),
        len,
        turn,
    ))
}

/// The join from `a` to `b` (both driving forward, `a` first), or `None` when no short,
/// valid one exists. States carry the tree speed.
pub fn join(a: &State, b: &State, checker: &Checker, steering: &Steering) -> Option<Join> {
    match JoinCurve::new(a, b, checker, steering)? {
        None => Some(Join {
            dense: Vec::new(),
            nodes: Vec::new(),
        }),
        Some(c) => {
            // checked in order as they are made, with certificates: a join stops at its
            // first invalid state
            let mut seq = SeqCheck::new(checker);
            let mut dense = Vec::with_capacity(c.n);
            for k in 1..=c.n {
                let s = c.dense_state(k);
                if !seq.valid(&s) {
                    return None;
                }
                dense.push(s);
            }
            Some(Join {
                dense,
                nodes: c.nodes(),
            })
        }
    }
}

/// A join's curve and how it is sampled ([`join`]).
struct JoinCurve {
    path: Curve,
    len: f64,
    /// Dense states (the end included).
    n: usize,
    /// Nodes (the end included).
    per_node: usize,
    /// The end state at the tree speed.
    end: State,
    speed: f64,
}

impl JoinCurve {
    /// The curve from `a` to `b`; `Some(None)` for the same position and heading (an empty
    /// join), `None` when there is no short join.
    fn new(a: &State, b: &State, checker: &Checker, steering: &Steering) -> Option<Option<Self>> {
        let rho = join_radius(checker.vehicle(), steering);
        let d = (b.x - a.x).hypot(b.y - a.y);
        if !(d.is_finite() && rho.is_finite()) {
            return None;
        }
        if d < 1e-9 {
            // the same position: only the same heading joins
            return (wrap_angle(a.heading - b.heading).abs() < 1e-6).then_some(None);
        }
        let (path, len, _) = shortest(a, b, rho)?;
        // sub-steps as if the whole curve turned at 1/rho: the turning is concentrated on
        // the arcs, so spreading `turn` over the whole length would step too far on them
        let n = checker.substeps(len, len / rho);
        let spacing = (steering.speed * steering.dt).max(1e-3);
        let per_node = ((len / spacing).ceil() as usize).max(1);
        let mut end = *b;
        end.speed = steering.speed;
        Some(Some(Self {
            path,
            len,
            n,
            per_node,
            end,
            speed: steering.speed,
        }))
    }

    fn at(&self, t: f64) -> State {
        let (x, y, heading) = self.path.sample(t);
        State {
            x,
            y,
            heading,
            speed: self.speed,
        }
    }

    /// Dense state `k` of 1..=n (the end for k = n).
    fn dense_state(&self, k: usize) -> State {
        if k == self.n {
            self.end
        } else {
            self.at(self.len * k as f64 / self.n as f64)
        }
    }

    fn nodes(&self) -> Vec<State> {
        let mut nodes = Vec::with_capacity(self.per_node);
        for k in 1..self.per_node {
            nodes.push(self.at(self.len * k as f64 / self.per_node as f64));
        }
        nodes.push(self.end);
        nodes
    }
}

/// A [`join`] from `a` to `b`, else the straight segment from `a` to `b` when its bearing is
/// within [`super::params::JOIN_HEADING_TOL`] of both headings and every state along it is valid.
pub fn join_or_straight(
    a: &State,
    b: &State,
    checker: &Checker,
    steering: &Steering,
) -> Option<Join> {
    if let Some(j) = join(a, b, checker, steering) {
        return Some(j);
    }
    let dense = checker.join_states(a, b);
    let mut seq = SeqCheck::new(checker);
    if !Checker::join_is_forward(a, b) || !dense.iter().all(|s| seq.valid(s)) {
        return None;
    }
    let mut end = *b;
    end.speed = a.speed;
    Some(Join {
        dense,
        nodes: vec![end],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::Problem;
    use crate::world::World;

    fn open_problem() -> Problem {
        let src = r#"(
            name: "join",
            bounds: (min: (-50.0, -50.0), max: (50.0, 50.0)),
            roads: [Rect(min: (-50.0, -50.0), max: (50.0, 50.0))],
            ego: (length: 4.5, width: 1.8, wheelbase: 2.7, max_steer: 0.6, max_steer_rate: 1.2,
                  max_speed: 4.4704, max_accel: 2.0, max_decel: 4.0),
            start: (x: 0.0, y: 0.0, heading: 0.0),
            destination: (x: 30.0, y: 0.0, heading: 0.0, tolerance: 1.5),
            obstacles: [],
        )"#;
        World::from_ron_str(src)
            .expect("valid world")
            .problem_at_start()
    }

    fn st(x: f64, y: f64, h: f64) -> State {
        State {
            x,
            y,
            heading: h,
            speed: 0.0,
        }
    }

    #[test]
    fn join_ends_at_b_with_bounded_curvature() {
        let p = open_problem();
        let c = Checker::all(&p);
        let s = Steering::from_problem(&p);
        let a = st(0.0, 0.0, 0.0);
        let b = st(5.0, 1.0, 0.2);
        let j = join(&a, &b, &c, &s).expect("a short join exists");
        let last = j.dense.last().unwrap();
        assert!((last.x - 5.0).abs() < 1e-9 && (last.y - 1.0).abs() < 1e-9);
        assert_eq!(j.nodes.last().unwrap().x, 5.0);
        // consecutive dense states turn no faster than 1/rho
        let rho = join_radius(c.vehicle(), &s);
        assert!(rho >= c.vehicle().min_turning_radius());
        let mut prev = a;
        for q in &j.dense {
            let ds = (q.x - prev.x).hypot(q.y - prev.y);
            let dpsi = wrap_angle(q.heading - prev.heading).abs();
            assert!(
                dpsi <= ds / rho + 1e-6,
                "curvature {} > {}",
                dpsi / ds,
                1.0 / rho
            );
            // sampled on the curve: positions advance along the heading
            prev = *q;
        }
        // node spacing is at most one tree motion
        let step = s.speed * s.dt;
        let mut prev = a;
        for q in &j.nodes {
            assert!((q.x - prev.x).hypot(q.y - prev.y) <= step + 1e-6);
            prev = *q;
        }
    }

    #[test]
    fn poses_on_one_line_always_join_straight() {
        let p = open_problem();
        let c = Checker::all(&p);
        let s = Steering::from_problem(&p);
        // h = 0.182, d = 1.79 is a pair the crate reports with a full-turn arc
        for i in 0..200 {
            let h = -3.0 + 0.03 * i as f64;
            for d in [0.3, 1.0, 1.79, 3.3, 5.0] {
                let a = st(0.0, 0.0, h);
                let b = st(d * h.cos(), d * h.sin(), h);
                let j = join(&a, &b, &c, &s)
                    .unwrap_or_else(|| panic!("no join along heading {h} over {d} m"));
                assert!(
                    j.dense
                        .iter()
                        .all(|q| (q.heading - wrap_angle(h)).abs() < 1e-9)
                );
            }
        }
        let a = st(0.0, 0.0, 0.182);
        let b = st(1.79 * 0.182f64.cos(), 1.79 * 0.182f64.sin(), 0.182);
        assert!(join(&a, &b, &c, &s).is_some());
    }

    #[test]
    fn join_rejects_loops_and_backward_targets() {
        let p = open_problem();
        let c = Checker::all(&p);
        let s = Steering::from_problem(&p);
        let a = st(0.0, 0.0, 0.0);
        // behind the start: only a loop reaches it
        assert!(join(&a, &st(-3.0, 0.0, 0.0), &c, &s).is_none());
        // beside it, facing back
        assert!(join(&a, &st(2.0, 2.0, std::f64::consts::PI), &c, &s).is_none());
        // straight ahead: the join is the straight segment
        let j = join(&a, &st(4.0, 0.0, 0.0), &c, &s).expect("straight join");
        assert!(
            j.dense
                .iter()
                .all(|q| q.y.abs() < 1e-9 && q.heading.abs() < 1e-9)
        );
    }
}
