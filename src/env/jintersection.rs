//! The J-Intersection environment (paper §V, Fig. 3): a memory test. The robot starts in a hook
//! whose far end shows the goal colour, climbs a stem to a fork in the top corridor, and must turn
//! towards the vertical corridor of that colour: the bottom corridor is split by a wall, so only
//! one side reaches the goal, and from the fork the hook's colour is out of sight.
//!
//! Layout (110 × 100 cells, every corridor 10 wide, goal on the left shown):
//! ```text
//!  ######################################
//!  #GGGGGGGGGGGGGGGGGGoooooooooooooooooo#   top corridor: goal side G, other side o
//!  #GG######### stem ###############oo#
//!  #GG#         |  |  hook end (G)  #oo#
//!  #GG#         |  |____|  start    #oo#
//!  #GG#         |_______|           #oo#
//!  #GGGGGGG goal GGGG#oooooooooooooooo#   bottom corridor, split by a 1-cell wall
//!  ######################################
//! ```
//! Goal side (left/right) and goal colour (red/blue) are independent fair coins of the seed.

use super::{fill_rect, Cell, Pose, SemanticClass, World, DEFAULT_RESOLUTION_M};
use crate::grid::Grid;
use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Grid width, cells.
pub const WIDTH: usize = 110;
/// Grid height, cells.
pub const HEIGHT: usize = 92;
/// Column of the goal, on the stem's axis: both sides of the fork are equally far from it.
pub const GOAL_X: f32 = 55.0;
/// Top row of the bottom corridor.
pub const BOTTOM_Y: i64 = 77;

/// Which bottom half holds the goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GoalSide {
    /// Reached through the left vertical corridor.
    Left,
    /// Reached through the right vertical corridor.
    Right,
}

/// The variant a seed draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Variant {
    /// Where the goal is.
    pub side: GoalSide,
    /// The colour of the goal side and of the hook's end.
    pub goal_colour: SemanticClass,
}

/// The variant of `seed` (side and colour are independent fair coins).
pub fn variant(seed: u64) -> Variant {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4a49_4e54);
    let side = if rng.random_bool(0.5) {
        GoalSide::Left
    } else {
        GoalSide::Right
    };
    let goal_colour = if rng.random_bool(0.5) {
        SemanticClass::Red
    } else {
        SemanticClass::Blue
    };
    Variant { side, goal_colour }
}

/// Column of the wall splitting the bottom corridor: 2 cells past the goal, away from its side.
pub fn split_column(side: GoalSide) -> i64 {
    match side {
        GoalSide::Left => 57,
        GoalSide::Right => 52,
    }
}

/// The J-Intersection world of `seed`.
pub fn generate(seed: u64) -> World {
    build(variant(seed))
}

/// The world of one variant.
pub fn build(variant: Variant) -> World {
    let goal_colour = Cell::Free(variant.goal_colour);
    let other_colour = Cell::Free(match variant.goal_colour {
        SemanticClass::Red => SemanticClass::Blue,
        _ => SemanticClass::Red,
    });
    let (left, right) = match variant.side {
        GoalSide::Left => (goal_colour, other_colour),
        GoalSide::Right => (other_colour, goal_colour),
    };
    let mut grid = Grid::new(WIDTH, HEIGHT, Cell::Wall);
    let g = &mut grid;
    let w = WIDTH as i64;
    // Everything is mirror-symmetric about x = 55 (the stem's axis) except the hook and the
    // split wall, so before the split wall is seen both sides of the fork look equally short.
    // Top corridor, each half in its side's colour.
    fill_rect(g, 8, 5, 55, 15, left);
    fill_rect(g, 55, 5, w - 8, 15, right);
    // Vertical corridors.
    fill_rect(g, 8, 15, 18, BOTTOM_Y, left);
    fill_rect(g, w - 18, 15, w - 8, BOTTOM_Y, right);
    // Bottom corridor, split by a 1-cell wall 2 cells beyond the goal (seen from the goal side).
    let split_x = split_column(variant.side);
    fill_rect(g, 8, BOTTOM_Y, split_x, BOTTOM_Y + 10, left);
    fill_rect(g, split_x + 1, BOTTOM_Y, w - 8, BOTTOM_Y + 10, right);
    // The stem from the fork down, stopping short of the bottom corridor.
    fill_rect(g, 50, 15, 60, 70, Cell::HALLWAY);
    // The hook: right from the stem's foot, then up; its far end shows the goal colour.
    fill_rect(g, 60, 60, 80, 70, Cell::HALLWAY);
    fill_rect(g, 70, 45, 80, 60, Cell::HALLWAY);
    fill_rect(g, 70, 35, 80, 45, goal_colour);
    World {
        grid,
        resolution: DEFAULT_RESOLUTION_M,
        start: Pose {
            position: Vec2::new(75.0, 61.0),
            heading: -std::f32::consts::FRAC_PI_2,
        },
        goal: Vec2::new(GOAL_X, BOTTOM_Y as f32 + 5.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::DEFAULT_INFLATION_M;
    use crate::grid::distance::{DistanceMapper, UNREACHABLE};

    fn reaches_goal_through(world: &World, x: i64) -> bool {
        // Can the goal be reached from the bottom of the vertical corridor at column x without
        // going back over the top corridor (walled off here)?
        let mut world = world.clone();
        world.fill_rect(0, 0, WIDTH as i64, 15, Cell::Wall);
        let inflation = world.inflation(DEFAULT_INFLATION_M);
        let goal = world.grid.index_of_point(world.goal).unwrap();
        let mut mapper = DistanceMapper::new();
        let field = mapper.distance_field(WIDTH, HEIGHT, |i| !inflation.is_blocked(i), &[goal]);
        field[world.grid.index(x, BOTTOM_Y - 5).unwrap()] != UNREACHABLE
    }

    #[test]
    fn all_four_variants_appear_and_are_equally_likely() {
        let mut counts = std::collections::HashMap::new();
        for seed in 0..4000 {
            let v = variant(seed);
            *counts
                .entry((v.side == GoalSide::Left, v.goal_colour))
                .or_insert(0) += 1;
        }
        assert_eq!(counts.len(), 4);
        for (&k, &n) in &counts {
            assert!((850..1150).contains(&n), "{k:?}: {n} of 4000");
        }
    }

    #[test]
    fn exactly_one_side_reaches_the_goal_and_colours_follow_the_rule() {
        for seed in 0..40 {
            let world = generate(seed);
            let v = variant(seed);
            let left = reaches_goal_through(&world, 13);
            let right = reaches_goal_through(&world, WIDTH as i64 - 13);
            assert!(
                left != right,
                "seed {seed}: exactly one side must lead to the goal"
            );
            assert_eq!(left, v.side == GoalSide::Left);
            let goal_corridor_x = if left { 13 } else { WIDTH as i64 - 13 };
            let other_corridor_x = WIDTH as i64 - goal_corridor_x;
            let colour = |x, y| *world.grid.get(x, y).unwrap();
            assert_eq!(colour(goal_corridor_x, 50), Cell::Free(v.goal_colour));
            assert_eq!(colour(goal_corridor_x, 10), Cell::Free(v.goal_colour));
            assert_ne!(colour(other_corridor_x, 50), Cell::Free(v.goal_colour));
            assert_eq!(
                world.grid[world.grid.index_of_point(world.goal).unwrap()],
                Cell::Free(v.goal_colour)
            );
            // The hook's far end shows the goal colour; the stem is neutral.
            assert_eq!(colour(75, 38), Cell::Free(v.goal_colour));
            assert_eq!(colour(55, 40), Cell::HALLWAY);
        }
    }

    #[test]
    fn shortest_path_is_about_204_cells() {
        for seed in 0..8 {
            let d = generate(seed).validate(DEFAULT_INFLATION_M).unwrap();
            assert!((195.0..215.0).contains(&d), "seed {seed}: {d}");
        }
    }

    #[test]
    fn same_seed_same_map() {
        assert_eq!(generate(17), generate(17));
    }
}
