//! The covariance invariant under hostile use: random configs and random sequences of
//! every mutating call (predict, observe with known and bare features, retire, the
//! diagonal ablation, clone, export/import, imports of corrupted snapshots), with about
//! 8 % of the numbers replaced by NaN, ±∞, ±10³⁰⁸, 5 × 10⁻³²⁴ or ±2⁵³. Asserted after
//! every call:
//! - nothing panics;
//! - a call that fails leaves the filter bit-identical (`==` and the exported snapshot)
//!   and its error has a message;
//! - after a call that succeeds — and for every snapshot the import accepts — Σ passes
//!   [`EkfSlam::check_covariance`] *and* an independent oracle: the eigenvalues of the
//!   correlation matrix (nalgebra's symmetric eigen-decomposition, nothing shared with
//!   the packed Cholesky), λ_min ≥ −τ, and rows without variance exactly zero.
//!
//! 100 random runs of 250 calls by default, the same ones on every machine (proptest's
//! deterministic generator); `FUZZ_CASES=2000 cargo test --release --test core_invariant`
//! runs more. A failure names its seed and call. The Node fuzz (`tests/node/fuzz.test.mjs`)
//! drives the npm package the same way.

mod common;

use core::f64::consts::PI;
use std::collections::BTreeMap;

use common::{gauss, uniform, Rng};
use ekf_slam::filter::models::motion;
use ekf_slam::filter::psd::TOLERANCE;
use ekf_slam::filter::{AssociationConfig, FilterState, Linearization, NoiseConfig, SensorConfig, UpdateMode};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Feature, SlamError};
use nalgebra::{DMatrix, Matrix3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config as PropConfig, RngAlgorithm, TestRng, TestRunner};

/// The numbers a hostile caller substitutes.
const ABSURD: [f64; 9] =
    [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308, -1e308, 5e-324, 9007199254740992.0, -9007199254740992.0, 0.0];

/// `plausible`, or in 8 % of the calls an absurd number.
fn num(rng: &mut Rng, plausible: f64) -> f64 {
    if rng.uniform() < 0.08 {
        ABSURD[(rng.next_u64() % ABSURD.len() as u64) as usize]
    } else {
        plausible
    }
}

/// [`num`] of an expression that itself draws from the same generator (drawn first).
macro_rules! absurd {
    ($rng:expr, $x:expr) => {{
        let x = $x;
        num($rng, x)
    }};
}

/// 10^U(lo, hi).
fn log_uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    10f64.powf(uniform(rng, lo, hi))
}

fn random_config(rng: &mut Rng) -> Config {
    let mut noise = NoiseConfig::default();
    for v in
        [&mut noise.along_track, &mut noise.cross_track, &mut noise.heading_per_metre, &mut noise.heading_per_radian]
    {
        let x = if rng.uniform() < 0.1 { 0.0 } else { log_uniform(rng, -4.0, 0.0) };
        *v = absurd!(rng, x);
    }
    noise.sigma_r = absurd!(rng, log_uniform(rng, -3.0, 0.0));
    noise.sigma_phi = absurd!(rng, log_uniform(rng, -3.5, -0.5));
    let max_range = absurd!(rng, uniform(rng, 1.0, 12.0));
    let mut ic = Matrix3::from_diagonal(&Vector3::new(
        log_uniform(rng, -6.0, 0.0),
        log_uniform(rng, -6.0, 0.0),
        log_uniform(rng, -8.0, -1.0),
    ));
    match rng.next_u64() % 5 {
        0 => ic = Matrix3::zeros(),
        1 => {
            let c = 0.9 * (ic[(0, 0)] * ic[(2, 2)]).sqrt();
            ic[(0, 2)] = c;
            ic[(2, 0)] = c;
        }
        _ => {}
    }
    ic[(2, 2)] = absurd!(rng, ic[(2, 2)]);
    Config {
        noise,
        sensor: SensorConfig { max_range, field_of_view: absurd!(rng, uniform(rng, 1.0, 2.0 * PI)) },
        association: AssociationConfig {
            gate_probability: absurd!(rng, uniform(rng, 0.9, 0.995)),
            use_log_det: rng.uniform() < 0.5,
            provisional: rng.uniform() < 0.7,
            promote_after: 1 + (rng.next_u64() % 4) as u32,
            candidate_window: 1 + (rng.next_u64() % 12) as u32,
            existence_miss: absurd!(rng, 0.4),
            ..AssociationConfig::default()
        },
        initial_pose: Vector3::new(absurd!(rng, uniform(rng, -2.0, 2.0)), 0.0, absurd!(rng, uniform(rng, -3.0, 3.0))),
        initial_covariance: ic,
        max_landmarks: 2 + (rng.next_u64() % 30) as usize,
        max_dt: absurd!(rng, 10.0),
        max_speed: absurd!(rng, 50.0),
        max_turn_rate: absurd!(rng, 50.0),
        linearization: [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant]
            [(rng.next_u64() % 3) as usize],
        update_mode: if rng.uniform() < 0.5 { UpdateMode::Joint } else { UpdateMode::Sequential },
        ..Config::default()
    }
}

/// The oracle: λ_min of the correlation matrix by eigen-decomposition, after checking that
/// every variance is ≥ 0 and every row without variance is zero. Panics with `context`.
fn oracle(f: &EkfSlam, context: &str) -> f64 {
    let n = f.dim();
    let p = f.packed_covariance();
    let at = |i: usize, j: usize| if i >= j { p[i * (i + 1) / 2 + j] } else { p[j * (j + 1) / 2 + i] };
    assert!(p.iter().all(|v| v.is_finite()), "{context}: Σ is not finite");
    let d: Vec<f64> = (0..n).map(|i| at(i, i)).collect();
    assert!(d.iter().all(|&v| v >= 0.0), "{context}: a negative variance: {d:?}");
    for (i, _) in d.iter().enumerate().filter(|(_, &v)| v == 0.0) {
        assert!((0..n).all(|j| at(i, j) == 0.0), "{context}: row {i} has no variance but covaries");
    }
    let live: Vec<usize> = (0..n).filter(|&i| d[i] > 0.0).collect();
    if live.is_empty() {
        return 1.0;
    }
    let r = DMatrix::from_fn(live.len(), live.len(), |a, b| {
        let (i, j) = (live[a], live[b]);
        if i == j {
            1.0
        } else {
            at(i, j) / (d[i].sqrt() * d[j].sqrt())
        }
    });
    let min = r.symmetric_eigenvalues().min();
    assert!(min >= -TOLERANCE, "{context}: λ_min(R) = {min:e} < −τ");
    min
}

/// Both checks of the invariant.
fn assert_invariant(f: &EkfSlam, context: &str) -> f64 {
    if let Err(d) = f.check_covariance() {
        panic!("{context}: check_covariance refused the filter's own Σ: {d}");
    }
    oracle(f, context)
}

/// One way of corrupting an exported snapshot (as JSON), or `None` for truncated text.
fn corrupt(rng: &mut Rng, state: &FilterState) -> Option<serde_json::Value> {
    let mut v = serde_json::to_value(state).unwrap();
    let obj = v.as_object_mut().unwrap();
    let keys: Vec<String> = obj.keys().cloned().collect();
    let key = keys[(rng.next_u64() % keys.len() as u64) as usize].clone();
    let choice = rng.next_u64() % 6;
    // Arrays of numbers anywhere below `key`: the one to damage.
    fn arrays<'a>(v: &'a mut serde_json::Value, out: &mut Vec<&'a mut Vec<serde_json::Value>>) {
        match v {
            serde_json::Value::Array(a) => {
                if a.iter().all(|x| x.is_number()) {
                    out.push(a);
                } else {
                    for x in a.iter_mut() {
                        arrays(x, out);
                    }
                }
            }
            serde_json::Value::Object(o) => o.values_mut().for_each(|x| arrays(x, out)),
            _ => {}
        }
    }
    match choice {
        0 => return None,
        1 => {
            obj.remove(&key);
        }
        _ => {
            let mut found = Vec::new();
            arrays(obj.get_mut(&key).unwrap(), &mut found);
            if found.is_empty() {
                // A scalar field: replace it by something else.
                let x = uniform(rng, -1e6, 1e6);
                obj.insert(key, serde_json::json!(if rng.uniform() < 0.5 { x } else { x.round() }));
            } else {
                let len = found.len() as u64;
                let a = &mut found[(rng.next_u64() % len) as usize];
                match choice {
                    2 if !a.is_empty() => {
                        let i = (rng.next_u64() % a.len() as u64) as usize;
                        let old = a[i].as_f64().unwrap_or(0.0);
                        let new = match rng.next_u64() % 4 {
                            0 => -old - 1e-3,
                            1 => old * (1.0 + uniform(rng, -0.5, 0.5)),
                            2 => old + uniform(rng, -1.0, 1.0),
                            _ => uniform(rng, -1e3, 1e3),
                        };
                        a[i] = serde_json::json!(new);
                    }
                    3 if !a.is_empty() => {
                        let keep = (rng.next_u64() % a.len() as u64) as usize;
                        a.truncate(keep);
                    }
                    _ => {
                        let copy = a.clone();
                        a.extend(copy);
                    }
                }
            }
        }
    }
    Some(v)
}

#[derive(Default)]
struct Counts {
    calls: BTreeMap<&'static str, usize>,
    refused: BTreeMap<&'static str, usize>,
    corrupt_accepted: usize,
    /// The smallest λ_min(R) after a call, in runs that never carried on from a corrupted
    /// snapshot, and in runs that did.
    worst: f64,
    worst_adopted: f64,
    adopted: bool,
}

impl Counts {
    fn call(&mut self, kind: &'static str, ok: bool) {
        *self.calls.entry(kind).or_default() += 1;
        if !ok {
            *self.refused.entry(kind).or_default() += 1;
        }
    }
}

/// Runs a fallible mutating call on `f`: on error, `f` must be exactly as before and the
/// message non-empty; on success, the invariant must hold.
fn mutate<T>(
    f: &mut EkfSlam,
    counts: &mut Counts,
    kind: &'static str,
    context: &str,
    call: impl FnOnce(&mut EkfSlam) -> Result<T, SlamError>,
) -> Option<T> {
    let before = f.clone();
    let snapshot = f.export_state();
    match call(f) {
        Ok(v) => {
            counts.call(kind, true);
            let l = assert_invariant(f, &format!("{context}: after {kind}"));
            if counts.adopted {
                counts.worst_adopted = counts.worst_adopted.min(l);
            } else {
                counts.worst = counts.worst.min(l);
            }
            Some(v)
        }
        Err(e) => {
            counts.call(kind, false);
            assert!(!e.to_string().is_empty(), "{context}: {kind} failed without a message");
            assert!(*f == before, "{context}: a refused {kind} ({e}) changed the filter");
            assert_eq!(f.export_state(), snapshot, "{context}: a refused {kind} changed the snapshot");
            None
        }
    }
}

fn run(seed: u64, calls: usize, counts: &mut Counts) {
    counts.adopted = false;
    let mut rng = Rng::new(seed);
    let mut config = random_config(&mut rng);
    let mut f = loop {
        match EkfSlam::new(config.clone()) {
            Ok(f) => {
                counts.call("new", true);
                break f;
            }
            Err(e) => {
                counts.call("new", false);
                assert!(!e.to_string().is_empty());
                config = if rng.uniform() < 0.5 { random_config(&mut rng) } else { Config::default() };
            }
        }
    };
    assert_invariant(&f, &format!("seed {seed}: a new filter"));
    let beacons: Vec<(f64, f64)> =
        (0..12).map(|_| (uniform(&mut rng, -6.0, 6.0), uniform(&mut rng, -6.0, 6.0))).collect();
    let mut truth = Vector3::new(0.0, 0.0, 0.0);
    for step in 0..calls {
        let context = format!("seed {seed} call {step}");

        let roll = rng.uniform();
        if roll < 0.33 {
            // Mostly the chapter's kind of step; sometimes the largest the limits allow.
            let wild = rng.uniform() < 0.1;
            let dt = absurd!(&mut rng, if wild { uniform(&mut rng, 0.1, 10.0) } else { uniform(&mut rng, 1e-3, 0.3) });
            let v = absurd!(&mut rng, if wild { uniform(&mut rng, -50.0, 50.0) } else { uniform(&mut rng, -0.3, 1.2) });
            let omega =
                absurd!(&mut rng, if wild { uniform(&mut rng, -50.0, 50.0) } else { uniform(&mut rng, -1.5, 1.5) });
            if mutate(&mut f, counts, "predict", &context, |g| g.predict(v, omega, dt)).is_some() {
                truth = motion(&truth, v, omega, dt);
                if !truth.iter().all(|x| x.is_finite()) || truth.fixed_rows::<2>(0).norm() > 20.0 {
                    truth = Vector3::zeros();
                }
            }
        } else if roll < 0.75 {
            let bare = roll >= 0.55;
            let mut features = Vec::new();
            for (id, b) in beacons.iter().enumerate() {
                let (dx, dy) = (b.0 - truth[0], b.1 - truth[1]);
                let r = (dx * dx + dy * dy).sqrt();
                if r > 8.0 || rng.uniform() < 0.3 {
                    continue;
                }
                let range = (r + 0.05 * gauss(&mut rng)).max(0.01);
                let bearing = wrap_angle(dy.atan2(dx) - truth[2] + 0.03 * gauss(&mut rng));
                let id = if rng.uniform() < 0.05 { (rng.next_u64() % 100) as u32 } else { id as u32 };
                features.push(if bare { Feature::bare(range, bearing) } else { Feature::known(range, bearing, id) });
            }
            if rng.uniform() < 0.3 {
                features.push(Feature::bare(uniform(&mut rng, 0.1, 6.0), uniform(&mut rng, -PI, PI)));
            }
            // The frame is one argument: in 8 % of the calls one of its numbers is absurd.
            if !features.is_empty() && rng.uniform() < 0.08 {
                let k = (rng.next_u64() % features.len() as u64) as usize;
                let x = ABSURD[(rng.next_u64() % ABSURD.len() as u64) as usize];
                if rng.uniform() < 0.5 {
                    features[k].range = x;
                } else {
                    features[k].bearing = x;
                }
            }
            let kind = if bare { "observe (bare)" } else { "observe (known)" };
            mutate(&mut f, counts, kind, &context, |g| g.observe(&features));
        } else if roll < 0.79 {
            let id = if f.landmark_count() > 0 && rng.uniform() < 0.8 {
                f.landmark_ids()[(rng.next_u64() % f.landmark_count() as u64) as usize]
            } else {
                (rng.next_u64() % 1000) as u32
            };
            mutate(&mut f, counts, "retireLandmark", &context, |g| g.retire_landmark(id));
        } else if roll < 0.80 {
            mutate(&mut f, counts, "cutCorrelations", &context, |g| {
                g.cut_correlations();
                Ok(())
            });
        } else if roll < 0.88 {
            // Reads never change anything, whatever they are given.
            let before = f.clone();
            let j = if rng.uniform() < 0.8 && f.landmark_count() > 0 {
                (rng.next_u64() % f.landmark_count() as u64) as usize
            } else {
                (rng.next_u64() % 1000) as usize
            };
            let z = nalgebra::Vector2::new(absurd!(&mut rng, uniform(&mut rng, 0.1, 5.0)), absurd!(&mut rng, 0.3));
            let results = [
                f.innovation(j, &z).is_ok(),
                f.nees(&Vector3::new(absurd!(&mut rng, 0.1), 0.0, absurd!(&mut rng, 0.2))).is_ok(),
                f.landmark_mean(j).is_ok(),
                f.landmark_covariance(j).is_ok(),
                f.pose_landmark_covariance(j).is_ok(),
                f.existence(j).is_ok(),
            ];
            let _ = (f.covariance(), f.correlation(), f.pose_covariance(), f.expected_in_view(j));
            counts.call("reads", results.iter().all(|&ok| ok));
            assert!(f == before, "{context}: a read changed the filter");
        } else if roll < 0.90 {
            let g = f.clone();
            counts.call("clone", true);
            assert!(g == f);
            assert_invariant(&g, &format!("{context}: a clone"));
        } else if roll < 0.94 {
            let json = serde_json::to_string(&f.export_state()).unwrap();
            let back: FilterState = serde_json::from_str(&json).unwrap();
            match EkfSlam::from_state(back) {
                Ok(g) => {
                    counts.call("exportState/importState", true);
                    assert!(g == f, "{context}: the round trip changed the filter");
                }
                Err(e) => panic!("{context}: the filter's own snapshot was refused: {e}"),
            }
        } else {
            let state = f.export_state();
            let corrupted = corrupt(&mut rng, &state);
            let parsed = match corrupted {
                None => {
                    let json = serde_json::to_string(&state).unwrap();
                    let cut = (rng.next_u64() % json.len() as u64) as usize;
                    serde_json::from_str::<FilterState>(&json[..cut]).map_err(|e| e.to_string())
                }
                Some(v) => serde_json::from_value::<FilterState>(v).map_err(|e| e.to_string()),
            };
            let result = parsed.and_then(|s| EkfSlam::from_state(s).map_err(|e| e.to_string()));
            match result {
                Ok(g) => {
                    counts.call("importState (corrupted)", true);
                    counts.corrupt_accepted += 1;
                    assert_invariant(&g, &format!("{context}: an accepted corrupted snapshot"));
                    // A changed number can make a valid state: carry on with it sometimes.
                    if rng.uniform() < 0.3 {
                        f = g;
                        counts.adopted = true;
                    }
                }
                Err(msg) => {
                    counts.call("importState (corrupted)", false);
                    assert!(!msg.is_empty());
                }
            }
        }
    }
}

#[test]
fn sigma_stays_a_covariance_under_hostile_calls() {
    use std::cell::RefCell;
    let counts = RefCell::new(Counts { worst: f64::INFINITY, worst_adopted: f64::INFINITY, ..Counts::default() });
    let mut runner = TestRunner::new_with_rng(
        PropConfig {
            cases: std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(100),
            failure_persistence: None,
            ..PropConfig::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    runner
        .run(&any::<u64>(), |seed| {
            run(seed, 250, &mut counts.borrow_mut());
            Ok(())
        })
        .unwrap();
    let c = counts.into_inner();
    let total: usize = c.calls.values().sum();
    let refused: usize = c.refused.values().sum();
    eprintln!(
        "{total} calls, {refused} refused; worst λ_min(R) {:e} (runs that carried on from an accepted corrupted snapshot: {:e})",
        c.worst, c.worst_adopted
    );
    for (k, n) in &c.calls {
        eprintln!("  {k}: {n} calls, {} refused", c.refused.get(k).copied().unwrap_or(0));
    }
    eprintln!("  corrupted snapshots accepted (each passed both checks): {}", c.corrupt_accepted);
    // The fuzz exercised what it claims: every kind of call, successes and refusals.
    assert!(total >= 20_000, "only {total} calls");
    for kind in ["predict", "observe (known)", "observe (bare)", "retireLandmark", "importState (corrupted)"] {
        assert!(c.calls[kind] > 100, "{kind}: only {} calls", c.calls[kind]);
        assert!(c.refused.get(kind).copied().unwrap_or(0) > 0, "{kind}: nothing was refused");
        assert!(c.refused[kind] < c.calls[kind], "{kind}: everything was refused");
    }
}

/// The mechanism the guard exists for, reproduced: with the turn-rate limit lifted,
/// `predict(0.126, 1e9, 0.094)` (10⁸ rad of turning in 94 ms) makes the heading variance
/// about 10¹², and a few ordinary frames later the textbook form Σ − K(ΣHᵀ)ᵀ has lost
/// positive semi-definiteness, while the filter's own choice keeps the invariant on the
/// same inputs (and the Joseph form alone keeps it too). With the default limits the
/// control is refused, naming ω and the limit.
#[test]
fn an_ill_conditioned_sigma_breaks_the_short_form_but_not_the_filter() {
    use ekf_slam::filter::CorrectionPolicy;
    let beacons = [(2.0, 1.0), (-1.5, 2.5), (3.0, -2.0), (0.5, -3.0), (-3.0, -1.0), (4.0, 2.5), (-2.0, 4.0)];
    let base = Config {
        sensor: SensorConfig { max_range: 10.47, ..SensorConfig::default() },
        update_mode: UpdateMode::Joint,
        ..Config::default()
    };
    let refused = EkfSlam::new(base.clone()).unwrap().predict(0.126, 1e9, 0.094).unwrap_err().to_string();
    assert!(refused.contains("ω = 1000000000 rad/s") && refused.contains("max_turn_rate = 50 rad/s"), "{refused}");
    let run = |policy: CorrectionPolicy| {
        let mut f = EkfSlam::new(Config { max_turn_rate: f64::MAX, ..base.clone() }).unwrap();
        f.set_correction_policy(policy);
        let mut rng = Rng::new(7);
        let mut worst = f64::INFINITY;
        for step in 0..40 {
            f.predict(0.126, if step == 5 { 1e9 } else { 0.3 }, 0.094).unwrap();
            let p = f.pose();
            let frame: Vec<Feature> = beacons
                .iter()
                .enumerate()
                .map(|(id, b)| {
                    let (dx, dy) = (b.0 - p[0], b.1 - p[1]);
                    let r = (dx * dx + dy * dy).sqrt() + 0.02 * gauss(&mut rng);
                    Feature::known(r, wrap_angle(dy.atan2(dx) - p[2] + 0.01 * gauss(&mut rng)), id as u32)
                })
                .collect();
            // A broken Σ can make S indefinite, and the frame is then refused.
            if let Err(e) = f.observe(&frame) {
                assert!(policy == CorrectionPolicy::Short, "{policy:?}: {e}");
            }
            worst = worst.min(match f.check_covariance() {
                Ok(()) => oracle(&f, "after a frame"),
                Err(_) => -1.0,
            });
        }
        worst
    };
    let short = run(CorrectionPolicy::Short);
    let joseph = run(CorrectionPolicy::Joseph);
    let guarded = run(CorrectionPolicy::Guarded);
    assert!(
        short < -TOLERANCE,
        "the short form kept Σ PSD here (λ_min {short:e}): the scenario no longer shows the failure"
    );
    assert!(joseph >= -TOLERANCE, "the Joseph form lost PSD: λ_min {joseph:e}");
    assert!(guarded >= -TOLERANCE, "the filter lost PSD: λ_min {guarded:e}");
}

/// The margin the chapter's own runs keep: every lab, in every linearization, leaves Σ's
/// correlation matrix positive definite with λ_min far above 0, so the tolerance τ sits
/// orders of magnitude away from what honest use produces.
#[test]
fn the_labs_keep_sigma_far_inside_the_tolerance() {
    use ekf_slam::labs::{LoopConfig, LoopLab, NeesConfig, NeesLab, PoisonedConfig, PoisonedWeb};
    let mut worst = f64::INFINITY;
    for diagonal_only in [false, true] {
        let mut lab = LoopLab::new(LoopConfig { seed: 7, diagonal_only, ..LoopConfig::default() }).unwrap();
        for _ in 0..20 {
            lab.step(50);
            assert_invariant(lab.filter(), "the loop lab");
            worst = worst.min(oracle(lab.filter(), "the loop lab"));
        }
    }
    let mut web = PoisonedWeb::new(PoisonedConfig { seed: 11, ..PoisonedConfig::default() }).unwrap();
    for _ in 0..12 {
        web.step(50);
        assert_invariant(web.filter(), "the poisoned web");
        worst = worst.min(oracle(web.filter(), "the poisoned web"));
    }
    for linearization in [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant] {
        let mut lab = NeesLab::new(NeesConfig { runs: 3, linearization, ..NeesConfig::default() }).unwrap();
        while !lab.is_done() {
            lab.step(100);
            for r in 0..3 {
                let f = lab.run_filter(r).unwrap();
                assert_invariant(f, "the NEES lab");
                worst = worst.min(oracle(f, "the NEES lab"));
            }
        }
    }
    eprintln!("the labs' smallest λ_min(R): {worst:e}");
    // Measured: 1.6 × 10⁻⁴. Positive definite, not merely within τ.
    assert!(worst > 1e-6, "λ_min(R) = {worst:e}: a lab's Σ is (nearly) singular");
}
