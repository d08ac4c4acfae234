//! Planners: what the robot does next, given what it has seen. Every planner answers the same
//! question through [`Planner::plan`]: a path of grid cells from the robot's cell onward.

pub mod known;
pub mod lsp;
pub mod optimistic;
pub mod ordering;
pub mod route;

use crate::env::EnvKind;
use crate::env::Pose;
use crate::env::World;
use crate::estimate::learned::{LearnedEstimator, ModelKind};
use crate::estimate::models::embedded;
use crate::estimate::oracle::OracleEstimator;
use crate::estimate::{SubgoalEstimator, SubgoalProperties};
use crate::frontier::Subgoal;
use crate::sim::{PartialMap, SimConfig};
use crate::timing::StageTimes;
use glam::Vec2;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use thiserror::Error;

/// ONNX models for the learned planners in place of the embedded ones (e.g. from files).
#[derive(Clone, Debug, Default)]
pub struct Models {
    /// The LSP-GNN model's bytes.
    pub gnn: Option<Arc<[u8]>>,
    /// The LSP-Local model's bytes.
    pub local: Option<Arc<[u8]>>,
    /// Platt scaling `[a, b]` of LSP-GNN's ps: `ps = sigmoid(a · logit + b)` (none: as trained).
    pub gnn_platt: Option<[f32; 2]>,
    /// Platt scaling of LSP-Local's ps.
    pub local_platt: Option<[f32; 2]>,
    /// LSP-GNN's fallback toward Optimistic where its ensemble disagrees
    /// ([`LearnedEstimator::with_fallback`]; none: off).
    pub gnn_fallback: Option<[f32; 2]>,
    /// The learned planners' optimistic margin ([`lsp::LspPlanner::with_optimistic_margin`];
    /// none: the environment's, [`crate::estimate::models::optimistic_margin`]).
    pub optimistic_margin: Option<f64>,
    /// The learned planners' smoothing of estimates over steps
    /// ([`lsp::LspPlanner::with_smoothing`]; none: off).
    pub smoothing: Option<f32>,
    /// Diagnosis only: the learned planners get the oracle's `ps` for the subgoals in this
    /// scope ([`crate::estimate::diagnostic::OraclePs`]; none: off).
    pub oracle_ps: Option<crate::estimate::diagnostic::PsScope>,
}

impl Models {
    fn get(&self, kind: ModelKind) -> Option<&[u8]> {
        match kind {
            ModelKind::Gnn => self.gnn.as_deref(),
            ModelKind::Local => self.local.as_deref(),
        }
    }
}

/// The environments with embedded models, for messages.
fn with_models() -> String {
    EnvKind::ALL
        .iter()
        .filter(|&&e| embedded(e, ModelKind::Gnn).is_some())
        .map(|e| e.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// What a planner sees at a step.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// The robot's partial map (cells as observed).
    pub partial: &'a PartialMap,
    /// Where the robot is.
    pub robot: Pose,
    /// Where it must go (cell units).
    pub goal: Vec2,
    /// Metres per cell.
    pub resolution: f32,
}

impl Observation<'_> {
    /// The row-major index of the robot's cell.
    pub fn robot_cell(&self) -> Result<usize, PlanError> {
        let p = self.robot.position;
        self.partial
            .grid
            .index_of_point(p)
            .ok_or(PlanError::RobotOutside { x: p.x, y: p.y })
    }
}

/// A planner's answer: the cells to follow, starting with the robot's own cell.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Row-major cell indices, first the robot's cell, last the cell the plan heads for.
    pub path: Vec<usize>,
}

/// Why a planner could not plan.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum PlanError {
    /// Nothing the planner believes reachable leads to the goal.
    #[error("no path from the robot at ({x:.1}, {y:.1}) to the goal in what the {planner} planner knows")]
    NoPath {
        /// The planner's name.
        planner: &'static str,
        /// Robot column.
        x: f32,
        /// Robot row.
        y: f32,
    },
    /// The robot is not on the map.
    #[error("the robot at ({x}, {y}) is outside the map")]
    RobotOutside {
        /// Robot column.
        x: f32,
        /// Robot row.
        y: f32,
    },
}

/// A subgoal as the last plan saw it: its estimate and its place in the chosen order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SubgoalView {
    /// The subgoal.
    pub subgoal: Subgoal,
    /// Its estimated (validated) properties.
    pub properties: SubgoalProperties,
    /// Position in the best order (0 = the one the robot heads for); `None` if not searched.
    pub order: Option<usize>,
    /// A second estimator's properties for the same subgoal at the same observation, when the
    /// planner was given one ([`Planner::set_second_opinion`]) and it answered.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub second_opinion: Option<SubgoalProperties>,
}

/// The id that stands for the goal itself in an [`Explanation`]: with the goal in known space
/// and Optimistic's route crossing unknown space, LSP weighs the known route (a
/// sure choice: `ps = 1`, `rs = re = 0`) against the subgoals.
pub const GOAL_ID: u32 = u32::MAX;

/// Why the planner heads for its current target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChoiceReason {
    /// The order of least expected cost starts there.
    Cheapest,
    /// Last step's target, kept because the last step revealed nothing.
    KeptNothingNew,
    /// Last step's target, kept because switching would save no more than the switch margin.
    KeptWithinMargin,
    /// The subgoal Optimistic's route leaves through: its best order costs no more than the
    /// optimistic margin above the cheapest.
    OptimisticWithinMargin,
    /// No order has a finite cost (subgoals cut off from each other): the nearest first.
    NearestFallback,
}

/// The best order that starts with one subgoal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Alternative {
    /// The subgoal tried first.
    pub first: u32,
    /// Eq. 2 for `order` (cells; infinite when no order from there is finite).
    pub expected_cost: f64,
    /// Subgoal ids, in visiting order.
    pub order: Vec<u32>,
}

/// Why an LSP planner chose its target at the last step (paper Eq. 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Explanation {
    /// The chosen visiting order, subgoal ids (first: the target).
    pub order: Vec<u32>,
    /// Eq. 2 for that order, cells.
    pub expected_cost: f64,
    /// Why the order starts where it does.
    pub reason: ChoiceReason,
    /// How much expected cost a switch must save, cells.
    pub switch_margin: f64,
    /// How much more expected cost (a fraction of the cheapest) keeping to Optimistic's way may
    /// cost.
    pub optimistic_margin: f64,
    /// For every searched subgoal, the best order that starts with it, cheapest first.
    pub alternatives: Vec<Alternative>,
}

/// Decides where the robot goes next.
pub trait Planner: Send {
    /// The planner's name as the CLI and the wasm API spell it.
    fn name(&self) -> &'static str;
    /// The path to follow from the robot's cell, replanned every step.
    fn plan(&mut self, observation: &Observation) -> Result<Plan, PlanError>;
    /// The subgoals of the last plan (empty for planners without subgoals).
    fn subgoals(&self) -> &[SubgoalView] {
        &[]
    }
    /// Time the last plan spent per stage, where the planner knows (the trial counts the rest
    /// of `plan` as motion planning).
    fn stage_times(&self) -> StageTimes {
        StageTimes::default()
    }
    /// Why the last plan could not use its estimator's predictions (NaN, wrong count, a failed
    /// model), if it could not; the plan then explored without them.
    fn estimate_error(&self) -> Option<&str> {
        None
    }
    /// The graph the planner's estimator read at the last plan (LSP-GNN).
    fn graph(&self) -> Option<&crate::graph::Graph> {
        None
    }
    /// Why the last plan chose its target (planners that order subgoals).
    fn explanation(&self) -> Option<Explanation> {
        None
    }
    /// Asks `estimator` too, at every later step, for the properties of the same subgoals
    /// (shown beside the planner's own; the plan does not use them). Planners without
    /// subgoal estimates refuse.
    fn set_second_opinion(&mut self, estimator: Box<dyn SubgoalEstimator>) -> Result<(), String> {
        drop(estimator);
        Err(format!(
            "the {} planner has no subgoal predictions to compare",
            self.name()
        ))
    }
}

/// The planners this build provides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlannerKind {
    /// Plans on the true map: the lower bound on cost.
    Known,
    /// Treats unknown space as free: the paper's non-learned baseline.
    Optimistic,
    /// LSP with perfect subgoal properties from the true map.
    #[serde(rename = "lsp-oracle")]
    LspOracle,
    /// LSP with properties from the graph neural network (the paper's planner).
    #[serde(rename = "lsp-gnn")]
    LspGnn,
    /// LSP with properties from the per-node network (the paper's learned baseline).
    #[serde(rename = "lsp-local")]
    LspLocal,
}

impl PlannerKind {
    /// Every planner kind.
    pub const ALL: [PlannerKind; 5] = [
        PlannerKind::Known,
        PlannerKind::Optimistic,
        PlannerKind::LspOracle,
        PlannerKind::LspGnn,
        PlannerKind::LspLocal,
    ];
    /// The planners that need no learned model.
    pub const MODEL_FREE: [PlannerKind; 3] = [
        PlannerKind::Known,
        PlannerKind::Optimistic,
        PlannerKind::LspOracle,
    ];

    /// The name used by the CLI and the wasm API.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Known => "known",
            PlannerKind::Optimistic => "optimistic",
            PlannerKind::LspOracle => "lsp-oracle",
            PlannerKind::LspGnn => "lsp-gnn",
            PlannerKind::LspLocal => "lsp-local",
        }
    }

    /// Parses a name as given by [`PlannerKind::name`].
    pub fn parse(name: &str) -> Result<PlannerKind, String> {
        match name.trim().to_ascii_lowercase().as_str() {
            "known" => Ok(PlannerKind::Known),
            "optimistic" => Ok(PlannerKind::Optimistic),
            "lsp-oracle" => Ok(PlannerKind::LspOracle),
            "lsp-gnn" => Ok(PlannerKind::LspGnn),
            "lsp-local" => Ok(PlannerKind::LspLocal),
            other => Err(format!("unknown planner {other:?} (expected one of: known, optimistic, lsp-oracle, lsp-gnn, lsp-local)")),
        }
    }

    /// A planner of this kind for `world` (Known reads the true map; the others only
    /// observations). Learned planners use the embedded model trained for `env`; without one
    /// (or without `env`, e.g. for a map file) the error says so.
    pub fn build(
        self,
        world: &World,
        config: &SimConfig,
        env: Option<EnvKind>,
    ) -> Result<Box<dyn Planner>, String> {
        self.build_with(world, config, env, &Models::default())
    }

    /// Like [`PlannerKind::build`], with `models` in place of the embedded ones where given.
    pub fn build_with(
        self,
        world: &World,
        config: &SimConfig,
        env: Option<EnvKind>,
        models: &Models,
    ) -> Result<Box<dyn Planner>, String> {
        let learned = |kind: ModelKind| -> Result<Box<dyn Planner>, String> {
            let bytes: &[u8] = match models.get(kind) {
                Some(bytes) => bytes,
                None => {
                    let env = env.ok_or_else(|| format!("{} needs a trained model: give the environment the map is like, or a model file (embedded models exist for: {})", self.name(), with_models()))?;
                    embedded(env, kind).ok_or_else(|| format!("no {} model for {} is embedded (embedded models exist for: {}); give a model file", self.name(), env.name(), with_models()))?
                }
            };
            let platt = match kind {
                ModelKind::Gnn => models.gnn_platt,
                ModelKind::Local => models.local_platt,
            };
            let mut estimator = LearnedEstimator::from_bytes(kind, bytes)
                .map_err(|e| format!("{} model: {e}", self.name()))?;
            if let Some([a, b]) = platt {
                estimator = estimator
                    .with_platt(a, b)
                    .map_err(|e| format!("{}: {e}", self.name()))?;
            }
            if let (ModelKind::Gnn, Some([k, t])) = (kind, models.gnn_fallback) {
                estimator = estimator
                    .with_fallback(k, t)
                    .map_err(|e| format!("{}: {e}", self.name()))?;
            }
            let margin = models
                .optimistic_margin
                .unwrap_or_else(|| crate::estimate::models::optimistic_margin(env, kind));
            let estimator: Box<dyn SubgoalEstimator> = match models.oracle_ps {
                None => Box::new(estimator),
                Some(scope) => Box::new(crate::estimate::diagnostic::OraclePs::new(
                    scope,
                    Box::new(estimator),
                    OracleEstimator::new(world, config.inflation_m),
                )),
            };
            Ok(Box::new(
                lsp::LspPlanner::new(self.name(), world, config, estimator)
                    .with_optimistic_margin(margin)
                    .with_smoothing(models.smoothing.unwrap_or(1.0)),
            ))
        };
        Ok(match self {
            PlannerKind::Known => Box::new(known::KnownPlanner::new(world, config)),
            PlannerKind::Optimistic => Box::new(optimistic::OptimisticPlanner::new(world, config)),
            PlannerKind::LspOracle => Box::new(lsp::LspPlanner::new(
                "lsp-oracle",
                world,
                config,
                Box::new(OracleEstimator::new(world, config.inflation_m)),
            )),
            PlannerKind::LspGnn => return learned(ModelKind::Gnn),
            PlannerKind::LspLocal => return learned(ModelKind::Local),
        })
    }
}
