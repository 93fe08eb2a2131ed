//! Consistency instruments (D6): NEES, NIS and χ² acceptance bands.

use nalgebra::{Matrix3, Vector3};

use super::config::chi2_quantile;
use crate::math::wrap_angle;

/// ε = eᵀ Σxx⁻¹ e with e = truth − estimate, heading wrapped; `None` if Σxx is not
/// positive definite.
pub fn pose_nees(estimate: &Vector3<f64>, sigma_xx: &Matrix3<f64>, truth: &Vector3<f64>) -> Option<f64> {
    let mut e = truth - estimate;
    e[2] = wrap_angle(e[2]);
    let chol = nalgebra::Cholesky::new(*sigma_xx)?;
    Some(e.dot(&chol.solve(&e)))
}

/// The two-sided acceptance band, at probability `p`, for the mean of `runs`
/// independent χ²(`dof`) variables: the sum is χ²(runs·dof), so the band is
/// [χ²⁻¹((1−p)/2), χ²⁻¹((1+p)/2)] / runs. `runs = 40`, `dof = 3`, `p = 0.95` gives
/// [2.289, 3.805].
pub fn mean_chi2_band(runs: usize, dof: usize, p: f64) -> (f64, f64) {
    let k = (runs * dof) as f64;
    let m = runs as f64;
    (chi2_quantile(k, 0.5 * (1.0 - p)) / m, chi2_quantile(k, 0.5 * (1.0 + p)) / m)
}

/// The fraction of `values` inside `[lo, hi]`.
pub fn inside_fraction(values: &[f64], band: (f64, f64)) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.iter().filter(|&&v| v >= band.0 && v <= band.1).count() as f64 / values.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forty_runs_of_three_dof_give_the_chapter_band() {
        let (lo, hi) = mean_chi2_band(40, 3, 0.95);
        assert!((lo - 2.289).abs() < 5e-4, "{lo}");
        assert!((hi - 3.805).abs() < 5e-4, "{hi}");
        let (lo1, hi1) = mean_chi2_band(1, 3, 0.95);
        assert!((lo1 - 0.2158).abs() < 1e-3 && (hi1 - 9.348).abs() < 1e-3, "{lo1} {hi1}");
    }

    #[test]
    fn nees_of_a_unit_error_along_a_principal_axis() {
        let s = Matrix3::from_diagonal(&Vector3::new(0.04, 0.01, 0.0004));
        let e = pose_nees(&Vector3::zeros(), &s, &Vector3::new(0.2, 0.0, 0.0)).unwrap();
        assert!((e - 1.0).abs() < 1e-12);
        // Heading error wraps: 2π − 0.02 is an error of −0.02.
        let e = pose_nees(
            &Vector3::new(0.0, 0.0, 3.13),
            &s,
            &Vector3::new(0.0, 0.0, 3.13 + 0.02 - 2.0 * core::f64::consts::PI),
        )
        .unwrap();
        assert!((e - 1.0).abs() < 1e-6, "{e}");
        assert!(pose_nees(&Vector3::zeros(), &Matrix3::zeros(), &Vector3::zeros()).is_none());
    }
}
