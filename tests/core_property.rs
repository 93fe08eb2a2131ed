//! Σ stays positive semi-definite (smallest eigenvalue ≥ −1e-9 · trace) through 10,000
//! random predict / observe / retire steps, and every observation frame only removes
//! information (Σ⁻ − Σ⁺ ⪰ 0 on what both share); a refused frame leaves the filter as it was.

mod common;

use common::{assert_frame_removed_information, bits, gauss, min_eigenvalue, uniform, Rng, PSD_TOLERANCE};

use core::f64::consts::PI;

use ekf_slam::filter::models::{expected_measurement, motion};
use ekf_slam::filter::{AssociationConfig, SensorConfig, UpdateMode};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Feature, SlamError};
use nalgebra::{Matrix3, Vector2, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config as PropConfig, RngAlgorithm, TestRng, TestRunner};

/// Checks Σ's invariants after a step and returns its smallest eigenvalue relative to the trace.
fn check(f: &EkfSlam, step: usize) -> f64 {
    let s = f.covariance();
    assert!(s.iter().all(|v| v.is_finite()), "step {step}: Σ is not finite");
    let trace = s.trace();
    let min = min_eigenvalue(&s);
    if trace == 0.0 {
        // Only the zero prior before anything happened: Σ = 0 is PSD.
        assert_eq!(min, 0.0);
        return 0.0;
    }
    assert!(min >= -PSD_TOLERANCE * trace, "step {step}: smallest eigenvalue {min:e}, trace {trace:e}");
    assert_eq!(s.nrows(), 3 + 2 * f.landmark_count());
    assert!(f.pose()[2] > -PI && f.pose()[2] <= PI);
    min / trace
}

struct Case {
    seed: u64,
    steps: usize,
    joint: bool,
    use_log_det: bool,
    provisional: bool,
    zero_prior: bool,
}

/// One random run. Every step is a prediction with a random control, or a frame of
/// noisy sightings (a random mix of known ids and bare features, plus clutter and the
/// occasional gross outlier), or — rarely — a retirement or the diagonal ablation.
fn run(case: &Case) -> Stats {
    let mut rng = Rng::new(case.seed);
    let beacons: Vec<Vector2<f64>> =
        (0..10).map(|_| Vector2::new(uniform(&mut rng, -6.0, 6.0), uniform(&mut rng, -6.0, 6.0))).collect();
    let config = Config {
        sensor: SensorConfig { max_range: 4.0, field_of_view: uniform(&mut rng, 1.5, 2.0 * PI) },
        association: AssociationConfig {
            use_log_det: case.use_log_det,
            provisional: case.provisional,
            ..AssociationConfig::default()
        },
        update_mode: if case.joint { UpdateMode::Joint } else { UpdateMode::Sequential },
        initial_covariance: if case.zero_prior {
            Matrix3::zeros()
        } else {
            Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 1e-10))
        },
        max_landmarks: 40,
        ..Config::default()
    };
    let mut f = EkfSlam::new(config.clone()).unwrap();
    let mut truth: Vector3<f64> = Vector3::zeros();
    let mut stats = Stats { worst: f64::INFINITY, max_landmarks: 0, updates: 0, frames_checked: 0, refused: 0 };
    for step in 0..case.steps {
        let roll = uniform(&mut rng, 0.0, 1.0);
        if roll < 0.45 {
            let dt = uniform(&mut rng, 1e-3, 0.5);
            let v = uniform(&mut rng, -0.2, 1.2);
            // Steer back towards the beacons when far out; sometimes turn hard or not at all.
            let home = wrap_angle(f64::atan2(-truth[1], -truth[0]) - truth[2]);
            let omega = match (truth.fixed_rows::<2>(0).norm() > 6.0, uniform(&mut rng, 0.0, 1.0)) {
                (true, _) => home.signum() * 1.0,
                (false, u) if u < 0.1 => 0.0,
                (false, u) if u < 0.2 => uniform(&mut rng, -1e-4, 1e-4),
                _ => uniform(&mut rng, -2.0, 2.0),
            };
            truth = motion(&truth, v * (1.0 + 0.02 * gauss(&mut rng)), omega + 0.02 * gauss(&mut rng), dt);
            f.predict(v, omega, dt).unwrap();
        } else if roll < 0.97 {
            let mut features = Vec::new();
            for (id, b) in beacons.iter().enumerate() {
                let em = expected_measurement(&truth, b).unwrap();
                if em.z_hat[0] > config.sensor.max_range
                    || em.z_hat[1].abs() > 0.5 * config.sensor.field_of_view
                    || uniform(&mut rng, 0.0, 1.0) < 0.2
                {
                    continue;
                }
                let outlier = uniform(&mut rng, 0.0, 1.0) < 0.02;
                let k = if outlier { 10.0 } else { 1.0 };
                let r = (em.z_hat[0] + k * 0.1 * gauss(&mut rng)).max(0.05);
                let phi = wrap_angle(em.z_hat[1] + k * 0.05 * gauss(&mut rng));
                features.push(if uniform(&mut rng, 0.0, 1.0) < 0.5 {
                    Feature::known(r, phi, id as u32)
                } else {
                    Feature::bare(r, phi)
                });
            }
            if uniform(&mut rng, 0.0, 1.0) < 0.3 {
                features.push(Feature::bare(uniform(&mut rng, 0.2, 4.0), uniform(&mut rng, -PI, PI)));
            }
            let before = f.clone();
            match f.observe(&features) {
                Ok(events) => {
                    let matched = events.iter().filter(|e| matches!(e, ekf_slam::Event::Matched { .. })).count();
                    stats.updates += matched;
                    assert_frame_removed_information(&before, &f, &format!("seed {} step {step}", case.seed));
                    if matched > 0 {
                        stats.frames_checked += 1;
                    }
                }
                // A known id whose bare twin was born under an automatic id may sit right
                // next to it; the filter may refuse a frame, but then it must be unchanged.
                Err(SlamError::CapacityExceeded { .. }) | Err(SlamError::NotPositiveDefinite { .. }) => {
                    assert_eq!(bits(f.mean()), bits(before.mean()), "step {step}: a refused frame moved μ");
                    assert_eq!(
                        bits(f.packed_covariance()),
                        bits(before.packed_covariance()),
                        "step {step}: a refused frame moved Σ"
                    );
                    stats.refused += 1;
                }
                Err(e) => panic!("step {step}: {e}"),
            }
        } else if roll < 0.99 {
            if f.landmark_count() > 0 {
                let j = (rng.next_u64() % f.landmark_count() as u64) as usize;
                let id = f.landmark_ids()[j];
                f.retire_landmark(id).unwrap();
            }
        } else if uniform(&mut rng, 0.0, 1.0) < 0.3 {
            f.cut_correlations();
        }
        stats.worst = stats.worst.min(check(&f, step));
        stats.max_landmarks = stats.max_landmarks.max(f.landmark_count());
    }
    // The run was not trivial: a map grew and was updated many times.
    assert!(stats.max_landmarks >= 5, "only {} landmarks", stats.max_landmarks);
    assert!(stats.updates >= case.steps / 4, "only {} updates", stats.updates);
    stats
}

struct Stats {
    /// The smallest (eigenvalue / trace) seen.
    worst: f64,
    max_landmarks: usize,
    /// Matched features, over all frames.
    updates: usize,
    /// Frames with at least one update whose information check passed.
    frames_checked: usize,
    /// Frames the filter refused (and left unchanged).
    refused: usize,
}

#[test]
fn sigma_stays_psd_and_frames_only_remove_information_through_ten_thousand_random_steps() {
    use std::cell::RefCell;
    let runs = RefCell::new(Vec::new());
    // A deterministic generator: the same eight cases on every run and every machine.
    let mut runner = TestRunner::new_with_rng(
        PropConfig { cases: 8, failure_persistence: None, ..PropConfig::default() },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let strategy = (any::<u64>(), any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>());
    let steps = 1250;
    runner
        .run(&strategy, |(seed, joint, use_log_det, provisional, zero_prior)| {
            let w = run(&Case { seed, steps, joint, use_log_det, provisional, zero_prior });
            eprintln!(
                "seed {seed}: {} landmarks at most, {} updates in {} checked frames, {} refused, worst λ_min/trace {:e}",
                w.max_landmarks, w.updates, w.frames_checked, w.refused, w.worst
            );
            runs.borrow_mut().push((seed, joint, w));
            Ok(())
        })
        .unwrap();
    let runs = runs.into_inner();
    // Eight different random runs happened, in both update modes…
    let mut seeds: Vec<u64> = runs.iter().map(|r| r.0).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), 8, "{} distinct seeds ran", seeds.len());
    assert!(runs.iter().any(|r| r.1) && runs.iter().any(|r| !r.1), "both update modes ran");
    // …and the information check really ran on updates: 52 % of the rolls are frames, and
    // most frames see a beacon of a map already built, so fewer than 3,000 of the 10,000
    // steps would mean the runs stopped exercising the update.
    let frames: usize = runs.iter().map(|r| r.2.frames_checked).sum();
    let worst = runs.iter().map(|r| r.2.worst).fold(f64::INFINITY, f64::min);
    assert!(frames >= 3_000, "only {frames} frames with updates were checked");
    eprintln!("{frames} frames checked, worst smallest eigenvalue / trace = {worst:e}");
}

/// The same with fixed seeds and every mode, so a regression reproduces by name.
#[test]
fn fixed_seeds_in_every_mode() {
    for (k, (joint, use_log_det, provisional, zero_prior)) in
        [(false, true, true, false), (true, true, true, false), (false, false, false, true), (true, false, false, true)]
            .into_iter()
            .enumerate()
    {
        run(&Case { seed: 1000 + k as u64, steps: 1000, joint, use_log_det, provisional, zero_prior });
    }
}
