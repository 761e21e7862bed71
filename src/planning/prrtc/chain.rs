//! Chained intermediate goals (a deviation from the paper's recursion, measured in
//! docs/results.md): when the obstacle-free first path is hindered by **several**
//! obstacles, all of them are handled in one pass instead of one recursion each.
//!
//! The hindering obstacles are collected along the first path in driving order; each gets
//! the shortest-detour usable intermediate goal of the paper's tangent construction, taken
//! from the previous goal (the start for the first) towards the destination. One forward
//! tree, seeded with the first path's valid prefix, grows through the goals in turn (the
//! probability map of each leg centred on its goal, every detected obstacle considered),
//! and after the last goal towards the destination; at every added node it tries to join
//! the reversed tree seeded with the first path's valid suffix. A leg that fails tries the
//! obstacle's next goals (up to [`LEG_TRIES`]) on the same tree, so the work of a failed
//! goal is kept. The trees consider every detected obstacle, so the result needs no repair;
//! when the chain fails, the paper's recursion starts as before (the chain's iterations
//! count).

use super::part::{Part, concat, find_join};
use super::{Ctx, start_steer};
use crate::geometry::P;
use crate::planning::join;
use crate::planning::problem::Target;
use crate::planning::run::Run;
use crate::planning::tree::{NodeIndex, Tree};
use crate::planning::validity::Hit;
use crate::planning::validity::seq::SeqCheck;
use crate::vehicle::State;

/// Goals tried per hindering obstacle before the chain gives up.
pub(super) const LEG_TRIES: usize = 3;

/// The chain is used when the first path is hindered by at least this many obstacles (with
/// one, the paper's bidirectional search around it is cheaper: measured in docs/results.md).
pub(super) const MIN_OBSTACLES: usize = 2;

/// A leg is done once the tree comes within this distance of its goal [m]: the goal is a
/// waypoint on the way past its obstacle, not a state the path must hit (1 m, the paper's
/// goal radius, and 2.5 m measured worse: docs/results.md).
pub(super) const LEG_RADIUS: f64 = 4.0;

impl Ctx<'_> {
    /// The obstacles `dense` hits, in driving order, each once.
    pub(super) fn hindering(&self, dense: &[State]) -> Vec<usize> {
        let mut out = Vec::new();
        let mut seq = SeqCheck::new(self.all);
        for s in dense {
            if let Some(Hit::Obstacle(i)) = seq.hit(s)
                && !out.contains(&i)
            {
                out.push(i);
            }
        }
        out
    }

    /// The chained repair of the hindered first path `first` from `start` into the
    /// destination region `goal` (see the module docs); `None` when fewer than
    /// [`MIN_OBSTACLES`] obstacles hinder it, or the chain fails.
    pub(super) fn chain(
        &mut self,
        run: &mut Run<'_>,
        start: State,
        goal: Target,
        goal_root: State,
        first: &Part,
        hits: &[usize],
    ) -> Option<Part> {
        if hits.len() < MIN_OBSTACLES {
            return None;
        }
        let problem = run.problem;
        for &i in hits {
            let name = &problem.obstacles[i].name;
            if !self.trace.hindering.contains(name) {
                self.trace.hindering.push(name.clone());
            }
        }
        // every detected obstacle is considered: a detour around one obstacle must not run
        // into the next (with the hindering ones only, the detours hit others and the
        // recursion repaired them at a cost: measured in docs/results.md)
        let cons: Vec<usize> = self.all_ids.clone();
        let checker = self.all;
        let steering = run.steering.clone();
        let swerve = 2.0 * join::join_radius(&problem.vehicle, &steering);
        let shapes: Vec<_> = hits.iter().map(|&i| &problem.obstacles[i].shape).collect();
        let keep = |s: &State| {
            problem.lane_guide().is_none()
                || shapes
                    .iter()
                    .all(|o| o.signed_distance(&P::new(s.x, s.y)) >= swerve)
        };
        let mut t1 = Tree::with_steer(start, false, start_steer(problem, &start));
        first.prefix_into(&mut t1, checker, &steering, &keep);
        let t2 = match first.suffix_tree(checker, &steering, &keep) {
            Some(t) => t,
            None if checker.valid(&goal_root) => Tree::new(goal_root, true),
            None => return None,
        };
        let idx2 = NodeIndex::new(&t2);
        let join_r = join::reach(&steering);
        let checkers = (checker, self.all);
        let sub = self.params.subtree_iterations;
        let mut from = State { ..start };
        let mut joined: Option<(usize, usize)> = None;
        let mut reached_goal: Option<usize> = None;
        'legs: for (k, &o) in hits.iter().enumerate() {
            let goals = self.candidate_goals(run, &from, &goal, o);
            let mut passed = false;
            for g in goals.into_iter().take(LEG_TRIES) {
                if run.exhausted() || self.over_limit(run) {
                    return None;
                }
                let target = Target {
                    pos: g,
                    radius: self.params.connect_distance.max(LEG_RADIUS),
                    heading: None,
                };
                let sampler = run.sampler(g, &cons, true);
                let r = run.grow_joining(&mut t1, checker, &sampler, &target, sub, |t, i| {
                    find_join(t, i, &t2, &idx2, join_r, checkers, &steering)
                });
                match r {
                    Some((i, Some(j))) => {
                        self.trace.chosen_goals.push(g);
                        joined = Some((i, j));
                        break 'legs;
                    }
                    Some((_, None)) => {
                        self.trace.chosen_goals.push(g);
                        from = State {
                            x: g.x,
                            y: g.y,
                            ..from
                        };
                        passed = true;
                        break;
                    }
                    None => {}
                }
            }
            run.record(&t1, format!("chained goals, leg {}", k + 1));
            if !passed {
                return None;
            }
        }
        if joined.is_none() {
            // past the last goal: towards the destination, still joining the seeded suffix
            let sampler = run.sampler(goal.pos, &cons, true);
            let r = run.grow_joining(&mut t1, checker, &sampler, &goal, sub, |t, i| {
                find_join(t, i, &t2, &idx2, join_r, checkers, &steering)
            });
            match r? {
                (i, Some(j)) => joined = Some((i, j)),
                (i, None) => reached_goal = Some(i),
            }
        }
        run.record(&t1, "chained goals, to the destination".into());
        run.record(&t2, "chained goals, destination tree (seeded)".into());
        let part = match (joined, reached_goal) {
            (Some((i, j)), _) => {
                let mut p1 = Part::of_tree(&t1, i, checker, &steering);
                let p2 = Part::of_tree(&t2, j, checker, &steering);
                let to = p2.nodes[0];
                if !self.all.valid(&to) {
                    return None;
                }
                self.append_join(&mut p1, &to, checker, &steering)?;
                concat(p1, p2)
            }
            (None, Some(i)) => Part::of_tree(&t1, i, checker, &steering),
            (None, None) => return None,
        };
        Some(part)
    }
}
