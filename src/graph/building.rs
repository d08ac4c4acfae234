//! Steps 1–5 of the module documentation of [`super`]: the thinned skeleton of observed space,
//! its structural nodes and edges, the subgoal nodes and the goal node.

use super::features::{facing, goal_sight, openness, NodeFeatures};
use super::skeleton::BitImage;
use super::{Edge, Graph, Node, NodeKind, MARGIN};
use crate::env::{Cell, SemanticClass};
use crate::frontier::Subgoal;
use crate::grid::distance::{to_cells, MOVES, UNREACHABLE};
use crate::grid::Grid;
use glam::Vec2;

/// The graph, with `goal_distances(goal cell, node cells)` giving the exact distance from the
/// goal to each node cell through everything not known to be a wall, and `scratch` (all marks
/// clear) kept from the last call or new; each node's goal sight and openness only where the
/// input form `walks` reads them.
pub(super) fn build_from_parts(
    partial: &Grid<Cell>,
    subgoals: &[Subgoal],
    goal: Vec2,
    frontier: &[usize],
    scratch: &mut PixelScratch,
    walks: NodeFeatures,
    goal_distances: impl FnOnce(usize, &[usize]) -> Vec<u32>,
) -> Graph {
    let w = partial.width();
    scratch.fit(partial.cells().len());
    let pixels = skeleton_of(partial, subgoals, frontier, &mut scratch.is_frontier);
    let mut builder = Builder {
        partial,
        w,
        nodes: Vec::new(),
        edges: Vec::new(),
    };
    builder.structural(&pixels, scratch);
    scratch.clear(&pixels);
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
        node.goal_sight = walks
            .reads_sight()
            .then(|| goal_sight(partial, node.position, goal));
        node.openness = walks.reads_openness().then(|| {
            let frontier_cells = node
                .subgoal_id
                .and_then(|id| subgoals.iter().find(|s| s.id == id))
                .map_or(0, |s| s.cells.len());
            openness(partial, node.position, frontier_cells)
        });
        node.facing = walks
            .reads_facing()
            .then(|| facing(partial, node.position, goal));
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
        goal_sight: walks.reads_sight().then_some([1.0, 0.0]),
        openness: walks.reads_openness().then(|| openness(partial, goal, 0)),
        facing: walks.reads_facing().then(|| facing(partial, goal, goal)),
    });
    graph
}

/// The thinning window: the bounding box of known cells plus [`MARGIN`], `(x0, y0, x1, y1)`
/// inclusive; `None` when nothing is known.
fn thinning_window(partial: &Grid<Cell>) -> Option<(usize, usize, usize, usize)> {
    let (w, h) = (partial.width(), partial.height());
    let (x0, y0, x1, y1) = known_bounds(partial.cells(), w)?;
    let grow = |v: usize, limit: usize, up: bool| {
        if up {
            (v + MARGIN as usize).min(limit - 1)
        } else {
            v.saturating_sub(MARGIN as usize)
        }
    };
    Some((
        grow(x0, w, false),
        grow(y0, h, false),
        grow(x1, w, true),
        grow(y1, h, true),
    ))
}

/// Whether any of `cells` is known, tested a block at a time without an early exit inside a
/// block (which lets the compiler vectorise it).
fn any_known(cells: &[Cell]) -> bool {
    cells
        .chunks(64)
        .any(|block| block.iter().fold(false, |any, c| any | c.is_known()))
}

/// The bounding box of the known cells of a `w`-wide grid, `(x0, y0, x1, y1)` inclusive. Rows
/// between the first and the last known one are searched only outside the box found so far.
fn known_bounds(cells: &[Cell], w: usize) -> Option<(usize, usize, usize, usize)> {
    if w == 0 {
        return None;
    }
    let y0 = cells.chunks_exact(w).position(any_known)?;
    let y1 = cells.chunks_exact(w).rposition(any_known)?;
    let (mut x0, mut x1) = (w, 0);
    for row in cells[y0 * w..(y1 + 1) * w].chunks_exact(w) {
        if any_known(&row[..x0]) {
            x0 = row.iter().position(|c| c.is_known()).unwrap_or(x0);
        }
        if any_known(&row[x1 + 1..]) {
            x1 = row.iter().rposition(|c| c.is_known()).unwrap_or(x1);
        }
    }
    Some((x0, y0, x1, y1))
}

/// Step 1's obstacles: `is_frontier` (all false on entry, `w × h`) marks every frontier cell but
/// the subgoals' openings.
fn mark_frontier(is_frontier: &mut [bool], subgoals: &[Subgoal], frontier: &[usize]) {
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
}

/// Steps 1–3's pixels: the thinned mask restricted to observed free space, ascending;
/// `is_frontier` (all false, `w × h`) is left so.
fn skeleton_of(
    partial: &Grid<Cell>,
    subgoals: &[Subgoal],
    frontier: &[usize],
    is_frontier: &mut [bool],
) -> Vec<usize> {
    let w = partial.width();
    let Some((x0, y0, x1, y1)) = thinning_window(partial) else {
        return Vec::new();
    };
    let (ww, wh) = (x1 - x0 + 1, y1 - y0 + 1);
    mark_frontier(is_frontier, subgoals, frontier);
    let cells = partial.cells();
    let mut mask = BitImage::from_rows(ww, wh, |y, bits| {
        let row = (y + y0) * w + x0..(y + y0) * w + x0 + ww;
        for ((bit, cell), &frontier) in bits
            .iter_mut()
            .zip(&cells[row.clone()])
            .zip(&is_frontier[row])
        {
            *bit = *cell != Cell::Wall && !frontier;
        }
    });
    for &c in frontier {
        if let Some(f) = is_frontier.get_mut(c) {
            *f = false;
        }
    }
    mask.thin();
    let mut pixels = Vec::new();
    mask.for_each_set(|x, y| {
        let i = (y + y0) * w + x + x0;
        if partial[i].is_free() {
            pixels.push(i);
        }
    });
    pixels
}

/// Per-cell marks of step 3 over the skeleton pixels, all clear between uses.
#[derive(Debug, Default)]
pub(super) struct PixelScratch {
    is_frontier: Vec<bool>,
    pub(super) on: Vec<bool>,
    pub(super) node_of: Vec<usize>,
    pub(super) visited: Vec<bool>,
}

impl PixelScratch {
    fn fit(&mut self, n: usize) {
        if self.on.len() != n {
            self.is_frontier = vec![false; n];
            self.on = vec![false; n];
            self.node_of = vec![usize::MAX; n];
            self.visited = vec![false; n];
        }
    }

    /// Clears the marks, which step 3 sets only on `pixels`.
    fn clear(&mut self, pixels: &[usize]) {
        for &p in pixels {
            self.on[p] = false;
            self.node_of[p] = usize::MAX;
            self.visited[p] = false;
        }
    }
}

/// A graph under construction over the map it is built from.
pub(super) struct Builder<'a> {
    pub(super) partial: &'a Grid<Cell>,
    pub(super) w: usize,
    pub(super) nodes: Vec<Node>,
    pub(super) edges: Vec<Edge>,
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
            goal_sight: None,
            openness: None,
            facing: None,
        });
        self.nodes.len() - 1
    }

    pub(super) fn add_edge(&mut self, a: usize, b: usize, length: f32) {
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

    /// Step 3: structural nodes and skeleton edges from the skeleton `pixels` (ascending).
    fn structural(&mut self, pixels: &[usize], scratch: &mut PixelScratch) {
        for &p in pixels {
            scratch.on[p] = true;
        }
        let PixelScratch {
            on: skeleton,
            node_of,
            visited,
            ..
        } = scratch;
        let skeleton: &[bool] = skeleton;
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
        let trace_from = |builder: &mut Self, node_of: &mut [usize], visited: &mut [bool]| {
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
        trace_from(self, node_of, visited);
        // Loops without any node: give each one a node and trace it.
        for &p in pixels {
            if node_of[p] == usize::MAX && !visited[p] {
                node_of[p] = self.add_node(self.partial.center(p), NodeKind::Structural, None);
                visited[p] = true;
                trace_from(self, node_of, visited);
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

    fn finish(self) -> Graph {
        Graph {
            nodes: self.nodes,
            edges: self.edges,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn known_bounds_are_the_bounding_box_of_the_known_cells() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for _ in 0..400 {
            let (w, h) = (rng.random_range(1..150), rng.random_range(1..12));
            let density = [0.0, 0.002, 0.02, 0.3][rng.random_range(0..4)];
            let cells: Vec<Cell> = (0..w * h)
                .map(|_| match rng.random_bool(density) {
                    true if rng.random_bool(0.5) => Cell::Wall,
                    true => Cell::HALLWAY,
                    false => Cell::Unknown,
                })
                .collect();
            let known: Vec<(usize, usize)> = (0..w * h)
                .filter(|&i| cells[i].is_known())
                .map(|i| (i % w, i / w))
                .collect();
            let expected = (!known.is_empty()).then(|| {
                (
                    known.iter().map(|p| p.0).min().unwrap(),
                    known.iter().map(|p| p.1).min().unwrap(),
                    known.iter().map(|p| p.0).max().unwrap(),
                    known.iter().map(|p| p.1).max().unwrap(),
                )
            });
            assert_eq!(known_bounds(&cells, w), expected, "{w} × {h}");
        }
        assert_eq!(known_bounds(&[], 0), None);
    }
}
