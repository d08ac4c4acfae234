#![cfg(not(target_arch = "wasm32"))]
//! The CLI's contracts: `eval --json` prints exactly one object of the documented shape, `map`
//! writes a loadable map, `render` a PNG, and bad arguments fail with a message.

use std::process::Command;

fn cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lsp-gnn"))
        .args(args)
        .output()
        .expect("the CLI runs")
}

/// Runs the CLI, checks it succeeded, and parses its stdout as one JSON object.
fn cli_json(args: &[&str]) -> serde_json::Value {
    let out = cli(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

#[test]
fn eval_json_has_the_documented_shape() {
    let out = cli(&[
        "eval",
        "--env",
        "jintersection",
        "--planners",
        "known,optimistic",
        "--seeds",
        "2..5",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let report: serde_json::Value =
        serde_json::from_str(text.trim()).expect("stdout is one JSON object");
    assert_eq!(report["env"], "jintersection");
    assert_eq!(report["seeds"], serde_json::json!([2, 5]));
    for planner in ["known", "optimistic"] {
        let p = &report["planners"][planner];
        assert_eq!(p["trials"], 3);
        assert_eq!(p["successes"], 3);
        let costs: Vec<f64> = p["costs_cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap())
            .collect();
        assert_eq!(costs.len(), 3);
        let avg = costs.iter().sum::<f64>() / 3.0;
        assert!((p["avg_cost_cells"].as_f64().unwrap() - avg).abs() < 1e-9);
        assert!((p["avg_cost_m"].as_f64().unwrap() - avg * 0.4).abs() < 1e-4);
    }
}

#[test]
fn eval_shards_partition_the_seeds() {
    let costs = |extra: &[&str]| -> Vec<f64> {
        let mut args = vec![
            "eval",
            "--planners",
            "optimistic",
            "--seeds",
            "0..5",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = cli(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        report["planners"]["optimistic"]["costs_cells"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap())
            .collect()
    };
    let all = costs(&[]);
    let (even, odd) = (costs(&["--shard", "0/2"]), costs(&["--shard", "1/2"]));
    assert_eq!(even, vec![all[0], all[2], all[4]]);
    assert_eq!(odd, vec![all[1], all[3]]);
}

#[test]
fn bench_json_times_every_planning_step() {
    let report = cli_json(&[
        "bench",
        "--env",
        "jintersection",
        "--planner",
        "lsp-oracle",
        "--seeds",
        "3..5",
        "--json",
    ]);
    assert_eq!(
        (report["env"].as_str(), report["planner"].as_str()),
        (Some("jintersection"), Some("lsp-oracle"))
    );
    // Every step but the last (the move straight onto the goal) plans, and is timed.
    use lsp_gnn::{
        env::EnvKind,
        eval::{run_trial, WorldSource},
        plan::PlannerKind,
    };
    let steps = |seed| {
        run_trial(
            &WorldSource::Generated(EnvKind::JIntersection),
            seed,
            PlannerKind::LspOracle,
            Default::default(),
        )
        .unwrap()
        .steps as u64
    };
    assert_eq!(report["steps"].as_u64(), Some(steps(3) - 1 + steps(4) - 1));
    let stages = report["stages"].as_object().unwrap();
    let names: Vec<&str> = stages.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "frontiers",
            "graph",
            "inference",
            "motion",
            "observe",
            "ordering",
            "total"
        ]
    );
    for (name, s) in stages {
        let (median, p90, max) = (
            s["median_ms"].as_f64().unwrap(),
            s["p90_ms"].as_f64().unwrap(),
            s["max_ms"].as_f64().unwrap(),
        );
        assert!(0.0 <= median && median <= p90 && p90 <= max, "{name}: {s}");
    }
    assert!(stages["total"]["max_ms"].as_f64().unwrap() > 0.0);
    assert!(report["trials_per_s"].as_f64().unwrap() > 0.0);
    let world = lsp_gnn::env::jintersection::generate(3);
    assert_eq!(
        report["grid_cells"].as_f64(),
        Some((world.grid.width() * world.grid.height()) as f64)
    );
}

#[test]
fn bench_per_floor_times_each_floor_on_its_own() {
    let dir = std::env::temp_dir().join(format!("lsp-gnn-per-floor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("scaling.svg");
    let floors = ["MIT-54-16", "MIT-W11-1"];
    let report = cli_json(&[
        "bench",
        "--floor",
        &floors.join(","),
        "--per-floor",
        "--planner",
        "known",
        "--seeds",
        "0..1",
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]);
    let rows = report["floors"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (row, name) in rows.iter().zip(floors) {
        assert_eq!(row["env"], name);
        // Each row's trials are on its own floor: its grid, the same seed drawn there.
        let world = lsp_gnn::env::university::generate_on(&[name], 0).unwrap();
        let cells = (world.grid.width() * world.grid.height()) as f64;
        assert_eq!(row["grid_cells"].as_f64(), Some(cells), "{name}");
        assert!(row["steps"].as_u64().unwrap() > 0);
    }
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(picture.matches("<title>").count(), 2);
    assert!(picture.contains("<title>MIT-W11-1: "));
    std::fs::remove_dir_all(&dir).ok();
    // Without floors there is nothing to time floor by floor.
    let out = cli(&["bench", "--per-floor"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--floor"));
}

#[test]
fn map_and_render_write_files() {
    let dir = std::env::temp_dir().join(format!("lsp-gnn-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map = dir.join("map.json");
    assert!(cli(&[
        "map",
        "--env",
        "hallway",
        "--seed",
        "7",
        "--out",
        map.to_str().unwrap()
    ])
    .status
    .success());
    let world =
        lsp_gnn::env::map_json::from_json(&std::fs::read_to_string(&map).unwrap(), 0.75).unwrap();
    assert_eq!(
        world,
        lsp_gnn::env::EnvKind::ParallelHallway.generate(7).unwrap()
    );
    let png = dir.join("trial.png");
    let out = cli(&[
        "render",
        "--map",
        map.to_str().unwrap(),
        "--planner",
        "known",
        "--scale",
        "2",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    assert!(String::from_utf8_lossy(&out.stderr).contains("known: reached the goal after"));
    // Stopped early by --step: said so, not called a failure.
    let out = cli(&[
        "render",
        "--map",
        map.to_str().unwrap(),
        "--planner",
        "optimistic",
        "--step",
        "5",
        "--out",
        png.to_str().unwrap(),
    ]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{said}");
    assert!(
        said.contains("optimistic: stopped as asked (--step) after 5 steps"),
        "{said}"
    );
    let out = cli(&[
        "render",
        "--map",
        map.to_str().unwrap(),
        "--layers",
        "truth,fog",
        "--out",
        png.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown layer \"fog\""));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn segmentation_pictures_show_the_disagreements_it_counts() {
    // One MIT floor at 2 pixels per cell: rooms called hallway are red, hallways called room
    // blue, and their pixels are 4 × the counts the JSON reports.
    let dir = std::env::temp_dir().join(format!("lsp-gnn-seg-{}", std::process::id()));
    let report = cli_json(&[
        "segmentation",
        "--floor",
        "MIT-9-2",
        "--json",
        "--png",
        dir.to_str().unwrap(),
    ]);
    let total = &report["total"];
    let count = |k: &str| total[k].as_u64().unwrap() as usize;
    assert!(count("rooms_called_hallway") > 0 && count("hallways_called_room") > 0);
    let file = std::fs::File::open(dir.join("MIT-9-2.png")).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut rgba = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut rgba).unwrap();
    let plan = lsp_gnn::env::university::floor_plan("MIT-9-2").unwrap();
    let info = reader.info();
    assert_eq!(
        (info.width as usize, info.height as usize),
        (2 * plan.grid.width(), 2 * plan.grid.height())
    );
    let pixels = |class| {
        let rgb = lsp_gnn::render::cell_colour(lsp_gnn::env::Cell::Free(class));
        rgba.chunks(4).filter(|p| p[..3] == rgb).count()
    };
    use lsp_gnn::env::SemanticClass;
    assert_eq!(
        pixels(SemanticClass::Red),
        4 * count("rooms_called_hallway")
    );
    assert_eq!(
        pixels(SemanticClass::Blue),
        4 * count("hallways_called_room")
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_fail_with_a_message() {
    for (args, expected) in [
        (
            vec!["eval", "--env", "maze"],
            "unknown environment \"maze\"",
        ),
        (
            vec!["eval", "--planners", "known,teleport"],
            "unknown planner \"teleport\"",
        ),
        (vec!["eval", "--seeds", "5..5"], "the range is empty"),
        (vec!["eval", "--seeds", "x..5"], "is not a seed"),
        (
            vec!["eval", "--map", "/nonexistent/map.json"],
            "reading /nonexistent/map.json",
        ),
        (
            vec!["eval", "--shard", "3/2"],
            "expected i/n with 0 <= i < n",
        ),
        (vec!["eval", "--floor", "XYZ"], "no such floor"),
        (
            vec![
                "eval",
                "--planners",
                "lsp-gnn",
                "--gnn-model",
                "/nonexistent/model.onnx",
            ],
            "/nonexistent/model.onnx",
        ),
        (vec!["soak", "--estimators", "ps=7"], "ps=7"),
        (vec!["trace", "--around", "2"], "--around needs --against"),
        (
            vec!["eval", "--smoothing", "0"],
            "--smoothing 0: expected a weight",
        ),
        (
            vec!["trace", "--against", "teleport"],
            "unknown planner \"teleport\"",
        ),
    ] {
        let out = cli(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}

fn gunzip_lines(path: &std::path::Path) -> Vec<String> {
    use std::io::Read;
    let mut text = String::new();
    flate2::read::MultiGzDecoder::new(std::fs::File::open(path).unwrap())
        .read_to_string(&mut text)
        .unwrap();
    text.lines().map(str::to_string).collect()
}

#[test]
fn gen_data_is_deterministic_and_shards_partition_the_seeds() {
    let dir = std::env::temp_dir().join(format!("lsp-gnn-data-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = dir.join(name);
        let mut args = vec![
            "gen-data",
            "--env",
            "jintersection",
            "--seeds",
            "0..4",
            "--sample",
            "0.1",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let result = cli(&args);
        assert!(
            result.status.success(),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
        gunzip_lines(&out)
    };
    let all = run("all.jsonl.gz", &[]);
    assert_eq!(
        all,
        run("again.jsonl.gz", &["--threads", "1"]),
        "same seeds, same file"
    );
    let mut shards = run("s0.jsonl.gz", &["--shard", "0/2"]);
    shards.extend(run("s1.jsonl.gz", &["--shard", "1/2"]));
    let (mut a, mut b) = (all.clone(), shards);
    a.sort();
    b.sort();
    assert_eq!(
        a, b,
        "the two shards hold exactly the samples of the whole range"
    );
    let seeds: std::collections::BTreeSet<u64> = all
        .iter()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["seed"]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert_eq!(seeds.into_iter().collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    let bad = cli(&[
        "gen-data",
        "--shard",
        "2/2",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&bad.stderr).contains("expected i/n with 0 <= i < n"));
    // --driver: every sample names the planner that drove its trial.
    let driven = run("known.jsonl.gz", &["--driver", "known"]);
    assert!(!driven.is_empty());
    for line in &driven {
        let sample: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(sample["planner"], "known", "{line}");
        let nodes = sample["x"].as_array().unwrap().len();
        for field in ["goal_sight", "openness"] {
            assert_eq!(sample[field].as_array().unwrap().len(), nodes, "{field}");
        }
    }
    // --grouping connected: the same sampled steps (the trials and the coin do not depend on
    // how frontiers are grouped), only their graphs may differ.
    let steps = |lines: &[String]| -> Vec<(u64, u64)> {
        lines
            .iter()
            .map(|l| {
                let s: serde_json::Value = serde_json::from_str(l).unwrap();
                (s["seed"].as_u64().unwrap(), s["step"].as_u64().unwrap())
            })
            .collect()
    };
    let connected = run("connected.jsonl.gz", &["--grouping", "connected"]);
    assert_eq!(steps(&connected), steps(&all));
    let bad = cli(&[
        "gen-data",
        "--grouping",
        "nearest",
        "--out",
        dir.join("x").to_str().unwrap(),
    ]);
    assert!(String::from_utf8_lossy(&bad.stderr)
        .contains("--grouping nearest: expected by-side or connected"));
    for (driver, expected) in [
        ("teleport", "unknown planner \"teleport\""),
        (
            "known,optimistic",
            "expected known-optimistic or one planner",
        ),
    ] {
        let out = dir.join("bad.jsonl.gz");
        let bad = cli(&[
            "gen-data",
            "--driver",
            driver,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(!bad.status.success(), "--driver {driver} should fail");
        let stderr = String::from_utf8_lossy(&bad.stderr);
        assert!(stderr.contains(expected), "--driver {driver}: {stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn university_floors_from_the_embedded_set_and_from_files() {
    let eval = |args: &[&str]| {
        let out = cli(args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        report
    };
    let r = eval(&[
        "eval",
        "--floor",
        "GDC1",
        "--planners",
        "known",
        "--seeds",
        "0..2",
        "--json",
    ]);
    assert_eq!(r["planners"]["known"]["successes"], 2);
    // Start and goal at least 40 m apart along the known shortest path.
    assert!(r["planners"]["known"]["costs_cells"]
        .as_array()
        .unwrap()
        .iter()
        .all(|c| c.as_f64().unwrap() * 0.15 >= 39.8));
    // A ROS map_server floor (the real GDC 2nd floor, with furniture from lidar).
    let yaml = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/maps/ros-gdc2/2.yaml"
    );
    let r = eval(&[
        "eval",
        "--env",
        "university",
        "--map",
        yaml,
        "--planners",
        "known",
        "--seeds",
        "0..1",
        "--json",
    ]);
    assert_eq!(r["planners"]["known"]["successes"], 1);
    // A PNG floor plan: a 50 m × 3 m corridor drawn at 0.05 m per pixel.
    let (w, h) = (1000u32, 60u32);
    let grey: Vec<u8> = (0..w * h)
        .map(|i| {
            if i % w < 4 || i % w >= w - 4 || i / w < 4 || i / w >= h - 4 {
                0
            } else {
                255
            }
        })
        .collect();
    let mut png = Vec::new();
    let mut encoder = png::Encoder::new(&mut png, w, h);
    encoder.set_color(png::ColorType::Grayscale);
    encoder
        .write_header()
        .unwrap()
        .write_image_data(&grey)
        .unwrap();
    let path = std::env::temp_dir().join(format!("lsp-gnn-corridor-{}.png", std::process::id()));
    std::fs::write(&path, &png).unwrap();
    let r = eval(&[
        "eval",
        "--map",
        path.to_str().unwrap(),
        "--pixel-m",
        "0.05",
        "--planners",
        "known,optimistic",
        "--seeds",
        "0..1",
        "--json",
    ]);
    assert_eq!(r["planners"]["optimistic"]["successes"], 1);
    std::fs::remove_file(&path).ok();
    for (args, expected) in [
        (vec!["eval", "--floor", "XYZ"], "no such floor"),
        (
            vec![
                "eval",
                "--env",
                "university",
                "--map",
                "/nonexistent/floor.yaml",
            ],
            "reading /nonexistent/floor.yaml",
        ),
    ] {
        let out = cli(&args);
        assert!(!out.status.success());
        assert!(
            String::from_utf8_lossy(&out.stderr).contains(expected),
            "{args:?}"
        );
    }
}

#[test]
fn soak_reports_every_item_against_known() {
    let out = cli(&[
        "soak",
        "--env",
        "jintersection",
        "--planners",
        "optimistic",
        "--estimators",
        "ps=1,nan",
        "--seeds",
        "0..4",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let items = report["items"].as_object().unwrap();
    assert_eq!(
        items.keys().map(String::as_str).collect::<Vec<_>>(),
        ["known", "lsp:nan", "lsp:ps=1", "optimistic"]
    );
    for (name, s) in items {
        assert_eq!(s["trials"], 4, "{name}");
        assert_eq!(s["failures"].as_array().unwrap().len(), 0, "{name}");
        let ratio = s["worst_ratio_to_known"][0].as_f64().unwrap();
        // Known against itself is exactly 1; nothing beats the planner that sees the whole map.
        if name == "known" {
            assert_eq!(ratio, 1.0)
        } else {
            assert!(ratio >= 1.0, "{name}: {ratio}")
        }
        assert!(s["longest_trial_steps"][0].as_u64().unwrap() > 50);
    }
    let bad = cli(&["soak", "--estimators", "psychic", "--seeds", "0..1"]);
    assert!(
        !bad.status.success()
            && String::from_utf8_lossy(&bad.stderr).contains("unknown \"psychic\"")
    );
}

#[test]
fn a_seed_that_cannot_be_built_is_its_failure_and_the_batch_carries_on() {
    // A ROS map whose free space is a 20 m corridor at 0.15 m (one pixel per cell) and a 0.3 m
    // pocket: seeds draw fine. Then the same map with the corridor narrowed to 0.45 m: nowhere to
    // draw, one clear error before any trial.
    let dir = std::env::temp_dir().join(format!("lsp-gnn-cli-seeds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write_map = |name: &str, corridor_rows: std::ops::Range<usize>| {
        let (w, h) = (140usize, 20usize);
        let mut px = vec![0u8; w * h];
        for y in corridor_rows {
            for x in 5..w - 5 {
                px[y * w + x] = 254;
            }
        }
        let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
        pgm.extend(&px);
        std::fs::write(dir.join(format!("{name}.pgm")), pgm).unwrap();
        let yaml = format!(
            "image: {name}.pgm\nresolution: 0.15\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        );
        let path = dir.join(format!("{name}.yaml"));
        std::fs::write(&path, yaml).unwrap();
        path.display().to_string()
    };
    let wide = write_map("wide", 5..15);
    let narrow = write_map("narrow", 9..12);
    let eval = |map: &str| {
        cli(&[
            "eval",
            "--env",
            "university",
            "--map",
            map,
            "--planners",
            "known",
            "--seeds",
            "0..3",
            "--json",
        ])
    };
    let out = eval(&wide);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = eval(&narrow);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty(), "no trial ran");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("nowhere to draw a start and a goal"),
        "{stderr}"
    );

    // A JSON map (the same world for every seed) whose goal is in a wall: one clear error.
    let map = dir.join("goal-in-wall.json");
    std::fs::write(
        &map,
        serde_json::json!({
            "format": "lsp-gnn-map", "version": 1, "resolution": 0.4,
            "start": {"x": 1.5, "y": 1.5, "heading": 0}, "goal": {"x": 0.5, "y": 0.5},
            "rows": ["#####", "#...#", "#####"]
        })
        .to_string(),
    )
    .unwrap();
    let out = cli(&[
        "eval",
        "--map",
        map.to_str().unwrap(),
        "--seeds",
        "0..4",
        "--json",
    ]);
    assert!(!out.status.success() && out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("goal"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_openness_model_plans_every_trial_to_the_goal() {
    // Random weights (tests/fixtures/make_openness_fixture.py): the estimates are poor, the
    // guarantee holds, and each step's graph carries the 14 features the model reads.
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/gnn-openness.onnx"
    );
    let out = cli_json(&[
        "eval",
        "--env",
        "university",
        "--floor",
        "mit-validation",
        "--planners",
        "lsp-gnn",
        "--gnn-model",
        model,
        "--seeds",
        "0..3",
        "--json",
    ]);
    let gnn = &out["planners"]["lsp-gnn"];
    assert_eq!(gnn["trials"], 3);
    assert_eq!(gnn["successes"], 3, "{gnn}");
    assert_eq!(gnn["estimate_failures"], 0, "{gnn}");
}

#[test]
fn eval_by_floor_splits_the_summary_by_floor() {
    let out = cli(&[
        "eval",
        "--env",
        "university",
        "--floor",
        "MIT-8-0,MIT-W4-1",
        "--planners",
        "known,optimistic",
        "--seeds",
        "0..6",
        "--json",
        "--by-floor",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let floors = report["floors"].as_object().unwrap();
    assert!(
        floors.keys().all(|k| k == "MIT-8-0" || k == "MIT-W4-1"),
        "{floors:?}"
    );
    // The per-floor trials add up to the whole, and so do the costs.
    for planner in ["known", "optimistic"] {
        let whole = &report["planners"][planner];
        let trials: u64 = floors
            .values()
            .map(|f| f[planner]["trials"].as_u64().unwrap())
            .sum();
        assert_eq!(trials, 6);
        let total: f64 = floors
            .values()
            .map(|f| {
                f[planner]["avg_cost_m"].as_f64().unwrap() * f[planner]["trials"].as_f64().unwrap()
            })
            .sum();
        assert!((total / 6.0 - whole["avg_cost_m"].as_f64().unwrap()).abs() < 1e-6);
    }
}

#[test]
fn bad_model_options_are_errors_naming_the_flag() {
    for (flag, value, expected) in [
        ("gnn-platt", "0.5", "expected two numbers"),
        ("gnn-platt", "a,b", "expected A,B"),
        ("gnn-platt", "-1,0", "a must be finite and positive"),
        ("gnn-fallback", "5", "expected two numbers K,T"),
        ("gnn-fallback", "a,0.3", "expected K,T"),
        (
            "gnn-fallback",
            "5,-0.3",
            "K and T must be finite and non-negative",
        ),
        (
            "oracle-ps",
            "rooms",
            "--oracle-ps rooms: expected all, room or other",
        ),
    ] {
        let out = cli(&[
            "eval",
            "--env",
            "hallway",
            "--planners",
            "lsp-gnn",
            "--seeds",
            "0..1",
            &format!("--{flag}={value}"),
        ]);
        assert!(!out.status.success(), "--{flag} {value} was accepted");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "--{flag} {value}: {stderr}");
    }
}

#[test]
fn calibration_json_scores_the_oracle_as_exact() {
    let report = cli_json(&[
        "calibration",
        "--env",
        "jintersection",
        "--planner",
        "lsp-oracle",
        "--seeds",
        "0..3",
        "--json",
    ]);
    assert_eq!(report["trials"], 3);
    assert_eq!(report["successes"], 3);
    assert!(report["predictions"].as_u64().unwrap() > 0);
    assert_eq!(report["ece"], 0.0);
    assert_eq!(report["brier"], 0.0);
    assert_eq!(report["bins"].as_array().unwrap().len(), 10);
}

#[test]
fn trace_shows_each_step_and_where_two_planners_part() {
    // Seed 5: the oracle turns where Optimistic drives on (eval: 204.60 against 428.98 cells).
    let args = ["--env", "jintersection", "--seed", "5"];
    let costs = cli_json(&[
        "eval",
        "--env",
        "jintersection",
        "--planners",
        "lsp-oracle,optimistic",
        "--seeds",
        "5..6",
        "--json",
    ]);
    let out = cli(&[
        &["trace"][..],
        &args,
        &["--planner", "lsp-oracle", "--against", "optimistic"],
    ]
    .concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<serde_json::Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("each line is one JSON object"))
        .collect();
    let of = |name: &str| -> Vec<&serde_json::Value> {
        lines.iter().filter(|l| l["planner"] == name).collect()
    };
    let (lsp, optimistic) = (of("lsp-oracle"), of("optimistic"));
    assert_eq!(lsp.len() + optimistic.len(), lines.len());
    // One line per step, as many as the steps eval counts... and the costs eval reports.
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    for (name, trace) in [("lsp-oracle", &lsp), ("optimistic", &optimistic)] {
        assert_eq!(trace[0]["step"], 0);
        assert_eq!(trace[0]["cost_cells"], 0.0);
        let cost = costs["planners"][name]["costs_cells"][0].as_f64().unwrap();
        assert!(
            stderr.contains(&format!("{cost:.2}")),
            "{name} {cost}: {stderr}"
        );
    }
    // Where they part: the first step whose end differs.
    let parted = lsp
        .iter()
        .zip(&optimistic)
        .find(|(a, b)| (&a["next_x"], &a["next_y"]) != (&b["next_x"], &b["next_y"]))
        .map(|(a, _)| a["step"].as_u64().unwrap());
    let cost = |name: &str| costs["planners"][name]["costs_cells"][0].as_f64().unwrap();
    assert!(cost("optimistic") > cost("lsp-oracle") + 100.0);
    let k = parted.expect("two trials of different costs part somewhere");
    assert!(stderr.contains(&format!("part at step {k} ")), "{stderr}");
    let near = cli(&[
        &["trace"][..],
        &args,
        &[
            "--planner",
            "lsp-oracle",
            "--against",
            "optimistic",
            "--around",
            "1",
        ],
    ]
    .concat());
    let steps: Vec<u64> = String::from_utf8(near.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["step"]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert!(
        !steps.is_empty() && steps.iter().all(|&s| s + 1 >= k && s <= k + 1),
        "{steps:?}"
    );
    // LSP explains its planned steps; Optimistic has nothing to explain.
    assert!(lsp
        .iter()
        .any(|l| !l["reason"].is_null() && !l["subgoals"].as_array().unwrap().is_empty()));
    assert!(optimistic.iter().all(|l| l["reason"].is_null()));
}
