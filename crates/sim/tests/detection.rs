//! Faults detected by the controller from its readings: each scripted fault
//! within its stated latency, none in healthy runs, and the detector reads
//! nothing but the measurements.

mod common;

use compliance_sim::control::controller::{Controller, Measurement};
use compliance_sim::control::detect::stated_latency_s;
use compliance_sim::device::sensors::Quantizer;
use compliance_sim::device::sensors::SensorFault;
use compliance_sim::run::simulation::SensorKind;
use compliance_sim::study::plant_family::plant_family;
use compliance_sim::world::fault_script::FaultKind;
use compliance_sim::world::fault_script::ScriptedFault;
use compliance_sim::{Reaction, Scenario, Simulation};

/// Fault start in the latency runs (s): fig7 is mid-sweep there.
const START_S: f64 = 10.0;

/// fig7 with one scripted fault from [`START_S`] on.
fn scripted(base: &str, kind: FaultKind, leg: u32, magnitude: Option<f64>) -> Simulation {
    let text = compliance_sim::scenario::BUILT_INS
        .iter()
        .find(|(n, _)| *n == base)
        .map(|(_, t)| *t)
        .unwrap();
    let m = magnitude
        .map(|m| format!("magnitude = {m}\n"))
        .unwrap_or_default();
    let toml = format!(
        "{text}\n[[fault]]\nkind = \"{}\"\nleg = {leg}\nstart_s = {START_S}\n{m}",
        kind.name()
    );
    Simulation::new(Scenario::from_toml_str(&toml, "test").unwrap())
}

/// What one faulty run showed.
struct Outcome {
    /// Time from the fault's start to its detection (s).
    latency_s: Option<f64>,
    /// Largest distance from the fault-free twin before the detection (mm).
    before_mm: f64,
    /// Largest distance from the pose at detection over the next `hold_s` (mm).
    after_mm: f64,
}

/// Runs `sim` from [`START_S`] until its detected fault's code is `code`
/// (at most `limit_s`), then `hold_s` more, against a fault-free twin.
fn run_fault(base: &str, sim: &mut Simulation, code: &str, limit_s: f64, hold_s: f64) -> Outcome {
    let mut twin = Simulation::new(Scenario::load(base).unwrap());
    sim.run_until(START_S);
    twin.run_until(START_S);
    let dist = |a: &compliance_sim::Hand, b: &compliance_sim::Hand| {
        (0..3)
            .map(|k| (a[k] - b[k]).abs() * 1e3)
            .fold(0.0, f64::max)
    };
    let mut out = Outcome {
        latency_s: None,
        before_mm: 0.0,
        after_mm: 0.0,
    };
    let mut held = None;
    while sim.time_s() < START_S + limit_s {
        sim.tick();
        twin.tick();
        assert!(sim.pose().iter().all(|v| v.is_finite()));
        out.before_mm = out.before_mm.max(dist(&sim.pose(), &twin.pose()));
        if sim.faults().iter().any(|f| f.code() == code) {
            out.latency_s = Some(sim.time_s() - START_S);
            held = Some(sim.pose());
            break;
        }
    }
    if let Some(h) = held {
        let end = sim.time_s() + hold_s;
        while sim.time_s() < end {
            sim.tick();
            out.after_mm = out.after_mm.max(dist(&sim.pose(), &h));
        }
    }
    out
}

/// (kind, leg, code expected) injected in the latency tests.
const CASES: [(FaultKind, u32, &str); 8] = [
    (FaultKind::PositionDropout, 3, "position_dropout:3"),
    (FaultKind::PressureDropout, 1, "pressure_dropout:1"),
    (FaultKind::PositionStuck, 5, "position_stuck:5"),
    (FaultKind::PressureStuck, 4, "pressure_stuck:4"),
    (FaultKind::PositionNoise, 2, "position_noise:2"),
    (FaultKind::PressureNoise, 6, "pressure_noise:6"),
    (FaultKind::SupplyDrop, 1, "supply_drop"),
    (FaultKind::ValveSaturation, 2, "valve_saturation:2"),
];

#[test]
fn each_scripted_fault_is_detected_within_its_latency() {
    // The latencies the checks' rules imply (rule_latency_s); the stated
    // ones (detect::stated_latency_s) for the stuck faults, found once the
    // true value has moved away from the frozen one (see docs/FAULTS.md),
    // whose latency depends on the motion, and for the saturated valve.
    let mut failures = Vec::new();
    for base in ["fig7", "fig8"] {
        for (kind, leg, code) in CASES {
            let mut sim = scripted(base, kind, leg, None);
            let limit_s = rule_latency_s(kind, &sim.scenario).unwrap_or(stated_latency_s(kind));
            let o = run_fault(base, &mut sim, code, limit_s, 5.0);
            let reaction = sim.controller.reaction;
            eprintln!(
                "{base} {code}: detected after {:?} s, {:.2} mm from the twin before, \
                 {:.2} mm from the detected pose in the 5 s after, {reaction:?}",
                o.latency_s.map(|t| (t * 1e3).round() / 1e3),
                o.before_mm,
                o.after_mm,
            );
            if o.latency_s.is_none_or(|t| t > limit_s + 1e-9) {
                failures.push(format!("{base} {code}: not detected within {limit_s} s"));
            }
            match reaction {
                // Held: within 4 mm of where it was caught (measured 0.9 to
                // 3.3 mm: the ramp to rigid takes 0.5 s, and a noisy channel's
                // model estimate drifts) and, before that, within 3 mm of the
                // twin (measured at most 1.70 mm: fig8's stuck position,
                // caught after 2.47 s).
                Reaction::HoldRigid if o.after_mm < 4.0 && o.before_mm < 3.0 => {}
                // Vented: the valves are off (the platform yields, by design).
                Reaction::Vent if sim.valve_v().iter().all(|u| *u == 0.0) => {}
                r => failures.push(format!(
                    "{base} {code}: {r:?}, {:.2} mm before, {:.2} mm after",
                    o.before_mm, o.after_mm
                )),
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// A model the detector was not tuned on: fig7-mismatch's identified one
/// (T_p, k_p, k_v close to the plant's, friction fed forward). With a
/// 0.3 mm travel threshold this raised a false `valve_saturation:2` at
/// 5.3 s and vented the run onto its end stops.
#[test]
fn identified_model_raises_nothing() {
    let mut scenario = Scenario::load("fig7-mismatch").unwrap();
    let ident = compliance_sim::study::identify::identify_checked(&scenario);
    assert!(ident.non_physical.is_none());
    scenario.nominal = ident.model(&scenario.nominal);
    let mut sim = Simulation::new(scenario);
    while sim.time_s() < sim.scenario.duration_s {
        sim.tick();
        if let Some(f) = sim.faults().first() {
            panic!("t = {:.2} s: {f}", sim.time_s());
        }
    }
}

#[test]
fn healthy_built_ins_raise_nothing() {
    // Every built-in: a new one is covered without editing this test.
    for name in Scenario::built_in_names() {
        let mut sim = Simulation::new(Scenario::load(name).unwrap());
        let mut first = None;
        while sim.time_s() < sim.scenario.duration_s {
            sim.tick();
            if first.is_none()
                && let Some(f) = sim.faults().first()
            {
                first = Some((sim.time_s(), *f));
            }
        }
        eprintln!("{name}: first fault {first:?}");
        assert!(first.is_none(), "{name}: {first:?}");
    }
}

#[test]
fn an_injection_flag_with_no_effect_on_the_readings_is_not_a_fault() {
    // Zero extra noise: the channel is flagged as faulty but reads exactly
    // what a healthy one would. A detector reading the flags would raise it.
    let mut sim = Simulation::new(Scenario::load("fig7").unwrap());
    let mut twin = sim.clone();
    sim.inject_sensor_fault(2, SensorKind::Position, SensorFault::Noisy(0.0));
    sim.inject_sensor_fault(4, SensorKind::PressureHead, SensorFault::Noisy(0.0));
    assert!(!sim.injected_faults().is_empty());
    for _ in 0..2000 {
        sim.tick();
        twin.tick();
        assert!(sim.faults().is_empty(), "{:?}", sim.faults());
    }
    assert_eq!(sim.sample(), twin.sample());
}

/// True when `x` is one of `adc`'s codes (or NaN, a dropped-out channel):
/// a reading, not a true value, which lies on no code but by chance.
fn on_codes(x: f64, adc: &Quantizer) -> bool {
    let k = (x - adc.min) / adc.step();
    x.is_nan() || ((k - k.round()).abs() < 1e-6 && (adc.min..=adc.max).contains(&x))
}

/// Fails where `blind` and `seen` (two controllers' states) first differ,
/// showing that part only.
fn same(blind: &str, seen: &str, when: &str) {
    if let Some(i) = blind.bytes().zip(seen.bytes()).position(|(a, b)| a != b) {
        let at = |s: &str| s[i.saturating_sub(150)..(i + 80).min(s.len())].to_string();
        panic!(
            "{when}: blind ...{}...\n    seen ...{}...",
            at(blind),
            at(seen)
        );
    }
    assert_eq!(blind.len(), seen.len(), "{when}");
}

#[test]
fn the_controller_sees_only_its_measurements() {
    // The device differs from the nominal model in every cylinder
    // parameter, its joints and its sensors' noise; a fingertip presses and
    // leg 2's position sensor sticks at 10 s. A blind controller, built the
    // same way from the scenario with all of that removed, is fed the
    // simulation's measurements: its whole state (not only the command:
    // the estimates, the forward-kinematics warm start, the detector's
    // windows, its configuration) must equal the simulation's controller's
    // after every tick. So nothing the simulation knows reaches its
    // controller but the measurements, the nominal geometry and the field,
    // at construction (shared configuration) or later.
    let base = scripted("fig7", FaultKind::PositionStuck, 2, None).scenario;
    let s = common::unlike_scenario(base);
    assert!(!s.faults.is_empty() && s.operator.press_force_n.norm() > 0.0);
    let blind_scenario = common::blind(&s);
    let mut sim = Simulation::new(s);
    let mut replay = Simulation::new(blind_scenario.clone()).controller;
    let state = |c: &Controller| format!("{c:?}");
    same(&state(&replay), &state(&sim.controller), "at construction");
    // The geometry the controller is given is the nominal one, not the
    // device's as built.
    let nominal_geometry = compliance_sim::Geometry::new(&blind_scenario.geometry);
    assert_eq!(
        format!("{:?}", sim.nominal_geometry),
        format!("{nominal_geometry:?}")
    );
    assert_ne!(
        format!("{:?}", sim.geometry),
        format!("{nominal_geometry:?}")
    );
    let config = *replay.detector_config().unwrap();
    let field = blind_scenario.field.clone();
    let mut saw_fault = false;
    for _ in 0..3000 {
        sim.tick();
        // The measurement is four kinds of reading and nothing else (a
        // field added to it breaks this destructuring), each on its A/D's
        // codes.
        let m = *sim.last_measurement();
        let Measurement {
            displacement_m,
            p1_pa,
            p2_pa,
            supply_pa,
        } = m;
        let t = sim.time_s();
        for i in 0..6 {
            assert!(
                on_codes(displacement_m[i], &config.position_adc),
                "t = {t}, leg {i}"
            );
            assert!(on_codes(p1_pa[i], &config.pressure_adc), "t = {t}, leg {i}");
            assert!(on_codes(p2_pa[i], &config.pressure_adc), "t = {t}, leg {i}");
        }
        assert!(on_codes(supply_pa, &config.supply_adc), "t = {t}");
        let u = replay.tick(&nominal_geometry, &field, &m);
        assert_eq!(u, sim.controller.valve_command_v, "t = {t}");
        same(
            &state(&replay),
            &state(&sim.controller),
            &format!("t = {t}"),
        );
        saw_fault |= !replay.faults.is_empty();
    }
    assert!(saw_fault, "the replay saw the stuck sensor too");
}

#[test]
fn vent_latches_until_reset() {
    // fig7 pressing 1 N instead of 2: vented, the platform is still sinking
    // when the latch is checked at 13 s. At 2 N it reaches the joint limits
    // by 12 s and rattles there, and the position-noise evidence that
    // rattling gives comes and goes (from 13.25 s with the paper's per-link
    // loop, from 12.5 s with the rotations' stiffer one).
    let text = compliance_sim::scenario::BUILT_INS[0].1.replacen(
        "press_force_n = [0.0, 0.0, -2.0]",
        "press_force_n = [0.0, 0.0, -1.0]",
        1,
    );
    let toml = format!(
        "{text}\n[[fault]]\nkind = \"valve_saturation\"\nleg = 2\nstart_s = 10.0\nend_s = 12.0\n"
    );
    let mut sim = Simulation::new(Scenario::from_toml_str(&toml, "test").unwrap());
    sim.run_until(11.0);
    assert_eq!(sim.controller.reaction, Reaction::Vent);
    assert!(sim.valve_v().iter().all(|u| *u == 0.0));
    // The valve is repaired at 12 s; the vent holds until reset.
    sim.run_until(13.0);
    assert_eq!(sim.controller.reaction, Reaction::Vent);
    assert!(
        sim.sample().fault_detected.is_none(),
        "the evidence is gone: {:?}",
        sim.faults()
    );
    sim.controller.reset_faults();
    sim.run_until(14.0);
    assert_eq!(
        sim.controller.reaction,
        Reaction::None,
        "{:?}",
        sim.faults()
    );
    assert!(sim.valve_v().iter().any(|u| *u != 0.0));
}

#[test]
fn disabled_detection_reports_nothing_and_releases_a_vent() {
    // Identification turns detection off: its excitation drives the valves
    // hard on purpose. A vent latched before must be released with it, and
    // a fault that would be detected must then go unreported.
    let text = compliance_sim::scenario::BUILT_INS[0].1;
    let toml = format!("{text}\n[[fault]]\nkind = \"valve_saturation\"\nleg = 2\nstart_s = 10.0\n");
    let mut sim = Simulation::new(Scenario::from_toml_str(&toml, "test").unwrap());
    sim.run_until(11.0);
    assert_eq!(sim.controller.reaction, Reaction::Vent);
    sim.controller.disable_detection();
    assert!(sim.controller.detector_config().is_none());
    assert!(
        sim.controller.faults.is_empty(),
        "{:?}",
        sim.controller.faults
    );
    sim.run_until(13.0);
    assert!(sim.controller.faults.is_empty(), "{:?}", sim.faults());
    assert_eq!(sim.controller.reaction, Reaction::None);
    assert!(sim.valve_v().iter().any(|u| *u != 0.0), "not vented");
}

#[test]
fn a_hold_ramps_the_compliance_to_rigid_and_back_at_the_stated_rates() {
    use compliance_sim::control::controller::{RELEASE_RAMP_S, RIGID_RAMP_S};
    let text = compliance_sim::scenario::BUILT_INS[0].1;
    let toml = format!(
        "{text}\n[[fault]]\nkind = \"position_dropout\"\nleg = 3\nstart_s = 10.0\nend_s = 12.0\n"
    );
    let mut sim = Simulation::new(Scenario::from_toml_str(&toml, "test").unwrap());
    let ts = sim.sample_period_s();
    let mut trace = Vec::new();
    while sim.time_s() < 18.0 {
        sim.tick();
        let c = &sim.controller;
        trace.push((sim.time_s(), c.compliance_fraction, c.reaction));
        // The held pose is kept while the compliance is not fully back, and
        // is the reference while rigid.
        assert_eq!(
            c.held_pose().is_some(),
            c.compliance_fraction < 1.0,
            "t = {}",
            sim.time_s()
        );
        if let (Some(h), 0.0) = (c.held_pose(), c.compliance_fraction) {
            assert!(
                (c.pose_reference - h).norm() < 1e-12,
                "t = {}",
                sim.time_s()
            );
        }
    }
    let first = |from: f64, f: &dyn Fn(f64, Reaction) -> bool| {
        trace
            .iter()
            .find(|(t, c, r)| *t >= from && f(*c, *r))
            .map(|(t, _, _)| *t)
            .unwrap()
    };
    let held = first(0.0, &|_, r| r == Reaction::HoldRigid);
    assert!((10.0..10.05).contains(&held), "held at {held}");
    let rigid = first(held, &|c, _| c == 0.0);
    let released = first(12.0, &|_, r| r == Reaction::None);
    let full = first(released, &|c, _| c == 1.0);
    eprintln!("held {held:.2} s, rigid {rigid:.2} s, released {released:.2} s, full {full:.2} s");
    assert!(
        (rigid - held - RIGID_RAMP_S).abs() <= 1.5 * ts,
        "{held} -> {rigid}"
    );
    assert!(
        (full - released - RELEASE_RAMP_S).abs() <= 1.5 * ts,
        "{released} -> {full}"
    );
    // Monotonic both ways: down while held, up after.
    for w in trace.windows(2) {
        let ((t0, c0, _), (t1, c1, _)) = (w[0], w[1]);
        if t1 < released && t0 >= held {
            assert!(c1 <= c0, "rose at {t1} while held");
        } else if t0 >= released {
            assert!(c1 >= c0, "fell at {t1} after release");
        }
    }
}

/// The latency (s) a counting check's own rule implies for `kind` on
/// scenario `s` (its sensors, converters and the fault's magnitude), where
/// the check does not wait for the motion; None for the stuck readings and
/// the saturated valve, which are found once the rod or the other chamber
/// has moved far enough (their stated latency is then the limit). The
/// first faulty reading is read on the fault's first tick, and a detection
/// on that tick is one period (T_s) of latency.
///
/// - Dropout: a NaN reading is evidence on the tick it is read: 1 tick.
/// - Supply drop to 55 %: every reading is below 90 % of the installed
///   supply from the first (the sensor's noise is 200 Pa of 400 kPa), and
///   the report waits for `CONFIRM_TICKS` of them in a row.
/// - Pressure noise of std `sigma` on one chamber: the chamber sum then
///   disagrees with its model by N(0, sigma) each tick, crossing the
///   threshold `max(SUM_THRESHOLD_STEPS * step, 6 sqrt(2) sigma_sheet)` with
///   chance `q = 1 - erf(thr / (sigma sqrt 2))`; reported after
///   `CONFIRM_TICKS` crossings in a row.
/// - Position noise of std `sigma`: a third difference of white noise has
///   std `sqrt(20) sigma` and crosses
///   `max(NOISE_MIN_THRESHOLD_M, 4 * 0.674 * sqrt(20) sigma_sheet)` with
///   chance `q`; the median of the last
///   `NOISE_WINDOW_TICKS` exceeds it once `NOISE_WINDOW_TICKS / 2` noisy
///   ones did. (The alternating-sign test on the same window is not
///   modelled: white noise gives -2/3 against the -0.3 asked.)
///
/// For the two noises the limit is the first tick by which the rule has
/// fired with chance at least 1 - 1e-6.
fn rule_latency_s(kind: FaultKind, s: &Scenario) -> Option<f64> {
    use compliance_sim::control::detect::{
        CONFIRM_TICKS, NOISE_MIN_THRESHOLD_M, NOISE_WINDOW_TICKS, SUM_THRESHOLD_STEPS, erf,
    };
    let ts = s.control.sample_period_s;
    let cross = |thr: f64, std: f64| 1.0 - erf(thr / (std * std::f64::consts::SQRT_2));
    let sigma = kind.default_magnitude_si();
    let ticks = match kind {
        FaultKind::PositionDropout | FaultKind::PressureDropout => 1,
        FaultKind::SupplyDrop => CONFIRM_TICKS as usize,
        FaultKind::PressureNoise => {
            let (lo, hi) = s.nominal.pressure_bounds();
            let step = (hi - lo) / ((1u64 << s.sensors.pressure_bits) - 1) as f64;
            let thr = (SUM_THRESHOLD_STEPS * step)
                .max(6.0 * 2f64.sqrt() * s.sensors.nominal_pressure_noise_pa);
            first_sure_tick(cross(thr, sigma), |crossed| {
                // Chance that CONFIRM_TICKS crossings in a row happened by
                // now: a run-length recursion over the ticks.
                run_in_a_row(crossed, CONFIRM_TICKS as usize)
            })
        }
        FaultKind::PositionNoise => {
            let thr = NOISE_MIN_THRESHOLD_M
                .max(4.0 * 0.674 * 20f64.sqrt() * s.sensors.nominal_position_noise_m);
            first_sure_tick(cross(thr, 20f64.sqrt() * sigma), |crossed| {
                at_least(crossed, NOISE_WINDOW_TICKS / 2)
            })
        }
        _ => return None,
    };
    Some(ticks as f64 * ts)
}

/// The first tick n at which `fired(q, n)` reaches 1 - 1e-6.
fn first_sure_tick(q: f64, fired: impl Fn(f64) -> Box<dyn Fn(usize) -> f64>) -> usize {
    let f = fired(q);
    (1..1000).find(|&n| f(n) >= 1.0 - 1e-6).unwrap_or(1000)
}

/// Chance of `k` successes in a row within `n` trials of chance `q`.
fn run_in_a_row(q: f64, k: usize) -> Box<dyn Fn(usize) -> f64> {
    Box::new(move |n| {
        // p[j]: chance of a current run of j successes and none of k yet.
        let mut p = vec![0.0; k];
        p[0] = 1.0;
        for _ in 0..n {
            let mut next = vec![0.0; k];
            for j in 0..k {
                next[0] += p[j] * (1.0 - q);
                if j + 1 < k {
                    next[j + 1] += p[j] * q;
                }
            }
            p = next;
        }
        1.0 - p.iter().sum::<f64>()
    })
}

/// Chance of at least `k` successes within `n` trials of chance `q`.
fn at_least(q: f64, k: usize) -> Box<dyn Fn(usize) -> f64> {
    Box::new(move |n| {
        let mut below = 0.0;
        let mut choose = 1.0;
        for j in 0..k.min(n + 1) {
            if j > 0 {
                choose *= (n + 1 - j) as f64 / j as f64;
            }
            below += choose * q.powi(j as i32) * (1.0 - q).powi((n - j) as i32);
        }
        1.0 - below
    })
}

#[test]
fn the_rule_latencies_follow_from_the_checks() {
    // The derivation on fig7 (12-bit, data-sheet noise as in its file).
    let s = Scenario::load("fig7").unwrap();
    let ms = |k| rule_latency_s(k, &s).map(|t| (t * 1e3).round());
    eprintln!(
        "fig7 rule latencies: dropout {:?}, supply {:?}, pressure noise {:?}, position noise {:?} ms",
        ms(FaultKind::PositionDropout),
        ms(FaultKind::SupplyDrop),
        ms(FaultKind::PressureNoise),
        ms(FaultKind::PositionNoise)
    );
    // Checked by hand (a run-length recursion and a binomial sum in Python):
    // fig7's data sheet gives no noise, so the thresholds are 3.5 pressure
    // steps (342 Pa: q = 0.986, 12 ticks) and 0.1 mm (q = 0.964, 16 ticks).
    assert_eq!(ms(FaultKind::PositionDropout), Some(10.0));
    assert_eq!(ms(FaultKind::SupplyDrop), Some(30.0));
    assert_eq!(ms(FaultKind::PressureNoise), Some(120.0));
    assert_eq!(ms(FaultKind::PositionNoise), Some(160.0));
    assert_eq!(rule_latency_s(FaultKind::PositionStuck, &s), None);
    assert_eq!(rule_latency_s(FaultKind::ValveSaturation, &s), None);
}

/// Each kind on every family plant, under fig7's experiment and under
/// fig8's motion (the nominal model: none of these plants was used to
/// choose the detector's settings), is reported within the latency its
/// check's rule implies ([`rule_latency_s`]; the stated one for the stuck
/// readings and the valve), and nothing is reported before it. The fig8
/// column of docs/FAULTS.md's family table is the second motion here.
#[test]
fn each_fault_is_detected_within_its_latency_on_the_family() {
    let mut failures = Vec::new();
    for v in plant_family().unwrap() {
        for motion in ["fig7", "fig8"] {
            let mut base = if motion == "fig7" {
                v.scenario.clone()
            } else {
                let mut s = Scenario::load(motion).unwrap();
                s.plant = v.scenario.plant;
                s.plant_substeps = v.scenario.plant_substeps;
                s.nominal = v.scenario.nominal;
                s
            };
            for (kind, leg, code) in CASES {
                base.faults = vec![ScriptedFault {
                    kind,
                    leg: leg as usize - 1,
                    start_s: START_S,
                    end_s: None,
                    magnitude_si: kind.default_magnitude_si(),
                }];
                let limit_s = rule_latency_s(kind, &base).unwrap_or(stated_latency_s(kind));
                let mut sim = Simulation::new(base.clone());
                let mut latency = None;
                while sim.time_s() < START_S + limit_s + 1e-9 {
                    sim.tick();
                    let faults = sim.faults();
                    if sim.time_s() < START_S && !faults.is_empty() {
                        failures.push(format!(
                            "{} {motion} {code}: {faults:?} before the fault",
                            v.name
                        ));
                        break;
                    }
                    if faults.iter().any(|f| f.code() == code) {
                        latency = Some(sim.time_s() - START_S);
                        break;
                    }
                }
                eprintln!(
                    "{} {motion} {code}: {latency:?} (limit {limit_s:.3} s)",
                    v.name
                );
                // (The loop may run one tick past the limit: judged here.)
                if latency.is_none_or(|t| t > limit_s + 1e-9) {
                    failures.push(format!(
                        "{} {motion} {code}: not within {limit_s:.3} s",
                        v.name
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The family's plants with the nominal and the true model as the
/// controller's model, under fig8's and explore's motion (fig7's, and the
/// identified model, are checked by tests/identification.rs through the
/// run monitor): no fault reaction.
#[test]
fn family_plants_raise_nothing_under_other_motions() {
    let mut failures = Vec::new();
    for v in plant_family().unwrap() {
        for motion in ["fig8", "explore"] {
            for model in ["nominal", "true"] {
                let mut s = Scenario::load(motion).unwrap();
                s.plant = v.scenario.plant;
                s.plant_substeps = v.scenario.plant_substeps;
                s.nominal = if model == "true" {
                    v.scenario.plant
                } else {
                    v.scenario.nominal
                };
                let mut sim = Simulation::new(s);
                while sim.time_s() < sim.scenario.duration_s {
                    sim.tick();
                    if let Some(f) = sim.faults().iter().find(|f| f.reaction() != Reaction::None) {
                        failures.push(format!(
                            "{} {motion} {model}: {f} at {:.2} s",
                            v.name,
                            sim.time_s()
                        ));
                        break;
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
