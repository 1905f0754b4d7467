//! The window's GPU side: instance, adapter, device and presenter (see
//! `present`), offscreen colour targets and frame read-back.

use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use winit::window::Window;

use super::present::{PresentPath, Presenter, SoftbufferPresenter, SurfacePresenter};

/// Formats of the offscreen viewport texture for a window whose surface is
/// `surface_format`: the texture's own (sRGB: the renderer writes linear
/// colours through it) and the non-sRGB view egui samples it through (egui
/// expects gamma-encoded texels). The texture has the surface's channel order,
/// so the lean painter can copy it into the surface instead of sampling it.
pub fn viewport_formats(
    surface_format: wgpu::TextureFormat,
) -> (wgpu::TextureFormat, wgpu::TextureFormat) {
    use wgpu::TextureFormat as F;
    match surface_format.remove_srgb_suffix() {
        F::Bgra8Unorm => (F::Bgra8UnormSrgb, F::Bgra8Unorm),
        _ => (F::Rgba8UnormSrgb, F::Rgba8Unorm),
    }
}

/// Device, queue and how frames reach the window.
pub struct Gpu {
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Presents the frames.
    pub presenter: Presenter,
}

impl Gpu {
    /// Sets up the GPU for `window`. Backends come from `WGPU_BACKEND` (default:
    /// the primary ones, which include Vulkan; GL cannot present from Xvfb here),
    /// the adapter from `WGPU_ADAPTER_NAME` when set, the way frames are
    /// presented from `COMPLIANCE_PRESENT` ([`PresentPath::from_env`]; by
    /// default [`PresentPath::default_for`] the adapter).
    pub fn new(
        window: Arc<Window>,
        display: winit::event_loop::OwnedDisplayHandle,
        vsync: bool,
    ) -> Result<Self> {
        let mut desc = wgpu::InstanceDescriptor::new_with_display_handle(Box::new(display));
        desc.backends = wgpu::Backends::PRIMARY;
        let instance = wgpu::Instance::new(desc.with_env());
        let surface = instance
            .create_surface(window.clone())
            .context("cannot create a drawing surface for the window")?;
        let adapter = pick_adapter(&instance, &surface)?;
        let info = adapter.get_info();
        log::info!(
            "adapter: {} ({:?}, {:?})",
            info.name,
            info.backend,
            info.device_type
        );
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("compliance-display app"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::default().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .with_context(|| format!("adapter {} could not create a device", info.name))?;
        device.on_uncaptured_error(Arc::new(|e| log::error!("wgpu: {e}")));
        let on_surface = |surface| -> Result<Presenter> {
            Ok(Presenter::Surface(SurfacePresenter::new(
                instance.clone(),
                surface,
                &adapter,
                &device,
                queue.clone(),
                window.clone(),
                vsync,
            )?))
        };
        let requested = PresentPath::from_env()?;
        let presenter = match requested.unwrap_or_else(|| PresentPath::default_for(&adapter)) {
            PresentPath::Surface => on_surface(surface)?,
            PresentPath::Softbuffer => {
                match SoftbufferPresenter::new(&device, window.clone(), vsync) {
                    Ok(p) => Presenter::Softbuffer(p),
                    Err(e) if requested.is_some() => {
                        return Err(e.context("COMPLIANCE_PRESENT=softbuffer cannot be honoured"));
                    }
                    Err(e) => {
                        log::warn!("{e:#}; presenting through the wgpu surface instead");
                        on_surface(surface)?
                    }
                }
            }
        };
        log::info!("presenting through {}", presenter.path().name());
        Ok(Self {
            adapter,
            device,
            queue,
            presenter,
        })
    }

    /// A one-line description of the adapter and the present path, for the UI.
    pub fn adapter_summary(&self) -> String {
        let i = self.adapter.get_info();
        format!(
            "{} ({:?}, {})",
            i.name,
            i.backend,
            self.presenter.path().name()
        )
    }
}

/// Picks the adapter: the one named by `WGPU_ADAPTER_NAME` (substring, any case)
/// or the default one, either way able to present to `surface`.
fn pick_adapter(instance: &wgpu::Instance, surface: &wgpu::Surface<'_>) -> Result<wgpu::Adapter> {
    if let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") {
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        let lower = wanted.to_lowercase();
        return adapters
            .into_iter()
            .find(|a| a.is_surface_supported(surface) && a.get_info().name.to_lowercase().contains(&lower))
            .ok_or_else(|| {
                anyhow!("WGPU_ADAPTER_NAME={wanted:?} matches no adapter that can draw to this window (found: {})", names.join(", "))
            });
    }
    pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::from_env().unwrap_or_default(),
        force_fallback_adapter: false,
        compatible_surface: Some(surface),
        apply_limit_buckets: false,
    }))
    .map_err(|e| {
        anyhow!(
            "no GPU adapter can draw to this window ({e}); on Debian/Ubuntu install the software \
             Vulkan driver with `apt-get install mesa-vulkan-drivers libvulkan1`, or set WGPU_BACKEND"
        )
    })
}

/// A pending copy of a texture into a mappable buffer (rows 256-byte aligned).
pub struct Readback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    bgra: bool,
}

impl Readback {
    /// Records a copy of `texture` (8-bit RGBA or BGRA, `width` x `height`) into `encoder`.
    pub fn record(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
    ) -> Result<Self> {
        Self::record_reusing(device, encoder, texture, &mut None)
    }

    /// As [`Self::record`], copying into `cache`'s buffer when it has the
    /// size needed (a buffer per frame otherwise; `serve` reads back every
    /// frame) and leaving the buffer used there.
    pub fn record_reusing(
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        texture: &wgpu::Texture,
        cache: &mut Option<wgpu::Buffer>,
    ) -> Result<Self> {
        let (width, height) = (texture.width(), texture.height());
        let bgra = match texture.format() {
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb => true,
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb => false,
            f => bail!("cannot read back a {f:?} texture"),
        };
        let row = width * 4;
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = row.div_ceil(align) * align;
        let size = u64::from(padded_row) * u64::from(height);
        let buffer = match cache.take().filter(|b| b.size() == size) {
            Some(b) => b,
            None => device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("frame read-back"),
                size,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            }),
        };
        *cache = Some(buffer.clone());
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        Ok(Self {
            buffer,
            width,
            height,
            padded_row,
            bgra,
        })
    }

    /// Waits for the copy (after the encoder was submitted) and returns the RGBA image.
    pub fn finish(self, device: &wgpu::Device) -> Result<image::RgbaImage> {
        let (tx, rx) = std::sync::mpsc::channel();
        self.buffer.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| anyhow!("waiting for the GPU to finish the frame: {e}"))?;
        rx.recv()
            .map_err(|_| anyhow!("the read-back never completed"))?
            .map_err(|e| anyhow!("mapping the read-back buffer failed: {e}"))?;
        let mut rgba = Vec::with_capacity((self.width * self.height * 4) as usize);
        {
            let data = self
                .buffer
                .get_mapped_range(..)
                .map_err(|e| anyhow!("read-back buffer: {e}"))?;
            for row in 0..self.height as usize {
                let start = row * self.padded_row as usize;
                rgba.extend_from_slice(&data[start..start + self.width as usize * 4]);
            }
        }
        self.buffer.unmap();
        if self.bgra {
            for px in rgba.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
        }
        // The window is opaque: whatever alpha the surface holds, the image shows opaque pixels.
        for px in rgba.chunks_exact_mut(4) {
            px[3] = 255;
        }
        image::RgbaImage::from_raw(self.width, self.height, rgba)
            .ok_or_else(|| anyhow!("read-back size mismatch"))
    }
}

/// Statistics that tell a real frame from a blank one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageStats {
    /// Number of distinct colours (capped at 65536).
    pub distinct_colours: usize,
    /// Standard deviation of luma (0..255).
    pub luma_std: f64,
    /// Mean luma (0..255).
    pub luma_mean: f64,
}

impl ImageStats {
    /// Measures `img`.
    pub fn of(img: &image::RgbaImage) -> Self {
        let mut colours = std::collections::HashSet::new();
        let (mut sum, mut sum2, mut n) = (0.0f64, 0.0f64, 0.0f64);
        for p in img.pixels() {
            if colours.len() < 65536 {
                colours.insert([p[0], p[1], p[2]]);
            }
            let y = 0.2126 * f64::from(p[0]) + 0.7152 * f64::from(p[1]) + 0.0722 * f64::from(p[2]);
            sum += y;
            sum2 += y * y;
            n += 1.0;
        }
        let mean = if n > 0.0 { sum / n } else { 0.0 };
        let var = if n > 0.0 {
            (sum2 / n - mean * mean).max(0.0)
        } else {
            0.0
        };
        Self {
            distinct_colours: colours.len(),
            luma_std: var.sqrt(),
            luma_mean: mean,
        }
    }

    /// True when the image is clearly not blank.
    pub fn looks_rendered(&self) -> bool {
        self.distinct_colours >= 16 && self.luma_std >= 4.0
    }
}

/// Encodes `img` as PNG and writes it atomically to `path`.
pub fn save_png(img: &image::RgbaImage, path: &std::path::Path) -> Result<()> {
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .with_context(|| format!("{}: PNG encoding failed", path.display()))?;
    crate::output::write_atomic(path, &png)
}
