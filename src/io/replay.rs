//! The replay page: one self-contained HTML file (`replay.html`, written next to the other
//! episode outputs by `prrtc run --out DIR`) that animates an episode over its scene.
//!
//! The page holds the episode picture ([`super::output::scene`], drawn without the moving
//! obstacles, which the script draws at their current position only, and with the ego's
//! position at each replan marked) as inline SVG, the time plots of speed, steering and
//! cross-track error with the replans marked ([`super::replay_plots`]) as inline SVG, the
//! trajectory (the start row at t = 0, then one row per tick: the columns of
//! `trajectory.csv` that matter for watching), the plans and the shapes of moving or
//! late-appearing obstacles at every row as inline JSON, and a small script
//! (`replay.js`, style `replay.css`, both included at compile time) with play/pause, a time
//! slider, a playback-speed choice, click/drag seeking on the plots and a read-out of time,
//! speed, steering, cross-track error, clearance and the plan being driven. It needs no
//! network and no other file: open it in any browser; it fits a 1400 × 900 window.
//!
//! `replay.html?t=12.5` opens at the row whose time is nearest to 12.5 s (row k is at
//! t = k·dt, so exactly 12.5 s).
//!
//! The script draws into the scene's `<g id="map">` group, whose coordinates are world metres
//! relative to the lower-left corner of the world bounds (see [`crate::render`]).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::atomic::{OutputError, create_dir, write_atomic};
use super::replay_plots::{REPLAN_FAILED, REPLAN_SOLVED, plots_svg};
use crate::episode::EpisodeResult;
use crate::geometry::{P, Shape};
use crate::world::{Motion, World};

/// Rounds to millimetres for the inline data (−0 becomes 0: no "-0.0" in the page).
fn mm(v: f64) -> f64 {
    if v.is_finite() {
        (v * 1000.0).round() / 1000.0 + 0.0
    } else {
        -1.0
    }
}

/// A shape as JSON, relative to `origin`: `{"c":[x,y,r]}` or `{"p":[[x,y],...]}`.
fn shape_json(s: &Shape, ox: f64, oy: f64) -> serde_json::Value {
    match s {
        Shape::Circle { center, radius } => {
            serde_json::json!({ "c": [mm(center.x - ox), mm(center.y - oy), mm(*radius)] })
        }
        Shape::Polygon(pts) => serde_json::json!({
            "p": pts.iter().map(|p| [mm(p.x - ox), mm(p.y - oy)]).collect::<Vec<_>>()
        }),
    }
}

/// The inline data of the page: ego dimensions, ticks and dynamic obstacles.
/// `px_per_m` is the scene's scale [px/m] (the script sizes its labels with it).
pub fn replay_data(world: &World, r: &EpisodeResult, px_per_m: f64) -> serde_json::Value {
    let b = &world.spec.bounds;
    let (ox, oy) = b.min;
    let v = &world.spec.ego;
    // the start row first: row k is at t = k·dt
    let rows = || std::iter::once(&r.start).chain(&r.ticks);
    let ticks: Vec<[f64; 8]> = rows()
        .map(|t| {
            [
                mm(t.t),
                mm(t.x - ox),
                mm(t.y - oy),
                mm(t.heading),
                mm(t.speed),
                mm(t.steer),
                mm(t.cross_track_error),
                mm(t.clearance),
            ]
        })
        .collect();
    let start = &world.spec.start;
    // obstacles whose shape changes over time: moving ones and those that appear later
    let dynamic: Vec<serde_json::Value> = world
        .spec
        .obstacles
        .iter()
        .enumerate()
        .filter(|(_, o)| {
            o.motion != Motion::Static || o.appear_at.is_some() || o.vanish_at.is_some()
        })
        .map(|(i, o)| {
            let frames: Vec<serde_json::Value> = rows()
                .map(|t| {
                    world
                        .obstacle_shape_at(i, t.t)
                        .map_or(serde_json::Value::Null, |s| shape_json(&s, ox, oy))
                })
                .collect();
            serde_json::json!({
                "name": o.name,
                "kind": o.kind.name(),
                "moving": o.motion != Motion::Static,
                "frames": frames,
            })
        })
        .collect();
    let s = &r.summary;
    serde_json::json!({
        "world": world.name,
        "planner": s.planner,
        "seed": s.seed,
        "outcome": s.outcome.name(),
        "dt": world.spec.sim.dt,
        "px_per_m": px_per_m,
        "vmax": v.max_speed,
        "ego": {
            "length": v.length,
            "width": v.width,
            "rear_overhang": v.rear_overhang(),
        },
        "start": [mm(start.x - ox), mm(start.y - oy), mm(start.heading)],
        "columns": ["t", "x", "y", "heading", "speed", "steer", "cross_track_error", "clearance"],
        "ticks": ticks,
        "dynamic": dynamic,
        "plans": r.plans.iter().map(|p| serde_json::json!({
            "t": mm(p.time), "status": p.status, "cause": p.cause,
        })).collect::<Vec<_>>(),
        "incidents": s.incidents.iter().map(|i| serde_json::json!({
            "t": mm(i.time), "x": mm(i.x - ox), "y": mm(i.y - oy),
            "kind": i.kind.name(),
            "label": format!("{} {}", i.kind.name(), i.obstacle),
        })).collect::<Vec<_>>(),
    })
}

/// The page's style sheet.
const STYLE: &str = include_str!("replay.css");

/// The page's script.
const SCRIPT: &str = include_str!("replay.js");

/// The world without its moving obstacles: the page's static picture (the script draws
/// them at their current position; obstacles that only appear later stay, faded).
fn still_world(world: &World) -> World {
    let mut w = world.clone();
    w.spec.obstacles.retain(|o| o.motion == Motion::Static);
    w
}

/// The row (start row first) whose time is nearest to `t` [s].
fn row_at(r: &EpisodeResult, t: f64) -> &crate::episode::Tick {
    std::iter::once(&r.start)
        .chain(&r.ticks)
        .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()))
        .unwrap_or(&r.start)
}

/// The page's scene: the episode picture of the world without its moving obstacles, with
/// the ego's position at each replan (every plan after the first) marked.
pub fn replay_scene(world: &World, r: &EpisodeResult) -> crate::render::Scene {
    let mut sc = super::output::scene(&still_world(world), r);
    for (solved, label, colour) in [
        (true, "replan (ego position)", REPLAN_SOLVED),
        (false, "failed replan (ego position)", REPLAN_FAILED),
    ] {
        let pts: Vec<P> = r
            .plans
            .iter()
            .skip(1)
            .filter(|p| (p.status == "solved") == solved)
            .map(|p| {
                let row = row_at(r, p.time);
                P::new(row.x, row.y)
            })
            .collect();
        if !pts.is_empty() {
            sc.points(&pts, label, colour, 0.6);
        }
    }
    sc
}

/// The key to what the script draws (the scene's own legend explains the rest).
const KEY: &str = "<ul id=\"key\">\
<li><span style=\"background:#43a047\"></span>ego footprint now (white dot: front)</li>\
<li><span style=\"background:#6a1b9a;height:3px\"></span>driven so far</li>\
<li><span style=\"background:#ff7043\"></span>moving or late-appearing obstacle now</li>\
<li><span style=\"border-top:2px dashed #bf360c;height:0\"></span>moving obstacle's track</li>\
<li><span style=\"background:#0277bd;width:3px;margin:0 15px 0 4px\"></span>replan on the plots \
(failed: pink, dashed); a dot on the scene where the ego was</li>\
<li><span style=\"border-left:2px dashed #d50000;width:0;margin:0 16px 0 4px\"></span>incident</li>\
</ul>\n";

/// The self-contained replay page of an episode.
pub fn replay_html(world: &World, r: &EpisodeResult) -> String {
    let scene = replay_scene(world, r);
    let svg = scene.to_svg();
    let plots = plots_svg(r, world.spec.ego.max_speed);
    let data = replay_data(world, r, scene.px_per_m()).to_string();
    // no markup can start inside the inline data ("</script>", "<!--<script>" would end or
    // re-open the element): `<`, `>` and `&` occur only in JSON strings, where their \u
    // escapes mean the same
    let data = data
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026");
    let s = &r.summary;
    let title = crate::render::escape(&format!(
        "prrtc replay — {} ({} seed {}): {}",
        s.world,
        s.planner,
        s.seed,
        s.outcome.name()
    ));
    let mut out = String::with_capacity(svg.len() + plots.len() + data.len() + 16384);
    let _ = write!(
        out,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{title}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <div id=\"main\">\n<div id=\"scene\">\n{svg}</div>\n<div id=\"panel\">\n\
         <h1>{title}</h1>\n<div id=\"controls\">\n\
         <button id=\"play\" type=\"button\">Play</button>\n\
         <label>speed <select id=\"rate\"><option value=\"0.5\">0.5×</option>\
         <option value=\"1\" selected>1×</option><option value=\"2\">2×</option>\
         <option value=\"4\">4×</option></select></label>\n</div>\n\
         <input id=\"time\" type=\"range\" min=\"0\" max=\"0\" step=\"1\" value=\"0\" aria-label=\"time\">\n\
         <pre id=\"readout\"></pre>\n{KEY}<pre id=\"replans\"></pre>\n\
         <p id=\"help\">Space: play/pause, ←/→: step one tick; click or drag on the plots \
         to seek. Append <code>?t=12.5</code> to the address to open at t = 12.5 s.</p>\n\
         </div>\n</div>\n<div id=\"plots\">\n{plots}</div>\n\
         <script type=\"application/json\" id=\"replay-data\">{data}</script>\n\
         <script>{SCRIPT}</script>\n</body>\n</html>\n"
    );
    out
}

/// Writes `dir/replay.html` atomically and returns its path.
pub fn write_replay(dir: &Path, world: &World, r: &EpisodeResult) -> Result<PathBuf, OutputError> {
    create_dir(dir)?;
    let path = dir.join("replay.html");
    write_atomic(&path, replay_html(world, r).as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::episode::{EpisodeConfig, run_episode};
    use crate::io::replay_plots;

    const WORLD: &str = r#"(
        name: "replay_test",
        bounds: (min: (0.0, -10.0), max: (60.0, 10.0)),
        roads: [Rect(min: (0.0, -5.0), max: (60.0, 5.0))],
        start: (x: 4.0, y: -2.5, heading: 0.0),
        destination: (x: 30.0, y: -2.5, heading: 0.0),
        obstacles: [
            (name: "oncoming", kind: Vehicle(length: 4.5, width: 1.8),
             motion: Route(waypoints: [(58.0, 2.5), (2.0, 2.5)], speed: 2.0)),
            (name: "late_hole", kind: Pothole(Circle(radius: 0.5)), pose: (x: 50.0, y: -2.5),
             appear_at: 1.0),
        ],
    )"#;

    /// The inline JSON data of a page.
    fn data_of(html: &str) -> serde_json::Value {
        let start = html.find("id=\"replay-data\">").unwrap() + "id=\"replay-data\">".len();
        let end = start + html[start..].find("</script>").unwrap();
        serde_json::from_str(&html[start..end]).unwrap()
    }

    /// The inline scene picture of a page (the static layer).
    fn scene_of(html: &str) -> &str {
        let start = html.find("<div id=\"scene\">").unwrap();
        let end = start + html[start..].find("</svg>").unwrap();
        &html[start..end]
    }

    /// The inline time plots of a page.
    fn plots_of(html: &str) -> &str {
        let start = html.find("<svg id=\"plots-svg\"").unwrap();
        let end = start + html[start..].find("</svg>").unwrap();
        &html[start..end]
    }

    /// The value of attribute `name` in the first element of `text` that has it after `at`.
    fn attr<'a>(text: &'a str, at: &str, name: &str) -> &'a str {
        let i = text.find(at).unwrap();
        let key = format!(" {name}=\"");
        let j = i + text[i..].find(&key).unwrap() + key.len();
        &text[j..j + text[j..].find('"').unwrap()]
    }

    #[test]
    fn inline_values_that_round_to_zero_have_no_sign() {
        for v in [-0.0, -0.0004, 0.0004] {
            assert_eq!(mm(v).to_bits(), 0.0f64.to_bits(), "{v}");
        }
        assert_eq!(mm(-0.0006), -0.001);
        assert_eq!(serde_json::json!([mm(-0.0001)]).to_string(), "[0.0]");
    }

    #[test]
    fn the_page_holds_the_scene_the_data_and_the_controls() {
        let w = World::from_ron_str(WORLD).unwrap();
        let r = run_episode(&w, &EpisodeConfig::from_world(&w));
        assert!(!r.ticks.is_empty());
        let html = replay_html(&w, &r);
        assert!(html.starts_with("<!DOCTYPE html>"));
        // the scene, inline
        assert!(html.contains("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert!(html.contains("<g id=\"map\""));
        // the controls, the read-out, the plots
        for id in [
            "id=\"play\"",
            "id=\"time\"",
            "id=\"rate\"",
            "id=\"readout\"",
            "id=\"plots-svg\"",
            "id=\"plot-cursor\"",
            "id=\"replans\"",
        ] {
            assert!(html.contains(id), "missing {id}");
        }
        assert!(html.contains("requestAnimationFrame"));
        // one offline file: no external resources, the script and style inline
        for external in [
            "src=\"http",
            "href=\"http",
            "<script src",
            "<link",
            "url(http",
        ] {
            assert!(!html.contains(external), "{external}");
        }
        assert!(html.contains("function tickAt"));
        assert!(html.contains("#plots svg"));
        // the data: the start row and every tick, both dynamic obstacles with one frame per row
        let d = data_of(&html);
        let ticks = d["ticks"].as_array().unwrap();
        assert_eq!(ticks.len(), r.ticks.len() + 1);
        assert_eq!(ticks[0][0].as_f64().unwrap(), 0.0);
        assert!((ticks[0][1].as_f64().unwrap() - 4.0).abs() < 2e-3);
        let last = ticks.last().unwrap();
        let t = r.ticks.last().unwrap();
        assert!((last[1].as_f64().unwrap() - (t.x - 0.0)).abs() < 2e-3);
        assert!((last[2].as_f64().unwrap() - (t.y + 10.0)).abs() < 2e-3);
        let dynamic = d["dynamic"].as_array().unwrap();
        assert_eq!(dynamic.len(), 2);
        for o in dynamic {
            assert_eq!(o["frames"].as_array().unwrap().len(), ticks.len());
        }
        assert_eq!(dynamic[0]["moving"], true);
        assert_eq!(dynamic[1]["moving"], false);
        // the late pothole is absent before t = 1 s and present after
        let hole = &dynamic[1]["frames"];
        assert!(hole[0].is_null());
        assert!(hole[ticks.len() - 1]["c"].is_array());
        assert_eq!(d["outcome"], r.summary.outcome.name());
        assert_eq!(d["plans"].as_array().unwrap().len(), r.plans.len());
    }

    /// `?t=12.5` used to show 12.6 s: the rows began at the first tick (t = dt), so row
    /// round(t / dt) was one tick late. Row k is now at t = k·dt and the script looks the
    /// time up among the rows' times.
    #[test]
    fn row_k_is_at_k_dt_so_seeking_lands_on_the_time_asked() {
        let w = World::from_ron_str(WORLD).unwrap();
        let r = run_episode(&w, &EpisodeConfig::from_world(&w));
        let d = data_of(&replay_html(&w, &r));
        let dt = d["dt"].as_f64().unwrap();
        let times: Vec<f64> = d["ticks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|row| row[0].as_f64().unwrap())
            .collect();
        assert!(times.len() > 60, "{} rows", times.len());
        for (k, t) in times.iter().enumerate() {
            assert!((t - k as f64 * dt).abs() < 1e-6, "row {k} at {t} s");
        }
        // the row the page opens at for ?t=5.5 (Math.round(5.5 / dt), as the nearest time)
        let k = (5.5 / dt).round() as usize;
        assert_eq!(times[k], 5.5);
        // and the plot cursor maps that time to x = x0 + t / t1 · (x1 − x0)
        let plots = replay_plots::plots_svg(&r, w.spec.ego.max_speed);
        let t1: f64 = attr(&plots, "<svg", "data-t1").parse().unwrap();
        assert!((t1 - times[times.len() - 1]).abs() < 1e-6);
    }

    #[test]
    fn moving_obstacles_are_not_drawn_at_t0_in_the_static_scene() {
        let w = World::from_ron_str(WORLD).unwrap();
        let r = run_episode(&w, &EpisodeConfig::from_world(&w));
        let html = replay_html(&w, &r);
        let scene = scene_of(&html);
        // the episode picture draws the moving car at t = 0 (with its motion); the page's
        // static layer does not: the script draws it at the current time only
        let picture = super::super::output::scene(&w, &r).to_svg();
        assert!(picture.contains("<title>oncoming</title>"));
        assert!(
            !scene.contains("oncoming"),
            "the moving car is in the static layer"
        );
        assert!(
            scene.contains("<title>late_hole</title>"),
            "static obstacles stay"
        );
        assert_eq!(
            scene.matches("class=\"obstacle ").count() + 1,
            picture.matches("class=\"obstacle ").count()
        );
    }

    #[test]
    fn the_plots_hold_speed_steering_and_cross_track_error_with_the_replans_marked() {
        let w = World::from_ron_str(WORLD).unwrap();
        let mut r = run_episode(&w, &EpisodeConfig::from_world(&w));
        let rows = r.ticks.len() + 1;
        // two replans after the first plan: one solved (caused by a markup-looking name), one
        // failed retry
        let mut replan = r.plans[0].clone();
        replan.time = 2.0;
        replan.cause = "<b>oncoming</b>".into();
        let mut failed = replan.clone();
        failed.time = 3.0;
        failed.status = "no_path".into();
        failed.cause = String::new();
        r.plans.truncate(1);
        r.plans.extend([replan, failed]);
        let html = replay_html(&w, &r);
        let plots = plots_of(&html);
        // three series, one point per row
        assert_eq!(plots.matches("class=\"plot-series\"").count(), 3);
        for id in ["plot-speed", "plot-steer", "plot-xte"] {
            let panel = &plots[plots.find(&format!("id=\"{id}\"")).unwrap()..];
            let d = attr(panel, "class=\"plot-series\"", "d");
            assert_eq!(d.split(' ').count(), 2 * rows, "{id}");
        }
        // the replans, at x = x0 + t / t1 · (x1 − x0), the first plan unmarked
        let num = |at: &str, name: &str| attr(plots, at, name).parse::<f64>().unwrap();
        let (x0, x1, t1) = (
            num("<svg", "data-x0"),
            num("<svg", "data-x1"),
            num("<svg", "data-t1"),
        );
        assert_eq!(plots.matches("class=\"replan-mark").count(), 2);
        let solved = attr(plots, "class=\"replan-mark solved\"", "d");
        let x: f64 = solved[1..solved.find(' ').unwrap()].parse().unwrap();
        assert!((x - (x0 + 2.0 / t1 * (x1 - x0))).abs() < 0.01, "{x}");
        assert!(plots.contains("class=\"replan-mark failed\" data-plan=\"2\" data-t=\"3\""));
        // names stay text
        assert!(plots.contains("caused by &lt;b&gt;oncoming&lt;/b&gt;"));
        assert!(!html.contains("<b>oncoming"));
        // and on the scene, a dot at the ego's position for each
        let scene = scene_of(&html);
        assert!(scene.contains("replan (ego position)"));
        assert!(scene.contains("failed replan (ego position)"));
        let d = data_of(&html);
        assert_eq!(d["plans"][1]["cause"], "<b>oncoming</b>");
    }

    #[test]
    fn write_replay_creates_the_file() {
        let w = World::from_ron_str(WORLD).unwrap();
        let r = run_episode(&w, &EpisodeConfig::from_world(&w));
        let dir = std::env::temp_dir().join(format!("prrtc-replay-{}", std::process::id()));
        let p = write_replay(&dir, &w, &r).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains("prrtc replay — replay_test"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
