//! The reads of a filter's state, written once for every JS class that holds a filter:
//! `EkfSlam` and the four labs (`filter_reads!` generates one `impl` block per class),
//! and the conversions behind them.
//!
//! Matrices leave as row-major `Float64Array` copies; the one zero-copy read is
//! `covarianceView`, Σ's packed storage.

use wasm_bindgen::prelude::*;

use ekf_slam::EkfSlam;
use ekf_slam_wasm_shared::convert::{error, row_major, slam_error};

/// Σ in ordinary coordinates (the core converts an invariant filter's storage),
/// row-major; symmetric, so nalgebra's column-major storage is the same sequence.
pub fn covariance_dense(f: &EkfSlam) -> Vec<f64> {
    f.covariance().as_slice().to_vec()
}

/// Σxx, 3 × 3 row-major.
pub fn pose_covariance(f: &EkfSlam) -> Vec<f64> {
    row_major(&f.pose_covariance())
}

/// m_j = (x, y) of landmark slot j; a JS `Error` when j is out of range.
pub fn landmark_mean(f: &EkfSlam, j: u32) -> Result<Vec<f64>, JsError> {
    let m = f.landmark_mean(j as usize).map_err(slam_error)?;
    Ok(vec![m[0], m[1]])
}

/// Σ_jj, 2 × 2 row-major; a JS `Error` when j is out of range.
pub fn landmark_covariance(f: &EkfSlam, j: u32) -> Result<Vec<f64>, JsError> {
    Ok(row_major(&f.landmark_covariance(j as usize).map_err(slam_error)?))
}

/// Σ_xj, 3 × 2 row-major; a JS `Error` when j is out of range.
pub fn cross_covariance(f: &EkfSlam, j: u32) -> Result<Vec<f64>, JsError> {
    Ok(row_major(&f.pose_landmark_covariance(j as usize).map_err(slam_error)?))
}

/// The correlation matrix, dim × dim row-major (symmetric, so nalgebra's column-major
/// storage is also row-major).
pub fn correlation(f: &EkfSlam) -> Vec<f64> {
    f.correlation().as_slice().to_vec()
}

/// A pose (x, y, θ) from a JS array; a JS `Error` naming `what` unless it has 3 entries.
pub fn pose3(p: &[f64], what: &str) -> Result<nalgebra::Vector3<f64>, JsError> {
    if p.len() != 3 {
        return Err(error(format!("{what} must have 3 entries (x, y, θ), got {}", p.len())));
    }
    Ok(nalgebra::Vector3::new(p[0], p[1], p[2]))
}

/// [`EkfSlam::check_covariance`] as JS's `CovarianceCheck`: `{ ok: true, tolerance }` or
/// `{ ok: false, tolerance, kind, row, message }`.
pub fn covariance_check(f: &EkfSlam) -> wasm_bindgen::JsValue {
    ekf_slam_wasm_shared::convert::to_js(&ekf_slam_wasm_shared::shapes::CovarianceCheckJs::from(f.check_covariance()))
}

/// [`ekf_slam::labs::state_hash`] as 16 hex digits (a u64 does not fit a JS number).
pub fn hash_hex(f: &EkfSlam) -> String {
    format!("{:016x}", ekf_slam::labs::state_hash(f))
}

/// One `#[wasm_bindgen] impl` block of the filter reads for a class `$ty` (JS name
/// `$js`) whose inherent `fn filter(&self) -> &EkfSlam` names the filter read; `$what`
/// names that filter in the docs. The caller's scope must import
/// `wasm_bindgen::prelude::*` (the attribute macro reads its inner `#[wasm_bindgen]`
/// attributes by name).
macro_rules! filter_reads {
    ($ty:ident, $js:ident, $what:literal) => {
        #[wasm_bindgen(js_class = $js)]
        impl $ty {
            #[doc = concat!("μ = [x, y, θ, m₁ₓ, m₁ᵧ, …] of ", $what, ", length `dim` (a copy).")]
            pub fn mean(&self) -> Vec<f64> {
                self.filter().mean().to_vec()
            }

            #[doc = concat!("The pose (x, y, θ) of ", $what, ", length 3.")]
            pub fn pose(&self) -> Vec<f64> {
                self.filter().mean()[..3].to_vec()
            }

            #[doc = concat!("Σ of ", $what, ", dim × dim, row-major: entry (i, j) at `i * dim + j`")]
            /// (a copy, dim² numbers), in ordinary coordinates whatever the linearization.
            pub fn covariance(&self) -> Vec<f64> {
                $crate::reads::covariance_dense(self.filter())
            }

            #[doc = concat!("Σ's storage in ", $what, ", zero-copy: the packed lower triangle, row by")]
            /// row, entry (i, j), i ≥ j, at `i * (i + 1) / 2 + j` (length dim(dim+1)/2). It
            /// holds Σ in the filter's own error coordinates: ordinary ones, except with
            /// linearization 'rightInvariant', where it is the invariant error's covariance
            /// (use `covariance()`).
            ///
            /// The view aliases wasm memory. It is valid only until the next call that can
            /// allocate (any `observe` or `step`, `importState`, a new object, …): when wasm
            /// memory grows its buffer is detached and the view reads as length 0, and a
            /// birth may move Σ. Re-acquire it every frame; never keep it across calls.
            #[wasm_bindgen(js_name = covarianceView)]
            pub fn covariance_view(&self) -> js_sys::Float64Array {
                // SAFETY: the view borrows Σ's buffer; the documented contract (re-acquire
                // after every call that can allocate) is the lifetime JS must respect, as
                // with any view of wasm memory.
                unsafe { js_sys::Float64Array::view(self.filter().packed_covariance()) }
            }

            #[doc = concat!("Σxx of ", $what, ", 3 × 3 row-major.")]
            #[wasm_bindgen(js_name = poseCovariance)]
            pub fn pose_covariance(&self) -> Vec<f64> {
                $crate::reads::pose_covariance(self.filter())
            }

            /// m_j = (x, y) of landmark slot j (0 ≤ j < landmarkCount). Throws when j is out
            /// of range.
            #[wasm_bindgen(js_name = landmarkMean)]
            pub fn landmark_mean(&self, j: u32) -> Result<Vec<f64>, JsError> {
                $crate::reads::landmark_mean(self.filter(), j)
            }

            /// Σ_jj, 2 × 2 row-major. Throws when j is out of range.
            #[wasm_bindgen(js_name = landmarkCovariance)]
            pub fn landmark_covariance(&self, j: u32) -> Result<Vec<f64>, JsError> {
                $crate::reads::landmark_covariance(self.filter(), j)
            }

            /// Σ_xj, the pose–landmark cross block, 3 × 2 row-major: entry (r, c) at
            /// `2r + c`, r over (x, y, θ), c over (mₓ, mᵧ). Throws when j is out of range.
            #[wasm_bindgen(js_name = crossCovariance)]
            pub fn cross_covariance(&self, j: u32) -> Result<Vec<f64>, JsError> {
                $crate::reads::cross_covariance(self.filter(), j)
            }

            /// The correlation matrix ρ_ab = Σ_ab / √(Σ_aa Σ_bb), dim × dim row-major (0
            /// where a variance is 0).
            pub fn correlation(&self) -> Vec<f64> {
                $crate::reads::correlation(self.filter())
            }

            /// Landmark ids by slot, length landmarkCount.
            #[wasm_bindgen(js_name = landmarkIds)]
            pub fn landmark_ids(&self) -> Vec<u32> {
                self.filter().landmark_ids()
            }

            /// The slot of the landmark with this id, or undefined.
            #[wasm_bindgen(js_name = indexOf)]
            pub fn index_of(&self, id: u32) -> Option<u32> {
                self.filter().index_of(id).map(|j| j as u32)
            }

            /// Landmark slot j's existence log-odds. Throws when j is out of range.
            pub fn existence(&self, j: u32) -> Result<f64, JsError> {
                self.filter().existence(j as usize).map_err(::ekf_slam_wasm_shared::convert::slam_error)
            }

            #[doc = concat!("The provisional list of ", $what, ".")]
            pub fn candidates(&self) -> ::ekf_slam_wasm_shared::types::CandidateArray {
                ::ekf_slam_wasm_shared::convert::to_js(self.filter().candidates()).into()
            }

            /// The pose NEES ε = eᵀ Σxx⁻¹ e against a true pose [x, y, θ] (heading error
            /// wrapped). Throws unless `truePose` has 3 finite entries, or when Σxx is not
            /// positive definite.
            pub fn nees(&self, #[wasm_bindgen(js_name = truePose)] true_pose: &[f64]) -> Result<f64, JsError> {
                let p = $crate::reads::pose3(true_pose, "truePose")?;
                self.filter().nees(&p).map_err(::ekf_slam_wasm_shared::convert::slam_error)
            }

            /// The innovation of a hypothetical observation (r, φ) of landmark slot j in
            /// the current state, bit for bit what `observe` would compute for that one
            /// feature now: ν = z − ẑ (bearing wrapped), S = HΣHᵀ + Q (2 × 2 row-major,
            /// with H where the configured linearization evaluates it) and nis = νᵀS⁻¹ν,
            /// the Mahalanobis distance the gates compare. Reads only. Throws when j is out
            /// of range, r or φ is not finite, or S is not positive definite (also when
            /// the landmark sits on the robot).
            pub fn innovation(
                &self,
                j: u32,
                r: f64,
                phi: f64,
            ) -> Result<::ekf_slam_wasm_shared::types::InnovationObject, JsError> {
                let z = nalgebra::Vector2::new(r, phi);
                let i =
                    self.filter().innovation(j as usize, &z).map_err(::ekf_slam_wasm_shared::convert::slam_error)?;
                Ok(::ekf_slam_wasm_shared::convert::to_js(&i).into())
            }

            /// 3 + 2N.
            #[wasm_bindgen(getter)]
            pub fn dim(&self) -> u32 {
                self.filter().dim() as u32
            }

            /// N, the number of landmarks in the map.
            #[wasm_bindgen(getter, js_name = landmarkCount)]
            pub fn landmark_count(&self) -> u32 {
                self.filter().landmark_count() as u32
            }

            /// Logical entries of the dim×dim Σ written so far: dim² per observation update
            /// (exact as a JS number up to 2⁵³).
            #[wasm_bindgen(getter, js_name = entriesTouched)]
            pub fn entries_touched(&self) -> f64 {
                self.filter().entries_touched() as f64
            }

            /// Frames observed so far.
            #[wasm_bindgen(getter)]
            pub fn frame(&self) -> f64 {
                self.filter().frame() as f64
            }

            /// γ_gate, the χ²(2) quantile of the filter's `gateProbability`.
            #[wasm_bindgen(getter)]
            pub fn gate(&self) -> f64 {
                self.filter().gate()
            }

            /// χ²_new, the χ²(2) quantile of the filter's `newProbability`.
            #[wasm_bindgen(getter, js_name = newThreshold)]
            pub fn new_threshold(&self) -> f64 {
                self.filter().new_threshold()
            }

            #[doc = concat!("Checks the covariance invariant on Σ of ", $what, " as stored: every entry")]
            /// finite, every variance ≥ 0, a row without variance zero, and the correlation
            /// matrix R = D^(-1/2) Σ D^(-1/2) with λ_min(R) ≥ −tolerance (1e-9), by a Cholesky
            /// factorization of R + tolerance·I. Every call that succeeds leaves a Σ that
            /// passes. Reads only; costs n³/6 operations (n = dim: 0.1 s at N = 500, seconds
            /// at N = 2000). Returns `{ ok: true, tolerance }` or `{ ok: false, tolerance, kind,
            /// row, message }` naming the first failing row.
            #[wasm_bindgen(js_name = checkCovariance)]
            pub fn check_covariance(&self) -> ::ekf_slam_wasm_shared::types::CovarianceCheckObject {
                $crate::reads::covariance_check(self.filter()).into()
            }

            /// FNV-1a over the bits of μ and packed Σ, as 16 hex digits: two filters hash
            /// equal only if their states are bit-identical, on any platform.
            #[wasm_bindgen(js_name = stateHash)]
            pub fn state_hash(&self) -> String {
                $crate::reads::hash_hex(self.filter())
            }
        }
    };
}

pub(crate) use filter_reads;
