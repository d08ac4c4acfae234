//! The network's inputs (module documentation of [`super`]): node features, LSP-Local's
//! features, and the one-hot semantic class.

use super::{Graph, NodeKind, DEGREE_SCALE, EDGE_SCALE};
use crate::env::SemanticClass;
use glam::Vec2;

/// Which node features a GNN takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeFeatures {
    /// The paper's 6 (module documentation of [`super`]).
    Paper,
    /// The paper's 6 and 3 about the goal ([`Graph::goal_features`]).
    Goal,
}

impl NodeFeatures {
    /// How many features a node has.
    pub fn count(self) -> usize {
        match self {
            Self::Paper => 6,
            Self::Goal => 9,
        }
    }
}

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

    /// The GNN's node features in `form`, row-major `[N][form.count()]`: the paper's 6, or those
    /// and [`Self::goal_features`].
    pub fn gnn_features(&self, form: NodeFeatures) -> Vec<f32> {
        let paper = self.node_features();
        match form {
            NodeFeatures::Paper => paper.into_iter().flatten().collect(),
            NodeFeatures::Goal => paper
                .iter()
                .zip(self.goal_features())
                .flat_map(|(p, g)| p.iter().chain(&g).copied().collect::<Vec<_>>())
                .collect(),
        }
    }

    /// Per node, what it has to do with the goal: its distance to the goal (as LSP-Local's
    /// last input), its excess over the least of the subgoals' (of every node's when there is
    /// no subgoal) and the straight-line distance to the goal node, each / [`EDGE_SCALE`]
    /// (`training/load_data.py` computes the same from the data).
    pub fn goal_features(&self) -> Vec<[f32; 3]> {
        let distance: Vec<f32> = self
            .nodes
            .iter()
            .map(|n| n.goal_distance / EDGE_SCALE)
            .collect();
        let least = |subgoals_only: bool| {
            self.nodes
                .iter()
                .zip(&distance)
                .filter(|(n, _)| !subgoals_only || n.kind == NodeKind::Subgoal)
                .map(|(_, &d)| d)
                .reduce(f32::min)
        };
        let nearest = least(true).or_else(|| least(false)).unwrap_or(0.0);
        let goal = self
            .nodes
            .iter()
            .rfind(|n| n.kind == NodeKind::Goal)
            .map_or(Vec2::ZERO, |n| n.position);
        self.nodes
            .iter()
            .zip(distance)
            .map(|(n, d)| [d, d - nearest, n.position.distance(goal) / EDGE_SCALE])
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
