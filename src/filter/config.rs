//! The filter's configuration, with the chapter's defaults.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::error::{finite, Result, SlamError};
pub use super::models::NoiseConfig;

/// Where the filter linearizes its models — the seam the chapter's first exit
/// ("better linearization") plugs into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
#[non_exhaustive]
pub enum Linearization {
    /// Jacobians at the current estimate: the textbook EKF.
    #[default]
    Standard,
    /// First-estimates Jacobians (Huang, Mourikis & Roumeliotis): landmark Jacobians at
    /// each landmark's first estimate, pose Jacobians at the pose's prediction x̂ₖ|ₖ₋₁.
    FirstEstimates,
    /// The right-invariant EKF on SE₁₊ₙ(2) (Barrau & Bonnabel): Σ is kept in the
    /// invariant error coordinates; every covariance accessor returns ordinary ones.
    RightInvariant,
}

/// How the observations of one frame are folded in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum UpdateMode {
    /// One after another, each against the Σ the previous one produced (the chapter's
    /// Table 10.1, re-linearizing between observations).
    #[default]
    Sequential,
    /// All matched observations of a frame in one stacked update (2k×2k S, one pass
    /// over Σ), every Jacobian taken at the frame's prior estimate.
    Joint,
}

/// Which rule pairs a frame's bare features with the map (D5).
///
/// Serde form (the flat config's `association`): `"individual"` or `"jcbb"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Association {
    /// The chapter's rule: each feature on its own, the gated landmark of smallest π_k
    /// (+ log det S_k), one after another in the frame's order.
    #[default]
    Individual,
    /// Joint compatibility branch and bound (Neira & Tardós, IEEE T-RA 2001): the
    /// frame's bare features are paired all at once, by the hypothesis with the most
    /// pairings whose stacked innovation lies inside the χ²(2k) gate with its full
    /// covariance, the smallest joint distance (+ log det) among those (see
    /// `jcbb.rs`). Bounded by [`AssociationConfig::jcbb_max_nodes`].
    Jcbb,
}

/// The range-limited, field-of-view-limited detector the filter expects, used to decide
/// which landmarks should have been seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorConfig {
    /// Maximum detection range (m).
    pub max_range: f64,
    /// Full field of view (rad), centred on the heading; 2π is omnidirectional.
    pub field_of_view: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        SensorConfig { max_range: 3.0, field_of_view: core::f64::consts::PI }
    }
}

/// Unknown-correspondence association (D5): gates, the provisional list, existence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AssociationConfig {
    /// Probability whose χ²(2) quantile is γ_gate (0.99 → 9.210).
    pub gate_probability: f64,
    /// Probability whose χ²(2) quantile is χ²_new (0.999 → 13.816).
    pub new_probability: f64,
    /// Rank hypotheses by π_k + log det S_k (the full negative log-likelihood) instead
    /// of π_k alone.
    pub use_log_det: bool,
    /// Hold unmatched features on a provisional list before birth.
    pub provisional: bool,
    /// Consistent sightings needed to promote a candidate.
    pub promote_after: u32,
    /// Frames within which a candidate must collect its sightings; older ones expire.
    pub candidate_window: u32,
    /// Existence log-odds given to a newborn landmark.
    pub existence_initial: f64,
    /// Δ⁺, added when a landmark is matched.
    pub existence_hit: f64,
    /// Δ⁻, subtracted when a landmark was expected in view and not matched.
    pub existence_miss: f64,
    /// Log-odds are capped here, so retirement takes a bounded number of misses.
    pub existence_max: f64,
    /// Below this floor a landmark is retired.
    pub existence_floor: f64,
    /// A landmark counts as expected in view only this far inside the range limit (m)…
    pub view_margin_range: f64,
    /// …and this far inside the field of view's edges (rad).
    pub view_margin_angle: f64,
    /// How a frame's bare features are paired with the map: one by one, or jointly.
    pub method: Association,
    /// [`Association::Jcbb`] only: the most search nodes (partial hypotheses) one frame
    /// may explore, at least 1. When a frame reaches it, the search stops, the best
    /// jointly compatible hypothesis found so far is kept, the frame's other bare
    /// features are associated individually, and the frame's events include
    /// [`Event::AssociationCapped`](super::Event::AssociationCapped).
    pub jcbb_max_nodes: u32,
}

impl Default for AssociationConfig {
    fn default() -> Self {
        AssociationConfig {
            gate_probability: 0.99,
            new_probability: 0.999,
            use_log_det: true,
            provisional: true,
            promote_after: 3,
            candidate_window: 10,
            existence_initial: 1.0,
            existence_hit: 0.5,
            existence_miss: 0.4,
            existence_max: 3.0,
            existence_floor: -1.0,
            view_margin_range: 0.3,
            view_margin_angle: 0.15,
            method: Association::Individual,
            jcbb_max_nodes: 10_000,
        }
    }
}

/// Everything a filter is built from. `Config::default()` is the chapter's lab.
///
/// Its serde form is one flat object of camelCase keys (`sigmaR`, `gateProbability`,
/// `metric`, …; matrices row-major), every key optional when read: see
/// `serde_form.rs`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "super::serde_form::FlatConfig", into = "super::serde_form::FlatConfig")]
pub struct Config {
    /// The noise the filter assumes: odometry (R_t) and the sensor (Q).
    pub noise: NoiseConfig,
    /// The detector, for which landmarks count as expected in view.
    pub sensor: SensorConfig,
    /// Gates, the provisional list and existence (D5).
    pub association: AssociationConfig,
    /// μ₀'s pose; the chapter starts at the origin, which defines the world frame.
    pub initial_pose: Vector3<f64>,
    /// Σxx,0; the chapter's lab uses diag(0.05², 0.05², 0.02²).
    pub initial_covariance: Matrix3<f64>,
    /// Hard cap on N, checked before anything is allocated: a frame naming new ids beyond
    /// it is refused; a bare feature whose birth would pass it is skipped (`Event::MapFull`).
    pub max_landmarks: usize,
    /// Largest accepted dt (s); anything longer is taken for a caller's unit error.
    pub max_dt: f64,
    /// Largest plausible speed |v| (m/s): [`EkfSlam::predict`](super::EkfSlam::predict)
    /// refuses a faster control, before anything changes. Default 50 m/s (180 km/h),
    /// far above the chapter's robot (about 1 m/s) and the UTIAS run (0.09 m/s): it catches
    /// unit errors (mm/s for m/s) and garbage, not driving.
    pub max_speed: f64,
    /// Largest plausible turn rate |ω| (rad/s): `predict` refuses a faster turn, before
    /// anything changes. Default 50 rad/s (8 turns a second), far above the chapter's
    /// robot (about 0.5 rad/s in its half turns) and the UTIAS run (0.57 rad/s); a turn
    /// rate in degrees per second, or 10⁹ rad/s, is refused instead of blowing the
    /// heading variance up to 10¹².
    pub max_turn_rate: f64,
    /// Largest plausible measured range (m): [`EkfSlam::observe`](super::EkfSlam::observe)
    /// refuses a frame with a longer range (it is not clamped), before anything changes.
    /// At least `sensor.max_range`. Default 1000 m, far above the chapter's detector (3 m)
    /// and the UTIAS run's longest range (8.1 m).
    pub max_measurement_range: f64,
    /// Largest plausible |x| and |y| of every position the filter holds, the robot's and
    /// the landmarks' (m): the initial pose must lie within it, `predict` refuses a step
    /// that would leave it and `observe` a feature that would create a landmark beyond
    /// it, before anything changes; an observation whose correction would move a
    /// position beyond it is dropped (`Event::Rejected` with nis ∞). Default 100 km, far
    /// beyond any room the chapter drives in (the UTIAS arena is 8 m across). Past it f64
    /// positions lose the centimetres the filter resolves, and the right-invariant
    /// filter's lever arms (the positions themselves) make Σ hopelessly ill-conditioned.
    pub max_position: f64,
    /// Where the Jacobians are evaluated (the chapter's first exit).
    pub linearization: Linearization,
    /// How the observations of one frame are folded in.
    pub update_mode: UpdateMode,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            noise: NoiseConfig::default(),
            sensor: SensorConfig::default(),
            association: AssociationConfig::default(),
            initial_pose: Vector3::zeros(),
            initial_covariance: Matrix3::from_diagonal(&Vector3::new(
                0.05f64.powi(2),
                0.05f64.powi(2),
                0.02f64.powi(2),
            )),
            max_landmarks: 2000,
            max_dt: 10.0,
            max_speed: 50.0,
            max_turn_rate: 50.0,
            max_measurement_range: 1000.0,
            max_position: 1e5,
            linearization: Linearization::Standard,
            update_mode: UpdateMode::Sequential,
        }
    }
}

/// The smallest plausible sensor standard deviation, σ_r in m and σ_φ in rad: 10⁻⁶ (a
/// micrometre, a fifth of an arc-second), far below any range–bearing sensor (the
/// chapter's is 0.1 m and 0.05 rad). [`Config::validate`] refuses less.
pub const MIN_SENSOR_SIGMA: f64 = 1e-6;

/// The χ² quantile with `dof` degrees of freedom at probability `p` (see
/// [`crate::stats::chi2_quantile`]); NaN for dof ≤ 0 or p outside [0, 1].
pub fn chi2_quantile(dof: f64, p: f64) -> f64 {
    crate::stats::chi2_quantile(dof, p)
}

fn positive(field: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SlamError::InvalidConfig { field, reason: format!("must be a positive finite number, got {v}") })
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(SlamError::InvalidConfig { field, reason: format!("must be a non-negative finite number, got {v}") })
    }
}

fn probability(field: &'static str, p: f64) -> Result<()> {
    if p.is_finite() && p > 0.0 && p < 1.0 {
        Ok(())
    } else {
        Err(SlamError::InvalidConfig { field, reason: format!("must be a probability in (0, 1), got {p}") })
    }
}

impl Config {
    /// Checks every field; the filter refuses to exist with an invalid config.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] naming the first field out of its domain
    /// (noise and ranges positive or non-negative and finite, σ_r and σ_φ at least
    /// [`MIN_SENSOR_SIGMA`], probabilities in (0, 1)
    /// with gate below new, `jcbb_max_nodes` at least 1, existence_floor < existence_initial ≤ existence_max, Σxx,0
    /// finite, exactly symmetric and positive semi-definite, Σ at `max_landmarks`
    /// addressable, `max_dt`, `max_speed`, `max_turn_rate`, `max_measurement_range` and
    /// `max_position` positive and finite, `max_measurement_range` ≥ `max_range`, the
    /// initial position within `max_position`, Σxx,0's variances at most max_position²
    /// for x and y and π² for θ).
    pub fn validate(&self) -> Result<()> {
        let n = &self.noise;
        non_negative("along_track", n.along_track)?;
        non_negative("cross_track", n.cross_track)?;
        non_negative("heading_per_metre", n.heading_per_metre)?;
        non_negative("heading_per_radian", n.heading_per_radian)?;
        // A sensor more precise than this makes a correction cut a variance by a factor
        // near 1/ε: Q must be a covariance the update can add, not (numerically) zero.
        for (field, v) in [("sigma_r", n.sigma_r), ("sigma_phi", n.sigma_phi)] {
            positive(field, v)?;
            if v < MIN_SENSOR_SIGMA {
                return Err(SlamError::InvalidConfig {
                    field,
                    reason: format!("must be at least {MIN_SENSOR_SIGMA:e}, got {v:e}"),
                });
            }
        }
        positive("max_range", self.sensor.max_range)?;
        let fov = self.sensor.field_of_view;
        if !(fov.is_finite() && fov > 0.0 && fov <= 2.0 * core::f64::consts::PI) {
            return Err(SlamError::InvalidConfig {
                field: "field_of_view",
                reason: format!("must be in (0, 2π], got {fov}"),
            });
        }
        let a = &self.association;
        probability("gate_probability", a.gate_probability)?;
        probability("new_probability", a.new_probability)?;
        if a.gate_probability >= a.new_probability {
            return Err(SlamError::InvalidConfig {
                field: "gate_probability",
                reason: format!(
                    "γ_gate must lie below χ²_new: gate_probability {} ≥ new_probability {}",
                    a.gate_probability, a.new_probability
                ),
            });
        }
        if a.promote_after == 0 {
            return Err(SlamError::InvalidConfig { field: "promote_after", reason: "must be at least 1".into() });
        }
        if a.candidate_window == 0 {
            return Err(SlamError::InvalidConfig { field: "candidate_window", reason: "must be at least 1".into() });
        }
        if a.jcbb_max_nodes == 0 {
            return Err(SlamError::InvalidConfig { field: "jcbb_max_nodes", reason: "must be at least 1".into() });
        }
        for (field, v) in [
            ("existence_initial", a.existence_initial),
            ("existence_max", a.existence_max),
            ("existence_floor", a.existence_floor),
        ] {
            finite(field, v)
                .map_err(|_| SlamError::InvalidConfig { field, reason: format!("must be finite, got {v}") })?;
        }
        non_negative("existence_hit", a.existence_hit)?;
        non_negative("existence_miss", a.existence_miss)?;
        non_negative("view_margin_range", a.view_margin_range)?;
        non_negative("view_margin_angle", a.view_margin_angle)?;
        if !(a.existence_floor < a.existence_initial && a.existence_initial <= a.existence_max) {
            return Err(SlamError::InvalidConfig {
                field: "existence_initial",
                reason: format!(
                    "needs existence_floor < existence_initial ≤ existence_max, got {} < {} ≤ {}",
                    a.existence_floor, a.existence_initial, a.existence_max
                ),
            });
        }
        if self.initial_pose.iter().any(|v| !v.is_finite()) {
            return Err(SlamError::InvalidConfig { field: "initial_pose", reason: "must be finite".into() });
        }
        positive("max_position", self.max_position)?;
        if self.initial_pose[0].abs() > self.max_position || self.initial_pose[1].abs() > self.max_position {
            return Err(SlamError::InvalidConfig {
                field: "initial_pose",
                reason: format!(
                    "|x| and |y| must be at most max_position = {} m, got ({}, {})",
                    self.max_position, self.initial_pose[0], self.initial_pose[1]
                ),
            });
        }
        let c = &self.initial_covariance;
        if c.iter().any(|v| !v.is_finite()) || (c - c.transpose()).abs().max() > 0.0 {
            return Err(SlamError::InvalidConfig {
                field: "initial_covariance",
                reason: "must be a finite, exactly symmetric 3×3 matrix".into(),
            });
        }
        if c.symmetric_eigenvalues().min() < 0.0 {
            return Err(SlamError::InvalidConfig {
                field: "initial_covariance",
                reason: "must be positive semi-definite".into(),
            });
        }
        let (pos, heading) = (self.max_position * self.max_position, core::f64::consts::PI.powi(2));
        if c[(0, 0)] > pos || c[(1, 1)] > pos || c[(2, 2)] > heading {
            return Err(SlamError::InvalidConfig {
                field: "initial_covariance",
                reason: format!(
                    "its variances must be at most max_position² = {pos:e} m² (x, y) and π² rad² (θ), got {:e}, {:e}, {:e}",
                    c[(0, 0)],
                    c[(1, 1)],
                    c[(2, 2)]
                ),
            });
        }
        if self.max_landmarks == 0 {
            return Err(SlamError::InvalidConfig { field: "max_landmarks", reason: "must be at least 1".into() });
        }
        // Σ at the cap, n(n+1)/2 f64 entries with n = 3 + 2N, must be addressable: otherwise
        // the size arithmetic overflows (on wasm32, usize is 32 bits: N of about 23,000).
        let bytes = self
            .max_landmarks
            .checked_mul(2)
            .and_then(|d| d.checked_add(3))
            .and_then(|n| n.checked_mul(n.checked_add(1)?))
            .and_then(|nn| (nn / 2).checked_mul(core::mem::size_of::<f64>()));
        if bytes.is_none_or(|b| b > isize::MAX as usize) {
            return Err(SlamError::InvalidConfig {
                field: "max_landmarks",
                reason: format!("Σ for {} landmarks would not fit in the address space", self.max_landmarks),
            });
        }
        positive("max_dt", self.max_dt)?;
        positive("max_speed", self.max_speed)?;
        positive("max_turn_rate", self.max_turn_rate)?;
        positive("max_measurement_range", self.max_measurement_range)?;
        if self.max_measurement_range < self.sensor.max_range {
            return Err(SlamError::InvalidConfig {
                field: "max_measurement_range",
                reason: format!(
                    "must be at least max_range ({}), got {}",
                    self.sensor.max_range, self.max_measurement_range
                ),
            });
        }
        Ok(())
    }

    /// γ_gate, the χ²(2) quantile of `gate_probability`.
    pub fn gate(&self) -> f64 {
        chi2_quantile(2.0, self.association.gate_probability)
    }

    /// χ²_new, the χ²(2) quantile of `new_probability`.
    pub fn new_threshold(&self) -> f64 {
        chi2_quantile(2.0, self.association.new_probability)
    }
}
