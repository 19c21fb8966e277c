//! `Predictor::predict_into` allocates nothing once its buffers have grown (counting allocator).

mod support;

use tdroute_common::alloc_count::{self, CountingAllocator};
use tdroute_common::SnapshotHeader;
use tdroute_predictor::{ModelConfig, Predictor, Simulation};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn a_repeated_prediction_allocates_nothing() {
    let net = support::builtin("city");
    let mut live = Simulation::new(net.clone(), &ModelConfig::default(), 5000, 3);
    live.advance(30.0);
    let mut p = Predictor::new(10, 60.0);
    let mut header = SnapshotHeader::new(0, 0, 0, 0.0, 1.0);
    let words = tdroute_common::snapshot::PayloadLayout::new(net.n_arcs(), 10).words();
    let mut tt = vec![0.0f32; words];
    p.predict_into(&live, &mut header, &mut tt);
    let first = tt.clone();
    let before = alloc_count::all_threads();
    p.predict_into(&live, &mut header, &mut tt);
    let after = alloc_count::all_threads();
    assert_eq!(after - before, 0, "the second prediction allocated");
    // The allocator is installed and counting: a zero above is a real zero.
    let probe = alloc_count::all_threads();
    drop(std::hint::black_box(vec![0u8; 16]));
    assert!(
        alloc_count::all_threads() > probe,
        "counting allocator not active"
    );
    assert_eq!(tt, first);
}
