//! The world base layer at time 0, one function per layer in drawing order: bounds, roads,
//! curbs, obstacle motion, (the obstacle layers from `obstacles.rs`), the ego at the start
//! and the destination. Uses `mod.rs`, `style.rs`, `draw.rs`, `legend.rs`, `lanes.rs` and
//! `obstacles.rs`.

use std::fmt::Write as _;

use super::Scene;
use super::draw::{arrow_head, ok};
use super::obstacles::start_shapes;
use super::style::Swatch;
use super::style::{DEST_COLOUR, EGO_FILL, LABEL_PX, escape, num};
use crate::geometry::{self, P, Shape};
use crate::world::{Motion, World, WorldSpec};

impl Scene {
    /// Draws the base layer of `world` into `self.base` and adds its legend rows, layer by
    /// layer in drawing order.
    pub(super) fn draw_base(&mut self, world: &World) {
        let spec = &world.spec;
        let shapes = start_shapes(world);
        let mut g = String::new();
        g.push_str(&self.base_bounds());
        g.push_str(&self.base_roads(world));
        g.push_str(&self.base_lanes(world));
        g.push_str(&self.base_curbs(world));
        g.push_str(&self.base_motion(spec));
        g.push_str(&self.base_obstacles(spec, &shapes));
        g.push_str(&self.base_outline_points(spec, &shapes));
        g.push_str(&self.base_ego(spec));
        g.push_str(&self.base_destination(spec));
        g.push_str(&self.base_labels(spec, &shapes));
        self.base = g;
    }

    /// The world bounds: a light rectangle with a grey border.
    fn base_bounds(&self) -> String {
        let mut g = String::new();
        let (w, h) = self.size;
        let _ = writeln!(
            g,
            "<g id=\"bounds\"><rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#eef1e6\" \
             stroke=\"#666666\" stroke-width=\"{}\"/></g>",
            num(w),
            num(h),
            num(self.lw(0.05, 1.0))
        );
        g
    }

    /// The road polygons (grey).
    fn base_roads(&mut self, world: &World) -> String {
        let mut g = String::new();
        g.push_str("<g id=\"roads\" fill=\"#c4c4c4\" stroke=\"none\">\n");
        for r in &world.road_polygons {
            g.push_str(&self.shape_el(&Shape::Polygon(r.clone()), "", ""));
        }
        g.push_str("</g>\n");
        if !world.road_polygons.is_empty() {
            self.add_legend(
                "road",
                Swatch::Fill {
                    fill: "#c4c4c4".into(),
                    stroke: "none".into(),
                    dashed: false,
                    opacity: 1.0,
                },
            );
        }
        g
    }

    /// The curbs (dark lines), one `<path>` for all.
    fn base_curbs(&mut self, world: &World) -> String {
        let mut g = String::new();
        let curb_w = self.lw(0.15, 1.5);
        let mut d = String::new();
        for (a, b) in &world.curbs {
            if ok(a) && ok(b) {
                let _ = write!(d, "M{}L{}", self.xy(a), self.xy(b));
            }
        }
        let _ = writeln!(
            g,
            "<g id=\"curbs\"><path d=\"{d}\" fill=\"none\" stroke=\"#333333\" \
             stroke-width=\"{}\" stroke-linecap=\"round\"/></g>",
            num(curb_w)
        );
        if !world.curbs.is_empty() {
            self.add_legend(
                "curb",
                Swatch::Line {
                    colour: "#333333".into(),
                    width_px: 2.0,
                    dashed: false,
                },
            );
        }
        g
    }

    /// Where moving obstacles go (dashed lines over the time limit, at most 120 s).
    fn base_motion(&mut self, spec: &WorldSpec) -> String {
        let mut g = String::new();
        let horizon = if spec.sim.time_limit.is_finite() && spec.sim.time_limit > 0.0 {
            spec.sim.time_limit.min(120.0)
        } else {
            60.0
        };
        let mut motion = String::new();
        let mut any_motion = false;
        for o in &spec.obstacles {
            if matches!(o.motion, Motion::Static) {
                continue;
            }
            let t0 = o.appear_at.unwrap_or(0.0).max(0.0);
            let n = 200;
            let pts: Vec<P> = (0..=n)
                .map(|k| {
                    let p = o.pose_at(t0 + horizon * k as f64 / n as f64);
                    P::new(p.x, p.y)
                })
                .collect();
            motion.push_str(&format!(
                "<path d=\"{}\"><title>{} motion</title></path>\n",
                self.polyline_d(&pts, false),
                escape(&o.name)
            ));
            any_motion = true;
        }
        let mw = self.lw(0.08, 1.0);
        let _ = writeln!(
            g,
            "<g id=\"obstacle-motion\" fill=\"none\" stroke=\"#5a5a9a\" stroke-width=\"{}\" \
             stroke-opacity=\"0.7\"{}>\n{motion}</g>",
            num(mw),
            self.dash(mw)
        );
        if any_motion {
            self.add_legend(
                &format!("obstacle motion (next {} s)", num(horizon)),
                Swatch::Line {
                    colour: "#5a5a9a".into(),
                    width_px: 1.0,
                    dashed: true,
                },
            );
        }
        g
    }

    /// The ego footprint at the start, with a front triangle and a rear axle dot.
    fn base_ego(&mut self, spec: &WorldSpec) -> String {
        let mut g = String::new();
        let ow = self.lw(0.05, 1.0);
        let st = spec.start;
        let corners = spec.ego.footprint_corners(st.x, st.y, st.heading);
        let corners: Vec<P> = corners.iter().map(|&(x, y)| P::new(x, y)).collect();
        let mut ego = self.shape_el(
            &Shape::Polygon(corners.clone()),
            &format!(
                " fill=\"{EGO_FILL}\" fill-opacity=\"0.75\" stroke=\"#145214\" stroke-width=\"{}\"",
                num(ow)
            ),
            "<title>ego at start</title>",
        );
        // front triangle
        if corners.len() == 4 {
            let fr = corners[2];
            let fl = corners[3];
            let mid_r = P::from((corners[1].coords + fr.coords) / 2.0);
            let mid_l = P::from((corners[0].coords + fl.coords) / 2.0);
            let nose = P::from((fr.coords + fl.coords) / 2.0);
            let a = P::from((mid_r.coords + fr.coords) / 2.0);
            let b = P::from((mid_l.coords + fl.coords) / 2.0);
            ego.push_str(&self.shape_el(
                &Shape::Polygon(vec![a, nose, b]),
                " fill=\"#ffffff\" fill-opacity=\"0.8\"",
                "",
            ));
        }
        let rear = P::new(st.x, st.y);
        if ok(&rear) {
            let (x, y) = self.rel(&rear);
            let _ = writeln!(
                ego,
                "<circle cx=\"{x}\" cy=\"{y}\" r=\"{}\" fill=\"#145214\"/>",
                num(self.lw(0.15, 2.0))
            );
        }
        let (lo, hi) = geometry::aabb_of(&corners);
        let right = P::new(hi.x, (lo.y + hi.y) / 2.0);
        ego.push_str(&self.text(&right, 4.0, 4.0, LABEL_PX, "#145214", "start"));
        let _ = writeln!(g, "<g id=\"ego-start\">\n{ego}</g>");
        self.add_legend(
            "ego at start (rear axle dot)",
            Swatch::Fill {
                fill: EGO_FILL.into(),
                stroke: "#145214".into(),
                dashed: false,
                opacity: 0.75,
            },
        );
        g
    }

    /// The destination: a cross, its dashed tolerance circle and its heading arrow if any.
    fn base_destination(&mut self, spec: &WorldSpec) -> String {
        let mut g = String::new();
        let dst = spec.destination;
        let dp = P::new(dst.x, dst.y);
        let mut dg = String::new();
        if ok(&dp) {
            let (x, y) = self.rel(&dp);
            let tol = if dst.tolerance.is_finite() && dst.tolerance > 0.0 {
                dst.tolerance
            } else {
                0.0
            };
            let dw = self.lw(0.08, 1.5);
            let _ = writeln!(
                dg,
                "<circle cx=\"{x}\" cy=\"{y}\" r=\"{}\" fill=\"{DEST_COLOUR}\" fill-opacity=\"0.12\" \
                 stroke=\"{DEST_COLOUR}\" stroke-width=\"{}\"{}><title>destination tolerance {} m</title></circle>",
                num(tol),
                num(dw),
                self.dash(dw),
                num(tol)
            );
            let c = self.lw(0.4, 5.0);
            let _ = writeln!(
                dg,
                "<path d=\"M{} {}L{} {}M{} {}L{} {}\" stroke=\"{DEST_COLOUR}\" stroke-width=\"{}\"/>",
                num(dp.x - self.origin.x - c),
                num(dp.y - self.origin.y - c),
                num(dp.x - self.origin.x + c),
                num(dp.y - self.origin.y + c),
                num(dp.x - self.origin.x - c),
                num(dp.y - self.origin.y + c),
                num(dp.x - self.origin.x + c),
                num(dp.y - self.origin.y - c),
                num(dw)
            );
            if let Some(hd) = dst.heading.filter(|h| h.is_finite()) {
                let len = self.lw(tol.max(1.0), 12.0);
                let tip = P::new(dp.x + len * hd.cos(), dp.y + len * hd.sin());
                let _ = writeln!(
                    dg,
                    "<path d=\"M{}L{}\" stroke=\"{DEST_COLOUR}\" stroke-width=\"{}\"/>",
                    self.xy(&dp),
                    self.xy(&tip),
                    num(dw)
                );
                dg.push_str(&self.shape_el(
                    &Shape::Polygon(arrow_head(tip, hd, self.lw(0.5, 6.0))),
                    &format!(" fill=\"{DEST_COLOUR}\""),
                    "",
                ));
            }
            let top = P::new(dp.x, dp.y + tol);
            dg.push_str(&self.text_anchored(
                &top,
                0.0,
                -4.0,
                LABEL_PX,
                DEST_COLOUR,
                "destination",
                "middle",
            ));
        }
        let _ = writeln!(g, "<g id=\"destination\">\n{dg}</g>");
        self.add_legend(
            &format!("destination (tolerance {} m)", num(dst.tolerance)),
            Swatch::Ring {
                colour: DEST_COLOUR.into(),
                dashed: true,
            },
        );
        g
    }
}
