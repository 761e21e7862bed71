//! The plan layers: every tree grown, pRRT-Connect's construction (points of interest,
//! safety circles, tangents, intermediate goals, the initial obstacle-free path), the raw and
//! the smoothed path.

use super::Scene;
use crate::geometry::P;
use crate::planning::Solution;
use crate::planning::prrtc::Trace;
use crate::world::World;

/// Tree colours: forward trees greens/blues, reversed trees oranges.
fn tree_colour(i: usize, reversed: bool) -> &'static str {
    const FWD: [&str; 4] = ["#2e7d32", "#1565c0", "#00838f", "#6a1b9a"];
    const BWD: [&str; 4] = ["#ef6c00", "#c62828", "#ad1457", "#8d6e63"];
    if reversed { BWD[i % 4] } else { FWD[i % 4] }
}

/// Which parts of a plan [`plan_scene_with`] draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlanLayers {
    /// Every tree grown.
    pub trees: bool,
    /// The initial obstacle-free pRRT path.
    pub initial_path: bool,
    /// Points of interest, safety circles, tangents and intermediate goals.
    pub construction: bool,
    /// The raw tree-node path and the smoothed path.
    pub paths: bool,
}

impl PlanLayers {
    /// Everything.
    pub const ALL: PlanLayers = PlanLayers {
        trees: true,
        initial_path: true,
        construction: true,
        paths: true,
    };
}

/// The plan picture: trees, points of interest, safety circles, tangents, intermediate
/// goals, the initial obstacle-free path, the raw and the smoothed path.
pub fn plan_scene(world: &World, sol: &Solution, title: &str) -> Scene {
    plan_scene_with(world, sol, title, PlanLayers::ALL)
}

/// The plan picture with only the chosen layers.
pub fn plan_scene_with(world: &World, sol: &Solution, title: &str, layers: PlanLayers) -> Scene {
    let mut sc = Scene::new(world);
    sc.set_title(title);
    if layers.trees {
        for (i, t) in sol.trees.iter().enumerate() {
            sc.tree(&t.edges, &t.label, tree_colour(i, t.reversed));
        }
    }
    let tr = Trace::of(sol);
    if layers.initial_path && !tr.initial_path.is_empty() {
        sc.path(
            &tr.initial_path,
            "initial obstacle-free pRRT path",
            "#9e9e9e",
            0.15,
            true,
        );
    }
    if layers.construction && !tr.safety_circles.is_empty() {
        let centres: Vec<P> = tr.safety_circles.iter().map(|c| c.0).collect();
        let r = tr.safety_circles[0].1;
        sc.circles(&centres, r, "safety circles", "#ff8f00");
        sc.segments(&tr.tangents, "tangents", "#bdbdbd", true);
        sc.points(
            &tr.points_of_interest,
            "points of interest",
            "#000000",
            0.18,
        );
        sc.points(
            &tr.intermediate_goals,
            "intermediate goals",
            "#d81b60",
            0.25,
        );
        sc.points(
            &tr.chosen_goals,
            "chosen intermediate goal",
            "#00c853",
            0.45,
        );
    }
    if layers.paths && !sol.raw_path.is_empty() {
        let raw: Vec<P> = sol.raw_path.iter().map(|s| P::new(s.x, s.y)).collect();
        sc.path(&raw, "raw path (tree nodes)", "#424242", 0.08, false);
        sc.path(&sol.smoothed, "smoothed path", "#e53935", 0.2, false);
    }
    sc
}
