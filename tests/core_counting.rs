//! The `entries_touched` counter: (3+2N)² per observation update, 9 + 12N per
//! prediction, 4n + 4 per birth — and that the counter matches what actually changes.

mod common;

use common::{filter_with, sighting};

use ekf_slam::filter::UpdateMode;
use ekf_slam::{Config, EkfSlam, Feature};
use nalgebra::DMatrix;

/// The number of entries of the dense Σ that differ (bitwise) between two snapshots.
fn changed(a: &DMatrix<f64>, b: &DMatrix<f64>) -> usize {
    a.iter().zip(b.iter()).filter(|(x, y)| x.to_bits() != y.to_bits()).count()
}

#[test]
fn an_observation_update_writes_every_entry_of_sigma() {
    for n in [1usize, 4, 16, 64] {
        let mut f = filter_with(n, UpdateMode::Sequential);
        let dim = 3 + 2 * n;
        assert_eq!(f.dim(), dim);
        // Observe the middle landmark close to where the filter expects it.
        let z = sighting(&f, n / 2, 0.01, -0.005);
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
        let mut f = filter_with(n, UpdateMode::Sequential);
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
    // Every birth of a map grown from nothing: it appends two rows of length dim + 1 and
    // dim + 2, 4n + 4 logical entries.
    let mut f = EkfSlam::new(Config::default()).unwrap();
    for j in 0..64 {
        let (before, dim) = (f.entries_touched(), f.dim());
        f.observe(&[Feature::known(1.0 + 0.05 * j as f64, -3.0 + 6.0 * (j as f64 + 0.5) / 64.0, j)]).unwrap();
        assert_eq!(f.entries_touched() - before, (4 * dim + 4) as u64, "birth at dim {dim}");
        assert_eq!(f.dim(), dim + 2);
    }
    // And in a correlated map, whose old block must survive the birth bit for bit.
    for n in [1usize, 4, 16, 64] {
        let mut f = filter_with(n, UpdateMode::Sequential);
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
