//! [`Builder`]: collects the HUD's and the map inset's overlay triangles.

use crate::overlay::text::GlyphAtlas;
use crate::pipelines::overlay::{OverlayVertex, QuadMode};

/// Collects overlay triangles (pixels, origin top-left) for one frame.
pub struct Builder<'a> {
    /// The glyphs text is laid out with.
    pub atlas: &'a GlyphAtlas,
    /// The triangles so far, in draw order.
    pub out: Vec<OverlayVertex>,
}

impl Builder<'_> {
    /// A textured or solid quad.
    #[allow(clippy::too_many_arguments)]
    pub fn quad(
        &mut self,
        min: [f32; 2],
        max: [f32; 2],
        uv_min: [f32; 2],
        uv_max: [f32; 2],
        colour: [f32; 4],
        mode: QuadMode,
    ) {
        let v = |x: f32, y: f32, u: f32, w: f32| OverlayVertex {
            pos_px: [x, y],
            uv: [u, w],
            colour,
            mode: mode as u32 as f32,
        };
        let (a, b) = (
            v(min[0], min[1], uv_min[0], uv_min[1]),
            v(max[0], min[1], uv_max[0], uv_min[1]),
        );
        let (c, d) = (
            v(max[0], max[1], uv_max[0], uv_max[1]),
            v(min[0], max[1], uv_min[0], uv_max[1]),
        );
        self.out.extend([a, b, c, a, c, d]);
    }

    /// The colour map upright: the maximum (u = 1) at the top edge.
    pub fn colour_bar(&mut self, min: [f32; 2], max: [f32; 2]) {
        let v = |x: f32, y: f32, u: f32| OverlayVertex {
            pos_px: [x, y],
            uv: [u, 0.5],
            colour: [1.0; 4],
            mode: QuadMode::ColourMap as u32 as f32,
        };
        let (a, b) = (v(min[0], min[1], 1.0), v(max[0], min[1], 1.0));
        let (c, d) = (v(max[0], max[1], 0.0), v(min[0], max[1], 0.0));
        self.out.extend([a, b, c, a, c, d]);
    }

    /// One colour of the map (`t` in 0..1) over a rectangle: the colour bar
    /// of a uniform field, sampled from the same look-up texture.
    pub fn colour_swatch(&mut self, min: [f32; 2], max: [f32; 2], t: f32) {
        let v = |x: f32, y: f32| OverlayVertex {
            pos_px: [x, y],
            uv: [t, 0.5],
            colour: [1.0; 4],
            mode: QuadMode::ColourMap as u32 as f32,
        };
        let (a, b) = (v(min[0], min[1]), v(max[0], min[1]));
        let (c, d) = (v(max[0], max[1]), v(min[0], max[1]));
        self.out.extend([a, b, c, a, c, d]);
    }

    /// A solid rectangle.
    pub fn rect(&mut self, min: [f32; 2], max: [f32; 2], colour: [f32; 4]) {
        self.quad(min, max, [0.0; 2], [0.0; 2], colour, QuadMode::Solid);
    }

    /// Text with a one-pixel dark shadow; returns its width.
    pub fn text(&mut self, text: &str, top_left: [f32; 2], colour: [f32; 4]) -> f32 {
        let (quads, width) = self.atlas.layout(text, top_left);
        let shadow = [0.0, 0.0, 0.0, 0.65 * colour[3]];
        for q in &quads {
            let o = |p: [f32; 2]| [p[0] + 1.0, p[1] + 1.0];
            self.quad(
                o(q.min_px),
                o(q.max_px),
                q.uv_min,
                q.uv_max,
                shadow,
                QuadMode::Text,
            );
        }
        for q in &quads {
            self.quad(
                q.min_px,
                q.max_px,
                q.uv_min,
                q.uv_max,
                colour,
                QuadMode::Text,
            );
        }
        width
    }

    /// Text ending at `right`.
    pub fn text_right(&mut self, text: &str, right: f32, top: f32, colour: [f32; 4]) {
        let w = self.atlas.measure(text);
        self.text(text, [(right - w).round(), top], colour);
    }
}

impl Builder<'_> {
    /// A line from `a` to `b` (px) `width` pixels wide, as one quad.
    pub fn line(&mut self, a: [f32; 2], b: [f32; 2], width: f32, colour: [f32; 4]) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if !(len > 1e-6) {
            return;
        }
        let (nx, ny) = (-dy / len * 0.5 * width, dx / len * 0.5 * width);
        let v = |x: f32, y: f32| OverlayVertex {
            pos_px: [x, y],
            uv: [0.0, 0.0],
            colour,
            mode: QuadMode::Solid as u32 as f32,
        };
        let p = [
            v(a[0] + nx, a[1] + ny),
            v(b[0] + nx, b[1] + ny),
            v(b[0] - nx, b[1] - ny),
            v(a[0] - nx, a[1] - ny),
        ];
        self.out.extend([p[0], p[1], p[2], p[0], p[2], p[3]]);
    }
}
