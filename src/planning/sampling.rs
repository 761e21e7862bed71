//! Sampling: uniform with goal bias (RRT) or the position probability map (pRRT), and the
//! per-cell caches the maps of one plan, and of one planner's successive plans, share.

use std::sync::Arc;

use rand::RngExt;

use super::ppm;
use super::problem::Problem;
use crate::geometry::P;

/// The random generator every planner takes: seeded, portable, no global state.
pub type PlanRng = rand::rngs::Xoshiro256PlusPlus;

/// Goal bias of plain RRT: the fraction of samples drawn at the goal (OMPL's default).
pub const RRT_GOAL_BIAS: f64 = 0.05;

/// How samples are drawn: from a map over the problem's region ([`Problem::region`]) and, when that
/// region is smaller than the bounds, with probability [`WHOLE_MAP_FRACTION`] uniformly from
/// the drivable area of the whole map, so that every drivable point keeps a positive density.
pub struct Sampler {
    kind: Kind,
    map: ppm::Ppm,
    whole: Option<Arc<AreaSampler>>,
}

enum Kind {
    /// Uniform over the map's drivable cells, the goal drawn with probability `goal_bias`.
    Uniform { goal: P, goal_bias: f64 },
    /// The position probability map.
    Ppm,
}

/// Probability that a sample is drawn from the whole map's drivable area instead of the
/// region's map, when the region is smaller than the bounds.
pub const WHOLE_MAP_FRACTION: f64 = 0.05;

/// The samples of exploring extensions ([`super::tree::Tree::step`]): uniform over the
/// drivable area of the problem's region (the road pieces clipped to it) and, with
/// probability [`WHOLE_MAP_FRACTION`] when the region is smaller than the bounds, over the
/// drivable area of the whole map. Their density is bounded below on every drivable point,
/// whatever the planner's own sampler does (the probability map's goal bias puts nearly
/// every sample at the goal).
pub struct Explorer {
    region: Option<AreaSampler>,
    /// The whole map's drivable area when the region is smaller than the bounds, shared
    /// with the run's samplers.
    pub(crate) whole: Option<Arc<AreaSampler>>,
}

impl Explorer {
    /// The explorer of `p`.
    pub fn new(p: &Problem) -> Self {
        let (lo, hi) = p.region();
        let clipped: Vec<Vec<P>> = p
            .roads
            .iter()
            .map(|r| crate::geometry::clip_convex_to_box(r, lo, hi))
            .collect();
        Explorer {
            region: AreaSampler::new(&clipped),
            whole: if (lo, hi) != p.bounds {
                AreaSampler::new(&p.roads).map(Arc::new)
            } else {
                None
            },
        }
    }

    /// One sample (`None` when there is no drivable area).
    pub fn sample(&self, rng: &mut PlanRng) -> Option<P> {
        if let Some(w) = &self.whole
            && (self.region.is_none() || rng.random::<f64>() < WHOLE_MAP_FRACTION)
        {
            return Some(w.sample(rng));
        }
        self.region.as_ref().map(|m| m.sample(rng))
    }
}

/// Uniform sampling over convex pieces (triangle fans weighted by area): the road pieces of
/// the whole map, or those clipped to the region.
pub(crate) struct AreaSampler {
    triangles: Vec<[P; 3]>,
    /// Cumulative areas [m²].
    cumulative: Vec<f64>,
}

impl AreaSampler {
    fn new(roads: &[Vec<P>]) -> Option<Self> {
        let mut triangles = Vec::new();
        let mut cumulative = Vec::new();
        let mut total = 0.0;
        for r in roads {
            for k in 1..r.len().saturating_sub(1) {
                let t = [r[0], r[k], r[k + 1]];
                let area = 0.5 * ((t[1] - t[0]).perp(&(t[2] - t[0]))).abs();
                if area > 0.0 && area.is_finite() {
                    total += area;
                    triangles.push(t);
                    cumulative.push(total);
                }
            }
        }
        (total > 0.0).then_some(AreaSampler {
            triangles,
            cumulative,
        })
    }

    fn sample(&self, rng: &mut PlanRng) -> P {
        let total = *self.cumulative.last().expect("non-empty");
        let u = rng.random::<f64>() * total;
        let k = self
            .cumulative
            .partition_point(|&c| c <= u)
            .min(self.triangles.len() - 1);
        let [a, b, c] = self.triangles[k];
        let (r1, r2) = (rng.random::<f64>().sqrt(), rng.random::<f64>());
        a + (b - a) * (r1 * (1.0 - r2)) + (c - a) * (r1 * r2)
    }
}

/// A source of position samples for tree growth ([`super::Run::grow`]); a planner may bring
/// its own (a lane-biased or a Halton sampler) instead of the built-in [`Sampler`].
pub trait SampleSource {
    /// One sample [m] (`None`: nothing left to sample; growth stops).
    fn sample(&self, rng: &mut PlanRng) -> Option<P>;
}

impl SampleSource for Sampler {
    fn sample(&self, rng: &mut PlanRng) -> Option<P> {
        Sampler::sample(self, rng)
    }
}

impl Sampler {
    /// One sample (`None` when the map has no drivable cell).
    pub fn sample(&self, rng: &mut PlanRng) -> Option<P> {
        if let Some(w) = &self.whole
            && rng.random::<f64>() < WHOLE_MAP_FRACTION
        {
            return Some(w.sample(rng));
        }
        match self.kind {
            Kind::Uniform { goal, goal_bias } => {
                if rng.random::<f64>() < goal_bias {
                    Some(goal)
                } else {
                    self.map.sample(rng)
                }
            }
            Kind::Ppm => self.map.sample(rng),
        }
    }

    /// The map samples are drawn from (over [`Problem::region`]).
    pub fn map(&self) -> &ppm::Ppm {
        &self.map
    }
}

/// Per-cell PPM inputs of one planning call, by row-major cell index (`None`: not yet
/// computed).
#[derive(Default)]
pub(crate) struct PpmCache {
    /// Whether the cell centre lies on a road polygon.
    drivable: Vec<Option<bool>>,
    /// Per obstacle index, its cell classes over its grown box (`None`: not computed, or
    /// not kept because [`NEAR_BUDGET`] was spent).
    near: Vec<Option<ppm::near::NearCells>>,
    /// Bytes held in `near`.
    near_bytes: usize,
    /// The budget for `near` [bytes] (`None`: [`NEAR_BUDGET`]; tests set a small one).
    near_limit: Option<usize>,
    /// The lane prior's relative density at each cell centre ([`super::lanes`]), computed
    /// once per run for the run's grid.
    prior: Option<Vec<f64>>,
}

/// Most bytes of obstacle cell classes one run keeps for reuse across its maps (64 MiB);
/// past it, an obstacle's classes are recomputed for each map instead of kept, so memory
/// stays bounded whatever the number and the size of the obstacles.
pub(crate) const NEAR_BUDGET: usize = 64 << 20;

/// Which cells of the probability-map grid lie on the road, computed by a planner's first plan
/// and reused by its next ones, e.g. the replans of an episode (the roads and the grid do not change between them;
/// the entry is keyed by both, so a changed grid or road set is recomputed).
#[derive(Debug, Clone, Default)]
pub struct DrivableCache(std::sync::OnceLock<(u64, Vec<bool>)>);

impl DrivableCache {
    /// The cached cells for `key`, if any.
    pub(crate) fn get(&self, key: u64) -> Option<&[bool]> {
        self.0
            .get()
            .filter(|(k, _)| *k == key)
            .map(|(_, v)| v.as_slice())
    }

    /// Stores `cells` for `key` unless something is stored already.
    pub(crate) fn offer(&self, key: u64, cells: Vec<bool>) {
        let _ = self.0.set((key, cells));
    }

    /// The key of a grid (bounds and cell size [m]) over `roads`.
    pub(crate) fn key(min: P, max: P, cell: f64, roads: &[Vec<P>]) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for v in [min.x, min.y, max.x, max.y, cell] {
            v.to_bits().hash(&mut h);
        }
        for r in roads {
            r.len().hash(&mut h);
            for q in r {
                q.x.to_bits().hash(&mut h);
                q.y.to_bits().hash(&mut h);
            }
        }
        h.finish()
    }
}

/// A sampler toward `goal` over the obstacles in `considered` (see [`super::Run::sampler`]);
/// `whole` is the run's whole-map sampler, drawn from when the region is smaller than the bounds.
// the run's caches and its stop are separate borrows of `Run`'s fields
#[allow(clippy::too_many_arguments)]
pub(crate) fn sampler(
    p: &Problem,
    cache: &mut PpmCache,
    drivable: Option<&DrivableCache>,
    goal: P,
    considered: &[usize],
    biased: bool,
    whole: Option<&Arc<AreaSampler>>,
    stop: &dyn Fn() -> bool,
) -> Sampler {
    let c = p.config;
    let (min, max) = p.region();
    let params = ppm::PpmParams {
        min,
        max,
        cell: c.ppm_cell,
        goal,
        bias: if biased { c.bias } else { 0.0 },
        sigma_m: ppm::sigma_metres(c.sigma, c.sigma_units, min, max),
        band: c.ppm_obstacle_band,
        factor: c.ppm_obstacle_factor,
    };
    // Per-cell values depend on the cell only (every map of a run has the same grid),
    // so they are computed once per run: whether the centre is drivable, and each
    // obstacle's classes (inside / band / far) over its grown bounding box; a map folds its
    // considered obstacles' boxes into one byte per cell.
    let key = DrivableCache::key(min, max, c.ppm_cell, &p.roads);
    if cache.drivable.is_empty()
        && let Some(cells) = drivable.and_then(|d| d.get(key))
    {
        cache.drivable = cells.iter().map(|&b| Some(b)).collect();
    }
    let grid = ppm::grid(&params);
    let classes = grid.map(|g| {
        let mut all = ppm::near::Classes::far(g);
        for (n, &i) in considered.iter().enumerate() {
            // a spent budget ends the folding too (thousands of obstacles): the map built
            // next checks the same stop first (a deadline, once passed, stays passed) and is
            // empty, so partial classes are unused
            if n % 64 == 63 && stop() {
                break;
            }
            let Some(o) = p.obstacles.get(i) else {
                continue;
            };
            if cache.near.len() <= i {
                cache.near.resize_with(i + 1, || None);
            }
            match &cache.near[i] {
                Some(n) => all.add(n),
                None => {
                    // not kept when interrupted: the map built next is empty anyway
                    let Some(n) = ppm::near::NearCells::new_until(&o.shape, &g, params.band, stop)
                    else {
                        break;
                    };
                    all.add(&n);
                    if cache.near_bytes + n.bytes() <= cache.near_limit.unwrap_or(NEAR_BUDGET) {
                        cache.near_bytes += n.bytes();
                        cache.near[i] = Some(n);
                    }
                }
            }
        }
        all
    });
    let mut cell = |k: usize, q: &P| -> Option<f64> {
        if cache.drivable.len() <= k {
            cache.drivable.resize(k + 1, None);
        }
        let on_road = *cache.drivable[k].get_or_insert_with(|| {
            p.roads
                .iter()
                .any(|r| crate::geometry::convex_contains(r, q))
        });
        if !on_road {
            return None;
        }
        Some(
            classes
                .as_ref()
                .map_or(f64::INFINITY, |c| c.get(k).distance(params.band)),
        )
    };
    let mut map = ppm::Ppm::build_cells_until(params, &mut cell, stop);
    // the lane prior of trees aiming at the destination (pRRT, pRRT-Connect's first and
    // last trees): a ridge along the route with the goal term's mass, lowered in the
    // obstacle band like the other terms
    if biased
        && goal == p.goal.pos
        && let Some(guide) = p.lane_guide()
    {
        let w = guide.prior_weight(params.bias, params.sigma_m);
        let factor = params.factor.clamp(ppm::MIN_FACTOR, 1.0);
        let (nx, ny) = map.dims();
        let (cw, ch) = map.cell_size();
        let prior = cache
            .prior
            .get_or_insert_with(|| guide.prior_grid(params.min, cw, ch, nx, ny));
        map.add_prior_until(
            &mut |k, _| {
                let r = prior.get(k).copied().unwrap_or(0.0);
                let near = classes
                    .as_ref()
                    .is_some_and(|c| c.get(k) != ppm::near::Class::Far);
                w * r * if near { factor } else { 1.0 }
            },
            stop,
        );
    }
    // (not once the budget is spent: the copy costs O(cells) and the plan is over)
    if let Some(d) = drivable
        && !stop()
        && let Some(cells) = cache
            .drivable
            .iter()
            .copied()
            .collect::<Option<Vec<bool>>>()
    {
        d.offer(key, cells);
    }

    let kind = if biased {
        Kind::Ppm
    } else {
        Kind::Uniform {
            goal,
            goal_bias: RRT_GOAL_BIAS,
        }
    };
    Sampler {
        kind,
        map,
        whole: whole.cloned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drivable_cache_answers_only_for_its_own_grid_and_roads() {
        let roads = vec![vec![P::new(0.0, 0.0), P::new(1.0, 0.0), P::new(1.0, 1.0)]];
        let (lo, hi) = (P::new(0.0, 0.0), P::new(10.0, 10.0));
        let k = DrivableCache::key(lo, hi, 1.0, &roads);
        let c = DrivableCache::default();
        assert!(c.get(k).is_none());
        c.offer(k, vec![true, false]);
        assert_eq!(c.get(k), Some(&[true, false][..]));
        // another cell size, other bounds or other roads: a different key, no answer
        assert!(c.get(DrivableCache::key(lo, hi, 0.5, &roads)).is_none());
        assert!(
            c.get(DrivableCache::key(lo, P::new(10.0, 11.0), 1.0, &roads))
                .is_none()
        );
        let mut moved = roads.clone();
        moved[0][1].x = 1.5;
        assert!(c.get(DrivableCache::key(lo, hi, 1.0, &moved)).is_none());
        // the first entry stays
        c.offer(k, vec![false]);
        assert_eq!(c.get(k), Some(&[true, false][..]));
    }
}

#[cfg(test)]
mod memory_tests {
    use super::*;
    use crate::world::World;

    /// 40 cars on a 2 km × 2 km map (4 M cells): the cache holds each car's grown box only
    /// (it used to hold 16 bytes per cell per considered car: 2.7 GB peak for one plan).
    #[test]
    fn obstacle_cells_are_bounded_by_the_obstacles_boxes_not_cells_times_obstacles() {
        let mut obs = String::new();
        for i in 0..40 {
            let (x, y) = (100.0 + 45.0 * i as f64, 60.0 + 47.0 * i as f64);
            obs.push_str(&format!(
                "(name: \"car{i}\", kind: Vehicle(length: 4.5, width: 1.8), pose: (x: {x}, y: {y}, heading: 0.3)),"
            ));
        }
        let text = format!(
            "(bounds: (min: (0.0, 0.0), max: (2000.0, 2000.0)),
             roads: [Rect(min: (0.0, 0.0), max: (2000.0, 2000.0))],
             start: (x: 10.0, y: 10.0, heading: 0.78),
             destination: (x: 1990.0, y: 1990.0, tolerance: 2.0),
             obstacles: [{obs}], sensing: (range: 3000.0))"
        );
        let w = World::from_ron_str(&text).unwrap();
        let p = w.problem_at_start();
        assert_eq!(p.obstacles.len(), 40);
        let all: Vec<usize> = (0..40).collect();
        let mut cache = PpmCache::default();
        let s = sampler(&p, &mut cache, None, p.goal.pos, &all, true, None, &|| {
            false
        });
        let (nx, ny) = s.map().dims();
        assert!(nx * ny > 1_000_000, "a fine grid: {nx} × {ny}");
        let (cw, ch) = s.map().cell_size();
        // one byte per cell of each car's box grown by the band (plus one cell of rounding)
        let band = p.config.ppm_obstacle_band.max(0.0);
        let side = 4.5f64.hypot(1.8) + 2.0 * band;
        let per_car = ((side / cw).ceil() + 2.0) * ((side / ch).ceil() + 2.0);
        assert!(
            cache.near_bytes as f64 <= 40.0 * per_car,
            "{} bytes for 40 cars ({per_car} cells each)",
            cache.near_bytes
        );
        assert!(cache.near.iter().flatten().count() == 40);
        // a second map of the run reuses them: nothing new is held
        let before = cache.near_bytes;
        let _ = sampler(
            &p,
            &mut cache,
            None,
            P::new(500.0, 500.0),
            &all,
            true,
            None,
            &|| false,
        );
        assert_eq!(cache.near_bytes, before);
        // past the budget (here a quarter of what the 40 cars need) an obstacle's classes
        // are recomputed for each map instead of kept: the memory stays under the budget
        // and the map is the same as with everything kept
        let limit = before / 4;
        let mut small = PpmCache {
            near_limit: Some(limit),
            ..PpmCache::default()
        };
        let goal = P::new(500.0, 500.0);
        let mut maps = Vec::new();
        for c in [&mut small, &mut cache] {
            for _ in 0..2 {
                let s = sampler(&p, c, None, goal, &all, true, None, &|| false);
                let mut rng = <crate::planning::PlanRng as rand::SeedableRng>::seed_from_u64(7);
                maps.push((0..200).map(|_| s.sample(&mut rng)).collect::<Vec<_>>());
            }
        }
        assert!(
            small.near_bytes <= limit && small.near_bytes > 0,
            "{}",
            small.near_bytes
        );
        let kept = small.near.iter().flatten().count();
        assert!(kept > 0 && kept < 40, "{kept} of 40 kept");
        assert!(
            maps.windows(2).all(|m| m[0] == m[1]),
            "the budget changes no sample"
        );
    }
    /// A stop inside the folding of a large, many-vertex obstacle's classes (a moving
    /// 1000-vertex disc of radius 25 m costs a signed distance per cell and vertex) ends it
    /// within a row of its box: the map is empty and no partial classes are kept. (Six such
    /// discs with a 50 ms budget: the longest plan went from 797 ms to about 110 ms.)
    #[test]
    fn a_stop_inside_a_large_obstacles_classes_ends_them_within_a_row() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let pts: Vec<String> = (0..1000)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 1000.0;
                format!("({:.4}, {:.4})", 25.0 * a.cos(), 25.0 * a.sin())
            })
            .collect();
        let text = format!(
            "(bounds: (min: (0.0, 0.0), max: (400.0, 100.0)),
             roads: [Rect(min: (0.0, 0.0), max: (400.0, 100.0))],
             start: (x: 5.0, y: 50.0, heading: 0.0),
             destination: (x: 390.0, y: 50.0, tolerance: 2.0),
             obstacles: [(name: \"disc\", kind: Block([{}]), pose: (x: 200.0, y: 50.0),
                          motion: Velocity(vx: 0.0, vy: 1.0))],
             sensing: (range: 3000.0))",
            pts.join(", ")
        );
        let w = World::from_ron_str(&text).unwrap();
        let p = w.problem_at_start();
        assert_eq!(p.obstacles.len(), 1);
        let calls = AtomicUsize::new(0);
        // "go on" for the first 3 checks, then "stop"
        let stop = || calls.fetch_add(1, Ordering::Relaxed) >= 3;
        let mut cache = PpmCache::default();
        let s = sampler(&p, &mut cache, None, p.goal.pos, &[0], true, None, &stop);
        assert!(s.map().is_empty(), "an interrupted map is empty");
        assert_eq!(cache.near_bytes, 0, "no partial classes kept");
        // the box has about 60 / cell rows: the stop came after 3 of them, not at the end
        let n = calls.load(Ordering::Relaxed);
        assert!((4..=6).contains(&n), "{n} checks");
        // without a stop, the same call keeps the disc's classes and builds a map
        let mut cache = PpmCache::default();
        let s = sampler(&p, &mut cache, None, p.goal.pos, &[0], true, None, &|| {
            false
        });
        assert!(!s.map().is_empty() && cache.near_bytes > 0);
    }
}
