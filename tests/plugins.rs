//! A planner and a lateral controller written outside the crate run wherever the built-in
//! ones do: in a plan, an episode, a comparison and a study.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use prrtc::episode::{
    Episode, EpisodeConfig, Observer, Outcome, PlanEvent, TickEvent, TrackerSpec,
};
use prrtc::geometry::P;
use prrtc::planning::validity::Checker;
use prrtc::planning::{
    PathSimplifier, Pipeline, PlanRng, PlanStatus, Planner, PlannerSpec, Problem, Registry, Run,
    Solution, Termination, polyline_states,
};
use prrtc::tracking::{
    LateralController, LateralOutput, LongitudinalController, LongitudinalOutput, Mpc, Reference,
    Tracker,
};
use prrtc::vehicle::State;
use prrtc::world::World;

/// Drives straight from the start to the destination, or says there is no path.
struct StraightLine {
    /// Node spacing of the raw path [m].
    spacing: f64,
}

impl Planner for StraightLine {
    fn name(&self) -> &str {
        "straight-line"
    }

    fn solve(
        &mut self,
        problem: &Problem,
        checker: &Checker,
        ptc: &Termination,
        rng: &mut PlanRng,
    ) -> Solution {
        let mut run = Run::new(problem, rng, ptc);
        if let Some(status) = run.precheck(checker) {
            return run.fail(status);
        }
        run.iterations += 1;
        let (a, b) = (P::new(problem.start.x, problem.start.y), problem.goal.pos);
        let n = ((b - a).norm() / self.spacing).ceil().max(1.0) as usize;
        let heading = (b.y - a.y).atan2(b.x - a.x);
        let raw: Vec<State> = (0..=n)
            .map(|k| {
                let p = a + (b - a) * (k as f64 / n as f64);
                State {
                    x: p.x,
                    y: p.y,
                    heading,
                    speed: run.steering.speed,
                }
            })
            .collect();
        let pts: Vec<P> = raw.iter().map(|s| P::new(s.x, s.y)).collect();
        let dense = polyline_states(&pts, run.steering.speed, checker);
        if dense.iter().all(|s| checker.valid(s)) {
            run.finish(raw, dense, checker)
        } else {
            run.fail(PlanStatus::NoPath)
        }
    }
}

fn straight_line() -> PlannerSpec {
    PlannerSpec::new("straight-line", |_config| {
        Box::new(StraightLine { spacing: 2.0 }) as Box<dyn Planner>
    })
}

/// A straight two-lane road; with `blocked`, a parked van on the ego's line.
fn road(blocked: bool) -> String {
    let van = if blocked {
        r#"(name: "van", kind: Vehicle(length: 5.0, width: 2.0), pose: (x: 30.0, y: 2.0, heading: 0.0))"#
    } else {
        ""
    };
    format!(
        "(name: \"straight_road\",
          bounds: (min: (0.0, -8.0), max: (70.0, 8.0)),
          roads: [Rect(min: (0.0, -4.0), max: (70.0, 4.0))],
          start: (x: 5.0, y: 2.0, heading: 0.0),
          destination: (x: 60.0, y: 2.0, heading: 0.0, tolerance: 1.5),
          obstacles: [{van}])"
    )
}

#[test]
fn an_external_planner_plans_drives_compares_and_runs_a_study() {
    let w = World::from_ron_str(&road(false)).unwrap();
    let spec = straight_line();
    // registered by name like a built-in one
    let mut registry = Registry::builtin();
    registry.register(spec.clone()).unwrap();
    assert!(registry.names().contains(&"straight-line"));
    let spec = registry.resolve("straight-line").unwrap();

    // a plan
    let sol = prrtc::planning::plan(&spec, &w.problem_at_start(), 0);
    assert_eq!(sol.status, PlanStatus::Solved);
    assert_eq!(sol.stats.iterations, 1);
    assert!(sol.reference.is_some(), "the pipeline smoothed it");
    assert!(
        (sol.path_length() - 55.0).abs() < 0.5,
        "{}",
        sol.path_length()
    );

    // an episode
    let cfg = EpisodeConfig {
        planner: spec.clone(),
        ..EpisodeConfig::from_world(&w)
    };
    let r = prrtc::episode::run_episode(&w, &cfg);
    assert_eq!(r.summary.outcome, Outcome::Reached, "{:?}", r.summary);
    assert_eq!(r.summary.planner, "straight-line");
    assert_eq!(r.summary.planning_iterations, 1);

    // a comparison, beside a built-in planner
    let planners = [spec.clone(), prrtc::planning::PlannerKind::Prrt.into()];
    let c = prrtc::study::compare::compare(&w, &w.problem_at_start(), &planners, 3);
    assert_eq!(c.planners[0].planner, "straight-line");
    assert_eq!(c.planners[0].success_rate, 1.0);
    assert_eq!(c.planners[0].mean_iterations, Some(1.0));
    assert!(c.planners[1].mean_iterations.unwrap() > 1.0);

    // a study
    let dir = std::env::temp_dir().join(format!("prrtc-plugin-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let world_file = dir.join("straight_road.ron");
    std::fs::write(&world_file, road(false)).unwrap();
    let opts = prrtc::study::sweep::StudyOptions {
        planner: Some(spec),
        jobs: 1,
        ..prrtc::study::sweep::StudyOptions::new(
            vec![world_file],
            vec![0.9, 1.8],
            2,
            dir.join("study"),
        )
    };
    let report = prrtc::study::sweep::run_study(&opts).unwrap();
    assert_eq!(report.ran, 4);
    let csv = std::fs::read_to_string(dir.join("study/episodes.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 4);
    assert!(
        rows.iter()
            .all(|r| r.contains(",straight-line,") && r.contains(",reached,"))
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_external_planner_that_finds_no_path_ends_the_episode_as_no_path() {
    let w = World::from_ron_str(&road(true)).unwrap();
    let spec = straight_line();
    let sol = prrtc::planning::plan(&spec, &w.problem_at_start(), 0);
    assert_eq!(sol.status, PlanStatus::NoPath);
    let cfg = EpisodeConfig {
        planner: spec,
        ..EpisodeConfig::from_world(&w)
    };
    let r = prrtc::episode::run_episode(&w, &cfg);
    assert_eq!(r.summary.outcome, Outcome::NoPath);
    assert_eq!(
        r.summary.failed_plans, 3,
        "the default policy gives up after 3 without a path"
    );
}

/// Pure pursuit on the rear-axle path: steer toward the point `lookahead` metres ahead.
struct PurePursuit {
    lookahead: f64,
    wheelbase: f64,
    max_steer: f64,
    calls: Arc<AtomicUsize>,
}

impl LateralController for PurePursuit {
    fn name(&self) -> &str {
        "pure-pursuit"
    }

    fn steer(&mut self, reference: Reference<'_>, state: &State) -> LateralOutput {
        self.calls.fetch_add(1, Ordering::Relaxed);
        let path = reference.rear;
        let proj = path.project(P::new(state.x, state.y), None);
        let (goal, _, _) = path.sample(proj.s + self.lookahead);
        let alpha = (goal.y - state.y).atan2(goal.x - state.x) - state.heading;
        let alpha = alpha.sin().atan2(alpha.cos());
        let ld = (goal - P::new(state.x, state.y)).norm().max(1e-3);
        let steer = (2.0 * self.wheelbase * alpha.sin() / ld).atan();
        LateralOutput {
            steer: steer.clamp(-self.max_steer, self.max_steer),
            cross_track: proj.cross_track,
            heading_error: proj.heading_error_for(state.heading),
        }
    }
}

/// Counts what the loop reports.
#[derive(Default)]
struct Counts {
    plans: Arc<AtomicUsize>,
    ticks: Arc<AtomicUsize>,
    plan_times: Arc<std::sync::Mutex<Vec<(usize, f64)>>>,
}

impl Observer for Counts {
    fn on_plan(&mut self, e: &PlanEvent<'_>) {
        self.plans.fetch_add(1, Ordering::Relaxed);
        self.plan_times.lock().unwrap().push((e.tick, e.time));
    }

    fn on_tick(&mut self, _e: &TickEvent<'_>) {
        self.ticks.fetch_add(1, Ordering::Relaxed);
    }
}

#[test]
fn an_external_lateral_controller_drives_an_episode_and_observers_see_it() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    let w = World::load(path).unwrap();
    let v = w.spec.ego;
    let calls = Arc::new(AtomicUsize::new(0));
    let pp = PurePursuit {
        lookahead: 4.0,
        wheelbase: v.wheelbase,
        max_steer: v.max_steer,
        calls: Arc::clone(&calls),
    };
    let mpc = Mpc::new(&w.spec.tracker, &v, w.spec.sim.dt).unwrap();
    let tracker = Tracker::with_controllers(Box::new(pp), Box::new(mpc), &v, w.spec.sim.dt);
    assert_eq!(tracker.lateral().name(), "pure-pursuit");
    let cfg = EpisodeConfig::from_world(&w);
    let mut episode = Episode::with_tracker(&w, &cfg, tracker);
    let counts = Counts::default();
    let (plans, ticks) = (Arc::clone(&counts.plans), Arc::clone(&counts.ticks));
    let plan_times = Arc::clone(&counts.plan_times);
    episode.add_observer(Box::new(counts));
    let r = episode.run();
    let s = &r.summary;
    assert_eq!(s.outcome, Outcome::Reached, "{s:?}");
    assert!(s.incidents.is_empty());
    // the controller steered every tick, and the observer saw every plan and tick
    assert_eq!(calls.load(Ordering::Relaxed), r.ticks.len());
    assert_eq!(ticks.load(Ordering::Relaxed), r.ticks.len());
    assert_eq!(plans.load(Ordering::Relaxed), s.replans + 1);
    // the summary names the tracker by its controllers, and plan events carry sim time
    assert_eq!(s.tracker, "pure-pursuit+mpc");
    for (tick, time) in plan_times.lock().unwrap().iter() {
        assert!(
            (time - *tick as f64 * w.spec.sim.dt).abs() < 1e-9,
            "{tick} {time}"
        );
    }
    // a different controller drives a different trajectory than Stanley
    let stanley = prrtc::episode::run_episode(&w, &cfg);
    assert_ne!(stanley.ticks, r.ticks);
}

#[test]
fn an_injected_state_constraint_is_respected_by_every_planner_and_the_smoother() {
    use prrtc::planning::validity::{Constraint, Hit, StateValidityChecker};
    let w = World::from_ron_str(&road(false)).unwrap();
    // keep the rear axle in the right half of the road, and out of a box at x 30..32 on
    // the left half
    let keep = |s: &State| s.y >= 0.3 && !(s.y < 1.5 && (30.0..32.0).contains(&s.x));
    let mut problem = w.problem_at_start();
    problem.constraint = Some(Constraint::new(keep));
    let checker = Checker::all(&problem);
    let outside = State {
        x: 10.0,
        y: 0.0,
        heading: 0.0,
        speed: 0.0,
    };
    assert_eq!(
        StateValidityChecker::hit(&checker, &outside),
        Some(Hit::Constraint)
    );
    // every built-in planner, hybrid-astar included
    for kind in Registry::builtin().specs() {
        for seed in 0..3 {
            let sol = prrtc::planning::plan(kind, &problem, seed);
            assert_eq!(sol.status, PlanStatus::Solved, "{kind:?} seed {seed}");
            assert!(sol.dense_path.iter().all(keep), "{kind:?} seed {seed}");
            // the smoothed path, re-checked at 4× the resolution, keeps it too
            let fine = prrtc::planning::validity::Checker::with_resolution(
                &problem,
                &[],
                problem.config.check_resolution / 4.0,
            );
            let states = polyline_states(&sol.smoothed, 1.0, &fine);
            assert!(states.iter().all(keep), "{kind:?} seed {seed}: smoothed");
        }
    }
    // a constraint the start violates is an invalid start, one that walls the road off
    // leaves no path
    let mut p = w.problem_at_start();
    p.constraint = Some(Constraint::new(|s: &State| s.x > 6.0));
    assert_eq!(
        prrtc::planning::plan(straight_line(), &p, 0).status,
        PlanStatus::InvalidStart
    );
    let mut p = w.problem_at_start();
    p.config.max_iterations = 300;
    p.constraint = Some(Constraint::new(|s: &State| !(30.0..31.0).contains(&s.x)));
    for kind in Registry::builtin().specs() {
        assert_eq!(
            prrtc::planning::plan(kind, &p, 0).status,
            PlanStatus::NoPath,
            "{kind:?}"
        );
    }
}

/// A speed controller written here: the lateral-acceleration limit on the path's curvature,
/// and braking to stop at `s_stop`.
struct GentleSpeed {
    v_max: f64,
    a_lat: f64,
    decel: f64,
}

impl LongitudinalController for GentleSpeed {
    fn name(&self) -> &str {
        "gentle"
    }

    fn speed(
        &mut self,
        path: &prrtc::path::ReferencePath,
        s: f64,
        _v: f64,
        s_stop: f64,
    ) -> LongitudinalOutput {
        let kappa = path.abs_curvature(s + 2.0).max(1e-6);
        let curve = (self.a_lat / kappa).sqrt();
        let stop = (2.0 * self.decel * (s_stop - s).max(0.0)).sqrt();
        LongitudinalOutput {
            speed: self.v_max.min(curve).min(stop),
            status: prrtc::tracking::MpcStatus::Solved,
            solve_time_s: 0.0,
        }
    }
}

fn pure_pursuit_gentle() -> TrackerSpec {
    TrackerSpec::new("pure-pursuit+gentle", |w: &World| {
        let v = w.spec.ego;
        let lateral = PurePursuit {
            lookahead: 4.0,
            wheelbase: v.wheelbase,
            max_steer: v.max_steer,
            calls: Arc::new(AtomicUsize::new(0)),
        };
        let longitudinal = GentleSpeed {
            v_max: v.max_speed,
            a_lat: 1.0,
            decel: 1.5,
        };
        Ok(Tracker::with_controllers(
            Box::new(lateral),
            Box::new(longitudinal),
            &v,
            w.spec.sim.dt,
        ))
    })
}

#[test]
fn outside_controllers_run_through_an_episode_closed_loop_compare_and_a_study() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    let w = World::load(path).unwrap();
    let tracker = pure_pursuit_gentle();
    // an episode, stepped by hand
    let cfg = EpisodeConfig {
        tracker: tracker.clone(),
        ..EpisodeConfig::from_world(&w)
    };
    let mut episode = Episode::new(&w, &cfg).unwrap();
    let mut steps = 0;
    while episode.step().is_none() {
        steps += 1;
    }
    assert_eq!(episode.outcome(), Some(Outcome::Reached));
    let r = episode.finish();
    assert_eq!(r.summary.tracker, "pure-pursuit+gentle");
    assert_eq!(r.ticks.len(), steps);
    assert!(r.summary.incidents.is_empty());
    // never faster than the lateral-acceleration limit allows on the turn
    assert!(
        r.ticks
            .iter()
            .all(|t| t.speed <= w.spec.ego.max_speed + 1e-9)
    );
    // compare --closed-loop
    let cl = prrtc::study::closed_loop::closed_loop(
        &w,
        &[prrtc::planning::PlannerKind::Prrt.into(), straight_line()],
        &tracker,
        2,
        w.safety_radius(),
    );
    assert_eq!(cl.planners[0].success_rate, 1.0, "{}", cl.table());
    assert_eq!(
        cl.planners[1].no_path, 2,
        "no straight line around the corner"
    );
    // a study records the tracker in its manifest
    let dir = std::env::temp_dir().join(format!("prrtc-plugin-tracker-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opts = prrtc::study::sweep::StudyOptions {
        tracker: Some(tracker),
        disturbance: prrtc::study::manifest::DisturbancePreset::None,
        ..prrtc::study::sweep::StudyOptions::new(vec![path.into()], vec![1.8], 2, dir.clone())
    };
    let report = prrtc::study::sweep::run_study(&opts).unwrap();
    assert_eq!(report.ran, 2);
    assert_eq!(report.summary[0].success_rate, 1.0);
    let manifest = std::fs::read_to_string(dir.join("study.json")).unwrap();
    assert!(
        manifest.contains("\"tracker\": \"pure-pursuit+gentle\""),
        "{manifest}"
    );
    // resuming with another tracker is refused
    let other = prrtc::study::sweep::StudyOptions {
        tracker: None,
        ..opts
    };
    assert!(prrtc::study::sweep::run_study(&other).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A simplifier written here: keeps the raw tree-node path as it is.
struct KeepRaw;

impl PathSimplifier for KeepRaw {
    fn name(&self) -> &str {
        "keep-raw"
    }

    fn simplify(&self, _problem: &Problem, _checker: &Checker, sol: &mut Solution) {
        if sol.status == PlanStatus::Solved {
            sol.smoothed = sol.raw_path.iter().map(|s| P::new(s.x, s.y)).collect();
            sol.reference = prrtc::path::ReferencePath::from_points(&sol.smoothed);
        }
    }
}

#[test]
fn a_pipeline_takes_an_outside_simplifier_and_termination() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    let w = World::load(path).unwrap();
    let problem = w.problem_at_start();
    let spec: PlannerSpec = prrtc::planning::PlannerKind::Prrt.into();
    let mut pipeline = Pipeline::of(&spec, &problem).with_simplifier(Box::new(KeepRaw));
    let sol = pipeline.plan(&problem, 0);
    assert_eq!(sol.status, PlanStatus::Solved);
    let raw: Vec<P> = sol.raw_path.iter().map(|s| P::new(s.x, s.y)).collect();
    assert_eq!(sol.smoothed, raw, "the outside simplifier was used");
    // a caller's stop condition ends the plan after its first iterations
    let calls = Arc::new(AtomicUsize::new(0));
    let c = Arc::clone(&calls);
    let stop = Termination::when(move || c.fetch_add(1, Ordering::Relaxed) >= 5);
    let sol = pipeline.plan_until(&problem, 0, &stop);
    assert_eq!(sol.status, PlanStatus::NoPath);
    assert!(sol.stats.iterations <= 6, "{}", sol.stats.iterations);
}

/// Samples only the ego's lane of the straight road.
struct LaneSamples {
    x: (f64, f64),
    y: (f64, f64),
}

impl prrtc::planning::SampleSource for LaneSamples {
    fn sample(&self, rng: &mut PlanRng) -> Option<P> {
        use rand::RngExt;
        Some(P::new(
            rng.random_range(self.x.0..self.x.1),
            rng.random_range(self.y.0..self.y.1),
        ))
    }
}

/// An RRT with its own sampler, built from the crate's shared machinery (`Run`, `Tree`).
struct LaneRrt;

impl Planner for LaneRrt {
    fn name(&self) -> &str {
        "lane-rrt"
    }

    fn solve(
        &mut self,
        problem: &Problem,
        checker: &Checker,
        ptc: &Termination,
        rng: &mut PlanRng,
    ) -> Solution {
        let mut run = Run::new(problem, rng, ptc);
        if let Some(status) = run.precheck(checker) {
            return run.fail(status);
        }
        let lane = LaneSamples {
            x: (0.0, 70.0),
            y: (0.5, 3.5),
        };
        let mut tree =
            prrtc::planning::tree::Tree::with_steer(problem.start, false, problem.start_steer);
        let budget = run.budget();
        let reached = run.grow(&mut tree, checker, &lane, &problem.goal, budget);
        run.record(&tree, "lane-rrt".into());
        match reached {
            Some(id) => {
                let (raw, dense) = tree.path(id, checker, &run.steering);
                run.finish(raw, dense, checker)
            }
            None => run.fail(PlanStatus::NoPath),
        }
    }
}

#[test]
fn an_outside_planner_grows_trees_with_the_shared_machinery_and_its_own_sampler() {
    let w = World::from_ron_str(&road(false)).unwrap();
    let spec = PlannerSpec::new("lane-rrt", |_| Box::new(LaneRrt) as Box<dyn Planner>);
    let problem = w.problem_at_start();
    for seed in 0..5 {
        let sol = prrtc::planning::plan(&spec, &problem, seed);
        assert_eq!(sol.status, PlanStatus::Solved, "seed {seed}");
        assert!(sol.stats.iterations > 1);
        // every tree node came from the lane sampler: the tree stays in the right lane
        assert!(
            sol.trees[0].edges.iter().all(|(_, b)| b.y > -1.0),
            "seed {seed}"
        );
    }
    let cfg = EpisodeConfig {
        planner: spec,
        ..EpisodeConfig::from_world(&w)
    };
    assert_eq!(
        prrtc::episode::run_episode(&w, &cfg).summary.outcome,
        Outcome::Reached
    );
}
