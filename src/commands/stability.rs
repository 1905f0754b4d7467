//! `compliance-display stability`: map of the displayable stiffness range over
//! the sampling period and the observer time constant, as CSV and PNG, with
//! points checked in the nonlinear simulation.

use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use compliance_sim::study::stability::{
    EdgeCheck, LoopModel, MAP_OBSERVER_S as OBSERVER_S, MAP_PERIODS_S as PERIODS_S, MapPoint,
    design_point_checks, stability_map,
};
use compliance_sim::{Axis, Scenario};
use plotters::prelude::*;

use crate::output::{AtomicFile, Named, check_paths, ensure_dir, write_atomic};

/// Writes `<out>/stability.csv` and `<out>/stability.png`.
pub fn run(scenario: &str, out: &Path, coupling_n_per_mm: f64) -> Result<()> {
    check_coupling(coupling_n_per_mm)?;
    let (s, csv_path, png_path) = prepare(scenario, out, "stability", "map")?;
    let axis = if s.displayed_axis.is_translation() {
        s.displayed_axis
    } else {
        Axis::Z
    };
    let coupling = coupling_n_per_mm * 1e3;
    let base = LoopModel::from_scenario(&s, axis, coupling);
    let started = std::time::Instant::now();
    let map = stability_map(&base, axis, &PERIODS_S, &OBSERVER_S, 40);
    let map_s = started.elapsed().as_secs_f64();

    let (design, checks) = design_point_checks(&s, &map, &base, axis, coupling);
    let finite = design.k_min_n_per_mm.is_finite()
        && (design.open_above || design.k_max_n_per_mm.is_finite());
    if !finite {
        bail!(
            "{}: the loop model gives no finite stable range at the design point (NaN): \
             nothing written; check the plant's and the coupling's values",
            s.name
        );
    }
    write_csv(&csv_path, &map)?;
    let png = plot(&map, axis, coupling_n_per_mm, &s, &checks)?;
    write_atomic(&png_path, &png)
        .with_context(|| format!("{}: cannot write", compliance_sim::text::path(&png_path)))?;

    report(&s, axis, coupling_n_per_mm, &map, map_s, &design, &checks);
    println!("wrote {} and {}", csv_path.display(), png_path.display());
    agree(&checks)
}

/// The scenario and `<out>/<stem>.csv`, `<out>/<stem>.png`, checked against
/// the inputs and with the folder made (`what` names them in messages).
pub(crate) fn prepare(
    scenario: &str,
    out: &Path,
    stem: &str,
    what: &str,
) -> Result<(Scenario, std::path::PathBuf, std::path::PathBuf)> {
    let s = Scenario::load(scenario)?;
    let csv_path = out.join(format!("{stem}.csv"));
    let png_path = out.join(format!("{stem}.png"));
    let inputs: Vec<_> = crate::output::scenario_input(scenario)
        .map(|p| Named::new("--scenario", p))
        .into_iter()
        .collect();
    check_paths(
        &inputs,
        &[
            Named::new(&format!("{what} CSV"), &csv_path),
            Named::new(&format!("{what} figure"), &png_path),
        ],
        None,
    )?;
    ensure_dir(out)?;
    Ok((s, csv_path, png_path))
}

/// `--coupling-n-per-mm` within the plausible range.
pub(crate) fn check_coupling(coupling_n_per_mm: f64) -> Result<()> {
    let most = compliance_sim::scenario::ranges::MAX_COUPLING_N_PER_MM;
    if !(0.0..=most).contains(&coupling_n_per_mm) {
        bail!(
            "--coupling-n-per-mm must lie in [0, {most}] (a fingertip pad is about 1 N/mm), got {}",
            compliance_sim::text::num(coupling_n_per_mm)
        );
    }
    Ok(())
}

/// An error when a simulated check disagrees with the linear prediction.
fn agree(checks: &[EdgeCheck]) -> Result<()> {
    let disagreements: Vec<String> = checks
        .iter()
        .filter(|c| !c.agrees())
        .map(
            |&EdgeCheck {
                 k_n_per_mm: k,
                 predicted_stable,
                 ..
             }| {
                format!(
                    "K = {k:.4} N/mm predicted {} but simulated {}",
                    if predicted_stable {
                        "stable"
                    } else {
                        "unstable"
                    },
                    if predicted_stable {
                        "oscillating"
                    } else {
                        "at rest"
                    }
                )
            },
        )
        .collect();
    if !disagreements.is_empty() {
        bail!(
            "the nonlinear simulation disagrees with the linear prediction: {}",
            disagreements.join("; ")
        );
    }
    Ok(())
}

/// Writes the map as CSV (through a temporary file).
fn write_csv(csv_path: &Path, map: &[MapPoint]) -> Result<()> {
    write_csv_unnamed(csv_path, map)
        .with_context(|| format!("{}: cannot write", compliance_sim::text::path(csv_path)))
}

/// [`write_csv`] without the file's name on its errors.
fn write_csv_unnamed(csv_path: &Path, map: &[MapPoint]) -> Result<()> {
    let mut f = AtomicFile::create(csv_path)?;
    {
        let mut w = csv::Writer::from_writer(f.writer());
        w.write_record([
            "sample_period_ms",
            "observer_time_constant_ms",
            "k_min_n_per_mm",
            "k_max_n_per_mm",
            "open_above",
            "open_below",
        ])?;
        for p in map {
            w.write_record([
                format!("{}", p.sample_period_s * 1e3),
                format!("{}", p.observer_time_constant_s * 1e3),
                format!("{:.5}", p.range.k_min_n_per_mm),
                format!("{:.5}", p.range.k_max_n_per_mm),
                p.range.open_above.to_string(),
                p.range.open_below.to_string(),
            ])?;
        }
        w.flush()?;
    }
    f.commit()?;

    Ok(())
}

/// Prints the map's summary and each simulated check.
fn report(
    s: &Scenario,
    axis: Axis,
    coupling_n_per_mm: f64,
    map: &[MapPoint],
    map_s: f64,
    design: &compliance_sim::study::stability::StableRange,
    checks: &[EdgeCheck],
) {
    println!(
        "stability of the sampled-data loop along {} with a {coupling_n_per_mm} N/mm fingertip",
        axis.name()
    );
    println!("map: {} points in {:.2} s", map.len(), map_s);
    println!(
        "design point (T_s {} ms, T_q {} ms): stable for K_{} >= {:.3} N/mm{}",
        s.control.sample_period_s * 1e3,
        s.control.observer_time_constant_s * 1e3,
        axis.name(),
        design.k_min_n_per_mm,
        if design.open_above {
            " (no upper limit up to 100 N/mm)".to_string()
        } else {
            format!(" and <= {:.2} N/mm", design.k_max_n_per_mm)
        }
    );
    for c in checks {
        let (k, predicted_stable, peak) = (c.k_n_per_mm, &c.predicted_stable, c.peak_speed_m_per_s);
        let observed_stable = c.at_rest();
        println!(
            "simulation check: K = {k:.4} N/mm, predicted {}, simulated peak speed {:.4} m/s in the last second -> {} ({})",
            if *predicted_stable {
                "stable"
            } else {
                "unstable"
            },
            peak,
            if observed_stable {
                "at rest"
            } else {
                "oscillating"
            },
            if observed_stable == *predicted_stable {
                "agrees"
            } else {
                "DISAGREES"
            }
        );
    }
}

fn plot(
    map: &[MapPoint],
    axis: Axis,
    coupling: f64,
    s: &Scenario,
    checks: &[EdgeCheck],
) -> Result<Vec<u8>> {
    crate::output::plot::register_font();
    let (w, h) = (1100u32, 800u32);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let an = axis.name();
        let title =
            format!("Stable displayed stiffness K_{an} (fingertip coupling {coupling} N/mm)");
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .margin_bottom(35)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..42.0f64, (0.005f64..200.0).log_scale())
            .map_err(|e| anyhow!("{e}"))?;
        chart
            .configure_mesh()
            .x_desc("sampling period T_s [ms]")
            .y_desc(format!("K_{an} [N/mm]"))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        for (i, &tq) in OBSERVER_S.iter().enumerate() {
            let colour = Palette99::pick(i).to_rgba();
            let pts: Vec<(f64, f64)> = map
                .iter()
                .filter(|p| p.observer_time_constant_s == tq && p.range.k_min_n_per_mm.is_finite())
                .map(|p| (p.sample_period_s * 1e3, p.range.k_min_n_per_mm))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(|e| anyhow!("{e}"))?
                .label(format!("lower limit, T_q = {} ms", tq * 1e3))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(|e| anyhow!("{e}"))?;
            let upper: Vec<(f64, f64)> = map
                .iter()
                .filter(|p| {
                    p.observer_time_constant_s == tq
                        && p.range.k_max_n_per_mm.is_finite()
                        && !p.range.open_above
                })
                .map(|p| (p.sample_period_s * 1e3, p.range.k_max_n_per_mm))
                .collect();
            chart
                .draw_series(LineSeries::new(upper, colour.stroke_width(1)))
                .map_err(|e| anyhow!("{e}"))?;
        }
        let ts_ms = s.control.sample_period_s * 1e3;
        for c in checks {
            let (k, stable) = (&c.k_n_per_mm, &c.predicted_stable);
            let at_rest = c.at_rest();
            let c = if at_rest { GREEN } else { RED };
            chart
                .draw_series(std::iter::once(TriangleMarker::new(
                    (ts_ms, *k),
                    8,
                    c.filled(),
                )))
                .map_err(|e| anyhow!("{e}"))?
                .label(format!(
                    "simulated K = {k:.3}: {} (predicted {})",
                    if at_rest { "at rest" } else { "oscillates" },
                    if *stable { "stable" } else { "unstable" }
                ))
                .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.85))
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        root.draw(&Text::new(
            "Stable between a lower line and its thin upper line (none drawn: stable up to 100 N/mm). Below the lower line the fingertip's spring overpowers the displayed stiffness.",
            (20, (h - 22) as i32),
            ("sans-serif", 12),
        ))
        .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    crate::output::plot::rgb_png(w, h, rgb)
}
