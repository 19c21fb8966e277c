//! The snapshot in use: the validated holder and its preparation, owned together
//! ([`tdroute_engine::Prepared`]) in an `Arc` that the replanning workers clone for a pass.
//!
//! Two threads read it at once while a pass runs: the workers (through their clones) and the
//! event-loop thread (requests answered meanwhile, on the same snapshot). Nothing borrows
//! across an install: a new snapshot replaces the `Arc`'s contents in place when no one else
//! holds it (between passes the workers have dropped their clones: no allocation per
//! snapshot), or a fresh `Arc` takes its place while the old one lives on with its holders.

use std::sync::Arc;

use tdroute_common::snapshot::{SnapshotError, Validated};
use tdroute_engine::{Parallel, Prepared, RoutingNetwork};

use super::holder::SnapshotHolder;

/// What is known of the held snapshot without looking at its payload.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Meta {
    /// Its `t0_s`: "now" on the simulation clock for requests that depart now.
    pub(crate) t0_s: f64,
    pub(crate) sequence: u64,
    pub(crate) received_ns: u64,
}

impl Meta {
    fn of<H: SnapshotHolder>(p: &Prepared<H>) -> Self {
        let h = p.snapshot().view().header();
        Meta {
            t0_s: h.t0_s,
            sequence: h.sequence,
            received_ns: p.snapshot().source().received_ns(),
        }
    }
}

/// The accepted snapshot (if any) and its preparation.
pub(crate) struct Current<H: SnapshotHolder> {
    rn: Arc<RoutingNetwork>,
    installed: Option<Arc<Prepared<H>>>,
}

impl<H: SnapshotHolder> Current<H> {
    pub(crate) fn new(rn: Arc<RoutingNetwork>) -> Self {
        Current {
            rn,
            installed: None,
        }
    }

    pub(crate) fn meta(&self) -> Option<Meta> {
        self.installed.as_deref().map(Meta::of)
    }

    /// The prepared snapshot; `None` before the first one.
    pub(crate) fn get(&self) -> Option<&Arc<Prepared<H>>> {
        self.installed.as_ref()
    }

    /// Makes `snap` current and prepares it, the parallel parts on `par` (the replanning pool,
    /// idle then); the previous holder is released here, on the caller's thread, unless
    /// someone still holds the previous preparation (then it lives on with them). Refused only
    /// for a snapshot validated for another network (the current one stays).
    pub(crate) fn install(
        &mut self,
        snap: Validated<H>,
        par: &dyn Parallel,
    ) -> Result<(), SnapshotError> {
        match self.installed.as_mut().and_then(Arc::get_mut) {
            Some(p) => drop(p.replace(snap, par)?),
            None => self.installed = Some(Arc::new(Prepared::new(self.rn.clone(), snap, par)?)),
        }
        Ok(())
    }
}
