//! Studies: safety-radius sweeps (CSV consistency, resume, shards, thread counts), OMPL logs,
//! closed-loop comparison.

use std::path::{Path, PathBuf};

use prrtc::io::csvio::{self, EpisodeRow};
use prrtc::study::manifest::{self, DisturbancePreset, Shard};
use prrtc::study::summary;
use prrtc::study::sweep::{self, StudyOptions};
use prrtc::world::{PlannerKind, World};

const WORLD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/one_lane_left_turn.ron");

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("prrtc-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// 1 world × 2 radii × 3 seeds, light disturbances.
fn opts(out: &Path, jobs: usize, shard: Option<Shard>) -> StudyOptions {
    StudyOptions {
        worlds: vec![WORLD.into()],
        radii: vec![0.9, 1.8],
        seeds: 3,
        planner: None,
        tracker: None,
        disturbance: DisturbancePreset::Light,
        jobs,
        shard,
        out: out.to_path_buf(),
        progress: None,
        max_new_episodes: None,
    }
}

fn rows(dir: &Path) -> Vec<EpisodeRow> {
    csvio::read_episodes(&dir.join("episodes.csv")).unwrap().0
}

fn deterministic_sorted(dir: &Path) -> Vec<EpisodeRow> {
    let mut v: Vec<EpisodeRow> = rows(dir).iter().map(|r| r.deterministic()).collect();
    v.sort_by_key(|r| r.key());
    v
}

fn unsharded() -> &'static Vec<EpisodeRow> {
    static ROWS: std::sync::OnceLock<Vec<EpisodeRow>> = std::sync::OnceLock::new();
    ROWS.get_or_init(|| {
        let d = tmp("reference");
        sweep::run_study(&opts(&d, 2, None)).unwrap();
        let r = deterministic_sorted(&d);
        let _ = std::fs::remove_dir_all(&d);
        r
    })
}

#[test]
fn small_study_writes_consistent_csvs_and_plots() {
    let d = tmp("small");
    let rep = sweep::run_study(&opts(&d, 2, None)).unwrap();
    assert_eq!((rep.total, rep.ran, rep.skipped), (6, 6, 0));
    let eps = rows(&d);
    assert_eq!(eps.len(), 6);
    let text = std::fs::read_to_string(d.join("summary.csv")).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let recs: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(recs.len(), 2, "one row per world × radius");
    let col = |rec: &csv::StringRecord, name: &str| -> f64 {
        let i = head.iter().position(|h| h == name).unwrap();
        rec[i].parse().unwrap()
    };
    for (rec, radius) in recs.iter().zip([0.9, 1.8]) {
        assert_eq!(col(rec, "safety_radius_m"), radius);
        assert_eq!(col(rec, "episodes"), 3.0);
        for name in [
            "success_rate",
            "incident_rate",
            "collision_rate",
            "pothole_rate",
            "off_road_rate",
            "timeout_rate",
            "no_path_rate",
            "escape_rate",
            "incident_rate_lo95",
            "incident_rate_hi95",
        ] {
            let v = col(rec, name);
            assert!((0.0..=1.0).contains(&v), "{name} = {v}");
        }
        let mine: Vec<&EpisodeRow> = eps.iter().filter(|e| e.safety_radius_m == radius).collect();
        assert_eq!(mine.len(), 3);
        let inc = mine.iter().filter(|e| e.is_incident()).count() as f64 / 3.0;
        assert_eq!(col(rec, "incident_rate"), inc);
        let esc = mine.iter().filter(|e| e.escape_plans > 0).count() as f64 / 3.0;
        assert_eq!(col(rec, "escape_rate"), esc);
        let ok = mine.iter().filter(|e| e.outcome == "reached").count() as f64 / 3.0;
        assert_eq!(col(rec, "success_rate"), ok);
        let xmax = mine.iter().map(|e| e.cross_track_error_max_m).sum::<f64>() / 3.0;
        assert!((col(rec, "cross_track_error_max_mean_m") - xmax).abs() < 1e-12);
        assert!(col(rec, "incident_rate_lo95") <= inc && inc <= col(rec, "incident_rate_hi95"));
    }
    for f in ["safety_radius.svg", "safety_radius.png", "study.json"] {
        assert!(std::fs::metadata(d.join(f)).unwrap().len() > 100, "{f}");
    }
    let svg = std::fs::read_to_string(d.join("safety_radius.svg")).unwrap();
    assert!(svg.contains("r_s = w/2") && svg.contains("(paper)"));
    assert!(rep.table.contains("one_lane_left_turn"));
    // a complete run leaves episodes.csv sorted
    let keys: Vec<_> = eps.iter().map(|e| e.key()).collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn killed_run_resumes_without_duplicate_or_missing_rows() {
    let d = tmp("resume");
    let mut o = opts(&d, 2, None);
    o.max_new_episodes = Some(2);
    let first = sweep::run_study(&o).unwrap();
    assert_eq!(first.ran, 2);
    assert_eq!(rows(&d).len(), 2);
    // a kill in the middle of a write: half a row at the end of the file
    let csv_path = d.join("episodes.csv");
    let full = std::fs::read_to_string(&csv_path).unwrap();
    let last = full.lines().last().unwrap().to_string();
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .unwrap();
    std::io::Write::write_all(&mut f, &last.as_bytes()[..last.len() / 2]).unwrap();
    drop(f);
    o.max_new_episodes = None;
    let second = sweep::run_study(&o).unwrap();
    assert_eq!((second.skipped, second.ran), (2, 4));
    let got = deterministic_sorted(&d);
    assert_eq!(got.len(), 6);
    assert_eq!(&got, unsharded(), "resumed run equals an uninterrupted one");
    // a third run does nothing
    let third = sweep::run_study(&o).unwrap();
    assert_eq!((third.skipped, third.ran), (6, 0));
    assert_eq!(rows(&d).len(), 6);
    // another study in the same directory is refused
    let mut other = opts(&d, 2, None);
    other.radii = vec![1.0];
    assert!(matches!(
        sweep::run_study(&other),
        Err(manifest::StudyError::Input(_))
    ));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn three_shards_merged_equal_the_unsharded_run() {
    let base = tmp("shards");
    let mut dirs = Vec::new();
    let mut total = 0;
    for k in 1..=3 {
        let d = base.join(format!("shard{k}"));
        let r = sweep::run_study(&opts(&d, 1, Some(Shard { k, n: 3 }))).unwrap();
        total += r.ran;
        dirs.push(d);
    }
    assert_eq!(total, 6, "the shards partition the episode set");
    let out = base.join("merged");
    let m = sweep::merge(&dirs, &out).unwrap();
    assert_eq!((m.rows, m.missing), (6, 0));
    assert_eq!(&deterministic_sorted(&out), unsharded());
    assert!(out.join("summary.csv").exists() && out.join("safety_radius.svg").exists());
    // a partial merge reports what is missing
    let part = sweep::merge(&dirs[..2], &base.join("partial")).unwrap();
    assert_eq!(part.missing, 2);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn jobs_1_and_jobs_2_give_identical_rows() {
    let d = tmp("jobs1");
    sweep::run_study(&opts(&d, 1, None)).unwrap();
    assert_eq!(&deterministic_sorted(&d), unsharded());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn radius_and_shard_arguments_parse() {
    assert_eq!(
        manifest::parse_radii("0.9:2.7:0.3").unwrap(),
        vec![0.9, 1.2, 1.5, 1.8, 2.1, 2.4, 2.7]
    );
    assert_eq!(manifest::parse_radii("1.8").unwrap(), vec![1.8]);
    for bad in ["1:0:0.1", "1:2:0", "a:b:c", "1:2"] {
        assert!(manifest::parse_radii(bad).is_err(), "{bad}");
    }
    assert_eq!(Shard::parse("2/3").unwrap(), Shard { k: 2, n: 3 });
    for bad in ["0/3", "4/3", "1", "x/2"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    let (lo, hi) = summary::wilson(0, 20);
    assert!(lo == 0.0 && (hi - 0.161).abs() < 1e-3);
    assert_ne!(
        manifest::episode_seed("a", 0, 1),
        manifest::episode_seed("a", 1, 0)
    );
}

/// A reader following `readBenchmarkLog` of OMPL's `ompl_benchmark_statistics.py` line by
/// line (the same token checks, the same optional lines, `; `-separated run values).
/// (name, common property lines, (property, type), run values).
type PlannerBlock = (
    String,
    Vec<String>,
    Vec<(String, String)>,
    Vec<Vec<Option<String>>>,
);

struct OmplLog {
    version: String,
    experiment: String,
    host: String,
    seed: i64,
    runs_per_planner: i64,
    enums: Vec<Vec<String>>,
    planners: Vec<PlannerBlock>,
}

struct Cursor<'a> {
    lines: Vec<&'a str>,
    i: usize,
}

impl<'a> Cursor<'a> {
    fn next(&mut self) -> Result<&'a str, String> {
        let l = self.lines.get(self.i).ok_or("unexpected end of file")?;
        self.i += 1;
        Ok(l)
    }
}

fn parse_ompl(text: &str) -> Result<OmplLog, String> {
    let mut cur = Cursor {
        lines: text.split_inclusive('\n').collect(),
        i: 0,
    };
    let toks = |l: &str| l.split_whitespace().map(String::from).collect::<Vec<_>>();
    let tok = |t: &[String], k: isize| -> Option<String> {
        let idx = if k < 0 { t.len() as isize + k } else { k };
        t.get(usize::try_from(idx).ok()?).cloned()
    };
    let expect = |t: &[String], exp: &[(isize, &str)]| {
        exp.iter().all(|(k, e)| tok(t, *k).as_deref() == Some(e))
    };
    // "<lib> version <v>" (optional in OMPL, written by prrtc)
    let t = toks(cur.next()?);
    if !expect(&t, &[(1, "version")]) {
        return Err("no version line".into());
    }
    let version = format!("{} {}", t[0], tok(&t, -1).unwrap());
    let t = toks(cur.next()?);
    if !expect(&t, &[(0, "Experiment")]) {
        return Err("Unable to read experiment name".into());
    }
    let experiment = tok(&t, -1).unwrap();
    let t = toks(cur.next()?);
    let n_props: usize = if expect(&t, &[(-2, "experiment"), (-1, "properties")]) {
        t[0].parse().map_err(|_| "experiment property count")?
    } else {
        cur.i -= 1;
        0
    };
    for _ in 0..n_props {
        let l = cur.next()?;
        let (nt, _) = l.split_once('=').ok_or("experiment property without =")?;
        if nt.trim().split(' ').count() < 2 {
            return Err("experiment property without type".into());
        }
    }
    let t = toks(cur.next()?);
    if !expect(&t, &[(0, "Running")]) {
        return Err("Unable to read hostname".into());
    }
    let host = tok(&t, -1).unwrap();
    if !cur.next()?.starts_with("Starting") {
        return Err("Expected prefix Starting".into());
    }
    // required multiline setup, optional multiline cpu info
    for required in [true, false] {
        let l = cur.next()?;
        if !l.starts_with("<<<|") {
            if required {
                return Err("Expected prefix <<<|".into());
            }
            cur.i -= 1;
            continue;
        }
        while !cur.next()?.starts_with("|>>>") {}
    }
    let req = |cur: &mut Cursor,
               name: &str,
               idx: isize,
               exp: &[(isize, &str)]|
     -> Result<String, String> {
        let t = toks(cur.next()?);
        if expect(&t, exp) {
            Ok(tok(&t, idx).unwrap())
        } else {
            Err(format!("Unable to read {name}"))
        }
    };
    let seed: i64 = req(&mut cur, "random seed", 0, &[(-2, "random"), (-1, "seed")])?
        .parse()
        .map_err(|_| "seed is not an int")?;
    req(
        &mut cur,
        "time limit",
        0,
        &[(-3, "seconds"), (-2, "per"), (-1, "run")],
    )?
    .parse::<f64>()
    .map_err(|_| "time limit is not a float")?;
    req(
        &mut cur,
        "memory limit",
        0,
        &[(-3, "MB"), (-2, "per"), (-1, "run")],
    )?
    .parse::<f64>()
    .map_err(|_| "memory limit is not a float")?;
    // optional runs per planner: we write it
    let runs_per_planner: i64 = req(
        &mut cur,
        "runs per planner",
        0,
        &[(-3, "runs"), (-2, "per"), (-1, "planner")],
    )?
    .parse()
    .map_err(|_| "runs is not an int")?;
    req(
        &mut cur,
        "total time",
        0,
        &[(-3, "collect"), (-2, "the"), (-1, "data")],
    )?
    .parse::<f64>()
    .map_err(|_| "total time is not a float")?;
    let n_enums: usize = req(&mut cur, "enum count", 0, &[(-2, "enum")])?
        .parse()
        .map_err(|_| "enum count")?;
    let mut enums = Vec::new();
    for _ in 0..n_enums {
        let l = cur.next()?;
        enums.push(l[..l.len() - 1].split('|').map(String::from).collect());
    }
    let n_planners: usize = req(&mut cur, "planner count", 0, &[(-1, "planners")])?
        .parse()
        .map_err(|_| "planner count")?;
    let mut planners = Vec::new();
    for _ in 0..n_planners {
        let l = cur.next()?;
        let name = l[..l.len() - 1].to_string();
        let n_common: usize = toks(cur.next()?)[0].parse().map_err(|_| "common count")?;
        let mut common = Vec::new();
        for _ in 0..n_common {
            common.push(cur.next()?.to_string());
        }
        let n_props: usize = toks(cur.next()?)[0].parse().map_err(|_| "property count")?;
        let mut props = Vec::new();
        for _ in 0..n_props {
            let f = toks(cur.next()?);
            let ty = f.last().ok_or("empty property line")?.clone();
            props.push((f[..f.len() - 1].join("_"), ty));
        }
        let n_runs: usize = toks(cur.next()?)[0].parse().map_err(|_| "run count")?;
        let mut runs = Vec::new();
        for _ in 0..n_runs {
            let l = cur.next()?;
            let mut v: Vec<&str> = l.split("; ").collect();
            v.pop(); // what follows the last "; " (the newline)
            runs.push(
                v.into_iter()
                    .map(|x| (!x.is_empty() && x != "nan" && x != "inf").then(|| x.to_string()))
                    .collect(),
            );
        }
        if cur.next()?.trim() != "." {
            return Err("planner block does not end with .".into());
        }
        planners.push((name, common, props, runs));
    }
    Ok(OmplLog {
        version,
        experiment,
        host,
        seed,
        runs_per_planner,
        enums,
        planners,
    })
}

#[test]
fn ompl_benchmark_log_parses_as_ompls_reader_expects() {
    use prrtc::io::ompl;
    let w = World::load(WORLD).unwrap();
    let kinds = [PlannerKind::Rrt.into(), PlannerKind::Prrtc.into()];
    let problem = w.problem_at_start();
    let (c, runs) = prrtc::study::compare::compare_with_runs(&w, &problem, &kinds, 3);
    let info = ompl::LogInfo {
        experiment: "prrtc compare test".into(),
        host: ompl::host_name(),
        start: ompl::utc_string(
            std::time::UNIX_EPOCH + std::time::Duration::from_secs(1_700_000_000),
        ),
        setup: "line one\nline two".into(),
        cpu: ompl::cpu_info(),
        time_limit_s: 0.0,
        total_s: 1.5,
    };
    assert_eq!(info.start, "2023-11-14 22:13:20");
    let text = ompl::benchmark_log(&w, &kinds, &runs, problem.safety_radius, &info);
    let log = parse_ompl(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert!(log.version.starts_with("prrtc "));
    assert_eq!(log.experiment, "prrtc_compare_test");
    assert!(!log.host.is_empty());
    assert_eq!((log.seed, log.runs_per_planner), (0, 3));
    assert_eq!(log.enums.len(), 1);
    assert_eq!(log.enums[0][0], "status");
    assert_eq!(log.enums[0].len(), 11);
    assert_eq!(log.planners.len(), 2);
    for (pi, (name, common, props, rows)) in log.planners.iter().enumerate() {
        assert_eq!(name, &ompl::planner_name(&kinds[pi]));
        assert!(common.iter().all(|l| l.contains(" = ")));
        assert!(props.iter().any(|(n, t)| n == "time" && t == "REAL"));
        assert!(props.iter().any(|(n, t)| n == "solved" && t == "BOOLEAN"));
        assert_eq!(rows.len(), 3);
        let mut solved = 0;
        for (ri, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), props.len(), "one value per property");
            for ((pname, ty), v) in props.iter().zip(row) {
                let Some(v) = v else {
                    assert_eq!(
                        pname, "solution_length",
                        "only a missing length may be empty"
                    );
                    continue;
                };
                match ty.as_str() {
                    "REAL" => assert!(v.parse::<f64>().is_ok(), "{pname} = {v}"),
                    "INTEGER" => assert!(v.parse::<i64>().is_ok(), "{pname} = {v}"),
                    "BOOLEAN" => assert!(v == "0" || v == "1", "{pname} = {v}"),
                    "ENUM" => {
                        let k: usize = v.parse().unwrap();
                        assert!(k < log.enums[0].len() - 1);
                    }
                    t => panic!("type {t} is not one OMPL's reader creates columns for"),
                }
            }
            let get = |n: &str| row[props.iter().position(|(p, _)| p == n).unwrap()].clone();
            assert_eq!(get("seed").unwrap(), ri.to_string());
            assert_eq!(
                get("iterations").unwrap(),
                runs[pi][ri].iterations.to_string()
            );
            if get("solved").unwrap() == "1" {
                solved += 1;
                assert_eq!(get("status").unwrap(), "6");
                assert!(get("solution_length").is_some());
            }
        }
        assert_eq!(solved as f64 / 3.0, c.planners[pi].success_rate);
    }
}

#[test]
fn closed_loop_comparison_counts_episodes() {
    let w = World::load(WORLD).unwrap();
    let cl = prrtc::study::closed_loop::closed_loop(
        &w,
        &[PlannerKind::Prrtc.into()],
        &Default::default(),
        2,
        w.safety_radius(),
    );
    assert_eq!(cl.planners.len(), 1);
    let r = &cl.planners[0];
    assert_eq!(r.episodes, 2);
    assert!((0.0..=1.0).contains(&r.success_rate));
    assert_eq!(
        r.success_rate, 1.0,
        "the shipped world is reached at defaults"
    );
    assert!(r.mean_time_to_goal_s.unwrap() > 0.0);
    assert!(cl.table().contains("prrtc"));
}

/// Without a solved run, the means over solved runs are `null` in the JSON and "—" in the
/// table (they were 0.0, which reads as a 0 m path); the mean over all runs is still there.
#[test]
fn compare_without_a_solved_run_has_no_means_over_solved_runs() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/narrow_passage_no_path.ron"
    );
    let w = World::load(path).unwrap();
    let c =
        prrtc::study::compare::compare(&w, &w.problem_at_start(), &[PlannerKind::Prrt.into()], 2);
    let r = &c.planners[0];
    assert_eq!(r.success_rate, 0.0);
    assert_eq!((r.mean_iterations, r.median_iterations), (None, None));
    assert_eq!((r.mean_path_length_m, r.mean_iterations_ci95), (None, None));
    assert!(r.mean_iterations_all > 0.0);
    let json = serde_json::to_value(&c).unwrap();
    assert!(
        json["planners"][0]["mean_path_length_m"].is_null(),
        "{json}"
    );
    let row = c
        .table()
        .lines()
        .find(|l| l.starts_with("prrt "))
        .unwrap()
        .to_string();
    assert_eq!(row.matches('—').count(), 4, "{row}");
}

#[test]
fn compare_rows_agree_with_their_runs_and_split_prrtc_iterations() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/comparison.ron");
    let w = World::load(path).unwrap();
    let kinds = [PlannerKind::Prrt.into(), PlannerKind::Prrtc.into()];
    let problem = w.problem_at_start();
    let (c, runs) = prrtc::study::compare::compare_with_runs(&w, &problem, &kinds, 12);
    for (row, recs) in c.planners.iter().zip(&runs) {
        let solved: Vec<f64> = recs
            .iter()
            .filter(|r| r.status == prrtc::planning::PlanStatus::Solved)
            .map(|r| r.iterations as f64)
            .collect();
        assert_eq!(row.success_rate, solved.len() as f64 / 12.0);
        let mean = solved.iter().sum::<f64>() / solved.len() as f64;
        assert!(
            (row.mean_iterations.unwrap() - mean).abs() < 1e-9,
            "{}",
            row.planner
        );
        // the bootstrap interval brackets the mean and lies within the runs' range
        let [lo, hi] = row.mean_iterations_ci95.unwrap();
        let (min, max) = solved
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(
            min <= lo && lo <= mean && mean <= hi && hi <= max,
            "{lo} {mean} {hi}"
        );
    }
    // hindered ⇔ pRRT ≥ 1.5 × pRRT-Connect's obstacle-free first tree
    let expect = c.planners[0].mean_iterations.unwrap()
        >= prrtc::study::compare::HINDERED_FACTOR * c.planners[1].mean_initial_iterations.unwrap();
    assert_eq!(c.hindered, Some(expect));
    assert!(c.table().contains(if expect {
        "hindered: "
    } else {
        "not hindered: "
    }));
    let prrt = &c.planners[0];
    assert_eq!(
        (prrt.mean_initial_iterations, prrt.hindered_rate),
        (None, None)
    );
    let ours = &c.planners[1];
    let first = ours
        .mean_initial_iterations
        .expect("prrtc reports its first tree");
    let hindered = ours
        .hindered_rate
        .expect("prrtc reports how often it was hindered");
    let mean = ours.mean_iterations.unwrap();
    assert!(first > 0.0 && first <= mean);
    assert!((0.0..=1.0).contains(&hindered));
    // when no run was hindered, the first tree is all there is
    if hindered == 0.0 {
        assert_eq!(first, mean);
    }
    let table = c.table();
    assert!(table.contains("prrtc: ") && table.contains("obstacle-free first tree"));
}

#[test]
fn compare_plot_writes_an_svg_with_one_box_per_planner_and_refuses_other_names() {
    let d = tmp("compare-plot");
    std::fs::create_dir_all(&d).unwrap();
    let svg_path = d.join("cmp.svg");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
        .args([
            "compare",
            WORLD,
            "--runs",
            "3",
            "--planners",
            "prrt,prrtc",
            "--plot",
        ])
        .arg(&svg_path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(&svg_path).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    let boxes = svg
        .matches(&format!(
            "opacity=\"{}\"",
            prrtc::study::compare_plot::BOX_OPACITY
        ))
        .count();
    // a box per planner in each of the three panels (both planners solve every seed here)
    assert_eq!(boxes, 2 * 3, "{boxes}");
    // not an .svg name: bad input, nothing written
    let png = d.join("cmp.png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_prrtc"))
        .args(["compare", WORLD, "--runs", "2", "--plot"])
        .arg(&png)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!png.exists());
    let _ = std::fs::remove_dir_all(&d);
}
