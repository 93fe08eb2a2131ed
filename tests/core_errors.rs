//! Bad inputs: every error case returns its own `SlamError` variant, its message names
//! the problem, and the filter — μ, Σ, ids, candidates, counters — is bit-identical to
//! before the call.

mod common;

use common::bare_sighting;

use ekf_slam::filter::{AssociationConfig, FilterState, LandmarkState, NoiseConfig, SensorConfig};
use ekf_slam::{Config, EkfSlam, Event, Feature, SlamError};
use nalgebra::{Matrix3, Vector2, Vector3};

/// A filter with known landmarks 10, 11, associated landmarks and pending candidates:
/// something worth corrupting.
fn busy_filter(config: Config) -> EkfSlam {
    let mut f = EkfSlam::new(config).unwrap();
    f.observe(&[Feature::known(2.0, 0.3, 10), Feature::known(1.5, -0.6, 11)]).unwrap();
    // A bare feature seen three frames running is promoted; a fourth place stays a candidate.
    for k in 0..3 {
        f.predict(0.1, 0.05, 0.1).unwrap();
        let p = f.pose();
        let target = (-1.5f64, 2.0f64);
        let (dx, dy) = (target.0 - p[0], target.1 - p[1]);
        let mut frame = vec![Feature::bare((dx * dx + dy * dy).sqrt(), dy.atan2(dx) - p[2])];
        if k == 2 {
            frame.push(Feature::bare(1.0, 2.5));
        }
        frame.push(Feature::known(2.0, 0.3 - 0.005 * k as f64, 10));
        f.observe(&frame).unwrap();
    }
    assert_eq!(f.landmark_count(), 3, "{:?}", f.landmark_ids());
    assert!(!f.candidates().is_empty());
    f
}

/// Runs `call` on a copy of `f` and checks that it failed with `expect`, that its
/// message contains every one of `words`, and that the copy is still `f`, bit for bit.
fn assert_rejected<T: std::fmt::Debug>(
    f: &EkfSlam,
    call: impl FnOnce(&mut EkfSlam) -> Result<T, SlamError>,
    expect: impl Fn(&SlamError) -> bool,
    words: &[&str],
) {
    let mut g = f.clone();
    let before = g.export_state();
    let err = match call(&mut g) {
        Ok(v) => panic!("expected an error, got Ok({v:?})"),
        Err(e) => e,
    };
    assert!(expect(&err), "wrong variant: {err:?}");
    let msg = err.to_string();
    for w in words {
        assert!(msg.contains(w), "message {msg:?} does not mention {w:?}");
    }
    assert!(g == *f, "the failed call changed the filter ({err})");
    assert_eq!(g.export_state(), before);
    // PartialEq is bit-identity: check the buffers bitwise as well.
    let bits = |s: &[f64]| s.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(g.mean()), bits(f.mean()));
    assert_eq!(bits(g.packed_covariance()), bits(f.packed_covariance()));
    assert_eq!(g.landmark_ids(), f.landmark_ids());
    assert_eq!(g.candidates(), f.candidates());
}

fn non_finite() -> [f64; 3] {
    [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
}

#[test]
fn predict_rejects_non_finite_controls_and_bad_time_steps() {
    let f = busy_filter(Config::default());
    for bad in non_finite() {
        let nf = |e: &SlamError, w: &str| matches!(e, SlamError::NonFinite { what, .. } if *what == w);
        assert_rejected(&f, |g| g.predict(bad, 0.1, 0.1), |e| nf(e, "v"), &["v", "finite"]);
        assert_rejected(&f, |g| g.predict(0.1, bad, 0.1), |e| nf(e, "omega"), &["omega", "finite"]);
        assert_rejected(&f, |g| g.predict(0.1, 0.1, bad), |e| nf(e, "dt"), &["dt", "finite"]);
    }
    let max_dt = f.config().max_dt;
    for dt in [0.0, -0.0, -1e-9, -1.0, f64::MIN, max_dt * (1.0 + 1e-12), 1e6, f64::MAX] {
        assert_rejected(
            &f,
            |g| g.predict(0.1, 0.1, dt),
            |e| matches!(e, SlamError::InvalidTimeStep { dt: d, max_dt: m } if d.to_bits() == dt.to_bits() && *m == max_dt),
            &["dt", "positive", &format!("{max_dt}")],
        );
    }
    // The boundary itself is accepted.
    f.clone().predict(0.1, 0.1, max_dt).unwrap();
}

#[test]
fn predict_rejects_finite_controls_whose_result_is_not_finite() {
    // Limits that let every finite control through, so that the overflow checks are reached.
    let f = busy_filter(Config {
        max_speed: f64::MAX,
        max_turn_rate: f64::MAX,
        max_position: f64::MAX,
        ..Config::default()
    });
    // v·dt overflows the pose.
    assert_rejected(&f, |g| g.predict(f64::MAX, 0.0, 10.0), |e| matches!(e, SlamError::NonFinite { .. }), &["finite"]);
    // The pose stays finite but the process noise (0.02 · 1e200 m)² overflows Σxx.
    assert_rejected(&f, |g| g.predict(1e200, 0.0, 1.0), |e| matches!(e, SlamError::NonFinite { .. }), &["finite"]);
}

#[test]
fn predict_rejects_implausible_controls_naming_the_limit() {
    let f = busy_filter(Config {
        sensor: SensorConfig { max_range: 10.47, ..SensorConfig::default() },
        ..Config::default()
    });
    let c = f.config().clone();
    let implausible = |w: &'static str, l: f64| move |e: &SlamError| matches!(e, SlamError::Implausible { what, limit, .. } if *what == w && *limit == l);
    // 10⁸ rad of turning in 94 ms.
    assert_rejected(
        &f,
        |g| g.predict(0.126, 1e9, 0.094),
        implausible("ω", c.max_turn_rate),
        &["ω = 1000000000 rad/s", "max_turn_rate = 50 rad/s"],
    );
    for omega in [-c.max_turn_rate * (1.0 + 1e-12), 2f64.powi(53), 1e308] {
        assert_rejected(&f, |g| g.predict(0.1, omega, 0.1), implausible("ω", c.max_turn_rate), &["ω", "max_turn_rate"]);
    }
    for v in [c.max_speed * (1.0 + 1e-12), -1e3, 1e308] {
        assert_rejected(&f, |g| g.predict(v, 0.1, 0.1), implausible("v", c.max_speed), &["v", "max_speed", "m/s"]);
    }
    // The limits themselves are accepted.
    f.clone().predict(c.max_speed, -c.max_turn_rate, 0.1).unwrap();
}

#[test]
fn observe_rejects_bad_ranges_and_bearings_and_applies_nothing() {
    let f = busy_filter(Config::default());
    let good = Feature::known(2.0, 0.3, 10);
    for bad in non_finite() {
        for (feature, what) in [
            (Feature::known(bad, 0.1, 10), "range"),
            (Feature::known(2.0, bad, 10), "bearing"),
            (Feature::bare(bad, 0.1), "range"),
            (Feature::bare(2.0, bad), "bearing"),
            (Feature::known(bad, 0.1, 99), "range"),
        ] {
            // The bad feature comes after a good one: the good one must not be applied either.
            assert_rejected(
                &f,
                |g| g.observe(&[good, feature]),
                |e| matches!(e, SlamError::NonFinite { what: w, .. } if *w == what),
                &[what, "finite"],
            );
        }
    }
    for r in [0.0, -0.0, -1e-300, -2.0] {
        for feature in [Feature::known(r, 0.1, 10), Feature::bare(r, 0.1), Feature::known(r, 0.1, 77)] {
            assert_rejected(
                &f,
                |g| g.observe(&[good, feature]),
                |e| matches!(e, SlamError::InvalidRange { range } if range.to_bits() == r.to_bits()),
                &["range", "positive"],
            );
        }
    }
    // A range beyond the plausible limit is refused, not clamped; the limit itself is fine.
    let limit = f.config().max_measurement_range;
    for r in [limit * (1.0 + 1e-12), 1e200, f64::MAX] {
        for feature in [Feature::known(r, 0.1, 10), Feature::bare(r, 0.1), Feature::known(r, 0.1, 77)] {
            assert_rejected(
                &f,
                |g| g.observe(&[good, feature]),
                |e| matches!(e, SlamError::Implausible { what: "r", value, .. } if value.to_bits() == r.to_bits()),
                &["r =", "max_measurement_range", "m"],
            );
        }
    }
    f.clone().observe(&[good, Feature::known(limit, 0.1, 77)]).unwrap();
    // With the limit lifted, a range so large that the newborn landmark's covariance
    // r²σ_φ² overflows is still refused.
    let f = busy_filter(Config { max_measurement_range: f64::MAX, ..Config::default() });
    for feature in [Feature::known(1e200, 0.1, 77), Feature::bare(1e200, 0.1)] {
        assert_rejected(&f, |g| g.observe(&[good, feature]), |e| matches!(e, SlamError::NonFinite { .. }), &["finite"]);
    }
}

#[test]
fn unknown_ids_and_out_of_range_indices_are_errors_not_panics() {
    let f = busy_filter(Config::default());
    let n = f.landmark_count();
    assert_rejected(
        &f,
        |g| g.retire_landmark(4242),
        |e| matches!(e, SlamError::UnknownLandmark { id: 4242 }),
        &["4242", "landmark"],
    );
    let oor = |e: &SlamError, i: usize| matches!(e, SlamError::LandmarkIndexOutOfRange { index, count } if *index == i && *count == n);
    for j in [n, n + 1, usize::MAX] {
        let words = [format!("{j}"), format!("{n}")];
        let words: Vec<&str> = words.iter().map(|s| s.as_str()).collect();
        assert_rejected(&f, |g| g.landmark_mean(j), |e| oor(e, j), &words);
        assert_rejected(&f, |g| g.landmark_covariance(j), |e| oor(e, j), &words);
        assert_rejected(&f, |g| g.pose_landmark_covariance(j), |e| oor(e, j), &words);
        assert_rejected(&f, |g| g.landmark_landmark_covariance(0, j), |e| oor(e, j), &words);
        assert_rejected(&f, |g| g.landmark_landmark_covariance(j, 0), |e| oor(e, j), &words);
        assert_rejected(&f, |g| g.existence(j), |e| oor(e, j), &words);
        assert_rejected(&f, |g| g.first_estimate(j), |e| oor(e, j), &words);
        assert!(!f.expected_in_view(j));
    }
    let d = f.dim();
    assert_eq!(f.covariance_entry(d, 0), None);
    assert_eq!(f.covariance_entry(0, d), None);
    assert_eq!(f.correlation_coefficient(d, 0), None);
    assert_eq!(f.index_of(4242), None);
    // The last valid index works.
    f.landmark_landmark_covariance(n - 1, 0).unwrap();
    for bad in non_finite() {
        assert_rejected(
            &f,
            |g| g.nees(&Vector3::new(0.0, bad, 0.0)),
            |e| matches!(e, SlamError::NonFinite { .. }),
            &["finite"],
        );
    }
}

#[test]
fn an_innovation_covariance_that_is_not_positive_definite_is_refused() {
    // (a) A landmark sitting on the robot has no bearing: born at 1e-7 m, then re-observed.
    let mut f = busy_filter(Config::default());
    f.observe(&[Feature::known(1e-7, 0.0, 500)]).unwrap();
    assert_rejected(
        &f,
        |g| g.observe(&[Feature::known(2.0, 0.3, 10), Feature::known(1e-7, 0.0, 500)]),
        |e| matches!(e, SlamError::NotPositiveDefinite { .. }),
        &["positive definite"],
    );
    // (b) A crafted Σ (non-negative diagonal, but not PSD): Var(m_x − x) = 1 + 1 − 2·1.1 < 0,
    // so S's range entry is −0.2 + σ_r² < 0.
    let mut state = EkfSlam::new(Config::default()).unwrap().export_state();
    state.mean = vec![0.0, 0.0, 0.0, 2.0, 0.0];
    #[rustfmt::skip]
    let dense = [
        [1.0, 0.0, 0.0, 1.1, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.01, 0.0, 0.0],
        [1.1, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0],
    ];
    state.covariance_packed = (0..5).flat_map(|i| (0..=i).map(move |j| dense[i][j])).collect();
    state.landmarks = vec![LandmarkState { id: 3, existence: 1.0, associated: false, first_estimate: [2.0, 0.0] }];
    state.next_auto_id = 4;
    // Such a Σ no longer gets into a filter: the import refuses it, naming the row at which
    // its correlation matrix stops being positive semi-definite.
    let err = EkfSlam::from_state(state).unwrap_err();
    assert!(matches!(err, SlamError::InvalidState { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("Σ is not positive semi-definite") && msg.contains("row 3"), "{msg}");
}

#[test]
fn capacity_is_checked_before_anything_is_allocated() {
    let config = Config { max_landmarks: 4, ..Config::default() };
    let f = busy_filter(config);
    assert_eq!(f.landmark_count(), 3);
    let cap = |req: usize| move |e: &SlamError| matches!(e, SlamError::CapacityExceeded { max_landmarks: 4, requested } if *requested == req);
    // Two new ids: 5 > 4.
    assert_rejected(
        &f,
        |g| g.observe(&[Feature::known(2.0, 0.3, 10), Feature::known(1.0, 0.0, 20), Feature::known(1.0, 0.5, 21)]),
        cap(5),
        &["capacity", "4", "5"],
    );
    // A repeated new id counts once; bare features do not count (the filter decides
    // their births, and skips them in a full map: see the next test).
    assert_rejected(
        &f,
        |g| g.observe(&[Feature::known(1.0, 0.0, 20), Feature::known(1.0, 0.0, 20), Feature::known(2.5, -0.4, 21)]),
        cap(5),
        &["capacity", "max_landmarks"],
    );
    let mut g = f.clone();
    g.observe(&[Feature::known(1.0, 0.0, 20), Feature::bare(1.0, 0.0), Feature::bare(1.5, 0.9)]).unwrap();
    assert_eq!(g.landmark_count(), 4);
    // Exactly at the cap is fine, and the buffer is not over-allocated by the check.
    let mut g = f.clone();
    g.observe(&[Feature::known(1.0, 0.0, 20), Feature::known(1.0, 0.0, 20)]).unwrap();
    assert_eq!(g.landmark_count(), 4);
    assert_rejected(&g, |h| h.observe(&[Feature::known(1.0, 0.9, 21)]), cap(5), &["capacity"]);
}

/// A full map skips the births of bare features — event `MapFull`, nothing else changed
/// — and folds the rest of the frame in; in both update modes, with the provisional
/// list off (birth on first sighting) and on (a promotion waits on the list).
#[test]
fn a_full_map_skips_bare_births_and_folds_the_rest() {
    for mode in [ekf_slam::filter::UpdateMode::Sequential, ekf_slam::filter::UpdateMode::Joint] {
        for provisional in [false, true] {
            let association = AssociationConfig { provisional, promote_after: 2, ..AssociationConfig::default() };
            let config = Config { max_landmarks: 2, update_mode: mode, association, ..Config::default() };
            let mut f = EkfSlam::new(config).unwrap();
            let (a, b, c) = (Vector2::new(2.0, 0.5), Vector2::new(1.0, -1.5), Vector2::new(-1.5, 2.0));
            for _ in 0..if provisional { 2 } else { 1 } {
                let frame = [bare_sighting(&f, a), bare_sighting(&f, b)];
                f.observe(&frame).unwrap();
            }
            assert_eq!(f.landmark_count(), 2, "{mode:?} provisional {provisional}");
            // With the list on, c's first sighting is a candidate; its second would promote it.
            if provisional {
                f.predict(0.1, 0.0, 0.1).unwrap();
                let ev = f.observe(&[bare_sighting(&f, c)]).unwrap();
                assert!(matches!(ev[..], [Event::Candidate { .. }]), "{ev:?}");
            }
            f.predict(0.1, 0.0, 0.1).unwrap();
            // The same frame without c, on a copy: the reference for "nothing else changed".
            let mut without = f.clone();
            let seen_a = bare_sighting(&f, a + Vector2::new(0.01, 0.0));
            let ev_without = without.observe(&[seen_a]).unwrap();
            let ev = f.observe(&[seen_a, bare_sighting(&f, c)]).unwrap();
            assert!(
                matches!(ev[..], [Event::Matched { .. }, Event::MapFull]),
                "{mode:?} provisional {provisional}: {ev:?}"
            );
            assert_eq!(ev[0], ev_without[0]);
            assert_eq!(f.mean(), without.mean(), "{mode:?} provisional {provisional}");
            assert_eq!(f.packed_covariance(), without.packed_covariance());
            assert_eq!(f.landmark_count(), 2);
            if provisional {
                // The promotion waits on the list: after a retirement, c's next sighting is a birth.
                assert_eq!(f.candidates().len(), 1);
                assert_eq!(f.candidates()[0].sightings, 2);
                let gone = f.landmark_ids()[1];
                f.retire_landmark(gone).unwrap();
                let ev = f.observe(&[bare_sighting(&f, c)]).unwrap();
                assert!(matches!(ev[..], [Event::Born { .. }]), "{ev:?}");
                assert!(f.candidates().is_empty());
            } else {
                assert_eq!(f.candidates(), without.candidates());
            }
        }
    }
}

/// A frame that names a new id is validated against the room it needs, and that room is
/// kept for it: a bare feature earlier in the same frame, which would otherwise be born
/// into the last free slot, gets `MapFull`, and the named landmark is born — the map never
/// holds more than `max_landmarks`. In both update modes, with the list off and on (a
/// candidate's promotion is a bare birth too).
#[test]
fn a_frames_new_ids_keep_their_room_from_bare_births() {
    for mode in [ekf_slam::filter::UpdateMode::Sequential, ekf_slam::filter::UpdateMode::Joint] {
        for provisional in [false, true] {
            let association = AssociationConfig { provisional, promote_after: 2, ..AssociationConfig::default() };
            let config = Config { max_landmarks: 2, update_mode: mode, association, ..Config::default() };
            let mut f = EkfSlam::new(config).unwrap();
            let b = Vector2::new(-1.5, 2.0);
            f.observe(&[Feature::known(2.0, 0.3, 7)]).unwrap();
            // With the list on, b waits as a candidate; its next sighting would promote it.
            if provisional {
                let ev = f.observe(&[bare_sighting(&f, b)]).unwrap();
                assert!(matches!(ev[..], [Event::Candidate { .. }]), "{ev:?}");
            }
            assert_eq!(f.landmark_count(), 1);
            let named = Feature::known(1.0, -0.4, 9);
            let ev = f.observe(&[bare_sighting(&f, b), named]).unwrap();
            assert!(
                matches!(ev[..], [Event::MapFull, Event::Born { landmark: 9, .. }]),
                "{mode:?} provisional {provisional}: {ev:?}"
            );
            assert_eq!(f.landmark_count(), 2, "{mode:?} provisional {provisional}");
            assert_eq!(f.landmark_ids(), &[7, 9]);
            // Without a new id in the frame, the last slot goes to the bare feature.
            let mut g = EkfSlam::new(f.config().clone()).unwrap();
            g.observe(&[Feature::known(2.0, 0.3, 7)]).unwrap();
            if provisional {
                g.observe(&[bare_sighting(&g, b)]).unwrap();
            }
            let ev = g.observe(&[bare_sighting(&g, b)]).unwrap();
            assert!(matches!(ev[..], [Event::Born { .. }]), "{mode:?} provisional {provisional}: {ev:?}");
            assert_eq!(g.landmark_count(), 2);
        }
    }
}

/// Every invalid config field is refused with `InvalidConfig { field }` naming it.
#[test]
fn every_invalid_config_field_is_refused_by_name() {
    let base = Config::default();
    base.validate().unwrap();
    type Edit = Box<dyn Fn(&mut Config)>;
    let noise = |f: fn(&mut NoiseConfig, f64), v: f64| -> Edit { Box::new(move |c: &mut Config| f(&mut c.noise, v)) };
    let sensor =
        |f: fn(&mut SensorConfig, f64), v: f64| -> Edit { Box::new(move |c: &mut Config| f(&mut c.sensor, v)) };
    let assoc = |f: fn(&mut AssociationConfig, f64), v: f64| -> Edit {
        Box::new(move |c: &mut Config| f(&mut c.association, v))
    };
    let mut cases: Vec<(&str, Edit)> = Vec::new();
    for v in [-1e-3, f64::NAN, f64::INFINITY] {
        cases.push(("along_track", noise(|n, v| n.along_track = v, v)));
        cases.push(("cross_track", noise(|n, v| n.cross_track = v, v)));
        cases.push(("heading_per_metre", noise(|n, v| n.heading_per_metre = v, v)));
        cases.push(("heading_per_radian", noise(|n, v| n.heading_per_radian = v, v)));
        cases.push(("existence_hit", assoc(|a, v| a.existence_hit = v, v)));
        cases.push(("existence_miss", assoc(|a, v| a.existence_miss = v, v)));
        cases.push(("view_margin_range", assoc(|a, v| a.view_margin_range = v, v)));
        cases.push(("view_margin_angle", assoc(|a, v| a.view_margin_angle = v, v)));
    }
    // σ ≤ 0 (and non-finite).
    for v in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        cases.push(("sigma_r", noise(|n, v| n.sigma_r = v, v)));
        cases.push(("sigma_phi", noise(|n, v| n.sigma_phi = v, v)));
        cases.push(("max_range", sensor(|s, v| s.max_range = v, v)));
        cases.push(("max_dt", Box::new(move |c: &mut Config| c.max_dt = v)));
    }
    for v in [0.0, -1.0, 2.0 * core::f64::consts::PI + 1e-9, f64::NAN] {
        cases.push(("field_of_view", sensor(|s, v| s.field_of_view = v, v)));
    }
    // Probabilities outside (0, 1).
    for v in [0.0, 1.0, -0.5, 1.5, f64::NAN] {
        cases.push(("gate_probability", assoc(|a, v| a.gate_probability = v, v)));
        cases.push(("new_probability", assoc(|a, v| a.new_probability = v, v)));
    }
    // γ_gate ≥ χ²_new.
    cases.push(("gate_probability", assoc(|a, _| (a.gate_probability, a.new_probability) = (0.999, 0.99), 0.0)));
    cases.push(("gate_probability", assoc(|a, _| (a.gate_probability, a.new_probability) = (0.99, 0.99), 0.0)));
    cases.push(("promote_after", Box::new(|c: &mut Config| c.association.promote_after = 0)));
    cases.push(("candidate_window", Box::new(|c: &mut Config| c.association.candidate_window = 0)));
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        cases.push(("existence_initial", assoc(|a, v| a.existence_initial = v, v)));
        cases.push(("existence_max", assoc(|a, v| a.existence_max = v, v)));
        cases.push(("existence_floor", assoc(|a, v| a.existence_floor = v, v)));
    }
    // existence_floor < existence_initial ≤ existence_max.
    cases.push(("existence_initial", assoc(|a, v| a.existence_floor = v, 1.0)));
    cases.push(("existence_initial", assoc(|a, v| a.existence_initial = v, 3.5)));
    cases.push(("initial_pose", Box::new(|c: &mut Config| c.initial_pose[1] = f64::NAN)));
    cases.push(("initial_pose", Box::new(|c: &mut Config| c.initial_pose[2] = f64::INFINITY)));
    // Non-symmetric, non-finite, non-PSD initial covariance.
    cases.push(("initial_covariance", Box::new(|c: &mut Config| c.initial_covariance[(0, 1)] = 1e-6)));
    cases.push(("initial_covariance", Box::new(|c: &mut Config| c.initial_covariance[(2, 2)] = f64::NAN)));
    cases.push((
        "initial_covariance",
        Box::new(|c: &mut Config| c.initial_covariance = Matrix3::from_diagonal(&Vector3::new(0.01, -1e-6, 0.01))),
    ));
    cases.push((
        "initial_covariance",
        Box::new(|c: &mut Config| {
            // Positive diagonal, symmetric, but indefinite: eigenvalues 0.02 and −0.01.
            c.initial_covariance = Matrix3::new(0.005, 0.015, 0.0, 0.015, 0.005, 0.0, 0.0, 0.0, 0.01)
        }),
    ));
    cases.push(("max_landmarks", Box::new(|c: &mut Config| c.max_landmarks = 0)));
    // So large that the size of Σ at the cap, (3+2N)(4+2N)/2 entries, overflows usize.
    cases.push(("max_landmarks", Box::new(|c: &mut Config| c.max_landmarks = usize::MAX)));
    cases.push(("max_landmarks", Box::new(|c: &mut Config| c.max_landmarks = usize::MAX / 2 - 1)));
    cases.push(("max_landmarks", Box::new(|c: &mut Config| c.max_landmarks = 1usize << (usize::BITS / 2))));
    assert!(cases.len() > 70, "{}", cases.len());
    for (field, edit) in &cases {
        let mut c = base.clone();
        edit(&mut c);
        let err = c.validate().expect_err(field);
        assert!(
            matches!(&err, SlamError::InvalidConfig { field: f, .. } if f == field),
            "expected InvalidConfig {{ field: {field} }}, got {err:?} for {c:?}"
        );
        assert!(err.to_string().contains(field), "{err}");
        assert_eq!(EkfSlam::new(c.clone()).err(), Some(err.clone()));
        // from_state validates the config too.
        let mut state = EkfSlam::new(base.clone()).unwrap().export_state();
        state.config = c;
        assert_eq!(EkfSlam::from_state(state).err(), Some(err));
    }
    // Zero noise is allowed where the domain is [0, ∞), and the boundaries hold.
    let mut c = base.clone();
    c.noise.along_track = 0.0;
    c.association.existence_miss = 0.0;
    c.sensor.field_of_view = 2.0 * core::f64::consts::PI;
    c.initial_covariance = Matrix3::zeros();
    c.validate().unwrap();
    // A large but addressable cap is valid, and a birth under it reserves only what it needs.
    let big = (1usize << (usize::BITS / 2 - 2)) / 2;
    let mut f = EkfSlam::new(Config { max_landmarks: big, ..base.clone() }).unwrap();
    f.observe(&[Feature::known(2.0, 0.1, 1)]).unwrap();
    assert!(f.covariance_capacity_bytes() < 1 << 20, "{}", f.covariance_capacity_bytes());
}

/// An error in the middle of a run leaves a filter that continues exactly as one that
/// never saw the bad call.
#[test]
fn a_failed_call_is_invisible_to_the_rest_of_the_run() {
    let mut a = busy_filter(Config::default());
    let mut b = a.clone();
    for step in 0..20 {
        let z = [Feature::known(2.0 + 0.01 * step as f64, 0.3, 10), Feature::bare(1.0, -1.2)];
        let bad = [Feature::known(2.0, 0.3, 10), Feature::bare(f64::NAN, 0.0)];
        assert!(b.predict(0.1, f64::NAN, 0.1).is_err());
        assert!(b.observe(&bad).is_err());
        assert!(b.retire_landmark(9999).is_err());
        a.predict(0.1, 0.05, 0.1).unwrap();
        b.predict(0.1, 0.05, 0.1).unwrap();
        assert_eq!(a.observe(&z).unwrap(), b.observe(&z).unwrap());
        assert!(a == b, "step {step}");
    }
    let _: Option<FilterState> = None;
}
