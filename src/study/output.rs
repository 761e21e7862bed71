//! Episode outputs: `summary.json`, `trajectory.csv`, `scene.svg`, each written atomically
//! (a temporary file in the same directory, then a rename).

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::episode::EpisodeResult;
use crate::geometry::P;
use crate::world::World;

/// Why outputs could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// I/O on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// JSON encoding.
    #[error("encoding summary.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let io = |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// The trajectory as CSV text, one row per tick, fixed 6-decimal formatting.
pub fn trajectory_csv(r: &EpisodeResult) -> String {
    let mut s =
        String::from("t,x,y,heading,speed,steer,cmd_speed,cmd_steer,cross_track_error,clearance\n");
    for t in &r.ticks {
        let clr = if t.clearance.is_finite() {
            t.clearance
        } else {
            -1.0
        };
        s.push_str(&format!(
            "{:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}\n",
            t.t,
            t.x,
            t.y,
            t.heading,
            t.speed,
            t.steer,
            t.cmd_speed,
            t.cmd_steer,
            t.cross_track_error,
            clr
        ));
    }
    s
}

/// The episode picture: world, trees and intermediate goals of the last plan, the planned
/// path, the driven trajectory coloured by speed, incidents marked.
pub fn scene(world: &World, r: &EpisodeResult) -> crate::render::Scene {
    let s = &r.summary;
    let title = format!(
        "{} — {} seed {} r_s {:.2} m: {}",
        s.world,
        s.planner,
        s.seed,
        s.safety_radius_m,
        s.outcome.name()
    );
    let mut sc = match &r.last_plan {
        Some(plan) => super::figures::plan_scene(world, plan, &title),
        None => {
            let mut sc = crate::render::Scene::new(world);
            sc.set_title(&title);
            sc
        }
    };
    for (k, refp) in r.references.iter().enumerate().rev().skip(1) {
        sc.path(
            refp,
            &format!("earlier plan {}", k + 1),
            "#b0bec5",
            0.1,
            true,
        );
    }
    let traj: Vec<(P, f64)> = r
        .ticks
        .iter()
        .map(|t| (P::new(t.x, t.y), t.speed))
        .collect();
    sc.trajectory(&traj, world.spec.ego.max_speed, "driven trajectory");
    let marks: Vec<(P, String)> = s
        .collisions
        .iter()
        .map(|i| {
            (
                P::new(i.x, i.y),
                format!("{:?} {} t={:.1}s", i.kind, i.obstacle, i.time),
            )
        })
        .collect();
    if !marks.is_empty() {
        sc.markers(&marks, "incidents", "#d50000");
    }
    sc
}

/// Writes the three files into `dir` (created if needed). All three are first written to
/// temporary files; only when every one is complete are they renamed into place, so a
/// failing run never leaves a mix of new and old results.
pub fn write_episode(dir: &Path, world: &World, r: &EpisodeResult) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let json = serde_json::to_string_pretty(&r.summary)?;
    let files: [(&str, Vec<u8>); 3] = [
        ("trajectory.csv", trajectory_csv(r).into_bytes()),
        ("scene.svg", scene(world, r).to_svg().into_bytes()),
        ("summary.json", format!("{json}\n").into_bytes()),
    ];
    let mut staged: Vec<(PathBuf, PathBuf)> = Vec::new();
    for (name, bytes) in &files {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        let res = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        if let Err(source) = res {
            let _ = std::fs::remove_file(&tmp);
            for (t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(OutputError::Io { path, source });
        }
        staged.push((tmp, path));
    }
    for (tmp, path) in staged {
        std::fs::rename(&tmp, &path).map_err(|source| OutputError::Io { path, source })?;
    }
    Ok(())
}
