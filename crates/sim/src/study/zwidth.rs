//! The renderable range of every axis (the haptics literature's Z-width):
//! per axis the lowest and highest stable stiffness with a fingertip on the
//! platform, and the range the display renders within one JND (15 %) and
//! within 3 %. "Rendered within x" means the displayed compliance at the
//! exploring frequency [`EXPLORE_HZ`] is within x of `1/K`:
//! `|K H(e^{j w T}) - 1| <= x`, with `H` the loop model's pose response on
//! that axis to a wrench on it (no fingertip coupling: a free finger
//! pushing). The loop model is linear and has no A/D step, so its top end
//! is open; the nonlinear simulation ([`simulate_error`]) shows where the
//! sensors' resolution ends it.

use nalgebra::{Complex, DMatrix, DVector};

use crate::run::simulation::Simulation;
use crate::scenario::Scenario;
use crate::scenario::loop_model::LoopModel;
use crate::world::field::{Axis, StiffnessField};
use crate::world::operator::{Motion, OperatorParams};

/// The exploring frequency the accuracy is judged at (Hz): a finger
/// stroking a surface moves at about 1 Hz (fig7's sweep is slower).
pub const EXPLORE_HZ: f64 = 0.1;
/// One just-noticeable difference in stiffness (15 %).
pub const JND: f64 = 0.15;
/// The tight accuracy band (3 %), the goal the experiments use.
pub const TIGHT: f64 = 0.03;
/// Points of the log scan per axis.
pub const SCAN_STEPS: usize = 49;

/// The stiffness scan of an axis in SI (N/m or N m/rad): 0.01-100 N/mm for
/// a translation, 0.1-10000 N m/rad for a rotation.
pub fn scan_si(axis: Axis) -> (f64, f64) {
    if axis.is_translation() {
        (10.0, 1e5)
    } else {
        (0.1, 1e4)
    }
}

/// The unit an axis' stiffness is shown in, and the factor from SI to it.
pub fn display_unit(axis: Axis) -> (&'static str, f64) {
    if axis.is_translation() {
        ("N/mm", 1e-3)
    } else {
        ("N m/rad", 1.0)
    }
}

/// One stiffness of one axis: stable with the fingertip, and the rendering
/// error at [`EXPLORE_HZ`] (NaN when the loop without the finger is not
/// stable, so the error has no meaning).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ScanPoint {
    /// Displayed stiffness (SI).
    pub k_si: f64,
    /// Stable with the fingertip coupled (the stability command's 1 N/mm).
    pub stable: bool,
    /// `|K H - 1|` at the exploring frequency.
    pub error: f64,
}

/// A range of stiffness (SI), with whether the scan's ends were inside it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Band {
    /// Lowest stiffness in the band (SI).
    pub lo_si: f64,
    /// Highest stiffness in the band (SI).
    pub hi_si: f64,
    /// The scan's top was in the band: no upper end found.
    pub open_above: bool,
    /// The scan's bottom was in the band: no lower end found.
    pub open_below: bool,
}

/// The renderable range of one axis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AxisRange {
    /// The axis.
    pub axis: Axis,
    /// Every scanned point, lowest stiffness first.
    pub points: Vec<ScanPoint>,
    /// The stable stiffnesses (the widest contiguous run); None: none.
    pub stable: Option<Band>,
    /// Rendered within one JND (15 %); None: nowhere.
    pub within_jnd: Option<Band>,
    /// Rendered within 3 %; None: nowhere.
    pub within_tight: Option<Band>,
}

/// The scenario's field at the standard posture as a constant diagonal
/// field with `k_si` on `axis`.
fn field_with(s: &Scenario, axis: Axis, k_si: f64) -> StiffnessField {
    let k0 = s.field.matrix_at(&crate::device::kinematics::Hand::zeros());
    let mut d = [0.0; 6];
    for (i, v) in d.iter_mut().enumerate() {
        *v = k0[(i, i)];
    }
    d[axis.index()] = k_si;
    StiffnessField::diagonal(d)
}

/// `|K H(e^{j w T}) - 1|` on `axis` for a model whose field already holds
/// `k_si` there: the displayed compliance against `1/K` at `f_hz`.
pub fn compliance_error(model: &LoopModel, axis: Axis, k_si: f64, f_hz: f64) -> f64 {
    let (phi, gamma) = model.state_map_with_wrench();
    let n = phi.nrows();
    let a = axis.index();
    let w = 2.0 * std::f64::consts::PI * f_hz * model.control.sample_period_s;
    let z = Complex::new(w.cos(), w.sin());
    let m = DMatrix::<Complex<f64>>::from_fn(n, n, |r, c| {
        let d = if r == c { z } else { Complex::new(0.0, 0.0) };
        d - Complex::new(phi[(r, c)], 0.0)
    });
    let b = DVector::<Complex<f64>>::from_fn(n, |r, _| Complex::new(gamma[(r, a)], 0.0));
    match m.lu().solve(&b) {
        // The first six states are the pose.
        Some(x) => (x[a] * k_si - Complex::new(1.0, 0.0)).norm(),
        None => f64::INFINITY,
    }
}

/// The widest contiguous run of points that pass `ok`, as a band.
fn band(points: &[ScanPoint], ok: impl Fn(&ScanPoint) -> bool) -> Option<Band> {
    let mut best: Option<(usize, usize)> = None;
    let mut start = None;
    for (i, p) in points.iter().enumerate() {
        match (ok(p), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if best.is_none_or(|(a, b)| i - s > b - a + 1) {
                    best = Some((s, i - 1));
                }
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        let e = points.len() - 1;
        if best.is_none_or(|(a, b)| e - s > b - a) {
            best = Some((s, e));
        }
    }
    best.map(|(a, b)| Band {
        lo_si: points[a].k_si,
        hi_si: points[b].k_si,
        open_above: b == points.len() - 1,
        open_below: a == 0,
    })
}

/// The renderable range of `axis` for the scenario's device and controller
/// (the fingertip for the stability: `coupling_n_per_m` and 5 N s/m on the
/// axis, on z for a rotation).
pub fn axis_range(s: &Scenario, axis: Axis, coupling_n_per_m: f64) -> AxisRange {
    let (lo, hi) = scan_si(axis);
    let coupled = LoopModel::from_scenario(s, axis, coupling_n_per_m);
    let points: Vec<ScanPoint> = (0..SCAN_STEPS)
        .map(|i| {
            let k_si = lo * (hi / lo).powf(i as f64 / (SCAN_STEPS - 1) as f64);
            let mut with_finger = coupled.clone();
            with_finger.stiffness_si = field_with(s, axis, k_si).base_si;
            let stable = with_finger.is_stable();
            let mut free = with_finger.clone();
            free.coupling_stiffness_si = [0.0; 6];
            free.coupling_damping_si = [0.0; 6];
            let error = if free.is_stable() {
                compliance_error(&free, axis, k_si, EXPLORE_HZ)
            } else {
                f64::NAN
            };
            ScanPoint {
                k_si,
                stable,
                error,
            }
        })
        .collect();
    let stable = band(&points, |p| p.stable);
    let within_jnd = band(&points, |p| p.stable && p.error <= JND);
    let within_tight = band(&points, |p| p.stable && p.error <= TIGHT);
    AxisRange {
        axis,
        points,
        stable,
        within_jnd,
        within_tight,
    }
}

/// Every axis' range.
pub fn all_axes(s: &Scenario, coupling_n_per_m: f64) -> Vec<AxisRange> {
    Axis::ALL
        .iter()
        .map(|&a| axis_range(s, a, coupling_n_per_m))
        .collect()
}

/// The loop model's error at `k_si` on `axis` without the fingertip (what
/// [`simulate_error`] measures), NaN when that loop is not stable.
pub fn model_error(s: &Scenario, axis: Axis, k_si: f64, f_hz: f64) -> f64 {
    let mut m = LoopModel::from_scenario(s, axis, 0.0);
    m.coupling_stiffness_si = [0.0; 6];
    m.coupling_damping_si = [0.0; 6];
    m.stiffness_si = field_with(s, axis, k_si).base_si;
    if m.is_stable() {
        compliance_error(&m, axis, k_si, f_hz)
    } else {
        f64::NAN
    }
}

/// The stiffnesses the nonlinear simulation checks on an axis: the middle
/// of the 3 % band, the top of the 15 % band and three times above it (or
/// the scan's quarter points where a band is missing).
pub fn check_points_si(r: &AxisRange) -> Vec<f64> {
    let (lo, hi) = scan_si(r.axis);
    let geo = |a: f64, b: f64| (a * b).sqrt();
    let mut out = Vec::new();
    out.push(match r.within_tight {
        Some(b) => geo(b.lo_si, b.hi_si),
        None => lo * (hi / lo).powf(0.25),
    });
    match r.within_jnd {
        Some(b) if !b.open_above => {
            out.push(b.hi_si);
            out.push(b.hi_si * 3.0);
        }
        _ => out.push(lo * (hi / lo).powf(0.75)),
    }
    out
}

/// The nonlinear simulation's rendering error at `k_si` on `axis`: a
/// sinusoidal wrench at `f_hz` on a free finger (no coupling), sized for
/// 0.5 mm or 4 mrad (at most 4 N or 0.4 N m), five periods after two of
/// settling; `|K X/W - 1|` of the `f_hz` components. NaN when the run
/// left the stroke or diverged.
pub fn simulate_error(s: &Scenario, axis: Axis, k_si: f64, f_hz: f64) -> f64 {
    let mut s = s.clone();
    let a = axis.index();
    s.field = field_with(&s, axis, k_si);
    s.faults.clear();
    s.fault_detection = false;
    s.operator = OperatorParams {
        motion: Motion::Hold,
        ramp_s: 0.0,
        ..Default::default()
    };
    let amplitude = if axis.is_translation() {
        (k_si * 0.5e-3).min(4.0)
    } else {
        (k_si * 4e-3).min(0.4)
    };
    let period_s = 1.0 / f_hz;
    let (settle_s, measure_s) = (2.0 * period_s, 5.0 * period_s);
    let mut sim = Simulation::new(s);
    let (mut xw, mut ww) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
    let w_rad_per_s = 2.0 * std::f64::consts::PI * f_hz;
    let ts = sim.sample_period_s();
    while sim.time_s() < settle_s + measure_s {
        // The wrench over the coming period, at its middle.
        let t_mid = sim.time_s() + 0.5 * ts;
        let value = amplitude * (w_rad_per_s * t_mid).sin();
        let mut f = nalgebra::Vector3::zeros();
        let mut tau = nalgebra::Vector3::zeros();
        if a < 3 {
            f[a] = value;
        } else {
            tau[a - 3] = value;
        }
        // The pose at the period's start against the wrench over it, as
        // the loop model's `X[k]` and `w[k]`.
        let h = sim.pose()[a];
        if !h.is_finite() {
            return f64::NAN;
        }
        if sim.time_s() >= settle_s {
            let e = Complex::new(0.0, -w_rad_per_s * t_mid).exp();
            xw += e * h;
            ww += e * value;
        }
        sim.operator.extra_force_n = f;
        sim.operator.extra_torque_n_m = tau;
        sim.tick();
        if sim.plant_at_end_stop().iter().any(|&b| b) {
            return f64::NAN;
        }
    }
    (xw / ww * k_si - Complex::new(1.0, 0.0)).norm()
}

/// The axes a scenario uses: its displayed axis, the translations its
/// fingertip is coupled on, and the rotations it presses a torque about.
pub fn used_axes(s: &Scenario) -> Vec<Axis> {
    Axis::ALL
        .into_iter()
        .filter(|&a| {
            let i = a.index();
            a == s.displayed_axis
                || (i < 3 && s.operator.coupled[i])
                || (i >= 3 && s.operator.press_torque_n_m[i - 3] != 0.0)
        })
        .collect()
}

/// A warning for each used axis ([`used_axes`]) whose field asks for a
/// stiffness outside the range this device renders within one JND (or
/// outside its stable range), naming the axis and the range.
pub fn range_warnings(s: &Scenario, coupling_n_per_m: f64) -> Vec<String> {
    let mut out = Vec::new();
    for axis in used_axes(s) {
        let r = axis_range(s, axis, coupling_n_per_m);
        let (unit, f) = display_unit(axis);
        let (lo, hi) = s.field.axis_range(axis);
        let text = |b: &Band| {
            format!(
                "{}{:.3}-{:.3}{}",
                if b.open_below { "<" } else { "" },
                b.lo_si * f,
                b.hi_si * f,
                if b.open_above { "+" } else { "" }
            )
        };
        let name = axis.name();
        match r.within_jnd {
            None => out.push(format!(
                "K_{name}: this device renders no stiffness within 15 % about {name} at {EXPLORE_HZ} Hz \
                 (stability --axes)"
            )),
            Some(b) => {
                let below = lo < b.lo_si * (1.0 - 1e-9) && !b.open_below;
                let above = hi > b.hi_si * (1.0 + 1e-9) && !b.open_above;
                if below || above {
                    out.push(format!(
                        "K_{name} spans {:.3}-{:.3} {unit}, outside {} {unit}, the range this device \
                         renders within 15 % (one JND) at {EXPLORE_HZ} Hz (stability --axes)",
                        lo * f,
                        hi * f,
                        text(&b)
                    ));
                }
            }
        }
    }
    out
}
