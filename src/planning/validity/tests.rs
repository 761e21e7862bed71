//! Tests of the validity checker that must hold in release builds too.

use rand::{RngExt, SeedableRng};

use super::seq::SeqCheck;
use super::*;

/// Random poses within 4 m of every obstacle outline point, curb midpoint and the goal of
/// every world in `dir`, at three safety radii, asked of a verifying checker (a pre-test
/// verdict that neither parry nor the independent distance gives panics inside the query):
/// (queries, invalid ones).
fn verified_queries_near_everything(dir: &str, seed: u64) -> (usize, usize) {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut queries = 0usize;
    let mut invalid = 0usize;
    for path in crate::world::world_files(dir).unwrap() {
        let world = crate::world::World::load(&path).unwrap();
        for r_s in [0.9, 1.8, 2.7] {
            let mut problem = world.problem_at_start();
            problem.safety_radius = r_s;
            let checker = Checker::all(&problem).verifying();
            let mut anchors: Vec<P> = problem
                .obstacles
                .iter()
                .flat_map(|o| o.outline.iter().copied())
                .collect();
            anchors.extend(problem.curbs.iter().map(|(a, b)| (a + b.coords) / 2.0));
            anchors.push(problem.goal.pos);
            for a in anchors {
                for _ in 0..40 {
                    let s = State {
                        x: a.x + rng.random_range(-4.0..4.0),
                        y: a.y + rng.random_range(-4.0..4.0),
                        heading: rng.random_range(-3.2..3.2),
                        speed: 0.0,
                    };
                    queries += 1;
                    invalid += usize::from(!checker.valid(&s));
                }
            }
        }
    }
    (queries, invalid)
}

/// The f64 pre-test decides most queries without parry; in release builds it is not
/// cross-checked unless asked, so this test asks: over every shipped world, random poses
/// near each obstacle, curb and the bounds, every pre-test verdict must equal parry's or,
/// where parry says otherwise, the independent distance's (`verify.rs`).
#[test]
fn pretest_agrees_with_parry_on_every_shipped_world() {
    let (queries, invalid) =
        verified_queries_near_everything(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds"), 7);
    // both verdicts occur often, so both branches of the pre-test were exercised
    assert!(queries > 10_000, "{queries} queries");
    assert!(
        invalid > queries / 10 && invalid < queries * 9 / 10,
        "{invalid} of {queries} invalid"
    );
}

/// worlds/hard holds a 1500 m × 2 m block (z02_long_block), where parry's f32 GJK reported
/// ≥ 0.05 m for a footprint corner 1.9 cm inside it and the verifying checker used to
/// panic: the independent distance judges such disagreements, and the pre-test's verdict —
/// a collision — stands.
#[test]
fn the_verifying_checker_judges_where_parry_is_wrong_on_a_1500_m_block() {
    let (queries, _) =
        verified_queries_near_everything(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/hard"), 7);
    assert!(queries > 100_000, "{queries} queries");
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/hard/z02_long_block.ron"
    );
    let mut problem = crate::world::World::load(path).unwrap().problem_at_start();
    problem.safety_radius = 0.9;
    let s = State {
        x: 87.93633827320167,
        y: -0.5438946217368432,
        heading: 1.483673261052303,
        speed: 0.0,
    };
    assert_eq!(
        Checker::all(&problem).verifying().hit(&s),
        Some(Hit::Obstacle(0))
    );
}

/// Tree arcs and the vehicle model share one integrator: the checker's dense arc states are
/// bit for bit the chained `bicycle_step` of the simulator's model.
#[test]
fn arc_states_are_chained_bicycle_steps_bit_for_bit() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/open_field.ron");
    let world = crate::world::World::load(path).unwrap();
    let problem = world.problem_at_start();
    let checker = Checker::all(&problem);
    let l = problem.vehicle.wheelbase;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
    for _ in 0..200 {
        let from = State {
            x: rng.random_range(-20.0..20.0),
            y: rng.random_range(-20.0..20.0),
            heading: rng.random_range(-3.2..3.2),
            speed: 0.0,
        };
        let (v, dt) = (rng.random_range(-4.0..4.0), 0.4);
        let steer = [0.0, 1e-12, 0.3, -0.6][rng.random_range(0..4)];
        let arc = checker.arc_states(&from, v, steer, dt);
        let n = arc.len();
        let mut s = from;
        for a in &arc {
            s = crate::vehicle::bicycle_step(&s, v, steer, l, dt / n as f64);
            assert_eq!(
                (s.x.to_bits(), s.y.to_bits(), s.heading.to_bits()),
                (a.x.to_bits(), a.y.to_bits(), a.heading.to_bits())
            );
        }
    }
}

/// A view over a subset of the obstacles says valid exactly where a checker built for that
/// subset does.
#[test]
fn a_considering_view_agrees_with_a_checker_built_for_the_subset() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(11);
    let mut differ_from_all = 0usize;
    for path in crate::world::world_files(dir).unwrap() {
        let world = crate::world::World::load(&path).unwrap();
        let problem = world.problem_at_start();
        let n = problem.obstacles.len();
        let all = Checker::all(&problem);
        for _ in 0..6 {
            let mut subset: Vec<usize> = (0..n).filter(|_| rng.random_bool(0.5)).collect();
            if subset.len() > 1 {
                subset.reverse(); // order must not matter
            }
            let view = all.considering(&subset);
            let built = Checker::new(&problem, &subset);
            for o in &problem.obstacles {
                for p in o.outline.iter().step_by(2) {
                    let s = State {
                        x: p.x + rng.random_range(-3.0..3.0),
                        y: p.y + rng.random_range(-3.0..3.0),
                        heading: rng.random_range(-3.2..3.2),
                        speed: 0.0,
                    };
                    assert_eq!(view.valid(&s), built.valid(&s), "{}", world.name);
                    differ_from_all += usize::from(view.valid(&s) != all.valid(&s));
                    let (a, b) = (view.clearance(&s), built.clearance(&s));
                    assert!(a == b || (a.is_infinite() && b.is_infinite()));
                }
            }
        }
    }
    // the subsets mattered: some states are valid only because an obstacle was left out
    assert!(differ_from_all > 50, "{differ_from_all}");
}

/// parry's distance from the footprint at `s` to the nearest considered obstacle, over
/// every entry: the reference of the clearance tests.
pub(super) fn plain_clearance(checker: &Checker, s: &State) -> f64 {
    let (cx, cy) = checker.vehicle.footprint_centre(s.x, s.y, s.heading);
    let pose = Pose::new(
        Vector::new(
            (cx - checker.origin.x) as f32,
            (cy - checker.origin.y) as f32,
        ),
        s.heading as f32,
    );
    checker
        .entries
        .iter()
        .enumerate()
        .filter(|(k, e)| {
            matches!(e.hit, Hit::Obstacle(_)) && checker.mask.as_ref().is_none_or(|m| m[*k])
        })
        .map(|(_, e)| {
            query::distance(&pose, checker.footprint.as_ref(), &e.pose, e.shape.as_ref())
                .map(|d| d.distance as f64)
                .unwrap_or(0.0)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The clearance asks parry only for the entries whose boxes could hold the minimum (by a
/// linear scan of the boxes, or by rings of grid cells on maps with many entries); it
/// must be bit for bit the minimum of parry's distance over every considered obstacle,
/// over every shipped world (worlds/, worlds/roads/, worlds/hard/) near every obstacle.
#[test]
fn pruned_clearance_is_the_minimum_over_every_obstacle_bit_for_bit() {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(23);
    let mut compared = 0usize;
    for dir in ["/worlds", "/worlds/roads", "/worlds/hard"] {
        let dir = format!("{}{dir}", env!("CARGO_MANIFEST_DIR"));
        for path in crate::world::world_files(&dir).unwrap() {
            let world = crate::world::World::load(&path).unwrap();
            let problem = world.problem_at_start();
            let checker = Checker::all(&problem);
            let pts: Vec<P> = problem
                .obstacles
                .iter()
                .flat_map(|o| o.outline.iter().copied())
                .collect();
            for p in pts.iter().flat_map(|p| [p, p, p]) {
                let s = State {
                    x: p.x + rng.random_range(-6.0..6.0),
                    y: p.y + rng.random_range(-6.0..6.0),
                    heading: rng.random_range(-3.2..3.2),
                    speed: 0.0,
                };
                let plain = plain_clearance(&checker, &s);
                // both searches: the linear scan and the grid rings (used past 256 entries)
                for rings in [false, true] {
                    let c = checker.clearance_by(&s, rings);
                    assert_eq!(c.to_bits(), plain.to_bits(), "{} rings {rings}", world.name);
                }
                compared += 1;
            }
        }
    }
    assert!(compared > 500, "{compared}");
}

/// The sequence check decides many states of a motion by a certificate; every verdict
/// (and the violation it reports) must still be `Checker::hit`'s. Over every shipped world
/// (worlds/, worlds/roads/, worlds/hard/), three safety radii, the full and a 4× finer
/// checker and a considering view: random bicycle arcs, forward and backward, from near
/// each obstacle, curb and the destination, every state asked of both.
#[test]
fn sequence_check_agrees_with_the_plain_check_on_every_shipped_world() {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(29);
    let (mut states, mut certified, mut invalid) = (0usize, 0usize, 0usize);
    for dir in ["/worlds", "/worlds/roads", "/worlds/hard"] {
        let dir = format!("{}{dir}", env!("CARGO_MANIFEST_DIR"));
        for path in crate::world::world_files(&dir).unwrap() {
            let world = crate::world::World::load(&path).unwrap();
            for r_s in [0.9, 1.8, 2.7] {
                let mut problem = world.problem_at_start();
                problem.safety_radius = r_s;
                let all: Vec<usize> = (0..problem.obstacles.len()).collect();
                let half: Vec<usize> = all.iter().copied().step_by(2).collect();
                let full = Checker::all(&problem);
                let fine = Checker::with_resolution(&problem, &all, full.resolution() / 4.0);
                let view = full.considering(&half);
                let mut anchors: Vec<P> = problem
                    .obstacles
                    .iter()
                    .flat_map(|o| o.outline.iter().copied())
                    .collect();
                anchors.extend(
                    problem
                        .curbs
                        .iter()
                        .step_by(4)
                        .map(|(a, b)| (a + b.coords) / 2.0),
                );
                anchors.push(problem.goal.pos);
                for a in anchors {
                    let from = State {
                        x: a.x + rng.random_range(-5.0..5.0),
                        y: a.y + rng.random_range(-5.0..5.0),
                        heading: rng.random_range(-3.2..3.2),
                        speed: 0.0,
                    };
                    let steer = rng.random_range(-0.6..0.6);
                    let v = rng.random_range(-4.0..4.0);
                    for checker in [&full, &fine, &view] {
                        let mut seq = SeqCheck::new(checker);
                        for (s, sc) in checker.arc_iter(&from, v, steer, 1.5) {
                            let plain = checker.hit(&s);
                            assert_eq!(seq.hit_sc(&s, sc), plain, "{} {s:?}", world.name);
                            states += 1;
                            invalid += usize::from(plain.is_some());
                        }
                        certified += seq.certified();
                    }
                }
            }
        }
    }
    // both verdicts are common, and many states were decided by a certificate
    assert!(states > 50_000, "{states}");
    assert!(invalid > states / 20, "{invalid} of {states} invalid");
    assert!(certified > 10_000, "{certified} of {states} certified");
}
