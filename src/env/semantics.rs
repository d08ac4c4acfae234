//! Hallway / room labels for floors that come without them (paper §VI-C: rooms have a class
//! distinct from hallways). Doorways are the narrowings of free space: cutting free space where it
//! is narrower than a door splits it into regions; each free cell joins the region nearest to
//! it; long corridor-shaped regions, and the largest region, are hallway, the rest rooms.

use super::{Cell, SemanticClass};
use crate::grid::distance::{DistanceMapper, STRAIGHT};
use crate::grid::Grid;
use std::collections::VecDeque;

/// Openings up to this wide split regions (doors), metres.
pub const DOOR_CUT_M: f32 = 1.4;
/// A region is a hallway when its area is at least this many times the square of its width.
pub const HALLWAY_ELONGATION: f32 = 5.0;

/// One region of free space.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Free cells in it.
    pub cells: usize,
    /// Its width: twice the largest distance from a wall, cells.
    pub width: f32,
    /// Labelled hallway (else room).
    pub hallway: bool,
}

/// Free space split into regions.
#[derive(Clone, Debug, PartialEq)]
pub struct Segmentation {
    /// Region of each cell (row-major), `None` for non-free cells and free cells in pockets
    /// narrower than a door that touch no region.
    pub region: Vec<Option<u32>>,
    /// The regions.
    pub regions: Vec<Region>,
}

/// Splits the free space of `grid` (`resolution` m per cell) into regions and labels them.
pub fn segment(grid: &Grid<Cell>, resolution: f32) -> Segmentation {
    segment_with(grid, resolution, Settings::default())
}

/// The segmentation's two settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Openings up to this wide split regions, metres ([`DOOR_CUT_M`]).
    pub door_cut_m: f32,
    /// Hallway when area ≥ this × width² ([`HALLWAY_ELONGATION`]).
    pub elongation: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            door_cut_m: DOOR_CUT_M,
            elongation: HALLWAY_ELONGATION,
        }
    }
}

/// [`segment`] with other settings (to measure them against true labels).
pub fn segment_with(grid: &Grid<Cell>, resolution: f32, settings: Settings) -> Segmentation {
    let (w, h) = (grid.width(), grid.height());
    let n = w * h;
    // Distance of every free cell from the nearest non-free cell, in cells.
    let sources: Vec<usize> = (0..n).filter(|&i| !grid[i].is_free()).collect();
    let mut mapper = DistanceMapper::new();
    let clearance: Vec<f32> = mapper
        .distance_field(w, h, |_| true, &sources)
        .iter()
        .map(|&d| d as f32 / STRAIGHT as f32)
        .collect();
    let cut = 0.5 * settings.door_cut_m / resolution;
    let is_core = |i: usize| grid[i].is_free() && clearance[i] > cut;

    // Regions: 4-connected components of the core.
    let mut region: Vec<Option<u32>> = vec![None; n];
    let mut regions: Vec<Region> = Vec::new();
    let mut queue = VecDeque::new();
    for seed in 0..n {
        if region[seed].is_some() || !is_core(seed) {
            continue;
        }
        let id = regions.len() as u32;
        region[seed] = Some(id);
        queue.push_back(seed);
        let mut widest = 0.0f32;
        while let Some(i) = queue.pop_front() {
            widest = widest.max(clearance[i]);
            for j in neighbours(i, w, h) {
                if region[j].is_none() && is_core(j) {
                    region[j] = Some(id);
                    queue.push_back(j);
                }
            }
        }
        regions.push(Region {
            cells: 0,
            width: 2.0 * widest,
            hallway: false,
        });
    }
    // Every other free cell joins the nearest region (breadth first through free space).
    let mut frontier: VecDeque<usize> = (0..n).filter(|&i| region[i].is_some()).collect();
    while let Some(i) = frontier.pop_front() {
        for j in neighbours(i, w, h) {
            if region[j].is_none() && grid[j].is_free() {
                region[j] = region[i];
                frontier.push_back(j);
            }
        }
    }
    for r in region.iter().flatten() {
        regions[*r as usize].cells += 1;
    }
    let largest = (0..regions.len()).max_by_key(|&k| regions[k].cells);
    for (k, r) in regions.iter_mut().enumerate() {
        r.hallway = Some(k) == largest || r.cells as f32 >= settings.elongation * r.width * r.width;
    }
    Segmentation { region, regions }
}

/// Labels every free cell of `grid` hallway or room (see [`segment`]); returns the segmentation.
pub fn label(grid: &mut Grid<Cell>, resolution: f32) -> Segmentation {
    label_with(grid, resolution, Settings::default())
}

/// [`label`] with other settings.
pub fn label_with(grid: &mut Grid<Cell>, resolution: f32, settings: Settings) -> Segmentation {
    let segmentation = segment_with(grid, resolution, settings);
    for (cell, r) in grid.cells_mut().iter_mut().zip(&segmentation.region) {
        if cell.is_free() {
            let hallway = r.is_none_or(|r| segmentation.regions[r as usize].hallway);
            *cell = Cell::Free(if hallway {
                SemanticClass::Hallway
            } else {
                SemanticClass::Room
            });
        }
    }
    segmentation
}

/// How derived labels agree with true ones (rooms against hallways; doors are not scored).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Agreement {
    /// Free cells scored (true class hallway or room).
    pub cells: usize,
    /// Of those, cells whose derived class is the true one.
    pub cells_agreeing: usize,
    /// True regions scored: 4-connected sets of cells of one true class.
    pub regions: usize,
    /// Of those, regions most of whose cells got the true class.
    pub regions_agreeing: usize,
    /// True room cells labelled hallway.
    pub rooms_called_hallway: usize,
    /// True hallway cells labelled room.
    pub hallways_called_room: usize,
}

impl Agreement {
    /// Adds the counts of `other`.
    pub fn add(&mut self, other: &Agreement) {
        self.cells += other.cells;
        self.cells_agreeing += other.cells_agreeing;
        self.regions += other.regions;
        self.regions_agreeing += other.regions_agreeing;
        self.rooms_called_hallway += other.rooms_called_hallway;
        self.hallways_called_room += other.hallways_called_room;
    }
}

/// Labels `truth` afresh as a floor without labels would be ([`label`] on its free space, doors
/// included) and scores the result against its own classes, per cell and per region.
pub fn agreement(truth: &Grid<Cell>, resolution: f32, settings: Settings) -> Agreement {
    let mut derived = truth.map(|&c| if c.is_free() { Cell::HALLWAY } else { c });
    label_with(&mut derived, resolution, settings);
    let scored = |c: Cell| {
        matches!(
            c,
            Cell::Free(SemanticClass::Hallway) | Cell::Free(SemanticClass::Room)
        )
    };
    let (w, h) = (truth.width(), truth.height());
    let mut a = Agreement::default();
    let mut seen = vec![false; w * h];
    for seed in 0..w * h {
        let class = truth[seed];
        if seen[seed] || !scored(class) {
            continue;
        }
        seen[seed] = true;
        let (mut stack, mut size, mut agreeing) = (vec![seed], 0, 0);
        while let Some(i) = stack.pop() {
            size += 1;
            if derived[i] == class {
                agreeing += 1;
            } else if class == Cell::Free(SemanticClass::Room) {
                a.rooms_called_hallway += 1;
            } else {
                a.hallways_called_room += 1;
            }
            for j in neighbours(i, w, h) {
                if !seen[j] && truth[j] == class {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        a.cells += size;
        a.cells_agreeing += agreeing;
        a.regions += 1;
        a.regions_agreeing += usize::from(2 * agreeing > size);
    }
    a
}

fn neighbours(i: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
    let (x, y) = (i % w, i / w);
    [
        (x > 0).then(|| i - 1),
        (x + 1 < w).then(|| i + 1),
        (y > 0).then(|| i - w),
        (y + 1 < h).then(|| i + w),
    ]
    .into_iter()
    .flatten()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::fill_rect;

    const ROOM: Cell = Cell::Free(SemanticClass::Room);

    /// At 0.1 m: a 2 m × 30 m corridor (rows 40..60) with three 4 m × 4 m rooms above it, each
    /// behind a 0.9 m door in a 0.2 m wall, and a 6 m × 6 m lobby below joined by a 3 m opening.
    fn floor() -> Grid<Cell> {
        let mut g = Grid::new(320, 140, Cell::Wall);
        fill_rect(&mut g, 10, 40, 310, 60, Cell::HALLWAY);
        for k in 0..3 {
            let x0 = 30 + 100 * k;
            fill_rect(&mut g, x0, 0, x0 + 40, 38, Cell::HALLWAY);
            fill_rect(&mut g, x0 + 15, 38, x0 + 24, 40, Cell::HALLWAY);
        }
        fill_rect(&mut g, 130, 62, 190, 122, Cell::HALLWAY);
        fill_rect(&mut g, 145, 60, 175, 62, Cell::HALLWAY);
        g
    }

    #[test]
    fn corridor_is_hallway_rooms_behind_doors_are_rooms() {
        let mut g = floor();
        let s = label(&mut g, 0.1);
        // Corridor (with the lobby, joined through an opening wider than a door) and 3 rooms.
        assert_eq!(s.regions.len(), 4, "{:?}", s.regions);
        assert_eq!(s.regions.iter().filter(|r| r.hallway).count(), 1);
        assert_eq!(g[50 * 320 + 100], Cell::HALLWAY, "corridor");
        assert_eq!(
            g[100 * 320 + 160],
            Cell::HALLWAY,
            "lobby joined by a wide opening"
        );
        for k in 0..3 {
            assert_eq!(g[20 * 320 + 50 + 100 * k], ROOM, "room {k}");
        }
        // Every free cell is labelled, and the wall count is unchanged.
        assert_eq!(
            g.cells().iter().filter(|c| c.is_free()).count(),
            floor().cells().iter().filter(|c| c.is_free()).count()
        );
    }

    #[test]
    fn agreement_counts_cells_and_regions() {
        // The test floor with true labels: rooms above the corridor, doors (not scored), the
        // rest hallway: 4 regions. Derived labels get all of it right; relabelling the lobby as
        // a room costs its 3,600 cells (plus its 30 × 2 opening) and makes it a region of its
        // own that disagrees.
        let mut truth = floor();
        let door = Cell::Free(SemanticClass::Door);
        for k in 0..3 {
            let x0 = 30 + 100 * k;
            fill_rect(&mut truth, x0, 0, x0 + 40, 38, ROOM);
            fill_rect(&mut truth, x0 + 15, 38, x0 + 24, 40, door);
        }
        let a = agreement(&truth, 0.1, Settings::default());
        let doors = 3 * 9 * 2;
        assert_eq!(
            a.cells,
            truth.cells().iter().filter(|c| c.is_free()).count() - doors
        );
        assert_eq!(
            (a.cells_agreeing, a.regions, a.regions_agreeing),
            (a.cells, 4, 4)
        );
        fill_rect(&mut truth, 130, 60, 190, 122, ROOM);
        fill_rect(&mut truth, 130, 60, 145, 62, Cell::Wall);
        fill_rect(&mut truth, 175, 60, 190, 62, Cell::Wall);
        let b = agreement(&truth, 0.1, Settings::default());
        assert_eq!(b.cells - b.cells_agreeing, 60 * 60 + 30 * 2);
        assert_eq!(b.rooms_called_hallway, 60 * 60 + 30 * 2);
        assert_eq!((b.regions, b.regions_agreeing), (5, 4));
    }

    #[test]
    fn a_closed_lobby_is_a_room_unless_it_is_the_largest_region() {
        let mut g = floor();
        // Narrow the lobby's opening to a door: it becomes its own region, square, so a room.
        fill_rect(&mut g, 145, 60, 175, 62, Cell::Wall);
        fill_rect(&mut g, 155, 60, 164, 62, Cell::HALLWAY);
        let s = label(&mut g, 0.1);
        assert_eq!(s.regions.len(), 5);
        assert_eq!(g[100 * 320 + 160], ROOM);
        // A lone square room is the largest region of its map: hallway.
        let mut lone = Grid::new(50, 50, Cell::Wall);
        fill_rect(&mut lone, 5, 5, 45, 45, Cell::Free(SemanticClass::Room));
        label(&mut lone, 0.1);
        assert_eq!(lone[25 * 50 + 25], Cell::HALLWAY);
    }
}
