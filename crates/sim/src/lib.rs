//! Simulation core of the compliance display (no GPU, no windowing).
//!
//! A six-cylinder pneumatic Stewart platform ([`kinematics`], [`pneumatics`]),
//! sensed through 12-bit converters ([`sensors`]), driven by the paper's
//! observer-based compliance controller ([`control`]) so that a virtual fingertip
//! ([`operator`]) feels a stiffness field ([`field`]). [`simulation`] ties it
//! together; [`snapshot`] is the plain data a renderer reads each frame;
//! [`scenario`] loads and checks TOML scenarios; [`experiment`] runs and measures.
#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate guards against NaN as well as non-positive
// values: the negation is the point, `partial_cmp` would hide it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod columns;
pub mod control;
pub mod detect;
pub mod experiment;
pub mod fault_script;
pub mod field;
pub mod identify;
pub mod injection;
pub mod kinematics;
pub mod monitor;
pub mod operator;
pub mod perception;
pub mod plant;
pub mod plant_family;
pub mod pneumatics;
pub mod principal;
pub mod replay;
pub mod scenario;
pub mod sensors;
pub mod simulation;
pub mod snapshot;
pub mod soak;
pub mod stability;
pub mod timeline;
pub mod velocity_filter;

pub use field::{Axis, Plane, StiffnessField};
pub use kinematics::{Geometry, Hand, Links};
pub use scenario::{Scenario, ScenarioError};
pub use simulation::{Sample, Simulation};
pub use snapshot::{Fault, FieldGrid, Reaction, Snapshot};
