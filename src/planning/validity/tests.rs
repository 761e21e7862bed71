//! Tests of the validity checker that must hold in release builds too.

use rand::{RngExt, SeedableRng};

use super::*;

/// The f64 pre-test decides most queries without parry; in release builds it is not
/// cross-checked unless asked, so this test asks: over every shipped world, random poses
/// near each obstacle, curb and the bounds, every pre-test verdict must equal parry's (a
/// disagreement panics inside the query).
#[test]
fn pretest_agrees_with_parry_on_every_shipped_world() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds");
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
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
    // both verdicts occur often, so both branches of the pre-test were exercised
    assert!(queries > 10_000, "{queries} queries");
    assert!(
        invalid > queries / 10 && invalid < queries * 9 / 10,
        "{invalid} of {queries} invalid"
    );
}
