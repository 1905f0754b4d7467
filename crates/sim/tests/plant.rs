//! The plant as the simulation runs it (`plant::step`), not the helpers
//! beside it: with the rods held, 1 V on every valve drives the chamber
//! pressures to +/- k_p * 1 V with the time constant T_p (Eq. 3).

use compliance_sim::device::plant::{PlantState, PlatformInertia, step};
use compliance_sim::{Hand, Links, Scenario, Simulation};

/// The fig7 scenario and its geometry.
fn fig7() -> (Scenario, compliance_sim::device::kinematics::Geometry) {
    let scenario = Scenario::load("fig7").unwrap();
    let geometry = Simulation::new(scenario.clone()).geometry.clone();
    (scenario, geometry)
}

/// Rods held: the scenario's cylinder and a platform, both of a million
/// kilograms, so they barely move.
fn held_rods(
    scenario: &Scenario,
) -> (
    compliance_sim::device::pneumatics::CylinderParams,
    PlatformInertia,
) {
    let mut cylinder = scenario.plant;
    cylinder.mass_kg = 1e6;
    let platform = PlatformInertia {
        mass_kg: 1e6,
        inertia_kg_m2: 1e6,
    };
    (cylinder, platform)
}

#[test]
fn one_volt_with_the_rods_held_gives_k_p() {
    let (scenario, geometry) = fig7();
    let (cylinder, platform) = held_rods(&scenario);
    let mut state = PlantState::rest();
    let u = Links::from_element(1.0);
    let no_push = |_: f64, _: &Hand, _: &Hand| Hand::zeros();
    let t_p = cylinder.pressure_time_constant_s;
    let k_p = cylinder.pressure_gain_pa_per_v;
    // One time constant: 1 - 1/e of the way (40 kPa/V -> 25.28 kPa).
    step(
        &geometry, &cylinder, &platform, &mut state, &u, 1.0, 0.0, t_p, 10, &no_push,
    );
    let one_tau = k_p * (1.0 - (-1.0f64).exp());
    for i in 0..6 {
        assert!(
            (state.p1_pa[i] - one_tau).abs() < 1e-3 * k_p,
            "leg {i}: p1 {} Pa after T_p, expected {one_tau}",
            state.p1_pa[i]
        );
        assert!(
            (state.p2_pa[i] + one_tau).abs() < 1e-3 * k_p,
            "leg {i}: p2 {}",
            state.p2_pa[i]
        );
    }
    // Ten time constants: k_p itself, and the rods did not move.
    step(
        &geometry,
        &cylinder,
        &platform,
        &mut state,
        &u,
        1.0,
        t_p,
        9.0 * t_p,
        90,
        &no_push,
    );
    for i in 0..6 {
        assert!(
            (state.p1_pa[i] - k_p).abs() < 1e-3 * k_p,
            "leg {i}: p1 {}",
            state.p1_pa[i]
        );
        assert!(
            (state.p2_pa[i] + k_p).abs() < 1e-3 * k_p,
            "leg {i}: p2 {}",
            state.p2_pa[i]
        );
    }
    assert!(
        state.pose.norm() < 1e-6,
        "the held rods moved: {:?}",
        state.pose
    );
    // Three quarters of the supply scale the drive by 0.75 (headroom above
    // the 200 kPa operating point stays 100 kPa: no clamping).
    let mut half = PlantState::rest();
    step(
        &geometry,
        &cylinder,
        &platform,
        &mut half,
        &u,
        0.75,
        0.0,
        10.0 * t_p,
        100,
        &no_push,
    );
    assert!(
        (half.p1_pa[0] - 0.75 * k_p).abs() < 1e-3 * k_p,
        "{}",
        half.p1_pa[0]
    );
}

/// A non-finite substep (here a NaN wrench from the operator side) is
/// discarded and counted; the state stays finite and at rest.
#[test]
fn a_non_finite_substep_never_enters_the_state() {
    let (scenario, geometry) = fig7();
    let mut state = PlantState::rest();
    let nan_push = |_: f64, _: &Hand, _: &Hand| Hand::from_element(f64::NAN);
    let report = step(
        &geometry,
        &scenario.plant,
        &PlatformInertia::default(),
        &mut state,
        &Links::zeros(),
        1.0,
        0.0,
        0.01,
        10,
        &nan_push,
    );
    assert_eq!(report.numerical_resets, 10);
    let all = state
        .pose
        .iter()
        .chain(state.velocity.iter())
        .chain(state.p1_pa.iter())
        .chain(state.p2_pa.iter());
    assert!(all.clone().all(|v| v.is_finite()), "{state:?}");
    assert!(state.velocity.iter().all(|v| *v == 0.0));
    // A healthy step counts none.
    let no_push = |_: f64, _: &Hand, _: &Hand| Hand::zeros();
    let mut state = PlantState::rest();
    let report = step(
        &geometry,
        &scenario.plant,
        &PlatformInertia::default(),
        &mut state,
        &Links::from_element(0.5),
        1.0,
        0.0,
        0.01,
        10,
        &no_push,
    );
    assert_eq!(report.numerical_resets, 0);
}

/// Runs the plant with no valve drive under a constant vertical push (N)
/// until it settles, and returns the final state.
fn settle_under_vertical_force(
    f_z_n: f64,
) -> (compliance_sim::device::kinematics::Geometry, PlantState) {
    let (_, geometry) = fig7();
    let push = move |_: f64, _: &Hand, _: &Hand| Hand::new(0.0, 0.0, f_z_n, 0.0, 0.0, 0.0);
    let state = run_pushed(&geometry, &push, 400);
    (geometry, state)
}

/// A steady push drives every rod into its end-stop cushion (1 mm inside
/// the stroke end), where the cushion's spring alone holds the push:
/// each rod sits `f / k_stop` deep, with `f = -J^-T w` the link load, and
/// the step reports the end stop. Both ends, pushed down and pulled up.
#[test]
fn the_end_stop_cushion_holds_a_steady_push_by_its_spring() {
    use compliance_sim::device::plant::{STOP_CUSHION_M, STOP_STIFFNESS_N_PER_M, link_loads};
    for f_z_n in [-20.0, 20.0] {
        let (geometry, state) = settle_under_vertical_force(f_z_n);
        assert!(
            state.velocity.amax() < 1e-6,
            "not settled: {:?}",
            state.velocity
        );
        let w = Hand::new(0.0, 0.0, f_z_n, 0.0, 0.0, 0.0);
        let loads = link_loads(&geometry, &state.pose, &w).unwrap();
        let l = geometry.inverse_unchecked(&state.pose);
        for i in 0..6 {
            // The cushion's spring force on the rod is -loads (it balances
            // the push); its depth below the cushion edge follows.
            let (edge, want) = if f_z_n < 0.0 {
                let edge = geometry.stroke_min_m + STOP_CUSHION_M;
                (edge, edge - loads[i] / STOP_STIFFNESS_N_PER_M)
            } else {
                let edge = geometry.stroke_max_m - STOP_CUSHION_M;
                (edge, edge - loads[i] / STOP_STIFFNESS_N_PER_M)
            };
            let depth_um = (l[i] - edge).abs() * 1e6;
            assert!(
                depth_um > 20.0,
                "leg {i}: only {depth_um} um into the cushion"
            );
            assert!(
                (l[i] - want).abs() < 1e-7,
                "f_z {f_z_n} N, leg {i}: l {} mm, want {} mm (load {} N)",
                l[i] * 1e3,
                want * 1e3,
                loads[i]
            );
        }
        // The pressures decay back to zero once the rods stop (Eq. 3).
        assert!(state.p1_pa.amax() < 1.0 && state.p2_pa.amax() < 1.0);
    }
}

/// The spherical joints bind beyond `JOINT_LIMIT_RAD`: with the rods free
/// (no valve drive), a steady torque about any rotation axis turns the
/// platform until the binding spring holds it, at `limit + tau / k_joint`.
#[test]
fn the_joints_bind_beyond_their_limit_with_their_stiffness() {
    use compliance_sim::device::plant::{JOINT_LIMIT_RAD, JOINT_LIMIT_STIFFNESS_N_M_PER_RAD};
    let (_, geometry) = fig7();
    for axis in 3..6 {
        for tau_n_m in [0.6, -0.6] {
            let push = move |_: f64, _: &Hand, _: &Hand| {
                let mut w = Hand::zeros();
                w[axis] = tau_n_m;
                w
            };
            let state = run_pushed(&geometry, &push, 600);
            let want =
                tau_n_m.signum() * JOINT_LIMIT_RAD + tau_n_m / JOINT_LIMIT_STIFFNESS_N_M_PER_RAD;
            assert!(
                state.velocity.amax() < 1e-6,
                "axis {axis}: not settled {:?}",
                state.velocity
            );
            assert!(
                (state.pose[axis] - want).abs() < 1e-6,
                "axis {axis}, torque {tau_n_m} N m: {} rad, want {want}",
                state.pose[axis]
            );
        }
    }
}

/// The chamber pressures stay inside `[0, p_s * supply scale]` absolute:
/// a 10 V command saturates them at the (reduced) supply and at vacuum.
#[test]
fn a_saturating_command_clamps_the_pressures_at_the_supply_and_at_vacuum() {
    let (scenario, geometry) = fig7();
    let (cylinder, platform) = held_rods(&scenario);
    let no_push = |_: f64, _: &Hand, _: &Hand| Hand::zeros();
    let p0 = cylinder.operating_pressure_pa;
    for (scale, u_v) in [(1.0, 10.0), (0.6, 10.0), (0.6, -10.0)] {
        let mut state = PlantState::rest();
        let t_p = cylinder.pressure_time_constant_s;
        step(
            &geometry,
            &cylinder,
            &platform,
            &mut state,
            &Links::from_element(u_v),
            scale,
            0.0,
            10.0 * t_p,
            100,
            &no_push,
        );
        let top = cylinder.supply_pressure_pa * scale - p0;
        let (want_p1, want_p2) = if u_v > 0.0 { (top, -p0) } else { (-p0, top) };
        for i in 0..6 {
            assert!(
                (state.p1_pa[i] - want_p1).abs() < 1e-6 && (state.p2_pa[i] - want_p2).abs() < 1e-6,
                "supply x{scale}, {u_v} V, leg {i}: p1 {} p2 {} Pa, want {want_p1} {want_p2}",
                state.p1_pa[i],
                state.p2_pa[i]
            );
        }
    }
}

/// A plant whose mass matrix is not positive definite (no mass anywhere)
/// cannot be integrated: the period is refused, counted, and the state is
/// left as it was.
#[test]
fn a_plant_without_mass_refuses_the_period_and_counts_it() {
    let (scenario, geometry) = fig7();
    let mut cylinder = scenario.plant;
    cylinder.mass_kg = 0.0;
    let platform = PlatformInertia {
        mass_kg: 0.0,
        inertia_kg_m2: 0.0,
    };
    let mut state = PlantState::rest();
    state.p1_pa = Links::from_element(1e3);
    let before = state;
    let push = |_: f64, _: &Hand, _: &Hand| Hand::new(0.0, 0.0, -1.0, 0.0, 0.0, 0.0);
    let r = step(
        &geometry,
        &cylinder,
        &platform,
        &mut state,
        &Links::from_element(1.0),
        1.0,
        0.0,
        0.01,
        10,
        &push,
    );
    assert_eq!(r.numerical_resets, 1);
    assert_eq!(r.integrated_s, 0.0, "nothing was integrated");
    assert_eq!(state, before);
}

/// Runs `geometry`'s plant with no valve drive under a constant wrench for
/// `periods` control periods and returns the final state.
fn run_pushed(
    geometry: &compliance_sim::device::kinematics::Geometry,
    push: &dyn Fn(f64, &Hand, &Hand) -> Hand,
    periods: u32,
) -> PlantState {
    let scenario = Scenario::load("fig7").unwrap();
    let mut state = PlantState::rest();
    for k in 0..periods {
        let r = step(
            geometry,
            &scenario.plant,
            &PlatformInertia::default(),
            &mut state,
            &Links::zeros(),
            1.0,
            0.01 * k as f64,
            0.01,
            20,
            push,
        );
        assert_eq!(r.numerical_resets, 0, "period {k}");
    }
    state
}

/// Steps fig7's plant from rest for `periods` periods of 10 ms with every
/// valve at `u_v` under `wrench`, in `substeps` substeps: the final state
/// and each period's report.
fn run_periods(
    wrench: &dyn Fn(f64, &Hand, &Hand) -> Hand,
    u_v: f64,
    periods: u32,
    substeps: u32,
) -> (PlantState, Vec<compliance_sim::device::plant::StepReport>) {
    let (scenario, geometry) = fig7();
    let mut state = PlantState::rest();
    let reports = (0..periods)
        .map(|k| {
            step(
                &geometry,
                &scenario.plant,
                &PlatformInertia::default(),
                &mut state,
                &Links::from_element(u_v),
                1.0,
                0.01 * k as f64,
                0.01,
                substeps,
                wrench,
            )
        })
        .collect();
    (state, reports)
}

/// A push far beyond what the 1 mm cushion can hold (600 N against about
/// 50 N per rod) ends on the hard stops: every rod a nanometre inside its
/// stroke end, at rest, never outside, at both ends.
#[test]
fn a_push_beyond_the_cushion_ends_on_the_hard_stops() {
    let (_, geometry) = fig7();
    for f_z_n in [-600.0, 600.0] {
        let push = move |_: f64, _: &Hand, _: &Hand| Hand::new(0.0, 0.0, f_z_n, 0.0, 0.0, 0.0);
        let state = run_pushed(&geometry, &push, 100);
        let l = geometry.inverse_unchecked(&state.pose);
        for i in 0..6 {
            let (end, inside) = if f_z_n < 0.0 {
                (geometry.stroke_min_m, l[i] - geometry.stroke_min_m)
            } else {
                (geometry.stroke_max_m, geometry.stroke_max_m - l[i])
            };
            assert!(
                (0.0..2e-8).contains(&inside),
                "f_z {f_z_n} N, leg {i}: {} mm, end {} mm",
                l[i] * 1e3,
                end * 1e3
            );
        }
        assert!(
            (geometry.jacobian(&state.pose) * state.velocity).amax() < 1e-6,
            "rods still moving: {:?}",
            state.velocity
        );
    }
}

/// A push that moves the platform a little over the re-linearisation
/// distance within one period re-linearises once and then takes exactly ten
/// tenth-steps before the regular steps resume.
#[test]
fn a_moderate_push_takes_ten_fine_steps_per_relinearisation() {
    // Measured: a 10 N downward push re-linearises 1-3 times in each of its
    // first 20 periods, always with ten fine steps each.
    let push = |_: f64, _: &Hand, _: &Hand| Hand::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0);
    let (_, reports) = run_periods(&push, 0.0, 20, 10);
    let mut total = 0;
    for (k, r) in reports.iter().enumerate() {
        assert_eq!(
            r.fine_substeps,
            10 * r.relinearisations,
            "period {k}: {r:?}"
        );
        assert!(r.relinearisations < 5, "period {k}: {r:?}");
        total += r.relinearisations;
    }
    assert!(total >= 10, "{total} re-linearisations");
}

/// A re-linearisation during the fine steps cuts their run short and leaves
/// the regular steps off the period's grid: the last one is trimmed so the
/// period still ends on time. (A 42 N push, 30 % of it sideways, does this
/// in its ninth period, found by a search over 10-80 N.)
#[test]
fn a_period_with_a_cut_fine_run_still_ends_on_time() {
    let push = |_: f64, _: &Hand, _: &Hand| Hand::new(12.6, 0.0, -42.0, 0.0, 0.0, 0.0);
    let (_, reports) = run_periods(&push, 0.0, 10, 10);
    let mut cut = 0;
    for (k, r) in reports.iter().enumerate() {
        if !r.fine_substeps.is_multiple_of(10) && r.fine_substeps < 90 {
            cut += 1;
        }
        assert!((r.integrated_s - 0.01).abs() < 1e-12, "period {k}: {r:?}");
    }
    assert!(
        cut >= 1,
        "no period had a cut fine run followed by regular steps"
    );
}

/// A violent twist (0.05 N m about z for 10 ms) turns the platform by tens of
/// milliradians with little translation: the rotation alone must trigger the
/// re-linearisation, and 10 substeps agree with 1000 to 1 %.
#[test]
fn a_violent_twist_relinearises_on_the_rotation_alone() {
    let twist = |t: f64, _: &Hand, _: &Hand| {
        let m = if t < 0.01 { 0.05 } else { 0.0 };
        Hand::new(0.0, 0.0, 0.0, 0.0, 0.0, m)
    };
    let run = |substeps: u32| {
        let (state, reports) = run_periods(&twist, 0.0, 3, substeps);
        (
            state,
            reports.iter().map(|r| r.relinearisations).sum::<u32>(),
        )
    };
    let ((coarse, relinearised), (fine, _)) = (run(10), run(1000));
    let turn = fine.pose[5].abs();
    let shift = fine.pose.fixed_rows::<3>(0).amax();
    eprintln!(
        "turn {:.1} mrad, shift {:.3} mm, {relinearised} re-linearisations",
        turn * 1e3,
        shift * 1e3
    );
    assert!(
        turn > 5e-3 && shift < 2e-4,
        "turn {turn} rad, shift {shift} m"
    );
    assert!(relinearised >= 1);
    assert!((coarse.pose[5] - fine.pose[5]).abs() < 0.01 * turn);
}

/// A violent push moves the platform millimetres within one period; the
/// plant then re-linearises and takes finer steps. Integrated with the
/// simulation's 10 substeps it must agree with 1000 substeps (where the
/// refinement barely matters) to 1 % of the distance travelled.
#[test]
fn a_violent_push_is_integrated_as_accurately_as_with_fine_steps() {
    let push = |t: f64, _: &Hand, _: &Hand| {
        let f = if t < 0.01 { 60.0 } else { 0.0 };
        Hand::new(0.6 * f, -0.3 * f, -f, 0.0, 0.0, 0.0)
    };
    let run = |substeps: u32| {
        let (state, reports) = run_periods(&push, 0.3, 4, substeps);
        for (k, r) in reports.iter().enumerate() {
            // Fine steps cut short by another re-linearisation leave the
            // regular steps off the grid: the last one is trimmed to the
            // period's end.
            assert!((r.integrated_s - 0.01).abs() < 1e-12, "period {k}: {r:?}");
        }
        let relinearised: u32 = reports.iter().map(|r| r.relinearisations).sum();
        let fine_steps: u32 = reports.iter().map(|r| r.fine_substeps).sum();
        (state, relinearised, fine_steps)
    };
    let ((coarse, relinearised, fine_steps), (fine, ..)) = (run(10), run(1000));
    // The refinement fires, and costs at most ten tenth-steps each time.
    eprintln!("{relinearised} re-linearisations, {fine_steps} fine substeps");
    assert!(
        relinearised >= 1 && fine_steps >= 10,
        "{relinearised} {fine_steps}"
    );
    assert!(
        fine_steps <= 10 * relinearised,
        "{relinearised} {fine_steps}"
    );
    let travel = fine.pose.fixed_rows::<3>(0).norm();
    assert!(travel > 2e-3, "the push moved the platform only {travel} m");
    let err = (coarse.pose - fine.pose).fixed_rows::<3>(0).norm();
    assert!(
        err < 0.01 * travel,
        "10 substeps off by {:.1} um over {:.2} mm",
        err * 1e6,
        travel * 1e3
    );
}
