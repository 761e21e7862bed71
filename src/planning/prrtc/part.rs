//! Path parts of pRRT-Connect: a tree branch with its dense states and motions, the reuse of
//! a hindered path's valid prefix and suffix by new trees, and joins between trees.

use crate::geometry::P;
use crate::planning::join;
use crate::planning::tree::{NodeIndex, Steering, Tree};
use crate::planning::validity::Checker;
use crate::vehicle::State;

/// Join candidates collision-checked per node at most.
pub(super) const JOIN_TRIES: usize = 4;

/// A path part: node states and dense states, forward-driving.
pub(super) struct Part {
    pub(super) nodes: Vec<State>,
    pub(super) dense: Vec<State>,
    /// Per node, the tree motion (steering [rad], duration [s]) that reached it; `None` for
    /// the first node and for nodes reached by a join.
    pub(super) motions: Vec<Option<(f64, f64)>>,
}

impl Part {
    /// The path of `tree` through node `i`.
    pub(super) fn of_tree(tree: &Tree, i: usize, checker: &Checker, steering: &Steering) -> Self {
        let (nodes, dense) = tree.path(i, checker, steering);
        Part {
            nodes,
            dense,
            motions: tree.path_motions(i),
        }
    }
}

/// Reuse of a hindered path's valid parts by the trees around the hindering obstacle.
impl Part {
    /// Adds to the forward tree `t` (rooted where the part starts) the part's longest
    /// prefix whose motions are valid under `checker` and whose nodes all satisfy `keep`.
    pub(super) fn prefix_into(
        &self,
        t: &mut Tree,
        checker: &Checker,
        steering: &Steering,
        keep: &dyn Fn(&State) -> bool,
    ) {
        let root = t.nodes()[0].state;
        let same = |a: &State| a.x == root.x && a.y == root.y && a.heading == root.heading;
        if !self.nodes.first().is_some_and(same) {
            return;
        }
        let mut parent = 0;
        for k in 1..self.nodes.len() {
            let Some((steer, dt)) = self.motions[k] else {
                break;
            };
            if !keep(&self.nodes[k])
                || !checker.arc_valid(&self.nodes[k - 1], steering.speed, steer, dt)
            {
                break;
            }
            parent = t.attach(parent, self.nodes[k], steer, dt, steering);
        }
    }

    /// A reversed tree rooted at the part's end (a state inside the destination region)
    /// holding the part's longest suffix whose states and motions are valid under
    /// `checker` and whose nodes satisfy `keep`; `None` when the end itself is invalid.
    pub(super) fn suffix_tree(
        &self,
        checker: &Checker,
        steering: &Steering,
        keep: &dyn Fn(&State) -> bool,
    ) -> Option<Tree> {
        let n = self.nodes.len();
        let last = *self.nodes.last()?;
        if n < 2 || !checker.valid(&last) {
            return None;
        }
        let mut t = Tree::new(last, true);
        let mut parent = 0;
        for j in (0..n - 1).rev() {
            let Some((steer, dt)) = self.motions[j + 1] else {
                break;
            };
            let s = &self.nodes[j];
            if !keep(s) || !checker.valid(s) || !checker.arc_valid(s, steering.speed, steer, dt) {
                break;
            }
            parent = t.attach(parent, *s, steer, dt, steering);
        }
        Some(t)
    }
}

/// A node of `other` that node `i` of `t` can be joined to in driving order by a
/// [`join::join`], searching within `r` [m], nearest first; at most [`JOIN_TRIES`]
/// candidates that pass the join's length and turning bounds are collision-checked.
pub(super) fn find_join(
    t: &Tree,
    i: usize,
    other: &Tree,
    idx: &NodeIndex,
    r: f64,
    checkers: (&Checker, &Checker),
    steering: &Steering,
) -> Option<usize> {
    let (checker, all) = checkers;
    let s = t.nodes()[i].state;
    let mut tries = 0;
    for j in idx.within(P::new(s.x, s.y), r) {
        let o = other.nodes()[j].state;
        let (a, b) = if t.reversed { (o, s) } else { (s, o) };
        // the join's end is on the final path whichever part is repaired later
        if !join::plausible(&a, &b, checker, steering) || !all.valid(&b) {
            continue;
        }
        if join::join(&a, &b, checker, steering).is_some() {
            return Some(j);
        }
        tries += 1;
        if tries >= JOIN_TRIES {
            break;
        }
    }
    None
}

/// The first pair (node of `t`, node of `other`) that can be joined, over every node of `t`.
pub(super) fn seeded_join(
    t: &Tree,
    other: &Tree,
    idx: &NodeIndex,
    r: f64,
    checkers: (&Checker, &Checker),
    steering: &Steering,
) -> Option<(usize, usize)> {
    (0..t.len()).find_map(|i| find_join(t, i, other, idx, r, checkers, steering).map(|j| (i, j)))
}

pub(super) fn concat(mut a: Part, b: Part) -> Part {
    // b starts where a ends (a's last node is b's first)
    a.nodes.extend(b.nodes.into_iter().skip(1));
    a.motions.extend(b.motions.into_iter().skip(1));
    a.dense.extend(b.dense.into_iter().skip(1));
    a
}
