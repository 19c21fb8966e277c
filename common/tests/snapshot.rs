//! The snapshot contract: file <-> memory round trips are byte-identical and every validation
//! failure is detected with its own error.

use tdroute_common::load::builtin;
use tdroute_common::snapshot::{Expected, PayloadLayout, Reason, SnapshotHeader, SNAPSHOT_VERSION};
use tdroute_common::{CategoryTable, Snapshot, SnapshotError};

fn temp_path(tag: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("tdroute-snap-{}-{tag}.snap", std::process::id()))
}

fn sample() -> (tdroute_common::RoadNetwork, Snapshot) {
    let net = builtin::load("small", &CategoryTable::default()).unwrap();
    let mut s = Snapshot::free_flow(&net, 7, 30.0);
    // Distinct values so a permuted payload would not pass by accident.
    for (i, v) in s.tt.iter_mut().enumerate() {
        *v += (i % 13) as f32 * 0.25;
    }
    s.header.sequence = 42;
    s.header.producer_timestamp_ns = 123_456_789;
    s.header.t0_s = 3600.0;
    s.seal();
    (net, s)
}

#[test]
fn file_memory_file_round_trip_is_byte_identical() {
    let (net, s) = sample();
    let a = temp_path("a");
    let b = temp_path("b");
    s.write_file(&a).unwrap();
    let back = Snapshot::read_file(&a).unwrap();
    assert_eq!(back, s);
    back.view().validate(&Expected::of(&net)).unwrap();
    back.write_file(&b).unwrap();
    let (x, y) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert_eq!(x, y);
    let layout = PayloadLayout::new(net.n_arcs(), 7);
    assert_eq!(x.len(), 128 + layout.words() * 4);
    assert_eq!(x, s.to_bytes());
    // No temporary file is left beside the target.
    let dir = std::fs::read_dir(std::env::temp_dir()).unwrap();
    let stem = a.file_name().unwrap().to_string_lossy().to_string();
    assert!(!dir.filter_map(|e| e.ok()).any(|e| {
        let n = e.file_name().to_string_lossy().to_string();
        n.starts_with(&stem) && n.ends_with(".tmp")
    }));
    std::fs::remove_file(a).unwrap();
    std::fs::remove_file(b).unwrap();
}

#[test]
fn header_layout_is_fixed() {
    use std::mem::offset_of;
    assert_eq!(std::mem::size_of::<SnapshotHeader>(), 128);
    assert_eq!(offset_of!(SnapshotHeader, magic), 0);
    assert_eq!(offset_of!(SnapshotHeader, version), 8);
    assert_eq!(offset_of!(SnapshotHeader, header_size), 12);
    assert_eq!(offset_of!(SnapshotHeader, fingerprint), 16);
    assert_eq!(offset_of!(SnapshotHeader, sequence), 24);
    assert_eq!(offset_of!(SnapshotHeader, producer_timestamp_ns), 32);
    assert_eq!(offset_of!(SnapshotHeader, t0_s), 40);
    assert_eq!(offset_of!(SnapshotHeader, slot_s), 48);
    assert_eq!(offset_of!(SnapshotHeader, n_slots), 56);
    assert_eq!(offset_of!(SnapshotHeader, n_arcs), 60);
    assert_eq!(offset_of!(SnapshotHeader, checksum), 64);
    assert_eq!(offset_of!(SnapshotHeader, flags), 68);
    assert_eq!(offset_of!(SnapshotHeader, params), 72);
}

fn expect_err(s: &Snapshot, net: &tdroute_common::RoadNetwork) -> SnapshotError {
    s.view().validate(&Expected::of(net)).unwrap_err()
}

#[test]
fn every_validation_failure_is_detected() {
    let (net, good) = sample();
    let exp = Expected::of(&net);
    good.view().validate(&exp).unwrap();

    let mut s = good.clone();
    s.header.magic[0] = b'X';
    assert!(matches!(
        expect_err(&s, &net),
        SnapshotError::BadMagic { .. }
    ));

    let mut s = good.clone();
    s.header.version = SNAPSHOT_VERSION + 1;
    assert_eq!(
        expect_err(&s, &net),
        SnapshotError::UnsupportedVersion {
            found: SNAPSHOT_VERSION + 1
        }
    );

    // Version 1 (values only) is named as the old layout, with what to do about it.
    let mut s = good.clone();
    s.header.version = 1;
    let e = expect_err(&s, &net);
    assert_eq!(e, SnapshotError::OldVersion);
    assert_eq!(e.reason(), Reason::Format);
    let msg = e.to_string();
    assert!(
        msg.contains("version 1") && msg.contains("version 2") && msg.contains("predictor"),
        "{msg}"
    );

    let mut s = good.clone();
    s.header.header_size = 64;
    assert_eq!(
        expect_err(&s, &net),
        SnapshotError::BadHeaderSize { found: 64 }
    );

    let mut s = good.clone();
    s.header.fingerprint ^= 1;
    let e = expect_err(&s, &net);
    assert!(matches!(e, SnapshotError::WrongFingerprint { .. }));
    assert_eq!(e.reason(), Reason::Network);

    let mut s = good.clone();
    s.header.n_arcs += 1;
    assert!(matches!(
        expect_err(&s, &net),
        SnapshotError::WrongArcCount { .. }
    ));

    let mut s = good.clone();
    s.header.n_slots = 0;
    assert_eq!(expect_err(&s, &net), SnapshotError::ZeroSlots);
    // Also with an empty payload that matches the (empty) dimensions and is sealed.
    s.tt.clear();
    s.seal();
    assert_eq!(expect_err(&s, &net), SnapshotError::ZeroSlots);
    assert_eq!(SnapshotError::ZeroSlots.reason(), Reason::Size);

    let mut s = good.clone();
    s.header.n_slots = 6; // the header announces fewer values than the payload has
    let n = net.n_arcs();
    let words = |n_slots| PayloadLayout { n_arcs: n, n_slots }.words();
    assert_eq!(
        expect_err(&s, &net),
        SnapshotError::TooLong {
            expected: words(6) * 4,
            found: words(7) * 4
        }
    );
    assert_eq!(expect_err(&s, &net).reason(), Reason::Size);
    let msg = expect_err(&s, &net).to_string();
    assert!(
        msg.contains("wrong size") && msg.contains("too long"),
        "{msg}"
    );
    s.header.n_slots = 8; // ... more values than the payload has
    assert_eq!(
        expect_err(&s, &net),
        SnapshotError::Truncated {
            expected: words(8) * 4,
            found: words(7) * 4
        }
    );

    // Reserved flags: any bit refuses the snapshot (docs/WIRE.md: reserved, 0), as a format
    // error, before the network is even looked at.
    for bit in [0, 7, 31] {
        let mut s = good.clone();
        s.header.flags = 1 << bit;
        s.header.fingerprint ^= 1;
        let e = expect_err(&s, &net);
        assert_eq!(e, SnapshotError::FlagsSet { found: 1 << bit });
        assert_eq!(e.reason(), Reason::Format);
        assert!(e.to_string().contains("flags"), "{e}");
    }

    // Header values so large that their byte count overflows: refused, no panic.
    let mut s = good.clone();
    s.header.n_slots = u32::MAX;
    s.header.n_arcs = u32::MAX;
    assert!(matches!(
        s.view().validate_self(),
        Err(SnapshotError::Truncated { .. })
    ));

    let mut s = good.clone();
    s.header.slot_s = 0.0;
    assert!(matches!(
        expect_err(&s, &net),
        SnapshotError::BadSlotLength(_)
    ));
    s.header.slot_s = f64::NAN;
    assert!(matches!(
        expect_err(&s, &net),
        SnapshotError::BadSlotLength(_)
    ));

    for bad in [-1.0, f64::INFINITY, 86_400.000_001, 1e300] {
        s.header.slot_s = bad;
        assert!(
            matches!(expect_err(&s, &net), SnapshotError::BadSlotLength(_)),
            "slot {bad}"
        );
    }

    // t0 is bounded (MAX_T0_S), so times near it stay precise in f64; the limits are valid.
    let mut s = good.clone();
    for bad in [
        f64::INFINITY,
        f64::NAN,
        -1.000_000_1e12,
        1.000_000_1e12,
        1e16,
        1e300,
    ] {
        s.header.t0_s = bad;
        assert!(
            matches!(expect_err(&s, &net), SnapshotError::BadT0(_)),
            "t0 {bad}"
        );
    }
    for ok in [-1e12, 1e12] {
        let mut s = good.clone();
        s.header.t0_s = ok;
        s.seal();
        assert!(s.view().validate(&exp).is_ok(), "t0 {ok}");
    }
    let mut s = good.clone();
    s.header.slot_s = 86_400.0;
    s.seal();
    assert!(s.view().validate(&exp).is_ok(), "slot of one day");

    // A value corrupted without resealing: the summaries still check, the block does not.
    let mut s = good.clone();
    s.tt[17] += 1.0;
    assert!(s.view().validate_usable(&exp).is_ok());
    let e = expect_err(&s, &net);
    assert!(
        matches!(e, SnapshotError::BlockChecksum { block: 0, .. }),
        "{e:?}"
    );
    assert_eq!(e.reason(), Reason::Checksum);
    // A summary corrupted without resealing: refused before use.
    let mut s = good.clone();
    s.summary[3] += 1.0;
    let e = s.view().validate_usable(&exp).unwrap_err();
    assert!(matches!(e, SnapshotError::ChecksumMismatch { .. }), "{e:?}");
    assert_eq!(e.reason(), Reason::Checksum);

    let mut s = good.clone();
    s.tt[7 * 3 + 2] = f32::NAN;
    s.seal();
    assert_eq!(
        expect_err(&s, &net),
        SnapshotError::NonFinite { arc: 3, slot: 2 }
    );

    // Sealed over a negative value, the arc's minimum is negative: refused before use.
    let mut s = good.clone();
    s.tt[7 * 5 + 6] = -1.5;
    s.seal();
    assert_eq!(
        expect_err(&s, &net),
        SnapshotError::BadMinimum {
            arc: 5,
            value: -1.5
        }
    );
    // The same value under the honest summaries: found by the block check.
    let mut s = good.clone();
    s.tt[7 * 5 + 6] = -1.5;
    s.seal_keeping_summaries();
    assert_eq!(
        expect_err(&s, &net),
        SnapshotError::NonPositive {
            arc: 5,
            slot: 6,
            value: -1.5
        }
    );
    // Summaries that disagree with the values: a value below its minimum, a last value that
    // is not the last slot's, a last value below the minimum, a NaN minimum.
    let mut s = good.clone();
    s.summary[2] = good.tt[2 * 7 + 3] + 0.5;
    s.summary[net.n_arcs() + 2] = s.summary[net.n_arcs() + 2].max(s.summary[2]);
    let last2 = s.summary[net.n_arcs() + 2];
    s.seal_keeping_summaries();
    let e = expect_err(&s, &net);
    assert!(
        matches!(
            e,
            SnapshotError::BelowMinimum { arc: 2, .. } | SnapshotError::LastMismatch { arc: 2, .. }
        ),
        "{e:?}"
    );
    assert_eq!(e.reason(), Reason::Values);
    let mut s = good.clone();
    s.summary[net.n_arcs() + 4] += 1.0;
    s.seal_keeping_summaries();
    assert!(matches!(
        expect_err(&s, &net),
        SnapshotError::LastMismatch { arc: 4, .. }
    ));
    let mut s = good.clone();
    s.summary[net.n_arcs() + 1] = s.summary[1] * 0.5;
    s.seal_keeping_summaries();
    assert!(matches!(
        expect_err(&s, &net),
        SnapshotError::BadLast { arc: 1, .. }
    ));
    let mut s = good.clone();
    s.summary[6] = f32::NAN;
    s.seal_keeping_summaries();
    assert!(matches!(
        expect_err(&s, &net),
        SnapshotError::BadMinimum { arc: 6, .. }
    ));
    let _ = last2;

    let mut s = good.clone();
    s.tt[0] = 0.0;
    s.seal();
    assert_eq!(expect_err(&s, &net).reason(), Reason::Values);
}

#[test]
fn bytes_of_the_wrong_size_are_refused() {
    let (_, s) = sample();
    let bytes = s.to_bytes();
    assert!(matches!(
        Snapshot::from_bytes(&bytes[..100]),
        Err(SnapshotError::Truncated { .. })
    ));
    assert!(matches!(
        Snapshot::from_bytes(&bytes[..bytes.len() - 4]),
        Err(SnapshotError::Truncated { .. })
    ));
    let mut longer = bytes.clone();
    longer.extend_from_slice(&[0; 4]);
    assert_eq!(
        Snapshot::from_bytes(&longer),
        Err(SnapshotError::TooLong {
            expected: bytes.len(),
            found: bytes.len() + 4
        })
    );
    let mut flagged = bytes.clone();
    flagged[68] = 2; // `flags`, offset 68
    assert_eq!(
        Snapshot::from_bytes(&flagged),
        Err(SnapshotError::FlagsSet { found: 2 })
    );
    let mut garbage = bytes;
    garbage[..8].copy_from_slice(b"GARBAGE!");
    assert!(matches!(
        Snapshot::from_bytes(&garbage),
        Err(SnapshotError::BadMagic { .. })
    ));
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let p = temp_path("missing-never-written");
    match Snapshot::read_file(&p) {
        Err(SnapshotError::Io(msg)) => assert!(msg.contains("missing-never-written"), "{msg}"),
        other => panic!("expected an Io error, got {other:?}"),
    }
}

#[test]
fn slot_lookup_clamps_and_slot_ends_line_up() {
    let (_, s) = sample();
    let v = s.view();
    assert_eq!(v.slot_of(0.0), 0);
    assert_eq!(v.slot_of(3600.0), 0);
    assert_eq!(v.slot_of(3629.999), 0);
    assert_eq!(v.slot_of(3630.0), 1);
    assert_eq!(v.slot_of(1e9), 6);
    assert_eq!(v.slot_end(0), 3630.0);
    assert_eq!(v.profile(2).len(), 7);
}

/// Only validation makes a `ValidView`, and `Validated` keeps the proof with its source.
#[test]
fn validated_views_come_from_validation_only() {
    use tdroute_common::snapshot::Validated;
    let (net, good) = sample();
    let exp = Expected::of(&net);
    let v = good.view().validate(&exp).unwrap();
    assert_eq!((v.n_slots(), v.n_arcs()), (7, net.n_arcs()));
    assert_eq!(v.expected(), exp);
    assert_eq!(v.tt().len(), net.n_arcs() * 7);
    assert_eq!(v.profile(2), good.view().profile(2));
    let held = Validated::new(good.clone(), &exp).unwrap();
    assert_eq!(held.view().header().sequence, 42);
    assert_eq!(held.source(), &good);
    let mut bad = good.clone();
    bad.header.flags = 1;
    assert_eq!(
        Validated::new(bad, &exp).err(),
        Some(SnapshotError::FlagsSet { found: 1 })
    );
    assert_eq!(held.into_source(), good);
}
