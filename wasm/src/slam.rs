//! `EkfSlam` for JavaScript: the core filter behind a class of camelCase methods.
//!
//! Every method is a conversion: JS values in, one call into [`ekf_slam::EkfSlam`], typed
//! arrays or plain objects out. Matrices leave as row-major `Float64Array`s.

use serde::de::{DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use super::config::config_from_js;
use super::reads::filter_reads;
use ekf_slam::filter::{Candidate, Config, Feature, FilterState, LandmarkState};
use ekf_slam::EkfSlam;
use ekf_slam_wasm_shared::convert::{
    array_from_js_strict, error, serde_message, slam_error, struct_fields, to_js, unknown_key,
};
use ekf_slam_wasm_shared::types::{EventArray, FeatureArray, SlamConfigArg, SlamConfigObject};

/// Reads `[{ r, phi, id? }]` strictly; a JS `Error` names the feature and its missing,
/// unknown or mistyped key.
pub fn features_from_js(value: &JsValue) -> Result<Vec<Feature>, JsError> {
    array_from_js_strict::<Feature>(value, "features")
}

/// The exported state's `format` tag.
const STATE_FORMAT: &str = "ekf-slam-state";
/// The exported state's format version.
const STATE_VERSION: u32 = 1;

/// The exported state: the format's tag and version, then [`FilterState`]'s own serde
/// form. Versioned, so a page can refuse a state from another format.
#[derive(Serialize)]
struct Exported<'a> {
    format: &'static str,
    version: u32,
    #[serde(flatten)]
    state: &'a FilterState,
}

/// A filter's full state as a JSON string. serde_json prints every f64 in its shortest
/// round-trip form (and keeps the sign of −0.0), so parsing it back is exact.
pub fn export_state_json(f: &EkfSlam) -> String {
    let state = f.export_state();
    // Every number in a filter is finite and every key a plain string: cannot fail.
    serde_json::to_string(&Exported { format: STATE_FORMAT, version: STATE_VERSION, state: &state }).unwrap_or_default()
}

/// Rebuilds a filter from [`export_state_json`]'s output; the core checks that the
/// pieces fit together.
///
/// The text is parsed by the engine's `JSON.parse`, which reads every number the
/// export printed (at most 17 significant digits) to the same f64, −0 included, and the
/// object is then read by [`FilterState`]'s own `Deserialize`: keeping a JSON parser out
/// of the module is most of the difference between this and the export.
///
/// # Errors
/// a JS `Error` for malformed JSON, another format or version, an unknown or
/// missing key ("invalid state JSON: …"), or a state whose pieces do not fit ("invalid
/// state: …").
pub fn import_state_json(json: &str) -> Result<EkfSlam, JsError> {
    let bad = |e: String| error(format!("invalid state JSON: {e}"));
    let value = js_sys::JSON::parse(json).map_err(|e| {
        bad(e.dyn_ref::<js_sys::Error>().map_or_else(|| "it does not parse".to_string(), |e| String::from(e.message())))
    })?;
    check_nested_keys(&value).map_err(bad)?;
    let mut header = Header::default();
    let de = serde_wasm_bindgen::Deserializer::from(value);
    let state =
        FilterState::deserialize(WithHeader { inner: de, header: &mut header }).map_err(|e| bad(serde_message(e)))?;
    if header.format.as_deref() != Some(STATE_FORMAT) || header.version != Some(STATE_VERSION) {
        return Err(bad(format!(
            "format {:?} version {:?}, expected {STATE_FORMAT:?} version {STATE_VERSION}",
            header.format, header.version
        )));
    }
    EkfSlam::from_state(state).map_err(slam_error)
}

/// Refuses a key unknown to the state's nested objects: `config`, every `landmarks[i]`
/// and `candidates[i]` (the state's only objects below the top, which the header's map
/// reading checks). serde-wasm-bindgen reads a struct by looking up the fields it
/// declares, so the `deny_unknown_fields` of those types never sees another key.
fn check_nested_keys(state: &JsValue) -> Result<(), String> {
    let get = |v: &JsValue, k: &str| js_sys::Reflect::get(v, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED);
    let check = |v: &JsValue, what: &str, known: &[&str]| -> Result<(), String> {
        // Not an object: the deserializer names the type it expected.
        if !v.is_object() || js_sys::Array::is_array(v) {
            return Ok(());
        }
        unknown_key(v.unchecked_ref(), known, what).map_or(Ok(()), Err)
    };
    if !state.is_object() {
        return Ok(());
    }
    check(&get(state, "config"), "config", struct_fields::<Config>())?;
    for (list, known) in [("landmarks", struct_fields::<LandmarkState>()), ("candidates", struct_fields::<Candidate>())]
    {
        let items = get(state, list);
        if let Some(items) = items.dyn_ref::<js_sys::Array>() {
            for (i, item) in items.iter().enumerate() {
                check(&item, &format!("{list}[{i}]"), known)?;
            }
        }
    }
    Ok(())
}

/// The exported state's `format` and `version`, as read.
#[derive(Default)]
struct Header {
    format: Option<String>,
    version: Option<u32>,
}

/// A deserializer of the exported state's object that takes its `format` and `version`
/// keys into a [`Header`] and hands every other key to [`FilterState`]'s own
/// `Deserialize`, which refuses any it does not know. (serde's `flatten` cannot be
/// combined with `deny_unknown_fields`, so an envelope struct would accept any key.)
struct WithHeader<'h, D> {
    inner: D,
    header: &'h mut Header,
}

impl<'de, D: Deserializer<'de>> Deserializer<'de> for WithHeader<'_, D> {
    type Error = D::Error;

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, D::Error> {
        self.inner.deserialize_map(HeaderVisitor { visitor, header: self.header })
    }

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, D::Error> {
        self.inner.deserialize_any(visitor)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option unit
        unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
    }
}

/// Visits the state's object, filtering the header out of its entries.
struct HeaderVisitor<'h, V> {
    visitor: V,
    header: &'h mut Header,
}

impl<'de, V: Visitor<'de>> Visitor<'de> for HeaderVisitor<'_, V> {
    type Value = V::Value;

    fn expecting(&self, f: &mut core::fmt::Formatter) -> core::fmt::Result {
        f.write_str("an exported filter state (a JSON object)")
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V::Value, A::Error> {
        self.visitor.visit_map(HeaderlessMap { map, header: self.header })
    }
}

/// The state's entries without `format` and `version`.
struct HeaderlessMap<'h, A> {
    map: A,
    header: &'h mut Header,
}

impl<'de, A: MapAccess<'de>> MapAccess<'de> for HeaderlessMap<'_, A> {
    type Error = A::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, A::Error> {
        loop {
            let Some(key) = self.map.next_key::<String>()? else { return Ok(None) };
            match key.as_str() {
                "format" => self.header.format = Some(self.map.next_value()?),
                "version" => self.header.version = Some(self.map.next_value()?),
                other => return seed.deserialize(other.into_deserializer()).map(Some),
            }
        }
    }

    fn next_value_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<T::Value, A::Error> {
        self.map.next_value_seed(seed)
    }
}

/// The EKF-SLAM filter: μ = [x y θ | m₁ₓ m₁ᵧ | …] of dimension `dim = 3 + 2N` and its
/// covariance Σ. Matrices are returned as row-major `Float64Array` copies unless the
/// method says "view".
#[wasm_bindgen(js_name = EkfSlam)]
pub struct WasmEkfSlam {
    inner: EkfSlam,
}

impl WasmEkfSlam {
    /// The core filter.
    pub fn filter(&self) -> &EkfSlam {
        &self.inner
    }
    /// Wraps a core filter.
    pub fn from_filter(inner: EkfSlam) -> Self {
        WasmEkfSlam { inner }
    }
}

filter_reads!(WasmEkfSlam, EkfSlam, "the filter");

#[wasm_bindgen(js_class = EkfSlam)]
impl WasmEkfSlam {
    /// A filter at `config.initialPose` with Σ = `config.initialCovariance` and an empty
    /// map. Every config field is optional (see `SlamConfig` for the defaults). Throws
    /// on an unknown field, a mistyped value or a value out of its domain, naming the field.
    #[wasm_bindgen(constructor)]
    pub fn new(config: Option<SlamConfigArg>) -> Result<WasmEkfSlam, JsError> {
        let c = config_from_js(config.as_ref().map(|c| c.as_ref()), "config")?;
        Ok(WasmEkfSlam { inner: EkfSlam::new(c).map_err(slam_error)? })
    }

    /// The full config, every field present.
    pub fn config(&self) -> SlamConfigObject {
        to_js(self.inner.config()).into()
    }

    /// Drives the pose along the exact arc of (v, ω) for dt (m/s, rad/s, s). Throws on a
    /// non-finite input, dt outside (0, maxDt], |v| > maxSpeed, |ω| > maxTurnRate (naming
    /// the input and the limit), or a step that would leave maxPosition; the filter is
    /// then unchanged.
    pub fn predict(&mut self, v: f64, omega: f64, dt: f64) -> Result<(), JsError> {
        self.inner.predict(v, omega, dt).map_err(slam_error)
    }

    /// Folds in one sensor frame `[{ r, phi, id? }]` (range in m, bearing in rad from the
    /// heading). With `id` the correspondence is known (the first sighting of an id gives
    /// birth to it); without, the filter associates. Call it once per frame, also with
    /// `[]`, so missed landmarks lose existence evidence.
    ///
    /// Returns one event per feature, in order, then one `retired` event per landmark
    /// deleted at the end of the frame. Throws on a malformed feature, a non-finite value,
    /// r ≤ 0, r > maxMeasurementRange, a landmark it would create beyond maxPosition, or a
    /// frame naming more new landmark ids than `maxLandmarks` leaves room for; the filter
    /// is then unchanged. (A bare feature that would be born into a full map is no error:
    /// its event is `mapFull`. A feature whose correction Σ is too ill-conditioned to take
    /// is no error either: its event is `rejected` with nis Infinity, and it changed nothing.)
    pub fn observe(&mut self, features: FeatureArray) -> Result<EventArray, JsError> {
        let fs = features_from_js(&features)?;
        let events = self.inner.observe(&fs).map_err(slam_error)?;
        Ok(to_js(&events).into())
    }

    /// Deletes the landmark with this id (its two rows and columns of Σ). Throws on an
    /// unknown id.
    #[wasm_bindgen(js_name = retireLandmark)]
    pub fn retire_landmark(&mut self, id: u32) -> Result<(), JsError> {
        self.inner.retire_landmark(id).map_err(slam_error)
    }

    /// The "diagonal only" ablation: zeroes every pose–map and map–map block of Σ.
    #[wasm_bindgen(js_name = cutCorrelations)]
    pub fn cut_correlations(&mut self) {
        self.inner.cut_correlations()
    }

    /// Everything the filter is (μ, Σ, ids, config, candidates, existence, counters) as a
    /// JSON string; `EkfSlam.importState` rebuilds it bit for bit.
    #[wasm_bindgen(js_name = exportState)]
    pub fn export_state(&self) -> String {
        export_state_json(&self.inner)
    }

    /// A filter from `exportState()`'s JSON. Throws on malformed JSON, an unknown key or
    /// a state whose pieces do not fit together, naming the problem: sizes (checked before
    /// anything proportional to them is allocated), ids, existence and candidate fields,
    /// non-finite numbers, an unwrapped heading, a position beyond maxPosition, and a Σ that
    /// fails `checkCovariance()` ("invalid state: Σ is not positive semi-definite …: row
    /// 17: …"). Costs the n³/6 of that check.
    #[wasm_bindgen(js_name = importState)]
    pub fn import_state(json: &str) -> Result<WasmEkfSlam, JsError> {
        Ok(WasmEkfSlam { inner: import_state_json(json)? })
    }

    /// An independent copy.
    #[wasm_bindgen(js_name = clone)]
    pub fn clone_filter(&self) -> WasmEkfSlam {
        WasmEkfSlam { inner: self.inner.clone() }
    }
}
