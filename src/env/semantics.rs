//! Hallway / room labels for floors that come without them (paper §VI-C: rooms have a class
//! distinct from hallways). Doorways are where free space narrows between two wider spaces: each
//! free cell's clearance (distance from the nearest wall) rises to a peak in the middle of every
//! room and along every hallway, and two spaces stay apart where the clearance between them dips
//! below a share of the smaller one's peak (a watershed of the clearance with a persistence
//! test). Long corridor-shaped regions are hallway, the rest rooms.

use super::{Cell, SemanticClass};
use crate::grid::distance::{DistanceMapper, STRAIGHT};
use crate::grid::Grid;

/// Two spaces merge where the clearance between them is at least this share of the smaller
/// space's peak clearance; a door's is about a quarter to a half of a room's.
pub const SADDLE_RATIO: f32 = 0.6;
/// A region is a hallway when its area is at least this many times the square of its width.
pub const HALLWAY_ELONGATION: f32 = 5.4;

/// One region of free space.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Free cells in it.
    pub cells: usize,
    /// Its width, cells: twice the distance from a wall that a tenth of its cells exceed.
    pub width: f32,
    /// Labelled hallway (else room).
    pub hallway: bool,
}

/// Free space split into regions.
#[derive(Clone, Debug, PartialEq)]
pub struct Segmentation {
    /// Region of each cell (row-major), `None` for non-free cells.
    pub region: Vec<Option<u32>>,
    /// The regions.
    pub regions: Vec<Region>,
}

/// Splits the free space of `grid` into regions and labels them.
pub fn segment(grid: &Grid<Cell>) -> Segmentation {
    segment_with(grid, Settings::default())
}

/// The segmentation's two settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Spaces merge where the clearance between them is at least this share of the smaller
    /// one's peak ([`SADDLE_RATIO`]).
    pub saddle_ratio: f32,
    /// Hallway when area ≥ this × width² ([`HALLWAY_ELONGATION`]).
    pub elongation: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            saddle_ratio: SADDLE_RATIO,
            elongation: HALLWAY_ELONGATION,
        }
    }
}

/// [`segment`] with other settings (to measure them against true labels).
pub fn segment_with(grid: &Grid<Cell>, settings: Settings) -> Segmentation {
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

    // Free cells from the widest down; each joins its visited neighbours' spaces, and two spaces
    // that meet merge unless the clearance where they meet is below the ratio of the smaller peak.
    let mut order: Vec<usize> = (0..n).filter(|&i| grid[i].is_free()).collect();
    order.sort_by(|&a, &b| clearance[b].total_cmp(&clearance[a]).then(a.cmp(&b)));
    let mut spaces = Spaces::new(n);
    let mut visited = vec![false; n];
    for &cell in &order {
        let level = clearance[cell];
        visited[cell] = true;
        let mut own: Option<usize> = None;
        for next in neighbours(cell, w, h) {
            if !visited[next] {
                continue;
            }
            let other = spaces.root(next);
            match own {
                None => {
                    spaces.parent[cell] = other;
                    own = Some(other);
                }
                Some(mine) if mine != other => {
                    let (peak_mine, peak_other) = (spaces.peak[mine], spaces.peak[other]);
                    if level >= settings.saddle_ratio * peak_mine.min(peak_other) {
                        let (kept, merged) = if peak_mine >= peak_other {
                            (mine, other)
                        } else {
                            (other, mine)
                        };
                        spaces.parent[merged] = kept;
                        own = Some(kept);
                    }
                }
                Some(_) => {}
            }
        }
        if own.is_none() {
            spaces.peak[cell] = level;
        }
    }

    let mut id = vec![u32::MAX; n];
    let mut region: Vec<Option<u32>> = vec![None; n];
    let mut regions: Vec<Region> = Vec::new();
    for &cell in &order {
        let root = spaces.root(cell);
        if id[root] == u32::MAX {
            id[root] = regions.len() as u32;
            regions.push(Region {
                cells: 0,
                width: 0.0,
                hallway: false,
            });
        }
        region[cell] = Some(id[root]);
        regions[id[root] as usize].cells += 1;
    }
    // Width: twice the clearance that a tenth of the region's cells exceed (one wide spot in a
    // hallway does not make it a room). `order` is widest first, so that cell is the region's
    // `rank`-th.
    let mut seen = vec![0usize; regions.len()];
    for &cell in &order {
        let r = region[cell].map_or(0, |r| r as usize);
        let rank = (regions[r].cells - 1) - (regions[r].cells - 1) * 9 / 10;
        if seen[r] == rank {
            regions[r].width = 2.0 * clearance[cell];
        }
        seen[r] += 1;
    }
    for r in &mut regions {
        r.hallway = r.cells as f32 >= settings.elongation * r.width * r.width;
    }
    Segmentation { region, regions }
}

/// Disjoint sets of cells, each with the clearance of its widest cell.
struct Spaces {
    parent: Vec<usize>,
    peak: Vec<f32>,
}

impl Spaces {
    fn new(n: usize) -> Self {
        Spaces {
            parent: (0..n).collect(),
            peak: vec![0.0; n],
        }
    }

    fn root(&mut self, mut i: usize) -> usize {
        while self.parent[i] != i {
            self.parent[i] = self.parent[self.parent[i]];
            i = self.parent[i];
        }
        i
    }
}

/// Labels every free cell of `grid` hallway or room (see [`segment`]); returns the segmentation.
pub fn label(grid: &mut Grid<Cell>) -> Segmentation {
    label_with(grid, Settings::default())
}

/// [`label`] with other settings.
pub fn label_with(grid: &mut Grid<Cell>, settings: Settings) -> Segmentation {
    let segmentation = segment_with(grid, settings);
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

/// `truth` labelled afresh as a floor without labels would be: [`label_with`] on its free space,
/// doors included.
pub fn relabelled(truth: &Grid<Cell>, settings: Settings) -> Grid<Cell> {
    let mut derived = truth.map(|&c| if c.is_free() { Cell::HALLWAY } else { c });
    label_with(&mut derived, settings);
    derived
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
pub fn agreement(truth: &Grid<Cell>, settings: Settings) -> Agreement {
    agreement_of(truth, &relabelled(truth, settings))
}

/// Scores `derived` labels against `truth`'s classes (same shape), per cell and per region.
pub fn agreement_of(truth: &Grid<Cell>, derived: &Grid<Cell>) -> Agreement {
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
        let s = label(&mut g);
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
        let a = agreement(&truth, Settings::default());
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
        let b = agreement(&truth, Settings::default());
        assert_eq!(b.cells - b.cells_agreeing, 60 * 60 + 30 * 2);
        assert_eq!(b.rooms_called_hallway, 60 * 60 + 30 * 2);
        assert_eq!((b.regions, b.regions_agreeing), (5, 4));
    }

    #[test]
    fn a_closed_lobby_is_a_room_and_a_lone_room_too() {
        let mut g = floor();
        // Narrow the lobby's opening to a door: it becomes its own region, square, so a room.
        fill_rect(&mut g, 145, 60, 175, 62, Cell::Wall);
        fill_rect(&mut g, 155, 60, 164, 62, Cell::HALLWAY);
        let s = label(&mut g);
        assert_eq!(s.regions.len(), 5);
        assert_eq!(g[100 * 320 + 160], ROOM);
        assert_eq!(g[50 * 320 + 100], Cell::HALLWAY, "corridor");
        // A map that is one square room: a room; one long corridor: a hallway.
        let mut lone = Grid::new(50, 50, Cell::Wall);
        fill_rect(&mut lone, 5, 5, 45, 45, Cell::HALLWAY);
        assert_eq!(label(&mut lone).regions.len(), 1);
        assert_eq!(lone[25 * 50 + 25], ROOM);
        let mut corridor = Grid::new(200, 30, Cell::Wall);
        fill_rect(&mut corridor, 5, 5, 195, 25, ROOM);
        label(&mut corridor);
        assert_eq!(corridor[15 * 200 + 100], Cell::HALLWAY);
    }

    #[test]
    fn a_wide_opening_between_wider_rooms_still_separates_them() {
        // Two 5 m × 5 m rooms joined by a 1.8 m opening in a 0.2 m wall: the clearance at the
        // opening (0.9 m) is below 0.6 of each room's peak (2.5 m), so two regions, both rooms.
        let mut g = Grid::new(110, 60, Cell::Wall);
        fill_rect(&mut g, 4, 5, 54, 55, Cell::HALLWAY);
        fill_rect(&mut g, 56, 5, 106, 55, Cell::HALLWAY);
        fill_rect(&mut g, 54, 21, 56, 39, Cell::HALLWAY);
        let s = label(&mut g);
        assert_eq!(s.regions.len(), 2, "{:?}", s.regions);
        assert_eq!((g[30 * 110 + 29], g[30 * 110 + 81]), (ROOM, ROOM));
        assert_ne!(s.region[30 * 110 + 29], s.region[30 * 110 + 81]);
        // Widen the opening to the rooms' full height: one 10.2 m × 5 m space.
        fill_rect(&mut g, 54, 5, 56, 55, Cell::HALLWAY);
        assert_eq!(segment(&g).regions.len(), 1);
    }

    #[test]
    fn a_hallway_with_a_wide_spot_stays_one_hallway() {
        // A 2 m × 30 m corridor widened to 4 m × 4 m in its middle: one region (the clearance
        // never dips between the two), and its width is the corridor's, not the wide spot's: a
        // tenth of its 6,800 cells (the corridor's middle rows and the spot's middle) are 1 m
        // from a wall, so width 2 m and 68 m² ≥ 5.4 × 2², where the spot's own 4 m would make it
        // a room (68 < 5.4 × 4²).
        let mut g = Grid::new(320, 60, Cell::Wall);
        fill_rect(&mut g, 10, 20, 310, 40, Cell::HALLWAY);
        fill_rect(&mut g, 140, 10, 180, 50, Cell::HALLWAY);
        let s = label(&mut g);
        assert_eq!(s.regions.len(), 1, "{:?}", s.regions);
        let r = &s.regions[0];
        assert_eq!(r.cells, 300 * 20 + 40 * 20);
        assert_eq!(r.width, 20.0, "{r:?}");
        assert_eq!(g[30 * 320 + 20], Cell::HALLWAY);
        assert_eq!(g[30 * 320 + 160], Cell::HALLWAY);
    }
}
