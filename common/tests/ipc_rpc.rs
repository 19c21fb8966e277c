//! Route and status request-response, replan updates and the WaitSet helper, in one process.

mod ipc_common;

use std::time::{Duration, Instant};

use ipc_common::{names, node};
use tdroute_common::ipc::{
    existing_services, now_ns, IpcError, ReplanPublisher, ReplanQos, ReplanSubscriber, RouteClient,
    RouteServer, RpcQos, StatusClient, StatusServer, Waiter, Wake,
};
use tdroute_common::wire::response::{flags, status};
use tdroute_common::wire::{RouteRequest, StatusRequest, MAX_PATH_NODES};

const T: Duration = Duration::from_secs(5);

/// A stand-in router answer: path from..to through the ids between them.
fn answer(server: &RouteServer, path_len: u32) -> usize {
    let mut n = 0;
    server.drain_events().unwrap();
    while let Some(req) = server.receive().unwrap() {
        let received = req.received_ns();
        server
            .respond(req, |q, r| {
                r.reset_for(q, status::OK);
                r.router_received_ns = received;
                let path: Vec<u32> = (0..path_len).map(|i| q.from + i).collect();
                if r.path.set(&path) {
                    r.flags |= flags::PATH_TRUNCATED;
                }
                r.departure_s = 100.0;
                r.arrival_s = 100.0 + path_len as f64;
                r.travel_time_s = path_len as f64;
                r.snapshot_sequence = 9;
                r.router_answered_ns = now_ns();
            })
            .unwrap();
        n += 1;
    }
    n
}

#[test]
fn route_round_trip_with_path_and_ordered_timestamps() {
    let (node, names) = (node("rr"), names("rr"));
    let qos = RpcQos::default();
    let server = RouteServer::create_route(&node, &names, &qos).unwrap();
    let client = RouteClient::open_route(&node, &names, &qos).unwrap();
    assert!(client.has_server());
    let waiter = Waiter::new(&[server.listener()]).unwrap();

    let mut req = RouteRequest::new(77, 5, 10, 20);
    req.client_send_ns = now_ns();
    let pending = client.send(req).unwrap();
    assert_eq!(waiter.wait(Some(T)).unwrap(), Wake::Events { fired: 1 });
    assert_eq!(answer(&server, 11), 1);
    let reply = client.wait(&pending, T).unwrap().expect("answer");
    assert_eq!(reply.request_id, 77);
    assert_eq!(reply.client_id, 5);
    assert_eq!(reply.status, status::OK);
    assert_eq!(reply.path.as_slice(), &(10..21).collect::<Vec<u32>>()[..]);
    assert_eq!(reply.path.total_len, 11);
    assert_eq!(reply.flags & flags::PATH_TRUNCATED, 0);
    assert_eq!(reply.arrival_s - reply.departure_s, reply.travel_time_s);
    assert!(req.client_send_ns <= reply.router_received_ns);
    assert!(reply.router_received_ns <= reply.router_answered_ns);
    assert!(reply.router_answered_ns <= reply.received_ns);
    drop(waiter);
    drop((reply, pending, client, server));
    assert!(existing_services(&names).unwrap().is_empty());
}

#[test]
fn long_paths_are_truncated_with_a_flag() {
    let (node, names) = (node("trunc"), names("trunc"));
    let qos = RpcQos::default();
    let server = RouteServer::create_route(&node, &names, &qos).unwrap();
    let client = RouteClient::open_route(&node, &names, &qos).unwrap();
    let pending = client.send(RouteRequest::new(1, 1, 0, 1)).unwrap();
    assert_eq!(answer(&server, 3000), 1);
    let reply = client.wait(&pending, T).unwrap().unwrap();
    assert_ne!(reply.flags & flags::PATH_TRUNCATED, 0);
    assert_eq!(reply.path.len as usize, MAX_PATH_NODES);
    assert_eq!(reply.path.total_len, 3000);
    assert!(reply.path.is_truncated());
    assert_eq!(
        reply.path.as_slice()[MAX_PATH_NODES - 1],
        MAX_PATH_NODES as u32 - 1
    );
}

#[test]
fn many_requests_in_flight_each_get_their_own_answer() {
    let (node, names) = (node("many"), names("many"));
    let qos = RpcQos::default();
    let server = RouteServer::create_route(&node, &names, &qos).unwrap();
    let client = RouteClient::open_route(&node, &names, &qos).unwrap();
    for round in 0..20u64 {
        let pending: Vec<_> = (0..qos.max_active_requests_per_client as u64)
            .map(|i| {
                let id = round * 100 + i;
                client.send(RouteRequest::new(id, 3, id as u32, 0)).unwrap()
            })
            .collect();
        assert_eq!(answer(&server, 2), pending.len());
        for p in pending.iter().rev() {
            let reply = client.wait(p, T).unwrap().unwrap();
            assert_eq!(reply.request_id, p.request().request_id);
            assert_eq!(reply.path.as_slice()[0], p.request().from);
            assert!(p.try_receive().unwrap().is_none(), "answered once only");
        }
    }
}

#[test]
fn second_server_is_refused_and_no_server_means_no_answer() {
    let (node, names) = (node("srv2"), names("srv2"));
    let qos = RpcQos::default();
    let client = RouteClient::open_route(&node, &names, &qos).unwrap();
    assert!(!client.has_server());
    let t0 = Instant::now();
    let pending = client.send(RouteRequest::new(1, 1, 0, 1)).unwrap();
    assert_eq!(pending.server_connections(), 0);
    assert!(client.wait(&pending, T).unwrap().is_none());
    assert!(
        t0.elapsed() < T,
        "no server: give up at once, not at the timeout"
    );
    let _server = RouteServer::create_route(&node, &names, &qos).unwrap();
    let err = RouteServer::create_route(&node, &names, &qos)
        .err()
        .unwrap();
    assert!(matches!(err, IpcError::ServerExists { .. }), "{err:?}");
    assert!(err.to_string().contains(&names.route()));
}

#[test]
fn status_round_trip() {
    let (node, names) = (node("status"), names("status"));
    let qos = RpcQos::default();
    let server = StatusServer::create_status(&node, &names, &qos).unwrap();
    let client = StatusClient::open_status(&node, &names, &qos).unwrap();
    let pending = client
        .send(StatusRequest {
            request_id: 4,
            client_send_ns: now_ns(),
        })
        .unwrap();
    let req = server.receive().unwrap().expect("status request");
    server
        .respond(req, |q, s| {
            s.request_id = q.request_id;
            s.snapshot_sequence = 12;
            s.snapshots_rejected[tdroute_common::snapshot::Reason::Checksum as usize] = 2;
            s.latency[0].p99_ns = 1234;
        })
        .unwrap();
    let st = client.wait(&pending, T).unwrap().unwrap();
    assert_eq!(st.request_id, 4);
    assert_eq!(st.snapshot_sequence, 12);
    assert_eq!(st.rejected(tdroute_common::snapshot::Reason::Checksum), 2);
    assert_eq!(st.latency[0].p99_ns, 1234);
    assert_eq!(st.active_routes, 0, "the rest is zeroed");
}

#[test]
fn replan_updates_arrive_in_order_and_wake_the_subscriber() {
    let (node, names) = (node("replan"), names("replan"));
    let qos = ReplanQos::default();
    let sub = ReplanSubscriber::open(&node, &names, &qos).unwrap();
    let publ = ReplanPublisher::create(&node, &names, &qos).unwrap();
    let waiter = Waiter::new(&[sub.listener()]).unwrap();
    for i in 0..5u64 {
        let mut loan = publ.loan().unwrap();
        let u = loan.update_mut();
        assert_eq!(u.route_id, 0, "loans are zeroed");
        u.route_id = i;
        u.client_id = 10 + i % 2;
        u.new_arrival_s = i as f64;
        u.path.set(&[1, 2, i as u32]);
        assert_eq!(publ.publish(loan).unwrap(), 1);
    }
    publ.notify().unwrap();
    assert!(matches!(waiter.wait(Some(T)).unwrap(), Wake::Events { .. }));
    sub.drain_events().unwrap();
    for i in 0..5u64 {
        let u = sub.receive().unwrap().expect("update");
        assert_eq!(u.route_id, i);
        assert_eq!(u.client_id, 10 + i % 2);
        assert_eq!(u.path.as_slice(), &[1, 2, i as u32]);
        assert!(u.published_ns > 0 && u.received_ns >= u.published_ns);
    }
    assert!(sub.receive().unwrap().is_none());
    assert!(sub.wait(Duration::from_millis(20)).unwrap().is_none());
}

#[test]
fn waiter_times_out_without_events_and_reports_which_listener_fired() {
    let (node, names) = (node("wait"), names("wait"));
    let qos = RpcQos::default();
    let route = RouteServer::create_route(&node, &names, &qos).unwrap();
    let replan_sub = ReplanSubscriber::open(&node, &names, &ReplanQos::default()).unwrap();
    let waiter = Waiter::new(&[route.listener(), replan_sub.listener()]).unwrap();
    let t0 = Instant::now();
    assert_eq!(
        waiter.wait(Some(Duration::from_millis(30))).unwrap(),
        Wake::Timeout
    );
    assert!(t0.elapsed() >= Duration::from_millis(25));
    let client = RouteClient::open_route(&node, &names, &qos).unwrap();
    let _p = client.send(RouteRequest::new(1, 1, 0, 1)).unwrap();
    assert_eq!(
        waiter.wait(Some(T)).unwrap(),
        Wake::Events { fired: 0b01 },
        "only the request listener fired"
    );
    assert!(Waiter::new(&[]).is_err());
}

#[test]
fn undrained_listeners_never_block_or_fail_notifiers() {
    // Several ports share one event service (route and status servers both listen on
    // request-event; route clients and replan subscribers on answer-event) and a process may
    // drain only the one it waits on. Notifications must coalesce, not pile up.
    let (node, names) = (node("undrained"), names("undrained"));
    let qos = ReplanQos::default();
    let sub = ReplanSubscriber::open(&node, &names, &qos).unwrap();
    let publ = ReplanPublisher::create(&node, &names, &qos).unwrap();
    for _ in 0..100_000 {
        publ.notify().unwrap();
    }
    let t0 = Instant::now();
    assert!(sub.drain_events().unwrap() > 0);
    assert!(
        t0.elapsed() < Duration::from_secs(1),
        "drain is O(ids), not O(notifications)"
    );
    let waiter = Waiter::new(&[sub.listener()]).unwrap();
    assert_eq!(
        waiter.wait(Some(Duration::from_millis(30))).unwrap(),
        Wake::Timeout,
        "drained: nothing left"
    );
    publ.notify().unwrap();
    assert!(matches!(waiter.wait(Some(T)).unwrap(), Wake::Events { .. }));
}
