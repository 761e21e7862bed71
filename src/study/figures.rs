//! Paper-style pictures composed from the render layers.

use std::path::Path;

use super::output::write_atomic;
use crate::episode::{EpisodeConfig, EpisodeResult, run_episode};
use crate::geometry::P;
use crate::planning::validity::{Checker, Hit};
use crate::planning::{self, Problem, Solution};
use crate::render::Scene;
use crate::world::{PlannerKind, World};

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
    let tr = crate::planning::prrtc::Trace::of(sol);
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

/// One generated figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name inside the output directory.
    pub file: String,
    /// Caption (what it shows; the same text is used in `docs/figures.md`).
    pub caption: String,
}

/// Why the figures could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// A world file failed to load.
    #[error(transparent)]
    World(#[from] crate::world::WorldError),
    /// Writing a file.
    #[error(transparent)]
    Output(#[from] super::output::OutputError),
}

/// The first state along `path` at which the planner's own validity check (footprint at
/// the safety radius) hits an obstacle, with that obstacle's name.
fn first_hit(problem: &Problem, path: &[P]) -> Option<(P, String)> {
    if path.len() < 2 {
        return None;
    }
    let all: Vec<usize> = (0..problem.obstacles.len()).collect();
    let checker = Checker::new(problem, &all);
    let states = planning::polyline_states(path, problem.start.speed, &checker);
    states.iter().find_map(|s| match checker.hit(s) {
        Some(Hit::Obstacle(i)) => Some((P::new(s.x, s.y), problem.obstacles[i].name.clone())),
        _ => None,
    })
}

/// Ego footprints every `every` seconds along an episode.
fn footprints(world: &World, r: &EpisodeResult, every: f64) -> Vec<[P; 4]> {
    let v = &world.spec.ego;
    let mut next = 0.0;
    let mut out = Vec::new();
    for t in &r.ticks {
        if t.t + 1e-9 >= next {
            let c = v.footprint_corners(t.x, t.y, t.heading);
            out.push(c.map(|(x, y)| P::new(x, y)));
            next += every;
        }
    }
    out
}

/// Places several SVG documents side by side under one title, prefixing their ids so
/// they stay unique.
pub fn side_by_side(title: &str, panels: &[String]) -> String {
    fn attr(svg: &str, name: &str) -> f64 {
        let head = &svg[..svg.find('>').unwrap_or(svg.len())];
        let key = format!(" {name}=\"");
        head.find(&key)
            .and_then(|i| {
                let rest = &head[i + key.len()..];
                rest[..rest.find('"')?].parse().ok()
            })
            .unwrap_or(0.0)
    }
    const TOP: f64 = 44.0;
    let mut x = 0.0;
    let mut h: f64 = 0.0;
    let mut body = String::new();
    for (k, p) in panels.iter().enumerate() {
        let (w, ph) = (attr(p, "width"), attr(p, "height"));
        let p = p
            .replace("id=\"", &format!("id=\"p{k}-"))
            .replace("url(#", &format!("url(#p{k}-"))
            .replacen("<svg ", &format!("<svg x=\"{x}\" y=\"{TOP}\" "), 1);
        body.push_str(&p);
        x += w;
        h = h.max(ph);
    }
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{x}\" height=\"{h}\" \
         viewBox=\"0 0 {x} {h}\" font-family=\"Helvetica, Arial, sans-serif\">\n\
         <rect x=\"0\" y=\"0\" width=\"{x}\" height=\"{h}\" fill=\"#ffffff\"/>\n\
         <text x=\"20\" y=\"30\" font-size=\"22\" font-weight=\"bold\">{}</text>\n{body}</svg>\n",
        crate::render::escape(title),
        h = h + TOP
    )
}

/// A world of the repository's `worlds/` directory.
fn shipped(worlds_dir: &Path, stem: &str) -> Result<World, FigureError> {
    Ok(World::load(worlds_dir.join(format!("{stem}.ron")))?)
}

/// Regenerates every paper-style figure into `out` from the worlds in `worlds_dir`, at each
/// world's own seed (so the pictures are deterministic), and returns them in order.
///
/// - Fig. 4 (`one_lane_left_turn`): (a) the initial obstacle-free pRRT path and where it
///   hits the obstacle vehicle; (b) the trees from start and destination to the intermediate
///   goals, with points of interest, safety circles and tangents; (c) the final smoothed
///   path and the trajectory tracked in the closed loop.
/// - Figs. 5 (a, b) and 6 (a, b): the closed-loop episode of each pothole / broken-down
///   vehicle world (trees, intermediate goals, smoothed path, driven trajectory).
/// - Fig. 7 (`comparison`): pRRT, RRT and prrtc side by side, with their trees.
pub fn write_all(worlds_dir: &Path, out: &Path) -> Result<Vec<Figure>, FigureError> {
    std::fs::create_dir_all(out).map_err(|source| super::output::OutputError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    let mut figs = Vec::new();
    let mut save = |file: &str, svg: String, caption: String| -> Result<(), FigureError> {
        write_atomic(&out.join(file), svg.as_bytes())?;
        figs.push(Figure {
            file: file.into(),
            caption,
        });
        Ok(())
    };

    // Fig. 4
    let w = shipped(worlds_dir, "one_lane_left_turn")?;
    let seed = w.spec.sim.seed;
    let problem = w.problem_at_start();
    let sol = planning::plan(PlannerKind::Prrtc, &problem, seed);
    let mut sc = Scene::new(&w);
    sc.set_title(&format!("Fig. 4(a) — initial pRRT path (seed {seed})"));
    sc.path(
        &crate::planning::prrtc::Trace::of(&sol).initial_path,
        "initial obstacle-free pRRT path",
        "#1565c0",
        0.2,
        false,
    );
    let hit = first_hit(
        &problem,
        &crate::planning::prrtc::Trace::of(&sol).initial_path,
    );
    if let Some((p, name)) = &hit {
        sc.markers(
            &[(*p, format!("collides with {name}"))],
            "collision detected",
            "#d50000",
        );
    }
    save(
        "fig4a_initial_path.svg",
        sc.to_svg(),
        format!(
            "Fig. 4(a): the environment is first assumed free of obstacles; pRRT (λ = 1000) grows \
             one tree to the destination. The collision check against the detected obstacles \
             finds the path hindered by {} (marked).",
            if crate::planning::prrtc::Trace::of(&sol).hindering.is_empty() {
                "no obstacle".to_string()
            } else {
                crate::planning::prrtc::Trace::of(&sol).hindering.join(", ")
            }
        ),
    )?;
    let layers = PlanLayers {
        trees: true,
        initial_path: false,
        construction: true,
        paths: false,
    };
    let sc = plan_scene_with(
        &w,
        &sol,
        &format!(
            "Fig. 4(b) — trees towards the intermediate goal ({} iterations)",
            sol.stats.iterations
        ),
        layers,
    );
    save(
        "fig4b_trees.svg",
        sc.to_svg(),
        "Fig. 4(b): the obstacle's outline points are reduced to points of interest (black); \
         a safety circle of radius r_s (the ego width) around each, the tangents from start \
         and destination, and their intersections, the candidate intermediate goals (pink). \
         Trees from the start and from the destination grow towards the chosen intermediate \
         goal (green)."
            .into(),
    )?;
    let r = run_episode(&w, &EpisodeConfig::from_world(&w));
    let mut sc = Scene::new(&w);
    sc.set_title(&format!(
        "Fig. 4(c) — final path and tracked trajectory: {}",
        r.summary.outcome.name()
    ));
    if let Some(first) = r.references.first() {
        sc.path(first, "smoothed (Bezier) path", "#e53935", 0.2, false);
    }
    sc.footprints(&footprints(&w, &r, 2.0), "ego every 2 s", "#43a047");
    let traj: Vec<(P, f64)> = r
        .ticks
        .iter()
        .map(|t| (P::new(t.x, t.y), t.speed))
        .collect();
    sc.trajectory(&traj, w.spec.ego.max_speed, "tracked trajectory");
    save(
        "fig4c_final.svg",
        sc.to_svg(),
        format!(
            "Fig. 4(c): the final path, the tree paths joined at the intermediate goal and \
             smoothed with Bezier curves, and the trajectory the Stanley + MPC tracker drove in \
             the rapier simulation (coloured by speed; the ego footprint every 2 s). \
             Cross-track error max {:.2} m, min clearance {:.2} m, {} in {:.1} s.",
            r.summary.cross_track_error_max_m,
            r.summary.min_clearance_m,
            r.summary.outcome.name(),
            r.summary.time_to_goal_s.unwrap_or(r.summary.sim_time_s)
        ),
    )?;

    // Figs. 5 and 6: closed-loop episodes
    let episodes = [
        (
            "fig5a_pothole_left_turn",
            "Fig. 5(a)",
            "a pothole on a left turn",
        ),
        (
            "fig5b_pothole_straight",
            "Fig. 5(b)",
            "a pothole on a straight crossing",
        ),
        (
            "fig6a_two_lane_breakdown_pothole_left",
            "Fig. 6(a)",
            "a broken-down vehicle in a two-lane intersection, a pothole on its left",
        ),
        (
            "fig6b_two_lane_breakdown_pothole_right",
            "Fig. 6(b)",
            "a broken-down vehicle in a two-lane intersection, a pothole on its right",
        ),
    ];
    for (stem, label, what) in episodes {
        let w = shipped(worlds_dir, stem)?;
        let r = run_episode(&w, &EpisodeConfig::from_world(&w));
        let s = &r.summary;
        let mut sc = super::output::scene(&w, &r);
        sc.set_title(&format!("{label} — {what}: {}", s.outcome.name()));
        save(
            &format!("{stem}.svg"),
            sc.to_svg(),
            format!(
                "{label}: {what} (`worlds/{stem}.ron`, seed {}). Trees, intermediate goals and \
                 smoothed path of the last plan, and the driven trajectory coloured by speed. \
                 {} in {:.1} s, {} replans, cross-track error max {:.2} m, min clearance {:.2} m.",
                s.seed,
                s.outcome.name(),
                s.time_to_goal_s.unwrap_or(s.sim_time_s),
                s.replans,
                s.cross_track_error_max_m,
                s.min_clearance_m
            ),
        )?;
    }

    // Fig. 7: the comparison
    let w = shipped(worlds_dir, "comparison")?;
    let seed = w.spec.sim.seed;
    let problem = w.problem_at_start();
    let mut panels = Vec::new();
    let mut notes = Vec::new();
    for (kind, label) in [
        (PlannerKind::Prrt, "(a) standard pRRT, λ = 1000"),
        (PlannerKind::Rrt, "(b) standard RRT"),
        (PlannerKind::Prrtc, "(c) prrtc (ours), λ = 1000"),
    ] {
        let sol = planning::plan(kind, &problem, seed);
        let nodes: usize = sol.stats.tree_sizes.iter().sum();
        let layers = PlanLayers {
            initial_path: false,
            ..PlanLayers::ALL
        };
        let sc = plan_scene_with(
            &w,
            &sol,
            &format!(
                "{label}: {} iterations, {nodes} nodes",
                sol.stats.iterations
            ),
            layers,
        );
        panels.push(sc.to_svg());
        notes.push(format!(
            "{} {} iterations ({})",
            kind.name(),
            sol.stats.iterations,
            sol.status.name()
        ));
    }
    save(
        "fig7_comparison.svg",
        side_by_side(
            &format!("Fig. 7 — comparison of the planners (seed {seed})"),
            &panels,
        ),
        format!(
            "Fig. 7: the comparison scene planned by standard pRRT, standard RRT and prrtc at \
             seed {seed}, with every tree grown: {}. The averages over 100 seeds are given by \
             `prrtc compare worlds/comparison.ron --runs 100`.",
            notes.join(", ")
        ),
    )?;
    Ok(figs)
}
