//! Step 4's pruning (module documentation of [`super`]): structural dead ends next to subgoals
//! removed, and pass-through nodes there collapsed into one edge.

use super::building::Builder;
use super::{Node, NodeKind, PRUNE_RADIUS};

impl Builder<'_> {
    /// Step 4's pruning: dead-end stubs and pass-through nodes right next to subgoals.
    #[allow(clippy::needless_range_loop)] // `i` names a node in `nodes`, `edges` and `removed`
    pub(super) fn prune(&mut self) {
        let near_subgoal = |nodes: &[Node], i: usize| {
            nodes.iter().any(|n| {
                n.kind == NodeKind::Subgoal
                    && n.position.distance(nodes[i].position) <= PRUNE_RADIUS
            })
        };
        let mut removed = vec![false; self.nodes.len()];
        loop {
            let mut changed = false;
            for i in 0..self.nodes.len() {
                if removed[i]
                    || self.nodes[i].kind != NodeKind::Structural
                    || !near_subgoal(&self.nodes, i)
                {
                    continue;
                }
                let incident: Vec<usize> = (0..self.edges.len())
                    .filter(|&e| self.edges[e].a == i || self.edges[e].b == i)
                    .collect();
                if incident.len() == 1 {
                    let other = if self.edges[incident[0]].a == i {
                        self.edges[incident[0]].b
                    } else {
                        self.edges[incident[0]].a
                    };
                    if self.nodes[other].kind == NodeKind::Subgoal {
                        continue; // the subgoal's own link
                    }
                    self.edges.remove(incident[0]);
                    removed[i] = true;
                    changed = true;
                } else if incident.len() == 2 {
                    let (e0, e1) = (self.edges[incident[0]], self.edges[incident[1]]);
                    let o0 = if e0.a == i { e0.b } else { e0.a };
                    let o1 = if e1.a == i { e1.b } else { e1.a };
                    if o0 == o1 {
                        continue;
                    }
                    self.edges.remove(incident[1]);
                    self.edges.remove(incident[0]);
                    self.add_edge(o0, o1, e0.length + e1.length);
                    removed[i] = true;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        // Drop removed nodes, renumbering edges.
        let mut new_index = vec![usize::MAX; self.nodes.len()];
        let mut kept = Vec::new();
        for (i, node) in self.nodes.drain(..).enumerate() {
            if !removed[i] {
                new_index[i] = kept.len();
                kept.push(node);
            }
        }
        self.nodes = kept;
        for e in &mut self.edges {
            e.a = new_index[e.a];
            e.b = new_index[e.b];
        }
    }
}
