//! Exploring extensions: random steering and duration from the node nearest to a random
//! state, the share of tree growth that keeps every tree probabilistically complete
//! (Kleinbort, Solovey, Littlefield, Bekris & Halperin, RA-L 2019; docs/planners.md,
//! "Completeness"). The lattice extension is in [`super`].

use kiddo::SquaredEuclidean;
use rand::RngExt;

use super::index::state_key;
use super::{Extend, Steering, Tree};
use crate::geometry::P;
use crate::planning::problem::Target;
use crate::planning::sampling::{Explorer, PlanRng};
use crate::planning::validity::Checker;
use crate::planning::validity::seq::SeqCheck;
use crate::vehicle::State;

impl Tree {
    /// One iteration's extension toward `sample`: with probability `steering.explore`, and
    /// whenever the lattice can no longer extend the tree ([`Tree::stuck`]), an exploring
    /// extension ([`Tree::explore`]) toward a uniform sample of `explorer`; otherwise the
    /// lattice extension ([`Tree::extend`]).
    ///
    /// The exploring share is what keeps the tree probabilistically complete (see
    /// docs/planners.md, "Completeness"): at every iteration, with probability at least
    /// `steering.explore`, a random control and duration are applied to the node nearest to
    /// a uniformly random state, as in the RRT that Kleinbort et al. (RA-L 2019) prove
    /// complete.
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        sample: P,
        explorer: &Explorer,
        checker: &Checker,
        steering: &Steering,
        target: &Target,
        rng: &mut PlanRng,
    ) -> Extend {
        let explore = steering.explore > 0.0 && rng.random::<f64>() < steering.explore;
        if !explore && !self.stuck() {
            return self.extend(sample, checker, steering, target);
        }
        match explorer.sample(rng) {
            Some(q) => self.explore(q, checker, steering, target, rng),
            None => Extend::Trapped,
        }
    }

    /// An exploring extension: a state is drawn at `sample` with a uniformly random
    /// heading, the node nearest to it in the state metric (position and
    /// [`HEADING_WEIGHT`]-weighted heading; every node, including those retired from lattice
    /// extension) is driven with a random control: a length uniform in
    /// [`Steering::min_len`, one lattice motion] and a steering angle uniform within
    /// ±`per_metre` × (the length of the motion that follows the change in driving order)
    /// of the node's steering, clipped to ±δ_max. No progress toward the sample is required.
    pub fn explore(
        &mut self,
        sample: P,
        checker: &Checker,
        steering: &Steering,
        target: &Target,
        rng: &mut PlanRng,
    ) -> Extend {
        let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let key = state_key(&State {
            x: sample.x,
            y: sample.y,
            heading,
            speed: 0.0,
        });
        let nn = self
            .states
            .query(&key)
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute();
        let near = (nn.item as usize).min(self.nodes.len() - 1);
        let node = self.nodes[near];
        let l0 = steering.step_len();
        let len = if l0 > steering.min_len {
            rng.random_range(steering.min_len..l0)
        } else {
            l0
        };
        // the steering change is spread over the motion that follows it in driving order:
        // the new one in a forward tree, the node's own (toward its parent) in a reversed one
        let after = match (self.reversed, node.parent) {
            (true, Some(_)) => node.dt * steering.speed,
            (true, None) => l0,
            (false, _) => len,
        };
        let span = steering.per_metre * after;
        let lo = (node.steer - span).max(-steering.max_steer);
        let hi = (node.steer + span).min(steering.max_steer);
        let steer = if hi > lo {
            rng.random_range(lo..=hi)
        } else {
            node.steer.clamp(-steering.max_steer, steering.max_steer)
        };
        let dt = len / steering.speed.max(1e-9);
        let mut seq = SeqCheck::new(checker);
        self.add_motion(near, steer, dt, &mut seq, steering, target)
            .unwrap_or(Extend::Trapped)
    }
}
