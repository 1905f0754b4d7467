//! The 3D scene of a frame, built on the CPU from a snapshot: the camera,
//! the field's relief and its mesh, the unit meshes and the parts of the
//! device placed from them, and the trail.

pub mod camera;
pub mod device_model;
pub mod field_mesh;
pub mod grid;
pub mod instance;
pub mod mesh;
pub mod relief;
pub mod trail;
