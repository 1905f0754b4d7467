//! The per-frame scene uniform block (`struct Scene` in scene_common.wgsl),
//! shared by the mesh and field pipelines as bind group 0.

use glam::{Mat4, Vec3};

use super::{uniform_buffer, uniform_entry};
use crate::OrbitCamera;
use crate::colormap::srgb_hex;

/// Mirror of WGSL `struct Scene`: what changes with the camera. The fixed
/// light colours are pipeline constants ([`Lighting`]).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SceneUniforms {
    /// `clip_from_world`, column-major.
    pub clip_from_world: [[f32; 4]; 4],
    /// Eye position (xyz).
    pub eye_world: [f32; 4],
    /// Unit vector towards the key light.
    pub key_dir: [f32; 4],
    /// Unit vector towards the fill light.
    pub fill_dir: [f32; 4],
}

impl SceneUniforms {
    /// The uniforms for `camera` at `aspect`. The lights are fixed relative to
    /// the camera (key from the upper left behind the viewer), so the device is
    /// well lit from every orbit angle.
    pub fn new(camera: &OrbitCamera, aspect: f32) -> Self {
        let clip_from_world: Mat4 = camera.view_proj(aspect);
        let (right, up) = camera.right_up();
        let back = -camera.forward();
        let key = (-0.55 * right + 0.9 * up + 0.6 * back + 0.5 * Vec3::Z).normalize();
        let fill = (0.8 * right + 0.1 * up + 0.5 * back).normalize();
        Self {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            eye_world: camera.eye().extend(1.0).to_array(),
            key_dir: key.extend(0.0).to_array(),
            fill_dir: fill.extend(0.0).to_array(),
        }
    }
}

/// The light colours (linear rgb, times intensity) of scene_common.wgsl,
/// compiled into the mesh and field pipelines as overridable constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lighting {
    /// Key light.
    pub key: [f32; 3],
    /// Fill light.
    pub fill: [f32; 3],
    /// Ambient from above.
    pub sky: [f32; 3],
    /// Ambient from below.
    pub ground: [f32; 3],
}

impl Lighting {
    /// A warm key, a cool fill, a bluish sky and a warm grey floor.
    pub fn studio() -> Self {
        let scale = |hex: u32, k: f32| {
            let c = srgb_hex(hex, 1.0);
            [c[0] * k, c[1] * k, c[2] * k]
        };
        Self {
            key: scale(0xfff4e6, 0.95),
            fill: scale(0xc8dcff, 0.25),
            sky: scale(0xb4c4d8, 0.42),
            ground: scale(0x6b6358, 0.2),
        }
    }

    /// The values of the overridable constants of scene_common.wgsl, for a
    /// target that needs the shader to encode sRGB (`encode_srgb`) or not.
    pub fn pipeline_constants(&self, encode_srgb: bool) -> Vec<(&'static str, f64)> {
        let mut out = vec![("ENCODE_SRGB", if encode_srgb { 1.0 } else { 0.0 })];
        for (names, c) in [
            (["KEY_R", "KEY_G", "KEY_B"], self.key),
            (["FILL_R", "FILL_G", "FILL_B"], self.fill),
            (["SKY_R", "SKY_G", "SKY_B"], self.sky),
            (["GROUND_R", "GROUND_G", "GROUND_B"], self.ground),
        ] {
            out.extend(names.into_iter().zip(c.map(f64::from)));
        }
        out
    }
}

/// The scene uniform buffer and its bind group (group 0 of mesh and field).
#[derive(Debug)]
pub struct SceneBinding {
    /// Layout of group 0.
    pub layout: wgpu::BindGroupLayout,
    /// The uniform buffer.
    pub buffer: wgpu::Buffer,
    /// The bind group.
    pub bind_group: wgpu::BindGroup,
}

impl SceneBinding {
    /// Creates the buffer (zeroed) and bind group.
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene layout"),
            entries: &[uniform_entry(0)],
        });
        let buffer = uniform_buffer(device, "scene uniforms", &SceneUniforms::zeroed_value());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene bind group"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        });
        Self {
            layout,
            buffer,
            bind_group,
        }
    }

    /// Uploads this frame's uniforms.
    pub fn update(&self, queue: &wgpu::Queue, uniforms: &SceneUniforms) {
        queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(uniforms));
    }
}

impl SceneUniforms {
    fn zeroed_value() -> Self {
        bytemuck::Zeroable::zeroed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::{FIELD_WGSL, MESH_WGSL, check};

    #[test]
    fn size_matches_wgsl_in_both_shaders() {
        for src in [MESH_WGSL, FIELD_WGSL] {
            assert_eq!(
                check::struct_size(src, "Scene") as usize,
                std::mem::size_of::<SceneUniforms>()
            );
        }
    }

    #[test]
    fn every_constant_is_declared_in_both_shaders() {
        for src in [MESH_WGSL, FIELD_WGSL] {
            let (module, _) = check::validated("scene", src);
            for (name, value) in Lighting::studio().pipeline_constants(true) {
                assert!(value.is_finite());
                assert!(
                    module
                        .overrides
                        .iter()
                        .any(|(_, o)| o.name.as_deref() == Some(name)),
                    "{name} is not an override"
                );
            }
        }
    }

    #[test]
    fn lights_are_unit_vectors() {
        let u = SceneUniforms::new(&OrbitCamera::default(), 16.0 / 9.0);
        for d in [u.key_dir, u.fill_dir] {
            assert!((Vec3::new(d[0], d[1], d[2]).length() - 1.0).abs() < 1e-5);
        }
    }
}
