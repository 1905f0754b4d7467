//! Output files that are never left half-written: write to a temporary file in
//! the destination folder, then rename over the target. A temporary file is
//! removed when its [`AtomicFile`] is dropped without [`AtomicFile::commit`]
//! (an error, Ctrl-C), and one left by a killed process is removed by the
//! next [`AtomicFile::create`] in that folder.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::RecordError;

/// Prefix of every temporary output file compliance-display writes (the CLI,
/// the app and the Python module): `.partial-compliance-display-<pid>-`, so
/// a later run can tell its own leftovers (from a process killed with
/// SIGKILL) from other programs' files and from the files of a run still going.
pub const PARTIAL_PREFIX: &str = ".partial-compliance-display-";

/// This process's prefix for temporary files.
fn own_prefix() -> String {
    format!("{PARTIAL_PREFIX}{}-", std::process::id())
}

/// Removes temporary files in `dir` left by compliance-display processes that
/// are no longer running (their process id is gone). Linux only: elsewhere a
/// process cannot be checked this way and nothing is removed.
pub fn remove_stale_partials(dir: &Path) -> usize {
    if !cfg!(target_os = "linux") {
        return 0;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(rest) = name.to_str().and_then(|n| n.strip_prefix(PARTIAL_PREFIX)) else {
            continue;
        };
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        let alive = Path::new("/proc").join(pid.to_string()).exists();
        if !alive && std::fs::remove_file(entry.path()).is_ok() {
            log::info!("removed a stale temporary file {}", entry.path().display());
            removed += 1;
        }
    }
    removed
}

/// A file being written; becomes `path` only on [`AtomicFile::commit`].
pub struct AtomicFile {
    temp: tempfile::NamedTempFile,
    path: PathBuf,
}

impl AtomicFile {
    /// Starts writing `path` (its folder must exist and be writable).
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            return Err(RecordError::NoFolder {
                path: path.to_path_buf(),
                dir,
            });
        }
        remove_stale_partials(&dir);
        let temp = tempfile::Builder::new()
            .prefix(&own_prefix())
            .tempfile_in(&dir)
            .map_err(|source| RecordError::CannotWrite {
                path: path.to_path_buf(),
                dir: dir.clone(),
                source,
            })?;
        Ok(Self {
            temp,
            path: path.to_path_buf(),
        })
    }

    /// The writer.
    pub fn writer(&mut self) -> &mut std::fs::File {
        self.temp.as_file_mut()
    }

    /// The temporary path (for encoders that want a path).
    pub fn temp_path(&self) -> &Path {
        self.temp.path()
    }

    /// Flushes and renames into place.
    pub fn commit(mut self) -> Result<(), RecordError> {
        if let Err(source) = self.temp.as_file_mut().flush() {
            return Err(RecordError::Flush {
                path: self.path,
                source,
            });
        }
        // tempfile creates 0600 files; an output is an ordinary file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = self
                .temp
                .as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644));
        }
        match self.temp.persist(&self.path) {
            Ok(_) => Ok(()),
            Err(e) => Err(RecordError::Rename {
                path: self.path,
                error: e.error,
            }),
        }
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RecordError> {
    let mut f = AtomicFile::create(path)?;
    f.writer()
        .write_all(bytes)
        .map_err(|source| RecordError::Write {
            path: path.to_path_buf(),
            source,
        })?;
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(target_os = "linux")]
    #[test]
    fn stale_partials_of_dead_runs_are_removed_and_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        // A pid above the kernel's limit (2^22) is never a running process.
        let dead = dir.path().join(format!("{PARTIAL_PREFIX}4194305-abc"));
        let live = dir.path().join(format!("{}xyz", own_prefix()));
        let other = dir.path().join(".partial-something-else");
        for p in [&dead, &live, &other] {
            std::fs::write(p, "x").unwrap();
        }
        assert_eq!(remove_stale_partials(dir.path()), 1);
        assert!(!dead.exists() && live.exists() && other.exists());
        // AtomicFile::create cleans up on its own.
        std::fs::write(&dead, "x").unwrap();
        let f = AtomicFile::create(&dir.path().join("out.csv")).unwrap();
        assert!(!dead.exists());
        assert!(
            f.temp_path()
                .file_name()
                .unwrap()
                .to_str()
                .unwrap()
                .starts_with(&own_prefix())
        );
    }
}
