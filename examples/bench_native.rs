//! The native half of the benchmark (not a test): the workloads of
//! `bench/workload.rs` timed with `std::time::Instant`, and peak heap memory from a
//! counting global allocator.
//!
//! ```sh
//! cargo run --release --example bench_native -- [--out bench-output/bench-native.json] [--sizes 10,50,100]
//! ```
//!
//! It writes the `"native"` object of bench.json, the per-size quantities and those timed
//! apart on their own maps (association, the covariance check, the update's forms);
//! `bench/merge.mjs` puts it together with the wasm halves and prints the tables
//! (`npm run bench` runs everything).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use ekf_slam as slam;

#[path = "../bench/workload.rs"]
mod workload;

/// Counts live heap bytes and their high-water mark.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let live = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(live, Ordering::Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(layout);
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // A realloc may copy: count the new block before the old one is released, as the
        // allocator has to hold both for the copy.
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            grew(new_size);
            LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

struct Wall(Instant);

impl workload::Clock for Wall {
    fn now_ms(&mut self) -> f64 {
        self.0.elapsed().as_secs_f64() * 1e3
    }
}

/// How much the machine's cores slow each other on pure register arithmetic: the
/// rank-8 floor's kernel (no memory traffic) at N = 1000, on one thread, then on as many
/// threads at once as the machine has cores. On separate physical cores the times match;
/// on two hyperthreads of one core (which a virtual machine may not reveal) each runs
/// slower. One measure of how independent the cores a pool of workers runs on are (how
/// much other work slows when it runs beside itself depends on the work).
#[derive(serde::Serialize)]
struct ArithmeticSharing {
    threads: usize,
    /// Median time of one floor operation on one thread, the others idle (ms).
    alone_ms: f64,
    /// Median time of one floor operation on each thread, all running at once (ms).
    together_ms: f64,
}

fn arithmetic_sharing() -> ArithmeticSharing {
    let entries = ekf_slam::filter::packed_len(3 + 2 * 1000);
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    // Each thread times 41 operations after 10 untimed ones; the median of each thread's
    // times, then the median over the threads.
    let run = || {
        let mut times = Vec::with_capacity(41);
        for k in 0..51 {
            let t0 = Instant::now();
            std::hint::black_box(workload::rank8_arithmetic(entries, std::hint::black_box(1.0)));
            if k >= 10 {
                times.push(t0.elapsed().as_secs_f64() * 1e3);
            }
        }
        ekf_slam::stats::median(&times)
    };
    let alone_ms = run();
    let together: Vec<f64> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads).map(|_| s.spawn(run)).collect();
        handles.into_iter().map(|h| h.join().expect("a floor thread")).collect()
    });
    ArithmeticSharing { threads, alone_ms, together_ms: ekf_slam::stats::median(&together) }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned();
    let out = arg("--out").unwrap_or_else(|| "bench-output/bench-native.json".into());
    let sizes: Vec<usize> = match arg("--sizes") {
        Some(s) => s.split(',').map(|v| v.trim().parse().expect("--sizes takes a comma-separated list")).collect(),
        None => workload::SIZES.to_vec(),
    };

    // Peak memory first, with nothing else alive: the filter's own high-water mark.
    let before = LIVE.load(Ordering::Relaxed);
    PEAK.store(before, Ordering::Relaxed);
    let sigma_bytes = workload::memory_phase(workload::MEMORY_N);
    let peak = PEAK.load(Ordering::Relaxed) - before;
    eprintln!(
        "native: peak heap {:.1} MB at N = {} (Σ packed: {:.1} MB)",
        peak as f64 / 1e6,
        workload::MEMORY_N,
        sigma_bytes as f64 / 1e6
    );

    eprintln!("native: {}", workload::method());
    let mut clock = Wall(Instant::now());
    let mut results = Vec::new();
    let mut association = Vec::new();
    let mut apart = Vec::new();
    for &n in &sizes {
        let mut w = workload::Workload::new(n);
        let r = w.measure(workload::rounds_for(n), &mut clock, &mut []);
        drop(w);
        eprintln!(
            "native N = {n:>4}: {}",
            r.iter()
                .filter(|(q, _)| !q.ends_with(workload::MIN_SUFFIX))
                .map(|(q, ms)| format!("{q} {ms:.4}"))
                .collect::<Vec<_>>()
                .join("  ")
        );
        results.push((n, r));
        // The quantities timed apart, each on its own map at the N it names.
        if workload::ASSOCIATION_SIZES.contains(&n) {
            let a = workload::AssociationWorkload::new(n).measure(workload::ASSOCIATION_ROUNDS, &mut clock);
            eprintln!(
                "native N = {n:>4} association: {}  (JCBB nodes {})",
                a.0.iter().map(|(q, ms, _)| format!("{q} {:.2} µs", ms * 1e3)).collect::<Vec<_>>().join("  "),
                a.1.iter().map(|(k, c)| format!("{k} {c}")).collect::<Vec<_>>().join(", ")
            );
            association.push((n, a));
        }
        if n == workload::COVARIANCE_CHECK_N {
            let t = workload::covariance_check(n, workload::COVARIANCE_CHECKS, &mut clock);
            eprintln!("native N = {n:>4} covariance check: {:.1} ms (median of {})", t.0, workload::COVARIANCE_CHECKS);
            apart.push(("covariance_check", workload::covariance_check_json(n, workload::COVARIANCE_CHECKS, t)));
        }
        if n == workload::UPDATE_FORMS_N {
            let rows = workload::update_forms(n, workload::UPDATE_FORMS_ROUNDS, &mut clock);
            eprintln!(
                "native N = {n:>4} update forms: {}",
                rows.iter().map(|(k, m, _)| format!("{k} {m:.4}")).collect::<Vec<_>>().join("  ")
            );
            apart.push(("update_forms", workload::update_forms_json(n, &rows)));
        }
    }
    if !association.is_empty() {
        apart.insert(0, ("association", workload::association_json(&association)));
    }
    let sharing = arithmetic_sharing();
    eprintln!(
        "native: the arithmetic floor at N = 1000 on {} threads at once: {:.3} ms each, {:.3} ms alone ({:.2}×)",
        sharing.threads,
        sharing.together_ms,
        sharing.alone_ms,
        sharing.together_ms / sharing.alone_ms
    );
    apart.push(("arithmetic_sharing", serde_json::to_value(&sharing).expect("plain numbers")));
    let folding = workload::folding(50);
    let json = workload::platform_json(&results, (workload::MEMORY_N, peak as f64, sigma_bytes), &folding, &apart);
    if let Some(dir) = std::path::Path::new(&out).parent() {
        std::fs::create_dir_all(dir).expect("can create the output directory");
    }
    std::fs::write(&out, format!("{json}\n")).expect("can write the output file");
    eprintln!("wrote {out}");
}
