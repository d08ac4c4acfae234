//! Our ONNX runtime (`estimate::onnx`) against tract, the general-purpose engine it replaced, on
//! every committed model and test model: the same outputs within f32 rounding, on random graphs
//! of 1 to 150 nodes (a reference independent of our kernels; tract is a dev-dependency only).
#![cfg(not(target_arch = "wasm32"))]

use lsp_gnn::estimate::learned::{edge_list_with_self_loops, neighbour_table_of_edges};
use lsp_gnn::estimate::onnx::{FloatTensor, InputTensor, OnnxModel};
use rand::{Rng, SeedableRng};
use std::io::Cursor;
use tract_onnx::prelude::*;

fn tract_outputs(bytes: &[u8], inputs: &[InputTensor]) -> Vec<f32> {
    let plan = tract_onnx::onnx()
        .model_for_read(&mut Cursor::new(bytes))
        .unwrap()
        .into_optimized()
        .unwrap()
        .into_runnable()
        .unwrap();
    let values: TVec<TValue> = inputs
        .iter()
        .map(|input| match input {
            InputTensor::F32(t) => Tensor::from_shape(&t.shape, &t.values).unwrap().into(),
            InputTensor::I64(shape, v) => Tensor::from_shape(shape, v).unwrap().into(),
        })
        .collect();
    let out = plan.run(values).unwrap();
    out[0]
        .to_plain_array_view::<f32>()
        .unwrap()
        .iter()
        .copied()
        .collect()
}

/// Random node features (`width` per node) and undirected edges of `n` nodes, in the inputs
/// `names`.
fn random_inputs(rng: &mut impl Rng, names: &[String], width: usize, n: usize) -> Vec<InputTensor> {
    let x = InputTensor::F32(FloatTensor {
        shape: vec![n, width],
        values: (0..n * width)
            .map(|k| {
                if k % width < 3 {
                    rng.random_range(0..2) as f32 // the one-hot class channels
                } else {
                    rng.random_range(0.0f32..2.0)
                }
            })
            .collect(),
    });
    let (mut src, mut dst, mut attr) = (Vec::new(), Vec::new(), Vec::new());
    for k in 1..n {
        let j = rng.random_range(0..k);
        let length = rng.random_range(0.05f32..3.0);
        src.extend([k, j]);
        dst.extend([j, k]);
        attr.extend([length, length]);
    }
    match names.len() {
        1 => vec![x],
        _ if names[1] == "src" => {
            let (s, d, a) = edge_list_with_self_loops(n, &src, &dst, &attr);
            let e = s.len();
            vec![
                x,
                InputTensor::I64(vec![e], s),
                InputTensor::I64(vec![e], d),
                InputTensor::F32(FloatTensor {
                    shape: vec![e],
                    values: a,
                }),
            ]
        }
        _ => {
            let (nbr, eattr, mask, k) = neighbour_table_of_edges(n, &src, &dst, &attr);
            vec![
                x,
                InputTensor::I64(vec![n, k], nbr),
                InputTensor::F32(FloatTensor {
                    shape: vec![n, k],
                    values: eattr,
                }),
                InputTensor::F32(FloatTensor {
                    shape: vec![n, k],
                    values: mask,
                }),
            ]
        }
    }
}

#[test]
fn every_model_gives_tracts_outputs_within_rounding() {
    let models: [(&str, &[u8]); 9] = [
        (
            "jintersection-gnn",
            include_bytes!("../models/jintersection-gnn.onnx"),
        ),
        (
            "jintersection-local",
            include_bytes!("../models/jintersection-local.onnx"),
        ),
        ("hallway-gnn", include_bytes!("../models/hallway-gnn.onnx")),
        (
            "hallway-local",
            include_bytes!("../models/hallway-local.onnx"),
        ),
        (
            "university-gnn",
            include_bytes!("../models/university-gnn.onnx"),
        ),
        (
            "university-local",
            include_bytes!("../models/university-local.onnx"),
        ),
        ("random-gnn", include_bytes!("../models/random-gnn.onnx")),
        (
            "neighbour-table gnn",
            include_bytes!("fixtures/jintersection-gnn-neighbour-table.onnx"),
        ),
        ("affine", include_bytes!("fixtures/affine.onnx")),
    ];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(18);
    let mut worst = 0.0f32;
    for (name, bytes) in models {
        let ours = OnnxModel::from_bytes(bytes).unwrap();
        for n in [1usize, 2, 3, 8, 30, 150] {
            let inputs = if name == "affine" {
                vec![InputTensor::F32(FloatTensor {
                    shape: vec![n, 3],
                    values: (0..n * 3).map(|_| rng.random_range(-5.0f32..5.0)).collect(),
                })]
            } else {
                // The width the model declares for x (6 or 9 for a GNN, 7 for a Local).
                let width = ours.input_dims("x").and_then(|d| d[1]).unwrap();
                random_inputs(&mut rng, ours.input_names(), width, n)
            };
            let got = &ours.run_mixed(&inputs).unwrap()[0].values;
            let expected = tract_outputs(bytes, &inputs);
            assert_eq!(got.len(), expected.len(), "{name}, {n} nodes");
            // f32 through up to eight layers, summed in another order: measured against the
            // graph's largest output (the hallway GNN's reach |15| and amplify rounding).
            let scale = 1.0 + expected.iter().fold(0.0f32, |m, v| m.max(v.abs()));
            for (a, b) in got.iter().zip(&expected) {
                let error = (a - b).abs() / scale;
                worst = worst.max(error);
                assert!(error <= 5e-5, "{name}, {n} nodes: ours {a}, tract {b}");
            }
        }
    }
    println!("largest difference from tract: {worst:e} (relative to 1 + the largest |output|)");
}
