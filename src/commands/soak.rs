//! `compliance-display soak`: long simulated run with a seeded random fingertip.

use anyhow::{Result, bail};
use compliance_sim::study::soak::soak;
use indicatif::{ProgressBar, ProgressStyle};

/// Most the resident set may grow from 10 % of a soak to its end (bytes).
const MAX_RSS_GROWTH_BYTES: u64 = 2 << 20;

/// Shortest soak (simulated s).
const MIN_SOAK_S: f64 = 10.0;

/// Resident set size of this process (bytes), from /proc (Linux).
pub fn rss_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

/// Runs `hours` of simulated time and prints the bounds seen; fails when unhealthy.
pub fn run(hours: f64, seed: u64) -> Result<()> {
    // Below 10 s of simulated time the run holds too few ticks and targets
    // (a new one every 1.5 s) for its bounds to mean anything.
    let min_hours = MIN_SOAK_S / 3600.0;
    if !hours.is_finite() || hours < min_hours || hours > 24.0 {
        bail!("--hours must be between {min_hours:.5} (10 s) and 24, got {hours}");
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let rss_start = rss_bytes();
    let mut rss_mid = None;
    let started = std::time::Instant::now();
    let report = soak(hours * 3600.0, seed, |f| {
        bar.set_position((f * 1000.0) as u64);
        if f >= 0.1 && rss_mid.is_none() {
            rss_mid = rss_bytes();
        }
    });
    bar.finish_and_clear();
    let rss_end = rss_bytes();
    let wall = started.elapsed().as_secs_f64();
    let mib = |b: Option<u64>| {
        b.map(|b| format!("{:.1} MiB", b as f64 / 1048576.0))
            .unwrap_or_else(|| "n/a".into())
    };
    println!(
        "simulated        {:.0} s ({} ticks) in {:.1} s wall ({:.0}x real time)",
        report.simulated_s,
        report.ticks,
        wall,
        report.simulated_s / wall
    );
    println!(
        "pressure         max |p| {:.1} kPa of {:.1} kPa allowed",
        report.max_pressure_pa * 1e-3,
        report.pressure_bound_pa * 1e-3
    );
    println!(
        "stroke           {:.2} .. {:.2} mm",
        report.stroke_seen_m[0] * 1e3,
        report.stroke_seen_m[1] * 1e3
    );
    println!(
        "force            max |f_true| {:.2} N, max |f_est| {:.2} N",
        report.max_force_true_n, report.max_force_est_n
    );
    println!(
        "non-finite       {}",
        if report.non_finite { "YES" } else { "none" }
    );
    println!("numerical resets {}", report.numerical_resets);
    match report.first_fault {
        None => println!("faults detected none"),
        Some((t, f)) => println!(
            "faults detected  {} ticks, first at {t:.2} s: {}",
            report.fault_ticks,
            f.code()
        ),
    }
    println!(
        "memory (RSS)     start {}, at 10 % {}, end {}",
        mib(rss_start),
        mib(rss_mid),
        mib(rss_end)
    );
    if !report.healthy() {
        // Name each failed condition (a fault detected or a numerical reset
        // fails the soak although every printed bound holds).
        let mut why = Vec::new();
        if report.non_finite {
            why.push("a state became non-finite".to_string());
        }
        if report.numerical_resets > 0 {
            why.push(format!(
                "{} numerical resets (0 allowed)",
                report.numerical_resets
            ));
        }
        if report.fault_ticks > 0 {
            why.push(format!(
                "the fault detector fired on {} ticks with no fault injected (0 allowed)",
                report.fault_ticks
            ));
        }
        if report.max_pressure_pa > report.pressure_bound_pa + 1e-9 {
            why.push("a pressure beyond its bound".to_string());
        }
        bail!("soak failed: {}", why.join("; "));
    }
    // Flat memory: what the run holds is fixed-size (trail, history), so
    // from 10 % of the run to its end the resident set may grow by at most
    // the allocator's slack.
    if let (Some(mid), Some(end)) = (rss_mid, rss_end)
        && end > mid + MAX_RSS_GROWTH_BYTES
    {
        bail!(
            "soak failed: memory grew from {} at 10 % to {} at the end (more than {} MiB)",
            mib(rss_mid),
            mib(rss_end),
            MAX_RSS_GROWTH_BYTES >> 20
        );
    }
    Ok(())
}
