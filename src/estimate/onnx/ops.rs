//! The ONNX operators this runtime evaluates (those PyTorch's exporter writes for the LSP-GNN and
//! LSP-Local models and for small per-node networks), each by the ONNX specification, in f32
//! with a fixed order of summation so that native and wasm builds give the same bits.

use super::proto::{data_type, AttributeProto, NodeProto};
use super::tensor::{
    broadcast_offsets, broadcast_shape, element_count, normalize_axis, strides, zip_broadcast,
    Data, Tensor,
};

/// How a scatter combines an update with the value already there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reduction {
    /// Overwrite.
    None,
    /// Sum.
    Add,
    /// Product.
    Mul,
    /// Maximum.
    Max,
    /// Minimum.
    Min,
}

/// Elementwise binary operators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Binary {
    /// a + b
    Add,
    /// a − b
    Sub,
    /// a · b
    Mul,
    /// a / b
    Div,
}

/// Elementwise comparisons (result bool).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Compare {
    /// a < b
    Less,
    /// a > b
    Greater,
    /// a == b
    Equal,
}

/// Elementwise float functions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Unary {
    /// max(x, 0)
    Relu,
    /// x or alpha · x below 0.
    LeakyRelu(f32),
    /// e^x
    Exp,
    /// ln x
    Log,
    /// 1 / (1 + e^−x)
    Sigmoid,
    /// tanh x
    Tanh,
    /// √x
    Sqrt,
    /// −x
    Neg,
    /// |x|
    Abs,
}

/// One operator with its attributes.
#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    /// Y = alpha · A' · B' + beta · C.
    Gemm {
        /// Scale of the product.
        alpha: f32,
        /// Scale of C.
        beta: f32,
        /// A is transposed.
        trans_a: bool,
        /// B is transposed.
        trans_b: bool,
    },
    /// numpy matmul.
    MatMul,
    /// Elementwise with broadcasting.
    Binary(Binary),
    /// Elementwise comparison with broadcasting.
    Compare(Compare),
    /// Elementwise function.
    Unary(Unary),
    /// cond ? x : y with broadcasting.
    Where,
    /// Inference-mode batch normalisation over axis 1.
    BatchNorm {
        /// Added to the variance.
        epsilon: f32,
    },
    /// Softmax along an axis (before opset 13: over the flattened axes from `axis` on).
    Softmax {
        /// Axis.
        axis: i64,
        /// The pre-13 flattening form.
        flatten: bool,
    },
    /// Sum over axes.
    ReduceSum {
        /// Axes given as an attribute (before opset 13).
        axes: Option<Vec<i64>>,
        /// Keep reduced axes as size 1.
        keepdims: bool,
        /// No axes means identity rather than all axes.
        noop_with_empty_axes: bool,
    },
    /// Rows picked along an axis.
    Gather {
        /// Axis.
        axis: i64,
    },
    /// Values written at positions given per element.
    ScatterElements {
        /// Axis.
        axis: i64,
        /// Combination.
        reduction: Reduction,
    },
    /// Slices written at index tuples.
    ScatterNd {
        /// Combination.
        reduction: Reduction,
    },
    /// The input's shape (a part of it).
    Shape {
        /// First axis.
        start: i64,
        /// One past the last axis.
        end: Option<i64>,
    },
    /// Another shape of the same values.
    Reshape {
        /// 0 in the shape means 0, not "keep".
        allow_zero: bool,
    },
    /// Size-1 axes inserted.
    Unsqueeze {
        /// Axes given as an attribute (before opset 13).
        axes: Option<Vec<i64>>,
    },
    /// Size-1 axes removed.
    Squeeze {
        /// Axes given as an attribute (before opset 13).
        axes: Option<Vec<i64>>,
    },
    /// Broadcast to a shape.
    Expand,
    /// Tensors joined along an axis.
    Concat {
        /// Axis.
        axis: i64,
    },
    /// A strided window (opset 10 and later: starts, ends, axes, steps as inputs).
    Slice,
    /// Axes permuted.
    Transpose {
        /// New order (reversed when absent).
        perm: Option<Vec<i64>>,
    },
    /// Element type changed.
    Cast {
        /// TensorProto.DataType to convert to.
        to: i32,
    },
    /// A constant tensor.
    Constant(Tensor),
    /// The input itself.
    Identity,
}

/// The operators [`Op::parse`] accepts, for messages.
pub const SUPPORTED: &str = "Abs, Add, BatchNormalization, Cast, Concat, Constant, Div, Equal, \
Exp, Expand, Gather, Gemm, Greater, Identity, LeakyRelu, Less, Log, MatMul, Mul, Neg, Relu, \
ReduceSum, Reshape, ScatterElements, ScatterND, Shape, Sigmoid, Slice, Softmax, Sqrt, Squeeze, \
Sub, Tanh, Transpose, Unsqueeze, Where";

fn attribute<'a>(node: &'a NodeProto, name: &str) -> Option<&'a AttributeProto> {
    node.attribute.iter().find(|a| a.name == name)
}

fn int_attr(node: &NodeProto, name: &str, default: i64) -> i64 {
    attribute(node, name).map_or(default, |a| a.i)
}

fn float_attr(node: &NodeProto, name: &str, default: f32) -> f32 {
    attribute(node, name).map_or(default, |a| a.f)
}

fn ints_attr(node: &NodeProto, name: &str) -> Option<Vec<i64>> {
    attribute(node, name).map(|a| a.ints.clone())
}

fn reduction_attr(node: &NodeProto) -> Result<Reduction, String> {
    let s = attribute(node, "reduction").map_or(&b"none"[..], |a| &a.s[..]);
    Ok(match s {
        b"none" => Reduction::None,
        b"add" => Reduction::Add,
        b"mul" => Reduction::Mul,
        b"max" => Reduction::Max,
        b"min" => Reduction::Min,
        other => {
            return Err(format!(
                "reduction \"{}\" is not one of none, add, mul, max, min",
                String::from_utf8_lossy(other)
            ))
        }
    })
}

impl Op {
    /// The operator of `node` in a graph of standard-domain opset `opset`.
    pub fn parse(node: &NodeProto, opset: i64) -> Result<Self, String> {
        if !(node.domain.is_empty() || node.domain == "ai.onnx") {
            return Err(format!(
                "operator {} of domain \"{}\" is not supported (only the standard domain is)",
                node.op_type, node.domain
            ));
        }
        if node
            .attribute
            .iter()
            .any(|a| a.g.is_some() || !a.graphs.is_empty())
        {
            return Err(format!("operator {} has a subgraph", node.op_type));
        }
        let unary = |u| Ok(Op::Unary(u));
        match node.op_type.as_str() {
            "Gemm" => Ok(Op::Gemm {
                alpha: float_attr(node, "alpha", 1.0),
                beta: float_attr(node, "beta", 1.0),
                trans_a: int_attr(node, "transA", 0) != 0,
                trans_b: int_attr(node, "transB", 0) != 0,
            }),
            "MatMul" => Ok(Op::MatMul),
            "Add" => Ok(Op::Binary(Binary::Add)),
            "Sub" => Ok(Op::Binary(Binary::Sub)),
            "Mul" => Ok(Op::Binary(Binary::Mul)),
            "Div" => Ok(Op::Binary(Binary::Div)),
            "Less" => Ok(Op::Compare(Compare::Less)),
            "Greater" => Ok(Op::Compare(Compare::Greater)),
            "Equal" => Ok(Op::Compare(Compare::Equal)),
            "Relu" => unary(Unary::Relu),
            "LeakyRelu" => unary(Unary::LeakyRelu(float_attr(node, "alpha", 0.01))),
            "Exp" => unary(Unary::Exp),
            "Log" => unary(Unary::Log),
            "Sigmoid" => unary(Unary::Sigmoid),
            "Tanh" => unary(Unary::Tanh),
            "Sqrt" => unary(Unary::Sqrt),
            "Neg" => unary(Unary::Neg),
            "Abs" => unary(Unary::Abs),
            "Where" => Ok(Op::Where),
            "BatchNormalization" => {
                if int_attr(node, "training_mode", 0) != 0 {
                    return Err("BatchNormalization in training mode".into());
                }
                Ok(Op::BatchNorm {
                    epsilon: float_attr(node, "epsilon", 1e-5),
                })
            }
            "Softmax" => Ok(Op::Softmax {
                axis: int_attr(node, "axis", if opset >= 13 { -1 } else { 1 }),
                flatten: opset < 13,
            }),
            "ReduceSum" => Ok(Op::ReduceSum {
                axes: if opset >= 13 {
                    None
                } else {
                    Some(ints_attr(node, "axes").unwrap_or_default())
                },
                keepdims: int_attr(node, "keepdims", 1) != 0,
                noop_with_empty_axes: int_attr(node, "noop_with_empty_axes", 0) != 0,
            }),
            "Gather" => Ok(Op::Gather {
                axis: int_attr(node, "axis", 0),
            }),
            "ScatterElements" => Ok(Op::ScatterElements {
                axis: int_attr(node, "axis", 0),
                reduction: reduction_attr(node)?,
            }),
            "ScatterND" => Ok(Op::ScatterNd {
                reduction: reduction_attr(node)?,
            }),
            "Shape" => Ok(Op::Shape {
                start: int_attr(node, "start", 0),
                end: attribute(node, "end").map(|a| a.i),
            }),
            "Reshape" => Ok(Op::Reshape {
                allow_zero: int_attr(node, "allowzero", 0) != 0,
            }),
            "Unsqueeze" => Ok(Op::Unsqueeze {
                axes: if opset >= 13 {
                    None
                } else {
                    Some(ints_attr(node, "axes").unwrap_or_default())
                },
            }),
            "Squeeze" => Ok(Op::Squeeze {
                axes: if opset >= 13 {
                    None
                } else {
                    ints_attr(node, "axes")
                },
            }),
            "Expand" => Ok(Op::Expand),
            "Concat" => Ok(Op::Concat {
                axis: attribute(node, "axis")
                    .map(|a| a.i)
                    .ok_or("Concat without an axis")?,
            }),
            "Slice" if opset >= 10 => Ok(Op::Slice),
            "Transpose" => Ok(Op::Transpose {
                perm: ints_attr(node, "perm"),
            }),
            "Cast" => {
                let to = int_attr(node, "to", 0) as i32;
                match to {
                    data_type::FLOAT | data_type::DOUBLE => Ok(Op::Cast {
                        to: data_type::FLOAT,
                    }),
                    data_type::INT64 | data_type::INT32 => Ok(Op::Cast {
                        to: data_type::INT64,
                    }),
                    data_type::BOOL => Ok(Op::Cast { to }),
                    _ => Err(format!("Cast to element type {to}")),
                }
            }
            "Constant" => {
                let a = node.attribute.first().ok_or("Constant without a value")?;
                let t = match a.name.as_str() {
                    "value" => Tensor::from_proto(a.t.as_ref().ok_or("Constant value missing")?)?,
                    "value_float" => Tensor::f32(vec![], vec![a.f])?,
                    "value_floats" => Tensor::f32(vec![a.floats.len()], a.floats.clone())?,
                    "value_int" => Tensor::i64(vec![], vec![a.i])?,
                    "value_ints" => Tensor::i64(vec![a.ints.len()], a.ints.clone())?,
                    other => return Err(format!("Constant with attribute {other}")),
                };
                Ok(Op::Constant(t))
            }
            "Identity" => Ok(Op::Identity),
            other => Err(format!(
                "operator {other} is not supported (supported: {SUPPORTED})"
            )),
        }
    }

    /// Applies the operator to `inputs` (None for an omitted optional input).
    pub fn eval(&self, inputs: &[Option<&Tensor>]) -> Result<Tensor, String> {
        let input = |k: usize| -> Result<&Tensor, String> {
            inputs
                .get(k)
                .copied()
                .flatten()
                .ok_or_else(|| format!("input {k} is missing"))
        };
        let optional = |k: usize| inputs.get(k).copied().flatten();
        match self {
            Op::Gemm {
                alpha,
                beta,
                trans_a,
                trans_b,
            } => gemm(
                input(0)?,
                input(1)?,
                optional(2),
                *alpha,
                *beta,
                *trans_a,
                *trans_b,
            ),
            Op::MatMul => matmul(input(0)?, input(1)?),
            Op::Binary(b) => binary(*b, input(0)?, input(1)?),
            Op::Compare(c) => compare(*c, input(0)?, input(1)?),
            Op::Unary(u) => unary(*u, input(0)?),
            Op::Where => select(input(0)?, input(1)?, input(2)?),
            Op::BatchNorm { epsilon } => batch_norm(
                input(0)?,
                [input(1)?, input(2)?, input(3)?, input(4)?],
                *epsilon,
            ),
            Op::Softmax { axis, flatten } => softmax(input(0)?, *axis, *flatten),
            Op::ReduceSum {
                axes,
                keepdims,
                noop_with_empty_axes,
            } => {
                let axes = match (axes, optional(1)) {
                    (Some(a), _) => a.clone(),
                    (None, Some(t)) => t.ints("ReduceSum axes")?.to_vec(),
                    (None, None) => Vec::new(),
                };
                reduce_sum(input(0)?, &axes, *keepdims, *noop_with_empty_axes)
            }
            Op::Gather { axis } => gather(input(0)?, input(1)?, *axis),
            Op::ScatterElements { axis, reduction } => {
                scatter_elements(input(0)?, input(1)?, input(2)?, *axis, *reduction)
            }
            Op::ScatterNd { reduction } => scatter_nd(input(0)?, input(1)?, input(2)?, *reduction),
            Op::Shape { start, end } => {
                let x = input(0)?;
                let r = x.rank() as i64;
                let clamp = |v: i64| (if v < 0 { v + r } else { v }).clamp(0, r) as usize;
                let (s, e) = (clamp(*start), clamp(end.unwrap_or(r)));
                let dims: Vec<i64> = x.shape[s..e.max(s)].iter().map(|&d| d as i64).collect();
                Tensor::i64(vec![dims.len()], dims)
            }
            Op::Reshape { allow_zero } => reshape(input(0)?, input(1)?, *allow_zero),
            Op::Unsqueeze { axes } => {
                let axes = match axes {
                    Some(a) => a.clone(),
                    None => input(1)?.ints("Unsqueeze axes")?.to_vec(),
                };
                unsqueeze(input(0)?, &axes)
            }
            Op::Squeeze { axes } => {
                let axes = match (axes, optional(1)) {
                    (Some(a), _) => Some(a.clone()),
                    (None, Some(t)) => Some(t.ints("Squeeze axes")?.to_vec()),
                    (None, None) => None,
                };
                squeeze(input(0)?, axes.as_deref())
            }
            Op::Expand => {
                let x = input(0)?;
                let shape = dims_of(input(1)?, "Expand shape")?;
                let out = broadcast_shape(&x.shape, &shape)?;
                broadcast_to(x, &out)
            }
            Op::Concat { axis } => {
                let parts: Vec<&Tensor> = inputs.iter().flatten().copied().collect();
                concat(&parts, *axis)
            }
            Op::Slice => slice(input(0)?, input(1)?, input(2)?, optional(3), optional(4)),
            Op::Transpose { perm } => transpose(input(0)?, perm.as_deref()),
            Op::Cast { to } => cast(input(0)?, *to),
            Op::Constant(t) => Ok(t.clone()),
            Op::Identity => Ok(input(0)?.clone()),
        }
    }
}

/// Non-negative dimensions from an int64 shape tensor.
fn dims_of(t: &Tensor, what: &str) -> Result<Vec<usize>, String> {
    t.ints(what)?
        .iter()
        .map(|&d| usize::try_from(d).map_err(|_| format!("{what}: dimension {d}")))
        .collect()
}

/// A copy of `x` broadcast to `out` (which `x.shape` must broadcast to).
fn broadcast_to(x: &Tensor, out: &[usize]) -> Result<Tensor, String> {
    if x.shape == out {
        return Ok(x.clone());
    }
    element_count(out)?;
    let offsets = broadcast_offsets(&x.shape, out);
    Ok(Tensor {
        shape: out.to_vec(),
        data: gather_flat(&x.data, &offsets),
    })
}

/// The values of `data` at `offsets`.
fn gather_flat(data: &Data, offsets: &[usize]) -> Data {
    match data {
        Data::F32(v) => Data::F32(offsets.iter().map(|&i| v[i]).collect()),
        Data::I64(v) => Data::I64(offsets.iter().map(|&i| v[i]).collect()),
        Data::Bool(v) => Data::Bool(offsets.iter().map(|&i| v[i]).collect()),
    }
}

fn gemm(
    a: &Tensor,
    b: &Tensor,
    c: Option<&Tensor>,
    alpha: f32,
    beta: f32,
    trans_a: bool,
    trans_b: bool,
) -> Result<Tensor, String> {
    if a.rank() != 2 || b.rank() != 2 {
        return Err(format!(
            "Gemm needs 2-d A and B, got {:?} and {:?}",
            a.shape, b.shape
        ));
    }
    let (av, bv) = (a.floats("Gemm A")?, b.floats("Gemm B")?);
    let (m, k) = if trans_a {
        (a.shape[1], a.shape[0])
    } else {
        (a.shape[0], a.shape[1])
    };
    let (kb, n) = if trans_b {
        (b.shape[1], b.shape[0])
    } else {
        (b.shape[0], b.shape[1])
    };
    if k != kb {
        return Err(format!(
            "Gemm: A {:?} and B {:?} do not multiply (transA {trans_a}, transB {trans_b})",
            a.shape, b.shape
        ));
    }
    element_count(&[m, n])?;
    // Both operands as rows of the summed axis, so every dot product walks contiguous memory.
    let rows_a: Vec<f32> = if trans_a {
        transpose_2d(av, k, m)
    } else {
        av.to_vec()
    };
    let cols_b: Vec<f32> = if trans_b {
        bv.to_vec()
    } else {
        transpose_2d(bv, k, n)
    };
    let bias = match c {
        Some(c) if beta != 0.0 => {
            let cv = c.floats("Gemm C")?;
            broadcast_shape(&c.shape, &[m, n])
                .ok()
                .filter(|s| s == &[m, n])
                .ok_or_else(|| format!("Gemm: C {:?} does not broadcast to [{m}, {n}]", c.shape))?;
            Some(
                broadcast_offsets(&c.shape, &[m, n])
                    .into_iter()
                    .map(|i| cv[i])
                    .collect::<Vec<_>>(),
            )
        }
        _ => None,
    };
    let mut y = Vec::with_capacity(m * n);
    for i in 0..m {
        let row = &rows_a[i * k..(i + 1) * k];
        for j in 0..n {
            let col = &cols_b[j * k..(j + 1) * k];
            let dot = dot(row, col);
            let scaled = if alpha == 1.0 { dot } else { alpha * dot };
            y.push(match &bias {
                Some(bias) if beta == 1.0 => scaled + bias[i * n + j],
                Some(bias) => scaled + beta * bias[i * n + j],
                None => scaled,
            });
        }
    }
    Tensor::f32(vec![m, n], y)
}

/// Σ a_i b_i over the shorter length: eight running sums (of the products at positions k mod 8,
/// in order), added pairwise, then the tail in order — one fixed order on every platform, in
/// eight independent chains the compiler can vectorise.
#[inline]
pub(super) fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let whole = n / 8 * 8;
    let mut lanes = [0.0f32; 8];
    for (x, y) in a[..whole].chunks_exact(8).zip(b[..whole].chunks_exact(8)) {
        for k in 0..8 {
            lanes[k] += x[k] * y[k];
        }
    }
    let tail = a[whole..n]
        .iter()
        .zip(&b[whole..n])
        .fold(0.0f32, |s, (&x, &y)| s + x * y);
    let [l0, l1, l2, l3, l4, l5, l6, l7] = lanes;
    (((l0 + l1) + (l2 + l3)) + ((l4 + l5) + (l6 + l7))) + tail
}

/// `v` ([rows, cols]) transposed.
fn transpose_2d(v: &[f32], rows: usize, cols: usize) -> Vec<f32> {
    let mut t = Vec::with_capacity(v.len());
    for c in 0..cols {
        t.extend((0..rows).map(|r| v[r * cols + c]));
    }
    t
}

fn matmul(a: &Tensor, b: &Tensor) -> Result<Tensor, String> {
    let (av, bv) = (a.floats("MatMul A")?, b.floats("MatMul B")?);
    if a.rank() == 0 || b.rank() == 0 {
        return Err("MatMul of a scalar".into());
    }
    // 1-d operands become a row (A) or a column (B), removed again from the result.
    let sa = if a.rank() == 1 {
        vec![1, a.shape[0]]
    } else {
        a.shape.clone()
    };
    let sb = if b.rank() == 1 {
        vec![b.shape[0], 1]
    } else {
        b.shape.clone()
    };
    let (m, k) = (sa[sa.len() - 2], sa[sa.len() - 1]);
    let (kb, n) = (sb[sb.len() - 2], sb[sb.len() - 1]);
    if k != kb {
        return Err(format!(
            "MatMul: {:?} and {:?} do not multiply",
            a.shape, b.shape
        ));
    }
    let batch_a = &sa[..sa.len() - 2];
    let batch_b = &sb[..sb.len() - 2];
    let batch = broadcast_shape(batch_a, batch_b)?;
    let mut out_shape = batch.clone();
    out_shape.extend([m, n]);
    let count = element_count(&out_shape)?;
    let batches: usize = batch.iter().product();
    let offsets_a = broadcast_offsets(batch_a, &batch);
    let offsets_b = broadcast_offsets(batch_b, &batch);
    let mut y = Vec::with_capacity(count);
    for t in 0..batches {
        let ma = &av[offsets_a[t] * m * k..(offsets_a[t] + 1) * m * k];
        let cols = transpose_2d(&bv[offsets_b[t] * k * n..(offsets_b[t] + 1) * k * n], k, n);
        for i in 0..m {
            let row = &ma[i * k..(i + 1) * k];
            y.extend((0..n).map(|j| dot(row, &cols[j * k..(j + 1) * k])));
        }
    }
    if a.rank() == 1 {
        out_shape.remove(out_shape.len() - 2);
    }
    if b.rank() == 1 {
        out_shape.pop();
    }
    Tensor::f32(out_shape, y)
}

fn binary(op: Binary, a: &Tensor, b: &Tensor) -> Result<Tensor, String> {
    match (&a.data, &b.data) {
        (Data::F32(x), Data::F32(y)) => {
            let f = match op {
                Binary::Add => |p: f32, q: f32| p + q,
                Binary::Sub => |p: f32, q: f32| p - q,
                Binary::Mul => |p: f32, q: f32| p * q,
                Binary::Div => |p: f32, q: f32| p / q,
            };
            let (shape, v) = zip_broadcast((x, &a.shape), (y, &b.shape), f)?;
            Tensor::f32(shape, v)
        }
        (Data::I64(x), Data::I64(y)) => {
            let (shape, v) =
                zip_broadcast((x, &a.shape), (y, &b.shape), |p: i64, q: i64| match op {
                    Binary::Add => p.checked_add(q),
                    Binary::Sub => p.checked_sub(q),
                    Binary::Mul => p.checked_mul(q),
                    Binary::Div => p.checked_div(q),
                })?;
            let v: Option<Vec<i64>> = v.into_iter().collect();
            Tensor::i64(shape, v.ok_or("int64 overflow or division by zero")?)
        }
        (x, y) => Err(format!("{op:?} of {} and {}", x.type_name(), y.type_name())),
    }
}

fn compare(op: Compare, a: &Tensor, b: &Tensor) -> Result<Tensor, String> {
    fn cmp<T: PartialOrd + Copy>(op: Compare) -> impl Fn(T, T) -> bool {
        move |p, q| match op {
            Compare::Less => p < q,
            Compare::Greater => p > q,
            Compare::Equal => p == q,
        }
    }
    let (shape, v) = match (&a.data, &b.data) {
        (Data::F32(x), Data::F32(y)) => zip_broadcast((x, &a.shape), (y, &b.shape), cmp(op))?,
        (Data::I64(x), Data::I64(y)) => zip_broadcast((x, &a.shape), (y, &b.shape), cmp(op))?,
        (x, y) => return Err(format!("{op:?} of {} and {}", x.type_name(), y.type_name())),
    };
    Tensor::new(shape, Data::Bool(v))
}

fn unary(op: Unary, x: &Tensor) -> Result<Tensor, String> {
    let v = x.floats(&format!("{op:?} input"))?;
    // libm, not the platform's maths library: the same bits natively and in wasm.
    let f: Box<dyn Fn(f32) -> f32> = match op {
        Unary::Relu => Box::new(|v: f32| v.max(0.0)),
        Unary::LeakyRelu(alpha) => Box::new(move |v: f32| if v < 0.0 { alpha * v } else { v }),
        Unary::Exp => Box::new(libm::expf),
        Unary::Log => Box::new(libm::logf),
        Unary::Sigmoid => Box::new(|v: f32| 1.0 / (1.0 + libm::expf(-v))),
        Unary::Tanh => Box::new(libm::tanhf),
        Unary::Sqrt => Box::new(f32::sqrt),
        Unary::Neg => Box::new(|v: f32| -v),
        Unary::Abs => Box::new(f32::abs),
    };
    Tensor::f32(x.shape.clone(), v.iter().map(|&v| f(v)).collect())
}

fn select(cond: &Tensor, x: &Tensor, y: &Tensor) -> Result<Tensor, String> {
    let Data::Bool(c) = &cond.data else {
        return Err(format!(
            "Where condition must be bool, is {}",
            cond.data.type_name()
        ));
    };
    let out = broadcast_shape(&broadcast_shape(&cond.shape, &x.shape)?, &y.shape)?;
    element_count(&out)?;
    let (oc, ox, oy) = (
        broadcast_offsets(&cond.shape, &out),
        broadcast_offsets(&x.shape, &out),
        broadcast_offsets(&y.shape, &out),
    );
    let data = match (&x.data, &y.data) {
        (Data::F32(a), Data::F32(b)) => Data::F32(
            (0..oc.len())
                .map(|i| if c[oc[i]] { a[ox[i]] } else { b[oy[i]] })
                .collect(),
        ),
        (Data::I64(a), Data::I64(b)) => Data::I64(
            (0..oc.len())
                .map(|i| if c[oc[i]] { a[ox[i]] } else { b[oy[i]] })
                .collect(),
        ),
        (a, b) => return Err(format!("Where of {} and {}", a.type_name(), b.type_name())),
    };
    Tensor::new(out, data)
}

fn batch_norm(x: &Tensor, params: [&Tensor; 4], epsilon: f32) -> Result<Tensor, String> {
    let v = x.floats("BatchNormalization input")?;
    if x.rank() < 2 {
        return Err(format!("BatchNormalization of shape {:?}", x.shape));
    }
    let c = x.shape[1];
    let names = ["scale", "bias", "mean", "var"];
    let mut p = Vec::with_capacity(4);
    for (t, name) in params.iter().zip(names) {
        let values = t.floats(&format!("BatchNormalization {name}"))?;
        if values.len() != c {
            return Err(format!(
                "BatchNormalization {name} has {} values for {c} channels",
                values.len()
            ));
        }
        p.push(values);
    }
    let inner: usize = x.shape[2..].iter().product();
    // y = (x − mean) / √(var + ε) · scale + bias, the scale folded per channel.
    let factor: Vec<f32> = (0..c)
        .map(|k| p[0][k] / (p[3][k] + epsilon).sqrt())
        .collect();
    let y = v
        .iter()
        .enumerate()
        .map(|(i, &value)| {
            let k = (i / inner) % c;
            (value - p[2][k]) * factor[k] + p[1][k]
        })
        .collect();
    Tensor::f32(x.shape.clone(), y)
}

fn softmax(x: &Tensor, axis: i64, flatten: bool) -> Result<Tensor, String> {
    let v = x.floats("Softmax input")?;
    let axis = normalize_axis(axis, x.rank())?;
    // Groups of `len` values `stride` apart; the pre-13 form softmaxes each flattened block.
    let (len, stride) = if flatten {
        (x.shape[axis..].iter().product::<usize>(), 1)
    } else {
        (x.shape[axis], x.shape[axis + 1..].iter().product::<usize>())
    };
    let mut y = v.to_vec();
    if len == 0 {
        return Tensor::f32(x.shape.clone(), y);
    }
    let groups = v.len() / len;
    for g in 0..groups {
        let base = (g / stride) * len * stride + g % stride;
        let at = |j: usize| base + j * stride;
        let top = (0..len).map(|j| v[at(j)]).fold(f32::NEG_INFINITY, f32::max);
        let mut sum = 0.0f32;
        for j in 0..len {
            let e = libm::expf(v[at(j)] - top);
            y[at(j)] = e;
            sum += e;
        }
        for j in 0..len {
            y[at(j)] /= sum;
        }
    }
    Tensor::f32(x.shape.clone(), y)
}

fn reduce_sum(x: &Tensor, axes: &[i64], keepdims: bool, noop: bool) -> Result<Tensor, String> {
    let v = x.floats("ReduceSum input")?;
    if axes.is_empty() && noop {
        return Ok(x.clone());
    }
    let reduced: Vec<bool> = if axes.is_empty() {
        vec![true; x.rank()]
    } else {
        let mut r = vec![false; x.rank()];
        for &a in axes {
            r[normalize_axis(a, x.rank())?] = true;
        }
        r
    };
    let kept: Vec<usize> = x
        .shape
        .iter()
        .zip(&reduced)
        .map(|(&d, &r)| if r { 1 } else { d })
        .collect();
    // Each input element adds into its output element, in input order.
    let mut sum = vec![0.0f32; kept.iter().product()];
    for (value, o) in v.iter().zip(reduction_offsets(&x.shape, &kept)) {
        sum[o] += value;
    }
    let shape = if keepdims {
        kept
    } else {
        x.shape
            .iter()
            .zip(&reduced)
            .filter(|(_, &r)| !r)
            .map(|(&d, _)| d)
            .collect()
    };
    Tensor::f32(shape, sum)
}

/// For every element of a tensor of `shape`, its flat position in `kept` (`shape` with some
/// axes reduced to 1).
fn reduction_offsets(shape: &[usize], kept: &[usize]) -> Vec<usize> {
    let st = strides(kept);
    let reduced_strides: Vec<usize> = st
        .iter()
        .zip(kept)
        .map(|(&s, &d)| if d == 1 { 0 } else { s })
        .collect();
    let count: usize = shape.iter().product();
    let mut out = Vec::with_capacity(count);
    let mut index = vec![0usize; shape.len()];
    for _ in 0..count {
        out.push(index.iter().zip(&reduced_strides).map(|(i, s)| i * s).sum());
        advance(&mut index, shape);
    }
    out
}

/// Moves row-major coordinates `index` within `shape` to the next element (past the last one
/// they wrap to zero).
fn advance(index: &mut [usize], shape: &[usize]) {
    for k in (0..index.len()).rev() {
        index[k] += 1;
        if index[k] < shape[k] {
            return;
        }
        index[k] = 0;
    }
}

/// `i` (negative counts from the end) as an index below `dim`.
fn wrap_index(i: i64, dim: usize) -> Result<usize, String> {
    let d = dim as i64;
    let w = if i < 0 { i + d } else { i };
    if (0..d).contains(&w) {
        Ok(w as usize)
    } else {
        Err(format!(
            "index {i} is out of range for a dimension of {dim}"
        ))
    }
}

fn gather(data: &Tensor, indices: &Tensor, axis: i64) -> Result<Tensor, String> {
    let idx = indices.ints("Gather indices")?;
    let axis = normalize_axis(axis, data.rank())?;
    let dim = data.shape[axis];
    let outer: usize = data.shape[..axis].iter().product();
    let inner: usize = data.shape[axis + 1..].iter().product();
    let mut shape = data.shape[..axis].to_vec();
    shape.extend(&indices.shape);
    shape.extend(&data.shape[axis + 1..]);
    element_count(&shape)?;
    let rows = idx
        .iter()
        .map(|&i| wrap_index(i, dim))
        .collect::<Result<Vec<_>, _>>()?;
    let mut offsets = Vec::with_capacity(outer * rows.len() * inner);
    for o in 0..outer {
        for &r in &rows {
            let start = (o * dim + r) * inner;
            offsets.extend(start..start + inner);
        }
    }
    Ok(Tensor {
        shape,
        data: gather_flat(&data.data, &offsets),
    })
}

fn combine(reduction: Reduction, old: f32, new: f32) -> f32 {
    match reduction {
        Reduction::None => new,
        Reduction::Add => old + new,
        Reduction::Mul => old * new,
        Reduction::Max => old.max(new),
        Reduction::Min => old.min(new),
    }
}

fn scatter_elements(
    data: &Tensor,
    indices: &Tensor,
    updates: &Tensor,
    axis: i64,
    reduction: Reduction,
) -> Result<Tensor, String> {
    let mut out = data.floats("ScatterElements data")?.to_vec();
    let idx = indices.ints("ScatterElements indices")?;
    let upd = updates.floats("ScatterElements updates")?;
    if indices.shape != updates.shape || indices.rank() != data.rank() {
        return Err(format!(
            "ScatterElements: indices {:?}, updates {:?} and data {:?} do not agree",
            indices.shape, updates.shape, data.shape
        ));
    }
    let axis = normalize_axis(axis, data.rank())?;
    if indices
        .shape
        .iter()
        .zip(&data.shape)
        .enumerate()
        .any(|(k, (&i, &d))| k != axis && i > d)
    {
        return Err(format!(
            "ScatterElements: indices {:?} exceed data {:?}",
            indices.shape, data.shape
        ));
    }
    let ds = strides(&data.shape);
    let mut index = vec![0usize; indices.rank()];
    for (&i, &u) in idx.iter().zip(upd) {
        let target = wrap_index(i, data.shape[axis])?;
        let at: usize = index
            .iter()
            .enumerate()
            .map(|(k, &c)| if k == axis { target } else { c } * ds[k])
            .sum();
        out[at] = combine(reduction, out[at], u);
        advance(&mut index, &indices.shape);
    }
    Tensor::f32(data.shape.clone(), out)
}

fn scatter_nd(
    data: &Tensor,
    indices: &Tensor,
    updates: &Tensor,
    reduction: Reduction,
) -> Result<Tensor, String> {
    let mut out = data.floats("ScatterND data")?.to_vec();
    let idx = indices.ints("ScatterND indices")?;
    let upd = updates.floats("ScatterND updates")?;
    let q = indices.rank();
    let k = *indices
        .shape
        .last()
        .ok_or("ScatterND indices are a scalar")?;
    if q == 0 || k > data.rank() {
        return Err(format!(
            "ScatterND: indices {:?} for data {:?}",
            indices.shape, data.shape
        ));
    }
    let slice: usize = data.shape[k..].iter().product();
    let mut expected = indices.shape[..q - 1].to_vec();
    expected.extend(&data.shape[k..]);
    if updates.shape != expected {
        return Err(format!(
            "ScatterND: updates {:?}, expected {expected:?}",
            updates.shape
        ));
    }
    let ds = strides(&data.shape);
    for (tuple, values) in idx
        .chunks_exact(k.max(1))
        .zip(upd.chunks_exact(slice.max(1)))
    {
        let mut start = 0;
        for (axis, &i) in tuple.iter().enumerate().take(k) {
            start += wrap_index(i, data.shape[axis])? * ds[axis];
        }
        for (o, &u) in out[start..start + slice].iter_mut().zip(values) {
            *o = combine(reduction, *o, u);
        }
    }
    Tensor::f32(data.shape.clone(), out)
}

fn reshape(x: &Tensor, shape: &Tensor, allow_zero: bool) -> Result<Tensor, String> {
    let spec = shape.ints("Reshape shape")?;
    let mut dims = Vec::with_capacity(spec.len());
    let mut infer = None;
    for (k, &d) in spec.iter().enumerate() {
        match d {
            -1 if infer.is_none() => {
                infer = Some(k);
                dims.push(1);
            }
            0 if !allow_zero => {
                dims.push(*x.shape.get(k).ok_or_else(|| {
                    format!("Reshape: 0 at axis {k} of a rank-{} input", x.rank())
                })?)
            }
            d if d >= 0 => dims.push(d as usize),
            _ => return Err(format!("Reshape: bad shape {spec:?}")),
        }
    }
    if let Some(k) = infer {
        let known: usize = dims.iter().product();
        if known == 0 || !x.data.len().is_multiple_of(known) {
            return Err(format!("Reshape: cannot infer {spec:?} from {:?}", x.shape));
        }
        dims[k] = x.data.len() / known;
    }
    x.clone().reshaped(dims)
}

fn unsqueeze(x: &Tensor, axes: &[i64]) -> Result<Tensor, String> {
    let rank = x.rank() + axes.len();
    let mut inserted = vec![false; rank];
    for &a in axes {
        let a = normalize_axis(a, rank)?;
        if std::mem::replace(&mut inserted[a], true) {
            return Err(format!("Unsqueeze: axis {a} given twice"));
        }
    }
    let mut dims = x.shape.iter();
    let shape = inserted
        .iter()
        .map(|&new| if new { 1 } else { *dims.next().unwrap_or(&1) })
        .collect();
    x.clone().reshaped(shape)
}

fn squeeze(x: &Tensor, axes: Option<&[i64]>) -> Result<Tensor, String> {
    let remove: Vec<bool> = match axes {
        None => x.shape.iter().map(|&d| d == 1).collect(),
        Some(axes) => {
            let mut r = vec![false; x.rank()];
            for &a in axes {
                let a = normalize_axis(a, x.rank())?;
                if x.shape[a] != 1 {
                    return Err(format!("Squeeze: axis {a} of {:?} is not 1", x.shape));
                }
                r[a] = true;
            }
            r
        }
    };
    let shape = x
        .shape
        .iter()
        .zip(&remove)
        .filter(|(_, &r)| !r)
        .map(|(&d, _)| d)
        .collect();
    x.clone().reshaped(shape)
}

fn concat(parts: &[&Tensor], axis: i64) -> Result<Tensor, String> {
    let first = parts.first().ok_or("Concat of nothing")?;
    let axis = normalize_axis(axis, first.rank())?;
    let mut shape = first.shape.clone();
    shape[axis] = 0;
    for p in parts {
        let same = p.rank() == first.rank()
            && p.shape
                .iter()
                .zip(&first.shape)
                .enumerate()
                .all(|(k, (a, b))| k == axis || a == b);
        if !same || std::mem::discriminant(&p.data) != std::mem::discriminant(&first.data) {
            return Err(format!("Concat of {:?} and {:?}", first.shape, p.shape));
        }
        shape[axis] += p.shape[axis];
    }
    element_count(&shape)?;
    let outer: usize = first.shape[..axis].iter().product();
    let chunk = |p: &Tensor| p.shape[axis..].iter().product::<usize>();
    macro_rules! join {
        ($variant:ident) => {{
            let mut out = Vec::new();
            for o in 0..outer {
                for p in parts {
                    let Data::$variant(v) = &p.data else {
                        unreachable!()
                    };
                    let c = chunk(p);
                    out.extend_from_slice(&v[o * c..(o + 1) * c]);
                }
            }
            Data::$variant(out)
        }};
    }
    let data = match first.data {
        Data::F32(_) => join!(F32),
        Data::I64(_) => join!(I64),
        Data::Bool(_) => join!(Bool),
    };
    Tensor::new(shape, data)
}

fn slice(
    x: &Tensor,
    starts: &Tensor,
    ends: &Tensor,
    axes: Option<&Tensor>,
    steps: Option<&Tensor>,
) -> Result<Tensor, String> {
    let starts = starts.ints("Slice starts")?;
    let ends = ends.ints("Slice ends")?;
    let axes: Vec<i64> = match axes {
        Some(a) => a.ints("Slice axes")?.to_vec(),
        None => (0..starts.len() as i64).collect(),
    };
    let steps: Vec<i64> = match steps {
        Some(s) => s.ints("Slice steps")?.to_vec(),
        None => vec![1; starts.len()],
    };
    if ends.len() != starts.len() || axes.len() != starts.len() || steps.len() != starts.len() {
        return Err("Slice: starts, ends, axes and steps differ in length".into());
    }
    let rank = x.rank();
    // Per axis: first index, step, count.
    let mut window: Vec<(i64, i64, usize)> = x.shape.iter().map(|&d| (0, 1, d)).collect();
    for k in 0..starts.len() {
        let axis = normalize_axis(axes[k], rank)?;
        let dim = x.shape[axis] as i64;
        let step = steps[k];
        if step == 0 {
            return Err("Slice: step 0".into());
        }
        let adjust = |v: i64| if v < 0 { v.saturating_add(dim) } else { v };
        let (start, end) = if step > 0 {
            (
                adjust(starts[k]).clamp(0, dim),
                adjust(ends[k]).clamp(0, dim),
            )
        } else {
            (
                adjust(starts[k]).clamp(0, dim - 1),
                adjust(ends[k]).clamp(-1, dim - 1),
            )
        };
        // In i128: a step near i64's limits must not overflow.
        let (s128, e128, st128) = (start as i128, end as i128, step as i128);
        let count = if step > 0 {
            (e128 - s128 + st128 - 1).max(0) / st128
        } else {
            (s128 - e128 - st128 - 1).max(0) / -st128
        };
        window[axis] = (start, step, count as usize);
    }
    let shape: Vec<usize> = window.iter().map(|w| w.2).collect();
    let count = element_count(&shape)?;
    let st = strides(&x.shape);
    let mut offsets = Vec::with_capacity(count);
    let mut index = vec![0usize; rank];
    for _ in 0..count {
        offsets.push(
            (0..rank)
                .map(|k| (window[k].0 + window[k].1 * index[k] as i64) as usize * st[k])
                .sum(),
        );
        advance(&mut index, &shape);
    }
    Ok(Tensor {
        shape,
        data: gather_flat(&x.data, &offsets),
    })
}

fn transpose(x: &Tensor, perm: Option<&[i64]>) -> Result<Tensor, String> {
    let rank = x.rank();
    let perm: Vec<usize> = match perm {
        Some(p) => p
            .iter()
            .map(|&a| normalize_axis(a, rank))
            .collect::<Result<_, _>>()?,
        None => (0..rank).rev().collect(),
    };
    let mut seen = vec![false; rank];
    if perm.len() != rank || perm.iter().any(|&a| std::mem::replace(&mut seen[a], true)) {
        return Err(format!(
            "Transpose: {perm:?} is not a permutation of {rank} axes"
        ));
    }
    let shape: Vec<usize> = perm.iter().map(|&a| x.shape[a]).collect();
    let st = strides(&x.shape);
    let count = x.data.len();
    let mut offsets = Vec::with_capacity(count);
    let mut index = vec![0usize; rank];
    for _ in 0..count {
        offsets.push((0..rank).map(|k| index[k] * st[perm[k]]).sum());
        advance(&mut index, &shape);
    }
    Ok(Tensor {
        shape,
        data: gather_flat(&x.data, &offsets),
    })
}

fn cast(x: &Tensor, to: i32) -> Result<Tensor, String> {
    let data = match (&x.data, to) {
        (Data::F32(v), data_type::FLOAT) => Data::F32(v.clone()),
        (Data::F32(v), data_type::INT64) => Data::I64(v.iter().map(|&f| f as i64).collect()),
        (Data::F32(v), _) => Data::Bool(v.iter().map(|&f| f != 0.0).collect()),
        (Data::I64(v), data_type::FLOAT) => Data::F32(v.iter().map(|&i| i as f32).collect()),
        (Data::I64(v), data_type::INT64) => Data::I64(v.clone()),
        (Data::I64(v), _) => Data::Bool(v.iter().map(|&i| i != 0).collect()),
        (Data::Bool(v), data_type::FLOAT) => Data::F32(v.iter().map(|&b| b as u8 as f32).collect()),
        (Data::Bool(v), data_type::INT64) => Data::I64(v.iter().map(|&b| b as i64).collect()),
        (Data::Bool(v), _) => Data::Bool(v.clone()),
    };
    Tensor::new(x.shape.clone(), data)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(shape: &[usize], v: &[f32]) -> Tensor {
        Tensor::f32(shape.to_vec(), v.to_vec()).unwrap()
    }

    fn i(shape: &[usize], v: &[i64]) -> Tensor {
        Tensor::i64(shape.to_vec(), v.to_vec()).unwrap()
    }

    fn eval(op: Op, inputs: &[&Tensor]) -> Tensor {
        let args: Vec<Option<&Tensor>> = inputs.iter().map(|&t| Some(t)).collect();
        op.eval(&args).unwrap()
    }

    #[test]
    fn gemm_and_matmul_multiply_as_written_by_hand() {
        let a = f(&[2, 3], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let b = f(&[3, 2], &[1.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        // [[1+3, 2+3], [4+6, 5+6]]
        let expected = f(&[2, 2], &[4.0, 5.0, 10.0, 11.0]);
        assert_eq!(eval(Op::MatMul, &[&a, &b]), expected);
        let gemm = Op::Gemm {
            alpha: 2.0,
            beta: 1.0,
            trans_a: true,
            trans_b: true,
        };
        // Aᵀ is [3, 2], Bᵀ is [2, 3]: 2 · AᵀBᵀ + c (a row broadcast).
        let at_bt = eval(
            gemm,
            &[
                &f(&[3, 2], &[1.0, 4.0, 2.0, 5.0, 3.0, 6.0]),
                &f(&[2, 3], &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0]),
                &f(&[2], &[0.5, -0.5]),
            ],
        );
        assert_eq!(at_bt, f(&[2, 2], &[8.5, 9.5, 20.5, 21.5]));
        // Batched matmul broadcasts the batch axes; a 1-d B is a column.
        let batched = eval(
            Op::MatMul,
            &[
                &f(&[2, 1, 2], &[1.0, 2.0, 3.0, 4.0]),
                &f(&[2], &[1.0, 10.0]),
            ],
        );
        assert_eq!(batched, f(&[2, 1], &[21.0, 43.0]));
    }

    #[test]
    fn gathers_and_scatters_address_the_right_rows() {
        let data = f(&[3, 2], &[0.0, 1.0, 10.0, 11.0, 20.0, 21.0]);
        let rows = eval(Op::Gather { axis: 0 }, &[&data, &i(&[2], &[2, -3])]);
        assert_eq!(rows, f(&[2, 2], &[20.0, 21.0, 0.0, 1.0]));
        let column = eval(Op::Gather { axis: 1 }, &[&data, &i(&[], &[1])]);
        assert_eq!(column, f(&[3], &[1.0, 11.0, 21.0]));
        assert!(Op::Gather { axis: 0 }
            .eval(&[Some(&data), Some(&i(&[1], &[3]))])
            .is_err());
        let max = eval(
            Op::ScatterElements {
                axis: 0,
                reduction: Reduction::Max,
            },
            &[
                &f(&[3], &[-9.0; 3]),
                &i(&[4], &[0, 2, 0, 2]),
                &f(&[4], &[1.0, 5.0, 3.0, 2.0]),
            ],
        );
        assert_eq!(max, f(&[3], &[3.0, -9.0, 5.0]));
        let sum = eval(
            Op::ScatterNd {
                reduction: Reduction::Add,
            },
            &[
                &f(&[2, 2], &[0.0; 4]),
                &i(&[3, 1], &[1, 0, 1]),
                &f(&[3, 2], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
            ],
        );
        assert_eq!(sum, f(&[2, 2], &[3.0, 4.0, 6.0, 8.0]));
    }

    #[test]
    fn shape_operators_follow_the_specification() {
        let x = f(&[2, 3], &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        let shape = eval(
            Op::Shape {
                start: -1,
                end: None,
            },
            &[&x],
        );
        assert_eq!(shape, i(&[1], &[3]));
        let r = eval(Op::Reshape { allow_zero: false }, &[&x, &i(&[2], &[0, -1])]);
        assert_eq!(r.shape, vec![2, 3]);
        let u = eval(Op::Unsqueeze { axes: None }, &[&x, &i(&[2], &[0, -1])]);
        assert_eq!(u.shape, vec![1, 2, 3, 1]);
        assert_eq!(eval(Op::Squeeze { axes: None }, &[&u]).shape, vec![2, 3]);
        let t = eval(Op::Transpose { perm: None }, &[&x]);
        assert_eq!(t, f(&[3, 2], &[0.0, 3.0, 1.0, 4.0, 2.0, 5.0]));
        // Every second column, backwards: starts −1, ends −4 (clamped), step −2.
        let s = eval(
            Op::Slice,
            &[
                &x,
                &i(&[1], &[-1]),
                &i(&[1], &[-4]),
                &i(&[1], &[1]),
                &i(&[1], &[-2]),
            ],
        );
        assert_eq!(s, f(&[2, 2], &[2.0, 0.0, 5.0, 3.0]));
        let c = eval(Op::Concat { axis: 1 }, &[&x, &f(&[2, 1], &[9.0, 8.0])]);
        assert_eq!(c, f(&[2, 4], &[0.0, 1.0, 2.0, 9.0, 3.0, 4.0, 5.0, 8.0]));
        let e = eval(Op::Expand, &[&f(&[2, 1], &[1.0, 2.0]), &i(&[2], &[1, 3])]);
        assert_eq!(e, f(&[2, 3], &[1.0, 1.0, 1.0, 2.0, 2.0, 2.0]));
        assert!(Op::Expand
            .eval(&[Some(&x), Some(&i(&[2], &[1 << 40, 3]))])
            .is_err());
    }

    #[test]
    fn softmax_reductions_and_elementwise_operators_match_hand_values() {
        let x = f(&[2, 2], &[0.0, 0.0, 1.0, 3.0]);
        let s = eval(
            Op::Softmax {
                axis: 1,
                flatten: false,
            },
            &[&x],
        );
        let e2 = 2.0f32.exp();
        let expected = [0.5, 0.5, 1.0 / (1.0 + e2), e2 / (1.0 + e2)];
        assert!(s
            .floats("")
            .unwrap()
            .iter()
            .zip(expected)
            .all(|(a, b)| (a - b).abs() < 1e-6));
        let sum = eval(
            Op::ReduceSum {
                axes: None,
                keepdims: false,
                noop_with_empty_axes: false,
            },
            &[&x, &i(&[1], &[0])],
        );
        assert_eq!(sum, f(&[2], &[1.0, 3.0]));
        let mask = eval(Op::Compare(Compare::Less), &[&x, &f(&[], &[0.5])]);
        assert_eq!(mask.data, Data::Bool(vec![true, true, false, false]));
        let w = eval(Op::Where, &[&mask, &f(&[], &[-1.0]), &x]);
        assert_eq!(w, f(&[2, 2], &[-1.0, -1.0, 1.0, 3.0]));
        let leaky = eval(Op::Unary(Unary::LeakyRelu(0.1)), &[&f(&[2], &[-2.0, 2.0])]);
        assert_eq!(leaky, f(&[2], &[-0.2, 2.0]));
        let bn = eval(
            Op::BatchNorm { epsilon: 0.0 },
            &[
                &x,
                &f(&[2], &[1.0, 2.0]),
                &f(&[2], &[0.0, 1.0]),
                &f(&[2], &[1.0, 1.0]),
                &f(&[2], &[4.0, 1.0]),
            ],
        );
        // Channel 0: (x − 1) / 2; channel 1: (x − 1) · 2 + 1.
        assert_eq!(bn, f(&[2, 2], &[-0.5, -1.0, 0.0, 5.0]));
        assert!(Op::Binary(Binary::Div)
            .eval(&[Some(&i(&[1], &[1])), Some(&i(&[1], &[0]))])
            .is_err());
        assert_eq!(
            eval(
                Op::Cast {
                    to: data_type::INT64
                },
                &[&f(&[2], &[1.7, -2.2])]
            ),
            i(&[2], &[1, -2])
        );
    }
}
