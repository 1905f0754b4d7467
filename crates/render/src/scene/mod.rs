//! The 3D scene of a frame, built on the CPU from a snapshot: the camera
//! ([`camera`], framed on the device by [`camera_fit`]), the stiffness field as a relief ([`relief`], reading the
//! grid through [`grid`]) and its triangle mesh ([`field_mesh`]), the unit
//! meshes ([`mesh`]), the parts of the device placed from them
//! ([`device_model`], each an [`instance`] of a unit mesh) and the
//! simplified trail ([`trail`]), and the grid on the floor ([`ground`]).
//!
//! May use the crate's foundations ([`crate::colormap`], [`crate::error`],
//! [`crate::shaders`]), the snapshot types of `compliance_sim`, glam, and
//! wgpu for the meshes' buffers and the instances' vertex layout. Not the
//! pipelines, the overlay, the targets or the renderer: they draw the scene.

pub mod camera;
pub mod camera_fit;
pub mod device_model;
pub mod field_mesh;
pub mod grid;
pub mod ground;
pub mod instance;
pub mod mesh;
pub mod relief;
pub mod trail;
