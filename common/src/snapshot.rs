//! The snapshot: the one contract between predictor and router (docs/WIRE.md).
//!
//! A fixed-size `repr(C)` [`SnapshotHeader`] followed by the payload `f32[n_arcs * n_slots]`,
//! arc-major: `tt[arc * n_slots + k]` is the predicted time (s) to traverse `arc` at the speed of
//! slot `k`, which covers `[t0 + k*slot, t0 + (k+1)*slot)`; beyond the last slot the last value
//! holds. A snapshot file is exactly the header bytes followed by the payload bytes, the same bytes
//! as the shared-memory sample, so files, tests and the IPC path share one format. All numbers are
//! little-endian (the only byte order the tool runs on); see docs/WIRE.md for offsets.
//!
//! A [`SnapshotView`] is what arrived: nothing about it is trusted. [`SnapshotView::validate`]
//! turns it into a [`ValidView`], the only kind of view the routing engine prepares, so an
//! unchecked snapshot (no slots, wrong arc count, reserved flags set, payload of the wrong size,
//! bad values) cannot reach a search. [`Validated`] keeps that proof with an owned snapshot
//! source (a shared-memory sample, a [`Snapshot`]) so it need not be checked again.
//!
//! The byte views of the header and payload are this module's only `unsafe` code (`bytes.rs`).
#![warn(missing_docs)]

mod bytes;
mod valid;

pub use valid::{SnapshotSource, ValidView, Validated};

use std::io::Write;
use std::path::Path;

#[cfg(feature = "ipc")]
use iceoryx2::prelude::ZeroCopySend;

/// `magic` of every snapshot.
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"TDRSNAP\0";
/// Layout version; bumped on any change of the header or payload layout.
pub const SNAPSHOT_VERSION: u32 = 1;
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
    /// CRC-32 (IEEE) of the payload bytes.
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

    /// Number of payload values the header announces.
    pub fn payload_len(&self) -> usize {
        self.n_arcs as usize * self.n_slots as usize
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
    /// The payload's CRC-32 is not the header's `checksum`.
    #[error("payload checksum {found:#010x}, header says {expected:#010x}")]
    ChecksumMismatch { expected: u32, found: u32 },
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
            | BadHeaderSize { .. }
            | FlagsSet { .. } => Reason::Format,
            WrongFingerprint { .. } => Reason::Network,
            BadSlotLength(_) | BadT0(_) => Reason::Header,
            ChecksumMismatch { .. } => Reason::Checksum,
            NonFinite { .. } | NonPositive { .. } => Reason::Values,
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
    /// Payload checksum.
    Checksum = 4,
    /// A travel time that is not finite and positive.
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

/// CRC-32 of the payload bytes.
pub fn checksum(tt: &[f32]) -> u32 {
    crc32fast::hash(payload_bytes(tt))
}

/// Fills the header's sizes and checksum from `tt`, e.g. after writing into a shared-memory sample.
pub fn seal_payload(header: &mut SnapshotHeader, tt: &[f32]) {
    debug_assert_eq!(tt.len(), header.payload_len());
    header.checksum = checksum(tt);
}

/// Values per chunk of the fused checksum + value pass of validation (64 KB: fits in L2).
const VALIDATE_CHUNK: usize = 16 * 1024;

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
    /// The payload as received (`n_arcs * n_slots` values in a valid snapshot).
    pub tt: &'a [f32],
}

impl<'a> SnapshotView<'a> {
    /// A view of `header` and `tt`, unchecked.
    pub fn new(header: &'a SnapshotHeader, tt: &'a [f32]) -> Self {
        SnapshotView { header, tt }
    }

    /// The header's slot count.
    #[inline]
    pub fn n_slots(&self) -> usize {
        self.header.n_slots as usize
    }

    /// The travel-time profile of one arc, one value per slot.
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
    /// size, checksum, then every value finite and positive. The checked view is the only
    /// kind the routing engine prepares.
    pub fn validate(&self, expected: &Expected) -> Result<ValidView<'a>, SnapshotError> {
        self.validate_with(expected, PayloadCheck::of)
    }

    /// [`Self::validate`] with the payload scan (checksum and value checks) done by `scan`,
    /// which must return [`PayloadCheck::of`] the whole payload: e.g. one part per thread,
    /// combined in order with [`PayloadCheck::combine`]. Same result.
    pub fn validate_with(
        &self,
        expected: &Expected,
        scan: impl FnOnce(&[f32]) -> PayloadCheck,
    ) -> Result<ValidView<'a>, SnapshotError> {
        self.checked_with(Some(expected), scan)?;
        Ok(ValidView::checked(*self))
    }

    /// The checks that need no network: header numbers, sizes, checksum, values.
    pub fn validate_self(&self) -> Result<(), SnapshotError> {
        self.checked_with(None, PayloadCheck::of)
    }

    /// Every check in order (format, then the network if `expected` is given, then the rest),
    /// the payload's by `scan`.
    fn checked_with(
        &self,
        expected: Option<&Expected>,
        scan: impl FnOnce(&[f32]) -> PayloadCheck,
    ) -> Result<(), SnapshotError> {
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
        check_len(h.payload_len().saturating_mul(4), self.tt.len() * 4)?;
        // The checksum verdict comes first; the slow path only runs to name the offending value.
        let PayloadCheck { crc, values_ok } = scan(self.tt);
        let found = crc.finalize();
        if found != h.checksum {
            return Err(SnapshotError::ChecksumMismatch {
                expected: h.checksum,
                found,
            });
        }
        if !values_ok {
            let k = self.n_slots();
            let i = self
                .tt
                .iter()
                .position(|&v| !(v.is_finite() && v > 0.0))
                .unwrap_or(0);
            let (arc, slot) = ((i / k) as u32, (i % k) as u32);
            let value = self.tt[i];
            return Err(if value.is_finite() {
                SnapshotError::NonPositive { arc, slot, value }
            } else {
                SnapshotError::NonFinite { arc, slot }
            });
        }
        Ok(())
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

/// The payload part of validation over a run of values: their checksum state and whether every
/// one is finite and positive. Parts of one payload, combined in order, give the whole's.
#[derive(Debug, Clone)]
pub struct PayloadCheck {
    crc: crc32fast::Hasher,
    values_ok: bool,
}

impl PayloadCheck {
    /// One pass over `part` for both checks: each chunk is checksummed and then scanned while
    /// it is still in cache (two separate passes over a 40 MB snapshot cost twice the memory
    /// traffic).
    pub fn of(part: &[f32]) -> Self {
        let mut crc = crc32fast::Hasher::new();
        let mut values_ok = true;
        for c in part.chunks(VALIDATE_CHUNK) {
            crc.update(payload_bytes(c));
            // No short-circuit: the fold vectorises.
            values_ok &= c
                .iter()
                .fold(true, |ok, &v| ok & (v.is_finite() & (v > 0.0)));
        }
        PayloadCheck { crc, values_ok }
    }

    /// Appends the check of the part right after this one.
    pub fn combine(&mut self, next: &PayloadCheck) {
        self.crc.combine(&next.crc);
        self.values_ok &= next.values_ok;
    }
}

/// An owned snapshot (files, tests, the predictor's reference path). Its fields are open for
/// building one; what a consumer uses goes through [`SnapshotView::validate`] first.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The header (call [`Snapshot::seal`] after changing the payload).
    pub header: SnapshotHeader,
    /// The payload, arc-major.
    pub tt: Vec<f32>,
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
        SnapshotView {
            header: &self.header,
            tt: &self.tt,
        }
    }

    /// Recomputes the checksum after the payload changed.
    pub fn seal(&mut self) {
        seal_payload(&mut self.header, &self.tt);
    }

    /// The file/wire bytes: header then payload.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(128 + self.tt.len() * 4);
        out.extend_from_slice(self.header.as_bytes());
        out.extend_from_slice(payload_bytes(&self.tt));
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
        let tt = bytes[128..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        Ok(Snapshot { header, tt })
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
        let tt = payload
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        Ok(Snapshot { header, tt })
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
                f.flush()
            })()
            .map_err(|e| format!("cannot write: {e}"))
        })
    }
}
