//! Route request: a client asks the router for a route (request-response service `route`).

use iceoryx2::prelude::ZeroCopySend;

/// Routing modes, the values of [`RouteRequest::mode`] (docs/ROUTING.md, "One loop, three
/// modes").
pub mod mode {
    /// Speed-integration (FIFO) evaluation, exact time-dependent Dijkstra.
    pub const FIFO: u32 = 0;
    /// The paper's Algorithm 1 as written (weight looked up at entry time).
    pub const PAPER: u32 = 1;
    /// Static Dijkstra on the departure slot's weights.
    pub const STATIC: u32 = 2;
    /// Largest valid mode value.
    pub const MAX: u32 = STATIC;
}

/// Bits of [`RouteRequest::flags`].
pub mod flags {
    /// Keep the route active: the router replans it on every new snapshot and publishes a
    /// [`crate::wire::ReplanUpdate`] when its path or arrival changes.
    pub const KEEP_ACTIVE: u32 = 1 << 0;
    /// Depart "now" (the router's current simulation time); `departure_s` is ignored.
    pub const DEPART_NOW: u32 = 1 << 1;
    /// Stop tracking a route: `request_id` names the route (the `request_id` of the request
    /// that asked to keep it active, the updates' `route_id`) and `client_id` must be the one
    /// that request carried. `from`, `to`, `departure_s`, `mode` and the other bits are
    /// ignored, except that `KEEP_ACTIVE` with `CANCEL` is `BAD_REQUEST`. Answered `OK` (the
    /// slot is free, no update for that route follows), `NOT_FOUND` or `NOT_OWNER`.
    pub const CANCEL: u32 = 1 << 2;
    /// Every bit a request may set; others make the request `BAD_REQUEST`.
    pub const ALL: u32 = KEEP_ACTIVE | DEPART_NOW | CANCEL;
}

/// A route request. 48 bytes, no implicit padding.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("tdroute::RouteRequest")]
pub struct RouteRequest {
    /// Chosen by the client, echoed in the answer; with `client_id` it identifies the request
    /// (and, if kept active, the tracked route) uniquely.
    pub request_id: u64,
    /// Source node id.
    pub from: u32,
    /// Target node id.
    pub to: u32,
    /// Departure, simulation time in seconds. NaN, or the [`flags::DEPART_NOW`] bit, means "now".
    pub departure_s: f64,
    /// One of [`mode`].
    pub mode: u32,
    /// Bits of [`flags`].
    pub flags: u32,
    /// Client or vehicle id; replan updates for tracked routes carry it so a client can filter.
    pub client_id: u64,
    /// CLOCK_MONOTONIC (ns) when the client sent the request ([`crate::clock::now_ns`]).
    pub client_send_ns: u64,
}

const _: () = assert!(std::mem::size_of::<RouteRequest>() == 48);

impl RouteRequest {
    /// A fifo request departing now, not kept active.
    pub fn new(request_id: u64, client_id: u64, from: u32, to: u32) -> Self {
        RouteRequest {
            request_id,
            from,
            to,
            departure_s: f64::NAN,
            mode: mode::FIFO,
            flags: flags::DEPART_NOW,
            client_id,
            client_send_ns: 0,
        }
    }

    /// Whether the router should use its current time as departure.
    pub fn departs_now(&self) -> bool {
        self.flags & flags::DEPART_NOW != 0 || self.departure_s.is_nan()
    }

    /// Whether the route should be kept active for replanning.
    pub fn keep_active(&self) -> bool {
        self.flags & flags::KEEP_ACTIVE != 0
    }

    /// A request to stop tracking route `route_id` of client `client_id` ([`flags::CANCEL`]).
    pub fn cancel(request_route_id: u64, client_id: u64) -> Self {
        RouteRequest {
            flags: flags::CANCEL,
            ..RouteRequest::new(request_route_id, client_id, 0, 0)
        }
    }

    /// Whether this request cancels a tracked route instead of asking one.
    pub fn cancels(&self) -> bool {
        self.flags & flags::CANCEL != 0
    }

    /// Checks that need no network: known mode, known flags, finite departure unless "now".
    /// A cancel request is only checked for its flags.
    pub fn check_fields(&self) -> Result<(), &'static str> {
        if self.flags & !flags::ALL != 0 {
            return Err("unknown flag bits");
        }
        if self.cancels() {
            if self.keep_active() {
                return Err("CANCEL together with KEEP_ACTIVE");
            }
            return Ok(());
        }
        if self.mode > mode::MAX {
            return Err("unknown mode");
        }
        if !self.departs_now() && !self.departure_s.is_finite() {
            return Err("departure is not finite");
        }
        Ok(())
    }
}

/// A status request (request-response service `status`). 16 bytes.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, ZeroCopySend)]
#[type_name("tdroute::StatusRequest")]
pub struct StatusRequest {
    /// Echoed in [`crate::wire::RouterStatus::request_id`].
    pub request_id: u64,
    /// CLOCK_MONOTONIC (ns) when the client sent the request.
    pub client_send_ns: u64,
}

const _: () = assert!(std::mem::size_of::<StatusRequest>() == 16);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_checks() {
        let mut r = RouteRequest::new(1, 2, 3, 4);
        assert!(r.departs_now());
        assert!(r.check_fields().is_ok());
        r.flags = 0;
        assert!(r.departs_now(), "NaN departure also means now");
        r.departure_s = f64::INFINITY;
        assert_eq!(r.check_fields(), Err("departure is not finite"));
        r.departure_s = 3600.0;
        assert!(!r.departs_now());
        assert!(r.check_fields().is_ok());
        r.mode = 3;
        assert_eq!(r.check_fields(), Err("unknown mode"));
        r.mode = mode::STATIC;
        r.flags = 1 << 7;
        assert_eq!(r.check_fields(), Err("unknown flag bits"));
        r.flags = flags::KEEP_ACTIVE;
        assert!(r.keep_active());
        assert!(!r.cancels());
    }

    #[test]
    fn cancel_requests_name_the_route_and_skip_route_checks() {
        let mut c = RouteRequest::cancel(7, 9);
        assert!(c.cancels() && !c.keep_active());
        assert_eq!((c.request_id, c.client_id), (7, 9));
        c.mode = 99; // ignored for a cancel
        assert!(c.check_fields().is_ok());
        c.flags |= flags::KEEP_ACTIVE;
        assert_eq!(c.check_fields(), Err("CANCEL together with KEEP_ACTIVE"));
        c.flags = flags::CANCEL | 1 << 9;
        assert_eq!(c.check_fields(), Err("unknown flag bits"));
    }
}
