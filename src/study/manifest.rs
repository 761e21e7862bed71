//! What a study is: its manifest (worlds with their content, radii, seeds, planner,
//! disturbance preset, shard), the episode set and seeds, and its errors.

use std::collections::HashMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::episode::mix;
use crate::io::atomic::OutputError;
use crate::io::csvio;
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
    Output(#[from] OutputError),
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

pub(super) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> StudyError + '_ {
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

/// The `study.json` format this build writes (2: `episodes.csv` has `escape_plans`; 3: and
/// the lane metrics `wrong_lane_m`, `lane_offset_rms_m`, `steer_reversals_per_100m`,
/// `mean_speed_mps`).
pub const MANIFEST_VERSION: u32 = 3;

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

    pub(super) fn same_study(&self, other: &Manifest) -> bool {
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

/// Each world's index in the manifest, by name.
pub(super) fn sort_key(m: &Manifest) -> HashMap<String, usize> {
    m.worlds
        .iter()
        .enumerate()
        .map(|(i, w)| (w.name.clone(), i))
        .collect()
}
