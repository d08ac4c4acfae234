//! Evaluation: run planners over ranges of seeds and summarise their costs as the paper's tables.

use crate::env::floor::FloorPlan;
use crate::env::{university, EnvKind, World, WorldError};
use crate::plan::{Models, PlannerKind};
use crate::sim::SimConfig;
use crate::timing::BenchReport;
use crate::trial::{Trial, TrialError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Where the worlds of an evaluation come from.
#[derive(Clone, Debug)]
pub enum WorldSource {
    /// A generator: the trial's seed picks the map.
    Generated(EnvKind),
    /// One fixed map for every seed.
    Fixed(World),
    /// One imported floor (labelled): each seed draws clutter, a start and a goal on it.
    Floor(std::sync::Arc<FloorPlan>),
    /// Embedded university floors: each seed picks one, then draws as [`WorldSource::Floor`].
    Floors(Vec<&'static str>),
    /// Diagnosis: the worlds of [`WorldSource::Floors`] with every free cell's class replaced
    /// by the derived one, what a floor without labels gets
    /// ([`university::with_derived_labels`]; clutter, start and goal as before).
    Relabelled(Vec<&'static str>),
}

impl WorldSource {
    /// The world of `seed`.
    pub fn world(&self, seed: u64) -> Result<World, WorldError> {
        match self {
            WorldSource::Generated(kind) => kind.generate(seed),
            WorldSource::Fixed(world) => Ok(world.clone()),
            WorldSource::Floor(plan) => university::world_on(plan, seed),
            WorldSource::Floors(names) => university::generate_on(names, seed),
            WorldSource::Relabelled(names) => {
                let mut world = university::generate_on(names, seed)?;
                let name = university::pick(names, seed).ok_or_else(|| {
                    WorldError::Format("no university floors to draw from".into())
                })?;
                university::with_derived_labels(&mut world, university::floor_plan(name)?)?;
                Ok(world)
            }
        }
    }

    /// The name of the floor `seed` is on: the embedded floor it draws (`procedural` for a
    /// generated university seed on a procedural floor), `None` for the other sources.
    pub fn floor_name(&self, seed: u64) -> Option<String> {
        match self {
            WorldSource::Generated(EnvKind::University) => Some(
                university::floor_of(seed)
                    .unwrap_or("procedural")
                    .to_string(),
            ),
            WorldSource::Floors(names) | WorldSource::Relabelled(names) => {
                university::pick(names, seed).map(str::to_string)
            }
            _ => None,
        }
    }

    /// The environment, for generated worlds.
    pub fn env(&self) -> Option<EnvKind> {
        match self {
            WorldSource::Generated(kind) => Some(*kind),
            WorldSource::Fixed(_) => None,
            WorldSource::Floor(_) | WorldSource::Floors(_) | WorldSource::Relabelled(_) => {
                Some(EnvKind::University)
            }
        }
    }
}

/// The result of one (seed, planner) trial.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// The map seed.
    pub seed: u64,
    /// Planner name.
    pub planner: String,
    /// Reached the goal.
    pub success: bool,
    /// Distance travelled, cells.
    pub cost_cells: f64,
    /// Distance travelled, metres.
    pub cost_m: f64,
    /// Steps taken.
    pub steps: u32,
    /// The failure, if any.
    pub failure: Option<String>,
    /// Plans whose predictions were unusable (NaN, a failed model) and explored without them.
    pub estimate_failures: u32,
    /// The floor of the seed, for sources that draw one ([`WorldSource::floor_name`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub floor: Option<String>,
}

impl TrialRecord {
    /// The record of a finished trial of `seed` by `planner`.
    pub fn of(seed: u64, planner: String, stats: crate::trial::TrialStats) -> TrialRecord {
        TrialRecord {
            seed,
            planner,
            success: stats.success,
            cost_cells: stats.cost_cells,
            cost_m: stats.cost_m,
            steps: stats.steps,
            failure: stats.failure,
            estimate_failures: stats.estimate_failures,
            floor: None,
        }
    }

    /// The record of a trial that never ran (its world or trial could not be built, or it
    /// panicked): a failure with `reason`.
    pub fn not_run(seed: u64, planner: String, reason: String) -> TrialRecord {
        TrialRecord {
            seed,
            planner,
            success: false,
            cost_cells: 0.0,
            cost_m: 0.0,
            steps: 0,
            failure: Some(reason),
            estimate_failures: 0,
            floor: None,
        }
    }
}

/// Runs one trial to the end.
pub fn run_trial(
    source: &WorldSource,
    seed: u64,
    planner: PlannerKind,
    config: SimConfig,
) -> Result<TrialRecord, TrialError> {
    run_trial_with(source, seed, planner, config, &Models::default())
}

/// Like [`run_trial`], learned planners using `models` where given.
pub fn run_trial_with(
    source: &WorldSource,
    seed: u64,
    planner: PlannerKind,
    config: SimConfig,
    models: &Models,
) -> Result<TrialRecord, TrialError> {
    let mut trial = Trial::with_models(source.world(seed)?, planner, config, source.env(), models)?;
    Ok(TrialRecord::of(
        seed,
        planner.name().to_string(),
        trial.run(),
    ))
}

/// Runs one trial to the end like [`run_trial_with`], but never fails: a seed whose world or
/// trial cannot be built is that seed's failed record, with the reason; the record names the
/// seed's floor. Batches run on with the other seeds.
pub fn run_seed(
    source: &WorldSource,
    seed: u64,
    planner: PlannerKind,
    config: SimConfig,
    models: &Models,
) -> TrialRecord {
    let mut record = match run_trial_with(source, seed, planner, config, models) {
        Ok(record) => record,
        Err(e) => TrialRecord::not_run(seed, planner.name().to_string(), format!("not run: {e}")),
    };
    record.floor = source.floor_name(seed);
    record
}

/// One planner's results over the seeds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerSummary {
    /// Trials run.
    pub trials: usize,
    /// Trials that reached the goal.
    pub successes: usize,
    /// Mean cost over all trials, cells (a failed trial counts what it travelled).
    pub avg_cost_cells: f64,
    /// Mean cost over all trials, metres.
    pub avg_cost_m: f64,
    /// Cost of each trial in seed order, cells.
    pub costs_cells: Vec<f64>,
    /// Seeds and reasons of failed trials.
    pub failures: Vec<(u64, String)>,
    /// Plans, over all trials, whose predictions were unusable (NaN, a failed model) and so
    /// explored without them.
    #[serde(default)]
    pub estimate_failures: u64,
}

/// The `eval --json` object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// Environment name (or the map file).
    pub env: String,
    /// Half-open seed range `[A, B)`.
    pub seeds: [u64; 2],
    /// Per planner, keyed by the name as given.
    pub planners: BTreeMap<String, PlannerSummary>,
    /// Per floor (for sources that draw floors, when asked): the same summaries.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub floors: BTreeMap<String, BTreeMap<String, PlannerSummary>>,
}

/// Like [`summarise`], with the same summaries per floor ([`TrialRecord::floor`]).
pub fn summarise_by_floor(env: &str, seeds: [u64; 2], records: &[TrialRecord]) -> EvalReport {
    let mut by_floor: BTreeMap<String, Vec<TrialRecord>> = BTreeMap::new();
    for r in records {
        let floor = r.floor.clone().unwrap_or_else(|| env.to_string());
        by_floor.entry(floor).or_default().push(r.clone());
    }
    let mut report = summarise(env, seeds, records);
    report.floors = by_floor
        .into_iter()
        .map(|(floor, rs)| (floor, summarise(env, seeds, &rs).planners))
        .collect();
    report
}

/// Summarises `records` (any order) by planner, costs in seed order.
pub fn summarise(env: &str, seeds: [u64; 2], records: &[TrialRecord]) -> EvalReport {
    let mut planners: BTreeMap<String, Vec<&TrialRecord>> = BTreeMap::new();
    for r in records {
        planners.entry(r.planner.clone()).or_default().push(r);
    }
    let planners = planners
        .into_iter()
        .map(|(name, mut rs)| {
            rs.sort_by_key(|r| r.seed);
            let n = rs.len().max(1) as f64;
            let summary = PlannerSummary {
                trials: rs.len(),
                successes: rs.iter().filter(|r| r.success).count(),
                avg_cost_cells: rs.iter().map(|r| r.cost_cells).sum::<f64>() / n,
                avg_cost_m: rs.iter().map(|r| r.cost_m).sum::<f64>() / n,
                costs_cells: rs.iter().map(|r| r.cost_cells).collect(),
                failures: rs
                    .iter()
                    .filter_map(|r| r.failure.clone().map(|f| (r.seed, f)))
                    .collect(),
                estimate_failures: rs.iter().map(|r| u64::from(r.estimate_failures)).sum(),
            };
            (name, summary)
        })
        .collect();
    EvalReport {
        env: env.to_string(),
        seeds,
        planners,
        floors: BTreeMap::new(),
    }
}

/// Runs the trials of `seeds` one after another on this thread, timing every step's stages:
/// the `bench` measurement (the same natively and in wasm).
pub fn bench(
    source: &WorldSource,
    env_name: &str,
    planner: PlannerKind,
    seeds: std::ops::Range<u64>,
    config: SimConfig,
    models: &Models,
) -> Result<BenchReport, TrialError> {
    let mut per_step = Vec::new();
    let trials = seeds.clone().count();
    let mut cells = 0;
    let start = web_time::Instant::now();
    for seed in seeds {
        let world = source.world(seed)?;
        cells += world.grid.cells().len();
        let mut trial = Trial::with_models(world, planner, config, source.env(), models)?;
        while !trial.stats().done {
            trial.step();
            per_step.extend(trial.stage_times().copied());
        }
    }
    Ok(BenchReport::new(
        env_name,
        planner.name(),
        &per_step,
        trials,
        start.elapsed().as_secs_f64(),
        cells as f64 / trials.max(1) as f64,
    ))
}

/// Runs one trial of LSP with the stress estimator `estimator` (see
/// [`crate::estimate::stress_estimator`]); the record's planner is `lsp:<estimator>`.
pub fn run_stress_trial(
    source: &WorldSource,
    seed: u64,
    estimator: &str,
    config: SimConfig,
) -> Result<TrialRecord, String> {
    let world = source.world(seed).map_err(|e| e.to_string())?;
    let stress = crate::estimate::stress_estimator(estimator, &world, seed, config.inflation_m)?;
    let planner = crate::plan::lsp::LspPlanner::new("lsp", &world, &config, stress);
    let mut trial =
        Trial::with_planner(world, Box::new(planner), config).map_err(|e| e.to_string())?;
    Ok(TrialRecord::of(
        seed,
        format!("lsp:{estimator}"),
        trial.run(),
    ))
}

/// One planner's (or stress estimator's) soak results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SoakSummary {
    /// Trials run.
    pub trials: usize,
    /// Seeds and reasons of failed trials.
    pub failures: Vec<(u64, String)>,
    /// Largest cost / Known's cost on the same seed, and that seed.
    pub worst_ratio_to_known: (f64, u64),
    /// Most steps of a trial, and that seed.
    pub longest_trial_steps: (u32, u64),
}

/// Summarises soak `records` against Known's records of the same seeds.
pub fn summarise_soak(
    records: &[TrialRecord],
    known: &[TrialRecord],
) -> BTreeMap<String, SoakSummary> {
    let known_cost: BTreeMap<u64, f64> = known.iter().map(|r| (r.seed, r.cost_cells)).collect();
    let mut out: BTreeMap<String, SoakSummary> = BTreeMap::new();
    for r in records {
        let s = out.entry(r.planner.clone()).or_insert(SoakSummary {
            trials: 0,
            failures: Vec::new(),
            worst_ratio_to_known: (0.0, r.seed),
            longest_trial_steps: (0, r.seed),
        });
        s.trials += 1;
        if let Some(f) = &r.failure {
            s.failures.push((r.seed, f.clone()));
        }
        let ratio = r.cost_cells
            / known_cost
                .get(&r.seed)
                .copied()
                .unwrap_or(f64::NAN)
                .max(1e-9);
        if ratio > s.worst_ratio_to_known.0 {
            s.worst_ratio_to_known = (ratio, r.seed);
        }
        if r.steps > s.longest_trial_steps.0 {
            s.longest_trial_steps = (r.steps, r.seed);
        }
    }
    for s in out.values_mut() {
        s.failures.sort();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_seed_whose_world_cannot_be_built_is_a_failed_record() {
        let source = WorldSource::Floors(vec!["NO-SUCH-FLOOR"]);
        let config = EnvKind::University.sim_config();
        let record = run_seed(&source, 3, PlannerKind::Known, config, &Models::default());
        assert_eq!((record.seed, record.success, record.steps), (3, false, 0));
        let failure = record.failure.unwrap();
        assert!(
            failure.starts_with("not run:") && failure.contains("unknown floor"),
            "{failure}"
        );
        assert_eq!(record.floor.as_deref(), Some("NO-SUCH-FLOOR"));
        // The summary counts it as a trial that failed, with its reason.
        let ok = run_seed(
            &WorldSource::Generated(EnvKind::JIntersection),
            3,
            PlannerKind::Known,
            crate::sim::SimConfig::default(),
            &Models::default(),
        );
        assert!(ok.success && ok.floor.is_none());
        let report = summarise("x", [3, 4], &[ok, record_of(&source)]);
        assert_eq!(report.planners["known"].trials, 2);
        assert_eq!(report.planners["known"].successes, 1);
        assert_eq!(report.planners["known"].failures.len(), 1);
    }

    fn record_of(source: &WorldSource) -> TrialRecord {
        run_seed(
            source,
            3,
            PlannerKind::Known,
            EnvKind::University.sim_config(),
            &Models::default(),
        )
    }

    #[test]
    fn generated_university_seeds_name_their_floor() {
        let source = WorldSource::Generated(EnvKind::University);
        let names: Vec<String> = (0..40).filter_map(|s| source.floor_name(s)).collect();
        assert_eq!(names.len(), 40);
        assert!(names.iter().any(|n| n == "procedural"));
        assert!(names
            .iter()
            .all(|n| n == "procedural" || university::training_floors().contains(&n.as_str())));
    }
}
