//! Maps from real robots: the shared GDC2 SLAM map with the artefacts real ROS maps carry,
//! synthesized (laser streaks into unknown space, grey noise over all 256 levels, unknown
//! islands, holes in walls, a 2.5 cm copy, all of them at once). On every copy each seed's drawn
//! world validates and every planner reaches the goal.

#![cfg(not(target_arch = "wasm32"))]
use lsp_gnn::env::floor::{self, FloorPlan};
use lsp_gnn::env::{university, EnvKind};
use lsp_gnn::eval::{run_trial, WorldSource};
use lsp_gnn::plan::PlannerKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

const FREE: u8 = 254;
const UNKNOWN: u8 = 205;

struct Pgm {
    width: usize,
    height: usize,
    grey: Vec<u8>,
    resolution: f32,
}

impl Pgm {
    fn shared() -> Pgm {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps/ros-gdc2");
        let bytes = std::fs::read(dir.join("2.pgm"))
            .expect("../shared/maps is needed by this test (see the README)");
        let (width, height, levels) = floor::parse_pgm(&bytes).unwrap();
        let grey = levels.iter().map(|&g| (g * 255.0).round() as u8).collect();
        Pgm {
            width,
            height,
            grey,
            resolution: 0.05,
        }
    }

    fn bytes(&self) -> Vec<u8> {
        let mut out = format!("P5\n{} {}\n255\n", self.width, self.height).into_bytes();
        out.extend(&self.grey);
        out
    }

    fn yaml(&self) -> String {
        format!(
            "image: map.pgm\nresolution: {}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n\
             occupied_thresh: 0.65\nfree_thresh: 0.196\n",
            self.resolution
        )
    }

    fn plan(&self) -> FloorPlan {
        floor::from_ros(&self.bytes(), &self.yaml(), university::RESOLUTION_M).unwrap()
    }

    fn pixels_of(&self, value: u8) -> Vec<usize> {
        (0..self.grey.len())
            .filter(|&i| self.grey[i] == value)
            .collect()
    }

    /// Thin free rays, as a laser leaves through glass: from free pixels out over anything.
    fn streaks(&mut self, rng: &mut ChaCha8Rng) {
        let free = self.pixels_of(FREE);
        for _ in 0..60 {
            let i = free[rng.random_range(0..free.len())];
            let (mut x, mut y) = ((i % self.width) as f32, (i / self.width) as f32);
            let angle: f32 = rng.random_range(0.0..std::f32::consts::TAU);
            for _ in 0..rng.random_range(100..500) {
                x += angle.cos();
                y += angle.sin();
                if x < 0.0 || y < 0.0 || x >= self.width as f32 || y >= self.height as f32 {
                    break;
                }
                self.grey[y as usize * self.width + x as usize] = FREE;
            }
        }
    }

    /// Every grey level: free pixels darkened (some past the free threshold), walls lightened.
    fn grey_noise(&mut self, rng: &mut ChaCha8Rng) {
        for g in &mut self.grey {
            if rng.random_bool(0.3) {
                *g = match *g {
                    FREE => 255 - rng.random_range(0..70),
                    0 => rng.random_range(0..60),
                    other => other,
                };
            }
        }
    }

    /// Small unknown blocks inside free space.
    fn unknown_islands(&mut self, rng: &mut ChaCha8Rng) {
        let free = self.pixels_of(FREE);
        for _ in 0..80 {
            let i = free[rng.random_range(0..free.len())];
            let side = rng.random_range(2..10);
            for dy in 0..side {
                for dx in 0..side {
                    let (x, y) = (i % self.width + dx, i / self.width + dy);
                    if x < self.width && y < self.height {
                        self.grey[y * self.width + x] = UNKNOWN;
                    }
                }
            }
        }
    }

    /// Gaps of one to three pixels in walls.
    fn wall_holes(&mut self, rng: &mut ChaCha8Rng) {
        let walls = self.pixels_of(0);
        for _ in 0..150 {
            let i = walls[rng.random_range(0..walls.len())];
            for k in 0..rng.random_range(1..4) {
                if let Some(g) = self.grey.get_mut(i + k) {
                    *g = FREE;
                }
            }
        }
    }

    /// The same map at 2.5 cm: every pixel twice in each direction.
    fn doubled(&self) -> Pgm {
        let (w, h) = (2 * self.width, 2 * self.height);
        let grey = (0..w * h)
            .map(|i| self.grey[(i / w / 2) * self.width + (i % w) / 2])
            .collect();
        Pgm {
            width: w,
            height: h,
            grey,
            resolution: self.resolution / 2.0,
        }
    }
}

fn corpus() -> Vec<(&'static str, FloorPlan)> {
    let mut rng = ChaCha8Rng::seed_from_u64(28);
    let base = Pgm::shared();
    let mut out = vec![("gdc2", base.plan())];
    let mut variant = |name, edit: &dyn Fn(&mut Pgm, &mut ChaCha8Rng)| {
        let mut pgm = Pgm::shared();
        edit(&mut pgm, &mut rng);
        out.push((name, pgm.plan()));
    };
    variant("streaks", &|p, r| p.streaks(r));
    variant("grey noise", &|p, r| p.grey_noise(r));
    variant("unknown islands", &|p, r| p.unknown_islands(r));
    variant("wall holes", &|p, r| p.wall_holes(r));
    variant("all at once", &|p, r| {
        p.streaks(r);
        p.unknown_islands(r);
        p.wall_holes(r);
        p.grey_noise(r);
    });
    out.push(("2.5 cm", base.doubled().plan()));
    out
}

#[test]
fn every_seed_of_every_damaged_copy_builds_and_every_planner_arrives() {
    let corpus = corpus();
    let config = EnvKind::University.sim_config();
    let jobs: Vec<(usize, u64, PlannerKind)> = (0..corpus.len())
        .flat_map(|k| {
            let mut jobs = Vec::new();
            for seed in 0..3 {
                jobs.push((k, seed, PlannerKind::Known));
                jobs.push((k, seed, PlannerKind::Optimistic));
            }
            jobs.push((k, 0, PlannerKind::LspGnn));
            jobs.push((k, 1, PlannerKind::LspLocal));
            jobs.push((k, 2, PlannerKind::LspOracle));
            jobs
        })
        .collect();
    let sources: Vec<WorldSource> = corpus
        .iter()
        .map(|(_, plan)| WorldSource::Floor(Arc::new(plan.clone())))
        .collect();
    let failures: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .chunks(jobs.len().div_ceil(2))
            .map(|chunk| {
                let sources = &sources;
                let corpus = &corpus;
                scope.spawn(move || {
                    let mut failed = Vec::new();
                    for &(k, seed, planner) in chunk {
                        let name = corpus[k].0;
                        match run_trial(&sources[k], seed, planner, config) {
                            Ok(r) if r.success => {}
                            Ok(r) => failed
                                .push(format!("{name}, seed {seed}, {planner:?}: {:?}", r.failure)),
                            Err(e) => failed.push(format!("{name}, seed {seed}: not built: {e}")),
                        }
                    }
                    failed
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    });
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn cleaning_leaves_no_free_cell_the_robot_cannot_touch_and_fills_specks() {
    // After the import every free cell is within the robot's radius (a room corner's radius·√2)
    // of a place it can stand: what is left of the streaks is a stub at most that long.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut pgm = Pgm::shared();
    pgm.streaks(&mut rng);
    pgm.unknown_islands(&mut rng);
    let plan = pgm.plan();
    let grid = &plan.grid;
    let (w, h) = (grid.width(), grid.height());
    let radius = university::INFLATION_M / plan.resolution;
    let drivable = lsp_gnn::env::drivable(grid, radius);
    let centres: Vec<usize> = (0..w * h).filter(|&i| !drivable.is_blocked(i)).collect();
    let field = lsp_gnn::grid::distance::DistanceMapper::new()
        .distance_field(w, h, |_| true, &centres)
        .to_vec();
    let reach = radius * std::f32::consts::SQRT_2 + 1.0;
    let far: Vec<usize> = (0..w * h)
        .filter(|&i| {
            grid[i].is_free() && lsp_gnn::grid::distance::to_cells(field[i]) as f32 > reach + 0.5
        })
        .collect();
    assert!(
        far.is_empty(),
        "{} free cells out of the robot's reach",
        far.len()
    );
    // Islands of 2 to 9 pixels (at most 0.2 m² at 5 cm) became free: no unknown cell is
    // surrounded by free cells on all four sides.
    let enclosed = (0..w * h).filter(|&i| {
        let (x, y) = (i % w, i / w);
        grid[i] == lsp_gnn::env::Cell::Unknown
            && x > 0
            && y > 0
            && x + 1 < w
            && y + 1 < h
            && [i - 1, i + 1, i - w, i + w]
                .iter()
                .all(|&j| grid[j].is_free())
    });
    assert_eq!(enclosed.count(), 0);
}

#[test]
fn grey_levels_read_as_map_server_reads_them() {
    use lsp_gnn::env::Cell::{Unknown, Wall};
    const FREE: lsp_gnn::env::Cell = lsp_gnn::env::Cell::HALLWAY;
    let info = |extra: &str| {
        floor::parse_ros_yaml(&format!(
            "image: m.pgm\nresolution: 0.05\noccupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}"
        ))
        .unwrap()
    };
    let read = |extra: &str, levels: &[u8]| -> Vec<lsp_gnn::env::Cell> {
        let info = info(extra);
        levels
            .iter()
            .map(|&v| floor::ros_cell(&info, v as f32 / 255.0))
            .collect()
    };
    // Trinary (default): occupancy 1 - v/255; > 0.65 wall, < 0.196 free, else unknown.
    // v = 0 → 1.0; 89 → 0.651; 90 → 0.647; 205 → 0.196; 206 → 0.192; 254 → 0.004.
    let levels = [0, 89, 90, 205, 206, 254];
    assert_eq!(
        read("", &levels),
        [Wall, Wall, Unknown, Unknown, FREE, FREE]
    );
    assert_eq!(read("mode: trinary\n", &levels), read("", &levels));
    // Negate: occupancy v/255.
    assert_eq!(
        read("negate: 1\n", &levels),
        [FREE, Unknown, Unknown, Wall, Wall, Wall]
    );
    // Scale: between the thresholds, wall from the midpoint 0.423 up (v <= 147).
    assert_eq!(read("mode: scale\n", &[147, 148, 205]), [Wall, FREE, FREE]);
    // Raw: v is the occupancy in percent, above 100 unknown.
    assert_eq!(
        read("mode: raw\n", &[0, 19, 20, 65, 66, 100, 101, 255]),
        [FREE, FREE, Unknown, Unknown, Wall, Wall, Unknown, Unknown]
    );
    let err = floor::parse_ros_yaml(
        "image: m.pgm\nresolution: 0.05\noccupied_thresh: 0.65\nfree_thresh: 0.196\nmode: fuzzy\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("`mode: fuzzy` is not trinary, scale or raw"),
        "{err}"
    );
}
