//! [`StripLine`]: an egui_plot line drawn as one textured strip, two
//! triangles a segment, where egui's anti-aliased ("feathered") stroke uses
//! six (a solid core and a one-pixel fringe along each edge).
//!
//! The strip has the same outline as egui's stroke (the same miter and bevel
//! joins, reaching half a pixel beyond the line's width on each side) and
//! carries the fringe in its texture: a horizontal profile, opaque in the
//! middle and falling linearly to transparent over the one pixel centred on
//! each edge of the line,
//! sampled with linear filtering across the strip. Because the strip's long
//! edges run parallel to each segment, the texture coordinate is exactly the
//! distance from the centre line, so the pixels come out as egui's fringe
//! interpolation makes them. On a software rasteriser, which pays per
//! triangle, the plots' lines cost a third of the triangles.
//!
//! Unlike egui, lines thinner than a pixel are not made fainter (the plots'
//! lines are 1.2 to 1.6 points wide), and a line of one point draws nothing.

use egui::epaint::{Mesh, Vertex};
use egui::{Color32, Pos2, Shape, TextureHandle, TextureId, TextureOptions, Ui, Vec2, pos2};
use egui_plot::{
    ClosestElem, Line, PlotBounds, PlotGeometry, PlotItem, PlotItemBase, PlotPoints, PlotTransform,
};

/// Texels of a profile texture across the strip.
const PROFILE_TEXELS: usize = 64;

/// A plot line drawn as a textured strip (see the module documentation).
pub struct StripLine<'a> {
    /// Name, points, bounds, legend entry and hovering, as egui_plot's line.
    line: Line<'a>,
    colour: Color32,
    width_pt: f32,
}

impl<'a> StripLine<'a> {
    /// A line called `name` (its legend entry) through `points`.
    pub fn new(name: impl Into<String>, points: PlotPoints<'a>) -> Self {
        Self {
            line: Line::new(name, points),
            colour: Color32::WHITE,
            width_pt: 1.0,
        }
    }

    /// Its colour (opaque).
    pub fn color(mut self, colour: Color32) -> Self {
        self.colour = colour;
        self.line = self.line.color(colour);
        self
    }

    /// Its width in points.
    pub fn width(mut self, width_pt: f32) -> Self {
        self.width_pt = width_pt.max(0.0);
        self.line = self.line.width(width_pt);
        self
    }
}

impl PlotItem for StripLine<'_> {
    fn shapes(&self, ui: &Ui, transform: &PlotTransform, shapes: &mut Vec<Shape>) {
        let PlotGeometry::Points(points) = self.line.geometry() else {
            return;
        };
        let screen: Vec<Pos2> = points
            .iter()
            .map(|p| transform.position_from_point(p))
            .collect();
        // Highlighted (legend hovered), egui_plot draws lines twice as wide.
        let width_pt = if self.line.highlighted() {
            2.0 * self.width_pt
        } else {
            self.width_pt
        };
        let ppp = ui.pixels_per_point();
        let texture = profile_texture(ui.ctx(), width_pt * ppp);
        if let Some(mesh) = strip_mesh(&screen, width_pt, ppp, self.colour, texture.id()) {
            shapes.push(Shape::mesh(mesh));
        }
    }

    fn initialize(&mut self, x_range: std::ops::RangeInclusive<f64>) {
        self.line.initialize(x_range);
    }

    fn color(&self) -> Color32 {
        self.colour
    }

    fn geometry(&self) -> PlotGeometry<'_> {
        self.line.geometry()
    }

    fn bounds(&self) -> PlotBounds {
        self.line.bounds()
    }

    fn base(&self) -> &PlotItemBase {
        self.line.base()
    }

    fn base_mut(&mut self) -> &mut PlotItemBase {
        self.line.base_mut()
    }

    fn find_closest(&self, point: Pos2, transform: &PlotTransform) -> Option<ClosestElem> {
        self.line.find_closest(point, transform)
    }
}

/// The profile texture for lines `width_px` wide, made once per width (to
/// a hundredth of a pixel) and kept in egui's memory.
fn profile_texture(ctx: &egui::Context, width_px: f32) -> TextureHandle {
    let key = (width_px * 100.0).round() as u32;
    let id = egui::Id::unique(("plot line profile", key));
    if let Some(t) = ctx.data(|d| d.get_temp::<TextureHandle>(id)) {
        return t;
    }
    let image = egui::ColorImage::new(
        [PROFILE_TEXELS, 1],
        profile(width_px, PROFILE_TEXELS)
            .into_iter()
            .map(|a| Color32::from_rgba_premultiplied(a, a, a, a))
            .collect(),
    );
    let texture = ctx.load_texture(
        format!("plot line profile {width_px:.2} px"),
        image,
        TextureOptions::LINEAR,
    );
    ctx.data_mut(|d| d.insert_temp(id, texture.clone()));
    texture
}

/// Opacity (0..255) of `texels` texels across a strip for a line `width_px`
/// wide: the strip spans the line plus half a pixel a side, and the
/// opacity at distance `d` from its centre is `clamp(width/2 + 1/2 - |d|, 0, 1)`,
/// egui's feathering.
pub fn profile(width_px: f32, texels: usize) -> Vec<u8> {
    let half_px = half_width_px(width_px);
    (0..texels)
        .map(|i| {
            let u = (i as f32 + 0.5) / texels as f32;
            let d_px = (2.0 * u - 1.0) * half_px;
            ((half_px - d_px.abs()).clamp(0.0, 1.0) * 255.0).round() as u8
        })
        .collect()
}

/// Half the strip's width (px): half the line plus half a pixel (egui's
/// outer radius: half the width plus half the feathering, which is one pixel).
fn half_width_px(width_px: f32) -> f32 {
    0.5 * width_px + 0.5
}

/// The strip through `points` (screen points) for a line `width_pt` wide at
/// `ppp` pixels per point, as one mesh textured with `texture`; `None` for
/// fewer than two distinct points.
pub fn strip_mesh(
    points: &[Pos2],
    width_pt: f32,
    ppp: f32,
    colour: Color32,
    texture: TextureId,
) -> Option<Mesh> {
    let path = path_normals(points);
    if path.len() < 2 {
        return None;
    }
    let half_pt = half_width_px(width_pt * ppp) / ppp;
    let mut mesh = Mesh::with_texture(texture);
    mesh.reserve_vertices(2 * path.len());
    mesh.reserve_triangles(2 * (path.len() - 1));
    for (k, (p, n)) in path.iter().enumerate() {
        mesh.vertices.push(Vertex {
            pos: *p + *n * half_pt,
            uv: pos2(0.0, 0.5),
            color: colour,
        });
        mesh.vertices.push(Vertex {
            pos: *p - *n * half_pt,
            uv: pos2(1.0, 0.5),
            color: colour,
        });
        if k > 0 {
            let i = 2 * k as u32;
            mesh.add_triangle(i - 2, i - 1, i);
            mesh.add_triangle(i - 1, i, i + 1);
        }
    }
    Some(mesh)
}

/// The points of an open path with their miter normals, as egui's
/// tessellator makes them (`Path::add_open_points`): the normal of a join is
/// the mean of its segments' normals scaled so that offsets along it keep
/// their distance from both segments; a join sharper than a right angle is
/// cut off by two points instead. Repeated points are dropped.
pub fn path_normals(points: &[Pos2]) -> Vec<(Pos2, Vec2)> {
    let mut distinct: Vec<Pos2> = Vec::with_capacity(points.len());
    for p in points {
        if p.is_finite() && distinct.last() != Some(p) {
            distinct.push(*p);
        }
    }
    let n = distinct.len();
    if n < 2 {
        return Vec::new();
    }
    let normal = |a: Pos2, b: Pos2| (b - a).normalized().rot90();
    let mut out = Vec::with_capacity(n + n / 2);
    let mut n0 = normal(distinct[0], distinct[1]);
    out.push((distinct[0], n0));
    for i in 1..n - 1 {
        let n1 = normal(distinct[i], distinct[i + 1]);
        let mean = (n0 + n1) * 0.5;
        let length_sq = mean.length_sq();
        if length_sq < 0.5 {
            let centre = mean.normalized();
            let n0c = (n0 + centre) * 0.5;
            let n1c = (n1 + centre) * 0.5;
            out.push((distinct[i], n0c / n0c.length_sq()));
            out.push((distinct[i], n1c / n1c.length_sq()));
        } else {
            out.push((distinct[i], mean / length_sq));
        }
        n0 = n1;
    }
    out.push((distinct[n - 1], n0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::vec2;

    /// Distance from `p` to the line through `a` and `b`.
    fn distance_to_line(p: Pos2, a: Pos2, b: Pos2) -> f32 {
        let d = (b - a).normalized();
        let v = p - a;
        (v.x * d.y - v.y * d.x).abs()
    }

    #[test]
    fn the_profile_is_opaque_inside_and_fades_over_the_outer_pixel() {
        // A 2-px line: the strip is 3 px wide (1.5 px a side); opaque where
        // |d| <= 0.5 px, fading to transparent at |d| = 1.5 px.
        let p = profile(2.0, 64);
        assert_eq!(p.len(), 64);
        // Symmetric.
        assert!(p.iter().zip(p.iter().rev()).all(|(a, b)| a == b));
        // The middle third (|d| <= 0.5 px: texels 22..=41) is opaque.
        assert!(p[22..42].iter().all(|&a| a == 255), "{p:?}");
        assert!(p[20] < 255 && p[43] < 255, "{p:?}");
        // The outermost texels are nearly transparent, rising monotonically.
        assert!(p[0] < 10, "{}", p[0]);
        assert!(p[..32].windows(2).all(|w| w[0] <= w[1]));
        // Halfway through the fringe (|d| = 1 px, u = 1/6, texel 10.2): half opaque.
        let half = (p[10] as f32 + p[11] as f32) / 2.0;
        assert!((half - 127.5).abs() < 6.0, "{half}");
    }

    #[test]
    fn a_straight_line_is_two_triangles_at_the_right_distance() {
        let points = [pos2(10.0, 20.0), pos2(30.0, 20.0), pos2(50.0, 20.0)];
        let mesh = strip_mesh(&points, 1.5, 1.0, Color32::RED, TextureId::Managed(7)).unwrap();
        assert_eq!(
            mesh.indices.len(),
            2 * 2 * 3,
            "two segments, two triangles each"
        );
        assert_eq!(mesh.vertices.len(), 6);
        // Half the width plus half a pixel: 0.75 + 0.5.
        for v in &mesh.vertices {
            assert!(((v.pos.y - 20.0).abs() - 1.25).abs() < 1e-5, "{:?}", v.pos);
            assert_eq!(v.color, Color32::RED);
        }
        assert_eq!(mesh.texture_id, TextureId::Managed(7));
        // At 2 pixels per point the fringe is half a point.
        let mesh = strip_mesh(&points, 1.5, 2.0, Color32::RED, TextureId::Managed(7)).unwrap();
        assert!(((mesh.vertices[0].pos.y - 20.0).abs() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn joins_keep_the_strip_edges_parallel_to_each_segment() {
        // A zigzag with gentle and sharp corners.
        let points: Vec<Pos2> = (0..12)
            .map(|i| {
                let x = i as f32 * 4.0;
                pos2(
                    x,
                    if i % 2 == 0 {
                        0.0
                    } else {
                        1.0 + i as f32 * 1.5
                    },
                )
            })
            .collect();
        let path = path_normals(&points);
        assert!(path.len() > points.len(), "sharp corners add a point");
        let half = 2.0;
        let mesh = strip_mesh(
            &points,
            2.0 * half - 1.0,
            1.0,
            Color32::WHITE,
            TextureId::default(),
        )
        .unwrap();
        // The two path points bounding each segment (the last one at its
        // start, the first at its end) have both vertices `half` from the
        // line through the segment: the strip edges are parallel to it.
        for seg in points.windows(2) {
            let a = path.iter().rposition(|(p, _)| *p == seg[0]).unwrap();
            let b = path.iter().position(|(p, _)| *p == seg[1]).unwrap();
            assert_eq!(b, a + 1);
            for idx in [a, b] {
                for side in 0..2 {
                    let v = mesh.vertices[2 * idx + side].pos;
                    let d = distance_to_line(v, seg[0], seg[1]);
                    assert!(
                        (d - half).abs() < 1e-3,
                        "segment {seg:?}, vertex {v:?}: {d}"
                    );
                }
            }
        }
    }

    #[test]
    fn degenerate_paths_draw_nothing() {
        let p = pos2(1.0, 2.0);
        assert!(strip_mesh(&[], 1.0, 1.0, Color32::WHITE, TextureId::default()).is_none());
        assert!(strip_mesh(&[p, p, p], 1.0, 1.0, Color32::WHITE, TextureId::default()).is_none());
        let nan = pos2(f32::NAN, 0.0);
        let path = path_normals(&[p, nan, p + vec2(1.0, 0.0)]);
        assert_eq!(path.len(), 2);
    }
}
