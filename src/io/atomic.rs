//! The one atomic write every output goes through: into a temporary sibling file (unique
//! per process and call), flushed to disk, then renamed over the target, so a reader never
//! sees a half-written file and a failed write leaves the old file as it was. A target that
//! is a device or a FIFO (or a link to one, e.g. `/dev/stdout`) is written into instead, so
//! it is never replaced by a regular file.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why outputs could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// I/O on a named file (the OS's reason is in the message, not also a source, so it
    /// is printed once).
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Cause.
        cause: std::io::Error,
    },
    /// JSON encoding.
    #[error("encoding JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl OutputError {
    /// The error of an I/O operation on `path`.
    pub fn io(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
        move |cause| OutputError::Io {
            path: path.to_path_buf(),
            cause,
        }
    }
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` through a temporary sibling file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_all_atomic(&[(path, bytes)])
}

/// Checks, before any work, that the file `path` can be placed: its directory exists and is
/// a directory (a file output does not create directories; a run that ends in "No such file
/// or directory" after minutes of work is the alternative).
pub fn check_file_place(path: &Path) -> Result<(), OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => return Ok(()),
    };
    if dir.is_dir() {
        return Ok(());
    }
    let why = if dir.exists() {
        format!("{} is not a directory", dir.display())
    } else {
        format!("directory {} does not exist", dir.display())
    };
    Err(OutputError::io(path)(std::io::Error::new(
        std::io::ErrorKind::NotFound,
        why,
    )))
}

/// Creates `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(OutputError::io(dir))
}

/// A temporary sibling of `path` (its name contains `.tmp`), unique per process and call, for writers that must write
/// a file themselves (e.g. a PNG encoder); hand it to [`commit`] when complete.
pub fn temp_sibling(path: &Path) -> Result<PathBuf, OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| {
            OutputError::io(path)(std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "not a file path",
            ))
        })?;
    // `.NAME.PID.N.tmp.EXT`: hidden, unique, and with the target's extension, since some
    // encoders choose the format by it
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    Ok(dir.join(format!(
        ".{name}.{}.{}.tmp{ext}",
        std::process::id(),
        TMP_COUNTER.fetch_add(1, Ordering::Relaxed)
    )))
}

/// Flushes the complete temporary file `tmp` to disk and renames it over `path`; on error
/// `tmp` is removed and `path` is left as it was.
pub fn commit(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    if special(path) {
        // a device, a FIFO or a link to one (`/dev/stdout`): written into, never replaced
        let result = std::fs::read(tmp).and_then(|b| write_into(path, &b));
        let _ = std::fs::remove_file(tmp);
        return result.map_err(OutputError::io(path));
    }
    let result = std::fs::File::open(tmp)
        .and_then(|f| f.sync_all())
        .and_then(|()| refuse_directory(path))
        .and_then(|()| std::fs::rename(tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(tmp);
    }
    result.map_err(OutputError::io(path))
}

/// An error when `path` is an existing directory (a rename could not replace it).
fn refuse_directory(path: &Path) -> std::io::Result<()> {
    if path.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "is a directory",
        ));
    }
    Ok(())
}

/// Whether `path` (its symlinks followed) is an existing file that is neither a regular file
/// nor a directory: a character device, a FIFO or a socket. Such targets are written into
/// directly — a rename would replace the device or the pipe with a regular file.
pub fn special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Writes `bytes` into the existing special file `path` (no truncation, no rename).
fn write_into(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
    f.write_all(bytes)?;
    f.flush()
}

/// Writes `bytes` into a new temporary sibling of `path`, flushed; returns its path.
fn stage(path: &Path, bytes: &[u8]) -> Result<PathBuf, OutputError> {
    let tmp = temp_sibling(path)?;
    let result = (|| {
        refuse_directory(path)?;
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
            Err(OutputError::io(path)(e))
        }
    }
}

/// Writes several files together: every one is first written completely to a temporary
/// file (a target that is a directory fails here too), and only when all are staged are
/// they renamed into place, in the given order. A failure while staging leaves every target
/// as it was. A rename can still fail after earlier ones succeeded (an I/O error between two
/// renames of complete files); put the file that marks a complete write last — the episode
/// writer renames `summary.json` last. The error names the file that failed.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<(), OutputError> {
    let mut staged: Vec<(PathBuf, &Path)> = Vec::new();
    let mut direct: Vec<(&Path, &[u8])> = Vec::new();
    for &(path, bytes) in files {
        if special(path) {
            direct.push((path, bytes));
            continue;
        }
        match stage(path, bytes) {
            Ok(tmp) => staged.push((tmp, path)),
            Err(e) => {
                for (t, _) in &staged {
                    let _ = std::fs::remove_file(t);
                }
                return Err(e);
            }
        }
    }
    for (path, bytes) in direct {
        if let Err(e) = write_into(path, bytes) {
            for (t, _) in &staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(OutputError::io(path)(e));
        }
    }
    let mut staged = staged.into_iter();
    while let Some((tmp, path)) = staged.next() {
        if let Err(e) = std::fs::rename(&tmp, path) {
            let _ = std::fs::remove_file(&tmp);
            for (t, _) in staged {
                let _ = std::fs::remove_file(t);
            }
            return Err(OutputError::io(path)(e));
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
        let err = write_all_atomic(&[(&b, b"b"), (&missing, b"")]).unwrap_err();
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

#[cfg(all(test, unix))]
mod special_tests {
    use super::*;

    #[test]
    fn devices_and_fifos_are_written_into_never_replaced() {
        let dir = std::env::temp_dir().join(format!("prrtc-special-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // /dev/null stays a character device; /dev/full reports its error
        write_atomic(Path::new("/dev/null"), b"x").unwrap();
        use std::os::unix::fs::FileTypeExt as _;
        assert!(
            std::fs::metadata("/dev/null")
                .unwrap()
                .file_type()
                .is_char_device()
        );
        if Path::new("/dev/full").exists() {
            assert!(write_atomic(Path::new("/dev/full"), b"x").is_err());
            assert!(
                std::fs::metadata("/dev/full")
                    .unwrap()
                    .file_type()
                    .is_char_device()
            );
        }
        // a FIFO gets the bytes and stays a FIFO
        let fifo = dir.join("p.log");
        let ok = std::process::Command::new("mkfifo").arg(&fifo).status();
        if ok.is_ok_and(|s| s.success()) {
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(&fifo).unwrap())
            };
            write_atomic(&fifo, b"hello").unwrap();
            assert_eq!(reader.join().unwrap(), b"hello");
            assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
        }
        let left: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert!(left.len() <= 1, "nothing staged is left");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
