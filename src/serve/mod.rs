//! `compliance-display serve`: the app in a browser. The program runs the
//! simulation, the app's one UI and the renderer offscreen
//! ([`crate::app::offscreen`]) and streams the frames over a WebSocket to
//! every browser that opens the page; the driving browser's pointer, wheel
//! and keys come back as the app's input (docs/SERVE.md).
//!
//! A second shell of the app beside the window, so it sits above both the
//! app and the commands (the `serve` room of scripts/import-graph.py): it
//! uses the app's offscreen shell and the commands' headless GPU set-up.
//!
//! Threads: the app thread draws, the encoder thread encodes
//! ([`session`]); tokio's two workers serve HTTP and the WebSockets
//! ([`http`], [`client`]); [`hub`] is what they share.

mod client;
mod events;
mod http;
mod hub;
mod lease;
mod protocol;
mod session;

use std::net::IpAddr;
use std::time::Duration;

use anyhow::{Context, Result, bail};

use hub::Hub;
use session::{Session, SessionArgs};

/// What `serve` was asked to do.
#[derive(Debug, Clone)]
pub struct ServeArgs {
    /// Built-in scenario name or TOML path.
    pub scenario: String,
    /// Address to listen on.
    pub host: String,
    /// Port (0: any free one).
    pub port: u16,
    /// Frame size (px).
    pub size_px: (u32, u32),
    /// Clients at most at once.
    pub max_clients: usize,
    /// Most frames per second.
    pub fps: u32,
}

/// Runs the session until Ctrl-C or SIGTERM.
pub fn run(args: &ServeArgs) -> Result<()> {
    let host: IpAddr = args.host.parse().with_context(|| {
        format!(
            "--host {:?} is not an IP address (e.g. 127.0.0.1)",
            args.host
        )
    })?;
    let (min_w, min_h) = crate::app::MIN_WINDOW_PX;
    if args.size_px.0 < min_w || args.size_px.1 < min_h {
        bail!("--size must be at least {min_w}x{min_h} (the app's smallest window)");
    }
    if !(1..=64).contains(&args.max_clients) {
        bail!("--max-clients must be between 1 and 64");
    }
    if !(1..=60).contains(&args.fps) {
        bail!("--fps must be between 1 and 60");
    }
    let token = if host.is_loopback() {
        None
    } else {
        Some(new_token()?)
    };
    let interrupted = crate::output::interrupt::catch_interrupts();
    let hub = Hub::new();
    let session = Session::start(
        hub.clone(),
        SessionArgs {
            scenario: args.scenario.clone(),
            size_px: args.size_px,
            fps: args.fps,
        },
    )?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the server's runtime")?;
    let access = http::Access {
        max_clients: args.max_clients,
        token: token.clone(),
    };
    let served = runtime.block_on(serve(
        hub.clone(),
        host,
        args,
        access,
        token,
        &session,
        interrupted,
    ));
    hub.request_stop();
    runtime.shutdown_timeout(Duration::from_secs(2));
    let frames = session.join();
    served?;
    let frames = frames?;
    println!("serve: stopped after {frames} frames; every client was told");
    Ok(())
}

async fn serve(
    hub: std::sync::Arc<Hub>,
    host: IpAddr,
    args: &ServeArgs,
    access: http::Access,
    token: Option<String>,
    session: &Session,
    interrupted: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<()> {
    let listener = tokio::net::TcpListener::bind((host, args.port))
        .await
        .with_context(|| format!("cannot listen on {host} port {}", args.port))?;
    let addr = listener.local_addr().context("the listening address")?;
    let query = token.map_or(String::new(), |t| format!("?token={t}"));
    println!("serve: http://{addr}/{query}");
    println!(
        "serve: {} at {}x{}, up to {} clients, {} fps at most; Ctrl-C ends",
        session.adapter, args.size_px.0, args.size_px.1, args.max_clients, args.fps
    );
    if !host.is_loopback() {
        println!("serve: no TLS: put it behind an SSH tunnel or a reverse proxy with HTTPS");
    }
    {
        let hub = hub.clone();
        tokio::spawn(async move {
            while !hub.stopping() {
                if crate::output::interrupt::is_set(&interrupted) {
                    hub.request_stop();
                }
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
        });
    }
    let mut stop = hub.stop.subscribe();
    let shutdown = async move {
        let _ = stop.wait_for(|s| *s).await;
        // Let the client tasks say goodbye before the listener closes.
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    let server = axum::serve(listener, http::router(hub.clone(), access))
        .with_graceful_shutdown(shutdown)
        .into_future();
    let mut stop = hub.stop.subscribe();
    tokio::select! {
        r = server => r.context("the server failed")?,
        _ = async {
            let _ = stop.wait_for(|s| *s).await;
            tokio::time::sleep(Duration::from_secs(3)).await;
        } => log::warn!("connections still open 3 s after the stop; closing them"),
    }
    Ok(())
}

/// 128 random bits from the OS, as 32 hex digits.
fn new_token() -> Result<String> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| anyhow::anyhow!("no randomness for the token: {e}"))?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}
