//! lsp-gnn: navigation under uncertainty with Learning over Subgoals and graph neural networks
//! (the paper in `paper/lsp-gnn-paper.tex`), one core for native code and WebAssembly.
//!
//! Stages, each depending only on those above it: [`grid`] → [`env`](mod@env) → [`sim`] → [`plan`] →
//! [`trial`] → [`eval`]; [`estimate`] holds the learned-model runtime; [`render`] draws trials.
#![warn(missing_docs)]

pub mod calibration;
pub mod dataset;
pub mod env;
pub mod estimate;
pub mod eval;
pub mod frontier;
pub mod graph;
pub mod grid;
pub mod plan;
pub mod render;
pub mod sim;
pub mod timing;
pub mod trace;
pub mod trial;

#[cfg(target_arch = "wasm32")]
pub mod wasm;
