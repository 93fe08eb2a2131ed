//! Same seed, same bits: the simulator's trajectories and every lab's filter state are
//! bit-identical run after run, however the run is chunked. The recorded hashes that the
//! wasm build must reproduce are checked by `tests/lab_state_hashes.rs`.

mod common;

use common::bits;

use ekf_slam::labs::{self, LoopConfig, LoopLab, NeesConfig, NeesLab, PoisonedConfig, PoisonedWeb};
use ekf_slam::sim::{Simulator, WorldConfig};

#[test]
fn the_simulator_repeats_itself_bit_for_bit() {
    let world = WorldConfig { clutter_rate: 0.7, ..WorldConfig::default() };
    let mut a = Simulator::new(world.clone(), 42).unwrap();
    let mut b = Simulator::new(world, 42).unwrap();
    for _ in 0..1500 {
        let (fa, fb) = (a.step().clone(), b.step().clone());
        assert_eq!(bits(&fa.true_pose), bits(&fb.true_pose));
        assert_eq!(fa.v.to_bits(), fb.v.to_bits());
        assert_eq!(fa.omega.to_bits(), fb.omega.to_bits());
        assert_eq!(fa.detections.len(), fb.detections.len());
        for (x, y) in fa.detections.iter().zip(&fb.detections) {
            assert_eq!(
                (x.range.to_bits(), x.bearing.to_bits(), x.beacon),
                (y.range.to_bits(), y.bearing.to_bits(), y.beacon)
            );
        }
    }
}

#[test]
fn clutter_and_detection_order_do_not_move_the_true_robot() {
    // Motion, sensor noise, clutter and order draw from separate streams of the seed.
    let quiet = WorldConfig { clutter_rate: 0.0, shuffle_detections: false, ..WorldConfig::default() };
    let noisy = WorldConfig { clutter_rate: 3.0, shuffle_detections: true, ..WorldConfig::default() };
    let mut a = Simulator::new(quiet, 5).unwrap();
    let mut b = Simulator::new(noisy, 5).unwrap();
    let mut clutter = 0;
    for _ in 0..800 {
        let (fa, fb) = (a.step().clone(), b.step().clone());
        assert_eq!(bits(&fa.true_pose), bits(&fb.true_pose));
        // The same beacons, with the same noise, in some order.
        let mut ra: Vec<_> = fa.detections.iter().map(|d| (d.beacon, d.range.to_bits())).collect();
        let mut rb: Vec<_> =
            fb.detections.iter().filter(|d| d.beacon.is_some()).map(|d| (d.beacon, d.range.to_bits())).collect();
        ra.sort();
        rb.sort();
        assert_eq!(ra, rb);
        clutter += fb.detections.len() - rb.len();
    }
    assert!(clutter > 2000, "the noisy world has clutter: {clutter}");
}

#[test]
fn the_loop_lab_is_bit_identical_across_runs_and_chunkings() {
    for diagonal_only in [false, true] {
        let config = LoopConfig { seed: 7, diagonal_only, ..LoopConfig::default() };
        let mut a = LoopLab::new(config.clone()).unwrap();
        let mut b = LoopLab::new(config).unwrap();
        let sa = a.step(1000);
        for _ in 0..40 {
            b.step(25);
        }
        let sb = b.snapshot();
        assert_eq!(a.filter(), b.filter(), "EkfSlam equality is bit equality of μ, Σ and bookkeeping");
        assert_eq!(labs::state_hash(a.filter()), labs::state_hash(b.filter()));
        assert_eq!(bits(&sa.true_pose), bits(&sb.true_pose));
        assert_eq!(sa.nees.to_bits(), sb.nees.to_bits());
    }
}

#[test]
fn the_poisoned_web_is_bit_identical_across_runs() {
    let config = PoisonedConfig { seed: 11, ..PoisonedConfig::default() };
    let mut a = PoisonedWeb::new(config.clone()).unwrap();
    let mut b = PoisonedWeb::new(config).unwrap();
    let sa = a.step(600);
    let mut events = Vec::new();
    for _ in 0..6 {
        events.extend(b.step(100).events);
    }
    assert_eq!(a.filter(), b.filter());
    assert_eq!(sa.events, events);
    assert_eq!(sa.wrong_associations, b.snapshot().wrong_associations);
}

#[test]
fn the_nees_lab_gives_the_same_curve_in_any_chunks() {
    let config = NeesConfig { runs: 6, laps: 0.5, seed: 3, ..NeesConfig::default() };
    let mut whole = NeesLab::new(config.clone()).unwrap();
    assert_eq!(whole.advance(usize::MAX), 1.0);
    let mut chunked = NeesLab::new(config).unwrap();
    let mut last = 0.0;
    while !chunked.is_done() {
        let p = chunked.advance(37);
        assert!(p >= last && p <= 1.0);
        last = p;
    }
    assert_eq!(bits(whole.mean_nees()), bits(chunked.mean_nees()));
    assert_eq!(bits(whole.single_run_nees()), bits(chunked.single_run_nees()));
}
