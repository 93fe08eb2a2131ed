//! `EkfSlam::innovation`, the read of a hypothetical observation: it is the ν, S and
//! νᵀS⁻¹ν the update computes — bit for bit the `nis` that observing the same z reports,
//! under each linearization — it honours the configured linearization, and it refuses
//! bad input with the error `observe` would give, leaving the filter as it was.

use core::f64::consts::PI;

use ekf_slam::filter::linearization::invariant_measurement_jacobian;
use ekf_slam::filter::models::{expected_measurement, innovation};
use ekf_slam::filter::{landmark_index, row_offset, Linearization, SensorConfig, UpdateMode};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Event, Feature, SlamError};
use nalgebra::{Matrix2, Matrix2x5, Matrix5, Vector2, Vector3};

const LINEARIZATIONS: [Linearization; 3] =
    [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant];

fn config(linearization: Linearization, update_mode: UpdateMode) -> Config {
    Config {
        linearization,
        update_mode,
        sensor: SensorConfig { max_range: 5.0, field_of_view: 2.0 * PI },
        ..Config::default()
    }
}

/// A filter that has mapped three landmarks and driven a few steps, re-observing them
/// slightly off their predictions: Σ is dense, and the first estimates (of the pose and
/// of each landmark) are no longer the current ones.
fn driven(linearization: Linearization, update_mode: UpdateMode) -> EkfSlam {
    let mut f = EkfSlam::new(config(linearization, update_mode)).unwrap();
    f.observe(&[Feature::known(1.5, 0.3, 0), Feature::known(2.0, -1.6, 1), Feature::known(2.5, 2.2, 2)]).unwrap();
    for step in 0..6 {
        f.predict(0.4, 0.3, 0.5).unwrap();
        let frame: Vec<Feature> = (0..3)
            .map(|j| {
                let em = expected_measurement(&f.pose(), &f.landmark_mean(j).unwrap()).unwrap();
                let k = (step * 3 + j) as f64;
                Feature::known(em.z_hat[0] + 0.04 * (0.7 * k).sin(), em.z_hat[1] + 0.03 * (1.3 * k).cos(), j as u32)
            })
            .collect();
        f.observe(&frame).unwrap();
    }
    f.predict(0.4, 0.3, 0.5).unwrap();
    f
}

/// An observation of landmark j a little off its prediction.
fn near(f: &EkfSlam, j: usize, dr: f64, dphi: f64) -> Vector2<f64> {
    let em = expected_measurement(&f.pose(), &f.landmark_mean(j).unwrap()).unwrap();
    Vector2::new(em.z_hat[0] + dr, wrap_angle(em.z_hat[1] + dphi))
}

#[test]
fn its_nis_is_the_nis_observe_reports_bit_for_bit() {
    for lin in LINEARIZATIONS {
        for mode in [UpdateMode::Sequential, UpdateMode::Joint] {
            let f = driven(lin, mode);
            for j in 0..f.landmark_count() {
                let id = f.landmark_ids()[j];
                let z = near(&f, j, 0.05, -0.03);
                let inn = f.innovation(j, &z).unwrap();
                assert!(inn.nis > 0.0 && inn.nis.is_finite(), "{lin:?}: {}", inn.nis);

                // A known correspondence…
                let mut g = f.clone();
                match g.observe(&[Feature::known(z[0], z[1], id)]).unwrap()[0] {
                    Event::Matched { landmark, nis } => {
                        assert_eq!(landmark, id);
                        assert_eq!(nis.to_bits(), inn.nis.to_bits(), "{lin:?} {mode:?} j = {j}: {nis} vs {}", inn.nis);
                    }
                    e => panic!("{lin:?} {mode:?} j = {j}: {e:?}"),
                }
                // …and the same z as a bare feature, which association gives to j.
                let mut g = f.clone();
                match g.observe(&[Feature::bare(z[0], z[1])]).unwrap()[0] {
                    Event::Matched { landmark, nis } => {
                        assert_eq!(landmark, id, "{lin:?} {mode:?}");
                        assert_eq!(nis.to_bits(), inn.nis.to_bits(), "{lin:?} {mode:?} j = {j} (bare)");
                    }
                    e => panic!("{lin:?} {mode:?} j = {j} (bare): {e:?}"),
                }
            }
        }
    }
}

/// ν, S and π rebuilt from the public reads and the models, with H and Σ where each
/// linearization takes them.
fn rebuilt(f: &EkfSlam, j: usize, z: &Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>, f64) {
    let pose = f.pose();
    let m = f.landmark_mean(j).unwrap();
    let l = landmark_index(j);
    let idx = [0, 1, 2, l, l + 1];
    let em = expected_measurement(&pose, &m).unwrap();
    let (h, block): (Matrix2x5<f64>, Matrix5<f64>) = match f.config().linearization {
        Linearization::Standard => (em.jacobian, Matrix5::from_fn(|r, c| f.covariance()[(idx[r], idx[c])])),
        Linearization::FirstEstimates => {
            let p = f.export_state().pose_first;
            let first = expected_measurement(&Vector3::new(p[0], p[1], p[2]), &f.first_estimate(j).unwrap()).unwrap();
            (first.jacobian, Matrix5::from_fn(|r, c| f.covariance()[(idx[r], idx[c])]))
        }
        Linearization::RightInvariant => {
            // The storage holds Cov(ζ), which is what the invariant Jacobian multiplies.
            let packed = f.packed_covariance();
            let get = |a: usize, b: usize| if a >= b { packed[row_offset(a) + b] } else { packed[row_offset(b) + a] };
            (invariant_measurement_jacobian(&pose, &m).unwrap(), Matrix5::from_fn(|r, c| get(idx[r], idx[c])))
        }
        other => panic!("no reference for linearization {other:?}"),
    };
    let s = h * block * h.transpose() + f.config().noise.measurement_covariance();
    let nu = innovation(z, &em.z_hat);
    let nis = (nu.transpose() * s.try_inverse().unwrap() * nu)[(0, 0)];
    (nu, s, nis)
}

#[test]
fn nu_s_and_nis_are_the_chapters_formulas_at_the_configured_linearization() {
    for lin in LINEARIZATIONS {
        let f = driven(lin, UpdateMode::Sequential);
        for j in 0..f.landmark_count() {
            let z = near(&f, j, -0.04, 0.02);
            let inn = f.innovation(j, &z).unwrap();
            let (nu, s, nis) = rebuilt(&f, j, &z);
            assert_eq!(inn.nu, nu, "{lin:?}: ν is z − ẑ at the estimate");
            assert_eq!(inn.s, inn.s.transpose(), "{lin:?}: S is symmetrized");
            let ds = (inn.s - s).abs().max();
            assert!(ds < 1e-12 * s.abs().max(), "{lin:?} j = {j}: S off by {ds:e}\n{}\n{s}", inn.s);
            assert!((inn.nis - nis).abs() < 1e-10 * nis, "{lin:?} j = {j}: {} vs {nis}", inn.nis);
        }
    }
    // The linearization matters: after driving, the first-estimates S is not the S a
    // standard filter in the same state would compute (which is what a rebuild from
    // ordinary reads at the current estimate gives).
    let f = driven(Linearization::FirstEstimates, UpdateMode::Sequential);
    let mut standard = f.export_state();
    standard.config.linearization = Linearization::Standard;
    let g = EkfSlam::from_state(standard).unwrap();
    let z = near(&f, 0, 0.05, -0.03);
    let (a, b) = (f.innovation(0, &z).unwrap(), g.innovation(0, &z).unwrap());
    assert_eq!(a.nu, b.nu);
    assert!((a.s - b.s).abs().max() > 1e-6 * b.s.abs().max(), "FEJ S = standard S:\n{}\n{}", a.s, b.s);
    assert_ne!(a.nis.to_bits(), b.nis.to_bits());
}

#[test]
fn the_bearing_innovation_wraps_across_the_seam() {
    let f = driven(Linearization::Standard, UpdateMode::Sequential);
    let em = expected_measurement(&f.pose(), &f.landmark_mean(1).unwrap()).unwrap();
    // The same bearing written a full turn away, 0.01 rad past the prediction.
    for turns in [-1.0, 1.0, 2.0] {
        let z = Vector2::new(em.z_hat[0], em.z_hat[1] + 0.01 + turns * 2.0 * PI);
        let inn = f.innovation(1, &z).unwrap();
        assert!((inn.nu[1] - 0.01).abs() < 1e-12, "turns {turns}: ν_φ = {}", inn.nu[1]);
        assert_eq!(inn.nu[0], 0.0);
    }
}

#[test]
fn bad_input_is_refused_with_the_error_observe_gives_and_nothing_changes() {
    let f = driven(Linearization::Standard, UpdateMode::Sequential);
    let before = f.export_state();
    let n = f.landmark_count();
    let z = near(&f, 0, 0.0, 0.0);
    assert_eq!(f.innovation(n, &z), Err(SlamError::LandmarkIndexOutOfRange { index: n, count: n }));
    assert!(matches!(f.innovation(0, &Vector2::new(f64::NAN, 0.1)), Err(SlamError::NonFinite { what: "range", .. })));
    assert!(matches!(
        f.innovation(0, &Vector2::new(1.0, f64::INFINITY)),
        Err(SlamError::NonFinite { what: "bearing", .. })
    ));
    assert!(f.innovation(0, &z).is_ok());
    assert_eq!(f.export_state(), before, "a read changed the filter");

    // A landmark on the robot: its bearing, hence h_t, is undefined.
    let mut g = EkfSlam::new(config(Linearization::Standard, UpdateMode::Sequential)).unwrap();
    g.observe(&[Feature::known(1e-7, 0.2, 7)]).unwrap();
    let z = Vector2::new(1e-7, 0.2);
    assert!(matches!(g.innovation(0, &z), Err(SlamError::NotPositiveDefinite { .. })));
    let mut h = g.clone();
    assert!(matches!(h.observe(&[Feature::known(z[0], z[1], 7)]), Err(SlamError::NotPositiveDefinite { .. })));

    // A Σ whose (pose, landmark) block would make S indefinite (with the landmark dead
    // ahead, S_rr = Σxx − 2Σx,mx + Σmx,mx + σ_r² = −2 + 0.01) is not a covariance: the
    // import refuses it, so no filter ever computes such an S.
    let mut g = EkfSlam::new(config(Linearization::Standard, UpdateMode::Sequential)).unwrap();
    g.observe(&[Feature::known(2.0, 0.0, 0)]).unwrap();
    let mut state = g.export_state();
    state.covariance_packed.iter_mut().for_each(|v| *v = 0.0);
    state.covariance_packed[row_offset(3)] = 1.0;
    let err = EkfSlam::from_state(state).unwrap_err();
    assert!(
        matches!(err, SlamError::InvalidState { .. }) && err.to_string().contains("positive semi-definite"),
        "{err}"
    );
}
