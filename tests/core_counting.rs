//! The `entries_touched` counter: (3+2N)² per observation update, 9 + 12N per
//! prediction, 4n + 4 per birth — and that the counter matches what actually changes.

#![cfg(not(target_arch = "wasm32"))] // native only: `wasm-pack test` builds every test target for wasm32

use ekf_slam::{Config, EkfSlam, Feature};
use nalgebra::DMatrix;

/// Landmark j's observation from the current estimate, perturbed by a small,
/// deterministic offset so that no innovation is exactly zero.
fn sighting(f: &EkfSlam, j: usize, step: usize) -> Feature {
    let m = f.landmark_mean(j).unwrap();
    let p = f.pose();
    let (dx, dy) = (m[0] - p[0], m[1] - p[1]);
    let wobble = ((j * 31 + step * 17) % 13) as f64 / 13.0 - 0.5;
    Feature::known((dx * dx + dy * dy).sqrt() + 0.02 * wobble, dy.atan2(dx) - p[2] - 0.01 * wobble, j as u32)
}

/// A filter with `n` landmarks (ids 0..n) spread around the robot, driven and
/// re-observed for a few frames, so that every block of Σ is correlated with every
/// other (a landmark seen only at its birth is correlated with the rest only through the
/// pose at that instant, which makes some rows of ΣHᵀ vanish exactly).
fn filter_with(n: usize) -> EkfSlam {
    let mut f = EkfSlam::new(Config::default()).unwrap();
    for j in 0..n {
        let before = f.entries_touched();
        let dim = f.dim();
        let bearing = -3.0 + 6.0 * (j as f64 + 0.5) / n as f64;
        f.observe(&[Feature::known(1.0 + 0.05 * j as f64, bearing, j as u32)]).unwrap();
        // A birth appends two rows of length dim + 1 and dim + 2: 4n + 4 logical entries.
        assert_eq!(f.entries_touched() - before, (4 * dim + 4) as u64, "birth at dim {dim}");
    }
    for step in 0..3 {
        f.predict(0.3, 0.2, 0.1).unwrap();
        let frame: Vec<Feature> = (0..n).map(|j| sighting(&f, j, step)).collect();
        f.observe(&frame).unwrap();
    }
    f
}

/// The number of entries of the dense Σ that differ (bitwise) between two snapshots.
fn changed(a: &DMatrix<f64>, b: &DMatrix<f64>) -> usize {
    a.iter().zip(b.iter()).filter(|(x, y)| x.to_bits() != y.to_bits()).count()
}

#[test]
fn an_observation_update_writes_every_entry_of_sigma() {
    for n in [1usize, 4, 16, 64] {
        let mut f = filter_with(n);
        let dim = 3 + 2 * n;
        assert_eq!(f.dim(), dim);
        // Observe the middle landmark close to where the filter expects it.
        let z = sighting(&f, n / 2, 99);
        let sigma_before = f.covariance();
        let before = f.entries_touched();
        f.observe(&[z]).unwrap();
        assert_eq!(f.entries_touched() - before, (dim * dim) as u64, "N = {n}");
        // The counter is not a formula pasted beside the code: the update really does
        // change every one of the (3+2N)² entries (the gain is dense).
        assert_eq!(changed(&sigma_before, &f.covariance()), dim * dim, "N = {n}");
    }
}

#[test]
fn a_prediction_writes_nine_plus_twelve_n_entries() {
    for n in [1usize, 4, 16, 64] {
        let mut f = filter_with(n);
        let dim = 3 + 2 * n;
        let sigma_before = f.covariance();
        let before = f.entries_touched();
        f.predict(0.5, -0.3, 0.2).unwrap();
        assert_eq!(f.entries_touched() - before, (9 + 12 * n) as u64, "N = {n}");
        let sigma = f.covariance();
        // Only the pose rows and columns are written: Σxx (9) and Σxm, Σmx (2 × 3 × 2N).
        // Of those, the heading row of Σxm is rewritten with its own value (G_x's last
        // row is e₃ᵀ), so exactly 9 + 2 × 2 × 2N entries change.
        let c = changed(&sigma_before, &sigma);
        assert_eq!(c, 9 + 8 * n, "N = {n}: {c} entries changed");
        let mm = |s: &DMatrix<f64>| s.view((3, 3), (dim - 3, dim - 3)).clone_owned();
        assert_eq!(changed(&mm(&sigma_before), &mm(&sigma)), 0, "N = {n}: the map–map block moved");
    }
}

#[test]
fn a_birth_writes_four_n_plus_four_entries_and_keeps_the_old_block() {
    for n in [1usize, 4, 16, 64] {
        let mut f = filter_with(n);
        let dim = f.dim();
        let sigma_before = f.covariance();
        let before = f.entries_touched();
        f.observe(&[Feature::known(2.0, 0.1, 10_000)]).unwrap();
        assert_eq!(f.entries_touched() - before, (4 * dim + 4) as u64, "N = {n}");
        let sigma = f.covariance();
        assert_eq!(sigma.nrows(), dim + 2);
        // The old dim × dim block is unchanged, bit for bit.
        let old = sigma.view((0, 0), (dim, dim)).clone_owned();
        assert_eq!(changed(&sigma_before, &old), 0, "N = {n}");
    }
}
