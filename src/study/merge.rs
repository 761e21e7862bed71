//! `prrtc study merge`: the union of study directories (shards of one study, or partial
//! copies) into one directory, which must be new, empty, or hold the same study.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::manifest::{Manifest, StudyError, io_err};
use super::store::{
    EPISODES, MANIFEST, finalize, read_checked, read_manifest, sort_rows, write_manifest,
};
use super::summary::{summarize, table};
use super::verify::CheckedRows;
use crate::io::csvio::{self, EpisodeRow};

/// What a merge did.
#[derive(Debug, Clone)]
pub struct MergeReport {
    /// Rows written.
    pub rows: usize,
    /// Episodes of the full set with no row in any input.
    pub missing: usize,
    /// The summary table.
    pub table: String,
}

impl MergeReport {
    /// The line printed after the table.
    pub fn closing_line(&self, dirs: usize, out: &Path) -> String {
        format!(
            "merged {}: {}{}; outputs in {}\n",
            crate::io::text::count(dirs, "directory", "directories"),
            crate::io::text::count(self.rows, "episode", "episodes"),
            if self.missing > 0 {
                format!(", {} of the study's episodes missing", self.missing)
            } else {
                String::new()
            },
            out.display()
        )
    }
}

/// Whether a directory entry is a temporary file of an interrupted atomic write
/// (`.NAME.PID.N.tmp…`, see `io::atomic::temp_sibling`), which never counts as content.
fn is_leftover_temp(name: &str) -> bool {
    name.starts_with('.') && name.contains(".tmp")
}

/// The name of an entry of `dir` that is neither a leftover temporary file nor one of
/// `allowed` (`None` when there is none): content of the user's that a study must not
/// replace.
pub(super) fn foreign_entry(dir: &Path, allowed: &[&str]) -> Result<Option<String>, StudyError> {
    let entries = std::fs::read_dir(dir).map_err(io_err(dir))?;
    for e in entries {
        let name = e
            .map_err(io_err(dir))?
            .file_name()
            .to_string_lossy()
            .into_owned();
        if !is_leftover_temp(&name) && !allowed.contains(&name.as_str()) {
            return Ok(Some(name));
        }
    }
    Ok(None)
}

/// Checks the output directory of a merge: absent, empty (but for leftover temporary
/// files) or holding the same study (any shard of it); returns that study's manifest, whose
/// rows then join the merge so nothing in it is lost.
fn check_out(out: &Path, study: &Manifest) -> Result<Option<Manifest>, StudyError> {
    let meta = match std::fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(io_err(out)(e)),
    };
    if !meta.is_dir() {
        return Err(StudyError::Input(format!(
            "--out {}: exists and is not a directory",
            out.display()
        )));
    }
    if let Some(m) = read_manifest(out)? {
        if !m.same_study(study) {
            return Err(StudyError::Input(format!(
                "--out {}: holds a different study ({}); \
                 merge writes only into a new or empty directory or one of the same study; choose another --out",
                out.display(),
                m.study_differences(study)
            )));
        }
        return Ok(Some(m));
    }
    if let Some(name) = foreign_entry(out, &[])? {
        return Err(StudyError::Input(format!(
            "--out {}: is not empty ({name:?} …) and holds no {MANIFEST}; merge writes only into a new or empty \
             directory or one of the same study; choose another --out",
            out.display()
        )));
    }
    Ok(None)
}

/// Merges study directories (shards of one study, or partial copies) into `out`.
///
/// Every input's rows are checked against its own `study.json` (see
/// [`super::verify::check_rows`]); the inputs must be the same study; a duplicate must agree
/// on every deterministic column. `out` must be new, empty, or hold the same study — its rows
/// are then merged too.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeReport, StudyError> {
    let mut manifest: Option<Manifest> = None;
    let mut rows: Vec<(String, EpisodeRow)> = Vec::new();
    for d in dirs {
        let m = read_manifest(d)?.ok_or_else(|| {
            StudyError::Input(format!(
                "{}: no {MANIFEST}; not a study directory",
                d.display()
            ))
        })?;
        match &manifest {
            None => manifest = Some(m.clone()),
            Some(first) if !first.same_study(&m) => {
                return Err(StudyError::Input(format!(
                    "{}: a different study from {} ({})",
                    d.display(),
                    dirs[0].display(),
                    m.study_differences(first)
                )));
            }
            _ => {}
        }
        let c = read_checked(d, &m, &mut Vec::new())?;
        let name = d.join(EPISODES).display().to_string();
        rows.extend(c.rows.into_iter().map(|r| (name.clone(), r)));
    }
    let manifest = Manifest {
        shard: None,
        ..manifest.ok_or_else(|| StudyError::Input("merge: no input directory".into()))?
    };
    if let Some(m) = check_out(out, &manifest)? {
        let c = read_checked(out, &m, &mut Vec::new())?;
        let name = out.join(EPISODES).display().to_string();
        rows.extend(c.rows.into_iter().map(|r| (name.clone(), r)));
    }
    // duplicates must agree on their deterministic columns
    let mut by_key: HashMap<(String, usize, usize), (String, EpisodeRow)> = HashMap::new();
    for (file, r) in rows {
        match by_key.get(&r.key()) {
            Some((f0, old)) if old.deterministic() != r.deterministic() => {
                return Err(StudyError::Input(format!(
                    "episode {:?} appears in {f0} and {file} with different results",
                    r.key()
                )));
            }
            Some(_) => {}
            None => {
                by_key.insert(r.key(), (file, r));
            }
        }
    }
    let mut rows: Vec<EpisodeRow> = by_key.into_values().map(|(_, r)| r).collect();
    sort_rows(&manifest, &mut rows);
    super::command::fill_rerun(&manifest, &mut rows);
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    write_manifest(out, &manifest)?;
    crate::io::atomic::write_atomic(&out.join(EPISODES), &csvio::rows_text(&rows))?;
    let rows = finalize(
        out,
        &manifest,
        CheckedRows {
            rows,
            ..Default::default()
        },
    )?;
    let summary = summarize(&manifest, &rows);
    Ok(MergeReport {
        rows: rows.len(),
        missing: manifest.all_episodes().len() - rows.len(),
        table: table(&manifest, &summary),
    })
}
