//! A snapshot whose summaries check but whose bulk does not (a value changed after the seal)
//! is used at once, then withdrawn when the workers' block check finds it: counted by reason,
//! the previous verified snapshot reinstated, and the tracked routes replanned on it.

#[path = "common/fixtures.rs"]
mod fixtures;

use std::sync::Arc;
use std::time::Duration;

use fixtures::{city, snap};
use tdroute_common::snapshot::Reason;
use tdroute_common::wire::request::flags as rflags;
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::{boxed_zeroed, ReplanUpdate, RouteRequest, RouteResponse};
use tdroute_common::{Snapshot, SnapshotError};
use tdroute_engine::{Mode, PreparedSnapshot, Route, RoutingNetwork, Searcher, TdQuery};
use tdroute_router::service::{OwnedSnapshot, RouterCore, ServiceConfig, SnapshotOutcome};

fn owned(s: &Snapshot) -> OwnedSnapshot {
    OwnedSnapshot::new(s.clone(), tdroute_common::clock::now_ns())
}

fn cfg() -> ServiceConfig {
    ServiceConfig {
        capacity: 16,
        threads: 2,
        period: Duration::from_millis(100),
        ..ServiceConfig::default()
    }
}

/// Runs `s` through the core and returns the outcome and the updates published.
fn feed(
    core: &mut RouterCore<OwnedSnapshot>,
    s: &Snapshot,
) -> (SnapshotOutcome, Vec<ReplanUpdate>) {
    let mut ups = Vec::new();
    let mut u: Box<ReplanUpdate> = boxed_zeroed();
    let out = core.handle_snapshot(owned(s), |src| {
        src.fill(&mut u);
        ups.push(*u);
        true
    });
    (out, ups)
}

#[test]
fn a_block_failure_after_install_withdraws_and_reinstates_the_previous_snapshot() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn.clone(), cfg());
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let now = tdroute_common::clock::now_ns;
    let s1 = snap(&net, 1, 0.0);
    let (out, _) = feed(&mut core, &s1);
    assert!(matches!(out, SnapshotOutcome::Accepted { .. }), "{out:?}");
    assert!(core.snapshot_verified(), "checked once its pass ended");
    // Tracked routes planned on snapshot 1.
    let mut ids = Vec::new();
    for (i, (from, to)) in [(0, 288), (3, 200), (10, 250), (40, 120)]
        .into_iter()
        .enumerate()
    {
        let mut req = RouteRequest::new(100 + i as u64, 9, from, to);
        req.flags |= rflags::KEEP_ACTIVE;
        core.handle_request(&req, now(), &mut resp);
        assert_eq!(resp.status, status::OK);
        assert_ne!(resp.flags & flags::TRACKED, 0);
        ids.push(req.request_id);
    }

    // Snapshot 2: much slower roads, sealed, then a value changed in the last block.
    let mut s2 = snap(&net, 2, 60.0);
    s2.tt.iter_mut().for_each(|x| *x *= 3.0);
    s2.seal();
    let at = s2.tt.len() - 5;
    s2.tt[at] *= 0.5;
    assert!(s2
        .view()
        .validate_usable(&tdroute_common::snapshot::Expected::of(&net))
        .is_ok());
    let (out, ups) = feed(&mut core, &s2);
    assert_eq!(out, SnapshotOutcome::Withdrawn(Reason::Checksum));
    // Its own pass ran (routes were replanned on it) before the check found the block...
    assert!(
        ups.iter().any(|u| u.snapshot_sequence == 2),
        "the pass on snapshot 2 published"
    );
    // ...then snapshot 1 was reinstated and the routes replanned on it.
    let back: Vec<&ReplanUpdate> = ups.iter().filter(|u| u.snapshot_sequence == 1).collect();
    assert!(
        !back.is_empty(),
        "routes replanned on the reinstated snapshot"
    );
    let first_back = ups.iter().position(|u| u.snapshot_sequence == 1).unwrap();
    assert!(
        ups[first_back..].iter().all(|u| u.snapshot_sequence == 1),
        "nothing from snapshot 2 after the withdrawal"
    );
    for u in &back {
        assert!(ids.contains(&u.route_id));
    }
    assert_eq!(core.snapshot_sequence(), 1, "the previous snapshot is back");
    assert!(core.snapshot_verified());
    let w = core.take_withdrawal().expect("the withdrawal is reported");
    assert_eq!((w.sequence, w.now_in_use), (2, Some(1)));
    let last_block = (s2.tt.len() - 1) / tdroute_common::snapshot::BLOCK_VALUES;
    assert!(
        matches!(w.error, SnapshotError::BlockChecksum { block, .. } if block as usize == last_block),
        "{:?}",
        w.error
    );
    assert_eq!(core.take_withdrawal(), None, "reported once");
    assert_eq!(core.stats.withdrawn, 1);
    assert_eq!(core.stats.rejected[Reason::Checksum as usize], 1);
    assert_eq!(
        core.stats.accepted, 1,
        "a withdrawn snapshot no longer counts as accepted"
    );
    let mut st = tdroute_common::wire::RouterStatus::default();
    core.status(1, now(), &mut st);
    assert_eq!(st.snapshots_withdrawn, 1);
    assert_eq!(st.rejected(Reason::Checksum), 1);
    // Requests are answered on snapshot 1 again, exactly as a fresh search on it.
    core.handle_request(&RouteRequest::new(7, 9, 0, 288), now(), &mut resp);
    assert_eq!((resp.status, resp.snapshot_sequence), (status::OK, 1));
    let prep = PreparedSnapshot::new(&rn, s1.view()).unwrap();
    let mut r = Route::default();
    Searcher::new(&rn)
        .route(
            &prep,
            &TdQuery::new(0, 288, resp.departure_s, Mode::Fifo),
            &mut r,
        )
        .unwrap();
    assert_eq!(resp.arrival_s, r.arrival);

    // A good snapshot afterwards is accepted and verified as usual.
    let s3 = snap(&net, 3, 120.0);
    let (out, ups) = feed(&mut core, &s3);
    assert!(matches!(out, SnapshotOutcome::Accepted { .. }), "{out:?}");
    assert!(ups.iter().all(|u| u.snapshot_sequence == 3));
    assert!(core.snapshot_verified());
    assert_eq!(core.snapshot_sequence(), 3);
    assert_eq!(core.stats.withdrawn, 1);
}

#[test]
fn the_first_snapshot_withdrawn_leaves_none_and_the_next_good_one_is_used() {
    let net = city();
    let rn = Arc::new(RoutingNetwork::new(Arc::new(net.clone())));
    let mut core: RouterCore<OwnedSnapshot> = RouterCore::new(rn, cfg());
    let mut resp: Box<RouteResponse> = boxed_zeroed();
    let now = tdroute_common::clock::now_ns;
    let mut bad = snap(&net, 1, 0.0);
    bad.tt[3] = -1.0; // under the honest summaries: a value check, not the minimum
    bad.seal_keeping_summaries();
    let (out, _) = feed(&mut core, &bad);
    assert_eq!(out, SnapshotOutcome::Withdrawn(Reason::Values));
    assert!(!core.has_snapshot(), "no fallback: no snapshot");
    core.handle_request(&RouteRequest::new(1, 9, 0, 288), now(), &mut resp);
    assert_eq!(resp.status, status::NO_SNAPSHOT);
    let w = core.take_withdrawal().unwrap();
    assert_eq!(w.now_in_use, None);
    assert!(
        matches!(
            w.error,
            SnapshotError::NonPositive {
                arc: 0,
                slot: 3,
                ..
            }
        ),
        "{:?}",
        w.error
    );
    let (out, _) = feed(&mut core, &snap(&net, 2, 60.0));
    assert!(matches!(out, SnapshotOutcome::Accepted { .. }), "{out:?}");
    core.handle_request(&RouteRequest::new(2, 9, 0, 288), now(), &mut resp);
    assert_eq!((resp.status, resp.snapshot_sequence), (status::OK, 2));
}
