//! A layered, to-scale SVG renderer for worlds, trees, paths and trajectories.
//!
//! The renderer knows only plain geometry ([`P`] points in world metres), so any module can
//! feed it: build a [`Scene`] from a [`World`] (the base layer: bounds, roads, curbs,
//! obstacles, outline points, ego start, destination, legend and scale bar), append layers
//! in drawing order, then call [`Scene::to_svg`] or [`Scene::write`].
//!
//! The picture is drawn to scale: a world length of `d` metres is `d × px_per_m()` pixels in
//! the SVG, the world's y axis points up (the map group flips y in its transform), and the
//! longer side of the world bounds is [`MAP_PX`] pixels long.
//!
//! ```no_run
//! use prrtc::geometry::P;
//! let world = prrtc::world::World::load("worlds/one_lane_left_turn.ron").unwrap();
//! let mut scene = prrtc::render::Scene::new(&world);
//! scene.path(&[P::new(2.0, -24.0), P::new(-24.0, 2.0)], "straight line", "#e0218a", 0.1, true);
//! scene.write(std::path::Path::new("/tmp/scene.svg")).unwrap();
//! ```
//!
//! Coordinates are written relative to the lower-left corner of the world bounds with
//! millimetre precision, so worlds far from the origin keep their precision. Non-finite
//! points are skipped (a polyline is split at them), so no valid input panics.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::geometry::{self, P, Shape};
use crate::world::{Motion, ObstacleKind, World};

/// Length of the longer side of the world bounds in the picture [px].
pub const MAP_PX: f64 = 900.0;

/// Margin around the map [px].
const MARGIN: f64 = 20.0;
/// Space above the map for the title [px].
const TITLE_H: f64 = 44.0;
/// Space below the map for the scale bar [px].
const BOTTOM_H: f64 = 50.0;
/// Width of the legend panel right of the map [px].
const LEGEND_W: f64 = 250.0;
/// Height of one legend row [px].
const LEGEND_ROW: f64 = 20.0;
/// Font size of map labels [px].
const LABEL_PX: f64 = 10.0;

/// Colour of vehicle obstacles.
const VEHICLE_FILL: &str = "#3b6fd6";
/// Colour of block obstacles.
const BLOCK_FILL: &str = "#8b5a2b";
/// Colour of pothole obstacles.
const POTHOLE_FILL: &str = "#2b2b2b";
/// Colour of obstacle outline points.
const OUTLINE_RED: &str = "#e02020";
/// Colour of the ego vehicle.
const EGO_FILL: &str = "#2ca02c";
/// Colour of the destination marker.
const DEST_COLOUR: &str = "#d62728";

/// How a legend entry's swatch looks.
#[derive(Debug, Clone)]
enum Swatch {
    /// A filled box.
    Fill {
        fill: String,
        stroke: String,
        dashed: bool,
        opacity: f64,
    },
    /// A line of the given pixel width.
    Line {
        colour: String,
        width_px: f64,
        dashed: bool,
    },
    /// A filled dot.
    Dot { colour: String },
    /// A circle outline.
    Ring { colour: String, dashed: bool },
    /// An X.
    Cross { colour: String },
    /// An outlined box.
    Box { colour: String },
    /// A speed colour bar from 0 to `vmax` [m/s].
    Ramp { vmax: f64 },
}

#[derive(Debug, Clone)]
struct LegendEntry {
    label: String,
    swatch: Swatch,
}

#[derive(Debug, Clone)]
struct Layer {
    id: String,
    body: String,
}

/// A picture being built: the base layer from a [`World`] plus layers appended in drawing
/// order. Every layer method appends one `<g id=...>` group and one legend entry.
#[derive(Debug, Clone)]
pub struct Scene {
    /// Lower-left corner of the world bounds [m]; all coordinates are written relative to it.
    origin: P,
    /// World width and height [m].
    size: (f64, f64),
    /// Scale [px/m].
    s: f64,
    title: String,
    base: String,
    layers: Vec<Layer>,
    legend: Vec<LegendEntry>,
}

/// Escapes text for XML character data and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // characters not allowed in XML 1.0
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push('\u{FFFD}'),
            '\u{FFFE}' | '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Speed colour ramp: `f` = 0 (stopped, dark blue) → 0.5 (green) → 1 (full speed, dark
/// red), as `#rrggbb`. `f` is clamped to [0, 1]; NaN maps to 0.
pub fn colour_ramp(f: f64) -> String {
    // a "turbo"-like ramp, readable on grey roads
    const STOPS: [(f64, [f64; 3]); 6] = [
        (0.0, [48.0, 18.0, 59.0]),
        (0.2, [70.0, 134.0, 251.0]),
        (0.4, [26.0, 228.0, 182.0]),
        (0.6, [162.0, 252.0, 60.0]),
        (0.8, [251.0, 128.0, 34.0]),
        (1.0, [122.0, 4.0, 3.0]),
    ];
    let f = if f.is_nan() { 0.0 } else { f.clamp(0.0, 1.0) };
    let mut k = 0;
    while k + 2 < STOPS.len() && f > STOPS[k + 1].0 {
        k += 1;
    }
    let (f0, c0) = STOPS[k];
    let (f1, c1) = STOPS[k + 1];
    let u = ((f - f0) / (f1 - f0)).clamp(0.0, 1.0);
    let ch = |i: usize| (c0[i] + (c1[i] - c0[i]) * u).round().clamp(0.0, 255.0) as u8;
    format!("#{:02x}{:02x}{:02x}", ch(0), ch(1), ch(2))
}

/// Formats a number with at most 3 decimals, without trailing zeros.
fn num(v: f64) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    let mut s = format!("{v:.3}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" { "0".into() } else { s }
}

/// Turns a label into an XML id fragment.
fn slug(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    while out.contains("--") {
        out = out.replace("--", "-");
    }
    let t = out.trim_matches('-');
    let t: String = t.chars().take(40).collect();
    if t.is_empty() { "layer".into() } else { t }
}

/// Whether a point can be drawn.
fn ok(p: &P) -> bool {
    p.x.is_finite() && p.y.is_finite()
}

impl Scene {
    /// The base layer of a world at time 0: bounds, roads (grey), curbs (dark lines),
    /// obstacles by kind (vehicles blue, blocks brown, potholes dark; obstacles that appear
    /// later dashed and faded at their appearance pose, labelled "appears at t s"), their
    /// outline points (red dots at `sensing.outline_spacing`), obstacle motion, the ego
    /// footprint at the start, the destination with its tolerance circle, names, a legend
    /// and a metre scale bar. The title is the world name.
    pub fn new(world: &World) -> Scene {
        let b = &world.spec.bounds;
        let origin = P::new(b.min.0, b.min.1);
        let w = (b.max.0 - b.min.0).abs();
        let h = (b.max.1 - b.min.1).abs();
        let w = if w.is_finite() && w > 1e-6 { w } else { 1.0 };
        let h = if h.is_finite() && h > 1e-6 { h } else { 1.0 };
        let s = MAP_PX / w.max(h);
        let mut scene = Scene {
            origin,
            size: (w, h),
            s,
            title: world.name.clone(),
            base: String::new(),
            layers: Vec::new(),
            legend: Vec::new(),
        };
        scene.draw_base(world);
        scene
    }

    /// Replaces the title (default: the world name).
    pub fn set_title(&mut self, title: &str) {
        self.title = title.to_string();
    }

    /// Scale of the picture [px/m]: a world length of `d` metres is `d × px_per_m()` pixels.
    pub fn px_per_m(&self) -> f64 {
        self.s
    }

    /// Picture width and height [px].
    pub fn size_px(&self) -> (f64, f64) {
        let (mw, mh) = self.map_px();
        let width = MARGIN + mw + MARGIN + LEGEND_W + MARGIN;
        let legend_h = self.legend_height();
        let height = (TITLE_H + mh + BOTTOM_H).max(TITLE_H + legend_h + MARGIN);
        (width.ceil(), height.ceil())
    }

    /// Map width and height [px].
    fn map_px(&self) -> (f64, f64) {
        (self.size.0 * self.s, self.size.1 * self.s)
    }

    /// The transform from world metres (relative to the origin) to pixels, as SVG `matrix`
    /// parameters `(a, b, c, d, e, f)`.
    fn matrix(&self) -> [f64; 6] {
        let (_, mh) = self.map_px();
        [self.s, 0.0, 0.0, -self.s, MARGIN, TITLE_H + mh]
    }

    /// A line width [m] of `m` metres but at least `min_px` pixels.
    fn lw(&self, m: f64, min_px: f64) -> f64 {
        let m = if m.is_finite() && m > 0.0 { m } else { 0.0 };
        m.max(min_px / self.s)
    }

    /// A dash pattern for a line of width `width` [m].
    fn dash(&self, width: f64) -> String {
        let unit = (width * 4.0).max(0.5).max(4.0 / self.s);
        format!(" stroke-dasharray=\"{} {}\"", num(unit), num(unit * 0.7))
    }

    /// Relative coordinates of a world point, `"x,y"` [m].
    fn xy(&self, p: &P) -> String {
        format!("{},{}", num(p.x - self.origin.x), num(p.y - self.origin.y))
    }

    /// Relative coordinates as `x="..." y="..."`-style pair values.
    fn rel(&self, p: &P) -> (String, String) {
        (num(p.x - self.origin.x), num(p.y - self.origin.y))
    }

    /// Path data of a polyline, split at non-finite points.
    fn polyline_d(&self, pts: &[P], closed: bool) -> String {
        let mut d = String::new();
        let mut pen = false;
        let mut n_run = 0;
        for p in pts {
            if !ok(p) {
                if closed && pen && n_run > 2 {
                    d.push('Z');
                }
                pen = false;
                n_run = 0;
                continue;
            }
            d.push(if pen { 'L' } else { 'M' });
            d.push_str(&self.xy(p).replace(',', " "));
            pen = true;
            n_run += 1;
        }
        if closed && pen && n_run > 2 {
            d.push('Z');
        }
        d
    }

    /// A text label at a world point, offset by `(dx, dy)` pixels (y down), in pixels.
    fn text(&self, p: &P, dx: f64, dy: f64, size_px: f64, colour: &str, text: &str) -> String {
        self.text_anchored(p, dx, dy, size_px, colour, text, "start")
    }

    /// [`Self::text`] with an SVG `text-anchor` (`start`, `middle`, `end`).
    #[allow(clippy::too_many_arguments)]
    fn text_anchored(
        &self,
        p: &P,
        dx: f64,
        dy: f64,
        size_px: f64,
        colour: &str,
        text: &str,
        anchor: &str,
    ) -> String {
        if !ok(p) {
            return String::new();
        }
        let (x, y) = self.rel(p);
        let k = 1.0 / self.s;
        format!(
            "<text transform=\"translate({x} {y}) scale({} {})\" x=\"{}\" y=\"{}\" \
             font-size=\"{}\" fill=\"{}\" text-anchor=\"{anchor}\">{}</text>\n",
            k,
            -k,
            num(dx),
            num(dy),
            num(size_px),
            escape(colour),
            escape(text)
        )
    }

    /// SVG element of a shape with the given presentation attributes.
    fn shape_el(&self, shape: &Shape, attrs: &str, inner: &str) -> String {
        match shape {
            Shape::Circle { center, radius } => {
                if !ok(center) || !radius.is_finite() {
                    return String::new();
                }
                let (x, y) = self.rel(center);
                format!(
                    "<circle cx=\"{x}\" cy=\"{y}\" r=\"{}\"{attrs}>{inner}</circle>\n",
                    num(*radius)
                )
            }
            Shape::Polygon(pts) => {
                let pts: Vec<String> = pts.iter().filter(|p| ok(p)).map(|p| self.xy(p)).collect();
                format!(
                    "<polygon points=\"{}\"{attrs}>{inner}</polygon>\n",
                    pts.join(" ")
                )
            }
        }
    }

    fn add_legend(&mut self, label: &str, swatch: Swatch) {
        self.legend.push(LegendEntry {
            label: label.to_string(),
            swatch,
        });
    }

    fn push_layer(&mut self, label: &str, body: String) {
        let id = format!("layer{}-{}", self.layers.len() + 1, slug(label));
        self.layers.push(Layer { id, body });
    }

    /// Obstacle element attributes for a kind: (fill, stroke).
    fn kind_colours(kind: &ObstacleKind) -> (&'static str, &'static str) {
        match kind {
            ObstacleKind::Vehicle { .. } => (VEHICLE_FILL, "#1a3f8a"),
            ObstacleKind::Block(_) => (BLOCK_FILL, "#5a3510"),
            ObstacleKind::Pothole(_) => (POTHOLE_FILL, "#000000"),
        }
    }

    fn draw_base(&mut self, world: &World) {
        let spec = &world.spec;
        let mut g = String::new();
        let (w, h) = self.size;
        // bounds
        let _ = writeln!(
            g,
            "<g id=\"bounds\"><rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#eef1e6\" \
             stroke=\"#666666\" stroke-width=\"{}\"/></g>",
            num(w),
            num(h),
            num(self.lw(0.05, 1.0))
        );
        // roads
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
        // curbs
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
        // obstacle motion (where moving obstacles go)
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
        // obstacles
        let ow = self.lw(0.05, 1.0);
        let mut obs = String::new();
        let mut outline = String::new();
        let mut labels = String::new();
        let mut kinds_seen = [false; 3];
        let mut late_seen = false;
        let spacing = spec.sensing.outline_spacing;
        let dot_r = self.lw((spacing * 0.2).min(0.12), 1.5);
        for (i, o) in spec.obstacles.iter().enumerate() {
            let late = o.appear_at.is_some_and(|a| a > 0.0);
            let shape = match world.obstacle_shape_at(i, 0.0) {
                Some(s) => s,
                None => o.shape_at_pose(&o.pose_at(o.appear_at.unwrap_or(0.0))),
            };
            let (fill, stroke) = Self::kind_colours(&o.kind);
            kinds_seen[match o.kind {
                ObstacleKind::Vehicle { .. } => 0,
                ObstacleKind::Block(_) => 1,
                ObstacleKind::Pothole(_) => 2,
            }] = true;
            let extra = if late {
                late_seen = true;
                format!(" fill-opacity=\"0.25\"{}", self.dash(ow))
            } else {
                String::new()
            };
            let attrs = format!(
                " id=\"obstacle-{i}\" class=\"obstacle {}\" fill=\"{fill}\" stroke=\"{stroke}\" \
                 stroke-width=\"{}\"{extra}",
                o.kind.name(),
                num(ow)
            );
            obs.push_str(&self.shape_el(
                &shape,
                &attrs,
                &format!("<title>{}</title>", escape(&o.name)),
            ));
            // a front mark on vehicles
            if let ObstacleKind::Vehicle { length, .. } = o.kind {
                let pose = o.pose_at(o.appear_at.unwrap_or(0.0));
                let c = P::new(pose.x, pose.y);
                let f = P::new(
                    pose.x + 0.5 * length * pose.heading.cos(),
                    pose.y + 0.5 * length * pose.heading.sin(),
                );
                if ok(&c) && ok(&f) {
                    let _ = writeln!(
                        obs,
                        "<path d=\"M{}L{}\" stroke=\"#ffffff\" stroke-width=\"{}\" \
                         stroke-opacity=\"0.8\"/>",
                        self.xy(&c),
                        self.xy(&f),
                        num(self.lw(0.08, 1.0))
                    );
                }
            }
            // outline points
            for p in shape.outline_points(spacing) {
                if ok(&p) {
                    let (x, y) = self.rel(&p);
                    let _ = writeln!(
                        outline,
                        "<circle cx=\"{x}\" cy=\"{y}\" r=\"{}\"/>",
                        num(dot_r)
                    );
                }
            }
            // name label above the shape's box
            let (lo, hi) = shape.aabb();
            let top = P::new((lo.x + hi.x) / 2.0, hi.y);
            let text = match o.appear_at {
                Some(a) if a > 0.0 => format!("{} (appears at {} s)", o.name, num(a)),
                _ => o.name.clone(),
            };
            labels.push_str(
                &self.text_anchored(&top, 0.0, -4.0, LABEL_PX, "#111111", &text, "middle"),
            );
        }
        let _ = writeln!(g, "<g id=\"obstacles\">\n{obs}</g>");
        let _ = writeln!(
            g,
            "<g id=\"outline-points\" fill=\"{OUTLINE_RED}\" stroke=\"none\">\n{outline}</g>"
        );
        for (k, (name, fill, stroke)) in [
            ("vehicle obstacle", VEHICLE_FILL, "#1a3f8a"),
            ("block obstacle", BLOCK_FILL, "#5a3510"),
            ("pothole", POTHOLE_FILL, "#000000"),
        ]
        .into_iter()
        .enumerate()
        {
            if kinds_seen[k] {
                self.add_legend(
                    name,
                    Swatch::Fill {
                        fill: fill.into(),
                        stroke: stroke.into(),
                        dashed: false,
                        opacity: 1.0,
                    },
                );
            }
        }
        if late_seen {
            self.add_legend(
                "obstacle appearing later",
                Swatch::Fill {
                    fill: "#888888".into(),
                    stroke: "#444444".into(),
                    dashed: true,
                    opacity: 0.25,
                },
            );
        }
        if !spec.obstacles.is_empty() {
            self.add_legend(
                &format!("outline points ({} m)", num(spacing)),
                Swatch::Dot {
                    colour: OUTLINE_RED.into(),
                },
            );
        }
        // ego footprint at the start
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
        // destination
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
        let _ = writeln!(g, "<g id=\"obstacle-labels\">\n{labels}</g>");
        self.base = g;
    }

    /// Search tree drawn as thin lines, one `<path>` for all `edges` (parent, child) [m].
    pub fn tree(&mut self, edges: &[(P, P)], label: &str, color: &str) {
        let mut d = String::new();
        let mut last: Option<P> = None;
        for (a, b) in edges {
            if !ok(a) || !ok(b) {
                continue;
            }
            // continue a chain when the edge starts where the last ended
            if last.is_some_and(|l| l == *a) {
                let _ = write!(d, "L{}", self.xy(b).replace(',', " "));
            } else {
                let _ = write!(
                    d,
                    "M{}L{}",
                    self.xy(a).replace(',', " "),
                    self.xy(b).replace(',', " ")
                );
            }
            last = Some(*b);
        }
        let w = self.lw(0.03, 0.6);
        let body = format!(
            "<path d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" \
             stroke-opacity=\"0.75\" stroke-linecap=\"round\" stroke-linejoin=\"round\"/>\n",
            escape(color),
            num(w)
        );
        self.push_layer(label, body);
        self.add_legend(
            label,
            Swatch::Line {
                colour: color.into(),
                width_px: 1.0,
                dashed: false,
            },
        );
    }

    /// A polyline through `pts` [m] of width `width_m` [m] (at least 1 px), optionally
    /// dashed. Non-finite points split the line.
    pub fn path(&mut self, pts: &[P], label: &str, color: &str, width_m: f64, dashed: bool) {
        let w = self.lw(width_m, 1.0);
        let body = format!(
            "<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" \
             stroke-linecap=\"round\" stroke-linejoin=\"round\"{}/>\n",
            self.polyline_d(pts, false),
            escape(color),
            num(w),
            if dashed { self.dash(w) } else { String::new() }
        );
        self.push_layer(label, body);
        self.add_legend(
            label,
            Swatch::Line {
                colour: color.into(),
                width_px: (w * self.s).clamp(1.0, 6.0),
                dashed,
            },
        );
    }

    /// Filled dots of radius `radius_m` [m] (at least 1.5 px) at `pts` [m], e.g. points of
    /// interest or intermediate goals.
    pub fn points(&mut self, pts: &[P], label: &str, color: &str, radius_m: f64) {
        let r = self.lw(radius_m, 1.5);
        let mut body = format!("<g fill=\"{}\" stroke=\"none\">\n", escape(color));
        for p in pts.iter().filter(|p| ok(p)) {
            let (x, y) = self.rel(p);
            let _ = writeln!(body, "<circle cx=\"{x}\" cy=\"{y}\" r=\"{}\"/>", num(r));
        }
        body.push_str("</g>\n");
        self.push_layer(label, body);
        self.add_legend(
            label,
            Swatch::Dot {
                colour: color.into(),
            },
        );
    }

    /// Circle outlines of radius `radius_m` [m] around `centres` [m], e.g. safety circles.
    pub fn circles(&mut self, centres: &[P], radius_m: f64, label: &str, color: &str) {
        let r = if radius_m.is_finite() {
            radius_m.abs()
        } else {
            0.0
        };
        let w = self.lw(0.04, 1.0);
        let mut body = format!(
            "<g fill=\"none\" stroke=\"{}\" stroke-width=\"{}\">\n",
            escape(color),
            num(w)
        );
        for p in centres.iter().filter(|p| ok(p)) {
            let (x, y) = self.rel(p);
            let _ = writeln!(body, "<circle cx=\"{x}\" cy=\"{y}\" r=\"{}\"/>", num(r));
        }
        body.push_str("</g>\n");
        self.push_layer(label, body);
        self.add_legend(
            label,
            Swatch::Ring {
                colour: color.into(),
                dashed: false,
            },
        );
    }

    /// Line segments `(a, b)` [m], e.g. tangent lines, optionally dashed.
    pub fn segments(&mut self, segs: &[(P, P)], label: &str, color: &str, dashed: bool) {
        let mut d = String::new();
        for (a, b) in segs {
            if ok(a) && ok(b) {
                let _ = write!(d, "M{}L{}", self.xy(a), self.xy(b));
            }
        }
        let w = self.lw(0.04, 1.0);
        let body = format!(
            "<path d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"{}/>\n",
            escape(color),
            num(w),
            if dashed { self.dash(w) } else { String::new() }
        );
        self.push_layer(label, body);
        self.add_legend(
            label,
            Swatch::Line {
                colour: color.into(),
                width_px: 1.0,
                dashed,
            },
        );
    }

    /// A driven trajectory of `(position [m], speed [m/s])` samples, coloured by
    /// `speed / vmax` with [`colour_ramp`]; the legend shows a colour bar from 0 to `vmax`.
    /// A non-positive or non-finite `vmax` uses the largest speed in `pts`.
    pub fn trajectory(&mut self, pts: &[(P, f64)], vmax: f64, label: &str) {
        const LEVELS: usize = 32;
        let vmax = if vmax.is_finite() && vmax > 0.0 {
            vmax
        } else {
            let m = pts
                .iter()
                .map(|(_, v)| v.abs())
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            if m > 0.0 { m } else { 1.0 }
        };
        let w = self.lw(0.25, 2.0);
        // one path per colour level; consecutive segments of one level form one sub-path
        let mut ds: Vec<String> = vec![String::new(); LEVELS];
        let mut last: Vec<Option<P>> = vec![None; LEVELS];
        for pair in pts.windows(2) {
            let (a, va) = pair[0];
            let (b, vb) = pair[1];
            if !ok(&a) || !ok(&b) {
                continue;
            }
            let v = match (va.is_finite(), vb.is_finite()) {
                (true, true) => (va.abs() + vb.abs()) / 2.0,
                (true, false) => va.abs(),
                (false, true) => vb.abs(),
                _ => 0.0,
            };
            let lvl = ((v / vmax).clamp(0.0, 1.0) * (LEVELS - 1) as f64).round() as usize;
            if last[lvl] == Some(a) {
                let _ = write!(ds[lvl], "L{}", self.xy(&b));
            } else {
                let _ = write!(ds[lvl], "M{}L{}", self.xy(&a), self.xy(&b));
            }
            last[lvl] = Some(b);
        }
        let mut body = format!(
            "<g fill=\"none\" stroke-width=\"{}\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n",
            num(w)
        );
        for (lvl, d) in ds.iter().enumerate() {
            if !d.is_empty() {
                let c = colour_ramp(lvl as f64 / (LEVELS - 1) as f64);
                let _ = writeln!(body, "<path d=\"{d}\" stroke=\"{c}\"/>");
            }
        }
        body.push_str("</g>\n");
        self.push_layer(label, body);
        self.add_legend(label, Swatch::Ramp { vmax });
    }

    /// Outlined boxes (e.g. ego footprints along a trajectory), corners [m] in order.
    pub fn footprints(&mut self, rects: &[[P; 4]], label: &str, color: &str) {
        let mut d = String::new();
        for r in rects {
            if r.iter().all(ok) {
                d.push_str(&self.polyline_d(r, true));
            }
        }
        let w = self.lw(0.03, 0.8);
        let body = format!(
            "<path d=\"{d}\" fill=\"{c}\" fill-opacity=\"0.06\" stroke=\"{c}\" stroke-width=\"{}\" \
             stroke-opacity=\"0.8\" stroke-linejoin=\"round\"/>\n",
            num(w),
            c = escape(color)
        );
        self.push_layer(label, body);
        self.add_legend(
            label,
            Swatch::Box {
                colour: color.into(),
            },
        );
    }

    /// Incident markers: an X at each point [m] with its text beside it.
    pub fn markers(&mut self, pts: &[(P, String)], label: &str, color: &str) {
        let c = self.lw(0.4, 5.0);
        let w = self.lw(0.08, 2.0);
        let mut d = String::new();
        let mut texts = String::new();
        for (p, t) in pts {
            if !ok(p) {
                continue;
            }
            let (x, y) = (p.x - self.origin.x, p.y - self.origin.y);
            let _ = write!(
                d,
                "M{} {}L{} {}M{} {}L{} {}",
                num(x - c),
                num(y - c),
                num(x + c),
                num(y + c),
                num(x - c),
                num(y + c),
                num(x + c),
                num(y - c)
            );
            texts.push_str(&self.text(p, 8.0, -6.0, LABEL_PX + 1.0, color, t));
        }
        let body = format!(
            "<path d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linecap=\"round\"/>\n\
             <g font-weight=\"bold\">\n{texts}</g>\n",
            escape(color),
            num(w)
        );
        self.push_layer(label, body);
        self.add_legend(
            label,
            Swatch::Cross {
                colour: color.into(),
            },
        );
    }

    /// The obstacles present at time `t` [s] (moving obstacles at their pose then), outlined
    /// dashed in their kind colour with a light fill; those that moved or appeared since
    /// time 0 are labelled "name @ t s" below their shape.
    pub fn obstacles_at(&mut self, world: &World, t: f64) {
        let w = self.lw(0.05, 1.0);
        let mut body = String::new();
        let mut labels = String::new();
        for (i, o) in world.spec.obstacles.iter().enumerate() {
            if !t.is_finite() {
                break;
            }
            let Some(shape) = world.obstacle_shape_at(i, t) else {
                continue;
            };
            let (fill, stroke) = Self::kind_colours(&o.kind);
            let attrs = format!(
                " fill=\"{fill}\" fill-opacity=\"0.3\" stroke=\"{stroke}\" stroke-width=\"{}\"{}",
                num(w),
                self.dash(w)
            );
            body.push_str(&self.shape_el(
                &shape,
                &attrs,
                &format!("<title>{} at t = {} s</title>", escape(&o.name), num(t)),
            ));
            // label only what differs from the base layer, below it (base labels are above)
            if world.obstacle_shape_at(i, 0.0).as_ref() == Some(&shape) {
                continue;
            }
            let (lo, hi) = shape.aabb();
            let bottom = P::new((lo.x + hi.x) / 2.0, lo.y);
            labels.push_str(&self.text_anchored(
                &bottom,
                0.0,
                LABEL_PX + 2.0,
                LABEL_PX,
                "#333333",
                &format!("{} @ {} s", o.name, num(t)),
                "middle",
            ));
        }
        body.push_str(&labels);
        let label = format!("obstacles at t = {} s", num(t));
        self.push_layer(&label, body);
        self.add_legend(
            &label,
            Swatch::Fill {
                fill: VEHICLE_FILL.into(),
                stroke: "#1a3f8a".into(),
                dashed: true,
                opacity: 0.3,
            },
        );
    }

    fn legend_height(&self) -> f64 {
        let ramps = self
            .legend
            .iter()
            .filter(|e| matches!(e.swatch, Swatch::Ramp { .. }))
            .count();
        30.0 + LEGEND_ROW * (self.legend.len() + ramps) as f64 + 10.0
    }

    /// The legend panel in pixels.
    fn legend_svg(&self, x0: f64, y0: f64) -> String {
        let mut g = format!(
            "<g id=\"legend\" font-size=\"12\">\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" \
             fill=\"#ffffff\" stroke=\"#999999\"/>\n<text x=\"{}\" y=\"{}\" font-weight=\"bold\">Legend</text>\n",
            num(x0),
            num(y0),
            num(LEGEND_W),
            num(self.legend_height()),
            num(x0 + 10.0),
            num(y0 + 18.0)
        );
        let mut y = y0 + 30.0;
        let sx = x0 + 10.0;
        for e in &self.legend {
            let cy = y + LEGEND_ROW / 2.0;
            let mut text_y = cy + 4.0;
            match &e.swatch {
                Swatch::Fill {
                    fill,
                    stroke,
                    dashed,
                    opacity,
                } => {
                    let _ = writeln!(
                        g,
                        "<rect x=\"{}\" y=\"{}\" width=\"24\" height=\"12\" fill=\"{}\" fill-opacity=\"{}\" \
                         stroke=\"{}\"{}/>",
                        num(sx),
                        num(cy - 6.0),
                        escape(fill),
                        num(*opacity),
                        escape(stroke),
                        if *dashed {
                            " stroke-dasharray=\"3 2\""
                        } else {
                            ""
                        }
                    );
                }
                Swatch::Line {
                    colour,
                    width_px,
                    dashed,
                } => {
                    let _ = writeln!(
                        g,
                        "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"{}/>",
                        num(sx),
                        num(cy),
                        num(sx + 24.0),
                        num(cy),
                        escape(colour),
                        num(width_px.max(1.0)),
                        if *dashed {
                            " stroke-dasharray=\"4 3\""
                        } else {
                            ""
                        }
                    );
                }
                Swatch::Dot { colour } => {
                    let _ = writeln!(
                        g,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"3.5\" fill=\"{}\"/>",
                        num(sx + 12.0),
                        num(cy),
                        escape(colour)
                    );
                }
                Swatch::Ring { colour, dashed } => {
                    let _ = writeln!(
                        g,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"6\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"{}/>",
                        num(sx + 12.0),
                        num(cy),
                        escape(colour),
                        if *dashed {
                            " stroke-dasharray=\"3 2\""
                        } else {
                            ""
                        }
                    );
                }
                Swatch::Cross { colour } => {
                    let _ = writeln!(
                        g,
                        "<path d=\"M{} {}l10 10m0 -10l-10 10\" stroke=\"{}\" stroke-width=\"2\"/>",
                        num(sx + 7.0),
                        num(cy - 5.0),
                        escape(colour)
                    );
                }
                Swatch::Box { colour } => {
                    let _ = writeln!(
                        g,
                        "<rect x=\"{}\" y=\"{}\" width=\"24\" height=\"11\" fill=\"none\" stroke=\"{}\"/>",
                        num(sx),
                        num(cy - 5.5),
                        escape(colour)
                    );
                }
                Swatch::Ramp { vmax } => {
                    // label row, then a colour bar row
                    let bar_y = y + LEGEND_ROW + 2.0;
                    let n = 24;
                    let bw = (LEGEND_W - 85.0) / n as f64;
                    for k in 0..n {
                        let _ = writeln!(
                            g,
                            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"8\" fill=\"{}\"/>",
                            num(sx + k as f64 * bw),
                            num(bar_y),
                            num(bw + 0.3),
                            colour_ramp(k as f64 / (n - 1) as f64)
                        );
                    }
                    let _ = writeln!(
                        g,
                        "<text x=\"{}\" y=\"{}\" font-size=\"10\">0</text>\
                         <text x=\"{}\" y=\"{}\" font-size=\"10\">{} m/s</text>",
                        num(sx),
                        num(bar_y + 18.0),
                        num(sx + n as f64 * bw + 4.0),
                        num(bar_y + 8.0),
                        num_sig(*vmax)
                    );
                    let _ = writeln!(
                        g,
                        "<text x=\"{}\" y=\"{}\">{} (speed)</text>",
                        num(sx),
                        num(cy + 4.0),
                        escape(&e.label)
                    );
                    y += 2.0 * LEGEND_ROW;
                    continue;
                }
            }
            text_y = text_y.max(0.0);
            let _ = writeln!(
                g,
                "<text x=\"{}\" y=\"{}\">{}</text>",
                num(sx + 32.0),
                num(text_y),
                escape(&e.label)
            );
            y += LEGEND_ROW;
        }
        g.push_str("</g>\n");
        g
    }

    /// The metre scale bar in pixels, below the map's lower-left corner.
    fn scale_bar_svg(&self, x0: f64, y0: f64) -> String {
        let (mw, _) = self.map_px();
        let target = self.size.0.max(self.size.1) / 5.0;
        let len = nice_length(target);
        let px = len * self.s;
        let px = if px.is_finite() {
            px.min(mw.max(1.0))
        } else {
            100.0
        };
        let half = px / 2.0;
        format!(
            "<g id=\"scale-bar\" font-size=\"11\">\n\
             <rect x=\"{x}\" y=\"{y}\" width=\"{h}\" height=\"6\" fill=\"#222222\"/>\n\
             <rect x=\"{xm}\" y=\"{y}\" width=\"{h}\" height=\"6\" fill=\"#ffffff\" stroke=\"#222222\"/>\n\
             <rect x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"6\" fill=\"none\" stroke=\"#222222\"/>\n\
             <text x=\"{x}\" y=\"{ty}\">0</text>\n\
             <text x=\"{xm}\" y=\"{ty}\" text-anchor=\"middle\">{lh}</text>\n\
             <text x=\"{xe}\" y=\"{ty}\" text-anchor=\"middle\">{l} m</text>\n\
             <text x=\"{xs}\" y=\"{ty2}\" fill=\"#555555\">{s} px/m</text>\n</g>\n",
            x = num(x0),
            y = num(y0),
            h = num(half),
            xm = num(x0 + half),
            w = num(px),
            ty = num(y0 + 20.0),
            lh = num_sig(len / 2.0),
            xe = num(x0 + px),
            l = num_sig(len),
            xs = num(x0 + px + 40.0),
            ty2 = num(y0 + 7.0),
            s = num_sig(self.s),
        )
    }

    /// The whole picture as a standalone SVG 1.1 document.
    pub fn to_svg(&self) -> String {
        let (width, height) = self.size_px();
        let (mw, mh) = self.map_px();
        let m = self.matrix();
        let mut out = String::with_capacity(self.base.len() + 4096);
        let _ = writeln!(
            out,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{w}\" height=\"{h}\" \
             viewBox=\"0 0 {w} {h}\" font-family=\"Helvetica, Arial, sans-serif\">",
            w = num(width),
            h = num(height)
        );
        let _ = writeln!(out, "<title>{}</title>", escape(&self.title));
        let _ = writeln!(
            out,
            "<defs><clipPath id=\"map-clip\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath></defs>",
            num(MARGIN - 1.0),
            num(TITLE_H - 1.0),
            num(mw + 2.0),
            num(mh + 2.0)
        );
        let _ = writeln!(
            out,
            "<rect id=\"background\" x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
            num(width),
            num(height)
        );
        let _ = writeln!(
            out,
            "<text id=\"title\" x=\"{}\" y=\"28\" font-size=\"18\" font-weight=\"bold\">{}</text>",
            num(MARGIN),
            escape(&self.title)
        );
        let _ = writeln!(
            out,
            "<g clip-path=\"url(#map-clip)\">\n<g id=\"map\" transform=\"matrix({} {} {} {} {} {})\">",
            num_sig(m[0]),
            num(m[1]),
            num(m[2]),
            num_sig(m[3]),
            num(m[4]),
            num(m[5])
        );
        let _ = writeln!(out, "<g id=\"base\">\n{}</g>", self.base);
        for l in &self.layers {
            let _ = writeln!(out, "<g id=\"{}\">\n{}</g>", l.id, l.body);
        }
        out.push_str("</g>\n</g>\n");
        out.push_str(&self.legend_svg(MARGIN + mw + MARGIN, TITLE_H));
        out.push_str(&self.scale_bar_svg(MARGIN, TITLE_H + mh + 16.0));
        out.push_str("</svg>\n");
        out
    }

    /// Writes the SVG to `path` atomically: into a temporary file in the same directory,
    /// flushed to disk, then renamed over `path`. On error the temporary file is removed
    /// and `path` is left as it was.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        write_atomic(path, self.to_svg().as_bytes())
    }
}

/// Formats a positive number with at least 3 significant digits (for scales that may be
/// far from 1).
fn num_sig(v: f64) -> String {
    if !v.is_finite() {
        return "0".into();
    }
    if v == 0.0 || (v.abs() >= 0.01 && v.abs() < 1e15) {
        return num(v);
    }
    format!("{v:.4e}")
}

/// The 1-2-5 × 10ⁿ length nearest below `target` [m].
fn nice_length(target: f64) -> f64 {
    if !target.is_finite() || target <= 0.0 {
        return 1.0;
    }
    let e = target.log10().floor();
    let base = 10f64.powf(e);
    let m = target / base;
    let k = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    k * base
}

/// A triangular arrow head with its tip at `tip`, pointing along `heading` [rad], of
/// length `len` [m].
fn arrow_head(tip: P, heading: f64, len: f64) -> Vec<P> {
    let (s, c) = heading.sin_cos();
    let back = P::new(tip.x - len * c, tip.y - len * s);
    let (nx, ny) = (-s * len * 0.45, c * len * 0.45);
    vec![
        tip,
        P::new(back.x + nx, back.y + ny),
        P::new(back.x - nx, back.y - ny),
    ]
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary sibling file and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("{}: not a file path", path.display()),
            )
        })?;
    let tmp = dir.join(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests;
