//! A `serve` process and a WebSocket client for it, shared by tests/serve.rs
//! and benches/serve.rs.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

/// The WebSocket stream type.
pub type Ws =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// A running `compliance-display serve`, killed when dropped.
pub struct Server {
    pub child: Child,
    /// `host:port` to connect to.
    pub addr: String,
    /// The token, when the server prints one.
    pub token: Option<String>,
    /// Everything it printed after the URL line (read on a thread).
    pub output: std::sync::mpsc::Receiver<String>,
}

impl Server {
    /// Starts `serve --port 0` with `args`, waiting (up to 120 s) for its
    /// URL. `None` when there is no GPU adapter and `ALLOW_NO_GPU=1` (as the
    /// other GPU tests); without it a missing adapter fails.
    pub fn start(bin: &str, args: &[&str]) -> Option<Server> {
        let mut child = Command::new(bin)
            .arg("serve")
            .args(["--port", "0"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("serve starts");
        let stdout = child.stdout.take().expect("piped");
        let stderr = child.stderr.take().expect("piped");
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        // The server's stderr, passed on and kept for the reason it failed.
        let errors = std::sync::Arc::new(std::sync::Mutex::new(String::new()));
        {
            let errors = errors.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                    eprintln!("[serve] {line}");
                    let mut e = errors.lock().unwrap_or_else(|p| p.into_inner());
                    e.push_str(&line);
                    e.push('\n');
                }
            });
        }
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let Ok(line) = rx.recv_timeout(left) else {
                let _ = child.kill();
                let _ = child.wait();
                std::thread::sleep(Duration::from_millis(200));
                let why = errors.lock().unwrap_or_else(|p| p.into_inner()).clone();
                if why.contains("no GPU adapter")
                    && std::env::var("ALLOW_NO_GPU").as_deref() == Ok("1")
                {
                    eprintln!("WARNING: serve test SKIPPED: no GPU adapter (ALLOW_NO_GPU=1)");
                    return None;
                }
                panic!("serve printed no URL within 120 s: {why}");
            };
            if let Some(url) = line.strip_prefix("serve: http://") {
                let (addr, rest) = url.split_once('/').expect("URL with a path");
                let token = rest.strip_prefix("?token=").map(str::to_string);
                // 0.0.0.0 listens everywhere; connect through loopback.
                let addr = addr.replace("0.0.0.0", "127.0.0.1");
                return Some(Server {
                    child,
                    addr,
                    token,
                    output: rx,
                });
            }
        }
    }

    /// The WebSocket URL, with `token` as the query when given.
    pub fn ws_url(&self, token: Option<&str>) -> String {
        match token {
            Some(t) => format!("ws://{}/ws?token={t}", self.addr),
            None => format!("ws://{}/ws", self.addr),
        }
    }

    /// Connects with the server's own token (if any) and the given Origin.
    pub async fn connect(&self) -> Ws {
        let url = self.ws_url(self.token.as_deref());
        connect(&url, None).await.expect("the WebSocket opens")
    }

    /// GET `path` over plain HTTP/1.1: status and body.
    pub fn get(&self, path: &str) -> (u16, String) {
        http_get(&self.addr, path)
    }

    /// `/api/state` as JSON.
    pub fn state(&self) -> serde_json::Value {
        let path = match &self.token {
            Some(t) => format!("/api/state?token={t}"),
            None => "/api/state".to_string(),
        };
        let (status, body) = self.get(&path);
        assert_eq!(status, 200, "{body}");
        serde_json::from_str(&body).expect("JSON")
    }

    /// The server's resident memory (kB) from /proc.
    pub fn rss_kb(&self) -> Option<u64> {
        let s = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).ok()?;
        s.lines()
            .find_map(|l| l.strip_prefix("VmRSS:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Connects to `url`, with an `Origin` header when given; the HTTP status of a refusal as `Err`.
pub async fn connect(url: &str, origin: Option<&str>) -> Result<Ws, u16> {
    let mut req = url.into_client_request().expect("a ws URL");
    if let Some(o) = origin {
        req.headers_mut()
            .insert("Origin", o.parse().expect("ascii"));
    }
    match tokio_tungstenite::connect_async(req).await {
        Ok((ws, _)) => Ok(ws),
        Err(tokio_tungstenite::tungstenite::Error::Http(resp)) => Err(resp.status().as_u16()),
        Err(e) => panic!("connecting to {url}: {e}"),
    }
}

/// A plain HTTP/1.1 GET.
pub fn http_get(addr: &str, path: &str) -> (u16, String) {
    let mut s = std::net::TcpStream::connect(addr).expect("connects");
    s.set_read_timeout(Some(Duration::from_secs(10)))
        .expect("timeout");
    write!(
        s,
        "GET {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .expect("writes");
    let mut text = String::new();
    s.read_to_string(&mut text).expect("reads");
    let status = text
        .split_whitespace()
        .nth(1)
        .and_then(|c| c.parse().ok())
        .expect("a status line");
    let body = text.split_once("\r\n\r\n").map_or("", |(_, b)| b);
    // Chunked bodies (axum's JSON is not chunked; kept simple).
    (status, body.to_string())
}

/// A frame as the header says.
#[derive(Debug, Clone)]
pub struct FrameMsg {
    pub png: bool,
    pub number: u64,
    pub input: u64,
    pub t_s: f64,
    pub image: Vec<u8>,
    pub received: Instant,
}

/// Parses a frame message.
pub fn parse_frame(bytes: &[u8]) -> FrameMsg {
    assert!(bytes.len() > 32, "a header and an image");
    assert_eq!(&bytes[..4], b"CDF1", "magic");
    let u = |r: std::ops::Range<usize>| u64::from_le_bytes(bytes[r].try_into().expect("8 bytes"));
    FrameMsg {
        png: bytes[4] == 1,
        number: u(8..16),
        input: u(16..24),
        t_s: f64::from_le_bytes(bytes[24..32].try_into().expect("8 bytes")),
        image: bytes[32..].to_vec(),
        received: Instant::now(),
    }
}

/// What a client read.
#[derive(Debug)]
pub enum Got {
    Frame(FrameMsg),
    Text(serde_json::Value),
    Closed,
}

/// The next frame or text message (within `timeout`), acknowledging frames when `ack`.
pub async fn next(ws: &mut Ws, timeout: Duration, ack: bool) -> Option<Got> {
    loop {
        let msg = tokio::time::timeout(timeout, ws.next()).await.ok()?;
        match msg {
            None | Some(Err(_)) | Some(Ok(Message::Close(_))) => return Some(Got::Closed),
            Some(Ok(Message::Binary(b))) => {
                let f = parse_frame(&b);
                if ack {
                    send(ws, &serde_json::json!({"type": "ack", "frame": f.number})).await;
                }
                return Some(Got::Frame(f));
            }
            Some(Ok(Message::Text(t))) => {
                return Some(Got::Text(
                    serde_json::from_str(t.as_str()).expect("JSON text"),
                ));
            }
            Some(Ok(_)) => continue,
        }
    }
}

/// The next frame, skipping text messages; panics after `timeout`.
pub async fn next_frame(ws: &mut Ws, timeout: Duration) -> FrameMsg {
    let deadline = Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        match next(ws, left, true).await {
            Some(Got::Frame(f)) => return f,
            Some(Got::Text(_)) => continue,
            other => panic!("no frame within {timeout:?}: {other:?}"),
        }
    }
}

/// Sends a JSON message.
pub async fn send(ws: &mut Ws, v: &serde_json::Value) {
    ws.send(Message::Text(v.to_string().into()))
        .await
        .expect("sends");
}

/// Frames one client received in a window.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counted {
    /// Frames received.
    pub frames: u64,
    /// Frame numbers of the first and the last.
    pub first: u64,
    pub last: u64,
    /// Frames per second between the first and the last one's arrival
    /// (free of the window's edges).
    pub fps: f64,
}

/// Counts frames (acknowledging each) for `secs`.
pub async fn count_frames(ws: &mut Ws, secs: f64) -> Counted {
    let end = Instant::now() + Duration::from_secs_f64(secs);
    let mut c = Counted::default();
    let (mut t_first, mut t_last) = (None, None);
    while Instant::now() < end {
        let left = end.saturating_duration_since(Instant::now());
        match next(ws, left, true).await {
            Some(Got::Frame(f)) => {
                c.frames += 1;
                if c.first == 0 {
                    c.first = f.number;
                    t_first = Some(f.received);
                }
                c.last = f.number;
                t_last = Some(f.received);
            }
            Some(Got::Text(_)) => {}
            Some(Got::Closed) => panic!("the connection closed"),
            None => break,
        }
    }
    if let (Some(a), Some(b)) = (t_first, t_last)
        && c.frames > 1
    {
        c.fps = (c.frames - 1) as f64 / (b - a).as_secs_f64().max(1e-9);
    }
    c
}
