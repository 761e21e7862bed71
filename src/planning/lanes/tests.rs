//! Tests of the route guide: projections, the prior, the pruned searches.
use super::*;

fn straight() -> LaneGuide {
    let lane = GuideLane {
        centre: vec![P::new(0.0, 0.0), P::new(100.0, 0.0)],
        width: 4.0,
    };
    let oncoming = GuideLane {
        centre: vec![P::new(100.0, 4.0), P::new(0.0, 4.0)],
        width: 4.0,
    };
    LaneGuide::new(lane.centre.clone(), 4.0, vec![lane, oncoming]).unwrap()
}

/// `route` as a 3.5 m lane, and the oncoming lane 3.5 m beside it (+y), driven backwards.
fn with_oncoming_lane(route: &[P]) -> Vec<GuideLane> {
    let back: Vec<P> = route.iter().rev().map(|p| P::new(p.x, p.y + 3.5)).collect();
    vec![
        GuideLane {
            centre: route.to_vec(),
            width: 3.5,
        },
        GuideLane {
            centre: back,
            width: 3.5,
        },
    ]
}

#[test]
fn projection_point_and_direction_of_travel() {
    let g = straight();
    assert_eq!(g.length(), 100.0);
    let pr = g.project(P::new(30.0, 1.0), 0.0);
    assert!((pr.s - 30.0).abs() < 1e-12 && (pr.offset - 1.0).abs() < 1e-12);
    assert!((g.point_at(42.0) - P::new(42.0, 0.0)).norm() < 1e-12);
    assert!((g.point_at(1e9) - P::new(100.0, 0.0)).norm() < 1e-12);
    // in the oncoming lane heading east: wrong way; heading west there: right way
    assert!(g.wrong_way(P::new(50.0, 4.5), 0.0));
    assert!(!g.wrong_way(P::new(50.0, 4.5), std::f64::consts::PI));
    assert!(!g.wrong_way(P::new(50.0, 0.5), 0.0));
    assert!(on_route(&g, P::new(50.0, 0.9), 0.1).is_some());
    assert!(on_route(&g, P::new(50.0, 1.1), 0.0).is_none());
    assert!(on_route(&g, P::new(50.0, 0.0), 0.5).is_none());
    // the grid-limited projection agrees with the full one near the route
    for (x, y) in [(3.0, 0.4), (57.5, -0.9), (99.0, 0.2)] {
        let q = P::new(x, y);
        assert_eq!(g.project_near(q, 0.0, 1.0), Some(g.project(q, 0.0)));
    }
    assert_eq!(g.project_near(P::new(50.0, 3.0), 0.0, 1.0), None);
}

#[test]
fn prior_ridge_has_the_goal_terms_mass() {
    let g = straight();
    assert!((g.prior(P::new(10.0, 0.0)) - 1.0).abs() < 1e-12);
    let s = g.sigma();
    assert!((g.prior(P::new(10.0, s)) - (-0.5f64).exp()).abs() < 1e-12);
    // ridge mass λ_r·L·√(2π)·σ_r equals the goal term's λ·2πσ²
    let (bias, sg) = (1000.0, 5.0);
    let w = g.prior_weight(bias, sg);
    let ridge = w * g.length() * std::f64::consts::TAU.sqrt() * s;
    let goal = bias * std::f64::consts::TAU * sg * sg;
    assert!((ridge / goal - 1.0).abs() < 1e-12);
    assert!(LaneGuide::new(vec![P::new(0.0, 0.0)], 4.0, vec![]).is_none());
    // the grid form agrees with the pointwise one
    let (min, cw, ch, nx, ny) = (P::new(-10.0, -8.0), 0.7, 0.9, 180, 20);
    let grid = g.prior_grid(min, cw, ch, nx, ny);
    for (ix, iy) in [(0, 0), (20, 8), (100, 9), (179, 19), (50, 12)] {
        let c = P::new(
            min.x + (ix as f64 + 0.5) * cw,
            min.y + (iy as f64 + 0.5) * ch,
        );
        assert!((grid[iy * nx + ix] - g.prior(c)).abs() < 1e-12, "{ix} {iy}");
    }
}

/// The projection and the wrong-way test as first written (every segment, its heading
/// from atan2 per query): the pruned and precomputed versions must give the same bits.
fn project_reference(g: &LaneGuide, q: P, heading: f64) -> Projection {
    let mut best: Option<(f64, Projection)> = None;
    for k in 0..g.route.len() - 1 {
        let (a, b) = (g.route[k], g.route[k + 1]);
        let ab = b - a;
        let l2 = ab.norm_squared();
        let t = if l2 > 0.0 {
            ((q - a).dot(&ab) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (s, offset) = (g.cum[k] + t * l2.sqrt(), (q - (a + ab * t)).norm());
        let h = ab.y.atan2(ab.x);
        let against = wrap_angle(heading - h).abs() > std::f64::consts::FRAC_PI_2;
        let key = offset + if against { 1e6 } else { 0.0 };
        if best.is_none_or(|(b, _)| key < b) {
            best = Some((
                key,
                Projection {
                    s,
                    offset,
                    heading: h,
                },
            ));
        }
    }
    best.map(|(_, p)| p).expect("a segment")
}

#[test]
fn pruned_projection_and_wrong_way_match_the_plain_scan_bit_for_bit() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(17);
    for case in 0..40 {
        // a wandering route of short segments (some repeated directions, some zero
        // turns), with an oncoming lane beside it
        let n = 2 + case * 7;
        let mut route = vec![P::new(rng.random_range(-50.0..50.0), 0.0)];
        let mut h: f64 = rng.random_range(-3.0..3.0);
        for _ in 1..n {
            h += rng.random_range(-0.6..0.6);
            let l = rng.random_range(0.2..6.0);
            let p = *route.last().unwrap();
            route.push(P::new(p.x + l * h.cos(), p.y + l * h.sin()));
        }
        let lanes = with_oncoming_lane(&route);
        let g = LaneGuide::new(route.clone(), 3.5, lanes.clone()).unwrap();
        for _ in 0..300 {
            let p = route[rng.random_range(0..route.len())];
            let q = P::new(
                p.x + rng.random_range(-12.0..12.0),
                p.y + rng.random_range(-12.0..12.0),
            );
            let hq = rng.random_range(-7.0..7.0);
            let (a, b) = (g.project(q, hq), project_reference(&g, q, hq));
            assert_eq!(
                (a.s.to_bits(), a.offset.to_bits(), a.heading.to_bits()),
                (b.s.to_bits(), b.offset.to_bits(), b.heading.to_bits()),
                "case {case} q {q:?} heading {hq}"
            );
            let plain = lanes.iter().any(|l| {
                l.centre
                    .windows(2)
                    .any(|w| against_segment(w[0], w[1], l.width, q, hq))
            });
            assert_eq!(g.wrong_way(q, hq), plain, "case {case} q {q:?}");
        }
    }
}

/// Found by a hostile review (2026-12-16) and kept: routes with zero-length and repeated
/// segments, U-turns, coordinates to 10¹⁴ m, points far from the route, huge headings.
#[test]
fn projection_and_wrong_way_hold_on_adversarial_routes() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(77);
    let (mut total, mut fails, mut wfails) = (0usize, 0usize, 0usize);
    let mut first: Option<String> = None;
    for case in 0..400 {
        let big = [0.0, 1e3, 1e6, 1e9, 1e10, 1e12, 1e14][case % 7];
        let n = 2 + rng.random_range(0..120);
        let mut route = vec![P::new(big + rng.random_range(-50.0..50.0), big)];
        let mut h: f64 = rng.random_range(-3.0..3.0);
        for _ in 1..n {
            match rng.random_range(0..6) {
                0 => {
                    let p = *route.last().unwrap();
                    route.push(p);
                }
                1 => {
                    h += std::f64::consts::PI;
                }
                2 => {
                    let k = rng.random_range(0..route.len());
                    let p = route[k];
                    route.push(p);
                    continue;
                }
                _ => {}
            }
            h += rng.random_range(-0.6..0.6);
            let l = [1e-10, 1e-6, 0.2, 3.0, 40.0][rng.random_range(0..5)];
            let p = *route.last().unwrap();
            route.push(P::new(p.x + l * h.cos(), p.y + l * h.sin()));
        }
        let lanes = with_oncoming_lane(&route);
        let Some(g) = LaneGuide::new(route.clone(), 3.5, lanes.clone()) else {
            continue;
        };
        for _ in 0..400 {
            let p = route[rng.random_range(0..route.len())];
            let sc = [1e-3, 1.0, 12.0, 1e3, 1e6][rng.random_range(0..5)];
            let q = match rng.random_range(0..4) {
                0 => P::new(rng.random_range(-sc..sc), rng.random_range(-sc..sc)),
                _ => P::new(
                    p.x + rng.random_range(-sc..sc),
                    p.y + rng.random_range(-sc..sc),
                ),
            };
            let hq = if rng.random_bool(0.1) {
                rng.random_range(-1e6..1e6)
            } else {
                rng.random_range(-7.0..7.0)
            };
            let (a, b) = (g.project(q, hq), project_reference(&g, q, hq));
            total += 1;
            if (a.s.to_bits(), a.offset.to_bits(), a.heading.to_bits())
                != (b.s.to_bits(), b.offset.to_bits(), b.heading.to_bits())
            {
                fails += 1;
                if first.is_none() {
                    first = Some(format!(
                        "case {case} big {big} q {q:?} h {hq} got {a:?} ref {b:?}"
                    ));
                }
            }
            let plain = lanes.iter().any(|l| {
                l.centre
                    .windows(2)
                    .any(|w| against_segment(w[0], w[1], l.width, q, hq))
            });
            if g.wrong_way(q, hq) != plain {
                wfails += 1;
                if first.is_none() {
                    first = Some(format!("WW case {case} q {q:?} h {hq}"));
                }
            }
        }
    }
    assert!(total > 50_000, "{total}");
    assert_eq!(fails + wfails, 0, "{first:?}");
}

/// A point at the origin, its route 10¹² m away: the pruning's slack must grow with the
/// distance, not only with the point's coordinates.
#[test]
fn projection_holds_from_the_origin_to_far_routes() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let mut found = 0;
    for _ in 0..2000 {
        let (x, y) = (
            rng.random_range(0.5e12..2e12),
            rng.random_range(0.5e12..2e12),
        );
        let route = vec![
            P::new(x, y),
            P::new(x + 10.0, y + 10.0),
            P::new(x - 2.0, y - 2.0),
        ];
        let g = LaneGuide::new(route.clone(), 3.5, vec![]).unwrap();
        let q = P::new(0.0, 0.0);
        let h = y.atan2(x);
        let (a, b) = (g.project(q, h), project_reference(&g, q, h));
        if a != b {
            found += 1;
        }
    }
    assert_eq!(found, 0, "{found} of 2000 projections differ");
}

/// The hostile review's counterexample (the bound's own segment was skipped).
#[test]
fn projection_regression_far_from_the_route() {
    let (x, y) = (1961367105887.604, 1536853416053.4895);
    let route = vec![
        P::new(x, y),
        P::new(x + 10.0, y + 10.0),
        P::new(x - 2.0, y - 2.0),
    ];
    let g = LaneGuide::new(route, 3.5, vec![]).unwrap();
    let (q, h) = (P::new(0.0, 0.0), 0.6646373105224678);
    assert_eq!(g.project(q, h), project_reference(&g, q, h));
}

/// Routes from 10⁶ to 10¹¹ m away from points near the origin.
#[test]
fn projection_holds_at_every_scale() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(2);
    for m in [1e6, 1e8, 1e9, 3e9, 1e10, 1e11] {
        let mut found = 0;
        for _ in 0..3000 {
            let (x, y) = (
                rng.random_range(0.5..2.0) * m,
                rng.random_range(0.5..2.0) * m,
            );
            let d = rng.random_range(1e-3..3.0);
            let route = vec![
                P::new(x, y),
                P::new(x + 10.0, y + 10.0),
                P::new(x - d, y - d),
            ];
            let g = LaneGuide::new(route.clone(), 3.5, vec![]).unwrap();
            let q = P::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let h = (y - q.y).atan2(x - q.x);
            if g.project(q, h) != project_reference(&g, q, h) {
                found += 1;
            }
        }
        assert_eq!(found, 0, "scale {m}: {found} of 3000 projections differ");
    }
}
