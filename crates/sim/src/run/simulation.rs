//! The whole simulated device: true plant, sensors, controller, operator.
//!
//! One [`Simulation::tick`] is one control period: sample the sensors, run the
//! controller, then integrate the plant over the period (valve voltages held,
//! zero-order hold) with fixed-step RK4 substeps. Simulated time only: runs are
//! deterministic for a given scenario and seed.

use std::collections::VecDeque;

use nalgebra::Vector3;

use crate::control::controller::{Controller, StaticLoadModel};
use crate::control::detect::DetectorConfig;
use crate::control::velocity_filter::SensorSteps;
use crate::device::kinematics::{Geometry, Hand, Links};
use crate::device::plant::{self, PlantState, PlatformInertia};
use crate::device::pneumatics::{CylinderParams, CylinderState};
use crate::device::sensors::{Quantizer, SensorChannel, SensorFault, SensorRng};
use crate::run::snapshot::{Fault, FieldGrid, Reaction, Snapshot};
use crate::scenario::Scenario;
use crate::world::field::{Axis, StiffnessField};
use crate::world::injection::Injections;
pub use crate::world::injection::SensorKind;
use crate::world::operator::Operator;

/// Range of the supply pressure sensor over the nominal supply.
const SUPPLY_SENSOR_RANGE: f64 = 1.25;

/// Number of contact points kept in the trail.
pub const TRAIL_CAPACITY: usize = 2400;
/// Control ticks between two trail points.
pub const TRAIL_EVERY_TICKS: u64 = 5;
/// Samples per side of the field grid.
const GRID_SAMPLES: usize = 64;
/// Half-extent of the field grid around the operator's centre (m) along
/// an axis the operator's motion does not say how far it reaches (the app's
/// free drag).
const GRID_HALF_EXTENT_M: f64 = 0.016;
/// Smallest half-extent (m): a bump of Eq. 6's width (10 mm^2) fits twice.
const GRID_MIN_HALF_EXTENT_M: f64 = 0.007;
/// Margin (m) around the region the fingertip's target reaches.
const GRID_MARGIN_M: f64 = 0.002;

/// One sampled row of a run: what the CSV and the plots show.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Sample {
    /// Simulated time (s).
    pub t_s: f64,
    /// True hand pose (m, rad).
    pub pose: [f64; 6],
    /// True fingertip force (N).
    pub force_true_n: [f64; 3],
    /// Estimated fingertip force (N).
    pub force_est_n: [f64; 3],
    /// True fingertip torque about the hand axes (roll, pitch, yaw) (N m).
    pub torque_true_n_m: [f64; 3],
    /// Estimated fingertip torque (the rotational half of `-J^T f_e_hat`) (N m).
    pub torque_est_n_m: [f64; 3],
    /// Model stiffness along the displayed axis (N/mm).
    pub k_model_n_per_mm: f64,
    /// Realised stiffness from the true force (N/mm), NaN when undefined.
    pub k_realized_true_n_per_mm: f64,
    /// Realised stiffness from the estimated force (N/mm), NaN when undefined.
    pub k_realized_est_n_per_mm: f64,
    /// The first fault the controller detected and reacts to, if any.
    pub fault_detected: Option<Fault>,
    /// Per leg: measured pressures and the valve command.
    pub channels: Channels,
}

/// What the controller read and commanded on each leg (the CSV's channel
/// columns), stored as `f32`: kPa to 0.03 Pa and volts to 1 uV near their
/// ranges, finer than any converter.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Channels {
    /// Head-chamber pressures as measured, absolute (kPa; NaN on a dropout).
    pub p1_abs_kpa: [f32; 6],
    /// Rod-chamber pressures as measured, absolute (kPa).
    pub p2_abs_kpa: [f32; 6],
    /// Valve commands the controller issued (V).
    pub u_v: [f32; 6],
}

impl Sample {
    /// The true wrench `[fx, fy, fz, tx, ty, tz]` (N, N m), indexed like the hand axes.
    pub fn wrench_true(&self) -> [f64; 6] {
        let (f, t) = (self.force_true_n, self.torque_true_n_m);
        [f[0], f[1], f[2], t[0], t[1], t[2]]
    }

    /// The estimated wrench `[fx, fy, fz, tx, ty, tz]` (N, N m).
    pub fn wrench_est(&self) -> [f64; 6] {
        let (f, t) = (self.force_est_n, self.torque_est_n_m);
        [f[0], f[1], f[2], t[0], t[1], t[2]]
    }
}

/// The device as built: `nominal` with each joint offset by a seeded draw of
/// RMS `joint_error_m` (each component `joint_error_m / sqrt(3)`), from its
/// own stream of `seed` (the sensors' noise keeps its own).
fn built_geometry(nominal: &Geometry, joint_error_m: f64, seed: u64) -> Geometry {
    if !(joint_error_m > 0.0) {
        return nominal.clone();
    }
    let mut rng = SensorRng::new(seed ^ 0x6a6f_696e_745f_6572);
    let sigma = joint_error_m / 3f64.sqrt();
    let mut draw = || {
        std::array::from_fn(|_| {
            Vector3::new(
                rng.standard_normal() * sigma,
                rng.standard_normal() * sigma,
                rng.standard_normal() * sigma,
            )
        })
    };
    let base = draw();
    let platform = draw();
    nominal.with_joint_offsets(&base, &platform)
}

/// The simulated compliance display.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// The scenario it was built from.
    pub scenario: Scenario,
    /// The device's kinematic geometry (its joints as built).
    pub geometry: Geometry,
    /// The geometry the controller is designed for (`[geometry]`); the
    /// device's differs by `[plant] joint_error_mm`.
    pub nominal_geometry: Geometry,
    /// The true plant (all six cylinders alike).
    pub plant: CylinderParams,
    /// The controller.
    pub controller: Controller,
    /// The operator (fingertip).
    pub operator: Operator,
    field: StiffnessField,
    field_revision: u64,
    cylinders: [CylinderState; 6],
    valve_v: Links,
    /// Commands computed but not yet applied (the computation delay).
    pending_commands: VecDeque<Links>,
    time_s: f64,
    ticks: u64,
    pose_true: Hand,
    velocity_true: Hand,
    wrench_true: Hand,
    end_stop: [bool; 6],
    plant_state: PlantState,
    last_measurement: crate::control::controller::Measurement,
    /// Mass and inertia of the upper platform.
    pub platform: PlatformInertia,
    numerical_resets: u64,
    supply_scale: f64,
    position_sensors: [SensorChannel; 6],
    head_sensors: [SensorChannel; 6],
    rod_sensors: [SensorChannel; 6],
    supply_sensor: SensorChannel,
    injections: Injections,
    valve_limit_v: Links,
    rng: SensorRng,
    trail: VecDeque<[f32; 3]>,
    /// Realised-vs-model stiffness error at each trail point (fraction, NaN where undefined).
    trail_error: VecDeque<f32>,
    grid_cache: Option<(u64, i64, FieldGrid)>,
}

impl Simulation {
    /// Builds a simulation at rest in the standard posture.
    pub fn new(scenario: Scenario) -> Self {
        let geometry = Geometry::new(&scenario.geometry);
        let plant_geometry = built_geometry(&geometry, scenario.joint_error_m, scenario.seed);
        let plant = scenario.plant;
        let s = scenario.sensors;
        let pos_adc = Quantizer {
            min: geometry.stroke_min_m,
            max: geometry.stroke_max_m,
            bits: s.position_bits,
        };
        // The pressure sensors' range is fixed when the device is designed:
        // the nominal cylinder's bounds, not the plant's (the controller
        // knows its converters' ranges, so the plant's supply and operating
        // pressure would reach it through them).
        let (p_lo, p_hi) = scenario.nominal.pressure_bounds();
        let p_adc = Quantizer {
            min: p_lo,
            max: p_hi,
            bits: s.pressure_bits,
        };
        let channel = |q: Quantizer, std: f64| std::array::from_fn(|_| SensorChannel::new(q, std));
        let mut controller = Controller::new(scenario.control, scenario.nominal, s.dac_bits);
        controller.static_load = scenario.nominal_static;
        // The controller knows its converters' ranges and the sensors' datasheet noise.
        let supply_adc = Quantizer {
            min: 0.0,
            max: SUPPLY_SENSOR_RANGE * scenario.nominal.supply_pressure_pa,
            bits: s.adc_bits,
        };
        controller.set_sensor_steps(SensorSteps {
            position_m: pos_adc.step(),
            pressure_pa: p_adc.step(),
        });
        controller.enable_detection(DetectorConfig {
            sample_period_s: scenario.control.sample_period_s,
            position_adc: pos_adc,
            pressure_adc: p_adc,
            supply_adc,
            dac: pos_adc,
            // The data sheet's figures, as the scenario's [nominal] gives
            // them: never read from the simulated sensors.
            position_noise_m: s.nominal_position_noise_m,
            pressure_noise_pa: s.nominal_pressure_noise_pa,
        });
        if !scenario.fault_detection {
            controller.disable_detection();
        }
        let operator = Operator::new(scenario.operator.clone());
        let mut sim = Self {
            nominal_geometry: geometry.clone(),
            geometry: plant_geometry,
            plant,
            controller,
            operator,
            field: scenario.field.clone(),
            field_revision: 0,
            cylinders: [CylinderState::default(); 6],
            valve_v: Links::zeros(),
            pending_commands: (0..scenario.computation_delay_samples)
                .map(|_| Links::zeros())
                .collect(),
            time_s: 0.0,
            ticks: 0,
            pose_true: Hand::zeros(),
            velocity_true: Hand::zeros(),
            wrench_true: Hand::zeros(),
            end_stop: [false; 6],
            plant_state: PlantState::rest(),
            last_measurement: crate::control::controller::Measurement {
                displacement_m: Links::zeros(),
                p1_pa: Links::zeros(),
                p2_pa: Links::zeros(),
                supply_pa: plant.supply_pressure_pa,
            },
            platform: PlatformInertia::default(),
            numerical_resets: 0,
            supply_scale: 1.0,
            position_sensors: channel(pos_adc, s.position_noise_m),
            head_sensors: channel(p_adc, s.pressure_noise_pa),
            rod_sensors: channel(p_adc, s.pressure_noise_pa),
            supply_sensor: SensorChannel::new(supply_adc, s.pressure_noise_pa),
            injections: Injections::new(scenario.faults.clone()),
            valve_limit_v: Links::repeat(plant.valve_limit_v),
            rng: SensorRng::new(scenario.seed),
            trail: VecDeque::new(),
            trail_error: VecDeque::new(),
            grid_cache: None,
            scenario,
        };
        sim.operator.advance(0.0);
        sim.settle_static_loads();
        sim
    }

    /// With a physical plant, starts the chambers at the pressures that hold
    /// the platform still against its weight and the atmosphere (the device
    /// has been powered up and is holding its pose), and the spools where
    /// they keep those pressures to first order. The linear plant starts at
    /// `p_0` as before.
    fn settle_static_loads(&mut self) {
        let Some(ph) = self.scenario.plant_physics else {
            return;
        };
        let p = self.plant;
        let truth = StaticLoadModel {
            gravity_m_per_s2: ph.gravity_m_per_s2,
            platform_mass_kg: self.platform.mass_kg,
            rod_mass_kg: p.mass_kg,
            atmosphere_pa: ph.atmosphere_pa,
        };
        let j = self.geometry.jacobian(&self.plant_state.pose);
        let load = truth.link_forces_n(&p, &j);
        let gain = p.pressure_gain_pa_per_v * p.valve_limit_v;
        for i in 0..6 {
            let dp = -load[i] / (p.area_head_m2 + p.area_rod_m2);
            self.plant_state.p1_pa[i] = dp;
            self.plant_state.p2_pa[i] = -dp;
            self.plant_state.spool[i] = (dp / gain).clamp(-1.0, 1.0);
        }
        self.update_true_pose();
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Control ticks run so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The control period (s).
    pub fn sample_period_s(&self) -> f64 {
        self.controller.params.sample_period_s
    }

    /// The displayed stiffness field.
    pub fn field(&self) -> &StiffnessField {
        &self.field
    }

    /// Replaces the stiffness field (validated by the caller).
    pub fn set_field(&mut self, field: StiffnessField) {
        self.field = field;
        self.field_revision += 1;
    }

    /// True hand pose.
    pub fn pose(&self) -> Hand {
        self.pose_true
    }

    /// True hand velocity.
    pub fn velocity(&self) -> Hand {
        self.velocity_true
    }

    /// True fingertip wrench (N, N m).
    pub fn wrench_true(&self) -> Hand {
        self.wrench_true
    }

    /// True link loads f_e = -J^-T w (N); zeros at a singular pose.
    pub fn link_load_true_n(&self) -> Links {
        plant::link_loads(&self.geometry, &self.pose_true, &self.wrench_true)
            .unwrap_or_else(Links::zeros)
    }

    /// States of the six cylinders.
    pub fn cylinders(&self) -> &[CylinderState; 6] {
        &self.cylinders
    }

    /// How often a non-finite plant state had to be replaced (0 in a healthy run).
    pub fn numerical_resets(&self) -> u64 {
        self.numerical_resets
    }

    /// What the sensors read at the latest tick (after the A/D).
    pub fn last_measurement(&self) -> &crate::control::controller::Measurement {
        &self.last_measurement
    }

    /// Valve voltages applied now (V).
    pub fn valve_v(&self) -> Links {
        self.valve_v
    }

    /// Scales the supply pressure (1 = nominal; 0.5 = a 50 % drop).
    pub fn set_supply_scale(&mut self, scale: f64) {
        self.injections.set_manual_supply_scale(scale);
        self.apply_injections();
    }

    /// Injects (or clears, with [`SensorFault::None`]) a sensor fault.
    pub fn inject_sensor_fault(&mut self, leg: usize, kind: SensorKind, fault: SensorFault) {
        self.injections.set_manual(leg, kind, fault);
        self.apply_injections();
    }

    /// Ground truth for display: what is injected now (`kind:leg`, legs 1..6).
    pub fn injected_faults(&self) -> Vec<String> {
        self.injections.codes(self.time_s)
    }

    /// Sets the sensor channels, supply and valve limits from the injections now.
    fn apply_injections(&mut self) {
        let t = self.time_s;
        let inj = &self.injections;
        for leg in 0..6 {
            self.position_sensors[leg].fault = inj.channel_fault(t, leg, SensorKind::Position);
            self.head_sensors[leg].fault = inj.channel_fault(t, leg, SensorKind::PressureHead);
            self.rod_sensors[leg].fault = inj.channel_fault(t, leg, SensorKind::PressureRod);
            self.valve_limit_v[leg] = inj.valve_limit_v(t, leg, self.plant.valve_limit_v);
        }
        self.supply_scale = inj.supply_scale(t);
    }

    /// Runs ticks until `t_s` is reached.
    pub fn run_until(&mut self, t_s: f64) {
        while self.time_s + 0.5 * self.sample_period_s() < t_s {
            self.tick();
        }
    }

    /// One control period.
    pub fn tick(&mut self) {
        self.apply_injections();
        let supply_abs_pa = self.plant.supply_pressure_pa * self.supply_scale;
        let meas = crate::control::controller::Measurement {
            displacement_m: Links::from_fn(|i, _| {
                self.position_sensors[i].read(self.cylinders[i].displacement_m, &mut self.rng)
            }),
            p1_pa: Links::from_fn(|i, _| {
                self.head_sensors[i].read(self.cylinders[i].p1_pa, &mut self.rng)
            }),
            p2_pa: Links::from_fn(|i, _| {
                self.rod_sensors[i].read(self.cylinders[i].p2_pa, &mut self.rng)
            }),
            supply_pa: self.supply_sensor.read(supply_abs_pa, &mut self.rng),
        };
        let computed = self
            .controller
            .tick(&self.nominal_geometry, &self.field, &meas);
        // The computer's own time: the command reaches the valves
        // `computation_delay_samples` periods after its readings.
        let command = if self.scenario.computation_delay_samples == 0 {
            computed
        } else {
            self.pending_commands.push_back(computed);
            self.pending_commands.pop_front().unwrap_or(computed)
        };
        // The valves deliver at most their own limit (a faulty one less).
        self.valve_v = Links::from_fn(|i, _| {
            let lim = self.valve_limit_v[i];
            command[i].clamp(-lim, lim)
        });
        self.last_measurement = meas;
        self.integrate_plant(self.sample_period_s());
        self.ticks += 1;
        self.time_s = self.ticks as f64 * self.sample_period_s();
        self.operator.advance(self.time_s);
        self.update_true_pose();
        if self.ticks.is_multiple_of(TRAIL_EVERY_TICKS) {
            if self.trail.len() == TRAIL_CAPACITY {
                self.trail.pop_front();
                self.trail_error.pop_front();
            }
            let c = self.geometry.platform_centre_world(&self.pose_true);
            self.trail.push_back([c.x as f32, c.y as f32, c.z as f32]);
            self.trail_error.push_back(self.stiffness_error() as f32);
        }
    }

    /// Updates the cached per-cylinder view, the applied wrench and link loads.
    fn update_true_pose(&mut self) {
        let h = self.plant_state.pose;
        let j = self.geometry.jacobian(&h);
        let l = self.geometry.inverse_unchecked(&h);
        let l_dot = j * self.plant_state.velocity;
        for i in 0..6 {
            self.cylinders[i] = CylinderState {
                displacement_m: l[i],
                velocity_m_per_s: l_dot[i],
                p1_pa: self.plant_state.p1_pa[i],
                p2_pa: self.plant_state.p2_pa[i],
            };
        }
        self.pose_true = h;
        self.velocity_true = self.plant_state.velocity;
        self.wrench_true = self.operator_wrench(self.time_s, &h, &self.velocity_true);
    }

    /// The fingertip's wrench for pose `h` and velocity `h_dot` (force and
    /// torque at the centre, the torque as the generalised force of the
    /// roll-pitch-yaw angles, which near the standard posture is the torque
    /// about the hand axes).
    fn operator_wrench(&self, t_s: f64, h: &Hand, h_dot: &Hand) -> Hand {
        let p = Vector3::new(h[0], h[1], h[2]);
        let v = Vector3::new(h_dot[0], h_dot[1], h_dot[2]);
        let f = self.operator.force_n(t_s, &p, &v);
        let tau = self.operator.torque_n_m(t_s);
        Hand::new(f.x, f.y, f.z, tau.x, tau.y, tau.z)
    }

    /// Integrates the plant over `period_s` with the valve voltages held.
    fn integrate_plant(&mut self, period_s: f64) {
        let mut state = self.plant_state;
        let wrench = |t: f64, h: &Hand, v: &Hand| self.operator_wrench(t, h, v);
        let report = plant::step_model(
            &self.geometry,
            &self.plant,
            self.scenario.plant_physics.as_ref(),
            &self.platform,
            &mut state,
            &self.valve_v,
            self.supply_scale,
            self.time_s,
            period_s,
            self.scenario.plant_substeps,
            &wrench,
        );
        self.plant_state = state;
        self.end_stop = report.at_end_stop;
        self.numerical_resets += report.numerical_resets;
    }

    /// Realised stiffness along `axis`: force / displacement from `h_0` (N/mm),
    /// or torque / rotation (N m/rad) on a rotation axis, NaN where the
    /// displacement is below the scenario's threshold (m, or rad).
    pub fn realized_stiffness(&self, axis: Axis, force_n: f64) -> f64 {
        let i = axis.index();
        let d = self.pose_true[i] - self.controller.home[i];
        if d.abs() < self.scenario.min_displacement_m || !force_n.is_finite() {
            f64::NAN
        } else if axis.is_translation() {
            force_n / (d * 1e3)
        } else {
            force_n / d
        }
    }

    /// Model stiffness along `axis` at the current true pose (N/mm or N m/rad):
    /// the stiffness felt along it with the other axes free
    /// ([`StiffnessField::felt_at`]), the diagonal entry of an uncoupled K.
    pub fn model_stiffness(&self, axis: Axis) -> f64 {
        let h = &self.pose_true;
        let k = self.field.felt_at(axis, &Vector3::new(h[0], h[1], h[2]));
        if axis.is_translation() { k * 1e-3 } else { k }
    }

    /// The translational block of `K(h)^-1` at the current true pose, row
    /// by row (m/N): the displacement a unit force at the fingertip asks for
    /// (coupled through the rotations where `K` couples them). Zeros where K
    /// cannot be inverted.
    pub fn translational_compliance_m_per_n(&self) -> [[f32; 3]; 3] {
        translational_compliance_m_per_n(&self.field, &self.pose_true)
    }

    /// The sample row of the current state.
    pub fn sample(&self) -> Sample {
        let axis = self.scenario.displayed_axis;
        let a = axis.index();
        let est = self.controller.wrench_estimate;
        Sample {
            t_s: self.time_s,
            pose: self.pose_true.into(),
            force_true_n: [
                self.wrench_true[0],
                self.wrench_true[1],
                self.wrench_true[2],
            ],
            force_est_n: [est[0], est[1], est[2]],
            torque_true_n_m: [
                self.wrench_true[3],
                self.wrench_true[4],
                self.wrench_true[5],
            ],
            torque_est_n_m: [est[3], est[4], est[5]],
            k_model_n_per_mm: self.model_stiffness(axis),
            k_realized_true_n_per_mm: self.realized_stiffness(axis, self.wrench_true[a]),
            k_realized_est_n_per_mm: self.realized_stiffness(axis, est[a]),
            fault_detected: self
                .controller
                .faults
                .iter()
                .find(|f| f.reaction() != Reaction::None)
                .copied(),
            channels: {
                let m = &self.last_measurement;
                // The sensors read absolute pressure; the simulation keeps it
                // as the deviation from the plant's operating pressure.
                let p0 = self.plant.operating_pressure_pa;
                Channels {
                    p1_abs_kpa: std::array::from_fn(|i| ((m.p1_pa[i] + p0) * 1e-3) as f32),
                    p2_abs_kpa: std::array::from_fn(|i| ((m.p2_pa[i] + p0) * 1e-3) as f32),
                    u_v: std::array::from_fn(|i| self.controller.valve_command_v[i] as f32),
                }
            },
        }
    }

    /// Faults the controller reports now: what its detector found in the
    /// readings, then what its own loop noticed (a reference clamped to the
    /// stroke, forward kinematics failing). Nothing here reads the plant.
    pub fn faults(&self) -> Vec<Fault> {
        let mut out = self.controller.faults.clone();
        let flags = &self.controller.flags;
        for leg in 0..6 {
            if flags.reference_clamped[leg] {
                out.push(Fault::ReferenceClamped { leg });
            }
        }
        if flags.fk_failed {
            out.push(Fault::ForwardKinematicsFailed);
        }
        out
    }

    /// Ground truth, for the run monitor: rods in their end-stop cushion.
    pub fn plant_at_end_stop(&self) -> [bool; 6] {
        self.end_stop
    }

    /// Ground truth, for the run monitor: legs with a chamber pressure at 0
    /// (absolute) or at the supply.
    pub fn plant_pressure_at_limit(&self) -> [bool; 6] {
        let (p_lo, p_hi) = self.plant.pressure_bounds();
        let p_hi = p_hi.min(
            self.plant.supply_pressure_pa * self.supply_scale - self.plant.operating_pressure_pa,
        );
        let near = |p: f64| p <= p_lo + 1.0 || p >= p_hi - 1.0;
        std::array::from_fn(|i| near(self.cylinders[i].p1_pa) || near(self.cylinders[i].p2_pa))
    }

    /// Realised (true force) minus model stiffness along the displayed axis,
    /// as a fraction of the model; NaN where the realised one is undefined.
    fn stiffness_error(&self) -> f64 {
        let axis = self.scenario.displayed_axis;
        let model = self.model_stiffness(axis);
        let realised = self.realized_stiffness(axis, self.wrench_true[axis.index()]);
        if realised.is_finite() && model.abs() > 1e-12 {
            (realised - model) / model
        } else {
            f64::NAN
        }
    }

    /// What [`Self::field_grid`] depends on: the field's revision and the
    /// 0.5 mm bucket of the out-of-plane offset (equal keys, equal grids
    /// but for where in the bucket it was sampled).
    pub fn field_grid_key(&self) -> (u64, i64) {
        let (ua, va) = self.scenario.field_plane.axes();
        let out_axis = 3 - ua.index() - va.index();
        (
            self.field_revision,
            grid_offset_bucket(self.pose_true[out_axis]),
        )
    }

    /// Samples the field on its display plane (cached until the field changes).
    pub fn field_grid(&mut self) -> FieldGrid {
        let (ua, va) = self.scenario.field_plane.axes();
        let out_axis = 3 - ua.index() - va.index();
        self.field_grid_at(self.pose_true[out_axis])
    }

    /// Samples the field on its display plane at the hand coordinate
    /// `offset` (m) of the out-of-plane axis, as [`Self::field_grid`] does
    /// for the current pose (a replay asks for a logged pose's grid).
    pub fn field_grid_at(&mut self, offset: f64) -> FieldGrid {
        let plane = self.scenario.field_plane;
        let axis = self.scenario.displayed_axis;
        let (ua, va) = plane.axes();
        let out_axis = 3 - ua.index() - va.index();
        let offset_key = grid_offset_bucket(offset);
        if let Some((rev, key, grid)) = &self.grid_cache
            && *rev == self.field_revision
            && *key == offset_key
        {
            return grid.clone();
        }
        let c = self.operator.params.centre_m;
        // The grid covers what the fingertip's target can reach, plus a margin.
        let half = |axis: crate::world::field::Axis| match self.operator.params.motion.reach_m() {
            Some(r) => (r[axis.index()] + GRID_MARGIN_M).max(GRID_MIN_HALF_EXTENT_M),
            None => GRID_HALF_EXTENT_M,
        };
        let (hu, hv) = (half(ua), half(va));
        let (u0, u1) = (c[ua.index()] - hu, c[ua.index()] + hu);
        let (v0, v1) = (c[va.index()] - hv, c[va.index()] + hv);
        let scale = if axis.is_translation() { 1e-3 } else { 1.0 };
        let n = GRID_SAMPLES;
        let mut values = Vec::with_capacity(n * n);
        for iv in 0..n {
            for iu in 0..n {
                let mut p = Vector3::zeros();
                p[ua.index()] = u0 + (u1 - u0) * iu as f64 / (n - 1) as f64;
                p[va.index()] = v0 + (v1 - v0) * iv as f64 / (n - 1) as f64;
                p[out_axis] = offset;
                values.push((self.field.felt_at(axis, &p) * scale) as f32);
            }
        }
        // The colour bar's range: the extremes of the field as sampled here,
        // not the base plus every bump's amplitude (bumps apart, or on
        // other planes, never add up to that).
        // The samples miss a bump's peak between them (fig7's 1.5 N/mm came
        // out 1.493): each bump's centre on this plane is sampled too.
        let mut extra = Vec::new();
        for b in &self.field.bumps {
            let mut p = b.centre_m;
            p[out_axis] = offset;
            let inside = (u0..=u1).contains(&p[ua.index()]) && (v0..=v1).contains(&p[va.index()]);
            if inside {
                extra.push((self.field.felt_at(axis, &p) * scale) as f32);
            }
        }
        let (lo, hi) = sampled_range(&[values.as_slice(), extra.as_slice()].concat())
            .unwrap_or_else(|| {
                let (lo, hi) = self.field.felt_range(axis);
                ((lo * scale) as f32, (hi * scale) as f32)
            });
        let grid = FieldGrid {
            axis,
            plane,
            u_range_m: [u0 as f32, u1 as f32],
            v_range_m: [v0 as f32, v1 as f32],
            offset_m: offset as f32,
            relief_base_m: c[out_axis] as f32,
            press_n: self.operator.params.press_force_n.map(|v| v as f32).into(),
            nu: n,
            nv: n,
            values,
            min: lo,
            max: hi,
            revision: self.field_revision,
        };
        self.grid_cache = Some((self.field_revision, offset_key, grid.clone()));
        grid
    }

    /// The operator's target point in the world frame when it pulls the
    /// fingertip (coupled axes or a target set from outside), else `None`.
    pub fn target_world_m(&self) -> Option<[f32; 3]> {
        target_world_m(&self.geometry, &self.operator, self.time_s)
    }

    /// Everything a frame shows.
    pub fn snapshot(&mut self) -> Snapshot {
        let h = self.pose_true;
        let g = &self.geometry;
        let c = g.platform_centre_world(&h);
        let m = world_from_platform(g, &h);
        let to32 = |v: Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
        let sample = self.sample();
        let target = self.target_world_m();
        let field = self.field_grid();
        let g = &self.geometry;
        Snapshot {
            time_s: self.time_s,
            hand_pose: h.into(),
            standard_height_m: g.standard_height_m as f32,
            world_from_platform: m,
            base_joints_world_m: std::array::from_fn(|i| to32(g.base_joints_m[i])),
            platform_joints_world_m: std::array::from_fn(|i| to32(g.platform_joint_world(&h, i))),
            platform_radius_m: g.platform_joints_m[0].norm() as f32,
            base_radius_m: g.base_joints_m[0].norm() as f32,
            leg_displacement_m: std::array::from_fn(|i| self.cylinders[i].displacement_m as f32),
            leg_standard_length_m: std::array::from_fn(|i| g.standard_leg_length_m[i] as f32),
            stroke_range_m: [g.stroke_min_m as f32, g.stroke_max_m as f32],
            pressures_pa: std::array::from_fn(|i| {
                [
                    self.cylinders[i].p1_pa as f32,
                    self.cylinders[i].p2_pa as f32,
                ]
            }),
            valve_v: std::array::from_fn(|i| self.valve_v[i] as f32),
            valve_limit_v: self.plant.valve_limit_v as f32,
            force_true_n: sample.force_true_n.map(|v| v as f32),
            force_est_n: sample.force_est_n.map(|v| v as f32),
            torque_true_n_m: sample.torque_true_n_m.map(|v| v as f32),
            torque_est_n_m: sample.torque_est_n_m.map(|v| v as f32),
            compliance_m_per_n: self.translational_compliance_m_per_n(),
            fingertip_world_m: to32(c),
            target_world_m: target,
            stiffness_model: sample.k_model_n_per_mm as f32,
            stiffness_realized_true: sample.k_realized_true_n_per_mm as f32,
            stiffness_realized_est: sample.k_realized_est_n_per_mm as f32,
            field,
            trail_world_m: self.trail.iter().copied().collect(),
            trail_stiffness_error: self.trail_error.iter().copied().collect(),
            faults: self.faults(),
            reaction: self.controller.reaction,
            faults_injected: self.injected_faults(),
        }
    }
}

/// What the run monitor's tests set by hand, without a tick: the clock, the
/// true pose and velocity, the cylinders and the end-stop flags.
#[cfg(test)]
pub(crate) struct TruthForTest<'a> {
    pub pose: &'a mut Hand,
    pub velocity: &'a mut Hand,
    pub cylinders: &'a mut [CylinderState; 6],
    pub end_stop: &'a mut [bool; 6],
}

#[cfg(test)]
impl Simulation {
    /// Sets the clock to `time_s` and lets `f` overwrite the ground truth
    /// the run monitor reads (a test seam: the monitor's checks on states
    /// no scenario reaches on purpose).
    pub(crate) fn overwrite_truth_for_test(
        &mut self,
        time_s: f64,
        f: impl FnOnce(TruthForTest<'_>),
    ) {
        self.time_s = time_s;
        f(TruthForTest {
            pose: &mut self.pose_true,
            velocity: &mut self.velocity_true,
            cylinders: &mut self.cylinders,
            end_stop: &mut self.end_stop,
        });
    }
}

/// Where `operator`'s target is at `t_s` in the world frame of `geometry`,
/// when it pulls the fingertip; shared by [`Simulation::snapshot`] and replays.
pub fn target_world_m(geometry: &Geometry, operator: &Operator, t_s: f64) -> Option<[f32; 3]> {
    if operator.params.coupled.iter().any(|c| *c) || operator.external_target_m.is_some() {
        let t = operator.target_m(t_s);
        let c = geometry.platform_centre_world(&Hand::new(t.x, t.y, t.z, 0.0, 0.0, 0.0));
        Some([c.x as f32, c.y as f32, c.z as f32])
    } else {
        None
    }
}

/// Smallest and largest finite value of a sampled grid, `None` when it has none.
fn sampled_range(values: &[f32]) -> Option<(f32, f32)> {
    values
        .iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, &v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// The 0.5 mm bucket of an out-of-plane offset (m) the field grid is cached by.
pub fn grid_offset_bucket(offset_m: f64) -> i64 {
    (offset_m * 2000.0).round() as i64
}

/// The translational block of `field`'s `K(h)^-1` at pose `h`, row by row
/// (m/N); zeros where K cannot be inverted.
pub fn translational_compliance_m_per_n(field: &StiffnessField, h: &Hand) -> [[f32; 3]; 3] {
    let k = field.matrix_at(h);
    let c = k
        .cholesky()
        .map(|ch| ch.inverse())
        .or_else(|| k.try_inverse())
        .unwrap_or_else(nalgebra::Matrix6::zeros);
    std::array::from_fn(|r| std::array::from_fn(|col| c[(r, col)] as f32))
}

/// The platform frame in the world for hand pose `h`: a column-major 4x4
/// (rotation columns, then the platform centre), as [`Snapshot`] carries it.
pub fn world_from_platform(geometry: &Geometry, h: &Hand) -> [[f32; 4]; 4] {
    let r = crate::device::kinematics::rotation_from_rpy(h[3], h[4], h[5]);
    let c = geometry.platform_centre_world(h);
    let mut m = [[0.0f32; 4]; 4];
    for col in 0..3 {
        for row in 0..3 {
            m[col][row] = r[(row, col)] as f32;
        }
    }
    m[3] = [c.x as f32, c.y as f32, c.z as f32, 1.0];
    m
}
