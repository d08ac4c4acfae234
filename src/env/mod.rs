//! Worlds: the true map a trial runs in (a semantic occupancy grid, its resolution, a start pose
//! and a goal), the generators that build them from a seed, and the JSON map format.

pub mod floor;
pub mod hallway;
pub mod jintersection;
pub mod map_json;
pub mod procedural_floor;
pub mod random_map;
pub mod semantics;
pub mod university;

use crate::grid::distance::{to_cells, DistanceMapper, UNREACHABLE};
use crate::grid::inflate::Inflation;
use crate::grid::Grid;
use glam::Vec2;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Default size of a cell, metres.
pub const DEFAULT_RESOLUTION_M: f32 = 0.4;
/// Default robot radius used to inflate walls, metres (the paper's 0.75 m).
pub const DEFAULT_INFLATION_M: f32 = 0.75;
/// Largest grid accepted from a user, in cells (e.g. 2000 × 2000).
pub const MAX_CELLS: usize = 4_000_000;

/// The semantic class of a free cell. Extensible: new classes get new codes ≥ 6.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SemanticClass {
    /// Corridors and other open shared space.
    Hallway,
    /// Inside a room.
    Room,
    /// Painted red (J-Intersection, Parallel Hallway).
    Red,
    /// Painted blue (J-Intersection, Parallel Hallway).
    Blue,
    /// A doorway between regions (labelled floors such as the MIT floor plans).
    Door,
}

impl SemanticClass {
    /// Every class, in code order.
    pub const ALL: [SemanticClass; 5] =
        [Self::Hallway, Self::Room, Self::Red, Self::Blue, Self::Door];

    /// Lower-case name used in files and the CLI.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hallway => "hallway",
            Self::Room => "room",
            Self::Red => "red",
            Self::Blue => "blue",
            Self::Door => "door",
        }
    }
}

/// One cell of a map: unknown (not observed), a wall, or free space of some class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Cell {
    /// Not observed (in a partial map) or outside the building (in a true map).
    #[default]
    Unknown,
    /// An obstacle.
    Wall,
    /// Traversable space and what it looks like.
    Free(SemanticClass),
}

impl Cell {
    /// Free hallway space, the default free cell.
    pub const HALLWAY: Cell = Cell::Free(SemanticClass::Hallway);

    /// The byte code of the cell, as the canvas and the wasm API see it:
    /// 0 unknown, 1 wall, 2 hallway, 3 room, 4 red, 5 blue, 6 door.
    pub fn code(self) -> u8 {
        match self {
            Cell::Unknown => 0,
            Cell::Wall => 1,
            Cell::Free(SemanticClass::Hallway) => 2,
            Cell::Free(SemanticClass::Room) => 3,
            Cell::Free(SemanticClass::Red) => 4,
            Cell::Free(SemanticClass::Blue) => 5,
            Cell::Free(SemanticClass::Door) => 6,
        }
    }

    /// The cell of a byte code, `None` for codes without a meaning.
    pub fn from_code(code: u8) -> Option<Cell> {
        Some(match code {
            0 => Cell::Unknown,
            1 => Cell::Wall,
            2 => Cell::Free(SemanticClass::Hallway),
            3 => Cell::Free(SemanticClass::Room),
            4 => Cell::Free(SemanticClass::Red),
            5 => Cell::Free(SemanticClass::Blue),
            6 => Cell::Free(SemanticClass::Door),
            _ => return None,
        })
    }

    /// True for free space of any class.
    pub fn is_free(self) -> bool {
        matches!(self, Cell::Free(_))
    }

    /// True for anything but [`Cell::Unknown`].
    pub fn is_known(self) -> bool {
        self != Cell::Unknown
    }
}

/// A position (cell units) and a heading (radians, 0 = +x, counter-clockwise on screen is −y).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position in cell units.
    pub position: Vec2,
    /// Heading in radians.
    pub heading: f32,
}

impl Pose {
    /// A pose at `position` facing +x.
    pub fn at(position: Vec2) -> Self {
        Self {
            position,
            heading: 0.0,
        }
    }
}

/// The environments the generators build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum EnvKind {
    /// Paper §V: the memory test with a coloured hook and a fork.
    JIntersection,
    /// Paper §VI-B: three hallways joined by one passage room per pair.
    ParallelHallway,
    /// Paper §VI-C: real university floors with hallway/room labels and clutter.
    University,
    /// Random user-like maps ([`random_map`]); LSP-GNN has a model trained on them, LSP-Local
    /// uses the University Building's.
    Random,
}

impl EnvKind {
    /// Every generator.
    pub const ALL: [EnvKind; 4] = [
        EnvKind::JIntersection,
        EnvKind::ParallelHallway,
        EnvKind::University,
        EnvKind::Random,
    ];
    /// The procedural environments of paper §V–VI-B (small maps: the many-seed tests use them).
    pub const SYNTHETIC: [EnvKind; 2] = [EnvKind::JIntersection, EnvKind::ParallelHallway];

    /// The name used by the CLI and the wasm API.
    pub fn name(self) -> &'static str {
        match self {
            EnvKind::JIntersection => "jintersection",
            EnvKind::ParallelHallway => "hallway",
            EnvKind::University => "university",
            EnvKind::Random => "random",
        }
    }

    /// Parses a name as given by [`EnvKind::name`] (also accepts a few spellings).
    pub fn parse(name: &str) -> Result<EnvKind, WorldError> {
        match name
            .trim()
            .to_ascii_lowercase()
            .replace(['-', '_', ' '], "")
            .as_str()
        {
            "jintersection" | "j" => Ok(EnvKind::JIntersection),
            "hallway" | "parallelhallway" => Ok(EnvKind::ParallelHallway),
            "university" | "universitybuilding" => Ok(EnvKind::University),
            "random" => Ok(EnvKind::Random),
            _ => Err(WorldError::UnknownEnvironment(name.to_string())),
        }
    }

    /// The world of this environment for `seed`.
    pub fn generate(self, seed: u64) -> Result<World, WorldError> {
        match self {
            EnvKind::JIntersection => Ok(jintersection::generate(seed)),
            EnvKind::ParallelHallway => Ok(hallway::generate(seed)),
            EnvKind::University => university::generate(seed),
            EnvKind::Random => random_map::generate(seed),
        }
    }

    /// The robot of this environment (university floors: finer cells, so a smaller radius).
    pub fn sim_config(self) -> crate::sim::SimConfig {
        match self {
            EnvKind::University => crate::sim::SimConfig {
                inflation_m: university::INFLATION_M,
                ..Default::default()
            },
            _ => crate::sim::SimConfig::default(),
        }
    }
}

/// What is wrong with a world or a map file.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum WorldError {
    /// The environment name is not one of the generators.
    #[error(
        "unknown environment {0:?} (expected one of: jintersection, hallway, university, random)"
    )]
    UnknownEnvironment(String),
    /// Zero or too many cells.
    #[error("grid size {width}×{height} is not allowed (needs 1 to {max} cells)")]
    BadSize {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// Largest cell count accepted.
        max: usize,
    },
    /// Resolution not a positive finite number.
    #[error("resolution {0} m per cell is not a positive finite number")]
    BadResolution(f32),
    /// Start or goal outside the grid or not finite.
    #[error("{which} ({x}, {y}) is outside the {width}×{height} grid")]
    OutsideGrid {
        /// "start" or "goal".
        which: &'static str,
        /// Column coordinate.
        x: f32,
        /// Row coordinate.
        y: f32,
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// Start or goal in a wall or in unknown space.
    #[error("{which} ({x}, {y}) is inside a wall")]
    InWall {
        /// "start" or "goal".
        which: &'static str,
        /// Column coordinate.
        x: f32,
        /// Row coordinate.
        y: f32,
    },
    /// Start or goal is not free space.
    #[error("{which} ({x}, {y}) is in unknown space, not free space")]
    NotFree {
        /// "start" or "goal".
        which: &'static str,
        /// Column coordinate.
        x: f32,
        /// Row coordinate.
        y: f32,
    },
    /// Start and goal in one cell: nothing to plan.
    #[error("start and goal are in the same cell ({x}, {y}): nothing to plan")]
    StartIsGoal {
        /// Goal x, cell units.
        x: f32,
        /// Goal y, cell units.
        y: f32,
    },
    /// No path for the inflated robot.
    #[error("start and goal are not connected for a robot of radius {inflation_m} m (walls are inflated by it; passages narrower than about twice that are closed)")]
    NotConnected {
        /// The robot radius used.
        inflation_m: f32,
    },
    /// A malformed map file.
    #[error("map file: {0}")]
    Format(String),
}

/// A true map: the semantic grid, its scale, the robot's start and the goal.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    /// The cells.
    pub grid: Grid<Cell>,
    /// Metres per cell.
    pub resolution: f32,
    /// Where the robot starts (cell units).
    pub start: Pose,
    /// Where the robot must go (cell units).
    pub goal: Vec2,
}

/// Where a robot of radius `radius_cells` cannot stand on the true map `grid`: within that
/// radius of a wall or of the outside (unknown). The one notion of drivable: the start and goal
/// draw, [`World::validate`], the trial's budget and the Known planner all use it, with the
/// distance fields' connectivity (4-connected; a diagonal move needs both side cells open).
pub fn drivable(grid: &Grid<Cell>, radius_cells: f32) -> Inflation {
    // Unknown space in a true map is outside the building: an obstacle.
    Inflation::of(grid.width(), grid.height(), radius_cells, |i| {
        !grid[i].is_free()
    })
}

/// The cells of the largest 4-connected set of cells where `open` holds (4-connected is the
/// connectivity of the distance fields, whose diagonal moves need both side cells open).
pub(crate) fn largest_component(w: usize, h: usize, open: impl Fn(usize) -> bool) -> Vec<usize> {
    let mut seen = vec![false; w * h];
    let mut best = Vec::new();
    for seed in 0..w * h {
        if seen[seed] || !open(seed) {
            continue;
        }
        seen[seed] = true;
        let (mut component, mut stack) = (Vec::new(), vec![seed]);
        while let Some(i) = stack.pop() {
            component.push(i);
            let (x, y) = (i % w, i / w);
            for j in [
                (x > 0).then(|| i - 1),
                (x + 1 < w).then(|| i + 1),
                (y > 0).then(|| i - w),
                (y + 1 < h).then(|| i + w),
            ]
            .into_iter()
            .flatten()
            {
                if !seen[j] && open(j) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        if component.len() > best.len() {
            best = component;
        }
    }
    best.sort_unstable();
    best
}

impl World {
    /// Checks the world can host a trial for a robot of radius `inflation_m`: a sane size and
    /// resolution, start and goal inside, in free space and connected once walls are inflated.
    /// Returns the shortest start→goal distance in cells.
    pub fn validate(&self, inflation_m: f32) -> Result<f64, WorldError> {
        let (w, h) = (self.grid.width(), self.grid.height());
        if w == 0 || h == 0 || w.saturating_mul(h) > MAX_CELLS {
            return Err(WorldError::BadSize {
                width: w,
                height: h,
                max: MAX_CELLS,
            });
        }
        if !(self.resolution.is_finite() && self.resolution > 0.0) {
            return Err(WorldError::BadResolution(self.resolution));
        }
        let start = self.checked_cell("start", self.start.position)?;
        let goal = self.checked_cell("goal", self.goal)?;
        if start == goal {
            return Err(WorldError::StartIsGoal {
                x: self.goal.x,
                y: self.goal.y,
            });
        }
        let inflation = self.inflation(inflation_m);
        let mut mapper = DistanceMapper::new();
        let field = mapper.distance_field(w, h, |i| !inflation.is_blocked(i), &[goal]);
        let d = field[start];
        if d == UNREACHABLE {
            return Err(WorldError::NotConnected { inflation_m });
        }
        Ok(to_cells(d))
    }

    /// The walls of the true map inflated by `inflation_m` metres.
    pub fn inflation(&self, inflation_m: f32) -> Inflation {
        drivable(&self.grid, inflation_m / self.resolution)
    }

    fn checked_cell(&self, which: &'static str, p: Vec2) -> Result<usize, WorldError> {
        let index = self.grid.index_of_point(p).ok_or(WorldError::OutsideGrid {
            which,
            x: p.x,
            y: p.y,
            width: self.grid.width(),
            height: self.grid.height(),
        })?;
        match self.grid[index] {
            Cell::Free(_) => Ok(index),
            Cell::Wall => Err(WorldError::InWall {
                which,
                x: p.x,
                y: p.y,
            }),
            Cell::Unknown => Err(WorldError::NotFree {
                which,
                x: p.x,
                y: p.y,
            }),
        }
    }

    /// Paints the rectangle `[x0, x1) × [y0, y1)` (clipped to the grid) with `cell`.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, cell: Cell) {
        fill_rect(&mut self.grid, x0, y0, x1, y1, cell);
    }
}

/// A rectangle `[x0, x1) × [y0, y1)` of cells (the generators' building block).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub(crate) x0: i64,
    pub(crate) y0: i64,
    pub(crate) x1: i64,
    pub(crate) y1: i64,
}

impl Rect {
    pub(crate) fn w(&self) -> i64 {
        self.x1 - self.x0
    }
    pub(crate) fn h(&self) -> i64 {
        self.y1 - self.y0
    }
    pub(crate) fn centre(&self) -> (i64, i64) {
        ((self.x0 + self.x1) / 2, (self.y0 + self.y1) / 2)
    }
}

/// Paints the rectangle `[x0, x1) × [y0, y1)` (clipped to the grid) with `cell`.
pub fn fill_rect(grid: &mut Grid<Cell>, x0: i64, y0: i64, x1: i64, y1: i64, cell: Cell) {
    for y in y0.max(0)..y1.min(grid.height() as i64) {
        for x in x0.max(0)..x1.min(grid.width() as i64) {
            if let Some(c) = grid.get_mut(x, y) {
                *c = cell;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corridor(width: usize) -> World {
        // A 12-long corridor `width` cells wide, walls around.
        let mut grid = Grid::new(14, width + 2, Cell::Wall);
        fill_rect(&mut grid, 1, 1, 13, 1 + width as i64, Cell::HALLWAY);
        let y = 1.0 + width as f32 / 2.0;
        World {
            grid,
            resolution: 0.4,
            start: Pose::at(Vec2::new(2.5, y)),
            goal: Vec2::new(11.5, y),
        }
    }

    #[test]
    fn cell_codes_round_trip() {
        for code in 0..=255u8 {
            if let Some(cell) = Cell::from_code(code) {
                assert_eq!(cell.code(), code);
            }
        }
        assert_eq!(Cell::from_code(6), Some(Cell::Free(SemanticClass::Door)));
        assert_eq!(Cell::from_code(7), None);
    }

    #[test]
    fn validate_measures_the_corridor_and_closes_narrow_ones() {
        // 0.75 m / 0.4 m = 1.875 cells: a 3-wide corridor leaves its centre line open.
        let d = corridor(3).validate(0.75).unwrap();
        assert!((d - 9.0).abs() < 1e-9, "{d}");
        assert_eq!(
            corridor(2).validate(0.75),
            Err(WorldError::NotConnected { inflation_m: 0.75 })
        );
    }

    #[test]
    fn validate_names_bad_start_and_goal() {
        let mut w = corridor(3);
        w.goal = Vec2::new(0.5, 0.5);
        assert!(matches!(
            w.validate(0.75),
            Err(WorldError::InWall { which: "goal", .. })
        ));
        w.goal = Vec2::new(40.0, 1.0);
        assert!(matches!(
            w.validate(0.75),
            Err(WorldError::OutsideGrid { which: "goal", .. })
        ));
        let mut w = corridor(3);
        w.start.position = Vec2::new(f32::NAN, 1.0);
        assert!(matches!(
            w.validate(0.75),
            Err(WorldError::OutsideGrid { which: "start", .. })
        ));
        let mut w = corridor(3);
        w.resolution = -1.0;
        assert_eq!(w.validate(0.75), Err(WorldError::BadResolution(-1.0)));
        let mut w = corridor(3);
        w.goal = w.start.position + Vec2::new(0.2, 0.1);
        let error = w.validate(0.75).unwrap_err();
        assert!(
            matches!(error, WorldError::StartIsGoal { .. })
                && error.to_string().contains("same cell"),
            "{error}"
        );
    }

    #[test]
    fn env_names_parse() {
        for kind in EnvKind::ALL {
            assert_eq!(EnvKind::parse(kind.name()), Ok(kind));
        }
        assert!(EnvKind::parse("maze")
            .unwrap_err()
            .to_string()
            .contains("maze"));
    }
}
