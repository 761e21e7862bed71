//! `prrtc import commonroad SCENARIO.xml [-o world.ron] [--planning-problem ID]`: the CLI
//! glue of `prrtc::import` (docs/commonroad.md).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Subcommand;
use prrtc::import::commonroad::{Options, import_file};
use prrtc::io::text::count;

use crate::exit::{BadInput, EXIT_CODES};

/// The formats `prrtc import` reads.
#[derive(Subcommand)]
pub enum ImportCmd {
    /// Import a CommonRoad XML scenario (format 2020a): lanelets become lanes and road
    /// pieces, obstacles vehicles and blocks (dynamic ones replay their trajectories), the
    /// planning problem the start (rear axle) and destination. The world is checked by
    /// loading it before it is written.
    #[command(after_help = EXIT_CODES)]
    Commonroad {
        /// CommonRoad scenario (XML).
        scenario: PathBuf,
        /// Output world (RON); default: the scenario's name with `.ron`, in the current
        /// directory.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// The planning problem to import (its id); default: the first.
        #[arg(long, value_name = "ID")]
        planning_problem: Option<String>,
        /// The source scenario's licence, for the header comment (default: the file's
        /// `SPDX-License-Identifier:` comment, else "not stated in the file").
        #[arg(long)]
        licence: Option<String>,
    },
}

/// Runs `prrtc import ...`.
pub fn run(cmd: ImportCmd) -> anyhow::Result<ExitCode> {
    let ImportCmd::Commonroad {
        scenario,
        output,
        planning_problem,
        licence,
    } = cmd;
    let opts = Options {
        planning_problem,
        licence,
    };
    let output = output.unwrap_or_else(|| default_output(&scenario));
    if same_file(&scenario, &output) {
        return Err(BadInput(format!(
            "{}: the output is the scenario itself; pass another -o",
            output.display()
        ))
        .into());
    }
    prrtc::io::atomic::check_file_place(&output)
        .with_context(|| format!("cannot write the world to {}", output.display()))?;
    let imported = import_file(&scenario, &opts).map_err(|e| BadInput(e.to_string()))?;
    // an existing symlink at `output` is replaced by the world, like every prrtc output
    // (io::atomic renames over the path; the link's target is left alone)
    prrtc::io::atomic::write_atomic(&output, imported.ron.as_bytes())
        .with_context(|| format!("cannot write the world to {}", output.display()))?;
    for n in &imported.notes {
        eprintln!("note: {n}");
    }
    let w = &imported.world;
    println!(
        "{} -> {}: {}, {}, {}, {} ({} moving)",
        scenario.display(),
        output.display(),
        count(w.spec.roads.len(), "road piece", "road pieces"),
        count(w.curbs.len(), "curb", "curbs"),
        count(w.spec.lanes.len(), "lane", "lanes"),
        count(w.spec.obstacles.len(), "obstacle", "obstacles"),
        w.moving_count()
    );
    Ok(ExitCode::SUCCESS)
}

/// Whether `a` and `b` name one existing file (through links, `.` and `..`).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

fn default_output(scenario: &Path) -> PathBuf {
    let stem = scenario
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "world".into());
    PathBuf::from(format!("{}.ron", stem.trim_end_matches(".cr")))
}
