//! The committed models, embedded so the page and the npm package work offline
//! (`models/*.onnx`, see their model cards in `models/README.md`).

use super::learned::ModelKind;
use crate::env::EnvKind;

/// The embedded model of `kind` trained for `env`, if there is one.
pub fn embedded(env: EnvKind, kind: ModelKind) -> Option<&'static [u8]> {
    match (env, kind) {
        (EnvKind::JIntersection, ModelKind::Gnn) => Some(include_bytes!("../../models/jintersection-gnn.onnx")),
        (EnvKind::JIntersection, ModelKind::Local) => Some(include_bytes!("../../models/jintersection-local.onnx")),
        _ => None,
    }
}
