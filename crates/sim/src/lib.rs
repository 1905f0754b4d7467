//! Simulation core of the compliance display (no GPU, no windowing).
//!
//! The crate is six rooms, each using only the rooms before it (enforced by
//! `scripts/import-graph.py --check`):
//!
//! 1. [`device`]: the platform's kinematics, one cylinder's pneumatics, the
//!    converters, and the true plant.
//! 2. [`world`]: the stiffness field, the fingertip, scripted and injected
//!    faults, perception.
//! 3. [`control`]: the paper's observer-based compliance controller, its
//!    rod-speed filter and its fault detector, seeing only readings.
//! 4. [`scenario`]: TOML scenarios loaded and checked, one file per section.
//! 5. [`run`]: the simulation, its snapshots, the run monitor, timeline,
//!    log columns and replay.
//! 6. [`study`]: experiments, identification, stability, soak, plant family.
//!
//! The most used types are re-exported here.
#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate guards against NaN as well as non-positive
// values: the negation is the point, `partial_cmp` would hide it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod control;
pub mod device;
pub mod input;
pub mod run;
pub mod scenario;
pub mod study;
pub mod text;
pub mod world;

pub use device::kinematics::{Geometry, Hand, Links};
pub use run::simulation::{Sample, Simulation};
pub use run::snapshot::{Fault, FieldGrid, Reaction, Snapshot};
pub use scenario::{Scenario, ScenarioError};
pub use world::field::{Axis, Plane, StiffnessField};
