//! One σ evaluation allocates nothing (it is the hot path of every swarm evaluation).

use accelcal::coefficients::TABLE2;
use accelcal::residual::sigma;
use accelcal::schedule::paper24;
use accelcal::simulate::{noise_rng, simulate_positions};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts calls on the current thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn sigma_evaluation_does_not_allocate() {
    let data = simulate_positions(&TABLE2, &paper24(), 1e-5, &mut noise_rng(1, 0));
    let readings = data.readings();
    let mut c = TABLE2;
    let before = ALLOCATIONS.with(Cell::get);
    let mut total = 0.0;
    for i in 0..1000 {
        c.0[0] = TABLE2.0[0] + i as f64 * 1e-4;
        total += sigma(&c, &readings).unwrap();
    }
    let after = ALLOCATIONS.with(Cell::get);
    assert!(total > 0.0);
    assert_eq!(after - before, 0, "σ allocated");
}
