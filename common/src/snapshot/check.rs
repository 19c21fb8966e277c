//! The two halves of validation: the summary check, `O(n_arcs)`, that makes a snapshot safe
//! to route on, and the block check, `O(n_values)`, of the bulk's integrity, one block at a
//! time, which a router runs off its critical path (docs/WIRE.md, "Validation").

use super::layout::{split_by_arc, PayloadLayout};
use super::{bytes, SnapshotError, SnapshotView};

/// Every published minimum finite and positive, every last value finite and at least its
/// arc's minimum; the first arc that breaks it is named.
pub(super) fn summaries(view: &SnapshotView<'_>) -> Result<(), SnapshotError> {
    // Fast verdict first (vectorises), then the slow path names the arc.
    let ok = view
        .mins()
        .iter()
        .zip(view.lasts())
        .fold(true, |ok, (&m, &l)| {
            ok & (m > 0.0) & (m <= f32::MAX) & (l >= m) & (l <= f32::MAX)
        });
    if ok {
        return Ok(());
    }
    for (arc, (&min, &last)) in view.mins().iter().zip(view.lasts()).enumerate() {
        let arc = arc as u32;
        if !(min > 0.0 && min <= f32::MAX) {
            return Err(SnapshotError::BadMinimum { arc, value: min });
        }
        if !(last >= min && last <= f32::MAX) {
            return Err(SnapshotError::BadLast {
                arc,
                value: last,
                min,
            });
        }
    }
    Ok(())
}

/// Block `b` of a view whose header, sizes and summaries are checked: its CRC-32 is the
/// published one, and each of its values is finite, positive, at least its arc's minimum and,
/// in an arc's last slot, equal to the arc's published last value. The first failure in
/// payload order is named. A block past the end is fine (there is nothing to check).
pub(super) fn block(view: &SnapshotView<'_>, b: usize) -> Result<(), SnapshotError> {
    let layout = PayloadLayout::of(view.header);
    let range = layout.block(b);
    let Some(values) = view.tt.get(range.clone()) else {
        return Ok(());
    };
    let expected = view.block_checksum(b);
    let found = crc32fast::hash(bytes::f32_bytes(values));
    if found != expected {
        return Err(SnapshotError::BlockChecksum {
            block: b as u32,
            expected,
            found,
        });
    }
    let k = layout.n_slots;
    if k == 0 {
        return Ok(());
    }
    let (mins, lasts) = (view.mins(), view.lasts());
    let mut i = range.start;
    for run in split_by_arc(values, i % k, k) {
        let (arc, first_slot) = (i / k, i % k);
        let (Some(&min), Some(&last)) = (mins.get(arc), lasts.get(arc)) else {
            // Only a source that changed after its sizes were checked gets here.
            return Err(SnapshotError::Truncated {
                expected: layout.words() * 4,
                found: (view.tt.len() + view.summary.len()) * 4,
            });
        };
        let ok = run
            .iter()
            .fold(true, |ok, &v| ok & (v >= min) & (v <= f32::MAX));
        let end = i + run.len();
        let last_ok = !end.is_multiple_of(k) || run[run.len() - 1].to_bits() == last.to_bits();
        if !(ok && last_ok) {
            return Err(first_bad(run, arc, first_slot, min, last, k));
        }
        i = end;
    }
    Ok(())
}

/// The first value of `run` (arc `arc` from slot `first_slot`) that breaks [`block`]'s rules.
fn first_bad(
    run: &[f32],
    arc: usize,
    first_slot: usize,
    min: f32,
    last: f32,
    k: usize,
) -> SnapshotError {
    let arc32 = arc as u32;
    for (j, &value) in run.iter().enumerate() {
        let slot = (first_slot + j) as u32;
        if !value.is_finite() {
            return SnapshotError::NonFinite { arc: arc32, slot };
        }
        if value <= 0.0 {
            return SnapshotError::NonPositive {
                arc: arc32,
                slot,
                value,
            };
        }
        if value < min {
            return SnapshotError::BelowMinimum {
                arc: arc32,
                slot,
                value,
                min,
            };
        }
        if first_slot + j + 1 == k && value.to_bits() != last.to_bits() {
            return SnapshotError::LastMismatch {
                arc: arc32,
                value,
                last,
            };
        }
    }
    // Not reached: `block` calls this only for a run with a failing value.
    SnapshotError::NonFinite {
        arc: arc32,
        slot: first_slot as u32,
    }
}
