//! Kinodynamic search trees grown with the kinematic bicycle model.
//!
//! Each node stores its state (x, y, ψ, v) and the control that reached it from its parent
//! (steering δ, signed speed v, duration δT). Consecutive motions may change the steering by
//! at most max_steer_rate·δT, so that a path is trackable by a car with that steering-rate
//! limit. Extension from the nearest node toward a sample
//! tries `steer_samples` steering angles spread evenly over [−δ_max, δ_max], integrates
//! ẋ = f(x, u) exactly for δT at the tree speed, and keeps the valid candidate whose end is
//! closest (Euclidean, position only) to the sample, among the motions that end closer to
//! the sample than the node itself (a motion away from the sample is not an extension toward
//! it; if there is none the attempt is `Trapped`). A motion that passes through the target
//! region is cut short at the first checked state inside it. A steering candidate already used
//! from a node (whether it produced a child or was found invalid) is not tried from that node
//! again, so repeated samples in the same direction explore the node's other motions instead
//! of duplicating a child; a node whose candidates are all used leaves the index. A *reversed* tree (grown from the
//! destination) drives backwards (v < 0), so that its branches read from leaf to root are
//! forward-driving paths.
//!
//! Nearest-neighbour queries use a kiddo kd-tree on node positions; the node extended is
//! the best of the 8 nearest under distance + R_min·|bearing error| ([`Tree::nearest_aligned`]). A node from which
//! [`MAX_TRAPS`] extensions failed leaves the index (deviation from plain RRT, which keeps
//! retrying it): with the paper's strong goal bias almost every sample lies at the goal, and
//! the node nearest to it may sit in a dead end against a curb.

use kiddo::{MutableKdTree, SquaredEuclidean};

mod explore;
pub mod follow;
mod index;

pub use self::index::HEADING_WEIGHT;
use self::index::{kd_add, state_key};

use super::problem::Target;
use super::validity::Checker;
use super::validity::seq::SeqCheck;
use crate::geometry::P;
use crate::vehicle::State;

/// One tree node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// State at the node.
    pub state: State,
    /// Parent index (`None` for the root).
    pub parent: Option<usize>,
    /// Steering angle used from the parent [rad].
    pub steer: f64,
    /// Duration of the motion from the parent [s] (δT, or less when the motion was cut
    /// short where it entered the target).
    pub dt: f64,
}

/// Candidates considered by [`Tree::nearest_aligned`].
pub const NEAREST_K: usize = 8;

/// Failed extensions after which a node is no longer offered as a nearest neighbour for
/// lattice extensions (it stays available to exploring ones).
pub const MAX_TRAPS: u8 = 3;

/// Shortest exploring motion as a fraction of one lattice motion.
pub const MIN_EXPLORE_FRACTION: f64 = 0.2;

/// Result of one extension attempt.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extend {
    /// No valid motion toward the sample.
    Trapped,
    /// A node was added.
    Advanced(usize),
    /// A node was added and it satisfies the target.
    Reached(usize),
}

/// Steering parameters of the extension step.
#[derive(Debug, Clone)]
pub struct Steering {
    /// Candidate steering angles [rad].
    pub steers: Vec<f64>,
    /// Tree speed [m/s].
    pub speed: f64,
    /// Integration time δT [s].
    pub dt: f64,
    /// Largest steering change between consecutive lattice motions, max_steer_rate·δT [rad].
    pub max_change: f64,
    /// Largest steering angle [rad].
    pub max_steer: f64,
    /// Largest steering change per metre of the motion that follows it, for exploring
    /// motions: max_steer_rate / `manoeuvre_speed` [rad/m].
    pub per_metre: f64,
    /// Shortest exploring motion [m].
    pub min_len: f64,
    /// Probability that an iteration's extension is an exploring one ([`Tree::step`]).
    pub explore: f64,
}

impl Steering {
    /// From the problem's planner config and vehicle.
    pub fn from_problem(p: &super::problem::Problem) -> Self {
        let n = p.config.steer_samples.max(1);
        let dmax = p.vehicle.max_steer;
        let steers = if n == 1 {
            vec![0.0]
        } else {
            (0..n)
                .map(|k| -dmax + 2.0 * dmax * k as f64 / (n - 1) as f64)
                .collect()
        };
        let speed = p.config.tree_speed.unwrap_or(p.vehicle.max_speed);
        let per_metre = p.vehicle.max_steer_rate / p.config.manoeuvre_speed.min(speed);
        Steering {
            steers,
            speed,
            dt: p.config.step_time,
            max_change: p.vehicle.max_steer_rate * p.config.step_time,
            max_steer: dmax,
            per_metre,
            min_len: MIN_EXPLORE_FRACTION * speed * p.config.step_time,
            explore: p.config.explore_fraction,
        }
    }

    /// Length of one lattice motion, tree speed × δT [m].
    pub fn step_len(&self) -> f64 {
        self.speed * self.dt
    }

    /// Bit mask of the steering candidates reachable from a motion with steering `prev`
    /// (always at least the candidate nearest to `prev`).
    pub fn allowed_mask(&self, prev: f64) -> u64 {
        let mut m = 0u64;
        let mut nearest = (f64::INFINITY, 0usize);
        for (k, &d) in self.steers.iter().enumerate().take(64) {
            let gap = (d - prev).abs();
            if gap <= self.max_change + 1e-9 {
                m |= 1u64 << k;
            }
            if gap < nearest.0 {
                nearest = (gap, k);
            }
        }
        m | (1u64 << nearest.1)
    }
}

/// A search tree.
pub struct Tree {
    nodes: Vec<Node>,
    kd: MutableKdTree<f64, 2>,
    /// Every node, by (x, y, w·cos ψ, w·sin ψ) with w = [`HEADING_WEIGHT`]: the index of
    /// exploring extensions, which no node ever leaves.
    states: MutableKdTree<f64, 4>,
    /// kd-tree coordinates of each node and how often extension from it was trapped.
    keys: Vec<([f64; 2], u8)>,
    /// Per node, the steering candidates already used for a child (bit k = steer k).
    used: Vec<u64>,
    /// Nodes still in the kd-tree.
    live: usize,
    /// Every steering candidate allowed from the root has been used.
    root_exhausted: bool,
    /// Reused buffer for the states of the motion being checked.
    scratch: Vec<State>,
    /// Grown backwards from the destination.
    pub reversed: bool,
}

impl Tree {
    /// A tree with one root node whose steering is `steer` [rad] (the actual steering
    /// angle at the start, so the first motion respects the steering-rate limit).
    pub fn with_steer(root: State, reversed: bool, steer: f64) -> Self {
        let mut t = Self::new(root, reversed);
        t.nodes[0].steer = steer;
        t
    }

    /// A tree with one root node (steering 0).
    pub fn new(root: State, reversed: bool) -> Self {
        let mut t = Tree {
            nodes: Vec::new(),
            kd: MutableKdTree::default(),
            states: MutableKdTree::default(),
            keys: Vec::new(),
            used: Vec::new(),
            live: 0,
            root_exhausted: false,
            scratch: Vec::new(),
            reversed,
        };
        t.push(Node {
            state: root,
            parent: None,
            steer: 0.0,
            dt: 0.0,
        });
        t
    }

    fn push(&mut self, n: Node) -> usize {
        let id = self.nodes.len();
        self.nodes.push(n);
        let (p, added) = kd_add(&mut self.kd, [n.state.x, n.state.y], id);
        kd_add(&mut self.states, state_key(&n.state), id);
        self.keys.push((p, if added { 0 } else { u8::MAX }));
        self.used.push(0);
        if added {
            self.live += 1;
        }
        id
    }

    /// Adds a node reached from `parent` by the motion (`steer` [rad], `dt` [s]) — a motion
    /// known to be valid, e.g. one of another tree's edges being reused — and marks that
    /// steering candidate as used from `parent`. Returns the new node's index.
    pub fn attach(
        &mut self,
        parent: usize,
        state: State,
        steer: f64,
        dt: f64,
        steering: &Steering,
    ) -> usize {
        if let Some(k) = steering
            .steers
            .iter()
            .take(64)
            .position(|&d| (d - steer).abs() < 1e-12)
        {
            self.used[parent] |= 1u64 << k;
        }
        let id = self.push(Node {
            state,
            parent: Some(parent),
            steer,
            dt,
        });
        let allowed = steering.allowed_mask(self.nodes[parent].steer);
        self.exhaust_if_used(parent, allowed);
        id
    }

    /// Records a failed extension from node `i`; after [`MAX_TRAPS`] failures the node
    /// leaves the nearest-neighbour index (the root never does), so that a goal-biased tree
    /// backs out of dead ends instead of retrying the same node forever.
    fn trapped(&mut self, i: usize) {
        self.retire_if(i, |count| {
            *count += 1;
            *count >= MAX_TRAPS
        });
    }

    /// When node `i` has used every steering candidate in `allowed`, it leaves the index
    /// (the root stays, marked exhausted). Returns whether it had.
    fn exhaust_if_used(&mut self, i: usize, allowed: u64) -> bool {
        if self.used[i] & allowed != allowed {
            return false;
        }
        if i == 0 {
            self.root_exhausted = true;
        } else {
            self.retire_if(i, |_| true);
        }
        true
    }

    /// Whether no *lattice* extension can succeed any more: every node but the root has left
    /// the lattice index and every lattice motion allowed from the root has been tried.
    /// Exploring extensions ([`Tree::explore`]) still grow such a tree: no tree is finite.
    pub fn stuck(&self) -> bool {
        self.live <= 1 && self.root_exhausted
    }

    fn retire_if(&mut self, i: usize, cond: impl FnOnce(&mut u8) -> bool) {
        let (p, count) = &mut self.keys[i];
        if *count == u8::MAX {
            return;
        }
        if cond(count) && i != 0 && self.live > 1 {
            let p = *p;
            *count = u8::MAX;
            self.kd.remove(&p, i as u32);
            self.live -= 1;
        }
    }

    /// All nodes.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a tree has at least its root.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Index of the node nearest to `p`.
    pub fn nearest(&self, p: P) -> usize {
        let nn = self
            .kd
            .query(&[p.x, p.y])
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute();
        (nn.item as usize).min(self.nodes.len() - 1)
    }

    /// Edges (parent position, child position) for pictures.
    pub fn edges(&self) -> Vec<(P, P)> {
        self.nodes
            .iter()
            .filter_map(|n| {
                n.parent.map(|p| {
                    let a = self.nodes[p].state;
                    (P::new(a.x, a.y), P::new(n.state.x, n.state.y))
                })
            })
            .collect()
    }

    /// Node indices from the root to `i`.
    pub fn branch(&self, i: usize) -> Vec<usize> {
        let mut out = vec![i];
        let mut c = i;
        while let Some(p) = self.nodes[c].parent {
            out.push(p);
            c = p;
        }
        out.reverse();
        out
    }

    /// The forward-driving path through the branch ending at node `i`, as (node states,
    /// dense states for checking). For a normal tree it runs root → i; for a reversed tree
    /// i → root.
    pub fn path(
        &self,
        i: usize,
        checker: &Checker,
        steering: &Steering,
    ) -> (Vec<State>, Vec<State>) {
        let mut br = self.branch(i);
        let mut nodes = Vec::with_capacity(br.len());
        let mut dense = Vec::new();
        if !self.reversed {
            let root = self.nodes[br[0]].state;
            nodes.push(root);
            dense.push(root);
            for w in br.windows(2) {
                let (a, b) = (self.nodes[w[0]], self.nodes[w[1]]);
                dense.extend(checker.arc_states(&a.state, steering.speed, b.steer, b.dt));
                nodes.push(b.state);
            }
        } else {
            br.reverse(); // i → root
            let first = self.nodes[br[0]].state;
            nodes.push(first);
            dense.push(first);
            for w in br.windows(2) {
                // child w[0] was reached from parent w[1] driving backwards; driving forwards
                // from the child with the same steering returns to the parent.
                let (c, p) = (self.nodes[w[0]], self.nodes[w[1]]);
                dense.extend(checker.arc_states(&c.state, steering.speed, c.steer, c.dt));
                nodes.push(p.state);
            }
        }
        for s in nodes.iter_mut().chain(dense.iter_mut()) {
            s.speed = steering.speed;
        }
        (nodes, dense)
    }

    /// The motions along [`Tree::path`]`(i)`: for each of its nodes, the (steering [rad],
    /// duration [s]) of the forward motion that reaches it from the previous node (`None`
    /// for the first).
    pub fn path_motions(&self, i: usize) -> Vec<Option<(f64, f64)>> {
        let mut br = self.branch(i);
        let mut out = vec![None];
        if !self.reversed {
            out.extend(br[1..].iter().map(|&k| {
                let n = &self.nodes[k];
                Some((n.steer, n.dt))
            }));
        } else {
            br.reverse(); // i → root; the motion from child c to its parent is c's own
            out.extend(br[..br.len() - 1].iter().map(|&k| {
                let n = &self.nodes[k];
                Some((n.steer, n.dt))
            }));
        }
        out
    }

    /// The node among the [`NEAREST_K`] nearest to `p` with the smallest approximate
    /// driving cost: Euclidean distance plus `turn_radius` × the angle between the node's
    /// direction of motion and the bearing to `p` (a cheap stand-in for the Dubins
    /// distance, so a node facing away from the sample is not preferred over one a little
    /// farther that faces it).
    pub fn nearest_aligned(&self, p: P, turn_radius: f64) -> usize {
        let k = std::num::NonZeroUsize::new(NEAREST_K).expect("non-zero");
        let hits = self
            .kd
            .query(&[p.x, p.y])
            .nearest_n::<SquaredEuclidean<f64>>(k)
            .execute();
        let mut best = (f64::INFINITY, None);
        for h in hits {
            let i = h.item as usize;
            let Some(n) = self.nodes.get(i) else { continue };
            let s = n.state;
            let d = h.distance.sqrt();
            let motion = if self.reversed {
                s.heading + std::f64::consts::PI
            } else {
                s.heading
            };
            let bearing = (p.y - s.y).atan2(p.x - s.x);
            let turn = if d < 1e-9 {
                0.0
            } else {
                crate::vehicle::wrap_angle(bearing - motion).abs()
            };
            let cost = d + turn_radius * turn;
            if cost < best.0 {
                best = (cost, Some(i));
            }
        }
        best.1.unwrap_or_else(|| self.nearest(p))
    }

    /// Extends toward `sample` from the best nearby node ([`Tree::nearest_aligned`]); see
    /// the module docs.
    pub fn extend(
        &mut self,
        sample: P,
        checker: &Checker,
        steering: &Steering,
        target: &Target,
    ) -> Extend {
        let rmin = checker.vehicle().min_turning_radius();
        let near = self.nearest_aligned(sample, rmin);
        self.extend_from(near, sample, checker, steering, target)
    }

    /// Whether some steering candidate allowed from node `i` gives a valid motion (a check
    /// of the node's neighbourhood that draws no sample).
    pub fn can_move(&self, i: usize, checker: &Checker, steering: &Steering) -> bool {
        let n = &self.nodes[i];
        can_move(&n.state, n.steer, self.reversed, checker, steering)
    }

    /// Extends from node `near` toward `sample`.
    pub fn extend_from(
        &mut self,
        near: usize,
        sample: P,
        checker: &Checker,
        steering: &Steering,
        target: &Target,
    ) -> Extend {
        let from = self.nodes[near].state;
        let v = if self.reversed {
            -steering.speed
        } else {
            steering.speed
        };
        let l = checker.vehicle().wheelbase;
        let used = self.used[near];
        // steering may change by at most max_steer_rate·δT from the parent's motion
        let prev = self.nodes[near].steer;
        let allowed = steering.allowed_mask(prev);
        // only motions that end closer to the sample than the node count as "toward" it;
        // at most 64 candidates (the `used` mask), kept on the stack
        let d0 = (P::new(from.x, from.y) - sample).norm_squared();
        let mut buf = [(0.0, 0usize, 0.0); 64];
        let mut n = 0;
        for (k, &d) in steering.steers.iter().enumerate().take(64) {
            if allowed & (1u64 << k) == 0 || used & (1u64 << k) != 0 {
                continue;
            }
            let e = crate::vehicle::bicycle_step(&from, v, d, l, steering.dt);
            let dist = (P::new(e.x, e.y) - sample).norm_squared();
            if dist < d0 {
                buf[n] = (dist, k, d);
                n += 1;
            }
        }
        let cands = &mut buf[..n];
        cands.sort_by(|a, b| a.0.total_cmp(&b.0));
        // one sequence check for every candidate: they all start at the node
        let mut seq = SeqCheck::new(checker);
        for &(_, k, d) in cands.iter() {
            if k < 64 {
                self.used[near] |= 1u64 << k;
            }
            if let Some(r) = self.add_motion(near, d, steering.dt, &mut seq, steering, target) {
                self.exhaust_if_used(near, allowed);
                return r;
            }
        }
        if !self.exhaust_if_used(near, allowed) {
            self.trapped(near);
        }
        Extend::Trapped
    }

    /// Drives from node `near` with steering `steer` [rad] for `dt` [s] (backwards in a
    /// reversed tree), checking every state as it is generated; when the whole motion is
    /// valid, adds its end as a child — cut short where the motion first enters `target` —
    /// and returns the outcome (`None`: the motion is invalid).
    pub(super) fn add_motion(
        &mut self,
        near: usize,
        steer: f64,
        dt: f64,
        seq: &mut SeqCheck,
        steering: &Steering,
        target: &Target,
    ) -> Option<Extend> {
        let checker = seq.checker();
        let from = self.nodes[near].state;
        let v = if self.reversed {
            -steering.speed
        } else {
            steering.speed
        };
        let states = &mut self.scratch;
        states.clear();
        for (q, sc) in checker.arc_iter(&from, v, steer, dt) {
            if !seq.valid_sc(&q, sc) {
                return None;
            }
            states.push(q);
        }
        let states = &self.scratch;
        let n = states.len();
        let (e, dt) = match states.iter().position(|q| target.contains(q)) {
            Some(k) => (states[k], dt * (k + 1) as f64 / n as f64),
            None => (
                crate::vehicle::bicycle_step(&from, v, steer, checker.vehicle().wheelbase, dt),
                dt,
            ),
        };
        let id = self.push(Node {
            state: e,
            parent: Some(near),
            steer,
            dt,
        });
        Some(if target.contains(&e) {
            Extend::Reached(id)
        } else {
            Extend::Advanced(id)
        })
    }
}

/// Whether some steering candidate allowed after steering `steer` [rad] gives a valid
/// motion from `from` (driving backwards when `reversed`), as a tree node there would
/// extend.
pub fn can_move(
    from: &State,
    steer: f64,
    reversed: bool,
    checker: &Checker,
    steering: &Steering,
) -> bool {
    let v = if reversed {
        -steering.speed
    } else {
        steering.speed
    };
    let allowed = steering.allowed_mask(steer);
    steering
        .steers
        .iter()
        .enumerate()
        .filter(|&(k, _)| k < 64 && allowed & (1u64 << k) != 0)
        .any(|(_, &d)| checker.arc_valid(from, v, d, steering.dt))
}

/// A kd-tree over the positions of every node of a tree — retired nodes included, since a
/// node no longer offered for extension is still a valid place to join — for joining
/// another tree onto it ([`super::prrtc`]).
pub struct NodeIndex {
    kd: MutableKdTree<f64, 2>,
}

impl NodeIndex {
    /// Indexes the nodes of `tree`.
    pub fn new(tree: &Tree) -> Self {
        let mut kd = MutableKdTree::default();
        for (i, n) in tree.nodes.iter().enumerate() {
            kd_add(&mut kd, [n.state.x, n.state.y], i);
        }
        NodeIndex { kd }
    }

    /// Indices of the nodes within `r` [m] of `p`, nearest first.
    pub fn within(&self, p: P, r: f64) -> Vec<usize> {
        let mut hits = self
            .kd
            .query(&[p.x, p.y])
            .within::<SquaredEuclidean<f64>>(r * r)
            .execute();
        hits.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        hits.into_iter().map(|h| h.item as usize).collect()
    }
}
