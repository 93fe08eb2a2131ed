//! The filter's config as JS sees it: one flat object of camelCase keys, every key
//! optional, a missing key meaning the chapter's default ([`Config::default`]). The keys
//! and their types are [`Config`]'s own serde form; this module reads it strictly and
//! validates it.

use wasm_bindgen::prelude::*;

use ekf_slam::filter::Config;
use ekf_slam_wasm_shared::convert::{from_js_strict, slam_error};

/// A validated core config from an optional JS config object (`undefined` or `null`
/// means all defaults). `what` names the object in messages.
///
/// # Errors
/// a JS `Error` naming the first unknown or mistyped key, or the first field out
/// of its domain ([`Config::validate`]) by its camelCase key.
pub fn config_from_js(value: Option<&JsValue>, what: &str) -> Result<Config, JsError> {
    let c = match value {
        Some(v) if !v.is_undefined() && !v.is_null() => from_js_strict::<Config>(v, what)?,
        _ => Config::default(),
    };
    c.validate().map_err(slam_error)?;
    Ok(c)
}
