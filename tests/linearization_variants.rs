//! The chapter's first exit: first-estimates Jacobians and the right-invariant EKF,
//! checked against the standard filter and against the observability argument of D6.

mod common;

use common::{assert_frame_removed_information, max_abs_diff, min_eigenvalue, Rng, PSD_TOLERANCE};

use ekf_slam::filter::{Config, Linearization};
use ekf_slam::{EkfSlam, Event, Feature};
use nalgebra::Vector3;

const VARIANTS: [Linearization; 3] =
    [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant];

fn filter(lin: Linearization) -> EkfSlam {
    EkfSlam::new(Config { linearization: lin, ..Config::default() }).unwrap()
}

#[test]
fn before_any_update_the_variants_agree_with_the_standard_filter() {
    // Prediction and birth are linearized at the same points by all three filters
    // until an update moves the estimate, so their ordinary-coordinate Σ agree.
    let mut fs: Vec<EkfSlam> = VARIANTS.iter().map(|&l| filter(l)).collect();
    for f in &mut fs {
        f.predict(0.75, 0.3, 0.1).unwrap();
        f.predict(0.75, -0.2, 0.1).unwrap();
        f.observe(&[Feature::known(2.0, 0.4, 7), Feature::known(1.5, -1.0, 9)]).unwrap();
        f.predict(0.5, 0.1, 0.1).unwrap();
    }
    let reference = fs[0].covariance();
    for f in &fs[1..] {
        let d = max_abs_diff(f.covariance().as_slice(), reference.as_slice());
        assert!(d < 1e-14, "{:?}: {d}", f.config().linearization);
        assert_eq!(f.mean(), fs[0].mean());
    }
}

#[test]
fn one_update_from_a_common_state_agrees_to_first_order() {
    // From one state and one linearization point the three updates are the same
    // Kalman update; they differ only in how the correction is applied (the invariant
    // filter retracts on the group), which is second order in the correction.
    let mut fs: Vec<EkfSlam> = VARIANTS.iter().map(|&l| filter(l)).collect();
    for f in &mut fs {
        f.predict(0.75, 0.3, 0.1).unwrap();
        f.observe(&[Feature::known(2.0, 0.4, 7)]).unwrap();
        f.predict(0.75, 0.3, 0.1).unwrap();
        f.observe(&[Feature::known(1.95, 0.38, 7)]).unwrap();
    }
    let reference = fs[0].covariance();
    for f in &fs[1..] {
        let lin = f.config().linearization;
        let dsigma = max_abs_diff(f.covariance().as_slice(), reference.as_slice());
        let dmu = max_abs_diff(f.mean(), fs[0].mean());
        match lin {
            // FEJ linearizes this update at x̂ₖ|ₖ₋₁ = the current estimate: identical.
            Linearization::FirstEstimates => assert!(dsigma < 1e-14 && dmu < 1e-14, "{dsigma} {dmu}"),
            _ => assert!(dsigma < 1e-4 && dmu < 1e-3, "{lin:?}: Σ differs by {dsigma}, μ by {dmu}"),
        }
    }
}

#[test]
fn a_stationary_robot_learns_nothing_about_its_heading_except_in_the_standard_filter() {
    // Julier & Uhlmann's counterexample (D6, step 5): a robot that does not move,
    // observing one landmark, cannot learn its orientation. The standard filter's
    // heading variance falls anyway; FEJ and the invariant filter keep it.
    let mut rng = Rng::new(7);
    let noise: Vec<(f64, f64)> = (0..200).map(|_| (0.1 * rng.normal(), 0.05 * rng.normal())).collect();
    let mut ratios = Vec::new();
    for lin in VARIANTS {
        // A loose heading prior (0.2 rad) makes the linearization error, and so the
        // spurious information, visible within 200 frames.
        let prior = nalgebra::Matrix3::from_diagonal(&Vector3::new(0.05f64.powi(2), 0.05f64.powi(2), 0.2f64.powi(2)));
        let mut f =
            EkfSlam::new(Config { linearization: lin, initial_covariance: prior, ..Config::default() }).unwrap();
        f.observe(&[Feature::known(2.0, 0.3, 1)]).unwrap();
        let after_birth = f.pose_covariance()[(2, 2)];
        for &(dr, dphi) in &noise {
            f.observe(&[Feature::known(2.0 + dr, 0.3 + dphi, 1)]).unwrap();
        }
        let ratio = f.pose_covariance()[(2, 2)] / after_birth;
        ratios.push(ratio);
        match lin {
            Linearization::Standard => assert!(ratio < 0.99, "standard heading variance ratio {ratio}"),
            _ => assert!((ratio - 1.0).abs() < 1e-9, "{lin:?}: heading variance ratio {ratio}"),
        }
    }
    println!("heading variance after 200 stationary frames / after birth: {ratios:?}");
    assert!(ratios[0] < ratios[1] && ratios[0] < ratios[2]);
}

/// Σ stays positive semi-definite in ordinary coordinates, and every frame only removes
/// information in the filter's own (for the invariant filter: Cov(ζ) is downdated by each
/// update exactly as Σ is by the others').
#[test]
fn every_variant_keeps_sigma_psd_and_every_frame_removes_information_over_ten_thousand_random_steps() {
    for lin in VARIANTS {
        let mut rng = Rng::new(2026);
        let mut f = filter(lin);
        // A ring of beacons the robot wanders among, seen with known ids.
        let beacons: Vec<(f64, f64)> = (0..6)
            .map(|k| {
                let a = k as f64 * std::f64::consts::PI / 3.0;
                (3.0 * a.cos(), 3.0 * a.sin())
            })
            .collect();
        let mut truth: Vector3<f64> = Vector3::zeros();
        for step in 0..10_000 {
            let v = 0.5 + 0.5 * rng.uniform();
            let w = 2.0 * (rng.uniform() - 0.5);
            let dt = 0.05 + 0.1 * rng.uniform();
            // Keep the truth inside the ring by steering home when it strays.
            let home = (-truth[1]).atan2(-truth[0]);
            let w = if truth.xy().norm() > 2.0 { 3.0 * ekf_slam::math::wrap_angle(home - truth[2]) } else { w };
            truth = ekf_slam::filter::models::motion(&truth, v, w, dt);
            f.predict(v, w, dt).unwrap();
            let mut features = Vec::new();
            for (id, &(bx, by)) in beacons.iter().enumerate() {
                let (dx, dy) = (bx - truth[0], by - truth[1]);
                let r = (dx * dx + dy * dy).sqrt();
                if r < 3.0 && rng.uniform() < 0.5 {
                    let phi = ekf_slam::math::wrap_angle(dy.atan2(dx) - truth[2]);
                    features.push(Feature::known(r + 0.1 * rng.normal(), phi + 0.05 * rng.normal(), id as u32));
                }
            }
            let before = f.clone();
            let events = f.observe(&features).unwrap();
            assert!(events.iter().all(|e| matches!(e, Event::Matched { .. } | Event::Born { .. })));
            assert_frame_removed_information(&before, &f, &format!("{lin:?} step {step}"));
            if step % 500 == 499 {
                let s = f.covariance();
                let m = min_eigenvalue(&s) / s.trace();
                assert!(m >= -PSD_TOLERANCE, "{lin:?} step {step}: λ_min / trace = {m}");
            }
        }
        assert_eq!(f.landmark_count(), beacons.len());
    }
}

#[test]
fn the_invariant_filter_round_trips_through_its_exported_state() {
    let mut f = filter(Linearization::RightInvariant);
    f.predict(0.7, 0.2, 0.1).unwrap();
    f.observe(&[Feature::known(2.0, 0.4, 3), Feature::bare(2.5, -0.4)]).unwrap();
    f.predict(0.7, 0.2, 0.1).unwrap();
    f.observe(&[Feature::known(1.95, 0.45, 3)]).unwrap();
    let g = EkfSlam::from_state(f.export_state()).unwrap();
    assert_eq!(f, g);
    assert_eq!(f.covariance(), g.covariance());
}
