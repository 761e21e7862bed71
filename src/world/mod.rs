//! World files: the RON schema, loading with located errors, semantic validation, and the
//! geometry of roads and obstacles over time.
//!
//! ```no_run
//! let world = prrtc::world::World::load("worlds/one_lane_left_turn.ron")?;
//! println!("{} obstacles", world.spec.obstacles.len());
//! # Ok::<(), prrtc::world::WorldError>(())
//! ```

mod endpoints;
pub mod lanes;
pub mod locate;
mod problem;
pub mod schema;
mod validate;

use std::path::{Path, PathBuf};

pub use locate::Seg;
pub use schema::*;

use crate::geometry::{self, P, Shape};

/// Largest world file accepted [bytes].
pub const MAX_FILE_BYTES: u64 = 8 * 1024 * 1024;

/// Most vertex tests the loader spends finding the curbs (each edge of a road piece against
/// the edges and vertices of the pieces near it; about 1 s on one core). Pieces that meet a
/// bounded number of others stay far below it: 100 000 rectangles in a row need 6.1 × 10⁶.
pub const MAX_CURB_WORK: usize = 100_000_000;

/// Road pieces closer than this are one road [m]: a curb is dropped where another piece lies
/// within this distance straight outside it (shared boundaries that do not coincide exactly,
/// a side road ending just short of the main road), see `geometry::union_boundary_welded`.
pub const ROAD_WELD: f64 = 0.05;

pub use validate::{
    MAX_COORD, MAX_LANES, MAX_OBSTACLES, MAX_ROAD_PIECES, MAX_VERTICES, show_number,
};

/// Why a world could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// The file could not be read.
    #[error("{file}: cannot read: {cause}")]
    Io {
        /// File name.
        file: String,
        /// Cause (in the message, not an error source, so a report of the error chain
        /// names it once).
        cause: std::io::Error,
    },
    /// The file is larger than [`MAX_FILE_BYTES`] (found by its metadata or by reading at
    /// most one byte past the limit: devices, FIFOs and standard input are bounded too).
    #[error(
        "{file}: file is over the {MAX_FILE_BYTES}-byte (8 MiB) limit for world files (at least {size} bytes)"
    )]
    TooLarge {
        /// File name.
        file: String,
        /// Its size, or for a stream the bytes read when reading stopped [bytes].
        size: u64,
    },
    /// RON syntax or schema error (unknown field, missing field, wrong type).
    #[error("{file}:{line}:{col}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// ron's message.
        message: String,
    },
    /// The file parsed but a value is not acceptable.
    #[error("{file}:{line}:{col}: {field}: {message}")]
    Invalid {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// Field path with context, e.g. `obstacles[2] "van": kind.width`.
        field: String,
        /// What is wrong.
        message: String,
    },
}

/// A loaded and validated world.
#[derive(Debug, Clone)]
pub struct World {
    /// The parsed file.
    pub spec: WorldSpec,
    /// Display name: `spec.name` or the file stem.
    pub name: String,
    /// Where it was loaded from, if from a file.
    pub source: Option<PathBuf>,
    /// Road pieces as counter-clockwise convex polygons [m].
    pub road_polygons: Vec<Vec<P>>,
    /// Curb segments: the boundary of the union of the road pieces [m].
    pub curbs: Vec<(P, P)>,
    /// The route with the lanes, as the planners see them (`None` without a route).
    pub guide: Option<std::sync::Arc<crate::planning::lanes::LaneGuide>>,
}

impl World {
    /// Loads and validates a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let io = |cause| WorldError::Io {
            file: file.clone(),
            cause,
        };
        let too_large = |size| WorldError::TooLarge {
            file: file.clone(),
            size,
        };
        // a regular file's size is known without reading it
        let f = std::fs::File::open(path).map_err(io)?;
        let meta = f.metadata().map_err(io)?;
        if meta.is_file() && meta.len() > MAX_FILE_BYTES {
            return Err(too_large(meta.len()));
        }
        // devices, FIFOs, standard input and files that grow report no (or a wrong) size:
        // read at most one byte past the limit, whatever the metadata said
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::Read::take(f, MAX_FILE_BYTES + 1), &mut bytes)
            .map_err(io)?;
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(too_large(bytes.len() as u64));
        }
        let text = String::from_utf8(bytes).map_err(|e| WorldError::Io {
            file: file.clone(),
            cause: std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
        })?;
        let mut w = Self::from_ron_named(&text, &file)?;
        if w.spec.name.is_none() {
            w.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "world".into());
        }
        w.source = Some(path.to_path_buf());
        Ok(w)
    }

    /// Parses and validates a world from RON text; errors name the file as `<string>`.
    pub fn from_ron_str(text: &str) -> Result<World, WorldError> {
        Self::from_ron_named(text, "<string>")
    }

    /// Parses and validates a world from RON text, naming `file` in errors.
    pub fn from_ron_named(text: &str, file: &str) -> Result<World, WorldError> {
        if text.len() as u64 > MAX_FILE_BYTES {
            return Err(WorldError::TooLarge {
                file: file.into(),
                size: text.len() as u64,
            });
        }
        // a UTF-8 byte-order mark (some editors write one) is not part of the text; ron
        // would report "expected `(`" at 1:1
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let opts = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        let spec: WorldSpec = opts.from_str(text).map_err(|e| WorldError::Syntax {
            file: file.into(),
            line: e.span.start.line,
            col: e.span.start.col,
            message: e.code.to_string(),
        })?;
        if let Some(p) = validate::validate(&spec).into_iter().next() {
            return Err(located(text, file, p));
        }
        let w = Self::build(spec, MAX_CURB_WORK).map_err(|e| {
            let p = validate::Problem {
                path: vec![Seg::Field("roads".into())],
                context: None,
                message: format!(
                    "the road pieces overlap too much: finding the curbs (the boundary of their \
                     union) needs more than {} vertex tests, one edge against one edge or vertex of \
                     a piece near it; use fewer or simpler overlapping pieces",
                    e.budget
                ),
            };
            located(text, file, p)
        })?;
        // the start and the destination as the planners judge them
        if let Some(p) = w.endpoint_problem() {
            return Err(located(text, file, p));
        }
        Ok(w)
    }

    /// Builds a world from an already validated spec (no validation is repeated).
    pub fn from_spec(spec: WorldSpec) -> World {
        match Self::build(spec, usize::MAX) {
            Ok(w) => w,
            Err(_) => unreachable!("an unlimited curb budget is never exceeded"),
        }
    }

    /// [`World::from_spec`] with the curbs found within `curb_work` vertex tests.
    fn build(spec: WorldSpec, curb_work: usize) -> Result<World, geometry::OverBudget> {
        let road_polygons: Vec<Vec<P>> = spec.roads.iter().map(road_polygon).collect();
        let curbs = geometry::union_boundary_welded(&road_polygons, ROAD_WELD, curb_work)?;
        let mut w = World {
            name: spec.name.clone().unwrap_or_else(|| "world".into()),
            spec,
            source: None,
            road_polygons,
            curbs,
            guide: None,
        };
        w.guide = w.lane_guide().map(std::sync::Arc::new);
        Ok(w)
    }

    /// Safety radius r_s [m] with its default (the ego width) resolved.
    pub fn safety_radius(&self) -> f64 {
        self.spec.sim.safety_radius.unwrap_or(self.spec.ego.width)
    }

    /// Whether a point is on the drivable area.
    pub fn on_road(&self, p: &P) -> bool {
        self.road_polygons
            .iter()
            .any(|r| geometry::convex_contains(r, p))
    }

    /// Number of obstacles that move.
    pub fn moving_count(&self) -> usize {
        self.spec
            .obstacles
            .iter()
            .filter(|o| !matches!(o.motion, Motion::Static))
            .count()
    }

    /// Pose of obstacle `i` at time `t` [s] (whether or not it has appeared yet).
    pub fn obstacle_pose_at(&self, i: usize, t: f64) -> Pose {
        self.spec.obstacles[i].pose_at(t)
    }

    /// World-frame shape of obstacle `i` at time `t`, or `None` before it appears.
    pub fn obstacle_shape_at(&self, i: usize, t: f64) -> Option<Shape> {
        let o = &self.spec.obstacles[i];
        if !o.present_at(t) {
            return None;
        }
        Some(o.shape_at_pose(&o.pose_at(t)))
    }
}

/// The load error of a validation problem, located in the source `text`.
fn located(text: &str, file: &str, p: validate::Problem) -> WorldError {
    let loc = locate::Locator::new(text);
    let (line, col) = loc.find(&p.path);
    let field = match &p.context {
        Some(c) => {
            // context is the prefix (e.g. `obstacles[2] "van"`); field is the rest
            format!(
                "{c}: {}",
                locate::path_string(&p.path[2.min(p.path.len())..])
            )
        }
        None => locate::path_string(&p.path),
    };
    WorldError::Invalid {
        file: file.into(),
        line,
        col,
        field,
        message: p.message,
    }
}

/// Every shipped world (`worlds/*.ron`), loaded, for the unit tests of any module.
#[cfg(test)]
pub(crate) fn shipped_worlds() -> Vec<World> {
    world_files(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds"))
        .unwrap()
        .iter()
        .map(|p| World::load(p).unwrap())
        .collect()
}

/// The `*.ron` files in `dir`, sorted by path (how the test suite and `prrtc check DIR`
/// discover worlds).
pub fn world_files(dir: impl AsRef<Path>) -> std::io::Result<Vec<PathBuf>> {
    let mut paths = Vec::new();
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        if p.extension().is_some_and(|x| x == "ron") && p.is_file() {
            paths.push(p);
        }
    }
    paths.sort();
    Ok(paths)
}

impl ObstacleKind {
    /// Short kind name: `vehicle`, `pothole` or `block`.
    pub fn name(&self) -> &'static str {
        match self {
            ObstacleKind::Vehicle { .. } => "vehicle",
            ObstacleKind::Pothole(_) => "pothole",
            ObstacleKind::Block(_) => "block",
        }
    }

    /// Whether the ego may physically pass through it (potholes: an incident, not a bounce).
    pub fn is_sensor(&self) -> bool {
        matches!(self, ObstacleKind::Pothole(_))
    }
}

impl ObstacleSpec {
    /// Whether the obstacle is in the world at time `t` [s]: from `appear_at` (if any) until
    /// `vanish_at` (if any).
    pub fn present_at(&self, t: f64) -> bool {
        !self.appear_at.is_some_and(|a| t + 1e-9 < a)
            && !self.vanish_at.is_some_and(|v| t + 1e-9 >= v)
    }

    /// Pose at time `t` [s] from its motion script.
    pub fn pose_at(&self, t: f64) -> Pose {
        let t0 = self.appear_at.unwrap_or(0.0);
        let tm = (t - t0).max(0.0);
        match &self.motion {
            Motion::Static => self.pose,
            Motion::Velocity { vx, vy } => Pose {
                x: self.pose.x + vx * tm,
                y: self.pose.y + vy * tm,
                heading: self.pose.heading,
            },
            Motion::Route {
                waypoints,
                speed,
                repeat,
            } => route_pose(waypoints, *speed, *repeat, tm),
            Motion::Trajectory {
                states,
                continue_at_end,
            } => trajectory_pose(states, *continue_at_end, tm),
        }
    }

    /// Velocity at time `t` [m/s], for constant-velocity prediction.
    pub fn velocity_at(&self, t: f64) -> (f64, f64) {
        let a = self.pose_at(t);
        let b = self.pose_at(t + 0.05);
        ((b.x - a.x) / 0.05, (b.y - a.y) / 0.05)
    }

    /// World-frame shape at the given pose.
    pub fn shape_at_pose(&self, pose: &Pose) -> Shape {
        match &self.kind {
            ObstacleKind::Vehicle { length, width } => {
                let (hl, hw) = (length / 2.0, width / 2.0);
                Shape::Polygon(geometry::transform(
                    &[(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)],
                    pose.x,
                    pose.y,
                    pose.heading,
                ))
            }
            ObstacleKind::Pothole(PotholeShape::Circle { radius }) => Shape::Circle {
                center: P::new(pose.x, pose.y),
                radius: *radius,
            },
            ObstacleKind::Pothole(PotholeShape::Polygon(pts)) | ObstacleKind::Block(pts) => {
                Shape::Polygon(geometry::ccw(&geometry::transform(
                    pts,
                    pose.x,
                    pose.y,
                    pose.heading,
                )))
            }
        }
    }
}

/// Pose along recorded `(t, x, y, heading)` states at time `t` [s] (see [`Motion::Trajectory`]).
fn trajectory_pose(states: &[(f64, f64, f64, f64)], continue_at_end: bool, t: f64) -> Pose {
    let pose = |s: &(f64, f64, f64, f64)| Pose {
        x: s.1,
        y: s.2,
        heading: s.3,
    };
    let (Some(first), Some(last)) = (states.first(), states.last()) else {
        return Pose::default();
    };
    if t <= first.0 {
        return pose(first);
    }
    if t >= last.0 {
        let n = states.len();
        if !continue_at_end || n < 2 {
            return pose(last);
        }
        let prev = states[n - 2];
        let dt = last.0 - prev.0;
        let f = if dt > 0.0 { (t - last.0) / dt } else { 0.0 };
        return Pose {
            x: last.1 + (last.1 - prev.1) * f,
            y: last.2 + (last.2 - prev.2) * f,
            heading: last.3,
        };
    }
    // the first state later than t (exists: t < last.0)
    let k = states.partition_point(|s| s.0 <= t).max(1);
    let (a, b) = (states[k - 1], states[k]);
    let f = if b.0 > a.0 {
        (t - a.0) / (b.0 - a.0)
    } else {
        1.0
    };
    let dh =
        (b.3 - a.3 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    Pose {
        x: a.1 + (b.1 - a.1) * f,
        y: a.2 + (b.2 - a.2) * f,
        heading: a.3 + dh * f,
    }
}

fn route_pose(wps: &[P2], speed: f64, repeat: bool, t: f64) -> Pose {
    let seg_len = |k: usize| {
        let (a, b) = (wps[k], wps[(k + 1) % wps.len()]);
        ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt()
    };
    let nseg = if repeat { wps.len() } else { wps.len() - 1 };
    let total: f64 = (0..nseg).map(seg_len).sum();
    let mut d = speed * t;
    if repeat && total > 0.0 {
        d = d.rem_euclid(total);
    }
    let heading_of = |k: usize| {
        let (a, b) = (wps[k], wps[(k + 1) % wps.len()]);
        (b.1 - a.1).atan2(b.0 - a.0)
    };
    for k in 0..nseg {
        let l = seg_len(k);
        if d <= l || k == nseg - 1 {
            let f = if l > 0.0 { (d / l).min(1.0) } else { 1.0 };
            let (a, b) = (wps[k], wps[(k + 1) % wps.len()]);
            return Pose {
                x: a.0 + (b.0 - a.0) * f,
                y: a.1 + (b.1 - a.1) * f,
                heading: heading_of(k),
            };
        }
        d -= l;
    }
    Pose {
        x: wps[0].0,
        y: wps[0].1,
        heading: 0.0,
    }
}

#[cfg(test)]
mod tests;
