//! A CI-sized replay of the first 300 s of the UTIAS run, and the compact export's
//! round trip.
//!
//! The thresholds are the targets for the full run, tightened towards what the
//! full run reaches (the results table of docs/utias.md), with a margin of about half
//! again for this shorter slice.

mod common;

use std::sync::OnceLock;

use common::{utias_files, utias_texts};

use ekf_slam::utias::*;

struct Fixture {
    data: Dataset,
    full: Timeline,
    cfg: ReplayConfig,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let t = utias_texts();
        let data = Dataset::parse(utias_files(&t)).unwrap();
        let full = Timeline::from_dataset(&data, 0.0).unwrap();
        // The identification of the report: the first 40 % of the whole run.
        let fit = fit_noise(&full, FitSplit::default());
        let cfg = replay_config(&fit, &select_choices(&full, &fit).unwrap().choices);
        Fixture { data, full, cfg }
    })
}

const SLICE_S: f64 = 300.0;

#[test]
fn identified_parameters_are_physical() {
    let f = fixture();
    // The robot drives slower and turns less than commanded, and lags its commands.
    assert!((0.8..1.0).contains(&f.cfg.velocity_scale), "{}", f.cfg.velocity_scale);
    assert!((0.8..1.05).contains(&f.cfg.omega_scale), "{}", f.cfg.omega_scale);
    assert!((0.0..0.5).contains(&f.cfg.command_delay), "{}", f.cfg.command_delay);
    // The camera's range error depends on the bearing: it reads short at the edges.
    assert!(f.cfg.bias.range[2] < -0.5, "{:?}", f.cfg.bias);
    let n = &f.cfg.filter.noise;
    assert!((0.02..0.3).contains(&n.sigma_r) && (0.003..0.03).contains(&n.sigma_phi), "{n:?}");
    // The field of view comes from the bearings' extent (≈ ±0.55 rad).
    assert!((1.0..1.2).contains(&f.cfg.filter.sensor.field_of_view));
}

#[test]
fn known_correspondences_on_the_first_300_s() {
    let f = fixture();
    let tl = f.full.truncated(SLICE_S);
    let mut r = Replayer::new(&tl, Mode::Known, &f.cfg).unwrap();
    r.run(&tl).unwrap();
    let s = r.summary(&tl);
    assert!(s.instants > 5_000 && s.frames > 900, "{s:?}");
    assert!(s.dead_reckoning_rmse_m > 1.0, "dead reckoning alone drifts: {}", s.dead_reckoning_rmse_m);
    // The map's rotation is decided in the first minute and the figures are bimodal in
    // it (docs/utias.md): the other mode (≈ 0.2 m pose, ≈ 0.35 m landmarks) fails these.
    assert!(s.pose_rmse_m <= 0.15, "pose RMSE {}", s.pose_rmse_m);
    assert!(s.pose_rmse_m <= s.dead_reckoning_rmse_m / 10.0, "{} vs DR {}", s.pose_rmse_m, s.dead_reckoning_rmse_m);
    assert!(s.landmark_rmse_m <= 0.25, "landmark RMSE {}", s.landmark_rmse_m);
    assert!((1.0..8.0).contains(&s.mean_nees), "mean NEES {}", s.mean_nees);
    assert!(s.nees_inside_fraction >= 0.8, "NEES inside the band {}", s.nees_inside_fraction);
    assert_eq!(s.landmarks_in_filter, s.landmarks_mapped);
    assert!(s.landmarks_mapped >= 12, "{}", s.landmarks_mapped);
    // Robots are dropped with known correspondences: nothing else is matched wrongly.
    assert_eq!(s.precision, 1.0);
    assert!(s.recall > 0.9, "{}", s.recall);
}

#[test]
fn the_compact_export_replays_bit_identically() {
    let f = fixture();
    let export_tl = Timeline::from_dataset(&f.data, 0.1).unwrap();
    let text = write_compact(&export_tl, &f.cfg);
    assert!(text.len() < 3_000_000, "export is {} bytes", text.len());
    let (back, cfg) = read_compact(&text).unwrap();
    assert_eq!(cfg, f.cfg);
    assert_eq!(back.commands, f.full.commands);
    assert_eq!(back.frames, f.full.frames);
    assert_eq!(back.initial_pose, f.full.initial_pose);

    let mut player = UtiasReplay::from_compact(&text, Mode::Known).unwrap();
    let mut native = Replayer::new(&f.full, Mode::Known, &f.cfg).unwrap();
    let mut snap = player.step(0).unwrap();
    assert_eq!(snap.events_done, 0);
    while snap.t < 120.0 {
        snap = player.step(250).unwrap();
        for _ in 0..250 {
            native.advance(&f.full).unwrap();
        }
        let a: Vec<u64> = native.filter().mean().iter().map(|v| v.to_bits()).collect();
        let b: Vec<u64> = player.replayer().filter().mean().iter().map(|v| v.to_bits()).collect();
        assert_eq!(a, b, "the two replays part at t = {}", snap.t);
    }
    // The snapshot shows what the filter holds, with the decimated truth beside it.
    assert_eq!(snap.estimated_pose, [native.filter().pose()[0], native.filter().pose()[1], native.filter().pose()[2]]);
    let truth = snap.true_pose.unwrap();
    let full_truth = f.full.truth_at(snap.t).unwrap();
    assert!((truth[0] - full_truth[0]).abs() < 0.02 && (truth[1] - full_truth[1]).abs() < 0.02);
    assert_eq!(snap.landmarks.len(), native.filter().landmark_count());
    assert!(snap.landmarks.iter().all(|l| l.identity == Some(Subject::Landmark(l.id))));
    assert_eq!(player.truth_path().len(), 4 * export_tl.truth.len());
    // run_until stops at the requested time; reset starts over.
    let later = player.run_until(150.0).unwrap();
    assert!(later.t <= 150.0 && later.t > 149.0, "{}", later.t);
    player.reset(Mode::Unknown).unwrap();
    assert_eq!(player.step(0).unwrap().events_done, 0);
    assert_eq!(player.mode(), Mode::Unknown);
}

#[test]
fn a_bad_export_is_refused_with_a_reason() {
    let f = fixture();
    let good = write_compact(&f.full.truncated(30.0), &f.cfg);
    let cases = [
        ("", "unexpected end"),
        ("{\"format\":\"something else\"}", "not a"),
        (&good.replace("\"commands\":[", "\"commands\":[1,"), "groups of 3"),
        (&good.replace("\"sigmaR\":", "\"sigmaR\":-"), "invalid config field `sigma_r`"),
        (&good.replace("\"frames\":[", "\"frames\":[0,1,999,1,0,"), "barcode 999"),
        (&good[..good.len() / 2], "compact export"),
        (&"[".repeat(100), "one JSON object"),
    ];
    for (text, needle) in cases {
        let e = UtiasReplay::from_compact(text, Mode::Known).expect_err(needle);
        assert!(e.to_string().contains(needle), "{e} should mention {needle}");
    }
    assert!(UtiasReplay::from_bytes(&[0xff, 0xfe], Mode::Known).is_err());
}

#[test]
fn unknown_correspondences_on_the_first_300_s() {
    let f = fixture();
    let tl = f.full.truncated(SLICE_S);
    let mut r = Replayer::new(&tl, Mode::Unknown, &f.cfg).unwrap();
    r.run(&tl).unwrap();
    let s = r.summary(&tl);
    // The association targets of the issue hold on the slice too; the robots (clutter)
    // are in the readings.
    assert!(s.robot_readings > 100, "{}", s.robot_readings);
    assert!(s.precision >= 0.98, "precision {}", s.precision);
    assert!(s.recall >= 0.9, "recall {}", s.recall);
    assert!(s.pose_rmse_m <= s.dead_reckoning_rmse_m / 3.0, "{} vs DR {}", s.pose_rmse_m, s.dead_reckoning_rmse_m);
    // The slice reaches ≈ 0.28 m; the other mode of the map's rotation (≈ 1 m) fails.
    assert!(s.pose_rmse_m <= 0.4, "pose RMSE {}", s.pose_rmse_m);
    assert!(s.landmarks_mapped >= 12, "{}", s.landmarks_mapped);
    // Robots are born as landmarks (clutter), and most are retired again by existence.
    assert!(s.robot_landmarks_born > 10 && s.robot_landmarks_surviving < s.robot_landmarks_born / 4, "{s:?}");
}

/// The whole run (≈ 1 s in release): the unknown-correspondence figures of
/// docs/utias.md, and the fact its diagnosis rests on — a landmark made from a parked
/// robot that nothing in the readings tells from a barcode post.
#[test]
fn unknown_correspondences_on_the_whole_run_and_the_parked_robot() {
    let f = fixture();
    let mut r = Replayer::new(&f.full, Mode::Unknown, &f.cfg).unwrap();
    r.run(&f.full).unwrap();
    let s = r.summary(&f.full);
    assert!(s.precision >= 0.98 && s.recall >= 0.9, "{s:?}");
    assert!(s.pose_rmse_m <= 0.3, "pose RMSE {}", s.pose_rmse_m);
    let lives = ekf_slam::utias::diagnose::landmark_lives(&f.full, &f.cfg, None).unwrap();
    let alive = |l: &&ekf_slam::utias::diagnose::LandmarkLife| l.retired_t.is_none();
    let robots: Vec<_> = lives.iter().filter(alive).filter(|l| matches!(l.identity, Some(Subject::Robot(_)))).collect();
    assert_eq!(robots.len(), s.robot_landmarks_surviving);
    // A robot landmark alive at the end: matched for minutes, from all round, its
    // readings' true positions within a few decimetres, and never expected in view
    // after its last sighting, so its existence never lost anything…
    let parked = robots
        .iter()
        .find(|l| l.matches >= 20 && l.viewpoint_spread_rad >= 1.0 && l.spread_m < 0.3 && l.misses_after == 0)
        .expect("the parked robot of docs/utias.md");
    assert_eq!(parked.existence_end, f.cfg.filter.association.existence_max);
    // …exactly like a true landmark, alive and correct, last seen before it and not
    // expected in view since: no rule on the filter's evidence retires the one and
    // keeps the other.
    assert!(lives.iter().filter(alive).any(|l| matches!(l.identity, Some(Subject::Landmark(_)))
        && l.misses_after == 0
        && l.last_seen_t < parked.last_seen_t
        && l.matches >= parked.matches));
}

#[test]
fn the_landmark_lives_agree_with_the_summary_on_the_first_300_s() {
    let f = fixture();
    let tl = f.full.truncated(SLICE_S);
    let mut r = Replayer::new(&tl, Mode::Unknown, &f.cfg).unwrap();
    r.run(&tl).unwrap();
    let s = r.summary(&tl);
    let lives = ekf_slam::utias::diagnose::landmark_lives(&tl, &f.cfg, None).unwrap();
    // The diagnosis replays the same filter: the same births, matches and survivors.
    assert_eq!(lives.len(), s.born);
    assert_eq!(lives.iter().map(|l| l.matches as usize).sum::<usize>(), s.matches);
    let alive: Vec<u32> = lives.iter().filter(|l| l.retired_t.is_none()).map(|l| l.id).collect();
    assert_eq!(alive, r.filter().landmark_ids());
    let robots_alive =
        lives.iter().filter(|l| l.retired_t.is_none() && matches!(l.identity, Some(Subject::Robot(_)))).count();
    assert_eq!(robots_alive, s.robot_landmarks_surviving);
    for l in &lives {
        // A landmark's sightings lie inside its life; its existence stays inside the
        // filter's bounds while alive.
        assert!(l.born_t <= l.last_seen_t && l.frames_seen >= 1 && l.span_frames >= l.frames_seen, "{l:?}");
        assert!(l.misses_after <= l.frames_after, "{l:?}");
        if l.retired_t.is_none() {
            let a = &f.cfg.filter.association;
            assert!(l.existence_end >= a.existence_floor && l.existence_end <= a.existence_max, "{l:?}");
        }
    }
}
