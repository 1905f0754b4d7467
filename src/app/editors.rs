//! Editable copies of the stiffness field and of the controller/plant
//! parameters. Edits stay in the form until applied; applying validates them
//! and refuses bad values with a message instead of touching the simulation.

use compliance_sim::world::field::Bump;
use compliance_sim::world::principal::PrincipalTranslation;
use compliance_sim::{Axis, Plane, Scenario, StiffnessField};
use egui::Ui;

/// One bump as edited, in display units.
#[derive(Debug, Clone, PartialEq)]
pub struct BumpForm {
    /// Axis whose stiffness the bump adds to.
    pub axis: Axis,
    /// Peak (N/mm on translations, N m/rad on rotations).
    pub amplitude: f64,
    /// Width, the exponent's denominator (mm^2).
    pub width_mm2: f64,
    /// Centre (hand frame, mm).
    pub centre_mm: [f64; 3],
    /// Plane the distance is measured in.
    pub plane: Plane,
}

/// The field as edited: base principal stiffnesses and the rotation of
/// their axes (a coupled K), rotational stiffnesses and bumps, in display
/// units.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldForm {
    /// Base stiffness along the principal axes, x, y, z when not rotated (N/mm).
    pub base_n_per_mm: [f64; 3],
    /// Roll, pitch, yaw of the principal axes (deg): non-zero couples the
    /// translations (fig7-rotated: pitch 30).
    pub axes_rotation_deg: [f64; 3],
    /// Base rotational stiffness phi, theta, psi (N m/rad).
    pub base_rot_n_m_per_rad: [f64; 3],
    /// Bumps.
    pub bumps: Vec<BumpForm>,
    /// The base matrix the form started from (its off-diagonal terms are kept).
    original: StiffnessField,
}

impl FieldForm {
    /// A form showing `field`.
    pub fn from_field(field: &StiffnessField) -> Self {
        let d = |i: usize| field.base_si[(i, i)];
        let p = PrincipalTranslation::of(&field.base_si);
        Self {
            base_n_per_mm: p.stiffness_n_per_m.map(|k| k * 1e-3),
            axes_rotation_deg: p.rpy_rad.map(f64::to_degrees),
            base_rot_n_m_per_rad: [d(3), d(4), d(5)],
            bumps: field
                .bumps
                .iter()
                .map(|b| BumpForm {
                    axis: b.axis,
                    amplitude: if b.axis.is_translation() {
                        b.amplitude_si * 1e-3
                    } else {
                        b.amplitude_si
                    },
                    width_mm2: b.width_m2 * 1e6,
                    centre_mm: [b.centre_m.x * 1e3, b.centre_m.y * 1e3, b.centre_m.z * 1e3],
                    plane: b.plane,
                })
                .collect(),
            original: field.clone(),
        }
    }

    /// Whether the base matrix has off-diagonal terms outside the
    /// translational block (kept as they are; the form edits that block).
    pub fn has_off_diagonal(&self) -> bool {
        let m = &self.original.base_si;
        (0..6).any(|r| (0..6).any(|c| r != c && (r >= 3 || c >= 3) && m[(r, c)] != 0.0))
    }

    /// The translational block the form describes (N/m).
    fn principal(&self) -> PrincipalTranslation {
        PrincipalTranslation {
            stiffness_n_per_m: self.base_n_per_mm.map(|k| k * 1e3),
            rpy_rad: self.axes_rotation_deg.map(f64::to_radians),
        }
    }

    /// The field the form describes, or why it is refused.
    pub fn to_field(&self) -> Result<StiffnessField, String> {
        let mut base = self.original.base_si;
        let names = ["x", "y", "z"];
        for (k, v) in self.base_n_per_mm.iter().enumerate() {
            if !v.is_finite() || *v <= 0.0 {
                return Err(format!(
                    "base K_{} must be a positive number of N/mm, got {v}",
                    names[k]
                ));
            }
        }
        for (k, v) in self.axes_rotation_deg.iter().enumerate() {
            if !v.is_finite() || v.abs() > 360.0 {
                return Err(format!(
                    "principal axes' {} must be within +/-360 deg, got {v}",
                    ["roll", "pitch", "yaw"][k]
                ));
            }
        }
        base = self.principal().apply_to(&base);
        for (k, v) in self.base_rot_n_m_per_rad.iter().enumerate() {
            if !v.is_finite() || *v <= 0.0 {
                return Err(format!(
                    "base rotational stiffness {} must be positive, got {v}",
                    Axis::ALL[k + 3].name()
                ));
            }
            base[(k + 3, k + 3)] = *v;
        }
        let mut bumps = Vec::with_capacity(self.bumps.len());
        for (i, b) in self.bumps.iter().enumerate() {
            if !b.amplitude.is_finite() {
                return Err(format!("bump {}: amplitude must be a finite number", i + 1));
            }
            if !b.width_mm2.is_finite() || b.width_mm2 <= 0.0 {
                return Err(format!(
                    "bump {}: width must be positive (mm^2), got {}",
                    i + 1,
                    b.width_mm2
                ));
            }
            if b.centre_mm
                .iter()
                .any(|c| !c.is_finite() || c.abs() > 100.0)
            {
                return Err(format!("bump {}: centre must lie within +/-100 mm", i + 1));
            }
            let amplitude_si = if b.axis.is_translation() {
                b.amplitude * 1e3
            } else {
                b.amplitude
            };
            bumps.push(Bump {
                axis: b.axis,
                amplitude_si,
                centre_m: b.centre_mm.map(|c| c * 1e-3).into(),
                width_m2: b.width_mm2 * 1e-6,
                plane: b.plane,
            });
        }
        let field = StiffnessField {
            base_si: base,
            bumps,
        };
        field.validate()?;
        Ok(field)
    }

    /// The translational K the form describes, when its axes are rotated:
    /// the 3x3 block (N/mm) and what is felt pushing along x, y, z alone.
    fn coupled_ui(&self, ui: &mut Ui) {
        if self.axes_rotation_deg.iter().all(|a| *a == 0.0) {
            return;
        }
        let kt = self.principal().matrix() * 1e-3;
        let felt = kt.try_inverse().map(|c| [0, 1, 2].map(|i| 1.0 / c[(i, i)]));
        ui.small("coupled K (N/mm), and felt along one axis alone:");
        egui::Grid::new("field_coupled")
            .num_columns(4)
            .spacing([8.0, 2.0])
            .show(ui, |ui| {
                for (r, name) in ["x", "y", "z"].into_iter().enumerate() {
                    ui.small(name);
                    for c in 0..3 {
                        ui.monospace(format!("{:+.3}", kt[(r, c)]));
                    }
                    ui.monospace(felt.map_or("-".into(), |f| format!("{:.3}", f[r])));
                    ui.end_row();
                }
            });
    }

    /// Draws the form; returns true when "Apply" was clicked.
    pub fn ui(&mut self, ui: &mut Ui) -> bool {
        egui::Grid::new("field_base")
            .num_columns(4)
            .spacing([6.0, 4.0])
            .show(ui, |ui| {
                ui.label("base");
                ui.label("x");
                ui.label("y");
                ui.label("z");
                ui.end_row();
                ui.label("N/mm");
                for v in &mut self.base_n_per_mm {
                    ui.add(egui::DragValue::new(v).speed(0.01).max_decimals(3));
                }
                ui.end_row();
                ui.label("axes (deg)").on_hover_text(
                    "roll, pitch, yaw of the principal axes: non-zero couples x, y, z",
                );
                for v in &mut self.axes_rotation_deg {
                    ui.add(egui::DragValue::new(v).speed(0.5).max_decimals(1));
                }
                ui.end_row();
                ui.label("N m/rad");
                for v in &mut self.base_rot_n_m_per_rad {
                    ui.add(egui::DragValue::new(v).speed(0.5).max_decimals(2));
                }
                ui.end_row();
            });
        self.coupled_ui(ui);
        if self.has_off_diagonal() {
            ui.small("The base matrix couples rotations; those terms are kept.");
        }
        let mut remove = None;
        for (i, b) in self.bumps.iter_mut().enumerate() {
            ui.separator();
            ui.horizontal(|ui| {
                ui.strong(format!("bump {}", i + 1));
                egui::ComboBox::from_id_salt(("bump_axis", i))
                    .selected_text(format!("K_{}", b.axis.name()))
                    .width(70.0)
                    .show_ui(ui, |ui| {
                        for a in Axis::ALL {
                            ui.selectable_value(&mut b.axis, a, format!("K_{}", a.name()));
                        }
                    });
                egui::ComboBox::from_id_salt(("bump_plane", i))
                    .selected_text(b.plane.name())
                    .width(50.0)
                    .show_ui(ui, |ui| {
                        for p in [Plane::Xy, Plane::Yz, Plane::Xz, Plane::Xyz] {
                            ui.selectable_value(&mut b.plane, p, p.name());
                        }
                    });
                if ui.small_button("remove").clicked() {
                    remove = Some(i);
                }
            });
            let unit = if b.axis.is_translation() {
                "N/mm"
            } else {
                "N m/rad"
            };
            egui::Grid::new(("bump_grid", i))
                .num_columns(2)
                .spacing([6.0, 4.0])
                .show(ui, |ui| {
                    ui.label(format!("amplitude ({unit})"));
                    ui.add(
                        egui::DragValue::new(&mut b.amplitude)
                            .speed(0.01)
                            .max_decimals(3),
                    );
                    ui.end_row();
                    ui.label("spread w (mm²)")
                        .on_hover_text("K = A exp(-r² / w): the bump falls to 1/e at r = sqrt(w)");
                    ui.add(
                        egui::DragValue::new(&mut b.width_mm2)
                            .speed(0.1)
                            .max_decimals(2),
                    );
                    ui.end_row();
                    ui.label("centre (mm)");
                    ui.horizontal(|ui| {
                        for c in &mut b.centre_mm {
                            ui.add(egui::DragValue::new(c).speed(0.1).max_decimals(2));
                        }
                    });
                    ui.end_row();
                });
        }
        if let Some(i) = remove {
            self.bumps.remove(i);
        }
        ui.separator();
        let mut apply = false;
        ui.horizontal(|ui| {
            if ui.button("Add bump").clicked() {
                self.bumps.push(BumpForm {
                    axis: Axis::Z,
                    amplitude: 0.5,
                    width_mm2: 10.0,
                    centre_mm: [5.0, 0.0, 0.0],
                    plane: Plane::Xy,
                });
            }
            apply = ui.button("Apply field").clicked();
        });
        apply
    }
}

/// Controller and plant parameters as edited.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamsForm {
    /// Sampling period T_s (ms).
    pub sample_period_ms: f64,
    /// Observer filter time constant T_q (ms).
    pub observer_ms: f64,
    /// Reference-model poles (rad/s).
    pub poles_rad_per_s: [f64; 3],
    /// Filter of the `l_r'` feed-forward (ms); 0: off, the paper's Eq. (5).
    pub reference_feedforward_ms: f64,
    /// True plant mass / model mass.
    pub mass_factor: f64,
    /// True plant viscosity / model viscosity.
    pub viscosity_factor: f64,
    /// Coulomb friction of the true plant (N); the model's value is shown beside it.
    pub friction_n: f64,
}

impl ParamsForm {
    /// A form showing `s`.
    pub fn from_scenario(s: &Scenario) -> Self {
        let ratio = |plant: f64, model: f64| if model > 0.0 { plant / model } else { 1.0 };
        Self {
            sample_period_ms: s.control.sample_period_s * 1e3,
            observer_ms: s.control.observer_time_constant_s * 1e3,
            poles_rad_per_s: s.control.reference_poles_rad_per_s,
            reference_feedforward_ms: s.control.reference_velocity_filter_s * 1e3,
            mass_factor: ratio(s.plant.mass_kg, s.nominal.mass_kg),
            viscosity_factor: ratio(s.plant.viscous_n_s_per_m, s.nominal.viscous_n_s_per_m),
            friction_n: s.plant.coulomb_friction_n,
        }
    }

    /// `base` with this form's values, validated like a scenario file.
    pub fn apply_to(&self, base: &Scenario) -> Result<Scenario, String> {
        let finite_in = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(v)
            } else {
                Err(format!("{name} must lie in [{lo}, {hi}], got {v}"))
            }
        };
        let ts_ms = finite_in("sampling period (ms)", self.sample_period_ms, 0.1, 100.0)?;
        let tq_ms = finite_in("T_q (ms)", self.observer_ms, 0.01, 10_000.0)?;
        let mut poles = [0.0; 3];
        for (k, p) in self.poles_rad_per_s.iter().enumerate() {
            poles[k] = finite_in(&format!("pole {} (rad/s)", k + 1), *p, 1e-3, 1e5)?;
        }
        let rv_ms = finite_in(
            "l_r' feed-forward filter (ms)",
            self.reference_feedforward_ms,
            0.0,
            10_000.0,
        )?;
        let mass = finite_in("mass factor", self.mass_factor, 0.01, 100.0)?;
        let visc = finite_in("viscosity factor", self.viscosity_factor, 0.0, 100.0)?;
        let friction = finite_in("Coulomb friction (N)", self.friction_n, 0.0, 100.0)?;
        let mut s = base.clone();
        s.control.sample_period_s = ts_ms * 1e-3;
        s.control.observer_time_constant_s = tq_ms * 1e-3;
        s.control.reference_poles_rad_per_s = poles;
        s.control.reference_velocity_filter_s = rv_ms * 1e-3;
        s.plant.mass_kg = s.nominal.mass_kg * mass;
        s.plant.viscous_n_s_per_m = s.nominal.viscous_n_s_per_m * visc;
        s.plant.coulomb_friction_n = friction;
        if s.plant.mass_kg.is_nan() || s.plant.mass_kg <= 0.0 {
            return Err(
                "the model mass is not positive, so no mass factor gives a valid plant".into(),
            );
        }
        // The scenario files' plausible ranges (crates/sim/src/scenario/ranges.rs).
        compliance_sim::scenario::edited::check_edited(&s, "the parameters")
            .map_err(|e| format!("{}: {}", e.key, e.reason))?;
        Ok(s)
    }

    /// A warning for settings that are valid but likely to misbehave.
    pub fn warning(&self) -> Option<String> {
        let ts = self.sample_period_ms * 1e-3;
        let fastest = self.poles_rad_per_s.iter().copied().fold(0.0, f64::max);
        if fastest * ts > 0.5 {
            return Some(format!(
                "pole {fastest:.0} rad/s x T_s {:.1} ms = {:.2}: the sampled loop may go unstable",
                self.sample_period_ms,
                fastest * ts
            ));
        }
        if self.observer_ms < self.sample_period_ms {
            return Some("T_q shorter than T_s: the observer filter barely filters".into());
        }
        None
    }

    /// Draws the form; returns true when "Apply & restart" was clicked.
    pub fn ui(&mut self, ui: &mut Ui, model_friction_n: f64) -> bool {
        egui::Grid::new("params")
            .num_columns(2)
            .spacing([6.0, 4.0])
            .show(ui, |ui| {
                ui.label("sampling period T_s (ms)");
                ui.add(
                    egui::DragValue::new(&mut self.sample_period_ms)
                        .speed(0.05)
                        .max_decimals(2),
                );
                ui.end_row();
                ui.label("observer T_q (ms)");
                ui.add(
                    egui::DragValue::new(&mut self.observer_ms)
                        .speed(0.2)
                        .max_decimals(2),
                );
                ui.end_row();
                ui.label("ref. poles (rad/s)");
                ui.horizontal(|ui| {
                    for p in &mut self.poles_rad_per_s {
                        ui.add(egui::DragValue::new(p).speed(0.5).max_decimals(1));
                    }
                });
                ui.end_row();
                ui.label("l_r' feed-forward (ms)").on_hover_text(
                    "Filtered reference velocity fed forward through the position loop's \
                     velocity gain: far less lag (fig7 1.77 -> 0.56 % at 100 ms), a higher \
                     smallest stable stiffness. 0 = off, the paper's Eq. (5).",
                );
                ui.add(
                    egui::DragValue::new(&mut self.reference_feedforward_ms)
                        .speed(1.0)
                        .max_decimals(1),
                );
                ui.end_row();
                ui.label("plant/model mass ×");
                ui.add(
                    egui::DragValue::new(&mut self.mass_factor)
                        .speed(0.01)
                        .max_decimals(3),
                );
                ui.end_row();
                ui.label("plant/model viscosity ×");
                ui.add(
                    egui::DragValue::new(&mut self.viscosity_factor)
                        .speed(0.01)
                        .max_decimals(3),
                );
                ui.end_row();
                ui.label("plant friction (N)").on_hover_text(format!(
                    "The controller's model assumes {model_friction_n:.2} N"
                ));
                ui.add(
                    egui::DragValue::new(&mut self.friction_n)
                        .speed(0.01)
                        .max_decimals(3),
                );
                ui.end_row();
            });
        if let Some(w) = self.warning() {
            ui.colored_label(egui::Color32::from_rgb(240, 190, 80), w);
        }
        ui.button("Apply & restart").clicked()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn free() -> Scenario {
        Scenario::load("free").expect("built-in")
    }

    #[test]
    fn field_round_trips() {
        let s = free();
        let form = FieldForm::from_field(&s.field);
        let back = form.to_field().expect("valid");
        assert!((back.base_si - s.field.base_si).amax() < 1e-9);
        assert_eq!(back.bumps.len(), s.field.bumps.len());
        assert!((back.bumps[0].amplitude_si - s.field.bumps[0].amplitude_si).abs() < 1e-9);
    }

    #[test]
    fn a_coupled_field_shows_its_principal_axes_and_round_trips() {
        let s = Scenario::load("fig7-rotated").expect("built-in");
        let mut form = FieldForm::from_field(&s.field);
        for (got, want) in form.base_n_per_mm.iter().zip([0.1, 0.1, 0.5]) {
            assert!((got - want).abs() < 1e-9, "{:?}", form.base_n_per_mm);
        }
        assert!(
            (form.axes_rotation_deg[1].abs() - 30.0).abs() < 1e-6,
            "{:?}",
            form.axes_rotation_deg
        );
        let back = form.to_field().expect("valid");
        assert!((back.base_si - s.field.base_si).amax() < 1e-6);
        // Turning the axes back to 0 uncouples it.
        form.axes_rotation_deg = [0.0; 3];
        let plain = form.to_field().expect("valid");
        assert_eq!(plain.base_si[(0, 2)], 0.0);
        assert!((plain.base_si[(2, 2)] - 500.0).abs() < 1e-6);
        form.axes_rotation_deg[0] = f64::NAN;
        assert!(form.to_field().is_err());
    }

    #[test]
    fn bad_fields_are_refused() {
        let mut form = FieldForm::from_field(&free().field);
        form.base_n_per_mm[2] = -0.1;
        assert!(form.to_field().is_err());
        let mut form = FieldForm::from_field(&free().field);
        form.bumps[0].amplitude = -5.0; // deeper than the base: not positive definite
        let e = form.to_field().unwrap_err();
        assert!(e.contains("positive definite"), "{e}");
        let mut form = FieldForm::from_field(&free().field);
        form.bumps[0].width_mm2 = 0.0;
        assert!(form.to_field().is_err());
    }

    #[test]
    fn params_apply_and_refuse() {
        let s = free();
        let mut form = ParamsForm::from_scenario(&s);
        assert!((form.mass_factor - 1.0).abs() < 1e-12);
        form.mass_factor = 1.5;
        form.sample_period_ms = 5.0;
        let t = form.apply_to(&s).expect("valid");
        assert!((t.plant.mass_kg - 1.5 * s.nominal.mass_kg).abs() < 1e-12);
        assert!((t.control.sample_period_s - 0.005).abs() < 1e-12);
        form.sample_period_ms = 0.0;
        assert!(form.apply_to(&s).is_err());
        form.sample_period_ms = 5.0;
        form.poles_rad_per_s[1] = f64::NAN;
        assert!(form.apply_to(&s).is_err());
        form.poles_rad_per_s[1] = 30.0;
        // The l_r' feed-forward: off in the built-ins, set and refused here.
        assert_eq!(form.reference_feedforward_ms, 0.0);
        form.reference_feedforward_ms = 100.0;
        let t = form.apply_to(&s).expect("valid");
        assert!((t.control.reference_velocity_filter_s - 0.1).abs() < 1e-12);
        form.reference_feedforward_ms = -1.0;
        assert!(form.apply_to(&s).is_err());
        form.reference_feedforward_ms = 0.0;
        // The scenario files' ranges hold here too: a pole beyond Nyquist
        // (pi / 5 ms = 628 rad/s), an observer far below a tick.
        form.poles_rad_per_s[0] = 900.0;
        let e = form.apply_to(&s).unwrap_err();
        assert!(e.contains("reference_poles_rad_per_s[0]"), "{e}");
        form.poles_rad_per_s[0] = 30.0;
        form.observer_ms = 0.2;
        let e = form.apply_to(&s).unwrap_err();
        assert!(e.contains("observer_time_constant_ms"), "{e}");
    }

    #[test]
    fn mismatch_scenario_shows_its_factors() {
        let s = Scenario::load("fig7-mismatch").expect("built-in");
        let form = ParamsForm::from_scenario(&s);
        assert!((form.mass_factor - 1.5).abs() < 1e-9);
        assert!((form.viscosity_factor - 2.0).abs() < 1e-9);
        assert!((form.friction_n - 0.8).abs() < 1e-9);
        let back = form.apply_to(&s).expect("valid");
        assert!((back.plant.mass_kg - s.plant.mass_kg).abs() < 1e-12);
    }
}
