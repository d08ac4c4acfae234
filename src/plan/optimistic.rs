//! The Optimistic planner (the paper's non-learned baseline): unknown space is assumed free; the
//! robot follows the shortest such path to the goal and replans as walls appear.

use super::route::route;
use super::{Observation, Plan, PlanError, Planner};
use crate::env::{Cell, World};
use crate::grid::distance::DistanceMapper;
use crate::grid::incremental::IncrementalField;
use crate::grid::inflate::Inflation;
use crate::sim::SimConfig;

/// Shortest path through known-free and unknown space, replanned every step.
pub struct OptimisticPlanner {
    width: usize,
    height: usize,
    radius: f32,
    inflation: Inflation,
    goal_cell: usize,
    goal_field: IncrementalField,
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
            goal_field: IncrementalField::new(),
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
        // Walls are only ever added to a partial map, so inflation can grow incrementally.
        for cell in observation.partial.revealed_walls() {
            self.inflation.add_obstacle(cell);
        }
        let (inflation, goal_cell) = (&self.inflation, self.goal_cell);
        let passable = |i: usize| !inflation.is_blocked(i) || i == goal_cell;
        // The whole field, kept between steps and repaired where new walls cut paths (inflation
        // only grows). The descent from the robot reads only cells nearer than it, so the path
        // is the one a search stopped at the robot's cell gives.
        let field = self.goal_field.field_over(
            self.width,
            self.height,
            inflation.blocked(),
            |i, &blocked| !blocked || i == goal_cell,
            goal_cell,
        );
        route(
            field,
            self.width,
            self.height,
            passable,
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
