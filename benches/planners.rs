//! Planner benchmarks: one plan from the start per world and planner (cycling over fixed
//! seeds), and the building blocks (validity checker, PPM build, one tree extension).
//!
//! `cargo bench --bench planners`; kept short (10 samples, 2 s per benchmark).

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use prrtc::geometry::{P, convex_contains};
use prrtc::planning::ppm::{Ppm, PpmParams, sigma_metres};
use prrtc::planning::tree::{Steering, Tree};
use prrtc::planning::validity::Checker;
use prrtc::planning::validity::seq::SeqCheck;
use prrtc::planning::{self, Problem};
use prrtc::world::{PlannerKind, World};

/// Seeds the planner benchmarks cycle over.
const SEEDS: [u64; 8] = [0, 1, 2, 3, 4, 5, 6, 7];

const KINDS: [PlannerKind; 4] = [
    PlannerKind::Rrt,
    PlannerKind::Prrt,
    PlannerKind::RrtConnect,
    PlannerKind::Prrtc,
];

/// Every `worlds/*.ron` and `worlds/roads/*.ron` (the real-road suite, named `roads_…`),
/// sorted by name.
fn worlds() -> Vec<(String, World)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("worlds");
    let mut paths: Vec<(String, PathBuf)> = Vec::new();
    for (dir, prefix) in [(root.clone(), ""), (root.join("roads"), "roads_")] {
        let found = std::fs::read_dir(&dir)
            .expect("worlds/ exists")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "ron"));
        for p in found {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            paths.push((format!("{prefix}{stem}"), p));
        }
    }
    paths.sort();
    paths
        .into_iter()
        .map(|(name, p)| {
            let w = World::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (name, w)
        })
        .collect()
}

fn bench_plans(c: &mut Criterion) {
    for (name, world) in worlds() {
        let problem = world.problem_at_start();
        let mut g = c.benchmark_group(format!("plan/{name}"));
        for kind in KINDS {
            let mut k = 0usize;
            // one planner instance per planner and world, as in an episode or `compare`
            // (it keeps which map cells are drivable across its plans)
            let mut pipeline = planning::Pipeline::of(&kind.into(), &problem);
            g.bench_function(kind.name(), |b| {
                b.iter(|| {
                    let seed = SEEDS[k % SEEDS.len()];
                    k += 1;
                    black_box(pipeline.plan(&problem, seed))
                })
            });
        }
        g.finish();
    }
}

/// The PPM the pRRT sampler builds toward the destination with every obstacle considered
/// (the same inputs as the planners' sampler, through the public [`Ppm::build`]).
fn build_ppm(problem: &Problem) -> Ppm {
    let c = problem.config;
    let (min, max) = problem.bounds;
    let params = PpmParams {
        min,
        max,
        cell: c.ppm_cell,
        goal: problem.goal.pos,
        bias: c.bias,
        sigma_m: sigma_metres(c.sigma, c.sigma_units, min, max),
        band: c.ppm_obstacle_band,
        factor: c.ppm_obstacle_factor,
    };
    let drivable = |q: &P| problem.roads.iter().any(|r| convex_contains(r, q));
    let dist = |q: &P| {
        problem
            .obstacles
            .iter()
            .map(|o| o.shape.signed_distance(q))
            .fold(f64::INFINITY, f64::min)
    };
    Ppm::build(params, &drivable, &dist)
}

fn bench_blocks(c: &mut Criterion) {
    let worlds = worlds();
    let (_, world) = worlds
        .iter()
        .find(|(n, _)| n == "comparison")
        .expect("worlds/comparison.ron");
    let problem = world.problem_at_start();
    let all: Vec<usize> = (0..problem.obstacles.len()).collect();
    let mut g = c.benchmark_group("blocks/comparison");
    g.bench_function("checker_new", |b| {
        b.iter(|| black_box(Checker::new(&problem, &all)))
    });
    let checker = Checker::new(&problem, &all);
    g.bench_function("footprint_check", |b| {
        b.iter(|| black_box(checker.valid(black_box(&problem.start))))
    });
    // one validity query, cycling over the dense states of a solved prrtc plan (states
    // near curbs and obstacles as a plan meets them, not only the start)
    let plan = planning::plan(PlannerKind::Prrtc, &problem, 1);
    let states = plan.dense_path.clone();
    assert!(!states.is_empty(), "comparison.ron: seed 1 solves");
    let mut k = 0usize;
    g.bench_function("validity_query", |b| {
        b.iter(|| {
            k = (k + 1) % states.len();
            black_box(checker.valid(black_box(&states[k])))
        })
    });
    // the same states in driving order through one sequence check, as the planners ask
    // them (certificates decide most): the time per state is this over states.len()
    g.throughput(criterion::Throughput::Elements(states.len() as u64));
    g.bench_function("validity_sequence", |b| {
        b.iter(|| {
            let mut seq = SeqCheck::new(&checker);
            black_box(states.iter().filter(|s| seq.valid(s)).count())
        })
    });
    g.throughput(criterion::Throughput::Elements(1));
    let steering = Steering::from_problem(&problem);
    g.bench_function("arc_check", |b| {
        b.iter(|| {
            black_box(checker.arc_valid(
                black_box(&problem.start),
                steering.speed,
                0.2,
                steering.dt,
            ))
        })
    });
    g.bench_function("ppm_build", |b| b.iter(|| black_box(build_ppm(&problem))));
    // one extension of a fresh tree from the start toward a point 10 m ahead
    let s = problem.start;
    let sample = P::new(s.x + 10.0 * s.heading.cos(), s.y + 10.0 * s.heading.sin());
    g.bench_function("tree_extend", |b| {
        b.iter_batched(
            || Tree::new(problem.start, false),
            |mut t| {
                black_box(t.extend(sample, &checker, &steering, &problem.goal));
                t
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_plans, bench_blocks
}
criterion_main!(benches);
