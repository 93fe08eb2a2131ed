//! What the two modules' bindings share: the flat lab configs (the world's fields, then a
//! lab's own), the poisoned web's config that the gate and clutter sweeps take as their
//! base, the strict reader of an optional config object, and the JS clock.

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use crate::convert::from_js_strict;
use ekf_slam::filter::Association;
use ekf_slam::filter::Metric;
use ekf_slam::labs::PoisonedConfig;

/// Declares a lab config struct: the world's fields, then the lab's own.
#[macro_export]
macro_rules! lab_config {
    ($(#[$meta:meta])* $name:ident { $($(#[$fm:meta])* $field:ident : $ty:ty,)* }) => {
        $(#[$meta])*
        ///
        /// Every field is optional (a missing one is the lab's default); the world's
        /// fields are `WorldConfig`'s, flat (`sigmaR`, not `noise.sigmaR`).
        #[derive(Debug, Clone, Default, ::serde::Deserialize)]
        #[serde(deny_unknown_fields, rename_all = "camelCase")]
        pub struct $name {
            beacons: Option<Vec<[f64; 2]>>,
            straight_length_m: Option<f64>,
            turn_radius_m: Option<f64>,
            speed: Option<f64>,
            dt: Option<f64>,
            lookahead_m: Option<f64>,
            along_track: Option<f64>,
            cross_track: Option<f64>,
            heading_per_metre: Option<f64>,
            heading_per_radian: Option<f64>,
            sigma_r: Option<f64>,
            sigma_phi: Option<f64>,
            max_range: Option<f64>,
            field_of_view: Option<f64>,
            clutter_rate: Option<f64>,
            detection_probability: Option<f64>,
            initial_sigma: Option<[f64; 3]>,
            $($(#[$fm])* $field: $ty,)*
        }

        impl $name {
            /// `base` with every world field given here overridden.
            fn world(&self, base: $crate::__private::WorldConfig) -> $crate::__private::WorldConfig {
                let mut w = base;
                macro_rules! set {
                    ($dst:expr, $src:expr) => {
                        if let Some(v) = $src.clone() {
                            $dst = v;
                        }
                    };
                }
                set!(w.beacons, self.beacons.clone());
                set!(w.straight_length_m, self.straight_length_m);
                set!(w.turn_radius_m, self.turn_radius_m);
                set!(w.speed, self.speed);
                set!(w.dt, self.dt);
                set!(w.lookahead_m, self.lookahead_m);
                set!(w.noise.along_track, self.along_track);
                set!(w.noise.cross_track, self.cross_track);
                set!(w.noise.heading_per_metre, self.heading_per_metre);
                set!(w.noise.heading_per_radian, self.heading_per_radian);
                set!(w.noise.sigma_r, self.sigma_r);
                set!(w.noise.sigma_phi, self.sigma_phi);
                set!(w.sensor.max_range, self.max_range);
                set!(w.sensor.field_of_view, self.field_of_view);
                set!(w.clutter_rate, self.clutter_rate);
                set!(w.detection_probability, self.detection_probability);
                set!(w.initial_sigma, self.initial_sigma);
                w
            }
        }
    };
}

pub use lab_config;

lab_config!(
    /// The poisoned web's config as JS passes it (`PoisonedWebConfig`); also the `base`
    /// of the gate and clutter sweeps.
    PoisonedConfigJs {
    seed: Option<u64>,
    gate: Option<f64>,
    new_over_gate: Option<f64>,
    provisional: Option<bool>,
    metric: Option<Metric>,
    association: Option<Association>,
});

impl PoisonedConfigJs {
    /// `base` with every field given here overridden: one place that turns the JS form
    /// into the core's, for the poisoned web and the sweeps built on it.
    pub fn over(&self, base: PoisonedConfig) -> PoisonedConfig {
        // A core field without a JS key keeps the base's value.
        #[allow(clippy::needless_update)]
        PoisonedConfig {
            world: self.world(base.world.clone()),
            seed: self.seed.unwrap_or(base.seed),
            gate: self.gate.unwrap_or(base.gate),
            new_over_gate: self.new_over_gate.unwrap_or(base.new_over_gate),
            provisional: self.provisional.unwrap_or(base.provisional),
            use_log_det: self.metric.map_or(base.use_log_det, |m| m == Metric::Likelihood),
            association: self.association.unwrap_or(base.association),
            ..base
        }
    }

    /// The first of `fields` (Rust names) given here, for a sweep that sets them itself.
    pub fn given(&self, fields: &[&'static str]) -> Option<&'static str> {
        fields.iter().copied().find(|&f| match f {
            "seed" => self.seed.is_some(),
            "gate" => self.gate.is_some(),
            "provisional" => self.provisional.is_some(),
            "clutter_rate" => self.clutter_rate.is_some(),
            "association" => self.association.is_some(),
            _ => false,
        })
    }
}

/// Reads an optional config object strictly (`undefined`/`null` → all defaults).
pub fn read<T: serde::de::DeserializeOwned + Default>(v: Option<JsValue>, what: &str) -> Result<T, JsError> {
    match v {
        Some(v) if !v.is_undefined() && !v.is_null() => from_js_strict(&v, what),
        _ => Ok(T::default()),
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
