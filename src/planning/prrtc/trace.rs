//! What pRRT-Connect records of its construction, for pictures and reports.

use crate::geometry::P;
use crate::planning::solution::Solution;

/// The intermediate-goal construction of pRRT-Connect, for pictures and reports: the
/// [`Solution::details_of`] of its plans.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// The first, obstacle-free pRRT path.
    pub initial_path: Vec<P>,
    /// Names of the hindering obstacles, in the order they were found.
    pub hindering: Vec<String>,
    /// Points of interest of the hindering obstacles.
    pub points_of_interest: Vec<P>,
    /// Safety circles (centre, radius) [m].
    pub safety_circles: Vec<(P, f64)>,
    /// Tangent lines (from, tangent point) [m].
    pub tangents: Vec<(P, P)>,
    /// Every candidate intermediate goal.
    pub intermediate_goals: Vec<P>,
    /// The intermediate goals that were used.
    pub chosen_goals: Vec<P>,
}

impl Trace {
    /// The trace of a solution; empty unless pRRT-Connect made it.
    pub fn of(sol: &Solution) -> &Trace {
        static EMPTY: Trace = Trace {
            initial_path: Vec::new(),
            hindering: Vec::new(),
            points_of_interest: Vec::new(),
            safety_circles: Vec::new(),
            tangents: Vec::new(),
            intermediate_goals: Vec::new(),
            chosen_goals: Vec::new(),
        };
        sol.details_of::<Trace>().unwrap_or(&EMPTY)
    }
}
