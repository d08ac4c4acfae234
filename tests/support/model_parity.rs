//! Shared by `tests/model_parity.rs` (native) and `tests/web.rs` (wasm): the runtime's outputs of an
//! embedded model pair equal PyTorch's on the fixture graphs of its environment, within
//! 1e-4 + 1e-4 × |value|.

use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::learned::{LearnedEstimator, ModelKind};
use lsp_gnn::estimate::models::embedded;

/// The fixtures written by `training/make_fixture.py`, one per environment with models.
pub const FIXTURES: [(EnvKind, &str); 4] = [
    (
        EnvKind::JIntersection,
        include_str!("../fixtures/model_parity-jintersection.json"),
    ),
    (
        EnvKind::ParallelHallway,
        include_str!("../fixtures/model_parity-hallway.json"),
    ),
    (
        EnvKind::University,
        include_str!("../fixtures/model_parity-university.json"),
    ),
    (
        EnvKind::Random,
        include_str!("../fixtures/model_parity-random.json"),
    ),
];

/// Checks both models of `env` against `fixture`; returns the number of outputs compared.
pub fn check(env: EnvKind, fixture: &str) -> usize {
    [ModelKind::Gnn, ModelKind::Local]
        .into_iter()
        .map(|kind| {
            check_model(
                env,
                kind,
                embedded(env, kind).expect("the model is embedded"),
                fixture,
            )
        })
        .sum()
}

/// Checks the model `bytes` of `kind` (trained for `env`) against `fixture`; returns the number
/// of outputs compared.
pub fn check_model(env: EnvKind, kind: ModelKind, bytes: &[u8], fixture: &str) -> usize {
    let fixture: serde_json::Value = serde_json::from_str(fixture).unwrap();
    assert_eq!(fixture["model"], env.name());
    let graphs = fixture["graphs"].as_array().unwrap();
    assert!(graphs.len() >= 4);
    let mut compared = 0;
    let key = if kind == ModelKind::Gnn {
        "gnn_out"
    } else {
        "local_out"
    };
    {
        let model = LearnedEstimator::from_bytes(kind, bytes).unwrap();
        for g in graphs {
            let x: Vec<Vec<f32>> = serde_json::from_value(g["x"].clone()).unwrap();
            if kind == ModelKind::Gnn {
                assert!(x
                    .iter()
                    .all(|row| row.len() == model.node_features().count()));
            }
            let x: Vec<f32> = x.concat();
            let local_x: Vec<[f32; 7]> = serde_json::from_value(g["local_x"].clone()).unwrap();
            let edges: [Vec<usize>; 2] = serde_json::from_value(g["edge_index"].clone()).unwrap();
            let attr: Vec<f32> = serde_json::from_value(g["edge_attr"].clone()).unwrap();
            let expected: Vec<[f32; 3]> = serde_json::from_value(g[key].clone()).unwrap();
            let got = model
                .outputs_of(&x, &local_x, &edges[0], &edges[1], &attr)
                .unwrap();
            assert_eq!(got.len(), expected.len());
            for (a, b) in got.iter().flatten().zip(expected.iter().flatten()) {
                // f32 through eight layers summed in another order: 1e-4 plus 1e-4 of the value.
                // The hallway GNN's outputs reach |15| (PyG and the export form already differ
                // by 5e-5 in torch; tract, the runtime used before 2026-12-18, by up to 2.7e-4 at -5.9): a logit off by 1e-3 moves
                // ps by under 2.5e-4.
                assert!(
                    (a - b).abs() <= 1e-4 + 1e-4 * b.abs(),
                    "{env:?} {kind:?}: ours {a} vs torch {b}"
                );
                compared += 1;
            }
        }
    }
    compared
}
