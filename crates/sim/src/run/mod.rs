//! Running a scenario: the simulation and what it hands out.
//!
//! [`simulation`] ties plant, sensors, controller and fingertip together
//! tick by tick; [`snapshot`] is the plain data a renderer reads each frame;
//! [`monitor`] judges whether a run is valid; [`timeline`] stores every tick
//! of a session compactly; [`columns`] is the per-tick log's columns and
//! [`replay`] reads such a log back.
//!
//! May use: `device/`, `world/`, `control/`, `scenario/`.

pub mod columns;
pub mod monitor;
pub mod replay;
pub mod simulation;
pub mod snapshot;
pub mod timeline;
