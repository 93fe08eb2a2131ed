//! The lab configs as JS passes them: one flat object each, the world's fields (`sigmaR`,
//! not `noise.sigmaR`) and then the lab's own, every key optional. Each form is
//! `#[serde(default)]` over the form of the lab's default config, so a missing key is the
//! lab's default and serde does the filling; converting a form to the core config moves
//! each field into place. Also the strict reader of an optional config object, and the
//! JS clock.

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use crate::convert::{error, from_js_strict};
use ekf_slam::filter::{Association, Linearization, Metric};
use ekf_slam::labs::{
    ClutterSweepConfig, GateSweepConfig, LoopConfig, LoopLengthSweepConfig, LoopSweep, NeesConfig, PoisonedConfig,
    ScalingConfig, SeedPoolConfig, SweepStop,
};

/// Declares a lab config's JS form `$name`: the world's fields, then the lab's own
/// (`$field: $ty`), `#[serde(default, deny_unknown_fields)]`, camelCase. The caller
/// writes its `Default` (the form of the lab's default, through [`from_world`]) and its
/// conversion to the core config (the world through [`world`]).
///
/// The generated `world(&self)` is the world these fields give, and
/// `from_world(world, …own fields)` the form of a world and the lab's own fields.
///
/// [`from_world`]: #from_world
/// [`world`]: #world
#[macro_export]
macro_rules! lab_config {
    ($(#[$meta:meta])* $name:ident as $ts:literal { $($(#[$fm:meta])* $field:ident : $ty:ty as $opt:literal,)* }) => {
        $(#[$meta])*
        ///
        /// Every field is optional (a missing one is the lab's default); the world's
        /// fields are `WorldConfig`'s, flat (`sigmaR`, not `noise.sigmaR`).
        #[derive(Debug, Clone, ::serde::Serialize, ::serde::Deserialize)]
        #[cfg_attr(feature = "typescript", derive(::ts_rs::TS), ts(rename = $ts))]
        #[serde(default, deny_unknown_fields, rename_all = "camelCase")]
        pub struct $name {
            /// Beacon positions [[x, y], …], m; beacon j is landmark id j.
            #[cfg_attr(feature = "typescript", ts(as = "Option<Vec<[f64; 2]>>", optional))]
            beacons: Vec<[f64; 2]>,
            /// Length of each of the stadium's two straights, m: the loop length.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            straight_length_m: f64,
            /// Radius of the two half turns, m.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            turn_radius_m: f64,
            /// Commanded forward speed, m/s.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            speed: f64,
            /// Time step, s.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            dt: f64,
            /// Pure-pursuit look-ahead along the path, m.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            lookahead_m: f64,
            /// The world's along-track odometry noise, m per m travelled (the simulator draws it, the filter assumes it).
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            along_track: f64,
            /// The world's cross-track odometry noise, m per m travelled.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            cross_track: f64,
            /// The world's heading noise per metre travelled, rad/m.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            heading_per_metre: f64,
            /// The world's heading noise per radian turned, rad/rad.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            heading_per_radian: f64,
            /// The sensor's range noise σ_r, m.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            sigma_r: f64,
            /// The sensor's bearing noise σ_φ, rad.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            sigma_phi: f64,
            /// The sensor's range limit, m.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            max_range: f64,
            /// The sensor's full field of view, centred on the heading, rad.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            field_of_view: f64,
            /// Expected false detections per frame (Poisson).
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            clutter_rate: f64,
            /// Probability that a beacon in view is detected.
            #[cfg_attr(feature = "typescript", ts(as = "Option<f64>", optional))]
            detection_probability: f64,
            /// σ₀ = [σx, σy, σθ] of the prior the true start pose is drawn from (and the filter's Σxx,0).
            #[cfg_attr(feature = "typescript", ts(as = "Option<[f64; 3]>", optional))]
            initial_sigma: [f64; 3],
            /// The world's detection order: no JS key, the lab's default world's.
            #[serde(skip)]
            #[cfg_attr(feature = "typescript", ts(skip))]
            shuffle_detections: bool,
            $($(#[$fm])* #[cfg_attr(feature = "typescript", ts(as = $opt, optional))] $field: $ty,)*
        }

        impl $name {
            /// The world these fields give.
            pub fn world(&self) -> $crate::__private::WorldConfig {
                use $crate::__private::{NoiseConfig, SensorConfig, WorldConfig};
                WorldConfig {
                    beacons: self.beacons.clone(),
                    straight_length_m: self.straight_length_m,
                    turn_radius_m: self.turn_radius_m,
                    speed: self.speed,
                    dt: self.dt,
                    lookahead_m: self.lookahead_m,
                    noise: NoiseConfig {
                        along_track: self.along_track,
                        cross_track: self.cross_track,
                        heading_per_metre: self.heading_per_metre,
                        heading_per_radian: self.heading_per_radian,
                        sigma_r: self.sigma_r,
                        sigma_phi: self.sigma_phi,
                    },
                    sensor: SensorConfig { max_range: self.max_range, field_of_view: self.field_of_view },
                    clutter_rate: self.clutter_rate,
                    detection_probability: self.detection_probability,
                    initial_sigma: self.initial_sigma,
                    shuffle_detections: self.shuffle_detections,
                }
            }

            /// The form of `world` and the lab's own fields.
            #[allow(clippy::too_many_arguments)]
            pub fn from_world(w: $crate::__private::WorldConfig, $($field: $ty),*) -> Self {
                let $crate::__private::NoiseConfig {
                    along_track, cross_track, heading_per_metre, heading_per_radian, sigma_r, sigma_phi,
                } = w.noise;
                let $crate::__private::SensorConfig { max_range, field_of_view } = w.sensor;
                $name {
                    beacons: w.beacons,
                    straight_length_m: w.straight_length_m,
                    turn_radius_m: w.turn_radius_m,
                    speed: w.speed,
                    dt: w.dt,
                    lookahead_m: w.lookahead_m,
                    along_track,
                    cross_track,
                    heading_per_metre,
                    heading_per_radian,
                    sigma_r,
                    sigma_phi,
                    max_range,
                    field_of_view,
                    clutter_rate: w.clutter_rate,
                    detection_probability: w.detection_probability,
                    initial_sigma: w.initial_sigma,
                    shuffle_detections: w.shuffle_detections,
                    $($field,)*
                }
            }
        }
    };
}

pub use lab_config;

lab_config!(
    /// The poisoned web's config as JS passes it (`PoisonedWebConfig`); also, over a
    /// sweep's own default, the `base` of the gate and clutter sweeps.
    PoisonedConfigJs as "PoisonedWebConfig" {
    /// Seed of the world's noise and clutter.
    seed: u64 as "Option<u64>",
    /// γ_gate as a χ²(2) value.
    gate: f64 as "Option<f64>",
    /// χ²_new = newOverGate × γ_gate.
    new_over_gate: f64 as "Option<f64>",
    /// Hold unmatched features on the provisional list before birth.
    provisional: bool as "Option<bool>",
    /// Ranking of gated hypotheses: π_k ('mahalanobis') or π_k + log det S_k ('likelihood').
    metric: Metric as "Option<Metric>",
    /// The filter's association: the chapter's individual ML, or joint compatibility (see
    /// `SlamConfig.association`).
    association: Association as "Option<Association>",
});

lab_config!(
    /// The world every lab but the scaling meter drives in, as JS passes it inside a lab's
    /// config; the defaults are the chapter's apartment (read them back with a lab's
    /// `world()`). Noise and sensor fields are shared by the simulator and the filter
    /// ("rigged in the filter's favour"). Only its declaration is used: each lab's form
    /// holds these fields itself.
    WorldConfigJs as "WorldConfig" {});

impl Default for WorldConfigJs {
    fn default() -> Self {
        WorldConfigJs::from_world(ekf_slam::labs::WorldConfig::default())
    }
}

impl From<PoisonedConfig> for PoisonedConfigJs {
    fn from(c: PoisonedConfig) -> Self {
        let metric = Metric::from(c.use_log_det);
        PoisonedConfigJs::from_world(c.world, c.seed, c.gate, c.new_over_gate, c.provisional, metric, c.association)
    }
}

impl Default for PoisonedConfigJs {
    fn default() -> Self {
        PoisonedConfig::default().into()
    }
}

impl From<PoisonedConfigJs> for PoisonedConfig {
    fn from(c: PoisonedConfigJs) -> Self {
        PoisonedConfig {
            world: c.world(),
            seed: c.seed,
            gate: c.gate,
            new_over_gate: c.new_over_gate,
            provisional: c.provisional,
            use_log_det: c.metric == Metric::Likelihood,
            association: c.association,
        }
    }
}

/// A count as JS passes it; one beyond u32 (no valid count) stays out of range.
fn count(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

// ------------------------------------------------------------------ the main module's labs

lab_config!(
    /// The loop lab's config as JS passes it (`LoopLabConfig`).
    LoopConfigJs as "LoopLabConfig" {
    /// Seed of the world's noise (a non-negative integer below 2⁵³).
    seed: u64 as "Option<u64>",
    /// The ablation: cut every off-diagonal block of Σ after every observation update.
    diagonal_only: bool as "Option<bool>",
});

impl Default for LoopConfigJs {
    fn default() -> Self {
        let d = LoopConfig::default();
        LoopConfigJs::from_world(d.world, d.seed, d.diagonal_only)
    }
}

impl From<LoopConfigJs> for LoopConfig {
    fn from(c: LoopConfigJs) -> Self {
        LoopConfig { world: c.world(), seed: c.seed, diagonal_only: c.diagonal_only }
    }
}

lab_config!(
    /// The NEES lab's config as JS passes it (`NeesLabConfig`).
    NeesConfigJs as "NeesLabConfig" {
    /// Run i uses a seed derived from this one.
    seed: u64 as "Option<u64>",
    /// M, the number of Monte-Carlo runs.
    runs: u32 as "Option<u32>",
    /// Laps each run drives.
    laps: f64 as "Option<f64>",
    /// Probability of the acceptance bands.
    probability: f64 as "Option<f64>",
    /// Where every run's filter linearizes: the textbook EKF, first-estimates Jacobians or
    /// the right-invariant EKF.
    linearization: Linearization as "Option<Linearization>",
});

impl Default for NeesConfigJs {
    fn default() -> Self {
        let d = NeesConfig::default();
        NeesConfigJs::from_world(d.world, d.seed, count(d.runs), d.laps, d.probability, d.linearization)
    }
}

impl From<NeesConfigJs> for NeesConfig {
    fn from(c: NeesConfigJs) -> Self {
        NeesConfig {
            world: c.world(),
            seed: c.seed,
            runs: c.runs as usize,
            laps: c.laps,
            probability: c.probability,
            linearization: c.linearization,
        }
    }
}

/// The scaling meter's config as JS passes it (`ScalingMeterConfig`): every field
/// optional, a missing one the meter's default.
#[derive(Debug, Clone, serde::Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "ScalingMeterConfig"))]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
pub struct ScalingConfigJs {
    /// The schedule of N that `step()` walks through.
    #[cfg_attr(feature = "typescript", ts(as = "Option<Vec<u32>>", optional))]
    landmark_counts: Vec<u32>,
    /// Observation updates timed per point (their mean is reported).
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    updates_per_point: u32,
    /// Seed of the filters built for timing.
    #[cfg_attr(feature = "typescript", ts(as = "Option<u64>", optional))]
    seed: u64,
}

impl Default for ScalingConfigJs {
    fn default() -> Self {
        let d = ScalingConfig::default();
        ScalingConfigJs {
            landmark_counts: d.landmark_counts.into_iter().map(count).collect(),
            updates_per_point: count(d.updates_per_point),
            seed: d.seed,
        }
    }
}

impl From<ScalingConfigJs> for ScalingConfig {
    fn from(c: ScalingConfigJs) -> Self {
        ScalingConfig {
            landmark_counts: c.landmark_counts.into_iter().map(|n| n as usize).collect(),
            updates_per_point: c.updates_per_point as usize,
            seed: c.seed,
        }
    }
}

// ------------------------------------------------------------------ the runs module's runs

lab_config!(
    /// A seed pool's config as JS passes it (`SeedPoolConfig`).
    SeedPoolConfigJs as "SeedPoolConfig" {
    /// The pool runs seeds firstSeed, firstSeed + 1, … (non-negative integers below 2⁵³).
    first_seed: u64 as "Option<u64>",
    /// How many seeds, 1 … 1000.
    seeds: u32 as "Option<u32>",
    /// Laps each run drives, 1 … 10; every lap's end is recorded.
    laps: u32 as "Option<u32>",
});

impl Default for SeedPoolConfigJs {
    fn default() -> Self {
        let d = SeedPoolConfig::default();
        SeedPoolConfigJs::from_world(d.world, d.first_seed, count(d.seeds), count(d.laps))
    }
}

impl From<SeedPoolConfigJs> for SeedPoolConfig {
    fn from(c: SeedPoolConfigJs) -> Self {
        SeedPoolConfig { world: c.world(), first_seed: c.first_seed, seeds: c.seeds as usize, laps: c.laps as usize }
    }
}

lab_config!(
    /// A loop-length sweep's config as JS passes it (`LoopLengthSweepConfig`).
    LoopLengthSweepConfigJs as "LoopLengthSweepConfig" {
    /// The loop lengths fromM, fromM + stepM, … up to toM, m (the world's straightLengthM
    /// is replaced by each).
    from_m: f64 as "Option<f64>",
    /// The longest loop length, m.
    to_m: f64 as "Option<f64>",
    /// The step between loop lengths, m.
    step_m: f64 as "Option<f64>",
    /// M, runs per batch.
    runs: u32 as "Option<u32>",
    /// Laps each run drives.
    laps: f64 as "Option<f64>",
    /// Batches per loop length, 1 … 100; batch b (from 0) uses base seed firstSeed + b.
    batches: u32 as "Option<u32>",
    /// The first batch's base seed.
    first_seed: u64 as "Option<u64>",
    /// Where every run's filter linearizes.
    linearization: Linearization as "Option<Linearization>",
    /// 'never': every batch at every length. 'perBatch': each batch stops at its first
    /// leaving length. 'medianAbove': the sweep ends after the first length whose median
    /// last-third mean is above the band.
    stop: SweepStop as "Option<SweepStop>",
});

impl Default for LoopLengthSweepConfigJs {
    fn default() -> Self {
        let d = LoopLengthSweepConfig::default();
        let s = d.sweep;
        let (runs, batches) = (count(d.runs), count(d.batches));
        LoopLengthSweepConfigJs::from_world(
            d.world,
            s.from_m,
            s.to_m,
            s.step_m,
            runs,
            d.laps,
            batches,
            d.first_seed,
            d.linearization,
            d.stop,
        )
    }
}

impl From<LoopLengthSweepConfigJs> for LoopLengthSweepConfig {
    fn from(c: LoopLengthSweepConfigJs) -> Self {
        LoopLengthSweepConfig {
            world: c.world(),
            sweep: LoopSweep { from_m: c.from_m, to_m: c.to_m, step_m: c.step_m },
            runs: c.runs as usize,
            laps: c.laps,
            batches: c.batches as usize,
            first_seed: c.first_seed,
            linearization: c.linearization,
            stop: c.stop,
        }
    }
}

/// Declares a TypeScript alias of the poisoned web's config without the fields a sweep
/// sets, for the `base` of that sweep's config.
#[cfg(feature = "typescript")]
macro_rules! base_alias {
    ($(#[$meta:meta])* $rust:ident = $name:literal, $omit:literal) => {
        $(#[$meta])*
        pub struct $rust;

        impl ts_rs::TS for $rust {
            type WithoutGenerics = Self;
            type OptionInnerType = Self;
            fn name(_: &ts_rs::Config) -> String {
                $name.into()
            }
            fn inline(cfg: &ts_rs::Config) -> String {
                Self::name(cfg)
            }
            fn decl(_: &ts_rs::Config) -> String {
                format!("type {} = Omit<PoisonedWebConfig, {}>;", $name, $omit)
            }
            fn decl_concrete(cfg: &ts_rs::Config) -> String {
                Self::decl(cfg)
            }
            fn docs() -> Option<String> {
                Some(format!("/**\n * The base of an association sweep: a poisoned web's config without the fields the sweep sets ({}).\n */\n", $omit))
            }
            fn visit_dependencies(v: &mut impl ts_rs::TypeVisitor)
            where
                Self: 'static,
            {
                v.visit::<PoisonedConfigJs>();
            }
            fn output_path() -> Option<std::path::PathBuf> {
                Some(std::path::PathBuf::from(concat!($name, ".ts")))
            }
        }
    };
}

#[cfg(feature = "typescript")]
base_alias!(
    /// `GateSweepBase` in TypeScript.
    GateSweepBaseTs = "GateSweepBase", "'seed' | 'gate'"
);
#[cfg(feature = "typescript")]
base_alias!(
    /// `ClutterSweepBase` in TypeScript.
    ClutterSweepBaseTs = "ClutterSweepBase", "'seed' | 'clutterRate' | 'provisional'"
);

/// A gate sweep's config as JS passes it (`GateSweepConfig`): every field optional, a
/// missing one the sweep's default; `base` is read over the sweep's own default base
/// ([`read_base`]).
#[derive(Debug, Clone, serde::Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "GateSweepConfig"))]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
pub struct GateSweepConfigJs {
    /// Every run's config but its seed and gate; its defaults are the chapter's web
    /// *without clutter* (clutterRate 0), as exercise 6 asks.
    #[serde(with = "serde_wasm_bindgen::preserve")]
    #[cfg_attr(feature = "typescript", ts(as = "Option<GateSweepBaseTs>", optional))]
    pub base: JsValue,
    /// γ_gate values (χ²(2)), in the order run and reported.
    #[cfg_attr(feature = "typescript", ts(as = "Option<Vec<f64>>", optional))]
    pub gates: Vec<f64>,
    /// Seeds per gate, 1 … 1000.
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    pub seeds: u32,
    /// The first seed.
    #[cfg_attr(feature = "typescript", ts(as = "Option<u64>", optional))]
    pub first_seed: u64,
    /// Laps each run drives; the counts are read after the last frame.
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    pub laps: u32,
}

impl Default for GateSweepConfigJs {
    fn default() -> Self {
        let d = GateSweepConfig::default();
        GateSweepConfigJs {
            base: JsValue::UNDEFINED,
            gates: d.gates,
            seeds: count(d.seeds),
            first_seed: d.first_seed,
            laps: count(d.laps),
        }
    }
}

/// A clutter sweep's config as JS passes it (`ClutterSweepConfig`): every field optional,
/// a missing one the sweep's default; `base` is read over the sweep's own default base
/// ([`read_base`]).
#[derive(Debug, Clone, serde::Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "ClutterSweepConfig"))]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
pub struct ClutterSweepConfigJs {
    /// Every run's config but its seed, clutter rate and provisional list; defaults: the
    /// chapter's web.
    #[serde(with = "serde_wasm_bindgen::preserve")]
    #[cfg_attr(feature = "typescript", ts(as = "Option<ClutterSweepBaseTs>", optional))]
    pub base: JsValue,
    /// Clutter rates, false detections per frame, in the order run and reported.
    #[cfg_attr(feature = "typescript", ts(as = "Option<Vec<f64>>", optional))]
    pub rates: Vec<f64>,
    /// Seeds per rate and list setting, 1 … 1000.
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    pub seeds: u32,
    /// The first seed.
    #[cfg_attr(feature = "typescript", ts(as = "Option<u64>", optional))]
    pub first_seed: u64,
    /// Frames each run drives.
    #[cfg_attr(feature = "typescript", ts(as = "Option<u32>", optional))]
    pub steps: u32,
    /// End the sweep after the first rate at which the list stops helping (the costly high
    /// rates beyond it are not run).
    #[cfg_attr(feature = "typescript", ts(as = "Option<bool>", optional))]
    pub stop_when_list_stops_helping: bool,
}

impl Default for ClutterSweepConfigJs {
    fn default() -> Self {
        let d = ClutterSweepConfig::default();
        ClutterSweepConfigJs {
            base: JsValue::UNDEFINED,
            rates: d.rates,
            seeds: count(d.seeds),
            first_seed: d.first_seed,
            steps: count(d.steps),
            stop_when_list_stops_helping: d.stop_when_list_stops_helping,
        }
    }
}

/// The figure table's config as JS passes it (`FigureTableConfig`).
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "FigureTableConfig"))]
#[serde(default, deny_unknown_fields, rename_all = "camelCase")]
pub struct FigureTableConfigJs {
    /// A smaller Monte Carlo (5 batches for F4 and F7, 3 for their sweeps, 10 seeds for F5,
    /// 3 for its clutter sweep; F1–F3 and F6 as in the README): its rows say `quick` and
    /// are not the README's numbers.
    /// @default false
    #[cfg_attr(feature = "typescript", ts(as = "Option<bool>", optional))]
    pub quick: bool,
}

/// A core object built from an optional JS config: its form `F` read strictly
/// (`undefined`/`null`: every default), converted to the core config, and handed to `new`.
///
/// # Errors
/// A JS `Error` naming the first unknown or mistyped key, or the core's refusal of the
/// config ([`SlamError`](ekf_slam::SlamError)), naming the field by its JS key.
pub fn build<F, C, T>(
    config: Option<JsValue>,
    new: impl FnOnce(C) -> Result<T, ekf_slam::SlamError>,
) -> Result<T, JsError>
where
    F: serde::de::DeserializeOwned + Default + Into<C>,
{
    let form: F = read(config, "config")?;
    new(form.into()).map_err(crate::convert::slam_error)
}

/// Reads an optional config object strictly (`undefined`/`null` → all defaults).
///
/// # Errors
/// A JS `Error` naming the first unknown or mistyped key ([`from_js_strict`]).
pub fn read<T: serde::de::DeserializeOwned + Default>(v: Option<JsValue>, what: &str) -> Result<T, JsError> {
    match v {
        Some(v) if !v.is_undefined() && !v.is_null() => from_js_strict(&v, what),
        _ => Ok(T::default()),
    }
}

/// An association sweep's `base` (a `PoisonedWebConfig` object, strictly) over the sweep's
/// own default base: a key the object leaves out keeps `default`'s value. The keys in
/// `set_by_sweep` (camelCase) are refused: the sweep sets them for every run.
///
/// # Errors
/// A JS `Error` naming a key the sweep sets, or the first unknown or mistyped key.
pub fn read_base(value: &JsValue, default: PoisonedConfig, set_by_sweep: &[&str]) -> Result<PoisonedConfig, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(default);
    }
    if value.is_object() {
        if let Some(k) =
            set_by_sweep.iter().find(|k| js_sys::Reflect::has(value, &JsValue::from_str(k)).unwrap_or(false))
        {
            return Err(error(format!("config.base field `{k}`: the sweep sets it for every run")));
        }
    }
    // The given keys over the default's, then the strict read of the whole.
    let defaults: js_sys::Object = crate::convert::to_js(&PoisonedConfigJs::from(default)).unchecked_into();
    let merged = js_sys::Object::assign(&defaults, value.unchecked_ref::<js_sys::Object>());
    let c: PoisonedConfigJs = from_js_strict(&value_or(value, merged.into()), "config.base")?;
    Ok(c.into())
}

/// `merged` when `value` is a plain object (whose keys it holds over the defaults), else
/// `value` itself, so that the strict reader names what it is.
fn value_or(value: &JsValue, merged: JsValue) -> JsValue {
    if value.is_object() && !js_sys::Array::is_array(value) {
        merged
    } else {
        value.clone()
    }
}

/// Calls a JS clock, or `performance.now()`; NaN if neither is callable.
pub fn js_clock(clock: &Option<js_sys::Function>) -> impl FnMut() -> f64 + '_ {
    let perf = js_sys::Reflect::get(&js_sys::global(), &"performance".into()).ok();
    move || {
        let r = match clock {
            Some(f) => f.call0(&JsValue::UNDEFINED),
            None => match &perf {
                Some(p) => js_sys::Reflect::get(p, &"now".into())
                    .and_then(|now| now.dyn_into::<js_sys::Function>())
                    .and_then(|now| now.call0(p)),
                None => Ok(JsValue::from(f64::NAN)),
            },
        };
        r.ok().and_then(|v| v.as_f64()).unwrap_or(f64::NAN)
    }
}
