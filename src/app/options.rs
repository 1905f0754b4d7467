//! Checks of the app's command-line options, made before any window opens,
//! so that a bad option gives a message and no file, window or X11 error.

use anyhow::{Result, bail};

use super::{GuiOptions, MIN_WINDOW_PX};
use crate::output::{Named, check_paths, scenario_input};
use compliance_record::Format;

/// Largest window accepted (px per side): beyond it X servers and GPUs
/// refuse the surface with errors of their own.
pub const MAX_WINDOW_SIDE_PX: u32 = 3840;
/// Most scripted frames of `--frames` (an hour at 60 frames/s).
pub const MAX_FRAMES: u64 = 216_000;

/// Checks `opts`: window size, screenshot and recording extensions, and
/// that `--record` comes with `--frames`.
pub fn check(opts: &GuiOptions) -> Result<()> {
    let (w, h) = opts.size;
    let (min_w, min_h) = MIN_WINDOW_PX;
    if w > MAX_WINDOW_SIDE_PX || h > MAX_WINDOW_SIDE_PX || w < min_w || h < min_h {
        bail!(
            "--size {w}x{h}: the window must be {min_w}..{MAX_WINDOW_SIDE_PX} pixels wide and \
             {min_h}..{MAX_WINDOW_SIDE_PX} high"
        );
    }
    if let Some(n) = opts.frames
        && !(1..=MAX_FRAMES).contains(&n)
    {
        bail!(
            "--frames {n}: must be 1..{MAX_FRAMES} (an hour of scripted frames at 60 per second)"
        );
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
    let mut inputs: Vec<Named> = opts
        .scenario
        .as_deref()
        .and_then(scenario_input)
        .map(|p| Named::new("--scenario", p))
        .into_iter()
        .collect();
    inputs.extend(opts.replay.as_ref().map(|p| Named::new("--replay", p)));
    inputs.extend(opts.compare.as_ref().map(|p| Named::new("--compare", p)));
    let mut outputs = Vec::new();
    if opts.frames.is_some() {
        outputs.extend(
            opts.screenshot
                .as_ref()
                .map(|p| Named::new("--screenshot", p)),
        );
    }
    outputs.extend(opts.record.as_ref().map(|p| Named::new("--record", p)));
    check_paths(&inputs, &outputs, None)?;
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
        assert!(with(&|o| o.size = (2000, 100)).is_err());
        assert!(with(&|o| o.frames = Some(1 << 40)).is_err());
        assert!(with(&|o| o.frames = Some(0)).is_err());
        // One path as both outputs.
        let both = with(&|o| {
            o.record = Some(PathBuf::from("/tmp/cd-same.png"));
            o.screenshot = Some(PathBuf::from("/tmp/./cd-same.png"));
        })
        .unwrap_err();
        assert!(both.to_string().contains("--screenshot"), "{both}");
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
