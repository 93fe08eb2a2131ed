//! The serde forms of the filter's types, one definition for every place that reads or
//! writes them: the exported state's JSON, the wasm layer's plain JS objects and native
//! callers of `serde_json`.
//!
//! - nalgebra fields cross as plain arrays of numbers, matrices row-major
//!   ([`row_major`], for `#[serde(with = "…")]`);
//! - [`Config`] crosses as one flat object of camelCase keys, every key optional on the
//!   way in (a missing key is the chapter's default, by `#[serde(default)]`) and every key
//!   present on the way out ([`FlatConfig`], `Config`'s `#[serde(from, into)]` form).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::{Association, AssociationConfig, Config, Linearization, NoiseConfig, SensorConfig, UpdateMode};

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
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// π_k alone: the nearest neighbour in Mahalanobis distance (`use_log_det = false`).
    Mahalanobis,
    /// π_k + log det S_k: the full negative log-likelihood (`use_log_det = true`).
    Likelihood,
}

/// [`Config`] as one flat object: every field of its nested structs at the top level,
/// camelCase. Read from a partial object it is the defaults with the given fields
/// overridden (`#[serde(default)]` over the flat form of [`Config::default`]; not validated
/// here: [`Config::validate`] is); written from a full [`Config`] every field is present, in
/// this order.
///
/// In TypeScript it is `SlamConfig`: every field optional, `@default` the chapter's lab.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "SlamConfig"))]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
pub(crate) struct FlatConfig {
    /// Along-track odometry standard deviation per metre travelled, m/m.
    /// @default 0.02
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    along_track: f64,
    /// Cross-track odometry standard deviation per metre travelled, m/m.
    /// @default 0.01
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    cross_track: f64,
    /// Heading standard deviation per metre travelled, rad/m.
    /// @default 0.08
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    heading_per_metre: f64,
    /// Heading standard deviation per radian turned, rad/rad.
    /// @default 0.02
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    heading_per_radian: f64,
    /// Range standard deviation σ_r, m; at least 1e-6.
    /// @default 0.1
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    sigma_r: f64,
    /// Bearing standard deviation σ_φ, rad; at least 1e-6.
    /// @default 0.05
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    sigma_phi: f64,
    /// Sensor range limit, m (for which landmarks count as expected in view; a longer range is still accepted up to `maxMeasurementRange`).
    /// @default 3
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    max_range: f64,
    /// Full field of view centred on the heading, rad, in (0, 2π].
    /// @default Math.PI
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    field_of_view: f64,
    /// Probability whose χ²(2) quantile is the gate γ_gate (see the `gate` getter).
    /// @default 0.99
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    gate_probability: f64,
    /// Probability whose χ²(2) quantile is χ²_new, the new-landmark threshold (see `newThreshold`).
    /// @default 0.999
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    new_probability: f64,
    /// Ranking of gated hypotheses: π_k ('mahalanobis') or π_k + log det S_k ('likelihood').
    /// @default 'likelihood'
    #[cfg_attr(feature = "typescript", ts(as = "Option<Metric>", optional))]
    metric: Metric,
    /// Hold unmatched features on a provisional list before birth.
    /// @default true
    #[cfg_attr(feature = "typescript", ts(as = "Option<bool>", optional))]
    provisional: bool,
    /// Consistent sightings that promote a candidate to a landmark.
    /// @default 3
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    promote_after: u32,
    /// Frames within which a candidate must collect them.
    /// @default 10
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    candidate_window: u32,
    /// Existence log-odds of a newborn landmark.
    /// @default 1
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    existence_initial: f64,
    /// Added to the log-odds on a match.
    /// @default 0.5
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    existence_hit: f64,
    /// Subtracted when expected in view and missed.
    /// @default 0.4
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    existence_miss: f64,
    /// Cap of the log-odds.
    /// @default 3
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    existence_max: f64,
    /// Below this a landmark is retired.
    /// @default -1
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    existence_floor: f64,
    /// "Expected in view" only this far inside maxRange, m.
    /// @default 0.3
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    view_margin_range: f64,
    /// …and this far inside the field of view's edges, rad.
    /// @default 0.15
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    view_margin_angle: f64,
    /// μ₀'s pose [x, y, θ].
    /// @default [0, 0, 0]
    #[cfg_attr(feature = "typescript", ts(as = "Option<PoseArg>", optional))]
    initial_pose: [f64; 3],
    /// Σxx,0, 3 × 3 row-major, exactly symmetric and positive semi-definite; its variances at most maxPosition² (x, y) and π² (θ).
    /// @default [0.05 ** 2, 0, 0, 0, 0.05 ** 2, 0, 0, 0, 0.02 ** 2]
    #[cfg_attr(feature = "typescript", ts(as = "Option<Vec<f64>>", optional))]
    initial_covariance: [f64; 9],
    /// Hard cap on the number of landmarks: a frame naming new ids beyond it throws; a bare
    /// feature that would be born beyond it gets a `mapFull` event.
    /// @default 2000
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    max_landmarks: u32,
    /// Largest accepted dt, s.
    /// @default 10
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    max_dt: f64,
    /// Largest plausible speed |v|, m/s: `predict` throws, naming v and this limit, for a faster control
    /// (a unit error or garbage; the chapter's robot drives at about 1 m/s, the UTIAS robot at most 0.09 m/s).
    /// @default 50
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    max_speed: f64,
    /// Largest plausible turn rate |ω|, rad/s: `predict` throws, naming ω and this limit, for a faster turn
    /// (degrees per second, or 1e9; the chapter's robot turns at about 0.5 rad/s, the UTIAS robot at most 0.57 rad/s).
    /// @default 50
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    max_turn_rate: f64,
    /// Largest plausible measured range, m, at least maxRange: `observe` throws for a feature with a longer range
    /// (it is not clamped; the UTIAS run's longest range is 8.1 m).
    /// @default 1000
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    max_measurement_range: f64,
    /// Largest plausible |x| and |y| of every position the filter holds, m: the initial pose must lie within it,
    /// `predict` throws for a step that would leave it and `observe` for a feature that would create a landmark
    /// beyond it; an observation whose correction would move a position beyond it is rejected (nis Infinity).
    /// @default 100000
    #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
    max_position: f64,
    /// Where the models are linearized: at the current estimate ('standard'), first-estimates
    /// Jacobians ('firstEstimates'), or the right-invariant EKF ('rightInvariant').
    /// @default 'standard'
    #[cfg_attr(feature = "typescript", ts(as = "Option<Linearization>", optional))]
    linearization: Linearization,
    /// One observation after another, or all matched observations of a frame in one stacked update.
    /// @default 'sequential'
    #[cfg_attr(feature = "typescript", ts(as = "Option<UpdateMode>", optional))]
    update_mode: UpdateMode,
    /// How a frame's bare features are paired with the map. 'individual': the chapter's maximum
    /// likelihood, each feature on its own (gated by gateProbability, ranked by `metric`), one after
    /// another. 'jcbb': joint compatibility branch and bound (Neira & Tardós 2001): all of the frame's
    /// bare features at once, at the frame's prior, by the hypothesis with the most pairings whose
    /// stacked innovation — with its full covariance, cross terms through the shared pose and the
    /// landmarks' correlations — lies inside the χ²(2k) gate at gateProbability, and among those the
    /// smallest joint distance (+ log det S with metric 'likelihood'); each landmark takes at most one
    /// feature. Features it leaves unpaired are rejected or go to the provisional list exactly as a
    /// feature that gated to nothing. Both update modes and all linearizations work with either.
    /// @default 'individual'
    #[cfg_attr(feature = "typescript", ts(as = "Option<Association>", optional))]
    association: Association,
    /// 'jcbb' only: the most search nodes one frame may explore (a positive integer). A frame that
    /// reaches it keeps the best jointly compatible hypothesis found so far, associates its other bare
    /// features individually, and reports an `associationCapped` event.
    /// @default 10000
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    jcbb_max_nodes: u32,
}

/// `initialPose` as TypeScript types it: three numbers, as a tuple or any number array
/// (the reader checks the count).
#[cfg(feature = "typescript")]
struct PoseArg;

#[cfg(feature = "typescript")]
impl ts_rs::TS for PoseArg {
    type WithoutGenerics = Self;
    type OptionInnerType = Self;
    fn name(_: &ts_rs::Config) -> String {
        "[number, number, number] | number[]".into()
    }
    fn inline(cfg: &ts_rs::Config) -> String {
        Self::name(cfg)
    }
}

/// [`Config`] in TypeScript is its flat form's `SlamConfig`.
#[cfg(feature = "typescript")]
impl ts_rs::TS for Config {
    type WithoutGenerics = Self;
    type OptionInnerType = Self;
    fn name(cfg: &ts_rs::Config) -> String {
        FlatConfig::name(cfg)
    }
    fn inline(cfg: &ts_rs::Config) -> String {
        FlatConfig::inline(cfg)
    }
    fn decl(cfg: &ts_rs::Config) -> String {
        FlatConfig::decl(cfg)
    }
    fn decl_concrete(cfg: &ts_rs::Config) -> String {
        FlatConfig::decl_concrete(cfg)
    }
    fn docs() -> Option<String> {
        FlatConfig::docs()
    }
    fn visit_dependencies(v: &mut impl ts_rs::TypeVisitor)
    where
        Self: 'static,
    {
        FlatConfig::visit_dependencies(v)
    }
    fn output_path() -> Option<std::path::PathBuf> {
        FlatConfig::output_path()
    }
}

impl Default for FlatConfig {
    fn default() -> Self {
        Config::default().into()
    }
}

impl From<bool> for Metric {
    /// The metric of [`AssociationConfig::use_log_det`](super::AssociationConfig::use_log_det).
    fn from(use_log_det: bool) -> Metric {
        if use_log_det {
            Metric::Likelihood
        } else {
            Metric::Mahalanobis
        }
    }
}

impl From<FlatConfig> for Config {
    fn from(f: FlatConfig) -> Config {
        Config {
            noise: NoiseConfig {
                along_track: f.along_track,
                cross_track: f.cross_track,
                heading_per_metre: f.heading_per_metre,
                heading_per_radian: f.heading_per_radian,
                sigma_r: f.sigma_r,
                sigma_phi: f.sigma_phi,
            },
            sensor: SensorConfig { max_range: f.max_range, field_of_view: f.field_of_view },
            association: AssociationConfig {
                gate_probability: f.gate_probability,
                new_probability: f.new_probability,
                use_log_det: f.metric == Metric::Likelihood,
                provisional: f.provisional,
                promote_after: f.promote_after,
                candidate_window: f.candidate_window,
                existence_initial: f.existence_initial,
                existence_hit: f.existence_hit,
                existence_miss: f.existence_miss,
                existence_max: f.existence_max,
                existence_floor: f.existence_floor,
                view_margin_range: f.view_margin_range,
                view_margin_angle: f.view_margin_angle,
                method: f.association,
                jcbb_max_nodes: f.jcbb_max_nodes,
            },
            initial_pose: Vector3::from(f.initial_pose),
            initial_covariance: Matrix3::from_row_slice(&f.initial_covariance),
            max_landmarks: f.max_landmarks as usize,
            max_dt: f.max_dt,
            max_speed: f.max_speed,
            max_turn_rate: f.max_turn_rate,
            max_measurement_range: f.max_measurement_range,
            max_position: f.max_position,
            linearization: f.linearization,
            update_mode: f.update_mode,
        }
    }
}

impl From<Config> for FlatConfig {
    fn from(c: Config) -> FlatConfig {
        let (n, a) = (&c.noise, &c.association);
        let m = &c.initial_covariance;
        FlatConfig {
            along_track: n.along_track,
            cross_track: n.cross_track,
            heading_per_metre: n.heading_per_metre,
            heading_per_radian: n.heading_per_radian,
            sigma_r: n.sigma_r,
            sigma_phi: n.sigma_phi,
            max_range: c.sensor.max_range,
            field_of_view: c.sensor.field_of_view,
            gate_probability: a.gate_probability,
            new_probability: a.new_probability,
            metric: a.use_log_det.into(),
            provisional: a.provisional,
            promote_after: a.promote_after,
            candidate_window: a.candidate_window,
            existence_initial: a.existence_initial,
            existence_hit: a.existence_hit,
            existence_miss: a.existence_miss,
            existence_max: a.existence_max,
            existence_floor: a.existence_floor,
            view_margin_range: a.view_margin_range,
            view_margin_angle: a.view_margin_angle,
            initial_pose: [c.initial_pose[0], c.initial_pose[1], c.initial_pose[2]],
            initial_covariance: core::array::from_fn(|k| m[(k / 3, k % 3)]),
            // A cap beyond u32 (more landmarks than any filter can hold) is written as the
            // largest u32.
            max_landmarks: u32::try_from(c.max_landmarks).unwrap_or(u32::MAX),
            max_dt: c.max_dt,
            max_speed: c.max_speed,
            max_turn_rate: c.max_turn_rate,
            max_measurement_range: c.max_measurement_range,
            max_position: c.max_position,
            linearization: c.linearization,
            update_mode: c.update_mode,
            association: a.method,
            jcbb_max_nodes: a.jcbb_max_nodes,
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
