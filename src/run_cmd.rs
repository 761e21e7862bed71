//! `prrtc run`: one closed-loop episode (with `--out`, `--json`, `--check`), or with
//! `--check` several worlds × seeds for CI with an optional JUnit XML report; and
//! `prrtc study rerun`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use rayon::prelude::*;

use crate::cli::{disturbance, load, safety_radius};
use crate::exit::{BadInput, errln, outln};
use prrtc::episode::{self, EpisodeConfig, ExpectationResult, Outcome, Summary};
use prrtc::io::junit::{TestCase, TestSuite, Verdict};
use prrtc::io::text::plain_name;
use prrtc::world::World;

/// The arguments of `prrtc run`.
pub struct RunArgs {
    pub worlds: Vec<PathBuf>,
    pub planner: Option<String>,
    pub seed: Option<u64>,
    pub safety_radius: Option<f64>,
    pub disturbance: String,
    pub out: Option<PathBuf>,
    pub json: bool,
    pub check: bool,
    pub seeds: Option<u64>,
    pub junit: Option<PathBuf>,
}

/// The episode configuration of `run` (the same function a study row's rerun uses).
fn config(w: &World, a: &RunArgs, seed: Option<u64>) -> anyhow::Result<EpisodeConfig> {
    let r = safety_radius(w, a.safety_radius)?;
    prrtc::study::rerun::episode_config(w, a.planner.as_deref(), seed, r)
        .map_err(|e| BadInput(e.to_string()).into())
}

/// `prrtc run`.
pub fn run(a: &RunArgs) -> anyhow::Result<ExitCode> {
    let several = a.worlds.len() > 1 || a.worlds.iter().any(|p| p.is_dir());
    if !a.check {
        if several {
            return Err(BadInput(
                "run drives one episode: several worlds or a directory need --check (expectations over many \
                 worlds for CI); for metrics over many worlds use `prrtc study safety-radius`"
                    .into(),
            )
            .into());
        }
        if a.seeds.is_some() || a.junit.is_some() {
            return Err(BadInput("--seeds and --junit need --check".into()).into());
        }
    }
    if a.seeds == Some(0) {
        return Err(BadInput("--seeds: must be at least 1".into()).into());
    }
    let max = prrtc::study::manifest::MAX_SEEDS;
    if let Some(n) = a.seeds.filter(|n| *n > max as u64) {
        return Err(BadInput(format!("--seeds {n}: too many, at most {max} per world")).into());
    }
    if a.seed.is_some() && a.seeds.is_some() {
        return Err(BadInput("--seed and --seeds exclude each other".into()).into());
    }
    let preset = disturbance(&a.disturbance)?;
    if let Some(j) = &a.junit {
        prrtc::io::atomic::check_file_place(j)?;
    }
    if several || a.seeds.is_some() || a.junit.is_some() {
        if a.out.is_some() {
            return Err(BadInput(
                "--out writes one episode; not with several worlds, a directory or --seeds".into(),
            )
            .into());
        }
        return check_many(a, preset);
    }
    let world = &a.worlds[0];
    let mut w = load(world)?;
    preset.apply(&mut w);
    let cfg = config(&w, a, a.seed)?;
    let res = episode::run_episode(&w, &cfg);
    if let Some(dir) = &a.out {
        prrtc::io::episode_dir::write_episode(dir, &w, &res)?;
    }
    let s = &res.summary;
    let checks = a.check.then(|| episode::check_expectations(&w, s));
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&summary_doc(s, checks.as_deref())?)?
        )?;
    } else {
        outln!(
            "{}{}",
            summary_line(s),
            a.out
                .as_ref()
                .map(|d| format!(", outputs in {}", d.display()))
                .unwrap_or_default()
        )?;
        if s.escape_plans > 0 {
            outln!(
                "note: {} plan(s) were made at the escape radius w/2 = {:.2} m because the car's start was invalid under r_s {:.2} m (summary.json: escape_plans)",
                s.escape_plans,
                w.spec.ego.width / 2.0,
                s.safety_radius_m
            )?;
        }
        if s.outcome == Outcome::InvalidStart {
            // the planner's reason names what the start hits (as `plan` prints it)
            let why = res
                .plans
                .iter()
                .map(|p| p.reason.as_str())
                .find(|r| !r.is_empty())
                .unwrap_or(
                    "the footprint inflated to r_s overlaps an obstacle, a curb or the bounds",
                );
            outln!(
                "note: the start is invalid at r_s {:.2} m ({}); nothing was driven",
                s.safety_radius_m,
                plain_name(why)
            )?;
        }
    }
    let mut ok = s.outcome == Outcome::Reached && s.incidents.is_empty();
    if let Some(results) = &checks {
        if results.is_empty() && !a.json {
            let what = if w.spec.expect.is_some() {
                "an empty expect section"
            } else {
                "no expect section"
            };
            outln!("check: {} has {what}; nothing to check", world.display())?;
        }
        ok = results.iter().all(|e| e.pass);
        if !a.json {
            for e in results {
                outln!("{}", expectation_line(e))?;
            }
        }
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn summary_line(s: &Summary) -> String {
    format!(
        "{} {} seed {} r_s {:.2} m: {} in {:.1} s — {} replans, {} iterations, cross-track max {:.2} m rms {:.2} m, min clearance {}, {} incidents",
        plain_name(&s.world),
        plain_name(&s.planner),
        s.seed,
        s.safety_radius_m,
        s.outcome.name(),
        s.time_to_goal_s.unwrap_or(s.sim_time_s),
        s.replans,
        s.planning_iterations,
        s.cross_track_error_max_m,
        s.cross_track_error_rms_m,
        s.min_clearance()
            .map_or("none (no obstacle in the world)".into(), |c| format!(
                "{c:.2} m"
            )),
        s.incidents.len(),
    )
}

fn expectation_line(e: &ExpectationResult) -> String {
    format!(
        "{}  {:<40} measured {}",
        if e.pass { "PASS" } else { "FAIL" },
        e.expectation,
        e.measured
    )
}

/// The summary as JSON, with `--check` its expectations and their verdict.
fn summary_doc(
    s: &Summary,
    checks: Option<&[ExpectationResult]>,
) -> anyhow::Result<serde_json::Value> {
    let mut doc = serde_json::to_value(s)?;
    if let (Some(results), Some(obj)) = (checks, doc.as_object_mut()) {
        let list: Vec<serde_json::Value> = results
            .iter()
            .map(|e| {
                serde_json::json!({
                    "expectation": e.expectation,
                    "pass": e.pass,
                    "measured": e.measured,
                })
            })
            .collect();
        obj.insert("expectations".into(), serde_json::Value::Array(list));
        obj.insert(
            "check_passed".into(),
            serde_json::Value::Bool(results.iter().all(|e| e.pass)),
        );
    }
    Ok(doc)
}

/// One (world, seed) of `run --check` over several: its summary and expectations, or why
/// the world did not load.
struct Case {
    file: PathBuf,
    result: Result<(Summary, Vec<ExpectationResult>), String>,
}

/// `run --check` over several worlds (directories expanded to their `*.ron`) and seeds.
fn check_many(
    a: &RunArgs,
    preset: prrtc::study::manifest::DisturbancePreset,
) -> anyhow::Result<ExitCode> {
    let mut files = Vec::new();
    let mut cases = Vec::new();
    for p in &a.worlds {
        if p.is_dir() {
            match crate::cli::dir_worlds(p) {
                Ok(v) => files.extend(v),
                Err(e) => cases.push(Case {
                    file: p.clone(),
                    result: Err(e),
                }),
            }
        } else {
            files.push(p.clone());
        }
    }
    let episodes = files.len().saturating_mul(a.seeds.unwrap_or(1) as usize);
    let max = prrtc::study::manifest::MAX_EPISODES;
    if episodes > max {
        return Err(BadInput(format!(
            "{} world(s) × {} seeds = {episodes} episodes, too many: at most {max}",
            files.len(),
            a.seeds.unwrap_or(1)
        ))
        .into());
    }
    // the episodes to run: (file, world, seed); a world that does not load is one error case
    let mut jobs: Vec<(PathBuf, std::sync::Arc<World>, EpisodeConfig)> = Vec::new();
    for f in &files {
        match World::load(f) {
            Ok(mut w) => {
                preset.apply(&mut w);
                let seeds: Vec<Option<u64>> = match a.seeds {
                    Some(n) => (0..n).map(Some).collect(),
                    None => vec![a.seed],
                };
                let w = std::sync::Arc::new(w);
                for s in seeds {
                    jobs.push((f.clone(), w.clone(), config(&w, a, s)?));
                }
            }
            Err(e) => cases.push(Case {
                file: f.clone(),
                result: Err(e.to_string()),
            }),
        }
    }
    let ran: Vec<Case> = jobs
        .par_iter()
        .map(|(f, w, cfg)| {
            let s = episode::run_episode(w, cfg).summary;
            let checks = episode::check_expectations(w, &s);
            Case {
                file: f.clone(),
                result: Ok((s, checks)),
            }
        })
        .collect();
    cases.extend(ran);
    let load_errors = cases.iter().filter(|c| c.result.is_err()).count();
    let failed = cases
        .iter()
        .filter(|c| matches!(&c.result, Ok((_, e)) if e.iter().any(|e| !e.pass)))
        .count();
    if a.json {
        let list = cases
            .iter()
            .map(|c| match &c.result {
                Ok((s, e)) => summary_doc(s, Some(e)).map(|mut d| {
                    d["world_file"] = c.file.display().to_string().into();
                    d
                }),
                Err(m) => Ok(
                    serde_json::json!({ "world_file": c.file.display().to_string(), "error": m }),
                ),
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let doc = serde_json::json!({
            "episodes": list,
            "failed": failed,
            "errors": load_errors,
            "check_passed": failed == 0 && load_errors == 0,
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?)?;
    } else {
        for c in &cases {
            match &c.result {
                Ok((s, e)) => {
                    let verdict = if e.is_empty() {
                        "SKIP"
                    } else if e.iter().all(|e| e.pass) {
                        "PASS"
                    } else {
                        "FAIL"
                    };
                    outln!("{verdict}  {}: {}", c.file.display(), summary_line(s))?;
                    for e in e.iter().filter(|e| !e.pass) {
                        outln!("      {}", expectation_line(e))?;
                    }
                }
                Err(m) => errln!("error  {m}")?,
            }
        }
        outln!(
            "{} episode(s): {} failed, {} world(s) did not load",
            cases.len() - load_errors,
            failed,
            load_errors
        )?;
    }
    if let Some(path) = &a.junit {
        let xml = prrtc::io::junit::to_xml("prrtc run --check", &junit_suites(&cases));
        prrtc::io::atomic::write_atomic(path, xml.as_bytes())?;
        if !a.json {
            outln!("wrote JUnit report {}", path.display())?;
        }
    }
    Ok(if load_errors > 0 {
        ExitCode::from(2)
    } else if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// One suite per world file, one case per seed.
fn junit_suites(cases: &[Case]) -> Vec<TestSuite> {
    let mut suites: Vec<TestSuite> = Vec::new();
    for c in cases {
        let name = c.file.display().to_string();
        let case = match &c.result {
            Ok((s, e)) => {
                let failed: Vec<&ExpectationResult> = e.iter().filter(|e| !e.pass).collect();
                let verdict = if e.is_empty() {
                    Verdict::Skipped {
                        message: "the world has no expect section".into(),
                    }
                } else if failed.is_empty() {
                    Verdict::Passed
                } else {
                    Verdict::Failure {
                        message: failed
                            .iter()
                            .map(|e| format!("{} (measured {})", e.expectation, e.measured))
                            .collect::<Vec<_>>()
                            .join("; "),
                        detail: e
                            .iter()
                            .map(expectation_line)
                            .collect::<Vec<_>>()
                            .join("\n"),
                    }
                };
                TestCase {
                    name: format!("seed {}", s.seed),
                    classname: s.world.clone(),
                    time_s: s.timing.wall_ms / 1000.0,
                    verdict,
                    system_out: summary_line(s),
                }
            }
            Err(m) => TestCase {
                name: "load".into(),
                classname: name.clone(),
                time_s: 0.0,
                verdict: Verdict::Error {
                    message: m.lines().next().unwrap_or("").to_string(),
                    detail: m.clone(),
                },
                system_out: String::new(),
            },
        };
        match suites.iter_mut().find(|s| s.name == name) {
            Some(s) => s.cases.push(case),
            None => suites.push(TestSuite {
                name,
                cases: vec![case],
            }),
        }
    }
    suites
}

/// `prrtc study rerun DIR ROW`.
pub fn study_rerun(dir: &Path, row: usize, out: Option<&Path>) -> anyhow::Result<ExitCode> {
    let r = prrtc::study::rerun::rerun(dir, row)?;
    if let Some(o) = out {
        prrtc::io::episode_dir::write_episode(o, &r.world, &r.result)?;
    }
    outln!("row {row}: {}", r.stored.rerun)?;
    outln!("{}", summary_line(&r.result.summary))?;
    if r.differences.is_empty() {
        outln!(
            "reproduced: every deterministic column of row {row} is identical (outcome {}, cross-track max {} m, {} iterations)",
            r.now.outcome,
            r.now.cross_track_error_max_m,
            r.now.planning_iterations
        )?;
        Ok(ExitCode::SUCCESS)
    } else {
        for d in &r.differences {
            outln!(
                "DIFFERS  {}: stored {} rerun {}",
                d.column,
                d.stored,
                d.rerun
            )?;
        }
        outln!(
            "not reproduced: {} column(s) differ (another build, machine-dependent planning budgets, or an edited world)",
            r.differences.len()
        )?;
        Ok(ExitCode::from(1))
    }
}
