//! What a Hybrid A* search did, kept in [`crate::planning::solution::Solution::details`].

/// Why the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Ending {
    /// A goal node was popped: the cheapest path the search knows.
    Solved,
    /// The budget ran out after a goal node was found (it is returned).
    BudgetWithPath,
    /// The start cannot reach the destination in the 2-D grid: no path exists.
    Unreachable,
    /// The open set emptied: no path at this resolution.
    Exhausted,
    /// The budget ran out without a path.
    #[default]
    Budget,
    /// The start or the destination failed the pre-check.
    Precheck,
}

/// What the search did (read with `solution.details_of::<Trace>()`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trace {
    /// Why it ended.
    pub ending: Ending,
    /// Nodes expanded (the iterations).
    pub expansions: usize,
    /// Nodes generated (pushed to the open set), goal nodes included.
    pub generated: usize,
    /// Analytic expansions tried, and how many were valid.
    pub analytic_tried: usize,
    /// Valid analytic expansions.
    pub analytic_valid: usize,
    /// When the returned path ends with an analytic expansion, the index in the raw path
    /// of the node it starts from (the raw nodes before it are joined by primitives); `None`
    /// when it ends with a primitive cut at the destination disc, or has no path.
    pub analytic_from: Option<usize>,
    /// Free cells of the 2-D heuristic grid, and its cell side [m].
    pub heuristic_cells: (usize, f64),
    /// Finer searches that followed an exhausted one (0: the first resolution ended it).
    pub refinements: usize,
}
