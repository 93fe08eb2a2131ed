//! w14.4, the poisoned web: unknown correspondences. The filter sees bare (r, φ); the
//! lab keeps the detections' true labels to count what association got wrong.
//!
//! Bookkeeping, per the chapter's exercises 6 and 7:
//! - a landmark's **origin** is the true label of the detection whose feature gave it
//!   birth (`None` if clutter did);
//! - a **wrong association** is a `Matched` event whose detection's label differs from
//!   the matched landmark's origin (clutter matched to a beacon's landmark counts, and
//!   so does a beacon matched to a clutter-born landmark);
//! - a **false landmark** was born from clutter: its origin is `None`. That is what the
//!   provisional list exists to keep out of the map (exercise 7);
//! - a **duplicate** is a second (third, …) live landmark born from the same beacon: a
//!   beacon mapped twice (exercise 6), `Σ_b max(0, n_b − 1)` over beacons b with n_b the
//!   live landmarks whose origin is b, the first by slot not counted. The two counts never
//!   share a landmark: duplicates + false landmarks ≤ landmarks;
//! - an **unmapped beacon** has reached the filter in a detection, yet no live landmark
//!   was born from it (on the provisional list still, retired, or never born because its
//!   detections matched another beacon's landmark). Beside the duplicates it tells the
//!   two arms of exercise 6's U apart: a gate too small maps a beacon again (the map
//!   holds more landmarks than beacons, and each beacon has one), while a gate too large
//!   takes a beacon first seen near a neighbour's landmark for that landmark, so it is
//!   never born; the wrong updates pull the pose, and the neighbour's own detections stop
//!   gating to its landmark and map it a second time — a *swap*: as many landmarks as
//!   beacons, one beacon unmapped and one mapped twice.
//!
//! Both are judged by the true labels, not by where the landmarks sit: the chapter's
//! filter is overconfident (its map errors run at about twice the σ it claims, and grow
//! with the laps), so a test against the landmark's own marginal — "no beacon within
//! 3σ" — would call most of a correct map false and hide its duplicates, and a fixed
//! distance would do the same once the whole map has drifted.

use nalgebra::Vector2;
use serde::Serialize;

use crate::filter::{Association, AssociationConfig, Feature, SlamError};
use crate::labs::{filter_config, pose_array};
use crate::math::exp;
use crate::sim::{Detection, Simulator, WorldConfig};
use crate::{EkfSlam, Event};

/// The poisoned web's setup. `Default` is the chapter's: the apartment with 0.5 clutter
/// detections per frame, and the filter's default gates and policies.
#[derive(Debug, Clone, PartialEq)]
pub struct PoisonedConfig {
    /// The world the robot drives in (clutter included).
    pub world: WorldConfig,
    /// Seed of the world's noise, clutter and detection order.
    pub seed: u64,
    /// γ_gate as a χ²(2) value; the filter is configured by its probability 1 − e^(−γ/2).
    pub gate: f64,
    /// χ²_new = `new_over_gate` × γ_gate; the chapter's defaults give 13.816 / 9.210 = 1.5.
    pub new_over_gate: f64,
    /// Hold unmatched features on the provisional list before birth.
    pub provisional: bool,
    /// Rank hypotheses by π_k + log det S_k.
    pub use_log_det: bool,
    /// Individual ML (the chapter's) or joint compatibility (JCBB).
    pub association: Association,
}

impl Default for PoisonedConfig {
    fn default() -> Self {
        let assoc = AssociationConfig::default();
        let gate = crate::filter::chi2_quantile(2.0, assoc.gate_probability);
        let new = crate::filter::chi2_quantile(2.0, assoc.new_probability);
        PoisonedConfig {
            world: WorldConfig { clutter_rate: 0.5, ..WorldConfig::default() },
            seed: 1,
            gate,
            new_over_gate: new / gate,
            provisional: assoc.provisional,
            use_log_det: assoc.use_log_det,
            association: assoc.method,
        }
    }
}

impl PoisonedConfig {
    fn check_gates(&self) -> Result<(), SlamError> {
        let g = self.gate;
        if !(g.is_finite() && g > 0.0) {
            return Err(SlamError::InvalidConfig {
                field: "gate",
                reason: format!("must be a positive χ² value, got {g}"),
            });
        }
        let ratio = self.new_over_gate;
        if !(ratio.is_finite() && ratio > 1.0) {
            return Err(SlamError::InvalidConfig {
                field: "new_over_gate",
                reason: format!("χ²_new must lie above γ_gate: the ratio must exceed 1, got {ratio}"),
            });
        }
        Ok(())
    }

    /// Checks every field exactly as [`PoisonedWeb::new`] does (by building a lab at its
    /// start, which costs an empty filter and a simulator).
    ///
    /// # Errors
    /// As [`PoisonedWeb::new`].
    pub fn validate(&self) -> Result<(), SlamError> {
        PoisonedWeb::new(self.clone()).map(|_| ())
    }
}

/// The chapter's γ_gate as it prints it: the χ²(2) quantile of 0.99 (9.2103…) to two
/// decimals. It is the gate a reader types and the one F5 and exercise 6 sweep; the
/// filter's own default computes the quantile exactly ([`PoisonedConfig::default`]).
pub const CHAPTER_GATE: f64 = 9.21;

/// The probability p with χ²(2) quantile `g`: the χ²(2) CDF is 1 − e^(−g/2).
pub fn chi2_2_probability(g: f64) -> f64 {
    1.0 - exp(-0.5 * g)
}

/// One filter event with the true label of the detection behind it. Serialized as the
/// event's own keys (`kind`, …), then `beacon` (absent when `None`) and `wrong`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
pub struct WebEvent {
    /// What the filter did with the detection's feature (or a retirement).
    #[serde(flatten)]
    pub event: Event,
    /// The detection's true beacon (`None`: clutter; also `None` for `Retired`).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub beacon: Option<usize>,
    /// A wrong association (see the module docs).
    pub wrong: bool,
}

/// One live landmark, judged against the truth. Serialized camelCase, `origin` and
/// `nearestBeacon` absent when `None`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct LandmarkStatus {
    /// The landmark's id in the filter.
    pub id: u32,
    /// The beacon whose detection gave it birth (`None`: clutter).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub origin: Option<usize>,
    /// The true beacon nearest its estimate (`None` if the world has no beacon).
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub nearest_beacon: Option<usize>,
    /// Born from a beacon that an earlier live landmark (by slot) was born from too (see
    /// the module docs).
    pub duplicate: bool,
    /// Born from clutter (`origin` is `None`).
    pub false_landmark: bool,
    /// Its existence log-odds.
    pub existence: f64,
}

/// The lab after a call to [`PoisonedWeb::step`]. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct PoisonedSnapshot {
    /// Frames done.
    pub step: usize,
    /// Laps done along the path (fractional).
    pub laps: f64,
    /// The true pose (x, y, θ).
    pub true_pose: [f64; 3],
    /// μx, the estimated pose.
    pub pose: [f64; 3],
    /// γ_gate as the filter holds it.
    pub gate: f64,
    /// χ²_new as the filter holds it.
    pub new_threshold: f64,
    /// N, landmarks in the map.
    pub landmark_count: usize,
    /// Candidates on the provisional list.
    pub candidate_count: usize,
    /// Live duplicates now: landmarks born from a beacon that an earlier live landmark
    /// was born from too (see the module docs).
    pub duplicates: usize,
    /// Live false landmarks now: landmarks born from clutter.
    pub false_landmarks: usize,
    /// Beacons detected so far from which no live landmark was born (see the module docs):
    /// `unmapped.len()`.
    pub unmapped_beacons: usize,
    /// Those beacons, by index, in order.
    pub unmapped: Vec<usize>,
    /// Wrong associations since the start (see the module docs).
    pub wrong_associations: usize,
    /// Landmarks retired since the start.
    pub retirements: usize,
    /// Landmarks born since the start.
    pub births: usize,
    /// `Matched` events since the start.
    pub matches: usize,
    /// `Rejected` events since the start.
    pub rejections: usize,
    /// Frames whose observations the filter refused (its state was left unchanged).
    pub rejected_frames: usize,
    /// The last frame's detections with their true labels.
    pub detections: Vec<Detection>,
    /// Every event of this call, labelled.
    pub events: Vec<WebEvent>,
}

/// w14.4, the poisoned web: unknown correspondences in clutter. Each frame the filter
/// gets the detections as bare (r, φ) and associates them itself; the lab keeps their
/// true labels and counts duplicates, false landmarks and wrong associations.
#[derive(Debug, Clone)]
pub struct PoisonedWeb {
    config: PoisonedConfig,
    sim: Simulator,
    filter: EkfSlam,
    /// Origin beacon by landmark id (ids are assigned 0, 1, 2, … by the filter).
    origin: Vec<Option<usize>>,
    /// Beacons whose detections have reached the filter, by index.
    detected: Vec<bool>,
    features: Vec<Feature>,
    labels: Vec<Option<usize>>,
    wrong_associations: usize,
    retirements: usize,
    births: usize,
    matches: usize,
    rejections: usize,
    rejected_frames: usize,
}

impl PoisonedWeb {
    /// The world at its start and a filter with an empty map, configured from the world
    /// ([`filter_config`]) with the gates, provisional list, metric and association of
    /// `config`.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for a gate that is not a positive χ² value, a
    /// `new_over_gate` not above 1, or an invalid world; nothing is built.
    pub fn new(config: PoisonedConfig) -> Result<Self, SlamError> {
        config.check_gates()?;
        let (g, ratio) = (config.gate, config.new_over_gate);
        let mut fc = filter_config(&config.world);
        fc.association.gate_probability = chi2_2_probability(g);
        fc.association.new_probability = chi2_2_probability(ratio * g);
        fc.association.provisional = config.provisional;
        fc.association.use_log_det = config.use_log_det;
        fc.association.method = config.association;
        let filter = EkfSlam::new(fc)?;
        let sim = Simulator::new(config.world.clone(), config.seed)?;
        Ok(PoisonedWeb {
            detected: vec![false; config.world.beacons.len()],
            config,
            sim,
            filter,
            origin: Vec::new(),
            features: Vec::new(),
            labels: Vec::new(),
            wrong_associations: 0,
            retirements: 0,
            births: 0,
            matches: 0,
            rejections: 0,
            rejected_frames: 0,
        })
    }

    /// The lab's setup.
    pub fn config(&self) -> &PoisonedConfig {
        &self.config
    }
    /// The lab's filter.
    pub fn filter(&self) -> &EkfSlam {
        &self.filter
    }
    /// The true world: beacons, path, true pose and the last frame's labelled detections.
    pub fn world(&self) -> &Simulator {
        &self.sim
    }

    /// Advances k frames (k = 0 just reads) and returns the lab after them, with every
    /// event of the k frames labelled by the truth. A frame the filter refuses is
    /// counted in `rejected_frames`; `step` never panics.
    pub fn step(&mut self, k: usize) -> PoisonedSnapshot {
        let mut events = Vec::new();
        for _ in 0..k {
            self.one_frame(&mut events);
        }
        self.snapshot_with(events)
    }

    /// The current state, without advancing (no events).
    pub fn snapshot(&self) -> PoisonedSnapshot {
        self.snapshot_with(Vec::new())
    }

    fn one_frame(&mut self, out: &mut Vec<WebEvent>) {
        let frame = self.sim.step();
        self.features.clear();
        self.labels.clear();
        for d in &frame.detections {
            self.features.push(Feature::bare(d.range, d.bearing));
            self.labels.push(d.beacon);
        }
        if self.filter.predict(frame.v, frame.omega, frame.dt).is_err() {
            self.rejected_frames += 1;
            return;
        }
        let events = match self.filter.observe(&self.features) {
            Ok(e) => e,
            Err(_) => {
                self.rejected_frames += 1;
                return;
            }
        };
        for b in self.labels.iter().flatten() {
            self.detected[*b] = true;
        }
        for (i, ev) in events.into_iter().enumerate() {
            // One event per feature, in order, then the frame's retirements.
            let beacon = self.labels.get(i).copied().flatten();
            let mut wrong = false;
            match ev {
                Event::Born { landmark } => {
                    let id = landmark as usize;
                    if self.origin.len() <= id {
                        self.origin.resize(id + 1, None);
                    }
                    self.origin[id] = beacon;
                    self.births += 1;
                }
                Event::Matched { landmark, .. } => {
                    self.matches += 1;
                    let origin = self.origin.get(landmark as usize).copied().flatten();
                    wrong = origin != beacon;
                    if wrong {
                        self.wrong_associations += 1;
                    }
                }
                Event::Rejected { .. } => self.rejections += 1,
                Event::Retired { .. } => self.retirements += 1,
                // The lab's map cap (the default 2000) is far above what a lap creates; a
                // capped JCBB search is the filter's report, no detection's fate.
                Event::Candidate { .. } | Event::MapFull | Event::AssociationCapped { .. } => {}
            }
            out.push(WebEvent { event: ev, beacon, wrong });
        }
    }

    /// Every live landmark, by slot, judged against the true beacons.
    pub fn landmarks(&self) -> Vec<LandmarkStatus> {
        let beacons = self.sim.beacons();
        let ids = self.filter.landmark_ids();
        let mut mapped = vec![false; beacons.len()];
        let mut out = Vec::with_capacity(ids.len());
        for (j, id) in ids.into_iter().enumerate() {
            let m = self.filter.landmark_mean(j).unwrap_or_else(|_| Vector2::zeros());
            let mut nearest: Option<(usize, f64)> = None;
            for (b, p) in beacons.iter().enumerate() {
                let d2 = (m - Vector2::new(p[0], p[1])).norm_squared();
                if nearest.is_none_or(|(_, best)| d2 < best) {
                    nearest = Some((b, d2));
                }
            }
            let origin = self.origin.get(id as usize).copied().flatten();
            let duplicate = match origin {
                Some(b) => core::mem::replace(&mut mapped[b], true),
                None => false,
            };
            out.push(LandmarkStatus {
                id,
                origin,
                nearest_beacon: nearest.map(|(b, _)| b),
                duplicate,
                false_landmark: origin.is_none(),
                existence: self.filter.existence(j).unwrap_or(f64::NAN),
            });
        }
        out
    }

    fn snapshot_with(&self, events: Vec<WebEvent>) -> PoisonedSnapshot {
        let status = self.landmarks();
        let mapped = |b: usize| status.iter().any(|s| s.origin == Some(b));
        let unmapped: Vec<usize> = (0..self.detected.len()).filter(|&b| self.detected[b] && !mapped(b)).collect();
        PoisonedSnapshot {
            step: self.sim.frame().step,
            laps: self.sim.laps(),
            true_pose: pose_array(&self.sim.true_pose()),
            pose: pose_array(&self.filter.pose()),
            gate: self.filter.gate(),
            new_threshold: self.filter.new_threshold(),
            landmark_count: self.filter.landmark_count(),
            candidate_count: self.filter.candidates().len(),
            duplicates: status.iter().filter(|s| s.duplicate).count(),
            false_landmarks: status.iter().filter(|s| s.false_landmark).count(),
            unmapped_beacons: unmapped.len(),
            unmapped,
            wrong_associations: self.wrong_associations,
            retirements: self.retirements,
            births: self.births,
            matches: self.matches,
            rejections: self.rejections,
            rejected_frames: self.rejected_frames,
            detections: self.sim.frame().detections.clone(),
            events,
        }
    }
}
