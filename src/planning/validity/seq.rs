//! Checking the dense states of one motion in order, with certificates (the speed issue):
//! a valid state's footprint is *certified* free by a slack σ [m] — every entry that could
//! come near is farther than its threshold by more than σ (as the f64 pre-test measures it,
//! within the pre-test's own decision rule), and every corner is more than σ inside the
//! bounds — and a later state whose footprint corners each lie within σ of the certified
//! ones needs no entry tests: the pre-test would say "clear" for every entry there. Only the
//! problem's constraint is checked.
//!
//! Why the verdict is [`Checker::valid`]'s, bit for bit: the footprint is the convex hull
//! of its corners, so moving every corner by at most δ moves every footprint point by at
//! most δ, and every distance shrinks by at most δ. An entry whose f64 distance (or box
//! gap) was clear of the threshold by σ > δ is still clear at the new footprint, so the
//! pre-test decides it `Some(false)` there (its box test or its distance test, whichever
//! runs), as the full query would. Entries outside the grid cells of the footprint's box
//! are at least as far as the box is from those cells' outer boundary. Entries the
//! pre-test cannot measure (polygons of more than 32 vertices) certify only by their box
//! gap (divided by √2, since each box side moves by at most δ). A corner at distance r from
//! the state's reference point moves by at most |Δp| + r·|Δψ| between two states, which is
//! the δ used (no sine or cosine is needed for a certified state). The f32 rounding of the
//! pre-test's centre and f64 rounding are taken off σ ([`CERT_ROUNDING`], and terms relative
//! to the origin-relative and to the world coordinates, [`WORLD_ROUNDING`]).

use super::grid::CandBuf;
use super::pretest::PRETEST_ABS;
use super::{Checker, Foot, Hit, Measured};
use crate::vehicle::State;

/// The largest slack a certificate gives [m] (a motion's states are a few centimetres to
/// a decimetre apart).
pub const CERT_REACH: f64 = 1.0;
/// Subtracted from every certificate: far more than the f64 rounding of the distances at
/// map coordinates (the entries are origin-relative) [m].
const CERT_ROUNDING: f64 = 1e-6;
/// Per metre of a state's world coordinates, subtracted from its certificate: 64 ulps,
/// far more than the rounding of its corners (maps far from the origin; a hostile review
/// found the bounds test rounding past a fixed slack at 10¹² m).
const WORLD_ROUNDING: f64 = 64.0 * f64::EPSILON;

/// A [`Checker`] asked about the states of one motion in order (see the module docs):
/// [`SeqCheck::valid_sc`] says what [`Checker::valid`] says.
pub struct SeqCheck<'a> {
    checker: &'a Checker,
    /// The farthest footprint corner from a state's reference point [m].
    reach: f64,
    /// The last certified state.
    anchor: Option<Anchor>,
    /// States decided by a certificate (no entry tests).
    certified: usize,
}

/// A certified state: its pose, and the slack σ [m] its footprint's corners may move by
/// (entries and bounds), less the rounding of the f32 centre the pre-test uses.
#[derive(Debug, Clone, Copy)]
struct Anchor {
    x: f64,
    y: f64,
    heading: f64,
    slack: f64,
}

impl<'a> SeqCheck<'a> {
    /// A sequence check with no certificate yet.
    pub fn new(checker: &'a Checker) -> Self {
        Self {
            checker,
            reach: checker.corner_reach(),
            anchor: None,
            certified: 0,
        }
    }

    /// The checker asked.
    pub fn checker(&self) -> &'a Checker {
        self.checker
    }

    /// How many states so far were decided by a certificate, without entry tests.
    pub fn certified(&self) -> usize {
        self.certified
    }

    /// [`Checker::valid`] at `s`.
    pub fn valid(&mut self, s: &State) -> bool {
        self.valid_sc(s, None)
    }

    /// [`Checker::valid`] at `s`, given `s.heading.sin_cos()` if known.
    pub fn valid_sc(&mut self, s: &State, sc: Option<(f64, f64)>) -> bool {
        self.hit_sc(s, sc).is_none()
    }

    /// [`Checker::hit`] at `s`: the same first violation.
    pub fn hit(&mut self, s: &State) -> Option<Hit> {
        self.hit_sc(s, None)
    }

    /// [`Checker::hit`] at `s`, given `s.heading.sin_cos()` if known.
    pub fn hit_sc(&mut self, s: &State, sc: Option<(f64, f64)>) -> Option<Hit> {
        let c = self.checker;
        if let Some(a) = &self.anchor {
            // every corner moves by at most the reference point's move plus the turn times
            // the corner's distance from it (|2 sin(Δψ/2)| ≤ |Δψ|); NaN never certifies
            let (dx, dy) = (s.x - a.x, s.y - a.y);
            let moved = (dx * dx + dy * dy).sqrt() + self.reach * (s.heading - a.heading).abs();
            if moved < a.slack {
                self.certified += 1;
                return c.constraint_hit(s);
            }
        }
        let f = match c.foot(s, sc) {
            Ok(f) => f,
            Err(h) => return Some(h),
        };
        let (hit, slack) = c.hit_certified(s, &f);
        if hit.is_some() {
            self.anchor = None;
            return hit;
        }
        // the pre-test's corners come from the f32 centre: each certified and later state's
        // rounding (≤ 2⁻²⁴ of the coordinate per axis) is taken off the slack; so is the f64
        // rounding of corners computed at the state's own (world) coordinates, which the
        // bounds test sees and the origin-relative centre inherits (a few ulps of them)
        let round = 4e-7 * (f.tx.abs() as f64 + f.ty.abs() as f64 + 1.0)
            + WORLD_ROUNDING * (s.x.abs() + s.y.abs() + self.reach);
        let ([x0, y0, x1, y1], (lo, hi)) = (f.aabb, c.bounds);
        let bounds_gap = (x0 - lo.x).min(y0 - lo.y).min(hi.x - x1).min(hi.y - y1);
        let slack = slack.min(bounds_gap - CERT_ROUNDING) - round;
        self.anchor = (slack > 0.0).then_some(Anchor {
            x: s.x,
            y: s.y,
            heading: s.heading,
            slack,
        });
        None
    }
}

impl Checker {
    /// [`Checker::hit_foot`], and when valid, the slack σ [m] by which every entry is
    /// clear at `f` (0 when none can be certified; see the module docs), in the same pass:
    /// the entries of the footprint box's grid cells are measured as they are tested, and
    /// every other entry's (margin-grown) box lies outside those cells, so it is at least
    /// as far as the footprint box is from the cells' outer boundary (infinitely far where
    /// the cells reach the grid's edge: entries beyond it are clamped into the edge cells).
    fn hit_certified(&self, s: &State, f: &Foot) -> (Option<Hit>, f64) {
        let [x0, y0, x1, y1] = f.aabb;
        let (i0, j0, i1, j1) = self.cell_range(x0, y0, x1, y1);
        let outside = self.beyond_cells(f.aabb, (i0, j0, i1, j1));
        // an entry's grid box is its parry box grown by its margin + 1e-3, and its pre-test
        // threshold is margin + pad + 1e-3; the pre-test's corners (from the f32 centre)
        // and parry's boxes differ from the world ones by far less than 1e-3 m
        let mut slack = (outside - self.pad as f64 - 2e-3).min(CERT_REACH);
        let mut buf = CandBuf::new();
        self.candidates_in((i0, j0, i1, j1), &mut buf);
        for &k in buf.as_slice() {
            if self.mask.as_ref().is_some_and(|m| !m[k as usize]) {
                continue;
            }
            let e = &self.entries[k as usize];
            let (bad, m) = self.entry_bad(s, f, e);
            if bad {
                return (Some(e.hit), 0.0);
            }
            if slack > 0.0 {
                let clear = (e.margin + self.pad) as f64 + PRETEST_ABS;
                let es = match m {
                    Measured::Box(gx, gy) => {
                        let s = (gx * gx + gy * gy).sqrt() - clear;
                        if e.geom.distance_to_rect_known() {
                            s
                        } else {
                            s / std::f64::consts::SQRT_2
                        }
                    }
                    Measured::Dist(d) => d - clear,
                    Measured::Unknown => 0.0,
                };
                slack = slack.min(es);
            }
        }
        match self.constraint_hit(s) {
            Some(h) => (Some(h), 0.0),
            None => (None, (slack - CERT_ROUNDING).max(0.0)),
        }
    }
}

impl Checker {
    /// Whether the bicycle arc is valid at every checked state (the start excluded).
    pub fn arc_valid(&self, from: &State, v: f64, steer: f64, dt: f64) -> bool {
        let mut seq = SeqCheck::new(self);
        self.arc_states(from, v, steer, dt)
            .iter()
            .all(|s| seq.valid(s))
    }

    /// The first dense state (index) in `states` that is invalid, with what it hit.
    pub fn first_hit(&self, states: &[State]) -> Option<(usize, Hit)> {
        let mut seq = SeqCheck::new(self);
        states
            .iter()
            .enumerate()
            .find_map(|(i, s)| seq.hit(s).map(|h| (i, h)))
    }

    /// How far the world box (x0, y0, x1, y1) lies inside the outer boundary of the grid
    /// cells (i0, j0, i1, j1) [m]: an entry in none of those cells has its grid box (its
    /// parry box grown by its margin + 1 mm) at least this far away. Infinite towards a
    /// side where the cells reach the grid's edge (entries beyond it are clamped into the
    /// edge cells).
    #[inline]
    pub(super) fn beyond_cells(
        &self,
        [x0, y0, x1, y1]: [f64; 4],
        (i0, j0, i1, j1): (usize, usize, usize, usize),
    ) -> f64 {
        let (lo, cell) = (self.grid_lo, self.cell);
        let side = |at_edge: bool, gap: f64| if at_edge { f64::INFINITY } else { gap };
        side(i0 == 0, x0 - (lo.x + i0 as f64 * cell))
            .min(side(j0 == 0, y0 - (lo.y + j0 as f64 * cell)))
            .min(side(i1 + 1 >= self.nx, lo.x + (i1 + 1) as f64 * cell - x1))
            .min(side(j1 + 1 >= self.ny, lo.y + (j1 + 1) as f64 * cell - y1))
    }

    /// The farthest a footprint corner (as the bounds test or the pre-test sees it) lies
    /// from the state's reference point (the rear axle) [m].
    fn corner_reach(&self) -> f64 {
        let v = &self.vehicle;
        let (hl, hw) = (
            (v.length / 2.0).max(self.half_extents.0),
            (v.width / 2.0).max(self.half_extents.1),
        );
        (v.centre_offset().abs() + hl).hypot(hw)
    }
}
