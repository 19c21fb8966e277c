//! The push channel: server-sent events (`GET /api/events`, docs/VIEW.md). Each open stream
//! has a thread of its own that sends the whole state (`event: state`) when it changes: at
//! once when a new snapshot arrived (the page is waiting for it), at most every
//! [`MIN_INTERVAL`] when only routes or the router's status changed (a snapshot's replan
//! updates arrive as a burst, and every frame costs the browser a redraw), and at least every
//! [`KEEPALIVE`]. It always sends the newest state, so a browser that reads slowly gets fewer
//! frames; nothing queues up for it, and nothing the IPC thread does waits for it. At most
//! [`MAX_STREAMS`] streams are open at once.

use std::io::Write;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::state::Shared;

/// Streams open at once at most; one more is refused with 503.
pub const MAX_STREAMS: usize = 8;
/// Frames of one stream without a new snapshot are at least this far apart (a burst of replan
/// updates is one frame).
pub const MIN_INTERVAL: Duration = Duration::from_millis(250);
/// A frame goes out at least this often, so the page's "age" keeps counting and a dead
/// connection is noticed.
pub const KEEPALIVE: Duration = Duration::from_secs(2);

static OPEN: AtomicUsize = AtomicUsize::new(0);

struct Slot;
impl Drop for Slot {
    fn drop(&mut self) {
        OPEN.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Starts a stream on `req`'s connection; gives `req` back, unanswered, if [`MAX_STREAMS`]
/// are open (the server answers it 503).
pub fn open(req: tiny_http::Request, shared: Arc<Shared>) -> Option<tiny_http::Request> {
    if OPEN.fetch_add(1, Ordering::SeqCst) >= MAX_STREAMS {
        OPEN.fetch_sub(1, Ordering::SeqCst);
        return Some(req);
    }
    let slot = Slot;
    let spawned = std::thread::Builder::new()
        .name("view-push".into())
        .spawn(move || {
            let _slot = slot;
            stream(req.into_writer(), &shared);
        });
    if spawned.is_err() {
        eprintln!("view: could not start a push thread");
    }
    None
}

fn stream(mut w: Box<dyn Write + Send>, shared: &Shared) {
    // The raw stream: the status line and headers are ours; the body ends when the
    // connection closes.
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\
                X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\nretry: 1000\n\n";
    if w.write_all(head.as_bytes())
        .and_then(|_| w.flush())
        .is_err()
    {
        return;
    }
    loop {
        let state = shared.state_json();
        let seen = state["version"].as_u64().unwrap_or(0);
        let snapshot = state["snapshot"]["sequence"].as_u64();
        let frame = format!("event: state\ndata: {state}\n\n");
        if w.write_all(frame.as_bytes())
            .and_then(|_| w.flush())
            .is_err()
        {
            return; // the browser went away
        }
        let sent = Instant::now();
        let mut v = shared.wait_change(seen, KEEPALIVE);
        // Only routes or status changed: wait out the interval, unless a snapshot comes.
        while v != seen && shared.current_sequence() == snapshot {
            let left = MIN_INTERVAL.saturating_sub(sent.elapsed());
            if left.is_zero() || shared.stopped() {
                break;
            }
            v = shared.wait_change(v, left);
        }
        if shared.stopped() {
            return;
        }
    }
}
