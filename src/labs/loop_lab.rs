//! w14.1, the loop lab: known correspondences, one lap after another, with the
//! "diagonal only" ablation.

use serde::Serialize;

use crate::filter::{Feature, SlamError};
use crate::labs::{claimed_map_sigma, filter_config, map_rmse_by_id, pose_array, pose_sigma};
use crate::sim::{Detection, Simulator, WorldConfig};
use crate::{EkfSlam, Event};

/// The loop lab's setup. `Default` is the chapter's: the apartment, the full covariance,
/// and the seed [`default_loop_seed`](crate::labs::default_loop_seed) (the smallest whose
/// one lap shows the numbers the chapter prints; the `Default` impl lives beside that rule
/// in `seed_pool.rs`, which runs loop labs to find it).
#[derive(Debug, Clone, PartialEq)]
pub struct LoopConfig {
    /// The world the robot drives in; its `straight_length_m` is the loop length.
    pub world: WorldConfig,
    /// Seed of the world's noise.
    pub seed: u64,
    /// The ablation: cut every off-diagonal block of Σ (pose–map and map–map) after
    /// every single observation update.
    pub diagonal_only: bool,
}

/// The lab after a call to [`LoopLab::step`]. Serialized camelCase.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct LoopSnapshot {
    /// Frames done.
    pub step: usize,
    /// Laps done along the path (fractional).
    pub laps: f64,
    /// The true pose (x, y, θ).
    pub true_pose: [f64; 3],
    /// μx, the estimated pose.
    pub pose: [f64; 3],
    /// Σxx, 3 × 3 row-major.
    #[cfg_attr(feature = "typescript", ts(as = "Vec<f64>"))]
    pub pose_covariance: [f64; 9],
    /// √((σx² + σy²)/2) (m).
    pub pose_sigma_m: f64,
    /// σθ = √Σxx(2, 2) (rad).
    pub heading_sigma_rad: f64,
    /// RMS over landmarks and coordinates of the marginal σ.
    pub claimed_map_sigma_m: f64,
    /// RMS over landmarks and coordinates of the estimate's error against the truth.
    pub map_rmse_m: f64,
    /// N, landmarks in the map.
    pub landmark_count: usize,
    /// Pose NEES against the true pose (NaN if Σxx is not positive definite).
    pub nees: f64,
    /// Σ entries written so far ([`EkfSlam::entries_touched`]).
    pub entries_touched: u64,
    /// Consecutive frames, up to this one, without a detection.
    pub blind_steps: usize,
    /// Frames whose observations the filter refused (its state was left unchanged).
    pub rejected_frames: usize,
    /// The last frame's detections (label = beacon index = landmark id).
    pub detections: Vec<Detection>,
    /// The filter's events over every frame of this call, in order.
    pub events: Vec<Event>,
}

/// w14.1, the loop lab: the robot drives the stadium lap after lap; the filter gets the
/// commanded (v, ω) and every detection with its true label (landmark id j is beacon j),
/// optionally with every off-diagonal block of Σ cut after each update (the ablation).
#[derive(Debug, Clone)]
pub struct LoopLab {
    config: LoopConfig,
    sim: Simulator,
    filter: EkfSlam,
    features: Vec<Feature>,
    blind_steps: usize,
    rejected_frames: usize,
}

impl LoopLab {
    /// The world at its start and a filter with an empty map ([`filter_config`]).
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] naming the first invalid world field; nothing is built.
    pub fn new(config: LoopConfig) -> Result<Self, SlamError> {
        let sim = Simulator::new(config.world.clone(), config.seed)?;
        let filter = EkfSlam::new(filter_config(&config.world))?;
        Ok(LoopLab { config, sim, filter, features: Vec::new(), blind_steps: 0, rejected_frames: 0 })
    }

    /// The lab's setup (with the ablation switch as it is now).
    pub fn config(&self) -> &LoopConfig {
        &self.config
    }
    /// The lab's filter.
    pub fn filter(&self) -> &EkfSlam {
        &self.filter
    }
    /// The true world: beacons (landmark id j is beacon j), path and true pose.
    pub fn world(&self) -> &Simulator {
        &self.sim
    }
    /// Whether the ablation is on.
    pub fn diagonal_only(&self) -> bool {
        self.config.diagonal_only
    }
    /// Switches the ablation for the frames to come (the correlations already cut stay cut).
    pub fn set_diagonal_only(&mut self, on: bool) {
        self.config.diagonal_only = on;
    }
    /// The map's per-coordinate RMS error against the true beacons.
    pub fn map_rmse(&self) -> f64 {
        map_rmse_by_id(&self.filter, self.sim.beacons())
    }

    /// Advances k frames (k = 0 just reads): the world moves, the filter predicts with
    /// the commanded (v, ω) and folds in the frame's detections with their true labels.
    /// A frame the filter refuses is counted in `rejected_frames`; `step` never panics.
    pub fn step(&mut self, k: usize) -> LoopSnapshot {
        let mut events = Vec::new();
        for _ in 0..k {
            self.one_frame(&mut events);
        }
        self.snapshot_with(events)
    }

    /// The current state, without advancing.
    pub fn snapshot(&self) -> LoopSnapshot {
        self.snapshot_with(Vec::new())
    }

    fn one_frame(&mut self, events: &mut Vec<Event>) {
        let frame = self.sim.step();
        self.features.clear();
        self.features.extend(
            frame.detections.iter().filter_map(|d| d.beacon.map(|b| Feature::known(d.range, d.bearing, b as u32))),
        );
        self.blind_steps = if self.features.is_empty() { self.blind_steps + 1 } else { 0 };
        if self.filter.predict(frame.v, frame.omega, frame.dt).is_err() {
            self.rejected_frames += 1;
            return;
        }
        if self.config.diagonal_only {
            // One update at a time, each followed by the cut, so that no update of the
            // frame sees a correlation the previous one created.
            self.filter.cut_correlations();
            for f in &self.features {
                match self.filter.observe(core::slice::from_ref(f)) {
                    Ok(ev) => events.extend(ev),
                    Err(_) => self.rejected_frames += 1,
                }
                self.filter.cut_correlations();
            }
        } else {
            match self.filter.observe(&self.features) {
                Ok(ev) => events.extend(ev),
                Err(_) => self.rejected_frames += 1,
            }
        }
    }

    fn snapshot_with(&self, events: Vec<Event>) -> LoopSnapshot {
        let truth = self.sim.true_pose();
        let sxx = self.filter.pose_covariance();
        let mut pose_covariance = [0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                pose_covariance[3 * i + j] = sxx[(i, j)];
            }
        }
        LoopSnapshot {
            step: self.sim.frame().step,
            laps: self.sim.laps(),
            true_pose: pose_array(&truth),
            pose: pose_array(&self.filter.pose()),
            pose_covariance,
            pose_sigma_m: pose_sigma(&self.filter),
            heading_sigma_rad: sxx[(2, 2)].sqrt(),
            claimed_map_sigma_m: claimed_map_sigma(&self.filter),
            map_rmse_m: self.map_rmse(),
            landmark_count: self.filter.landmark_count(),
            nees: self.filter.nees(&truth).unwrap_or(f64::NAN),
            entries_touched: self.filter.entries_touched(),
            blind_steps: self.blind_steps,
            rejected_frames: self.rejected_frames,
            detections: self.sim.frame().detections.clone(),
            events,
        }
    }
}
