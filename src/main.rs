//! The `prrtc` command line: parses arguments, calls the library, maps errors to exit codes
//! (0 success, 1 a failed plan or episode, 2 bad input).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use prrtc::planning::{self, PlanStatus, Problem};
use prrtc::world::{PlannerKind, World};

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
    /// Draw a world (roads, curbs, obstacles with outline points, start, destination).
    Render {
        /// World file.
        world: PathBuf,
        /// Output SVG file.
        #[arg(short, long, default_value = "scene.svg")]
        output: PathBuf,
    },
    /// Plan once in the world as sensed from the start and draw the plan.
    Plan {
        /// World file.
        world: PathBuf,
        /// Planner: rrt, prrt, rrt-connect or prrtc.
        #[arg(long, default_value = "prrtc")]
        planner: String,
        /// Random seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Safety radius r_s from the ego centre line [m] (default: the world's, else the ego width).
        #[arg(long)]
        safety_radius: Option<f64>,
        /// Output SVG of the plan.
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Print the result as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Run a closed-loop episode: plan, track with Stanley + MPC, simulate with rapier.
    Run {
        /// World file.
        world: PathBuf,
        /// Planner (default: the world's, prrtc unless it says otherwise).
        #[arg(long)]
        planner: Option<String>,
        /// Seed for the planner and disturbances (default: the world's).
        #[arg(long)]
        seed: Option<u64>,
        /// Safety radius r_s from the ego centre line [m] (default: the world's, else the ego width).
        #[arg(long)]
        safety_radius: Option<f64>,
        /// Write summary.json, trajectory.csv, scene.svg and replay.html (an animated,
        /// self-contained replay page) into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
        /// Evaluate the world's `expect` section; exit 1 when one fails.
        #[arg(long)]
        check: bool,
    },
    /// Regenerate the paper-style figures (Figs. 4-7) deterministically from the shipped worlds.
    Figures {
        /// Output directory.
        #[arg(long, default_value = "docs/figures")]
        out: PathBuf,
        /// Directory holding the shipped world files.
        #[arg(long, default_value = "worlds")]
        worlds: PathBuf,
    },
    /// Compare planners over seeds 0..N-1 (the paper's iteration table).
    Compare {
        /// World file.
        world: PathBuf,
        /// Runs per planner.
        #[arg(long, default_value_t = 100)]
        runs: usize,
        /// Comma-separated planners.
        #[arg(long, default_value = "rrt,prrt,rrt-connect,prrtc")]
        planners: String,
        /// Print the table as JSON.
        #[arg(long)]
        json: bool,
    },
}

/// An input problem: exit code 2.
#[derive(Debug)]
struct BadInput(String);

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.cmd {
        Cmd::Check { worlds } => return check(&worlds),
        Cmd::Render { world, output } => render(&world, &output),
        Cmd::Plan {
            world,
            planner,
            seed,
            safety_radius,
            output,
            json,
        } => plan(
            &world,
            &planner,
            seed,
            safety_radius,
            output.as_deref(),
            json,
        ),
        Cmd::Figures { out, worlds } => figures(&worlds, &out),
        Cmd::Compare {
            world,
            runs,
            planners,
            json,
        } => compare(&world, runs, &planners, json),
        Cmd::Run {
            world,
            planner,
            seed,
            safety_radius,
            out,
            json,
            check,
        } => run(
            &world,
            planner.as_deref(),
            seed,
            safety_radius,
            out.as_deref(),
            json,
            check,
        ),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            if e.downcast_ref::<BadInput>().is_some()
                || e.downcast_ref::<prrtc::world::WorldError>().is_some()
            {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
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

fn load(path: &Path) -> anyhow::Result<World> {
    Ok(World::load(path)?)
}

fn planner_kind(name: &str) -> anyhow::Result<PlannerKind> {
    PlannerKind::from_name(name).ok_or_else(|| {
        BadInput(format!(
            "--planner: unknown planner {name:?}; expected one of rrt, prrt, rrt-connect, prrtc"
        ))
        .into()
    })
}

fn safety_radius(world: &World, r: Option<f64>) -> anyhow::Result<f64> {
    let r = r.unwrap_or_else(|| world.safety_radius());
    let half = world.spec.ego.width / 2.0;
    if !r.is_finite() || r < half {
        return Err(BadInput(format!(
            "--safety-radius: must be a finite number of at least half the ego width ({half} m), got {r}"
        ))
        .into());
    }
    Ok(r)
}

fn render(world: &Path, output: &Path) -> anyhow::Result<ExitCode> {
    let w = load(world)?;
    let scene = prrtc::render::Scene::new(&w);
    scene
        .write(output)
        .with_context(|| format!("writing {}", output.display()))?;
    println!("wrote {}", output.display());
    Ok(ExitCode::SUCCESS)
}

fn plan(
    world: &Path,
    planner: &str,
    seed: u64,
    r: Option<f64>,
    output: Option<&Path>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    let w = load(world)?;
    let kind = planner_kind(planner)?;
    let mut problem = Problem::at_start(&w);
    problem.safety_radius = safety_radius(&w, r)?;
    let sol = planning::plan(kind, &problem, seed);
    if let Some(out) = output {
        let title = format!(
            "{} — {} (seed {seed}): {}",
            w.name,
            kind.name(),
            sol.status.name()
        );
        prrtc::study::figures::plan_scene(&w, &sol, &title)
            .write(out)
            .with_context(|| format!("writing {}", out.display()))?;
    }
    let length = sol.path_length();
    if json {
        let v = serde_json::json!({
            "planner": kind.name(),
            "status": sol.status.name(),
            "iterations": sol.stats.iterations,
            "planning_time_ms": sol.stats.wall_time_s * 1000.0,
            "path_length_m": length,
            "smoothing_fallbacks": sol.stats.smoothing_fallbacks,
            "tree_sizes": sol.stats.tree_sizes,
            "hindering_obstacles": sol.trace.hindering,
            "path": sol.smoothed.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "{} {}: {} — {} iterations, {:.3} ms, path {:.2} m, {} trees{}",
            w.name,
            kind.name(),
            sol.status.name(),
            sol.stats.iterations,
            sol.stats.wall_time_s * 1000.0,
            length,
            sol.trees.len(),
            output
                .map(|o| format!(", picture {}", o.display()))
                .unwrap_or_default()
        );
    }
    Ok(if sol.status == PlanStatus::Solved {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn figures(worlds: &Path, out: &Path) -> anyhow::Result<ExitCode> {
    let figs = prrtc::study::figures::write_all(worlds, out)?;
    for f in &figs {
        println!("wrote {}\n    {}", out.join(&f.file).display(), f.caption);
    }
    Ok(ExitCode::SUCCESS)
}

fn compare(world: &Path, runs: usize, planners: &str, json: bool) -> anyhow::Result<ExitCode> {
    let w = load(world)?;
    let kinds = planners
        .split(',')
        .map(|s| planner_kind(s.trim()))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let problem = Problem::at_start(&w);
    let c = prrtc::study::compare::compare(&w, &problem, &kinds, runs);
    if json {
        println!("{}", serde_json::to_string_pretty(&c)?);
    } else {
        print!("{}", c.table());
    }
    Ok(ExitCode::SUCCESS)
}

fn run(
    world: &Path,
    planner: Option<&str>,
    seed: Option<u64>,
    r: Option<f64>,
    out: Option<&Path>,
    json: bool,
    check: bool,
) -> anyhow::Result<ExitCode> {
    use prrtc::study::episode::{self, EpisodeConfig, Outcome};
    let w = load(world)?;
    let mut cfg = EpisodeConfig::from_world(&w);
    if let Some(p) = planner {
        cfg.planner = planner_kind(p)?;
    }
    if let Some(s) = seed {
        cfg.seed = s;
    }
    cfg.safety_radius = safety_radius(&w, r)?;
    let res = episode::run_episode(&w, &cfg);
    if let Some(dir) = out {
        prrtc::study::output::write_episode(dir, &w, &res)?;
        prrtc::study::replay::write_replay(dir, &w, &res)?;
    }
    let s = &res.summary;
    if json {
        println!("{}", serde_json::to_string_pretty(s)?);
    } else {
        println!(
            "{} {} seed {} r_s {:.2} m: {} in {:.1} s — {} replans, {} iterations, cross-track max {:.2} m rms {:.2} m, min clearance {:.2} m, {} incidents{}",
            s.world,
            s.planner,
            s.seed,
            s.safety_radius_m,
            s.outcome.name(),
            s.time_to_goal_s.unwrap_or(s.sim_time_s),
            s.replans,
            s.planning_iterations,
            s.cross_track_error_max_m,
            s.cross_track_error_rms_m,
            s.min_clearance_m,
            s.collisions.len(),
            out.map(|d| format!(", outputs in {}", d.display()))
                .unwrap_or_default()
        );
    }
    let mut ok = s.outcome == Outcome::Reached && s.collisions.is_empty();
    if check {
        let results = episode::check_expectations(&w, s);
        if results.is_empty() {
            println!(
                "check: {} has no expect section; nothing to check",
                world.display()
            );
        }
        ok = true;
        for e in &results {
            println!(
                "{}  {:<40} measured {}",
                if e.pass { "PASS" } else { "FAIL" },
                e.expectation,
                e.measured
            );
            ok &= e.pass;
        }
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
