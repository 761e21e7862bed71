//! Closed-loop costs: one MPC solve, one Stanley step, one rapier step, one sensing query,
//! and a whole episode of `worlds/one_lane_left_turn.ron`.
//!
//! `cargo bench --bench loop`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use prrtc::episode::{EpisodeConfig, run_episode};
use prrtc::planning;
use prrtc::sim::{Command, Sim};
use prrtc::tracking::mpc::Mpc;
use prrtc::tracking::stanley::Stanley;
use prrtc::world::PlannerKind;
use prrtc::world::World;

fn world() -> World {
    World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/one_lane_left_turn.ron"
    ))
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let w = world();
    let problem = w.problem_at_start();
    let sol = planning::plan(PlannerKind::Prrtc, &problem, 0);
    let path = sol.reference.clone().expect("the world is solvable");
    let v = w.spec.ego;
    let mut mpc = Mpc::new(&w.spec.tracker, &v, 0.1).unwrap();
    let mut s_now = 0.0;
    c.bench_function("mpc_solve", |b| {
        b.iter(|| {
            s_now = (s_now + 0.37) % (path.length() - 1.0);
            black_box(mpc.solve(&path, s_now, 3.0, path.length()))
        })
    });
    let stanley = Stanley::new(&w.spec.tracker, &v).unwrap();
    let state = problem.start;
    c.bench_function("stanley_step", |b| {
        b.iter(|| black_box(stanley.steer(&path, black_box(&state))))
    });
    let mut sim = Sim::new(&w, 0);
    c.bench_function("rapier_step", |b| {
        b.iter(|| {
            if sim.time() > 5.0 {
                sim = Sim::new(&w, 0);
            }
            black_box(sim.step(Command {
                steer: 0.0,
                speed: 2.0,
            }))
        })
    });
    let sim = Sim::new(&w, 0);
    c.bench_function("sensing", |b| {
        b.iter(|| black_box(sim.detected_obstacles()))
    });
    let cfg = EpisodeConfig::from_world(&w);
    let mut g = c.benchmark_group("episode");
    g.sample_size(20);
    g.bench_function("one_lane_left_turn", |b| {
        b.iter(|| black_box(run_episode(&w, &cfg)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
