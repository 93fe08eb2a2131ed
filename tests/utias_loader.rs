//! The MRCLAM loader: column mapping, the barcode trap, row counts, and clear errors on
//! malformed files.

mod common;

use common::{utias_files, utias_texts};

use ekf_slam::utias::{Dataset, Files, Subject, Timeline};

#[test]
fn row_counts_match_the_readme() {
    let t = utias_texts();
    let d = Dataset::parse(utias_files(&t)).unwrap();
    assert_eq!(d.odometry.len(), 95_818);
    assert_eq!(d.measurements.len(), 7_720);
    assert_eq!(d.ground_truth.len(), 87_676);
    assert_eq!(d.legend.landmarks.len(), 15);
    assert_eq!(d.legend.barcodes.len(), 20);
}

#[test]
fn columns_map_to_their_fields() {
    let t = utias_texts();
    let d = Dataset::parse(utias_files(&t)).unwrap();
    // Odometry.csv rows 1 and 4: time, forward velocity, angular velocity.
    assert_eq!((d.odometry[0].t, d.odometry[0].v, d.odometry[0].omega), (1248297556.158, 0.0, 0.0));
    assert_eq!((d.odometry[3].v, d.odometry[3].omega), (0.075, 0.24));
    // Measurement.csv row 1: time, barcode, range, bearing.
    let m = d.measurements[0];
    assert_eq!((m.t, m.barcode, m.range, m.bearing), (1248297567.247, 27, 1.192, 0.485));
    // Groundtruth.csv row 1: time, x, y, orientation.
    let g = d.ground_truth[0];
    assert_eq!((g.t, g.x, g.y, g.theta), (1248297556.136, 1.298129, 1.8831521, 2.8287));
    // Landmark_Groundtruth.csv: subject 6 at (0.487, −4.951); the std columns are ignored.
    let l = d.legend.landmark(6).unwrap();
    assert_eq!((l.x, l.y), (0.48704624, -4.95127346));
}

#[test]
fn the_measurement_column_holds_barcodes_not_subjects() {
    let t = utias_texts();
    let d = Dataset::parse(utias_files(&t)).unwrap();
    // Barcode 5 is robot 1, not landmark/subject 5; barcode 27 (the first reading) is
    // landmark 13; barcode 7 is landmark 15 although subject 7 exists (barcode 90).
    assert_eq!(d.legend.subject_of(5), Some(Subject::Robot(1)));
    assert_eq!(d.legend.subject_of(27), Some(Subject::Landmark(13)));
    assert_eq!(d.legend.subject_of(7), Some(Subject::Landmark(15)));
    assert_eq!(d.legend.subject_of(90), Some(Subject::Landmark(7)));
    assert_eq!(d.legend.subject_of(6), None, "6 is a subject number, not a barcode");
    // Raw values above 20 exist, so they cannot be subject numbers (1–20).
    let above = d.measurements.iter().filter(|m| m.barcode > 20).count();
    assert!(above > 3000, "{above} readings carry a value above 20");
    let robots =
        d.measurements.iter().filter(|m| matches!(d.legend.subject_of(m.barcode), Some(Subject::Robot(_)))).count();
    assert_eq!(robots, 1_277);
    // Read as subjects, values 1–5 would be robots: far fewer readings than the truth.
    let naive = d.measurements.iter().filter(|m| m.barcode <= 5).count();
    assert_ne!(naive, robots);
    // Every landmark subject is seen at least once through its barcode.
    for l in &d.legend.landmarks {
        assert!(d.measurements.iter().any(|m| d.legend.subject_of(m.barcode) == Some(Subject::Landmark(l.subject))));
    }
}

#[test]
fn the_timeline_starts_at_the_interpolated_truth_and_keeps_every_reading() {
    let t = utias_texts();
    let d = Dataset::parse(utias_files(&t)).unwrap();
    let tl = Timeline::from_dataset(&d, 0.0).unwrap();
    // The first odometry time lies between truth rows 1 and 2 (…56.136, …56.173).
    let (a, b) = (d.ground_truth[0], d.ground_truth[1]);
    let s = (d.odometry[0].t - a.t) / (b.t - a.t);
    assert!((tl.initial_pose[0] - (a.x + s * (b.x - a.x))).abs() < 1e-9);
    assert!(tl.initial_pose[0] != a.x && tl.initial_pose[0] != b.x);
    let readings: usize = tl.frames.iter().map(|f| f.readings.len()).sum();
    assert_eq!(readings, d.measurements.len());
    assert!(tl.frames.len() < readings, "readings of one image share a frame");
    // Only command changes are kept, and they replay the same commands.
    assert!(tl.commands.len() < d.odometry.len() / 2);
    for w in tl.commands.windows(2) {
        assert!(w[0].t <= w[1].t && (w[0].v, w[0].omega) != (w[1].v, w[1].omega));
    }
}

#[test]
fn truth_interpolation_takes_the_short_way_round() {
    let text = "time,x,y,orientation\n0,0,0,3.1\n1,1,2,-3.1\n";
    let t = utias_texts();
    let mut f = utias_files(&t);
    f.groundtruth = text;
    let d = Dataset::parse(f).unwrap();
    let p = d.truth_at(0.5).unwrap();
    assert!((p[0] - 0.5).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12);
    // Halfway from 3.1 to −3.1 through ±π, not through 0.
    assert!(p[2].abs() > 3.1, "{}", p[2]);
    assert!(d.truth_at(-0.1).is_none() && d.truth_at(1.1).is_none());
}

#[test]
fn malformed_files_give_clear_errors() {
    let t = utias_texts();
    let cases: Vec<(usize, &str, &str)> = vec![
        (0, "time,forward_velocity,angular_velocity\n1,0.1\n", "expected 3 columns"),
        (0, "time,forward_velocity,angular_velocity\n1,abc,0\n", "not a finite number"),
        (0, "time,forward_velocity,angular_velocity\n2,0,0\n1,0,0\n", "comes before"),
        (0, "t,v,w\n1,0,0\n", "expected the header"),
        (0, "", "empty"),
        (1, "time,subject_nb,range,bearing\n1,999,1.0,0.1\n", "barcode 999 is not in Barcodes.csv"),
        (1, "time,subject_nb,range,bearing\n1,27,-1.0,0.1\n", "range must be positive"),
        (1, "time,subject_nb,range,bearing\n1,2.5,1.0,0.1\n", "not a non-negative integer"),
        (4, "subject_nb,barcode_nb\n1,5\n2,5\n", "appears twice"),
    ];
    for (which, text, needle) in cases {
        let mut v = t.clone();
        v[which] = text.to_string();
        let e = Dataset::parse(utias_files(&v)).expect_err(needle);
        let msg = e.to_string();
        assert!(msg.contains(needle), "{msg} should mention {needle}");
        assert!(msg.contains(Files::NAMES[which]), "{msg} should name {}", Files::NAMES[which]);
    }
}
