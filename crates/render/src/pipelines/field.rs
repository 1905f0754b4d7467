//! The field surface pipeline (`field.wgsl`): the colour-mapped stiffness
//! sheet, translucent, two-sided, with iso-lines.

use compliance_sim::FieldGrid;
use glam::Vec3;
use wgpu::util::DeviceExt;

use super::scene::Lighting;
use super::{DepthMode, colour_target, depth_state, multisample, sampler_entry, texture_entry};
use crate::scene::field_mesh::{self, FieldVertex};
use crate::{OrbitCamera, colormap, shaders};

/// How one pipeline of field.wgsl draws the sheet (its overridable constants).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldParams {
    /// x: opacity; y: iso-line darkening; z: emissive share; w: iso-line intervals.
    pub params: [f32; 4],
}

impl FieldParams {
    /// The visible relief: opaque, so its colours are the colour bar's;
    /// half emissive, half lit, so its shape reads; a dark contour line at
    /// every JND level.
    pub const VISIBLE: FieldParams = FieldParams {
        params: [1.0, 0.55, 0.5, 1.0],
    };
    /// The parts hidden behind opaque geometry, drawn over it (x-ray), so a
    /// relief cutting through the platform (a vertical plane) stays readable.
    pub const HIDDEN: FieldParams = FieldParams {
        params: [0.55, 0.35, 0.8, 1.0],
    };

    /// The values of field.wgsl's own overridable constants.
    pub fn pipeline_constants(&self) -> [(&'static str, f64); 5] {
        let [opacity, darkening, emissive, intervals] = self.params.map(f64::from);
        [
            ("FIELD_OPACITY", opacity),
            ("FIELD_LINE_DARKENING", darkening),
            ("FIELD_EMISSIVE", emissive),
            ("FIELD_LINE_INTERVALS", intervals),
            ("LUT_SIZE", colormap::LUT_SIZE as f64),
        ]
    }
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
    0 => Float32x3, 1 => Float32x3, 2 => Float32, 3 => Float32x2
];

/// Largest distance (px) between the drawn sheet and the true one that the
/// choice of a coarser mesh allows.
pub const MAX_SHAPE_ERROR_PX: f32 = 0.5;

/// One uploaded grid: its values as a texture (and the bind group with it)
/// and the corners of its bounding box.
#[derive(Debug)]
struct Uploaded {
    grid: FieldGrid,
    standard_height_m: f32,
    bind_group: wgpu::BindGroup,
    bounds: [Vec3; 8],
    /// The mesh drawn now: its [`tolerance_step`], vertices, indices and
    /// index count.
    mesh: Option<(i32, wgpu::Buffer, wgpu::Buffer, u32)>,
}

/// Shape tolerances are rounded down to powers of the square root of two
/// (1 um times 2^(step / 2)), so the mesh is rebuilt only when the zoom
/// changes by that much.
pub fn tolerance_step(tolerance_m: f32) -> i32 {
    if !(tolerance_m > 0.0) {
        return i32::MIN;
    }
    (2.0 * (tolerance_m / 1e-6).log2())
        .floor()
        .clamp(-1000.0, 1000.0) as i32
}

/// The tolerance (m) of a [`tolerance_step`].
pub fn step_tolerance_m(step: i32) -> f32 {
    if step == i32::MIN {
        0.0
    } else {
        1e-6 * (0.5 * step as f32).exp2()
    }
}

/// Pipelines (visible and hidden parts), the bind group layout of the colour
/// map and the value texture, and the uploaded surface.
#[derive(Debug)]
pub struct FieldPipeline {
    visible: wgpu::RenderPipeline,
    hidden: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    lut_view: wgpu::TextureView,
    lut_sampler: wgpu::Sampler,
    uploaded: Option<Uploaded>,
    /// Whether the x-ray pass is drawn: for vertical reliefs (which cut
    /// through the platform) and whenever the camera is below the relief.
    needs_x_ray: bool,
}

impl FieldPipeline {
    /// Builds the pipeline; group 0 is the scene, group 1 the colour map.
    pub fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        sample_count: u32,
        scene_layout: &wgpu::BindGroupLayout,
        lut_view: &wgpu::TextureView,
        lut_sampler: &wgpu::Sampler,
    ) -> Self {
        let module = shaders::module(device, "field.wgsl", shaders::FIELD_WGSL);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("field layout"),
            entries: &[
                texture_entry(0),
                sampler_entry(1),
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("field pipeline layout"),
            bind_group_layouts: &[Some(scene_layout), Some(&layout)],
            immediate_size: 0,
        });
        let lighting = Lighting::studio().pipeline_constants(!format.is_srgb());
        let pipeline = |label: &str, depth: wgpu::DepthStencilState, params: &FieldParams| {
            let mut constants = lighting.clone();
            constants.extend(params.pipeline_constants());
            let compilation_options = wgpu::PipelineCompilationOptions {
                constants: &constants,
                ..Default::default()
            };
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: compilation_options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<FieldVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &VERTEX_ATTRIBUTES,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(depth),
                multisample: multisample(sample_count),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options,
                    targets: &[colour_target(format, true)],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let hidden_depth = wgpu::DepthStencilState {
            depth_compare: Some(wgpu::CompareFunction::Greater),
            ..depth_state(DepthMode::TestOnly)
        };
        Self {
            visible: pipeline(
                "field visible",
                depth_state(DepthMode::TestOnly),
                &FieldParams::VISIBLE,
            ),
            hidden: pipeline("field hidden", hidden_depth, &FieldParams::HIDDEN),
            layout,
            lut_view: lut_view.clone(),
            lut_sampler: lut_sampler.clone(),
            uploaded: None,
            needs_x_ray: true,
        }
    }

    /// Shows `grid` from now on (for a device of standard height
    /// `standard_height_m`); does nothing when it is already shown, clears
    /// the surface for an unusable grid or one too large for a texture.
    pub fn set_grid(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        grid: &FieldGrid,
        standard_height_m: f32,
    ) {
        if self
            .uploaded
            .as_ref()
            .is_some_and(|u| u.standard_height_m == standard_height_m && u.grid == *grid)
        {
            return;
        }
        self.uploaded = None;
        let max = device.limits().max_texture_dimension_2d as usize;
        if !crate::scene::grid::grid_is_usable(grid) || grid.nu > max || grid.nv > max {
            return;
        }
        let size = wgpu::Extent3d {
            width: grid.nu as u32,
            height: grid.nv as u32,
            depth_or_array_layers: 1,
        };
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("field values"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rg32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        queue.write_texture(
            texture.as_image_copy(),
            bytemuck::cast_slice(&field_mesh::values(grid)),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(8 * size.width),
                rows_per_image: Some(size.height),
            },
            size,
        );
        let values = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("field bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&self.lut_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.lut_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&values),
                },
            ],
        });
        let corner = |iu, iv| field_mesh::sample_world(grid, standard_height_m, iu, iv);
        let (lo, hi) = [
            corner(0, 0),
            corner(grid.nu - 1, 0),
            corner(0, grid.nv - 1),
            corner(grid.nu - 1, grid.nv - 1),
        ]
        .iter()
        .fold(
            (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        // The relief rises by up to its tallest height from these corners.
        let relief = crate::scene::relief::Relief::of(grid);
        let lift = relief.up * relief.max_height_m();
        let (lo, hi) = (lo.min(lo + lift), hi.max(hi + lift));
        let bounds = std::array::from_fn(|k| {
            Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            )
        });
        self.uploaded = Some(Uploaded {
            grid: grid.clone(),
            standard_height_m,
            bind_group,
            bounds,
            mesh: None,
        });
    }

    /// How far (m) the drawn sheet may deviate from the true one for
    /// `camera` in an image `height_px` tall: [`MAX_SHAPE_ERROR_PX`] where
    /// the sheet comes closest to the camera; `None` without a grid.
    pub fn tolerance_m(&self, camera: &OrbitCamera, height_px: u32) -> Option<f32> {
        let u = self.uploaded.as_ref()?;
        let (eye, forward) = (camera.eye(), camera.forward());
        let nearest = u
            .bounds
            .iter()
            .map(|p| (*p - eye).dot(forward))
            .fold(f32::MAX, f32::min)
            .max(camera.distance_m * 0.05)
            .max(1e-4);
        let focal_px = 0.5 * height_px as f32 / (0.5 * camera.fov_y_rad.clamp(0.01, 3.0)).tan();
        Some(MAX_SHAPE_ERROR_PX * nearest / focal_px)
    }

    /// Makes the mesh drawn next as coarse as [`Self::tolerance_m`] allows
    /// (see [`field_mesh::kept_samples`]), building it when the tolerance
    /// changes by a [`tolerance_step`].
    pub fn prepare(&mut self, device: &wgpu::Device, camera: &OrbitCamera, height_px: u32) {
        let Some(tolerance_m) = self.tolerance_m(camera, height_px) else {
            return;
        };
        let Some(u) = self.uploaded.as_mut() else {
            return;
        };
        let relief = crate::scene::relief::Relief::of(&u.grid);
        let lowest = u.bounds.iter().map(|p| p.z).fold(f32::MAX, f32::min);
        self.needs_x_ray = relief.up.z < 0.5 || camera.eye().z < lowest;
        let step = tolerance_step(tolerance_m);
        if u.mesh.as_ref().is_some_and(|m| m.0 == step) {
            return;
        }
        let (us, vs) =
            field_mesh::kept_samples(&u.grid, u.standard_height_m, step_tolerance_m(step));
        let mesh = field_mesh::build_on(&u.grid, u.standard_height_m, &us, &vs);
        if mesh.indices.is_empty() {
            u.mesh = None;
            return;
        }
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("field vertices"),
            contents: bytemuck::cast_slice(&mesh.vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("field indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        u.mesh = Some((step, vertices, indices, mesh.indices.len() as u32));
    }

    /// Triangles of the mesh drawn now (each pass draws them once).
    pub fn triangle_count(&self) -> u32 {
        self.uploaded
            .as_ref()
            .and_then(|u| u.mesh.as_ref())
            .map_or(0, |m| m.3 / 3)
    }

    /// Records the draws of the uploaded surface, if any: first its parts
    /// hidden behind opaque geometry (faint, when `hidden`), then its visible
    /// parts (when `visible`).
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        scene_bind_group: &wgpu::BindGroup,
        hidden: bool,
        visible: bool,
    ) {
        let Some((bind_group, (_, vertices, indices, count))) = self
            .uploaded
            .as_ref()
            .and_then(|u| Some((&u.bind_group, u.mesh.as_ref()?)))
        else {
            return;
        };
        if !(hidden || visible) {
            return;
        }
        pass.set_bind_group(0, scene_bind_group, &[]);
        pass.set_bind_group(1, bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        // A horizontal relief floats above the device: from above nothing
        // opaque hides it, and its x-ray pass would only cost time.
        let hidden = hidden && self.needs_x_ray;
        for (pipeline, on) in [(&self.hidden, hidden), (&self.visible, visible)] {
            if on {
                pass.set_pipeline(pipeline);
                pass.draw_indexed(0..*count, 0, 0..1);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::check;

    #[test]
    fn every_constant_is_declared_in_the_shader() {
        let (module, _) = check::validated("field", shaders::FIELD_WGSL);
        for params in [FieldParams::VISIBLE, FieldParams::HIDDEN] {
            for (name, _) in params.pipeline_constants() {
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
    fn tolerance_steps_round_down_by_at_most_a_square_root_of_two() {
        for t in [1e-7f32, 3e-6, 1e-4, 2.5e-4, 0.01] {
            let stepped = step_tolerance_m(tolerance_step(t));
            assert!(
                stepped <= t * 1.0001 && stepped > t / 1.4143,
                "{t} -> {stepped}"
            );
        }
        assert_eq!(step_tolerance_m(tolerance_step(0.0)), 0.0);
        assert_eq!(step_tolerance_m(tolerance_step(f32::NAN)), 0.0);
    }

    #[test]
    fn vertex_layout_covers_the_struct() {
        let last = VERTEX_ATTRIBUTES.last().expect("attributes");
        assert_eq!(last.offset as usize + 8, std::mem::size_of::<FieldVertex>());
    }
}
