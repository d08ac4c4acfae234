//! Property tests (proptest): the JSON map format round-trips any grid exactly, and on random
//! maps of seeds no fixed test uses, every planner reaches the goal, none beats Known, and what
//! the robot has seen never contradicts the true map.

#![cfg(not(target_arch = "wasm32"))]
use glam::Vec2;
use lsp_gnn::env::map_json::{self, Encoding};
use lsp_gnn::env::{Cell, EnvKind, Pose, World};
use lsp_gnn::grid::Grid;
use lsp_gnn::plan::PlannerKind;
use lsp_gnn::trial::Trial;
use proptest::prelude::*;

fn any_world() -> impl Strategy<Value = World> {
    (1usize..40, 1usize..30)
        .prop_flat_map(|(w, h)| {
            (
                Just(w),
                Just(h),
                proptest::collection::vec(0u8..7, w * h),
                0usize..w * h,
                0usize..w * h,
                0.05f32..2.0,
                -3.2f32..3.2,
            )
        })
        .prop_map(|(w, h, codes, start, goal, resolution, heading)| {
            let mut cells: Vec<Cell> = codes
                .into_iter()
                .map(|c| Cell::from_code(c).unwrap())
                .collect();
            // Start and goal on free cells (the format requires it).
            cells[start] = Cell::HALLWAY;
            cells[goal] = Cell::HALLWAY;
            let grid = Grid::from_cells(w, h, cells).unwrap();
            let (start, goal) = (grid.center(start), grid.center(goal));
            World {
                grid,
                resolution,
                start: Pose {
                    position: start,
                    heading,
                },
                goal: Vec2::new(goal.x, goal.y),
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn json_maps_round_trip_exactly(world in any_world()) {
        for encoding in [Encoding::Rows, Encoding::Rle] {
            let text = map_json::to_json(&world, encoding);
            let back = map_json::parse(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert_eq!(&back, &world);
        }
    }

    #[test]
    fn map_parsing_never_panics_on_mangled_text(world in any_world(), cut in 0usize..400, byte in any::<u8>()) {
        let mut text = map_json::to_json(&world, Encoding::Rle).into_bytes();
        let at = cut % text.len();
        text[at] = byte;
        text.truncate(text.len() - cut % 7);
        // Either a world or an error: never a panic.
        let _ = map_json::parse(&String::from_utf8_lossy(&text));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn planners_reach_the_goal_on_unseen_random_maps(seed in 1_000_000u64..u64::MAX / 2) {
        let kind = EnvKind::Random;
        let world = kind.generate(seed).map_err(|e| TestCaseError::fail(format!("seed {seed}: {e}")))?;
        let mut known_cost = None;
        for planner in PlannerKind::ALL {
            let mut trial = Trial::in_env(world.clone(), planner, kind.sim_config(), Some(kind)).unwrap();
            let stats = trial.run();
            prop_assert!(stats.success, "seed {} {}: {:?}", seed, planner.name(), stats.failure);
            let known = *known_cost.get_or_insert(stats.cost_cells);
            prop_assert!(stats.cost_cells >= 0.98 * known, "seed {} {} cost {} < known {}", seed, planner.name(), stats.cost_cells, known);
            for (seen, truth) in trial.partial().grid.cells().iter().zip(world.grid.cells()) {
                // Outside the building (unknown in the true map) is observed as wall.
                let consistent = *seen == Cell::Unknown || seen == truth || (*truth == Cell::Unknown && *seen == Cell::Wall);
                prop_assert!(consistent, "seed {}: saw {:?} where the map has {:?}", seed, seen, truth);
            }
        }
    }
}
