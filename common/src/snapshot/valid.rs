//! The checked snapshot: [`ValidView`] can only be made by validation, so whatever takes one
//! (the routing engine's preparation) never sees a snapshot with no slots, the wrong arc count,
//! reserved flags set, a payload of the wrong size or bad summaries. [`Validated`] keeps that
//! proof together with the owned source of the bytes, so a long-lived holder (the router's
//! current snapshot) is checked once and viewed as often as needed.

use std::ops::Range;

use super::{check, ArcValues, Expected, Snapshot, SnapshotError, SnapshotHeader, SnapshotView};

/// A [`SnapshotView`] that passed at least the summary half of validation
/// ([`SnapshotView::validate_usable`]; private field: there is no other way to make one).
/// Every accessor is total: at least one slot, `n_arcs * n_slots` values and the summaries
/// after them, positive finite slot length, finite `t0`, the expected network, every minimum
/// finite and positive and every last value finite and at least its minimum. Values read
/// through [`Self::arc`] are therefore finite, positive and at least their arc's minimum
/// whatever the bulk holds; whether the bulk is intact is [`Self::check_block`]'s question.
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

    /// The values as published: exactly `n_arcs * n_slots`, arc-major (finite and positive
    /// only once every block is checked: read them through [`Self::arc`]).
    #[inline]
    pub fn tt(&self) -> &'a [f32] {
        self.view.tt
    }

    /// Per arc its published minimum: finite, positive, a lower bound of every value read.
    #[inline]
    pub fn mins(&self) -> &'a [f32] {
        self.view.mins()
    }

    /// Per arc its published last-slot value: finite and at least the arc's minimum.
    #[inline]
    pub fn lasts(&self) -> &'a [f32] {
        self.view.lasts()
    }

    /// [`SnapshotView::arc`]: arc `arc`'s values under the read rule.
    ///
    /// # Panics
    /// If `arc >= n_arcs` (an arc of another network).
    #[inline]
    pub fn arc(&self, arc: usize) -> ArcValues<'a> {
        self.view.arc(arc)
    }

    /// Checksum blocks of the values.
    pub fn n_blocks(&self) -> usize {
        self.view.layout().n_blocks()
    }

    /// The bulk half of validation for block `b`: its CRC-32 is the published one and its
    /// values are finite, positive, at least their arc's minimum, and in an arc's last slot
    /// equal to the published last value. Blocks are independent: check them in any order, on
    /// any thread; a block past the end passes.
    pub fn check_block(&self, b: usize) -> Result<(), SnapshotError> {
        check::block(&self.view, b)
    }

    /// [`Self::check_block`] for each block of `blocks` in order; the first failure.
    pub fn check_blocks(&self, blocks: Range<usize>) -> Result<(), SnapshotError> {
        blocks.into_iter().try_for_each(|b| self.check_block(b))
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
    /// Validates `source` against `expected` ([`SnapshotView::validate`]: summaries and every
    /// block); on failure the source is dropped and the reason returned.
    pub fn new(source: S, expected: &Expected) -> Result<Self, SnapshotError> {
        source.view().validate(expected)?;
        Ok(Validated { source })
    }

    /// [`Self::new`] with the block checks done by `blocks`, as in
    /// [`SnapshotView::validate_with`] (e.g. spread over worker threads).
    pub fn new_with(
        source: S,
        expected: &Expected,
        blocks: impl FnOnce(&ValidView<'_>) -> Result<(), SnapshotError>,
    ) -> Result<Self, SnapshotError> {
        source.view().validate_with(expected, blocks)?;
        Ok(Validated { source })
    }

    /// The summary half only ([`SnapshotView::validate_usable`], `O(n_arcs)`): safe to route
    /// on at once; the caller checks the blocks later ([`ValidView::check_block`]) and stops
    /// using the snapshot if one fails.
    pub fn usable(source: S, expected: &Expected) -> Result<Self, SnapshotError> {
        source.view().validate_usable(expected)?;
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
