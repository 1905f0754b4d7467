//! Hostile inputs through the binary, one test per class of issue 29 that
//! needs a process to show (the rest are unit tests next to their checks):
//! an output that is an input, a FIFO as input, a stalled ffmpeg and a
//! signal, a closed or full stdout.

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_compliance-display"))
}

fn fig7() -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fig7.toml"),
    )
    .unwrap()
}

/// fig7 shortened to `seconds`.
fn short_fig7(seconds: f64) -> String {
    fig7()
        .replacen("duration_s = 100.0", &format!("duration_s = {seconds}"), 1)
        .replacen("settle_s = 5.0", "settle_s = 1.0", 1)
}

fn partials(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    for entry in walk(dir) {
        let name = entry.file_name().unwrap().to_string_lossy().to_string();
        if name.starts_with(".partial-compliance-display-") {
            found.push(entry.display().to_string());
        }
    }
    found
}

fn walk(dir: &Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(walk(&p));
        } else {
            out.push(p);
        }
    }
    out
}

#[test]
fn an_input_reached_through_a_symlink_is_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir_all(d.join("maps")).unwrap();
    let target = d.join("maps").join("stability.png");
    std::fs::write(&target, fig7()).unwrap();
    std::os::unix::fs::symlink(&target, d.join("device.toml")).unwrap();
    let out = bin()
        .args(["stability", "--scenario", "device.toml", "--out", "maps/./"])
        .current_dir(d)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("overwrite") && stderr.contains("--scenario"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&target).unwrap(), fig7());
    assert!(!d.join("maps").join("stability.csv").exists());
}

#[test]
fn a_fifo_is_refused_before_it_is_opened() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("run.csv");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let started = Instant::now();
    let out = bin()
        .args([
            "render",
            "--replay",
            fifo.to_str().unwrap(),
            "--scenario",
            "fig8",
        ])
        .args(["--time", "2", "--out"])
        .arg(dir.path().join("f.png"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && stderr.contains("FIFO"), "{stderr}");
    assert!(started.elapsed() < Duration::from_secs(20));
}

#[test]
fn a_signal_ends_a_recording_whose_ffmpeg_stopped_reading() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // An ffmpeg that never reads its input (and a child holding the pipe).
    let fake = d.join("bin");
    std::fs::create_dir_all(&fake).unwrap();
    std::fs::write(fake.join("ffmpeg"), "#!/bin/sh\nsleep 300 &\nsleep 300\n").unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(fake.join("ffmpeg"), std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", fake.display(), std::env::var("PATH").unwrap());
    let mut child = bin()
        .args(["record", "--scenario", "fig8", "--out", "stalled.mp4"])
        .args(["--duration", "3", "--size", "256x144"])
        .env("PATH", path)
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(4));
    assert!(
        child.try_wait().unwrap().is_none(),
        "ended before the signal"
    );
    assert!(!partials(d).is_empty(), "no temporary file to clean up");
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let signalled = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            signalled.elapsed() < Duration::from_secs(15),
            "deaf to SIGINT"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    assert!(!status.success(), "{stderr}");
    assert!(partials(d).is_empty(), "{:?}", partials(d));
    assert!(!d.join("stalled.mp4").exists());
}

#[test]
fn a_closed_or_full_stdout_ends_without_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let s = dir.path().join("brief.toml");
    std::fs::write(&s, short_fig7(4.0)).unwrap();
    let run = |stdout: Stdio| {
        let mut child = bin()
            .args(["experiment", s.to_str().unwrap(), "--out"])
            .arg(dir.path().join("o"))
            .stdout(stdout)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // A reader that went away: the pipe's read end is closed at once.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        )
    };
    let (code, stderr) = run(Stdio::piped());
    assert_eq!(code, Some(141), "{stderr}");
    assert!(stderr.trim().is_empty(), "{stderr}");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let (code, stderr) = run(Stdio::from(full));
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("cannot write the output") && !stderr.contains("panicked"));
    assert!(partials(dir.path()).is_empty());
}
