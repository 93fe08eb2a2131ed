//! One sensor frame: validation of the whole frame first, then its features folded in
//! one after another ([`UpdateMode::Sequential`]) or in one stacked update
//! ([`UpdateMode::Joint`]), then existence and retirement (D5).
//!
//! With [`Association::Jcbb`] the frame's bare features are paired first, all at once at
//! the frame's prior state (`jcbb.rs`); each fold then updates with those pairings, and
//! every bare feature left unpaired takes the individual path of one that gated to
//! nothing (rejection or the provisional list) — or, when the search reached its node
//! cap, individual ML. The sequential fold folds the pairings (and the features with
//! ids) first, in the frame's order, then the unpaired features: their test against
//! χ²_new and their birth see every pairing's update. The joint fold tests them at the
//! frame's prior and gives birth after its one update. In both, an unpaired feature is
//! tested against the landmarks no pairing of the frame claims, whatever the order of
//! the features (individual ML tests a feature against the landmarks not matched before
//! it in the frame). Events stay in the frame's order.
//!
//! What goes in is a [`Feature`] per detection; what comes out, an [`Event`] per feature
//! (and per retired landmark): both are defined in `frame.rs`, below every module that
//! reads or writes them.

use super::associate::Choice;
use super::correct::Linearized;
use super::error::finite;
use super::frame::{Event, Feature};
use super::jcbb::FramePlan;
use super::models::inverse_measurement;
use super::{Association, EkfSlam, Result, SlamError, UpdateMode};

/// The landmarks a bare feature may not be paired with: those matched so far in the
/// frame and, with a joint plan, those the plan gives to other features.
fn taken(matched: &[bool], plan: Option<&FramePlan>) -> Vec<bool> {
    let mut t = matched.to_vec();
    if let Some(p) = plan {
        for (t, &c) in t.iter_mut().zip(&p.claimed) {
            *t |= c;
        }
    }
    t
}

impl EkfSlam {
    /// Folds in one sensor frame. Call it once per frame, also with no features: a
    /// landmark that should have been seen and was not loses existence evidence.
    ///
    /// Returns one event per feature, in order; then, with [`Association::Jcbb`] and only
    /// if the search reached its node cap, one [`Event::AssociationCapped`]; then one
    /// `Retired` event per landmark retired at the end of the frame.
    ///
    /// Validation comes first; on error nothing has changed (not even the frame count).
    /// A bare feature that would create a landmark in a full map is no error: its event
    /// is [`Event::MapFull`].
    ///
    /// # Errors
    /// - [`SlamError::NonFinite`]: a non-finite range or bearing, or a feature that would
    ///   create a landmark whose mean or covariance overflows (an absurd range);
    /// - [`SlamError::InvalidRange`]: a range ≤ 0;
    /// - [`SlamError::Implausible`]: a range beyond `max_measurement_range`, or a feature
    ///   that would create a landmark beyond `max_position`;
    /// - [`SlamError::CapacityExceeded`]: the new ids the frame names would pass
    ///   `max_landmarks`;
    /// - [`SlamError::InvalidState`]: a bare feature while no automatic id is left (a
    ///   caller has named id `u32::MAX`);
    /// - [`SlamError::NotPositiveDefinite`]: a known landmark's innovation covariance S is
    ///   not positive definite, or the landmark sits on the robot.
    pub fn observe(&mut self, features: &[Feature]) -> Result<Vec<Event>> {
        self.reserved_births = self.validate_frame(features)?;
        self.frame += 1;
        let before = self.landmarks.len();
        let mut events = vec![Event::Rejected { nis: f64::NAN }; features.len()];
        let mut matched = vec![false; self.landmarks.len()];
        let plan = (self.config.association.method == Association::Jcbb && features.iter().any(|f| f.id.is_none()))
            .then(|| self.plan_joint_association(features));
        if let Some(p) = &plan {
            self.count_search(p);
        }
        match self.config.update_mode {
            UpdateMode::Sequential => {
                // With a plan, the features it leaves unpaired are decided after every
                // pairing has been folded in: their test against χ²_new and their birth
                // see all of the frame's pairings.
                let unpaired =
                    |i: usize| plan.as_ref().is_some_and(|p| features[i].id.is_none() && p.pairing[i].is_none());
                for pass in [false, true] {
                    for (i, (f, ev)) in features.iter().zip(events.iter_mut()).enumerate() {
                        if unpaired(i) == pass {
                            *ev = self.fold_sequential(i, f, &mut matched, plan.as_ref());
                        }
                    }
                }
            }
            UpdateMode::Joint => self.fold_joint(features, &mut events, &mut matched, plan.as_ref()),
        }
        if let Some(p) = plan.as_ref().filter(|p| p.capped) {
            events.push(Event::AssociationCapped { nodes: p.nodes, kept: p.kept });
        }
        debug_assert_eq!(self.reserved_births, 0, "every new id of the frame is born");
        self.reserved_births = 0;
        self.existence_and_retirement(before, &matched, &mut events);
        self.candidates.retain(|c| self.frame - c.first_frame < self.config.association.candidate_window as u64);
        Ok(events)
    }

    /// A feature's own checks: finite, 0 < r ≤ `max_measurement_range`.
    pub(super) fn check_feature(&self, f: &Feature) -> Result<()> {
        finite("range", f.range)?;
        finite("bearing", f.bearing)?;
        if f.range <= 0.0 {
            return Err(SlamError::InvalidRange { range: f.range });
        }
        let limit = self.config.max_measurement_range;
        if f.range > limit {
            return Err(SlamError::Implausible {
                what: "r",
                value: f.range,
                field: "max_measurement_range",
                limit,
                unit: "m",
            });
        }
        Ok(())
    }

    /// Checks the whole frame before anything changes; returns how many new ids it names
    /// (the births the map must keep room for).
    fn validate_frame(&self, features: &[Feature]) -> Result<usize> {
        for f in features {
            self.check_feature(f)?;
        }
        let mut new_ids: Vec<u32> =
            features.iter().filter_map(|f| f.id).filter(|&id| self.index_of(id).is_none()).collect();
        new_ids.sort_unstable();
        new_ids.dedup();
        let bare = features.iter().filter(|f| f.id.is_none()).count();
        // Only the births the caller asks for by id count: a bare feature's birth is the
        // filter's decision, and in a map full — counting the room these new ids keep —
        // it is skipped (Event::MapFull).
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
        let q = self.config.noise.measurement_covariance();
        for f in features.iter().filter(|f| f.id.is_none_or(|id| self.index_of(id).is_none())) {
            let inv = inverse_measurement(&self.pose(), f.range, f.bearing);
            let sjj = inv.g_x * self.pose_block() * inv.g_x.transpose() + inv.g_z * q * inv.g_z.transpose();
            if let Some(&x) = inv.landmark.iter().chain(sjj.iter()).find(|x| !x.is_finite()) {
                return Err(SlamError::NonFinite {
                    what: "the covariance of the landmark this feature would create",
                    value: x,
                });
            }
            let limit = self.config.max_position;
            for (what, value) in [
                ("the x of the landmark it would create", inv.landmark[0]),
                ("the y of the landmark it would create", inv.landmark[1]),
            ] {
                if value.abs() > limit {
                    return Err(SlamError::Implausible { what, value, field: "max_position", limit, unit: "m" });
                }
            }
            // A bare feature may instead go to the provisional list, whose covariance is
            // taken in ordinary coordinates (for the invariant filter: T Σ_ζ Tᵀ, whose
            // lever arms are the positions).
            if f.id.is_none() && self.config.association.provisional {
                let c = inv.g_x * self.pose_covariance() * inv.g_x.transpose() + inv.g_z * q * inv.g_z.transpose();
                if let Some(&x) = c.iter().find(|x| !x.is_finite()) {
                    return Err(SlamError::NonFinite {
                        what: "the covariance of the candidate this feature would create",
                        value: x,
                    });
                }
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
        Ok(new_ids.len())
    }

    /// Folds feature `i` of the frame in; `plan` is the frame's joint association, if any.
    fn fold_sequential(&mut self, i: usize, f: &Feature, matched: &mut Vec<bool>, plan: Option<&FramePlan>) -> Event {
        let z = f.z();
        match f.id {
            Some(id) => match self.index_of(id) {
                Some(slot) => match self.linearize(slot, &z) {
                    Some(lin) if self.apply_update(&lin) => {
                        matched[slot] = true;
                        Event::Matched { landmark: id, nis: lin.nis }
                    }
                    // Validation found S positive definite at the frame's start; an
                    // earlier update of this frame made it otherwise, or Σ is too
                    // ill-conditioned for this correction. Dropping the feature keeps the
                    // filter whole.
                    _ => Event::Rejected { nis: f64::INFINITY },
                },
                None => {
                    matched.push(true);
                    self.reserved_births -= 1;
                    self.birth(id, &z, false)
                }
            },
            None => match self.choose(i, &z, matched, plan) {
                // A joint pairing is re-linearized at the current state, like every
                // sequential update; S can have stopped being positive definite, and a
                // correction that would leave Σ indefinite is refused whole.
                Choice::Match(paired) => match self.linearize(paired.slot, &z) {
                    Some(lin) if self.apply_update(&lin) => {
                        matched[lin.slot] = true;
                        Event::Matched { landmark: self.landmarks[lin.slot].id, nis: lin.nis }
                    }
                    _ => Event::Rejected { nis: f64::INFINITY },
                },
                Choice::Reject(nis) => Event::Rejected { nis },
                Choice::New => self.provisional(&z, matched),
            },
        }
    }

    /// What becomes of bare feature `i`: individual ML without a plan (or, when the
    /// plan's search was capped, for a feature it did not pair); otherwise the plan's
    /// pairing, or the unpaired path.
    fn choose(&self, i: usize, z: &nalgebra::Vector2<f64>, matched: &[bool], plan: Option<&FramePlan>) -> Choice {
        match plan {
            None => self.associate(z, matched),
            Some(p) => match p.pairing[i] {
                Some(lin) => Choice::Match(lin),
                None if p.capped => self.associate(z, &taken(matched, plan)),
                None => self.unpaired(z, &taken(matched, plan)),
            },
        }
    }

    fn fold_joint(
        &mut self,
        features: &[Feature],
        events: &mut [Event],
        matched: &mut Vec<bool>,
        plan: Option<&FramePlan>,
    ) {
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
                // Every linearization of the stacked update is at the frame's prior, where
                // the plan's pairings were linearized too.
                None => match self.choose(i, &z, matched, plan) {
                    Choice::Match(lin) => {
                        matched[lin.slot] = true;
                        lins.push((i, lin));
                    }
                    Choice::Reject(nis) => events[i] = Event::Rejected { nis },
                    Choice::New => later.push((i, None)),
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
                Some(_) => self.fold_sequential(i, f, matched, None),
                None => self.provisional(&f.z(), matched),
            };
        }
    }
}
