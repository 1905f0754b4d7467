//! Animated PNG (lossless): the first frame whole, then each frame as the
//! rectangle of pixels that changed (blend "source", dispose "none"), so a
//! fixed camera costs little. `Balanced` deflate: about 20 ms per 640x360
//! frame on the encoder thread (still hidden behind rendering on 2 cores) for
//! files a fifth smaller than `Fast` (10 s at 30 fps: 18 MB against 23 MB).
//! APNG is the lossless choice; GIF or MP4 are the small ones.
//!
//! The frame count in `acTL` must precede the first frame, but a recorder is
//! not told how many frames will come (the app's Stop button ends it), so the
//! header announces the largest count and [`ApngSink::finish`] patches the
//! real one in (and the chunk's CRC).

use std::fs::File;
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};

use crate::EncodeError;
use crate::changed::changed_box;

/// Frame count announced until the real one is known (PNG integers are < 2^31).
const PLACEHOLDER_FRAMES: u32 = (1 << 31) - 1;

/// The APNG encoder of a [`crate::Recorder`].
pub struct ApngSink {
    writer: png::Writer<BufWriter<File>>,
    width: u32,
    previous: Vec<u8>,
    patch: Vec<u8>,
    frames: u64,
}

impl ApngSink {
    /// Starts an APNG in `file` (the recorder's temporary file).
    pub fn new(file: &mut File, width: u32, height: u32, fps: u32) -> Result<Self, EncodeError> {
        let file = file.try_clone().map_err(|source| EncodeError::IoDoing {
            what: "cannot open the temporary file for writing",
            source,
        })?;
        let mut encoder = png::Encoder::new(BufWriter::with_capacity(1 << 16, file), width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        encoder.set_compression(png::Compression::Balanced);
        encoder.set_animated(PLACEHOLDER_FRAMES, 0)?;
        encoder.set_frame_delay(1, fps as u16)?;
        encoder.set_dispose_op(png::DisposeOp::None)?;
        encoder.set_blend_op(png::BlendOp::Source)?;
        let writer = encoder.write_header()?;
        Ok(Self {
            writer,
            width,
            previous: Vec::new(),
            patch: Vec::new(),
            frames: 0,
        })
    }

    /// Adds the next frame (RGBA).
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), EncodeError> {
        let w = &mut self.writer;
        if self.frames == 0 {
            w.write_image_data(rgba)?;
            self.previous = rgba.to_vec();
        } else {
            let width = self.width as usize;
            let (x, y, bw, bh) =
                changed_box::<4>(&self.previous, rgba, width).unwrap_or((0, 0, 1, 1));
            self.patch.clear();
            for row in y..y + bh {
                self.patch
                    .extend_from_slice(&rgba[(row * width + x) * 4..(row * width + x + bw) * 4]);
            }
            w.reset_frame_position()?;
            w.set_frame_dimension(bw as u32, bh as u32)?;
            w.set_frame_position(x as u32, y as u32)?;
            w.write_image_data(&self.patch)?;
            self.previous.copy_from_slice(rgba);
        }
        self.frames += 1;
        Ok(())
    }

    /// Writes the end and the real frame count into `file` (the same file).
    pub fn finish(self, file: &mut File, frames: u64) -> Result<(), EncodeError> {
        if frames != self.frames || frames > PLACEHOLDER_FRAMES as u64 {
            return Err(EncodeError::Other(format!(
                "{frames} frames for an APNG of {}",
                self.frames
            )));
        }
        self.writer.finish()?;
        patch_frame_count(file, frames as u32)?;
        file.sync_all()?;
        Ok(())
    }
}

/// Rewrites the `num_frames` of the `acTL` chunk near the start of `file`.
fn patch_frame_count(file: &mut File, frames: u32) -> Result<(), EncodeError> {
    let mut head = vec![0u8; 4096];
    file.seek(SeekFrom::Start(0))?;
    let n = read_up_to(file, &mut head)?;
    let head = &head[..n];
    let at = head
        .windows(4)
        .position(|w| w == b"acTL")
        .ok_or_else(|| EncodeError::Other("APNG without an acTL chunk".into()))?;
    if at < 4 || at + 4 + 8 + 4 > head.len() || head[at - 4..at] != 8u32.to_be_bytes() {
        return Err(EncodeError::Other("malformed acTL chunk".into()));
    }
    let mut chunk = head[at..at + 12].to_vec(); // type + num_frames + num_plays
    chunk[4..8].copy_from_slice(&frames.to_be_bytes());
    let crc = crc32(&chunk);
    file.seek(SeekFrom::Start(at as u64 + 4))?;
    file.write_all(&chunk[4..8])?;
    file.seek(SeekFrom::Start(at as u64 + 12))?;
    file.write_all(&crc.to_be_bytes())?;
    file.seek(SeekFrom::End(0))?;
    Ok(())
}

fn read_up_to(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match file.read(&mut buf[n..])? {
            0 => break,
            k => n += k,
        }
    }
    Ok(n)
}

/// CRC-32 of PNG chunks (ISO 3309, reflected, polynomial 0xEDB88320).
fn crc32(bytes: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut t = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
                k += 1;
            }
            t[i] = c;
            i += 1;
        }
        t
    };
    !bytes.iter().fold(!0u32, |c, &b| {
        TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_of_iend() {
        assert_eq!(crc32(b"IEND"), 0xAE42_6082);
    }
}
