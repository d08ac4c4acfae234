use lsp_gnn::env::EnvKind;
use lsp_gnn::frontier::{frontier_cells, SubgoalTracker};
use lsp_gnn::plan::PlannerKind;
use lsp_gnn::sim::SimConfig;
use lsp_gnn::trial::Trial;
fn main() {
    let world = EnvKind::JIntersection.generate(0);
    let mut t = Trial::new(world, PlannerKind::LspOracle, SimConfig::default()).unwrap();
    for _ in 0..10 {
        let p = t.pose().position;
        let partial = &t.partial().grid;
        let fc = frontier_cells(partial);
        println!("robot {:?} frontier cells {} status {:?} plan len {}", p, fc.len(), t.status(), t.last_plan().path.len());
        t.step();
    }
    let _ = SubgoalTracker::new();
}
