//! No beam and no path passes through a wall, on every floor the library knows: the 21 amrl
//! floors, the 49 MIT floors (one-pixel and diagonal walls) and the shared ROS SLAM maps. From
//! origins spread over each floor, every free cell the laser reveals and every cell a distance
//! field reaches lies in the origin's 4-connected free component.

#![cfg(not(target_arch = "wasm32"))]
use lsp_gnn::env::floor::{self, FloorPlan};
use lsp_gnn::env::{university, Cell};
use lsp_gnn::grid::distance::{DistanceMapper, UNREACHABLE};
use lsp_gnn::sim::laser;
use lsp_gnn::sim::SimConfig;

/// The 4-connected free component of every free cell (`u32::MAX` for the others).
fn components(plan: &FloorPlan) -> Vec<u32> {
    let (w, h) = (plan.grid.width(), plan.grid.height());
    let mut label = vec![u32::MAX; w * h];
    let mut next = 0;
    for seed in 0..w * h {
        if label[seed] != u32::MAX || !plan.grid[seed].is_free() {
            continue;
        }
        label[seed] = next;
        let mut stack = vec![seed];
        while let Some(i) = stack.pop() {
            let (x, y) = (i % w, i / w);
            let around = [
                (x > 0).then(|| i - 1),
                (x + 1 < w).then(|| i + 1),
                (y > 0).then(|| i - w),
                (y + 1 < h).then(|| i + w),
            ];
            for j in around.into_iter().flatten() {
                if label[j] == u32::MAX && plan.grid[j].is_free() {
                    label[j] = next;
                    stack.push(j);
                }
            }
        }
        next += 1;
    }
    label
}

/// Leaks of `plan` seen from `origins` free cells spread evenly over it.
fn leaks(name: &str, plan: &FloorPlan, origins: usize) -> Vec<String> {
    let (w, h) = (plan.grid.width(), plan.grid.height());
    let component = components(plan);
    let free: Vec<usize> = (0..w * h).filter(|&i| plan.grid[i].is_free()).collect();
    assert!(!free.is_empty(), "{name}: no free cell");
    let config = SimConfig::default();
    let range = config.range_m / plan.resolution;
    let mut mapper = DistanceMapper::new();
    let mut found = Vec::new();
    for k in 0..origins {
        let origin = free[k * free.len() / origins];
        let mut beam_leaks = 0;
        laser::scan(
            &plan.grid,
            plan.grid.center(origin),
            range,
            config.beams,
            |i| {
                if plan.grid[i].is_free() && component[i] != component[origin] {
                    beam_leaks += 1;
                }
            },
        );
        let field = mapper.distance_field(w, h, |i| plan.grid[i].is_free(), &[origin]);
        let path_leaks = (0..w * h)
            .filter(|&i| field[i] != UNREACHABLE && component[i] != component[origin])
            .count();
        if beam_leaks + path_leaks > 0 {
            found.push(format!(
                "{name}: from cell {origin}, {beam_leaks} cells seen and {path_leaks} reached \
                 through a wall"
            ));
        }
    }
    found
}

#[test]
fn no_beam_or_path_passes_a_wall_on_any_embedded_floor() {
    let names = university::floor_names();
    assert_eq!(names.len(), 21 + 49, "{names:?}");
    let mut found = Vec::new();
    for name in names {
        let plan = university::floor_plan(name).unwrap();
        found.extend(leaks(name, plan, 12));
    }
    assert!(
        found.is_empty(),
        "{} leaks: {:?}",
        found.len(),
        &found[..found.len().min(5)]
    );
}

#[test]
fn no_beam_or_path_passes_a_wall_on_the_shared_slam_maps() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/maps");
    let mut found = Vec::new();
    for n in [1, 2, 4] {
        let folder = dir.join(format!("ros-gdc{n}"));
        let pgm = std::fs::read(folder.join(format!("{n}.pgm")))
            .expect("../shared/maps is needed by this test (see the README)");
        let yaml = std::fs::read_to_string(folder.join(format!("{n}.yaml"))).unwrap();
        let plan = floor::from_ros(&pgm, &yaml, university::RESOLUTION_M).unwrap();
        found.extend(leaks(&format!("ros-gdc{n}"), &plan, 12));
    }
    assert!(
        found.is_empty(),
        "{} leaks: {:?}",
        found.len(),
        &found[..found.len().min(5)]
    );
}

#[test]
fn the_diagonal_of_a_semantic_floor_is_a_wall() {
    // A room split by a one-pixel diagonal wall at 0.1 m: after resampling to 0.15 m the two
    // halves stay apart for the laser and for paths.
    let size = 40u32;
    let mut values = vec![4u8; (size * size) as usize];
    for y in 0..size {
        for x in 0..size {
            if x == 0 || y == 0 || x == size - 1 || y == size - 1 || x == y {
                values[(y * size + x) as usize] = 0;
            }
        }
    }
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, size, size);
    encoder.set_color(png::ColorType::Indexed);
    let mut palette: Vec<u8> = floor::SEMANTIC_PALETTE.iter().flatten().copied().collect();
    palette.resize(768, 0);
    encoder.set_palette(palette);
    encoder
        .write_header()
        .unwrap()
        .write_image_data(&values)
        .unwrap();
    let plan = floor::labelled_png(&out, 0.05, university::RESOLUTION_M).unwrap();
    let component = components(&plan);
    let mut parts: Vec<u32> = component
        .iter()
        .copied()
        .filter(|&c| c != u32::MAX)
        .collect();
    parts.sort_unstable();
    parts.dedup();
    assert_eq!(parts.len(), 2, "the diagonal splits the room in two");
    assert!(leaks("diagonal", &plan, 16).is_empty());
    assert!(plan
        .grid
        .cells()
        .iter()
        .all(|&c| c == Cell::Wall || c == Cell::Free(lsp_gnn::env::SemanticClass::Room)));
}
