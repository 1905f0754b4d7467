//! Unit meshes (cylinder, sphere, cone, capsule) that every part of the
//! device is drawn from by instancing, and their GPU buffers.

use wgpu::util::DeviceExt;

/// One mesh vertex: position and unit normal in the mesh's own frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
}

/// Triangle list with `u32` indices, counter-clockwise seen from outside.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Indices, three per triangle.
    pub indices: Vec<u32>,
}

/// The unit shapes, in the order their instances are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Shape {
    /// Radius 1, from z = 0 to z = 1, with flat caps.
    Cylinder,
    /// Radius 1 around the origin.
    Sphere,
    /// Base of radius 1 at z = 0 (capped), apex at z = 1.
    Cone,
    /// Radius 1, hemisphere centres at z = 0 and z = [`CAPSULE_LENGTH`].
    Capsule,
    /// A low-poly open cylinder (radius 1, z from 0 to 1) for thin lines
    /// such as the trail, where many are drawn.
    Tube,
}

impl Shape {
    /// All shapes, in draw order.
    pub const ALL: [Shape; 5] = [
        Shape::Cylinder,
        Shape::Sphere,
        Shape::Cone,
        Shape::Capsule,
        Shape::Tube,
    ];

    /// The mesh of this shape at its full detail.
    pub fn mesh(self) -> MeshData {
        self.mesh_with(self.max_segments())
    }

    /// Segments around the axis at full detail (what a part filling the
    /// screen needs).
    pub fn max_segments(self) -> u32 {
        match self {
            Shape::Cylinder => 48,
            Shape::Sphere | Shape::Cone | Shape::Capsule => 32,
            Shape::Tube => 8,
        }
    }

    /// The tessellations this shape is stored in, coarsest first: every
    /// entry of [`SEGMENT_LEVELS`] up to [`Self::max_segments`].
    pub fn segment_levels(self) -> impl Iterator<Item = u32> {
        let max = self.max_segments();
        SEGMENT_LEVELS.into_iter().filter(move |&n| n <= max)
    }

    /// The mesh of this shape with `segments` around its axis (spheres and
    /// capsule caps get rings in proportion).
    pub fn mesh_with(self, segments: u32) -> MeshData {
        let n = segments.max(3);
        match self {
            Shape::Cylinder => cylinder(n),
            Shape::Sphere => sphere(n, (n / 2).max(2)),
            Shape::Cone => cone(n),
            Shape::Capsule => capsule(n, (n / 4).max(2), CAPSULE_LENGTH),
            Shape::Tube => tube(n),
        }
    }

    /// The coarsest stored tessellation whose silhouette stays within
    /// `max_error_px` of the true circle when the shape's radius spans
    /// `radius_px` pixels on screen; full detail for NaN or infinity.
    /// [`max_silhouette_error_px`] gives the tolerance for a sample count.
    ///
    /// A polygon of n segments around a circle of radius r deviates from it
    /// by r (1 - cos(pi / n)). Small parts (joints, rods, trail tubes) then
    /// need far fewer triangles than the full-detail meshes give them, and
    /// tiny triangles cost a software rasteriser dearly.
    pub fn segments_for_radius_px(self, radius_px: f32, max_error_px: f32) -> u32 {
        let max = self.max_segments();
        if !radius_px.is_finite() {
            return max;
        }
        self.segment_levels()
            .find(|&n| radius_px * (1.0 - (std::f32::consts::PI / n as f32).cos()) <= max_error_px)
            .unwrap_or(max)
    }
}

/// Tessellations (segments around the axis) the unit shapes are stored in.
pub const SEGMENT_LEVELS: [u32; 9] = [3, 4, 6, 8, 12, 16, 24, 32, 48];

/// Largest distance (px) between a part's drawn silhouette and the true one
/// that the level of detail allows with multisampling: edges are smoothed
/// over four coverage levels per pixel, so a polygon's corners would show
/// from about a third of a pixel on.
pub const MAX_SILHOUETTE_ERROR_PX_MSAA: f32 = 0.3;

/// The same for single-sampled frames (the default on software
/// rasterisers): every edge pixel is either in or out by its centre, so the
/// drawn edge already steps up to half a pixel off the true one, and a
/// polygon within half a pixel of the circle only moves those steps; it
/// cannot be told from it.
pub const MAX_SILHOUETTE_ERROR_PX_ALIASED: f32 = 0.5;

/// The silhouette tolerance (px) of the level of detail for frames with
/// `sample_count` samples per pixel: [`MAX_SILHOUETTE_ERROR_PX_ALIASED`] for
/// one (or zero), [`MAX_SILHOUETTE_ERROR_PX_MSAA`] for more.
pub fn max_silhouette_error_px(sample_count: u32) -> f32 {
    if sample_count > 1 {
        MAX_SILHOUETTE_ERROR_PX_MSAA
    } else {
        MAX_SILHOUETTE_ERROR_PX_ALIASED
    }
}

/// Distance between the capsule's two hemisphere centres, in radii.
pub const CAPSULE_LENGTH: f32 = 3.0;

impl MeshData {
    fn push(&mut self, position: [f32; 3], normal: [f32; 3]) -> u32 {
        self.vertices.push(Vertex { position, normal });
        (self.vertices.len() - 1) as u32
    }

    /// Adds a flat disc of radius 1 at height `z`, facing +z or -z.
    fn disc(&mut self, segments: u32, z: f32, up: bool) {
        let n = if up { 1.0 } else { -1.0 };
        let centre = self.push([0.0, 0.0, z], [0.0, 0.0, n]);
        let first = self.vertices.len() as u32;
        for i in 0..segments {
            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
            self.push([a.cos(), a.sin(), z], [0.0, 0.0, n]);
        }
        for i in 0..segments {
            let (a, b) = (first + i, first + (i + 1) % segments);
            if up {
                self.indices.extend([centre, a, b]);
            } else {
                self.indices.extend([centre, b, a]);
            }
        }
    }

    /// Adds a grid of `rows` x `cols` quads over vertices laid out row by row
    /// (`cols + 1` per row, starting at `first`).
    fn grid(&mut self, first: u32, rows: u32, cols: u32) {
        for r in 0..rows {
            for c in 0..cols {
                let a = first + r * (cols + 1) + c;
                let b = a + cols + 1;
                self.indices.extend([a, a + 1, b + 1, a, b + 1, b]);
            }
        }
    }
}

/// Unit cylinder: radius 1, z from 0 to 1, capped.
pub fn cylinder(segments: u32) -> MeshData {
    let mut m = MeshData::default();
    let first = m.vertices.len() as u32;
    for z in [0.0, 1.0] {
        for i in 0..=segments {
            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
            let (s, c) = a.sin_cos();
            m.push([c, s, z], [c, s, 0.0]);
        }
    }
    m.grid(first, 1, segments);
    m.disc(segments, 0.0, false);
    m.disc(segments, 1.0, true);
    m
}

/// Open unit cylinder without caps: radius 1, z from 0 to 1.
pub fn tube(segments: u32) -> MeshData {
    let mut m = MeshData::default();
    for z in [0.0, 1.0] {
        for i in 0..=segments {
            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
            let (s, c) = a.sin_cos();
            m.push([c, s, z], [c, s, 0.0]);
        }
    }
    m.grid(0, 1, segments);
    m
}

/// Unit sphere: radius 1, `segments` around and `rings` from pole to pole.
pub fn sphere(segments: u32, rings: u32) -> MeshData {
    let mut m = MeshData::default();
    sphere_band(&mut m, segments, rings, 0.0, std::f32::consts::PI, 0.0);
    m
}

/// Adds a latitude band of a unit sphere from polar angle `theta0` to
/// `theta1` (0 = +z pole), centred at height `z0`.
fn sphere_band(m: &mut MeshData, segments: u32, rings: u32, theta0: f32, theta1: f32, z0: f32) {
    let first = m.vertices.len() as u32;
    for r in 0..=rings {
        // Rows run from the lower latitude up, so the grid winds outwards.
        let theta = theta1 + (theta0 - theta1) * r as f32 / rings as f32;
        let (st, ct) = theta.sin_cos();
        let st = st.max(0.0);
        for i in 0..=segments {
            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
            let (s, c) = a.sin_cos();
            let n = [st * c, st * s, ct];
            m.push([n[0], n[1], n[2] + z0], n);
        }
    }
    m.grid(first, rings, segments);
}

/// Unit cone: base radius 1 at z = 0 (capped), apex at z = 1.
pub fn cone(segments: u32) -> MeshData {
    let mut m = MeshData::default();
    // Side normals tilt up by 45 degrees (height equals radius).
    let k = std::f32::consts::FRAC_1_SQRT_2;
    for i in 0..segments {
        let a0 = i as f32 / segments as f32 * std::f32::consts::TAU;
        let a1 = (i + 1) as f32 / segments as f32 * std::f32::consts::TAU;
        let am = 0.5 * (a0 + a1);
        let p0 = m.push([a0.cos(), a0.sin(), 0.0], [k * a0.cos(), k * a0.sin(), k]);
        let p1 = m.push([a1.cos(), a1.sin(), 0.0], [k * a1.cos(), k * a1.sin(), k]);
        let apex = m.push([0.0, 0.0, 1.0], [k * am.cos(), k * am.sin(), k]);
        m.indices.extend([p0, p1, apex]);
    }
    m.disc(segments, 0.0, false);
    m
}

/// Capsule of radius 1: hemispheres around z = 0 and z = `length`, joined by
/// a cylinder.
pub fn capsule(segments: u32, rings_per_cap: u32, length: f32) -> MeshData {
    let half_pi = std::f32::consts::FRAC_PI_2;
    let mut m = MeshData::default();
    sphere_band(
        &mut m,
        segments,
        rings_per_cap,
        half_pi,
        std::f32::consts::PI,
        0.0,
    );
    let first = m.vertices.len() as u32;
    for z in [0.0, length] {
        for i in 0..=segments {
            let a = i as f32 / segments as f32 * std::f32::consts::TAU;
            let (s, c) = a.sin_cos();
            m.push([c, s, z], [c, s, 0.0]);
        }
    }
    m.grid(first, 1, segments);
    sphere_band(&mut m, segments, rings_per_cap, 0.0, half_pi, length);
    m
}

/// Where one shape's triangles lie in the shared buffers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MeshRange {
    /// First index.
    pub first_index: u32,
    /// Number of indices.
    pub index_count: u32,
    /// Added to every index.
    pub base_vertex: i32,
}

/// All unit meshes, at every stored level of detail, in one vertex and one
/// index buffer.
#[derive(Debug)]
pub struct MeshLibrary {
    /// Vertices of all shapes.
    pub vertex_buffer: wgpu::Buffer,
    /// Indices of all shapes.
    pub index_buffer: wgpu::Buffer,
    ranges: Vec<((Shape, u32), MeshRange)>,
}

impl MeshLibrary {
    /// Builds and uploads every [`Shape`] at each of its segment levels.
    pub fn new(device: &wgpu::Device) -> Self {
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        let mut ranges = Vec::new();
        for shape in Shape::ALL {
            for segments in shape.segment_levels() {
                let mesh = shape.mesh_with(segments);
                ranges.push((
                    (shape, segments),
                    MeshRange {
                        first_index: indices.len() as u32,
                        index_count: mesh.indices.len() as u32,
                        base_vertex: vertices.len() as i32,
                    },
                ));
                vertices.extend(mesh.vertices);
                indices.extend(mesh.indices);
            }
        }
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let index_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        Self {
            vertex_buffer,
            index_buffer,
            ranges,
        }
    }

    /// The index range of `shape` with `segments` around its axis (one of
    /// [`Shape::segment_levels`]; full detail otherwise).
    pub fn range(&self, shape: Shape, segments: u32) -> MeshRange {
        let find = |n: u32| {
            self.ranges
                .iter()
                .find(|(key, _)| *key == (shape, n))
                .map(|(_, r)| *r)
        };
        find(segments)
            .or_else(|| find(shape.max_segments()))
            .unwrap_or(MeshRange {
                first_index: 0,
                index_count: 0,
                base_vertex: 0,
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Every triangle's normal (from its winding) agrees with its vertex normals.
    fn check_outward(m: &MeshData) {
        assert_eq!(m.indices.len() % 3, 0);
        for t in m.indices.chunks(3) {
            let p: [Vec3; 3] =
                std::array::from_fn(|k| Vec3::from(m.vertices[t[k] as usize].position));
            let face = (p[1] - p[0]).cross(p[2] - p[0]);
            if face.length() < 1e-6 {
                continue; // degenerate pole triangle
            }
            let n: Vec3 = t
                .iter()
                .map(|&i| Vec3::from(m.vertices[i as usize].normal))
                .sum();
            assert!(face.dot(n) > 0.0, "inward triangle {t:?}");
        }
        for v in &m.vertices {
            assert!((Vec3::from(v.normal).length() - 1.0).abs() < 1e-4);
        }
    }

    #[test]
    fn shapes_wind_outwards_with_unit_normals() {
        for shape in Shape::ALL {
            for segments in shape.segment_levels() {
                check_outward(&shape.mesh_with(segments));
            }
        }
    }

    #[test]
    fn detail_grows_with_the_size_on_screen() {
        for samples in [1, 4] {
            let tolerance = max_silhouette_error_px(samples);
            for shape in Shape::ALL {
                let mut last = 0;
                for r in [0.0, 0.5, 2.0, 8.0, 20.0, 60.0, 200.0, 1000.0, 1e6] {
                    let n = shape.segments_for_radius_px(r, tolerance);
                    assert!(n >= last, "{shape:?} at {r} px");
                    assert!(shape.segment_levels().any(|m| m == n));
                    last = n;
                }
                assert_eq!(last, shape.max_segments(), "{shape:?} at full size");
                assert_eq!(
                    shape.segments_for_radius_px(f32::NAN, tolerance),
                    shape.max_segments()
                );
                assert_eq!(
                    shape.segments_for_radius_px(0.0, tolerance),
                    SEGMENT_LEVELS[0]
                );
            }
        }
    }

    #[test]
    fn silhouette_tolerance_follows_the_sample_count() {
        assert_eq!(max_silhouette_error_px(4), 0.3);
        assert_eq!(max_silhouette_error_px(1), 0.5);
        assert_eq!(max_silhouette_error_px(0), 0.5);
        let error = |r: f32, n: u32| r * (1.0 - (std::f32::consts::PI / n as f32).cos());
        // A joint sphere ~14 px across its radius: the bound holds at both
        // tolerances, and single-sampled frames get the coarser sphere.
        let (aliased, msaa) = (
            Shape::Sphere.segments_for_radius_px(14.0, max_silhouette_error_px(1)),
            Shape::Sphere.segments_for_radius_px(14.0, max_silhouette_error_px(4)),
        );
        assert!(error(14.0, msaa) <= 0.3 && error(14.0, aliased) <= 0.5);
        assert!(aliased < msaa && msaa < 32, "{aliased} / {msaa}");
        // Never finer without MSAA, and each the coarsest that meets its bound.
        for shape in Shape::ALL {
            for r in (0..400).map(|i| i as f32 * 0.37) {
                for samples in [1, 4] {
                    let tolerance = max_silhouette_error_px(samples);
                    let n = shape.segments_for_radius_px(r, tolerance);
                    if n < shape.max_segments() {
                        assert!(error(r, n) <= tolerance, "{shape:?} {r} px {n}");
                    }
                    if let Some(coarser) = shape.segment_levels().take_while(|&m| m < n).last() {
                        assert!(error(r, coarser) > tolerance, "{shape:?} {r} px {n}");
                    }
                }
                assert!(
                    shape.segments_for_radius_px(r, max_silhouette_error_px(1))
                        <= shape.segments_for_radius_px(r, max_silhouette_error_px(4))
                );
            }
        }
    }

    #[test]
    fn unit_extents() {
        let bounds = |m: &MeshData| {
            m.vertices.iter().fold(
                (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
                |(lo, hi), v| (lo.min(v.position.into()), hi.max(v.position.into())),
            )
        };
        let (lo, hi) = bounds(&cylinder(16));
        assert!(
            (lo - Vec3::new(-1.0, -1.0, 0.0)).length() < 1e-5 && (hi - Vec3::ONE).length() < 1e-5
        );
        let (lo, hi) = bounds(&capsule(16, 4, CAPSULE_LENGTH));
        assert!((lo.z + 1.0).abs() < 1e-5 && (hi.z - CAPSULE_LENGTH - 1.0).abs() < 1e-5);
        let (_, hi) = bounds(&cone(16));
        assert!((hi.z - 1.0).abs() < 1e-6);
    }
}
