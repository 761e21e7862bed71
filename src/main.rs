//! The `prrtc` command line: parses arguments, calls the library, maps errors to exit codes
//! (see `exit`).

mod cli;
mod exit;
mod import_cmd;
mod progress;
mod run_cmd;

use cli::{disturbance, load, planner_spec, planner_spec_for, safety_radius};
use exit::{BadInput, EXIT_CODES, errln, out, outln, svg_name};
use prrtc::io::text::plain_name;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use prrtc::planning::{self, PlanStatus};
use prrtc::study::manifest::{self, StudyError};
use prrtc::study::sweep;
use prrtc::world::World;

#[derive(Parser)]
#[command(
    version,
    about = "Online motion planning simulator: pRRT-Connect with intermediate goals, Stanley + MPC, rapier2d",
    after_help = EXIT_CODES
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Load and validate world files; one line per world.
    #[command(after_help = EXIT_CODES)]
    Check {
        /// World files (RON), or directories whose `*.ron` files are checked.
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
    },
    /// Draw a world (roads, curbs, obstacles with outline points, start, destination).
    #[command(after_help = EXIT_CODES)]
    Render {
        /// World file.
        world: PathBuf,
        /// Output SVG file.
        #[arg(short, long, default_value = "scene.svg")]
        output: PathBuf,
    },
    /// Plan once in the world as sensed from the start and draw the plan.
    #[command(after_help = EXIT_CODES)]
    Plan {
        /// World file.
        world: PathBuf,
        /// Planner: rrt, prrt, rrt-connect, prrtc or hybrid-astar (default: the world's,
        /// prrtc unless it says otherwise, as for `run`).
        #[arg(long)]
        planner: Option<String>,
        /// Random seed (default: the world's `sim.seed`, 0 unless it says otherwise).
        #[arg(long)]
        seed: Option<u64>,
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
    /// With --check: evaluate the world's `expect` section, over several worlds and seeds
    /// (for CI), optionally as a JUnit XML report.
    #[command(after_help = EXIT_CODES)]
    Run {
        /// World file; with --check, several world files or directories (their `*.ron`).
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
        /// Planner (default: the world's, prrtc unless it says otherwise).
        #[arg(long)]
        planner: Option<String>,
        /// Episode seed for the planner and disturbances (default: the world's); a study's
        /// `seed` column is this seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Safety radius r_s from the ego centre line [m] (default: the world's, else the ego width).
        #[arg(long)]
        safety_radius: Option<f64>,
        /// Disturbance preset: world (as the world sets them), none, light or heavy (the
        /// study's presets).
        #[arg(long, default_value = "world")]
        disturbance: String,
        /// Write summary.json, trajectory.csv, path.csv, plans.csv, scene.svg and
        /// replay.html (an animated, self-contained replay page) into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary as JSON (with several episodes: one document listing them).
        #[arg(long)]
        json: bool,
        /// Evaluate the world's `expect` section; exit 1 when one fails.
        #[arg(long)]
        check: bool,
        /// With --check: run episode seeds 0..N-1 of every world (instead of one seed).
        #[arg(long, value_name = "N")]
        seeds: Option<u64>,
        /// With --check: write a JUnit XML report, one test case per (world, seed).
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
    },
    /// Regenerate the paper-style figures (Figs. 4-7) deterministically from the shipped worlds.
    #[command(after_help = EXIT_CODES)]
    Figures {
        /// Output directory.
        #[arg(long, default_value = "docs/figures")]
        out: PathBuf,
        /// Directory holding the shipped world files.
        #[arg(long, default_value = "worlds")]
        worlds: PathBuf,
    },
    /// Compare planners over seeds 0..N-1 (the paper's iteration table).
    #[command(after_help = EXIT_CODES)]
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
        /// Also write the runs as an OMPL benchmark log (for ompl_benchmark_statistics.py
        /// and Planner Arena).
        #[arg(long, value_name = "FILE")]
        ompl_log: Option<PathBuf>,
        /// Also write the distributions per planner (box plots of iterations, planning time
        /// and path length, with the mean's 95 % CI) as an SVG file.
        #[arg(long, value_name = "FILE.svg")]
        plot: Option<PathBuf>,
        /// Also drive each planner in closed loop over the same seeds and add success
        /// rate, time to goal, cross-track error and incidents.
        #[arg(long)]
        closed_loop: bool,
        /// Closed loop: disturbance preset world, none, light or heavy.
        #[arg(long, default_value = "world", requires = "closed_loop")]
        disturbance: String,
        /// Closed loop: worker threads (default: all cores); capped at the episodes and at
        /// 4 x the available cores.
        #[arg(long, default_value_t = 0, requires = "closed_loop")]
        jobs: usize,
    },
    /// Import a scenario of another format as a world (docs/commonroad.md).
    #[command(after_help = EXIT_CODES)]
    Import {
        #[command(subcommand)]
        cmd: import_cmd::ImportCmd,
    },
    /// Studies over many worlds, radii and seeds.
    #[command(after_help = EXIT_CODES)]
    Study {
        #[command(subcommand)]
        cmd: StudyCmd,
    },
}

#[derive(Subcommand)]
enum StudyCmd {
    /// Closed-loop episodes for every world x radius x seed: episodes.csv, summary.csv,
    /// safety_radius.svg/.png and a table; resumable and shardable.
    #[command(after_help = EXIT_CODES)]
    SafetyRadius {
        /// World files (RON).
        #[arg(required = true)]
        worlds: Vec<PathBuf>,
        /// Radii START:STOP:STEP (inclusive) or one radius [m].
        #[arg(long)]
        radius: String,
        /// Seeds per world and radius.
        #[arg(long)]
        seeds: usize,
        /// Planner for every world (default: each world's).
        #[arg(long)]
        planner: Option<String>,
        /// Disturbance preset: world (as each world sets them), none, light or heavy.
        #[arg(long, default_value = "world")]
        disturbance: String,
        /// Worker threads (default: all cores); capped at the episodes to run and at 4 x the
        /// available cores (more threads do not help CPU-bound episodes).
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// Run only the K-th of N slices of the episode set (K = 1..N); a slice beyond the
        /// episode count is empty (exit 0, nothing run).
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Output directory (rerunning the same command there resumes).
        #[arg(long)]
        out: PathBuf,
        /// No progress output.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Rerun one row of a study exactly as the study ran it and compare every
    /// deterministic column (exit 1 when one differs).
    #[command(after_help = EXIT_CODES)]
    Rerun {
        /// Study directory.
        dir: PathBuf,
        /// Row of episodes.csv, 1 = the first line after the header.
        row: usize,
        /// Also write the episode's outputs (as `run --out`) into this directory.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Merge study directories (shards) into one.
    #[command(after_help = EXIT_CODES)]
    Merge {
        /// Study directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory: new, empty, or holding the same study (its rows are merged too).
        #[arg(long)]
        out: PathBuf,
    },
}

fn main() -> ExitCode {
    exit::die_quietly_on_broken_pipe();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => return exit::clap_exit(e),
    };
    let result = match cli.cmd {
        Cmd::Check { worlds } => check(&worlds),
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
            planner.as_deref(),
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
            ompl_log,
            plot,
            closed_loop,
            disturbance,
            jobs,
        } => compare(
            &world,
            runs,
            &planners,
            json,
            (ompl_log.as_deref(), plot.as_deref()),
            closed_loop.then_some((disturbance.as_str(), jobs)),
        ),
        Cmd::Study { cmd } => study(cmd),
        Cmd::Import { cmd } => import_cmd::run(cmd),
        Cmd::Run {
            worlds,
            planner,
            seed,
            safety_radius,
            disturbance,
            out,
            json,
            check,
            seeds,
            junit,
        } => run_cmd::run(&run_cmd::RunArgs {
            worlds,
            planner,
            seed,
            safety_radius,
            disturbance,
            out,
            json,
            check,
            seeds,
            junit,
        }),
    };
    exit::code(result)
}

fn check(args: &[PathBuf]) -> anyhow::Result<ExitCode> {
    let mut ok = true;
    let mut paths = Vec::new();
    for a in args {
        if a.is_dir() {
            match cli::dir_worlds(a) {
                Ok(v) => paths.extend(v),
                Err(e) => {
                    ok = false;
                    errln!("error  {e}")?;
                }
            }
        } else {
            paths.push(a.clone());
        }
    }
    for p in &paths {
        match World::load(p) {
            Ok(w) => outln!(
                "ok  {}: {}, {} moving",
                plain_name(&p.display().to_string()),
                prrtc::io::text::count(w.spec.obstacles.len(), "obstacle", "obstacles"),
                w.moving_count()
            )?,
            Err(e) => {
                ok = false;
                errln!("error  {e}")?;
            }
        }
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(2)
    })
}

fn render(world: &Path, output: &Path) -> anyhow::Result<ExitCode> {
    svg_name(output)?;
    prrtc::io::atomic::check_file_place(output)?;
    let w = load(world)?;
    let scene = prrtc::render::Scene::new(&w);
    prrtc::io::atomic::write_atomic(output, scene.to_svg().as_bytes())?;
    outln!("wrote {}", output.display())?;
    Ok(ExitCode::SUCCESS)
}

fn plan(
    world: &Path,
    planner: Option<&str>,
    seed: Option<u64>,
    r: Option<f64>,
    output: Option<&Path>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    if let Some(out) = output {
        svg_name(out)?;
        prrtc::io::atomic::check_file_place(out)?;
    }
    let w = load(world)?;
    let kind = match planner {
        Some(p) => planner_spec(p)?,
        None => w.spec.planner.algorithm.into(),
    };
    let seed = seed.unwrap_or(w.spec.sim.seed);
    let mut problem = w.problem_at_start();
    problem.safety_radius = safety_radius(&w, r)?;
    let sol = planning::plan(&kind, &problem, seed);
    if let Some(out) = output {
        let title = format!(
            "{} — {} (seed {seed}): {}",
            w.name,
            kind.name(),
            sol.status.name()
        );
        let scene = prrtc::render::plan::plan_scene(&w, &sol, &title);
        prrtc::io::atomic::write_atomic(out, scene.to_svg().as_bytes())?;
    }
    let length = sol.path_length();
    if json {
        let v = serde_json::json!({
            "planner": kind.name(),
            "seed": seed,
            "safety_radius_m": problem.safety_radius,
            "status": sol.status.name(),
            // a wall-time budget ends the plan when the clock says: not reproducible
            "machine_dependent": w.spec.planner.max_time_ms.is_some(),
            "reason": sol.reason,
            "iterations": sol.stats.iterations,
            "planning_time_ms": sol.stats.wall_time_s * 1000.0,
            "path_length_m": length,
            "smoothing_fallbacks": sol.stats.smoothing_fallbacks,
            "tree_sizes": sol.stats.tree_sizes,
            "hindering_obstacles": prrtc::planning::prrtc::Trace::of(&sol).hindering,
            "path": sol.smoothed.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        });
        outln!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        let path = if sol.status == PlanStatus::Solved {
            format!("path {length:.2} m")
        } else {
            "no path".to_string()
        };
        outln!(
            "{} {}: {} — {} iterations, {:.3} ms, {path}, {} trees{}",
            plain_name(&w.name),
            kind.name(),
            sol.outcome(),
            sol.stats.iterations,
            sol.stats.wall_time_s * 1000.0,
            sol.trees.len(),
            output
                .map(|o| format!(", picture {}", o.display()))
                .unwrap_or_default()
        )?;
    }
    Ok(if sol.status == PlanStatus::Solved {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn figures(worlds: &Path, out: &Path) -> anyhow::Result<ExitCode> {
    use prrtc::study::figures::{FigureError, write_all};
    let figs = write_all(worlds, out).map_err(|e| match e {
        // a world that does not load is bad input (exit 2), a write an output error (3)
        FigureError::World(w) => anyhow::Error::from(w),
        FigureError::Output(o) => anyhow::Error::from(o),
    })?;
    for f in &figs {
        outln!("wrote {}\n    {}", out.join(&f.file).display(), f.caption)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn compare(
    world: &Path,
    runs: usize,
    planners: &str,
    json: bool,
    (ompl_log, plot): (Option<&Path>, Option<&Path>),
    closed_loop: Option<(&str, usize)>,
) -> anyhow::Result<ExitCode> {
    let max = prrtc::study::manifest::MAX_SEEDS;
    if runs == 0 || runs > max {
        return Err(BadInput(format!(
            "--runs {runs}: must be in 1..={max} (one seed per run)"
        ))
        .into());
    }
    if let Some(p) = plot {
        svg_name(p)?;
        prrtc::io::atomic::check_file_place(p)?;
    }
    if let Some(p) = ompl_log {
        prrtc::io::atomic::check_file_place(p)?;
    }
    let mut w = load(world)?;
    let specs = planners
        .split(',')
        .map(|s| planner_spec_for("--planners", s.trim()))
        .collect::<anyhow::Result<Vec<_>>>()?;
    for (i, s) in specs.iter().enumerate() {
        if specs[..i].iter().any(|t| t.name() == s.name()) {
            return Err(BadInput(format!("--planners: {} is listed twice", s.name())).into());
        }
    }
    let problem = w.problem_at_start();
    let started = std::time::SystemTime::now();
    let t0 = std::time::Instant::now();
    let (c, records) = prrtc::study::compare::compare_with_runs(&w, &problem, &specs, runs);
    if let Some(path) = plot {
        let svg = prrtc::study::compare_plot::compare_plot_svg(&c, &records).map_err(study_err)?;
        prrtc::io::atomic::write_atomic(path, svg.as_bytes())?;
        errln!("wrote plot {}", path.display())?;
    }
    if let Some(path) = ompl_log {
        use prrtc::io::ompl;
        let info = ompl::LogInfo {
            // one line each: a name or path cannot start a line of the log (`|>>>`)
            experiment: format!("prrtc_compare_{}", plain_name(&w.name)),
            host: ompl::host_name(),
            start: ompl::utc_string(started),
            setup: format!(
                "prrtc compare {} --runs {runs} --planners {planners}\nworld {} (safety radius {} m)",
                plain_name(&world.display().to_string()),
                plain_name(&w.name),
                problem.safety_radius
            ),
            cpu: ompl::cpu_info(),
            time_limit_s: w.spec.planner.max_time_ms.map_or(0.0, |ms| ms / 1000.0),
            total_s: t0.elapsed().as_secs_f64(),
        };
        let text = ompl::benchmark_log(&w, &specs, &records, problem.safety_radius, &info);
        prrtc::io::atomic::write_atomic(path, text.as_bytes())?;
        errln!("wrote OMPL benchmark log {}", path.display())?;
    }
    let cl = match closed_loop {
        Some((dist, jobs)) => {
            disturbance(dist)?.apply(&mut w);
            let jobs = sweep::effective_jobs(jobs, runs * specs.len());
            let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
            let r = w.safety_radius();
            let mut cl = pool.install(|| {
                prrtc::study::closed_loop::closed_loop_with_progress(
                    &w,
                    &specs,
                    &Default::default(),
                    runs,
                    r,
                    &Some(progress::labelled_sink("closed loop")),
                )
            });
            cl.disturbance = dist.to_string();
            Some(cl)
        }
        None => None,
    };
    if json {
        let mut v = match &cl {
            Some(cl) => serde_json::json!({ "planning": c, "closed_loop": cl }),
            None => serde_json::to_value(&c)?,
        };
        if let Some(o) = v.as_object_mut() {
            // a wall-time budget ends a plan when the clock says: not reproducible
            o.insert(
                "machine_dependent".into(),
                w.spec.planner.max_time_ms.is_some().into(),
            );
        }
        outln!("{}", serde_json::to_string_pretty(&v)?)?;
    } else {
        out!("{}", c.table())?;
        if let Some(cl) = &cl {
            out!("{}", cl.table())?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A study error with its exit code: bad input 2, an output or I/O failure 3 (its message
/// once).
fn study_err(e: StudyError) -> anyhow::Error {
    match e {
        StudyError::Input(m) => BadInput(m).into(),
        StudyError::Output(o) => o.into(),
        e => e.into(),
    }
}

fn study(cmd: StudyCmd) -> anyhow::Result<ExitCode> {
    match cmd {
        StudyCmd::SafetyRadius {
            worlds,
            radius,
            seeds,
            planner,
            disturbance: dist,
            jobs,
            shard,
            out,
            quiet,
        } => {
            let opts = sweep::StudyOptions {
                worlds,
                radii: manifest::parse_radii(&radius).map_err(study_err)?,
                seeds,
                planner: planner.as_deref().map(planner_spec).transpose()?,
                tracker: None,
                disturbance: disturbance(&dist)?,
                jobs,
                shard: shard
                    .as_deref()
                    .map(manifest::Shard::parse)
                    .transpose()
                    .map_err(study_err)?,
                out: out.clone(),
                progress: (!quiet).then(progress::stderr_sink),
                max_new_episodes: None,
            };
            let r = sweep::run_study(&opts).map_err(study_err)?;
            out!("{}{}", r.table, r.closing_line(&out))?;
        }
        StudyCmd::Rerun { dir, row, out } => {
            return run_cmd::study_rerun(&dir, row, out.as_deref()).map_err(|e| {
                match e.downcast::<StudyError>() {
                    Ok(s) => study_err(s),
                    Err(e) => e,
                }
            });
        }
        StudyCmd::Merge { dirs, out } => {
            let r = sweep::merge(&dirs, &out).map_err(study_err)?;
            out!("{}{}", r.table, r.closing_line(dirs.len(), &out))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
