//! `compliance-display experiment`: run, write CSV and figure, print a summary.

use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result};
use compliance_sim::Scenario;
use compliance_sim::study::experiment;

use std::io::Write;

use crate::output::csv::CsvSink;
use crate::output::{AtomicFile, ensure_dir};

/// Exit status of an `experiment` whose run was not valid (diverged, stuck
/// at its limits, oscillating, frozen): the CSV and figure are written for
/// inspection, but the numbers do not describe the display.
pub const EXIT_INVALID_RUN: u8 = 3;

/// The error of a run that finished but is not valid; `main` exits with
/// [`EXIT_INVALID_RUN`] on it.
#[derive(Debug)]
pub struct InvalidRun {
    /// The scenario's name.
    pub scenario: String,
    /// What was wrong, each with the time it began.
    pub problems: Vec<String>,
}

impl std::fmt::Display for InvalidRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "the run of {} is not valid: {}",
            self.scenario,
            self.problems.join("; ")
        )
    }
}

impl std::error::Error for InvalidRun {}

/// Exit status of an `experiment` whose run is valid but whose displayed
/// axes miss one JND: the RMS pose error on an axis the run displays is
/// more than 15 % of the model's displacement `K^-1 f` there.
pub const EXIT_AXIS_NOT_RENDERED: u8 = 4;

/// The error of a valid run with an axis not rendered; `main` exits with
/// [`EXIT_AXIS_NOT_RENDERED`] on it.
#[derive(Debug)]
pub struct AxisNotRendered {
    /// The scenario's name.
    pub scenario: String,
    /// Each axis missed, with its relative RMS error.
    pub axes: Vec<String>,
}

impl std::fmt::Display for AxisNotRendered {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} does not render every axis it displays: {}",
            self.scenario,
            self.axes.join("; ")
        )
    }
}

impl std::error::Error for AxisNotRendered {}

/// The axes' names, x .. psi.
const AXIS_NAMES: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];

/// An axis' error as "z 1.8 % (peak 0.080 mm)".
fn axis_text(m: &experiment::Metrics, a: usize, rel: f64) -> String {
    let (scale, unit) = if a < 3 { (1e3, " mm") } else { (1e3, " mrad") };
    format!(
        "{} {} (peak {})",
        AXIS_NAMES[a],
        num(100.0 * rel, 1, " %", "not finite"),
        num(m.axis_error_peak_si[a] * scale, 3, unit, "not finite")
    )
}

/// `value` with `decimals` and `unit`, or why there is none (a summary
/// never prints NaN or inf).
fn num(value: f64, decimals: usize, unit: &str, why_missing: &str) -> String {
    if value.is_finite() {
        format!("{value:.decimals$}{unit}")
    } else {
        format!("- ({why_missing})")
    }
}

/// A progress bar over the simulated seconds, shown on runs longer than
/// ten minutes of simulated time (hidden otherwise and when not a terminal).
fn progress(duration_s: f64) -> indicatif::ProgressBar {
    if duration_s < 600.0 {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(duration_s as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("simulating {bar:30} {pos}/{len} s  eta {eta}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Runs `scenario_arg` and writes `<out>/<name>.csv` and `<out>/<name>.png`.
pub fn run(scenario_arg: &str, out: &Path, identified: bool) -> Result<()> {
    let scenario = load(scenario_arg, identified)?;
    let mut warnings = compliance_sim::scenario::edited::warnings(&scenario);
    warnings.extend(compliance_sim::study::zwidth::range_warnings(
        &scenario,
        compliance_sim::study::stability::FINGER_STIFFNESS_N_PER_M,
    ));
    for w in &warnings {
        crate::output::stdio::warning_line(w);
    }
    ensure_dir(out)?;
    let (run, paths, wall) = simulate_and_write(scenario_arg, &scenario, out)?;
    print_summary(&scenario, &run, &paths, wall);
    verdict(&scenario, &run, &warnings)
}

/// The scenario, with the identified nominal model when asked for (refused
/// when the fit is not physical).
fn load(scenario_arg: &str, identified: bool) -> Result<Scenario> {
    let mut scenario = Scenario::load(scenario_arg)?;
    if identified {
        let mut ident = compliance_sim::study::identify::identify_checked(&scenario);
        let fit = &ident.fit;
        println!(
            "identified nominal model: m {:.3} kg, b {:.2} N s/m, friction {:.3} N (static {:.3} N, v_s {:.2} mm/s), T_p {:.1} ms, k_p {:.1} kPa/V",
            fit.mass_kg,
            fit.viscous_n_s_per_m,
            fit.coulomb_friction_n,
            fit.static_friction_n,
            fit.friction_velocity_scale_m_per_s * 1e3,
            fit.pressure_time_constant_s * 1e3,
            fit.pressure_gain_pa_per_v * 1e-3
        );
        println!("held-out check (one-step residuals; the closed-loop choice follows):");
        for line in ident.verdict() {
            println!("  {line}");
        }
        if let Some(why) = &ident.non_physical {
            anyhow::bail!(
                "--identified: the fit is not a physical model, so the run would mean nothing: {why}"
            );
        }
        // A part the held-out check kept is used only where the display it
        // gives is better on a calibration run (not this run).
        let acceptance =
            compliance_sim::study::identify::accept::accept_closed_loop(&scenario, &mut ident);
        for line in acceptance.lines() {
            println!("{line}");
        }
        scenario.nominal = ident.model(&scenario.nominal);
        scenario.name = format!("{}-identified", scenario.name);
    }
    Ok(scenario)
}

/// Runs `scenario`, streaming its CSV, then writes the figure; both land in
/// `out` only when both succeeded. Returns the figure's run (the whole run's
/// metrics and problems), the two paths and the wall time of the run.
fn simulate_and_write(
    scenario_arg: &str,
    scenario: &Scenario,
    out: &Path,
) -> Result<(
    experiment::Run,
    [std::path::PathBuf; 2],
    std::time::Duration,
)> {
    let csv_path = out.join(format!("{}.csv", scenario.name));
    let png_path = out.join(format!("{}.png", scenario.name));
    let inputs: Vec<_> = crate::output::scenario_input(scenario_arg)
        .map(|p| crate::output::Named::new("scenario", p))
        .into_iter()
        .collect();
    crate::output::check_paths(
        &inputs,
        &[
            crate::output::Named::new("CSV", &csv_path),
            crate::output::Named::new("figure", &png_path),
        ],
        None,
    )?;
    // The output set lands together: both files are written to temporary
    // files first and renamed into place only when both succeeded. Samples
    // stream into the CSV as they are made, so memory stays flat however
    // long the run.
    let started = Instant::now();
    let interrupted = crate::output::interrupt::catch_interrupts();
    let mut csv = AtomicFile::create(&csv_path)?;
    let mut sink = CsvSink::new(std::io::BufWriter::new(csv.writer()))?;
    let bar = progress(scenario.duration_s);
    let period_s = scenario.control.sample_period_s;
    let mut ticks = 0u64;
    let streamed = experiment::run_streaming(scenario, |s| {
        ticks += 1;
        if ticks.is_multiple_of(1000) {
            bar.set_position((ticks as f64 * period_s) as u64);
            if crate::output::interrupt::is_set(&interrupted) {
                anyhow::bail!(
                    "interrupted at t = {:.1} s; nothing written to {}",
                    s.t_s,
                    out.display()
                );
            }
        }
        sink.push(s)
            .with_context(|| format!("{}: write failed", csv_path.display()))
    })?;
    sink.finish()
        .with_context(|| format!("{}: write failed", csv_path.display()))?;
    bar.finish_and_clear();
    let wall = started.elapsed();
    let run = &streamed.plot;
    let png_bytes = crate::output::plot::experiment_png(run, 1200, 1000)?;
    let mut png = AtomicFile::create(&png_path)?;
    png.writer()
        .write_all(&png_bytes)
        .with_context(|| format!("{}: write failed", png_path.display()))?;
    csv.commit()?;
    png.commit()?;
    Ok((streamed.plot, [csv_path, png_path], wall))
}

/// Prints the summary; a figure that cannot be computed says why.
fn print_summary(
    scenario: &Scenario,
    run: &experiment::Run,
    [csv_path, png_path]: &[std::path::PathBuf; 2],
    wall: std::time::Duration,
) {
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
    let no_samples = "no samples after the settling time";
    let undefined = "no sample with a displacement large enough to tell";
    let non_finite = "the run's values are not finite";
    let (k_unit, w_unit) = if scenario.displayed_axis.is_translation() {
        (" N/mm", " N")
    } else {
        (" N m/rad", " N m")
    };
    println!(
        "K_{axis} model range    {} .. {}",
        num(m.k_model_min, 3, "", no_samples),
        num(m.k_model_max, 3, k_unit, no_samples)
    );
    println!(
        "stiffness RMS error {} (true force), {} (estimated force)",
        num(100.0 * m.stiffness_rms_rel_error, 2, " %", undefined),
        num(100.0 * m.stiffness_est_rms_rel_error, 2, " %", undefined)
    );
    println!(
        "force estimate RMS  {} (|f_est - f_true|), {} {} {axis}",
        num(m.force_rms_error_n, 4, " N", non_finite),
        num(m.force_axis_rms_error_n, 4, w_unit, non_finite),
        if scenario.displayed_axis.is_translation() {
            "along"
        } else {
            "about"
        }
    );
    println!(
        "torque estimate RMS {} (|tau_est - tau_true|)",
        num(m.torque_rms_error_n_m, 5, " N m", non_finite)
    );
    let too_small = "no sample with a model displacement large enough to tell";
    println!(
        "compliance          {} magnitude, {} direction (translation vs K^-1 f, {} samples)",
        num(
            100.0 * m.compliance_magnitude_rms_rel_error,
            2,
            " %",
            too_small
        ),
        num(m.compliance_direction_rms_deg, 2, " deg", too_small),
        m.compliance_samples
    );
    if m.rotation_samples == 0 {
        println!("rotation            - (the model never turns the platform by 1 mrad)");
    } else {
        println!(
            "rotation            {} magnitude, {} direction (rotation vs K^-1 f, {} samples)",
            num(
                100.0 * m.rotation_magnitude_rms_rel_error,
                2,
                " %",
                too_small
            ),
            num(m.rotation_direction_rms_deg, 2, " deg", too_small),
            m.rotation_samples
        );
    }
    let shown = m.displayed_axes(scenario.min_displacement_m);
    if shown.is_empty() {
        println!("axes                - (no axis displaced by the model beyond the minimum)");
    } else {
        let parts: Vec<String> = shown.iter().map(|&(a, e)| axis_text(&m, a, e)).collect();
        println!(
            "axes                {} (RMS pose error / RMS K^-1 f per displayed axis)",
            parts.join(", ")
        );
    }
    let (lo, hi) = scenario.field.felt_range(scenario.displayed_axis);
    let levels = compliance_sim::world::perception::distinguishable_levels(
        lo,
        hi,
        compliance_sim::world::perception::STIFFNESS_WEBER_FRACTION,
    );
    let scale = if scenario.displayed_axis.is_translation() {
        1e-3
    } else {
        1.0
    };
    println!(
        "perceivable levels  {levels} (field {:.2} .. {:.2}{k_unit}, JND {:.0} %)",
        lo * scale,
        hi * scale,
        100.0 * compliance_sim::world::perception::STIFFNESS_WEBER_FRACTION
    );
    println!(
        "wrote               {} and {}",
        csv_path.display(),
        png_path.display()
    );
}

/// Ok for a valid run, [`InvalidRun`] otherwise (after saying why).
fn verdict(scenario: &Scenario, run: &experiment::Run, warnings: &[String]) -> Result<()> {
    for w in warnings {
        println!("run WARNING         {w}");
    }
    let missed = run.metrics.axes_not_rendered(scenario.min_displacement_m);
    if run.problems.is_empty() && !missed.is_empty() {
        let axes: Vec<String> = missed
            .iter()
            .map(|&(a, e)| axis_text(&run.metrics, a, e))
            .collect();
        println!(
            "axes NOT RENDERED   {} (more than {} % RMS of K^-1 f: one JND)",
            axes.join(", "),
            100.0 * experiment::AXIS_RENDERED_FRACTION
        );
        return Err(AxisNotRendered {
            scenario: scenario.name.clone(),
            axes,
        }
        .into());
    }
    if run.problems.is_empty() && !warnings.is_empty() {
        println!(
            "run                 no divergence, limits, oscillation or frozen plant, but see the \
             warning above"
        );
        Ok(())
    } else if run.problems.is_empty() {
        println!("run                 valid (no divergence, limits, oscillation or frozen plant)");
        Ok(())
    } else {
        for p in &run.problems {
            println!("run NOT VALID       {p}");
        }
        Err(InvalidRun {
            scenario: scenario.name.clone(),
            problems: run.problems.iter().map(|p| p.to_string()).collect(),
        }
        .into())
    }
}
