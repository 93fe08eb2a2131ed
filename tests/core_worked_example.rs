//! The chapter's hand-checkable numbers: the worked example of D2/D3 and the D4 floor.

use ekf_slam::filter::landmark_index;
use ekf_slam::{Config, EkfSlam, Event, Feature};
use nalgebra::{Matrix2, Matrix3, Vector3};

/// A filter that knows its pose exactly (Σxx = 0), with the chapter's σ_r = 0.1, σ_φ = 0.05.
fn frozen_at_origin() -> EkfSlam {
    let config = Config { initial_covariance: Matrix3::zeros(), ..Config::default() };
    assert_eq!(config.noise.sigma_r, 0.1);
    assert_eq!(config.noise.sigma_phi, 0.05);
    EkfSlam::new(config).unwrap()
}

fn assert_block(actual: Matrix2<f64>, expect: Matrix2<f64>, tol: f64) {
    let err = (actual - expect).abs().max();
    assert!(err < tol, "block {actual} differs from {expect} by {err:e}");
}

#[test]
fn birth_at_two_metres_gives_diag_001_001() {
    let mut f = frozen_at_origin();
    let events = f.observe(&[Feature::known(2.0, 0.0, 7)]).unwrap();
    assert_eq!(events, vec![Event::Born { landmark: 7 }]);
    assert_eq!(f.dim(), 5);
    let m = f.landmark_mean(0).unwrap();
    assert!((m[0] - 2.0).abs() < 1e-12 && m[1].abs() < 1e-12, "{m}");
    // Σjj = Gz Q Gzᵀ = diag(σ_r², r²σ_φ²) = diag(0.01, 4 × 0.0025).
    assert_block(f.landmark_covariance(0).unwrap(), Matrix2::new(0.01, 0.0, 0.0, 0.01), 1e-12);
    // Σxx = 0, so the pose–landmark block Gx Σxx is zero.
    assert!(f.pose_landmark_covariance(0).unwrap().abs().max() < 1e-12);
}

#[test]
fn a_second_identical_observation_halves_the_variance() {
    let mut f = frozen_at_origin();
    f.observe(&[Feature::known(2.0, 0.0, 7)]).unwrap();
    let mean_before = f.mean().to_vec();
    let events = f.observe(&[Feature::known(2.0, 0.0, 7)]).unwrap();
    let Event::Matched { landmark: 7, nis } = events[0] else { panic!("{events:?}") };
    // ν = 0, so the NIS is 0 and the mean does not move.
    assert!(nis.abs() < 1e-20, "nis {nis}");
    for (a, b) in f.mean().iter().zip(&mean_before) {
        assert!((a - b).abs() < 1e-15);
    }
    // S = diag(0.02, 0.005), K = diag(0.5, 1), Σjj⁺ = diag(0.005, 0.005).
    assert_block(f.landmark_covariance(0).unwrap(), Matrix2::new(0.005, 0.0, 0.0, 0.005), 1e-12);
    // A relative measurement cannot locate a robot that already knows where it is.
    assert!(f.pose_covariance().abs().max() < 1e-12);
}

/// D4: σ₀² = 0.04 on x and y, heading pinned at 1e-10, 400 identical observations.
#[test]
fn d4_landmark_variance_floors_at_the_initial_vehicle_variance() {
    let sigma0_sq = 0.04;
    let config = Config {
        initial_covariance: Matrix3::from_diagonal(&Vector3::new(sigma0_sq, sigma0_sq, 1e-10)),
        ..Config::default()
    };
    let mut f = EkfSlam::new(config).unwrap();
    f.observe(&[Feature::known(2.0, 0.0, 0)]).unwrap();
    let l = landmark_index(0);
    let mut previous = [f.covariance_entry(l, l).unwrap(), f.covariance_entry(l + 1, l + 1).unwrap()];
    // Birth puts σ₀² + measurement noise on the landmark: strictly above the floor.
    assert!(previous[0] > sigma0_sq + 0.009 && previous[1] > sigma0_sq + 0.009, "{previous:?}");
    for step in 0..400 {
        f.observe(&[Feature::known(2.0, 0.0, 0)]).unwrap();
        let now = [f.covariance_entry(l, l).unwrap(), f.covariance_entry(l + 1, l + 1).unwrap()];
        for (&var, &prev) in now.iter().zip(&previous) {
            // (i) monotone decrease (up to rounding), (iii) never below σ₀² (up to the
            // heading pin, which contributes r²·1e-10 = 4e-10).
            assert!(var <= prev + 1e-15, "step {step}: {prev} rose to {var}");
            assert!(var >= sigma0_sq - 1e-9, "step {step}: {var} fell below the floor");
        }
        previous = now;
    }
    for (c, &var) in previous.iter().enumerate() {
        assert!((var - sigma0_sq).abs() < 1e-3, "landmark variance {var} not within 1e-3 of {sigma0_sq}");
        // (ii) pose–landmark correlation → 1.
        let rho = f.correlation_coefficient(c, l + c).unwrap();
        assert!(rho > 0.999, "ρ(pose {c}, landmark {c}) = {rho}");
    }
    // And the relative map is what became exact: Var(m − x) = σ_mm − 2σ_xm + σ_xx → σ_z²/k.
    let d = previous[0] - 2.0 * f.covariance_entry(0, l).unwrap() + f.covariance_entry(0, 0).unwrap();
    assert!(d > 0.0 && d < 0.01 / 400.0 * 1.01, "Var(m_x − x) = {d}");
}
