//! What a study is: its manifest (worlds with their content, radii, seeds, planner,
//! disturbance preset, shard), the episode set and seeds, and its errors.

use std::collections::HashMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::episode::mix;
use crate::io::atomic::OutputError;
use crate::io::csvio;
use crate::world::{Disturbances, World};

/// The largest safety radius [m]: the world's bound on every length and coordinate
/// (`sim.safety_radius` of a world file is refused above it too).
pub const MAX_COORD: f64 = 1.0e7;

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
    Output(#[from] OutputError),
    /// Plotting.
    #[error("plotting {path}: {msg}")]
    Plot {
        /// The file.
        path: String,
        /// What went wrong.
        msg: String,
    },
    /// I/O (exit code 3; the OS's reason is in the message, not also a source, so it is
    /// printed once).
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: String,
        /// Cause.
        cause: std::io::Error,
    },
}

impl StudyError {
    /// Whether it is an output or I/O failure (exit code 3) rather than bad input or a
    /// failed episode.
    pub fn is_output(&self) -> bool {
        matches!(
            self,
            StudyError::Io { .. }
                | StudyError::Output(_)
                | StudyError::Plot { .. }
                | StudyError::Csv(csvio::CsvError::Io { .. })
        )
    }
}

pub(super) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> StudyError + '_ {
    move |cause| StudyError::Io {
        path: path.display().to_string(),
        cause,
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

/// The most radii one study may have.
pub const MAX_RADII: usize = 10_000;

/// The smallest radius step [m]: radii are rounded to 1e-9 m, so a finer step would repeat
/// radii.
pub const MIN_RADIUS_STEP: f64 = 1e-9;

/// Parses `START:STOP:STEP` into the radii START, START+STEP, … ≤ STOP (rounded to 1e-9 m),
/// or one radius. Every radius must be finite and at most [`MAX_COORD`] (1e7 m, the
/// world's bound on r_s), STEP at least [`MIN_RADIUS_STEP`], and there may be at most
/// [`MAX_RADII`] radii; each limit has its own message.
pub fn parse_radii(s: &str) -> Result<Vec<f64>, StudyError> {
    let bad = |why: String| StudyError::Input(format!("--radius {s:?}: {why}"));
    let shape =
        || bad("expected START:STOP:STEP with STEP > 0 and STOP ≥ START, or one radius".into());
    let parts: Vec<f64> = s
        .split(':')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| shape())?;
    for v in &parts {
        if !v.is_finite() || v.abs() > MAX_COORD {
            return Err(bad(format!(
                "{} is not a finite number of magnitude at most {MAX_COORD:e} m (the world's bound on r_s)",
                crate::world::show_number(*v)
            )));
        }
    }
    match parts[..] {
        [r] => check_radii(&[r]).map(|()| vec![r]),
        [a, b, st] if st > 0.0 && b >= a => {
            if st < MIN_RADIUS_STEP {
                return Err(bad(format!(
                    "STEP {st} m is too small: at least {MIN_RADIUS_STEP:e} m (radii are rounded to 1e-9 m)"
                )));
            }
            let n = ((b - a) / st + 1e-9).floor() + 1.0;
            if n > MAX_RADII as f64 {
                return Err(bad(format!(
                    "gives {n:.0} radii, too many: at most {MAX_RADII} (use a larger STEP)"
                )));
            }
            let radii: Vec<f64> = (0..n as usize)
                .map(|i| ((a + i as f64 * st) * 1e9).round() / 1e9)
                .collect();
            check_radii(&radii)?;
            Ok(radii)
        }
        _ => Err(shape()),
    }
}

/// Checks a study's radii: at least one, at most [`MAX_RADII`], each finite and at most
/// [`MAX_COORD`] m, no radius twice.
pub fn check_radii(radii: &[f64]) -> Result<(), StudyError> {
    if radii.is_empty() {
        return Err(StudyError::Input("--radius: no radius".into()));
    }
    if radii.len() > MAX_RADII {
        return Err(StudyError::Input(format!(
            "--radius: {} radii, too many: at most {MAX_RADII}",
            radii.len()
        )));
    }
    if let Some(r) = radii.iter().find(|r| !r.is_finite() || r.abs() > MAX_COORD) {
        return Err(StudyError::Input(format!(
            "--radius: {} is not a finite number of magnitude at most {MAX_COORD:e} m (the world's bound on r_s)",
            crate::world::show_number(*r)
        )));
    }
    let mut sorted = radii.to_vec();
    sorted.sort_by(f64::total_cmp);
    if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
        return Err(StudyError::Input(format!(
            "--radius: {} m appears twice",
            w[0]
        )));
    }
    Ok(())
}

/// A slice `k` (1-based) of `n` of the episode set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
pub struct WorldEntry {
    /// World name (the episode key and seed source).
    pub name: String,
    /// The file it was loaded from.
    pub path: String,
    /// Ego width w [m], for the r_s = w/2 and r_s = w marks.
    pub ego_width: f64,
    /// [`world_hash`] of its content when the study began: an edited world is refused on
    /// resume.
    pub hash: String,
    /// The planner its episodes run (the `--planner` override or the world's own).
    pub planner: String,
    /// The world's wall-time budget per plan [ms] (`planner.max_time_ms`): when set, its
    /// rows depend on the machine and its load.
    pub max_time_ms: Option<f64>,
}

/// The `study.json` format this build writes (2: `episodes.csv` has `escape_plans`; 3: and
/// the lane metrics `wrong_lane_m`, `lane_offset_rms_m`, `steer_reversals_per_100m`,
/// `mean_speed_mps`; 4: `build`, `machine_dependent`, each world's `hash`, `planner` and
/// `max_time_ms`, percent-encoded names in `incident_list` / `replan_causes`; 5: the
/// `rerun` column, heading error at the rear-axle projection, errors of the row's own state).
pub const MANIFEST_VERSION: u32 = 5;

/// The build that writes a study: rows of another build may differ, so a study resumes and
/// merges only with the build that began it.
pub const BUILD: &str = concat!("prrtc ", env!("CARGO_PKG_VERSION"));

/// A world's content hash: FNV-1a (64 bit, hex) of its parsed content (`WorldSpec` as
/// JSON), so editing anything but comments and layout changes it. It detects accidents, not
/// a deliberate collision.
pub fn world_hash(world: &World) -> String {
    let json = serde_json::to_string(&world.spec).expect("a world serialises");
    format!("{:016x}", fnv1a(&json))
}

/// The most seeds per world × radius (`--seeds`).
pub const MAX_SEEDS: usize = 1_000_000;

/// The most episodes (worlds × radii × seeds) one study may have: the episode set, its keys
/// and the rows read back on resume (about 0.5 kB each) are held in memory, so a study of a
/// million episodes needs about 1 GB (and, at 0.1 s per episode, more than a day).
pub const MAX_EPISODES: usize = 1_000_000;

/// Checks a study's size: 1..=[`MAX_SEEDS`] seeds and at most [`MAX_EPISODES`] episodes,
/// each limit with its own message, before anything is allocated for the episode set.
pub fn check_size(worlds: usize, radii: usize, seeds: usize) -> Result<(), StudyError> {
    if seeds == 0 {
        return Err(StudyError::Input("--seeds: must be at least 1".into()));
    }
    if seeds > MAX_SEEDS {
        return Err(StudyError::Input(format!(
            "--seeds {seeds}: too many, at most {MAX_SEEDS} seeds per world and radius"
        )));
    }
    let episodes = worlds.saturating_mul(radii).saturating_mul(seeds);
    if episodes > MAX_EPISODES {
        return Err(StudyError::Input(format!(
            "{worlds} world(s) × {radii} radii × {seeds} seeds = {episodes} episodes, too many: a study has at most {MAX_EPISODES} episodes (split it into several studies)"
        )));
    }
    Ok(())
}

/// What a study directory holds (`study.json`): everything that fixes its episode set.
/// Unknown fields are refused (a hand-edited or foreign file is not silently half-read).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Format version.
    pub version: u32,
    /// The build that wrote it ([`BUILD`]).
    pub build: String,
    /// Whether some world sets a wall-time budget per plan (`planner.max_time_ms`): its rows
    /// then depend on the machine, its load and `--jobs`, and are not reproducible.
    pub machine_dependent: bool,
    /// Worlds in order.
    pub worlds: Vec<WorldEntry>,
    /// Radii in order [m].
    pub radii: Vec<f64>,
    /// Seeds per world × radius.
    pub seeds: usize,
    /// Planner for every world; `None`: each world's own.
    pub planner: Option<String>,
    /// Tracker for every world (`None`: Stanley + MPC).
    #[serde(default)]
    pub tracker: Option<String>,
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

    /// What differs between the study on disk (`self`) and the one asked for (`new`) that
    /// forbids resuming: everything but the world paths, `--seeds` (more or fewer seeds
    /// extend or shrink the set; episode seeds do not depend on it) and the derived
    /// `machine_dependent`. Empty: the same study.
    pub fn resume_conflicts(&self, new: &Manifest) -> Vec<String> {
        self.conflicts(new, ("this is", "asked for"))
    }

    /// [`Manifest::resume_conflicts`], `new`'s side named by `this` (its build) and `them`
    /// (every other value).
    fn conflicts(&self, new: &Manifest, (this, them): (&str, &str)) -> Vec<String> {
        let mut v = Vec::new();
        if self.build != new.build {
            v.push(format!(
                "it was written by {}, {this} {} (rows of another build may differ)",
                self.build, new.build
            ));
        }
        let names = |m: &Manifest| m.worlds.iter().map(|w| w.name.clone()).collect::<Vec<_>>();
        if names(self) != names(new) {
            v.push(format!(
                "its worlds are {:?}, {them} {:?}",
                names(self),
                names(new)
            ));
        } else {
            for (o, n) in self.worlds.iter().zip(&new.worlds) {
                if o.hash != n.hash {
                    v.push(format!(
                        "world {:?} changed since the study began (content hash {} then, {} now: {})",
                        o.name, o.hash, n.hash, n.path
                    ));
                }
                if o.planner != n.planner {
                    v.push(format!(
                        "world {:?} ran planner {}, {them} {}",
                        o.name, o.planner, n.planner
                    ));
                }
                if o.ego_width != n.ego_width || o.max_time_ms != n.max_time_ms {
                    v.push(format!(
                        "world {:?}: ego width or max_time_ms differ",
                        o.name
                    ));
                }
            }
        }
        if self.radii != new.radii {
            v.push(format!(
                "its radii are {:?}, {them} {:?}",
                self.radii, new.radii
            ));
        }
        if self.planner != new.planner {
            v.push(format!(
                "its --planner is {}, {them} {}",
                self.planner.as_deref().unwrap_or("(each world's)"),
                new.planner.as_deref().unwrap_or("(each world's)")
            ));
        }
        if self.tracker != new.tracker {
            v.push(format!(
                "its tracker is {}, {them} {}",
                self.tracker.as_deref().unwrap_or("stanley+mpc"),
                new.tracker.as_deref().unwrap_or("stanley+mpc")
            ));
        }
        if self.disturbance != new.disturbance {
            v.push(format!(
                "its --disturbance is {}, {them} {}",
                self.disturbance.name(),
                new.disturbance.name()
            ));
        }
        if self.shard != new.shard {
            let f = |s: Option<Shard>| s.map_or("none".to_string(), |s| format!("{}/{}", s.k, s.n));
            v.push(format!(
                "its --shard is {}, {them} {}",
                f(self.shard),
                f(new.shard)
            ));
        }
        v
    }

    /// The position of an episode in the full ordered set (world, radius, seed).
    pub fn index(&self, (w, r, s): (usize, usize, usize)) -> usize {
        (w * self.radii.len() + r) * self.seeds + s
    }

    /// What differs between two studies, shards aside (for merge's refusal), each item as
    /// resume names it, `other` being "the other".
    pub(super) fn study_differences(&self, other: &Manifest) -> String {
        let mut v = self
            .without_shard()
            .conflicts(&other.without_shard(), ("the other is", "the other's"));
        if self.seeds != other.seeds {
            v.push(format!(
                "its seeds are {}, the other's {}",
                self.seeds, other.seeds
            ));
        }
        if v.is_empty() {
            v.push("their study.json differ".into());
        }
        v.join("; ")
    }

    /// Whether two manifests are the same study, shards aside.
    pub(super) fn same_study(&self, other: &Manifest) -> bool {
        self.without_shard() == other.without_shard()
    }

    fn without_shard(&self) -> Manifest {
        Manifest {
            shard: None,
            ..self.clone()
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

/// Each world's index in the manifest, by name.
pub(super) fn sort_key(m: &Manifest) -> HashMap<String, usize> {
    m.worlds
        .iter()
        .enumerate()
        .map(|(i, w)| (w.name.clone(), i))
        .collect()
}
