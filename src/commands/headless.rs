//! The headless GPU set-up `render` and `record` share: opening an adapter
//! with a clear message, the MSAA sample count, PNG bytes of a frame.

use anyhow::{Context, Result};
use compliance_render::Gpu;

/// Opens the headless GPU with a clear message when there is none.
pub fn open_gpu() -> Result<Gpu> {
    let gpu = Gpu::headless().context("no GPU adapter for headless rendering")?;
    log::info!("adapter: {}", gpu.describe());
    Ok(gpu)
}

/// MSAA samples: the adapter's recommendation, or `COMPLIANCE_MSAA` (1 or 4),
/// as in the desktop app ([`Gpu::sample_count_from_env`]).
pub fn sample_count(gpu: &Gpu) -> u32 {
    gpu.sample_count_from_env()
}

/// Encodes an RGBA image as PNG bytes (default compression: a file to keep).
pub fn png_bytes(image: &image::RgbaImage) -> Result<Vec<u8>> {
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut out, image::ImageFormat::Png)
        .context("PNG encoding failed")?;
    Ok(out.into_inner())
}
