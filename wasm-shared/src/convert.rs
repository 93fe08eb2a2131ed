//! Conversions between JS values and Rust types, and from [`SlamError`] to a JS `Error`.
//!
//! Why a strict reader of its own: serde-wasm-bindgen reads a struct by looking up the
//! struct's declared field names on the JS object, so it never sees a key the struct does
//! not declare and `#[serde(deny_unknown_fields)]` has no effect; and serde's type errors
//! ("invalid type: string, expected f64") do not say which field was wrong. A course page
//! that misspells `sigmaR` as `sigma_r` must get an error naming `sigma_r`, not a filter
//! that silently ran with the default.

use serde::de::{self, DeserializeOwned, Visitor};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use ekf_slam::filter::SlamError;

/// `lower_snake` → `lowerCamel`: the core names config fields the Rust way, JS callers
/// know them by their camelCase keys.
pub fn camel_case(snake: &str) -> String {
    let mut out = String::with_capacity(snake.len());
    let mut upper = false;
    for c in snake.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

/// A [`SlamError`] as a JS `Error` whose message is the error's `Display` text, with a
/// config field (of an invalid config or of a plausibility limit) named by its JS
/// (camelCase) key.
pub fn slam_error(e: SlamError) -> JsError {
    JsError::new(&e.message_naming_fields(camel_case))
}

/// A JS `Error` with this message.
pub fn error(msg: impl AsRef<str>) -> JsError {
    JsError::new(msg.as_ref())
}

/// The field names serde's derived `Deserialize` declares for `T` (already renamed, so
/// camelCase for our structs): read off by a deserializer that only answers
/// `deserialize_struct` and records what it was asked for.
pub fn struct_fields<T: DeserializeOwned>() -> &'static [&'static str] {
    struct Probe<'a>(&'a mut &'static [&'static str]);
    #[derive(Debug)]
    struct Stop;
    impl core::fmt::Display for Stop {
        fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
            f.write_str("probe")
        }
    }
    impl std::error::Error for Stop {}
    impl de::Error for Stop {
        fn custom<M: core::fmt::Display>(_: M) -> Self {
            Stop
        }
    }
    impl<'de> de::Deserializer<'de> for Probe<'_> {
        type Error = Stop;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
            Err(Stop)
        }
        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _: &'static str,
            fields: &'static [&'static str],
            _: V,
        ) -> Result<V::Value, Stop> {
            *self.0 = fields;
            Err(Stop)
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option unit
            unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
        }
    }
    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Probe(&mut fields));
    fields
}

/// The own enumerable keys of a JS object.
fn keys(obj: &js_sys::Object) -> Vec<String> {
    js_sys::Object::keys(obj).iter().filter_map(|k| k.as_string()).collect()
}

/// "`what`: unknown field `k`; expected one of …" for the first key of `obj` not in
/// `known` (the field names of a `Deserialize`, from [`struct_fields`]); `None` if there
/// is none.
pub fn unknown_key(obj: &js_sys::Object, known: &[&str], what: &str) -> Option<String> {
    keys(obj)
        .into_iter()
        .find(|k| !known.contains(&k.as_str()))
        .map(|k| format!("{what}: unknown field `{k}`; expected one of {}", known.join(", ")))
}

/// Reads a plain JS object into `T`, strictly: a key `T` does not declare is an error
/// naming it, and a value of the wrong type is an error naming its key.
///
/// `what` names the object in messages (`"config"`, `"features[2]"`). To find the culprit
/// of a failed read it re-reads the object one key at a time; a re-read that fails only
/// for want of a required field blames no key, and a read that fails for no single key
/// (a required field missing) reports serde's own message ("missing field `phi`").
pub fn from_js_strict<T: DeserializeOwned>(value: &JsValue, what: &str) -> Result<T, JsError> {
    if !value.is_object() || js_sys::Array::is_array(value) {
        return Err(error(format!("{what} must be a plain object, got {}", type_name(value))));
    }
    let obj: &js_sys::Object = value.unchecked_ref();
    unknown_key(obj, struct_fields::<T>(), what).map_or(Ok(()), |e| Err(error(e)))?;
    let present = keys(obj);
    match serde_wasm_bindgen::from_value::<T>(value.clone()) {
        Ok(t) => Ok(t),
        Err(whole) => {
            for k in &present {
                let single = js_sys::Object::new();
                let v = js_sys::Reflect::get(obj, &JsValue::from_str(k)).unwrap_or(JsValue::UNDEFINED);
                // Setting a key on a fresh object cannot fail.
                let _ = js_sys::Reflect::set(&single, &JsValue::from_str(k), &v);
                if let Err(e) = serde_wasm_bindgen::from_value::<T>(single.into()) {
                    let msg = serde_message(e);
                    if !msg.starts_with("missing field") {
                        return Err(error(format!("{what} field `{k}`: {msg}")));
                    }
                }
            }
            Err(error(format!("{what}: {}", serde_message(whole))))
        }
    }
}

/// The message of a serde-wasm-bindgen error (its `Display` is the JS `Error`'s
/// `toString()`, with an "Error: " prefix).
pub fn serde_message(e: serde_wasm_bindgen::Error) -> String {
    let v: JsValue = e.into();
    match v.dyn_ref::<js_sys::Error>() {
        Some(err) => String::from(err.message()),
        None => format!("{v:?}"),
    }
}

/// A short description of a JS value's type for error messages.
pub fn type_name(v: &JsValue) -> String {
    if v.is_null() {
        "null".into()
    } else if js_sys::Array::is_array(v) {
        "an array".into()
    } else {
        v.js_typeof().as_string().unwrap_or_default()
    }
}

/// Reads a JS array of plain objects, each strictly (see [`from_js_strict`]).
pub fn array_from_js_strict<T: DeserializeOwned>(value: &JsValue, what: &str) -> Result<Vec<T>, JsError> {
    if !js_sys::Array::is_array(value) {
        return Err(error(format!("{what} must be an array, got {}", type_name(value))));
    }
    let arr: &js_sys::Array = value.unchecked_ref();
    let mut out = Vec::with_capacity(arr.length() as usize);
    for (i, item) in arr.iter().enumerate() {
        out.push(from_js_strict::<T>(&item, &format!("{what}[{i}]"))?);
    }
    Ok(out)
}

/// Any serializable value as a JS value: structs become plain objects.
pub fn to_js<T: serde::Serialize + ?Sized>(value: &T) -> JsValue {
    // Our structs hold only numbers, strings, bools and arrays of them: serialization
    // cannot fail (u64 counters stay far below 2⁵³). A struct with a `#[serde(flatten)]`
    // field serializes as a map, which must become a plain object like the others, not
    // a JS `Map`.
    let serializer = serde_wasm_bindgen::Serializer::new().serialize_maps_as_objects(true);
    value.serialize(&serializer).unwrap_or(JsValue::UNDEFINED)
}

/// A fixed-size matrix's entries in row-major order (nalgebra stores column-major).
pub fn row_major<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Vec<f64> {
    let mut out = Vec::with_capacity(R * C);
    for r in 0..R {
        for c in 0..C {
            out.push(m[(r, c)]);
        }
    }
    out
}
