//! The ±π seam: bearings and headings that cross it must give small innovations, and
//! unknown-correspondence association across it must not duplicate landmarks.

mod common;

use common::{gauss, max_abs_diff, Rng};

use core::f64::consts::PI;

use ekf_slam::filter::models::{expected_measurement, motion};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Event, Feature};
use nalgebra::{Vector2, Vector3};

/// A standard normal draw (Box–Muller), deterministic for a seeded generator.
/// Sees a landmark at bearing `seen` after it was born at `predicted`, both near the seam.
fn seam_update(known: bool, heading: f64, predicted: f64, seen: f64) -> (EkfSlam, EkfSlam, Event) {
    let config = Config {
        initial_pose: Vector3::new(0.5, -0.25, heading),
        sensor: ekf_slam::filter::SensorConfig { max_range: 5.0, field_of_view: 2.0 * PI },
        ..Config::default()
    };
    let mut f = EkfSlam::new(config).unwrap();
    // Birth by a known id in both cases (the bare case then associates against it).
    f.observe(&[Feature::known(2.0, predicted, 1)]).unwrap();
    let em = expected_measurement(&f.pose(), &f.landmark_mean(0).unwrap()).unwrap();
    assert!((em.z_hat[1] - predicted).abs() < 1e-12, "ẑ = {}", em.z_hat[1]);
    let before = f.clone();
    let feature = if known { Feature::known(2.0, seen, 1) } else { Feature::bare(2.0, seen) };
    let events = f.observe(&[feature]).unwrap();
    assert_eq!(events.len(), 1);
    (before, f, events[0])
}

#[test]
fn a_bearing_just_above_minus_pi_against_a_prediction_just_below_plus_pi() {
    // Predicted π − 0.02, seen −π + 0.01: the innovation is +0.03 rad, not −2π + 0.03.
    for heading in [0.0, 0.7, PI - 1e-3, -PI + 1e-3] {
        for known in [true, false] {
            let (before, after, event) = seam_update(known, heading, PI - 0.02, -PI + 0.01);
            let Event::Matched { landmark: 1, nis } = event else { panic!("{event:?}") };
            // The NIS of a 0.03 rad innovation on the bearing's S.
            let pose = before.pose();
            let lm = before.landmark_mean(0).unwrap();
            let em = expected_measurement(&pose, &lm).unwrap();
            let h = em.jacobian;
            let idx = [0, 1, 2, 3, 4];
            let block = nalgebra::Matrix5::from_fn(|r, c| before.covariance_entry(idx[r], idx[c]).unwrap());
            let s = h * block * h.transpose() + before.config().noise.measurement_covariance();
            let nu = Vector2::new(0.0, 0.03);
            let expect = nu.dot(&(s.try_inverse().unwrap() * nu));
            assert!((nis - expect).abs() < 1e-6 * expect, "heading {heading}: NIS {nis} vs {expect}");
            assert!(nis < 1.0, "NIS {nis}: the 2π was not wrapped away");
            // The mean moves by a fraction of 0.03 rad × 2 m, not by metres.
            let dmu: f64 = after
                .mean()
                .iter()
                .zip(before.mean())
                .enumerate()
                .map(|(i, (a, b))| if i == 2 { wrap_angle(a - b).abs() } else { (a - b).abs() })
                .fold(0.0, f64::max);
            assert!(dmu > 1e-4 && dmu < 0.06, "heading {heading}: |Δμ| = {dmu}");
            assert!(after.pose()[2] > -PI && after.pose()[2] <= PI);
            // The landmark moved towards where it was seen: across the seam, not around the circle.
            let seen_at = before.pose()[2] - PI + 0.01;
            let toward = Vector2::new(seen_at.cos(), seen_at.sin()) * 2.0
                + Vector2::new(before.pose()[0], before.pose()[1])
                - before.landmark_mean(0).unwrap();
            let moved = after.landmark_mean(0).unwrap() - before.landmark_mean(0).unwrap();
            assert!(moved.dot(&toward) > 0.0, "moved {moved:?}, toward {toward:?}");
        }
    }
    // Mirror image: predicted −π + 0.02, seen π − 0.01, innovation −0.03.
    let (_, _, event) = seam_update(false, 0.3, -PI + 0.02, PI - 0.01);
    let Event::Matched { landmark: 1, nis } = event else { panic!("{event:?}") };
    assert!(nis < 1.0, "{nis}");
}

/// Noisy range–bearing sightings of every beacon within range, bearing wrapped.
fn sense(truth: &Vector3<f64>, beacons: &[Vector2<f64>], rng: &mut Rng, max_range: f64) -> Vec<Feature> {
    let mut out = Vec::new();
    for b in beacons {
        let em = expected_measurement(truth, b).unwrap();
        if em.z_hat[0] <= max_range {
            out.push(Feature::bare(em.z_hat[0] + 0.1 * gauss(rng), wrap_angle(em.z_hat[1] + 0.05 * gauss(rng))));
        }
    }
    out
}

#[test]
fn circling_across_the_seam_with_unknown_correspondences_never_duplicates_a_landmark() {
    // The robot circles (radius v/ω = 2 m about (0, 2)) for five laps; its heading crosses
    // ±π once a lap, and each beacon outside the circle sweeps through every relative
    // bearing, crossing the ±π seam behind the robot once a lap.
    let beacons = [Vector2::new(3.5, 2.0), Vector2::new(-3.0, 3.5), Vector2::new(0.5, -1.8), Vector2::new(-1.0, 5.5)];
    let config = Config {
        sensor: ekf_slam::filter::SensorConfig { max_range: 8.0, field_of_view: 2.0 * PI },
        ..Config::default()
    };
    let mut f = EkfSlam::new(config).unwrap();
    let mut rng = Rng::new(7);
    let (v, omega, dt) = (0.5, 0.25, 0.1);
    let steps = (5.0 * 2.0 * PI / (omega * dt)) as usize;
    let mut truth = Vector3::zeros();
    let (mut heading_crossings, mut seam_matches, mut born) = (0, 0, 0);
    let mut seam_crossings = vec![0usize; beacons.len()];
    let mut last_bearing = vec![0.0f64; beacons.len()];
    for step in 0..steps {
        if step > 0 {
            // Odometry noise on the commanded control.
            let (vn, wn) = (v * (1.0 + 0.02 * gauss(&mut rng)), omega + 0.01 * gauss(&mut rng));
            let next = motion(&truth, vn, wn, dt);
            if (next[2] - truth[2]).abs() > PI {
                heading_crossings += 1;
            }
            truth = next;
            f.predict(v, omega, dt).unwrap();
        }
        for (k, b) in beacons.iter().enumerate() {
            let bearing = expected_measurement(&truth, b).unwrap().z_hat[1];
            if step > 0 && (bearing - last_bearing[k]).abs() > PI {
                seam_crossings[k] += 1;
            }
            last_bearing[k] = bearing;
        }
        let features = sense(&truth, &beacons, &mut rng, 8.0);
        let events = f.observe(&features).unwrap();
        for (feature, e) in features.iter().zip(&events) {
            match e {
                Event::Matched { .. } if feature.bearing.abs() > PI - 0.2 => seam_matches += 1,
                Event::Born { .. } => born += 1,
                Event::Retired { landmark } => panic!("step {step}: landmark {landmark} retired"),
                _ => {}
            }
        }
        assert!(f.landmark_count() <= beacons.len(), "step {step}: {} landmarks", f.landmark_count());
        assert!(f.pose()[2] > -PI && f.pose()[2] <= PI);
    }
    assert_eq!(f.landmark_count(), beacons.len());
    assert_eq!(born, beacons.len());
    // The run really exercised the seam.
    assert!(heading_crossings >= 4, "heading crossed ±π {heading_crossings} times");
    for (k, c) in seam_crossings.iter().enumerate() {
        assert!(*c >= 4, "beacon {k} crossed the bearing seam {c} times");
    }
    assert!(seam_matches > 100, "only {seam_matches} matches within 0.2 rad of the seam");
    // Each estimate sits on its own beacon (the map is in the frame of the start pose).
    let mut used = vec![false; beacons.len()];
    for j in 0..f.landmark_count() {
        let m = f.landmark_mean(j).unwrap();
        let (k, d) =
            beacons.iter().enumerate().map(|(k, b)| (k, (b - m).norm())).min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        assert!(d < 0.5, "landmark {j} at {m:?} is {d} m from beacon {k}");
        assert!(!used[k], "two landmarks on beacon {k}");
        used[k] = true;
    }
}

/// A caller's bearing need not be wrapped: φ + 2πk is the same direction, for a birth and
/// for an update, and every angle the filter stores stays in (−π, π].
#[test]
fn unwrapped_input_bearings_are_the_same_direction() {
    let run = |k: f64| {
        let mut f = EkfSlam::new(Config::default()).unwrap();
        f.observe(&[Feature::known(2.0, 0.4 + 2.0 * PI * k, 1), Feature::bare(1.5, -0.7 + 2.0 * PI * k)]).unwrap();
        f.predict(0.3, 0.1, 0.5).unwrap();
        let events = f.observe(&[Feature::known(1.9, 0.3 + 2.0 * PI * k, 1)]).unwrap();
        assert!(matches!(events[..], [Event::Matched { landmark: 1, nis }] if nis.is_finite()), "k = {k}: {events:?}");
        f
    };
    let reference = run(0.0);
    for k in [1.0, -1.0, 3.0, -7.0] {
        let f = run(k);
        let d = max_abs_diff(f.mean(), reference.mean());
        assert!(d < 1e-12, "k = {k}: μ differs by {d:e}");
        let d = (f.covariance() - reference.covariance()).abs().max();
        assert!(d < 1e-12, "k = {k}: Σ differs by {d:e}");
        assert!(f.pose()[2] > -PI && f.pose()[2] <= PI);
        let c = &f.candidates()[0];
        assert!((c.position - reference.candidates()[0].position).norm() < 1e-12);
    }
}
