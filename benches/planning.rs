//! Hot kernels of a planning step: the laser, the distance fields (the goal field afresh and
//! repaired), one whole LSP plan on the
//! hallway map at a mid-trial state, the skeleton graph and the two networks' inference there,
//! and the ordering search for N = 6, 8, 10, 12 subgoals.
//! Run: `cargo bench --bench planning`.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion};
use lsp_gnn::env::EnvKind;
use lsp_gnn::estimate::learned::{LearnedEstimator, ModelKind};
use lsp_gnn::estimate::{models, ConstantEstimator, SubgoalProperties};
use lsp_gnn::graph;
use lsp_gnn::grid::distance::DistanceMapper;
use lsp_gnn::grid::incremental::IncrementalField;
use lsp_gnn::plan::lsp::LspPlanner;
use lsp_gnn::plan::ordering::{best_ordering, OrderingProblem};
use lsp_gnn::plan::{Observation, Planner, PlannerKind};
use lsp_gnn::sim::{laser, PartialMap, SimConfig};
use lsp_gnn::trial::Trial;
use rand::{Rng, SeedableRng};
use std::hint::black_box;

/// A hallway trial driven by Optimistic for 150 steps: a partial map with many frontiers.
fn mid_trial() -> (lsp_gnn::env::World, PartialMap, lsp_gnn::env::Pose) {
    let world = EnvKind::ParallelHallway.generate(1).unwrap();
    let mut trial =
        Trial::new(world.clone(), PlannerKind::Optimistic, SimConfig::default()).unwrap();
    for _ in 0..150 {
        trial.step();
    }
    (world, trial.partial().clone(), trial.pose())
}

/// Passable for the graph's goal field: everything not known to be a wall.
fn not_wall(p: &PartialMap) -> impl Fn(usize) -> bool + '_ {
    move |i| p.grid[i] != lsp_gnn::env::Cell::Wall
}

fn kernels(c: &mut Criterion) {
    let config = SimConfig::default();
    let (world, partial, pose) = mid_trial();
    let (w, h) = (world.grid.width(), world.grid.height());
    c.bench_function("laser scan (1024 beams, 12 m)", |b| {
        b.iter(|| {
            let mut n = 0usize;
            laser::scan(&world.grid, pose.position, 30.0, 1024, |_| n += 1);
            black_box(n)
        })
    });
    let robot = world.grid.index_of_point(pose.position).unwrap();
    let mut mapper = DistanceMapper::new();
    c.bench_function("distance field, known space, hallway mid-trial", |b| {
        b.iter(|| {
            black_box(mapper.distance_field(w, h, |i| partial.grid[i].is_free(), &[robot])[0])
        })
    });
    c.bench_function("distance field, whole hallway map", |b| {
        b.iter(|| black_box(mapper.distance_field(w, h, |i| world.grid[i].is_free(), &[robot])[0]))
    });
    // The graph's goal field (everything not known to be a wall): afresh, and repaired after the
    // next step that reveals walls.
    let goal = world.grid.index_of_point(world.goal).unwrap();
    c.bench_function("goal field afresh, hallway mid-trial", |b| {
        b.iter(|| black_box(mapper.distance_field(w, h, not_wall(&partial), &[goal])[0]))
    });
    let mut trial = Trial::new(world.clone(), PlannerKind::Optimistic, config).unwrap();
    for _ in 0..150 {
        trial.step();
    }
    trial.step();
    while trial.partial().revealed_walls().next().is_none() {
        trial.step();
    }
    let after = trial.partial().clone();
    let mut primed = IncrementalField::new();
    primed.field(w, h, not_wall(&partial), goal);
    println!(
        "walls revealed by the next step: {}",
        after.revealed_walls().count()
    );
    c.bench_function(
        "goal field repaired after the next step's walls, hallway mid-trial",
        |b| {
            b.iter_batched(
                || primed.clone(),
                |mut field| black_box(field.field(w, h, not_wall(&after), goal)[0]),
                BatchSize::LargeInput,
            )
        },
    );
    let mut planner = LspPlanner::new(
        "lsp",
        &world,
        &config,
        Box::new(ConstantEstimator(SubgoalProperties {
            ps: 0.5,
            rs: 50.0,
            re: 50.0,
        })),
    );
    let observation = Observation {
        partial: &partial,
        robot: pose,
        goal: world.goal,
        resolution: world.resolution,
    };
    planner.plan(&observation).unwrap();
    println!(
        "subgoals at the mid-trial state: {}",
        planner.subgoals().len()
    );
    c.bench_function(
        "LSP plan step (all distance fields + search), hallway mid-trial",
        |b| b.iter(|| black_box(planner.plan(&observation).unwrap().path.len())),
    );
}

/// The skeleton graph of the mid-trial state and the embedded hallway networks run on it.
fn graph_and_inference(c: &mut Criterion) {
    let config = SimConfig::default();
    let (world, partial, pose) = mid_trial();
    let radius = config.inflation_m / world.resolution;
    let (subgoals, graph) = graph::observe(&partial.grid, pose.position, world.goal, radius);
    println!(
        "graph at the mid-trial state: {} nodes, {} subgoals",
        graph.nodes.len(),
        subgoals.len()
    );
    c.bench_function(
        "skeleton graph (thinning, nodes, edges), hallway mid-trial",
        |b| {
            b.iter(|| {
                black_box(
                    graph::build(&partial.grid, &subgoals, world.goal)
                        .nodes
                        .len(),
                )
            })
        },
    );
    for (kind, name) in [
        (ModelKind::Gnn, "GNN inference, hallway mid-trial graph"),
        (ModelKind::Local, "Local inference, same graph"),
    ] {
        let bytes = models::embedded(EnvKind::ParallelHallway, kind).unwrap();
        let model = LearnedEstimator::from_bytes(kind, bytes).unwrap();
        c.bench_function(name, |b| {
            b.iter(|| black_box(model.outputs(&graph).unwrap().len()))
        });
    }
}

fn random_problem(rng: &mut impl Rng, n: usize) -> OrderingProblem {
    let points: Vec<(f64, f64)> = (0..n)
        .map(|_| (rng.random_range(0.0..200.0), rng.random_range(0.0..200.0)))
        .collect();
    let d = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
    OrderingProblem {
        robot_distance: points.iter().map(|&p| d((100.0, 100.0), p)).collect(),
        between: points
            .iter()
            .flat_map(|&a| points.iter().map(move |&b| d(a, b)))
            .collect(),
        properties: (0..n)
            .map(|_| SubgoalProperties {
                ps: rng.random_range(0.05..0.95),
                rs: rng.random_range(20.0..300.0),
                re: rng.random_range(10.0..200.0),
            })
            .collect(),
    }
}

fn ordering(c: &mut Criterion) {
    let mut group = c.benchmark_group("ordering search, 8 random problems per iteration");
    for n in [6usize, 8, 10, 12] {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
        let problems: Vec<OrderingProblem> = (0..8).map(|_| random_problem(&mut rng, n)).collect();
        group.bench_with_input(BenchmarkId::from_parameter(n), &problems, |b, problems| {
            b.iter(|| problems.iter().map(|p| best_ordering(p).0).sum::<f64>())
        });
    }
    group.finish();
}

criterion_group!(benches, kernels, graph_and_inference, ordering);
criterion_main!(benches);
