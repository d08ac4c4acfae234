//! The embedded J-Intersection models run by tract give what PyTorch (PyG's GATv2Conv, the
//! training form) gave on fixture graphs (`tests/fixtures/model_parity.json`, written by
//! `training/make_fixture.py`), within 1e-4. The wasm twin of this test is in `tests/web.rs`.

use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::learned::{LearnedEstimator, ModelKind};
use lsp_gnn::estimate::models::embedded;

#[test]
fn tract_matches_pytorch_on_fixture_graphs() {
    let fixture: serde_json::Value = serde_json::from_str(include_str!("fixtures/model_parity.json")).unwrap();
    let graphs = fixture["graphs"].as_array().unwrap();
    assert!(graphs.len() >= 4);
    for (kind, key) in [(ModelKind::Gnn, "gnn_out"), (ModelKind::Local, "local_out")] {
        let model = LearnedEstimator::from_bytes(kind, embedded(EnvKind::JIntersection, kind).unwrap()).unwrap();
        for g in graphs {
            let x: Vec<[f32; 6]> = serde_json::from_value(g["x"].clone()).unwrap();
            let local_x: Vec<[f32; 7]> = serde_json::from_value(g["local_x"].clone()).unwrap();
            let edges: [Vec<usize>; 2] = serde_json::from_value(g["edge_index"].clone()).unwrap();
            let attr: Vec<f32> = serde_json::from_value(g["edge_attr"].clone()).unwrap();
            let expected: Vec<[f32; 3]> = serde_json::from_value(g[key].clone()).unwrap();
            let got = model.outputs_of(&x, &local_x, &edges[0], &edges[1], &attr).unwrap();
            for (a, b) in got.iter().flatten().zip(expected.iter().flatten()) {
                assert!((a - b).abs() <= 1e-4, "{kind:?}: tract {a} vs torch {b}");
            }
        }
    }
}

#[test]
fn a_mismatched_model_is_a_clear_error() {
    let gnn = embedded(EnvKind::JIntersection, ModelKind::Gnn).unwrap();
    let err = LearnedEstimator::from_bytes(ModelKind::Local, gnn).err().unwrap().to_string();
    assert!(err.contains("inputs are [x, nbr, eattr, mask], a Local model needs [x]"), "{err}");
    assert!(LearnedEstimator::from_bytes(ModelKind::Gnn, &gnn[..gnn.len() / 3]).is_err());
}
