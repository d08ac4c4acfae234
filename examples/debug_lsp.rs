use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::RandomEstimator;
use lsp_gnn::plan::lsp::LspPlanner;
use lsp_gnn::plan::Planner;
use lsp_gnn::sim::SimConfig;
use lsp_gnn::trial::Trial;
use lsp_gnn::plan::{Observation};
fn main() {
    let config = SimConfig::default();
    let seed = 2u64;
    let world = EnvKind::ParallelHallway.generate(seed);
    let mut probe = LspPlanner::new("lsp", &world, &config, Box::new(RandomEstimator { seed, max_cost: 300.0 }));
    let planner = LspPlanner::new("lsp", &world, &config, Box::new(RandomEstimator { seed, max_cost: 300.0 }));
    let mut t = Trial::with_planner(world.clone(), Box::new(planner), config).unwrap();
    for step in 0..400 {
        if step >= 380 {
            let obs = Observation { partial: t.partial(), robot: t.pose(), goal: world.goal, resolution: 0.4 };
            let _ = probe.plan(&obs);
            let w = world.grid.width();
            println!("step {step} robot ({:.1},{:.1})", t.pose().position.x, t.pose().position.y);
            for v in probe.subgoals() {
                println!("   id {} at ({},{}) n={} ps {:.2} rs {:.0} re {:.0} d {:.1} order {:?}", v.subgoal.id, v.subgoal.cell % w, v.subgoal.cell / w, v.subgoal.cells.len(), v.properties.ps, v.properties.rs, v.properties.re, v.subgoal.robot_distance as f64 / 70.0, v.order);
            }
        } else {
            let obs = Observation { partial: t.partial(), robot: t.pose(), goal: world.goal, resolution: 0.4 };
            let _ = probe.plan(&obs);
        }
        t.step();
    }
}
