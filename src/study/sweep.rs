//! Safety-radius studies: every world × radius × seed as a closed-loop episode, in parallel,
//! appended to `episodes.csv` as they finish, resumable, shardable, and summarised into
//! `summary.csv`, `safety_radius.svg` / `.png` and a printed table.
//!
//! The episode set is ordered world, radius, seed; episode `i` of that order belongs to shard
//! `(i mod N) + 1` of `N`. Its seed is `mix(mix(fnv1a(world name), radius index), seed index)`,
//! so a row depends only on (world, planner, disturbance, radius, seed index), never on the
//! thread count, the order of completion or the shard.

use std::collections::HashSet;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use rayon::prelude::*;

use super::manifest::{
    BUILD, DisturbancePreset, MANIFEST_VERSION, Manifest, Shard, StudyError, WorldEntry,
    check_radii, check_size, episode_seed, io_err, world_hash,
};
use super::store::{
    EPISODES, MANIFEST, csv_input, finalize, read_checked, read_manifest, write_manifest,
};
use super::summary::{SummaryRow, summarize, table};
use crate::episode::{EpisodeConfig, TrackerSpec, run_episode};
use crate::io::csvio::{self, Appender, EpisodeRow};
use crate::planning::PlannerSpec;
use crate::world::World;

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
    /// Tracker override (`None`: Stanley + MPC).
    pub tracker: Option<TrackerSpec>,
    /// Disturbance preset.
    pub disturbance: DisturbancePreset,
    /// Worker threads (0 = all cores; capped by [`effective_jobs`]).
    pub jobs: usize,
    /// Slice to run.
    pub shard: Option<Shard>,
    /// Output directory.
    pub out: PathBuf,
    /// Where progress goes (`None`: nowhere).
    pub progress: Option<ProgressSink>,
    /// Stop after this many new episodes (for tests of interrupted runs).
    pub max_new_episodes: Option<usize>,
}

impl StudyOptions {
    /// A study of `worlds` × `radii` [m] × `seeds` into `out`: each world's own planner,
    /// Stanley + MPC, each world's own disturbances, all cores, no shard, no progress output.
    pub fn new(worlds: Vec<PathBuf>, radii: Vec<f64>, seeds: usize, out: PathBuf) -> Self {
        StudyOptions {
            worlds,
            radii,
            seeds,
            planner: None,
            tracker: None,
            disturbance: DisturbancePreset::World,
            jobs: 0,
            shard: None,
            out,
            progress: None,
            max_new_episodes: None,
        }
    }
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
    /// Worker threads used ([`effective_jobs`]).
    pub jobs: usize,
    /// Whether results depend on the machine (a world sets `planner.max_time_ms`).
    pub machine_dependent: bool,
    /// Wall time of the new episodes [s].
    pub wall_s: f64,
    /// The summary table.
    pub summary: Vec<SummaryRow>,
    /// Printed table.
    pub table: String,
}

/// Threads per available core at most (episodes are CPU-bound; more threads do not help).
pub const JOBS_PER_CORE: usize = 4;

/// The worker threads a study uses for `requested` (0 = all cores) and `episodes` to run:
/// at most the episodes, at most [`JOBS_PER_CORE`] × the available cores, at least 1.
pub fn effective_jobs(requested: usize, episodes: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let want = if requested == 0 { cores } else { requested };
    want.min(cores * JOBS_PER_CORE).min(episodes).max(1)
}

impl StudyReport {
    /// The line printed after the table: what was on disk, what ran, where the outputs are.
    pub fn closing_line(&self, out: &std::path::Path) -> String {
        format!(
            "{}: {} already on disk, {} run in {:.1} s{}; outputs in {}\n",
            crate::io::text::count(self.total, "episode", "episodes"),
            self.skipped,
            self.ran,
            self.wall_s,
            if self.ran > 0 {
                format!(
                    " ({:.1} ms wall per episode, {} thread(s))",
                    self.wall_s * 1000.0 / self.ran as f64,
                    self.jobs
                )
            } else {
                String::new()
            },
            out.display()
        )
    }
}

/// What a running study reports, through [`StudyOptions::progress`].
#[derive(Debug, Clone, PartialEq)]
pub enum StudyProgress {
    /// A line of information (what is on disk, what will run, a dropped partial row).
    Note(String),
    /// Episodes are about to run.
    Started {
        /// Episodes to run now.
        total: usize,
    },
    /// One more episode finished (from any worker thread).
    Episode {
        /// Finished so far.
        done: usize,
        /// Episodes to run now.
        total: usize,
    },
    /// Every episode of this run finished.
    Finished,
}

/// A receiver of a study's progress; the binary draws a bar, the library prints nothing.
#[derive(Clone)]
pub struct ProgressSink(pub Arc<dyn Fn(&StudyProgress) + Send + Sync>);

impl std::fmt::Debug for ProgressSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ProgressSink")
    }
}

impl ProgressSink {
    pub(crate) fn send(sink: &Option<ProgressSink>, p: StudyProgress) {
        if let Some(s) = sink {
            (s.0)(&p);
        }
    }
}

/// Runs (or resumes) a study and rebuilds its summary, plot and table.
pub fn run_study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    check_radii(&opts.radii)?;
    check_size(opts.worlds.len(), opts.radii.len(), opts.seeds)?;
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
        let hash = world_hash(&w);
        opts.disturbance.apply(&mut w);
        let planner = match &opts.planner {
            Some(k) => k.name().to_string(),
            None => PlannerSpec::from(w.spec.planner.algorithm)
                .name()
                .to_string(),
        };
        entries.push(WorldEntry {
            name: w.name.clone(),
            path: p.display().to_string(),
            ego_width: w.spec.ego.width,
            hash,
            planner,
            max_time_ms: w.spec.planner.max_time_ms,
        });
        worlds.push(w);
    }
    let manifest = Manifest {
        version: MANIFEST_VERSION,
        build: BUILD.to_string(),
        machine_dependent: entries.iter().any(|e| e.max_time_ms.is_some()),
        worlds: entries,
        radii: opts.radii.clone(),
        seeds: opts.seeds,
        planner: opts.planner.as_ref().map(|k| k.name().to_string()),
        tracker: opts.tracker.as_ref().map(|t| t.name().to_string()),
        disturbance: opts.disturbance,
        shard: opts.shard,
    };
    if opts.out.symlink_metadata().is_ok() && !opts.out.is_dir() {
        // as `run --out` says it (create_dir_all's "File exists" names no reason)
        return Err(io_err(&opts.out)(std::io::Error::other(
            "exists and is not a directory",
        )));
    }
    std::fs::create_dir_all(&opts.out).map_err(io_err(&opts.out))?;
    let csv_path = opts.out.join(EPISODES);
    match read_manifest(&opts.out)? {
        Some(old) => {
            let why = old.resume_conflicts(&manifest);
            if !why.is_empty() {
                return Err(StudyError::Input(format!(
                    "{} holds a different study: {}; rerun with the same arguments and worlds to resume, or choose another --out",
                    opts.out.display(),
                    why.join("; ")
                )));
            }
        }
        None => {
            // a header alone (or nothing) is harmless; rows, or a file that does not
            // parse, cannot be trusted
            let has_rows = csvio::regular_or_absent(&csv_path).map_err(csv_input)?
                && csvio::read_episodes(&csv_path).map_or(true, |(r, _)| !r.is_empty());
            if has_rows {
                return Err(StudyError::Input(format!(
                    "{} exists but {} does not: its rows cannot be verified to belong to this study; \
                     move episodes.csv away (or restore study.json) and rerun",
                    csv_path.display(),
                    opts.out.join(MANIFEST).display()
                )));
            }
            // anything else there is the user's (a summary.csv of theirs would be replaced)
            if let Some(name) = super::merge::foreign_entry(&opts.out, &[EPISODES])? {
                return Err(StudyError::Input(format!(
                    "--out {}: is not empty ({name:?} …) and holds no {MANIFEST}; a study writes only into a new or \
                     empty directory or one of the same study (to resume it); choose another --out",
                    opts.out.display()
                )));
            }
        }
    }
    write_manifest(&opts.out, &manifest)?;
    let mut notes = Vec::new();
    let existing = read_checked(&opts.out, &manifest, &mut notes)?;
    for n in notes {
        ProgressSink::send(&opts.progress, StudyProgress::Note(n));
    }
    let done: HashSet<(String, usize, usize)> = existing.rows.iter().map(|r| r.key()).collect();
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
    let jobs = effective_jobs(opts.jobs, todo.len());
    {
        let note = format!(
            "{} ({} × {} × {}{}), {on_disk} on disk, {} to run on {jobs} thread(s)",
            crate::io::text::count(set.len(), "episode", "episodes"),
            crate::io::text::count(manifest.worlds.len(), "world", "worlds"),
            crate::io::text::count(manifest.radii.len(), "radius", "radii"),
            crate::io::text::count(manifest.seeds, "seed", "seeds"),
            opts.shard
                .map(|s| format!(", shard {}/{}", s.k, s.n))
                .unwrap_or_default(),
            todo.len()
        );
        ProgressSink::send(&opts.progress, StudyProgress::Note(note));
        if set.is_empty()
            && let Some(s) = opts.shard
        {
            ProgressSink::send(
                &opts.progress,
                StudyProgress::Note(format!(
                    "shard {}/{} holds no episodes (the study has {}); nothing to run",
                    s.k,
                    s.n,
                    manifest.all_episodes().len()
                )),
            );
        }
        if manifest.machine_dependent {
            ProgressSink::send(
                &opts.progress,
                StudyProgress::Note(
                    "a world sets planner.max_time_ms: results depend on the machine, its load and --jobs (study.json: machine_dependent)".into(),
                ),
            );
        }
    }
    let appender = Mutex::new(Appender::open(&csv_path).map_err(csv_input)?);
    let total = todo.len();
    let finished = AtomicUsize::new(0);
    ProgressSink::send(&opts.progress, StudyProgress::Started { total });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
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
            if let Some(t) = &opts.tracker {
                cfg.tracker = t.clone();
            }
            cfg.safety_radius = manifest.radii[ri];
            cfg.seed = episode_seed(&w.name, ri, si);
            let res = run_episode(w, &cfg);
            let mut row = EpisodeRow::from_summary(&res.summary, ri, si, dist);
            row.rerun = super::command::rerun_command(&manifest.worlds[wi].path, &row);
            appender
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .append(&row)?;
            let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
            ProgressSink::send(&opts.progress, StudyProgress::Episode { done, total });
            Ok::<(), StudyError>(())
        })
    })?;
    ProgressSink::send(&opts.progress, StudyProgress::Finished);
    let wall_s = start.elapsed().as_secs_f64();
    drop(appender);
    let checked = read_checked(&opts.out, &manifest, &mut Vec::new())?;
    let rows = finalize(&opts.out, &manifest, checked)?;
    let summary = summarize(&manifest, &rows);
    Ok(StudyReport {
        total: set.len(),
        skipped: on_disk,
        ran: todo.len(),
        jobs,
        machine_dependent: manifest.machine_dependent,
        wall_s,
        table: table(&manifest, &summary),
        summary,
    })
}

pub use super::merge::{MergeReport, merge};
pub use super::store::sort_rows;
