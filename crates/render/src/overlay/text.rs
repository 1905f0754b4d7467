//! Text: DejaVu Sans rasterised by ab_glyph into a single-channel glyph
//! atlas, and laid out into screen-space quads.

use std::collections::HashMap;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};

use crate::RenderError;

/// The embedded font (DejaVu Sans, see assets/fonts/DejaVu-LICENSE.txt).
pub const FONT_TTF: &[u8] = include_bytes!("../../../../assets/fonts/DejaVuSans.ttf");

/// Characters beyond printable ASCII that labels use.
const EXTRA_CHARS: &str = "°±·–—…µ²³×";
/// Atlas width (px); a multiple of 256 so uploads need no row padding.
const ATLAS_WIDTH: u32 = 512;
/// Empty pixels around each glyph, so filtering never bleeds.
const PADDING: u32 = 1;

/// Text pixel size for an image `height_px` tall.
pub fn text_size_px(height_px: u32) -> f32 {
    (height_px as f32 / 27.0).clamp(12.0, 30.0).round()
}

/// Where one glyph's bitmap lies in the atlas and how it sits on the line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlyphInfo {
    /// Top-left of the bitmap in the atlas (px).
    pub atlas_px: [u32; 2],
    /// Bitmap size (px); zero for blanks.
    pub size_px: [u32; 2],
    /// Bitmap top-left relative to the pen on the baseline (px, y down).
    pub offset_px: [f32; 2],
    /// Pen advance (px).
    pub advance_px: f32,
}

/// One textured quad of laid-out text, in pixels (origin top-left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlyphQuad {
    /// Top-left corner on screen (px).
    pub min_px: [f32; 2],
    /// Bottom-right corner on screen (px).
    pub max_px: [f32; 2],
    /// Top-left in the atlas, normalised.
    pub uv_min: [f32; 2],
    /// Bottom-right in the atlas, normalised.
    pub uv_max: [f32; 2],
}

/// Glyph bitmaps of one pixel size, packed row by row.
#[derive(Debug, Clone)]
pub struct GlyphAtlas {
    /// Pixel height the glyphs were rasterised at.
    pub size_px: f32,
    /// Atlas width (px).
    pub width: u32,
    /// Atlas height (px).
    pub height: u32,
    /// Coverage, one byte per pixel, row-major.
    pub pixels: Vec<u8>,
    /// Baseline below the top of a line (px).
    pub ascent_px: f32,
    /// Distance between baselines (px).
    pub line_height_px: f32,
    glyphs: HashMap<char, GlyphInfo>,
    kerning: HashMap<(char, char), f32>,
}

impl GlyphAtlas {
    /// Rasterises printable ASCII and a few symbols at `size_px`.
    pub fn new(size_px: f32) -> Result<Self, RenderError> {
        let font =
            FontRef::try_from_slice(FONT_TTF).map_err(|e| RenderError::Font(e.to_string()))?;
        let size_px = size_px.clamp(6.0, 96.0);
        let scaled = font.as_scaled(PxScale::from(size_px));
        let chars: Vec<char> = (' '..='~').chain(EXTRA_CHARS.chars()).collect();

        let mut glyphs = HashMap::new();
        let mut bitmaps: Vec<(char, u32, u32, Vec<u8>)> = Vec::new();
        for &c in &chars {
            let id = scaled.glyph_id(c);
            let glyph = id.with_scale_and_position(scaled.scale(), ab_glyph::point(0.0, 0.0));
            let mut info = GlyphInfo {
                atlas_px: [0, 0],
                size_px: [0, 0],
                offset_px: [0.0, 0.0],
                advance_px: scaled.h_advance(id),
            };
            if let Some(outlined) = font.outline_glyph(glyph) {
                let b = outlined.px_bounds();
                let (w, h) = (b.width() as u32, b.height() as u32);
                let mut bitmap = vec![0u8; (w * h) as usize];
                outlined.draw(|x, y, cov| {
                    if let Some(p) = bitmap.get_mut((y * w + x) as usize) {
                        *p = (cov.clamp(0.0, 1.0) * 255.0).round() as u8;
                    }
                });
                info.size_px = [w, h];
                info.offset_px = [b.min.x, b.min.y];
                bitmaps.push((c, w, h, bitmap));
            }
            glyphs.insert(c, info);
        }

        // Shelf packing in character order.
        let (mut x, mut y, mut shelf) = (PADDING, PADDING, 0u32);
        let mut placed = Vec::with_capacity(bitmaps.len());
        for (c, w, h, bitmap) in bitmaps {
            if x + w + PADDING > ATLAS_WIDTH {
                x = PADDING;
                y += shelf + PADDING;
                shelf = 0;
            }
            placed.push((c, x, y, w, h, bitmap));
            if let Some(info) = glyphs.get_mut(&c) {
                info.atlas_px = [x, y];
            }
            x += w + PADDING;
            shelf = shelf.max(h);
        }
        let height = (y + shelf + PADDING).next_power_of_two().max(16);
        let mut pixels = vec![0u8; (ATLAS_WIDTH * height) as usize];
        for (_, x0, y0, w, h, bitmap) in placed {
            for row in 0..h {
                let dst = ((y0 + row) * ATLAS_WIDTH + x0) as usize;
                let src = (row * w) as usize;
                pixels[dst..dst + w as usize].copy_from_slice(&bitmap[src..src + w as usize]);
            }
        }

        let mut kerning = HashMap::new();
        for &a in &chars {
            for &b in &chars {
                let k = scaled.kern(scaled.glyph_id(a), scaled.glyph_id(b));
                if k != 0.0 {
                    kerning.insert((a, b), k);
                }
            }
        }
        Ok(Self {
            size_px,
            width: ATLAS_WIDTH,
            height,
            pixels,
            ascent_px: scaled.ascent(),
            line_height_px: scaled.height() + scaled.line_gap(),
            glyphs,
            kerning,
        })
    }

    /// The glyph of `c`, or of '?' for characters not in the atlas.
    pub fn glyph(&self, c: char) -> Option<&GlyphInfo> {
        self.glyphs.get(&c).or_else(|| self.glyphs.get(&'?'))
    }

    /// Width of `text` on one line (px).
    pub fn measure(&self, text: &str) -> f32 {
        let mut width = 0.0;
        let mut prev = None;
        for c in text.chars() {
            if let Some(g) = self.glyph(c) {
                width += g.advance_px
                    + prev
                        .and_then(|p| self.kerning.get(&(p, c)))
                        .copied()
                        .unwrap_or(0.0);
            }
            prev = Some(c);
        }
        width
    }

    /// Lays `text` out on one line whose top-left is `top_left_px`; glyphs snap
    /// to whole pixels so they stay crisp. Returns the quads and the line width.
    pub fn layout(&self, text: &str, top_left_px: [f32; 2]) -> (Vec<GlyphQuad>, f32) {
        let baseline = (top_left_px[1] + self.ascent_px).round();
        let mut pen = top_left_px[0];
        let mut prev = None;
        let mut quads = Vec::with_capacity(text.len());
        let (aw, ah) = (self.width as f32, self.height as f32);
        for c in text.chars() {
            let Some(g) = self.glyph(c) else { continue };
            pen += prev
                .and_then(|p| self.kerning.get(&(p, c)))
                .copied()
                .unwrap_or(0.0);
            if g.size_px[0] > 0 {
                let x0 = (pen + g.offset_px[0]).round();
                let y0 = baseline + g.offset_px[1].round();
                let [w, h] = g.size_px.map(|v| v as f32);
                let [u, v] = g.atlas_px.map(|v| v as f32);
                quads.push(GlyphQuad {
                    min_px: [x0, y0],
                    max_px: [x0 + w, y0 + h],
                    uv_min: [u / aw, v / ah],
                    uv_max: [(u + w) / aw, (v + h) / ah],
                });
            }
            pen += g.advance_px;
            prev = Some(c);
        }
        (quads, pen - top_left_px[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atlas_holds_every_printable_ascii_glyph() {
        let atlas = GlyphAtlas::new(16.0).expect("font loads");
        assert_eq!(atlas.width % 256, 0);
        for c in '!'..='~' {
            let g = atlas.glyph(c).expect("glyph");
            assert!(g.size_px[0] > 0 && g.size_px[1] > 0, "{c:?} has no bitmap");
            let [x, y] = g.atlas_px;
            assert!(x + g.size_px[0] <= atlas.width && y + g.size_px[1] <= atlas.height);
        }
        assert!(atlas.pixels.contains(&255), "no fully covered pixel");
        assert!(atlas.glyph('°').is_some_and(|g| g.size_px[0] > 0));
    }

    #[test]
    fn layout_advances_and_measures_consistently() {
        let atlas = GlyphAtlas::new(14.0).expect("font loads");
        let text = "K_z [N/mm] 1.50";
        let (quads, width) = atlas.layout(text, [10.0, 20.0]);
        assert_eq!(quads.len(), text.chars().filter(|c| *c != ' ').count());
        assert!((width - atlas.measure(text)).abs() < 1e-3);
        assert!(width > 60.0 && width < 140.0, "{width}");
        for q in &quads {
            assert!(q.min_px[1] >= 20.0 - 1.0 && q.max_px[1] <= 20.0 + atlas.line_height_px + 1.0);
        }
        assert!(quads.windows(2).all(|w| w[1].min_px[0] >= w[0].min_px[0]));
    }
}
