//! The checked snapshot: [`ValidView`] can only be made by validation, so whatever takes one
//! (the routing engine's preparation) never sees a snapshot with no slots, the wrong arc count,
//! reserved flags set, a payload of the wrong size or bad values. [`Validated`] keeps that
//! proof together with the owned source of the bytes, so a long-lived holder (the router's
//! current snapshot) is checked once and viewed as often as needed.

use super::{Expected, PayloadCheck, Snapshot, SnapshotError, SnapshotHeader, SnapshotView};

/// A [`SnapshotView`] that passed [`SnapshotView::validate`] (private field: there is no other
/// way to make one). Every accessor is total: at least one slot, `n_arcs * n_slots` finite
/// positive values, positive finite slot length, finite `t0`, the expected network.
#[derive(Debug, Clone, Copy)]
pub struct ValidView<'a> {
    view: SnapshotView<'a>,
}

impl<'a> ValidView<'a> {
    /// Only validation calls this, after every check passed.
    pub(super) fn checked(view: SnapshotView<'a>) -> Self {
        ValidView { view }
    }

    /// The same bytes as an unchecked view (for code that takes either).
    #[inline]
    pub fn view(&self) -> SnapshotView<'a> {
        self.view
    }

    /// The header.
    #[inline]
    pub fn header(&self) -> &'a SnapshotHeader {
        self.view.header
    }

    /// The payload: exactly `n_arcs * n_slots` finite positive values, arc-major.
    #[inline]
    pub fn tt(&self) -> &'a [f32] {
        self.view.tt
    }

    /// Slots per arc (at least 1).
    #[inline]
    pub fn n_slots(&self) -> usize {
        self.view.n_slots()
    }

    /// Arcs (the network's).
    #[inline]
    pub fn n_arcs(&self) -> usize {
        self.view.header.n_arcs as usize
    }

    /// The fingerprint and arc count it was validated against.
    pub fn expected(&self) -> Expected {
        Expected {
            fingerprint: self.view.header.fingerprint,
            n_arcs: self.view.header.n_arcs,
        }
    }

    /// [`SnapshotView::profile`].
    ///
    /// # Panics
    /// If `arc >= n_arcs` (an arc of another network).
    #[inline]
    pub fn profile(&self, arc: usize) -> &'a [f32] {
        self.view.profile(arc)
    }

    /// [`SnapshotView::slot_of`].
    #[inline]
    pub fn slot_of(&self, t: f64) -> usize {
        self.view.slot_of(t)
    }

    /// [`SnapshotView::slot_end`].
    #[inline]
    pub fn slot_end(&self, k: usize) -> f64 {
        self.view.slot_end(k)
    }
}

impl<'a> From<ValidView<'a>> for SnapshotView<'a> {
    fn from(v: ValidView<'a>) -> Self {
        v.view
    }
}

/// Something that owns a snapshot's bytes and lends them out: a shared-memory sample (zero
/// copy), an owned [`Snapshot`]. Safe to implement: nothing unsafe depends on it.
///
/// `view` must return the same header and payload on every call (a shared borrow of bytes the
/// source owns and does not change). [`Validated`] checks a source once and trusts this from
/// then on; a source that breaks it gets views that may make the engine panic (an arc out of
/// range), never undefined behaviour.
pub trait SnapshotSource {
    /// The bytes, unchecked.
    fn view(&self) -> SnapshotView<'_>;
}

impl SnapshotSource for Snapshot {
    fn view(&self) -> SnapshotView<'_> {
        Snapshot::view(self)
    }
}

impl<T: SnapshotSource + ?Sized> SnapshotSource for &T {
    fn view(&self) -> SnapshotView<'_> {
        (**self).view()
    }
}

impl<T: SnapshotSource + ?Sized> SnapshotSource for Box<T> {
    fn view(&self) -> SnapshotView<'_> {
        (**self).view()
    }
}

/// A snapshot source that passed validation, and the proof that it did: [`Self::view`] hands
/// out [`ValidView`]s without checking again. Owns the source and borrows nothing, so it can
/// be kept (e.g. in an `Arc` shared with worker threads) as long as needed.
///
/// A validated source cannot be changed: there is no `&mut` access to it.
///
/// ```
/// use tdroute_common::snapshot::{Expected, Validated};
/// use tdroute_common::Snapshot;
/// let s = Snapshot::filled(7, 3, 2, 0.0, 60.0, 1.5);
/// let v = Validated::new(s, &Expected { fingerprint: 7, n_arcs: 3 }).unwrap();
/// assert_eq!(v.view().n_slots(), 2);
/// // A snapshot for another network is refused, with the reason.
/// let other = Snapshot::filled(8, 3, 2, 0.0, 60.0, 1.5);
/// assert!(Validated::new(other, &Expected { fingerprint: 7, n_arcs: 3 }).is_err());
/// ```
///
/// A view borrows the validated source, so it cannot outlive it:
///
/// ```compile_fail
/// use tdroute_common::snapshot::{Expected, Validated};
/// use tdroute_common::Snapshot;
/// let s = Snapshot::filled(7, 3, 2, 0.0, 60.0, 1.5);
/// let v = Validated::new(s, &Expected { fingerprint: 7, n_arcs: 3 }).unwrap();
/// let view = v.view();
/// drop(v); // error: `v` is borrowed by `view`
/// println!("{}", view.tt()[0]);
/// ```
#[derive(Debug)]
pub struct Validated<S> {
    source: S,
}

impl<S: SnapshotSource> Validated<S> {
    /// Validates `source` against `expected` ([`SnapshotView::validate`]); on failure the
    /// source is dropped and the reason returned.
    pub fn new(source: S, expected: &Expected) -> Result<Self, SnapshotError> {
        Self::new_with(source, expected, PayloadCheck::of)
    }

    /// [`Self::new`] with the payload scan done by `scan`, as in
    /// [`SnapshotView::validate_with`] (e.g. spread over worker threads).
    pub fn new_with(
        source: S,
        expected: &Expected,
        scan: impl FnOnce(&[f32]) -> PayloadCheck,
    ) -> Result<Self, SnapshotError> {
        source.view().validate_with(expected, scan)?;
        Ok(Validated { source })
    }

    /// The checked view (no check repeated).
    #[inline]
    pub fn view(&self) -> ValidView<'_> {
        ValidView::checked(self.source.view())
    }

    /// The source, read-only (e.g. its receive time).
    pub fn source(&self) -> &S {
        &self.source
    }

    /// Gives the source back, dropping the proof.
    pub fn into_source(self) -> S {
        self.source
    }
}
