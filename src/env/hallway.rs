//! The Parallel Hallway environment (paper §VI-B): three parallel hallways; between each adjacent
//! pair exactly one *passage* room (a door to both hallways) among *dead-end* rooms (one door);
//! dead-end rooms also line the outer sides and close both ends of every hallway. Every room has
//! an obstruction in its middle, so from a door its far side — and whether it has a second door —
//! cannot be seen. Dead-end rooms share one colour, passage rooms the other (drawn from the seed):
//! the colour, once learned, tells which room to try.
//!
//! Geometry, cells: grid 210 × 159; hallways 11 wide, running along x; rooms 20 (along the hallway)
//! × 28 (deep), doors 6 wide, walls 2 thick; start in the first hallway, goal in the last, with a
//! known shortest path of at least [`MIN_SHORTEST_PATH`] cells.

use super::{
    fill_rect, Cell, Pose, SemanticClass, World, DEFAULT_INFLATION_M, DEFAULT_RESOLUTION_M,
};
use crate::grid::Grid;
use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Grid width, cells.
pub const WIDTH: usize = 210;
/// Grid height, cells.
pub const HEIGHT: usize = 159;
/// Hallway width, cells.
pub const HALLWAY_WIDTH: i64 = 11;
/// Room extent along the hallway, cells.
pub const ROOM_WIDTH: i64 = 20;
/// Room depth away from the hallway, cells.
pub const ROOM_DEPTH: i64 = 28;
/// Door width, cells.
pub const DOOR_WIDTH: i64 = 6;
/// Wall thickness between rooms and hallways, cells.
pub const WALL: i64 = 2;
/// Rooms per band along a hallway.
pub const ROOMS_PER_BAND: usize = 6;
/// The start→goal shortest path is at least this long, cells.
pub const MIN_SHORTEST_PATH: f64 = 220.0;

const HALLWAY_X0: i64 = 31;
const HALLWAY_X1: i64 = WIDTH as i64 - 31;
const FIRST_ROOM_X: i64 = 40;

/// Top row of hallway `h` (0, 1, 2).
pub fn hallway_y0(h: usize) -> i64 {
    1 + ROOM_DEPTH + WALL + h as i64 * (HALLWAY_WIDTH + 2 * WALL + ROOM_DEPTH)
}

/// Centre row (cell units) of hallway `h`.
pub fn hallway_center_y(h: usize) -> f32 {
    hallway_y0(h) as f32 + HALLWAY_WIDTH as f32 / 2.0
}

/// Left column of room `k` of a band.
pub fn room_x0(k: usize) -> i64 {
    FIRST_ROOM_X + k as i64 * (ROOM_WIDTH + WALL)
}

/// The layout a seed draws.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// For the two bands between hallways, the index of the passage room.
    pub passages: [usize; 2],
    /// For every room of the two inner bands, whether its (single) door opens up (else down);
    /// ignored for the passage room.
    pub opens_up: [[bool; ROOMS_PER_BAND]; 2],
    /// Colour of the passage rooms; dead-end rooms get the other.
    pub passage_colour: SemanticClass,
    /// Start column (cell units) in hallway 0.
    pub start_x: f32,
    /// Goal column (cell units) in hallway 2.
    pub goal_x: f32,
}

/// The Parallel Hallway world of `seed`.
pub fn generate(seed: u64) -> World {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4841_4c4c);
    let passage_colour = if rng.random_bool(0.5) {
        SemanticClass::Red
    } else {
        SemanticClass::Blue
    };
    let mut best: Option<(f64, World)> = None;
    for _ in 0..64 {
        let layout = Layout {
            passages: [
                rng.random_range(0..ROOMS_PER_BAND),
                rng.random_range(0..ROOMS_PER_BAND),
            ],
            opens_up: std::array::from_fn(|_| std::array::from_fn(|_| rng.random_bool(0.5))),
            passage_colour,
            start_x: rng.random_range(HALLWAY_X0 + 4..HALLWAY_X1 - 4) as f32 + 0.5,
            goal_x: rng.random_range(HALLWAY_X0 + 4..HALLWAY_X1 - 4) as f32 + 0.5,
        };
        let world = build(&layout);
        let d = world.validate(DEFAULT_INFLATION_M).unwrap_or(0.0);
        if d >= MIN_SHORTEST_PATH {
            return world;
        }
        if best.as_ref().is_none_or(|(b, _)| d > *b) {
            best = Some((d, world));
        }
    }
    // Unreachable in practice (tests check many seeds); keep the longest layout drawn.
    best.map(|(_, w)| w).expect("at least one layout was drawn")
}

/// The world of one layout.
pub fn build(layout: &Layout) -> World {
    let passage = Cell::Free(layout.passage_colour);
    let dead_end = Cell::Free(match layout.passage_colour {
        SemanticClass::Red => SemanticClass::Blue,
        _ => SemanticClass::Red,
    });
    let mut grid = Grid::new(WIDTH, HEIGHT, Cell::Wall);
    let g = &mut grid;
    for h in 0..3 {
        let y0 = hallway_y0(h);
        fill_rect(
            g,
            HALLWAY_X0,
            y0,
            HALLWAY_X1,
            y0 + HALLWAY_WIDTH,
            Cell::HALLWAY,
        );
        end_rooms(g, y0, dead_end);
    }
    // Bands of rooms: band 0 above hallway 0, bands 1 and 2 between hallways, band 3 below.
    for band in 0..4 {
        let room_y0 = 1 + band as i64 * (ROOM_DEPTH + 2 * WALL + HALLWAY_WIDTH);
        for k in 0..ROOMS_PER_BAND {
            let (door_up, door_down, cell) = match band {
                0 => (false, true, dead_end),
                3 => (true, false, dead_end),
                b if layout.passages[b - 1] == k => (true, true, passage),
                b => (
                    layout.opens_up[b - 1][k],
                    !layout.opens_up[b - 1][k],
                    dead_end,
                ),
            };
            let x0 = room_x0(k);
            fill_rect(g, x0, room_y0, x0 + ROOM_WIDTH, room_y0 + ROOM_DEPTH, cell);
            let door_x0 = x0 + (ROOM_WIDTH - DOOR_WIDTH) / 2;
            if door_up {
                fill_rect(
                    g,
                    door_x0,
                    room_y0 - WALL,
                    door_x0 + DOOR_WIDTH,
                    room_y0,
                    cell,
                );
            }
            if door_down {
                let y = room_y0 + ROOM_DEPTH;
                fill_rect(g, door_x0, y, door_x0 + DOOR_WIDTH, y + WALL, cell);
            }
            // The obstruction hides the far side of the room from its door.
            let (ox, oy) = (x0 + (ROOM_WIDTH - 10) / 2, room_y0 + (ROOM_DEPTH - 12) / 2);
            fill_rect(g, ox, oy, ox + 10, oy + 12, Cell::Wall);
        }
    }
    World {
        grid,
        resolution: DEFAULT_RESOLUTION_M,
        start: Pose::at(Vec2::new(layout.start_x, hallway_center_y(0))),
        goal: Vec2::new(layout.goal_x, hallway_center_y(2)),
    }
}

/// Dead-end rooms closing both ends of the hallway whose top row is `y0` (depth along x).
fn end_rooms(g: &mut Grid<Cell>, y0: i64, cell: Cell) {
    let room_y0 = y0 + HALLWAY_WIDTH / 2 - ROOM_WIDTH / 2;
    let door_y0 = y0 + (HALLWAY_WIDTH - DOOR_WIDTH) / 2;
    for (x0, door_x) in [(1, HALLWAY_X0 - WALL), (HALLWAY_X1 + WALL, HALLWAY_X1)] {
        fill_rect(g, x0, room_y0, x0 + ROOM_DEPTH, room_y0 + ROOM_WIDTH, cell);
        fill_rect(
            g,
            door_x,
            door_y0,
            door_x + WALL,
            door_y0 + DOOR_WIDTH,
            cell,
        );
        let (ox, oy) = (x0 + (ROOM_DEPTH - 12) / 2, room_y0 + (ROOM_WIDTH - 10) / 2);
        fill_rect(g, ox, oy, ox + 12, oy + 10, Cell::Wall);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::distance::{DistanceMapper, UNREACHABLE};

    /// Connected components of free space after inflation, as a label per cell.
    fn reach_from(world: &World, from: Vec2) -> Vec<u32> {
        let inflation = world.inflation(DEFAULT_INFLATION_M);
        let mut mapper = DistanceMapper::new();
        let start = world.grid.index_of_point(from).unwrap();
        mapper
            .distance_field(WIDTH, HEIGHT, |i| !inflation.is_blocked(i), &[start])
            .to_vec()
    }

    fn room_center(band: usize, k: usize) -> Vec2 {
        let room_y0 = 1 + band as i64 * (ROOM_DEPTH + 2 * WALL + HALLWAY_WIDTH);
        Vec2::new(room_x0(k) as f32 + 3.0, room_y0 as f32 + 3.0)
    }

    #[test]
    fn exactly_one_passage_per_adjacent_pair_and_colours_consistent() {
        for seed in 0..30 {
            let world = generate(seed);
            for band in 1..3 {
                // Passage rooms connect hallway band-1 to hallway band; count rooms that do.
                let mut passages = 0;
                let mut colours = std::collections::HashSet::new();
                let mut dead_colours = std::collections::HashSet::new();
                for k in 0..ROOMS_PER_BAND {
                    // Block the other rooms' doors by checking connectivity with only this room:
                    // a room is a passage iff from inside it both hallways are reachable without
                    // passing through another room. We test it by flooding from the room with
                    // the other rooms of the band walled off.
                    let mut w = world.clone();
                    let room_y0 = 1 + band as i64 * (ROOM_DEPTH + 2 * WALL + HALLWAY_WIDTH);
                    for j in 0..ROOMS_PER_BAND {
                        if j != k {
                            w.fill_rect(
                                room_x0(j),
                                room_y0 - WALL,
                                room_x0(j) + ROOM_WIDTH,
                                room_y0 + ROOM_DEPTH + WALL,
                                Cell::Wall,
                            );
                        }
                    }
                    let field = reach_from(&w, room_center(band, k));
                    let up = w.grid.index(100, hallway_y0(band - 1) + 5).unwrap();
                    let down = w.grid.index(100, hallway_y0(band) + 5).unwrap();
                    let colour = *world
                        .grid
                        .get(room_center(band, k).x as i64, room_center(band, k).y as i64)
                        .unwrap();
                    if field[up] != UNREACHABLE && field[down] != UNREACHABLE {
                        passages += 1;
                        colours.insert(colour);
                    } else {
                        assert!(
                            field[up] != UNREACHABLE || field[down] != UNREACHABLE,
                            "every room has a door"
                        );
                        dead_colours.insert(colour);
                    }
                }
                assert_eq!(passages, 1, "seed {seed} band {band}");
                assert_eq!(colours.len(), 1);
                assert_eq!(dead_colours.len(), 1);
                assert!(colours.is_disjoint(&dead_colours));
            }
        }
    }

    #[test]
    fn rooms_hide_their_far_side_and_doors_are_passable() {
        let world = generate(3);
        // Every room centre region is reachable from the start.
        let field = reach_from(&world, world.start.position);
        for band in 0..4 {
            for k in 0..ROOMS_PER_BAND {
                let c = world.grid.index_of_point(room_center(band, k)).unwrap();
                assert_ne!(field[c], UNREACHABLE, "room {band}/{k} unreachable");
            }
        }
        // The room middle column holds the obstruction.
        let x = room_x0(2) + ROOM_WIDTH / 2;
        let y = 1 + ROOM_DEPTH / 2;
        assert_eq!(*world.grid.get(x, y).unwrap(), Cell::Wall);
    }

    #[test]
    fn start_in_first_hallway_goal_in_last_and_path_long_enough() {
        for seed in 0..60 {
            let world = generate(seed);
            assert_eq!(
                world.grid[world.grid.index_of_point(world.start.position).unwrap()],
                Cell::HALLWAY
            );
            assert_eq!(world.start.position.y, hallway_center_y(0));
            assert_eq!(world.goal.y, hallway_center_y(2));
            let d = world.validate(DEFAULT_INFLATION_M).unwrap();
            assert!(d >= MIN_SHORTEST_PATH, "seed {seed}: {d}");
        }
    }

    #[test]
    fn same_seed_same_map_and_seeds_differ() {
        assert_eq!(generate(5), generate(5));
        assert_ne!(generate(5), generate(6));
    }
}
