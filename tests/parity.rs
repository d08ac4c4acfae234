//! Native results for a few fixed trials, kept in `tests/fixtures/parity.json`. The wasm tests
//! (`tests/web.rs`) and the node tests (`tests/js/`) check that wasm reproduces them bit for bit.
//! Regenerate after an intended change of behaviour: `LSP_GNN_BLESS=1 cargo test --test parity`.

use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::learned::ModelKind;
use lsp_gnn::estimate::models::embedded;
use lsp_gnn::eval::{run_trial, WorldSource};
use lsp_gnn::plan::PlannerKind;
use lsp_gnn::sim::SimConfig;
use serde_json::{json, Value};

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/parity.json");

fn native_results() -> Value {
    let mut trials = Vec::new();
    for kind in EnvKind::SYNTHETIC {
        for seed in [3u64, 8] {
            // Learned planners where models are embedded.
            let learned = embedded(kind, ModelKind::Gnn).is_some() && embedded(kind, ModelKind::Local).is_some();
            let planners: &[PlannerKind] = if learned { &PlannerKind::ALL } else { &PlannerKind::MODEL_FREE };
            for &planner in planners {
                let r = run_trial(&WorldSource::Generated(kind), seed, planner, SimConfig::default()).unwrap();
                trials.push(json!({"env": kind.name(), "seed": seed, "planner": planner.name(),
                    "success": r.success, "steps": r.steps, "cost_cells": r.cost_cells}));
            }
        }
    }
    json!({ "trials": trials })
}

#[test]
fn fixture_matches_native_results() {
    let results = native_results();
    if std::env::var("LSP_GNN_BLESS").is_ok() {
        std::fs::write(FIXTURE, serde_json::to_string_pretty(&results).unwrap() + "\n").unwrap();
    }
    let fixture: Value = serde_json::from_str(&std::fs::read_to_string(FIXTURE).unwrap()).unwrap();
    assert_eq!(results, fixture, "native results changed: bless the fixture if intended");
}
