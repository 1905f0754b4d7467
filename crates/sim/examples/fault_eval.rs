//! Evaluation of the fault detector on plants it was not tuned on.
//!
//! For every plant of a set (`family`: the nine `plant_family` variants, the
//! set that is reported; `tuning`: `fig7-mismatch` and the six tuning
//! plants, the set the detector's settings are chosen on) and every model
//! the controller may hold (the nominal model, the model `identify` finds,
//! the true cylinder), runs fig7's, fig8's and explore's motion and prints
//! the first fault the controller reports (or none). Then, with the nominal
//! model on fig7's motion, injects each scripted fault kind at 10 s and
//! prints the latency until the controller reports it (and the first wrong
//! fault, if one came first). `builtins` runs the built-in scenarios as
//! they are (and fig7-mismatch with its identified model).
//!
//! `cargo run --release -p compliance-sim --example fault_eval -- [set=family|tuning] [what=healthy,latency,builtins] [threads=2] [motions=fig7,fig8,explore] [models=nominal,identified,true] [latency_motion=fig7] [latency_models=nominal] [feedforward=off|on]`

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use compliance_sim::device::pneumatics::CylinderParams;
use compliance_sim::study::fault_latency::{INJECTED, expected_code};
use compliance_sim::study::plant_family::{Variant, plant_family, tuning_plants};
use compliance_sim::world::fault_script::{FaultKind, ScriptedFault};
use compliance_sim::{Reaction, Scenario, Simulation, study::identify};

/// When the injected faults begin (s): fig7 is mid-sweep there.
const START_S: f64 = 10.0;
/// Longest wait for a detection after the fault begins (s).
const LIMIT_S: f64 = 30.0;

/// The first fault the controller reported in a run.
#[derive(Debug, Clone)]
struct First {
    t_s: f64,
    code: String,
    reaction: Reaction,
}

/// Set by `feedforward=on`: every run with the controller's filtered `l_r'`
/// feed-forward at `control::REFERENCE_VELOCITY_FILTER_S`.
static FEEDFORWARD: AtomicBool = AtomicBool::new(false);

/// `scenario` as this evaluation runs it.
fn prepared(scenario: &Scenario) -> Scenario {
    let mut s = scenario.clone();
    if FEEDFORWARD.load(Ordering::Relaxed) {
        s.control.reference_velocity_filter_s =
            compliance_sim::control::controller::REFERENCE_VELOCITY_FILTER_S;
    }
    s
}

/// Runs `scenario` to its end (or `until_s`), returning the first fault.
fn first_fault(scenario: &Scenario, until_s: f64) -> Option<First> {
    let scenario = &prepared(scenario);
    let mut sim = Simulation::new(scenario.clone());
    let end = until_s.min(scenario.duration_s);
    while sim.time_s() < end - 1e-9 {
        sim.tick();
        if let Some(f) = sim.faults().iter().find(|f| f.reaction() != Reaction::None) {
            return Some(First {
                t_s: sim.time_s(),
                code: f.code(),
                reaction: f.reaction(),
            });
        }
    }
    None
}

/// What a latency run found.
#[derive(Debug, Clone)]
struct Latency {
    /// Time from the fault's start to the expected code (s).
    latency_s: Option<f64>,
    /// A fault other than the expected one reported first (time, code).
    wrong_first: Option<(f64, String)>,
    /// Largest distance of the platform from a fault-free twin until the
    /// detection or the limit (mm).
    drift_mm: f64,
}

fn latency(scenario: &Scenario, kind: FaultKind, leg: usize, limit_s: f64) -> Latency {
    let scenario = &prepared(scenario);
    let mut s = scenario.clone();
    s.faults = vec![ScriptedFault {
        kind,
        leg,
        start_s: START_S,
        end_s: None,
        magnitude_si: kind.default_magnitude_si(),
    }];
    let code = expected_code(kind, leg);
    let mut twin = Simulation::new(scenario.clone());
    let mut sim = Simulation::new(s);
    let mut out = Latency {
        latency_s: None,
        wrong_first: None,
        drift_mm: 0.0,
    };
    while sim.time_s() < START_S + limit_s {
        sim.tick();
        twin.tick();
        let (a, b) = (sim.pose(), twin.pose());
        let d = (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
        out.drift_mm = out.drift_mm.max(d * 1e3);
        let faults = sim.faults();
        if faults.iter().any(|f| f.code() == code) && sim.time_s() >= START_S {
            out.latency_s = Some(sim.time_s() - START_S);
            break;
        }
        if out.wrong_first.is_none()
            && let Some(f) = faults.first()
        {
            out.wrong_first = Some((sim.time_s(), f.code()));
        }
    }
    out
}

/// `variant`'s true plant under `motion`'s experiment.
fn on_motion(variant: &Variant, motion: &str) -> Scenario {
    if motion == "fig7" {
        return variant.scenario.clone();
    }
    let mut s = Scenario::load(motion).expect("built-in scenario");
    s.name = format!("{}-{motion}", variant.scenario.name);
    s.plant = variant.scenario.plant;
    s.plant_substeps = variant.scenario.plant_substeps;
    s.nominal = variant.scenario.nominal;
    s
}

fn parallel<T: Sync, R: Send>(threads: usize, jobs: Vec<T>, f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(k) else { break };
                    let r = f(job);
                    results.lock().unwrap()[k] = Some(r);
                }
            });
        }
    });
    results
        .into_inner()
        .unwrap()
        .into_iter()
        .map(|r| r.expect("every job ran"))
        .collect()
}

fn show(first: &Option<First>) -> String {
    match first {
        None => "none".into(),
        Some(f) => format!("{} at {:.2} s ({:?})", f.code, f.t_s, f.reaction),
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() {
    let mut set = "family".to_string();
    let mut what = vec!["healthy".to_string(), "latency".to_string()];
    let mut threads = 2usize;
    let mut motions: Vec<String> = ["fig7", "fig8", "explore"].map(String::from).to_vec();
    let mut models: Vec<String> = ["nominal", "identified", "true"].map(String::from).to_vec();
    let mut latency_motions = vec!["fig7".to_string()];
    let mut latency_models = vec!["nominal".to_string()];
    let mut only: Option<Vec<String>> = None;
    let mut kinds: Option<Vec<String>> = None;
    let mut limit_s = LIMIT_S;
    let list = |v: &str| v.split(',').map(String::from).collect::<Vec<_>>();
    for arg in std::env::args().skip(1) {
        let Some((k, v)) = arg.split_once('=') else {
            eprintln!("expected key=value, got {arg}");
            std::process::exit(2);
        };
        match k {
            "set" => set = v.to_string(),
            "what" => what = list(v),
            "threads" => threads = v.parse().expect("a thread count"),
            "motions" => motions = list(v),
            "models" => models = list(v),
            "latency_motion" | "latency_motions" => latency_motions = list(v),
            "latency_models" => latency_models = list(v),
            "plants" => only = Some(list(v)),
            "kinds" => kinds = Some(list(v)),
            "limit_s" => limit_s = v.parse().expect("seconds"),
            "feedforward" => FEEDFORWARD.store(v == "on", Ordering::Relaxed),
            _ => {
                eprintln!("unknown setting {k}");
                std::process::exit(2);
            }
        }
    }
    let base = Scenario::load("fig7-mismatch").expect("built-in scenario");
    let mut plants = match set.as_str() {
        "family" => plant_family().expect("the family builds"),
        "tuning" => tuning_plants(&base),
        s => {
            eprintln!("unknown set {s} (family, tuning)");
            std::process::exit(2);
        }
    };
    if let Some(only) = &only {
        plants.retain(|v| only.iter().any(|n| n == v.name));
    }
    let injected: Vec<(FaultKind, usize)> = INJECTED
        .iter()
        .copied()
        .filter(|(k, _)| {
            kinds
                .as_ref()
                .is_none_or(|ks| ks.iter().any(|n| n == k.name()))
        })
        .collect();
    let needs_identified = models.iter().any(|m| m == "identified")
        || latency_models.iter().any(|m| m == "identified");
    let identified: Vec<Option<CylinderParams>> = if needs_identified && !what.is_empty() {
        parallel(threads, plants.clone(), |v| {
            let id = identify::identify_checked(&prepared(&v.scenario));
            Some(id.model(&v.scenario.nominal))
        })
    } else {
        plants.iter().map(|_| None).collect()
    };
    let model_of = |k: usize, model: &str, s: &Scenario| -> CylinderParams {
        match model {
            "nominal" => s.nominal,
            "identified" => identified[k].expect("identified"),
            "true" => s.plant,
            m => panic!("unknown model {m}"),
        }
    };

    if what.iter().any(|w| w == "builtins") {
        let mut jobs: Vec<(String, Scenario)> = Scenario::built_in_names()
            .iter()
            .map(|n| (n.to_string(), Scenario::load(n).unwrap()))
            .collect();
        let mut mismatch = Scenario::load("fig7-mismatch").unwrap();
        mismatch.nominal = identify::identify_checked(&mismatch).model(&mismatch.nominal);
        jobs.push(("fig7-mismatch (identified)".into(), mismatch));
        // free lasts an hour: its first 600 s here (the soak covers the hour).
        let firsts = parallel(threads, jobs.clone(), |(_, s)| first_fault(s, 600.0));
        println!("## built-in scenarios: first fault");
        for ((name, _), f) in jobs.iter().zip(&firsts) {
            println!("{name:<28} {}", show(f));
        }
    }

    if what.iter().any(|w| w == "soak") {
        // `compliance-display soak --hours 1` (seed 1).
        let r = compliance_sim::study::soak::soak(3600.0, 1, |_| {});
        println!(
            "## soak 1 h, seed 1: healthy {}, fault ticks {}, first fault {:?}",
            r.healthy(),
            r.fault_ticks,
            r.first_fault
                .map(|(t, f)| format!("{} at {t:.2} s", f.code()))
        );
    }

    if what.iter().any(|w| w == "healthy") {
        let mut jobs = Vec::new();
        for (k, v) in plants.iter().enumerate() {
            for model in &models {
                for motion in &motions {
                    let mut s = on_motion(v, motion);
                    s.nominal = model_of(k, model, &v.scenario);
                    jobs.push((v.name, model.clone(), motion.clone(), s));
                }
            }
        }
        let firsts = parallel(threads, jobs.iter().collect(), |(_, _, _, s)| {
            first_fault(s, f64::INFINITY)
        });
        println!("## {set}: first fault, healthy runs");
        print!("{:<14} {:<11}", "plant", "model");
        for m in &motions {
            print!(" | {m:<40}");
        }
        println!();
        let mut row = BTreeMap::new();
        for ((name, model, motion, _), f) in jobs.iter().zip(&firsts) {
            row.entry((name.to_string(), model.clone()))
                .or_insert_with(BTreeMap::new)
                .insert(motion.clone(), show(f));
        }
        for v in &plants {
            for model in &models {
                let cells = &row[&(v.name.to_string(), model.clone())];
                print!("{:<14} {:<11}", v.name, model);
                for m in &motions {
                    print!(" | {:<40}", cells[m]);
                }
                println!();
            }
        }
        let bad = firsts.iter().filter(|f| f.is_some()).count();
        println!("runs with a fault: {bad} of {}", firsts.len());
    }

    if what.iter().any(|w| w == "latency") {
        for motion in &latency_motions {
            for model in &latency_models {
                let mut jobs = Vec::new();
                for (k, v) in plants.iter().enumerate() {
                    let mut s = on_motion(v, motion);
                    s.nominal = model_of(k, model, &v.scenario);
                    for &(kind, leg) in &injected {
                        jobs.push((v.name, kind, leg, s.clone()));
                    }
                }
                let lat = parallel(threads, jobs.iter().collect(), |(_, kind, leg, s)| {
                    latency(s, *kind, *leg, limit_s)
                });
                println!("## {set}: detection latency (s), {motion} motion, {model} model");
                print!("{:<14}", "plant");
                for &(kind, leg) in &injected {
                    print!(" {:>20}", expected_code(kind, leg));
                }
                println!();
                let mut per_kind: Vec<Vec<f64>> = vec![Vec::new(); injected.len()];
                let mut misses = 0;
                for (p, v) in plants.iter().enumerate() {
                    print!("{:<14}", v.name);
                    for (j, _) in injected.iter().enumerate() {
                        let r = &lat[p * injected.len() + j];
                        let cell = match (r.latency_s, &r.wrong_first) {
                            (Some(t), None) => {
                                per_kind[j].push(t);
                                format!("{t:.2}")
                            }
                            (Some(t), Some((tw, c))) => {
                                per_kind[j].push(t);
                                format!("{t:.2} [{c}@{tw:.1}]")
                            }
                            (None, w) => {
                                misses += 1;
                                match w {
                                    Some((tw, c)) => format!("miss [{c}@{tw:.1}]"),
                                    None => "miss".into(),
                                }
                            }
                        };
                        print!(" {cell:>20}");
                    }
                    println!();
                }
                for (label, pick) in [("min", 0usize), ("median", 1), ("max", 2)] {
                    print!("{label:<14}");
                    for v in &per_kind {
                        let cell = if v.is_empty() {
                            "-".to_string()
                        } else {
                            let mut w = v.clone();
                            let x = match pick {
                                0 => w.iter().copied().fold(f64::INFINITY, f64::min),
                                1 => median(&mut w),
                                _ => w.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                            };
                            format!("{x:.2}")
                        };
                        print!(" {cell:>20}");
                    }
                    println!();
                }
                println!("missed: {misses} of {}", lat.len());
                print!("{:<14}", "max drift mm");
                for j in 0..injected.len() {
                    let m = (0..plants.len())
                        .map(|p| lat[p * injected.len() + j].drift_mm)
                        .fold(0.0, f64::max);
                    print!(" {m:>20.2}");
                }
                println!();
            }
        }
    }
}
