//! `compliance-display serve` through its WebSocket (a real server process,
//! a Rust client): frames decode, an input's number comes back in a later
//! frame's header, a client that never reads does not slow another, bad
//! messages, a wrong token, a wrong Origin and one client too many are
//! refused while another client keeps receiving, SIGTERM ends it cleanly.
//! Needs a GPU adapter (lavapipe in CI), as the other headless tests do.

#[path = "support/serve_client.rs"]
mod serve_client;

use std::time::{Duration, Instant};

use futures_util::SinkExt;
use serve_client::{Got, Server, connect, count_frames, next, next_frame, send};
use tokio::sync::Mutex;
use tokio_tungstenite::tungstenite::Message;

const BIN: &str = env!("CARGO_BIN_EXE_compliance-display");

/// One server at a time: each renders on the CPU, and the frame-rate test
/// must not share the cores with another test's server.
static ONE_AT_A_TIME: Mutex<()> = Mutex::const_new(());

const FRAME_WAIT: Duration = Duration::from_secs(60);

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frames_decode_and_an_input_number_comes_back_in_a_later_frame() {
    let _one = ONE_AT_A_TIME.lock().await;
    let Some(server) = Server::start(BIN, &["--size", "640x400", "--fps", "15"]) else {
        return;
    };
    let mut ws = server.connect().await;
    let first = next_frame(&mut ws, FRAME_WAIT).await;
    let img = image::load_from_memory(&first.image).expect("the frame decodes");
    assert_eq!((img.width(), img.height()), (640, 400));
    let rgb = img.to_rgb8();
    let colours: std::collections::HashSet<_> = rgb.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() > 50,
        "a real frame, not a blank one: {} colours",
        colours.len()
    );
    assert_eq!(first.input, 0, "no input sent yet");

    // A press in the middle of the 3D view, a move, a release.
    let (x, y) = (320.0, 200.0);
    let sent_after = next_frame(&mut ws, FRAME_WAIT).await.number;
    for (n, kind) in [(41, "down"), (42, "move"), (43, "up")] {
        send(&mut ws, &serde_json::json!({"type": "pointer", "n": n, "kind": kind, "x": x, "y": y + 2.0 * (n - 41) as f64, "button": 0})).await;
    }
    let deadline = Instant::now() + FRAME_WAIT;
    let reflecting = loop {
        let f = next_frame(&mut ws, FRAME_WAIT).await;
        assert!(f.input <= 43, "only numbers this client sent: {}", f.input);
        if f.input == 43 {
            break f;
        }
        assert!(Instant::now() < deadline, "input 43 never came back");
    };
    assert!(
        reflecting.number > sent_after,
        "a later frame reflects the input"
    );
    assert!(reflecting.t_s > first.t_s, "simulated time advances");
    let state = server.state();
    for key in [
        "t_s",
        "pose",
        "target_mm",
        "fingertip_mm",
        "force_true_n",
        "force_est_n",
        "k_model_n_per_mm",
        "driver",
    ] {
        assert!(state.get(key).is_some(), "/api/state has {key}: {state}");
    }
    assert_eq!(state["clients"], 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_key_pauses_the_app_and_the_still_picture_comes_as_png() {
    let _one = ONE_AT_A_TIME.lock().await;
    let Some(server) = Server::start(BIN, &["--size", "640x400", "--fps", "15"]) else {
        return;
    };
    let mut ws = server.connect().await;
    let moving = next_frame(&mut ws, FRAME_WAIT).await;
    assert!(!moving.png, "JPEG while the simulation runs");
    // Space is the app's play / pause key.
    for (n, down) in [(1, true), (2, false)] {
        send(
            &mut ws,
            &serde_json::json!({"type": "key", "n": n, "key": " ", "down": down}),
        )
        .await;
    }
    let deadline = Instant::now() + FRAME_WAIT;
    let still = loop {
        let f = next_frame(&mut ws, FRAME_WAIT).await;
        if f.png && f.input >= 2 {
            break f;
        }
        assert!(Instant::now() < deadline, "no PNG after pausing");
    };
    let img =
        image::load_from_memory_with_format(&still.image, image::ImageFormat::Png).expect("a PNG");
    assert_eq!((img.width(), img.height()), (640, 400));
    let t0 = server.state()["t_s"].as_f64().expect("t_s");
    tokio::time::sleep(Duration::from_millis(600)).await;
    let t1 = server.state()["t_s"].as_f64().expect("t_s");
    assert_eq!(t0, t1, "paused: simulated time stands");
    // A window opened on the paused session gets the standing picture at
    // once, not at the next repaint a second later.
    let mut late = server.connect().await;
    let opened = Instant::now();
    next_frame(&mut late, FRAME_WAIT).await;
    assert!(
        opened.elapsed() < Duration::from_millis(500),
        "the latest frame at once: {:?}",
        opened.elapsed()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_never_acknowledges_gets_two_frames_then_is_dropped_after_5_s() {
    let _one = ONE_AT_A_TIME.lock().await;
    let Some(server) = Server::start(BIN, &["--size", "640x400", "--fps", "15"]) else {
        return;
    };
    let mut ws = server.connect().await;
    let start = Instant::now();
    let (mut frames, mut error, mut closed) = (0, None, None);
    while start.elapsed() < Duration::from_secs(20) && closed.is_none() {
        match next(&mut ws, Duration::from_secs(20), false).await {
            Some(Got::Frame(_)) => frames += 1,
            Some(Got::Text(v)) if v["type"] == "error" => error = Some(v["message"].to_string()),
            Some(Got::Text(_)) => {}
            Some(Got::Closed) | None => closed = Some(start.elapsed()),
        }
    }
    assert_eq!(frames, 2, "at most two unacknowledged frames");
    let closed = closed.expect("the stalled client was dropped");
    assert!(
        closed >= Duration::from_secs(5) && closed < Duration::from_secs(9),
        "dropped 5 s after its first unacknowledged frame: {closed:?}"
    );
    let error = error.expect("told why");
    assert!(error.contains("no frame acknowledged"), "{error}");
    assert_eq!(server.state()["clients"], 0);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_never_reads_does_not_slow_another_and_is_dropped() {
    let _one = ONE_AT_A_TIME.lock().await;
    // A rate the machine keeps even when loaded: what is measured is
    // whether the silent client takes frames from the reading one.
    let Some(server) = Server::start(BIN, &["--size", "640x400", "--fps", "8"]) else {
        return;
    };
    let mut a = server.connect().await;
    next_frame(&mut a, FRAME_WAIT).await;
    count_frames(&mut a, 1.0).await; // warm-up
    let mut ratios = Vec::new();
    for attempt in 0..3 {
        let alone = count_frames(&mut a, 5.0).await;
        // B opens the WebSocket and then never reads a byte (nor acknowledges).
        let silent = server.connect().await;
        let with_b = count_frames(&mut a, 5.0).await;
        let drawn = (with_b.last - with_b.first + 1).max(1);
        let coverage = with_b.frames as f64 / drawn as f64;
        let ratio = with_b.fps / alone.fps.max(1e-9);
        eprintln!(
            "attempt {attempt}: alone {:.2} fps, with a silent client {:.2} fps (ratio {ratio:.3}); A got {} of frames {}..={} ({coverage:.2})",
            alone.fps, with_b.fps, with_b.frames, with_b.first, with_b.last
        );
        assert!(alone.fps >= 2.0, "at least 2 fps alone: {alone:?}");
        assert!(
            coverage >= 0.9,
            "A received {coverage:.2} of the frames drawn while B was silent"
        );
        ratios.push(ratio);
        // B holds two frames unacknowledged; 5 s after the last it is dropped.
        let dropped_by = Instant::now() + Duration::from_secs(8);
        loop {
            count_frames(&mut a, 0.5).await;
            if server.state()["clients"] == 1 {
                break;
            }
            assert!(
                Instant::now() < dropped_by,
                "the silent client was not dropped after 5 s"
            );
        }
        drop(silent);
        if ratio >= 0.9 {
            break;
        }
    }
    let best = ratios.iter().copied().fold(0.0, f64::max);
    assert!(
        best >= 0.9,
        "a silent client lowered another's frame rate by more than 10 % in every attempt: {ratios:?}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_messages_wrong_token_origin_and_a_client_too_many_are_refused() {
    let _one = ONE_AT_A_TIME.lock().await;
    let Some(server) = Server::start(
        BIN,
        &[
            "--size",
            "640x400",
            "--fps",
            "10",
            "--host",
            "0.0.0.0",
            "--max-clients",
            "2",
        ],
    ) else {
        return;
    };
    let token = server
        .token
        .clone()
        .expect("a non-loopback host prints a token");
    assert_eq!(token.len(), 32, "128 bits as hex: {token}");
    // Watcher A counts frames on its own task all along.
    let mut a = server.connect().await;
    next_frame(&mut a, FRAME_WAIT).await;
    let watcher = tokio::spawn(async move {
        let mut frames = Vec::new();
        let end = Instant::now() + Duration::from_secs(600);
        while Instant::now() < end {
            match next(&mut a, Duration::from_secs(20), true).await {
                Some(Got::Frame(f)) => frames.push(f.received),
                Some(Got::Text(v)) if v["type"] == "bye" => break,
                Some(Got::Text(_)) => {}
                _ => break,
            }
        }
        frames
    });
    let mut b = server.connect().await;
    next_frame(&mut b, FRAME_WAIT).await;
    let started = Instant::now();
    let long = format!(
        r#"{{"type":"ack","frame":1,"pad":"{}"}}"#,
        "x".repeat(70 * 1024)
    );
    let cases: Vec<(&str, Message)> = vec![
        ("too long", Message::Text(long.into())),
        ("malformed", Message::Text("{not json".into())),
        (
            "malformed",
            Message::Text(r#"{"type":"pointer","n":1}"#.into()),
        ),
        (
            "malformed",
            Message::Text(r#"{"type":"pointer","n":1,"kind":"down","x":1e999,"y":1}"#.into()),
        ),
        (
            "unknown",
            Message::Text(r#"{"type":"format_disk","n":1}"#.into()),
        ),
        ("binary", Message::Binary(vec![1u8, 2, 3].into())),
    ];
    for (what, msg) in cases {
        b.send(msg).await.expect("sends");
        let reply = expect_error(&mut b).await;
        eprintln!("{what}: {reply}");
        let words = match what {
            "too long" => "bytes refused",
            "malformed" => "malformed",
            "unknown" => "unknown message type",
            _ => "binary",
        };
        assert!(reply.contains(words), "{what}: {reply}");
    }
    // A flood: far more than the rate allows, as fast as it goes.
    for i in 0..3000 {
        b.send(Message::Text(
            format!(r#"{{"type":"ack","frame":{i}}}"#).into(),
        ))
        .await
        .expect("sends");
    }
    let reply = expect_error(&mut b).await;
    assert!(reply.contains("too many messages"), "{reply}");
    // B is still served after all that.
    tokio::time::sleep(Duration::from_millis(1200)).await;
    next_frame(&mut b, FRAME_WAIT).await;

    let right = server.ws_url(Some(&token));
    assert_eq!(
        connect(&server.ws_url(None), None).await.err(),
        Some(403),
        "no token"
    );
    assert_eq!(
        connect(
            &server.ws_url(Some("0123456789abcdef0123456789abcdef")),
            None
        )
        .await
        .err(),
        Some(403),
        "wrong token"
    );
    assert_eq!(
        connect(&right, Some("http://evil.example")).await.err(),
        Some(403),
        "wrong Origin"
    );
    assert_eq!(
        connect(&right, None).await.err(),
        Some(503),
        "a third client beyond --max-clients 2"
    );
    let (status, _) = server.get("/api/state");
    assert_eq!(status, 403, "the state needs the token too");
    let ended = Instant::now();
    // The watcher kept receiving all along: frames in every second of it.
    drop(b);
    sigterm(&server);
    let frames = watcher.await.expect("watcher");
    let during: Vec<_> = frames
        .iter()
        .filter(|t| **t >= started && **t <= ended)
        .collect();
    let secs = (ended - started).as_secs_f64();
    eprintln!(
        "watcher: {} frames in the {secs:.1} s of refusals",
        during.len()
    );
    assert!(
        during.len() as f64 >= secs,
        "the watcher kept receiving: {} frames in {secs:.1} s",
        during.len()
    );
    let mut gaps = during.windows(2).map(|w| *w[1] - *w[0]);
    assert!(
        gaps.all(|g| g < Duration::from_secs(3)),
        "no gap of 3 s in the watcher's frames"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_ends_the_session_and_tells_the_clients() {
    let _one = ONE_AT_A_TIME.lock().await;
    let Some(mut server) = Server::start(BIN, &["--size", "640x400", "--fps", "10"]) else {
        return;
    };
    let mut ws = server.connect().await;
    next_frame(&mut ws, FRAME_WAIT).await;
    sigterm(&server);
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut told = false;
    while Instant::now() < deadline {
        match next(&mut ws, Duration::from_secs(10), true).await {
            Some(Got::Text(v)) if v["type"] == "bye" => told = true,
            Some(Got::Closed) | None => break,
            _ => {}
        }
    }
    assert!(told, "the client was told before the connection closed");
    let status = wait_exit(&mut server.child, Duration::from_secs(10));
    assert_eq!(
        status.and_then(|s| s.code()),
        Some(0),
        "serve exits 0 after SIGTERM"
    );
    let printed: Vec<String> = server.output.try_iter().collect();
    assert!(
        printed
            .iter()
            .any(|l| l.starts_with("serve: stopped after")),
        "{printed:?}"
    );
}

#[test]
fn serve_without_an_adapter_says_so_in_one_line() {
    // No Vulkan driver at all: the one-line message of the other headless commands.
    let out = std::process::Command::new(BIN)
        .args(["serve", "--port", "0"])
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("WGPU_BACKEND", "vulkan")
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.starts_with("error: no GPU adapter"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "one line: {stderr}");
    assert!(out.stdout.is_empty(), "no URL printed");
}

/// Waits for the next error message on `ws` (skipping frames, acknowledged).
async fn expect_error(ws: &mut serve_client::Ws) -> String {
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        match next(ws, Duration::from_secs(30), true).await {
            Some(Got::Text(v)) if v["type"] == "error" => {
                return v["message"].as_str().unwrap_or_default().to_string();
            }
            Some(Got::Closed) => panic!("the connection closed instead of an error message"),
            _ => {}
        }
    }
    panic!("no error message within 30 s");
}

/// Sends SIGTERM to the server (through `kill`, no libc needed).
fn sigterm(server: &Server) {
    let ok = std::process::Command::new("kill")
        .args(["-TERM", &server.child.id().to_string()])
        .status()
        .expect("kill runs")
        .success();
    assert!(ok, "kill -TERM");
}

fn wait_exit(
    child: &mut std::process::Child,
    timeout: Duration,
) -> Option<std::process::ExitStatus> {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if let Ok(Some(s)) = child.try_wait() {
            return Some(s);
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    None
}
