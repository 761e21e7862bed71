//! Reads a CommonRoad XML document (format 2020a, and 2018b's obstacles) into a
//! [`Scenario`]: every element is read, skipped on purpose, or a located error.

use std::collections::HashSet;

use super::ImportError;
use super::cr_model::{CrShape, Lanelet, Obstacle, Position, Problem, Role, Scenario, State};
use super::cr_polygon;
use super::xml::{Ctx, El, elements, short};
use crate::geometry::P;

/// Reads the document into a [`Scenario`].
pub(crate) fn parse(cx: &Ctx<'_>) -> Result<Scenario, ImportError> {
    let root = cx.doc.root_element();
    if root.tag_name().name() != "commonRoad" {
        return Err(cx.err(
            root,
            format!(
                "expected a <commonRoad> root element, got <{}>",
                root.tag_name().name()
            ),
        ));
    }
    let version = root
        .attribute("commonRoadVersion")
        .unwrap_or("")
        .to_string();
    if !matches!(version.as_str(), "2020a" | "2018b") {
        return Err(cx.err(
            root,
            format!(
                "commonRoadVersion {version:?} is not supported (2020a, and 2018b's obstacles, are)"
            ),
        ));
    }
    let dt = match root.attribute("timeStepSize") {
        Some(s) => match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 && v <= 1000.0 => v,
            _ => {
                return Err(cx.err(
                    root,
                    format!(
                        "timeStepSize: expected a number > 0 and at most 1000 [s], got {:?}",
                        short(s)
                    ),
                ));
            }
        },
        None => return Err(cx.err(root, "<commonRoad> needs the attribute timeStepSize")),
    };
    let attr = |n: &str| root.attribute(n).unwrap_or("").to_string();
    let licence = cx
        .doc
        .descendants()
        .filter(|n| n.is_comment())
        .filter_map(|n| n.text())
        .find_map(|t| {
            let i = t.find("SPDX-License-Identifier:")?;
            Some(t[i + 24..].lines().next().unwrap_or("").trim().to_string())
        });
    let mut sc = Scenario {
        version,
        benchmark_id: attr("benchmarkID"),
        author: attr("author"),
        affiliation: attr("affiliation"),
        source: attr("source"),
        date: attr("date"),
        dt,
        licence,
        ..Scenario::default()
    };
    let (mut lanelet_ids, mut obstacle_ids) = (HashSet::new(), HashSet::new());
    for el in elements(root) {
        let (nl, no) = (sc.lanelets.len(), sc.obstacles.len());
        match el.tag_name().name() {
            "lanelet" => sc.lanelets.push(lanelet(cx, el)?),
            "staticObstacle" => sc.obstacles.push(obstacle(cx, el, Role::Static)?),
            "dynamicObstacle" => sc.obstacles.push(obstacle(cx, el, Role::Dynamic)?),
            "environmentObstacle" => sc.obstacles.push(obstacle(cx, el, Role::Environment)?),
            "obstacle" => {
                // 2018b: <role>static|dynamic</role>
                let role = match cx.need(el, "role")?.text().unwrap_or("").trim() {
                    "static" => Role::Static,
                    "dynamic" => Role::Dynamic,
                    r => {
                        return Err(
                            cx.err(el, format!("<role>: expected static or dynamic, got {r:?}"))
                        );
                    }
                };
                sc.obstacles.push(obstacle(cx, el, role)?);
            }
            "planningProblem" => {
                let p = problem(cx, el, dt)?;
                if sc.problems.iter().any(|q| q.id == p.id) {
                    return Err(cx.err(el, format!("a second planningProblem with id {}", p.id)));
                }
                sc.problems.push(p);
            }
            "phantomObstacle" => sc.skipped.push(format!(
                "phantomObstacle {} skipped (no physical presence)",
                el.attribute("id").unwrap_or("?")
            )),
            "location" | "scenarioTags" | "trafficSign" | "trafficLight" | "intersection" => {}
            _ => return Err(cx.unknown(el, "commonRoad")),
        }
        let new_lanelet = sc
            .lanelets
            .get(nl)
            .map(|l| ("lanelet", &l.id, &mut lanelet_ids));
        let new_obstacle = sc
            .obstacles
            .get(no)
            .map(|o| ("obstacle", &o.id, &mut obstacle_ids));
        if let Some((what, id, seen)) = new_lanelet.or(new_obstacle)
            && !seen.insert(id.clone())
        {
            return Err(cx.err(el, format!("a second {what} with id {id}")));
        }
    }
    let ids: HashSet<&str> = sc.lanelets.iter().map(|l| l.id.as_str()).collect();
    check_lanelet_refs(cx, &ids)?;
    Ok(sc)
}

/// `e` with `what: ` before its message.
fn within(e: ImportError, what: &str) -> ImportError {
    match e {
        ImportError::Located {
            file,
            line,
            col,
            message,
        } => ImportError::Located {
            file,
            line,
            col,
            message: format!("{what}: {message}"),
        },
        e => e,
    }
}

/// The obstacle types of the CommonRoad 2020a schema (and 2018b's).
const OBSTACLE_TYPES: [&str; 16] = [
    "unknown",
    "car",
    "truck",
    "bus",
    "bicycle",
    "pedestrian",
    "priorityVehicle",
    "parkedVehicle",
    "constructionZone",
    "train",
    "roadBoundary",
    "motorcycle",
    "taxi",
    "building",
    "pillar",
    "median_strip",
];

/// Attribute `name` of `el`, an integer id (the schema's ids and references are integers).
fn int_attr(cx: &Ctx<'_>, el: El<'_>, name: &str) -> Result<String, ImportError> {
    let v = cx.attr(el, name)?.trim();
    if v.parse::<i64>().is_err() {
        return Err(cx.err(
            el,
            format!(
                "<{}> {name}: expected an integer id, got {:?}",
                el.tag_name().name(),
                short(v)
            ),
        ));
    }
    Ok(v.to_string())
}

fn refs(cx: &Ctx<'_>, el: El<'_>) -> Result<String, ImportError> {
    int_attr(cx, el, "ref")
}

/// Every lanelet reference of a lanelet (predecessor, successor, adjacentLeft/Right) names
/// a lanelet of the file.
fn check_lanelet_refs(cx: &Ctx<'_>, ids: &HashSet<&str>) -> Result<(), ImportError> {
    let root = cx.doc.root_element();
    for l in elements(root).filter(|e| e.tag_name().name() == "lanelet") {
        for c in elements(l) {
            let name = c.tag_name().name();
            if matches!(
                name,
                "predecessor" | "successor" | "adjacentLeft" | "adjacentRight"
            ) {
                let r = c.attribute("ref").unwrap_or("").trim();
                if !ids.contains(r) {
                    return Err(cx.err(
                        c,
                        format!(
                            "lanelet {}: <{name}> refers to lanelet {r}, which is not in the file",
                            l.attribute("id").unwrap_or("?").trim()
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn bound(cx: &Ctx<'_>, el: El<'_>) -> Result<Vec<P>, ImportError> {
    let mut pts = Vec::new();
    for c in elements(el) {
        match c.tag_name().name() {
            "point" => pts.push(cx.point(c)?),
            "lineMarking" => {}
            _ => return Err(cx.unknown(c, el.tag_name().name())),
        }
    }
    if pts.len() < 2 {
        return Err(cx.err(
            el,
            format!(
                "<{}> needs at least 2 points, got {}",
                el.tag_name().name(),
                pts.len()
            ),
        ));
    }
    Ok(pts)
}

fn lanelet(cx: &Ctx<'_>, el: El<'_>) -> Result<Lanelet, ImportError> {
    let mut l = Lanelet {
        at: cx.at(el),
        id: int_attr(cx, el, "id")?,
        left: Vec::new(),
        right: Vec::new(),
        predecessors: Vec::new(),
        successors: Vec::new(),
        adjacent: Vec::new(),
    };
    for c in elements(el) {
        match c.tag_name().name() {
            "leftBound" => l.left = bound(cx, c)?,
            "rightBound" => l.right = bound(cx, c)?,
            "predecessor" => l.predecessors.push(refs(cx, c)?),
            "successor" => l.successors.push(refs(cx, c)?),
            "adjacentLeft" | "adjacentRight" => l.adjacent.push(refs(cx, c)?),
            "stopLine" | "laneletType" | "userOneWay" | "userBidirectional" | "trafficSignRef"
            | "trafficLightRef" | "speedLimit" | "lineMarking" => {}
            _ => return Err(cx.unknown(c, "lanelet")),
        }
    }
    if l.left.is_empty() {
        return Err(cx.err(el, format!("lanelet {}: needs a <leftBound>", l.id)));
    }
    if l.right.is_empty() {
        return Err(cx.err(el, format!("lanelet {}: needs a <rightBound>", l.id)));
    }
    Ok(l)
}

/// The shapes inside `el` (a `<shape>` or a `<position>`): rectangles, circles, polygons.
fn shape_of(cx: &Ctx<'_>, c: El<'_>) -> Result<Option<CrShape>, ImportError> {
    let center = |c: El<'_>| -> Result<P, ImportError> {
        match cx.child(c, "center") {
            Some(p) => cx.point(p),
            None => Ok(P::origin()),
        }
    };
    let positive = |c: El<'_>, name: &str| -> Result<f64, ImportError> {
        let n = cx.need(c, name)?;
        let v = cx.number(n)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(cx.err(n, format!("<{name}>: must be > 0, got {v}")))
        }
    };
    Ok(Some(match c.tag_name().name() {
        "rectangle" => CrShape::Rect {
            length: positive(c, "length")?,
            width: positive(c, "width")?,
            orientation: cx.num_or(c, "orientation", 0.0)?,
            center: center(c)?,
        },
        "circle" => CrShape::Circle {
            radius: positive(c, "radius")?,
            center: center(c)?,
        },
        "polygon" => {
            let pts = elements(c)
                .filter(|p| p.tag_name().name() == "point")
                .map(|p| cx.point(p))
                .collect::<Result<Vec<P>, _>>()?;
            if pts.len() < 3 {
                return Err(cx.err(
                    c,
                    format!("<polygon> needs at least 3 points, got {}", pts.len()),
                ));
            }
            CrShape::Polygon(cr_polygon::checked(&pts).map_err(|m| cx.err(c, m))?)
        }
        _ => return Ok(None),
    }))
}

fn shapes(cx: &Ctx<'_>, el: El<'_>) -> Result<Vec<CrShape>, ImportError> {
    let mut out = Vec::new();
    for c in elements(el) {
        match shape_of(cx, c)? {
            Some(s) => out.push(s),
            None => return Err(cx.unknown(c, "shape")),
        }
    }
    if out.is_empty() {
        return Err(cx.err(el, "<shape> needs a <rectangle>, <circle> or <polygon>"));
    }
    Ok(out)
}

/// A state: position, orientation, time and velocity are read; the other state variables
/// (acceleration, yaw rate, slip angle, ...) are skipped (documented).
fn state(cx: &Ctx<'_>, el: El<'_>) -> Result<State, ImportError> {
    let mut s = State {
        at: cx.at(el),
        position: None,
        orientation: None,
        time: None,
        velocity: None,
    };
    for c in elements(el) {
        match c.tag_name().name() {
            "position" => {
                let mut shapes = Vec::new();
                let mut lanelets = Vec::new();
                for p in elements(c) {
                    match p.tag_name().name() {
                        "point" => s.position = Some(Position::Point(cx.point(p)?)),
                        "lanelet" => lanelets.push(refs(cx, p)?),
                        _ => match shape_of(cx, p)? {
                            Some(sh) => shapes.push(sh),
                            None => return Err(cx.unknown(p, "position")),
                        },
                    }
                }
                if !shapes.is_empty() {
                    s.position = Some(Position::Shapes(shapes));
                } else if !lanelets.is_empty() {
                    s.position = Some(Position::Lanelets(lanelets));
                } else if s.position.is_none() {
                    return Err(cx.err(c, "<position> needs a <point>, a shape or a <lanelet>"));
                }
            }
            "orientation" => s.orientation = Some(cx.interval(c)?),
            "time" => {
                let t = cx.interval(c)?;
                if t.0.fract() != 0.0 || t.1.fract() != 0.0 {
                    return Err(cx.err(
                        c,
                        format!("<time>: time steps are integers, got {}..{}", t.0, t.1),
                    ));
                }
                s.time = Some(t);
            }
            "velocity" => s.velocity = Some(cx.interval(c)?),
            _ => {}
        }
    }
    Ok(s)
}

fn obstacle(cx: &Ctx<'_>, el: El<'_>, role: Role) -> Result<Obstacle, ImportError> {
    let id = int_attr(cx, el, "id")?;
    let mut o = Obstacle {
        at: cx.at(el),
        id: id.clone(),
        role,
        kind: String::new(),
        shapes: Vec::new(),
        initial: None,
        trajectory: Vec::new(),
    };
    for c in elements(el) {
        match c.tag_name().name() {
            "type" => {
                let t = c.text().unwrap_or("").trim();
                if !OBSTACLE_TYPES.contains(&t) {
                    return Err(cx.err(
                        c,
                        format!(
                            "obstacle {id}: unknown obstacle <type> {:?} (the schema's: {})",
                            short(t),
                            OBSTACLE_TYPES.join(", ")
                        ),
                    ));
                }
                o.kind = t.to_string();
            }
            "role" => {}
            "shape" => {
                o.shapes = shapes(cx, c).map_err(|e| within(e, &format!("obstacle {id}")))?;
                for (s, sc) in o.shapes.iter().zip(elements(c)) {
                    if let CrShape::Polygon(p) = s {
                        cr_polygon::convex_parts(p)
                            .map_err(|m| cx.err(sc, format!("obstacle {id}: {m}")))?;
                    }
                }
            }
            "initialState" => o.initial = Some(state(cx, c)?),
            "trajectory" => {
                for s in elements(c) {
                    if s.tag_name().name() != "state" {
                        return Err(cx.unknown(s, "trajectory"));
                    }
                    let st = state(cx, s)?;
                    let Some(t) = st.time else {
                        return Err(cx.err(s, "a trajectory <state> needs a <time>"));
                    };
                    let prev = o.trajectory.last().and_then(|p: &State| p.time);
                    if let Some(p) = prev
                        && t.0 <= p.1
                    {
                        return Err(cx.err(
                            s,
                            format!(
                                "obstacle {id}: trajectory time step {} is not after the previous state's ({}): states must be in time order, each step once",
                                t.0, p.1
                            ),
                        ));
                    }
                    o.trajectory.push(st);
                }
            }
            "occupancySet" => {
                return Err(cx.err(
                    c,
                    format!(
                        "obstacle {id}: an <occupancySet> prediction is not supported (only recorded <trajectory> states are); the obstacle cannot be imported"
                    ),
                ));
            }
            // lights and indicators: no effect on the geometry
            "signalSeries" | "initialSignalState" => {}
            _ => return Err(cx.unknown(c, el.tag_name().name())),
        }
    }
    if o.shapes.is_empty() {
        return Err(cx.err(el, format!("obstacle {id}: needs a <shape>")));
    }
    if role != Role::Environment
        && o.initial
            .as_ref()
            .and_then(|s| s.position.as_ref())
            .is_none()
    {
        return Err(cx.err(
            el,
            format!("obstacle {id}: needs an <initialState> with a <position>"),
        ));
    }
    Ok(o)
}

/// Longest goal time window end accepted, from the planning problem's start [s].
const MAX_GOAL_TIME: f64 = 1.0e4;

fn problem(cx: &Ctx<'_>, el: El<'_>, dt: f64) -> Result<Problem, ImportError> {
    let id = int_attr(cx, el, "id")?;
    let mut initial = None;
    let mut goals = Vec::new();
    for c in elements(el) {
        match c.tag_name().name() {
            "initialState" if initial.is_some() => {
                return Err(cx.err(
                    c,
                    format!("planningProblem {id}: a second <initialState> (one is allowed)"),
                ));
            }
            "initialState" => initial = Some(state(cx, c)?),
            "goalState" => {
                let g = state(cx, c)?;
                let t0 = initial
                    .as_ref()
                    .and_then(|i: &State| i.time)
                    .map_or(0.0, |t| t.0);
                if let (Some((_, end)), Some(t)) = (g.time, cx.child(c, "time")) {
                    if end <= t0 {
                        return Err(cx.err(
                            t,
                            format!(
                                "planningProblem {id}: the goal's time window ends at step {end}, not after the initial state's step {t0}"
                            ),
                        ));
                    }
                    if (end - t0) * dt > MAX_GOAL_TIME {
                        return Err(cx.err(
                            t,
                            format!(
                                "planningProblem {id}: the goal's time window ends {:.3e} s after the start, over the {MAX_GOAL_TIME} s prrtc simulates",
                                (end - t0) * dt
                            ),
                        ));
                    }
                }
                goals.push(g);
            }
            _ => return Err(cx.unknown(c, "planningProblem")),
        }
    }
    let initial = initial
        .ok_or_else(|| cx.err(el, format!("planningProblem {id}: needs an <initialState>")))?;
    for (what, v) in [("time", initial.time), ("orientation", initial.orientation)] {
        if let Some((lo, hi)) = v
            && lo != hi
        {
            return Err(cx.err(
                el,
                format!("planningProblem {id}: the initial state's <{what}> must be <exact>, got {lo}..{hi}"),
            ));
        }
    }
    match &initial.position {
        Some(Position::Point(_)) => {}
        _ => {
            return Err(cx.err(
                el,
                format!("planningProblem {id}: the initial state needs a <position><point>"),
            ));
        }
    }
    if goals.is_empty() {
        return Err(cx.err(el, format!("planningProblem {id}: needs a <goalState>")));
    }
    Ok(Problem { id, initial, goals })
}
