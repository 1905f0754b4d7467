//! Tests of [`super::ranges`] and [`super::edited`] through whole scenarios.

use super::edited;
use super::{BUILT_INS, Scenario};

fn fig7() -> &'static str {
    BUILT_INS
        .iter()
        .find(|(n, _)| *n == "fig7")
        .expect("fig7")
        .1
}

/// fig7 with `old` replaced by `new`, loaded: the error's text.
fn refused(old: &str, new: &str) -> String {
    let text = fig7().replacen(old, new, 1);
    assert_ne!(text, fig7(), "{old} not in fig7");
    Scenario::from_toml_str(&text, "t.toml")
        .expect_err(new)
        .to_string()
}

#[test]
fn implausible_values_are_refused_with_the_reason() {
    for (old, new, key) in [
        (
            "coupling_stiffness_n_per_mm = 1.0",
            "coupling_stiffness_n_per_mm = 450.0",
            "operator.coupling_stiffness_n_per_mm",
        ),
        (
            "coupling_damping_n_s_per_m = 5.0",
            "coupling_damping_n_s_per_m = 3e5",
            "operator.coupling_damping_n_s_per_m",
        ),
        (
            "observer_time_constant_ms = 30.0",
            "observer_time_constant_ms = 8e-5",
            "control.observer_time_constant_ms",
        ),
        (
            "observer_time_constant_ms = 30.0",
            "observer_time_constant_ms = 6e6",
            "control.observer_time_constant_ms",
        ),
        (
            "z_n_per_mm = 0.5",
            "z_n_per_mm = 4e5",
            "stiffness.z_n_per_mm",
        ),
        (
            "amplitude_n_per_mm = 1.0",
            "amplitude_n_per_mm = 2.5e4",
            "stiffness.bump[0].amplitude_n_per_mm",
        ),
        ("mass_kg = 0.3", "mass_kg = 2e290", "plant.mass_kg"),
    ] {
        let e = refused(old, new);
        assert!(e.contains(key) && e.contains("plausible"), "{new}: {e}");
        assert!(e.len() < 400, "{new}: {} characters", e.len());
    }
    // The nominal model's keys meet the plant's bounds.
    let e = refused(
        "# [nominal] is empty",
        "[nominal]\npressure_time_constant_ms = 3e-7\n#",
    );
    assert!(e.contains("nominal.pressure_time_constant_ms"), "{e}");
    assert!(e.contains("3e-7") && !e.contains("0.0000003"), "{e}");
}

#[test]
fn runs_too_long_too_short_or_aliased_are_refused() {
    let long = fig7()
        .replacen("duration_s = 100.0", "duration_s = 9000.0", 1)
        .replacen("sample_period_ms = 10.0", "sample_period_ms = 0.5", 1)
        .replacen("plant_substeps = 5", "plant_substeps = 1", 1);
    let e = Scenario::from_toml_str(&long, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("ticks") && e.contains("18000000"), "{e}");
    let short = fig7()
        .replacen("duration_s = 100.0", "duration_s = 0.06", 1)
        .replacen("settle_s = 5.0", "settle_s = 0.0", 1);
    let e = Scenario::from_toml_str(&short, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("ticks"), "{e}");
    let e = refused("period_s = 40.0", "period_s = 0.05");
    assert!(
        e.contains("operator.motion.period_s") && e.contains("alias"),
        "{e}"
    );
}

#[test]
fn wrong_lengths_and_contradicting_keys_are_refused() {
    for (old, new, needle) in [
        (
            "reference_poles_rad_per_s = [30.0, 30.0, 30.0]",
            "reference_poles_rad_per_s = [20.0, 20.0, 20.0, 20.0]",
            "4 values",
        ),
        (
            "centre_mm = [0.0, 0.0, 0.0]\n\n[operator.motion]",
            "centre_mm = [1.0, 0.0, 0.0, 0.0, 0.0]\n\n[operator.motion]",
            "5 values",
        ),
        (
            "press_force_n = [0.0, 0.0, -2.0]",
            "press_force_n = [0.0, 0.0, -2.0, 0.5]",
            "operator.press_force_n",
        ),
        ("kind = \"reciprocate\"", "kind = \"hold\"", "hold"),
    ] {
        let e = refused(old, new);
        assert!(e.contains(needle), "{new}: {e}");
    }
    let row = |r: usize, n: usize| {
        let cells: Vec<&str> = (0..n)
            .map(|c| if c == r { "80.0" } else { "0.0" })
            .collect();
        format!("[{}]", cells.join(", "))
    };
    let matrix = |n: usize| (0..6).map(|r| row(r, n)).collect::<Vec<_>>().join(", ");
    let e = refused(
        "z_n_per_mm = 0.5\nrotational_n_m_per_rad = 50.0",
        &format!(
            "z_n_per_mm = 0.8\nrotational_n_m_per_rad = 50.0\nmatrix_si = [{}]",
            matrix(6)
        ),
    );
    assert!(
        e.contains("stiffness.z_n_per_mm") && e.contains("matrix_si"),
        "{e}"
    );
    let seven = fig7()
        .replacen("x_n_per_mm = 0.1\n", "", 1)
        .replacen("y_n_per_mm = 0.1\n", "", 1)
        .replacen("z_n_per_mm = 0.5\n", "", 1)
        .replacen(
            "rotational_n_m_per_rad = 50.0",
            &format!("matrix_si = [{}]", matrix(7)),
            1,
        );
    let e = Scenario::from_toml_str(&seven, "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("matrix_si[0]") && e.contains("7 values"), "{e}");
}

#[test]
fn edited_scenarios_meet_the_same_ranges() {
    let s = Scenario::from_toml_str(fig7(), "fig7").expect("fig7");
    assert!(edited::check_edited(&s, "edit").is_ok());
    let mut t = s.clone();
    t.control.observer_time_constant_s = 2e-9;
    let e = edited::check_edited(&t, "edit").unwrap_err();
    assert!(e.key == "control.observer_time_constant_ms", "{e}");
    let mut t = s.clone();
    t.field.bumps[0].amplitude_si = -6e9;
    let e = edited::check_edited(&t, "edit").unwrap_err();
    assert!(
        e.key.contains("bump[0]") && e.reason.contains("-6000000"),
        "{e}"
    );
    let mut t = s;
    t.operator.coupling_stiffness_n_per_m = 2.5e5;
    assert!(edited::check_edited(&t, "edit").is_err());
}

#[test]
fn a_motion_beyond_half_the_stroke_is_warned_of() {
    let wide = fig7().replacen("amplitude_mm = 13.2", "amplitude_mm = 31.0", 1);
    let s = Scenario::from_toml_str(&wide, "t.toml").expect("runs");
    let w = edited::warnings(&s);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("31 mm along y"), "{w:?}");
    // A rotation displayed that the fingertip never applies a torque about.
    let idle = fig7().replacen("displayed_axis = \"z\"", "displayed_axis = \"theta\"", 1);
    let s = Scenario::from_toml_str(&idle, "t.toml").expect("runs");
    let w = edited::warnings(&s);
    assert!(w.len() == 1 && w[0].contains("theta"), "{w:?}");
    for (name, text) in BUILT_INS {
        let s = Scenario::from_toml_str(text, name).expect("built-in");
        assert!(edited::warnings(&s).is_empty(), "{name}");
    }
}
