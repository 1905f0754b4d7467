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
