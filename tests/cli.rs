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
    fails_with(&["soak", "--hours", "1e-9"], &["--hours", "10 s"]);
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
        "t_s,x_mm,y_mm,z_mm,phi_rad,theta_rad,psi_rad,fx_true_n,fy_true_n,fz_true_n,fx_est_n,fy_est_n,fz_est_n,k_model_n_per_mm,k_realized_true_n_per_mm,k_realized_est_n_per_mm,tx_true_n_m,ty_true_n_m,tz_true_n_m,tx_est_n_m,ty_est_n_m,tz_est_n_m,fault_detected,\
         p1_abs_kpa_1,p1_abs_kpa_2,p1_abs_kpa_3,p1_abs_kpa_4,p1_abs_kpa_5,p1_abs_kpa_6,\
         p2_abs_kpa_1,p2_abs_kpa_2,p2_abs_kpa_3,p2_abs_kpa_4,p2_abs_kpa_5,p2_abs_kpa_6,\
         u_v_1,u_v_2,u_v_3,u_v_4,u_v_5,u_v_6"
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
            std::env::var("ALLOW_NO_GPU").is_ok_and(|v| v == "1"),
            "GPU required: {stderr}"
        );
        eprintln!("WARNING: GPU size-limit test SKIPPED: no GPU adapter");
        return;
    }
    assert!(stderr.contains("16384x16384"), "{stderr}");
    assert!(!Path::new("/tmp/compliance-display-huge.png").exists());
}

#[test]
fn views_and_cameras_are_checked_and_every_view_renders() {
    fails_with(
        &["render", "--view", "front", "--out", "/tmp/x.png"],
        &["front", "iso, top, side or contact"],
    );
    fails_with(
        &["render", "--camera", "10,20", "--out", "/tmp/x.png"],
        &["AZIMUTH_DEG,ELEVATION_DEG,DISTANCE_MM"],
    );
    fails_with(
        &["render", "--camera=0,95,200", "--out", "/tmp/x.png"],
        &["elevation"],
    );
    fails_with(
        &[
            "render",
            "--view",
            "top",
            "--camera=0,30,200",
            "--out",
            "/tmp/x.png",
        ],
        &["--camera"],
    );
    let dir = tempfile::tempdir().unwrap();
    let mut images = Vec::new();
    for extra in [
        &["--view", "iso"][..],
        &["--view", "top"],
        &["--view", "side"],
        &["--view", "contact"],
        &["--camera=-90,20,250"],
        &["--no-map"],
    ] {
        let out_path = dir.path().join(format!("v{}.png", images.len()));
        let mut args = vec![
            "render",
            "--scenario",
            "fig7",
            "--time",
            "2",
            "--size",
            "160x90",
            "--out",
        ];
        let p = out_path.to_str().unwrap().to_string();
        args.push(&p);
        args.extend_from_slice(extra);
        let out = run(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        if stderr.contains("no GPU adapter") {
            assert!(
                std::env::var("ALLOW_NO_GPU").is_ok_and(|v| v == "1"),
                "GPU required: {stderr}"
            );
            eprintln!("WARNING: view render test SKIPPED: no GPU adapter");
            return;
        }
        assert!(out.status.success(), "{extra:?}: {stderr}");
        images.push(std::fs::read(&out_path).unwrap());
    }
    // Every camera (and the map left out) gives another picture.
    for i in 0..images.len() {
        for j in 0..i {
            assert_ne!(images[i], images[j], "views {i} and {j} look the same");
        }
    }
}

/// fig7 with `old` replaced by `new`, named `case`, written into `dir`.
fn fig7_variant(dir: &Path, old: &str, new: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fig7.toml"),
    )
    .unwrap();
    assert!(text.contains(old), "fixture lacks {old}");
    let text = text
        .replacen(old, new, 1)
        .replacen("name = \"fig7\"", "name = \"case\"", 1);
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn invalid_runs_exit_3_keep_their_csv_and_never_print_nan() {
    let dir = tempfile::tempdir().unwrap();
    // Within the plausible ranges (scenario/ranges.rs) but still not a
    // display: 1e308 kg rods, 1e9 N s/m and 1e6 rad/s poles are refused at
    // load now (below).
    for (old, new, why) in [
        ("z_n_per_mm = 0.5", "z_n_per_mm = 1e-9", "end stop"),
        (
            "viscous_n_s_per_m = 3.0",
            "viscous_n_s_per_m = 1e4",
            "chamber pressure",
        ),
        (
            "reference_poles_rad_per_s = [30.0, 30.0, 30.0]",
            "reference_poles_rad_per_s = [250.0, 250.0, 250.0]",
            "oscillates",
        ),
    ] {
        let scenario = fig7_variant(dir.path(), old, new);
        let out_dir = dir.path().join("out");
        let o = run(&[
            "experiment",
            scenario.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        let all = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(o.status.code(), Some(3), "{new}: {all}");
        assert!(
            all.contains("NOT VALID") && all.contains(why),
            "{new}: {all}"
        );
        assert!(
            !all.contains("NaN") && !all.contains("inf "),
            "{new}: {all}"
        );
        assert!(
            out_dir.join("case.csv").exists(),
            "{new}: CSV kept for inspection"
        );
    }
    for (old, new, key) in [
        ("mass_kg = 0.3", "mass_kg = 1e308", "plant.mass_kg"),
        (
            "viscous_n_s_per_m = 3.0",
            "viscous_n_s_per_m = 1e9",
            "plant.viscous_n_s_per_m",
        ),
        (
            "reference_poles_rad_per_s = [30.0, 30.0, 30.0]",
            "reference_poles_rad_per_s = [1e6, 1e6, 1e6]",
            "Nyquist",
        ),
    ] {
        let scenario = fig7_variant(dir.path(), old, new);
        fails_with(
            &["experiment", scenario.to_str().unwrap(), "--out", "/tmp"],
            &[key, "plausible"],
        );
    }
    // Certain nonsense is refused at load, naming the key.
    let scenario = fig7_variant(
        dir.path(),
        "pressure_time_constant_ms = 30.0",
        "pressure_time_constant_ms = 1e-300",
    );
    fails_with(
        &["experiment", scenario.to_str().unwrap(), "--out", "/tmp"],
        &["plant.pressure_time_constant_ms", "integration step"],
    );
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
            std::env::var("ALLOW_NO_GPU").is_ok_and(|v| v == "1"),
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

#[test]
fn identification_of_a_near_sign_friction_reports_what_it_kept() {
    // fig7-mismatch with a friction smoothing speed of 0.1 mm/s: the old fit
    // (smoothing speed fixed at 0.5 mm/s) came out with a negative viscosity
    // and was refused; now the friction law is fitted too, and the command
    // says which model each part uses, with the held-out residuals.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/fig7-mismatch.toml"),
    )
    .unwrap()
    .replacen(
        "friction_velocity_scale_mm_per_s = 0.5",
        "friction_velocity_scale_mm_per_s = 0.1",
        1,
    )
    .replacen("plant_substeps = 20", "plant_substeps = 200", 1)
    .replacen("name = \"fig7-mismatch\"", "name = \"fv01\"", 1);
    let path = dir.path().join("fv01.toml");
    std::fs::write(&path, text).unwrap();
    let out = run(&["identify", "--scenario", path.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for needle in [
        "rod (m, b, friction): fitted model used (held-out residual",
        "valve (T_p, k_p, k_v): fitted model used (held-out residual",
        "smoothing v_s [mm/s]",
        "friction law: Coulomb",
    ] {
        assert!(stdout.contains(needle), "'{needle}' not in: {stdout}");
    }
    assert!(!stdout.contains("NaN"), "{stdout}");
}

/// SIGINT, SIGTERM or SIGHUP during a long experiment: a message, a non-zero
/// exit, and nothing in the output folder (no CSV, no temporary file).
#[cfg(unix)]
#[test]
fn interrupted_experiments_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = fig7_variant(dir.path(), "duration_s = 100.0", "duration_s = 20000.0");
    for signal in ["INT", "TERM", "HUP"] {
        let out = dir.path().join(format!("out-{signal}"));
        let child = bin()
            .args(["experiment", scenario.to_str().unwrap(), "--out"])
            .arg(&out)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait for the temporary CSV (the run has started).
        let started = std::time::Instant::now();
        while files_in(&out).is_empty() && started.elapsed().as_secs() < 20 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(300));
        let kill = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "SIG{signal}: {stderr}");
        assert!(stderr.contains("interrupted"), "SIG{signal}: {stderr}");
        assert!(
            files_in(&out).is_empty(),
            "SIG{signal} left {:?}",
            files_in(&out)
        );
    }
}

#[test]
fn soak_reports_flat_memory_and_its_bounds() {
    let o = run(&["soak", "--hours", "0.05"]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for line in [
        "non-finite       none",
        "numerical resets 0",
        "memory (RSS)",
    ] {
        assert!(stdout.contains(line), "{line}: {stdout}");
    }
}

#[test]
fn scripted_faults_are_detected_in_the_csv_and_bad_fault_tables_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/examples/fig7-faults.toml"
    );
    let o = run(&["experiment", example, "--out", out]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.path().join("fig7-faults.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|c| *c == "fault_detected").unwrap();
    assert_eq!((k, header.len()), (22, 41));
    let codes: Vec<&str> = lines.map(|l| l.split(',').nth(k).unwrap()).collect();
    // Stuck 20-30 s on leg 3, pressure dropout 50-55 s on leg 5: detected,
    // and nothing before the first (rows are 10 ms apart from t = 0).
    assert!(codes[..2000].iter().all(|c| c.is_empty()));
    assert!(codes.contains(&"position_stuck:3"));
    assert!(codes[5001..5010].iter().all(|c| *c == "pressure_dropout:5"));
    assert!(codes.last().unwrap().is_empty(), "cleared at the end");

    let text = std::fs::read_to_string(example).unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, text.replace("leg = 3", "leg = 7")).unwrap();
    fails_with(
        &["experiment", bad.to_str().unwrap(), "--out", out],
        &["fault[0].leg", "1..6"],
    );
    std::fs::write(
        &bad,
        text.replace("\"position_stuck\"", "\"position_stuk\""),
    )
    .unwrap();
    fails_with(
        &["experiment", bad.to_str().unwrap(), "--out", out],
        &["position_stuck"],
    );
}

#[test]
fn the_feedforward_example_scenario_runs_and_beats_fig7() {
    // docs/examples/fig7-feedforward.toml is fig7 with the l_r' feed-forward:
    // measured 0.56 % realised-stiffness error against fig7's 1.77 %.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let stiffness = |scenario: &str| -> f64 {
        let o = run(&["experiment", scenario, "--out", out]);
        let stdout = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(o.status.success(), "{scenario}: {stdout}");
        let line = stdout
            .lines()
            .find(|l| l.starts_with("stiffness RMS error"))
            .unwrap_or_else(|| panic!("{stdout}"));
        line.split_whitespace().nth(3).unwrap().parse().unwrap()
    };
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/examples/fig7-feedforward.toml"
    );
    let (ff, paper) = (stiffness(example), stiffness("fig7"));
    assert!(ff < 0.8 && ff < 0.5 * paper, "{ff} % against {paper} %");
    assert!(dir.path().join("fig7-feedforward.csv").exists());
}

/// `family`: every variant on every motion, one table row each; a variant
/// that is not valid (a 300 kPa supply against the nominal 400 kPa, below the
/// installed band: the detector reports a supply drop) makes the command
/// exit 3 and is named.
#[test]
fn family_prints_a_row_per_run_and_fails_on_an_invalid_variant() {
    let dir = tempfile::tempdir().unwrap();
    let motion = std::fs::read_to_string("docs/examples/fig7-physical.toml")
        .unwrap()
        .replacen("duration_s = 100.0", "duration_s = 8.0", 1)
        .replacen("settle_s = 5.0", "settle_s = 2.0", 1);
    std::fs::write(dir.path().join("m.toml"), motion).unwrap();
    let family = "name = \"t\"\nmotions = [\"m.toml\"]\n[all.control]\nfault_detection = true\n\
        [all.nominal]\nsupply_pressure_kpa = 400.0\n\
        [[variant]]\nname = \"same\"\ndescription = \"d\"\n\
        [[variant]]\nname = \"low\"\ndescription = \"d\"\nplant = { supply_pressure_kpa = 300.0 }\n";
    let path = dir.path().join("f.toml");
    std::fs::write(&path, family).unwrap();
    let out = run(&["family", path.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{stdout}");
    let rows: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("| same") || l.starts_with("| low"))
        .collect();
    assert_eq!(rows.len(), 2, "{stdout}");
    assert!(rows[0].ends_with("| valid |"), "{}", rows[0]);
    assert!(
        rows[1].contains("NOT VALID") && rows[1].contains("supply_drop"),
        "{}",
        rows[1]
    );
    assert!(stdout.contains("1 of 2 runs valid"), "{stdout}");
    assert!(!stdout.contains("NaN"), "{stdout}");
}

/// The sensor study refuses resolutions outside 8..=24 bits before running.
#[test]
fn sensor_study_refuses_impossible_resolutions() {
    fails_with(
        &["identify", "--sensor-study", "--bits", "12,30"],
        &["--bits", "8..=24"],
    );
    fails_with(&["identify", "--bits", "12"], &["--sensor-study"]);
}
