//! The lanes of the base layer: markings where two lanes share a boundary (a solid yellow
//! line between opposite directions, a dashed white line between lanes of the same
//! direction; outer boundaries are left to the curbs) and white arrows along each centre
//! line in the direction of travel, and the route from the start's lane to the
//! destination's ([`World::route`]). Uses `mod.rs`, `style.rs`, `draw.rs` and `legend.rs`.

use std::fmt::Write as _;

use super::Scene;
use super::draw::{arrow_head, ok};
use super::style::{Swatch, num};
use crate::geometry::P;
use crate::world::World;

/// Colour of a line between lanes of opposite directions.
const CENTRE_LINE: &str = "#e8c930";
/// Colour of a line between lanes of the same direction, and of the arrows.
const LANE_LINE: &str = "#ffffff";
/// Colour of the route.
const ROUTE: &str = "#1e88e5";
/// Spacing of the direction arrows along a centre line [m].
const ARROW_EVERY: f64 = 15.0;
/// Largest distance at which two lane boundaries count as one [m].
const SHARED: f64 = 0.2;

/// A lane as drawn: centre line and its left and right boundaries (looking along the
/// direction of travel).
struct LaneGeom {
    centre: Vec<P>,
    left: Vec<P>,
    right: Vec<P>,
}

/// The polyline offset by `d` [m] to the left of each vertex (normals averaged at inner
/// vertices).
fn offset(pts: &[P], d: f64) -> Vec<P> {
    let n = pts.len();
    (0..n)
        .map(|k| {
            let a = pts[k.saturating_sub(1)];
            let b = pts[(k + 1).min(n - 1)];
            let t = b - a;
            let len = t.norm();
            if len < 1e-9 {
                return pts[k];
            }
            pts[k] + P::new(-t.y, t.x).coords * (d / len)
        })
        .collect()
}

impl Scene {
    /// Lane markings and direction arrows (nothing for a world without lanes).
    pub(super) fn base_lanes(&mut self, world: &World) -> String {
        let lanes: Vec<LaneGeom> = world
            .spec
            .lanes
            .iter()
            .map(|l| {
                let centre: Vec<P> = l.centre.iter().map(|&(x, y)| P::new(x, y)).collect();
                LaneGeom {
                    left: offset(&centre, l.width / 2.0),
                    right: offset(&centre, -l.width / 2.0),
                    centre,
                }
            })
            .filter(|l| l.centre.len() >= 2 && l.centre.iter().all(ok))
            .collect();
        if lanes.is_empty() {
            return String::new();
        }
        let line_w = self.lw(0.12, 1.0);
        let (mut solid, mut dashed) = (String::new(), String::new());
        for (i, a) in lanes.iter().enumerate() {
            // each boundary segment shared with another lane: solid where the other lane
            // runs the opposite way (the boundaries are both lanes' left ones), dashed where
            // it runs the same way (this left boundary is the other's right one); the right
            // boundaries are drawn by their neighbours' left ones
            for w in a.left.windows(2) {
                let mid = P::new((w[0].x + w[1].x) / 2.0, (w[0].y + w[1].y) / 2.0);
                let mut kind = None;
                for (j, b) in lanes.iter().enumerate() {
                    if i == j {
                        continue;
                    }
                    if crate::geometry::point_polyline_distance(mid, &b.left) < SHARED {
                        kind = Some(true);
                        break;
                    }
                    if crate::geometry::point_polyline_distance(mid, &b.right) < SHARED {
                        kind = Some(false);
                    }
                }
                let d = match kind {
                    Some(true) => &mut solid,
                    Some(false) => &mut dashed,
                    None => continue,
                };
                let _ = write!(d, "M{}L{}", self.xy(&w[0]), self.xy(&w[1]));
            }
        }
        let mut g = String::from("<g id=\"lanes\">\n");
        if !solid.is_empty() {
            let _ = writeln!(
                g,
                "<path d=\"{solid}\" fill=\"none\" stroke=\"{CENTRE_LINE}\" stroke-width=\"{}\"/>",
                num(line_w)
            );
        }
        if !dashed.is_empty() {
            let unit = 3.0f64.max(4.0 / self.s);
            let _ = writeln!(
                g,
                "<path d=\"{dashed}\" fill=\"none\" stroke=\"{LANE_LINE}\" stroke-width=\"{}\" \
                 stroke-dasharray=\"{} {}\"/>",
                num(line_w),
                num(unit),
                num(unit)
            );
        }
        // the route, under the arrows
        if let Some(r) = world.route() {
            let _ = writeln!(
                g,
                "<path d=\"{}\" fill=\"none\" stroke=\"{ROUTE}\" stroke-opacity=\"0.45\" \
                 stroke-width=\"{}\" stroke-linejoin=\"round\" stroke-linecap=\"round\"/>",
                self.polyline_d(&r.path, false),
                num(self.lw(0.8, 3.0))
            );
            self.add_legend(
                &format!("route ({} lanes, {:.0} m)", r.lanes.len(), r.length()),
                Swatch::Line {
                    colour: ROUTE.into(),
                    width_px: 4.0,
                    dashed: false,
                },
            );
        }
        // direction arrows every ARROW_EVERY metres, the first a third of the way in
        let mut arrows = String::new();
        let len = 1.6f64.max(8.0 / self.s);
        for l in &lanes {
            let total: f64 = l.centre.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
            let mut at = (total / 3.0).min(ARROW_EVERY / 2.0);
            let mut walked = 0.0;
            for w in l.centre.windows(2) {
                let seg = (w[1] - w[0]).norm();
                while seg > 1e-9 && at <= walked + seg && at + len / 2.0 <= total {
                    let t = (at - walked) / seg;
                    let tip = w[0] + (w[1] - w[0]) * t;
                    let h = (w[1].y - w[0].y).atan2(w[1].x - w[0].x);
                    let head = arrow_head(tip, h, len);
                    let _ = write!(arrows, "M{}", self.xy(&head[0]));
                    for q in &head[1..] {
                        let _ = write!(arrows, "L{}", self.xy(q));
                    }
                    arrows.push('Z');
                    at += ARROW_EVERY;
                }
                walked += seg;
            }
        }
        if !arrows.is_empty() {
            let _ = writeln!(
                g,
                "<path d=\"{arrows}\" fill=\"{LANE_LINE}\" fill-opacity=\"0.85\" stroke=\"none\"/>"
            );
        }
        g.push_str("</g>\n");
        if !solid.is_empty() {
            self.add_legend(
                "lane line, opposite directions",
                Swatch::Line {
                    colour: CENTRE_LINE.into(),
                    width_px: 2.0,
                    dashed: false,
                },
            );
        }
        if !dashed.is_empty() {
            self.add_legend(
                "lane line, same direction",
                Swatch::Fill {
                    fill: "#c4c4c4".into(),
                    stroke: LANE_LINE.into(),
                    dashed: true,
                    opacity: 1.0,
                },
            );
        }
        self.add_legend(
            "lane direction of travel",
            Swatch::Fill {
                fill: LANE_LINE.into(),
                stroke: "#888888".into(),
                dashed: false,
                opacity: 1.0,
            },
        );
        g
    }
}
