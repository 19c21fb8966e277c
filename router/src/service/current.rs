//! The snapshot in use: the validated holder and its preparation, owned together
//! ([`tdroute_engine::Prepared`]) in an `Arc` that the replanning workers clone for a pass,
//! and the last snapshot whose bulk was verified, kept as the fallback until the one in use
//! is verified too.
//!
//! Two threads read it at once while a pass runs: the workers (through their clones) and the
//! event-loop thread (requests answered meanwhile, on the same snapshot). Nothing borrows
//! across an install: a new snapshot replaces the `Arc`'s contents in place when no one else
//! holds it (between passes the workers have dropped their clones: no allocation per
//! snapshot), or a fresh `Arc` takes its place while the old one lives on with its holders.
//!
//! **Verified or not.** A snapshot is installed as soon as its summaries are checked
//! (`Validated::usable`): the read rule makes it safe to route on. Its blocks are checked
//! afterwards by the workers (`core.rs`). Until that ends, the snapshot it replaced, if that
//! one was verified, is kept here as the fallback; [`Current::withdraw`] reinstates it when a
//! block fails, [`Current::mark_verified`] releases it when all pass. So at most three samples
//! are held at once: the fallback, the one in use and one pending (the subscriber's
//! `subscriber_max_borrowed`).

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

/// The accepted snapshot (if any), its preparation, and the fallback.
pub(crate) struct Current<H: SnapshotHolder> {
    rn: Arc<RoutingNetwork>,
    installed: Option<Arc<Prepared<H>>>,
    /// Every block of `installed` passed its check.
    verified: bool,
    /// The last verified snapshot, while `installed` is not verified yet.
    fallback: Option<Validated<H>>,
}

impl<H: SnapshotHolder> Current<H> {
    pub(crate) fn new(rn: Arc<RoutingNetwork>) -> Self {
        Current {
            rn,
            installed: None,
            verified: false,
            fallback: None,
        }
    }

    pub(crate) fn meta(&self) -> Option<Meta> {
        self.installed.as_deref().map(Meta::of)
    }

    /// The prepared snapshot; `None` before the first one (or after the only one was
    /// withdrawn).
    pub(crate) fn get(&self) -> Option<&Arc<Prepared<H>>> {
        self.installed.as_ref()
    }

    /// The snapshot in use has had every block checked.
    pub(crate) fn is_verified(&self) -> bool {
        self.verified
    }

    /// Makes `snap` current (not verified yet) and prepares it, the parallel parts on `par`
    /// (the replanning pool, idle then). The previous one becomes the fallback if it was
    /// verified (the older fallback is released), and is released otherwise, here, on the
    /// caller's thread, unless someone still holds the previous preparation (then it lives on
    /// with them). Refused only for a snapshot validated for another network (the current one
    /// stays).
    pub(crate) fn install(
        &mut self,
        snap: Validated<H>,
        par: &dyn Parallel,
    ) -> Result<(), SnapshotError> {
        let old = self.put(snap, par)?;
        if std::mem::replace(&mut self.verified, false) {
            if let Some(old) = old {
                self.fallback = Some(old);
            }
        }
        Ok(())
    }

    /// Every block of the snapshot in use passed: the fallback is released.
    pub(crate) fn mark_verified(&mut self) {
        self.verified = true;
        self.fallback = None;
    }

    /// A block of the snapshot in use failed: it is dropped and the fallback, verified,
    /// reinstated (prepared on `par`). Returns whether one was reinstated; without a
    /// fallback there is no snapshot in use afterwards.
    pub(crate) fn withdraw(&mut self, par: &dyn Parallel) -> bool {
        self.verified = false;
        match self.fallback.take() {
            Some(f) => {
                // A fallback was validated for this network, so `put` cannot refuse it.
                let ok = self.put(f, par).is_ok();
                self.verified = ok;
                ok
            }
            None => {
                self.installed = None;
                false
            }
        }
    }

    /// Puts `snap` in place and prepares it; returns the snapshot it replaced (`None` if there
    /// was none, or if workers still hold it: then it lives on with them).
    fn put(
        &mut self,
        snap: Validated<H>,
        par: &dyn Parallel,
    ) -> Result<Option<Validated<H>>, SnapshotError> {
        match self.installed.as_mut().and_then(Arc::get_mut) {
            Some(p) => Ok(Some(p.replace(snap, par)?)),
            None => {
                let fresh = Arc::new(Prepared::new(self.rn.clone(), snap, par)?);
                let old = self.installed.replace(fresh);
                // Held by a worker or a caller's clone: the fallback cannot be taken from it.
                Ok(old
                    .and_then(|a| Arc::try_unwrap(a).ok())
                    .map(Prepared::into_snapshot))
            }
        }
    }
}
