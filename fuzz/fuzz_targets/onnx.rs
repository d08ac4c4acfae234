//! ONNX model bytes: any bytes load as a model or give an error; a loaded model runs on a small
//! input or gives an error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use lsp_gnn::estimate::onnx::{FloatTensor, OnnxModel};

fuzz_target!(|data: &[u8]| {
    if let Ok(model) = OnnxModel::from_bytes(data) {
        let _ = model.run(&[FloatTensor {
            shape: vec![2, 3],
            values: vec![0.5; 6],
        }]);
    }
});
