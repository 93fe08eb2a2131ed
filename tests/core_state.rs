//! export_state / from_state: an exact round trip, and refusal of inconsistent states.

mod common;

use common::expected_sighting;

use core::f64::consts::PI;

use ekf_slam::filter::{FilterState, LandmarkState};
use ekf_slam::{Config, EkfSlam, Event, Feature, SlamError};
use nalgebra::{Matrix2, Vector2};

/// A run that leaves known and associated landmarks, candidates, a retirement and
/// non-trivial counters.
fn busy() -> EkfSlam {
    let mut f = EkfSlam::new(Config::default()).unwrap();
    let beacons = [Vector2::new(2.0, 0.5), Vector2::new(1.5, -1.0), Vector2::new(2.5, 1.5)];
    for step in 0..12 {
        f.predict(0.1, 0.05, 0.2).unwrap();
        let mut frame: Vec<Feature> = beacons
            .iter()
            .map(|&b| {
                let (r, phi) = expected_sighting(&f, b);
                Feature::bare(r + 0.01 * ((step % 3) as f64 - 1.0), phi)
            })
            .collect();
        frame.push(Feature::known(1.0, 0.9 - 0.01 * step as f64, 77));
        if step >= 10 {
            // Clutter in a new place each frame: candidates that are still pending.
            frame.push(Feature::bare(1.2, -1.3 + 0.6 * (step - 10) as f64));
        }
        f.observe(&frame).unwrap();
    }
    f.retire_landmark(77).unwrap();
    f.observe(&[Feature::known(1.1, 0.2, 500)]).unwrap();
    assert_eq!(f.landmark_count(), 4);
    assert!(f.candidates().len() >= 2, "{:?}", f.candidates());
    assert!(f.export_state().landmarks.iter().any(|l| l.associated));
    f
}

#[test]
fn export_and_import_round_trip_exactly() {
    let f = busy();
    let state = f.export_state();
    let g = EkfSlam::from_state(state.clone()).unwrap();
    assert!(g == f);
    assert_eq!(g.export_state(), state);
    let bits = |s: &[f64]| s.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(g.mean()), bits(f.mean()));
    assert_eq!(bits(g.packed_covariance()), bits(f.packed_covariance()));
    assert_eq!(g.candidates(), f.candidates());
    assert_eq!((g.frame(), g.entries_touched()), (f.frame(), f.entries_touched()));
    // And the two continue identically: the snapshot holds everything that matters.
    let (mut a, mut b) = (f, g);
    for step in 0..30 {
        a.predict(0.1, -0.05, 0.2).unwrap();
        b.predict(0.1, -0.05, 0.2).unwrap();
        let frame =
            [Feature::bare(2.0, 0.3 + 0.01 * step as f64), Feature::known(1.1, 0.2, 500), Feature::bare(1.2, 0.1)];
        assert_eq!(a.observe(&frame).unwrap(), b.observe(&frame).unwrap());
        assert!(a == b, "step {step}");
    }
    // A fresh filter round-trips too.
    let fresh = EkfSlam::new(Config::default()).unwrap();
    assert!(EkfSlam::from_state(fresh.export_state()).unwrap() == fresh);
}

/// Each way a snapshot can be inconsistent is refused with `InvalidState` (or the
/// config's / capacity's own error), and a message naming the problem.
#[test]
fn inconsistent_states_are_refused() {
    let good = busy().export_state();
    type Edit = Box<dyn Fn(&mut FilterState)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("mean has", Box::new(|s| s.mean.push(0.0))),
        (
            "mean has",
            Box::new(|s| {
                s.mean.pop();
            }),
        ),
        ("covariance_packed has", Box::new(|s| s.covariance_packed.push(0.0))),
        (
            "covariance_packed has",
            Box::new(|s| {
                s.covariance_packed.pop();
            }),
        ),
        ("finite", Box::new(|s| s.mean[4] = f64::NAN)),
        ("finite", Box::new(|s| s.covariance_packed[7] = f64::INFINITY)),
        ("unique", Box::new(|s| s.landmarks[1].id = s.landmarks[0].id)),
        ("next_auto_id", Box::new(|s| s.next_auto_id = s.landmarks.iter().map(|l| l.id).max().unwrap())),
        ("negative", Box::new(|s| s.covariance_packed[ekf_slam::filter::packed_len(5) - 1] = -1e-9)),
        (
            "landmarks",
            Box::new(|s| {
                s.landmarks.pop();
            }),
        ),
        // The filter stores every angle wrapped to (−π, π].
        ("heading", Box::new(|s| s.mean[2] = PI + 0.5)),
        ("heading", Box::new(|s| s.mean[2] = -PI)),
        ("existence", Box::new(|s| s.landmarks[0].existence = f64::NAN)),
        ("first_estimate", Box::new(|s| s.landmarks[0].first_estimate[1] = f64::INFINITY)),
        ("candidate", Box::new(|s| s.candidates[0].position[0] = f64::NAN)),
        ("candidate", Box::new(|s| s.candidates[0].covariance = Matrix2::new(1.0, 0.0, 0.0, f64::NAN))),
        // A candidate from the future would underflow `frame − first_frame`.
        ("candidate", Box::new(|s| s.candidates[0].first_frame = s.frame + 5)),
        ("candidate", Box::new(|s| s.candidates[0].last_frame = s.frame + 1)),
        ("candidate", Box::new(|s| s.candidates[0].sightings = 0)),
    ];
    for (word, edit) in &cases {
        let mut s = good.clone();
        edit(&mut s);
        let err = match EkfSlam::from_state(s) {
            Ok(_) => panic!("accepted a state with a broken {word}"),
            Err(e) => e,
        };
        assert!(matches!(err, SlamError::InvalidState { .. }), "{word}: {err:?}");
        assert!(err.to_string().contains(word), "{word}: {err}");
    }
    // More landmarks than the configured capacity.
    let mut s = good.clone();
    s.config.max_landmarks = s.landmarks.len() - 1;
    assert!(matches!(EkfSlam::from_state(s), Err(SlamError::CapacityExceeded { .. })));
    // An invalid config.
    let mut s = good.clone();
    s.config.noise.sigma_r = 0.0;
    assert!(matches!(EkfSlam::from_state(s), Err(SlamError::InvalidConfig { field: "sigma_r", .. })));
    // The untouched snapshot is still fine.
    EkfSlam::from_state(good).unwrap();
}

/// A known landmark with the largest id must not make the automatic ids collide with it
/// or make the filter's own snapshot unreadable.
#[test]
fn the_largest_id_does_not_break_automatic_ids() {
    let config = Config {
        association: ekf_slam::filter::AssociationConfig { provisional: false, ..Default::default() },
        ..Config::default()
    };
    // u32::MAX − 1 leaves exactly one automatic id, u32::MAX itself.
    let mut f = EkfSlam::new(config.clone()).unwrap();
    f.observe(&[Feature::known(2.0, 0.5, u32::MAX - 1)]).unwrap();
    let events = f.observe(&[Feature::bare(1.0, -1.0)]).unwrap();
    assert_eq!(events, vec![Event::Born { landmark: u32::MAX }]);
    for f in [f, {
        let mut g = EkfSlam::new(config).unwrap();
        g.observe(&[Feature::known(2.0, 0.5, u32::MAX)]).unwrap();
        g
    }] {
        // The snapshot of a filter that exists must import.
        let g = EkfSlam::from_state(f.export_state()).expect("own snapshot refused");
        assert!(g == f);
        // No automatic id is left: a bare feature is refused rather than born as a duplicate,
        // and the filter is unchanged.
        let mut h = f.clone();
        let err = h.observe(&[Feature::bare(1.5, 1.0)]).unwrap_err();
        assert!(matches!(err, SlamError::InvalidState { .. }), "{err:?}");
        assert!(err.to_string().contains("automatic landmark id"), "{err}");
        assert!(h == f);
        // Known ids still work.
        h.observe(&[Feature::known(1.5, 1.0, 3)]).unwrap();
        let mut ids = h.landmark_ids();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), h.landmark_count(), "duplicate ids {:?}", h.landmark_ids());
    }
    let _ = LandmarkState { id: 0, existence: 0.0, associated: false, first_estimate: [0.0; 2] };
}

/// Every block accessor is a view of the one Σ, at `landmark_index(j) = 3 + 2j`.
#[test]
fn block_accessors_read_the_right_entries_of_sigma() {
    let f = busy();
    let s = f.covariance();
    let n = f.landmark_count();
    assert_eq!(f.dim(), 3 + 2 * n);
    for j in 0..n {
        let l = ekf_slam::filter::landmark_index(j);
        assert_eq!(l, 3 + 2 * j);
        assert_eq!(f.landmark_mean(j).unwrap(), Vector2::new(f.mean()[l], f.mean()[l + 1]));
        assert_eq!(f.landmark_covariance(j).unwrap(), s.fixed_view::<2, 2>(l, l).clone_owned());
        assert_eq!(f.pose_landmark_covariance(j).unwrap(), s.fixed_view::<3, 2>(0, l).clone_owned());
        for k in 0..n {
            let m = ekf_slam::filter::landmark_index(k);
            assert_eq!(f.landmark_landmark_covariance(j, k).unwrap(), s.fixed_view::<2, 2>(l, m).clone_owned());
        }
    }
    assert_eq!(f.pose_covariance(), s.fixed_view::<3, 3>(0, 0).clone_owned());
    let rho = f.correlation();
    for a in 0..f.dim() {
        assert!((rho[(a, a)] - 1.0).abs() < 1e-15);
        for b in 0..f.dim() {
            assert_eq!(f.covariance_entry(a, b), Some(s[(a, b)]));
            let expect = s[(a, b)] / (s[(a, a)] * s[(b, b)]).sqrt();
            assert!((rho[(a, b)] - expect).abs() < 1e-15);
            assert!((f.correlation_coefficient(a, b).unwrap() - rho[(a, b)]).abs() < 1e-15);
            assert!(rho[(a, b)].abs() <= 1.0 + 1e-12);
        }
    }
    // The packed storage is the lower triangle, row by row.
    let p = f.packed_covariance();
    for i in 0..f.dim() {
        for j in 0..=i {
            assert_eq!(p[ekf_slam::filter::row_offset(i) + j].to_bits(), s[(i, j)].to_bits());
        }
    }
}
