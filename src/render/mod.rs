//! A layered, to-scale SVG renderer for worlds, trees, paths and trajectories.
//!
//! The renderer knows only plain geometry ([`P`] points in world metres), so any module can
//! feed it: build a [`Scene`] from a [`World`] (the base layer: bounds, roads, curbs,
//! obstacles, outline points, ego start, destination, legend and scale bar), append layers
//! in drawing order, then call [`Scene::to_svg`] (and write it with
//! [`crate::io::atomic::write_atomic`]; the renderer itself writes no files).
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
//! let svg = scene.to_svg();
//! prrtc::io::atomic::write_atomic(std::path::Path::new("/tmp/scene.svg"), svg.as_bytes()).unwrap();
//! ```
//!
//! Coordinates are written relative to the lower-left corner of the world bounds with
//! millimetre precision, so worlds far from the origin keep their precision. Non-finite
//! points are skipped (a polyline is split at them), so no valid input panics.

// Files, by layer; a file uses `mod.rs` and only files listed before it, never one after:
// `style.rs` (colours, sizes, formatting) → `draw.rs` (primitives in world metres) →
// `legend.rs` (legend panel, scale bar) → `lanes.rs` (the base layer's lane markings) → `obstacles.rs` (the base layer's obstacles,
// outline points and labels) → `base.rs` (the world base layer) → `layers.rs` (layers
// appended by callers) → `svg.rs` (the document and `write`).

mod base;
mod draw;
mod lanes;
mod layers;
mod legend;
mod obstacles;
pub mod plan;
mod style;
mod svg;

pub use style::{MAP_PX, colour_ramp, escape};

use crate::geometry::P;
use crate::world::World;
use style::LegendEntry;

/// One appended layer: its group id and SVG body.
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

    /// Map width and height [px].
    fn map_px(&self) -> (f64, f64) {
        (self.size.0 * self.s, self.size.1 * self.s)
    }
}

#[cfg(test)]
mod tests;
