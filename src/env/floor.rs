//! Floor plans from files: amrl vector maps (wall segments in metres), ROS map_server maps (PGM +
//! YAML) and PNG images, rasterised or resampled to a chosen resolution. The outside of the
//! building becomes [`Cell::Unknown`]; every other non-wall cell is free (hallway until
//! [`super::semantics`] labels it).

use super::{Cell, SemanticClass, WorldError, MAX_CELLS};
use crate::grid::inflate::{disc_offsets, Inflation};
use crate::grid::Grid;
use serde::Deserialize;

/// Largest floor-plan file accepted, bytes.
pub const MAX_FILE_BYTES: usize = 64 << 20;
/// Gaps narrower than this do not let the outside flood into the building, metres (wider than
/// doors, so that floors whose outer walls have openings still keep their inside).
pub const DOOR_WIDTH_M: f32 = 2.0;
/// Metres per pixel assumed for a PNG floor plan unless told.
pub const DEFAULT_PNG_PIXEL_M: f32 = 0.05;
/// Default [`FloorPlan::min_path_m`], metres.
pub const MIN_PATH_M: f32 = 40.0;
/// Empty margin kept around a vector map, metres.
const MARGIN_M: f32 = 3.0;

/// An imported floor: walls, free space and the outside, at `resolution` metres per cell.
#[derive(Clone, Debug, PartialEq)]
pub struct FloorPlan {
    /// Wall, free (hallway) and unknown (outside) cells.
    pub grid: Grid<Cell>,
    /// Metres per cell.
    pub resolution: f32,
    /// A drawn start and goal are at least this far apart along the known shortest path, metres.
    pub min_path_m: f32,
    /// ... and at most this far, where such a pair turns up, metres.
    pub max_path_m: f32,
}

fn format_error(message: impl Into<String>) -> WorldError {
    WorldError::Format(message.into())
}

fn check_resolution(resolution: f32) -> Result<(), WorldError> {
    if resolution.is_finite() && resolution > 0.0 {
        Ok(())
    } else {
        Err(WorldError::BadResolution(resolution))
    }
}

fn check_size(width: usize, height: usize) -> Result<(), WorldError> {
    if width == 0 || height == 0 || width.saturating_mul(height) > MAX_CELLS {
        return Err(WorldError::BadSize {
            width,
            height,
            max: MAX_CELLS,
        });
    }
    Ok(())
}

fn check_bytes(what: &str, len: usize) -> Result<(), WorldError> {
    if len > MAX_FILE_BYTES {
        return Err(format_error(format!(
            "{what} is {len} bytes, more than the {MAX_FILE_BYTES}-byte limit"
        )));
    }
    Ok(())
}

#[derive(Deserialize)]
struct Point {
    x: f64,
    y: f64,
}

#[derive(Deserialize)]
struct Segment {
    p0: Point,
    p1: Point,
}

/// The wall segments `[x0, y0, x1, y1]` (metres) of an amrl vector map: a JSON array of
/// `{"p0": {"x", "y"}, "p1": {"x", "y"}}`.
pub fn segments_of(json: &str) -> Result<Vec<[f32; 4]>, WorldError> {
    check_bytes("the vector map", json.len())?;
    let segments: Vec<Segment> =
        serde_json::from_str(json).map_err(|e| format_error(format!("vector map: {e}")))?;
    let finite =
        |p: &Point| p.x.is_finite() && p.y.is_finite() && p.x.abs() < 1e6 && p.y.abs() < 1e6;
    if let Some(k) = segments
        .iter()
        .position(|s| !finite(&s.p0) || !finite(&s.p1))
    {
        return Err(format_error(format!(
            "vector map: segment {k} has a coordinate that is not a finite number below 1e6 m"
        )));
    }
    Ok(segments
        .iter()
        .map(|s| [s.p0.x as f32, s.p0.y as f32, s.p1.x as f32, s.p1.y as f32])
        .collect())
}

/// Rasterises an amrl vector map (see [`segments_of`]; y up) at `resolution` m per cell. Walls
/// are `wall_thickness_m` thick (at least 1.5 cells, so a wall never has a diagonal gap); the
/// outside is flooded from the border.
pub fn from_vector_map(
    json: &str,
    resolution: f32,
    wall_thickness_m: f32,
) -> Result<FloorPlan, WorldError> {
    check_resolution(resolution)?;
    from_segments(&segments_of(json)?, resolution, wall_thickness_m)
}

/// Rasterises wall segments `[x0, y0, x1, y1]` (metres, y up); see [`from_vector_map`].
pub fn from_segments(
    segments: &[[f32; 4]],
    resolution: f32,
    wall_thickness_m: f32,
) -> Result<FloorPlan, WorldError> {
    check_resolution(resolution)?;
    if segments.is_empty() {
        return Err(format_error("vector map: no wall segments"));
    }
    let xs = || segments.iter().flat_map(|s| [s[0] as f64, s[2] as f64]);
    let ys = || segments.iter().flat_map(|s| [s[1] as f64, s[3] as f64]);
    let margin = MARGIN_M as f64;
    let (min_x, max_x) = (
        xs().fold(f64::INFINITY, f64::min) - margin,
        xs().fold(f64::NEG_INFINITY, f64::max) + margin,
    );
    let (min_y, max_y) = (
        ys().fold(f64::INFINITY, f64::min) - margin,
        ys().fold(f64::NEG_INFINITY, f64::max) + margin,
    );
    let res = resolution as f64;
    let (width, height) = (
        ((max_x - min_x) / res).ceil(),
        ((max_y - min_y) / res).ceil(),
    );
    if !(width.is_finite() && height.is_finite()) || width * height > MAX_CELLS as f64 {
        return Err(WorldError::BadSize {
            width: width.min(1e12) as usize,
            height: height.min(1e12) as usize,
            max: MAX_CELLS,
        });
    }
    let (width, height) = (width as usize, height as usize);
    check_size(width, height)?;
    let mut grid = Grid::new(width, height, Cell::HALLWAY);
    // Cell coordinates: x right, y down (row 0 at the top of the floor).
    let to_cell = |x: f32, y: f32| ((x as f64 - min_x) / res, (max_y - y as f64) / res);
    let half = (0.5 * wall_thickness_m as f64 / res).max(0.75);
    for s in segments {
        let (a, b) = (to_cell(s[0], s[1]), to_cell(s[2], s[3]));
        let (x0, x1) = (
            (a.0.min(b.0) - half).floor().max(0.0) as usize,
            ((a.0.max(b.0) + half).ceil() as usize).min(width - 1),
        );
        let (y0, y1) = (
            (a.1.min(b.1) - half).floor().max(0.0) as usize,
            ((a.1.max(b.1) + half).ceil() as usize).min(height - 1),
        );
        for y in y0..=y1 {
            for x in x0..=x1 {
                if distance_to_segment((x as f64 + 0.5, y as f64 + 0.5), a, b) <= half {
                    grid.cells_mut()[y * width + x] = Cell::Wall;
                }
            }
        }
    }
    mark_outside(&mut grid, DOOR_WIDTH_M / resolution);
    Ok(FloorPlan {
        grid,
        resolution,
        min_path_m: MIN_PATH_M,
        max_path_m: f32::INFINITY,
    })
}

fn distance_to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a.0 + t * dx - p.0, a.1 + t * dy - p.1);
    (cx * cx + cy * cy).sqrt()
}

/// Marks as [`Cell::Unknown`] the free cells outside the building: those a disc of diameter
/// `door_cells` can reach from the border without touching a wall. Gaps narrower than a door
/// therefore keep the flood out, while the outside is found right up to the outer walls.
pub fn mark_outside(grid: &mut Grid<Cell>, door_cells: f32) {
    let (w, h) = (grid.width(), grid.height());
    let radius = 0.5 * door_cells;
    let near_wall = Inflation::of(w, h, radius, |i| grid[i] == Cell::Wall);
    // Centres the disc can take, flooded from the border (4-connected).
    let mut core = vec![false; w * h];
    let mut stack: Vec<usize> = (0..w * h)
        .filter(|&i| {
            let (x, y) = (i % w, i / w);
            (x == 0 || y == 0 || x == w - 1 || y == h - 1)
                && !near_wall.is_blocked(i)
                && grid[i] != Cell::Wall
        })
        .collect();
    for &i in &stack {
        core[i] = true;
    }
    while let Some(i) = stack.pop() {
        let (x, y) = (i % w, i / w);
        let neighbours = [
            (x > 0).then(|| i - 1),
            (x + 1 < w).then(|| i + 1),
            (y > 0).then(|| i - w),
            (y + 1 < h).then(|| i + w),
        ];
        for j in neighbours.into_iter().flatten() {
            if !core[j] && !near_wall.is_blocked(j) && grid[j] != Cell::Wall {
                core[j] = true;
                stack.push(j);
            }
        }
    }
    // Everything the disc covers from those centres (the area between the outer walls and the
    // centres, and cells next to the border) is outside too.
    let offsets = disc_offsets(radius);
    let mut outside = core.clone();
    for i in (0..w * h).filter(|&i| core[i]) {
        let (x, y) = ((i % w) as i64, (i / w) as i64);
        for &(dx, dy) in &offsets {
            if let Some(j) = grid.index(x + dx, y + dy) {
                outside[j] = true;
            }
        }
    }
    for (cell, &out) in grid.cells_mut().iter_mut().zip(&outside) {
        if out && *cell != Cell::Wall {
            *cell = Cell::Unknown;
        }
    }
    // Free cells the disc cannot reach but only the border can (narrow strips along the edge).
    for i in 0..w * h {
        let (x, y) = (i % w, i / w);
        if (x == 0 || y == 0 || x == w - 1 || y == h - 1) && grid[i].is_free() {
            flood(grid, i, Cell::Unknown);
        }
    }
}

/// Sets the 4-connected free region containing `start` to `to`.
fn flood(grid: &mut Grid<Cell>, start: usize, to: Cell) {
    let (w, h) = (grid.width(), grid.height());
    let mut stack = vec![start];
    while let Some(i) = stack.pop() {
        if !grid[i].is_free() {
            continue;
        }
        grid.cells_mut()[i] = to;
        let (x, y) = (i % w, i / w);
        if x > 0 {
            stack.push(i - 1);
        }
        if x + 1 < w {
            stack.push(i + 1);
        }
        if y > 0 {
            stack.push(i - w);
        }
        if y + 1 < h {
            stack.push(i + w);
        }
    }
}

/// The pixels of an occupancy image: per pixel wall, free or unknown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pixel {
    Wall,
    Free,
    Unknown,
}

/// Resamples a `width × height` image of `pixel_m`-metre pixels (row 0 at the top) to cells of
/// `resolution` m: a cell is wall if any of its pixels is, else free if at least half its pixels
/// are free, else unknown. The outside is then flooded from the border.
fn resample(
    pixels: &[Pixel],
    width: usize,
    height: usize,
    pixel_m: f32,
    resolution: f32,
) -> Result<FloorPlan, WorldError> {
    check_resolution(pixel_m)?;
    check_resolution(resolution)?;
    let scale = resolution as f64 / pixel_m as f64;
    let (cw, ch) = (
        ((width as f64) / scale).ceil() as usize,
        ((height as f64) / scale).ceil() as usize,
    );
    check_size(cw, ch)?;
    let mut grid = Grid::new(cw, ch, Cell::Unknown);
    for cy in 0..ch {
        let (py0, py1) = (
            ((cy as f64 * scale) as usize).min(height - 1),
            (((cy + 1) as f64 * scale).ceil() as usize).clamp(1, height),
        );
        for cx in 0..cw {
            let (px0, px1) = (
                ((cx as f64 * scale) as usize).min(width - 1),
                (((cx + 1) as f64 * scale).ceil() as usize).clamp(1, width),
            );
            let (mut free, mut total, mut wall) = (0usize, 0usize, false);
            for py in py0..py1.max(py0 + 1) {
                for px in px0..px1.max(px0 + 1) {
                    match pixels[py * width + px] {
                        Pixel::Wall => wall = true,
                        Pixel::Free => free += 1,
                        Pixel::Unknown => {}
                    }
                    total += 1;
                }
            }
            grid.cells_mut()[cy * cw + cx] = if wall {
                Cell::Wall
            } else if 2 * free >= total {
                Cell::HALLWAY
            } else {
                Cell::Unknown
            };
        }
    }
    mark_outside(&mut grid, DOOR_WIDTH_M / resolution);
    Ok(FloorPlan {
        grid,
        resolution,
        min_path_m: MIN_PATH_M,
        max_path_m: f32::INFINITY,
    })
}

/// The settings of a ROS map_server YAML file that the import uses.
#[derive(Clone, Debug, PartialEq)]
pub struct RosMapInfo {
    /// The image file named by `image`.
    pub image: String,
    /// Metres per pixel.
    pub resolution: f32,
    /// `negate`: 1 inverts the grey levels.
    pub negate: bool,
    /// Occupancy above this probability is a wall.
    pub occupied_thresh: f32,
    /// Occupancy below this probability is free.
    pub free_thresh: f32,
    /// `mode`: how grey levels between the thresholds, or raw values, are read.
    pub mode: RosMode,
}

/// map_server's `mode`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RosMode {
    /// Between the thresholds is unknown (the default).
    Trinary,
    /// Between the thresholds is a graded occupancy: a wall from the middle of the two up.
    Scale,
    /// The grey level is the occupancy in percent (0–100); larger values are unknown.
    Raw,
}

/// Parses a map_server YAML file (flat `key: value` lines; `origin` is read past).
pub fn parse_ros_yaml(text: &str) -> Result<RosMapInfo, WorldError> {
    check_bytes("the YAML file", text.len())?;
    let mut get = std::collections::BTreeMap::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let (key, value) = line.split_once(':').ok_or_else(|| {
            format_error(format!(
                "YAML line {}: expected `key: value`, got {line:?}",
                n + 1
            ))
        })?;
        get.insert(
            key.trim().to_string(),
            value
                .trim()
                .trim_matches(|c| c == '"' || c == '\'')
                .to_string(),
        );
    }
    let number = |key: &str| -> Result<f32, WorldError> {
        let text = get
            .get(key)
            .ok_or_else(|| format_error(format!("YAML: `{key}` is missing")))?;
        text.parse::<f32>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format_error(format!("YAML: `{key}: {text}` is not a number")))
    };
    let info = RosMapInfo {
        image: get
            .get("image")
            .cloned()
            .ok_or_else(|| format_error("YAML: `image` is missing"))?,
        resolution: number("resolution")?,
        negate: get.get("negate").is_some_and(|v| v == "1" || v == "true"),
        occupied_thresh: number("occupied_thresh")?,
        free_thresh: number("free_thresh")?,
        mode: match get.get("mode").map(String::as_str) {
            None | Some("trinary") => RosMode::Trinary,
            Some("scale") => RosMode::Scale,
            Some("raw") => RosMode::Raw,
            Some(other) => {
                return Err(format_error(format!(
                    "YAML: `mode: {other}` is not trinary, scale or raw"
                )))
            }
        },
    };
    check_resolution(info.resolution)?;
    if !(0.0..=1.0).contains(&info.free_thresh)
        || !(0.0..=1.0).contains(&info.occupied_thresh)
        || info.free_thresh > info.occupied_thresh
    {
        return Err(format_error(format!(
            "YAML: thresholds free {} and occupied {} must satisfy 0 <= free <= occupied <= 1",
            info.free_thresh, info.occupied_thresh
        )));
    }
    Ok(info)
}

/// A PGM image (P2 text or P5 binary, max value up to 65535): width, height, grey levels in
/// [0, 1] (0 black).
pub fn parse_pgm(bytes: &[u8]) -> Result<(usize, usize, Vec<f32>), WorldError> {
    check_bytes("the PGM file", bytes.len())?;
    let magic = bytes
        .get(..2)
        .ok_or_else(|| format_error("PGM: the file is empty"))?;
    let binary = match magic {
        b"P5" => true,
        b"P2" => false,
        _ => {
            return Err(format_error(format!(
                "PGM: magic {:?} is not P2 or P5",
                String::from_utf8_lossy(magic)
            )))
        }
    };
    // Header: three numbers after the magic, with comments; one whitespace byte before P5 data.
    let mut pos = 2;
    let mut header = [0usize; 3];
    for (k, value) in header.iter_mut().enumerate() {
        loop {
            match bytes.get(pos) {
                Some(b'#') => {
                    while bytes.get(pos).is_some_and(|&b| b != b'\n') {
                        pos += 1;
                    }
                }
                Some(b) if b.is_ascii_whitespace() => pos += 1,
                _ => break,
            }
        }
        let start = pos;
        while bytes.get(pos).is_some_and(u8::is_ascii_digit) {
            pos += 1;
        }
        let name = ["width", "height", "max value"][k];
        *value = std::str::from_utf8(&bytes[start..pos])
            .ok()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| {
                format_error(format!(
                    "PGM: the header's {name} is missing or not a number"
                ))
            })?;
    }
    let [width, height, max] = header;
    if max == 0 || max > 65535 {
        return Err(format_error(format!(
            "PGM: max value {max} is not between 1 and 65535"
        )));
    }
    if width == 0 || height == 0 || width.saturating_mul(height) > 64 * MAX_CELLS {
        return Err(format_error(format!(
            "PGM: {width}×{height} pixels is not a usable size"
        )));
    }
    let n = width * height;
    let levels: Vec<f32> = if binary {
        let data = &bytes[(pos + 1).min(bytes.len())..];
        let size = if max < 256 { 1 } else { 2 };
        if data.len() < n * size {
            return Err(format_error(format!(
                "PGM: truncated, {} bytes of pixel data for {width}×{height} pixels (needs {})",
                data.len(),
                n * size
            )));
        }
        (0..n)
            .map(|i| if size == 1 { data[i] as f32 } else { u16::from_be_bytes([data[2 * i], data[2 * i + 1]]) as f32 } / max as f32)
            .collect()
    } else {
        let text = std::str::from_utf8(&bytes[pos..])
            .map_err(|_| format_error("PGM: P2 pixel data is not text"))?;
        let values: Vec<f32> = text
            .split_ascii_whitespace()
            .take(n)
            .map(|t| {
                t.parse::<f32>()
                    .map(|v| v / max as f32)
                    .map_err(|_| format_error(format!("PGM: pixel value {t:?} is not a number")))
            })
            .collect::<Result<_, _>>()?;
        if values.len() < n {
            return Err(format_error(format!(
                "PGM: truncated, {} pixel values for {width}×{height} pixels",
                values.len()
            )));
        }
        values
    };
    Ok((width, height, levels))
}

/// Imports a ROS map_server map (PGM bytes and its YAML text) at `resolution` m per cell, reading
/// grey levels as map_server does: occupancy `(1 - grey)` (or `grey` with `negate`) above
/// `occupied_thresh` is wall, below `free_thresh` free, between them unknown (`mode: trinary`,
/// the default) or, with `mode: scale`, wall from halfway between the thresholds up; with
/// `mode: raw` the 8-bit value is the occupancy in percent and values above 100 are unknown.
/// The map is then cleaned of SLAM artefacts ([`clean_occupancy`]).
pub fn from_ros(pgm: &[u8], yaml: &str, resolution: f32) -> Result<FloorPlan, WorldError> {
    let info = parse_ros_yaml(yaml)?;
    let (width, height, levels) = parse_pgm(pgm)?;
    let pixels: Vec<Pixel> = levels
        .iter()
        .map(|&g| match ros_cell(&info, g) {
            Cell::Wall => Pixel::Wall,
            Cell::Unknown => Pixel::Unknown,
            Cell::Free(_) => Pixel::Free,
        })
        .collect();
    let mut plan = resample(&pixels, width, height, info.resolution, resolution)?;
    clean_occupancy(&mut plan.grid, resolution);
    Ok(plan)
}

/// What map_server makes of grey level `grey` (0 black … 1 white) under `info` (see
/// [`from_ros`]): a wall, free (hallway) or unknown.
pub fn ros_cell(info: &RosMapInfo, grey: f32) -> Cell {
    let (free, occupied) = (info.free_thresh, info.occupied_thresh);
    let occupancy = match info.mode {
        RosMode::Raw => {
            let percent = (grey * 255.0).round();
            if percent > 100.0 {
                return Cell::Unknown;
            }
            percent / 100.0
        }
        _ if info.negate => grey,
        _ => 1.0 - grey,
    };
    if occupancy > occupied {
        Cell::Wall
    } else if occupancy < free {
        Cell::HALLWAY
    } else if info.mode == RosMode::Scale && occupancy >= 0.5 * (free + occupied) {
        Cell::Wall
    } else if info.mode == RosMode::Scale {
        Cell::HALLWAY
    } else {
        Cell::Unknown
    }
}

/// Unknown pockets inside the building up to this area become free, m².
pub const SPECK_M2: f32 = 0.5;

/// Cleans an occupancy map of SLAM artefacts, for a robot of the university radius:
/// - unknown pockets of at most [`SPECK_M2`] that touch free space and not the outside (cells
///   the scan missed) become free;
/// - free cells the robot's body cannot touch from any place it can stand (not within its radius,
///   or a room corner's radius·√2, of one) become unknown, i.e. outside: laser streaks running
///   out through glass, specks, slivers. The robot then sees them as the building's edge instead
///   of chasing frontiers it can never reach. (Start and goal are drawn in the largest drivable
///   part only, [`super::university::world_on`].)
pub fn clean_occupancy(grid: &mut Grid<Cell>, resolution: f32) {
    let (w, h) = (grid.width(), grid.height());
    let speck_cells = (SPECK_M2 / (resolution * resolution)).max(1.0) as usize;
    let mut seen = vec![false; w * h];
    for seed in 0..w * h {
        if seen[seed] || grid[seed] != Cell::Unknown {
            continue;
        }
        let pocket = component(grid, seed, &mut seen, |c| c == Cell::Unknown);
        let on_border = pocket.iter().any(|&i| {
            let (x, y) = (i % w, i / w);
            x == 0 || y == 0 || x == w - 1 || y == h - 1
        });
        if on_border || pocket.len() > speck_cells {
            continue;
        }
        let touches_free = pocket
            .iter()
            .any(|&i| neighbours4(i, w, h).any(|j| grid[j].is_free()));
        if touches_free {
            for i in pocket {
                grid[i] = Cell::HALLWAY;
            }
        }
    }
    let radius = super::university::INFLATION_M / resolution;
    let drivable = super::drivable(grid, radius);
    // What the robot's body can touch from a place it can stand, corners of rooms included (a
    // corner cell is radius·√2 from the nearest centre).
    let mut reach = Inflation::of(w, h, radius * std::f32::consts::SQRT_2 + 1.0, |_| false);
    for i in (0..w * h).filter(|&i| !drivable.is_blocked(i)) {
        reach.add_obstacle(i);
    }
    for i in 0..w * h {
        if grid[i].is_free() && !reach.is_blocked(i) {
            grid[i] = Cell::Unknown;
        }
    }
}

fn neighbours4(i: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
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

/// The 4-connected cells around `seed` where `keep` holds, marking them `seen`.
fn component(
    grid: &Grid<Cell>,
    seed: usize,
    seen: &mut [bool],
    keep: impl Fn(Cell) -> bool,
) -> Vec<usize> {
    let (w, h) = (grid.width(), grid.height());
    seen[seed] = true;
    let (mut cells, mut stack) = (Vec::new(), vec![seed]);
    while let Some(i) = stack.pop() {
        cells.push(i);
        for j in neighbours4(i, w, h) {
            if !seen[j] && keep(grid[j]) {
                seen[j] = true;
                stack.push(j);
            }
        }
    }
    cells
}

/// Imports a PNG floor plan whose pixels are `pixel_m` metres: dark pixels (luminance below
/// half) are walls, light ones free, transparent ones unknown; resampled to `resolution`.
pub fn from_png(bytes: &[u8], pixel_m: f32, resolution: f32) -> Result<FloorPlan, WorldError> {
    check_bytes("the PNG file", bytes.len())?;
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder
        .read_info()
        .map_err(|e| format_error(format!("PNG: {e}")))?;
    let (width, height) = (reader.info().width as usize, reader.info().height as usize);
    if width.saturating_mul(height) > 64 * MAX_CELLS {
        return Err(format_error(format!(
            "PNG: {width}×{height} pixels is more than the limit of {} pixels",
            64 * MAX_CELLS
        )));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| format_error("PNG: the image is too large"))?;
    let mut buffer = vec![0u8; size];
    let frame = reader
        .next_frame(&mut buffer)
        .map_err(|e| format_error(format!("PNG: {e}")))?;
    let channels = frame.color_type.samples();
    let data = &buffer[..frame.buffer_size()];
    let pixels: Vec<Pixel> = data
        .chunks_exact(channels)
        .take(width * height)
        .map(|p| {
            let (luma, alpha) = match channels {
                1 => (p[0] as f32, 255),
                2 => (p[0] as f32, p[1]),
                3 => (
                    0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32,
                    255,
                ),
                _ => (
                    0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32,
                    p[3],
                ),
            };
            if alpha < 128 {
                Pixel::Unknown
            } else if luma < 128.0 {
                Pixel::Wall
            } else {
                Pixel::Free
            }
        })
        .collect();
    if pixels.len() < width * height {
        return Err(format_error("PNG: fewer pixels than its header says"));
    }
    resample(&pixels, width, height, pixel_m, resolution)
}

/// The palette of semantic floor-plan PNGs (the MIT floors of the paper), by class value: wall or
/// outside, clutter, door, hallway, room.
pub const SEMANTIC_PALETTE: [[u8; 3]; 5] = [
    [0, 0, 0],
    [90, 90, 90],
    [220, 40, 40],
    [130, 200, 250],
    [250, 235, 180],
];
/// Metres per pixel of semantic floor-plan PNGs.
pub const SEMANTIC_PIXEL_M: f32 = 0.1;
/// The known start→goal shortest path of a semantic floor is at least this long, metres (the
/// paper's Known planner averages 31.77 m on its MIT floors; 40 m, the other floors' minimum, is
/// more than the longest path on several of them, and without an upper bound the draw averages
/// about 38 m even from 15 m up).
pub const SEMANTIC_MIN_PATH_M: f32 = 20.0;
/// ... and at most this far (where such a pair turns up), metres.
pub const SEMANTIC_MAX_PATH_M: f32 = 45.0;

/// Whether `bytes` is a semantic floor-plan PNG: an indexed-colour PNG whose palette starts with
/// [`SEMANTIC_PALETTE`]. (Its pixel values are checked by [`from_semantic_png`].)
pub fn is_semantic_png(bytes: &[u8]) -> bool {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let Ok(reader) = decoder.read_info() else {
        return false;
    };
    let info = reader.info();
    info.color_type == png::ColorType::Indexed
        && info.palette.as_ref().is_some_and(|p| {
            p.len() >= 15
                && p.chunks_exact(3)
                    .zip(&SEMANTIC_PALETTE)
                    .all(|(a, b)| a == b)
        })
}

/// The class values of a semantic floor-plan PNG, row-major, with its width and height.
fn semantic_pixels(bytes: &[u8]) -> Result<(usize, usize, Vec<u8>), WorldError> {
    check_bytes("the PNG file", bytes.len())?;
    if !is_semantic_png(bytes) {
        return Err(format_error(
            "semantic PNG: not an indexed-colour PNG with the floor-plan palette",
        ));
    }
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::IDENTITY);
    let mut reader = decoder
        .read_info()
        .map_err(|e| format_error(format!("PNG: {e}")))?;
    let (width, height) = (reader.info().width as usize, reader.info().height as usize);
    let depth = reader.info().bit_depth as usize;
    if width.saturating_mul(height) > 64 * MAX_CELLS {
        return Err(format_error(format!(
            "PNG: {width}×{height} pixels is more than the limit of {} pixels",
            64 * MAX_CELLS
        )));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| format_error("PNG: the image is too large"))?;
    let mut buffer = vec![0u8; size];
    let frame = reader
        .next_frame(&mut buffer)
        .map_err(|e| format_error(format!("PNG: {e}")))?;
    let stride = frame.line_size;
    let mut values = Vec::with_capacity(width * height);
    for y in 0..height {
        let row = &buffer[y * stride..(y + 1) * stride];
        for x in 0..width {
            let bit = x * depth;
            let value = (row[bit / 8] >> (8 - depth - bit % 8)) & ((1u16 << depth) - 1) as u8;
            if value as usize >= SEMANTIC_PALETTE.len() {
                return Err(format_error(format!(
                    "semantic PNG: pixel ({x}, {y}) has value {value}, not a class \
                     (0 wall, 1 clutter, 2 door, 3 hallway, 4 room)"
                )));
            }
            values.push(value);
        }
    }
    Ok((width, height, values))
}

/// Imports a semantic floor-plan PNG (the MIT floors' format: [`SEMANTIC_PALETTE`], pixel value
/// = class, [`SEMANTIC_PIXEL_M`] per pixel) at `resolution` m per cell, keeping its classes:
/// wall and clutter become walls, door, hallway and room free cells of those classes. Each pixel
/// falls in the cell under its centre; a cell is a wall if any of its pixels is, else it takes
/// the class most of its pixels have (doors win ties, then hallways). Walls are then made
/// 4-connected ([`seal_diagonal_gaps`]), so a one-pixel diagonal wall stays a wall for every
/// stage. The outside is part of the walls, as the format gives it.
pub fn from_semantic_png(bytes: &[u8], resolution: f32) -> Result<FloorPlan, WorldError> {
    check_resolution(resolution)?;
    let (width, height, values) = semantic_pixels(bytes)?;
    let scale = resolution as f64 / SEMANTIC_PIXEL_M as f64;
    // A centre exactly on a cell boundary (every third pixel at 0.1 → 0.15 m) goes to the later
    // cell, whatever rounding the ratio of the two sizes carries.
    let cell_of = |p: usize| ((p as f64 + 0.5) / scale + 1e-6) as usize;
    let (cw, ch) = (cell_of(width - 1) + 1, cell_of(height - 1) + 1);
    check_size(cw, ch)?;
    // Per cell: pixel counts of wall, door, hallway, room.
    let mut counts = vec![[0u32; 4]; cw * ch];
    for y in 0..height {
        let row = cell_of(y) * cw;
        for x in 0..width {
            let slot = match values[y * width + x] {
                0 | 1 => 0,
                2 => 1,
                3 => 2,
                _ => 3,
            };
            counts[row + cell_of(x)][slot] += 1;
        }
    }
    let cells = counts
        .iter()
        .map(|&[wall, door, hallway, room]| {
            if wall > 0 || door + hallway + room == 0 {
                Cell::Wall
            } else if door >= hallway && door >= room {
                Cell::Free(SemanticClass::Door)
            } else if hallway >= room {
                Cell::HALLWAY
            } else {
                Cell::Free(SemanticClass::Room)
            }
        })
        .collect();
    let mut grid = Grid::from_cells(cw, ch, cells).expect("one cell per count");
    seal_diagonal_gaps(&mut grid);
    Ok(FloorPlan {
        grid,
        resolution,
        min_path_m: SEMANTIC_MIN_PATH_M,
        max_path_m: SEMANTIC_MAX_PATH_M,
    })
}

/// A PNG floor plan with its hallway / room labels: a semantic floor plan
/// ([`is_semantic_png`]) keeps its own classes and pixel size, any other PNG is read by
/// [`from_png`] at `pixel_m` and labelled by [`super::semantics::label`].
pub fn labelled_png(bytes: &[u8], pixel_m: f32, resolution: f32) -> Result<FloorPlan, WorldError> {
    if is_semantic_png(bytes) {
        return from_semantic_png(bytes, resolution);
    }
    let mut plan = from_png(bytes, pixel_m, resolution)?;
    super::semantics::label(&mut plan.grid);
    Ok(plan)
}

/// Closes every diagonal gap between walls: where two walls touch only at a corner and both cells
/// beside the corner are not walls, the lower of those two becomes a wall. Afterwards the
/// walls of each wall piece are 4-connected, so no 8-connected free path, skeleton or beam
/// passes between them.
pub fn seal_diagonal_gaps(grid: &mut Grid<Cell>) {
    let (w, h) = (grid.width(), grid.height());
    for y in 0..h.saturating_sub(1) {
        for x in 0..w.saturating_sub(1) {
            let i = y * w + x;
            let wall = |j: usize, g: &Grid<Cell>| g[j] == Cell::Wall;
            let (a, b, c, d) = (i, i + 1, i + w, i + w + 1);
            // The lower cell beside the corner: it lies only in this window and in ones not
            // visited yet, where the wall it adds can open no gap, so one pass closes them all.
            if wall(a, grid) && wall(d, grid) && !wall(b, grid) && !wall(c, grid) {
                grid[c] = Cell::Wall;
            } else if wall(b, grid) && wall(c, grid) && !wall(a, grid) && !wall(d, grid) {
                grid[d] = Cell::Wall;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(plan: &FloorPlan, cell: Cell) -> usize {
        plan.grid.cells().iter().filter(|&&c| c == cell).count()
    }

    /// A 10 m × 6 m box with a 1 m door in the left wall, as wall segments.
    fn box_with_door(door_m: f64) -> String {
        let gap0 = 3.0 - door_m / 2.0;
        let gap1 = 3.0 + door_m / 2.0;
        format!(
            r#"[{{"p0":{{"x":0,"y":0}},"p1":{{"x":10,"y":0}}}},{{"p0":{{"x":10,"y":0}},"p1":{{"x":10,"y":6}}}},
                {{"p0":{{"x":10,"y":6}},"p1":{{"x":0,"y":6}}}},{{"p0":{{"x":0,"y":6}},"p1":{{"x":0,"y":{gap1}}}}},
                {{"p0":{{"x":0,"y":{gap0}}},"p1":{{"x":0,"y":0}}}}]"#
        )
    }

    #[test]
    fn a_box_with_a_door_keeps_its_inside_free_and_its_outside_unknown() {
        let plan = from_vector_map(&box_with_door(0.9), 0.1, 0.1).unwrap();
        // 10 m × 6 m + a 3 m margin all round, at 0.1 m.
        assert_eq!((plan.grid.width(), plan.grid.height()), (160, 120));
        // Inside is about 9.8 × 5.8 m (walls 1.5 cells thick): ~5,700 free cells, all of them.
        let free = count(&plan, Cell::HALLWAY);
        assert!((5_300..=5_900).contains(&free), "{free} free cells");
        // The centre is free, the margin outside unknown.
        assert_eq!(plan.grid[60 * 160 + 80], Cell::HALLWAY);
        assert_eq!(plan.grid[2 * 120 + 2], Cell::Unknown);
    }

    #[test]
    fn a_gap_wider_than_a_door_lets_the_outside_in() {
        let plan = from_vector_map(&box_with_door(3.0), 0.1, 0.1).unwrap();
        assert!(
            count(&plan, Cell::HALLWAY) < 500,
            "the flood should have entered the 3 m gap"
        );
    }

    #[test]
    fn vector_map_errors_name_the_problem() {
        let err = |json: &str| from_vector_map(json, 0.1, 0.1).unwrap_err().to_string();
        assert!(err("[").contains("vector map:"));
        assert!(err("[]").contains("no wall segments"));
        assert!(err(r#"[{"p0":{"x":0,"y":0}}]"#).contains("p1"));
        assert!(err(r#"[{"p0":{"x":0,"y":0},"p1":{"x":1e9,"y":0}}]"#).contains("finite number"));
        assert!(from_vector_map(&box_with_door(1.0), 0.0, 0.1)
            .unwrap_err()
            .to_string()
            .contains("resolution"));
        // 10 km of wall at 1 mm cells is far too many cells.
        assert!(err(r#"[{"p0":{"x":0,"y":0},"p1":{"x":10000,"y":10000}}]"#).contains("not allowed"));
    }

    fn pgm(width: usize, height: usize, pixels: &[u8]) -> Vec<u8> {
        let mut bytes = format!("P5\n# a comment\n{width} {height}\n255\n").into_bytes();
        bytes.extend_from_slice(pixels);
        bytes
    }

    const YAML: &str = "image: map.pgm\nresolution: 0.05\norigin: [-1.0, -2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    #[test]
    fn ros_maps_follow_map_server_thresholds_and_resample() {
        // 40 × 40 pixels of 0.05 m: a black frame 2 px thick, free (254) inside, one unknown (205)
        // block. At 0.1 m per cell: 20 × 20 cells.
        let frame = |block: std::ops::Range<usize>| {
            let mut px = vec![254u8; 40 * 40];
            for y in 0..40 {
                for x in 0..40 {
                    if x < 2 || y < 2 || x >= 38 || y >= 38 {
                        px[y * 40 + x] = 0;
                    }
                    if block.contains(&x) && block.contains(&y) {
                        px[y * 40 + x] = 205;
                    }
                }
            }
            from_ros(&pgm(40, 40, &px), YAML, 0.1).unwrap()
        };
        // A 0.5 m × 0.5 m block (25 cells, 0.25 m²): a speck the scans missed, made free.
        let plan = frame(10..20);
        assert_eq!((plan.grid.width(), plan.grid.height()), (20, 20));
        assert_eq!(plan.grid[0], Cell::Wall);
        assert_eq!(plan.grid[15 * 20 + 15], Cell::HALLWAY);
        assert_eq!(plan.grid[7 * 20 + 7], Cell::HALLWAY);
        assert_eq!(count(&plan, Cell::Wall), 20 * 4 - 4);
        assert_eq!(count(&plan, Cell::Unknown), 0);
        // A 1 m × 1 m block (100 cells) stays unknown.
        let plan = frame(8..28);
        assert_eq!(plan.grid[7 * 20 + 7], Cell::Unknown);
        assert_eq!(count(&plan, Cell::Wall), 20 * 4 - 4);
        assert!(count(&plan, Cell::Unknown) >= 100);
    }

    #[test]
    fn pgm_and_yaml_errors_name_the_problem() {
        let err = |bytes: &[u8]| parse_pgm(bytes).unwrap_err().to_string();
        assert!(err(b"").contains("empty"));
        assert!(err(b"P6\n1 1\n255\n\0").contains("not P2 or P5"));
        assert!(err(b"P5\n4 4\n255\n\0\0").contains("truncated"));
        assert!(err(b"P5\n4\n").contains("height"));
        assert!(err(b"P5\n4 4\n0\n").contains("max value"));
        assert!(err(b"P2\n2 1\n255\n0 x").contains("\"x\""));
        assert_eq!(
            parse_pgm(b"P2\n2 1\n10\n0 10").unwrap(),
            (2, 1, vec![0.0, 1.0])
        );
        let yaml_err = |text: &str| parse_ros_yaml(text).unwrap_err().to_string();
        assert!(yaml_err("image map.pgm").contains("expected `key: value`"));
        assert!(
            yaml_err(&YAML.replace("resolution: 0.05", "resolution: fast"))
                .contains("`resolution: fast` is not a number")
        );
        assert!(
            yaml_err(&YAML.replace("resolution: 0.05", "resolution: -1")).contains("resolution")
        );
        assert!(
            yaml_err(&YAML.replace("free_thresh: 0.196", "free_thresh: 0.9"))
                .contains("thresholds")
        );
        assert!(yaml_err(&YAML.replace("image: map.pgm\n", "")).contains("`image` is missing"));
    }

    fn encode_png(width: u32, height: u32, grey: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Grayscale);
        encoder
            .write_header()
            .unwrap()
            .write_image_data(grey)
            .unwrap();
        out
    }

    #[test]
    fn png_dark_is_wall_light_is_free() {
        // 8 × 8 px at 0.1 m → 4 × 4 cells of 0.2 m. A dark ring one cell wide, light inside.
        let mut grey = vec![255u8; 64];
        for y in 0..8 {
            for x in 0..8 {
                if x < 2 || y < 2 || x >= 6 || y >= 6 {
                    grey[y * 8 + x] = 20;
                }
            }
        }
        let plan = from_png(&encode_png(8, 8, &grey), 0.1, 0.2).unwrap();
        assert_eq!(count(&plan, Cell::Wall), 12);
        assert_eq!(count(&plan, Cell::HALLWAY), 4);
        assert!(from_png(b"\x89PNG\r\n\x1a\nnot really", 0.1, 0.2)
            .unwrap_err()
            .to_string()
            .contains("PNG:"));
        assert!(from_png(&encode_png(8, 8, &grey)[..40], 0.1, 0.2)
            .unwrap_err()
            .to_string()
            .contains("PNG:"));
    }

    /// An indexed PNG with the semantic palette (`palette` entries beyond it black) and `depth`
    /// bits per pixel.
    fn semantic_png(width: u32, height: u32, values: &[u8], palette: &[[u8; 3]]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut encoder = png::Encoder::new(&mut out, width, height);
        encoder.set_color(png::ColorType::Indexed);
        encoder.set_depth(png::BitDepth::Eight);
        let mut entries: Vec<u8> = palette.iter().flatten().copied().collect();
        entries.resize(256 * 3, 0);
        encoder.set_palette(entries);
        encoder
            .write_header()
            .unwrap()
            .write_image_data(values)
            .unwrap();
        out
    }

    #[test]
    fn semantic_pngs_keep_their_classes_and_walls() {
        // 6 × 3 pixels of 0.1 m → 0.15 m cells: pixel x falls in cell floor((x + 0.5) / 1.5),
        // so columns {0}, {1, 2}, {3}, {4, 5} → 4 cells; rows {0}, {1, 2} → 2 cells.
        #[rustfmt::skip]
        let values = [
            3, 3, 0, 4, 2, 4,
            3, 3, 3, 4, 4, 2,
            3, 1, 3, 4, 4, 4,
        ];
        let bytes = semantic_png(6, 3, &values, &SEMANTIC_PALETTE);
        assert!(is_semantic_png(&bytes));
        let plan = from_semantic_png(&bytes, 0.15).unwrap();
        assert_eq!((plan.grid.width(), plan.grid.height()), (4, 2));
        let door = Cell::Free(SemanticClass::Door);
        let room = Cell::Free(SemanticClass::Room);
        // Row 0: hallway; a wall pixel; room; a door and a room pixel (a tie: door).
        // Row 1: hallway; clutter is a wall; room; door 1 of 4 pixels: room.
        assert_eq!(
            plan.grid.cells(),
            &[
                Cell::HALLWAY,
                Cell::Wall,
                room,
                door,
                Cell::HALLWAY,
                Cell::Wall,
                room,
                room,
            ]
        );
        assert_eq!(plan.min_path_m, SEMANTIC_MIN_PATH_M);
        // labelled_png keeps the classes instead of deriving them.
        assert_eq!(labelled_png(&bytes, 0.05, 0.15).unwrap(), plan);
    }

    #[test]
    fn semantic_png_recognition_and_errors() {
        let values = [0u8, 3, 4, 2];
        // Another palette, and a grey PNG, are not semantic floor plans.
        let mut other = SEMANTIC_PALETTE;
        other[3] = [1, 2, 3];
        assert!(!is_semantic_png(&semantic_png(2, 2, &values, &other)));
        assert!(!is_semantic_png(&encode_png(2, 2, &[0, 255, 255, 0])));
        assert!(!is_semantic_png(b"not a png"));
        let err = from_semantic_png(&encode_png(2, 2, &[0, 255, 255, 0]), 0.15).unwrap_err();
        assert!(err.to_string().contains("floor-plan palette"), "{err}");
        // A value that is not a class is named with its pixel.
        let bad = semantic_png(2, 2, &[0, 3, 7, 2], &SEMANTIC_PALETTE);
        let err = from_semantic_png(&bad, 0.15).unwrap_err().to_string();
        assert!(err.contains("pixel (0, 1) has value 7"), "{err}");
        let truncated = semantic_png(2, 2, &values, &SEMANTIC_PALETTE);
        assert!(from_semantic_png(&truncated[..truncated.len() - 20], 0.15).is_err());
    }

    fn has_diagonal_gap(grid: &Grid<Cell>) -> bool {
        let w = grid.width();
        (0..grid.height() - 1).any(|y| {
            (0..w - 1).any(|x| {
                let i = y * w + x;
                let wall = |j: usize| grid[j] == Cell::Wall;
                (wall(i) && wall(i + w + 1) && !wall(i + 1) && !wall(i + w))
                    || (wall(i + 1) && wall(i + w) && !wall(i) && !wall(i + w + 1))
            })
        })
    }

    #[test]
    fn sealing_leaves_no_diagonal_gap_and_only_adds_walls() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..300 {
            let (w, h) = (rng.random_range(2..14), rng.random_range(2..14));
            let density = rng.random_range(0.1..0.6);
            let cells = (0..w * h)
                .map(|_| {
                    if rng.random_bool(density) {
                        Cell::Wall
                    } else {
                        Cell::HALLWAY
                    }
                })
                .collect();
            let before = Grid::from_cells(w, h, cells).unwrap();
            let mut after = before.clone();
            seal_diagonal_gaps(&mut after);
            assert!(!has_diagonal_gap(&after), "{w}×{h}: {after:?}");
            for (a, b) in before.cells().iter().zip(after.cells()) {
                assert!(a == b || *b == Cell::Wall, "sealing only adds walls");
            }
        }
        // A one-pixel diagonal wall: one added cell per step of the staircase.
        let mut grid = Grid::new(4, 4, Cell::HALLWAY);
        for k in 0..4 {
            grid[k * 4 + k] = Cell::Wall;
        }
        seal_diagonal_gaps(&mut grid);
        assert_eq!(grid.cells().iter().filter(|&&c| c == Cell::Wall).count(), 7);
    }

    #[test]
    fn real_floors_import() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps");
        let Ok(json) = std::fs::read_to_string(dir.join("amrl-vectormaps/GDC1.vectormap.json"))
        else {
            panic!("../shared/maps is needed by this test (see the README)");
        };
        let plan = from_vector_map(&json, 0.15, 0.1).unwrap();
        let free = count(&plan, Cell::HALLWAY) as f32 * 0.15 * 0.15;
        // GDC 1st floor: thousands of square metres inside, and a large outside.
        assert!(free > 1_500.0, "{free} m² free");
        assert!(count(&plan, Cell::Unknown) > plan.grid.len() / 10);
        let pgm = std::fs::read(dir.join("ros-gdc2/2.pgm")).unwrap();
        let yaml = std::fs::read_to_string(dir.join("ros-gdc2/2.yaml")).unwrap();
        let plan = from_ros(&pgm, &yaml, 0.15).unwrap();
        let free = count(&plan, Cell::HALLWAY) as f32 * 0.15 * 0.15;
        assert!(free > 1_000.0, "{free} m² free");
    }
}
