//! Output files that are never left half-written: write to a temporary file in
//! the destination folder, then rename over the target.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

/// Prefix of every temporary output file this program writes:
/// `.partial-compliance-display-<pid>-`, so a later run can tell its own
/// leftovers (from a run killed with SIGKILL) from other programs' files and
/// from the files of a run still going.
pub const PARTIAL_PREFIX: &str = ".partial-compliance-display-";

/// This process's prefix for temporary files.
fn own_prefix() -> String {
    format!("{PARTIAL_PREFIX}{}-", std::process::id())
}

/// Removes temporary files in `dir` left by runs of this program that are
/// no longer running (their process id is gone). Linux only: elsewhere a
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
    pub fn create(path: &Path) -> Result<Self> {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            anyhow::bail!(
                "{}: folder {} does not exist",
                path.display(),
                dir.display()
            );
        }
        remove_stale_partials(&dir);
        let temp = tempfile::Builder::new()
            .prefix(&own_prefix())
            .tempfile_in(&dir)
            .with_context(|| format!("{}: cannot write in {}", path.display(), dir.display()))?;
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
    pub fn commit(mut self) -> Result<()> {
        self.temp
            .as_file_mut()
            .flush()
            .with_context(|| format!("{}: flush failed", self.path.display()))?;
        // tempfile creates 0600 files; an output is an ordinary file.
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = self
                .temp
                .as_file()
                .set_permissions(std::fs::Permissions::from_mode(0o644));
        }
        self.temp.persist(&self.path).map_err(|e| {
            anyhow::anyhow!(
                "{}: cannot rename into place: {}",
                self.path.display(),
                e.error
            )
        })?;
        Ok(())
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.writer()
        .write_all(bytes)
        .with_context(|| format!("{}: write failed", path.display()))?;
    f.commit()
}

/// Creates the output folder `dir` (and parents) or explains why it cannot.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create output folder", dir.display()))
}

/// Refuses to write `out` when it is the scenario file `input` (a path, not
/// a built-in name): `record --scenario s.gif --out s.gif` would replace the
/// scenario with the recording.
pub fn refuse_overwriting_input(input: &str, out: &Path) -> Result<()> {
    let input_path = Path::new(input);
    if !input_path.exists() {
        return Ok(());
    }
    let same = match (input_path.canonicalize(), out.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if same {
        anyhow::bail!(
            "{}: the output would overwrite the scenario file it was made from; choose another --out",
            out.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod guard_tests {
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

    #[test]
    fn the_input_is_never_the_output() {
        let dir = tempfile::tempdir().unwrap();
        let s = dir.path().join("s.gif");
        std::fs::write(&s, "name = \"s\"").unwrap();
        let err = refuse_overwriting_input(s.to_str().unwrap(), &s).unwrap_err();
        assert!(err.to_string().contains("overwrite the scenario"), "{err}");
        // The same file reached by another path.
        let other = dir.path().join(".").join("s.gif");
        assert!(refuse_overwriting_input(s.to_str().unwrap(), &other).is_err());
        assert!(refuse_overwriting_input(s.to_str().unwrap(), &dir.path().join("t.gif")).is_ok());
        assert!(refuse_overwriting_input("fig7", &s).is_ok());
    }
}
