//! `compliance-display render`: simulate to a time and write one frame as PNG.

use std::path::Path;

use anyhow::{Result, bail};
use compliance_sim::run::replay::LoggedRun;
use compliance_sim::{Scenario, Simulation};

use super::headless::{open_gpu, png_bytes, sample_count};
use super::view::ViewArgs;
use crate::output::{Named, check_paths, write_atomic};

/// Longest simulated time `render` accepts (s): beyond it the run would take minutes.
pub const MAX_TIME_S: f64 = 36_000.0;

/// Checks a simulated time given on the command line.
pub fn check_time(time_s: f64) -> Result<()> {
    if !time_s.is_finite() || time_s < 0.0 {
        bail!("--time must be a finite, non-negative number of seconds, got {time_s}");
    }
    if time_s > MAX_TIME_S {
        bail!("--time {time_s} s is beyond the {MAX_TIME_S} s limit");
    }
    Ok(())
}

/// Renders `scenario` at `time_s` into `out`; with `replay`, the logged
/// run's row at `time_s` instead (drawn with `scenario`, or the built-in
/// named like the CSV).
pub fn run(
    scenario: Option<&str>,
    replay: Option<&Path>,
    time_s: f64,
    size: (u32, u32),
    out: &Path,
    view: &ViewArgs,
) -> Result<()> {
    check_time(time_s)?;
    if out
        .file_name()
        .is_some_and(|n| n.eq_ignore_ascii_case(".png"))
    {
        bail!(
            "{}: --out names no file, only the extension: give a name, e.g. frame.png",
            compliance_sim::text::path(out)
        );
    }
    if out
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.eq_ignore_ascii_case("png"))
        != Some(true)
    {
        bail!("{}: --out must end in .png", out.display());
    }
    let mut inputs: Vec<Named> = scenario
        .and_then(crate::output::scenario_input)
        .map(|p| Named::new("--scenario", p))
        .into_iter()
        .collect();
    inputs.extend(replay.map(|p| Named::new("--replay", p)));
    check_paths(&inputs, &[Named::new("--out", out)], None)?;
    let snapshot = match replay {
        Some(csv) => {
            let run = LoggedRun::open(csv, scenario)?;
            let (t0, t1) = run.span_s();
            if time_s < t0 - 1e-9 || time_s > t1 + 1e-9 {
                bail!(
                    "{}: --time {time_s} s is outside the logged run ({t0:.3}..{t1:.3} s)",
                    csv.display()
                );
            }
            run.snapshot_at(time_s)
                .ok_or_else(|| anyhow::anyhow!("{}: no row at {time_s} s", csv.display()))?
        }
        None => {
            let loaded = Scenario::load(scenario.unwrap_or("fig7"))?;
            if time_s > loaded.duration_s {
                bail!(
                    "--time {} s is past the end of {} ({} s); choose a time within the run",
                    compliance_sim::text::num(time_s),
                    loaded.name,
                    compliance_sim::text::num(loaded.duration_s)
                );
            }
            let mut sim = Simulation::new(loaded);
            sim.run_until(time_s);
            sim.snapshot()
        }
    };
    let gpu = open_gpu()?;
    let mut renderer = gpu.renderer(sample_count(&gpu))?;
    renderer.set_map_inset(view.map);
    let image = gpu.render_rgba(
        &mut renderer,
        &snapshot,
        &view.camera(&snapshot),
        size.0,
        size.1,
    )?;
    write_atomic(out, &png_bytes(&image)?)?;
    println!(
        "wrote {} ({}x{}, t = {:.2} s{}, {})",
        out.display(),
        size.0,
        size.1,
        snapshot.time_s,
        replay.map_or(String::new(), |p| format!(
            ", replayed from {}",
            p.display()
        )),
        gpu.describe()
    );
    Ok(())
}
