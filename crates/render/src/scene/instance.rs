//! Where and how one unit mesh of the scene is drawn: an [`Instance`] (the
//! per-instance vertex data of the mesh pipeline) and its [`Material`].

use glam::{Mat3, Mat4};

/// Surface response of an instance (`material` in mesh.wgsl).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// 0 = dielectric, 1 = metal (reflects the environment).
    pub metalness: f32,
    /// Blinn-Phong exponent.
    pub shininess: f32,
    /// Specular strength.
    pub specular: f32,
    /// 0 = fully lit, 1 = unlit base colour.
    pub emissive: f32,
}

impl Material {
    /// Matte painted or anodised surface.
    pub const MATTE: Material = Material {
        metalness: 0.0,
        shininess: 16.0,
        specular: 0.08,
        emissive: 0.0,
    };
    /// Brushed metal.
    pub const BRUSHED: Material = Material {
        metalness: 0.65,
        shininess: 48.0,
        specular: 0.35,
        emissive: 0.0,
    };
    /// Polished chrome.
    pub const CHROME: Material = Material {
        metalness: 0.95,
        shininess: 160.0,
        specular: 0.9,
        emissive: 0.0,
    };
    /// Bright markers (arrows, trail) that must read at any lighting.
    pub const MARKER: Material = Material {
        metalness: 0.0,
        shininess: 32.0,
        specular: 0.3,
        emissive: 0.45,
    };
    /// Skin-like, soft.
    pub const SKIN: Material = Material {
        metalness: 0.0,
        shininess: 12.0,
        specular: 0.15,
        emissive: 0.1,
    };

    fn to_array(self) -> [f32; 4] {
        [self.metalness, self.shininess, self.specular, self.emissive]
    }
}

/// Per-instance vertex data (locations 2..=10 in mesh.wgsl).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Instance {
    /// `world_from_model`, column-major.
    pub world_from_model: [[f32; 4]; 4],
    /// Inverse transpose of the upper 3x3, columns padded to vec4.
    pub normal_from_model: [[f32; 4]; 3],
    /// Linear rgb and opacity.
    pub colour: [f32; 4],
    /// See [`Material`].
    pub material: [f32; 4],
    /// x: model-space radius where opacity starts fading to 0 at radius 1
    /// (0 = hard edge); yzw unused.
    pub params: [f32; 4],
}

impl Instance {
    /// An instance drawn with `world_from_model`.
    pub fn new(world_from_model: Mat4, colour: [f32; 4], material: Material) -> Self {
        let m3 = Mat3::from_mat4(world_from_model);
        let n = if m3.determinant().abs() > 1e-30 {
            m3.inverse().transpose()
        } else {
            Mat3::IDENTITY
        };
        let n = n
            * (1.0
                / n.x_axis
                    .length()
                    .max(n.y_axis.length())
                    .max(n.z_axis.length())
                    .max(1e-30));
        Self {
            world_from_model: world_from_model.to_cols_array_2d(),
            normal_from_model: [
                n.x_axis.extend(0.0).to_array(),
                n.y_axis.extend(0.0).to_array(),
                n.z_axis.extend(0.0).to_array(),
            ],
            colour,
            material: material.to_array(),
            params: [0.0; 4],
        }
    }

    /// The same instance with its opacity fading out from model radius
    /// `start` to 1 (a soft shadow disc, for example).
    pub fn with_soft_edge(mut self, start: f32) -> Self {
        self.params[0] = start.clamp(0.0, 0.999);
        self
    }

    /// Vertex attributes of the instance buffer.
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 10] = wgpu::vertex_attr_array![
        2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
        6 => Float32x4, 7 => Float32x4, 8 => Float32x4,
        9 => Float32x4, 10 => Float32x4, 11 => Float32x4
    ];
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn normals_survive_non_uniform_scale() {
        let m = Mat4::from_scale(Vec3::new(0.01, 0.01, 0.5));
        let inst = Instance::new(m, [1.0; 4], Material::MATTE);
        let n = Mat3::from_cols_array_2d(&inst.normal_from_model.map(|c| [c[0], c[1], c[2]]));
        // A side normal of a unit cylinder stays horizontal and unit-ish.
        let side = n * Vec3::X;
        assert!(side.z.abs() < 1e-6 && side.x > 0.0);
        let singular = Instance::new(Mat4::from_scale(Vec3::ZERO), [1.0; 4], Material::MATTE);
        assert!(
            singular
                .normal_from_model
                .iter()
                .flatten()
                .all(|v| v.is_finite())
        );
    }
}
