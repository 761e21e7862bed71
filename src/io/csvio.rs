//! `episodes.csv`: one row per closed-loop episode of a study, appended whole as episodes
//! finish, read back for resuming, merging and summarising.
//!
//! Floats are written in Rust's shortest round-trip form, so a row read back is bit-identical
//! to the one written. Every column but the `timing_*` ones is deterministic for a given
//! (world, planner, disturbance, radius, seed).

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::episode::Summary;

/// Why a CSV file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    /// I/O on a file (the OS's reason is in the message, not also a source, so it is
    /// printed once).
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: String,
        /// Cause.
        cause: std::io::Error,
    },
    /// A malformed row or header.
    #[error("{path}: {msg}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        msg: String,
    },
    /// The path is a symbolic link, a directory or a special file: prrtc reads and writes
    /// `episodes.csv` and `study.json` only as regular files, never through a link (a FIFO
    /// would also block a read forever).
    #[error(
        "{path}: is {what}; prrtc reads and writes study files only as regular files, never through a link; replace it with a regular file or choose another --out"
    )]
    NotRegular {
        /// The file.
        path: String,
        /// What it is instead.
        what: &'static str,
    },
}

impl CsvError {
    /// Whether the error is bad input (a malformed or unusable file, exit code 2) rather than
    /// an I/O failure.
    pub fn is_input(&self) -> bool {
        !matches!(self, CsvError::Io { .. })
    }
}

/// The number of names (hard links) of a file (1 where the platform does not tell).
fn links(m: &std::fs::Metadata) -> u64 {
    #[cfg(unix)]
    {
        std::os::unix::fs::MetadataExt::nlink(m)
    }
    #[cfg(not(unix))]
    {
        let _ = m;
        1
    }
}

/// Whether `path` is a regular file with one name (`Ok(true)`), absent (`Ok(false)`), or
/// something else (a symbolic link — even to a regular file —, a hard link with another
/// name, a directory, a FIFO, a device: an error).
pub fn regular_or_absent(path: &Path) -> Result<bool, CsvError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_file() && links(&m) > 1 => Err(CsvError::NotRegular {
            path: path.display().to_string(),
            what: "a hard link (the file has another name too, which appending would change)",
        }),
        Ok(m) if m.file_type().is_file() => Ok(true),
        Ok(m) => Err(CsvError::NotRegular {
            path: path.display().to_string(),
            what: if m.file_type().is_symlink() {
                "a symbolic link"
            } else if m.is_dir() {
                "a directory"
            } else {
                "not a regular file"
            },
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(io_err(path)(e)),
    }
}

/// Percent-encodes the separators of the list columns in a name: `%` → `%25`, `:` → `%3A`,
/// `;` → `%3B` (nothing else changes), so `incident_list` and `replan_causes` split
/// unambiguously on `;` and `:`. [`decode_name`] inverts it.
pub fn encode_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        match c {
            '%' => out.push_str("%25"),
            ':' => out.push_str("%3A"),
            ';' => out.push_str("%3B"),
            c => out.push(c),
        }
    }
    out
}

/// Decodes [`encode_name`]: `%25`, `%3A`, `%3B` (either case); any other `%` sequence is an
/// error.
pub fn decode_name(s: &str) -> Result<String, String> {
    let mut out = String::with_capacity(s.len());
    let mut rest = s;
    while let Some(i) = rest.find('%') {
        out.push_str(&rest[..i]);
        let code = rest.get(i + 1..i + 3).unwrap_or("");
        out.push(match code.to_ascii_uppercase().as_str() {
            "25" => '%',
            "3A" => ':',
            "3B" => ';',
            _ => return Err(format!("bad percent escape {:?} in {s:?}", &rest[i..])),
        });
        rest = &rest[i + 3..];
    }
    out.push_str(rest);
    Ok(out)
}

/// One entry of the `incident_list` column.
#[derive(Debug, Clone, PartialEq)]
pub struct IncidentEntry {
    /// `collision`, `pothole` or `off_road`.
    pub kind: String,
    /// The obstacle's name (decoded), or `curb`.
    pub obstacle: String,
    /// Sim time [s].
    pub t: f64,
    /// Rear-axle x [m].
    pub x: f64,
    /// Rear-axle y [m].
    pub y: f64,
}

/// The `incident_list` text of incidents: `kind:obstacle:t:x:y` joined by `;`, the
/// obstacle name percent-encoded by [`encode_name`].
pub fn encode_incidents(incidents: &[crate::sim::Incident]) -> String {
    incidents
        .iter()
        .map(|i| {
            let kind = i.kind.name();
            format!(
                "{kind}:{}:{}:{}:{}",
                encode_name(&i.obstacle),
                i.time,
                i.x,
                i.y
            )
        })
        .collect::<Vec<_>>()
        .join(";")
}

/// Parses an `incident_list` cell (the inverse of [`encode_incidents`]).
pub fn parse_incident_list(s: &str) -> Result<Vec<IncidentEntry>, String> {
    if s.is_empty() {
        return Ok(Vec::new());
    }
    s.split(';')
        .map(|e| {
            let f: Vec<&str> = e.split(':').collect();
            let [kind, obstacle, t, x, y] = f[..] else {
                return Err(format!("incident {e:?}: expected kind:obstacle:t:x:y"));
            };
            let num = |v: &str| {
                v.parse::<f64>()
                    .map_err(|_| format!("incident {e:?}: {v:?} is not a number"))
            };
            Ok(IncidentEntry {
                kind: kind.to_string(),
                obstacle: decode_name(obstacle)?,
                t: num(t)?,
                x: num(x)?,
                y: num(y)?,
            })
        })
        .collect()
}

/// The `replan_causes` text: the names percent-encoded by [`encode_name`], joined by `;`.
pub fn encode_name_list(names: &[String]) -> String {
    names
        .iter()
        .map(|n| encode_name(n))
        .collect::<Vec<_>>()
        .join(";")
}

/// Parses a `replan_causes` cell (the inverse of [`encode_name_list`]).
pub fn parse_name_list(s: &str) -> Result<Vec<String>, String> {
    if s.is_empty() {
        return Ok(Vec::new());
    }
    s.split(';').map(decode_name).collect()
}

/// One row of `episodes.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRow {
    /// World name.
    pub world: String,
    /// Index of the radius in the study's radius list.
    pub radius_index: usize,
    /// Seed index 0..N−1.
    pub seed_index: usize,
    /// Safety radius r_s [m].
    pub safety_radius_m: f64,
    /// Planner name.
    pub planner: String,
    /// Disturbance preset name (`world` = as the world sets them).
    pub disturbance: String,
    /// The episode seed derived from (world, radius index, seed index).
    pub seed: u64,
    /// Outcome name.
    pub outcome: String,
    /// Time to goal [s] (empty unless reached).
    pub time_to_goal_s: Option<f64>,
    /// Simulated time [s].
    pub sim_time_s: f64,
    /// Largest |cross-track error| [m].
    pub cross_track_error_max_m: f64,
    /// RMS cross-track error [m].
    pub cross_track_error_rms_m: f64,
    /// 95th percentile of |cross-track error| [m].
    pub cross_track_error_p95_m: f64,
    /// Largest |heading error| [rad].
    pub heading_error_max_rad: f64,
    /// RMS heading error [rad].
    pub heading_error_rms_rad: f64,
    /// Smallest footprint clearance [m] (−1 when no obstacle was ever in the world).
    pub min_clearance_m: f64,
    /// Number of incidents rapier reported.
    pub incidents: usize,
    /// The incidents, `kind:obstacle:t:x:y` joined by `;`, obstacle names percent-encoded
    /// ([`encode_name`]; read with [`parse_incident_list`]).
    pub incident_list: String,
    /// Plans after the first.
    pub replans: usize,
    /// Planning calls that found no path.
    pub failed_plans: usize,
    /// Plans made at the zero-margin escape radius w/2 because the start was invalid under
    /// r_s (see `episode::ReplanPolicy`).
    pub escape_plans: usize,
    /// Sampling iterations over all plans.
    pub planning_iterations: usize,
    /// Length of the first plan [m].
    pub path_length_m: f64,
    /// Distance driven [m].
    pub driven_length_m: f64,
    /// Metres driven in a lane of the opposite direction [m] (empty without lanes).
    pub wrong_lane_m: Option<f64>,
    /// RMS distance to the route away from obstacles [m] (empty without a route).
    pub lane_offset_rms_m: Option<f64>,
    /// Steering reversals per 100 m.
    pub steer_reversals_per_100m: f64,
    /// Mean speed [m/s].
    pub mean_speed_mps: f64,
    /// MPC ticks that fell back to braking.
    pub mpc_failures: u64,
    /// Obstacles that caused a replan, percent-encoded ([`encode_name`]) and joined by `;`
    /// (read with [`parse_name_list`]).
    pub replan_causes: String,
    /// Total planning wall time [ms] (not deterministic).
    pub timing_planning_ms_total: f64,
    /// Longest plan [ms] (not deterministic).
    pub timing_planning_ms_max: f64,
    /// Median MPC tick [ms] (not deterministic).
    pub timing_mpc_solve_ms_median: f64,
    /// Longest MPC tick [ms] (not deterministic).
    pub timing_mpc_solve_ms_max: f64,
    /// Episode wall time [ms] (not deterministic).
    pub timing_wall_ms: f64,
    /// The `prrtc run` command that reruns this episode (world path as the study was given
    /// it; see `study::rerun::rerun_command`). Derived from the row and the manifest, so it
    /// is rewritten when the study is finalized and ignored when rows are compared.
    #[serde(default)]
    pub rerun: String,
}

/// The column names of `episodes.csv`, in order.
pub const HEADER: &[&str] = &[
    "world",
    "radius_index",
    "seed_index",
    "safety_radius_m",
    "planner",
    "disturbance",
    "seed",
    "outcome",
    "time_to_goal_s",
    "sim_time_s",
    "cross_track_error_max_m",
    "cross_track_error_rms_m",
    "cross_track_error_p95_m",
    "heading_error_max_rad",
    "heading_error_rms_rad",
    "min_clearance_m",
    "incidents",
    "incident_list",
    "replans",
    "failed_plans",
    "escape_plans",
    "planning_iterations",
    "path_length_m",
    "driven_length_m",
    "wrong_lane_m",
    "lane_offset_rms_m",
    "steer_reversals_per_100m",
    "mean_speed_mps",
    "mpc_failures",
    "replan_causes",
    "timing_planning_ms_total",
    "timing_planning_ms_max",
    "timing_mpc_solve_ms_median",
    "timing_mpc_solve_ms_max",
    "timing_wall_ms",
    "rerun",
];

impl EpisodeRow {
    /// The row of an episode summary.
    pub fn from_summary(
        s: &Summary,
        radius_index: usize,
        seed_index: usize,
        disturbance: &str,
    ) -> Self {
        let incident_list = encode_incidents(&s.incidents);
        EpisodeRow {
            world: s.world.clone(),
            radius_index,
            seed_index,
            safety_radius_m: s.safety_radius_m,
            planner: s.planner.clone(),
            disturbance: disturbance.into(),
            seed: s.seed,
            outcome: s.outcome.name().into(),
            time_to_goal_s: s.time_to_goal_s,
            sim_time_s: s.sim_time_s,
            cross_track_error_max_m: s.cross_track_error_max_m,
            cross_track_error_rms_m: s.cross_track_error_rms_m,
            cross_track_error_p95_m: s.cross_track_error_p95_m,
            heading_error_max_rad: s.heading_error_max_rad,
            heading_error_rms_rad: s.heading_error_rms_rad,
            min_clearance_m: s.min_clearance_m,
            incidents: s.incidents.len(),
            incident_list,
            replans: s.replans,
            failed_plans: s.failed_plans,
            escape_plans: s.escape_plans,
            planning_iterations: s.planning_iterations,
            path_length_m: s.path_length_m,
            driven_length_m: s.driven_length_m,
            wrong_lane_m: s.wrong_lane_m,
            lane_offset_rms_m: s.lane_offset_rms_m,
            steer_reversals_per_100m: s.steer_reversals_per_100m,
            mean_speed_mps: s.mean_speed_mps,
            mpc_failures: s.mpc_failures,
            replan_causes: encode_name_list(&s.replan_causes),
            timing_planning_ms_total: s.timing.planning_ms_total,
            timing_planning_ms_max: s.timing.planning_ms_max,
            timing_mpc_solve_ms_median: s.timing.mpc_solve_ms_median,
            timing_mpc_solve_ms_max: s.timing.mpc_solve_ms_max,
            timing_wall_ms: s.timing.wall_ms,
            rerun: String::new(),
        }
    }

    /// Checks what the columns' types do not: the outcome is one of
    /// [`crate::episode::Outcome`]'s names, `incident_list` and `replan_causes` decode (no
    /// bad percent escape), every incident's kind is known and `incidents` counts the
    /// entries of `incident_list`. On failure: the column and why.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        if crate::episode::Outcome::from_name(&self.outcome).is_none() {
            let known: Vec<&str> = crate::episode::Outcome::ALL
                .iter()
                .map(|o| o.name())
                .collect();
            return Err((
                "outcome",
                format!(
                    "{:?} is not an outcome (expected one of {})",
                    self.outcome,
                    known.join(", ")
                ),
            ));
        }
        let list = parse_incident_list(&self.incident_list).map_err(|e| ("incident_list", e))?;
        if let Some(i) = list
            .iter()
            .find(|i| !matches!(i.kind.as_str(), "collision" | "pothole" | "off_road"))
        {
            return Err((
                "incident_list",
                format!(
                    "incident kind {:?} is not collision, pothole or off_road",
                    i.kind
                ),
            ));
        }
        if list.len() != self.incidents {
            return Err((
                "incidents",
                format!(
                    "{} incident(s), but incident_list holds {}",
                    self.incidents,
                    list.len()
                ),
            ));
        }
        parse_name_list(&self.replan_causes).map_err(|e| ("replan_causes", e))?;
        Ok(())
    }

    /// The episode key: (world, radius index, seed index).
    pub fn key(&self) -> (String, usize, usize) {
        (self.world.clone(), self.radius_index, self.seed_index)
    }

    /// The row with its wall-clock columns zeroed and its derived `rerun` column emptied:
    /// what must agree between two runs.
    pub fn deterministic(&self) -> EpisodeRow {
        EpisodeRow {
            rerun: String::new(),
            timing_planning_ms_total: 0.0,
            timing_planning_ms_max: 0.0,
            timing_mpc_solve_ms_median: 0.0,
            timing_mpc_solve_ms_max: 0.0,
            timing_wall_ms: 0.0,
            ..self.clone()
        }
    }

    /// Whether the rapier-reported outcome is an incident (collision, pothole, off-road).
    pub fn is_incident(&self) -> bool {
        matches!(self.outcome.as_str(), "collision" | "pothole" | "off_road")
    }

    /// The row as one complete CSV line (with its newline).
    pub fn to_line(&self) -> Vec<u8> {
        let mut w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Vec::new());
        w.serialize(self).expect("serialising to memory");
        w.into_inner().expect("flushing to memory")
    }
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> CsvError + '_ {
    move |cause| CsvError::Io {
        path: path.display().to_string(),
        cause,
    }
}

/// The header line (with its newline).
pub fn header_line() -> String {
    format!("{}\n", HEADER.join(","))
}

/// Parses CSV text with the `episodes.csv` header into rows.
pub fn parse_rows(text: &str, path: &Path) -> Result<Vec<EpisodeRow>, CsvError> {
    Ok(parse_rows_with_lines(text, path)?
        .into_iter()
        .map(|(_, r)| r)
        .collect())
}

/// Parses CSV text with the `episodes.csv` header into rows, each with the line its record
/// starts on (1-based; the header is line 1).
pub fn parse_rows_with_lines(text: &str, path: &Path) -> Result<Vec<(u64, EpisodeRow)>, CsvError> {
    let fmt = |msg: String| CsvError::Format {
        path: path.display().to_string(),
        msg,
    };
    let mut r = csv::ReaderBuilder::new().from_reader(text.as_bytes());
    let header = r.headers().map_err(|e| fmt(e.to_string()))?.clone();
    if header.iter().ne(HEADER.iter().copied()) {
        return Err(fmt(format!(
            "unexpected header {:?}; this file was not written by this version of `prrtc study`",
            header.iter().collect::<Vec<_>>().join(",")
        )));
    }
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| fmt(e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line());
        let row: EpisodeRow = rec
            .deserialize(Some(&header))
            .map_err(|e| fmt(format!("line {line}: {e}")))?;
        row.check()
            .map_err(|(column, why)| fmt(format!("line {line}, column {column}: {why}")))?;
        out.push((line, row));
    }
    Ok(out)
}

/// The length of the longest prefix of `bytes` that ends with a complete CSV record: just
/// after the last newline that is outside a quoted field (a `"` toggles quoting; the `""`
/// escape toggles twice). A record torn anywhere — inside a quoted field holding newlines
/// too — lies after it.
pub fn complete_prefix(bytes: &[u8]) -> usize {
    let mut quoted = false;
    let mut keep = 0;
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'"' => quoted = !quoted,
            b'\n' if !quoted => keep = i + 1,
            _ => {}
        }
    }
    keep
}

/// Reads `episodes.csv` (an absent file is empty). A torn last record (a write interrupted
/// by a crash or a full disk, cut anywhere, inside a quoted field too) is cut off the file
/// and not returned; the number of bytes cut is returned with the rows. A symbolic link or
/// any other non-regular file is refused ([`CsvError::NotRegular`]), never read or cut.
pub fn read_episodes(path: &Path) -> Result<(Vec<EpisodeRow>, usize), CsvError> {
    let (rows, cut) = read_episodes_with_lines(path)?;
    Ok((rows.into_iter().map(|(_, r)| r).collect(), cut))
}

/// [`read_episodes`] with each row's line number.
pub fn read_episodes_with_lines(path: &Path) -> Result<(Vec<(u64, EpisodeRow)>, usize), CsvError> {
    if !regular_or_absent(path)? {
        return Ok((Vec::new(), 0));
    }
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), 0)),
        Err(e) => return Err(io_err(path)(e)),
    };
    let keep = complete_prefix(&bytes);
    let cut = bytes.len() - keep;
    if cut > 0 {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io_err(path))?;
        f.set_len(keep as u64).map_err(io_err(path))?;
    }
    let text = std::str::from_utf8(&bytes[..keep]).map_err(|e| CsvError::Format {
        path: path.display().to_string(),
        msg: e.to_string(),
    })?;
    if text.is_empty() {
        return Ok((Vec::new(), cut));
    }
    Ok((parse_rows_with_lines(text, path)?, cut))
}

/// Appends whole rows to `episodes.csv`, one `write` call and a flush per row.
pub struct Appender {
    file: std::fs::File,
    path: std::path::PathBuf,
}

impl Appender {
    /// Opens `path` for appending, writing the header first when the file is empty. A
    /// symbolic link or other non-regular file is refused ([`CsvError::NotRegular`]).
    pub fn open(path: &Path) -> Result<Appender, CsvError> {
        regular_or_absent(path)?;
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io_err(path))?;
        let len = file.metadata().map_err(io_err(path))?.len();
        if len == 0 {
            file.write_all(header_line().as_bytes())
                .map_err(io_err(path))?;
        }
        Ok(Appender {
            file,
            path: path.to_path_buf(),
        })
    }

    /// Appends one row.
    pub fn append(&mut self, row: &EpisodeRow) -> Result<(), CsvError> {
        self.file
            .write_all(&row.to_line())
            .and_then(|_| self.file.flush())
            .map_err(io_err(&self.path))
    }
}

/// The whole file text for `rows` (header included).
pub fn rows_text(rows: &[EpisodeRow]) -> Vec<u8> {
    let mut out = header_line().into_bytes();
    for r in rows {
        out.extend(r.to_line());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Incident, IncidentKind};

    #[test]
    fn names_with_separators_round_trip_through_the_list_columns() {
        let names = ["a:b;c", "100%", "plain", "%3A", ";", ""];
        for n in names {
            assert_eq!(decode_name(&encode_name(n)).unwrap(), n);
            assert!(!encode_name(n).contains([':', ';']));
        }
        let incidents: Vec<Incident> = names
            .iter()
            .enumerate()
            .map(|(i, n)| Incident {
                time: i as f64 + 0.5,
                obstacle: n.to_string(),
                kind: [
                    IncidentKind::Collision,
                    IncidentKind::Pothole,
                    IncidentKind::Curb,
                ][i % 3],
                x: -1.25,
                y: 3.0,
            })
            .collect();
        let text = encode_incidents(&incidents);
        let back = parse_incident_list(&text).unwrap();
        assert_eq!(back.len(), names.len());
        for ((b, i), kind) in back
            .iter()
            .zip(&incidents)
            .zip(["collision", "pothole", "off_road"].iter().cycle())
        {
            assert_eq!(
                (b.obstacle.as_str(), b.kind.as_str()),
                (i.obstacle.as_str(), *kind)
            );
            assert_eq!((b.t, b.x, b.y), (i.time, i.x, i.y));
        }
        assert_eq!(parse_incident_list("").unwrap(), []);
        let causes: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        assert_eq!(parse_name_list(&encode_name_list(&causes)).unwrap(), causes);
        // an unencoded separator or a bad escape is an error, not a silent misreading
        assert!(parse_incident_list("collision:a:b:1:2:3").is_err());
        assert!(decode_name("50%").is_err() && decode_name("%zz").is_err());
    }

    #[test]
    fn the_complete_prefix_ends_after_the_last_whole_record() {
        assert_eq!(complete_prefix(b""), 0);
        assert_eq!(complete_prefix(b"a,b\n"), 4);
        assert_eq!(complete_prefix(b"a,b\nc,d"), 4);
        // torn inside a quoted field that holds a newline
        assert_eq!(complete_prefix(b"a,b\nc,\"x\ny"), 4);
        // a quoted field with a newline and an escaped quote, complete
        let whole = b"a,b\nc,\"x\"\"\ny\"\n";
        assert_eq!(complete_prefix(whole), whole.len());
        assert_eq!(complete_prefix(&whole[..whole.len() - 1]), 4);
    }
}
