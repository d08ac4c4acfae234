//! The skeleton graph of a partial map (paper §V-A, Fig. 5): the few-node topological graph the
//! GNN reads. Structural nodes sit at junctions and dead ends of the skeleton of observed space,
//! one node per subgoal joins its nearest structural node, and one goal node joins every node.
//!
//! Construction:
//! 1. Free for the skeleton: known free and unknown cells; known walls and every frontier cell
//!    are obstacles, except one opening cell per subgoal (its representative cell), so each
//!    subgoal leaves a single branch into unknown space.
//! 2. Zhang–Suen thinning ([`skeleton::thin`]), in the bounding box of known space plus a margin.
//! 3. Skeleton pixels outside observed free space are dropped. Nodes: end points (one skeleton
//!    neighbour) and junctions (three or more; adjacent junction pixels are one node); loops with
//!    no node get one, and an edge that would return to its own node gets a middle node. Edges
//!    follow skeleton branches; their length is measured along the branch (geodesic), in cells.
//! 4. A node per subgoal, joined to its nearest structural node (straight-line length); a
//!    structural node within 1.5 cells of the subgoal becomes the subgoal node. Structural dead
//!    ends within [`PRUNE_RADIUS`] cells of a subgoal are removed, and structural nodes left with
//!    two neighbours there are collapsed into one edge.
//! 5. The goal node, joined to every other node by an edge whose length is the node's distance to
//!    the goal through known-free and unknown space (walls not inflated).
//!
//! Features (see [`Graph::node_features`]): `[red/room, blue, other, degree / 4, is_subgoal,
//! is_goal]`, the class read from the *partial* map (as observed): red or blue paint in the
//! generated environments, room (first channel) or hallway (`other`) on university floors;
//! degree counts graph neighbours other than the goal node. Edge feature: length / [`EDGE_SCALE`]. LSP-Local's inputs add the distance to the
//! goal / [`EDGE_SCALE`].

pub mod skeleton;

use crate::env::{Cell, SemanticClass};
use crate::frontier::{frontier_cells, Subgoal};
use crate::grid::distance::{to_cells, DistanceMapper, MOVES, UNREACHABLE};
use crate::grid::incremental::IncrementalField;
use crate::grid::Grid;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// Edge lengths and goal distances are divided by this (cells) for the network.
pub const EDGE_SCALE: f32 = 100.0;
/// Degrees are divided by this for the network.
pub const DEGREE_SCALE: f32 = 4.0;
/// Structural dead ends this close (cells) to a subgoal are pruned.
pub const PRUNE_RADIUS: f32 = 10.0;
/// Unknown space kept around known space for thinning, cells.
const MARGIN: i64 = 12;

/// What a node stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NodeKind {
    /// A junction or dead end of the skeleton.
    Structural,
    /// A frontier subgoal.
    Subgoal,
    /// The global goal node.
    Goal,
}

/// A graph node.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// Position, cell units.
    pub position: Vec2,
    /// What it stands for.
    pub kind: NodeKind,
    /// The observed class at the node (for subgoals: of the known cell beside it).
    pub class: Option<SemanticClass>,
    /// The subgoal's id, for subgoal nodes.
    pub subgoal_id: Option<u32>,
    /// Distance to the goal through known-free and unknown space, cells.
    pub goal_distance: f32,
}

/// An undirected edge.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// One end (node index).
    pub a: usize,
    /// The other end.
    pub b: usize,
    /// Length, cells.
    pub length: f32,
}

/// The graph of one observation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Graph {
    /// Nodes; the goal node is last.
    pub nodes: Vec<Node>,
    /// Undirected edges, goal edges included.
    pub edges: Vec<Edge>,
}

impl Graph {
    /// Index of the goal node.
    pub fn goal_node(&self) -> usize {
        self.nodes.len() - 1
    }

    /// Number of neighbours of each node, not counting the goal node.
    pub fn degrees(&self) -> Vec<usize> {
        let goal = self.goal_node();
        let mut degree = vec![0; self.nodes.len()];
        for e in &self.edges {
            if e.a != goal && e.b != goal {
                degree[e.a] += 1;
                degree[e.b] += 1;
            }
        }
        degree
    }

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

    /// Edges in both directions as `(sources, targets, feature)` (the PyG `edge_index`,
    /// `edge_attr` layout).
    pub fn directed_edges(&self) -> (Vec<usize>, Vec<usize>, Vec<f32>) {
        let (mut s, mut t, mut f) = (Vec::new(), Vec::new(), Vec::new());
        for e in &self.edges {
            for (a, b) in [(e.a, e.b), (e.b, e.a)] {
                s.push(a);
                t.push(b);
                f.push(e.length / EDGE_SCALE);
            }
        }
        (s, t, f)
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

/// Builds the graph of `partial` with its `subgoals` and the goal (module documentation).
pub fn build(partial: &Grid<Cell>, subgoals: &[Subgoal], goal: Vec2) -> Graph {
    build_with_frontier(partial, subgoals, goal, &frontier_cells(partial))
}

/// [`build`] with the frontier cells of `partial` (any order) given, as LSP keeps them.
pub fn build_with_frontier(
    partial: &Grid<Cell>,
    subgoals: &[Subgoal],
    goal: Vec2,
    frontier: &[usize],
) -> Graph {
    // Goal distances searched only until every node is settled (exact there, as a full field).
    build_from_parts(partial, subgoals, goal, frontier, |goal_cell, targets| {
        let mut mapper = DistanceMapper::new();
        let field = mapper.distance_field_until(
            partial.width(),
            partial.height(),
            |i| partial[i] != Cell::Wall,
            &[goal_cell],
            targets,
        );
        targets.iter().map(|&t| field[t]).collect()
    })
}

/// [`build_with_frontier`] for a robot's successive maps: `goal_field` keeps the goal-distance
/// field between calls and only repairs it where new walls cut paths. Same graph.
pub fn build_reusing(
    partial: &Grid<Cell>,
    subgoals: &[Subgoal],
    goal: Vec2,
    frontier: &[usize],
    goal_field: &mut IncrementalField,
) -> Graph {
    build_from_parts(partial, subgoals, goal, frontier, |goal_cell, targets| {
        let field = goal_field.field(
            partial.width(),
            partial.height(),
            |i| partial[i] != Cell::Wall,
            goal_cell,
        );
        targets.iter().map(|&t| field[t]).collect()
    })
}

/// The graph, with `goal_distances(goal cell, node cells)` giving the exact distance from the
/// goal to each node cell through everything not known to be a wall.
fn build_from_parts(
    partial: &Grid<Cell>,
    subgoals: &[Subgoal],
    goal: Vec2,
    frontier: &[usize],
    goal_distances: impl FnOnce(usize, &[usize]) -> Vec<u32>,
) -> Graph {
    let w = partial.width();
    let skeleton = skeleton_of(partial, subgoals, frontier);
    let mut builder = Builder {
        partial,
        w,
        nodes: Vec::new(),
        edges: Vec::new(),
    };
    builder.structural(&skeleton);
    builder.attach_subgoals(subgoals);
    builder.prune();
    let mut graph = builder.finish();
    let goal_cell = partial.index_of_point(goal);
    let node_cells: Vec<Option<usize>> = graph
        .nodes
        .iter()
        .map(|n| partial.index_of_point(n.position))
        .collect();
    let targets: Vec<usize> = node_cells.iter().flatten().copied().collect();
    let mut distances = goal_cell
        .map(|g| goal_distances(g, &targets))
        .unwrap_or_default()
        .into_iter();
    for (node, cell) in graph.nodes.iter_mut().zip(node_cells) {
        let d = cell.and_then(|_| distances.next()).unwrap_or(UNREACHABLE);
        node.goal_distance = if d == UNREACHABLE {
            node.position.distance(goal)
        } else {
            to_cells(d) as f32
        };
    }
    let goal_index = graph.nodes.len();
    let goal_class = goal_cell.and_then(|c| match partial[c] {
        Cell::Free(k) => Some(k),
        _ => None,
    });
    let goal_edges: Vec<Edge> = graph
        .nodes
        .iter()
        .enumerate()
        .map(|(i, n)| Edge {
            a: i,
            b: goal_index,
            length: n.goal_distance,
        })
        .collect();
    graph.edges.extend(goal_edges);
    graph.nodes.push(Node {
        position: goal,
        kind: NodeKind::Goal,
        class: goal_class,
        subgoal_id: None,
        goal_distance: 0.0,
    });
    graph
}

/// Steps 1–3's pixels: the thinned mask restricted to observed free space.
fn skeleton_of(partial: &Grid<Cell>, subgoals: &[Subgoal], frontier: &[usize]) -> Vec<bool> {
    let (w, h) = (partial.width(), partial.height());
    // The bounding box of known cells, row by row.
    let (mut x0, mut y0, mut x1, mut y1) = (i64::MAX, i64::MAX, i64::MIN, i64::MIN);
    for (y, row) in partial.cells().chunks_exact(w.max(1)).enumerate() {
        if let (Some(first), Some(last)) = (
            row.iter().position(|c| c.is_known()),
            row.iter().rposition(|c| c.is_known()),
        ) {
            x0 = x0.min(first as i64);
            x1 = x1.max(last as i64);
            y0 = y0.min(y as i64);
            y1 = y1.max(y as i64);
        }
    }
    let mut skeleton = vec![false; w * h];
    if x0 > x1 {
        return skeleton;
    }
    let (x0, y0) = ((x0 - MARGIN).max(0) as usize, (y0 - MARGIN).max(0) as usize);
    let (x1, y1) = (
        (x1 + MARGIN).min(w as i64 - 1) as usize,
        (y1 + MARGIN).min(h as i64 - 1) as usize,
    );
    let (ww, wh) = (x1 - x0 + 1, y1 - y0 + 1);
    let mut is_frontier = vec![false; w * h];
    for &c in frontier {
        if c < is_frontier.len() {
            is_frontier[c] = true;
        }
    }
    for s in subgoals {
        if s.cell < is_frontier.len() {
            is_frontier[s.cell] = false; // the opening
        }
    }
    let mut mask = vec![false; ww * wh];
    for y in 0..wh {
        for x in 0..ww {
            let i = (y + y0) * w + x + x0;
            mask[y * ww + x] = partial[i] != Cell::Wall && !is_frontier[i];
        }
    }
    skeleton::thin(&mut mask, ww, wh);
    for y in 0..wh {
        for x in 0..ww {
            let i = (y + y0) * w + x + x0;
            skeleton[i] = mask[y * ww + x] && partial[i].is_free();
        }
    }
    skeleton
}

struct Builder<'a> {
    partial: &'a Grid<Cell>,
    w: usize,
    nodes: Vec<Node>,
    edges: Vec<Edge>,
}

impl Builder<'_> {
    fn neighbours(&self, skeleton: &[bool], i: usize) -> Vec<usize> {
        let (x, y) = ((i % self.w) as i64, (i / self.w) as i64);
        MOVES
            .iter()
            .filter_map(|&(dx, dy, _)| self.partial.index(x + dx, y + dy))
            .filter(|&n| skeleton[n])
            .collect()
    }

    fn crossings(&self, skeleton: &[bool], i: usize) -> usize {
        let (x, y) = ((i % self.w) as i64, (i / self.w) as i64);
        const RING: [(i64, i64); 8] = [
            (0, -1),
            (1, -1),
            (1, 0),
            (1, 1),
            (0, 1),
            (-1, 1),
            (-1, 0),
            (-1, -1),
        ];
        let on: Vec<bool> = RING
            .iter()
            .map(|&(dx, dy)| {
                self.partial
                    .index(x + dx, y + dy)
                    .is_some_and(|n| skeleton[n])
            })
            .collect();
        (0..8).filter(|&k| !on[k] && on[(k + 1) % 8]).count()
    }

    fn class_near(&self, position: Vec2) -> Option<SemanticClass> {
        let (x, y) = (position.x.floor() as i64, position.y.floor() as i64);
        for r in 0..=2i64 {
            for dy in -r..=r {
                for dx in -r..=r {
                    if let Some(Cell::Free(k)) = self.partial.get(x + dx, y + dy) {
                        return Some(*k);
                    }
                }
            }
        }
        None
    }

    fn add_node(&mut self, position: Vec2, kind: NodeKind, subgoal_id: Option<u32>) -> usize {
        let class = self.class_near(position);
        self.nodes.push(Node {
            position,
            kind,
            class,
            subgoal_id,
            goal_distance: 0.0,
        });
        self.nodes.len() - 1
    }

    fn add_edge(&mut self, a: usize, b: usize, length: f32) {
        if a == b {
            return;
        }
        let (a, b) = (a.min(b), a.max(b));
        if let Some(e) = self.edges.iter_mut().find(|e| e.a == a && e.b == b) {
            e.length = e.length.min(length);
        } else {
            self.edges.push(Edge { a, b, length });
        }
    }

    /// Step 3: structural nodes and skeleton edges.
    fn structural(&mut self, skeleton: &[bool]) {
        let n = skeleton.len();
        let mut node_of = vec![usize::MAX; n];
        let pixels: Vec<usize> = (0..n).filter(|&i| skeleton[i]).collect();
        // Branches meeting at a pixel: 0→1 transitions around its 8-neighbourhood (the crossing
        // number), which unlike a neighbour count is not fooled by staircase corners.
        let degree: Vec<usize> = pixels
            .iter()
            .map(|&i| self.crossings(skeleton, i))
            .collect();
        // Junction clusters.
        for (k, &p) in pixels.iter().enumerate() {
            if degree[k] < 3 || node_of[p] != usize::MAX {
                continue;
            }
            let mut members = vec![p];
            let mut stack = vec![p];
            node_of[p] = usize::MAX - 1;
            while let Some(c) = stack.pop() {
                for q in self.neighbours(skeleton, c) {
                    if node_of[q] == usize::MAX && self.crossings(skeleton, q) >= 3 {
                        node_of[q] = usize::MAX - 1;
                        members.push(q);
                        stack.push(q);
                    }
                }
            }
            let centre = members
                .iter()
                .fold(Vec2::ZERO, |a, &m| a + self.partial.center(m))
                / members.len() as f32;
            let id = self.add_node(centre, NodeKind::Structural, None);
            for m in members {
                node_of[m] = id;
            }
        }
        for (k, &p) in pixels.iter().enumerate() {
            if degree[k] == 1 && node_of[p] == usize::MAX {
                node_of[p] = self.add_node(self.partial.center(p), NodeKind::Structural, None);
            }
        }
        let mut visited = vec![false; n];
        let trace_from = |builder: &mut Self, node_of: &mut Vec<usize>, visited: &mut Vec<bool>| {
            let node_pixels: Vec<usize> = pixels
                .iter()
                .copied()
                .filter(|&p| node_of[p] < usize::MAX - 1)
                .collect();
            for p in node_pixels {
                for q in builder.neighbours(skeleton, p) {
                    if node_of[q] == node_of[p] || visited[q] {
                        continue;
                    }
                    builder.trace(skeleton, node_of, visited, p, q);
                }
            }
        };
        trace_from(self, &mut node_of, &mut visited);
        // Loops without any node: give each one a node and trace it.
        for &p in &pixels {
            if node_of[p] == usize::MAX && !visited[p] {
                node_of[p] = self.add_node(self.partial.center(p), NodeKind::Structural, None);
                visited[p] = true;
                trace_from(self, &mut node_of, &mut visited);
            }
        }
    }

    /// Walks a branch from node pixel `start` through `next` to the next node pixel.
    fn trace(
        &mut self,
        skeleton: &[bool],
        node_of: &mut [usize],
        visited: &mut [bool],
        start: usize,
        next: usize,
    ) {
        let from = node_of[start];
        let step = |a: usize, b: usize, w: usize| {
            if a % w != b % w && a / w != b / w {
                std::f32::consts::SQRT_2
            } else {
                1.0
            }
        };
        let mut length = step(start, next, self.w);
        let (mut prev, mut cur) = (start, next);
        let mut path = vec![];
        loop {
            if node_of[cur] < usize::MAX - 1 {
                let to = node_of[cur];
                if to == from {
                    // A loop back to its own node: two nodes at its thirds make it a triangle.
                    if path.len() >= 3 {
                        let (p1, p2) = (path[path.len() / 3], path[2 * path.len() / 3]);
                        let m1 = self.add_node(self.partial.center(p1), NodeKind::Structural, None);
                        let m2 = self.add_node(self.partial.center(p2), NodeKind::Structural, None);
                        node_of[p1] = m1;
                        node_of[p2] = m2;
                        self.add_edge(from, m1, length / 3.0);
                        self.add_edge(m1, m2, length / 3.0);
                        self.add_edge(m2, from, length / 3.0);
                    }
                } else {
                    self.add_edge(from, to, length);
                }
                return;
            }
            visited[cur] = true;
            path.push(cur);
            let options: Vec<usize> = self
                .neighbours(skeleton, cur)
                .into_iter()
                .filter(|&q| {
                    q != prev
                        && if node_of[q] < usize::MAX - 1 {
                            node_of[q] != from || path.len() >= 2
                        } else {
                            !visited[q]
                        }
                })
                .collect();
            // Prefer a node pixel, then a straight move.
            let pick = options.iter().copied().min_by_key(|&q| {
                (
                    node_of[q] >= usize::MAX - 1,
                    (step(cur, q, self.w) * 10.0) as u32,
                    q,
                )
            });
            let Some(q) = pick else { return };
            length += step(cur, q, self.w);
            prev = cur;
            cur = q;
        }
    }

    /// Step 4: subgoal nodes.
    fn attach_subgoals(&mut self, subgoals: &[Subgoal]) {
        let structural: Vec<usize> = (0..self.nodes.len()).collect();
        for s in subgoals {
            let nearest = structural
                .iter()
                .copied()
                .filter(|&i| self.nodes[i].kind == NodeKind::Structural)
                .min_by(|&a, &b| {
                    self.nodes[a]
                        .position
                        .distance(s.point)
                        .total_cmp(&self.nodes[b].position.distance(s.point))
                });
            match nearest {
                Some(i) if self.nodes[i].position.distance(s.point) <= 1.5 => {
                    self.nodes[i].kind = NodeKind::Subgoal;
                    self.nodes[i].subgoal_id = Some(s.id);
                    self.nodes[i].position = s.point;
                    self.nodes[i].class = self.class_near(s.point);
                }
                Some(i) => {
                    let d = self.nodes[i].position.distance(s.point);
                    let node = self.add_node(s.point, NodeKind::Subgoal, Some(s.id));
                    self.add_edge(i, node, d);
                }
                None => {
                    self.add_node(s.point, NodeKind::Subgoal, Some(s.id));
                }
            }
        }
    }

    /// Step 4's pruning: dead-end stubs and pass-through nodes right next to subgoals.
    #[allow(clippy::needless_range_loop)] // `i` names a node in `nodes`, `edges` and `removed`
    fn prune(&mut self) {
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

    fn finish(self) -> Graph {
        Graph {
            nodes: self.nodes,
            edges: self.edges,
        }
    }
}

/// The subgoals and graph of an observation, for callers without an LSP planner (data
/// generation, rendering): subgoals from the frontier of `partial` as seen from `robot`, walls
/// inflated by `radius` cells for reachability.
pub fn observe(
    partial: &Grid<Cell>,
    robot: Vec2,
    goal: Vec2,
    radius: f32,
) -> (Vec<Subgoal>, Graph) {
    let (w, h) = (partial.width(), partial.height());
    let inflation = crate::grid::inflate::Inflation::of(w, h, radius, |i| partial[i] == Cell::Wall);
    let known = |i: usize| partial[i].is_free() && !inflation.is_blocked(i);
    let Some(robot_cell) = partial.index_of_point(robot) else {
        return (Vec::new(), build(partial, &[], goal));
    };
    let field = DistanceMapper::new()
        .distance_field(w, h, known, &[robot_cell])
        .to_vec();
    let subgoals = crate::frontier::SubgoalTracker::new().update(partial, &field, known);
    let graph = build(partial, &subgoals, goal);
    (subgoals, graph)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::map_json::char_cell;

    fn grid(rows: &[&str]) -> Grid<Cell> {
        let cells = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| char_cell(c).unwrap()))
            .collect();
        Grid::from_cells(rows[0].len(), rows.len(), cells).unwrap()
    }

    fn of(rows: &[&str], goal: Vec2) -> (Vec<Subgoal>, Graph) {
        let g = grid(rows);
        // Robot in the first free cell; radius 0.5 so 3-wide corridors stay open.
        let robot = (0..g.len())
            .find(|&i| g[i].is_free())
            .map(|i| g.center(i))
            .unwrap();
        observe(&g, robot, goal, 0.5)
    }

    fn kinds(graph: &Graph, kind: NodeKind) -> usize {
        graph.nodes.iter().filter(|n| n.kind == kind).count()
    }

    #[test]
    fn t_junction_has_three_dead_ends_and_one_junction() {
        let rows = [
            "###################",
            "#.................#",
            "#.................#",
            "#.................#",
            "#######...#########",
            "#######...#########",
            "#######...#########",
            "#######...#########",
            "#######...#########",
            "###################",
        ];
        let (subgoals, graph) = of(&rows, Vec2::new(8.5, 7.5));
        assert!(subgoals.is_empty());
        assert_eq!(kinds(&graph, NodeKind::Structural), 4, "{:#?}", graph.nodes);
        assert_eq!(kinds(&graph, NodeKind::Goal), 1);
        let degree = graph.degrees();
        let mut structural: Vec<usize> = (0..graph.nodes.len())
            .filter(|&i| graph.nodes[i].kind == NodeKind::Structural)
            .map(|i| degree[i])
            .collect();
        structural.sort();
        assert_eq!(structural, vec![1, 1, 1, 3]);
        // Skeleton edges (not the goal's) sum to about the arms' lengths: 2 × 7 + 5.
        let goal = graph.goal_node();
        let total: f32 = graph
            .edges
            .iter()
            .filter(|e| e.a != goal && e.b != goal)
            .map(|e| e.length)
            .sum();
        assert!((14.0..=21.0).contains(&total), "{total}");
        // The goal node joins every other node; both directions are exported.
        assert_eq!(
            graph
                .edges
                .iter()
                .filter(|e| e.b == goal || e.a == goal)
                .count(),
            graph.nodes.len() - 1
        );
        let (s, t, f) = graph.directed_edges();
        assert_eq!(
            (s.len(), t.len(), f.len()),
            (
                2 * graph.edges.len(),
                2 * graph.edges.len(),
                2 * graph.edges.len()
            )
        );
    }

    #[test]
    fn a_loop_around_a_block_is_a_cycle() {
        let rows = [
            "###########",
            "#.........#",
            "#.........#",
            "#..#####..#",
            "#..#####..#",
            "#..#####..#",
            "#.........#",
            "#.........#",
            "###########",
        ];
        let (_, graph) = of(&rows, Vec2::new(1.5, 1.5));
        let goal = graph.goal_node();
        let skeleton_edges: Vec<&Edge> = graph
            .edges
            .iter()
            .filter(|e| e.a != goal && e.b != goal)
            .collect();
        let structural = kinds(&graph, NodeKind::Structural);
        assert!(structural >= 3, "{structural}");
        // A cycle: as many edges as nodes, every node of degree 2.
        assert_eq!(skeleton_edges.len(), structural);
        assert!(
            graph.degrees()[..goal].iter().all(|&d| d == 2),
            "{:?}",
            graph.degrees()
        );
        let perimeter: f32 = skeleton_edges.iter().map(|e| e.length).sum();
        assert!((18.0..=32.0).contains(&perimeter), "{perimeter}");
    }

    #[test]
    fn a_dead_end_and_a_frontier() {
        // A corridor open to unknown space on the right: a dead end on the left, a subgoal right.
        let rows = [
            "##############?",
            "#.............?",
            "#.............?",
            "#.............?",
            "##############?",
        ];
        let (subgoals, graph) = of(&rows, Vec2::new(14.5, 2.5));
        assert_eq!(subgoals.len(), 1);
        assert_eq!(kinds(&graph, NodeKind::Subgoal), 1, "{:#?}", graph.nodes);
        assert_eq!(kinds(&graph, NodeKind::Structural), 1, "{:#?}", graph.nodes);
        let goal = graph.goal_node();
        let skeleton_edges: Vec<&Edge> = graph
            .edges
            .iter()
            .filter(|e| e.a != goal && e.b != goal)
            .collect();
        assert_eq!(skeleton_edges.len(), 1);
        assert!(
            (9.0..=14.0).contains(&skeleton_edges[0].length),
            "{}",
            skeleton_edges[0].length
        );
        let features = graph.node_features();
        let subgoal = graph
            .nodes
            .iter()
            .position(|n| n.kind == NodeKind::Subgoal)
            .unwrap();
        assert_eq!(features[subgoal], [0.0, 0.0, 1.0, 0.25, 1.0, 0.0]);
        assert_eq!(features[goal][5], 1.0);
        assert_eq!(graph.nodes[subgoal].subgoal_id, Some(subgoals[0].id));
    }

    #[test]
    fn two_frontiers_are_joined_and_colours_are_observed() {
        let rows = [
            "?#############?",
            "?......RRRRRRR?",
            "?......RRRRRRR?",
            "?......RRRRRRR?",
            "?#############?",
        ];
        let (subgoals, graph) = of(&rows, Vec2::new(14.5, 2.5));
        assert_eq!(subgoals.len(), 2);
        assert_eq!(kinds(&graph, NodeKind::Subgoal), 2, "{:#?}", graph.nodes);
        assert_eq!(kinds(&graph, NodeKind::Structural), 0, "{:#?}", graph.nodes);
        let goal = graph.goal_node();
        let skeleton_edges: Vec<&Edge> = graph
            .edges
            .iter()
            .filter(|e| e.a != goal && e.b != goal)
            .collect();
        assert_eq!(skeleton_edges.len(), 1);
        let features = graph.node_features();
        let red: Vec<bool> = graph.nodes[..goal]
            .iter()
            .zip(&features)
            .map(|(_, f)| f[0] == 1.0)
            .collect();
        assert_eq!(
            red.iter().filter(|&&r| r).count(),
            1,
            "the right subgoal sees red"
        );
        // LSP-Local's extra input: the right subgoal is next to the goal.
        let local = graph.local_features();
        let right = graph
            .nodes
            .iter()
            .position(|n| n.kind == NodeKind::Subgoal && n.position.x > 7.0)
            .unwrap();
        assert!(local[right][6] < 0.02, "{:?}", local[right]);
    }

    #[test]
    fn rooms_and_hallways_are_told_apart() {
        // A hallway (left) opening into a room (right): frontiers at both ends.
        let rows = [
            "?#############?",
            "?......rrrrrrr?",
            "?......rrrrrrr?",
            "?......rrrrrrr?",
            "?#############?",
        ];
        let (_, graph) = of(&rows, Vec2::new(14.5, 2.5));
        let features = graph.node_features();
        let subgoal_class = |right: bool| {
            let i = graph
                .nodes
                .iter()
                .position(|n| n.kind == NodeKind::Subgoal && (n.position.x > 7.0) == right)
                .unwrap();
            [features[i][0], features[i][1], features[i][2]]
        };
        assert_eq!(subgoal_class(true), [1.0, 0.0, 0.0], "the room's frontier");
        assert_eq!(
            subgoal_class(false),
            [0.0, 0.0, 1.0],
            "the hallway's frontier"
        );
        assert_eq!(
            class_one_hot(Some(SemanticClass::Room)),
            class_one_hot(Some(SemanticClass::Red))
        );
        assert_ne!(
            class_one_hot(Some(SemanticClass::Room)),
            class_one_hot(Some(SemanticClass::Hallway))
        );
    }

    #[test]
    fn a_kept_goal_field_gives_the_graphs_a_fresh_search_gives() {
        // Along whole trials the map gains walls every few steps (and the goal cell may be
        // revealed as free): the repaired goal field must give every graph a fresh one gives.
        use crate::plan::PlannerKind;
        use crate::sim::SimConfig;
        use crate::trial::Trial;
        for seed in [2, 5] {
            let world = crate::env::jintersection::generate(seed);
            let goal = world.goal;
            let mut trial =
                Trial::new(world, PlannerKind::Optimistic, SimConfig::default()).unwrap();
            let mut kept = IncrementalField::new();
            let mut steps = 0;
            while !trial.stats().done {
                let partial = &trial.partial().grid;
                let (subgoals, fresh) = observe(partial, trial.pose().position, goal, 2.0);
                let repaired = build_reusing(
                    partial,
                    &subgoals,
                    goal,
                    &frontier_cells(partial),
                    &mut kept,
                );
                assert_eq!(repaired, fresh, "seed {seed}, step {steps}");
                trial.step();
                steps += 1;
            }
            assert!(steps > 20, "a real trial: {steps} steps");
        }
    }
}
