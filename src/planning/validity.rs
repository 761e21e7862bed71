//! State and motion validity (OMPL's StateValidityChecker / MotionValidator).
//!
//! A state is valid when the ego footprint (oriented rectangle) stays inside the bounds,
//! keeps `curb_margin` from every curb (the boundary of the drivable area) and keeps a clearance of at least
//! r_s − w/2 from every *considered* obstacle, where r_s is the safety radius measured from
//! the ego centre line. Geometry queries are parry2d's `distance`; candidate obstacles come
//! from a uniform grid broad phase, so a query costs O(obstacles nearby), not O(all).
//!
//! parry2d works in f32. To keep precision on large maps every shape is expressed relative
//! to the centre of the map bounds before conversion.
//!
//! A motion is checked at states spaced so that no footprint point moves more than the
//! `check_resolution` [m] between two checks (translation plus rotation times the
//! footprint's half-diagonal); since the footprint is wider than the resolution, no curb or
//! obstacle can be stepped over. Every checked state must moreover keep half the resolution
//! *extra* clearance (from curbs too), so that the footprint between two checked states —
//! never farther than half the resolution from one of them — keeps the full margin: a path
//! valid at this resolution stays valid when re-checked at any finer one.

use parry2d::math::{Pose, Vector};
use parry2d::query;
use parry2d::shape::SharedShape;

use super::problem::Problem;
use crate::geometry::{P, Shape};
use crate::vehicle::{State, VehicleParams, bicycle_step};

/// What a footprint hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hit {
    /// Obstacle with this index in `Problem::obstacles`.
    Obstacle(usize),
    /// A curb (road edge).
    Curb,
    /// The map bounds.
    Bounds,
}

struct Entry {
    shape: SharedShape,
    pose: Pose,
    hit: Hit,
    margin: f32,
}

/// Validity checker over a chosen subset of the problem's obstacles (curbs always count).
pub struct Checker {
    vehicle: VehicleParams,
    origin: P,
    bounds: (P, P),
    entries: Vec<Entry>,
    grid: Vec<Vec<u32>>,
    cell: f64,
    nx: usize,
    ny: usize,
    footprint: SharedShape,
    resolution: f64,
    /// Extra clearance required at checked states, half the resolution [m].
    pad: f32,
}

impl Checker {
    /// Checker for the obstacles with indices in `considered`.
    pub fn new(problem: &Problem, considered: &[usize]) -> Self {
        Self::with_resolution(problem, considered, problem.config.check_resolution)
    }

    /// Checker with all of the problem's obstacles.
    pub fn all(problem: &Problem) -> Self {
        let all: Vec<usize> = (0..problem.obstacles.len()).collect();
        Self::new(problem, &all)
    }

    /// Checker with an explicit motion-check resolution [m].
    pub fn with_resolution(problem: &Problem, considered: &[usize], resolution: f64) -> Self {
        let (lo, hi) = problem.bounds;
        let origin = P::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0);
        let margin = problem.margin() as f32;
        let mut entries = Vec::new();
        for &i in considered {
            let Some(o) = problem.obstacles.get(i) else {
                continue;
            };
            if let Some((shape, pose)) = to_parry(&o.shape, origin) {
                entries.push(Entry {
                    shape,
                    pose,
                    hit: Hit::Obstacle(i),
                    margin,
                });
            }
        }
        for (a, b) in &problem.curbs {
            let a32 = Vector::new((a.x - origin.x) as f32, (a.y - origin.y) as f32);
            let b32 = Vector::new((b.x - origin.x) as f32, (b.y - origin.y) as f32);
            entries.push(Entry {
                shape: SharedShape::segment(a32, b32),
                pose: Pose::IDENTITY,
                hit: Hit::Curb,
                margin: problem.config.curb_margin as f32,
            });
        }
        // Grid broad phase: at most ~250k cells.
        let w = (hi.x - lo.x).max(1e-6);
        let h = (hi.y - lo.y).max(1e-6);
        let mut cell = 4.0_f64.max((w * h / 250_000.0).sqrt());
        if !cell.is_finite() {
            cell = 4.0;
        }
        let nx = ((w / cell).ceil() as usize).max(1);
        let ny = ((h / cell).ceil() as usize).max(1);
        let mut grid = vec![Vec::new(); nx * ny];
        for (k, e) in entries.iter().enumerate() {
            let aabb = e.shape.compute_aabb(&e.pose);
            let m = e.margin as f64 + 1e-3;
            let (x0, y0) = (
                aabb.mins.x as f64 + origin.x - m,
                aabb.mins.y as f64 + origin.y - m,
            );
            let (x1, y1) = (
                aabb.maxs.x as f64 + origin.x + m,
                aabb.maxs.y as f64 + origin.y + m,
            );
            let (i0, j0) = cell_of(lo, cell, nx, ny, x0, y0);
            let (i1, j1) = cell_of(lo, cell, nx, ny, x1, y1);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    grid[j * nx + i].push(k as u32);
                }
            }
        }
        let v = problem.vehicle;
        Checker {
            vehicle: v,
            origin,
            bounds: problem.bounds,
            entries,
            grid,
            cell,
            nx,
            ny,
            footprint: SharedShape::cuboid((v.length / 2.0) as f32, (v.width / 2.0) as f32),
            resolution: resolution.max(1e-3),
            pad: (resolution.max(1e-3) / 2.0) as f32,
        }
    }

    /// The vehicle this checker uses.
    pub fn vehicle(&self) -> &VehicleParams {
        &self.vehicle
    }

    /// Motion-check resolution [m].
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    fn candidates(&self, x0: f64, y0: f64, x1: f64, y1: f64, out: &mut Vec<u32>) {
        out.clear();
        let lo = self.bounds.0;
        let (i0, j0) = cell_of(lo, self.cell, self.nx, self.ny, x0, y0);
        let (i1, j1) = cell_of(lo, self.cell, self.nx, self.ny, x1, y1);
        for j in j0..=j1 {
            for i in i0..=i1 {
                out.extend_from_slice(&self.grid[j * self.nx + i]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The first thing the footprint at `s` violates, if any.
    pub fn hit(&self, s: &State) -> Option<Hit> {
        if !(s.x.is_finite() && s.y.is_finite() && s.heading.is_finite()) {
            return Some(Hit::Bounds);
        }
        let corners = self.vehicle.footprint_corners(s.x, s.y, s.heading);
        let (lo, hi) = self.bounds;
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for &(x, y) in &corners {
            if x < lo.x || x > hi.x || y < lo.y || y > hi.y {
                return Some(Hit::Bounds);
            }
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
        let (cx, cy) = self.vehicle.footprint_centre(s.x, s.y, s.heading);
        let pose = Pose::new(
            Vector::new((cx - self.origin.x) as f32, (cy - self.origin.y) as f32),
            s.heading as f32,
        );
        let mut cand = Vec::new();
        self.candidates(x0, y0, x1, y1, &mut cand);
        for k in cand {
            let e = &self.entries[k as usize];
            let d = match query::distance(&pose, self.footprint.as_ref(), &e.pose, e.shape.as_ref())
            {
                Ok(d) => d.distance,
                Err(_) => 0.0,
            };
            let bad = d < e.margin + self.pad;
            if bad {
                return Some(e.hit);
            }
        }
        None
    }

    /// Whether the footprint at `s` is valid.
    pub fn valid(&self, s: &State) -> bool {
        self.hit(s).is_none()
    }

    /// Smallest distance from the footprint at `s` to any considered obstacle [m]
    /// (curbs excluded; `f64::INFINITY` when there is none).
    pub fn clearance(&self, s: &State) -> f64 {
        let (cx, cy) = self.vehicle.footprint_centre(s.x, s.y, s.heading);
        let pose = Pose::new(
            Vector::new((cx - self.origin.x) as f32, (cy - self.origin.y) as f32),
            s.heading as f32,
        );
        self.entries
            .iter()
            .filter(|e| matches!(e.hit, Hit::Obstacle(_)))
            .map(|e| {
                query::distance(&pose, self.footprint.as_ref(), &e.pose, e.shape.as_ref())
                    .map(|d| d.distance as f64)
                    .unwrap_or(0.0)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Number of sub-steps needed to check a motion of length `d` [m] turning by `dpsi`.
    pub fn substeps(&self, d: f64, dpsi: f64) -> usize {
        // farthest footprint corner from the rear axle, the point states rotate about
        let v = &self.vehicle;
        let ahead = (v.length - v.rear_overhang())
            .abs()
            .max(v.rear_overhang().abs());
        let hd = ahead.hypot(v.width / 2.0);
        let sweep = d.abs() + dpsi.abs() * hd;
        ((sweep / self.resolution).ceil() as usize).clamp(1, 100_000)
    }

    /// Dense states along the bicycle arc from `from` driven with signed speed `v`
    /// [m/s] and steering `steer` [rad] for `dt` [s]; the last state is the arc's end.
    pub fn arc_states(&self, from: &State, v: f64, steer: f64, dt: f64) -> Vec<State> {
        let l = self.vehicle.wheelbase;
        let d = v * dt;
        let n = self.substeps(d, d * steer.tan() / l);
        let h = dt / n as f64;
        let mut out = Vec::with_capacity(n);
        let mut s = *from;
        for _ in 0..n {
            s = bicycle_step(&s, v, steer, l, h);
            out.push(s);
        }
        out
    }

    /// Whether the bicycle arc is valid at every checked state (the start excluded).
    pub fn arc_valid(&self, from: &State, v: f64, steer: f64, dt: f64) -> bool {
        self.arc_states(from, v, steer, dt)
            .iter()
            .all(|s| self.valid(s))
    }

    /// Whether `a → b` is a drivable straight join: they coincide within 1 cm, or the bearing
    /// from `a` to `b` is within [`super::JOIN_HEADING_TOL`] of both headings (so the join
    /// drives forward and never sideways).
    pub fn join_is_forward(a: &State, b: &State) -> bool {
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        if dx.hypot(dy) < 0.01 {
            return true;
        }
        let bearing = dy.atan2(dx);
        let tol = super::JOIN_HEADING_TOL;
        crate::vehicle::wrap_angle(bearing - a.heading).abs() <= tol
            && crate::vehicle::wrap_angle(bearing - b.heading).abs() <= tol
    }

    /// Dense states along the straight join from `a` to `b` as a polyline follower drives
    /// it: turning at `a` from its heading to the join's bearing, along the segment with that
    /// bearing, and turning at `b` to its heading (position and heading sub-stepped at the
    /// resolution). A join shorter than 1 cm interpolates the heading in place.
    pub fn join_states(&self, a: &State, b: &State) -> Vec<State> {
        let d = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2)).sqrt();
        let lerp = |from: &State, to: &State, n: usize, out: &mut Vec<State>| {
            let dpsi = crate::vehicle::wrap_angle(to.heading - from.heading);
            for k in 1..=n {
                let f = k as f64 / n as f64;
                out.push(State {
                    x: from.x + (to.x - from.x) * f,
                    y: from.y + (to.y - from.y) * f,
                    heading: crate::vehicle::wrap_angle(from.heading + dpsi * f),
                    speed: from.speed + (to.speed - from.speed) * f,
                });
            }
        };
        let mut out = Vec::new();
        if d < 0.01 {
            let n = self.substeps(d, crate::vehicle::wrap_angle(b.heading - a.heading));
            lerp(a, b, n, &mut out);
            return out;
        }
        let bearing = (b.y - a.y).atan2(b.x - a.x);
        let a1 = State {
            heading: bearing,
            ..*a
        };
        let b1 = State {
            heading: bearing,
            ..*b
        };
        let n0 = self.substeps(0.0, crate::vehicle::wrap_angle(bearing - a.heading));
        lerp(a, &a1, n0, &mut out);
        lerp(&a1, &b1, self.substeps(d, 0.0), &mut out);
        let n2 = self.substeps(0.0, crate::vehicle::wrap_angle(b.heading - bearing));
        lerp(&b1, b, n2, &mut out);
        out
    }

    /// The first dense state (index) in `states` that is invalid, with what it hit.
    pub fn first_hit(&self, states: &[State]) -> Option<(usize, Hit)> {
        states
            .iter()
            .enumerate()
            .find_map(|(i, s)| self.hit(s).map(|h| (i, h)))
    }
}

fn cell_of(lo: P, cell: f64, nx: usize, ny: usize, x: f64, y: f64) -> (usize, usize) {
    let i = ((x - lo.x) / cell).floor();
    let j = ((y - lo.y) / cell).floor();
    let ci = if i.is_finite() {
        i.clamp(0.0, (nx - 1) as f64)
    } else {
        0.0
    };
    let cj = if j.is_finite() {
        j.clamp(0.0, (ny - 1) as f64)
    } else {
        0.0
    };
    (ci as usize, cj as usize)
}

/// Converts a world shape to a parry shape and pose relative to `origin`.
pub fn to_parry(shape: &Shape, origin: P) -> Option<(SharedShape, Pose)> {
    match shape {
        Shape::Circle { center, radius } => Some((
            SharedShape::ball(*radius as f32),
            Pose::translation((center.x - origin.x) as f32, (center.y - origin.y) as f32),
        )),
        Shape::Polygon(pts) => {
            let c = shape.center();
            let local: Vec<Vector> = pts
                .iter()
                .map(|p| Vector::new((p.x - c.x) as f32, (p.y - c.y) as f32))
                .collect();
            let s = SharedShape::convex_hull(&local)?;
            Some((
                s,
                Pose::translation((c.x - origin.x) as f32, (c.y - origin.y) as f32),
            ))
        }
    }
}
