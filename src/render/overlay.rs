//! The line and marker layers of a trial's picture — graph, route, subgoals, trajectory, goal and
//! robot — as [`Mark`]s: positions in cells, sizes in *units* (a screen pixel on the page, a
//! fraction of a cell in pictures). [`scene_marks`] is their one definition; [`Image::draw_marks`]
//! rasterises them for PNGs and `trial.render()`, and the wasm layer replays them onto a 2D
//! canvas for the page, where they keep their size at any zoom.

use super::{ps_colour, Image, Layers, GOAL_COLOUR, ROBOT_COLOUR};
use glam::Vec2;

/// An sRGB colour with alpha.
pub type Rgba = [u8; 4];

/// One drawing instruction.
#[derive(Clone, Debug, PartialEq)]
pub enum Mark {
    /// Separate straight segments of one width and colour.
    Segments {
        /// Segment ends, in cells.
        segments: Vec<[Vec2; 2]>,
        /// Line width, units.
        width: f32,
        /// Colour.
        colour: Rgba,
    },
    /// A connected line with round joins, solid or dashed.
    Polyline {
        /// Vertices, in cells.
        points: Vec<Vec2>,
        /// Line width, units.
        width: f32,
        /// Colour.
        colour: Rgba,
        /// Dash and gap lengths, units (None: solid).
        dash: Option<[f32; 2]>,
    },
    /// Filled discs of one radius and colour.
    Discs {
        /// Centres, in cells.
        centres: Vec<Vec2>,
        /// Radius, units.
        radius: f32,
        /// Colour.
        colour: Rgba,
    },
    /// A circle's outline.
    Ring {
        /// Centre, in cells.
        centre: Vec2,
        /// Radius, units.
        radius: f32,
        /// Line width, units.
        width: f32,
        /// Colour.
        colour: Rgba,
    },
    /// A straight tick from a point in a direction (the robot's heading).
    Tick {
        /// Start, in cells.
        from: Vec2,
        /// Direction, radians (x right, y down).
        angle: f32,
        /// Length, units.
        length: f32,
        /// Line width, units.
        width: f32,
        /// Colour.
        colour: Rgba,
    },
}

/// A subgoal as drawn: where, its predicted ps, whether it is the current target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneSubgoal {
    /// Its point, in cells.
    pub point: Vec2,
    /// Predicted probability of success.
    pub ps: f32,
    /// The plan's first subgoal.
    pub target: bool,
}

/// What the line and marker layers show at one step of a trial.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The skeleton graph's edges (goal edges left out) as point pairs.
    pub graph_edges: Vec<[Vec2; 2]>,
    /// The graph's structural nodes.
    pub graph_nodes: Vec<Vec2>,
    /// The planned route.
    pub route: Vec<Vec2>,
    /// Where the robot has been.
    pub trajectory: Vec<Vec2>,
    /// The subgoals.
    pub subgoals: Vec<SceneSubgoal>,
    /// The goal.
    pub goal: Vec2,
    /// The robot's position.
    pub robot: Vec2,
    /// The robot's heading, radians.
    pub heading: f32,
}

/// Sizes of the marks, in units (a unit is a screen pixel on the page's large panel).
pub mod size {
    /// Graph edge width.
    pub const GRAPH_EDGE: f32 = 1.5;
    /// Structural node radius.
    pub const GRAPH_NODE: f32 = 3.0;
    /// Route width.
    pub const ROUTE: f32 = 2.0;
    /// Route dash and gap.
    pub const ROUTE_DASH: [f32; 2] = [6.0, 5.0];
    /// Subgoal radius.
    pub const SUBGOAL: f32 = 5.0;
    /// The target's ring: radius and width.
    pub const TARGET_RING: [f32; 2] = [9.0, 2.0];
    /// Trajectory width.
    pub const TRAJECTORY: f32 = 3.0;
    /// Goal radius.
    pub const GOAL: f32 = 7.0;
    /// Robot radius.
    pub const ROBOT: f32 = 6.0;
    /// Heading tick: length and width.
    pub const HEADING: [f32; 2] = [9.0, 2.0];
}

const GRAPH_EDGE_COLOUR: Rgba = [40, 40, 60, 179];
const GRAPH_NODE_COLOUR: Rgba = [34, 34, 34, 255];
const ROUTE_COLOUR: Rgba = [208, 122, 0, 255];
const TARGET_COLOUR: Rgba = [17, 17, 17, 255];
const TRAJECTORY_COLOUR: Rgba = [20, 140, 60, 255];
const HEADING_COLOUR: Rgba = [255, 255, 255, 255];

fn opaque([r, g, b]: [u8; 3]) -> Rgba {
    [r, g, b, 255]
}

/// The marks of `scene` with `layers` on, bottom first: graph, route, subgoals, trajectory,
/// goal, robot (the goal and robot are always drawn).
pub fn scene_marks(scene: &Scene, layers: &Layers) -> Vec<Mark> {
    let mut marks = Vec::new();
    if layers.graph {
        marks.push(Mark::Segments {
            segments: scene.graph_edges.clone(),
            width: size::GRAPH_EDGE,
            colour: GRAPH_EDGE_COLOUR,
        });
        marks.push(Mark::Discs {
            centres: scene.graph_nodes.clone(),
            radius: size::GRAPH_NODE,
            colour: GRAPH_NODE_COLOUR,
        });
    }
    if layers.route && scene.route.len() >= 2 {
        marks.push(Mark::Polyline {
            points: scene.route.clone(),
            width: size::ROUTE,
            colour: ROUTE_COLOUR,
            dash: Some(size::ROUTE_DASH),
        });
    }
    if layers.subgoals {
        for s in &scene.subgoals {
            marks.push(Mark::Discs {
                centres: vec![s.point],
                radius: size::SUBGOAL,
                colour: opaque(ps_colour(s.ps)),
            });
            if s.target {
                marks.push(Mark::Ring {
                    centre: s.point,
                    radius: size::TARGET_RING[0],
                    width: size::TARGET_RING[1],
                    colour: TARGET_COLOUR,
                });
            }
        }
    }
    if layers.trajectory && scene.trajectory.len() >= 2 {
        marks.push(Mark::Polyline {
            points: scene.trajectory.clone(),
            width: size::TRAJECTORY,
            colour: TRAJECTORY_COLOUR,
            dash: None,
        });
    }
    marks.push(Mark::Discs {
        centres: vec![scene.goal],
        radius: size::GOAL,
        colour: opaque(GOAL_COLOUR),
    });
    marks.push(Mark::Discs {
        centres: vec![scene.robot],
        radius: size::ROBOT,
        colour: opaque(ROBOT_COLOUR),
    });
    marks.push(Mark::Tick {
        from: scene.robot,
        angle: scene.heading,
        length: size::HEADING[0],
        width: size::HEADING[1],
        colour: HEADING_COLOUR,
    });
    marks
}

/// How marks land on a surface: a point in cells goes to `point · scale + offset` pixels, a
/// size in units to `size · unit` pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Pixels per cell.
    pub scale: f32,
    /// Pixel position of cell coordinates (0, 0).
    pub offset: Vec2,
    /// Pixels per unit.
    pub unit: f32,
}

impl View {
    /// The pixel position of a point in cells.
    pub fn at(&self, p: Vec2) -> Vec2 {
        p * self.scale + self.offset
    }
}

/// `points` mapped by `view`, leaving out vertices within 1.5 pixels (Manhattan) of the last one
/// kept (the ends are always kept): a long trajectory costs what it covers on screen.
pub fn thinned(points: &[Vec2], view: &View) -> Vec<Vec2> {
    let mut out: Vec<Vec2> = Vec::with_capacity(points.len().min(4096));
    for (k, &p) in points.iter().enumerate() {
        let q = view.at(p);
        let last = k + 1 == points.len();
        match out.last() {
            Some(&l) if !last && (q - l).abs().element_sum() < 1.5 => {}
            _ => out.push(q),
        }
    }
    out
}

impl Image {
    /// Rasterises `marks` over the image through `view`: lines as runs of discs, each mark's
    /// pixels blended once by its alpha.
    pub fn draw_marks(&mut self, marks: &[Mark], view: &View) {
        for mark in marks {
            match mark {
                Mark::Segments {
                    segments,
                    width,
                    colour,
                } => self.with_coverage(*colour, |disc| {
                    for [a, b] in segments {
                        stroke(view.at(*a), view.at(*b), width * view.unit, None, 0.0, disc);
                    }
                }),
                Mark::Polyline {
                    points,
                    width,
                    colour,
                    dash,
                } => self.with_coverage(*colour, |disc| {
                    let dash = dash.map(|[on, off]| [on * view.unit, off * view.unit]);
                    let mut travelled = 0.0;
                    for pair in thinned(points, view).windows(2) {
                        travelled =
                            stroke(pair[0], pair[1], width * view.unit, dash, travelled, disc);
                    }
                }),
                Mark::Discs {
                    centres,
                    radius,
                    colour,
                } => self.with_coverage(*colour, |disc| {
                    for &c in centres {
                        disc(view.at(c), radius * view.unit);
                    }
                }),
                Mark::Ring {
                    centre,
                    radius,
                    width,
                    colour,
                } => self.with_coverage(*colour, |disc| {
                    let (c, r) = (view.at(*centre), radius * view.unit);
                    let steps = ((r * std::f32::consts::TAU).ceil() as usize).max(8);
                    for k in 0..steps {
                        let t = k as f32 / steps as f32 * std::f32::consts::TAU;
                        disc(
                            c + r * Vec2::new(t.cos(), t.sin()),
                            (width * view.unit / 2.0).max(0.5),
                        );
                    }
                }),
                Mark::Tick {
                    from,
                    angle,
                    length,
                    width,
                    colour,
                } => self.with_coverage(*colour, |disc| {
                    let a = view.at(*from);
                    let b = a + length * view.unit * Vec2::new(angle.cos(), angle.sin());
                    stroke(a, b, width * view.unit, None, 0.0, disc);
                }),
            }
        }
    }

    /// Paints the discs `draw` asks for in `colour`: directly when opaque, else each covered
    /// pixel blended once (overlapping discs along a line must not darken it).
    fn with_coverage(&mut self, [r, g, b, a]: Rgba, draw: impl FnOnce(&mut dyn FnMut(Vec2, f32))) {
        if a == 255 {
            draw(&mut |centre, radius| self.disc(centre, radius, [r, g, b]));
            return;
        }
        let mut covered = vec![false; self.width * self.height];
        let (w, h) = (self.width as i64, self.height as i64);
        draw(&mut |centre, radius| {
            for_disc_pixels(centre, radius, |x, y| {
                if (0..w).contains(&x) && (0..h).contains(&y) {
                    covered[(y * w + x) as usize] = true;
                }
            })
        });
        let alpha = a as u16;
        for (i, _) in covered.iter().enumerate().filter(|(_, &c)| c) {
            let px = &mut self.rgba[4 * i..4 * i + 4];
            for (c, new) in px.iter_mut().zip([r, g, b]) {
                *c = ((*c as u16 * (255 - alpha) + new as u16 * alpha + 127) / 255) as u8;
            }
            px[3] = 255;
        }
    }
}

/// The pixels of a disc, as `Image::disc` fills them.
fn for_disc_pixels(centre: Vec2, radius: f32, mut plot: impl FnMut(i64, i64)) {
    let reach = radius.ceil() as i64;
    let (cx, cy) = (centre.x.floor() as i64, centre.y.floor() as i64);
    for dy in -reach..=reach {
        for dx in -reach..=reach {
            if ((dx * dx + dy * dy) as f32) <= radius * radius {
                plot(cx + dx, cy + dy);
            }
        }
    }
}

/// A line from `a` to `b` (pixels) as discs of the line's width one pixel apart, the dash pattern
/// continued from `travelled` pixels; returns the distance travelled at `b`.
fn stroke(
    a: Vec2,
    b: Vec2,
    width: f32,
    dash: Option<[f32; 2]>,
    travelled: f32,
    disc: &mut dyn FnMut(Vec2, f32),
) -> f32 {
    let length = a.distance(b);
    let n = (length.ceil() as usize).max(1);
    for k in 0..=n {
        let t = k as f32 / n as f32;
        let on = match dash {
            Some([on, off]) => (travelled + t * length) % (on + off) < on,
            None => true,
        };
        if on {
            disc(a + (b - a) * t, (width / 2.0).max(0.5));
        }
    }
    travelled + length
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank(w: usize, h: usize, rgb: [u8; 3]) -> Image {
        Image {
            width: w,
            height: h,
            rgba: (0..w * h)
                .flat_map(|_| [rgb[0], rgb[1], rgb[2], 255])
                .collect(),
        }
    }

    fn at(image: &Image, x: usize, y: usize) -> [u8; 3] {
        let i = 4 * (y * image.width + x);
        [image.rgba[i], image.rgba[i + 1], image.rgba[i + 2]]
    }

    fn scene() -> Scene {
        Scene {
            graph_edges: vec![[Vec2::new(1.0, 1.0), Vec2::new(8.0, 1.0)]],
            graph_nodes: vec![Vec2::new(1.0, 1.0)],
            route: vec![Vec2::new(1.0, 5.0), Vec2::new(9.0, 5.0)],
            trajectory: vec![Vec2::new(1.0, 8.0), Vec2::new(4.0, 8.0)],
            subgoals: vec![
                SceneSubgoal {
                    point: Vec2::new(6.0, 6.0),
                    ps: 1.0,
                    target: true,
                },
                SceneSubgoal {
                    point: Vec2::new(2.0, 2.0),
                    ps: 0.0,
                    target: false,
                },
            ],
            goal: Vec2::new(9.0, 9.0),
            robot: Vec2::new(0.5, 0.5),
            heading: 0.0,
        }
    }

    #[test]
    fn each_layer_adds_its_marks_and_the_target_gets_a_ring() {
        let none = Layers::from_names([]).unwrap();
        // Goal, robot and heading are always drawn.
        assert_eq!(scene_marks(&scene(), &none).len(), 3);
        let all = scene_marks(&scene(), &Layers::ALL);
        // + graph edges and nodes, route, two subgoals, one ring, trajectory.
        assert_eq!(all.len(), 3 + 2 + 1 + 2 + 1 + 1);
        let rings: Vec<&Mark> = all
            .iter()
            .filter(|m| matches!(m, Mark::Ring { .. }))
            .collect();
        assert!(matches!(rings[..], [Mark::Ring { centre, .. }] if *centre == Vec2::new(6.0, 6.0)));
        // Subgoals in their ps colour: green at 1, red at 0.
        let colours: Vec<Rgba> = all
            .iter()
            .filter_map(|m| match m {
                Mark::Discs { radius, colour, .. } if *radius == size::SUBGOAL => Some(*colour),
                _ => None,
            })
            .collect();
        assert_eq!(colours, vec![[0, 200, 60, 255], [220, 60, 60, 255]]);
    }

    #[test]
    fn rasterised_marks_land_where_the_view_puts_them() {
        // 10 pixels per cell, offset (5, 0), one unit = one pixel.
        let view = View {
            scale: 10.0,
            offset: Vec2::new(5.0, 0.0),
            unit: 1.0,
        };
        let mut image = blank(120, 110, [255, 255, 255]);
        let marks = scene_marks(&scene(), &Layers::ALL);
        image.draw_marks(&marks, &view);
        // The goal disc (radius 7) at (95, 90), not at 8 pixels from it.
        assert_eq!(at(&image, 95, 90), super::super::GOAL_COLOUR);
        assert_eq!(at(&image, 95 + 8, 90), [255, 255, 255]);
        // The target's ring (radius 9, width 2) passes 9 pixels right of its subgoal; the gap
        // between disc (5) and ring is background.
        assert_eq!(at(&image, 65 + 9, 60), [17, 17, 17]);
        assert_eq!(at(&image, 65 + 6, 60), [255, 255, 255]);
        // The graph edge is 70 % opaque and blended once, however many discs cover a pixel:
        // 255 · (1 − 179/255) + 40 · 179/255 → 104 (red channel, rounded).
        assert_eq!(at(&image, 45, 10), [104, 104, 118]);
        // The route is dashed: 6 on, 5 off from its start at x = 15.
        assert_eq!(at(&image, 18, 50), [208, 122, 0]);
        assert_eq!(at(&image, 23, 50), [255, 255, 255]);
        assert_eq!(at(&image, 27, 50), [208, 122, 0]);
    }

    #[test]
    fn thinning_keeps_the_ends_and_drops_sub_pixel_steps() {
        let view = View {
            scale: 1.0,
            offset: Vec2::ZERO,
            unit: 1.0,
        };
        let points: Vec<Vec2> = (0..=100).map(|k| Vec2::new(k as f32 * 0.1, 0.0)).collect();
        let kept = thinned(&points, &view);
        assert_eq!(kept.first(), Some(&Vec2::ZERO));
        assert_eq!(kept.last(), Some(&Vec2::new(10.0, 0.0)));
        // One point per 1.5 pixels (16 of 0.1), plus the end.
        assert_eq!(kept.len(), 100 / 16 + 2);
    }
}
