//! Live plots of the recorded history over a scrolling window: force
//! (estimated vs true), displacement and stiffness (realised vs model).

use std::collections::VecDeque;

use compliance_sim::{Axis, Sample};
use egui::{Color32, Ui};
use egui_plot::{Corner, ItemId, ItemIdSet, Legend, Plot, PlotMemory, PlotPoints};

use super::plot_line::StripLine;
use super::plot_signals::PlotView;

/// Fraction of a plot's height kept free above and below the data (the
/// legend sits in the top one).
const LEGEND_ROOM: f32 = 0.22;
/// The force plot spans at least this much (N): F at rest is noise of a
/// few hundredths.
const MIN_FORCE_SPAN: f64 = 0.5;
/// The same for a torque (N m): twist's 0.02 N m must still show.
const MIN_TORQUE_SPAN: f64 = 0.01;

#[cfg(test)]
use super::plot_signals::DEFAULT_WINDOW_S as WINDOW_S;
/// Each line keeps its lowest and its highest sample per this many pixels of
/// plot width: the envelope of a noisy signal survives (plain thinning would
/// alias it), and a line has at most half a point per pixel, which
/// keeps its triangles (what a software rasteriser pays for) in check.
const BUCKET_PX: f32 = 4.0;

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

/// Grid lines closer together than the first value (points) are left out,
/// and fade in up to the second. egui_plot's default starts at 8, which also
/// draws the faint 1-s marks of the 20-s time axis (about 19 points apart)
/// and the finest value marks; on a software rasteriser those cost about
/// 1 ms a frame (the whole grid ~1.2 ms), so the plots keep the labelled marks only.
const GRID_SPACING_PX: std::ops::RangeInclusive<f32> = 20.0..=300.0;

/// Lines are simplified (Douglas-Peucker) until a dropped point would lie
/// farther than this from the line drawn instead: a quarter pixel, less than
/// a line's anti-aliased edge shows. Flat and slowly changing lines (the true
/// force, the model stiffness) shrink to a few segments; each segment saved
/// is six triangles egui would tessellate and a software rasteriser draw.
const SIMPLIFY_TOLERANCE_PX: f32 = 0.25;

/// The samples of the `window_s` that end at `t_end` (s).
fn window(history: &VecDeque<Sample>, t_end: f64, window_s: f64) -> Vec<&Sample> {
    let t0 = t_end - window_s;
    let start = history.partition_point(|s| s.t_s < t0);
    let end = history.partition_point(|s| s.t_s <= t_end + 1e-9);
    history.range(start..end.max(start)).collect()
}

/// `f` of `samples` (in time order) as plot points, reduced to the lowest and
/// highest finite value per time bucket of `bucket_s`, in the order they
/// occurred, plus the last sample; non-finite values are left out.
///
/// A completed bucket's two points are drawn a quarter and three quarters
/// into it (at most half a bucket, 2 px, from where they happened): at their
/// own times a smooth signal's extremes sit at the bucket edges, so every
/// other segment would be a fraction of a pixel long, and egui's line joins
/// break up on such segments (the pose lines showed as dashes). The newest,
/// still filling bucket keeps its real times, so the line ends at the latest sample.
fn series(samples: &[&Sample], bucket_s: f64, f: impl Fn(&Sample) -> f64) -> Vec<[f64; 2]> {
    let bucket_s = bucket_s.max(1e-9);
    let mut out: Vec<[f64; 2]> = Vec::new();
    let mut bucket: Option<(i64, [f64; 2], [f64; 2])> = None;
    let flush =
        |out: &mut Vec<[f64; 2]>, (k, lo, hi): (i64, [f64; 2], [f64; 2]), complete: bool| {
            let (a, b) = if lo[0] <= hi[0] { (lo, hi) } else { (hi, lo) };
            let (a, b) = if complete {
                let t0 = k as f64 * bucket_s;
                ([t0 + 0.25 * bucket_s, a[1]], [t0 + 0.75 * bucket_s, b[1]])
            } else {
                (a, b)
            };
            out.push(a);
            if lo != hi {
                out.push(b);
            }
        };
    for s in samples {
        let p = [s.t_s, f(s)];
        if !p[1].is_finite() {
            continue;
        }
        let k = (s.t_s / bucket_s).floor() as i64;
        bucket = match bucket {
            Some((kb, lo, hi)) if kb == k => Some((
                k,
                if p[1] < lo[1] { p } else { lo },
                if p[1] > hi[1] { p } else { hi },
            )),
            Some(done) => {
                flush(&mut out, done, true);
                Some((k, p, p))
            }
            None => Some((k, p, p)),
        };
    }
    if let Some(done) = bucket {
        flush(&mut out, done, false);
    }
    if let Some(last) = samples
        .iter()
        .rev()
        .map(|s| [s.t_s, f(s)])
        .find(|p| p[1].is_finite())
        && out.last() != Some(&last)
    {
        out.push(last);
    }
    out
}

/// The lines of one plot, each simplified for a plot at most `plot_px`
/// (width, height) pixels large showing `window_s` and at least the value
/// range of the lines shown (those not in `hidden`, as egui_plot's legend
/// left them last frame), or `y_range` when the plot's bounds are fixed: the
/// tolerance in pixels then holds wherever egui_plot puts its margins. (The
/// frame on which a legend click hides a line still uses the old range.)
fn simplified(
    lines: Vec<(&str, Vec<[f64; 2]>)>,
    window_s: f64,
    plot_px: [f32; 2],
    y_range: Option<[f64; 2]>,
    hidden: &ItemIdSet,
) -> Vec<PlotPoints<'static>> {
    let [lo, hi] = y_range.unwrap_or_else(|| {
        let shown = lines
            .iter()
            .filter(|(name, _)| !hidden.contains(&ItemId::new(name)));
        shown
            .flat_map(|(_, points)| points)
            .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], p| {
                [lo.min(p[1]), hi.max(p[1])]
            })
    });
    let y_px_per_unit = f64::from(plot_px[1]) / (hi - lo).max(1e-12);
    let x_px_per_s = f64::from(plot_px[0]) / window_s.max(1e-6);
    lines
        .into_iter()
        .map(|(_, points)| {
            let Some(t0) = points.first().map(|p| p[0]) else {
                return PlotPoints::from(points);
            };
            let px: Vec<glam::Vec3> = points
                .iter()
                .map(|p| {
                    glam::Vec3::new(
                        ((p[0] - t0) * x_px_per_s) as f32,
                        (((p[1] - lo) * y_px_per_unit) as f32).clamp(-1e6, 1e6),
                        0.0,
                    )
                })
                .collect();
            let kept = compliance_render::trail::simplify(&px, SIMPLIFY_TOLERANCE_PX, usize::MAX);
            kept.into_iter()
                .map(|i| points[i])
                .collect::<Vec<_>>()
                .into()
        })
        .collect()
}

/// The lines egui_plot's legend hides in the plot `id` (as of last frame).
fn hidden_lines(ctx: &egui::Context, id: egui::Id) -> ItemIdSet {
    PlotMemory::load(ctx, id).map_or_else(ItemIdSet::default, |m| m.hidden_items)
}

/// Draws the three plots side by side in `ui`, for `axis` (the displayed one);
/// `k_range` is the range the field's stiffness takes there, which fixes the
/// stiffness plot's scale (realised stiffness is wild at tiny displacements).
///
/// The window ends at the `shown`-th sample of `history` (all of it while
/// live, the cursor's tick while scrubbed back); `compare`, a second run
/// whose time axis is aligned with this one's at t = 0, is drawn over it in
/// the same colours, dashed. `view` picks the middle plot's signals and may
/// freeze the window (which then zooms and pans); `cursor_s` marks the
/// scrubbed instant.
#[allow(clippy::too_many_arguments)]
pub fn show(
    ui: &mut Ui,
    history: &VecDeque<Sample>,
    shown: usize,
    compare: Option<&VecDeque<Sample>>,
    axis: Axis,
    k_range: [f32; 2],
    view: &PlotView,
    cursor_s: Option<f64>,
) {
    let t_end = view.frozen_at_s.unwrap_or_else(|| {
        history
            .get(shown.saturating_sub(1))
            .or(history.back())
            .map_or(0.0, |s| s.t_s)
    });
    let frozen = view.frozen_at_s.is_some();
    let window_s = view.window_s.clamp(1.0, 600.0);
    let samples = window(history, t_end, window_s);
    let ghost = compare
        .map(|c| window(c, t_end, window_s))
        .unwrap_or_default();
    // Each plot is a third of the width; its time axis spans the window.
    let plot_px = (ui.available_width() / 3.0 * ui.pixels_per_point()).max(30.0);
    let bucket_s = window_s * f64::from(BUCKET_PX / plot_px);
    let t_start = (t_end - window_s).max(0.0).min(t_end);
    // The wrench component of the displayed axis: a force or a torque.
    let fa = axis.index();
    let force_label = if axis.is_translation() {
        format!("F_{} (N)", axis.name())
    } else {
        format!("T_{} (N m)", axis.name())
    };
    let kunit = if axis.is_translation() {
        "N/mm"
    } else {
        "N m/rad"
    };
    // Exactly the panel's height: less would shrink the (resizable) panel every frame.
    let height = ui.available_height().max(80.0);
    let plot_size_px = [plot_px, height * ui.pixels_per_point()];
    let ids = ["plot_force", "plot_disp", "plot_stiffness"].map(|name| ui.make_persistent_id(name));
    let hidden = ids.map(|id| hidden_lines(ui.ctx(), id));
    let plot = |id: egui::Id, y_label: String| {
        Plot::new(id)
            .id(id)
            .height(height)
            .show_background(false)
            // Headroom above the data for the legend, which is see-through.
            .set_margin_fraction(egui::vec2(0.0, LEGEND_ROOM))
            .legend(
                Legend::default()
                    .position(Corner::RightTop)
                    .background_alpha(0.3),
            )
            .allow_zoom(frozen)
            .allow_drag(frozen)
            .allow_scroll(frozen)
            .allow_boxed_zoom(frozen)
            .allow_double_click_reset(frozen)
            .include_x(t_start)
            .include_x(t_start + window_s)
            .x_axis_label("t (s)")
            .y_axis_label(y_label)
            .y_axis_min_width(28.0)
            .grid_spacing(GRID_SPACING_PX)
    };
    let line = |name, colour, width_pt, f: &dyn Fn(&Sample) -> f64| LineSpec {
        name,
        colour,
        width_pt,
        points: series(&samples, bucket_s, f),
    };
    // The compared run: the same lines, dashed, named "... (B)".
    let ghost_lines = |specs: &[GhostSpec<'_>]| {
        specs
            .iter()
            .map(|(name, colour, f)| (*name, *colour, series(&ghost, bucket_s, f)))
            .collect::<Vec<_>>()
    };
    let k_hi = f64::from(k_range[1].max(k_range[0])).max(1e-3) * 1.5;
    let k_lo = (f64::from(k_range[0]) * 0.5).min(0.0);
    ui.columns(3, |cols| {
        // The estimate's noise band first, the true force on top of it.
        let force = vec![
            line("estimated", est_colour(), 1.6, &|s| s.wrench_est()[fa]),
            line("true", true_colour(), 1.6, &|s| s.wrench_true()[fa]),
        ];
        let force_b = ghost_lines(&[
            ("estimated", est_colour(), &|s| s.wrench_est()[fa]),
            ("true", true_colour(), &|s| s.wrench_true()[fa]),
        ]);
        let span = if axis.is_translation() {
            MIN_FORCE_SPAN
        } else {
            MIN_TORQUE_SPAN
        };
        let (lo, hi) = least_span(&force, span);
        plot(ids[0], force_label)
            .include_y(lo)
            .include_y(hi)
            .show(&mut cols[0], |p| {
                add_lines(p, force, window_s, plot_size_px, None, &hidden[0]);
                add_dashed(p, force_b);
                add_cursor(p, cursor_s);
            });
        let specs = view.signal.lines();
        let middle: Vec<LineSpec> = specs
            .iter()
            .map(|(name, colour, f)| line(name, *colour, 1.4, f.as_ref()))
            .collect();
        let middle_b: Vec<_> = specs
            .iter()
            .map(|(name, colour, f)| (*name, *colour, series(&ghost, bucket_s, f.as_ref())))
            .collect();
        let (lo, hi) = least_span(&middle, view.signal.least_span());
        plot(ids[1], view.signal.label().into())
            .include_y(lo)
            .include_y(hi)
            .show(&mut cols[1], |p| {
                add_lines(p, middle, window_s, plot_size_px, None, &hidden[1]);
                add_dashed(p, middle_b);
                add_cursor(p, cursor_s);
            });
        let stiffness = vec![
            line("model", Color32::from_gray(220), 1.6, &|s| {
                s.k_model_n_per_mm
            }),
            line("realised (true F)", true_colour(), 1.2, &|s| {
                s.k_realized_true_n_per_mm
            }),
            line("realised (est. F)", est_colour(), 1.2, &|s| {
                s.k_realized_est_n_per_mm
            }),
        ];
        let stiffness_b = ghost_lines(&[
            ("model", Color32::from_gray(220), &|s| s.k_model_n_per_mm),
            ("realised (true F)", true_colour(), &|s| {
                s.k_realized_true_n_per_mm.clamp(k_lo, k_hi)
            }),
        ]);
        plot(ids[2], format!("K_{} ({kunit})", axis.name()))
            .auto_bounds([true, false])
            .show(&mut cols[2], |p| {
                p.set_plot_bounds_y(k_lo..=k_hi);
                add_lines(
                    p,
                    stiffness,
                    window_s,
                    plot_size_px,
                    Some([k_lo, k_hi]),
                    &hidden[2],
                );
                add_dashed(p, stiffness_b);
                add_cursor(p, cursor_s);
            });
    });
}

/// One line of a plot: its legend name, colour, width (points) and points.
struct LineSpec {
    name: &'static str,
    colour: Color32,
    width_pt: f32,
    points: Vec<[f64; 2]>,
}

/// Adds `lines` to the plot `p`, in order, each simplified (see
/// [`simplified`]) and drawn as a [`StripLine`].
fn add_lines(
    p: &mut egui_plot::PlotUi<'_>,
    lines: Vec<LineSpec>,
    window_s: f64,
    plot_px: [f32; 2],
    y_range: Option<[f64; 2]>,
    hidden: &ItemIdSet,
) {
    let styles: Vec<(&'static str, Color32, f32)> = lines
        .iter()
        .map(|l| (l.name, l.colour, l.width_pt))
        .collect();
    let points = simplified(
        lines.into_iter().map(|l| (l.name, l.points)).collect(),
        window_s,
        plot_px,
        y_range,
        hidden,
    );
    for ((name, colour, width_pt), points) in styles.into_iter().zip(points) {
        p.add(StripLine::new(name, points).color(colour).width(width_pt));
    }
}

/// Marks the scrubbed instant with a vertical line.
fn add_cursor(p: &mut egui_plot::PlotUi<'_>, cursor_s: Option<f64>) {
    if let Some(t) = cursor_s {
        p.vline(
            egui_plot::VLine::new("", t)
                .color(Color32::from_rgb(240, 190, 80))
                .width(1.0),
        );
    }
}

/// The y range the plot includes besides its data: at least `span` around
/// the lines' middle, so that noise at rest is not blown up to fill the plot.
fn least_span(lines: &[LineSpec], span: f64) -> (f64, f64) {
    let (lo, hi) = lines
        .iter()
        .flat_map(|l| &l.points)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
    let mid = if lo.is_finite() && hi.is_finite() {
        0.5 * (lo + hi)
    } else {
        0.0
    };
    (mid - 0.5 * span, mid + 0.5 * span)
}

/// One line of the compared run: name, colour and the value plotted.
type GhostSpec<'a> = (&'static str, Color32, &'a dyn Fn(&Sample) -> f64);

/// Adds the compared run's lines, dashed, named "NAME (B)".
fn add_dashed(p: &mut egui_plot::PlotUi<'_>, lines: Vec<(&'static str, Color32, Vec<[f64; 2]>)>) {
    for (name, colour, points) in lines {
        if points.is_empty() {
            continue;
        }
        p.add(
            egui_plot::Line::new(format!("{name} (B)"), PlotPoints::from(points))
                .color(colour)
                .width(1.2)
                .style(egui_plot::LineStyle::dashed_loose()),
        );
    }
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
            torque_true_n_m: [0.0; 3],
            torque_est_n_m: [0.0; 3],
            k_model_n_per_mm: 1.0,
            k_realized_true_n_per_mm: f64::NAN,
            k_realized_est_n_per_mm: 1.0,
            fault_detected: None,
            channels: Default::default(),
        }
    }

    #[test]
    fn window_keeps_the_last_20_s() {
        let h: VecDeque<Sample> = (0..10_000).map(|i| sample(i as f64 * 0.01)).collect();
        let w = window(&h, 99.99, WINDOW_S);
        assert!((2000..=2001).contains(&w.len()), "{}", w.len()); // the edge sample is a float comparison
        assert!(w[0].t_s >= 99.99 - WINDOW_S - 1e-9);
        assert_eq!(w.last().map(|s| s.t_s), h.back().map(|s| s.t_s));
        assert!(window(&VecDeque::new(), 1.0, WINDOW_S).is_empty());
        // Scrubbed back to t = 30 s: the window ends there.
        // A 5-s window picked in the header.
        let w5 = window(&h, 30.0, 5.0);
        assert!(w5[0].t_s >= 25.0 - 1e-9 && (500..=501).contains(&w5.len()));
        let w = window(&h, 30.0, WINDOW_S);
        assert!((w.last().unwrap().t_s - 30.0).abs() < 1e-9 && w[0].t_s >= 10.0 - 1e-9);
    }

    #[test]
    fn series_keeps_each_buckets_extremes_in_time_order() {
        // A noisy signal: a slow sine plus a fast alternation of +-0.3.
        let h: VecDeque<Sample> = (0..2000)
            .map(|i| {
                let t = i as f64 * 0.01;
                let mut s = sample(t);
                s.force_est_n[2] = (0.5 * t).sin() + if i % 2 == 0 { 0.3 } else { -0.3 };
                s
            })
            .collect();
        let w = window(&h, 19.99, WINDOW_S);
        let bucket_s = 0.15;
        let pts: Vec<egui_plot::PlotPoint> = series(&w, bucket_s, |s| s.force_est_n[2])
            .into_iter()
            .map(egui_plot::PlotPoint::from)
            .collect();
        let buckets = (20.0 / bucket_s).ceil() as usize + 1;
        assert!(pts.len() <= 2 * buckets + 1, "{} points", pts.len());
        assert!(pts.len() >= buckets, "{} points", pts.len());
        assert!(
            pts.windows(2).all(|p| p[0].x <= p[1].x),
            "not in time order"
        );
        // The envelope survives: every bucket's extremes are kept exactly.
        for k in 0..buckets {
            let in_bucket: Vec<f64> = w
                .iter()
                .filter(|s| (s.t_s / bucket_s).floor() as usize == k)
                .map(|s| s.force_est_n[2])
                .collect();
            if in_bucket.is_empty() {
                continue;
            }
            let lo = in_bucket.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = in_bucket.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let kept: Vec<f64> = pts
                .iter()
                .filter(|p| (p.x / bucket_s).floor() as usize == k)
                .map(|p| p.y)
                .collect();
            assert!(
                kept.contains(&lo) && kept.contains(&hi),
                "bucket {k}: {kept:?} lacks {lo} or {hi}"
            );
        }
        // No segment shorter than a quarter bucket (but the newest bucket's).
        let n = pts.len();
        assert!(
            pts[..n.saturating_sub(3)]
                .windows(2)
                .all(|p| p[1].x - p[0].x >= 0.25 * bucket_s - 1e-12),
            "near-duplicate points"
        );
        // The newest sample is always drawn.
        assert_eq!(pts.last().map(|p| p.x), h.back().map(|s| s.t_s));
    }

    #[test]
    fn simplified_lines_stay_within_a_quarter_pixel() {
        // 20 s at 100 Hz: a flat line, a slow ramp with a step, a noisy sine and a
        // gentle sine a thousand times smaller than the others (flat at the
        // plot's scale, not when the legend hides the rest), bucketed for a
        // 400 x 150 px plot.
        let h: VecDeque<Sample> = (0..2000)
            .map(|i| {
                let t = i as f64 * 0.01;
                let mut s = sample(t);
                s.force_true_n[2] = -2.0;
                s.force_est_n[0] = 0.01 * t + if i >= 1000 { 0.5 } else { 0.0 };
                s.force_est_n[2] =
                    -2.0 + 0.05 * (3.0 * t).sin() + if i % 3 == 0 { 0.01 } else { -0.01 };
                s.pose[0] = 1e-4 * (0.7 * t).sin();
                s
            })
            .collect();
        let w = window(&h, h.back().unwrap().t_s, WINDOW_S);
        let plot_px = [400.0_f32, 150.0];
        let bucket_s = WINDOW_S * f64::from(BUCKET_PX / plot_px[0]);
        let lines = vec![
            series(&w, bucket_s, |s| s.force_true_n[2]),
            series(&w, bucket_s, |s| s.force_est_n[0]),
            series(&w, bucket_s, |s| s.force_est_n[2]),
            series(&w, bucket_s, |s| s.pose[0]),
        ];
        let names = ["flat", "ramp", "noise", "gentle"];
        let named =
            |lines: &[Vec<[f64; 2]>]| names.into_iter().zip(lines.iter().cloned()).collect();
        let all_shown = simplified(
            named(&lines),
            WINDOW_S,
            plot_px,
            None,
            &ItemIdSet::default(),
        );
        // The legend hides all but the gentle sine: it alone sets the range.
        let mut hidden = ItemIdSet::default();
        for name in &names[..3] {
            hidden.insert(ItemId::new(name));
        }
        let gentle_alone = simplified(named(&lines), WINDOW_S, plot_px, None, &hidden);
        let out: Vec<PlotPoints<'static>> = all_shown;
        let counts: Vec<usize> = out.iter().map(|p| p.points().len()).collect();
        assert_eq!(counts[0], 2, "a flat line is one segment: {counts:?}");
        assert!(
            counts[1] < lines[1].len() / 4,
            "a ramp drops most points: {counts:?}"
        );
        assert!(
            counts[2] > lines[2].len() / 2,
            "noise keeps its points: {counts:?}"
        );
        // Every dropped point lies within the tolerance (in plot pixels, for
        // the value range `lo..hi` filling the plot's height) of the kept
        // segment spanning it; the end points are kept.
        let within = |line: &[[f64; 2]], kept: &PlotPoints<'static>, lo: f64, hi: f64| {
            let to_px = |p: [f64; 2]| {
                glam::Vec3::new(
                    (p[0] * f64::from(plot_px[0]) / WINDOW_S) as f32,
                    ((p[1] - lo) * f64::from(plot_px[1]) / (hi - lo).max(1e-12)) as f32,
                    0.0,
                )
            };
            let kept: Vec<[f64; 2]> = kept.points().iter().map(|p| [p.x, p.y]).collect();
            assert_eq!(kept.first(), line.first());
            assert_eq!(kept.last(), line.last());
            for p in line {
                let seg = kept
                    .windows(2)
                    .find(|k| k[0][0] <= p[0] && p[0] <= k[1][0])
                    .expect("spanned");
                let d = compliance_render::trail::distance_to_segment(
                    to_px(*p),
                    to_px(seg[0]),
                    to_px(seg[1]),
                );
                assert!(d <= SIMPLIFY_TOLERANCE_PX + 1e-3, "{p:?} is {d} px off");
            }
        };
        let range = |lines: &[Vec<[f64; 2]>]| {
            let values = lines.iter().flatten().map(|p| p[1]);
            let lo = values.clone().fold(f64::INFINITY, f64::min);
            (lo, values.fold(f64::NEG_INFINITY, f64::max))
        };
        let (lo, hi) = range(&lines);
        for (line, kept) in lines.iter().zip(&out) {
            within(line, kept, lo, hi);
        }
        // Alone, the gentle sine fills the plot: it keeps its shape.
        let (lo, hi) = range(&lines[3..]);
        within(&lines[3], &gentle_alone[3], lo, hi);
        assert!(
            gentle_alone[3].points().len() > 4 * out[3].points().len(),
            "{} vs {} points",
            gentle_alone[3].points().len(),
            out[3].points().len()
        );
    }

    #[test]
    fn nan_points_are_left_out() {
        let h: VecDeque<Sample> = (0..10).map(|i| sample(i as f64)).collect();
        let w = window(&h, 9.0, WINDOW_S);
        assert_eq!(series(&w, 0.1, |s| s.k_realized_true_n_per_mm).len(), 0);
        assert_eq!(series(&w, 0.1, |s| s.k_model_n_per_mm).len(), 10);
    }
}
