//! Every bad scenario value gives an error naming its key; the loader never panics.

use compliance_sim::Scenario;
use compliance_sim::scenario::BUILT_INS;
use proptest::prelude::*;

fn fig7_text() -> &'static str {
    BUILT_INS.iter().find(|(n, _)| *n == "fig7").unwrap().1
}

/// fig7 with `old` replaced by `new` (which must occur).
fn edited(old: &str, new: &str) -> String {
    let t = fig7_text();
    assert!(t.contains(old), "fixture lacks {old}");
    t.replacen(old, new, 1)
}

fn err_of(text: &str) -> compliance_sim::ScenarioError {
    Scenario::from_toml_str(text, "test.toml").expect_err("must be rejected")
}

#[test]
fn each_bad_value_names_its_key() {
    let cases: &[(&str, &str, &str)] = &[
        ("mass_kg = 0.3", "mass_kg = 0.0", "plant.mass_kg"),
        ("mass_kg = 0.3", "mass_kg = -1.0", "plant.mass_kg"),
        ("mass_kg = 0.3", "mass_kg = nan", "plant.mass_kg"),
        ("mass_kg = 0.3", "mass_kg = inf", "plant.mass_kg"),
        ("bore_mm = 10.0", "bore_mm = 2.0", "plant.rod_mm"),
        (
            "viscous_n_s_per_m = 3.0",
            "viscous_n_s_per_m = -3.0",
            "plant.viscous_n_s_per_m",
        ),
        (
            "pressure_time_constant_ms = 30.0",
            "pressure_time_constant_ms = 0.0",
            "plant.pressure_time_constant_ms",
        ),
        (
            "supply_pressure_kpa = 400.0",
            "supply_pressure_kpa = 100.0",
            "plant.operating_pressure_kpa",
        ),
        ("duration_s = 100.0", "duration_s = -1.0", "duration_s"),
        (
            "sample_period_ms = 10.0",
            "sample_period_ms = 0.0",
            "control.sample_period_ms",
        ),
        (
            "plant_substeps = 5",
            "plant_substeps = 0",
            "control.plant_substeps",
        ),
        (
            "observer_time_constant_ms = 30.0",
            "observer_time_constant_ms = -30.0",
            "control.observer_time_constant_ms",
        ),
        (
            "reference_velocity_filter_ms = 0.0",
            "reference_velocity_filter_ms = -100.0",
            "control.reference_velocity_filter_ms",
        ),
        (
            "reference_poles_rad_per_s = [30.0, 30.0, 30.0]",
            "reference_poles_rad_per_s = [30.0, 0.0, 30.0]",
            "control.reference_poles_rad_per_s[1]",
        ),
        ("stroke_mm = 50.0", "stroke_mm = 0.0", "geometry.stroke_mm"),
        (
            "base_half_angle_deg = 15.0",
            "base_half_angle_deg = 45.0",
            "geometry.platform_half_angle_deg",
        ),
        (
            "z_n_per_mm = 0.5",
            "z_n_per_mm = 0.0",
            "stiffness.z_n_per_mm",
        ),
        (
            "amplitude_n_per_mm = 1.0",
            "amplitude_n_per_mm = -0.7",
            "stiffness",
        ),
        (
            "width_mm2 = 10.0",
            "width_mm2 = 0.0",
            "stiffness.bump[0].width_mm2",
        ),
        ("amplitude_mm = 13.2", "amplitude_mm = 100.0", "operator"),
        (
            "period_s = 40.0",
            "period_s = 0.0",
            "operator.motion.period_s",
        ),
        (
            "coupling_stiffness_n_per_mm = 1.0",
            "coupling_stiffness_n_per_mm = 0.0",
            "operator.coupling_stiffness_n_per_mm",
        ),
        ("adc_bits = 12", "adc_bits = 40", "sensors.adc_bits"),
        (
            "position_noise_um = 0.0",
            "position_noise_um = -1.0",
            "sensors.position_noise_um",
        ),
    ];
    for (old, new, key) in cases {
        let e = err_of(&edited(old, new));
        assert!(
            e.key.starts_with(key),
            "{new}: expected key {key}, got '{}' ({})",
            e.key,
            e.reason
        );
        assert_eq!(e.file, "test.toml");
        assert!(!e.reason.is_empty());
    }
}

#[test]
fn unknown_key_is_rejected_with_suggestion() {
    let e = err_of(&edited("mass_kg = 0.3", "mass_kgg = 0.3"));
    assert!(e.key.contains("plant") && e.key.contains("mass_kgg"), "{e}");
    assert!(e.reason.contains("did you mean `mass_kg`"), "{e}");
    let e = err_of(&edited("[sensors]", "[sensorz]"));
    assert!(e.reason.contains("did you mean `sensors`"), "{e}");
}

#[test]
fn malformed_toml_and_wrong_types_are_errors() {
    let e = err_of("name = \"x\"\nduration_s = [");
    assert!(e.to_string().contains("test.toml"), "{e}");
    let e = err_of(&edited("mass_kg = 0.3", "mass_kg = \"heavy\""));
    assert!(e.key.contains("mass_kg"), "{e}");
    let e = err_of("duration_s = 1.0");
    assert!(e.reason.contains("name"), "{e}");
}

#[test]
fn missing_file_and_unknown_built_in_are_errors() {
    let e = Scenario::load("/nonexistent/dir/x.toml").unwrap_err();
    assert!(e.reason.contains("cannot read"), "{e}");
    let e = Scenario::load("fig9").unwrap_err();
    assert!(e.reason.contains("fig7"), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Arbitrary numbers in any numeric field: an Ok or a keyed error, never a panic.
    #[test]
    fn loader_never_panics_on_numbers(idx in 0usize..60, value in prop_oneof![
        any::<f64>(), Just(f64::NAN), Just(f64::INFINITY), Just(-0.0), -1e3f64..1e3
    ]) {
        let text = fig7_text();
        let numeric_lines: Vec<(usize, &str)> = text.lines().enumerate()
            .filter(|(_, l)| l.contains(" = ") && !l.starts_with('#') && l.split(" = ").nth(1).map(|v| v.trim().parse::<f64>().is_ok()).unwrap_or(false))
            .collect();
        let (line_no, line) = numeric_lines[idx % numeric_lines.len()];
        let key = line.split(" = ").next().unwrap();
        let v = if value.is_nan() { "nan".to_string() } else if value.is_infinite() { if value > 0.0 { "inf".into() } else { "-inf".into() } } else { format!("{value:?}") };
        let new_text: String = text.lines().enumerate()
            .map(|(i, l)| if i == line_no { format!("{key} = {v}") } else { l.to_string() })
            .collect::<Vec<_>>().join("\n");
        match Scenario::from_toml_str(&new_text, "p.toml") {
            Ok(s) => prop_assert!(s.duration_s.is_finite()),
            Err(e) => { prop_assert!(!e.key.is_empty()); prop_assert!(!e.reason.is_empty()); }
        }
    }

    /// Arbitrary text: never a panic.
    #[test]
    fn loader_never_panics_on_garbage(text in "\\PC{0,200}") {
        let _ = Scenario::from_toml_str(&text, "g.toml");
    }

    /// Arbitrary names: accepted only as plain file stems, otherwise refused
    /// naming `name`, with a short message free of control characters.
    #[test]
    fn names_are_plain_file_stems_or_refused(name in "\\PC{0,80}") {
        let escaped: String = name.chars().flat_map(|c| c.escape_default()).collect();
        let text = edited("name = \"fig7\"", &format!("name = \"{escaped}\""));
        match Scenario::from_toml_str(&text, "n.toml") {
            Ok(s) => {
                prop_assert!(!s.name.is_empty() && !s.name.starts_with('.'));
                prop_assert!(s.name.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)));
            }
            Err(e) => {
                prop_assert!(e.to_string().len() < 800);
                prop_assert!(!e.to_string().chars().any(|c| c.is_control()), "{e}");
            }
        }
    }

    /// Huge values of every kind: a short keyed error, never a panic.
    #[test]
    fn huge_inputs_give_short_messages(len in 1_000usize..200_000, which in 0usize..3) {
        let blob = "z".repeat(len);
        let text = match which {
            0 => format!("{}\n[plant]\n{blob} = 1.0\n", fig7_text()),
            1 => edited("description = \"", &format!("description = \"{blob}")),
            _ => edited("mass_kg = 0.3", &format!("mass_kg = \"{blob}\"")),
        };
        if let Err(e) = Scenario::from_toml_str(&text, "h.toml") {
            prop_assert!(e.to_string().len() < 1_000, "{} bytes", e.to_string().len());
        }
    }
}

#[test]
fn names_must_be_plain_file_stems() {
    for bad in [
        "../x",
        "/tmp/abs",
        "a/b",
        "a\\\\b",
        "nul\\u0000byte",
        ".hidden",
        "..",
        "sp ace",
        "",
        "é",
    ] {
        let text = edited("name = \"fig7\"", &format!("name = \"{bad}\""));
        let e = err_of(&text);
        assert_eq!(e.key, "name", "{bad:?}: {e}");
        let msg = e.to_string();
        assert!(!msg.contains('\0'), "raw NUL in the message: {msg:?}");
    }
    let long = "n".repeat(10_000);
    let e = err_of(&edited("name = \"fig7\"", &format!("name = \"{long}\"")));
    assert_eq!(e.key, "name");
    assert!(
        e.to_string().len() < 400,
        "the message echoes the whole name"
    );
    for good in ["fig7", "my-run_2.b", "A1"] {
        let text = edited("name = \"fig7\"", &format!("name = \"{good}\""));
        Scenario::from_toml_str(&text, "test.toml").unwrap_or_else(|e| panic!("{good}: {e}"));
    }
}

#[test]
fn settling_must_leave_something_to_measure() {
    for settle in ["100.0", "150.0"] {
        let e = err_of(&edited("settle_s = 5.0", &format!("settle_s = {settle}")));
        assert_eq!(e.key, "experiment.settle_s");
        assert!(e.to_string().contains("duration_s"), "{e}");
    }
    let ok = edited("settle_s = 5.0", "settle_s = 99.0");
    Scenario::from_toml_str(&ok, "test.toml").expect("99 s of settling in a 100 s run");
}

#[test]
fn huge_inputs_are_refused_quickly_with_short_messages() {
    let big = format!(
        "{}\n# {}\n",
        fig7_text(),
        "x".repeat(compliance_sim::scenario::MAX_SCENARIO_BYTES)
    );
    let t = std::time::Instant::now();
    let e = err_of(&big);
    assert!(e.reason.contains("at most"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 1.0);
    // A 1 MB-long unknown key: named, but not echoed whole.
    let key = "k".repeat(500_000);
    let e = err_of(&format!("{}\n[plant]\n{key} = 1.0\n", fig7_text()));
    assert!(
        e.to_string().len() < 1000,
        "{} bytes of message",
        e.to_string().len()
    );
}

#[test]
fn list_tables_and_missing_fields_name_the_right_key() {
    let e = err_of(&edited("[plant]", "[[plant]]"));
    assert!(e.key.starts_with("plant"), "{e}");
    assert!(e.reason.contains("write `[plant]`"), "{e}");
    let e = err_of("duration_s = 10.0\n");
    assert_eq!(e.key, "name", "{e}");
    // `[[stiffness.bump]]` stays a list.
    Scenario::from_toml_str(fig7_text(), "test.toml").expect("fig7 has a bump list");
}

#[test]
fn stiction_keys_load_and_are_checked() {
    // fig7's [plant] friction line, replaced.
    let with = |lines: &str| edited("coulomb_friction_n = 0.0", lines);
    let s = Scenario::from_toml_str(
        &with(
            "coulomb_friction_n = 0.8\nstatic_friction_n = 1.3\nstribeck_velocity_mm_per_s = 2.0",
        ),
        "test.toml",
    )
    .expect("stiction plant loads");
    assert_eq!(s.plant.static_friction_n, 1.3);
    assert!((s.plant.stribeck_velocity_m_per_s - 2e-3).abs() < 1e-12);
    // The controller's model never inherits the plant's stiction.
    assert_eq!(s.nominal.static_friction_n, 0.0);
    let e = err_of(&with("coulomb_friction_n = 0.8\nstatic_friction_n = 0.5"));
    assert_eq!(e.key, "plant.static_friction_n", "{e}");
    let e = err_of(&with(
        "coulomb_friction_n = 0.0\nstatic_friction_n = 1.0\nstribeck_velocity_mm_per_s = 0.0",
    ));
    assert_eq!(e.key, "plant.stribeck_velocity_mm_per_s", "{e}");
}

#[test]
fn a_whole_file_error_has_no_key_dash() {
    let e = compliance_sim::Scenario::load("/no/such/nope.toml").expect_err("missing");
    let text = e.to_string();
    assert!(
        text.starts_with("/no/such/nope.toml: cannot read"),
        "{text}"
    );
    assert!(!text.contains("-:"), "{text}");
}
