//! The Known planner: plans on the true map, so its cost is the shortest path (the lower bound).

use super::route::route;
use super::{Observation, Plan, PlanError, Planner};
use crate::env::World;
use crate::grid::distance::DistanceMapper;
use crate::grid::inflate::Inflation;
use crate::sim::SimConfig;

/// Follows the true map's shortest path to the goal.
pub struct KnownPlanner {
    width: usize,
    height: usize,
    walls: Vec<bool>,
    inflation: Inflation,
    goal_field: Vec<u32>,
    goal_cell: usize,
    escape_radius: f32,
    scratch: DistanceMapper,
}

impl KnownPlanner {
    /// Precomputes the goal's distance field on the inflated true map.
    pub fn new(world: &World, config: &SimConfig) -> Self {
        let (width, height) = (world.grid.width(), world.grid.height());
        let inflation = world.inflation(config.inflation_m);
        let goal_cell = world.grid.index_of_point(world.goal).unwrap_or(0);
        let mut mapper = DistanceMapper::new();
        let goal_field = mapper
            .distance_field(
                width,
                height,
                |i| !inflation.is_blocked(i) || i == goal_cell,
                &[goal_cell],
            )
            .to_vec();
        Self {
            width,
            height,
            walls: world.grid.cells().iter().map(|c| !c.is_free()).collect(),
            inflation,
            goal_field,
            goal_cell,
            escape_radius: config.inflation_m / world.resolution,
            scratch: mapper,
        }
    }
}

impl Planner for KnownPlanner {
    fn name(&self) -> &'static str {
        "known"
    }

    fn plan(&mut self, observation: &Observation) -> Result<Plan, PlanError> {
        let p = observation.robot.position;
        let robot = observation.robot_cell()?;
        let (inflation, goal_cell, walls) = (&self.inflation, self.goal_cell, &self.walls);
        route(
            &self.goal_field,
            self.width,
            self.height,
            |i| !inflation.is_blocked(i) || i == goal_cell,
            |i| walls[i],
            robot,
            self.escape_radius,
            &mut self.scratch,
        )
        .map(|path| Plan { path })
        .ok_or(PlanError::NoPath {
            planner: "known",
            x: p.x,
            y: p.y,
        })
    }
}
