//! The line and marker layers on a 2D canvas (`drawOverlay`): the page's graph, route, subgoals,
//! trajectory, goal and robot, as `render::overlay` defines them, stroked through web-sys at the
//! canvas's resolution so that they keep their size at any zoom.

use crate::render::overlay::{scene_marks, thinned, Mark, Rgba, Scene, SceneSubgoal, View};
use crate::render::Layers;
use glam::Vec2;
use serde::Deserialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

#[derive(Deserialize)]
struct XY {
    x: f32,
    y: f32,
}

#[derive(Deserialize)]
struct RobotIn {
    x: f32,
    y: f32,
    heading: f32,
}

/// What `drawOverlay` reads besides the flat point arrays.
#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct SceneIn {
    layers: Option<Vec<String>>,
    robot: RobotIn,
    goal: XY,
    /// How many points of the trajectory to draw (all when absent).
    trajectory_length: Option<usize>,
    /// Pixels per cell, the pixel position of cell (0, 0), pixels per unit.
    view: Option<ViewIn>,
}

#[derive(Deserialize)]
struct ViewIn {
    scale: f32,
    x: f32,
    y: f32,
    unit: f32,
}

fn points(flat: &[f32]) -> Vec<Vec2> {
    flat.chunks_exact(2)
        .map(|p| Vec2::new(p[0], p[1]))
        .collect()
}

/// A 2D context of either kind of canvas.
enum Context {
    Canvas(web_sys::CanvasRenderingContext2d),
    Offscreen(web_sys::OffscreenCanvasRenderingContext2d),
}

macro_rules! both {
    ($self:expr, $c:ident => $call:expr) => {
        match $self {
            Context::Canvas($c) => $call,
            Context::Offscreen($c) => $call,
        }
    };
}

impl Context {
    fn of(value: &JsValue) -> Result<Self, JsError> {
        if let Some(c) = value.dyn_ref::<web_sys::CanvasRenderingContext2d>() {
            Ok(Context::Canvas(c.clone()))
        } else if let Some(c) = value.dyn_ref::<web_sys::OffscreenCanvasRenderingContext2d>() {
            Ok(Context::Offscreen(c.clone()))
        } else {
            Err(JsError::new(
                "drawOverlay needs a 2D context: canvas.getContext('2d') of a canvas or an OffscreenCanvas",
            ))
        }
    }

    fn colour(&self, [r, g, b, a]: Rgba, fill: bool) {
        let css = format!("rgba({r}, {g}, {b}, {})", a as f32 / 255.0);
        if fill {
            both!(self, c => c.set_fill_style_str(&css))
        } else {
            both!(self, c => c.set_stroke_style_str(&css))
        }
    }

    fn line_style(&self, width: f32, dash: &[f32]) -> Result<(), JsError> {
        let segments = js_sys::Array::new();
        for &d in dash {
            segments.push(&JsValue::from_f64(d as f64));
        }
        both!(self, c => {
            c.set_line_width(width as f64);
            c.set_line_join("round");
            c.set_line_dash(&segments)
        })
        .map_err(|_| JsError::new("the canvas refused the line dash"))
    }

    fn path(&self, f: impl FnOnce(&dyn Fn(Vec2, bool)), fill: bool) {
        both!(self, c => c.begin_path());
        f(&|p, start| {
            let (x, y) = (p.x as f64, p.y as f64);
            if start {
                both!(self, c => c.move_to(x, y))
            } else {
                both!(self, c => c.line_to(x, y))
            }
        });
        if fill {
            both!(self, c => c.fill())
        } else {
            both!(self, c => c.stroke())
        }
    }

    fn circle(&self, centre: Vec2, radius: f32) -> Result<(), JsError> {
        let (x, y, r) = (centre.x as f64, centre.y as f64, radius.max(0.0) as f64);
        both!(self, c => {
            c.move_to(x + r, y);
            c.arc(x, y, r, 0.0, std::f64::consts::TAU)
        })
        .map_err(|_| JsError::new("the canvas refused an arc"))
    }

    fn draw(&self, marks: &[Mark], view: &View) -> Result<(), JsError> {
        for mark in marks {
            match mark {
                Mark::Segments {
                    segments,
                    width,
                    colour,
                } => {
                    self.colour(*colour, false);
                    self.line_style(width * view.unit, &[])?;
                    self.path(
                        |to| {
                            for [a, b] in segments {
                                to(view.at(*a), true);
                                to(view.at(*b), false);
                            }
                        },
                        false,
                    );
                }
                Mark::Polyline {
                    points,
                    width,
                    colour,
                    dash,
                } => {
                    self.colour(*colour, false);
                    let dash: Vec<f32> = dash
                        .map(|d| d.map(|v| v * view.unit).to_vec())
                        .unwrap_or_default();
                    self.line_style(width * view.unit, &dash)?;
                    let screen = thinned(points, view);
                    self.path(
                        |to| {
                            for (k, &p) in screen.iter().enumerate() {
                                to(p, k == 0);
                            }
                        },
                        false,
                    );
                }
                Mark::Discs {
                    centres,
                    radius,
                    colour,
                } => {
                    self.colour(*colour, true);
                    both!(self, c => c.begin_path());
                    for &p in centres {
                        self.circle(view.at(p), radius * view.unit)?;
                    }
                    both!(self, c => c.fill());
                }
                Mark::Ring {
                    centre,
                    radius,
                    width,
                    colour,
                } => {
                    self.colour(*colour, false);
                    self.line_style(width * view.unit, &[])?;
                    both!(self, c => c.begin_path());
                    self.circle(view.at(*centre), radius * view.unit)?;
                    both!(self, c => c.stroke());
                }
                Mark::Tick {
                    from,
                    angle,
                    length,
                    width,
                    colour,
                } => {
                    self.colour(*colour, false);
                    self.line_style(width * view.unit, &[])?;
                    let a = view.at(*from);
                    let b = a + length * view.unit * Vec2::new(angle.cos(), angle.sin());
                    self.path(
                        |to| {
                            to(a, true);
                            to(b, false);
                        },
                        false,
                    );
                }
            }
        }
        Ok(())
    }
}

/// The flat arrays of a scene, each `[x, y, …]` in cells: the route, the trajectory, the
/// subgoals as `[x, y, ps, target (0 or 1)]` fours, the graph's edges as `[x0, y0, x1, y1]`
/// fours (goal edges left out) and its structural nodes as pairs.
struct FlatScene<'a> {
    route: &'a [f32],
    trajectory: &'a [f32],
    subgoals: &'a [f32],
    graph_edges: &'a [f32],
    graph_nodes: &'a [f32],
}

fn scene_of(flat: &FlatScene, input: &SceneIn) -> Result<Scene, JsError> {
    for (values, width, what) in [
        (flat.route, 2, "route"),
        (flat.trajectory, 2, "trajectory"),
        (flat.subgoals, 4, "subgoals"),
        (flat.graph_edges, 4, "graphEdges"),
        (flat.graph_nodes, 2, "graphNodes"),
    ] {
        if values.len() % width != 0 {
            return Err(JsError::new(&format!(
                "drawOverlay: {what} has {} numbers, not a multiple of {width}",
                values.len()
            )));
        }
    }
    let mut trajectory = points(flat.trajectory);
    if let Some(n) = input.trajectory_length {
        trajectory.truncate(n);
    }
    Ok(Scene {
        graph_edges: flat
            .graph_edges
            .chunks_exact(4)
            .map(|e| [Vec2::new(e[0], e[1]), Vec2::new(e[2], e[3])])
            .collect(),
        graph_nodes: points(flat.graph_nodes),
        route: points(flat.route),
        trajectory,
        subgoals: flat
            .subgoals
            .chunks_exact(4)
            .map(|s| SceneSubgoal {
                point: Vec2::new(s[0], s[1]),
                ps: s[2],
                target: s[3] != 0.0,
            })
            .collect(),
        goal: Vec2::new(input.goal.x, input.goal.y),
        robot: Vec2::new(input.robot.x, input.robot.y),
        heading: input.robot.heading,
    })
}

/// `scene` as [`FlatScene`]'s arrays, for `Session.overlayScene`.
pub(super) fn flat_scene(scene: &Scene) -> [Vec<f32>; 5] {
    let flat = |p: &[Vec2]| p.iter().flat_map(|p| [p.x, p.y]).collect::<Vec<f32>>();
    [
        flat(&scene.route),
        flat(&scene.trajectory),
        scene
            .subgoals
            .iter()
            .flat_map(|s| [s.point.x, s.point.y, s.ps, s.target as u8 as f32])
            .collect(),
        scene
            .graph_edges
            .iter()
            .flat_map(|[a, b]| [a.x, a.y, b.x, b.y])
            .collect(),
        flat(&scene.graph_nodes),
    ]
}

/// Draws the line and marker layers of one step onto `context` (a 2D context of a canvas or an
/// OffscreenCanvas). The geometry comes as flat cell coordinates (`Session.overlayScene` makes
/// them): `route` and `trajectory` `[x, y]` pairs, `subgoals` `[x, y, ps, target]` fours,
/// `graphEdges` `[x0, y0, x1, y1]` fours, `graphNodes` pairs; `scene` is `{ layers?, robot: { x, y,
/// heading }, goal: { x, y }, trajectoryLength?, view: { scale, x, y, unit } }` — a cell point p
/// lands at `p · scale + (x, y)` pixels, a size of one unit (a screen pixel on the page's large
/// panel) is `unit` pixels.
#[wasm_bindgen(js_name = drawOverlay)]
#[allow(clippy::too_many_arguments)]
pub fn draw_overlay(
    context: JsValue,
    route: &[f32],
    trajectory: &[f32],
    subgoals: &[f32],
    graph_edges: &[f32],
    graph_nodes: &[f32],
    #[wasm_bindgen(unchecked_param_type = "object")] scene: JsValue,
) -> Result<(), JsError> {
    let context = Context::of(&context)?;
    let input: SceneIn = serde_wasm_bindgen::from_value(scene).map_err(|e| {
        let message = e.to_string();
        JsError::new(&format!(
            "drawOverlay: scene: {}",
            message.trim_start_matches("Error: ")
        ))
    })?;
    let layers = match &input.layers {
        Some(names) => {
            Layers::from_names(names.iter().map(String::as_str)).map_err(|e| JsError::new(&e))?
        }
        None => Layers::ALL,
    };
    let Some(v) = &input.view else {
        return Err(JsError::new(
            "drawOverlay: the scene has no view ({ scale, x, y, unit })",
        ));
    };
    if ![v.scale, v.x, v.y, v.unit].iter().all(|f| f.is_finite()) || v.scale <= 0.0 {
        return Err(JsError::new(
            "drawOverlay: view needs finite scale > 0, x, y and unit",
        ));
    }
    let view = View {
        scale: v.scale,
        offset: Vec2::new(v.x, v.y),
        unit: v.unit,
    };
    let flat = FlatScene {
        route,
        trajectory,
        subgoals,
        graph_edges,
        graph_nodes,
    };
    let scene = scene_of(&flat, &input)?;
    context.draw(&scene_marks(&scene, &layers), &view)?;
    both!(&context, c => c.set_line_dash(&js_sys::Array::new()))
        .map_err(|_| JsError::new("the canvas refused the line dash"))
}
