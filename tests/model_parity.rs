//! The embedded models run by our ONNX runtime (`estimate::onnx`) give what PyTorch (PyG's GATv2Conv, the training form) gave
//! on fixture graphs (`tests/fixtures/model_parity-ENV.json`, written by
//! `training/make_fixture.py`), within 1e-4. The wasm twin of this test is in `tests/web.rs`.

use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::learned::{LearnedEstimator, ModelKind};
use lsp_gnn::estimate::models::embedded;

#[path = "support/model_parity.rs"]
mod support;

#[test]
fn the_models_match_pytorch_on_fixture_graphs() {
    for (env, fixture) in support::FIXTURES {
        assert!(support::check(env, fixture) > 100);
    }
}

/// The form GNN models were exported in before 2026-12-15 (a padded table of incoming neighbours,
/// the same weights as the embedded J-Intersection GNN) still loads and gives PyTorch's outputs.
#[test]
fn a_neighbour_table_model_still_matches_pytorch() {
    // The J-Intersection GNN of 2026-12-13 in its export form of then, against PyTorch's outputs
    // of those weights (the fixture written for it then).
    let old_form = include_bytes!("fixtures/jintersection-gnn-neighbour-table.onnx");
    let fixture = include_str!("fixtures/model_parity-jintersection-neighbour-table.json");
    assert!(support::check_model(EnvKind::JIntersection, ModelKind::Gnn, old_form, fixture) > 50);
}

/// A GNN of the 14-feature form (goal sight and openness; random weights, width 8,
/// `tests/fixtures/make_openness_fixture.py`) is read as that form and gives PyTorch's outputs
/// on graphs of `gen-data`.
#[test]
fn an_openness_model_matches_pytorch() {
    let model = include_bytes!("fixtures/gnn-openness.onnx");
    let fixture = include_str!("fixtures/model_parity-openness.json");
    let estimator = LearnedEstimator::from_bytes(ModelKind::Gnn, model).unwrap();
    assert_eq!(
        estimator.node_features(),
        lsp_gnn::graph::NodeFeatures::Openness
    );
    assert!(support::check_model(EnvKind::University, ModelKind::Gnn, model, fixture) > 100);
}

#[test]
fn a_mismatched_model_is_a_clear_error() {
    let gnn = embedded(EnvKind::JIntersection, ModelKind::Gnn).unwrap();
    let err = LearnedEstimator::from_bytes(ModelKind::Local, gnn)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("inputs are [x, src, dst, eattr], a Local model needs [x]"),
        "{err}"
    );
    let local = embedded(EnvKind::JIntersection, ModelKind::Local).unwrap();
    let err = LearnedEstimator::from_bytes(ModelKind::Gnn, local)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains(
            "inputs are [x], a GNN model needs [x, src, dst, eattr] or [x, nbr, eattr, mask]"
        ),
        "{err}"
    );
    assert!(LearnedEstimator::from_bytes(ModelKind::Gnn, &gnn[..gnn.len() / 3]).is_err());
}
