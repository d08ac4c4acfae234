//! One trial: a planner drives the simulated robot from start to goal. Each step the robot
//! plans on what it has seen, moves a fixed distance along the plan, and observes.

use crate::env::{Cell, EnvKind, Pose, World, WorldError};
use crate::graph::skeleton::thin;
use crate::grid::distance::{DistanceMapper, UNREACHABLE};
use crate::plan::{Models, Observation, Plan, PlanError, Planner, PlannerKind};
use crate::sim::{PartialMap, SimConfig};
use crate::timing::{Stage, StageTimes, Stopwatch};
use glam::Vec2;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Where a trial stands.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "status", content = "reason")]
pub enum TrialStatus {
    /// Still going.
    Running,
    /// Reached the goal.
    Succeeded,
    /// Stopped without reaching the goal; the reason says why.
    Failed(String),
}

/// Why a trial could not start.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TrialError {
    /// The world is not valid for this robot.
    #[error(transparent)]
    World(#[from] WorldError),
    /// A configuration field is out of range.
    #[error("configuration: {0}")]
    Config(String),
    /// The planner could not be built (e.g. no model for this environment).
    #[error("planner: {0}")]
    Planner(String),
}

/// Summary numbers of a trial so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialStats {
    /// Steps taken.
    pub steps: u32,
    /// Distance travelled, cells.
    pub cost_cells: f64,
    /// Distance travelled, metres.
    pub cost_m: f64,
    /// True once the trial has ended (success or failure).
    pub done: bool,
    /// True if the goal was reached.
    pub success: bool,
    /// Why the trial failed, if it did.
    pub failure: Option<String>,
    /// The known shortest path, cells (the budget grows with it).
    pub shortest_path_cells: f64,
    /// The travel budget, cells: [`SimConfig::budget_factor`] × the shortest path plus
    /// [`BUDGET_TOURS`] depth-first tours of the floor ([`tour_cells`]).
    pub budget_cells: f64,
    /// Plans whose predictions were unusable (and so explored without them).
    pub estimate_failures: u32,
    /// The latest reason a plan's predictions were unusable.
    pub estimate_error: Option<String>,
}

/// Floor tours in the travel budget, beyond [`SimConfig::budget_factor`] × the shortest path:
/// with useless predictions LSP may have to see the whole floor before the goal, and on a large
/// floor that is more than any fixed multiple of a short path.
pub const BUDGET_TOURS: f64 = 2.0;

/// A depth-first tour of the floor, cells: twice the length (cells) of the skeleton of the free
/// space the inflated robot can reach from the goal. Driving it passes every corridor and room.
pub fn tour_cells(world: &World, inflation_m: f32) -> f64 {
    let (w, h) = (world.grid.width(), world.grid.height());
    let inflation = world.inflation(inflation_m);
    let Some(goal) = world.grid.index_of_point(world.goal) else {
        return 0.0;
    };
    let mut mapper = DistanceMapper::new();
    let field = mapper.distance_field(w, h, |i| !inflation.is_blocked(i) || i == goal, &[goal]);
    let mut reachable: Vec<bool> = field.iter().map(|&d| d != UNREACHABLE).collect();
    thin(&mut reachable, w, h);
    2.0 * reachable.iter().filter(|&&r| r).count() as f64
}

/// A running trial.
pub struct Trial {
    world: World,
    config: SimConfig,
    planner: Box<dyn Planner>,
    partial: PartialMap,
    pose: Pose,
    trajectory: Vec<Vec2>,
    cost_cells: f64,
    steps: u32,
    status: TrialStatus,
    shortest_path_cells: f64,
    tour_cells: f64,
    last_plan: Plan,
    stage_times: Option<StageTimes>,
    estimate_failures: u32,
    estimate_error: Option<String>,
}

impl Trial {
    /// Validates `world` for the robot, builds the planner and takes the first observation.
    pub fn new(world: World, kind: PlannerKind, config: SimConfig) -> Result<Trial, TrialError> {
        Self::in_env(world, kind, config, None)
    }

    /// Like [`Trial::new`] for a world of environment `env` (learned planners pick its model).
    pub fn in_env(
        world: World,
        kind: PlannerKind,
        config: SimConfig,
        env: Option<EnvKind>,
    ) -> Result<Trial, TrialError> {
        Self::with_models(world, kind, config, env, &Models::default())
    }

    /// Like [`Trial::in_env`], learned planners using `models` where given.
    pub fn with_models(
        world: World,
        kind: PlannerKind,
        config: SimConfig,
        env: Option<EnvKind>,
        models: &Models,
    ) -> Result<Trial, TrialError> {
        config.validate().map_err(TrialError::Config)?;
        world.validate(config.inflation_m)?;
        let planner = kind
            .build_with(&world, &config, env, models)
            .map_err(TrialError::Planner)?;
        Self::with_planner(world, planner, config)
    }

    /// Like [`Trial::new`] with a planner built by the caller.
    pub fn with_planner(
        world: World,
        planner: Box<dyn Planner>,
        config: SimConfig,
    ) -> Result<Trial, TrialError> {
        config.validate().map_err(TrialError::Config)?;
        let shortest_path_cells = world.validate(config.inflation_m)?;
        let tour_cells = tour_cells(&world, config.inflation_m);
        let mut partial = PartialMap::new(&world);
        partial.observe(&world, world.start.position, &config);
        Ok(Trial {
            pose: world.start,
            trajectory: vec![world.start.position],
            world,
            config,
            planner,
            partial,
            cost_cells: 0.0,
            steps: 0,
            status: TrialStatus::Running,
            shortest_path_cells,
            tour_cells,
            last_plan: Plan::default(),
            stage_times: None,
            estimate_failures: 0,
            estimate_error: None,
        })
    }

    /// The true map.
    pub fn world(&self) -> &World {
        &self.world
    }
    /// What the robot has seen.
    pub fn partial(&self) -> &PartialMap {
        &self.partial
    }
    /// The robot's pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }
    /// Positions visited, the start first.
    pub fn trajectory(&self) -> &[Vec2] {
        &self.trajectory
    }
    /// The plan of the last step.
    pub fn last_plan(&self) -> &Plan {
        &self.last_plan
    }
    /// The subgoals of the last plan with their estimates (empty for planners without them).
    pub fn subgoals(&self) -> &[crate::plan::SubgoalView] {
        self.planner.subgoals()
    }
    /// The graph the planner's estimator read at its last plan (LSP-GNN; none for the others).
    pub fn planner_graph(&self) -> Option<&crate::graph::Graph> {
        self.planner.graph()
    }

    /// Why the planner chose its last target (LSP planners; none for the others).
    pub fn explanation(&self) -> Option<crate::plan::Explanation> {
        self.planner.explanation()
    }

    /// Has `estimator` predict the same subgoals beside the planner's own from the next step
    /// on ([`crate::plan::SubgoalView::second_opinion`]); an error for planners without subgoals.
    pub fn set_second_opinion(
        &mut self,
        estimator: Box<dyn crate::estimate::SubgoalEstimator>,
    ) -> Result<(), String> {
        self.planner.set_second_opinion(estimator)
    }

    /// The planner's name.
    pub fn planner_name(&self) -> &'static str {
        self.planner.name()
    }
    /// Where the trial stands.
    pub fn status(&self) -> &TrialStatus {
        &self.status
    }
    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Summary numbers so far.
    pub fn stats(&self) -> TrialStats {
        TrialStats {
            steps: self.steps,
            cost_cells: self.cost_cells,
            cost_m: self.cost_cells * self.world.resolution as f64,
            done: self.status != TrialStatus::Running,
            success: self.status == TrialStatus::Succeeded,
            failure: match &self.status {
                TrialStatus::Failed(reason) => Some(reason.clone()),
                _ => None,
            },
            shortest_path_cells: self.shortest_path_cells,
            budget_cells: self.budget_cells(),
            estimate_failures: self.estimate_failures,
            estimate_error: self.estimate_error.clone(),
        }
    }

    fn step_cells(&self) -> f32 {
        self.config.step_m / self.world.resolution
    }

    fn budget_cells(&self) -> f64 {
        self.config.budget_factor * self.shortest_path_cells.max(1.0)
            + BUDGET_TOURS * self.tour_cells
    }

    /// Milliseconds per stage of the last step, if it planned (not before the first step, nor
    /// for the last move straight onto the goal).
    pub fn stage_times(&self) -> Option<&StageTimes> {
        self.stage_times.as_ref()
    }

    /// Plans, moves one step and observes. Does nothing once the trial has ended.
    pub fn step(&mut self) -> &TrialStatus {
        self.stage_times = None;
        if self.status != TrialStatus::Running {
            return &self.status;
        }
        let step = self.step_cells();
        let position = self.pose.position;
        if position.distance(self.world.goal) <= step
            && self.segment_is_free(position, self.world.goal)
        {
            self.move_to(self.world.goal);
            self.steps += 1;
            self.status = TrialStatus::Succeeded;
            return &self.status;
        }
        let mut clock = Stopwatch::start();
        let mut times = StageTimes::default();
        let observation = Observation {
            partial: &self.partial,
            robot: self.pose,
            goal: self.world.goal,
            resolution: self.world.resolution,
        };
        let planned = self.planner.plan(&observation);
        if let Some(error) = self.planner.estimate_error() {
            self.estimate_failures += 1;
            self.estimate_error = Some(error.to_string());
        }
        let planner_times = self.planner.stage_times();
        times.merge(&planner_times);
        times.add(Stage::Motion, clock.lap() - planner_times.total());
        match planned {
            Ok(plan) => self.last_plan = plan,
            Err(e @ (PlanError::NoPath { .. } | PlanError::RobotOutside { .. })) => {
                self.status = TrialStatus::Failed(e.to_string());
                return &self.status;
            }
        }
        let moved = self.follow_plan(step);
        self.steps += 1;
        clock.lap_into(&mut times, Stage::Motion);
        self.partial
            .observe(&self.world, self.pose.position, &self.config);
        clock.lap_into(&mut times, Stage::Observe);
        self.stage_times = Some(times);
        if !moved {
            self.status = TrialStatus::Failed(format!(
                "the {} planner gave no move at ({:.1}, {:.1})",
                self.planner.name(),
                self.pose.position.x,
                self.pose.position.y
            ));
        } else if self.steps as f64 > 2.0 * self.budget_cells() / step as f64 + 100.0 {
            self.status =
                TrialStatus::Failed(format!("step limit exceeded after {} steps", self.steps));
        } else if self.cost_cells > self.budget_cells() {
            self.status = TrialStatus::Failed(format!(
                "travel budget exceeded: {:.1} cells travelled, budget {:.1} ({}× the shortest path {:.1} + {}× a tour of the floor, {:.1})",
                self.cost_cells,
                self.budget_cells(),
                self.config.budget_factor,
                self.shortest_path_cells,
                BUDGET_TOURS,
                self.tour_cells
            ));
        }
        &self.status
    }

    /// Steps until the trial ends; returns the final stats.
    pub fn run(&mut self) -> TrialStats {
        while self.status == TrialStatus::Running {
            self.step();
        }
        self.stats()
    }

    /// Moves up to `distance` cells along the last plan's cell centres. False if it could not move.
    fn follow_plan(&mut self, distance: f32) -> bool {
        let mut remaining = distance;
        let mut moved = false;
        let waypoints: Vec<Vec2> = self
            .last_plan
            .path
            .iter()
            .skip(1)
            .map(|&c| self.world.grid.center(c))
            .collect();
        for target in waypoints {
            if remaining <= 1e-6 {
                break;
            }
            let from = self.pose.position;
            let gap = from.distance(target);
            let to = if gap <= remaining {
                target
            } else {
                from + (target - from) * (remaining / gap)
            };
            if !self.segment_is_free(from, to) {
                break; // never drive through a true wall, whatever the planner believes
            }
            remaining -= from.distance(to);
            moved |= to != from;
            self.move_to(to);
        }
        moved
    }

    fn move_to(&mut self, to: Vec2) {
        let from = self.pose.position;
        let d = to - from;
        if d != Vec2::ZERO {
            self.pose.heading = libm::atan2f(d.y, d.x);
        }
        self.cost_cells += from.distance(to) as f64;
        self.pose.position = to;
        self.trajectory.push(to);
    }

    /// True when the straight segment crosses no wall of the true map (sampled every 0.1 cell).
    fn segment_is_free(&self, from: Vec2, to: Vec2) -> bool {
        let samples = ((from.distance(to) * 10.0).ceil() as usize).max(1);
        (0..=samples).all(|k| {
            let p = from + (to - from) * (k as f32 / samples as f32);
            self.world
                .grid
                .index_of_point(p)
                .is_some_and(|i| self.world.grid[i] != Cell::Wall)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::map_json::char_cell;
    use crate::grid::Grid;

    fn world(rows: &[&str], start: Vec2, goal: Vec2) -> World {
        let cells = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| char_cell(c).unwrap()))
            .collect();
        let grid = Grid::from_cells(rows[0].len(), rows.len(), cells).unwrap();
        World {
            grid,
            resolution: 0.4,
            start: Pose::at(start),
            goal,
        }
    }

    #[test]
    fn the_tour_of_a_t_shaped_corridor_drives_each_branch_twice() {
        // A 3-wide corridor of 20 cells (columns 1..=20) with a 3-wide branch of 8 cells up from
        // its middle; the robot (radius 0.3 m = 0.75 cells) fits anywhere.
        let mut rows = vec!["######################".to_string(); 13];
        for row in rows.iter_mut().skip(1).take(8) {
            row.replace_range(10..13, "...");
        }
        for row in rows.iter_mut().skip(9).take(3) {
            row.replace_range(1..21, &".".repeat(20));
        }
        let rows: Vec<&str> = rows.iter().map(String::as_str).collect();
        let world = world(&rows, Vec2::new(1.5, 10.5), Vec2::new(20.5, 10.5));
        let tour = tour_cells(&world, 0.3);
        // The skeleton is the corridor's middle row and the branch's middle column, each a
        // little shorter than the corridor (thinning eats an end cell or so).
        let skeleton = tour / 2.0;
        assert!(
            (22.0..=28.0).contains(&skeleton),
            "skeleton of {skeleton} cells"
        );

        // The budget adds two such tours to 30× the shortest path.
        let trial = Trial::new(
            world,
            PlannerKind::Optimistic,
            SimConfig {
                budget_factor: 30.0,
                inflation_m: 0.3,
                ..SimConfig::default()
            },
        )
        .unwrap();
        let stats = trial.stats();
        assert!(
            (stats.budget_cells - (30.0 * stats.shortest_path_cells + 2.0 * tour)).abs() < 1e-9,
            "{stats:?}"
        );
    }
}
