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
//! goal / [`EDGE_SCALE`]. A GNN may take 3 goal features more ([`NodeFeatures::Goal`],
//! [`Graph::goal_features`]), 2 more on the straight line to the goal ([`NodeFeatures::Sight`],
//! [`goal_sight`]), 3 more on what lies around the node ([`NodeFeatures::Openness`],
//! [`openness`]) and 2 more on where the unknown around it lies against the goal
//! ([`NodeFeatures::Facing`], [`facing`]).

mod building;
mod features;
mod pruning;
pub mod skeleton;

use building::PixelScratch;
pub use features::{class_one_hot, facing, goal_sight, openness, NodeFeatures};

use crate::env::{Cell, SemanticClass};
use crate::frontier::{frontier_cells, Grouping, Subgoal};
use crate::grid::distance::DistanceMapper;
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
    /// The straight line to the goal against the known walls ([`goal_sight`]); `None` in a
    /// graph built without it ([`KeptGraph::for_form`]).
    #[serde(default)]
    pub goal_sight: Option<[f32; 2]>,
    /// What lies around the node ([`openness`]); `None` in a graph built without it
    /// ([`KeptGraph::for_form`]).
    #[serde(default)]
    pub openness: Option<[f32; 3]>,
    /// Where the unknown around the node lies against the goal ([`facing`]); `None` in a graph
    /// built without it ([`KeptGraph::for_form`]).
    #[serde(default)]
    pub facing: Option<[f32; 2]>,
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
    building::build_from_parts(
        partial,
        subgoals,
        goal,
        frontier,
        &mut PixelScratch::default(),
        NodeFeatures::Facing,
        |goal_cell, targets| {
            let mut mapper = DistanceMapper::new();
            let field = mapper.distance_field_until(
                partial.width(),
                partial.height(),
                |i| partial[i] != Cell::Wall,
                &[goal_cell],
                targets,
            );
            targets.iter().map(|&t| field[t]).collect()
        },
    )
}

/// What [`build_reusing`] keeps from one of a robot's maps to the next.
#[derive(Debug)]
pub struct KeptGraph {
    /// The goal-distance field, repaired where new walls cut paths.
    goal_field: IncrementalField,
    /// Per-cell scratch of the skeleton's nodes and branches, cleared after each build.
    scratch: PixelScratch,
    /// The input form whose per-node walks ([`goal_sight`], [`openness`]) the graphs get.
    walks: NodeFeatures,
}

impl Default for KeptGraph {
    fn default() -> Self {
        Self::new()
    }
}

impl KeptGraph {
    /// Nothing kept yet: the first build computes everything.
    pub fn new() -> Self {
        Self {
            goal_field: IncrementalField::default(),
            scratch: PixelScratch::default(),
            walks: NodeFeatures::Facing,
        }
    }

    /// As [`new`](Self::new), for a model of input form `form`: the graphs get only the walks
    /// it reads (the rest `None` on every node).
    pub fn for_form(form: NodeFeatures) -> Self {
        Self {
            walks: form,
            ..Self::new()
        }
    }
}

/// [`build_with_frontier`] for a robot's successive maps: `kept` keeps the goal-distance field
/// between calls (repaired where new walls cut paths) and per-cell scratch. Same graph.
pub fn build_reusing(
    partial: &Grid<Cell>,
    subgoals: &[Subgoal],
    goal: Vec2,
    frontier: &[usize],
    kept: &mut KeptGraph,
) -> Graph {
    let KeptGraph {
        goal_field,
        scratch,
        walks,
    } = kept;
    building::build_from_parts(
        partial,
        subgoals,
        goal,
        frontier,
        scratch,
        *walks,
        |goal_cell, targets| {
            let field = goal_field.field_over(
                partial.width(),
                partial.height(),
                partial.cells(),
                |_, &c| c != Cell::Wall,
                goal_cell,
            );
            targets.iter().map(|&t| field[t]).collect()
        },
    )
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
    observe_with(partial, robot, goal, radius, None, Grouping::default())
}

/// [`observe`] for successive maps of one robot (data generation): `kept` keeps the goal field
/// between calls, as [`build_reusing`] does. Same subgoals and graph, the frontier cells grouped
/// the way `grouping` says.
pub fn observe_reusing(
    partial: &Grid<Cell>,
    robot: Vec2,
    goal: Vec2,
    radius: f32,
    kept: &mut KeptGraph,
    grouping: Grouping,
) -> (Vec<Subgoal>, Graph) {
    observe_with(partial, robot, goal, radius, Some(kept), grouping)
}

fn observe_with(
    partial: &Grid<Cell>,
    robot: Vec2,
    goal: Vec2,
    radius: f32,
    kept: Option<&mut KeptGraph>,
    grouping: Grouping,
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
    let frontier = frontier_cells(partial);
    let subgoals = crate::frontier::SubgoalTracker::with_grouping(grouping)
        .update_with(partial, &frontier, &field, known);
    let graph = match kept {
        Some(kept) => build_reusing(partial, &subgoals, goal, &frontier, kept),
        None => build_with_frontier(partial, &subgoals, goal, &frontier),
    };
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

        // The goal features: the right subgoal is the nearest to the goal, so its excess is 0;
        // the left one's is its 13 or so more cells; the goal node's straight-line distance is 0.
        let left = graph
            .nodes
            .iter()
            .position(|n| n.kind == NodeKind::Subgoal && n.position.x < 7.0)
            .unwrap();
        let goal_features = graph.goal_features();
        assert_eq!(goal_features[right][1], 0.0, "{:?}", goal_features[right]);
        assert!(
            (0.11..0.15).contains(&goal_features[left][1]),
            "{:?}",
            goal_features[left]
        );
        assert!(
            (0.12..0.15).contains(&goal_features[left][2]),
            "{:?}",
            goal_features[left]
        );
        assert_eq!(goal_features[goal][0], 0.0);
        assert_eq!(goal_features[goal][2], 0.0);
        assert_eq!(goal_features[left][0], local[left][6]);
        // The two input forms: the paper's 6 per node, or those and the goal features.
        let paper: Vec<f32> = features.concat();
        assert_eq!(graph.gnn_features(NodeFeatures::Paper).unwrap(), paper);
        let with_goal = graph.gnn_features(NodeFeatures::Goal).unwrap();
        for (i, row) in with_goal.chunks(9).enumerate() {
            assert_eq!(row[..6], features[i]);
            assert_eq!(row[6..], goal_features[i]);
        }
        assert_eq!(with_goal.len(), 9 * graph.nodes.len());
        let with_sight = graph.gnn_features(NodeFeatures::Sight).unwrap();
        for ((row, goal_row), node) in with_sight
            .chunks(11)
            .zip(with_goal.chunks(9))
            .zip(&graph.nodes)
        {
            assert_eq!(row[..9], *goal_row);
            assert_eq!(row[9..], node.goal_sight.unwrap());
        }
        assert_eq!(with_sight.len(), 11 * graph.nodes.len());
        // The goal node sees itself; every node's sight is the line's own.
        assert_eq!(graph.nodes[goal].goal_sight, Some([1.0, 0.0]));
        let (partial, goal_position) = (grid(&rows), graph.nodes[goal].position);
        for node in &graph.nodes {
            assert_eq!(
                node.goal_sight,
                Some(goal_sight(&partial, node.position, goal_position))
            );
        }
        // Built without the sight, the graph is the same but for it, and the form that reads it
        // is refused rather than fed a stand-in.
        let mut kept = KeptGraph::for_form(NodeFeatures::Goal);
        let frontier = frontier_cells(&partial);
        let without = build_reusing(&partial, &subgoals, goal_position, &frontier, &mut kept);
        assert!(without.nodes.iter().all(|n| n.goal_sight.is_none()));
        let mut stripped = graph.clone();
        stripped.nodes.iter_mut().for_each(|n| {
            n.goal_sight = None;
            n.openness = None;
            n.facing = None;
        });
        assert_eq!(without, stripped);
        assert_eq!(without.gnn_features(NodeFeatures::Goal).unwrap(), with_goal);
        for form in [
            NodeFeatures::Sight,
            NodeFeatures::Openness,
            NodeFeatures::Facing,
        ] {
            let refused = without.gnn_features(form).unwrap_err();
            assert!(refused.contains("goal sight"), "{refused}");
        }
        assert_eq!(without.goal_sights(), None);
        assert_eq!(without.opennesses(), None);
        assert_eq!(without.facings(), None);
        // For a model that reads the sight only, the graph has the sight and no openness.
        let mut kept = KeptGraph::for_form(NodeFeatures::Sight);
        let sight_only = build_reusing(&partial, &subgoals, goal_position, &frontier, &mut kept);
        assert_eq!(sight_only.goal_sights(), graph.goal_sights());
        assert_eq!(sight_only.opennesses(), None);
        assert_eq!(sight_only.facings(), None);
        assert_eq!(
            sight_only.gnn_features(NodeFeatures::Sight).unwrap(),
            with_sight
        );
        let refused = sight_only.gnn_features(NodeFeatures::Openness).unwrap_err();
        assert!(refused.contains("openness"), "{refused}");
        // The openness form: those 11, then each node's openness, a subgoal's with the size of
        // its own frontier group and every other node's with none.
        let with_openness = graph.gnn_features(NodeFeatures::Openness).unwrap();
        assert_eq!(with_openness.len(), 14 * graph.nodes.len());
        for ((row, sight_row), node) in with_openness
            .chunks(14)
            .zip(with_sight.chunks(11))
            .zip(&graph.nodes)
        {
            assert_eq!(row[..11], *sight_row);
            let cells = subgoals
                .iter()
                .find(|s| Some(s.id) == node.subgoal_id)
                .map_or(0, |s| s.cells.len());
            assert_eq!(node.kind == NodeKind::Subgoal, cells > 0);
            assert_eq!(row[11..], openness(&partial, node.position, cells));
        }
        // For an openness model, no facing; the facing form: those 14, then each node's facing.
        let mut kept = KeptGraph::for_form(NodeFeatures::Openness);
        let openness_only = build_reusing(&partial, &subgoals, goal_position, &frontier, &mut kept);
        assert_eq!(openness_only.opennesses(), graph.opennesses());
        assert_eq!(openness_only.facings(), None);
        let refused = openness_only
            .gnn_features(NodeFeatures::Facing)
            .unwrap_err();
        assert!(refused.contains("facing"), "{refused}");
        let with_facing = graph.gnn_features(NodeFeatures::Facing).unwrap();
        assert_eq!(with_facing.len(), 16 * graph.nodes.len());
        for ((row, openness_row), node) in with_facing
            .chunks(16)
            .zip(with_openness.chunks(14))
            .zip(&graph.nodes)
        {
            assert_eq!(row[..14], *openness_row);
            assert_eq!(row[14..], facing(&partial, node.position, goal_position));
        }
        assert_eq!(
            graph.goal_sights().map(|s| s.len()),
            Some(graph.nodes.len())
        );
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
    fn a_kept_goal_field_and_scratch_give_the_graphs_a_fresh_build_gives() {
        // Along whole trials the map gains walls every few steps (and the goal cell may be
        // revealed as free) and the thinning window grows: the repaired goal field and the
        // thinning from the last map's record must give every graph a fresh build gives.
        use crate::env::EnvKind;
        use crate::plan::PlannerKind;
        use crate::trial::Trial;
        for (world, kind, max_steps) in [
            (
                crate::env::jintersection::generate(2),
                EnvKind::JIntersection,
                usize::MAX,
            ),
            (
                crate::env::jintersection::generate(5),
                EnvKind::JIntersection,
                usize::MAX,
            ),
            (
                crate::env::hallway::generate(4),
                EnvKind::ParallelHallway,
                150,
            ),
            (
                crate::env::university::generate(3).unwrap(),
                EnvKind::University,
                120,
            ),
        ] {
            let goal = world.goal;
            let config = kind.sim_config();
            let radius = config.inflation_m / world.resolution;
            let mut trial = Trial::new(world, PlannerKind::Optimistic, config).unwrap();
            let mut kept = KeptGraph::new();
            let mut steps = 0;
            while !trial.stats().done && steps < max_steps {
                let partial = &trial.partial().grid;
                let (subgoals, fresh) = observe(partial, trial.pose().position, goal, radius);
                let repaired = build_reusing(
                    partial,
                    &subgoals,
                    goal,
                    &frontier_cells(partial),
                    &mut kept,
                );
                assert_eq!(repaired, fresh, "{kind:?}, step {steps}");
                trial.step();
                steps += 1;
            }
            assert!(steps > 20, "a real trial: {steps} steps");
        }
    }
}
