//! Validation of a layout-2 snapshot against the slow obvious version: the producer's seal
//! (one pass per block: checksum and minima together) against per-arc minima, last values and
//! CRCs computed separately; the block checks against a value-by-value scan in payload order
//! (a block's CRC checked at its first value, then every value against its arc's summaries).
//! Payloads span many blocks, with bad values, spoiled checksums and summaries that disagree
//! with the values at random places, checked in one piece and in parts (as the router's
//! workers do), and the first failure must be the same.

use proptest::prelude::*;
use tdroute_common::snapshot::{checksum, read, Expected, PayloadLayout, BLOCK_VALUES};
use tdroute_common::{Snapshot, SnapshotError};

/// The reference summaries of `tt`: per arc the smallest value (NaN skipped) and the last.
fn reference_summaries(tt: &[f32], k: usize) -> (Vec<f32>, Vec<f32>) {
    let mins = tt
        .chunks(k)
        .map(|p| {
            p.iter()
                .copied()
                .filter(|v| !v.is_nan())
                .fold(f32::INFINITY, f32::min)
        })
        .collect();
    let lasts = tt.chunks(k).map(|p| p[k - 1]).collect();
    (mins, lasts)
}

/// The reference block check, value by value.
fn reference_blocks(s: &Snapshot) -> Result<(), SnapshotError> {
    let k = s.header.n_slots as usize;
    let n = s.header.n_arcs as usize;
    let (mins, lasts) = (&s.summary[..n], &s.summary[n..2 * n]);
    for (i, &v) in s.tt.iter().enumerate() {
        if i % BLOCK_VALUES == 0 {
            let b = i / BLOCK_VALUES;
            let end = (i + BLOCK_VALUES).min(s.tt.len());
            let found = checksum(&s.tt[i..end]);
            let expected = s.summary[2 * n + b].to_bits();
            if found != expected {
                return Err(SnapshotError::BlockChecksum {
                    block: b as u32,
                    expected,
                    found,
                });
            }
        }
        let (arc, slot) = (i / k, i % k);
        let (a32, s32) = (arc as u32, slot as u32);
        if !v.is_finite() {
            return Err(SnapshotError::NonFinite {
                arc: a32,
                slot: s32,
            });
        }
        if v <= 0.0 {
            return Err(SnapshotError::NonPositive {
                arc: a32,
                slot: s32,
                value: v,
            });
        }
        if v < mins[arc] {
            return Err(SnapshotError::BelowMinimum {
                arc: a32,
                slot: s32,
                value: v,
                min: mins[arc],
            });
        }
        if slot == k - 1 && v.to_bits() != lasts[arc].to_bits() {
            return Err(SnapshotError::LastMismatch {
                arc: a32,
                value: v,
                last: lasts[arc],
            });
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn block_checks_agree_with_a_value_by_value_scan(
        n_arcs in 1usize..3000,
        n_slots in 1usize..40,
        bad in proptest::collection::vec((0.0f64..1.0, 0u8..7), 0..3),
        spoil in 0u8..3,
        cuts in proptest::collection::vec(0.0f64..1.0, 0..4),
    ) {
        let mut s = Snapshot::filled(7, n_arcs, n_slots, 0.0, 60.0, 1.0);
        for (i, v) in s.tt.iter_mut().enumerate() {
            *v = 1.0 + (i % 97) as f32;
        }
        s.seal();
        // The seal's summaries are the obvious ones, and its checksums the obvious CRCs.
        let layout = PayloadLayout { n_arcs, n_slots };
        prop_assert_eq!(s.summary.len(), layout.summary_len());
        let (mins, lasts) = reference_summaries(&s.tt, n_slots);
        prop_assert_eq!(&s.summary[..n_arcs], &mins[..]);
        prop_assert_eq!(&s.summary[n_arcs..2 * n_arcs], &lasts[..]);
        for b in 0..layout.n_blocks() {
            let r = layout.block(b);
            prop_assert_eq!(s.summary[2 * n_arcs + b].to_bits(), checksum(&s.tt[r]));
        }
        prop_assert_eq!(s.header.checksum, checksum(&s.summary));
        let exp = Expected { fingerprint: 7, n_arcs: n_arcs as u32 };
        prop_assert!(s.view().validate(&exp).is_ok());
        for (pos, kind) in &bad {
            let i = ((s.tt.len() - 1) as f64 * pos) as usize;
            s.tt[i] = [f32::NAN, f32::INFINITY, 0.0, -2.5, f32::NEG_INFINITY, 0.5, 1e30][*kind as usize];
        }
        match spoil {
            // Bad values under the original checksums: a block checksum fails.
            0 => {}
            // Resealed whole: the summaries follow the values (NaN skipped), a value check
            // fails (or nothing, for 1e30 away from the last slot).
            1 => s.seal(),
            // Checksums resealed, summaries kept: values below a minimum, last mismatches.
            _ => s.seal_keeping_summaries(),
        }
        let usable = s.view().validate_usable(&exp);
        if let Err(e) = &usable {
            // Only a reseal over a NaN or infinite-only arc spoils a summary.
            prop_assert!(matches!(e, SnapshotError::BadMinimum { .. } | SnapshotError::BadLast { .. }), "{e:?}");
            return Ok(());
        }
        let v = usable.unwrap();
        let want = reference_blocks(&s);
        let got = v.check_blocks(0..v.n_blocks());
        prop_assert_eq!(format!("{got:?}"), format!("{want:?}"));
        prop_assert_eq!(format!("{:?}", s.view().validate(&exp).map(|_| ())), format!("{want:?}"));
        // In parts (empty ones included), the first failure of the first failing part.
        let n = v.n_blocks();
        let mut at: Vec<usize> = cuts.iter().map(|c| (n as f64 * c) as usize).collect();
        at.sort_unstable();
        let mut bounds = vec![0];
        bounds.extend(&at);
        bounds.push(n);
        let split = bounds
            .windows(2)
            .map(|w| v.check_blocks(w[0]..w[1]))
            .find(|r| r.is_err())
            .unwrap_or(Ok(()));
        prop_assert_eq!(format!("{split:?}"), format!("{want:?}"));
        // Whatever the values, every value read is finite and at least its arc's minimum.
        for arc in 0..n_arcs {
            let a = v.arc(arc);
            for k in 0..n_slots {
                let x = a.get(k);
                prop_assert!(x.is_finite() && x >= v.mins()[arc], "arc {arc} slot {k}: {x}");
                let raw = s.tt[arc * n_slots + k];
                if k + 1 < n_slots {
                    prop_assert_eq!(x.to_bits(), read(raw, v.mins()[arc]).to_bits());
                } else {
                    prop_assert_eq!(x, v.lasts()[arc]);
                }
            }
        }
    }
}
