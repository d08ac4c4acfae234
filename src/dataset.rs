//! Training data (paper §V-C): trials driven by the Known or the Optimistic planner (alternating by
//! seed, for diversity), and at sampled steps the graph of the observation with the oracle's labels
//! for every subgoal node. One [`Sample`] per recorded step; `training/README.md` documents the
//! on-disk form (gzip JSON Lines, one sample per line).

use crate::env::World;
use crate::estimate::oracle::{class_weights, OracleEstimator};
use crate::estimate::EstimatorInput;
use crate::frontier::Grouping;
use crate::graph::{self, NodeKind};
use crate::plan::PlannerKind;
use crate::sim::SimConfig;
use crate::trial::{Trial, TrialError};
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

/// Version of the sample format.
pub const FORMAT_VERSION: u32 = 1;

/// One recorded step: the graph's tensors and the labels, in the layout PyTorch Geometric uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Environment name.
    pub env: String,
    /// Map seed.
    pub seed: u64,
    /// Step of the trial.
    pub step: u32,
    /// The planner that drove the trial.
    pub planner: String,
    /// Node features, `[num_nodes][6]`: red or room, blue, other, degree/4, is_subgoal, is_goal.
    pub x: Vec<[f32; 6]>,
    /// LSP-Local inputs, `[num_nodes][7]`: `x` plus distance to goal / 100 cells.
    pub local_x: Vec<[f32; 7]>,
    /// `[2][num_edges]`: sources and targets, both directions of every edge.
    pub edge_index: [Vec<usize>; 2],
    /// `[num_edges]`: edge length / 100 cells.
    pub edge_attr: Vec<f32>,
    /// `[num_nodes]`: 1 for subgoal nodes (the loss mask).
    pub is_subgoal: Vec<u8>,
    /// `[num_nodes]`: label ps (0 off subgoals).
    pub ps: Vec<f32>,
    /// `[num_nodes]`: label rs, cells.
    pub rs: Vec<f32>,
    /// `[num_nodes]`: label re, cells.
    pub re: Vec<f32>,
    /// `[num_nodes]`: classification weight (0 off subgoals).
    pub weight: Vec<f32>,
    /// `[num_nodes][2]`: node positions, cell units (for plots).
    pub pos: Vec<[f32; 2]>,
    /// `[num_nodes][2]`: the straight line to the goal against the known walls
    /// ([`graph::goal_sight`]); absent from data written before it.
    #[serde(default)]
    pub goal_sight: Vec<[f32; 2]>,
    /// `[num_nodes][3]`: what lies around each node ([`graph::openness`]); absent from data
    /// written before it.
    #[serde(default)]
    pub openness: Vec<[f32; 3]>,
    /// `[num_nodes][2]`: where the unknown around each node lies against the goal
    /// ([`graph::facing`]); absent from data written before it.
    #[serde(default)]
    pub facing: Vec<[f32; 2]>,
}

/// The planner that drives the data trial of `seed`: Known for even seeds, Optimistic for odd.
pub fn driver(seed: u64) -> PlannerKind {
    if seed.is_multiple_of(2) {
        PlannerKind::Known
    } else {
        PlannerKind::Optimistic
    }
}

/// Runs the data trial of `seed` on `world`, recording each step with probability `sample`
/// (a seeded coin, so the same seed records the same steps). Steps with no subgoal, and steps
/// where the robot reaches the goal through known space (LSP then drives straight to it and
/// asks no estimator), are skipped; a goal observed but cut off from the robot is recorded.
pub fn samples(
    env: &str,
    seed: u64,
    world: World,
    sample: f64,
    config: SimConfig,
) -> Result<Vec<Sample>, TrialError> {
    samples_driven_by(
        env,
        seed,
        world,
        sample,
        config,
        driver(seed),
        None,
        Grouping::default(),
    )
}

/// Like [`samples`] with the trial driven by `planner` (a learned one with the embedded model of
/// `env_kind`): data from the states that planner visits, labelled by the oracle as any other;
/// the subgoals are grouped the way `grouping` says.
#[allow(clippy::too_many_arguments)]
pub fn samples_driven_by(
    env: &str,
    seed: u64,
    world: World,
    sample: f64,
    config: SimConfig,
    planner: PlannerKind,
    env_kind: Option<crate::env::EnvKind>,
    grouping: Grouping,
) -> Result<Vec<Sample>, TrialError> {
    let mut oracle = OracleEstimator::new(&world, config.inflation_m);
    let radius = config.inflation_m / world.resolution;
    let goal = world.goal;
    let resolution = world.resolution;
    let mut trial = Trial::in_env(world, planner, config, env_kind)?;
    let mut coin = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5341_4d50);
    let mut out = Vec::new();
    let mut step = 0u32;
    let mut kept = graph::KeptGraph::new();
    while !trial.stats().done {
        if coin.random_bool(sample.clamp(0.0, 1.0)) {
            let partial = &trial.partial().grid;
            let (subgoals, graph) = graph::observe_reusing(
                partial,
                trial.pose().position,
                goal,
                radius,
                &mut kept,
                grouping,
            );
            let input = EstimatorInput {
                partial,
                robot: trial.pose(),
                goal,
                subgoals: &subgoals,
                resolution,
                frontier: None,
            };
            if !subgoals.is_empty() && !oracle.goal_in_known_reach(&input) {
                let labels = oracle.labels(&input);
                let weights = class_weights(&labels.iter().map(|l| l.ps).collect::<Vec<_>>());
                let n = graph.nodes.len();
                let (mut ps, mut rs, mut re, mut weight) =
                    (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                let mut is_subgoal = vec![0u8; n];
                for (i, node) in graph.nodes.iter().enumerate() {
                    if node.kind != NodeKind::Subgoal {
                        continue;
                    }
                    if let Some(k) = subgoals.iter().position(|s| Some(s.id) == node.subgoal_id) {
                        is_subgoal[i] = 1;
                        ps[i] = labels[k].ps;
                        rs[i] = labels[k].rs;
                        re[i] = labels[k].re;
                        weight[i] = weights[k];
                    }
                }
                let (src, dst, edge_attr) = graph.directed_edges();
                out.push(Sample {
                    version: FORMAT_VERSION,
                    env: env.to_string(),
                    seed,
                    step,
                    planner: planner.name().to_string(),
                    x: graph.node_features(),
                    local_x: graph.local_features(),
                    edge_index: [src, dst],
                    edge_attr,
                    is_subgoal,
                    ps,
                    rs,
                    re,
                    weight,
                    pos: graph
                        .nodes
                        .iter()
                        .map(|n| [n.position.x, n.position.y])
                        .collect(),
                    // Always built with it (`KeptGraph::new`); training refuses a short list.
                    goal_sight: graph.goal_sights().unwrap_or_default(),
                    openness: graph.opennesses().unwrap_or_default(),
                    facing: graph.facings().unwrap_or_default(),
                });
            }
        }
        trial.step();
        step += 1;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::EnvKind;

    #[test]
    fn samples_are_deterministic_consistent_and_labelled() {
        let config = SimConfig::default();
        let run = || {
            samples(
                "jintersection",
                3,
                EnvKind::JIntersection.generate(3).unwrap(),
                0.3,
                config,
            )
            .unwrap()
        };
        let a = run();
        assert_eq!(a, run());
        assert!(!a.is_empty());
        // Driven by another planner: the states it visits (on seed 5 Optimistic, the driver of
        // odd seeds, turns the wrong way; Known does not), deterministic too.
        let on_5 = |planner| {
            let world = EnvKind::JIntersection.generate(5).unwrap();
            let env = Some(EnvKind::JIntersection);
            samples_driven_by(
                "jintersection",
                5,
                world,
                0.3,
                config,
                planner,
                env,
                Grouping::default(),
            )
            .unwrap()
        };
        let (by_optimistic, by_known) = (on_5(driver(5)), on_5(PlannerKind::Known));
        assert!(by_optimistic.iter().all(|s| s.planner == "optimistic"));
        assert!(by_known.iter().all(|s| s.planner == "known"));
        let positions = |s: &[Sample]| s.iter().map(|s| s.pos.clone()).collect::<Vec<_>>();
        assert_ne!(positions(&by_optimistic), positions(&by_known));
        let by_gnn = on_5(PlannerKind::LspGnn);
        assert_eq!(by_gnn, on_5(PlannerKind::LspGnn));
        assert!(!by_gnn.is_empty() && by_gnn.iter().all(|s| s.planner == "lsp-gnn"));
        for s in &a {
            let n = s.x.len();
            assert!(n >= 2);
            assert_eq!(s.x[n - 1][5], 1.0, "the goal node is last");
            assert_eq!(s.edge_index[0].len(), s.edge_attr.len());
            assert!(s.edge_index.iter().flatten().all(|&i| i < n));
            assert!(s.is_subgoal.contains(&1));
            for i in 0..n {
                assert_eq!(s.is_subgoal[i] == 1, s.x[i][4] == 1.0);
                if s.is_subgoal[i] == 0 {
                    assert_eq!((s.ps[i], s.weight[i]), (0.0, 0.0));
                } else {
                    assert!(s.ps[i] == 0.0 || s.ps[i] == 1.0);
                    assert!(s.weight[i] > 0.0);
                }
            }
        }
        // Odd seeds are driven by Optimistic.
        assert_eq!(a[0].planner, "optimistic");
        // While the goal is unseen some subgoal leads to it (it is reachable).
        let bad: Vec<(u32, usize)> = a
            .iter()
            .filter(|s| !s.ps.contains(&1.0))
            .map(|s| (s.step, s.x.len()))
            .collect();
        assert!(bad.is_empty(), "{bad:?} of {}", a.len());
    }
}
