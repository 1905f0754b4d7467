//! `compliance-display identify`: fit the nominal model from sensor data,
//! check it on held-out data, and compare with the plant; `--family` does it
//! for every plant of `compliance_sim::study::plant_family` and prints the tables.

use anyhow::Result;
use compliance_sim::Scenario;
use compliance_sim::device::pneumatics::CylinderParams;
use compliance_sim::study::identify::{Identification, identify_checked};
use compliance_sim::study::plant_family::{
    VariantResult, evaluate, plant_family, with_reference_feedforward,
};

/// `identify --sensor-study`: the floor table of
/// `compliance_sim::study::sensor_study` and, per resolution, on how many
/// plants the true model meets 0.1 N and 3 % (with the feed-forward). Exits
/// 3 (the experiment's "not valid") when a run was not valid.
pub fn run_sensor_study(bits: &[u32]) -> Result<()> {
    use compliance_sim::study::sensor_study::{BITS_RANGE, study};
    if bits.is_empty() || bits.iter().any(|b| !BITS_RANGE.contains(b)) {
        anyhow::bail!(
            "--bits: each resolution must lie in {}..={} bits, got {bits:?}",
            BITS_RANGE.start(),
            BITS_RANGE.end()
        );
    }
    println!(
        "sensor study: fig7's motion on every family plant, the true cylinder as the controller's model, position and pressure A/D at {bits:?} bits"
    );
    let rows = study(bits)?;
    print!("| plant |");
    for b in bits {
        print!(" {b} bits: force N, stiffness % (Eq. 5 / feed-forward) |");
    }
    println!();
    println!("|{}", " --- |".repeat(bits.len() + 1));
    let mut invalid = Vec::new();
    for (name, floors) in &rows {
        print!("| {name} |");
        for f in floors {
            let mark = if f.valid { "" } else { " (NOT VALID)" };
            if !f.valid {
                invalid.push(format!("{name} at {} bits", f.bits));
            }
            print!(
                " {:.3} / {:.3}, {:.2} / {:.2}{mark} |",
                f.force_n[0],
                f.force_n[1],
                100.0 * f.stiffness[0],
                100.0 * f.stiffness[1]
            );
        }
        println!();
    }
    for (k, b) in bits.iter().enumerate() {
        let met = rows
            .iter()
            .filter(|(_, f)| f[k].valid && f[k].force_n[1] <= 0.1 && f[k].stiffness[1] <= 0.03)
            .count();
        println!(
            "{b} bits: the true model meets 0.1 N and 3 % (feed-forward) on {met} of {} plants",
            rows.len()
        );
    }
    if invalid.is_empty() {
        return Ok(());
    }
    Err(super::experiment::InvalidRun {
        scenario: "sensor study".into(),
        problems: invalid,
    }
    .into())
}

/// Identifies the scenario's plant (or, with `family`, every plant of the
/// family) and prints fitted against true values and the verdict.
pub fn run(scenario: &str, family: bool) -> Result<()> {
    if family {
        return run_family();
    }
    let s = Scenario::load(scenario)?;
    let started = std::time::Instant::now();
    let ident = identify_checked(&s);
    println!(
        "identified the plant of '{}' from sensor data ({} samples per cylinder, {:.2} s)",
        s.name,
        ident.fit.samples,
        started.elapsed().as_secs_f64()
    );
    print_parameters(&ident, &s.plant, &s.nominal);
    for line in ident.verdict() {
        println!("{line}");
    }
    if let Some(why) = &ident.non_physical {
        anyhow::bail!("the fit is not a physical model, so it is not to be used: {why}");
    }
    Ok(())
}

/// The parameter table: fitted, true plant, old nominal.
fn print_parameters(ident: &Identification, p: &CylinderParams, n: &CylinderParams) {
    let fit = ident.fit.as_nominal(n);
    println!(
        "{:<30} {:>12} {:>12} {:>12}",
        "parameter", "fitted", "true plant", "old nominal"
    );
    for (name, get) in parameters() {
        let cell = |x: f64| {
            if x.is_finite() {
                format!("{x:>12.4}")
            } else {
                format!("{:>12}", "-")
            }
        };
        println!(
            "{name:<30} {} {} {}",
            cell(get(&fit)),
            cell(get(p)),
            cell(get(n))
        );
    }
    let law = ident
        .fit
        .friction_law
        .map_or("none fitted".to_string(), |l| format!("{l:?}"));
    println!("friction law: {law}");
    println!("force-fit residual RMS: {:.4} N", ident.fit.force_fit_rms_n);
}

/// A parameter's name with its unit, and how to read it (in that unit; NaN,
/// printed `-`, where the law has no such term).
type Parameter = (&'static str, fn(&CylinderParams) -> f64);

/// The parameters identification fits.
fn parameters() -> [Parameter; 9] {
    [
        ("mass m [kg]", |c| c.mass_kg),
        ("viscous b [N s/m]", |c| c.viscous_n_s_per_m),
        ("Coulomb friction F_c [N]", |c| c.coulomb_friction_n),
        ("static friction F_s [N]", |c| {
            c.coulomb_friction_n + c.stiction_excess_n()
        }),
        ("smoothing v_s [mm/s]", |c| {
            if c.coulomb_friction_n > 0.0 || c.stiction_excess_n() > 0.0 {
                c.friction_velocity_scale_m_per_s * 1e3
            } else {
                f64::NAN
            }
        }),
        ("Stribeck v_st [mm/s]", |c| {
            if c.stiction_excess_n() > 0.0 {
                c.stribeck_velocity_m_per_s * 1e3
            } else {
                f64::NAN
            }
        }),
        ("T_p [ms]", |c| c.pressure_time_constant_s * 1e3),
        ("k_p [kPa/V]", |c| c.pressure_gain_pa_per_v * 1e-3),
        ("k_v [kPa s/m]", |c| {
            c.velocity_coefficient_pa_s_per_m * 1e-3
        }),
    ]
}

/// `identify --family`: every variant, then the three Markdown tables (the
/// last with the controller's `l_r'` feed-forward on).
fn run_family() -> Result<()> {
    let family = plant_family()?;
    let mut results = Vec::new();
    let mut feedforward = Vec::new();
    for v in &family {
        eprintln!("{}: {}", v.name, v.description);
        let r = evaluate(v);
        for line in r.identification.verdict() {
            eprintln!("  {line}");
        }
        results.push(r);
        eprintln!("{}, with the l_r' feed-forward:", v.name);
        let r = evaluate(&with_reference_feedforward(v));
        for line in r.identification.verdict() {
            eprintln!("  {line}");
        }
        feedforward.push(r);
    }
    print_family_tables(&results);
    println!();
    print_feedforward_table(&results, &feedforward);
    let problems: Vec<String> = results
        .iter()
        .chain(&feedforward)
        .flat_map(|r| r.problems.iter().map(move |p| format!("{}: {p}", r.name)))
        .collect();
    if !problems.is_empty() {
        anyhow::bail!("runs that are not valid: {}", problems.join("; "));
    }
    Ok(())
}

/// Fitted vs true parameters, then the experiment's errors before and after
/// (and, for reference, with the true cylinder as the model).
fn print_family_tables(results: &[VariantResult]) {
    let params = parameters();
    let mut header = String::from("| variant |");
    for (name, _) in &params {
        header.push_str(&format!(" {name} |"));
    }
    println!("{header}");
    println!("|{}", " --- |".repeat(params.len() + 1));
    for r in results {
        let fit = r.identification.fit.as_nominal(&r.truth);
        let mut line = format!("| {} |", r.name);
        for (_, get) in &params {
            line.push_str(&format!(
                " {} / {} |",
                short(get(&fit)),
                short(get(&r.truth))
            ));
        }
        println!("{line}");
    }
    println!();
    println!(
        "| variant | friction law | model used (rod / valve) | force estimate RMS, nominal -> identified (true model) | realised stiffness RMS, nominal -> identified (true model) |"
    );
    println!("| --- | --- | --- | --- | --- |");
    for r in results {
        let i = &r.identification;
        let used = |kept: bool| if kept { "fitted" } else { "nominal" };
        let law = i.fit.friction_law.map_or("-".into(), |l| format!("{l:?}"));
        println!(
            "| {} | {law} | {} / {} | {} N -> **{} N** ({} N) | {} % -> **{} %** ({} %) |",
            r.name,
            used(i.rod_kept()),
            used(i.valve_kept()),
            short(r.before.force_rms_error_n),
            short(r.after.force_rms_error_n),
            short(r.true_model.force_rms_error_n),
            short(100.0 * r.before.stiffness_rms_rel_error),
            short(100.0 * r.after.stiffness_rms_rel_error),
            short(100.0 * r.true_model.stiffness_rms_rel_error),
        );
    }
}

/// The errors after identification without and with the controller's
/// filtered `l_r'` feed-forward (and, for reference, with the true cylinder
/// as the model).
fn print_feedforward_table(paper: &[VariantResult], feedforward: &[VariantResult]) {
    println!(
        "| variant | force estimate RMS, identified (true model): Eq. 5 -> with l_r' feed-forward | realised stiffness RMS, identified (true model): Eq. 5 -> with l_r' feed-forward |"
    );
    println!("| --- | --- | --- |");
    for (p, f) in paper.iter().zip(feedforward) {
        println!(
            "| {} | {} N ({} N) -> **{} N** ({} N) | {} % ({} %) -> **{} %** ({} %) |",
            p.name,
            short(p.after.force_rms_error_n),
            short(p.true_model.force_rms_error_n),
            short(f.after.force_rms_error_n),
            short(f.true_model.force_rms_error_n),
            short(100.0 * p.after.stiffness_rms_rel_error),
            short(100.0 * p.true_model.stiffness_rms_rel_error),
            short(100.0 * f.after.stiffness_rms_rel_error),
            short(100.0 * f.true_model.stiffness_rms_rel_error),
        );
    }
}

/// Three significant digits, or `-` for a value that is not finite.
fn short(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    let digits = if x.abs() >= 100.0 {
        0
    } else if x.abs() >= 10.0 {
        1
    } else if x.abs() >= 1.0 {
        2
    } else {
        3
    };
    format!("{x:.digits$}")
}
