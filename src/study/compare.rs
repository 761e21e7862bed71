//! Planner comparison: the paper's iteration table, over seeds 0..N−1 on one world.

use serde::Serialize;

use crate::io::ompl::RunRecord;
use crate::planning::prrtc::Trace;
use crate::planning::{Pipeline, PlanStatus, PlannerSpec, Problem};
use crate::world::World;

/// One planner's row of the comparison table.
#[derive(Debug, Clone, Serialize)]
pub struct CompareRow {
    /// Planner name.
    pub planner: String,
    /// Fraction of runs that returned `Solved`.
    pub success_rate: f64,
    /// Mean sampling iterations over the solved runs (the paper's "average iterations").
    pub mean_iterations: f64,
    /// Median sampling iterations over the solved runs.
    pub median_iterations: f64,
    /// Mean sampling iterations over all runs, failed ones included (at their budget use).
    pub mean_iterations_all: f64,
    /// Median planning wall time over all runs [ms].
    pub median_planning_time_ms: f64,
    /// Mean smoothed path length over the solved runs [m].
    pub mean_path_length_m: f64,
    /// pRRT-Connect only (else `null`): mean iterations of its first, obstacle-free pRRT
    /// tree, over the solved runs whose first tree reached the destination (a run solved
    /// only by the all-obstacles fallback after the first tree failed is left out) — the
    /// part of their iterations spent before any intermediate goal.
    pub mean_initial_iterations: Option<f64>,
    /// pRRT-Connect only (else `null`): over the same runs, the fraction whose obstacle-free
    /// path was hindered by a detected obstacle.
    pub hindered_rate: Option<f64>,
}

/// The whole table.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// World name.
    pub world: String,
    /// Runs per planner.
    pub runs: usize,
    /// One row per planner.
    pub planners: Vec<CompareRow>,
}

pub use crate::stats::median;

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Plans `runs` times (seeds 0..runs) with each planner in the world as sensed from the
/// start, single-threaded so that planning times are comparable.
pub fn compare(
    world: &World,
    problem: &Problem,
    planners: &[PlannerSpec],
    runs: usize,
) -> Comparison {
    compare_with_runs(world, problem, planners, runs).0
}

/// [`compare`], also returning every run of every planner (in `planners` order).
pub fn compare_with_runs(
    world: &World,
    problem: &Problem,
    planners: &[PlannerSpec],
    runs: usize,
) -> (Comparison, Vec<Vec<RunRecord>>) {
    let mut records = Vec::new();
    let rows = planners
        .iter()
        .map(|k| {
            let mut iters_ok = Vec::new();
            let mut iters_all = Vec::new();
            let mut times = Vec::new();
            let mut lengths = Vec::new();
            let mut ok = 0usize;
            let mut initial = Vec::new();
            let mut hindered = 0usize;
            let mut recs = Vec::new();
            // one planner instance per planner, kept across the seeds like across the
            // replans of an episode
            let mut pipeline = Pipeline::of(k, problem);
            for seed in 0..runs as u64 {
                let sol = pipeline.plan(problem, seed);
                times.push(sol.stats.wall_time_s * 1000.0);
                iters_all.push(sol.stats.iterations as f64);
                let solved = sol.status == PlanStatus::Solved;
                if solved {
                    ok += 1;
                    iters_ok.push(sol.stats.iterations as f64);
                    lengths.push(sol.path_length());
                    if let Some(i) = sol.stats.initial_iterations {
                        initial.push(i as f64);
                        hindered += usize::from(!Trace::of(&sol).hindering.is_empty());
                    }
                }
                recs.push(RunRecord {
                    seed,
                    status: sol.status,
                    iterations: sol.stats.iterations,
                    time_s: sol.stats.wall_time_s,
                    path_length_m: solved.then(|| sol.path_length()),
                    tree_nodes: sol.stats.tree_sizes.iter().sum(),
                });
            }
            records.push(recs);
            CompareRow {
                planner: k.name().into(),
                success_rate: if runs == 0 {
                    0.0
                } else {
                    ok as f64 / runs as f64
                },
                mean_iterations: mean(&iters_ok),
                median_iterations: median(&mut iters_ok.clone()),
                mean_iterations_all: mean(&iters_all),
                median_planning_time_ms: median(&mut times),
                mean_path_length_m: mean(&lengths),
                mean_initial_iterations: (!initial.is_empty()).then(|| mean(&initial)),
                hindered_rate: (!initial.is_empty())
                    .then(|| hindered as f64 / initial.len() as f64),
            }
        })
        .collect();
    (
        Comparison {
            world: world.name.clone(),
            runs,
            planners: rows,
        },
        records,
    )
}

impl Comparison {
    /// A plain-text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "world {} — {} runs per planner (seeds 0..{})\n{:<12} {:>8} {:>10} {:>10} {:>10} {:>10} {:>10}\n",
            self.world,
            self.runs,
            self.runs,
            "planner",
            "success",
            "mean_it",
            "median_it",
            "mean_all",
            "med_ms",
            "length_m"
        );
        for r in &self.planners {
            s.push_str(&format!(
                "{:<12} {:>7.0}% {:>10.1} {:>10.1} {:>10.1} {:>10.3} {:>10.2}\n",
                r.planner,
                r.success_rate * 100.0,
                r.mean_iterations,
                r.median_iterations,
                r.mean_iterations_all,
                r.median_planning_time_ms,
                r.mean_path_length_m
            ));
        }
        for r in &self.planners {
            if let (Some(i), Some(h)) = (r.mean_initial_iterations, r.hindered_rate) {
                s.push_str(&format!(
                    "{}: {:.1} of its mean iterations are the obstacle-free first tree; \
                     hindered in {:.0}% of solved runs\n",
                    r.planner,
                    i,
                    h * 100.0
                ));
            }
        }
        s
    }
}
