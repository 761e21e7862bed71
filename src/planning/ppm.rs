//! Position probability map (PPM) for goal-biased sampling.
//!
//! Patel & Eskandarian, *Probabilistic RRT Connect with intermediate goal selection*, §2.2
//! ("Probabilistic RRT"), which takes the map from Wu et al. (2021): `generatePDFMap(x_d, λ,
//! X_free, X_occ)` raises the sampling density at the goal and lowers it near obstacles;
//! λ = 0 gives uniform sampling (plain RRT); σ² is the variance of the goal term.
//!
//! The density at a grid-cell centre `c` is
//!
//! ```text
//! ρ(c) = 0                                      if c is not drivable or inside an obstacle
//! ρ(c) = (1 + λ·exp(−|c − goal|² / (2σ²))) · k   otherwise, with
//! k    = factor  if the signed obstacle distance at c is < band, else 1.
//! ```
//!
//! Sampling draws a cell with probability ρ / Σρ from a Walker/Vose **alias table** (O(1) per
//! sample: one uniform index, one uniform real, one comparison) and then a point uniformly
//! inside that cell.
//!
//! Deviations from, and clarifications of, the paper:
//! - The paper gives λ = 10³ and σ = 0.05 without units. They only make sense in normalised
//!   map coordinates, so σ carries explicit units here: [`sigma_metres`] converts a
//!   [`SigmaUnits::MapFraction`] value (a fraction of the map **diagonal**) to metres.
//! - The constant `1` in ρ keeps every free drivable cell at a positive probability, which
//!   preserves probabilistic completeness for any finite λ. Wu et al.'s obstacle term is
//!   modelled as a multiplicative factor inside a band of width `band` around obstacles,
//!   clamped to `[MIN_FACTOR, 1]` so the band is never zero.
//! - Cells are classified by their centre only: a sample jittered inside a drivable cell can
//!   still land slightly off-road or in an obstacle near a boundary. The planner's collision
//!   check rejects such samples; the grid cell size is the resolution of the map.
//! - The grid tiles the bounds exactly: the requested cell size is rounded *down* per axis so
//!   that an integer number of cells fits (`cell_w = width / nx`), and is coarsened when the
//!   grid would exceed [`MAX_CELLS`]. A degenerate axis (extent below one cell, or zero)
//!   gets a single cell of that extent.

use super::params::SigmaUnits;
use crate::geometry::P;
use rand::{Rng, RngExt};

/// Largest number of grid cells a map may have; finer grids are coarsened to fit.
///
/// 2²² ≈ 4.2 M cells keep the map below ≈ 100 MB (weights plus alias table).
pub const MAX_CELLS: usize = 1 << 22;

/// Smallest obstacle-band factor; lower requests are clamped up to it so that free cells
/// near obstacles keep a positive probability.
pub const MIN_FACTOR: f64 = 1e-6;

/// Largest goal bias λ accepted; larger values are clamped so that sums stay finite.
pub const MAX_BIAS: f64 = 1e12;

/// Parameters of a position probability map. All lengths are in metres, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PpmParams {
    /// Lower-left corner of the map bounds [m].
    pub min: P,
    /// Upper-right corner of the map bounds [m].
    pub max: P,
    /// Requested grid cell size [m] (see the module doc for rounding).
    pub cell: f64,
    /// Goal position the density is biased towards [m].
    pub goal: P,
    /// Goal bias λ [dimensionless]; 0 = uniform over free drivable cells. Negative values
    /// are treated as 0, values above [`MAX_BIAS`] are clamped.
    pub bias: f64,
    /// Standard deviation σ of the goal term [m] (use [`sigma_metres`] to convert).
    /// σ ≤ 0 drops the goal term (its limit as σ → 0 vanishes everywhere but the goal).
    pub sigma_m: f64,
    /// Width of the band around obstacles whose density is lowered [m]; ≤ 0 = no band.
    pub band: f64,
    /// Density factor inside the band [dimensionless], clamped to `[MIN_FACTOR, 1]`.
    pub factor: f64,
}

/// Converts a σ given in `units` to metres for the map with bounds `min`..`max`.
///
/// [`SigmaUnits::MapFraction`]: σ × the length of the map diagonal. The paper's σ = 0.05 is
/// for normalised map coordinates; one isotropic Gaussian needs one length scale, and the
/// diagonal is the natural one: it does not depend on the map's orientation or aspect ratio,
/// it bounds every distance in the map (so σ = 1 always spans the whole map), and for a
/// unit-square map it is the normalisation that makes a fraction of the largest goal distance
/// mean the same thing in every world. [`SigmaUnits::Metres`]: σ unchanged.
///
/// Returns NaN-free output: non-finite input gives 0 (which drops the goal term).
pub fn sigma_metres(sigma: f64, units: SigmaUnits, min: P, max: P) -> f64 {
    let s = match units {
        SigmaUnits::Metres => sigma,
        SigmaUnits::MapFraction => sigma * (max - min).norm(),
    };
    if s.is_finite() { s } else { 0.0 }
}

/// A position probability map over a grid, with an alias table for O(1) sampling.
#[derive(Debug, Clone)]
pub struct Ppm {
    /// Lower-left corner of the grid [m].
    min: P,
    /// Goal the map is biased towards [m].
    goal: P,
    /// Cell width and height [m].
    cw: f64,
    ch: f64,
    nx: usize,
    ny: usize,
    /// Unnormalised density per cell, row-major (`iy * nx + ix`).
    weight: Vec<f64>,
    /// Σ weight.
    total: f64,
    /// Cell index of every positive-weight cell; the alias table's outcomes.
    cells: Vec<u32>,
    /// Alias-table acceptance probability per outcome, in [0, 1].
    prob: Vec<f64>,
    /// Alias-table alternative outcome (index into `cells`).
    alias: Vec<u32>,
}

impl Ppm {
    /// Builds the map.
    ///
    /// - `drivable(c)`: whether the cell centre `c` [m] is on the road / drivable area.
    /// - `obstacle_distance(c)`: signed distance from `c` to the nearest obstacle [m],
    ///   ≤ 0 inside an obstacle (non-finite or NaN is treated as inside).
    ///
    /// Never panics. Non-finite or inverted bounds, or a non-finite/non-positive cell size,
    /// give an empty map ([`Ppm::is_empty`]).
    pub fn build(
        params: PpmParams,
        drivable: &dyn Fn(&P) -> bool,
        obstacle_distance: &dyn Fn(&P) -> f64,
    ) -> Ppm {
        Self::build_cells(params, &mut |_, c| {
            drivable(c).then(|| obstacle_distance(c))
        })
    }

    /// [`Ppm::build`] with both callbacks in one: `cell(i, c)` gets the row-major cell index
    /// `i = iy·nx + ix` (see [`Ppm::dims`]) and the cell centre `c` [m], and returns
    /// `None` when `c` is not drivable, else the signed obstacle distance at `c`. Callers can
    /// cache per-cell values by index across maps with the same bounds and cell size.
    pub fn build_cells(
        params: PpmParams,
        cell_fn: &mut dyn FnMut(usize, &P) -> Option<f64>,
    ) -> Ppm {
        let mut ppm = Ppm {
            min: params.min,
            goal: params.goal,
            cw: 0.0,
            ch: 0.0,
            nx: 0,
            ny: 0,
            weight: Vec::new(),
            total: 0.0,
            cells: Vec::new(),
            prob: Vec::new(),
            alias: Vec::new(),
        };
        let PpmParams {
            min,
            max,
            cell,
            goal,
            bias,
            sigma_m,
            band,
            factor,
        } = params;
        let finite = [
            min.x, min.y, max.x, max.y, cell, goal.x, goal.y, bias, sigma_m, band, factor,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite || cell <= 0.0 || max.x < min.x || max.y < min.y {
            return ppm;
        }
        let (w, h) = (max.x - min.x, max.y - min.y);
        let (nx, ny, cw, ch) = grid_dims(w, h, cell);
        if nx == 0 || ny == 0 {
            return ppm;
        }
        let bias = bias.clamp(0.0, MAX_BIAS);
        let factor = factor.clamp(MIN_FACTOR, 1.0);
        let two_s2 = 2.0 * sigma_m * sigma_m;
        let goal_term = |c: &P| -> f64 {
            if bias == 0.0 || sigma_m <= 0.0 || two_s2 <= 0.0 {
                return 0.0;
            }
            let e = (-(c - goal).norm_squared() / two_s2).exp();
            if e.is_finite() { bias * e } else { 0.0 }
        };
        let mut weight = vec![0.0; nx * ny];
        for iy in 0..ny {
            for ix in 0..nx {
                let c = P::new(
                    min.x + (ix as f64 + 0.5) * cw,
                    min.y + (iy as f64 + 0.5) * ch,
                );
                let Some(d) = cell_fn(iy * nx + ix, &c) else {
                    continue;
                };
                // NaN is treated as inside.
                if d.is_nan() || d <= 0.0 {
                    continue;
                }
                let mut rho = 1.0 + goal_term(&c);
                if d < band {
                    rho *= factor;
                }
                weight[iy * nx + ix] = rho;
            }
        }
        ppm.cw = cw;
        ppm.ch = ch;
        ppm.nx = nx;
        ppm.ny = ny;
        ppm.total = weight.iter().sum();
        ppm.weight = weight;
        ppm.build_alias();
        ppm
    }

    /// Vose's alias method over the positive-weight cells.
    fn build_alias(&mut self) {
        self.cells = (0..self.weight.len())
            .filter(|&i| self.weight[i] > 0.0)
            .map(|i| i as u32)
            .collect();
        let n = self.cells.len();
        if n == 0 || !self.total.is_finite() || self.total <= 0.0 {
            self.cells.clear();
            return;
        }
        let scale = n as f64 / self.total;
        let mut p: Vec<f64> = self
            .cells
            .iter()
            .map(|&c| self.weight[c as usize] * scale)
            .collect();
        let mut alias: Vec<u32> = (0..n as u32).collect();
        let mut small: Vec<usize> = Vec::with_capacity(n);
        let mut large: Vec<usize> = Vec::with_capacity(n);
        for (i, &pi) in p.iter().enumerate() {
            if pi < 1.0 {
                small.push(i);
            } else {
                large.push(i);
            }
        }
        let mut prob = vec![1.0; n];
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            small.pop();
            prob[s] = p[s];
            alias[s] = l as u32;
            // Moving (1 - p[s]) of l's mass into s's column.
            p[l] = (p[l] + p[s]) - 1.0;
            if p[l] < 1.0 {
                large.pop();
                small.push(l);
            }
        }
        // Leftovers are 1 up to rounding.
        for i in small.into_iter().chain(large) {
            prob[i] = 1.0;
            alias[i] = i as u32;
        }
        self.prob = prob;
        self.alias = alias;
    }

    /// Whether no cell can be sampled (no free drivable cell, or invalid parameters).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Grid dimensions (columns `nx`, rows `ny`).
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Effective cell width and height [m] after rounding/coarsening.
    pub fn cell_size(&self) -> (f64, f64) {
        (self.cw, self.ch)
    }

    /// Centre of cell `(ix, iy)` [m], or None outside the grid.
    pub fn cell_center(&self, ix: usize, iy: usize) -> Option<P> {
        (ix < self.nx && iy < self.ny).then(|| {
            P::new(
                self.min.x + (ix as f64 + 0.5) * self.cw,
                self.min.y + (iy as f64 + 0.5) * self.ch,
            )
        })
    }

    /// Number of cells with positive probability.
    pub fn positive_cells(&self) -> usize {
        self.cells.len()
    }

    /// Probability of drawing cell `(ix, iy)` (sums to 1 over the grid); 0 outside the grid
    /// or for an empty map.
    pub fn cell_probability(&self, ix: usize, iy: usize) -> f64 {
        if ix >= self.nx || iy >= self.ny || self.is_empty() {
            return 0.0;
        }
        self.weight[iy * self.nx + ix] / self.total
    }

    /// Probability mass of the cells whose centre lies within `radius_m` [m] of the goal;
    /// documents the goal-sample fraction a world implies. Non-finite radius or an empty map
    /// gives 0.
    pub fn goal_fraction(&self, radius_m: f64) -> f64 {
        if self.is_empty() || !radius_m.is_finite() {
            return 0.0;
        }
        let goal = self.goal;
        let r2 = radius_m * radius_m;
        let mut m = 0.0;
        for &c in &self.cells {
            let c = c as usize;
            let (ix, iy) = (c % self.nx, c / self.nx);
            if let Some(p) = self.cell_center(ix, iy)
                && (p - goal).norm_squared() <= r2
            {
                m += self.weight[c];
            }
        }
        (m / self.total).clamp(0.0, 1.0)
    }

    /// Draws a cell `(ix, iy)` in O(1) from the alias table; None for an empty map.
    pub fn sample_cell<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<(usize, usize)> {
        let n = self.cells.len();
        if n == 0 {
            return None;
        }
        let i = rng.random_range(0..n);
        let u: f64 = rng.random();
        let k = if u < self.prob[i] {
            i
        } else {
            self.alias[i] as usize
        };
        let c = self.cells[k] as usize;
        Some((c % self.nx, c / self.nx))
    }

    /// Draws a point [m]: an alias-table cell, then a uniform point inside it. O(1).
    /// None for an empty map.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<P> {
        let (ix, iy) = self.sample_cell(rng)?;
        let (ux, uy): (f64, f64) = (rng.random(), rng.random());
        Some(P::new(
            self.min.x + (ix as f64 + ux) * self.cw,
            self.min.y + (iy as f64 + uy) * self.ch,
        ))
    }
}

/// Grid size for a `w` × `h` [m] area and requested cell size `cell` [m]:
/// `(nx, ny, cell_w, cell_h)`, with at most [`MAX_CELLS`] cells. Inputs must be finite,
/// `w, h ≥ 0`, `cell > 0`.
fn grid_dims(w: f64, h: f64, cell: f64) -> (usize, usize, f64, f64) {
    // No axis may exceed MAX_CELLS cells, so the product below stays finite.
    let mut cell = cell.max(w.max(h) / MAX_CELLS as f64);
    for _ in 0..200 {
        let nx = axis_cells(w, cell);
        let ny = axis_cells(h, cell);
        let n = nx * ny;
        if n <= MAX_CELLS as f64 {
            let (nx, ny) = (nx as usize, ny as usize);
            return (nx, ny, w / nx as f64, h / ny as f64);
        }
        // n scales as 1/cell² (or 1/cell when one axis has a single cell).
        cell *= (n / MAX_CELLS as f64).sqrt().max(1.01);
    }
    (0, 0, 0.0, 0.0)
}

/// Number of cells along an axis of extent `len` [m]: ⌊len / cell⌋, at least 1.
fn axis_cells(len: f64, cell: f64) -> f64 {
    let n = (len / cell).floor();
    if n >= 1.0 { n } else { 1.0 }
}

#[cfg(test)]
mod tests {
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
}
