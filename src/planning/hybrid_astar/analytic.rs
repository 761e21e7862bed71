//! The analytic expansion of Hybrid A*: a Dubins curve from a node to the destination pose,
//! densified at the check resolution and checked.

use dubins_paths::f64::{DubinsPath, PosRot};
use dubins_paths::{PathType, SegmentType};

use crate::planning::validity::Checker;
use crate::planning::validity::seq::SeqCheck;
use crate::vehicle::{State, wrap_angle};

/// A checked analytic expansion.
#[derive(Debug, Clone)]
pub struct Analytic {
    /// Dense states at the check resolution (the start excluded, the destination pose
    /// included).
    pub dense: Vec<State>,
    /// Raw-path nodes along it, at most `node_spacing` apart (the end included).
    pub nodes: Vec<State>,
    /// Length [m].
    pub length: f64,
    /// Length driven on its arcs [m].
    pub arc_length: f64,
}

/// Why an analytic expansion was not accepted (for the trace).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejected {
    /// No curve within the turning bound, or its first arc needs a steering change larger
    /// than one motion may make.
    Shape,
    /// A state along it is invalid.
    Collision,
}

/// The shortest curve–straight–curve Dubins path from `from` to `to` with radius `rho`
/// [m], when it turns at most `max_turn` [rad] in total, its first segment can be entered
/// from steering `steer` [rad] with a change of at most `max_change` [rad] (arcs steer
/// ±atan(L/ρ), the straight 0), and, when its arcs turn opposite ways, its straight is at
/// least `node_spacing` [m] (one motion) long; every state along it, sub-stepped as if the
/// whole curve turned at 1/ρ, must be valid. Raw-path nodes are placed at most
/// `node_spacing` apart. The curve–curve–curve words are not used:
/// their middle arc reverses the steering from full left to full right at once.
#[allow(clippy::too_many_arguments)]
pub fn expand(
    from: &State,
    steer: f64,
    to: &State,
    rho: f64,
    max_turn: f64,
    max_change: f64,
    node_spacing: f64,
    checker: &Checker,
) -> Result<Analytic, Rejected> {
    let d = (to.x - from.x).hypot(to.y - from.y);
    if !(d.is_finite() && rho.is_finite() && rho > 0.0) || d < 1e-9 {
        return Err(Rejected::Shape);
    }
    let wheelbase = checker.vehicle().wheelbase;
    let arc_steer = (wheelbase / rho).atan();
    let bearing = (to.y - from.y).atan2(to.x - from.x);
    let aligned = wrap_angle(bearing - from.heading).abs() < 1e-6
        && wrap_angle(bearing - to.heading).abs() < 1e-6;
    // (position and heading at arclength t, length, arc length, first segment's steering)
    let (path, length, arc_length, first) = if aligned {
        (None, d, 0.0, 0.0)
    } else {
        let q0 = PosRot::from_floats(from.x, from.y, from.heading);
        let q1 = PosRot::from_floats(to.x, to.y, to.heading);
        let p =
            DubinsPath::shortest_in(q0, q1, rho, &PathType::CSC).map_err(|_| Rejected::Shape)?;
        let turn = p.param[0] + p.param[2];
        if turn.is_nan() || turn > max_turn {
            return Err(Rejected::Shape);
        }
        let types = p.path_type.to_segment_types();
        // LSR / RSL: the steering reverses by 2·atan(L/ρ) across the straight, which must
        // then be at least one motion long (two switches of one motion's change each)
        let opposite = types[0] != types[2] && p.param[0] > 1e-9 && p.param[2] > 1e-9;
        if opposite && p.param[1] * rho < node_spacing {
            return Err(Rejected::Shape);
        }
        let first = if p.param[0] * rho < 1e-9 {
            0.0
        } else {
            match types[0] {
                SegmentType::L => arc_steer,
                SegmentType::R => -arc_steer,
                SegmentType::S => 0.0,
            }
        };
        let (len, arcs) = (p.length(), (p.param[0] + p.param[2]) * rho);
        // the crate's sampler: the segment ends once, the same values as `p.sample`
        (Some(p.get_path_sampler()), len, arcs, first)
    };
    if (first - steer).abs() > max_change + 1e-9 {
        return Err(Rejected::Shape);
    }
    let at = |t: f64| match &path {
        Some(p) => {
            let q = p.sample(t);
            State {
                x: q.x(),
                y: q.y(),
                heading: wrap_angle(q.rot()),
                speed: from.speed,
            }
        }
        None => State {
            x: from.x + t * bearing.cos(),
            y: from.y + t * bearing.sin(),
            heading: bearing,
            speed: from.speed,
        },
    };
    let n = checker.substeps(length, length / rho);
    let mut dense = Vec::with_capacity(n);
    let mut seq = SeqCheck::new(checker);
    for k in 1..n {
        let s = at(length * k as f64 / n as f64);
        if !seq.valid(&s) {
            return Err(Rejected::Collision);
        }
        dense.push(s);
    }
    let end = State {
        speed: from.speed,
        ..*to
    };
    if !seq.valid(&end) {
        return Err(Rejected::Collision);
    }
    dense.push(end);
    let per = ((length / node_spacing.max(1e-3)).ceil() as usize).max(1);
    let mut nodes: Vec<State> = (1..per)
        .map(|k| at(length * k as f64 / per as f64))
        .collect();
    nodes.push(end);
    Ok(Analytic {
        dense,
        nodes,
        length,
        arc_length,
    })
}
