//! Association (D5): gating and ranking of a bare feature against the map, the
//! provisional list and the births it promotes, which landmarks are expected in view,
//! and the existence log-odds that retire the ones repeatedly missed.

use nalgebra::{Cholesky, Vector2};

use super::correct::Linearized;
use super::models::inverse_measurement;
use super::{psd, Candidate, EkfSlam, Event};
use crate::math::ln;

impl EkfSlam {
    /// ML association of a bare feature (D5): among landmarks not yet matched in this
    /// frame whose π_k lies inside γ_gate, the one with the smallest π_k (+ log det S_k).
    pub(super) fn associate(&self, z: &Vector2<f64>, matched: &[bool]) -> Choice {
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
            Some((_, lin)) => Choice::Match(lin),
            None if min_pi < self.new_threshold => Choice::Reject(min_pi),
            None => Choice::New,
        }
    }

    /// A bare feature that joint association left unpaired takes the path of one that
    /// gated to nothing: rejected if its smallest π over the landmarks not `excluded`
    /// lies below χ²_new, new otherwise.
    pub(super) fn unpaired(&self, z: &Vector2<f64>, excluded: &[bool]) -> Choice {
        let min_pi = (0..self.landmarks.len())
            .filter(|&slot| !excluded[slot])
            .filter_map(|slot| self.linearize(slot, z))
            .fold(f64::INFINITY, |m, lin| m.min(lin.nis));
        if min_pi < self.new_threshold {
            Choice::Reject(min_pi)
        } else {
            Choice::New
        }
    }

    /// A landmark born by association from a feature, with the next automatic id — or, in
    /// a full map, [`Event::MapFull`] and nothing changed. Full counts the room kept for
    /// the frame's new ids not yet born: they were validated against it.
    fn associated_birth(&mut self, z: &Vector2<f64>, matched: &mut Vec<bool>) -> Event {
        if self.landmarks.len() + self.reserved_births >= self.config.max_landmarks {
            return Event::MapFull;
        }
        let id = self.next_auto_id;
        matched.push(true);
        self.birth(id, z, true)
    }

    /// A feature that gated to nothing: a candidate on the provisional list, or — with
    /// the list off, or on its `promote_after`-th consistent sighting — a new landmark.
    pub(super) fn provisional(&mut self, z: &Vector2<f64>, matched: &mut Vec<bool>) -> Event {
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
                        let cov = 0.5 * (cov + cov.transpose());
                        let position = cov * (ia * c.position + ib * inv.landmark);
                        // Inverting near-singular 2×2 blocks can return garbage: keep the
                        // candidate as it was unless the fusion is a finite covariance.
                        let packed = [cov[(0, 0)], cov[(1, 0)], cov[(1, 1)]];
                        if position.iter().all(|v| v.is_finite()) && psd::check(&packed, 2, psd::TOLERANCE).is_ok() {
                            c.position = position;
                            c.covariance = cov;
                        }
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
    pub(super) fn existence_and_retirement(&mut self, before: usize, matched: &[bool], events: &mut Vec<Event>) {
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

/// What individual association decided for one bare feature.
pub(super) enum Choice {
    /// Update this landmark.
    Match(Linearized),
    /// Between the gates: discard, with the smallest π.
    Reject(f64),
    /// Beyond χ²_new from every landmark: the provisional list (or birth).
    New,
}
