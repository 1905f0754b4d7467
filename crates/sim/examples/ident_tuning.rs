//! Where the identifier's settings were chosen: `fig7-mismatch` and six
//! tuning plants that are not in `plant_family` (the family is reported,
//! never tuned on). Prints each fitted parameter against the truth and the
//! experiment's errors with the nominal model, the identified model and,
//! for reference only, the true plant as the model.
//!
//! `cargo run --release -p compliance-sim --example ident_tuning -- [sign_hz=20] [regression_hz=8] [low_speed_mm_per_s=1] [stribeck_ratio=0] [margin=1.02] [speeds=slow|training|ls] [stiction=0,0.5]`

use compliance_sim::Scenario;
use compliance_sim::study::experiment::run;
use compliance_sim::study::identify::{FitSettings, SpeedChoice};
use compliance_sim::study::plant_family::{evaluate_with, tuning_plants};

fn main() {
    let mut s = FitSettings::default();
    for arg in std::env::args().skip(1) {
        let Some((k, v)) = arg.split_once('=') else {
            eprintln!("expected key=value, got {arg}");
            std::process::exit(2);
        };
        if k == "stiction" {
            // Fractions of the fitted stiction excess tried, e.g. 0,0.5.
            let f: Result<Vec<f64>, _> = v.split(',').map(str::parse::<f64>).collect();
            let Ok(f) = f else {
                eprintln!("stiction: comma-separated fractions, got {v}");
                std::process::exit(2);
            };
            s.stiction_fractions = Vec::leak(f);
            continue;
        }
        if k == "speeds" {
            s.friction_speeds_from = match v {
                "ls" => SpeedChoice::LeastSquares,
                "training" => SpeedChoice::Training,
                "slow" => SpeedChoice::Slow,
                _ => {
                    eprintln!("speeds: ls, training or slow, got {v}");
                    std::process::exit(2);
                }
            };
            continue;
        }
        let Ok(x) = v.parse::<f64>() else {
            eprintln!("not a number: {v}");
            std::process::exit(2);
        };
        match k {
            "sign_hz" => s.sign_cutoff_hz = x,
            "regression_hz" => s.regression_cutoff_hz = x,
            "low_speed_mm_per_s" => s.low_speed_exclusion_m_per_s = x * 1e-3,
            "stribeck_ratio" => s.stribeck_min_ratio = x,
            "margin" => s.simpler_law_margin = x,
            _ => {
                eprintln!("unknown setting {k}");
                std::process::exit(2);
            }
        }
    }
    println!("{s:?}");
    let base = Scenario::load("fig7-mismatch").expect("built-in scenario");
    for v in tuning_plants(&base) {
        let r = evaluate_with(&v, &s);
        let f = r.identification.fit;
        let p = r.truth;
        let mut oracle = v.scenario.clone();
        oracle.nominal = v.scenario.plant;
        let o = run(&oracle).metrics;
        println!(
            "{:<14} m {:.3}/{:.3} b {:.2}/{:.2} Fc {:.3}/{:.3} Fs {:.3}/{:.3} vs {:.3}/{:.3} vst {:.2}/{:.2} Tp {:.1}/{:.1} kp {:.2}/{:.2} kv {:.0}/{:.0} {:?}",
            v.name,
            f.mass_kg,
            p.mass_kg,
            f.viscous_n_s_per_m,
            p.viscous_n_s_per_m,
            f.coulomb_friction_n,
            p.coulomb_friction_n,
            f.static_friction_n,
            p.coulomb_friction_n + p.stiction_excess_n(),
            f.friction_velocity_scale_m_per_s * 1e3,
            p.friction_velocity_scale_m_per_s * 1e3,
            f.stribeck_velocity_m_per_s * 1e3,
            p.stribeck_velocity_m_per_s * 1e3,
            f.pressure_time_constant_s * 1e3,
            p.pressure_time_constant_s * 1e3,
            f.pressure_gain_pa_per_v * 1e-3,
            p.pressure_gain_pa_per_v * 1e-3,
            f.velocity_coefficient_pa_s_per_m * 1e-3,
            p.velocity_coefficient_pa_s_per_m * 1e-3,
            f.friction_law,
        );
        println!(
            "{:<14} force {:.3} -> {:.3} N (true model {:.3}), stiffness {:.2} -> {:.2} % (true model {:.2}), rod/valve kept {}/{} {:?}",
            "",
            r.before.force_rms_error_n,
            r.after.force_rms_error_n,
            o.force_rms_error_n,
            100.0 * r.before.stiffness_rms_rel_error,
            100.0 * r.after.stiffness_rms_rel_error,
            100.0 * o.stiffness_rms_rel_error,
            r.identification.rod_kept(),
            r.identification.valve_kept(),
            r.problems
        );
    }
}
