//! The lab configs as JS passes them: one flat object each, the world's fields (`sigmaR`,
//! not `noise.sigmaR`) and then the lab's own, every key optional. Each form is
//! `#[serde(default)]` over the form of the lab's default config, so a missing key is the
//! lab's default and serde does the filling; converting a form to the core config moves
//! each field into place. Also the strict reader of an optional config object, and the
//! JS clock.

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use crate::convert::{error, from_js_strict};
use ekf_slam::filter::{Association, Metric};
use ekf_slam::labs::PoisonedConfig;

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
    ($(#[$meta:meta])* $name:ident { $($(#[$fm:meta])* $field:ident : $ty:ty,)* }) => {
        $(#[$meta])*
        ///
        /// Every field is optional (a missing one is the lab's default); the world's
        /// fields are `WorldConfig`'s, flat (`sigmaR`, not `noise.sigmaR`).
        #[derive(Debug, Clone, ::serde::Serialize, ::serde::Deserialize)]
        #[serde(default, deny_unknown_fields, rename_all = "camelCase")]
        pub struct $name {
            beacons: Vec<[f64; 2]>,
            straight_length_m: f64,
            turn_radius_m: f64,
            speed: f64,
            dt: f64,
            lookahead_m: f64,
            along_track: f64,
            cross_track: f64,
            heading_per_metre: f64,
            heading_per_radian: f64,
            sigma_r: f64,
            sigma_phi: f64,
            max_range: f64,
            field_of_view: f64,
            clutter_rate: f64,
            detection_probability: f64,
            initial_sigma: [f64; 3],
            /// The world's detection order: no JS key, the lab's default world's.
            #[serde(skip)]
            shuffle_detections: bool,
            $($(#[$fm])* $field: $ty,)*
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
                $name {
                    beacons: w.beacons,
                    straight_length_m: w.straight_length_m,
                    turn_radius_m: w.turn_radius_m,
                    speed: w.speed,
                    dt: w.dt,
                    lookahead_m: w.lookahead_m,
                    along_track: w.noise.along_track,
                    cross_track: w.noise.cross_track,
                    heading_per_metre: w.noise.heading_per_metre,
                    heading_per_radian: w.noise.heading_per_radian,
                    sigma_r: w.noise.sigma_r,
                    sigma_phi: w.noise.sigma_phi,
                    max_range: w.sensor.max_range,
                    field_of_view: w.sensor.field_of_view,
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
    PoisonedConfigJs {
    seed: u64,
    gate: f64,
    new_over_gate: f64,
    provisional: bool,
    metric: Metric,
    association: Association,
});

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
