//! Output files that are never left half-written: write to a temporary file in
//! the destination folder, then rename over the target.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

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
        let temp = tempfile::Builder::new()
            .prefix(".partial-")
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
