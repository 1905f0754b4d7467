//! How finished frames reach the window: [`Presenter`].
//!
//! On a GPU the wgpu surface presents them ([`PresentPath::Surface`]). On a
//! software adapter (Mesa's lavapipe) that path serialises the whole frame:
//! Mesa's software Vulkan WSI waits in `vkQueuePresentKHR` for the frame to
//! finish and then writes all of it (3.7 MB at 1280x720) through the X11
//! socket, and wgpu holds the queue meanwhile, so the next frame cannot even
//! be submitted; the rasteriser threads idle for about 5 ms a frame. There the
//! app takes [`PresentPath::Softbuffer`]: it draws into an offscreen texture,
//! copies that into a mapped buffer and hands the pixels to the window with
//! the `softbuffer` crate (MIT-SHM on X11, wl_shm on Wayland) one frame
//! later, while the next frame is being drawn.

use std::collections::VecDeque;
use std::num::NonZeroU32;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{Context, Result, anyhow, bail};
use winit::window::Window;

use super::colour_target::ColourTarget;

/// Which way frames reach the window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PresentPath {
    /// A wgpu surface (swapchain).
    Surface,
    /// An offscreen texture, read back and shown through `softbuffer`.
    Softbuffer,
}

impl PresentPath {
    /// The path named by `COMPLIANCE_PRESENT` (`surface` or `softbuffer`),
    /// `None` when it is not set.
    pub fn from_env() -> Result<Option<Self>> {
        match std::env::var("COMPLIANCE_PRESENT").as_deref() {
            Ok("surface") => Ok(Some(Self::Surface)),
            Ok("softbuffer") => Ok(Some(Self::Softbuffer)),
            Err(_) | Ok("") => Ok(None),
            Ok(other) => bail!("COMPLIANCE_PRESENT={other:?}: use `surface` or `softbuffer`"),
        }
    }

    /// The default for `adapter`: softbuffer on a CPU adapter, the surface on a GPU.
    pub fn default_for(adapter: &wgpu::Adapter) -> Self {
        if adapter.get_info().device_type == wgpu::DeviceType::Cpu {
            Self::Softbuffer
        } else {
            Self::Surface
        }
    }

    /// Short name for the status line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Surface => "surface",
            Self::Softbuffer => "softbuffer",
        }
    }
}

/// A frame being drawn.
pub struct Frame {
    /// The texture to draw the frame into.
    pub texture: wgpu::Texture,
    /// The surface texture behind `texture` (surface path only).
    surface: Option<wgpu::SurfaceTexture>,
}

/// What [`Presenter::acquire`] got.
pub enum Acquired {
    /// A frame to draw.
    Frame(Frame),
    /// Nothing to draw into this time (minimised, timeout, reconfigured): skip the frame.
    Skip,
}

/// Presents frames to the window, one way or the other.
#[allow(clippy::large_enum_variant)] // one long-lived instance per window
pub enum Presenter {
    /// See [`PresentPath::Surface`].
    Surface(SurfacePresenter),
    /// See [`PresentPath::Softbuffer`].
    Softbuffer(SoftbufferPresenter),
}

impl Presenter {
    /// Which path this is.
    pub fn path(&self) -> PresentPath {
        match self {
            Self::Surface(_) => PresentPath::Surface,
            Self::Softbuffer(_) => PresentPath::Softbuffer,
        }
    }

    /// The format frames are drawn in: a plain (not sRGB) 8-bit format
    /// wherever the surface offers one, as egui blends gamma-encoded colours.
    pub fn format(&self) -> wgpu::TextureFormat {
        match self {
            Self::Surface(s) => s.config.format,
            Self::Softbuffer(_) => SoftbufferPresenter::FORMAT,
        }
    }

    /// The size of the frames in pixels (a side is 0 while minimised).
    pub fn size_px(&self) -> (u32, u32) {
        match self {
            Self::Surface(s) => (s.config.width, s.config.height),
            Self::Softbuffer(s) => s.size_px,
        }
    }

    /// Whether a frame's texture can be copied from (for screenshots).
    pub fn frames_copy_src(&self) -> bool {
        match self {
            Self::Surface(s) => s.copy_src,
            Self::Softbuffer(_) => true,
        }
    }

    /// How long a frame should last when the window asked for vsync but this
    /// path does not wait for the display (softbuffer): the monitor's refresh
    /// period. `None`: presenting paces the frames itself, or nothing should.
    pub fn frame_interval(&self) -> Option<Duration> {
        match self {
            Self::Surface(_) => None,
            Self::Softbuffer(s) => s.frame_interval,
        }
    }

    /// Adapts to a new window size (a zero side: minimised, nothing drawn
    /// until the window has an area again), presenting what is pending first.
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        match self {
            Self::Surface(s) => s.resize(device, width, height),
            Self::Softbuffer(s) => s.resize(device, width, height),
        }
    }

    /// The next frame to draw into (presenting the pending surface frame first).
    pub fn acquire(&mut self, device: &wgpu::Device) -> Acquired {
        match self {
            Self::Surface(s) => s.acquire(device),
            Self::Softbuffer(s) => s.acquire(),
        }
    }

    /// Records what `frame` needs after its drawing (softbuffer: the copy
    /// into a mappable buffer); call before finishing `encoder`.
    pub fn finish(&mut self, frame: &Frame, encoder: &mut wgpu::CommandEncoder) {
        if let Self::Softbuffer(s) = self {
            s.record_copy(&frame.texture, encoder);
        }
    }

    /// `frame`'s commands were submitted as `index`. It is presented later,
    /// so that the CPU lays out the next frame while the GPU draws this one:
    /// on the surface path by the next [`Self::acquire`], on the softbuffer
    /// path once the next frame has been submitted; either way at the latest
    /// by [`Self::present_pending`].
    pub fn submitted(&mut self, device: &wgpu::Device, frame: Frame, index: wgpu::SubmissionIndex) {
        match self {
            Self::Surface(s) => s.defer(frame),
            Self::Softbuffer(s) => s.submitted(device, index),
        }
    }

    /// What the window shows now, as `0x00RRGGBB` rows, read back from the
    /// display server; `None` where it cannot be read back (the surface
    /// path, a window with no area, platforms where softbuffer cannot fetch).
    pub fn window_pixels(&mut self) -> Option<Result<Vec<u32>>> {
        match self {
            Self::Surface(_) => None,
            Self::Softbuffer(s) if s.target.is_none() => None,
            Self::Softbuffer(s) => match s.surface.fetch() {
                Ok(pixels) => Some(Ok(pixels)),
                Err(softbuffer::SoftBufferError::Unimplemented) => None,
                Err(e) => Some(Err(anyhow!("reading the window back failed: {e}"))),
            },
        }
    }

    /// Presents every submitted frame not yet presented.
    pub fn present_pending(&mut self, device: &wgpu::Device) {
        match self {
            Self::Surface(s) => s.present_pending(),
            Self::Softbuffer(s) => s.present_all(device),
        }
    }
}

/// The wgpu surface path.
pub struct SurfacePresenter {
    surface: wgpu::Surface<'static>,
    /// The current configuration (width/height 0 while minimised).
    config: wgpu::SurfaceConfiguration,
    /// Whether the surface textures can be copied from.
    copy_src: bool,
    /// Whether the surface is configured (false while the window has no area).
    configured: bool,
    /// The last frame, submitted but not yet presented.
    pending: Option<wgpu::SurfaceTexture>,
    instance: wgpu::Instance,
    queue: wgpu::Queue,
    window: Arc<Window>,
}

impl SurfacePresenter {
    /// Configures `surface` of `window` for `adapter`'s `device`; vsync or not.
    pub fn new(
        instance: wgpu::Instance,
        surface: wgpu::Surface<'static>,
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: wgpu::Queue,
        window: Arc<Window>,
        vsync: bool,
    ) -> Result<Self> {
        let caps = surface.get_capabilities(adapter);
        let name = adapter.get_info().name;
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| {
                matches!(
                    f,
                    wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm
                )
            })
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| {
                anyhow!("the window surface offers no texture format on adapter {name}")
            })?;
        if !matches!(
            format,
            wgpu::TextureFormat::Bgra8UnormSrgb
                | wgpu::TextureFormat::Rgba8UnormSrgb
                | wgpu::TextureFormat::Bgra8Unorm
                | wgpu::TextureFormat::Rgba8Unorm
        ) {
            bail!("the window surface only offers {format:?}; an 8-bit RGBA/BGRA format is needed");
        }
        let copy_src = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
        // COPY_SRC for screenshots, COPY_DST for copying the 3D view in.
        let usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | (caps.usages & (wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST));
        let size = window.inner_size();
        let config = wgpu::SurfaceConfiguration {
            usage,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width,
            height: size.height,
            present_mode: if vsync {
                wgpu::PresentMode::AutoVsync
            } else {
                wgpu::PresentMode::AutoNoVsync
            },
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        let mut presenter = Self {
            surface,
            config,
            copy_src,
            configured: false,
            pending: None,
            instance,
            queue,
            window,
        };
        presenter.resize(device, size.width, size.height);
        Ok(presenter)
    }

    fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        self.present_pending();
        let max = device.limits().max_texture_dimension_2d;
        self.config.width = width.min(max);
        self.config.height = height.min(max);
        if width == 0 || height == 0 {
            self.configured = false;
            return;
        }
        self.surface.configure(device, &self.config);
        self.configured = true;
    }

    /// Keeps `frame` to be presented by the next [`Self::acquire`] or
    /// [`Self::present_pending`]. Presenting blocks until the GPU has drawn
    /// the frame; deferred, the next frame's simulation and UI layout run on
    /// the CPU meanwhile.
    fn defer(&mut self, frame: Frame) {
        self.present_pending();
        self.pending = frame.surface;
    }

    fn present_pending(&mut self) {
        if let Some(frame) = self.pending.take() {
            self.window.pre_present_notify();
            self.queue.present(frame);
        }
    }

    /// The next surface texture (after presenting the deferred one), handling
    /// every way acquiring one can fail.
    fn acquire(&mut self, device: &wgpu::Device) -> Acquired {
        self.present_pending();
        if !self.configured {
            return Acquired::Skip;
        }
        let texture = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => t,
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => {
                // Draw this one; reconfigure for the next.
                let size = self.window.inner_size();
                if (size.width, size.height) != (self.config.width, self.config.height) {
                    drop(t);
                    self.resize(device, size.width, size.height);
                    return Acquired::Skip;
                }
                t
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Acquired::Skip;
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                let size = self.window.inner_size();
                self.resize(device, size.width, size.height);
                return Acquired::Skip;
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                match self.instance.create_surface(self.window.clone()) {
                    Ok(s) => {
                        self.surface = s;
                        let size = self.window.inner_size();
                        self.resize(device, size.width, size.height);
                    }
                    Err(e) => log::error!("surface lost and could not be recreated: {e}"),
                }
                return Acquired::Skip;
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                log::error!("validation error while acquiring the surface texture");
                return Acquired::Skip;
            }
        };
        Acquired::Frame(Frame {
            texture: texture.texture.clone(),
            surface: Some(texture),
        })
    }
}

impl Drop for SurfacePresenter {
    /// Releases the deferred frame while its surface still exists (fields
    /// drop in declaration order, the surface first).
    fn drop(&mut self) {
        drop(self.pending.take());
    }
}

/// One of the two read-back buffers a frame is copied into.
struct Slot {
    buffer: wgpu::Buffer,
    /// The map_async result, once it arrived.
    mapped: Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>,
}

/// A submitted frame on its way to the window.
struct InFlight {
    slot: usize,
    index: wgpu::SubmissionIndex,
}

/// The softbuffer path.
pub struct SoftbufferPresenter {
    surface: softbuffer::Surface<Arc<Window>, Arc<Window>>,
    /// Frames are drawn here.
    target: Option<ColourTarget>,
    slots: Vec<Slot>,
    /// The slot the next frame is copied into.
    next_slot: usize,
    /// Whether [`SoftbufferPresenter::record_copy`] filled `next_slot` for the frame being finished.
    copy_recorded: bool,
    in_flight: VecDeque<InFlight>,
    /// Bytes per row of the read-back buffers (256-byte aligned).
    padded_row_bytes: u32,
    /// Frame size (px).
    size_px: (u32, u32),
    frame_interval: Option<Duration>,
}

impl SoftbufferPresenter {
    /// The format frames are drawn in; its bytes (B, G, R, A) are softbuffer's
    /// little-endian `0x00RRGGBB` once alpha is cleared.
    pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Bgra8Unorm;

    /// Sets up softbuffer for `window`; with `vsync`, frames are paced to the
    /// monitor's refresh rate (60 Hz when it is unknown).
    pub fn new(device: &wgpu::Device, window: Arc<Window>, vsync: bool) -> Result<Self> {
        let context = softbuffer::Context::new(window.clone())
            .map_err(|e| anyhow!("softbuffer cannot use this display: {e}"))?;
        let surface = softbuffer::Surface::new(&context, window.clone())
            .map_err(|e| anyhow!("softbuffer cannot draw to this window: {e}"))?;
        let frame_interval = vsync.then(|| {
            let millihertz = window
                .current_monitor()
                .and_then(|m| m.refresh_rate_millihertz())
                .filter(|&mhz| mhz >= 1000)
                .unwrap_or(60_000);
            Duration::from_secs_f64(1000.0 / f64::from(millihertz))
        });
        let mut presenter = Self {
            surface,
            target: None,
            slots: Vec::new(),
            next_slot: 0,
            copy_recorded: false,
            in_flight: VecDeque::new(),
            padded_row_bytes: 0,
            size_px: (0, 0),
            frame_interval,
        };
        let size = window.inner_size();
        presenter.resize(device, size.width, size.height);
        Ok(presenter)
    }

    fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        if (width, height) == self.size_px && self.target.is_some() {
            return;
        }
        self.present_all(device);
        let max = device.limits().max_texture_dimension_2d;
        self.size_px = (width.min(max), height.min(max));
        let (Some(w), Some(h)) = (
            NonZeroU32::new(self.size_px.0),
            NonZeroU32::new(self.size_px.1),
        ) else {
            self.target = None;
            return;
        };
        if let Err(e) = self.surface.resize(w, h) {
            log::error!("softbuffer could not resize to {w}x{h}: {e}");
            self.target = None;
            return;
        }
        self.target = Some(ColourTarget::new(
            device,
            "softbuffer frame",
            self.size_px,
            Self::FORMAT,
            Self::FORMAT,
        ));
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        self.padded_row_bytes = (self.size_px.0 * 4).div_ceil(align) * align;
        let bytes = u64::from(self.padded_row_bytes) * u64::from(self.size_px.1);
        self.slots = (0..2)
            .map(|_| Slot {
                buffer: device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("softbuffer read-back"),
                    size: bytes,
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                }),
                mapped: Arc::new(Mutex::new(None)),
            })
            .collect();
        self.next_slot = 0;
    }

    fn acquire(&mut self) -> Acquired {
        match &self.target {
            Some(t) => Acquired::Frame(Frame {
                texture: t.texture.clone(),
                surface: None,
            }),
            None => Acquired::Skip,
        }
    }

    fn record_copy(&mut self, texture: &wgpu::Texture, encoder: &mut wgpu::CommandEncoder) {
        let Some(slot) = self.slots.get(self.next_slot) else {
            return;
        };
        if (texture.width(), texture.height()) != self.size_px {
            return;
        }
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &slot.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row_bytes),
                    rows_per_image: Some(self.size_px.1),
                },
            },
            texture.size(),
        );
        self.copy_recorded = true;
    }

    fn submitted(&mut self, device: &wgpu::Device, index: wgpu::SubmissionIndex) {
        if !std::mem::take(&mut self.copy_recorded) {
            return;
        }
        let slot_index = self.next_slot;
        let slot = &self.slots[slot_index];
        *slot.mapped.lock().unwrap_or_else(|p| p.into_inner()) = None;
        let mapped = slot.mapped.clone();
        slot.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            *mapped.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
        });
        self.in_flight.push_back(InFlight {
            slot: slot_index,
            index,
        });
        self.next_slot = (self.next_slot + 1) % self.slots.len();
        // Show every frame before this one; this one is drawn meanwhile.
        while self.in_flight.len() > 1 {
            self.present_oldest(device);
        }
    }

    fn present_all(&mut self, device: &wgpu::Device) {
        while !self.in_flight.is_empty() {
            self.present_oldest(device);
        }
    }

    /// Waits for the oldest frame in flight and hands it to the window.
    fn present_oldest(&mut self, device: &wgpu::Device) {
        let Some(frame) = self.in_flight.pop_front() else {
            return;
        };
        if let Err(e) = self.show(device, &frame) {
            log::error!("presenting a frame failed: {e:#}");
        }
        // Unmapped for the next copy into it; a map still pending (the wait
        // failed) is cancelled by this too. A failed map left nothing mapped.
        let slot = &self.slots[frame.slot];
        let result = slot.mapped.lock().unwrap_or_else(|p| p.into_inner()).take();
        if !matches!(result, Some(Err(_))) {
            slot.buffer.unmap();
        }
    }

    fn show(&mut self, device: &wgpu::Device, frame: &InFlight) -> Result<()> {
        device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(frame.index.clone()),
                timeout: None,
            })
            .map_err(|e| anyhow!("waiting for the frame: {e}"))?;
        let slot = &self.slots[frame.slot];
        match slot
            .mapped
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .as_ref()
        {
            Some(Ok(())) => {}
            Some(Err(e)) => bail!("mapping the frame failed: {e}"),
            None => bail!("the frame was not mapped after its submission finished"),
        }
        let data = slot
            .buffer
            .get_mapped_range(..)
            .map_err(|e| anyhow!("frame read-back: {e}"))?;
        let mut pixels = self
            .surface
            .buffer_mut()
            .map_err(|e| anyhow!("softbuffer buffer: {e}"))?;
        let width = self.size_px.0 as usize;
        copy_rows(&data, self.padded_row_bytes as usize, width, &mut pixels);
        pixels
            .present()
            .map_err(|e| anyhow!("softbuffer present: {e}"))
            .context("the frame did not reach the window")
    }
}

/// Copies rows of `width` BGRA pixels, `padded_row_bytes` bytes apart in `src`,
/// into `dst` as softbuffer's `0x00RRGGBB` (alpha cleared, as softbuffer
/// requires), as many rows as both hold.
pub fn copy_rows(src: &[u8], padded_row_bytes: usize, width: usize, dst: &mut [u32]) {
    if width == 0 || padded_row_bytes < width * 4 {
        return;
    }
    for (src_row, dst_row) in src
        .chunks(padded_row_bytes)
        .zip(dst.chunks_exact_mut(width))
    {
        let src_row = &src_row[..(width * 4).min(src_row.len())];
        match bytemuck::try_cast_slice::<u8, u32>(src_row) {
            // Mapped buffers are aligned: whole words, one mask (vectorised).
            Ok(words) => {
                for (d, s) in dst_row.iter_mut().zip(words) {
                    *d = u32::from_le(*s) & 0x00FF_FFFF;
                }
            }
            Err(_) => {
                for (d, s) in dst_row.iter_mut().zip(src_row.chunks_exact(4)) {
                    *d = u32::from_le_bytes([s[0], s[1], s[2], 0]);
                }
            }
        }
    }
}

/// How many pixels of `window` (`0x00RRGGBB` rows as [`Presenter::window_pixels`]
/// reads them; the top byte is ignored) differ from `frame`; a size mismatch
/// counts every pixel of the larger one.
pub fn differing_pixels(window: &[u32], frame: &image::RgbaImage) -> usize {
    let n = frame.width() as usize * frame.height() as usize;
    if window.len() != n {
        return n.max(window.len());
    }
    window
        .iter()
        .zip(frame.pixels())
        .filter(|(w, p)| **w & 0x00FF_FFFF != u32::from_le_bytes([p[2], p[1], p[0], 0]))
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_pixels_compare_with_the_frame_by_colour() {
        let frame = image::RgbaImage::from_fn(2, 1, |x, _| {
            if x == 0 {
                image::Rgba([10, 20, 30, 255])
            } else {
                image::Rgba([1, 2, 3, 255])
            }
        });
        assert_eq!(differing_pixels(&[0xff0a_141e, 0x0001_0203], &frame), 0);
        assert_eq!(differing_pixels(&[0x000a_141e, 0x0001_0204], &frame), 1);
        assert_eq!(differing_pixels(&[0x000a_141e], &frame), 2);
    }

    #[test]
    fn rows_are_unpadded_and_alpha_cleared() {
        // Two rows of two BGRA pixels, each row padded to 12 bytes.
        let src = [
            1, 2, 3, 255, 4, 5, 6, 255, 9, 9, 9, 9, //
            7, 8, 9, 128, 10, 11, 12, 0, 9, 9, 9, 9,
        ];
        let mut dst = [0xdead_beef_u32; 4];
        copy_rows(&src, 12, 2, &mut dst);
        assert_eq!(dst, [0x0003_0201, 0x0006_0504, 0x0009_0807, 0x000c_0b0a]);
    }

    #[test]
    fn unaligned_rows_copy_the_same() {
        // The same 16 bytes at an aligned address (words) and one byte off.
        let words: Vec<u32> = vec![0x0403_0201, 0x0807_0605, 0x0c0b_0a09, 0x100f_0e0d];
        let aligned: &[u8] = bytemuck::cast_slice(&words);
        let mut shifted = vec![0u8; 1 + aligned.len()];
        shifted[1..].copy_from_slice(aligned);
        let unaligned = &shifted[1..];
        assert_eq!(aligned.as_ptr() as usize % 4, 0);
        assert_ne!(
            unaligned.as_ptr() as usize % 4,
            0,
            "the second copy must take the byte path"
        );
        let (mut a, mut b) = ([0u32; 4], [0u32; 4]);
        copy_rows(aligned, 8, 2, &mut a);
        copy_rows(unaligned, 8, 2, &mut b);
        assert_eq!(a, b);
        assert_eq!(a, [0x0003_0201, 0x0007_0605, 0x000b_0a09, 0x000f_0e0d]);
    }

    #[test]
    fn short_buffers_copy_the_rows_both_hold() {
        // Two rows of one pixel; room for one.
        let src = [1, 2, 3, 4, 5, 6, 7, 8];
        let mut dst = [0u32; 1];
        copy_rows(&src, 4, 1, &mut dst);
        assert_eq!(dst, [0x0003_0201]);
        // A padded row shorter than the pixels is refused.
        let mut dst = [7u32; 2];
        copy_rows(&src, 4, 2, &mut dst);
        assert_eq!(dst, [7, 7]);
    }
}
