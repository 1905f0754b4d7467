use compliance_sim::experiment::run;
use compliance_sim::Scenario;
fn main() {
    for name in std::env::args().skip(1) {
        let r = run(&Scenario::load(&name).unwrap());
        let m = r.metrics;
        println!("{name}: k_err {:.4} k_est_err {:.4} f_err {:.4} f_axis {:.4} range {:.3}..{:.3}", m.stiffness_rms_rel_error, m.stiffness_est_rms_rel_error, m.force_rms_error_n, m.force_axis_rms_error_n, m.k_model_min, m.k_model_max);
    }
}
