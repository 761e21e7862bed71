//! Sensing as the planner sees it (detected obstacles and their constant-velocity
//! predictions) and the check of the remaining path.

use crate::geometry::{P, Shape};
use crate::planning::validity::{Checker, Hit};
use crate::planning::{Obstacle, polyline_states};
use crate::tracking::Tracker;
use crate::vehicle::State;
use crate::world::World;

/// A detected obstacle as planner obstacles: its current shape and, when it moves and a
/// horizon is given, its shapes predicted at constant velocity every 0.5 s over the horizon.
pub(crate) fn predicted(
    d: &crate::sim::DetectedObstacle,
    horizon: Option<f64>,
    spacing: f64,
) -> Vec<Obstacle> {
    let mut out = vec![Obstacle {
        name: d.name.clone(),
        shape: d.shape.clone(),
        outline: d.outline.clone(),
    }];
    let (vx, vy) = d.velocity;
    if let Some(h) = horizon
        && vx.hypot(vy) > 0.05
    {
        let n = (h / 0.5).ceil() as usize;
        for k in 1..=n {
            let t = k as f64 * 0.5;
            let shape = translate(&d.shape, vx * t, vy * t);
            let outline = shape.outline_points(spacing);
            out.push(Obstacle {
                name: d.name.clone(),
                shape,
                outline,
            });
        }
    }
    out
}

fn translate(s: &Shape, dx: f64, dy: f64) -> Shape {
    let d = crate::geometry::V::new(dx, dy);
    match s {
        Shape::Circle { center, radius } => Shape::Circle {
            center: center + d,
            radius: *radius,
        },
        Shape::Polygon(pts) => Shape::Polygon(pts.iter().map(|p| p + d).collect()),
    }
}

/// The name of the first obstacle the remaining reference path hits at the safety radius.
pub(crate) fn remaining_hit(
    world: &World,
    tracker: &Tracker,
    state: &State,
    obstacles: &[Obstacle],
    safety_radius: f64,
) -> Option<String> {
    if obstacles.is_empty() {
        return None;
    }
    let path = tracker.path()?;
    let proj = path.project(P::new(state.x, state.y), None);
    let pts: Vec<P> = path
        .points()
        .iter()
        .zip(path.arclengths())
        .filter(|(_, s)| **s >= proj.s + 0.5)
        .map(|(p, _)| *p)
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let problem = world.problem(*state, obstacles.to_vec(), safety_radius);
    let all: Vec<usize> = (0..obstacles.len()).collect();
    let checker = Checker::new(&problem, &all);
    let states = polyline_states(&pts, state.speed, &checker);
    states.iter().find_map(|s| match checker.hit(s) {
        Some(Hit::Obstacle(i)) => Some(obstacles[i].name.clone()),
        _ => None,
    })
}
