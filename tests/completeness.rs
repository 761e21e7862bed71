//! Completeness (issue "Planners that find a path wherever the car can drive"): on the
//! real-road suite `worlds/roads/`, Hybrid A* is the feasibility reference and every
//! sampling planner is held to it; no planner says `no_path` before its budget is spent;
//! every returned path is valid at 4× the check resolution; over random lots, wherever
//! Hybrid A* finds a path, every sampling planner finds one within 10× the default budget.

use std::path::PathBuf;

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use prrtc::planning::validity::Checker;
use prrtc::planning::{
    self, PlanStatus, PlannerKind, Problem, Registry, Solution, polyline_states,
};
use prrtc::world::World;

fn road_worlds() -> Vec<(String, World)> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/roads"));
    let files = prrtc::world::world_files(&dir).unwrap();
    assert!(
        files.len() >= 8,
        "the road suite has {} worlds",
        files.len()
    );
    files
        .iter()
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            (stem, World::load(p).unwrap_or_else(|e| panic!("{e}")))
        })
        .collect()
}

fn expects_path(w: &World) -> bool {
    w.spec
        .expect
        .as_ref()
        .and_then(|x| x.outcome.as_deref())
        .is_none_or(|o| o == "reached")
}

fn hybrid(problem: &Problem) -> Solution {
    planning::plan(
        Registry::builtin().resolve("hybrid-astar").unwrap(),
        problem,
        0,
    )
}

/// Every dense and smoothed state of a solved plan is valid at a quarter of the check
/// resolution.
fn assert_valid_at_4x(name: &str, problem: &Problem, sol: &Solution) {
    let all: Vec<usize> = (0..problem.obstacles.len()).collect();
    let fine = Checker::with_resolution(problem, &all, problem.config.check_resolution / 4.0);
    for s in &sol.dense_path {
        assert!(fine.valid(s), "{name}: dense state invalid at 4x: {s:?}");
    }
    for s in polyline_states(&sol.smoothed, 1.0, &fine) {
        assert!(
            fine.valid(&s),
            "{name}: smoothed state invalid at 4x: {s:?}"
        );
    }
}

#[test]
fn hybrid_astar_solves_the_solvable_road_worlds_and_proves_the_other() {
    for (name, w) in road_worlds() {
        let p = w.problem_at_start();
        let sol = hybrid(&p);
        if expects_path(&w) {
            assert_eq!(sol.status, PlanStatus::Solved, "{name}");
            assert_valid_at_4x(&name, &p, &sol);
        } else {
            assert_eq!(sol.status, PlanStatus::Infeasible, "{name}");
        }
    }
}

/// The planners the suite's success target applies to ([`PlannerKind::Rrt`], the paper's
/// uniform baseline, is checked for valid paths and spent budgets only; its success rates are
/// in docs/results.md).
const HELD: [PlannerKind; 3] = [
    PlannerKind::Prrt,
    PlannerKind::RrtConnect,
    PlannerKind::Prrtc,
];

#[test]
fn sampling_planners_solve_what_hybrid_astar_solves_and_spend_their_budget_otherwise() {
    const SEEDS: u64 = 20;
    let mut short = Vec::new();
    for (name, w) in road_worlds() {
        let p = w.problem_at_start();
        let solvable = hybrid(&p).status == PlanStatus::Solved;
        for kind in PlannerKind::ALL {
            let mut solved = 0;
            for seed in 0..SEEDS {
                let sol = planning::plan(kind, &p, seed);
                match sol.status {
                    PlanStatus::Solved => {
                        solved += 1;
                        assert_valid_at_4x(&format!("{name} {}", kind.name()), &p, &sol);
                    }
                    // no early "no path": a sampling planner gives up only with its budget
                    // spent
                    PlanStatus::NoPath => assert_eq!(
                        sol.stats.iterations,
                        p.config.max_iterations,
                        "{name} {} seed {seed}: no_path before the budget was spent",
                        kind.name()
                    ),
                    s => panic!("{name} {} seed {seed}: {s:?}", kind.name()),
                }
            }
            if !solvable {
                assert_eq!(solved, 0, "{name} {}", kind.name());
            } else if HELD.contains(&kind) && solved * 100 < SEEDS * 95 {
                short.push(format!("{name} {}: {solved}/{SEEDS}", kind.name()));
            }
        }
    }
    assert!(
        short.is_empty(),
        "below 95 % where Hybrid A* finds a path:\n{}",
        short.join("\n")
    );
}

/// A 40 × 40 m lot with `obstacles` (x, y, size, heading) and the start and destination.
fn lot(
    obstacles: &[(f64, f64, f64, f64)],
    start: (f64, f64, f64),
    goal: (f64, f64),
) -> Option<World> {
    let mut obs = String::new();
    for (k, &(x, y, size, h)) in obstacles.iter().enumerate() {
        obs.push_str(&format!(
            "(name: \"o{k}\", kind: Vehicle(length: {:.2}, width: {:.2}), pose: (x: {x:.2}, y: {y:.2}, heading: {h:.3})),\n",
            2.0 + size,
            1.2 + size / 3.0
        ));
    }
    let text = format!(
        "(bounds: (min: (0.0, 0.0), max: (40.0, 40.0)),
          roads: [Rect(min: (0.0, 0.0), max: (40.0, 40.0))],
          start: (x: {:.2}, y: {:.2}, heading: {:.3}),
          destination: (x: {:.2}, y: {:.2}),
          obstacles: [{obs}])",
        start.0, start.1, start.2, goal.0, goal.1
    );
    World::from_ron_str(&text).ok()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, rng_seed: RngSeed::Fixed(0x10_7e57), ..ProptestConfig::default() })]

    /// Over random lots: where Hybrid A* finds a path, every sampling planner finds one
    /// within 10× the default budget.
    #[test]
    fn where_hybrid_astar_finds_a_path_every_sampling_planner_does(
        obstacles in proptest::collection::vec((6.0f64..34.0, 6.0f64..34.0, 0.0f64..3.0, -3.2f64..3.2), 0..9),
        start in (3.0f64..8.0, 4.0f64..36.0, -1.0f64..1.0),
        goal in (32.0f64..37.0, 4.0f64..36.0),
        seed in 0u64..1000,
    ) {
        let Some(w) = lot(&obstacles, start, goal) else { return Ok(()) };
        let mut p = w.problem_at_start();
        prop_assume!(hybrid(&p).status == PlanStatus::Solved);
        p.config.max_iterations *= 10;
        for kind in PlannerKind::ALL {
            let sol = planning::plan(kind, &p, seed);
            prop_assert_eq!(sol.status, PlanStatus::Solved, "{} found no path", kind.name());
            assert_valid_at_4x(kind.name(), &p, &sol);
        }
    }
}
