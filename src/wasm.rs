//! The WebAssembly boundary: a `Session` (one trial) for JavaScript. It converts values and turns
//! every error into a JS `Error` with a message; all algorithms live in the core modules.

use crate::env::map_json::{self, Encoding};
use crate::env::{EnvKind, World};
use crate::plan::{Models, PlannerKind};
use crate::sim::SimConfig;
use crate::trial::Trial;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

#[wasm_bindgen(start)]
fn start() {
    console_error_panic_hook::set_once();
}

/// Seeds from JS numbers: non-negative integers up to 2^53 (exactly representable).
fn seed_from(value: f64) -> Result<u64, JsError> {
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= 9_007_199_254_740_992.0
    {
        Ok(value as u64)
    } else {
        Err(JsError::new(&format!(
            "seed {value} is not an integer between 0 and 2^53"
        )))
    }
}

fn config_from(value: JsValue) -> Result<SimConfig, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(SimConfig::default());
    }
    if !value.is_object() || js_sys::Array::is_array(&value) {
        return Err(JsError::new(
            "config must be an object like { range_m: 12, step_m: 0.72 }",
        ));
    }
    // serde-wasm-bindgen reads the declared fields only, so unknown keys are caught here.
    for key in js_sys::Object::keys(value.unchecked_ref::<js_sys::Object>())
        .iter()
        .filter_map(|k| k.as_string())
    {
        if !SimConfig::FIELDS.contains(&key.as_str()) {
            return Err(JsError::new(&format!(
                "config: unknown field {key:?}, expected one of {}",
                SimConfig::FIELDS.join(", ")
            )));
        }
    }
    let config: SimConfig =
        serde_wasm_bindgen::from_value(value).map_err(|e| JsError::new(&format!("config: {e}")))?;
    config
        .validate()
        .map_err(|e| JsError::new(&format!("config: {e}")))?;
    Ok(config)
}

// wasm-bindgen's glue trusts JS types: a number where `&str` or `&[u8]` is declared corrupts
// memory instead of throwing. So every text and byte parameter arrives as a JsValue, checked here.

/// `value` as text, or an error naming the parameter.
fn text(value: &JsValue, what: &str) -> Result<String, JsError> {
    value.as_string().ok_or_else(|| {
        JsError::new(&format!(
            "{what} must be a string (got {})",
            type_name(value)
        ))
    })
}

/// Like [`text`]; undefined and null are `None`.
fn optional_text(value: &JsValue, what: &str) -> Result<Option<String>, JsError> {
    if value.is_undefined() || value.is_null() {
        Ok(None)
    } else {
        text(value, what).map(Some)
    }
}

/// `value` as bytes (a Uint8Array), or an error naming the parameter.
fn bytes(value: &JsValue, what: &str) -> Result<Vec<u8>, JsError> {
    value
        .dyn_ref::<js_sys::Uint8Array>()
        .map(|array| array.to_vec())
        .ok_or_else(|| {
            JsError::new(&format!(
                "{what} must be a Uint8Array (got {})",
                type_name(value)
            ))
        })
}

/// Like [`bytes`]; undefined and null are `None`.
fn optional_bytes(value: &JsValue, what: &str) -> Result<Option<Vec<u8>>, JsError> {
    if value.is_undefined() || value.is_null() {
        Ok(None)
    } else {
        bytes(value, what).map(Some)
    }
}

/// An f32 as the shortest decimal that reads back as it (0.4, not 0.4000000059604645).
fn decimal(value: f32) -> f64 {
    value.to_string().parse().unwrap_or(f64::from(value))
}

fn type_name(value: &JsValue) -> String {
    value.js_typeof().as_string().unwrap_or_default()
}

/// The models of a learned planner given `model` bytes (none: the embedded ones).
fn models_for(planner: PlannerKind, model: Option<Vec<u8>>) -> Result<Models, JsError> {
    let Some(model) = model else {
        return Ok(Models::default());
    };
    let bytes: std::sync::Arc<[u8]> = model.into();
    match planner {
        PlannerKind::LspGnn => Ok(Models {
            gnn: Some(bytes),
            local: None,
        }),
        PlannerKind::LspLocal => Ok(Models {
            gnn: None,
            local: Some(bytes),
        }),
        other => Err(JsError::new(&format!(
            "planner {} takes no model (give lsp-gnn or lsp-local)",
            other.name()
        ))),
    }
}

fn to_js<T: Serialize>(value: &T) -> Result<JsValue, JsError> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&e.to_string()))
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct Stats {
    planner: &'static str,
    steps: u32,
    cost_cells: f64,
    cost_m: f64,
    done: bool,
    success: bool,
    failure: Option<String>,
    shortest_path_cells: f64,
    budget_cells: f64,
    estimate_failures: u32,
    estimate_error: Option<String>,
}

#[derive(Serialize)]
struct Point {
    x: f32,
    y: f32,
    heading: f32,
}

#[derive(Serialize)]
struct SubgoalInfo {
    id: u32,
    x: f32,
    y: f32,
    ps: f32,
    rs: f32,
    re: f32,
    order: Option<usize>,
    cells: usize,
    distance: f64,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct GraphNode {
    x: f32,
    y: f32,
    kind: crate::graph::NodeKind,
    class: Option<&'static str>,
    degree: usize,
    subgoal_id: Option<u32>,
    goal_distance: f32,
}

#[derive(Serialize)]
struct GraphView {
    nodes: Vec<GraphNode>,
    edges: Vec<(usize, usize, f32)>,
}

/// One trial of one planner on one world, stepped from JavaScript.
#[wasm_bindgen]
pub struct Session {
    trial: Trial,
}

#[wasm_bindgen]
impl Session {
    /// A trial on the generated world `env` (`"jintersection"`, `"hallway"` or `"university"`) of
    /// `seed`, driven by `planner` (see `planners()`); `config` (optional) overrides the
    /// environment's robot: `{ beams, range_m, step_m, inflation_m, budget_factor }`.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "string")] env: JsValue,
        seed: f64,
        #[wasm_bindgen(unchecked_param_type = "string")] planner: JsValue,
        config: JsValue,
    ) -> Result<Session, JsError> {
        let (env, planner) = (text(&env, "env")?, text(&planner, "planner")?);
        let kind = EnvKind::parse(&env).map_err(|e| JsError::new(&e.to_string()))?;
        let world = kind
            .generate(seed_from(seed)?)
            .map_err(|e| JsError::new(&e.to_string()))?;
        let config = if config.is_undefined() || config.is_null() {
            kind.sim_config()
        } else {
            config_from(config)?
        };
        Self::on_world_with(world, &planner, config, Some(kind))
    }

    /// A trial on a map in the JSON map format (see the README). `env` (optional) names the
    /// environment the map is like: its robot is the default `config` and its embedded models
    /// drive the learned planners; `model` (optional, ONNX bytes) replaces the learned planner's
    /// model.
    #[wasm_bindgen(js_name = fromMap)]
    pub fn from_map(
        #[wasm_bindgen(unchecked_param_type = "string")] map: JsValue,
        #[wasm_bindgen(unchecked_param_type = "string")] planner: JsValue,
        config: JsValue,
        #[wasm_bindgen(unchecked_param_type = "string | undefined")] env: JsValue,
        #[wasm_bindgen(unchecked_param_type = "Uint8Array | undefined")] model: JsValue,
    ) -> Result<Session, JsError> {
        let (map, planner) = (text(&map, "map")?, text(&planner, "planner")?);
        let (env, model) = (
            optional_text(&env, "env")?,
            optional_bytes(&model, "model")?,
        );
        let kind = env
            .as_deref()
            .map(EnvKind::parse)
            .transpose()
            .map_err(|e| JsError::new(&e.to_string()))?;
        let config = match kind {
            Some(kind) if config.is_undefined() || config.is_null() => kind.sim_config(),
            _ => config_from(config)?,
        };
        let planner_kind = PlannerKind::parse(&planner).map_err(|e| JsError::new(&e))?;
        let models = models_for(planner_kind, model)?;
        let world = map_json::from_json(&map, config.inflation_m)
            .map_err(|e| JsError::new(&e.to_string()))?;
        let trial = Trial::with_models(world, planner_kind, config, kind, &models)
            .map_err(|e| JsError::new(&e.to_string()))?;
        Ok(Session { trial })
    }

    /// Like the constructor, with a learned planner (`"lsp-gnn"` or `"lsp-local"`) running the
    /// ONNX model in `model` (bytes; the contract is in docs/architecture.md) instead of the embedded one.
    #[wasm_bindgen(js_name = withModel)]
    pub fn with_model(
        #[wasm_bindgen(unchecked_param_type = "string")] env: JsValue,
        seed: f64,
        #[wasm_bindgen(unchecked_param_type = "string")] planner: JsValue,
        #[wasm_bindgen(unchecked_param_type = "Uint8Array")] model: JsValue,
        config: JsValue,
    ) -> Result<Session, JsError> {
        let (env, planner, model) = (
            text(&env, "env")?,
            text(&planner, "planner")?,
            bytes(&model, "model")?,
        );
        let kind = EnvKind::parse(&env).map_err(|e| JsError::new(&e.to_string()))?;
        let planner_kind = PlannerKind::parse(&planner).map_err(|e| JsError::new(&e))?;
        let models = models_for(planner_kind, Some(model))?;
        let world = kind
            .generate(seed_from(seed)?)
            .map_err(|e| JsError::new(&e.to_string()))?;
        let config = if config.is_undefined() || config.is_null() {
            kind.sim_config()
        } else {
            config_from(config)?
        };
        let trial = Trial::with_models(world, planner_kind, config, Some(kind), &models)
            .map_err(|e| JsError::new(&e.to_string()))?;
        Ok(Session { trial })
    }

    fn on_world_with(
        world: World,
        planner: &str,
        config: SimConfig,
        env: Option<EnvKind>,
    ) -> Result<Session, JsError> {
        let kind = PlannerKind::parse(planner).map_err(|e| JsError::new(&e))?;
        let trial =
            Trial::in_env(world, kind, config, env).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(Session { trial })
    }

    /// One step (plan, move, observe). Returns true once the trial has ended.
    pub fn step(&mut self) -> bool {
        self.trial.step();
        self.trial.stats().done
    }

    /// Steps until the trial ends (or `max_steps` more steps, if given); returns the stats.
    pub fn run(&mut self, max_steps: Option<f64>) -> Result<JsValue, JsError> {
        let mut left = match max_steps {
            None => u64::MAX,
            Some(n) if n >= 0.0 && n.fract() == 0.0 => n.min(u64::MAX as f64) as u64,
            Some(n) => {
                return Err(JsError::new(&format!(
                    "maxSteps {n} is not a whole number ≥ 0"
                )))
            }
        };
        while !self.trial.stats().done && left > 0 {
            self.trial.step();
            left -= 1;
        }
        self.stats()
    }

    /// `{ planner, steps, costCells, costM, done, success, failure, shortestPathCells,
    /// estimateFailures, estimateError }`.
    pub fn stats(&self) -> Result<JsValue, JsError> {
        let s = self.trial.stats();
        to_js(&Stats {
            planner: self.trial.planner_name(),
            steps: s.steps,
            cost_cells: s.cost_cells,
            cost_m: s.cost_m,
            done: s.done,
            success: s.success,
            failure: s.failure,
            shortest_path_cells: s.shortest_path_cells,
            budget_cells: s.budget_cells,
            estimate_failures: s.estimate_failures,
            estimate_error: s.estimate_error,
        })
    }

    /// Grid columns.
    #[wasm_bindgen(getter)]
    pub fn width(&self) -> usize {
        self.trial.world().grid.width()
    }

    /// Grid rows.
    #[wasm_bindgen(getter)]
    pub fn height(&self) -> usize {
        self.trial.world().grid.height()
    }

    /// Metres per cell.
    #[wasm_bindgen(getter)]
    pub fn resolution(&self) -> f64 {
        decimal(self.trial.world().resolution)
    }

    /// The robot's partial map, one byte per cell row-major: 0 unknown, 1 wall, 2 hallway,
    /// 3 room, 4 red, 5 blue, 6 door.
    #[wasm_bindgen(js_name = partialMap)]
    pub fn partial_map(&self) -> Vec<u8> {
        self.trial
            .partial()
            .grid
            .cells()
            .iter()
            .map(|c| c.code())
            .collect()
    }

    /// The true map, coded as [`Session::partial_map`].
    #[wasm_bindgen(js_name = trueMap)]
    pub fn true_map(&self) -> Vec<u8> {
        self.trial
            .world()
            .grid
            .cells()
            .iter()
            .map(|c| c.code())
            .collect()
    }

    /// `{ x, y, heading }` of the robot (cell units, radians).
    pub fn robot(&self) -> Result<JsValue, JsError> {
        let p = self.trial.pose();
        to_js(&Point {
            x: p.position.x,
            y: p.position.y,
            heading: p.heading,
        })
    }

    /// The goal `{ x, y, heading: 0 }`.
    pub fn goal(&self) -> Result<JsValue, JsError> {
        let g = self.trial.world().goal;
        to_js(&Point {
            x: g.x,
            y: g.y,
            heading: 0.0,
        })
    }

    /// Positions visited so far, flattened `[x0, y0, x1, y1, …]`.
    pub fn trajectory(&self) -> Vec<f32> {
        self.trial
            .trajectory()
            .iter()
            .flat_map(|p| [p.x, p.y])
            .collect()
    }

    /// Cell centres of the last plan, flattened `[x0, y0, …]`, starting at the robot's cell.
    #[wasm_bindgen(js_name = plannedPath)]
    pub fn planned_path(&self) -> Vec<f32> {
        let grid = &self.trial.world().grid;
        self.trial
            .last_plan()
            .path
            .iter()
            .flat_map(|&c| {
                let p = grid.center(c);
                [p.x, p.y]
            })
            .collect()
    }

    /// The subgoals of the last plan: `[{ id, x, y, ps, rs, re, order, cells, distance }]` (cell
    /// units; `order` is the place in the chosen visiting order, 0 = current target, or null;
    /// `distance` the travel distance from the robot through known space).
    pub fn subgoals(&self) -> Result<JsValue, JsError> {
        let list: Vec<SubgoalInfo> = self
            .trial
            .subgoals()
            .iter()
            .map(|v| SubgoalInfo {
                id: v.subgoal.id,
                x: v.subgoal.point.x,
                y: v.subgoal.point.y,
                ps: v.properties.ps,
                rs: v.properties.rs,
                re: v.properties.re,
                order: v.order,
                cells: v.subgoal.cells.len(),
                distance: crate::grid::distance::to_cells(v.subgoal.robot_distance),
            })
            .collect();
        to_js(&list)
    }

    /// Row-major indices of the frontier cells behind the last plan's subgoals.
    #[wasm_bindgen(js_name = frontierCells)]
    pub fn frontier_cells(&self) -> Vec<u32> {
        self.trial
            .subgoals()
            .iter()
            .flat_map(|v| v.subgoal.cells.iter().map(|&c| c as u32))
            .collect()
    }

    /// The skeleton graph of the current observation: `{ nodes: [{ x, y, kind, class, degree,
    /// subgoalId, goalDistance }], edges: [[a, b, length]] }` (goal edges included; kind is
    /// "structural", "subgoal" or "goal"; lengths in cells).
    pub fn graph(&self) -> Result<JsValue, JsError> {
        let radius = self.trial.config().inflation_m / self.trial.world().resolution;
        let (_, g) = crate::graph::observe(
            &self.trial.partial().grid,
            self.trial.pose().position,
            self.trial.world().goal,
            radius,
        );
        let degrees = g.degrees();
        let nodes: Vec<GraphNode> = g
            .nodes
            .iter()
            .zip(degrees)
            .map(|(n, degree)| GraphNode {
                x: n.position.x,
                y: n.position.y,
                kind: n.kind,
                class: n.class.map(|c| c.name()),
                degree,
                subgoal_id: n.subgoal_id,
                goal_distance: n.goal_distance,
            })
            .collect();
        let edges: Vec<(usize, usize, f32)> =
            g.edges.iter().map(|e| (e.a, e.b, e.length)).collect();
        to_js(&GraphView { nodes, edges })
    }

    /// The world in the JSON map format.
    #[wasm_bindgen(js_name = mapJson)]
    pub fn map_json(&self) -> String {
        map_json::to_json(self.trial.world(), Encoding::Rle)
    }
}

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
    semantics::label(&mut plan.grid, plan.resolution);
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

/// The cells of a JSON map, coded as [`Session::partial_map`].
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

/// Times every stage of every step of the trials of seeds `[seed_start, seed_end)`, like
/// `lsp-gnn bench --json`: `{ env, planner, steps, stages: { <stage>: { median_ms, p90_ms,
/// max_ms }, …, total }, trials_per_s }`.
#[wasm_bindgen]
pub fn bench(
    #[wasm_bindgen(unchecked_param_type = "string")] env: JsValue,
    #[wasm_bindgen(unchecked_param_type = "string")] planner: JsValue,
    seed_start: f64,
    seed_end: f64,
) -> Result<JsValue, JsError> {
    let kind = EnvKind::parse(&text(&env, "env")?).map_err(|e| JsError::new(&e.to_string()))?;
    let planner = PlannerKind::parse(&text(&planner, "planner")?).map_err(|e| JsError::new(&e))?;
    let (a, b) = (seed_from(seed_start)?, seed_from(seed_end)?);
    if b <= a {
        return Err(JsError::new(&format!(
            "bench: the seed range {a}..{b} is empty"
        )));
    }
    let source = crate::eval::WorldSource::Generated(kind);
    let report = crate::eval::bench(
        &source,
        kind.name(),
        planner,
        a..b,
        kind.sim_config(),
        &Default::default(),
    )
    .map_err(|e| JsError::new(&e.to_string()))?;
    to_js(&report)
}

/// Bytes of the module's linear memory. Wasm memory only grows, so after a trial this is the
/// peak the trial needed (plus the module's static data).
#[wasm_bindgen(js_name = memoryBytes)]
pub fn memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) * 65536) as f64
}
