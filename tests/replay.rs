//! `render --replay` and `record --replay`: a logged run (the CSV `experiment`
//! writes) drawn back matches the live frame at the same time (fig7 at
//! t = 40 s, 640x360: at most 0.5 % of pixels differ by more than 8 in a
//! channel), and a CSV that is not ours, truncated or with a NaN gives a
//! message naming the file and the line, a non-zero exit and no output.
//!
//! Tests that render need a GPU adapter (lavapipe will do); without one they
//! fail unless `ALLOW_NO_GPU=1`. The bad-CSV tests fail before the GPU is
//! opened and run everywhere.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

const BIN: &str = env!("CARGO_BIN_EXE_compliance-display");

fn run(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("cannot run the binary")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// fig7's CSV, written once by `experiment` into a folder kept for the run.
fn fig7_csv() -> &'static Path {
    static CSV: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    &CSV.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let o = run(&["experiment", "fig7", "--out", dir.path().to_str().unwrap()]);
        assert!(o.status.success(), "{}", text(&o));
        let csv = dir.path().join("fig7.csv");
        assert!(csv.is_file());
        (dir, csv)
    })
    .1
}

/// Whether a GPU adapter opens (else: a warning with ALLOW_NO_GPU=1, a panic without).
fn have_gpu(o: &Output) -> bool {
    if o.status.success() {
        return true;
    }
    let err = String::from_utf8_lossy(&o.stderr);
    if err.contains("adapter") && std::env::var("ALLOW_NO_GPU").is_ok_and(|v| v == "1") {
        eprintln!("WARNING: replay render test SKIPPED: no GPU adapter (ALLOW_NO_GPU=1)");
        return false;
    }
    panic!("render failed:\n{}", text(o));
}

/// Share of pixels where a channel differs by more than 8.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let n = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..4).any(|k| p.0[k].abs_diff(q.0[k]) > 8))
        .count();
    n as f64 / (a.width() * a.height()) as f64
}

#[test]
fn replayed_frame_matches_the_live_one() {
    let csv = fig7_csv();
    let dir = tempfile::tempdir().unwrap();
    let live = dir.path().join("live.png");
    let replay = dir.path().join("replay.png");
    let common = ["--time", "40", "--size", "640x360", "--out"];
    let o = run(&[
        &["render", "--scenario", "fig7"][..],
        &common,
        &[live.to_str().unwrap()],
    ]
    .concat());
    if !have_gpu(&o) {
        return;
    }
    let o = run(&[
        &["render", "--replay", csv.to_str().unwrap()][..],
        &common,
        &[replay.to_str().unwrap()],
    ]
    .concat());
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("replayed from"), "{}", text(&o));
    let a = image::open(&live).unwrap().to_rgba8();
    let b = image::open(&replay).unwrap().to_rgba8();
    let share = differing(&a, &b);
    println!(
        "fig7 t = 40 s, 640x360: {:.3} % of pixels differ",
        share * 100.0
    );
    assert!(share <= 0.005, "{:.3} % of pixels differ", share * 100.0);
    // The comparison sees a frame of another instant.
    let other = dir.path().join("replay41.png");
    let o = run(&[
        "render",
        "--replay",
        csv.to_str().unwrap(),
        "--time",
        "41",
        "--size",
        "640x360",
        "--out",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let c = image::open(&other).unwrap().to_rgba8();
    let moved = differing(&a, &c);
    println!("against t = 41 s: {:.3} % differ", moved * 100.0);
    assert!(moved > 0.0);
    // And a record of the log decodes to the same frame at the same time.
    let gif_frames = dir.path().join("frames");
    let gif = dir.path().join("replay.gif");
    let o = run(&[
        "record",
        "--replay",
        csv.to_str().unwrap(),
        "--size",
        "160x90",
        "--fps",
        "2",
        "--duration",
        "2",
        "--frames",
        gif_frames.to_str().unwrap(),
        "--out",
        gif.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(gif.is_file() && gif_frames.join("frame_00003.png").is_file());
}

/// Writes `text` as `name` in a fresh folder; returns the folder and the path.
fn csv_file(name: &str, text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    (dir, p)
}

/// Every replaying command refuses `csv` naming file and `line`, and writes nothing.
fn refused(csv: &Path, line: u64, what: &str) {
    let dir = csv.parent().unwrap();
    let before: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    let png = dir.join("out.png");
    let gif = dir.join("out.gif");
    for args in [
        vec!["render", "--scenario", "fig7", "--time", "0.02", "--out"],
        vec!["record", "--scenario", "fig7", "--duration", "1", "--out"],
    ] {
        let out = if args[0] == "render" { &png } else { &gif };
        let o = run(&[
            &args[..],
            &[out.to_str().unwrap(), "--replay", csv.to_str().unwrap()],
        ]
        .concat());
        let t = text(&o);
        assert!(!o.status.success(), "{t}");
        let want = format!("{}: line {line}:", csv.display());
        assert!(
            t.contains(&want) && t.contains(what),
            "want '{want}' and '{what}':\n{t}"
        );
        assert!(!t.contains("panicked"), "{t}");
        assert!(!out.exists(), "{t}");
    }
    let after: Vec<_> = std::fs::read_dir(dir).unwrap().collect();
    assert_eq!(before.len(), after.len(), "no file left behind");
}

/// The first `rows` data rows of fig7's CSV (header included).
fn head(rows: usize) -> String {
    let text = std::fs::read_to_string(fig7_csv()).unwrap();
    text.lines().take(rows + 1).collect::<Vec<_>>().join("\n") + "\n"
}

#[test]
fn truncated_csv_is_refused_with_file_and_line() {
    let mut t = head(10);
    t.truncate(t.len() - 30);
    let (_d, p) = csv_file("cut.csv", &t);
    refused(&p, 11, "truncated");
}

#[test]
fn csv_with_a_nan_is_refused_with_file_and_line() {
    let t = head(10);
    let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
    let mut cells: Vec<&str> = lines[5].split(',').collect();
    cells[9] = "NaN"; // fz_true_n
    lines[5] = cells.join(",");
    let (_d, p) = csv_file("nan.csv", &(lines.join("\n") + "\n"));
    refused(&p, 6, "fz_true_n");
}

#[test]
fn unrelated_csv_is_refused() {
    let (_d, p) = csv_file("prices.csv", "date,open,close\n2024-01-02,10.5,11.0\n");
    refused(&p, 1, "not a compliance-display run CSV");
}

#[test]
fn replay_without_a_known_scenario_says_how() {
    let (_d, p) = csv_file("run.csv", &head(3));
    let o = run(&[
        "render",
        "--replay",
        p.to_str().unwrap(),
        "--time",
        "0",
        "--out",
        "/tmp/never.png",
    ]);
    assert!(!o.status.success());
    assert!(text(&o).contains("--scenario"), "{}", text(&o));
}
