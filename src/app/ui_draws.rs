//! What the lean egui painter draws, planned on the CPU: egui's meshes cut
//! into draws of one kind each (solid fills, textured triangles, copies of a
//! native texture shown pixel for pixel), in egui's order.

use egui::{Color32, TextureId};

/// Solid triangles covering at least this many pixels in a row are drawn
/// without sampling; smaller runs stay in the textured draw around them
/// (where they come out the same), so text does not splinter into many draws.
pub const SOLID_RUN_MIN_AREA_PX: f32 = 2048.0;

/// How one draw of the frame is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DrawKind {
    /// Vertex colour only.
    Solid,
    /// Vertex colour times the texture.
    Textured(TextureId),
    /// A native texture shown at its own size: copied from `src_origin` to
    /// `dst_origin` (pixels, `size` already clipped), or drawn as `Textured`
    /// where the target cannot be copied into.
    Blit {
        /// The native texture.
        texture: TextureId,
        /// Where in the texture the copy starts (px).
        src_origin: [u32; 2],
        /// Where in the target it lands (px).
        dst_origin: [u32; 2],
        /// Size of the copy (px).
        size: [u32; 2],
    },
}

/// One draw: an index range and its scissor rectangle (pixels: x, y, w, h).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Draw {
    /// See [`Draw`].
    pub kind: DrawKind,
    /// See [`Draw`].
    pub first_index: u32,
    /// See [`Draw`].
    pub index_count: u32,
    /// See [`Draw`].
    pub base_vertex: i32,
    /// See [`Draw`].
    pub scissor: [u32; 4],
}

/// The clip rectangle in pixels (x, y, w, h) inside a `size_px` target, or
/// `None` when nothing of it is inside.
pub fn scissor_px(clip: egui::Rect, size_px: [u32; 2], ppp: f32) -> Option<[u32; 4]> {
    let px = |v: f32, max: u32| ((v * ppp).round().max(0.0) as u32).min(max);
    let (x0, y0) = (px(clip.min.x, size_px[0]), px(clip.min.y, size_px[1]));
    let x1 = px(clip.max.x, size_px[0]).max(x0);
    let y1 = px(clip.max.y, size_px[1]).max(y0);
    (x1 > x0 && y1 > y0).then_some([x0, y0, x1 - x0, y1 - y0])
}

/// A blit for `mesh` when it is one white, axis-aligned quad showing a whole
/// `texture_px` texture at its own size on whole pixels; clipped to `scissor`.
pub fn plan_blit(
    mesh: &egui::Mesh,
    texture_px: [u32; 2],
    scissor: [u32; 4],
    ppp: f32,
) -> Option<DrawKind> {
    if mesh.vertices.len() != 4 || mesh.indices.len() != 6 {
        return None;
    }
    let rect = egui::Rect::from_points(&mesh.vertices.iter().map(|v| v.pos).collect::<Vec<_>>());
    for v in &mesh.vertices {
        let u_expected = if v.pos.x == rect.min.x { 0.0 } else { 1.0 };
        let v_expected = if v.pos.y == rect.min.y { 0.0 } else { 1.0 };
        let on_corner = (v.pos.x == rect.min.x || v.pos.x == rect.max.x)
            && (v.pos.y == rect.min.y || v.pos.y == rect.max.y);
        if v.color != Color32::WHITE || !on_corner || v.uv.x != u_expected || v.uv.y != v_expected {
            return None;
        }
    }
    let min = rect.min * ppp;
    let size = rect.size() * ppp;
    let whole = |x: f32| (x - x.round()).abs() < 1e-3;
    if !whole(min.x) || !whole(min.y) || min.x < 0.0 || min.y < 0.0 {
        return None;
    }
    if size.x.round() as u32 != texture_px[0] || size.y.round() as u32 != texture_px[1] {
        return None;
    }
    let dst = [min.x.round() as u32, min.y.round() as u32];
    let [sx, sy, sw, sh] = scissor;
    let x0 = dst[0].max(sx);
    let y0 = dst[1].max(sy);
    let x1 = (dst[0] + texture_px[0]).min(sx + sw);
    let y1 = (dst[1] + texture_px[1]).min(sy + sh);
    if x1 <= x0 || y1 <= y0 {
        return None;
    }
    Some(DrawKind::Blit {
        texture: mesh.texture_id,
        src_origin: [x0 - dst[0], y0 - dst[1]],
        dst_origin: [x0, y0],
        size: [x1 - x0, y1 - y0],
    })
}

/// Splits a font-atlas mesh into runs of triangles: `(solid, first index,
/// index count)`, in order. A run is solid when all its triangles sample
/// only the white texel and together cover at least
/// [`SOLID_RUN_MIN_AREA_PX`]; everything else is textured.
pub fn solid_runs(mesh: &egui::Mesh, ppp: f32) -> Vec<(bool, u32, u32)> {
    let white = egui::epaint::WHITE_UV;
    let mut segments: Vec<(bool, u32, u32, f32)> = Vec::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let v = [tri[0], tri[1], tri[2]].map(|i| mesh.vertices[i as usize]);
        let solid = v.iter().all(|v| v.uv == white);
        let area = 0.5
            * ((v[1].pos - v[0].pos).x * (v[2].pos - v[0].pos).y
                - (v[1].pos - v[0].pos).y * (v[2].pos - v[0].pos).x)
                .abs()
            * ppp
            * ppp;
        let start = 3 * t as u32;
        match segments.last_mut() {
            Some((s, _, count, a)) if *s == solid => {
                *count += 3;
                *a += area;
            }
            _ => segments.push((solid, start, 3, area)),
        }
    }
    let mut runs: Vec<(bool, u32, u32)> = Vec::new();
    for (solid, start, count, area) in segments {
        let solid = solid && area >= SOLID_RUN_MIN_AREA_PX;
        match runs.last_mut() {
            Some((s, _, c)) if *s == solid => *c += count,
            _ => runs.push((solid, start, count)),
        }
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{Pos2, Rect, pos2, vec2};

    fn font_mesh() -> egui::Mesh {
        let mut mesh = egui::Mesh::default();
        // A large solid panel, a small solid tick, a glyph, another panel.
        mesh.add_colored_rect(
            Rect::from_min_size(pos2(0.0, 0.0), vec2(200.0, 100.0)),
            Color32::GRAY,
        );
        mesh.add_rect_with_uv(
            Rect::from_min_size(pos2(5.0, 5.0), vec2(8.0, 12.0)),
            Rect::from_min_max(pos2(0.1, 0.1), pos2(0.2, 0.2)),
            Color32::WHITE,
        );
        mesh.add_colored_rect(
            Rect::from_min_size(pos2(20.0, 5.0), vec2(2.0, 2.0)),
            Color32::RED,
        );
        mesh.add_rect_with_uv(
            Rect::from_min_size(pos2(30.0, 5.0), vec2(8.0, 12.0)),
            Rect::from_min_max(pos2(0.3, 0.1), pos2(0.4, 0.2)),
            Color32::WHITE,
        );
        mesh.add_colored_rect(
            Rect::from_min_size(pos2(0.0, 200.0), vec2(300.0, 100.0)),
            Color32::BLUE,
        );
        mesh
    }

    #[test]
    fn solid_runs_keep_order_and_cover_every_index_once() {
        let mesh = font_mesh();
        let runs = solid_runs(&mesh, 1.0);
        // panel | glyph + tiny tick + glyph | panel
        assert_eq!(runs, vec![(true, 0, 6), (false, 6, 18), (true, 24, 6)]);
        let total: u32 = runs.iter().map(|r| r.2).sum();
        assert_eq!(total as usize, mesh.indices.len());
    }

    #[test]
    fn small_solid_fills_stay_textured() {
        let mut mesh = egui::Mesh::default();
        mesh.add_colored_rect(
            Rect::from_min_size(Pos2::ZERO, vec2(40.0, 40.0)),
            Color32::GRAY,
        );
        assert_eq!(solid_runs(&mesh, 1.0), vec![(false, 0, 6)]);
        // At 2 pixels per point the same fill covers 6400 px: solid.
        assert_eq!(solid_runs(&mesh, 2.0), vec![(true, 0, 6)]);
    }

    fn image_mesh(rect: Rect, id: TextureId) -> egui::Mesh {
        let mut mesh = egui::Mesh::with_texture(id);
        mesh.add_rect_with_uv(
            rect,
            Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)),
            Color32::WHITE,
        );
        mesh
    }

    #[test]
    fn a_pixel_exact_image_becomes_a_clipped_copy() {
        let id = TextureId::User(3);
        let mesh = image_mesh(
            Rect::from_min_size(pos2(100.0, 50.0), vec2(400.0, 300.0)),
            id,
        );
        let kind = plan_blit(&mesh, [400, 300], [0, 0, 1280, 720], 1.0);
        assert_eq!(
            kind,
            Some(DrawKind::Blit {
                texture: id,
                src_origin: [0, 0],
                dst_origin: [100, 50],
                size: [400, 300]
            })
        );
        // Clipped on the left and bottom.
        let kind = plan_blit(&mesh, [400, 300], [150, 0, 1000, 300], 1.0);
        assert_eq!(
            kind,
            Some(DrawKind::Blit {
                texture: id,
                src_origin: [50, 0],
                dst_origin: [150, 50],
                size: [350, 250]
            })
        );
        // At 2 pixels per point the texture must be twice the size.
        assert!(plan_blit(&mesh, [400, 300], [0, 0, 2560, 1440], 2.0).is_none());
        assert!(plan_blit(&mesh, [800, 600], [0, 0, 2560, 1440], 2.0).is_some());
    }

    #[test]
    fn scaled_tinted_or_fractional_images_are_sampled() {
        let id = TextureId::User(3);
        let rect = Rect::from_min_size(pos2(100.0, 50.0), vec2(400.0, 300.0));
        // Shown larger than the texture (3D resolution below 1).
        assert!(plan_blit(&image_mesh(rect, id), [200, 150], [0, 0, 1280, 720], 1.0).is_none());
        // Tinted.
        let mut tinted = image_mesh(rect, id);
        tinted
            .vertices
            .iter_mut()
            .for_each(|v| v.color = Color32::GRAY);
        assert!(plan_blit(&tinted, [400, 300], [0, 0, 1280, 720], 1.0).is_none());
        // Half a pixel off the grid.
        let off = image_mesh(rect.translate(vec2(0.5, 0.0)), id);
        assert!(plan_blit(&off, [400, 300], [0, 0, 1280, 720], 1.0).is_none());
        // A sub-rectangle of the texture.
        let mut part = egui::Mesh::with_texture(id);
        part.add_rect_with_uv(
            rect,
            Rect::from_min_max(pos2(0.0, 0.0), pos2(0.5, 1.0)),
            Color32::WHITE,
        );
        assert!(plan_blit(&part, [400, 300], [0, 0, 1280, 720], 1.0).is_none());
        // Entirely clipped away.
        assert!(plan_blit(&image_mesh(rect, id), [400, 300], [600, 0, 100, 100], 1.0).is_none());
    }

    #[test]
    fn scissor_is_clamped_to_the_target() {
        let r = Rect::from_min_max(pos2(-10.0, 5.0), pos2(2000.0, 10.0));
        assert_eq!(scissor_px(r, [1280, 720], 1.0), Some([0, 5, 1280, 5]));
        assert_eq!(
            scissor_px(
                Rect::from_min_max(pos2(5.0, 5.0), pos2(5.0, 9.0)),
                [100, 100],
                1.0
            ),
            None
        );
    }
}
