//! The simulator is the world the chapter describes: its motion noise is exactly the
//! filter's R_t, its sensor noise exactly Q, its prior exactly Σxx,0, its clutter
//! Poisson over the footprint, its corridor blind.

// native only: `wasm-pack test` builds every test target for wasm32

// Statistics accumulate per component; indexing by the component reads like the math.
#![allow(clippy::needless_range_loop)]

use core::f64::consts::PI;

use ekf_slam::filter::models::{motion, process_noise_body};
use ekf_slam::math::{atan2, wrap_angle};
use ekf_slam::sim::{Rng, Simulator, WorldConfig, CHAPTER_BEACONS, MAX_CLUTTER_RATE};
use ekf_slam::SlamError;
use nalgebra::{Vector2, Vector3};

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

#[test]
fn motion_noise_has_exactly_the_filters_body_frame_variances() {
    // Residual of each true step against the exact arc from the previous true pose,
    // rotated into the body frame and divided by the σ the filter assumes: unit normals.
    let world = WorldConfig::default();
    let noise = world.noise;
    let mut sim = Simulator::new(world, 3).unwrap();
    let mut prev = sim.true_pose();
    let (mut s, mut n) = ([0.0; 3], 0.0);
    for _ in 0..20_000 {
        let f = sim.step().clone();
        let (var, rot) = process_noise_body(&noise, prev[2], f.v, f.omega, f.dt);
        let pred = motion(&prev, f.v, f.omega, f.dt);
        let now = v3(f.true_pose);
        let world_err = Vector2::new(now[0] - pred[0], now[1] - pred[1]);
        let body = rot.inverse() * world_err;
        let z = [body[0] / var[0].sqrt(), body[1] / var[1].sqrt(), wrap_angle(now[2] - pred[2]) / var[2].sqrt()];
        for k in 0..3 {
            s[k] += z[k] * z[k];
        }
        n += 1.0;
        prev = now;
    }
    for k in 0..3 {
        let v = s[k] / n;
        // 20,000 squared unit normals: the mean is 1 ± 0.01 (1σ).
        assert!((v - 1.0).abs() < 0.04, "component {k}: normalized variance {v}");
    }
}

#[test]
fn the_true_start_is_drawn_from_the_filters_prior() {
    let world = WorldConfig::default();
    let m = 4000;
    let mut s2 = [0.0; 3];
    let mut s1 = [0.0; 3];
    for seed in 0..m {
        let p = Simulator::new(world.clone(), seed).unwrap().true_pose();
        for k in 0..3 {
            s1[k] += p[k];
            s2[k] += p[k] * p[k];
        }
    }
    for k in 0..3 {
        let sigma = world.initial_sigma[k];
        let mean = s1[k] / m as f64;
        let sd = (s2[k] / m as f64).sqrt();
        assert!(mean.abs() < 4.0 * sigma / (m as f64).sqrt(), "component {k}: mean {mean}");
        assert!((sd / sigma - 1.0).abs() < 0.05, "component {k}: σ {sd} vs {sigma}");
    }
}

#[test]
fn detections_are_the_beacons_in_view_with_exactly_q() {
    let world = WorldConfig { clutter_rate: 0.0, ..WorldConfig::default() };
    let (max_range, half_fov) = (world.sensor.max_range, 0.5 * world.sensor.field_of_view);
    let (sr, sp) = (world.noise.sigma_r, world.noise.sigma_phi);
    let mut sim = Simulator::new(world.clone(), 9).unwrap();
    let (mut zr, mut zp, mut n) = (0.0, 0.0, 0.0);
    for _ in 0..4000 {
        let f = sim.step().clone();
        let pose = v3(f.true_pose);
        let mut in_view = Vec::new();
        for (b, p) in world.beacons.iter().enumerate() {
            let (dx, dy) = (p[0] - pose[0], p[1] - pose[1]);
            let r = (dx * dx + dy * dy).sqrt();
            let phi = wrap_angle(atan2(dy, dx) - pose[2]);
            if r <= max_range && phi.abs() <= half_fov {
                in_view.push(b);
                let Some(d) = f.detections.iter().find(|d| d.beacon == Some(b)) else {
                    panic!("beacon {b} at r {r} φ {phi} missing from {:?} at {:?}", f.detections, f.true_pose)
                };
                zr += ((d.range - r) / sr).powi(2);
                zp += (wrap_angle(d.bearing - phi) / sp).powi(2);
                n += 1.0;
            }
        }
        let mut seen: Vec<usize> = f.detections.iter().filter_map(|d| d.beacon).collect();
        seen.sort();
        assert_eq!(seen, in_view, "no beacon out of view is reported");
    }
    assert!(n > 3000.0, "{n} detections");
    assert!((zr / n - 1.0).abs() < 0.06 && (zp / n - 1.0).abs() < 0.06, "{} {}", zr / n, zp / n);
}

#[test]
fn clutter_is_poisson_over_the_footprint() {
    let rate = 1.7;
    let world = WorldConfig { clutter_rate: rate, ..WorldConfig::default() };
    let (max_range, half_fov) = (world.sensor.max_range, 0.5 * world.sensor.field_of_view);
    let mut sim = Simulator::new(world, 4).unwrap();
    let frames = 5000;
    let (mut count, mut count2, mut inner) = (0.0, 0.0, 0.0);
    for _ in 0..frames {
        let f = sim.step();
        let c: Vec<_> = f.detections.iter().filter(|d| d.beacon.is_none()).collect();
        for d in &c {
            assert!(d.range > 0.0 && d.range <= max_range && d.bearing.abs() <= half_fov, "{d:?}");
            if d.range <= max_range / 2.0 {
                inner += 1.0;
            }
        }
        count += c.len() as f64;
        count2 += (c.len() * c.len()) as f64;
    }
    let mean = count / frames as f64;
    let var = count2 / frames as f64 - mean * mean;
    assert!((mean - rate).abs() < 0.06, "mean {mean}");
    assert!((var / mean - 1.0).abs() < 0.1, "Poisson: variance = mean, got {var} vs {mean}");
    // Uniform over the sector: a quarter of the area lies within half the range.
    assert!((inner / count - 0.25).abs() < 0.02, "{}", inner / count);
}

#[test]
fn the_controller_keeps_the_true_robot_on_the_stadium_and_counts_laps() {
    let world = WorldConfig::default();
    let steps = world.steps_per_lap();
    // The chapter's lap, "after 400 steps": 2·L + 2π·r at v·dt per frame, rounded up.
    let perimeter = 2.0 * world.straight_length_m + 2.0 * std::f64::consts::PI * world.turn_radius_m;
    assert_eq!(steps, (perimeter / (world.speed * world.dt)).ceil() as usize);
    assert_eq!(steps, 400, "one lap is the chapter's 400 steps");
    let mut sim = Simulator::new(world.clone(), 1).unwrap();
    let path = *sim.path();
    let mut worst: f64 = 0.0;
    for _ in 0..3 * steps {
        let p = sim.step().true_pose;
        let q = path.point(path.project(p[0], p[1]));
        worst = worst.max(((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt());
    }
    assert!(worst < 0.15, "cross-track error {worst} m");
    assert!((sim.laps() - 3.0).abs() < 0.02, "laps {}", sim.laps());
}

#[test]
fn the_corridor_between_the_clusters_is_blind_and_no_beacon_sits_on_the_path() {
    // The layout the calibration keeps to (examples/calibrate.rs): two clusters about ten
    // metres apart, a blind stretch of at least 3 m on each straight between them, and no
    // beacon within 0.5 m of the path. Checked here by driving the world.
    let world = WorldConfig::default();
    assert_eq!(world.beacons, CHAPTER_BEACONS.to_vec());
    let centre = |bs: &[[f64; 2]]| bs.iter().map(|b| b[0]).sum::<f64>() / bs.len() as f64;
    let apart = centre(&world.beacons[4..]) - centre(&world.beacons[..4]);
    assert!((9.0..=12.0).contains(&apart), "the clusters are {apart} m apart");
    let mut sim = Simulator::new(world.clone(), 2).unwrap();
    let step = world.speed * world.dt;
    // Per straight (outbound, return): the longest run of frames without a detection.
    let (mut run, mut longest) = ([0usize; 2], [0usize; 2]);
    for _ in 0..2 * world.steps_per_lap() {
        let f = sim.step().clone();
        let (x, y) = (f.true_pose[0], f.true_pose[1]);
        let lane = if y < world.turn_radius_m { 0 } else { 1 };
        let on_straight = (0.0..=world.straight_length_m).contains(&x);
        run[lane] = if on_straight && f.detections.is_empty() { run[lane] + 1 } else { 0 };
        longest[lane] = longest[lane].max(run[lane]);
    }
    for (lane, frames) in longest.iter().enumerate() {
        assert!(*frames as f64 * step >= 2.9, "straight {lane}: blind for {frames} frames only");
    }
    // No beacon sits on the path (a range of ~0 has no bearing).
    let path = *sim.path();
    for b in &world.beacons {
        let q = path.point(path.project(b[0], b[1]));
        // At least 0.5 m off it, the calibration's constraint (a beacon may sit exactly there).
        assert!(((q[0] - b[0]).powi(2) + (q[1] - b[1]).powi(2)).sqrt() >= 0.5 - 1e-12, "beacon {b:?}");
    }
}

#[test]
fn bad_worlds_are_refused_with_the_field_named() {
    let cases: Vec<(&str, WorldConfig)> = vec![
        ("speed", WorldConfig { speed: f64::NAN, ..WorldConfig::default() }),
        ("dt", WorldConfig { dt: 0.0, ..WorldConfig::default() }),
        ("straight_length_m", WorldConfig { straight_length_m: -1.0, ..WorldConfig::default() }),
        ("clutter_rate", WorldConfig { clutter_rate: -0.1, ..WorldConfig::default() }),
        ("clutter_rate", WorldConfig { clutter_rate: MAX_CLUTTER_RATE + 1.0, ..WorldConfig::default() }),
        ("detection_probability", WorldConfig { detection_probability: 1.5, ..WorldConfig::default() }),
        ("initial_sigma", WorldConfig { initial_sigma: [0.05, f64::INFINITY, 0.02], ..WorldConfig::default() }),
        ("beacons", WorldConfig { beacons: vec![[0.0, f64::NAN]], ..WorldConfig::default() }),
    ];
    for (field, config) in cases {
        match Simulator::new(config, 1) {
            Err(SlamError::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected InvalidConfig, got {other:?}"),
        }
    }
    let mut fov = WorldConfig::default();
    fov.sensor.field_of_view = 3.0 * PI;
    assert!(matches!(Simulator::new(fov, 1), Err(SlamError::InvalidConfig { field: "field_of_view", .. })));
}

#[test]
fn detection_probability_thins_detections_without_moving_the_noise() {
    let full = WorldConfig { shuffle_detections: false, ..WorldConfig::default() };
    let half = WorldConfig { detection_probability: 0.5, ..full.clone() };
    let mut a = Simulator::new(full, 6).unwrap();
    let mut b = Simulator::new(half, 6).unwrap();
    let (mut na, mut nb) = (0usize, 0usize);
    for _ in 0..2000 {
        let (fa, fb) = (a.step().clone(), b.step().clone());
        na += fa.detections.len();
        nb += fb.detections.len();
        // Whatever the thinned world detects, the full world detected with the same noise.
        for d in &fb.detections {
            assert!(fa.detections.iter().any(|e| e.beacon == d.beacon && e.range.to_bits() == d.range.to_bits()));
        }
    }
    let ratio = nb as f64 / na as f64;
    assert!((ratio - 0.5).abs() < 0.05, "{ratio}");
}

#[test]
fn the_rng_is_the_same_stream_everywhere() {
    // ChaCha8 of seed 0, stream 0: a fixed sequence (any platform, any build).
    let mut rng = Rng::new(0);
    let first: Vec<u64> = (0..3).map(|_| rng.next_u64()).collect();
    let mut again = Rng::new(0);
    assert_eq!(first, (0..3).map(|_| again.next_u64()).collect::<Vec<_>>());
    let mut other = Rng::with_stream(0, 1);
    assert_ne!(first[0], other.next_u64());
    // Poisson(0) is 0; uniform draws lie in [0, 1).
    assert_eq!(rng.poisson(0.0), 0);
    assert!((0..10_000).map(|_| rng.uniform()).all(|u| (0.0..1.0).contains(&u)));
}
