//! Joint compatibility branch and bound (`Association::Jcbb`): a scenario where
//! individual ML is wrong and JCBB right (in both update modes and all three
//! linearizations), JCBB equal to individual ML when a frame has one bare feature, the
//! incremental joint distance against a direct computation, the search against an
//! exhaustive one, the node cap's fallback, and the new config fields' validation. Also
//! what becomes of a feature the hypothesis leaves unpaired: new beside a landmark the
//! hypothesis gives to another feature, whatever the frame order (individual ML decides
//! that by the order), and rejected beside its own unclaimed landmark when the joint
//! gate left it out.

mod common;

use common::{bits, gauss, Rng};

use ekf_slam::filter::models::expected_measurement;
use ekf_slam::filter::{landmark_index, Association, AssociationConfig, Linearization, NoiseConfig, UpdateMode};
use ekf_slam::labs::filter_config;
use ekf_slam::math::wrap_angle;
use ekf_slam::sim::{Simulator, WorldConfig};
use ekf_slam::{Config, EkfSlam, Event, Feature, SlamError};
use nalgebra::{DMatrix, DVector, Vector2, Vector3};

// ------------------------------------------------------------------ the row of five

/// Landmarks 0.5 m apart in a row across the robot's heading, 2 m ahead.
const ROW: [[f64; 2]; 5] = [[2.0, -1.0], [2.0, -0.5], [2.0, 0.0], [2.0, 0.5], [2.0, 1.0]];

/// The truth's sighting of world point `p` from `pose`, exact.
fn sight(pose: &Vector3<f64>, p: [f64; 2], id: Option<u32>) -> Feature {
    let em = expected_measurement(pose, &Vector2::new(p[0], p[1])).unwrap();
    Feature { range: em.z_hat[0], bearing: em.z_hat[1], id }
}

/// The row mapped from the start pose (known ids 0…4), then the robot drives back and
/// forth along its heading under large cross-track noise until the filter's σ_y is about
/// 0.6 m. The filter's mean comes back to the start; the true robot ends one spacing
/// (0.5 m) to the left of it. Returns the filter and the true pose.
fn row_scenario(method: Association, mode: UpdateMode, lin: Linearization) -> (EkfSlam, Vector3<f64>) {
    let noise = NoiseConfig { cross_track: 1.0, along_track: 0.02, heading_per_metre: 0.001, ..NoiseConfig::default() };
    let config = Config {
        noise,
        association: AssociationConfig { method, ..AssociationConfig::default() },
        update_mode: mode,
        linearization: lin,
        ..Config::default()
    };
    let mut f = EkfSlam::new(config).unwrap();
    let start = Vector3::zeros();
    let frame: Vec<Feature> = ROW.iter().enumerate().map(|(j, &p)| sight(&start, p, Some(j as u32))).collect();
    f.observe(&frame).unwrap();
    for k in 0..140 {
        let v = if (k / 10) % 2 == 0 { 0.5 } else { -0.5 };
        f.predict(v, 0.0, 0.1).unwrap();
    }
    (f, Vector3::new(0.0, 0.5, 0.0))
}

/// The row seen bare from the true pose, top landmark first.
fn row_frame(truth: &Vector3<f64>) -> Vec<Feature> {
    ROW.iter().rev().map(|&p| sight(truth, p, None)).collect()
}

/// The landmark id of each `Matched` event of the frame's features (`None` otherwise).
fn matched_ids(events: &[Event], features: usize) -> Vec<Option<u32>> {
    events[..features]
        .iter()
        .map(|e| match e {
            Event::Matched { landmark, .. } => Some(*landmark),
            _ => None,
        })
        .collect()
}

#[test]
fn the_row_of_five_individual_ml_pairs_with_neighbours_and_jcbb_pairs_every_feature_right() {
    let modes = [UpdateMode::Sequential, UpdateMode::Joint];
    let lins = [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant];
    for mode in modes {
        for lin in lins {
            let (f, truth) = row_scenario(Association::Individual, mode, lin);
            let sy = f.pose_covariance()[(1, 1)].sqrt();
            assert!((0.5..0.7).contains(&sy), "{mode:?} {lin:?}: σ_y = {sy}");
            assert!(f.pose().norm() < 1e-9, "the mean returns to the start: {:?}", f.pose());
            let frame = row_frame(&truth);
            // Feature i (top first) is landmark 4 − i.
            let right: Vec<Option<u32>> = (0..5).map(|i| Some(4 - i as u32)).collect();

            let mut individual = f.clone();
            let ev = individual.observe(&frame).unwrap();
            let got = matched_ids(&ev, 5);
            let wrong = got.iter().zip(&right).filter(|(g, r)| g.is_some() && g != r).count();
            assert!(wrong >= 4, "{mode:?} {lin:?}: individual ML pairs {got:?}, truth {right:?}");

            let jcbb_config = Config {
                association: AssociationConfig { method: Association::Jcbb, ..f.config().association },
                ..f.config().clone()
            };
            let mut state = f.export_state();
            state.config = jcbb_config;
            let mut jcbb = EkfSlam::from_state(state).unwrap();
            let ev = jcbb.observe(&frame).unwrap();
            assert_eq!(ev.len(), 5, "{mode:?} {lin:?}: no cap event, no retirement: {ev:?}");
            assert_eq!(matched_ids(&ev, 5), right, "{mode:?} {lin:?}: {ev:?}");
            let stats = jcbb.jcbb_stats();
            assert_eq!((stats.frames, stats.capped_frames), (1, 0), "{stats:?}");
            assert!(stats.max_nodes > 5, "{stats:?}");
            // Pairing every feature right moves the pose towards the truth; the
            // neighbours hold it where it was.
            assert!((jcbb.pose()[1] - truth[1]).abs() < 0.1, "{mode:?} {lin:?}: {:?}", jcbb.pose());
            assert!((individual.pose()[1] - truth[1]).abs() > 0.3, "{mode:?} {lin:?}: {:?}", individual.pose());
        }
    }
}

#[test]
fn pair_features_answers_what_observe_will_pair_and_changes_nothing() {
    for method in [Association::Individual, Association::Jcbb] {
        let (f, truth) = row_scenario(method, UpdateMode::Joint, Linearization::Standard);
        let frame = row_frame(&truth);
        let before = f.clone();
        let pairing = f.pair_features(&frame).unwrap();
        assert_eq!(f, before);
        let mut g = f.clone();
        let events = g.observe(&frame).unwrap();
        assert_eq!(pairing.landmarks, matched_ids(&events, 5), "{method:?}");
        assert!(!pairing.capped);
        assert_eq!(pairing.nodes == 0, method == Association::Individual);
        assert_eq!(g.jcbb_stats().max_nodes, pairing.nodes);
    }
    let (f, _) = row_scenario(Association::Jcbb, UpdateMode::Joint, Linearization::Standard);
    let e = f.pair_features(&[Feature::bare(-1.0, 0.0)]).unwrap_err();
    assert!(matches!(e, SlamError::InvalidRange { .. }), "{e}");
    let e = f.pair_features(&[Feature::bare(1.0, f64::INFINITY)]).unwrap_err();
    assert!(matches!(e, SlamError::NonFinite { .. }), "{e}");
    // A known id answers itself.
    assert_eq!(f.pair_features(&[Feature::known(2.0, 0.0, 3)]).unwrap().landmarks, vec![Some(3)]);
}

#[test]
fn the_same_scenario_built_with_jcbb_from_the_start_is_the_same_filter() {
    // The method only acts on bare features: the known-id births and the predictions
    // are bit for bit those of individual ML.
    let (a, _) = row_scenario(Association::Individual, UpdateMode::Sequential, Linearization::Standard);
    let (b, _) = row_scenario(Association::Jcbb, UpdateMode::Sequential, Linearization::Standard);
    assert_eq!(bits(a.mean()), bits(b.mean()));
    assert_eq!(bits(a.packed_covariance()), bits(b.packed_covariance()));
    assert_eq!(b.jcbb_stats().frames, 0);
}

// ------------------------------------------------------------------ features left unpaired

/// Landmark 0 at (2, 0) and landmark 1 at (2, 3), mapped by id from the start pose, and
/// two bare features: `at`, exactly on landmark 0, and `near`, displaced in range so that
/// its π against landmark 0 lies in the middle of the no-man's-land γ_gate ≤ π < χ²_new
/// (and far beyond χ²_new from landmark 1). Returns the filter, `at`, `near` and that π.
fn contested(method: Association, mode: UpdateMode) -> (EkfSlam, Feature, Feature, f64) {
    let config = Config {
        association: AssociationConfig { method, ..AssociationConfig::default() },
        update_mode: mode,
        ..Config::default()
    };
    let mut f = EkfSlam::new(config).unwrap();
    let start = Vector3::zeros();
    f.observe(&[sight(&start, [2.0, 0.0], Some(0)), sight(&start, [2.0, 3.0], Some(1))]).unwrap();
    f.predict(0.1, 0.0, 0.1).unwrap();
    let em = expected_measurement(&f.pose(), &f.landmark_mean(0).unwrap()).unwrap();
    let at = Feature::bare(em.z_hat[0], em.z_hat[1]);
    // ν = (t, 0) gives π = t² · π(t = 1): solve for the band's middle.
    let target = 0.5 * (f.gate() + f.new_threshold());
    let unit = f.innovation(0, &Vector2::new(at.range + 1.0, at.bearing)).unwrap().nis;
    let near = Feature::bare(at.range + (target / unit).sqrt(), at.bearing);
    let pi = f.innovation(0, &Vector2::new(near.range, near.bearing)).unwrap().nis;
    assert!(f.gate() < pi && pi < f.new_threshold(), "π = {pi}");
    assert!(f.innovation(1, &Vector2::new(near.range, near.bearing)).unwrap().nis > 10.0 * f.new_threshold());
    (f, at, near, pi)
}

#[test]
fn an_unpaired_feature_is_new_beside_a_landmark_the_hypothesis_gives_to_another_whatever_the_frame_order() {
    // `near` is too far from landmark 0 to pair with it and too close to call new — but
    // landmark 0 is `at`'s. Individual ML tests each feature against the landmarks not
    // matched before it in the frame: `near` first still counts landmark 0 and is
    // rejected; `near` second is new. JCBB decides the frame at once: landmark 0 is the
    // hypothesis's, so `near` is new in either order (a candidate on the provisional list).
    for mode in [UpdateMode::Sequential, UpdateMode::Joint] {
        let (f, at, near, pi) = contested(Association::Individual, mode);
        let mut g = f.clone();
        let ev = g.observe(&[near, at]).unwrap();
        assert!(matches!(ev[0], Event::Rejected { nis } if nis == pi), "{mode:?}: {ev:?}");
        assert!(matches!(ev[1], Event::Matched { landmark: 0, .. }), "{mode:?}: {ev:?}");
        let mut g = f.clone();
        let ev = g.observe(&[at, near]).unwrap();
        assert!(matches!(ev[..], [Event::Matched { landmark: 0, .. }, Event::Candidate { .. }]), "{mode:?}: {ev:?}");

        let (f, at, near, _) = contested(Association::Jcbb, mode);
        for (frame, near_at) in [([near, at], 0), ([at, near], 1)] {
            let mut g = f.clone();
            let ev = g.observe(&frame).unwrap();
            assert_eq!(ev.len(), 2, "{mode:?}: {ev:?}");
            assert!(matches!(ev[near_at], Event::Candidate { .. }), "{mode:?}: {ev:?}");
            assert!(matches!(ev[1 - near_at], Event::Matched { landmark: 0, .. }), "{mode:?}: {ev:?}");
            assert_eq!(g.candidates().len(), 1);
        }
    }
}

#[test]
fn a_feature_the_joint_gate_leaves_out_beside_its_unclaimed_landmark_is_rejected_not_new() {
    // Two landmarks mapped by id, then cross-track noise makes the pose uncertain: both
    // bearings share its error. Two features, each within γ_gate of its own landmark, one
    // displaced left and the other right: no common pose error explains both, so the pair
    // fails χ²(4) and the best hypothesis keeps one pairing. The other feature is
    // individually compatible with a landmark no pairing claims: too close to call new,
    // it is rejected with its π at the frame's prior (the joint update decides there).
    let noise = NoiseConfig { cross_track: 0.3, ..NoiseConfig::default() };
    let config = Config {
        noise,
        association: AssociationConfig { method: Association::Jcbb, ..AssociationConfig::default() },
        update_mode: UpdateMode::Joint,
        ..Config::default()
    };
    let mut f = EkfSlam::new(config).unwrap();
    let start = Vector3::zeros();
    f.observe(&[sight(&start, [3.0, -1.5], Some(0)), sight(&start, [3.0, 1.5], Some(1))]).unwrap();
    for k in 0..40 {
        f.predict(if (k / 10) % 2 == 0 { 0.5 } else { -0.5 }, 0.0, 0.1).unwrap();
    }
    let zhat = |j: usize| expected_measurement(&f.pose(), &f.landmark_mean(j).unwrap()).unwrap().z_hat;
    // ν = (0, ±t) gives π_j = t² · π_j(t = 1): each feature at 0.8 γ_gate from its landmark.
    let shifted = |j: usize, sign: f64| {
        let unit = f.innovation(j, &Vector2::new(zhat(j)[0], zhat(j)[1] + 1.0)).unwrap().nis;
        Vector2::new(zhat(j)[0], zhat(j)[1] + sign * (0.8 * f.gate() / unit).sqrt())
    };
    let z = [shifted(0, 1.0), shifted(1, -1.0)];
    let pis: Vec<f64> = (0..2).map(|j| f.innovation(j, &z[j]).unwrap().nis).collect();
    for (j, pi) in pis.iter().enumerate() {
        assert!(*pi < f.gate(), "feature {j}: π = {pi}");
        assert!(f.innovation(1 - j, &z[j]).unwrap().nis > f.new_threshold(), "no cross pairing");
    }
    let joint = f.joint_innovation(&[(0, z[0]), (1, z[1])]).unwrap();
    assert!(joint.distance > joint.gate, "jointly incompatible: {joint:?}");
    let frame: Vec<Feature> = z.iter().map(|z| Feature::bare(z[0], z[1])).collect();
    let mut g = f.clone();
    let ev = g.observe(&frame).unwrap();
    let kept = ev.iter().position(|e| matches!(e, Event::Matched { .. })).expect("one pairing kept");
    let left = 1 - kept;
    assert!(matches!(ev[kept], Event::Matched { landmark, .. } if landmark as usize == kept), "{ev:?}");
    assert!(matches!(ev[left], Event::Rejected { nis } if nis == pis[left]), "{ev:?}");
    assert!(g.candidates().is_empty());
}

// ------------------------------------------------------------------ one feature

/// A run of the chapter's world with clutter, each frame giving the filter at most its
/// first detection, bare: the filters' mean, Σ bits and events, frame by frame.
fn one_feature_run(method: Association, mode: UpdateMode, lin: Linearization, use_log_det: bool) -> Vec<String> {
    let world = WorldConfig { clutter_rate: 0.4, ..WorldConfig::default() };
    let mut sim = Simulator::new(world.clone(), 5).unwrap();
    let mut c = filter_config(&world);
    c.association.method = method;
    c.association.use_log_det = use_log_det;
    c.update_mode = mode;
    c.linearization = lin;
    let mut f = EkfSlam::new(c).unwrap();
    let mut out = Vec::new();
    for _ in 0..600 {
        let frame = sim.step().clone();
        f.predict(frame.v, frame.omega, frame.dt).unwrap();
        let features: Vec<Feature> =
            frame.detections.iter().take(1).map(|d| Feature::bare(d.range, d.bearing)).collect();
        let events = f.observe(&features).unwrap();
        out.push(format!("{events:?} {:x?}", bits(f.mean())));
    }
    out.push(format!("{:x?}", bits(f.packed_covariance())));
    out
}

#[test]
fn with_one_bare_feature_per_frame_jcbb_is_individual_ml_bit_for_bit() {
    for mode in [UpdateMode::Sequential, UpdateMode::Joint] {
        for lin in [Linearization::Standard, Linearization::FirstEstimates, Linearization::RightInvariant] {
            for use_log_det in [true, false] {
                let a = one_feature_run(Association::Individual, mode, lin, use_log_det);
                let b = one_feature_run(Association::Jcbb, mode, lin, use_log_det);
                let first = a.iter().zip(&b).position(|(x, y)| x != y);
                assert!(first.is_none(), "{mode:?} {lin:?} log det {use_log_det}: frame {first:?} differs");
                // The run exercised association: matches, births and rejections.
                let all = a.join(" ");
                assert!(all.contains("Matched") && all.contains("Born") && all.contains("Candidate"), "{mode:?}");
            }
        }
    }
}

// ------------------------------------------------------------------ the joint distance

/// A filter with landmarks all around, correlated through the pose, after some driving.
fn correlated_map(lin: Linearization) -> EkfSlam {
    let mut f = EkfSlam::new(Config { linearization: lin, ..Config::default() }).unwrap();
    let mut rng = Rng::new(17);
    let pts: Vec<[f64; 2]> = (0..7)
        .map(|j| {
            let a = j as f64 * 0.9;
            [(1.2 + 0.2 * j as f64) * a.cos(), (1.2 + 0.2 * j as f64) * a.sin()]
        })
        .collect();
    let mut truth = Vector3::zeros();
    for step in 0..30 {
        f.predict(0.3, 0.2, 0.1).unwrap();
        truth = ekf_slam::filter::models::motion(&truth, 0.3, 0.2, 0.1);
        let frame: Vec<Feature> = pts
            .iter()
            .enumerate()
            .filter(|(j, _)| (j + step) % 3 != 0)
            .map(|(j, &p)| {
                let s = sight(&truth, p, Some(j as u32));
                Feature::known(
                    s.range + 0.05 * gauss(&mut rng),
                    wrap_angle(s.bearing + 0.02 * gauss(&mut rng)),
                    j as u32,
                )
            })
            .collect();
        f.observe(&frame).unwrap();
    }
    for _ in 0..15 {
        f.predict(0.4, -0.1, 0.1).unwrap();
    }
    f
}

/// D² and ln det S of a hypothesis straight from the definitions: the stacked ν, the
/// dense 2k×n H in ordinary coordinates, S = H Σ Hᵀ + blockdiag(Q), one LU inverse.
fn direct(f: &EkfSlam, pairs: &[(usize, Vector2<f64>)]) -> (f64, f64) {
    let n = f.dim();
    let k = pairs.len();
    let sigma = f.covariance();
    let mut h = DMatrix::zeros(2 * k, n);
    let mut nu = DVector::zeros(2 * k);
    for (a, (j, z)) in pairs.iter().enumerate() {
        let em = expected_measurement(&f.pose(), &f.landmark_mean(*j).unwrap()).unwrap();
        let l = landmark_index(*j);
        for (c, col) in [0, 1, 2, l, l + 1].into_iter().enumerate() {
            h[(2 * a, col)] = em.jacobian[(0, c)];
            h[(2 * a + 1, col)] = em.jacobian[(1, c)];
        }
        nu[2 * a] = z[0] - em.z_hat[0];
        nu[2 * a + 1] = wrap_angle(z[1] - em.z_hat[1]);
    }
    let mut s = &h * &sigma * h.transpose();
    let q = f.config().noise.measurement_covariance();
    for a in 0..k {
        for r in 0..2 {
            for c in 0..2 {
                s[(2 * a + r, 2 * a + c)] += q[(r, c)];
            }
        }
    }
    let inv = s.clone().try_inverse().unwrap();
    ((nu.transpose() * inv * &nu)[(0, 0)], s.determinant().ln())
}

#[test]
fn the_incremental_joint_distance_is_the_direct_one() {
    // Right-invariant: H_ζ = H T, so H_ζ Σ_ζ H_ζᵀ = H Σ Hᵀ in ordinary coordinates.
    for lin in [Linearization::Standard, Linearization::RightInvariant] {
        let f = correlated_map(lin);
        let mut rng = Rng::new(3);
        for trial in 0..40 {
            let k = 1 + trial % 6;
            let mut slots: Vec<usize> = (0..f.landmark_count()).collect();
            // A random order of distinct slots.
            for i in (1..slots.len()).rev() {
                slots.swap(i, (rng.uniform() * (i + 1) as f64) as usize);
            }
            let pairs: Vec<(usize, Vector2<f64>)> = slots[..k]
                .iter()
                .map(|&j| {
                    let em = expected_measurement(&f.pose(), &f.landmark_mean(j).unwrap()).unwrap();
                    (j, Vector2::new(em.z_hat[0] + 0.3 * gauss(&mut rng), em.z_hat[1] + 0.2 * gauss(&mut rng)))
                })
                .collect();
            let joint = f.joint_innovation(&pairs).unwrap();
            let (d2, log_det) = direct(&f, &pairs);
            assert!((joint.distance - d2).abs() <= 1e-9 * d2.max(1.0), "{lin:?} k = {k}: {} vs {d2}", joint.distance);
            assert!(
                (joint.log_det - log_det).abs() <= 1e-9 * log_det.abs().max(1.0),
                "{lin:?}: {joint:?} vs {log_det}"
            );
            let expect_gate = ekf_slam::filter::chi2_quantile(2.0 * k as f64, 0.99);
            assert_eq!(joint.gate, expect_gate);
            if k == 1 {
                // One pairing: exactly the individual distance the gate compares.
                assert_eq!(joint.distance, f.innovation(pairs[0].0, &pairs[0].1).unwrap().nis);
            }
        }
    }
}

#[test]
fn joint_innovation_refuses_bad_input_and_leaves_the_filter_alone() {
    let f = correlated_map(Linearization::Standard);
    let before = f.clone();
    let z = Vector2::new(1.0, 0.2);
    let e = f.joint_innovation(&[(0, z), (99, z)]).unwrap_err();
    assert!(matches!(e, SlamError::LandmarkIndexOutOfRange { index: 99, .. }), "{e}");
    let e = f.joint_innovation(&[(0, Vector2::new(f64::NAN, 0.0))]).unwrap_err();
    assert!(matches!(e, SlamError::NonFinite { .. }), "{e}");
    assert_eq!(f, before);
    assert_eq!(f.joint_innovation(&[]).unwrap().distance, 0.0);
}

// ------------------------------------------------------------------ the search

/// A hypothesis's score if it is jointly compatible.
type ScoreOf<'a> = dyn Fn(&[(usize, Vector2<f64>)]) -> Option<f64> + 'a;

/// The best hypothesis by exhaustive enumeration over the individually compatible
/// pairings, on the prior filter: (pairings, score). Admissible, as in JCBB, is a
/// hypothesis grown in the search's visiting order (fewest candidates first, frame order
/// among equals) that is jointly compatible after every pairing added: the χ²(2k) gate
/// grows with k, so a hypothesis can pass its gate while a part of it fails its own,
/// and JCBB never grows a hypothesis through an incompatible one.
fn exhaustive(f: &EkfSlam, z: &[Vector2<f64>]) -> (usize, f64) {
    let use_log_det = f.config().association.use_log_det;
    let mut options: Vec<(usize, Vec<usize>)> = z
        .iter()
        .enumerate()
        .map(|(i, z)| {
            (
                i,
                (0..f.landmark_count())
                    .filter(|&j| f.innovation(j, z).is_ok_and(|v| v.nis < f.gate()))
                    .collect::<Vec<_>>(),
            )
        })
        .filter(|(_, o)| !o.is_empty())
        .collect();
    options.sort_by_key(|(_, o)| o.len());
    let score_of = |pairs: &[(usize, Vector2<f64>)]| -> Option<f64> {
        let joint = f.joint_innovation(pairs).ok()?;
        (joint.distance < joint.gate).then_some(joint.distance + if use_log_det { joint.log_det } else { 0.0 })
    };
    fn walk(
        options: &[(usize, Vec<usize>)],
        z: &[Vector2<f64>],
        depth: usize,
        pairs: &mut Vec<(usize, Vector2<f64>)>,
        score: f64,
        best: &mut (usize, f64),
        score_of: &ScoreOf,
    ) {
        if depth == options.len() {
            if pairs.len() > best.0 || (pairs.len() == best.0 && score < best.1) {
                *best = (pairs.len(), score);
            }
            return;
        }
        let (i, cands) = &options[depth];
        for &j in cands {
            if pairs.iter().any(|p| p.0 == j) {
                continue;
            }
            pairs.push((j, z[*i]));
            if let Some(s) = score_of(pairs) {
                walk(options, z, depth + 1, pairs, s, best, score_of);
            }
            pairs.pop();
        }
        walk(options, z, depth + 1, pairs, score, best, score_of);
    }
    let mut best = (0, 0.0);
    walk(&options, z, 0, &mut Vec::new(), 0.0, &mut best, &score_of);
    best
}

#[test]
fn the_branch_and_bound_finds_the_exhaustive_optimum_frame_by_frame() {
    // The poisoned web's world, with clutter and a wide gate so frames hold several
    // candidates per feature; joint updates, so every pairing is linearized at the
    // frame's prior, where the exhaustive search runs. The detector reaches 4 m, so that
    // many frames pair three or more beacons (the apartment's 2.4 m sees few at once).
    let mut world = WorldConfig { clutter_rate: 1.5, ..WorldConfig::default() };
    world.sensor.max_range = 4.0;
    let mut checked = 0;
    let mut several = 0;
    for (seed, use_log_det) in [(1, true), (2, false)] {
        let mut sim = Simulator::new(world.clone(), seed).unwrap();
        let mut c = filter_config(&world);
        c.association.method = Association::Jcbb;
        c.association.use_log_det = use_log_det;
        c.association.gate_probability = 0.9999;
        c.association.new_probability = 0.99999;
        c.update_mode = UpdateMode::Joint;
        let mut f = EkfSlam::new(c).unwrap();
        for _ in 0..700 {
            let frame = sim.step().clone();
            f.predict(frame.v, frame.omega, frame.dt).unwrap();
            let features: Vec<Feature> = frame.detections.iter().map(|d| Feature::bare(d.range, d.bearing)).collect();
            let prior = f.clone();
            let events = f.observe(&features).unwrap();
            assert!(!events.iter().any(|e| matches!(e, Event::AssociationCapped { .. })));
            let z: Vec<Vector2<f64>> = features.iter().map(|x| Vector2::new(x.range, x.bearing)).collect();
            let pairs: Vec<(usize, Vector2<f64>)> = events[..features.len()]
                .iter()
                .zip(&z)
                .filter_map(|(e, z)| match e {
                    Event::Matched { landmark, .. } => Some((prior.index_of(*landmark).unwrap(), *z)),
                    _ => None,
                })
                .collect();
            let mut slots: Vec<usize> = pairs.iter().map(|p| p.0).collect();
            slots.sort_unstable();
            slots.dedup();
            assert_eq!(slots.len(), pairs.len(), "one landmark, one feature: {events:?}");
            let (count, score) = exhaustive(&prior, &z);
            assert_eq!(pairs.len(), count, "pairings: {events:?}");
            if count > 0 {
                let joint = prior.joint_innovation(&pairs).unwrap();
                assert!(joint.distance < joint.gate, "jointly compatible: {joint:?}");
                let ours = joint.distance + if use_log_det { joint.log_det } else { 0.0 };
                assert!(ours <= score + 1e-9 * score.abs().max(1.0), "score {ours} vs exhaustive {score}");
                checked += 1;
                several += usize::from(count >= 3);
            }
        }
        assert_eq!(f.jcbb_stats().capped_frames, 0);
    }
    assert!(checked > 500 && several > 100, "{checked} frames checked, {several} with ≥ 3 pairings");
}

// ------------------------------------------------------------------ the cap

#[test]
fn a_capped_search_keeps_its_best_hypothesis_and_associates_the_rest_individually() {
    // Cap 1: the root alone, no hypothesis: the whole frame is individual ML, bit for bit.
    for mode in [UpdateMode::Sequential, UpdateMode::Joint] {
        let (f, truth) = row_scenario(Association::Individual, mode, Linearization::Standard);
        let frame = row_frame(&truth);
        let mut individual = f.clone();
        let want = individual.observe(&frame).unwrap();
        for (cap, kept) in [(1, 0), (6, first_dive(&f, &frame).iter().flatten().count() as u32)] {
            let mut state = f.export_state();
            state.config.association.method = Association::Jcbb;
            state.config.association.jcbb_max_nodes = cap;
            let mut jcbb = EkfSlam::from_state(state).unwrap();
            let got = jcbb.observe(&frame).unwrap();
            assert_eq!(got.last(), Some(&Event::AssociationCapped { nodes: cap, kept }), "{mode:?} cap {cap}: {got:?}");
            assert_eq!(jcbb.jcbb_stats().capped_frames, 1);
            if cap == 1 {
                assert_eq!(got[..got.len() - 1], want[..], "{mode:?}");
                assert_eq!(bits(jcbb.mean()), bits(individual.mean()));
                assert_eq!(bits(jcbb.packed_covariance()), bits(individual.packed_covariance()));
            } else {
                // Root plus one node per feature: exactly the first dive, each feature
                // (fewest candidates first) taking its best-scored candidate that keeps
                // the hypothesis jointly compatible. It is kept; the feature it leaves
                // unpaired goes to individual ML without the claimed landmarks.
                let dive = first_dive(&f, &frame);
                let ids = matched_ids(&got, 5);
                let ids_of = f.landmark_ids();
                for (i, d) in dive.iter().enumerate() {
                    match d {
                        Some(slot) => assert_eq!(ids[i], Some(ids_of[*slot]), "{mode:?} feature {i}: {got:?}"),
                        None => assert!(
                            ids[i].is_none_or(|id| !dive.contains(&f.index_of(id))),
                            "{mode:?} feature {i} took a claimed landmark: {got:?}"
                        ),
                    }
                }
            }
        }
        // The default cap does not bind here.
        let mut state = f.export_state();
        state.config.association.method = Association::Jcbb;
        let mut jcbb = EkfSlam::from_state(state).unwrap();
        let got = jcbb.observe(&frame).unwrap();
        assert!(!got.iter().any(|e| matches!(e, Event::AssociationCapped { .. })));
    }
}

/// JCBB's first dive on the prior `f` for bare `frame`, per feature: the slot taken.
fn first_dive(f: &EkfSlam, frame: &[Feature]) -> Vec<Option<usize>> {
    let mut options: Vec<(usize, Vec<(f64, usize)>)> = frame
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let z = Vector2::new(x.range, x.bearing);
            let mut o: Vec<(f64, usize)> = (0..f.landmark_count())
                .filter_map(|j| f.innovation(j, &z).ok().map(|v| (v, j)))
                .filter(|(v, _)| v.nis < f.gate())
                .map(|(v, j)| (v.nis + v.s.determinant().ln(), j))
                .collect();
            o.sort_by(|a, b| a.0.total_cmp(&b.0));
            (i, o)
        })
        .filter(|(_, o)| !o.is_empty())
        .collect();
    options.sort_by_key(|(_, o)| o.len());
    let mut pairs: Vec<(usize, Vector2<f64>)> = Vec::new();
    let mut out = vec![None; frame.len()];
    for (i, o) in &options {
        let z = Vector2::new(frame[*i].range, frame[*i].bearing);
        for &(_, j) in o {
            if pairs.iter().any(|p| p.0 == j) {
                continue;
            }
            pairs.push((j, z));
            let joint = f.joint_innovation(&pairs).unwrap();
            if joint.distance < joint.gate {
                out[*i] = Some(j);
                break;
            }
            pairs.pop();
        }
    }
    out
}

#[test]
fn the_capped_event_has_its_serde_form() {
    let e = serde_json::to_string(&Event::AssociationCapped { nodes: 10, kept: 3 }).unwrap();
    assert_eq!(e, r#"{"kind":"associationCapped","nodes":10,"kept":3}"#);
}

// ------------------------------------------------------------------ config

#[test]
fn bad_values_of_the_new_fields_are_refused_by_name() {
    let c = Config {
        association: AssociationConfig { jcbb_max_nodes: 0, method: Association::Jcbb, ..Default::default() },
        ..Config::default()
    };
    match EkfSlam::new(c).unwrap_err() {
        SlamError::InvalidConfig { field, reason } => {
            assert_eq!(field, "jcbb_max_nodes");
            assert!(reason.contains("at least 1"), "{reason}");
        }
        e => panic!("{e}"),
    }
    for (json, needle) in [
        (r#"{ "association": "greedy" }"#, "unknown variant `greedy`, expected `individual` or `jcbb`"),
        (r#"{ "association": "Jcbb" }"#, "unknown variant `Jcbb`"),
        (r#"{ "jcbbMaxNodes": -1 }"#, "invalid value"),
        (r#"{ "jcbbMaxNodes": 2.5 }"#, "invalid type"),
        (r#"{ "jcbb_max_nodes": 5 }"#, "unknown field `jcbb_max_nodes`"),
    ] {
        let e = serde_json::from_str::<Config>(json).unwrap_err().to_string();
        assert!(e.contains(needle), "{json}: {e}");
    }
    let c: Config = serde_json::from_str(r#"{ "association": "jcbb", "jcbbMaxNodes": 50 }"#).unwrap();
    assert_eq!((c.association.method, c.association.jcbb_max_nodes), (Association::Jcbb, 50));
    assert_eq!(Config::default().association.method, Association::Individual);
    c.validate().unwrap();
}
