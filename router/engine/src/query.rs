//! One routing question as a value ([`TdQuery`]).

use tdroute_common::NodeId;

use crate::distances::TargetDistances;
use crate::{Mode, Route};

/// One query to [`crate::Searcher::route`]: from where to where, leaving when, in which
/// [`Mode`], plus what the caller may already know that makes the search cheaper without
/// changing its answer (a known arrival, a plan, the target's distances).
///
/// A value rather than positional arguments, so that the optional knowledge is named at the
/// call site and new options do not change every caller (like `TDQuery` of KIT's
/// rust_road_router). Build it with [`Self::new`] or [`Self::replan`] and the `with_` methods:
///
/// ```
/// # use tdroute_engine::{Mode, TdQuery};
/// let q = TdQuery::new(0, 9, 3600.0, Mode::Fifo).with_known_arrival(4000.0);
/// assert_eq!(q.known_arrival, Some(4000.0));
/// ```
#[derive(Debug, Clone, Copy)]
pub struct TdQuery<'a> {
    /// Source node.
    pub from: NodeId,
    /// Target node.
    pub to: NodeId,
    /// Departure (s, the snapshot's clock); within [`crate::MAX_DEPARTURE_OFFSET_S`] of its
    /// `t0_s`.
    pub depart_s: f64,
    /// How arcs are evaluated and which search policy runs (docs/ROUTING.md).
    pub mode: Mode,
    /// Some route arrives by then, in the mode's own costs (for `fifo`, e.g. the previous plan
    /// replayed on this snapshot; for `static`, the departure plus a path's planned time). The
    /// search skips what cannot arrive earlier and falls back to an unbounded search if nothing
    /// does, so the answer is the same (docs/ROUTING.md, "A known arrival"). `paper` ignores it.
    pub known_arrival: Option<f64>,
    /// A fifo route replayed on this snapshot from `from` at `depart_s`
    /// ([`crate::PreparedSnapshot::replay`]): if the answer takes its arcs, their times are
    /// copied from it instead of traversing them again (same evaluator, same bits).
    pub plan: Option<&'a Route>,
    /// The exact free-flow times to the target for the potential, computed on this network
    /// ([`crate::Searcher::target_distances`]); ignored if they are for another target.
    pub distances: Option<&'a TargetDistances>,
}

impl<'a> TdQuery<'a> {
    /// The plain query: nothing known beyond the question.
    pub fn new(from: NodeId, to: NodeId, depart_s: f64, mode: Mode) -> Self {
        TdQuery {
            from,
            to,
            depart_s,
            mode,
            known_arrival: None,
            plan: None,
            distances: None,
        }
    }

    /// The replanning of a tracked fifo route: `plan` is its remaining path replayed on this
    /// snapshot ([`crate::PreparedSnapshot::replay`]), so the query goes from its first to its
    /// last node at its departure, knows its arrival, and may reuse its times.
    pub fn replan(plan: &'a Route) -> Self {
        TdQuery {
            known_arrival: Some(plan.arrival),
            plan: Some(plan),
            ..TdQuery::new(plan.from, plan.to, plan.depart, Mode::Fifo)
        }
    }

    /// With a known arrival (see the field).
    pub fn with_known_arrival(self, arrival_s: f64) -> Self {
        TdQuery {
            known_arrival: Some(arrival_s),
            ..self
        }
    }

    /// With the target's distances (see the field).
    pub fn with_distances(self, distances: &'a TargetDistances) -> Self {
        TdQuery {
            distances: Some(distances),
            ..self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replan_takes_the_plans_endpoints_and_arrival() {
        let plan = Route {
            from: 3,
            to: 7,
            depart: 10.0,
            arrival: 70.0,
            ..Route::default()
        };
        let q = TdQuery::replan(&plan);
        assert_eq!((q.from, q.to, q.depart_s, q.mode), (3, 7, 10.0, Mode::Fifo));
        assert_eq!(q.known_arrival, Some(70.0));
        assert!(q.plan.is_some() && q.distances.is_none());
    }
}
