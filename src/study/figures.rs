//! Paper-style pictures composed from the render layers.

use std::path::Path;

use crate::episode::{EpisodeConfig, EpisodeResult, run_episode};
use crate::geometry::P;
use crate::io::atomic::write_atomic;
use crate::planning::params::Smoothing;
use crate::planning::validity::{Checker, Hit};
use crate::planning::{self, Problem};
use crate::render::incident::{IncidentMark, contact_point, footprint};
use crate::render::plan::{PATH_COLOUR, PlanLayers, plan_focus, plan_scene_sized, plan_scene_with};
use crate::render::{INCIDENT_RED, Scene};
use crate::world::{PlannerKind, World};

/// Longer side of the region of interest in each Fig. 7 panel [px].
const FIG7_PANEL_PX: f64 = 420.0;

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
    Output(#[from] crate::io::atomic::OutputError),
}

/// The first state along `path` at which the planner's own validity check (footprint at
/// the safety radius) hits an obstacle: rear axle [m], heading [rad] and the obstacle's
/// name.
fn first_hit(problem: &Problem, path: &[P]) -> Option<(P, f64, String)> {
    if path.len() < 2 {
        return None;
    }
    let all: Vec<usize> = (0..problem.obstacles.len()).collect();
    let checker = Checker::new(problem, &all);
    let states = planning::polyline_states(path, problem.start.speed, &checker);
    states.iter().find_map(|s| match checker.hit(s) {
        Some(Hit::Obstacle(i)) => Some((
            P::new(s.x, s.y),
            s.heading,
            problem.obstacles[i].name.clone(),
        )),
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

/// The worlds the figures are drawn from.
const FIGURE_WORLDS: [&str; 6] = [
    "one_lane_left_turn",
    "fig5a_pothole_left_turn",
    "fig5b_pothole_straight",
    "fig6a_two_lane_breakdown_pothole_left",
    "fig6b_two_lane_breakdown_pothole_right",
    "comparison",
];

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
    // every world loads before anything is written: run outside the repository (no
    // `worlds/`), nothing is created
    let loaded: Vec<(&str, World)> = FIGURE_WORLDS
        .iter()
        .map(|&stem| Ok((stem, shipped(worlds_dir, stem)?)))
        .collect::<Result<_, FigureError>>()?;
    let world = |stem: &str| -> &World {
        &loaded
            .iter()
            .find(|(s, _)| *s == stem)
            .expect("every figure world is in FIGURE_WORLDS")
            .1
    };
    crate::io::atomic::create_dir(out)?;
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
    let w = world("one_lane_left_turn");
    let seed = w.spec.sim.seed;
    let problem = w.problem_at_start();
    let sol = planning::plan(PlannerKind::Prrtc, &problem, seed);
    let initial = crate::planning::prrtc::Trace::of(&sol).initial_path.clone();
    let mut sc = Scene::with_focus(w, &initial);
    sc.set_title(&format!("Fig. 4(a) — initial pRRT path (seed {seed})"));
    sc.planned_path(&initial, "initial obstacle-free pRRT path", "#1565c0", 0.1);
    if let Some((p, heading, name)) = first_hit(&problem, &initial) {
        let fp = footprint(w, p.x, p.y, heading);
        sc.incidents(
            &[IncidentMark {
                footprint: fp,
                contact: contact_point(w, &fp, &name, 0.0),
                text: format!("collides with {name}"),
            }],
            "collision detected (ego footprint, ✕ contact)",
            INCIDENT_RED,
        );
    }
    save(
        "fig4a_initial_path.svg",
        sc.to_svg(),
        format!(
            "Fig. 4(a): the environment is first assumed free of obstacles; pRRT (λ = 1000) grows \
             one tree to the destination. The collision check against the detected obstacles \
             finds the path hindered by {} (marked: the ego footprint where the check fails, \
             ✕ at its point nearest the obstacle).",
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
        w,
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
        "Fig. 4(b): the obstacle's outline points (hollow circles) are reduced to points of \
         interest (black squares); a safety circle of radius r_s (the ego width) around each, \
         the tangents from start and destination, and their intersections, the candidate \
         intermediate goals (pink triangles). Trees from the start and from the destination \
         grow towards the chosen intermediate goal (green diamond)."
            .into(),
    )?;
    let r = run_episode(w, &EpisodeConfig::from_world(w));
    let traj: Vec<(P, f64)> = r
        .ticks
        .iter()
        .map(|t| (P::new(t.x, t.y), t.speed))
        .collect();
    let mut focus: Vec<P> = traj.iter().map(|(p, _)| *p).collect();
    focus.extend(r.references.iter().flatten().copied());
    let mut sc = Scene::with_focus(w, &focus);
    sc.set_title(&format!(
        "Fig. 4(c) — final path and tracked trajectory: {}",
        r.summary.outcome.name()
    ));
    sc.footprints(&footprints(w, &r, 2.0), "ego every 2 s", "#43a047");
    sc.trajectory(&traj, w.spec.ego.max_speed, "tracked trajectory");
    // the smoothing the world asks for (the default is not the paper's Bezier curves)
    let (legend, how) = match w.spec.planner.smoothing {
        Smoothing::ContinuousCurvature => (
            "smoothed path (shortcuts + continuous curvature)",
            "shortcut and smoothed to continuous curvature",
        ),
        Smoothing::Bezier => ("smoothed (Bezier) path", "smoothed with Bezier curves"),
    };
    if let Some(first) = r.references.first() {
        sc.planned_path(first, legend, PATH_COLOUR, 0.06);
    }
    save(
        "fig4c_final.svg",
        sc.to_svg(),
        format!(
            "Fig. 4(c): the final path, the tree paths joined at the intermediate goal and \
             {how}, and the trajectory the Stanley + MPC tracker drove in \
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
        let w = world(stem);
        let r = run_episode(w, &EpisodeConfig::from_world(w));
        let s = &r.summary;
        let mut sc = crate::io::output::scene(w, &r);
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
    let w = world("comparison");
    let seed = w.spec.sim.seed;
    let problem = w.problem_at_start();
    let planners = [
        (PlannerKind::Prrt, "(a) standard pRRT, λ = 1000"),
        (PlannerKind::Rrt, "(b) standard RRT"),
        (PlannerKind::Prrtc, "(c) prrtc (ours), λ = 1000"),
    ];
    let sols: Vec<_> = planners
        .iter()
        .map(|(kind, _)| planning::plan(*kind, &problem, seed))
        .collect();
    // one region of interest for all three panels, so they compare at a glance
    let focus: Vec<P> = sols.iter().flat_map(plan_focus).collect();
    let mut panels = Vec::new();
    let mut notes = Vec::new();
    for ((kind, label), sol) in planners.iter().zip(&sols) {
        let nodes: usize = sol.stats.tree_sizes.iter().sum();
        let layers = PlanLayers {
            initial_path: false,
            ..PlanLayers::ALL
        };
        let sc = plan_scene_sized(
            w,
            sol,
            &format!(
                "{label}: {} iterations, {nodes} nodes",
                sol.stats.iterations
            ),
            layers,
            &focus,
            FIG7_PANEL_PX,
        );
        panels.push(sc);
        notes.push(format!(
            "{} {} iterations ({})",
            kind.name(),
            sol.stats.iterations,
            sol.status.name()
        ));
    }
    save(
        "fig7_comparison.svg",
        crate::render::panels::small_multiples(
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
