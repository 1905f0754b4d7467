//! The world the device touches: the stiffness field it displays, the
//! fingertip that presses on it, and the faults that happen to it.
//!
//! [`field`] is K(h), [`principal`] its translational block as principal
//! axes, [`perception`] the just-noticeable difference of stiffness;
//! [`operator`] the virtual fingertip; [`fault_script`] the scenario's
//! `[[fault]]` tables and [`injection`] what is injected into the simulated
//! sensors and valves now.
//!
//! May use: `device/`.

pub mod fault_script;
pub mod field;
pub mod injection;
pub mod operator;
pub mod perception;
pub mod principal;
