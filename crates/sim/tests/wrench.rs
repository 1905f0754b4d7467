//! The full 6x6 compliance: a coupled K moves the fingertip along K^-1 f,
//! not along f, and a torque rotates the platform by what the rotational
//! stiffness predicts. Each check runs over a family of cases (angles,
//! forces, axes, stiffnesses), none of them tuned for.

use compliance_sim::study::experiment::{self, model_displacement};
use compliance_sim::world::operator::{Motion, OperatorParams};
use compliance_sim::{Axis, Hand, Scenario, Simulation, StiffnessField};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// fig7's device and sensors with `field` and a fingertip that only pushes
/// (`force_n`, `torque_n_m`, ramped in over 1 s), nothing coupled.
fn held(field: StiffnessField, force_n: Vector3<f64>, torque_n_m: Vector3<f64>) -> Simulation {
    let mut s = Scenario::load("fig7").unwrap();
    s.field = field;
    s.operator = OperatorParams {
        press_force_n: force_n,
        press_torque_n_m: torque_n_m,
        ramp_s: 1.0,
        motion: Motion::Hold,
        ..Default::default()
    };
    Simulation::new(s)
}

/// Mean pose and mean true wrench over the last `window_s` of `run_s`.
fn settle(sim: &mut Simulation, run_s: f64, window_s: f64) -> (Hand, Hand) {
    let (mut pose, mut wrench, mut n) = (Hand::zeros(), Hand::zeros(), 0.0);
    while sim.time_s() < run_s - 1e-9 {
        sim.tick();
        if sim.time_s() > run_s - window_s {
            pose += sim.pose();
            wrench += sim.wrench_true();
            n += 1.0;
        }
    }
    (pose / n, wrench / n)
}

/// A K whose translational principal stiffnesses `principal_n_per_m` are
/// rotated by `angle_deg` about `about` (0 = x, 1 = y, 2 = z); `rot` on the
/// rotations.
fn rotated(principal_n_per_m: [f64; 3], about: usize, angle_deg: f64, rot: f64) -> StiffnessField {
    let axis = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()][about];
    let r = nalgebra::Rotation3::from_axis_angle(&axis, angle_deg.to_radians());
    let kt: Matrix3<f64> =
        r.matrix() * Matrix3::from_diagonal(&principal_n_per_m.into()) * r.matrix().transpose();
    let mut k = Matrix6::from_diagonal(&[0.0, 0.0, 0.0, rot, rot, rot].into());
    k.fixed_view_mut::<3, 3>(0, 0).copy_from(&kt);
    StiffnessField {
        base_si: k,
        bumps: Vec::new(),
    }
}

/// Relative magnitude error and angle (deg) of `d` against `m`.
fn compare(d: Vector3<f64>, m: Vector3<f64>) -> (f64, f64) {
    let cos = (d.dot(&m) / (d.norm() * m.norm())).clamp(-1.0, 1.0);
    (d.norm() / m.norm() - 1.0, cos.acos().to_degrees())
}

#[test]
fn coupled_k_holds_the_fingertip_at_k_inverse_f() {
    // Principal axes rotated in x-z (fig7-rotated's plane) and in y-z, at
    // several angles, pressed straight down and obliquely.
    let cases = [
        ([100.0, 100.0, 500.0], 1, 15.0, [0.0, 0.0, -2.0]),
        ([100.0, 100.0, 500.0], 1, 30.0, [0.0, 0.0, -2.0]),
        ([100.0, 100.0, 500.0], 1, 45.0, [0.0, 0.0, -2.0]),
        ([100.0, 100.0, 500.0], 1, 60.0, [0.5, 0.0, -1.5]),
        ([200.0, 300.0, 800.0], 1, -40.0, [0.0, 0.5, -3.0]),
        ([150.0, 100.0, 600.0], 0, 35.0, [0.0, 0.0, -2.0]),
        ([150.0, 100.0, 600.0], 0, -20.0, [1.0, 0.0, -2.5]),
    ];
    let mut worst = (0.0f64, 0.0f64);
    for (principal, about, angle, force) in cases {
        let field = rotated(principal, about, angle, 50.0);
        let mut sim = held(field.clone(), force.into(), Vector3::zeros());
        let (pose, wrench) = settle(&mut sim, 8.0, 1.0);
        let model = model_displacement(&field, &pose, &wrench);
        let d = pose.fixed_rows::<3>(0).into_owned();
        let m = model.fixed_rows::<3>(0).into_owned();
        let f = wrench.fixed_rows::<3>(0).into_owned();
        let (mag, deg) = compare(d, m);
        // How far a display that ignored the coupling (d along f) would be off.
        let (_, off_force_deg) = compare(f, m);
        eprintln!(
            "K {principal:?} N/m rotated {angle:5.1} deg about {}, f {force:?} N: d = ({:6.3}, \
             {:6.3}, {:6.3}) mm, K^-1 f = ({:6.3}, {:6.3}, {:6.3}) mm: magnitude {:+.2} %, \
             direction {deg:.2} deg (K^-1 f is {off_force_deg:.1} deg off f)",
            ["x", "y", "z"][about],
            d.x * 1e3,
            d.y * 1e3,
            d.z * 1e3,
            m.x * 1e3,
            m.y * 1e3,
            m.z * 1e3,
            100.0 * mag,
        );
        assert!(off_force_deg > 5.0, "case is not coupled enough to tell");
        assert!(mag.abs() < 0.03, "magnitude {:.2} %", 100.0 * mag);
        assert!(deg < 2.0, "direction {deg:.2} deg");
        worst = (worst.0.max(mag.abs()), worst.1.max(deg));
    }
    eprintln!(
        "worst over {} cases: {:.2} %, {:.2} deg",
        cases.len(),
        100.0 * worst.0,
        worst.1
    );
}

#[test]
fn a_torque_rotates_the_platform_by_tau_over_k() {
    // (axis, K on it (N m/rad), torque (N m)): 0.01 .. 0.05 rad.
    let cases = [
        (Axis::Phi, 2.0, 0.05),
        (Axis::Phi, 10.0, -0.2),
        (Axis::Theta, 1.0, 0.03),
        (Axis::Theta, 5.0, 0.15),
        (Axis::Psi, 0.5, 0.02),
        (Axis::Psi, 2.0, -0.06),
    ];
    let mut worst = (0.0f64, 0.0f64);
    for (axis, k_n_m_per_rad, tau_n_m) in cases {
        let mut diag = [100.0, 100.0, 500.0, 50.0, 50.0, 50.0];
        diag[axis.index()] = k_n_m_per_rad;
        let field = StiffnessField::diagonal(diag);
        let mut torque = Vector3::zeros();
        torque[axis.index() - 3] = tau_n_m;
        let mut sim = held(field.clone(), Vector3::new(0.0, 0.0, -1.0), torque);
        let (pose, wrench) = settle(&mut sim, 8.0, 1.0);
        let expected = tau_n_m / k_n_m_per_rad;
        let got = pose[axis.index()];
        let rel = got / expected - 1.0;
        // The other two rotations stay put (what 50 N m/rad makes of the
        // small cross torques), as a fraction of the commanded rotation.
        let cross = (3..6)
            .filter(|k| *k != axis.index())
            .map(|k| pose[k].abs())
            .fold(0.0, f64::max)
            / expected.abs();
        eprintln!(
            "{}: K {k_n_m_per_rad} N m/rad, tau {tau_n_m} N m (true {:.4}): rotation {:.5} rad, \
             tau/K {expected:.5} rad: {:+.2} %, cross {:.2} % of it",
            axis.name(),
            wrench[axis.index()],
            got,
            100.0 * rel,
            100.0 * cross
        );
        // 3 % plus one step of the 12-bit rod sensors over the platform's
        // radius: the position loop holds the pose to within a step or two
        // (measured for theta, K 5, 0.15 N m: -3.0 % at 12 bits, +0.03 % at
        // 16 bits, +5.2 % at 10 bits).
        let g = &sim.scenario.geometry;
        let step_rad =
            g.stroke_m / f64::from(1u32 << sim.scenario.sensors.adc_bits) / g.platform_radius_m;
        let tol = 0.03 * expected.abs() + step_rad;
        assert!(
            (got - expected).abs() < tol,
            "{}: {:.2} % ({:.5} rad off, {tol:.5} allowed)",
            axis.name(),
            100.0 * rel,
            got - expected
        );
        assert!(
            cross < 0.05,
            "{}: cross rotation {:.2} %",
            axis.name(),
            100.0 * cross
        );
        worst = (worst.0.max(rel.abs()), worst.1.max(cross));
    }
    eprintln!(
        "worst over {} cases: {:.2} % (cross {:.2} %)",
        cases.len(),
        100.0 * worst.0,
        100.0 * worst.1
    );
}

#[test]
fn the_torque_estimate_follows_the_true_torque_through_the_observer() {
    // The estimate is -J^T f_e_hat from the measured pressures and rods: it
    // lags a torque step by the observer's T_q, so it cannot be the true
    // torque copied.
    let field = StiffnessField::diagonal([100.0, 100.0, 500.0, 2.0, 2.0, 2.0]);
    let mut s = held(field, Vector3::zeros(), Vector3::new(0.0, 0.0, 0.04));
    s.operator.params.ramp_s = 0.0;
    s.tick();
    let first = s.sample();
    assert!((first.torque_true_n_m[2] - 0.04).abs() < 1e-12);
    assert!(
        first.torque_est_n_m[2].abs() < 0.5 * 0.04,
        "estimate {} one tick after the step",
        first.torque_est_n_m[2]
    );
    let (_, _) = settle(&mut s, 4.0, 0.5);
    let late = s.sample();
    let err = (late.torque_est_n_m[2] - late.torque_true_n_m[2]).abs();
    eprintln!(
        "tau_z true {:.5}, estimated {:.5} N m after 4 s",
        late.torque_true_n_m[2], late.torque_est_n_m[2]
    );
    assert!(err < 0.002, "{err}");
}

#[test]
fn fig7_rotated_and_twist_display_their_compliance() {
    for (name, max_mag, max_deg) in [("fig7-rotated", 0.03, 2.0), ("twist", 0.03, 2.0)] {
        let s = Scenario::load(name).unwrap();
        let run = experiment::run(&s);
        let m = run.metrics;
        eprintln!(
            "{name}: stiffness {:.2} % (true F), {:.2} % (est. F); compliance {:.2} % / {:.2} deg \
             over {} samples; rotation {:.2} % / {:.2} deg over {}; torque est RMS {:.5} N m; \
             K_{} {:.3} .. {:.3}",
            100.0 * m.stiffness_rms_rel_error,
            100.0 * m.stiffness_est_rms_rel_error,
            100.0 * m.compliance_magnitude_rms_rel_error,
            m.compliance_direction_rms_deg,
            m.compliance_samples,
            100.0 * m.rotation_magnitude_rms_rel_error,
            m.rotation_direction_rms_deg,
            m.rotation_samples,
            m.torque_rms_error_n_m,
            s.displayed_axis.name(),
            m.k_model_min,
            m.k_model_max
        );
        assert!(run.problems.is_empty(), "{name}: {:?}", run.problems);
        assert!(m.compliance_samples > 9000, "{name}");
        assert!(m.compliance_magnitude_rms_rel_error < max_mag, "{name}");
        assert!(m.compliance_direction_rms_deg < max_deg, "{name}");
        assert!(m.stiffness_rms_rel_error < max_mag, "{name}");
    }
}

/// What a torque ramped in about one rotational axis does to the platform.
#[derive(Debug)]
struct TorqueRamp {
    /// Largest |rotation| about the axis (rad).
    peak: f64,
    /// Largest |rotation - tau(t)/K| while the torque ramps in and the
    /// second after (rad), tau(t) the true torque.
    worst_during: f64,
    /// Mean rotation from 2 s after the ramp to the end (rad).
    settled: f64,
    /// Standard deviation of the rotation over the same time (rad).
    scatter: f64,
    /// Largest |rotation| about the other two axes (rad).
    cross: f64,
    /// Largest translation from h_0 (m).
    translation: f64,
}

/// fig7's device and controller with `diag` on the diagonal of K (SI), a
/// fingertip pressing 1 N down and twisting with `tau_n_m` about `axis`,
/// ramped in over `ramp_s`, for `run_s`.
fn torque_ramp(
    s: Scenario,
    diag: [f64; 6],
    axis: Axis,
    tau_n_m: f64,
    ramp_s: f64,
    run_s: f64,
) -> TorqueRamp {
    let mut s = s;
    s.field = StiffnessField::diagonal(diag);
    let mut torque = Vector3::zeros();
    torque[axis.index() - 3] = tau_n_m;
    s.operator = OperatorParams {
        press_force_n: Vector3::new(0.0, 0.0, -1.0),
        press_torque_n_m: torque,
        ramp_s,
        motion: Motion::Hold,
        ..Default::default()
    };
    let k = diag[axis.index()];
    let mut sim = Simulation::new(s);
    let a = axis.index();
    let mut r = TorqueRamp {
        peak: 0.0,
        worst_during: 0.0,
        settled: 0.0,
        scatter: 0.0,
        cross: 0.0,
        translation: 0.0,
    };
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    while sim.time_s() < run_s - 1e-9 {
        sim.tick();
        let pose = sim.pose();
        r.peak = r.peak.max(pose[a].abs());
        if sim.time_s() <= ramp_s + 1.0 {
            let quasi_static = sim.wrench_true()[a] / k;
            r.worst_during = r.worst_during.max((pose[a] - quasi_static).abs());
        }
        for c in (3..6).filter(|c| *c != a) {
            r.cross = r.cross.max(pose[c].abs());
        }
        r.translation = r.translation.max(pose.fixed_rows::<3>(0).norm());
        if sim.time_s() > ramp_s + 2.0 {
            sum += pose[a];
            sum2 += pose[a] * pose[a];
            n += 1.0;
        }
    }
    r.settled = sum / n;
    r.scatter = (sum2 / n - r.settled * r.settled).max(0.0).sqrt();
    r
}

/// The case: 0.2 N m ramped in over 1 s about each rotational axis,
/// both ways, at the paper's 50 N m/rad (tau/K = 4 mrad, by hand) and with
/// the rotations rigid (5000 N m/rad, 0.04 mrad). The platform may lag or
/// lead tau(t)/K while the torque changes, never by more than the bounds
/// below, and settles to tau/K.
#[test]
fn a_torque_ramp_about_each_axis_stays_near_tau_over_k_throughout() {
    let s = Scenario::load("fig7").unwrap();
    for k in [50.0, 5000.0] {
        for axis in [Axis::Phi, Axis::Theta, Axis::Psi] {
            for tau in [0.2, -0.2] {
                let diag = [100.0, 100.0, 500.0, k, k, k];
                let r = torque_ramp(s.clone(), diag, axis, tau, 1.0, 13.0);
                let want = tau / k;
                eprintln!(
                    "{}: K {k} N m/rad, tau {tau:+} N m over 1 s: tau/K {:.3} mrad, peak {:.3} \
                     mrad, |rot - tau(t)/K| <= {:.3} mrad during the ramp, settled {:.3} mrad \
                     ({:+.2} %), scatter {:.3} mrad, cross {:.3} mrad, translation {:.3} mm",
                    axis.name(),
                    want * 1e3,
                    r.peak * 1e3,
                    r.worst_during * 1e3,
                    r.settled * 1e3,
                    100.0 * (r.settled / want - 1.0),
                    r.scatter * 1e3,
                    r.cross * 1e3,
                    r.translation * 1e3,
                );
                // The bounds: peak within 8 mrad (157 mrad about
                // yaw with the paper's per-link loop), within 5 % of tau/K
                // once settled at 50 N m/rad (at 5000 N m/rad within 0.1
                // mrad, a fraction of one 12-bit step), scatter under 0.3
                // mrad at 50 N m/rad (measured 0.28 mrad about yaw, where
                // one rod's 12-bit step is 0.18 mrad; 0.31 at 5000 N m/rad,
                // allowed 0.35).
                assert!(
                    r.peak < 8e-3,
                    "{}: peak {:.3} mrad",
                    axis.name(),
                    r.peak * 1e3
                );
                let settle_tol = if k < 100.0 { 0.05 * want.abs() } else { 1e-4 };
                assert!(
                    (r.settled - want).abs() < settle_tol,
                    "{}: settled {:.4} mrad for {:.4}",
                    axis.name(),
                    r.settled * 1e3,
                    want * 1e3
                );
                let scatter_tol = if k < 100.0 { 0.3e-3 } else { 0.35e-3 };
                assert!(
                    r.scatter < scatter_tol,
                    "{}: scatter {:.3} mrad",
                    axis.name(),
                    r.scatter * 1e3
                );
                // While the torque ramps in, the rotation leads tau(t)/K at
                // the onset and lags it at the end (the loop model's T_q^2
                // tau'' over the loop's own stiffness; study::stability):
                // measured up to 2.9 mrad about roll and pitch, 6.6 about
                // yaw.
                let during = if axis == Axis::Psi { 7.5e-3 } else { 4.0e-3 };
                assert!(
                    r.worst_during < during,
                    "{}: {:.3} mrad off tau(t)/K during the ramp",
                    axis.name(),
                    r.worst_during * 1e3
                );
                assert!(
                    r.cross < 1e-3,
                    "{}: cross {:.3} mrad",
                    axis.name(),
                    r.cross * 1e3
                );
            }
        }
    }
}

/// Why the paper's loop, one per link, cannot hold a torque: a rod's lever
/// about yaw is 11.3 mm/rad, so its 162 N/m position gain (k1 / (1 + k3) =
/// 101 N/m once f_c has settled) holds yaw with 6 x 101 x 0.0113^2 = 0.078
/// N m/rad, and the observer's 30 ms plus the force loop's 12.5 ms of lag at
/// the ramp's steepest 0.3 N m/s leave 0.013 N m against it: 0.16 rad.
#[test]
fn the_per_link_loop_lets_a_yaw_ramp_swing_the_platform() {
    let mut s = Scenario::load("fig7").unwrap();
    s.control = s.control.per_link();
    let diag = [100.0, 100.0, 500.0, 50.0, 50.0, 50.0];
    let r = torque_ramp(s, diag, Axis::Psi, 0.2, 1.0, 3.0);
    eprintln!("per-link loop: yaw peak {:.1} mrad", r.peak * 1e3);
    // Measured 157 mrad; the estimate above 163.
    assert!((0.13..0.19).contains(&r.peak), "{}", r.peak);
}

/// A K that couples x with pitch: pushing along x tilts the platform, and a
/// pitch torque moves it sideways, each as K^-1 w by hand:
/// K = [[100, 40], [40, 50]] (N/m, N/rad, N m/rad) has det 3400, so
/// f_x = 0.2 N gives x = 50 (0.2) / 3400 = 2.94 mm and theta = -40 (0.2) /
/// 3400 = -2.35 mrad; tau_theta = 0.1 N m gives x = -1.18 mm and theta =
/// 2.94 mrad. z: 1 N down on 500 N/m, 2 mm.
#[test]
fn a_translation_rotation_coupled_k_holds_k_inverse_w() {
    let mut k = Matrix6::from_diagonal(&[100.0, 100.0, 500.0, 50.0, 50.0, 50.0].into());
    k[(0, 4)] = 40.0;
    k[(4, 0)] = 40.0;
    let field = StiffnessField {
        base_si: k,
        bumps: Vec::new(),
    };
    let cases = [
        ([0.2, 0.0, -1.0], [0.0, 0.0, 0.0], [2.941e-3, -2.353e-3]),
        ([0.0, 0.0, -1.0], [0.0, 0.1, 0.0], [-1.176e-3, 2.941e-3]),
        ([0.2, 0.0, -1.0], [0.0, -0.1, 0.0], [4.118e-3, -5.294e-3]),
    ];
    let s = Scenario::load("fig7").unwrap();
    let g = &s.geometry;
    let step_rad = g.stroke_m / f64::from(1u32 << s.sensors.adc_bits) / g.platform_radius_m;
    for (force, torque, [x, theta]) in cases {
        let mut sim = held(field.clone(), force.into(), torque.into());
        let (pose, wrench) = settle(&mut sim, 8.0, 2.0);
        let model = model_displacement(&field, &pose, &wrench);
        eprintln!(
            "f {force:?} N, tau {torque:?} N m: x {:.3} mm (by hand {:.3}, K^-1 w {:.3}), \
             theta {:.3} mrad (by hand {:.3}, K^-1 w {:.3}), z {:.3} mm",
            pose[0] * 1e3,
            x * 1e3,
            model[0] * 1e3,
            pose[4] * 1e3,
            theta * 1e3,
            model[4] * 1e3,
            pose[2] * 1e3
        );
        // The hand values and the model agree (the true wrench is the
        // commanded one at rest).
        assert!((model[0] - x).abs() < 2e-5 && (model[4] - theta).abs() < 2e-5);
        assert!((pose[0] - x).abs() < 0.03 * x.abs() + 2e-5, "x {}", pose[0]);
        assert!(
            (pose[4] - theta).abs() < 0.03 * theta.abs() + step_rad,
            "theta {}",
            pose[4]
        );
        assert!((pose[2] + 2e-3).abs() < 0.03 * 2e-3, "z {}", pose[2]);
    }
}
