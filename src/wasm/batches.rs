//! Many trials at once from JavaScript: per-stage timings and the module's memory.

use super::errors::{seed_from, text, to_js};
use crate::env::EnvKind;
use crate::plan::PlannerKind;
use wasm_bindgen::prelude::*;

/// Times every stage of every step of the trials of seeds `[seed_start, seed_end)`, like
/// `lsp-gnn bench --json`: `{ env, planner, steps, stages: { <stage>: { median_ms, p90_ms,
/// max_ms }, …, total }, trials_per_s, grid_cells }`. With `floor` (an embedded floor's name,
/// `env` then `university`), every trial is on that floor, like `bench --floor F --per-floor`.
#[wasm_bindgen]
pub fn bench(
    #[wasm_bindgen(unchecked_param_type = "string")] env: JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] planner: JsValue,
    seed_start: f64,
    seed_end: f64,
    floor: Option<String>,
) -> Result<JsValue, JsError> {
    let kind = EnvKind::parse(&text(&env, "env")?).map_err(|e| JsError::new(&e.to_string()))?;
    let planner = PlannerKind::parse(&text(&planner, "planner")?).map_err(|e| JsError::new(&e))?;
    let (a, b) = (seed_from(seed_start)?, seed_from(seed_end)?);
    if b <= a {
        return Err(JsError::new(&format!(
            "bench: the seed range {a}..{b} is empty"
        )));
    }
    let (source, name) = match floor {
        None => (crate::eval::WorldSource::Generated(kind), kind.name()),
        Some(floor) => {
            if kind != EnvKind::University {
                return Err(JsError::new(&format!(
                    "bench: a floor is a university floor, but env is {}",
                    kind.name()
                )));
            }
            let names = crate::env::university::floor_names();
            let Some(&name) = names.iter().find(|n| n.eq_ignore_ascii_case(&floor)) else {
                return Err(JsError::new(&format!(
                    "bench: no floor named {floor:?} (floors: {})",
                    names.join(", ")
                )));
            };
            (crate::eval::WorldSource::Floors(vec![name]), name)
        }
    };
    let report = crate::eval::bench(
        &source,
        name,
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
