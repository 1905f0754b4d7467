//! Animated GIF: one global palette, frames stored as the changed rectangle.
//!
//! Choice of quantisation: a single global 255-colour palette, trained once
//! with NeuQuant (the `color_quant` crate, which the `image` crate uses too) on
//! sample frames spread over the recording (or on the first frame), plus one
//! transparent index. Against per-frame NeuQuant palettes this
//!
//! * keeps colours steady from frame to frame (no palette flicker on the
//!   smooth stiffness colour map and background gradient),
//! * makes "unchanged pixel" well defined, so each frame after the first
//!   stores only the bounding box of the pixels that changed, with unchanged
//!   pixels inside it transparent (long LZW runs): the camera is fixed, so
//!   most of the picture is static and a 10-20 s recording stays well under
//!   3 MB at 640x360,
//! * is cheap per frame: pixels map through a lazily filled 6-bit-per-channel
//!   lookup table (a few ms per 640x360 frame) instead of a NeuQuant training
//!   (tens of ms) per frame.
//!
//! There is no dithering: error diffusion would change pixels all over the
//! picture every frame (defeating the changed-rectangle storage), and the
//! 255 trained colours already render the colour map without visible bands at
//! this size. Everything is deterministic: the same frames give the same bytes.

use std::borrow::Cow;
use std::fs::File;
use std::io::{BufWriter, Write};

use crate::EncodeError;
use crate::changed::changed_box;

/// Palette index of "unchanged" pixels.
const TRANSPARENT: u8 = 255;
/// Colours trained by NeuQuant (all indices but the transparent one).
const COLOURS: usize = 255;
/// NeuQuant sampling factor (1 = every pixel, best; 30 = fastest).
const SAMPLE_FACTOR: i32 = 3;
/// Bits per channel of the colour lookup table.
const LUT_BITS: u32 = 6;
/// At most this many pixels are used to train the palette.
const TRAIN_PIXELS: usize = 1 << 20;

/// A trained palette and its colour lookup table.
struct Palette {
    /// RGB of the 256 entries (the last, transparent, is black).
    rgb: Vec<u8>,
    /// Index per quantised colour; [`TRANSPARENT`] = not computed yet.
    lut: Vec<u8>,
}

impl Palette {
    /// Trains on `frames` (RGBA; alpha ignored).
    fn train(frames: &[&[u8]]) -> Self {
        let total: usize = frames.iter().map(|f| f.len() / 4).sum();
        let stride = total.div_ceil(TRAIN_PIXELS).max(1);
        let mut pixels = Vec::with_capacity(4 * total / stride + 4);
        for f in frames {
            for p in f.chunks_exact(4).step_by(stride) {
                pixels.extend_from_slice(&[p[0], p[1], p[2], 255]);
            }
        }
        let nq = color_quant::NeuQuant::new(SAMPLE_FACTOR, COLOURS, &pixels);
        let mut rgb = nq.color_map_rgb();
        rgb.resize(256 * 3, 0);
        Self {
            rgb,
            lut: vec![TRANSPARENT; 1 << (3 * LUT_BITS)],
        }
    }

    /// The nearest palette index of an RGB colour (through the lookup table).
    #[inline]
    fn index(&mut self, r: u8, g: u8, b: u8) -> u8 {
        let shift = 8 - LUT_BITS;
        let key = ((r as usize >> shift) << (2 * LUT_BITS))
            | ((g as usize >> shift) << LUT_BITS)
            | (b as usize >> shift);
        let cached = self.lut[key];
        if cached != TRANSPARENT {
            return cached;
        }
        // The centre of the lookup cell, so the table is a pure function of
        // the palette (not of which pixel hit the cell first).
        let half = 1i32 << (shift - 1);
        let centre = |v: u8| ((v as i32 >> shift) << shift) + half;
        let (r, g, b) = (centre(r), centre(g), centre(b));
        let mut best = (i32::MAX, 0u8);
        for (i, c) in self.rgb.chunks_exact(3).take(COLOURS).enumerate() {
            let (dr, dg, db) = (c[0] as i32 - r, c[1] as i32 - g, c[2] as i32 - b);
            // Weighted roughly by the eye's sensitivity (green > red > blue).
            let d = 3 * dr * dr + 4 * dg * dg + 2 * db * db;
            if d < best.0 {
                best = (d, i as u8);
            }
        }
        self.lut[key] = best.1;
        best.1
    }

    fn map(&mut self, rgba: &[u8], out: &mut Vec<u8>) {
        out.clear();
        out.extend(rgba.chunks_exact(4).map(|p| self.index(p[0], p[1], p[2])));
    }
}

/// The GIF encoder of a [`crate::Recorder`].
pub struct GifSink {
    /// Until the palette is known (the GIF header holds it).
    writer: Option<BufWriter<File>>,
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    palette: Option<Palette>,
    width: u32,
    height: u32,
    fps: u32,
    /// Palette indices currently shown (the canvas).
    shown: Vec<u8>,
    current: Vec<u8>,
    patch: Vec<u8>,
}

/// Display time of frame `k` in 1/100 s, so that frame `k` starts at
/// `round(100 k / fps)` and the total stays exact (30 fps: 3, 3, 4, 3, 3, 4 ...).
pub fn delay_cs(k: u64, fps: u32) -> u16 {
    let start = |k: u64| (200 * k + fps as u64) / (2 * fps as u64);
    (start(k + 1) - start(k)).min(u16::MAX as u64) as u16
}

impl GifSink {
    /// Starts a GIF in `file` (the recorder's temporary file).
    pub fn new(file: &mut File, width: u32, height: u32, fps: u32) -> Result<Self, EncodeError> {
        let file = file.try_clone().map_err(|source| EncodeError::IoDoing {
            what: "cannot open the temporary file for writing",
            source,
        })?;
        if fps > 50 {
            log::warn!(
                "GIF frame times are whole 1/100 s and browsers slow frames under 2/100 s down: {fps} fps may play slower"
            );
        }
        Ok(Self {
            writer: Some(BufWriter::with_capacity(1 << 16, file)),
            encoder: None,
            palette: None,
            width,
            height,
            fps,
            shown: Vec::new(),
            current: Vec::new(),
            patch: Vec::new(),
        })
    }

    /// Trains the palette on `frames` (RGBA, any sizes) instead of on the
    /// first frame; only before the first frame.
    pub fn train_palette(&mut self, frames: &[&[u8]]) {
        if self.encoder.is_none() && !frames.is_empty() {
            self.palette = Some(Palette::train(frames));
        }
    }

    /// Adds frame `index` (RGBA).
    pub fn push(&mut self, rgba: &[u8], index: u64) -> Result<(), EncodeError> {
        let palette = self.palette.get_or_insert_with(|| Palette::train(&[rgba]));
        palette.map(rgba, &mut self.current);
        let (w, h) = (self.width as usize, self.height as usize);
        let delay = delay_cs(index, self.fps);
        let frame = if self.encoder.is_none() {
            let writer = self
                .writer
                .take()
                .ok_or_else(|| EncodeError::Other("GIF writer already used".into()))?;
            let mut encoder = gif::Encoder::new(writer, w as u16, h as u16, &palette.rgb)?;
            encoder.set_repeat(gif::Repeat::Infinite)?;
            self.encoder = Some(encoder);
            gif::Frame {
                delay,
                width: w as u16,
                height: h as u16,
                buffer: Cow::Borrowed(&self.current),
                ..Default::default()
            }
        } else {
            // Only the changed rectangle; unchanged pixels in it transparent.
            let (x, y, bw, bh) =
                changed_box::<1>(&self.shown, &self.current, w).unwrap_or((0, 0, 1, 1));
            self.patch.clear();
            for row in y..y + bh {
                let (cur, old) = (
                    &self.current[row * w + x..row * w + x + bw],
                    &self.shown[row * w + x..row * w + x + bw],
                );
                self.patch.extend(
                    cur.iter()
                        .zip(old)
                        .map(|(&c, &o)| if c == o { TRANSPARENT } else { c }),
                );
            }
            gif::Frame {
                delay,
                dispose: gif::DisposalMethod::Keep,
                transparent: Some(TRANSPARENT),
                left: x as u16,
                top: y as u16,
                width: bw as u16,
                height: bh as u16,
                buffer: Cow::Borrowed(&self.patch),
                ..Default::default()
            }
        };
        self.encoder
            .as_mut()
            .ok_or_else(|| EncodeError::Other("GIF encoder missing".into()))?
            .write_frame(&frame)?;
        std::mem::swap(&mut self.shown, &mut self.current);
        Ok(())
    }

    /// Writes the trailer and syncs the file.
    pub fn finish(mut self) -> Result<(), EncodeError> {
        let encoder = self
            .encoder
            .take()
            .ok_or_else(|| EncodeError::Other("no frames".into()))?;
        let mut writer = encoder.into_inner()?;
        writer.flush()?;
        writer
            .into_inner()
            .map_err(|e| e.into_error())?
            .sync_all()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delays_add_up_to_real_time() {
        for fps in [1, 5, 10, 15, 24, 30, 60, 120] {
            let total: u64 = (0..fps as u64 * 7).map(|k| delay_cs(k, fps) as u64).sum();
            assert_eq!(total, 700, "{fps} fps");
        }
        assert_eq!(
            (0..6).map(|k| delay_cs(k, 30)).collect::<Vec<_>>(),
            [3, 4, 3, 3, 4, 3]
        );
    }

    #[test]
    fn palette_maps_trained_colours_exactly_enough() {
        let mut frame = Vec::new();
        for i in 0..64 * 64 {
            let c = [(i % 64 * 4) as u8, (i / 64 * 4) as u8, 128, 255];
            frame.extend_from_slice(&c);
        }
        let mut p = Palette::train(&[&frame]);
        let mut out = Vec::new();
        p.map(&frame, &mut out);
        assert!(out.iter().all(|&i| i != TRANSPARENT));
        let err: f64 = frame
            .chunks_exact(4)
            .zip(&out)
            .map(|(px, &i)| {
                (0..3)
                    .map(|c| (px[c] as f64 - p.rgb[3 * i as usize + c] as f64).abs())
                    .sum::<f64>()
            })
            .sum::<f64>()
            / (64.0 * 64.0 * 3.0);
        assert!(err < 8.0, "mean error {err}");
    }
}
