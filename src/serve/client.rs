//! One browser's WebSocket: frames out (the latest, at most
//! [`MAX_UNACKED`] unacknowledged), checked input in, the driver shown,
//! stalls and floods refused. A client never blocks another: each has its
//! own task and reads the latest frame from the hub.

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::ws::{CloseFrame, Message, WebSocket};

use super::hub::{ClientSlot, Hub};
use super::protocol::{self, ClientMsg, Refused};

/// Frames a client may hold unacknowledged; newer ones wait (and are
/// replaced by newer still) until it acknowledges.
pub const MAX_UNACKED: usize = 2;

/// A client that acknowledges nothing for this long is dropped.
pub const STALL: Duration = Duration::from_secs(5);

/// Messages per second a client may send (bursts of twice that).
pub const RATE_PER_S: u32 = 250;

/// Serves one client until it leaves, stalls or the session stops.
pub async fn run(mut socket: WebSocket, hub: Arc<Hub>, slot: ClientSlot) {
    let id = slot.id;
    let mut frames = hub.frames.subscribe();
    // The latest frame at once: a paused session may draw no new one at all.
    frames.mark_changed();
    let mut stop = hub.stop.subscribe();
    let mut unacked: VecDeque<(u64, Instant)> = VecDeque::new();
    let mut limit = protocol::RateLimit::new(RATE_PER_S);
    let mut last_flood_note: Option<Instant> = None;
    let mut told_driver: Option<Option<u64>> = None;
    let mut tick = tokio::time::interval(Duration::from_millis(200));
    let hello = serde_json::json!({
        "type": "hello", "you": id, "max_unacked": MAX_UNACKED,
        "header_bytes": protocol::FRAME_HEADER_BYTES,
    });
    if send_json(&mut socket, &hello).await.is_err() {
        return;
    }
    loop {
        let driver = hub.driver();
        if told_driver != Some(driver) {
            told_driver = Some(driver);
            let msg = serde_json::json!({"type": "driver", "driver": driver, "you": id});
            if send_json(&mut socket, &msg).await.is_err() {
                break;
            }
        }
        tokio::select! {
            () = stopped(&mut stop) => {
                let bye = serde_json::json!({"type": "bye", "reason": "the server is shutting down"});
                let _ = send_json(&mut socket, &bye).await;
                let _ = socket
                    .send(Message::Close(Some(CloseFrame {
                        code: axum::extract::ws::close_code::AWAY,
                        reason: "server shutting down".into(),
                    })))
                    .await;
                break;
            }
            msg = socket.recv() => {
                let Some(Ok(msg)) = msg else { break };
                let text = match msg {
                    Message::Text(t) => Ok(t),
                    Message::Binary(_) => Err(Refused::Binary),
                    Message::Close(_) => break,
                    Message::Ping(_) | Message::Pong(_) => continue,
                };
                let now = Instant::now();
                let parsed = limit
                    .take(now)
                    .and(text)
                    .and_then(|t| protocol::parse(t.as_str()));
                match parsed {
                    Ok(ClientMsg::Ack(n)) => {
                        while unacked.front().is_some_and(|(f, _)| *f <= n) {
                            unacked.pop_front();
                        }
                    }
                    Ok(ClientMsg::Input(input)) => hub.submit(id, &input, now),
                    Err(e @ Refused::Flood(_)) => {
                        // One note a second, not one per refused message.
                        if last_flood_note.is_none_or(|t| now - t >= Duration::from_secs(1)) {
                            last_flood_note = Some(now);
                            if send_error(&mut socket, &e).await.is_err() {
                                break;
                            }
                        }
                    }
                    Err(e) => {
                        if send_error(&mut socket, &e).await.is_err() {
                            break;
                        }
                    }
                }
            }
            changed = frames.changed(), if unacked.len() < MAX_UNACKED => {
                if changed.is_err() {
                    break;
                }
                let frame = frames.borrow_and_update().clone();
                let Some(frame) = frame else { continue };
                let input = frame.applied.get(&id).copied().unwrap_or(0);
                let header = protocol::frame_header(frame.kind, frame.number, input, frame.t_s);
                let mut bytes = Vec::with_capacity(header.len() + frame.image.len());
                bytes.extend_from_slice(&header);
                bytes.extend_from_slice(&frame.image);
                match tokio::time::timeout(STALL, socket.send(Message::Binary(bytes.into()))).await {
                    Ok(Ok(())) => unacked.push_back((frame.number, Instant::now())),
                    _ => break,
                }
            }
            _ = tick.tick() => {
                if unacked.front().is_some_and(|(_, sent)| sent.elapsed() >= STALL) {
                    let e = serde_json::json!({"type": "error", "message": format!(
                        "no frame acknowledged for {} s: disconnected", STALL.as_secs())});
                    let _ = tokio::time::timeout(Duration::from_secs(1), send_json(&mut socket, &e)).await;
                    break;
                }
            }
        }
    }
    drop(slot);
}

/// Returns once the session stops (the guard of `wait_for` not held across awaits).
async fn stopped(stop: &mut tokio::sync::watch::Receiver<bool>) {
    let _ = stop.wait_for(|s| *s).await;
}

async fn send_json(socket: &mut WebSocket, v: &serde_json::Value) -> Result<(), axum::Error> {
    socket.send(Message::Text(v.to_string().into())).await
}

async fn send_error(socket: &mut WebSocket, e: &Refused) -> Result<(), axum::Error> {
    send_json(
        socket,
        &serde_json::json!({"type": "error", "message": e.to_string()}),
    )
    .await
}
