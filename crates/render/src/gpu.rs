//! [`Gpu`]: a headless device (real GPU or Mesa's lavapipe) and off-screen
//! rendering of a snapshot to an RGBA image.

use compliance_sim::Snapshot;

use crate::error::check_size;
use crate::{OrbitCamera, RenderError, Renderer};

/// Texture format of off-screen frames (what PNGs store).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Row pitch alignment of texture-to-buffer copies.
const ROW_ALIGN: u32 = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;

/// A wgpu device without a window.
#[derive(Debug)]
pub struct Gpu {
    /// The instance the adapter came from.
    pub instance: wgpu::Instance,
    /// The chosen adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    info: wgpu::AdapterInfo,
}

/// Preference of an adapter type when no name is requested: real GPUs first,
/// then software rasterisers such as llvmpipe.
fn type_rank(t: wgpu::DeviceType) -> u8 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

/// The order in which to try the adapters `candidates` (name, type): only
/// those whose name contains `wanted` (case-insensitive, when set and not
/// blank), real GPUs before virtual and CPU ones, otherwise in the order found.
/// Errs with the list of names when `wanted` matches none.
pub fn adapter_order(
    candidates: &[(String, wgpu::DeviceType)],
    wanted: Option<&str>,
) -> Result<Vec<usize>, String> {
    let needle = wanted
        .map(|w| w.trim().to_lowercase())
        .filter(|w| !w.is_empty());
    let mut order: Vec<usize> = (0..candidates.len())
        .filter(|&i| {
            needle
                .as_ref()
                .is_none_or(|n| candidates[i].0.to_lowercase().contains(n))
        })
        .collect();
    if order.is_empty() && needle.is_some() {
        let names: Vec<&str> = candidates.iter().map(|(n, _)| n.as_str()).collect();
        return Err(names.join(", "));
    }
    order.sort_by_key(|&i| type_rank(candidates[i].1));
    Ok(order)
}

/// Whether [`Gpu::headless`] opens Vulkan through an instance of its own
/// ([`headless_vulkan_instance`]): on Linux, where Vulkan's window-system
/// extensions are X11's and Wayland's.
const OWN_VULKAN_INSTANCE: bool = cfg!(target_os = "linux");

/// Vulkan instance extensions that only serve to show frames in an X11 or
/// Wayland window. wgpu enables all of them that the loader offers, with or
/// without a display, and a headless instance pays for that: Mesa's implicit
/// layer `VK_LAYER_MESA_device_select` (on by default wherever Mesa's Vulkan
/// drivers are installed) takes an enabled `VK_KHR_wayland_surface` as a sign
/// that the program will present to a Wayland compositor, and in every
/// `vkEnumeratePhysicalDevices` calls libwayland-client's
/// `wl_display_connect(NULL)` to find the compositor's GPU. Without a Wayland
/// session (no `WAYLAND_DISPLAY`, no `XDG_RUNTIME_DIR`: servers, CI, ssh)
/// libwayland prints "error: XDG_RUNTIME_DIR is invalid or not set in the
/// environment." on stderr, twice per enumeration (ash calls it once for the
/// count and once for the list). `VK_KHR_xcb_surface` likewise makes the layer
/// open an X11 connection.
#[cfg(target_os = "linux")]
const WINDOW_SYSTEM_EXTENSIONS: [&std::ffi::CStr; 3] = [
    c"VK_KHR_xlib_surface",
    c"VK_KHR_xcb_surface",
    c"VK_KHR_wayland_surface",
];

/// A Vulkan-only wgpu instance without [`WINDOW_SYSTEM_EXTENSIONS`] (it
/// cannot create window surfaces, which headless rendering never does), with
/// `desc`'s flags and options; `None` when Vulkan is not available (logged).
#[cfg(target_os = "linux")]
fn headless_vulkan_instance(desc: &wgpu::InstanceDescriptor) -> Option<wgpu::Instance> {
    use wgpu::hal;
    let hal_desc = hal::InstanceDescriptor {
        name: "wgpu",
        flags: desc.flags,
        memory_budget_thresholds: desc.memory_budget_thresholds,
        backend_options: desc.backend_options.clone(),
        telemetry: None,
        display: None,
    };
    let without_window_systems: Box<hal::vulkan::CreateInstanceCallback> = Box::new(|args| {
        args.extensions
            .retain(|name| !WINDOW_SYSTEM_EXTENSIONS.contains(name));
    });
    // SAFETY: the callback only drops platform surface extensions from the
    // list wgpu-hal asked for. wgpu-hal documents that the callback must not
    // remove anything; the reason is that it consults the list later, and for
    // these extensions it does so only in `create_surface_from_xlib`, `_xcb`
    // and `_wayland`, which check that the extension is listed and otherwise
    // return an error (wgpu-hal 30, vulkan/instance.rs). That is the state
    // wgpu-hal itself creates on a driver that does not offer them
    // (`desired_extensions` keeps only what the loader offers), and this
    // instance never creates a surface.
    let raw = unsafe {
        hal::vulkan::Instance::init_with_callback(&hal_desc, Some(without_window_systems))
    };
    match raw {
        // SAFETY: `raw` is a valid, initialised Vulkan instance that nothing
        // else owns. (wgpu-core gives an instance made this way the default
        // instance flags; wgpu-hal got `desc.flags`, the `WGPU_*` ones.)
        Ok(raw) => Some(unsafe { wgpu::Instance::from_hal::<hal::api::Vulkan>(raw) }),
        Err(e) => {
            log::debug!("no headless Vulkan instance: {e}");
            None
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn headless_vulkan_instance(_desc: &wgpu::InstanceDescriptor) -> Option<wgpu::Instance> {
    None
}

/// Bytes per row of a copy of `width` RGBA8 pixels, padded to 256.
pub fn padded_bytes_per_row(width: u32) -> u32 {
    (width * 4).div_ceil(ROW_ALIGN) * ROW_ALIGN
}

impl Gpu {
    /// Opens a device without a window.
    ///
    /// Honours `WGPU_BACKEND` (e.g. `vulkan`, `gl`), `WGPU_ADAPTER_NAME`
    /// (case-insensitive substring of the adapter name, e.g. `llvmpipe`) and
    /// the other wgpu instance variables. Without a name, discrete GPUs are
    /// preferred over integrated, virtual and CPU adapters. On Linux the
    /// Vulkan instance is made without the X11 and Wayland surface
    /// extensions, which nothing headless uses (Mesa's device-select layer
    /// would otherwise connect to Wayland and, without a session, libwayland
    /// would print "error: XDG_RUNTIME_DIR is invalid ...").
    pub fn headless() -> Result<Self, RenderError> {
        pollster::block_on(Self::headless_async())
    }

    async fn headless_async() -> Result<Self, RenderError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        // Each adapter with the instance it came from: Vulkan from an instance
        // without window-system extensions ([`headless_vulkan_instance`]), the
        // other backends from an ordinary one.
        let mut found: Vec<(wgpu::Instance, wgpu::Adapter)> = Vec::new();
        let own_vulkan = OWN_VULKAN_INSTANCE && backends.contains(wgpu::Backends::VULKAN);
        if own_vulkan && let Some(instance) = headless_vulkan_instance(&desc) {
            for adapter in instance.enumerate_adapters(wgpu::Backends::VULKAN).await {
                found.push((instance.clone(), adapter));
            }
        }
        let others = if own_vulkan {
            backends.difference(wgpu::Backends::VULKAN)
        } else {
            backends
        };
        if !others.is_empty() {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends: others,
                ..desc
            });
            for adapter in instance.enumerate_adapters(others).await {
                found.push((instance.clone(), adapter));
            }
        }
        if found.is_empty() {
            return Err(RenderError::NoAdapter {
                backends: format!("{backends:?}"),
            });
        }
        let candidates: Vec<(String, wgpu::DeviceType)> = found
            .iter()
            .map(|(_, a)| (a.get_info().name, a.get_info().device_type))
            .collect();
        let wanted = std::env::var("WGPU_ADAPTER_NAME").ok();
        let order = adapter_order(&candidates, wanted.as_deref()).map_err(|available| {
            RenderError::AdapterNotFound {
                wanted: wanted.clone().unwrap_or_default(),
                available,
            }
        })?;
        let mut slots: Vec<Option<(wgpu::Instance, wgpu::Adapter)>> =
            found.into_iter().map(Some).collect();
        let ordered: Vec<(wgpu::Instance, wgpu::Adapter)> =
            order.iter().filter_map(|&i| slots[i].take()).collect();
        let mut last_error = None;
        for (instance, adapter) in ordered {
            let info = adapter.get_info();
            let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
            let desc = wgpu::DeviceDescriptor {
                label: Some("compliance-render"),
                required_limits: limits,
                ..Default::default()
            };
            match adapter.request_device(&desc).await {
                Ok((device, queue)) => {
                    log::info!(
                        "GPU adapter: {} ({:?}, {:?})",
                        info.name,
                        info.backend,
                        info.device_type
                    );
                    return Ok(Self {
                        instance,
                        adapter,
                        device,
                        queue,
                        info,
                    });
                }
                Err(source) => {
                    log::warn!("adapter {} refused a device: {source}", info.name);
                    last_error = Some(RenderError::RequestDevice {
                        adapter: info.name,
                        source,
                    });
                }
            }
        }
        Err(last_error.unwrap_or(RenderError::NoAdapter {
            backends: format!("{backends:?}"),
        }))
    }

    /// Everything wgpu reports about the adapter.
    pub fn adapter_info(&self) -> &wgpu::AdapterInfo {
        &self.info
    }

    /// The adapter's name, e.g. "llvmpipe (LLVM 19.1.7, 256 bits)".
    pub fn adapter_name(&self) -> &str {
        &self.info.name
    }

    /// The backend in use (Vulkan, Metal, Dx12, Gl).
    pub fn backend(&self) -> wgpu::Backend {
        self.info.backend
    }

    /// One line for logs: name, backend, device type, driver.
    pub fn describe(&self) -> String {
        let i = &self.info;
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            i.name, i.backend, i.device_type, i.driver, i.driver_info
        )
    }

    /// 4 (MSAA) on real GPUs, 1 on software rasterisers such as llvmpipe,
    /// where 4x MSAA costs about three times the frame time (an interactive
    /// window may prefer speed there; screenshots keep 4).
    pub fn recommended_sample_count(&self) -> u32 {
        if self.info.device_type == wgpu::DeviceType::Cpu {
            1
        } else {
            4
        }
    }

    /// MSAA samples for headless frames: [`Self::recommended_sample_count`],
    /// or `COMPLIANCE_MSAA` (1 or 4) where set, as in the desktop app. The
    /// CLI's `render` and `record` and the Python bindings use it, so they
    /// draw the same pixels.
    pub fn sample_count_from_env(&self) -> u32 {
        msaa_from_env().unwrap_or_else(|| self.recommended_sample_count())
    }

    /// A renderer for off-screen frames ([`OFFSCREEN_FORMAT`]).
    pub fn renderer(&self, sample_count: u32) -> Result<Renderer, RenderError> {
        Renderer::new(&self.device, &self.queue, OFFSCREEN_FORMAT, sample_count)
    }

    /// Renders `snapshot` to a `width` x `height` RGBA image (sRGB-encoded),
    /// waiting for the GPU. The renderer may draw any 8-bit RGBA or BGRA
    /// format, sRGB or not (the shaders encode for the latter); PNGs use
    /// [`OFFSCREEN_FORMAT`] (see [`Self::renderer`]).
    pub fn render_rgba(
        &self,
        renderer: &mut Renderer,
        snapshot: &Snapshot,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) -> Result<image::RgbaImage, RenderError> {
        let limits = self.device.limits();
        check_size(width, height, limits.max_texture_dimension_2d)?;
        let bytes = padded_bytes_per_row(width) as u64 * height as u64;
        if bytes > limits.max_buffer_size {
            return Err(RenderError::TooManyBytes {
                width,
                height,
                bytes,
                max_bytes: limits.max_buffer_size,
            });
        }
        let format = renderer.format();
        let swap_red_blue = match format {
            wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb => false,
            wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb => true,
            other => return Err(RenderError::UnsupportedFormat(other)),
        };
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("off-screen frame"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            // COPY_DST: single-sampled frames start from a copy of the
            // renderer's background.
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let bytes_per_row = padded_bytes_per_row(width);
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: bytes_per_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("off-screen"),
            });
        renderer.encode(
            &self.device,
            &self.queue,
            &mut encoder,
            snapshot,
            camera,
            &view,
            width,
            height,
        )?;
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(bytes_per_row),
                    rows_per_image: Some(height),
                },
            },
            size,
        );
        self.queue.submit([encoder.finish()]);

        let (tx, rx) = std::sync::mpsc::channel();
        buffer.map_async(wgpu::MapMode::Read, .., move |result| {
            let _ = tx.send(result);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(format!("waiting for the GPU: {e}")))?;
        rx.recv()
            .map_err(|_| RenderError::Readback("the map callback never ran".into()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((width * height * 4) as usize);
        {
            let mapped = buffer
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(format!("{e:?}")))?;
            for row in mapped
                .chunks_exact(bytes_per_row as usize)
                .take(height as usize)
            {
                pixels.extend_from_slice(&row[..(width * 4) as usize]);
            }
        }
        buffer.unmap();
        if swap_red_blue {
            pixels.chunks_exact_mut(4).for_each(|p| p.swap(0, 2));
        }
        image::RgbaImage::from_raw(width, height, pixels).ok_or_else(|| {
            RenderError::Readback("pixel count does not match the image size".into())
        })
    }
}

/// `COMPLIANCE_MSAA` when it is 1 or 4; any other value set is ignored with
/// a warning on stderr naming it (once per process), `None` when unset.
pub fn msaa_from_env() -> Option<u32> {
    let raw = std::env::var_os("COMPLIANCE_MSAA")?;
    let text = raw.to_string_lossy();
    match text.trim().parse::<u32>() {
        Ok(n @ (1 | 4)) => Some(n),
        _ => {
            static WARNED: std::sync::Once = std::sync::Once::new();
            WARNED.call_once(|| {
                let shown: String = text.chars().take(40).collect();
                // A closed or full stderr is no reason to stop.
                let _ = std::io::Write::write_all(
                    &mut std::io::stderr(),
                    format!(
                        "warning: COMPLIANCE_MSAA={} ignored: it must be 1 or 4\n",
                        compliance_sim::text::escape(&shown)
                    )
                    .as_bytes(),
                );
            });
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_256_bytes() {
        assert_eq!(padded_bytes_per_row(1), 256);
        assert_eq!(padded_bytes_per_row(64), 256);
        assert_eq!(padded_bytes_per_row(65), 512);
        assert_eq!(padded_bytes_per_row(640), 2560);
        assert_eq!(padded_bytes_per_row(1280), 5120);
    }

    #[test]
    fn adapters_are_chosen_by_name_then_by_type() {
        use wgpu::DeviceType::*;
        let found = [
            ("llvmpipe (LLVM 15.0.6, 256 bits)".to_string(), Cpu),
            ("NVIDIA GeForce RTX 4090".to_string(), DiscreteGpu),
            ("Intel(R) UHD Graphics 770".to_string(), IntegratedGpu),
        ];
        assert_eq!(adapter_order(&found, None), Ok(vec![1, 2, 0]));
        assert_eq!(adapter_order(&found, Some("  ")), Ok(vec![1, 2, 0]));
        assert_eq!(adapter_order(&found, Some("LLVMpipe")), Ok(vec![0]));
        assert_eq!(adapter_order(&found, Some("intel")), Ok(vec![2]));
        let err = adapter_order(&found, Some("radeon")).unwrap_err();
        assert!(err.contains("llvmpipe") && err.contains("RTX"), "{err}");
        assert_eq!(adapter_order(&[], None), Ok(vec![]));
    }
}
