//! `compliance-display identify`: fit the nominal model from sensor data.

use anyhow::Result;
use compliance_sim::Scenario;
use compliance_sim::identify::identify;

/// Identifies the scenario's plant and prints fitted against true values.
pub fn run(scenario: &str) -> Result<()> {
    let s = Scenario::load(scenario)?;
    let started = std::time::Instant::now();
    let fit = identify(&s);
    let p = &s.plant;
    let n = &s.nominal;
    println!(
        "identified the plant of '{}' from sensor data ({} samples per cylinder, {:.2} s)",
        s.name,
        fit.samples,
        started.elapsed().as_secs_f64()
    );
    println!(
        "{:<28} {:>12} {:>12} {:>12}",
        "parameter", "fitted", "true plant", "old nominal"
    );
    let row =
        |name: &str, f: f64, t: f64, o: f64| println!("{name:<28} {f:>12.4} {t:>12.4} {o:>12.4}");
    row("mass m [kg]", fit.mass_kg, p.mass_kg, n.mass_kg);
    row(
        "viscous b [N s/m]",
        fit.viscous_n_s_per_m,
        p.viscous_n_s_per_m,
        n.viscous_n_s_per_m,
    );
    row(
        "Coulomb friction [N]",
        fit.coulomb_friction_n,
        p.coulomb_friction_n,
        n.coulomb_friction_n,
    );
    row(
        "T_p [ms]",
        fit.pressure_time_constant_s * 1e3,
        p.pressure_time_constant_s * 1e3,
        n.pressure_time_constant_s * 1e3,
    );
    row(
        "k_p [kPa/V]",
        fit.pressure_gain_pa_per_v * 1e-3,
        p.pressure_gain_pa_per_v * 1e-3,
        n.pressure_gain_pa_per_v * 1e-3,
    );
    row(
        "k_v [kPa s/m]",
        fit.velocity_coefficient_pa_s_per_m * 1e-3,
        p.velocity_coefficient_pa_s_per_m * 1e-3,
        n.velocity_coefficient_pa_s_per_m * 1e-3,
    );
    println!("force-fit residual RMS: {:.4} N", fit.force_fit_rms_n);
    if let Some(why) = fit.non_physical(&s.nominal) {
        anyhow::bail!("the fit is not a physical model, so it is not to be used: {why}");
    }
    Ok(())
}
