//! The live publishing loop allocates nothing per cycle beyond iceoryx2 0.10's one `Arc` per
//! loan (pinned by common's `ipc_alloc` test), with an in-process subscriber taking every
//! snapshot. Counted per thread (the transport's ports are single-threaded).

mod support;

use std::time::Duration;

use tdroute_common::alloc_count::{self, CountingAllocator};
use tdroute_common::ipc::{SnapshotPublisher, SnapshotQos, SnapshotSubscriber, Waiter};
use tdroute_common::snapshot::Expected;
use tdroute_predictor::publisher::{write_cycle, LivePublisher, LogFormat, Pacing};
use tdroute_predictor::{ModelConfig, Predictor, Simulation};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocs() -> u64 {
    alloc_count::this_thread()
}

const SLOTS: usize = 4;

#[test]
fn publish_cycles_allocate_only_the_loan() {
    let cfg = ModelConfig::default();
    let (net, node, names) = support::ipc_fixture("city", "alloc");
    let qos = SnapshotQos::default();
    let sub = SnapshotSubscriber::open(&node, &names, &qos).unwrap();
    let publisher = SnapshotPublisher::create(&node, &names, words(&net), &qos).unwrap();
    let waiter = Waiter::new(&[publisher.listener()]).unwrap();
    let sim = Simulation::new(net.clone(), &cfg, 3000, 7);
    let mut live = LivePublisher::new(sim, Predictor::new(SLOTS, 30.0), 20_000);
    let expected = Expected::of(&net);
    let mut sink = std::io::sink();
    let mut current = None;
    let mut cycle = |live: &mut LivePublisher, current: &mut Option<_>| {
        let target = live.sim().time_s() + 60.0;
        live.advance_to(target, u64::MAX);
        let c = live.publish(&publisher).unwrap();
        publisher.handle_events().unwrap();
        write_cycle(&mut sink, LogFormat::Text, &c, Duration::from_secs(1)).unwrap();
        write_cycle(&mut sink, LogFormat::Json, &c, Duration::from_secs(1)).unwrap();
        waiter.wait(Some(Duration::ZERO)).unwrap();
        let s = sub
            .latest()
            .unwrap()
            .expect("the subscriber gets every snapshot");
        assert_eq!(s.header().sequence, c.sequence);
        assert!(s.view().validate(&expected).is_ok());
        *current = Some(s);
    };
    for _ in 0..3 {
        cycle(&mut live, &mut current);
    }
    let capacity = live.sim().vehicle_capacity();
    let before = allocs();
    const N: u64 = 20;
    for _ in 0..N {
        cycle(&mut live, &mut current);
    }
    let n = allocs() - before;
    // The reservation held (otherwise a vehicle-array growth would be what we counted).
    assert_eq!(live.sim().vehicle_capacity(), capacity);
    assert_eq!(live.sequence(), 3 + N);
    assert_eq!(
        n, N,
        "allocations in {N} publish cycles (expected one Arc per loan)"
    );
}

/// The real paced loop (`LivePublisher::run`, waits and log lines included): two runs differ
/// in allocations by exactly their difference in publishes.
#[test]
fn paced_loop_allocates_one_per_publish() {
    let cfg = ModelConfig::default();
    let (net, node, names) = support::ipc_fixture("small", "allocrun");
    let qos = SnapshotQos::default();
    let publisher = SnapshotPublisher::create(&node, &names, words(&net), &qos).unwrap();
    let sim = Simulation::new(net.clone(), &cfg, 200, 3);
    let mut live = LivePublisher::new(sim, Predictor::new(SLOTS, 30.0), 20_000);
    let mut sink = std::io::sink();
    let mut pacing = Pacing::new(600.0, Duration::from_millis(20));
    let mut measure = |live: &mut LivePublisher, ms: u64| {
        pacing.duration = Some(Duration::from_millis(ms));
        let (a0, s0) = (allocs(), live.sequence());
        live.run(&publisher, &pacing, &mut sink, LogFormat::Text)
            .unwrap();
        (allocs() - a0, live.sequence() - s0)
    };
    measure(&mut live, 100); // warm-up: first rollout buffers
    let (a_short, p_short) = measure(&mut live, 100);
    let (a_long, p_long) = measure(&mut live, 500);
    assert!(p_long > p_short + 5, "{p_long} vs {p_short} publishes");
    assert_eq!(
        a_long - a_short,
        p_long - p_short,
        "allocations beyond one per publish ({a_short} for {p_short}, {a_long} for {p_long})"
    );
}

/// Payload words of a snapshot of `net` with `SLOTS` slots (values and summaries).
fn words(net: &tdroute_common::RoadNetwork) -> usize {
    tdroute_common::snapshot::PayloadLayout::new(net.n_arcs(), SLOTS).words()
}
