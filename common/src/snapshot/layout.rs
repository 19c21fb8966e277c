//! The version-2 payload layout and the producer's seal (docs/WIRE.md, "Snapshot sample").
//!
//! The payload is one run of 4-byte words: the values `f32[n_arcs * n_slots]` (arc-major), then
//! the per-arc summaries `min[n_arcs]` and `last[n_arcs]` (`f32`), then one CRC-32 per block of
//! [`BLOCK_VALUES`] values (`u32`, stored in the `f32` words bit for bit). The header's
//! `checksum` is the CRC-32 of the summary section (minima, last values and block checksums), so
//! a consumer that checks the header and the summaries reads `O(n_arcs)` bytes, not the whole
//! payload; the block checksums let it check the values later, in parallel and in any order.

use super::{bytes, SnapshotHeader};

/// Values per checksum block: 16,384 `f32` = 64 KiB (fits a core's L2, and a 40 MB payload has
/// ~610 blocks, plenty to spread over workers). The last block of a payload may be shorter.
pub const BLOCK_VALUES: usize = 16 * 1024;

/// Where each section of a version-2 payload is, in words (4 bytes) from the payload's start,
/// for `n_arcs x n_slots` values. Every count saturates instead of overflowing, so a hostile
/// header (`u32::MAX` arcs and slots) gives a size no payload has, never a wrapped one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PayloadLayout {
    /// Arcs.
    pub n_arcs: usize,
    /// Slots per arc.
    pub n_slots: usize,
}

impl PayloadLayout {
    /// The layout of `n_arcs x n_slots` values.
    pub const fn new(n_arcs: usize, n_slots: usize) -> Self {
        PayloadLayout { n_arcs, n_slots }
    }

    /// The layout a header announces.
    pub fn of(h: &SnapshotHeader) -> Self {
        PayloadLayout {
            n_arcs: h.n_arcs as usize,
            n_slots: h.n_slots as usize,
        }
    }

    /// Travel-time values (`n_arcs * n_slots`): the first section.
    pub fn n_values(&self) -> usize {
        self.n_arcs.saturating_mul(self.n_slots)
    }

    /// Checksum blocks of the values (the last one may be short; none without values).
    pub fn n_blocks(&self) -> usize {
        self.n_values().div_ceil(BLOCK_VALUES)
    }

    /// Words of the summary section: minima, last values, block checksums.
    pub fn summary_len(&self) -> usize {
        self.n_arcs
            .saturating_mul(2)
            .saturating_add(self.n_blocks())
    }

    /// Words of the whole payload: values then summary.
    pub fn words(&self) -> usize {
        self.n_values().saturating_add(self.summary_len())
    }

    /// The values of block `b` (an index range into the values section).
    pub fn block(&self, b: usize) -> std::ops::Range<usize> {
        let start = b.saturating_mul(BLOCK_VALUES).min(self.n_values());
        start..start.saturating_add(BLOCK_VALUES).min(self.n_values())
    }
}

/// Writes the summary section of `tt` into `summary` and the header's `checksum`: each arc's
/// smallest value and its last-slot value, the CRC-32 of every block of values, and the CRC-32
/// of the summary itself. One pass over the values, block by block: a block is checksummed and
/// its arcs' minima updated while it is in cache. Sizes are not checked here (a test publisher
/// seals deliberately wrong ones): whatever part of `summary` exists is written.
pub fn seal_parts(header: &mut SnapshotHeader, tt: &[f32], summary: &mut [f32]) {
    let layout = PayloadLayout::of(header);
    let (n_arcs, k) = (layout.n_arcs, layout.n_slots);
    let (mins, rest) = summary.split_at_mut(n_arcs.min(summary.len()));
    let (lasts, blocks) = rest.split_at_mut(n_arcs.min(rest.len()));
    mins.fill(f32::INFINITY);
    lasts.fill(0.0);
    for (b, block) in tt.chunks(BLOCK_VALUES).enumerate() {
        if let Some(w) = blocks.get_mut(b) {
            *w = f32::from_bits(crc32fast::hash(bytes::f32_bytes(block)));
        }
        if k == 0 {
            continue;
        }
        // The arcs of this block, a run of each at a time.
        let mut i = b * BLOCK_VALUES;
        for run in split_by_arc(block, i % k, k) {
            let arc = i / k;
            if let Some(m) = mins.get_mut(arc) {
                // NaN is skipped (`x < m` is false): a NaN value is the values' fault, found by
                // the block check, not a reason to publish a NaN minimum.
                *m = run.iter().fold(*m, |m, &x| if x < m { x } else { m });
            }
            let end = i + run.len();
            if end.is_multiple_of(k) {
                if let Some(l) = lasts.get_mut(arc) {
                    *l = run[run.len() - 1];
                }
            }
            i = end;
        }
    }
    header.checksum = crc32fast::hash(bytes::f32_bytes(summary));
}

/// `block` cut where arcs change, its first value being slot `first_slot` of its arc (`k`
/// slots per arc, `k > 0`).
pub(super) fn split_by_arc(
    block: &[f32],
    first_slot: usize,
    k: usize,
) -> impl Iterator<Item = &[f32]> {
    let head = (k - first_slot).min(block.len());
    let (first, rest) = block.split_at(head);
    std::iter::once(first)
        .filter(|r| !r.is_empty())
        .chain(rest.chunks(k))
}
