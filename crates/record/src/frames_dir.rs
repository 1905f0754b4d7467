//! [`FramesDir`]: a folder that also receives every frame of a recording as
//! a numbered PNG (`frame_00000.png`, ...), emptied again when the recording
//! fails, so that "nothing written" holds for it too.

use std::path::{Path, PathBuf};

use crate::{RecordError, write_atomic};

/// The folder of a recording's PNG frames.
#[derive(Debug, Clone)]
pub struct FramesDir {
    dir: PathBuf,
    /// Whether [`FramesDir::prepare`] created it (then a failure removes it).
    created: bool,
}

impl FramesDir {
    /// Creates `dir` (and its parents) if needed and checks that files can
    /// be written in it.
    pub fn prepare(dir: &Path) -> Result<Self, RecordError> {
        let created = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|source| RecordError::FramesFolder {
            dir: dir.to_path_buf(),
            source,
        })?;
        tempfile::tempfile_in(dir).map_err(|source| RecordError::FramesNotWritable {
            dir: dir.to_path_buf(),
            source,
        })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            created,
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The file of frame `k`.
    pub fn frame_path(&self, k: u64) -> PathBuf {
        self.dir.join(format!("frame_{k:05}.png"))
    }

    /// Writes frame `k` (atomically; fast compression: these are for looking at).
    pub fn write(&self, k: u64, image: &image::RgbaImage) -> Result<(), RecordError> {
        write_atomic(&self.frame_path(k), &frame_png(image)?)
    }

    /// Removes frames `0..frames` and, when [`Self::prepare`] created the
    /// folder and it is empty now, the folder.
    pub fn remove(&self, frames: u64) {
        for k in 0..frames {
            let _ = std::fs::remove_file(self.frame_path(k));
        }
        if self.created {
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

/// A frame as PNG bytes (fast compression).
fn frame_png(image: &image::RgbaImage) -> Result<Vec<u8>, RecordError> {
    let encode = || -> Result<Vec<u8>, png::EncodingError> {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, image.width(), image.height());
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        enc.set_compression(png::Compression::Fast);
        let mut w = enc.write_header()?;
        w.write_image_data(image.as_raw())?;
        w.finish()?;
        Ok(out)
    };
    encode().map_err(RecordError::FramePng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_written_and_removed_with_the_folder_made_for_them() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("new").join("frames");
        let frames = FramesDir::prepare(&dir).unwrap();
        let image = image::RgbaImage::from_pixel(3, 2, image::Rgba([10, 20, 30, 255]));
        frames.write(0, &image).unwrap();
        frames.write(1, &image).unwrap();
        let back = image::open(frames.frame_path(1)).unwrap().to_rgba8();
        assert_eq!(back, image);
        frames.remove(2);
        assert!(!dir.exists());
        // A folder that was there stays, with its other files.
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("keep.txt"), "x").unwrap();
        let frames = FramesDir::prepare(&dir).unwrap();
        frames.write(0, &image).unwrap();
        frames.remove(1);
        assert!(dir.join("keep.txt").exists() && !frames.frame_path(0).exists());
    }
}
