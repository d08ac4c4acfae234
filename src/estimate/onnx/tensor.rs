//! Tensors of the ONNX runtime: a shape and row-major values of one element type, with numpy's
//! broadcasting.

use super::proto::{data_type, TensorProto};

/// Most elements any tensor may hold (512 MiB of f32): a model asking for more is refused.
pub const MAX_ELEMENTS: usize = 1 << 27;

/// Row-major values of one element type.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    /// 32-bit floats (also what DOUBLE tensors become).
    F32(Vec<f32>),
    /// 64-bit integers (also what INT32 tensors become).
    I64(Vec<i64>),
    /// Booleans.
    Bool(Vec<bool>),
}

/// A shape and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct Tensor {
    /// Dimensions.
    pub shape: Vec<usize>,
    /// Values, row-major.
    pub data: Data,
}

impl Data {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Data::F32(v) => v.len(),
            Data::I64(v) => v.len(),
            Data::Bool(v) => v.len(),
        }
    }

    /// The element type's ONNX name.
    pub fn type_name(&self) -> &'static str {
        match self {
            Data::F32(_) => "float",
            Data::I64(_) => "int64",
            Data::Bool(_) => "bool",
        }
    }
}

/// Product of `shape`, refused above [`MAX_ELEMENTS`].
pub fn element_count(shape: &[usize]) -> Result<usize, String> {
    shape
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .filter(|&n| n <= MAX_ELEMENTS)
        .ok_or_else(|| format!("shape {shape:?} has more than {MAX_ELEMENTS} elements"))
}

impl Tensor {
    /// A tensor, checking that `data` has as many values as `shape` asks.
    pub fn new(shape: Vec<usize>, data: Data) -> Result<Self, String> {
        let n = element_count(&shape)?;
        if n != data.len() {
            return Err(format!(
                "shape {shape:?} needs {n} values, {} given",
                data.len()
            ));
        }
        Ok(Self { shape, data })
    }

    /// A float tensor.
    pub fn f32(shape: Vec<usize>, values: Vec<f32>) -> Result<Self, String> {
        Self::new(shape, Data::F32(values))
    }

    /// An int64 tensor.
    pub fn i64(shape: Vec<usize>, values: Vec<i64>) -> Result<Self, String> {
        Self::new(shape, Data::I64(values))
    }

    /// The float values, or an error naming `what`.
    pub fn floats(&self, what: &str) -> Result<&[f32], String> {
        match &self.data {
            Data::F32(v) => Ok(v),
            other => Err(format!("{what} must be float, is {}", other.type_name())),
        }
    }

    /// The int64 values, or an error naming `what`.
    pub fn ints(&self, what: &str) -> Result<&[i64], String> {
        match &self.data {
            Data::I64(v) => Ok(v),
            other => Err(format!("{what} must be int64, is {}", other.type_name())),
        }
    }

    /// Rank.
    pub fn rank(&self) -> usize {
        self.shape.len()
    }

    /// The tensor with another shape of the same element count.
    pub fn reshaped(mut self, shape: Vec<usize>) -> Result<Self, String> {
        if element_count(&shape)? != self.data.len() {
            return Err(format!("cannot reshape {:?} to {shape:?}", self.shape));
        }
        self.shape = shape;
        Ok(self)
    }

    /// Decodes an initializer or constant attribute.
    pub fn from_proto(t: &TensorProto) -> Result<Self, String> {
        if t.data_location == 1 {
            return Err(format!(
                "tensor \"{}\" is stored in an external file",
                t.name
            ));
        }
        let shape = t
            .dims
            .iter()
            .map(|&d| {
                usize::try_from(d).map_err(|_| format!("tensor \"{}\": dimension {d}", t.name))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let n = element_count(&shape)?;
        let raw = &t.raw_data;
        let from_raw = |width: usize| -> Result<Vec<&[u8]>, String> {
            if raw.len() != n * width {
                return Err(format!(
                    "tensor \"{}\": {} raw bytes for {n} values of {width} bytes",
                    t.name,
                    raw.len()
                ));
            }
            Ok(raw.chunks_exact(width).collect())
        };
        let data = match t.data_type {
            data_type::FLOAT if !raw.is_empty() || n == 0 => Data::F32(
                from_raw(4)?
                    .iter()
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                    .collect(),
            ),
            data_type::FLOAT => Data::F32(t.float_data.clone()),
            data_type::DOUBLE if !raw.is_empty() || n == 0 => Data::F32(
                from_raw(8)?
                    .iter()
                    .map(|b| {
                        let mut a = [0u8; 8];
                        a.copy_from_slice(b);
                        f64::from_le_bytes(a) as f32
                    })
                    .collect(),
            ),
            data_type::DOUBLE => Data::F32(t.double_data.iter().map(|&v| v as f32).collect()),
            data_type::INT64 if !raw.is_empty() || n == 0 => Data::I64(
                from_raw(8)?
                    .iter()
                    .map(|b| {
                        let mut a = [0u8; 8];
                        a.copy_from_slice(b);
                        i64::from_le_bytes(a)
                    })
                    .collect(),
            ),
            data_type::INT64 => Data::I64(t.int64_data.clone()),
            data_type::INT32 if !raw.is_empty() || n == 0 => Data::I64(
                from_raw(4)?
                    .iter()
                    .map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as i64)
                    .collect(),
            ),
            data_type::INT32 => Data::I64(t.int32_data.iter().map(|&v| v as i64).collect()),
            data_type::BOOL if !raw.is_empty() || n == 0 => {
                Data::Bool(from_raw(1)?.iter().map(|b| b[0] != 0).collect())
            }
            data_type::BOOL => Data::Bool(t.int32_data.iter().map(|&v| v != 0).collect()),
            other => {
                return Err(format!(
                    "tensor \"{}\": element type {other} is not supported (float, double, int32, int64, bool are)",
                    t.name
                ))
            }
        };
        Tensor::new(shape, data).map_err(|e| format!("tensor \"{}\": {e}", t.name))
    }
}

/// The shape both `a` and `b` broadcast to (numpy's rule), or an error.
pub fn broadcast_shape(a: &[usize], b: &[usize]) -> Result<Vec<usize>, String> {
    let rank = a.len().max(b.len());
    let dim = |s: &[usize], k: usize| {
        if k + s.len() < rank {
            1
        } else {
            s[k + s.len() - rank]
        }
    };
    (0..rank)
        .map(|k| match (dim(a, k), dim(b, k)) {
            (x, y) if x == y => Ok(x),
            (1, y) => Ok(y),
            (x, 1) => Ok(x),
            _ => Err(format!("shapes {a:?} and {b:?} do not broadcast")),
        })
        .collect()
}

/// For every element of `out` (row-major), the flat position of the element of a tensor of
/// shape `shape` that broadcasts to it; `shape` must broadcast to `out`.
pub fn broadcast_offsets(shape: &[usize], out: &[usize]) -> Vec<usize> {
    let rank = out.len();
    let pad = rank - shape.len();
    let mut strides = vec![0usize; rank];
    let mut stride = 1;
    for k in (0..shape.len()).rev() {
        strides[k + pad] = if shape[k] == 1 { 0 } else { stride };
        stride *= shape[k];
    }
    let count: usize = out.iter().product();
    let mut offsets = Vec::with_capacity(count);
    if count == 0 {
        return offsets;
    }
    // The innermost axis as a run, the outer ones by an odometer.
    let inner = out.last().copied().unwrap_or(1);
    let inner_stride = strides.last().copied().unwrap_or(0);
    let mut index = vec![0usize; rank.saturating_sub(1)];
    let mut base = 0usize;
    loop {
        offsets.extend((0..inner).map(|i| base + i * inner_stride));
        let mut k = index.len();
        loop {
            if k == 0 {
                return offsets;
            }
            k -= 1;
            index[k] += 1;
            base += strides[k];
            if index[k] < out[k] {
                break;
            }
            base -= strides[k] * out[k];
            index[k] = 0;
        }
    }
}

/// `a` and `b` broadcast together and combined by `f`: the output shape and values.
pub fn zip_broadcast<T: Copy, U>(
    (a, sa): (&[T], &[usize]),
    (b, sb): (&[T], &[usize]),
    f: impl Fn(T, T) -> U,
) -> Result<(Vec<usize>, Vec<U>), String> {
    if sa == sb {
        return Ok((
            sa.to_vec(),
            a.iter().zip(b).map(|(&x, &y)| f(x, y)).collect(),
        ));
    }
    let out = broadcast_shape(sa, sb)?;
    element_count(&out)?;
    let values = if b.len() == 1 {
        let y = b[0];
        broadcast_offsets(sa, &out)
            .into_iter()
            .map(|i| f(a[i], y))
            .collect()
    } else {
        broadcast_offsets(sa, &out)
            .into_iter()
            .zip(broadcast_offsets(sb, &out))
            .map(|(i, j)| f(a[i], b[j]))
            .collect()
    };
    Ok((out, values))
}

/// Row-major strides of `shape`.
pub fn strides(shape: &[usize]) -> Vec<usize> {
    let mut s = vec![1usize; shape.len()];
    for k in (0..shape.len().saturating_sub(1)).rev() {
        s[k] = s[k + 1] * shape[k + 1];
    }
    s
}

/// `axis` (negative counts from the end) as an index below `rank`.
pub fn normalize_axis(axis: i64, rank: usize) -> Result<usize, String> {
    let r = rank as i64;
    let a = if axis < 0 { axis + r } else { axis };
    if (0..r).contains(&a) {
        Ok(a as usize)
    } else {
        Err(format!("axis {axis} is out of range for rank {rank}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn broadcasting_follows_numpy() {
        assert_eq!(broadcast_shape(&[4, 1, 3], &[5, 1]).unwrap(), vec![4, 5, 3]);
        assert!(broadcast_shape(&[2, 3], &[4]).is_err());
        // [2, 1] against [2, 3]: each row's single value repeated.
        assert_eq!(broadcast_offsets(&[2, 1], &[2, 3]), vec![0, 0, 0, 1, 1, 1]);
        // [3] against [2, 3]: the row repeated.
        assert_eq!(broadcast_offsets(&[3], &[2, 3]), vec![0, 1, 2, 0, 1, 2]);
        assert_eq!(broadcast_offsets(&[], &[2, 2]), vec![0, 0, 0, 0]);
        let (shape, v) = zip_broadcast(
            (&[1.0f32, 2.0][..], &[2, 1][..]),
            (&[10.0, 20.0, 30.0][..], &[3][..]),
            |x, y| x + y,
        )
        .unwrap();
        assert_eq!(shape, vec![2, 3]);
        assert_eq!(v, vec![11.0, 21.0, 31.0, 12.0, 22.0, 32.0]);
    }

    #[test]
    fn a_brute_force_index_agrees_with_the_offsets() {
        // Every combination of broadcast axes of a rank-3 output, against coordinates.
        let out = [3usize, 2, 4];
        for mask in 0..8u32 {
            let shape: Vec<usize> = (0..3)
                .map(|k| if mask & (1 << k) != 0 { 1 } else { out[k] })
                .collect();
            let st = strides(&shape);
            let mut expected = Vec::new();
            for i in 0..3 {
                for j in 0..2 {
                    for k in 0..4 {
                        let c = [i, j, k];
                        expected.push(
                            (0..3)
                                .map(|a| if shape[a] == 1 { 0 } else { c[a] * st[a] })
                                .sum::<usize>(),
                        );
                    }
                }
            }
            assert_eq!(broadcast_offsets(&shape, &out), expected, "{shape:?}");
        }
    }

    #[test]
    fn oversized_and_mismatched_tensors_are_errors() {
        assert!(Tensor::f32(vec![2, 3], vec![0.0; 5]).is_err());
        assert!(element_count(&[1 << 20, 1 << 20]).is_err());
        assert!(element_count(&[usize::MAX, 2]).is_err());
        assert_eq!(normalize_axis(-1, 3), Ok(2));
        assert!(normalize_axis(3, 3).is_err());
    }
}
