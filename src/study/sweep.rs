//! Safety-radius studies: every world × radius × seed as a closed-loop episode, in parallel,
//! appended to `episodes.csv` as they finish, resumable, shardable, and summarised into
//! `summary.csv`, `safety_radius.svg` / `.png` and a printed table.
//!
//! The episode set is ordered world, radius, seed; episode `i` of that order belongs to shard
//! `(i mod N) + 1` of `N`. Its seed is `mix(mix(fnv1a(world name), radius index), seed index)`,
//! so a row depends only on (world, planner, disturbance, radius, seed index), never on the
//! thread count, the order of completion or the shard.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::csvio::{self, Appender, EpisodeRow};
use crate::episode::{EpisodeConfig, mix, run_episode};
use crate::planning::PlannerSpec;
use crate::stats::percentile;
use crate::world::{Disturbances, World};

/// Why a study could not run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// Bad arguments or inconsistent inputs (exit code 2).
    #[error("{0}")]
    Input(String),
    /// CSV reading or writing.
    #[error(transparent)]
    Csv(#[from] csvio::CsvError),
    /// Other outputs.
    #[error(transparent)]
    Output(#[from] super::output::OutputError),
    /// Plotting.
    #[error("plotting {path}: {msg}")]
    Plot {
        /// The file.
        path: String,
        /// What went wrong.
        msg: String,
    },
    /// I/O.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Disturbance presets for a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DisturbancePreset {
    /// As each world sets them.
    World,
    /// All off.
    None,
    /// steer_noise 0.02 rad, speed_noise 0.1 m/s, one-tick delay.
    Light,
    /// steer_noise 0.05 rad, steer_bias 0.03 rad, speed_noise 0.2 m/s, one-tick delay.
    Heavy,
}

impl DisturbancePreset {
    /// Parses `world`, `none`, `light` or `heavy`.
    pub fn from_name(s: &str) -> Option<Self> {
        Some(match s {
            "world" => Self::World,
            "none" => Self::None,
            "light" => Self::Light,
            "heavy" => Self::Heavy,
            _ => return None,
        })
    }

    /// Report name.
    pub fn name(self) -> &'static str {
        match self {
            Self::World => "world",
            Self::None => "none",
            Self::Light => "light",
            Self::Heavy => "heavy",
        }
    }

    /// The disturbances it sets (`None` for `world`: keep the world's).
    pub fn disturbances(self) -> Option<Disturbances> {
        match self {
            Self::World => None,
            Self::None => Some(Disturbances::default()),
            Self::Light => Some(Disturbances {
                steer_noise: 0.02,
                speed_noise: 0.1,
                steer_bias: 0.0,
                delay: true,
            }),
            Self::Heavy => Some(Disturbances {
                steer_noise: 0.05,
                speed_noise: 0.2,
                steer_bias: 0.03,
                delay: true,
            }),
        }
    }

    /// Applies the preset to a world.
    pub fn apply(self, world: &mut World) {
        if let Some(d) = self.disturbances() {
            world.spec.sim.disturbances = d;
        }
    }
}

/// Parses `START:STOP:STEP` into the radii START, START+STEP, … ≤ STOP (rounded to 1e-9 m).
pub fn parse_radii(s: &str) -> Result<Vec<f64>, StudyError> {
    let bad = || {
        StudyError::Input(format!(
            "--radius: expected START:STOP:STEP with STEP > 0 and STOP ≥ START, got {s:?}"
        ))
    };
    let parts: Vec<f64> = s
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    match parts[..] {
        [r] if r.is_finite() => Ok(vec![r]),
        [a, b, st] if a.is_finite() && b.is_finite() && st.is_finite() && st > 0.0 && b >= a => {
            let n = ((b - a) / st + 1e-9).floor() as usize + 1;
            if n > 10_000 {
                return Err(bad());
            }
            Ok((0..n)
                .map(|i| ((a + i as f64 * st) * 1e9).round() / 1e9)
                .collect())
        }
        _ => Err(bad()),
    }
}

/// A slice `k` (1-based) of `n` of the episode set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which slice, 1..=n.
    pub k: usize,
    /// How many slices.
    pub n: usize,
}

impl Shard {
    /// Parses `K/N` with 1 ≤ K ≤ N.
    pub fn parse(s: &str) -> Result<Shard, StudyError> {
        let bad = || StudyError::Input(format!("--shard: expected K/N with 1 ≤ K ≤ N, got {s:?}"));
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }

    /// Whether episode `i` of the ordered set belongs to this slice.
    pub fn contains(self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// One world of a study, as recorded in `study.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldEntry {
    /// World name (the episode key and seed source).
    pub name: String,
    /// The file it was loaded from.
    pub path: String,
    /// Ego width w [m], for the r_s = w/2 and r_s = w marks.
    pub ego_width: f64,
}

/// What a study directory holds (`study.json`): everything that fixes its episode set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Format version.
    pub version: u32,
    /// Worlds in order.
    pub worlds: Vec<WorldEntry>,
    /// Radii in order [m].
    pub radii: Vec<f64>,
    /// Seeds per world × radius.
    pub seeds: usize,
    /// Planner for every world; `None`: each world's own.
    pub planner: Option<String>,
    /// Disturbance preset.
    pub disturbance: DisturbancePreset,
    /// The slice this directory holds; `None`: all of it.
    pub shard: Option<Shard>,
}

impl Manifest {
    /// Every episode key in order: (world index, radius index, seed index).
    pub fn all_episodes(&self) -> Vec<(usize, usize, usize)> {
        let mut v = Vec::new();
        for w in 0..self.worlds.len() {
            for r in 0..self.radii.len() {
                for s in 0..self.seeds {
                    v.push((w, r, s));
                }
            }
        }
        v
    }

    /// The episodes of this directory's shard, in order.
    pub fn episodes(&self) -> Vec<(usize, usize, usize)> {
        self.all_episodes()
            .into_iter()
            .enumerate()
            .filter(|(i, _)| self.shard.is_none_or(|s| s.contains(*i)))
            .map(|(_, e)| e)
            .collect()
    }

    /// The key of an episode.
    pub fn key(&self, (w, r, s): (usize, usize, usize)) -> (String, usize, usize) {
        (self.worlds[w].name.clone(), r, s)
    }

    fn same_study(&self, other: &Manifest) -> bool {
        Manifest {
            shard: None,
            ..self.clone()
        } == Manifest {
            shard: None,
            ..other.clone()
        }
    }
}

/// FNV-1a hash of a world name: the world's part of the episode seed.
pub fn fnv1a(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The seed of episode (world name, radius index, seed index).
pub fn episode_seed(world: &str, radius_index: usize, seed_index: usize) -> u64 {
    mix(mix(fnv1a(world), radius_index as u64), seed_index as u64)
}

/// How to run a study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// World files.
    pub worlds: Vec<PathBuf>,
    /// Radii [m].
    pub radii: Vec<f64>,
    /// Seeds per world × radius.
    pub seeds: usize,
    /// Planner override.
    pub planner: Option<PlannerSpec>,
    /// Disturbance preset.
    pub disturbance: DisturbancePreset,
    /// Worker threads (0 = all cores).
    pub jobs: usize,
    /// Slice to run.
    pub shard: Option<Shard>,
    /// Output directory.
    pub out: PathBuf,
    /// Progress output on stderr.
    pub progress: bool,
    /// Stop after this many new episodes (for tests of interrupted runs).
    pub max_new_episodes: Option<usize>,
}

/// What a study run did.
#[derive(Debug, Clone)]
pub struct StudyReport {
    /// Episodes of the (shard's) set.
    pub total: usize,
    /// Episodes found on disk and skipped.
    pub skipped: usize,
    /// Episodes run now.
    pub ran: usize,
    /// Wall time of the new episodes [s].
    pub wall_s: f64,
    /// The summary table.
    pub summary: Vec<SummaryRow>,
    /// Printed table.
    pub table: String,
}

const MANIFEST: &str = "study.json";
const EPISODES: &str = "episodes.csv";

fn read_manifest(dir: &Path) -> Result<Option<Manifest>, StudyError> {
    let p = dir.join(MANIFEST);
    match std::fs::read_to_string(&p) {
        Ok(t) => serde_json::from_str(&t)
            .map(Some)
            .map_err(|e| StudyError::Input(format!("{}: {e}", p.display()))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(io_err(&p)(e)),
    }
}

fn write_manifest(dir: &Path, m: &Manifest) -> Result<(), StudyError> {
    let json = serde_json::to_string_pretty(m).expect("manifest serialises");
    super::output::write_atomic(&dir.join(MANIFEST), format!("{json}\n").as_bytes())?;
    Ok(())
}

/// Progress reporting: an indicatif bar on a terminal, plain lines every ~10 % otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    done: std::sync::atomic::AtomicUsize,
    start: Instant,
    enabled: bool,
}

impl Progress {
    fn new(total: usize, enabled: bool) -> Progress {
        let bar = (enabled && std::io::stderr().is_terminal()).then(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            if let Ok(s) = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} episodes, ETA {eta} {msg}",
            ) {
                b.set_style(s.progress_chars("=>-"));
            }
            b
        });
        Progress {
            bar,
            total,
            done: 0.into(),
            start: Instant::now(),
            enabled,
        }
    }

    fn tick(&self) {
        let d = self.done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if let Some(b) = &self.bar {
            b.inc(1);
        } else if self.enabled {
            let step = (self.total / 10).max(1);
            if d.is_multiple_of(step) || d == self.total {
                let el = self.start.elapsed().as_secs_f64();
                let eta = el / d as f64 * (self.total - d) as f64;
                eprintln!(
                    "study: {d}/{} episodes ({:.0} %), {el:.1} s elapsed, ETA {eta:.0} s",
                    self.total,
                    100.0 * d as f64 / self.total as f64
                );
            }
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }
}

/// Runs (or resumes) a study and rebuilds its summary, plot and table.
pub fn run_study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    if opts.seeds == 0 {
        return Err(StudyError::Input("--seeds: must be at least 1".into()));
    }
    if opts.radii.is_empty() {
        return Err(StudyError::Input("--radius: no radius".into()));
    }
    // worlds
    let mut worlds = Vec::new();
    let mut entries = Vec::new();
    let mut names = HashSet::new();
    for p in &opts.worlds {
        let mut w = World::load(p).map_err(|e| StudyError::Input(e.to_string()))?;
        if !names.insert(w.name.clone()) {
            return Err(StudyError::Input(format!(
                "two worlds are named {:?}; world names key the episodes and must differ",
                w.name
            )));
        }
        let half = w.spec.ego.width / 2.0;
        if let Some(r) = opts.radii.iter().find(|r| **r < half - 1e-12) {
            return Err(StudyError::Input(format!(
                "--radius: {r} m is below half the ego width of {} ({half} m)",
                w.name
            )));
        }
        opts.disturbance.apply(&mut w);
        entries.push(WorldEntry {
            name: w.name.clone(),
            path: p.display().to_string(),
            ego_width: w.spec.ego.width,
        });
        worlds.push(w);
    }
    let manifest = Manifest {
        version: 1,
        worlds: entries,
        radii: opts.radii.clone(),
        seeds: opts.seeds,
        planner: opts.planner.as_ref().map(|k| k.name().to_string()),
        disturbance: opts.disturbance,
        shard: opts.shard,
    };
    std::fs::create_dir_all(&opts.out).map_err(io_err(&opts.out))?;
    if let Some(old) = read_manifest(&opts.out)? {
        let comparable = Manifest {
            seeds: manifest.seeds,
            worlds: old
                .worlds
                .iter()
                .zip(&manifest.worlds)
                .map(|(o, n)| WorldEntry {
                    path: n.path.clone(),
                    ..o.clone()
                })
                .collect(),
            ..old.clone()
        };
        if comparable != manifest {
            return Err(StudyError::Input(format!(
                "{} holds a different study (worlds, radii, planner, disturbance or shard differ); \
                 rerun with the same arguments to resume, or choose another --out",
                opts.out.display()
            )));
        }
    }
    write_manifest(&opts.out, &manifest)?;
    let csv_path = opts.out.join(EPISODES);
    let (existing, cut) = csvio::read_episodes(&csv_path)?;
    if cut > 0 && opts.progress {
        eprintln!(
            "study: dropped an incomplete last row ({cut} bytes) of {}",
            csv_path.display()
        );
    }
    let done: HashSet<(String, usize, usize)> = existing.iter().map(|r| r.key()).collect();
    let set = manifest.episodes();
    let pending: Vec<(usize, usize, usize)> = set
        .iter()
        .copied()
        .filter(|e| !done.contains(&manifest.key(*e)))
        .collect();
    let on_disk = set.len() - pending.len();
    let mut todo = pending;
    if let Some(m) = opts.max_new_episodes {
        todo.truncate(m);
    }
    if opts.progress {
        eprintln!(
            "study: {} episodes ({} worlds × {} radii × {} seeds{}), {on_disk} on disk, {} to run",
            set.len(),
            manifest.worlds.len(),
            manifest.radii.len(),
            manifest.seeds,
            opts.shard
                .map(|s| format!(", shard {}/{}", s.k, s.n))
                .unwrap_or_default(),
            todo.len()
        );
    }
    let appender = Mutex::new(Appender::open(&csv_path)?);
    let progress = Progress::new(todo.len(), opts.progress);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs)
        .build()
        .map_err(|e| StudyError::Input(format!("--jobs: {e}")))?;
    let start = Instant::now();
    let dist = opts.disturbance.name();
    pool.install(|| {
        todo.par_iter().try_for_each(|&(wi, ri, si)| {
            let w = &worlds[wi];
            let mut cfg = EpisodeConfig::from_world(w);
            if let Some(k) = &opts.planner {
                cfg.planner = k.clone();
            }
            cfg.safety_radius = manifest.radii[ri];
            cfg.seed = episode_seed(&w.name, ri, si);
            let res = run_episode(w, &cfg);
            let row = EpisodeRow::from_summary(&res.summary, ri, si, dist);
            appender
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .append(&row)?;
            progress.tick();
            Ok::<(), StudyError>(())
        })
    })?;
    progress.finish();
    let wall_s = start.elapsed().as_secs_f64();
    drop(appender);
    let (rows, _) = csvio::read_episodes(&csv_path)?;
    let rows = finalize(&opts.out, &manifest, rows)?;
    let summary = summarize(&manifest, &rows);
    Ok(StudyReport {
        total: set.len(),
        skipped: on_disk,
        ran: todo.len(),
        wall_s,
        table: table(&manifest, &summary),
        summary,
    })
}

fn sort_key(m: &Manifest) -> HashMap<String, usize> {
    m.worlds
        .iter()
        .enumerate()
        .map(|(i, w)| (w.name.clone(), i))
        .collect()
}

/// Sorts rows into the study's order (world, radius, seed).
pub fn sort_rows(m: &Manifest, rows: &mut [EpisodeRow]) {
    let wk = sort_key(m);
    rows.sort_by_key(|r| {
        (
            wk.get(&r.world).copied().unwrap_or(usize::MAX),
            r.world.clone(),
            r.radius_index,
            r.seed_index,
        )
    });
}

/// Keeps the rows of the directory's episode set (first of duplicates), rewrites
/// `episodes.csv` sorted when the set is complete, and writes `summary.csv` and the plots.
/// Returns the kept rows, sorted.
fn finalize(
    dir: &Path,
    m: &Manifest,
    rows: Vec<EpisodeRow>,
) -> Result<Vec<EpisodeRow>, StudyError> {
    let set: HashSet<(String, usize, usize)> = m.episodes().into_iter().map(|e| m.key(e)).collect();
    let mut seen = HashSet::new();
    let total_in_file = rows.len();
    let mut kept: Vec<EpisodeRow> = rows
        .into_iter()
        .filter(|r| set.contains(&r.key()) && seen.insert(r.key()))
        .collect();
    sort_rows(m, &mut kept);
    if kept.len() == set.len() && total_in_file == kept.len() {
        super::output::write_atomic(&dir.join(EPISODES), &csvio::rows_text(&kept))?;
    }
    let summary = summarize(m, &kept);
    super::output::write_atomic(&dir.join("summary.csv"), summary_csv(&summary).as_bytes())?;
    super::plot::safety_radius_plot(dir, m, &summary)?;
    Ok(kept)
}

/// One row of `summary.csv`: a world × radius.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryRow {
    /// World name.
    pub world: String,
    /// Safety radius [m].
    pub safety_radius_m: f64,
    /// Episodes.
    pub episodes: usize,
    /// Fraction reached without incident.
    pub success_rate: f64,
    /// Fraction that ended in an incident (collision, pothole or off-road).
    pub incident_rate: f64,
    /// Wilson 95 % interval of the incident rate, low end.
    pub incident_rate_lo95: f64,
    /// Wilson 95 % interval of the incident rate, high end.
    pub incident_rate_hi95: f64,
    /// Fraction that ended in a collision.
    pub collision_rate: f64,
    /// Wilson 95 % interval of the collision rate, low end.
    pub collision_rate_lo95: f64,
    /// Wilson 95 % interval of the collision rate, high end.
    pub collision_rate_hi95: f64,
    /// Fraction that ended over a pothole.
    pub pothole_rate: f64,
    /// Fraction that ended on a curb.
    pub off_road_rate: f64,
    /// Fraction that timed out.
    pub timeout_rate: f64,
    /// Fraction that found no path.
    pub no_path_rate: f64,
    /// Mean over episodes of the max cross-track error [m].
    pub cross_track_error_max_mean_m: f64,
    /// 5th percentile over episodes of the max cross-track error [m].
    pub cross_track_error_max_p5_m: f64,
    /// 95th percentile over episodes of the max cross-track error [m].
    pub cross_track_error_max_p95_m: f64,
    /// Mean RMS cross-track error [m].
    pub cross_track_error_rms_mean_m: f64,
    /// Mean min clearance [m].
    pub min_clearance_mean_m: f64,
    /// Smallest min clearance [m].
    pub min_clearance_min_m: f64,
    /// Mean time to goal over reached episodes [s] (NaN when none).
    pub time_to_goal_mean_s: f64,
    /// Mean first-plan path length [m].
    pub path_length_mean_m: f64,
}

/// Wilson score interval for `k` successes of `n` at 95 % (z = 1.96).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.96f64;
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let den = 1.0 + z * z / n_f;
    let c = (p + z * z / (2.0 * n_f)) / den;
    let h = z * (p * (1.0 - p) / n_f + z * z / (4.0 * n_f * n_f)).sqrt() / den;
    ((c - h).max(0.0), (c + h).min(1.0))
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// The per world × radius summary of sorted rows (radii with no row are left out).
pub fn summarize(m: &Manifest, rows: &[EpisodeRow]) -> Vec<SummaryRow> {
    let mut groups: BTreeMap<(usize, usize), Vec<&EpisodeRow>> = BTreeMap::new();
    let wk = sort_key(m);
    for r in rows {
        if let Some(&w) = wk.get(&r.world) {
            groups.entry((w, r.radius_index)).or_default().push(r);
        }
    }
    groups
        .into_iter()
        .map(|((w, ri), g)| {
            let n = g.len();
            let count = |o: &str| g.iter().filter(|r| r.outcome == o).count();
            let rate = |k: usize| k as f64 / n as f64;
            let incidents = g.iter().filter(|r| r.is_incident()).count();
            let collisions = count("collision");
            let (ilo, ihi) = wilson(incidents, n);
            let (clo, chi) = wilson(collisions, n);
            let mut xmax: Vec<f64> = g.iter().map(|r| r.cross_track_error_max_m).collect();
            xmax.sort_by(f64::total_cmp);
            let clear: Vec<f64> = g
                .iter()
                .map(|r| r.min_clearance_m)
                .filter(|c| *c >= 0.0)
                .collect();
            SummaryRow {
                world: m.worlds[w].name.clone(),
                safety_radius_m: m.radii.get(ri).copied().unwrap_or(g[0].safety_radius_m),
                episodes: n,
                success_rate: rate(
                    g.iter()
                        .filter(|r| r.outcome == "reached" && r.incidents == 0)
                        .count(),
                ),
                incident_rate: rate(incidents),
                incident_rate_lo95: ilo,
                incident_rate_hi95: ihi,
                collision_rate: rate(collisions),
                collision_rate_lo95: clo,
                collision_rate_hi95: chi,
                pothole_rate: rate(count("pothole")),
                off_road_rate: rate(count("off_road")),
                timeout_rate: rate(count("timeout")),
                no_path_rate: rate(count("no_path")),
                cross_track_error_max_mean_m: mean(xmax.iter().copied()),
                cross_track_error_max_p5_m: percentile(&xmax, 0.05),
                cross_track_error_max_p95_m: percentile(&xmax, 0.95),
                cross_track_error_rms_mean_m: mean(g.iter().map(|r| r.cross_track_error_rms_m)),
                min_clearance_mean_m: mean(clear.iter().copied()),
                min_clearance_min_m: clear.iter().copied().fold(f64::NAN, f64::min),
                time_to_goal_mean_s: mean(g.iter().filter_map(|r| r.time_to_goal_s)),
                path_length_mean_m: mean(g.iter().map(|r| r.path_length_m)),
            }
        })
        .collect()
}

/// `summary.csv` text.
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).expect("serialising to memory");
    }
    if rows.is_empty() {
        return String::new();
    }
    String::from_utf8(w.into_inner().expect("flushing to memory")).expect("CSV is UTF-8")
}

/// A zero-incident radius: (radius [m], episodes there, 95 % upper bound on the rate).
pub type ZeroIncident = (f64, usize, f64);

/// Per world: the smallest radius from which on every studied radius had zero incidents,
/// with its episode count and the exact one-sided 95 % upper bound 1 − 0.05^(1/n) on the
/// incident rate at that radius.
pub fn zero_incident_radii(m: &Manifest, s: &[SummaryRow]) -> Vec<(String, Option<ZeroIncident>)> {
    m.worlds
        .iter()
        .map(|w| {
            let mine: Vec<&SummaryRow> = s.iter().filter(|r| r.world == w.name).collect();
            let mut best = None;
            for r in mine.iter().rev() {
                if r.incident_rate > 0.0 {
                    break;
                }
                best = Some((
                    r.safety_radius_m,
                    r.episodes,
                    1.0 - 0.05f64.powf(1.0 / r.episodes as f64),
                ));
            }
            (w.name.clone(), best)
        })
        .collect()
}

/// The printed table and zero-incident lines.
pub fn table(m: &Manifest, s: &[SummaryRow]) -> String {
    let mut t = format!(
        "{:<22} {:>6} {:>5} {:>8} {:>17} {:>7} {:>7} {:>7} {:>9} {:>9} {:>8} {:>8} {:>7}\n",
        "world",
        "r_s_m",
        "n",
        "success",
        "incidents [95%]",
        "collis",
        "pothole",
        "offroad",
        "xte_max",
        "xte_p95",
        "clr_mean",
        "clr_min",
        "ttg_s"
    );
    for r in s {
        t.push_str(&format!(
            "{:<22} {:>6.2} {:>5} {:>7.0}% {:>4.0}% [{:>3.0}–{:>3.0}%] {:>6.0}% {:>6.0}% {:>6.0}% {:>9.3} {:>9.3} {:>8.3} {:>8.3} {:>7.1}\n",
            r.world,
            r.safety_radius_m,
            r.episodes,
            r.success_rate * 100.0,
            r.incident_rate * 100.0,
            r.incident_rate_lo95 * 100.0,
            r.incident_rate_hi95 * 100.0,
            r.collision_rate * 100.0,
            r.pothole_rate * 100.0,
            r.off_road_rate * 100.0,
            r.cross_track_error_max_mean_m,
            r.cross_track_error_max_p95_m,
            r.min_clearance_mean_m,
            r.min_clearance_min_m,
            r.time_to_goal_mean_s
        ));
    }
    for (w, z) in zero_incident_radii(m, s) {
        match z {
            Some((r, n, ub)) => t.push_str(&format!(
                "{w}: zero incidents from r_s = {r:.2} m on ({n} episodes at that radius; incident rate < {:.1} % at 95 % confidence)\n",
                ub * 100.0
            )),
            None => t.push_str(&format!(
                "{w}: incidents at the largest radius studied; no zero-incident radius\n"
            )),
        }
    }
    t
}

/// What a merge did.
#[derive(Debug, Clone)]
pub struct MergeReport {
    /// Rows written.
    pub rows: usize,
    /// Episodes of the full set with no row in any input.
    pub missing: usize,
    /// The summary table.
    pub table: String,
}

/// Merges study directories (shards of one study, or partial copies) into `out`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport, StudyError> {
    let mut manifest: Option<Manifest> = None;
    let mut rows: Vec<EpisodeRow> = Vec::new();
    for d in dirs {
        let m = read_manifest(d)?.ok_or_else(|| {
            StudyError::Input(format!(
                "{}: no {MANIFEST}; not a study directory",
                d.display()
            ))
        })?;
        match &manifest {
            None => manifest = Some(m),
            Some(first) if !first.same_study(&m) => {
                return Err(StudyError::Input(format!(
                    "{}: a different study from {} (worlds, radii, seeds, planner or disturbance differ)",
                    d.display(),
                    dirs[0].display()
                )));
            }
            _ => {}
        }
        let (r, _) = csvio::read_episodes(&d.join(EPISODES))?;
        rows.extend(r);
    }
    let manifest = Manifest {
        shard: None,
        ..manifest.ok_or_else(|| StudyError::Input("merge: no input directory".into()))?
    };
    // duplicates must agree on their deterministic columns
    let mut by_key: HashMap<(String, usize, usize), EpisodeRow> = HashMap::new();
    for r in rows {
        match by_key.get(&r.key()) {
            Some(old) if old.deterministic() != r.deterministic() => {
                return Err(StudyError::Input(format!(
                    "episode {:?} appears twice with different results",
                    r.key()
                )));
            }
            Some(_) => {}
            None => {
                by_key.insert(r.key(), r);
            }
        }
    }
    let mut rows: Vec<EpisodeRow> = by_key.into_values().collect();
    sort_rows(&manifest, &mut rows);
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    write_manifest(out, &manifest)?;
    super::output::write_atomic(&out.join(EPISODES), &csvio::rows_text(&rows))?;
    let rows = finalize(out, &manifest, rows)?;
    let summary = summarize(&manifest, &rows);
    Ok(MergeReport {
        rows: rows.len(),
        missing: manifest.all_episodes().len() - rows.len(),
        table: table(&manifest, &summary),
    })
}
