//! ONNX models through tract: load from bytes once, optimise once with symbolic sizes, run on any
//! input size. The same code runs natively and in wasm (no file system, no threads).

use std::io::Cursor;
use thiserror::Error;
use tract_onnx::prelude::*;

/// Largest model accepted, bytes.
pub const MAX_MODEL_BYTES: usize = 64 * 1024 * 1024;

/// Why a model could not be loaded or run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// The bytes are not a model tract can load.
    #[error("model: cannot load ONNX bytes ({0})")]
    Load(String),
    /// The model has an unexpected interface.
    #[error("model: {0}")]
    Interface(String),
    /// Running the model failed.
    #[error("model: inference failed ({0})")]
    Run(String),
    /// The model produced NaN or infinite values.
    #[error("model: output {output} contains a non-finite value at position {position}")]
    NonFinite {
        /// Output index.
        output: usize,
        /// Flat position of the first bad value.
        position: usize,
    },
}

type Runnable = std::sync::Arc<TypedSimplePlan>;

/// A loaded, optimised ONNX model with float inputs and outputs.
#[derive(Clone)]
pub struct OnnxModel {
    plan: Runnable,
    input_names: Vec<String>,
    output_names: Vec<String>,
}

impl std::fmt::Debug for OnnxModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxModel")
            .field("inputs", &self.input_names)
            .field("outputs", &self.output_names)
            .finish()
    }
}

/// A float tensor: its shape and row-major values.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatTensor {
    /// Dimensions.
    pub shape: Vec<usize>,
    /// Values, row-major.
    pub values: Vec<f32>,
}

/// An input tensor of one of the element types the models use.
#[derive(Clone, Debug, PartialEq)]
pub enum InputTensor {
    /// 32-bit floats.
    F32(FloatTensor),
    /// 64-bit integers (indices), with their shape.
    I64(Vec<usize>, Vec<i64>),
}

impl OnnxModel {
    /// Like [`OnnxModel::from_bytes`], but parsing and optimising each distinct model only once
    /// per process (the last few are kept): every trial of an evaluation shares one plan.
    pub fn from_bytes_cached(bytes: &[u8]) -> Result<Self, ModelError> {
        static CACHE: std::sync::Mutex<Vec<(u64, usize, OnnxModel)>> =
            std::sync::Mutex::new(Vec::new());
        // FNV-1a: bytes that differ get another entry (a hash collision would need equal lengths too).
        let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        let key = (hash, bytes.len());
        if let Ok(cache) = CACHE.lock() {
            if let Some((_, _, model)) = cache.iter().find(|(h, n, _)| (*h, *n) == key) {
                return Ok(model.clone());
            }
        }
        let model = Self::from_bytes(bytes)?;
        if let Ok(mut cache) = CACHE.lock() {
            if cache.len() >= 8 {
                cache.remove(0);
            }
            cache.push((key.0, key.1, model.clone()));
        }
        Ok(model)
    }

    /// Loads and optimises the ONNX model in `bytes` (weights must be embedded).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ModelError> {
        if bytes.is_empty() {
            return Err(ModelError::Load("the byte buffer is empty".into()));
        }
        if bytes.len() > MAX_MODEL_BYTES {
            return Err(ModelError::Load(format!(
                "{} bytes is over the {MAX_MODEL_BYTES}-byte limit",
                bytes.len()
            )));
        }
        let onnx = tract_onnx::onnx();
        let proto = onnx
            .proto_model_for_read(&mut Cursor::new(bytes))
            .map_err(|e| ModelError::Load(format!("{e:#}")))?;
        // tract panics on a graph output that nothing produces (found by fuzzing): refuse it first.
        if let Some(graph) = &proto.graph {
            if let Some(name) = dangling_output(graph) {
                return Err(ModelError::Load(format!(
                    "graph output \"{name}\" is not produced by any node, input or initializer"
                )));
            }
        }
        let model = onnx
            .model_for_proto_model(&proto)
            .map_err(|e| ModelError::Load(format!("{e:#}")))?;
        let input_names = model
            .input_outlets()
            .map_err(|e| ModelError::Load(e.to_string()))?
            .iter()
            .map(|o| model.node(o.node).name.clone())
            .collect();
        let output_names = model
            .output_outlets()
            .map_err(|e| ModelError::Load(e.to_string()))?
            .iter()
            .map(|o| model.node(o.node).name.clone())
            .collect();
        let plan = model
            .into_optimized()
            .and_then(|m| m.into_runnable())
            .map_err(|e| ModelError::Load(format!("{e:#}")))?;
        Ok(Self {
            plan,
            input_names,
            output_names,
        })
    }

    /// Names of the model's inputs, in order.
    pub fn input_names(&self) -> &[String] {
        &self.input_names
    }

    /// Names of the model's outputs, in order.
    pub fn output_names(&self) -> &[String] {
        &self.output_names
    }

    /// Runs the model on float `inputs` (one per model input, in order); every output must be
    /// finite.
    pub fn run(&self, inputs: &[FloatTensor]) -> Result<Vec<FloatTensor>, ModelError> {
        let inputs: Vec<InputTensor> = inputs.iter().cloned().map(InputTensor::F32).collect();
        self.run_mixed(&inputs)
    }

    /// Runs the model on inputs of mixed element types.
    pub fn run_mixed(&self, inputs: &[InputTensor]) -> Result<Vec<FloatTensor>, ModelError> {
        if inputs.len() != self.input_names.len() {
            return Err(ModelError::Interface(format!(
                "expected {} inputs ({}), got {}",
                self.input_names.len(),
                self.input_names.join(", "),
                inputs.len()
            )));
        }
        let mut values = TVec::new();
        for (input, name) in inputs.iter().zip(&self.input_names) {
            let tensor = match input {
                InputTensor::F32(t) => Tensor::from_shape(&t.shape, &t.values),
                InputTensor::I64(shape, data) => Tensor::from_shape(shape, data),
            }
            .map_err(|e| ModelError::Interface(format!("input {name}: {e}")))?;
            values.push(tensor.into_tvalue());
        }
        let outputs = self
            .plan
            .run(values)
            .map_err(|e| ModelError::Run(format!("{e:#}")))?;
        let mut result = Vec::with_capacity(outputs.len());
        for (k, output) in outputs.iter().enumerate() {
            let view = output
                .to_plain_array_view::<f32>()
                .map_err(|e| ModelError::Interface(format!("output {k} is not f32: {e}")))?;
            let values: Vec<f32> = view.iter().copied().collect();
            if let Some(position) = values.iter().position(|v| !v.is_finite()) {
                return Err(ModelError::NonFinite {
                    output: k,
                    position,
                });
            }
            result.push(FloatTensor {
                shape: view.shape().to_vec(),
                values,
            });
        }
        Ok(result)
    }
}

/// The first output of `graph`, or of a graph nested in a node's attributes, whose name no
/// input, initializer or node output of that graph defines.
fn dangling_output(graph: &tract_onnx::pb::GraphProto) -> Option<String> {
    let defined: std::collections::HashSet<&str> = graph
        .input
        .iter()
        .map(|v| v.name.as_str())
        .chain(graph.initializer.iter().map(|t| t.name.as_str()))
        .chain(
            graph
                .node
                .iter()
                .flat_map(|n| n.output.iter().map(String::as_str)),
        )
        .collect();
    if let Some(output) = graph
        .output
        .iter()
        .find(|o| !defined.contains(o.name.as_str()))
    {
        return Some(output.name.clone());
    }
    graph
        .node
        .iter()
        .flat_map(|n| n.attribute.iter())
        .flat_map(|a| a.g.iter().chain(a.graphs.iter()))
        .find_map(dangling_output)
}

#[cfg(test)]
mod tests {
    use super::*;

    const AFFINE: &[u8] = include_bytes!("../../tests/fixtures/affine.onnx");

    #[test]
    fn affine_model_runs_on_any_row_count() {
        let model = OnnxModel::from_bytes(AFFINE).unwrap();
        assert_eq!(model.input_names(), ["x"]);
        for n in [1usize, 5, 40] {
            let values: Vec<f32> = (0..n * 3).map(|i| i as f32 - 4.0).collect();
            let out = model
                .run(&[FloatTensor {
                    shape: vec![n, 3],
                    values: values.clone(),
                }])
                .unwrap();
            assert_eq!(out[0].shape, vec![n, 3]);
            let expected: Vec<f32> = values.iter().map(|v| 2.0 * v + 1.0).collect();
            assert_eq!(out[0].values, expected);
        }
    }

    #[test]
    fn corrupt_and_truncated_models_are_errors() {
        assert!(OnnxModel::from_bytes(&[])
            .unwrap_err()
            .to_string()
            .contains("empty"));
        assert!(matches!(
            OnnxModel::from_bytes(b"not a model at all"),
            Err(ModelError::Load(_))
        ));
        assert!(matches!(
            OnnxModel::from_bytes(&AFFINE[..AFFINE.len() / 2]),
            Err(ModelError::Load(_))
        ));
    }

    #[test]
    fn an_output_nothing_produces_is_an_error_not_a_panic() {
        // Found by `cargo fuzz run onnx` (fuzz/artifacts): the graph's output is named "y" but
        // no node writes "y"; tract 0.23 panics on it ("no entry found for key").
        const CRASH: &[u8] = include_bytes!("../../tests/fixtures/fuzz/onnx-dangling-output.onnx");
        let error = OnnxModel::from_bytes(CRASH).unwrap_err().to_string();
        assert!(
            error.contains("graph output") && error.contains("not produced"),
            "{error}"
        );
        // The well-formed model still loads.
        assert!(OnnxModel::from_bytes(AFFINE).is_ok());
    }

    #[test]
    fn wrong_inputs_and_nan_outputs_are_errors() {
        let model = OnnxModel::from_bytes(AFFINE).unwrap();
        assert!(matches!(model.run(&[]), Err(ModelError::Interface(_))));
        let bad_shape = FloatTensor {
            shape: vec![2, 3],
            values: vec![0.0; 5],
        };
        assert!(matches!(
            model.run(&[bad_shape]),
            Err(ModelError::Interface(_))
        ));
        let nan = FloatTensor {
            shape: vec![1, 3],
            values: vec![0.0, f32::NAN, 0.0],
        };
        assert_eq!(
            model.run(&[nan]),
            Err(ModelError::NonFinite {
                output: 0,
                position: 1
            })
        );
    }
}
