//! The University Building environment (paper §VI-C): real floors of university buildings
//! (`../shared/maps/amrl-vectormaps`, embedded as `floors.bin`) and procedural floors
//! ([`super::procedural_floor`], a quarter of the seeds), rasterised at
//! [`RESOLUTION_M`], labelled hallway / room ([`super::semantics`]), cluttered with
//! furniture-like obstacles in rooms, with a start and goal far apart — all drawn from the seed.
//!
//! Scale: real doors are about 0.9 m wide, so these floors use 0.15 m cells and a robot of
//! radius [`INFLATION_M`] (the other environments: 0.4 m cells, 0.75 m): a 0.9 m door keeps a
//! 0.3 m wide lane for the robot's centre.

use super::floor::{self, FloorPlan};
use super::{semantics, Cell, Pose, SemanticClass, World, WorldError};
use crate::grid::distance::{to_cells, DistanceMapper};
use crate::grid::inflate::Inflation;
use crate::grid::Grid;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

/// Metres per cell of university floors.
pub const RESOLUTION_M: f32 = 0.15;
/// Robot radius on university floors, metres.
pub const INFLATION_M: f32 = 0.3;
/// Wall thickness when rasterising vector maps, metres.
pub const WALL_THICKNESS_M: f32 = 0.15;
/// The known start→goal shortest path is at least this long, metres.
pub const MIN_SHORTEST_PATH_M: f32 = 40.0;
/// Floors kept out of training (evaluation on floors the models never saw).
pub const HELD_OUT: [&str; 5] = ["AHG1", "GDC1", "GHC7", "NSH1", "ASE1"];

/// The embedded floors: `LSPF`, u32 count, then per floor a u8 name length, the name, a u32
/// segment count and `x0 y0 x1 y1` f32 quads (metres), all little-endian, deflate-compressed.
static FLOORS_BIN: &[u8] = include_bytes!("floors.bin");

/// One embedded floor: its name and wall segments `[x0, y0, x1, y1]` in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct FloorData {
    /// The floor's name, e.g. `GDC1`.
    pub name: String,
    /// Wall segments, metres.
    pub segments: Vec<[f32; 4]>,
}

/// Packs floors into the `floors.bin` format.
pub fn pack(floors: &[FloorData]) -> Vec<u8> {
    let mut raw = b"LSPF".to_vec();
    raw.extend((floors.len() as u32).to_le_bytes());
    for f in floors {
        raw.push(f.name.len() as u8);
        raw.extend(f.name.as_bytes());
        raw.extend((f.segments.len() as u32).to_le_bytes());
        for s in &f.segments {
            for v in s {
                raw.extend(v.to_le_bytes());
            }
        }
    }
    miniz_oxide::deflate::compress_to_vec(&raw, 9)
}

/// Unpacks the `floors.bin` format.
pub fn unpack(bytes: &[u8]) -> Result<Vec<FloorData>, WorldError> {
    let bad = |what: &str| WorldError::Format(format!("floor pack: {what}"));
    let raw = miniz_oxide::inflate::decompress_to_vec_with_limit(bytes, floor::MAX_FILE_BYTES)
        .map_err(|e| bad(&format!("{e:?}")))?;
    let mut pos = 0usize;
    let mut take = |n: usize| -> Result<&[u8], WorldError> {
        let slice = raw.get(pos..pos + n).ok_or_else(|| bad("truncated"))?;
        pos += n;
        Ok(slice)
    };
    if take(4)? != b"LSPF" {
        return Err(bad("wrong magic"));
    }
    let u32_of = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let count = u32_of(take(4)?);
    let mut floors = Vec::new();
    for _ in 0..count {
        let len = take(1)?[0] as usize;
        let name =
            String::from_utf8(take(len)?.to_vec()).map_err(|_| bad("a name is not UTF-8"))?;
        let n = u32_of(take(4)?) as usize;
        let data = take(n * 16)?;
        let segments = data
            .chunks_exact(16)
            .map(|c| {
                std::array::from_fn(|k| {
                    f32::from_le_bytes([c[4 * k], c[4 * k + 1], c[4 * k + 2], c[4 * k + 3]])
                })
            })
            .collect();
        floors.push(FloorData { name, segments });
    }
    Ok(floors)
}

/// Reads amrl vector maps (`NAME.vectormap.json`) from `dir`, sorted by name.
pub fn read_vector_maps(dir: &std::path::Path) -> Result<Vec<FloorData>, String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| format!("reading {}: {e}", dir.display()))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|f| f.strip_suffix(".vectormap.json").map(str::to_string))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|name| {
            let path = dir.join(format!("{name}.vectormap.json"));
            let text = std::fs::read_to_string(&path)
                .map_err(|e| format!("reading {}: {e}", path.display()))?;
            Ok(FloorData {
                segments: floor::segments_of(&text)
                    .map_err(|e| format!("{}: {e}", path.display()))?,
                name,
            })
        })
        .collect()
}

/// The embedded floors' names, sorted.
pub fn floor_names() -> Vec<&'static str> {
    floors().iter().map(|f| f.name.as_str()).collect()
}

/// The floors a generated seed draws from (all embedded floors but [`HELD_OUT`]).
pub fn training_floors() -> Vec<&'static str> {
    floor_names()
        .into_iter()
        .filter(|n| !HELD_OUT.contains(n))
        .collect()
}

struct LoadedFloor {
    name: String,
    segments: Vec<[f32; 4]>,
    plan: OnceLock<Result<FloorPlan, WorldError>>,
}

fn floors() -> &'static [LoadedFloor] {
    static FLOORS: OnceLock<Vec<LoadedFloor>> = OnceLock::new();
    FLOORS.get_or_init(|| {
        // The pack is built into the binary and checked by the tests.
        unpack(FLOORS_BIN)
            .unwrap_or_default()
            .into_iter()
            .map(|f| LoadedFloor {
                name: f.name,
                segments: f.segments,
                plan: OnceLock::new(),
            })
            .collect()
    })
}

/// The labelled floor plan of embedded floor `name` (rasterised once, then cached).
pub fn floor_plan(name: &str) -> Result<&'static FloorPlan, WorldError> {
    let f = floors()
        .iter()
        .find(|f| f.name.eq_ignore_ascii_case(name))
        .ok_or_else(|| {
            WorldError::Format(format!(
                "unknown floor {name:?} (floors: {})",
                floor_names().join(", ")
            ))
        })?;
    f.plan
        .get_or_init(|| {
            let mut plan = floor::from_segments(&f.segments, RESOLUTION_M, WALL_THICKNESS_M)?;
            semantics::label(&mut plan.grid, plan.resolution);
            Ok(plan)
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// Every fourth seed (on average) builds a procedural floor instead of a real one.
pub const PROCEDURAL_SHARE: f64 = 0.25;

/// The world of `seed`: a training floor or (a quarter of seeds) a procedural floor, picked by
/// the seed, cluttered, start and goal drawn.
pub fn generate(seed: u64) -> Result<World, WorldError> {
    if ChaCha8Rng::seed_from_u64(seed ^ 0x5052_4f43_4544).random_bool(PROCEDURAL_SHARE) {
        // Procedural floors come labelled: nothing to derive.
        return world_on(&super::procedural_floor::generate(seed), seed);
    }
    generate_on(&training_floors(), seed)
}

/// The world of `seed` on one of the embedded floors `names`, picked by the seed.
pub fn generate_on(names: &[&str], seed: u64) -> Result<World, WorldError> {
    if names.is_empty() {
        return Err(WorldError::Format(
            "no university floors to draw from".into(),
        ));
    }
    let name = names[ChaCha8Rng::seed_from_u64(seed ^ 0x554e_4956).random_range(0..names.len())];
    world_on(floor_plan(name)?, seed)
}

/// A world on `plan` (labelled) for `seed`: clutter in rooms, then a start and a goal whose known
/// shortest path is at least [`MIN_SHORTEST_PATH_M`] (or the longest found, if the floor has none
/// that long).
pub fn world_on(plan: &FloorPlan, seed: u64) -> Result<World, WorldError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x464c_4f4f);
    let mut grid = plan.grid.clone();
    let resolution = plan.resolution;
    add_clutter(&mut grid, resolution, &mut rng);
    let (start, goal) = far_apart(
        &grid,
        INFLATION_M / resolution,
        (MIN_SHORTEST_PATH_M / resolution) as f64,
        &mut rng,
    )
    .ok_or(WorldError::NotConnected {
        inflation_m: INFLATION_M,
    })?;
    let world = World {
        start: Pose::at(grid.center(start)),
        goal: grid.center(goal),
        grid,
        resolution,
    };
    world.validate(INFLATION_M)?;
    Ok(world)
}

/// A start and a goal cell in the largest part of `grid` a robot of radius `radius_cells` can
/// drive through, the goal at least `min_cells` away along the known shortest path where such a
/// pair turns up in 16 random starts, else the farthest pair found; `None` if nothing is drivable.
pub(super) fn far_apart(
    grid: &Grid<Cell>,
    radius_cells: f32,
    min_cells: f64,
    rng: &mut ChaCha8Rng,
) -> Option<(usize, usize)> {
    let (w, h) = (grid.width(), grid.height());
    let inflation = Inflation::of(w, h, radius_cells, |i| !grid[i].is_free());
    let open = largest_component(w, h, |i| !inflation.is_blocked(i));
    if open.is_empty() {
        return None;
    }
    let mut mapper = DistanceMapper::new();
    let mut best: Option<(f64, usize, usize)> = None;
    for _ in 0..16 {
        let start = open[rng.random_range(0..open.len())];
        let field = mapper.distance_field(w, h, |i| !inflation.is_blocked(i), &[start]);
        let far: Vec<usize> = open
            .iter()
            .copied()
            .filter(|&i| to_cells(field[i]) >= min_cells)
            .collect();
        if !far.is_empty() {
            let goal = far[rng.random_range(0..far.len())];
            best = Some((to_cells(field[goal]), start, goal));
            break;
        }
        let goal = *open
            .iter()
            .max_by_key(|&&i| field[i])
            .expect("the component is not empty");
        if best.is_none_or(|(d, _, _)| to_cells(field[goal]) > d) {
            best = Some((to_cells(field[goal]), start, goal));
        }
    }
    best.map(|(_, start, goal)| (start, goal))
}

/// The cells of the largest 4-connected set of cells where `open` holds (4-connected is the
/// connectivity of the distance fields, whose diagonal moves need both side cells open).
fn largest_component(w: usize, h: usize, open: impl Fn(usize) -> bool) -> Vec<usize> {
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

/// Furniture: small rectangles inside rooms, each at least a robot diameter (plus a cell) from
/// walls, doors and other furniture, so no passage is ever closed.
fn add_clutter(grid: &mut Grid<Cell>, resolution: f32, rng: &mut ChaCha8Rng) {
    let (w, h) = (grid.width(), grid.height());
    let room = Cell::Free(SemanticClass::Room);
    let room_cells: Vec<usize> = (0..w * h).filter(|&i| grid[i] == room).collect();
    let clearance = 2.0 * INFLATION_M / resolution + 1.5;
    let mut reserved = Inflation::of(w, h, clearance, |i| !grid[i].is_free());
    // About one piece per 8 m² of room.
    let pieces = (room_cells.len() as f32 * resolution * resolution / 8.0) as usize;
    for _ in 0..pieces * 3 {
        if room_cells.is_empty() {
            break;
        }
        let c = room_cells[rng.random_range(0..room_cells.len())];
        let (cx, cy) = ((c % w) as i64, (c / w) as i64);
        let side = |rng: &mut ChaCha8Rng| {
            (rng.random_range(0.4..1.4) / resolution).round().max(1.0) as i64
        };
        let (sx, sy) = (side(rng), side(rng));
        let cells: Vec<usize> = (0..sy)
            .flat_map(|dy| (0..sx).map(move |dx| (cx + dx, cy + dy)))
            .filter_map(|(x, y)| grid.index(x, y))
            .collect();
        if cells.len() as i64 != sx * sy
            || cells
                .iter()
                .any(|&i| grid[i] != room || reserved.is_blocked(i))
        {
            continue;
        }
        for &i in &cells {
            grid.cells_mut()[i] = Cell::Wall;
            reserved.add_obstacle(i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::distance::UNREACHABLE;

    #[test]
    fn pack_round_trips_and_rejects_damage() {
        let floors = vec![
            FloorData {
                name: "A".into(),
                segments: vec![[0.0, 1.0, 2.0, 3.5]],
            },
            FloorData {
                name: "BB".into(),
                segments: vec![],
            },
        ];
        let bytes = pack(&floors);
        assert_eq!(unpack(&bytes).unwrap(), floors);
        assert!(unpack(&bytes[..bytes.len() / 2]).is_err());
        assert!(unpack(b"not deflate at all").is_err());
        assert!(
            unpack(&miniz_oxide::deflate::compress_to_vec(b"XXXX\0\0\0\0", 6))
                .unwrap_err()
                .to_string()
                .contains("magic")
        );
    }

    #[test]
    fn embedded_floors_are_the_shared_maps() {
        let dir =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps/amrl-vectormaps");
        let shared =
            read_vector_maps(&dir).expect("../shared/maps is needed by this test (see the README)");
        assert_eq!(shared.len(), 21);
        assert_eq!(
            unpack(FLOORS_BIN).unwrap(),
            shared,
            "src/env/floors.bin is stale: run `lsp-gnn pack-floors`"
        );
        assert_eq!(training_floors().len(), 21 - HELD_OUT.len());
    }

    #[test]
    fn worlds_are_deterministic_far_apart_and_cluttered() {
        let a = generate(3).unwrap();
        assert_eq!(a, generate(3).unwrap());
        let d = a.validate(INFLATION_M).unwrap() * RESOLUTION_M as f64;
        assert!(d >= MIN_SHORTEST_PATH_M as f64, "{d} m");
        let plan_walls = |w: &World| w.grid.cells().iter().filter(|&&c| c == Cell::Wall).count();
        // Same floor, other seed: same size; clutter differs.
        let floor = floor_plan("GDC1").unwrap();
        let (x, y) = (world_on(floor, 1).unwrap(), world_on(floor, 2).unwrap());
        assert_ne!(x.grid, y.grid);
        let bare = floor
            .grid
            .cells()
            .iter()
            .filter(|&&c| c == Cell::Wall)
            .count();
        assert!(plan_walls(&x) > bare + 100, "clutter adds walls");
        assert!(x
            .grid
            .cells()
            .iter()
            .any(|&c| c == Cell::Free(SemanticClass::Room)));
    }

    /// Doors of `grid`: pairs of regions whose cells touch, with the clearance (distance to the
    /// nearest non-free cell, metres) of the widest touching cell — half the door's width.
    fn doors(
        grid: &Grid<Cell>,
        s: &semantics::Segmentation,
    ) -> std::collections::BTreeMap<(u32, u32), f32> {
        let (w, h) = (grid.width(), grid.height());
        let walls: Vec<usize> = (0..w * h).filter(|&i| !grid[i].is_free()).collect();
        let clearance = DistanceMapper::new()
            .distance_field(w, h, |_| true, &walls)
            .to_vec();
        let mut doors = std::collections::BTreeMap::new();
        for i in 0..w * h {
            for j in [i + 1, i + w] {
                if j >= w * h || (j == i + 1 && j % w == 0) {
                    continue;
                }
                if let (Some(a), Some(b)) = (s.region[i], s.region[j]) {
                    if a != b {
                        let c = to_cells(clearance[i].min(clearance[j])) as f32 * RESOLUTION_M;
                        let e = doors.entry((a.min(b), a.max(b))).or_insert(0.0f32);
                        *e = e.max(c);
                    }
                }
            }
        }
        doors
    }

    /// Whether the inflated robot passes from region `a` to region `b` through their cells alone.
    fn passes(grid: &Grid<Cell>, s: &semantics::Segmentation, a: u32, b: u32) -> bool {
        let (w, h) = (grid.width(), grid.height());
        let inflation = Inflation::of(w, h, INFLATION_M / RESOLUTION_M, |i| !grid[i].is_free());
        let inside = |i: usize| {
            !inflation.is_blocked(i) && (s.region[i] == Some(a) || s.region[i] == Some(b))
        };
        let sources: Vec<usize> = (0..w * h)
            .filter(|&i| inside(i) && s.region[i] == Some(a))
            .collect();
        let field = DistanceMapper::new()
            .distance_field(w, h, inside, &sources)
            .to_vec();
        (0..w * h).any(|i| s.region[i] == Some(b) && inside(i) && field[i] != UNREACHABLE)
    }

    #[test]
    fn doors_of_the_training_floors_are_passable() {
        // Every opening between two regions at least 0.75 m wide (a door: the narrowest real doors
        // are about 0.8 m) lets the robot through, on every training floor.
        let (mut total, mut failed) = (0, Vec::new());
        for name in training_floors() {
            let plan = floor_plan(name).unwrap();
            let s = semantics::segment(&plan.grid, RESOLUTION_M);
            for ((a, b), half_width) in doors(&plan.grid, &s) {
                if half_width >= 0.375 {
                    total += 1;
                    if !passes(&plan.grid, &s, a, b) {
                        failed.push(format!(
                            "{name}: regions {a}-{b}, {:.2} m wide",
                            2.0 * half_width
                        ));
                    }
                }
            }
        }
        assert!(total > 500, "{total} doors");
        assert!(
            failed.is_empty(),
            "{} of {total} doors closed: {:?}",
            failed.len(),
            &failed[..failed.len().min(5)]
        );
    }

    #[test]
    fn clutter_closes_no_passage() {
        // The regions the robot reaches from the start are the same with and without clutter.
        for name in training_floors() {
            let plan = floor_plan(name).unwrap();
            let world = world_on(plan, 11).unwrap();
            let (w, h) = (world.grid.width(), world.grid.height());
            let s = semantics::segment(&plan.grid, RESOLUTION_M);
            let start = world.grid.index_of_point(world.start.position).unwrap();
            let regions_reached = |grid: &Grid<Cell>| {
                let inflation =
                    Inflation::of(w, h, INFLATION_M / RESOLUTION_M, |i| !grid[i].is_free());
                let field = DistanceMapper::new()
                    .distance_field(w, h, |i| !inflation.is_blocked(i), &[start])
                    .to_vec();
                let mut seen = vec![false; s.regions.len()];
                for (i, r) in s.region.iter().enumerate() {
                    if let Some(r) = r {
                        seen[*r as usize] |= field[i] != UNREACHABLE;
                    }
                }
                seen
            };
            assert_eq!(
                regions_reached(&plan.grid),
                regions_reached(&world.grid),
                "{name}: clutter closed a region"
            );
        }
    }
}
