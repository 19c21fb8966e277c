//! `Pacing::router_window` (`tdroute-predictor run --router-window`): after each publish the
//! paced loop stays idle for the window before it steps or rolls out again, even when that moves
//! the next publish past its deadline.

mod support;

use std::time::Duration;

use tdroute_common::ipc::{SnapshotPublisher, SnapshotQos};
use tdroute_predictor::publisher::{LivePublisher, LogFormat, Pacing};
use tdroute_predictor::{ModelConfig, Predictor, Simulation};

const SLOTS: usize = 4;

#[test]
fn nothing_runs_in_the_window_after_a_publish() {
    let cfg = ModelConfig::default();
    let (net, node, names) = support::ipc_fixture("city", "window");
    let publisher =
        SnapshotPublisher::create(&node, &names, words(&net), &SnapshotQos::default()).unwrap();
    let sim = Simulation::new(net.clone(), &cfg, 3000, 5);
    let mut live = LivePublisher::new(sim, Predictor::new(SLOTS, 30.0), 20_000);
    // A window of all but 1 ms of the period: without it, a publish would follow the one before
    // by about the period (or by its own rollout when overrunning), less than window + rollout.
    let period = Duration::from_millis(40);
    let window = period - Duration::from_millis(1);
    let mut pacing = Pacing::new(60.0, period);
    pacing.router_window = window;
    pacing.duration = Some(Duration::from_millis(700));
    let mut log = Vec::new();
    live.run(&publisher, &pacing, &mut log, LogFormat::Json)
        .unwrap();
    let cycles: Vec<serde_json::Value> = String::from_utf8(log)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(cycles.len() >= 5, "{} publishes", cycles.len());
    let ns = |c: &serde_json::Value, f: &str| c[f].as_u64().unwrap();
    for w in cycles.windows(2) {
        let gap = ns(&w[1], "producer_timestamp_ns") - ns(&w[0], "producer_timestamp_ns");
        // The next cycle's live steps and rollout come after the window.
        let busy = ns(&w[1], "advance_ns") + ns(&w[1], "rollout_ns");
        assert!(
            gap >= window.as_nanos() as u64 + busy,
            "publish {} came {gap} ns after the one before: window {window:?} + {busy} ns of work",
            ns(&w[1], "sequence")
        );
    }
}

/// Payload words of a snapshot of `net` with `SLOTS` slots (values and summaries).
fn words(net: &tdroute_common::RoadNetwork) -> usize {
    tdroute_common::snapshot::PayloadLayout::new(net.n_arcs(), SLOTS).words()
}
