//! The CommonRoad scenario as read (only what prrtc uses), shared by the reader
//! (`cr_parse.rs`) and the converters (`cr_build.rs`, `cr_obstacles.rs`).

use crate::geometry::P;
use crate::world::World;

/// Import options.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The planning problem to import (its `id`); `None`: the first in the file.
    pub planning_problem: Option<String>,
    /// The licence of the source scenario, for the header comment; `None`: the licence an
    /// `SPDX-License-Identifier:` comment in the file names, else "not stated in the file".
    pub licence: Option<String>,
}

/// An imported scenario.
#[derive(Debug)]
pub struct Imported {
    /// The world as RON text, header comment first.
    pub ron: String,
    /// The world, loaded from that text (it loads: the importer checked it).
    pub world: World,
    /// What the import changed, approximated or skipped (also in the header comment).
    pub notes: Vec<String>,
}

/// One CommonRoad shape [m, rad], in the frame of its owner.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CrShape {
    /// A rectangle `length × width`, turned by `orientation`, centred on `center`.
    Rect {
        length: f64,
        width: f64,
        orientation: f64,
        center: P,
    },
    /// A disc.
    Circle { radius: f64, center: P },
    /// A polygon (any orientation, possibly non-convex).
    Polygon(Vec<P>),
}

/// A state's position.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Position {
    Point(P),
    Shapes(Vec<CrShape>),
    Lanelets(Vec<String>),
}

/// Where an element starts in the scenario file: (line, column), from 1.
pub(crate) type At = (u32, u32);

/// One state of an obstacle or of the planning problem (only the fields prrtc uses).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct State {
    /// Where the state's element is.
    pub at: At,
    pub position: Option<Position>,
    /// Orientation [rad] (interval midpoint when given as an interval).
    pub orientation: Option<(f64, f64)>,
    /// Time [time steps] (low, high).
    pub time: Option<(f64, f64)>,
    /// Velocity [m/s] (low, high).
    pub velocity: Option<(f64, f64)>,
}

/// A lanelet: left and right bound in the driving direction.
#[derive(Debug, Clone)]
pub(crate) struct Lanelet {
    /// Where the `<lanelet>` element is.
    pub at: At,
    pub id: String,
    pub left: Vec<P>,
    pub right: Vec<P>,
    pub predecessors: Vec<String>,
    pub successors: Vec<String>,
    /// Adjacent lanelets (left and right, either driving direction).
    pub adjacent: Vec<String>,
}

/// What an obstacle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    Static,
    Dynamic,
    Environment,
}

/// An obstacle.
#[derive(Debug, Clone)]
pub(crate) struct Obstacle {
    /// Where the obstacle's element is.
    pub at: At,
    pub id: String,
    pub role: Role,
    /// The CommonRoad obstacle type (`car`, `parkedVehicle`, `building`, ...).
    pub kind: String,
    pub shapes: Vec<CrShape>,
    pub initial: Option<State>,
    pub trajectory: Vec<State>,
}

/// A planning problem: the ego's initial state and its goal states.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub id: String,
    pub initial: State,
    pub goals: Vec<State>,
}

/// A parsed scenario.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scenario {
    pub version: String,
    pub benchmark_id: String,
    pub author: String,
    pub affiliation: String,
    pub source: String,
    pub date: String,
    /// Time step [s].
    pub dt: f64,
    pub licence: Option<String>,
    pub lanelets: Vec<Lanelet>,
    pub obstacles: Vec<Obstacle>,
    pub problems: Vec<Problem>,
    /// Documented skips (elements read past), for the header comment.
    pub skipped: Vec<String>,
}
