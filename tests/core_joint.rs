//! `UpdateMode::Joint`: one stacked update per frame. It is the textbook stacked EKF
//! update to rounding, and over a run it gives the same map as the sequential fold.

mod common;

use common::{assert_frame_removed_information, bits, gauss, imported, min_eigenvalue, Rng, PSD_TOLERANCE};

use core::f64::consts::PI;

use ekf_slam::filter::models::{expected_measurement, motion};
use ekf_slam::filter::{landmark_index, SensorConfig, UpdateMode};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Event, Feature};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};

fn config(mode: UpdateMode) -> Config {
    Config { update_mode: mode, sensor: SensorConfig { max_range: 5.0, field_of_view: 2.0 * PI }, ..Config::default() }
}

fn known_filter(mode: UpdateMode) -> EkfSlam {
    let mut f = EkfSlam::new(config(mode)).unwrap();
    for (id, (r, b)) in [(0u32, (1.5, 0.3)), (1, (2.0, -0.9)), (2, (2.5, 2.0)), (3, (1.2, -2.7))] {
        f.observe(&[Feature::known(r, b, id)]).unwrap();
    }
    f.predict(0.5, 0.2, 0.5).unwrap();
    f
}

#[test]
fn a_joint_frame_is_the_stacked_textbook_update() {
    let f = known_filter(UpdateMode::Joint);
    let frame = [Feature::known(1.4, 0.2, 0), Feature::known(2.1, -1.0, 1), Feature::known(1.3, -2.9, 3)];
    let (n, m) = (f.dim(), 2 * frame.len());
    let mu = DVector::from_column_slice(f.mean());
    let sigma = f.covariance();
    // Stack H (2k × n) and ν at the prior, exactly as the chapter writes it.
    let mut h = DMatrix::zeros(m, n);
    let mut nu = DVector::zeros(m);
    for (a, z) in frame.iter().enumerate() {
        let j = f.index_of(z.id.unwrap()).unwrap();
        let l = landmark_index(j);
        let em = expected_measurement(&f.pose(), &f.landmark_mean(j).unwrap()).unwrap();
        for (c, col) in [0, 1, 2, l, l + 1].into_iter().enumerate() {
            h[(2 * a, col)] = em.jacobian[(0, c)];
            h[(2 * a + 1, col)] = em.jacobian[(1, c)];
        }
        nu[2 * a] = z.range - em.z_hat[0];
        nu[2 * a + 1] = wrap_angle(z.bearing - em.z_hat[1]);
    }
    let q = f.config().noise.measurement_covariance();
    let mut s = &h * &sigma * h.transpose();
    for a in 0..frame.len() {
        for r in 0..2 {
            for c in 0..2 {
                s[(2 * a + r, 2 * a + c)] += q[(r, c)];
            }
        }
    }
    let k = &sigma * h.transpose() * s.clone().try_inverse().unwrap();
    let mut mu_expect = &mu + &k * &nu;
    mu_expect[2] = wrap_angle(mu_expect[2]);
    let sigma_expect = &sigma - &k * &h * &sigma;

    let mut g = f.clone();
    let events = g.observe(&frame).unwrap();
    assert!(events.iter().all(|e| matches!(e, Event::Matched { .. })), "{events:?}");
    let dmu = (DVector::from_column_slice(g.mean()) - &mu_expect).abs().max();
    let scale = (&mu_expect - &mu).abs().max();
    assert!(dmu < 1e-9 * scale, "Δμ off by {dmu:e} of {scale:e}");
    let ds = (g.covariance() - &sigma_expect).abs().max();
    let scale = (&sigma_expect - &sigma).abs().max();
    assert!(ds < 1e-9 * scale, "ΔΣ off by {ds:e} of {scale:e}");
    // One pass over Σ for the whole frame: (3+2N)² entries, not k times that.
    assert_eq!(g.entries_touched() - f.entries_touched(), (n * n) as u64);

    // The sequential fold of the same frame re-linearizes between observations, so it
    // differs from the joint update — but only to second order in the corrections.
    let mut seq = known_filter(UpdateMode::Sequential);
    assert!(seq == f.clone().with_mode_for_test(UpdateMode::Sequential));
    seq.observe(&frame).unwrap();
    let d = (DVector::from_column_slice(seq.mean()) - DVector::from_column_slice(g.mean())).abs().max();
    assert!(d > 0.0 && d < 0.1 * (&mu_expect - &mu).abs().max(), "sequential vs joint: {d:e}");
}

/// Test-only helper: the same filter with another update mode (via the exact snapshot).
trait WithMode {
    fn with_mode_for_test(self, mode: UpdateMode) -> EkfSlam;
}
impl WithMode for EkfSlam {
    fn with_mode_for_test(self, mode: UpdateMode) -> EkfSlam {
        let mut s = self.export_state();
        s.config.update_mode = mode;
        EkfSlam::from_state(s).unwrap()
    }
}

#[test]
fn joint_handles_births_repeats_and_bare_features_in_one_frame() {
    let mut f = known_filter(UpdateMode::Joint);
    let before = f.landmark_count();
    let frame = [
        Feature::known(1.4, 0.2, 0),
        Feature::known(1.41, 0.21, 0), // a second sighting of 0: folded in after the joint update
        Feature::known(3.0, 1.0, 9),   // a new id: born
        Feature::known(3.0, 1.0, 9),   // …and then updated
        Feature::bare(2.1, -1.0),      // associates to landmark 1
        Feature::bare(4.0, -0.2),      // nothing there: a candidate
    ];
    let events = f.observe(&frame).unwrap();
    assert!(matches!(events[0], Event::Matched { landmark: 0, .. }), "{events:?}");
    assert!(matches!(events[1], Event::Matched { landmark: 0, .. }), "{events:?}");
    assert_eq!(events[2], Event::Born { landmark: 9 });
    assert!(matches!(events[3], Event::Matched { landmark: 9, .. }), "{events:?}");
    assert!(matches!(events[4], Event::Matched { landmark: 1, .. }), "{events:?}");
    assert!(matches!(events[5], Event::Candidate { .. }), "{events:?}");
    assert_eq!(f.landmark_count(), before + 1);
    let s = f.covariance();
    assert!(min_eigenvalue(&s) >= -PSD_TOLERANCE * s.trace());
}

/// One scripted run with unknown correspondences, folded both ways: the same landmarks
/// are born, in the same order, and end up in nearly the same places.
#[test]
fn joint_and_sequential_build_the_same_map() {
    let beacons: Vec<Vector2<f64>> = (0..8)
        .map(|k| {
            let a = k as f64 * 2.0 * PI / 8.0 + 0.2;
            Vector2::new(3.0 * a.cos(), 2.0 + 3.0 * a.sin())
        })
        .collect();
    let mut seq = EkfSlam::new(config(UpdateMode::Sequential)).unwrap();
    let mut joint = EkfSlam::new(config(UpdateMode::Joint)).unwrap();
    let mut rng = Rng::new(21);
    let mut truth: Vector3<f64> = Vector3::zeros();
    let (v, omega, dt) = (0.4, 0.2, 0.2);
    let mut worst_pose: f64 = 0.0;
    let mut same = 0;
    let steps = 400;
    for step in 0..steps {
        if step > 0 {
            truth = motion(&truth, v * (1.0 + 0.02 * gauss(&mut rng)), omega + 0.01 * gauss(&mut rng), dt);
            seq.predict(v, omega, dt).unwrap();
            joint.predict(v, omega, dt).unwrap();
        }
        let frame: Vec<Feature> = beacons
            .iter()
            .filter_map(|b| {
                let em = expected_measurement(&truth, b).unwrap();
                (em.z_hat[0] < 5.0).then(|| {
                    Feature::bare(em.z_hat[0] + 0.1 * gauss(&mut rng), wrap_angle(em.z_hat[1] + 0.05 * gauss(&mut rng)))
                })
            })
            .collect();
        let (seq_before, joint_before) = (seq.clone(), joint.clone());
        let a = seq.observe(&frame).unwrap();
        let b = joint.observe(&frame).unwrap();
        assert_frame_removed_information(&seq_before, &seq, &format!("sequential, step {step}"));
        assert_frame_removed_information(&joint_before, &joint, &format!("joint, step {step}"));
        let kinds = |e: &[Event]| {
            e.iter()
                .map(|x| match x {
                    Event::Matched { landmark, .. } => (0, *landmark),
                    Event::Born { landmark } => (1, *landmark),
                    Event::Candidate { candidate } => (2, *candidate),
                    Event::Rejected { .. } => (3, 0),
                    Event::Retired { landmark } => (4, *landmark),
                    Event::MapFull => (5, 0),
                    Event::AssociationCapped { nodes, .. } => (6, *nodes),
                    other => panic!("an event this test does not know: {other:?}"),
                })
                .collect::<Vec<_>>()
        };
        // Near a gate the two can decide differently (the sequential fold has already
        // moved the state when it gates the later features); births must agree.
        if kinds(&a) == kinds(&b) {
            same += 1;
        }
        let born = |e: &[Event]| e.iter().filter(|x| matches!(x, Event::Born { .. })).count();
        assert_eq!(born(&a), born(&b), "step {step}: {a:?} vs {b:?}");
        let dp = seq.pose() - joint.pose();
        worst_pose = worst_pose.max(dp[0].abs().max(dp[1].abs())).max(wrap_angle(dp[2]).abs());
    }
    assert!(same as f64 > 0.95 * steps as f64, "only {same} of {steps} frames decided alike");
    assert_eq!(seq.landmark_ids(), joint.landmark_ids());
    assert_eq!(seq.landmark_count(), beacons.len());
    assert!(worst_pose < 0.02, "poses drifted apart by {worst_pose}");
    for j in 0..seq.landmark_count() {
        let d = (seq.landmark_mean(j).unwrap() - joint.landmark_mean(j).unwrap()).norm();
        assert!(d < 0.02, "landmark {j}: {d} m apart");
        let (cs, cj) = (seq.landmark_covariance(j).unwrap(), joint.landmark_covariance(j).unwrap());
        assert!((cs - cj).abs().max() < 0.05 * cs.abs().max(), "landmark {j}: {cs} vs {cj}");
    }
    let s = joint.covariance();
    assert!(min_eigenvalue(&s) >= -PSD_TOLERANCE * s.trace());
}

/// When a stacked correction cannot be represented — a non-PSD Σ that would make the
/// stacked S indefinite is refused at import, so here Σ is a valid but absurdly
/// ill-conditioned covariance: a heading variance of 10²⁰ rad² that one bearing would
/// cut to about 0.25, a factor of 10⁻²¹, below what f64 can subtract — the joint update
/// is refused for the frame: its features are Rejected, μ and Σ do not move, and — as in
/// the sequential fold — the landmarks count as not matched (no existence credit for an
/// update that did not happen).
#[test]
fn a_stacked_correction_that_cannot_be_represented_rejects_the_frame_without_credit() {
    let config = config(UpdateMode::Joint);
    let mut dense = DMatrix::<f64>::zeros(7, 7);
    dense[(0, 0)] = 1e-4;
    dense[(1, 1)] = 1e-4;
    dense[(2, 2)] = 1e20;
    for i in 3..7 {
        dense[(i, i)] = 1.0;
    }
    // The non-PSD Σ this test once imported (range errors of the two landmarks
    // "correlated" by 2 > 1) is refused, naming its row.
    let mut broken = dense.clone();
    broken[(3, 6)] = 2.0;
    broken[(6, 3)] = 2.0;
    let mut state = EkfSlam::new(config.clone()).unwrap().export_state();
    state.mean = vec![0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0];
    state.covariance_packed = (0..7).flat_map(|i| (0..=i).map(move |j| (i, j))).map(|(i, j)| broken[(i, j)]).collect();
    state.landmarks = (0..2)
        .map(|j| ekf_slam::filter::LandmarkState { id: j, existence: 1.0, associated: true, first_estimate: [0.0; 2] })
        .collect();
    state.next_auto_id = 2;
    let err = EkfSlam::from_state(state).unwrap_err().to_string();
    assert!(err.contains("not positive semi-definite") && err.contains("row 6"), "{err}");
    let f = imported(config, vec![0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0], &dense);
    let mut g = f.clone();
    let frame = [Feature::known(2.05, 0.0, 0), Feature::known(2.05, PI / 2.0, 1)];
    let events = g.observe(&frame).unwrap();
    assert!(events.iter().take(2).all(|e| matches!(e, Event::Rejected { .. })), "{events:?}");
    assert_eq!(bits(g.mean()), bits(f.mean()));
    assert_eq!(bits(g.packed_covariance()), bits(f.packed_covariance()));
    let a = f.config().association;
    for j in 0..2 {
        let expect = if g.expected_in_view(j) { 1.0 - a.existence_miss } else { 1.0 };
        assert_eq!(g.existence(j).unwrap(), expect, "landmark {j}");
    }
}
