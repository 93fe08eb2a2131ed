//! The labs' public API: validation before construction, snapshots that agree with the
//! filter they describe, and the bookkeeping each widget shows.

use ekf_slam::filter::consistency::mean_chi2_band;
use ekf_slam::filter::landmark_index;
use ekf_slam::labs::{
    self, build_dense_filter, chapter, chi2_2_probability, fit_points, LoopConfig, LoopLab, NeesConfig, NeesLab,
    PoisonedConfig, PoisonedWeb, ScalingConfig, ScalingMeter, ScalingPoint, MAX_SCALING_LANDMARKS,
};
use ekf_slam::sim::WorldConfig;
use ekf_slam::{Event, SlamError};
use nalgebra::Vector3;

fn bad_world() -> WorldConfig {
    WorldConfig { speed: -1.0, ..WorldConfig::default() }
}

fn is_invalid(r: Result<impl Sized, SlamError>, field: &str) -> bool {
    matches!(r, Err(SlamError::InvalidConfig { field: f, .. }) if f == field)
}

#[test]
fn every_lab_refuses_a_bad_config_with_the_field_named() {
    assert!(is_invalid(LoopLab::new(LoopConfig { world: bad_world(), ..LoopConfig::default() }), "speed"));
    assert!(is_invalid(NeesLab::new(NeesConfig { world: bad_world(), ..NeesConfig::default() }), "speed"));
    assert!(is_invalid(NeesLab::new(NeesConfig { runs: 0, ..NeesConfig::default() }), "runs"));
    assert!(is_invalid(NeesLab::new(NeesConfig { laps: f64::NAN, ..NeesConfig::default() }), "laps"));
    assert!(is_invalid(NeesLab::new(NeesConfig { probability: 1.0, ..NeesConfig::default() }), "probability"));
    assert!(is_invalid(PoisonedWeb::new(PoisonedConfig { world: bad_world(), ..PoisonedConfig::default() }), "speed"));
    assert!(is_invalid(PoisonedWeb::new(PoisonedConfig { gate: 0.0, ..PoisonedConfig::default() }), "gate"));
    assert!(is_invalid(
        PoisonedWeb::new(PoisonedConfig { new_over_gate: 1.0, ..PoisonedConfig::default() }),
        "new_over_gate"
    ));
    let counts = |c: Vec<usize>| ScalingConfig { landmark_counts: c, ..ScalingConfig::default() };
    assert!(is_invalid(ScalingMeter::new(counts(vec![8, 0])), "landmark_counts"));
    assert!(is_invalid(ScalingMeter::new(counts(vec![MAX_SCALING_LANDMARKS + 1])), "landmark_counts"));
    assert!(is_invalid(
        ScalingMeter::new(ScalingConfig { updates_per_point: 0, ..ScalingConfig::default() }),
        "updates_per_point"
    ));
    assert!(is_invalid(build_dense_filter(0, 1), "landmark_counts"));
}

#[test]
fn the_loop_lab_snapshot_describes_its_filter() {
    let mut lab = LoopLab::new(LoopConfig::default()).unwrap();
    let s0 = lab.step(0);
    assert_eq!((s0.step, s0.landmark_count), (0, 0));
    assert!(s0.events.is_empty());
    let s = lab.step(lab.world().config().steps_per_lap());
    let f = lab.filter();
    assert_eq!(s.step as f64, chapter::LAP_STEPS.chapter, "one lap is the chapter's 400 steps");
    assert_eq!(s.rejected_frames, 0);
    assert_eq!(s.landmark_count, 8, "one lap sees every beacon");
    let mut ids = f.landmark_ids();
    ids.sort();
    assert_eq!(ids, (0..8).collect::<Vec<u32>>(), "landmark id = beacon index");
    assert_eq!(s.pose, [f.pose()[0], f.pose()[1], f.pose()[2]]);
    let sxx = f.pose_covariance();
    assert_eq!(s.pose_covariance[4], sxx[(1, 1)]);
    assert_eq!(s.pose_sigma_m, (0.5 * (sxx[(0, 0)] + sxx[(1, 1)])).sqrt());
    assert_eq!(s.nees, f.nees(&Vector3::from(s.true_pose)).unwrap());
    // The claimed σ and the RMSE, recomputed by hand.
    let (mut var, mut err) = (0.0, 0.0);
    for (j, id) in f.landmark_ids().into_iter().enumerate() {
        let l = landmark_index(j);
        let b = lab.world().beacons()[id as usize];
        var += f.covariance_entry(l, l).unwrap() + f.covariance_entry(l + 1, l + 1).unwrap();
        err += (f.mean()[l] - b[0]).powi(2) + (f.mean()[l + 1] - b[1]).powi(2);
    }
    assert!((s.claimed_map_sigma_m - (var / 16.0).sqrt()).abs() < 1e-15);
    assert!((s.map_rmse_m - (err / 16.0).sqrt()).abs() < 1e-15);
    assert_eq!(labs::claimed_map_sigma(f), s.claimed_map_sigma_m);
    // Events: every frame's detections were known correspondences: births, then matches.
    let births = s.events.iter().filter(|e| matches!(e, Event::Born { .. })).count();
    assert_eq!(births, 8);
    assert!(s.events.iter().all(|e| matches!(e, Event::Born { .. } | Event::Matched { .. })));
}

#[test]
fn the_diagonal_only_ablation_leaves_no_thread_uncut() {
    let mut lab = LoopLab::new(LoopConfig { diagonal_only: true, ..LoopConfig::default() }).unwrap();
    lab.step(300);
    assert!(lab.diagonal_only());
    let f = lab.filter();
    let n = f.landmark_count();
    assert!(n >= 4);
    for j in 0..n {
        let l = landmark_index(j);
        for c in 0..l {
            assert_eq!(f.covariance_entry(l, c), Some(0.0), "row {l} col {c}");
            assert_eq!(f.covariance_entry(l + 1, c), Some(0.0), "row {} col {c}", l + 1);
        }
        assert!(f.covariance_entry(l, l).unwrap() > 0.0);
    }
    // Switched off, the next updates spin threads again (150 frames reach the next
    // sighting whatever the corridor).
    lab.set_diagonal_only(false);
    lab.step(150);
    let f = lab.filter();
    let threads = (0..f.landmark_count()).any(|j| f.covariance_entry(landmark_index(j), 0).unwrap() != 0.0);
    assert!(threads);
}

#[test]
fn the_nees_lab_mean_is_the_mean_of_its_runs() {
    let config = NeesConfig { runs: 5, laps: 0.3, seed: 9, ..NeesConfig::default() };
    let mut lab = NeesLab::new(config).unwrap();
    assert_eq!(lab.band(), mean_chi2_band(5, 3, 0.95));
    assert_eq!(lab.single_band(), mean_chi2_band(1, 3, 0.95));
    let steps = lab.steps_per_run();
    assert_eq!(steps, (0.3 * WorldConfig::default().steps_per_lap() as f64).ceil() as usize);
    let snap = lab.step(10);
    assert_eq!(snap.steps_done, 10);
    assert_eq!(lab.mean_nees().len(), 10);
    assert!((snap.progress - 10.0 / steps as f64).abs() < 1e-12);
    lab.advance(usize::MAX);
    assert!(lab.is_done());
    assert_eq!(lab.progress(), 1.0);
    assert_eq!(lab.mean_nees().len(), steps);
    assert_eq!(lab.single_run_nees().len(), steps);
    // The last step's mean equals the NEES of the five runs' final states.
    let mut sum = 0.0;
    for r in 0..5 {
        let truth = lab.run_world(r).unwrap().true_pose();
        sum += lab.run_filter(r).unwrap().nees(&truth).unwrap();
    }
    assert!((lab.mean_nees()[steps - 1] - sum / 5.0).abs() < 1e-12);
    assert_eq!(
        *lab.single_run_nees().last().unwrap(),
        lab.filter().nees(&lab.run_world(0).unwrap().true_pose()).unwrap()
    );
    // step(k) with any k, even usize::MAX, finishes and stops.
    let mut again = NeesLab::new(NeesConfig { runs: 5, laps: 0.3, seed: 9, ..NeesConfig::default() }).unwrap();
    assert_eq!(again.step(usize::MAX).steps_done, steps);
    assert_eq!(again.mean_nees(), lab.mean_nees());
    // Advancing a finished lab does nothing.
    let before = lab.mean_nees().to_vec();
    assert_eq!(lab.advance(1000), 1.0);
    assert_eq!(lab.mean_nees(), &before[..]);
}

#[test]
fn the_scaling_meter_builds_dense_filters_by_running_them() {
    let f = build_dense_filter(40, 3).unwrap();
    assert_eq!(f.landmark_count(), 40);
    let c = f.correlation();
    let n = c.nrows();
    let mut strong = 0;
    let mut total = 0;
    for i in 0..n {
        for j in 0..i {
            total += 1;
            assert!(c[(i, j)] != 0.0, "Σ is dense: entry ({i}, {j}) is zero");
            if c[(i, j)].abs() > 0.05 {
                strong += 1;
            }
        }
    }
    assert!(strong as f64 > 0.5 * total as f64, "{strong} of {total} correlations above 0.05");
    let mut t = 0.0;
    let mut clock = || {
        t += 2.5;
        t
    };
    let mut meter =
        ScalingMeter::new(ScalingConfig { landmark_counts: vec![4, 16], updates_per_point: 4, seed: 1 }).unwrap();
    let p = meter.step(&mut clock).unwrap();
    assert_eq!((p.landmarks, p.dim, p.updates), (4, 11, 4));
    assert_eq!(p.entries_per_update, 121);
    assert_eq!(p.entries_per_prediction, 9 + 12 * 4);
    assert_eq!(p.ms_per_update, 2.5 / 4.0);
    assert_eq!(p.covariance_bytes, 11 * 12 / 2 * 8);
    assert_eq!(meter.step(&mut clock).unwrap().landmarks, 16);
    assert!(meter.step(&mut clock).is_none(), "the schedule is done");
    assert_eq!(meter.points().len(), 2);
    assert_eq!(meter.filter().unwrap().landmark_count(), 16);
}

#[test]
fn the_scaling_fit_recovers_a_quadratic() {
    let point = |n: usize, ms: f64| ScalingPoint {
        landmarks: n,
        dim: 3 + 2 * n,
        entries_per_update: 0,
        entries_per_prediction: 0,
        ms_per_update: ms,
        updates: 1,
        covariance_bytes: 0,
    };
    let pts: Vec<_> =
        [10, 20, 40, 80, 160].iter().map(|&n| point(n, 0.5 + 0.01 * n as f64 + 3e-4 * (n * n) as f64)).collect();
    let fit = fit_points(&pts).unwrap();
    assert!((fit.c0 - 0.5).abs() < 1e-9 && (fit.c1 - 0.01).abs() < 1e-11 && (fit.c2 - 3e-4).abs() < 1e-13, "{fit:?}");
    assert!((fit.predict_ms(1000.0) - (0.5 + 10.0 + 300.0)).abs() < 1e-6);
    let pure: Vec<_> = [10, 100, 1000].iter().map(|&n| point(n, 1e-6 * (n * n) as f64)).collect();
    assert!((fit_points(&pure).unwrap().exponent - 2.0).abs() < 1e-12);
    assert!(fit_points(&pts[..2]).is_none(), "a quadratic needs three points");
}

#[test]
fn the_poisoned_web_configures_the_filter_by_probability_and_keeps_honest_books() {
    let config = PoisonedConfig {
        gate: 5.99,
        world: WorldConfig { clutter_rate: 1.0, ..WorldConfig::default() },
        ..PoisonedConfig::default()
    };
    let mut web = PoisonedWeb::new(config).unwrap();
    // γ ↔ p = 1 − e^(−γ/2): the filter's χ²(2) quantile of that p is γ again.
    assert!((web.filter().gate() - 5.99).abs() < 1e-9, "{}", web.filter().gate());
    assert!((web.filter().new_threshold() - 1.5 * 5.99).abs() < 1e-9);
    assert!((chi2_2_probability(9.210340371976184) - 0.99).abs() < 1e-15);
    let mut wrong = 0;
    let mut retired = 0;
    let mut origin = std::collections::HashMap::new();
    // Every feature's event carries its detection's label: the beacons that reached the filter.
    let mut detected = std::collections::BTreeSet::new();
    for _ in 0..10 {
        let s = web.step(60);
        detected.extend(s.events.iter().filter_map(|e| e.beacon));
        for e in &s.events {
            match e.event {
                Event::Born { landmark } => {
                    origin.insert(landmark, e.beacon);
                }
                Event::Matched { landmark, .. } => {
                    assert_eq!(e.wrong, origin[&landmark] != e.beacon);
                    wrong += e.wrong as usize;
                }
                Event::Retired { .. } => retired += 1,
                _ => {}
            }
        }
        assert_eq!(s.wrong_associations, wrong);
        assert_eq!(s.retirements, retired);
        assert_eq!(s.landmark_count, web.filter().landmark_count());
        assert_eq!(s.candidate_count, web.filter().candidates().len());
    }
    let s = web.snapshot();
    assert!(s.births > 8 && s.matches > 300, "{} births, {} matches", s.births, s.matches);
    assert!(s.retirements > 0, "clutter-born landmarks are retired");
    // The per-landmark flags add up to the counters.
    let status = web.landmarks();
    assert_eq!(status.len(), s.landmark_count);
    assert_eq!(status.iter().filter(|l| l.duplicate).count(), s.duplicates);
    assert_eq!(status.iter().filter(|l| l.false_landmark).count(), s.false_landmarks);
    let mapped: std::collections::BTreeSet<usize> = status.iter().filter_map(|l| l.origin).collect();
    assert_eq!(s.unmapped, detected.difference(&mapped).copied().collect::<Vec<_>>());
    assert_eq!(s.unmapped_beacons, s.unmapped.len());
    // Every live landmark is false, a beacon's first, or a duplicate.
    assert_eq!(s.landmark_count, s.false_landmarks + mapped.len() + s.duplicates);
    for l in &status {
        assert_eq!(l.origin, origin[&l.id]);
        assert_eq!(Some(l.existence), web.filter().index_of(l.id).map(|j| web.filter().existence(j).unwrap()));
    }
}

#[test]
fn no_clutter_and_the_chapters_gate_map_each_beacon_once() {
    // With the chapter's gate, no clutter and the provisional list, the first lap maps
    // each beacon exactly once from its own detections; the close east pairs may still
    // swap a rare detection. Without clutter no landmark is false, and with one landmark
    // per beacon none is a duplicate — whatever the overconfident filter's map errors.
    let config = PoisonedConfig {
        world: WorldConfig { clutter_rate: 0.0, ..WorldConfig::default() },
        seed: 2,
        ..PoisonedConfig::default()
    };
    let lap = config.world.steps_per_lap();
    let mut web = PoisonedWeb::new(config).unwrap();
    let s = web.step(lap);
    assert_eq!(s.landmark_count, 8);
    assert_eq!((s.duplicates, s.false_landmarks, s.unmapped_beacons), (0, 0, 0));
    assert!(s.wrong_associations * 100 < s.matches, "{} wrong of {}", s.wrong_associations, s.matches);
    let mut origins: Vec<_> = web.landmarks().iter().map(|l| l.origin.unwrap()).collect();
    origins.sort();
    assert_eq!(origins, (0..8).collect::<Vec<_>>());
}

#[test]
fn a_wide_gate_takes_a_beacon_for_its_neighbour_and_maps_the_neighbour_twice() {
    // Exercise 6's right arm, on one seed: at γ = 20 without clutter, three laps end with
    // as many landmarks as beacons, yet one beacon is unmapped — its detections matched
    // a landmark born of another beacon — and one is mapped twice.
    let config = PoisonedConfig { gate: 20.0, seed: 1, ..labs::GateSweepConfig::exercise_base() };
    let laps = 3 * config.world.steps_per_lap();
    let mut web = PoisonedWeb::new(config).unwrap();
    let s = web.step(laps);
    assert_eq!(s.landmark_count, web.world().beacons().len());
    assert!(
        s.duplicates >= 1 && s.unmapped_beacons == s.duplicates,
        "{} duplicates, {} unmapped",
        s.duplicates,
        s.unmapped_beacons
    );
    let status = web.landmarks();
    let unmapped: Vec<usize> =
        (0..web.world().beacons().len()).filter(|b| !status.iter().any(|l| l.origin == Some(*b))).collect();
    assert_eq!(s.unmapped, unmapped);
    let taken = s.events.iter().filter(|e| matches!(e.event, Event::Matched { .. }) && e.wrong);
    let taken_from_unmapped = taken.filter(|e| e.beacon.is_some_and(|b| unmapped.contains(&b))).count();
    assert!(
        taken_from_unmapped > 50,
        "{taken_from_unmapped} detections of {unmapped:?} matched other beacons' landmarks"
    );
}

/// The duplicates and false landmarks the definitions give, recounted from the
/// landmarks' origins: a clutter-born landmark is false, and every landmark beyond the
/// first (by slot) born from one beacon is a duplicate.
fn recount(status: &[labs::LandmarkStatus]) -> (usize, usize) {
    let mut per_beacon = std::collections::HashMap::new();
    for b in status.iter().filter_map(|l| l.origin) {
        *per_beacon.entry(b).or_insert(0usize) += 1;
    }
    (per_beacon.values().map(|n| n - 1).sum(), status.iter().filter(|l| l.origin.is_none()).count())
}

#[test]
fn a_false_landmark_is_never_also_a_duplicate() {
    // The chapter's web at step 800 (seed 1, clutter 0.5) has mapped most beacons and
    // holds clutter-born landmarks too; at clutter 3 without the list, most of the map is
    // false and almost none of it duplicates a beacon.
    let cases = [
        (PoisonedConfig { seed: 1, ..PoisonedConfig::default() }, 800),
        (
            PoisonedConfig {
                seed: 1,
                provisional: false,
                world: WorldConfig { clutter_rate: 3.0, ..WorldConfig::default() },
                ..PoisonedConfig::default()
            },
            800,
        ),
    ];
    for (k, (config, steps)) in cases.into_iter().enumerate() {
        let mut web = PoisonedWeb::new(config).unwrap();
        let s = web.step(steps);
        let status = web.landmarks();
        assert!(status.iter().all(|l| !(l.duplicate && l.false_landmark)), "case {k}");
        assert_eq!((s.duplicates, s.false_landmarks), recount(&status), "case {k}");
        // The first landmark of each beacon is the one not counted.
        for (j, l) in status.iter().enumerate() {
            let earlier = status[..j].iter().any(|e| e.origin.is_some() && e.origin == l.origin);
            assert_eq!(l.duplicate, earlier, "case {k}, slot {j}");
        }
        assert!(s.duplicates + s.false_landmarks <= s.landmark_count, "case {k}");
        assert!(s.false_landmarks > 0, "case {k}: the scene has false landmarks");
        if k == 0 {
            let mapped: std::collections::BTreeSet<usize> = status.iter().filter_map(|l| l.origin).collect();
            assert!(2 * mapped.len() > web.world().beacons().len(), "{} beacons mapped", mapped.len());
            assert!(s.duplicates < mapped.len(), "{} duplicates", s.duplicates);
        } else {
            assert!(
                s.false_landmarks > 100 && s.duplicates * 50 < s.false_landmarks,
                "{} / {}",
                s.duplicates,
                s.false_landmarks
            );
        }
    }
}
