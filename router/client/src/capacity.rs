//! Admission control seen from a client: why [`RouterClient::track`] may be refused with
//! status `capacity`, and how many more routes the router will take (docs/CLI.md, "Admission
//! control"; docs/WIRE.md, status 10).

use tdroute_common::wire::response::status;
use tdroute_common::wire::status_rt::capacity_basis;
use tdroute_common::wire::RouterStatus;

use crate::{Answer, ClientError, RouterClient};

/// How many tracked routes the router takes, from its status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Capacity {
    /// Routes tracked now.
    pub tracked: u32,
    /// Active-route slots (fixed at router start): beyond them `track` answers `capacity_full`.
    pub slots: u32,
    /// Routes a replanning pass is predicted to replan within the deadline; `None` until the
    /// router has measured anything (it then admits up to the slots). Beyond it `track`
    /// answers `capacity`.
    pub within_deadline: Option<u32>,
    /// The prediction comes from replanning passes (true) or only from the tracking searches.
    pub measured_on_passes: bool,
    /// `track` requests refused with `capacity` so far.
    pub refusals: u64,
}

impl Capacity {
    /// Reads it from a status.
    pub fn of(s: &RouterStatus) -> Self {
        let rt = &s.realtime;
        Capacity {
            tracked: s.active_routes,
            slots: s.active_capacity,
            within_deadline: (rt.route_capacity != u32::MAX).then_some(rt.route_capacity),
            measured_on_passes: rt.capacity_basis == capacity_basis::PASSES,
            refusals: rt.capacity_refusals,
        }
    }

    /// Routes that can still be tracked now (slots and deadline both), by the router's own
    /// prediction; it may change with every pass.
    pub fn free(&self) -> u32 {
        let limit = self.within_deadline.unwrap_or(u32::MAX).min(self.slots);
        limit.saturating_sub(self.tracked)
    }
}

impl Answer {
    /// `track` was refused because one more tracked route would make the replanning pass miss
    /// the router's deadline (status `capacity`): nothing was computed or tracked.
    pub fn refused_for_capacity(&self) -> bool {
        self.response.status == status::CAPACITY
    }
}

impl RouterClient {
    /// The router's tracked-route capacity now (one status request).
    pub fn capacity(&mut self) -> Result<Capacity, ClientError> {
        Ok(Capacity::of(&self.status()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_routes_take_the_smaller_limit() {
        let mut s = RouterStatus {
            active_routes: 10,
            active_capacity: 100,
            ..Default::default()
        };
        s.realtime.route_capacity = u32::MAX;
        let c = Capacity::of(&s);
        assert_eq!((c.within_deadline, c.free()), (None, 90));
        s.realtime.route_capacity = 25;
        s.realtime.capacity_basis = capacity_basis::PASSES;
        let c = Capacity::of(&s);
        assert_eq!(
            (c.within_deadline, c.free(), c.measured_on_passes),
            (Some(25), 15, true)
        );
        s.active_routes = 30; // more than fit: none free, no underflow
        assert_eq!(Capacity::of(&s).free(), 0);
    }
}
