//! Frame time of headless rendering: render + readback at 1280x720 and
//! 640x360, and PNG encoding of a frame, as medians.
//!
//! `cargo bench -p compliance-render --bench render`. Samples per pixel are
//! the adapter's recommendation (4 on GPUs, 1 on llvmpipe) unless
//! `BENCH_MSAA=1` or `BENCH_MSAA=4` says otherwise. `BENCH_PASSES=1` adds
//! what each pass costs: the median frame time with that pass left out,
//! measured interleaved with full frames so that a busy machine skews both
//! alike. `BENCH_SIZES=739x494,...` measures other sizes (that one is the
//! desktop app's 3D view in a 1280x720 window). Each size also prints the
//! device's mesh triangles per frame at the level of detail chosen for it.
//! Without a GPU adapter it prints a warning and exits successfully.

use std::time::{Duration, Instant};

use compliance_render::mesh::{self, Shape};
use compliance_render::{Gpu, OrbitCamera, Passes, device_model, renderer};
use compliance_sim::{Scenario, Simulation, Snapshot};

const WARM_UP: usize = 3;
const FRAMES: usize = 30;

fn median(mut samples: Vec<Duration>) -> Duration {
    samples.sort();
    samples[samples.len() / 2]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Triangles of the device's meshes per frame (opaque and translucent) at
/// an image `height` tall, as the renderer's level of detail picks them, and
/// the number of trail tubes among the parts.
fn scene_triangles(
    snapshot: &Snapshot,
    camera: &OrbitCamera,
    height: u32,
    samples_per_pixel: u32,
) -> String {
    let parts = device_model::build(snapshot, camera);
    let max_error_px = mesh::max_silhouette_error_px(samples_per_pixel);
    let (_, batches) = renderer::draw_list(&parts, camera, height, max_error_px);
    let mut triangles = [0usize; 2];
    for b in &batches {
        let per_instance = b.shape.mesh_with(b.segments).indices.len() / 3;
        triangles[b.translucent as usize] += per_instance * b.instances.len();
    }
    let tubes = parts.iter().filter(|p| p.shape == Shape::Tube).count();
    format!(
        "mesh triangles: {} opaque, {} translucent ({} tubes)",
        triangles[0], triangles[1], tubes
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // `cargo bench` passes `--bench`; a plain `cargo test --benches` passes
    // nothing we need to honour beyond running quickly.
    let quick = std::env::args().any(|a| a == "--test");
    let gpu = match Gpu::headless() {
        Ok(gpu) => gpu,
        Err(e) => {
            eprintln!("WARNING: render bench SKIPPED: no GPU adapter ({e})");
            return Ok(());
        }
    };
    println!("adapter: {}", gpu.describe());
    let mut sim = Simulation::new(Scenario::load("fig7")?);
    sim.run_until(20.0);
    let snapshot = sim.snapshot();
    // The default view of `render` and the app.
    let camera = compliance_render::View::Iso.camera(&snapshot);
    let samples_per_pixel: u32 = std::env::var("BENCH_MSAA")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| gpu.recommended_sample_count());
    let per_pass = std::env::var("BENCH_PASSES").is_ok_and(|v| v == "1");
    let mut renderer = gpu.renderer(samples_per_pixel)?;
    let frames = if quick { 2 } else { FRAMES };

    let mut last = None;
    // BENCH_SIZES=WxH,WxH replaces the two standard sizes (e.g. the app's 3D view).
    let sizes: Vec<(u32, u32)> = match std::env::var("BENCH_SIZES") {
        Ok(list) => list
            .split(',')
            .filter_map(|s| {
                let (w, h) = s.trim().split_once('x')?;
                Some((w.parse().ok()?, h.parse().ok()?))
            })
            .collect(),
        Err(_) => vec![(1280, 720), (640, 360)],
    };
    for (width, height) in sizes {
        for _ in 0..WARM_UP {
            gpu.render_rgba(&mut renderer, &snapshot, &camera, width, height)?;
        }
        let mut samples = Vec::with_capacity(frames);
        for _ in 0..frames {
            let start = Instant::now();
            let image = gpu.render_rgba(&mut renderer, &snapshot, &camera, width, height)?;
            samples.push(start.elapsed());
            if width == 1280 {
                last = Some(image);
            }
        }
        let m = median(samples);
        println!(
            "  {}",
            scene_triangles(&snapshot, &camera, height, samples_per_pixel)
        );
        println!(
            "render+readback {width}x{height} {samples_per_pixel}x MSAA: median {:.2} ms ({:.1} fps) over {frames} frames",
            ms(m),
            1.0 / m.as_secs_f64()
        );

        if per_pass {
            // Round robin over "all passes" and "all but one", so load from
            // elsewhere on the machine lands on every variant alike.
            let variants: Vec<(&str, Passes)> = std::iter::once(("(none left out)", Passes::ALL))
                .chain(Passes::NAMES.iter().map(|&n| (n, Passes::ALL.without(n))))
                .chain(std::iter::once(("(all left out)", Passes::NONE)))
                .collect();
            let mut times = vec![Vec::with_capacity(frames); variants.len()];
            for _ in 0..frames.div_ceil(3) {
                for (k, (_, passes)) in variants.iter().enumerate() {
                    renderer.set_passes(*passes);
                    gpu.render_rgba(&mut renderer, &snapshot, &camera, width, height)?;
                    for _ in 0..3 {
                        let start = Instant::now();
                        gpu.render_rgba(&mut renderer, &snapshot, &camera, width, height)?;
                        times[k].push(start.elapsed());
                    }
                }
            }
            renderer.set_passes(Passes::ALL);
            let full = ms(median(times[0].clone()));
            println!("  per pass at {width}x{height}: median frame without it, and the difference");
            for ((name, _), t) in variants.iter().zip(times) {
                let m = ms(median(t));
                println!("    {name:<16} {m:7.2} ms  {:+7.2} ms", m - full);
            }
        }
    }

    if let Some(image) = last {
        let mut samples = Vec::with_capacity(frames);
        let mut bytes = 0;
        for _ in 0..frames.min(10) {
            let mut out = std::io::Cursor::new(Vec::new());
            let start = Instant::now();
            image.write_to(&mut out, image::ImageFormat::Png)?;
            samples.push(start.elapsed());
            bytes = out.get_ref().len();
        }
        println!(
            "PNG encode 1280x720: median {:.2} ms ({} KiB)",
            ms(median(samples)),
            bytes / 1024
        );
    }
    Ok(())
}
