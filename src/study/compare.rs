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
    /// Mean sampling iterations over the solved runs (the paper's "average iterations");
    /// `null` without solved runs.
    pub mean_iterations: Option<f64>,
    /// 95 % confidence interval of `mean_iterations` ([`crate::stats::bootstrap_mean_ci95`],
    /// seeded); `null` without solved runs.
    pub mean_iterations_ci95: Option<[f64; 2]>,
    /// Median sampling iterations over the solved runs; `null` without solved runs.
    pub median_iterations: Option<f64>,
    /// Mean sampling iterations over all runs, failed ones included (at their budget use).
    pub mean_iterations_all: f64,
    /// Median planning wall time over all runs [ms].
    pub median_planning_time_ms: f64,
    /// Mean smoothed path length over the solved runs [m]; `null` without solved runs.
    pub mean_path_length_m: Option<f64>,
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
    /// With both `prrt` and `prrtc` compared: whether the obstacles hinder the tree — pRRT's
    /// mean iterations are at least [`HINDERED_FACTOR`] × pRRT-Connect's obstacle-free first
    /// tree (`mean_initial_iterations`); `null` otherwise.
    pub hindered: Option<bool>,
}

/// A world is *hindered* when pRRT's mean iterations are at least this multiple of
/// pRRT-Connect's obstacle-free first tree (the paper-method issue's definition).
pub const HINDERED_FACTOR: f64 = 1.5;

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
                mean_iterations: (ok > 0).then(|| mean(&iters_ok)),
                mean_iterations_ci95: crate::stats::bootstrap_mean_ci95(&iters_ok),
                median_iterations: (ok > 0).then(|| median(&mut iters_ok.clone())),
                mean_iterations_all: mean(&iters_all),
                median_planning_time_ms: median(&mut times),
                mean_path_length_m: (ok > 0).then(|| mean(&lengths)),
                mean_initial_iterations: (!initial.is_empty()).then(|| mean(&initial)),
                hindered_rate: (!initial.is_empty())
                    .then(|| hindered as f64 / initial.len() as f64),
            }
        })
        .collect();
    let mut c = Comparison {
        world: world.name.clone(),
        runs,
        planners: rows,
        hindered: None,
    };
    c.hindered = c.classify();
    (c, records)
}

impl Comparison {
    fn row(&self, name: &str) -> Option<&CompareRow> {
        self.planners.iter().find(|r| r.planner == name)
    }

    /// Whether the world is hindered (see [`Comparison::hindered`]).
    fn classify(&self) -> Option<bool> {
        let prrt = self.row("prrt")?;
        let first = self.row("prrtc")?.mean_initial_iterations?;
        Some(prrt.mean_iterations? >= HINDERED_FACTOR * first)
    }

    /// A plain-text table.
    pub fn table(&self) -> String {
        let mut s = format!(
            "world {} — {} per planner ({})\n{:<12} {:>8} {:>10} {:>17} {:>10} {:>10} {:>10} {:>10}\n",
            crate::io::text::plain_name(&self.world),
            crate::io::text::count(self.runs, "run", "runs"),
            crate::io::text::seed_range(self.runs),
            "planner",
            "success",
            "mean_it",
            "mean_it_ci95",
            "median_it",
            "mean_all",
            "med_ms",
            "length_m"
        );
        // a value over the solved runs; "—" without any
        let or_dash =
            |v: Option<f64>, digits: usize| v.map_or("—".into(), |x| format!("{x:.digits$}"));
        for r in &self.planners {
            let ci = r
                .mean_iterations_ci95
                .map_or("—".to_string(), |[lo, hi]| format!("[{lo:.1}, {hi:.1}]"));
            s.push_str(&format!(
                "{:<12} {:>7.0}% {:>10} {:>17} {:>10} {:>10.1} {:>10.3} {:>10}\n",
                r.planner,
                r.success_rate * 100.0,
                or_dash(r.mean_iterations, 1),
                ci,
                or_dash(r.median_iterations, 1),
                r.mean_iterations_all,
                r.median_planning_time_ms,
                or_dash(r.mean_path_length_m, 2)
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
        if let (Some(h), Some(p), Some(c)) = (self.hindered, self.row("prrt"), self.row("prrtc")) {
            let first = c.mean_initial_iterations.unwrap_or(f64::NAN);
            s.push_str(&format!(
                "{}: prrt {:.1} {} {HINDERED_FACTOR} × prrtc's first tree {:.1}; prrtc / prrt = {:.2}\n",
                if h { "hindered" } else { "not hindered" },
                p.mean_iterations.unwrap_or(f64::NAN),
                if h { "≥" } else { "<" },
                first,
                c.mean_iterations.unwrap_or(f64::NAN) / p.mean_iterations.unwrap_or(f64::NAN)
            ));
        }
        s
    }
}
