//! The pneumatic plant of one cylinder: Eq. (3a), (3b) and (4).
//!
//! Chamber pressures are deviations from the operating pressure `p_0`; the
//! absolute pressure `p_0 + p` is kept between 0 and the supply `p_s`. The
//! constant force `p_0 (A1 - A2)` is taken as balancing the platform's weight.

/// Physical parameters of one cylinder and its valve (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderParams {
    /// Head-side piston area A1 (m^2).
    pub area_head_m2: f64,
    /// Rod-side annulus area A2 (m^2).
    pub area_rod_m2: f64,
    /// Equivalent moving mass m (kg).
    pub mass_kg: f64,
    /// Viscous coefficient b (N s/m).
    pub viscous_n_s_per_m: f64,
    /// Coulomb friction force (N); 0 disables it.
    pub coulomb_friction_n: f64,
    /// Velocity over which the friction's sign is smoothed (m/s).
    pub friction_velocity_scale_m_per_s: f64,
    /// Static (breakaway) friction force (N); above `coulomb_friction_n` it
    /// adds a Stribeck peak at low speed, at or below it there is none.
    pub static_friction_n: f64,
    /// Speed over which the static friction decays to Coulomb (m/s).
    pub stribeck_velocity_m_per_s: f64,
    /// Pressure response time constant T_p (s).
    pub pressure_time_constant_s: f64,
    /// Steady pressure gain k_p (Pa/V).
    pub pressure_gain_pa_per_v: f64,
    /// Velocity coefficient k_v of Eq. (3) (Pa s/m).
    pub velocity_coefficient_pa_s_per_m: f64,
    /// Absolute supply pressure p_s (Pa).
    pub supply_pressure_pa: f64,
    /// Operating (mid) absolute pressure p_0 (Pa).
    pub operating_pressure_pa: f64,
    /// Valve voltage limit |u| <= u_max (V).
    pub valve_limit_v: f64,
}

impl CylinderParams {
    /// The DESIGN.md parameter set: 10 mm bore, 3 mm rod, m = 0.3 kg, b = 3 N s/m,
    /// T_p = 30 ms, k_p = 40 kPa/V, k_v = T_p p_0 / L_c with L_c = 20 mm.
    pub fn design() -> Self {
        let bore = 0.010f64;
        let rod = 0.003f64;
        let a1 = std::f64::consts::PI * bore * bore / 4.0;
        let a2 = a1 - std::f64::consts::PI * rod * rod / 4.0;
        let t_p = 0.030;
        let p0 = 200e3;
        Self {
            area_head_m2: a1,
            area_rod_m2: a2,
            mass_kg: 0.3,
            viscous_n_s_per_m: 3.0,
            coulomb_friction_n: 0.0,
            friction_velocity_scale_m_per_s: 0.005,
            static_friction_n: 0.0,
            stribeck_velocity_m_per_s: 0.001,
            pressure_time_constant_s: t_p,
            pressure_gain_pa_per_v: 40e3,
            velocity_coefficient_pa_s_per_m: t_p * p0 / 0.020,
            supply_pressure_pa: 400e3,
            operating_pressure_pa: p0,
            valve_limit_v: 10.0,
        }
    }

    /// Generated force `f_c = p1 A1 - p2 A2` (N).
    pub fn generated_force(&self, p1_pa: f64, p2_pa: f64) -> f64 {
        p1_pa * self.area_head_m2 - p2_pa * self.area_rod_m2
    }

    /// Lowest and highest pressure deviation that keeps the absolute pressure
    /// inside `[0, p_s]` (Pa).
    pub fn pressure_bounds(&self) -> (f64, f64) {
        (
            -self.operating_pressure_pa,
            self.supply_pressure_pa - self.operating_pressure_pa,
        )
    }

    /// Largest extending and retracting force the cylinder can make (N).
    pub fn force_limits(&self) -> (f64, f64) {
        let (lo, hi) = self.pressure_bounds();
        (self.generated_force(lo, hi), self.generated_force(hi, lo))
    }

    /// Excess of static over Coulomb friction (N), 0 without stiction.
    pub fn stiction_excess_n(&self) -> f64 {
        (self.static_friction_n - self.coulomb_friction_n).max(0.0)
    }

    /// Friction force opposing velocity `v` (N): the Stribeck law
    /// `(F_c + (F_s - F_c) exp(-(v/v_st)^2)) tanh(v/v_s)`.
    pub fn friction(&self, v_m_per_s: f64) -> f64 {
        let excess = self.stiction_excess_n();
        if self.coulomb_friction_n == 0.0 && excess == 0.0 {
            return 0.0;
        }
        let sign = (v_m_per_s / self.friction_velocity_scale_m_per_s).tanh();
        let peak = if excess > 0.0 {
            excess * (-(v_m_per_s / self.stribeck_velocity_m_per_s).powi(2)).exp()
        } else {
            0.0
        };
        (self.coulomb_friction_n + peak) * sign
    }
}

/// State of one cylinder.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CylinderState {
    /// Rod displacement l from the standard posture (m).
    pub displacement_m: f64,
    /// Rod velocity l' (m/s).
    pub velocity_m_per_s: f64,
    /// Head-chamber pressure deviation p1 (Pa).
    pub p1_pa: f64,
    /// Rod-chamber pressure deviation p2 (Pa).
    pub p2_pa: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn areas_match_design() {
        let p = CylinderParams::design();
        assert!((p.area_head_m2 * 1e6 - 78.54).abs() < 0.01);
        assert!((p.area_rod_m2 * 1e6 - 71.47).abs() < 0.01);
        assert!((p.velocity_coefficient_pa_s_per_m - 3e5).abs() < 1e-6);
    }

    #[test]
    fn stiction_peaks_at_low_speed() {
        let p = CylinderParams {
            coulomb_friction_n: 0.8,
            static_friction_n: 1.2,
            friction_velocity_scale_m_per_s: 1e-4,
            stribeck_velocity_m_per_s: 2e-3,
            ..CylinderParams::design()
        };
        // Just past the smoothing speed: nearly the static force.
        assert!((p.friction(1e-3) - (0.8 + 0.4 * (-0.25f64).exp())).abs() < 1e-3);
        // Far above the Stribeck speed: Coulomb.
        assert!((p.friction(-0.02) + 0.8).abs() < 1e-6);
        assert_eq!(p.friction(0.0), 0.0);
        let no_stiction = CylinderParams {
            static_friction_n: 0.5,
            ..p
        };
        assert!((no_stiction.friction(1e-3) - 0.8).abs() < 1e-6);
    }

    #[test]
    fn design_values_by_hand() {
        let p = CylinderParams::design();
        // A1 = pi (10 mm)^2 / 4, A2 = A1 - pi (3 mm)^2 / 4.
        assert!((p.area_head_m2 - 7.853_981_6e-5).abs() < 1e-12);
        assert!((p.area_rod_m2 - 7.147_123_3e-5).abs() < 1e-12);
        assert_eq!(p.mass_kg, 0.3);
        assert_eq!(p.viscous_n_s_per_m, 3.0);
        assert_eq!(p.coulomb_friction_n, 0.0);
        assert_eq!(p.static_friction_n, 0.0);
        assert_eq!(p.pressure_time_constant_s, 0.030);
        assert_eq!(p.pressure_gain_pa_per_v, 40e3);
        // k_v = T_p p_0 / L_c = 0.03 s * 200 kPa / 20 mm.
        assert!((p.velocity_coefficient_pa_s_per_m - 3.0e5).abs() < 1e-6);
        assert_eq!(p.supply_pressure_pa, 400e3);
        assert_eq!(p.operating_pressure_pa, 200e3);
        assert_eq!(p.valve_limit_v, 10.0);
    }

    #[test]
    fn generated_force_is_p1_a1_minus_p2_a2() {
        let p = CylinderParams::design();
        let (a1, a2) = (p.area_head_m2, p.area_rod_m2);
        assert!((p.generated_force(100e3, 0.0) - 100e3 * a1).abs() < 1e-12);
        assert!((p.generated_force(0.0, 100e3) + 100e3 * a2).abs() < 1e-12);
        // 30 kPa and -20 kPa: 2.3562 N + 1.4294 N.
        let f = p.generated_force(30e3, -20e3);
        assert!((f - (30e3 * a1 + 20e3 * a2)).abs() < 1e-12, "{f}");
        assert!((f - 3.785_619).abs() < 1e-5, "{f}");
    }

    #[test]
    fn pressure_bounds_and_force_limits_by_hand() {
        let p = CylinderParams {
            supply_pressure_pa: 500e3,
            operating_pressure_pa: 150e3,
            ..CylinderParams::design()
        };
        assert_eq!(p.pressure_bounds(), (-150e3, 350e3));
        let (push, pull) = p.force_limits();
        let (a1, a2) = (p.area_head_m2, p.area_rod_m2);
        // Head side empty, rod side full, and the other way round.
        assert!((push - (-150e3 * a1 - 350e3 * a2)).abs() < 1e-9, "{push}");
        assert!((pull - (350e3 * a1 + 150e3 * a2)).abs() < 1e-9, "{pull}");
    }

    #[test]
    fn stiction_excess_is_static_minus_coulomb_never_negative() {
        let base = CylinderParams::design();
        let p = |fc: f64, fs: f64| CylinderParams {
            coulomb_friction_n: fc,
            static_friction_n: fs,
            ..base
        };
        assert!((p(0.8, 1.2).stiction_excess_n() - 0.4).abs() < 1e-12);
        assert_eq!(p(0.8, 0.5).stiction_excess_n(), 0.0);
        assert_eq!(p(0.0, 0.0).stiction_excess_n(), 0.0);
        assert!((p(0.0, 0.3).stiction_excess_n() - 0.3).abs() < 1e-12);
    }

    #[test]
    fn coulomb_friction_is_a_smoothed_sign_by_hand() {
        let p = CylinderParams {
            coulomb_friction_n: 0.5,
            friction_velocity_scale_m_per_s: 0.002,
            ..CylinderParams::design()
        };
        // F_c tanh(v / v_s): odd, 0.5 tanh(0.5) at v = v_s / 2.
        let half = 0.5 * 0.5f64.tanh();
        assert!((p.friction(0.001) - half).abs() < 1e-12);
        assert!((p.friction(-0.001) + half).abs() < 1e-12);
        assert!((p.friction(0.004) - 0.5 * 2.0f64.tanh()).abs() < 1e-12);
        assert_eq!(p.friction(0.0), 0.0);
        // Stiction alone (no Coulomb part) still gives a peak.
        let stick = CylinderParams {
            coulomb_friction_n: 0.0,
            static_friction_n: 0.3,
            stribeck_velocity_m_per_s: 0.001,
            ..p
        };
        let v = 0.0005;
        let want = 0.3 * (-(0.5f64).powi(2)).exp() * (v / 0.002f64).tanh();
        assert!(
            (stick.friction(v) - want).abs() < 1e-12,
            "{}",
            stick.friction(v)
        );
        // No friction configured: exactly zero at any speed.
        assert_eq!(CylinderParams::design().friction(0.1), 0.0);
    }
}
