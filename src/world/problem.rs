//! The planning problem of a world (OMPL's ProblemDefinition), built here so that planning
//! does not depend on the file format: `world` composes the engine modules, not the other
//! way round.

use super::World;
use crate::geometry::P;
use crate::planning::problem::{GOAL_RADIUS_FRACTION, Obstacle, Problem, Target};
use crate::vehicle::State;

impl World {
    /// A problem in `world` from `start` with the given known obstacles.
    pub fn problem(&self, start: State, obstacles: Vec<Obstacle>, safety_radius: f64) -> Problem {
        let world = self;
        let d = world.spec.destination;
        let goal_heading = d
            .heading
            .unwrap_or_else(|| (d.y - world.spec.start.y).atan2(d.x - world.spec.start.x));
        let b = world.spec.bounds;
        Problem {
            bounds: (P::new(b.min.0, b.min.1), P::new(b.max.0, b.max.1)),
            roads: world.road_polygons.clone(),
            curbs: world.curbs.clone(),
            obstacles,
            vehicle: world.spec.ego,
            start,
            start_steer: 0.0,
            goal: Target {
                pos: P::new(d.x, d.y),
                radius: d.tolerance * GOAL_RADIUS_FRACTION,
                heading: None,
            },
            goal_heading,
            safety_radius,
            config: world.spec.planner,
            constraint: None,
            guide: world.guide.clone(),
        }
    }

    /// The problem as sensed from the start pose at t = 0: obstacles present at t = 0 whose
    /// outline comes within the sensing range of the start.
    pub fn problem_at_start(&self) -> Problem {
        let world = self;
        let s = world.spec.start;
        let start = State {
            x: s.x,
            y: s.y,
            heading: s.heading,
            speed: 0.0,
        };
        let range = world.spec.sensing.range;
        let spacing = world.spec.sensing.outline_spacing;
        let obstacles = (0..world.spec.obstacles.len())
            .filter_map(|i| {
                let shape = world.obstacle_shape_at(i, 0.0)?;
                let outline = shape.outline_points(spacing);
                let near = outline
                    .iter()
                    .any(|p| (p - P::new(s.x, s.y)).norm() <= range);
                near.then(|| Obstacle {
                    name: world.spec.obstacles[i].name.clone(),
                    shape,
                    outline,
                })
            })
            .collect();
        world.problem(start, obstacles, world.safety_radius())
    }
}
