//! The paper's experiments, measured: realised stiffness and force-estimate error.

use compliance_sim::Scenario;
use compliance_sim::study::experiment::run;

fn check(name: &str, peak: f64, valley: f64, stiffness_tol: f64, force_tol_n: f64) {
    let scenario = Scenario::load(name).expect("built-in loads");
    let started = std::time::Instant::now();
    let r = run(&scenario);
    let m = r.metrics;
    eprintln!("{name}: {m:?} in {:?}", started.elapsed());
    assert!(
        r.problems.is_empty(),
        "{name}: the monitor flags {:?}",
        r.problems
    );
    assert!(
        m.stiffness_rms_rel_error < stiffness_tol,
        "{name}: stiffness RMS error {}",
        m.stiffness_rms_rel_error
    );
    assert!(
        m.k_model_max > peak * 0.98,
        "{name}: peak {} not reached",
        m.k_model_max
    );
    assert!(
        m.k_model_min < valley * 1.02,
        "{name}: valley {} not reached",
        m.k_model_min
    );
    assert!(
        m.defined_fraction > 0.99,
        "{name}: defined {}",
        m.defined_fraction
    );
    assert!(
        m.force_rms_error_n < force_tol_n,
        "{name}: force error {}",
        m.force_rms_error_n
    );
}

// Measured (deterministic: no sensor noise, fixed seed): fig7 1.772 %
// stiffness RMS error and 0.0138 N force RMS error; fig8 2.308 % and 0.0147 N.
// Bounds: about a quarter over the stiffness value and 0.005 N over the force.
#[test]
fn fig7_realises_eq6_within_2_2_percent() {
    check("fig7", 1.5, 0.5, 0.022, 0.02);
}

#[test]
fn fig8_realises_eq7_within_2_7_percent() {
    check("fig8", 2.0, 0.5, 0.027, 0.02);
}

#[test]
fn mismatch_preset_gives_paper_sized_force_error() {
    let scenario = Scenario::load("fig7-mismatch").unwrap();
    let m = run(&scenario).metrics;
    eprintln!("fig7-mismatch: {m:?}");
    assert!(
        m.force_rms_error_n > 0.5 && m.force_rms_error_n < 2.0,
        "{m:?}"
    );
    assert!(m.force_axis_rms_error_n > 0.3, "{m:?}");
}

#[test]
fn same_scenario_and_seed_give_bit_identical_samples() {
    let mut s = Scenario::load("fig7").unwrap();
    s.duration_s = 20.0;
    s.sensors.position_noise_m = 2e-6;
    s.sensors.pressure_noise_pa = 50.0;
    let a = run(&s).samples;
    let b = run(&s).samples;
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        let bits = |s: &compliance_sim::Sample| {
            let mut v: Vec<u64> = vec![s.t_s.to_bits()];
            v.extend(
                s.pose
                    .iter()
                    .chain(&s.force_true_n)
                    .chain(&s.force_est_n)
                    .chain(&s.torque_true_n_m)
                    .chain(&s.torque_est_n_m)
                    .map(|f| f.to_bits()),
            );
            v.extend(
                [
                    s.k_model_n_per_mm,
                    s.k_realized_true_n_per_mm,
                    s.k_realized_est_n_per_mm,
                ]
                .map(f64::to_bits),
            );
            v
        };
        assert_eq!(bits(x), bits(y), "differs at t = {}", x.t_s);
    }
    // A different seed gives a different noise stream.
    s.seed += 1;
    let c = run(&s).samples;
    assert!(
        a.iter()
            .zip(&c)
            .any(|(x, y)| x.force_est_n != y.force_est_n)
    );
}

#[test]
fn streamed_runs_measure_what_kept_runs_do_and_thin_only_the_figure() {
    use compliance_sim::study::experiment::{MAX_PLOT_SAMPLES, run_streaming};
    let mut s = Scenario::load("fig7").expect("fig7");
    s.duration_s = 300.0; // 30 001 samples: the figure keeps every 2nd
    let kept = run(&s);
    let mut streamed_rows = 0usize;
    let mut last_t = -1.0;
    let streamed = run_streaming(&s, |x| {
        assert!(x.t_s > last_t, "samples in time order");
        last_t = x.t_s;
        streamed_rows += 1;
        Ok::<(), ()>(())
    })
    .expect("no sink error");
    assert_eq!(streamed_rows, kept.samples.len());
    // Compared as text: a figure with no sample to take it over is NaN
    // (fig7 never rotates the platform by 1 mrad), and NaN != NaN.
    assert_eq!(
        format!("{:?}", streamed.metrics),
        format!("{:?}", kept.metrics),
        "same bits either way"
    );
    assert_eq!(streamed.problems, kept.problems);
    assert!(streamed.plot.samples.len() <= MAX_PLOT_SAMPLES);
    assert_eq!(streamed.plot.samples.len(), kept.samples.len().div_ceil(2));
    assert_eq!(streamed.plot.samples[1].t_s, kept.samples[2].t_s);
    assert_eq!(streamed.plot.samples[1].pose, kept.samples[2].pose);
    // A sink error stops the run at once.
    let mut n = 0;
    let stopped = run_streaming(&s, |_| {
        n += 1;
        if n == 10 { Err("disk full") } else { Ok(()) }
    });
    assert_eq!(stopped.err(), Some("disk full"));
    assert_eq!(n, 10);
}

#[test]
fn fig7_sinks_by_hand_computed_eq6_depths() {
    // Independent of the field code: Eq. 6 K_z = 1.0 exp(-(x^2+y^2)/10) + 0.5
    // N/mm pressed with 2 N sinks the platform by z = -2/K_z. At y = 0:
    // K = 1.5 N/mm, z = -2/1.5 = -1.333 mm. At |y| = 3 mm: K = exp(-0.9) + 0.5
    // = 0.9066 N/mm, z = -2.206 mm. At |y| = 12 mm: K = 0.5 + exp(-14.4)
    // = 0.5 N/mm, z = -4.000 mm. Samples within 0.2 mm of each |y| after
    // t = 10 s (the press ramps in over 1 s; settle_s is 5 s), each against
    // the hand formula at its own x and y (the y = 3 mm flank is steep: 0.2 mm
    // of y there is 0.1 mm of z).
    let scenario = Scenario::load("fig7").unwrap();
    let home_z_mm = compliance_sim::Simulation::new(scenario.clone())
        .controller
        .home[2]
        * 1e3;
    let hand_z_mm =
        |x_mm: f64, y_mm: f64| -2.0 / ((-(x_mm * x_mm + y_mm * y_mm) / 10.0).exp() + 0.5);
    assert!((hand_z_mm(0.0, 0.0) + 1.3333).abs() < 1e-4);
    assert!((hand_z_mm(0.0, 3.0) + 2.2061).abs() < 1e-4);
    assert!((hand_z_mm(0.0, 12.0) + 4.0).abs() < 1e-4);
    let r = run(&scenario);
    let mut worst = [(0.0, 0.0f64, 0usize), (3.0, 0.0, 0), (12.0, 0.0, 0)];
    for s in r.samples.iter().filter(|s| s.t_s > 10.0) {
        let (x_mm, y_mm) = (s.pose[0] * 1e3, s.pose[1] * 1e3);
        let z_mm = s.pose[2] * 1e3 - home_z_mm;
        for (y, w, n) in worst.iter_mut() {
            if (y_mm.abs() - *y).abs() < 0.2 {
                *w = w.max((z_mm - hand_z_mm(x_mm, y_mm)).abs());
                *n += 1;
            }
        }
    }
    // Measured worst |z - hand z|: 0.0131 mm at y = 0 (96 samples, the
    // fastest pass, ~2 mm/s, but the ridge is flat there), 0.1145 mm at
    // |y| = 3 mm (198 samples; z changes at ~1.2 mm/s on the flank, so this is
    // consistent with the position loop lagging ~0.1 s), 0.0377 mm at
    // |y| = 12 mm (1050 samples, the turnarounds). Bounds: 0.02, 0.15 and
    // 0.05 mm. A bump of half the height moves z at y = 0 by 0.67 mm (10 % of the height: 0.08 mm); a width
    // of 2 x 10 mm^2 moves it at y = 3 mm by 0.45 mm.
    let bounds_mm = [0.02, 0.15, 0.05];
    for ((y, w, n), bound) in worst.into_iter().zip(bounds_mm) {
        eprintln!("|y| = {y} mm: {n} samples, worst |z - hand z| {w:.4} mm");
        assert!(n > 20, "|y| = {y} mm visited");
        assert!(
            w < bound,
            "|y| = {y} mm: {w:.4} mm off the hand value, over {bound} mm"
        );
    }
}

/// The filtered `l_r'` feed-forward (`control.reference_velocity_filter_ms`)
/// takes most of the lag out of fig7 and fig8: measured 1.77 -> 0.56 % and
/// 2.31 -> 1.34 % at 100 ms, with the force estimate unchanged (0.014 N).
#[test]
fn reference_feedforward_cuts_the_lag_of_fig7_and_fig8() {
    for (name, bound) in [("fig7", 0.008), ("fig8", 0.018)] {
        let paper = Scenario::load(name).unwrap();
        let mut ff = paper.clone();
        ff.control.reference_velocity_filter_s =
            compliance_sim::control::controller::REFERENCE_VELOCITY_FILTER_S;
        let (a, b) = (run(&paper), run(&ff));
        let (ea, eb) = (
            a.metrics.stiffness_rms_rel_error,
            b.metrics.stiffness_rms_rel_error,
        );
        eprintln!("{name}: stiffness {ea:.4} -> {eb:.4}");
        assert!(b.problems.is_empty(), "{name}: {:?}", b.problems);
        assert!(eb < bound && eb < 0.7 * ea, "{name}: {ea} -> {eb}");
        assert!(
            b.metrics.force_rms_error_n < 0.02,
            "{name}: {:?}",
            b.metrics
        );
    }
}
