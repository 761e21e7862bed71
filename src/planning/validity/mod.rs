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
//!
//! The states of one motion are best asked through a [`seq::SeqCheck`]: it gives the same
//! verdicts, but a valid state's measured slack to everything nearby certifies the
//! following states that stay within it, without testing entries again.

use std::sync::Arc;

use parry2d::math::{Pose, Vector};
use parry2d::query;
use parry2d::shape::SharedShape;

mod clearance;
pub mod convex;
pub mod explain;
mod grid;
mod pretest;
pub mod seq;
pub mod traits;
mod verify;

pub use traits::{Constraint, Hit, MotionValidator, StateValidityChecker};

use grid::{CandBuf, cell_of};
use pretest::{
    PRETEST_ABS, PRETEST_MAX_VERTICES, PRETEST_REL, convex_distance, point_polygon_distance,
};

use super::problem::Problem;
use crate::geometry::{P, Shape};
use crate::vehicle::{State, VehicleParams};

/// A footprint as [`Checker::hit`] sees it ([`Checker::foot`]).
struct Foot {
    /// World bounding box of the corners: x0, y0, x1, y1 [m].
    aabb: [f64; 4],
    /// parry's f32 centre (origin-relative) [m].
    tx: f32,
    ty: f32,
    /// The corners the pre-test measures (origin-relative, from the f32 centre) [m].
    rect: [[f64; 2]; 4],
    rlo: [f64; 2],
    rhi: [f64; 2],
}

/// What the pre-test measured of an entry: its box gap (x, y), its f64 distance, or
/// nothing (a shape it cannot measure, left to parry) [m].
#[derive(Debug, Clone, Copy)]
enum Measured {
    Box(f64, f64),
    Dist(f64),
    Unknown,
}

struct Entry {
    shape: SharedShape,
    pose: Pose,
    hit: Hit,
    margin: f32,
    /// The same geometry in f64 (origin-relative), for the conservative pre-test.
    geom: Geom,
    /// Its bounding box (origin-relative) [m].
    lo: [f64; 2],
    hi: [f64; 2],
}

/// An entry's parry geometry converted to f64, origin-relative: what [`Checker::hit`]'s
/// exact pre-test measures before (rarely) asking parry.
enum Geom {
    Poly(Vec<[f64; 2]>),
    Seg([f64; 2], [f64; 2]),
    Ball([f64; 2], f64),
}

impl Geom {
    /// From a parry shape and pose, as parry sees them (f32 values widened to f64).
    fn of(shape: &SharedShape, pose: &Pose) -> Geom {
        let (t, r) = (pose.translation, pose.rotation);
        let world = |v: Vector| {
            let (c, s) = (r.re as f64, r.im as f64);
            let (x, y) = (v.x as f64, v.y as f64);
            [t.x as f64 + c * x - s * y, t.y as f64 + s * x + c * y]
        };
        if let Some(b) = shape.as_ball() {
            Geom::Ball(world(Vector::ZERO), b.radius as f64)
        } else if let Some(sg) = shape.as_segment() {
            Geom::Seg(world(sg.a), world(sg.b))
        } else if let Some(cp) = shape.as_convex_polygon() {
            Geom::Poly(cp.points().iter().map(|&v| world(v)).collect())
        } else {
            // Unknown shape: an empty polygon makes the pre-test defer to parry.
            Geom::Poly(Vec::new())
        }
    }

    fn aabb(&self) -> ([f64; 2], [f64; 2]) {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut add = |p: &[f64; 2], r: f64| {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k] - r);
                hi[k] = hi[k].max(p[k] + r);
            }
        };
        match self {
            Geom::Poly(v) => v.iter().for_each(|p| add(p, 0.0)),
            Geom::Seg(a, b) => {
                add(a, 0.0);
                add(b, 0.0);
            }
            Geom::Ball(c, r) => add(c, *r),
        }
        (lo, hi)
    }

    /// Euclidean distance from the rectangle `rect` (4 corners, in order) to this geometry,
    /// 0 when they overlap; `None` when the pre-test cannot tell (unknown shape).
    fn distance_to_rect(&self, rect: &[[f64; 2]; 4]) -> Option<f64> {
        match self {
            Geom::Ball(c, r) => Some((point_polygon_distance(c, rect) - r).max(0.0)),
            Geom::Seg(a, b) => Some(convex_distance(rect, &[*a, *b])),
            // the pre-test's separating-axis overlap costs O(n²) in the vertices; parry's GJK
            // costs O(n) per iteration, so fine polygons (a 1000-vertex disc) go to parry
            Geom::Poly(v) if v.len() >= 3 && v.len() <= PRETEST_MAX_VERTICES => {
                Some(convex_distance(rect, v))
            }
            Geom::Poly(_) => None,
        }
    }

    /// Whether [`Geom::distance_to_rect`] measures this geometry (else it says `None`).
    fn distance_to_rect_known(&self) -> bool {
        match self {
            Geom::Ball(..) | Geom::Seg(..) => true,
            Geom::Poly(v) => v.len() >= 3 && v.len() <= PRETEST_MAX_VERTICES,
        }
    }
}

impl Entry {
    fn new(shape: SharedShape, pose: Pose, hit: Hit, margin: f32) -> Self {
        let geom = Geom::of(&shape, &pose);
        let (lo, hi) = geom.aabb();
        Entry {
            shape,
            pose,
            hit,
            margin,
            geom,
            lo,
            hi,
        }
    }
}

/// Validity checker over a chosen subset of the problem's obstacles (curbs always count).
pub struct Checker {
    vehicle: VehicleParams,
    origin: P,
    bounds: (P, P),
    /// Lower-left corner of the broad-phase grid [m].
    grid_lo: P,
    /// Obstacle and curb entries, shared by every view of this checker.
    entries: Arc<[Entry]>,
    /// Entry indices per grid cell, shared likewise.
    grid: Arc<[Vec<u32>]>,
    /// Which entries this view considers (`None`: all).
    mask: Option<Arc<[bool]>>,
    cell: f64,
    nx: usize,
    ny: usize,
    footprint: SharedShape,
    /// The footprint's half extents as parry has them (f32 widened) [m].
    half_extents: (f64, f64),
    resolution: f64,
    /// Extra clearance required at checked states, half the resolution [m].
    pad: f32,
    /// Cross-check every pre-test decision against parry (debug builds, and
    /// [`Checker::verifying`]).
    verify_pretest: bool,
    /// The problem's injected constraint, if any.
    constraint: Option<Constraint>,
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
            let (shape, pose) = to_parry(&o.shape, origin);
            entries.push(Entry::new(shape, pose, Hit::Obstacle(i), margin));
        }
        for (a, b) in &problem.curbs {
            let a32 = Vector::new((a.x - origin.x) as f32, (a.y - origin.y) as f32);
            let b32 = Vector::new((b.x - origin.x) as f32, (b.y - origin.y) as f32);
            entries.push(Entry::new(
                SharedShape::segment(a32, b32),
                Pose::IDENTITY,
                Hit::Curb,
                problem.config.curb_margin as f32,
            ));
        }
        // Grid broad phase over the problem's region, at most ~250k cells. Entries and
        // queries outside it are clamped to its edge cells alike (a monotone map keeps every
        // overlap), so the broad phase stays exact everywhere in the bounds.
        let (lo, hi) = problem.region();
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
        let pad = (resolution.max(1e-3) / 2.0) as f32;
        Checker {
            vehicle: v,
            origin,
            bounds: problem.bounds,
            grid_lo: lo,
            entries: entries.into(),
            grid: grid.into(),
            mask: None,
            cell,
            nx,
            ny,
            footprint: SharedShape::cuboid((v.length / 2.0) as f32, (v.width / 2.0) as f32),
            half_extents: (
                (v.length / 2.0) as f32 as f64,
                (v.width / 2.0) as f32 as f64,
            ),
            resolution: resolution.max(1e-3),
            pad,
            verify_pretest: cfg!(debug_assertions),
            constraint: problem.constraint.clone(),
        }
    }

    /// A view of this checker that considers only the obstacles with indices in
    /// `considered` (curbs, bounds and the constraint as before). It shares the broad phase
    /// and the converted shapes, so it costs one flag per entry, and it says valid exactly
    /// where a checker built for `considered` would (pRRT-Connect's obstacle subsets).
    pub fn considering(&self, considered: &[usize]) -> Checker {
        let mask: Vec<bool> = self
            .entries
            .iter()
            .map(|e| match e.hit {
                Hit::Obstacle(i) => considered.contains(&i),
                _ => true,
            })
            .collect();
        Checker {
            entries: Arc::clone(&self.entries),
            grid: Arc::clone(&self.grid),
            mask: Some(mask.into()),
            constraint: self.constraint.clone(),
            footprint: self.footprint.clone(),
            ..*self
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

    /// The grid cells a box touches: (i0, j0, i1, j1), clamped into the grid.
    #[inline]
    fn cell_range(&self, x0: f64, y0: f64, x1: f64, y1: f64) -> (usize, usize, usize, usize) {
        let lo = self.grid_lo;
        let (i0, j0) = cell_of(lo, self.cell, self.nx, self.ny, x0, y0);
        let (i1, j1) = cell_of(lo, self.cell, self.nx, self.ny, x1, y1);
        (i0, j0, i1, j1)
    }

    fn candidates(&self, x0: f64, y0: f64, x1: f64, y1: f64, out: &mut CandBuf) {
        self.candidates_in(self.cell_range(x0, y0, x1, y1), out);
    }

    /// The entries of the cells (i0, j0, i1, j1), ascending, each once.
    fn candidates_in(&self, (i0, j0, i1, j1): (usize, usize, usize, usize), out: &mut CandBuf) {
        out.clear();
        for j in j0..=j1 {
            for i in i0..=i1 {
                out.extend_from_slice(&self.grid[j * self.nx + i]);
            }
        }
        out.sort_dedup();
    }

    /// The first thing the footprint at `s` violates, if any.
    pub fn hit(&self, s: &State) -> Option<Hit> {
        self.hit_sc(s, None)
    }

    /// [`Checker::hit`] given `s.heading.sin_cos()` if known.
    fn hit_sc(&self, s: &State, sc: Option<(f64, f64)>) -> Option<Hit> {
        match self.foot(s, sc) {
            Ok(f) => self.hit_foot(s, &f),
            Err(h) => Some(h),
        }
    }

    /// The footprint at `s` as the queries see it; `Err(Hit::Bounds)` when a corner leaves
    /// the bounds or `s` is not finite.
    #[inline]
    fn foot(&self, s: &State, sc: Option<(f64, f64)>) -> Result<Foot, Hit> {
        if !(s.x.is_finite() && s.y.is_finite() && s.heading.is_finite()) {
            return Err(Hit::Bounds);
        }
        // `VehicleParams::footprint_corners` and `footprint_centre`, with one sin/cos
        let v = &self.vehicle;
        let (sn, cs) = sc.unwrap_or_else(|| s.heading.sin_cos());
        let off = v.centre_offset();
        let (cx, cy) = (s.x + off * cs, s.y + off * sn);
        let (hl, hw) = (v.length / 2.0, v.width / 2.0);
        let at = |a: f64, b: f64| (cx + a * cs - b * sn, cy + a * sn + b * cs);
        let corners = [at(-hl, hw), at(-hl, -hw), at(hl, -hw), at(hl, hw)];
        let (lo, hi) = self.bounds;
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for &(x, y) in &corners {
            if x < lo.x || x > hi.x || y < lo.y || y > hi.y {
                return Err(Hit::Bounds);
            }
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
        let (tx, ty) = ((cx - self.origin.x) as f32, (cy - self.origin.y) as f32);
        // The footprint as parry sees it (f32 centre and half extents; the f64 rotation
        // differs from parry's f32 one by far less than the pre-test's slack), in f64.
        let rect = {
            let (tx, ty) = (tx as f64, ty as f64);
            let (hx, hy) = self.half_extents;
            let at = |a: f64, b: f64| [tx + cs * a - sn * b, ty + sn * a + cs * b];
            [at(-hx, hy), at(-hx, -hy), at(hx, -hy), at(hx, hy)]
        };
        let (mut rlo, mut rhi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &rect {
            for k in 0..2 {
                rlo[k] = rlo[k].min(p[k]);
                rhi[k] = rhi[k].max(p[k]);
            }
        }
        Ok(Foot {
            aabb: [x0, y0, x1, y1],
            tx,
            ty,
            rect,
            rlo,
            rhi,
        })
    }

    /// The first thing the footprint `f` (at `s`, within the bounds) violates, if any.
    fn hit_foot(&self, s: &State, f: &Foot) -> Option<Hit> {
        let [x0, y0, x1, y1] = f.aabb;
        let mut buf = CandBuf::new();
        self.candidates(x0, y0, x1, y1, &mut buf);
        for &k in buf.as_slice() {
            if self.mask.as_ref().is_some_and(|m| !m[k as usize]) {
                continue;
            }
            let e = &self.entries[k as usize];
            if self.entry_bad(s, f, e).0 {
                return Some(e.hit);
            }
        }
        self.constraint_hit(s)
    }

    /// [`Hit::Constraint`] when the problem's constraint fails at `s`.
    fn constraint_hit(&self, s: &State) -> Option<Hit> {
        match &self.constraint {
            Some(c) if !c.holds(s) => Some(Hit::Constraint),
            _ => None,
        }
    }

    /// parry's verdict: whether the footprint at `pose` comes closer than `thr` to `e`.
    fn parry_bad(&self, pose: &Pose, e: &Entry, thr: f32) -> bool {
        let d = match query::distance(pose, self.footprint.as_ref(), &e.pose, e.shape.as_ref()) {
            Ok(d) => d.distance,
            Err(_) => 0.0,
        };
        d < thr
    }

    /// Conservative exact pre-test of [`Checker::parry_bad`]: `Some(verdict)` when the f64
    /// distance is clear of the threshold by more than parry's tolerance and rounding could
    /// account for, `None` when parry must decide; with what it measured.
    fn pretest(
        &self,
        e: &Entry,
        rect: &[[f64; 2]; 4],
        rlo: [f64; 2],
        rhi: [f64; 2],
        thr: f64,
    ) -> (Option<bool>, Measured) {
        let clear = thr + PRETEST_ABS;
        // bounding-box gap: a lower bound on the distance
        let gx = (e.lo[0] - rhi[0]).max(rlo[0] - e.hi[0]).max(0.0);
        let gy = (e.lo[1] - rhi[1]).max(rlo[1] - e.hi[1]).max(0.0);
        if gx >= clear || gy >= clear || gx * gx + gy * gy >= clear * clear {
            return (Some(false), Measured::Box(gx, gy));
        }
        let Some(d) = e.geom.distance_to_rect(rect) else {
            return (None, Measured::Unknown);
        };
        let verdict = if d >= clear {
            Some(false)
        } else if d <= thr * (1.0 - PRETEST_REL) - PRETEST_ABS {
            Some(true)
        } else {
            None
        };
        (verdict, Measured::Dist(d))
    }

    /// Whether entry `e` violates the footprint `f` at `s` (the pre-test, parry where it
    /// cannot tell), with what the pre-test measured.
    fn entry_bad(&self, s: &State, f: &Foot, e: &Entry) -> (bool, Measured) {
        let pose = || Pose::new(Vector::new(f.tx, f.ty), s.heading as f32);
        let thr = e.margin + self.pad;
        let (verdict, m) = self.pretest(e, &f.rect, f.rlo, f.rhi, thr as f64);
        let bad = match verdict {
            Some(b) => {
                if self.verify_pretest {
                    self.verify_verdict(&pose(), s, f, e, thr, (b, m));
                }
                b
            }
            None => self.parry_bad(&pose(), e, thr),
        };
        (bad, m)
    }

    /// This checker with every pre-test decision cross-checked against parry: a query
    /// panics where the f64 pre-test disagrees with parry and with an independent f64
    /// distance (`verify.rs`; always on in debug builds; the release-build test suite turns
    /// it on with this).
    pub fn verifying(mut self) -> Self {
        self.verify_pretest = true;
        self
    }

    /// Whether the footprint at `s` is valid.
    pub fn valid(&self, s: &State) -> bool {
        self.hit(s).is_none()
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
        self.arc_iter(from, v, steer, dt).map(|(s, _)| s).collect()
    }

    /// The states of [`Checker::arc_states`] one at a time, each with the sine and cosine
    /// of its heading when they are known for free (for [`seq::SeqCheck::valid_sc`]).
    pub(crate) fn arc_iter(&self, from: &State, v: f64, steer: f64, dt: f64) -> ArcStates {
        let l = self.vehicle.wheelbase;
        let d = v * dt;
        let n = self.substeps(d, d * steer.tan() / l);
        let h = dt / n as f64;
        // `bicycle_step(&s, v, steer, l, h)` with its per-call constants hoisted
        let kappa = steer.tan() / l;
        let ds = v * h;
        ArcStates {
            s: *from,
            v,
            kappa,
            d: ds,
            dpsi: kappa * ds,
            left: n,
            sc: None,
        }
    }

    /// Whether `a → b` is a drivable straight join: they coincide within 1 cm, or the bearing
    /// from `a` to `b` is within [`super::params::JOIN_HEADING_TOL`] of both headings (so the join
    /// drives forward and never sideways).
    pub fn join_is_forward(a: &State, b: &State) -> bool {
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        if dx.hypot(dy) < 0.01 {
            return true;
        }
        let bearing = dy.atan2(dx);
        let tol = super::params::JOIN_HEADING_TOL;
        crate::vehicle::wrap_angle(bearing - a.heading).abs() <= tol
            && crate::vehicle::wrap_angle(bearing - b.heading).abs() <= tol
    }

    /// Dense states along the straight join from `a` to `b` as a polyline follower drives
    /// it: turning at `a` from its heading to the join's bearing, along the segment with that
    /// bearing, and turning at `b` to its heading (position and heading sub-stepped at the
    /// resolution). A join shorter than 1 cm interpolates the heading in place.
    pub fn join_states(&self, a: &State, b: &State) -> Vec<State> {
        let mut out = Vec::new();
        self.join_states_into(a, b, &mut out);
        out
    }

    /// [`Checker::join_states`], appended to `out`.
    pub fn join_states_into(&self, a: &State, b: &State, out: &mut Vec<State>) {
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
        if d < 0.01 {
            let n = self.substeps(d, crate::vehicle::wrap_angle(b.heading - a.heading));
            lerp(a, b, n, out);
            return;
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
        lerp(a, &a1, n0, out);
        lerp(&a1, &b1, self.substeps(d, 0.0), out);
        let n2 = self.substeps(0.0, crate::vehicle::wrap_angle(b.heading - bearing));
        lerp(&b1, b, n2, out);
    }
}

/// Dense states along a bicycle arc ([`Checker::arc_iter`]): each is
/// [`crate::vehicle::arc_step`] (the integrator `bicycle_step` uses) of the previous one, with `tan δ` computed once per arc and the sine and
/// cosine of a heading reused from the step that produced it whenever wrapping left that
/// heading bit-for-bit unchanged.
pub(crate) struct ArcStates {
    s: State,
    v: f64,
    kappa: f64,
    d: f64,
    dpsi: f64,
    left: usize,
    /// `s.heading.sin_cos()`, when known.
    sc: Option<(f64, f64)>,
}

impl Iterator for ArcStates {
    type Item = (State, Option<(f64, f64)>);

    fn next(&mut self) -> Option<Self::Item> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let (s, sc) =
            crate::vehicle::arc_step(&self.s, self.v, self.kappa, self.d, self.dpsi, self.sc);
        self.s = s;
        self.sc = sc;
        Some((self.s, sc))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.left, Some(self.left))
    }
}

impl ExactSizeIterator for ArcStates {}

/// Converts a world shape to a parry shape and pose relative to `origin`; never fails, so
/// every obstacle is seen (polygons through [`convex::convex_shape`], every vertex kept).
pub fn to_parry(shape: &Shape, origin: P) -> (SharedShape, Pose) {
    match shape {
        Shape::Circle { center, radius } => (
            SharedShape::ball(*radius as f32),
            Pose::translation((center.x - origin.x) as f32, (center.y - origin.y) as f32),
        ),
        Shape::Polygon(pts) => {
            let c = shape.center();
            let local: Vec<Vector> = pts
                .iter()
                .map(|p| Vector::new((p.x - c.x) as f32, (p.y - c.y) as f32))
                .collect();
            (
                convex::convex_shape(&local),
                Pose::translation((c.x - origin.x) as f32, (c.y - origin.y) as f32),
            )
        }
    }
}

impl StateValidityChecker for Checker {
    fn hit(&self, s: &State) -> Option<Hit> {
        Checker::hit(self, s)
    }
}

impl MotionValidator for Checker {
    fn first_invalid(&self, states: &[State]) -> Option<(usize, Hit)> {
        self.first_hit(states)
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_adversarial;
