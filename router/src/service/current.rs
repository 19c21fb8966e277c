//! The snapshot in use: the validated holder and its preparation, owned together
//! ([`tdroute_engine::Prepared`]) in an `Arc` that the replanning workers clone for a pass,
//! the last snapshot whose bulk was verified, kept prepared as the fallback until the one in
//! use is verified too, and spare tables for the next preparation.
//!
//! Two threads read it at once while a pass runs: the workers (through their clones) and the
//! event-loop thread (requests answered meanwhile, on the same snapshot). The next snapshot is
//! prepared elsewhere (`preparer.rs`, into the spare tables) while this one stays in use, and
//! [`Current::install`] only moves the result in: the new preparation replaces the `Arc`'s
//! contents in place when no one else holds it (between passes the workers have dropped their
//! clones: no allocation per snapshot), or a fresh `Arc` takes its place while the old one
//! lives on with its holders.
//!
//! **Verified or not.** A snapshot is installed as soon as its summaries are checked
//! (`Validated::usable`): the read rule makes it safe to route on. Its blocks are checked
//! afterwards by the workers (`core.rs`). Until that ends, the snapshot it replaced, if that
//! one was verified, is kept here, prepared, as the fallback; [`Current::withdraw`] reinstates
//! it at once (nothing to prepare) when a block fails, [`Current::mark_verified`] releases it
//! when all pass. So at most three samples are held at once: the fallback, the one in use and
//! one more, pending or being prepared (the subscriber's `subscriber_max_borrowed`); the spare
//! tables hold none.

use std::sync::Arc;

use tdroute_engine::{Prepared, SpareTables};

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

/// The accepted snapshot (if any), its preparation, the fallback and the spare tables.
pub(crate) struct Current<H: SnapshotHolder> {
    installed: Option<Arc<Prepared<H>>>,
    /// Every block of `installed` passed its check.
    verified: bool,
    /// The last verified snapshot, prepared, while `installed` is not verified yet.
    fallback: Option<Prepared<H>>,
    /// Tables without a snapshot, for the next preparation.
    spare: Option<SpareTables>,
}

impl<H: SnapshotHolder> Current<H> {
    pub(crate) fn new() -> Self {
        Current {
            installed: None,
            verified: false,
            fallback: None,
            spare: None,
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

    /// Tables to prepare the next snapshot into: recycled (a fresh, empty set while fewer
    /// than three exist: the one in use, the fallback's and this one).
    pub(crate) fn take_spare(&mut self) -> SpareTables {
        self.spare.take().unwrap_or_default()
    }

    /// Takes back tables a refused preparation did not use.
    pub(crate) fn give_spare(&mut self, t: SpareTables) {
        self.spare = Some(t);
    }

    /// Makes `p` current (not verified yet). The previous one becomes the fallback if it was
    /// verified (the older fallback is released) and is released otherwise, here, on the
    /// caller's thread, unless someone still holds it (then it lives on with them). What is
    /// released leaves its tables as the spare.
    pub(crate) fn install(&mut self, p: Prepared<H>) {
        let old = self.put(p);
        if std::mem::replace(&mut self.verified, false) {
            if let Some(old) = old {
                if let Some(f) = self.fallback.replace(old) {
                    self.recycle(f);
                }
            }
        } else if let Some(old) = old {
            self.recycle(old);
        }
    }

    /// Every block of the snapshot in use passed: the fallback is released.
    pub(crate) fn mark_verified(&mut self) {
        self.verified = true;
        if let Some(f) = self.fallback.take() {
            self.recycle(f);
        }
    }

    /// A block of the snapshot in use failed: it is released and the fallback, verified and
    /// still prepared, put in its place (nothing to compute). Returns whether one was
    /// reinstated; without a fallback there is no snapshot in use afterwards.
    pub(crate) fn withdraw(&mut self) -> bool {
        self.verified = false;
        let old = match self.fallback.take() {
            Some(f) => {
                self.verified = true;
                self.put(f)
            }
            None => self.installed.take().and_then(|a| Arc::try_unwrap(a).ok()),
        };
        if let Some(old) = old {
            self.recycle(old);
        }
        self.verified
    }

    /// Puts `p` in place; returns the preparation it replaced (`None` if there was none, or if
    /// someone still holds it: then it lives on with them).
    fn put(&mut self, p: Prepared<H>) -> Option<Prepared<H>> {
        match self.installed.as_mut().and_then(Arc::get_mut) {
            Some(slot) => Some(std::mem::replace(slot, p)),
            None => self
                .installed
                .replace(Arc::new(p))
                .and_then(|a| Arc::try_unwrap(a).ok()),
        }
    }

    /// Releases `p`'s snapshot and keeps its tables as the spare.
    fn recycle(&mut self, p: Prepared<H>) {
        let (snap, tables) = p.into_parts();
        drop(snap);
        self.spare = Some(tables);
    }
}
