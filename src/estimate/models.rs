//! The committed models, embedded so the page and the npm package work offline
//! (`models/*.onnx`, see their model cards in `models/README.md`).

use super::learned::ModelKind;
use crate::env::EnvKind;

// Statics, so each file is in the binary once: a byte-string constant used in an inlined
// function can be copied into every codegen unit that inlines it (the wasm module held every
// model twice in some builds).
static JINTERSECTION_GNN: &[u8] = include_bytes!("../../models/jintersection-gnn.onnx");
static JINTERSECTION_LOCAL: &[u8] = include_bytes!("../../models/jintersection-local.onnx");
static HALLWAY_GNN: &[u8] = include_bytes!("../../models/hallway-gnn.onnx");
static HALLWAY_LOCAL: &[u8] = include_bytes!("../../models/hallway-local.onnx");
static UNIVERSITY_GNN: &[u8] = include_bytes!("../../models/university-gnn.onnx");
static UNIVERSITY_LOCAL: &[u8] = include_bytes!("../../models/university-local.onnx");
static RANDOM_GNN: &[u8] = include_bytes!("../../models/random-gnn.onnx");

/// The optimistic margin of `env`'s learned planner of `kind`
/// ([`crate::plan::lsp::LspPlanner::with_optimistic_margin`]), chosen by planning cost on
/// validation seeds (docs/results.md, 2026-12-21; for the university Local, retrained, and
/// random maps, 2026-12-24); 0 without an environment. The wider the margin, the nearer the
/// planner keeps to Optimistic's way: wide where the estimates beat Optimistic by little (the
/// hallway's Local), widest where they do not beat it at all (random maps: the planner keeps to
/// Optimistic's way unless an order promises to cost a third of it, a quarter with the GNN).
pub fn optimistic_margin(env: Option<EnvKind>, kind: ModelKind) -> f64 {
    match (env, kind) {
        (Some(EnvKind::Random), ModelKind::Gnn) => 3.0,
        (Some(EnvKind::Random), ModelKind::Local) => 2.0,
        (Some(EnvKind::ParallelHallway), ModelKind::Local) => 0.5,
        (Some(EnvKind::ParallelHallway), ModelKind::Gnn) => 0.15,
        _ => 0.0,
    }
}

/// The embedded model of `kind` trained for `env`.
pub fn embedded(env: EnvKind, kind: ModelKind) -> Option<&'static [u8]> {
    Some(match (env, kind) {
        (EnvKind::JIntersection, ModelKind::Gnn) => JINTERSECTION_GNN,
        (EnvKind::JIntersection, ModelKind::Local) => JINTERSECTION_LOCAL,
        (EnvKind::ParallelHallway, ModelKind::Gnn) => HALLWAY_GNN,
        (EnvKind::ParallelHallway, ModelKind::Local) => HALLWAY_LOCAL,
        (EnvKind::University, ModelKind::Gnn) => UNIVERSITY_GNN,
        // Random maps: a GNN trained on them; the university Local, which planned cheaper there
        // than a Local trained on them (validation seeds, docs/results.md).
        (EnvKind::Random, ModelKind::Gnn) => RANDOM_GNN,
        (EnvKind::University | EnvKind::Random, ModelKind::Local) => UNIVERSITY_LOCAL,
    })
}
