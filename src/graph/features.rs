//! The network's inputs (module documentation of [`super`]): node features, LSP-Local's
//! features, and the one-hot semantic class.

use super::{Graph, NodeKind, DEGREE_SCALE, EDGE_SCALE};
use crate::env::{Cell, SemanticClass};
use crate::grid::Grid;
use glam::Vec2;

/// Which node features a GNN takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeFeatures {
    /// The paper's 6 (module documentation of [`super`]).
    Paper,
    /// The paper's 6 and 3 about the goal ([`Graph::goal_features`]).
    Goal,
    /// Those 9 and the 2 of [`goal_sight`].
    Sight,
    /// Those 11 and the 3 of [`openness`].
    Openness,
    /// Those 14 and the 2 of [`facing`].
    Facing,
}

impl NodeFeatures {
    /// How many features a node has.
    pub fn count(self) -> usize {
        match self {
            Self::Paper => 6,
            Self::Goal => 9,
            Self::Sight => 11,
            Self::Openness => 14,
            Self::Facing => 16,
        }
    }

    /// Whether the form reads each node's [`goal_sight`].
    pub fn reads_sight(self) -> bool {
        matches!(self, Self::Sight | Self::Openness | Self::Facing)
    }

    /// Whether the form reads each node's [`openness`].
    pub fn reads_openness(self) -> bool {
        matches!(self, Self::Openness | Self::Facing)
    }

    /// Whether the form reads each node's [`facing`].
    pub fn reads_facing(self) -> bool {
        self == Self::Facing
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

    /// The GNN's node features in `form`, row-major `[N][form.count()]`: the paper's 6, those
    /// and [`Self::goal_features`], those 9 and each node's [`goal_sight`], those 11 and its
    /// [`openness`], or those 14 and its [`facing`] (an error for a graph built without them).
    pub fn gnn_features(&self, form: NodeFeatures) -> Result<Vec<f32>, String> {
        let paper = self.node_features();
        let goal = match form {
            NodeFeatures::Paper => return Ok(paper.into_iter().flatten().collect()),
            NodeFeatures::Goal
            | NodeFeatures::Sight
            | NodeFeatures::Openness
            | NodeFeatures::Facing => self.goal_features(),
        };
        let missing = |what: &str| {
            format!("the model reads each node's {what}, and this graph was built without it")
        };
        let mut out = Vec::with_capacity(form.count() * self.nodes.len());
        for ((p, g), node) in paper.iter().zip(&goal).zip(&self.nodes) {
            out.extend_from_slice(p);
            out.extend_from_slice(g);
            if form.reads_sight() {
                out.extend_from_slice(&node.goal_sight.ok_or_else(|| missing("goal sight"))?);
            }
            if form.reads_openness() {
                out.extend_from_slice(&node.openness.ok_or_else(|| missing("openness"))?);
            }
            if form.reads_facing() {
                out.extend_from_slice(&node.facing.ok_or_else(|| missing("facing"))?);
            }
        }
        Ok(out)
    }

    /// Every node's goal sight, or `None` for a graph built without it.
    pub fn goal_sights(&self) -> Option<Vec<[f32; 2]>> {
        self.nodes.iter().map(|n| n.goal_sight).collect()
    }

    /// Every node's [`openness`], or `None` for a graph built without it.
    pub fn opennesses(&self) -> Option<Vec<[f32; 3]>> {
        self.nodes.iter().map(|n| n.openness).collect()
    }

    /// Every node's [`facing`], or `None` for a graph built without it.
    pub fn facings(&self) -> Option<Vec<[f32; 2]>> {
        self.nodes.iter().map(|n| n.facing).collect()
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

/// Known wall runs [`goal_sight`] counts at most.
const MAX_WALL_RUNS: u32 = 5;

/// The cells a ray from `from` along the unit vector `dir` passes through, in order, each with
/// the distance along the ray at which it is entered (0 for the first): a grid traversal, which
/// through an exact corner takes one of the two cells beside it, so no wall, one cell thick or
/// diagonal, is stepped over. Endless; the caller stops it.
fn cells_along(from: Vec2, dir: Vec2) -> impl Iterator<Item = (i64, i64, f32)> {
    let (mut x, mut y) = (from.x.floor() as i64, from.y.floor() as i64);
    let step_x: i64 = if dir.x > 0.0 { 1 } else { -1 };
    let step_y: i64 = if dir.y > 0.0 { 1 } else { -1 };
    let first_crossing = |p: f32, cell: i64, step: i64, d: f32| {
        if d == 0.0 {
            return (f32::INFINITY, f32::INFINITY);
        }
        let to_boundary = if step > 0 {
            (cell + 1) as f32 - p
        } else {
            p - cell as f32
        };
        (to_boundary / d.abs(), 1.0 / d.abs())
    };
    let (mut t_max_x, t_delta_x) = first_crossing(from.x, x, step_x, dir.x);
    let (mut t_max_y, t_delta_y) = first_crossing(from.y, y, step_y, dir.y);
    let mut t = 0.0f32;
    std::iter::from_fn(move || {
        let cell = (x, y, t);
        if t_max_x < t_max_y {
            t = t_max_x;
            t_max_x += t_delta_x;
            x += step_x;
        } else {
            t = t_max_y;
            t_max_y += t_delta_y;
            y += step_y;
        }
        Some(cell)
    })
}

/// The straight line from `from` to `goal` (cell units) against the known walls of `partial`:
/// `[fraction of its length before its first known wall cell (1 when none), the runs of known
/// wall cells it crosses (at most 5) / 10]`; `[1, 0]` for a point or a
/// non-finite end. The segment is walked cell by cell (a grid traversal), so no wall, one cell
/// thick or diagonal, is stepped over.
/// Tells a room whose door faces the goal from one whose walls stand between.
pub fn goal_sight(partial: &Grid<Cell>, from: Vec2, goal: Vec2) -> [f32; 2] {
    let length = from.distance(goal);
    if !length.is_finite() || length <= 1e-6 {
        return [1.0, 0.0];
    }
    let goal_cell = (goal.x.floor() as i64, goal.y.floor() as i64);
    let mut first_wall: Option<f32> = None;
    let mut runs = 0u32;
    let mut in_wall = false;
    for (x, y, t) in cells_along(from, (goal - from) / length) {
        let wall = matches!(partial.get(x, y), Some(Cell::Wall));
        if wall && !in_wall {
            runs += 1;
            first_wall.get_or_insert(t);
        }
        in_wall = wall;
        if (x, y) == goal_cell || t > length || runs == MAX_WALL_RUNS {
            break;
        }
    }
    [
        first_wall.map_or(1.0, |t| (t / length).min(1.0)),
        runs as f32 / 10.0,
    ]
}

/// Rays [`openness`] casts around a node.
pub const OPENNESS_RAYS: usize = 16;
/// How far (cells) each of [`openness`]'s rays reaches at most.
pub const OPENNESS_REACH: f32 = 30.0;

/// What lies around `at` (cell units) in `partial`, and behind a subgoal of `frontier_cells`
/// cells (0 for other nodes): `[ln(1 + frontier_cells) / 5, the mean reach of 16 rays of at most
/// 30 cells before a known wall or the grid's edge / 30, the share of the cells they walk that
/// are unknown]` (`[.., 0, 0]` for a non-finite point). Tells a room's unseen corner, walled on
/// most sides, from a doorway or a hallway's end that opens into unknown space.
pub fn openness(partial: &Grid<Cell>, at: Vec2, frontier_cells: usize) -> [f32; 3] {
    let size = (1.0 + frontier_cells as f32).ln() / 5.0;
    if !at.is_finite() {
        return [size, 0.0, 0.0];
    }
    let (mut reach, mut walked, mut unknown) = (0.0f32, 0u32, 0u32);
    for (_, ray) in rays_around(partial, at) {
        reach += ray.reach;
        walked += ray.walked;
        unknown += ray.unknown;
    }
    let share = if walked == 0 {
        0.0
    } else {
        unknown as f32 / walked as f32
    };
    [size, reach / (OPENNESS_RAYS as f32 * OPENNESS_REACH), share]
}

/// Where the unknown space around `at` lies against the direction to `goal` (cell units): with U
/// the sum over [`openness`]'s 16 rays of each ray's direction times the unknown cells it walks
/// before a known wall or the grid's edge, and T those cells of all rays, `[U · (unit vector to
/// the goal) / T, |U| / T]`; `[0, 0]` when no ray walks an unknown cell, `at` is the goal or a
/// point is not finite. Tells a hallway's end or a doorway opening towards the goal from one
/// opening away from it.
pub fn facing(partial: &Grid<Cell>, at: Vec2, goal: Vec2) -> [f32; 2] {
    let to_goal = goal - at;
    if !to_goal.is_finite() || to_goal.length() <= 1e-6 {
        return [0.0, 0.0];
    }
    let (mut sum, mut total) = (Vec2::ZERO, 0u32);
    for (dir, ray) in rays_around(partial, at) {
        sum += dir * ray.unknown as f32;
        total += ray.unknown;
    }
    if total == 0 {
        return [0.0, 0.0];
    }
    let total = total as f32;
    [sum.dot(to_goal.normalize()) / total, sum.length() / total]
}

/// One ray of [`rays_around`]: how far it reaches (cells) and the cells it walks, of them unknown.
struct Ray {
    reach: f32,
    walked: u32,
    unknown: u32,
}

/// [`OPENNESS_RAYS`] rays from `at`, evenly spaced from the +x axis, each with its unit direction,
/// walked cell by cell to [`OPENNESS_REACH`] or a known wall or the grid's edge.
fn rays_around(partial: &Grid<Cell>, at: Vec2) -> impl Iterator<Item = (Vec2, Ray)> + '_ {
    (0..OPENNESS_RAYS).map(move |k| {
        let angle = std::f32::consts::TAU * k as f32 / OPENNESS_RAYS as f32;
        let dir = Vec2::new(angle.cos(), angle.sin());
        let mut ray = Ray {
            reach: OPENNESS_REACH,
            walked: 0,
            unknown: 0,
        };
        for (x, y, t) in cells_along(at, dir) {
            if t >= OPENNESS_REACH {
                break;
            }
            match partial.get(x, y) {
                None | Some(Cell::Wall) => {
                    ray.reach = t;
                    break;
                }
                Some(cell) => {
                    ray.walked += 1;
                    ray.unknown += u32::from(*cell == Cell::Unknown);
                }
            }
        }
        (dir, ray)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn grid_with_walls(w: usize, h: usize, walls: &[(usize, usize)]) -> Grid<Cell> {
        let mut g = Grid::new(w, h, Cell::Unknown);
        for &(x, y) in walls {
            g[y * w + x] = Cell::Wall;
        }
        g
    }

    #[test]
    fn goal_sight_measures_the_way_to_the_first_wall_and_counts_walls_crossed() {
        let open = grid_with_walls(12, 5, &[]);
        let (from, goal) = (Vec2::new(1.5, 2.5), Vec2::new(9.5, 2.5));
        assert_eq!(goal_sight(&open, from, goal), [1.0, 0.0]);
        assert_eq!(goal_sight(&open, from, from), [1.0, 0.0]);
        assert_eq!(goal_sight(&open, Vec2::NAN, goal), [1.0, 0.0]);
        assert_eq!(goal_sight(&open, from, Vec2::INFINITY), [1.0, 0.0]);
        // A wall in column 5: entered 3.5 cells along a line 8 long.
        let one: Vec<_> = (0..5).map(|y| (5, y)).collect();
        assert_eq!(
            goal_sight(&grid_with_walls(12, 5, &one), from, goal),
            [0.4375, 0.1]
        );
        // Two columns side by side are one run; another column further on is a second.
        let mut two = one.clone();
        two.extend((0..5).map(|y| (6, y)));
        two.extend((0..5).map(|y| (8, y)));
        assert_eq!(
            goal_sight(&grid_with_walls(12, 5, &two), from, goal),
            [0.4375, 0.2]
        );
        // Counting stops at the cap.
        let many: Vec<_> = (1..12)
            .step_by(2)
            .flat_map(|x| (0..5).map(move |y| (x, y)))
            .collect();
        let capped = goal_sight(
            &grid_with_walls(12, 5, &many),
            Vec2::new(0.5, 2.5),
            Vec2::new(11.9, 2.5),
        );
        assert_eq!(capped[1], MAX_WALL_RUNS as f32 / 10.0);
        // From the goal's side: the third column comes first.
        let back = goal_sight(&grid_with_walls(12, 5, &two), goal, from);
        assert_eq!(back, [0.0625, 0.2]); // column 8 is entered at x = 9, 0.5 along
    }

    #[test]
    fn openness_measures_the_reach_and_the_unknown_around_a_point() {
        let close = |a: f32, b: f32| (a - b).abs() < 1e-5;
        // Unknown everywhere within reach: every ray walks its 30 cells, all unknown.
        let open = grid_with_walls(80, 80, &[]);
        let centre = Vec2::new(40.5, 40.5);
        assert_eq!(openness(&open, centre, 0), [0.0, 1.0, 1.0]);
        // The frontier's size: ln(1 + cells) / 5.
        assert!(close(openness(&open, centre, 19)[0], 20f32.ln() / 5.0));
        // The same point seen free: reach 1, nothing unknown.
        let mut seen = open.clone();
        seen.cells_mut().fill(Cell::Free(SemanticClass::Hallway));
        assert_eq!(openness(&seen, centre, 0), [0.0, 1.0, 0.0]);
        // Inside a closed 5 x 5 box of walls (cells 38..=42 free, walls at 37 and 43), a ray
        // reaches the wall it meets first: 2.5 cells along the axes, 2.5 / |cos| or / |sin| on
        // the others (the nearer of the two walls), each well under 30.
        let mut boxed = seen.clone();
        for i in 37..=43 {
            for (x, y) in [(i, 37), (i, 43), (37, i), (43, i)] {
                boxed[y * 80 + x] = Cell::Wall;
            }
        }
        let [_, reach, unknown] = openness(&boxed, centre, 0);
        let expected: f32 = (0..OPENNESS_RAYS)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / OPENNESS_RAYS as f32;
                2.5 / a.cos().abs().max(a.sin().abs())
            })
            .sum::<f32>()
            / (OPENNESS_RAYS as f32 * OPENNESS_REACH);
        assert!(close(reach, expected), "{reach} vs {expected}");
        assert_eq!(unknown, 0.0);
        // A box with one doorway in its right wall: the ray through it goes on into the unknown.
        let mut door = boxed.clone();
        door[40 * 80 + 43] = Cell::Unknown;
        let [_, wider, some_unknown] = openness(&door, centre, 0);
        let through = (30.0 - 2.5) / (OPENNESS_RAYS as f32 * OPENNESS_REACH);
        assert!(close(wider, expected + through), "{wider}");
        assert!(some_unknown > 0.0 && some_unknown < 1.0, "{some_unknown}");
        // The grid's edge stops a ray as a wall does; a non-finite point gives only the size.
        let corner = openness(&seen, Vec2::new(0.5, 0.5), 0)[1];
        assert!(corner < 0.5, "{corner}");
        assert_eq!(openness(&open, Vec2::NAN, 4)[1..], [0.0, 0.0]);
    }

    #[test]
    fn facing_points_from_a_node_to_the_unknown_against_the_goal() {
        let close =
            |a: [f32; 2], b: [f32; 2]| (a[0] - b[0]).abs() < 1e-5 && (a[1] - b[1]).abs() < 1e-5;
        let centre = Vec2::new(40.5, 40.5);
        let east = Vec2::new(70.5, 40.5);
        // Seen free all round: no unknown, nothing faced.
        let mut seen = grid_with_walls(80, 80, &[]);
        seen.cells_mut().fill(Cell::Free(SemanticClass::Hallway));
        assert_eq!(facing(&seen, centre, east), [0.0, 0.0]);
        // Unknown all round: every ray walks as many unknown cells as the opposite one.
        let open = grid_with_walls(80, 80, &[]);
        let [toward, strength] = facing(&open, centre, east);
        assert!(
            toward.abs() < 1e-5 && strength < 1e-5,
            "{toward} {strength}"
        );
        // A closed 5 x 5 box (cells 38..=42 free) whose one doorway, cell (43, 40), is unknown
        // and seen free beyond: only the ray along +x walks an unknown cell, one, so U = (1, 0)
        // and T = 1.
        let mut door = seen.clone();
        for i in 37..=43 {
            for (x, y) in [(i, 37), (i, 43), (37, i), (43, i)] {
                door[y * 80 + x] = Cell::Wall;
            }
        }
        door[40 * 80 + 43] = Cell::Unknown;
        assert!(close(facing(&door, centre, east), [1.0, 1.0]));
        assert!(close(
            facing(&door, centre, Vec2::new(10.5, 40.5)),
            [-1.0, 1.0]
        ));
        assert!(close(
            facing(&door, centre, Vec2::new(40.5, 75.5)),
            [0.0, 1.0]
        ));
        let half = std::f32::consts::FRAC_1_SQRT_2;
        assert!(close(
            facing(&door, centre, Vec2::new(60.5, 60.5)),
            [half, 1.0]
        ));
        // The unknown beyond a wall is not walked: the doorway walled, nothing is faced.
        door[40 * 80 + 43] = Cell::Wall;
        assert_eq!(facing(&door, centre, east), [0.0, 0.0]);
        // Unknown on the +x side only (x >= 41): U along +x, so towards the goal in the east it
        // is all of |U| / T, in the west minus it, to the north none of it.
        let mut half_plane = seen.clone();
        for y in 0..80 {
            for x in 41..80 {
                half_plane[y * 80 + x] = Cell::Unknown;
            }
        }
        let [toward, strength] = facing(&half_plane, centre, east);
        assert!(
            strength > 0.5 && (toward - strength).abs() < 1e-5,
            "{toward} {strength}"
        );
        let [west, _] = facing(&half_plane, centre, Vec2::new(10.5, 40.5));
        assert!((west + strength).abs() < 1e-5, "{west}");
        // (Mirrored rays may differ by a cell where they pass exact corners: hence 0.01.)
        let [north, _] = facing(&half_plane, centre, Vec2::new(40.5, 79.5));
        assert!(north.abs() < 0.01, "{north}");
        // At the goal, or at a point not finite: nothing faced.
        assert_eq!(facing(&half_plane, east, east), [0.0, 0.0]);
        assert_eq!(facing(&half_plane, Vec2::NAN, east), [0.0, 0.0]);
        assert_eq!(facing(&half_plane, centre, Vec2::INFINITY), [0.0, 0.0]);
    }

    #[test]
    fn no_openness_ray_passes_a_one_cell_diagonal_wall() {
        // A diagonal wall x = y, seen; everything else unknown. From below it (x > y), the cells
        // the rays walk are all below it, so the share unknown is 1 and no ray's reach exceeds
        // its distance to the wall along the ray.
        let n = 80;
        let walls: Vec<_> = (0..n).map(|i| (i, i)).collect();
        let g = grid_with_walls(n, n, &walls);
        let at = Vec2::new(50.5, 30.5);
        let [_, reach, unknown] = openness(&g, at, 0);
        assert_eq!(unknown, 1.0);
        // Rays pointing up-left (toward the wall) stop within sqrt(2) · 20 cells; the rest may
        // run 30: an upper bound that a leak through the diagonal would exceed.
        assert!(reach < 1.0, "{reach}");
        let mut inside_walls = 0;
        for k in 0..OPENNESS_RAYS {
            let a = std::f32::consts::TAU * k as f32 / OPENNESS_RAYS as f32;
            let dir = Vec2::new(a.cos(), a.sin());
            for (x, y, t) in cells_along(at, dir) {
                if t >= OPENNESS_REACH || g.get(x, y).is_none() {
                    break;
                }
                if x <= y {
                    assert_eq!(x, y, "ray {k} stepped over the wall to ({x}, {y})");
                    inside_walls += 1;
                    break;
                }
            }
        }
        assert!(inside_walls >= 4, "{inside_walls}");
    }

    #[test]
    fn no_line_crosses_a_one_cell_diagonal_wall_unseen() {
        // Walls on the diagonal x = y (and one beside it, x + y = 29): any segment from one side
        // to the other must meet one of its cells.
        let n = 30;
        let walls: Vec<_> = (0..n).map(|i| (i, i)).collect();
        let anti: Vec<_> = (0..n).map(|i| (i, n - 1 - i)).collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for (cells, side) in [
            (
                walls,
                Box::new(|p: Vec2| p.x.floor() > p.y.floor()) as Box<dyn Fn(Vec2) -> bool>,
            ),
            (
                anti,
                Box::new(move |p: Vec2| p.x.floor() + p.y.floor() > (n - 1) as f32),
            ),
        ] {
            let g = grid_with_walls(n, n, &cells);
            let mut crossed = 0;
            for _ in 0..2000 {
                let p = |rng: &mut rand_chacha::ChaCha8Rng| {
                    Vec2::new(
                        rng.random_range(0.0..n as f32),
                        rng.random_range(0.0..n as f32),
                    )
                };
                let (a, b) = (p(&mut rng), p(&mut rng));
                let wall = |q: Vec2| matches!(g.get(q.x as i64, q.y as i64), Some(Cell::Wall));
                if wall(a) || wall(b) || side(a) == side(b) {
                    continue;
                }
                crossed += 1;
                let [clear, runs] = goal_sight(&g, a, b);
                assert!(runs >= 0.1 && clear < 1.0, "{a} → {b}: {clear}, {runs}");
            }
            assert!(crossed > 500, "{crossed}");
        }
    }
}
