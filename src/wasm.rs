//! The WebAssembly boundary: a `Session` (one trial) for JavaScript. It converts values and turns
//! every error into a JS `Error` with a message; all algorithms live in the core modules.

use crate::env::map_json::{self, Encoding};
use crate::env::{EnvKind, World};
use crate::plan::{Models, PlannerKind};
use crate::sim::SimConfig;
use crate::trial::Trial;
use serde::Serialize;
use wasm_bindgen::prelude::*;

#[wasm_bindgen(start)]
fn start() {
    console_error_panic_hook::set_once();
}

/// Seeds from JS numbers: non-negative integers up to 2^53 (exactly representable).
fn seed_from(value: f64) -> Result<u64, JsError> {
    if value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value <= 9_007_199_254_740_992.0 {
        Ok(value as u64)
    } else {
        Err(JsError::new(&format!("seed {value} is not an integer between 0 and 2^53")))
    }
}

fn config_from(value: JsValue) -> Result<SimConfig, JsError> {
    if value.is_undefined() || value.is_null() {
        return Ok(SimConfig::default());
    }
    let config: SimConfig = serde_wasm_bindgen::from_value(value).map_err(|e| JsError::new(&format!("config: {e}")))?;
    config.validate().map_err(|e| JsError::new(&format!("config: {e}")))?;
    Ok(config)
}

fn to_js<T: Serialize>(value: &T) -> Result<JsValue, JsError> {
    value.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).map_err(|e| JsError::new(&e.to_string()))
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
    pub fn new(env: &str, seed: f64, planner: &str, config: JsValue) -> Result<Session, JsError> {
        let kind = EnvKind::parse(env).map_err(|e| JsError::new(&e.to_string()))?;
        let world = kind.generate(seed_from(seed)?).map_err(|e| JsError::new(&e.to_string()))?;
        let config = if config.is_undefined() || config.is_null() { kind.sim_config() } else { config_from(config)? };
        Self::on_world_with(world, planner, config, Some(kind))
    }

    /// A trial on a map in the JSON map format (see the README).
    #[wasm_bindgen(js_name = fromMap)]
    pub fn from_map(map: &str, planner: &str, config: JsValue) -> Result<Session, JsError> {
        let config_value = config_from(config)?;
        let world = map_json::from_json(map, config_value.inflation_m).map_err(|e| JsError::new(&e.to_string()))?;
        Self::on_world_with(world, planner, config_value, None)
    }

    /// Like the constructor, with a learned planner (`"lsp-gnn"` or `"lsp-local"`) running the
    /// ONNX model in `model` (bytes; the contract is in the README) instead of the embedded one.
    #[wasm_bindgen(js_name = withModel)]
    pub fn with_model(env: &str, seed: f64, planner: &str, model: &[u8], config: JsValue) -> Result<Session, JsError> {
        let kind = EnvKind::parse(env).map_err(|e| JsError::new(&e.to_string()))?;
        let planner_kind = PlannerKind::parse(planner).map_err(|e| JsError::new(&e))?;
        let bytes: std::sync::Arc<[u8]> = model.into();
        let models = match planner_kind {
            PlannerKind::LspGnn => Models { gnn: Some(bytes), local: None },
            PlannerKind::LspLocal => Models { gnn: None, local: Some(bytes) },
            other => return Err(JsError::new(&format!("planner {} takes no model (give lsp-gnn or lsp-local)", other.name()))),
        };
        let world = kind.generate(seed_from(seed)?).map_err(|e| JsError::new(&e.to_string()))?;
        let config = if config.is_undefined() || config.is_null() { kind.sim_config() } else { config_from(config)? };
        let trial = Trial::with_models(world, planner_kind, config, Some(kind), &models).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(Session { trial })
    }

    fn on_world_with(world: World, planner: &str, config: SimConfig, env: Option<EnvKind>) -> Result<Session, JsError> {
        let kind = PlannerKind::parse(planner).map_err(|e| JsError::new(&e))?;
        let trial = Trial::in_env(world, kind, config, env).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(Session { trial })
    }

    /// One step (plan, move, observe). Returns true once the trial has ended.
    pub fn step(&mut self) -> bool {
        self.trial.step();
        self.trial.stats().done
    }

    /// Steps until the trial ends (or `max_steps` more steps, if given); returns the stats.
    pub fn run(&mut self, max_steps: Option<u32>) -> Result<JsValue, JsError> {
        let mut left = max_steps.unwrap_or(u32::MAX);
        while !self.trial.stats().done && left > 0 {
            self.trial.step();
            left -= 1;
        }
        self.stats()
    }

    /// `{ planner, steps, costCells, costM, done, success, failure, shortestPathCells }`.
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
    pub fn resolution(&self) -> f32 {
        self.trial.world().resolution
    }

    /// The robot's partial map, one byte per cell row-major: 0 unknown, 1 wall, 2 hallway,
    /// 3 room, 4 red, 5 blue.
    #[wasm_bindgen(js_name = partialMap)]
    pub fn partial_map(&self) -> Vec<u8> {
        self.trial.partial().grid.cells().iter().map(|c| c.code()).collect()
    }

    /// The true map, coded as [`Session::partial_map`].
    #[wasm_bindgen(js_name = trueMap)]
    pub fn true_map(&self) -> Vec<u8> {
        self.trial.world().grid.cells().iter().map(|c| c.code()).collect()
    }

    /// `{ x, y, heading }` of the robot (cell units, radians).
    pub fn robot(&self) -> Result<JsValue, JsError> {
        let p = self.trial.pose();
        to_js(&Point { x: p.position.x, y: p.position.y, heading: p.heading })
    }

    /// The goal `{ x, y, heading: 0 }`.
    pub fn goal(&self) -> Result<JsValue, JsError> {
        let g = self.trial.world().goal;
        to_js(&Point { x: g.x, y: g.y, heading: 0.0 })
    }

    /// Positions visited so far, flattened `[x0, y0, x1, y1, …]`.
    pub fn trajectory(&self) -> Vec<f32> {
        self.trial.trajectory().iter().flat_map(|p| [p.x, p.y]).collect()
    }

    /// Cell centres of the last plan, flattened `[x0, y0, …]`, starting at the robot's cell.
    #[wasm_bindgen(js_name = plannedPath)]
    pub fn planned_path(&self) -> Vec<f32> {
        let grid = &self.trial.world().grid;
        self.trial.last_plan().path.iter().flat_map(|&c| {
            let p = grid.center(c);
            [p.x, p.y]
        }).collect()
    }

    /// The subgoals of the last plan: `[{ id, x, y, ps, rs, re, order, cells }]` (cell units;
    /// `order` is the place in the chosen visiting order, 0 = current target, or null).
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
            })
            .collect();
        to_js(&list)
    }

    /// The skeleton graph of the current observation: `{ nodes: [{ x, y, kind, class, degree,
    /// subgoalId, goalDistance }], edges: [[a, b, length]] }` (goal edges included; kind is
    /// "structural", "subgoal" or "goal"; lengths in cells).
    pub fn graph(&self) -> Result<JsValue, JsError> {
        let radius = self.trial.config().inflation_m / self.trial.world().resolution;
        let (_, g) = crate::graph::observe(&self.trial.partial().grid, self.trial.pose().position, self.trial.world().goal, radius);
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
        let edges: Vec<(usize, usize, f32)> = g.edges.iter().map(|e| (e.a, e.b, e.length)).collect();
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
pub fn generate_map(env: &str, seed: f64) -> Result<String, JsError> {
    let kind = EnvKind::parse(env).map_err(|e| JsError::new(&e.to_string()))?;
    let world = kind.generate(seed_from(seed)?).map_err(|e| JsError::new(&e.to_string()))?;
    Ok(map_json::to_json(&world, Encoding::Rle))
}

/// Checks a JSON map; returns nothing when it is valid, else throws the reason.
#[wasm_bindgen(js_name = validateMap)]
pub fn validate_map(map: &str) -> Result<(), JsError> {
    map_json::from_json(map, SimConfig::default().inflation_m).map(|_| ()).map_err(|e| JsError::new(&e.to_string()))
}

/// Names of the generators.
#[wasm_bindgen]
pub fn environments() -> Vec<String> {
    EnvKind::ALL.iter().map(|k| k.name().to_string()).collect()
}

/// Names of the planners.
#[wasm_bindgen]
pub fn planners() -> Vec<String> {
    PlannerKind::ALL.iter().map(|k| k.name().to_string()).collect()
}

/// Times every stage of every step of the trials of seeds `[seed_start, seed_end)`, like
/// `lsp-gnn bench --json`: `{ env, planner, steps, stages: { <stage>: { median_ms, p90_ms,
/// max_ms }, …, total }, trials_per_s }`.
#[wasm_bindgen]
pub fn bench(env: &str, planner: &str, seed_start: f64, seed_end: f64) -> Result<JsValue, JsError> {
    let kind = EnvKind::parse(env).map_err(|e| JsError::new(&e.to_string()))?;
    let planner = PlannerKind::parse(planner).map_err(|e| JsError::new(&e))?;
    let (a, b) = (seed_from(seed_start)?, seed_from(seed_end)?);
    if b <= a {
        return Err(JsError::new(&format!("bench: the seed range {a}..{b} is empty")));
    }
    let source = crate::eval::WorldSource::Generated(kind);
    let report = crate::eval::bench(&source, kind.name(), planner, a..b, kind.sim_config(), &Default::default())
        .map_err(|e| JsError::new(&e.to_string()))?;
    to_js(&report)
}

/// Bytes of the module's linear memory. Wasm memory only grows, so after a trial this is the
/// peak the trial needed (plus the module's static data).
#[wasm_bindgen(js_name = memoryBytes)]
pub fn memory_bytes() -> f64 {
    (core::arch::wasm32::memory_size(0) * 65536) as f64
}
