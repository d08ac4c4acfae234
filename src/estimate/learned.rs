//! Learned subgoal properties: LSP-GNN (graph network over the skeleton graph) and LSP-Local
//! (per-node network) run by [`super::onnx`] from ONNX bytes. The model contract (see `training/`):
//! - GNN inputs `x [N,6]` f32 (the paper's node features) or `x [N,9]` (those and the goal
//!   features, [`graph::Graph::goal_features`]) and the graph as an edge list: `src [E]`, `dst [E]`
//!   i64 (edges `src → dst`, the N self loops first), `eattr [E]` f32 edge features (a self loop
//!   gets the mean of the node's incoming edge features); or, the form models exported before
//!   2026-12-15 take, a padded table of incoming neighbours: `nbr [N,K]` i64 (entry 0 the node
//!   itself, padding repeats it), `eattr [N,K]` f32 and `mask [N,K]` f32 (1 real, 0 padding);
//!   Local input `x [N,7]`;
//! - output `out [N,3]`: ps logit, rs / 100 cells, re / 100 cells.
//!
//! `ps = sigmoid(logit)`, costs ×100 and clamped ≥ 0.

use super::onnx::{FloatTensor, InputTensor, ModelError, OnnxModel};
use super::{EstimateError, EstimatorInput, SubgoalEstimator, SubgoalProperties};
use crate::env::Cell;
use crate::frontier::frontier_cells;
use crate::graph::{self, Graph, NodeKind};
use crate::grid::Grid;
use crate::timing::{Stage, StageTimes, Stopwatch};
use glam::Vec2;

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

/// What a model takes (module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ModelInputs {
    /// A GNN over the edge list: `x, src, dst, eattr`.
    EdgeList,
    /// A GNN over the padded neighbour table: `x, nbr, eattr, mask`.
    NeighbourTable,
    /// LSP-Local: `x` only.
    NodeFeatures,
}

const EDGE_LIST_INPUTS: [&str; 4] = ["x", "src", "dst", "eattr"];
const NEIGHBOUR_TABLE_INPUTS: [&str; 4] = ["x", "nbr", "eattr", "mask"];

/// An estimator backed by an ONNX model.
pub struct LearnedEstimator {
    kind: ModelKind,
    inputs: ModelInputs,
    /// The GNN's node features (from the width of its input `x`).
    node_features: graph::NodeFeatures,
    model: OnnxModel,
    times: StageTimes,
    last: Option<LastEstimate>,
    /// The graph the model read at its last estimate.
    last_graph: Option<graph::Graph>,
    /// The goal-distance field and thinning of the last graph, repaired as the map changes.
    kept_graph: graph::KeptGraph,
    /// Platt scaling of the ps logit, `[a, b]`: `ps = sigmoid(a · logit + b)`.
    platt: [f32; 2],
    /// How strongly an ensemble's disagreement pulls a subgoal toward Optimistic's view, and
    /// from what disagreement on (`[0, _]`: not at all); see [`LearnedEstimator::with_fallback`].
    fallback: [f32; 2],
}

/// The inputs and answer of the previous call: a robot moving through space it has already seen
/// asks again about the same map and subgoals, and the answer is a function of those alone.
#[derive(Debug)]
struct LastEstimate {
    partial: Grid<Cell>,
    goal: Vec2,
    /// What the graph reads of each subgoal: id, opening cell, point.
    subgoals: Vec<(u32, usize, Vec2)>,
    properties: Vec<SubgoalProperties>,
}

impl LastEstimate {
    fn answers(&self, input: &EstimatorInput) -> bool {
        self.goal == input.goal
            && self.subgoals.len() == input.subgoals.len()
            && self
                .subgoals
                .iter()
                .zip(input.subgoals)
                .all(|(&(id, cell, point), s)| id == s.id && cell == s.cell && point == s.point)
            && self.partial == *input.partial
    }
}

impl LearnedEstimator {
    /// Loads `bytes` as a model of `kind`, checking its inputs match the contract.
    pub fn from_bytes(kind: ModelKind, bytes: &[u8]) -> Result<Self, ModelError> {
        let model = OnnxModel::from_bytes_cached(bytes)?;
        let names = model.input_names();
        let inputs = match kind {
            ModelKind::Gnn if names == EDGE_LIST_INPUTS => Some(ModelInputs::EdgeList),
            ModelKind::Gnn if names == NEIGHBOUR_TABLE_INPUTS => Some(ModelInputs::NeighbourTable),
            ModelKind::Local if names == ["x"] => Some(ModelInputs::NodeFeatures),
            _ => None,
        };
        let Some(inputs) = inputs else {
            let expected = match kind {
                ModelKind::Gnn => format!(
                    "a GNN model needs [{}] or [{}]",
                    EDGE_LIST_INPUTS.join(", "),
                    NEIGHBOUR_TABLE_INPUTS.join(", ")
                ),
                ModelKind::Local => "a Local model needs [x]".to_string(),
            };
            return Err(ModelError::Interface(format!(
                "inputs are [{}], {expected}",
                names.join(", ")
            )));
        };
        let width = model
            .input_dims("x")
            .and_then(|d| d.last().copied().flatten());
        let node_features = match (kind, width) {
            (ModelKind::Gnn, None | Some(6)) | (ModelKind::Local, None | Some(7)) => {
                graph::NodeFeatures::Paper
            }
            (ModelKind::Gnn, Some(9)) => graph::NodeFeatures::Goal,
            (ModelKind::Gnn, Some(11)) => graph::NodeFeatures::Sight,
            (ModelKind::Gnn, Some(14)) => graph::NodeFeatures::Openness,
            (ModelKind::Gnn, Some(16)) => graph::NodeFeatures::Facing,
            (_, Some(width)) => {
                let needs = match kind {
                    ModelKind::Gnn => {
                        "a GNN takes 6 (the paper's), 9 (with the goal features), 11 (and the goal sight), \
                         14 (and the openness) or 16 (and the facing)"
                    }
                    ModelKind::Local => "a Local model takes 7",
                };
                return Err(ModelError::Interface(format!(
                    "input x has {width} features per node; {needs}"
                )));
            }
        };
        Ok(Self {
            kind,
            inputs,
            node_features,
            model,
            times: StageTimes::default(),
            last: None,
            last_graph: None,
            // Each model pays only for the per-node walks it reads.
            kept_graph: graph::KeptGraph::for_form(node_features),
            platt: [1.0, 0.0],
            fallback: [0.0, 0.0],
        })
    }

    /// Falls back toward the non-learned planner where an ensemble's members disagree: with `d`
    /// the largest difference between two members' ps for a subgoal and
    /// `w = min(1, k · max(0, d − t))`, the subgoal's properties become `(1 − w)` of the learned
    /// ones plus `w` of Optimistic's view (ps 1, rs the distance to the goal through space not
    /// known to be wall, re 0). Any properties keep LSP's guarantee of reaching the goal. `k`
    /// and `t` must be finite and non-negative, and for `k > 0` the model an ensemble (a single
    /// network has no members to disagree).
    pub fn with_fallback(mut self, k: f32, t: f32) -> Result<Self, ModelError> {
        if !(k.is_finite() && k >= 0.0 && t.is_finite() && t >= 0.0) {
            return Err(ModelError::Interface(format!(
                "fallback [{k}, {t}]: both must be finite and non-negative"
            )));
        }
        if k > 0.0 && self.model.member_count() < 2 {
            return Err(ModelError::Interface(format!(
                "fallback [{k}, {t}]: it needs an ensemble GNN (it is driven by the members' \
                 disagreement), and this model is one network"
            )));
        }
        self.fallback = [k, t];
        self.last = None;
        Ok(self)
    }

    /// Recalibrates ps by Platt scaling, `ps = sigmoid(a · logit + b)` (`lsp-gnn calibration`
    /// fits `a` and `b`); `a` must be positive, so the order of the subgoals by ps is kept.
    pub fn with_platt(mut self, a: f32, b: f32) -> Result<Self, ModelError> {
        if !(a.is_finite() && a > 0.0 && b.is_finite()) {
            return Err(ModelError::Interface(format!(
                "Platt scaling [{a}, {b}]: a must be finite and positive, b finite"
            )));
        }
        self.platt = [a, b];
        self.last = None;
        Ok(self)
    }

    /// Raw outputs `[N][3]` of the model on `graph`.
    pub fn outputs(&self, graph: &Graph) -> Result<Vec<[f32; 3]>, ModelError> {
        let (src, dst, attr) = graph.directed_edges();
        self.outputs_of(
            &graph
                .gnn_features(self.node_features)
                .map_err(ModelError::Interface)?,
            &graph.local_features(),
            &src,
            &dst,
            &attr,
        )
    }

    /// The GNN's node features (the width of its input `x`).
    pub fn node_features(&self) -> graph::NodeFeatures {
        self.node_features
    }

    /// Raw outputs `[N][3]` on graph tensors (the GNN's node features row-major, `[N][6]` or
    /// `[N][9]` as [`Self::node_features`] says — a Local model ignores them —, LSP-Local
    /// features, directed edges).
    pub fn outputs_of(
        &self,
        x: &[f32],
        local_x: &[[f32; 7]],
        src: &[usize],
        dst: &[usize],
        attr: &[f32],
    ) -> Result<Vec<[f32; 3]>, ModelError> {
        let n = local_x.len();
        if self.kind == ModelKind::Gnn && x.len() != n * self.node_features.count() {
            return Err(ModelError::Interface(format!(
                "{} node features for {n} nodes, the model takes {} per node",
                x.len(),
                self.node_features.count()
            )));
        }
        let inputs = self.inputs_of(x, local_x, src, dst, attr);
        let out = self.model.run_mixed(&inputs)?;
        let out = out
            .first()
            .ok_or_else(|| ModelError::Interface("the model has no output".into()))?;
        if out.shape != [n, 3] {
            return Err(ModelError::Interface(format!(
                "output shape {:?}, expected [{n}, 3]",
                out.shape
            )));
        }
        Ok(out.values.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
    }

    /// Raw outputs `[N][3]` on `graph` and, per node, how far apart the ensemble's members put
    /// ps (the largest difference between two of them; 0 for a single network or with the
    /// fallback off, when the members are not run one by one).
    fn outputs_and_disagreement(
        &self,
        graph: &Graph,
    ) -> Result<(Vec<[f32; 3]>, Vec<f32>), ModelError> {
        let (src, dst, attr) = graph.directed_edges();
        let (x, local_x) = (
            graph
                .gnn_features(self.node_features)
                .map_err(ModelError::Interface)?,
            graph.local_features(),
        );
        let n = local_x.len();
        let members = (self.fallback[0] > 0.0)
            .then(|| {
                self.model
                    .run_members(&self.inputs_of(&x, &local_x, &src, &dst, &attr))
            })
            .flatten();
        let Some(members) = members else {
            return Ok((
                self.outputs_of(&x, &local_x, &src, &dst, &attr)?,
                vec![0.0; n],
            ));
        };
        let members = members?;
        if members.iter().any(|m| m.len() != n * 3) {
            return Err(ModelError::Interface(format!(
                "a member's output is not [{n}, 3]"
            )));
        }
        // The mean as the exported graph computes it: summed in order, then divided.
        let mut mean = members[0].clone();
        for member in &members[1..] {
            for (sum, v) in mean.iter_mut().zip(member) {
                *sum += v;
            }
        }
        mean.iter_mut().for_each(|v| *v /= members.len() as f32);
        let sigmoid = |logit: f32| 1.0 / (1.0 + (-logit).exp());
        let disagreement = (0..n)
            .map(|i| {
                let ps: Vec<f32> = members.iter().map(|m| sigmoid(m[3 * i])).collect();
                let (lo, hi) = ps
                    .iter()
                    .fold((1.0f32, 0.0f32), |(lo, hi), &p| (lo.min(p), hi.max(p)));
                hi - lo
            })
            .collect();
        Ok((
            mean.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
            disagreement,
        ))
    }

    /// The model's inputs for graph tensors (node features, LSP-Local features, directed edges).
    fn inputs_of(
        &self,
        x: &[f32],
        local_x: &[[f32; 7]],
        src: &[usize],
        dst: &[usize],
        attr: &[f32],
    ) -> Vec<InputTensor> {
        let n = local_x.len();
        let features = || {
            InputTensor::F32(FloatTensor {
                shape: vec![n, self.node_features.count()],
                values: x.to_vec(),
            })
        };
        let inputs = match self.inputs {
            ModelInputs::EdgeList => {
                let (src, dst, eattr) = edge_list_with_self_loops(n, src, dst, attr);
                let e = src.len();
                vec![
                    features(),
                    InputTensor::I64(vec![e], src),
                    InputTensor::I64(vec![e], dst),
                    InputTensor::F32(FloatTensor {
                        shape: vec![e],
                        values: eattr,
                    }),
                ]
            }
            ModelInputs::NeighbourTable => {
                let (nbr, eattr, mask, k) = neighbour_table_of_edges(n, src, dst, attr);
                vec![
                    features(),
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
            ModelInputs::NodeFeatures => {
                vec![InputTensor::F32(FloatTensor {
                    shape: vec![n, 7],
                    values: local_x.iter().flatten().copied().collect(),
                })]
            }
        };
        inputs
    }
}

/// The edge-list input of `n` nodes with directed edges `src[e] -> dst[e]` of feature `attr[e]`:
/// `(src, dst, eattr)` with node i's self loop at position i (feature: the mean of its incoming
/// edge features, 0 without any), then every other edge in order (self loops in the list are
/// dropped, as are edges naming a node ≥ n).
pub fn edge_list_with_self_loops(
    n: usize,
    src: &[usize],
    dst: &[usize],
    attr: &[f32],
) -> (Vec<i64>, Vec<i64>, Vec<f32>) {
    let edges: Vec<(usize, usize, f32)> = src
        .iter()
        .zip(dst)
        .zip(attr)
        .map(|((&j, &i), &f)| (j, i, f))
        .filter(|&(j, i, _)| i != j && i < n && j < n)
        .collect();
    let (mut sum, mut count) = (vec![0f32; n], vec![0usize; n]);
    for &(_, i, f) in &edges {
        sum[i] += f;
        count[i] += 1;
    }
    let loops = 0..n as i64;
    let s = loops
        .clone()
        .chain(edges.iter().map(|e| e.0 as i64))
        .collect();
    let d = loops.chain(edges.iter().map(|e| e.1 as i64)).collect();
    let means = sum
        .iter()
        .zip(&count)
        .map(|(&t, &c)| if c == 0 { 0.0 } else { t / c as f32 });
    (s, d, means.chain(edges.iter().map(|e| e.2)).collect())
}

/// The padded incoming-neighbour table of `graph`: `(nbr, eattr, mask, K)`, row-major `[N][K]`.
pub fn neighbour_table(graph: &Graph) -> (Vec<i64>, Vec<f32>, Vec<f32>, usize) {
    let (src, dst, attr) = graph.directed_edges();
    neighbour_table_of_edges(graph.nodes.len(), &src, &dst, &attr)
}

/// The padded incoming-neighbour table of `n` nodes with directed edges `src[e] -> dst[e]` of
/// feature `attr[e]` (self loops in the list are ignored; every node gets its own first).
pub fn neighbour_table_of_edges(
    n: usize,
    src: &[usize],
    dst: &[usize],
    attr: &[f32],
) -> (Vec<i64>, Vec<f32>, Vec<f32>, usize) {
    let mut incoming: Vec<Vec<(usize, f32)>> = vec![Vec::new(); n];
    for ((&j, &i), &a) in src.iter().zip(dst).zip(attr) {
        if i != j && i < n && j < n {
            incoming[i].push((j, a));
        }
    }
    let k = 1 + incoming.iter().map(Vec::len).max().unwrap_or(0);
    let (mut nbr, mut eattr, mut mask) = (vec![0i64; n * k], vec![0f32; n * k], vec![0f32; n * k]);
    for (i, edges) in incoming.iter().enumerate() {
        let mean = if edges.is_empty() {
            0.0
        } else {
            edges.iter().map(|e| e.1).sum::<f32>() / edges.len() as f32
        };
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

    fn estimate(
        &mut self,
        input: &EstimatorInput,
    ) -> Result<Vec<SubgoalProperties>, EstimateError> {
        let name = self.name();
        let mut clock = Stopwatch::start();
        self.times = StageTimes::default();
        if let Some(last) = self.last.as_ref().filter(|last| last.answers(input)) {
            let properties = last.properties.clone();
            clock.lap_into(&mut self.times, Stage::Graph);
            return Ok(properties);
        }
        let computed_frontier;
        let frontier = match input.frontier {
            Some(frontier) => frontier,
            None => {
                computed_frontier = frontier_cells(input.partial);
                &computed_frontier
            }
        };
        let graph = graph::build_reusing(
            input.partial,
            input.subgoals,
            input.goal,
            frontier,
            &mut self.kept_graph,
        );
        clock.lap_into(&mut self.times, Stage::Graph);
        let (out, disagreement) =
            self.outputs_and_disagreement(&graph)
                .map_err(|e| EstimateError::Failed {
                    estimator: name,
                    message: e.to_string(),
                })?;
        let properties = input
            .subgoals
            .iter()
            .map(|s| {
                let node = graph
                    .nodes
                    .iter()
                    .position(|n| n.kind == NodeKind::Subgoal && n.subgoal_id == Some(s.id))
                    .ok_or_else(|| EstimateError::Failed {
                        estimator: name,
                        message: format!("subgoal {} has no graph node", s.id),
                    })?;
                let [logit, rs, re] = out[node];
                let logit = self.platt[0] * logit + self.platt[1];
                let learned = SubgoalProperties {
                    ps: 1.0 / (1.0 + (-logit).exp()),
                    rs: (rs * COST_SCALE).max(0.0),
                    re: (re * COST_SCALE).max(0.0),
                };
                let [k, t] = self.fallback;
                let w = (k * (disagreement[node] - t).max(0.0)).min(1.0);
                if w == 0.0 {
                    return Ok(learned);
                }
                Ok(SubgoalProperties {
                    ps: (1.0 - w) * learned.ps + w,
                    rs: (1.0 - w) * learned.rs + w * graph.nodes[node].goal_distance,
                    re: (1.0 - w) * learned.re,
                })
            })
            .collect::<Result<Vec<_>, _>>();
        self.last = properties.as_ref().ok().map(|properties| LastEstimate {
            partial: input.partial.clone(),
            goal: input.goal,
            subgoals: input
                .subgoals
                .iter()
                .map(|s| (s.id, s.cell, s.point))
                .collect(),
            properties: properties.clone(),
        });
        self.last_graph = Some(graph);
        properties
    }

    fn last_graph(&self) -> Option<&graph::Graph> {
        self.last_graph.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edge_list_puts_self_loops_first_with_the_mean_attribute() {
        // Edges 1→0 (0.2), 2→0 (0.6), 0→1 (0.4), a self loop 2→2 (dropped), an edge to node 7.
        let (src, dst, attr) = edge_list_with_self_loops(
            3,
            &[1, 2, 0, 2, 0],
            &[0, 0, 1, 2, 7],
            &[0.2, 0.6, 0.4, 0.9, 1.0],
        );
        assert_eq!(src, [0, 1, 2, 1, 2, 0]);
        assert_eq!(dst, [0, 1, 2, 0, 0, 1]);
        let expected = [0.4, 0.4, 0.0, 0.2, 0.6, 0.4];
        assert!(
            attr.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-6),
            "{attr:?}"
        );
    }

    #[test]
    fn the_neighbour_table_pads_with_the_node_itself() {
        let (nbr, eattr, mask, k) =
            neighbour_table_of_edges(3, &[1, 2, 0], &[0, 0, 1], &[0.2, 0.6, 0.4]);
        assert_eq!(k, 3);
        assert_eq!(nbr, [0, 1, 2, 1, 0, 1, 2, 2, 2]);
        assert_eq!(mask, [1.0, 1.0, 1.0, 1.0, 1.0, 0.0, 1.0, 0.0, 0.0]);
        assert!((eattr[0] - 0.4).abs() < 1e-6 && eattr[3] == 0.4 && eattr[6] == 0.0);
    }

    /// The map of `rows` (map_json's characters).
    fn grid_of(rows: &[&str]) -> Grid<Cell> {
        let cells = rows
            .iter()
            .flat_map(|r| {
                r.chars()
                    .map(|c| crate::env::map_json::char_cell(c).unwrap())
            })
            .collect();
        Grid::from_cells(rows[0].len(), rows.len(), cells).unwrap()
    }

    #[test]
    fn the_node_feature_form_comes_from_the_models_input_width() {
        use crate::env::EnvKind;
        use crate::estimate::models::embedded;
        let gnn = |env| {
            LearnedEstimator::from_bytes(ModelKind::Gnn, embedded(env, ModelKind::Gnn).unwrap())
        };
        assert_eq!(
            gnn(EnvKind::ParallelHallway).unwrap().node_features(),
            graph::NodeFeatures::Paper
        );
        // The university GNN takes the goal features, the goal sight, the openness and the
        // facing around each node (models/README.md).
        assert_eq!(
            gnn(EnvKind::University).unwrap().node_features(),
            graph::NodeFeatures::Facing
        );
        // A Local model whose x has 3 features per node (the affine test model).
        let affine = include_bytes!("../../tests/fixtures/affine.onnx");
        let error = LearnedEstimator::from_bytes(ModelKind::Local, affine)
            .err()
            .unwrap()
            .to_string();
        assert!(
            error.contains("input x has 3 features per node; a Local model takes 7"),
            "{error}"
        );
    }

    #[test]
    fn platt_scaling_maps_each_ps_through_its_logit_and_rejects_bad_parameters() {
        use crate::env::{EnvKind, Pose};
        let rows = [
            "?#############?",
            "?......rrrrrrr?",
            "?......rrrrrrr?",
            "?......rrrrrrr?",
            "?#############?",
        ];
        let partial = grid_of(&rows);
        let (goal, robot) = (Vec2::new(14.5, 2.5), Pose::at(Vec2::new(3.5, 2.5)));
        let (subgoals, _) = graph::observe(&partial, robot.position, goal, 0.5);
        assert!(!subgoals.is_empty());
        let input = EstimatorInput {
            partial: &partial,
            robot,
            goal,
            subgoals: &subgoals,
            resolution: 0.4,
            frontier: None,
        };
        let model = crate::estimate::models::embedded(EnvKind::University, ModelKind::Gnn).unwrap();
        let with = |platt: Option<(f32, f32)>| {
            let mut e = LearnedEstimator::from_bytes(ModelKind::Gnn, model).unwrap();
            if let Some((a, b)) = platt {
                e = e.with_platt(a, b).unwrap();
            }
            e.estimate(&input).unwrap()
        };
        let plain = with(None);
        assert_eq!(
            with(Some((1.0, 0.0))),
            plain,
            "the identity changes nothing"
        );
        let scaled = with(Some((0.5, -1.0)));
        for (p, q) in plain.iter().zip(&scaled) {
            let logit = (p.ps / (1.0 - p.ps)).ln();
            let expected = 1.0 / (1.0 + (-(0.5 * logit - 1.0)).exp());
            assert!(
                (q.ps - expected).abs() < 1e-4,
                "{} -> {} (expected {expected})",
                p.ps,
                q.ps
            );
            assert_eq!((q.rs, q.re), (p.rs, p.re), "only ps is rescaled");
        }
        for (a, b) in [
            (0.0, 0.0),
            (-1.0, 0.0),
            (f32::NAN, 0.0),
            (1.0, f32::INFINITY),
        ] {
            let e = LearnedEstimator::from_bytes(ModelKind::Gnn, model).unwrap();
            let error = e.with_platt(a, b).err().expect("rejected").to_string();
            assert!(error.contains("Platt scaling"), "{error}");
        }
    }

    #[test]
    fn a_repeated_question_gets_the_same_answer_and_a_changed_map_a_new_one() {
        use crate::env::{EnvKind, Pose};
        let grid = grid_of;
        // The same corridor and frontiers; only the class of the right half differs.
        let room = grid(&[
            "?#############?",
            "?......rrrrrrr?",
            "?......rrrrrrr?",
            "?......rrrrrrr?",
            "?#############?",
        ]);
        let hall = grid(&[
            "?#############?",
            "?.............?",
            "?.............?",
            "?.............?",
            "?#############?",
        ]);
        let (goal, robot) = (Vec2::new(14.5, 2.5), Pose::at(Vec2::new(3.5, 2.5)));
        let (subgoals, _) = graph::observe(&room, robot.position, goal, 0.5);
        assert_eq!(graph::observe(&hall, robot.position, goal, 0.5).0, subgoals);
        let input = |partial| EstimatorInput {
            partial,
            robot,
            goal,
            subgoals: &subgoals,
            resolution: 0.4,
            frontier: None,
        };
        let model = crate::estimate::models::embedded(EnvKind::University, ModelKind::Gnn).unwrap();
        let fresh = |partial| {
            LearnedEstimator::from_bytes(ModelKind::Gnn, model)
                .unwrap()
                .estimate(&input(partial))
                .unwrap()
        };
        let (on_room, on_hall) = (fresh(&room), fresh(&hall));
        assert_ne!(
            on_room, on_hall,
            "the maps must give different answers for this test to mean anything"
        );
        let mut estimator = LearnedEstimator::from_bytes(ModelKind::Gnn, model).unwrap();
        assert_eq!(estimator.estimate(&input(&room)).unwrap(), on_room);
        assert_eq!(estimator.estimate(&input(&room)).unwrap(), on_room);
        assert_eq!(estimator.estimate(&input(&hall)).unwrap(), on_hall);
        let moved = EstimatorInput {
            goal: Vec2::new(13.5, 1.5),
            ..input(&hall)
        };
        let on_moved_goal = LearnedEstimator::from_bytes(ModelKind::Gnn, model)
            .unwrap()
            .estimate(&moved)
            .unwrap();
        assert_eq!(estimator.estimate(&moved).unwrap(), on_moved_goal);
    }
    #[test]
    fn the_fallback_moves_disagreed_subgoals_to_optimistics_view_and_nothing_else() {
        use crate::env::{EnvKind, Pose};
        // A corridor with side rooms (J-Intersection-like paint), read by the hallway ensemble.
        let rows = [
            "???????????????????",
            "?#######..########?",
            "?.................?",
            "?.................?",
            "?###..######..####?",
            "???????????????????",
        ];
        let partial = grid_of(&rows);
        let (goal, robot) = (Vec2::new(17.5, 0.5), Pose::at(Vec2::new(2.5, 2.5)));
        let (subgoals, _) = graph::observe(&partial, robot.position, goal, 0.5);
        assert!(subgoals.len() >= 3, "{} subgoals", subgoals.len());
        let input = EstimatorInput {
            partial: &partial,
            robot,
            goal,
            subgoals: &subgoals,
            resolution: 0.4,
            frontier: None,
        };
        let ensemble =
            crate::estimate::models::embedded(EnvKind::ParallelHallway, ModelKind::Gnn).unwrap();
        let with = |model: &[u8], fallback: Option<(f32, f32)>| {
            let mut e = LearnedEstimator::from_bytes(ModelKind::Gnn, model).unwrap();
            if let Some((k, t)) = fallback {
                e = e.with_fallback(k, t).unwrap();
            }
            let properties = e.estimate(&input).unwrap();
            (properties, e.last_graph().unwrap().clone())
        };
        let (plain, graph) = with(ensemble, None);
        assert_eq!(
            with(ensemble, Some((0.0, 0.0))).0,
            plain,
            "k = 0 changes nothing"
        );
        assert_eq!(
            with(ensemble, Some((5.0, 1.0))).0,
            plain,
            "d never exceeds 1"
        );
        // A huge k: every subgoal the members disagree on takes Optimistic's view exactly.
        let (full, _) = with(ensemble, Some((1e9, 0.0)));
        let mut moved = 0;
        for ((p, q), s) in plain.iter().zip(&full).zip(&subgoals) {
            let node = graph
                .nodes
                .iter()
                .find(|n| n.subgoal_id == Some(s.id))
                .unwrap();
            if q != p {
                assert_eq!((q.ps, q.rs, q.re), (1.0, node.goal_distance, 0.0));
                moved += 1;
            }
        }
        assert!(moved > 0, "the two members agree exactly on every subgoal");
        // A single network has no members to disagree: refused, except k = 0 (off).
        let single =
            crate::estimate::models::embedded(EnvKind::JIntersection, ModelKind::Gnn).unwrap();
        let one = || LearnedEstimator::from_bytes(ModelKind::Gnn, single).unwrap();
        let error = one()
            .with_fallback(5.0, 0.3)
            .err()
            .expect("refused")
            .to_string();
        assert!(error.contains("needs an ensemble GNN"), "{error}");
        assert_eq!(with(single, Some((0.0, 0.3))).0, with(single, None).0);
        for (k, t) in [
            (-1.0, 0.0),
            (f32::NAN, 0.0),
            (1.0, -0.5),
            (1.0, f32::INFINITY),
        ] {
            let e = LearnedEstimator::from_bytes(ModelKind::Gnn, ensemble).unwrap();
            let error = e.with_fallback(k, t).err().expect("rejected").to_string();
            assert!(error.contains("fallback"), "{error}");
        }
    }
}
