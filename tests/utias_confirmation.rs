//! The replay's track-confirmation lifecycle (`Replayer::with_confirmation`) on a
//! synthetic run: a landmark seen once and never again is retired when its window has
//! passed, exactly as deleting its rows and columns would; one matched often enough is
//! confirmed and stays.

use ekf_slam::filter::{AssociationConfig, Config, Event};
use ekf_slam::utias::data::{LandmarkTruth, TruthPose};
use ekf_slam::utias::fit::SensorBias;
use ekf_slam::utias::timeline::{Command, Frame, Reading};
use ekf_slam::utias::*;
use nalgebra::Vector3;

const A: u32 = 60; // seen in the first frame only
const B: u32 = 70; // seen in every frame
const FRAMES: usize = 30;

/// A robot standing at the origin, facing +x; frame k at t = 0.25 k.
fn timeline() -> Timeline {
    let frames = (0..FRAMES)
        .map(|k| {
            let mut readings = vec![Reading { barcode: B, range: 3.0, bearing: 0.3 }];
            if k == 0 {
                readings.insert(0, Reading { barcode: A, range: 2.0, bearing: -0.2 });
            }
            Frame { t: 0.25 * k as f64, readings }
        })
        .collect();
    let end = 0.25 * FRAMES as f64;
    Timeline {
        t0: 0.0,
        initial_pose: Vector3::zeros(),
        commands: vec![Command { t: 0.0, v: 0.0, omega: 0.0 }],
        frames,
        truth: vec![TruthPose { t: 0.0, x: 0.0, y: 0.0, theta: 0.0 }, TruthPose { t: end, x: 0.0, y: 0.0, theta: 0.0 }],
        legend: Legend {
            barcodes: vec![(6, A), (7, B)],
            landmarks: vec![
                LandmarkTruth { subject: 6, x: 2.0 * (-0.2f64).cos(), y: 2.0 * (-0.2f64).sin() },
                LandmarkTruth { subject: 7, x: 3.0 * 0.3f64.cos(), y: 3.0 * 0.3f64.sin() },
            ],
        },
        end,
    }
}

fn config() -> ReplayConfig {
    // No existence misses: only the confirmation lifecycle can retire anything here.
    let association = AssociationConfig { provisional: false, existence_miss: 0.0, ..AssociationConfig::default() };
    ReplayConfig {
        filter: Config { association, ..Config::default() },
        step: 0.05,
        velocity_scale: 1.0,
        omega_scale: 1.0,
        command_delay: 0.0,
        bias: SensorBias::default(),
        time_offset: 0.0,
        known_outlier_nis: f64::INFINITY,
    }
}

const CONFIRMATION: Confirmation = Confirmation { confirm_after: 3, confirm_span: 2, confirm_window: 10 };

/// Advances until `frames` frames have been observed.
fn to_frame(r: &mut Replayer, tl: &Timeline, frames: usize) {
    while r.next_frame() < frames {
        r.advance(tl).unwrap().expect("the timeline has that many frames");
    }
}

#[test]
fn an_unconfirmed_landmark_is_retired_when_its_window_has_passed_bit_identically() {
    let tl = timeline();
    let mut with = Replayer::new(&tl, Mode::Unknown, &config()).unwrap().with_confirmation(CONFIRMATION).unwrap();
    let mut without = Replayer::new(&tl, Mode::Unknown, &config()).unwrap();
    // Frame 0 gives birth to both; A's window ends at frame 10 (age 10).
    to_frame(&mut with, &tl, 1);
    let ids = with.filter().landmark_ids();
    assert_eq!(ids.len(), 2);
    let (a, b) = (ids[0], ids[1]);
    to_frame(&mut with, &tl, 10);
    to_frame(&mut without, &tl, 10);
    assert_eq!(with.filter(), without.filter(), "nothing differs before the window has passed");
    to_frame(&mut with, &tl, 11);
    to_frame(&mut without, &tl, 11);
    assert_eq!(with.filter().landmark_ids(), vec![b], "A retired, B (confirmed) kept");
    assert!(with.last_outcomes().iter().all(|o| matches!(o.event, Event::Matched { landmark, .. } if landmark == b)));
    // The retirement is the filter's own deletion of A's rows and columns, nothing else.
    let mut reference = without.filter().clone();
    reference.retire_landmark(a).unwrap();
    assert_eq!(with.filter(), &reference);
    // B stays to the end; the summary counts the retirement.
    with.run(&tl).unwrap();
    assert_eq!(with.filter().landmark_ids(), vec![b]);
    let s = with.summary(&tl);
    assert_eq!((s.born, s.retired), (2, 1), "{s:?}");
    without.run(&tl).unwrap();
    assert_eq!(without.filter().landmark_ids(), vec![a, b]);
}

#[test]
fn a_landmark_matched_often_enough_is_confirmed_and_never_retired_by_the_lifecycle() {
    let tl = timeline();
    // A window longer than the run: nothing is retired, the filter is the plain one's.
    let long = Confirmation { confirm_window: FRAMES as u32 + 5, ..CONFIRMATION };
    let mut r = Replayer::new(&tl, Mode::Unknown, &config()).unwrap().with_confirmation(long).unwrap();
    let mut plain = Replayer::new(&tl, Mode::Unknown, &config()).unwrap();
    r.run(&tl).unwrap();
    plain.run(&tl).unwrap();
    assert_eq!(r.filter(), plain.filter());
    // Needing more matches than B can collect inside the window retires B too, at
    // frame 10 and again at frame 21; each time its next reading gates to nothing and
    // gives birth to it anew (frames 11 and 22), and the last one is inside its window
    // when the run ends (frame 29).
    let strict = Confirmation { confirm_after: 12, confirm_span: 0, confirm_window: 10 };
    let mut r = Replayer::new(&tl, Mode::Unknown, &config()).unwrap().with_confirmation(strict).unwrap();
    r.run(&tl).unwrap();
    let s = r.summary(&tl);
    assert_eq!((s.born, s.retired, s.landmarks_in_filter), (4, 3, 1), "{s:?}");
}

#[test]
fn known_correspondences_ignore_the_lifecycle() {
    let tl = timeline();
    let mut r = Replayer::new(&tl, Mode::Known, &config()).unwrap().with_confirmation(CONFIRMATION).unwrap();
    let mut plain = Replayer::new(&tl, Mode::Known, &config()).unwrap();
    r.run(&tl).unwrap();
    plain.run(&tl).unwrap();
    assert_eq!(r.filter(), plain.filter());
    assert_eq!(r.filter().landmark_ids(), vec![6, 7]);
}

#[test]
fn a_window_no_landmark_could_be_confirmed_in_is_refused() {
    let tl = timeline();
    for (span, window) in [(10, 10), (10, 4)] {
        let c = Confirmation { confirm_after: 1, confirm_span: span, confirm_window: window };
        let e = Replayer::new(&tl, Mode::Unknown, &config()).unwrap().with_confirmation(c).unwrap_err();
        assert!(e.to_string().contains("confirm_window"), "{e}");
    }
}
