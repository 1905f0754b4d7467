//! The command line: bad input gives a short message and a non-zero exit,
//! never a panic and never a partial output file; runs are deterministic.

use std::path::Path;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_compliance-display"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

/// Asserts a clean failure whose message contains every `needle`.
fn fails_with(args: &[&str], needles: &[&str]) -> String {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{args:?} succeeded: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: expected '{n}' in: {stderr}");
    }
    stderr
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn unknown_scenario_and_missing_file() {
    fails_with(&["experiment", "fig9", "--out", "/tmp"], &["fig9", "fig7"]);
    fails_with(
        &["experiment", "/nonexistent/x.toml", "--out", "/tmp"],
        &["/nonexistent/x.toml", "cannot read"],
    );
}

#[test]
fn bad_scenario_file_names_file_and_key_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    let cases = [
        (
            "name = \"x\"\nduration_s = 10.0\n[plant]\nmass_kg = -1.0\n",
            "plant.mass_kg",
        ),
        (
            "name = \"x\"\nduration_s = 10.0\n[plant]\nmas_kg = 1.0\n",
            "did you mean `mass_kg`",
        ),
        ("name = \"x\"\nduration_s = nan\n", "duration_s"),
        (
            "name = \"x\"\nduration_s = 10.0\n[control]\nsample_period_ms = inf\n",
            "control.sample_period_ms",
        ),
        (
            "name = \"x\"\nduration_s = 10.0\n[operator]\ncentre_mm = [0.0, 0.0, 80.0]\n",
            "unreachable",
        ),
        ("name = \"x\"\nduration_s = [\n", "bad.toml"),
    ];
    let out = dir.path().join("out");
    for (text, needle) in cases {
        std::fs::write(&path, text).unwrap();
        fails_with(
            &[
                "experiment",
                path.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &["bad.toml", needle],
        );
        assert!(
            files_in(&out).is_empty(),
            "output written for {needle}: {:?}",
            files_in(&out)
        );
    }
}

#[test]
fn unwritable_output_is_a_clean_error() {
    fails_with(
        &["experiment", "fig7", "--out", "/proc/no-such-dir/x"],
        &["/proc/no-such-dir/x"],
    );
    fails_with(
        &["render", "--out", "/proc/no-such-dir/x.png", "--time", "0"],
        &["/proc/no-such-dir"],
    );
}

#[test]
fn bad_sizes_and_times_are_refused() {
    fails_with(
        &["render", "--size", "0x10", "--out", "/tmp/x.png"],
        &["size"],
    );
    fails_with(
        &["render", "--size", "100000x10", "--out", "/tmp/x.png"],
        &["16384"],
    );
    fails_with(
        &["render", "--size", "axb", "--out", "/tmp/x.png"],
        &["size"],
    );
    fails_with(
        &["render", "--time", "NaN", "--out", "/tmp/x.png"],
        &["--time"],
    );
    fails_with(&["render", "--time=-3", "--out", "/tmp/x.png"], &["--time"]);
    fails_with(&["render", "--time", "1", "--out", "/tmp/x.jpg"], &[".png"]);
    fails_with(&["soak", "--hours", "0"], &["--hours"]);
    fails_with(
        &["stability", "--coupling-n-per-mm=-1", "--out", "/tmp"],
        &["coupling"],
    );
}

#[test]
fn experiment_writes_csv_and_png_and_is_bit_identical() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    for d in [&a, &b] {
        let out = run(&["experiment", "fig7", "--out", d.to_str().unwrap()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.contains("stiffness RMS error"), "{stdout}");
    }
    assert_eq!(
        files_in(&a),
        vec!["fig7.csv".to_string(), "fig7.png".to_string()]
    );
    let csv_a = std::fs::read(a.join("fig7.csv")).unwrap();
    let csv_b = std::fs::read(b.join("fig7.csv")).unwrap();
    assert_eq!(csv_a, csv_b, "CSV differs between runs");
    let text = String::from_utf8(csv_a).unwrap();
    let header = text.lines().next().unwrap();
    assert_eq!(
        header,
        "t_s,x_mm,y_mm,z_mm,phi_rad,theta_rad,psi_rad,fx_true_n,fy_true_n,fz_true_n,fx_est_n,fy_est_n,fz_est_n,k_model_n_per_mm,k_realized_true_n_per_mm,k_realized_est_n_per_mm"
    );
    assert_eq!(
        text.lines().count(),
        1 + 10001,
        "one row per 10 ms tick over 100 s, plus t = 0"
    );
    let png = image::open(a.join("fig7.png")).unwrap();
    assert_eq!((png.width(), png.height()), (1200, 1000));
}

#[test]
fn render_too_large_for_the_adapter_is_a_clean_error() {
    let out = run(&[
        "render",
        "--size",
        "16384x16384",
        "--time",
        "0",
        "--out",
        "/tmp/compliance-display-huge.png",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(!stderr.contains("panicked"), "{stderr}");
    if stderr.contains("no GPU adapter") {
        assert!(
            std::env::var("REQUIRE_GPU_TESTS").is_err(),
            "GPU required: {stderr}"
        );
        eprintln!("WARNING: GPU size-limit test SKIPPED: no GPU adapter");
        return;
    }
    assert!(stderr.contains("16384x16384"), "{stderr}");
    assert!(!Path::new("/tmp/compliance-display-huge.png").exists());
}

/// A headless run that succeeds says nothing starting with `error:`. Mesa's
/// Vulkan device-select layer used to connect to Wayland when the instance
/// enabled `VK_KHR_wayland_surface`, and libwayland printed "error:
/// XDG_RUNTIME_DIR is invalid or not set" twice; the variables are removed so
/// that a desktop session's own Wayland set-up cannot hide it.
#[test]
fn headless_render_prints_no_error_lines() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("frame.png");
    let out = bin()
        .args(["render", "--time", "1", "--size", "64x40", "--out"])
        .arg(&png)
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .env_remove("NODEVICE_SELECT")
        .output()
        .expect("binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    if stderr.contains("no GPU adapter") {
        assert!(
            std::env::var("REQUIRE_GPU_TESTS").is_err(),
            "GPU required: {stderr}"
        );
        eprintln!("WARNING: headless stderr test SKIPPED: no GPU adapter");
        return;
    }
    assert!(out.status.success(), "render failed: {stderr}");
    assert!(png.exists());
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.trim_start().starts_with("error:"))
        .collect();
    assert!(errors.is_empty(), "error lines on success: {errors:?}");
}

/// Without a display the app says so in one line, names the headless
/// commands and exits non-zero, without winit's source path in the registry.
#[test]
fn gui_without_a_display_says_so_and_names_the_headless_commands() {
    for args in [&["gui", "--frames", "2"][..], &[][..]] {
        let out = bin()
            .args(args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("WAYLAND_SOCKET")
            .output()
            .expect("binary runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded: {stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
        for needle in [
            "no display found",
            "neither DISPLAY nor WAYLAND_DISPLAY",
            "compliance-display experiment fig7 --out out",
            "compliance-display render ",
        ] {
            assert!(stderr.contains(needle), "expected '{needle}' in: {stderr}");
        }
        for path in [".cargo", "registry", "winit-", ".rs:"] {
            assert!(!stderr.contains(path), "'{path}' in: {stderr}");
        }
    }
}
