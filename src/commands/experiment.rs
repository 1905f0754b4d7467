//! `compliance-display experiment`: run, write CSV and figure, print a summary.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use compliance_sim::Scenario;
use compliance_sim::experiment;

use crate::output::{AtomicFile, ensure_dir, write_atomic};

/// Runs `scenario_arg` and writes `<out>/<name>.csv` and `<out>/<name>.png`.
pub fn run(scenario_arg: &str, out: &Path, identified: bool) -> Result<()> {
    let mut scenario = Scenario::load(scenario_arg)?;
    if identified {
        let fit = compliance_sim::identify::identify(&scenario);
        println!(
            "identified nominal model: m {:.3} kg, b {:.2} N s/m, friction {:.3} N, T_p {:.1} ms, k_p {:.1} kPa/V",
            fit.mass_kg,
            fit.viscous_n_s_per_m,
            fit.coulomb_friction_n,
            fit.pressure_time_constant_s * 1e3,
            fit.pressure_gain_pa_per_v * 1e-3
        );
        scenario.nominal = fit.as_nominal(&scenario.nominal);
        scenario.name = format!("{}-identified", scenario.name);
    }
    ensure_dir(out)?;
    let started = Instant::now();
    let run = experiment::run(&scenario);
    let wall = started.elapsed();
    let csv_path = out.join(format!("{}.csv", scenario.name));
    let png_path = out.join(format!("{}.png", scenario.name));
    let mut csv = AtomicFile::create(&csv_path)?;
    crate::output::csv::write_samples(csv.writer(), &run.samples)
        .with_context(|| format!("{}: write failed", csv_path.display()))?;
    csv.commit()?;
    let png = crate::output::plot::experiment_png(&run, 1200, 1000)?;
    write_atomic(&png_path, &png)?;
    let m = run.metrics;
    let axis = scenario.displayed_axis.name();
    println!("scenario            {}", scenario.name);
    println!(
        "simulated           {:.1} s in {:.3} s wall ({:.0}x real time)",
        scenario.duration_s,
        wall.as_secs_f64(),
        scenario.duration_s / wall.as_secs_f64()
    );
    println!(
        "after settle        {:.1} s, {} samples",
        scenario.settle_s, m.samples
    );
    println!(
        "K_{axis} model range    {:.3} .. {:.3} N/mm",
        m.k_model_min, m.k_model_max
    );
    println!(
        "stiffness RMS error {:.2} % (true force), {:.2} % (estimated force)",
        100.0 * m.stiffness_rms_rel_error,
        100.0 * m.stiffness_est_rms_rel_error
    );
    println!(
        "force estimate RMS  {:.4} N (|f_est - f_true|), {:.4} N along {axis}",
        m.force_rms_error_n, m.force_axis_rms_error_n
    );
    let (lo, hi) = scenario.field.axis_range(scenario.displayed_axis);
    let levels = compliance_sim::perception::distinguishable_levels(
        lo,
        hi,
        compliance_sim::perception::STIFFNESS_WEBER_FRACTION,
    );
    println!(
        "perceivable levels  {levels} (field {:.2} .. {:.2} N/mm, JND {:.0} %)",
        lo * 1e-3,
        hi * 1e-3,
        100.0 * compliance_sim::perception::STIFFNESS_WEBER_FRACTION
    );
    println!(
        "wrote               {} and {}",
        csv_path.display(),
        png_path.display()
    );
    Ok(())
}
