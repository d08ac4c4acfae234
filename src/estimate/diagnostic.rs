//! Where a learned estimator's errors cost: the oracle's `ps` in place of the learned one for
//! the subgoals of one kind, the learned `rs` and `re` kept (`lsp-gnn eval --oracle-ps`). A
//! research tool, not a planner: it reads the true map.
//!
//! A subgoal is on the room side when most of the observed free cells beside its frontier
//! cells (8-neighbours) are room cells; else (hallway, door, colours) it is on the other side.

use super::oracle::OracleEstimator;
use super::{EstimateError, EstimatorInput, SubgoalEstimator, SubgoalProperties};
use crate::env::{Cell, SemanticClass};
use crate::frontier::Subgoal;
use crate::grid::Grid;

/// Which subgoals get the oracle's `ps`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PsScope {
    /// Every subgoal.
    All,
    /// Subgoals on the room side.
    Room,
    /// Subgoals on the other side (hallways, doors, colours).
    Other,
}

impl PsScope {
    /// The scope the CLI names `all`, `room` or `other`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "all" => Some(Self::All),
            "room" => Some(Self::Room),
            "other" => Some(Self::Other),
            _ => None,
        }
    }

    fn includes(self, partial: &Grid<Cell>, subgoal: &Subgoal) -> bool {
        match self {
            Self::All => true,
            Self::Room => on_room_side(partial, subgoal),
            Self::Other => !on_room_side(partial, subgoal),
        }
    }
}

/// Whether most observed free cells beside `subgoal`'s frontier cells are room cells.
pub fn on_room_side(partial: &Grid<Cell>, subgoal: &Subgoal) -> bool {
    let (mut room, mut other) = (0usize, 0usize);
    for &c in &subgoal.cells {
        let (x, y) = partial.coords(c);
        for dy in -1..=1 {
            for dx in -1..=1 {
                match partial.get(x as i64 + dx, y as i64 + dy) {
                    Some(Cell::Free(SemanticClass::Room)) => room += 1,
                    Some(Cell::Free(_)) => other += 1,
                    _ => {}
                }
            }
        }
    }
    room > other
}

/// `learned` with the oracle's `ps` for the subgoals in `scope`.
pub struct OraclePs {
    scope: PsScope,
    learned: Box<dyn SubgoalEstimator>,
    oracle: OracleEstimator,
}

impl OraclePs {
    /// `learned`'s estimates, `ps` from `oracle` within `scope`.
    pub fn new(
        scope: PsScope,
        learned: Box<dyn SubgoalEstimator>,
        oracle: OracleEstimator,
    ) -> Self {
        Self {
            scope,
            learned,
            oracle,
        }
    }
}

impl SubgoalEstimator for OraclePs {
    fn name(&self) -> &'static str {
        self.learned.name()
    }

    fn estimate(
        &mut self,
        input: &EstimatorInput,
    ) -> Result<Vec<SubgoalProperties>, EstimateError> {
        let mut estimates = self.learned.estimate(input)?;
        let labels = self.oracle.labels(input);
        for ((estimate, label), subgoal) in estimates.iter_mut().zip(&labels).zip(input.subgoals) {
            if self.scope.includes(input.partial, subgoal) {
                estimate.ps = label.ps;
            }
        }
        Ok(estimates)
    }

    fn stage_times(&self) -> crate::timing::StageTimes {
        self.learned.stage_times()
    }

    fn last_graph(&self) -> Option<&crate::graph::Graph> {
        self.learned.last_graph()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimate::oracle::tests::Scene;
    use crate::estimate::ConstantEstimator;

    #[test]
    fn only_the_subgoals_in_scope_get_the_oracles_ps() {
        // A corridor (hallway cells) whose left end runs into a room (room cells, a dead end);
        // the goal is at the corridor's right end. The robot has seen columns 8..=14.
        let rows = [
            "########################",
            "#rrrrrrrrr..............",
            "#rrrrrrrrr..............",
            "#rrrrrrrrr..............",
            "########################",
        ];
        let scene = Scene::new(&rows, (11, 2), (21, 2), 8..=14);
        let (left, right) = scene.left_right();
        // The left frontier (column 7) borders room cells (column 8), the right one (column 15)
        // hallway cells (column 14).
        assert!(on_room_side(&scene.partial, &scene.subgoals[left]));
        assert!(!on_room_side(&scene.partial, &scene.subgoals[right]));
        let learned = SubgoalProperties {
            ps: 0.3,
            rs: 7.0,
            re: 11.0,
        };
        let run = |scope| {
            OraclePs::new(
                scope,
                Box::new(ConstantEstimator(learned)),
                OracleEstimator::new(&scene.world, 0.3),
            )
            .estimate(&scene.input())
            .unwrap()
        };
        let all = run(PsScope::All);
        assert_eq!((all[left].ps, all[right].ps), (0.0, 1.0));
        let room = run(PsScope::Room);
        assert_eq!((room[left].ps, room[right].ps), (0.0, 0.3));
        let other = run(PsScope::Other);
        assert_eq!((other[left].ps, other[right].ps), (0.3, 1.0));
        for estimate in all.iter().chain(&room).chain(&other) {
            assert_eq!((estimate.rs, estimate.re), (learned.rs, learned.re));
        }
    }
}
