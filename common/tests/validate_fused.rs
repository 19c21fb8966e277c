//! Validation checks the checksum and the values in one chunked pass; this compares it with
//! the obvious two-pass version (whole-payload CRC, then the first bad value) on payloads that
//! span many chunks, with bad values and checksum corruption at random places, both in one piece
//! and split into parts checked apart and combined (as the router does on its workers).

use proptest::prelude::*;
use tdroute_common::snapshot::{checksum, Expected, PayloadCheck, SnapshotHeader, SnapshotView};
use tdroute_common::SnapshotError;

/// The reference: the same checks, in the same order, written the slow obvious way.
fn reference(h: &SnapshotHeader, tt: &[f32]) -> Result<(), SnapshotError> {
    let found = checksum(tt);
    if found != h.checksum {
        return Err(SnapshotError::ChecksumMismatch {
            expected: h.checksum,
            found,
        });
    }
    let k = h.n_slots as usize;
    for (i, &v) in tt.iter().enumerate() {
        let (arc, slot) = ((i / k) as u32, (i % k) as u32);
        if !v.is_finite() {
            return Err(SnapshotError::NonFinite { arc, slot });
        }
        if v <= 0.0 {
            return Err(SnapshotError::NonPositive {
                arc,
                slot,
                value: v,
            });
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn fused_pass_agrees_with_two_passes(
        n_arcs in 1usize..3000,
        n_slots in 1usize..40,
        bad in proptest::collection::vec((0.0f64..1.0, 0u8..5), 0..3),
        spoil_crc in any::<bool>(),
        cuts in proptest::collection::vec(0.0f64..1.0, 0..4),
    ) {
        let mut h = SnapshotHeader::new(7, n_arcs as u32, n_slots as u32, 0.0, 60.0);
        let mut tt: Vec<f32> = (0..n_arcs * n_slots).map(|i| 1.0 + (i % 97) as f32).collect();
        h.checksum = checksum(&tt);
        for (pos, kind) in &bad {
            let i = ((tt.len() - 1) as f64 * pos) as usize;
            tt[i] = [f32::NAN, f32::INFINITY, 0.0, -2.5, f32::NEG_INFINITY][*kind as usize];
        }
        // Bad values either keep the original checksum (mismatch) or are resealed (value error).
        if !spoil_crc {
            h.checksum = checksum(&tt);
        }
        let view = SnapshotView::new(&h, &tt);
        let got = view.validate_self();
        let want = reference(&h, &tt);
        prop_assert_eq!(format!("{got:?}"), format!("{want:?}"));
        // The same payload in parts (empty ones included), checked apart and combined in order.
        let mut at: Vec<usize> = cuts.iter().map(|c| (tt.len() as f64 * c) as usize).collect();
        at.sort_unstable();
        let split = view.validate_with(&Expected { fingerprint: 7, n_arcs: n_arcs as u32 }, |tt| {
            let mut bounds = vec![0];
            bounds.extend(&at);
            bounds.push(tt.len());
            let mut all = PayloadCheck::of(&tt[..0]);
            for w in bounds.windows(2) {
                all.combine(&PayloadCheck::of(&tt[w[0]..w[1]]));
            }
            all
        }).map(|_| ());
        prop_assert_eq!(format!("{split:?}"), format!("{want:?}"));
    }
}
