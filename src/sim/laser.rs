//! A 360° planar laser on a grid: which cells each beam passes through before a wall stops it.
//!
//! Beams are traced exactly through the grid (Amanatides–Woo traversal), so a beam visits every
//! cell its line crosses, in order, up to the range. A beam stops at the first obstacle, which it
//! reveals: a wall, or a cell outside the building (unknown in a true map, seen as a wall). Where a beam passes exactly through a cell corner it is stopped if either cell
//! beside the corner is a wall, so no beam slips between two diagonal walls.

use crate::env::Cell;
use crate::grid::Grid;
use glam::Vec2;

/// Calls `reveal(index)` for every cell that one of `beams` evenly spaced beams from `origin`
/// (cell units) reaches within `range` cells, walls included, the origin's cell first.
/// Cells may be reported more than once. An origin outside the grid reveals nothing.
///
/// ```
/// use lsp_gnn::env::Cell;
/// use lsp_gnn::grid::Grid;
/// use lsp_gnn::sim::laser::scan;
/// // . . # .   a robot at column 0 sees up to the wall, not past it.
/// let grid = Grid::from_cells(4, 1, vec![Cell::HALLWAY, Cell::HALLWAY, Cell::Wall, Cell::HALLWAY]).unwrap();
/// let mut seen = vec![false; 4];
/// scan(&grid, glam::Vec2::new(0.5, 0.5), 10.0, 64, |i| seen[i] = true);
/// assert_eq!(seen, vec![true, true, true, false]);
/// ```
pub fn scan(
    truth: &Grid<Cell>,
    origin: Vec2,
    range: f32,
    beams: u32,
    mut reveal: impl FnMut(usize),
) {
    let Some(start) = truth.index_of_point(origin) else {
        return;
    };
    reveal(start);
    if !(range.is_finite() && range > 0.0) {
        return;
    }
    BEAM_DIRECTIONS.with_borrow_mut(|(count, directions, cells)| {
        if *count != beams || directions.len() != beams as usize {
            *count = beams;
            *directions = (0..beams).map(|beam| beam_direction(beam, beams)).collect();
        }
        // A beam's cells are written to `cells`, then revealed: the tracing loop calls nothing,
        // so natively its distances stay in registers (SSE registers do not survive a call).
        // Room for every cell: x and y change monotonically by at most one a cell, so a beam
        // visits at most width + height cells of the grid, and a corner reveals two more.
        cells.resize(truth.width() + truth.height() + 3, 0);
        for &direction in directions.iter() {
            let n = trace(truth, origin, direction, range, cells);
            cells[..n].iter().for_each(|&cell| reveal(cell));
        }
    });
}

thread_local! {
    /// The unit vectors of the last beam count asked for (every step scans with the same ones),
    /// and room for one beam's cells.
    static BEAM_DIRECTIONS: std::cell::RefCell<(u32, Vec<Vec2>, Vec<usize>)> =
        const { std::cell::RefCell::new((0, Vec::new(), Vec::new())) };
}

fn beam_direction(beam: u32, beams: u32) -> Vec2 {
    let angle = beam as f32 * (2.0 * std::f32::consts::PI / beams as f32);
    Vec2::new(libm::cosf(angle), libm::sinf(angle))
}

/// Writes the cells one beam reaches to `cells` (in order) and returns how many; `cells` must
/// hold the grid's width + height + 3.
fn trace(
    truth: &Grid<Cell>,
    origin: Vec2,
    direction: Vec2,
    range: f32,
    cells: &mut [usize],
) -> usize {
    let mut n = 0;
    let mut reveal = |cell: usize| {
        cells[n] = cell;
        n += 1;
    };
    let (width, height) = (truth.width() as i64, truth.height() as i64);
    let mut x = origin.x.floor() as i64;
    let mut y = origin.y.floor() as i64;
    let step_x: i64 = if direction.x > 0.0 { 1 } else { -1 };
    let step_y: i64 = if direction.y > 0.0 { 1 } else { -1 };
    // Distance along the beam to the next vertical / horizontal grid line, and between lines.
    let boundary = |p: f32, cell: i64, d: f32| {
        if d.abs() < 1e-12 {
            f32::INFINITY
        } else if d > 0.0 {
            (cell as f32 + 1.0 - p) / d
        } else {
            (cell as f32 - p) / d
        }
    };
    let mut t_max_x = boundary(origin.x, x, direction.x);
    let mut t_max_y = boundary(origin.y, y, direction.y);
    let t_delta_x = if direction.x.abs() < 1e-12 {
        f32::INFINITY
    } else {
        1.0 / direction.x.abs()
    };
    let t_delta_y = if direction.y.abs() < 1e-12 {
        f32::INFINITY
    } else {
        1.0 / direction.y.abs()
    };
    let inside = |x: i64, y: i64| x >= 0 && y >= 0 && x < width && y < height;
    let index = |x: i64, y: i64| (y * width + x) as usize;
    loop {
        // A compare, not `f32::min`: wasm has no NaN-ignoring min instruction, so `min` is a
        // libm call there (the distances are never NaN).
        let t = if t_max_x < t_max_y { t_max_x } else { t_max_y };
        if t > range {
            break;
        }
        if t_max_x == t_max_y {
            // Through a corner: blocked if either side cell is an obstacle (a wall, or the
            // outside of the building, which a true map marks unknown).
            let mut blocked = false;
            for (cx, cy) in [(x + step_x, y), (x, y + step_y)] {
                if inside(cx, cy) && !truth[index(cx, cy)].is_free() {
                    reveal(index(cx, cy));
                    blocked = true;
                }
            }
            if blocked {
                break;
            }
            x += step_x;
            y += step_y;
            t_max_x += t_delta_x;
            t_max_y += t_delta_y;
        } else {
            // Which line comes first is close to a coin toss from cell to cell: selects instead
            // of branches (adding 0.0 leaves a distance as it was, so the same cells either way).
            let across_x = t_max_x < t_max_y;
            x += if across_x { step_x } else { 0 };
            y += if across_x { 0 } else { step_y };
            t_max_x += if across_x { t_delta_x } else { 0.0 };
            t_max_y += if across_x { 0.0 } else { t_delta_y };
        }
        if !inside(x, y) {
            break;
        }
        let cell = index(x, y);
        reveal(cell);
        if !truth[cell].is_free() {
            break;
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::map_json::char_cell;

    fn grid(rows: &[&str]) -> Grid<Cell> {
        let cells = rows
            .iter()
            .flat_map(|r| r.chars().map(|c| char_cell(c).unwrap()))
            .collect();
        Grid::from_cells(rows[0].len(), rows.len(), cells).unwrap()
    }

    fn seen(g: &Grid<Cell>, origin: Vec2, range: f32) -> Vec<bool> {
        let mut seen = vec![false; g.len()];
        scan(g, origin, range, 1024, |i| seen[i] = true);
        seen
    }

    /// Every free cell "behind" a wall (no straight segment from the origin to any point of the
    /// cell avoids walls) must stay hidden. Checked by brute force: sample segments densely.
    fn visible_brute_force(g: &Grid<Cell>, origin: Vec2, cell: usize) -> bool {
        let target = g.center(cell);
        for sx in 0..17 {
            for sy in 0..17 {
                let p = target + Vec2::new(sx as f32 / 16.0 - 0.5, sy as f32 / 16.0 - 0.5) * 0.999;
                let samples = 400;
                let clear = (1..samples).all(|k| {
                    let q = origin + (p - origin) * (k as f32 / samples as f32);
                    let i = g.index_of_point(q).unwrap();
                    i == cell || g[i] != Cell::Wall
                });
                if clear {
                    return true;
                }
            }
        }
        false
    }

    #[test]
    fn cells_behind_walls_are_never_revealed() {
        let g = grid(&[
            "##############",
            "#............#",
            "#...####.....#",
            "#...#..#..#..#",
            "#...####..#..#",
            "#.........#..#",
            "##############",
        ]);
        for origin in [
            Vec2::new(1.5, 1.5),
            Vec2::new(8.7, 3.2),
            Vec2::new(12.5, 5.5),
            Vec2::new(2.0, 5.9),
        ] {
            let s = seen(&g, origin, 100.0);
            for (cell, &was_seen) in s.iter().enumerate() {
                if was_seen {
                    assert!(
                        visible_brute_force(&g, origin, cell),
                        "origin {origin:?} saw hidden cell {:?}",
                        g.coords(cell)
                    );
                }
            }
            // The closed box's inside (5..7, 3) is never seen.
            assert!(!s[g.index(5, 3).unwrap()] && !s[g.index(6, 3).unwrap()]);
        }
    }

    #[test]
    fn open_cells_in_range_are_seen_and_range_limits() {
        let g = grid(&[
            "#########################",
            "#.......................#",
            "#########################",
        ]);
        let s = seen(&g, Vec2::new(1.5, 1.5), 10.0);
        for x in 1..=10 {
            assert!(s[g.index(x, 1).unwrap()], "cell {x} within range");
        }
        assert!(!s[g.index(13, 1).unwrap()], "cell 13 is out of range");
    }

    #[test]
    fn no_leak_through_diagonal_wall_gap() {
        // Every line from inside (0, 1) into (1, 0) crosses a wall or the walls' shared corner.
        let g = grid(&["#.", ".#"]);
        let s = seen(&g, Vec2::new(0.5, 1.5), 10.0);
        assert!(
            !s[g.index(1, 0).unwrap()],
            "the closed diagonal hides the far corner cell"
        );
        assert!(
            s[g.index(0, 0).unwrap()] && s[g.index(1, 1).unwrap()],
            "the two walls are seen"
        );
    }

    #[test]
    fn a_beam_across_a_whole_open_grid_fits_its_buffer() {
        // Open grids of every shape, walled or not, the origin in a corner, the centre and on
        // grid lines, unlimited range: beams run to the grid's edge, the longest a beam can be
        // (a buffer too small would panic), and thin grids are seen whole.
        for (w, h) in [(1, 1), (1, 40), (40, 1), (2, 33), (57, 3), (31, 29)] {
            let open = grid(&vec![".".repeat(w).as_str(); h]);
            let mut rows = vec!["#".repeat(w + 2)];
            rows.extend((0..h).map(|_| format!("#{}#", ".".repeat(w))));
            rows.push("#".repeat(w + 2));
            let walled = grid(&rows.iter().map(String::as_str).collect::<Vec<_>>());
            for origin in [
                Vec2::new(0.5, 0.5),
                Vec2::new(w as f32 / 2.0, h as f32 / 2.0),
                Vec2::new(w as f32 - 0.25, h as f32 - 0.75),
                Vec2::new(0.0, 0.0),
            ] {
                if w <= 2 || h <= 2 {
                    assert!(
                        seen(&open, origin, 1e9).iter().all(|&s| s),
                        "{w}×{h} from {origin}"
                    );
                }
                // Inside walls every free cell is seen (the room is convex).
                let inside = origin + Vec2::ONE;
                let walled_seen = seen(&walled, inside, 1e9);
                assert!(
                    (0..walled.len()).all(|i| walled_seen[i] || !walled[i].is_free()),
                    "{w}×{h} walled, from {inside}"
                );
            }
        }
    }

    #[test]
    fn origin_outside_reveals_nothing() {
        let g = grid(&["...", "..."]);
        let s = seen(&g, Vec2::new(-1.0, 0.5), 10.0);
        assert!(s.iter().all(|&v| !v));
    }
}
