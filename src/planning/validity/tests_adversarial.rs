//! Adversarial tests of the exact shortcuts (`SeqCheck`, the clearance's pruning), from a
//! hostile review (2026-12-16): random maps near and far from the origin, random walks,
//! huge headings, and the counterexamples it found (now fixed).
#![cfg(test)]

use rand::{RngExt, SeedableRng};

use super::seq::SeqCheck;
use super::tests::plain_clearance;
use super::*;

/// A random problem for the adversarial tests (a hostile review, 2026-12-16): `n_obs`
/// obstacles (circles, polygons of more than 32 vertices, small polygons, slivers) and curbs
/// (some of zero length) in bounds of half-width `half` around (`off`, `off`), sometimes a
/// constraint.
fn adversarial_problem(
    rng: &mut rand::rngs::Xoshiro256PlusPlus,
    off: f64,
    n_obs: usize,
    half: f64,
) -> crate::planning::problem::Problem {
    use crate::geometry::Shape;
    use crate::planning::problem::Obstacle;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/open_field.ron");
    let world = crate::world::World::load(path).unwrap();
    let mut p = world.problem_at_start();
    p.bounds = (
        P::new(off - half, off - half * 0.7),
        P::new(off + half, off + half * 0.7),
    );
    p.start.x = off + rng.random_range(-half..half) * 0.2;
    p.start.y = off;
    p.goal.pos = P::new(off + rng.random_range(-half..half) * 0.2, off + 1.0);
    p.safety_radius = [0.9, 1.8, 2.7][rng.random_range(0..3)];
    p.obstacles.clear();
    p.curbs.clear();
    for k in 0..n_obs {
        let c = P::new(
            off + rng.random_range(-half..half) * 1.2,
            off + rng.random_range(-half..half) * 0.9,
        );
        let shape = match k % 4 {
            0 => Shape::Circle {
                center: c,
                radius: rng.random_range(0.0..3.0),
            },
            1 => {
                // > 32 vertices
                let n = rng.random_range(33..80);
                let (a, b) = (rng.random_range(0.2..4.0), rng.random_range(0.2..4.0));
                Shape::Polygon(
                    (0..n)
                        .map(|i| {
                            let t = std::f64::consts::TAU * i as f64 / n as f64;
                            P::new(c.x + a * t.cos(), c.y + b * t.sin())
                        })
                        .collect(),
                )
            }
            2 => {
                let n = rng.random_range(3..12);
                let r = rng.random_range(0.01..3.0);
                Shape::Polygon(
                    (0..n)
                        .map(|i| {
                            let t = std::f64::consts::TAU * i as f64 / n as f64 + 0.3;
                            P::new(c.x + r * t.cos(), c.y + r * t.sin())
                        })
                        .collect(),
                )
            }
            _ => {
                // sliver / degenerate
                let d = P::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
                Shape::Polygon(vec![c, c + d.coords, c + d.coords * 0.5 + sliver_offset()])
            }
        };
        let outline = match &shape {
            Shape::Circle { center, .. } => vec![*center],
            Shape::Polygon(v) => v.clone(),
        };
        p.obstacles.push(Obstacle {
            name: format!("o{k}"),
            shape,
            outline,
        });
    }
    for _ in 0..(n_obs / 3) {
        let a = P::new(
            off + rng.random_range(-half..half),
            off + rng.random_range(-half..half) * 0.7,
        );
        let d = P::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0));
        let b = if rng.random_bool(0.2) {
            a
        } else {
            a + d.coords
        };
        p.curbs.push((a, b));
    }
    if rng.random_bool(0.3) {
        let cx = off;
        p.constraint = Some(Constraint::new(move |s: &State| (s.x - cx).sin() > -0.9));
    }
    p
}

fn sliver_offset() -> crate::geometry::V {
    crate::geometry::V::new(1e-7, -1e-7)
}

/// A random walk of `len` states (tiny and large steps, turns by multiples of 2π, huge
/// headings, jumps, non-finite and bounds-edge states) through one `SeqCheck`, every `Hit`
/// compared with `Checker::hit`: (states, invalid, certified).
fn adversarial_walk(
    rng: &mut rand::rngs::Xoshiro256PlusPlus,
    checker: &Checker,
    p: &crate::planning::problem::Problem,
    anchors: &[P],
    len: usize,
) -> (usize, usize, usize) {
    let mut seq = SeqCheck::new(checker);
    let a = anchors[rng.random_range(0..anchors.len())];
    let mut s = State {
        x: a.x + rng.random_range(-5.0..5.0),
        y: a.y + rng.random_range(-5.0..5.0),
        heading: rng.random_range(-3.2..3.2),
        speed: 0.0,
    };
    let (mut n, mut inv) = (0, 0);
    let scale = [1e-9, 1e-6, 1e-3, 1e-2, 0.05, 0.2, 0.5][rng.random_range(0..7)];
    for _ in 0..len {
        match rng.random_range(0..20) {
            0 => {
                let a = anchors[rng.random_range(0..anchors.len())];
                s.x = a.x + rng.random_range(-4.0..4.0);
                s.y = a.y + rng.random_range(-4.0..4.0);
            }
            1 => s.heading += std::f64::consts::TAU * rng.random_range(-3..4) as f64,
            2 => s.heading = rng.random_range(-1e6..1e6),
            3 => s.heading = crate::vehicle::wrap_angle(s.heading),
            4 => {
                s.x = [f64::NAN, f64::INFINITY, p.bounds.0.x, p.bounds.1.x, 1e300]
                    [rng.random_range(0..5)];
            }
            5 => {
                s.x = p.bounds.0.x + rng.random_range(0.0..4.0);
            }
            6 => {
                s.y = p.bounds.1.y - rng.random_range(0.0..4.0);
            }
            7..=10 => s.heading += rng.random_range(-1.0..1.0) * scale,
            _ => {
                s.x += rng.random_range(-1.0..1.0) * scale;
                s.y += rng.random_range(-1.0..1.0) * scale;
                s.heading += rng.random_range(-1.0..1.0) * scale * 0.3;
            }
        }
        let plain = checker.hit(&s);
        let got = seq.hit(&s);
        assert_eq!(got, plain, "{s:?}");
        n += 1;
        inv += usize::from(plain.is_some());
        if !s.x.is_finite() || s.x.abs() > 1e200 {
            let a = anchors[0];
            s.x = a.x;
            s.y = a.y;
        }
    }
    (n, inv, seq.certified())
}

/// SeqCheck and both clearance searches exact on adversarial maps from the origin to 10⁸ m
/// away, for the full, the 4× finer checker and a considering view.
#[test]
fn sequence_check_and_clearance_hold_on_adversarial_maps() {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(4242);
    let (mut n, mut inv, mut cert) = (0, 0, 0);
    for off in [0.0, 37.3, 1e4, 3.3e5, 1e6, 7e6, 1e8] {
        for (n_obs, half) in [(12usize, 20.0), (60, 60.0), (300, 150.0), (20, 3000.0)] {
            for _ in 0..3 {
                let p = adversarial_problem(&mut rng, off, n_obs, half);
                let all: Vec<usize> = (0..p.obstacles.len()).collect();
                let half_ix: Vec<usize> = all.iter().copied().step_by(2).collect();
                let full = Checker::all(&p);
                let fine = Checker::with_resolution(&p, &all, full.resolution() / 4.0);
                let view = full.considering(&half_ix);
                let mut anchors: Vec<P> = p
                    .obstacles
                    .iter()
                    .flat_map(|o| o.outline.iter().copied())
                    .collect();
                anchors.extend(p.curbs.iter().map(|(a, _)| *a));
                anchors.push(p.bounds.0 + crate::geometry::V::new(1.0, 1.0));
                anchors.push(p.region().1);
                for checker in [&full, &fine, &view] {
                    for _ in 0..40 {
                        let (a, b, c) = adversarial_walk(&mut rng, checker, &p, &anchors, 200);
                        n += a;
                        inv += b;
                        cert += c;
                    }
                }
                // clearance: both paths vs plain min over considered obstacles
                for checker in [&full, &view] {
                    for _ in 0..200 {
                        let a = anchors[rng.random_range(0..anchors.len())];
                        let far = [1.0, 1.0, 10.0, 500.0][rng.random_range(0..4)];
                        let s = State {
                            x: a.x + rng.random_range(-6.0..6.0) * far,
                            y: a.y + rng.random_range(-6.0..6.0) * far,
                            heading: rng.random_range(-3.2..3.2),
                            speed: 0.0,
                        };
                        let plain = plain_clearance(checker, &s);
                        for rings in [false, true] {
                            let c = checker.clearance_by(&s, rings);
                            assert_eq!(
                                c.to_bits(),
                                plain.to_bits(),
                                "off {off} n {n_obs} rings {rings} {s:?} {c} {plain}"
                            );
                        }
                    }
                }
            }
        }
    }
    // many states, both verdicts, and certificates in use
    assert!(
        n > 100_000 && inv > n / 50 && cert > n / 10,
        "{n} {inv} {cert}"
    );
}

/// The clearance at headings near 10⁶ rad (parry turns the footprint by the f32 heading).
#[test]
fn clearance_holds_for_huge_headings() {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(99);
    let mut fails = 0usize;
    let mut total = 0usize;
    let mut first: Option<String> = None;
    for n_obs in [40usize, 400] {
        let mut p = adversarial_problem(&mut rng, 0.0, 0, 30.0);
        p.obstacles.clear();
        for k in 0..n_obs {
            let c = P::new(rng.random_range(-30.0..30.0), rng.random_range(-20.0..20.0));
            p.obstacles.push(crate::planning::problem::Obstacle {
                name: format!("c{k}"),
                shape: crate::geometry::Shape::Circle {
                    center: c,
                    radius: 0.2,
                },
                outline: vec![c],
            });
        }
        let checker = Checker::all(&p);
        for _ in 0..20000 {
            let s = State {
                x: rng.random_range(-25.0..25.0),
                y: rng.random_range(-15.0..15.0),
                heading: 1e6 + rng.random_range(-3.2..3.2),
                speed: 0.0,
            };
            let plain = plain_clearance(&checker, &s);
            for rings in [false, true] {
                total += 1;
                let c = checker.clearance_by(&s, rings);
                if c.to_bits() != plain.to_bits() {
                    fails += 1;
                    if first.is_none() {
                        first = Some(format!(
                            "n {n_obs} rings {rings} s {:?} heading_bits {:#x} got {c} plain {plain}",
                            s,
                            s.heading.to_bits()
                        ));
                    }
                }
            }
        }
    }
    assert_eq!(fails, 0, "{fails} of {total}; first: {first:?}");
}

/// Found by the hostile review: the pruning box used the f64 heading, parry the f32 one.
#[test]
fn clearance_regression_huge_heading_three_circles() {
    use crate::geometry::Shape;
    let world = crate::world::World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/open_field.ron"
    ))
    .unwrap();
    let mut p = world.problem_at_start();
    p.bounds = (P::new(-30.0, -21.0), P::new(30.0, 21.0));
    p.curbs.clear();
    p.obstacles = [
        (-6.862891653211456, -0.8900365710928853),
        (-4.855132908027709, -2.328126977493106),
        (-6.100951027293206, -1.646594041419771),
    ]
    .iter()
    .enumerate()
    .map(|(k, &(x, y))| crate::planning::problem::Obstacle {
        name: format!("c{k}"),
        shape: Shape::Circle {
            center: P::new(x, y),
            radius: 0.2,
        },
        outline: vec![P::new(x, y)],
    })
    .collect();
    let checker = Checker::all(&p);
    let s = State {
        x: -6.479865540864928,
        y: -2.98521269154506,
        heading: 999998.516663956,
        speed: 0.0,
    };
    let plain = plain_clearance(&checker, &s);
    for rings in [false, true] {
        assert_eq!(checker.clearance_by(&s, rings), plain, "rings {rings}");
    }
}

/// States on the bounds edge of maps 10⁷–10¹⁵ m from the origin, turned by amounts at the
/// rounding of their coordinates: the certificate must cover the corners' rounding.
#[test]
fn sequence_check_holds_on_maps_far_from_the_origin() {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
    let mut fails = 0usize;
    let mut total = 0usize;
    let mut cert = 0usize;
    let mut first: Option<String> = None;
    for off in [1e7, 1e8, 1e9, 3e9, 1e10, 1e11, 1e12, 3e13, 1e15] {
        let mut p = adversarial_problem(&mut rng, off, 0, 50.0);
        p.constraint = None;
        let checker = Checker::all(&p);
        let lox = p.bounds.0.x;
        for _ in 0..3000 {
            let h0: f64 = rng.random_range(-3.2..3.2);
            let y = off + rng.random_range(-5.0..5.0);
            let (mut a, mut b) = (lox - 10.0, lox + 10.0);
            let valid = |x: f64, h: f64| {
                checker.valid(&State {
                    x,
                    y,
                    heading: h,
                    speed: 0.0,
                })
            };
            if !valid(b, h0) {
                continue;
            }
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                if valid(m, h0) { b = m } else { a = m }
            }
            for k in 0..4 {
                let x = f64::from_bits(b.to_bits() + k);
                let mut seq = SeqCheck::new(&checker);
                let s0 = State {
                    x,
                    y,
                    heading: h0,
                    speed: 0.0,
                };
                assert_eq!(seq.hit(&s0), checker.hit(&s0));
                let mut hist = vec![s0];
                for _ in 0..50 {
                    let s = State {
                        x,
                        y,
                        heading: h0
                            + rng.random_range(-1.0..1.0)
                                * [1e-9, 1e-6, (k as f64 + 1.0) * (off * 2.3e-16) / 3.0]
                                    [rng.random_range(0..3)],
                        speed: 0.0,
                    };
                    let (g, pl) = (seq.hit(&s), checker.hit(&s));
                    total += 1;
                    if g != pl {
                        fails += 1;
                        if first.is_none() {
                            for q in hist.iter().rev() {
                                let mut sq = SeqCheck::new(&checker);
                                let _ = sq.hit(q);
                                if sq.hit(&s) != pl {
                                    first = Some(format!(
                                        "off {off} PAIR {q:?} then {s:?} seq {g:?} plain {pl:?}"
                                    ));
                                    break;
                                }
                            }
                        }
                    }
                    hist.push(s);
                }
                cert += seq.certified();
            }
        }
    }
    assert_eq!(fails, 0, "{fails} of {total}: {first:?}");
    // (states at the bounds edge: certificates there are rightly rare)
    assert!(total > 100_000, "{total} {cert}");
}

/// Found by the hostile review: a bounds certificate at 10¹² m missed the corners' rounding.
#[test]
fn sequence_check_regression_bounds_at_1e12() {
    let world = crate::world::World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/open_field.ron"
    ))
    .unwrap();
    let mut p = world.problem_at_start();
    let off = 1e12;
    p.bounds = (
        P::new(off - 50.0, off - 35.0),
        P::new(off + 50.0, off + 35.0),
    );
    p.obstacles.clear();
    p.curbs.clear();
    p.constraint = None;
    let checker = Checker::all(&p);
    let (x, y) = (999999999953.2506, 999999999999.3826);
    let a = State {
        x,
        y,
        heading: -2.3932660868909905,
        speed: 0.0,
    };
    let b = State {
        x,
        y,
        heading: -2.393271295485754,
        speed: 0.0,
    };
    let mut seq = SeqCheck::new(&checker);
    assert_eq!(seq.hit(&a), checker.hit(&a));
    assert_eq!(seq.hit(&b), checker.hit(&b));
}
