//! Route following: a forward tree drives along the route's centre line with its own
//! lattice motions (see [`crate::planning::lanes`]).

use super::{Extend, Steering, Tree};
use crate::geometry::P;
use crate::planning::lanes::{LOOKAHEAD_STEPS, LaneGuide};
use crate::planning::problem::Target;
use crate::planning::validity::Checker;

/// Follows the route from node `from` of the forward `tree` for at most `max_steps`
/// motions while `more()` allows another ([`LOOKAHEAD_STEPS`]; `more` is asked before
/// each motion, e.g. to count it as an iteration). Returns the node that reached `target`.
pub fn follow(
    tree: &mut Tree,
    from: usize,
    guide: &LaneGuide,
    checker: &Checker,
    steering: &Steering,
    target: &Target,
    mut more: impl FnMut() -> bool,
) -> Option<usize> {
    let ahead = LOOKAHEAD_STEPS * steering.step_len();
    let mut node = from;
    while more() {
        let st = tree.nodes()[node].state;
        let q = P::new(st.x, st.y);
        let pr = guide
            .project_near(q, st.heading, 2.0 * guide.width())
            .unwrap_or_else(|| guide.project(q, st.heading));
        let s = pr.s + ahead;
        // past the route's end: the destination itself
        let aim = if s >= guide.length() {
            let end = guide.point_at(guide.length());
            let g = target.pos;
            if g.x.is_finite() && (g - end).norm() <= guide.width() {
                g
            } else {
                end
            }
        } else {
            guide.point_at(s)
        };
        match tree.extend_from(node, aim, checker, steering, target) {
            Extend::Reached(i) => return Some(i),
            Extend::Advanced(i) => node = i,
            Extend::Trapped => break,
        }
    }
    None
}
