//! The sampled-data controller: disturbance observer per link (Fig. 3's P_n),
//! compliance feedback through `J^T` and `K^-1`, the position loop that follows
//! Eq. (5), and the force-generation loop of Fig. 4.

use nalgebra::Matrix6;

use crate::control::detect::{DetectorConfig, FaultDetector};
use crate::control::fault::{Fault, Reaction};
pub use crate::control::measurement::Measurement;
use crate::control::velocity_filter::{SensorSteps, VelocityFilter, VelocityState};
use crate::device::kinematics::{Geometry, Hand, Links};
use crate::device::pneumatics::CylinderParams;
use crate::device::sensors::Quantizer;
use crate::world::field::StiffnessField;

/// Time over which the displayed compliance ramps to rigid after a fault (s).
pub const RIGID_RAMP_S: f64 = 0.5;
/// Time over which it ramps back once the fault has cleared (s): slower, so
/// the return to where the field puts the fingertip is gentle.
pub const RELEASE_RAMP_S: f64 = 3.0;
/// Smallest supply fraction the valve command is compensated for.
const MIN_SUPPLY_COMPENSATION: f64 = 0.2;

/// The time constant of the filtered `l_r'` feed-forward
/// ([`ControlParams::reference_velocity_filter_s`]) that `identify --family`
/// also reports with (s): chosen on fig7-mismatch and the tuning plants (50,
/// 100 and 200 ms tried; 20 ms made fig8 oscillate), never on the family.
pub const REFERENCE_VELOCITY_FILTER_S: f64 = 0.1;

/// Default poles of Eq. (5) about the rotational axes (rad/s,
/// [`ControlParams::rotation_poles_rad_per_s`]), with the ramp observer and
/// T_q = 30 ms. Chosen in the loop model and the nonlinear simulation
/// (`examples/axis_design.rs`, `examples/torque_ramp.rs`) on fig7's device
/// with a 0.2 N m torque ramped in over 1 s at 50 N m/rad, and on
/// fig7-mismatch with its true model (Coulomb friction 0.8 N compensated):
/// 45 rad/s lets yaw swing to 8.8 mrad; 55 rad/s and above sets the
/// friction-compensated rods into a rotational limit cycle (18.7 %
/// stiffness error, 4.4 % at 50); 60 rad/s with T_q 45 ms swings yaw least
/// on the frictionless device (7.3 mrad) but shares that limit cycle.
pub const ROTATION_POLES_RAD_PER_S: [f64; 3] = [50.0; 3];

/// Default T_q about the rotational axes (s,
/// [`ControlParams::rotation_observer_time_constant_s`]): the yaw swing
/// grows with T_q^2 (8.2 mrad at 35 ms), the scatter at rest with 1/T_q
/// (0.33 mrad at 25 ms).
pub const ROTATION_OBSERVER_TIME_CONSTANT_S: f64 = 0.030;

/// Controller settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlParams {
    /// Sampling period T_s (s).
    pub sample_period_s: f64,
    /// Time constant the force loop imposes on f_c, T_pn (s).
    pub force_time_constant_s: f64,
    /// Real poles of the reference model Eq. (5) (rad/s, positive).
    pub reference_poles_rad_per_s: [f64; 3],
    /// Observer filter time constant T_q (s).
    pub observer_time_constant_s: f64,
    /// Compliance feedback on (off: a plain position servo at `h_0`).
    pub compliance_enabled: bool,
    /// Observer feed-forward of the estimated load into the force reference.
    pub feedforward_enabled: bool,
    /// Time constant of the filtered derivative of `l_r` fed forward through
    /// the position loop's velocity gain (s); 0: off, Eq. (5) as the paper
    /// has it. On, the platform follows a moving reference with far less
    /// lag (fig7's stiffness error 1.77 -> 0.56 % at 100 ms), and the
    /// smallest stable displayed stiffness rises (0.105 -> 0.161 N/mm at
    /// fig7's design point).
    pub reference_velocity_filter_s: f64,
    /// Real poles of Eq. (5) about the rotational axes phi, theta, psi
    /// (rad/s). The position loop runs in the platform's pose coordinates
    /// (`J^-1` of the link quantities), each axis with its own gains: a rod's
    /// leverage about yaw is 11 mm/rad, so at the translations' 30 rad/s the
    /// loop holds yaw with only 0.08 N m/rad ([`ROTATION_POLES_RAD_PER_S`]).
    /// Equal to [`Self::reference_poles_rad_per_s`], with the same T_q and no
    /// ramp observer, it is the paper's loop, one per link.
    pub rotation_poles_rad_per_s: [f64; 3],
    /// T_q of the observer about the rotational axes (s).
    pub rotation_observer_time_constant_s: f64,
    /// About the rotational axes the observer's estimate is fed forward
    /// with its rate, so that `f_c` follows a ramped torque without lag: the
    /// feed-forward is `f_e_hat + (T_q + 1/alpha) f_e_hat_rate`, which turns
    /// the observer's `1 / (T_q s + 1)` into `(2 T_q s + 1) / (T_q s + 1)^2`
    /// and makes up the force loop's own lag `1/alpha` (`alpha = A - b/m`).
    /// The estimate itself (the wrench shown, the compliance's input) stays
    /// the paper's. Off: the paper's feed-forward.
    pub rotation_ramp_observer: bool,
}

impl Default for ControlParams {
    fn default() -> Self {
        Self {
            sample_period_s: 0.010,
            force_time_constant_s: 0.020,
            reference_poles_rad_per_s: [30.0; 3],
            observer_time_constant_s: 0.030,
            compliance_enabled: true,
            feedforward_enabled: true,
            reference_velocity_filter_s: 0.0,
            rotation_poles_rad_per_s: ROTATION_POLES_RAD_PER_S,
            rotation_observer_time_constant_s: ROTATION_OBSERVER_TIME_CONSTANT_S,
            rotation_ramp_observer: true,
        }
    }
}

impl ControlParams {
    /// Coefficients `(A, B, C)` of `s^3 + A s^2 + B s + C` from the poles.
    pub fn reference_coefficients(&self) -> (f64, f64, f64) {
        poly_coefficients(self.reference_poles_rad_per_s)
    }

    /// Poles of Eq. (5) on hand axis `k` (0..6).
    pub fn axis_poles_rad_per_s(&self, k: usize) -> [f64; 3] {
        if k < 3 {
            self.reference_poles_rad_per_s
        } else {
            self.rotation_poles_rad_per_s
        }
    }

    /// T_q on hand axis `k` (s).
    pub fn axis_observer_time_constant_s(&self, k: usize) -> f64 {
        if k < 3 {
            self.observer_time_constant_s
        } else {
            self.rotation_observer_time_constant_s
        }
    }

    /// Whether the observer on hand axis `k` follows ramps
    /// ([`Self::rotation_ramp_observer`]; never on the translations).
    pub fn axis_ramp_observer(&self, k: usize) -> bool {
        k >= 3 && self.rotation_ramp_observer
    }

    /// True when every axis has the translations' poles and T_q and no ramp
    /// observer: the paper's loop, one per link.
    pub fn is_per_link(&self) -> bool {
        self.rotation_poles_rad_per_s == self.reference_poles_rad_per_s
            && self.rotation_observer_time_constant_s == self.observer_time_constant_s
            && !self.rotation_ramp_observer
    }

    /// These settings with the paper's loop on every axis: the rotations
    /// with the translations' poles and T_q, no ramp observer.
    pub fn per_link(mut self) -> Self {
        self.rotation_poles_rad_per_s = self.reference_poles_rad_per_s;
        self.rotation_observer_time_constant_s = self.observer_time_constant_s;
        self.rotation_ramp_observer = false;
        self
    }
}

/// `(A, B, C)` of `(s + p1)(s + p2)(s + p3)`.
fn poly_coefficients([p1, p2, p3]: [f64; 3]) -> (f64, f64, f64) {
    (p1 + p2 + p3, p1 * p2 + p2 * p3 + p1 * p3, p1 * p2 * p3)
}

/// The static loads on the rods the nominal model knows of: the atmosphere's
/// push on the rod side (the chambers' pressures are read as deviations from
/// the operating pressure `p_0`), gravity on each rod (the nominal mass,
/// along the rod's axis) and on the platform (shared by the rods through
/// `J^-T`). The linear plant has none; a physical one needs them, or the
/// observer reads the device's own weight as the fingertip's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticLoadModel {
    /// Gravity (m/s^2).
    pub gravity_m_per_s2: f64,
    /// Mass of the upper platform (kg).
    pub platform_mass_kg: f64,
    /// Mass of each rod whose weight is carried (kg): the weighed part,
    /// which identification does not change (it fits the moving inertia,
    /// `CylinderParams::mass_kg`, from accelerations).
    pub rod_mass_kg: f64,
    /// Absolute pressure outside the cylinders (Pa).
    pub atmosphere_pa: f64,
}

impl StaticLoadModel {
    /// The static force on each rod along its extension (N) at the pose whose
    /// Jacobian is `j`, for the nominal cylinder `n`.
    pub fn link_forces_n(&self, n: &CylinderParams, j: &Matrix6<f64>) -> Links {
        let platform = Hand::new(
            0.0,
            0.0,
            self.platform_mass_kg * self.gravity_m_per_s2,
            0.0,
            0.0,
            0.0,
        );
        let carried = j
            .transpose()
            .lu()
            .solve(&platform)
            .unwrap_or_else(Links::zeros);
        let air = (n.operating_pressure_pa - self.atmosphere_pa) * (n.area_head_m2 - n.area_rod_m2);
        Links::from_fn(|i, _| {
            air - self.rod_mass_kg * self.gravity_m_per_s2 * j[(i, 2)] - carried[i]
        })
    }
}

/// State-feedback gains of the position loop:
/// `f_ref = k1 (l_r - l) - k2 l' - k3 (f_c - f_e_hat) + f_e_hat`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionGains {
    /// Position gain k1 (N/m).
    pub k1_n_per_m: f64,
    /// Velocity gain k2 (N s/m).
    pub k2_n_s_per_m: f64,
    /// Force gain k3 (dimensionless).
    pub k3: f64,
}

impl PositionGains {
    /// Matches the closed loop to `s^3 + A s^2 + B s + C` for nominal `m`, `b`, `T_pn`.
    pub fn design(control: &ControlParams, nominal: &CylinderParams) -> Self {
        Self::design_for(
            control.reference_poles_rad_per_s,
            control.force_time_constant_s,
            nominal,
        )
    }

    /// The same for poles `poles` and force-loop time constant `t`.
    pub fn design_for(poles: [f64; 3], t: f64, nominal: &CylinderParams) -> Self {
        let (a, b_coef, c) = poly_coefficients(poles);
        let m = nominal.mass_kg;
        let b = nominal.viscous_n_s_per_m;
        let k3 = (a - b / m) * t - 1.0;
        let k2 = b_coef * t * m - b * (1.0 + k3);
        let k1 = c * t * m;
        Self {
            k1_n_per_m: k1,
            k2_n_s_per_m: k2,
            k3,
        }
    }
}

/// The position and force loops' gains on each hand axis, for the loop in
/// pose coordinates: a link-space error `e` acts through `J diag(g) J^-1 e`.
/// With the nominal rods' mass `m` (the platform's own inertia is not in the
/// nominal model), `J^-1` of the rod forces drives each hand axis like one
/// rod, `m h_k'' + b h_k' = (J^-1 f)_k`, so each axis gets Eq. (5) from the
/// one-rod design with its own poles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisGains {
    /// Per hand axis.
    pub position: [PositionGains; 6],
    /// Per hand axis: the observer's T_q (s).
    pub observer_time_constant_s: [f64; 6],
    /// Per hand axis: how far ahead the feed-forward reads the estimate
    /// along its rate (s). With the ramp observer `T_q + 1/alpha`: `T_q`
    /// turns the estimate's first-order filter into `Q_2`, which follows a
    /// ramp without lag, and `1/alpha = T_pn / (1 + k3)` is the lag with
    /// which `f_c` follows the feed-forward; `1/alpha` alone when the
    /// nominal model compensates friction. 0 without the ramp observer.
    pub lead_s: [f64; 6],
}

impl AxisGains {
    /// The gains of every axis from `control` for nominal model `nominal`.
    pub fn design(control: &ControlParams, nominal: &CylinderParams) -> Self {
        let t = control.force_time_constant_s;
        let position: [PositionGains; 6] = std::array::from_fn(|k| {
            PositionGains::design_for(control.axis_poles_rad_per_s(k), t, nominal)
        });
        Self {
            position,
            observer_time_constant_s: std::array::from_fn(|k| {
                control.axis_observer_time_constant_s(k)
            }),
            lead_s: std::array::from_fn(|k| {
                if !control.axis_ramp_observer(k) {
                    0.0
                } else if nominal.coulomb_friction_n > 0.0 || nominal.stiction_excess_n() > 0.0 {
                    // A friction-compensated model: the estimate jumps where
                    // the friction's speed estimate changes sign, and read
                    // T_q ahead those jumps set the rods stick-slipping
                    // (tune-sharp's force error 0.082 -> 0.199 N, smooth-0.1's
                    // 0.133 -> 0.545 N with the true model): only the force
                    // loop's lag is made up.
                    t / (1.0 + position[k].k3)
                } else {
                    control.axis_observer_time_constant_s(k) + t / (1.0 + position[k].k3)
                }
            }),
        }
    }

    /// The hand-space stiffness the position loop alone holds the platform
    /// with, once `f_c` has settled: `J^T J diag(k1 / (1 + k3))` (N/m,
    /// N m/rad; the observer's feed-forward aside).
    pub fn stiffness(&self, j: &Matrix6<f64>) -> Matrix6<f64> {
        let d = Matrix6::from_diagonal(&Hand::from_fn(|k, _| {
            self.position[k].k1_n_per_m / (1.0 + self.position[k].k3)
        }));
        j.transpose() * j * d
    }
}

/// One link's disturbance observer: `f_e_hat = Q(s) [f_c - (m_n s^2 + b_n s) l]`
/// with `Q = 1/(T_q s + 1)`, realised without a second derivative as
/// `Q[f_c - b_n v] - (m_n/T_q) v + (m_n/T_q) Q[v]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisturbanceObserver {
    filtered_force_n: f64,
    filtered_velocity_m_per_s: f64,
    /// Latest estimate of the link load f_e (N).
    pub estimate_n: f64,
}

impl DisturbanceObserver {
    /// Updates with measured `f_c` and velocity; `alpha = exp(-T_s/T_q)`.
    pub fn update(
        &mut self,
        f_c_n: f64,
        v_m_per_s: f64,
        friction_n: f64,
        nominal: &CylinderParams,
        t_q_s: f64,
        alpha: f64,
    ) -> f64 {
        let x = f_c_n - nominal.viscous_n_s_per_m * v_m_per_s - friction_n;
        self.filtered_force_n = alpha * self.filtered_force_n + (1.0 - alpha) * x;
        self.filtered_velocity_m_per_s =
            alpha * self.filtered_velocity_m_per_s + (1.0 - alpha) * v_m_per_s;
        let g = nominal.mass_kg / t_q_s;
        self.estimate_n =
            self.filtered_force_n - g * v_m_per_s + g * self.filtered_velocity_m_per_s;
        self.estimate_n
    }
}

/// Faults the controller noticed this tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlFlags {
    /// Per leg: the valve command hit its limit.
    pub valve_saturated: [bool; 6],
    /// Per leg: the reference displacement was clamped to the stroke.
    pub reference_clamped: [bool; 6],
    /// Forward kinematics failed; the last valid pose was held.
    pub fk_failed: bool,
}

/// The controller's internal state and latest outputs.
#[derive(Debug, Clone)]
pub struct Controller {
    /// Settings.
    pub params: ControlParams,
    /// The nominal plant model P_n.
    pub nominal: CylinderParams,
    /// The static loads the nominal model adds to the generated force
    /// (`None`: the paper's Eq. (4) as it stands, no weight, no atmosphere).
    pub static_load: Option<StaticLoadModel>,
    /// Position-loop gains (the translations', and every link's when the
    /// loop runs per link).
    pub gains: PositionGains,
    /// The gains of each hand axis (the loop in pose coordinates).
    pub axis_gains: AxisGains,
    /// Unloaded posture h_0.
    pub home: Hand,
    observers: [DisturbanceObserver; 6],
    axis_observers: [DisturbanceObserver; 6],
    axis_smoothed_n: Links,
    observers_in_pose: bool,
    last_valid: Measurement,
    previous_displacement_m: Option<Links>,
    /// Estimated pose from FK of the measured links.
    pub pose_estimate: Hand,
    /// Velocity estimate per link (m/s).
    pub velocity_estimate_m_per_s: Links,
    /// Estimated link loads f_e_hat (N).
    pub link_load_estimate_n: Links,
    /// Friction the nominal model predicts per link (N).
    pub friction_model_n: Links,
    /// The static loads of [`Controller::static_load`] on each link this
    /// tick, at the estimated pose (N; zero without a static-load model).
    pub static_load_model_n: Links,
    /// Rod speed the friction law is evaluated on (m/s).
    pub friction_velocity_m_per_s: Links,
    sensor_steps: SensorSteps,
    velocity_filter: Option<VelocityFilter>,
    velocity_state: [VelocityState; 6],
    /// The valve command of the last tick as the valve saw it: before the
    /// supply compensation (V).
    effective_command_v: Links,
    /// Estimated fingertip wrench f_m_hat = -J^T f_e_hat (N, N m).
    pub wrench_estimate: Hand,
    /// Reference pose h_r.
    pub pose_reference: Hand,
    /// Reference link displacements l_r (m).
    pub displacement_reference_m: Links,
    /// Filtered derivative of `l_r` (m/s).
    pub reference_velocity_m_per_s: Links,
    previous_reference_m: Option<Links>,
    /// Force reference per link (N).
    pub force_reference_n: Links,
    /// Valve command after the D/A (V).
    pub valve_command_v: Links,
    /// Faults noticed on the latest tick.
    pub flags: ControlFlags,
    dac: Quantizer,
    detector: Option<FaultDetector>,
    /// Faults the detector reports now (empty without a detector).
    pub faults: Vec<Fault>,
    /// The reaction in force now.
    pub reaction: Reaction,
    vented: bool,
    /// Fraction of the displayed compliance in force (1 normal, 0 rigid).
    pub compliance_fraction: f64,
    hold_pose: Option<Hand>,
}

impl Controller {
    /// A controller at rest in the standard posture.
    pub fn new(params: ControlParams, nominal: CylinderParams, dac_bits: u32) -> Self {
        let gains = PositionGains::design(&params, &nominal);
        let zero = Measurement {
            displacement_m: Links::zeros(),
            p1_pa: Links::zeros(),
            p2_pa: Links::zeros(),
            supply_pa: nominal.supply_pressure_pa,
        };
        Self {
            params,
            nominal,
            static_load: None,
            gains,
            axis_gains: AxisGains::design(&params, &nominal),
            home: Hand::zeros(),
            observers: Default::default(),
            axis_observers: Default::default(),
            axis_smoothed_n: Links::zeros(),
            observers_in_pose: false,
            last_valid: zero,
            previous_displacement_m: None,
            pose_estimate: Hand::zeros(),
            velocity_estimate_m_per_s: Links::zeros(),
            link_load_estimate_n: Links::zeros(),
            wrench_estimate: Hand::zeros(),
            friction_model_n: Links::zeros(),
            static_load_model_n: Links::zeros(),
            friction_velocity_m_per_s: Links::zeros(),
            sensor_steps: SensorSteps {
                position_m: 0.0,
                pressure_pa: 0.0,
            },
            velocity_filter: None,
            velocity_state: [None; 6],
            effective_command_v: Links::zeros(),
            pose_reference: Hand::zeros(),
            displacement_reference_m: Links::zeros(),
            reference_velocity_m_per_s: Links::zeros(),
            previous_reference_m: None,
            force_reference_n: Links::zeros(),
            valve_command_v: Links::zeros(),
            flags: ControlFlags::default(),
            dac: Quantizer {
                min: -nominal.valve_limit_v,
                max: nominal.valve_limit_v,
                bits: dac_bits,
            },
            detector: None,
            faults: Vec::new(),
            reaction: Reaction::None,
            vented: false,
            compliance_fraction: 1.0,
            hold_pose: None,
        }
    }

    /// Turns fault detection (and the safe reactions) on, with what the
    /// detector knows of the converters; the valve D/A is the controller's.
    pub fn enable_detection(&mut self, mut config: DetectorConfig) {
        config.dac = self.dac;
        config.sample_period_s = self.params.sample_period_s;
        self.detector = Some(FaultDetector::new(config));
    }

    /// Turns fault detection and its reactions off (the identification
    /// experiment drives the valves hard on purpose, under supervision).
    pub fn disable_detection(&mut self) {
        self.detector = None;
        self.faults.clear();
        self.vented = false;
    }

    /// The pose held since a fault came, while the displayed compliance is
    /// ramped down or not yet fully back (None otherwise).
    pub fn held_pose(&self) -> Option<Hand> {
        self.hold_pose
    }

    /// What the detector knows, when detection is on.
    pub fn detector_config(&self) -> Option<&DetectorConfig> {
        self.detector.as_ref().map(|d| d.config())
    }

    /// Clears a latched vent (the operator's acknowledgement); faults whose
    /// evidence remains are raised again.
    pub fn reset_faults(&mut self) {
        self.vented = false;
    }

    /// Replaces the nominal model (and re-designs the gains).
    pub fn set_nominal(&mut self, nominal: CylinderParams) {
        self.nominal = nominal;
        self.gains = PositionGains::design(&self.params, &nominal);
        self.axis_gains = AxisGains::design(&self.params, &nominal);
        self.velocity_filter = None;
    }

    /// The A/D steps of the position and pressure readings (zero, as
    /// [`Controller::new`] leaves them, for unquantised readings), which the
    /// friction's speed estimate weighs them by.
    pub fn set_sensor_steps(&mut self, steps: SensorSteps) {
        self.sensor_steps = steps;
        self.velocity_filter = None;
    }

    /// See [`Controller::set_sensor_steps`].
    pub fn sensor_steps(&self) -> SensorSteps {
        self.sensor_steps
    }

    /// One control tick: returns the valve voltages to hold until the next tick.
    pub fn tick(
        &mut self,
        geometry: &Geometry,
        field: &StiffnessField,
        meas: &Measurement,
    ) -> Links {
        let ts = self.params.sample_period_s;
        let n = self.nominal;
        let mut flags = ControlFlags::default();

        // Detection from the readings; distrusted channels come back
        // replaced by their model estimates.
        let (mut m, supply_fraction) = match &mut self.detector {
            Some(d) => {
                let c = d.update(meas, &self.valve_command_v, &self.link_load_estimate_n, &n);
                self.faults = c.faults;
                (c.measurement, c.supply_fraction)
            }
            None => (*meas, 1.0),
        };
        // Whatever is still unreadable holds its last value.
        for i in 0..6 {
            for (x, last) in [
                (
                    &mut m.displacement_m[i],
                    &mut self.last_valid.displacement_m[i],
                ),
                (&mut m.p1_pa[i], &mut self.last_valid.p1_pa[i]),
                (&mut m.p2_pa[i], &mut self.last_valid.p2_pa[i]),
            ] {
                if x.is_finite() {
                    *last = *x;
                } else {
                    *x = *last;
                }
            }
        }
        let hold = self
            .faults
            .iter()
            .any(|f| f.reaction() == Reaction::HoldRigid);
        self.vented |= self.faults.iter().any(|f| f.reaction() == Reaction::Vent);
        self.reaction = if self.vented {
            Reaction::Vent
        } else if hold {
            Reaction::HoldRigid
        } else {
            Reaction::None
        };
        let ramp = ts / RIGID_RAMP_S;
        if hold {
            self.hold_pose.get_or_insert(self.pose_reference);
            self.compliance_fraction = (self.compliance_fraction - ramp).max(0.0);
        } else {
            self.compliance_fraction = (self.compliance_fraction + ts / RELEASE_RAMP_S).min(1.0);
            if self.compliance_fraction >= 1.0 {
                self.hold_pose = None;
            }
        }
        let l = m.displacement_m;
        let v = match self.previous_displacement_m {
            Some(prev) => (l - prev) / ts,
            None => Links::zeros(),
        };
        self.previous_displacement_m = Some(l);
        self.velocity_estimate_m_per_s = v;

        match geometry.forward(&l, &self.pose_estimate, 1e-10, 20) {
            Ok(h) => self.pose_estimate = h,
            Err(_) => flags.fk_failed = true,
        }
        let h = self.pose_estimate;
        let j = geometry.jacobian(&h);

        // Friction of the nominal model (zero unless identified), on a rod
        // speed estimated from the position, the pressure difference and the
        // valve command (crate::control::velocity_filter): the 12-bit position step
        // alone is 1.2 mm/s of velocity per period.
        let steps = self.sensor_steps;
        let filter = *self
            .velocity_filter
            .get_or_insert_with(|| VelocityFilter::new(&n, ts, &steps));
        for i in 0..6 {
            self.friction_velocity_m_per_s[i] = filter.update(
                &mut self.velocity_state[i],
                l[i],
                m.p1_pa[i] - m.p2_pa[i],
                self.effective_command_v[i],
            );
        }
        let friction = self.friction_velocity_m_per_s.map(|vf| n.friction(vf));
        self.friction_model_n = friction;

        let f_c = Links::from_fn(|i, _| n.generated_force(m.p1_pa[i], m.p2_pa[i]));
        // The force the rods get from the air and the static loads together:
        // what Eq. (4)'s f_c is on a device with weight and an atmosphere.
        self.static_load_model_n = match &self.static_load {
            Some(sl) => sl.link_forces_n(&n, &j),
            None => Links::zeros(),
        };
        let f_eff = f_c + self.static_load_model_n;
        // The loops in pose coordinates, `J^-1` of the link quantities, when
        // the axes differ; `None` (one loop per link, the paper's) when they
        // do not or J cannot be inverted.
        let axes = if self.params.is_per_link() {
            None
        } else {
            let lu = j.lu();
            let pivots = lu.u().diagonal();
            (pivots.amin() > 1e-6 * pivots.amax()).then_some(lu)
        };
        let ag = self.axis_gains;
        let mut lead = Links::zeros();
        if let Some(lu) = &axes {
            // Disturbance observer per hand axis on `J^-1 f_c`, `J^-1 l'`.
            let z = |x: &Links| lu.solve(x).unwrap_or_else(Links::zeros);
            if !self.observers_in_pose {
                // Carry the per-link filters' state over.
                let (f, v) = (
                    z(&Links::from_fn(|i, _| self.observers[i].filtered_force_n)),
                    z(&Links::from_fn(|i, _| {
                        self.observers[i].filtered_velocity_m_per_s
                    })),
                );
                let e = z(&self.link_load_estimate_n);
                for k in 0..6 {
                    self.axis_observers[k].filtered_force_n = f[k];
                    self.axis_observers[k].filtered_velocity_m_per_s = v[k];
                    self.axis_smoothed_n[k] = e[k];
                }
            }
            let (fz, vz, frz) = (z(&f_eff), z(&v), z(&friction));
            let mut est = Links::zeros();
            let mut lead_z = Links::zeros();
            for k in 0..6 {
                let tq = ag.observer_time_constant_s[k];
                let a = (-ts / tq).exp();
                let e1 = self.axis_observers[k].update(fz[k], vz[k], frz[k], &n, tq, a);
                // The estimate's rate from it and a filtered copy of it
                // (`Q^2` of the raw estimate's rate): the feed-forward reads
                // the estimate that far ahead ([`AxisGains::lead_s`]).
                let e2 = a * self.axis_smoothed_n[k] + (1.0 - a) * e1;
                self.axis_smoothed_n[k] = e2;
                est[k] = e1;
                lead_z[k] = ag.lead_s[k] * (e1 - e2) / tq;
            }
            lead = j * lead_z;
            self.link_load_estimate_n = j * est;
            self.observers_in_pose = true;
        } else {
            if self.observers_in_pose {
                let (f, v) = (
                    j * Links::from_fn(|k, _| self.axis_observers[k].filtered_force_n),
                    j * Links::from_fn(|k, _| self.axis_observers[k].filtered_velocity_m_per_s),
                );
                for i in 0..6 {
                    self.observers[i].filtered_force_n = f[i];
                    self.observers[i].filtered_velocity_m_per_s = v[i];
                }
            }
            // Disturbance observer per link.
            let alpha = (-ts / self.params.observer_time_constant_s).exp();
            for i in 0..6 {
                self.link_load_estimate_n[i] = self.observers[i].update(
                    f_eff[i],
                    v[i],
                    friction[i],
                    &n,
                    self.params.observer_time_constant_s,
                    alpha,
                );
            }
            self.observers_in_pose = false;
        }
        // Eq. (1) with the sign of the paper's D = -F_e: the fingertip wrench.
        self.wrench_estimate = -(j.transpose() * self.link_load_estimate_n);

        // Compliance: h_r = h_0 + K(h)^-1 f_m_hat.
        self.pose_reference = if self.params.compliance_enabled {
            let k = field.matrix_at(&h);
            self.home + compliance_solve(&k, &self.wrench_estimate)
        } else {
            self.home
        };
        // Safe reaction: blend towards the pose held when the fault came.
        if let Some(held) = self.hold_pose {
            self.pose_reference = held + (self.pose_reference - held) * self.compliance_fraction;
        }
        // Keep the reference inside a sane workspace whatever the estimate says.
        for k in 0..6 {
            let limit = if k < 3 {
                0.5 * (geometry.stroke_max_m - geometry.stroke_min_m)
            } else {
                0.35
            };
            let r = self.pose_reference[k];
            self.pose_reference[k] = if r.is_finite() {
                r.clamp(-limit, limit)
            } else {
                self.home[k]
            };
        }
        let mut l_r = geometry.inverse_unchecked(&self.pose_reference);
        for i in 0..6 {
            let lo = geometry.stroke_min_m * 0.98;
            let hi = geometry.stroke_max_m * 0.98;
            if !l_r[i].is_finite() {
                l_r[i] = l[i];
                flags.reference_clamped[i] = true;
            } else {
                let clamped = l_r[i].clamp(lo, hi);
                flags.reference_clamped[i] = clamped != l_r[i];
                l_r[i] = clamped;
            }
        }
        self.displacement_reference_m = l_r;
        let tau = self.params.reference_velocity_filter_s;
        if tau > 0.0 {
            let raw = match self.previous_reference_m {
                Some(prev) => (l_r - prev) / ts,
                None => Links::zeros(),
            };
            let beta = (-ts / tau).exp();
            self.reference_velocity_m_per_s =
                self.reference_velocity_m_per_s * beta + raw * (1.0 - beta);
        }
        self.previous_reference_m = Some(l_r);

        // Position loop and force-generation loop.
        let g = self.gains;
        let area = n.area_head_m2 + n.area_rod_m2;
        let ff = if self.params.feedforward_enabled {
            self.link_load_estimate_n + friction + lead
        } else {
            Links::zeros()
        };
        match &axes {
            None => {
                for i in 0..6 {
                    self.force_reference_n[i] = g.k1_n_per_m * (l_r[i] - l[i])
                        - g.k2_n_s_per_m * (v[i] - self.reference_velocity_m_per_s[i])
                        - g.k3 * (f_eff[i] - ff[i])
                        + ff[i];
                }
            }
            Some(lu) => {
                // The same law on each hand axis, with that axis' gains.
                let z = |x: &Links| lu.solve(x).unwrap_or_else(Links::zeros);
                let (ez, vz, fz) = (
                    z(&(l_r - l)),
                    z(&(v - self.reference_velocity_m_per_s)),
                    z(&(f_eff - ff)),
                );
                let pz = Links::from_fn(|k, _| {
                    let p = ag.position[k];
                    p.k1_n_per_m * ez[k] - p.k2_n_s_per_m * vz[k] - p.k3 * fz[k]
                });
                self.force_reference_n = j * pz + ff;
            }
        }
        let push = (self.force_reference_n - f_eff)
            * (n.pressure_time_constant_s / self.params.force_time_constant_s);
        for i in 0..6 {
            let u = (push[i] + f_c[i] + n.velocity_coefficient_pa_s_per_m * area * v[i])
                / (n.pressure_gain_pa_per_v * area);
            // A low supply (measured) weakens the valve's pressure gain.
            let compensation = if supply_fraction < 0.9 {
                supply_fraction.max(MIN_SUPPLY_COMPENSATION)
            } else {
                1.0
            };
            let u = u / compensation;
            let u = if u.is_finite() { u } else { 0.0 };
            flags.valve_saturated[i] = self.dac.saturates(u);
            // Vented: the valve drivers are switched off (0 V exactly, which
            // the 12-bit D/A itself cannot give).
            self.valve_command_v[i] = if self.vented {
                0.0
            } else {
                self.dac.quantize(u)
            };
            self.effective_command_v[i] = self.valve_command_v[i] * compensation;
        }
        self.flags = flags;
        self.valve_command_v
    }
}

/// Solves `K x = w` for SPD `K` (Cholesky), falling back to LU.
pub fn compliance_solve(k: &Matrix6<f64>, w: &Hand) -> Hand {
    match k.cholesky() {
        Some(c) => c.solve(w),
        None => k.lu().solve(w).unwrap_or_else(Hand::zeros),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controller_reports_fk_failure_near_a_singularity() {
        use crate::device::kinematics::GeometryParams;
        let g = Geometry::new(&GeometryParams::default());
        let nominal = CylinderParams::design();
        let mut c = Controller::new(ControlParams::default(), nominal, 12);
        let field = crate::world::field::StiffnessField::eq6(1.0);
        let reading = |h: &Hand| {
            let l = g.inverse(h).unwrap();
            Measurement {
                displacement_m: l,
                p1_pa: Links::zeros(),
                p2_pa: Links::zeros(),
                supply_pa: nominal.supply_pressure_pa,
            }
        };
        // Walk the readings towards the singular yaw in 1 deg steps.
        let mut failed_at = None;
        for step in 0..=90 {
            let h = Hand::new(0.0, 0.0, -0.020, 0.0, 0.0, (step as f64).to_radians());
            c.tick(&g, &field, &reading(&h));
            if c.flags.fk_failed {
                failed_at = Some(step);
                break;
            }
        }
        // cond(J) = 645 at 85 deg, 1607 at 88 deg (hand-checked by SVD).
        assert!(
            matches!(failed_at, Some(86..=88)),
            "FK failure first flagged at {failed_at:?} deg"
        );
    }

    /// `set_nominal` is how an identified model reaches a running
    /// controller: afterwards it must act exactly like one built with that
    /// model, and differently from the old one.
    #[test]
    fn set_nominal_acts_like_a_controller_built_with_the_model() {
        let design = CylinderParams::design();
        let mut heavy = design;
        heavy.mass_kg *= 2.0;
        heavy.viscous_n_s_per_m *= 3.0;
        heavy.pressure_time_constant_s *= 1.5;
        let params = ControlParams::default();
        let mut old = Controller::new(params, design, 12);
        let mut switched = Controller::new(params, design, 12);
        switched.set_nominal(heavy);
        let mut built = Controller::new(params, heavy, 12);
        assert_eq!(switched.gains, built.gains);
        assert_ne!(switched.gains, old.gains);
        let g = Geometry::new(&crate::device::kinematics::GeometryParams::default());
        let field = StiffnessField::eq6(1.0);
        let mut differs = false;
        for k in 0..50 {
            let d = 1e-3 * (0.1 * k as f64).sin();
            let meas = Measurement {
                displacement_m: Links::from_element(d),
                p1_pa: Links::from_element(2e3 * (0.2 * k as f64).cos()),
                p2_pa: Links::from_element(-1e3),
                supply_pa: design.supply_pressure_pa,
            };
            let (a, b, c) = (
                switched.tick(&g, &field, &meas),
                built.tick(&g, &field, &meas),
                old.tick(&g, &field, &meas),
            );
            assert_eq!(a, b, "tick {k}");
            differs |= (a - c).amax() > 1e-6;
        }
        assert!(differs, "the model made no difference to the commands");
    }

    #[test]
    fn design_gains_match_design_md() {
        let c = ControlParams {
            reference_poles_rad_per_s: [20.0; 3],
            ..Default::default()
        };
        let g = PositionGains::design(&c, &CylinderParams::design());
        assert!((g.k1_n_per_m - 48.0).abs() < 1e-9);
        assert!((g.k2_n_s_per_m - 4.2).abs() < 1e-9);
        assert!(g.k3.abs() < 1e-12);
    }

    #[test]
    fn observer_converges_with_time_constant() {
        // Constant f_c with the rod at rest: the estimate is a first-order lag.
        let n = CylinderParams::design();
        let mut obs = DisturbanceObserver::default();
        let ts: f64 = 0.001;
        let tq = 0.030;
        let alpha = (-ts / tq).exp();
        let mut at_tq = 0.0;
        for k in 1..=300 {
            let e = obs.update(1.0, 0.0, 0.0, &n, tq, alpha);
            if k == 30 {
                at_tq = e;
            }
        }
        assert!((at_tq - (1.0 - (-1.0f64).exp())).abs() < 0.02, "{at_tq}");
        assert!((obs.estimate_n - 1.0).abs() < 1e-4);
    }

    /// One tick at rest with the home pose `home`: the reference the
    /// controller keeps (no load, so `h_r = h_0` before the clamps).
    fn reference_for_home(home: Hand) -> Controller {
        let g = Geometry::new(&crate::device::kinematics::GeometryParams::default());
        let mut c = Controller::new(ControlParams::default(), CylinderParams::design(), 12);
        c.home = home;
        let rest = Measurement {
            displacement_m: Links::zeros(),
            p1_pa: Links::zeros(),
            p2_pa: Links::zeros(),
            supply_pa: CylinderParams::design().supply_pressure_pa,
        };
        c.tick(&g, &StiffnessField::eq6(1.0), &rest);
        c
    }

    /// The pose reference is clamped to +/- half the stroke in translation and
    /// 0.35 rad in rotation, each axis with its own limit.
    #[test]
    fn pose_reference_is_clamped_per_axis() {
        // 50 mm stroke: +/- 25 mm; rotations +/- 0.35 rad.
        let inside = Hand::from_column_slice(&[0.004, -0.003, 0.002, 0.1, -0.12, 0.08]);
        let c = reference_for_home(inside);
        for k in 0..6 {
            assert!(
                (c.pose_reference[k] - inside[k]).abs() < 1e-12,
                "axis {k}: {} for {} (inside every limit)",
                c.pose_reference[k],
                inside[k]
            );
        }
        let beyond = Hand::from_column_slice(&[0.03, -0.04, 0.1, 0.5, -0.4, 1.0]);
        let c = reference_for_home(beyond);
        let want = [0.025, -0.025, 0.025, 0.35, -0.35, 0.35];
        for (k, want) in want.iter().enumerate() {
            assert!(
                (c.pose_reference[k] - want).abs() < 1e-12,
                "axis {k}: {} (want {want})",
                c.pose_reference[k],
            );
        }
    }

    /// A reference pose whose legs leave the stroke is clamped leg by leg to
    /// 98 % of the stroke ends and flagged; legs inside keep IK exactly.
    #[test]
    fn leg_references_are_clamped_to_98_percent_of_the_stroke() {
        let g = Geometry::new(&crate::device::kinematics::GeometryParams::default());
        let (lo, hi) = (g.stroke_min_m * 0.98, g.stroke_max_m * 0.98);
        // Two poses inside the pose limits whose legs leave the stroke, one
        // at each end (checked, so the test cannot pass vacuously).
        let beyond_top = Hand::from_column_slice(&[0.025, 0.025, 0.0, 0.35, 0.35, 0.0]);
        let beyond_bottom = Hand::from_column_slice(&[-0.025, -0.025, -0.025, -0.35, -0.35, -0.35]);
        for (home, top) in [(beyond_top, true), (beyond_bottom, false)] {
            let ik = g.inverse_unchecked(&home);
            if top {
                assert!(ik.iter().any(|&l| l > g.stroke_max_m), "{ik:?}");
            } else {
                assert!(ik.iter().any(|&l| l < g.stroke_min_m), "{ik:?}");
            }
            let c = reference_for_home(home);
            let mut inside = 0;
            for i in 0..6 {
                let l_r = c.displacement_reference_m[i];
                if ik[i] > hi {
                    assert_eq!(l_r, hi, "leg {i}");
                    assert!(c.flags.reference_clamped[i], "leg {i} not flagged");
                } else if ik[i] < lo {
                    assert_eq!(l_r, lo, "leg {i}");
                    assert!(c.flags.reference_clamped[i], "leg {i} not flagged");
                } else {
                    inside += 1;
                    assert!(
                        (l_r - ik[i]).abs() < 1e-12,
                        "leg {i}: {l_r} vs IK {}",
                        ik[i]
                    );
                    assert!(!c.flags.reference_clamped[i], "leg {i} flagged inside");
                }
            }
            assert!(inside > 0, "every leg clamped: {ik:?}");
        }
        // A pose well inside: nothing clamped, nothing flagged.
        let c = reference_for_home(Hand::from_column_slice(&[0.0, 0.0, 0.005, 0.0, 0.0, 0.0]));
        assert_eq!(c.flags.reference_clamped, [false; 6]);
    }

    /// The cause of the yaw swing in numbers, by hand: a rod's lever about
    /// yaw is `r_p r_b sin(45 - 15 deg) / L = 0.030 x 0.050 x 0.5 / 0.066347
    /// = 11.304 mm` per rad, so a position loop of `k1 / (1 + k3)` per rod
    /// holds yaw with `6 x 0.011304^2 = 7.667e-4 m^2` times that: 101.25 N/m
    /// (30 rad/s: k1 = C T_pn m = 162 N/m, k3 = 0.6) give 0.0776 N m/rad,
    /// 640 times softer than a displayed 50 N m/rad; the rotations' 50 rad/s
    /// (k1 = 750 N/m, k3 = 1.8: 267.9 N/m) 0.2054 N m/rad.
    #[test]
    fn the_loops_stiffness_about_yaw_is_the_rods_leverage_squared() {
        use crate::device::kinematics::GeometryParams;
        let g = Geometry::new(&GeometryParams::default());
        let j = g.jacobian(&Hand::zeros());
        for i in 0..6 {
            assert!((j[(i, 5)].abs() - 0.011304).abs() < 1e-6, "leg {i}");
        }
        let nominal = CylinderParams::design();
        let paper = AxisGains::design(&ControlParams::default().per_link(), &nominal);
        assert!((paper.stiffness(&j)[(5, 5)] - 0.07763).abs() < 1e-5);
        assert_eq!(paper.lead_s, [0.0; 6]);
        let ours = AxisGains::design(&ControlParams::default(), &nominal);
        assert!((ours.stiffness(&j)[(5, 5)] - 0.20537).abs() < 1e-5);
        // The translations keep the paper's gains; the rotations' feed-forward
        // reads T_q + T_pn / (1 + k3) = 30 + 20 / 2.8 = 37.14 ms ahead.
        let translation = PositionGains::design(&ControlParams::default(), &nominal);
        for k in 0..3 {
            assert_eq!(ours.position[k], translation);
            assert_eq!(ours.lead_s[k], 0.0);
        }
        for k in 3..6 {
            assert!((ours.position[k].k1_n_per_m - 750.0).abs() < 1e-9);
            assert!((ours.position[k].k3 - 1.8).abs() < 1e-12);
            assert!((ours.lead_s[k] - 0.037143).abs() < 1e-6);
        }
    }

    /// `per_link` is the paper's loop: the rotations take the translations'
    /// poles and T_q and the ramp feed-forward goes.
    #[test]
    fn per_link_settings_give_every_axis_the_same_gains() {
        let c = ControlParams::default();
        assert!(!c.is_per_link());
        let p = c.per_link();
        assert!(p.is_per_link());
        let g = AxisGains::design(&p, &CylinderParams::design());
        assert!(g.position.iter().all(|x| *x == g.position[0]));
        assert!(g.observer_time_constant_s.iter().all(|t| *t == 0.030));
    }
}
