//! `Predictor::predict_into` allocates nothing once its buffers have grown (counting allocator).

mod support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use tdroute_common::SnapshotHeader;
use tdroute_predictor::{ModelConfig, Predictor, Simulation};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        System.realloc(p, l, n)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn a_repeated_prediction_allocates_nothing() {
    let net = support::builtin("city");
    let mut live = Simulation::new(net.clone(), &ModelConfig::default(), 5000, 3);
    live.advance(30.0);
    let mut p = Predictor::new(10, 60.0);
    let mut header = SnapshotHeader::new(0, 0, 0, 0.0, 1.0);
    let mut tt = vec![0.0f32; net.n_arcs() * 10];
    p.predict_into(&live, &mut header, &mut tt);
    let first = tt.clone();
    let before = ALLOCS.load(Ordering::Relaxed);
    p.predict_into(&live, &mut header, &mut tt);
    let after = ALLOCS.load(Ordering::Relaxed);
    assert_eq!(after - before, 0, "the second prediction allocated");
    assert_eq!(tt, first);
}
