//! What the plots' middle panel shows, chosen from every logged signal
//! group: the fingertip's position or its rotation (with psi, the yaw a
//! twist turns), the six legs' measured head and rod chamber pressures
//! (`p1_abs_kpa_*`, `p2_abs_kpa_*`) or valve commands (`u_v_*`); and the
//! plots' view state (the signal, and a frozen window to zoom and pan in).

use compliance_sim::Sample;
use egui::Color32;

/// One plotted line: legend name, colour, the value of a sample.
pub type SignalLine = (&'static str, Color32, Box<dyn Fn(&Sample) -> f64>);

/// A group of logged signals plotted together.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Signal {
    /// x, y, z (mm).
    #[default]
    Position,
    /// phi, theta, psi (mrad).
    Rotation,
    /// Head chamber pressures, legs 1-6 (kPa absolute).
    HeadPressure,
    /// Rod chamber pressures, legs 1-6 (kPa absolute).
    RodPressure,
    /// Valve commands, legs 1-6 (V).
    Valves,
}

impl Signal {
    /// Every group, in the selector's order.
    pub const ALL: [Signal; 5] = [
        Signal::Position,
        Signal::Rotation,
        Signal::HeadPressure,
        Signal::RodPressure,
        Signal::Valves,
    ];

    /// The y axis label.
    pub fn label(self) -> &'static str {
        match self {
            Signal::Position => "pose x y z (mm)",
            Signal::Rotation => "rotation φ θ ψ (mrad)",
            Signal::HeadPressure => "p1 head, abs (kPa)",
            Signal::RodPressure => "p2 rod, abs (kPa)",
            Signal::Valves => "valves u_v (V)",
        }
    }

    /// The least y span the plot shows, so that noise at rest is not blown up.
    pub fn least_span(self) -> f64 {
        match self {
            Signal::Position | Signal::Rotation => 1.0,
            Signal::HeadPressure | Signal::RodPressure => 10.0,
            Signal::Valves => 0.5,
        }
    }

    /// The lines: legend name, colour, value of a sample.
    pub fn lines(self) -> Vec<SignalLine> {
        const XYZ: [Color32; 3] = [
            Color32::from_rgb(240, 100, 90),
            Color32::from_rgb(110, 210, 120),
            Color32::from_rgb(110, 160, 255),
        ];
        const LEGS: [Color32; 6] = [
            Color32::from_rgb(240, 100, 90),
            Color32::from_rgb(240, 180, 70),
            Color32::from_rgb(200, 220, 90),
            Color32::from_rgb(110, 210, 120),
            Color32::from_rgb(110, 160, 255),
            Color32::from_rgb(200, 130, 240),
        ];
        const LEG_NAMES: [&str; 6] = ["1", "2", "3", "4", "5", "6"];
        let pose = |names: [&'static str; 3], first: usize, scale: f64| {
            (0..3)
                .map(|k| {
                    let f: Box<dyn Fn(&Sample) -> f64> =
                        Box::new(move |s| s.pose[first + k] * scale);
                    (names[k], XYZ[k], f)
                })
                .collect()
        };
        let legs = |pick: fn(&Sample, usize) -> f32| {
            (0..6)
                .map(|k| {
                    let f: Box<dyn Fn(&Sample) -> f64> = Box::new(move |s| f64::from(pick(s, k)));
                    (LEG_NAMES[k], LEGS[k], f)
                })
                .collect()
        };
        match self {
            Signal::Position => pose(["x", "y", "z"], 0, 1e3),
            Signal::Rotation => pose(["φ", "θ", "ψ"], 3, 1e3),
            Signal::HeadPressure => legs(|s, k| s.channels.p1_abs_kpa[k]),
            Signal::RodPressure => legs(|s, k| s.channels.p2_abs_kpa[k]),
            Signal::Valves => legs(|s, k| s.channels.u_v[k]),
        }
    }
}

/// Length of the plots' scrolling window (s of simulated time) unless the
/// user picks another.
pub const DEFAULT_WINDOW_S: f64 = 20.0;

/// Time windows offered (s).
const WINDOWS_S: [f64; 4] = [5.0, 10.0, 20.0, 60.0];

/// The plots' state the user sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotView {
    /// The middle plot's signals.
    pub signal: Signal,
    /// Frozen: the window ends here (s) and the plots zoom and pan.
    pub frozen_at_s: Option<f64>,
    /// How much time the plots show (s).
    pub window_s: f64,
}

impl Default for PlotView {
    fn default() -> Self {
        Self {
            signal: Signal::default(),
            frozen_at_s: None,
            window_s: DEFAULT_WINDOW_S,
        }
    }
}

/// The plots' header row: the signal selector and the freeze toggle.
pub fn header(ui: &mut egui::Ui, view: &mut PlotView, t_now_s: f64) {
    ui.horizontal(|ui| {
        ui.label("middle plot");
        egui::ComboBox::from_id_salt("plot_signal")
            .selected_text(view.signal.label())
            .width(170.0)
            .show_ui(ui, |ui| {
                for s in Signal::ALL {
                    ui.selectable_value(&mut view.signal, s, s.label());
                }
            });
        egui::ComboBox::from_id_salt("plot_window")
            .selected_text(format!("last {:.0} s", view.window_s))
            .width(70.0)
            .show_ui(ui, |ui| {
                for w in WINDOWS_S {
                    ui.selectable_value(&mut view.window_s, w, format!("last {w:.0} s"));
                }
            });
        let mut frozen = view.frozen_at_s.is_some();
        if ui
            .toggle_value(&mut frozen, "❄ Freeze")
            .on_hover_text(
                "hold the plots' window: then wheel zooms, drag pans, double-click resets",
            )
            .changed()
        {
            view.frozen_at_s = frozen.then_some(t_now_s);
        }
        if let Some(t) = view.frozen_at_s {
            ui.weak(format!(
                "frozen at t = {t:.2} s · wheel: zoom · drag: pan · double-click: reset"
            ));
        } else {
            ui.weak("hover a line for its values");
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_group_reads_its_columns() {
        let mut sim = compliance_sim::Simulation::new(
            compliance_sim::Scenario::load("twist").expect("built-in"),
        );
        sim.run_until(1.0);
        let s = sim.sample();
        let psi = Signal::Rotation.lines();
        assert_eq!(psi[2].0, "ψ");
        assert!((psi[2].2(&s) - s.pose[5] * 1e3).abs() < 1e-12);
        let p1 = Signal::HeadPressure.lines();
        assert_eq!(p1.len(), 6);
        assert_eq!(p1[3].2(&s), f64::from(s.channels.p1_abs_kpa[3]));
        assert!(p1[0].2(&s) > 50.0, "absolute pressure {}", p1[0].2(&s));
        assert_eq!(
            Signal::Valves.lines()[5].2(&s),
            f64::from(s.channels.u_v[5])
        );
        assert_eq!(
            Signal::RodPressure.lines()[1].2(&s),
            f64::from(s.channels.p2_abs_kpa[1])
        );
    }
}
