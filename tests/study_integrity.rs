//! Study integrity: resume trusts nothing on disk it cannot verify (manifest, rows,
//! duplicates), summary.csv holds no NaN, wall-time budgets are flagged, merge never
//! overwrites another study, episodes.csv links and torn quoted records, argument limits,
//! and a SIGKILL soak test.

use std::path::{Path, PathBuf};
use std::process::Command;

use prrtc::io::csvio::{self, EpisodeRow};
use prrtc::study::manifest::{self, DisturbancePreset, Shard, StudyError};
use prrtc::study::sweep::{self, StudyOptions};
use prrtc::world::{PlannerKind, World};

/// A cheap world with real episodes: a 30 m × 12 m field, one block between start and
/// destination (about 10 ms of CPU per episode).
const TINY: &str = r#"// tiny: the cheapest world with real episodes
(
    name: "tiny",
    bounds: (min: (0.0, 0.0), max: (30.0, 12.0)),
    roads: [Rect(min: (0.0, 0.0), max: (30.0, 12.0))],
    start: (x: 3.0, y: 6.0, heading: 0.0),
    destination: (x: 25.0, y: 6.0, heading: 0.0),
    obstacles: [
        (name: "block", kind: Block([(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]), pose: (x: 14.0, y: 6.5, heading: 0.0)),
    ],
    sim: (time_limit: 20.0),
)
"#;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("prrtc-integrity-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes the tiny world (with `edit` applied to its text) into `dir`.
fn world(dir: &Path, edit: impl Fn(&str) -> String) -> PathBuf {
    let p = dir.join("tiny.ron");
    std::fs::write(&p, edit(TINY)).unwrap();
    p
}

/// tiny × radii {1.0, 1.5} × 2 seeds, planner prrt, no disturbances, 2 threads.
fn opts(world: &Path, out: &Path) -> StudyOptions {
    let mut o = StudyOptions::new(
        vec![world.to_path_buf()],
        vec![1.0, 1.5],
        2,
        out.to_path_buf(),
    );
    o.planner = Some(PlannerKind::Prrt.into());
    o.disturbance = DisturbancePreset::None;
    o.jobs = 2;
    o
}

fn rows(dir: &Path) -> Vec<EpisodeRow> {
    csvio::read_episodes(&dir.join("episodes.csv")).unwrap().0
}

fn input_err(r: Result<sweep::StudyReport, StudyError>) -> String {
    match r {
        Err(StudyError::Input(m)) => m,
        other => panic!("expected bad input, got {other:?}"),
    }
}

#[test]
fn resume_refuses_an_edited_world_but_not_a_comment() {
    let d = tmp("edited");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    // comments and layout are not content
    world(&d, |t| format!("// a new comment\n{t}\n\n"));
    let again = sweep::run_study(&opts(&w, &out)).unwrap();
    assert_eq!((again.skipped, again.ran), (4, 0));
    // the same name with a moved obstacle is another world
    world(&d, |t| t.replace("x: 14.0, y: 6.5", "x: 16.0, y: 5.0"));
    let before = std::fs::read(out.join("episodes.csv")).unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(
        m.contains("world \"tiny\" changed since the study began"),
        "{m}"
    );
    assert_eq!(std::fs::read(out.join("episodes.csv")).unwrap(), before);
    // an older format is refused by its version, before its fields are read
    std::fs::write(out.join("study.json"), r#"{"version": 3, "worlds": []}"#).unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(m.contains("a study in format 3"), "{m}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn rows_without_a_manifest_are_refused_whatever_the_planner() {
    let d = tmp("nomanifest");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    std::fs::remove_file(out.join("study.json")).unwrap();
    let mut other = opts(&w, &out);
    other.planner = Some(PlannerKind::Rrt.into());
    for o in [other, opts(&w, &out)] {
        let m = input_err(sweep::run_study(&o));
        assert!(m.contains("cannot be verified"), "{m}");
    }
    assert!(!out.join("study.json").exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn rows_of_another_study_are_refused_with_their_line() {
    let d = tmp("foreign");
    let w = world(&d, |t| t.to_string());
    let (a, b) = (d.join("a"), d.join("b"));
    sweep::run_study(&opts(&w, &a)).unwrap();
    let mut o = opts(&w, &b);
    o.planner = Some(PlannerKind::Rrt.into());
    sweep::run_study(&o).unwrap();
    // b's rows appended to a's file: same keys, another planner
    let mut text = std::fs::read_to_string(a.join("episodes.csv")).unwrap();
    let theirs = std::fs::read_to_string(b.join("episodes.csv")).unwrap();
    text.push_str(theirs.lines().nth(1).unwrap());
    text.push('\n');
    std::fs::write(a.join("episodes.csv"), &text).unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &a)));
    assert!(
        m.contains("line 6") && m.contains("planner rrt") && m.contains("prrt"),
        "{m}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_conflicting_duplicate_is_refused_and_an_identical_one_not_counted() {
    let d = tmp("dupes");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    let csv = out.join("episodes.csv");
    let orig = std::fs::read_to_string(&csv).unwrap();
    let last = orig.lines().last().unwrap().to_string();
    // identical repeat: counted once, nothing reruns, the summary has 2 episodes per radius
    std::fs::write(&csv, format!("{orig}{last}\n")).unwrap();
    let r = sweep::run_study(&opts(&w, &out)).unwrap();
    assert_eq!((r.skipped, r.ran), (4, 0));
    assert!(r.summary.iter().all(|s| s.episodes == 2));
    assert_eq!(rows(&out).len(), 5, "the file is left as it is");
    // a repeat with another result: refused, naming both lines
    let mut row = rows(&out)[0].clone();
    row.driven_length_m += 1.0;
    let bad = String::from_utf8(row.to_line()).unwrap();
    std::fs::write(&csv, format!("{orig}{bad}")).unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(
        m.contains("lines 2 and 6") && m.contains("different results"),
        "{m}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn fewer_seeds_leave_rows_uncounted_and_more_seeds_extend_the_set() {
    let d = tmp("seeds");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    let mut o = opts(&w, &out);
    o.radii = vec![1.0];
    sweep::run_study(&o).unwrap();
    o.seeds = 1;
    let r = sweep::run_study(&o).unwrap();
    assert_eq!((r.total, r.skipped, r.ran), (1, 1, 0));
    assert_eq!(r.summary[0].episodes, 1, "the seed-1 row is not counted");
    assert_eq!(rows(&out).len(), 2, "but stays in the file");
    o.seeds = 3;
    let r = sweep::run_study(&o).unwrap();
    assert_eq!((r.total, r.skipped, r.ran), (3, 2, 1));
    assert_eq!(r.summary[0].episodes, 3);
    let _ = std::fs::remove_dir_all(&d);
}

/// The cells of column `name` of `summary.csv`.
fn summary_column(dir: &Path, name: &str) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("summary.csv")).unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let i = r.headers().unwrap().iter().position(|h| h == name).unwrap();
    r.records().map(|x| x.unwrap()[i].to_string()).collect()
}

#[test]
fn summary_csv_never_holds_nan_and_counts_what_it_leaves_out() {
    let d = tmp("nan");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    // a non-finite metric in a row (say, from a damaged file)
    let mut rs = rows(&out);
    rs[0].cross_track_error_rms_m = f64::NAN;
    rs[1].mean_speed_mps = f64::INFINITY;
    std::fs::write(out.join("episodes.csv"), csvio::rows_text(&rs)).unwrap();
    sweep::run_study(&opts(&w, &out)).unwrap();
    let text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    for rec in reader.records() {
        for cell in rec.unwrap().iter() {
            let c = cell.to_lowercase();
            assert!(
                !c.contains("nan") && !c.contains("inf"),
                "summary.csv:\n{text}"
            );
        }
    }
    assert_eq!(summary_column(&out, "nonfinite_values"), ["2", "0"]);
    // the first radius's mean RMS error is the other seed's value
    let rms = summary_column(&out, "cross_track_error_rms_mean_m");
    assert_eq!(
        rms[0].parse::<f64>().unwrap(),
        rs[1].cross_track_error_rms_m
    );
    // a world without lanes or a route: empty cells, zero episodes contributing
    assert_eq!(summary_column(&out, "wrong_lane_mean_m"), ["", ""]);
    assert_eq!(summary_column(&out, "wrong_lane_n"), ["0", "0"]);
    assert_eq!(summary_column(&out, "lane_offset_rms_mean_m"), ["", ""]);
    let reached = rs
        .iter()
        .filter(|r| r.radius_index == 0 && r.time_to_goal_s.is_some())
        .count();
    assert_eq!(
        summary_column(&out, "time_to_goal_n")[0],
        reached.to_string()
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_wall_time_budget_marks_the_study_machine_dependent() {
    let d = tmp("walltime");
    let w = world(&d, |t| {
        t.replace("sim: (", "planner: (max_time_ms: 500.0),\n    sim: (")
    });
    let out = d.join("out");
    let r = sweep::run_study(&opts(&w, &out)).unwrap();
    assert!(r.machine_dependent);
    assert!(r.table.contains("not reproducible"), "{}", r.table);
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap()).unwrap();
    assert_eq!(m["machine_dependent"], true);
    assert_eq!(m["worlds"][0]["max_time_ms"], 500.0);
    assert_eq!(summary_column(&out, "machine_dependent"), ["true", "true"]);
    // the default (iteration budgets only) is not
    std::fs::create_dir_all(d.join("plain")).unwrap();
    let plain = world(&d.join("plain"), |t| t.to_string());
    let out2 = d.join("out2");
    let r = sweep::run_study(&opts(&plain, &out2)).unwrap();
    assert!(!r.machine_dependent && !r.table.contains("not reproducible"));
    assert_eq!(
        summary_column(&out2, "machine_dependent"),
        ["false", "false"]
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn merge_refuses_an_out_holding_another_study_or_other_files() {
    let d = tmp("mergeout");
    let w = world(&d, |t| t.to_string());
    let (a, b) = (d.join("a"), d.join("b"));
    sweep::run_study(&opts(&w, &a)).unwrap();
    let mut o = opts(&w, &b);
    o.radii = vec![1.2];
    sweep::run_study(&o).unwrap();
    let b_before = std::fs::read(b.join("episodes.csv")).unwrap();
    let err = |r| match r {
        Err(StudyError::Input(m)) => m,
        other => panic!("expected bad input, got {other:?}"),
    };
    let m = err(sweep::merge(std::slice::from_ref(&a), &b));
    assert!(m.contains("holds a different study"), "{m}");
    // it says what differs (it listed what might)
    assert!(m.contains("its radii are [1.2]"), "{m}");
    assert_eq!(std::fs::read(b.join("episodes.csv")).unwrap(), b_before);
    // two inputs of different studies: the same
    let m = err(sweep::merge(&[a.clone(), b.clone()], &d.join("ab")));
    assert!(
        m.contains("a different study from") && m.contains("radii"),
        "{m}"
    );
    let other = d.join("other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let m = err(sweep::merge(std::slice::from_ref(&a), &other));
    assert!(m.contains("is not empty"), "{m}");
    assert_eq!(std::fs::read_dir(&other).unwrap().count(), 1);
    // the same study: its rows join the merge, nothing is lost
    let half = d.join("half");
    let mut s1 = opts(&w, &half);
    s1.shard = Some(Shard { k: 1, n: 2 });
    sweep::run_study(&s1).unwrap();
    let mut s2 = opts(&w, &d.join("half2"));
    s2.shard = Some(Shard { k: 2, n: 2 });
    sweep::run_study(&s2).unwrap();
    let r = sweep::merge(&[d.join("half2")], &half).unwrap();
    assert_eq!((r.rows, r.missing), (4, 0));
    let mut got: Vec<EpisodeRow> = rows(&half).iter().map(|r| r.deterministic()).collect();
    let mut want: Vec<EpisodeRow> = rows(&a).iter().map(|r| r.deterministic()).collect();
    got.sort_by_key(|r| r.key());
    want.sort_by_key(|r| r.key());
    assert_eq!(got, want);
    let _ = std::fs::remove_dir_all(&d);
}

#[cfg(unix)]
#[test]
fn an_episodes_csv_symlink_is_refused_and_its_target_untouched() {
    let d = tmp("symlink");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    let target = d.join("elsewhere.csv");
    std::fs::rename(out.join("episodes.csv"), &target).unwrap();
    // a torn tail that a resume would cut
    std::fs::OpenOptions::new()
        .append(true)
        .open(&target)
        .and_then(|mut f| std::io::Write::write_all(&mut f, b"tiny,0,"))
        .unwrap();
    let before = std::fs::read(&target).unwrap();
    std::os::unix::fs::symlink(&target, out.join("episodes.csv")).unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(
        m.contains("a symbolic link") && m.contains("never through a link"),
        "{m}"
    );
    assert_eq!(
        std::fs::read(&target).unwrap(),
        before,
        "nothing written through it"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_record_torn_inside_a_quoted_field_is_cut_on_resume() {
    let d = tmp("torn");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    let csv = out.join("episodes.csv");
    let complete = std::fs::read(&csv).unwrap();
    // a record whose quoted field holds a newline, torn just after that newline
    let mut row = rows(&out)[0].clone();
    row.seed_index = 5; // outside the set, so only the cut matters
    row.replan_causes = "van, \"big\"\nsecond line;block".into();
    let line = row.to_line();
    let nl = line.iter().position(|&b| b == b'\n').unwrap();
    assert!(nl < line.len() - 1, "the newline is inside the field");
    let mut torn = complete.clone();
    torn.extend_from_slice(&line[..nl + 3]);
    std::fs::write(&csv, &torn).unwrap();
    let r = sweep::run_study(&opts(&w, &out)).unwrap();
    assert_eq!((r.skipped, r.ran), (4, 0));
    assert_eq!(
        std::fs::read(&csv).unwrap(),
        complete,
        "cut back to the last whole record"
    );
    // the same record complete is read back whole
    let mut whole = complete.clone();
    whole.extend_from_slice(&line);
    std::fs::write(&csv, &whole).unwrap();
    let (back, cut) = csvio::read_episodes(&csv).unwrap();
    assert_eq!((back.len(), cut), (5, 0));
    assert_eq!(back[4], row);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn jobs_are_capped_at_the_episodes_and_the_cores() {
    let d = tmp("jobs");
    let w = world(&d, |t| t.to_string());
    let mut o = opts(&w, &d.join("out"));
    o.radii = vec![1.0];
    o.jobs = 100_000;
    let r = sweep::run_study(&o).unwrap();
    assert_eq!((r.ran, r.jobs), (2, 2));
    let cores = std::thread::available_parallelism().unwrap().get();
    assert_eq!(
        sweep::effective_jobs(100_000, 1_000_000),
        cores * sweep::JOBS_PER_CORE
    );
    assert_eq!(sweep::effective_jobs(0, 1_000_000), cores);
    assert_eq!(sweep::effective_jobs(3, 0), 1);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn radius_limits_have_their_own_messages() {
    let msg = |s: &str| match manifest::parse_radii(s) {
        Err(StudyError::Input(m)) => m,
        other => panic!("{s}: expected bad input, got {other:?}"),
    };
    let m = msg("1:2:1e-12");
    assert!(m.contains("too small") && m.contains("1e-9"), "{m}");
    let m = msg("0:1000:0.01");
    assert!(
        m.contains("100001 radii, too many") && m.contains("10000"),
        "{m}"
    );
    for s in ["1e300", "1:1e300:1", "inf"] {
        let m = msg(s);
        assert!(m.contains("1e7"), "{s}: {m}");
    }
    assert!(manifest::parse_radii("1e7").is_ok());
    // the same bound as the world's: a world with r_s beyond it does not load
    let over = TINY.replace("sim: (", "sim: (safety_radius: 1.1e7, ");
    assert!(World::from_ron_str(&over).is_err());
    // at the bound the radius itself is accepted (the start inside the obstacle's margin of
    // 1e7 m is what the loader then refuses, naming `start`, not the bound)
    let at = TINY.replace("sim: (", "sim: (safety_radius: 1e7, ");
    if let Err(e) = World::from_ron_str(&at) {
        let e = e.to_string();
        assert!(e.contains("start") && !e.contains("1e7"), "{e}");
    }
    let over_msg = World::from_ron_str(&over).unwrap_err().to_string();
    assert!(over_msg.contains("safety_radius"), "{over_msg}");
    // a study built in code is checked too
    let d = tmp("radii");
    let w = world(&d, |t| t.to_string());
    let mut o = opts(&w, &d.join("out"));
    o.radii = vec![1e300];
    assert!(input_err(sweep::run_study(&o)).contains("1e7"));
    o.radii = vec![1.0, 1.0];
    assert!(input_err(sweep::run_study(&o)).contains("twice"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn an_empty_shard_runs_nothing_and_says_so() {
    let d = tmp("emptyshard");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    let out_s = out.to_str().unwrap();
    let bin = env!("CARGO_BIN_EXE_prrtc");
    let o = Command::new(bin)
        .args([
            "study",
            "safety-radius",
            w.to_str().unwrap(),
            "--radius",
            "1.0",
        ])
        .args([
            "--seeds",
            "2",
            "--planner",
            "prrt",
            "--shard",
            "5/100",
            "--out",
            out_s,
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stdout}{stderr}");
    assert!(
        stdout.contains("shard 5/100 holds no episodes: the study has 2"),
        "{stdout}"
    );
    assert!(
        !stdout.contains("incidents at the largest radius"),
        "{stdout}"
    );
    assert!(stderr.contains("holds no episodes"), "{stderr}");
    // its CSVs are headers alone (summary.csv was a 0-byte file)
    for f in ["episodes.csv", "summary.csv"] {
        let text = std::fs::read_to_string(std::path::Path::new(out_s).join(f)).unwrap();
        assert_eq!(text.lines().count(), 1, "{f}: {text}");
        assert!(text.starts_with("world,"), "{f}: {text}");
    }
    // a bad-input refusal through the binary: exit 2, the reason on stderr
    let out = d.join("out2");
    let out_s = out.to_str().unwrap();
    let mut o = opts(&w, &out);
    o.radii = vec![1.0];
    sweep::run_study(&o).unwrap();
    std::fs::remove_file(out.join("study.json")).unwrap();
    let o = Command::new(bin)
        .args([
            "study",
            "safety-radius",
            w.to_str().unwrap(),
            "--radius",
            "1.0",
        ])
        .args(["--seeds", "2", "--out", out_s, "-q"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot be verified"));
    let _ = std::fs::remove_dir_all(&d);
}

/// A tiny xorshift for seeded kill times.
fn next(state: &mut u64) -> u64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    *state
}

/// Runs the study of `radius` × `seeds` on the tiny world with the binary, SIGKILLed at
/// `kills` seeded random moments and resumed until it completes; checks every episode is
/// there exactly once and the rows equal an uninterrupted in-process run. Returns (episodes,
/// kills that hit a running process, rows on disk at each kill).
fn soak(
    name: &str,
    radius: &str,
    seeds: usize,
    kills: usize,
    max_kill_ms: u64,
    seed: u64,
) -> (usize, usize, Vec<usize>) {
    let d = tmp(name);
    let w = world(&d, |t| t.to_string());
    let out = d.join("soaked");
    let bin = env!("CARGO_BIN_EXE_prrtc");
    let run = || {
        let mut c = Command::new(bin);
        c.args([
            "study",
            "safety-radius",
            w.to_str().unwrap(),
            "--radius",
            radius,
        ])
        .args([
            "--seeds",
            &seeds.to_string(),
            "--planner",
            "prrt",
            "--disturbance",
            "none",
        ])
        .args(["--jobs", "2", "-q", "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
        c
    };
    let mut state = seed.max(1);
    let mut hits = 0;
    let mut on_disk = Vec::new();
    for _ in 0..kills {
        let mut child = run().spawn().unwrap();
        let ms = 30 + next(&mut state) % max_kill_ms;
        let deadline = std::time::Instant::now() + std::time::Duration::from_millis(ms);
        while std::time::Instant::now() < deadline && child.try_wait().unwrap().is_none() {
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            hits += 1;
        }
        child.wait().unwrap();
        on_disk.push(
            csvio::read_episodes(&out.join("episodes.csv"))
                .map(|r| r.0.len())
                .unwrap_or(0),
        );
    }
    let status = run().status().unwrap();
    assert!(status.success(), "the last, uninterrupted run completes");
    let mut reference = StudyOptions::new(
        vec![w.clone()],
        manifest::parse_radii(radius).unwrap(),
        seeds,
        d.join("reference"),
    );
    reference.planner = Some(PlannerKind::Prrt.into());
    reference.disturbance = DisturbancePreset::None;
    reference.jobs = 2;
    let r = sweep::run_study(&reference).unwrap();
    let got: Vec<EpisodeRow> = rows(&out).iter().map(|r| r.deterministic()).collect();
    let want: Vec<EpisodeRow> = rows(&d.join("reference"))
        .iter()
        .map(|r| r.deterministic())
        .collect();
    let mut keys: Vec<_> = got.iter().map(|r| r.key()).collect();
    keys.dedup();
    assert_eq!(keys.len(), r.total, "every episode exactly once");
    assert_eq!(got.len(), r.total);
    assert_eq!(
        got, want,
        "identical rows to an uninterrupted run (both sorted)"
    );
    let _ = std::fs::remove_dir_all(&d);
    (r.total, hits, on_disk)
}

#[test]
fn sigkilled_study_resumes_to_every_episode_once_with_identical_rows() {
    // 10 radii × 30 seeds = 300 episodes, 6 kills
    let (n, hits, on_disk) = soak("soak", "1.0:1.9:0.1", 30, 6, 900, 0x5eed);
    assert_eq!(n, 300);
    assert!(
        hits > 0,
        "at least one kill hit a running study ({on_disk:?})"
    );
    eprintln!(
        "soak: {n} episodes, {hits} of 6 kills hit a running study, rows on disk at each kill {on_disk:?}"
    );
}

/// The full scale: `scripts/soak.sh` (≥ 10 000 episodes; PRRTC_SOAK_SEEDS,
/// PRRTC_SOAK_KILLS, PRRTC_SOAK_MAX_KILL_MS, PRRTC_SOAK_SEED override).
#[test]
#[ignore]
fn soak_full_scale() {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let seeds = env("PRRTC_SOAK_SEEDS", 1000) as usize;
    let kills = env("PRRTC_SOAK_KILLS", 40) as usize;
    let max_ms = env("PRRTC_SOAK_MAX_KILL_MS", 8000);
    let seed = env("PRRTC_SOAK_SEED", 0x5eed);
    let t = std::time::Instant::now();
    let (n, hits, on_disk) = soak("soakfull", "1.0:1.9:0.1", seeds, kills, max_ms, seed);
    eprintln!(
        "soak: {n} episodes, {kills} kills ({hits} hit a running study), rows on disk at each kill {on_disk:?}, {:.0} s",
        t.elapsed().as_secs_f64()
    );
}

/// `study --out DIR` where DIR is not empty and holds no study (a `summary.csv` of the
/// user's) is refused like `study merge --out`, and DIR is left as it was; a new, empty or
/// header-only directory is fine.
#[test]
fn a_study_refuses_an_out_holding_other_files() {
    let d = tmp("studyout");
    let w = world(&d, |t| t.to_string());
    let out = d.join("mine");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("summary.csv"), "mine\n").unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(m.contains("is not empty (\"summary.csv\""), "{m}");
    assert_eq!(
        std::fs::read_to_string(out.join("summary.csv")).unwrap(),
        "mine\n"
    );
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 1, "nothing added");
    // an empty directory, or one with a header-only episodes.csv, is a new study
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(empty.join("episodes.csv"), csvio::header_line()).unwrap();
    assert_eq!(sweep::run_study(&opts(&w, &empty)).unwrap().ran, 4);
    let _ = std::fs::remove_dir_all(&d);
}

/// Resume checks what a row's columns say, beyond their types: an unknown outcome, an
/// `incidents` count that is not the number of `incident_list` entries, a bad percent
/// escape in `incident_list` or `replan_causes`, a world or radius index the study does not
/// have — each refused (exit 2) naming the file, the line and the column. Merge reads rows
/// the same way.
#[test]
fn resume_refuses_rows_whose_values_are_not_an_episode_naming_line_and_column() {
    let d = tmp("values");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    let csv = out.join("episodes.csv");
    let orig = std::fs::read_to_string(&csv).unwrap();
    let row = rows(&out)[1].clone();
    type Edit = Box<dyn Fn(&mut EpisodeRow)>;
    let edits: Vec<(Edit, &str, &str)> = vec![
        (
            Box::new(|r| r.outcome = "banana".into()),
            "column outcome",
            "\"banana\" is not an outcome",
        ),
        (
            Box::new(|r| r.incidents += 1),
            "column incidents",
            "but incident_list holds",
        ),
        (
            Box::new(|r| {
                r.incidents = 1;
                r.incident_list = "collision:bl%ZZock:1:2:3".into();
            }),
            "column incident_list",
            "bad percent escape",
        ),
        (
            Box::new(|r| {
                r.incidents = 1;
                r.incident_list = "explosion:block:1:2:3".into();
            }),
            "column incident_list",
            "\"explosion\"",
        ),
        (
            Box::new(|r| r.replan_causes = "a%2".into()),
            "column replan_causes",
            "bad percent escape",
        ),
        (
            Box::new(|r| r.world = "elsewhere".into()),
            "column world",
            "is not a world of this study",
        ),
        (
            Box::new(|r| r.radius_index = 7),
            "column radius_index",
            "this study has 2 radii",
        ),
    ];
    for (edit, column, why) in &edits {
        let mut r = row.clone();
        edit(&mut r);
        let mut lines: Vec<String> = orig.lines().map(String::from).collect();
        lines[2] = String::from_utf8(r.to_line())
            .unwrap()
            .trim_end()
            .to_string();
        std::fs::write(&csv, lines.join("\n") + "\n").unwrap();
        let m = input_err(sweep::run_study(&opts(&w, &out)));
        assert!(
            m.contains("episodes.csv")
                && m.contains("line 3")
                && m.contains(column)
                && m.contains(why),
            "{column}: {m}"
        );
        let m = match sweep::merge(std::slice::from_ref(&out), &d.join("merged")) {
            Err(StudyError::Input(m)) => m,
            other => panic!("{other:?}"),
        };
        assert!(
            m.contains("line 3") && m.contains(column),
            "merge {column}: {m}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// An `episodes.csv` with a second name (a hard link) is refused like a symbolic link:
/// appending would change the other file too.
#[cfg(unix)]
#[test]
fn a_hard_linked_episodes_csv_is_refused_and_the_other_name_untouched() {
    let d = tmp("hardlink");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    let mut o = opts(&w, &out);
    o.seeds = 1;
    sweep::run_study(&o).unwrap();
    let other = d.join("other.csv");
    std::fs::hard_link(out.join("episodes.csv"), &other).unwrap();
    let before = std::fs::read(&other).unwrap();
    o.seeds = 2;
    let m = input_err(sweep::run_study(&o));
    assert!(m.contains("a hard link"), "{m}");
    assert_eq!(std::fs::read(&other).unwrap(), before);
    let _ = std::fs::remove_dir_all(&d);
}

/// `study.json` is read only as a regular file: a symbolic link, a directory or a FIFO is
/// refused (a FIFO would block the read forever); a non-integer `version` and an unknown
/// field are refused with a message saying so.
#[cfg(unix)]
#[test]
fn a_study_json_that_is_a_link_a_directory_a_fifo_or_not_ours_is_refused() {
    let d = tmp("manifestkind");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    let manifest = out.join("study.json");
    let good = std::fs::read_to_string(&manifest).unwrap();
    let kept = d.join("kept.json");
    std::fs::write(&kept, &good).unwrap();
    std::fs::remove_file(&manifest).unwrap();
    std::os::unix::fs::symlink(&kept, &manifest).unwrap();
    assert!(input_err(sweep::run_study(&opts(&w, &out))).contains("a symbolic link"));
    std::fs::remove_file(&manifest).unwrap();
    std::fs::create_dir(&manifest).unwrap();
    assert!(input_err(sweep::run_study(&opts(&w, &out))).contains("a directory"));
    std::fs::remove_dir(&manifest).unwrap();
    let status = Command::new("mkfifo").arg(&manifest).status().unwrap();
    assert!(status.success());
    assert!(input_err(sweep::run_study(&opts(&w, &out))).contains("not a regular file"));
    std::fs::remove_file(&manifest).unwrap();
    let v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let version = v["version"].as_u64().unwrap();
    std::fs::write(
        &manifest,
        good.replace(
            &format!("\"version\": {version}"),
            &format!("\"version\": {version}.0"),
        ),
    )
    .unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(m.contains("is not a format number"), "{m}");
    std::fs::write(&manifest, good.replacen('{', "{\n  \"extra\": 1,", 1)).unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(m.contains("unknown field `extra`"), "{m}");
    std::fs::write(&manifest, &good).unwrap();
    assert_eq!(sweep::run_study(&opts(&w, &out)).unwrap().ran, 0);
    let _ = std::fs::remove_dir_all(&d);
}

/// Resuming with another build, disturbance preset, shard or planner than the manifest's is
/// refused (exit 2) saying what differs, and the rows are left as they were. (Another
/// tracker: `plugins::outside_controllers_run_through_an_episode_closed_loop_compare_and_a_study`.)
#[test]
fn resume_refuses_another_build_preset_shard_or_planner() {
    let d = tmp("mismatch");
    let w = world(&d, |t| t.to_string());
    let out = d.join("out");
    sweep::run_study(&opts(&w, &out)).unwrap();
    let before = std::fs::read(out.join("episodes.csv")).unwrap();
    let mut light = opts(&w, &out);
    light.disturbance = DisturbancePreset::Light;
    let mut shard = opts(&w, &out);
    shard.shard = Some(Shard { k: 1, n: 2 });
    let mut rrt = opts(&w, &out);
    rrt.planner = Some(PlannerKind::Rrt.into());
    for (o, want) in [
        (light, "its --disturbance is none, asked for light"),
        (shard, "its --shard is none, asked for 1/2"),
        (rrt, "ran planner prrt, asked for rrt"),
    ] {
        let m = input_err(sweep::run_study(&o));
        assert!(
            m.contains("holds a different study") && m.contains(want),
            "{want}: {m}"
        );
    }
    let manifest = out.join("study.json");
    let good = std::fs::read_to_string(&manifest).unwrap();
    let v: serde_json::Value = serde_json::from_str(&good).unwrap();
    let build = v["build"].as_str().unwrap().to_string();
    std::fs::write(&manifest, good.replace(&build, "prrtc 0.0.1")).unwrap();
    let m = input_err(sweep::run_study(&opts(&w, &out)));
    assert!(m.contains("it was written by prrtc 0.0.1"), "{m}");
    assert_eq!(std::fs::read(out.join("episodes.csv")).unwrap(), before);
    let _ = std::fs::remove_dir_all(&d);
}

/// The progress output of a study with a wall-time budget says its results depend on the
/// machine; a study without one says nothing of the kind.
#[test]
fn the_progress_output_repeats_the_machine_dependent_note() {
    use std::sync::{Arc, Mutex};
    let notes = |w: &Path, out: &Path| {
        let got = Arc::new(Mutex::new(Vec::new()));
        let g = Arc::clone(&got);
        let mut o = opts(w, out);
        o.progress = Some(sweep::ProgressSink(Arc::new(
            move |p: &sweep::StudyProgress| {
                if let sweep::StudyProgress::Note(n) = p {
                    g.lock().unwrap().push(n.clone());
                }
            },
        )));
        sweep::run_study(&o).unwrap();
        got.lock().unwrap().clone()
    };
    let d = tmp("mdnote");
    let timed = world(&d, |t| {
        t.replace("sim: (", "planner: (max_time_ms: 500.0),\n    sim: (")
    });
    let n = notes(&timed, &d.join("a"));
    assert!(
        n.iter().any(|n| n.contains("results depend on the machine") && n.contains("machine_dependent")),
        "{n:?}"
    );
    std::fs::create_dir_all(d.join("p")).unwrap();
    let plain = world(&d.join("p"), |t| t.to_string());
    let n = notes(&plain, &d.join("b"));
    assert!(
        !n.iter().any(|n| n.contains("depend on the machine")),
        "{n:?}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// `study merge` refuses two inputs holding the same episode with different results,
/// naming both files, and writes nothing; identical duplicates merge to one row.
#[test]
fn merge_refuses_conflicting_duplicates_across_inputs() {
    let d = tmp("mergedup");
    let w = world(&d, |t| t.to_string());
    let (a, b) = (d.join("a"), d.join("b"));
    sweep::run_study(&opts(&w, &a)).unwrap();
    copy_dir(&a, &b);
    let r = sweep::merge(&[a.clone(), b.clone()], &d.join("same")).unwrap();
    assert_eq!((r.rows, r.missing), (4, 0));
    let mut rs = rows(&b);
    rs[3].driven_length_m += 0.5;
    std::fs::write(b.join("episodes.csv"), csvio::rows_text(&rs)).unwrap();
    let out = d.join("m");
    let m = match sweep::merge(&[a.clone(), b.clone()], &out) {
        Err(StudyError::Input(m)) => m,
        other => panic!("{other:?}"),
    };
    assert!(
        m.contains("different results")
            && m.contains(&a.display().to_string())
            && m.contains(&b.display().to_string()),
        "{m}"
    );
    assert!(!out.exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&d);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

/// Rows of another shard of the same study (appended to a shard's file) are episodes
/// outside this directory's set: kept in the file, never counted, and reported.
#[test]
fn rows_of_another_shard_are_kept_but_not_counted() {
    use std::sync::{Arc, Mutex};
    let d = tmp("othershard");
    let w = world(&d, |t| t.to_string());
    let (s1, s2) = (d.join("s1"), d.join("s2"));
    let mut o1 = opts(&w, &s1);
    o1.shard = Some(Shard { k: 1, n: 2 });
    let mut o2 = opts(&w, &s2);
    o2.shard = Some(Shard { k: 2, n: 2 });
    sweep::run_study(&o1).unwrap();
    sweep::run_study(&o2).unwrap();
    let mut text = std::fs::read_to_string(s1.join("episodes.csv")).unwrap();
    let theirs = std::fs::read_to_string(s2.join("episodes.csv")).unwrap();
    for l in theirs.lines().skip(1) {
        text.push_str(l);
        text.push('\n');
    }
    std::fs::write(s1.join("episodes.csv"), &text).unwrap();
    let got = Arc::new(Mutex::new(Vec::new()));
    let g = Arc::clone(&got);
    o1.progress = Some(sweep::ProgressSink(Arc::new(
        move |p: &sweep::StudyProgress| {
            if let sweep::StudyProgress::Note(n) = p {
                g.lock().unwrap().push(n.clone());
            }
        },
    )));
    let r = sweep::run_study(&o1).unwrap();
    assert_eq!((r.total, r.skipped, r.ran), (2, 2, 0));
    assert_eq!(r.summary.iter().map(|s| s.episodes).sum::<usize>(), 2);
    assert_eq!(
        rows(&s1).len(),
        4,
        "the other shard's rows stay in the file"
    );
    let notes = got.lock().unwrap().clone();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("2 row(s) of episodes outside this study's set")),
        "{notes:?}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
