//! The one place where a scenario's values meet their plausible physical
//! ranges, each with the reason in its message, and where the file's shape
//! is checked beyond what serde sees: arrays of the wrong length and keys
//! that contradict each other.
//!
//! The per-section files check that a value is finite and has the right
//! sign; this file checks that it describes a device, a fingertip and a run
//! that the simulation's numbers can mean something for. The cylinder's
//! bounds hold for `[plant]` and `[nominal]` alike (the controller's model
//! of a cylinder is a cylinder).

use super::checks::{ScenarioError, Validator};
use super::file::ScenarioFile;
use super::operator::MotionSection;
use crate::text::num;

/// Most control ticks (and CSV rows) one run may have: 1e5 s at the
/// default 10 ms period ([`super::MAX_DURATION_S`]'s run), about 15 min of
/// computing and a 1.6 GB CSV.
pub const MAX_TICKS: f64 = 1e7;
/// Fewest control ticks a run must have: fewer say nothing about a display.
pub const MIN_TICKS: f64 = 10.0;
/// Fewest control ticks per period of a motion (reciprocation, raster
/// pass): below it the sampled motion aliases and is not the one written.
pub const MIN_MOTION_TICKS: f64 = 8.0;
/// Stiffest fingertip coupling accepted (N/mm): a fingertip pad is about
/// 1 N/mm; beyond 100 the coupling is stiffer than any displayed field and
/// the loop's model breaks down (`stability` refuses the same).
pub const MAX_COUPLING_N_PER_MM: f64 = 100.0;
/// Stiffest displayed translational stiffness (N/mm), per diagonal entry
/// and per bump: a rigid wall for a fingertip is about 10 N/mm.
pub const MAX_STIFFNESS_N_PER_MM: f64 = 1000.0;
/// Stiffest displayed rotational stiffness (N m/rad).
pub const MAX_ROTATIONAL_N_M_PER_RAD: f64 = 1e5;

/// A value that must lie in `[lo, hi]` because `why`.
pub(super) fn within(
    v: &Validator,
    key: &str,
    x: f64,
    (lo, hi): (f64, f64),
    why: &str,
) -> Result<(), ScenarioError> {
    v.finite(key, x)?;
    if (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(v.err(
            key,
            &format!(
                "{} is outside the plausible range [{}, {}]: {why}",
                num(x),
                num(lo),
                num(hi)
            ),
        ))
    }
}

/// The cylinder's keys, their ranges and why.
pub(super) fn cylinder_ranges(step_ms: f64) -> [(&'static str, (f64, f64), &'static str); 13] {
    [
        ("bore_mm", (1.0, 200.0), "a pneumatic cylinder's bore"),
        ("rod_mm", (0.5, 150.0), "a cylinder's rod"),
        ("mass_kg", (1e-3, 100.0), "the moving mass of one leg"),
        ("viscous_n_s_per_m", (0.0, 1e4), "a leg's viscous friction"),
        ("coulomb_friction_n", (0.0, 1e3), "a leg's sliding friction"),
        (
            "friction_velocity_scale_mm_per_s",
            (1e-3, 1e4),
            "the speed over which friction builds up",
        ),
        ("static_friction_n", (0.0, 1e3), "a leg's stiction"),
        (
            "stribeck_velocity_mm_per_s",
            (1e-3, 1e4),
            "the speed over which stiction fades",
        ),
        (
            "pressure_time_constant_ms",
            (step_ms, 1e4),
            "shorter than one integration step (control.sample_period_ms / \
             control.plant_substeps) it cannot be resolved, longer than 10 s it is no valve",
        ),
        (
            "pressure_gain_kpa_per_v",
            (1e-3, 1e5),
            "a valve's pressure gain",
        ),
        (
            "velocity_length_mm",
            (0.1, 1e4),
            "the chamber length of the velocity term",
        ),
        ("supply_pressure_kpa", (10.0, 5000.0), "a pneumatic supply"),
        (
            "operating_pressure_kpa",
            (1.0, 5000.0),
            "a chamber's operating pressure",
        ),
    ]
}

/// The value of `key` in `[plant]` and in `[nominal]` (where given).
fn cylinder_values(f: &ScenarioFile, key: &str) -> (f64, Option<f64>) {
    let (p, n) = (&f.plant, &f.nominal);
    match key {
        "bore_mm" => (p.bore_mm, n.bore_mm),
        "rod_mm" => (p.rod_mm, n.rod_mm),
        "mass_kg" => (p.mass_kg, n.mass_kg),
        "viscous_n_s_per_m" => (p.viscous_n_s_per_m, n.viscous_n_s_per_m),
        "coulomb_friction_n" => (p.coulomb_friction_n, n.coulomb_friction_n),
        "friction_velocity_scale_mm_per_s" => (
            p.friction_velocity_scale_mm_per_s,
            n.friction_velocity_scale_mm_per_s,
        ),
        "static_friction_n" => (p.static_friction_n, n.static_friction_n),
        "stribeck_velocity_mm_per_s" => {
            (p.stribeck_velocity_mm_per_s, n.stribeck_velocity_mm_per_s)
        }
        "pressure_time_constant_ms" => (p.pressure_time_constant_ms, n.pressure_time_constant_ms),
        "pressure_gain_kpa_per_v" => (p.pressure_gain_kpa_per_v, n.pressure_gain_kpa_per_v),
        "velocity_length_mm" => (p.velocity_length_mm, n.velocity_length_mm),
        "supply_pressure_kpa" => (p.supply_pressure_kpa, n.supply_pressure_kpa),
        _ => (p.operating_pressure_kpa, n.operating_pressure_kpa),
    }
}

/// The run's length in control ticks: neither too few to mean anything
/// nor more than [`MAX_TICKS`].
fn check_ticks(v: &Validator, f: &ScenarioFile) -> Result<(), ScenarioError> {
    let period_s = f.control.sample_period_ms * 1e-3;
    let ticks = f.duration_s / period_s;
    if ticks > MAX_TICKS {
        return Err(v.err(
            "duration_s",
            &format!(
                "{} s at a {} ms period is {} control ticks (CSV rows): at most {} are run \
                 (1e5 s at the default 10 ms)",
                num(f.duration_s),
                num(f.control.sample_period_ms),
                num(ticks.round()),
                num(MAX_TICKS)
            ),
        ));
    }
    if ticks < MIN_TICKS {
        return Err(v.err(
            "duration_s",
            &format!(
                "{} s is {} control ticks of {} ms: a run needs at least {MIN_TICKS}",
                num(f.duration_s),
                num(ticks),
                num(f.control.sample_period_ms)
            ),
        ));
    }
    Ok(())
}

/// A motion's period (`key`, s) must span [`MIN_MOTION_TICKS`] ticks.
fn check_motion_period(
    v: &Validator,
    key: &str,
    period_s: f64,
    tick_s: f64,
) -> Result<(), ScenarioError> {
    if period_s < MIN_MOTION_TICKS * tick_s {
        return Err(v.err(
            key,
            &format!(
                "{} s is fewer than {MIN_MOTION_TICKS} control ticks of {} ms: the sampled \
                 motion would alias into another (or none)",
                num(period_s),
                num(tick_s * 1e3)
            ),
        ));
    }
    Ok(())
}

/// Every plausible-range check of a parsed file (after the per-section
/// checks have made sure the values are finite and of the right sign).
pub(super) fn check_plausible(v: &Validator, f: &ScenarioFile) -> Result<(), ScenarioError> {
    check_ticks(v, f)?;
    let c = &f.control;
    let tick_ms = c.sample_period_ms;
    let step_ms = tick_ms / c.plant_substeps.max(1) as f64;
    for (key, range, why) in cylinder_ranges(step_ms) {
        let (plant, nominal) = cylinder_values(f, key);
        within(v, &format!("plant.{key}"), plant, range, why)?;
        if let Some(x) = nominal {
            within(v, &format!("nominal.{key}"), x, range, why)?;
        }
    }
    let o = &f.operator;
    check_loop(
        v,
        tick_ms,
        c.observer_time_constant_ms,
        c.force_time_constant_ms,
        &c.reference_poles_rad_per_s,
    )?;
    check_rotation_loop(
        v,
        tick_ms,
        c.rotation_observer_time_constant_ms,
        c.rotation_poles_rad_per_s.as_ref(),
    )?;
    check_fingertip(
        v,
        o.coupling_stiffness_n_per_mm,
        o.coupling_damping_n_s_per_m,
    )?;
    within(
        v,
        "operator.ramp_s",
        o.ramp_s,
        (0.0, f.duration_s),
        "the press force must reach its value within the run",
    )?;
    let tick_s = tick_ms * 1e-3;
    match &o.motion {
        MotionSection::Hold => {}
        MotionSection::Reciprocate { period_s, .. } => {
            check_motion_period(v, "operator.motion.period_s", *period_s, tick_s)?;
        }
        MotionSection::Raster { pass_s, .. } => {
            check_motion_period(v, "operator.motion.pass_s", *pass_s, tick_s)?;
        }
        MotionSection::Random { interval_s, .. } => {
            check_motion_period(v, "operator.motion.interval_s", *interval_s, tick_s)?;
        }
    }
    check_stiffness(v, f)
}

/// The control loop's time constants and poles at a `tick_ms` period.
pub(super) fn check_loop(
    v: &Validator,
    tick_ms: f64,
    observer_ms: f64,
    force_ms: f64,
    poles_rad_per_s: &[f64; 3],
) -> Result<(), ScenarioError> {
    check_observer(v, "control.observer_time_constant_ms", tick_ms, observer_ms)?;
    within(
        v,
        "control.force_time_constant_ms",
        force_ms,
        (0.1 * tick_ms, 1e4),
        "a force filter ten times faster than the control period is no filter, one slower \
         than 10 s never follows the force",
    )?;
    check_poles(
        v,
        "control.reference_poles_rad_per_s",
        tick_ms,
        poles_rad_per_s,
    )
}

/// The rotations' own poles and observer time constant (the loop in pose
/// coordinates), held to the same bounds as the translations' (the poles
/// when given: their default follows the loop, see
/// `control::controller::default_rotation_poles_rad_per_s`).
pub(super) fn check_rotation_loop(
    v: &Validator,
    tick_ms: f64,
    observer_ms: f64,
    poles_rad_per_s: Option<&[f64; 3]>,
) -> Result<(), ScenarioError> {
    check_observer(
        v,
        "control.rotation_observer_time_constant_ms",
        tick_ms,
        observer_ms,
    )?;
    match poles_rad_per_s {
        Some(p) => check_poles(v, "control.rotation_poles_rad_per_s", tick_ms, p),
        None => Ok(()),
    }
}

/// An observer's time constant `observer_ms` at dotted `key`.
fn check_observer(
    v: &Validator,
    key: &str,
    tick_ms: f64,
    observer_ms: f64,
) -> Result<(), ScenarioError> {
    within(
        v,
        key,
        observer_ms,
        (0.1 * tick_ms, 1e4),
        "an observer ten times faster than the control period only passes the sensors' \
         noise, one slower than 10 s never follows the force",
    )
}

/// Three poles of Eq. (5) at dotted `key` (`key[i]` in messages).
fn check_poles(
    v: &Validator,
    key: &str,
    tick_ms: f64,
    poles_rad_per_s: &[f64; 3],
) -> Result<(), ScenarioError> {
    let nyquist_rad_per_s = std::f64::consts::PI / (tick_ms * 1e-3);
    for (i, p) in poles_rad_per_s.iter().enumerate() {
        within(
            v,
            &format!("{key}[{i}]"),
            *p,
            (1e-3, nyquist_rad_per_s),
            "a pole beyond the control loop's Nyquist rate (pi / sample period) cannot be placed",
        )?;
    }
    Ok(())
}

/// The fingertip's coupling to the platform.
pub(super) fn check_fingertip(
    v: &Validator,
    stiffness_n_per_mm: f64,
    damping_n_s_per_m: f64,
) -> Result<(), ScenarioError> {
    within(
        v,
        "operator.coupling_stiffness_n_per_mm",
        stiffness_n_per_mm,
        (0.0, MAX_COUPLING_N_PER_MM),
        "a fingertip pad is about 1 N/mm; stiffer, the press force vanishes into the coupling",
    )?;
    within(
        v,
        "operator.coupling_damping_n_s_per_m",
        damping_n_s_per_m,
        (0.0, 1e3),
        "a fingertip's damping is a few N s/m; more freezes the platform",
    )
}

/// The displayed field's entries and bumps.
fn check_stiffness(v: &Validator, f: &ScenarioFile) -> Result<(), ScenarioError> {
    let s = &f.stiffness;
    let wall = "a rigid wall for a fingertip is about 10 N/mm";
    let translational = (0.0, MAX_STIFFNESS_N_PER_MM);
    if s.matrix_si.is_none() {
        within(v, "stiffness.x_n_per_mm", s.x_n_per_mm, translational, wall)?;
        within(v, "stiffness.y_n_per_mm", s.y_n_per_mm, translational, wall)?;
        within(v, "stiffness.z_n_per_mm", s.z_n_per_mm, translational, wall)?;
        within(
            v,
            "stiffness.rotational_n_m_per_rad",
            s.rotational_n_m_per_rad,
            (0.0, MAX_ROTATIONAL_N_M_PER_RAD),
            "far stiffer than a fingertip can twist",
        )?;
    }
    if let Some(m) = &s.matrix_si {
        let most = MAX_STIFFNESS_N_PER_MM * 1e3;
        for (r, row) in m.iter().enumerate() {
            for (c, x) in row.iter().enumerate() {
                within(
                    v,
                    &format!("stiffness.matrix_si[{r}][{c}]"),
                    *x,
                    (-most, most),
                    "an entry beyond 1e6 (N/m, N/rad, N m/m or N m/rad) is no displayable field",
                )?;
            }
        }
    }
    for (i, b) in s.bump.iter().enumerate() {
        if let Some(a) = b.amplitude_n_per_mm {
            let key = format!("stiffness.bump[{i}].amplitude_n_per_mm");
            let most = MAX_STIFFNESS_N_PER_MM;
            within(v, &key, a, (-most, most), wall)?;
        }
        if let Some(a) = b.amplitude_n_m_per_rad {
            let key = format!("stiffness.bump[{i}].amplitude_n_m_per_rad");
            let most = MAX_ROTATIONAL_N_M_PER_RAD;
            within(
                v,
                &key,
                a,
                (-most, most),
                "far stiffer than a fingertip can twist",
            )?;
        }
    }
    Ok(())
}

/// Arrays whose length serde does not check (extra values were dropped):
/// dotted key and length.
const ARRAYS: [(&str, usize); 6] = [
    ("control.reference_poles_rad_per_s", 3),
    ("control.rotation_poles_rad_per_s", 3),
    ("operator.centre_mm", 3),
    ("operator.press_force_n", 3),
    ("operator.press_torque_n_m", 3),
    ("operator.motion.half_extent_mm", 3),
];

/// The value at dotted `key` in `table`.
fn at<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut value = table.get(parts.next()?)?;
    for p in parts {
        value = value.as_table()?.get(p)?;
    }
    Some(value)
}

/// `value` must be an array of `len` items.
fn check_len(
    v: &Validator,
    key: &str,
    value: &toml::Value,
    len: usize,
) -> Result<(), ScenarioError> {
    match value.as_array() {
        Some(a) if a.len() != len => Err(v.err(
            key,
            &format!("has {} values; it takes exactly {len}", a.len()),
        )),
        _ => Ok(()),
    }
}

/// The file's shape as written (`text` already parsed once by serde):
/// array lengths, and keys that contradict each other.
pub(super) fn check_shape(v: &Validator, text: &str) -> Result<(), ScenarioError> {
    let Ok(table) = text.parse::<toml::Table>() else {
        return Ok(());
    };
    for (key, len) in ARRAYS {
        if let Some(value) = at(&table, key) {
            check_len(v, key, value, len)?;
        }
    }
    if let Some(m) = at(&table, "stiffness.matrix_si") {
        check_len(v, "stiffness.matrix_si", m, 6)?;
        for (r, row) in m.as_array().into_iter().flatten().enumerate() {
            check_len(v, &format!("stiffness.matrix_si[{r}]"), row, 6)?;
        }
        // A key at its default is what a fully written file holds
        // (`ScenarioFile::to_toml_string`); another value would be ignored.
        let d = super::stiffness::StiffnessSection::default();
        for (k, default) in [
            ("x_n_per_mm", d.x_n_per_mm),
            ("y_n_per_mm", d.y_n_per_mm),
            ("z_n_per_mm", d.z_n_per_mm),
            ("rotational_n_m_per_rad", d.rotational_n_m_per_rad),
        ] {
            let given = at(&table, &format!("stiffness.{k}"))
                .and_then(|x| x.as_float().or_else(|| x.as_integer().map(|i| i as f64)));
            if let Some(x) = given.filter(|x| *x != default) {
                return Err(v.err(
                    &format!("stiffness.{k}"),
                    &format!(
                        "{} given together with matrix_si, which replaces it (the value would \
                         be ignored): remove one of them",
                        num(x)
                    ),
                ));
            }
        }
    }
    let bumps = at(&table, "stiffness.bump").and_then(toml::Value::as_array);
    for (i, b) in bumps.into_iter().flatten().enumerate() {
        if let Some(c) = b.get("centre_mm") {
            check_len(v, &format!("stiffness.bump[{i}].centre_mm"), c, 3)?;
        }
    }
    if let Some(motion) = at(&table, "operator.motion").and_then(toml::Value::as_table)
        && motion.get("kind").and_then(toml::Value::as_str) == Some("hold")
        && let Some(extra) = motion.keys().find(|k| k.as_str() != "kind")
    {
        return Err(v.err(
            &format!("operator.motion.{}", crate::text::escape(extra)),
            "kind = \"hold\" takes no other key (a leftover of another motion?): remove it",
        ));
    }
    Ok(())
}
