//! The contents of episode outputs: `trajectory.csv`, `path.csv`, `plans.csv` and the
//! `scene.svg` picture (written
//! with `summary.json` and `replay.html` as one set by [`super::episode_dir`]).

use crate::episode::EpisodeResult;
use crate::geometry::P;
use crate::world::World;

/// The header of `trajectory.csv`: every column with its unit.
pub const TRAJECTORY_HEADER: &str = "t_s,x_m,y_m,heading_rad,speed_mps,steer_rad,cmd_speed_mps,cmd_steer_rad,cross_track_error_m,heading_error_rad,clearance_m";

/// A fixed 6-decimal cell; empty for NaN (the initial row's commands), −1 for an infinite
/// clearance. A value that rounds to zero is "0.000000", whatever its sign (−0, −1e-9).
fn cell(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else if v.is_infinite() {
        "-1".into()
    } else {
        let s = format!("{v:.6}");
        match s.strip_prefix('-') {
            Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
            _ => s,
        }
    }
}

/// The trajectory as CSV text: the initial state at t = 0, then one row per tick (the state
/// after the step), fixed 6-decimal formatting; see docs/tracking.md for the columns.
pub fn trajectory_csv(r: &EpisodeResult) -> String {
    let mut s = format!("{TRAJECTORY_HEADER}\n");
    for t in std::iter::once(&r.start).chain(&r.ticks) {
        s.push_str(&format!(
            "{:.3},{},{},{},{},{},{},{},{},{},{}\n",
            t.t,
            cell(t.x),
            cell(t.y),
            cell(t.heading),
            cell(t.speed),
            cell(t.steer),
            cell(t.cmd_speed),
            cell(t.cmd_steer),
            cell(t.cross_track_error),
            cell(t.heading_error),
            cell(t.clearance)
        ));
    }
    s
}

/// `path.csv`: every point of every solved plan's reference path, keyed by the plan's
/// index in `plans.csv`. No speed column: the MPC computes its speed profile each tick.
pub fn path_csv(r: &EpisodeResult) -> String {
    let mut s = String::from("plan,t_s,point,x_m,y_m,heading_rad,curvature_1pm\n");
    for (i, p) in r.plans.iter().enumerate() {
        for (k, [x, y, h, c]) in p.path.iter().enumerate() {
            s.push_str(&format!(
                "{i},{:.3},{k},{},{},{},{}\n",
                p.time,
                cell(*x),
                cell(*y),
                cell(*h),
                cell(*c)
            ));
        }
    }
    s
}

/// `plans.csv`: the replan log, one row per planning call.
pub fn plans_csv(r: &EpisodeResult) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = [
        "plan",
        "t_s",
        "status",
        "reason",
        "iterations",
        "planning_wall_ms",
        "cause",
        "safety_radius_m",
        "path_points",
    ];
    w.write_record(header).expect("writing to memory");
    for (i, p) in r.plans.iter().enumerate() {
        w.write_record([
            i.to_string(),
            format!("{:.3}", p.time),
            p.status.clone(),
            p.reason.clone(),
            p.iterations.to_string(),
            format!("{:.3}", p.wall_ms),
            p.cause.clone(),
            p.safety_radius_m.to_string(),
            p.path.len().to_string(),
        ])
        .expect("writing to memory");
    }
    String::from_utf8(w.into_inner().expect("flushing to memory")).expect("UTF-8 fields")
}

/// The episode picture: world, trees and intermediate goals of the last plan, the driven
/// trajectory coloured by speed, the planned path over it, and each incident as the ego
/// footprint at that moment with a ✕ at the contact. The region of interest holds the
/// plans, the trajectory and the obstacles near them.
pub fn scene(world: &World, r: &EpisodeResult) -> crate::render::Scene {
    use crate::render::incident::{IncidentMark, contact_point, footprint};
    let s = &r.summary;
    let title = format!(
        "{} — {} seed {} r_s {:.2} m: {}",
        s.world,
        s.planner,
        s.seed,
        s.safety_radius_m,
        s.outcome.name()
    );
    let traj: Vec<(P, f64)> = std::iter::once(&r.start)
        .chain(&r.ticks)
        .map(|t| (P::new(t.x, t.y), t.speed))
        .collect();
    let mut focus: Vec<P> = traj.iter().map(|(p, _)| *p).collect();
    focus.extend(r.references.iter().flatten().copied());
    let no_paths = crate::render::plan::PlanLayers {
        paths: false,
        ..crate::render::plan::PlanLayers::ALL
    };
    let mut sc = match &r.last_plan {
        Some(plan) => crate::render::plan::plan_scene_sized(
            world,
            plan,
            &title,
            no_paths,
            &focus,
            crate::render::MAP_PX,
        ),
        None => {
            let mut sc = crate::render::Scene::with_focus(world, &focus);
            sc.set_title(&title);
            sc
        }
    };
    for (k, refp) in r.references.iter().enumerate().rev().skip(1) {
        sc.path(
            refp,
            &format!("earlier plan {}", k + 1),
            "#90a4ae",
            0.1,
            true,
        );
    }
    sc.trajectory(&traj, world.spec.ego.max_speed, "driven trajectory");
    if let Some(plan) = &r.last_plan {
        crate::render::plan::draw_paths(&mut sc, plan);
    }
    let marks: Vec<IncidentMark> = s
        .incidents
        .iter()
        .map(|i| {
            // the recorded state nearest the incident gives the heading
            let near = std::iter::once(&r.start)
                .chain(&r.ticks)
                .min_by(|a, b| (a.t - i.time).abs().total_cmp(&(b.t - i.time).abs()));
            let heading = near.map_or(world.spec.start.heading, |t| t.heading);
            let fp = footprint(world, i.x, i.y, heading);
            IncidentMark {
                footprint: fp,
                contact: contact_point(world, &fp, &i.obstacle, i.time),
                text: format!("{} {} t={:.1}s", i.kind.name(), i.obstacle, i.time),
            }
        })
        .collect();
    if !marks.is_empty() {
        sc.incidents(
            &marks,
            "incident (ego at impact, ✕ contact)",
            crate::render::INCIDENT_RED,
        );
    }
    sc
}

#[cfg(test)]
mod tests {
    use super::cell;

    #[test]
    fn cells_that_round_to_zero_have_no_sign() {
        for v in [0.0, -0.0, -1e-9, -4.9e-7, 4.9e-7] {
            assert_eq!(cell(v), "0.000000", "{v:e}");
        }
        assert_eq!(cell(-6e-7), "-0.000001");
        assert_eq!(cell(-1.5), "-1.500000");
        assert_eq!(cell(f64::NAN), "");
        assert_eq!(cell(f64::INFINITY), "-1");
    }
}
