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

/// The embedded model of `kind` trained for `env`.
pub fn embedded(env: EnvKind, kind: ModelKind) -> Option<&'static [u8]> {
    Some(match (env, kind) {
        (EnvKind::JIntersection, ModelKind::Gnn) => JINTERSECTION_GNN,
        (EnvKind::JIntersection, ModelKind::Local) => JINTERSECTION_LOCAL,
        (EnvKind::ParallelHallway, ModelKind::Gnn) => HALLWAY_GNN,
        (EnvKind::ParallelHallway, ModelKind::Local) => HALLWAY_LOCAL,
        // Random maps have rooms and hallways, as the university floors do (the hallway models
        // read paint); chosen by cost on validation seeds 70000..70200 (docs/results.md).
        (EnvKind::University | EnvKind::Random, ModelKind::Gnn) => UNIVERSITY_GNN,
        (EnvKind::University | EnvKind::Random, ModelKind::Local) => UNIVERSITY_LOCAL,
    })
}
