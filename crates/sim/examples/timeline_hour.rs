//! Measures the session timeline over one simulated hour: the memory it
//! holds (its own count and the process's resident set) and the latency of
//! rebuilding a scrubbed-to tick's snapshot (median and 95th percentile of
//! 2000 seeded random seeks), as the app does on every scrubbed frame.
//!
//! `cargo run --release -p compliance-sim --example timeline_hour [HOURS]`

use std::time::Instant;

use compliance_sim::Simulation;
use compliance_sim::run::timeline::{DEFAULT_CAPACITY_TICKS, Timeline};
use compliance_sim::study::soak::soak_scenario;
use rand::{Rng, SeedableRng};

fn rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1)?.parse::<f64>().ok())
        .map_or(f64::NAN, |pages| pages * 4096.0 / 1048576.0)
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let hours: f64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1.0);
    let mut sim = Simulation::new(soak_scenario(1));
    let ticks = (hours * 3600.0 / sim.sample_period_s()).round() as u64;
    let rss_start = rss_mib();
    let mut timeline = Timeline::new(&sim, DEFAULT_CAPACITY_TICKS);
    timeline.push_sim(&mut sim);
    let started = Instant::now();
    let mut push_s = 0.0;
    for _ in 0..ticks {
        sim.tick();
        let t = Instant::now();
        timeline.push_sim(&mut sim);
        push_s += t.elapsed().as_secs_f64();
    }
    let wall = started.elapsed().as_secs_f64();
    let rss_end = rss_mib();
    println!(
        "simulated {:.0} s ({ticks} ticks) in {wall:.1} s wall; storing a tick {:.2} us",
        sim.time_s(),
        push_s / ticks as f64 * 1e6
    );
    println!(
        "timeline: {} ticks stored (capacity {DEFAULT_CAPACITY_TICKS}), {} B per tick, \
         counted {:.1} MiB ({} grids, {} fault sets); process RSS {rss_start:.1} -> {rss_end:.1} MiB (+{:.1} MiB)",
        timeline.len(),
        Timeline::bytes_per_tick(),
        timeline.heap_bytes() as f64 / 1048576.0,
        timeline.interned().0,
        timeline.interned().1,
        rss_end - rss_start
    );
    let (t0, t1) = timeline.span_s().expect("not empty");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let mut lat_us = Vec::new();
    let mut trail_points = 0usize;
    for _ in 0..2000 {
        let t_s = rng.random_range(t0..=t1);
        let t = Instant::now();
        let i = timeline.index_at(t_s).expect("not empty");
        let s = timeline.snapshot(i).expect("stored");
        lat_us.push(t.elapsed().as_secs_f64() * 1e6);
        trail_points += s.trail_world_m.len();
    }
    println!(
        "scrub (seek + rebuild the snapshot, trail of {} points on average): median {:.1} us, p95 {:.1} us",
        trail_points / 2000,
        percentile(&mut lat_us, 0.5),
        percentile(&mut lat_us, 0.95)
    );
}
