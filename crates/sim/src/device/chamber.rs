//! The physical pneumatics of one cylinder: chamber volumes that change with
//! the rod, polytropic air, and the valve as an orifice with a lagging spool.
//!
//! After Richer & Hurmuzlu, "A high performance pneumatic force actuator
//! system", ASME J. Dyn. Sys. Meas. Control 122 (2000), per chamber `i`:
//!
//! - volume `V_i = A_i (x_i + L_dead)`, `x_1 = l - l_min`, `x_2 = l_max - l`;
//! - pressure `dp_i/dt = (n / V_i) (R T m_dot_i - p_i dV_i/dt)`, `n` the
//!   polytropic index (1 isothermal .. 1.4 adiabatic);
//! - valve flow as an orifice after ISO 6358: upstream `p_u`, downstream
//!   `p_d`, sonic conductance `C`, critical ratio `b`:
//!   `m_dot = C rho_0 p_u sqrt(T_0 / T)` when `p_d / p_u <= b` (choked),
//!   times `sqrt(1 - ((p_d/p_u - b) / (1 - b))^2)` above it (subsonic). The
//!   valve's rated flow (normal litres per minute, choked from the supply)
//!   sets `C`;
//! - each chamber fills from the supply and empties to the atmosphere, so its
//!   pressure stays between them;
//! - the spool follows the command with its own first-order lag.
//!
//! The valve is a proportional 5/3 valve with an underlapped spool: at the
//! centre each chamber is open a little to the supply and a little to the
//! exhaust, so it settles at an operating pressure and a command shifts it;
//! this is the behaviour the paper's Eq. (3) linearises (a steady pressure
//! gain `k_p` and a relaxation `-p / T_p`). [`Valve::calibrated`] chooses the
//! two underlaps from the operating pressure and the steady gain at the
//! centre; `T_p` and `k_v` then follow from the volumes and depend on the
//! rod position ([`Chamber::linearised`]).

/// Gas constant of air (J/(kg K)).
pub const R_AIR_J_PER_KG_K: f64 = 287.0;
/// ISO 6358 reference temperature (K).
pub const T_REF_K: f64 = 293.15;
/// ISO 6358 reference density of air (kg/m^3), at 100 kPa and `T_REF_K`.
pub const RHO_REF_KG_PER_M3: f64 = 1.185;
/// Standard atmosphere (Pa, absolute).
pub const ATMOSPHERE_PA: f64 = 101_325.0;

/// ISO 6358's flow function: the mass flow through an orifice as a fraction
/// of its choked flow, at pressure ratio `r = p_d / p_u` (0..1) and critical
/// ratio `b`. 1 when choked (`r <= b`), falling to 0 at `r = 1`.
pub fn flow_fraction(r: f64, b: f64) -> f64 {
    if r <= b {
        1.0
    } else if r >= 1.0 {
        0.0
    } else {
        let q = (r - b) / (1.0 - b);
        (1.0 - q * q).sqrt()
    }
}

/// d(flow_fraction)/dr (1/1): 0 when choked.
fn flow_fraction_slope(r: f64, b: f64) -> f64 {
    if r <= b || r >= 1.0 {
        0.0
    } else {
        let q = (r - b) / (1.0 - b);
        -q / ((1.0 - b) * (1.0 - q * q).sqrt())
    }
}

/// Mass flow (kg/s) from `p_a` to `p_b` (absolute, Pa) through an orifice of
/// sonic conductance `c_m3_per_s_pa` (ISO 6358, at the reference density) and
/// critical ratio `b`, with the air at `t_k`: positive from a to b, negative
/// when the flow runs back.
pub fn orifice_mass_flow_kg_per_s(c_m3_per_s_pa: f64, b: f64, p_a: f64, p_b: f64, t_k: f64) -> f64 {
    let (p_u, p_d, sign) = if p_a >= p_b {
        (p_a, p_b, 1.0)
    } else {
        (p_b, p_a, -1.0)
    };
    if !(p_u > 0.0) {
        return 0.0;
    }
    sign * c_m3_per_s_pa
        * RHO_REF_KG_PER_M3
        * p_u
        * (T_REF_K / t_k).sqrt()
        * flow_fraction(p_d / p_u, b)
}

/// The sonic conductance (m^3/(s Pa)) of a valve whose rated flow is
/// `rated_nl_per_min` normal litres per minute, choked from `supply_pa`
/// (absolute) at the reference temperature.
pub fn sonic_conductance_m3_per_s_pa(rated_nl_per_min: f64, supply_pa: f64) -> f64 {
    rated_nl_per_min * 1e-3 / 60.0 / supply_pa
}

/// The valve of one cylinder: an underlapped proportional spool.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Valve {
    /// Sonic conductance of one fully open path (m^3/(s Pa)).
    pub conductance_m3_per_s_pa: f64,
    /// ISO 6358 critical pressure ratio of each path.
    pub critical_ratio: f64,
    /// Opening of each chamber's supply path at the centre, as a fraction of
    /// the full opening (the supply-side underlap).
    pub supply_underlap: f64,
    /// Opening of each chamber's exhaust path at the centre (fraction).
    pub exhaust_underlap: f64,
    /// Time constant of the spool's response to the command (s).
    pub spool_time_constant_s: f64,
}

impl Valve {
    /// The supply and exhaust openings (fractions of a full path) of the head
    /// chamber at spool position `x` (-1..1, +1 fully towards the head
    /// chamber's supply); the rod chamber's are those at `-x`.
    pub fn openings(&self, x: f64) -> (f64, f64) {
        (
            (self.supply_underlap + x).max(0.0),
            (self.exhaust_underlap - x).max(0.0),
        )
    }

    /// Net mass flow into a chamber at absolute pressure `p_pa` (kg/s), spool
    /// at `x` as seen from that chamber, supply `supply_pa`, exhaust to
    /// `atmosphere_pa`, air at `t_k`.
    pub fn chamber_inflow_kg_per_s(
        &self,
        x: f64,
        p_pa: f64,
        supply_pa: f64,
        atmosphere_pa: f64,
        t_k: f64,
    ) -> f64 {
        let (s, e) = self.openings(x);
        let c = self.conductance_m3_per_s_pa;
        let b = self.critical_ratio;
        s * orifice_mass_flow_kg_per_s(c, b, supply_pa, p_pa, t_k)
            - e * orifice_mass_flow_kg_per_s(c, b, p_pa, atmosphere_pa, t_k)
    }

    /// The valve whose chambers settle at `operating_pa` with the spool
    /// centred and whose steady pressure gain there is
    /// `gain_pa_per_unit` per unit of spool travel, given the full-path
    /// conductance, critical ratio and spool lag. The two conditions are
    /// linear in the underlaps:
    ///
    /// - balance: `s Q_s(p0) = e Q_e(p0)`, `Q_s = p_s phi(p0/p_s)`,
    ///   `Q_e = p0 phi(p_atm/p0)`;
    /// - gain: `(Q_s + Q_e) / (s G_s + e G_e) = k`, with the pressure
    ///   sensitivities `G_s = -phi'(p0/p_s)`,
    ///   `G_e = phi(p_atm/p0) - (p_atm/p0) phi'(p_atm/p0)`.
    ///
    /// `None` when no positive underlaps meet them.
    pub fn calibrated(
        conductance_m3_per_s_pa: f64,
        critical_ratio: f64,
        spool_time_constant_s: f64,
        supply_pa: f64,
        atmosphere_pa: f64,
        operating_pa: f64,
        gain_pa_per_unit: f64,
    ) -> Option<Self> {
        let b = critical_ratio;
        let (rs, re) = (operating_pa / supply_pa, atmosphere_pa / operating_pa);
        let q_s = supply_pa * flow_fraction(rs, b);
        let q_e = operating_pa * flow_fraction(re, b);
        let g_s = -flow_fraction_slope(rs, b);
        let g_e = flow_fraction(re, b) - re * flow_fraction_slope(re, b);
        if !(q_e > 0.0 && gain_pa_per_unit > 0.0) {
            return None;
        }
        let ratio = q_s / q_e; // e = ratio * s
        let s = (q_s + q_e) / gain_pa_per_unit / (g_s + ratio * g_e);
        let e = ratio * s;
        (s > 0.0 && e > 0.0 && s.is_finite() && e.is_finite()).then_some(Self {
            conductance_m3_per_s_pa,
            critical_ratio,
            supply_underlap: s,
            exhaust_underlap: e,
            spool_time_constant_s,
        })
    }
}

/// The air side of one cylinder: both chambers' geometry and the gas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chamber {
    /// Head-side piston area A1 (m^2).
    pub area_head_m2: f64,
    /// Rod-side annulus area A2 (m^2).
    pub area_rod_m2: f64,
    /// Rod displacement at the fully retracted end (m).
    pub stroke_min_m: f64,
    /// Rod displacement at the fully extended end (m).
    pub stroke_max_m: f64,
    /// Dead volume of each chamber (ports, tubes) as a length of cylinder (m).
    pub dead_length_m: f64,
    /// Polytropic index n (1 isothermal .. 1.4 adiabatic).
    pub polytropic_index: f64,
    /// Air temperature (K).
    pub temperature_k: f64,
}

impl Chamber {
    /// Volumes of the head and rod chambers (m^3) at rod displacement `l_m`
    /// (clamped to the stroke: the piston never leaves the cylinder).
    pub fn volumes_m3(&self, l_m: f64) -> (f64, f64) {
        let l = l_m.clamp(self.stroke_min_m, self.stroke_max_m);
        (
            self.area_head_m2 * (l - self.stroke_min_m + self.dead_length_m),
            self.area_rod_m2 * (self.stroke_max_m - l + self.dead_length_m),
        )
    }

    /// `dp/dt` (Pa/s) of a chamber of volume `v_m3` changing at `dv_m3_per_s`,
    /// at absolute pressure `p_pa`, with net inflow `m_dot_kg_per_s`.
    pub fn pressure_rate_pa_per_s(
        &self,
        p_pa: f64,
        v_m3: f64,
        dv_m3_per_s: f64,
        m_dot_kg_per_s: f64,
    ) -> f64 {
        self.polytropic_index / v_m3
            * (R_AIR_J_PER_KG_K * self.temperature_k * m_dot_kg_per_s - p_pa * dv_m3_per_s)
    }

    /// Eq. (3)'s parameters of this chamber pair and valve linearised at rod
    /// displacement `l_m`, the spool centred and both chambers at
    /// `operating_pa`: the head chamber's `(T_p (s), k_p (Pa per unit of
    /// spool travel), k_v (Pa s/m))`. For small motions about that point
    /// `T_p dp1/dt = -p1 + k_p x - k_v l'`, the paper's form.
    pub fn linearised(
        &self,
        valve: &Valve,
        l_m: f64,
        supply_pa: f64,
        atmosphere_pa: f64,
        operating_pa: f64,
    ) -> (f64, f64, f64) {
        let (v1, _) = self.volumes_m3(l_m);
        let t = self.temperature_k;
        let flow =
            |x: f64, p: f64| valve.chamber_inflow_kg_per_s(x, p, supply_pa, atmosphere_pa, t);
        let dp = operating_pa * 1e-6;
        let dx = 1e-6;
        // Conductance -d(m_dot)/dp and flow gain d(m_dot)/dx, central differences.
        let g = -(flow(0.0, operating_pa + dp) - flow(0.0, operating_pa - dp)) / (2.0 * dp);
        let q = (flow(dx, operating_pa) - flow(-dx, operating_pa)) / (2.0 * dx);
        let capacity = v1 / (self.polytropic_index * R_AIR_J_PER_KG_K * t);
        let t_p = capacity / g;
        let k_p = q / g;
        // The volume term: (n p0 A1 / V1) l' = (k_v / T_p) l'.
        let k_v = t_p * self.polytropic_index * operating_pa * self.area_head_m2 / v1;
        (t_p, k_p, k_v)
    }
}

/// Everything the physical plant adds to a cylinder's [`CylinderParams`]
/// (areas, mass, friction, supply, operating pressure, valve limit): the
/// chambers, the valve, the atmosphere and gravity.
///
/// [`CylinderParams`]: crate::device::pneumatics::CylinderParams
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalCylinder {
    /// Both chambers and the gas.
    pub chamber: Chamber,
    /// The valve.
    pub valve: Valve,
    /// Absolute pressure the chambers exhaust to (Pa).
    pub atmosphere_pa: f64,
    /// Gravity (m/s^2), along -z of the base frame.
    pub gravity_m_per_s2: f64,
}

impl PhysicalCylinder {
    /// Eq. (3)'s `(T_p (s), k_p (Pa per unit of spool travel), k_v (Pa s/m))`
    /// of the head chamber at mid-stroke and `cylinder`'s operating and
    /// supply pressure ([`Chamber::linearised`]).
    pub fn linearised_mid(
        &self,
        cylinder: &crate::device::pneumatics::CylinderParams,
    ) -> (f64, f64, f64) {
        let mid = 0.5 * (self.chamber.stroke_min_m + self.chamber.stroke_max_m);
        self.chamber.linearised(
            &self.valve,
            mid,
            cylinder.supply_pressure_pa,
            self.atmosphere_pa,
            cylinder.operating_pressure_pa,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chamber() -> Chamber {
        let a1 = std::f64::consts::PI * 0.010f64.powi(2) / 4.0;
        Chamber {
            area_head_m2: a1,
            area_rod_m2: a1 - std::f64::consts::PI * 0.003f64.powi(2) / 4.0,
            stroke_min_m: -0.025,
            stroke_max_m: 0.025,
            dead_length_m: 0.1,
            polytropic_index: 1.2,
            temperature_k: T_REF_K,
        }
    }

    /// The rated point: a fully open path from 400 kPa to the atmosphere is
    /// choked (101.3/400 = 0.25 < b) and passes the rated 50 Nl/min, i.e.
    /// 50e-3/60 m^3/s x 1.185 kg/m^3 = 9.875e-4 kg/s.
    #[test]
    fn choked_flow_at_the_rated_point_is_the_rated_flow() {
        let c = sonic_conductance_m3_per_s_pa(50.0, 400e3);
        assert!((c - 2.0833e-9).abs() < 1e-13, "{c}");
        let m = orifice_mass_flow_kg_per_s(c, 0.4, 400e3, ATMOSPHERE_PA, T_REF_K);
        assert!((m - 9.875e-4).abs() < 1e-9, "{m}");
        // Choked: the downstream pressure does not matter below b.
        let m2 = orifice_mass_flow_kg_per_s(c, 0.4, 400e3, 150e3, T_REF_K);
        assert_eq!(m, m2);
        // Reversed pressures reverse the flow.
        let back = orifice_mass_flow_kg_per_s(c, 0.4, ATMOSPHERE_PA, 400e3, T_REF_K);
        assert_eq!(back, -m);
    }

    /// Subsonic: at r = 0.7 with b = 0.4, q = 0.5, the fraction is
    /// sqrt(1 - 0.25) = 0.8660; at r = 1 no flow.
    #[test]
    fn subsonic_flow_follows_the_iso_ellipse() {
        assert!((flow_fraction(0.7, 0.4) - 0.75f64.sqrt()).abs() < 1e-12);
        assert_eq!(flow_fraction(0.3, 0.4), 1.0);
        assert_eq!(flow_fraction(1.0, 0.4), 0.0);
        let c = sonic_conductance_m3_per_s_pa(50.0, 400e3);
        let m = orifice_mass_flow_kg_per_s(c, 0.4, 400e3, 280e3, T_REF_K);
        assert!((m - 9.875e-4 * 0.75f64.sqrt()).abs() < 1e-9, "{m}");
        // A warmer gas passes less mass: sqrt(T0/T).
        let hot = orifice_mass_flow_kg_per_s(c, 0.4, 400e3, ATMOSPHERE_PA, 2.0 * T_REF_K);
        assert!((hot - 9.875e-4 / 2f64.sqrt()).abs() < 1e-9);
    }

    /// A closed chamber (no volume change) filled at 1e-4 kg/s: dp/dt =
    /// n R T m_dot / V. At mid-stroke V1 = 78.54 mm^2 x (25 + 100) mm =
    /// 9.817e-6 m^3, so 1.2 x 287 x 293.15 x 1e-4 / 9.817e-6 = 1.0285e6 Pa/s.
    #[test]
    fn closed_chamber_pressure_rise_is_n_r_t_mdot_over_v() {
        let c = chamber();
        let (v1, v2) = c.volumes_m3(0.0);
        assert!((v1 - 9.8175e-6).abs() < 1e-9, "{v1}");
        assert!((v2 - c.area_rod_m2 * 0.125).abs() < 1e-15);
        let rate = c.pressure_rate_pa_per_s(200e3, v1, 0.0, 1e-4);
        let want = 1.2 * 287.0 * T_REF_K * 1e-4 / v1;
        assert!((rate - want).abs() < 1e-6 * want, "{rate} vs {want}");
        assert!((rate - 1.0285e6).abs() < 1e3, "{rate}");
        // A sealed chamber compressed by the rod: dp/dt = -n p dV/dt / V.
        let squeeze = c.pressure_rate_pa_per_s(200e3, v1, -1e-6, 0.0);
        assert!((squeeze - 1.2 * 200e3 * 1e-6 / v1).abs() < 1e-6);
    }

    fn valve() -> Valve {
        Valve::calibrated(
            sonic_conductance_m3_per_s_pa(50.0, 400e3),
            0.4,
            0.003,
            400e3,
            ATMOSPHERE_PA,
            200e3,
            400e3,
        )
        .unwrap()
    }

    /// The calibrated valve holds a centred chamber at the operating pressure
    /// and its steady gain is the one asked.
    #[test]
    fn the_calibrated_valve_settles_at_the_operating_pressure_with_the_gain_asked() {
        let v = valve();
        let flow = |x: f64, p: f64| v.chamber_inflow_kg_per_s(x, p, 400e3, ATMOSPHERE_PA, T_REF_K);
        assert!(flow(0.0, 200e3).abs() < 1e-12, "{}", flow(0.0, 200e3));
        let (_, k_p, _) = chamber().linearised(&v, 0.0, 400e3, ATMOSPHERE_PA, 200e3);
        assert!((k_p - 400e3).abs() < 1e-3 * 400e3, "{k_p}");
        // Above the operating pressure a centred chamber empties, below it fills.
        assert!(flow(0.0, 250e3) < 0.0 && flow(0.0, 150e3) > 0.0);
    }

    /// The exhaust floor and the supply ceiling: with the spool fully to the
    /// exhaust a chamber above the atmosphere empties and one at the
    /// atmosphere stays there (no flow across equal pressures); fully to
    /// the supply, a chamber at the supply gets nothing more from it.
    #[test]
    fn chambers_stay_between_atmosphere_and_supply() {
        let v = valve();
        let t = T_REF_K;
        // x = -1: head chamber's supply opening max(s - 1, 0) = 0 (s < 1).
        assert!(v.supply_underlap < 1.0);
        let (s, e) = v.openings(-1.0);
        assert_eq!(s, 0.0);
        assert!(e > 0.0);
        assert!(v.chamber_inflow_kg_per_s(-1.0, 150e3, 400e3, ATMOSPHERE_PA, t) < 0.0);
        assert_eq!(
            v.chamber_inflow_kg_per_s(-1.0, ATMOSPHERE_PA, 400e3, ATMOSPHERE_PA, t),
            0.0
        );
        // Integrate a closed chamber from 300 kPa with the spool to the
        // exhaust: it falls to the atmosphere and never below.
        let c = chamber();
        let (v1, _) = c.volumes_m3(0.0);
        let mut p = 300e3;
        for _ in 0..200_000 {
            p += 1e-6
                * c.pressure_rate_pa_per_s(
                    p,
                    v1,
                    0.0,
                    v.chamber_inflow_kg_per_s(-1.0, p, 400e3, ATMOSPHERE_PA, t),
                );
            assert!(p >= ATMOSPHERE_PA - 1.0, "{p}");
        }
        assert!((p - ATMOSPHERE_PA).abs() < 100.0, "{p}");
        // Fully to the supply: it rises towards the supply and never above.
        for _ in 0..200_000 {
            p += 1e-6
                * c.pressure_rate_pa_per_s(
                    p,
                    v1,
                    0.0,
                    v.chamber_inflow_kg_per_s(1.0, p, 400e3, ATMOSPHERE_PA, t),
                );
            assert!(p <= 400e3 + 1.0, "{p}");
        }
        assert!(p > 300e3, "{p}");
    }

    /// The linearisation's time constant is the chamber's capacity over the
    /// valve's conductance, grows with the head chamber's volume, and its
    /// k_v is n p0 T_p A1 / V1.
    #[test]
    fn linearised_time_constant_grows_with_the_chamber() {
        let c = chamber();
        let v = valve();
        let (t_mid, _, kv_mid) = c.linearised(&v, 0.0, 400e3, ATMOSPHERE_PA, 200e3);
        let (t_out, _, _) = c.linearised(&v, 0.02, 400e3, ATMOSPHERE_PA, 200e3);
        let (t_in, _, _) = c.linearised(&v, -0.02, 400e3, ATMOSPHERE_PA, 200e3);
        assert!(t_in < t_mid && t_mid < t_out, "{t_in} {t_mid} {t_out}");
        // V1 at 45 mm over at 5 mm of cylinder (+100 mm dead): 145/105.
        assert!((t_out / t_in - 145.0 / 105.0).abs() < 1e-9);
        let (v1, _) = c.volumes_m3(0.0);
        assert!((kv_mid - t_mid * 1.2 * 200e3 * c.area_head_m2 / v1).abs() < 1e-9 * kv_mid);
    }
}
