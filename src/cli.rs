//! Argument helpers shared by the binary's commands: loading a world, resolving
//! `--planner`, `--safety-radius` and `--disturbance`.

use std::path::Path;

use crate::exit::BadInput;
use prrtc::planning::{PlannerSpec, Registry};
use prrtc::study::manifest::DisturbancePreset;
use prrtc::world::World;

/// Loads a world file.
pub fn load(path: &Path) -> anyhow::Result<World> {
    Ok(World::load(path)?)
}

/// Resolves `--planner NAME` through the planner registry.
pub fn planner_spec(name: &str) -> anyhow::Result<PlannerSpec> {
    planner_spec_for("--planner", name)
}

/// [`planner_spec`] for the option `flag` (e.g. `--planners`, which lists several).
pub fn planner_spec_for(flag: &str, name: &str) -> anyhow::Result<PlannerSpec> {
    Registry::builtin()
        .resolve(name)
        .map_err(|e| BadInput(format!("{flag}: {e}")).into())
}

/// `--safety-radius` (default: the world's): finite, at least half the ego width, at most
/// 1e7 m (`sim.safety_radius`'s bound in a world file).
pub fn safety_radius(world: &World, r: Option<f64>) -> anyhow::Result<f64> {
    let r = r.unwrap_or_else(|| world.safety_radius());
    let half = world.spec.ego.width / 2.0;
    let max = prrtc::study::manifest::MAX_COORD;
    if !r.is_finite() || r < half || r > max {
        return Err(BadInput(format!(
            "--safety-radius: must be a finite number of at least half the ego width ({half} m) and at most {max:e} m (the world's bound on r_s), got {}",
            prrtc::world::show_number(r)
        ))
        .into());
    }
    Ok(r)
}

/// `--disturbance PRESET`: world, none, light or heavy (the study's presets).
pub fn disturbance(name: &str) -> anyhow::Result<DisturbancePreset> {
    DisturbancePreset::from_name(name).ok_or_else(|| {
        BadInput(format!(
            "--disturbance: unknown preset {name:?}; expected world, none, light or heavy"
        ))
        .into()
    })
}

/// The world files of a directory argument (its `*.ron`, sorted), or why there are none to
/// check: a directory that cannot be listed, or one without a `*.ron` file (checking nothing
/// is not a success; `*.RON` and other spellings are named, since they are skipped).
pub fn dir_worlds(dir: &Path) -> Result<Vec<std::path::PathBuf>, String> {
    let files = prrtc::world::world_files(dir)
        .map_err(|e| format!("{}: cannot list: {e}", dir.display()))?;
    if !files.is_empty() {
        return Ok(files);
    }
    let other = std::fs::read_dir(dir)
        .map(|it| {
            it.filter_map(|e| e.ok())
                .filter(|e| {
                    e.path()
                        .extension()
                        .is_some_and(|x| x.eq_ignore_ascii_case("ron"))
                })
                .count()
        })
        .unwrap_or(0);
    Err(format!(
        "{}: no world files (*.ron) in this directory, nothing to check{}",
        dir.display(),
        if other > 0 {
            format!(
                " ({other} file(s) end in another spelling of .ron, e.g. .RON; world files must end in lower-case .ron)"
            )
        } else {
            String::new()
        }
    ))
}
