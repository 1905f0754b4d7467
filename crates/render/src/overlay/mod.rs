//! The 2D overlay of a frame, built on the CPU in pixels: the glyph atlas
//! and text layout, the triangle builder, the HUD and the map inset.

pub mod builder;
pub mod hud;
pub mod map_inset;
pub mod text;
