//! A family of true plants the identifier was not tuned on, and the
//! before/after measurement of identification on each.
//!
//! Every variant is `fig7-mismatch`'s experiment (the Eq. 6 ridge pressed
//! with 2 N, the DESIGN.md nominal model in the controller) with a different
//! true cylinder: friction smoothing 0.1 / 0.5 / 2 mm/s, stiction, valve T_p
//! 30-60 ms, k_p +-20 % of the design value, mass 0.3-0.6 kg, viscosity
//! 3-10 N s/m, and one that combines them. None is `fig7-mismatch` itself,
//! on which the identifier's settings were chosen.

use crate::device::pneumatics::CylinderParams;
use crate::scenario::{Scenario, ScenarioError};
use crate::study::experiment::{self, Metrics};
use crate::study::identify::{self, FitSettings, Identification};

/// One member of the family.
#[derive(Debug, Clone)]
pub struct Variant {
    /// Short name (also the scenario's name).
    pub name: &'static str,
    /// What differs from the design cylinder.
    pub description: &'static str,
    /// The scenario: `fig7-mismatch` with this variant's true plant.
    pub scenario: Scenario,
}

/// The true cylinder's values that make a variant.
#[derive(Debug, Clone, Copy)]
pub struct Truth {
    /// m (kg).
    pub mass_kg: f64,
    /// b (N s/m).
    pub viscous_n_s_per_m: f64,
    /// F_c (N).
    pub coulomb_n: f64,
    /// v_s (mm/s).
    pub smoothing_mm_per_s: f64,
    /// Static friction (N) and Stribeck speed (mm/s); None: no stiction.
    pub stiction: Option<(f64, f64)>,
    /// T_p (ms).
    pub t_p_ms: f64,
    /// k_p (kPa/V).
    pub k_p_kpa_per_v: f64,
}

/// (name, description, truth).
const FAMILY: [(&str, &str, Truth); 9] = [
    (
        "smooth-0.1",
        "friction smoothing 0.1 mm/s (near a sign function)",
        Truth {
            mass_kg: 0.45,
            viscous_n_s_per_m: 6.0,
            coulomb_n: 0.8,
            smoothing_mm_per_s: 0.1,
            stiction: None,
            t_p_ms: 40.0,
            k_p_kpa_per_v: 34.0,
        },
    ),
    (
        "smooth-2",
        "friction smoothing 2 mm/s",
        Truth {
            mass_kg: 0.45,
            viscous_n_s_per_m: 6.0,
            coulomb_n: 0.8,
            smoothing_mm_per_s: 2.0,
            stiction: None,
            t_p_ms: 40.0,
            k_p_kpa_per_v: 34.0,
        },
    ),
    (
        "stiction",
        "static friction 1.3 N over Coulomb 0.8 N (Stribeck 1 mm/s)",
        Truth {
            mass_kg: 0.45,
            viscous_n_s_per_m: 6.0,
            coulomb_n: 0.8,
            smoothing_mm_per_s: 0.5,
            stiction: Some((1.3, 1.0)),
            t_p_ms: 40.0,
            k_p_kpa_per_v: 34.0,
        },
    ),
    (
        "slow-valve",
        "valve T_p 60 ms",
        Truth {
            mass_kg: 0.4,
            viscous_n_s_per_m: 5.0,
            coulomb_n: 0.6,
            smoothing_mm_per_s: 0.5,
            stiction: None,
            t_p_ms: 60.0,
            k_p_kpa_per_v: 36.0,
        },
    ),
    (
        "kp-plus-20",
        "k_p +20 % (48 kPa/V), T_p 30 ms",
        Truth {
            mass_kg: 0.35,
            viscous_n_s_per_m: 4.0,
            coulomb_n: 0.5,
            smoothing_mm_per_s: 1.0,
            stiction: None,
            t_p_ms: 30.0,
            k_p_kpa_per_v: 48.0,
        },
    ),
    (
        "kp-minus-20",
        "k_p -20 % (32 kPa/V), T_p 50 ms",
        Truth {
            mass_kg: 0.5,
            viscous_n_s_per_m: 7.0,
            coulomb_n: 0.8,
            smoothing_mm_per_s: 0.5,
            stiction: None,
            t_p_ms: 50.0,
            k_p_kpa_per_v: 32.0,
        },
    ),
    (
        "heavy",
        "mass 0.6 kg, viscous 10 N s/m, friction 1 N",
        Truth {
            mass_kg: 0.6,
            viscous_n_s_per_m: 10.0,
            coulomb_n: 1.0,
            smoothing_mm_per_s: 1.0,
            stiction: None,
            t_p_ms: 45.0,
            k_p_kpa_per_v: 36.0,
        },
    ),
    (
        "light",
        "mass 0.3 kg, viscous 3 N s/m, friction 0.4 N",
        Truth {
            mass_kg: 0.3,
            viscous_n_s_per_m: 3.0,
            coulomb_n: 0.4,
            smoothing_mm_per_s: 0.5,
            stiction: None,
            t_p_ms: 35.0,
            k_p_kpa_per_v: 42.0,
        },
    ),
    (
        "combined",
        "0.55 kg, 8 N s/m, stiction 1.0/0.6 N, smoothing 0.2 mm/s, T_p 55 ms, k_p 33",
        Truth {
            mass_kg: 0.55,
            viscous_n_s_per_m: 8.0,
            coulomb_n: 0.6,
            smoothing_mm_per_s: 0.2,
            stiction: Some((1.0, 2.0)),
            t_p_ms: 55.0,
            k_p_kpa_per_v: 33.0,
        },
    ),
];

/// Length L_c that sets k_v = T_p p_0 / L_c (DESIGN.md) (m).
const VELOCITY_LENGTH_M: f64 = 0.020;

impl Truth {
    fn apply(&self, base: &CylinderParams) -> CylinderParams {
        let t_p = self.t_p_ms * 1e-3;
        let (static_n, stribeck_mm_per_s) = self.stiction.unwrap_or((0.0, 1.0));
        CylinderParams {
            mass_kg: self.mass_kg,
            viscous_n_s_per_m: self.viscous_n_s_per_m,
            coulomb_friction_n: self.coulomb_n,
            friction_velocity_scale_m_per_s: self.smoothing_mm_per_s * 1e-3,
            static_friction_n: static_n,
            stribeck_velocity_m_per_s: stribeck_mm_per_s * 1e-3,
            pressure_time_constant_s: t_p,
            pressure_gain_pa_per_v: self.k_p_kpa_per_v * 1e3,
            velocity_coefficient_pa_s_per_m: t_p * base.operating_pressure_pa / VELOCITY_LENGTH_M,
            ..*base
        }
    }

    /// RK4 substeps that keep the friction's slope resolved: the step stays
    /// below the time constant `m / (dF/dv)` of the sharpest friction.
    fn substeps(&self, period_s: f64) -> u32 {
        let peak_n = self
            .stiction
            .map_or(self.coulomb_n, |(s, _)| s.max(self.coulomb_n));
        let slope_n_s_per_m = peak_n / (self.smoothing_mm_per_s * 1e-3);
        let tau_s = self.mass_kg / slope_n_s_per_m.max(1e-9);
        ((period_s / tau_s).ceil() as u32).clamp(20, 400)
    }
}

/// The family, built on the `fig7-mismatch` experiment.
pub fn plant_family() -> Result<Vec<Variant>, ScenarioError> {
    let base = Scenario::load("fig7-mismatch")?;
    Ok(FAMILY
        .iter()
        .map(|(name, description, truth)| variant(&base, name, description, truth))
        .collect())
}

/// `variant` with the controller's filtered `l_r'` feed-forward on, at
/// [`crate::control::controller::REFERENCE_VELOCITY_FILTER_S`].
pub fn with_reference_feedforward(variant: &Variant) -> Variant {
    let mut v = variant.clone();
    v.scenario.control.reference_velocity_filter_s =
        crate::control::controller::REFERENCE_VELOCITY_FILTER_S;
    v
}

/// `base` with the true cylinder `truth` (and the plant step its friction needs).
pub fn variant(
    base: &Scenario,
    name: &'static str,
    description: &'static str,
    truth: &Truth,
) -> Variant {
    let mut scenario = base.clone();
    scenario.name = format!("family-{name}");
    scenario.plant = truth.apply(&base.plant);
    scenario.plant_substeps = truth.substeps(base.control.sample_period_s);
    Variant {
        name,
        description,
        scenario,
    }
}

/// The tuning plants' true cylinders (name, what is special, truth): not in
/// the family. The first three chose the identifier's and the fault
/// detector's settings; the last three were added for the friction's speed
/// estimate (`crate::control::velocity_filter`), whose settings were swept on all.
const TUNING: [(&str, &str, Truth); 6] = [
    (
        "tune-sharp",
        "v_s 0.15 mm/s",
        Truth {
            mass_kg: 0.5,
            viscous_n_s_per_m: 5.0,
            coulomb_n: 0.7,
            smoothing_mm_per_s: 0.15,
            stiction: None,
            t_p_ms: 45.0,
            k_p_kpa_per_v: 38.0,
        },
    ),
    (
        "tune-stiction",
        "stiction 1.2/0.7 N",
        Truth {
            mass_kg: 0.4,
            viscous_n_s_per_m: 4.0,
            coulomb_n: 0.7,
            smoothing_mm_per_s: 0.3,
            stiction: Some((1.2, 1.5)),
            t_p_ms: 35.0,
            k_p_kpa_per_v: 44.0,
        },
    ),
    (
        "tune-smooth",
        "v_s 3 mm/s",
        Truth {
            mass_kg: 0.5,
            viscous_n_s_per_m: 8.0,
            coulomb_n: 0.9,
            smoothing_mm_per_s: 3.0,
            stiction: None,
            t_p_ms: 50.0,
            k_p_kpa_per_v: 35.0,
        },
    ),
    (
        "tune-light",
        "light rod, v_s 0.25 mm/s",
        Truth {
            mass_kg: 0.35,
            viscous_n_s_per_m: 3.5,
            coulomb_n: 0.5,
            smoothing_mm_per_s: 0.25,
            stiction: None,
            t_p_ms: 38.0,
            k_p_kpa_per_v: 45.0,
        },
    ),
    (
        "tune-stiction2",
        "stiction 0.9/0.5 N",
        Truth {
            mass_kg: 0.55,
            viscous_n_s_per_m: 7.0,
            coulomb_n: 0.5,
            smoothing_mm_per_s: 0.4,
            stiction: Some((0.9, 0.8)),
            t_p_ms: 48.0,
            k_p_kpa_per_v: 37.0,
        },
    ),
    (
        "tune-medium",
        "v_s 1.2 mm/s, 0.58 kg",
        Truth {
            mass_kg: 0.58,
            viscous_n_s_per_m: 9.0,
            coulomb_n: 0.9,
            smoothing_mm_per_s: 1.2,
            stiction: None,
            t_p_ms: 42.0,
            k_p_kpa_per_v: 39.0,
        },
    ),
];

/// The plants the settings of the identifier, the friction's speed estimate
/// and the fault detector were chosen on: `base` (normally `fig7-mismatch`)
/// and the six true cylinders of `TUNING`, none in the family
/// (`examples/ident_tuning.rs`, `examples/fault_eval.rs`).
pub fn tuning_plants(base: &Scenario) -> Vec<Variant> {
    let mut plants = vec![Variant {
        name: "fig7-mismatch",
        description: "the preset",
        scenario: base.clone(),
    }];
    plants.extend(
        TUNING
            .iter()
            .map(|(name, description, truth)| variant(base, name, description, truth)),
    );
    plants
}

/// Identification on one variant and the experiment before and after.
#[derive(Debug, Clone)]
pub struct VariantResult {
    /// The variant's name.
    pub name: &'static str,
    /// The true cylinder.
    pub truth: CylinderParams,
    /// What identification found and kept.
    pub identification: Identification,
    /// The experiment with the nominal model.
    pub before: Metrics,
    /// The experiment with the identified model (the parts kept).
    pub after: Metrics,
    /// For reference only: the experiment with the true cylinder as the
    /// model, the best any identification could do with this controller.
    pub true_model: Metrics,
    /// Problems of either run (empty when both are valid).
    pub problems: Vec<String>,
}

/// Identifies `variant` and runs its experiment with and without the result.
pub fn evaluate(variant: &Variant) -> VariantResult {
    evaluate_with(variant, &FitSettings::default())
}

/// [`evaluate`] with other fit settings.
pub fn evaluate_with(variant: &Variant, settings: &FitSettings) -> VariantResult {
    let s = &variant.scenario;
    let identification = identify::identify_checked_with(s, settings);
    let before = experiment::run(s);
    let mut identified = s.clone();
    identified.nominal = identification.model(&s.nominal);
    let after = experiment::run(&identified);
    let mut reference = s.clone();
    reference.nominal = s.plant;
    let true_model = experiment::run(&reference);
    let problems = before
        .problems
        .iter()
        .map(|p| format!("nominal run: {p}"))
        .chain(
            after
                .problems
                .iter()
                .map(|p| format!("identified run: {p}")),
        )
        .chain(
            true_model
                .problems
                .iter()
                .map(|p| format!("true-model run: {p}")),
        )
        .collect();
    VariantResult {
        name: variant.name,
        truth: s.plant,
        identification,
        before: before.metrics,
        after: after.metrics,
        true_model: true_model.metrics,
        problems,
    }
}
