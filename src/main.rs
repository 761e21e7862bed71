//! The `prrtc` command line: parses arguments, calls the library, maps errors to exit codes
//! (0 success, 1 a failed plan or episode, 2 bad input).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use prrtc::world::World;

#[derive(Parser)]
#[command(
    version,
    about = "Online motion planning simulator: pRRT-Connect with intermediate goals, Stanley + MPC, rapier2d"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Load and validate world files; one line per world.
    Check {
        /// World files (RON).
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Check { worlds } => check(&worlds),
    }
}

fn check(paths: &[PathBuf]) -> ExitCode {
    let mut ok = true;
    for p in paths {
        match World::load(p) {
            Ok(w) => println!(
                "ok  {}: {} obstacles, {} moving",
                p.display(),
                w.spec.obstacles.len(),
                w.moving_count()
            ),
            Err(e) => {
                ok = false;
                println!("error  {e}");
            }
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(2)
    }
}
