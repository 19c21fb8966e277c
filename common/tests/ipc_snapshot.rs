//! Snapshot service in one process: byte-identical delivery, latest wins, history for late
//! subscribers, one publisher only, holding the current sample while the next arrives, wrong
//! sizes, and the /dev/shm check.

mod ipc_common;

use std::time::Duration;

use ipc_common::{names, node, pattern_snapshot, payload, words};
use tdroute_common::ipc::{
    existing_services, IpcError, SnapshotPublisher, SnapshotQos, SnapshotSubscriber,
};
use tdroute_common::snapshot::{Expected, Reason};
use tdroute_common::Snapshot;

const FP: u64 = 0x1234_5678_9abc_def0;
const ARCS: usize = 500;
const SLOTS: usize = 12;

fn publish(p: &SnapshotPublisher, s: &Snapshot) -> u64 {
    let mut loan = p.loan(s.header).unwrap();
    let (h, tt) = loan.parts();
    let words = payload(s);
    assert_eq!(tt.len(), words.len());
    tt.copy_from_slice(&words);
    h.sequence = s.header.sequence;
    loan.seal();
    p.publish(loan).unwrap().sequence
}

#[test]
fn published_snapshot_arrives_byte_identical_and_validates() {
    let (node, names) = (node("identical"), names("identical"));
    let qos = SnapshotQos::default();
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    let p = SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &qos).unwrap();
    let snap = pattern_snapshot(FP, ARCS, SLOTS, 42);
    assert_eq!(publish(&p, &snap), 42);
    let got = sub
        .wait_latest(Duration::from_secs(5))
        .unwrap()
        .expect("no snapshot");
    let view = got.view();
    // The header differs from the source only in the timestamp seal() set.
    let mut expected_header = snap.header;
    expected_header.producer_timestamp_ns = view.header.producer_timestamp_ns;
    assert!(view.header.producer_timestamp_ns > 0);
    assert_eq!(view.header.as_bytes(), expected_header.as_bytes());
    assert_eq!(
        tdroute_common::snapshot::payload_bytes(got.payload()),
        tdroute_common::snapshot::payload_bytes(&payload(&snap))
    );
    view.validate(&Expected {
        fingerprint: FP,
        n_arcs: ARCS as u32,
    })
    .unwrap();
    assert!(got.received_ns() >= view.header.producer_timestamp_ns);
    drop((got, sub, p));
    assert!(existing_services(&names).unwrap().is_empty());
}

#[test]
fn latest_wins_and_older_samples_are_skipped() {
    let (node, names) = (node("latest"), names("latest"));
    let qos = SnapshotQos::default();
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    let p = SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &qos).unwrap();
    for seq in 1..=3 {
        publish(&p, &pattern_snapshot(FP, ARCS, SLOTS, seq));
    }
    let got = sub.latest().unwrap().expect("a snapshot");
    assert_eq!(got.header().sequence, 3);
    assert_eq!(
        got.payload(),
        &payload(&pattern_snapshot(FP, ARCS, SLOTS, 3))[..]
    );
    assert!(
        sub.latest().unwrap().is_none(),
        "nothing new after the latest"
    );
}

#[test]
fn late_subscriber_gets_the_history_sample_at_once() {
    let (node, names) = (node("late"), names("late"));
    let qos = SnapshotQos::default();
    let p = SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &qos).unwrap();
    publish(&p, &pattern_snapshot(FP, ARCS, SLOTS, 7));
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    // What the predictor's loop does when its listener fires: connect and deliver history.
    assert!(
        p.handle_events().unwrap(),
        "the connect event must reach the publisher"
    );
    let got = sub
        .wait_latest(Duration::from_secs(5))
        .unwrap()
        .expect("history");
    assert_eq!(got.header().sequence, 7);
    assert_eq!(
        got.payload(),
        &payload(&pattern_snapshot(FP, ARCS, SLOTS, 7))[..]
    );
}

#[test]
fn second_publisher_is_refused_with_a_clear_error() {
    let (node, names) = (node("second"), names("second"));
    let qos = SnapshotQos::default();
    let _first = SnapshotPublisher::create(&node, &names, 100, &qos).unwrap();
    let err = SnapshotPublisher::create(&node, &names, 100, &qos)
        .err()
        .expect("second publisher must fail");
    assert!(matches!(err, IpcError::PublisherExists { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains(&names.snapshot()) && msg.contains("only one"),
        "{msg}"
    );
}

#[test]
fn current_sample_stays_valid_while_the_next_arrives() {
    let (node, names) = (node("hold"), names("hold"));
    let qos = SnapshotQos::default();
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    let p = SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &qos).unwrap();
    let mut current = None;
    for seq in 1..=6u64 {
        publish(&p, &pattern_snapshot(FP, ARCS, SLOTS, seq));
        let next = sub.latest().unwrap().expect("new snapshot");
        assert_eq!(next.header().sequence, seq);
        if let Some(cur) = &current {
            let cur: &tdroute_common::ipc::SnapshotSample = cur;
            // The held one is untouched by the publisher reusing other samples.
            assert_eq!(cur.header().sequence, seq - 1);
            assert_eq!(
                cur.payload(),
                &payload(&pattern_snapshot(FP, ARCS, SLOTS, seq - 1))[..]
            );
        }
        current = Some(next); // the router swaps in the new one after validation
    }
}

#[test]
fn wrong_size_is_delivered_and_rejected_by_validation_and_oversize_is_refused() {
    let (node, names) = (node("size"), names("size"));
    let qos = SnapshotQos::default();
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    let p = SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &qos).unwrap();
    let snap = pattern_snapshot(FP, ARCS, SLOTS, 1);
    let mut loan = p.loan_len(snap.header, words(ARCS, SLOTS) - 3).unwrap();
    loan.payload_mut().fill(1.0);
    p.publish(loan).unwrap();
    let got = sub.wait_latest(Duration::from_secs(5)).unwrap().unwrap();
    let err = got
        .view()
        .validate(&Expected {
            fingerprint: FP,
            n_arcs: ARCS as u32,
        })
        .unwrap_err();
    assert_eq!(err.reason(), Reason::Size, "{err}");
    let too_big = p
        .loan_len(snap.header, words(ARCS, SLOTS) + 1)
        .err()
        .unwrap();
    assert!(matches!(too_big, IpcError::TooLarge { .. }), "{too_big:?}");
}

#[test]
fn shm_check_refuses_a_service_larger_than_dev_shm() {
    let (node, names) = (node("shm"), names("shm"));
    let absurd = 1usize << 42; // 16 TiB of f32
    let err = SnapshotPublisher::create(&node, &names, absurd, &SnapshotQos::default())
        .err()
        .expect("must not fit");
    let msg = err.to_string();
    assert!(matches!(err, IpcError::ShmTooSmall { .. }), "{err:?}");
    assert!(
        msg.contains("/dev/shm") && msg.contains(&names.snapshot()),
        "{msg}"
    );
    assert!(
        existing_services(&names).unwrap().is_empty(),
        "nothing may be created when the check fails"
    );
}

/// A sample can be shared with and sent to other threads (the router's workers read it in
/// place): they read the same bytes; dropped on its own thread it is released, dropped on
/// another it is leaked (never released off its thread), and receiving goes on.
#[test]
fn samples_are_read_on_other_threads_and_released_only_on_their_own() {
    let (node, names) = (node("threads"), names("threads"));
    let qos = SnapshotQos::default();
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    let p = SnapshotPublisher::create(&node, &names, words(ARCS, SLOTS), &qos).unwrap();
    let exp = Expected {
        fingerprint: FP,
        n_arcs: ARCS as u32,
    };
    let snap = pattern_snapshot(FP, ARCS, SLOTS, 1);
    publish(&p, &snap);
    let got = std::sync::Arc::new(sub.wait_latest(Duration::from_secs(5)).unwrap().unwrap());
    let readers: Vec<_> = (0..2)
        .map(|_| {
            let (got, want) = (got.clone(), payload(&snap));
            std::thread::spawn(move || {
                got.view().validate(&exp).unwrap();
                assert_eq!(got.payload(), &want[..]);
            })
        })
        .collect();
    for r in readers {
        r.join().unwrap();
    }
    drop(got); // the last clone, on the receiving thread: released
    for seq in 2..6 {
        let s = pattern_snapshot(FP, ARCS, SLOTS, seq);
        publish(&p, &s);
        let got = sub.wait_latest(Duration::from_secs(5)).unwrap().unwrap();
        assert_eq!(got.header().sequence, seq);
        if seq == 2 {
            // Dropped on another thread: leaked, not released there.
            std::thread::spawn(move || drop(got)).join().unwrap();
        }
    }
}
