//! Checked conversions of JS values: wasm-bindgen's glue trusts JS types (a number where `&str`
//! or `&[u8]` is declared corrupts memory instead of throwing), so every text and byte parameter
//! arrives as a `JsValue` and is checked here, and every failure is a JS `Error` naming it.

use crate::sim::SimConfig;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// Seeds from JS numbers: non-negative integers up to 2^53 (exactly representable).
pub(super) fn seed_from(value: f64) -> Result<u64, JsError> {
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= 9_007_199_254_740_992.0
    {
        Ok(value as u64)
    } else {
        Err(JsError::new(&format!(
            "seed {value} is not an integer between 0 and 2^53"
        )))
    }
}

pub(super) fn config_from(value: JsValue) -> Result<SimConfig, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(SimConfig::default());
    }
    if !value.is_object() || js_sys::Array::is_array(&value) {
        return Err(JsError::new(
            "config must be an object like { range_m: 12, step_m: 0.72 }",
        ));
    }
    // serde-wasm-bindgen reads the declared fields only, so unknown keys are caught here.
    for key in js_sys::Object::keys(value.unchecked_ref::<js_sys::Object>())
        .iter()
        .filter_map(|k| k.as_string())
    {
        if !SimConfig::FIELDS.contains(&key.as_str()) {
            return Err(JsError::new(&format!(
                "config: unknown field {key:?}, expected one of {}",
                SimConfig::FIELDS.join(", ")
            )));
        }
    }
    let config: SimConfig =
        serde_wasm_bindgen::from_value(value).map_err(|e| JsError::new(&format!("config: {e}")))?;
    config
        .validate()
        .map_err(|e| JsError::new(&format!("config: {e}")))?;
    Ok(config)
}

/// `value` as text, or an error naming the parameter.
pub(super) fn text(value: &JsValue, what: &str) -> Result<String, JsError> {
    value.as_string().ok_or_else(|| {
        JsError::new(&format!(
            "{what} must be a string (got {})",
            type_name(value)
        ))
    })
}

/// Like [`text`]; undefined and null are `None`.
pub(super) fn optional_text(value: &JsValue, what: &str) -> Result<Option<String>, JsError> {
    if value.is_undefined() || value.is_null() {
        Ok(None)
    } else {
        text(value, what).map(Some)
    }
}

/// `value` as bytes (a Uint8Array), or an error naming the parameter.
pub(super) fn bytes(value: &JsValue, what: &str) -> Result<Vec<u8>, JsError> {
    value
        .dyn_ref::<js_sys::Uint8Array>()
        .map(|array| array.to_vec())
        .ok_or_else(|| {
            JsError::new(&format!(
                "{what} must be a Uint8Array (got {})",
                type_name(value)
            ))
        })
}

/// Like [`bytes`]; undefined and null are `None`.
pub(super) fn optional_bytes(value: &JsValue, what: &str) -> Result<Option<Vec<u8>>, JsError> {
    if value.is_undefined() || value.is_null() {
        Ok(None)
    } else {
        bytes(value, what).map(Some)
    }
}

/// An f32 as the shortest decimal that reads back as it (0.4, not 0.4000000059604645).
pub(super) fn decimal(value: f32) -> f64 {
    value.to_string().parse().unwrap_or(f64::from(value))
}

pub(super) fn type_name(value: &JsValue) -> String {
    value.js_typeof().as_string().unwrap_or_default()
}

pub(super) fn to_js<T: Serialize>(value: &T) -> Result<JsValue, JsError> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&e.to_string()))
}

/// Cell indices given as numbers: each a whole number from 0 to 2³² − 1, else an error naming it.
pub(super) fn indices(values: &[f64], what: &str) -> Result<Vec<usize>, JsError> {
    values
        .iter()
        .map(|&v| {
            if v.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&v) {
                Ok(v as usize)
            } else {
                Err(JsError::new(&format!("{what} {v} is not a cell index")))
            }
        })
        .collect()
}
