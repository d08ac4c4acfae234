//! The LSP planner (paper §IV, Eq. 2): plan over frontier subgoals with estimated properties.
//!
//! Each step: distances from the robot through known space; if the goal is in known space and
//! reachable, drive Optimistic's route when it keeps to known space, and when it crosses unknown
//! space make the known route one more choice, a sure one, beside the subgoals. Otherwise find the
//! subgoals, ask the estimator for `ps, rs, re`, impose what the partial map proves (no `rs`
//! below Optimistic's distance on from the frontier, `ps` 0 where that distance is infinite:
//! [`impose_known_bounds`]), keep the best `max_subgoals` (the two nearest,
//! then the most promising by `ps`, never `ps = 0` unless nothing else is left), compute
//! subgoal-to-subgoal distances through known space, find the order of least expected cost (exact
//! branch and bound) and drive towards its first subgoal.
//! It keeps the previous step's subgoal when the last step revealed nothing, and otherwise unless
//! another saves more than two steps of expected cost. A learned planner may also keep to the
//! subgoal Optimistic's route to the goal leaves known space through unless another order saves
//! more than a margin (a fraction of the expected cost; per environment and model, 0 for some);
//! heading for that subgoal, the robot drives Optimistic's route, which crosses the frontier
//! where the way on is shortest; heading for another, it crosses that one's frontier where the
//! way on to the goal is shortest too.
//! Whatever the estimates, the robot always heads for a reachable frontier, so it keeps revealing
//! the map until the goal is known: that is the reliability guarantee.

use super::optimistic::OptimisticRoute;
use super::ordering::{
    best_ordering, best_ordering_from, best_ordering_from_within, expected_cost, OrderingProblem,
};
use super::route::route;
use super::{
    Alternative, ChoiceReason, Explanation, Observation, Plan, PlanError, Planner, SubgoalView,
    GOAL_ID,
};
use crate::env::{Cell, World};
use crate::estimate::{
    validate, EstimateError, EstimatorInput, SubgoalEstimator, SubgoalProperties,
};
use crate::frontier::{FrontierSet, Subgoal, SubgoalTracker};
use crate::grid::distance::{to_cells, DistanceMapper, DIAGONAL, STRAIGHT, UNREACHABLE};
use crate::grid::inflate::Inflation;
use crate::grid::Grid;
use crate::sim::SimConfig;
use crate::timing::{Stage, StageTimes, Stopwatch};

/// Default number of subgoals the ordering search considers.
pub const DEFAULT_MAX_SUBGOALS: usize = 8;
/// `ps` given to subgoals when every estimate is 0, so the robot still explores the cheapest.
const FLOOR_PS: f32 = 1e-3;

/// Subgoal-to-subgoal distances of one known mask (by version) and one list of target cells.
#[derive(Debug)]
struct BetweenCache {
    known_version: u64,
    targets: Vec<usize>,
    between: Vec<f64>,
}

/// The field of the last drive towards a subgoal: from `target` on mask `known_version` with
/// `targets` passable, searched until the robot's cell settled at `settled`.
#[derive(Debug)]
struct RouteField {
    known_version: u64,
    targets: Vec<usize>,
    target: usize,
    settled: u32,
}

impl RouteField {
    /// Whether the last field serves a robot at a cell it gives `robot_distance`: the same
    /// search, and the cell nearer the target than where that search stopped (a Dijkstra
    /// stopped at distance `d` is exact on every cell it gives less than `d`, and so is the
    /// descent from there; a robot that drove along the route always is).
    fn serves(
        &self,
        known_version: u64,
        targets: &[usize],
        target: usize,
        robot_distance: u32,
    ) -> bool {
        self.known_version == known_version
            && self.targets == targets
            && self.target == target
            && robot_distance < self.settled
    }
}

/// The last step's ordering problem and choice, kept so that [`Planner::explanation`] can
/// search the alternatives only when asked.
#[derive(Debug)]
struct LastChoice {
    problem: OrderingProblem,
    /// Subgoal id of each problem index.
    ids: Vec<u32>,
    order: Vec<usize>,
    reason: ChoiceReason,
}

impl BetweenCache {
    /// The stored distances, if they were computed for `targets` on mask `known_version`.
    fn lookup(&self, known_version: u64, targets: &[usize]) -> Option<&[f64]> {
        (self.known_version == known_version && self.targets == targets)
            .then_some(&self.between[..])
    }
}

/// LSP over any estimator.
pub struct LspPlanner {
    name: &'static str,
    estimator: Box<dyn SubgoalEstimator>,
    tracker: SubgoalTracker,
    frontier: FrontierSet,
    /// Known free cells the robot fits in, and how many times the mask has changed.
    known: Vec<bool>,
    known_version: u64,
    between_cache: Option<BetweenCache>,
    target_mask: Vec<bool>,
    width: usize,
    height: usize,
    radius: f32,
    inflation: Inflation,
    goal_cell: usize,
    max_subgoals: usize,
    robot_mapper: DistanceMapper,
    subgoal_mapper: DistanceMapper,
    scratch: DistanceMapper,
    route_mapper: DistanceMapper,
    route_field: Option<RouteField>,
    optimistic: OptimisticRoute,
    view: Vec<SubgoalView>,
    previous_target: Option<u32>,
    switch_margin: f64,
    optimistic_margin: f64,
    smoothing: f32,
    smoothed: std::collections::HashMap<u32, SubgoalProperties>,
    times: StageTimes,
    last_estimate_error: Option<String>,
    last_choice: Option<LastChoice>,
    second_opinion: Option<Box<dyn SubgoalEstimator>>,
}

impl LspPlanner {
    /// LSP for `world`'s size and goal with `estimator`; `name` is how trials report it.
    pub fn new(
        name: &'static str,
        world: &World,
        config: &SimConfig,
        estimator: Box<dyn SubgoalEstimator>,
    ) -> Self {
        let (width, height) = (world.grid.width(), world.grid.height());
        let radius = config.inflation_m / world.resolution;
        Self {
            name,
            estimator,
            tracker: SubgoalTracker::new(),
            frontier: FrontierSet::new(),
            known: Vec::new(),
            known_version: 0,
            between_cache: None,
            target_mask: Vec::new(),
            width,
            height,
            radius,
            inflation: Inflation::new(width, height, radius),
            goal_cell: world.grid.index_of_point(world.goal).unwrap_or(0),
            max_subgoals: DEFAULT_MAX_SUBGOALS,
            robot_mapper: DistanceMapper::new(),
            subgoal_mapper: DistanceMapper::new(),
            scratch: DistanceMapper::new(),
            route_mapper: DistanceMapper::new(),
            route_field: None,
            optimistic: OptimisticRoute::new(),
            view: Vec::new(),
            previous_target: None,
            switch_margin: 2.0 * (config.step_m / world.resolution) as f64,
            optimistic_margin: 0.0,
            smoothing: 1.0,
            smoothed: std::collections::HashMap::new(),
            times: StageTimes::default(),
            last_estimate_error: None,
            last_choice: None,
            second_opinion: None,
        }
    }

    /// Sets how many subgoals the ordering search considers (at least 1).
    pub fn with_max_subgoals(mut self, n: usize) -> Self {
        self.max_subgoals = n.max(1);
        self
    }

    /// Sets how much more expected cost (a fraction of the cheapest order's) the robot accepts
    /// to keep to the subgoal Optimistic's route leaves through (0: none; negative is 0).
    pub fn with_optimistic_margin(mut self, fraction: f64) -> Self {
        self.optimistic_margin = fraction.max(0.0);
        self
    }

    /// Smooths each subgoal's estimates over the steps it persists: the plan uses `weight` ×
    /// this step's estimate + (1 − `weight`) × what it used last step (1: this step's only, the
    /// default; clamped to (0, 1]).
    pub fn with_smoothing(mut self, weight: f32) -> Self {
        self.smoothing = if weight.is_finite() {
            weight.clamp(1e-3, 1.0)
        } else {
            1.0
        };
        self
    }

    /// The last estimator error, if the last estimate was unusable (then every subgoal was
    /// planned with `ps = 0.5, rs = re = 0`: plain nearest-frontier exploration).
    pub fn last_estimate_error(&self) -> Option<&str> {
        self.last_estimate_error.as_deref()
    }
}

impl Planner for LspPlanner {
    fn name(&self) -> &'static str {
        self.name
    }

    fn estimate_error(&self) -> Option<&str> {
        self.last_estimate_error()
    }

    fn subgoals(&self) -> &[SubgoalView] {
        &self.view
    }

    fn graph(&self) -> Option<&crate::graph::Graph> {
        self.estimator.last_graph()
    }

    fn explanation(&self) -> Option<Explanation> {
        let last = self.last_choice.as_ref()?;
        let ids = |order: &[usize]| order.iter().map(|&k| last.ids[k]).collect::<Vec<u32>>();
        let mut alternatives: Vec<Alternative> = (0..last.problem.len())
            .map(|first| {
                let (cost, order) = best_ordering_from(&last.problem, first);
                Alternative {
                    first: last.ids[first],
                    expected_cost: cost,
                    order: if order.is_empty() {
                        vec![last.ids[first]]
                    } else {
                        ids(&order)
                    },
                }
            })
            .collect();
        alternatives.sort_by(|a, b| {
            a.expected_cost
                .total_cmp(&b.expected_cost)
                .then(a.first.cmp(&b.first))
        });
        Some(Explanation {
            order: ids(&last.order),
            expected_cost: expected_cost(&last.problem, &last.order),
            reason: last.reason,
            switch_margin: self.switch_margin,
            optimistic_margin: self.optimistic_margin,
            alternatives,
        })
    }

    fn set_second_opinion(&mut self, estimator: Box<dyn SubgoalEstimator>) -> Result<(), String> {
        self.second_opinion = Some(estimator);
        Ok(())
    }

    fn stage_times(&self) -> StageTimes {
        self.times
    }

    fn plan(&mut self, observation: &Observation) -> Result<Plan, PlanError> {
        let mut clock = Stopwatch::start();
        self.times = StageTimes::default();
        let robot = observation.robot_cell()?;
        self.observe(observation);
        clock.lap_into(&mut self.times, Stage::Observe);
        // Every observation updates the frontier, also on steps that drive straight to the goal:
        // the set is incremental, and a skipped update would leave stale frontier cells behind.
        self.frontier.update(
            &observation.partial.grid,
            &observation.partial.newly_revealed,
        );
        clock.lap_into(&mut self.times, Stage::Frontiers);
        // The goal in known space: Optimistic's route, if it keeps to known space (a shortest
        // known route); if it crosses unknown space, the known route is one more choice, a sure
        // one, beside the subgoals.
        let to_goal = self.straight_to_goal(observation, robot);
        let optimistic_path = if let Some((path, _)) = &to_goal {
            let partial = &observation.partial.grid;
            match self.optimistic_route(observation, robot) {
                Some(route) if route.iter().any(|&c| !partial[c].is_free()) => Some(route),
                // Optimistic's route keeps to known space: it is a shortest known route.
                Some(route) => {
                    clock.lap_into(&mut self.times, Stage::Motion);
                    return Ok(Plan { path: route });
                }
                // No route at all under Optimistic's assumption (cannot happen with the goal
                // reachable through known space): the known route.
                None => {
                    let path = path.clone();
                    clock.lap_into(&mut self.times, Stage::Motion);
                    return Ok(Plan { path });
                }
            }
        } else {
            None
        };

        let subgoals = match self.find_subgoals(observation, robot) {
            Ok(subgoals) => subgoals,
            Err(e) => return to_goal.map(|(path, _)| Plan { path }).ok_or(e),
        };
        clock.lap_into(&mut self.times, Stage::Frontiers);
        let mut properties = self.estimate(observation, &subgoals);
        let estimated = self.estimator.stage_times();
        self.times.merge(&estimated);
        self.times
            .add(Stage::Inference, clock.lap() - estimated.total());

        let optimistic_path = if to_goal.is_some() {
            optimistic_path
        } else {
            self.optimistic_route(observation, robot)
        };
        impose_known_bounds(
            &mut properties,
            &subgoals,
            self.optimistic.goal_distances(),
            self.width,
        );
        let optimistic = optimistic_path.and_then(|path| {
            let k = exit_subgoal(&observation.partial.grid, &subgoals, &path)?;
            Some((k, path))
        });
        self.times.add(Stage::Motion, clock.lap());
        let chosen = self.choose(&subgoals, &properties, optimistic.as_ref().map(|o| o.0));
        let optimistic_first = optimistic
            .as_ref()
            .and_then(|(k, _)| chosen.iter().position(|c| c == k));
        let mut ids: Vec<u32> = chosen.iter().map(|&i| subgoals[i].id).collect();
        let mut targets: Vec<usize> = chosen.iter().map(|&i| subgoals[i].cell).collect();
        let mut robot_distances: Vec<u32> =
            chosen.iter().map(|&i| subgoals[i].robot_distance).collect();
        let mut candidates: Vec<SubgoalProperties> =
            chosen.iter().map(|&i| properties[i]).collect();
        let goal_index = to_goal.as_ref().map(|&(_, distance)| {
            ids.push(GOAL_ID);
            targets.push(self.goal_cell);
            robot_distances.push(distance);
            candidates.push(SubgoalProperties {
                ps: 1.0,
                rs: 0.0,
                re: 0.0,
            });
            ids.len() - 1
        });
        let robot_in_mask = self.fill_target_mask(&targets, robot);
        let problem = OrderingProblem {
            robot_distance: robot_distances.iter().map(|&d| to_cells(d)).collect(),
            between: self.distances_between(&targets, &robot_distances, robot_in_mask),
            properties: hopeful(candidates),
        };
        let (order, reason) = self.order(&problem, &ids, observation, optimistic_first);
        self.previous_target = Some(ids[order[0]]);
        self.show(&subgoals, &properties, &chosen, &order);
        clock.lap_into(&mut self.times, Stage::Ordering);
        self.ask_second_opinion(observation, &subgoals);
        self.last_choice = Some(LastChoice {
            ids,
            problem,
            order: order.clone(),
            reason,
        });

        if let (Some(g), Some((path, _))) = (goal_index, to_goal) {
            if order[0] == g {
                return Ok(Plan { path });
            }
        }
        // Heading for the subgoal Optimistic's route leaves through, it drives that route: the
        // same frontier, crossed where the way to the goal is shortest.
        if let Some((k, path)) = optimistic {
            if chosen[order[0]] == k {
                return Ok(Plan { path });
            }
        }
        // Heading for another subgoal, it crosses that subgoal's frontier where the way on to the
        // goal is shortest too, rather than at its representative cell (docs/results.md).
        let first = order[0];
        if goal_index != Some(first) {
            let cell = crossing(
                &subgoals[chosen[first]].cells,
                self.robot_mapper.last_field(),
                self.optimistic.goal_distances(),
                self.width,
            );
            if let Some(cell) = cell.filter(|&c| c != targets[first]) {
                let mut crossing_targets = targets.clone();
                crossing_targets[first] = cell;
                let was = std::mem::replace(&mut self.target_mask[cell], true);
                if let Ok(plan) =
                    self.route_towards(observation, &crossing_targets, first, robot, robot_in_mask)
                {
                    return Ok(plan);
                }
                self.target_mask[cell] = was;
            }
        }
        self.route_towards(observation, &targets, first, robot, robot_in_mask)
    }
}

impl LspPlanner {
    /// Updates the inflated obstacles and the mask of known space the robot may drive through.
    /// A partial map only gains cells, so only the newly revealed free cells can join the mask
    /// and only cells the new walls' discs block can leave it.
    fn observe(&mut self, observation: &Observation) {
        let partial = &observation.partial;
        let cells = partial.grid.cells();
        let mut changed = false;
        if self.known.len() != cells.len() {
            for cell in partial.revealed_walls() {
                self.inflation.add_obstacle(cell);
            }
            let blocked = self.inflation.blocked();
            self.known = cells
                .iter()
                .zip(blocked)
                .map(|(c, &b)| c.is_free() && !b)
                .collect();
            changed = true;
        } else {
            let (known, optimistic) = (&mut self.known, &mut self.optimistic);
            for cell in partial.revealed_walls() {
                self.inflation.add_obstacle_reporting(cell, |b| {
                    changed |= known[b];
                    known[b] = false;
                    optimistic.note_blocked(b);
                });
            }
            for &cell in &partial.newly_revealed {
                if cells[cell].is_free() && !self.inflation.is_blocked(cell) && !known[cell] {
                    known[cell] = true;
                    changed = true;
                }
            }
        }
        if changed {
            self.known_version += 1;
        }
        self.view.clear();
        self.last_choice = None;
    }

    /// The route to the goal and its length when the goal lies in known space and the robot can
    /// reach it.
    fn straight_to_goal(
        &mut self,
        observation: &Observation,
        robot: usize,
    ) -> Option<(Vec<usize>, u32)> {
        let partial = &observation.partial.grid;
        let (w, h, goal) = (self.width, self.height, self.goal_cell);
        if !partial[goal].is_free() {
            return None;
        }
        let known_mask = &self.known;
        let to_goal = |i: usize| known_mask[i] || i == goal;
        let field = self
            .subgoal_mapper
            .distance_field_until(w, h, to_goal, &[goal], &[robot]);
        let distance = field[robot];
        let path = route(
            field,
            w,
            h,
            to_goal,
            |i| partial[i] == Cell::Wall,
            robot,
            self.radius,
            &mut self.scratch,
        )?;
        Some((path, distance))
    }

    /// Optimistic's route to the goal (unknown space assumed free, its field kept between steps
    /// as Optimistic keeps it); `None` when there is no such route.
    fn optimistic_route(&mut self, observation: &Observation, robot: usize) -> Option<Vec<usize>> {
        let partial = &observation.partial.grid;
        self.optimistic.route(
            &self.inflation,
            self.goal_cell,
            self.width,
            self.height,
            |i| partial[i] == Cell::Wall,
            robot,
            self.radius,
            &mut self.scratch,
        )
    }

    /// The subgoals (grouped frontier cells) with their distances from the robot; an error when
    /// there is none: nothing left to explore and the goal not reached.
    fn find_subgoals(
        &mut self,
        observation: &Observation,
        robot: usize,
    ) -> Result<Vec<Subgoal>, PlanError> {
        let known_mask = &self.known;
        let known = |i: usize| known_mask[i];
        let robot_field =
            self.robot_mapper
                .distance_field(self.width, self.height, known, &[robot]);
        let subgoals = self.tracker.update_with(
            &observation.partial.grid,
            self.frontier.cells(),
            robot_field,
            known,
        );
        if subgoals.is_empty() {
            let p = observation.robot.position;
            return Err(PlanError::NoPath {
                planner: self.name,
                x: p.x,
                y: p.y,
            });
        }
        Ok(subgoals)
    }

    /// The estimator's `ps, rs, re` for each subgoal, validated; when they are unusable, the
    /// error is kept and every subgoal gets `ps = 0.5, rs = re = 0` (nearest-frontier exploration).
    fn estimate(
        &mut self,
        observation: &Observation,
        subgoals: &[Subgoal],
    ) -> Vec<SubgoalProperties> {
        match ask(
            self.estimator.as_mut(),
            observation,
            subgoals,
            &self.frontier,
        ) {
            Ok(p) => {
                self.last_estimate_error = None;
                self.smooth(subgoals, p)
            }
            Err(e) => {
                self.last_estimate_error = Some(e.to_string());
                self.smoothed.clear();
                let neutral = SubgoalProperties {
                    ps: 0.5,
                    rs: 0.0,
                    re: 0.0,
                };
                vec![neutral; subgoals.len()]
            }
        }
    }

    /// `estimates` blended with the last step's by subgoal id ([`LspPlanner::with_smoothing`]);
    /// remembers the result for the next step.
    fn smooth(
        &mut self,
        subgoals: &[Subgoal],
        estimates: Vec<SubgoalProperties>,
    ) -> Vec<SubgoalProperties> {
        if self.smoothing >= 1.0 {
            return estimates;
        }
        let w = self.smoothing;
        let blended: Vec<SubgoalProperties> = subgoals
            .iter()
            .zip(&estimates)
            .map(|(s, new)| match self.smoothed.get(&s.id) {
                Some(old) => SubgoalProperties {
                    ps: w * new.ps + (1.0 - w) * old.ps,
                    rs: w * new.rs + (1.0 - w) * old.rs,
                    re: w * new.re + (1.0 - w) * old.re,
                },
                None => *new,
            })
            .collect();
        self.smoothed = subgoals
            .iter()
            .map(|s| s.id)
            .zip(blended.iter().copied())
            .collect();
        blended
    }

    /// The subgoals the ordering search considers ([`select`]), plus the last step's subgoal if
    /// it still exists, so that staying with it can be weighed against switching, and the one
    /// Optimistic's route leaves through (`optimistic`) unless its `ps` is 0, so that following
    /// Optimistic can be weighed too (at most `max_subgoals + 1` in all).
    fn choose(
        &self,
        subgoals: &[Subgoal],
        properties: &[SubgoalProperties],
        optimistic: Option<usize>,
    ) -> Vec<usize> {
        let distances: Vec<u32> = subgoals.iter().map(|s| s.robot_distance).collect();
        let mut chosen = select(&distances, properties, self.max_subgoals);
        if let Some(k) = self
            .previous_target
            .and_then(|id| subgoals.iter().position(|s| s.id == id))
        {
            if !chosen.contains(&k)
                && (properties[k].ps > 0.0 || chosen.iter().all(|&c| properties[c].ps <= 0.0))
            {
                if chosen.len() >= self.max_subgoals {
                    chosen.pop();
                }
                chosen.push(k);
            }
        }
        if let Some(k) = optimistic {
            if !chosen.contains(&k) && properties[k].ps > 0.0 {
                chosen.push(k);
            }
        }
        chosen
    }

    /// Known space plus the target cells and the robot's own cell (which links the subgoals even
    /// when fresh walls put it in an inflated zone); returns whether the robot's cell was in
    /// known space already.
    fn fill_target_mask(&mut self, targets: &[usize], robot: usize) -> bool {
        self.target_mask.clear();
        self.target_mask.extend(self.known.iter());
        for &t in targets {
            self.target_mask[t] = true;
        }
        let robot_in_mask = self.target_mask[robot];
        self.target_mask[robot] = true;
        robot_in_mask
    }

    /// Subgoal-to-subgoal distances through the target mask, row-major `n × n`. Distances are
    /// symmetric (moves and their costs are), so the search from subgoal a only needs the
    /// subgoals after it, and stops once they are settled. They depend only on the known mask and
    /// the targets (the robot's cell too when it lies outside the mask), so a robot driving
    /// through space it has seen reuses the last ones.
    fn distances_between(
        &mut self,
        targets: &[usize],
        robot_distances: &[u32],
        robot_in_mask: bool,
    ) -> Vec<f64> {
        let cached = self
            .between_cache
            .as_ref()
            .filter(|_| robot_in_mask)
            .and_then(|c| c.lookup(self.known_version, targets));
        if let Some(between) = cached {
            return between.to_vec();
        }
        let n = targets.len();
        let target_mask = &self.target_mask;
        let passable = |i: usize| target_mask[i];
        let mut between = vec![0.0; n * n];
        // Searched in order of decreasing distance from the robot: the far-flung targets are
        // searched from while every target is still wanted, the clustered near ones last, when
        // each search stops soon. (Any order gives the same exact distances.)
        let mut sources: Vec<usize> = (0..n).collect();
        sources.sort_by_key(|&a| std::cmp::Reverse(robot_distances[a]));
        let mut remaining: Vec<usize> = Vec::with_capacity(n);
        for (k, &a) in sources.iter().enumerate().take(n.saturating_sub(1)) {
            remaining.clear();
            remaining.extend(sources[k + 1..].iter().map(|&b| targets[b]));
            let field = self.subgoal_mapper.distance_field_until(
                self.width,
                self.height,
                passable,
                &[targets[a]],
                &remaining,
            );
            for &b in &sources[k + 1..] {
                let d = if field[targets[b]] == UNREACHABLE {
                    f64::INFINITY
                } else {
                    to_cells(field[targets[b]])
                };
                between[a * n + b] = d;
                between[b * n + a] = d;
            }
        }
        self.between_cache = robot_in_mask.then(|| BetweenCache {
            known_version: self.known_version,
            targets: targets.to_vec(),
            between: between.clone(),
        });
        between
    }

    /// The order of least expected cost (indices into `chosen`). Stays with the subgoal chosen
    /// last step when the last step revealed nothing (no new information, no change of mind:
    /// otherwise the robot can swing between two subgoals forever as the nearest-two selection
    /// changes with its position), and else unless switching saves more than `switch_margin`
    /// cells of expected cost, so that small changes of the estimates or of the frontier do not
    /// make it dither; a switch to Optimistic's way needs no saving. Before that, the best order
    /// from the subgoal Optimistic's route leaves through (`optimistic_first`) replaces the
    /// cheapest when it costs at most `optimistic_margin` (a fraction) more: the estimates must
    /// promise a clear saving before the robot leaves the way a planner without them would take.
    fn order(
        &self,
        problem: &OrderingProblem,
        ids: &[u32],
        observation: &Observation,
        optimistic_first: Option<usize>,
    ) -> (Vec<usize>, ChoiceReason) {
        let (best_cost, mut order) = best_ordering(problem);
        let mut reason = ChoiceReason::Cheapest;
        if order.is_empty() {
            // No ordering of finite cost (a subgoal cut off from the others): nearest first.
            order = (0..ids.len()).collect();
            order.sort_by(|&a, &b| problem.robot_distance[a].total_cmp(&problem.robot_distance[b]));
            reason = ChoiceReason::NearestFallback;
        }
        if let Some(j) = optimistic_first.filter(|&j| order[0] != j) {
            let limit = best_cost * (1.0 + self.optimistic_margin);
            let (_, from_j) = best_ordering_from_within(problem, j, limit);
            if !from_j.is_empty() {
                order = from_j;
                reason = ChoiceReason::OptimisticWithinMargin;
            }
        }
        let previous = self
            .previous_target
            .and_then(|id| ids.iter().position(|&i| i == id));
        if let Some(j) = previous {
            let nothing_new = observation.partial.newly_revealed.is_empty();
            let to_optimistic = optimistic_first == Some(order[0]);
            if order[0] != j && (nothing_new || !to_optimistic) {
                let limit = if nothing_new {
                    f64::INFINITY
                } else {
                    best_cost + self.switch_margin
                };
                let (_, stay_order) = best_ordering_from_within(problem, j, limit);
                if !stay_order.is_empty() {
                    order = stay_order;
                    reason = if nothing_new {
                        ChoiceReason::KeptNothingNew
                    } else {
                        ChoiceReason::KeptWithinMargin
                    };
                }
            }
        }
        (order, reason)
    }

    /// The second estimator's properties for this step's subgoals, put beside the planner's own
    /// in the view; a failed or unusable answer leaves them out.
    fn ask_second_opinion(&mut self, observation: &Observation, subgoals: &[Subgoal]) {
        let Some(estimator) = self.second_opinion.as_mut() else {
            return;
        };
        if let Ok(second) = ask(estimator.as_mut(), observation, subgoals, &self.frontier) {
            for (view, p) in self.view.iter_mut().zip(second) {
                view.second_opinion = Some(p);
            }
        }
    }

    /// What the page and `explain` show: every subgoal with its properties and its rank in the
    /// chosen order (none when the search left it out).
    fn show(
        &mut self,
        subgoals: &[Subgoal],
        properties: &[SubgoalProperties],
        chosen: &[usize],
        order: &[usize],
    ) {
        for (k, s) in subgoals.iter().enumerate() {
            let rank = chosen
                .iter()
                .position(|&c| c == k)
                .and_then(|c| order.iter().position(|&o| o == c));
            self.view.push(SubgoalView {
                subgoal: s.clone(),
                properties: properties[k],
                order: rank,
                second_opinion: None,
            });
        }
    }

    /// The route to `targets[first]` through the target mask, reusing the last drive's field
    /// while it is exact at the robot's cell.
    fn route_towards(
        &mut self,
        observation: &Observation,
        targets: &[usize],
        first: usize,
        robot: usize,
        robot_in_mask: bool,
    ) -> Result<Plan, PlanError> {
        let (w, h) = (self.width, self.height);
        let target = targets[first];
        let target_mask = &self.target_mask;
        let passable = |i: usize| target_mask[i];
        let reusable = self.route_field.as_ref().is_some_and(|r| {
            let robot_distance = self
                .route_mapper
                .last_field()
                .get(robot)
                .copied()
                .unwrap_or(UNREACHABLE);
            robot_in_mask && r.serves(self.known_version, targets, target, robot_distance)
        });
        if !reusable {
            let field = self
                .route_mapper
                .distance_field_until(w, h, passable, &[target], &[robot]);
            let settled = field.get(robot).copied().unwrap_or(UNREACHABLE);
            self.route_field = robot_in_mask.then(|| RouteField {
                known_version: self.known_version,
                targets: targets.to_vec(),
                target,
                settled,
            });
        }
        let partial = &observation.partial.grid;
        let p = observation.robot.position;
        route(
            self.route_mapper.last_field(),
            w,
            h,
            passable,
            |i| partial[i] == Cell::Wall,
            robot,
            self.radius,
            &mut self.scratch,
        )
        .map(|path| Plan { path })
        .ok_or(PlanError::NoPath {
            planner: self.name,
            x: p.x,
            y: p.y,
        })
    }
}

/// One estimator's validated `ps, rs, re` for the subgoals seen in this observation.
fn ask(
    estimator: &mut dyn SubgoalEstimator,
    observation: &Observation,
    subgoals: &[Subgoal],
    frontier: &FrontierSet,
) -> Result<Vec<SubgoalProperties>, EstimateError> {
    let input = EstimatorInput {
        partial: &observation.partial.grid,
        robot: observation.robot,
        goal: observation.goal,
        subgoals,
        resolution: observation.resolution,
        frontier: Some(frontier.cells()),
    };
    let estimates = estimator.estimate(&input)?;
    validate(estimator.name(), subgoals, estimates)
}

/// `properties` as the search uses them: when every `ps` is 0, each gets [`FLOOR_PS`], so the
/// robot still explores the cheapest.
/// The subgoal whose frontier `path` leaves known space through, if any.
/// The cell of a subgoal's `cells` (frontier cells, row-major in a grid `width` wide) where the
/// way from the robot through known space (`robot_field`: distances over known cells) and on to
/// the goal through unknown space (`goal_field`: Optimistic's distances to the goal) is
/// shortest; a frontier cell is entered from a known 4-neighbour. `None` when no cell has both.
fn crossing(
    cells: &[usize],
    robot_field: &[u32],
    goal_field: &[u32],
    width: usize,
) -> Option<usize> {
    let n = robot_field.len();
    if goal_field.len() != n || width == 0 {
        return None;
    }
    let entry = |c: usize| {
        let (x, y) = (c % width, c / width);
        let neighbours = [
            (x > 0).then(|| c - 1),
            (x + 1 < width).then(|| c + 1),
            (y > 0).then(|| c - width),
            (c + width < n).then(|| c + width),
        ];
        neighbours
            .into_iter()
            .flatten()
            .map(|m| robot_field[m])
            .filter(|&d| d != UNREACHABLE)
            .min()
    };
    cells
        .iter()
        .filter(|&&c| c < n && goal_field[c] != UNREACHABLE)
        .filter_map(|&c| Some((entry(c)? as u64 + STRAIGHT as u64 + goal_field[c] as u64, c)))
        .min()
        .map(|(_, c)| c)
}

fn exit_subgoal(partial: &Grid<Cell>, subgoals: &[Subgoal], path: &[usize]) -> Option<usize> {
    let exit = path.iter().find(|&&c| !partial[c].is_free())?;
    subgoals.iter().position(|s| s.cells.contains(exit))
}

/// What the partial map proves about each subgoal, imposed on its estimate. `goal_field` is
/// Optimistic's distance to the goal through every cell the inflated known walls leave open
/// (`width` cells a row). A way to the goal beyond a frontier leaves one of its cells for a
/// neighbour and then runs through such cells only, so its true `rs` is never below the least
/// step to a neighbour plus the field there; when no frontier cell has a neighbour the field
/// reaches, the subgoal cannot lead to the goal (`ps` 0). Nothing changes before the first field.
pub fn impose_known_bounds(
    properties: &mut [SubgoalProperties],
    subgoals: &[Subgoal],
    goal_field: &[u32],
    width: usize,
) {
    if goal_field.is_empty() || width == 0 {
        return;
    }
    let height = goal_field.len() / width;
    let least_way_on = |c: usize| -> Option<u32> {
        let (x, y) = ((c % width) as isize, (c / width) as isize);
        let mut least = (goal_field.get(c) == Some(&0)).then_some(0);
        for (dx, dy) in [
            (-1, -1),
            (0, -1),
            (1, -1),
            (-1, 0),
            (1, 0),
            (-1, 1),
            (0, 1),
            (1, 1),
        ] {
            let (nx, ny) = (x + dx, y + dy);
            if nx < 0 || ny < 0 || nx >= width as isize || ny >= height as isize {
                continue;
            }
            let d = goal_field[ny as usize * width + nx as usize];
            if d != UNREACHABLE {
                let step = if dx != 0 && dy != 0 {
                    DIAGONAL
                } else {
                    STRAIGHT
                };
                least = Some(least.map_or(d + step, |l: u32| l.min(d + step)));
            }
        }
        least
    };
    for (p, s) in properties.iter_mut().zip(subgoals) {
        match s.cells.iter().filter_map(|&c| least_way_on(c)).min() {
            Some(least) => p.rs = p.rs.max(to_cells(least) as f32),
            None => p.ps = 0.0,
        }
    }
}

fn hopeful(mut properties: Vec<SubgoalProperties>) -> Vec<SubgoalProperties> {
    if properties.iter().all(|p| p.ps <= 0.0) {
        for p in &mut properties {
            p.ps = FLOOR_PS;
        }
    }
    properties
}

/// Indices of the subgoals the search considers: the two nearest (by `robot_distance`), then
/// the highest `ps` (ties: nearer first), at most `max` in all; subgoals with `ps = 0` only when
/// no subgoal has `ps > 0`.
pub fn select(robot_distance: &[u32], properties: &[SubgoalProperties], max: usize) -> Vec<usize> {
    let any_hopeful = properties.iter().any(|p| p.ps > 0.0);
    let mut pool: Vec<usize> = (0..properties.len())
        .filter(|&i| !any_hopeful || properties[i].ps > 0.0)
        .collect();
    pool.sort_by_key(|&i| (robot_distance[i], i));
    let mut chosen: Vec<usize> = pool.iter().take(2.min(max)).copied().collect();
    let mut rest: Vec<usize> = pool.iter().skip(chosen.len()).copied().collect();
    rest.sort_by(|&a, &b| {
        properties[b]
            .ps
            .total_cmp(&properties[a].ps)
            .then(robot_distance[a].cmp(&robot_distance[b]))
    });
    chosen.extend(rest.into_iter().take(max.saturating_sub(chosen.len())));
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::PartialMap;

    fn props(ps: &[f32]) -> Vec<SubgoalProperties> {
        ps.iter()
            .map(|&ps| SubgoalProperties {
                ps,
                rs: 1.0,
                re: 1.0,
            })
            .collect()
    }

    #[test]
    fn stored_subgoal_distances_are_reused_only_for_the_same_mask_and_targets() {
        let cache = BetweenCache {
            known_version: 3,
            targets: vec![10, 20],
            between: vec![0.0, 5.0, 5.0, 0.0],
        };
        assert_eq!(cache.lookup(3, &[10, 20]), Some(&[0.0, 5.0, 5.0, 0.0][..]));
        assert_eq!(cache.lookup(4, &[10, 20]), None, "the known mask changed");
        assert_eq!(
            cache.lookup(3, &[20, 10]),
            None,
            "another order is another matrix"
        );
        assert_eq!(cache.lookup(3, &[10, 20, 30]), None);
    }

    #[test]
    fn a_route_field_serves_only_the_same_search_and_cells_it_settled() {
        let last = RouteField {
            known_version: 2,
            targets: vec![10, 20],
            target: 20,
            settled: 700,
        };
        assert!(
            last.serves(2, &[10, 20], 20, 630),
            "the robot drove towards the target"
        );
        assert!(
            !last.serves(2, &[10, 20], 20, 700),
            "at the stopping distance other cells may be unsettled"
        );
        assert!(!last.serves(2, &[10, 20], 20, UNREACHABLE));
        assert!(
            !last.serves(3, &[10, 20], 20, 630),
            "the known mask changed"
        );
        assert!(!last.serves(2, &[10, 20], 10, 630), "another target");
        assert!(
            !last.serves(2, &[10, 20, 30], 20, 630),
            "another passable set"
        );
    }

    #[test]
    fn the_kept_known_mask_is_the_one_computed_afresh_along_whole_trials() {
        // The mask is updated only at newly revealed cells and at the cells new walls block; it
        // must equal the mask built from the whole partial map, and its version must change
        // exactly when it does.
        use crate::env::EnvKind;
        use crate::estimate::ConstantEstimator;
        use crate::grid::inflate::Inflation;
        use crate::plan::PlannerKind;
        use crate::trial::Trial;
        for (world, kind) in [
            (crate::env::hallway::generate(3), EnvKind::ParallelHallway),
            (
                crate::env::university::generate(1).unwrap(),
                EnvKind::University,
            ),
        ] {
            let config = kind.sim_config();
            let neutral = SubgoalProperties {
                ps: 0.5,
                rs: 0.0,
                re: 0.0,
            };
            let mut planner =
                LspPlanner::new("lsp", &world, &config, Box::new(ConstantEstimator(neutral)));
            let radius = config.inflation_m / world.resolution;
            let mut trial = Trial::new(world, PlannerKind::Optimistic, config).unwrap();
            let (mut steps, mut previous) = (0, Vec::new());
            while !trial.stats().done && steps < 300 {
                let partial = trial.partial();
                let version = planner.known_version;
                planner.observe(&Observation {
                    partial,
                    robot: trial.pose(),
                    goal: trial.world().goal,
                    resolution: trial.world().resolution,
                });
                let (w, h) = (partial.grid.width(), partial.grid.height());
                let inflation = Inflation::of(w, h, radius, |i| partial.grid[i] == Cell::Wall);
                let afresh: Vec<bool> = (0..w * h)
                    .map(|i| partial.grid[i].is_free() && !inflation.is_blocked(i))
                    .collect();
                assert!(planner.known == afresh, "step {steps}");
                assert_eq!(
                    planner.known_version != version,
                    afresh != previous,
                    "step {steps}"
                );
                previous = afresh;
                trial.step();
                steps += 1;
            }
            assert!(steps >= 40, "a real trial: {steps} steps");
        }
    }

    /// The cheapest order starting with `first` by trying every permutation.
    fn brute_force_from(problem: &OrderingProblem, first: usize) -> f64 {
        fn permute(p: &OrderingProblem, order: &mut Vec<usize>, k: usize, best: &mut f64) {
            if k == order.len() {
                *best = best.min(expected_cost(p, order));
                return;
            }
            for i in k..order.len() {
                order.swap(k, i);
                permute(p, order, k + 1, best);
                order.swap(k, i);
            }
        }
        let mut order: Vec<usize> = std::iter::once(first)
            .chain((0..problem.len()).filter(|&i| i != first))
            .collect();
        let mut best = f64::INFINITY;
        permute(problem, &mut order, 1, &mut best);
        best
    }

    /// LSP with random estimates (`estimator_seed`, costs up to `max_cost`) and optimistic
    /// `margin` beside a trial Optimistic drives on hallway `world_seed`.
    fn random_lsp_beside_optimistic(
        world_seed: u64,
        estimator_seed: u64,
        max_cost: f32,
        margin: f64,
    ) -> (LspPlanner, crate::trial::Trial) {
        let world = crate::env::hallway::generate(world_seed);
        let config = crate::env::EnvKind::ParallelHallway.sim_config();
        let random = crate::estimate::RandomEstimator {
            seed: estimator_seed,
            max_cost,
        };
        let planner = LspPlanner::new("lsp", &world, &config, Box::new(random))
            .with_optimistic_margin(margin);
        let trial =
            crate::trial::Trial::new(world, crate::plan::PlannerKind::Optimistic, config).unwrap();
        (planner, trial)
    }

    /// What the trial's robot sees now.
    fn observation_of(trial: &crate::trial::Trial) -> Observation<'_> {
        Observation {
            partial: trial.partial(),
            robot: trial.pose(),
            goal: trial.world().goal,
            resolution: trial.world().resolution,
        }
    }

    #[test]
    fn smoothing_blends_a_persisting_subgoal_with_what_was_used_for_it() {
        let (planner, _) = random_lsp_beside_optimistic(3, 7, 200.0, 0.2);
        let mut planner = planner.with_smoothing(0.25);
        let subgoal = |id| Subgoal {
            id,
            cell: 0,
            point: glam::Vec2::ZERO,
            cells: vec![0],
            robot_distance: 0,
        };
        let p = |ps, rs, re| SubgoalProperties { ps, rs, re };
        let close = |got: Vec<SubgoalProperties>, want: Vec<SubgoalProperties>| {
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                let d = (g.ps - w.ps).abs() + (g.rs - w.rs).abs() + (g.re - w.re).abs();
                assert!(d < 1e-4, "{got:?} against {want:?}");
            }
        };
        let first = planner.smooth(&[subgoal(1)], vec![p(0.8, 40.0, 8.0)]);
        close(first, vec![p(0.8, 40.0, 8.0)]);
        // Subgoal 1 persists: 0.25 × new + 0.75 × used; subgoal 2 is new: as estimated.
        let second = planner.smooth(
            &[subgoal(1), subgoal(2)],
            vec![p(0.4, 80.0, 0.0), p(0.3, 1.0, 2.0)],
        );
        close(second, vec![p(0.7, 50.0, 6.0), p(0.3, 1.0, 2.0)]);
        // The blend is what is remembered; a subgoal gone for a step starts afresh.
        let third = planner.smooth(&[subgoal(1)], vec![p(0.3, 10.0, 2.0)]);
        close(
            third,
            vec![p(
                0.25 * 0.3 + 0.75 * 0.7,
                0.25 * 10.0 + 0.75 * 50.0,
                0.25 * 2.0 + 0.75 * 6.0,
            )],
        );
        let fourth = planner.smooth(&[subgoal(2)], vec![p(0.9, 5.0, 5.0)]);
        close(fourth, vec![p(0.9, 5.0, 5.0)]);
        // Weight 1 (the default) uses each step's estimate alone.
        let mut plain = planner.with_smoothing(1.0);
        close(
            plain.smooth(&[subgoal(2)], vec![p(0.1, 1.0, 1.0)]),
            vec![p(0.1, 1.0, 1.0)],
        );
    }

    #[test]
    fn the_explanation_gives_every_first_choice_its_true_best_cost_along_a_trial() {
        // Random estimates make the orders non-trivial; the planner plans on the observations of
        // a trial that Optimistic drives. Each alternative's cost must be the brute-force best
        // over the orders that start there, the chosen order's cost Eq. 2 of that order, and the
        // reason must agree with the numbers.
        use crate::estimate::ConstantEstimator;
        let (mut planner, mut trial) = random_lsp_beside_optimistic(3, 7, 200.0, 0.2);
        let second = SubgoalProperties {
            ps: 0.25,
            rs: 3.0,
            re: 4.0,
        };
        planner
            .set_second_opinion(Box::new(ConstantEstimator(second)))
            .unwrap();
        let (mut explained, mut reasons) = (0, std::collections::HashSet::new());
        while !trial.stats().done {
            planner.plan(&observation_of(&trial)).unwrap();
            if let Some(e) = planner.explanation() {
                let last = planner.last_choice.as_ref().unwrap();
                let n = last.problem.len();
                assert_eq!(e.alternatives.len(), n);
                let mut ids = e.order.clone();
                ids.sort();
                let mut searched = last.ids.clone();
                searched.sort();
                assert_eq!(
                    ids, searched,
                    "the order visits every searched subgoal once"
                );
                let target = planner.view.iter().find(|v| v.order == Some(0)).unwrap();
                assert_eq!(e.order[0], target.subgoal.id);
                for a in &e.alternatives {
                    let k = last.ids.iter().position(|&id| id == a.first).unwrap();
                    let brute = brute_force_from(&last.problem, k);
                    assert!(
                        (a.expected_cost - brute).abs() < 1e-6 * brute.max(1.0)
                            || (a.expected_cost.is_infinite() && brute.is_infinite()),
                        "first {}: {} against brute force {brute}",
                        a.first,
                        a.expected_cost
                    );
                    assert_eq!(a.order[0], a.first);
                }
                assert!(e
                    .alternatives
                    .windows(2)
                    .all(|w| w[0].expected_cost <= w[1].expected_cost));
                let best = e.alternatives[0].expected_cost;
                match e.reason {
                    ChoiceReason::Cheapest => {
                        assert!((e.expected_cost - best).abs() < 1e-6 * best.max(1.0))
                    }
                    ChoiceReason::KeptWithinMargin => {
                        assert!(e.expected_cost <= best + e.switch_margin + 1e-6)
                    }
                    ChoiceReason::OptimisticWithinMargin => {
                        assert!(e.expected_cost <= best * (1.0 + e.optimistic_margin) + 1e-6)
                    }
                    ChoiceReason::KeptNothingNew => assert!(e.expected_cost >= best - 1e-6),
                    ChoiceReason::NearestFallback => assert!(best.is_infinite()),
                }
                assert!(planner
                    .view
                    .iter()
                    .all(|v| v.second_opinion == Some(second)));
                reasons.insert(e.reason);
                explained += 1;
            }
            trial.step();
        }
        assert!(explained >= 50, "{explained} explained steps");
        assert!(
            reasons.contains(&ChoiceReason::Cheapest)
                && reasons.contains(&ChoiceReason::OptimisticWithinMargin),
            "{reasons:?}"
        );
    }

    #[test]
    fn heading_for_optimistics_subgoal_it_drives_optimistics_route_and_else_to_the_subgoal() {
        // Along a trial Optimistic drives, a second Optimistic planner, shown the same
        // observations, gives the route through unknown space at each. Whenever LSP's target
        // is the subgoal that route first leaves known space through, LSP's path must be that
        // route; otherwise it must end in one of the target's frontier cells (where the way on
        // is shortest, often not its representative cell). And when new cells were seen and
        // an order from that subgoal costs at most the margin more than the cheapest, LSP must
        // head there (keeping its last target is no reason to leave Optimistic's way).
        let margin = 0.1;
        let (mut planner, mut trial) = random_lsp_beside_optimistic(5, 11, 300.0, margin);
        let config = crate::env::EnvKind::ParallelHallway.sim_config();
        let mut optimistic =
            crate::plan::optimistic::OptimisticPlanner::new(trial.world(), &config);
        let (mut followed, mut own, mut within, mut elsewhere) = (0, 0, 0, 0);
        while !trial.stats().done {
            let observation = observation_of(&trial);
            let path = planner.plan(&observation).unwrap().path;
            let route = optimistic.plan(&observation).unwrap().path;
            if let Some(target) = planner.view.iter().find(|v| v.order == Some(0)) {
                let partial = &observation.partial.grid;
                let exit = route.iter().find(|&&c| !partial[c].is_free()).unwrap();
                let e = planner.explanation().unwrap();
                let exit_id = planner.view.iter().find(|v| v.subgoal.cells.contains(exit));
                let exit_cost =
                    exit_id.and_then(|v| e.alternatives.iter().find(|a| a.first == v.subgoal.id));
                let best = e.alternatives[0].expected_cost;
                if let Some(a) = exit_cost.filter(|a| {
                    !observation.partial.newly_revealed.is_empty()
                        && a.expected_cost <= best * (1.0 + margin)
                }) {
                    assert_eq!(e.order[0], a.first, "{:?}", e.reason);
                    within += 1;
                }
                if target.subgoal.cells.contains(exit) {
                    assert_eq!(path, route, "Optimistic's route through its subgoal");
                    followed += 1;
                } else {
                    let end = *path.last().unwrap();
                    assert!(target.subgoal.cells.contains(&end), "to the target");
                    own += 1;
                    elsewhere += usize::from(end != target.subgoal.cell);
                }
            }
            trial.step();
        }
        assert!(
            followed >= 10 && own >= 10 && within >= 10 && elsewhere >= 10,
            "{followed}, {own}, {within} and {elsewhere} steps"
        );
    }

    /// A 30 × 12 room, its border walls known, and of its inside only a U of known free cells
    /// (columns 1–3 and 26–28, rows 8–10) from the robot at (2.5, 2.5) to the goal at (27.5, 2.5):
    /// the known route is about 36 cells, Optimistic's straight across the unknown middle 25.
    fn goal_beyond_unknown_space() -> (World, PartialMap, SimConfig) {
        let (w, h) = (30, 12);
        let border = |x: usize, y: usize| x == 0 || y == 0 || x == w - 1 || y == h - 1;
        let truth: Vec<Cell> = (0..w * h)
            .map(|i| {
                if border(i % w, i / w) {
                    Cell::Wall
                } else {
                    Cell::HALLWAY
                }
            })
            .collect();
        let known = |x: usize, y: usize| {
            (1..=3).contains(&x) || (26..=28).contains(&x) || (8..=10).contains(&y)
        };
        let config = SimConfig::default();
        let world = World {
            grid: Grid::from_cells(w, h, truth.clone()).unwrap(),
            resolution: config.inflation_m / 0.5,
            start: crate::env::Pose::at(glam::Vec2::new(2.5, 2.5)),
            goal: glam::Vec2::new(27.5, 2.5),
        };
        let seen: Vec<Cell> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                if border(x, y) || known(x, y) {
                    truth[i]
                } else {
                    Cell::Unknown
                }
            })
            .collect();
        let partial = PartialMap {
            newly_revealed: (0..w * h).filter(|&i| seen[i] != Cell::Unknown).collect(),
            grid: Grid::from_cells(w, h, seen).unwrap(),
        };
        (world, partial, config)
    }

    #[test]
    fn a_goal_in_known_space_is_weighed_against_a_shorter_way_through_unknown_space() {
        use crate::estimate::ConstantEstimator;
        use crate::plan::optimistic::OptimisticPlanner;
        let (world, partial, config) = goal_beyond_unknown_space();
        let observation = Observation {
            partial: &partial,
            robot: world.start,
            goal: world.goal,
            resolution: world.resolution,
        };
        let goal = partial.grid.index_of_point(world.goal).unwrap();
        let route = OptimisticPlanner::new(&world, &config)
            .plan(&observation)
            .unwrap()
            .path;
        assert!(route.iter().any(|&c| partial.grid[c] == Cell::Unknown) && route.len() < 30);
        // Subgoals that are sure to fail and costly to explore: the known route, a sure 36
        // cells, is the cheapest order; the robot drives it through known space to the goal.
        let hopeless = SubgoalProperties {
            ps: 0.0,
            rs: 0.0,
            re: 100.0,
        };
        let mut lsp = LspPlanner::new(
            "lsp",
            &world,
            &config,
            Box::new(ConstantEstimator(hopeless)),
        );
        let path = lsp.plan(&observation).unwrap().path;
        let e = lsp.explanation().unwrap();
        assert_eq!((e.order[0], e.reason), (GOAL_ID, ChoiceReason::Cheapest));
        // (2, 2) → (3, 3) → (3, 8) → (26, 8) → (26, 3) → (27, 2): two diagonals and 33 straight.
        let known_route = 33.0 + 2.0 * std::f64::consts::SQRT_2;
        assert!(
            (e.expected_cost - known_route).abs() < 0.01,
            "{}",
            e.expected_cost
        );
        assert_eq!(path.last(), Some(&goal));
        assert!(
            path.iter().all(|&c| partial.grid[c].is_free()),
            "through known space"
        );
        // Subgoals sure to lead on at no extra cost: the way through unknown space is cheaper,
        // and heading for the subgoal Optimistic's route leaves through, LSP drives that route.
        let sure = SubgoalProperties {
            ps: 1.0,
            rs: 0.0,
            re: 0.0,
        };
        let mut lsp = LspPlanner::new("lsp", &world, &config, Box::new(ConstantEstimator(sure)))
            .with_optimistic_margin(10.0);
        assert_eq!(lsp.plan(&observation).unwrap().path, route);
        assert_ne!(lsp.explanation().unwrap().order[0], GOAL_ID);
        // The switch margin (two steps, here made 12 cells against the 10.8 saved) does not keep
        // the known route from being weighed against a shorter way through unknown space.
        let long_steps = SimConfig {
            step_m: 6.0 * world.resolution,
            ..config
        };
        let mut lsp = LspPlanner::new(
            "lsp",
            &world,
            &long_steps,
            Box::new(ConstantEstimator(sure)),
        )
        .with_optimistic_margin(10.0);
        assert_eq!(lsp.switch_margin, 12.0);
        assert_eq!(lsp.plan(&observation).unwrap().path, route);
        assert_ne!(lsp.explanation().unwrap().order[0], GOAL_ID);
    }

    #[test]
    fn a_subgoal_is_crossed_where_the_way_on_to_the_goal_is_shortest() {
        // 5 × 3 grid: known row 0 (robot at cell 0), the subgoal's frontier cells in row 1
        // (5..=9), Optimistic's distances to the goal falling 100 a cell to the right, so the
        // way through cell 5 + x costs 70x (to the cell above) + 70 + (500 − 100x) = 570 − 30x.
        let u = UNREACHABLE;
        let robot_field = [0, 70, 140, 210, 280, u, u, u, u, u, u, u, u, u, u];
        let goal_field = [u, u, u, u, u, 500, 400, 300, 200, 100, 0, u, u, u, u];
        let cells = [5, 6, 7, 8, 9, 10];
        // Cell 10 is nearest the goal but has no known 4-neighbour: it cannot be entered.
        assert_eq!(crossing(&cells, &robot_field, &goal_field, 5), Some(9));
        // Equal sums: the first cell in row-major order.
        let level = [u, u, u, u, u, 470, 400, 330, 260, 190, u, u, u, u, u];
        assert_eq!(crossing(&cells, &robot_field, &level, 5), Some(5));
        // No way on to the goal from any cell, or fields of another grid: none.
        assert_eq!(crossing(&cells, &robot_field, &[u; 15], 5), None);
        assert_eq!(crossing(&cells, &robot_field, &goal_field[..10], 5), None);
    }

    #[test]
    fn known_bounds_raise_rs_and_rule_out_frontiers_the_goal_field_never_reaches() {
        let u = UNREACHABLE;
        // One row: cell 3 is the goal, cells 1 and 2 lie 2 and 1 steps from it, cell 0 is
        // open only to cell 1; in the row below nothing reaches the goal.
        let field = [u, 2 * STRAIGHT, STRAIGHT, 0, u, u, u, u];
        let subgoal = |cells: Vec<usize>| Subgoal {
            id: 0,
            cell: cells[0],
            point: glam::Vec2::ZERO,
            cells,
            robot_distance: 0,
        };
        let subgoals = [
            subgoal(vec![0]),
            subgoal(vec![0]),
            subgoal(vec![3]),
            subgoal(vec![4]),
            subgoal(vec![7]),
        ];
        let with = |ps, rs| SubgoalProperties { ps, rs, re: 4.0 };
        let mut p = vec![
            with(0.5, 1.0),
            with(0.5, 9.0),
            with(0.5, 1.0),
            with(0.5, 1.0),
            with(0.5, 0.5),
        ];
        impose_known_bounds(&mut p, &subgoals, &field, 4);
        // Cell 0: a step to cell 1 and two more to the goal, 3 in all; 9 is above it already.
        assert_eq!((p[0].ps, p[0].rs, p[0].re), (0.5, 3.0, 4.0));
        assert_eq!((p[1].ps, p[1].rs), (0.5, 9.0));
        // The goal's own cell bounds nothing.
        assert_eq!((p[2].ps, p[2].rs), (0.5, 1.0));
        // Cell 4 neighbours cell 1 diagonally: one diagonal step and two straight ones.
        let diagonal = to_cells(DIAGONAL + 2 * STRAIGHT) as f32;
        assert_eq!((p[3].ps, p[3].rs), (0.5, diagonal));
        // Cell 7 lies a straight step below the goal.
        assert_eq!((p[4].ps, p[4].rs), (0.5, 1.0));
        // Where no neighbour is reached, the subgoal cannot lead to the goal.
        let mut q = vec![with(0.7, 1.0)];
        impose_known_bounds(&mut q, &subgoals[..1], &[u, u, u, 0, u, u, u, u], 4);
        assert_eq!((q[0].ps, q[0].rs), (0.0, 1.0));
        // Before the first field nothing is known.
        let mut r = vec![with(0.7, 1.0)];
        impose_known_bounds(&mut r, &subgoals[..1], &[], 4);
        assert_eq!((r[0].ps, r[0].rs), (0.7, 1.0));
    }

    #[test]
    fn select_keeps_the_nearest_then_the_most_promising() {
        let d = [50, 10, 20, 30, 40];
        assert_eq!(
            select(&d, &props(&[0.9, 0.1, 0.2, 0.3, 0.8]), 3),
            vec![1, 2, 0]
        );
        // ps = 0 subgoals are left out while any other exists...
        assert_eq!(
            select(&d, &props(&[0.0, 0.0, 0.5, 0.0, 0.1]), 8),
            vec![2, 4]
        );
        // ...and all kept when none has hope, so the robot still has a move.
        assert_eq!(select(&d, &props(&[0.0; 5]), 8).len(), 5);
    }
}
