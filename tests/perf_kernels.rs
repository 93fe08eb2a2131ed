//! Correctness of the performance kernels: the fast downdate against its portable
//! reference, the joint update against sequential updates at a fixed linearization, and
//! Σ's growth (amortised births, capped capacity, the landmark cap checked first).

mod common;

use common::{filter_with, max_abs_diff, sighting};

use ekf_slam::filter::{packed_len, PackedSymmetric, UpdateMode};
use ekf_slam::{Config, EkfSlam, Feature, SlamError};
use nalgebra::DMatrix;

/// A deterministic, well-spread value in (−1, 1) for index i and a salt.
fn val(i: usize, salt: u64) -> f64 {
    let mut x = (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ salt.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 31;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

fn packed(n: usize, salt: u64) -> PackedSymmetric {
    PackedSymmetric::from_packed(n, (0..packed_len(n)).map(|i| val(i, salt)).collect()).unwrap()
}

#[test]
fn the_fast_downdate_equals_the_reference_bit_for_bit() {
    // Every pair count the blocked kernel splits into (1..4 pairs per sweep, then the
    // remainder), odd and even row lengths, sizes around the vector width, and every
    // n mod 4 (the rows go four at a time, then the last n mod 4 one by one).
    for n in [1usize, 2, 3, 4, 5, 6, 7, 8, 9, 10, 31, 64, 203] {
        for comps in [2usize, 4, 6, 8, 10, 12, 16, 18] {
            let salt = (n * 100 + comps) as u64;
            let k: Vec<f64> = (0..comps * n).map(|i| val(i, salt + 1)).collect();
            let p: Vec<f64> = (0..comps * n).map(|i| val(i, salt + 2)).collect();
            let mut fast = packed(n, salt);
            let mut reference = fast.clone();
            fast.downdate(&k, &p, comps);
            reference.downdate_reference(&k, &p, comps);
            let differ =
                fast.as_packed().iter().zip(reference.as_packed()).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            assert_eq!(differ, 0, "n = {n}, {comps} components: {differ} entries differ");
            // And it did something: the update is not a no-op.
            assert_ne!(fast, packed(n, salt), "n = {n}, {comps} components");
        }
    }
}

#[test]
fn the_downdate_is_the_dense_rank_m_update() {
    let n = 37;
    let comps = 8;
    let mut s = packed(n, 7);
    let dense = s.to_dense();
    let k = DMatrix::from_fn(n, comps, |i, c| val(c * n + i, 8));
    let p = DMatrix::from_fn(n, comps, |i, c| val(c * n + i, 9));
    s.downdate(k.as_slice(), p.as_slice(), comps);
    // The kernel writes the lower triangle of Σ − K Pᵀ.
    let expect = &dense - &k * p.transpose();
    for i in 0..n {
        for j in 0..=i {
            assert!((s.get(i, j) - expect[(i, j)]).abs() < 1e-13, "({i}, {j})");
        }
    }
}

/// Sightings of the landmarks in `slots`, alternately a fraction of a σ either side of
/// where the filter expects them.
fn frame(f: &EkfSlam, slots: &[usize]) -> Vec<Feature> {
    slots
        .iter()
        .enumerate()
        .map(|(o, &s)| {
            let sign = if o % 2 == 0 { 1.0 } else { -1.0 };
            sighting(f, s, sign * 0.05, -sign * 0.02)
        })
        .collect()
}

#[test]
fn the_joint_update_equals_sequential_updates_at_one_linearization_point() {
    for (n, slots) in [(6usize, vec![0, 2, 5]), (40, vec![1, 12, 25, 39]), (40, vec![3, 4])] {
        let mut joint = filter_with(n, UpdateMode::Joint);
        let z = frame(&joint, &slots);
        let mut fixed = joint.clone();
        let prior = joint.clone();
        joint.observe(&z).unwrap();
        fixed.fold_at_fixed_linearization(&z).unwrap();
        let dm = max_abs_diff(joint.mean(), fixed.mean());
        let dc = max_abs_diff(joint.packed_covariance(), fixed.packed_covariance());
        assert!(dm < 1e-10 && dc < 1e-10, "n = {n}: |Δμ| = {dm:e}, |ΔΣ| = {dc:e}");
        // Not vacuous: the frame moved the state by far more than the tolerance, and the
        // sequential fold that re-linearizes after each observation does differ.
        let moved = max_abs_diff(joint.mean(), prior.mean());
        assert!(moved > 1e-3, "n = {n}: the frame moved μ by only {moved:e}");
        let mut relinearized = EkfSlam::from_state({
            let mut s = prior.export_state();
            s.config.update_mode = UpdateMode::Sequential;
            s
        })
        .unwrap();
        relinearized.observe(&z).unwrap();
        let dr = max_abs_diff(joint.mean(), relinearized.mean());
        assert!(dr > 1e3 * dm.max(1e-16), "n = {n}: re-linearizing changed μ by only {dr:e}");
    }
}

#[test]
fn births_reallocate_sigma_a_logarithmic_number_of_times() {
    let max = 600;
    let mut f = EkfSlam::new(Config { max_landmarks: max, ..Config::default() }).unwrap();
    let mut reallocations = 0;
    let mut cap = f.covariance_capacity_bytes();
    for j in 0..max {
        let bearing = -3.0 + 6.0 * (j as f64 + 0.5) / max as f64;
        f.observe(&[Feature::known(1.0 + 0.003 * j as f64, bearing, j as u32)]).unwrap();
        let now = f.covariance_capacity_bytes();
        if now != cap {
            reallocations += 1;
            // In entries: the new capacity is at least the old one and half of it again.
            assert!(
                now / 8 >= cap / 8 + cap / 16 || now == packed_len(3 + 2 * max) * 8,
                "growth from {cap} to {now} is not geometric"
            );
            cap = now;
        }
    }
    // Growing by half from 6 entries to packed_len takes about log_1.5(packed_len / 6)
    // steps (≈ 30 here); one reallocation per birth would be 600.
    let bound = ((packed_len(3 + 2 * max) as f64 / 6.0).ln() / 1.5f64.ln()).ceil() as usize + 1;
    assert!(reallocations <= bound, "{reallocations} reallocations for {max} births (bound {bound})");
    // At the cap the buffer is exactly Σ: no growth slack beyond max_landmarks.
    assert_eq!(f.covariance_capacity_bytes(), packed_len(3 + 2 * max) * 8);
}

#[test]
fn the_landmark_cap_is_enforced_before_anything_is_allocated() {
    let mut f = EkfSlam::new(Config { max_landmarks: 5, ..Config::default() }).unwrap();
    for j in 0..5u32 {
        f.observe(&[Feature::known(1.0 + 0.1 * j as f64, 0.3 * j as f64 - 0.6, j)]).unwrap();
    }
    let before = f.clone();
    let cap = f.covariance_capacity_bytes();
    // A sixth landmark by id, alone or next to a valid update of a known one.
    for features in
        [vec![Feature::known(2.0, 0.1, 99)], vec![Feature::known(1.0, -0.6, 0), Feature::known(2.5, 0.2, 98)]]
    {
        let err = f.observe(&features).unwrap_err();
        assert_eq!(err, SlamError::CapacityExceeded { max_landmarks: 5, requested: 6 });
        assert_eq!(f, before, "a refused frame changed the filter");
        assert_eq!(f.covariance_capacity_bytes(), cap, "a refused frame reserved memory");
    }
    // A bare feature that would be a sixth is skipped instead, and reserves nothing either.
    let mut g = f.clone();
    let events = g.observe(&[Feature::known(1.0, -0.6, 0), Feature::bare(2.5, 0.2)]).unwrap();
    assert!(matches!(events[..], [ekf_slam::Event::Matched { .. }, _]), "{events:?}");
    assert_eq!(g.landmark_count(), 5);
    assert_eq!(g.covariance_capacity_bytes(), cap, "a skipped birth reserved memory");
}

#[test]
fn the_pose_column_transform_is_the_matrix_product_bit_for_bit() {
    let n = 41;
    let mut s = packed(n, 11);
    let before = s.clone();
    let g = nalgebra::Matrix3::from_fn(|r, c| val(r * 3 + c, 12));
    s.transform_pose_columns(&g);
    for i in 0..n {
        for j in 0..=i {
            let expect = if i >= 3 && j < 3 {
                (g * nalgebra::Vector3::new(before.get(i, 0), before.get(i, 1), before.get(i, 2)))[j]
            } else {
                before.get(i, j)
            };
            assert_eq!(s.get(i, j).to_bits(), expect.to_bits(), "({i}, {j})");
        }
    }
}
