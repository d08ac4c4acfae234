//! The LSP guarantee: whatever the estimates — constant, random, all ps = 0, all ps = 1, NaN, or
//! adversarial (ps = 1 exactly on dead ends) — the robot reaches the goal within the travel
//! budget on every seed of every environment, random user-like maps included; so do the learned
//! planners on random maps, shapes they were never trained on.

use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::stress_estimator;
use lsp_gnn::plan::lsp::LspPlanner;
use lsp_gnn::sim::SimConfig;
use lsp_gnn::trial::Trial;

/// Seeds per environment and estimator: 100 on J-Intersection and random maps and 12 on Parallel
/// Hallway (an adversarial hallway trial takes ~1,500 steps) by default, so the README test
/// command stays short; `LSP_GNN_RELIABILITY_SEEDS` sets all (docs/reliability.md has the
/// 300-seed runs and their command).
fn seeds(kind: EnvKind) -> u64 {
    let default = if kind == EnvKind::ParallelHallway {
        12
    } else {
        100
    };
    std::env::var("LSP_GNN_RELIABILITY_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn check(kind: EnvKind, name: &'static str) {
    let config = SimConfig::default();
    let n = seeds(kind);
    // Per worker: failures, the worst (cost / shortest path, seed), trials reporting NaN.
    let results: Vec<(Vec<String>, (f64, u64), usize)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2u64)
            .map(|k| {
                scope.spawn(move || {
                    let (mut failures, mut worst, mut reported) =
                        (Vec::new(), (0.0f64, 0u64), 0usize);
                    for seed in (k..n).step_by(2) {
                        let world = kind.generate(seed).unwrap();
                        let planner = LspPlanner::new(
                            "lsp",
                            &world,
                            &config,
                            stress_estimator(name, &world, seed, config.inflation_m).unwrap(),
                        );
                        let mut trial =
                            Trial::with_planner(world, Box::new(planner), config).unwrap();
                        let stats = trial.run();
                        if !stats.success {
                            failures.push(format!("seed {seed}: {:?}", stats.failure));
                        }
                        // NaN predictions are never planned with, and never silently dropped
                        // (a trial whose goal is in sight from the start never asks for any).
                        let nan_reported = stats
                            .estimate_error
                            .as_deref()
                            .is_some_and(|e| e.contains("non-finite"));
                        let wrong = if name == "nan" {
                            stats.estimate_failures > 0 && !nan_reported
                        } else {
                            stats.estimate_failures > 0
                        };
                        if wrong {
                            failures.push(format!(
                                "seed {seed}: {} unusable estimates, last {:?}",
                                stats.estimate_failures, stats.estimate_error
                            ));
                        }
                        reported += usize::from(nan_reported);
                        let ratio = stats.cost_cells / stats.shortest_path_cells;
                        if ratio > worst.0 {
                            worst = (ratio, seed);
                        }
                    }
                    (failures, worst, reported)
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap()).collect()
    });
    let worst = results
        .iter()
        .map(|r| r.1)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap();
    let failures: Vec<&String> = results.iter().flat_map(|r| &r.0).collect();
    eprintln!(
        "{kind:?} {name}: {n} seeds, {} failures, worst cost {:.2}× the shortest path (seed {})",
        failures.len(),
        worst.0,
        worst.1
    );
    assert!(
        failures.is_empty(),
        "{kind:?} with {name}: {} failures, e.g. {:?}",
        failures.len(),
        &failures[..failures.len().min(3)]
    );
    if name == "nan" {
        let reported: usize = results.iter().map(|r| r.2).sum();
        assert!(
            reported as u64 >= n * 9 / 10,
            "{kind:?}: only {reported} of {n} NaN trials reported their unusable estimates"
        );
    }
}

macro_rules! reliability {
    ($($test:ident: $kind:expr, $name:expr;)*) => { $( #[test] fn $test() { check($kind, $name); } )* };
}

reliability! {
    jintersection_constant: EnvKind::JIntersection, "ps=0.5";
    jintersection_all_zero: EnvKind::JIntersection, "ps=0";
    jintersection_all_one: EnvKind::JIntersection, "ps=1";
    jintersection_random: EnvKind::JIntersection, "random";
    jintersection_nan: EnvKind::JIntersection, "nan";
    jintersection_dead_ends: EnvKind::JIntersection, "dead-ends";
    hallway_constant: EnvKind::ParallelHallway, "ps=0.5";
    hallway_all_zero: EnvKind::ParallelHallway, "ps=0";
    hallway_all_one: EnvKind::ParallelHallway, "ps=1";
    hallway_random: EnvKind::ParallelHallway, "random";
    hallway_nan: EnvKind::ParallelHallway, "nan";
    hallway_dead_ends: EnvKind::ParallelHallway, "dead-ends";
    random_constant: EnvKind::Random, "ps=0.5";
    random_all_zero: EnvKind::Random, "ps=0";
    random_all_one: EnvKind::Random, "ps=1";
    random_random: EnvKind::Random, "random";
    random_nan: EnvKind::Random, "nan";
    random_dead_ends: EnvKind::Random, "dead-ends";
}

#[test]
fn every_planner_reaches_the_goal_on_random_maps() {
    use lsp_gnn::plan::PlannerKind;
    let n = seeds(EnvKind::Random);
    let mut failures = Vec::new();
    for seed in 0..n {
        let world = EnvKind::Random.generate(seed).unwrap();
        for planner in PlannerKind::ALL {
            let mut trial = Trial::in_env(
                world.clone(),
                planner,
                EnvKind::Random.sim_config(),
                Some(EnvKind::Random),
            )
            .unwrap();
            let stats = trial.run();
            if !stats.success || stats.estimate_failures > 0 {
                failures.push(format!(
                    "seed {seed} {}: {:?} {:?}",
                    planner.name(),
                    stats.failure,
                    stats.estimate_error
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} failures on {n} random maps, e.g. {:?}",
        failures.len(),
        &failures[..failures.len().min(3)]
    );
}

/// Regression (random seeds 445 and 516): on steps that drove straight to a goal in sight, LSP
/// skipped its incremental frontier update; when the goal later proved unreachable in known space
/// the stale frontier put a subgoal on the robot's own cell and the robot stopped ("gave no
/// move"). Every subgoal planned with must be a frontier of the map the plan saw.
#[test]
fn subgoals_are_frontiers_of_the_map_each_plan_saw() {
    use lsp_gnn::env::Cell;
    use lsp_gnn::plan::PlannerKind;
    let config = EnvKind::Random.sim_config();
    let mut checked = 0;
    for seed in [445, 516, 0, 1, 2, 3] {
        let world = EnvKind::Random.generate(seed).unwrap();
        let planners: Vec<(String, Trial)> = ["dead-ends", "random"]
            .iter()
            .map(|&name| {
                let planner = LspPlanner::new(
                    "lsp",
                    &world,
                    &config,
                    stress_estimator(name, &world, seed, config.inflation_m).unwrap(),
                );
                (
                    format!("lsp:{name}"),
                    Trial::with_planner(world.clone(), Box::new(planner), config).unwrap(),
                )
            })
            .chain([PlannerKind::LspGnn, PlannerKind::LspLocal].map(|kind| {
                (
                    kind.name().to_string(),
                    Trial::in_env(world.clone(), kind, config, Some(EnvKind::Random)).unwrap(),
                )
            }))
            .collect();
        for (name, mut trial) in planners {
            while !trial.stats().done {
                let seen = trial.partial().grid.clone();
                trial.step();
                for view in trial.subgoals() {
                    let stale = view
                        .subgoal
                        .cells
                        .iter()
                        .filter(|&&c| seen[c] != Cell::Unknown)
                        .count();
                    assert_eq!(
                        stale,
                        0,
                        "seed {seed} {name}, step {}: subgoal {} has {stale} known cells",
                        trial.stats().steps,
                        view.subgoal.id
                    );
                    checked += 1;
                }
            }
            let stats = trial.stats();
            assert!(stats.success, "seed {seed} {name}: {:?}", stats.failure);
        }
    }
    assert!(checked > 1000, "only {checked} subgoals checked");
}
