//! wgpu renderer of the compliance display.
//!
//! A six-cylinder pneumatic Stewart platform that a fingertip presses on, with
//! the displayed stiffness field as a colour map. The only input is a
//! [`compliance_sim::Snapshot`]; one [`Renderer`] draws it into any
//! `wgpu::TextureView`, so a window, an egui viewport texture and a PNG share
//! one code path. [`Gpu`] opens a headless device (a real GPU or Mesa's
//! lavapipe) and reads frames back as images.
//!
//! World units are metres, z up, in the base frame of the simulation.
//! Transforms are named `to_from_from`: `world_from_platform`,
//! `clip_from_world`, `world_from_model`.
#![warn(missing_docs)]

pub mod camera;
pub mod colormap;
pub mod device_model;
pub mod error;
pub mod field_mesh;
pub mod gpu;
pub mod hud;
pub mod mesh;
pub mod pipelines;
pub mod renderer;
pub mod shaders;
pub mod targets;
pub mod text;

pub use camera::OrbitCamera;
pub use error::RenderError;
pub use gpu::{Gpu, OFFSCREEN_FORMAT};
pub use renderer::Renderer;
