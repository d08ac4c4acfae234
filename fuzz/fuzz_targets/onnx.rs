//! ONNX model bytes: any bytes load as a model or give an error; a loaded model runs on a small
//! graph in the inputs its names ask for (the edge-list or neighbour-table GNN, the per-node
//! Local model, or any float inputs) or gives an error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use lsp_gnn::estimate::onnx::{FloatTensor, InputTensor, OnnxModel};

fn floats(shape: Vec<usize>) -> InputTensor {
    let n = shape.iter().product();
    InputTensor::F32(FloatTensor {
        shape,
        values: (0..n).map(|k| (k % 7) as f32 * 0.3 - 0.5).collect(),
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(model) = OnnxModel::from_bytes(data) else {
        return;
    };
    let names: Vec<&str> = model.input_names().iter().map(String::as_str).collect();
    let inputs: Vec<InputTensor> = names
        .iter()
        .map(|&name| match (name, names.len()) {
            ("x", 4) => floats(vec![3, 6]),
            ("x", _) => floats(vec![3, 7]),
            ("src", _) => InputTensor::I64(vec![5], vec![0, 1, 2, 1, 2]),
            ("dst", _) => InputTensor::I64(vec![5], vec![0, 1, 2, 0, 1]),
            ("nbr", _) => InputTensor::I64(vec![3, 2], vec![0, 1, 1, 0, 2, 2]),
            ("eattr", 4) if names.contains(&"src") => floats(vec![5]),
            _ => floats(vec![3, 2]),
        })
        .collect();
    let _ = model.run_mixed(&inputs);
});
