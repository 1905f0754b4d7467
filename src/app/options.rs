//! Checks of the app's command-line options, made before any window opens,
//! so that a bad option gives a message and no file, window or X11 error.

use anyhow::{Result, bail};

use super::GuiOptions;
use compliance_record::Format;

/// Largest window accepted (px per side): beyond it X servers and GPUs
/// refuse the surface with errors of their own.
pub const MAX_WINDOW_SIDE_PX: u32 = 3840;

/// Checks `opts`: window size, screenshot and recording extensions, and
/// that `--record` comes with `--frames`.
pub fn check(opts: &GuiOptions) -> Result<()> {
    let (w, h) = opts.size;
    if w > MAX_WINDOW_SIDE_PX || h > MAX_WINDOW_SIDE_PX || w < 64 || h < 64 {
        bail!("--size {w}x{h}: the window must be 64..{MAX_WINDOW_SIDE_PX} pixels wide and high");
    }
    if let Some(path) = &opts.screenshot
        && opts.frames.is_some()
        && !path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        bail!(
            "{}: --screenshot writes PNG, so the file must end in .png",
            path.display()
        );
    }
    if let Some(path) = &opts.record {
        if opts.frames.is_none() {
            bail!("--record needs --frames (a scripted run); in the app, use the Record button");
        }
        Format::from_path(path)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn bad_options_are_refused_before_anything_runs() {
        let base = GuiOptions {
            frames: Some(10),
            ..GuiOptions::default()
        };
        assert!(check(&base).is_ok());
        let with = |f: &dyn Fn(&mut GuiOptions)| {
            let mut o = base.clone();
            f(&mut o);
            check(&o)
        };
        assert!(with(&|o| o.size = (4000, 3000)).is_err());
        assert!(with(&|o| o.size = (10, 10)).is_err());
        let jpg = with(&|o| o.screenshot = Some(PathBuf::from("x.jpg"))).unwrap_err();
        assert!(jpg.to_string().contains(".png"), "{jpg}");
        assert!(with(&|o| o.screenshot = Some(PathBuf::from("x.PNG"))).is_ok());
        assert!(with(&|o| o.record = Some(PathBuf::from("x.avi"))).is_err());
        assert!(with(&|o| o.record = Some(PathBuf::from("x.gif"))).is_ok());
        assert!(
            with(&|o| {
                o.frames = None;
                o.record = Some(PathBuf::from("x.gif"));
            })
            .is_err()
        );
    }
}
