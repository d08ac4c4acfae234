//! The project's JSON map format: how a drawn or generated world is saved and loaded.
//!
//! ```json
//! {
//!   "format": "lsp-gnn-map",
//!   "version": 1,
//!   "resolution": 0.4,
//!   "start": { "x": 2.5, "y": 2.5, "heading": 0.0 },
//!   "goal":  { "x": 9.5, "y": 2.5 },
//!   "encoding": "rows",
//!   "rows": ["############",
//!            "#..........#",
//!            "#..rrRRBB..#",
//!            "#..........#",
//!            "############"]
//! }
//! ```
//! - `rows`: one string per grid row, top to bottom; one character per cell:
//!   `#` wall, `?` unknown (outside the building), `.` hallway, `r` room, `R` red, `B` blue, `D` door.
//! - `encoding`: `"rows"` (default) or `"rle"`, where a row is a run-length string: each
//!   character may be preceded by a decimal count (`"12#3.r"` = 12 walls, 3 hallway, 1 room).
//! - `start`, `goal`: cell units (x = column, y = row; cell (i, j) spans [i, i+1) × [j, j+1));
//!   `heading` in radians, optional (default 0).
//! - `resolution`: metres per cell, optional (default 0.4).
//! - `width`, `height`: optional; when present they must match the rows.
//!
//! Loading validates the world (sizes, start/goal free and connected for the robot radius).

use super::{Cell, Pose, SemanticClass, World, WorldError, DEFAULT_RESOLUTION_M, MAX_CELLS};
use crate::grid::Grid;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// The `format` tag of a map file.
pub const FORMAT: &str = "lsp-gnn-map";
/// Largest map file accepted, bytes.
pub const MAX_FILE_BYTES: usize = 64 * 1024 * 1024;

/// How the rows are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Encoding {
    /// One character per cell.
    #[default]
    Rows,
    /// Run-length: counts before characters.
    Rle,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct MapFile {
    #[serde(default)]
    format: Option<String>,
    #[serde(default)]
    version: Option<u32>,
    #[serde(default)]
    resolution: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    width: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    height: Option<usize>,
    start: Point,
    goal: Point,
    #[serde(default)]
    encoding: Encoding,
    rows: Vec<String>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Point {
    x: f32,
    y: f32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    heading: Option<f32>,
}

/// The character of a cell in the format.
pub fn cell_char(cell: Cell) -> char {
    match cell {
        Cell::Unknown => '?',
        Cell::Wall => '#',
        Cell::Free(SemanticClass::Hallway) => '.',
        Cell::Free(SemanticClass::Room) => 'r',
        Cell::Free(SemanticClass::Red) => 'R',
        Cell::Free(SemanticClass::Blue) => 'B',
        Cell::Free(SemanticClass::Door) => 'D',
    }
}

/// The cell of a format character, `None` for characters without a meaning.
pub fn char_cell(c: char) -> Option<Cell> {
    Some(match c {
        '?' => Cell::Unknown,
        '#' => Cell::Wall,
        '.' => Cell::Free(SemanticClass::Hallway),
        'r' => Cell::Free(SemanticClass::Room),
        'R' => Cell::Free(SemanticClass::Red),
        'B' => Cell::Free(SemanticClass::Blue),
        'D' => Cell::Free(SemanticClass::Door),
        _ => return None,
    })
}

/// Writes `world` as a JSON map.
pub fn to_json(world: &World, encoding: Encoding) -> String {
    let grid = &world.grid;
    let rows = (0..grid.height())
        .map(|y| {
            let row = &grid.cells()[y * grid.width()..(y + 1) * grid.width()];
            match encoding {
                Encoding::Rows => row.iter().map(|&c| cell_char(c)).collect(),
                Encoding::Rle => rle_row(row),
            }
        })
        .collect();
    let file = MapFile {
        format: Some(FORMAT.into()),
        version: Some(1),
        resolution: Some(world.resolution),
        width: Some(grid.width()),
        height: Some(grid.height()),
        start: Point {
            x: world.start.position.x,
            y: world.start.position.y,
            heading: Some(world.start.heading),
        },
        goal: Point {
            x: world.goal.x,
            y: world.goal.y,
            heading: None,
        },
        encoding,
        rows,
    };
    serde_json::to_string_pretty(&file).expect("a map always serialises")
}

fn rle_row(row: &[Cell]) -> String {
    let mut out = String::new();
    let mut i = 0;
    while i < row.len() {
        let mut j = i;
        while j < row.len() && row[j] == row[i] {
            j += 1;
        }
        if j - i > 1 {
            out.push_str(&(j - i).to_string());
        }
        out.push(cell_char(row[i]));
        i = j;
    }
    out
}

fn format_error(message: impl Into<String>) -> WorldError {
    WorldError::Format(message.into())
}

fn decode_row(
    row: &str,
    y: usize,
    encoding: Encoding,
    out: &mut Vec<Cell>,
) -> Result<(), WorldError> {
    let bad_char = |x: usize, c: char| {
        format_error(format!(
            "row {y}, column {x}: unknown cell character {c:?} (expected one of # ? . r R B D)"
        ))
    };
    match encoding {
        Encoding::Rows => {
            for (x, c) in row.chars().enumerate() {
                out.push(char_cell(c).ok_or_else(|| bad_char(x, c))?);
                if out.len() > MAX_CELLS {
                    return Err(too_big());
                }
            }
        }
        Encoding::Rle => {
            let mut count: Option<usize> = None;
            for c in row.chars() {
                if let Some(d) = c.to_digit(10) {
                    let n = count
                        .unwrap_or(0)
                        .saturating_mul(10)
                        .saturating_add(d as usize);
                    if n > MAX_CELLS {
                        return Err(too_big());
                    }
                    count = Some(n);
                    continue;
                }
                let x = out.len();
                let cell = char_cell(c).ok_or_else(|| bad_char(x, c))?;
                let n = count.take().unwrap_or(1);
                if n == 0 {
                    return Err(format_error(format!(
                        "row {y}: a run of length 0 before {c:?}"
                    )));
                }
                if out.len() + n > MAX_CELLS {
                    return Err(too_big());
                }
                out.extend(std::iter::repeat_n(cell, n));
            }
            if count.is_some() {
                return Err(format_error(format!(
                    "row {y}: ends with a count but no cell character"
                )));
            }
        }
    }
    Ok(())
}

fn too_big() -> WorldError {
    format_error(format!("the grid has more than {MAX_CELLS} cells"))
}

/// Reads a JSON map and validates it for a robot of radius `inflation_m` metres.
///
/// Errors name the problem: JSON syntax (with line and column), wrong `format`/`version`,
/// ragged rows, unknown characters, sizes, and every [`World::validate`] failure.
pub fn from_json(text: &str, inflation_m: f32) -> Result<World, WorldError> {
    let world = parse(text)?;
    world.validate(inflation_m)?;
    Ok(world)
}

/// Reads a JSON map without checking start and goal (for editors that fix them afterwards).
pub fn parse(text: &str) -> Result<World, WorldError> {
    if text.len() > MAX_FILE_BYTES {
        return Err(format_error(format!(
            "file is {} bytes, larger than the {MAX_FILE_BYTES}-byte limit",
            text.len()
        )));
    }
    let file: MapFile = serde_json::from_str(text).map_err(|e| format_error(e.to_string()))?;
    if let Some(format) = &file.format {
        if format != FORMAT {
            return Err(format_error(format!(
                "format is {format:?}, expected {FORMAT:?}"
            )));
        }
    }
    if let Some(version) = file.version {
        if version != 1 {
            return Err(format_error(format!(
                "version {version} is not supported (expected 1)"
            )));
        }
    }
    if file.rows.is_empty() {
        return Err(format_error("rows is empty: a map needs at least one row"));
    }
    let mut cells = Vec::new();
    let mut width = None;
    for (y, row) in file.rows.iter().enumerate() {
        let before = cells.len();
        decode_row(row, y, file.encoding, &mut cells)?;
        let len = cells.len() - before;
        match width {
            None => width = Some(len),
            Some(w) if w != len => {
                return Err(format_error(format!(
                    "row {y} has {len} cells, expected {w} (the length of row 0)"
                )))
            }
            _ => {}
        }
    }
    let width = width.unwrap_or(0);
    let height = file.rows.len();
    if width == 0 {
        return Err(format_error(
            "rows are empty: a map needs at least one column",
        ));
    }
    for (name, given, actual) in [
        ("width", file.width, width),
        ("height", file.height, height),
    ] {
        if let Some(given) = given {
            if given != actual {
                return Err(format_error(format!(
                    "{name} is {given} but the rows give {actual}"
                )));
            }
        }
    }
    let resolution = file.resolution.unwrap_or(DEFAULT_RESOLUTION_M);
    if !(resolution.is_finite() && resolution > 0.0) {
        return Err(WorldError::BadResolution(resolution));
    }
    let heading = file.start.heading.unwrap_or(0.0);
    if !heading.is_finite() {
        return Err(format_error(format!(
            "start heading {heading} is not a finite number"
        )));
    }
    Ok(World {
        grid: Grid::from_cells(width, height, cells).expect("rows checked to be equally long"),
        resolution,
        start: Pose {
            position: Vec2::new(file.start.x, file.start.y),
            heading,
        },
        goal: Vec2::new(file.goal.x, file.goal.y),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{EnvKind, DEFAULT_INFLATION_M};

    /// A JSON array of the given row strings.
    fn rows(rows: &[&str]) -> String {
        serde_json::to_string(rows).unwrap()
    }

    #[test]
    fn small_map_loads() {
        let text = format!(
            r#"{{"format":"lsp-gnn-map","version":1,"resolution":0.4,"start":{{"x":2.5,"y":2.5}},"goal":{{"x":9.5,"y":2.5}},"rows":{}}}"#,
            rows(&[
                "############",
                "#..........#",
                "#..rrRRBB..#",
                "#..........#",
                "############"
            ])
        );
        let w = from_json(&text, DEFAULT_INFLATION_M).unwrap();
        assert_eq!((w.grid.width(), w.grid.height()), (12, 5));
        assert_eq!(*w.grid.get(5, 2).unwrap(), Cell::Free(SemanticClass::Red));
        assert_eq!(*w.grid.get(3, 2).unwrap(), Cell::Free(SemanticClass::Room));
    }

    #[test]
    fn generated_worlds_round_trip_in_both_encodings() {
        for kind in EnvKind::SYNTHETIC {
            let world = kind.generate(11).unwrap();
            for encoding in [Encoding::Rows, Encoding::Rle] {
                let text = to_json(&world, encoding);
                assert_eq!(from_json(&text, DEFAULT_INFLATION_M).unwrap(), world);
            }
            assert!(
                to_json(&world, Encoding::Rle).len() < to_json(&world, Encoding::Rows).len() / 3
            );
        }
    }

    fn error_of(text: &str) -> String {
        from_json(text, DEFAULT_INFLATION_M)
            .unwrap_err()
            .to_string()
    }

    fn with_rows(rows: &str, start: (f32, f32), goal: (f32, f32)) -> String {
        format!(
            r#"{{"start":{{"x":{},"y":{}}},"goal":{{"x":{},"y":{}}},"rows":{rows}}}"#,
            start.0, start.1, goal.0, goal.1
        )
    }

    #[test]
    fn each_bad_map_is_rejected_with_its_reason() {
        let ok_rows = &rows(&["#######", "#.....#", "#.....#", "#.....#", "#######"]);
        assert!(from_json(&with_rows(ok_rows, (2.5, 2.5), (4.5, 2.5)), 0.75).is_ok());
        let cases: Vec<(String, &str)> = vec![
            (with_rows(&rows(&["#######", "#....#", "#######"]), (2.5, 1.5), (4.5, 1.5)), "row 1 has 6 cells, expected 7"),
            (with_rows(&rows(&["#######", "#..x..#", "#######"]), (2.5, 1.5), (4.5, 1.5)), "row 1, column 3: unknown cell character 'x'"),
            (with_rows(ok_rows, (20.0, 2.5), (4.5, 2.5)), "start (20, 2.5) is outside the 7×5 grid"),
            (with_rows(ok_rows, (2.5, 2.5), (4.5, -1.0)), "goal (4.5, -1) is outside"),
            (with_rows(ok_rows, (0.5, 0.5), (4.5, 2.5)), "start (0.5, 0.5) is inside a wall"),
            (with_rows(ok_rows, (2.5, 2.5), (6.5, 2.5)), "goal (6.5, 2.5) is inside a wall"),
            (with_rows(ok_rows, (2.5, 2.5), (2.7, 2.2)), "start and goal are in the same cell"),
            (with_rows(&rows(&["#########", "#...#...#", "#...#...#", "#...#...#", "#########"]), (2.5, 2.5), (6.5, 2.5)), "not connected"),
            (with_rows("[]", (0.0, 0.0), (0.0, 0.0)), "rows is empty"),
            (with_rows(r#"["",""]"#, (0.0, 0.0), (0.0, 0.0)), "at least one column"),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"rows":["."],"format":"png"}"#.into(), "format is \"png\""),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"rows":["."],"version":7}"#.into(), "version 7"),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"rows":["."],"resolution":-2}"#.into(), "resolution -2"),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"rows":[".."],"width":3}"#.into(), "width is 3 but the rows give 2"),
            (r#"{"start":{"x":1,"y":1},"rows":["."]}"#.into(), "missing field `goal`"),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"rows":["."],"colour":1}"#.into(), "unknown field `colour`"),
            ("{\"rows\": [".into(), "EOF"),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"encoding":"rle","rows":["99999999999#"]}"#.into(), "more than"),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"encoding":"rle","rows":["3"]}"#.into(), "ends with a count"),
            (r#"{"start":{"x":1,"y":1},"goal":{"x":1,"y":1},"encoding":"rle","rows":["0#"]}"#.into(), "run of length 0"),
        ];
        for (text, expected) in cases {
            let message = error_of(&text);
            assert!(
                message.contains(expected),
                "{text}\n  gave: {message}\n  expected: {expected}"
            );
        }
    }

    #[test]
    fn rle_decodes_counts() {
        let text = format!(
            r#"{{"start":{{"x":1.5,"y":2.5}},"goal":{{"x":4.5,"y":2.5}},"encoding":"rle","rows":{}}}"#,
            rows(&["7#", "#5.#", "#5.#", "#5.#", "7#"])
        );
        let w = parse(&text).unwrap();
        assert_eq!((w.grid.width(), w.grid.height()), (7, 5));
        assert_eq!(w.grid.cells().iter().filter(|c| c.is_free()).count(), 15);
    }
}
