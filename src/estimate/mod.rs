//! Subgoal property estimates (`ps`, `rs`, `re` of paper Eq. 2): the contract every source of
//! predictions implements, the simple estimators, the oracle from the true map (the training
//! labels), and the runtime that evaluates learned models (ONNX, `onnx`).
//!
//! Conventions: `rs` is the whole travel distance from the subgoal to the goal through unknown
//! space (not an excess over the optimistic distance); `re` is the whole exploration round trip.
//! Both are in cells. The planner adds `D(robot, subgoal)` itself.

pub mod diagnostic;
pub mod learned;
pub mod models;
pub mod onnx;
pub mod oracle;

use crate::env::{Cell, Pose};
use crate::frontier::Subgoal;
use crate::grid::Grid;
use glam::Vec2;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The learned properties of one subgoal (paper §IV).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubgoalProperties {
    /// Probability that the goal is reached by exploring beyond this subgoal.
    pub ps: f32,
    /// Expected cost beyond the subgoal when it succeeds, cells.
    pub rs: f32,
    /// Expected cost of exploring beyond it and turning back when it fails, cells.
    pub re: f32,
}

/// What an estimator sees: the robot's observation and the current subgoals.
#[derive(Clone, Copy, Debug)]
pub struct EstimatorInput<'a> {
    /// The robot's partial map.
    pub partial: &'a Grid<Cell>,
    /// The robot's pose.
    pub robot: Pose,
    /// The goal (cell units).
    pub goal: Vec2,
    /// The subgoals to estimate, in the order the answer must follow.
    pub subgoals: &'a [Subgoal],
    /// Metres per cell.
    pub resolution: f32,
    /// The frontier cells of `partial` (any order), when the caller keeps them; `None`: an
    /// estimator that needs them scans the map.
    pub frontier: Option<&'a [usize]>,
}

/// Why an estimate was unusable.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum EstimateError {
    /// The estimator returned the wrong number of estimates.
    #[error("estimator {estimator} returned {got} estimates for {expected} subgoals")]
    WrongCount {
        /// Estimator name.
        estimator: &'static str,
        /// Subgoals asked about.
        expected: usize,
        /// Estimates returned.
        got: usize,
    },
    /// A value was NaN or infinite.
    #[error("estimator {estimator} gave a non-finite {field} = {value} for subgoal {subgoal}")]
    NonFinite {
        /// Estimator name.
        estimator: &'static str,
        /// "ps", "rs" or "re".
        field: &'static str,
        /// The value.
        value: f32,
        /// Subgoal id.
        subgoal: u32,
    },
    /// The estimator itself failed (e.g. a model could not run).
    #[error("estimator {estimator} failed: {message}")]
    Failed {
        /// Estimator name.
        estimator: &'static str,
        /// What went wrong.
        message: String,
    },
}

/// A source of subgoal properties.
pub trait SubgoalEstimator: Send {
    /// Name as the CLI spells it.
    fn name(&self) -> &'static str;
    /// One estimate per subgoal of `input`, in order.
    fn estimate(&mut self, input: &EstimatorInput)
        -> Result<Vec<SubgoalProperties>, EstimateError>;
    /// Time the last estimate spent per stage, where the estimator knows (the planner counts
    /// the rest as inference).
    fn stage_times(&self) -> crate::timing::StageTimes {
        crate::timing::StageTimes::default()
    }
    /// The graph the estimator read at its last estimate, if it reads one.
    fn last_graph(&self) -> Option<&crate::graph::Graph> {
        None
    }
}

/// Checks estimates before they reach the search: the count must match and every value must be
/// finite (else an error naming the value); `ps` is clamped to [0, 1], `rs` and `re` to ≥ 0.
pub fn validate(
    estimator: &'static str,
    subgoals: &[Subgoal],
    estimates: Vec<SubgoalProperties>,
) -> Result<Vec<SubgoalProperties>, EstimateError> {
    if estimates.len() != subgoals.len() {
        return Err(EstimateError::WrongCount {
            estimator,
            expected: subgoals.len(),
            got: estimates.len(),
        });
    }
    estimates
        .into_iter()
        .zip(subgoals)
        .map(|(p, s)| {
            for (field, value) in [("ps", p.ps), ("rs", p.rs), ("re", p.re)] {
                if !value.is_finite() {
                    return Err(EstimateError::NonFinite {
                        estimator,
                        field,
                        value,
                        subgoal: s.id,
                    });
                }
            }
            Ok(SubgoalProperties {
                ps: p.ps.clamp(0.0, 1.0),
                rs: p.rs.max(0.0),
                re: p.re.max(0.0),
            })
        })
        .collect()
}

/// The same properties for every subgoal.
#[derive(Clone, Copy, Debug)]
pub struct ConstantEstimator(pub SubgoalProperties);

impl SubgoalEstimator for ConstantEstimator {
    fn name(&self) -> &'static str {
        "constant"
    }
    fn estimate(
        &mut self,
        input: &EstimatorInput,
    ) -> Result<Vec<SubgoalProperties>, EstimateError> {
        Ok(vec![self.0; input.subgoals.len()])
    }
}

/// Seeded random properties, fixed per subgoal id (so a subgoal keeps its estimate as it
/// persists): `ps` uniform in [0, 1], `rs`, `re` uniform in [0, `max_cost`].
#[derive(Clone, Copy, Debug)]
pub struct RandomEstimator {
    /// Seed of the stream.
    pub seed: u64,
    /// Upper end of the costs, cells.
    pub max_cost: f32,
}

impl SubgoalEstimator for RandomEstimator {
    fn name(&self) -> &'static str {
        "random"
    }
    fn estimate(
        &mut self,
        input: &EstimatorInput,
    ) -> Result<Vec<SubgoalProperties>, EstimateError> {
        Ok(input
            .subgoals
            .iter()
            .map(|s| {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
                    self.seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ s.id as u64,
                );
                SubgoalProperties {
                    ps: rng.random_range(0.0..=1.0),
                    rs: rng.random_range(0.0..=self.max_cost),
                    re: rng.random_range(0.0..=self.max_cost),
                }
            })
            .collect())
    }
}

/// Returns NaN for everything: tests that bad predictions never reach the search.
#[derive(Clone, Copy, Debug, Default)]
pub struct NanEstimator;

impl SubgoalEstimator for NanEstimator {
    fn name(&self) -> &'static str {
        "nan"
    }
    fn estimate(
        &mut self,
        input: &EstimatorInput,
    ) -> Result<Vec<SubgoalProperties>, EstimateError> {
        Ok(vec![
            SubgoalProperties {
                ps: f32::NAN,
                rs: f32::NAN,
                re: f32::NAN
            };
            input.subgoals.len()
        ])
    }
}

/// The stress estimators of the reliability tests and `lsp-gnn soak`, by name.
pub const STRESS_ESTIMATORS: [&str; 6] = ["ps=0.5", "ps=0", "ps=1", "random", "nan", "dead-ends"];

/// A stress estimator for `world` (`seed` seeds the random one): constant `ps` 0.5, 0 or 1
/// (`rs = re = 50`), random (fixed per subgoal id), NaN, or `ps = 1` exactly on dead ends.
pub fn stress_estimator(
    name: &str,
    world: &crate::env::World,
    seed: u64,
    inflation_m: f32,
) -> Result<Box<dyn SubgoalEstimator>, String> {
    let constant = |ps| {
        Box::new(ConstantEstimator(SubgoalProperties {
            ps,
            rs: 50.0,
            re: 50.0,
        }))
    };
    Ok(match name {
        "ps=0.5" => constant(0.5),
        "ps=0" => constant(0.0),
        "ps=1" => constant(1.0),
        "random" => Box::new(RandomEstimator {
            seed,
            max_cost: 300.0,
        }),
        "nan" => Box::new(NanEstimator),
        "dead-ends" => Box::new(oracle::OracleEstimator::inverted(world, inflation_m)),
        other => {
            return Err(format!(
                "unknown stress estimator {other:?} (expected one of: {})",
                STRESS_ESTIMATORS.join(", ")
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn subgoal(id: u32) -> Subgoal {
        Subgoal {
            id,
            cell: 0,
            point: Vec2::ZERO,
            cells: vec![0],
            robot_distance: 0,
        }
    }

    #[test]
    fn validation_clamps_ranges_and_rejects_non_finite_values() {
        let subgoals = [subgoal(4), subgoal(9)];
        let ok = validate(
            "t",
            &subgoals,
            vec![
                SubgoalProperties {
                    ps: 1.5,
                    rs: -3.0,
                    re: 2.0,
                },
                SubgoalProperties {
                    ps: -0.1,
                    rs: 1.0,
                    re: -1.0,
                },
            ],
        )
        .unwrap();
        assert_eq!(
            ok[0],
            SubgoalProperties {
                ps: 1.0,
                rs: 0.0,
                re: 2.0
            }
        );
        assert_eq!(
            ok[1],
            SubgoalProperties {
                ps: 0.0,
                rs: 1.0,
                re: 0.0
            }
        );
        let err = validate(
            "t",
            &subgoals,
            vec![
                ok[0],
                SubgoalProperties {
                    ps: 0.5,
                    rs: f32::INFINITY,
                    re: 0.0,
                },
            ],
        )
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "estimator t gave a non-finite rs = inf for subgoal 9"
        );
        assert!(matches!(
            validate("t", &subgoals, vec![ok[0]]),
            Err(EstimateError::WrongCount {
                expected: 2,
                got: 1,
                ..
            })
        ));
    }

    #[test]
    fn random_estimates_are_fixed_per_subgoal_id() {
        let partial = Grid::new(1, 1, Cell::Unknown);
        let input = |s: &'static [Subgoal]| EstimatorInput {
            partial: &partial,
            robot: Pose::at(Vec2::ZERO),
            goal: Vec2::ZERO,
            subgoals: s,
            resolution: 0.4,
            frontier: None,
        };
        let a: &'static [Subgoal] = Box::leak(vec![subgoal(1), subgoal(2)].into_boxed_slice());
        let b: &'static [Subgoal] = Box::leak(vec![subgoal(2)].into_boxed_slice());
        let mut e = RandomEstimator {
            seed: 3,
            max_cost: 100.0,
        };
        let first = e.estimate(&input(a)).unwrap();
        let second = e.estimate(&input(b)).unwrap();
        assert_eq!(first[1], second[0]);
        assert_ne!(first[0], first[1]);
        assert!(first
            .iter()
            .all(|p| (0.0..=1.0).contains(&p.ps) && p.rs >= 0.0 && p.re <= 100.0));
    }
}
