//! `compliance-display stability --axes`: the renderable range of every
//! axis (Z-width) from the loop model, confirmed in the nonlinear
//! simulation at a few points per axis; a table, a CSV and a PNG.

use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use compliance_sim::study::zwidth::{
    self, AxisRange, Band, EXPLORE_HZ, JND, TIGHT, check_points_si, display_unit,
};
use compliance_sim::{Axis, Scenario};
use plotters::prelude::*;

use crate::output::write_atomic;

/// One nonlinear check: axis, stiffness (SI), the model's and the
/// simulation's error.
struct Check {
    axis: Axis,
    k_si: f64,
    model: f64,
    simulated: f64,
}

/// Writes `<out>/axes.csv` and `<out>/axes.png` and prints the table.
pub fn run(scenario: &str, out: &Path, coupling_n_per_mm: f64) -> Result<()> {
    super::stability::check_coupling(coupling_n_per_mm)?;
    let (s, csv_path, png_path) = super::stability::prepare(scenario, out, "axes", "axes")?;
    let ranges = zwidth::all_axes(&s, coupling_n_per_mm * 1e3);
    let mut checks = Vec::new();
    for r in &ranges {
        for k_si in check_points_si(r) {
            checks.push(Check {
                axis: r.axis,
                k_si,
                model: zwidth::model_error(&s, r.axis, k_si, EXPLORE_HZ),
                simulated: zwidth::simulate_error(&s, r.axis, k_si, EXPLORE_HZ),
            });
        }
    }
    let diverged: Vec<String> = checks
        .iter()
        .filter(|c| c.model.is_finite() && !c.simulated.is_finite())
        .map(|c| {
            let (u, f) = display_unit(c.axis);
            format!("{} at {} {u}", c.axis.name(), num(c.k_si * f))
        })
        .collect();
    write_csv(&csv_path, &ranges)?;
    let png = plot(&s, &ranges, &checks, coupling_n_per_mm)?;
    write_atomic(&png_path, &png)
        .with_context(|| format!("{}: cannot write", compliance_sim::text::path(&png_path)))?;
    report(&s, &ranges, &checks, coupling_n_per_mm);
    println!("wrote {} and {}", csv_path.display(), png_path.display());
    if !diverged.is_empty() {
        bail!(
            "the nonlinear simulation left the stroke or diverged where the loop model is stable: {}",
            diverged.join(", ")
        );
    }
    Ok(())
}

fn num(x: f64) -> String {
    compliance_sim::text::num(x)
}

/// Three significant digits.
fn sig(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return num(x);
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A band in the axis' display unit, "none" when missing.
fn band_text(b: Option<Band>, axis: Axis) -> String {
    let (_, f) = display_unit(axis);
    match b {
        Some(b) => format!(
            "{}{}-{}{}",
            if b.open_below { "<" } else { "" },
            sig(b.lo_si * f),
            sig(b.hi_si * f),
            if b.open_above { "+" } else { "" }
        ),
        None => "none".to_string(),
    }
}

fn report(s: &Scenario, ranges: &[AxisRange], checks: &[Check], coupling_n_per_mm: f64) {
    println!(
        "renderable range of every axis on {} (loop model; stable with a {} N/mm fingertip; \
         rendered: |K H - 1| at {} Hz within {} % / {} %)",
        s.name,
        num(coupling_n_per_mm),
        num(EXPLORE_HZ),
        num(JND * 100.0),
        num(TIGHT * 100.0)
    );
    println!(
        "{:<6} {:<8} {:>16} {:>18} {:>18}",
        "axis", "unit", "stable", "within 15 %", "within 3 %"
    );
    for r in ranges {
        let (u, _) = display_unit(r.axis);
        println!(
            "{:<6} {:<8} {:>16} {:>18} {:>18}",
            r.axis.name(),
            u,
            band_text(r.stable, r.axis),
            band_text(r.within_jnd, r.axis),
            band_text(r.within_tight, r.axis)
        );
    }
    println!(
        "('<' / '+': still inside at the scan's bottom / top; the linear model has no A/D step)"
    );
    println!(
        "nonlinear simulation, a sinusoidal wrench at {} Hz on a free finger:",
        num(EXPLORE_HZ)
    );
    for c in checks {
        let (u, f) = display_unit(c.axis);
        let pct = |x: f64| {
            if x.is_finite() {
                format!("{:.1} %", x * 100.0)
            } else {
                "diverged".to_string()
            }
        };
        println!(
            "  {:<6} K {:>9} {u:<8} model {:>9}  simulated {:>9}",
            c.axis.name(),
            sig(c.k_si * f),
            pct(c.model),
            pct(c.simulated)
        );
    }
}

fn write_csv(path: &Path, ranges: &[AxisRange]) -> Result<()> {
    let mut text = String::from("axis,k_si,unit,stable_with_fingertip,error_at_explore_hz\n");
    for r in ranges {
        let unit = if r.axis.is_translation() {
            "N/m"
        } else {
            "N m/rad"
        };
        for p in &r.points {
            let e = if p.error.is_finite() {
                format!("{}", p.error)
            } else {
                String::new()
            };
            text.push_str(&format!(
                "{},{},{unit},{},{e}\n",
                r.axis.name(),
                p.k_si,
                p.stable
            ));
        }
    }
    write_atomic(path, text.as_bytes())
        .with_context(|| format!("{}: cannot write", compliance_sim::text::path(path)))
}

fn plot(
    s: &Scenario,
    ranges: &[AxisRange],
    checks: &[Check],
    coupling_n_per_mm: f64,
) -> Result<Vec<u8>> {
    crate::output::plot::register_font();
    let (w, h) = (1200u32, 700u32);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let (body, footer) = root.split_vertically(h - 30);
        let (left, right) = body.split_horizontally(w / 2);
        for (panel, translations) in [(left, true), (right, false)] {
            let (unit, _) = display_unit(if translations { Axis::X } else { Axis::Phi });
            let (x_lo, x_hi) = if translations {
                (0.01, 100.0)
            } else {
                (0.1, 1e4)
            };
            let mut chart = ChartBuilder::on(&panel)
                .caption(
                    format!(
                        "{}: {} (at {} Hz)",
                        s.name,
                        if translations {
                            "translations"
                        } else {
                            "rotations"
                        },
                        num(EXPLORE_HZ)
                    ),
                    ("sans-serif", 18),
                )
                .margin(12)
                .margin_right(30)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d((x_lo..x_hi).log_scale(), (0.003f64..30.0).log_scale())
                .map_err(|e| anyhow!("{e}"))?;
            chart
                .configure_mesh()
                .x_desc(format!("displayed stiffness K [{unit}]"))
                .y_desc("rendering error |K H - 1|")
                .label_style(("sans-serif", 12))
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
            for limit in [JND, TIGHT] {
                chart
                    .draw_series(LineSeries::new(
                        [(x_lo, limit), (x_hi, limit)],
                        BLACK.mix(0.5).stroke_width(1),
                    ))
                    .map_err(|e| anyhow!("{e}"))?;
            }
            for (i, r) in ranges
                .iter()
                .filter(|r| r.axis.is_translation() == translations)
                .enumerate()
            {
                let (_, f) = display_unit(r.axis);
                let colour = Palette99::pick(i).to_rgba();
                let pts: Vec<(f64, f64)> = r
                    .points
                    .iter()
                    .filter(|p| p.stable && p.error.is_finite() && p.error > 0.0)
                    .map(|p| (p.k_si * f, p.error.clamp(0.003, 30.0)))
                    .collect();
                chart
                    .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                    .map_err(|e| anyhow!("{e}"))?
                    .label(format!("{} (loop model)", r.axis.name()))
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                let sim: Vec<(f64, f64)> = checks
                    .iter()
                    .filter(|c| c.axis == r.axis && c.simulated.is_finite())
                    .map(|c| (c.k_si * f, c.simulated.clamp(0.003, 30.0)))
                    .collect();
                chart
                    .draw_series(
                        sim.into_iter()
                            .map(|p| TriangleMarker::new(p, 7, colour.filled())),
                    )
                    .map_err(|e| anyhow!("{e}"))?;
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .border_style(BLACK)
                .background_style(WHITE.mix(0.85))
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
        }
        footer
            .draw(&Text::new(
            format!(
                "Lines: loop model; triangles: nonlinear simulation. Grey lines: 15 % (one JND) and 3 %. Fingertip {} N/mm for the stability.",
                num(coupling_n_per_mm)
            ),
            (20, 8),
            ("sans-serif", 12),
        ))
        .map_err(|e| anyhow!("{e}"))?;
        root.present().map_err(|e| anyhow!("{e}"))?;
    }
    crate::output::plot::rgb_png(w, h, rgb)
}
