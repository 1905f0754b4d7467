//! The true plant as one rigid body: the platform pose `h` is the state, so the
//! six rods always join a real pose (no forward kinematics needed, no rigidity
//! violations near singular poses).
//!
//! Each rod obeys Eq. (4), `m l'' + b l' = f_c - f_e`, with `l = IK(h)` and
//! `l' = J h'`. Summing the rods through Eq. (1) together with a small platform
//! inertia `M_p` gives
//! `(J^T m J + M_p) h'' = J^T (f_c - b l' - f_friction + f_stop) + w`,
//! where `w` is the fingertip's wrench. `M_p` keeps the system well posed even
//! where `J` is singular. End stops are stiff spring-dampers in a 1 mm cushion
//! inside the stroke. Within one control period `J` is frozen (the pose moves by
//! micrometres); the exact `IK(h)` is taken at each period's end.
//!
//! Two models of the air: [`step`] is the paper's linear Eq. (3) (the
//! controller's own model structure); [`step_model`] with a
//! [`PhysicalCylinder`] integrates each chamber's pressure from its volume
//! and the valve's orifice flow ([`crate::device::chamber`]), a lagging
//! spool, the atmosphere and the supply as bounds, and gravity on the rods
//! and the platform.

use nalgebra::Matrix6;

use crate::device::chamber::PhysicalCylinder;
use crate::device::kinematics::{Geometry, Hand, Links};
use crate::device::pneumatics::CylinderParams;

/// Stiffness of the end-stop cushion (N/m).
pub const STOP_STIFFNESS_N_PER_M: f64 = 5.0e4;
/// Damping of the end-stop cushion (N s/m).
pub const STOP_DAMPING_N_S_PER_M: f64 = 100.0;
/// Depth of the cushion inside each stroke end (m).
pub const STOP_CUSHION_M: f64 = 0.001;

/// Tilt or twist at which the spherical joints bind (rad).
pub const JOINT_LIMIT_RAD: f64 = 0.3;
/// Stiffness of the joints' binding (N m/rad).
pub const JOINT_LIMIT_STIFFNESS_N_M_PER_RAD: f64 = 20.0;
/// Damping of the joints' binding (N m s/rad).
pub const JOINT_LIMIT_DAMPING_N_M_S_PER_RAD: f64 = 0.2;

/// Lowest height of the platform centre above the base plane (m): the plate.
const PLATFORM_CLEARANCE_M: f64 = 0.015;

/// The plant's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// Hand pose (m, rad).
    pub pose: Hand,
    /// Hand velocity (m/s, rad/s).
    pub velocity: Hand,
    /// Head-chamber pressure deviations (Pa).
    pub p1_pa: Links,
    /// Rod-chamber pressure deviations (Pa).
    pub p2_pa: Links,
    /// Spool positions of the valves (-1..1; the physical model only).
    pub spool: Links,
}

impl PlantState {
    /// At rest in the standard posture.
    pub fn rest() -> Self {
        Self {
            pose: Hand::zeros(),
            velocity: Hand::zeros(),
            p1_pa: Links::zeros(),
            p2_pa: Links::zeros(),
            spool: Links::zeros(),
        }
    }

    fn add_scaled(&self, d: &PlantState, k: f64) -> PlantState {
        PlantState {
            pose: self.pose + d.pose * k,
            velocity: self.velocity + d.velocity * k,
            p1_pa: self.p1_pa + d.p1_pa * k,
            p2_pa: self.p2_pa + d.p2_pa * k,
            spool: self.spool + d.spool * k,
        }
    }

    fn is_finite(&self) -> bool {
        self.pose
            .iter()
            .chain(self.velocity.iter())
            .chain(self.p1_pa.iter())
            .chain(self.p2_pa.iter())
            .chain(self.spool.iter())
            .all(|v| v.is_finite())
    }
}

/// Platform mass and inertia (diagonal, kg and kg m^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatformInertia {
    /// Mass of the upper platform (kg).
    pub mass_kg: f64,
    /// Moment of inertia about each axis (kg m^2).
    pub inertia_kg_m2: f64,
}

impl Default for PlatformInertia {
    /// A 50 g aluminium disc of 30 mm radius.
    fn default() -> Self {
        Self {
            mass_kg: 0.05,
            inertia_kg_m2: 2.0e-5,
        }
    }
}

/// What one period of integration reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// Per leg: the rod is in its end-stop cushion.
    pub at_end_stop: [bool; 6],
    /// Non-finite substeps that were discarded (0 when healthy).
    pub numerical_resets: u64,
    /// Times the dynamics were re-linearised within the period because the
    /// pose had moved far (a violent push; 0 in normal runs).
    pub relinearisations: u32,
    /// Substeps taken at a tenth of the regular step after those (at most
    /// ten per re-linearisation).
    pub fine_substeps: u32,
    /// Time integrated (s): the period, unless a pose could not be
    /// linearised (then less, and counted in `numerical_resets`).
    pub integrated_s: f64,
}

/// Integrates the linear plant (Eq. 3-4) over `period_s` in `substeps` RK4
/// steps with valve voltages `u_v` held. `wrench(t, pose, velocity)` is the
/// fingertip's wrench.
#[allow(clippy::too_many_arguments)]
pub fn step(
    geometry: &Geometry,
    cylinder: &CylinderParams,
    platform: &PlatformInertia,
    state: &mut PlantState,
    u_v: &Links,
    supply_scale: f64,
    t0_s: f64,
    period_s: f64,
    substeps: u32,
    wrench: &dyn Fn(f64, &Hand, &Hand) -> Hand,
) -> StepReport {
    step_model(
        geometry,
        cylinder,
        None,
        platform,
        state,
        u_v,
        supply_scale,
        t0_s,
        period_s,
        substeps,
        wrench,
    )
}

/// [`step`] with the air and gravity of `physics` when given: the rod force
/// is then `(p1 - p_atm) A1 - (p2 - p_atm) A2` from absolute chamber
/// pressures (the state keeps them as deviations from `p_0`), each
/// chamber's pressure follows its volume and the valve's flow, the spools
/// lag the command, and gravity pulls on the rods (along their axes) and
/// the platform. `cylinder`'s T_p, k_p and k_v are not used then.
#[allow(clippy::too_many_arguments)]
pub fn step_model(
    geometry: &Geometry,
    cylinder: &CylinderParams,
    physics: Option<&PhysicalCylinder>,
    platform: &PlatformInertia,
    state: &mut PlantState,
    u_v: &Links,
    supply_scale: f64,
    t0_s: f64,
    period_s: f64,
    substeps: u32,
    wrench: &dyn Fn(f64, &Hand, &Hand) -> Hand,
) -> StepReport {
    let mut report = StepReport::default();
    let (stop_lo, stop_hi) = (
        geometry.stroke_min_m + STOP_CUSHION_M,
        geometry.stroke_max_m - STOP_CUSHION_M,
    );
    let p = cylinder;
    let deriv = |lin: &Linearization, t: f64, s: &PlantState| -> PlantState {
        let l = lin.l + lin.j * (s.pose - lin.h);
        let l_dot = lin.j * s.velocity;
        let mut f_rod = Links::zeros();
        let mut dp1 = Links::zeros();
        let mut dp2 = Links::zeros();
        let mut dspool = Links::zeros();
        for i in 0..6 {
            let v = l_dot[i];
            let f_c = p.generated_force(s.p1_pa[i], s.p2_pa[i]);
            let stop = if l[i] < stop_lo {
                STOP_STIFFNESS_N_PER_M * (stop_lo - l[i]) - STOP_DAMPING_N_S_PER_M * v.min(0.0)
            } else if l[i] > stop_hi {
                -STOP_STIFFNESS_N_PER_M * (l[i] - stop_hi) - STOP_DAMPING_N_S_PER_M * v.max(0.0)
            } else {
                0.0
            };
            f_rod[i] = f_c - p.viscous_n_s_per_m * v - p.friction(v) + stop;
            // The valve saturates at its own limit whatever it is told.
            let u = u_v[i].clamp(-p.valve_limit_v, p.valve_limit_v);
            if let Some(ph) = physics {
                let p0 = p.operating_pressure_pa;
                let (p1, p2) = (p0 + s.p1_pa[i], p0 + s.p2_pa[i]);
                // The atmosphere's push on the rod side and the rod's weight
                // along its axis (J's z column: the leg's direction's z).
                f_rod[i] += (p0 - ph.atmosphere_pa) * (p.area_head_m2 - p.area_rod_m2)
                    - p.mass_kg * ph.gravity_m_per_s2 * lin.j[(i, 2)];
                let x = s.spool[i];
                dspool[i] = (u / p.valve_limit_v - x) / ph.valve.spool_time_constant_s;
                let supply = p.supply_pressure_pa * supply_scale;
                let (v1, v2) = ph.chamber.volumes_m3(l[i]);
                let t_k = ph.chamber.temperature_k;
                let m1 = ph
                    .valve
                    .chamber_inflow_kg_per_s(x, p1, supply, ph.atmosphere_pa, t_k);
                let m2 = ph
                    .valve
                    .chamber_inflow_kg_per_s(-x, p2, supply, ph.atmosphere_pa, t_k);
                dp1[i] = ph
                    .chamber
                    .pressure_rate_pa_per_s(p1, v1, p.area_head_m2 * v, m1);
                dp2[i] = ph
                    .chamber
                    .pressure_rate_pa_per_s(p2, v2, -p.area_rod_m2 * v, m2);
            } else {
                let drive = p.pressure_gain_pa_per_v * u * supply_scale;
                let kv = p.velocity_coefficient_pa_s_per_m * v;
                dp1[i] = (-s.p1_pa[i] + drive - kv) / p.pressure_time_constant_s;
                dp2[i] = (-s.p2_pa[i] - drive + kv) / p.pressure_time_constant_s;
            }
        }
        let mut generalized = lin.j.transpose() * f_rod + wrench(t, &s.pose, &s.velocity);
        if let Some(ph) = physics {
            generalized[2] -= platform.mass_kg * ph.gravity_m_per_s2;
        }
        // The spherical joints bind beyond JOINT_LIMIT_RAD of tilt or twist.
        for k in 3..6 {
            let over = s.pose[k].abs() - JOINT_LIMIT_RAD;
            if over > 0.0 {
                generalized[k] -= s.pose[k].signum() * JOINT_LIMIT_STIFFNESS_N_M_PER_RAD * over
                    + JOINT_LIMIT_DAMPING_N_M_S_PER_RAD * s.velocity[k];
            }
        }
        let acc = lin.mass.solve(&generalized);
        PlantState {
            pose: s.velocity,
            velocity: acc,
            p1_pa: dp1,
            p2_pa: dp2,
            spool: dspool,
        }
    };
    let n = substeps.max(1);
    let dt = period_s / n as f64;
    let (lo, hi) = match physics {
        // Each chamber stays between the atmosphere and the supply.
        Some(ph) => (
            ph.atmosphere_pa - p.operating_pressure_pa,
            p.supply_pressure_pa - p.operating_pressure_pa,
        ),
        None => p.pressure_bounds(),
    };
    let hi = hi
        .min(p.supply_pressure_pa * supply_scale - p.operating_pressure_pa)
        .max(lo);
    let mut s = *state;
    // A pose where the mass matrix is not positive definite cannot be
    // integrated: counted as a numerical reset.
    let linearise = |pose: &Hand, report: &mut StepReport| {
        let lin = Linearization::at(geometry, cylinder, platform, pose);
        if lin.is_none() {
            report.numerical_resets += 1;
        }
        lin
    };
    let Some(mut lin) = linearise(&s.pose, &mut report) else {
        return report;
    };
    let mut t = 0.0;
    let mut fine_steps_left = 0u32;
    while t < period_s - 1e-12 {
        // Re-linearise when the pose has moved far (a violent push) and take ten
        // finer steps from there; in normal runs the platform moves micrometres
        // per period and this never fires.
        if lin.is_stale(&s.pose) {
            match linearise(&s.pose, &mut report) {
                Some(l) => lin = l,
                None => break,
            }
            report.relinearisations += 1;
            fine_steps_left = 10;
        }
        let h = if fine_steps_left > 0 {
            fine_steps_left -= 1;
            report.fine_substeps += 1;
            dt / 10.0
        } else {
            dt
        }
        .min(period_s - t);
        let t_abs = t0_s + t;
        let k1 = deriv(&lin, t_abs, &s);
        let k2 = deriv(&lin, t_abs + 0.5 * h, &s.add_scaled(&k1, 0.5 * h));
        let k3 = deriv(&lin, t_abs + 0.5 * h, &s.add_scaled(&k2, 0.5 * h));
        let k4 = deriv(&lin, t_abs + h, &s.add_scaled(&k3, h));
        let mut next = s;
        next.pose += (k1.pose + k2.pose * 2.0 + k3.pose * 2.0 + k4.pose) * (h / 6.0);
        next.velocity +=
            (k1.velocity + k2.velocity * 2.0 + k3.velocity * 2.0 + k4.velocity) * (h / 6.0);
        next.p1_pa += (k1.p1_pa + k2.p1_pa * 2.0 + k3.p1_pa * 2.0 + k4.p1_pa) * (h / 6.0);
        next.p2_pa += (k1.p2_pa + k2.p2_pa * 2.0 + k3.p2_pa * 2.0 + k4.p2_pa) * (h / 6.0);
        if physics.is_some() {
            next.spool += (k1.spool + k2.spool * 2.0 + k3.spool * 2.0 + k4.spool) * (h / 6.0);
            next.spool = next.spool.map(|x| x.clamp(-1.0, 1.0));
        }
        next.p1_pa = next.p1_pa.map(|x| x.clamp(lo, hi));
        next.p2_pa = next.p2_pa.map(|x| x.clamp(lo, hi));
        if next.is_finite() {
            if hard_stop(geometry, &mut next) {
                s = next;
            } else {
                // The projection could not place the rods on their stops (a
                // violent impact near a singular pose): stop dead where it was.
                s.velocity = Hand::zeros();
                s.p1_pa = next.p1_pa;
                s.p2_pa = next.p2_pa;
                s.spool = next.spool;
            }
        } else {
            // Never let a non-finite number into the state: stop the platform.
            report.numerical_resets += 1;
            s.velocity = Hand::zeros();
        }
        t += h;
    }
    report.integrated_s = t;
    let l = geometry.inverse_unchecked(&s.pose);
    for i in 0..6 {
        report.at_end_stop[i] = l[i] <= stop_lo || l[i] >= stop_hi;
    }
    *state = s;
    report
}

/// The cushion can be overrun by a hard push: project the pose back onto the
/// hard stops (moving only the offending legs) and remove their outward speed.
/// Returns false when it could not. Every substep goes through it; with all
/// rods inside their stroke and the platform above the plate it costs one
/// inverse kinematics and changes nothing.
fn hard_stop(geometry: &Geometry, s: &mut PlantState) -> bool {
    // The platform rests on the base plate at worst.
    let z_min = PLATFORM_CLEARANCE_M - geometry.standard_height_m;
    if s.pose[2] < z_min {
        s.pose[2] = z_min;
        s.velocity[2] = s.velocity[2].max(0.0);
    }
    for _ in 0..3 {
        let l = geometry.inverse_unchecked(&s.pose);
        let mut dl = Links::zeros();
        let mut any = false;
        for i in 0..6 {
            // Aim a nanometre inside so rounding never leaves a rod outside.
            if l[i] < geometry.stroke_min_m {
                dl[i] = geometry.stroke_min_m + 1e-9 - l[i];
                any = true;
            } else if l[i] > geometry.stroke_max_m {
                dl[i] = geometry.stroke_max_m - 1e-9 - l[i];
                any = true;
            }
        }
        if !any {
            return true;
        }
        let j = geometry.jacobian(&s.pose);
        let lu = j.lu();
        let l_dot = j * s.velocity;
        let dv = Links::from_fn(|i, _| {
            if dl[i] > 0.0 {
                -l_dot[i].min(0.0)
            } else if dl[i] < 0.0 {
                -l_dot[i].max(0.0)
            } else {
                0.0
            }
        });
        match (lu.solve(&dl), lu.solve(&dv)) {
            (Some(dh), Some(dhv))
                if dh.iter().chain(dhv.iter()).all(|v| v.is_finite())
                    && dh.fixed_rows::<3>(0).amax() < 0.002
                    && dh.fixed_rows::<3>(3).amax() < 0.02
                    && (j * (s.velocity + dhv)).amax() <= l_dot.amax() + 1e-9 =>
            {
                s.pose += dh;
                s.velocity += dhv;
            }
            _ => return false,
        }
    }
    geometry
        .check_stroke(&geometry.inverse_unchecked(&s.pose))
        .is_ok()
}

/// The plant's dynamics linearised about one pose.
struct Linearization {
    h: Hand,
    l: Links,
    j: Matrix6<f64>,
    mass: nalgebra::Cholesky<f64, nalgebra::U6>,
}

impl Linearization {
    fn at(
        geometry: &Geometry,
        cylinder: &CylinderParams,
        platform: &PlatformInertia,
        h: &Hand,
    ) -> Option<Self> {
        let j = geometry.jacobian(h);
        let mut mass = j.transpose() * j * cylinder.mass_kg;
        for k in 0..6 {
            mass[(k, k)] += if k < 3 {
                platform.mass_kg
            } else {
                platform.inertia_kg_m2
            };
        }
        Some(Self {
            h: *h,
            l: geometry.inverse_unchecked(h),
            j,
            mass: mass.cholesky()?,
        })
    }

    /// True once the pose is 0.2 mm or 2 mrad away from the linearisation point.
    fn is_stale(&self, h: &Hand) -> bool {
        let d = h - self.h;
        d.fixed_rows::<3>(0).amax() > 2e-4 || d.fixed_rows::<3>(3).amax() > 2e-3
    }
}

/// The link loads `f_e = -J^-T w` that hold wrench `w` at pose `h`, if J is regular.
pub fn link_loads(geometry: &Geometry, h: &Hand, w: &Hand) -> Option<Links> {
    let j: Matrix6<f64> = geometry.jacobian(h);
    j.transpose().lu().solve(&(-w))
}

#[cfg(test)]
mod hard_stop_tests {
    //! The projection onto the hard stops, called directly: where it puts
    //! the rods, which speeds it removes, when it refuses, and the base plate.
    use super::*;
    use crate::device::kinematics::GeometryParams;

    /// A pose moved along `dir` until its farthest rod is `beyond_m` past
    /// the stroke end that `dir` drives it to (bisection on the IK).
    fn beyond_stroke(g: &Geometry, dir: &Hand, beyond_m: f64) -> Hand {
        let over = |s: f64| {
            let l = g.inverse_unchecked(&(dir * s));
            (l.max() - g.stroke_max_m).max(g.stroke_min_m - l.min())
        };
        // Up to 60 mm along `dir`: past the 25 mm stroke ends, short of the
        // base plate's turn-around where rods lengthen again.
        let (mut lo, mut hi) = (0.0, 0.06 / dir.fixed_rows::<3>(0).norm());
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if over(mid) < beyond_m {
                lo = mid
            } else {
                hi = mid
            }
        }
        dir * lo
    }

    fn projected(g: &Geometry, pose: Hand, velocity: Hand) -> (bool, PlantState, PlantState) {
        let before = PlantState {
            pose,
            velocity,
            ..PlantState::rest()
        };
        let mut after = before;
        let ok = hard_stop(g, &mut after);
        (ok, before, after)
    }

    #[test]
    fn offending_rods_land_a_nanometre_inside_and_lose_only_their_outward_speed() {
        let g = Geometry::new(&GeometryParams::default());
        // Up and sideways: some rods beyond the top end, the others inside,
        // moving both ways.
        let velocity = Hand::new(0.02, -0.01, 0.005, 0.0, 0.0, 1.0);
        for (dir, top) in [
            (Hand::new(0.4, 0.0, 1.0, 0.0, 0.0, 0.0), true),
            (Hand::new(0.4, 0.0, -1.0, 0.0, 0.0, 0.0), false),
        ] {
            let pose = beyond_stroke(&g, &dir, 0.5e-3);
            let v = if top { velocity } else { -velocity };
            let (ok, before, after) = projected(&g, pose, v);
            assert!(ok, "top {top}");
            let (l0, l1) = (
                g.inverse_unchecked(&before.pose),
                g.inverse_unchecked(&after.pose),
            );
            let (v0, v1) = (
                g.jacobian(&before.pose) * before.velocity,
                g.jacobian(&after.pose) * after.velocity,
            );
            let (mut out, mut inside_in, mut inside_out) = (0, 0, 0);
            for i in 0..6 {
                let end = if top { g.stroke_max_m } else { g.stroke_min_m };
                let beyond = if top { l0[i] > end } else { l0[i] < end };
                if beyond {
                    out += 1;
                    // On the stop, inside it (the linear projection step
                    // lands within a micrometre from 0.5 mm out).
                    let inside = if top { end - l1[i] } else { l1[i] - end };
                    assert!((0.0..1e-5).contains(&inside), "leg {i}: {inside} m inside");
                    // Its outward speed is gone.
                    // (Removed at the old pose's Jacobian: what is left at
                    // the new one is micrometres per second.)
                    assert!(
                        if top { v1[i] <= 1e-4 } else { v1[i] >= -1e-4 },
                        "leg {i}: {}",
                        v1[i]
                    );
                } else {
                    assert!(
                        (g.stroke_min_m..=g.stroke_max_m).contains(&l1[i]),
                        "leg {i}"
                    );
                    if v0[i] < -1e-3 {
                        inside_in += 1
                    } else if v0[i] > 1e-3 {
                        inside_out += 1
                    }
                }
            }
            assert!((1..6).contains(&out), "top {top}: {out} legs beyond");
            assert!(
                inside_in >= 1 && inside_out >= 1,
                "top {top}: inside rods {inside_in}/{inside_out}"
            );
            // Only the offending rods' speeds change (to what the second
            // projection step's Jacobian leaves: micrometres per second).
            let j0 = g.jacobian(&before.pose);
            let changed = j0 * (after.velocity - before.velocity);
            for i in 0..6 {
                let beyond = if top {
                    l0[i] > g.stroke_max_m
                } else {
                    l0[i] < g.stroke_min_m
                };
                if !beyond {
                    assert!(
                        changed[i].abs() < 5e-5,
                        "top {top}, inside leg {i} changed by {}",
                        changed[i]
                    );
                }
            }
        }
    }

    #[test]
    fn a_rod_just_past_its_stop_is_aimed_a_nanometre_inside() {
        // 1 um out the linear step is exact to far below a nanometre, so
        // where it lands is where it aims: 1 nm inside either end.
        let g = Geometry::new(&GeometryParams::default());
        for (dz, top) in [(1.0, true), (-1.0, false)] {
            let pose = beyond_stroke(&g, &Hand::new(0.1, 0.0, dz, 0.0, 0.0, 0.0), 1e-6);
            let (ok, before, after) = projected(&g, pose, Hand::zeros());
            let (l0, l1) = (
                g.inverse_unchecked(&before.pose),
                g.inverse_unchecked(&after.pose),
            );
            assert!(ok, "top {top}: {l0:?} -> {l1:?}");
            let end = if top { g.stroke_max_m } else { g.stroke_min_m };
            let past = |l: &Links, i: usize| if top { l[i] - end } else { end - l[i] };
            // The rod farthest past the end.
            let worst = (0..6)
                .max_by(|&a, &b| past(&l0, a).total_cmp(&past(&l0, b)))
                .unwrap();
            assert!(past(&l0, worst) > 0.5e-6, "top {top}: {l0:?}");
            let inside = -past(&l1, worst);
            assert!(
                (0.5e-9..1.5e-9).contains(&inside),
                "top {top}: {inside} m inside"
            );
        }
    }

    #[test]
    fn a_pose_far_beyond_the_stops_is_refused() {
        // 10 mm past the stroke end: a projection step over 2 mm is refused,
        // and the plant then stops the platform dead instead.
        let g = Geometry::new(&GeometryParams::default());
        let pose = beyond_stroke(&g, &Hand::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0), 10e-3);
        let (ok, _, _) = projected(&g, pose, Hand::zeros());
        assert!(!ok);
        // Just past it: accepted.
        let pose = beyond_stroke(&g, &Hand::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0), 0.2e-3);
        assert!(projected(&g, pose, Hand::zeros()).0);
    }

    #[test]
    fn the_platform_rests_on_the_base_plate_at_worst() {
        // A low platform (25 mm standard height): the plate, 15 mm above the
        // base, is 10 mm below the standard posture, inside the rods' stroke.
        let g = Geometry::new(&GeometryParams {
            standard_height_m: 0.025,
            ..GeometryParams::default()
        });
        let z_min = PLATFORM_CLEARANCE_M - g.standard_height_m;
        let pose = Hand::new(0.0, 0.0, z_min - 1e-3, 0.0, 0.0, 0.0);
        assert!(
            g.check_stroke(&g.inverse_unchecked(&pose)).is_ok(),
            "rods inside"
        );
        let (ok, _, after) = projected(&g, pose, Hand::new(0.0, 0.0, -0.1, 0.0, 0.0, 0.0));
        assert!(ok);
        assert_eq!(after.pose[2], z_min);
        assert_eq!(after.velocity[2], 0.0, "the plate stops the fall");
        // Rising off the plate is not hindered.
        let (_, _, up) = projected(&g, pose, Hand::new(0.0, 0.0, 0.1, 0.0, 0.0, 0.0));
        assert_eq!(up.velocity[2], 0.1);
    }
}
