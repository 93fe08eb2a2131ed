//! Joint compatibility branch and bound (JCBB; Neira & Tardós, IEEE T-RA 2001): the
//! association of [`Association::Jcbb`](super::Association::Jcbb).
//!
//! Individual ML (D5) gates each feature on its own, π_k = ν_kᵀ S_k⁻¹ ν_k < γ_gate. When
//! the pose is uncertain every feature's innovation carries the same pose error, and one
//! common shift can make each feature look like its neighbour: every pairing passes its
//! own gate and the frame as a whole is wrong. JCBB gates the frame's pairings together.
//!
//! ## Joint compatibility
//!
//! A hypothesis pairs features i₁…i_k with distinct landmarks j₁…j_k. Its stacked
//! innovation ν_H = (ν₁, …, ν_k) (2k) has the covariance
//!
//! ```text
//! S_H = [S_ab],   S_ab = H_a Σ[a, b] H_bᵀ + δ_ab Q
//! ```
//!
//! where H_a is pairing a's 2×5 Jacobian over (pose, landmark j_a) and Σ[a, b] the 5×5
//! block of Σ over (pose, j_a) × (pose, j_b): the cross terms come from the shared pose
//! and from the landmarks' correlations. The hypothesis is jointly compatible when
//! D²_H = ν_Hᵀ S_H⁻¹ ν_H < χ²(2k) at the configured gate probability.
//!
//! ## Incremental distance
//!
//! The search grows hypotheses one pairing at a time, keeping the lower Cholesky factor
//! L of S_H and y = L⁻¹ ν_H, so that D²_H = |y|². Adding pairing n with cross block
//! B = [S_n1 … S_nk] (2×2k) is one block step:
//!
//! ```text
//! C = L⁻¹ Bᵀ (2k×2, forward substitution),   M = S_nn − CᵀC (the Schur complement),
//! L_nn = chol(M),   y_n = L_nn⁻¹ (ν_n − Cᵀ y),   D² += |y_n|²,   ln det S += 2 Σ ln diag L_nn
//! ```
//!
//! O(k²) per node, no inverse. The first pairing of a hypothesis takes its distance and
//! log det from the individual linearization itself, so a one-feature frame is
//! associated bit for bit as by individual ML.
//!
//! ## The search
//!
//! Only individually compatible pairings (π < γ_gate) are branches. Features are visited
//! fewest candidates first (the most constrained decide the shape of the tree near its
//! root), each feature's candidates in order of their individual score, so the first
//! hypothesis reached is close to the individual one; every feature also has the branch
//! "unpaired". As in Neira & Tardós, a hypothesis is only grown while it stays jointly
//! compatible: each partial hypothesis along the visiting order passes its own χ²(2p)
//! gate (the gate grows with p, so a superset can pass a gate a part of it fails; such
//! a hypothesis is not reached). The best hypothesis has the most pairings and, among those, the smallest
//! score D²_H (+ ln det S_H with [`AssociationConfig::use_log_det`](super::AssociationConfig::use_log_det),
//! the joint negative log-likelihood, which for one pairing is the individual ranking).
//! A branch is cut when even pairing every remaining feature could not beat the best:
//! fewer pairings, or as many with a score bound no better — a pairing adds at least
//! ln det Q to the score, since its Schur complement is Q plus a positive semi-definite
//! term. The search stops after [`AssociationConfig::jcbb_max_nodes`](super::AssociationConfig::jcbb_max_nodes)
//! nodes (calls of the recursion); the best hypothesis found by then is jointly
//! compatible and is kept.
//!
//! ## Features left unpaired
//!
//! A bare feature the best hypothesis leaves unpaired takes the path of one that gated
//! to nothing (see [`EkfSlam::observe`]): rejected if its smallest π over the landmarks
//! that no pairing claims (and no feature with an id names) lies below χ²_new, the
//! provisional list otherwise. The hypothesis is the frame's, so those landmarks are
//! the same whatever the order of the features; individual ML's test for a feature
//! leaves out only the landmarks matched before it in the frame. A feature beside
//! another feature's landmark, inside that landmark's no-man's-land γ_gate ≤ π < χ²_new,
//! is therefore new with JCBB in any order, and with individual ML only when it comes
//! after that feature. A feature the joint gate left out while a landmark no pairing
//! claims is individually compatible with it has π < γ_gate < χ²_new at the frame's
//! prior, and is rejected there in the joint update mode; the sequential mode tests it
//! after the pairings' updates.

use nalgebra::{Matrix2, Matrix5, Vector2};
use serde::{Deserialize, Serialize};

use super::correct::Linearized;
use super::{chi2_quantile, EkfSlam, Feature, Result, SlamError};
use crate::math::ln;

/// The search's work, summed over the frames JCBB associated since this filter was
/// built (or imported). Serde form: camelCase keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct JcbbStats {
    /// Frames with at least one bare feature associated by JCBB.
    pub frames: u64,
    /// Search nodes explored over those frames.
    pub nodes: u64,
    /// The most nodes one frame explored.
    pub max_nodes: u32,
    /// Frames whose search reached `jcbb_max_nodes` and fell back to individual
    /// association for the rest.
    pub capped_frames: u64,
}

impl JcbbStats {
    /// Adds another filter's counts to these (the most nodes is the larger of the two).
    pub fn merge(&mut self, other: &JcbbStats) {
        self.frames += other.frames;
        self.nodes += other.nodes;
        self.max_nodes = self.max_nodes.max(other.max_nodes);
        self.capped_frames += other.capped_frames;
    }
}

/// The joint innovation of a hypothesis, as JCBB evaluates it (see
/// [`EkfSlam::joint_innovation`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct JointInnovation {
    /// D²_H = ν_Hᵀ S_H⁻¹ ν_H, accumulated pairing by pairing.
    pub distance: f64,
    /// ln det S_H, accumulated likewise.
    pub log_det: f64,
    /// χ²(2k) at the configured gate probability, k the number of pairings.
    pub gate: f64,
}

/// What the search decided for one frame.
#[derive(Debug, Clone)]
pub(super) struct FramePlan {
    /// Per feature of the frame: its pairing, linearized at the frame's prior state, or
    /// `None` (a feature with an id, or a bare feature left unpaired).
    pub(super) pairing: Vec<Option<Linearized>>,
    /// Per landmark slot at the frame's start: claimed by a pairing.
    pub(super) claimed: Vec<bool>,
    /// The node cap bound: bare features without a pairing are associated individually.
    pub(super) capped: bool,
    /// Nodes explored.
    pub(super) nodes: u32,
    /// Pairings of the plan.
    pub(super) kept: u32,
}

/// The Cholesky factor L of a hypothesis's S_H and y = L⁻¹ν_H, grown and shrunk a
/// pairing at a time (depth-first: rows past the current depth belong to abandoned
/// branches and are overwritten).
struct JointFactor {
    /// Row-major, `width` columns; row r holds L[r][0..=r].
    l: Vec<f64>,
    y: Vec<f64>,
    width: usize,
}

impl JointFactor {
    fn new(max_pairings: usize) -> Self {
        let width = 2 * max_pairings;
        JointFactor { l: vec![0.0; width * width], y: vec![0.0; width], width }
    }
}

impl EkfSlam {
    /// S_ab = H_a Σ[a, b] H_bᵀ for two pairings with different landmarks (no Q: the
    /// measurement noise of different features is independent).
    fn cross_block(&self, a: &Linearized, b: &Linearized) -> Matrix2<f64> {
        let (ia, ib) = (self.block_indices(a.slot), self.block_indices(b.slot));
        let block = Matrix5::from_fn(|r, c| self.sigma.get(ia[r], ib[c]));
        a.h * block * b.h.transpose()
    }

    /// Adds pairing `new` to the hypothesis `pairs` (whose factor occupies the first
    /// 2·|pairs| rows of `f`): writes rows 2|pairs|, 2|pairs|+1 and returns the increments
    /// of D² and of ln det S, or `None` if S_H stops being positive definite.
    fn extend_joint(&self, f: &mut JointFactor, pairs: &[Linearized], new: &Linearized) -> Option<(f64, f64)> {
        let m = 2 * pairs.len();
        if m == 0 {
            // The individual linearization's own distance and determinant: a one-pairing
            // hypothesis scores exactly as individual ML ranks it.
            let l = new.s_chol.l();
            f.l[0] = l[(0, 0)];
            f.l[f.width] = l[(1, 0)];
            f.l[f.width + 1] = l[(1, 1)];
            let y = l.solve_lower_triangular(&new.nu)?;
            f.y[0] = y[0];
            f.y[1] = y[1];
            return Some((new.nis, ln(new.s.determinant())));
        }
        let w = f.width;
        // Rows m and m+1 of L: C = L⁻¹ Bᵀ by forward substitution, column c into row m + c.
        for (q, p) in pairs.iter().enumerate() {
            let s = self.cross_block(new, p);
            for c in 0..2 {
                f.l[(m + c) * w + 2 * q] = s[(c, 0)];
                f.l[(m + c) * w + 2 * q + 1] = s[(c, 1)];
            }
        }
        for c in 0..2 {
            let row = (m + c) * w;
            for r in 0..m {
                let mut acc = f.l[row + r];
                for t in 0..r {
                    acc -= f.l[r * w + t] * f.l[row + t];
                }
                f.l[row + r] = acc / f.l[r * w + r];
            }
        }
        // M = S_nn − CᵀC and w = ν_n − Cᵀy.
        let (r0, r1) = (m * w, (m + 1) * w);
        let (mut m00, mut m01, mut m11) = (new.s[(0, 0)], new.s[(0, 1)], new.s[(1, 1)]);
        let (mut w0, mut w1) = (new.nu[0], new.nu[1]);
        for t in 0..m {
            let (c0, c1) = (f.l[r0 + t], f.l[r1 + t]);
            m00 -= c0 * c0;
            m01 -= c0 * c1;
            m11 -= c1 * c1;
            w0 -= c0 * f.y[t];
            w1 -= c1 * f.y[t];
        }
        // Not positive (or NaN): S_H is not positive definite.
        if m00.is_nan() || m00 <= 0.0 {
            return None;
        }
        let l00 = m00.sqrt();
        let l10 = m01 / l00;
        let d = m11 - l10 * l10;
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        let l11 = d.sqrt();
        f.l[r0 + m] = l00;
        f.l[r1 + m] = l10;
        f.l[r1 + m + 1] = l11;
        let y0 = w0 / l00;
        let y1 = (w1 - l10 * y0) / l11;
        f.y[m] = y0;
        f.y[m + 1] = y1;
        let inc = y0 * y0 + y1 * y1;
        inc.is_finite().then_some((inc, 2.0 * (ln(l00) + ln(l11))))
    }

    /// The joint innovation of pairing feature z_i with landmark slot j_i for every
    /// `(j_i, z_i)` in `pairings`, computed pairing by pairing exactly as the JCBB search
    /// does (see the module docs): D²_H, ln det S_H and the χ²(2k) gate. The filter is
    /// only read; Σ in the filter's own error coordinates and H where the configured
    /// linearization puts it, as for [`innovation`](Self::innovation). A slot given twice
    /// is allowed here (the search never forms such a hypothesis); no pairing gives all
    /// zeros.
    ///
    /// # Errors
    /// [`SlamError::LandmarkIndexOutOfRange`] for a slot ≥ N;
    /// [`SlamError::NonFinite`] for a non-finite range or bearing;
    /// [`SlamError::NotPositiveDefinite`] if an individual S or the joint S_H is not
    /// positive definite (or a landmark sits on the robot).
    pub fn joint_innovation(&self, pairings: &[(usize, Vector2<f64>)]) -> Result<JointInnovation> {
        let mut lins = Vec::with_capacity(pairings.len());
        for (j, z) in pairings {
            self.check_index(*j)?;
            super::error::finite("range", z[0])?;
            super::error::finite("bearing", z[1])?;
            lins.push(self.linearize(*j, z).ok_or(SlamError::NotPositiveDefinite {
                what: "the innovation covariance S (or the landmark sits on the robot)",
            })?);
        }
        let mut f = JointFactor::new(lins.len());
        let (mut distance, mut log_det) = (0.0, 0.0);
        for k in 0..lins.len() {
            let (dd, dl) = self
                .extend_joint(&mut f, &lins[..k], &lins[k])
                .ok_or(SlamError::NotPositiveDefinite { what: "the joint innovation covariance S_H" })?;
            distance += dd;
            log_det += dl;
        }
        let gate = if lins.is_empty() {
            0.0
        } else {
            chi2_quantile(2.0 * lins.len() as f64, self.config.association.gate_probability)
        };
        Ok(JointInnovation { distance, log_det, gate })
    }

    /// The work JCBB has done since this filter was built or imported.
    pub fn jcbb_stats(&self) -> JcbbStats {
        self.jcbb_stats
    }

    /// JCBB over the frame's bare features against every landmark not named by one of
    /// the frame's features, at the current (the frame's prior) state.
    pub(super) fn plan_joint_association(&self, features: &[Feature]) -> FramePlan {
        let n_slots = self.landmarks.len();
        let mut excluded = vec![false; n_slots];
        for f in features {
            if let Some(slot) = f.id.and_then(|id| self.index_of(id)) {
                excluded[slot] = true;
            }
        }
        let use_log_det = self.config.association.use_log_det;
        // Each bare feature's individually compatible pairings, best individual score first.
        let mut options: Vec<(usize, Vec<(f64, Linearized)>)> = Vec::new();
        for (i, f) in features.iter().enumerate() {
            if f.id.is_some() {
                continue;
            }
            let z = f.z();
            let mut o: Vec<(f64, Linearized)> = (0..n_slots)
                .filter(|&slot| !excluded[slot])
                .filter_map(|slot| self.linearize(slot, &z))
                .filter(|lin| lin.nis < self.gate)
                .map(|lin| (if use_log_det { lin.nis + ln(lin.s.determinant()) } else { lin.nis }, lin))
                .collect();
            // Stable: equal scores keep slot order, as individual ML's first-of-equals.
            o.sort_by(|a, b| a.0.total_cmp(&b.0));
            if !o.is_empty() {
                options.push((i, o));
            }
        }
        // Fewest candidates first (stable: frame order among equals).
        options.sort_by_key(|(_, o)| o.len());
        let depth = options.len();
        let gates: Vec<f64> = (1..=depth)
            .map(|k| {
                if k == 1 {
                    self.gate
                } else {
                    chi2_quantile(2.0 * k as f64, self.config.association.gate_probability)
                }
            })
            .collect();
        let q = self.config.noise.measurement_covariance();
        let mut search = Search {
            options: &options,
            gates: &gates,
            per_pairing_bound: if use_log_det { ln(q.determinant()) } else { 0.0 },
            use_log_det,
            max_nodes: self.config.association.jcbb_max_nodes,
            factor: JointFactor::new(depth),
            used: vec![false; n_slots],
            current: vec![None; depth],
            stack: Vec::with_capacity(depth),
            best: vec![None; depth],
            best_pairs: 0,
            best_score: 0.0,
            nodes: 0,
            capped: false,
        };
        search.visit(self, 0, 0.0, 0.0, 0.0);
        let mut plan = FramePlan {
            pairing: vec![None; features.len()],
            claimed: vec![false; n_slots],
            capped: search.capped,
            nodes: search.nodes,
            kept: 0,
        };
        for (pos, choice) in search.best.iter().enumerate() {
            if let Some(c) = *choice {
                let (i, o) = &options[pos];
                let lin = o[c].1;
                plan.claimed[lin.slot] = true;
                plan.pairing[*i] = Some(lin);
                plan.kept += 1;
            }
        }
        plan
    }

    /// Counts a frame's search in [`JcbbStats`].
    pub(super) fn count_search(&mut self, plan: &FramePlan) {
        let s = &mut self.jcbb_stats;
        s.frames += 1;
        s.nodes += u64::from(plan.nodes);
        s.max_nodes = s.max_nodes.max(plan.nodes);
        s.capped_frames += u64::from(plan.capped);
    }

    /// What the configured association would pair a frame's features with now, without
    /// folding anything in: per feature, the landmark id it would update (`None`: it
    /// would be rejected, go to the provisional list or give birth). A feature with a
    /// known id answers that id if the map holds it. Bare features are decided at the
    /// current state: by JCBB as [`observe`](Self::observe) does, or by individual ML
    /// one after another against the landmarks not yet taken — as the joint update mode
    /// decides; the sequential mode re-gates each feature after the previous ones'
    /// updates, which a read cannot. The filter is only read (the JCBB work counters
    /// included).
    ///
    /// # Errors
    /// [`SlamError::NonFinite`] for a non-finite range or bearing,
    /// [`SlamError::InvalidRange`] for a range ≤ 0.
    pub fn pair_features(&self, features: &[Feature]) -> Result<FramePairing> {
        for f in features {
            super::error::finite("range", f.range)?;
            super::error::finite("bearing", f.bearing)?;
            if f.range <= 0.0 {
                return Err(SlamError::InvalidRange { range: f.range });
            }
        }
        let known = |f: &Feature| f.id.filter(|&id| self.index_of(id).is_some());
        let jcbb =
            self.config.association.method == super::Association::Jcbb && features.iter().any(|f| f.id.is_none());
        let plan = jcbb.then(|| self.plan_joint_association(features));
        // The plan's landmarks are taken for the features it leaves to individual ML.
        let mut taken = plan.as_ref().map_or_else(|| vec![false; self.landmarks.len()], |p| p.claimed.clone());
        let mut landmarks = Vec::with_capacity(features.len());
        for (i, f) in features.iter().enumerate() {
            if f.id.is_some() {
                let id = known(f);
                if let Some(slot) = id.and_then(|id| self.index_of(id)) {
                    taken[slot] = true;
                }
                landmarks.push(id);
                continue;
            }
            let choice = match &plan {
                Some(p) => match p.pairing[i] {
                    Some(lin) => super::associate::Choice::Match(lin),
                    None if p.capped => self.associate(&f.z(), &taken),
                    None => super::associate::Choice::New,
                },
                None => self.associate(&f.z(), &taken),
            };
            landmarks.push(match choice {
                super::associate::Choice::Match(lin) => {
                    taken[lin.slot] = true;
                    Some(self.landmarks[lin.slot].id)
                }
                _ => None,
            });
        }
        Ok(FramePairing {
            landmarks,
            nodes: plan.as_ref().map_or(0, |p| p.nodes),
            capped: plan.as_ref().is_some_and(|p| p.capped),
        })
    }
}

/// What [`EkfSlam::pair_features`] found for a frame.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct FramePairing {
    /// Per feature: the landmark id it would update, or `None`.
    pub landmarks: Vec<Option<u32>>,
    /// JCBB's search nodes (0 with individual association or no bare feature).
    pub nodes: u32,
    /// JCBB's search reached the node cap.
    pub capped: bool,
}

/// The branch and bound's state over one frame.
struct Search<'a> {
    /// Per depth: the feature's index in the frame and its candidates (score, pairing).
    options: &'a [(usize, Vec<(f64, Linearized)>)],
    /// χ²(2k) for k = 1…depth.
    gates: &'a [f64],
    /// The least a pairing adds to the score: ln det Q with log det, else 0.
    per_pairing_bound: f64,
    use_log_det: bool,
    max_nodes: u32,
    factor: JointFactor,
    /// Per slot: paired in the current hypothesis.
    used: Vec<bool>,
    /// Per depth: the candidate chosen on the current path (`None`: unpaired).
    current: Vec<Option<usize>>,
    /// The current hypothesis's pairings, in depth order.
    stack: Vec<Linearized>,
    best: Vec<Option<usize>>,
    best_pairs: usize,
    best_score: f64,
    nodes: u32,
    capped: bool,
}

impl Search<'_> {
    /// Node at `depth` with the current hypothesis (its distance and log det so far).
    fn visit(&mut self, filter: &EkfSlam, depth: usize, distance: f64, log_det: f64, score: f64) {
        if self.nodes >= self.max_nodes {
            self.capped = true;
            return;
        }
        self.nodes += 1;
        let pairs = self.stack.len();
        if depth == self.options.len() {
            if pairs > self.best_pairs || (pairs == self.best_pairs && score < self.best_score) {
                self.best_pairs = pairs;
                self.best_score = score;
                self.best.copy_from_slice(&self.current);
            }
            return;
        }
        let options = &self.options[depth].1;
        for (c, (_, lin)) in options.iter().enumerate() {
            if self.capped {
                return;
            }
            if self.used[lin.slot] || !self.promising(depth + 1, pairs + 1, score + self.per_pairing_bound) {
                continue;
            }
            let Some((dd, dl)) = filter.extend_joint(&mut self.factor, &self.stack, lin) else { continue };
            let d2 = distance + dd;
            // d2 is finite: extend_joint refuses a non-finite increment.
            if d2 >= self.gates[pairs] {
                continue;
            }
            let ld = log_det + dl;
            let s = if self.use_log_det { d2 + ld } else { d2 };
            if !self.promising(depth + 1, pairs + 1, s) {
                continue;
            }
            self.used[lin.slot] = true;
            self.current[depth] = Some(c);
            self.stack.push(*lin);
            self.visit(filter, depth + 1, d2, ld, s);
            self.stack.pop();
            self.current[depth] = None;
            self.used[lin.slot] = false;
        }
        if !self.capped && self.promising(depth + 1, pairs, score) {
            self.visit(filter, depth + 1, distance, log_det, score);
        }
    }

    /// Can a hypothesis with `pairs` pairings and score `score` at `depth` still beat
    /// the best: more pairings, or as many and a smaller score even if every remaining
    /// feature is paired at the least cost a pairing can add?
    fn promising(&self, depth: usize, pairs: usize, score: f64) -> bool {
        let remaining = self.options.len() - depth;
        let most = pairs + remaining;
        most > self.best_pairs
            || (most == self.best_pairs && score + remaining as f64 * self.per_pairing_bound < self.best_score)
    }
}
