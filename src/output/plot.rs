//! The experiment figure (like the paper's Fig. 7(b)-(d)), drawn with plotters.

use anyhow::{Result, anyhow};
use compliance_sim::study::experiment::Run;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// The bundled font, registered once for plotters' text.
static FONT: &[u8] = compliance_render::text::FONT_TTF;

/// Registers the bundled font as plotters' "sans-serif".
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped with the program.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Just-noticeable difference of stiffness (Weber fraction), for the bands.
const STIFFNESS_WEBER_FRACTION: f64 = compliance_sim::world::perception::STIFFNESS_WEBER_FRACTION;

/// Draws the figure and returns it as PNG bytes.
pub fn experiment_png(run: &Run, width: u32, height: u32) -> Result<Vec<u8>> {
    register_font();
    let mut rgb = vec![0u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| anyhow!("plot: {e}"))?;
        draw(&root, run).map_err(|e| anyhow!("plot: {e}"))?;
        root.present().map_err(|e| anyhow!("plot: {e}"))?;
    }
    rgb_png(width, height, rgb)
}

/// An RGB buffer of `width` x `height` as PNG bytes.
pub fn rgb_png(width: u32, height: u32, rgb: Vec<u8>) -> Result<Vec<u8>> {
    let img =
        image::RgbImage::from_raw(width, height, rgb).ok_or_else(|| anyhow!("plot buffer size"))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
    Ok(png)
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-6);
    (lo - pad * span, hi + pad * span)
}

fn draw(root: &Area, run: &Run) -> Result<(), Box<dyn std::error::Error>> {
    let s = &run.scenario;
    let axis = s.displayed_axis;
    let a = axis.index();
    let an = axis.name();
    // A force along x, y, z; a torque about phi, theta, psi.
    let (what, unit) = if axis.is_translation() {
        ("Contact force along", "N")
    } else {
        ("Contact torque about", "N m")
    };
    let t_end = run.samples.last().map(|x| x.t_s).unwrap_or(1.0).max(1e-3);
    let title = format!("{} - {}", s.name, s.description);
    let root = root.titled(&title, ("sans-serif", 20))?;
    let panels = root.split_evenly((3, 1));
    let samples = &run.samples;

    // (b) force along the displayed axis.
    let (f_lo, f_hi) = range(
        samples
            .iter()
            .flat_map(|x| [x.wrench_true()[a], x.wrench_est()[a]]),
        0.1,
    );
    let mut chart = ChartBuilder::on(&panels[0])
        .caption(format!("{what} {an}"), ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, f_lo..f_hi)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(format!(
            "{}_{an} [{unit}]",
            if axis.is_translation() { "f" } else { "t" }
        ))
        .label_style(("sans-serif", 12))
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            samples.iter().map(|x| (x.t_s, x.wrench_true()[a])),
            BLACK.stroke_width(2),
        ))?
        .label("true (force sensor)")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(
            samples.iter().map(|x| (x.t_s, x.wrench_est()[a])),
            RED.stroke_width(1),
        ))?
        .label("estimated (disturbance observer)")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RED));
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .label_font(("sans-serif", 12))
        .draw()?;

    // (c) displacements, and where a rotation is the subject (displayed,
    // or the fingertip twists) the rotations (mrad) that reach 1 mrad.
    let twisted = s.operator.press_torque_n_m.norm() > 0.0;
    let turned: Vec<usize> = (3..6)
        .filter(|k| {
            (twisted || !axis.is_translation()) && samples.iter().any(|x| x.pose[*k].abs() > 1e-3)
        })
        .collect();
    let shown = |x: &compliance_sim::Sample, k: usize| x.pose[k] * 1e3;
    let (d_lo, d_hi) = range(
        samples.iter().flat_map(|x| {
            (0..3)
                .chain(turned.iter().copied())
                .map(move |k| shown(x, k))
        }),
        0.05,
    );
    let mut chart = ChartBuilder::on(&panels[1])
        .caption("Displacement in hand coordinates", ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, d_lo..d_hi)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(if turned.is_empty() {
            "displacement [mm]"
        } else {
            "displacement [mm], rotation [mrad]"
        })
        .label_style(("sans-serif", 12))
        .draw()?;
    let colours = [
        BLUE,
        RGBColor(0, 150, 60),
        MAGENTA,
        RGBColor(230, 120, 0),
        RGBColor(120, 60, 200),
        RGBColor(200, 30, 30),
    ];
    let names = ["x", "y", "z", "phi (mrad)", "theta (mrad)", "psi (mrad)"];
    for k in 0..6 {
        let moved = if k < 3 {
            samples.iter().any(|x| x.pose[k].abs() > 1e-4)
        } else {
            turned.contains(&k)
        };
        if !moved {
            continue;
        }
        let c: RGBAColor = colours[k].to_rgba();
        chart
            .draw_series(LineSeries::new(
                samples.iter().map(|x| (x.t_s, shown(x, k))),
                c.stroke_width(2),
            ))?
            .label(names[k])
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .label_font(("sans-serif", 12))
        .draw()?;

    // (d) realised vs model stiffness, with the just-noticeable-difference band.
    let (k_lo, k_hi) = range(
        samples
            .iter()
            .filter(|x| x.t_s >= s.settle_s)
            .flat_map(|x| {
                [
                    x.k_model_n_per_mm * (1.0 - STIFFNESS_WEBER_FRACTION),
                    x.k_model_n_per_mm * (1.0 + STIFFNESS_WEBER_FRACTION),
                ]
            }),
        0.05,
    );
    let mut chart = ChartBuilder::on(&panels[2])
        .caption(
            format!("Compliance display performance: K_{an}"),
            ("sans-serif", 16),
        )
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..t_end, k_lo.max(0.0)..k_hi)?;
    chart
        .configure_mesh()
        .x_desc("time [s]")
        .y_desc(format!(
            "K_{an} [{}]",
            if axis.is_translation() {
                "N/mm"
            } else {
                "N m/rad"
            }
        ))
        .label_style(("sans-serif", 12))
        .draw()?;
    let band = RGBColor(200, 200, 200).mix(0.5);
    let upper: Vec<(f64, f64)> = samples
        .iter()
        .map(|x| (x.t_s, x.k_model_n_per_mm * (1.0 + STIFFNESS_WEBER_FRACTION)))
        .collect();
    let lower: Vec<(f64, f64)> = samples
        .iter()
        .rev()
        .map(|x| (x.t_s, x.k_model_n_per_mm * (1.0 - STIFFNESS_WEBER_FRACTION)))
        .collect();
    chart
        .draw_series(std::iter::once(Polygon::new(
            upper.into_iter().chain(lower).collect::<Vec<_>>(),
            band.filled(),
        )))?
        .label("model +/- 15 % (just-noticeable difference)")
        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], band.filled()));
    let after = |x: &&compliance_sim::Sample| x.t_s >= 0.5;
    chart
        .draw_series(LineSeries::new(
            samples
                .iter()
                .filter(after)
                .map(|x| (x.t_s, x.k_model_n_per_mm)),
            BLACK.stroke_width(2),
        ))?
        .label("model")
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    for (pick, colour, label) in [
        (0usize, RGBColor(0, 90, 200), "realised, true force"),
        (1usize, RED, "realised, estimated force"),
    ] {
        let pts = samples.iter().filter(after).filter_map(move |x| {
            let k = if pick == 0 {
                x.k_realized_true_n_per_mm
            } else {
                x.k_realized_est_n_per_mm
            };
            k.is_finite()
                .then_some((x.t_s, k.clamp(k_lo.max(0.0), k_hi)))
        });
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(1)))?
            .label(label)
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour));
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .label_font(("sans-serif", 12))
        .draw()?;
    Ok(())
}
