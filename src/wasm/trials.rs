//! One trial of one planner on one world, stepped from JavaScript (`Session`), and the views
//! it returns (statistics, subgoals, the graph).

use super::errors::{
    bytes, config_from, decimal, optional_bytes, optional_text, seed_from, text, to_js,
};
use crate::env::map_json::{self, Encoding};
use crate::env::{EnvKind, World};
use crate::estimate::learned::{LearnedEstimator, ModelKind};
use crate::estimate::models::embedded;
use crate::plan::{Models, PlannerKind};
use crate::sim::SimConfig;
use crate::trial::Trial;
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// The models of a learned planner given `model` bytes (none: the embedded ones).
fn models_for(planner: PlannerKind, model: Option<Vec<u8>>) -> Result<Models, JsError> {
    let Some(model) = model else {
        return Ok(Models::default());
    };
    let bytes: std::sync::Arc<[u8]> = model.into();
    match planner {
        PlannerKind::LspGnn => Ok(Models {
            gnn: Some(bytes),
            ..Models::default()
        }),
        PlannerKind::LspLocal => Ok(Models {
            local: Some(bytes),
            ..Models::default()
        }),
        other => Err(JsError::new(&format!(
            "planner {} takes no model (give lsp-gnn or lsp-local)",
            other.name()
        ))),
    }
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
pub(super) struct Point {
    pub(super) x: f32,
    pub(super) y: f32,
    pub(super) heading: f32,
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
    /// `{ ps, rs, re }` of the second opinion, when one was asked for.
    second: Option<crate::estimate::SubgoalProperties>,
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

/// [`crate::plan::Explanation`] as JavaScript sees it: infinite costs become `null`.
#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct ExplanationView {
    order: Vec<u32>,
    expected_cost: Option<f64>,
    reason: crate::plan::ChoiceReason,
    switch_margin: f64,
    optimistic_margin: f64,
    alternatives: Vec<AlternativeView>,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct AlternativeView {
    first: u32,
    expected_cost: Option<f64>,
    order: Vec<u32>,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl From<crate::plan::Explanation> for ExplanationView {
    fn from(e: crate::plan::Explanation) -> Self {
        Self {
            order: e.order,
            expected_cost: finite(e.expected_cost),
            reason: e.reason,
            switch_margin: e.switch_margin,
            optimistic_margin: e.optimistic_margin,
            alternatives: e
                .alternatives
                .into_iter()
                .map(|a| AlternativeView {
                    first: a.first,
                    expected_cost: finite(a.expected_cost),
                    order: a.order,
                })
                .collect(),
        }
    }
}

/// `scale` (a whole number 1–32) and `layers` (an array of layer names, or undefined for all).
pub(super) fn render_options(
    scale: f64,
    layers: JsValue,
) -> Result<(usize, crate::render::Layers), JsError> {
    if !(scale.fract() == 0.0 && (1.0..=32.0).contains(&scale)) {
        return Err(JsError::new(&format!(
            "scale {scale} is not a whole number from 1 to 32"
        )));
    }
    let layers = if layers.is_undefined() || layers.is_null() {
        crate::render::Layers::ALL
    } else {
        let names: Vec<String> = serde_wasm_bindgen::from_value(layers)
            .map_err(|_| JsError::new("layers must be an array of layer names"))?;
        crate::render::Layers::from_names(names.iter().map(String::as_str))
            .map_err(|e| JsError::new(&e))?
    };
    Ok((scale as usize, layers))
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
    /// The environment whose models the learned planners use, when known.
    env: Option<EnvKind>,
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
        Ok(Session { trial, env: kind })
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
        Ok(Session {
            trial,
            env: Some(kind),
        })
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
        Ok(Session { trial, env })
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

    /// Row-major indices of the cells the last observation revealed (after the last step that
    /// moved; at the start, the first scan): `partialMap()` is the union of these over the
    /// steps, so a caller can keep every step's map from them alone. Their codes are the
    /// true map's, with its outside (0) seen as wall (1).
    #[wasm_bindgen(js_name = revealedCells)]
    pub fn revealed_cells(&self) -> Vec<u32> {
        self.trial
            .partial()
            .newly_revealed
            .iter()
            .map(|&c| c as u32)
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
                second: v.second_opinion,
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

    /// The skeleton graph: for LSP-GNN the one its model read at the last plan (free: kept from
    /// the estimate), for the other planners the graph of the current observation (computed):
    /// `{ nodes: [{ x, y, kind, class, degree, subgoalId, goalDistance }], edges: [[a, b,
    /// length]] }` (goal edges included; kind is "structural", "subgoal" or "goal"; lengths in
    /// cells).
    pub fn graph(&self) -> Result<JsValue, JsError> {
        let radius = self.trial.config().inflation_m / self.trial.world().resolution;
        let observed;
        let g = match self.trial.planner_graph() {
            Some(g) => g,
            None => {
                observed = crate::graph::observe(
                    &self.trial.partial().grid,
                    self.trial.pose().position,
                    self.trial.world().goal,
                    radius,
                )
                .1;
                &observed
            }
        };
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

    /// What `drawOverlay` draws at the current step, as flat cell coordinates (Float32Arrays):
    /// `{ route, trajectory, subgoals: [x, y, ps, target]…, graphEdges: [x0, y0, x1, y1]…,
    /// graphNodes, robot: { x, y, heading }, goal: { x, y } }`; the graph (LSP-GNN's own, else
    /// the current observation's, computed) only with `graph`, else empty.
    #[wasm_bindgen(js_name = overlayScene)]
    pub fn overlay_scene(&self, graph: bool) -> Result<JsValue, JsError> {
        let scene = crate::render::trial_scene(&self.trial, graph);
        let [route, trajectory, subgoals, graph_edges, graph_nodes] =
            super::overlay::flat_scene(&scene);
        let out = js_sys::Object::new();
        let set = |key: &str, value: &JsValue| {
            js_sys::Reflect::set(&out, &JsValue::from_str(key), value)
                .map(|_| ())
                .map_err(|_| JsError::new("overlayScene: could not build the result"))
        };
        for (key, values) in [
            ("route", route),
            ("trajectory", trajectory),
            ("subgoals", subgoals),
            ("graphEdges", graph_edges),
            ("graphNodes", graph_nodes),
        ] {
            set(key, &js_sys::Float32Array::from(&values[..]).into())?;
        }
        set("robot", &self.robot()?)?;
        set("goal", &self.goal()?)?;
        Ok(out.into())
    }

    /// Why the planner chose its current target, for the LSP planners (null for the others
    /// and on steps without subgoals): `{ order, expectedCost, reason, switchMargin,
    /// optimisticMargin, alternatives: [{ first, expectedCost, order }] }` — subgoal ids,
    /// expected costs by paper Eq. 2 in cells (`null` when infinite), `reason` one of
    /// "cheapest", "kept-nothing-new", "kept-within-margin", "optimistic-within-margin",
    /// "nearest-fallback"; alternatives cheapest first, one per searched
    /// subgoal (the best order starting there).
    pub fn explanation(&self) -> Result<JsValue, JsError> {
        match self.trial.explanation() {
            None => Ok(JsValue::NULL),
            Some(e) => to_js(&ExplanationView::from(e)),
        }
    }

    /// From the next step on, `planner`'s model (`"lsp-local"` or `"lsp-gnn"`, the embedded one
    /// of this session's environment) also predicts this planner's subgoals at the same
    /// observation; `subgoals()` then gives its `{ ps, rs, re }` as `second`. For comparing the
    /// two learned planners on the same subgoals; the plan does not use it.
    #[wasm_bindgen(js_name = compareWith)]
    pub fn compare_with(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "string")] planner: JsValue,
    ) -> Result<(), JsError> {
        let planner = text(&planner, "planner")?;
        let kind = match PlannerKind::parse(&planner).map_err(|e| JsError::new(&e))? {
            PlannerKind::LspGnn => ModelKind::Gnn,
            PlannerKind::LspLocal => ModelKind::Local,
            other => {
                return Err(JsError::new(&format!(
                    "compareWith takes a learned planner (lsp-gnn or lsp-local), not {}",
                    other.name()
                )))
            }
        };
        let env = self.env.ok_or_else(|| {
            JsError::new("compareWith needs the environment the map is like (give env when creating the session)")
        })?;
        let bytes = embedded(env, kind).ok_or_else(|| {
            JsError::new(&format!(
                "no {planner} model for {} is embedded",
                env.name()
            ))
        })?;
        let estimator = LearnedEstimator::from_bytes(kind, bytes)
            .map_err(|e| JsError::new(&format!("{planner} model: {e}")))?;
        self.trial
            .set_second_opinion(Box::new(estimator))
            .map_err(|e| JsError::new(&e))
    }

    /// The trial drawn by the library's renderer (`render::render_layers`, the CLI's), `scale`
    /// pixels per cell (1–32), with `layers` (names: truth, partial, frontiers, subgoals, graph,
    /// route, trajectory; undefined: all): RGBA bytes, `width · scale` pixels per row.
    pub fn render(
        &self,
        scale: f64,
        #[wasm_bindgen(unchecked_param_type = "string[] | undefined")] layers: JsValue,
    ) -> Result<Vec<u8>, JsError> {
        let (scale, layers) = render_options(scale, layers)?;
        Ok(crate::render::render_layers(&self.trial, scale, &layers).rgba)
    }

    /// Draws the trial as [`Session::render`] does into a 2D context (a canvas's or an
    /// `OffscreenCanvas`'s) at its top-left corner; the canvas should be `width · scale` by
    /// `height · scale` pixels.
    pub fn draw(
        &self,
        #[wasm_bindgen(
            unchecked_param_type = "CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D"
        )]
        context: JsValue,
        scale: f64,
        #[wasm_bindgen(unchecked_param_type = "string[] | undefined")] layers: JsValue,
    ) -> Result<(), JsError> {
        let (scale, layers) = render_options(scale, layers)?;
        let image = crate::render::render_layers(&self.trial, scale, &layers);
        super::images::put_pixels(&context, &image.rgba, image.width, None)
    }

    /// The world in the JSON map format.
    #[wasm_bindgen(js_name = mapJson)]
    pub fn map_json(&self) -> String {
        map_json::to_json(self.trial.world(), Encoding::Rle)
    }
}
