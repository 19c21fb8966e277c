//! Heap allocations of the steady-state transport operations, counted per thread with a
//! counting global allocator. The router's loop must not allocate (docs/ARCHITECTURE.md, "Invariants"); these tests pin
//! what the transport itself costs, so the router's own allocation test can budget for it.
//!
//! Finding (iceoryx2 0.10): receiving a sample, draining events and notifying never allocate,
//! but every *loan* (publisher sample, server response, client request) and every request a
//! server takes allocates exactly one small fixed-size `Arc` for the port's per-message shared
//! state (`ChunkMutSharedState::new`). That is one bounded allocation per message, never a
//! growing one; the router's own code around it must add none.

mod ipc_common;

use std::time::Duration;

use ipc_common::{names, node, pattern_snapshot};
use tdroute_common::alloc_count::{self, CountingAllocator};
use tdroute_common::ipc::{
    ReplanPublisher, ReplanQos, ReplanSubscriber, RouteClient, RouteServer, RpcQos,
    SnapshotPublisher, SnapshotQos, SnapshotSubscriber, Waiter,
};
use tdroute_common::wire::response::status;
use tdroute_common::wire::RouteRequest;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocs() -> u64 {
    alloc_count::this_thread()
}

/// Allocations made by `f`, run 50 times after 5 warm-up runs.
fn count(mut f: impl FnMut()) -> u64 {
    for _ in 0..5 {
        f();
    }
    let before = allocs();
    for _ in 0..50 {
        f();
    }
    allocs() - before
}

#[test]
fn counter_sees_allocations() {
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 10]))) >= 50);
}

#[test]
fn snapshot_cycle_allocates_only_the_loan() {
    let (node, names) = (node("alloc-snap"), names("alloc-snap"));
    let qos = SnapshotQos::default();
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    let p = SnapshotPublisher::create(&node, &names, ipc_common::words(1000, 8), &qos).unwrap();
    let snap = pattern_snapshot(1, 1000, 8, 1);
    let words = ipc_common::payload(&snap);
    let mut current = None;
    let n = count(|| {
        let mut loan = p.loan(snap.header).unwrap();
        loan.payload_mut().copy_from_slice(&words);
        loan.seal();
        p.publish(loan).unwrap();
        p.handle_events().unwrap();
        let s = sub.latest().unwrap().expect("sample");
        assert_eq!(s.payload().len(), words.len());
        current = Some(s);
    });
    // 1 per cycle: the loan's Arc. Publish, notify, handle_events and receive add nothing.
    assert_eq!(n, 50, "allocations in 50 publish/receive cycles");
}

#[test]
fn route_round_trip_allocates_one_per_message() {
    let (node, names) = (node("alloc-rr"), names("alloc-rr"));
    let qos = RpcQos::default();
    let server = RouteServer::create_route(&node, &names, &qos).unwrap();
    let client = RouteClient::open_route(&node, &names, &qos).unwrap();
    let round_trip = count(|| {
        let pending = client.send(RouteRequest::new(1, 2, 3, 4)).unwrap();
        server.drain_events().unwrap();
        let req = server.receive().unwrap().unwrap();
        server
            .respond(req, |q, r| {
                r.reset_for(q, status::OK);
                r.path.set(&[3, 4]);
            })
            .unwrap();
        let reply = client
            .wait(&pending, Duration::from_secs(5))
            .unwrap()
            .unwrap();
        assert_eq!(reply.path.as_slice(), &[3, 4]);
    });
    // 3 per round trip: the client's request loan, the server's received request, the
    // server's response loan (one Arc each); the client's receive and the events add nothing.
    assert_eq!(
        round_trip, 150,
        "allocations in 50 request/answer round trips"
    );
}

#[test]
fn replan_publish_allocates_only_the_loan() {
    let (node, names) = (node("alloc-replan"), names("alloc-replan"));
    let qos = ReplanQos::default();
    let sub = ReplanSubscriber::open(&node, &names, &qos).unwrap();
    let publ = ReplanPublisher::create(&node, &names, &qos).unwrap();
    let n = count(|| {
        let mut loan = publ.loan().unwrap();
        loan.update_mut().route_id = 7;
        publ.publish(loan).unwrap();
        publ.notify().unwrap();
        assert_eq!(sub.receive().unwrap().unwrap().route_id, 7);
    });
    assert_eq!(n, 50, "one Arc per loaned update, nothing else");
}

#[test]
fn waitset_wake_up_allocation_is_known() {
    // iceoryx2 0.10's WaitSet collects triggered fds in a Vec per wake-up with events; this
    // test pins that so a change in either direction is noticed (see ipc::wait docs).
    let (node, names) = (node("alloc-wait"), names("alloc-wait"));
    let qos = RpcQos::default();
    let server = RouteServer::create_route(&node, &names, &qos).unwrap();
    let client = RouteClient::open_route(&node, &names, &qos).unwrap();
    let waiter = Waiter::new(&[server.listener()]).unwrap();
    let mut pendings = Vec::with_capacity(64);
    let n = count(|| {
        pendings.push(client.send(RouteRequest::new(1, 2, 3, 4)).unwrap());
        waiter.wait(Some(Duration::from_secs(5))).unwrap();
        server.drain_events().unwrap();
        while let Some(r) = server.receive().unwrap() {
            drop(r);
        }
        pendings.clear();
    });
    assert!(n >= 50, "WaitSet wake-ups allocated {n} times in 50 waits");
}
