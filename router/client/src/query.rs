//! What a client asks.

use tdroute_common::wire::request::{flags, mode};
use tdroute_common::wire::RouteRequest;
use tdroute_common::NodeId;

use tdroute_common::Mode;

/// A route query; `depart: None` departs at the router's "now" (its snapshot's `t0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Query {
    /// Origin node id.
    pub from: NodeId,
    /// Target node id.
    pub to: NodeId,
    /// Departure (s, simulation clock); `None`: the router's now.
    pub depart: Option<f64>,
    /// Which search the router runs (docs/ROUTING.md).
    pub mode: Mode,
}

impl Query {
    /// fifo, departing now.
    pub fn new(from: NodeId, to: NodeId) -> Self {
        Query {
            from,
            to,
            depart: None,
            mode: Mode::Fifo,
        }
    }

    /// The wire request (without send time).
    pub fn to_request(&self, request_id: u64, client_id: u64, keep_active: bool) -> RouteRequest {
        let mut r = RouteRequest::new(request_id, client_id, self.from, self.to);
        if let Some(d) = self.depart {
            r.departure_s = d;
            r.flags &= !flags::DEPART_NOW;
        }
        r.mode = match self.mode {
            Mode::Fifo => mode::FIFO,
            Mode::Paper => mode::PAPER,
            Mode::Static => mode::STATIC,
        };
        if keep_active {
            r.flags |= flags::KEEP_ACTIVE;
        }
        r
    }
}
