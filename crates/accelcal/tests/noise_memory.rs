//! Memory of the noise characterization: on top of the readings (48 bytes a sample for six
//! axes of f64), it holds one prefix-sum array (8 bytes a sample) per axis in flight, so that
//! 2 threads stay within 64 bytes a sample in all, plus a fixed few kilobytes (the fit's
//! covariance basis, the results).

use accelcal::noise::simulate::{MEMS_GYRO, simulate_axis};
use accelcal::noise::{basis_for, characterize_axis};
use rand::SeedableRng;
use rayon::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Peak;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only keeps the count of live bytes.
unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let now = CURRENT.fetch_add(layout.size(), Ordering::SeqCst) + layout.size();
        PEAK.fetch_max(now, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        CURRENT.fetch_sub(layout.size(), Ordering::SeqCst);
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Peak = Peak;

#[test]
fn six_axes_on_two_threads_stay_within_64_bytes_a_sample() {
    let n = 1 << 18;
    let rate = 200.0;
    let data: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            simulate_axis(
                &MEMS_GYRO,
                rate,
                n,
                &mut rand_chacha::ChaCha8Rng::seed_from_u64(k),
            )
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let base = CURRENT.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let results = pool.install(|| {
        let basis = basis_for(n).unwrap();
        data.par_iter()
            .map(|axis| characterize_axis(axis.iter().copied(), rate, &basis).unwrap())
            .collect::<Vec<_>>()
    });
    assert_eq!(results.len(), 6);
    let extra = PEAK.load(Ordering::SeqCst) - base;
    let per_sample = extra as f64 / n as f64;
    eprintln!(
        "working memory {per_sample:.3} bytes a sample on top of 48 of readings ({extra} bytes)"
    );
    let fixed = 32 * 1024;
    assert!(
        extra <= 16 * (n + 1) + fixed,
        "{per_sample} bytes a sample of working memory"
    );
}
