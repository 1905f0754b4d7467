//! The 2D overlay of a frame, built on the CPU in pixels over the 3D view:
//! the glyph atlas and text layout ([`text`]), the triangle builder
//! ([`builder`]), the HUD ([`hud`]: status block, colour bar, faults) and the
//! field map inset ([`map_inset`]).
//!
//! May use the crate's foundations ([`crate::colormap`], [`crate::error`],
//! [`crate::shaders`]), the scene (the field's grid and relief, the device's
//! colours) and the pipelines (the overlay pipeline's vertex format,
//! [`crate::pipelines::overlay`]). Not the targets or the renderer, which
//! draws the overlay.

pub mod builder;
pub mod hud;
pub mod map_inset;
pub mod text;
