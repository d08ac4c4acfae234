//! Planners on many seeds of every environment: Known drives the shortest path, both planners
//! always reach the goal, and the same seed gives the same trial.

use lsp_gnn::env::EnvKind;
use lsp_gnn::eval::{run_trial, WorldSource};
use lsp_gnn::plan::PlannerKind;
use lsp_gnn::sim::SimConfig;
use lsp_gnn::trial::Trial;

/// Seeds per environment (0..SEEDS); 100 keeps the README test command short, with a wide margin
/// on every assertion (`lsp-gnn eval --planners known,optimistic,lsp-oracle --seeds 0..100`).
const SEEDS: u64 = 100;

fn run_all(kind: EnvKind, planner: PlannerKind) -> Vec<(u64, f64, bool, Option<String>)> {
    let source = WorldSource::Generated(kind);
    let seeds: Vec<u64> = (0..SEEDS).collect();
    std::thread::scope(|scope| {
        let chunks: Vec<_> = seeds
            .chunks(SEEDS as usize / 4)
            .map(|chunk| {
                let source = &source;
                scope.spawn(move || {
                    chunk
                        .iter()
                        .map(|&seed| {
                            let r = run_trial(source, seed, planner, SimConfig::default()).unwrap();
                            (seed, r.cost_cells, r.success, r.failure)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        chunks.into_iter().flat_map(|h| h.join().unwrap()).collect()
    })
}

#[test]
fn known_cost_equals_the_shortest_path_within_a_step() {
    let config = SimConfig::default();
    for kind in EnvKind::SYNTHETIC {
        for seed in 0..SEEDS {
            let world = kind.generate(seed).unwrap();
            let shortest = world.validate(config.inflation_m).unwrap();
            let mut trial = Trial::new(world.clone(), PlannerKind::Known, config).unwrap();
            let stats = trial.run();
            assert!(stats.success, "{kind:?} seed {seed}: {:?}", stats.failure);
            let step = (config.step_m / world.resolution) as f64;
            // The robot follows the grid path but may shortcut the last partial step straight
            // to the goal: never longer than the path, never shorter by more than a step.
            assert!(
                stats.cost_cells <= shortest + 1e-3,
                "{kind:?} seed {seed}: {} > {shortest}",
                stats.cost_cells
            );
            assert!(
                stats.cost_cells >= shortest - step,
                "{kind:?} seed {seed}: {} < {shortest} - {step}",
                stats.cost_cells
            );
        }
    }
}

#[test]
fn every_planner_always_succeeds_and_costs_rank_as_expected() {
    let mut averages = std::collections::HashMap::new();
    for kind in EnvKind::SYNTHETIC {
        for planner in PlannerKind::MODEL_FREE {
            let results = run_all(kind, planner);
            for (seed, _, success, failure) in &results {
                assert!(success, "{kind:?} {planner:?} seed {seed}: {failure:?}");
            }
            averages.insert(
                (kind, planner),
                results.iter().map(|r| r.1).sum::<f64>() / results.len() as f64,
            );
        }
    }
    // Paper Table I (J-Intersection): Known 204.85, non-learned 303.03 (ratio 1.48).
    let known = averages[&(EnvKind::JIntersection, PlannerKind::Known)];
    let optimistic = averages[&(EnvKind::JIntersection, PlannerKind::Optimistic)];
    assert!(
        (195.0..215.0).contains(&known),
        "J-Intersection Known average {known}"
    );
    assert!(
        optimistic > 1.3 * known,
        "J-Intersection Optimistic {optimistic} vs Known {known}"
    );
    let known = averages[&(EnvKind::ParallelHallway, PlannerKind::Known)];
    let optimistic = averages[&(EnvKind::ParallelHallway, PlannerKind::Optimistic)];
    assert!(
        optimistic > 1.4 * known,
        "Parallel Hallway Optimistic {optimistic} vs Known {known}"
    );
    // LSP with perfect predictions nearly matches the fully-known planner.
    for kind in EnvKind::SYNTHETIC {
        let known = averages[&(kind, PlannerKind::Known)];
        let lsp = averages[&(kind, PlannerKind::LspOracle)];
        assert!(
            lsp <= 1.05 * known,
            "{kind:?}: lsp-oracle {lsp} vs Known {known}"
        );
        assert!(
            lsp >= known - 1e-3,
            "{kind:?}: lsp-oracle {lsp} cannot beat Known {known}"
        );
    }
}

#[test]
fn an_unreachable_goal_is_an_error_at_the_start() {
    let mut world = EnvKind::JIntersection.generate(0).unwrap();
    // Wall the goal in.
    let (gx, gy) = (world.goal.x as i64, world.goal.y as i64);
    world.fill_rect(gx - 3, gy - 3, gx + 4, gy - 2, lsp_gnn::env::Cell::Wall);
    world.fill_rect(gx - 3, gy + 3, gx + 4, gy + 4, lsp_gnn::env::Cell::Wall);
    world.fill_rect(gx - 3, gy - 3, gx - 2, gy + 4, lsp_gnn::env::Cell::Wall);
    world.fill_rect(gx + 3, gy - 3, gx + 4, gy + 4, lsp_gnn::env::Cell::Wall);
    for planner in PlannerKind::MODEL_FREE {
        let err = Trial::new(world.clone(), planner, SimConfig::default())
            .err()
            .expect("must not start");
        assert!(
            err.to_string().contains("start and goal are not connected"),
            "{err}"
        );
    }
}

#[test]
fn same_seed_same_trajectory() {
    for kind in EnvKind::SYNTHETIC {
        let run = || {
            let mut t = Trial::new(
                kind.generate(42).unwrap(),
                PlannerKind::Optimistic,
                SimConfig::default(),
            )
            .unwrap();
            t.run();
            (t.trajectory().to_vec(), t.stats())
        };
        assert_eq!(run(), run());
    }
}

#[test]
fn learned_planners_on_unseen_jintersection_seeds() {
    // Paper Table I: LSP-GNN equals Known (204.85); LSP-Local (323) is no better than the
    // non-learned baseline (303). Seeds 10000.. are disjoint from the training seeds (0..400).
    let source = WorldSource::Generated(EnvKind::JIntersection);
    let avg = |planner| {
        let costs: Vec<f64> = (10_000..10_040)
            .map(|seed| {
                let r = run_trial(&source, seed, planner, SimConfig::default()).unwrap();
                assert!(r.success, "{planner:?} seed {seed}: {:?}", r.failure);
                r.cost_cells
            })
            .collect();
        costs.iter().sum::<f64>() / costs.len() as f64
    };
    let (known, gnn, local) = (
        avg(PlannerKind::Known),
        avg(PlannerKind::LspGnn),
        avg(PlannerKind::LspLocal),
    );
    assert!(gnn <= 1.03 * known, "LSP-GNN {gnn} vs Known {known}");
    assert!(
        local >= 1.2 * known,
        "LSP-Local {local} should be far above Known {known}"
    );
}

#[test]
fn learned_planners_on_unseen_hallway_seeds() {
    // Paper Table II: LSP-GNN 141 vs non-learned 206 and LSP-Local 236. Seeds 10000.. are
    // disjoint from the training seeds (0..2000).
    let source = WorldSource::Generated(EnvKind::ParallelHallway);
    let costs = |planner| -> Vec<f64> {
        std::thread::scope(|scope| {
            let halves: Vec<_> = [10_000u64..10_010, 10_010..10_020]
                .into_iter()
                .map(|seeds| {
                    let source = &source;
                    scope.spawn(move || {
                        seeds
                            .map(|seed| {
                                let r =
                                    run_trial(source, seed, planner, SimConfig::default()).unwrap();
                                assert!(r.success, "{planner:?} seed {seed}: {:?}", r.failure);
                                r.cost_cells
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            halves.into_iter().flat_map(|h| h.join().unwrap()).collect()
        })
    };
    // Medians: on a few maps a wrong prediction sends LSP-GNN on a tour (models/README.md), which
    // dominates a 20-trial mean; the README reports the 200-trial means.
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
    };
    let (optimistic, gnn, local) = (
        costs(PlannerKind::Optimistic),
        costs(PlannerKind::LspGnn),
        costs(PlannerKind::LspLocal),
    );
    let (o, g, l) = (median(&optimistic), median(&gnn), median(&local));
    assert!(
        g <= 0.8 * o,
        "LSP-GNN median {g} should be well below Optimistic's {o}"
    );
    assert!(g < l, "LSP-GNN median {g} should be below LSP-Local's {l}");
}

#[test]
fn every_planner_reaches_the_goal_on_held_out_university_floors() {
    use lsp_gnn::env::university::HELD_OUT;
    let source = WorldSource::Floors(HELD_OUT.to_vec());
    let config = EnvKind::University.sim_config();
    std::thread::scope(|scope| {
        for planner in PlannerKind::ALL {
            let source = &source;
            scope.spawn(move || {
                for seed in 0..4 {
                    let r = lsp_gnn::eval::run_trial(source, seed, planner, config).unwrap();
                    assert!(r.success, "{planner:?} seed {seed}: {:?}", r.failure);
                }
            });
        }
    });
}

/// With an unbounded optimistic margin LSP keeps to the subgoal Optimistic's route leaves
/// through whatever its estimates say, and with the goal in known space it takes Optimistic's
/// way whenever that is no longer than the known route: so it drives Optimistic's trajectory,
/// step for step, under estimates that call every subgoal hopeless or sure.
#[test]
fn lsp_with_an_unbounded_optimistic_margin_drives_as_optimistic_does() {
    use lsp_gnn::estimate::{ConstantEstimator, SubgoalProperties};
    use lsp_gnn::plan::lsp::LspPlanner;
    let config = SimConfig::default();
    let views = [(0.0, 0.0, 100.0), (1.0, 0.0, 0.0), (0.3, 20.0, 40.0)];
    // 70097 and 75492 are validation seeds where LSP once drove the known route beside an
    // equally short (75492) or slightly shorter (70097) way through unknown space.
    for seed in (0..40).chain([70097, 75492, 75601, 75850]) {
        let world = EnvKind::Random.generate(seed).unwrap();
        let mut optimistic = Trial::new(world.clone(), PlannerKind::Optimistic, config).unwrap();
        optimistic.run();
        for (ps, rs, re) in views {
            let estimator = ConstantEstimator(SubgoalProperties { ps, rs, re });
            let planner = LspPlanner::new("lsp", &world, &config, Box::new(estimator))
                .with_optimistic_margin(1e9);
            let mut lsp = Trial::with_planner(world.clone(), Box::new(planner), config).unwrap();
            lsp.run();
            assert_eq!(
                lsp.trajectory(),
                optimistic.trajectory(),
                "random seed {seed}, ps {ps} rs {rs} re {re}"
            );
        }
    }
}
