//! One pass per layer for the LSP-GNN export form (`training/models.py`, `ExportLspGnn` over an
//! edge list): the ~130 small tensor operators of its ONNX graph become a loop over nodes and
//! one over edges per GATv2 layer. Each value is computed with the operations, and in the order,
//! the interpreter uses for the graph, so the outputs are the same bits; a model is only run
//! this way after a probe graph gave exactly the interpreter's outputs (`OnnxModel::from_bytes`).

use super::ops::dot;
use super::proto::GraphProto;
use super::tensor::Tensor;
use std::collections::HashMap;

/// y = x Wᵀ + b, W stored [out][in] as the exporter writes it (Gemm with transB).
#[derive(Clone, Debug)]
struct Dense {
    weight: Vec<f32>,
    bias: Vec<f32>,
    inputs: usize,
}

impl Dense {
    fn outputs(&self) -> usize {
        self.bias.len()
    }

    /// Rows of `x` ([n][inputs]) through the layer, into `out` ([n][outputs]).
    fn apply(&self, x: &[f32], out: &mut Vec<f32>) {
        out.clear();
        for row in x.chunks_exact(self.inputs) {
            for (w, &b) in self.weight.chunks_exact(self.inputs).zip(&self.bias) {
                out.push(dot(row, w) + b);
            }
        }
    }
}

/// One GATv2 layer (heads 1) with its batch norm.
#[derive(Clone, Debug)]
struct Gatv2 {
    left: Dense,
    right: Dense,
    edge: Vec<f32>,
    attention: Vec<f32>,
    bias: Vec<f32>,
    /// Per channel: mean, scale / √(var + ε), shift.
    norm: Vec<[f32; 3]>,
}

/// One LSP-GNN network: per-node layers, GATv2 layers, the output layer.
#[derive(Clone, Debug)]
struct Network {
    local: Vec<Dense>,
    convs: Vec<Gatv2>,
    out: Dense,
}

/// The LSP-GNN export form: one network, or an ensemble (`training/models.py`,
/// `ExportGnnEnsemble`) whose output is its members' outputs summed in order and divided by
/// their number.
#[derive(Clone, Debug)]
pub struct FusedGnn {
    members: Vec<Network>,
}

/// The exporter's LeakyReLU slopes (as f32, the graph's attribute values).
const NODE_SLOPE: f32 = 0.1;
const ATTENTION_SLOPE: f32 = 0.2;

fn leaky(v: f32, slope: f32) -> f32 {
    if v < 0.0 {
        slope * v
    } else {
        v
    }
}

impl FusedGnn {
    /// The network of `graph` if it has LSP-GNN's inputs and weights (by the exporter's names,
    /// the attention vectors as the MatMul constants in order), or an ensemble of such
    /// networks under `members.0.`, `members.1.`, …; None otherwise.
    pub fn recognise(graph: &GraphProto) -> Option<Self> {
        let inputs: Vec<&str> = graph.input.iter().map(|i| i.name.as_str()).collect();
        if inputs != ["x", "src", "dst", "eattr"] || graph.output.len() != 1 {
            return None;
        }
        let weights: HashMap<&str, Tensor> = graph
            .initializer
            .iter()
            .filter_map(|t| Some((t.name.as_str(), Tensor::from_proto(t).ok()?)))
            .collect();
        let attention: Vec<Vec<f32>> = graph
            .node
            .iter()
            .filter(|n| n.op_type == "MatMul")
            .map(|n| {
                n.input
                    .get(1)
                    .and_then(|name| Some(weights.get(name.as_str())?.floats(name).ok()?.to_vec()))
            })
            .collect::<Option<_>>()?;
        let epsilon_of = |norm: &str| {
            graph
                .node
                .iter()
                .find(|node| {
                    node.op_type == "BatchNormalization"
                        && node.input.get(1) == Some(&format!("{norm}.weight"))
                })
                .map(|node| {
                    node.attribute
                        .iter()
                        .find(|a| a.name == "epsilon")
                        .map_or(1e-5, |a| a.f)
                })
        };
        let convs_of = |prefix: &str| {
            (0..)
                .take_while(|k| weights.contains_key(format!("{prefix}convs.{k}.bias").as_str()))
                .count()
        };
        if !weights.contains_key("members.0.out.weight") {
            let network = Network::recognise(&weights, "", &attention, epsilon_of)?;
            return Some(Self {
                members: vec![network],
            });
        }
        // Members in order, each taking as many of the attention vectors as it has layers.
        let mut members = Vec::new();
        let mut rest = &attention[..];
        while weights.contains_key(format!("members.{}.out.weight", members.len()).as_str()) {
            let prefix = format!("members.{}.", members.len());
            let (own, after) = rest.split_at_checked(convs_of(&prefix))?;
            members.push(Network::recognise(&weights, &prefix, own, epsilon_of)?);
            rest = after;
        }
        let width = members[0].local.first()?.inputs;
        let fits = rest.is_empty()
            && members.iter().all(|m| {
                m.local.first().map(|l| l.inputs) == Some(width)
                    && m.out.outputs() == members[0].out.outputs()
            });
        fits.then_some(Self { members })
    }

    /// Node features per node.
    pub fn input_width(&self) -> usize {
        self.members[0].local.first().map_or(0, |l| l.inputs)
    }

    /// Outputs per node.
    pub fn output_width(&self) -> usize {
        self.members[0].out.outputs()
    }

    /// Networks in the model: 1, or an ensemble's members.
    pub fn member_count(&self) -> usize {
        self.members.len()
    }

    /// Node features `x` ([n][inputs]) through the network (the members' mean for an ensemble)
    /// over edges `src → dst` with edge features `eattr`: [n][outputs].
    pub fn run(
        &self,
        x: &[f32],
        n: usize,
        src: &[i64],
        dst: &[i64],
        eattr: &[f32],
    ) -> Result<Vec<f32>, String> {
        Ok(mean_of(self.run_members(x, n, src, dst, eattr)?))
    }

    /// Each member's outputs, [n][outputs] apiece, in order.
    pub fn run_members(
        &self,
        x: &[f32],
        n: usize,
        src: &[i64],
        dst: &[i64],
        eattr: &[f32],
    ) -> Result<Vec<Vec<f32>>, String> {
        let inputs = self.input_width();
        if x.len() != n * inputs {
            return Err(format!(
                "input x has {} values for [{n}, {inputs}]",
                x.len()
            ));
        }
        if src.len() != dst.len() || src.len() != eattr.len() {
            return Err(format!(
                "src, dst and eattr have {}, {} and {} values",
                src.len(),
                dst.len(),
                eattr.len()
            ));
        }
        let index = |i: i64| -> Result<usize, String> {
            let w = if i < 0 { i + n as i64 } else { i };
            usize::try_from(w)
                .ok()
                .filter(|&w| w < n)
                .ok_or_else(|| format!("index {i} is out of range for a dimension of {n}"))
        };
        let src: Vec<usize> = src.iter().map(|&i| index(i)).collect::<Result<_, _>>()?;
        let dst: Vec<usize> = dst.iter().map(|&i| index(i)).collect::<Result<_, _>>()?;
        Ok(self
            .members
            .iter()
            .map(|member| member.run(x, n, &src, &dst, eattr))
            .collect())
    }
}

/// The members' outputs summed in order and divided by their number (one member: as it is), as
/// the exported ensemble computes it.
pub fn mean_of(members: Vec<Vec<f32>>) -> Vec<f32> {
    let count = members.len();
    let mut members = members.into_iter();
    let mut out = members.next().unwrap_or_default();
    if count > 1 {
        for member in members {
            for (sum, v) in out.iter_mut().zip(member) {
                *sum += v;
            }
        }
        out.iter_mut().for_each(|v| *v /= count as f32);
    }
    out
}

impl Network {
    /// The network whose weights are named `prefix` + the exporter's names, with `attention`
    /// its layers' attention vectors in order.
    fn recognise(
        weights: &HashMap<&str, Tensor>,
        prefix: &str,
        attention: &[Vec<f32>],
        epsilon_of: impl Fn(&str) -> Option<f32>,
    ) -> Option<Self> {
        let floats = |name: &str| -> Option<Vec<f32>> {
            let name = format!("{prefix}{name}");
            weights
                .get(name.as_str())?
                .floats(&name)
                .ok()
                .map(<[f32]>::to_vec)
        };
        let dense = |name: &str, bias: bool| -> Option<Dense> {
            let w = weights.get(format!("{prefix}{name}.weight").as_str())?;
            let [outputs, inputs] = w.shape[..] else {
                return None;
            };
            let bias = if bias {
                floats(&format!("{name}.bias"))?
            } else {
                vec![0.0; outputs]
            };
            (bias.len() == outputs && inputs > 0 && outputs > 0).then_some(Dense {
                weight: w.floats("weight").ok()?.to_vec(),
                bias,
                inputs,
            })
        };
        let local: Vec<Dense> = (0..)
            .map_while(|k| dense(&format!("local.{k}.0"), true))
            .collect();
        let mut convs = Vec::new();
        for (k, attention) in attention.iter().enumerate() {
            let c = format!("convs.{k}");
            let n = format!("norms.{k}");
            let (scale, shift) = (
                floats(&format!("{n}.weight"))?,
                floats(&format!("{n}.bias"))?,
            );
            let (mean, var) = (
                floats(&format!("{n}.running_mean"))?,
                floats(&format!("{n}.running_var"))?,
            );
            let epsilon = epsilon_of(&format!("{prefix}{n}"))?;
            let norm = (0..scale.len())
                .map(|i| {
                    Some([
                        *mean.get(i)?,
                        scale[i] / (var.get(i)? + epsilon).sqrt(),
                        *shift.get(i)?,
                    ])
                })
                .collect::<Option<Vec<_>>>()?;
            let edge = dense(&format!("{c}.lin_edge"), false)?;
            convs.push(Gatv2 {
                left: dense(&format!("{c}.lin_l"), true)?,
                right: dense(&format!("{c}.lin_r"), true)?,
                edge: edge.weight,
                attention: attention.clone(),
                bias: floats(&format!("{c}.bias"))?,
                norm,
            });
        }
        let out = dense("out", true)?;
        // Every layer's width must feed the next.
        let mut width = local.first()?.inputs;
        for layer in &local {
            (layer.inputs == width).then_some(())?;
            width = layer.outputs();
        }
        for conv in &convs {
            let fits = conv.left.inputs == width
                && conv.right.inputs == width
                && [
                    conv.right.outputs(),
                    conv.edge.len(),
                    conv.attention.len(),
                    conv.bias.len(),
                    conv.norm.len(),
                ]
                .iter()
                .all(|&n| n == conv.left.outputs());
            fits.then_some(())?;
            width = conv.left.outputs();
        }
        (out.inputs == width && !convs.is_empty()).then_some(Self { local, convs, out })
    }

    /// [`FusedGnn::run`] of this network, the indices checked.
    fn run(&self, x: &[f32], n: usize, src: &[usize], dst: &[usize], eattr: &[f32]) -> Vec<f32> {
        let (mut h, mut next) = (x.to_vec(), Vec::new());
        for layer in &self.local {
            layer.apply(&h, &mut next);
            next.iter_mut().for_each(|v| *v = leaky(*v, NODE_SLOPE));
            std::mem::swap(&mut h, &mut next);
        }
        let (mut left, mut right) = (Vec::new(), Vec::new());
        let mut score = vec![0.0f32; src.len()];
        let mut top = vec![0.0f32; n];
        let mut sum = vec![0.0f32; n];
        for conv in &self.convs {
            let c = conv.left.outputs();
            conv.left.apply(&h, &mut left);
            conv.right.apply(&h, &mut right);
            let mut e = vec![0.0f32; c];
            for (k, ((&j, &i), &a)) in src.iter().zip(dst).zip(eattr).enumerate() {
                // Rows as slices, so the channel loop has no index checks and vectorises.
                let (l, r) = (&left[j * c..][..c], &right[i * c..][..c]);
                for (((e, &l), &r), &w) in e.iter_mut().zip(l).zip(r).zip(&conv.edge) {
                    *e = leaky(l + r + (0.0 + a * w), ATTENTION_SLOPE);
                }
                score[k] = dot(&e, &conv.attention);
            }
            // Softmax over each target's incoming edges, as the graph's scatters compute it.
            top.iter_mut().for_each(|t| *t = -1e30);
            for (&i, &s) in dst.iter().zip(&score) {
                // A compare, not `f32::max` (a libm call in wasm); the same for scores not NaN,
                // and a NaN score keeps the maximum as `max` would.
                if s > top[i] {
                    top[i] = s;
                }
            }
            sum.iter_mut().for_each(|s| *s = 0.0);
            for (&i, s) in dst.iter().zip(score.iter_mut()) {
                *s = libm::expf(*s - top[i]);
                sum[i] += *s;
            }
            next.clear();
            next.resize(n * c, 0.0);
            for ((&j, &i), &s) in src.iter().zip(dst).zip(&score) {
                let alpha = s / sum[i];
                for (v, &l) in next[i * c..][..c].iter_mut().zip(&left[j * c..][..c]) {
                    *v += alpha * l;
                }
            }
            for row in next.chunks_exact_mut(c) {
                for ((v, &b), &[mean, factor, shift]) in
                    row.iter_mut().zip(&conv.bias).zip(&conv.norm)
                {
                    *v = leaky((*v + b - mean) * factor + shift, NODE_SLOPE);
                }
            }
            std::mem::swap(&mut h, &mut next);
        }
        self.out.apply(&h, &mut next);
        next
    }
}
