//! `cargo bench --bench serve`: `compliance-display serve` at 1280x720 on
//! this machine's adapter (lavapipe here), measured from real WebSocket
//! clients: delivered frames per second per client for 1, 4 and 8 clients,
//! input-to-frame latency (an input's send to the first frame whose header
//! reflects it) p50/p95, the simulation's real-time factor, and the
//! server's resident memory while clients join and leave.
//!
//! BENCH_CLIENTS (default 1,4,8) the client counts, BENCH_SECONDS
//! (default 15) each count's window,
//! BENCH_CHURN_SECONDS (default 600) the joining-and-leaving phase,
//! BENCH_PAUSED_SECONDS (default 0) a phase drawing while paused,
//! BENCH_IDLE_SECONDS (default 90) the no-client baseline before it,
//! BENCH_FPS (default 30) the server's frame cap, BENCH_SIZE (1280x720).
//! Not a test: it prints a table (docs/PERFORMANCE.md, "Serving to browsers").

#[path = "../tests/support/serve_client.rs"]
mod serve_client;

use std::collections::HashMap;
use std::time::{Duration, Instant};

use serve_client::{Got, Server, next, send};

const BIN: &str = env!("CARGO_BIN_EXE_compliance-display");

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Least-squares slope of (x, y) pairs.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    num / den
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

/// What one client saw in a window.
#[derive(Debug, Default)]
struct Seen {
    frames: u64,
    bytes: u64,
    latencies_ms: Vec<f64>,
}

/// A client reading (and acknowledging) for `secs`; with `drive`, it also
/// drags the fingertip (a press, then a move every 100 ms) and times each
/// move until a frame reflects it.
async fn client(server: &Server, secs: f64, drive: bool, size: (u32, u32)) -> Seen {
    let mut ws = server.connect().await;
    let mut seen = Seen::default();
    let mut sent: HashMap<u64, Instant> = HashMap::new();
    let (cx, cy) = (size.0 as f64 * 0.5, size.1 as f64 * 0.45);
    let mut n = 0u64;
    let mut next_input = Instant::now();
    let start = Instant::now();
    let end = start + Duration::from_secs_f64(secs);
    // Frames before the first full second are left out (connecting, first encode).
    let warm = start + Duration::from_secs(1);
    let mut last_reflected = 0;
    while Instant::now() < end {
        if drive && Instant::now() >= next_input {
            n += 1;
            let a = n as f64 * 0.2;
            let kind = if n == 1 { "down" } else { "move" };
            let msg = serde_json::json!({"type": "pointer", "n": n, "kind": kind,
                "x": cx + 30.0 * a.cos(), "y": cy + 30.0 * a.sin(), "button": 0});
            send(&mut ws, &msg).await;
            sent.insert(n, Instant::now());
            next_input += Duration::from_millis(100);
        }
        let wait = if drive {
            next_input
                .saturating_duration_since(Instant::now())
                .max(Duration::from_millis(1))
        } else {
            end.saturating_duration_since(Instant::now())
        };
        match next(&mut ws, wait, true).await {
            Some(Got::Frame(f)) => {
                if f.received >= warm {
                    seen.frames += 1;
                    seen.bytes += f.image.len() as u64;
                }
                for k in (last_reflected + 1)..=f.input {
                    if let Some(t) = sent.remove(&k)
                        && k > 1
                        && f.received >= warm
                    {
                        seen.latencies_ms.push((f.received - t).as_secs_f64() * 1e3);
                    }
                }
                last_reflected = last_reflected.max(f.input);
            }
            Some(Got::Closed) => panic!("the server closed a client"),
            _ => {}
        }
    }
    if drive {
        let up = serde_json::json!({"type": "pointer", "n": n + 1, "kind": "up", "x": cx, "y": cy, "button": 0});
        send(&mut ws, &up).await;
    }
    seen
}

/// Drawing without the timeline growing: one client pauses the simulation
/// (Space) and then moves the pointer every 50 ms, so every frame is drawn
/// but no tick is stored; RSS sampled every 5 s. Resumes at the end.
async fn paused_drawing(server: &Server, secs: f64) {
    let mut ws = server.connect().await;
    serve_client::next_frame(&mut ws, Duration::from_secs(60)).await;
    let mut n = 0;
    for down in [true, false] {
        n += 1;
        send(
            &mut ws,
            &serde_json::json!({"type": "key", "n": n, "key": " ", "down": down}),
        )
        .await;
    }
    let start = Instant::now();
    let (mut samples, mut frames) = (Vec::new(), 0u64);
    let mut next_sample = start;
    while start.elapsed().as_secs_f64() < secs {
        n += 1;
        let x = 300.0 + 200.0 * ((n as f64) * 0.05).sin();
        send(
            &mut ws,
            &serde_json::json!({"type": "pointer", "n": n, "kind": "move", "x": x, "y": 600.0}),
        )
        .await;
        if let Some(Got::Frame(_)) = next(&mut ws, Duration::from_millis(50), true).await {
            frames += 1;
        }
        if Instant::now() >= next_sample {
            samples.push((
                start.elapsed().as_secs_f64(),
                server.rss_kb().unwrap_or(0) as f64 / 1024.0,
            ));
            next_sample += Duration::from_secs(5);
        }
    }
    let t = server.state()["t_s"].clone();
    println!(
        "\npaused, drawing for {secs:.0} s ({frames} frames, t_s {t}): RSS {:.1} -> {:.1} MB, slope {:.1} kB/s",
        samples.first().map_or(0.0, |v| v.1),
        samples.last().map_or(0.0, |v| v.1),
        slope(&samples) * 1024.0
    );
    for down in [true, false] {
        n += 1;
        send(
            &mut ws,
            &serde_json::json!({"type": "key", "n": n, "key": " ", "down": down}),
        )
        .await;
    }
}

#[tokio::main(flavor = "multi_thread", worker_threads = 4)]
async fn main() {
    // `cargo bench` passes --bench; nothing else is taken from the command line.
    let secs = env_f64("BENCH_SECONDS", 15.0);
    let churn_s = env_f64("BENCH_CHURN_SECONDS", 600.0);
    let fps = std::env::var("BENCH_FPS").unwrap_or_else(|_| "30".into());
    let size = std::env::var("BENCH_SIZE").unwrap_or_else(|_| "1280x720".into());
    let (w, h) = size.split_once('x').expect("WxH");
    let size_px: (u32, u32) = (w.parse().expect("width"), h.parse().expect("height"));
    let server = Server::start(
        BIN,
        &["--size", &size, "--fps", &fps, "--max-clients", "16"],
    )
    .expect("a GPU adapter");
    println!(
        "serve bench: {size}, --fps {fps}, {secs} s per client count (the first second left out)"
    );
    println!(
        "| clients | fps per client (min / mean) | kB per frame | latency p50 / p95 (ms, client 1 driving) | real-time factor | RSS at start -> end (MB) |"
    );
    println!("|---|---|---|---|---|---|");
    let counts: Vec<usize> = std::env::var("BENCH_CLIENTS")
        .unwrap_or_else(|_| "1,4,8".into())
        .split(',')
        .filter_map(|c| c.trim().parse().ok())
        .collect();
    for count in counts {
        let t0_state = server.state();
        let rss0 = server.rss_kb().unwrap_or(0) as f64 / 1024.0;
        let wall0 = Instant::now();
        let tasks: Vec<_> = (0..count)
            .map(|i| {
                let server = &server;
                async move { client(server, secs, i == 0, size_px).await }
            })
            .collect();
        let seen = futures_util::future::join_all(tasks).await;
        let state = server.state();
        let sim_dt = state["t_s"].as_f64().unwrap_or(0.0) - t0_state["t_s"].as_f64().unwrap_or(0.0);
        let rtf = sim_dt / wall0.elapsed().as_secs_f64();
        let counted = secs - 1.0;
        let per: Vec<f64> = seen.iter().map(|s| s.frames as f64 / counted).collect();
        let min = per.iter().copied().fold(f64::INFINITY, f64::min);
        let mean = per.iter().sum::<f64>() / per.len() as f64;
        let frames: u64 = seen.iter().map(|s| s.frames).sum();
        let kb = seen.iter().map(|s| s.bytes).sum::<u64>() as f64 / frames.max(1) as f64 / 1024.0;
        let mut lat = seen[0].latencies_ms.clone();
        lat.sort_by(f64::total_cmp);
        println!(
            "| {count} | {min:.1} / {mean:.1} | {kb:.0} | {:.0} / {:.0} ({} inputs) | {rtf:.3} | {rss0:.1} -> {:.1} |",
            percentile(&lat, 0.5),
            percentile(&lat, 0.95),
            lat.len(),
            server.rss_kb().unwrap_or(0) as f64 / 1024.0
        );
        tokio::time::sleep(Duration::from_millis(500)).await;
    }
    let paused_s = env_f64("BENCH_PAUSED_SECONDS", 0.0);
    if paused_s > 0.0 {
        paused_drawing(&server, paused_s).await;
    }
    if churn_s <= 0.0 {
        return;
    }
    // The baseline: no client at all (the simulation runs, nothing is drawn).
    // The app's timeline keeps every tick of the session (up to 66 min, as in
    // the window), so resident memory grows with simulated time by design;
    // what clients add is the churn's slope minus this one.
    let idle_s = env_f64("BENCH_IDLE_SECONDS", 90.0);
    tokio::time::sleep(Duration::from_secs(6)).await; // the last clients leave
    let idle_start = Instant::now();
    let mut idle = Vec::new();
    while idle_start.elapsed().as_secs_f64() < idle_s {
        idle.push((
            idle_start.elapsed().as_secs_f64(),
            server.rss_kb().unwrap_or(0) as f64 / 1024.0,
        ));
        tokio::time::sleep(Duration::from_secs(5)).await;
    }
    println!(
        "\nno clients for {idle_s:.0} s: RSS {:.1} -> {:.1} MB, slope {:.1} kB/s",
        idle.first().map_or(0.0, |v| v.1),
        idle.last().map_or(0.0, |v| v.1),
        slope(&idle) * 1024.0
    );
    // Joining and leaving: every 3 s a few clients come or go (1 to 8 at
    // once), each reading for 2 to 8 s; RSS sampled every 15 s.
    println!("\njoining and leaving for {churn_s:.0} s: elapsed s, clients, RSS MB, t_s");
    let start = Instant::now();
    let mut rss = Vec::new();
    let mut rng: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut rand = move |m: u64| {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng % m
    };
    let mut next_sample = start;
    let mut handles = Vec::new();
    let addr = server.addr.clone();
    while start.elapsed().as_secs_f64() < churn_s {
        handles.retain(|h: &tokio::task::JoinHandle<()>| !h.is_finished());
        let joining = 1 + rand(3);
        for _ in 0..joining {
            if handles.len() >= 8 {
                break;
            }
            let stay = 2.0 + rand(7) as f64;
            let url = format!("ws://{addr}/ws");
            handles.push(tokio::spawn(async move {
                let Ok(mut ws) = serve_client::connect(&url, None).await else {
                    return;
                };
                let end = Instant::now() + Duration::from_secs_f64(stay);
                while Instant::now() < end {
                    if let Some(Got::Closed) = next(&mut ws, Duration::from_millis(500), true).await
                    {
                        break;
                    }
                }
            }));
        }
        if Instant::now() >= next_sample {
            let mb = server.rss_kb().unwrap_or(0) as f64 / 1024.0;
            let state = server.state();
            println!(
                "{:.0}, {}, {mb:.1}, {:.1}",
                start.elapsed().as_secs_f64(),
                state["clients"],
                state["t_s"]
            );
            rss.push((start.elapsed().as_secs_f64(), mb));
            next_sample += Duration::from_secs(15);
        }
        tokio::time::sleep(Duration::from_secs(3)).await;
    }
    for h in handles {
        let _ = h.await;
    }
    if let (Some(first), Some(last)) = (rss.first(), rss.last()) {
        let max = rss.iter().map(|v| v.1).fold(0.0, f64::max);
        println!(
            "RSS over {churn_s:.0} s of joining and leaving: first {:.1} MB, last {:.1} MB, max {max:.1} MB; slope {:.1} kB/s ({} samples; without clients: {:.1} kB/s)",
            first.1,
            last.1,
            slope(&rss) * 1024.0,
            rss.len(),
            slope(&idle) * 1024.0
        );
    }
}
