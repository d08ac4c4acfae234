//! The LSP guarantee: whatever the estimates — constant, random, all ps = 0, all ps = 1, NaN, or
//! adversarial (ps = 1 exactly on dead ends) — the robot reaches the goal within the travel
//! budget on every seed of every environment.

use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::stress_estimator;
use lsp_gnn::plan::lsp::LspPlanner;
use lsp_gnn::sim::SimConfig;
use lsp_gnn::trial::Trial;

/// Seeds per environment and estimator: 300 on J-Intersection; on Parallel Hallway 40 by default,
/// because an adversarial hallway trial takes ~1,500 steps (the README test command must stay
/// short); `LSP_GNN_RELIABILITY_SEEDS` sets both (the 300-seed hallway run is in the README).
fn seeds(kind: EnvKind) -> u64 {
    let default = if kind == EnvKind::JIntersection { 300 } else { 40 };
    std::env::var("LSP_GNN_RELIABILITY_SEEDS").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn check(kind: EnvKind, name: &'static str) {
    let config = SimConfig::default();
    let n = seeds(kind);
    // Per worker: failures, and the worst (cost / shortest path, seed).
    let results: Vec<(Vec<String>, (f64, u64))> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2u64)
            .map(|k| {
                scope.spawn(move || {
                    let (mut failures, mut worst) = (Vec::new(), (0.0f64, 0u64));
                    for seed in (k..n).step_by(2) {
                        let world = kind.generate(seed).unwrap();
                        let planner = LspPlanner::new("lsp", &world, &config, stress_estimator(name, &world, seed, config.inflation_m).unwrap());
                        let mut trial = Trial::with_planner(world, Box::new(planner), config).unwrap();
                        let stats = trial.run();
                        if !stats.success {
                            failures.push(format!("seed {seed}: {:?}", stats.failure));
                        }
                        // NaN predictions are never planned with, and never silently dropped.
                        let nan_reported = stats.estimate_error.as_deref().is_some_and(|e| e.contains("non-finite"));
                        if (name == "nan") != (stats.estimate_failures > 0 && nan_reported) {
                            failures.push(format!("seed {seed}: {} unusable estimates, last {:?}", stats.estimate_failures, stats.estimate_error));
                        }
                        let ratio = stats.cost_cells / stats.shortest_path_cells;
                        if ratio > worst.0 {
                            worst = (ratio, seed);
                        }
                    }
                    (failures, worst)
                })
            })
            .collect();
        workers.into_iter().map(|w| w.join().unwrap()).collect()
    });
    let worst = results.iter().map(|r| r.1).max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
    let failures: Vec<&String> = results.iter().flat_map(|r| &r.0).collect();
    eprintln!("{kind:?} {name}: {n} seeds, {} failures, worst cost {:.2}× the shortest path (seed {})", failures.len(), worst.0, worst.1);
    assert!(failures.is_empty(), "{kind:?} with {name}: {} failures, e.g. {:?}", failures.len(), &failures[..failures.len().min(3)]);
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
}
