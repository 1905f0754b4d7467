//! Tests of loading scenarios: built-ins, every key's check, error messages.

use super::checks::suggest_unknown;
use super::*;

#[test]
fn built_ins_load() {
    for name in Scenario::built_in_names() {
        Scenario::load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// serde's message for each key of each built-in scenario with a few
/// typos (a character dropped, doubled, swapped with the next, replaced,
/// appended): `(key, typo, message)`.
fn typo_messages() -> Vec<(String, String, String)> {
    let typos = |k: &str| -> Vec<String> {
        let c: Vec<char> = k.chars().collect();
        let n = c.len();
        let s = |v: Vec<char>| v.into_iter().collect::<String>();
        let mut out = vec![
            s(c[..n - 1].to_vec()),
            s([&c[..1], &c[..]].concat()),
            format!("{k}x"),
        ];
        if n >= 2 {
            let mut w = c.clone();
            w.swap(n / 2 - 1, n / 2);
            out.push(s(w));
            let mut r = c.clone();
            r[n / 2] = 'q';
            out.push(s(r));
        }
        out
    };
    let mut found = Vec::new();
    for (_, text) in BUILT_INS {
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim();
            let key = if t.starts_with('#') || t.is_empty() {
                continue;
            } else if t.starts_with('[') {
                t.trim_matches(|c| c == '[' || c == ']').rsplit('.').next()
            } else {
                t.split('=').next().map(str::trim)
            };
            let Some(key) = key.filter(|k| !k.is_empty()) else {
                continue;
            };
            for typo in typos(key) {
                let edited: Vec<String> = lines
                    .iter()
                    .enumerate()
                    .map(|(j, l)| {
                        if j == i {
                            l.replacen(key, &typo, 1)
                        } else {
                            l.to_string()
                        }
                    })
                    .collect();
                if let Err(e) = toml::from_str::<ScenarioFile>(&edited.join("\n"))
                    && e.message().contains("unknown field")
                {
                    found.push((key.to_string(), typo, e.message().to_string()));
                }
            }
        }
    }
    found
}

/// Parses `text` and returns the suggestion for its unknown key.
fn suggestion_for(text: &str) -> Option<String> {
    let e = toml::from_str::<ScenarioFile>(text).expect_err(text);
    suggest_unknown(e.message())
}

#[test]
fn unknown_keys_get_the_key_they_are_a_typo_of() {
    // Checked before strsim replaced the hand-written Levenshtein
    // distance: both gave the same suggestion for all 884 typos.
    let messages = typo_messages();
    assert!(messages.len() > 800, "{} typos", messages.len());
    let wrong: Vec<String> = messages
        .iter()
        .filter(|(key, _, m)| suggest_unknown(m).as_deref() != Some(key.as_str()))
        .map(|(key, typo, m)| format!("{typo} ({key}): {:?}", suggest_unknown(m)))
        .collect();
    assert!(wrong.is_empty(), "{wrong:#?}");
}

#[test]
fn hand_picked_suggestions() {
    let fig7 = BUILT_INS[0].1;
    let cases = [
        ("mass_kg = 0.3", "mass_kgg = 0.3", Some("mass_kg")),
        ("mass_kg = 0.3", "mas_kg = 0.3", Some("mass_kg")),
        ("[sensors]", "[sensorz]", Some("sensors")),
        ("adc_bits = 12", "adcbits = 12", Some("adc_bits")),
        (
            "pressure_noise_pa = 0.0",
            "presure_noise_pa = 0.0",
            Some("pressure_noise_pa"),
        ),
        ("settle_s = 5.0", "setle_time_s = 5.0", Some("settle_s")),
        // x_, y_ and z_n_per_mm are all one edit away: the first wins.
        ("x_n_per_mm = 0.1", "q_n_per_mm = 0.1", Some("x_n_per_mm")),
        ("seed = 7", "random_seed = 7", None),
        ("mass_kg = 0.3", "weight = 0.3", None),
    ];
    for (old, new, expected) in cases {
        assert!(fig7.contains(old), "{old}");
        let text = fig7.replacen(old, new, 1);
        assert_eq!(suggestion_for(&text).as_deref(), expected, "{new}");
    }
}
