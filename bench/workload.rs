//! The benchmark of the filter's kernels, shared word for word by the native binary
//! (`examples/bench_native.rs`) and the wasm exports (`bench/src/lib.rs`): both include
//! this file with `#[path]`, so the two platforms time the same code with the same
//! method, and only the clock differs (`std::time::Instant` natively, the JS-supplied
//! `performance.now()` in wasm).
//!
//! The includer provides `slam`, the core crate (`use ekf_slam as slam`, in both).
//!
//! Quantities, per map size N (dimension n = 3 + 2N), each in milliseconds per operation:
//! - `update`: one observation of one known landmark through [`EkfSlam::observe`], the
//!   path the scaling meter and the widgets call;
//! - `textbook`: the same update written the textbook way with nalgebra's `DMatrix`
//!   (dense H, `Σ -= K (ΣHᵀ)ᵀ` with its n×n temporary, then a symmetrize pass);
//! - `probe`: one read-modify-write pass over the n² f64 of a dense Σ, the memory
//!   bandwidth reference;
//! - `predict`, `birth` (one landmark appended), and `step_joint` / `step_sequential`
//!   (predict + 4 observations, stacked into one update or folded one by one);
//! - `sweep_rank8`: the joint step's covariance sweep alone — one
//!   [`PackedSymmetric::downdate`] of rank 8 over a copy of the joint filter's Σ, with
//!   gains and ΣHᵀ columns of fixed small values (the kernel has no branch on the
//!   values, and these keep every entry a normal number), so that the step splits into
//!   its sweep and the rest (prediction, ΣHᵀ, S, the gain, the form's checks);
//! - `floor_rank8`: the arithmetic alone of a joint step's rank-8 downdate — 8 multiplies
//!   and 8 subtracts per stored entry of the packed triangle, as f64x2 operations on
//!   values held in registers, no memory traffic: the time below which no deterministic
//!   (FMA-free) two-lane kernel can sweep Σ with four stacked observations.
//!
//!
//! Quantities with their own maps, each at the sizes it names, each one function (or
//! type) here and one key of the platform's JSON object:
//! - `association`: one frame's association alone ([`EkfSlam::pair_features`]: nothing
//!   is folded in) of k = 2, 4, 8 bare features against a map of N = 50, 250, 1000
//!   landmarks on a 0.5 m grid, by individual ML and by JCBB, with the nodes JCBB explored
//!   (its own map, measured at those N only: [`ASSOCIATION_SIZES`]; [`AssociationWorkload`]);
//! - `covariance_check`: the covariance invariant's full check at N = 2000
//!   ([`covariance_check`]);
//! - `update_forms`: one update under each correction policy — the short form, the
//!   filter's guarded choice, the Joseph form — with the probe, at N = 1000
//!   ([`update_forms`]).
//!
//! Beside the per-size quantities the caller may time [`Peer`]s, operations it supplies
//! itself: under JavaScript the same update written in JavaScript (`bench/js/`),
//! interleaved in the same rounds. [`Workload::peer_case`] gives them the state to start
//! from and the reference result of one update to check their arithmetic against.
//!
//! Method: a sample runs an operation untimed for at least [`WARM_UP_MS`] (and at least
//! once), then `iters` times timed (calibrated so that a sample lasts about
//! [`TARGET_SAMPLE_MS`]), and the reported value is the median over the rounds of the
//! per-operation time. Rounds interleave the variants (update, textbook, probe, …
//! then again), so a slow phase of the machine hits all of them alike.

use std::hint::black_box;

use nalgebra::{DMatrix, DVector, Vector2, Vector3};
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

use super::slam::filter::models::expected_measurement;
use super::slam::filter::{landmark_index, packed_len, Association, PackedSymmetric, UpdateMode};
use super::slam::stats::median;
use super::slam::{Config, EkfSlam, Feature};

/// The map sizes benchmarked.
pub const SIZES: [usize; 7] = [10, 50, 100, 250, 500, 1000, 2000];
/// The map size at which peak memory is reported.
pub const MEMORY_N: usize = 2000;
/// Observations per step in `step_joint` / `step_sequential`.
pub const STEP_OBSERVATIONS: usize = 4;
/// How long one timed sample should last.
pub const TARGET_SAMPLE_MS: f64 = 4.0;
/// How long a sample's untimed warm-up lasts at least. One warm-up operation is not
/// enough after the textbook variant: measured at N = 1000 natively, a joint step right
/// after a textbook update and one warm-up step took 2.87 ms, after three 2.17 ms, the
/// same as in a loop of steps alone (the compute-bound kernels stay slow for several
/// milliseconds after the textbook's wide multiply–add code; the memory-bound ones do not).
pub const WARM_UP_MS: f64 = 8.0;
/// Births per `birth` sample at most (they are retired, untimed, after each sample).
const MAX_BIRTHS_PER_SAMPLE: usize = 16;
/// The bench config's landmark cap: the sizes go up to the default cap of 2000,
/// and the `birth` benchmark appends a few more on top of the largest map.
const BENCH_MAX_LANDMARKS: usize = 2000 + 2 * (MAX_BIRTHS_PER_SAMPLE + 1);

/// The workload's own quantities, in the JSON file's order (the caller's [`Peer`]s follow).
/// A new quantity is a name here, a method of [`Workload`] and its arm in `Workload::run`.
pub const QUANTITIES: [&str; 9] =
    ["update", "textbook", "probe", "predict", "birth", "step_joint", "step_sequential", "sweep_rank8", "floor_rank8"];

/// The suffix of a quantity's minimum over the rounds, reported next to the medians: on
/// a shared machine the minimum is the sample least disturbed by other work.
pub const MIN_SUFFIX: &str = "_min";

/// The stride through the map of successive `update`s (and of the peers that follow them).
pub const UPDATE_STRIDE: usize = 7;

/// The relative nudge of a sighting's range and the bearing offset (rad) of [`sighting`],
/// alternating in sign: the innovation of every timed update is not zero.
pub const SIGHTING_NUDGE: (f64, f64) = (0.01, 0.004);

/// An operation timed beside the workload's own, supplied by the caller (in wasm, a
/// JavaScript function): `run(iters)` performs it `iters` times.
pub struct Peer<'a> {
    /// Its key in the JSON file.
    pub name: String,
    /// Performs the operation `iters` times.
    pub run: Box<dyn FnMut(usize) + 'a>,
}

/// The map sizes at which one frame's association is timed.
pub const ASSOCIATION_SIZES: [usize; 3] = [50, 250, 1000];
/// The frame sizes (bare features) of the association timing.
pub const ASSOCIATION_FEATURES: [usize; 3] = [2, 4, 8];
/// Rounds of the association timing: its samples are cheap, and on a shared machine
/// the differences between its variants are small against the disturbances.
pub const ASSOCIATION_ROUNDS: usize = 61;

/// The method, in words, for the JSON file's `meta.method` (from the constants above).
pub fn method() -> String {
    format!(
        "median over interleaved rounds of the per-operation time; each sample runs the operation untimed for at least {WARM_UP_MS} ms (and at least once), then enough times to last about {TARGET_SAMPLE_MS} ms"
    )
}

/// A clock in milliseconds.
pub trait Clock {
    fn now_ms(&mut self) -> f64;
}

fn config(mode: UpdateMode) -> Config {
    Config { max_landmarks: BENCH_MAX_LANDMARKS, update_mode: mode, ..Config::default() }
}

/// The control of every prediction: 0.2 m/s, 0.1 rad/s, 0.1 s.
const CONTROL: (f64, f64, f64) = (0.2, 0.1, 0.1);

/// Where landmark `j` of a map of `n` is first seen: a spiral of ranges 0.8…2.8 m, all
/// bearings, so that no two coincide and none sits on the robot.
fn birth_feature(j: usize, n: usize) -> (f64, f64) {
    let t = (j as f64 + 0.5) / n.max(1) as f64;
    let range = 0.8 + 2.0 * t;
    let bearing = -3.1 + 6.2 * ((j as f64 * 0.618_033_988_749_895) % 1.0);
    (range, bearing)
}

/// A filter with `n` landmarks (ids 0..n), built by births in frames of eight with a
/// prediction before each frame, so the pose–map and map–map blocks are all non-zero.
pub fn build_filter(n: usize, mode: UpdateMode) -> EkfSlam {
    build_filter_capped(n, mode, BENCH_MAX_LANDMARKS)
}

fn build_filter_capped(n: usize, mode: UpdateMode, max_landmarks: usize) -> EkfSlam {
    let mut f = EkfSlam::new(Config { max_landmarks, ..config(mode) }).expect("the bench config is valid");
    let mut features = Vec::with_capacity(8);
    let mut j = 0;
    while j < n {
        f.predict(CONTROL.0, CONTROL.1, CONTROL.2).expect("a valid control");
        features.clear();
        for id in j..(j + 8).min(n) {
            let (r, b) = birth_feature(id, n);
            features.push(Feature::known(r, b, id as u32));
        }
        f.observe(&features).expect("births within the cap");
        j += 8;
    }
    f
}

/// A measurement of slot `slot` as the filter expects it, nudged by a deterministic
/// offset ([`SIGHTING_NUDGE`]: 1 % of the range, 4 mrad, the sign alternating with `salt`)
/// so that the innovation is not zero.
fn sighting(f: &EkfSlam, slot: usize, salt: usize) -> Feature {
    let m = f.mean();
    let l = landmark_index(slot);
    let pose = Vector3::new(m[0], m[1], m[2]);
    let em = expected_measurement(&pose, &Vector2::new(m[l], m[l + 1])).expect("landmarks sit off the robot");
    let sign = if salt % 2 == 0 { 1.0 } else { -1.0 };
    let id = f.landmark_ids()[slot];
    // A relative range offset keeps the range positive when the robot passes close by.
    Feature::known(em.z_hat[0] * (1.0 + sign * SIGHTING_NUDGE.0), em.z_hat[1] - sign * SIGHTING_NUDGE.1, id)
}

/// What a peer implementation of `update` starts from, and the reference it is checked
/// against: the filter's state, the next landmark `update` would observe and its
/// measurement, and the state after the project's own update of exactly that. The peers
/// are JavaScript's, so the native binary has none.
#[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
pub struct PeerCase {
    /// N, the landmarks.
    pub landmarks: usize,
    /// μ, of dimension 3 + 2N.
    pub mean: Vec<f64>,
    /// Σ's packed lower triangle, row by row (entry (i, j), i ≥ j, at i(i+1)/2 + j).
    pub covariance_packed: Vec<f64>,
    /// σ_r of Q = diag(σ_r², σ_φ²) (m).
    pub sigma_r: f64,
    /// σ_φ of Q (rad).
    pub sigma_phi: f64,
    /// The cursor `update` continues from: its next slot is (cursor + [`UPDATE_STRIDE`]) mod N.
    pub cursor: usize,
    /// That slot (its state rows are 3 + 2·slot and the next); its parity gives the
    /// sighting's sign.
    pub slot: usize,
    /// The measurement (range, bearing) of that slot, as `update` makes it.
    pub z: [f64; 2],
    /// μ after one `update` with that measurement.
    pub mean_after: Vec<f64>,
    /// Packed Σ after it.
    pub covariance_packed_after: Vec<f64>,
}

/// Twelve independent f64x2 accumulators, each step `a ← a·y − x` (one multiply and one
/// subtract, unfused, like the downdate's `s − (k_a p_a + k_b p_b)`), for as many steps as
/// a rank-8 downdate of `entries` stored entries has vector operations: 16 flops per
/// entry = 8 two-lane operations per entry. Twelve chains hide the multiply→subtract
/// latency, so this runs at the core's throughput for the mix. With `y = 1` and `x = 0`
/// the values stay put (no overflow, no subnormals); the caller hides them from the
/// optimiser.
pub fn rank8_arithmetic(entries: usize, one: f64) -> f64 {
    const CHAINS: usize = 12;
    let steps = (8 * entries).div_ceil(2 * CHAINS);
    #[cfg(target_arch = "wasm32")]
    {
        use core::arch::wasm32::{f64x2_extract_lane, f64x2_mul, f64x2_splat, f64x2_sub};
        let (y, x) = (f64x2_splat(one), f64x2_splat(one - 1.0));
        let mut a = [f64x2_splat(one); CHAINS];
        for _ in 0..steps {
            for v in a.iter_mut() {
                *v = f64x2_sub(f64x2_mul(*v, y), x);
            }
        }
        a.iter().map(|v| f64x2_extract_lane::<0>(*v) + f64x2_extract_lane::<1>(*v)).sum()
    }
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE2 is part of the x86_64 baseline.
    unsafe {
        use core::arch::x86_64::{_mm_cvtsd_f64, _mm_mul_pd, _mm_set1_pd, _mm_sub_pd, _mm_unpackhi_pd};
        let (y, x) = (_mm_set1_pd(one), _mm_set1_pd(one - 1.0));
        let mut a = [_mm_set1_pd(one); CHAINS];
        for _ in 0..steps {
            for v in a.iter_mut() {
                *v = _mm_sub_pd(_mm_mul_pd(*v, y), x);
            }
        }
        a.iter().map(|v| _mm_cvtsd_f64(*v) + _mm_cvtsd_f64(_mm_unpackhi_pd(*v, *v))).sum()
    }
    #[cfg(not(any(target_arch = "wasm32", target_arch = "x86_64")))]
    {
        let (y, x) = (one, one - 1.0);
        let mut a = [[one; 2]; CHAINS];
        for _ in 0..steps {
            for v in a.iter_mut() {
                for l in v.iter_mut() {
                    *l = *l * y - x;
                }
            }
        }
        a.iter().flatten().sum()
    }
}

/// The textbook update of one landmark observation on a dense Σ, with nalgebra.
pub struct Textbook {
    pub sigma: DMatrix<f64>,
    pub mu: DVector<f64>,
    /// The dense 2×n Jacobian H (zero except in the pose and landmark columns).
    h: DMatrix<f64>,
    q: DMatrix<f64>,
    nu: DVector<f64>,
}

impl Textbook {
    /// From a filter's state, observing landmark `slot`.
    pub fn new(f: &EkfSlam, slot: usize) -> Self {
        let n = f.dim();
        let m = f.mean();
        let l = landmark_index(slot);
        let pose = Vector3::new(m[0], m[1], m[2]);
        let em = expected_measurement(&pose, &Vector2::new(m[l], m[l + 1])).expect("landmarks sit off the robot");
        let mut h = DMatrix::zeros(2, n);
        for (c, col) in [0, 1, 2, l, l + 1].into_iter().enumerate() {
            h[(0, col)] = em.jacobian[(0, c)];
            h[(1, col)] = em.jacobian[(1, c)];
        }
        let q = f.config().noise.measurement_covariance();
        Textbook {
            sigma: f.covariance(),
            mu: DVector::from_column_slice(m),
            h,
            q: DMatrix::from_fn(2, 2, |i, j| q[(i, j)]),
            nu: DVector::from_column_slice(&[0.03, -0.004]),
        }
    }

    /// K = ΣHᵀ S⁻¹, μ += Kν, Σ -= K (ΣHᵀ)ᵀ with the n×n temporary K (ΣHᵀ)ᵀ, then the
    /// symmetrize pass Σ ← (Σ + Σᵀ)/2 that the dense form needs to stay symmetric.
    pub fn update(&mut self) {
        let pht = &self.sigma * self.h.transpose();
        let s = &self.h * &pht + &self.q;
        let s_inv = s.try_inverse().expect("S is positive definite");
        let k = &pht * s_inv;
        self.mu += &k * &self.nu;
        let t = &k * pht.transpose();
        self.sigma -= &t;
        let n = self.sigma.nrows();
        for j in 0..n {
            for i in j + 1..n {
                let v = 0.5 * (self.sigma[(i, j)] + self.sigma[(j, i)]);
                self.sigma[(i, j)] = v;
                self.sigma[(j, i)] = v;
            }
        }
    }

    /// The bandwidth probe: one read-modify-write pass over the n² entries. Subtracting
    /// a zero the optimiser cannot see leaves every value as it was.
    pub fn probe(&mut self) {
        let c = black_box(0.0);
        for x in self.sigma.as_mut_slice() {
            *x -= c;
        }
    }
}

/// Everything timed at one map size.
pub struct Workload {
    pub n: usize,
    seq: EkfSlam,
    joint: EkfSlam,
    textbook: Textbook,
    /// A copy of the joint filter's Σ and the 8 gain and 8 ΣHᵀ columns `sweep_rank8` sweeps it with.
    sweep: (PackedSymmetric, Vec<f64>, Vec<f64>),
    cursor: usize,
    next_id: u32,
    born: Vec<u32>,
    features: Vec<Feature>,
}

impl Workload {
    pub fn new(n: usize) -> Self {
        let seq = build_filter(n, UpdateMode::Sequential);
        let joint = build_filter(n, UpdateMode::Joint);
        let textbook = Textbook::new(&seq, n / 2);
        let dim = joint.dim();
        let sigma = PackedSymmetric::from_packed(dim, joint.packed_covariance().to_vec()).expect("Σ's packed size");
        // Products of about 1e-18 against entries of about 1e-2 or more: the sweeps leave
        // Σ's magnitudes as they are for as long as the bench runs.
        let column = |salt: usize| (0..8 * dim).map(|i| 1e-9 * (1 + (i + salt) % 7) as f64).collect::<Vec<f64>>();
        let sweep = (sigma, column(0), column(3));
        Workload {
            n,
            seq,
            joint,
            textbook,
            sweep,
            cursor: 0,
            next_id: n as u32,
            born: Vec::new(),
            features: Vec::new(),
        }
    }

    /// The next landmark slot to observe: a stride through the map, so successive
    /// updates touch different landmarks.
    fn next_slot(&mut self) -> usize {
        self.cursor = (self.cursor + UPDATE_STRIDE) % self.n;
        self.cursor
    }

    /// The state a peer of `update` starts from and the reference result of the next
    /// `update` (computed on a copy: the workload itself is unchanged).
    #[cfg_attr(not(target_arch = "wasm32"), allow(dead_code))]
    pub fn peer_case(&self) -> PeerCase {
        let f = &self.seq;
        let slot = (self.cursor + UPDATE_STRIDE) % self.n;
        let z = sighting(f, slot, slot);
        let mut after = f.clone();
        after.observe(&[z]).expect("a valid update");
        let noise = f.config().noise;
        PeerCase {
            landmarks: self.n,
            mean: f.mean().to_vec(),
            covariance_packed: f.packed_covariance().to_vec(),
            sigma_r: noise.sigma_r,
            sigma_phi: noise.sigma_phi,
            cursor: self.cursor,
            slot,
            z: [z.range, z.bearing],
            mean_after: after.mean().to_vec(),
            covariance_packed_after: after.packed_covariance().to_vec(),
        }
    }

    pub fn update(&mut self) {
        let slot = self.next_slot();
        let z = sighting(&self.seq, slot, self.cursor);
        self.seq.observe(&[z]).expect("a valid update");
    }

    pub fn predict(&mut self) {
        self.seq.predict(CONTROL.0, CONTROL.1, CONTROL.2).expect("a valid control");
    }

    /// One birth at the end of the map; [`Workload::retire_born`] undoes it, untimed.
    pub fn birth(&mut self) {
        let (r, b) = birth_feature(self.born.len(), MAX_BIRTHS_PER_SAMPLE);
        self.seq.observe(&[Feature::known(r, b, self.next_id)]).expect("a birth within the cap");
        self.born.push(self.next_id);
        self.next_id += 1;
    }

    /// Removes the bench's births, last first, so the map is back to N landmarks.
    pub fn retire_born(&mut self) {
        while let Some(id) = self.born.pop() {
            self.seq.retire_landmark(id).expect("a landmark the bench gave birth to");
        }
    }

    fn step(&mut self, joint: bool) {
        let n = self.n;
        let base = self.next_slot();
        let f = if joint { &mut self.joint } else { &mut self.seq };
        f.predict(CONTROL.0, CONTROL.1, CONTROL.2).expect("a valid control");
        self.features.clear();
        let k = STEP_OBSERVATIONS.min(n);
        for o in 0..k {
            // Four landmarks spread over the map.
            let slot = (base + o * n / k) % n;
            self.features.push(sighting(f, slot, base + o));
        }
        f.observe(&self.features).expect("a valid frame");
    }

    pub fn step_joint(&mut self) {
        self.step(true)
    }

    /// The joint step's rank-8 sweep alone (see the module docs).
    pub fn sweep_rank8(&mut self) {
        let (sigma, k, p) = &mut self.sweep;
        sigma.downdate(k, p, 2 * STEP_OBSERVATIONS);
        black_box(sigma.get(0, 0));
    }

    /// The rank-8 arithmetic floor at this map size (see the module docs).
    pub fn floor_rank8(&mut self) {
        let entries = packed_len(self.joint.dim());
        black_box(rank8_arithmetic(entries, black_box(1.0)));
    }
    pub fn step_sequential(&mut self) {
        self.step(false)
    }
    pub fn textbook(&mut self) {
        self.textbook.update()
    }
    pub fn probe(&mut self) {
        self.textbook.probe()
    }

    fn run(&mut self, quantity: &str, iters: usize) {
        for _ in 0..iters {
            match quantity {
                "update" => self.update(),
                "textbook" => self.textbook(),
                "probe" => self.probe(),
                "predict" => self.predict(),
                "birth" => self.birth(),
                "step_joint" => self.step_joint(),
                "step_sequential" => self.step_sequential(),
                "sweep_rank8" => self.sweep_rank8(),
                "floor_rank8" => self.floor_rank8(),
                _ => unreachable!("the quantities are fixed"),
            }
        }
    }

    /// Runs quantity `q` `iters` times: one of [`QUANTITIES`], or past them the caller's
    /// peer `q - QUANTITIES.len()`.
    fn run_any(&mut self, q: usize, iters: usize, peers: &mut [Peer<'_>]) {
        match QUANTITIES.get(q) {
            Some(name) => self.run(name, iters),
            None => (peers[q - QUANTITIES.len()].run)(iters),
        }
    }

    /// One timed sample: milliseconds per operation over `iters` operations, after
    /// [`WARM_UP_MS`] of untimed operations of the same kind, so that every sample starts
    /// from that operation's steady state (caches, clock) rather than from the previous
    /// variant's.
    fn sample(&mut self, q: usize, iters: usize, clock: &mut dyn Clock, peers: &mut [Peer<'_>]) -> f64 {
        let births = QUANTITIES.get(q) == Some(&"birth");
        let start = clock.now_ms();
        loop {
            self.run_any(q, 1, peers);
            if births {
                self.retire_born();
            }
            if clock.now_ms() - start >= WARM_UP_MS {
                break;
            }
        }
        let t0 = clock.now_ms();
        self.run_any(q, iters, peers);
        let dt = clock.now_ms() - t0;
        if births {
            self.retire_born();
        }
        dt / iters as f64
    }

    /// The median per-operation time of every quantity — the workload's own, then the
    /// peers' — over `rounds` interleaved rounds, then each one's minimum under
    /// `<name>_min` ([`MIN_SUFFIX`]).
    pub fn measure(&mut self, rounds: usize, clock: &mut dyn Clock, peers: &mut [Peer<'_>]) -> Vec<(String, f64)> {
        let names: Vec<String> =
            QUANTITIES.iter().map(|q| q.to_string()).chain(peers.iter().map(|p| p.name.clone())).collect();
        let count = names.len();
        // Calibration: one warm-up operation each (which also grows the scratch buffers),
        // then as many operations per sample as fit in TARGET_SAMPLE_MS.
        let mut iters = vec![1usize; count];
        for (q, it) in iters.iter_mut().enumerate() {
            let one = self.sample(q, 1, clock, peers).max(1e-4);
            let cap = if QUANTITIES.get(q) == Some(&"birth") { MAX_BIRTHS_PER_SAMPLE } else { 100_000 };
            *it = ((TARGET_SAMPLE_MS / one) as usize).clamp(1, cap);
        }
        let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); count];
        for r in 0..rounds {
            for o in 0..count {
                // Rotate the order from round to round as well.
                let q = (o + r) % count;
                let t = self.sample(q, iters[q], clock, peers);
                samples[q].push(t);
            }
        }
        let mins: Vec<f64> = samples.iter().map(|s| s.iter().copied().fold(f64::INFINITY, f64::min)).collect();
        let mut out: Vec<(String, f64)> = names.iter().cloned().zip(samples.iter().map(|s| median(s))).collect();
        out.extend(names.iter().zip(mins).map(|(q, m)| (format!("{q}{MIN_SUFFIX}"), m)));
        out
    }
}

/// One frame's association at one map size: a map of N landmarks on a 0.5 m grid around
/// the start (ids 0..N, born from the start in frames of eight, a prediction before
/// each), then 600 predictions of dead reckoning back and forth (0.1 m each), so that the
/// heading is uncertain (σ_θ ≈ 0.2 rad) and each gate holds several of the neighbours, and
/// a frame of k landmarks of the grid's second ring (1–1.4 m away), seen bare, nudged as
/// [`sighting`] does.
pub struct AssociationWorkload {
    individual: EkfSlam,
    jcbb: EkfSlam,
    frames: Vec<Vec<Feature>>,
}

/// Grid point `j` of a square grid of [`GRID_SPACING_M`] around the origin, by rings of
/// the square spiral, skipping the origin itself.
fn grid_point(j: usize) -> (f64, f64) {
    // Rings of the square spiral 1, 2, …: ring r holds 8r points.
    let mut r = 1;
    let mut k = j;
    while k >= 8 * r {
        k -= 8 * r;
        r += 1;
    }
    let (r, k) = (r as f64, k as f64);
    let side = 2.0 * r;
    let (x, y) = match (k / side) as usize {
        0 => (-r + k, -r),
        1 => (r, -r + (k - side)),
        2 => (r - (k - 2.0 * side), r),
        _ => (-r, r - (k - 3.0 * side)),
    };
    (GRID_SPACING_M * x, GRID_SPACING_M * y)
}

/// The association map's grid spacing: as dense as the row of five, so that
/// after the dead reckoning the nearest landmarks' gates reach their neighbours.
const GRID_SPACING_M: f64 = 0.5;

impl AssociationWorkload {
    pub fn new(n: usize) -> Self {
        let build = |method: Association| {
            let mut c = config(UpdateMode::Sequential);
            c.association.method = method;
            let mut f = EkfSlam::new(c).expect("the bench config is valid");
            let mut features = Vec::with_capacity(8);
            let mut j = 0;
            while j < n {
                f.predict(0.0, 0.0, CONTROL.2).expect("a valid control");
                features.clear();
                for id in j..(j + 8).min(n) {
                    let (x, y) = grid_point(id);
                    let m = f.mean();
                    let em = expected_measurement(&Vector3::new(m[0], m[1], m[2]), &Vector2::new(x, y))
                        .expect("no grid point on the robot");
                    features.push(Feature::known(em.z_hat[0], em.z_hat[1], id as u32));
                }
                f.observe(&features).expect("births within the cap");
                j += 8;
            }
            for _ in 0..300 {
                f.predict(1.0, 0.0, CONTROL.2).expect("a valid control");
                f.predict(-1.0, 0.0, CONTROL.2).expect("a valid control");
            }
            f
        };
        let individual = build(Association::Individual);
        let jcbb = build(Association::Jcbb);
        let frames = ASSOCIATION_FEATURES
            .iter()
            .map(|&k| {
                // k landmarks of the second ring (slots 8…23; the first ring holds 8).
                (8..(8 + k).min(n))
                    .map(|slot| {
                        let z = sighting(&individual, slot, slot);
                        Feature::bare(z.range, z.bearing)
                    })
                    .collect()
            })
            .collect();
        AssociationWorkload { individual, jcbb, frames }
    }

    fn pair(&self, jcbb: bool, k: usize) -> u32 {
        let f = if jcbb { &self.jcbb } else { &self.individual };
        let p = f.pair_features(black_box(&self.frames[k])).expect("a valid frame");
        black_box(&p);
        p.nodes
    }

    /// The quantity names, `individual_k2` … `jcbb_k8`, in order.
    pub fn quantities() -> Vec<(String, bool, usize)> {
        let mut q = Vec::new();
        for jcbb in [false, true] {
            for (i, k) in ASSOCIATION_FEATURES.iter().enumerate() {
                q.push((format!("{}_k{k}", if jcbb { "jcbb" } else { "individual" }), jcbb, i));
            }
        }
        q
    }

    fn sample(&self, jcbb: bool, k: usize, iters: usize, clock: &mut dyn Clock) -> f64 {
        let start = clock.now_ms();
        loop {
            self.pair(jcbb, k);
            if clock.now_ms() - start >= WARM_UP_MS {
                break;
            }
        }
        let t0 = clock.now_ms();
        for _ in 0..iters {
            self.pair(jcbb, k);
        }
        (clock.now_ms() - t0) / iters as f64
    }

    /// The median and the minimum per-frame time of every quantity over `rounds`
    /// interleaved rounds, and the nodes JCBB explored for each frame size:
    /// `(name, median ms, min ms)` and `("k<k>", nodes)`.
    pub fn measure(&self, rounds: usize, clock: &mut dyn Clock) -> AssociationTimes {
        let qs = Self::quantities();
        let iters: Vec<usize> = qs
            .iter()
            .map(|&(_, jcbb, k)| {
                let one = self.sample(jcbb, k, 1, clock).max(1e-5);
                ((TARGET_SAMPLE_MS / one) as usize).clamp(1, 100_000)
            })
            .collect();
        let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(rounds); qs.len()];
        for r in 0..rounds {
            for o in 0..qs.len() {
                let q = (o + r) % qs.len();
                samples[q].push(self.sample(qs[q].1, qs[q].2, iters[q], clock));
            }
        }
        let times = qs
            .iter()
            .zip(samples)
            .map(|((name, _, _), s)| (name.clone(), median(&s), s.iter().copied().fold(f64::INFINITY, f64::min)))
            .collect();
        let nodes =
            ASSOCIATION_FEATURES.iter().enumerate().map(|(i, k)| (format!("k{k}"), self.pair(true, i))).collect();
        (times, nodes)
    }
}

/// What [`AssociationWorkload::measure`] returns: `(quantity, median ms, min ms)` per
/// quantity, and `("k<k>", JCBB nodes)` per frame size.
pub type AssociationTimes = (Vec<(String, f64, f64)>, Vec<(String, u32)>);

/// One map size's association results: N and its [`AssociationTimes`].
pub type AssociationResult = (usize, AssociationTimes);

/// Rounds per map size: more where samples are cheap.
pub fn rounds_for(n: usize) -> usize {
    if n <= 500 {
        21
    } else {
        15
    }
}

/// The filter-only memory phase at N landmarks, with the default `max_landmarks`
/// (2000): grow a map to N by births, then update, predict and step, with nothing
/// else alive — once in each update mode, one filter at a time. Returns Σ's packed size
/// in bytes, for comparison with the peak the caller reads off its allocator (natively)
/// or off the wasm memory's size.
pub fn memory_phase(n: usize) -> usize {
    let mut sigma_bytes = 0;
    for mode in [UpdateMode::Sequential, UpdateMode::Joint] {
        let mut f = build_filter_capped(n, mode, Config::default().max_landmarks);
        for i in 0..3 {
            f.predict(CONTROL.0, CONTROL.1, CONTROL.2).expect("a valid control");
            f.observe(&[sighting(&f, i, i)]).expect("a valid update");
            let slots = [i, n / 3 + i, 2 * n / 3 + i, n - 1 - i];
            let z: Vec<Feature> = slots.iter().enumerate().map(|(o, &s)| sighting(&f, s, o)).collect();
            f.observe(&z).expect("a valid frame");
        }
        sigma_bytes = packed_len(f.dim()) * core::mem::size_of::<f64>();
    }
    sigma_bytes
}

/// The map size at which [`covariance_check`] times the covariance invariant's check.
pub const COVARIANCE_CHECK_N: usize = 2000;

/// `EkfSlam::check_covariance` at `n` landmarks (a filter built as for the other
/// quantities): the n³/6 Cholesky of the correlation matrix over one packed copy of Σ.
/// Returns the median and the minimum over `reps` checks, in ms; each check must pass.
pub fn covariance_check(n: usize, reps: usize, clock: &mut dyn Clock) -> (f64, f64) {
    let f = build_filter(n, UpdateMode::Sequential);
    let mut times = Vec::with_capacity(reps);
    for _ in 0..reps {
        let t0 = clock.now_ms();
        let ok = black_box(f.check_covariance()).is_ok();
        times.push(clock.now_ms() - t0);
        assert!(ok, "the bench filter's Σ fails the covariance check");
    }
    (median(&times), times.iter().copied().fold(f64::INFINITY, f64::min))
}

/// The map size at which [`update_forms`] compares the correction's forms.
pub const UPDATE_FORMS_N: usize = 1000;

/// The forms [`update_forms`] times, in its JSON order: the textbook short form alone
/// (the update before the guard), the filter's own choice (the short form behind its O(n)
/// guard, here), the Joseph form always, and the probe pass for scale.
pub const UPDATE_FORMS: [&str; 4] = ["short", "guarded", "joseph", "probe"];

/// One observation update of one known landmark at `n` landmarks under each correction
/// policy, three filters built alike, with the probe, sampled as the other quantities are
/// (warm-up, then ~[`TARGET_SAMPLE_MS`] per sample) over `rounds` interleaved rounds.
/// Returns `(form, median ms, min ms)` in [`UPDATE_FORMS`]' order.
pub fn update_forms(n: usize, rounds: usize, clock: &mut dyn Clock) -> Vec<(&'static str, f64, f64)> {
    use super::slam::filter::CorrectionPolicy;
    let base = build_filter(n, UpdateMode::Sequential);
    let mut filters: Vec<EkfSlam> = [CorrectionPolicy::Short, CorrectionPolicy::Guarded, CorrectionPolicy::Joseph]
        .into_iter()
        .map(|policy| {
            let mut f = base.clone();
            f.set_correction_policy(policy);
            f
        })
        .collect();
    let mut probe = Textbook::new(&base, n / 2);
    drop(base);
    let mut cursor = [0usize; 3];
    let mut op = |form: usize, filters: &mut Vec<EkfSlam>, probe: &mut Textbook| {
        if form == 3 {
            probe.probe();
            return;
        }
        cursor[form] = (cursor[form] + 7) % n;
        let f = &mut filters[form];
        let z = sighting(f, cursor[form], cursor[form]);
        f.observe(&[z]).expect("a valid update");
    };
    let mut sample =
        |form: usize, iters: usize, filters: &mut Vec<EkfSlam>, probe: &mut Textbook, clock: &mut dyn Clock| {
            let start = clock.now_ms();
            loop {
                op(form, filters, probe);
                if clock.now_ms() - start >= WARM_UP_MS {
                    break;
                }
            }
            let t0 = clock.now_ms();
            for _ in 0..iters {
                op(form, filters, probe);
            }
            (clock.now_ms() - t0) / iters as f64
        };
    let iters: Vec<usize> = (0..UPDATE_FORMS.len())
        .map(|form| {
            ((TARGET_SAMPLE_MS / sample(form, 1, &mut filters, &mut probe, clock).max(1e-4)) as usize).clamp(1, 100_000)
        })
        .collect();
    let mut samples = vec![Vec::with_capacity(rounds); UPDATE_FORMS.len()];
    for r in 0..rounds {
        for o in 0..UPDATE_FORMS.len() {
            let form = (o + r) % UPDATE_FORMS.len();
            samples[form].push(sample(form, iters[form], &mut filters, &mut probe, clock));
        }
    }
    UPDATE_FORMS
        .iter()
        .zip(samples)
        .map(|(&name, s)| (name, median(&s), s.iter().copied().fold(f64::INFINITY, f64::min)))
        .collect()
}

/// The covariance checks [`covariance_check`] times (their median is reported).
pub const COVARIANCE_CHECKS: usize = 3;

/// The interleaved rounds of [`update_forms`].
pub const UPDATE_FORMS_ROUNDS: usize = 15;

/// The `covariance_check` entry of the platform's object, from [`covariance_check`] at
/// `n` landmarks over `checks` checks: `{ "<N>": { "median": ms, "min": ms, "checks": k } }`,
/// numbers rounded like the others.
pub fn covariance_check_json(n: usize, checks: usize, (med, min): (f64, f64)) -> serde_json::Value {
    serde_json::json!({ n.to_string(): { "median": round7(med), "min": round7(min), "checks": checks } })
}

/// The `update_forms` entry of the platform's object, from [`update_forms`] at `n`
/// landmarks: `{ "<N>": { "<form>": ms, …, "min": { "<form>": ms, … } } }`, numbers
/// rounded like the others.
pub fn update_forms_json(n: usize, rows: &[(&'static str, f64, f64)]) -> serde_json::Value {
    let mut forms: serde_json::Map<String, serde_json::Value> =
        rows.iter().map(|&(k, v, _)| (k.to_string(), serde_json::json!(round7(v)))).collect();
    let minima: serde_json::Map<String, serde_json::Value> =
        rows.iter().map(|&(k, _, v)| (k.to_string(), serde_json::json!(round7(v)))).collect();
    forms.insert("min".into(), serde_json::Value::Object(minima));
    serde_json::json!({ n.to_string(): forms })
}

/// Joint versus sequential folding of one frame, the numbers the README documents.
/// Serialized as the JSON file's `folding` object: the differences to 7 significant
/// digits, the checksum as 16 hex digits.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Folding {
    pub landmarks: usize,
    pub observations: usize,
    /// max |μ_joint − μ_seq| with the sequential fold re-linearizing after each
    /// observation (the chapter's Table 10.1), and the same for Σ.
    #[serde(serialize_with = "seven_digits")]
    pub relinearized_mean: f64,
    #[serde(serialize_with = "seven_digits")]
    pub relinearized_cov: f64,
    /// The same against sequential linear-KF updates that hold every Jacobian at the
    /// frame's prior estimate: equal to the joint update up to rounding.
    #[serde(serialize_with = "seven_digits")]
    pub fixed_mean: f64,
    #[serde(serialize_with = "seven_digits")]
    pub fixed_cov: f64,
    /// For scale: the prior pose standard deviations (x, y in m; θ in rad), and the
    /// largest change the frame made to μ.
    #[serde(serialize_with = "seven_digits_each")]
    pub prior_pose_sd: [f64; 3],
    #[serde(serialize_with = "seven_digits")]
    pub update_size: f64,
    /// FNV-1a of the bits of μ and Σ after the joint frame: equal natively and in wasm
    /// when the two platforms compute bit for bit the same.
    #[serde(serialize_with = "hex16")]
    pub checksum: u64,
}

/// One frame of four observations after a stretch of dead reckoning (so the pose is
/// uncertain and the linearization point matters), folded three ways.
pub fn folding(n: usize) -> Folding {
    let mut base = build_filter(n, UpdateMode::Joint);
    for _ in 0..20 {
        base.predict(CONTROL.0, CONTROL.1, CONTROL.2).expect("a valid control");
    }
    // Measurements a 1σ-ish distance from what the filter expects.
    let r = base.config().noise.sigma_r;
    let p = base.config().noise.sigma_phi;
    let slots = [0, n / 4, n / 2, 3 * n / 4];
    let frame: Vec<Feature> = slots
        .iter()
        .enumerate()
        .map(|(o, &s)| {
            let z = sighting(&base, s, 0);
            let sign = if o % 2 == 0 { 1.0 } else { -1.0 };
            Feature::known(z.range + sign * r, z.bearing - sign * p, z.id.expect("known"))
        })
        .collect();
    let prior = base.clone();
    let mut joint = base.clone();
    joint.observe(&frame).expect("a valid frame");
    let mut seq_cfg = base.config().clone();
    seq_cfg.update_mode = UpdateMode::Sequential;
    let mut seq = EkfSlam::from_state({
        let mut s = base.export_state();
        s.config = seq_cfg;
        s
    })
    .expect("the same state in sequential mode");
    seq.observe(&frame).expect("a valid frame");
    let mut fixed = base;
    fixed.fold_at_fixed_linearization(&frame).expect("a valid frame");
    let max_diff = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in joint.mean().iter().chain(joint.packed_covariance()) {
        for byte in v.to_bits().to_le_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    let sd = |i: usize| prior.covariance_entry(i, i).expect("a pose index").sqrt();
    Folding {
        landmarks: n,
        observations: frame.len(),
        relinearized_mean: max_diff(joint.mean(), seq.mean()),
        relinearized_cov: max_diff(joint.packed_covariance(), seq.packed_covariance()),
        fixed_mean: max_diff(joint.mean(), fixed.mean()),
        fixed_cov: max_diff(joint.packed_covariance(), fixed.packed_covariance()),
        prior_pose_sd: [sd(0), sd(1), sd(2)],
        update_size: max_diff(joint.mean(), prior.mean()),
        checksum: h,
    }
}

/// A time (or byte count) as the JSON file holds it: rounded to 7 significant digits
/// (a benchmark's noise is far above that), or `null` when not finite.
pub fn round7(v: f64) -> Option<f64> {
    if v.is_finite() {
        format!("{v:.6e}").parse::<f64>().ok()
    } else {
        None
    }
}

fn seven_digits<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    round7(*v).serialize(s)
}

fn seven_digits_each<S: Serializer>(v: &[f64; 3], s: S) -> Result<S::Ok, S::Error> {
    v.map(round7).serialize(s)
}

fn hex16<S: Serializer>(v: &u64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{v:016x}"))
}

/// A JSON object whose keys keep the order given (a quantity's sizes in increasing N,
/// the quantities in [`QUANTITIES`]' order); integer keys become strings.
pub struct Object<K, V>(pub Vec<(K, V)>);

impl<K: Serialize, V: Serialize> Serialize for Object<K, V> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

/// The platform's object of bench.json: `{ "<quantity>": { "<N>": ms }, "min": { … },
/// "peak_memory_bytes": { "<N>": bytes }, "sigma_bytes": { "<N>": bytes }, "folding":
/// { … } }`, then the entries of the quantities timed apart (`"association": { … }`,
/// `"covariance_check": { … }`, `"update_forms": { … }`).
#[derive(Serialize)]
struct Platform<'a> {
    /// The medians, one object per quantity.
    #[serde(flatten)]
    medians: Object<String, Object<usize, Option<f64>>>,
    /// The minima, under the quantities' own names.
    min: Object<String, Object<usize, Option<f64>>>,
    peak_memory_bytes: Object<usize, Option<f64>>,
    sigma_bytes: Object<usize, usize>,
    folding: &'a Folding,
    /// The quantities timed apart, by their keys: `association` ([`association_json`]),
    /// `covariance_check` ([`covariance_check_json`]), `update_forms`
    /// ([`update_forms_json`]), those the caller ran.
    #[serde(flatten)]
    apart: Object<&'a str, &'a serde_json::Value>,
}

#[derive(Serialize)]
struct AssociationJson {
    #[serde(flatten)]
    medians: Object<String, Object<usize, Option<f64>>>,
    min: Object<String, Object<usize, Option<f64>>>,
    jcbb_nodes: Object<String, Object<usize, u32>>,
}

/// The `association` entry of the platform's object, from the per-size results of
/// [`AssociationWorkload::measure`]: `{ "<method>_k<k>": { "<N>": ms }, …, "min": { … },
/// "jcbb_nodes": { "k<k>": { "<N>": nodes } } }`.
pub fn association_json(results: &[AssociationResult]) -> serde_json::Value {
    let names: Vec<String> = AssociationWorkload::quantities().into_iter().map(|q| q.0).collect();
    let per_size = |name: &str, min: bool| {
        Object(
            results
                .iter()
                .filter_map(|(n, (t, _))| {
                    t.iter().find(|(q, _, _)| q == name).map(|&(_, med, lo)| (*n, round7(if min { lo } else { med })))
                })
                .collect(),
        )
    };
    let ks: Vec<String> = ASSOCIATION_FEATURES.iter().map(|k| format!("k{k}")).collect();
    let json = AssociationJson {
        medians: Object(names.iter().map(|q| (q.clone(), per_size(q, false))).collect()),
        min: Object(names.iter().map(|q| (q.clone(), per_size(q, true))).collect()),
        jcbb_nodes: Object(
            ks.iter()
                .map(|k| {
                    let v = results
                        .iter()
                        .filter_map(|(n, (_, nodes))| nodes.iter().find(|(q, _)| q == k).map(|&(_, c)| (*n, c)))
                        .collect();
                    (k.clone(), Object(v))
                })
                .collect(),
        ),
    };
    // Numbers and maps with string or integer keys only: serialization cannot fail.
    serde_json::to_value(json).unwrap_or_default()
}

/// One size's results of [`Workload::measure`]: N and `(quantity, ms)` pairs.
pub type SizeResult = (usize, Vec<(String, f64)>);

/// The platform's JSON object (pretty-printed) from the per-size results of
/// [`Workload::measure`], the memory phase's `(N, peak bytes, Σ bytes)`, the folding
/// numbers and the entries of the quantities timed apart, `(key, entry)` (a new such
/// quantity is a function here, its entry's function and its key). The per-size
/// quantities are those of the results, in their order ([`QUANTITIES`], then the peers);
/// a quantity missing at some N is left out there.
pub fn platform_json(
    results: &[SizeResult],
    peak_memory: (usize, f64, usize),
    folding: &Folding,
    apart: &[(&str, serde_json::Value)],
) -> String {
    let mut names: Vec<&str> = Vec::new();
    for (_, r) in results {
        for (q, _) in r {
            if !q.ends_with(MIN_SUFFIX) && !names.contains(&q.as_str()) {
                names.push(q);
            }
        }
    }
    let per_size = |name: &str| {
        Object(
            results
                .iter()
                .filter_map(|(n, v)| v.iter().find(|(k, _)| k == name).map(|&(_, ms)| (*n, round7(ms))))
                .collect(),
        )
    };
    let (n, peak, sigma_bytes) = peak_memory;
    let platform = Platform {
        medians: Object(names.iter().map(|&q| (q.to_string(), per_size(q))).collect()),
        min: Object(names.iter().map(|&q| (q.to_string(), per_size(&format!("{q}{MIN_SUFFIX}")))).collect()),
        peak_memory_bytes: Object(vec![(n, round7(peak))]),
        sigma_bytes: Object(vec![(n, sigma_bytes)]),
        folding,
        apart: Object(apart.iter().map(|(k, v)| (*k, v)).collect()),
    };
    // Numbers, strings and maps with string or integer keys only: serialization cannot fail.
    serde_json::to_string_pretty(&platform).unwrap_or_default()
}
