//! Worlds for JavaScript: generated maps, the embedded floors, imported floor plans, and checks
//! of JSON maps.

use super::errors::{bytes, decimal, optional_text, seed_from, text, to_js};
use super::trials::Point;
use crate::env::map_json::{self, Encoding};
use crate::env::{EnvKind, World};
use crate::plan::PlannerKind;
use crate::sim::SimConfig;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// The generated world `env` of `seed` in the JSON map format (run-length rows).
#[wasm_bindgen(js_name = generateMap)]
pub fn generate_map(
    #[wasm_bindgen(unchecked_param_type = "string")] env: JsValue,
    seed: f64,
) -> Result<String, JsError> {
    let kind = EnvKind::parse(&text(&env, "env")?).map_err(|e| JsError::new(&e.to_string()))?;
    let world = kind
        .generate(seed_from(seed)?)
        .map_err(|e| JsError::new(&e.to_string()))?;
    Ok(map_json::to_json(&world, Encoding::Rle))
}

/// The embedded University Building floors, as `--floor` names them: the 21 amrl floors, then
/// the 49 MIT floors of the paper (`MIT-<building>-<floor>`).
#[wasm_bindgen(js_name = universityFloors)]
pub fn university_floors() -> Vec<String> {
    crate::env::university::floor_names()
        .into_iter()
        .map(str::to_string)
        .collect()
}

/// The world of `seed` on the embedded floor `name` ([`university_floors`]) in the JSON map
/// format: clutter, start and goal drawn as the University Building environment draws them.
#[wasm_bindgen(js_name = floorWorldMap)]
pub fn floor_world_map(
    #[wasm_bindgen(unchecked_param_type = "string")] name: JsValue,
    seed: f64,
) -> Result<String, JsError> {
    use crate::env::university;
    let name = text(&name, "floor name")?;
    let error = |e: crate::env::WorldError| JsError::new(&format!("floor {name}: {e}"));
    let plan = university::floor_plan(&name).map_err(error)?;
    let world = university::world_on(plan, seed_from(seed)?).map_err(error)?;
    Ok(map_json::to_json(&world, Encoding::Rle))
}

/// A floor plan file as a world in the JSON map format: `format` is `"png"` (`data` the image:
/// a semantic floor plan such as the MIT floors, recognised by its palette, keeps its classes
/// and 0.1 m pixels; any other PNG is dark = wall, `pixelM` metres per pixel, default 0.05), `"ros"` (`data` the PGM image, `yaml` its
/// map_server YAML) or `"vectormap"` (`data` an amrl vector map's JSON text). The floor is
/// rasterised at the university resolution, labelled hallway/room, and `seed` adds clutter and
/// draws a start and goal far apart, as for the University Building environment.
#[wasm_bindgen(js_name = floorMap)]
pub fn floor_map(
    #[wasm_bindgen(unchecked_param_type = "'png' | 'ros' | 'vectormap'")] format: JsValue,
    #[wasm_bindgen(unchecked_param_type = "Uint8Array")] data: JsValue,
    #[wasm_bindgen(unchecked_param_type = "string | undefined")] yaml: JsValue,
    pixel_m: Option<f64>,
    seed: f64,
) -> Result<String, JsError> {
    use crate::env::{floor, semantics, university};
    let (format, data, yaml) = (
        text(&format, "format")?,
        bytes(&data, "data")?,
        optional_text(&yaml, "yaml")?,
    );
    let format = format.as_str();
    let data = data.as_slice();
    let pixel_m = match pixel_m {
        Some(m) if !(m.is_finite() && m > 0.0) => {
            return Err(JsError::new(&format!(
                "pixelM {m} is not a positive number of metres"
            )))
        }
        other => other.map(|m| m as f32),
    };
    let error = |e: crate::env::WorldError| JsError::new(&format!("{format} floor: {e}"));
    let resolution = university::RESOLUTION_M;
    let mut plan = match format {
        "png" => {
            let pixel_m = pixel_m.unwrap_or(floor::DEFAULT_PNG_PIXEL_M);
            let plan = floor::labelled_png(data, pixel_m, resolution).map_err(error)?;
            let world = university::world_on(&plan, seed_from(seed)?).map_err(error)?;
            return Ok(map_json::to_json(&world, Encoding::Rle));
        }
        "ros" => {
            let yaml =
                yaml.ok_or_else(|| JsError::new("ros floor: the map_server YAML text is missing"))?;
            floor::from_ros(data, &yaml, resolution).map_err(error)?
        }
        "vectormap" => {
            let text = std::str::from_utf8(data)
                .map_err(|_| JsError::new("vectormap floor: the file is not UTF-8 text"))?;
            floor::from_vector_map(text, resolution, university::WALL_THICKNESS_M).map_err(error)?
        }
        other => {
            return Err(JsError::new(&format!(
                "floor format {other:?} is not one of png, ros, vectormap"
            )))
        }
    };
    semantics::label(&mut plan.grid);
    let world = university::world_on(&plan, seed_from(seed)?).map_err(error)?;
    Ok(map_json::to_json(&world, Encoding::Rle))
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MapInfo {
    width: usize,
    height: usize,
    resolution: f64,
    start: Point,
    goal: Point,
    shortest_path_cells: f64,
}

fn parse_map(map: &str, inflation_m: Option<f32>) -> Result<(World, f64), JsError> {
    let inflation_m = inflation_m.unwrap_or(SimConfig::default().inflation_m);
    if !(inflation_m.is_finite() && inflation_m >= 0.0) {
        return Err(JsError::new(&format!(
            "inflationM {inflation_m} is not a radius in metres (finite, at least 0)"
        )));
    }
    let world = map_json::parse(map).map_err(|e| JsError::new(&e.to_string()))?;
    let shortest = world
        .validate(inflation_m)
        .map_err(|e| JsError::new(&e.to_string()))?;
    Ok((world, shortest))
}

/// `{ width, height, resolution, start, goal, shortestPathCells }` of a JSON map, validated for a
/// robot of radius `inflationM` (default 0.4 m); throws the reason if it is not valid.
#[wasm_bindgen(js_name = mapInfo)]
pub fn map_info(
    #[wasm_bindgen(unchecked_param_type = "string")] map: JsValue,
    inflation_m: Option<f32>,
) -> Result<JsValue, JsError> {
    let (world, shortest_path_cells) = parse_map(&text(&map, "map")?, inflation_m)?;
    to_js(&MapInfo {
        width: world.grid.width(),
        height: world.grid.height(),
        resolution: decimal(world.resolution),
        start: Point {
            x: world.start.position.x,
            y: world.start.position.y,
            heading: world.start.heading,
        },
        goal: Point {
            x: world.goal.x,
            y: world.goal.y,
            heading: 0.0,
        },
        shortest_path_cells,
    })
}

/// The cells of a JSON map, coded as [`Session::partial_map`](super::Session::partial_map).
#[wasm_bindgen(js_name = mapCells)]
pub fn map_cells(
    #[wasm_bindgen(unchecked_param_type = "string")] map: JsValue,
) -> Result<Vec<u8>, JsError> {
    let world = map_json::parse(&text(&map, "map")?).map_err(|e| JsError::new(&e.to_string()))?;
    Ok(world.grid.cells().iter().map(|c| c.code()).collect())
}

/// Checks a JSON map; returns nothing when it is valid, else throws the reason.
#[wasm_bindgen(js_name = validateMap)]
pub fn validate_map(
    #[wasm_bindgen(unchecked_param_type = "string")] map: JsValue,
) -> Result<(), JsError> {
    map_json::from_json(&text(&map, "map")?, SimConfig::default().inflation_m)
        .map(|_| ())
        .map_err(|e| JsError::new(&e.to_string()))
}

/// The robot of environment `env` (none: the default robot of drawn maps): `{ beams, range_m,
/// step_m, inflation_m, budget_factor }`.
#[wasm_bindgen(js_name = robotConfig)]
pub fn robot_config(
    #[wasm_bindgen(unchecked_param_type = "string | undefined")] env: JsValue,
) -> Result<JsValue, JsError> {
    let config = match optional_text(&env, "env")? {
        Some(name) => EnvKind::parse(&name)
            .map_err(|e| JsError::new(&e.to_string()))?
            .sim_config(),
        None => SimConfig::default(),
    };
    to_js(&config)
}

/// Names of the generators.
#[wasm_bindgen]
pub fn environments() -> Vec<String> {
    EnvKind::ALL.iter().map(|k| k.name().to_string()).collect()
}

/// Names of the planners.
#[wasm_bindgen]
pub fn planners() -> Vec<String> {
    PlannerKind::ALL
        .iter()
        .map(|k| k.name().to_string())
        .collect()
}
