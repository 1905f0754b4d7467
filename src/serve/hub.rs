//! What the app thread and the client tasks share: the input queue with the
//! driver lease, the latest encoded frame, the state snapshot, the number of
//! clients and the stop signal.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

use tokio::sync::watch;

use super::events;
use super::lease::Lease;
use super::protocol::{ImageKind, Input, InputKind, PointerKind};
use crate::app::offscreen::AppState;

/// One encoded frame, shared by every client.
#[derive(Debug)]
pub struct Frame {
    /// Frame number (from 1).
    pub number: u64,
    /// Simulated time it shows (s).
    pub t_s: f64,
    /// JPEG or PNG.
    pub kind: ImageKind,
    /// The encoded image.
    pub image: Vec<u8>,
    /// Per client, the last input number the frame reflects.
    pub applied: HashMap<u64, u64>,
}

/// Input waiting for the next frame.
#[derive(Debug, Default)]
struct Queue {
    lease: Lease,
    events: Vec<egui::Event>,
    /// Per client, the last input number taken into `events` (or dropped
    /// because another client drives).
    seen: HashMap<u64, u64>,
    /// Where the driver's pointer was last.
    pointer: egui::Pos2,
}

/// Longest input queue kept between two frames (events); beyond it the
/// oldest are dropped (a stalled app thread must not grow memory).
const MAX_QUEUED_EVENTS: usize = 4096;

/// The shared state of one `serve` session.
pub struct Hub {
    queue: Mutex<Queue>,
    /// The latest frame (None before the first).
    pub frames: watch::Sender<Option<Arc<Frame>>>,
    state: Mutex<Option<AppState>>,
    clients: AtomicUsize,
    next_client: AtomicU64,
    /// Set when the session ends (Ctrl-C, SIGTERM or a failure).
    pub stop: watch::Sender<bool>,
    stopping: AtomicBool,
}

/// Locks `m`, taking the data of a poisoned lock (a panicked holder left it consistent enough to read).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl Hub {
    /// An empty hub.
    pub fn new() -> Arc<Self> {
        Arc::new(Self {
            queue: Mutex::new(Queue::default()),
            frames: watch::Sender::new(None),
            state: Mutex::new(None),
            clients: AtomicUsize::new(0),
            next_client: AtomicU64::new(1),
            stop: watch::Sender::new(false),
            stopping: AtomicBool::new(false),
        })
    }

    /// Ends the session: every task sees [`Self::stop`] change.
    pub fn request_stop(&self) {
        self.stopping.store(true, Ordering::SeqCst);
        self.stop.send_replace(true);
    }

    /// Whether the session is ending.
    pub fn stopping(&self) -> bool {
        self.stopping.load(Ordering::SeqCst)
    }

    /// A slot for a new client, `None` when `max` are connected already.
    pub fn join(self: &Arc<Self>, max: usize) -> Option<ClientSlot> {
        self.clients
            .fetch_update(Ordering::SeqCst, Ordering::SeqCst, |n| {
                (n < max).then_some(n + 1)
            })
            .ok()?;
        Some(ClientSlot {
            hub: self.clone(),
            id: self.next_client.fetch_add(1, Ordering::SeqCst),
        })
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.clients.load(Ordering::SeqCst)
    }

    /// The client that drives now.
    pub fn driver(&self) -> Option<u64> {
        lock(&self.queue).lease.driver()
    }

    /// Queues `input` from `client` at `now`: applied when the client holds
    /// the lease or takes it (pointer-down, wheel, key), dropped otherwise;
    /// its number is echoed either way.
    pub fn submit(&self, client: u64, input: &Input, now: Instant) {
        let mut q = lock(&self.queue);
        let takes = !matches!(
            input.what,
            InputKind::Pointer {
                kind: PointerKind::Move | PointerKind::Up,
                ..
            }
        );
        let drives = if takes {
            q.lease.take(client, now)
        } else {
            q.lease.touch(client, now)
        };
        if drives {
            events::push(input, &mut q.events);
            if let InputKind::Pointer { x, y, kind, .. } = input.what {
                q.pointer = egui::pos2(x, y);
                if kind == PointerKind::Up {
                    q.lease.release(client);
                }
            }
            if q.events.len() > MAX_QUEUED_EVENTS {
                let excess = q.events.len() - MAX_QUEUED_EVENTS;
                q.events.drain(..excess);
            }
        }
        let seen = q.seen.entry(client).or_insert(0);
        *seen = (*seen).max(input.n);
    }

    /// `client` left: its lease and a drag it held end.
    pub fn leave(&self, client: u64) {
        let mut q = lock(&self.queue);
        q.seen.remove(&client);
        if q.lease.release(client) {
            let pos = q.pointer;
            events::release_all(pos, &mut q.events);
        }
    }

    /// The events for the next frame and the input numbers they reflect;
    /// a lease whose driver fell silent at `now` is freed first.
    pub fn take_input(&self, now: Instant) -> (Vec<egui::Event>, HashMap<u64, u64>) {
        let mut q = lock(&self.queue);
        if q.lease.expire(now).is_some() {
            let pos = q.pointer;
            events::release_all(pos, &mut q.events);
        }
        (std::mem::take(&mut q.events), q.seen.clone())
    }

    /// Publishes the state `/api/state` shows.
    pub fn set_state(&self, state: AppState) {
        *lock(&self.state) = Some(state);
    }

    /// The JSON of `/api/state`.
    pub fn state_json(&self) -> serde_json::Value {
        let state = *lock(&self.state);
        let mut v = serde_json::to_value(state).unwrap_or(serde_json::Value::Null);
        if let serde_json::Value::Object(map) = &mut v {
            map.insert("driver".into(), self.driver().into());
            map.insert("clients".into(), self.clients().into());
            let frame = self.frames.borrow().as_ref().map(|f| f.number);
            map.insert("frame".into(), frame.into());
        }
        v
    }
}

/// A connected client's place; leaving (drop) frees it and its lease.
pub struct ClientSlot {
    hub: Arc<Hub>,
    /// The client's number.
    pub id: u64,
}

impl Drop for ClientSlot {
    fn drop(&mut self) {
        self.hub.leave(self.id);
        self.hub.clients.fetch_sub(1, Ordering::SeqCst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::serve::protocol::Mods;

    fn pointer(n: u64, kind: PointerKind) -> Input {
        Input {
            n,
            what: InputKind::Pointer {
                kind,
                x: 10.0,
                y: 10.0,
                button: 0,
            },
            mods: Mods::default(),
        }
    }

    #[test]
    fn only_the_driver_moves_the_pointer_and_numbers_come_back() {
        let hub = Hub::new();
        let a = hub.join(2).expect("room");
        let b = hub.join(2).expect("room");
        assert!(hub.join(2).is_none(), "beyond max_clients");
        let now = Instant::now();
        hub.submit(a.id, &pointer(1, PointerKind::Down), now);
        hub.submit(b.id, &pointer(5, PointerKind::Down), now);
        hub.submit(b.id, &pointer(6, PointerKind::Move), now);
        assert_eq!(hub.driver(), Some(a.id));
        let (events, seen) = hub.take_input(now);
        assert_eq!(events.len(), 2, "a's move and press only: {events:?}");
        assert_eq!(seen[&a.id], 1);
        assert_eq!(seen[&b.id], 6);
        hub.submit(a.id, &pointer(2, PointerKind::Up), now);
        assert_eq!(hub.driver(), None);
        drop(b);
        assert_eq!(hub.clients(), 1);
    }

    #[test]
    fn a_driver_that_leaves_mid_drag_releases_the_button() {
        let hub = Hub::new();
        let a = hub.join(1).expect("room");
        hub.submit(a.id, &pointer(1, PointerKind::Down), Instant::now());
        let _ = hub.take_input(Instant::now());
        drop(a);
        let (events, _) = hub.take_input(Instant::now());
        assert!(
            events
                .iter()
                .any(|e| matches!(e, egui::Event::PointerButton { pressed: false, .. }))
        );
        assert_eq!(hub.driver(), None);
    }
}
