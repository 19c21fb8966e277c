//! Replay: a route's path on a (newer) snapshot, as a [`Route`] with the times it gets there.
//! A tracked route's remaining plan replayed on each new snapshot is what its replanning
//! starts from ([`crate::TdQuery::replan`]).

use tdroute_common::{ArcId, NodeId};

use crate::departure::relative_departure;
use crate::{Mode, PreparedSnapshot, Route, RouteError};

impl PreparedSnapshot<'_> {
    /// The fifo route along `path` (its `arcs` between the nodes) leaving at `depart_s`,
    /// traversed on this snapshot into `out`: arrival and entry times bit for bit as
    /// [`crate::Searcher::route`] reports them for a route with these arcs.
    ///
    /// # Errors
    /// [`RouteError::DepartureOutOfRange`] for a departure the search would refuse too.
    ///
    /// # Panics
    /// If `path` is empty (a route has at least its source) or an arc is not in the network.
    pub fn replay(
        &self,
        path: &[NodeId],
        arcs: &[ArcId],
        depart_s: f64,
        out: &mut Route,
    ) -> Result<(), RouteError> {
        debug_assert_eq!(path.len(), arcs.len() + 1);
        let t0 = self.view().header.t0_s;
        let depart = relative_departure(depart_s, t0)
            .ok_or(RouteError::DepartureOutOfRange { depart_s, t0_s: t0 })?;
        out.clear();
        out.mode = Mode::Fifo;
        (out.from, out.to, out.depart) = (path[0], path[path.len() - 1], depart_s);
        out.path.extend_from_slice(path);
        out.arcs.extend_from_slice(arcs);
        let times = &mut out.entry_times;
        let arrival = crate::cost::traverse(&self.fifo(), arcs, depart, |t| times.push(t0 + t));
        out.arrival = t0 + arrival;
        out.travel_time = arrival - depart;
        Ok(())
    }
}
