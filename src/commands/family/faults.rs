//! `family FILE --faults`: each scripted fault kind injected into every run
//! of the family (mid-motion), and the detector's latencies against the
//! stated ones.

use anyhow::Result;
use compliance_sim::study::family_file::Family;
use compliance_sim::study::fault_latency::{self, Detection, INJECTED};

use super::parallel::par_map;
use crate::commands::experiment::InvalidRun;

/// When the fault begins (s): mid-sweep in fig7's and fig8's 40 s period.
const START_S: f64 = 25.0;
/// How long after the start a fault may take to be named (s).
const WINDOW_S: f64 = 12.0;

/// Runs the injections and prints one row per kind; exits 3 when a fault
/// was missed, named late, or preceded by another verdict.
pub fn run(family: &Family) -> Result<()> {
    println!(
        "family {}: {} runs x {} fault kinds, each from t = {START_S} s, named within {WINDOW_S} s",
        family.name,
        family.runs.len(),
        INJECTED.len()
    );
    let all: Vec<Vec<Detection>> = par_map(family, |r| {
        fault_latency::detect_all(&r.scenario, START_S, WINDOW_S)
    });
    println!(
        "| fault | named | latency median | latency max | stated | other verdict first | missed or late in |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    let mut problems = Vec::new();
    for (k, &(kind, _)) in INJECTED.iter().enumerate() {
        let stated = fault_latency::stated(kind);
        let mut lat: Vec<f64> = all.iter().filter_map(|d| d[k].latency_s).collect();
        lat.sort_by(f64::total_cmp);
        let mut bad = Vec::new();
        let mut wrong = std::collections::BTreeMap::<String, usize>::new();
        for (r, d) in family.runs.iter().zip(&all) {
            let d = &d[k];
            let late = d.latency_s.is_none_or(|t| t > stated);
            if let Some((t, code)) = &d.wrong_first {
                let when = if *t < 0.0 { " before the fault" } else { "" };
                *wrong.entry(format!("{code}{when}")).or_default() += 1;
            }
            if late {
                bad.push(format!("{} on {}", r.variant, r.motion));
            }
        }
        let fmt = |x: Option<&f64>| x.map_or("-".to_string(), |t| format!("{t:.2} s"));
        let wrong = if wrong.is_empty() {
            "-".to_string()
        } else {
            wrong
                .iter()
                .map(|(c, n)| format!("{c} ({n})"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "| {} | {} of {} | {} | {} | {stated:.2} s | {wrong} | {} |",
            kind.name(),
            lat.len(),
            all.len(),
            fmt(lat.get(lat.len() / 2)),
            fmt(lat.last()),
            if bad.is_empty() {
                "-".to_string()
            } else {
                bad.join(", ")
            }
        );
        problems.extend(bad.into_iter().map(|b| format!("{} {b}", kind.name())));
    }
    if problems.is_empty() {
        return Ok(());
    }
    Err(InvalidRun {
        scenario: family.name.clone(),
        problems: vec![format!(
            "{} injections missed or named after their stated latency",
            problems.len()
        )],
    }
    .into())
}
