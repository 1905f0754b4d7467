//! The paper's experiments, measured: realised stiffness and force-estimate error.

use compliance_sim::Scenario;
use compliance_sim::experiment::run;

fn check(name: &str, peak: f64, valley: f64, force_tol_n: f64) {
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
        m.stiffness_rms_rel_error < 0.05,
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

#[test]
fn fig7_realises_eq6_within_5_percent() {
    check("fig7", 1.5, 0.5, 0.05);
}

#[test]
fn fig8_realises_eq7_within_5_percent() {
    check("fig8", 2.0, 0.5, 0.05);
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
    use compliance_sim::experiment::{MAX_PLOT_SAMPLES, run_streaming};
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
    assert_eq!(streamed.metrics, kept.metrics, "same bits either way");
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
