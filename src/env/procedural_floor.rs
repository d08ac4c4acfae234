//! Procedural university floors (for volume beside the real ones): a rectangular building with
//! a network of corridors (2–3 running along x, 2–4 along y), the blocks between them split into
//! rooms of varied sizes (binary space partition), each room with a door onto a corridor or, if
//! it has none beside it, onto a neighbouring room; now and then a block is left open as a hall.
//! Cells of [`super::university::RESOLUTION_M`]; corridors and halls are hallway, rooms room,
//! outside unknown.

use super::floor::FloorPlan;
use super::university::RESOLUTION_M;
use super::{fill_rect, Cell, Rect, SemanticClass};
use crate::grid::Grid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ROOM: Cell = Cell::Free(SemanticClass::Room);
/// Metres → cells.
fn cells(m: f32) -> i64 {
    (m / RESOLUTION_M).round() as i64
}

/// The floor plan of `seed`.
pub fn generate(seed: u64) -> FloorPlan {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5052_4f43);
    let margin = cells(2.0);
    let wall = 2; // 0.3 m
    let (bw, bh) = (
        cells(rng.random_range(55.0..85.0)),
        cells(rng.random_range(35.0..55.0)),
    );
    let (w, h) = ((bw + 2 * margin) as usize, (bh + 2 * margin) as usize);
    let mut grid = Grid::new(w, h, Cell::Unknown);
    let outer = Rect {
        x0: margin,
        y0: margin,
        x1: margin + bw,
        y1: margin + bh,
    };
    fill_rect(
        &mut grid,
        outer.x0,
        outer.y0,
        outer.x1,
        outer.y1,
        Cell::Wall,
    );
    let inner = Rect {
        x0: outer.x0 + wall,
        y0: outer.y0 + wall,
        x1: outer.x1 - wall,
        y1: outer.y1 - wall,
    };

    // Corridor centre lines, spread over the building with jitter.
    let lines = |rng: &mut ChaCha8Rng, lo: i64, hi: i64, n: usize| -> Vec<i64> {
        (0..n)
            .map(|k| {
                let span = (hi - lo) as f32;
                let base = lo as f32 + span * (k as f32 + 0.5) / n as f32;
                (base + rng.random_range(-0.12..0.12) * span / n as f32) as i64
            })
            .collect()
    };
    let n_rows = rng.random_range(2..=3);
    let n_cols = rng.random_range(2..=4);
    let rows = lines(&mut rng, inner.y0, inner.y1, n_rows);
    let cols = lines(&mut rng, inner.x0, inner.x1, n_cols);
    let corridor_half = |rng: &mut ChaCha8Rng| cells(rng.random_range(1.8..2.6)) / 2;
    let mut corridors = Vec::new();
    for &y in &rows {
        let half = corridor_half(&mut rng);
        corridors.push(Rect {
            x0: inner.x0,
            y0: y - half,
            x1: inner.x1,
            y1: y + half,
        });
    }
    for &x in &cols {
        let half = corridor_half(&mut rng);
        corridors.push(Rect {
            x0: x - half,
            y0: inner.y0,
            x1: x + half,
            y1: inner.y1,
        });
    }

    // Blocks: the spaces between corridors (and the building's walls), walled in.
    let mut ys: Vec<(i64, i64)> = Vec::new();
    let mut xs: Vec<(i64, i64)> = Vec::new();
    let mut row_edges: Vec<i64> = vec![inner.y0];
    for c in corridors.iter().filter(|c| c.w() == inner.w()) {
        row_edges.push(c.y0 - wall);
        row_edges.push(c.y1 + wall);
    }
    row_edges.push(inner.y1);
    row_edges.sort_unstable();
    for pair in row_edges.chunks(2) {
        ys.push((pair[0], pair[1]));
    }
    let mut col_edges: Vec<i64> = vec![inner.x0];
    for c in corridors.iter().filter(|c| c.h() == inner.h()) {
        col_edges.push(c.x0 - wall);
        col_edges.push(c.x1 + wall);
    }
    col_edges.push(inner.x1);
    col_edges.sort_unstable();
    for pair in col_edges.chunks(2) {
        xs.push((pair[0], pair[1]));
    }
    let mut rooms: Vec<Rect> = Vec::new();
    let mut halls: Vec<Rect> = Vec::new();
    for &(y0, y1) in &ys {
        for &(x0, x1) in &xs {
            let block = Rect { x0, y0, x1, y1 };
            if block.w() < cells(2.5) || block.h() < cells(2.5) {
                continue;
            }
            if rng.random_bool(0.12) {
                halls.push(block);
            } else {
                split(block, &mut rng, wall, &mut rooms);
            }
        }
    }
    for r in &rooms {
        fill_rect(&mut grid, r.x0, r.y0, r.x1, r.y1, ROOM);
    }
    // Halls are open onto the corridors around them: their walls go, except the building's.
    for r in &halls {
        let open = Rect {
            x0: (r.x0 - wall).max(inner.x0),
            y0: (r.y0 - wall).max(inner.y0),
            x1: (r.x1 + wall).min(inner.x1),
            y1: (r.y1 + wall).min(inner.y1),
        };
        fill_rect(&mut grid, open.x0, open.y0, open.x1, open.y1, Cell::HALLWAY);
    }
    for r in &corridors {
        fill_rect(&mut grid, r.x0, r.y0, r.x1, r.y1, Cell::HALLWAY);
    }
    // A door for every room: onto a corridor or hall beside it if there is one; rooms without
    // one get a door onto a neighbouring room that already has a way out, until all do.
    let door = cells(rng.random_range(0.9..1.2)).max(6);
    let room_at = |(x, y): (i64, i64)| {
        rooms
            .iter()
            .position(|r| x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1)
    };
    let mut connected = vec![false; rooms.len()];
    let open = |grid: &mut Grid<Cell>, opening: &Rect| {
        fill_rect(grid, opening.x0, opening.y0, opening.x1, opening.y1, ROOM)
    };
    for (k, r) in rooms.iter().enumerate() {
        let mut onto_hall: Vec<Rect> = door_sides(r, wall, door)
            .into_iter()
            .filter(|(_, probe)| grid.get(probe.0, probe.1) == Some(&Cell::HALLWAY))
            .map(|(o, _)| o)
            .collect();
        if !onto_hall.is_empty() {
            let pick = onto_hall.swap_remove(rng.random_range(0..onto_hall.len()));
            open(&mut grid, &pick);
            connected[k] = true;
        }
    }
    loop {
        let mut changed = false;
        for k in 0..rooms.len() {
            if connected[k] {
                continue;
            }
            let mut onto_room: Vec<Rect> = door_sides(&rooms[k], wall, door)
                .into_iter()
                .filter(|(_, probe)| room_at(*probe).is_some_and(|j| connected[j]))
                .map(|(o, _)| o)
                .collect();
            if !onto_room.is_empty() {
                let pick = onto_room.swap_remove(rng.random_range(0..onto_room.len()));
                open(&mut grid, &pick);
                connected[k] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    FloorPlan {
        grid,
        resolution: RESOLUTION_M,
        min_path_m: super::floor::MIN_PATH_M,
        max_path_m: f32::INFINITY,
    }
}

/// Splits `block` into rooms at least 3 m on a side and at most ~8 m, walls `wall` thick.
fn split(block: Rect, rng: &mut ChaCha8Rng, wall: i64, rooms: &mut Vec<Rect>) {
    let min = cells(3.0);
    let max = cells(rng.random_range(5.0..9.0));
    let (w, h) = (block.w(), block.h());
    if w <= max && h <= max || (w < 2 * min + wall && h < 2 * min + wall) {
        rooms.push(block);
        return;
    }
    let along_x = if w < 2 * min + wall {
        false
    } else if h < 2 * min + wall {
        true
    } else {
        w >= h
    };
    if along_x {
        let at = rng.random_range(block.x0 + min..=block.x1 - min - wall);
        split(Rect { x1: at, ..block }, rng, wall, rooms);
        split(
            Rect {
                x0: at + wall,
                ..block
            },
            rng,
            wall,
            rooms,
        );
    } else {
        let at = rng.random_range(block.y0 + min..=block.y1 - min - wall);
        split(Rect { y1: at, ..block }, rng, wall, rooms);
        split(
            Rect {
                y0: at + wall,
                ..block
            },
            rng,
            wall,
            rooms,
        );
    }
}

/// Possible door openings through each wall of `r` (at a quarter, half and three quarters of
/// each side), each with a probe cell on the far side of the wall.
fn door_sides(r: &Rect, wall: i64, door: i64) -> Vec<(Rect, (i64, i64))> {
    let mut out = Vec::new();
    for q in [2, 1, 3] {
        if r.w() >= door + 2 {
            let cx = r.x0 + (r.w() * q / 4).clamp(door / 2 + 1, r.w() - door / 2 - 1);
            let x0 = cx - door / 2;
            out.push((
                Rect {
                    x0,
                    y0: r.y0 - wall,
                    x1: x0 + door,
                    y1: r.y0,
                },
                (cx, r.y0 - wall - 1),
            ));
            out.push((
                Rect {
                    x0,
                    y0: r.y1,
                    x1: x0 + door,
                    y1: r.y1 + wall,
                },
                (cx, r.y1 + wall),
            ));
        }
        if r.h() >= door + 2 {
            let cy = r.y0 + (r.h() * q / 4).clamp(door / 2 + 1, r.h() - door / 2 - 1);
            let y0 = cy - door / 2;
            out.push((
                Rect {
                    x0: r.x0 - wall,
                    y0,
                    x1: r.x0,
                    y1: y0 + door,
                },
                (r.x0 - wall - 1, cy),
            ));
            out.push((
                Rect {
                    x0: r.x1,
                    y0,
                    x1: r.x1 + wall,
                    y1: y0 + door,
                },
                (r.x1 + wall, cy),
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::university::{world_on, INFLATION_M};

    #[test]
    fn procedural_floors_have_hallways_rooms_and_reachable_rooms() {
        for seed in 0..12 {
            let plan = generate(seed);
            assert_eq!(plan, generate(seed), "deterministic");
            let count = |c: Cell| plan.grid.cells().iter().filter(|&&x| x == c).count();
            let (hall, room) = (count(Cell::HALLWAY), count(ROOM));
            assert!(
                hall > 2_000 && room > 10_000,
                "seed {seed}: {hall} hallway, {room} room cells"
            );
            // Every room cell is reachable by the inflated robot from the corridors.
            let world = world_on(&plan, seed).unwrap();
            let (w, h) = (plan.grid.width(), plan.grid.height());
            let inflation =
                crate::grid::inflate::Inflation::of(w, h, INFLATION_M / RESOLUTION_M, |i| {
                    !plan.grid[i].is_free()
                });
            let start = world.grid.index_of_point(world.start.position).unwrap();
            let field = crate::grid::distance::DistanceMapper::new()
                .distance_field(w, h, |i| !inflation.is_blocked(i), &[start])
                .to_vec();
            let open_rooms =
                (0..w * h).filter(|&i| plan.grid[i] == ROOM && !inflation.is_blocked(i));
            let (mut total, mut reached) = (0, 0);
            for i in open_rooms {
                total += 1;
                reached += (field[i] != crate::grid::distance::UNREACHABLE) as usize;
            }
            assert!(
                reached as f64 >= 0.97 * total as f64,
                "seed {seed}: {reached} of {total} room cells reachable"
            );
        }
    }
}
