//! The oracle: subgoal properties read from the true map — the training labels of paper §IV-C,
//! and an estimator with perfect predictions.
//!
//! For a subgoal, flood the true map (inflated like the robot's planning map) from its frontier
//! cells through every free cell the robot cannot already reach through known space: unknown
//! cells, and observed cells cut off from the robot (a room seen through a door before the door
//! itself, the goal glimpsed along a thin line of sight):
//! - `ps` = 1 if the goal is reached this way (a path that leaves known space at this frontier),
//!   else 0; 0 for every subgoal when the goal is reachable through known space;
//! - `rs` = that path's length, cells (0 when `ps` = 0);
//! - `re` = twice the distance to the farthest cell reached: the round trip it takes to
//!   learn that the region beyond is a dead end.
//!
//! Classification weights ([`class_weights`]): the subgoals of one step are weighted so that
//! positives and negatives carry equal total weight (each class's weight is
//! `n / (2 · n_class)`), as LSP (Stein et al. 2018) balances its rare positive labels.

use super::{EstimateError, EstimatorInput, SubgoalEstimator, SubgoalProperties};
use crate::env::{Cell, World};
use crate::grid::distance::{to_cells, DistanceMapper, UNREACHABLE};
use crate::grid::inflate::Inflation;
use crate::grid::Grid;

/// Perfect subgoal properties from the true map.
pub struct OracleEstimator {
    truth: Grid<Cell>,
    inflation: Inflation,
    goal_cell: usize,
    mapper: DistanceMapper,
    /// Per cell: the robot reaches it through known space (the last [`Self::labels`] call).
    in_known_reach: Vec<bool>,
    invert: bool,
    last: Option<LastLabels>,
}

/// The question [`OracleEstimator::labels`] answered last, and its answer.
struct LastLabels {
    partial: Vec<Cell>,
    /// Where the robot reached through known space: drivable and inside it, the robot would
    /// reach the same cells again (the cells of one connected part of the same map).
    reach: Vec<bool>,
    subgoal_cells: Vec<Vec<usize>>,
    labels: Vec<SubgoalProperties>,
}

impl OracleEstimator {
    /// The oracle of `world` for a robot of radius `inflation_m` metres.
    pub fn new(world: &World, inflation_m: f32) -> Self {
        Self {
            truth: world.grid.clone(),
            inflation: world.inflation(inflation_m),
            goal_cell: world.grid.index_of_point(world.goal).unwrap_or(0),
            mapper: DistanceMapper::new(),
            in_known_reach: Vec::new(),
            invert: false,
            last: None,
        }
    }

    /// An adversary: the oracle with `ps` flipped (1 exactly on dead ends, 0 on the way to the goal).
    pub fn inverted(world: &World, inflation_m: f32) -> Self {
        Self {
            invert: true,
            ..Self::new(world, inflation_m)
        }
    }

    /// Whether the robot of `input` reaches the goal through known space (LSP then drives
    /// straight to it and asks no estimator).
    pub fn goal_in_known_reach(&mut self, input: &EstimatorInput) -> bool {
        self.update_known_reach(input);
        self.in_known_reach[self.goal_cell]
    }

    /// The labels of every subgoal of `input` (see the module documentation).
    pub fn labels(&mut self, input: &EstimatorInput) -> Vec<SubgoalProperties> {
        // A robot driving through space it has seen asks the same question again: the same map,
        // the same subgoals, itself in the same drivable part of the map.
        let robot = input.partial.index_of_point(input.robot.position);
        let drivable = robot.filter(|&r| {
            input.partial[r].is_free() && (!self.inflation.is_blocked(r) || r == self.goal_cell)
        });
        if let (Some(last), Some(r)) = (&self.last, drivable) {
            if last.reach[r]
                && last.partial == input.partial.cells()
                && last
                    .subgoal_cells
                    .iter()
                    .eq(input.subgoals.iter().map(|s| &s.cells))
            {
                return last.labels.clone();
            }
        }
        let labels = self.fresh_labels(input);
        self.last = drivable.map(|_| LastLabels {
            partial: input.partial.cells().to_vec(),
            reach: self.in_known_reach.clone(),
            subgoal_cells: input.subgoals.iter().map(|s| s.cells.clone()).collect(),
            labels: labels.clone(),
        });
        labels
    }

    fn fresh_labels(&mut self, input: &EstimatorInput) -> Vec<SubgoalProperties> {
        self.update_known_reach(input);
        let (w, h) = (self.truth.width(), self.truth.height());
        let (truth, inflation, goal, reach) = (
            &self.truth,
            &self.inflation,
            self.goal_cell,
            &self.in_known_reach,
        );
        let goal_in_reach = reach[goal];
        let beyond =
            |i: usize| !reach[i] && truth[i].is_free() && (!inflation.is_blocked(i) || i == goal);
        input
            .subgoals
            .iter()
            .map(|s| {
                let sources: Vec<usize> = s
                    .cells
                    .iter()
                    .copied()
                    .filter(|&c| truth[c].is_free())
                    .collect();
                let to_goal = self.mapper.distance_field(w, h, beyond, &sources)[goal];
                let farthest = self.mapper.farthest_reached().unwrap_or(0);
                let reached = to_goal != UNREACHABLE && !goal_in_reach;
                SubgoalProperties {
                    ps: if reached { 1.0 } else { 0.0 },
                    rs: if reached {
                        to_cells(to_goal) as f32
                    } else {
                        0.0
                    },
                    re: 2.0 * to_cells(farthest) as f32,
                }
            })
            .collect()
    }

    /// Floods the observed free cells the inflated robot can drive through from its cell.
    fn update_known_reach(&mut self, input: &EstimatorInput) {
        let (w, h) = (self.truth.width(), self.truth.height());
        let (partial, inflation, goal) = (input.partial, &self.inflation, self.goal_cell);
        let drivable = |i: usize| partial[i].is_free() && (!inflation.is_blocked(i) || i == goal);
        let robot: Vec<usize> = partial
            .index_of_point(input.robot.position)
            .into_iter()
            .collect();
        let field = self.mapper.distance_field(w, h, drivable, &robot);
        self.in_known_reach.clear();
        self.in_known_reach
            .extend(field.iter().map(|&d| d != UNREACHABLE));
    }
}

impl SubgoalEstimator for OracleEstimator {
    fn name(&self) -> &'static str {
        if self.invert {
            "inverted-oracle"
        } else {
            "oracle"
        }
    }
    fn estimate(
        &mut self,
        input: &EstimatorInput,
    ) -> Result<Vec<SubgoalProperties>, EstimateError> {
        let mut labels = self.labels(input);
        if self.invert {
            for l in &mut labels {
                l.ps = 1.0 - l.ps;
            }
        }
        Ok(labels)
    }
}

/// Per-subgoal weights for the `ps` classification loss: positives and negatives of one step
/// get equal total weight, each class `n / (2 · n_class)`; all 1 when one class is absent.
///
/// ```
/// use lsp_gnn::estimate::oracle::class_weights;
/// assert_eq!(class_weights(&[1.0, 0.0, 0.0, 0.0]), vec![2.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0]);
/// assert_eq!(class_weights(&[0.0, 0.0]), vec![1.0, 1.0]);
/// ```
pub fn class_weights(ps_labels: &[f32]) -> Vec<f32> {
    let n = ps_labels.len() as f32;
    let positives = ps_labels.iter().filter(|&&p| p >= 0.5).count() as f32;
    let negatives = n - positives;
    if positives == 0.0 || negatives == 0.0 {
        return vec![1.0; ps_labels.len()];
    }
    ps_labels
        .iter()
        .map(|&p| {
            if p >= 0.5 {
                n / (2.0 * positives)
            } else {
                n / (2.0 * negatives)
            }
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::env::map_json::char_cell;
    use crate::env::Pose;
    use crate::frontier::{Subgoal, SubgoalTracker};
    use glam::Vec2;
    use std::ops::RangeInclusive;

    /// The corridor of these tests: 3 wide, columns 2..=22; the goal at column 19.
    const CORRIDOR: [&str; 5] = [
        "#######################",
        "##.....................",
        "##.....................",
        "##.....................",
        "#######################",
    ];

    /// A true map, what the robot has seen of it (whole columns) and the subgoals there.
    pub(crate) struct Scene {
        pub world: World,
        pub partial: Grid<Cell>,
        pub subgoals: Vec<Subgoal>,
    }

    impl Scene {
        /// `rows` (map characters), the robot at cell `robot` and the goal at cell `goal`,
        /// the robot having seen the columns `seen` of every row.
        pub fn new(
            rows: &[&str],
            robot: (usize, usize),
            goal: (usize, usize),
            seen: RangeInclusive<usize>,
        ) -> Self {
            let cells = rows
                .iter()
                .flat_map(|r| r.chars().map(|c| char_cell(c).unwrap()))
                .collect();
            let truth = Grid::from_cells(rows[0].len(), rows.len(), cells).unwrap();
            let centre = |(x, y): (usize, usize)| Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let partial = Grid::new(truth.width(), truth.height(), Cell::Unknown);
            let mut scene = Self {
                world: World {
                    grid: truth,
                    resolution: 0.4,
                    start: Pose::at(centre(robot)),
                    goal: centre(goal),
                },
                partial,
                subgoals: Vec::new(),
            };
            scene.reveal(seen);
            scene
        }

        /// Shows the robot the columns `columns` of every row and finds the subgoals again.
        pub fn reveal(&mut self, columns: RangeInclusive<usize>) {
            let w = self.partial.width();
            for y in 0..self.partial.height() {
                for x in columns.clone() {
                    self.partial[y * w + x] = self.world.grid[y * w + x];
                }
            }
            let partial = &self.partial;
            let robot = partial.index_of_point(self.world.start.position).unwrap();
            let field = DistanceMapper::new()
                .distance_field(w, partial.height(), |i| partial[i].is_free(), &[robot])
                .to_vec();
            self.subgoals = SubgoalTracker::new().update(partial, &field, |i| partial[i].is_free());
        }

        /// The estimators' question for the robot at its start.
        pub fn input(&self) -> EstimatorInput<'_> {
            self.input_at(&self.partial, self.world.start.position)
        }

        /// The question for the robot at `robot` on `partial`, with this scene's subgoals.
        pub fn input_at<'a>(&'a self, partial: &'a Grid<Cell>, robot: Vec2) -> EstimatorInput<'a> {
            EstimatorInput {
                partial,
                robot: Pose::at(robot),
                goal: self.world.goal,
                subgoals: &self.subgoals,
                resolution: self.world.resolution,
                frontier: None,
            }
        }

        /// The indices of the subgoals left and right of the robot (two of them).
        pub fn left_right(&self) -> (usize, usize) {
            assert_eq!(self.subgoals.len(), 2);
            let left = usize::from(self.subgoals[0].point.x > self.world.start.position.x);
            (left, 1 - left)
        }
    }

    #[test]
    fn labels_of_a_corridor_with_a_dead_end_and_the_goal() {
        // The robot has seen the middle (columns 7..=13). Left of it a dead end 6 cells deep,
        // right of it 7 cells to the goal at column 19.
        let scene = Scene::new(&CORRIDOR, (10, 2), (19, 2), 7..=13);
        let (left, right) = scene.left_right();
        // A robot of radius 0.3 m (0.75 cells) fits through the 3-wide corridor anywhere.
        let mut oracle = OracleEstimator::new(&scene.world, 0.3);
        let input = scene.input();
        let labels = oracle.labels(&input);
        assert_eq!(labels[left].ps, 0.0);
        // From the left frontier (column 6) the farthest unknown cell is column 2: 4 cells.
        assert!((labels[left].re - 8.0).abs() < 1e-4, "{:?}", labels[left]);
        assert_eq!(labels[right].ps, 1.0);
        // From the right frontier (column 14, row 2) straight to the goal at column 19: 5 cells.
        assert!((labels[right].rs - 5.0).abs() < 1e-4, "{:?}", labels[right]);
        let flipped = OracleEstimator::inverted(&scene.world, 0.3)
            .estimate(&input)
            .unwrap();
        assert_eq!((flipped[left].ps, flipped[right].ps), (1.0, 0.0));
    }

    #[test]
    fn a_goal_seen_beyond_unknown_cells_is_behind_the_frontier_that_leads_there() {
        // Besides the middle (columns 7..=13) the robot has glimpsed columns 17..=20 around the
        // goal (column 19), cut off by unknown columns 14..=16.
        let mut scene = Scene::new(&CORRIDOR, (10, 2), (19, 2), 7..=13);
        scene.reveal(17..=20);
        let (left, right) = scene.left_right();
        let mut oracle = OracleEstimator::new(&scene.world, 0.3);
        assert!(!oracle.goal_in_known_reach(&scene.input()));
        let labels = oracle.labels(&scene.input());
        assert_eq!(
            (labels[left].ps, labels[right].ps),
            (0.0, 1.0),
            "{labels:?}"
        );
        // Through the unknown gap and the glimpsed cells: column 14 to column 19, 5 cells.
        assert!((labels[right].rs - 5.0).abs() < 1e-4, "{:?}", labels[right]);
        // The farthest cell beyond the right frontier is the corridor's end, column 22: 8 cells.
        assert!(
            (labels[right].re - 16.0).abs() < 1e-4,
            "{:?}",
            labels[right]
        );

        // Once the gap is seen, the goal is in known reach and no subgoal leads to it.
        scene.reveal(14..=16);
        assert!(oracle.goal_in_known_reach(&scene.input()));
        assert!(oracle.labels(&scene.input()).iter().all(|l| l.ps == 0.0));
    }

    #[test]
    fn a_repeated_question_gets_the_same_labels_and_a_changed_map_new_ones() {
        // The robot seeing columns 7..=13.
        let scene = Scene::new(&CORRIDOR, (10, 2), (19, 2), 7..=13);
        let world = &scene.world;
        let mut oracle = OracleEstimator::new(world, 0.3);
        let ask = |oracle: &mut OracleEstimator, partial: &Grid<Cell>, at: Vec2| {
            oracle.labels(&scene.input_at(partial, at))
        };
        let partial = &scene.partial;
        let first = ask(&mut oracle, partial, world.start.position);
        assert!(first.iter().any(|l| l.ps == 1.0));
        // The robot moved within what it has seen: the answer a fresh oracle gives.
        let moved = Vec2::new(8.5, 1.5);
        assert_eq!(
            ask(&mut oracle, partial, moved),
            ask(&mut OracleEstimator::new(world, 0.3), partial, moved)
        );
        assert_eq!(ask(&mut oracle, partial, moved), first);
        // The same subgoals on a map where the goal is in known reach: every ps is 0 now.
        let (w, h) = (partial.width(), partial.height());
        let mut seen = partial.clone();
        for y in 0..h {
            for x in 14..w {
                seen[y * w + x] = world.grid[y * w + x];
            }
        }
        let changed = ask(&mut oracle, &seen, moved);
        assert!(changed.iter().all(|l| l.ps == 0.0), "{changed:?}");
        assert_eq!(
            changed,
            ask(&mut OracleEstimator::new(world, 0.3), &seen, moved)
        );
    }
}
