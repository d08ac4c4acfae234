//! Pictures of trials, the one renderer behind the CLI's PNGs, `Session.render` / `draw` and the
//! package's `trial.draw(canvas)`: the page's layers (the true map faint where the robot never
//! looked, what it observed, frontiers, subgoals by ps, the graph, the route, the trajectory,
//! goal and robot) as RGBA pixels or a PNG file.

pub mod overlay;

use crate::env::{Cell, SemanticClass};
use crate::grid::Grid;
use glam::Vec2;
use overlay::{scene_marks, Scene, SceneSubgoal, View};

/// The display colour of a cell (RGB), shared with the page's palette in `www/`.
pub fn cell_colour(cell: Cell) -> [u8; 3] {
    match cell {
        Cell::Unknown => [24, 24, 30],
        Cell::Wall => [60, 60, 70],
        Cell::Free(SemanticClass::Hallway) => [236, 236, 228],
        Cell::Free(SemanticClass::Room) => [214, 200, 160],
        Cell::Free(SemanticClass::Red) => [226, 92, 80],
        Cell::Free(SemanticClass::Blue) => [82, 128, 226],
        Cell::Free(SemanticClass::Door) => [196, 120, 60],
    }
}

/// A grid in its semantic colours, `scale` pixels per cell.
pub fn render_grid(grid: &Grid<Cell>, scale: usize) -> Image {
    let scale = scale.clamp(1, 32);
    let (w, h) = (grid.width() * scale, grid.height() * scale);
    let mut image = Image {
        width: w,
        height: h,
        rgba: vec![0; 4 * w * h],
    };
    for (i, &cell) in grid.cells().iter().enumerate() {
        let (x, y) = grid.coords(i);
        for py in 0..scale {
            for px in 0..scale {
                image.put(
                    (x * scale + px) as i64,
                    (y * scale + py) as i64,
                    cell_colour(cell),
                );
            }
        }
    }
    image
}

/// An RGBA image.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Pixels per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// RGBA bytes, row-major.
    pub rgba: Vec<u8>,
}

impl Image {
    fn put(&mut self, x: i64, y: i64, rgb: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 4 * (y as usize * self.width + x as usize);
            self.rgba[i..i + 3].copy_from_slice(&rgb);
            self.rgba[i + 3] = 255;
        }
    }

    fn disc(&mut self, centre: Vec2, radius: f32, rgb: [u8; 3]) {
        let r = radius.ceil() as i64;
        let (cx, cy) = (centre.x.floor() as i64, centre.y.floor() as i64);
        for dy in -r..=r {
            for dx in -r..=r {
                if ((dx * dx + dy * dy) as f32) <= radius * radius {
                    self.put(cx + dx, cy + dy, rgb);
                }
            }
        }
    }

    /// Encodes the image as PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, png::EncodingError> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width as u32, self.height as u32);
            encoder.set_color(png::ColorType::Rgba);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header()?;
            writer.write_image_data(&self.rgba)?;
        }
        Ok(out)
    }
}

fn faint(rgb: [u8; 3]) -> [u8; 3] {
    rgb.map(|c| ((c as u16 + 2 * 150) / 3) as u8)
}

/// The layers of a trial's picture, as the page names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    /// The true map, faint where the robot has not looked (else unknown is dark).
    pub truth: bool,
    /// The robot's partial map in full colour.
    pub partial: bool,
    /// The frontier cells behind the last plan's subgoals.
    pub frontiers: bool,
    /// The subgoals, coloured by predicted `ps` (red 0 … green 1), the target larger.
    pub subgoals: bool,
    /// The skeleton graph (LSP-GNN's own, else the current observation's).
    pub graph: bool,
    /// The last plan's route.
    pub route: bool,
    /// Where the robot has been.
    pub trajectory: bool,
}

impl Layers {
    /// Every layer.
    pub const ALL: Layers = Layers {
        truth: true,
        partial: true,
        frontiers: true,
        subgoals: true,
        graph: true,
        route: true,
        trajectory: true,
    };
    /// The layer names.
    pub const NAMES: [&'static str; 7] = [
        "truth",
        "partial",
        "frontiers",
        "subgoals",
        "graph",
        "route",
        "trajectory",
    ];

    /// The layers named in `names` (an error naming an unknown one).
    pub fn from_names<'a>(names: impl IntoIterator<Item = &'a str>) -> Result<Layers, String> {
        let mut layers = Layers {
            truth: false,
            partial: false,
            frontiers: false,
            subgoals: false,
            graph: false,
            route: false,
            trajectory: false,
        };
        for name in names {
            let flag = match name {
                "truth" => &mut layers.truth,
                "partial" => &mut layers.partial,
                "frontiers" => &mut layers.frontiers,
                "subgoals" => &mut layers.subgoals,
                "graph" => &mut layers.graph,
                "route" => &mut layers.route,
                "trajectory" => &mut layers.trajectory,
                other => {
                    return Err(format!(
                        "unknown layer \"{other}\" (layers: {})",
                        Layers::NAMES.join(", ")
                    ))
                }
            };
            *flag = true;
        }
        Ok(layers)
    }
}

/// The colour of a subgoal with success probability `ps`: red (0) … green (1), as on the page.
pub fn ps_colour(ps: f32) -> [u8; 3] {
    let ps = ps.clamp(0.0, 1.0);
    [
        (220.0 * (1.0 - ps)).round() as u8,
        (60.0 + 140.0 * ps).round() as u8,
        60,
    ]
}

/// Frontier cells on the page and in pictures.
pub const FRONTIER_COLOUR: [u8; 3] = [255, 150, 0];
/// The robot.
pub const ROBOT_COLOUR: [u8; 3] = [11, 93, 42];
/// The goal.
pub const GOAL_COLOUR: [u8; 3] = [200, 40, 200];

/// A trial as the page shows it, `scale` pixels per cell, with the chosen `layers`: the map, the
/// frontier, the route, the trajectory, the graph, the subgoals, the goal and the robot, in that
/// order (later ones on top).
pub fn render_layers(trial: &crate::trial::Trial, scale: usize, layers: &Layers) -> Image {
    let scale = scale.clamp(1, 32);
    let world = trial.world();
    let partial = &trial.partial().grid;
    let (w, h) = (world.grid.width() * scale, world.grid.height() * scale);
    let mut image = Image {
        width: w,
        height: h,
        rgba: vec![0; 4 * w * h],
    };
    let fill = |image: &mut Image, i: usize, rgb: [u8; 3]| {
        let (x, y) = world.grid.coords(i);
        for py in 0..scale {
            for px in 0..scale {
                image.put((x * scale + px) as i64, (y * scale + py) as i64, rgb);
            }
        }
    };
    for i in 0..world.grid.len() {
        let seen = partial[i].is_known().then_some(partial[i]);
        fill(&mut image, i, map_colour(seen, world.grid[i], layers));
    }
    if layers.frontiers {
        for view in trial.subgoals() {
            for &c in &view.subgoal.cells {
                fill(&mut image, c, FRONTIER_COLOUR);
            }
        }
    }
    let marks = scene_marks(&trial_scene(trial, layers.graph), layers);
    // A unit is 0.22 cell: a subgoal 1.1 cells across the radius, the trajectory 0.66 cell wide.
    let view = View {
        scale: scale as f32,
        offset: Vec2::ZERO,
        unit: scale as f32 * 0.22,
    };
    image.draw_marks(&marks, &view);
    image
}

/// The line and marker layers' contents at the trial's current step: with `with_graph`, LSP-GNN's
/// own graph (else the current observation's, computed); the last plan's route, the trajectory,
/// the subgoals with their predicted ps, the goal and the robot.
pub fn trial_scene(trial: &crate::trial::Trial, with_graph: bool) -> Scene {
    let world = trial.world();
    let observed;
    let graph = match (with_graph, trial.planner_graph()) {
        (false, _) => None,
        (true, Some(g)) => Some(g),
        (true, None) => {
            let radius = trial.config().inflation_m / world.resolution;
            observed = crate::graph::observe(
                &trial.partial().grid,
                trial.pose().position,
                world.goal,
                radius,
            )
            .1;
            Some(&observed)
        }
    };
    let (graph_edges, graph_nodes) = graph.map_or((Vec::new(), Vec::new()), |graph| {
        let goal_node = graph.goal_node();
        (
            graph
                .edges
                .iter()
                .filter(|e| e.a != goal_node && e.b != goal_node)
                .map(|e| [graph.nodes[e.a].position, graph.nodes[e.b].position])
                .collect(),
            graph
                .nodes
                .iter()
                .filter(|n| n.kind == crate::graph::NodeKind::Structural)
                .map(|n| n.position)
                .collect(),
        )
    });
    Scene {
        graph_edges,
        graph_nodes,
        route: trial
            .last_plan()
            .path
            .iter()
            .map(|&c| world.grid.center(c))
            .collect(),
        trajectory: trial.trajectory().to_vec(),
        subgoals: trial
            .subgoals()
            .iter()
            .map(|v| SceneSubgoal {
                point: v.subgoal.point,
                ps: v.properties.ps,
                target: v.order == Some(0),
            })
            .collect(),
        goal: world.goal,
        robot: trial.pose().position,
        heading: trial.pose().heading,
    }
}

/// A map cell's colour: as observed (`seen`) with the partial layer, else the true map washed
/// out with the truth layer, else unknown.
fn map_colour(seen: Option<Cell>, truth: Cell, layers: &Layers) -> [u8; 3] {
    match seen {
        Some(cell) if layers.partial => cell_colour(cell),
        _ if layers.truth => faint(cell_colour(truth)),
        _ => cell_colour(Cell::Unknown),
    }
}

/// Step numbers of cells never revealed.
const NEVER: u32 = u32::MAX;

/// The map layers (truth, partial, frontiers) of a trial at any recorded step, one pixel per
/// cell, kept between paints: going from one step to another repaints only the cells first seen
/// between them and the two frontiers, so a step costs what it revealed, not the floor's size.
/// The page's panels and timeline draw with it; the pixels equal [`render_layers`]' map at
/// scale 1.
pub struct MapImage {
    width: usize,
    truth: Vec<Cell>,
    /// The step at which each cell was first revealed ([`NEVER`] if not yet).
    revealed_at: Vec<u32>,
    /// Per recorded step, the cells first revealed at it.
    first_seen: Vec<Vec<u32>>,
    rgba: Vec<u8>,
    /// Whether each cell is in the frontier of the last paint.
    in_frontier: Vec<bool>,
    painted: Option<Painted>,
}

struct Painted {
    layers: (bool, bool, bool),
    step: usize,
    frontier: Vec<usize>,
}

/// The pixels a paint changed: `x, y, width, height`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    /// Left column.
    pub x: usize,
    /// Top row.
    pub y: usize,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

impl Rect {
    /// The smallest rectangle holding both.
    pub fn union(self, other: Rect) -> Rect {
        let (x0, y0) = (self.x.min(other.x), self.y.min(other.y));
        let x1 = (self.x + self.width).max(other.x + other.width);
        let y1 = (self.y + self.height).max(other.y + other.height);
        Rect {
            x: x0,
            y: y0,
            width: x1 - x0,
            height: y1 - y0,
        }
    }
}

impl MapImage {
    /// The image of `truth` before any step is recorded.
    pub fn new(truth: &Grid<Cell>) -> Self {
        let n = truth.len();
        Self {
            width: truth.width(),
            truth: truth.cells().to_vec(),
            revealed_at: vec![NEVER; n],
            first_seen: Vec::new(),
            rgba: vec![0; 4 * n],
            in_frontier: vec![false; n],
            painted: None,
        }
    }

    /// Pixels per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.truth.len() / self.width.max(1)
    }

    /// Steps recorded so far.
    pub fn steps(&self) -> usize {
        self.first_seen.len()
    }

    /// Records the next step (number [`MapImage::steps`]): the cells its observation revealed.
    pub fn record(&mut self, revealed: &[usize]) -> Result<(), String> {
        let n = self.truth.len();
        if let Some(&bad) = revealed.iter().find(|&&c| c >= n) {
            return Err(format!("revealed cell {bad} is outside the {n}-cell map"));
        }
        let step = self.first_seen.len() as u32;
        let mut first = Vec::new();
        for &c in revealed {
            if self.revealed_at[c] == NEVER {
                self.revealed_at[c] = step;
                first.push(c as u32);
            }
        }
        self.first_seen.push(first);
        Ok(())
    }

    /// Paints the map at recorded `step` with `layers` and the `frontier` cells of that step;
    /// returns the bounding box of the pixels that changed (none: nothing did).
    pub fn paint(
        &mut self,
        step: usize,
        layers: &Layers,
        frontier: &[usize],
    ) -> Result<Option<Rect>, String> {
        let n = self.truth.len();
        if step >= self.first_seen.len() {
            return Err(format!(
                "step {step} is not recorded ({} steps are)",
                self.first_seen.len()
            ));
        }
        if let Some(&bad) = frontier.iter().find(|&&c| c >= n) {
            return Err(format!("frontier cell {bad} is outside the {n}-cell map"));
        }
        let key = (layers.truth, layers.partial, layers.frontiers);
        let frontier: Vec<usize> = if layers.frontiers {
            frontier.to_vec()
        } else {
            Vec::new()
        };
        let last = self.painted.take();
        if let Some(last) = &last {
            for &c in &last.frontier {
                self.in_frontier[c] = false;
            }
        }
        for &c in &frontier {
            self.in_frontier[c] = true;
        }
        let mut changed = Changed::default();
        match last {
            Some(last) if last.layers == key => {
                if layers.partial {
                    let (from, to) = (last.step.min(step), last.step.max(step));
                    for t in from + 1..=to {
                        for k in 0..self.first_seen[t].len() {
                            let c = self.first_seen[t][k] as usize;
                            self.paint_cell(c, step, layers, &mut changed);
                        }
                    }
                }
                for &c in &last.frontier {
                    self.paint_cell(c, step, layers, &mut changed);
                }
                for &c in &frontier {
                    self.paint_cell(c, step, layers, &mut changed);
                }
            }
            _ => {
                for c in 0..n {
                    self.paint_cell(c, step, layers, &mut changed);
                }
            }
        }
        self.painted = Some(Painted {
            layers: key,
            step,
            frontier,
        });
        Ok(changed.rect())
    }

    /// RGBA bytes, row-major, one pixel per cell.
    pub fn rgba(&self) -> &[u8] {
        &self.rgba
    }

    fn paint_cell(&mut self, c: usize, step: usize, layers: &Layers, changed: &mut Changed) {
        let rgb = if self.in_frontier[c] {
            FRONTIER_COLOUR
        } else {
            let truth = self.truth[c];
            let seen = (self.revealed_at[c] as usize <= step && truth.is_known()).then_some(truth);
            map_colour(seen, truth, layers)
        };
        self.put(c, rgb, changed);
    }

    fn put(&mut self, c: usize, rgb: [u8; 3], changed: &mut Changed) {
        let pixel = [rgb[0], rgb[1], rgb[2], 255];
        if self.rgba[4 * c..4 * c + 4] != pixel {
            self.rgba[4 * c..4 * c + 4].copy_from_slice(&pixel);
            changed.include(c % self.width, c / self.width);
        }
    }
}

/// The bounding box of the pixels painted.
#[derive(Default)]
struct Changed {
    bounds: Option<(usize, usize, usize, usize)>,
}

impl Changed {
    fn include(&mut self, x: usize, y: usize) {
        self.bounds = Some(match self.bounds {
            None => (x, y, x, y),
            Some((x0, y0, x1, y1)) => (x0.min(x), y0.min(y), x1.max(x), y1.max(y)),
        });
    }

    fn rect(&self) -> Option<Rect> {
        self.bounds.map(|(x0, y0, x1, y1)| Rect {
            x: x0,
            y: y0,
            width: x1 - x0 + 1,
            height: y1 - y0 + 1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::EnvKind;

    #[test]
    fn the_kept_map_image_equals_a_fresh_paint_and_the_renderer_at_every_step() {
        use crate::plan::PlannerKind;
        use crate::trial::Trial;
        let env = EnvKind::ParallelHallway;
        let mut trial = Trial::in_env(
            env.generate(5).unwrap(),
            PlannerKind::LspGnn,
            env.sim_config(),
            Some(env),
        )
        .unwrap();
        let known: Vec<usize> = (0..trial.partial().grid.len())
            .filter(|&c| trial.partial().grid[c].is_known())
            .collect();
        let mut revealed = vec![known];
        let mut frontiers = vec![Vec::new()];
        let mut renders = vec![render_layers(&trial, 1, &MAP_ONLY)];
        let mut near = vec![vec![trial.pose().position]];
        for _ in 0..40 {
            trial.step();
            revealed.push(trial.partial().newly_revealed.clone());
            let frontier = trial
                .subgoals()
                .iter()
                .flat_map(|v| v.subgoal.cells.clone())
                .collect();
            frontiers.push(frontier);
            renders.push(render_layers(&trial, 1, &MAP_ONLY));
            near.push(vec![trial.pose().position]);
        }
        let goal = trial.world().goal;
        let mut kept = MapImage::new(&trial.world().grid);
        for r in &revealed {
            kept.record(r).unwrap();
        }
        // Forward, then jumps back and forth, as the page's timeline does.
        let visits = (0..revealed.len()).chain([3, 37, 0, 20, 19, 40, 1]);
        for step in visits {
            kept.paint(step, &MAP_ONLY, &frontiers[step]).unwrap();
            let mut fresh = MapImage::new(&trial.world().grid);
            for r in &revealed {
                fresh.record(r).unwrap();
            }
            fresh.paint(step, &MAP_ONLY, &frontiers[step]).unwrap();
            assert!(
                kept.rgba() == fresh.rgba(),
                "step {step}: kept image differs from a fresh paint"
            );
            // The renderer's picture of the same step, but for the goal and robot markers on top.
            let width = kept.width();
            for c in 0..trial.world().grid.len() {
                let p = Vec2::new((c % width) as f32 + 0.5, (c / width) as f32 + 0.5);
                if p.distance(goal) < 3.0 || near[step].iter().any(|&r| p.distance(r) < 3.0) {
                    continue;
                }
                assert_eq!(
                    kept.rgba()[4 * c..4 * c + 4],
                    renders[step].rgba[4 * c..4 * c + 4],
                    "step {step}, cell {c}"
                );
            }
        }
        assert_eq!(
            kept.paint(1, &MAP_ONLY, &frontiers[1]).unwrap(),
            None,
            "a repaint changes nothing"
        );
        let a = Rect {
            x: 2,
            y: 5,
            width: 3,
            height: 1,
        };
        let b = Rect {
            x: 0,
            y: 6,
            width: 1,
            height: 4,
        };
        assert_eq!(
            a.union(b),
            Rect {
                x: 0,
                y: 5,
                width: 5,
                height: 5
            }
        );
        // A change of layers repaints everything; bad input is an error.
        let without_truth = Layers {
            truth: false,
            ..MAP_ONLY
        };
        let all = kept
            .paint(5, &without_truth, &frontiers[5])
            .unwrap()
            .unwrap();
        assert_eq!((all.width, all.height), (kept.width(), kept.height()));
        assert!(kept
            .paint(41, &MAP_ONLY, &[])
            .unwrap_err()
            .contains("step 41"));
        assert!(kept.record(&[usize::MAX]).unwrap_err().contains("outside"));
    }

    const MAP_ONLY: Layers = Layers {
        truth: true,
        partial: true,
        frontiers: true,
        subgoals: false,
        graph: false,
        route: false,
        trajectory: false,
    };

    #[test]
    fn each_layer_paints_what_it_names_and_nothing_when_off() {
        use crate::plan::PlannerKind;
        use crate::trial::Trial;
        let world = EnvKind::ParallelHallway.generate(3).unwrap();
        let config = EnvKind::ParallelHallway.sim_config();
        let mut trial = Trial::in_env(
            world,
            PlannerKind::LspGnn,
            config,
            Some(EnvKind::ParallelHallway),
        )
        .unwrap();
        for _ in 0..12 {
            trial.step();
        }
        let scale = 3;
        let pixel = |image: &Image, cell: usize| {
            let (x, y) = trial.world().grid.coords(cell);
            let i = 4 * ((y * scale + 1) * image.width + x * scale + 1);
            [image.rgba[i], image.rgba[i + 1], image.rgba[i + 2]]
        };
        let map_only = Layers::from_names(["truth", "partial"]).unwrap();
        let with_frontiers = Layers::from_names(["truth", "partial", "frontiers"]).unwrap();
        let (plain, frontiers) = (
            render_layers(&trial, scale, &map_only),
            render_layers(&trial, scale, &with_frontiers),
        );
        assert_eq!(plain.width, trial.world().grid.width() * scale);
        let partial = &trial.partial().grid;
        let cells: Vec<usize> = trial
            .subgoals()
            .iter()
            .flat_map(|v| v.subgoal.cells.iter().copied())
            .collect();
        assert!(!cells.is_empty(), "frontiers after 12 steps");
        for &c in &cells {
            assert_eq!(pixel(&frontiers, c), FRONTIER_COLOUR, "frontier cell {c}");
            let under = if partial[c].is_known() {
                cell_colour(partial[c])
            } else {
                faint(cell_colour(trial.world().grid[c]))
            };
            assert_eq!(pixel(&plain, c), under, "cell {c} without the layer");
        }
        // A cell never seen: faint truth with the truth layer, dark without it.
        let unseen = (0..partial.len())
            .find(|&i| !partial[i].is_known() && trial.world().grid[i].is_free())
            .unwrap();
        assert_eq!(
            pixel(&plain, unseen),
            faint(cell_colour(trial.world().grid[unseen]))
        );
        let dark = render_layers(&trial, scale, &Layers::from_names(["partial"]).unwrap());
        assert_eq!(pixel(&dark, unseen), cell_colour(Cell::Unknown));
        // The robot is on top of everything (sampled behind its white heading tick).
        let all = render_layers(&trial, scale, &Layers::ALL);
        let pose = trial.pose();
        let behind =
            pose.position * scale as f32 - 2.5 * Vec2::new(pose.heading.cos(), pose.heading.sin());
        let i = 4 * (behind.y as usize * all.width + behind.x as usize);
        assert_eq!(all.rgba[i..i + 3], ROBOT_COLOUR);
        assert!(Layers::from_names(["truth", "fog"])
            .unwrap_err()
            .contains("unknown layer \"fog\""));
    }

    #[test]
    fn observed_cells_are_full_colour_the_rest_faint_and_png_decodes() {
        use crate::plan::PlannerKind;
        use crate::trial::Trial;
        let world = EnvKind::JIntersection.generate(0).unwrap();
        let trial = Trial::new(
            world,
            PlannerKind::Optimistic,
            EnvKind::JIntersection.sim_config(),
        )
        .unwrap();
        let layers = Layers::from_names(["truth", "partial"]).unwrap();
        let image = render_layers(&trial, 2, &layers);
        let (grid, partial) = (&trial.world().grid, &trial.partial().grid);
        let pixel = |i: usize| {
            let (x, y) = grid.coords(i);
            let k = 4 * (2 * y * image.width + 2 * x);
            [image.rgba[k], image.rgba[k + 1], image.rgba[k + 2]]
        };
        let seen = (0..grid.len()).find(|&i| partial[i].is_known()).unwrap();
        let unseen = (0..grid.len()).find(|&i| !partial[i].is_known()).unwrap();
        assert_eq!(pixel(seen), cell_colour(partial[seen]));
        assert_eq!(pixel(unseen), faint(cell_colour(grid[unseen])));
        let png = image.to_png().unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(png));
        let reader = decoder.read_info().unwrap();
        assert_eq!(reader.info().width as usize, image.width);
    }
}
