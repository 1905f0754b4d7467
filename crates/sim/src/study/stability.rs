//! Stability of the linearised sampled-data closed loop (the model itself:
//! [`crate::scenario::loop_model`]): the stable range of displayed
//! stiffness per axis, the map over the sampling period and the observer
//! time constant, and its points checked in the nonlinear simulation.

use crate::device::kinematics::Hand;
use crate::device::plant::PlatformInertia;
pub use crate::scenario::loop_model::LoopModel;
use crate::world::field::Axis;

impl LoopModel {
    /// The model of a scenario's device and controller (a physical plant
    /// linearised at mid-stroke, with the scenario's computation delay), with a fingertip
    /// coupled to the platform on `axis` by `coupling_n_per_m` and 5 N s/m.
    pub fn from_scenario(s: &crate::scenario::Scenario, axis: Axis, coupling_n_per_m: f64) -> Self {
        let mut k = [0.0; 6];
        let mut c = [0.0; 6];
        k[axis.index().min(2)] = coupling_n_per_m;
        c[axis.index().min(2)] = 5.0;
        // A physical plant enters the loop model as its own linearisation at
        // mid-stroke (docs/PLANT.md), not as the linear keys of [plant].
        let mut plant = s.plant;
        if let Some(ph) = &s.plant_physics {
            let (t_p, k_p, k_v) = ph.linearised_mid(&plant);
            plant.pressure_time_constant_s = t_p;
            plant.pressure_gain_pa_per_v = k_p / plant.valve_limit_v;
            plant.velocity_coefficient_pa_s_per_m = k_v;
        }
        LoopModel {
            geometry: s.geometry,
            plant,
            nominal: s.nominal,
            control: s.control,
            platform: PlatformInertia::default(),
            stiffness_si: s.field.matrix_at(&Hand::zeros()),
            coupling_stiffness_si: k,
            coupling_damping_si: c,
            computation_delay_samples: s.computation_delay_samples,
        }
    }
}

/// The rotations' loop the controller designs for `s`'s device, delay and
/// field ([`crate::scenario::loop_model::design_rotation_loop`]): for a
/// scenario changed after loading (its delay, say).
pub fn redesign_rotation_loop(
    s: &crate::scenario::Scenario,
) -> crate::control::controller::ControlParams {
    crate::scenario::loop_model::design_rotation_loop(
        &s.geometry,
        &s.nominal,
        &s.control,
        s.field.matrix_at(&Hand::zeros()),
        s.computation_delay_samples,
    )
}

/// The stable range of displayed stiffness on one axis (N/mm), from a log scan.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StableRange {
    /// Smallest stable value found (N/mm); NaN when none is stable.
    pub k_min_n_per_mm: f64,
    /// Largest stable value found (N/mm); NaN when none is stable.
    pub k_max_n_per_mm: f64,
    /// True when the scan's top value was still stable (no upper limit found).
    pub open_above: bool,
    /// True when the scan's bottom value was still stable.
    pub open_below: bool,
}

/// Scan range of the stiffness search (N/mm).
pub const SCAN_N_PER_MM: (f64, f64) = (0.005, 100.0);

/// Finds the stable range on `axis` by a log scan with bisection at the edges.
pub fn stable_range(model: &LoopModel, axis: Axis, steps: usize) -> StableRange {
    let (lo, hi) = SCAN_N_PER_MM;
    let ks: Vec<f64> = (0..steps)
        .map(|i| lo * (hi / lo).powf(i as f64 / (steps - 1) as f64))
        .collect();
    let stable = |k: f64| model.with_axis_stiffness(axis, k * 1e3).is_stable();
    let flags: Vec<bool> = ks.iter().map(|&k| stable(k)).collect();
    let Some(first) = flags.iter().position(|s| *s) else {
        return StableRange {
            k_min_n_per_mm: f64::NAN,
            k_max_n_per_mm: f64::NAN,
            open_above: false,
            open_below: false,
        };
    };
    let last = flags.iter().rposition(|s| *s).unwrap_or(first);
    let bisect = |mut a: f64, mut b: f64| {
        // a unstable, b stable (or the reverse): refine geometrically.
        let sa = stable(a);
        for _ in 0..20 {
            let m = (a * b).sqrt();
            if stable(m) == sa { a = m } else { b = m }
        }
        if sa { a } else { b }
    };
    let k_min = if first == 0 {
        ks[0]
    } else {
        bisect(ks[first - 1], ks[first])
    };
    let k_max = if last == steps - 1 {
        ks[steps - 1]
    } else {
        bisect(ks[last + 1], ks[last])
    };
    StableRange {
        k_min_n_per_mm: k_min,
        k_max_n_per_mm: k_max,
        open_above: last == steps - 1,
        open_below: first == 0,
    }
}

/// One point of the stability map.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MapPoint {
    /// Sampling period (s).
    pub sample_period_s: f64,
    /// Observer time constant (s).
    pub observer_time_constant_s: f64,
    /// Stable range found there.
    pub range: StableRange,
}

/// The stable range on `axis` over a grid of sampling periods and observer
/// time constants.
pub fn stability_map(
    base: &LoopModel,
    axis: Axis,
    periods_s: &[f64],
    observer_s: &[f64],
    steps: usize,
) -> Vec<MapPoint> {
    let design = |m: &LoopModel| {
        crate::scenario::loop_model::design_rotation_loop(
            &m.geometry,
            &m.nominal,
            &m.control,
            m.stiffness_si,
            m.computation_delay_samples,
        )
    };
    // Rotations the controller designed (not set in the file) are designed
    // again for each period and T_q, as a controller running at it would:
    // 50 rad/s designed for 10 ms is unstable at 20 ms.
    let designed = design(base) == base.control;
    let mut out = Vec::new();
    for &ts in periods_s {
        for &tq in observer_s {
            let mut m = base.clone();
            m.control.sample_period_s = ts;
            m.control.observer_time_constant_s = tq;
            if designed {
                m.control = design(&m);
            }
            out.push(MapPoint {
                sample_period_s: ts,
                observer_time_constant_s: tq,
                range: stable_range(&m, axis, steps),
            });
        }
    }
    out
}

/// Checks a point of the map in the full nonlinear simulation: a uniform field
/// with `k_n_per_mm` on `axis` (the scenario's values elsewhere), a fingertip
/// coupled on that axis with `coupling_n_per_m` to a target 2 mm in. Returns the
/// largest |speed| along the axis in the last second of a 6 s run (m/s): about
/// 1 mm/s (A/D quantisation) when stable, tenths of m/s in the limit cycle of
/// an unstable loop.
pub fn simulate_point(
    s: &crate::scenario::Scenario,
    axis: Axis,
    coupling_n_per_m: f64,
    k_n_per_mm: f64,
) -> f64 {
    use crate::world::operator::{Motion, OperatorParams};
    let mut sc = s.clone();
    let a = axis.index().min(2);
    let mut base = sc.field.matrix_at(&Hand::zeros());
    base[(a, a)] = k_n_per_mm * 1e3;
    sc.field = crate::world::field::StiffnessField {
        base_si: base,
        bumps: Vec::new(),
    };
    let mut coupled = [false; 3];
    coupled[a] = true;
    let mut centre = nalgebra::Vector3::zeros();
    centre[a] = -0.002;
    sc.operator = OperatorParams {
        coupling_stiffness_n_per_m: coupling_n_per_m,
        coupling_damping_n_s_per_m: 5.0,
        coupled,
        centre_m: centre,
        motion: Motion::Hold,
        ..Default::default()
    };
    let mut sim = crate::run::simulation::Simulation::new(sc);
    let mut peak = 0.0f64;
    while sim.time_s() < 6.0 {
        sim.tick();
        if sim.time_s() > 5.0 {
            peak = peak.max(sim.velocity()[a].abs());
        }
    }
    peak
}

/// Sampling periods of the `stability` command's map (s).
pub const MAP_PERIODS_S: [f64; 7] = [0.002, 0.005, 0.01, 0.015, 0.02, 0.03, 0.04];
/// Observer time constants of the `stability` command's map (s).
pub const MAP_OBSERVER_S: [f64; 6] = [0.005, 0.01, 0.02, 0.03, 0.05, 0.1];

/// One check of the design point's lower edge in the nonlinear simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeCheck {
    /// Displayed stiffness simulated (N/mm).
    pub k_n_per_mm: f64,
    /// Whether the linear model predicts it stable.
    pub predicted_stable: bool,
    /// Largest speed along the axis in the last second ([`simulate_point`], m/s).
    pub peak_speed_m_per_s: f64,
}

impl EdgeCheck {
    /// Speed below which a simulated point counts as at rest (m/s).
    pub const AT_REST_M_PER_S: f64 = 0.01;

    /// Whether the simulation came to rest.
    pub fn at_rest(&self) -> bool {
        self.peak_speed_m_per_s < Self::AT_REST_M_PER_S
    }

    /// Whether simulation and linear prediction agree.
    pub fn agrees(&self) -> bool {
        self.at_rest() == self.predicted_stable
    }
}

/// The scenario's design point's stable range (from `map` where it holds the
/// scenario's T_s and T_q, else computed) and its lower edge checked in the
/// nonlinear simulation at 0.7 and 1.4 times the predicted edge (none when
/// the range has no finite lower edge).
pub fn design_point_checks(
    s: &crate::scenario::Scenario,
    map: &[MapPoint],
    base: &LoopModel,
    axis: Axis,
    coupling_n_per_m: f64,
) -> (StableRange, Vec<EdgeCheck>) {
    let design = map
        .iter()
        .find(|p| {
            (p.sample_period_s - s.control.sample_period_s).abs() < 1e-9
                && (p.observer_time_constant_s - s.control.observer_time_constant_s).abs() < 1e-9
        })
        .map(|p| p.range)
        .unwrap_or_else(|| stable_range(base, axis, 40));
    let mut checks = Vec::new();
    if design.k_min_n_per_mm.is_finite() {
        for factor in [0.7, 1.4] {
            let k = design.k_min_n_per_mm * factor;
            checks.push(EdgeCheck {
                k_n_per_mm: k,
                predicted_stable: factor > 1.0,
                peak_speed_m_per_s: simulate_point(s, axis, coupling_n_per_m, k),
            });
        }
    }
    (design, checks)
}

/// Coupling assumed for a fingertip that is not coupled by a spring (N/m): a
/// pressing human fingertip is roughly this stiff.
pub const FINGER_STIFFNESS_N_PER_M: f64 = 1000.0;

/// Warnings for a scenario whose field leaves the stable range on an axis the
/// fingertip acts on (the operator's coupled axes, or the displayed axis with
/// a [`FINGER_STIFFNESS_N_PER_M`] finger). Empty when everything is stable.
pub fn scenario_warnings(s: &crate::scenario::Scenario) -> Vec<String> {
    let mut axes: Vec<(Axis, f64)> = Vec::new();
    for a in [Axis::X, Axis::Y, Axis::Z] {
        if s.operator.coupled[a.index()] {
            axes.push((a, s.operator.coupling_stiffness_n_per_m.max(1.0)));
        }
    }
    if s.displayed_axis.is_translation() && !axes.iter().any(|(a, _)| *a == s.displayed_axis) {
        axes.push((s.displayed_axis, FINGER_STIFFNESS_N_PER_M));
    }
    let mut out = Vec::new();
    for (axis, coupling) in axes {
        let model = LoopModel::from_scenario(s, axis, coupling);
        let range = stable_range(&model, axis, 24);
        let (lo, hi) = s.field.axis_range(axis);
        let (lo, hi) = (lo * 1e-3, hi * 1e-3);
        let name = axis.name();
        if !range.k_min_n_per_mm.is_finite() {
            out.push(format!(
                "K_{name}: no displayed stiffness is stable with these settings"
            ));
        } else if lo < range.k_min_n_per_mm {
            out.push(format!(
                "K_{name} goes down to {lo:.3} N/mm, below the stable limit {:.3} N/mm for a {:.2} N/mm fingertip: expect oscillation",
                range.k_min_n_per_mm,
                coupling * 1e-3
            ));
        } else if !range.open_above && hi > range.k_max_n_per_mm {
            out.push(format!(
                "K_{name} reaches {hi:.2} N/mm, above the stable limit {:.2} N/mm",
                range.k_max_n_per_mm
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use crate::scenario::loop_model::{N_FEEDFORWARD, N_RAMP_OBSERVER};

    fn model_from(s: &Scenario) -> LoopModel {
        LoopModel::from_scenario(s, Axis::Z, 1000.0)
    }

    #[test]
    fn design_point_is_stable() {
        let s = Scenario::load("fig7").unwrap();
        let m = model_from(&s);
        let r = m.spectral_radius();
        assert!(r < 1.0, "spectral radius {r}");
    }

    #[test]
    fn soft_display_against_stiff_finger_is_unstable() {
        // A displayed stiffness far below the finger's coupling gives a loop gain
        // k_c / K in the hundreds.
        let s = Scenario::load("fig7").unwrap();
        let m = model_from(&s).with_axis_stiffness(Axis::Z, 1.0);
        assert!(!m.is_stable(), "radius {}", m.spectral_radius());
    }

    #[test]
    fn built_in_scenarios_are_stable_and_a_soft_field_warns() {
        for name in ["fig7", "fig8", "free", "explore"] {
            let s = Scenario::load(name).unwrap();
            assert!(
                scenario_warnings(&s).is_empty(),
                "{name}: {:?}",
                scenario_warnings(&s)
            );
        }
        let mut s = Scenario::load("fig7").unwrap();
        s.field.base_si[(2, 2)] = 50.0; // K_z from 0.05 N/mm against a 1 N/mm finger
        let w = scenario_warnings(&s);
        assert!(w.iter().any(|m| m.contains("K_z")), "{w:?}");
    }

    #[test]
    fn map_edge_agrees_with_simulation() {
        // Either side of the lower edge at the design point, in the nonlinear sim.
        let s = Scenario::load("fig7").unwrap();
        let r = stable_range(&model_from(&s), Axis::Z, 30);
        eprintln!("{r:?}");
        // Measured 0.1048 N/mm (docs/RESULTS.md: K_z >= 0.105 N/mm at T_s = 10 ms,
        // T_q = 30 ms, a 1 N/mm fingertip); the bisection resolves it far
        // finer than this. Bounds +/- ~10 % (measured: the model's finger
        // coupling 20 % too stiff gives 0.117 and fails, which the old
        // 0.01..1.0 passed; T_q 20 % off only moves it to 0.100 / 0.106).
        assert!(
            r.k_min_n_per_mm > 0.095 && r.k_min_n_per_mm < 0.115,
            "{r:?}"
        );
        let inside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 1.4);
        let outside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 0.7);
        assert!(
            inside < 0.01,
            "inside the stable range the platform rests (peak {inside} m/s)"
        );
        assert!(outside > 0.05, "outside it oscillates (peak {outside} m/s)");
    }

    /// A computation delay adds the commands on their way to the model (six
    /// states a period). The edge moves, and the nonlinear simulation with
    /// the same delay agrees either side of it, for one and two periods.
    #[test]
    fn computation_delay_edge_agrees_with_simulation() {
        let undelayed_model = model_from(&Scenario::load("fig7").unwrap());
        let undelayed = stable_range(&undelayed_model, Axis::Z, 30);
        for delay in [1u32, 2] {
            let mut s = Scenario::load("fig7").unwrap();
            s.computation_delay_samples = delay;
            s.control = redesign_rotation_loop(&s);
            let m = model_from(&s);
            assert_eq!(
                m.state_map().nrows(),
                undelayed_model.state_map().nrows() + 6 * delay as usize
            );
            let r = stable_range(&m, Axis::Z, 30);
            eprintln!("delay {delay}: {r:?} (none: {undelayed:?})");
            assert!(
                r.k_min_n_per_mm.is_finite() && r.k_min_n_per_mm > 0.0,
                "{r:?}"
            );
            assert!(
                (r.k_min_n_per_mm - undelayed.k_min_n_per_mm).abs() > 1e-3,
                "the delay must move the edge: {r:?} vs {undelayed:?}"
            );
            let inside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 1.4);
            let outside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 0.7);
            assert!(inside < 0.01, "delay {delay}: inside, peak {inside} m/s");
            assert!(outside > 0.05, "delay {delay}: outside, peak {outside} m/s");
        }
    }

    /// The `l_r'` feed-forward adds its filter to the model (48 states) and
    /// moves the lower edge up; the nonlinear simulation agrees either side.
    #[test]
    fn reference_feedforward_edge_agrees_with_simulation() {
        let mut s = Scenario::load("fig7").unwrap();
        s.control.reference_velocity_filter_s =
            crate::control::controller::REFERENCE_VELOCITY_FILTER_S;
        let m = model_from(&s);
        assert_eq!(m.state_map().nrows(), N_FEEDFORWARD + N_RAMP_OBSERVER);
        assert_eq!(
            LoopModel {
                control: m.control.per_link(),
                ..m.clone()
            }
            .state_map()
            .nrows(),
            N_FEEDFORWARD
        );
        let r = stable_range(&m, Axis::Z, 30);
        eprintln!("{r:?}");
        // Measured 0.161 N/mm (without the feed-forward 0.105 N/mm).
        assert!(r.k_min_n_per_mm > 0.145 && r.k_min_n_per_mm < 0.18, "{r:?}");
        let inside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 1.4);
        let outside = simulate_point(&s, Axis::Z, 1000.0, r.k_min_n_per_mm * 0.7);
        assert!(inside < 0.01, "inside: peak {inside} m/s");
        assert!(outside > 0.05, "outside: peak {outside} m/s");
    }

    /// A 0.2 N m torque ramped in over 1 s about yaw at 50 N m/rad: the
    /// linear model's swing is the nonlinear simulation's, for the paper's
    /// per-link loop (155 / 157 mrad measured) and for the default
    /// rotations (6.7 / 7.0 mrad).
    #[test]
    fn a_torque_ramp_swings_the_model_as_it_swings_the_simulation() {
        use crate::world::operator::{Motion, OperatorParams};
        let smooth = |t: f64| {
            let x = t.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        let fig7 = Scenario::load("fig7").unwrap();
        for (control, lo, hi) in [
            (fig7.control.per_link(), 0.13, 0.18),
            (fig7.control, 0.005, 0.008),
        ] {
            let mut s = fig7.clone();
            s.control = control;
            s.field = crate::world::field::StiffnessField::diagonal([
                100.0, 100.0, 500.0, 50.0, 50.0, 50.0,
            ]);
            let mut m = model_from(&s);
            m.stiffness_si = s.field.base_si;
            let model = m
                .wrench_response(
                    &|t| Hand::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.2 * smooth(t)),
                    3.0,
                )
                .iter()
                .map(|h| h[5].abs())
                .fold(0.0, f64::max);
            s.operator = OperatorParams {
                press_torque_n_m: nalgebra::Vector3::new(0.0, 0.0, 0.2),
                ramp_s: 1.0,
                motion: Motion::Hold,
                ..Default::default()
            };
            let mut sim = crate::run::simulation::Simulation::new(s);
            let mut simulated = 0.0f64;
            while sim.time_s() < 3.0 {
                sim.tick();
                simulated = simulated.max(sim.pose()[5].abs());
            }
            eprintln!(
                "per link {}: yaw peak {:.2} mrad in the model, {:.2} simulated",
                control.is_per_link(),
                model * 1e3,
                simulated * 1e3
            );
            assert!((lo..hi).contains(&model), "model {model}");
            assert!(
                (simulated / model - 1.0).abs() < 0.1,
                "model {model}, simulated {simulated}"
            );
        }
    }

    /// The rotations' faster loop keeps the margins the paper's loop has at
    /// fig7's design point: with the plant's valve gain, rod mass or
    /// pressure time constant off the nominal it is stable wherever the
    /// per-link loop is (both lose stability at twice the valve gain).
    #[test]
    fn the_rotations_design_keeps_the_per_link_loops_margins() {
        let s = Scenario::load("fig7").unwrap();
        let ours = model_from(&s);
        let paper = LoopModel {
            control: s.control.per_link(),
            ..ours.clone()
        };
        for (what, factor) in [
            ("k_p", 0.5),
            ("k_p", 1.5),
            ("m", 0.67),
            ("m", 1.5),
            ("m", 2.0),
            ("T_p", 0.67),
            ("T_p", 1.5),
        ] {
            let varied = |m: &LoopModel| {
                let mut m = m.clone();
                match what {
                    "k_p" => m.plant.pressure_gain_pa_per_v *= factor,
                    "m" => m.plant.mass_kg *= factor,
                    _ => m.plant.pressure_time_constant_s *= factor,
                }
                m.spectral_radius()
            };
            let (r_ours, r_paper) = (varied(&ours), varied(&paper));
            eprintln!("{what} x {factor}: radius {r_ours:.4} (per link {r_paper:.4})");
            assert!(r_paper < 1.0, "{what} x {factor}: per link {r_paper}");
            // At least half the per-link loop's distance from instability
            // (measured: the same to 0.002 where the translations' modes set
            // the radius; rods at 0.67 of the nominal mass leave the
            // rotations less damped, 0.906 against 0.891).
            assert!(
                1.0 - r_ours > 0.5 * (1.0 - r_paper),
                "{what} x {factor}: {r_ours} (per link {r_paper})"
            );
        }
    }
}
