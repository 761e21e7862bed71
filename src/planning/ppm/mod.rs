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

pub mod near;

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

/// Steps of the alias-table build between two questions to its `stop`.
const STOP_EVERY: usize = 1 << 16;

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
        Self::build_cells_until(params, cell_fn, &|| false)
    }

    /// [`Ppm::build_cells`], checking `stop` once per grid row and before the alias table:
    /// when it says stop, the map is empty ([`Ppm::is_empty`]), so a wall-time budget holds
    /// in this phase too.
    pub fn build_cells_until(
        params: PpmParams,
        cell_fn: &mut dyn FnMut(usize, &P) -> Option<f64>,
        stop: &dyn Fn() -> bool,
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
        let Some(near::Grid { nx, ny, cw, ch, .. }) = grid(&params) else {
            return ppm;
        };
        let PpmParams {
            min,
            goal,
            bias,
            sigma_m,
            band,
            factor,
            ..
        } = params;
        let bias = bias.clamp(0.0, MAX_BIAS);
        let factor = factor.clamp(MIN_FACTOR, 1.0);
        let two_s2 = 2.0 * sigma_m * sigma_m;
        // Beyond this exponent bias·e^(−x) < 2⁻⁵³, so 1 + bias·e^(−x) rounds to exactly 1.0:
        // the term is 0 there without calling exp (the same weights, bit for bit).
        let cutoff = bias.max(1.0).ln() + 40.0;
        let goal_term = |c: &P| -> f64 {
            if bias == 0.0 || sigma_m <= 0.0 || two_s2 <= 0.0 {
                return 0.0;
            }
            let x = (c - goal).norm_squared() / two_s2;
            if x > cutoff {
                return 0.0;
            }
            let e = (-x).exp();
            if e.is_finite() { bias * e } else { 0.0 }
        };
        let mut weight = vec![0.0; nx * ny];
        for iy in 0..ny {
            if stop() {
                return ppm;
            }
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
        if stop() {
            return ppm;
        }
        ppm.cw = cw;
        ppm.ch = ch;
        ppm.nx = nx;
        ppm.ny = ny;
        ppm.total = weight.iter().sum();
        ppm.weight = weight;
        ppm.build_alias(stop);
        ppm
    }

    /// Adds `prior(i, c)` — a further density term for the cell with row-major index `i` and
    /// centre `c` [m], e.g. the lane prior along a route ([`crate::planning::lanes`]) — to
    /// every cell that already has a positive density; non-finite or negative values count
    /// as 0. Off-road and occupied cells stay at 0.
    pub fn add_prior(&mut self, prior: &mut dyn FnMut(usize, &P) -> f64) {
        self.add_prior_until(prior, &|| false);
    }

    /// [`Ppm::add_prior`], its alias table stopping (the map then empty) when `stop` says so.
    pub fn add_prior_until(
        &mut self,
        prior: &mut dyn FnMut(usize, &P) -> f64,
        stop: &dyn Fn() -> bool,
    ) {
        if self.cells.is_empty() {
            return;
        }
        for &i in &self.cells {
            let i = i as usize;
            let (ix, iy) = (i % self.nx, i / self.nx);
            let c = P::new(
                self.min.x + (ix as f64 + 0.5) * self.cw,
                self.min.y + (iy as f64 + 0.5) * self.ch,
            );
            let v = prior(i, &c);
            if v.is_finite() && v > 0.0 {
                self.weight[i] += v;
            }
        }
        self.total = self.weight.iter().sum();
        self.build_alias(stop);
    }

    /// Vose's alias method over the positive-weight cells, asking `stop` every
    /// [`STOP_EVERY`] steps: when it says stop, the map is left empty ([`Ppm::is_empty`]), so
    /// a wall-time budget holds in this phase too (a map of millions of cells takes tens of
    /// milliseconds here).
    fn build_alias(&mut self, stop: &dyn Fn() -> bool) {
        let stopped = |k: usize| k % STOP_EVERY == STOP_EVERY - 1 && stop();
        if stop() {
            self.cells.clear();
            return;
        }
        self.cells = (0..self.weight.len())
            .filter(|&i| self.weight[i] > 0.0)
            .map(|i| i as u32)
            .collect();
        let n = self.cells.len();
        if n == 0 || !self.total.is_finite() || self.total <= 0.0 {
            self.cells.clear();
            return;
        }
        if stop() {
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
        if stop() {
            self.cells.clear();
            return;
        }
        let mut prob = vec![1.0; n];
        let mut step = 0;
        while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
            if stopped(step) {
                self.cells.clear();
                return;
            }
            step += 1;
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

    /// Whether no cell can be sampled (no free drivable cell, invalid parameters, or a
    /// build stopped by its budget).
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

/// The grid a map with these parameters has, `None` when it would be empty (non-finite or
/// inverted bounds, a non-finite or non-positive cell size, any non-finite parameter).
pub fn grid(params: &PpmParams) -> Option<near::Grid> {
    let PpmParams {
        min,
        max,
        cell,
        goal,
        bias,
        sigma_m,
        band,
        factor,
    } = *params;
    let finite = [
        min.x, min.y, max.x, max.y, cell, goal.x, goal.y, bias, sigma_m, band, factor,
    ]
    .iter()
    .all(|v| v.is_finite());
    if !finite || cell <= 0.0 || max.x < min.x || max.y < min.y {
        return None;
    }
    let (nx, ny, cw, ch) = grid_dims(max.x - min.x, max.y - min.y, cell);
    (nx > 0 && ny > 0).then_some(near::Grid {
        min,
        nx,
        ny,
        cw,
        ch,
    })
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
mod tests;
