//! The 2D overlay pipeline (`overlay.wgsl`): panels, text and the colour bar
//! as pixel-space triangles.

use super::{
    DepthMode, colour_target, depth_state, multisample, sampler_entry, texture_entry,
    uniform_buffer, uniform_entry,
};
use std::ops::Range;

use crate::{colormap, shaders};

/// Mirror of WGSL `struct Overlay`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OverlayUniforms {
    /// xy: viewport size (px); zw: unused.
    pub viewport: [f32; 4],
}

/// One overlay vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OverlayVertex {
    /// Position (px, origin top-left).
    pub pos_px: [f32; 2],
    /// Atlas coordinates (text) or colour-map position in `uv[0]` (bar).
    pub uv: [f32; 2],
    /// Linear rgb and opacity.
    pub colour: [f32; 4],
    /// 0 solid, 1 text, 2 colour map, 3 map image.
    pub mode: f32,
}

/// What an overlay quad shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QuadMode {
    /// Flat colour.
    Solid = 0,
    /// Glyph coverage from the atlas times the colour.
    Text = 1,
    /// The colour map at `uv.x`.
    ColourMap = 2,
    /// The map inset's image at `uv` (see [`OverlayPipeline::set_map_image`]).
    Image = 3,
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Float32x4, 3 => Float32];

impl QuadMode {
    /// The mode stored in [`OverlayVertex::mode`] (anything unknown is solid).
    pub fn of(vertex: &OverlayVertex) -> Self {
        if vertex.mode > 2.5 {
            QuadMode::Image
        } else if vertex.mode > 1.5 {
            QuadMode::ColourMap
        } else if vertex.mode > 0.5 {
            QuadMode::Text
        } else {
            QuadMode::Solid
        }
    }

    /// The fragment entry point of overlay.wgsl that draws this mode.
    fn entry_point(self) -> &'static str {
        match self {
            QuadMode::Solid => "fs_solid",
            QuadMode::Text => "fs_text",
            QuadMode::ColourMap => "fs_colour_map",
            QuadMode::Image => "fs_image",
        }
    }
}

/// Consecutive vertices of one mode, so the overlay is drawn in its own
/// order with one pipeline per run.
pub fn runs(vertices: &[OverlayVertex]) -> Vec<(QuadMode, Range<u32>)> {
    let mut out: Vec<(QuadMode, Range<u32>)> = Vec::new();
    for (i, v) in vertices.iter().enumerate() {
        let (mode, i) = (QuadMode::of(v), i as u32);
        match out.last_mut() {
            Some((m, r)) if *m == mode => r.end = i + 1,
            _ => out.push((mode, i..i + 1)),
        }
    }
    out
}

/// Pixel bounds of one triangle: min x, min y, max x, max y.
type Bounds = [f32; 4];

/// How far (px) apart two triangles' bounds must lie to count as disjoint:
/// more than vertex snapping (1/256 px at 8 sub-pixel bits) and the rounding
/// of the pixel-to-clip-space transform can move an edge.
const DISJOINT_MARGIN_PX: f32 = 1.0 / 64.0;

/// Bounds of nothing.
const EMPTY: Bounds = [
    f32::INFINITY,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::NEG_INFINITY,
];

fn union(a: &Bounds, b: &Bounds) -> Bounds {
    [
        a[0].min(b[0]),
        a[1].min(b[1]),
        a[2].max(b[2]),
        a[3].max(b[3]),
    ]
}

fn bounds(t: &[OverlayVertex]) -> Bounds {
    t.iter().fold(EMPTY, |b, v| {
        let [x, y] = v.pos_px;
        union(&b, &[x, y, x, y])
    })
}

/// Whether the bounds `a` and `b` come within [`DISJOINT_MARGIN_PX`] of
/// each other (touching counts; so does anything not finite).
fn overlap(a: &Bounds, b: &Bounds) -> bool {
    let m = DISJOINT_MARGIN_PX;
    let apart = a[2] + m < b[0] || b[2] + m < a[0] || a[3] + m < b[1] || b[3] + m < a[1];
    let finite = a.iter().chain(b).all(|v| v.is_finite());
    !(apart && finite)
}

/// Whether `outer` contains `inner`.
fn contains(outer: &Bounds, inner: &Bounds) -> bool {
    outer[0] <= inner[0] && outer[1] <= inner[1] && outer[2] >= inner[2] && outer[3] >= inner[3]
}

/// One run being collected by [`batched`]: its triangles (indices into the
/// input), their bounds (the next of a triangle inside the last left out)
/// and the union of those.
struct Run {
    mode: QuadMode,
    triangles: Vec<usize>,
    bounds: Vec<Bounds>,
    union: Bounds,
}

impl Run {
    fn new(mode: QuadMode) -> Self {
        Run {
            mode,
            triangles: Vec::new(),
            bounds: Vec::new(),
            union: EMPTY,
        }
    }

    fn overlaps(&self, b: &Bounds) -> bool {
        overlap(&self.union, b) && self.bounds.iter().any(|r| overlap(r, b))
    }

    fn push(&mut self, triangle: usize, b: Bounds) {
        self.triangles.push(triangle);
        self.union = union(&self.union, &b);
        // The second triangle of a quad adds no bounds of its own.
        if !self.bounds.last().is_some_and(|last| contains(last, &b)) {
            self.bounds.push(b);
        }
    }
}

/// The overlay's triangles reordered into few runs of one mode, and those
/// runs: each triangle (every three vertices, in the mode of its first; a
/// trailing partial triangle is dropped, as a draw would) goes into the
/// earliest run of its mode that no triangle in a later run comes near, or
/// into a new run at the end.
///
/// The image is the same as drawing `vertices` in order with [`runs`]: the
/// overlay has no depth test, so only the order of blends on each sample
/// matters, and two triangles change their order only when their bounds
/// lie apart, so no sample is covered by both. The HUD's panels, frames and
/// ticks then go into one solid run, all text into one, the colour bar into
/// one and the marker on top of it into a last solid run: 4 draws instead
/// of about 14 (on llvmpipe at 739x494 the overlay's cost drops by about
/// a tenth, ~0.1 ms).
pub fn batched(vertices: &[OverlayVertex]) -> (Vec<OverlayVertex>, Vec<(QuadMode, Range<u32>)>) {
    let mut collected: Vec<Run> = Vec::new();
    for (i, t) in vertices.chunks_exact(3).enumerate() {
        let (mode, b) = (QuadMode::of(&t[0]), bounds(t));
        // Walk back over the runs while nothing in them comes near this
        // triangle; the earliest one of its mode seen on the way takes it
        // (and the walk stops there when no earlier run has its mode).
        let earliest = collected.iter().position(|r| r.mode == mode);
        let mut target = None;
        for (k, run) in collected.iter().enumerate().rev() {
            if run.mode == mode {
                target = Some(k);
            }
            if Some(k) == earliest || run.overlaps(&b) {
                break;
            }
        }
        let k = target.unwrap_or_else(|| {
            collected.push(Run::new(mode));
            collected.len() - 1
        });
        collected[k].push(i, b);
    }
    let mut ordered = Vec::with_capacity(vertices.len() / 3 * 3);
    let mut ranges = Vec::with_capacity(collected.len());
    for run in &collected {
        let start = ordered.len() as u32;
        for &i in &run.triangles {
            ordered.extend_from_slice(&vertices[3 * i..3 * i + 3]);
        }
        ranges.push((run.mode, start..ordered.len() as u32));
    }
    (ordered, ranges)
}

/// Pipelines (one per [`QuadMode`]), bind group (atlas, colour map, map
/// image), and a growable vertex buffer.
#[derive(Debug)]
pub struct OverlayPipeline {
    pipelines: [(QuadMode, wgpu::RenderPipeline); 4],
    layout: wgpu::BindGroupLayout,
    uniforms: wgpu::Buffer,
    bind_group: Option<wgpu::BindGroup>,
    /// Atlas and colour map views and samplers, kept to rebind with a new map image.
    textures: Option<[(wgpu::TextureView, wgpu::Sampler); 2]>,
    /// The map inset's image, its sampler, and the key of what it shows.
    map_image: (wgpu::TextureView, wgpu::Sampler, Option<u64>),
    vertex_buffer: Option<wgpu::Buffer>,
    runs: Vec<(QuadMode, Range<u32>)>,
}

impl OverlayPipeline {
    /// Builds the pipeline; call [`Self::bind`] before drawing.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, sample_count: u32) -> Self {
        let module = shaders::module(device, "overlay.wgsl", shaders::OVERLAY_WGSL);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("overlay layout"),
            entries: &[
                uniform_entry(0),
                texture_entry(1),
                sampler_entry(2),
                texture_entry(3),
                sampler_entry(4),
                texture_entry(5),
                sampler_entry(6),
            ],
        });
        let uniforms = uniform_buffer(
            device,
            "overlay uniforms",
            &OverlayUniforms {
                viewport: [1.0, 1.0, 0.0, 0.0],
            },
        );
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("overlay pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let constants = [
            ("ENCODE_SRGB", if format.is_srgb() { 0.0 } else { 1.0 }),
            ("LUT_SIZE", colormap::LUT_SIZE as f64),
        ];
        let compilation_options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let pipeline = |mode: QuadMode| {
            let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(mode.entry_point()),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: compilation_options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<OverlayVertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &VERTEX_ATTRIBUTES,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(depth_state(DepthMode::Ignore)),
                multisample: multisample(sample_count),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(mode.entry_point()),
                    compilation_options: compilation_options.clone(),
                    targets: &[colour_target(format, true)],
                }),
                multiview_mask: None,
                cache: None,
            });
            (mode, pipeline)
        };
        Self {
            pipelines: [
                pipeline(QuadMode::Solid),
                pipeline(QuadMode::Text),
                pipeline(QuadMode::ColourMap),
                pipeline(QuadMode::Image),
            ],
            layout,
            uniforms,
            bind_group: None,
            textures: None,
            map_image: (
                blank_texture(device).create_view(&wgpu::TextureViewDescriptor::default()),
                device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("map image sampler"),
                    mag_filter: wgpu::FilterMode::Nearest,
                    min_filter: wgpu::FilterMode::Nearest,
                    ..Default::default()
                }),
                None,
            ),
            vertex_buffer: None,
            runs: Vec::new(),
        }
    }

    /// (Re)binds the glyph atlas and the colour map.
    pub fn bind(
        &mut self,
        device: &wgpu::Device,
        atlas: &wgpu::TextureView,
        atlas_sampler: &wgpu::Sampler,
        lut: &wgpu::TextureView,
        lut_sampler: &wgpu::Sampler,
    ) {
        self.textures = Some([
            (atlas.clone(), atlas_sampler.clone()),
            (lut.clone(), lut_sampler.clone()),
        ]);
        self.rebind(device);
    }

    /// Shows `rgba` (sRGB, `width` x `height`, row-major) as the map
    /// inset's image from now on; nothing to do when `key` is the one shown.
    pub fn set_map_image(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        key: u64,
        rgba: impl FnOnce() -> Vec<u8>,
        (width, height): (u32, u32),
    ) {
        if self.map_image.2 == Some(key) {
            return;
        }
        let (width, height) = (width.max(1), height.max(1));
        let bytes = rgba();
        if bytes.len() != (4 * width * height) as usize {
            return;
        }
        let texture = super::srgb_rgba_texture(device, queue, "map image", (width, height), &bytes);
        self.map_image.0 = texture.create_view(&wgpu::TextureViewDescriptor::default());
        self.map_image.2 = Some(key);
        self.rebind(device);
    }

    fn rebind(&mut self, device: &wgpu::Device) {
        let Some([(atlas, atlas_sampler), (lut, lut_sampler)]) = &self.textures else {
            return;
        };
        self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("overlay bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(atlas),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(atlas_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(lut),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(lut_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: wgpu::BindingResource::TextureView(&self.map_image.0),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::Sampler(&self.map_image.1),
                },
            ],
        }));
    }

    /// Uploads this frame's triangles for a `width` x `height` viewport,
    /// reordered into few runs (see [`batched`]; the image is the same as
    /// drawing them in order).
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        vertices: &[OverlayVertex],
        width: u32,
        height: u32,
    ) {
        let u = OverlayUniforms {
            viewport: [width as f32, height as f32, 0.0, 0.0],
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        let (vertices, runs) = batched(vertices);
        self.runs = runs;
        if vertices.is_empty() {
            return;
        }
        let bytes: &[u8] = bytemuck::cast_slice(&vertices);
        let big_enough = self
            .vertex_buffer
            .as_ref()
            .is_some_and(|b| b.size() >= bytes.len() as u64);
        if !big_enough {
            self.vertex_buffer = Some(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("overlay vertices"),
                size: (bytes.len() as u64).next_power_of_two().max(4096),
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        if let Some(buffer) = &self.vertex_buffer {
            queue.write_buffer(buffer, 0, bytes);
        }
    }

    /// Records the draw of the uploaded triangles.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        let (Some(bind_group), Some(buffer)) = (&self.bind_group, &self.vertex_buffer) else {
            return;
        };
        if self.runs.is_empty() {
            return;
        }
        pass.set_bind_group(0, bind_group, &[]);
        pass.set_vertex_buffer(0, buffer.slice(..));
        for (mode, range) in &self.runs {
            if let Some((_, pipeline)) = self.pipelines.iter().find(|(m, _)| m == mode) {
                pass.set_pipeline(pipeline);
                pass.draw(range.clone(), 0..1);
            }
        }
    }
}

/// A blank 1 x 1 texture for the map image before the first one is set.
fn blank_texture(device: &wgpu::Device) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some("map image (none yet)"),
        size: wgpu::Extent3d {
            width: 1,
            height: 1,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba8UnormSrgb,
        usage: wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
}

#[cfg(test)]
/// For tests: `ordered` holds every triangle of `input` once, `ranges` cover it in
/// runs of one mode, and triangles that changed their order lie apart.
pub(crate) fn check_same_picture(
    input: &[OverlayVertex],
    ordered: &[OverlayVertex],
    ranges: &[(QuadMode, Range<u32>)],
) {
    let mut next = 0;
    for (mode, r) in ranges {
        assert_eq!(r.start, next, "runs are contiguous");
        assert!(r.end > r.start && (r.end - r.start) % 3 == 0);
        for v in &ordered[r.start as usize..r.end as usize] {
            assert_eq!(QuadMode::of(v), *mode);
        }
        next = r.end;
    }
    assert_eq!(next as usize, ordered.len());
    assert_eq!(ordered.len(), input.len() / 3 * 3);
    // Where each input triangle went (each exactly once).
    let mut position = vec![usize::MAX; input.len() / 3];
    for (k, t) in ordered.chunks_exact(3).enumerate() {
        let i = input
            .chunks_exact(3)
            .enumerate()
            .position(|(i, s)| s == t && position[i] == usize::MAX)
            .expect("an input triangle");
        position[i] = k;
    }
    for i in 0..position.len() {
        for j in i + 1..position.len() {
            if position[i] > position[j] {
                let (a, b) = (
                    bounds(&input[3 * i..3 * i + 3]),
                    bounds(&input[3 * j..3 * j + 3]),
                );
                let apart = a[2] < b[0] || b[2] < a[0] || a[3] < b[1] || b[3] < a[1];
                assert!(
                    apart,
                    "triangles {i} and {j} swapped but touch: {a:?} {b:?}"
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shaders::check;

    #[test]
    fn size_matches_wgsl() {
        assert_eq!(
            check::struct_size(shaders::OVERLAY_WGSL, "Overlay") as usize,
            std::mem::size_of::<OverlayUniforms>()
        );
    }

    #[test]
    fn runs_keep_the_order_and_cover_every_vertex() {
        let v = |mode: QuadMode| OverlayVertex {
            pos_px: [0.0; 2],
            uv: [0.0; 2],
            colour: [1.0; 4],
            mode: mode as u32 as f32,
        };
        use QuadMode::*;
        let vertices: Vec<_> = [Solid, Solid, Text, Text, Text, ColourMap, Solid]
            .map(v)
            .to_vec();
        assert_eq!(
            runs(&vertices),
            [
                (Solid, 0..2),
                (Text, 2..5),
                (ColourMap, 5..6),
                (Solid, 6..7)
            ]
        );
        assert!(runs(&[]).is_empty());
    }

    fn quad(min: [f32; 2], max: [f32; 2], mode: QuadMode) -> [OverlayVertex; 6] {
        let v = |x: f32, y: f32| OverlayVertex {
            pos_px: [x, y],
            uv: [x * 0.01, y * 0.01],
            colour: [1.0; 4],
            mode: mode as u32 as f32,
        };
        let (a, b, c, d) = (
            v(min[0], min[1]),
            v(max[0], min[1]),
            v(max[0], max[1]),
            v(min[0], max[1]),
        );
        [a, b, c, a, c, d]
    }

    #[test]
    fn batching_merges_runs_only_past_what_lies_apart() {
        use QuadMode::*;
        let mut v = Vec::new();
        v.extend(quad([0.0, 0.0], [100.0, 40.0], Solid)); // panel
        v.extend(quad([5.0, 5.0], [20.0, 20.0], Text)); // text on it
        v.extend(quad([200.0, 0.0], [300.0, 200.0], Solid)); // panel apart
        v.extend(quad([210.0, 50.0], [220.0, 150.0], ColourMap)); // bar on it
        v.extend(quad([200.0, 99.0], [230.0, 101.0], Solid)); // marker over the bar
        v.extend(quad([195.0, 60.0], [210.0, 62.0], Solid)); // tick touching the bar
        v.extend(quad([150.0, 150.0], [190.0, 170.0], Text)); // text apart
        let (ordered, ranges) = batched(&v);
        check_same_picture(&v, &ordered, &ranges);
        let modes: Vec<QuadMode> = ranges.iter().map(|(m, _)| *m).collect();
        assert_eq!(modes, [Solid, Text, ColourMap, Solid]);
        assert_eq!(runs(&v).len(), 6);
        // The touching tick stays after the bar, with the marker.
        assert_eq!(ranges[3].1.len(), 12);
        assert!(batched(&[]).1.is_empty());
    }

    #[test]
    fn batching_random_quads_keeps_the_picture() {
        // Deterministic pseudo-random numbers in [0, 1) (xorshift64*).
        let mut state = 0x0ddb_a11c_afe5_eed5u64;
        let mut rng = move || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..100 {
            let mut v = Vec::new();
            for _ in 0..(rng() * 60.0) as usize {
                let mode = [QuadMode::Solid, QuadMode::Text, QuadMode::ColourMap]
                    [(rng() * 3.0) as usize % 3];
                // Half-pixel grid, so that many quads touch exactly.
                let x = (rng() * 200.0).round() * 0.5;
                let y = (rng() * 200.0).round() * 0.5;
                let (w, h) = ((rng() * 40.0).round() * 0.5, (rng() * 40.0).round() * 0.5);
                v.extend(quad([x, y], [x + w, y + h], mode));
            }
            let (ordered, ranges) = batched(&v);
            check_same_picture(&v, &ordered, &ranges);
            assert!(ranges.len() <= runs(&v).len());
        }
    }

    #[test]
    fn vertex_layout_covers_the_struct() {
        let last = VERTEX_ATTRIBUTES.last().expect("attributes");
        assert_eq!(
            last.offset as usize + 4,
            std::mem::size_of::<OverlayVertex>()
        );
    }
}
