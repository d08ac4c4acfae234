//! ONNX models run by our own small interpreter: load from bytes once (constant parts folded),
//! run on any input size. The same code runs natively and in wasm and gives the same bits in both
//! (fixed summation order, libm's exp). The models are tiny (width 8–32, ~130 nodes), so a
//! general-purpose engine's per-operator cost dominated their inference; see docs/performance.md.

mod fused;
mod ops;
mod proto;
mod tensor;

use fused::FusedGnn;
use ops::Op;
use prost::Message;
use std::collections::HashMap;
use std::sync::Arc;
use tensor::{Data, Tensor};
use thiserror::Error;

/// Largest model accepted, bytes.
pub const MAX_MODEL_BYTES: usize = 64 * 1024 * 1024;

/// Why a model could not be loaded or run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// The bytes are not a model this runtime can load.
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

/// One node of the plan: its operator and where its inputs and output live.
#[derive(Debug)]
struct Step {
    name: String,
    op_type: String,
    op: Op,
    inputs: Vec<Option<usize>>,
    output: usize,
    /// Slots whose last reader is this step, freed after it.
    release: Vec<usize>,
}

/// A declared graph input: its slot, element type and (fixed or symbolic) dimensions.
#[derive(Debug)]
struct GraphInput {
    name: String,
    slot: usize,
    elem_type: i32,
    dims: Option<Vec<Option<usize>>>,
}

#[derive(Debug)]
struct Plan {
    inputs: Vec<GraphInput>,
    outputs: Vec<usize>,
    /// Initializers and values computed from them alone, by slot.
    constants: Vec<Option<Tensor>>,
    steps: Vec<Step>,
}

/// A loaded ONNX model with float or int64 inputs and float outputs.
#[derive(Clone)]
pub struct OnnxModel {
    plan: Arc<Plan>,
    /// The same network in one pass per layer, when the graph is the LSP-GNN export form.
    fused: Option<Arc<FusedGnn>>,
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
    /// Like [`OnnxModel::from_bytes`], but parsing each distinct model only once per process
    /// (the last few are kept): every trial of an evaluation shares one plan.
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

    /// Loads the ONNX model in `bytes` (weights must be embedded), checking that every node's
    /// operator is supported and every value is defined before it is read.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ModelError> {
        let load = |e: String| ModelError::Load(e);
        if bytes.is_empty() {
            return Err(load("the byte buffer is empty".into()));
        }
        if bytes.len() > MAX_MODEL_BYTES {
            return Err(load(format!(
                "{} bytes is over the {MAX_MODEL_BYTES}-byte limit",
                bytes.len()
            )));
        }
        let model = proto::ModelProto::decode(bytes).map_err(|e| load(e.to_string()))?;
        let graph = model
            .graph
            .as_ref()
            .ok_or_else(|| load("the model has no graph".into()))?;
        let opset = model
            .opset_import
            .iter()
            .find(|o| o.domain.is_empty() || o.domain == "ai.onnx")
            .map_or(1, |o| o.version);
        let plan = Plan::build(graph, opset).map_err(load)?;
        let input_names = plan.inputs.iter().map(|i| i.name.clone()).collect();
        let output_names = graph.output.iter().map(|o| o.name.clone()).collect();
        let mut model = Self {
            plan: Arc::new(plan),
            fused: None,
            input_names,
            output_names,
        };
        if let Some(fused) = FusedGnn::recognise(graph) {
            // Kept only if it reproduces the interpreter's bits on a probe graph.
            let probe = probe_graph(fused.input_width());
            let by_plan = model.run_plan(&probe);
            model.fused = Some(Arc::new(fused));
            if by_plan.is_err() || model.run_fused(&probe) != Some(by_plan) {
                model.fused = None;
            }
        }
        Ok(model)
    }

    /// Whether the model runs as the fused LSP-GNN network rather than operator by operator.
    pub fn is_fused(&self) -> bool {
        self.fused.is_some()
    }

    /// How many networks a fused ensemble averages (1 for one network or an unfused model).
    pub fn member_count(&self) -> usize {
        self.fused.as_ref().map_or(1, |f| f.member_count())
    }

    /// The declared dimensions of input `name` (`None` for a symbolic one), if it has a shape.
    pub fn input_dims(&self, name: &str) -> Option<&[Option<usize>]> {
        self.plan
            .inputs
            .iter()
            .find(|i| i.name == name)
            .and_then(|i| i.dims.as_deref())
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
        let outputs = match self.run_fused(inputs) {
            Some(outputs) => outputs,
            None => self.run_plan(inputs),
        }?;
        let mut result = Vec::with_capacity(outputs.len());
        for (k, tensor) in outputs.into_iter().enumerate() {
            let Data::F32(values) = tensor.data else {
                return Err(ModelError::Interface(format!(
                    "output {k} is not f32 but {}",
                    tensor.data.type_name()
                )));
            };
            if let Some(position) = values.iter().position(|v| !v.is_finite()) {
                return Err(ModelError::NonFinite {
                    output: k,
                    position,
                });
            }
            result.push(FloatTensor {
                shape: tensor.shape,
                values,
            });
        }
        Ok(result)
    }

    /// Each member's outputs (`[n][outputs]` apiece) of a fused ensemble of two or more
    /// networks, if the model is one and `inputs` have its form; their mean is what
    /// [`Self::run_mixed`] gives.
    pub fn run_members(&self, inputs: &[InputTensor]) -> Option<Result<Vec<Vec<f32>>, ModelError>> {
        let (fused, n, (x, src, dst, eattr)) = self.fused_inputs(inputs)?;
        (fused.member_count() > 1).then(|| {
            let members = fused
                .run_members(x, n, src, dst, eattr)
                .map_err(ModelError::Run)?;
            for (output, values) in members.iter().enumerate() {
                if let Some(position) = values.iter().position(|v| !v.is_finite()) {
                    return Err(ModelError::NonFinite { output, position });
                }
            }
            Ok(members)
        })
    }

    /// The fused network's outputs, if there is one and `inputs` have its form (anything else
    /// goes to the interpreter, which names what is wrong).
    fn run_fused(&self, inputs: &[InputTensor]) -> Option<Result<Vec<Tensor>, ModelError>> {
        let (fused, n, (x, src, dst, eattr)) = self.fused_inputs(inputs)?;
        Some(
            fused
                .run(x, n, src, dst, eattr)
                .and_then(|values| Tensor::f32(vec![n, fused.output_width()], values))
                .map(|t| vec![t])
                .map_err(ModelError::Run),
        )
    }

    /// The fused network and `inputs` as its arguments (node count; x, src, dst, eattr), if
    /// there is one and the inputs have its form.
    fn fused_inputs<'a>(
        &self,
        inputs: &'a [InputTensor],
    ) -> Option<(&FusedGnn, usize, FusedArgs<'a>)> {
        let fused = self.fused.as_deref()?;
        let [InputTensor::F32(x), InputTensor::I64(src_shape, src), InputTensor::I64(dst_shape, dst), InputTensor::F32(eattr)] =
            inputs
        else {
            return None;
        };
        let [n, width] = x.shape[..] else { return None };
        let fits = width == fused.input_width()
            && x.values.len() == n * width
            && src_shape[..] == [src.len()]
            && dst_shape[..] == [dst.len()]
            && eattr.shape[..] == [eattr.values.len()];
        fits.then_some((fused, n, (&x.values, src, dst, &eattr.values)))
    }

    /// The graph's outputs, operator by operator.
    fn run_plan(&self, inputs: &[InputTensor]) -> Result<Vec<Tensor>, ModelError> {
        let plan = &*self.plan;
        let mut values: Vec<Option<Tensor>> = vec![None; plan.constants.len()];
        for (input, declared) in inputs.iter().zip(&plan.inputs) {
            values[declared.slot] = Some(declared.accept(input).map_err(ModelError::Interface)?);
        }
        for step in &plan.steps {
            let output = {
                let args: Vec<Option<&Tensor>> = step
                    .inputs
                    .iter()
                    .map(|s| s.and_then(|s| plan.constants[s].as_ref().or(values[s].as_ref())))
                    .collect();
                step.op.eval(&args).map_err(|e| {
                    ModelError::Run(format!("node \"{}\" ({}): {e}", step.name, step.op_type))
                })?
            };
            values[step.output] = Some(output);
            for &s in &step.release {
                values[s] = None;
            }
        }
        plan.outputs
            .iter()
            .enumerate()
            .map(|(k, &slot)| {
                values[slot]
                    .take()
                    .or_else(|| plan.constants[slot].clone())
                    .ok_or_else(|| ModelError::Run(format!("output {k} was not computed")))
            })
            .collect()
    }
}

/// The fused network's arguments: x, src, dst, eattr.
type FusedArgs<'a> = (&'a [f32], &'a [i64], &'a [i64], &'a [f32]);

/// A small graph in the edge-list form for checking the fused network: 7 nodes with features
/// spread over [−1.5, 1.5], their self loops, a ring both ways and two chords.
fn probe_graph(width: usize) -> Vec<InputTensor> {
    let n = 7usize;
    let x: Vec<f32> = (0..n * width)
        .map(|k| ((k * 37 % 23) as f32 / 22.0 - 0.5) * 3.0)
        .collect();
    let mut edges: Vec<(i64, i64)> = (0..n as i64).map(|i| (i, i)).collect();
    for i in 0..n as i64 {
        let j = (i + 1) % n as i64;
        edges.extend([(i, j), (j, i)]);
    }
    edges.extend([(0, 3), (5, 2)]);
    let eattr = (0..edges.len()).map(|k| (k % 5) as f32 * 0.35).collect();
    edge_list_inputs(x, width, &edges, eattr)
}

/// The edge-list form's four inputs: node features `x` (`width` a row), edges `src → dst`, their
/// features.
fn edge_list_inputs(
    x: Vec<f32>,
    width: usize,
    edges: &[(i64, i64)],
    eattr: Vec<f32>,
) -> Vec<InputTensor> {
    let e = edges.len();
    vec![
        InputTensor::F32(FloatTensor {
            shape: vec![x.len() / width.max(1), width],
            values: x,
        }),
        InputTensor::I64(vec![e], edges.iter().map(|p| p.0).collect()),
        InputTensor::I64(vec![e], edges.iter().map(|p| p.1).collect()),
        InputTensor::F32(FloatTensor {
            shape: vec![e],
            values: eattr,
        }),
    ]
}

impl GraphInput {
    /// `input` as a tensor, if its element type, rank and fixed dimensions match the declaration.
    fn accept(&self, input: &InputTensor) -> Result<Tensor, String> {
        let name = &self.name;
        let (tensor, given) = match input {
            InputTensor::F32(t) => (
                Tensor::f32(t.shape.clone(), t.values.clone()),
                proto::data_type::FLOAT,
            ),
            InputTensor::I64(shape, v) => (
                Tensor::i64(shape.clone(), v.clone()),
                proto::data_type::INT64,
            ),
        };
        let tensor = tensor.map_err(|e| format!("input {name}: {e}"))?;
        let declared = match self.elem_type {
            proto::data_type::INT32 => proto::data_type::INT64,
            proto::data_type::DOUBLE => proto::data_type::FLOAT,
            t => t,
        };
        if declared != given && declared != 0 {
            let type_name = |t| {
                if t == proto::data_type::FLOAT {
                    "float"
                } else {
                    "int64"
                }
            };
            return Err(format!(
                "input {name} must be {}, got {}",
                type_name(declared),
                type_name(given)
            ));
        }
        if let Some(dims) = &self.dims {
            let fits = dims.len() == tensor.rank()
                && dims
                    .iter()
                    .zip(&tensor.shape)
                    .all(|(d, &s)| d.is_none_or(|d| d == s));
            if !fits {
                let want: Vec<String> = dims
                    .iter()
                    .map(|d| d.map_or("?".to_string(), |d| d.to_string()))
                    .collect();
                return Err(format!(
                    "input {name} has shape {:?}, the model needs [{}]",
                    tensor.shape,
                    want.join(", ")
                ));
            }
        }
        Ok(tensor)
    }
}

impl Plan {
    /// Resolves names to slots, folds what depends on initializers alone and records each
    /// value's last reader.
    fn build(graph: &proto::GraphProto, opset: i64) -> Result<Self, String> {
        // tract panicked on a graph output that nothing produces (found by fuzzing): refused here too.
        if let Some(name) = dangling_output(graph) {
            return Err(format!(
                "graph output \"{name}\" is not produced by any node, input or initializer"
            ));
        }
        let mut slots: HashMap<String, usize> = HashMap::new();
        let mut constants: Vec<Option<Tensor>> = Vec::new();
        for t in &graph.initializer {
            let tensor = Tensor::from_proto(t)?;
            slots.insert(t.name.clone(), constants.len());
            constants.push(Some(tensor));
        }
        let mut inputs = Vec::new();
        for v in &graph.input {
            if slots.contains_key(&v.name) {
                continue; // an initializer listed as an input (IR version < 4)
            }
            let tensor_type = v.r#type.as_ref().and_then(|t| t.tensor_type.as_ref());
            let dims = tensor_type.and_then(|t| t.shape.as_ref()).map(|s| {
                s.dim
                    .iter()
                    .map(|d| {
                        (d.dim_param.is_empty() && d.dim_value > 0).then_some(d.dim_value as usize)
                    })
                    .collect()
            });
            slots.insert(v.name.clone(), constants.len());
            inputs.push(GraphInput {
                name: v.name.clone(),
                slot: constants.len(),
                elem_type: tensor_type.map_or(0, |t| t.elem_type),
                dims,
            });
            constants.push(None);
        }
        let mut steps: Vec<Step> = Vec::new();
        for (k, node) in graph.node.iter().enumerate() {
            let name = if node.name.is_empty() {
                format!("#{k}")
            } else {
                node.name.clone()
            };
            let op = Op::parse(node, opset).map_err(|e| format!("node \"{name}\": {e}"))?;
            let node_inputs = node
                .input
                .iter()
                .map(|i| {
                    if i.is_empty() {
                        return Ok(None);
                    }
                    slots.get(i).copied().map(Some).ok_or_else(|| {
                        format!("node \"{name}\" reads \"{i}\", which no earlier node, input or initializer defines")
                    })
                })
                .collect::<Result<Vec<_>, String>>()?;
            // Optional extra outputs (BatchNormalization's running statistics) are not made;
            // a node that reads one gets the "no earlier node defines" error.
            let output = node
                .output
                .first()
                .filter(|o| !o.is_empty())
                .ok_or_else(|| format!("node \"{name}\" ({}) has no output", node.op_type))?;
            let slot = constants.len();
            if slots.insert(output.clone(), slot).is_some() {
                return Err(format!("value \"{output}\" is defined twice"));
            }
            let foldable = node_inputs
                .iter()
                .flatten()
                .all(|&s| constants[s].is_some());
            if foldable {
                let args: Vec<Option<&Tensor>> = node_inputs
                    .iter()
                    .map(|s| s.and_then(|s| constants[s].as_ref()))
                    .collect();
                let value = op
                    .eval(&args)
                    .map_err(|e| format!("node \"{name}\": {e}"))?;
                constants.push(Some(value));
            } else {
                constants.push(None);
                steps.push(Step {
                    name,
                    op_type: node.op_type.clone(),
                    op,
                    inputs: node_inputs,
                    output: slot,
                    release: Vec::new(),
                });
            }
        }
        let outputs = graph
            .output
            .iter()
            .map(|o| {
                slots.get(&o.name).copied().ok_or_else(|| {
                    format!("graph output \"{}\" is a node's second output, which this runtime does not make", o.name)
                })
            })
            .collect::<Result<Vec<usize>, String>>()?;
        // Each runtime value is freed after its last reader, unless it is a graph output.
        let mut last_reader: HashMap<usize, usize> = HashMap::new();
        for (k, step) in steps.iter().enumerate() {
            for &s in step.inputs.iter().flatten() {
                if constants[s].is_none() {
                    last_reader.insert(s, k);
                }
            }
        }
        for (slot, k) in last_reader {
            if !outputs.contains(&slot) {
                steps[k].release.push(slot);
            }
        }
        Ok(Self {
            inputs,
            outputs,
            constants,
            steps,
        })
    }
}

/// The first output of `graph` whose name no input, initializer or node output defines.
fn dangling_output(graph: &proto::GraphProto) -> Option<String> {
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
    graph
        .output
        .iter()
        .find(|o| !defined.contains(o.name.as_str()))
        .map(|o| o.name.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    const AFFINE: &[u8] = include_bytes!("../../../tests/fixtures/affine.onnx");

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
        const CRASH: &[u8] =
            include_bytes!("../../../tests/fixtures/fuzz/onnx-dangling-output.onnx");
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

    /// A random graph in the edge-list form: `n` nodes with self loops and random edges.
    fn random_graph(rng: &mut impl rand::Rng, n: usize, width: usize) -> Vec<InputTensor> {
        let x = (0..n * width)
            .map(|_| rng.random_range(-1.0f32..2.0))
            .collect();
        let mut edges: Vec<(i64, i64)> = (0..n as i64).map(|i| (i, i)).collect();
        for _ in 0..rng.random_range(0..3 * n) {
            let (a, b) = (rng.random_range(0..n as i64), rng.random_range(0..n as i64));
            if a != b {
                edges.extend([(a, b), (b, a)]);
            }
        }
        let eattr = (0..edges.len())
            .map(|_| rng.random_range(0.0f32..3.0))
            .collect();
        edge_list_inputs(x, width, &edges, eattr)
    }

    #[test]
    fn the_fused_network_gives_the_interpreters_bits_on_every_embedded_gnn() {
        use crate::env::EnvKind;
        use crate::estimate::{learned::ModelKind, models};
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for env in EnvKind::ALL {
            let model =
                OnnxModel::from_bytes(models::embedded(env, ModelKind::Gnn).unwrap()).unwrap();
            assert!(model.is_fused(), "{env:?}");
            // The paper's 6 node features, or 9 with the goal features (the university GNN).
            let width = model.input_dims("x").and_then(|d| d[1]).unwrap();
            for n in [1usize, 2, 5, 40, 130] {
                let inputs = random_graph(&mut rng, n, width);
                let fused = model.run_fused(&inputs).unwrap().unwrap();
                let plan = model.run_plan(&inputs).unwrap();
                let bits = |t: &[Tensor]| -> Vec<u32> {
                    t.iter()
                        .flat_map(|t| t.floats("out").unwrap().iter().map(|v| v.to_bits()))
                        .collect()
                };
                assert_eq!(fused[0].shape, vec![n, 3]);
                assert_eq!(bits(&fused), bits(&plan), "{env:?}, {n} nodes");
            }
            // Bad indices are errors either way, never a panic.
            let mut bad = random_graph(&mut rng, 4, width);
            bad[1] = InputTensor::I64(vec![4], vec![0, 1, 2, 9]);
            bad[2] = InputTensor::I64(vec![4], vec![0, 1, 2, 3]);
            bad[3] = InputTensor::F32(FloatTensor {
                shape: vec![4],
                values: vec![0.5; 4],
            });
            assert!(model
                .run_mixed(&bad)
                .unwrap_err()
                .to_string()
                .contains("out of range"));
        }
        // The Local models and the older neighbour-table GNN form run operator by operator.
        let local = OnnxModel::from_bytes(
            models::embedded(EnvKind::ParallelHallway, ModelKind::Local).unwrap(),
        )
        .unwrap();
        assert!(!local.is_fused());
    }

    #[test]
    fn mutated_models_are_errors_or_run_never_panic() {
        use crate::env::EnvKind;
        use crate::estimate::{learned::ModelKind, models};
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let sources = [
            models::embedded(EnvKind::ParallelHallway, ModelKind::Gnn).unwrap(),
            models::embedded(EnvKind::ParallelHallway, ModelKind::Local).unwrap(),
            include_bytes!("../../../tests/fixtures/jintersection-gnn-neighbour-table.onnx"),
        ];
        let (mut loaded, mut ran) = (0, 0);
        for k in 0..1500 {
            let mut bytes = sources[k % sources.len()].to_vec();
            for _ in 0..rng.random_range(1..5) {
                let at = rng.random_range(0..bytes.len());
                bytes[at] = rng.random();
            }
            if rng.random_bool(0.1) {
                bytes.truncate(rng.random_range(0..bytes.len()));
            }
            let Ok(model) = OnnxModel::from_bytes(&bytes) else {
                continue;
            };
            loaded += 1;
            let width = if model.input_names().len() == 1 { 7 } else { 6 };
            let mut inputs = random_graph(&mut rng, 6, width);
            if model.input_names().len() == 1 {
                inputs.truncate(1);
            }
            ran += model.run_mixed(&inputs).is_ok() as usize;
        }
        // Most single-byte changes land in weights: the model still loads and runs.
        assert!(loaded > 300 && ran > 100, "{loaded} loaded, {ran} ran");
    }
}
