//! Heap traffic of the hot paths, counted by a global allocator: once the map
//! stops growing, an observation update allocates nothing of size n or more (no n×n and
//! no n×k buffer), a prediction allocates nothing at all, and a retirement compacts Σ in
//! place without a second copy.
//!
//! The counters are per thread, so the tests of this binary may run in parallel.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{filter_with, sighting};

use ekf_slam::filter::UpdateMode;
use ekf_slam::Feature;

struct Counting;

thread_local! {
    /// (allocations, bytes, largest single allocation) on this thread.
    static STATS: Cell<(usize, usize, usize)> = const { Cell::new((0, 0, 0)) };
}

fn record(size: usize) {
    // `try_with`: the thread-local may already be gone while a thread shuts down.
    let _ = STATS.try_with(|s| {
        let (n, b, m) = s.get();
        s.set((n + 1, b + size, m.max(size)));
    });
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        System.alloc_zeroed(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record(new_size);
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// (allocations, bytes, largest) made on this thread while `f` runs.
fn counted<R>(f: impl FnOnce() -> R) -> (R, (usize, usize, usize)) {
    STATS.with(|s| s.set((0, 0, 0)));
    let r = f();
    (r, STATS.with(|s| s.get()))
}

#[test]
fn a_warm_update_allocates_nothing_of_size_n() {
    let n_lm = 300;
    for mode in [UpdateMode::Sequential, UpdateMode::Joint] {
        let mut f = filter_with(n_lm, mode);
        let n = f.dim();
        let frames: Vec<Vec<Feature>> = [vec![7], vec![3, 100, 200, 299]]
            .iter()
            .map(|s| s.iter().map(|&j| sighting(&f, j, 0.02, -0.01)).collect())
            .collect();
        // Warm-up grows the reused scratch buffers to their size.
        for z in &frames {
            f.observe(z).unwrap();
        }
        for z in &frames {
            let before = f.packed_covariance().to_vec();
            let (_, (count, bytes, largest)) = counted(|| f.observe(z).unwrap());
            assert_ne!(f.packed_covariance(), &before[..], "the update changed nothing");
            // One f64 column of Σ is 8n bytes; the per-frame bookkeeping (events, a flag
            // per landmark, the 2k×2k S) is far below it.
            assert!(largest < 8 * n, "{mode:?}, {} features: an allocation of {largest} B (8n = {})", z.len(), 8 * n);
            assert!(bytes < 8 * n, "{mode:?}, {} features: {bytes} B in {count} allocations", z.len());
        }
    }
}

#[test]
fn a_prediction_allocates_nothing() {
    let mut f = filter_with(200, UpdateMode::Sequential);
    f.predict(0.3, 0.1, 0.1).unwrap();
    let before = f.covariance();
    let (_, (count, bytes, _)) = counted(|| f.predict(0.3, 0.1, 0.1).unwrap());
    assert_eq!((count, bytes), (0, 0));
    // …and it did predict: the pose rows changed, the map–map block did not.
    let after = f.covariance();
    assert_ne!(after[(0, 0)], before[(0, 0)]);
    assert_ne!(after[(0, 50)], before[(0, 50)]);
    assert_eq!(after[(40, 50)].to_bits(), before[(40, 50)].to_bits());
}

#[test]
fn retirement_compacts_sigma_in_place() {
    let mut f = filter_with(200, UpdateMode::Sequential);
    let cap = f.covariance_capacity_bytes();
    let expect = {
        let d = f.covariance();
        let keep: Vec<usize> = (0..d.nrows()).filter(|&i| i != 3 + 2 * 50 && i != 3 + 2 * 50 + 1).collect();
        nalgebra::DMatrix::from_fn(keep.len(), keep.len(), |i, j| d[(keep[i], keep[j])])
    };
    let (_, (_, _, largest)) = counted(|| f.retire_landmark(50).unwrap());
    // No second copy of Σ: nothing near Σ's size was allocated, and the buffer is the
    // same one (its capacity is unchanged).
    assert!(largest < 8 * f.dim(), "retirement allocated {largest} B");
    assert_eq!(f.covariance_capacity_bytes(), cap);
    assert_eq!(f.covariance(), expect);
}
