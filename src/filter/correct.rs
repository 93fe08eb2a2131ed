//! Correction (D3): the linearized observation of one landmark, ΣHᵀ from five columns
//! of Σ, the gain K = ΣHᵀS⁻¹, the one-pass downdate Σ ← Σ − K(ΣHᵀ)ᵀ, the joint stacked
//! update of several observations, and μ ← μ ⊕ Kν.

use nalgebra::{Cholesky, DMatrix, Matrix2, Matrix2x5, Vector2, U2};

use super::models::{expected_measurement, innovation, ExpectedMeasurement};
use super::{landmark_index, linearization, EkfSlam, Feature, Linearization, Result, SlamError};
use crate::math::wrap_angle;

/// How an update computes Σ⁺ (see [`EkfSlam::plan_covariance_correction`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum CovarianceForm {
    /// Σ⁺ = Σ − K (ΣHᵀ)ᵀ: one rank-m sweep.
    Short,
    /// The Joseph form (I − KH) Σ (I − KH)ᵀ + K Q Kᵀ as one rank-2m sweep.
    Joseph,
    /// The Joseph form, already computed into scratch and checked.
    Verified,
}

/// Which forms a correction may use: a test and benchmark hook, not part of the API
/// ([`EkfSlam::set_correction_policy`]).
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CorrectionPolicy {
    /// The filter's own choice: the short form when its bounds hold, else the Joseph
    /// form, verified or dropped when its bounds fail too.
    #[default]
    Guarded,
    /// Always the short form, without bounds, checks or drops: the textbook update.
    Short,
    /// Always the Joseph form, without bounds, checks or drops.
    Joseph,
}

/// The largest bound on the short form's error (first order, on the posterior's
/// correlation matrix) for which it is used: τ/8, well inside the invariant's tolerance.
pub const SHORT_FORM_BUDGET: f64 = super::psd::TOLERANCE / 8.0;

/// The largest bound on the Joseph sweep's error for which it is used without a check: τ/8.
pub const JOSEPH_BUDGET: f64 = super::psd::TOLERANCE / 8.0;

/// The margin assumed of a prior that a correction is applied to unchecked: λ_min(R) ≥
/// −τ/16384 ≈ −6 × 10⁻¹⁴, rounding level (the chapter's labs are positive definite, with
/// λ_min(R) ≥ 1.6 × 10⁻⁴). A correction that contracts a variance by more than a factor
/// 4096 could amplify such a prior's deficiency past τ/4, so it is not made unchecked (the
/// chapter's strongest contraction is about 530, at a loop closure); and a verified
/// posterior must keep this margin itself.
pub const COMFORT: f64 = super::psd::TOLERANCE / 16384.0;

/// The largest dimension n at which an extreme correction is verified by the full check
/// (n³/6 ≈ 2 × 10⁷ operations, a few milliseconds); beyond it, such a correction is dropped.
pub const VERIFY_MAX_DIM: usize = 512;

/// The diagonal of a planned sweep against Σ's (see [`EkfSlam::diagonal_change`]).
struct DiagonalChange {
    /// Every new variance ≥ 0, and none driven from positive to exactly 0.
    valid: bool,
    /// Σᵢ |Σᵢᵢ − Σ⁺ᵢᵢ| / Σ⁺ᵢᵢ.
    spread: f64,
    /// maxᵢ Σᵢᵢ / Σ⁺ᵢᵢ (at least 1).
    contraction: f64,
    /// maxᵢ (Σᵢᵢ + magnitudes − Σ⁺ᵢᵢ) / Σ⁺ᵢᵢ: the cancellation in the worst new variance.
    rounding: f64,
}

/// κ₁(S̃) = ‖S̃‖₁ ‖S̃⁻¹‖₁ of the equilibrated S̃ = D^(-1/2) S D^(-1/2), D = diag(S), from
/// S and S⁻¹ (m×m, column-major): the condition number that bounds the rounding of a
/// Cholesky-based S⁻¹, and that no choice of measurement units changes. ∞ unless S has a
/// positive diagonal.
fn scaled_condition(s: &[f64], s_inv: &[f64], m: usize) -> f64 {
    let d: Vec<f64> = (0..m).map(|i| s[i * m + i].sqrt()).collect();
    if d.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return f64::INFINITY;
    }
    let norm1 = |a: &[f64], scale: &dyn Fn(usize, usize) -> f64| {
        (0..m).map(|c| (0..m).map(|r| (a[c * m + r] * scale(r, c)).abs()).sum::<f64>()).fold(0.0, f64::max)
    };
    norm1(s, &|r, c| 1.0 / (d[r] * d[c])) * norm1(s_inv, &|r, c| d[r] * d[c])
}

/// The linearized model of one observation of one landmark.
#[derive(Debug, Clone, Copy)]
pub(super) struct Linearized {
    pub(super) slot: usize,
    pub(super) h: Matrix2x5<f64>,
    /// The innovation covariance S = H Σ Hᵀ + Q (2×2, symmetrized), H read from the
    /// 5×5 block of Σ over (pose, landmark) in the filter's own error coordinates.
    pub(super) s: Matrix2<f64>,
    pub(super) s_chol: Cholesky<f64, U2>,
    pub(super) nu: Vector2<f64>,
    pub(super) nis: f64,
}

impl EkfSlam {
    /// The linearization seam for correction: ẑ at the estimate, h_t where the
    /// configured linearization says.
    pub(super) fn measurement_model(&self, slot: usize) -> Option<ExpectedMeasurement> {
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

    /// μ ⊕ δ for δ = `scratch.delta` — addition (heading wrapped), or for the invariant
    /// filter the group retraction exp(δ)·X̂ — into `scratch.mean`, without touching μ.
    /// Returns whether the result is a mean the filter may hold: finite, and every
    /// position (pose and landmarks) within `max_position`.
    pub(super) fn plan_mean_correction(&mut self) -> bool {
        let next = &mut self.scratch.mean;
        next.clone_from(&self.mu);
        match self.config.linearization {
            Linearization::RightInvariant => linearization::invariant_retract(next, &self.scratch.delta),
            _ => {
                for (m, d) in next.iter_mut().zip(&self.scratch.delta) {
                    *m += d;
                }
                next[2] = wrap_angle(next[2]);
            }
        }
        let limit = self.config.max_position;
        next.iter().enumerate().all(|(i, v)| v.is_finite() && (i == 2 || v.abs() <= limit))
    }

    /// Linearizes an observation z of landmark `slot` against the current state.
    pub(super) fn linearize(&self, slot: usize, z: &Vector2<f64>) -> Option<Linearized> {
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

    pub(super) fn block_indices(&self, slot: usize) -> [usize; 5] {
        let l = landmark_index(slot);
        [0, 1, 2, l, l + 1]
    }

    /// Fills scratch.p (component-major, `components` columns) with ΣHᵀ for a set of
    /// linearized observations, gathering the five columns of Σ each one reads.
    ///
    /// Row by row for all the observations at once: row i's pose entries are read once
    /// however many observations there are, and each of its landmark entries in the same
    /// visit, so a stacked update touches each row's cache lines once rather than once per
    /// observation (at N = 1000 this gather is latency-bound, about a tenth of a
    /// four-observation step). Each output is the same five-term sum in the same order
    /// either way.
    pub(super) fn fill_sigma_ht(&mut self, obs: &[Linearized]) {
        let n = self.dim();
        let comps = 2 * obs.len();
        self.scratch.p.clear();
        self.scratch.p.resize(comps * n, 0.0);
        let p = &mut self.scratch.p;
        for i in 0..n {
            let head = [self.sigma.get(i, 0), self.sigma.get(i, 1), self.sigma.get(i, 2)];
            for (m, o) in obs.iter().enumerate() {
                let l = landmark_index(o.slot);
                let (h0, h1) = (o.h.row(0), o.h.row(1));
                let cols = [head[0], head[1], head[2], self.sigma.get(i, l), self.sigma.get(i, l + 1)];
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

    /// Folds one linearized observation into μ and Σ: K = ΣHᵀS⁻¹, μ ← μ ⊕ Kν, and Σ ← Σ⁺
    /// over the lower triangle, in place, in the form [`plan_covariance_correction`](Self::plan_covariance_correction)
    /// chooses. Returns false, with nothing changed, when no form can keep Σ a covariance
    /// or the corrected mean would leave `max_position` (the caller reports the feature
    /// as rejected).
    pub(super) fn apply_update(&mut self, lin: &Linearized) -> bool {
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
        let k = &self.scratch.k;
        self.scratch.delta.extend((0..n).map(|i| k[i] * lin.nu[0] + k[n + i] * lin.nu[1]));
        if !self.plan_mean_correction() {
            return false;
        }
        let Some(form) =
            self.plan_covariance_correction(core::slice::from_ref(lin), lin.s.as_slice(), s_inv.as_slice())
        else {
            return false;
        };
        core::mem::swap(&mut self.mu, &mut self.scratch.mean);
        self.commit_covariance_correction(2, form);
        true
    }

    /// Folds several observations into μ and Σ in one stacked update: 2k×2k S, one
    /// pass over Σ. Every `Linearized` was taken at the same (current) state; their
    /// innovations are stacked unchanged. Returns false, with nothing changed, when the
    /// stacked S is not positive definite, no form of the correction keeps Σ a covariance,
    /// or the corrected mean would leave `max_position`.
    pub(super) fn apply_joint_update(&mut self, obs: &[Linearized]) -> bool {
        if obs.is_empty() {
            return true;
        }
        if obs.len() == 1 {
            return self.apply_update(&obs[0]);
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
        let Some(chol) = Cholesky::new(s.clone()) else { return false };
        let s_inv = chol.inverse();
        let nu: Vec<f64> = obs.iter().flat_map(|o| [o.nu[0], o.nu[1]]).collect();
        // K = P S⁻¹, column c of K being Σ_d P_d (S⁻¹)_dc summed over d in order from 0.0:
        // as axpys over whole columns (which vectorise), each entry sees the additions of
        // the entry-by-entry sum in the same order, so the bits are the same.
        self.scratch.k.clear();
        self.scratch.k.resize(m * n, 0.0);
        let (p, k) = (&self.scratch.p, &mut self.scratch.k);
        for c in 0..m {
            let kc = &mut k[c * n..(c + 1) * n];
            for d in 0..m {
                let w = s_inv[(d, c)];
                for (kci, &pdi) in kc.iter_mut().zip(&p[d * n..(d + 1) * n]) {
                    *kci += pdi * w;
                }
            }
        }
        self.scratch.delta.clear();
        let k = &self.scratch.k;
        self.scratch.delta.extend((0..n).map(|i| (0..m).map(|c| k[c * n + i] * nu[c]).sum::<f64>()));
        if !self.plan_mean_correction() {
            return false;
        }
        let Some(form) = self.plan_covariance_correction(obs, s.as_slice(), s_inv.as_slice()) else {
            return false;
        };
        core::mem::swap(&mut self.mu, &mut self.scratch.mean);
        self.commit_covariance_correction(m, form);
        true
    }

    /// Chooses how Σ⁺ is computed for the correction held in scratch — P = ΣHᵀ in
    /// `scratch.p` and K = P S⁻¹ in `scratch.k`, `m` = 2·`obs.len()` components each — and
    /// prepares scratch for it. `s` and `s_inv` are the m×m S and S⁻¹ (column-major, S
    /// symmetric). O(n m²) reading Σ's diagonal only, except in the last case below.
    ///
    /// Every bound is on the posterior's correlation matrix, the scale of the invariant
    /// ([`psd`](super::psd)), and is computed from the new variances Σ⁺ᵢᵢ the sweep would
    /// store (its own operations, so bit for bit). With `spread` = Σᵢ |Σᵢᵢ − Σ⁺ᵢᵢ| / Σ⁺ᵢᵢ
    /// and `A` = maxᵢ Σᵢᵢ / Σ⁺ᵢᵢ (how strongly the correction contracts the variances):
    ///
    /// - [`CovarianceForm::Short`], Σ⁺ = Σ − K Pᵀ (a rank-m sweep, the textbook form), when
    ///   every new variance is ≥ 0 and
    ///   - ε·(κ₁(S̃)·spread + β²·spread + 2β·√((n + spread)·spread)) ≤ [`SHORT_FORM_BUDGET`]:
    ///     the first-order effect of the rounding of K (a computed K carries a relative
    ///     error of about ε·κ(S̃), and the short form is off by −δK Pᵀ, first order in
    ///     δK) and of S and ΣHᵀ themselves (see `beta2` in the code);
    ///   - `A`·[`COMFORT`] ≤ τ/4: a prior within its rounding (λ_min(R) ≥ −[`COMFORT`]) is
    ///     not amplified past the tolerance by the contraction.
    /// - [`CovarianceForm::Joseph`] otherwise: (I − KH) Σ (I − KH)ᵀ + K Q Kᵀ, which is
    ///   positive semi-definite for any K and insensitive to δK to first order, written as
    ///   the symmetric rank-2m sweep Σ⁺ = Σ − K Q'ᵀ − Q' Kᵀ with Q' = P − ½ K S, when its
    ///   new variances are ≥ 0, the sweep's own rounding, maxᵢ (Aᵢ − Σ⁺ᵢᵢ) / Σ⁺ᵢᵢ with Aᵢ
    ///   the magnitudes that enter Σ⁺ᵢᵢ, plus the same terms for S and ΣHᵀ stays below
    ///   [`JOSEPH_BUDGET`] (times ε), and `A`·[`COMFORT`] ≤ τ/4.
    /// - [`CovarianceForm::Verified`] when the Joseph form's variances are ≥ 0 but a
    ///   bound fails and n ≤ [`VERIFY_MAX_DIM`]: the Joseph posterior is computed into a
    ///   copy and kept only if it passes [`psd::check`](super::psd::check) with tolerance
    ///   [`COMFORT`] (n³/6 operations: only for corrections this extreme).
    /// - `None` otherwise: Σ is too ill-conditioned for this correction to be represented,
    ///   and the observation is dropped rather than half-applied.
    pub(super) fn plan_covariance_correction(
        &mut self,
        obs: &[Linearized],
        s: &[f64],
        s_inv: &[f64],
    ) -> Option<CovarianceForm> {
        let n = self.dim();
        let m = 2 * obs.len();
        if self.correction_policy == CorrectionPolicy::Short {
            return Some(CovarianceForm::Short);
        }
        // β² = bᵀ S⁻¹ b with b_r = Σ_c |H_rc| √Σ_cc: every term of S and of ΣHᵀ is bounded
        // through b (Cauchy–Schwarz on Σ), so their rounding is about ε b bᵀ, which
        // whitening by S turns into ε β². β² is of order 1 unless forming S cancels (a
        // measurement far more precise than the parts it is the difference of).
        let mut b = core::mem::take(&mut self.scratch.b);
        b.clear();
        for o in obs {
            let idx = self.block_indices(o.slot);
            for r in 0..2 {
                b.push((0..5).map(|c| o.h[(r, c)].abs() * self.sigma.get(idx[c], idx[c]).sqrt()).sum());
            }
        }
        let mut beta2 = 0.0;
        for r in 0..m {
            for c in 0..m {
                beta2 += b[r] * s_inv[c * m + r] * b[c];
            }
        }
        self.scratch.b = b;
        let inputs = |spread: f64| beta2 * spread + 2.0 * (beta2 * (n as f64 + spread) * spread).sqrt();
        let comfortable = |contraction: f64| contraction * COMFORT <= super::psd::TOLERANCE / 4.0;
        let guarded = self.correction_policy == CorrectionPolicy::Guarded;
        if guarded {
            let kappa = scaled_condition(s, s_inv, m);
            let (k, p) = (&self.scratch.k, &self.scratch.p);
            let d = self.diagonal_change(|i| self.sigma.downdate_diagonal(i, k, p, m), |_| 0.0);
            let bound = f64::EPSILON * (kappa * d.spread + inputs(d.spread));
            if d.valid && bound <= SHORT_FORM_BUDGET && comfortable(d.contraction) {
                return Some(CovarianceForm::Short);
            }
        }
        // Q' = P − ½ K S; then scratch.k = [K | Q'] and scratch.p = [Q' | K], 2m components:
        // the sweep subtracts Σ_c (K_c Q'_cᵀ + Q'_c K_cᵀ).
        let (k, p, q) = (&mut self.scratch.k, &mut self.scratch.p, &mut self.scratch.q);
        q.clear();
        q.resize(m * n, 0.0);
        for c in 0..m {
            for i in 0..n {
                let mut ks = 0.0;
                for d in 0..m {
                    ks += k[d * n + i] * s[c * m + d];
                }
                q[c * n + i] = p[c * n + i] - 0.5 * ks;
            }
        }
        k.truncate(m * n);
        k.extend_from_slice(q);
        p.clear();
        p.extend_from_slice(q);
        p.extend_from_slice(&k[..m * n]);
        if !guarded {
            return Some(CovarianceForm::Joseph);
        }
        let (k, p) = (&self.scratch.k, &self.scratch.p);
        let magnitude = |i: usize| (0..m).map(|c| 2.0 * (k[c * n + i] * k[(m + c) * n + i]).abs()).sum::<f64>();
        let d = self.diagonal_change(|i| self.sigma.downdate_diagonal(i, k, p, 2 * m), magnitude);
        if !d.valid {
            return None;
        }
        let bound = f64::EPSILON * (d.rounding + inputs(d.spread));
        if bound <= JOSEPH_BUDGET && comfortable(d.contraction) {
            return Some(CovarianceForm::Joseph);
        }
        if n > VERIFY_MAX_DIM {
            return None;
        }
        let posterior = &mut self.scratch.posterior;
        posterior.clone_from(&self.sigma);
        posterior.downdate(&self.scratch.k, &self.scratch.p, 2 * m);
        let ok = super::psd::check(posterior.as_packed(), n, COMFORT).is_ok();
        ok.then_some(CovarianceForm::Verified)
    }

    /// How a sweep whose new variances are `after(i)` changes Σ's diagonal; `extra(i)` is
    /// the sum of the magnitudes of the terms it subtracts from Σᵢᵢ (for the rounding
    /// bound; 0 when unused).
    fn diagonal_change(&self, after: impl Fn(usize) -> f64, extra: impl Fn(usize) -> f64) -> DiagonalChange {
        let mut c = DiagonalChange { valid: true, spread: 0.0, contraction: 1.0, rounding: 0.0 };
        for i in 0..self.dim() {
            let d = self.sigma.get(i, i);
            let a = after(i);
            // A variance may not go negative, nor from positive to exactly zero (its row
            // would keep covarying).
            if a.is_nan() || a < 0.0 || (a == 0.0 && d != 0.0) {
                c.valid = false;
                return c;
            }
            if d != a {
                c.spread += (d - a).abs() / a;
                c.contraction = c.contraction.max(d / a);
            }
            let total = d + extra(i);
            if total != a {
                c.rounding = c.rounding.max((total - a) / a);
            }
        }
        c
    }

    /// Applies the correction [`plan_covariance_correction`](Self::plan_covariance_correction)
    /// prepared: one sweep of the downdate kernel over the lower triangle (or, verified,
    /// the posterior it already computed).
    pub(super) fn commit_covariance_correction(&mut self, m: usize, form: CovarianceForm) {
        match form {
            CovarianceForm::Short => self.sigma.downdate(&self.scratch.k, &self.scratch.p, m),
            CovarianceForm::Joseph => self.sigma.downdate(&self.scratch.k, &self.scratch.p, 2 * m),
            CovarianceForm::Verified => core::mem::swap(&mut self.sigma, &mut self.scratch.posterior),
        }
        let n = self.dim();
        self.entries_touched += (n * n) as u64;
    }

    /// Test and benchmark hook, not part of the API: how corrections choose their form
    /// ([`CorrectionPolicy`]). Not part of the state: not exported, not compared, kept by
    /// `clone`.
    #[doc(hidden)]
    pub fn set_correction_policy(&mut self, policy: CorrectionPolicy) {
        self.correction_policy = policy;
    }

    /// Test and benchmark hook, not part of the API: folds the known-landmark features
    /// of one frame in one after another as *linear* Kalman updates whose Jacobians all
    /// stay where the frame began: H_i fixed at the prior μ₀, innovation
    /// ν_i − H_i(μ − μ₀). In exact arithmetic that is the joint update of
    /// [`UpdateMode::Joint`], so comparing the two checks the stacked S, K and downdate.
    /// Only for the additive corrections (not the right-invariant retraction); nothing of
    /// `observe` besides the updates happens (no births, existence or frame count).
    ///
    /// Errors, with the filter unchanged: [`SlamError::InvalidConfig`] for the
    /// right-invariant filter, the errors of [`EkfSlam::observe`]'s own checks of each
    /// feature (non-finite, r ≤ 0, r beyond `max_measurement_range`),
    /// [`SlamError::UnknownLandmark`] for a feature without id or with an id not in the
    /// map, [`SlamError::NotPositiveDefinite`] if an S is not.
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
            self.check_feature(f)?;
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
            if !work.apply_update(&Linearized { slot: lin.slot, h: lin.h, s, s_chol, nu, nis }) {
                return Err(SlamError::NotPositiveDefinite {
                    what: "the posterior covariance (Σ too ill-conditioned for this correction)",
                });
            }
        }
        *self = work;
        Ok(())
    }
}
