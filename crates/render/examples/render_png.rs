//! Renders one scenario at one time to a PNG, headless.
//!
//! `cargo run --release -p compliance-render --example render_png -- fig7 20 out.png [640 360 [distance yaw pitch target_z]]`

use compliance_render::{Gpu, OrbitCamera};
use compliance_sim::{Scenario, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map(String::as_str).unwrap_or("fig7");
    let t: f64 = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(20.0);
    let out = args.get(2).map(String::as_str).unwrap_or("frame.png");
    let width: u32 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(640);
    let height: u32 = args.get(4).map(|s| s.parse()).transpose()?.unwrap_or(360);

    // Optional camera: distance (m), yaw, pitch (rad), target z (m).
    let mut camera = OrbitCamera::default();
    let num = |i: usize| args.get(i).and_then(|s| s.parse::<f32>().ok());
    if let Some(d) = num(5) {
        camera.distance_m = d;
    }
    if let Some(y) = num(6) {
        camera.yaw_rad = y;
    }
    if let Some(p) = num(7) {
        camera.pitch_rad = p;
    }
    if let Some(z) = num(8) {
        camera.target.z = z;
    }

    let mut sim = Simulation::new(Scenario::load(name)?);
    sim.run_until(t);
    let snapshot = sim.snapshot();
    let gpu = Gpu::headless()?;
    eprintln!("adapter: {}", gpu.describe());
    let mut renderer = gpu.renderer(4)?;
    let start = std::time::Instant::now();
    let image = gpu.render_rgba(&mut renderer, &snapshot, &camera, width, height)?;
    eprintln!(
        "rendered {width}x{height} in {:.1} ms",
        start.elapsed().as_secs_f64() * 1e3
    );
    image.save(out)?;
    Ok(())
}
