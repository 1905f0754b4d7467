//! The device: what the platform is, whether true or believed.
//!
//! The Stewart platform's geometry ([`kinematics`]), one cylinder's pneumatics
//! ([`pneumatics`], the paper's Eq. 3-4, the controller's model structure),
//! the physical air side of a cylinder ([`chamber`]: volumes, polytropic
//! air, the valve as an orifice), the A/D and D/A converters ([`sensors`])
//! and the true plant integrated over a period ([`plant`]).
//! The controller uses the first three with its *nominal* parameters; only
//! the simulation's world holds a [`plant::Plant`].
//!
//! May use: nothing else in this crate (the lowest room).
//! Architecture invariant: nothing in `control/` uses [`plant`]
//! (`scripts/import-graph.py --check` enforces it).

pub mod chamber;
pub mod kinematics;
pub mod plant;
pub mod pneumatics;
pub mod sensors;
