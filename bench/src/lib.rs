//! The wasm half of the benchmark, a crate of its own (`ekf-slam-bench`, built by
//! `scripts/bench.sh`; the npm package leaves it out): `bench/workload.rs` (the same file
//! the native binary includes) exported to JS, timed with a JS-supplied clock
//! (`performance.now()`), with peak memory read off the wasm memory's size.
//!
//! `bench/driver.mjs` drives it, under Node and in a browser alike:
//! [`bench_memory_phase`] first (so the memory high-water mark is the filter's alone),
//! then for each N a [`BenchWorkload`] — whose [`peer_case`](BenchWorkload::peer_case)
//! the JavaScript peers start from and are checked against, and whose
//! [`measure`](BenchWorkload::measure) times the workload and those peers in the same
//! interleaved rounds — and the quantities timed apart on their own maps, each at the
//! one N (or few) it names and a no-op at the others: [`bench_association`],
//! [`bench_covariance_check`], [`bench_update_forms`]; then [`bench_report`] for the
//! platform's JSON object, which holds them all.

use std::cell::RefCell;

use js_sys::{Array, Float64Array, Function, Object, Reflect};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use ekf_slam as slam;

#[path = "../workload.rs"]
mod workload;

/// Installs the panic hook once, when the module is instantiated, so that a Rust panic
/// (should one ever happen) is printed to the console with its message instead of a bare
/// `unreachable`.
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

struct JsClock(Function);

impl workload::Clock for JsClock {
    fn now_ms(&mut self) -> f64 {
        self.0.call0(&JsValue::NULL).ok().and_then(|v| v.as_f64()).unwrap_or(f64::NAN)
    }
}

thread_local! {
    static RESULTS: RefCell<Vec<workload::SizeResult>> = const { RefCell::new(Vec::new()) };
    static ASSOCIATION: RefCell<Vec<workload::AssociationResult>> = const { RefCell::new(Vec::new()) };
    /// The entries of the quantities timed at one N, by their key in the platform's object.
    static APART: RefCell<Vec<(&'static str, serde_json::Value)>> = const { RefCell::new(Vec::new()) };
    static MEMORY: RefCell<(usize, f64, usize)> = const { RefCell::new((0, f64::NAN, 0)) };
}

/// The wasm linear memory's size in bytes (`memory.buffer.byteLength`). Wasm memory
/// only grows, so this is the module's high-water mark so far.
#[wasm_bindgen(js_name = wasmMemoryBytes)]
pub fn wasm_memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) * 65536) as f64
}

/// Runs the filter-only memory phase at N = 2000 and records the memory size after it.
/// Call it first, before anything else has grown the memory. Returns the peak in bytes.
#[wasm_bindgen(js_name = benchMemoryPhase)]
pub fn bench_memory_phase() -> f64 {
    let sigma_bytes = workload::memory_phase(workload::MEMORY_N);
    let peak = wasm_memory_bytes();
    MEMORY.with(|m| *m.borrow_mut() = (workload::MEMORY_N, peak, sigma_bytes));
    peak
}

/// How the bench times (for the JSON file's `meta.method`).
#[wasm_bindgen(js_name = benchMethod)]
pub fn bench_method() -> String {
    workload::method()
}

/// The map sizes benchmarked.
#[wasm_bindgen(js_name = benchSizes)]
pub fn bench_sizes() -> Vec<u32> {
    workload::SIZES.iter().map(|&n| n as u32).collect()
}

/// The workload at one map size N (`bench/workload.rs`).
#[wasm_bindgen(js_name = BenchWorkload)]
pub struct BenchWorkload {
    inner: workload::Workload,
}

fn set(o: &Object, key: &str, v: &JsValue) {
    // Setting a property of a plain object cannot fail.
    let _ = Reflect::set(o, &JsValue::from_str(key), v);
}

#[wasm_bindgen(js_class = BenchWorkload)]
impl BenchWorkload {
    /// Builds the filters of N landmarks (by running them: births in frames of eight).
    #[wasm_bindgen(constructor)]
    pub fn new(n: u32) -> BenchWorkload {
        BenchWorkload { inner: workload::Workload::new(n as usize) }
    }

    /// The state a JavaScript peer of `update` starts from and the reference it is
    /// checked against: `{ landmarks, mean, covariancePacked, sigmaR, sigmaPhi, stride,
    /// nudge: [range fraction, bearing rad], cursor, slot, z: [range, bearing], meanAfter,
    /// covariancePackedAfter }` (vectors as `Float64Array`s; Σ packed as the filter stores
    /// it, row i's entries 0..=i at i(i+1)/2).
    #[wasm_bindgen(js_name = peerCase)]
    pub fn peer_case(&self) -> Object {
        let c = self.inner.peer_case();
        let o = Object::new();
        let num = |v: f64| JsValue::from_f64(v);
        let arr = |v: &[f64]| JsValue::from(Float64Array::from(v));
        set(&o, "landmarks", &num(c.landmarks as f64));
        set(&o, "mean", &arr(&c.mean));
        set(&o, "covariancePacked", &arr(&c.covariance_packed));
        set(&o, "sigmaR", &num(c.sigma_r));
        set(&o, "sigmaPhi", &num(c.sigma_phi));
        set(&o, "stride", &num(workload::UPDATE_STRIDE as f64));
        set(&o, "nudge", &arr(&[workload::SIGHTING_NUDGE.0, workload::SIGHTING_NUDGE.1]));
        set(&o, "cursor", &num(c.cursor as f64));
        set(&o, "slot", &num(c.slot as f64));
        set(&o, "z", &arr(&c.z));
        set(&o, "meanAfter", &arr(&c.mean_after));
        set(&o, "covariancePackedAfter", &arr(&c.covariance_packed_after));
        o
    }

    /// Times every quantity of the workload and the given peers (`[{ name, run }]`,
    /// `run(iters)` performing the peer's operation `iters` times) in the same
    /// interleaved rounds; returns the results as a JSON object `{ "<quantity>": ms }`
    /// (for the progress log) and keeps them for [`bench_report`]. Throws if a peer is
    /// not `{ name: string, run: function }`.
    pub fn measure(&mut self, clock: Function, peers: Array) -> Result<String, JsValue> {
        // A peer that throws is a broken benchmark: its first error is kept, the peers do
        // nothing more, and `measure` throws it once the rounds are over (no JS exception
        // unwinds through the Rust frames).
        let failed: RefCell<Option<JsValue>> = RefCell::new(None);
        let mut list = Vec::new();
        for p in peers.iter() {
            let name = Reflect::get(&p, &JsValue::from_str("name")).ok().and_then(|v| v.as_string());
            let run = Reflect::get(&p, &JsValue::from_str("run")).ok().and_then(|v| v.dyn_into::<Function>().ok());
            let (Some(name), Some(run)) = (name, run) else {
                return Err(JsError::new("every peer must be { name: string, run: function }").into());
            };
            let failed = &failed;
            list.push(workload::Peer {
                name,
                run: Box::new(move |iters: usize| {
                    if failed.borrow().is_some() {
                        return;
                    }
                    if let Err(e) = run.call1(&JsValue::NULL, &JsValue::from_f64(iters as f64)) {
                        *failed.borrow_mut() = Some(e);
                    }
                }),
            });
        }
        let n = self.inner.n;
        let r = self.inner.measure(workload::rounds_for(n), &mut JsClock(clock), &mut list);
        drop(list);
        if let Some(e) = failed.into_inner() {
            return Err(e);
        }
        let obj = workload::Object(r.iter().map(|(q, ms)| (q.as_str(), workload::round7(*ms))).collect());
        // Names and numbers only: serialization cannot fail.
        let json = serde_json::to_string(&obj).unwrap_or_default();
        RESULTS.with(|res| res.borrow_mut().push((n, r)));
        Ok(json)
    }
}

/// Times one frame's association at N = `n` landmarks (individual ML and JCBB, k = 2, 4,
/// 8 bare features) if `n` is one of the association sizes; returns the results as a
/// JSON object `{ "<method>_k<k>": ms, "nodes_k<k>": nodes }` (for the progress log;
/// empty for another `n`) and keeps them for [`bench_report`]'s `association` key.
#[wasm_bindgen(js_name = benchAssociation)]
pub fn bench_association(n: u32, clock: Function) -> String {
    let n = n as usize;
    if !workload::ASSOCIATION_SIZES.contains(&n) {
        return "{}".into();
    }
    let a = workload::AssociationWorkload::new(n).measure(workload::ASSOCIATION_ROUNDS, &mut JsClock(clock));
    let mut items: Vec<(String, Option<f64>)> =
        a.0.iter().map(|(q, ms, _)| (q.clone(), workload::round7(*ms))).collect();
    items.extend(a.1.iter().map(|(k, c)| (format!("nodes_{k}"), Some(f64::from(*c)))));
    // Names and numbers only: serialization cannot fail.
    let json = serde_json::to_string(&workload::Object(items)).unwrap_or_default();
    ASSOCIATION.with(|res| res.borrow_mut().push((n, a)));
    json
}

/// Times the covariance invariant's full check (`workload::covariance_check`) if `n` is
/// its map size (`workload::COVARIANCE_CHECK_N`); returns `{ "<N>": { "median": ms,
/// "min": ms, "checks": k } }` (empty for another `n`) and keeps it for
/// [`bench_report`]'s `covariance_check` key.
#[wasm_bindgen(js_name = benchCovarianceCheck)]
pub fn bench_covariance_check(n: u32, clock: Function) -> String {
    let n = n as usize;
    if n != workload::COVARIANCE_CHECK_N {
        return "{}".into();
    }
    let t = workload::covariance_check(n, workload::COVARIANCE_CHECKS, &mut JsClock(clock));
    keep_apart("covariance_check", workload::covariance_check_json(n, workload::COVARIANCE_CHECKS, t))
}

/// Times one update under each correction policy, with the probe
/// (`workload::update_forms`), if `n` is its map size (`workload::UPDATE_FORMS_N`);
/// returns `{ "<N>": { "<form>": ms, …, "min": { … } } }` (empty for another `n`) and
/// keeps it for [`bench_report`]'s `update_forms` key.
#[wasm_bindgen(js_name = benchUpdateForms)]
pub fn bench_update_forms(n: u32, clock: Function) -> String {
    let n = n as usize;
    if n != workload::UPDATE_FORMS_N {
        return "{}".into();
    }
    let rows = workload::update_forms(n, workload::UPDATE_FORMS_ROUNDS, &mut JsClock(clock));
    keep_apart("update_forms", workload::update_forms_json(n, &rows))
}

fn keep_apart(key: &'static str, entry: serde_json::Value) -> String {
    let json = entry.to_string();
    APART.with(|a| a.borrow_mut().push((key, entry)));
    json
}

/// The platform's JSON object (the `"wasm"` or `"browser"` entry of bench.json): the
/// per-size quantities, the joint versus sequential folding numbers and the determinism
/// checksum, and the keys of the quantities timed apart that were run.
#[wasm_bindgen(js_name = benchReport)]
pub fn bench_report() -> String {
    let folding = workload::folding(50);
    let memory = MEMORY.with(|m| *m.borrow());
    let mut extra = Vec::new();
    ASSOCIATION.with(|a| {
        let a = a.borrow();
        if !a.is_empty() {
            extra.push(("association", workload::association_json(&a)));
        }
    });
    APART.with(|a| extra.extend(a.borrow().iter().cloned()));
    RESULTS.with(|res| workload::platform_json(&res.borrow(), memory, &folding, &extra))
}
