use super::*;
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

fn params(min: P, max: P, cell: f64, goal: P, bias: f64, sigma_m: f64) -> PpmParams {
    PpmParams {
        min,
        max,
        cell,
        goal,
        bias,
        sigma_m,
        band: 0.0,
        factor: 1.0,
    }
}

fn free(_: &P) -> f64 {
    f64::INFINITY
}

/// χ² critical value at upper-tail probability 0.001 by Wilson–Hilferty
/// (z₀.₉₉₉ = 3.0902); for df = 99 this gives 148.29 (table: 148.23).
fn chi2_crit_0001(df: f64) -> f64 {
    let z = 3.090_232;
    let a = 2.0 / (9.0 * df);
    df * (1.0 - a + z * a.sqrt()).powi(3)
}

#[test]
fn uniform_when_bias_zero_chi_squared() {
    let p = params(
        P::new(0.0, 0.0),
        P::new(10.0, 10.0),
        1.0,
        P::new(5.0, 5.0),
        0.0,
        1.0,
    );
    let ppm = Ppm::build(p, &|_| true, &free);
    assert_eq!(ppm.dims(), (10, 10));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    let n = 200_000;
    let mut counts = [0usize; 100];
    for _ in 0..n {
        let (ix, iy) = ppm.sample_cell(&mut rng).unwrap();
        counts[iy * 10 + ix] += 1;
    }
    let e = n as f64 / 100.0;
    let chi2: f64 = counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum();
    let crit = chi2_crit_0001(99.0);
    assert!((crit - 148.23).abs() < 0.2, "crit {crit}");
    assert!(chi2 < crit, "chi2 {chi2} >= {crit}");
    for ix in 0..10 {
        for iy in 0..10 {
            assert!((ppm.cell_probability(ix, iy) - 0.01).abs() < 1e-12);
        }
    }
}

#[test]
fn uniform_over_drivable_only() {
    // Left half off-road: uniform over the 50 drivable cells.
    let p = params(
        P::new(0.0, 0.0),
        P::new(10.0, 10.0),
        1.0,
        P::new(5.0, 5.0),
        0.0,
        1.0,
    );
    let ppm = Ppm::build(p, &|c| c.x > 5.0, &free);
    assert_eq!(ppm.positive_cells(), 50);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let n = 100_000;
    let mut counts = [0usize; 100];
    for _ in 0..n {
        let q = ppm.sample(&mut rng).unwrap();
        assert!(q.x >= 5.0 && q.x <= 10.0 && q.y >= 0.0 && q.y <= 10.0);
        let (ix, iy) = ppm.sample_cell(&mut rng).unwrap();
        assert!(ix >= 5, "off-road cell {ix},{iy} drawn");
        counts[iy * 10 + ix] += 1;
    }
    let e = n as f64 / 50.0;
    let chi2: f64 = counts
        .iter()
        .enumerate()
        .filter(|(i, _)| i % 10 >= 5)
        .map(|(_, &c)| (c as f64 - e).powi(2) / e)
        .sum();
    assert!(chi2 < chi2_crit_0001(49.0), "chi2 {chi2}");
}

#[test]
fn large_bias_concentrates_near_goal() {
    let (min, max) = (P::new(0.0, 0.0), P::new(100.0, 100.0));
    let sigma = sigma_metres(0.05, SigmaUnits::MapFraction, min, max);
    assert!((sigma - 0.05 * 200f64.sqrt() * 10.0).abs() < 1e-9);
    let goal = P::new(70.0, 30.0);
    let ppm = Ppm::build(params(min, max, 0.5, goal, 1e3, sigma), &|_| true, &free);
    let r = 3.0 * sigma;
    let area_fraction = std::f64::consts::PI * r * r / 10_000.0;
    let analytic = ppm.goal_fraction(r);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let n = 100_000;
    let hits = (0..n)
        .filter(|_| (ppm.sample(&mut rng).unwrap() - goal).norm() <= r)
        .count();
    let frac = hits as f64 / n as f64;
    assert!(analytic > 0.9, "analytic {analytic}");
    assert!(
        frac > 0.9 && frac > 5.0 * area_fraction,
        "{frac} vs {area_fraction}"
    );
    assert!((frac - analytic).abs() < 0.01, "{frac} vs {analytic}");
}

#[test]
fn obstacle_and_band() {
    // Disc obstacle of radius 2 at (5, 5); band 1 m with factor 0.1.
    let o = P::new(5.0, 5.0);
    let dist = |c: &P| (c - o).norm() - 2.0;
    let mut p = params(
        P::new(0.0, 0.0),
        P::new(10.0, 10.0),
        0.5,
        P::new(9.0, 9.0),
        10.0,
        2.0,
    );
    p.band = 1.0;
    p.factor = 0.1;
    let ppm = Ppm::build(p, &|_| true, &dist);
    let (nx, ny) = ppm.dims();
    for ix in 0..nx {
        for iy in 0..ny {
            let c = ppm.cell_center(ix, iy).unwrap();
            let pr = ppm.cell_probability(ix, iy);
            if dist(&c) <= 0.0 {
                assert_eq!(pr, 0.0);
            } else {
                assert!(pr > 0.0, "free cell {ix},{iy} has zero probability");
            }
        }
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for _ in 0..100_000 {
        let (ix, iy) = ppm.sample_cell(&mut rng).unwrap();
        let c = ppm.cell_center(ix, iy).unwrap();
        assert!(dist(&c) > 0.0, "obstacle cell drawn");
    }
    // Band lowers density: compare with a build without the band.
    let mut q = p;
    q.band = 0.0;
    let nb = Ppm::build(q, &|_| true, &dist);
    let c = P::new(5.0, 7.25); // distance 0.25 from the disc: in the band
    let (ix, iy) = (((c.x) / 0.5) as usize, ((c.y) / 0.5) as usize);
    let ratio = ppm.cell_probability(ix, iy) / nb.cell_probability(ix, iy);
    let total_ratio = ppm.total / nb.total;
    assert!((ratio * total_ratio - 0.1).abs() < 1e-9, "{ratio}");
}

#[test]
fn alias_table_reproduces_distribution_exactly() {
    let goal = P::new(2.0, 8.0);
    let p = params(P::new(0.0, 0.0), P::new(10.0, 10.0), 0.5, goal, 1e3, 1.5);
    let ppm = Ppm::build(p, &|c| c.y < 9.0, &|c: &P| {
        (c - P::new(5.0, 5.0)).norm() - 1.0
    });
    let n = ppm.cells.len();
    assert_eq!(ppm.prob.len(), n);
    assert_eq!(ppm.alias.len(), n);
    let mut mass = vec![0.0; n];
    for i in 0..n {
        assert!((0.0..=1.0).contains(&ppm.prob[i]));
        mass[i] += ppm.prob[i] / n as f64;
        mass[ppm.alias[i] as usize] += (1.0 - ppm.prob[i]) / n as f64;
    }
    for (k, &c) in ppm.cells.iter().enumerate() {
        let want = ppm.weight[c as usize] / ppm.total;
        assert!((mass[k] - want).abs() < 1e-12, "{k}: {} vs {want}", mass[k]);
    }
}

#[test]
fn degenerate_inputs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    // Bounds smaller than a cell: one cell covering them.
    let p = params(
        P::new(0.0, 0.0),
        P::new(0.2, 0.1),
        1.0,
        P::new(0.0, 0.0),
        1e3,
        0.1,
    );
    let ppm = Ppm::build(p, &|_| true, &free);
    assert_eq!(ppm.dims(), (1, 1));
    let q = ppm.sample(&mut rng).unwrap();
    assert!(q.x >= 0.0 && q.x <= 0.2 && q.y >= 0.0 && q.y <= 0.1);
    // Zero-area bounds.
    let p = params(
        P::new(1.0, 1.0),
        P::new(1.0, 1.0),
        1.0,
        P::new(0.0, 0.0),
        1e3,
        0.0,
    );
    let ppm = Ppm::build(p, &|_| true, &free);
    assert_eq!(ppm.sample(&mut rng), Some(P::new(1.0, 1.0)));
    // Nothing drivable.
    let p = params(
        P::new(0.0, 0.0),
        P::new(5.0, 5.0),
        1.0,
        P::new(0.0, 0.0),
        0.0,
        1.0,
    );
    let ppm = Ppm::build(p, &|_| false, &free);
    assert!(ppm.is_empty());
    assert_eq!(ppm.sample(&mut rng), None);
    assert_eq!(ppm.goal_fraction(10.0), 0.0);
    // Non-finite and inverted inputs.
    for bad in [
        params(
            P::new(f64::NAN, 0.0),
            P::new(5.0, 5.0),
            1.0,
            P::origin(),
            0.0,
            1.0,
        ),
        params(
            P::new(0.0, 0.0),
            P::new(5.0, 5.0),
            0.0,
            P::origin(),
            0.0,
            1.0,
        ),
        params(
            P::new(0.0, 0.0),
            P::new(5.0, 5.0),
            f64::INFINITY,
            P::origin(),
            0.0,
            1.0,
        ),
        params(
            P::new(6.0, 0.0),
            P::new(5.0, 5.0),
            1.0,
            P::origin(),
            0.0,
            1.0,
        ),
        params(
            P::new(0.0, 0.0),
            P::new(5.0, 5.0),
            1.0,
            P::origin(),
            f64::NAN,
            1.0,
        ),
    ] {
        let ppm = Ppm::build(bad, &|_| true, &free);
        assert!(ppm.is_empty());
        assert_eq!(ppm.sample(&mut rng), None);
    }
    // NaN distances are treated as inside; huge bias and tiny σ stay finite.
    let p = params(
        P::new(0.0, 0.0),
        P::new(5.0, 5.0),
        1.0,
        P::new(2.5, 2.5),
        1e300,
        1e-300,
    );
    let ppm = Ppm::build(p, &|_| true, &|c: &P| {
        if c.x < 1.0 { f64::NAN } else { 1.0 }
    });
    assert_eq!(ppm.positive_cells(), 20);
    let s: f64 = (0..5)
        .flat_map(|ix| (0..5).map(move |iy| (ix, iy)))
        .map(|(ix, iy)| ppm.cell_probability(ix, iy))
        .sum();
    assert!((s - 1.0).abs() < 1e-9);
    assert!(ppm.sample(&mut rng).is_some_and(|q| q.x.is_finite()));
}

#[test]
fn huge_grid_is_coarsened() {
    let (nx, ny, cw, ch) = grid_dims(1e6, 1e6, 0.01);
    assert!(nx * ny <= MAX_CELLS && nx * ny > MAX_CELLS / 4);
    assert!((cw * nx as f64 - 1e6).abs() < 1e-3 && (ch * ny as f64 - 1e6).abs() < 1e-3);
    let (nx, ny, _, _) = grid_dims(1e300, 1e-3, 1e-300);
    assert!(nx * ny <= MAX_CELLS && nx * ny > MAX_CELLS / 4 && ny == 1);
    assert_eq!(grid_dims(0.0, 0.0, 1.0), (1, 1, 0.0, 0.0));
}

#[test]
fn sigma_units() {
    let (a, b) = (P::new(0.0, 0.0), P::new(30.0, 40.0));
    assert_eq!(sigma_metres(0.1, SigmaUnits::MapFraction, a, b), 5.0);
    assert_eq!(sigma_metres(2.0, SigmaUnits::Metres, a, b), 2.0);
    assert_eq!(sigma_metres(f64::NAN, SigmaUnits::Metres, a, b), 0.0);
}

#[test]
fn an_interrupted_build_is_empty_and_stops_within_a_row() {
    let p = params(
        P::new(0.0, 0.0),
        P::new(100.0, 100.0),
        1.0,
        P::new(50.0, 50.0),
        10.0,
        5.0,
    );
    let checks = std::cell::Cell::new(0usize);
    let mut cells = 0usize;
    let map = Ppm::build_cells_until(
        p,
        &mut |_, _| {
            cells += 1;
            Some(f64::INFINITY)
        },
        &|| {
            checks.set(checks.get() + 1);
            checks.get() > 3
        },
    );
    assert!(map.is_empty());
    assert_eq!(cells, 3 * 100, "three rows, then the stop");
    // never stopping: the whole grid
    let full = Ppm::build_cells_until(p, &mut |_, _| Some(f64::INFINITY), &|| false);
    assert_eq!(full.positive_cells(), 100 * 100);
}

/// A deadline that passes after every row was filled stops the alias table too (a map of
/// millions of cells spends tens of milliseconds there): the map is empty, and the table
/// build asks again between its passes and inside its main loop.
#[test]
fn a_deadline_during_the_alias_table_leaves_the_map_empty() {
    let p = params(
        P::new(0.0, 0.0),
        P::new(400.0, 400.0),
        1.0,
        P::new(200.0, 200.0),
        10.0,
        5.0,
    );
    let rows = 400;
    for extra in 1..=4 {
        let checks = std::cell::Cell::new(0usize);
        let map = Ppm::build_cells_until(p, &mut |_, _| Some(f64::INFINITY), &|| {
            checks.set(checks.get() + 1);
            // the rows and the check before the table pass; then `extra` more
            checks.get() > rows + 1 + extra
        });
        assert!(map.is_empty(), "stopped at alias check {extra}");
        assert_eq!(checks.get(), rows + 2 + extra);
    }
    // without a deadline the same map is whole
    let full = Ppm::build_cells_until(p, &mut |_, _| Some(f64::INFINITY), &|| false);
    assert_eq!(full.positive_cells(), 400 * 400);
}
