//! Output files that are never left half-written: [`AtomicFile`] and
//! [`write_atomic`] (from `compliance-record`, which writes recordings the
//! same way), and the CLI's checks around them.

use std::path::Path;

use anyhow::{Context, Result};
pub use compliance_record::AtomicFile;

/// Writes `bytes` to `path` atomically ([`compliance_record::write_atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(compliance_record::write_atomic(path, bytes)?)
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
mod tests {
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
