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

/// Time derivative of the cylinder state for valve voltage `u_v`, supply-pressure
/// scale `supply_scale` (1 = nominal supply) and link load `load_n` (f_e).
pub fn derivative(
    p: &CylinderParams,
    s: &CylinderState,
    u_v: f64,
    supply_scale: f64,
    load_n: f64,
) -> CylinderState {
    let v = s.velocity_m_per_s;
    let drive = p.pressure_gain_pa_per_v * u_v * supply_scale;
    let kv = p.velocity_coefficient_pa_s_per_m * v;
    let dp1 = (-s.p1_pa + drive - kv) / p.pressure_time_constant_s;
    let dp2 = (-s.p2_pa - drive + kv) / p.pressure_time_constant_s;
    let f_c = p.generated_force(s.p1_pa, s.p2_pa);
    let acc = (f_c - p.viscous_n_s_per_m * v - p.friction(v) - load_n) / p.mass_kg;
    CylinderState {
        displacement_m: v,
        velocity_m_per_s: acc,
        p1_pa: dp1,
        p2_pa: dp2,
    }
}

impl CylinderState {
    /// `self + k * d`.
    pub fn add_scaled(&self, d: &CylinderState, k: f64) -> CylinderState {
        CylinderState {
            displacement_m: self.displacement_m + k * d.displacement_m,
            velocity_m_per_s: self.velocity_m_per_s + k * d.velocity_m_per_s,
            p1_pa: self.p1_pa + k * d.p1_pa,
            p2_pa: self.p2_pa + k * d.p2_pa,
        }
    }

    /// Keeps the state physical: absolute pressures in `[0, supply]` and the rod
    /// inside its stroke (an inelastic end stop). Returns true when the rod sits
    /// on an end stop.
    pub fn enforce_limits(
        &mut self,
        p: &CylinderParams,
        supply_scale: f64,
        stroke_min_m: f64,
        stroke_max_m: f64,
    ) -> bool {
        let lo = -p.operating_pressure_pa;
        let hi = p.supply_pressure_pa * supply_scale - p.operating_pressure_pa;
        self.p1_pa = self.p1_pa.clamp(lo, hi.max(lo));
        self.p2_pa = self.p2_pa.clamp(lo, hi.max(lo));
        let mut at_stop = false;
        if self.displacement_m <= stroke_min_m {
            self.displacement_m = stroke_min_m;
            self.velocity_m_per_s = self.velocity_m_per_s.max(0.0);
            at_stop = true;
        } else if self.displacement_m >= stroke_max_m {
            self.displacement_m = stroke_max_m;
            self.velocity_m_per_s = self.velocity_m_per_s.min(0.0);
            at_stop = true;
        }
        at_stop
    }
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
    fn steady_pressure_follows_gain() {
        let p = CylinderParams::design();
        let mut s = CylinderState::default();
        let dt = 1e-4;
        for _ in 0..5000 {
            let d = derivative(&p, &s, 1.0, 1.0, 0.0);
            s = s.add_scaled(&d, dt);
            s.velocity_m_per_s = 0.0; // hold the rod
            s.displacement_m = 0.0;
        }
        assert!((s.p1_pa - 40e3).abs() < 50.0, "p1 {}", s.p1_pa);
        assert!((s.p2_pa + 40e3).abs() < 50.0, "p2 {}", s.p2_pa);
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
    fn limits_clamp_pressure_and_stroke() {
        let p = CylinderParams::design();
        let mut s = CylinderState {
            displacement_m: 0.03,
            velocity_m_per_s: 0.1,
            p1_pa: 1e6,
            p2_pa: -1e6,
        };
        assert!(s.enforce_limits(&p, 1.0, -0.025, 0.025));
        assert_eq!(s.displacement_m, 0.025);
        assert_eq!(s.velocity_m_per_s, 0.0);
        assert_eq!(s.p1_pa, 200e3);
        assert_eq!(s.p2_pa, -200e3);
    }
}
