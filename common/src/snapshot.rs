//! The snapshot: the one contract between predictor and router (docs/WIRE.md).
//!
//! A fixed-size `repr(C)` [`SnapshotHeader`] followed by the payload (layout version 2,
//! `layout.rs`): the values `f32[n_arcs * n_slots]`, arc-major (`tt[arc * n_slots + k]` is the
//! predicted time (s) to traverse `arc` at the speed of slot `k`, which covers
//! `[t0 + k*slot, t0 + (k+1)*slot)`; beyond the last slot the last value holds), then per arc
//! its smallest value and its last-slot value, then a CRC-32 per 64 KiB block of values. A
//! snapshot file is exactly the header bytes followed by the payload bytes, the same bytes as
//! the shared-memory sample, so files, tests and the IPC path share one format. All numbers are
//! little-endian (the only byte order the tool runs on); see docs/WIRE.md for offsets.
//!
//! A [`SnapshotView`] is what arrived: nothing about it is trusted. Validation turns it into a
//! [`ValidView`], the only kind of view the routing engine prepares, so an unchecked snapshot
//! (no slots, wrong arc count, reserved flags set, payload of the wrong size, bad summaries)
//! cannot reach a search. It comes in two halves: the summary check
//! ([`SnapshotView::validate_usable`], `O(n_arcs)`) makes a snapshot safe to route on, because
//! every value is read under the read rule (`read.rs`: never below the arc's published
//! minimum, never infinite); the block check ([`ValidView::check_block`]) verifies the bulk's
//! integrity and can run later, block by block, on other threads. [`SnapshotView::validate`]
//! does both. [`Validated`] keeps the proof with an owned snapshot source (a shared-memory
//! sample, a [`Snapshot`]) so it need not be checked again.
//!
//! The byte views of the header and payload are this module's only `unsafe` code (`bytes.rs`).
#![warn(missing_docs)]

mod bytes;
mod check;
mod layout;
mod read;
mod valid;

pub use layout::{seal_parts, PayloadLayout, BLOCK_VALUES};
pub use read::{read, ArcValues};
pub use valid::{SnapshotSource, ValidView, Validated};

use std::io::Write;
use std::path::Path;

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

/// `magic` of every snapshot.
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"TDRSNAP\0";
/// Layout version; bumped on any change of the header or payload layout. Version 2 added the
/// per-arc summaries and the block checksums after the values; version 1 (the values alone,
/// one checksum over them) is refused with [`SnapshotError::UnsupportedVersion`].
pub const SNAPSHOT_VERSION: u32 = 2;
/// `params.speed_law` of snapshots that no traffic model produced (profiles, tests, benches).
pub const NOT_FROM_MODEL: u32 = u32::MAX;

/// Parameters of the traffic model run that produced a snapshot (for provenance only).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("tdroute::ModelParams")
)]
pub struct ModelParams {
    /// Seed of the predictor run.
    pub seed: u64,
    /// The speed law's `alpha` (docs/MODEL.md).
    pub alpha: f32,
    /// The speed law's `beta` (docs/MODEL.md).
    pub beta: f32,
    /// Simulation step (s).
    pub sim_dt_s: f32,
    /// Vehicles in the live state when the rollout started.
    pub n_vehicles: u32,
    /// 0 = continuous three-regime law, 1 = paper-literal; [`NOT_FROM_MODEL`] otherwise.
    pub speed_law: u32,
    /// Identifier of the next-arc transform (see the predictor docs).
    pub turn_transform: u32,
    /// Reserved, zero (room for more provenance without a layout change).
    pub reserved: [u32; 6],
}

/// The fixed-size snapshot header. 128 bytes, no implicit padding, every field naturally aligned.
/// In shared memory it is the iceoryx2 user header (type name `tdroute::SnapshotHeader`) of the
/// `[f32]` snapshot samples.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "ipc",
    derive(ZeroCopySend),
    type_name("tdroute::SnapshotHeader")
)]
pub struct SnapshotHeader {
    /// [`SNAPSHOT_MAGIC`].
    pub magic: [u8; 8],
    /// [`SNAPSHOT_VERSION`].
    pub version: u32,
    /// `size_of::<SnapshotHeader>()` = 128.
    pub header_size: u32,
    /// [`crate::RoadNetwork::fingerprint`] of the network the payload is for.
    pub fingerprint: u64,
    /// Increases by one per published snapshot of a producer run.
    pub sequence: u64,
    /// CLOCK_MONOTONIC (ns) when the producer finished writing the payload.
    pub producer_timestamp_ns: u64,
    /// Simulation time (s) at the start of slot 0.
    pub t0_s: f64,
    /// Slot length (s).
    pub slot_s: f64,
    /// Number of time slots per arc (at least 1 in a valid snapshot).
    pub n_slots: u32,
    /// Number of arcs; must be the network's.
    pub n_arcs: u32,
    /// CRC-32 (IEEE) of the payload's summary section (minima, last values, block checksums).
    pub checksum: u32,
    /// Reserved, zero: a consumer refuses a snapshot with any bit set
    /// ([`SnapshotError::FlagsSet`]), so a future producer can give bits a meaning that an old
    /// router must not ignore.
    pub flags: u32,
    /// Provenance of the values (not checked).
    pub params: ModelParams,
}

const _: () = assert!(std::mem::size_of::<SnapshotHeader>() == 128);
const _: () = assert!(std::mem::size_of::<ModelParams>() == 56);

/// A header for an empty snapshot (magic, version and size set, everything else zero). iceoryx2
/// writes it into every loaned sample before the publisher overwrites it.
impl Default for SnapshotHeader {
    fn default() -> Self {
        SnapshotHeader::new(0, 0, 0, 0.0, 0.0)
    }
}

impl SnapshotHeader {
    /// A header for `n_arcs x n_slots` values; checksum and timestamp are filled by
    /// [`Snapshot::seal`] or [`seal_payload`].
    pub fn new(fingerprint: u64, n_arcs: u32, n_slots: u32, t0_s: f64, slot_s: f64) -> Self {
        SnapshotHeader {
            magic: SNAPSHOT_MAGIC,
            version: SNAPSHOT_VERSION,
            header_size: std::mem::size_of::<SnapshotHeader>() as u32,
            fingerprint,
            sequence: 0,
            producer_timestamp_ns: 0,
            t0_s,
            slot_s,
            n_slots,
            n_arcs,
            checksum: 0,
            flags: 0,
            params: ModelParams {
                speed_law: NOT_FROM_MODEL,
                ..ModelParams::default()
            },
        }
    }

    /// Number of payload words (4 bytes each: values, then summaries) the header announces:
    /// the length of a shared-memory sample's `f32` slice.
    pub fn payload_len(&self) -> usize {
        PayloadLayout::of(self).words()
    }

    /// Number of travel-time values (`n_arcs * n_slots`), the first section of the payload.
    pub fn n_values(&self) -> usize {
        PayloadLayout::of(self).n_values()
    }

    /// The header's bytes exactly as they are on the wire and in a file.
    pub fn as_bytes(&self) -> &[u8] {
        bytes::header_bytes(self)
    }

    /// Reads a header from the first 128 bytes; checks only the magic, version, size and flags.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, SnapshotError> {
        let size = std::mem::size_of::<Self>();
        if bytes.len() < size {
            return Err(SnapshotError::Truncated {
                expected: size,
                found: bytes.len(),
            });
        }
        let h = bytes::read_header(bytes);
        h.check_format()?;
        Ok(h)
    }

    fn check_format(&self) -> Result<(), SnapshotError> {
        if self.magic != SNAPSHOT_MAGIC {
            return Err(SnapshotError::BadMagic { found: self.magic });
        }
        if self.version == 1 {
            return Err(SnapshotError::OldVersion);
        }
        if self.version != SNAPSHOT_VERSION {
            return Err(SnapshotError::UnsupportedVersion {
                found: self.version,
            });
        }
        if self.header_size as usize != std::mem::size_of::<Self>() {
            return Err(SnapshotError::BadHeaderSize {
                found: self.header_size,
            });
        }
        if self.flags != 0 {
            return Err(SnapshotError::FlagsSet { found: self.flags });
        }
        Ok(())
    }
}

/// The largest `|t0_s|` a valid snapshot has (s; about 31,700 years from the clock's zero). The
/// clock is the predictor's simulation clock; bounding it keeps every time the router computes
/// near it precise to a millisecond in `f64` (its spacing at 1e12 is 1.2e-4 s), so a corrupt or
/// hostile header cannot make arrivals collapse onto their departure.
pub const MAX_T0_S: f64 = 1e12;

/// The longest slot a valid snapshot has (s): one day, the predictor's own `--slot-seconds`
/// bound.
pub const MAX_SLOT_S: f64 = 86_400.0;

/// Why a snapshot was refused. Each failure has its own variant and [`SnapshotError::reason`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[allow(missing_docs)] // the fields are named by the messages
pub enum SnapshotError {
    /// The file could not be read (the message names the path).
    #[error("cannot read snapshot: {0}")]
    Io(String),
    /// `magic` is not [`SNAPSHOT_MAGIC`]: not a snapshot at all.
    #[error(
        "not a snapshot: magic {}, expected {} (\"TDRSNAP\\0\")",
        magic_hex(.found),
        magic_hex(&SNAPSHOT_MAGIC)
    )]
    BadMagic { found: [u8; 8] },
    /// A layout this build does not know.
    #[error("unsupported snapshot layout version {found}, expected {SNAPSHOT_VERSION}")]
    UnsupportedVersion { found: u32 },
    /// Layout version 1 (values only, no per-arc summaries or block checksums): written by an
    /// older predictor.
    #[error(
        "snapshot layout version 1 is no longer read: this build reads version {SNAPSHOT_VERSION} \
         (per-arc minima, last values and block checksums after the values, docs/WIRE.md); \
         write the snapshot again with this build's tdroute-predictor"
    )]
    OldVersion,
    /// `header_size` is not 128.
    #[error("header_size {found}, expected 128")]
    BadHeaderSize { found: u32 },
    /// The reserved `flags` are not zero: a producer meant something this build does not know.
    #[error("reserved header flags {found:#010x} set, expected 0")]
    FlagsSet { found: u32 },
    /// Fewer bytes (or values) than the header announces.
    #[error("wrong size: {found} bytes where the header announces {expected} (truncated)")]
    Truncated { expected: usize, found: usize },
    /// More bytes (or values) than the header announces: not a truncation, but just as wrong.
    #[error("wrong size: {found} bytes where the header announces {expected} (too long)")]
    TooLong { expected: usize, found: usize },
    /// The header's fingerprint is not the network's.
    #[error(
        "snapshot is for another network: fingerprint {found:#018x}, expected {expected:#018x}"
    )]
    WrongFingerprint { expected: u64, found: u64 },
    /// `n_arcs` is not the network's arc count.
    #[error("snapshot has {found} arcs, the network has {expected}")]
    WrongArcCount { expected: u32, found: u32 },
    /// `n_slots` is 0: there is no travel time to look up.
    #[error("snapshot has no time slots (n_slots = 0)")]
    ZeroSlots,
    /// `slot_s` is zero, negative, NaN or above [`MAX_SLOT_S`].
    #[error("slot length {0} s is not in (0, 86400]")]
    BadSlotLength(f64),
    /// `t0_s` is NaN, infinite or farther than [`MAX_T0_S`] from 0.
    #[error("t0 {0} s is not within [-1e12, 1e12]")]
    BadT0(f64),
    /// The CRC-32 of the payload's summary section is not the header's `checksum`.
    #[error("summary checksum {found:#010x}, header says {expected:#010x}")]
    ChecksumMismatch { expected: u32, found: u32 },
    /// The CRC-32 of a block of values is not the one the summary publishes.
    #[error("checksum of value block {block} is {found:#010x}, the summary says {expected:#010x}")]
    BlockChecksum {
        block: u32,
        expected: u32,
        found: u32,
    },
    /// A published minimum is not finite and positive.
    #[error("published minimum of arc {arc} is {value}, expected finite and > 0")]
    BadMinimum { arc: u32, value: f32 },
    /// A published last value is infinite, NaN or below the arc's minimum.
    #[error(
        "published last value of arc {arc} is {value}, expected finite and >= its minimum {min}"
    )]
    BadLast { arc: u32, value: f32, min: f32 },
    /// A value is below its arc's published minimum.
    #[error("travel time of arc {arc} in slot {slot} is {value}, below the arc's published minimum {min}")]
    BelowMinimum {
        arc: u32,
        slot: u32,
        value: f32,
        min: f32,
    },
    /// An arc's last-slot value is not its published last value.
    #[error("last-slot travel time of arc {arc} is {value}, the summary says {last}")]
    LastMismatch { arc: u32, value: f32, last: f32 },
    /// A travel time is NaN or infinite (the first one, in payload order).
    #[error("travel time of arc {arc} in slot {slot} is not finite")]
    NonFinite { arc: u32, slot: u32 },
    /// A travel time is zero or negative (the first one, in payload order).
    #[error("travel time of arc {arc} in slot {slot} is {value}, expected > 0")]
    NonPositive { arc: u32, slot: u32, value: f32 },
}

/// The 8 magic bytes as one hex number in file order (`0x5444525353...`), as a hex dump shows
/// them: the decimal list `[84, 68, ...]` tells a reader nothing.
fn magic_hex(m: &[u8; 8]) -> String {
    let mut s = String::from("0x");
    for b in m {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

impl SnapshotError {
    /// Stable short name of the failure, used as a counter key in the router status.
    pub fn reason(&self) -> Reason {
        use SnapshotError::*;
        match self {
            Io(_) | Truncated { .. } | TooLong { .. } | ZeroSlots | WrongArcCount { .. } => {
                Reason::Size
            }
            BadMagic { .. }
            | UnsupportedVersion { .. }
            | OldVersion
            | BadHeaderSize { .. }
            | FlagsSet { .. } => Reason::Format,
            WrongFingerprint { .. } => Reason::Network,
            BadSlotLength(_) | BadT0(_) => Reason::Header,
            ChecksumMismatch { .. } | BlockChecksum { .. } => Reason::Checksum,
            NonFinite { .. }
            | NonPositive { .. }
            | BadMinimum { .. }
            | BadLast { .. }
            | BelowMinimum { .. }
            | LastMismatch { .. } => Reason::Values,
        }
    }
}

/// Classes of rejection, counted separately by the router (the status counters of
/// docs/WIRE.md, in this order: the numbers are part of the wire contract).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Reason {
    /// Not a snapshot of this layout: magic, version, header size, reserved flags.
    Format = 0,
    /// Dimensions or size: no slots, wrong arc count, payload too short or too long.
    Size = 1,
    /// For another network (fingerprint).
    Network = 2,
    /// Header numbers: slot length, t0.
    Header = 3,
    /// Summary or block checksum.
    Checksum = 4,
    /// A travel time that is not finite and positive, or a summary that disagrees with the
    /// values (a minimum above a value, a last value that is not the last slot's).
    Values = 5,
}

impl Reason {
    /// Every reason, in counter order.
    pub const ALL: [Reason; 6] = [
        Reason::Format,
        Reason::Size,
        Reason::Network,
        Reason::Header,
        Reason::Checksum,
        Reason::Values,
    ];
    /// The counter's name in the status output (`snapshots_rejected.<name>`).
    pub fn name(self) -> &'static str {
        match self {
            Reason::Format => "format",
            Reason::Size => "size",
            Reason::Network => "network",
            Reason::Header => "header",
            Reason::Checksum => "checksum",
            Reason::Values => "values",
        }
    }
}

/// The payload bytes of `tt` (no copy).
pub fn payload_bytes(tt: &[f32]) -> &[u8] {
    bytes::f32_bytes(tt)
}

/// CRC-32 (IEEE) of the bytes of `words`: the checksum of a block and of the summary section.
pub fn checksum(words: &[f32]) -> u32 {
    crc32fast::hash(payload_bytes(words))
}

/// Seals a whole payload written in place (e.g. a shared-memory sample): writes the summary
/// section after the values from the values and sets the header's `checksum`
/// ([`seal_parts`]). `payload` is the sample's `f32` slice, `header.payload_len()` words;
/// a shorter one (a test's deliberately wrong size) is sealed over what is there.
pub fn seal_payload(header: &mut SnapshotHeader, payload: &mut [f32]) {
    let n = header.n_values().min(payload.len());
    let (tt, summary) = payload.split_at_mut(n);
    seal_parts(header, tt, summary);
}

/// What a router expects of every snapshot: the network it loaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Expected {
    /// [`crate::RoadNetwork::fingerprint`].
    pub fingerprint: u64,
    /// [`crate::RoadNetwork::n_arcs`].
    pub n_arcs: u32,
}

impl Expected {
    /// What a snapshot for `net` must announce.
    pub fn of(net: &crate::RoadNetwork) -> Self {
        Expected {
            fingerprint: net.fingerprint(),
            n_arcs: net.n_arcs() as u32,
        }
    }
}

/// A borrowed snapshot as it arrived: a header and its payload, e.g. straight out of shared
/// memory. Nothing about it is checked; [`Self::validate`] makes the [`ValidView`] that the
/// routing engine takes.
#[derive(Debug, Clone, Copy)]
pub struct SnapshotView<'a> {
    /// The header as received.
    pub header: &'a SnapshotHeader,
    /// The values as received (`n_arcs * n_slots` in a valid snapshot), arc-major.
    pub tt: &'a [f32],
    /// The summary section as received: minima, last values, block checksums
    /// ([`PayloadLayout`]).
    pub summary: &'a [f32],
}

impl<'a> SnapshotView<'a> {
    /// A view of `header` and a whole payload (values then summaries, e.g. a sample's slice),
    /// unchecked: split after the values the header announces (a payload shorter than that is
    /// all values, and fails the size check).
    pub fn new(header: &'a SnapshotHeader, payload: &'a [f32]) -> Self {
        let n = header.n_values().min(payload.len());
        let (tt, summary) = payload.split_at(n);
        SnapshotView {
            header,
            tt,
            summary,
        }
    }

    /// A view of `header`, its values `tt` and its summary section, unchecked.
    pub fn from_parts(header: &'a SnapshotHeader, tt: &'a [f32], summary: &'a [f32]) -> Self {
        SnapshotView {
            header,
            tt,
            summary,
        }
    }

    /// The payload's layout as the header announces it.
    pub fn layout(&self) -> PayloadLayout {
        PayloadLayout::of(self.header)
    }

    /// The published per-arc minima (empty if the summary is too short for them).
    pub fn mins(&self) -> &'a [f32] {
        let n = self.header.n_arcs as usize;
        self.summary.get(..n).unwrap_or(&[])
    }

    /// The published per-arc last-slot values (empty if the summary is too short for them).
    pub fn lasts(&self) -> &'a [f32] {
        let n = self.header.n_arcs as usize;
        self.summary.get(n..2 * n).unwrap_or(&[])
    }

    /// The published CRC-32 of value block `b` (0 if the summary does not have it).
    pub fn block_checksum(&self, b: usize) -> u32 {
        let at = (self.header.n_arcs as usize * 2).saturating_add(b);
        self.summary.get(at).map_or(0, |w| w.to_bits())
    }

    /// Arc `arc`'s values under the read rule ([`ArcValues`]: never below the published
    /// minimum, never infinite, the last slot read from the summary).
    ///
    /// # Panics
    /// If `arc` is past the payload or its summaries (never on a [`ValidView`] for an arc of
    /// its network).
    #[inline]
    pub fn arc(&self, arc: usize) -> ArcValues<'a> {
        let k = self.n_slots();
        let start = arc * k;
        let head = &self.tt[start..start + k.saturating_sub(1)];
        let n = self.header.n_arcs as usize;
        ArcValues::new(head, self.summary[arc], self.summary[n + arc])
    }

    /// The header's slot count.
    #[inline]
    pub fn n_slots(&self) -> usize {
        self.header.n_slots as usize
    }

    /// The travel-time profile of one arc, one value per slot, as published (not under the
    /// read rule: for display and for checking a producer; a search reads [`Self::arc`]).
    ///
    /// # Panics
    /// If `arc` is past the payload (never on a [`ValidView`] for an arc of its network).
    #[inline]
    pub fn profile(&self, arc: usize) -> &'a [f32] {
        let k = self.n_slots();
        &self.tt[arc * k..arc * k + k]
    }

    /// Slot of simulation time `t`, clamped to `[0, n_slots - 1]` (0 if there are no slots).
    #[inline]
    pub fn slot_of(&self, t: f64) -> usize {
        let k = ((t - self.header.t0_s) / self.header.slot_s).floor();
        if k <= 0.0 {
            0
        } else {
            (k as usize).min(self.n_slots().saturating_sub(1))
        }
    }

    /// End (s) of slot `k`.
    #[inline]
    pub fn slot_end(&self, k: usize) -> f64 {
        self.header.t0_s + (k as f64 + 1.0) * self.header.slot_s
    }

    /// Every check a consumer makes before it uses a snapshot, in a fixed order: format
    /// (magic, version, header size, reserved flags), network, dimensions, header numbers,
    /// size, summary checksum, summaries, then every block of values (its checksum, every
    /// value finite, positive, at least its arc's minimum, the last slot equal to the arc's
    /// last value). The checked view is the only kind the routing engine prepares.
    pub fn validate(&self, expected: &Expected) -> Result<ValidView<'a>, SnapshotError> {
        self.validate_with(expected, |v| v.check_blocks(0..v.n_blocks()))
    }

    /// The summary half of validation alone, `O(n_arcs)`: everything [`Self::validate`]
    /// checks except the blocks of values. The view is safe to route on (the read rule bounds
    /// every value by the checked summaries); the bulk's integrity is the caller's to check
    /// later with [`ValidView::check_block`] (a router's idle workers do).
    pub fn validate_usable(&self, expected: &Expected) -> Result<ValidView<'a>, SnapshotError> {
        self.checked(Some(expected))?;
        Ok(ValidView::checked(*self))
    }

    /// [`Self::validate`] with the block checks done by `blocks`, which must return the first
    /// failure of [`ValidView::check_block`] over every block in order: e.g. the blocks split
    /// over threads. Same result.
    pub fn validate_with(
        &self,
        expected: &Expected,
        blocks: impl FnOnce(&ValidView<'a>) -> Result<(), SnapshotError>,
    ) -> Result<ValidView<'a>, SnapshotError> {
        let v = self.validate_usable(expected)?;
        blocks(&v)?;
        Ok(v)
    }

    /// The checks that need no network: header numbers, sizes, checksums, summaries, values.
    pub fn validate_self(&self) -> Result<(), SnapshotError> {
        self.checked(None)?;
        ValidView::checked(*self).check_blocks(0..self.layout().n_blocks())
    }

    /// The summary half in order (format, then the network if `expected` is given, then the
    /// rest).
    fn checked(&self, expected: Option<&Expected>) -> Result<(), SnapshotError> {
        let h = self.header;
        h.check_format()?;
        if let Some(expected) = expected {
            if h.fingerprint != expected.fingerprint {
                return Err(SnapshotError::WrongFingerprint {
                    expected: expected.fingerprint,
                    found: h.fingerprint,
                });
            }
            if h.n_arcs != expected.n_arcs {
                return Err(SnapshotError::WrongArcCount {
                    expected: expected.n_arcs,
                    found: h.n_arcs,
                });
            }
        }
        if h.n_slots == 0 {
            return Err(SnapshotError::ZeroSlots);
        }
        if !(h.slot_s > 0.0 && h.slot_s <= MAX_SLOT_S) {
            return Err(SnapshotError::BadSlotLength(h.slot_s));
        }
        if !h.t0_s.is_finite() || h.t0_s.abs() > MAX_T0_S {
            return Err(SnapshotError::BadT0(h.t0_s));
        }
        let layout = self.layout();
        check_len(
            layout.words().saturating_mul(4),
            (self.tt.len() + self.summary.len()) * 4,
        )?;
        if self.tt.len() != layout.n_values() {
            // The right total split wrongly: only a view made from parts gets here.
            return Err(SnapshotError::Truncated {
                expected: layout.n_values() * 4,
                found: self.tt.len() * 4,
            });
        }
        let found = checksum(self.summary);
        if found != h.checksum {
            return Err(SnapshotError::ChecksumMismatch {
                expected: h.checksum,
                found,
            });
        }
        check::summaries(self)
    }
}

/// `found` bytes where `expected` are announced: [`SnapshotError::Truncated`] if fewer,
/// [`SnapshotError::TooLong`] if more.
fn check_len(expected: usize, found: usize) -> Result<(), SnapshotError> {
    match found.cmp(&expected) {
        std::cmp::Ordering::Less => Err(SnapshotError::Truncated { expected, found }),
        std::cmp::Ordering::Greater => Err(SnapshotError::TooLong { expected, found }),
        std::cmp::Ordering::Equal => Ok(()),
    }
}

/// An owned snapshot (files, tests, the predictor's reference path). Its fields are open for
/// building one; what a consumer uses goes through [`SnapshotView::validate`] first.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The header (call [`Snapshot::seal`] after changing the payload).
    pub header: SnapshotHeader,
    /// The values, arc-major.
    pub tt: Vec<f32>,
    /// The summary section (minima, last values, block checksums), written by
    /// [`Snapshot::seal`] from `tt`.
    pub summary: Vec<f32>,
}

impl Snapshot {
    /// A snapshot of `n_arcs x n_slots` values, all `fill`.
    pub fn filled(
        fingerprint: u64,
        n_arcs: usize,
        n_slots: usize,
        t0_s: f64,
        slot_s: f64,
        fill: f32,
    ) -> Self {
        let header = SnapshotHeader::new(fingerprint, n_arcs as u32, n_slots as u32, t0_s, slot_s);
        let mut s = Snapshot {
            header,
            tt: vec![fill; n_arcs * n_slots],
            summary: Vec::new(),
        };
        s.seal();
        s
    }

    /// A snapshot of `net` with every slot at free-flow time.
    pub fn free_flow(net: &crate::RoadNetwork, n_slots: usize, slot_s: f64) -> Self {
        let mut s = Self::filled(net.fingerprint(), net.n_arcs(), n_slots, 0.0, slot_s, 0.0);
        for arc in 0..net.n_arcs() {
            let ff = net.free_flow_time_s(arc);
            s.tt[arc * n_slots..(arc + 1) * n_slots].fill(ff);
        }
        s.seal();
        s
    }

    /// The unchecked view of this snapshot.
    pub fn view(&self) -> SnapshotView<'_> {
        SnapshotView::from_parts(&self.header, &self.tt, &self.summary)
    }

    /// Recomputes the summaries and checksums after the values changed (the summary is sized
    /// for the header's dimensions; values beyond them, or missing, are left as they are, so
    /// a test can seal a snapshot of the wrong size).
    pub fn seal(&mut self) {
        let len = PayloadLayout::of(&self.header).summary_len();
        self.summary.clear();
        self.summary.resize(len, 0.0);
        seal_parts(&mut self.header, &self.tt, &mut self.summary);
    }

    /// Recomputes the block checksums and the summary checksum but keeps the published
    /// minima and last values as they are: a producer whose summaries disagree with its
    /// values, for tests of the read rule and of the block check.
    pub fn seal_keeping_summaries(&mut self) {
        let n = self.header.n_arcs as usize;
        let keep: Vec<f32> = self.summary.iter().take(2 * n).copied().collect();
        self.seal();
        self.summary[..keep.len()].copy_from_slice(&keep);
        self.header.checksum = checksum(&self.summary);
    }

    /// The file/wire bytes: header then payload (values, then summaries).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(128 + (self.tt.len() + self.summary.len()) * 4);
        out.extend_from_slice(self.header.as_bytes());
        out.extend_from_slice(payload_bytes(&self.tt));
        out.extend_from_slice(payload_bytes(&self.summary));
        out
    }

    /// Parses file/wire bytes. Checks the format and that the size matches the header exactly;
    /// the content checks are [`SnapshotView::validate`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, SnapshotError> {
        let header = SnapshotHeader::from_bytes(bytes)?;
        check_len(
            header.payload_len().saturating_mul(4).saturating_add(128),
            bytes.len(),
        )?;
        Ok(Self::from_words(header, &bytes[128..]))
    }

    /// The snapshot of `header` and the payload `bytes` (a whole number of words), split
    /// after the values the header announces.
    fn from_words(header: SnapshotHeader, bytes: &[u8]) -> Self {
        let mut tt: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        let summary = tt.split_off(header.n_values().min(tt.len()));
        Snapshot {
            header,
            tt,
            summary,
        }
    }

    /// Reads a snapshot file (format and size checked, content not: see [`SnapshotView::validate`]).
    ///
    /// The header is read and checked first, and the payload sized by it and by the file's
    /// length: a stream that never ends (`/dev/zero`, a FIFO) or a header announcing more than
    /// the file holds is an error, not an unbounded read (see `load::text::read_bounded`).
    pub fn read_file(path: &Path) -> Result<Self, SnapshotError> {
        use std::io::Read;
        let io = |e: std::io::Error| SnapshotError::Io(format!("{}: {e}", path.display()));
        let mut f = std::fs::File::open(path).map_err(io)?;
        let meta = f.metadata().map_err(io)?;
        if meta.is_dir() {
            return Err(SnapshotError::Io(format!(
                "{}: is a directory, expected a snapshot file",
                path.display()
            )));
        }
        let mut head = Vec::with_capacity(128);
        (&mut f).take(128).read_to_end(&mut head).map_err(io)?;
        let header = SnapshotHeader::from_bytes(&head)?;
        let expected = header.payload_len().saturating_mul(4).saturating_add(128);
        if meta.is_file() {
            check_len(expected, usize::try_from(meta.len()).unwrap_or(usize::MAX))?;
        }
        // One byte more than announced, so a longer stream shows as the wrong size.
        let want = (expected - 128) as u64 + 1;
        let hint = if meta.is_file() { want - 1 } else { 0 };
        let payload = crate::load::text::read_bounded(path, &mut (&mut f).take(want), hint, &|e| {
            crate::LoadError::io(path, &e)
        })
        .map_err(|e| SnapshotError::Io(e.to_string()))?;
        check_len(expected, 128 + payload.len())?;
        Ok(Self::from_words(header, &payload))
    }

    /// Writes the snapshot to `path` atomically ([`crate::output::write_with`]): a temporary
    /// file beside it, synced, then a rename, so a reader never sees half a snapshot, a failed
    /// write leaves nothing behind, and a target that is not a regular file is refused.
    pub fn write_file(&self, path: &Path) -> Result<(), crate::output::OutputError> {
        crate::output::write_with(path, |tmp| {
            (|| {
                let mut f = std::fs::File::create(tmp)?;
                f.write_all(self.header.as_bytes())?;
                f.write_all(payload_bytes(&self.tt))?;
                f.write_all(payload_bytes(&self.summary))?;
                f.flush()
            })()
            .map_err(|e| format!("cannot write: {e}"))
        })
    }
}
