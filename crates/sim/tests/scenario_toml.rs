//! A scenario written back as TOML (`ScenarioFile::to_toml_string`, used by
//! the Python bindings' `Scenario.to_toml`) loads as the same scenario, and
//! every key it writes is one the loader reads.

use compliance_sim::Scenario;
use compliance_sim::scenario::{BUILT_INS, ScenarioFile};

#[test]
fn every_built_in_round_trips_through_its_full_toml() {
    for (name, text) in BUILT_INS {
        let original = Scenario::from_toml_str(text, name).unwrap();
        let file = ScenarioFile::from_toml_str(text, name).unwrap();
        let written = file.to_toml_string().unwrap();
        let again = Scenario::from_toml_str(&written, name)
            .unwrap_or_else(|e| panic!("{name}: written TOML does not load: {e}\n{written}"));
        assert_eq!(original, again, "{name}: round trip changed the scenario");
        assert_eq!(
            ScenarioFile::from_toml_str(&written, name).unwrap(),
            file,
            "{name}: round trip changed the file"
        );
    }
}

#[test]
fn written_keys_are_read_back() {
    // A value changed in the written text changes the scenario: the writer's
    // keys are the loader's keys, not a look-alike set.
    let file = ScenarioFile::from_toml_str(BUILT_INS[0].1, "fig7").unwrap();
    let written = file.to_toml_string().unwrap();
    assert!(written.contains("mass_kg = "), "{written}");
    let changed = written.replacen("duration_s = ", "duration_s = 1", 1);
    let s = Scenario::from_toml_str(&changed, "fig7").unwrap();
    assert_ne!(s.duration_s, Scenario::load("fig7").unwrap().duration_s);
}
