//! The reads: μ and its pose and landmark parts, Σ and its blocks (in ordinary
//! coordinates whatever the linearization), correlations, ids, existence, the
//! provisional list, the work counter and the pose NEES (D6).

use nalgebra::{DMatrix, Matrix2, Matrix3, Matrix3x2, Vector2, Vector3};
use serde::Serialize;

use super::error::finite;
use super::{consistency, landmark_index, Candidate, Config, EkfSlam, Linearization, Result, SlamError};

/// The innovation of a hypothetical observation z of one landmark, exactly as the
/// update would compute it (see [`EkfSlam::innovation`]). Serde form: `{ nu: [2], s: [4
/// row-major], nis }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
pub struct Innovation {
    /// ν = z − ẑ, the bearing wrapped to (−π, π].
    #[serde(with = "super::serde_form::row_major")]
    #[cfg_attr(feature = "typescript", ts(type = "[number, number]"))]
    pub nu: Vector2<f64>,
    /// S = H Σ Hᵀ + Q (2×2, symmetrized), with H where the configured linearization
    /// evaluates it and Σ in the filter's own error coordinates (Cov(ζ) for
    /// [`Linearization::RightInvariant`]).
    #[serde(with = "super::serde_form::row_major")]
    #[cfg_attr(feature = "typescript", ts(type = "[number, number, number, number]"))]
    pub s: Matrix2<f64>,
    /// π = νᵀ S⁻¹ ν, the Mahalanobis distance the gates compare, solved by the Cholesky
    /// factor of S that the update uses.
    pub nis: f64,
}

impl EkfSlam {
    /// The configuration the filter was built with.
    pub fn config(&self) -> &Config {
        &self.config
    }
    /// γ_gate, the χ²(2) association gate ([`Config::gate`]).
    pub fn gate(&self) -> f64 {
        self.gate
    }
    /// χ²_new, the new-landmark threshold ([`Config::new_threshold`]).
    pub fn new_threshold(&self) -> f64 {
        self.new_threshold
    }
    /// dim μ = 3 + 2N.
    pub fn dim(&self) -> usize {
        self.mu.len()
    }
    /// N.
    pub fn landmark_count(&self) -> usize {
        self.landmarks.len()
    }
    /// μ = [x y θ | m1x m1y | …].
    pub fn mean(&self) -> &[f64] {
        &self.mu
    }
    /// μx = (x, y, θ).
    pub fn pose(&self) -> Vector3<f64> {
        Vector3::new(self.mu[0], self.mu[1], self.mu[2])
    }
    /// Σ as a dense, exactly symmetric matrix (allocates dim²), in ordinary
    /// coordinates whatever the linearization.
    pub fn covariance(&self) -> DMatrix<f64> {
        match self.config.linearization {
            Linearization::RightInvariant => {
                let n = self.dim();
                let mut m = DMatrix::zeros(n, n);
                for i in 0..n {
                    for j in 0..=i {
                        let v = self.standard_entry(i, j);
                        m[(i, j)] = v;
                        m[(j, i)] = v;
                    }
                }
                m
            }
            _ => self.sigma.to_dense(),
        }
    }
    /// Σ's storage: the packed lower triangle (see [`PackedSymmetric`](super::PackedSymmetric)), in the
    /// filter's own error coordinates — ordinary ones except for
    /// [`Linearization::RightInvariant`], whose storage holds Cov(ζ).
    pub fn packed_covariance(&self) -> &[f64] {
        self.sigma.as_packed()
    }
    /// The θ column of T(x̂) (see [`linearization`]): t = (J p̂, 0, J l̂₁, …).
    #[inline]
    fn t_entry(&self, i: usize) -> f64 {
        match i {
            2 => 0.0,
            _ if (i == 0) || (i >= 3 && (i - 3) % 2 == 0) => -self.mu[i + 1],
            _ => self.mu[i - 1],
        }
    }
    /// Σ[i][j] in ordinary coordinates: T Σ_ζ Tᵀ for the invariant filter.
    #[inline]
    pub(super) fn standard_entry(&self, i: usize, j: usize) -> f64 {
        let raw = self.sigma.get(i, j);
        match self.config.linearization {
            Linearization::RightInvariant => {
                let (ti, tj) = (self.t_entry(i), self.t_entry(j));
                raw + ti * self.sigma.get(2, j) + self.sigma.get(i, 2) * tj + self.sigma.get(2, 2) * ti * tj
            }
            _ => raw,
        }
    }
    /// Σxx as stored (the filter's own coordinates).
    pub(super) fn pose_block(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.sigma.get(i, j))
    }
    /// Bytes reserved for Σ.
    pub fn covariance_capacity_bytes(&self) -> usize {
        self.sigma.capacity_bytes()
    }
    /// `Σ[i][j]` in ordinary coordinates; `None` unless i, j < dim.
    pub fn covariance_entry(&self, i: usize, j: usize) -> Option<f64> {
        (i < self.dim() && j < self.dim()).then(|| self.standard_entry(i, j))
    }
    /// Σxx.
    pub fn pose_covariance(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.standard_entry(i, j))
    }
    pub(super) fn check_index(&self, j: usize) -> Result<()> {
        if j < self.landmarks.len() {
            Ok(())
        } else {
            Err(SlamError::LandmarkIndexOutOfRange { index: j, count: self.landmarks.len() })
        }
    }
    /// m_j, landmark j's position (j is a slot, 0 ≤ j < N, not an id: see [`index_of`](Self::index_of)).
    ///
    /// # Errors
    /// [`SlamError::LandmarkIndexOutOfRange`] if j ≥ N.
    pub fn landmark_mean(&self, j: usize) -> Result<Vector2<f64>> {
        self.check_index(j)?;
        let l = landmark_index(j);
        Ok(Vector2::new(self.mu[l], self.mu[l + 1]))
    }
    /// Σ_jj, landmark j's 2×2 block.
    ///
    /// # Errors
    /// [`SlamError::LandmarkIndexOutOfRange`] if j ≥ N.
    pub fn landmark_covariance(&self, j: usize) -> Result<Matrix2<f64>> {
        self.landmark_landmark_covariance(j, j)
    }
    /// Σ_xj, the 3×2 pose–landmark cross block.
    ///
    /// # Errors
    /// [`SlamError::LandmarkIndexOutOfRange`] if j ≥ N.
    pub fn pose_landmark_covariance(&self, j: usize) -> Result<Matrix3x2<f64>> {
        self.check_index(j)?;
        let l = landmark_index(j);
        Ok(Matrix3x2::from_fn(|r, c| self.standard_entry(r, l + c)))
    }
    /// Σ_jk, the 2×2 landmark–landmark cross block.
    ///
    /// # Errors
    /// [`SlamError::LandmarkIndexOutOfRange`] if j or k ≥ N.
    pub fn landmark_landmark_covariance(&self, j: usize, k: usize) -> Result<Matrix2<f64>> {
        self.check_index(j)?;
        self.check_index(k)?;
        let (a, b) = (landmark_index(j), landmark_index(k));
        Ok(Matrix2::from_fn(|r, c| self.standard_entry(a + r, b + c)))
    }
    /// ρ_ab = Σ_ab / √(Σ_aa Σ_bb); 0 where a variance is 0; `None` unless a, b < dim.
    pub fn correlation_coefficient(&self, a: usize, b: usize) -> Option<f64> {
        let s = self.covariance_entry(a, b)?;
        let d = (self.standard_entry(a, a) * self.standard_entry(b, b)).sqrt();
        Some(if d > 0.0 { s / d } else { 0.0 })
    }
    /// The correlation matrix of Σ (allocates dim²).
    pub fn correlation(&self) -> DMatrix<f64> {
        let mut m = self.covariance();
        let n = self.dim();
        let sd: Vec<f64> = (0..n).map(|i| m[(i, i)].sqrt()).collect();
        for i in 0..n {
            for j in 0..n {
                let d = sd[i] * sd[j];
                m[(i, j)] = if d > 0.0 { m[(i, j)] / d } else { 0.0 };
            }
        }
        m
    }
    /// Landmark ids by slot.
    pub fn landmark_ids(&self) -> Vec<u32> {
        self.landmarks.iter().map(|l| l.id).collect()
    }
    /// The slot j of the landmark with this id; `None` if no landmark has it.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.landmarks.iter().position(|l| l.id == id)
    }
    /// Landmark j's existence log-odds o_j.
    ///
    /// # Errors
    /// [`SlamError::LandmarkIndexOutOfRange`] if j ≥ N.
    pub fn existence(&self, j: usize) -> Result<f64> {
        self.check_index(j)?;
        Ok(self.landmarks[j].existence)
    }
    /// Landmark j's first estimate (its mean at birth).
    ///
    /// # Errors
    /// [`SlamError::LandmarkIndexOutOfRange`] if j ≥ N.
    pub fn first_estimate(&self, j: usize) -> Result<Vector2<f64>> {
        self.check_index(j)?;
        Ok(self.landmarks[j].first_estimate)
    }
    /// The provisional list.
    pub fn candidates(&self) -> &[Candidate] {
        &self.candidates
    }
    /// Frames observed so far.
    pub fn frame(&self) -> u64 {
        self.frame
    }
    /// Logical entries of the n×n Σ written so far: (3+2N)² per observation update,
    /// 9 + 12N per prediction, 4n + 4 per birth. With packed storage one store of an
    /// off-diagonal entry writes two logical entries, Σ_ij and Σ_ji.
    pub fn entries_touched(&self) -> u64 {
        self.entries_touched
    }
    /// The innovation of a hypothetical observation z = (r, φ) of landmark j (a slot) in
    /// the current state: ν, S and π = νᵀS⁻¹ν, bit for bit what [`observe`](Self::observe)
    /// would compute for this one feature now (the `nis` of its [`Event::Matched`](super::Event::Matched)).
    /// Evaluating a gate or an outlier test with it needs no copy of the model.
    ///
    /// Errors (the filter is only read): [`SlamError::LandmarkIndexOutOfRange`] if j ≥ N;
    /// [`SlamError::NonFinite`] for a non-finite range or bearing;
    /// [`SlamError::NotPositiveDefinite`] if S is not positive definite, the landmark sits
    /// on the robot (its bearing is undefined) or a finite but absurd z makes π overflow —
    /// the cases in which `observe` refuses the frame. The range need not be positive
    /// here; `observe` requires it.
    pub fn innovation(&self, j: usize, z: &Vector2<f64>) -> Result<Innovation> {
        self.check_index(j)?;
        finite("range", z[0])?;
        finite("bearing", z[1])?;
        let lin = self.linearize(j, z).ok_or(SlamError::NotPositiveDefinite {
            what: "the innovation covariance S (or the landmark sits on the robot)",
        })?;
        Ok(Innovation { nu: lin.nu, s: lin.s, nis: lin.nis })
    }

    /// The pose NEES ε = eᵀ Σxx⁻¹ e against a true pose, e's heading wrapped.
    ///
    /// # Errors
    /// [`SlamError::NonFinite`] for a non-finite `true_pose`,
    /// [`SlamError::NotPositiveDefinite`] if Σxx is not. The filter is only read.
    pub fn nees(&self, true_pose: &Vector3<f64>) -> Result<f64> {
        for v in true_pose.iter() {
            finite("true pose", *v)?;
        }
        consistency::pose_nees(&self.pose(), &self.pose_covariance(), true_pose)
            .ok_or(SlamError::NotPositiveDefinite { what: "Σxx" })
    }
}
