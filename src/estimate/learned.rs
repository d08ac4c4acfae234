//! Learned subgoal properties: LSP-GNN (graph network over the skeleton graph) and LSP-Local
//! (per-node network) run by tract from ONNX bytes. The model contract (see `training/`):
//! - GNN inputs `x [N,6]` f32 node features, `nbr [N,K]` i64 incoming neighbours (entry 0 the
//!   node itself, padding repeats it), `eattr [N,K]` f32 edge features (the self loop gets the
//!   mean of the node's incoming edge features), `mask [N,K]` f32 (1 real, 0 padding);
//!   Local input `x [N,7]`;
//! - output `out [N,3]`: ps logit, rs / 100 cells, re / 100 cells.
//!
//! `ps = sigmoid(logit)`, costs ×100 and clamped ≥ 0.

use super::onnx::{FloatTensor, InputTensor, ModelError, OnnxModel};
use super::{EstimateError, EstimatorInput, SubgoalEstimator, SubgoalProperties};
use crate::graph::{self, Graph, NodeKind};
use crate::timing::{Stage, StageTimes, Stopwatch};

/// Costs are predicted in units of this many cells.
pub const COST_SCALE: f32 = 100.0;

/// Which network a model is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelKind {
    /// LSP-GNN: message passing over the graph.
    Gnn,
    /// LSP-Local: per-node features only.
    Local,
}

/// An estimator backed by an ONNX model.
pub struct LearnedEstimator {
    kind: ModelKind,
    model: OnnxModel,
    times: StageTimes,
}

impl LearnedEstimator {
    /// Loads `bytes` as a model of `kind`, checking its inputs match the contract.
    pub fn from_bytes(kind: ModelKind, bytes: &[u8]) -> Result<Self, ModelError> {
        let model = OnnxModel::from_bytes_cached(bytes)?;
        let expected: &[&str] = match kind {
            ModelKind::Gnn => &["x", "nbr", "eattr", "mask"],
            ModelKind::Local => &["x"],
        };
        if model.input_names() != expected {
            return Err(ModelError::Interface(format!(
                "inputs are [{}], a {} model needs [{}]",
                model.input_names().join(", "),
                if kind == ModelKind::Gnn { "GNN" } else { "Local" },
                expected.join(", ")
            )));
        }
        Ok(Self { kind, model, times: StageTimes::default() })
    }

    /// Raw outputs `[N][3]` of the model on `graph`.
    pub fn outputs(&self, graph: &Graph) -> Result<Vec<[f32; 3]>, ModelError> {
        let (src, dst, attr) = graph.directed_edges();
        self.outputs_of(&graph.node_features(), &graph.local_features(), &src, &dst, &attr)
    }

    /// Raw outputs `[N][3]` on graph tensors (node features, LSP-Local features, directed edges).
    pub fn outputs_of(&self, x: &[[f32; 6]], local_x: &[[f32; 7]], src: &[usize], dst: &[usize], attr: &[f32]) -> Result<Vec<[f32; 3]>, ModelError> {
        let n = x.len();
        let inputs = match self.kind {
            ModelKind::Gnn => {
                let x: Vec<f32> = x.iter().flatten().copied().collect();
                let (nbr, eattr, mask, k) = neighbour_table_of_edges(n, src, dst, attr);
                vec![
                    InputTensor::F32(FloatTensor { shape: vec![n, 6], values: x }),
                    InputTensor::I64(vec![n, k], nbr),
                    InputTensor::F32(FloatTensor { shape: vec![n, k], values: eattr }),
                    InputTensor::F32(FloatTensor { shape: vec![n, k], values: mask }),
                ]
            }
            ModelKind::Local => {
                let x: Vec<f32> = local_x.iter().flatten().copied().collect();
                vec![InputTensor::F32(FloatTensor { shape: vec![n, 7], values: x })]
            }
        };
        let out = self.model.run_mixed(&inputs)?;
        let out = out.first().ok_or_else(|| ModelError::Interface("the model has no output".into()))?;
        if out.shape != [n, 3] {
            return Err(ModelError::Interface(format!("output shape {:?}, expected [{n}, 3]", out.shape)));
        }
        Ok(out.values.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
    }
}

/// The padded incoming-neighbour table of `graph`: `(nbr, eattr, mask, K)`, row-major `[N][K]`.
pub fn neighbour_table(graph: &Graph) -> (Vec<i64>, Vec<f32>, Vec<f32>, usize) {
    let (src, dst, attr) = graph.directed_edges();
    neighbour_table_of_edges(graph.nodes.len(), &src, &dst, &attr)
}

/// The padded incoming-neighbour table of `n` nodes with directed edges `src[e] -> dst[e]` of
/// feature `attr[e]` (self loops in the list are ignored; every node gets its own first).
pub fn neighbour_table_of_edges(n: usize, src: &[usize], dst: &[usize], attr: &[f32]) -> (Vec<i64>, Vec<f32>, Vec<f32>, usize) {
    let mut incoming: Vec<Vec<(usize, f32)>> = vec![Vec::new(); n];
    for ((&j, &i), &a) in src.iter().zip(dst).zip(attr) {
        if i != j && i < n && j < n {
            incoming[i].push((j, a));
        }
    }
    let k = 1 + incoming.iter().map(Vec::len).max().unwrap_or(0);
    let (mut nbr, mut eattr, mut mask) = (vec![0i64; n * k], vec![0f32; n * k], vec![0f32; n * k]);
    for (i, edges) in incoming.iter().enumerate() {
        let mean = if edges.is_empty() { 0.0 } else { edges.iter().map(|e| e.1).sum::<f32>() / edges.len() as f32 };
        for c in 0..k {
            let (j, a, m) = match c {
                0 => (i, mean, 1.0),
                c if c <= edges.len() => (edges[c - 1].0, edges[c - 1].1, 1.0),
                _ => (i, 0.0, 0.0),
            };
            nbr[i * k + c] = j as i64;
            eattr[i * k + c] = a;
            mask[i * k + c] = m;
        }
    }
    (nbr, eattr, mask, k)
}

impl SubgoalEstimator for LearnedEstimator {
    fn name(&self) -> &'static str {
        match self.kind {
            ModelKind::Gnn => "lsp-gnn",
            ModelKind::Local => "lsp-local",
        }
    }

    fn stage_times(&self) -> StageTimes {
        self.times
    }

    fn estimate(&mut self, input: &EstimatorInput) -> Result<Vec<SubgoalProperties>, EstimateError> {
        let name = self.name();
        let mut clock = Stopwatch::start();
        self.times = StageTimes::default();
        let graph = graph::build(input.partial, input.subgoals, input.goal);
        clock.lap_into(&mut self.times, Stage::Graph);
        let out = self.outputs(&graph).map_err(|e| EstimateError::Failed { estimator: name, message: e.to_string() })?;
        input
            .subgoals
            .iter()
            .map(|s| {
                let node = graph
                    .nodes
                    .iter()
                    .position(|n| n.kind == NodeKind::Subgoal && n.subgoal_id == Some(s.id))
                    .ok_or_else(|| EstimateError::Failed { estimator: name, message: format!("subgoal {} has no graph node", s.id) })?;
                let [logit, rs, re] = out[node];
                Ok(SubgoalProperties { ps: 1.0 / (1.0 + (-logit).exp()), rs: (rs * COST_SCALE).max(0.0), re: (re * COST_SCALE).max(0.0) })
            })
            .collect()
    }
}
