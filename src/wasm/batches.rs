//! Many trials at once from JavaScript: per-stage timings and the module's memory.

use super::errors::{seed_from, text, to_js};
use crate::env::EnvKind;
use crate::plan::PlannerKind;
use wasm_bindgen::prelude::*;

/// Times every stage of every step of the trials of seeds `[seed_start, seed_end)`, like
/// `lsp-gnn bench --json`: `{ env, planner, steps, stages: { <stage>: { median_ms, p90_ms,
/// max_ms }, …, total }, trials_per_s }`.
#[wasm_bindgen]
pub fn bench(
    #[wasm_bindgen(unchecked_param_type = "string")] env: JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] planner: JsValue,
    seed_start: f64,
    seed_end: f64,
) -> Result<JsValue, JsError> {
    let kind = EnvKind::parse(&text(&env, "env")?).map_err(|e| JsError::new(&e.to_string()))?;
    let planner = PlannerKind::parse(&text(&planner, "planner")?).map_err(|e| JsError::new(&e))?;
    let (a, b) = (seed_from(seed_start)?, seed_from(seed_end)?);
    if b <= a {
        return Err(JsError::new(&format!(
            "bench: the seed range {a}..{b} is empty"
        )));
    }
    let source = crate::eval::WorldSource::Generated(kind);
    let report = crate::eval::bench(
        &source,
        kind.name(),
        planner,
        a..b,
        kind.sim_config(),
        &Default::default(),
    )
    .map_err(|e| JsError::new(&e.to_string()))?;
    to_js(&report)
}

/// Bytes of the module's linear memory. Wasm memory only grows, so after a trial this is the
/// peak the trial needed (plus the module's static data).
#[wasm_bindgen(js_name = memoryBytes)]
pub fn memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) * 65536) as f64
}
