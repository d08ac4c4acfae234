//! The Optimistic planner (the paper's non-learned baseline): unknown space is assumed free; the
//! robot follows the shortest such path to the goal and replans as walls appear.

use super::route::route;
use super::{Observation, Plan, PlanError, Planner};
use crate::env::{Cell, World};
use crate::grid::distance::DistanceMapper;
use crate::grid::incremental::IncrementalField;
use crate::grid::inflate::Inflation;
use crate::sim::SimConfig;

/// Optimistic's route to the goal through every cell the inflated walls leave open, unknown
/// space included: the goal field is kept between steps and repaired around the cells the
/// inflation newly blocks (walls are only ever added to a partial map, so inflation only grows).
#[derive(Debug, Default)]
pub struct OptimisticRoute {
    goal_field: IncrementalField,
    newly_blocked: Vec<usize>,
}

impl OptimisticRoute {
    /// No field yet: the first route searches afresh.
    pub fn new() -> Self {
        Self::default()
    }

    /// Walls `cells` join `inflation`; the cells that blocks are noted for the next repair.
    pub fn add_walls(&mut self, inflation: &mut Inflation, cells: impl IntoIterator<Item = usize>) {
        for cell in cells {
            inflation.add_obstacle_reporting(cell, |b| self.newly_blocked.push(b));
        }
    }

    /// Distances to the goal from the last route's field (empty before the first route).
    pub fn goal_distances(&self) -> &[u32] {
        self.goal_field.distances()
    }

    /// Notes that the inflation blocked `cell` (for callers that add walls themselves).
    pub fn note_blocked(&mut self, cell: usize) {
        self.newly_blocked.push(cell);
    }

    /// The route from `robot` to `goal_cell` (the goal itself always passable); `is_wall` marks
    /// true obstacles, for escaping an inflated zone within `radius` cells. Every cell the
    /// inflation blocked since the last call must have been noted.
    #[allow(clippy::too_many_arguments)] // the grid's shape, the masks and the scratch space, as `route`
    pub fn route(
        &mut self,
        inflation: &Inflation,
        goal_cell: usize,
        width: usize,
        height: usize,
        is_wall: impl Fn(usize) -> bool,
        robot: usize,
        radius: f32,
        scratch: &mut DistanceMapper,
    ) -> Option<Vec<usize>> {
        let passable = |i: usize| !inflation.is_blocked(i) || i == goal_cell;
        // The descent from the robot reads only cells nearer than it, so the path is the one a
        // search stopped at the robot's cell gives.
        let field =
            self.goal_field
                .field_closing(width, height, passable, goal_cell, &self.newly_blocked);
        self.newly_blocked.clear();
        route(
            field, width, height, passable, is_wall, robot, radius, scratch,
        )
    }
}

/// Shortest path through known-free and unknown space, replanned every step.
pub struct OptimisticPlanner {
    width: usize,
    height: usize,
    radius: f32,
    inflation: Inflation,
    goal_cell: usize,
    way: OptimisticRoute,
    scratch: DistanceMapper,
}

impl OptimisticPlanner {
    /// A planner that knows nothing yet about `world`'s walls (only its size and goal).
    pub fn new(world: &World, config: &SimConfig) -> Self {
        let (width, height) = (world.grid.width(), world.grid.height());
        let radius = config.inflation_m / world.resolution;
        Self {
            width,
            height,
            radius,
            inflation: Inflation::new(width, height, radius),
            goal_cell: world.grid.index_of_point(world.goal).unwrap_or(0),
            way: OptimisticRoute::new(),
            scratch: DistanceMapper::new(),
        }
    }
}

impl Planner for OptimisticPlanner {
    fn name(&self) -> &'static str {
        "optimistic"
    }

    fn plan(&mut self, observation: &Observation) -> Result<Plan, PlanError> {
        let partial = &observation.partial.grid;
        let p = observation.robot.position;
        let robot = observation.robot_cell()?;
        self.way
            .add_walls(&mut self.inflation, observation.partial.revealed_walls());
        self.way
            .route(
                &self.inflation,
                self.goal_cell,
                self.width,
                self.height,
                |i| partial[i] == Cell::Wall,
                robot,
                self.radius,
                &mut self.scratch,
            )
            .map(|path| Plan { path })
            .ok_or(PlanError::NoPath {
                planner: "optimistic",
                x: p.x,
                y: p.y,
            })
    }
}
