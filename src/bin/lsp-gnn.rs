//! The lsp-gnn command line: evaluate planners over seeds, render trials, export maps.

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use lsp_gnn::env::map_json::{self, Encoding};
use lsp_gnn::env::EnvKind;
use lsp_gnn::eval::{run_seed, summarise, summarise_by_floor, TrialRecord, WorldSource};
use lsp_gnn::plan::{Models, PlannerKind};
use lsp_gnn::sim::SimConfig;
use lsp_gnn::trial::Trial;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

#[derive(Parser)]
#[command(
    name = "lsp-gnn",
    version,
    about = "Navigation under uncertainty with Learning over Subgoals (LSP-GNN)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every (seed, planner) trial and report costs (a table, or one JSON object).
    Eval {
        #[command(flatten)]
        world: WorldArgs,
        /// Comma-separated planners: known, optimistic, lsp-oracle, lsp-gnn, lsp-local.
        #[arg(long, default_value = "known,optimistic")]
        planners: String,
        /// Half-open seed range A..B.
        #[arg(long, default_value = "0..10")]
        seeds: String,
        /// Only the seeds of shard i of n (`i/n`, seeds with (seed - A) % n == i).
        #[arg(long)]
        shard: Option<String>,
        /// Print exactly one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Also summarise per floor (university seeds, `--floor`): a table, or `floors` in the
        /// JSON.
        #[arg(long)]
        by_floor: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        models: ModelArgs,
    },
    /// Draw one trial with the page's layers (the library's one renderer).
    Render {
        #[command(flatten)]
        world: WorldArgs,
        /// Map seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Planner: known, optimistic, lsp-oracle, lsp-gnn or lsp-local.
        #[arg(long, default_value = "optimistic")]
        planner: String,
        /// Pixels per cell.
        #[arg(long, default_value_t = 4)]
        scale: usize,
        /// Layers, comma-separated: truth, partial, frontiers, subgoals, graph, route, trajectory.
        #[arg(long, default_value = "truth,partial,trajectory")]
        layers: String,
        /// Also draw the skeleton graph (at `--step`, or at the end of the trial).
        #[arg(long)]
        graph: bool,
        /// Stop the trial after this many steps (default: run to the end).
        #[arg(long)]
        step: Option<u32>,
        /// Output PNG file.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        models: ModelArgs,
    },
    /// One trial step by step as JSON Lines: where the robot stood, the subgoals with their
    /// estimates, where it headed and why; `--against` also runs a second planner on the seed
    /// and reports the first step where their ways part.
    Trace {
        #[command(flatten)]
        world: WorldArgs,
        /// Map seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Planner: known, optimistic, lsp-oracle, lsp-gnn or lsp-local.
        #[arg(long, default_value = "lsp-gnn")]
        planner: String,
        /// A second planner on the same seed: prints the step where the two first stand in
        /// different places, and with `--around` only the steps near it.
        #[arg(long)]
        against: Option<String>,
        /// With `--against`: print only the steps within this many of the first divergence.
        #[arg(long)]
        around: Option<u32>,
        /// Stop after this many steps (default: run to the end).
        #[arg(long)]
        steps: Option<u32>,
        /// Orders kept per step: the best order from each of the cheapest subgoals.
        #[arg(long, default_value_t = 3)]
        alternatives: usize,
        #[command(flatten)]
        models: ModelArgs,
    },
    /// Write training data: graphs and oracle labels of sampled steps (gzip JSON Lines).
    GenData {
        #[command(flatten)]
        world: WorldArgs,
        /// Half-open seed range A..B.
        #[arg(long, default_value = "0..10")]
        seeds: String,
        /// Fraction of steps recorded (seeded per trial).
        #[arg(long, default_value_t = 0.2)]
        sample: f64,
        /// Only the seeds of shard i of n (`i/n`, seeds with (seed - A) % n == i).
        #[arg(long)]
        shard: Option<String>,
        /// Output file (.jsonl.gz).
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Who drives the trials: `known-optimistic` (Known on even seeds, Optimistic on odd) or
        /// a planner (e.g. lsp-gnn, with the environment's embedded model), for data from the
        /// states that planner visits.
        #[arg(long, default_value = "known-optimistic")]
        driver: String,
        /// How frontier cells form subgoals: `by-side` (the planners' grouping: a hallway's end
        /// and a room's doorway are two subgoals) or `connected` (the grouping before
        /// 2026-12-24, which the committed models' data had; `training/train_all.sh`).
        #[arg(long, default_value = "by-side")]
        grouping: String,
    },
    /// Time every stage of every step over whole trials, on one thread.
    Bench {
        #[command(flatten)]
        world: WorldArgs,
        /// Planner: known, optimistic, lsp-oracle, lsp-gnn or lsp-local.
        #[arg(long, default_value = "lsp-gnn")]
        planner: String,
        /// Half-open seed range A..B.
        #[arg(long, default_value = "0..10")]
        seeds: String,
        /// With `--floor`: time each named floor on its own, one row per floor (the scaling with
        /// floor area).
        #[arg(long, requires = "floor")]
        per_floor: bool,
        /// With `--per-floor`: also write per-step median and p90 against grid cells as an SVG.
        #[arg(long, requires = "per_floor")]
        svg: Option<PathBuf>,
        /// Print exactly one JSON object on stdout.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        models: ModelArgs,
    },
    /// How far a learned planner's ps can be leaned on, along its own trials: a reliability
    /// diagram, expected calibration error and Brier score against the oracle's labels, and how
    /// often a ps swings by more than 0.5 between steps with nothing revealed near the subgoal.
    Calibration {
        #[command(flatten)]
        world: WorldArgs,
        /// Planner: lsp-gnn or lsp-local (lsp-oracle as a check: ECE 0).
        #[arg(long, default_value = "lsp-gnn")]
        planner: String,
        /// Half-open seed range A..B (validation seeds: never the ones results are quoted on).
        #[arg(long, default_value = "0..50")]
        seeds: String,
        /// Bins of the reliability diagram.
        #[arg(long, default_value_t = 10)]
        bins: usize,
        /// Also write the reliability diagram as an SVG picture.
        #[arg(long)]
        svg: Option<PathBuf>,
        /// Print exactly one JSON object on stdout.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        models: ModelArgs,
    },
    /// The guarantee under load: many trials of planners and of LSP with stress estimators;
    /// reports failures, the worst cost relative to Known and the longest trial.
    Soak {
        #[command(flatten)]
        world: WorldArgs,
        /// Comma-separated planners (Known always runs, as the reference).
        #[arg(long, default_value = "optimistic,lsp-oracle")]
        planners: String,
        /// Comma-separated stress estimators for LSP: ps=0.5, ps=0, ps=1, random, nan, dead-ends (or none).
        #[arg(long, default_value = "ps=0.5,ps=0,ps=1,random,nan,dead-ends")]
        estimators: String,
        /// Half-open seed range A..B.
        #[arg(long, default_value = "0..100")]
        seeds: String,
        /// Print exactly one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        models: ModelArgs,
    },
    /// Pack amrl vector maps and MIT semantic floor plans into the embedded floor files
    /// (src/env/floors.bin, src/env/mit_floors.bin).
    PackFloors {
        /// Directory of NAME.vectormap.json files.
        #[arg(long, default_value = "../shared/maps/amrl-vectormaps")]
        dir: PathBuf,
        /// Output file.
        #[arg(long, default_value = "src/env/floors.bin")]
        out: PathBuf,
        /// Directory of the MIT floors' semantic PNGs (B-F.png).
        #[arg(long, default_value = "../shared/maps/mit-floorplans")]
        mit_dir: PathBuf,
        /// Output file for the MIT floors.
        #[arg(long, default_value = "src/env/mit_floors.bin")]
        mit_out: PathBuf,
    },
    /// Score the derived hallway / room labels (what floors without labels get) against the
    /// true labels of embedded labelled floors, per cell and per region.
    Segmentation {
        /// Labelled floors: names, `mit`, `mit-training` or `mit-validation`.
        #[arg(long, default_value = "mit-validation")]
        floor: String,
        /// Spaces merge where the clearance between them is at least this share of the smaller
        /// one's peak (default: the library's).
        #[arg(long)]
        saddle_ratio: Option<f32>,
        /// A region is a hallway when its area is at least this times its width squared.
        #[arg(long)]
        elongation: Option<f32>,
        /// Print exactly one JSON object on stdout.
        #[arg(long)]
        json: bool,
        /// Also write DIR/FLOOR.png per floor: agreeing cells in their class's colour, rooms
        /// called hallway red, hallways called room blue.
        #[arg(long)]
        png: Option<PathBuf>,
    },
    /// Export a generated world in the JSON map format.
    Map {
        /// Environment: jintersection, hallway, university or random.
        #[arg(long, default_value = "jintersection")]
        env: String,
        /// Map seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write rows run-length encoded.
        #[arg(long)]
        rle: bool,
        /// Output JSON file.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Where the worlds come from.
#[derive(clap::Args, Clone, Debug)]
struct WorldArgs {
    /// Environment: jintersection, hallway, university or random.
    #[arg(long, default_value = "jintersection")]
    env: String,
    /// A map file instead of the generator: a JSON map (the same world for every seed), or a
    /// floor plan — amrl vector map (.json array of segments), ROS map_server (.yaml beside its
    /// .pgm) or PNG — on which each seed draws clutter, start and goal as `--env university` does.
    #[arg(long)]
    map: Option<PathBuf>,
    /// Embedded university floors to draw from instead of the training floors: names (GDC1,
    /// MIT-10-0), `all`, `held-out` (the amrl floors kept out of training), `training`, `mit`
    /// (the 49 MIT floors), `mit-training` or `mit-validation` (the MIT floors split by
    /// building).
    #[arg(long, conflicts_with = "map")]
    floor: Option<String>,
    /// Metres per pixel of a PNG floor plan.
    #[arg(long, default_value_t = lsp_gnn::env::floor::DEFAULT_PNG_PIXEL_M)]
    pixel_m: f32,
    /// Diagnosis: the `--floor` floors' classes replaced by the derived hallway / room labels
    /// that floors without labels get (clutter, start and goal unchanged), to see what the
    /// labels cost on labelled floors such as the MIT ones.
    #[arg(long, requires = "floor")]
    derived_labels: bool,
}

impl WorldArgs {
    /// The source's name, the worlds, and the robot for them.
    fn source(&self) -> Result<(String, WorldSource, SimConfig)> {
        use lsp_gnn::env::{floor, semantics, university};
        let kind = EnvKind::parse(&self.env)?;
        // A floor with nowhere to draw a start and a goal is one error before any trial.
        let floor_source = |plan: floor::FloorPlan, name: String| -> Result<_> {
            university::check_floor(&plan).with_context(|| format!("loading {name}"))?;
            Ok((
                name,
                WorldSource::Floor(std::sync::Arc::new(plan)),
                EnvKind::University.sim_config(),
            ))
        };
        let labelled = |mut plan: floor::FloorPlan| {
            semantics::label(&mut plan.grid);
            plan
        };
        if let Some(list) = &self.floor {
            let names = floor_list(list)?;
            let name = format!("university floors {}", names.join(","));
            let (name, source) = if self.derived_labels {
                (name + " (derived labels)", WorldSource::Relabelled(names))
            } else {
                (name, WorldSource::Floors(names))
            };
            return Ok((name, source, EnvKind::University.sim_config()));
        }
        let Some(path) = &self.map else {
            return Ok((
                kind.name().to_string(),
                WorldSource::Generated(kind),
                kind.sim_config(),
            ));
        };
        let name = path.display().to_string();
        let read = |p: &std::path::Path| {
            std::fs::read(p).with_context(|| format!("reading {}", p.display()))
        };
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        let res = university::RESOLUTION_M;
        match extension.as_str() {
            "yaml" | "yml" => {
                let yaml = String::from_utf8(read(path)?)
                    .with_context(|| format!("{name} is not text"))?;
                let info =
                    floor::parse_ros_yaml(&yaml).with_context(|| format!("loading {name}"))?;
                let image = path
                    .parent()
                    .unwrap_or(std::path::Path::new("."))
                    .join(&info.image);
                let plan = floor::from_ros(&read(&image)?, &yaml, res)
                    .with_context(|| format!("loading {name}"))?;
                floor_source(labelled(plan), name)
            }
            "png" => {
                let plan = floor::labelled_png(&read(path)?, self.pixel_m, res)
                    .with_context(|| format!("loading {name}"))?;
                floor_source(plan, name)
            }
            _ => {
                let text = String::from_utf8(read(path)?)
                    .with_context(|| format!("{name} is not text"))?;
                if text.trim_start().starts_with('[') {
                    let plan = floor::from_vector_map(&text, res, university::WALL_THICKNESS_M)
                        .with_context(|| format!("loading {name}"))?;
                    return floor_source(labelled(plan), name);
                }
                let config = kind.sim_config();
                let world = map_json::from_json(&text, config.inflation_m)
                    .with_context(|| format!("loading {name}"))?;
                Ok((name, WorldSource::Fixed(world), config))
            }
        }
    }
}

/// ONNX files in place of the embedded models.
#[derive(clap::Args, Clone, Debug, Default)]
struct ModelArgs {
    /// An ONNX model for lsp-gnn (instead of the embedded one).
    #[arg(long)]
    gnn_model: Option<PathBuf>,
    /// An ONNX model for lsp-local (instead of the embedded one).
    #[arg(long)]
    local_model: Option<PathBuf>,
    /// Platt scaling `A,B` of lsp-gnn's ps: sigmoid(A · logit + B) (`calibration` fits it).
    #[arg(long)]
    gnn_platt: Option<String>,
    /// Platt scaling `A,B` of lsp-local's ps.
    #[arg(long)]
    local_platt: Option<String>,
    /// `K,T`: where lsp-gnn's ensemble members disagree by d on a subgoal's ps, move its
    /// properties the fraction min(1, K · max(0, d − T)) toward Optimistic's (ps 1, rs the
    /// optimistic distance).
    #[arg(long, value_name = "K,T")]
    gnn_fallback: Option<String>,
    /// How much more expected cost, as a fraction of the cheapest order's, the learned planners
    /// accept to keep to the subgoal Optimistic's route leaves through (default: the
    /// environment's, 0 to 2, see models/README.md; 0: off).
    #[arg(long, value_name = "FRACTION")]
    optimistic_margin: Option<f64>,
    /// The learned planners use W × a subgoal's estimate + (1 − W) × what they used for it
    /// last step (0 < W ≤ 1; default 1: this step's estimate only).
    #[arg(long, value_name = "W")]
    smoothing: Option<f32>,
    /// Diagnosis: the learned planners get the oracle's ps (from the true map) for the subgoals
    /// in SCOPE — all, room (the frontier borders mostly room cells) or other — and keep their
    /// own rs and re.
    #[arg(long, value_name = "SCOPE")]
    oracle_ps: Option<String>,
}

impl ModelArgs {
    fn load(&self) -> Result<Models> {
        let read = |path: &Option<PathBuf>| -> Result<Option<std::sync::Arc<[u8]>>> {
            path.as_ref()
                .map(|p| {
                    std::fs::read(p)
                        .map(Into::into)
                        .with_context(|| format!("reading model {}", p.display()))
                })
                .transpose()
        };
        let platt = |text: &Option<String>, flag: &str| -> Result<Option<[f32; 2]>> {
            let Some(text) = text else { return Ok(None) };
            let parts: Vec<f32> = text
                .split(',')
                .map(|p| p.trim().parse::<f32>())
                .collect::<Result<_, _>>()
                .with_context(|| format!("--{flag} {text}: expected A,B"))?;
            match parts[..] {
                [a, b] if a.is_finite() && a > 0.0 && b.is_finite() => Ok(Some([a, b])),
                [_, _] => bail!("--{flag} {text}: a must be finite and positive, b finite"),
                _ => bail!("--{flag} {text}: expected two numbers A,B"),
            }
        };
        if let Some(m) = self.optimistic_margin {
            if !(m.is_finite() && m >= 0.0) {
                bail!("--optimistic-margin {m}: expected a finite fraction, 0 or more");
            }
        }
        if let Some(w) = self.smoothing {
            if !(w.is_finite() && w > 0.0 && w <= 1.0) {
                bail!("--smoothing {w}: expected a weight with 0 < W <= 1");
            }
        }
        let oracle_ps = match &self.oracle_ps {
            None => None,
            Some(name) => Some(
                lsp_gnn::estimate::diagnostic::PsScope::parse(name)
                    .with_context(|| format!("--oracle-ps {name}: expected all, room or other"))?,
            ),
        };
        Ok(Models {
            oracle_ps,
            optimistic_margin: self.optimistic_margin,
            smoothing: self.smoothing,
            gnn: read(&self.gnn_model)?,
            local: read(&self.local_model)?,
            gnn_platt: platt(&self.gnn_platt, "gnn-platt")?,
            local_platt: platt(&self.local_platt, "local-platt")?,
            gnn_fallback: match &self.gnn_fallback {
                None => None,
                Some(text) => {
                    let parts: Vec<f32> = text
                        .split(',')
                        .map(|p| p.trim().parse::<f32>())
                        .collect::<Result<_, _>>()
                        .with_context(|| format!("--gnn-fallback {text}: expected K,T"))?;
                    match parts[..] {
                        [k, t] if k.is_finite() && k >= 0.0 && t.is_finite() && t >= 0.0 => {
                            Some([k, t])
                        }
                        [_, _] => {
                            bail!("--gnn-fallback {text}: K and T must be finite and non-negative")
                        }
                        _ => bail!("--gnn-fallback {text}: expected two numbers K,T"),
                    }
                }
            },
        })
    }
}

struct TraceArgs<'a> {
    world: &'a WorldArgs,
    seed: u64,
    planner: &'a str,
    against: Option<&'a str>,
    around: Option<u32>,
    steps: Option<u32>,
    alternatives: usize,
    models: &'a ModelArgs,
}

/// `trace`: one planner's steps as JSON Lines on stdout (each line also names the planner),
/// the first divergence from `--against` on stderr.
fn trace(a: TraceArgs) -> Result<()> {
    if a.around.is_some() && a.against.is_none() {
        bail!("--around needs --against (the steps around where two planners part)");
    }
    let (_, source, config) = a.world.source()?;
    let models = a.models.load()?;
    let run = |name: &str| -> Result<(PlannerKind, Vec<lsp_gnn::trace::StepTrace>, Trial)> {
        let kind = PlannerKind::parse(name).map_err(anyhow::Error::msg)?;
        let mut trial =
            Trial::with_models(source.world(a.seed)?, kind, config, source.env(), &models)?;
        let steps = lsp_gnn::trace::trace_trial(&mut trial, a.steps, a.alternatives);
        Ok((kind, steps, trial))
    };
    let (kind, steps, trial) = run(a.planner)?;
    // The steps printed: all, or those within `--around` of where the two planners part.
    let mut window = 0..=u32::MAX;
    let mut traces = vec![(kind, steps)];
    if let Some(other) = a.against {
        let (other_kind, other_steps, other_trial) = run(other)?;
        let parted = lsp_gnn::trace::first_divergence(&traces[0].1, &other_steps);
        let how = parted.map_or("never part".to_string(), |k| format!("part at step {k}"));
        eprintln!(
            "{} and {} {how} (costs {:.2} and {:.2} cells)",
            kind.name(),
            other_kind.name(),
            trial.stats().cost_cells,
            other_trial.stats().cost_cells
        );
        if let (Some(r), Some(k)) = (a.around, parted) {
            window = k.saturating_sub(r)..=k.saturating_add(r);
        }
        traces.push((other_kind, other_steps));
    }
    for (kind, steps) in &traces {
        for step in steps.iter().filter(|s| window.contains(&s.step)) {
            let mut line = serde_json::to_value(step)?;
            line["planner"] = serde_json::Value::from(kind.name());
            println!("{line}");
        }
    }
    Ok(())
}

/// `i/n` → (i, n), or (0, 1) for no shard.
fn parse_shard(shard: Option<&str>) -> Result<(u64, u64)> {
    let Some(text) = shard else { return Ok((0, 1)) };
    let parsed = text
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?)));
    match parsed {
        Some((i, n)) if n > 0 && i < n => Ok((i, n)),
        _ => bail!("--shard {text:?}: expected i/n with 0 <= i < n, e.g. 0/4"),
    }
}

fn parse_seeds(text: &str) -> Result<[u64; 2]> {
    let (a, b) = text
        .split_once("..")
        .with_context(|| format!("--seeds {text:?}: expected A..B, e.g. 0..40"))?;
    let a: u64 = a
        .trim()
        .parse()
        .with_context(|| format!("--seeds {text:?}: {a:?} is not a seed"))?;
    let b: u64 = b
        .trim()
        .parse()
        .with_context(|| format!("--seeds {text:?}: {b:?} is not a seed"))?;
    if b <= a {
        bail!("--seeds {text:?}: the range is empty (the end is exclusive)");
    }
    Ok([a, b])
}

fn parse_planners(text: &str) -> Result<Vec<PlannerKind>> {
    let planners: Vec<PlannerKind> = text
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| PlannerKind::parse(s).map_err(anyhow::Error::msg))
        .collect::<Result<_>>()?;
    if planners.is_empty() {
        bail!("--planners is empty: give at least one of known, optimistic, lsp-oracle, lsp-gnn, lsp-local");
    }
    Ok(planners)
}

struct EvalArgs<'a> {
    world: &'a WorldArgs,
    planners: &'a str,
    seeds: &'a str,
    shard: Option<&'a str>,
    json: bool,
    by_floor: bool,
    threads: Option<usize>,
    models: &'a ModelArgs,
}

fn eval(args: EvalArgs) -> Result<()> {
    let EvalArgs {
        world,
        planners,
        seeds,
        shard,
        json,
        by_floor,
        threads,
        models,
    } = args;
    let (env_name, source, config) = world.source()?;
    let planners = parse_planners(planners)?;
    let [a, b] = parse_seeds(seeds)?;
    let (index, count) = parse_shard(shard)?;
    let models = models.load()?;
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .ok();
    }
    let jobs: Vec<(u64, PlannerKind)> = (a..b)
        .filter(|s| (s - a) % count == index)
        .flat_map(|s| planners.iter().map(move |&p| (s, p)))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {elapsed} elapsed, eta {eta}")
            .expect("valid template"),
    );
    // A seed whose world cannot be built is that seed's failure; the batch carries on.
    let records: Vec<TrialRecord> = jobs
        .par_iter()
        .map(|&(seed, planner)| {
            let r = run_seed(&source, seed, planner, config, &models);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let report = if by_floor {
        summarise_by_floor(&env_name, [a, b], &records)
    } else {
        summarise(&env_name, [a, b], &records)
    };
    let failed = records.iter().filter(|r| !r.success).count();
    let outcome = if failed == 0 {
        Ok(())
    } else {
        Err(anyhow::anyhow!(
            "{failed} of {} trials failed",
            records.len()
        ))
    };
    if json {
        println!("{}", serde_json::to_string(&report)?);
        return outcome;
    }
    println!("{env_name}, seeds {a}..{b}");
    println!(
        "{:<12} {:>7} {:>10} {:>16} {:>14}",
        "planner", "trials", "successes", "avg cost (cells)", "avg cost (m)"
    );
    for p in &planners {
        let s = &report.planners[p.name()];
        println!(
            "{:<12} {:>7} {:>10} {:>16.2} {:>14.2}",
            p.name(),
            s.trials,
            s.successes,
            s.avg_cost_cells,
            s.avg_cost_m
        );
        for (seed, reason) in &s.failures {
            println!("  seed {seed} failed: {reason}");
        }
    }
    if by_floor {
        print_floor_table(&planners, &report);
    }
    outcome
}

/// The per-floor table of `eval --by-floor`: trials, each planner's average cost (m) and, with
/// both planners, LSP-GNN against Optimistic.
fn print_floor_table(planners: &[PlannerKind], report: &lsp_gnn::eval::EvalReport) {
    println!();
    print!("{:<16} {:>6}", "floor", "seeds");
    for p in planners {
        print!(" {:>12}", p.name());
    }
    println!(" {:>16}", "gnn vs optimistic");
    for (floor, summaries) in &report.floors {
        let seeds = summaries.values().map(|s| s.trials).max().unwrap_or(0);
        print!("{floor:<16} {seeds:>6}");
        for p in planners {
            match summaries.get(p.name()) {
                Some(s) => print!(" {:>12.2}", s.avg_cost_m),
                None => print!(" {:>12}", "-"),
            }
        }
        match (summaries.get("lsp-gnn"), summaries.get("optimistic")) {
            (Some(g), Some(o)) if o.avg_cost_m > 0.0 => {
                println!(" {:>+15.1}%", 100.0 * (g.avg_cost_m / o.avg_cost_m - 1.0))
            }
            _ => println!(" {:>16}", "-"),
        }
    }
}

fn soak(
    world: &WorldArgs,
    planners: &str,
    estimators: &str,
    seeds: &str,
    json: bool,
    threads: Option<usize>,
    models: &ModelArgs,
) -> Result<()> {
    let (env_name, source, config) = world.source()?;
    let mut planners = parse_planners(planners)?;
    planners.retain(|&p| p != PlannerKind::Known);
    let estimators: Vec<&str> = estimators
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty() && *s != "none")
        .collect();
    for e in &estimators {
        if !lsp_gnn::estimate::STRESS_ESTIMATORS.contains(e) {
            bail!(
                "--estimators: unknown {e:?} (expected: {})",
                lsp_gnn::estimate::STRESS_ESTIMATORS.join(", ")
            );
        }
    }
    let [a, b] = parse_seeds(seeds)?;
    let models = models.load()?;
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .ok();
    }
    // Jobs: Known, each planner and each stress estimator, for every seed.
    let items: Vec<Result<PlannerKind, &str>> = std::iter::once(Ok(PlannerKind::Known))
        .chain(planners.iter().map(|&p| Ok(p)))
        .chain(estimators.iter().map(|&e| Err(e)))
        .collect();
    let jobs: Vec<(u64, &Result<PlannerKind, &str>)> = (a..b)
        .flat_map(|s| items.iter().map(move |i| (s, i)))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {elapsed} elapsed, eta {eta}")
            .expect("valid template"),
    );
    let start = std::time::Instant::now();
    // A panic anywhere is caught and counted: the soak reports it instead of dying.
    let records: Vec<TrialRecord> =
        jobs.par_iter()
            .map(|&(seed, item)| {
                let name = match item {
                    Ok(p) => p.name().to_string(),
                    Err(e) => format!("lsp:{e}"),
                };
                // A seed whose world cannot be built is that seed's failure, as in eval.
                let run = std::panic::catch_unwind(|| match item {
                    Ok(p) => run_seed(&source, seed, *p, config, &models),
                    Err(e) => lsp_gnn::eval::run_stress_trial(&source, seed, e, config)
                        .unwrap_or_else(|e| {
                            TrialRecord::not_run(seed, name.clone(), format!("not run: {e}"))
                        }),
                });
                bar.inc(1);
                run.unwrap_or_else(|_| TrialRecord::not_run(seed, name, "panicked".into()))
            })
            .collect();
    bar.finish_and_clear();
    let known: Vec<TrialRecord> = records
        .iter()
        .filter(|r| r.planner == "known")
        .cloned()
        .collect();
    let summary = lsp_gnn::eval::summarise_soak(&records, &known);
    let seconds = start.elapsed().as_secs_f64();
    if json {
        println!(
            "{}",
            serde_json::json!({"env": env_name, "seeds": [a, b], "seconds": seconds, "items": summary})
        );
    } else {
        println!(
            "{env_name}, seeds {a}..{b}: {} trials in {seconds:.1} s",
            records.len()
        );
        println!(
            "{:<16} {:>7} {:>9} {:>22} {:>20}",
            "planner", "trials", "failures", "worst cost / Known", "longest trial"
        );
        for (name, s) in &summary {
            let (ratio, rs) = s.worst_ratio_to_known;
            let (steps, ls) = s.longest_trial_steps;
            println!(
                "{name:<16} {:>7} {:>9} {ratio:>13.2}× (seed {rs:>4}) {steps:>7} steps (seed {ls})",
                s.trials,
                s.failures.len()
            );
            for (seed, reason) in s.failures.iter().take(5) {
                println!("  seed {seed} failed: {reason}");
            }
        }
    }
    if summary.values().any(|s| !s.failures.is_empty()) {
        bail!("the soak had failures");
    }
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn gen_data(
    world: &WorldArgs,
    seeds: &str,
    sample: f64,
    shard: Option<&str>,
    out: &PathBuf,
    threads: Option<usize>,
    driver: &str,
    grouping: &str,
) -> Result<()> {
    use lsp_gnn::frontier::Grouping;
    use std::io::Write;
    let grouping = match grouping {
        "by-side" => Grouping::BySide,
        "connected" => Grouping::Connected,
        other => bail!("--grouping {other}: expected by-side or connected"),
    };
    let (env_name, source, config) = world.source()?;
    let driver = match driver {
        "known-optimistic" => None,
        name => match parse_planners(name)?.as_slice() {
            [planner] => Some(*planner),
            _ => bail!("--driver {name}: expected known-optimistic or one planner"),
        },
    };
    // Samples name the environment whose model reads them.
    let data_env = source
        .env()
        .map_or_else(|| env_name.clone(), |k| k.name().to_string());
    let [a, b] = parse_seeds(seeds)?;
    if !(0.0..=1.0).contains(&sample) || sample.is_nan() {
        bail!("--sample {sample}: expected a fraction between 0 and 1");
    }
    let (index, count) = parse_shard(shard)?;
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .ok();
    }
    let chosen: Vec<u64> = (a..b).filter(|s| (s - a) % count == index).collect();
    let bar = ProgressBar::new(chosen.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} trials, {elapsed} elapsed, eta {eta}")
            .expect("valid template"),
    );
    // A seed whose world or trial cannot be built is reported and skipped; the rest carry on.
    let per_seed: Vec<Result<Vec<String>, String>> = chosen
        .par_iter()
        .map(|&seed| {
            let samples = source
                .world(seed)
                .map_err(|e| e.to_string())
                .and_then(|world| {
                    let (planner, env) = match driver {
                        None => (lsp_gnn::dataset::driver(seed), None),
                        Some(planner) => (planner, source.env()),
                    };
                    lsp_gnn::dataset::samples_driven_by(
                        &data_env, seed, world, sample, config, planner, env, grouping,
                    )
                    .map_err(|e| e.to_string())
                })
                .map_err(|e| format!("seed {seed} not run: {e}"));
            bar.inc(1);
            samples.map(|samples| {
                samples
                    .iter()
                    .map(|s| serde_json::to_string(s).expect("samples serialise"))
                    .collect()
            })
        })
        .collect();
    bar.finish_and_clear();
    let failures: Vec<&String> = per_seed.iter().filter_map(|r| r.as_ref().err()).collect();
    for f in &failures {
        eprintln!("{f}");
    }
    let file = std::fs::File::create(out).with_context(|| format!("creating {}", out.display()))?;
    let mut writer = flate2::write::GzEncoder::new(
        std::io::BufWriter::new(file),
        flate2::Compression::default(),
    );
    let mut lines = 0usize;
    for line in per_seed.iter().filter_map(|r| r.as_ref().ok()).flatten() {
        writeln!(writer, "{line}")?;
        lines += 1;
    }
    writer.finish()?.flush()?;
    eprintln!(
        "{lines} samples from {} trials -> {}",
        chosen.len() - failures.len(),
        out.display()
    );
    if !failures.is_empty() {
        bail!(
            "{} of {} seeds could not be run",
            failures.len(),
            chosen.len()
        );
    }
    Ok(())
}

/// The names `--floor` gives: floor names and the sets of [`WorldArgs::floor`].
/// `bench --per-floor`: each floor of `--floor` timed on its own.
fn bench_per_floor(
    world: &WorldArgs,
    planner: &str,
    seeds: &str,
    svg: Option<&std::path::Path>,
    json: bool,
    models: &ModelArgs,
) -> Result<()> {
    let planner = PlannerKind::parse(planner).map_err(anyhow::Error::msg)?;
    let [a, b] = parse_seeds(seeds)?;
    let names = floor_list(world.floor.as_deref().unwrap_or_default())?;
    let (_, _, config) = world.source()?;
    let models = models.load()?;
    let mut reports = Vec::new();
    if !json {
        println!(
            "{}, seeds {a}..{b} per floor, one thread; per-step total, ms",
            planner.name()
        );
        println!(
            "{:<12} {:>9} {:>6} {:>8} {:>8} {:>8}",
            "floor", "cells", "steps", "median", "p90", "graph"
        );
    }
    for name in names {
        let source = WorldSource::Floors(vec![name]);
        let report = lsp_gnn::eval::bench(&source, name, planner, a..b, config, &models)?;
        if !json {
            println!(
                "{name:<12} {:>9.0} {:>6} {:>8.3} {:>8.3} {:>8.3}",
                report.grid_cells,
                report.steps,
                report.stages["total"].median_ms,
                report.stages["total"].p90_ms,
                report.stages["graph"].median_ms
            );
        }
        reports.push(report);
    }
    if let Some(path) = svg {
        std::fs::write(path, lsp_gnn::timing::scaling_svg(&reports))
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if json {
        let out =
            serde_json::json!({ "planner": planner.name(), "seeds": [a, b], "floors": reports });
        println!("{out}");
    }
    Ok(())
}

fn floor_list(list: &str) -> Result<Vec<&'static str>> {
    use lsp_gnn::env::university;
    let all = university::floor_names();
    let mut names = Vec::new();
    for item in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match item {
            "all" => names.extend(&all),
            "held-out" => names.extend(university::HELD_OUT),
            "training" => names.extend(university::training_floors()),
            "mit" => names.extend(university::mit_floor_names()),
            "mit-training" => names.extend(university::mit_training_floors()),
            "mit-validation" => names.extend(university::mit_validation_floors()),
            _ => names.push(
                *all.iter()
                    .find(|n| n.eq_ignore_ascii_case(item))
                    .with_context(|| {
                        format!(
                    "--floor {item:?}: no such floor (floors: {}, or all, held-out, training, \
                     mit, mit-training, mit-validation)",
                    all.join(", ")
                )
                    })?,
            ),
        }
    }
    if names.is_empty() {
        bail!("--floor is empty: name floors, held-out, training, mit, mit-training or mit-validation");
    }
    Ok(names)
}

fn calibration(
    world: &WorldArgs,
    planner: &str,
    seeds: &str,
    bins: usize,
    svg: Option<&std::path::Path>,
    json: bool,
    models: &ModelArgs,
) -> Result<()> {
    use lsp_gnn::calibration::{trial_predictions, CalibrationReport, QUIET_RADIUS_M, SWING};
    let (env_name, source, config) = world.source()?;
    let planner = PlannerKind::parse(planner).map_err(anyhow::Error::msg)?;
    let [a, b] = parse_seeds(seeds)?;
    let models = models.load()?;
    let bar = ProgressBar::new(b - a);
    let trials = (a..b)
        .into_par_iter()
        .map(|seed| {
            let t = trial_predictions(&source, seed, planner, config, &models)
                .with_context(|| format!("seed {seed}"));
            bar.inc(1);
            t
        })
        .collect::<Result<Vec<_>>>()?;
    bar.finish_and_clear();
    let report = CalibrationReport::new(&env_name, planner.name(), [a, b], &trials, bins);
    if let Some(path) = svg {
        std::fs::write(path, report.svg())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    if json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{env_name}, {}, seeds {a}..{b}: {} trials ({} reached the goal), {} predictions, {:.1}% lead to the goal",
        report.planner,
        report.trials,
        report.successes,
        report.predictions,
        100.0 * report.positive_rate
    );
    println!(
        "{:>12} {:>8} {:>10} {:>10}",
        "ps bin", "count", "mean ps", "observed"
    );
    for bin in &report.bins {
        let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        println!(
            "{:>12} {:>8} {:>10} {:>10}",
            format!("{:.1}-{:.1}", bin.lower, bin.upper),
            bin.count,
            show(bin.mean_predicted),
            show(bin.observed)
        );
    }
    println!("ECE {:.4}, Brier {:.4}", report.ece, report.brier);
    println!(
        "Platt scaling that fits these labels: --{}-platt {:.4},{:.4}",
        if planner == PlannerKind::LspLocal {
            "local"
        } else {
            "gnn"
        },
        report.platt[0],
        report.platt[1]
    );
    println!(
        "swings (|Δps| > {SWING} with nothing revealed within {QUIET_RADIUS_M} m): {} of {} step pairs ({:.2}%)",
        report.swings,
        report.quiet_pairs,
        100.0 * report.swing_rate
    );
    Ok(())
}

fn segmentation(
    list: &str,
    settings: lsp_gnn::env::semantics::Settings,
    json: bool,
    png: Option<&Path>,
) -> Result<()> {
    use lsp_gnn::env::{semantics, university, Cell, SemanticClass};
    let names = floor_list(list)?;
    if let Some(dir) = png {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let per_floor: Vec<(&str, semantics::Agreement)> = names
        .par_iter()
        .map(|&name| {
            let plan = university::floor_plan(name)?;
            let derived = semantics::relabelled(&plan.grid, settings);
            if let Some(dir) = png {
                let (room, hallway) = (Cell::Free(SemanticClass::Room), Cell::HALLWAY);
                let mut shown = plan.grid.clone();
                for (t, &d) in shown.cells_mut().iter_mut().zip(derived.cells()) {
                    if *t == room && d == hallway {
                        *t = Cell::Free(SemanticClass::Red);
                    } else if *t == hallway && d == room {
                        *t = Cell::Free(SemanticClass::Blue);
                    }
                }
                let path = dir.join(format!("{name}.png"));
                let bytes = lsp_gnn::render::render_grid(&shown, 2).to_png()?;
                std::fs::write(&path, bytes)
                    .with_context(|| format!("writing {}", path.display()))?;
            }
            Ok((name, semantics::agreement_of(&plan.grid, &derived)))
        })
        .collect::<Result<_>>()?;
    let mut total = semantics::Agreement::default();
    for (_, a) in &per_floor {
        total.add(a);
    }
    let share = |k: usize, n: usize| 100.0 * k as f64 / n.max(1) as f64;
    if json {
        let floors: std::collections::BTreeMap<&str, &semantics::Agreement> =
            per_floor.iter().map(|(n, a)| (*n, a)).collect();
        println!("{}", serde_json::json!({"floors": floors, "total": total}));
        return Ok(());
    }
    println!(
        "{:<14} {:>9} {:>8} {:>8} {:>8} {:>12} {:>12}",
        "floor", "cells", "agree %", "regions", "agree %", "room→hall %", "hall→room %"
    );
    for (name, a) in per_floor
        .iter()
        .map(|(n, a)| (*n, a))
        .chain([("all", &total)])
    {
        println!(
            "{name:<14} {:>9} {:>8.1} {:>8} {:>8.1} {:>12.1} {:>12.1}",
            a.cells,
            share(a.cells_agreeing, a.cells),
            a.regions,
            share(a.regions_agreeing, a.regions),
            share(a.rooms_called_hallway, a.cells),
            share(a.hallways_called_room, a.cells)
        );
    }
    Ok(())
}

fn main() -> Result<()> {
    match Cli::parse().command {
        Command::Eval {
            world,
            planners,
            seeds,
            shard,
            json,
            by_floor,
            threads,
            models,
        } => eval(EvalArgs {
            world: &world,
            planners: &planners,
            seeds: &seeds,
            shard: shard.as_deref(),
            json,
            by_floor,
            threads,
            models: &models,
        }),
        Command::Render {
            world,
            seed,
            planner,
            scale,
            layers,
            graph,
            step,
            out,
            models,
        } => {
            let mut layers = lsp_gnn::render::Layers::from_names(layers.split(',').map(str::trim))
                .map_err(anyhow::Error::msg)?;
            layers.graph |= graph;
            let (_, source, config) = world.source()?;
            let planner = PlannerKind::parse(&planner).map_err(anyhow::Error::msg)?;
            let mut trial = Trial::with_models(
                source.world(seed)?,
                planner,
                config,
                source.env(),
                &models.load()?,
            )?;
            while !trial.stats().done && step.is_none_or(|s| trial.stats().steps < s) {
                trial.step();
            }
            let stats = trial.stats();
            let image = lsp_gnn::render::render_layers(&trial, scale, &layers);
            std::fs::write(&out, image.to_png()?)
                .with_context(|| format!("writing {}", out.display()))?;
            eprintln!(
                "{}: {} after {} steps, cost {:.2} cells ({:.2} m) -> {}",
                planner.name(),
                match (stats.success, stats.done) {
                    (true, _) => "reached the goal",
                    (false, true) => "failed",
                    (false, false) => "stopped as asked (--step)",
                },
                stats.steps,
                stats.cost_cells,
                stats.cost_m,
                out.display()
            );
            Ok(())
        }
        Command::Trace {
            world,
            seed,
            planner,
            against,
            around,
            steps,
            alternatives,
            models,
        } => trace(TraceArgs {
            world: &world,
            seed,
            planner: &planner,
            against: against.as_deref(),
            around,
            steps,
            alternatives,
            models: &models,
        }),
        Command::GenData {
            world,
            seeds,
            sample,
            shard,
            out,
            threads,
            driver,
            grouping,
        } => gen_data(
            &world,
            &seeds,
            sample,
            shard.as_deref(),
            &out,
            threads,
            &driver,
            &grouping,
        ),
        Command::Bench {
            world,
            planner,
            seeds,
            per_floor: true,
            svg,
            json,
            models,
        } => bench_per_floor(&world, &planner, &seeds, svg.as_deref(), json, &models),
        Command::Bench {
            world,
            planner,
            seeds,
            json,
            models,
            ..
        } => {
            let (env_name, source, config) = world.source()?;
            let planner = PlannerKind::parse(&planner).map_err(anyhow::Error::msg)?;
            let [a, b] = parse_seeds(&seeds)?;
            let report =
                lsp_gnn::eval::bench(&source, &env_name, planner, a..b, config, &models.load()?)?;
            if json {
                println!("{}", serde_json::to_string(&report)?);
                return Ok(());
            }
            println!(
                "{env_name}, {}, seeds {a}..{b}: {} steps, {:.2} trials/s (one thread)",
                report.planner, report.steps, report.trials_per_s
            );
            println!(
                "{:<10} {:>10} {:>10} {:>10}",
                "stage", "median ms", "p90 ms", "max ms"
            );
            let names = lsp_gnn::timing::Stage::ALL.map(|s| s.name());
            for name in names.iter().chain(&["total"]) {
                let s = &report.stages[*name];
                println!(
                    "{name:<10} {:>10.3} {:>10.3} {:>10.3}",
                    s.median_ms, s.p90_ms, s.max_ms
                );
            }
            Ok(())
        }
        Command::Calibration {
            world,
            planner,
            seeds,
            bins,
            svg,
            json,
            models,
        } => calibration(
            &world,
            &planner,
            &seeds,
            bins,
            svg.as_deref(),
            json,
            &models,
        ),
        Command::Soak {
            world,
            planners,
            estimators,
            seeds,
            json,
            threads,
            models,
        } => soak(
            &world,
            &planners,
            &estimators,
            &seeds,
            json,
            threads,
            &models,
        ),
        Command::PackFloors {
            dir,
            out,
            mit_dir,
            mit_out,
        } => {
            let pngs = lsp_gnn::env::university::read_semantic_pngs(&mit_dir)
                .map_err(anyhow::Error::msg)?;
            let bytes = lsp_gnn::env::university::pack_pngs(&pngs);
            std::fs::write(&mit_out, &bytes)
                .with_context(|| format!("writing {}", mit_out.display()))?;
            eprintln!(
                "{} MIT floors -> {} ({} bytes)",
                pngs.len(),
                mit_out.display(),
                bytes.len()
            );
            let floors =
                lsp_gnn::env::university::read_vector_maps(&dir).map_err(anyhow::Error::msg)?;
            let bytes = lsp_gnn::env::university::pack(&floors);
            std::fs::write(&out, &bytes).with_context(|| format!("writing {}", out.display()))?;
            eprintln!(
                "{} floors, {} segments -> {} ({} bytes)",
                floors.len(),
                floors.iter().map(|f| f.segments.len()).sum::<usize>(),
                out.display(),
                bytes.len()
            );
            Ok(())
        }
        Command::Segmentation {
            floor,
            saddle_ratio,
            elongation,
            json,
            png,
        } => {
            let defaults = lsp_gnn::env::semantics::Settings::default();
            let settings = lsp_gnn::env::semantics::Settings {
                saddle_ratio: saddle_ratio.unwrap_or(defaults.saddle_ratio),
                elongation: elongation.unwrap_or(defaults.elongation),
            };
            segmentation(&floor, settings, json, png.as_deref())
        }
        Command::Map {
            env,
            seed,
            rle,
            out,
        } => {
            let world = EnvKind::parse(&env)?.generate(seed)?;
            let encoding = if rle { Encoding::Rle } else { Encoding::Rows };
            std::fs::write(&out, map_json::to_json(&world, encoding))
                .with_context(|| format!("writing {}", out.display()))?;
            Ok(())
        }
    }
}
