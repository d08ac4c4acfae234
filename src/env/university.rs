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
/// The known start→goal shortest path is at least this long, metres (amrl, procedural and
/// imported floors; each floor plan carries its own, [`FloorPlan::min_path_m`]).
pub const MIN_SHORTEST_PATH_M: f32 = floor::MIN_PATH_M;
/// Floors kept out of training (evaluation on floors the models never saw).
pub const HELD_OUT: [&str; 5] = ["AHG1", "GDC1", "GHC7", "NSH1", "ASE1"];
/// Prefix of the embedded MIT floors' names (`MIT-<building>-<floor>`).
pub const MIT_PREFIX: &str = "MIT-";
/// MIT buildings kept out of training, whole (validation): chosen before any evaluation on them,
/// 12 of the 49 floors, small and large buildings among them.
pub const MIT_VALIDATION_BUILDINGS: [&str; 4] = ["9", "37", "56", "W51"];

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

/// The embedded MIT floors: `LSPM`, u32 count, then per floor a u8 name length, the name, a u32
/// byte count and the floor's semantic PNG ([`floor::from_semantic_png`]), little-endian.
static MIT_FLOORS_BIN: &[u8] = include_bytes!("mit_floors.bin");

/// Packs named semantic PNGs into the `mit_floors.bin` format.
pub fn pack_pngs(floors: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut raw = b"LSPM".to_vec();
    raw.extend((floors.len() as u32).to_le_bytes());
    for (name, png) in floors {
        raw.push(name.len() as u8);
        raw.extend(name.as_bytes());
        raw.extend((png.len() as u32).to_le_bytes());
        raw.extend(png);
    }
    raw
}

/// Unpacks the `mit_floors.bin` format into names and PNG bytes.
pub fn unpack_pngs(raw: &[u8]) -> Result<Vec<(String, &[u8])>, WorldError> {
    let bad = |what: &str| WorldError::Format(format!("MIT floor pack: {what}"));
    let mut pos = 0usize;
    let mut take = |n: usize| -> Result<&[u8], WorldError> {
        let slice = raw.get(pos..pos + n).ok_or_else(|| bad("truncated"))?;
        pos += n;
        Ok(slice)
    };
    if take(4)? != b"LSPM" {
        return Err(bad("wrong magic"));
    }
    let u32_of = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize;
    let count = u32_of(take(4)?);
    let mut floors = Vec::new();
    for _ in 0..count {
        let len = take(1)?[0] as usize;
        let name =
            String::from_utf8(take(len)?.to_vec()).map_err(|_| bad("a name is not UTF-8"))?;
        let n = u32_of(take(4)?);
        floors.push((name, take(n)?));
    }
    Ok(floors)
}

/// Reads the MIT semantic floor plans (`B-F.png`) of `dir`, named `MIT-B-F`, sorted by name.
pub fn read_semantic_pngs(dir: &std::path::Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| format!("reading {}: {e}", dir.display()))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter_map(|f| f.strip_suffix(".png").map(str::to_string))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|stem| {
            let path = dir.join(format!("{stem}.png"));
            let bytes =
                std::fs::read(&path).map_err(|e| format!("reading {}: {e}", path.display()))?;
            if !floor::is_semantic_png(&bytes) {
                return Err(format!(
                    "{} is not a semantic floor-plan PNG",
                    path.display()
                ));
            }
            Ok((format!("{MIT_PREFIX}{stem}"), bytes))
        })
        .collect()
}

/// The building of an MIT floor name (`MIT-E52-1` → `E52`).
pub fn mit_building(name: &str) -> Option<&str> {
    name.strip_prefix(MIT_PREFIX)?
        .rsplit_once('-')
        .map(|(b, _)| b)
}

/// The embedded MIT floors' names, sorted.
pub fn mit_floor_names() -> Vec<&'static str> {
    floors()
        .iter()
        .filter(|f| f.name.starts_with(MIT_PREFIX))
        .map(|f| f.name.as_str())
        .collect()
}

/// The MIT floors a model may be trained on: all but [`MIT_VALIDATION_BUILDINGS`].
pub fn mit_training_floors() -> Vec<&'static str> {
    mit_floor_names()
        .into_iter()
        .filter(|n| !mit_building(n).is_some_and(|b| MIT_VALIDATION_BUILDINGS.contains(&b)))
        .collect()
}

/// The MIT floors of [`MIT_VALIDATION_BUILDINGS`].
pub fn mit_validation_floors() -> Vec<&'static str> {
    mit_floor_names()
        .into_iter()
        .filter(|n| mit_building(n).is_some_and(|b| MIT_VALIDATION_BUILDINGS.contains(&b)))
        .collect()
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

/// The embedded floors' names: the amrl floors, then the MIT floors, each sorted.
pub fn floor_names() -> Vec<&'static str> {
    floors().iter().map(|f| f.name.as_str()).collect()
}

/// The embedded amrl floors' names, sorted.
pub fn amrl_floor_names() -> Vec<&'static str> {
    floors()
        .iter()
        .filter(|f| matches!(f.source, FloorSource::Segments(_)))
        .map(|f| f.name.as_str())
        .collect()
}

/// The floors a generated seed draws from (the amrl floors but [`HELD_OUT`]).
pub fn training_floors() -> Vec<&'static str> {
    amrl_floor_names()
        .into_iter()
        .filter(|n| !HELD_OUT.contains(n))
        .collect()
}

enum FloorSource {
    Segments(Vec<[f32; 4]>),
    SemanticPng(&'static [u8]),
}

struct LoadedFloor {
    name: String,
    source: FloorSource,
    plan: OnceLock<Result<FloorPlan, WorldError>>,
}

fn floors() -> &'static [LoadedFloor] {
    static FLOORS: OnceLock<Vec<LoadedFloor>> = OnceLock::new();
    FLOORS.get_or_init(|| {
        // The packs are built into the binary and checked by the tests.
        let amrl = unpack(FLOORS_BIN)
            .unwrap_or_default()
            .into_iter()
            .map(|f| LoadedFloor {
                name: f.name,
                source: FloorSource::Segments(f.segments),
                plan: OnceLock::new(),
            });
        let mit = unpack_pngs(MIT_FLOORS_BIN)
            .unwrap_or_default()
            .into_iter()
            .map(|(name, png)| LoadedFloor {
                name,
                source: FloorSource::SemanticPng(png),
                plan: OnceLock::new(),
            });
        amrl.chain(mit).collect()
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
        .get_or_init(|| match &f.source {
            FloorSource::Segments(segments) => {
                let mut plan = floor::from_segments(segments, RESOLUTION_M, WALL_THICKNESS_M)?;
                semantics::label(&mut plan.grid);
                Ok(plan)
            }
            FloorSource::SemanticPng(png) => floor::from_semantic_png(png, RESOLUTION_M),
        })
        .as_ref()
        .map_err(Clone::clone)
}

/// Every fourth seed (on average) builds a procedural floor instead of a real one.
pub const PROCEDURAL_SHARE: f64 = 0.25;

/// The world of `seed`: a training floor or (a quarter of seeds) a procedural floor, picked by
/// the seed, cluttered, start and goal drawn.
pub fn generate(seed: u64) -> Result<World, WorldError> {
    match floor_of(seed) {
        // Procedural floors come labelled: nothing to derive.
        None => world_on(&super::procedural_floor::generate(seed), seed),
        Some(name) => world_on(floor_plan(name)?, seed),
    }
}

/// The embedded floor [`generate`] puts `seed` on, `None` for a procedural floor.
pub fn floor_of(seed: u64) -> Option<&'static str> {
    if ChaCha8Rng::seed_from_u64(seed ^ 0x5052_4f43_4544).random_bool(PROCEDURAL_SHARE) {
        return None;
    }
    pick(&training_floors(), seed)
}

/// The floor of `names` that [`generate_on`] puts `seed` on (`None` for no names).
pub fn pick<'a>(names: &[&'a str], seed: u64) -> Option<&'a str> {
    if names.is_empty() {
        return None;
    }
    Some(names[ChaCha8Rng::seed_from_u64(seed ^ 0x554e_4956).random_range(0..names.len())])
}

/// Replaces the class of every free cell of `world`, drawn on `plan`, with the one the derived
/// segmentation gives `plan` ([`semantics::label`], doors included in free space): the labels a
/// floor without them gets, on a floor that has them. Clutter, start and goal stay. An error
/// when `world` is not the size of `plan`.
pub fn with_derived_labels(world: &mut World, plan: &FloorPlan) -> Result<(), WorldError> {
    let size = |g: &Grid<Cell>| (g.width(), g.height());
    if size(&world.grid) != size(&plan.grid) {
        return Err(WorldError::Format(format!(
            "derived labels: the world is {:?} cells, its floor plan {:?}",
            size(&world.grid),
            size(&plan.grid)
        )));
    }
    let derived = semantics::relabelled(&plan.grid, Default::default());
    for (cell, &d) in world.grid.cells_mut().iter_mut().zip(derived.cells()) {
        if cell.is_free() && d.is_free() {
            *cell = d;
        }
    }
    Ok(())
}

/// The world of `seed` on one of the embedded floors `names`, picked by the seed.
pub fn generate_on(names: &[&str], seed: u64) -> Result<World, WorldError> {
    let name = pick(names, seed)
        .ok_or_else(|| WorldError::Format("no university floors to draw from".into()))?;
    world_on(floor_plan(name)?, seed)
}

/// Checks that `plan` has somewhere to draw a start and a goal: two cells a robot of radius
/// [`INFLATION_M`] can drive between. Seeds are drawn only on floors that pass.
pub fn check_floor(plan: &FloorPlan) -> Result<(), WorldError> {
    let grid = &plan.grid;
    let drivable = super::drivable(grid, INFLATION_M / plan.resolution);
    let open = super::largest_component(grid.width(), grid.height(), |i| !drivable.is_blocked(i));
    if open.len() < 2 {
        return Err(WorldError::Format(format!(
            "no two places on this floor are connected for a robot of radius {INFLATION_M} m \
             ({} free cells of {}): nowhere to draw a start and a goal",
            grid.cells().iter().filter(|c| c.is_free()).count(),
            grid.len()
        )));
    }
    Ok(())
}

/// A world on `plan` (labelled) for `seed`: clutter in rooms, then a start and a goal whose known
/// shortest path is at least [`FloorPlan::min_path_m`] (or the longest found, if the floor has
/// none that long).
pub fn world_on(plan: &FloorPlan, seed: u64) -> Result<World, WorldError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x464c_4f4f);
    let mut grid = plan.grid.clone();
    let resolution = plan.resolution;
    add_clutter(&mut grid, resolution, &mut rng);
    let (start, goal) = far_apart(
        &grid,
        INFLATION_M / resolution,
        (
            (plan.min_path_m / resolution) as f64,
            (plan.max_path_m / resolution) as f64,
        ),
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
/// drive through, the goal `min_cells` to `max_cells` away along the known shortest path where such a
/// pair turns up in 16 random starts, else the farthest pair found; `None` if nothing is drivable.
pub(super) fn far_apart(
    grid: &Grid<Cell>,
    radius_cells: f32,
    (min_cells, max_cells): (f64, f64),
    rng: &mut ChaCha8Rng,
) -> Option<(usize, usize)> {
    let (w, h) = (grid.width(), grid.height());
    let inflation = super::drivable(grid, radius_cells);
    let open = super::largest_component(w, h, |i| !inflation.is_blocked(i));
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
            .filter(|&i| (min_cells..=max_cells).contains(&to_cells(field[i])))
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

/// Furniture: small rectangles inside rooms, each at least a robot diameter (plus a cell) from
/// walls, doors and other furniture, so no passage is ever closed.
fn add_clutter(grid: &mut Grid<Cell>, resolution: f32, rng: &mut ChaCha8Rng) {
    let (w, h) = (grid.width(), grid.height());
    let room = Cell::Free(SemanticClass::Room);
    let room_cells: Vec<usize> = (0..w * h).filter(|&i| grid[i] == room).collect();
    let clearance = 2.0 * INFLATION_M / resolution + 1.5;
    // Labelled doors (MIT floors) are kept clear like walls: furniture never blocks one.
    let door = Cell::Free(SemanticClass::Door);
    let mut reserved = Inflation::of(w, h, clearance, |i| !grid[i].is_free() || grid[i] == door);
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
    fn derived_labels_change_only_the_classes_of_free_cells() {
        for seed in 0..6 {
            let names = ["MIT-9-2", "MIT-37-4", "GDC1"];
            let world = generate_on(&names, seed).unwrap();
            let plan = floor_plan(pick(&names, seed).unwrap()).unwrap();
            let mut relabelled = world.clone();
            with_derived_labels(&mut relabelled, plan).unwrap();
            let other = floor_plan("GHC2").unwrap();
            assert!(with_derived_labels(&mut world.clone(), other).is_err());
            assert_eq!(
                (relabelled.start, relabelled.goal),
                (world.start, world.goal)
            );
            let mut derived = plan
                .grid
                .map(|&c| if c.is_free() { Cell::HALLWAY } else { c });
            semantics::label(&mut derived);
            for i in 0..world.grid.len() {
                let (before, after) = (world.grid[i], relabelled.grid[i]);
                assert_eq!(before.is_free(), after.is_free(), "seed {seed} cell {i}");
                if before.is_free() {
                    assert_eq!(after, derived[i], "seed {seed} cell {i}");
                    assert!(
                        matches!(
                            after,
                            Cell::Free(SemanticClass::Hallway | SemanticClass::Room)
                        ),
                        "derived labels have no doors: {after:?}"
                    );
                } else {
                    assert_eq!(before, after);
                }
            }
        }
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
    fn embedded_mit_floors_are_the_shared_pngs_split_by_building() {
        let dir =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps/mit-floorplans");
        let shared = read_semantic_pngs(&dir)
            .expect("../shared/maps is needed by this test (see the README)");
        let embedded: Vec<(String, Vec<u8>)> = unpack_pngs(MIT_FLOORS_BIN)
            .unwrap()
            .into_iter()
            .map(|(n, b)| (n, b.to_vec()))
            .collect();
        assert_eq!(shared.len(), 49);
        assert!(
            embedded == shared,
            "src/env/mit_floors.bin is stale: run `lsp-gnn pack-floors`"
        );
        assert!(unpack_pngs(&MIT_FLOORS_BIN[..1000]).is_err());
        let (training, validation) = (mit_training_floors(), mit_validation_floors());
        assert_eq!((training.len(), validation.len()), (37, 12));
        let buildings = |names: &[&str]| -> std::collections::BTreeSet<String> {
            names
                .iter()
                .map(|n| mit_building(n).unwrap().to_string())
                .collect()
        };
        assert!(buildings(&training).is_disjoint(&buildings(&validation)));
        assert_eq!(buildings(&validation).len(), MIT_VALIDATION_BUILDINGS.len());
        assert_eq!(mit_building("MIT-E52-1"), Some("E52"));
        assert_eq!(mit_building("GDC1"), None);
        // Every MIT floor draws a world 20 to 45 m from start to goal, or its longest path.
        for name in mit_floor_names() {
            let world = world_on(floor_plan(name).unwrap(), 7).unwrap();
            let metres = world.validate(INFLATION_M).unwrap() * RESOLUTION_M as f64;
            assert!(
                metres <= floor::SEMANTIC_MAX_PATH_M as f64 + 0.5,
                "{name}: {metres} m"
            );
        }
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
        assert!(x.grid.cells().contains(&Cell::Free(SemanticClass::Room)));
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
            let s = semantics::segment(&plan.grid);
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
            let s = semantics::segment(&plan.grid);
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
