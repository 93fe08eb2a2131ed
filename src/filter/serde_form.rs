//! The serde forms of the filter's types, one definition for every place that reads or
//! writes them: the exported state's JSON, the wasm layer's plain JS objects and native
//! callers of `serde_json`.
//!
//! - nalgebra fields cross as plain arrays of numbers, matrices row-major
//!   ([`row_major`], for `#[serde(with = "…")]`);
//! - [`Config`] crosses as one flat object of camelCase keys, every key optional on the
//!   way in (a missing key is the chapter's default) and every key present on the way
//!   out ([`FlatConfig`], `Config`'s `#[serde(from, into)]` form).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::{Association, Config, Linearization, UpdateMode};

/// A fixed-size nalgebra matrix or vector as a flat array of its entries in row-major
/// order (a vector: its entries in order); reading checks the count.
pub(crate) mod row_major {
    use nalgebra::SMatrix;
    use serde::de::{Deserializer, Error};
    use serde::ser::Serializer;
    use serde::Deserialize;

    /// Writes the R·C entries row by row.
    pub fn serialize<S: Serializer, const R: usize, const C: usize>(
        m: &SMatrix<f64, R, C>,
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_seq((0..R).flat_map(|r| (0..C).map(move |c| m[(r, c)])))
    }

    /// Reads R·C numbers, row by row; any other count is an error.
    pub fn deserialize<'de, D: Deserializer<'de>, const R: usize, const C: usize>(
        d: D,
    ) -> Result<SMatrix<f64, R, C>, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        if v.len() != R * C {
            return Err(D::Error::invalid_length(v.len(), &format!("{} numbers, row-major", R * C).as_str()));
        }
        Ok(SMatrix::from_row_slice(&v))
    }
}

/// Which score ranks the gated association hypotheses: the flat config's `metric`,
/// which is [`AssociationConfig::use_log_det`](super::AssociationConfig::use_log_det).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// π_k alone: the nearest neighbour in Mahalanobis distance (`use_log_det = false`).
    Mahalanobis,
    /// π_k + log det S_k: the full negative log-likelihood (`use_log_det = true`).
    Likelihood,
}

/// [`Config`] as one flat object: every field of its nested structs at the top level,
/// camelCase, each optional. Read from a partial object it is the defaults with the
/// given fields overridden (not validated here: [`Config::validate`] is); written from a
/// full [`Config`] every field is present, in this order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub(crate) struct FlatConfig {
    #[serde(skip_serializing_if = "Option::is_none")]
    along_track: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    cross_track: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    heading_per_metre: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    heading_per_radian: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sigma_r: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sigma_phi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_range: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    field_of_view: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gate_probability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    new_probability: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    metric: Option<Metric>,
    #[serde(skip_serializing_if = "Option::is_none")]
    provisional: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    promote_after: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    candidate_window: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    existence_initial: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    existence_hit: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    existence_miss: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    existence_max: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    existence_floor: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    view_margin_range: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    view_margin_angle: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    initial_pose: Option<[f64; 3]>,
    /// Σxx,0, row-major.
    #[serde(skip_serializing_if = "Option::is_none")]
    initial_covariance: Option<[f64; 9]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_landmarks: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_dt: Option<f64>,
    /// Largest plausible |v|, m/s (default 50).
    #[serde(skip_serializing_if = "Option::is_none")]
    max_speed: Option<f64>,
    /// Largest plausible |ω|, rad/s (default 50).
    #[serde(skip_serializing_if = "Option::is_none")]
    max_turn_rate: Option<f64>,
    /// Largest plausible measured range, m (default 1000; at least `maxRange`).
    #[serde(skip_serializing_if = "Option::is_none")]
    max_measurement_range: Option<f64>,
    /// Largest plausible |x| and |y| of the robot, m (default 100 000).
    #[serde(skip_serializing_if = "Option::is_none")]
    max_position: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    linearization: Option<Linearization>,
    #[serde(skip_serializing_if = "Option::is_none")]
    update_mode: Option<UpdateMode>,
    /// [`AssociationConfig::method`](super::AssociationConfig::method).
    #[serde(skip_serializing_if = "Option::is_none")]
    association: Option<Association>,
    #[serde(skip_serializing_if = "Option::is_none")]
    jcbb_max_nodes: Option<u32>,
}

impl From<FlatConfig> for Config {
    fn from(f: FlatConfig) -> Config {
        let mut c = Config::default();
        macro_rules! set {
            ($dst:expr, $src:expr) => {
                if let Some(v) = $src {
                    $dst = v;
                }
            };
        }
        let n = &mut c.noise;
        set!(n.along_track, f.along_track);
        set!(n.cross_track, f.cross_track);
        set!(n.heading_per_metre, f.heading_per_metre);
        set!(n.heading_per_radian, f.heading_per_radian);
        set!(n.sigma_r, f.sigma_r);
        set!(n.sigma_phi, f.sigma_phi);
        set!(c.sensor.max_range, f.max_range);
        set!(c.sensor.field_of_view, f.field_of_view);
        let a = &mut c.association;
        set!(a.gate_probability, f.gate_probability);
        set!(a.new_probability, f.new_probability);
        set!(a.use_log_det, f.metric.map(|m| m == Metric::Likelihood));
        set!(a.provisional, f.provisional);
        set!(a.promote_after, f.promote_after);
        set!(a.candidate_window, f.candidate_window);
        set!(a.existence_initial, f.existence_initial);
        set!(a.existence_hit, f.existence_hit);
        set!(a.existence_miss, f.existence_miss);
        set!(a.existence_max, f.existence_max);
        set!(a.existence_floor, f.existence_floor);
        set!(a.view_margin_range, f.view_margin_range);
        set!(a.view_margin_angle, f.view_margin_angle);
        set!(c.initial_pose, f.initial_pose.map(Vector3::from));
        set!(c.initial_covariance, f.initial_covariance.map(|m| Matrix3::from_row_slice(&m)));
        set!(c.max_landmarks, f.max_landmarks.map(|m| m as usize));
        set!(c.max_dt, f.max_dt);
        set!(c.max_speed, f.max_speed);
        set!(c.max_turn_rate, f.max_turn_rate);
        set!(c.max_measurement_range, f.max_measurement_range);
        set!(c.max_position, f.max_position);
        set!(c.linearization, f.linearization);
        set!(c.update_mode, f.update_mode);
        set!(c.association.method, f.association);
        set!(c.association.jcbb_max_nodes, f.jcbb_max_nodes);
        c
    }
}

impl From<Config> for FlatConfig {
    fn from(c: Config) -> FlatConfig {
        let (n, a) = (&c.noise, &c.association);
        let m = &c.initial_covariance;
        FlatConfig {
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
            initial_covariance: Some(core::array::from_fn(|k| m[(k / 3, k % 3)])),
            // A cap beyond u32 (more landmarks than any filter can hold) is written as the
            // largest u32.
            max_landmarks: Some(u32::try_from(c.max_landmarks).unwrap_or(u32::MAX)),
            max_dt: Some(c.max_dt),
            max_speed: Some(c.max_speed),
            max_turn_rate: Some(c.max_turn_rate),
            max_measurement_range: Some(c.max_measurement_range),
            max_position: Some(c.max_position),
            linearization: Some(c.linearization),
            update_mode: Some(c.update_mode),
            association: Some(a.method),
            jcbb_max_nodes: Some(a.jcbb_max_nodes),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_config_round_trips_through_its_flat_form_and_a_partial_one_keeps_the_defaults() {
        let mut c = Config::default();
        c.noise.sigma_r = 0.25;
        c.association.use_log_det = false;
        c.initial_covariance[(0, 1)] = 1e-4;
        c.initial_covariance[(1, 0)] = 2e-4; // not symmetric: the layout must still be row-major
        c.linearization = Linearization::RightInvariant;
        c.update_mode = UpdateMode::Joint;
        c.association.method = Association::Jcbb;
        c.association.jcbb_max_nodes = 77;
        let json = serde_json::to_string(&c).unwrap();
        assert!(json.ends_with(r#""association":"jcbb","jcbbMaxNodes":77}"#), "{json}");
        assert!(json.contains(r#""sigmaR":0.25"#) && json.contains(r#""metric":"mahalanobis""#), "{json}");
        assert!(json.contains(r#""linearization":"rightInvariant""#) && json.contains(r#""updateMode":"joint""#));
        assert!(json.contains(r#""initialCovariance":[0.0025000000000000005,0.0001,0.0,0.0002,"#), "{json}");
        let back: Config = serde_json::from_str(&json).unwrap();
        assert_eq!(back, c);
        let partial: Config = serde_json::from_str(r#"{ "sigmaPhi": 0.5, "maxLandmarks": 7 }"#).unwrap();
        assert_eq!(partial.noise.sigma_phi, 0.5);
        assert_eq!(partial.max_landmarks, 7);
        assert_eq!(Config { noise: c.noise, ..partial.clone() }.association, Config::default().association);
        let e = serde_json::from_str::<Config>(r#"{ "sigma_r": 0.5 }"#).unwrap_err().to_string();
        assert!(e.contains("unknown field `sigma_r`"), "{e}");
    }

    #[test]
    fn a_filter_state_survives_json_bit_for_bit_natively() {
        use crate::filter::{EkfSlam, Feature, FilterState};
        let mut f = EkfSlam::new(Config { initial_pose: Vector3::new(-0.0, 0.2, 0.1), ..Config::default() }).unwrap();
        for k in 0..6 {
            f.predict(0.4, 0.2, 0.1).unwrap();
            let k = k as f64;
            f.observe(&[Feature::known(1.5, 0.3 - 0.05 * k, 4), Feature::bare(2.0, -0.6 + 0.04 * k)]).unwrap();
        }
        f.observe(&[Feature::bare(2.7, 1.4)]).unwrap();
        let state = f.export_state();
        assert!(!state.candidates.is_empty() && state.landmarks.iter().any(|l| l.associated));
        let json = serde_json::to_string(&state).unwrap();
        assert!(json.starts_with(r#"{"config":{"alongTrack":"#) && json.contains(r#""initialPose":[-0.0,"#), "{json}");
        let back: FilterState = serde_json::from_str(&json).unwrap();
        assert_eq!(EkfSlam::from_state(back).unwrap(), f);
        let c = &state.candidates[0];
        let m = c.covariance;
        let want = format!(r#""covariance":[{:?},{:?},{:?},{:?}]"#, m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
        assert!(json.contains(&want), "candidate covariance row-major: {want}");
    }

    #[test]
    fn matrices_cross_row_major_and_refuse_a_wrong_count() {
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct M {
            #[serde(with = "row_major")]
            m: nalgebra::Matrix2x3<f64>,
        }
        let m = M { m: nalgebra::Matrix2x3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0) };
        let json = serde_json::to_string(&m).unwrap();
        assert_eq!(json, r#"{"m":[1.0,2.0,3.0,4.0,5.0,6.0]}"#);
        assert_eq!(serde_json::from_str::<M>(&json).unwrap(), m);
        let e = serde_json::from_str::<M>(r#"{"m":[1,2,3]}"#).unwrap_err().to_string();
        assert!(e.contains("invalid length 3, expected 6 numbers, row-major"), "{e}");
    }
}
