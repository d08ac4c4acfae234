//! The network's inputs (module documentation of [`super`]): node features, LSP-Local's
//! features, and the one-hot semantic class.

use super::{Graph, NodeKind, DEGREE_SCALE, EDGE_SCALE};
use crate::env::SemanticClass;

impl Graph {
    /// The 6 input features of every node (module documentation).
    pub fn node_features(&self) -> Vec<[f32; 6]> {
        let degree = self.degrees();
        self.nodes
            .iter()
            .zip(degree)
            .map(|(n, d)| {
                let [red_or_room, blue, other] = class_one_hot(n.class);
                let flag = |k| if n.kind == k { 1.0 } else { 0.0 };
                [
                    red_or_room,
                    blue,
                    other,
                    d as f32 / DEGREE_SCALE,
                    flag(NodeKind::Subgoal),
                    flag(NodeKind::Goal),
                ]
            })
            .collect()
    }

    /// LSP-Local's inputs: the node features plus the distance to the goal / [`EDGE_SCALE`].
    pub fn local_features(&self) -> Vec<[f32; 7]> {
        self.node_features()
            .into_iter()
            .zip(&self.nodes)
            .map(|(f, n)| {
                [
                    f[0],
                    f[1],
                    f[2],
                    f[3],
                    f[4],
                    f[5],
                    n.goal_distance / EDGE_SCALE,
                ]
            })
            .collect()
    }
}

/// `[red or room, blue, other]` of a class. No environment has both paint and rooms, so the
/// first channel carries red where cells are painted and room on university floors (where
/// hallways are `other`): the paper's semantic feature, in the same 6 inputs for every model.
/// Doors (labelled floors only) are `other` too: floors with derived labels have no doors, and
/// a model must read both alike.
pub fn class_one_hot(class: Option<SemanticClass>) -> [f32; 3] {
    match class {
        Some(SemanticClass::Red | SemanticClass::Room) => [1.0, 0.0, 0.0],
        Some(SemanticClass::Blue) => [0.0, 1.0, 0.0],
        _ => [0.0, 0.0, 1.0],
    }
}
