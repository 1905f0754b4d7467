//! Live plots of the recorded history over a scrolling window: force
//! (estimated vs true), displacement and stiffness (realised vs model).

use std::collections::VecDeque;

use compliance_sim::{Axis, Sample};
use egui::{Color32, Ui};
use egui_plot::{Corner, Legend, Line, Plot, PlotPoints};

/// Length of the scrolling window (s of simulated time).
pub const WINDOW_S: f64 = 20.0;
/// Most points drawn per line (denser data is decimated; a plot is ~400 px wide).
const MAX_POINTS: usize = 400;

/// True-force colour (as the render crate draws its arrow).
pub fn true_colour() -> Color32 {
    hex(compliance_render::device_model::FORCE_TRUE_COLOUR)
}

/// Estimated-force colour (as the render crate draws its arrow).
pub fn est_colour() -> Color32 {
    hex(compliance_render::device_model::FORCE_EST_COLOUR)
}

/// An sRGB hex colour.
pub fn hex(c: u32) -> Color32 {
    Color32::from_rgb((c >> 16) as u8, (c >> 8) as u8, c as u8)
}

/// The samples of the last [`WINDOW_S`], thinned to at most [`MAX_POINTS`].
fn window(history: &VecDeque<Sample>) -> Vec<&Sample> {
    let Some(last) = history.back() else {
        return Vec::new();
    };
    let t0 = last.t_s - WINDOW_S;
    let start = history.partition_point(|s| s.t_s < t0);
    let n = history.len() - start;
    let stride = n.div_ceil(MAX_POINTS).max(1);
    let mut out: Vec<&Sample> = history.range(start..).step_by(stride).collect();
    if n > 0 && !(n - 1).is_multiple_of(stride) {
        out.push(last);
    }
    out
}

fn series(samples: &[&Sample], f: impl Fn(&Sample) -> f64) -> PlotPoints<'static> {
    samples
        .iter()
        .map(|s| [s.t_s, f(s)])
        .filter(|p| p[1].is_finite())
        .collect()
}

/// Draws the three plots side by side in `ui`, for `axis` (the displayed one);
/// `k_range` is the range the field's stiffness takes there, which fixes the
/// stiffness plot's scale (realised stiffness is wild at tiny displacements).
pub fn show(ui: &mut Ui, history: &VecDeque<Sample>, axis: Axis, k_range: [f32; 2]) {
    let samples = window(history);
    let t_end = history.back().map_or(0.0, |s| s.t_s);
    let t_start = (t_end - WINDOW_S).max(0.0).min(t_end);
    let fa = if axis.is_translation() {
        axis.index()
    } else {
        2
    };
    let fname = ["x", "y", "z"][fa];
    let kunit = if axis.is_translation() {
        "N/mm"
    } else {
        "N m/rad"
    };
    // Exactly the panel's height: less would shrink the (resizable) panel every frame.
    let height = ui.available_height().max(80.0);
    let plot = |id: &str, y_label: String| {
        Plot::new(id.to_string())
            .height(height)
            .show_background(false)
            .legend(
                Legend::default()
                    .position(Corner::RightTop)
                    .background_alpha(0.75),
            )
            .allow_zoom(false)
            .allow_drag(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .allow_double_click_reset(false)
            .include_x(t_start)
            .include_x(t_start + WINDOW_S)
            .x_axis_label("t (s)")
            .y_axis_label(y_label)
            .y_axis_min_width(28.0)
    };
    ui.columns(3, |cols| {
        plot("plot_force", format!("F_{fname} (N)")).show(&mut cols[0], |p| {
            p.line(
                Line::new("true", series(&samples, |s| s.force_true_n[fa]))
                    .color(true_colour())
                    .width(1.6),
            );
            p.line(
                Line::new("estimated", series(&samples, |s| s.force_est_n[fa]))
                    .color(est_colour())
                    .width(1.6),
            );
        });
        plot("plot_disp", "pose (mm)".into()).show(&mut cols[1], |p| {
            let colours = [
                Color32::from_rgb(240, 100, 90),
                Color32::from_rgb(110, 210, 120),
                Color32::from_rgb(110, 160, 255),
            ];
            for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
                p.line(
                    Line::new(name, series(&samples, |s| s.pose[k] * 1e3))
                        .color(colours[k])
                        .width(1.4),
                );
            }
        });
        let k_hi = f64::from(k_range[1].max(k_range[0])).max(1e-3) * 1.5;
        let k_lo = (f64::from(k_range[0]) * 0.5).min(0.0);
        plot("plot_stiffness", format!("K_{} ({kunit})", axis.name()))
            .auto_bounds([true, false])
            .show(&mut cols[2], |p| {
                p.set_plot_bounds_y(k_lo..=k_hi);
                p.line(
                    Line::new("model", series(&samples, |s| s.k_model_n_per_mm))
                        .color(Color32::from_gray(220))
                        .width(1.6),
                );
                p.line(
                    Line::new(
                        "realised (true F)",
                        series(&samples, |s| s.k_realized_true_n_per_mm),
                    )
                    .color(true_colour())
                    .width(1.2),
                );
                p.line(
                    Line::new(
                        "realised (est. F)",
                        series(&samples, |s| s.k_realized_est_n_per_mm),
                    )
                    .color(est_colour())
                    .width(1.2),
                );
            });
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64) -> Sample {
        Sample {
            t_s: t,
            pose: [0.0; 6],
            force_true_n: [0.0; 3],
            force_est_n: [0.0; 3],
            k_model_n_per_mm: 1.0,
            k_realized_true_n_per_mm: f64::NAN,
            k_realized_est_n_per_mm: 1.0,
        }
    }

    #[test]
    fn window_keeps_the_last_20_s_thinned() {
        let h: VecDeque<Sample> = (0..10_000).map(|i| sample(i as f64 * 0.01)).collect();
        let w = window(&h);
        assert!(w.len() <= MAX_POINTS + 1, "{}", w.len());
        assert!(w[0].t_s >= 99.99 - WINDOW_S - 1e-9);
        assert_eq!(w.last().map(|s| s.t_s), h.back().map(|s| s.t_s));
        assert!(window(&VecDeque::new()).is_empty());
    }

    #[test]
    fn nan_points_are_left_out() {
        let h: VecDeque<Sample> = (0..10).map(|i| sample(i as f64)).collect();
        let w = window(&h);
        assert_eq!(series(&w, |s| s.k_realized_true_n_per_mm).points().len(), 0);
        assert_eq!(series(&w, |s| s.k_model_n_per_mm).points().len(), 10);
    }
}
