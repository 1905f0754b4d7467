//! wgpu renderer of the compliance display.
//!
//! A six-cylinder pneumatic Stewart platform that a fingertip presses on, with
//! the displayed stiffness field as a colour map. The only input is a
//! [`compliance_sim::Snapshot`]; one [`Renderer`] draws it into any
//! `wgpu::TextureView`, so a window, an egui viewport texture and a PNG share
//! one code path. [`Gpu`] opens a headless device (a real GPU or Mesa's
//! lavapipe) and reads frames back as images.
//!
//! ```no_run
//! use compliance_render::{Gpu, OrbitCamera};
//! use compliance_sim::{Scenario, Simulation};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut sim = Simulation::new(Scenario::load("fig7")?);
//! sim.run_until(20.0);
//! let gpu = Gpu::headless()?; // honours WGPU_BACKEND and WGPU_ADAPTER_NAME
//! // 4x MSAA on GPUs, 1x on software rasterisers (llvmpipe); Rgba8UnormSrgb.
//! let mut renderer = gpu.renderer(gpu.recommended_sample_count())?;
//! let image = gpu.render_rgba(&mut renderer, &sim.snapshot(), &OrbitCamera::default(), 640, 360)?;
//! image.save("fig7.png")?;
//! // In a window: Renderer::new(&device, &queue, surface_format, 4)?, then each
//! // frame renderer.render(&device, &queue, &snapshot, &camera, &view, w, h)?.
//! # Ok(())
//! # }
//! ```
//!
//! The top-level modules follow a frame, each using only those named before
//! it: the foundations ([`colormap`], [`error`], [`shaders`]); the
//! [`scene`] that the 3D passes draw, built on the CPU; the [`pipelines`],
//! one per shader; the [`overlay`] (HUD and map inset) in the overlay
//! pipeline's vertices; then the [`targets`] drawn into, the [`renderer`]
//! that runs the passes, and [`gpu`], a headless device around it.
//!
//! World units are metres, z up, in the base frame of the simulation.
//! Transforms are named `to_from_from`: `world_from_platform`,
//! `clip_from_world`, `world_from_model`.
#![warn(missing_docs)]
// `!(x > 0.0)` is how this crate guards against NaN as well as non-positive
// values: the negation is the point, `partial_cmp` would hide it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod colormap;
pub mod error;
pub mod gpu;
pub mod overlay;
pub mod pipelines;
pub mod renderer;
pub mod scene;
pub mod shaders;
pub mod targets;

// The modules' paths from before they were grouped into folders, kept for
// the crate's users.
pub use overlay::{builder as overlay_builder, hud, map_inset, text};
pub use scene::{camera, camera_fit, device_model, field_mesh, mesh, relief, trail};

pub use error::RenderError;
pub use gpu::{Gpu, OFFSCREEN_FORMAT};
pub use renderer::{Passes, Renderer};
pub use scene::camera::{CameraChoice, OrbitCamera, View};
