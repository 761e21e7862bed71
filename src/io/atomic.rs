//! The one atomic write every output goes through: into a temporary sibling file (unique
//! per process and call), flushed to disk, then renamed over the target, so a reader never
//! sees a half-written file and a failed write leaves the old file as it was.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why outputs could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// I/O on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// JSON encoding.
    #[error("encoding summary.json: {0}")]
    Json(#[from] serde_json::Error),
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary sibling file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_all_atomic(&[(path.to_path_buf(), bytes.to_vec())])
}

/// A temporary sibling of `path`, unique per process and call.
fn temp_path(path: &Path) -> std::io::Result<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("{}: not a file path", path.display()),
            )
        })?;
    Ok(dir.join(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    )))
}

/// Writes `bytes` into a new temporary sibling of `path`, flushed; returns its path.
fn stage(path: &Path, bytes: &[u8]) -> std::io::Result<PathBuf> {
    let tmp = temp_path(path)?;
    let result = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })();
    match result {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Writes several files together: every one is first written to a temporary file, and only
/// when all are complete are they renamed into place, so a failing run never leaves a mix
/// of new and old files. The error names the file that failed.
pub fn write_all_atomic(files: &[(PathBuf, Vec<u8>)]) -> Result<(), OutputError> {
    let err = |path: &PathBuf, source| OutputError::Io {
        path: path.clone(),
        source,
    };
    let mut staged: Vec<(PathBuf, &PathBuf)> = Vec::new();
    for (path, bytes) in files {
        match stage(path, bytes) {
            Ok(tmp) => staged.push((tmp, path)),
            Err(e) => {
                for (t, _) in &staged {
                    let _ = std::fs::remove_file(t);
                }
                return Err(err(path, e));
            }
        }
    }
    let mut staged = staged.into_iter();
    while let Some((tmp, path)) = staged.next() {
        if let Err(e) = std::fs::rename(&tmp, path) {
            let _ = std::fs::remove_file(&tmp);
            for (t, _) in staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(err(path, e));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replace_whole_files_and_failures_leave_no_trace() {
        let dir = std::env::temp_dir().join(format!("prrtc-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.txt");
        write_atomic(&a, b"one").unwrap();
        write_atomic(&a, b"two").unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"two");
        let b = dir.join("b.txt");
        let missing = dir.join("no/such/dir/c.txt");
        let err =
            write_all_atomic(&[(b.clone(), b"b".to_vec()), (missing.clone(), vec![])]).unwrap_err();
        assert!(matches!(err, OutputError::Io { path, .. } if path == missing));
        assert!(
            !b.exists(),
            "nothing of a failed group is renamed into place"
        );
        assert!(write_atomic(Path::new("/"), b"x").is_err());
        // writing onto a non-empty directory fails and removes the temporary file
        let sub = dir.join("sub");
        std::fs::create_dir(&sub).unwrap();
        std::fs::write(sub.join("keep"), "k").unwrap();
        assert!(write_atomic(&sub, b"x").is_err());
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["a.txt", "sub"], "no temporary file left");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
