//! Subgoal property estimates (`ps`, `rs`, `re` of paper Eq. 2) and the runtime that evaluates
//! learned models: ONNX files run by tract, natively and in wasm.

pub mod onnx;

use serde::{Deserialize, Serialize};

/// The learned properties of one subgoal (paper §IV).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubgoalProperties {
    /// Probability that the goal is reached by exploring beyond this subgoal.
    pub ps: f32,
    /// Expected cost beyond the subgoal when it succeeds, cells.
    pub rs: f32,
    /// Expected cost of exploring beyond it and turning back when it fails, cells.
    pub re: f32,
}
