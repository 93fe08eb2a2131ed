//! The EKF-SLAM filter: state layout, prediction (D1), birth and retirement (D2),
//! correction (D3), association (D5) and consistency tools (D6).
//!
//! See the crate docs for the notation and the memory layout.

mod config;
pub mod consistency;
mod covariance;
mod error;
pub mod linearization;
pub mod models;
mod state;

use nalgebra::{Cholesky, DMatrix, Matrix2, Matrix2x3, Matrix2x5, Matrix3, Matrix3x2, Vector2, Vector3, U2};

pub use config::{chi2_quantile, AssociationConfig, Config, Linearization, NoiseConfig, SensorConfig, UpdateMode};
pub use covariance::{packed_len, row_offset, PackedSymmetric};
pub use error::{Result, SlamError};
pub use state::{FilterState, LandmarkState};

use crate::math::{ln, wrap_angle};
use error::finite;
use models::{expected_measurement, innovation, inverse_measurement, ExpectedMeasurement};

/// Index of landmark j's x coordinate in μ and Σ: `3 + 2j`.
#[inline(always)]
pub const fn landmark_index(j: usize) -> usize {
    3 + 2 * j
}

/// One detected feature: range and bearing in the robot frame, and — for known
/// correspondences — the landmark's external id.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feature {
    pub range: f64,
    pub bearing: f64,
    /// `Some(id)`: a known correspondence (update that landmark, or give birth to it the
    /// first time it is seen). `None`: the filter associates.
    pub id: Option<u32>,
}

impl Feature {
    pub fn known(range: f64, bearing: f64, id: u32) -> Self {
        Feature { range, bearing, id: Some(id) }
    }
    pub fn bare(range: f64, bearing: f64) -> Self {
        Feature { range, bearing, id: None }
    }
    fn z(&self) -> Vector2<f64> {
        Vector2::new(self.range, self.bearing)
    }
}

/// What became of one feature, or of one landmark at the end of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event {
    /// The feature updated landmark `landmark` (an id); `nis` is νᵀS⁻¹ν.
    Matched { landmark: u32, nis: f64 },
    /// The feature created landmark `landmark`.
    Born { landmark: u32 },
    /// The feature went to (or re-sighted) provisional candidate `candidate`.
    Candidate { candidate: u32 },
    /// The feature fell between γ_gate and χ²_new and was discarded; `nis` is its
    /// smallest Mahalanobis distance to the map.
    Rejected { nis: f64 },
    /// Landmark `landmark`'s existence log-odds sank below the floor; it was deleted.
    Retired { landmark: u32 },
    /// The feature gated to nothing and would have created a landmark, but the map
    /// already holds `max_landmarks`: it was discarded and the rest of the frame folded
    /// in as usual. (A provisional candidate it would have promoted stays on the list.)
    MapFull,
}

/// A provisional landmark: a point on the shadow map that no filter update touches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    pub id: u32,
    /// World position, fused from its sightings by their information.
    pub position: Vector2<f64>,
    pub covariance: Matrix2<f64>,
    pub sightings: u32,
    pub first_frame: u64,
    pub last_frame: u64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Landmark {
    id: u32,
    existence: f64,
    /// Born by association (its id was assigned by the filter). Only these are subject
    /// to existence bookkeeping: a caller that names a landmark asserts it exists.
    associated: bool,
    /// The estimate at birth, kept for first-estimate linearization.
    first_estimate: Vector2<f64>,
}

/// Reused buffers, so that an update allocates nothing once the map stops growing.
#[derive(Debug, Clone, Default)]
struct Scratch {
    p: Vec<f64>,
    k: Vec<f64>,
    /// The correction Kν, for the invariant filter's retraction.
    delta: Vec<f64>,
}

/// The linearized model of one observation of one landmark.
#[derive(Debug, Clone, Copy)]
struct Linearized {
    slot: usize,
    h: Matrix2x5<f64>,
    /// The 5×5 block of Σ over (pose, landmark).
    s: Matrix2<f64>,
    s_chol: Cholesky<f64, U2>,
    nu: Vector2<f64>,
    nis: f64,
}

/// The EKF-SLAM filter: μ = [x y θ | m1x m1y | …] and Σ (dimension 3 + 2N), with
/// landmark ids, a provisional list and existence log-odds.
#[derive(Debug, Clone)]
pub struct EkfSlam {
    config: Config,
    gate: f64,
    new_threshold: f64,
    mu: Vec<f64>,
    sigma: PackedSymmetric,
    landmarks: Vec<Landmark>,
    candidates: Vec<Candidate>,
    frame: u64,
    next_auto_id: u32,
    next_candidate_id: u32,
    entries_touched: u64,
    /// x̂ₖ|ₖ₋₁, the pose's first estimate at the current time (its last prediction).
    pose_first: Vector3<f64>,
    scratch: Scratch,
}

impl PartialEq for EkfSlam {
    /// Two filters are equal when their states are bit-identical (scratch excluded).
    fn eq(&self, other: &Self) -> bool {
        self.config == other.config
            && self.mu.iter().map(|v| v.to_bits()).eq(other.mu.iter().map(|v| v.to_bits()))
            && self.sigma.as_packed().iter().map(|v| v.to_bits()).eq(other
                .sigma
                .as_packed()
                .iter()
                .map(|v| v.to_bits()))
            && self.landmarks == other.landmarks
            && self.candidates == other.candidates
            && self.frame == other.frame
            && self.next_auto_id == other.next_auto_id
            && self.next_candidate_id == other.next_candidate_id
            && self.entries_touched == other.entries_touched
            && self.pose_first.map(f64::to_bits) == other.pose_first.map(f64::to_bits)
    }
}

impl EkfSlam {
    /// A filter at `config.initial_pose` with Σ = Σxx,0 and an empty map.
    pub fn new(config: Config) -> Result<Self> {
        config.validate()?;
        let mut sigma = PackedSymmetric::zeros(3);
        for i in 0..3 {
            for j in 0..=i {
                sigma.set(i, j, config.initial_covariance[(i, j)]);
            }
        }
        let mut mu = config.initial_pose.as_slice().to_vec();
        mu[2] = wrap_angle(mu[2]);
        let pose_first = Vector3::new(mu[0], mu[1], mu[2]);
        Ok(EkfSlam {
            gate: config.gate(),
            new_threshold: config.new_threshold(),
            config,
            mu,
            sigma,
            landmarks: Vec::new(),
            candidates: Vec::new(),
            frame: 0,
            next_auto_id: 0,
            next_candidate_id: 0,
            entries_touched: 0,
            pose_first,
            scratch: Scratch::default(),
        })
    }

    // ---------------------------------------------------------------- reads

    pub fn config(&self) -> &Config {
        &self.config
    }
    /// γ_gate.
    pub fn gate(&self) -> f64 {
        self.gate
    }
    /// χ²_new.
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
    /// Σ's storage: the packed lower triangle (see [`PackedSymmetric`]), in the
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
    fn standard_entry(&self, i: usize, j: usize) -> f64 {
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
    fn pose_block(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.sigma.get(i, j))
    }
    /// Bytes reserved for Σ.
    pub fn covariance_capacity_bytes(&self) -> usize {
        self.sigma.capacity_bytes()
    }
    /// `Σ[i][j]` for any i, j < dim.
    pub fn covariance_entry(&self, i: usize, j: usize) -> Option<f64> {
        (i < self.dim() && j < self.dim()).then(|| self.standard_entry(i, j))
    }
    /// Σxx.
    pub fn pose_covariance(&self) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| self.standard_entry(i, j))
    }
    fn check_index(&self, j: usize) -> Result<()> {
        if j < self.landmarks.len() {
            Ok(())
        } else {
            Err(SlamError::LandmarkIndexOutOfRange { index: j, count: self.landmarks.len() })
        }
    }
    /// m_j.
    pub fn landmark_mean(&self, j: usize) -> Result<Vector2<f64>> {
        self.check_index(j)?;
        let l = landmark_index(j);
        Ok(Vector2::new(self.mu[l], self.mu[l + 1]))
    }
    /// Σ_jj, landmark j's 2×2 block.
    pub fn landmark_covariance(&self, j: usize) -> Result<Matrix2<f64>> {
        self.landmark_landmark_covariance(j, j)
    }
    /// Σ_xj, the 3×2 pose–landmark cross block.
    pub fn pose_landmark_covariance(&self, j: usize) -> Result<Matrix3x2<f64>> {
        self.check_index(j)?;
        let l = landmark_index(j);
        Ok(Matrix3x2::from_fn(|r, c| self.standard_entry(r, l + c)))
    }
    /// Σ_jk, the 2×2 landmark–landmark cross block.
    pub fn landmark_landmark_covariance(&self, j: usize, k: usize) -> Result<Matrix2<f64>> {
        self.check_index(j)?;
        self.check_index(k)?;
        let (a, b) = (landmark_index(j), landmark_index(k));
        Ok(Matrix2::from_fn(|r, c| self.standard_entry(a + r, b + c)))
    }
    /// ρ_ab = Σ_ab / √(Σ_aa Σ_bb); 0 where a variance is 0.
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
    /// The slot j of the landmark with this id.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.landmarks.iter().position(|l| l.id == id)
    }
    /// Landmark j's existence log-odds o_j.
    pub fn existence(&self, j: usize) -> Result<f64> {
        self.check_index(j)?;
        Ok(self.landmarks[j].existence)
    }
    /// Landmark j's first estimate (its mean at birth).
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
    /// The pose NEES ε = eᵀ Σxx⁻¹ e against a true pose, e's heading wrapped.
    pub fn nees(&self, true_pose: &Vector3<f64>) -> Result<f64> {
        for v in true_pose.iter() {
            finite("true pose", *v)?;
        }
        consistency::pose_nees(&self.pose(), &self.pose_covariance(), true_pose)
            .ok_or(SlamError::NotPositiveDefinite { what: "Σxx" })
    }

    // ---------------------------------------------------------------- prediction (D1)

    /// Drives the pose along the exact arc of (v, ω) for dt.
    ///
    /// Writes only the pose rows and columns: Σxx ← Gx Σxx Gxᵀ + R_t and Σxm ← Gx Σxm.
    /// The map–map block is never read. O(N), no allocation.
    pub fn predict(&mut self, v: f64, omega: f64, dt: f64) -> Result<()> {
        finite("v", v)?;
        finite("omega", omega)?;
        finite("dt", dt)?;
        if !(dt > 0.0 && dt <= self.config.max_dt) {
            return Err(SlamError::InvalidTimeStep { dt, max_dt: self.config.max_dt });
        }
        let pose = self.pose();
        let next = models::motion(&pose, v, omega, dt);
        if next.iter().any(|x| !x.is_finite()) {
            return Err(SlamError::NonFinite { what: "predicted pose", value: f64::INFINITY });
        }
        let r = models::process_noise(&self.config.noise, pose[2], v, omega, dt);
        // A finite but absurd control (v·dt ≈ 1e200) keeps the pose finite and overflows
        // R_t; refuse it before anything is written rather than poison Σ with ∞/NaN.
        if let Some(&x) = r.iter().find(|x| !x.is_finite()) {
            return Err(SlamError::NonFinite { what: "the process noise R_t of this control", value: x });
        }
        if self.config.linearization == Linearization::RightInvariant {
            self.predict_invariant(&next, &r);
            return Ok(());
        }
        let g = match self.config.linearization {
            Linearization::FirstEstimates => linearization::fej_motion_jacobian(&self.pose_first, &next),
            _ => models::motion_jacobian(pose[2], v, omega, dt),
        };
        let sxx = g * self.pose_block() * g.transpose() + r;
        if let Some(&x) = sxx.iter().find(|x| !x.is_finite()) {
            return Err(SlamError::NonFinite { what: "the predicted pose covariance Σxx", value: x });
        }
        for i in 0..3 {
            for j in 0..=i {
                // Average the two triangles so Σxx stays exactly symmetric.
                self.sigma.set(i, j, 0.5 * (sxx[(i, j)] + sxx[(j, i)]));
            }
        }
        self.sigma.transform_pose_columns(&g);
        self.mu[..3].copy_from_slice(next.as_slice());
        self.pose_first = next;
        self.entries_touched += (9 + 12 * self.landmarks.len()) as u64;
        Ok(())
    }

    /// The invariant filter's prediction: the error Jacobian is the identity, and the
    /// process noise enters as A R_t Aᵀ with A = T(x̂')⁻¹'s pose columns — a rank-3
    /// update of all of Σ (Θ(N²), applied by the downdate kernel with negated gains).
    fn predict_invariant(&mut self, next: &Vector3<f64>, r: &Matrix3<f64>) {
        self.mu[..3].copy_from_slice(next.as_slice());
        self.pose_first = *next;
        let n = self.dim();
        linearization::invariant_noise_columns(&self.mu, &mut self.scratch.p);
        // Pad to an even number of components: the kernel applies them in pairs.
        self.scratch.p.resize(4 * n, 0.0);
        self.scratch.k.clear();
        self.scratch.k.resize(4 * n, 0.0);
        let (a, k) = (&self.scratch.p, &mut self.scratch.k);
        for i in 0..n {
            for c in 0..3 {
                // k_c = −(A R)[:, c], so Σ − Σ_c k_c a_cᵀ = Σ + A R Aᵀ.
                k[c * n + i] = -(a[i] * r[(0, c)] + a[n + i] * r[(1, c)] + a[2 * n + i] * r[(2, c)]);
            }
        }
        self.sigma.downdate(&self.scratch.k, &self.scratch.p, 4);
        self.entries_touched += (n * n) as u64;
    }

    /// The linearization seam for correction: ẑ at the estimate, h_t where the
    /// configured linearization says.
    fn measurement_model(&self, slot: usize) -> Option<ExpectedMeasurement> {
        let l = landmark_index(slot);
        let lm = Vector2::new(self.mu[l], self.mu[l + 1]);
        let mut em = expected_measurement(&self.pose(), &lm)?;
        match self.config.linearization {
            Linearization::Standard => {}
            Linearization::FirstEstimates => {
                let first = self.landmarks[slot].first_estimate;
                em.jacobian = expected_measurement(&self.pose_first, &first)?.jacobian;
            }
            Linearization::RightInvariant => {
                em.jacobian = linearization::invariant_measurement_jacobian(&self.pose(), &lm)?;
            }
        }
        Some(em)
    }

    /// μ ← μ ⊕ δ: addition, or for the invariant filter the group retraction exp(δ)·X̂.
    fn apply_correction(&mut self) {
        match self.config.linearization {
            Linearization::RightInvariant => linearization::invariant_retract(&mut self.mu, &self.scratch.delta),
            _ => {
                for (m, d) in self.mu.iter_mut().zip(&self.scratch.delta) {
                    *m += d;
                }
                self.mu[2] = wrap_angle(self.mu[2]);
            }
        }
    }

    // ---------------------------------------------------------------- correction (D3)

    /// Linearizes an observation z of landmark `slot` against the current state.
    fn linearize(&self, slot: usize, z: &Vector2<f64>) -> Option<Linearized> {
        let em = self.measurement_model(slot)?;
        let h = em.jacobian;
        let idx = self.block_indices(slot);
        let block = nalgebra::Matrix5::from_fn(|r, c| self.sigma.get(idx[r], idx[c]));
        let s = h * block * h.transpose() + self.config.noise.measurement_covariance();
        let s = 0.5 * (s + s.transpose());
        let s_chol = Cholesky::new(s)?;
        let nu = innovation(z, &em.z_hat);
        let nis = nu.dot(&s_chol.solve(&nu));
        nis.is_finite().then_some(Linearized { slot, h, s, s_chol, nu, nis })
    }

    fn block_indices(&self, slot: usize) -> [usize; 5] {
        let l = landmark_index(slot);
        [0, 1, 2, l, l + 1]
    }

    /// Fills scratch.p (component-major, `components` columns) with ΣHᵀ for a set of
    /// linearized observations, gathering the five columns of Σ each one reads.
    fn fill_sigma_ht(&mut self, obs: &[Linearized]) {
        let n = self.dim();
        let comps = 2 * obs.len();
        self.scratch.p.clear();
        self.scratch.p.resize(comps * n, 0.0);
        let p = &mut self.scratch.p;
        for (m, o) in obs.iter().enumerate() {
            let l = landmark_index(o.slot);
            let (h0, h1) = (o.h.row(0), o.h.row(1));
            for i in 0..n {
                let cols = [
                    self.sigma.get(i, 0),
                    self.sigma.get(i, 1),
                    self.sigma.get(i, 2),
                    self.sigma.get(i, l),
                    self.sigma.get(i, l + 1),
                ];
                let mut a = 0.0;
                let mut b = 0.0;
                for c in 0..5 {
                    a += cols[c] * h0[c];
                    b += cols[c] * h1[c];
                }
                p[(2 * m) * n + i] = a;
                p[(2 * m + 1) * n + i] = b;
            }
        }
    }

    /// Folds one linearized observation into μ and Σ: K = ΣHᵀS⁻¹, μ ← μ + Kν,
    /// Σ ← Σ − K(ΣHᵀ)ᵀ over the lower triangle, in place.
    fn apply_update(&mut self, lin: &Linearized) {
        self.fill_sigma_ht(core::slice::from_ref(lin));
        let n = self.dim();
        let s_inv = lin.s_chol.inverse();
        self.scratch.k.clear();
        self.scratch.k.resize(2 * n, 0.0);
        let (p, k) = (&self.scratch.p, &mut self.scratch.k);
        for i in 0..n {
            let (a, b) = (p[i], p[n + i]);
            k[i] = a * s_inv[(0, 0)] + b * s_inv[(1, 0)];
            k[n + i] = a * s_inv[(0, 1)] + b * s_inv[(1, 1)];
        }
        self.scratch.delta.clear();
        self.scratch.delta.extend((0..n).map(|i| k[i] * lin.nu[0] + k[n + i] * lin.nu[1]));
        self.apply_correction();
        self.sigma.downdate(&self.scratch.k, &self.scratch.p, 2);
        self.entries_touched += (n * n) as u64;
    }

    /// Folds several observations into μ and Σ in one stacked update: 2k×2k S, one
    /// pass over Σ. Every `Linearized` was taken at the same (current) state; their
    /// innovations are stacked unchanged.
    fn apply_joint_update(&mut self, obs: &[Linearized]) -> bool {
        if obs.is_empty() {
            return true;
        }
        if obs.len() == 1 {
            self.apply_update(&obs[0]);
            return true;
        }
        self.fill_sigma_ht(obs);
        let n = self.dim();
        let m = 2 * obs.len();
        // S_ab = H_a Σ H_bᵀ + δ_ab Q: H_a's five columns of ΣH_bᵀ.
        let q = self.config.noise.measurement_covariance();
        let mut s = DMatrix::<f64>::zeros(m, m);
        for (a, oa) in obs.iter().enumerate() {
            let idx = self.block_indices(oa.slot);
            for b in 0..m {
                for r in 0..2 {
                    let mut acc = 0.0;
                    for c in 0..5 {
                        acc += oa.h[(r, c)] * self.scratch.p[b * n + idx[c]];
                    }
                    s[(2 * a + r, b)] = acc;
                }
            }
            for r in 0..2 {
                for c in 0..2 {
                    s[(2 * a + r, 2 * a + c)] += q[(r, c)];
                }
            }
        }
        let s = 0.5 * (&s + s.transpose());
        let Some(chol) = Cholesky::new(s) else { return false };
        let s_inv = chol.inverse();
        let nu: Vec<f64> = obs.iter().flat_map(|o| [o.nu[0], o.nu[1]]).collect();
        self.scratch.k.clear();
        self.scratch.k.resize(m * n, 0.0);
        let (p, k) = (&self.scratch.p, &mut self.scratch.k);
        for i in 0..n {
            for c in 0..m {
                let mut acc = 0.0;
                for d in 0..m {
                    acc += p[d * n + i] * s_inv[(d, c)];
                }
                k[c * n + i] = acc;
            }
        }
        self.scratch.delta.clear();
        self.scratch.delta.extend((0..n).map(|i| (0..m).map(|c| k[c * n + i] * nu[c]).sum::<f64>()));
        self.apply_correction();
        self.sigma.downdate(&self.scratch.k, &self.scratch.p, m);
        self.entries_touched += (n * n) as u64;
        true
    }

    /// Test and benchmark hook, not part of the API: folds the known-landmark features
    /// of one frame in one after another as *linear* Kalman updates whose Jacobians all
    /// stay where the frame began: H_i fixed at the prior μ₀, innovation
    /// ν_i − H_i(μ − μ₀). In exact arithmetic that is the joint update of
    /// [`UpdateMode::Joint`], so comparing the two checks the stacked S, K and downdate.
    /// Only for the additive corrections (not the right-invariant retraction); nothing of
    /// `observe` besides the updates happens (no births, existence or frame count).
    #[doc(hidden)]
    pub fn fold_at_fixed_linearization(&mut self, features: &[Feature]) -> Result<()> {
        if self.config.linearization == Linearization::RightInvariant {
            return Err(SlamError::InvalidConfig {
                field: "linearization",
                reason: "the fixed-linearization fold is defined for additive corrections only".into(),
            });
        }
        let mut lins = Vec::with_capacity(features.len());
        for f in features {
            finite("range", f.range)?;
            finite("bearing", f.bearing)?;
            let id = f.id.ok_or(SlamError::UnknownLandmark { id: u32::MAX })?;
            let slot = self.index_of(id).ok_or(SlamError::UnknownLandmark { id })?;
            lins.push(self.linearize(slot, &f.z()).ok_or(SlamError::NotPositiveDefinite { what: "S" })?);
        }
        // Work on a copy so that an S that stops being positive definite halfway leaves
        // `self` untouched.
        let mut work = self.clone();
        let q = self.config.noise.measurement_covariance();
        for lin in &lins {
            let idx = self.block_indices(lin.slot);
            let mut d = nalgebra::Vector5::from_fn(|r, _| work.mu[idx[r]] - self.mu[idx[r]]);
            d[2] = wrap_angle(d[2]);
            let block = nalgebra::Matrix5::from_fn(|r, c| work.sigma.get(idx[r], idx[c]));
            let s = lin.h * block * lin.h.transpose() + q;
            let s = 0.5 * (s + s.transpose());
            let s_chol = Cholesky::new(s).ok_or(SlamError::NotPositiveDefinite { what: "S" })?;
            let nu = lin.nu - lin.h * d;
            let nis = nu.dot(&s_chol.solve(&nu));
            work.apply_update(&Linearized { slot: lin.slot, h: lin.h, s, s_chol, nu, nis });
        }
        *self = work;
        Ok(())
    }

    // ---------------------------------------------------------------- birth (D2) and retirement

    /// Creates a landmark from a feature by inverting the measurement at the current
    /// pose: Σjj = Gx Σxx Gxᵀ + Gz Q Gzᵀ, Σj• = Gx Σx•. Appends two rows to Σ.
    fn birth(&mut self, id: u32, z: &Vector2<f64>, associated: bool) -> Event {
        let n = self.dim();
        let inv = inverse_measurement(&self.pose(), z[0], z[1]);
        // In invariant coordinates the newborn's error is ζ_p + G_z δz: Gx = (I₂, 0).
        let gx: Matrix2x3<f64> = match self.config.linearization {
            Linearization::RightInvariant => linearization::invariant_birth_pose_jacobian(),
            _ => inv.g_x,
        };
        let sjj = gx * self.pose_block() * gx.transpose()
            + inv.g_z * self.config.noise.measurement_covariance() * inv.g_z.transpose();
        // Σj• = Gx Σx•, computed into scratch before the buffer grows.
        self.scratch.p.clear();
        self.scratch.p.resize(2 * n, 0.0);
        for j in 0..n {
            let col = Vector3::new(self.sigma.get(0, j), self.sigma.get(1, j), self.sigma.get(2, j));
            let c = gx * col;
            self.scratch.p[j] = c[0];
            self.scratch.p[n + j] = c[1];
        }
        let off = 0.5 * (sjj[(0, 1)] + sjj[(1, 0)]);
        // Geometric growth capped at the largest Σ max_landmarks allows. A failed
        // reservation (out of memory) is left to push_row, which then grows by itself.
        let _ = self.sigma.try_reserve_rows_capped(2, landmark_index(self.config.max_landmarks));
        let row0 = self.scratch.p[..n].iter().copied().chain([sjj[(0, 0)]]);
        self.sigma.push_row(row0);
        let row1 = self.scratch.p[n..2 * n].iter().copied().chain([off, sjj[(1, 1)]]);
        self.sigma.push_row(row1);
        self.mu.extend_from_slice(inv.landmark.as_slice());
        self.landmarks.push(Landmark {
            id,
            existence: self.config.association.existence_initial,
            associated,
            first_estimate: inv.landmark,
        });
        self.next_auto_id = self.next_auto_id.max(id.saturating_add(1));
        self.entries_touched += (4 * n + 4) as u64;
        Event::Born { landmark: id }
    }

    /// Deletes landmark `slot`: its two entries of μ and its two rows and columns of Σ.
    /// Later landmarks move down one slot; ids are unchanged.
    fn retire_slot(&mut self, slot: usize) -> u32 {
        let l = landmark_index(slot);
        self.sigma.remove_pair(l);
        self.mu.drain(l..l + 2);
        let id = self.landmarks.remove(slot).id;
        let n = self.dim();
        self.entries_touched += (n * n - l * l) as u64;
        id
    }

    /// Deletes the landmark with this id.
    pub fn retire_landmark(&mut self, id: u32) -> Result<()> {
        let slot = self.index_of(id).ok_or(SlamError::UnknownLandmark { id })?;
        self.retire_slot(slot);
        Ok(())
    }

    /// The "diagonal only" ablation: zeroes every off-diagonal block of Σ (pose–map and
    /// map–map), keeping Σxx and each Σjj.
    pub fn cut_correlations(&mut self) {
        let n = self.dim();
        for i in 3..n {
            let own = landmark_index((i - 3) / 2);
            self.sigma.row_mut(i)[..own].fill(0.0);
        }
        self.entries_touched += (n * n - 9 - 4 * self.landmarks.len()) as u64;
    }

    // ---------------------------------------------------------------- observation

    /// Folds in one sensor frame. Call it once per frame, also with no features: a
    /// landmark that should have been seen and was not loses existence evidence.
    ///
    /// Returns one event per feature, in order, then one `Retired` event per landmark
    /// retired at the end of the frame.
    ///
    /// Validation comes first (finite inputs, positive ranges, room under `max_landmarks`
    /// for every new id the frame names, and every known-landmark innovation covariance
    /// positive definite); on error nothing has changed. A bare feature that would create
    /// a landmark in a full map is no error: its event is [`Event::MapFull`].
    pub fn observe(&mut self, features: &[Feature]) -> Result<Vec<Event>> {
        self.validate_frame(features)?;
        self.frame += 1;
        let before = self.landmarks.len();
        let mut events = vec![Event::Rejected { nis: f64::NAN }; features.len()];
        let mut matched = vec![false; self.landmarks.len()];
        match self.config.update_mode {
            UpdateMode::Sequential => {
                for (f, ev) in features.iter().zip(events.iter_mut()) {
                    *ev = self.fold_sequential(f, &mut matched);
                }
            }
            UpdateMode::Joint => self.fold_joint(features, &mut events, &mut matched),
        }
        self.existence_and_retirement(before, &matched, &mut events);
        self.candidates.retain(|c| self.frame - c.first_frame < self.config.association.candidate_window as u64);
        Ok(events)
    }

    fn validate_frame(&self, features: &[Feature]) -> Result<()> {
        for f in features {
            finite("range", f.range)?;
            finite("bearing", f.bearing)?;
            if f.range <= 0.0 {
                return Err(SlamError::InvalidRange { range: f.range });
            }
        }
        let mut new_ids: Vec<u32> =
            features.iter().filter_map(|f| f.id).filter(|&id| self.index_of(id).is_none()).collect();
        new_ids.sort_unstable();
        new_ids.dedup();
        let bare = features.iter().filter(|f| f.id.is_none()).count();
        // Only the births the caller asks for by id count: a bare feature's birth is the
        // filter's decision, and in a full map it is skipped (Event::MapFull).
        let requested = self.landmarks.len() + new_ids.len();
        if requested > self.config.max_landmarks {
            return Err(SlamError::CapacityExceeded { max_landmarks: self.config.max_landmarks, requested });
        }
        // Automatic ids count up from above every id in use. Once a caller has named
        // u32::MAX none is left (next_auto_id saturates there), and a bare feature could
        // only be born as a duplicate of that landmark.
        if bare > 0 && self.index_of(self.next_auto_id).is_some() {
            return Err(SlamError::InvalidState {
                reason: format!("no automatic landmark id is left: id {} is taken", self.next_auto_id),
            });
        }
        // A feature that may give birth must give a finite landmark: a finite but absurd
        // range (1e200 m) overflows r²σ_φ² in Σjj and would poison Σ.
        for f in features.iter().filter(|f| f.id.is_none_or(|id| self.index_of(id).is_none())) {
            let inv = inverse_measurement(&self.pose(), f.range, f.bearing);
            let sjj = inv.g_x * self.pose_block() * inv.g_x.transpose()
                + inv.g_z * self.config.noise.measurement_covariance() * inv.g_z.transpose();
            if let Some(&x) = inv.landmark.iter().chain(sjj.iter()).find(|x| !x.is_finite()) {
                return Err(SlamError::NonFinite {
                    what: "the covariance of the landmark this feature would create",
                    value: x,
                });
            }
        }
        for f in features {
            if let Some(slot) = f.id.and_then(|id| self.index_of(id)) {
                if self.linearize(slot, &f.z()).is_none() {
                    return Err(SlamError::NotPositiveDefinite {
                        what: "the innovation covariance S (or the landmark sits on the robot)",
                    });
                }
            }
        }
        Ok(())
    }

    fn fold_sequential(&mut self, f: &Feature, matched: &mut Vec<bool>) -> Event {
        let z = f.z();
        match f.id {
            Some(id) => match self.index_of(id) {
                Some(slot) => match self.linearize(slot, &z) {
                    Some(lin) => {
                        self.apply_update(&lin);
                        matched[slot] = true;
                        Event::Matched { landmark: id, nis: lin.nis }
                    }
                    // Validation found S positive definite at the frame's start; an
                    // earlier update of this frame made it otherwise. Dropping the
                    // feature keeps the filter whole.
                    None => Event::Rejected { nis: f64::INFINITY },
                },
                None => {
                    matched.push(true);
                    self.birth(id, &z, false)
                }
            },
            None => match self.associate(&z, matched) {
                Association::Match(lin) => {
                    self.apply_update(&lin);
                    matched[lin.slot] = true;
                    Event::Matched { landmark: self.landmarks[lin.slot].id, nis: lin.nis }
                }
                Association::Reject(nis) => Event::Rejected { nis },
                Association::New => self.provisional(&z, matched),
            },
        }
    }

    fn fold_joint(&mut self, features: &[Feature], events: &mut [Event], matched: &mut Vec<bool>) {
        let mut lins: Vec<(usize, Linearized)> = Vec::new();
        let mut later: Vec<(usize, Option<u32>)> = Vec::new();
        for (i, f) in features.iter().enumerate() {
            let z = f.z();
            match f.id {
                Some(id) => match self.index_of(id) {
                    Some(slot) if !matched[slot] => match self.linearize(slot, &z) {
                        Some(lin) => {
                            matched[slot] = true;
                            lins.push((i, lin));
                        }
                        None => events[i] = Event::Rejected { nis: f64::INFINITY },
                    },
                    // A second sighting of one landmark in a frame is folded in after
                    // the joint update, sequentially.
                    Some(_) => later.push((i, Some(id))),
                    None => later.push((i, Some(id))),
                },
                None => match self.associate(&z, matched) {
                    Association::Match(lin) => {
                        matched[lin.slot] = true;
                        lins.push((i, lin));
                    }
                    Association::Reject(nis) => events[i] = Event::Rejected { nis },
                    Association::New => later.push((i, None)),
                },
            }
        }
        let only: Vec<Linearized> = lins.iter().map(|(_, l)| *l).collect();
        let ok = self.apply_joint_update(&only);
        if !ok {
            // The update did not happen: no existence credit, as in the sequential fold.
            for (_, lin) in &lins {
                matched[lin.slot] = false;
            }
        }
        for (i, lin) in &lins {
            events[*i] = if ok {
                Event::Matched { landmark: self.landmarks[lin.slot].id, nis: lin.nis }
            } else {
                Event::Rejected { nis: f64::INFINITY }
            };
        }
        for (i, id) in later {
            let f = &features[i];
            events[i] = match id {
                Some(_) => self.fold_sequential(f, matched),
                None => self.provisional(&f.z(), matched),
            };
        }
    }

    /// ML association of a bare feature (D5): among landmarks not yet matched in this
    /// frame whose π_k lies inside γ_gate, the one with the smallest π_k (+ log det S_k).
    fn associate(&self, z: &Vector2<f64>, matched: &[bool]) -> Association {
        let mut best: Option<(f64, Linearized)> = None;
        let mut min_pi = f64::INFINITY;
        for slot in 0..self.landmarks.len() {
            if matched[slot] {
                continue;
            }
            let Some(lin) = self.linearize(slot, z) else { continue };
            min_pi = min_pi.min(lin.nis);
            if lin.nis >= self.gate {
                continue;
            }
            let score = if self.config.association.use_log_det { lin.nis + ln(lin.s.determinant()) } else { lin.nis };
            if best.as_ref().is_none_or(|(b, _)| score < *b) {
                best = Some((score, lin));
            }
        }
        match best {
            Some((_, lin)) => Association::Match(lin),
            None if min_pi < self.new_threshold => Association::Reject(min_pi),
            None => Association::New,
        }
    }

    /// A landmark born by association from a feature, with the next automatic id — or, in
    /// a full map, [`Event::MapFull`] and nothing changed.
    fn associated_birth(&mut self, z: &Vector2<f64>, matched: &mut Vec<bool>) -> Event {
        if self.landmarks.len() >= self.config.max_landmarks {
            return Event::MapFull;
        }
        let id = self.next_auto_id;
        matched.push(true);
        self.birth(id, z, true)
    }

    /// A feature that gated to nothing: a candidate on the provisional list, or — with
    /// the list off, or on its `promote_after`-th consistent sighting — a new landmark.
    fn provisional(&mut self, z: &Vector2<f64>, matched: &mut Vec<bool>) -> Event {
        let a = self.config.association;
        if !a.provisional || a.promote_after == 1 {
            return self.associated_birth(z, matched);
        }
        let inv = inverse_measurement(&self.pose(), z[0], z[1]);
        let c_new = inv.g_x * self.pose_covariance() * inv.g_x.transpose()
            + inv.g_z * self.config.noise.measurement_covariance() * inv.g_z.transpose();
        let mut best: Option<(usize, f64)> = None;
        for (i, c) in self.candidates.iter().enumerate() {
            if c.last_frame == self.frame {
                continue;
            }
            let d = inv.landmark - c.position;
            let Some(chol) = Cholesky::new(c.covariance + c_new) else { continue };
            let d2 = d.dot(&chol.solve(&d));
            if d2 < self.gate && best.is_none_or(|(_, b)| d2 < b) {
                best = Some((i, d2));
            }
        }
        match best {
            Some((i, _)) => {
                let c = &mut self.candidates[i];
                // Information-weighted fusion of the sightings.
                if let (Some(ia), Some(ib)) = (c.covariance.try_inverse(), c_new.try_inverse()) {
                    if let Some(cov) = (ia + ib).try_inverse() {
                        c.position = cov * (ia * c.position + ib * inv.landmark);
                        c.covariance = 0.5 * (cov + cov.transpose());
                    }
                }
                c.sightings += 1;
                c.last_frame = self.frame;
                if c.sightings < a.promote_after {
                    return Event::Candidate { candidate: c.id };
                }
                let event = self.associated_birth(z, matched);
                // In a full map the candidate stays on the list, to be promoted once a
                // landmark is retired.
                if matches!(event, Event::Born { .. }) {
                    self.candidates.remove(i);
                }
                event
            }
            None => {
                let id = self.next_candidate_id;
                self.next_candidate_id = self.next_candidate_id.wrapping_add(1);
                self.candidates.push(Candidate {
                    id,
                    position: inv.landmark,
                    covariance: c_new,
                    sightings: 1,
                    first_frame: self.frame,
                    last_frame: self.frame,
                });
                Event::Candidate { candidate: id }
            }
        }
    }

    /// Is landmark `slot` expected in view of the current pose estimate, inside the
    /// range and field of view by the configured margins?
    pub fn expected_in_view(&self, slot: usize) -> bool {
        // A slot that is not in the map is not in view (and must not index μ).
        if slot >= self.landmarks.len() {
            return false;
        }
        let Some(em) = self.measurement_model(slot) else { return false };
        let a = &self.config.association;
        let s = &self.config.sensor;
        // A 2π field of view has no edges to keep a margin from: everything in range is in view.
        let omnidirectional = s.field_of_view >= 2.0 * core::f64::consts::PI;
        em.z_hat[0] <= s.max_range - a.view_margin_range
            && (omnidirectional || em.z_hat[1].abs() <= 0.5 * s.field_of_view - a.view_margin_angle)
    }

    /// The binary Bayes filter per landmark: +Δ⁺ when matched, −Δ⁻ when expected in
    /// view and missed; below the floor, retirement (highest slot first, so the slots
    /// still to visit do not move).
    fn existence_and_retirement(&mut self, before: usize, matched: &[bool], events: &mut Vec<Event>) {
        let a = self.config.association;
        let mut doomed = Vec::new();
        // Landmarks born in this frame (slots ≥ `before`) start at existence_initial.
        for slot in 0..before {
            if !self.landmarks[slot].associated {
                continue;
            }
            let lm = &mut self.landmarks[slot];
            if matched[slot] {
                lm.existence = (lm.existence + a.existence_hit).min(a.existence_max);
            } else if self.expected_in_view(slot) {
                let lm = &mut self.landmarks[slot];
                lm.existence -= a.existence_miss;
                if lm.existence < a.existence_floor {
                    doomed.push(slot);
                }
            }
        }
        for &slot in doomed.iter().rev() {
            let id = self.retire_slot(slot);
            events.push(Event::Retired { landmark: id });
        }
    }
}

enum Association {
    Match(Linearized),
    Reject(f64),
    New,
}
