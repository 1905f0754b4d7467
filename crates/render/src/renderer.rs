//! [`Renderer`]: draws one [`Snapshot`] into any texture view, so a window,
//! an egui viewport texture and a PNG share one code path.

use std::ops::Range;

use compliance_sim::Snapshot;

use crate::error::check_size;
use glam::{Mat4, Vec3};

use crate::overlay::hud;
use crate::overlay::text::{self, GlyphAtlas};
use crate::pipelines::background::BackgroundPipeline;
use crate::pipelines::field::FieldPipeline;
use crate::pipelines::mesh::MeshPipeline;
use crate::pipelines::overlay::OverlayPipeline;
use crate::pipelines::scene::{SceneBinding, SceneUniforms};
use crate::scene::device_model;
use crate::scene::device_model::Part;
use crate::scene::instance::Instance;
use crate::scene::mesh::{self, CAPSULE_LENGTH, MeshLibrary, Shape};
use crate::targets::Targets;
use crate::{OrbitCamera, RenderError, colormap};

/// One instanced draw: a shape at one level of detail over a range of the
/// instance buffer.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    /// The unit shape.
    pub shape: Shape,
    /// Its tessellation (segments around the axis).
    pub segments: u32,
    /// Which instances.
    pub instances: Range<u32>,
    /// Drawn after the field, alpha-blended.
    pub translucent: bool,
    /// Parts on the ground ([`device_model::Part::on_ground`]): drawn right
    /// after the background (into the cached one where there is one) while
    /// the camera is above them.
    pub on_ground: bool,
}

/// How many pixels the radius of `part` spans where it comes closest to the
/// camera, in an image `height_px` tall.
pub fn radius_px(part: &Part, camera: &OrbitCamera, height_px: u32) -> f32 {
    let m = Mat4::from_cols_array_2d(&part.instance.world_from_model);
    let radius = m
        .x_axis
        .truncate()
        .length()
        .max(m.y_axis.truncate().length());
    let length = match part.shape {
        Shape::Sphere => 0.0,
        Shape::Capsule => CAPSULE_LENGTH,
        Shape::Cylinder | Shape::Cone | Shape::Tube => 1.0,
    };
    let (eye, forward) = (camera.eye(), camera.forward());
    let depth = |p: Vec3| (p - eye).dot(forward);
    let nearest = depth(m.transform_point3(Vec3::ZERO))
        .min(depth(m.transform_point3(Vec3::Z * length)))
        - radius;
    let focal_px = 0.5 * height_px as f32 / (0.5 * camera.fov_y_rad.clamp(0.01, 3.0)).tan();
    radius * focal_px / nearest.max(camera.distance_m * 0.05).max(1e-4)
}

/// The instances in draw order and the batches over them: opaque before
/// translucent, grouped by shape and level of detail (each part as finely
/// tessellated as its size on screen needs for silhouettes within
/// `max_error_px`, see [`mesh::max_silhouette_error_px`]), opaque parts
/// nearest first so that the depth test spares shading what they hide;
/// translucent parts on the ground before the others (they lie below
/// everything), otherwise in their order.
pub fn draw_list(
    parts: &[Part],
    camera: &OrbitCamera,
    height_px: u32,
    max_error_px: f32,
) -> (Vec<Instance>, Vec<Batch>) {
    let (eye, forward) = (camera.eye(), camera.forward());
    let mut keyed: Vec<(bool, bool, Shape, u32, f32, &Part)> = parts
        .iter()
        .map(|p| {
            let segments = p
                .shape
                .segments_for_radius_px(radius_px(p, camera, height_px), max_error_px);
            let centre = Vec3::from_slice(&p.instance.world_from_model[3][..3]);
            let depth = if p.translucent {
                0.0
            } else {
                (centre - eye).dot(forward)
            };
            (p.translucent, !p.on_ground, p.shape, segments, depth, p)
        })
        .collect();
    keyed.sort_by(|a, b| {
        (a.0, a.1, a.2, a.3)
            .cmp(&(b.0, b.1, b.2, b.3))
            .then(a.4.total_cmp(&b.4))
    });
    let mut batches: Vec<Batch> = Vec::new();
    for (i, (translucent, not_on_ground, shape, segments, _, _)) in keyed.iter().enumerate() {
        let i = i as u32;
        let on_ground = !*not_on_ground;
        match batches.last_mut() {
            Some(b)
                if b.shape == *shape
                    && b.segments == *segments
                    && b.translucent == *translucent
                    && b.on_ground == on_ground =>
            {
                b.instances.end = i + 1
            }
            _ => batches.push(Batch {
                shape: *shape,
                segments: *segments,
                instances: i..i + 1,
                translucent: *translucent,
                on_ground,
            }),
        }
    }
    (keyed.iter().map(|k| k.5.instance).collect(), batches)
}

/// The passes of a frame, in draw order; [`Renderer::set_passes`] can leave
/// any of them out when profiling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Passes {
    /// The background gradient.
    pub background: bool,
    /// The opaque parts of the device.
    pub opaque: bool,
    /// The field sheet where opaque parts hide it, drawn faintly.
    pub field_hidden: bool,
    /// The field sheet where it is visible.
    pub field_visible: bool,
    /// The translucent parts (fingertip, base shadow).
    pub translucent: bool,
    /// The HUD: text, panels, colour bar.
    pub overlay: bool,
}

impl Passes {
    /// Every pass (the default).
    pub const ALL: Passes = Passes {
        background: true,
        opaque: true,
        field_hidden: true,
        field_visible: true,
        translucent: true,
        overlay: true,
    };
    /// No pass: only the clears.
    pub const NONE: Passes = Passes {
        background: false,
        opaque: false,
        field_hidden: false,
        field_visible: false,
        translucent: false,
        overlay: false,
    };
    /// The names of the passes, as [`Self::without`] takes them.
    pub const NAMES: [&'static str; 6] = [
        "background",
        "opaque",
        "field_hidden",
        "field_visible",
        "translucent",
        "overlay",
    ];

    /// These passes without the one called `name` (one of [`Self::NAMES`]);
    /// unchanged for an unknown name.
    pub fn without(mut self, name: &str) -> Self {
        match name {
            "background" => self.background = false,
            "opaque" => self.opaque = false,
            "field_hidden" => self.field_hidden = false,
            "field_visible" => self.field_visible = false,
            "translucent" => self.translucent = false,
            "overlay" => self.overlay = false,
            _ => {}
        }
        self
    }
}

impl Default for Passes {
    fn default() -> Self {
        Self::ALL
    }
}

/// Draws snapshots of the compliance display.
///
/// Owns its pipelines, meshes, glyph atlas, depth buffer and (with 4x MSAA)
/// multisampled colour buffer; the latter two are recreated when the size
/// changes. One renderer serves one target format and sample count.
#[derive(Debug)]
pub struct Renderer {
    format: wgpu::TextureFormat,
    sample_count: u32,
    scene: SceneBinding,
    background: BackgroundPipeline,
    mesh_pipeline: MeshPipeline,
    field: FieldPipeline,
    overlay: OverlayPipeline,
    meshes: MeshLibrary,
    _lut: wgpu::Texture,
    lut_view: wgpu::TextureView,
    lut_sampler: wgpu::Sampler,
    atlas: GlyphAtlas,
    atlas_sampler: wgpu::Sampler,
    instance_buffer: Option<wgpu::Buffer>,
    batches: Vec<Batch>,
    targets: Option<Targets>,
    passes: Passes,
    hud: hud::HudParts,
    /// Draw the ground grid ([`crate::scene::ground`]) under the device.
    ground_grid: bool,
    /// The camera and the parts on the ground the cached background was drawn for.
    background_key: Option<(OrbitCamera, Vec<Instance>)>,
    /// The eye is above the parts on the ground: they are drawn first, into
    /// the cached background where there is one.
    ground_first: bool,
}

impl Renderer {
    /// Builds a renderer for views of `target_format` with `sample_count`
    /// samples per pixel (1, or 4 for MSAA, which every WebGPU device offers
    /// for renderable colour formats).
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Result<Self, RenderError> {
        if sample_count != 1 && sample_count != 4 {
            return Err(RenderError::UnsupportedSampleCount(sample_count));
        }
        let scene = SceneBinding::new(device);
        let (lut, lut_view) = create_lut(device, queue);
        let lut_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("colour map sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let atlas_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("glyph sampler"),
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            ..Default::default()
        });
        let background = BackgroundPipeline::new(device, target_format, sample_count);
        let mesh_pipeline = MeshPipeline::new(device, target_format, sample_count, &scene.layout);
        let field = FieldPipeline::new(
            device,
            target_format,
            sample_count,
            &scene.layout,
            &lut_view,
            &lut_sampler,
        );
        let overlay = OverlayPipeline::new(device, target_format, sample_count);
        let mut renderer = Self {
            format: target_format,
            sample_count,
            scene,
            background,
            mesh_pipeline,
            field,
            overlay,
            meshes: MeshLibrary::new(device),
            _lut: lut,
            lut_view,
            lut_sampler,
            atlas: GlyphAtlas::new(text::text_size_px(720))?,
            atlas_sampler,
            instance_buffer: None,
            batches: Vec::new(),
            targets: None,
            passes: Passes::ALL,
            hud: hud::HudParts::default(),
            ground_grid: false,
            background_key: None,
            ground_first: false,
        };
        renderer.upload_atlas(device, queue);
        Ok(renderer)
    }

    /// The colour format this renderer draws into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Samples per pixel (1 or 4).
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// Draws `snapshot` seen by `camera` into `target_view`, then submits the
    /// work to `queue`. The view must be of this renderer's format and exactly
    /// `width` x `height` (its texture's size); zero or over-limit sizes are
    /// refused with [`RenderError::ZeroSize`] / [`RenderError::TooLarge`].
    #[allow(clippy::too_many_arguments)]
    pub fn render(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        snapshot: &Snapshot,
        camera: &OrbitCamera,
        target_view: &wgpu::TextureView,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        self.encode(
            device,
            queue,
            &mut encoder,
            snapshot,
            camera,
            target_view,
            width,
            height,
        )?;
        queue.submit([encoder.finish()]);
        Ok(())
    }

    /// Like [`Self::render`] but records into the caller's `encoder` without
    /// submitting. Uniforms, instances and overlay go through
    /// `queue.write_buffer`, which lands before the next submit: encode one
    /// frame per renderer per submit (a second call before submitting would
    /// overwrite the first one's data).
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        snapshot: &Snapshot,
        camera: &OrbitCamera,
        target_view: &wgpu::TextureView,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        check_size(width, height, device.limits().max_texture_dimension_2d)?;
        self.prepare(device, queue, snapshot, camera, width, height)?;
        let passes = self.passes;
        let targets = match &self.targets {
            Some(t) => t,
            None => return Err(RenderError::Readback("render targets missing".into())),
        };
        // Single-sampled frames start from a copy of the background when the
        // target allows it (drawn once per size and camera, with the parts on
        // the ground), others draw it first.
        let copy_background =
            passes.background && targets.background_for(target_view.texture()).is_some();
        let draw_background = copy_background && !targets.background_drawn;
        if draw_background && let Some(background) = &targets.background {
            let view = background.create_view(&wgpu::TextureViewDescriptor::default());
            let colour = wgpu::RenderPassColorAttachment {
                view: &view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            };
            let mut pass =
                begin_scene_pass(encoder, "background", colour, &targets.depth, width, height);
            self.background.draw(&mut pass);
            if passes.translucent && self.ground_first {
                self.draw_meshes(&mut pass, true, &[true]);
            }
        }
        if copy_background && let Some(background) = targets.background_for(target_view.texture()) {
            encoder.copy_texture_to_texture(
                background.as_image_copy(),
                target_view.texture().as_image_copy(),
                background.size(),
            );
        }
        let colour_load = if copy_background {
            wgpu::LoadOp::Load
        } else {
            wgpu::LoadOp::Clear(wgpu::Color::BLACK)
        };
        let (view, resolve_target, store) = match &targets.msaa_colour {
            Some(msaa) => (msaa, Some(target_view), wgpu::StoreOp::Discard),
            None => (target_view, None, wgpu::StoreOp::Store),
        };
        let colour = wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target,
            ops: wgpu::Operations {
                load: colour_load,
                store,
            },
        };
        let mut pass = begin_scene_pass(encoder, "snapshot", colour, &targets.depth, width, height);
        if passes.background && !copy_background {
            self.background.draw(&mut pass);
        }
        // Seen from above, the parts on the ground lie behind everything
        // else: drawn first (into the copied background, or here), so every
        // path blends them in the same order.
        if passes.translucent && self.ground_first && !copy_background {
            self.draw_meshes(&mut pass, true, &[true]);
        }
        if passes.opaque {
            self.draw_meshes(&mut pass, false, &[]);
        }
        self.field.draw(
            &mut pass,
            &self.scene.bind_group,
            passes.field_hidden,
            passes.field_visible,
        );
        if passes.translucent {
            // Seen from below the ground, its parts are drawn with the others.
            let on_ground: &[bool] = if self.ground_first {
                &[false]
            } else {
                &[false, true]
            };
            self.draw_meshes(&mut pass, true, on_ground);
        }
        if passes.overlay {
            self.overlay.draw(&mut pass);
        }
        drop(pass);
        if draw_background && let Some(t) = &mut self.targets {
            t.background_drawn = true;
        }
        Ok(())
    }

    /// Which passes are drawn (all unless changed with [`Self::set_passes`]).
    pub fn passes(&self) -> Passes {
        self.passes
    }

    /// Leaves passes out of every following frame: a profiling aid (what
    /// each pass costs is the frame time it saves), not part of the look.
    pub fn set_passes(&mut self, passes: Passes) {
        self.passes = passes;
        if let Some(t) = &mut self.targets {
            t.background_drawn = false;
        }
    }

    /// Whether the HUD shows its status block (time, forces, stiffness; on
    /// by default). A window that shows those numbers beside the view can
    /// leave it out, which on a software rasteriser saves most of the HUD's cost.
    pub fn set_status_box(&mut self, on: bool) {
        self.hud.status_box = on;
    }

    /// See [`Self::set_status_box`].
    pub fn status_box(&self) -> bool {
        self.hud.status_box
    }

    /// Whether the HUD shows the 2D field map inset (on by default; the
    /// app shows the map in a panel of its own instead).
    pub fn set_map_inset(&mut self, on: bool) {
        self.hud.map_inset = on;
    }

    /// See [`Self::set_map_inset`].
    pub fn map_inset(&self) -> bool {
        self.hud.map_inset
    }

    /// Whether a grid every 10 mm lies on the floor under the device (off
    /// by default; the app's view, which the mouse turns, draws it).
    pub fn set_ground_grid(&mut self, on: bool) {
        self.ground_grid = on;
    }

    /// Uploads everything this frame needs.
    fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        snapshot: &Snapshot,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) -> Result<(), RenderError> {
        if !self.targets.as_ref().is_some_and(|t| t.fits(width, height)) {
            self.targets = Some(Targets::new(
                device,
                self.format,
                self.sample_count,
                width,
                height,
            ));
        }
        let size_px = text::text_size_px(height);
        if self.atlas.size_px != size_px {
            self.atlas = GlyphAtlas::new(size_px)?;
            self.upload_atlas(device, queue);
        }
        let aspect = width as f32 / height as f32;
        self.scene
            .update(queue, &SceneUniforms::new(camera, aspect));

        let mut parts = device_model::build(snapshot, camera);
        if self.ground_grid {
            parts.extend(crate::scene::ground::parts());
        }
        // Coarser parts where aliased edges would hide the difference.
        let max_error_px = mesh::max_silhouette_error_px(self.sample_count);
        let (instances, batches) = draw_list(&parts, camera, height, max_error_px);
        self.batches = batches;
        // The cached background holds the parts on the ground as this camera
        // sees them: drawn again when either changes.
        let ground: Vec<Instance> = parts
            .iter()
            .filter(|p| p.on_ground)
            .map(|p| p.instance)
            .collect();
        let eye_z = camera.eye().z;
        self.ground_first = ground.iter().all(|g| g.world_from_model[3][2] < eye_z);
        let key = (*camera, ground);
        if self.background_key.as_ref() != Some(&key) {
            self.background_key = Some(key);
            if let Some(t) = &mut self.targets {
                t.background_drawn = false;
            }
        }
        let bytes: &[u8] = bytemuck::cast_slice(&instances);
        if self
            .instance_buffer
            .as_ref()
            .is_none_or(|b| b.size() < bytes.len() as u64)
        {
            self.instance_buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("instances"),
                size: (bytes.len() as u64).next_power_of_two().max(16 * 1024),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let (Some(buffer), false) = (&self.instance_buffer, bytes.is_empty()) {
            queue.write_buffer(buffer, 0, bytes);
        }

        // The field: its values uploaded when the grid or height changes, its
        // mesh as fine as its size on screen needs.
        self.field
            .set_grid(device, queue, &snapshot.field, snapshot.standard_height_m);
        self.field.prepare(device, camera, height);

        // The map inset's heat map and contours: an image made on the CPU
        // when the field or the frame size changes.
        let grid = &snapshot.field;
        if self.hud.map_inset && crate::scene::grid::grid_is_usable(grid) {
            let frame = crate::overlay::map_inset::MapFrame::of(grid, width, height);
            self.overlay.set_map_image(
                device,
                queue,
                crate::overlay::map_inset::raster_key(grid, &frame),
                || crate::overlay::map_inset::raster(grid, &frame),
                frame.size_px(),
            );
        }
        let overlay = hud::build(snapshot, &self.atlas, width, height, self.hud);
        self.overlay.upload(device, queue, &overlay, width, height);
        Ok(())
    }

    /// Draws the batches that are `translucent` or not, and (translucent
    /// ones) whose `on_ground` is among `on_ground`.
    fn draw_meshes(&self, pass: &mut wgpu::RenderPass<'_>, translucent: bool, on_ground: &[bool]) {
        let Some(instances) = &self.instance_buffer else {
            return;
        };
        pass.set_pipeline(if translucent {
            &self.mesh_pipeline.translucent
        } else {
            &self.mesh_pipeline.opaque
        });
        pass.set_bind_group(0, &self.scene.bind_group, &[]);
        pass.set_vertex_buffer(0, self.meshes.vertex_buffer.slice(..));
        pass.set_vertex_buffer(1, instances.slice(..));
        pass.set_index_buffer(
            self.meshes.index_buffer.slice(..),
            wgpu::IndexFormat::Uint32,
        );
        for batch in self.batches.iter().filter(|b| {
            b.translucent == translucent && (!translucent || on_ground.contains(&b.on_ground))
        }) {
            let r = self.meshes.range(batch.shape, batch.segments);
            pass.draw_indexed(
                r.first_index..r.first_index + r.index_count,
                r.base_vertex,
                batch.instances.clone(),
            );
        }
    }

    fn upload_atlas(&mut self, device: &wgpu::Device, queue: &wgpu::Queue) {
        let a = &self.atlas;
        let size = wgpu::Extent3d {
            width: a.width,
            height: a.height,
            depth_or_array_layers: 1,
        };
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("glyph atlas"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        queue.write_texture(
            texture.as_image_copy(),
            &a.pixels,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(a.width),
                rows_per_image: Some(a.height),
            },
            size,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.overlay.bind(
            device,
            &view,
            &self.atlas_sampler,
            &self.lut_view,
            &self.lut_sampler,
        );
    }
}

/// A render pass into `colour` with `depth` cleared (and not kept: each
/// pass starts it afresh) and the viewport set to `width` x `height`.
fn begin_scene_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
    colour: wgpu::RenderPassColorAttachment<'_>,
    depth: &wgpu::TextureView,
    width: u32,
    height: u32,
) -> wgpu::RenderPass<'e> {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(colour)],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: depth,
            depth_ops: Some(wgpu::Operations {
                load: wgpu::LoadOp::Clear(1.0),
                store: wgpu::StoreOp::Discard,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_viewport(0.0, 0.0, width as f32, height as f32, 0.0, 1.0);
    pass
}

/// The colour-map look-up texture (sRGB, so sampling returns linear colour).
fn create_lut(device: &wgpu::Device, queue: &wgpu::Queue) -> (wgpu::Texture, wgpu::TextureView) {
    let texture = crate::pipelines::srgb_rgba_texture(
        device,
        queue,
        "colour map",
        (colormap::LUT_SIZE as u32, 1),
        &colormap::lut_rgba8(),
    );
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    (texture, view)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangles(batches: &[Batch]) -> usize {
        batches
            .iter()
            .map(|b| b.shape.mesh_with(b.segments).indices.len() / 3 * b.instances.len())
            .sum()
    }

    #[test]
    fn single_sampled_frames_draw_coarser_parts_than_msaa_ones() {
        let mut sim =
            compliance_sim::Simulation::new(compliance_sim::Scenario::load("fig7").expect("fig7"));
        sim.run_until(20.0);
        let camera = OrbitCamera::default();
        let parts = device_model::build(&sim.snapshot(), &camera);
        let list =
            |samples: u32| draw_list(&parts, &camera, 494, mesh::max_silhouette_error_px(samples));
        let ((aliased_instances, aliased), (msaa_instances, msaa)) = (list(1), list(4));
        assert_eq!(aliased_instances.len(), parts.len(), "every part drawn");
        assert_eq!(msaa_instances.len(), parts.len());
        // Per part: never finer without MSAA.
        let segments_of = |instances: &[Instance], batches: &[Batch], part: &Part| {
            let i = instances
                .iter()
                .position(|inst| inst == &part.instance)
                .expect("part drawn") as u32;
            batches
                .iter()
                .find(|b| b.instances.contains(&i))
                .expect("in a batch")
                .segments
        };
        for part in &parts {
            assert!(
                segments_of(&aliased_instances, &aliased, part)
                    <= segments_of(&msaa_instances, &msaa, part),
                "{:?}",
                part.shape
            );
        }
        assert!(
            triangles(&aliased) < triangles(&msaa),
            "{} vs {}",
            triangles(&aliased),
            triangles(&msaa)
        );
    }
}
