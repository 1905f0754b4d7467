//! `render`: one frame of a simulation or snapshot, headless, as an RGBA array.

use std::sync::Mutex;

use compliance_render::{CameraChoice, Gpu, Renderer, View};
use numpy::PyArray3;
use numpy::ndarray::Array3;
use pyo3::exceptions::{PyRuntimeError, PyTypeError};
use pyo3::prelude::*;

use crate::errors::bad_argument;
use crate::simulation::{PySimulation, PySnapshot};

/// The headless GPU and its renderer, opened on the first `render` and kept
/// (opening an adapter takes longer than drawing a frame).
struct Headless {
    gpu: Gpu,
    renderer: Renderer,
}

static HEADLESS: Mutex<Option<Headless>> = Mutex::new(None);

/// Opens the GPU if it is not open yet: a `RuntimeError` when there is no adapter.
fn open(slot: &mut Option<Headless>) -> Result<&mut Headless, String> {
    if slot.is_none() {
        let gpu =
            Gpu::headless().map_err(|e| format!("no GPU adapter for headless rendering: {e}"))?;
        let renderer = gpu
            .renderer(gpu.sample_count_from_env())
            .map_err(|e| format!("cannot make a renderer on {}: {e}", gpu.describe()))?;
        *slot = Some(Headless { gpu, renderer });
    }
    slot.as_mut().ok_or_else(|| "GPU slot empty".to_string())
}

/// Runs `f` with the process's headless GPU and renderer (opened on first
/// use), holding their lock: an `Err` with the message when there is no
/// adapter. Call it with the GIL released.
pub(crate) fn with_headless<R>(f: impl FnOnce(&Gpu, &mut Renderer) -> R) -> Result<R, String> {
    let mut slot = HEADLESS
        .lock()
        .map_err(|_| "the GPU lock is poisoned".to_string())?;
    let hl = open(&mut slot)?;
    Ok(f(&hl.gpu, &mut hl.renderer))
}

/// The camera of `view` (`iso`, `top`, `side`, `contact`) or of an orbit
/// (azimuth deg, elevation deg, distance mm) around the iso target.
pub(crate) fn camera_choice(view: &str, orbit: Option<(f32, f32, f32)>) -> PyResult<CameraChoice> {
    Ok(match orbit {
        Some((a, e, d)) => CameraChoice::parse_orbit(&format!("{a},{e},{d}"))
            .map_err(|e| bad_argument("camera", e))?,
        None => CameraChoice::View(View::parse(view).map_err(|e| bad_argument("view", e))?),
    })
}

/// Renders one frame headless and returns it as an (h, w, 4) uint8 RGBA array
/// (sRGB), the pixels `compliance-display render` writes for the same state.
///
/// `source` is a `Simulation` (its current state) or a `Snapshot`. `size` is
/// (width, height) in pixels; `view` one of `iso`, `top`, `side`, `contact`;
/// `camera` an orbit (azimuth_deg, elevation_deg, distance_mm) instead of a
/// view; `map=False` leaves out the field map inset. MSAA follows the CLI:
/// 4x on GPUs, 1x on software rasterisers, `COMPLIANCE_MSAA=1|4` overrides.
/// The GIL is released while drawing. Raises `RuntimeError` when there is no
/// GPU adapter (set `WGPU_BACKEND`/`WGPU_ADAPTER_NAME` to choose one).
#[pyfunction]
#[pyo3(signature = (source, size = (1280, 720), view = "iso", camera = None, map = true))]
pub fn render<'py>(
    py: Python<'py>,
    source: &Bound<'py, PyAny>,
    size: (u32, u32),
    view: &str,
    camera: Option<(f32, f32, f32)>,
    map: bool,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let snapshot = if let Ok(sim) = source.cast::<PySimulation>() {
        sim.borrow_mut().snapshot_now()
    } else if let Ok(snap) = source.cast::<PySnapshot>() {
        snap.borrow().inner.clone()
    } else {
        return Err(PyTypeError::new_err(
            "render: source must be a Simulation or a Snapshot",
        ));
    };
    let choice = camera_choice(view, camera)?;
    let (w, h) = size;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(bad_argument(
            "size",
            format!("({w}, {h}): each side must be 1..=16384 pixels"),
        ));
    }
    let pixels = py.detach(|| -> Result<Vec<u8>, String> {
        let mut slot = HEADLESS
            .lock()
            .map_err(|_| "the GPU lock is poisoned".to_string())?;
        let hl = open(&mut slot)?;
        hl.renderer.set_map_inset(map);
        let image = hl
            .gpu
            .render_rgba(&mut hl.renderer, &snapshot, &choice.camera(&snapshot), w, h)
            .map_err(|e| e.to_string())?;
        Ok(image.into_raw())
    });
    let pixels = pixels.map_err(PyRuntimeError::new_err)?;
    let array = Array3::from_shape_vec((h as usize, w as usize, 4), pixels)
        .map_err(|e| PyRuntimeError::new_err(format!("frame of unexpected size: {e}")))?;
    Ok(PyArray3::from_owned_array(py, array))
}

/// The headless adapter `render` uses, described (opens it if needed).
#[pyfunction]
pub fn adapter(py: Python<'_>) -> PyResult<String> {
    py.detach(|| {
        let mut slot = HEADLESS
            .lock()
            .map_err(|_| "the GPU lock is poisoned".to_string())?;
        Ok::<_, String>(open(&mut slot)?.gpu.describe())
    })
    .map_err(PyRuntimeError::new_err)
}
