//! Native results for a few fixed trials of every environment and planner, kept in
//! `tests/fixtures/parity.json`: cost, steps and a fingerprint of the whole trajectory. The wasm
//! tests (`tests/web.rs`) and the node tests (`tests/js/`) check that wasm reproduces them bit for
//! bit. Regenerate after an intended change of behaviour:
//! `LSP_GNN_BLESS=1 cargo test --release --test parity`.

use lsp_gnn::env::EnvKind;
use lsp_gnn::plan::PlannerKind;
use lsp_gnn::trial::Trial;
use serde_json::{json, Value};

#[path = "support/fingerprint.rs"]
mod fingerprint;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/parity.json");

/// Seeds per environment: two of each generated environment, one university floor (its trials
/// are the longest).
fn seeds(kind: EnvKind) -> &'static [u64] {
    if kind == EnvKind::University {
        &[3]
    } else {
        &[3, 8]
    }
}

fn native_results() -> Value {
    let mut trials = Vec::new();
    for kind in EnvKind::ALL {
        for &seed in seeds(kind) {
            for planner in PlannerKind::ALL {
                let world = kind.generate(seed).unwrap();
                let mut trial =
                    Trial::in_env(world, planner, kind.sim_config(), Some(kind)).unwrap();
                let r = trial.run();
                let flat: Vec<f32> = trial.trajectory().iter().flat_map(|p| [p.x, p.y]).collect();
                trials.push(json!({"env": kind.name(), "seed": seed, "planner": planner.name(),
                    "success": r.success, "steps": r.steps, "cost_cells": r.cost_cells,
                    "trajectory_points": flat.len() / 2, "trajectory_fingerprint": fingerprint::of(&flat)}));
            }
        }
    }
    json!({ "trials": trials })
}

#[test]
fn fixture_matches_native_results() {
    let results = native_results();
    if std::env::var("LSP_GNN_BLESS").is_ok() {
        std::fs::write(
            FIXTURE,
            serde_json::to_string_pretty(&results).unwrap() + "\n",
        )
        .unwrap();
    }
    let fixture: Value = serde_json::from_str(&std::fs::read_to_string(FIXTURE).unwrap()).unwrap();
    assert_eq!(
        results, fixture,
        "native results changed: bless the fixture if intended"
    );
}
