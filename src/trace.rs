//! A trial step by step: where the robot stood, where it headed and why (the CLI's `trace`).
//! Two planners' traces of one seed show the step where their ways part and the estimates that
//! parted them.

use crate::grid::distance::{to_cells, UNREACHABLE};
use crate::plan::{Alternative, ChoiceReason, GOAL_ID};
use crate::trial::{Trial, TrialStatus};
use serde::Serialize;

/// One subgoal as the step's plan saw it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TracedSubgoal {
    /// Stable id across steps.
    pub id: u32,
    /// Its representative cell's centre (cell units).
    pub x: f32,
    /// Row.
    pub y: f32,
    /// Travel distance from the robot through known space, cells (`None`: unreachable).
    pub distance_cells: Option<f64>,
    /// The estimates the plan used.
    pub ps: f32,
    /// Cost beyond the subgoal when it leads to the goal, cells.
    pub rs: f32,
    /// Cost of exploring beyond it and turning back, cells.
    pub re: f32,
    /// Place in the chosen order (0: the target); `None` if not searched.
    pub order: Option<usize>,
}

/// One planned step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StepTrace {
    /// Steps taken before this one (0: the first plan).
    pub step: u32,
    /// Where the robot stood when it planned (cell units).
    pub x: f32,
    /// Row.
    pub y: f32,
    /// Cost so far, cells.
    pub cost_cells: f64,
    /// Where it stood after the step.
    pub next_x: f32,
    /// Row.
    pub next_y: f32,
    /// The subgoal it headed for (`None`: the goal itself, or a planner without subgoals).
    pub target: Option<u32>,
    /// Why it headed there (LSP planners).
    pub reason: Option<ChoiceReason>,
    /// Eq. 2 for the chosen order, cells (LSP planners; `None` when not finite).
    pub expected_cost: Option<f64>,
    /// The step's subgoals, in visiting order first, then the unsearched ones.
    pub subgoals: Vec<TracedSubgoal>,
    /// The best order from each searched subgoal, cheapest first (at most `alternatives` of them).
    pub alternatives: Vec<Alternative>,
}

/// Runs `trial` to its end (or `max_steps`) and returns every step's trace, keeping at most
/// `alternatives` orders per step.
pub fn trace_trial(
    trial: &mut Trial,
    max_steps: Option<u32>,
    alternatives: usize,
) -> Vec<StepTrace> {
    let mut out = Vec::new();
    while *trial.status() == TrialStatus::Running
        && max_steps.is_none_or(|m| trial.stats().steps < m)
    {
        let (before, cost) = (trial.pose().position, trial.stats().cost_cells);
        let step = trial.stats().steps;
        trial.step();
        let after = trial.pose().position;
        // No plan on the last move straight onto the goal (nor on a failed one): nothing of the
        // step before is shown as this one's.
        let planned = trial.stage_times().is_some();
        let explanation = trial.explanation().filter(|_| planned);
        let views = if planned { trial.subgoals() } else { &[] };
        let mut subgoals: Vec<TracedSubgoal> = views
            .iter()
            .map(|view| TracedSubgoal {
                id: view.subgoal.id,
                x: view.subgoal.point.x,
                y: view.subgoal.point.y,
                distance_cells: (view.subgoal.robot_distance != UNREACHABLE)
                    .then(|| to_cells(view.subgoal.robot_distance)),
                ps: view.properties.ps,
                rs: view.properties.rs,
                re: view.properties.re,
                order: view.order,
            })
            .collect();
        subgoals.sort_by_key(|s| (s.order.is_none(), s.order, s.id));
        let target = explanation
            .as_ref()
            .and_then(|e| e.order.first().copied())
            .filter(|&id| id != GOAL_ID);
        out.push(StepTrace {
            step,
            x: before.x,
            y: before.y,
            cost_cells: cost,
            next_x: after.x,
            next_y: after.y,
            target,
            reason: explanation.as_ref().map(|e| e.reason),
            expected_cost: explanation
                .as_ref()
                .map(|e| e.expected_cost)
                .filter(|c| c.is_finite()),
            subgoals,
            alternatives: explanation
                .map(|e| e.alternatives.into_iter().take(alternatives).collect())
                .unwrap_or_default(),
        });
    }
    out
}

/// The first step at which two traces of one seed stood in different places after moving
/// (`None`: they never part, up to the shorter trace).
pub fn first_divergence(a: &[StepTrace], b: &[StepTrace]) -> Option<u32> {
    a.iter()
        .zip(b)
        .find(|(p, q)| (p.next_x, p.next_y) != (q.next_x, q.next_y))
        .map(|(p, _)| p.step)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::EnvKind;
    use crate::plan::PlannerKind;

    fn trial(kind: PlannerKind, seed: u64) -> Trial {
        let env = EnvKind::JIntersection;
        let world = env.generate(seed).unwrap();
        Trial::in_env(world, kind, env.sim_config(), Some(env)).unwrap()
    }

    #[test]
    fn the_trace_follows_the_trajectory_and_adds_up_to_the_cost() {
        let mut t = trial(PlannerKind::LspOracle, 3);
        let steps = trace_trial(&mut t, None, 3);
        assert!(*t.status() == TrialStatus::Succeeded);
        assert_eq!(steps.len() as u32, t.stats().steps);
        let (start, goal) = (t.trajectory()[0], t.world().goal);
        assert_eq!((steps[0].x, steps[0].y), (start.x, start.y));
        let last = steps.last().unwrap();
        assert_eq!((last.next_x, last.next_y), (goal.x, goal.y));
        // The move straight onto the goal plans nothing.
        assert!(last.reason.is_none() && last.subgoals.is_empty());
        for (k, s) in steps.iter().enumerate() {
            assert_eq!(s.step, k as u32);
            assert!(s.alternatives.len() <= 3);
            // The target is the subgoal of order 0, and the subgoals come in visiting order.
            if let Some(target) = s.target {
                assert_eq!(s.subgoals[0].id, target);
                assert_eq!(s.subgoals[0].order, Some(0));
            }
            let orders: Vec<_> = s.subgoals.iter().filter_map(|g| g.order).collect();
            assert!(orders.windows(2).all(|w| w[0] < w[1]));
        }
        // Each step starts where the last one ended, and its cost (a polyline of at most one
        // step's length) is at least the straight line it moved.
        let step_cells = (t.config().step_m / t.world().resolution) as f64;
        for w in steps.windows(2) {
            assert_eq!((w[1].x, w[1].y), (w[0].next_x, w[0].next_y));
            let moved = ((w[0].next_x - w[0].x).hypot(w[0].next_y - w[0].y)) as f64;
            let cost = w[1].cost_cells - w[0].cost_cells;
            assert!(
                cost >= moved - 1e-3 && cost <= step_cells + 1e-3,
                "{cost} {moved}"
            );
        }
        assert!(steps
            .iter()
            .any(|s| s.reason.is_some() && !s.subgoals.is_empty()));
    }

    #[test]
    fn a_trace_stops_where_asked_and_optimistic_explains_nothing() {
        let mut t = trial(PlannerKind::Optimistic, 3);
        let steps = trace_trial(&mut t, Some(4), 5);
        assert_eq!(steps.len(), 4);
        assert!(steps
            .iter()
            .all(|s| s.reason.is_none() && s.subgoals.is_empty()));
    }

    #[test]
    fn two_traces_part_where_their_positions_first_differ() {
        let mut a = trial(PlannerKind::Optimistic, 3);
        let a = trace_trial(&mut a, Some(10), 0);
        assert_eq!(first_divergence(&a, &a), None);
        let mut b = a.clone();
        b[6].next_x += 1.0;
        b[8].next_y += 1.0;
        assert_eq!(first_divergence(&a, &b), Some(6));
    }
}
