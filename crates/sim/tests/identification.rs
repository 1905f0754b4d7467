//! Identification from sensor data: fitted parameters against the truth on
//! plants the identifier was not tuned on, the held-out check, and that the
//! identifier sees nothing but the readings and commands.

use compliance_sim::Scenario;
use compliance_sim::experiment::run;
use compliance_sim::identify::{
    Excitation, FitSettings, FrictionLaw, check, fit_recording, identify, identify_checked, record,
};
use compliance_sim::plant_family::{Variant, evaluate, plant_family};
use compliance_sim::pneumatics::CylinderParams;

fn variant(name: &str) -> Variant {
    plant_family()
        .unwrap()
        .into_iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variant {name}"))
}

/// (name, fitted, true, allowed relative error).
type Row = (&'static str, f64, f64, f64);

fn check_rows(variant: &str, rows: &[Row]) {
    let mut failed = Vec::new();
    for &(name, got, truth, allowed) in rows {
        let off = got / truth - 1.0;
        eprintln!(
            "{variant} {name}: fitted {got:.5}, true {truth:.5} ({:+.1} %, allowed {:.0} %)",
            100.0 * off,
            100.0 * allowed
        );
        if !(off.abs() <= allowed) {
            failed.push(format!("{name}: fitted {got}, true {truth}"));
        }
    }
    assert!(failed.is_empty(), "{variant}: {failed:?}");
}

/// The rows every plant has, with the bands `bands` = (m, b, F_c, T_p, k_p, k_v).
fn common_rows(fit: &compliance_sim::identify::Identified, p: &CylinderParams, bands: [f64; 6]) -> Vec<Row> {
    vec![
        ("m", fit.mass_kg, p.mass_kg, bands[0]),
        ("b", fit.viscous_n_s_per_m, p.viscous_n_s_per_m, bands[1]),
        ("F_c", fit.coulomb_friction_n, p.coulomb_friction_n, bands[2]),
        ("T_p", fit.pressure_time_constant_s, p.pressure_time_constant_s, bands[3]),
        ("k_p", fit.pressure_gain_pa_per_v, p.pressure_gain_pa_per_v, bands[4]),
        (
            "k_v",
            fit.velocity_coefficient_pa_s_per_m,
            p.velocity_coefficient_pa_s_per_m,
            bands[5],
        ),
    ]
}
