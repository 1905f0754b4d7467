//! The controller: all that a real controller would run, seeing only what a
//! real controller sees.
//!
//! [`measurement`] is what it reads each tick (quantised readings),
//! [`controller`] the paper's observer-based compliance controller (Fig. 3,
//! Eq. 5), [`velocity_filter`] the rod-speed estimate its friction law is
//! evaluated on, [`detect`] the fault detector on the same readings and
//! commands, [`fault`] its verdicts and the reactions to them.
//!
//! May use: `device/` (kinematics, pneumatics and converters, with the
//! nominal parameters), `world/` (the field to display, the fault kinds).
//! Architecture invariant: never `device::plant`, `world::operator` or
//! `world::injection`: the true plant, the true fingertip force and what is
//! injected stay out of reach (`scripts/import-graph.py --check`).

pub mod controller;
pub mod detect;
pub mod fault;
pub mod measurement;
pub mod velocity_filter;
