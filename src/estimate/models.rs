//! The committed models, embedded so the page and the npm package work offline
//! (`models/*.onnx`, see their model cards in `models/README.md`).

use super::learned::ModelKind;
use crate::env::EnvKind;

/// The embedded model of `kind` trained for `env`.
pub fn embedded(env: EnvKind, kind: ModelKind) -> Option<&'static [u8]> {
    Some(match (env, kind) {
        (EnvKind::JIntersection, ModelKind::Gnn) => {
            include_bytes!("../../models/jintersection-gnn.onnx")
        }
        (EnvKind::JIntersection, ModelKind::Local) => {
            include_bytes!("../../models/jintersection-local.onnx")
        }
        (EnvKind::ParallelHallway, ModelKind::Gnn) => {
            include_bytes!("../../models/hallway-gnn.onnx")
        }
        (EnvKind::ParallelHallway, ModelKind::Local) => {
            include_bytes!("../../models/hallway-local.onnx")
        }
        // Random maps have rooms and hallways, as the university floors do (the hallway models
        // read paint); chosen by cost on validation seeds 70000..70200 (docs/results.md).
        (EnvKind::University | EnvKind::Random, ModelKind::Gnn) => {
            include_bytes!("../../models/university-gnn.onnx")
        }
        (EnvKind::University | EnvKind::Random, ModelKind::Local) => {
            include_bytes!("../../models/university-local.onnx")
        }
    })
}
