//! One σ evaluation allocates nothing (it is the hot path of every swarm evaluation), nor does
//! the navigation test's error function (8.64 million calls in a 24-hour test at 100 Hz).

use accelcal::coefficients::TABLE2;
use accelcal::gauge::to_gauge12;
use accelcal::navigation::{DEFAULT_G_LOCAL, SensorChain};
use accelcal::residual::sigma;
use accelcal::schedule::paper24;
use accelcal::simulate::{noise_rng, simulate_positions};
use nalgebra::Vector3;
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

/// A level unit's specific force at 45.78° N, 150 m: straight up, about 1 g (m/s²).
fn f_up() -> Vector3<f64> {
    sins::StaticImu::new(&sins::StaticTestConfig::default())
        .unwrap()
        .true_specific_force()
        .raw()
}

#[test]
fn the_error_function_does_not_allocate() {
    let gauged = to_gauge12(&TABLE2).unwrap();
    let error = SensorChain::new(
        &TABLE2,
        &gauged.coefficients,
        DEFAULT_G_LOCAL,
        Some(gauged.rotation),
        Vector3::new(1e-5, 0.0, 0.0),
    )
    .unwrap()
    .error_fn();
    let f = f_up();
    let before = ALLOCATIONS.with(Cell::get);
    let mut sum = Vector3::zeros();
    for _ in 0..10_000 {
        sum += error(std::hint::black_box(f));
    }
    assert_eq!(ALLOCATIONS.with(Cell::get) - before, 0);
    assert!(sum.iter().all(|v| v.is_finite()));
    // The counter works: a Vec allocates.
    let before = ALLOCATIONS.with(Cell::get);
    let v = std::hint::black_box(vec![1u8; 16]);
    assert_eq!(ALLOCATIONS.with(Cell::get) - before, 1);
    drop(v);
}
