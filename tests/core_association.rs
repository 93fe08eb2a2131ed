//! Unknown-correspondence association (D5): the χ²(2) gates, the no-man's-land between
//! them, maximum likelihood with and without log det S, the provisional list, and
//! existence-driven retirement.

mod common;

use common::{bits, expected_sighting, gauss, imported, uniform, Rng};

use core::f64::consts::PI;

use ekf_slam::filter::models::expected_measurement;
use ekf_slam::filter::{landmark_index, AssociationConfig, SensorConfig};
use ekf_slam::math::wrap_angle;
use ekf_slam::{Config, EkfSlam, Event, Feature};
use nalgebra::{DMatrix, Matrix2, Matrix5, Vector2, Vector3};

/// ẑ and S of landmark j, computed from the public accessors.
fn predicted(f: &EkfSlam, j: usize) -> (Vector2<f64>, Matrix2<f64>) {
    let em = expected_measurement(&f.pose(), &f.landmark_mean(j).unwrap()).unwrap();
    let l = landmark_index(j);
    let idx = [0, 1, 2, l, l + 1];
    let block = Matrix5::from_fn(|r, c| f.covariance_entry(idx[r], idx[c]).unwrap());
    (em.z_hat, em.jacobian * block * em.jacobian.transpose() + f.config().noise.measurement_covariance())
}

// ------------------------------------------------------------------------- gates

#[test]
fn the_gates_are_chi_square_two_quantiles() {
    // The χ²(2) CDF is 1 − e^{−x/2}, so its quantile is −2 ln(1 − p) in closed form.
    for p in [0.05, 0.5, 0.9, 0.95, 0.99, 0.995, 0.999, 0.9999, 0.999999] {
        let config = Config {
            association: AssociationConfig { gate_probability: p / 2.0, new_probability: p, ..Default::default() },
            ..Config::default()
        };
        let closed = -2.0 * (1.0 - p).ln();
        let q = config.new_threshold();
        // statrs inverts the CDF numerically: 1e-15 relative at the default probabilities,
        // 1.4e-12 at p = 1 − 1e-6.
        assert!((q - closed).abs() <= 1e-10 * closed, "p = {p}: {q} vs {closed}");
        let closed = -2.0 * (1.0 - p / 2.0).ln();
        assert!((config.gate() - closed).abs() <= 1e-10 * closed, "p/2 = {}: {} vs {closed}", p / 2.0, config.gate());
        let f = EkfSlam::new(config.clone()).unwrap();
        assert_eq!(f.gate(), config.gate());
        assert_eq!(f.new_threshold(), config.new_threshold());
    }
    // The defaults: 0.99 → 9.2103, 0.999 → 13.8155.
    let f = EkfSlam::new(Config::default()).unwrap();
    assert!((f.gate() - 9.2103).abs() < 5e-5, "{}", f.gate());
    assert!((f.new_threshold() - 13.8155).abs() < 5e-5, "{}", f.new_threshold());
    assert!((f.gate() + 2.0 * 0.01f64.ln()).abs() < 1e-12);
    assert!((f.new_threshold() + 2.0 * 0.001f64.ln()).abs() < 1e-12);
}

/// A filter with one landmark (known id 5, so no existence bookkeeping) after a few
/// frames, and the range offset that puts a bare feature at Mahalanobis distance `pi`.
fn one_landmark(provisional: bool) -> EkfSlam {
    let config = Config { association: AssociationConfig { provisional, ..Default::default() }, ..Config::default() };
    let mut f = EkfSlam::new(config).unwrap();
    f.observe(&[Feature::known(2.0, 0.4, 5)]).unwrap();
    f.predict(0.2, 0.1, 0.5).unwrap();
    f.observe(&[Feature::known(1.95, 0.33, 5)]).unwrap();
    f
}

fn feature_at_distance(f: &EkfSlam, pi: f64) -> Feature {
    let (z_hat, s) = predicted(f, 0);
    // ν = (a, 0): π = a² (S⁻¹)₀₀.
    let a = (pi / s.try_inverse().unwrap()[(0, 0)]).sqrt();
    Feature::bare(z_hat[0] + a, z_hat[1])
}

#[test]
fn a_feature_between_the_gates_is_rejected_and_changes_nothing() {
    let f = one_landmark(true);
    let (gate, new) = (f.gate(), f.new_threshold());
    for pi in [gate + 1e-6, 0.5 * (gate + new), new - 1e-6] {
        assert!(gate < pi && pi < new);
        let mut g = f.clone();
        let events = g.observe(&[feature_at_distance(&f, pi)]).unwrap();
        let [Event::Rejected { nis }] = events[..] else { panic!("π = {pi}: {events:?}") };
        assert!((nis - pi).abs() < 1e-9 * pi, "reported π {nis} vs constructed {pi}");
        assert_eq!(bits(g.mean()), bits(f.mean()), "μ changed");
        assert_eq!(bits(g.packed_covariance()), bits(f.packed_covariance()), "Σ changed");
        assert_eq!(g.landmark_ids(), f.landmark_ids());
        assert_eq!(g.candidates(), f.candidates(), "a rejected feature went on the provisional list");
    }
    // Just inside the gate: matched. Just past χ²_new: a candidate (list on) and again no
    // change to μ or Σ; with the list off, a birth.
    let mut g = f.clone();
    let events = g.observe(&[feature_at_distance(&f, gate - 1e-6)]).unwrap();
    assert!(matches!(events[..], [Event::Matched { landmark: 5, nis }] if (nis - (gate - 1e-6)).abs() < 1e-8));
    assert_ne!(bits(g.mean()), bits(f.mean()));
    let mut g = f.clone();
    let events = g.observe(&[feature_at_distance(&f, new + 1e-6)]).unwrap();
    assert!(matches!(events[..], [Event::Candidate { .. }]), "{events:?}");
    assert_eq!(bits(g.mean()), bits(f.mean()));
    assert_eq!(bits(g.packed_covariance()), bits(f.packed_covariance()));
    assert_eq!(g.candidates().len(), 1);
    let f = one_landmark(false);
    let mut g = f.clone();
    let events = g.observe(&[feature_at_distance(&f, f.new_threshold() + 1e-6)]).unwrap();
    assert!(matches!(events[..], [Event::Born { .. }]), "{events:?}");
    assert_eq!(g.landmark_count(), 2);
}

/// The chapter's D5 step 2: a fresh landmark with a huge S wins the π contest against a
/// mature one that is genuinely closer; adding log det S gives the likelihood back.
#[test]
fn log_det_s_lets_the_mature_landmark_win() {
    let make = |use_log_det: bool| {
        let config = Config {
            association: AssociationConfig { use_log_det, ..Default::default() },
            initial_covariance: nalgebra::Matrix3::from_diagonal(&Vector3::new(1e-4, 1e-4, 1e-6)),
            ..Config::default()
        };
        // Mature landmark 0 at (2, 0), variance 1e-3; fresh landmark 1 at (2, 0.8), variance 1.
        let diag = [1e-4, 1e-4, 1e-6, 1e-3, 1e-3, 1.0, 1.0];
        let dense = DMatrix::from_fn(7, 7, |i, j| if i == j { diag[i] } else { 0.0 });
        imported(config, vec![0.0, 0.0, 0.0, 2.0, 0.0, 2.0, 0.8], &dense)
    };
    // A feature 0.12 m from the mature landmark (towards the fresh one).
    let f = make(true);
    let (r, b) = expected_sighting(&f, Vector2::new(2.0, 0.12));
    let pis: Vec<f64> = (0..2)
        .map(|j| {
            let (z_hat, s) = predicted(&f, j);
            let nu = Vector2::new(r - z_hat[0], wrap_angle(b - z_hat[1]));
            nu.dot(&(s.try_inverse().unwrap() * nu))
        })
        .collect();
    let log_dets: Vec<f64> = (0..2).map(|j| predicted(&f, j).1.determinant().ln()).collect();
    // The set-up really is the chapter's trap: both inside the gate, the fresh one closer in π,
    // the mature one more likely.
    assert!(pis[0] < f.gate() && pis[1] < pis[0], "{pis:?}");
    assert!(pis[0] + log_dets[0] < pis[1] + log_dets[1]);
    let mut with = make(true);
    let events = with.observe(&[Feature::bare(r, b)]).unwrap();
    assert!(matches!(events[..], [Event::Matched { landmark: 0, nis }] if (nis - pis[0]).abs() < 1e-9), "{events:?}");
    let mut without = make(false);
    let events = without.observe(&[Feature::bare(r, b)]).unwrap();
    assert!(matches!(events[..], [Event::Matched { landmark: 1, nis }] if (nis - pis[1]).abs() < 1e-9), "{events:?}");
}

// ------------------------------------------------------------------------- provisional list

#[test]
fn a_feature_seen_promote_after_times_is_born_on_the_last_sighting() {
    for promote_after in [2u32, 3, 5] {
        let config =
            Config { association: AssociationConfig { promote_after, ..Default::default() }, ..Config::default() };
        let mut f = EkfSlam::new(config).unwrap();
        let mut rng = Rng::new(promote_after as u64);
        let beacon = Vector2::new(1.8, 0.9);
        for k in 1..=promote_after {
            f.predict(0.1, 0.1, 0.2).unwrap();
            let (r, b) = expected_sighting(&f, beacon);
            let events = f.observe(&[Feature::bare(r + 0.05 * gauss(&mut rng), b + 0.02 * gauss(&mut rng))]).unwrap();
            if k < promote_after {
                assert!(matches!(events[..], [Event::Candidate { candidate: 0 }]), "sighting {k}: {events:?}");
                assert_eq!(f.candidates().len(), 1);
                assert_eq!(f.candidates()[0].sightings, k);
                assert_eq!(f.landmark_count(), 0, "the shadow map must not touch the state");
                assert_eq!(f.dim(), 3);
            } else {
                assert!(matches!(events[..], [Event::Born { landmark: 0 }]), "sighting {k}: {events:?}");
                assert!(f.candidates().is_empty());
                assert_eq!(f.landmark_count(), 1);
                assert!((f.landmark_mean(0).unwrap() - beacon).norm() < 0.3);
            }
        }
    }
}

#[test]
fn stale_candidates_expire_after_the_window() {
    let mut f = EkfSlam::new(Config::default()).unwrap();
    let window = f.config().association.candidate_window as u64;
    f.observe(&[Feature::bare(2.0, 0.5)]).unwrap();
    f.observe(&[Feature::bare(2.0, 0.5)]).unwrap();
    assert_eq!(f.candidates().len(), 1);
    assert_eq!(f.candidates()[0].sightings, 2);
    let first = f.candidates()[0].first_frame;
    while f.frame() < first + window - 1 {
        f.observe(&[]).unwrap();
        assert_eq!(f.candidates().len(), 1, "frame {}", f.frame());
    }
    f.observe(&[]).unwrap();
    assert!(f.candidates().is_empty(), "frame {}: {:?}", f.frame(), f.candidates());
    // A third sighting now starts over instead of promoting.
    let events = f.observe(&[Feature::bare(2.0, 0.5)]).unwrap();
    assert!(matches!(events[..], [Event::Candidate { .. }]), "{events:?}");
    assert_eq!(f.landmark_count(), 0);
}

/// Clutter that does not repeat in the same place never reaches the state; real
/// beacons seen every frame alongside it are born exactly once each.
#[test]
fn one_off_clutter_is_never_promoted() {
    let config = Config { sensor: SensorConfig { max_range: 4.0, field_of_view: PI }, ..Config::default() };
    let window = config.association.candidate_window as usize;
    let mut f = EkfSlam::new(config.clone()).unwrap();
    let mut rng = Rng::new(11);
    let beacons = [Vector2::new(2.0, 2.5), Vector2::new(-1.5, 2.0), Vector2::new(1.0, 4.5)];
    // The robot circles (radius 2 m about (0, 2)); the truth is its noiseless path.
    let (v, omega, dt) = (0.4, 0.2, 0.2);
    let mut truth = Vector3::zeros();
    let mut recent: Vec<Vec<Vector2<f64>>> = Vec::new();
    let (mut born, mut clutter_seen, mut clutter_candidates) = (0, 0, 0);
    for step in 0..600 {
        if step > 0 {
            truth = ekf_slam::filter::models::motion(&truth, v, omega, dt);
            f.predict(v, omega, dt).unwrap();
        }
        let mut features = Vec::new();
        for b in &beacons {
            let em = expected_measurement(&truth, b).unwrap();
            if em.z_hat[0] < 4.0 && em.z_hat[1].abs() < 0.5 * PI {
                features
                    .push(Feature::bare(em.z_hat[0] + 0.05 * gauss(&mut rng), em.z_hat[1] + 0.02 * gauss(&mut rng)));
            }
        }
        let beacon_features = features.len();
        // One or two clutter points in the footprint, never within 1.5 m of a beacon or
        // of any clutter point of the last `window` frames: one-off by construction.
        let mut this_frame = Vec::new();
        let count = 1 + (rng.next_u64() % 2) as usize;
        let mut tries = 0;
        while this_frame.len() < count && tries < 1000 {
            tries += 1;
            let (r, b) = (uniform(&mut rng, 0.5, 3.9), uniform(&mut rng, -1.5, 1.5));
            let a = truth[2] + b;
            let p = Vector2::new(truth[0] + r * a.cos(), truth[1] + r * a.sin());
            let far = |q: &Vector2<f64>| (q - p).norm() > 1.5;
            if beacons.iter().all(far) && recent.iter().flatten().all(far) && this_frame.iter().all(far) {
                this_frame.push(p);
                features.push(Feature::bare(r, b));
            }
        }
        recent.push(this_frame);
        if recent.len() > window {
            recent.remove(0);
        }
        let events = f.observe(&features).unwrap();
        for (k, e) in events.iter().enumerate() {
            if let Event::Born { .. } = e {
                assert!(k < beacon_features, "step {step}: clutter feature promoted: {e:?}");
                born += 1;
            }
            if k >= beacon_features && k < features.len() {
                clutter_seen += 1;
                assert!(!matches!(e, Event::Matched { .. }), "step {step}: clutter matched a landmark");
                if matches!(e, Event::Candidate { .. }) {
                    clutter_candidates += 1;
                }
            }
        }
        // Stale candidates expire, so the list stays bounded.
        assert!(f.candidates().len() <= 2 * window + beacons.len(), "step {step}: {}", f.candidates().len());
        assert!(f.candidates().iter().all(|c| f.frame() - c.first_frame < window as u64));
        assert!(f.landmark_count() <= beacons.len());
    }
    assert_eq!(born, beacons.len());
    assert_eq!(f.landmark_count(), beacons.len());
    assert!(clutter_seen > 400, "{clutter_seen}");
    assert!(clutter_candidates as f64 > 0.95 * clutter_seen as f64, "{clutter_candidates} of {clutter_seen}");
}

// ------------------------------------------------------------------------- existence and retirement

/// How many consecutive misses, starting from `start`, take the log-odds below the floor,
/// with the filter's own arithmetic.
fn misses_to_retire(a: &AssociationConfig, start: f64) -> usize {
    let mut e = start;
    let mut k = 0;
    while e >= a.existence_floor {
        e -= a.existence_miss;
        k += 1;
    }
    k
}

/// Σ with rows and columns l, l+1 deleted.
fn without_pair(s: &DMatrix<f64>, l: usize) -> DMatrix<f64> {
    let keep: Vec<usize> = (0..s.nrows()).filter(|&i| i != l && i != l + 1).collect();
    DMatrix::from_fn(keep.len(), keep.len(), |i, j| s[(keep[i], keep[j])])
}

#[test]
fn a_landmark_missed_while_in_view_is_retired_and_nothing_else_moves() {
    let config = Config { sensor: SensorConfig { max_range: 3.0, field_of_view: PI }, ..Config::default() };
    let a = config.association;
    let mut f = EkfSlam::new(config.clone()).unwrap();
    // A in plain view; B in view; C observable but 2.85 m away, beyond the 0.3 m range
    // margin, so never *expected*; D at bearing 1.48 rad, inside the π field of view but
    // beyond its 0.15 rad margin. A known landmark K (named by the caller) is in view too.
    let world = [Vector2::new(2.0, 0.5), Vector2::new(1.0, -1.2), Vector2::new(2.85, 0.0), Vector2::new(0.2, 1.8)];
    let (ra, ba) = expected_sighting(&f, Vector2::new(1.2, 0.8));
    let known = Feature::known(ra, ba, 900);
    let all = |f: &EkfSlam, which: &[usize]| -> Vec<Feature> {
        which.iter().map(|&k| expected_sighting(f, world[k])).map(|(r, b)| Feature::bare(r, b)).collect()
    };
    assert!(
        expected_sighting(&f, world[3]).1 > PI / 2.0 - a.view_margin_angle
            && expected_sighting(&f, world[3]).1 < PI / 2.0
    );
    for _ in 0..a.promote_after {
        let mut frame = all(&f, &[0, 1, 2, 3]);
        frame.push(known);
        f.observe(&frame).unwrap();
    }
    assert_eq!(f.landmark_count(), 5, "{:?}", f.landmark_ids());
    let id_a = f.landmark_ids()[f.landmark_ids().len() - 4];
    let slot_a = f.index_of(id_a).unwrap();
    assert!((f.landmark_mean(slot_a).unwrap() - world[0]).norm() < 1e-9);
    let ids = f.landmark_ids();
    let slots: Vec<usize> = ids.iter().map(|&id| f.index_of(id).unwrap()).collect();
    assert!((0..f.landmark_count()).all(|j| f.expected_in_view(j) == [true, true, true, false, false][j]));
    // Matched every frame, existence climbs by Δ⁺ and is capped.
    for frame in 0..10 {
        let before = f.existence(slot_a).unwrap();
        f.observe(&all(&f, &[0, 1, 2, 3])).unwrap();
        let expect = (before + a.existence_hit).min(a.existence_max);
        assert_eq!(f.existence(slot_a).unwrap(), expect, "frame {frame}");
    }
    assert_eq!(f.existence(slot_a).unwrap(), a.existence_max);
    // Now A is no longer detected, though it is in view.
    let k = misses_to_retire(&a, a.existence_max);
    assert!(k as f64 <= (a.existence_max - a.existence_floor) / a.existence_miss + 1.0, "unbounded: {k}");
    let mut expect_existence = a.existence_max;
    for miss in 1..k {
        let others_before: Vec<f64> = (0..f.landmark_count()).map(|j| f.existence(j).unwrap()).collect();
        let events = f.observe(&all(&f, &[1, 2, 3])).unwrap();
        assert!(events.iter().all(|e| !matches!(e, Event::Retired { .. })), "miss {miss}: retired early");
        expect_existence -= a.existence_miss;
        assert_eq!(f.existence(slot_a).unwrap(), expect_existence, "miss {miss}");
        // C and D were matched; K (named by the caller) has no existence bookkeeping.
        assert_eq!(f.existence(slots[0]).unwrap(), others_before[0]);
    }
    // The k-th miss: an empty frame (no update at all), so Σ and μ can be compared bit for bit.
    let sigma = f.covariance();
    let mu = f.mean().to_vec();
    let existence_before: Vec<f64> = (0..f.landmark_count()).map(|j| f.existence(j).unwrap()).collect();
    let events = f.observe(&[]).unwrap();
    assert_eq!(events, vec![Event::Retired { landmark: id_a }]);
    let l = landmark_index(slot_a);
    assert_eq!(f.dim(), sigma.nrows() - 2);
    let expect = without_pair(&sigma, l);
    assert_eq!(bits(f.covariance().as_slice()), bits(expect.as_slice()), "a block other than A's changed");
    let mut expect_mu = mu.clone();
    expect_mu.drain(l..l + 2);
    assert_eq!(bits(f.mean()), bits(&expect_mu));
    // Ids survive; the later slots moved down by one.
    let mut expect_ids = ids.clone();
    expect_ids.remove(slot_a);
    assert_eq!(f.landmark_ids(), expect_ids);
    assert_eq!(f.index_of(id_a), None);
    // B was expected and missed in the empty frame; C and D were not expected; K is the caller's.
    for (old, &id) in ids.iter().enumerate() {
        let Some(j) = f.index_of(id) else { continue };
        let expect = if old == slot_a + 1 { existence_before[old] - a.existence_miss } else { existence_before[old] };
        assert_eq!(f.existence(j).unwrap(), expect, "landmark {id}");
    }
}

#[test]
fn retire_landmark_deletes_exactly_two_rows_and_columns() {
    let mut f = EkfSlam::new(Config::default()).unwrap();
    for (id, (r, b)) in [(40u32, (1.0, 0.2)), (41, (2.0, -0.5)), (42, (1.5, 1.0)), (43, (2.5, 0.0))] {
        f.observe(&[Feature::known(r, b, id)]).unwrap();
        f.predict(0.2, 0.3, 0.2).unwrap();
    }
    for step in 0..5 {
        let frame: Vec<Feature> = [40u32, 41, 42, 43]
            .iter()
            .map(|&id| {
                let (r, b) = expected_sighting(&f, f.landmark_mean(f.index_of(id).unwrap()).unwrap());
                Feature::known(r + 0.01 * (step as f64 - 2.0), b, id)
            })
            .collect();
        f.observe(&frame).unwrap();
    }
    for victim in [41u32, 43, 40] {
        let slot = f.index_of(victim).unwrap();
        let sigma = f.covariance();
        let mut mu = f.mean().to_vec();
        let touched = f.entries_touched();
        f.retire_landmark(victim).unwrap();
        let l = landmark_index(slot);
        assert_eq!(bits(f.covariance().as_slice()), bits(without_pair(&sigma, l).as_slice()));
        mu.drain(l..l + 2);
        assert_eq!(bits(f.mean()), bits(&mu));
        assert_eq!(f.index_of(victim), None);
        assert!(f.entries_touched() >= touched);
        assert!(f.retire_landmark(victim).is_err());
    }
    assert_eq!(f.landmark_ids(), vec![42]);
    // The survivor still answers to its id.
    let (r, b) = expected_sighting(&f, f.landmark_mean(0).unwrap());
    let events = f.observe(&[Feature::known(r, b, 42)]).unwrap();
    assert!(matches!(events[..], [Event::Matched { landmark: 42, .. }]));
}

/// With an omnidirectional sensor (field of view 2π) there are no edges to keep a margin
/// from: a landmark behind the robot that stops being seen is missed like any other.
#[test]
fn an_omnidirectional_sensor_expects_landmarks_behind_the_robot() {
    let config = Config { sensor: SensorConfig { max_range: 3.0, field_of_view: 2.0 * PI }, ..Config::default() };
    let a = config.association;
    let mut f = EkfSlam::new(config).unwrap();
    let behind = Vector2::new(-2.0, 0.05);
    let ahead = Vector2::new(2.0, 0.3);
    for _ in 0..a.promote_after {
        let frame: Vec<Feature> =
            [behind, ahead].iter().map(|&p| expected_sighting(&f, p)).map(|(r, b)| Feature::bare(r, b)).collect();
        f.observe(&frame).unwrap();
    }
    assert_eq!(f.landmark_count(), 2);
    assert!(expected_sighting(&f, behind).1.abs() > PI - a.view_margin_angle);
    assert!(f.expected_in_view(0) && f.expected_in_view(1));
    let id = f.landmark_ids()[0];
    let k = misses_to_retire(&a, a.existence_initial);
    for miss in 1..=k {
        let events =
            f.observe(&[Feature::bare(expected_sighting(&f, ahead).0, expected_sighting(&f, ahead).1)]).unwrap();
        let retired = events.contains(&Event::Retired { landmark: id });
        assert_eq!(retired, miss == k, "miss {miss} of {k}: {events:?}");
    }
    assert_eq!(f.landmark_count(), 1);
}
