//! What the identifier records is what the controller knows: its readings
//! and its own valve commands, on the healthy device.

use compliance_sim::Scenario;
use compliance_sim::study::identify::{Excitation, record::record};

fn with_lines(name: &str, after: &str, lines: &str) -> Scenario {
    let text = compliance_sim::scenario::BUILT_INS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
        .replace(after, &format!("{after}{lines}\n"));
    Scenario::from_toml_str(&text, "test").unwrap()
}

/// A scenario's scripted faults are its experiment's: a valve limited to
/// 0.02 V from t = 0 leaves the identification's recording exactly as the
/// healthy scenario's (kept, the excitation would run on a broken valve).
#[test]
fn scripted_faults_stay_out_of_the_excitation() {
    let healthy = Scenario::load("fig7-mismatch").unwrap();
    let text = compliance_sim::scenario::BUILT_INS
        .iter()
        .find(|(n, _)| *n == "fig7-mismatch")
        .unwrap()
        .1
        .to_string()
        + "\n[[fault]]\nkind = \"valve_saturation\"\nleg = 2\nstart_s = 0.0\n";
    let faulty = Scenario::from_toml_str(&text, "test").unwrap();
    assert!(!faulty.faults.is_empty());
    let a = record(&healthy, Excitation::Training);
    let b = record(&faulty, Excitation::Training);
    assert_eq!(a.valve_v, b.valve_v);
    assert_eq!(a.p1_pa, b.p1_pa);
    assert_eq!(a.displacement_m, b.displacement_m);
}

/// The recorded command is the controller's own, placed on the period it is
/// in effect for: with the physical plant's one-sample computation delay
/// (known to the controller) the first command, which already holds the
/// weight, acts over the second period; the first has none. (The plant's
/// voltage after any limit or injected fault is never read:
/// `scripted_faults_stay_out_of_the_excitation`.)
#[test]
fn the_recorded_command_is_the_controllers_own_as_it_acts() {
    let s = with_lines("fig7", "valve_limit_v = 10.0\n", "model = \"physical\"");
    assert_eq!(s.computation_delay_samples, 1);
    let rec = record(&s, Excitation::Training);
    assert_eq!(rec.valve_v[0].amax(), 0.0, "{}", rec.valve_v[0]);
    assert!(rec.valve_v[1].amax() > 0.1, "{}", rec.valve_v[1]);
}
