//! One notion of drivable: wherever a floor has somewhere to draw a start and a goal
//! (`university::check_floor`), every seed's drawn world validates and Known reaches the goal —
//! on random grids, random grids with SLAM-like damage, and every embedded floor.

#![cfg(not(target_arch = "wasm32"))]
use lsp_gnn::env::floor::{self, FloorPlan};
use lsp_gnn::env::{university, Cell, EnvKind};
use lsp_gnn::eval::{run_trial, WorldSource};
use lsp_gnn::grid::Grid;
use lsp_gnn::plan::PlannerKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// Draws seeds on `plan` and checks each: the world validates and Known arrives.
fn check_seeds(name: &str, plan: FloorPlan, seeds: std::ops::Range<u64>) -> Vec<String> {
    let mut problems = Vec::new();
    if university::check_floor(&plan).is_err() {
        // Nowhere to draw: every seed must say so instead of drawing a bad pair.
        for seed in seeds {
            if university::world_on(&plan, seed).is_ok() {
                problems.push(format!(
                    "{name}: seed {seed} drew a world on a floor with no room"
                ));
            }
        }
        return problems;
    }
    let config = EnvKind::University.sim_config();
    let source = WorldSource::Floor(Arc::new(plan));
    for seed in seeds {
        match run_trial(&source, seed, PlannerKind::Known, config) {
            Ok(r) if r.success => {}
            Ok(r) => problems.push(format!(
                "{name}: seed {seed}: Known failed: {:?}",
                r.failure
            )),
            Err(e) => problems.push(format!("{name}: seed {seed}: not built: {e}")),
        }
    }
    problems
}

/// A random occupancy grid at 0.15 m: walls at `density`, some unknown blocks, free elsewhere.
fn random_grid(rng: &mut ChaCha8Rng) -> Grid<Cell> {
    let (w, h) = (rng.random_range(8..90), rng.random_range(8..90));
    let density = rng.random_range(0.0..0.35);
    let mut grid = Grid::from_cells(
        w,
        h,
        (0..w * h)
            .map(|_| {
                if rng.random_bool(density) {
                    Cell::Wall
                } else {
                    Cell::HALLWAY
                }
            })
            .collect(),
    )
    .unwrap();
    for _ in 0..rng.random_range(0..4) {
        let (x0, y0) = (rng.random_range(0..w), rng.random_range(0..h));
        for y in y0..(y0 + 6).min(h) {
            for x in x0..(x0 + 6).min(w) {
                grid[y * w + x] = Cell::Unknown;
            }
        }
    }
    grid
}

#[test]
fn random_grids_and_slam_damage_draw_only_valid_worlds() {
    let mut rng = ChaCha8Rng::seed_from_u64(2028);
    let mut problems = Vec::new();
    for k in 0..150 {
        let grid = random_grid(&mut rng);
        let plan = FloorPlan {
            grid: grid.clone(),
            resolution: university::RESOLUTION_M,
            min_path_m: floor::MIN_PATH_M,
            max_path_m: f32::INFINITY,
        };
        problems.extend(check_seeds(&format!("random grid {k}"), plan, 0..3));
        // The same grid as a SLAM map: grey noise and streaks through a PGM, then map_server's
        // reading and the clean-up.
        let (w, h) = (grid.width(), grid.height());
        let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
        pgm.extend(grid.cells().iter().map(|c| match c {
            Cell::Wall => rng.random_range(0..80),
            Cell::Unknown => 205,
            _ => 255 - rng.random_range(0..60),
        }));
        let yaml = "image: m.pgm\nresolution: 0.15\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
        let plan = floor::from_ros(&pgm, yaml, university::RESOLUTION_M).unwrap();
        problems.extend(check_seeds(&format!("damaged grid {k}"), plan, 0..3));
    }
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn every_embedded_floor_draws_valid_worlds() {
    let mut problems = Vec::new();
    for name in university::floor_names() {
        let plan = university::floor_plan(name).unwrap().clone();
        assert!(university::check_floor(&plan).is_ok(), "{name}");
        problems.extend(check_seeds(name, plan, 0..2));
    }
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn the_shared_slam_maps_draw_valid_worlds() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps");
    let mut problems = Vec::new();
    for n in [1, 2, 4] {
        let folder = dir.join(format!("ros-gdc{n}"));
        let pgm = std::fs::read(folder.join(format!("{n}.pgm")))
            .expect("../shared/maps is needed by this test (see the README)");
        let yaml = std::fs::read_to_string(folder.join(format!("{n}.yaml"))).unwrap();
        let plan = floor::from_ros(&pgm, &yaml, university::RESOLUTION_M).unwrap();
        problems.extend(check_seeds(&format!("ros-gdc{n}"), plan, 0..3));
    }
    assert!(problems.is_empty(), "{problems:#?}");
}
