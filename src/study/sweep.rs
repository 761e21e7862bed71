//! Safety-radius studies: every world × radius × seed as a closed-loop episode, in parallel,
//! appended to `episodes.csv` as they finish, resumable, shardable, and summarised into
//! `summary.csv`, `safety_radius.svg` / `.png` and a printed table.
//!
//! The episode set is ordered world, radius, seed; episode `i` of that order belongs to shard
//! `(i mod N) + 1` of `N`. Its seed is `mix(mix(fnv1a(world name), radius index), seed index)`,
//! so a row depends only on (world, planner, disturbance, radius, seed index), never on the
//! thread count, the order of completion or the shard.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use rayon::prelude::*;

use super::manifest::{
    DisturbancePreset, MANIFEST_VERSION, Manifest, Shard, StudyError, WorldEntry, episode_seed,
    io_err, sort_key,
};
use super::summary::{SummaryRow, summarize, summary_csv, table};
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
    /// Worker threads (0 = all cores).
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
    crate::io::atomic::write_atomic(&dir.join(MANIFEST), format!("{json}\n").as_bytes())?;
    Ok(())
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
    fn send(sink: &Option<ProgressSink>, p: StudyProgress) {
        if let Some(s) = sink {
            (s.0)(&p);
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
        version: MANIFEST_VERSION,
        worlds: entries,
        radii: opts.radii.clone(),
        seeds: opts.seeds,
        planner: opts.planner.as_ref().map(|k| k.name().to_string()),
        tracker: opts.tracker.as_ref().map(|t| t.name().to_string()),
        disturbance: opts.disturbance,
        shard: opts.shard,
    };
    std::fs::create_dir_all(&opts.out).map_err(io_err(&opts.out))?;
    if let Some(old) = read_manifest(&opts.out)? {
        if old.version != MANIFEST_VERSION {
            return Err(StudyError::Input(format!(
                "{} holds a study in format {} (this prrtc writes format {MANIFEST_VERSION}); \
                 rerun it into another --out",
                opts.out.display(),
                old.version
            )));
        }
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
    if cut > 0 {
        ProgressSink::send(
            &opts.progress,
            StudyProgress::Note(format!(
                "dropped an incomplete last row ({cut} bytes) of {}",
                csv_path.display()
            )),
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
    {
        let note = format!(
            "{} episodes ({} worlds × {} radii × {} seeds{}), {on_disk} on disk, {} to run",
            set.len(),
            manifest.worlds.len(),
            manifest.radii.len(),
            manifest.seeds,
            opts.shard
                .map(|s| format!(", shard {}/{}", s.k, s.n))
                .unwrap_or_default(),
            todo.len()
        );
        ProgressSink::send(&opts.progress, StudyProgress::Note(note));
    }
    let appender = Mutex::new(Appender::open(&csv_path)?);
    let total = todo.len();
    let finished = AtomicUsize::new(0);
    ProgressSink::send(&opts.progress, StudyProgress::Started { total });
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
            if let Some(t) = &opts.tracker {
                cfg.tracker = t.clone();
            }
            cfg.safety_radius = manifest.radii[ri];
            cfg.seed = episode_seed(&w.name, ri, si);
            let res = run_episode(w, &cfg);
            let row = EpisodeRow::from_summary(&res.summary, ri, si, dist);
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
        crate::io::atomic::write_atomic(&dir.join(EPISODES), &csvio::rows_text(&kept))?;
    }
    let summary = summarize(m, &kept);
    crate::io::atomic::write_atomic(&dir.join("summary.csv"), summary_csv(&summary).as_bytes())?;
    super::plot::safety_radius_plot(dir, m, &summary)?;
    Ok(kept)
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
    crate::io::atomic::write_atomic(&out.join(EPISODES), &csvio::rows_text(&rows))?;
    let rows = finalize(out, &manifest, rows)?;
    let summary = summarize(&manifest, &rows);
    Ok(MergeReport {
        rows: rows.len(),
        missing: manifest.all_episodes().len() - rows.len(),
        table: table(&manifest, &summary),
    })
}
