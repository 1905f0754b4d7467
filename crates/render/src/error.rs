//! [`RenderError`]: everything that can go wrong between a snapshot and pixels.

/// An error from setting up the GPU or drawing a frame.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter at all was found (no GPU driver and no software rasteriser).
    #[error(
        "no GPU adapter found (backends {backends}); on Debian/Ubuntu install the \
         software Vulkan driver with `apt-get install mesa-vulkan-drivers libvulkan1`, \
         or set WGPU_BACKEND to a backend this machine has"
    )]
    NoAdapter {
        /// The backends that were searched, as wgpu names them.
        backends: String,
    },
    /// `WGPU_ADAPTER_NAME` was set but no adapter name contains it.
    #[error("WGPU_ADAPTER_NAME={wanted:?} matches none of the adapters found: {available}")]
    AdapterNotFound {
        /// The requested substring.
        wanted: String,
        /// The adapters that exist, comma separated.
        available: String,
    },
    /// The adapter refused to create a device.
    #[error("adapter {adapter:?} could not create a device: {source}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// What wgpu said.
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// A width or height of zero.
    #[error("cannot render a {width}x{height} image: both sides must be at least 1 pixel")]
    ZeroSize {
        /// Requested width (px).
        width: u32,
        /// Requested height (px).
        height: u32,
    },
    /// A side longer than the device allows.
    #[error(
        "cannot render a {width}x{height} image: this device allows at most {max} pixels per side"
    )]
    TooLarge {
        /// Requested width (px).
        width: u32,
        /// Requested height (px).
        height: u32,
        /// The device's `max_texture_dimension_2d`.
        max: u32,
    },
    /// The frame's read-back buffer would exceed the device's buffer limit.
    #[error(
        "cannot render a {width}x{height} image: reading it back needs {bytes} bytes, this device allows {max_bytes} per buffer"
    )]
    TooManyBytes {
        /// Requested width (px).
        width: u32,
        /// Requested height (px).
        height: u32,
        /// Bytes the read-back needs.
        bytes: u64,
        /// The device's `max_buffer_size`.
        max_bytes: u64,
    },
    /// MSAA sample count other than 1 or 4.
    #[error("unsupported MSAA sample count {0}: use 1 or 4")]
    UnsupportedSampleCount(u32),
    /// Frames of this format cannot be read back as RGBA8.
    #[error("cannot read back {0:?} frames: render with an 8-bit RGBA or BGRA format")]
    UnsupportedFormat(wgpu::TextureFormat),
    /// Reading the rendered image back failed.
    #[error("reading the frame back from the GPU failed: {0}")]
    Readback(String),
    /// The embedded font could not be parsed (a build problem, not a user one).
    #[error("the embedded font could not be loaded: {0}")]
    Font(String),
}

/// Checks an image size against zero and against the device limit.
pub fn check_size(width: u32, height: u32, max_dimension: u32) -> Result<(), RenderError> {
    if width == 0 || height == 0 {
        return Err(RenderError::ZeroSize { width, height });
    }
    if width > max_dimension || height > max_dimension {
        return Err(RenderError::TooLarge {
            width,
            height,
            max: max_dimension,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_checked() {
        assert!(matches!(
            check_size(0, 10, 8192),
            Err(RenderError::ZeroSize { .. })
        ));
        assert!(matches!(
            check_size(10, 0, 8192),
            Err(RenderError::ZeroSize { .. })
        ));
        assert!(matches!(
            check_size(9000, 10, 8192),
            Err(RenderError::TooLarge { max: 8192, .. })
        ));
        assert!(check_size(8192, 8192, 8192).is_ok());
        let msg = check_size(0, 5, 16).unwrap_err().to_string();
        assert!(msg.contains("0x5"), "{msg}");
    }

    #[test]
    fn no_adapter_message_names_the_packages() {
        let msg = RenderError::NoAdapter {
            backends: "VULKAN".into(),
        }
        .to_string();
        assert!(
            msg.contains("mesa-vulkan-drivers") && msg.contains("libvulkan1"),
            "{msg}"
        );
    }
}
