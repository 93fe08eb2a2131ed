//! A plain snapshot of everything a filter is, for an exact export/import round trip.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::{packed_len, psd, Candidate, Config, EkfSlam, Landmark, PackedSymmetric, Result, SlamError};

/// One landmark's bookkeeping beside its μ and Σ entries. Serde form: camelCase keys.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct LandmarkState {
    /// The landmark's id.
    pub id: u32,
    /// Its existence log-odds o_j.
    pub existence: f64,
    /// Born by association (subject to existence bookkeeping and retirement).
    pub associated: bool,
    /// Its mean at birth (the first-estimates linearization point).
    pub first_estimate: [f64; 2],
}

/// Everything an [`EkfSlam`] holds. `EkfSlam::from_state(f.export_state())` is `f`,
/// bit for bit.
///
/// Serde form: camelCase keys in field order, every field required (the config's own
/// keys optional, see [`Config`]). With `serde_json` (which prints each f64 in its
/// shortest round-trip form and, with the crate's `float_roundtrip`, parses it back
/// exactly) a state survives a JSON round trip bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct FilterState {
    /// The configuration.
    pub config: Config,
    /// μ = [x y θ | m1x m1y | …], the heading wrapped to (−π, π].
    pub mean: Vec<f64>,
    /// Σ's packed lower triangle, row by row (`index(i, j) = i(i+1)/2 + j`, i ≥ j).
    /// In the filter's own error coordinates (Cov(ζ) for the right-invariant filter),
    /// as [`EkfSlam::packed_covariance`].
    pub covariance_packed: Vec<f64>,
    /// One entry per landmark, in slot order.
    pub landmarks: Vec<LandmarkState>,
    /// The provisional list.
    pub candidates: Vec<Candidate>,
    /// Frames observed so far.
    pub frame: u64,
    /// The id the next landmark born by association gets.
    pub next_auto_id: u32,
    /// The id the next provisional candidate gets.
    pub next_candidate_id: u32,
    /// The work counter ([`EkfSlam::entries_touched`]).
    pub entries_touched: u64,
    /// The pose's first estimate at the current time, x̂ₖ|ₖ₋₁ (first-estimates Jacobians).
    pub pose_first: [f64; 3],
}

fn invalid(reason: impl Into<String>) -> SlamError {
    SlamError::InvalidState { reason: reason.into() }
}

/// One candidate of a snapshot, against the snapshot's frame count and next candidate id
/// (see [`EkfSlam::from_state`]).
fn check_candidate(c: &Candidate, frame: u64, next_candidate_id: u32, window: u32) -> Result<()> {
    let bad = |why: String| Err(invalid(format!("candidate {}: {why}", c.id)));
    if c.position.iter().chain(c.covariance.iter()).any(|v| !v.is_finite()) {
        return bad("position and covariance must be finite".into());
    }
    // Ids count up from 0, wrapping at 2³²: a live candidate's id was issued before the next one.
    let age = next_candidate_id.wrapping_sub(c.id);
    if !(1..=1 << 31).contains(&age) {
        return bad(format!("its id was not issued before next_candidate_id = {next_candidate_id}"));
    }
    // A candidate from a later frame would underflow `frame − first_frame` at expiry.
    if c.sightings == 0 || c.first_frame > c.last_frame || c.last_frame > frame {
        return bad(format!("needs sightings ≥ 1 and first_frame ≤ last_frame ≤ frame ({frame})"));
    }
    if u64::from(c.sightings) > c.last_frame - c.first_frame + 1 {
        return bad(format!(
            "{} sightings between frames {} and {}: at most one per frame",
            c.sightings, c.first_frame, c.last_frame
        ));
    }
    if frame - c.first_frame >= u64::from(window) {
        return bad(format!(
            "first seen at frame {}, it expired {window} frames later (frame is {frame})",
            c.first_frame
        ));
    }
    let m = c.covariance;
    let (d0, d1) = (m[(0, 0)], m[(1, 1)]);
    // Exactly symmetric up to the rounding of the 2×2 products that form it.
    if (m[(0, 1)] - m[(1, 0)]).abs() > psd::TOLERANCE * (d0.abs() * d1.abs()).sqrt() {
        return bad(format!("its covariance is not symmetric ({:e} against {:e})", m[(0, 1)], m[(1, 0)]));
    }
    if let Err(d) = psd::check(&[d0, m[(1, 0)], d1], 2, psd::TOLERANCE) {
        return bad(format!("its covariance is not positive semi-definite: {d}"));
    }
    Ok(())
}

impl EkfSlam {
    /// Everything the filter holds, as a plain snapshot (scratch buffers excluded).
    pub fn export_state(&self) -> FilterState {
        FilterState {
            config: self.config.clone(),
            mean: self.mu.clone(),
            covariance_packed: self.sigma.as_packed().to_vec(),
            landmarks: self
                .landmarks
                .iter()
                .map(|l| LandmarkState {
                    id: l.id,
                    existence: l.existence,
                    associated: l.associated,
                    first_estimate: [l.first_estimate[0], l.first_estimate[1]],
                })
                .collect(),
            candidates: self.candidates.clone(),
            frame: self.frame,
            next_auto_id: self.next_auto_id,
            next_candidate_id: self.next_candidate_id,
            entries_touched: self.entries_touched,
            pose_first: [self.pose_first[0], self.pose_first[1], self.pose_first[2]],
        }
    }

    /// Rebuilds a filter from a snapshot, checking everything before anything is built.
    ///
    /// Checked, in this order (the first failure is the error): the config
    /// ([`Config::validate`]); the sizes — at most `max_landmarks` landmarks, `mean` of
    /// 3 + 2N entries, `covariance_packed` of its packed length — before anything
    /// proportional to them is allocated; every number finite; the headings of `mean` and
    /// `pose_first` wrapped to (−π, π]; every position of `mean` within `max_position`; landmark ids unique and below `next_auto_id`
    /// (or the exhausted state: id u32::MAX taken and `next_auto_id` saturated there);
    /// each existence within [`existence_floor`, `existence_max`]; each candidate's id
    /// unique and issued before `next_candidate_id` (ids count up, wrapping at 2³²), at
    /// least one sighting and at most one per frame since its first, first_frame ≤
    /// last_frame ≤ frame, not yet expired (frame − first_frame < `candidate_window`),
    /// its 2×2 covariance symmetric and positive semi-definite; and Σ the covariance
    /// invariant of [`psd`] (cost: the n³/6 of that check).
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for an invalid config,
    /// [`SlamError::CapacityExceeded`] for more landmarks than `max_landmarks`, and
    /// [`SlamError::InvalidState`] naming the first other inconsistency ("Σ is not
    /// positive semi-definite …: row 17: …"). Nothing is built on error.
    pub fn from_state(state: FilterState) -> Result<Self> {
        let mut f = EkfSlam::new(state.config)?;
        let n_lm = state.landmarks.len();
        if n_lm > f.config.max_landmarks {
            return Err(SlamError::CapacityExceeded { max_landmarks: f.config.max_landmarks, requested: n_lm });
        }
        let dim = 3 + 2 * n_lm;
        if state.mean.len() != dim {
            return Err(invalid(format!("mean has {} entries, {n_lm} landmarks need {dim}", state.mean.len())));
        }
        if state.covariance_packed.len() != packed_len(dim) {
            return Err(invalid(format!(
                "covariance_packed has {} entries, dimension {dim} needs {}",
                state.covariance_packed.len(),
                packed_len(dim)
            )));
        }
        if state.mean.iter().chain(&state.covariance_packed).chain(&state.pose_first).any(|v| !v.is_finite()) {
            return Err(invalid("mean, covariance_packed and pose_first must be finite"));
        }
        // The filter stores every angle wrapped to (−π, π]; an unwrapped heading would make
        // innovations and NEES wrap differently from a filter that produced it.
        for (what, theta) in [("heading", state.mean[2]), ("pose_first heading", state.pose_first[2])] {
            if !(theta > -core::f64::consts::PI && theta <= core::f64::consts::PI) {
                return Err(invalid(format!("{what} {theta} is not wrapped to (−π, π]")));
            }
        }
        let limit = f.config.max_position;
        if let Some((i, v)) = state.mean.iter().enumerate().find(|&(i, v)| i != 2 && v.abs() > limit) {
            return Err(invalid(format!("mean[{i}] = {v} is beyond max_position = {limit} m")));
        }
        let a = f.config.association;
        for l in &state.landmarks {
            if !l.existence.is_finite() || l.first_estimate.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!("landmark {}: existence and first_estimate must be finite", l.id)));
            }
            // Matches add up to existence_max at most; a landmark below the floor is retired.
            if !(l.existence >= a.existence_floor && l.existence <= a.existence_max) {
                return Err(invalid(format!(
                    "landmark {}: existence {} is outside [existence_floor, existence_max] = [{}, {}]",
                    l.id, l.existence, a.existence_floor, a.existence_max
                )));
            }
        }
        let mut ids: Vec<u32> = state.landmarks.iter().map(|l| l.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(invalid(format!("landmark ids must be unique: {} appears twice", w[0])));
        }
        // …except in the exhausted state a filter reaches by itself: id u32::MAX taken and
        // next_auto_id saturated at it (observe then refuses bare features).
        let exhausted = ids.last() == Some(&u32::MAX) && state.next_auto_id == u32::MAX;
        if let Some(&m) = ids.last().filter(|&&m| m >= state.next_auto_id && !exhausted) {
            return Err(invalid(format!("next_auto_id must exceed every landmark id: {} ≤ {m}", state.next_auto_id)));
        }
        let mut candidate_ids: Vec<u32> = state.candidates.iter().map(|c| c.id).collect();
        candidate_ids.sort_unstable();
        if let Some(w) = candidate_ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(invalid(format!("candidate ids must be unique: {} appears twice", w[0])));
        }
        for c in &state.candidates {
            check_candidate(c, state.frame, state.next_candidate_id, a.candidate_window)?;
        }
        psd::check(&state.covariance_packed, dim, psd::TOLERANCE)
            .map_err(|d| invalid(format!("Σ is not positive semi-definite within τ = {:e}: {d}", psd::TOLERANCE)))?;
        let sigma =
            PackedSymmetric::from_packed(dim, state.covariance_packed).ok_or_else(|| invalid("covariance size"))?;
        f.mu = state.mean;
        f.sigma = sigma;
        f.landmarks = state
            .landmarks
            .iter()
            .map(|l| Landmark {
                id: l.id,
                existence: l.existence,
                associated: l.associated,
                first_estimate: Vector2::new(l.first_estimate[0], l.first_estimate[1]),
            })
            .collect();
        f.candidates = state.candidates;
        f.frame = state.frame;
        f.next_auto_id = state.next_auto_id;
        f.next_candidate_id = state.next_candidate_id;
        f.entries_touched = state.entries_touched;
        f.pose_first = nalgebra::Vector3::from(state.pose_first);
        Ok(f)
    }
}
