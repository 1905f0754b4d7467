//! [`Timeline`]: a bounded store of every control tick of a run, compact
//! enough for hours, from which the [`Snapshot`] of any stored instant is
//! rebuilt (the app's scrub bar, `render`/`record`/`gui --replay`).
//!
//! Per tick it keeps the [`Sample`] (the CSV row: pose, forces, stiffness)
//! and a [`TickExtras`] (pressures, valve commands, target, an index into the
//! distinct fault sets and one into the distinct field grids). The legs come
//! from inverse kinematics of the pose, exactly as the live simulation draws
//! them; the trail is rebuilt from the stored poses every
//! [`TRAIL_EVERY_TICKS`] ticks. Grids and fault sets are interned: a tick
//! stores a `u32` for each, and only a new field or offset bucket stores a
//! new 64x64 grid.

use std::collections::{HashMap, VecDeque};

use crate::device::kinematics::{Geometry, Hand};
use crate::run::simulation::{
    Sample, Simulation, TRAIL_CAPACITY, TRAIL_EVERY_TICKS, grid_offset_bucket,
};
use crate::run::snapshot::{Fault, FieldGrid, Snapshot};

/// What a tick needs beyond its [`Sample`] to redraw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickExtras {
    /// Chamber pressure deviations `[p1, p2]` of each leg (Pa); zero in a replayed CSV.
    pub pressures_pa: [[f32; 2]; 6],
    /// Valve command of each leg (V); zero in a replayed CSV.
    pub valve_v: [f32; 6],
    /// The operator's target in the world frame when it pulls (m).
    pub target_world_m: Option<[f32; 3]>,
    /// The controller's fault reaction; none in a replayed CSV.
    pub reaction: crate::run::snapshot::Reaction,
    faults: u32,
    grid: u32,
}

/// Ticks a [`Timeline`] keeps by default: 66.7 min at the 10 ms period.
pub const DEFAULT_CAPACITY_TICKS: usize = 400_000;

/// The constants of a run a snapshot needs besides the tick's data.
#[derive(Debug, Clone)]
struct Frame {
    geometry: Geometry,
    field: crate::world::field::StiffnessField,
    valve_limit_v: f32,
    period_s: f64,
}

/// Every tick of a run, oldest dropped beyond the capacity.
#[derive(Debug, Clone)]
pub struct Timeline {
    samples: VecDeque<Sample>,
    extras: VecDeque<TickExtras>,
    capacity: usize,
    truncated: bool,
    frame: Frame,
    grids: Vec<FieldGrid>,
    grid_index: HashMap<(u64, i64), u32>,
    fault_sets: Vec<Vec<Fault>>,
    fault_index: HashMap<Vec<Fault>, u32>,
}

impl Timeline {
    /// An empty timeline for runs of `sim`'s device, keeping at most
    /// `capacity` ticks (at least 1).
    pub fn new(sim: &Simulation, capacity: usize) -> Self {
        // Reserved up front (address space: pages become resident as ticks
        // are stored), so the queues never double past the capacity.
        let reserve = capacity.clamp(1, DEFAULT_CAPACITY_TICKS);
        Self {
            samples: VecDeque::with_capacity(reserve),
            extras: VecDeque::with_capacity(reserve),
            capacity: capacity.max(1),
            truncated: false,
            frame: Frame {
                geometry: sim.geometry.clone(),
                field: sim.field().clone(),
                valve_limit_v: sim.plant.valve_limit_v as f32,
                period_s: sim.sample_period_s(),
            },
            grids: Vec::new(),
            grid_index: HashMap::new(),
            fault_sets: Vec::new(),
            fault_index: HashMap::new(),
        }
    }

    /// Appends `sim`'s current tick (call after every tick, and once at the start).
    pub fn push_sim(&mut self, sim: &mut Simulation) {
        let c = sim.cylinders();
        let pressures_pa = std::array::from_fn(|i| [c[i].p1_pa as f32, c[i].p2_pa as f32]);
        let v = sim.valve_v();
        let valve_v = std::array::from_fn(|i| v[i] as f32);
        let target_world_m = sim.target_world_m();
        let faults = sim.faults();
        // The grid is fetched (a 16 kB copy) only when its key is new.
        let key = sim.field_grid_key();
        let grid = match self.grid_index.get(&key) {
            Some(i) => *i,
            None => self.intern_grid(sim.field_grid()),
        };
        let reaction = sim.controller.reaction;
        self.push_indexed(
            sim.sample(),
            pressures_pa,
            valve_v,
            target_world_m,
            faults,
            grid,
        );
        if let Some(x) = self.extras.back_mut() {
            x.reaction = reaction;
        }
    }

    /// Appends one tick. Its field grid is the one stored under `grid_key`
    /// (field revision, offset bucket), or `grid()` when there is none yet.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        sample: Sample,
        pressures_pa: [[f32; 2]; 6],
        valve_v: [f32; 6],
        target_world_m: Option<[f32; 3]>,
        faults: Vec<Fault>,
        grid_key: (u64, i64),
        grid: impl FnOnce() -> FieldGrid,
    ) {
        let grid = match self.grid_index.get(&grid_key) {
            Some(i) => *i,
            None => self.intern_grid(grid()),
        };
        self.push_indexed(sample, pressures_pa, valve_v, target_world_m, faults, grid);
    }

    /// Appends one tick whose grid is already stored (index `grid`).
    #[allow(clippy::too_many_arguments)]
    fn push_indexed(
        &mut self,
        sample: Sample,
        pressures_pa: [[f32; 2]; 6],
        valve_v: [f32; 6],
        target_world_m: Option<[f32; 3]>,
        faults: Vec<Fault>,
        grid: u32,
    ) {
        let faults = self.intern_faults(faults);
        if self.samples.len() == self.capacity {
            self.samples.pop_front();
            self.extras.pop_front();
            self.truncated = true;
        }
        self.samples.push_back(sample);
        self.extras.push_back(TickExtras {
            pressures_pa,
            valve_v,
            target_world_m,
            reaction: crate::run::snapshot::Reaction::None,
            faults,
            grid,
        });
    }

    fn intern_faults(&mut self, faults: Vec<Fault>) -> u32 {
        if let Some(last) = self.extras.back()
            && self.fault_sets[last.faults as usize] == faults
        {
            return last.faults;
        }
        if let Some(i) = self.fault_index.get(&faults) {
            return *i;
        }
        let i = self.fault_sets.len() as u32;
        self.fault_index.insert(faults.clone(), i);
        self.fault_sets.push(faults);
        i
    }

    /// Stores a grid not stored yet: one per field revision and 0.5 mm
    /// bucket of the out-of-plane offset, as the simulation caches them.
    fn intern_grid(&mut self, grid: FieldGrid) -> u32 {
        let key = (grid.revision, grid_offset_bucket(f64::from(grid.offset_m)));
        let i = self.grids.len() as u32;
        self.grid_index.insert(key, i);
        self.grids.push(grid);
        i
    }

    /// Distinct grids and fault sets stored.
    pub fn interned(&self) -> (usize, usize) {
        (self.grids.len(), self.fault_sets.len())
    }

    /// Ticks stored.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Whether the oldest ticks have been dropped.
    pub fn truncated(&self) -> bool {
        self.truncated
    }

    /// Every stored sample, oldest first (the plots and the CSV export).
    pub fn samples(&self) -> &VecDeque<Sample> {
        &self.samples
    }

    /// The extras of tick `i` (0 = oldest stored).
    pub fn extras(&self, i: usize) -> Option<&TickExtras> {
        self.extras.get(i)
    }

    /// The stored time span `[first, last]` (s), `None` when empty.
    pub fn span_s(&self) -> Option<(f64, f64)> {
        Some((self.samples.front()?.t_s, self.samples.back()?.t_s))
    }

    /// The index of the stored tick nearest to `t_s` (clamped to the span),
    /// `None` when empty.
    pub fn index_at(&self, t_s: f64) -> Option<usize> {
        if self.samples.is_empty() {
            return None;
        }
        let i = self.samples.partition_point(|s| s.t_s < t_s);
        if i == 0 {
            return Some(0);
        }
        if i == self.samples.len() {
            return Some(i - 1);
        }
        let (a, b) = (self.samples[i - 1].t_s, self.samples[i].t_s);
        Some(if t_s - a <= b - t_s { i - 1 } else { i })
    }

    /// Approximate heap bytes held: the per-tick queues (allocated capacity),
    /// the interned grids and fault sets.
    pub fn heap_bytes(&self) -> usize {
        let per_tick = std::mem::size_of::<Sample>() + std::mem::size_of::<TickExtras>();
        let ticks = self.samples.capacity().max(self.extras.capacity()) * per_tick;
        let grids: usize = self
            .grids
            .iter()
            .map(|g| std::mem::size_of::<FieldGrid>() + g.values.capacity() * 4)
            .sum();
        let faults: usize = self
            .fault_sets
            .iter()
            .map(|f| 2 * (24 + f.capacity() * std::mem::size_of::<Fault>()))
            .sum();
        ticks + grids + faults + self.grid_index.capacity() * 24
    }

    /// Bytes stored per tick (sample and extras).
    pub const fn bytes_per_tick() -> usize {
        std::mem::size_of::<Sample>() + std::mem::size_of::<TickExtras>()
    }

    /// The snapshot of stored tick `i` (0 = oldest stored): what the live
    /// simulation's [`Simulation::snapshot`] showed at that tick, `None`
    /// beyond the end.
    pub fn snapshot(&self, i: usize) -> Option<Snapshot> {
        let s = self.samples.get(i)?;
        let x = self.extras.get(i)?;
        let g = &self.frame.geometry;
        let h = Hand::from_row_slice(&s.pose);
        let c = g.platform_centre_world(&h);
        let m = crate::run::simulation::world_from_platform(g, &h);
        let to32 = |v: nalgebra::Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
        let l = g.inverse_unchecked(&h);
        let (trail_world_m, trail_stiffness_error) = self.trail(i);
        Some(Snapshot {
            time_s: s.t_s,
            hand_pose: s.pose,
            standard_height_m: g.standard_height_m as f32,
            world_from_platform: m,
            base_joints_world_m: std::array::from_fn(|k| to32(g.base_joints_m[k])),
            platform_joints_world_m: std::array::from_fn(|k| to32(g.platform_joint_world(&h, k))),
            platform_radius_m: g.platform_joints_m[0].norm() as f32,
            base_radius_m: g.base_joints_m[0].norm() as f32,
            leg_displacement_m: std::array::from_fn(|k| l[k] as f32),
            leg_standard_length_m: std::array::from_fn(|k| g.standard_leg_length_m[k] as f32),
            stroke_range_m: [g.stroke_min_m as f32, g.stroke_max_m as f32],
            pressures_pa: x.pressures_pa,
            valve_v: x.valve_v,
            valve_limit_v: self.frame.valve_limit_v,
            force_true_n: s.force_true_n.map(|v| v as f32),
            force_est_n: s.force_est_n.map(|v| v as f32),
            torque_true_n_m: s.torque_true_n_m.map(|v| v as f32),
            torque_est_n_m: s.torque_est_n_m.map(|v| v as f32),
            compliance_m_per_n: crate::run::simulation::translational_compliance_m_per_n(
                &self.frame.field,
                &h,
            ),
            fingertip_world_m: to32(c),
            target_world_m: x.target_world_m,
            stiffness_model: s.k_model_n_per_mm as f32,
            stiffness_realized_true: s.k_realized_true_n_per_mm as f32,
            stiffness_realized_est: s.k_realized_est_n_per_mm as f32,
            field: self.grids[x.grid as usize].clone(),
            trail_world_m,
            trail_stiffness_error,
            faults: self.fault_sets[x.faults as usize].clone(),
            reaction: x.reaction,
            // Ground truth of the injections is not stored per tick.
            faults_injected: Vec::new(),
        })
    }

    /// The tick number of a sample (its time over the period).
    fn tick_of(&self, s: &Sample) -> u64 {
        (s.t_s / self.frame.period_s).round().max(0.0) as u64
    }

    /// The trail as the live simulation kept it at stored tick `i`: the
    /// contact point every [`TRAIL_EVERY_TICKS`] ticks after the start, the
    /// last [`TRAIL_CAPACITY`] of them, with the stiffness error of each.
    fn trail(&self, i: usize) -> (Vec<[f32; 3]>, Vec<f32>) {
        let g = &self.frame.geometry;
        let mut points = Vec::new();
        let mut errors = Vec::new();
        for s in self.samples.range(..=i).rev() {
            let tick = self.tick_of(s);
            if tick == 0 || points.len() == TRAIL_CAPACITY {
                break;
            }
            if !tick.is_multiple_of(TRAIL_EVERY_TICKS) {
                continue;
            }
            let c = g.platform_centre_world(&Hand::from_row_slice(&s.pose));
            points.push([c.x as f32, c.y as f32, c.z as f32]);
            errors.push(stiffness_error(s) as f32);
        }
        points.reverse();
        errors.reverse();
        (points, errors)
    }
}

/// Realised (true force) minus model stiffness as a fraction of the model,
/// NaN where undefined: what the live trail stores.
fn stiffness_error(s: &Sample) -> f64 {
    let (model, realised) = (s.k_model_n_per_mm, s.k_realized_true_n_per_mm);
    if realised.is_finite() && model.abs() > 1e-12 {
        (realised - model) / model
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn run(name: &str, ticks: usize, capacity: usize) -> (Simulation, Timeline) {
        let mut sim = Simulation::new(Scenario::load(name).expect("built-in"));
        let mut tl = Timeline::new(&sim, capacity);
        tl.push_sim(&mut sim);
        for _ in 0..ticks {
            sim.tick();
            tl.push_sim(&mut sim);
        }
        (sim, tl)
    }

    #[test]
    fn stored_tick_redraws_as_the_live_snapshot() {
        let (mut sim, tl) = run("fig7", 700, 1000);
        let live = sim.snapshot();
        let replayed = tl.snapshot(tl.len() - 1).expect("stored");
        assert_eq!(replayed.trail_world_m.len(), live.trail_world_m.len());
        for (a, b) in replayed.trail_world_m.iter().zip(&live.trail_world_m) {
            assert!((0..3).all(|k| (a[k] - b[k]).abs() < 1e-7), "{a:?} {b:?}");
        }
        // The trail's error is computed in f32 live and f64 here.
        for (a, b) in replayed
            .trail_stiffness_error
            .iter()
            .zip(&live.trail_stiffness_error)
        {
            assert!(a.is_nan() == b.is_nan() && (a.is_nan() || (a - b).abs() < 1e-5));
        }
        let strip = |mut s: Snapshot| {
            s.trail_world_m.clear();
            s.trail_stiffness_error.clear();
            s
        };
        assert_eq!(strip(replayed), strip(live));
    }

    #[test]
    fn scrubbing_back_gives_the_snapshot_of_that_tick() {
        let mut sim = Simulation::new(Scenario::load("fig8").expect("built-in"));
        let mut tl = Timeline::new(&sim, 10_000);
        tl.push_sim(&mut sim);
        let mut then = None;
        for k in 1..=1500 {
            sim.tick();
            tl.push_sim(&mut sim);
            if k == 600 {
                then = Some(sim.snapshot());
            }
        }
        let then = then.expect("taken");
        let back = tl
            .snapshot(tl.index_at(6.0).expect("stored"))
            .expect("stored");
        assert_eq!(back.time_s, then.time_s);
        assert_eq!(back.hand_pose, then.hand_pose);
        assert_eq!(back.pressures_pa, then.pressures_pa);
        assert_eq!(back.field, then.field);
        assert_eq!(back.trail_world_m.len(), then.trail_world_m.len());
        let last = |v: &Vec<[f32; 3]>| v.last().copied();
        assert_eq!(last(&back.trail_world_m), last(&then.trail_world_m));
    }

    #[test]
    fn capacity_bounds_and_index_at() {
        let (sim, tl) = run("fig7", 300, 100);
        assert_eq!(tl.len(), 100);
        assert!(tl.truncated());
        let (t0, t1) = tl.span_s().expect("not empty");
        assert!((t1 - sim.time_s()).abs() < 1e-12);
        assert!((t1 - t0 - 99.0 * sim.sample_period_s()).abs() < 1e-9);
        assert_eq!(tl.index_at(-5.0), Some(0));
        assert_eq!(tl.index_at(1e9), Some(99));
        assert_eq!(tl.index_at(t0 + 0.0504), Some(5));
        assert_eq!(tl.snapshot(99).map(|s| s.time_s), Some(t1));
        assert!(tl.snapshot(100).is_none());
    }

    #[test]
    fn grids_and_faults_are_interned() {
        let (_, tl) = run("fig7", 500, 1000);
        assert!(tl.grids.len() < 20, "{} grids", tl.grids.len());
        assert!(tl.heap_bytes() < 501 * Timeline::bytes_per_tick() + 20 * 20_000 + 100_000);
        // docs/REPLAY.md: 264 B of sample and 100 B of extras per tick.
        assert_eq!(
            (std::mem::size_of::<Sample>(), Timeline::bytes_per_tick()),
            (264, 364)
        );
    }
}
