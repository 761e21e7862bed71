//! The shared machinery of one planning call, usable by any planner (in or outside the
//! crate): the iteration count against a [`Termination`], the seeded RNG, tree growth toward
//! a sampler, the start/goal pre-check, the trees kept for pictures, and the last check of
//! the dense path before a plan is returned as solved.

use std::time::Instant;

use super::lanes::{self, LaneGuide};
use super::problem::{Problem, Target};
use super::sampling::{self, DrivableCache, Explorer, PlanRng, PpmCache, SampleSource, Sampler};
use super::solution::{PlanStatus, Solution, Stats, TreeRecord};
use super::termination::Termination;
use super::tree::{self, Extend, Steering, Tree};
use super::validity::Checker;
use super::validity::seq::SeqCheck;
use crate::geometry::P;
use crate::vehicle::State;

/// State shared by one planning call: termination, RNG, trees grown.
pub struct Run<'a> {
    /// The problem being solved.
    pub problem: &'a Problem,
    /// The tree extension of the problem (steering set, step, speed).
    pub steering: Steering,
    /// The samples of exploring extensions.
    pub explorer: Explorer,
    /// The plan's random generator.
    pub rng: &'a mut PlanRng,
    /// Iterations used so far (see the module docs of [`super`]).
    pub iterations: usize,
    /// When the plan must stop.
    ptc: Termination,
    /// Every tree grown, for pictures.
    pub trees: Vec<TreeRecord>,
    /// Node count of every tree grown.
    pub tree_sizes: Vec<usize>,
    /// Iterations of a first phase, when the planner has one (pRRT-Connect's obstacle-free
    /// tree).
    pub initial_iterations: Option<usize>,
    /// When set, [`Run::grow`] gives a tree up as soon as its lattice is stuck
    /// ([`Tree::stuck`]) instead of exploring on: for a planner's *heuristic* stages whose
    /// failure leads to a complete one (pRRT-Connect's intermediate-goal search, whose
    /// fallback is pRRT with every obstacle). Default false.
    pub stop_when_stuck: bool,
    /// When set, trees grown toward the problem's destination follow the world's route
    /// ([`super::lanes`]; pRRT and pRRT-Connect set it, RRT and RRT-Connect do not).
    /// Default false.
    pub guided: bool,
    ppm_cache: PpmCache,
    drivable: Option<&'a DrivableCache>,
    started: Instant,
}

impl<'a> Run<'a> {
    /// A run of `problem` until `ptc` says stop.
    pub fn new(problem: &'a Problem, rng: &'a mut PlanRng, ptc: &Termination) -> Self {
        Run {
            problem,
            steering: Steering::from_problem(problem),
            explorer: Explorer::new(problem),
            rng,
            iterations: 0,
            ptc: ptc.clone(),
            trees: Vec::new(),
            tree_sizes: Vec::new(),
            initial_iterations: None,
            stop_when_stuck: false,
            guided: false,
            ppm_cache: PpmCache::default(),
            drivable: None,
            started: Instant::now(),
        }
    }

    /// This run, sharing `drivable` — a cache of which probability-map cells lie on the
    /// road that the planner keeps across its plans (see [`DrivableCache`]).
    pub fn with_cache(mut self, drivable: &'a DrivableCache) -> Self {
        self.drivable = Some(drivable);
        self
    }

    /// The iteration limit of the termination condition (`usize::MAX` without one).
    pub fn budget(&self) -> usize {
        self.ptc.iteration_limit().unwrap_or(usize::MAX)
    }

    /// Whether the termination condition says stop.
    pub fn exhausted(&self) -> bool {
        self.ptc.should_stop(self.iterations)
    }

    /// Whether the wall-clock budget (or the caller's stop predicate) says stop, the
    /// iteration limit aside (see [`Termination::interrupted`]).
    pub fn interrupted(&self) -> bool {
        self.ptc.interrupted()
    }

    /// The condition "at most `k` more iterations, within the plan's own condition".
    pub fn within(&self, k: usize) -> Termination {
        self.ptc
            .clone()
            .or(Termination::iterations(self.iterations.saturating_add(k)))
    }

    /// Statistics so far.
    pub fn stats(&self) -> Stats {
        Stats {
            iterations: self.iterations,
            tree_sizes: self.tree_sizes.clone(),
            wall_time_s: self.started.elapsed().as_secs_f64(),
            smoothing_fallbacks: 0,
            initial_iterations: self.initial_iterations,
        }
    }

    /// Keeps a grown tree for pictures.
    pub fn record(&mut self, tree: &Tree, label: String) {
        self.tree_sizes.push(tree.len());
        self.trees.push(TreeRecord {
            label,
            reversed: tree.reversed,
            edges: tree.edges(),
        });
    }

    /// A sampler toward `goal` over the obstacles in `considered`: the position
    /// probability map (`biased`, pRRT) or uniform with [`sampling::RRT_GOAL_BIAS`] (RRT).
    pub fn sampler(&mut self, goal: P, considered: &[usize], biased: bool) -> Sampler {
        let ptc = &self.ptc;
        sampling::sampler(
            self.problem,
            &mut self.ppm_cache,
            self.drivable,
            goal,
            considered,
            biased,
            self.explorer.whole.as_ref(),
            &|| ptc.interrupted(),
        )
    }

    /// Grows `tree` toward `target` for at most `max_iters` iterations (and within the
    /// plan's termination condition); returns the node that reached the target.
    pub fn grow(
        &mut self,
        tree: &mut Tree,
        checker: &Checker,
        sampler: &impl SampleSource,
        target: &Target,
        max_iters: usize,
    ) -> Option<usize> {
        self.grow_joining(tree, checker, sampler, target, max_iters, |_, _| None)
            .map(|(id, _)| id)
    }

    /// [`Run::grow`], asking `join` after every added node whether it can be joined to
    /// another tree. Returns the node that was joined (with its partner) or that reached
    /// `target` (with its partner, if any).
    pub fn grow_joining(
        &mut self,
        tree: &mut Tree,
        checker: &Checker,
        sampler: &impl SampleSource,
        target: &Target,
        max_iters: usize,
        join: impl Fn(&Tree, usize) -> Option<usize>,
    ) -> Option<(usize, Option<usize>)> {
        let stop = self.within(max_iters);
        let guide = self
            .problem
            .guide
            .clone()
            .filter(|_| self.guided && self.problem.config.lane_prior)
            .filter(|_| !tree.reversed && *target == self.problem.goal);
        let mut tried = Vec::new();
        if let Some(g) = &guide
            && tree.len() == 1
            && let Some(id) = self.follow_route(tree, 0, g, checker, target, &stop, &mut tried)
        {
            return Some((id, join(tree, id)));
        }
        loop {
            if stop.should_stop(self.iterations) || (self.stop_when_stuck && tree.stuck()) {
                break;
            }
            self.iterations += 1;
            let sample = sampler.sample(self.rng)?;
            match tree.step(
                sample,
                &self.explorer,
                checker,
                &self.steering,
                target,
                self.rng,
            ) {
                Extend::Trapped => {}
                Extend::Advanced(id) => {
                    if let Some(j) = join(tree, id) {
                        return Some((id, Some(j)));
                    }
                    if let Some(g) = &guide
                        && let Some(r) =
                            self.follow_route(tree, id, g, checker, target, &stop, &mut tried)
                    {
                        return Some((r, join(tree, r)));
                    }
                }
                Extend::Reached(id) => return Some((id, join(tree, id))),
            }
        }
        None
    }

    /// Follows the route from node `node` when it lies on the route and no follow started
    /// within two tree motions of its projection before (`tried`: arc lengths of earlier
    /// starts); each motion is one iteration. Returns the node that reached `target`.
    #[allow(clippy::too_many_arguments)]
    fn follow_route(
        &mut self,
        tree: &mut Tree,
        node: usize,
        guide: &LaneGuide,
        checker: &Checker,
        target: &Target,
        stop: &Termination,
        tried: &mut Vec<f64>,
    ) -> Option<usize> {
        let st = tree.nodes()[node].state;
        let pr = lanes::on_route(guide, P::new(st.x, st.y), st.heading)?;
        let spacing = 2.0 * self.steering.step_len();
        if tried.iter().any(|&s| (s - pr.s).abs() < spacing) || stop.should_stop(self.iterations) {
            return None;
        }
        tried.push(pr.s);
        let iterations = &mut self.iterations;
        let more = || {
            if stop.should_stop(*iterations) {
                return false;
            }
            *iterations += 1;
            true
        };
        tree::follow::follow(tree, node, guide, checker, &self.steering, target, more)
    }

    /// Start and goal checks shared by every planner.
    pub fn precheck(&self, checker: &Checker) -> Option<PlanStatus> {
        let p = self.problem;
        if !checker.valid(&p.start) {
            return Some(PlanStatus::InvalidStart);
        }
        if super::validity::explain::goal_reason(p).is_some() {
            return Some(PlanStatus::InvalidGoal);
        }
        None
    }

    /// Ends the run without a path.
    pub fn fail(self, status: PlanStatus) -> Solution {
        let stats = self.stats();
        Solution::unsolved(status, stats, self.trees)
    }

    /// Ends the run with a raw path (tree-node states) and its dense states, re-checked
    /// with `checker`: should any dense state be invalid, the plan is not returned as
    /// solved. Smoothing is the pipeline's next stage ([`super::simplify`]).
    pub fn finish(self, raw: Vec<State>, dense: Vec<State>, checker: &Checker) -> Solution {
        // Last line of defence: every planner assembles its dense path from checked pieces.
        let mut seq = SeqCheck::new(checker);
        if !dense.iter().all(|s| seq.valid(s)) {
            return self.fail(PlanStatus::NoPath);
        }
        let stats = self.stats();
        Solution {
            status: PlanStatus::Solved,
            trees: self.trees,
            raw_path: raw,
            dense_path: dense,
            smoothed: Vec::new(),
            reference: None,
            stats,
            details: None,
            reason: None,
        }
    }
}
