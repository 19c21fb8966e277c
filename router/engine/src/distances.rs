//! The exact free-flow times to one target that a tracked route keeps between its replanning
//! searches ([`TargetDistances`]).

use tdroute_common::NodeId;

use crate::RoutingNetwork;

/// The exact free-flow times from every core node to one target (`hierarchy.rs`), kept by a
/// tracked route: its target never changes, so its replanning searches
/// ([`crate::TdQuery::with_distances`]) look them up instead of computing them again (a backward search
/// and a sweep over the core graph, about a third of a replanning search on cal).
#[derive(Debug, Default, Clone)]
pub struct TargetDistances {
    pub(crate) target: Option<NodeId>,
    /// By row (core rows only): a search's nodes lie near each other in row order (node id
    /// order), so its lookups share cache lines, which a per-route table needs as it is cold
    /// whenever its route comes up again.
    pub(crate) dist: Vec<f64>,
}

impl TargetDistances {
    /// Room for a network's distances, so keeping them later allocates nothing.
    pub fn with_capacity_for(rn: &RoutingNetwork) -> Self {
        TargetDistances {
            target: None,
            dist: Vec::with_capacity(rn.hierarchy.as_ref().map_or(0, |h| h.n_nodes())),
        }
    }

    /// The target they are for (`None`: nothing kept; the search computes its own).
    pub fn target(&self) -> Option<NodeId> {
        self.target
    }

    /// Forgets them (keeping the room).
    pub fn clear(&mut self) {
        self.target = None;
        self.dist.clear();
    }
}
