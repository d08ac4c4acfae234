//! In wasm (`wasm-pack test --node`): a Session driven to the goal reproduces the native cost,
//! step count and trajectory of the same seed, bit for bit, for every environment and planner
//! (fixture written by `tests/parity.rs`).
#![cfg(target_arch = "wasm32")]

use lsp_gnn::wasm::{generate_map, Session};
use wasm_bindgen::JsValue;
use wasm_bindgen_test::*;

const FIXTURE: &str = include_str!("fixtures/parity.json");

#[path = "support/fingerprint.rs"]
mod fingerprint;

fn js(text: &str) -> JsValue {
    JsValue::from_str(text)
}

const NONE: JsValue = JsValue::UNDEFINED;

#[wasm_bindgen_test]
fn sessions_reproduce_native_costs() {
    let fixture: serde_json::Value = serde_json::from_str(FIXTURE).unwrap();
    let trials = fixture["trials"].as_array().unwrap();
    assert!(trials.len() >= 25, "every environment and planner");
    for t in trials {
        let (env, seed, planner) = (
            t["env"].as_str().unwrap(),
            t["seed"].as_u64().unwrap(),
            t["planner"].as_str().unwrap(),
        );
        let mut session = Session::new(js(env), seed as f64, js(planner), NONE).unwrap();
        let mut steps = 0u64;
        while !session.step() {
            steps += 1;
        }
        let stats: serde_json::Value =
            serde_wasm_bindgen::from_value(session.stats().unwrap()).unwrap();
        assert_eq!(stats["success"], t["success"], "{env} {seed} {planner}");
        assert_eq!(
            stats["steps"].as_u64(),
            t["steps"].as_u64(),
            "{env} {seed} {planner}"
        );
        assert_eq!(steps + 1, t["steps"].as_u64().unwrap());
        assert_eq!(
            stats["costCells"].as_f64(),
            t["cost_cells"].as_f64(),
            "{env} {seed} {planner}: cost differs from native"
        );
        let trajectory = session.trajectory();
        assert_eq!(
            Some(trajectory.len() as u64 / 2),
            t["trajectory_points"].as_u64(),
            "{env} {seed} {planner}"
        );
        assert_eq!(
            fingerprint::of(&trajectory),
            t["trajectory_fingerprint"].as_str().unwrap(),
            "{env} {seed} {planner}: trajectory differs from native"
        );
    }
}

#[wasm_bindgen_test]
fn bad_inputs_are_errors_not_panics() {
    assert!(Session::new(js("maze"), 0.0, js("known"), NONE).is_err());
    assert!(Session::new(js("hallway"), -1.0, js("known"), NONE).is_err());
    assert!(Session::new(js("hallway"), 0.5, js("known"), NONE).is_err());
    assert!(Session::new(js("hallway"), f64::NAN, js("known"), NONE).is_err());
    assert!(Session::new(js("hallway"), 0.0, js("teleport"), NONE).is_err());
    assert!(Session::from_map(js("{"), js("known"), NONE, NONE, NONE).is_err());
    let map = generate_map(js("jintersection"), 1.0).unwrap();
    assert!(Session::from_map(js(&map), js("known"), NONE, NONE, NONE).is_ok());
    let walled = map.replace("\"x\": 75.0", "\"x\": 1.0");
    assert!(Session::from_map(js(&walled), js("known"), NONE, NONE, NONE).is_err());
    // Wrong JS types are errors too, not memory corruption.
    assert!(Session::new(JsValue::from_f64(7.0), 0.0, js("known"), NONE).is_err());
    assert!(Session::from_map(JsValue::NULL, js("known"), NONE, NONE, NONE).is_err());
    assert!(Session::from_map(
        js(&map),
        js("lsp-gnn"),
        NONE,
        js("jintersection"),
        js("model.onnx")
    )
    .is_err());
    assert!(Session::new(js("hallway"), 0.0, js("known"), JsValue::from_f64(3.0)).is_err());
}

#[wasm_bindgen_test]
fn the_onnx_runtime_runs_a_model_in_wasm() {
    use lsp_gnn::estimate::onnx::{FloatTensor, OnnxModel};
    let model = OnnxModel::from_bytes(include_bytes!("fixtures/affine.onnx")).unwrap();
    let out = model
        .run(&[FloatTensor {
            shape: vec![2, 3],
            values: vec![0.0, 1.0, 2.0, -1.0, 0.5, 4.0],
        }])
        .unwrap();
    assert_eq!(out[0].values, vec![1.0, 3.0, 5.0, -1.0, 2.0, 9.0]);
    assert!(OnnxModel::from_bytes(b"garbage").is_err());
}

#[path = "support/model_parity.rs"]
mod support;

#[wasm_bindgen_test]
fn the_models_in_wasm_match_pytorch_on_fixture_graphs() {
    for (env, fixture) in support::FIXTURES {
        assert!(support::check(env, fixture) > 100);
    }
}
