//! The filter's config as JS sees it: one flat object of camelCase keys, every key
//! optional, a missing key meaning the chapter's default ([`Config::default`]).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;

use super::convert::{from_js_strict, slam_error};
use crate::filter::{Config, Linearization, UpdateMode};

/// Which score ranks the gated association hypotheses (`use_log_det` in the core).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// π_k alone: the nearest neighbour in Mahalanobis distance.
    Mahalanobis,
    /// π_k + log det S_k: the full negative log-likelihood.
    Likelihood,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpdateModeJs {
    Sequential,
    Joint,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum LinearizationJs {
    Standard,
    FirstEstimates,
    RightInvariant,
}

impl From<LinearizationJs> for Linearization {
    fn from(l: LinearizationJs) -> Self {
        match l {
            LinearizationJs::Standard => Linearization::Standard,
            LinearizationJs::FirstEstimates => Linearization::FirstEstimates,
            LinearizationJs::RightInvariant => Linearization::RightInvariant,
        }
    }
}

impl From<Linearization> for LinearizationJs {
    fn from(l: Linearization) -> Self {
        match l {
            Linearization::Standard => LinearizationJs::Standard,
            Linearization::FirstEstimates => LinearizationJs::FirstEstimates,
            Linearization::RightInvariant => LinearizationJs::RightInvariant,
        }
    }
}

/// Mirror of [`Config`] with every field optional. Serialized from a full [`Config`]
/// every field is present, which is what `config()` and `exportState()` return.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct JsConfig {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub along_track: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_track: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_per_metre: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_per_radian: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_r: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_phi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_range: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub field_of_view: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gate_probability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub new_probability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub metric: Option<Metric>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provisional: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub promote_after: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub candidate_window: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub existence_initial: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub existence_hit: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub existence_miss: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub existence_max: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub existence_floor: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view_margin_range: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub view_margin_angle: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_pose: Option<[f64; 3]>,
    /// Σxx,0, row-major.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_covariance: Option<[f64; 9]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_landmarks: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_dt: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linearization: Option<LinearizationJs>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub update_mode: Option<UpdateModeJs>,
}

impl JsConfig {
    /// The core config: the defaults with every given field overridden. Not validated
    /// here; `EkfSlam::new` validates.
    pub fn to_config(&self) -> Config {
        let mut c = Config::default();
        let n = &mut c.noise;
        macro_rules! set {
            ($dst:expr, $src:expr) => {
                if let Some(v) = $src {
                    $dst = v;
                }
            };
        }
        set!(n.along_track, self.along_track);
        set!(n.cross_track, self.cross_track);
        set!(n.heading_per_metre, self.heading_per_metre);
        set!(n.heading_per_radian, self.heading_per_radian);
        set!(n.sigma_r, self.sigma_r);
        set!(n.sigma_phi, self.sigma_phi);
        set!(c.sensor.max_range, self.max_range);
        set!(c.sensor.field_of_view, self.field_of_view);
        let a = &mut c.association;
        set!(a.gate_probability, self.gate_probability);
        set!(a.new_probability, self.new_probability);
        set!(a.use_log_det, self.metric.map(|m| m == Metric::Likelihood));
        set!(a.provisional, self.provisional);
        set!(a.promote_after, self.promote_after);
        set!(a.candidate_window, self.candidate_window);
        set!(a.existence_initial, self.existence_initial);
        set!(a.existence_hit, self.existence_hit);
        set!(a.existence_miss, self.existence_miss);
        set!(a.existence_max, self.existence_max);
        set!(a.existence_floor, self.existence_floor);
        set!(a.view_margin_range, self.view_margin_range);
        set!(a.view_margin_angle, self.view_margin_angle);
        set!(c.initial_pose, self.initial_pose.map(Vector3::from));
        set!(c.initial_covariance, self.initial_covariance.map(|m| Matrix3::from_row_slice(&m)));
        set!(c.max_landmarks, self.max_landmarks.map(|m| m as usize));
        set!(c.max_dt, self.max_dt);
        set!(c.linearization, self.linearization.map(Linearization::from));
        set!(
            c.update_mode,
            self.update_mode.map(|m| match m {
                UpdateModeJs::Sequential => UpdateMode::Sequential,
                UpdateModeJs::Joint => UpdateMode::Joint,
            })
        );
        c
    }

    /// Every field of a core config.
    pub fn from_config(c: &Config) -> Self {
        let (n, a) = (&c.noise, &c.association);
        let mut cov = [0.0; 9];
        for r in 0..3 {
            for k in 0..3 {
                cov[3 * r + k] = c.initial_covariance[(r, k)];
            }
        }
        JsConfig {
            along_track: Some(n.along_track),
            cross_track: Some(n.cross_track),
            heading_per_metre: Some(n.heading_per_metre),
            heading_per_radian: Some(n.heading_per_radian),
            sigma_r: Some(n.sigma_r),
            sigma_phi: Some(n.sigma_phi),
            max_range: Some(c.sensor.max_range),
            field_of_view: Some(c.sensor.field_of_view),
            gate_probability: Some(a.gate_probability),
            new_probability: Some(a.new_probability),
            metric: Some(if a.use_log_det { Metric::Likelihood } else { Metric::Mahalanobis }),
            provisional: Some(a.provisional),
            promote_after: Some(a.promote_after),
            candidate_window: Some(a.candidate_window),
            existence_initial: Some(a.existence_initial),
            existence_hit: Some(a.existence_hit),
            existence_miss: Some(a.existence_miss),
            existence_max: Some(a.existence_max),
            existence_floor: Some(a.existence_floor),
            view_margin_range: Some(a.view_margin_range),
            view_margin_angle: Some(a.view_margin_angle),
            initial_pose: Some([c.initial_pose[0], c.initial_pose[1], c.initial_pose[2]]),
            initial_covariance: Some(cov),
            max_landmarks: Some(u32::try_from(c.max_landmarks).unwrap_or(u32::MAX)),
            max_dt: Some(c.max_dt),
            linearization: Some(c.linearization.into()),
            update_mode: Some(match c.update_mode {
                UpdateMode::Sequential => UpdateModeJs::Sequential,
                UpdateMode::Joint => UpdateModeJs::Joint,
            }),
        }
    }
}

/// A validated core config from an optional JS config object (`undefined` or `null`
/// means all defaults). `what` names the object in messages.
pub fn config_from_js(value: Option<&JsValue>, what: &str) -> Result<Config, JsError> {
    let js = match value {
        None => JsConfig::default(),
        Some(v) if v.is_undefined() || v.is_null() => JsConfig::default(),
        Some(v) => from_js_strict::<JsConfig>(v, what)?,
    };
    let c = js.to_config();
    c.validate().map_err(slam_error)?;
    Ok(c)
}
