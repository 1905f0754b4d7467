//! [`check_paths`]: the one place every command's outputs pass before
//! anything is written. An output that is one of the inputs, or another
//! output, or a file the recording's frame folder would write
//! (`frame_NNNNN.png`), is refused with both names.
//!
//! Paths are compared by what they point at: canonicalised when they exist,
//! and for a file not made yet, its canonical parent folder joined with its
//! file name (so `o/./a.csv`, `o/a.csv` and a symlinked folder agree).

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

/// One path a command reads or writes, with the option that named it
/// (`--scenario`, `--out`, "the CSV").
#[derive(Debug, Clone)]
pub struct Named<'a> {
    /// The option or role, for the message.
    pub what: &'a str,
    /// The path as given.
    pub path: PathBuf,
}

impl<'a> Named<'a> {
    /// `path` named `what`.
    pub fn new(what: &'a str, path: impl Into<PathBuf>) -> Self {
        Self {
            what,
            path: path.into(),
        }
    }
}

/// The scenario argument as a file input: `None` for a built-in name
/// (nothing on disk is read then).
pub fn scenario_input(arg: &str) -> Option<PathBuf> {
    if compliance_sim::Scenario::built_in_names().contains(&arg) {
        None
    } else {
        Some(PathBuf::from(arg))
    }
}

/// What `path` points at: canonical when it exists, else its deepest
/// existing folder canonicalised and the rest of the path joined to it with
/// `.` and `..` resolved (`new/../new/a.png` is `new/a.png` before `new`
/// exists).
pub fn identity(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut base = absolute.as_path();
    let mut rest = Vec::new();
    let found = loop {
        if let Ok(p) = base.canonicalize() {
            break p;
        }
        match (base.parent(), base.file_name()) {
            (Some(parent), Some(name)) => {
                rest.push(name.to_os_string());
                base = parent;
            }
            // `..` as the last part, or the root: resolve it lexically below.
            (Some(parent), None) => {
                rest.push("..".into());
                base = parent;
            }
            (None, _) => break base.to_path_buf(),
        }
    };
    let mut out = found;
    for part in rest.iter().rev() {
        match part.to_str() {
            Some("..") => {
                out.pop();
            }
            Some(".") => {}
            _ => out.push(part),
        }
    }
    out
}

/// Whether `name` is one of the files a frame folder receives.
fn is_frame_name(name: &std::ffi::OsStr) -> bool {
    let name = name.to_string_lossy();
    name.strip_prefix("frame_")
        .and_then(|r| r.strip_suffix(".png"))
        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
}

/// Refuses outputs that are an input, another output, or a file in the
/// `frames` folder that the recording writes; `frames` is the folder of
/// `record --frames` (`None` elsewhere).
pub fn check_paths(inputs: &[Named], outputs: &[Named], frames: Option<&Named>) -> Result<()> {
    let ins: Vec<(PathBuf, &Named)> = inputs.iter().map(|n| (identity(&n.path), n)).collect();
    let outs: Vec<(PathBuf, &Named)> = outputs.iter().map(|n| (identity(&n.path), n)).collect();
    for (i, (o, out)) in outs.iter().enumerate() {
        if let Some((_, input)) = ins.iter().find(|(p, _)| p == o) {
            bail!(
                "{}: the {} output would overwrite the {} input ({}); choose another output path",
                compliance_sim::text::path(&out.path),
                out.what,
                input.what,
                compliance_sim::text::path(&input.path),
            );
        }
        if let Some((_, other)) = outs[..i].iter().find(|(p, _)| p == o) {
            bail!(
                "{}: given both as {} and as {}: one would overwrite the other; choose two paths",
                compliance_sim::text::path(&out.path),
                other.what,
                out.what,
            );
        }
    }
    if let Some(frames) = frames {
        let dir = identity(&frames.path);
        for (p, n) in outs.iter().chain(ins.iter()) {
            let inside = p.parent() == Some(dir.as_path());
            if inside && p.file_name().is_some_and(is_frame_name) {
                bail!(
                    "{}: the {} is a file that {} ({}) would write a frame over; choose another path",
                    compliance_sim::text::path(&n.path),
                    n.what,
                    frames.what,
                    compliance_sim::text::path(&frames.path),
                );
            }
            if *p == dir {
                bail!(
                    "{}: the {} is the {} folder itself; choose another path",
                    compliance_sim::text::path(&n.path),
                    n.what,
                    frames.what,
                );
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_is_never_an_input_another_output_or_a_frame() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::create_dir_all(d.join("res")).unwrap();
        let input = d.join("res").join("map.csv");
        std::fs::write(&input, "name = \"m\"").unwrap();
        // An existing input reached through "./" and "..".
        let via = d
            .join("res")
            .join(".")
            .join("..")
            .join("res")
            .join("map.csv");
        let err = check_paths(
            &[Named::new("--scenario", &input)],
            &[Named::new("CSV", &via)],
            None,
        )
        .unwrap_err();
        assert!(err.to_string().contains("--scenario"), "{err}");
        // Two outputs not made yet, the same through "./".
        let a = d.join("shot.png");
        let b = d.join(".").join("shot.png");
        let err = check_paths(
            &[],
            &[Named::new("--record", &a), Named::new("--screenshot", &b)],
            None,
        )
        .unwrap_err();
        assert!(
            err.to_string().contains("--record") && err.to_string().contains("--screenshot"),
            "{err}"
        );
        // A recording written as one of its own frames (the folder not made yet).
        let frames = Named::new("--frames", d.join("clip"));
        let out = Named::new("--out", d.join("clip").join("frame_00042.png"));
        assert!(check_paths(&[], &[out], Some(&frames)).is_err());
        let via = Named::new("--out", d.join("clip/../clip/./frame_00001.png"));
        assert!(check_paths(&[], &[via], Some(&frames)).is_err());
        let ok = Named::new("--out", d.join("clip").join("movie.png"));
        assert!(check_paths(&[], &[ok], Some(&frames)).is_ok());
        assert!(
            check_paths(
                &[Named::new("--scenario", &input)],
                &[Named::new("CSV", d.join("other.csv"))],
                None
            )
            .is_ok()
        );
        assert_eq!(scenario_input("fig8"), None);
        assert!(is_frame_name("frame_1.png".as_ref()) && !is_frame_name("frame_.png".as_ref()));
    }
}
