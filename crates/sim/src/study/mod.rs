//! Studies built on runs: what the paper's experiments measure and what the
//! project adds to them.
//!
//! [`experiment`] runs a scenario to its end and measures it (Fig. 7, 8);
//! [`identify`] fits the nominal model from readings and commands;
//! [`stability`] maps the stable stiffness range from the linearised loop;
//! [`zwidth`] gives each axis' renderable range from the same model;
//! [`soak`] runs for hours of simulated time; [`plant_family`] is the held-out
//! family of true plants and the tuning set.
//!
//! May use: every other room (the highest one).

pub mod experiment;
pub mod family_file;
pub mod fault_latency;
pub mod identify;
pub mod plant_family;
pub mod sensor_study;
pub mod soak;
pub mod stability;
pub mod zwidth;
