//! CommonRoad obstacles → prrtc obstacles: static ones as vehicles and blocks, dynamic ones
//! as moving obstacles replaying their recorded states ([`Motion::Trajectory`]),
//! environment obstacles (buildings, ...) as blocks.

use super::cr_model::{CrShape, Obstacle, Position, Role, Scenario, State};
use super::cr_origin::Origin;
use super::cr_polygon;
use super::emit::r4;
use crate::geometry::{self, P, V};
use crate::world::{Motion, ObstacleKind, ObstacleSpec, Pose};

/// Most states of one trajectory (the loader's limit); longer recordings are thinned evenly.
const MAX_STATES: usize = 1000;

/// Vertices of the polygon standing in for a circle.
const CIRCLE_VERTICES: usize = 16;

/// The centre of a shape [m].
pub(crate) fn shape_centre(s: &CrShape) -> P {
    match s {
        CrShape::Rect { center, .. } | CrShape::Circle { center, .. } => *center,
        CrShape::Polygon(p) => {
            let c = p.iter().fold(V::zeros(), |a, q| a + q.coords) / p.len().max(1) as f64;
            P::from(c)
        }
    }
}

/// The position of a state as a point (a shape's centre, for uncertain positions).
pub(crate) fn state_point(s: &State) -> Option<P> {
    match s.position.as_ref()? {
        Position::Point(p) => Some(*p),
        Position::Shapes(v) => v.first().map(shape_centre),
        Position::Lanelets(_) => None,
    }
}

/// The midpoint of an angle interval [rad].
pub(crate) fn mid_angle((lo, hi): (f64, f64)) -> f64 {
    lo + (hi - lo) / 2.0
}

/// A shape's outline as convex polygons in its owner's frame (non-convex polygons are cut
/// into triangles by ear clipping, `cr_polygon`).
fn convex_parts(s: &CrShape) -> Vec<Vec<P>> {
    match s {
        CrShape::Rect {
            length,
            width,
            orientation,
            center,
        } => vec![rect(*length, *width, *orientation, *center)],
        CrShape::Circle { radius, center } => vec![
            (0..CIRCLE_VERTICES)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / CIRCLE_VERTICES as f64;
                    center + V::new(a.cos(), a.sin()) * *radius
                })
                .collect(),
        ],
        // checked where it was read (`cr_polygon::checked`, `convex_parts`)
        CrShape::Polygon(p) => cr_polygon::convex_parts(p).unwrap_or_else(|_| vec![p.clone()]),
    }
}

fn rect(length: f64, width: f64, orientation: f64, center: P) -> Vec<P> {
    let (hl, hw) = (length / 2.0, width / 2.0);
    geometry::transform(
        &[(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)],
        center.x,
        center.y,
        orientation,
    )
}

fn round_pts(v: &[P]) -> Vec<(f64, f64)> {
    v.iter().map(|p| (r4(p.x), r4(p.y))).collect()
}

/// The prrtc kinds of one shape: a zero-offset rectangle is a `Vehicle` (an oriented box
/// centred on the pose), everything else `Block`s.
fn kinds(s: &CrShape) -> Vec<ObstacleKind> {
    if let CrShape::Rect {
        length,
        width,
        orientation,
        center,
    } = s
        && orientation.abs() < 1e-9
        && center.coords.norm() < 1e-9
    {
        return vec![ObstacleKind::Vehicle {
            length: *length,
            width: *width,
        }];
    }
    convex_parts(s)
        .iter()
        .map(|p| ObstacleKind::Block(round_pts(p)))
        .collect()
}

/// The obstacles of `sc` on the world clock whose t = 0 is time step `t0` of the scenario,
/// each with the scenario element it came from.
pub(crate) fn convert(
    sc: &Scenario,
    t0: f64,
    notes: &mut Vec<String>,
) -> (Vec<ObstacleSpec>, Vec<Origin>) {
    let mut out = Vec::new();
    let mut origins = Vec::new();
    for o in &sc.obstacles {
        let base = format!(
            "{}-{}",
            if o.kind.is_empty() {
                "obstacle"
            } else {
                &o.kind
            },
            o.id
        );
        let (pose, motion, (appear_at, vanish_at)) = match o.role {
            Role::Environment => (Pose::default(), Motion::Static, (None, None)),
            Role::Static => (initial_pose(o), Motion::Static, (None, None)),
            Role::Dynamic => dynamic(o, sc.dt, t0, notes),
        };
        let parts: Vec<ObstacleKind> = o.shapes.iter().flat_map(kinds).collect();
        if parts.len() > 1 {
            notes.push(format!(
                "obstacle {}: {} shape(s) imported as {} obstacles {base}, {base}.1 .. {base}.{}",
                o.id,
                o.shapes.len(),
                parts.len(),
                parts.len() - 1
            ));
        }
        for (k, kind) in parts.into_iter().enumerate() {
            let name = if k == 0 {
                base.clone()
            } else {
                format!("{base}.{k}")
            };
            out.push(ObstacleSpec {
                name,
                kind,
                pose,
                motion: motion.clone(),
                appear_at,
                vanish_at,
            });
            origins.push(Origin {
                at: o.at,
                what: format!("obstacle {}", o.id),
            });
        }
    }
    (out, origins)
}

fn initial_pose(o: &Obstacle) -> Pose {
    let s = o.initial.as_ref();
    let p = s.and_then(state_point).unwrap_or(P::origin());
    Pose {
        x: p.x,
        y: p.y,
        heading: s.and_then(|s| s.orientation).map(mid_angle).unwrap_or(0.0),
    }
}

/// The motion of a dynamic obstacle: its recorded states as a [`Motion::Trajectory`]
/// (continuing at its last velocity after the recording), or its initial velocity.
/// A dynamic obstacle's start pose, motion and the times it appears and leaves [s]: a
/// recorded obstacle is in the scene while it is recorded, and leaves one time step after its
/// last recorded state (CommonRoad defines it only over its recording; driven on at its
/// last velocity, an oncoming truck drifted into the ego lane, docs/commonroad.md).
type Dynamic = (Pose, Motion, (Option<f64>, Option<f64>));

fn dynamic(o: &Obstacle, dt: f64, t0: f64, notes: &mut Vec<String>) -> Dynamic {
    let pose = initial_pose(o);
    let mut states: Vec<(f64, f64, f64, f64)> = Vec::new();
    for s in o.initial.iter().chain(o.trajectory.iter()) {
        let (Some(p), Some(t)) = (state_point(s), s.time) else {
            continue;
        };
        let h = s.orientation.map(mid_angle).unwrap_or(f64::NAN);
        states.push(((t.0 - t0) * dt, p.x, p.y, h));
    }
    states.sort_by(|a, b| a.0.total_cmp(&b.0));
    states.dedup_by(|b, a| (b.0 - a.0).abs() < 1e-6);
    // a missing orientation: along the motion
    for k in 0..states.len() {
        if states[k].3.is_nan() {
            let (a, b) = if k + 1 < states.len() {
                (states[k], states[k + 1])
            } else if k > 0 {
                (states[k - 1], states[k])
            } else {
                (states[k], states[k])
            };
            let d = V::new(b.1 - a.1, b.2 - a.2);
            states[k].3 = if d.norm() > 1e-9 { d.y.atan2(d.x) } else { 0.0 };
        }
    }
    if states.len() < 2 {
        let v = o
            .initial
            .as_ref()
            .and_then(|s| s.velocity)
            .map(|v| (v.0 + v.1) / 2.0)
            .unwrap_or(0.0);
        let appear = states.first().map(|s| s.0).filter(|&t| t > 0.0);
        if v.abs() < 1e-9 {
            notes.push(format!(
                "dynamic obstacle {}: no trajectory and no velocity: imported as static",
                o.id
            ));
            return (pose, Motion::Static, (appear, None));
        }
        notes.push(format!(
            "dynamic obstacle {}: no trajectory: moves at its initial velocity {v:.2} m/s",
            o.id
        ));
        let (s, c) = pose.heading.sin_cos();
        return (
            pose,
            Motion::Velocity {
                vx: v * c,
                vy: v * s,
            },
            (appear, None),
        );
    }
    // the world starts at the planning problem's time: states before it are cut off
    if states[0].0 < 0.0 {
        let k = states.partition_point(|s| s.0 < 0.0);
        if k == states.len() {
            let last = states[states.len() - 1];
            notes.push(format!(
                "dynamic obstacle {}: its recording ends before the planning problem starts; it stays at its last state",
                o.id
            ));
            return (
                Pose {
                    x: last.1,
                    y: last.2,
                    heading: last.3,
                },
                Motion::Static,
                (None, None),
            );
        }
        let (a, b) = (states[k - 1], states[k]);
        let f = -a.0 / (b.0 - a.0);
        let at0 = (0.0, a.1 + (b.1 - a.1) * f, a.2 + (b.2 - a.2) * f, a.3);
        states.drain(..k);
        if states[0].0 > 1e-9 {
            states.insert(0, at0);
        }
    }
    let appear = (states[0].0 > 1e-9).then_some(states[0].0);
    if let Some(a) = appear {
        for s in &mut states {
            s.0 -= a;
        }
    }
    if states.len() > MAX_STATES {
        let step = states.len().div_ceil(MAX_STATES);
        let last = states[states.len() - 1];
        states = states.iter().step_by(step).copied().collect();
        if states.last() != Some(&last) {
            states.push(last);
        }
        notes.push(format!(
            "dynamic obstacle {}: trajectory thinned to every {step}th state",
            o.id
        ));
    }
    // rounded as written, with strictly increasing times
    let mut rounded: Vec<(f64, f64, f64, f64)> = Vec::with_capacity(states.len());
    for s in states {
        let s = (r4(s.0), r4(s.1), r4(s.2), r4(s.3));
        if rounded.last().is_none_or(|l| s.0 > l.0) {
            rounded.push(s);
        }
    }
    let first = rounded[0];
    let end = rounded[rounded.len() - 1].0;
    let vanish = r4(appear.unwrap_or(0.0) + end + dt.max(1e-3));
    notes.push(format!(
        "dynamic obstacle {}: leaves the scene at t = {vanish} s, one time step after its recording ends",
        o.id
    ));
    (
        Pose {
            x: first.1,
            y: first.2,
            heading: first.3,
        },
        Motion::Trajectory {
            states: rounded,
            continue_at_end: false,
        },
        (appear, Some(vanish)),
    )
}
