//! The χ² quantile (`stats::chi2_quantile`, written in the crate): accurate against the
//! closed forms of the χ² CDF, equal to statrs's `ChiSquared::inverse_cdf` (which the crate
//! used before) within statrs's own convergence, and equal after rounding — to 1e-13
//! relative — for every gate and band the filter, the labs and the figures print. Plus the
//! closed form at 2 degrees of freedom and the edge values.

use ekf_slam::filter::consistency::mean_chi2_band;
use ekf_slam::filter::AssociationConfig;
use ekf_slam::labs::chi2_2_probability;
use ekf_slam::stats::chi2_quantile;
use statrs::distribution::{ChiSquared, ContinuousCDF};

fn statrs_quantile(dof: f64, p: f64) -> f64 {
    ChiSquared::new(dof).unwrap().inverse_cdf(p)
}

/// |a − b| / |b|.
fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// ln Γ(a) for a a positive integer or half-integer, by the recurrence from Γ(1) = 1 and
/// Γ(½) = √π, summed as logarithms (Γ(500) overflows).
fn ln_gamma_exact(a: f64) -> f64 {
    let (mut g, mut x) = if a.fract() == 0.0 { (0.0, 1.0) } else { (0.5 * core::f64::consts::PI.ln(), 0.5) };
    while x < a {
        g += x.ln();
        x += 1.0;
    }
    g
}

/// (P, Q) of χ²(k) at x in closed forms, for the k where they exist without cancellation
/// in either tail: even k (a = k/2 an integer: the Poisson sums Q = e^(−t) Σ_(j<a) tʲ/j!
/// and P = e^(−t) Σ_(j≥a) tʲ/j!, t = x/2, both of positive terms), k = 1 (P = erf √t) and
/// k = 3 (Q = erfc √t + 2 √(t/π) e^(−t)).
fn chi2_cdf_exact(k: f64, x: f64) -> (f64, f64) {
    let t = 0.5 * x;
    if k == 1.0 {
        return (libm::erf(t.sqrt()), libm::erfc(t.sqrt()));
    }
    if k == 3.0 {
        let tail = 2.0 * (t / core::f64::consts::PI).sqrt() * libm::exp(-t);
        return (libm::erf(t.sqrt()) - tail, libm::erfc(t.sqrt()) + tail);
    }
    assert!(k % 2.0 == 0.0);
    let m = (k / 2.0) as usize;
    let e = libm::exp(-t);
    let (mut term, mut q) = (1.0, 0.0);
    for j in 0..m {
        if j > 0 {
            term *= t / j as f64;
        }
        q += term;
    }
    let mut lower = 0.0;
    for j in m..m + 100_000 {
        term *= t / j as f64;
        lower += term;
        if term < lower * 1e-17 {
            break;
        }
    }
    (e * lower, e * q)
}

#[test]
fn is_accurate_against_closed_forms() {
    // The relative error of x, from the residual of the exact CDF at it and the slope
    // there: δx / x = δP / (x f(x)), x f(x) = tᵃ e^(−t) / Γ(a).
    let mut worst = (0.0, 0.0, 0.0);
    let ks: Vec<f64> = [1.0, 3.0]
        .into_iter()
        .chain((2..=60).step_by(2).map(f64::from))
        .chain([120.0, 150.0, 300.0, 1000.0, 1200.0])
        .collect();
    for &k in &ks {
        for p in [1e-6, 1e-4, 0.001, 0.01, 0.025, 0.1, 0.25, 0.5, 0.75, 0.9, 0.975, 0.99, 0.999, 0.9999] {
            // erf's own rounding at small arguments limits the k = 1 and k = 3 checks.
            if k <= 3.0 && k != 2.0 && p < 0.01 {
                continue;
            }
            let x = chi2_quantile(k, p);
            let (lower, upper) = chi2_cdf_exact(k, x);
            let residual = if p <= 0.5 { lower - p } else { (1.0 - p) - upper };
            let (a, t) = (0.5 * k, 0.5 * x);
            let slope = libm::exp(a * t.ln() - t - ln_gamma_exact(a));
            let err = (residual / slope).abs();
            // One degree of freedom has Γ(½), whose logarithm loses a few more bits.
            assert!(err < if k == 1.0 { 3e-14 } else { 8e-15 }, "k = {k}, p = {p}: relative error {err:e}");
            if err > worst.0 {
                worst = (err, k, p);
            }
        }
    }
    eprintln!("largest relative error against the closed forms: {:e} at k = {}, p = {}", worst.0, worst.1, worst.2);
}

#[test]
fn matches_statrs_on_a_grid_of_dof_and_probabilities() {
    // Where statrs's own inversion is sound: it returns NaN for one degree of freedom below
    // the median, stops short of the root for hundreds of degrees of freedom and far in
    // the tails, and its few Newton steps leave some roots about 1e-11 short (χ²(1.5) at
    // p = 0.005 is the worst of this grid); the closed forms above are the exact check.
    let dofs: Vec<f64> = (2..=40).map(f64::from).chain([1.5, 2.5, 45.0, 60.0, 90.0, 120.0, 150.0]).collect();
    let ps: Vec<f64> = [0.001, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 0.975, 0.99, 0.995, 0.999]
        .into_iter()
        .chain((1..20).map(|i| i as f64 / 20.0))
        .collect();
    let mut worst = (0.0, 0.0, 0.0);
    for &k in &dofs {
        for &p in &ps {
            let (ours, theirs) = (chi2_quantile(k, p), statrs_quantile(k, p));
            assert!(ours.is_finite() && ours > 0.0, "k = {k}, p = {p}: {ours}");
            let r = rel(ours, theirs);
            if r > worst.0 {
                worst = (r, k, p);
            }
        }
    }
    eprintln!("largest relative difference from statrs: {:e} at k = {}, p = {}", worst.0, worst.1, worst.2);
    assert!(worst.0 < 1e-10, "k = {}, p = {}: relative difference {:e}", worst.1, worst.2, worst.0);
}

#[test]
fn the_median_of_one_degree_of_freedom() {
    // Φ⁻¹(3/4)², the one closed form below the median at k = 1 the grid above skips.
    let z = 0.674_489_750_196_081_7_f64;
    assert!(rel(chi2_quantile(1.0, 0.5), z * z) < 2e-14, "{}", chi2_quantile(1.0, 0.5));
}

#[test]
fn two_degrees_of_freedom_is_the_closed_form() {
    for p in [1e-9, 0.01, 0.5, 0.9, 0.99, 0.999, 0.999999] {
        let x = chi2_quantile(2.0, p);
        assert_eq!(x, -2.0 * (-p).ln_1p(), "p = {p}");
        // And back through the χ²(2) CDF 1 − e^(−x/2) (the labs' form loses the relative
        // accuracy of a tiny p to cancellation; e^(−x/2) − 1 keeps it).
        assert!(rel(-(-0.5 * x).exp_m1(), p) < 1e-15, "p = {p}");
        if p >= 0.01 {
            assert!(rel(chi2_2_probability(x), p) < 1e-14, "p = {p}");
        }
    }
}

#[test]
fn every_printed_gate_and_band_is_unchanged() {
    // The association's gates (χ²(2) at the default probabilities), as the README, the
    // widgets and the poisoned web's gate attribute print them (9.21, 13.816 …).
    let assoc = AssociationConfig::default();
    for p in [assoc.gate_probability, assoc.new_probability, 0.99, 0.999, 0.95] {
        let (ours, theirs) = (chi2_quantile(2.0, p), statrs_quantile(2.0, p));
        assert_eq!(format!("{ours:.6}"), format!("{theirs:.6}"), "p = {p}");
        assert!(rel(ours, theirs) < 1e-13, "p = {p}: {ours} vs {theirs}");
    }
    // The NEES bands: 40 runs (F4, F7, the NEES lab's default) and one run, at 95 %, and
    // the widget's other run counts up to where statrs's inversion stops converging
    // (about 84 runs; beyond, its bands were off by up to 0.3 %, and the closed-form check
    // above holds this function at 300 degrees of freedom, 100 runs).
    for runs in [1, 2, 5, 10, 20, 40, 60, 80] {
        let (lo, hi) = mean_chi2_band(runs, 3, 0.95);
        let k = 3.0 * runs as f64;
        let (slo, shi) = (statrs_quantile(k, 0.025) / runs as f64, statrs_quantile(k, 0.975) / runs as f64);
        assert_eq!(format!("{lo:.6} {hi:.6}"), format!("{slo:.6} {shi:.6}"), "{runs} runs");
        assert!(rel(lo, slo) < 1e-13 && rel(hi, shi) < 1e-13, "{runs} runs: [{lo}, {hi}] vs [{slo}, {shi}]");
    }
    let (lo, hi) = mean_chi2_band(40, 3, 0.95);
    assert_eq!(format!("[{lo:.3}, {hi:.3}]"), "[2.289, 3.805]", "the chapter's band");
}

#[test]
fn edge_values_and_bad_input() {
    assert_eq!(chi2_quantile(3.0, 0.0), 0.0);
    assert_eq!(chi2_quantile(3.0, 1.0), f64::INFINITY);
    assert_eq!(chi2_quantile(2.0, 1.0), f64::INFINITY);
    for (k, p) in
        [(0.0, 0.5), (-1.0, 0.5), (f64::NAN, 0.5), (f64::INFINITY, 0.5), (3.0, -0.1), (3.0, 1.5), (3.0, f64::NAN)]
    {
        assert!(chi2_quantile(k, p).is_nan(), "k = {k}, p = {p}");
    }
    // Monotone in p.
    let xs: Vec<f64> = (1..100).map(|i| chi2_quantile(5.0, i as f64 / 100.0)).collect();
    assert!(xs.windows(2).all(|w| w[0] < w[1]));
}
