//! Random user-like maps: shapes the other environments never make, for stress tests. A seed
//! draws a grid of random size with rooms of random sizes joined by corridors of random widths,
//! open areas with pillars, gaps too narrow for the robot (free space it sees but cannot reach),
//! sealed pockets, and dead-end spurs; start and goal lie far apart in the largest drivable part.
//! 0.4 m cells and the default 0.75 m robot, like J-Intersection and Parallel Hallway.

use super::university::far_apart;
use super::Rect;
use super::{
    fill_rect, Cell, Pose, SemanticClass, World, WorldError, DEFAULT_INFLATION_M,
    DEFAULT_RESOLUTION_M,
};
use crate::grid::Grid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The start→goal shortest path is at least this long where the map allows, cells.
pub const MIN_SHORTEST_PATH: f64 = 40.0;
/// Narrowest corridor the 0.75 m robot passes at 0.4 m cells (its centre line is 2 cells from
/// the wall cells' centres), cells.
pub const MIN_PASSABLE_WIDTH: i64 = 3;

const HALLWAY: Cell = Cell::Free(SemanticClass::Hallway);
const ROOM: Cell = Cell::Free(SemanticClass::Room);

/// The random map of `seed`.
pub fn generate(seed: u64) -> Result<World, WorldError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5241_4e44);
    let (w, h) = (rng.random_range(50..=140i64), rng.random_range(40..=110i64));
    let mut grid = Grid::new(w as usize, h as usize, Cell::Wall);
    let inside = |rng: &mut ChaCha8Rng, size_x: i64, size_y: i64| {
        let x0 = rng.random_range(1..(w - size_x - 1).max(2));
        let y0 = rng.random_range(1..(h - size_y - 1).max(2));
        Rect {
            x0,
            y0,
            x1: (x0 + size_x).min(w - 1),
            y1: (y0 + size_y).min(h - 1),
        }
    };

    // Rooms, some of them large open areas with pillars.
    let mut rooms = Vec::new();
    for _ in 0..rng.random_range(3..=9) {
        let open_area = rng.random_bool(0.2);
        let (sx, sy) = if open_area {
            (rng.random_range(18..=40), rng.random_range(14..=30))
        } else {
            (rng.random_range(7..=22), rng.random_range(7..=18))
        };
        let r = inside(&mut rng, sx.min(w - 3), sy.min(h - 3));
        fill_rect(
            &mut grid,
            r.x0,
            r.y0,
            r.x1,
            r.y1,
            if open_area { HALLWAY } else { ROOM },
        );
        if open_area {
            for _ in 0..rng.random_range(1..=6) {
                let (px, py) = (rng.random_range(r.x0..r.x1), rng.random_range(r.y0..r.y1));
                let size = rng.random_range(1..=3);
                fill_rect(&mut grid, px, py, px + size, py + size, Cell::Wall);
            }
        }
        rooms.push(r);
    }

    // Corridors joining consecutive rooms (an L from centre to centre); some of them with a wall
    // across that leaves a gap the robot cannot pass.
    for pair in rooms.windows(2) {
        let ((ax, ay), (bx, by)) = (pair[0].centre(), pair[1].centre());
        let width = rng.random_range(MIN_PASSABLE_WIDTH..=MIN_PASSABLE_WIDTH + 5);
        let half = width / 2;
        let (cx, cy) = if rng.random_bool(0.5) {
            (bx, ay)
        } else {
            (ax, by)
        };
        fill_rect(
            &mut grid,
            ax.min(cx) - half,
            ay.min(cy) - half,
            ax.max(cx) + half + 1,
            ay.max(cy) + half + 1,
            HALLWAY,
        );
        fill_rect(
            &mut grid,
            cx.min(bx) - half,
            cy.min(by) - half,
            cx.max(bx) + half + 1,
            cy.max(by) + half + 1,
            HALLWAY,
        );
        if rng.random_bool(0.2) {
            // A wall across the first leg, with a gap of 1–2 cells.
            let gap = rng.random_range(1..MIN_PASSABLE_WIDTH);
            if ay == cy {
                let x = (ax + cx) / 2;
                fill_rect(&mut grid, x, ay - half, x + 1, ay + half + 1, Cell::Wall);
                fill_rect(
                    &mut grid,
                    x,
                    ay - gap / 2,
                    x + 1,
                    ay - gap / 2 + gap,
                    HALLWAY,
                );
            } else {
                let y = (ay + cy) / 2;
                fill_rect(&mut grid, ax - half, y, ax + half + 1, y + 1, Cell::Wall);
                fill_rect(
                    &mut grid,
                    ax - gap / 2,
                    y,
                    ax - gap / 2 + gap,
                    y + 1,
                    HALLWAY,
                );
            }
        }
    }

    // Dead-end spurs and sealed pockets (some with a slit too narrow to drive through).
    for _ in 0..rng.random_range(0..=4) {
        let r = &rooms[rng.random_range(0..rooms.len())];
        let (x, y) = r.centre();
        let (length, width) = (
            rng.random_range(6..=25),
            rng.random_range(MIN_PASSABLE_WIDTH..=8),
        );
        match rng.random_range(0..4) {
            0 => fill_rect(&mut grid, x, y, x + length, y + width, HALLWAY),
            1 => fill_rect(&mut grid, x - length, y, x, y + width, HALLWAY),
            2 => fill_rect(&mut grid, x, y, x + width, y + length, HALLWAY),
            _ => fill_rect(&mut grid, x, y - length, x + width, y, HALLWAY),
        }
    }
    for _ in 0..rng.random_range(0..=3) {
        let (sx, sy) = (rng.random_range(4..=10), rng.random_range(4..=10));
        let pocket = inside(&mut rng, sx, sy);
        fill_rect(
            &mut grid,
            pocket.x0 - 1,
            pocket.y0 - 1,
            pocket.x1 + 1,
            pocket.y1 + 1,
            Cell::Wall,
        );
        fill_rect(&mut grid, pocket.x0, pocket.y0, pocket.x1, pocket.y1, ROOM);
        if rng.random_bool(0.5) {
            let slit = rng.random_range(1..=2);
            fill_rect(
                &mut grid,
                pocket.x1,
                pocket.y0 + 1,
                pocket.x1 + 1,
                pocket.y0 + 1 + slit,
                ROOM,
            );
        }
    }

    // The outer ring is always wall.
    fill_rect(&mut grid, 0, 0, w, 1, Cell::Wall);
    fill_rect(&mut grid, 0, h - 1, w, h, Cell::Wall);
    fill_rect(&mut grid, 0, 0, 1, h, Cell::Wall);
    fill_rect(&mut grid, w - 1, 0, w, h, Cell::Wall);

    let radius = DEFAULT_INFLATION_M / DEFAULT_RESOLUTION_M;
    let (start, goal) = far_apart(&grid, radius, (MIN_SHORTEST_PATH, f64::INFINITY), &mut rng)
        .ok_or(WorldError::NotConnected {
            inflation_m: DEFAULT_INFLATION_M,
        })?;
    let heading = rng.random_range(-std::f32::consts::PI..std::f32::consts::PI);
    let world = World {
        start: Pose {
            position: grid.center(start),
            heading,
        },
        goal: grid.center(goal),
        grid,
        resolution: DEFAULT_RESOLUTION_M,
    };
    world.validate(DEFAULT_INFLATION_M)?;
    Ok(world)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_maps_are_valid_varied_and_deterministic() {
        let mut sizes = std::collections::HashSet::new();
        let (mut pockets, mut narrow) = (0, 0);
        for seed in 0..60 {
            let world = generate(seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            // Valid for the default robot: start and goal connected, at least a few steps apart.
            let shortest = world.validate(DEFAULT_INFLATION_M).unwrap();
            assert!(
                shortest >= 5.0,
                "seed {seed}: start and goal {shortest} cells apart"
            );
            assert_eq!(
                generate(seed).unwrap().grid.cells(),
                world.grid.cells(),
                "seed {seed} is not deterministic"
            );
            sizes.insert((world.grid.width(), world.grid.height()));
            // Free space the robot cannot reach exists on many maps (pockets, narrow gaps).
            let (w, h) = (world.grid.width(), world.grid.height());
            let inflation = crate::grid::inflate::Inflation::of(
                w,
                h,
                DEFAULT_INFLATION_M / DEFAULT_RESOLUTION_M,
                |i| !world.grid[i].is_free(),
            );
            let start = world.grid.index_of_point(world.start.position).unwrap();
            let mut mapper = crate::grid::distance::DistanceMapper::new();
            let field = mapper.distance_field(w, h, |i| !inflation.is_blocked(i), &[start]);
            let unreachable_free = (0..w * h)
                .filter(|&i| {
                    world.grid[i].is_free()
                        && !inflation.is_blocked(i)
                        && field[i] == crate::grid::distance::UNREACHABLE
                })
                .count();
            pockets += usize::from(unreachable_free > 0);
            narrow += usize::from(world.grid.cells().contains(&ROOM) && unreachable_free > 0);
            // The border is wall all round.
            for x in 0..w {
                assert_eq!(world.grid[x], Cell::Wall);
                assert_eq!(world.grid[(h - 1) * w + x], Cell::Wall);
            }
        }
        assert!(
            sizes.len() > 40,
            "grid sizes vary: {} distinct",
            sizes.len()
        );
        assert!(
            pockets >= 10,
            "only {pockets} of 60 maps have free space the robot cannot reach"
        );
        assert!(narrow > 0);
        eprintln!("{pockets} of 60 random maps have free space the robot cannot reach");
    }
}
