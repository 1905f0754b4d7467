//! `compliance-display family FILE [--identified]`: every variant of a family
//! file (`docs/families/physical.toml`) on every motion, with the fault
//! detector's verdict; with `--identified`, each run again with the nominal
//! model the identifier fitted from that variant's readings. Prints one
//! Markdown table and a count; exits 3 when any run is not valid, a fault
//! was raised, or identification made a run worse.

mod faults;
mod parallel;

use std::path::Path;

use anyhow::Result;
use compliance_sim::study::experiment;
use compliance_sim::study::family_file::{Family, FamilyRun};
use compliance_sim::study::identify;

use super::experiment::InvalidRun;
use parallel::par_map;

/// What one run of the family gave.
struct Row {
    variant: String,
    motion: String,
    stiffness_pct: f64,
    force_n: f64,
    /// The first fault detected (name and time), if any.
    fault: Option<String>,
    /// The run monitor's problems, described.
    problems: Vec<String>,
    /// With `--identified`: what identification gave.
    identified: Option<Identified>,
}

/// The identified run of a variant.
enum Identified {
    /// The fit was refused as not physical.
    Refused(String),
    /// The run with the identified model.
    Ran {
        stiffness_pct: f64,
        force_n: f64,
        kept: &'static str,
        problems: Vec<String>,
    },
}

/// `(stiffness %, force N, first fault, problems)` of a scenario's run.
fn measure(s: &compliance_sim::Scenario) -> (f64, f64, Option<String>, Vec<String>) {
    let run = experiment::run(s);
    let fault = run.samples.iter().find_map(|x| {
        x.fault_detected
            .as_ref()
            .map(|f| format!("{} at {:.2} s", f.code(), x.t_s))
    });
    let problems = run.problems.iter().map(|p| p.to_string()).collect();
    (
        run.metrics.stiffness_rms_rel_error * 100.0,
        run.metrics.force_rms_error_n,
        fault,
        problems,
    )
}

fn evaluate(r: &FamilyRun, identified: bool) -> Row {
    let (stiffness_pct, force_n, fault, problems) = measure(&r.scenario);
    let identified = identified.then(|| {
        let mut ident = identify::identify_checked(&r.scenario);
        if let Some(why) = &ident.non_physical {
            return Identified::Refused(why.clone());
        }
        identify::accept::accept_closed_loop(&r.scenario, &mut ident);
        let kept = match (ident.rod_kept(), ident.valve_kept()) {
            (true, true) => "rod, valve",
            (true, false) => "rod",
            (false, true) => "valve",
            (false, false) => "none",
        };
        let mut s = r.scenario.clone();
        s.nominal = ident.model(&s.nominal);
        let (stiffness_pct, force_n, _, problems) = measure(&s);
        Identified::Ran {
            stiffness_pct,
            force_n,
            kept,
            problems,
        }
    });
    Row {
        variant: r.variant.clone(),
        motion: r.motion.clone(),
        stiffness_pct,
        force_n,
        fault,
        problems,
        identified,
    }
}

/// A number for the table (never NaN).
fn num(v: f64, decimals: usize, unit: &str) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}{unit}")
    } else {
        "- (undefined)".into()
    }
}

/// Whether identification made the run worse than the nominal model: its
/// stiffness error up by more than 0.5 percentage points or its force
/// estimate by more than 0.02 N (issue 14's tolerances), or a valid run
/// turned invalid.
fn made_worse(row: &Row) -> bool {
    match &row.identified {
        Some(Identified::Ran {
            stiffness_pct,
            force_n,
            problems,
            ..
        }) => {
            !(stiffness_pct.is_finite() && force_n.is_finite())
                || *stiffness_pct > row.stiffness_pct + 0.5
                || *force_n > row.force_n + 0.02
                || (row.problems.is_empty() && !problems.is_empty())
        }
        _ => false,
    }
}

/// Runs every member of the family at `path` and prints the table.
pub fn run(path: &Path, identified: bool, faults: bool) -> Result<()> {
    let family = Family::load(path)?;
    let count = |f: fn(&FamilyRun) -> &String| {
        family
            .runs
            .iter()
            .map(f)
            .collect::<std::collections::BTreeSet<_>>()
            .len()
    };
    println!(
        "family {}: {} runs ({} variants on {} motions), fault detector as each scenario says",
        family.name,
        family.runs.len(),
        count(|r| &r.variant),
        count(|r| &r.motion)
    );
    if faults {
        return faults::run(&family);
    }
    let rows = par_map(&family, |r| evaluate(r, identified));
    print_table(&rows, identified);
    let invalid: Vec<&Row> = rows
        .iter()
        .filter(|r| r.fault.is_some() || !r.problems.is_empty())
        .collect();
    let worse: Vec<&Row> = rows.iter().filter(|r| made_worse(r)).collect();
    println!(
        "{} of {} runs valid with no fault raised{}",
        rows.len() - invalid.len(),
        rows.len(),
        if identified {
            format!(
                "; identification made {} of {} runs worse",
                worse.len(),
                rows.len()
            )
        } else {
            String::new()
        }
    );
    if invalid.is_empty() && worse.is_empty() {
        return Ok(());
    }
    let mut problems: Vec<String> = invalid
        .iter()
        .map(|r| {
            let mut what = r.problems.clone();
            what.extend(r.fault.iter().map(|f| format!("fault {f}")));
            format!("{} on {}: {}", r.variant, r.motion, what.join(", "))
        })
        .collect();
    problems.extend(worse.iter().map(|r| {
        format!(
            "{} on {}: identification made it worse",
            r.variant, r.motion
        )
    }));
    Err(InvalidRun {
        scenario: family.name,
        problems,
    }
    .into())
}

fn print_table(rows: &[Row], identified: bool) {
    if identified {
        println!(
            "| variant | motion | stiffness RMS | force RMS | verdict | identified: kept | stiffness RMS | force RMS |"
        );
        println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    } else {
        println!("| variant | motion | stiffness RMS | force RMS | verdict |");
        println!("| --- | --- | --- | --- | --- |");
    }
    for r in rows {
        let verdict = match (&r.fault, r.problems.is_empty()) {
            (None, true) => "valid".to_string(),
            (f, _) => {
                let mut v = r.problems.clone();
                v.extend(f.iter().map(|f| format!("fault {f}")));
                format!("**NOT VALID**: {}", v.join("; "))
            }
        };
        let mut line = format!(
            "| {} | {} | {} | {} | {} |",
            r.variant,
            r.motion,
            num(r.stiffness_pct, 2, " %"),
            num(r.force_n, 4, " N"),
            verdict
        );
        match &r.identified {
            Some(Identified::Refused(why)) => line.push_str(&format!(" refused ({why}) | - | - |")),
            Some(Identified::Ran {
                stiffness_pct,
                force_n,
                kept,
                problems,
            }) => {
                let flag = if problems.is_empty() {
                    ""
                } else {
                    " (NOT VALID)"
                };
                let worse = if made_worse(r) { " **worse**" } else { "" };
                line.push_str(&format!(
                    " {kept} | {}{flag}{worse} | {} |",
                    num(*stiffness_pct, 2, " %"),
                    num(*force_n, 4, " N")
                ));
            }
            None => {}
        }
        println!("{line}");
    }
}
