//! A study's summary: one row per world × radius (`summary.csv`), Wilson intervals, the
//! smallest radius without obstacle incidents, and the printed table.

use std::collections::BTreeMap;

use serde::Serialize;

use super::manifest::{Manifest, sort_key};
use crate::io::csvio::EpisodeRow;
use crate::stats::percentile;

/// One row of `summary.csv`: a world × radius.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SummaryRow {
    /// World name.
    pub world: String,
    /// Safety radius [m].
    pub safety_radius_m: f64,
    /// Episodes.
    pub episodes: usize,
    /// Fraction reached without incident.
    pub success_rate: f64,
    /// Fraction that ended in an incident (collision, pothole or off-road).
    pub incident_rate: f64,
    /// Wilson 95 % interval of the incident rate, low end.
    pub incident_rate_lo95: f64,
    /// Wilson 95 % interval of the incident rate, high end.
    pub incident_rate_hi95: f64,
    /// Fraction that ended in a collision.
    pub collision_rate: f64,
    /// Wilson 95 % interval of the collision rate, low end.
    pub collision_rate_lo95: f64,
    /// Wilson 95 % interval of the collision rate, high end.
    pub collision_rate_hi95: f64,
    /// Fraction that ended over a pothole.
    pub pothole_rate: f64,
    /// Fraction that ended on a curb.
    pub off_road_rate: f64,
    /// Fraction that timed out.
    pub timeout_rate: f64,
    /// Fraction that found no path.
    pub no_path_rate: f64,
    /// Share of episodes whose start was invalid at this radius (ended at t = 0).
    pub invalid_start_rate: f64,
    /// Mean over episodes of the max cross-track error [m].
    pub cross_track_error_max_mean_m: Option<f64>,
    /// 5th percentile over episodes of the max cross-track error [m].
    pub cross_track_error_max_p5_m: Option<f64>,
    /// 95th percentile over episodes of the max cross-track error [m].
    pub cross_track_error_max_p95_m: Option<f64>,
    /// Mean RMS cross-track error [m].
    pub cross_track_error_rms_mean_m: Option<f64>,
    /// Mean min clearance [m] (over the episodes that had an obstacle in range).
    pub min_clearance_mean_m: Option<f64>,
    /// Smallest min clearance [m].
    pub min_clearance_min_m: Option<f64>,
    /// Mean time to goal over reached episodes [s] (empty when none).
    pub time_to_goal_mean_s: Option<f64>,
    /// Mean first-plan path length [m].
    pub path_length_mean_m: Option<f64>,
    /// Share of episodes that planned at least once at the escape radius w/2 (their start
    /// was invalid under r_s; see `episode::ReplanPolicy`).
    pub escape_rate: f64,
    /// Mean metres driven in a lane of the opposite direction [m] (over episodes in worlds
    /// with lanes; empty without).
    pub wrong_lane_mean_m: Option<f64>,
    /// Mean RMS distance to the route away from obstacles [m] (empty without a route).
    pub lane_offset_rms_mean_m: Option<f64>,
    /// Mean steering reversals per 100 m.
    pub steer_reversals_per_100m_mean: Option<f64>,
    /// Mean of the episodes' mean speeds [m/s].
    pub mean_speed_mean_mps: Option<f64>,
    /// Episodes contributing to `time_to_goal_mean_s` (reached ones).
    pub time_to_goal_n: usize,
    /// Episodes contributing to the `min_clearance_*` columns (an obstacle was in range).
    pub min_clearance_n: usize,
    /// Episodes contributing to `wrong_lane_mean_m`.
    pub wrong_lane_n: usize,
    /// Episodes contributing to `lane_offset_rms_mean_m`.
    pub lane_offset_rms_n: usize,
    /// Metric values left out of the means and percentiles because they were not finite
    /// (NaN or ±inf in `episodes.csv`; 0 normally). A mean with no finite value is empty.
    pub nonfinite_values: usize,
    /// Whether the world sets a wall-time budget per plan (`planner.max_time_ms`): its
    /// rows then depend on the machine and its load and are not reproducible.
    pub machine_dependent: bool,
}

/// Wilson score interval for `k` successes of `n` at 95 % (z = 1.96).
pub fn wilson(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.96f64;
    let n_f = n as f64;
    let p = k as f64 / n_f;
    let den = 1.0 + z * z / n_f;
    let c = (p + z * z / (2.0 * n_f)) / den;
    let h = z * (p * (1.0 - p) / n_f + z * z / (4.0 * n_f * n_f)).sqrt() / den;
    ((c - h).max(0.0), (c + h).min(1.0))
}

/// The mean of the finite values (`None` when there is none), counting the non-finite ones
/// into `dropped`.
fn mean(v: impl Iterator<Item = f64>, dropped: &mut usize) -> Option<f64> {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| {
        if x.is_finite() {
            (s + x, n + 1)
        } else {
            *dropped += 1;
            (s, n)
        }
    });
    let m = s / n as f64;
    (n > 0 && m.is_finite()).then_some(m)
}

/// The per world × radius summary of sorted rows (radii with no row are left out).
pub fn summarize(m: &Manifest, rows: &[EpisodeRow]) -> Vec<SummaryRow> {
    let mut groups: BTreeMap<(usize, usize), Vec<&EpisodeRow>> = BTreeMap::new();
    let wk = sort_key(m);
    for r in rows {
        if let Some(&w) = wk.get(&r.world) {
            groups.entry((w, r.radius_index)).or_default().push(r);
        }
    }
    groups
        .into_iter()
        .map(|((w, ri), g)| {
            let n = g.len();
            let count = |o: &str| g.iter().filter(|r| r.outcome == o).count();
            let rate = |k: usize| k as f64 / n as f64;
            let incidents = g.iter().filter(|r| r.is_incident()).count();
            let collisions = count("collision");
            let (ilo, ihi) = wilson(incidents, n);
            let (clo, chi) = wilson(collisions, n);
            let mut bad = 0usize;
            let mut xmax: Vec<f64> = g.iter().map(|r| r.cross_track_error_max_m).collect();
            bad += xmax.iter().filter(|x| !x.is_finite()).count();
            xmax.retain(|x| x.is_finite());
            xmax.sort_by(f64::total_cmp);
            let pct = |q: f64| (!xmax.is_empty()).then(|| percentile(&xmax, q));
            // −1: no obstacle was ever in the world
            let clear: Vec<f64> = g
                .iter()
                .map(|r| r.min_clearance_m)
                .filter(|c| c.is_nan() || *c >= 0.0)
                .collect();
            let clear_n = clear.iter().filter(|c| c.is_finite()).count();
            let ttg: Vec<f64> = g.iter().filter_map(|r| r.time_to_goal_s).collect();
            let wrong: Vec<f64> = g.iter().filter_map(|r| r.wrong_lane_m).collect();
            let offs: Vec<f64> = g.iter().filter_map(|r| r.lane_offset_rms_m).collect();
            let finite_n = |v: &[f64]| v.iter().filter(|x| x.is_finite()).count();
            SummaryRow {
                world: m.worlds[w].name.clone(),
                safety_radius_m: m.radii.get(ri).copied().unwrap_or(g[0].safety_radius_m),
                episodes: n,
                success_rate: rate(
                    g.iter()
                        .filter(|r| r.outcome == "reached" && r.incidents == 0)
                        .count(),
                ),
                incident_rate: rate(incidents),
                incident_rate_lo95: ilo,
                incident_rate_hi95: ihi,
                collision_rate: rate(collisions),
                collision_rate_lo95: clo,
                collision_rate_hi95: chi,
                pothole_rate: rate(count("pothole")),
                off_road_rate: rate(count("off_road")),
                timeout_rate: rate(count("timeout")),
                no_path_rate: rate(count("no_path")),
                invalid_start_rate: rate(count("invalid_start")),
                cross_track_error_max_mean_m: mean(xmax.iter().copied(), &mut 0),
                cross_track_error_max_p5_m: pct(0.05),
                cross_track_error_max_p95_m: pct(0.95),
                cross_track_error_rms_mean_m: mean(
                    g.iter().map(|r| r.cross_track_error_rms_m),
                    &mut bad,
                ),
                min_clearance_mean_m: mean(clear.iter().copied(), &mut bad),
                min_clearance_min_m: clear
                    .iter()
                    .copied()
                    .filter(|c| c.is_finite())
                    .reduce(f64::min),
                time_to_goal_mean_s: mean(ttg.iter().copied(), &mut bad),
                path_length_mean_m: mean(g.iter().map(|r| r.path_length_m), &mut bad),
                escape_rate: rate(g.iter().filter(|r| r.escape_plans > 0).count()),
                wrong_lane_mean_m: mean(wrong.iter().copied(), &mut bad),
                lane_offset_rms_mean_m: mean(offs.iter().copied(), &mut bad),
                steer_reversals_per_100m_mean: mean(
                    g.iter().map(|r| r.steer_reversals_per_100m),
                    &mut bad,
                ),
                mean_speed_mean_mps: mean(g.iter().map(|r| r.mean_speed_mps), &mut bad),
                time_to_goal_n: finite_n(&ttg),
                min_clearance_n: clear_n,
                wrong_lane_n: finite_n(&wrong),
                lane_offset_rms_n: finite_n(&offs),
                nonfinite_values: bad,
                machine_dependent: m.worlds[w].max_time_ms.is_some(),
            }
        })
        .collect()
}

/// `summary.csv` text: the header, then one line per row (the header alone without rows,
/// e.g. for an empty shard, as `episodes.csv` has).
pub fn summary_csv(rows: &[SummaryRow]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let dummy = [SummaryRow::default()];
    for r in if rows.is_empty() { &dummy[..] } else { rows } {
        w.serialize(r).expect("serialising to memory");
    }
    let text =
        String::from_utf8(w.into_inner().expect("flushing to memory")).expect("CSV is UTF-8");
    if rows.is_empty() {
        // the header line only (serde's CSV writer takes its header from a row)
        return text
            .lines()
            .next()
            .map_or(String::new(), |h| format!("{h}\n"));
    }
    text
}

/// A zero-incident radius: (radius [m], episodes there, 95 % upper bound on the rate).
pub type ZeroIncident = (f64, usize, f64);

/// Per world: the smallest radius from which on every studied radius had zero incidents,
/// with its episode count and the exact one-sided 95 % upper bound 1 − 0.05^(1/n) on the
/// incident rate at that radius.
pub fn zero_incident_radii(m: &Manifest, s: &[SummaryRow]) -> Vec<(String, Option<ZeroIncident>)> {
    m.worlds
        .iter()
        .map(|w| {
            let mine: Vec<&SummaryRow> = s.iter().filter(|r| r.world == w.name).collect();
            let mut best = None;
            for r in mine.iter().rev() {
                if r.incident_rate > 0.0 {
                    break;
                }
                best = Some((
                    r.safety_radius_m,
                    r.episodes,
                    1.0 - 0.05f64.powf(1.0 / r.episodes as f64),
                ));
            }
            (w.name.clone(), best)
        })
        .collect()
}

/// A right-aligned table cell of `width` with `prec` decimals; `-` when empty.
fn cell(v: Option<f64>, prec: usize) -> String {
    match v {
        Some(x) => format!("{x:.prec$}"),
        None => "-".into(),
    }
}

/// The column names of the printed table: per-episode figures aggregated over the episodes
/// of a world × radius say how (`mean_xte_max`: the mean over episodes of each episode's
/// largest |cross-track error|).
pub const TABLE_HEADER: &[&str] = &[
    "world",
    "r_s_m",
    "n",
    "success",
    "incidents [95%]",
    "collis",
    "pothole",
    "offroad",
    "mean_xte_max",
    "p95_xte_max",
    "mean_clr_min",
    "min_clr_min",
    "mean_ttg_s",
    "escape",
];

/// The printed table and zero-incident lines.
pub fn table(m: &Manifest, s: &[SummaryRow]) -> String {
    let pct = |x: f64| format!("{:.0}%", x * 100.0);
    let rows: Vec<Vec<String>> = s
        .iter()
        .map(|r| {
            vec![
                r.world.clone(),
                format!("{:.2}", r.safety_radius_m),
                r.episodes.to_string(),
                pct(r.success_rate),
                format!(
                    "{:>4} [{:>3.0}–{:>3.0}%]",
                    pct(r.incident_rate),
                    r.incident_rate_lo95 * 100.0,
                    r.incident_rate_hi95 * 100.0
                ),
                pct(r.collision_rate),
                pct(r.pothole_rate),
                pct(r.off_road_rate),
                cell(r.cross_track_error_max_mean_m, 3),
                cell(r.cross_track_error_max_p95_m, 3),
                cell(r.min_clearance_mean_m, 3),
                cell(r.min_clearance_min_m, 3),
                cell(r.time_to_goal_mean_s, 1),
                pct(r.escape_rate),
            ]
        })
        .collect();
    let mut t = super::table::align(TABLE_HEADER, &rows);
    if !s.is_empty() {
        t.push_str(
            "per world × radius over its episodes: mean_/p95_xte_max = mean / 95th percentile of each episode's largest |cross-track error| [m]; mean_/min_clr_min = mean / smallest of each episode's min clearance [m]; mean_ttg_s over reached episodes\n",
        );
    }
    if s.is_empty() {
        t.push_str(&match m.shard {
            Some(sh) => format!(
                "shard {}/{} holds no episodes: the study has {} (its shards beyond {} are empty)\n",
                sh.k,
                sh.n,
                m.all_episodes().len(),
                m.all_episodes().len()
            ),
            None => "no episodes\n".to_string(),
        });
        return t;
    }
    if m.machine_dependent {
        t.push_str(
            "note: a world sets planner.max_time_ms (a wall-time budget per plan): these results depend on the machine, its load and --jobs, and are not reproducible\n",
        );
    }
    for (w, z) in zero_incident_radii(m, s) {
        let shown = crate::io::text::plain_name(&w);
        if !s.iter().any(|r| r.world == w) {
            let w = shown;
            t.push_str(&format!("{w}: no episodes here\n"));
            continue;
        }
        let w = shown;
        match z {
            Some((r, n, ub)) => t.push_str(&format!(
                "{w}: zero incidents from r_s = {r:.2} m on ({} at that radius; incident rate < {:.1} % at 95 % confidence)\n",
                crate::io::text::count(n, "episode", "episodes"),
                ub * 100.0
            )),
            None => t.push_str(&format!(
                "{w}: incidents at the largest radius studied; no zero-incident radius\n"
            )),
        }
    }
    t
}
