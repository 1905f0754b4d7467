//! Connecting to the window system: [`event_loop`], with a one-line message
//! when there is no display to connect to, naming what runs without one.

use anyhow::{Result, anyhow};
use winit::error::EventLoopError;
use winit::event_loop::EventLoop;

/// What the message suggests instead of the window.
const HEADLESS_HINT: &str = "without a display run the headless commands, e.g. \
    `compliance-display experiment fig7 --out out` or \
    `compliance-display render --scenario fig7 --time 20 --out frame.png` (also `record`)";

/// Whether the window needs `DISPLAY` or `WAYLAND_DISPLAY` (X11 or Wayland,
/// as winit's Linux and BSD backends do).
const NEEDS_DISPLAY_VARS: bool = cfg!(all(
    unix,
    not(target_vendor = "apple"),
    not(target_os = "android")
));

/// The display variables winit looks at, as `(name, value)` for those set and
/// not empty (`get` reads a variable).
fn display_vars(get: impl Fn(&str) -> Option<String>) -> Vec<(&'static str, String)> {
    ["WAYLAND_DISPLAY", "WAYLAND_SOCKET", "DISPLAY"]
        .into_iter()
        .filter_map(|name| get(name).filter(|v| !v.is_empty()).map(|v| (name, v)))
        .collect()
}

/// The message when no display could be used: `vars` are the display
/// variables that were set (see [`display_vars`]), `reason` what the window
/// system said when they were (`None`: nothing was tried).
fn no_display_message(vars: &[(&str, String)], reason: Option<&str>) -> String {
    let what = if vars.is_empty() {
        "neither DISPLAY nor WAYLAND_DISPLAY is set".to_string()
    } else {
        let set: Vec<String> = vars.iter().map(|(n, v)| format!("{n}={v}")).collect();
        format!("{} could not be opened", set.join(", "))
    };
    let reason = reason.map(|r| format!(" ({r})")).unwrap_or_default();
    format!("no display found for the window: {what}{reason}; {HEADLESS_HINT}")
}

/// winit's error without the source location it puts in front of OS errors
/// ("os error at /…/winit-0.30.13/src/…/mod.rs:788: …"), which is a path in
/// the cargo registry and means nothing to the user.
fn winit_reason(error: &EventLoopError) -> String {
    without_location(&error.to_string()).to_string()
}

/// `text` (winit's display of an error) without a leading
/// "os error at FILE:LINE: " and a trailing full stop.
fn without_location(text: &str) -> &str {
    let reason = match text.strip_prefix("os error at ") {
        Some(rest) => rest.split_once(": ").map_or(rest, |(_file_line, r)| r),
        None => text,
    };
    reason.trim().trim_end_matches('.')
}

/// The window system's event loop, or an error saying in one line that no
/// display was found and what runs headless.
pub fn event_loop() -> Result<EventLoop<()>> {
    let vars = display_vars(|name| std::env::var(name).ok());
    if NEEDS_DISPLAY_VARS && vars.is_empty() {
        return Err(anyhow!(no_display_message(&vars, None)));
    }
    EventLoop::new().map_err(|e| {
        let reason = winit_reason(&e);
        if NEEDS_DISPLAY_VARS {
            anyhow!(no_display_message(&vars, Some(&reason)))
        } else {
            anyhow!("cannot open the window system's event loop ({reason}); {HEADLESS_HINT}")
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let pairs: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        move |name| {
            pairs
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.clone())
        }
    }

    #[test]
    fn only_set_non_empty_display_variables_count() {
        assert!(display_vars(env(&[])).is_empty());
        assert!(display_vars(env(&[("DISPLAY", ""), ("WAYLAND_DISPLAY", "")])).is_empty());
        assert!(display_vars(env(&[("XDG_RUNTIME_DIR", "/run/user/1")])).is_empty());
        assert_eq!(
            display_vars(env(&[("DISPLAY", ":0"), ("WAYLAND_DISPLAY", "")])),
            vec![("DISPLAY", ":0".to_string())]
        );
    }

    #[test]
    fn winit_source_locations_are_left_out() {
        assert_eq!(
            without_location(
                "os error at /root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/\
                 winit-0.30.13/src/platform_impl/linux/mod.rs:765: neither WAYLAND_DISPLAY \
                 nor WAYLAND_SOCKET nor DISPLAY is set."
            ),
            "neither WAYLAND_DISPLAY nor WAYLAND_SOCKET nor DISPLAY is set"
        );
        assert_eq!(
            without_location("EventLoop can't be recreated"),
            "EventLoop can't be recreated"
        );
    }

    #[test]
    fn the_message_is_one_line_and_names_the_headless_commands() {
        let none = no_display_message(&[], None);
        assert!(
            none.contains("neither DISPLAY nor WAYLAND_DISPLAY is set"),
            "{none}"
        );
        let bad = no_display_message(
            &[("DISPLAY", ":99".to_string())],
            Some("Failed to open connection to X server"),
        );
        assert!(
            bad.contains("DISPLAY=:99 could not be opened (Failed to open connection to X server)"),
            "{bad}"
        );
        for m in [none, bad] {
            assert!(!m.contains('\n'), "{m}");
            assert!(
                m.contains("compliance-display experiment fig7 --out out"),
                "{m}"
            );
            assert!(m.contains("compliance-display render "), "{m}");
        }
    }
}
