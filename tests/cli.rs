//! The CLI's contracts: `eval --json` prints exactly one object of the documented shape, `map`
//! writes a loadable map, `render` a PNG, and bad arguments fail with a message.

use std::process::Command;

fn cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lsp-gnn")).args(args).output().expect("the CLI runs")
}

#[test]
fn eval_json_has_the_documented_shape() {
    let out = cli(&["eval", "--env", "jintersection", "--planners", "known,optimistic", "--seeds", "2..5", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let report: serde_json::Value = serde_json::from_str(text.trim()).expect("stdout is one JSON object");
    assert_eq!(report["env"], "jintersection");
    assert_eq!(report["seeds"], serde_json::json!([2, 5]));
    for planner in ["known", "optimistic"] {
        let p = &report["planners"][planner];
        assert_eq!(p["trials"], 3);
        assert_eq!(p["successes"], 3);
        let costs: Vec<f64> = p["costs_cells"].as_array().unwrap().iter().map(|c| c.as_f64().unwrap()).collect();
        assert_eq!(costs.len(), 3);
        let avg = costs.iter().sum::<f64>() / 3.0;
        assert!((p["avg_cost_cells"].as_f64().unwrap() - avg).abs() < 1e-9);
        assert!((p["avg_cost_m"].as_f64().unwrap() - avg * 0.4).abs() < 1e-4);
    }
}

#[test]
fn map_and_render_write_files() {
    let dir = std::env::temp_dir().join(format!("lsp-gnn-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let map = dir.join("map.json");
    assert!(cli(&["map", "--env", "hallway", "--seed", "7", "--out", map.to_str().unwrap()]).status.success());
    let world = lsp_gnn::env::map_json::from_json(&std::fs::read_to_string(&map).unwrap(), 0.75).unwrap();
    assert_eq!(world, lsp_gnn::env::EnvKind::ParallelHallway.generate(7));
    let png = dir.join("trial.png");
    let out = cli(&["render", "--map", map.to_str().unwrap(), "--planner", "known", "--scale", "2", "--out", png.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(&std::fs::read(&png).unwrap()[..8], b"\x89PNG\r\n\x1a\n");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_fail_with_a_message() {
    for (args, expected) in [
        (vec!["eval", "--env", "maze"], "unknown environment \"maze\""),
        (vec!["eval", "--planners", "known,teleport"], "unknown planner \"teleport\""),
        (vec!["eval", "--seeds", "5..5"], "the range is empty"),
        (vec!["eval", "--seeds", "x..5"], "is not a seed"),
        (vec!["eval", "--map", "/nonexistent/map.json"], "reading /nonexistent/map.json"),
    ] {
        let out = cli(&args);
        assert!(!out.status.success(), "{args:?} should fail");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}
