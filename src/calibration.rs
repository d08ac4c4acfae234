//! How far a learned planner's predictions can be leaned on: along the planner's own trials,
//! every subgoal's predicted `ps` against the oracle's label on the true map (calibration: a
//! reliability diagram, the expected calibration error and the Brier score), and how often a
//! subgoal's `ps` swings by more than [`SWING`] between consecutive steps although nothing near
//! it was revealed (stability).

use crate::estimate::oracle::OracleEstimator;
use crate::estimate::{EstimatorInput, SubgoalEstimator};
use crate::eval::WorldSource;
use crate::plan::{Models, PlannerKind};
use crate::sim::SimConfig;
use crate::trial::{Trial, TrialError};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// A change of `ps` larger than this between consecutive steps is a swing.
pub const SWING: f32 = 0.5;
/// A swing counts only when no cell within this distance (metres) of the subgoal was revealed
/// between the two steps.
pub const QUIET_RADIUS_M: f32 = 2.0;

/// What one trial's predictions were: `(predicted ps, oracle label)` for every subgoal of every
/// step, and the swing counts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrialPredictions {
    /// Whether the trial reached the goal.
    pub success: bool,
    /// `(ps, label)` per subgoal per planned step; the label is 1 when the subgoal leads to the
    /// goal on the true map.
    pub pairs: Vec<(f32, f32)>,
    /// Consecutive-step pairs of the same subgoal with nothing revealed near it.
    pub quiet_pairs: usize,
    /// Of those, how many changed `ps` by more than [`SWING`].
    pub swings: usize,
}

/// Follows one trial of `planner` on the world of `seed`, recording its predictions.
pub fn trial_predictions(
    source: &WorldSource,
    seed: u64,
    planner: PlannerKind,
    config: SimConfig,
    models: &Models,
) -> Result<TrialPredictions, TrialError> {
    let world = source.world(seed)?;
    let mut oracle = OracleEstimator::new(&world, config.inflation_m);
    let quiet_cells = QUIET_RADIUS_M / world.resolution;
    let mut trial = Trial::with_models(world, planner, config, source.env(), models)?;
    let mut out = TrialPredictions::default();
    let mut last_ps: HashMap<u32, f32> = HashMap::new();
    while !trial.stats().done {
        let seen = trial.partial().grid.clone();
        let pose = trial.pose();
        trial.step();
        let views = trial.subgoals();
        // No plan this step (the last move onto the goal), or one straight to the goal in sight:
        // nothing was predicted.
        if trial.stage_times().is_none() || views.is_empty() {
            continue;
        }
        let subgoals: Vec<_> = views.iter().map(|v| v.subgoal.clone()).collect();
        let input = EstimatorInput {
            partial: &seen,
            robot: pose,
            goal: trial.world().goal,
            subgoals: &subgoals,
            resolution: trial.world().resolution,
            frontier: None,
        };
        let labels = oracle
            .estimate(&input)
            .map_err(|e| TrialError::Planner(format!("oracle labels: {e}")))?;
        let revealed = &trial.partial().newly_revealed;
        let width = seen.width();
        let mut current = HashMap::new();
        for (view, label) in views.iter().zip(&labels) {
            let ps = view.properties.ps;
            out.pairs.push((ps, label.ps));
            if let Some(&before) = last_ps.get(&view.subgoal.id) {
                out.quiet_pairs += 1;
                out.swings += usize::from((ps - before).abs() > SWING);
            }
            current.insert(view.subgoal.id, ps);
        }
        // Only subgoals with nothing revealed near them after this step carry into the next.
        current.retain(|id, _| {
            let view = views.iter().find(|v| v.subgoal.id == *id);
            view.is_some_and(|v| {
                let p = v.subgoal.point;
                revealed.iter().all(|&c| {
                    let (x, y) = ((c % width) as f32 + 0.5, (c / width) as f32 + 0.5);
                    (x - p.x).hypot(y - p.y) > quiet_cells
                })
            })
        });
        last_ps = current;
    }
    out.success = trial.stats().success;
    Ok(out)
}

/// One bin of the reliability diagram.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    /// Predicted ps in `[lower, upper)` (the last bin includes 1).
    pub lower: f64,
    /// Upper edge.
    pub upper: f64,
    /// Predictions in the bin.
    pub count: usize,
    /// Their mean predicted ps (`None` when empty).
    pub mean_predicted: Option<f64>,
    /// The fraction of them whose label is 1 (`None` when empty).
    pub observed: Option<f64>,
}

/// Calibration and stability of one planner's predictions over many trials.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationReport {
    /// Where the worlds came from.
    pub env: String,
    /// The planner whose predictions these are.
    pub planner: String,
    /// Seed range `[a, b)`.
    pub seeds: [u64; 2],
    /// Trials run, and how many reached the goal.
    pub trials: usize,
    /// Trials that reached the goal.
    pub successes: usize,
    /// Subgoal predictions scored.
    pub predictions: usize,
    /// Fraction of labels that are 1.
    pub positive_rate: f64,
    /// The reliability diagram.
    pub bins: Vec<Bin>,
    /// Expected calibration error: the count-weighted mean of |observed − predicted| over bins.
    pub ece: f64,
    /// Mean squared error of ps against the labels.
    pub brier: f64,
    /// Consecutive-step pairs of a subgoal with nothing revealed within
    /// [`QUIET_RADIUS_M`] of it.
    pub quiet_pairs: usize,
    /// Of those, the pairs whose ps changed by more than [`SWING`].
    pub swings: usize,
    /// `swings / quiet_pairs` (0 when there are none).
    pub swing_rate: f64,
    /// Platt scaling `[a, b]` that best fits these labels (`ps' = sigmoid(a · logit(ps) + b)`,
    /// least log loss): `--gnn-platt a,b` / `--local-platt a,b` apply it.
    pub platt: [f64; 2],
}

/// Platt scaling of `(ps, label)` pairs: the `[a, b]` minimising the log loss of
/// `sigmoid(a · logit(ps) + b)` (Newton's method, halving steps that do not lower the loss;
/// ps clamped to [1e-6, 1 − 1e-6]). `[1, 0]` without pairs.
pub fn fit_platt(pairs: &[(f32, f32)]) -> [f64; 2] {
    let data: Vec<(f64, f64)> = pairs
        .iter()
        .map(|&(p, y)| {
            let p = f64::from(p).clamp(1e-6, 1.0 - 1e-6);
            ((p / (1.0 - p)).ln(), f64::from(y))
        })
        .collect();
    let sigmoid = |t: f64| 1.0 / (1.0 + (-t).exp());
    let loss = |a: f64, b: f64| -> f64 {
        data.iter()
            .map(|&(z, y)| {
                let q = sigmoid(a * z + b).clamp(1e-12, 1.0 - 1e-12);
                -(y * q.ln() + (1.0 - y) * (1.0 - q).ln())
            })
            .sum()
    };
    let (mut a, mut b) = (1.0, 0.0);
    if data.is_empty() {
        return [a, b];
    }
    let mut current = loss(a, b);
    for _ in 0..100 {
        let (mut ga, mut gb, mut haa, mut hab, mut hbb) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(z, y) in &data {
            let q = sigmoid(a * z + b);
            let w = q * (1.0 - q);
            ga += (q - y) * z;
            gb += q - y;
            haa += w * z * z;
            hab += w * z;
            hbb += w;
        }
        let det = haa * hbb - hab * hab;
        if det.abs() < 1e-12 {
            break;
        }
        let (da, db) = ((hbb * ga - hab * gb) / det, (haa * gb - hab * ga) / det);
        let mut step = 1.0;
        let mut improved = false;
        while step > 1e-6 {
            let (na, nb) = (a - step * da, b - step * db);
            let l = loss(na, nb);
            if l < current {
                (a, b, current, improved) = (na, nb, l, true);
                break;
            }
            step *= 0.5;
        }
        if !improved || (step * da).abs().max((step * db).abs()) < 1e-9 {
            break;
        }
    }
    [a, b]
}

impl CalibrationReport {
    /// Summarises `trials` into `bins` equal-width bins (at least 1).
    pub fn new(
        env: &str,
        planner: &str,
        seeds: [u64; 2],
        trials: &[TrialPredictions],
        bins: usize,
    ) -> Self {
        let n_bins = bins.max(1);
        let (mut count, mut sum_p, mut sum_y) =
            (vec![0usize; n_bins], vec![0f64; n_bins], vec![0f64; n_bins]);
        let (mut total, mut positives, mut squared) = (0usize, 0f64, 0f64);
        for &(p, y) in trials.iter().flat_map(|t| &t.pairs) {
            let (p, y) = (f64::from(p), f64::from(y));
            let k = ((p * n_bins as f64) as usize).min(n_bins - 1);
            count[k] += 1;
            sum_p[k] += p;
            sum_y[k] += y;
            total += 1;
            positives += y;
            squared += (p - y) * (p - y);
        }
        let bins: Vec<Bin> = (0..n_bins)
            .map(|k| {
                let c = count[k] as f64;
                Bin {
                    lower: k as f64 / n_bins as f64,
                    upper: (k + 1) as f64 / n_bins as f64,
                    count: count[k],
                    mean_predicted: (count[k] > 0).then(|| sum_p[k] / c),
                    observed: (count[k] > 0).then(|| sum_y[k] / c),
                }
            })
            .collect();
        let ece = if total == 0 {
            0.0
        } else {
            bins.iter()
                .filter_map(|b| Some(b.count as f64 * (b.observed? - b.mean_predicted?).abs()))
                .sum::<f64>()
                / total as f64
        };
        let quiet_pairs = trials.iter().map(|t| t.quiet_pairs).sum();
        let swings = trials.iter().map(|t| t.swings).sum();
        let per = |x: f64, n: usize| if n == 0 { 0.0 } else { x / n as f64 };
        Self {
            env: env.to_string(),
            planner: planner.to_string(),
            seeds,
            trials: trials.len(),
            successes: trials.iter().filter(|t| t.success).count(),
            predictions: total,
            positive_rate: per(positives, total),
            bins,
            ece,
            brier: per(squared, total),
            quiet_pairs,
            swings,
            swing_rate: per(swings as f64, quiet_pairs),
            platt: fit_platt(
                &trials
                    .iter()
                    .flat_map(|t| t.pairs.clone())
                    .collect::<Vec<_>>(),
            ),
        }
    }

    /// The reliability diagram as an SVG picture: observed frequency against predicted ps per
    /// bin (bars), the diagonal of perfect calibration, and the counts.
    pub fn svg(&self) -> String {
        let (size, margin) = (320.0, 48.0);
        let x = |p: f64| margin + p * size;
        let y = |p: f64| margin + (1.0 - p) * size;
        let mut s = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
             font-family=\"sans-serif\" font-size=\"11\">\n\
             <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
             <text x=\"{margin}\" y=\"18\" font-size=\"13\">{} on {}: ECE {:.3}, Brier {:.3}, \
             {} predictions</text>\n",
            self.planner,
            self.env,
            self.ece,
            self.brier,
            self.predictions,
            w = size + 2.0 * margin,
            h = size + 2.0 * margin + 10.0,
        );
        for b in &self.bins {
            if let Some(observed) = b.observed {
                s += &format!(
                    "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" \
                     fill=\"#4c72b0\" stroke=\"white\"><title>{} predictions, mean ps {:.3}, \
                     observed {:.3}</title></rect>\n",
                    x(b.lower),
                    y(observed),
                    x(b.upper) - x(b.lower),
                    y(0.0) - y(observed),
                    b.count,
                    b.mean_predicted.unwrap_or(0.0),
                    observed
                );
                s += &format!(
                    "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-size=\"9\">{}</text>\n",
                    0.5 * (x(b.lower) + x(b.upper)),
                    y(observed) - 3.0,
                    b.count
                );
            }
        }
        s += &format!(
            "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#c44e52\" \
             stroke-dasharray=\"4 3\"/>\n\
             <rect x=\"{margin}\" y=\"{margin}\" width=\"{size}\" height=\"{size}\" fill=\"none\" \
             stroke=\"black\"/>\n",
            x(0.0),
            y(0.0),
            x(1.0),
            y(1.0)
        );
        for k in 0..=5 {
            let t = k as f64 / 5.0;
            s += &format!(
                "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{t:.1}</text>\n\
                 <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{t:.1}</text>\n",
                x(t),
                y(0.0) + 14.0,
                margin - 4.0,
                y(t) + 4.0
            );
        }
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">predicted ps</text>\n\
             <text x=\"14\" y=\"{:.1}\" transform=\"rotate(-90 14 {:.1})\" \
             text-anchor=\"middle\">fraction leading to the goal</text>\n</svg>\n",
            x(0.5),
            y(0.0) + 30.0,
            y(0.5),
            y(0.5)
        );
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(pairs: &[(f32, f32)]) -> TrialPredictions {
        TrialPredictions {
            success: true,
            pairs: pairs.to_vec(),
            quiet_pairs: 4,
            swings: 1,
        }
    }

    #[test]
    fn hand_computed_bins_ece_and_brier() {
        // Two bins. Bin [0, 0.5): ps 0.2, 0.4 with labels 0, 1 → mean 0.3, observed 0.5.
        // Bin [0.5, 1]: ps 0.9, 1.0, 0.6 with labels 1, 1, 0 → mean 0.8333, observed 0.6667.
        let t = trial(&[(0.2, 0.0), (0.4, 1.0), (0.9, 1.0), (1.0, 1.0), (0.6, 0.0)]);
        let r = CalibrationReport::new("test", "p", [0, 1], &[t], 2);
        assert_eq!(r.predictions, 5);
        assert_eq!((r.bins[0].count, r.bins[1].count), (2, 3));
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
        assert!(close(r.bins[0].mean_predicted.unwrap(), 0.3));
        assert!(close(r.bins[1].observed.unwrap(), 2.0 / 3.0));
        // ECE = (2·|0.5 − 0.3| + 3·|0.6667 − 0.8333|) / 5 = (0.4 + 0.5) / 5 = 0.18.
        assert!(close(r.ece, 0.18), "ece {}", r.ece);
        // Brier = (0.04 + 0.36 + 0.01 + 0 + 0.36) / 5 = 0.154.
        assert!(close(r.brier, 0.154), "brier {}", r.brier);
        assert!(close(r.positive_rate, 0.6));
        assert!(close(r.swing_rate, 0.25));
    }

    #[test]
    fn platt_scaling_recovers_the_scaling_that_made_the_labels() {
        // Soft labels made by sigmoid(2 · logit − 1): the least-log-loss fit is exactly (2, −1).
        let sigmoid = |t: f64| 1.0 / (1.0 + (-t).exp());
        let pairs: Vec<(f32, f32)> = (-40..=40)
            .map(|k| {
                let z = k as f64 / 8.0;
                (sigmoid(z) as f32, sigmoid(2.0 * z - 1.0) as f32)
            })
            .collect();
        let [a, b] = fit_platt(&pairs);
        assert!(
            (a - 2.0).abs() < 1e-3 && (b + 1.0).abs() < 1e-3,
            "fit ({a}, {b})"
        );
        // Already calibrated predictions keep the identity.
        let calibrated: Vec<(f32, f32)> = pairs.iter().map(|&(p, _)| (p, p)).collect();
        let [a, b] = fit_platt(&calibrated);
        assert!((a - 1.0).abs() < 1e-3 && b.abs() < 1e-3, "fit ({a}, {b})");
    }

    #[test]
    fn perfect_predictions_have_no_calibration_error() {
        let t = trial(&[(0.0, 0.0), (1.0, 1.0), (1.0, 1.0), (0.0, 0.0)]);
        let r = CalibrationReport::new("test", "oracle", [0, 1], &[t], 10);
        assert_eq!(r.ece, 0.0);
        assert_eq!(r.brier, 0.0);
        assert!(r.bins[1..9]
            .iter()
            .all(|b| b.count == 0 && b.observed.is_none()));
        assert!(r.svg().starts_with("<svg") && r.svg().contains("ECE 0.000"));
    }

    #[test]
    fn the_oracle_planner_predicts_its_own_labels() {
        // LSP-oracle's ps is the oracle's label, so along its own trials every prediction is
        // exact and nothing swings without a reason.
        let source = WorldSource::Generated(crate::env::EnvKind::JIntersection);
        let config = crate::env::EnvKind::JIntersection.sim_config();
        let t = trial_predictions(
            &source,
            3,
            PlannerKind::LspOracle,
            config,
            &Models::default(),
        )
        .unwrap();
        assert!(t.success && !t.pairs.is_empty());
        assert!(t.pairs.iter().all(|&(p, y)| p == y), "{:?}", t.pairs);
        let r = CalibrationReport::new("jintersection", "lsp-oracle", [3, 4], &[t], 10);
        assert_eq!((r.ece, r.brier), (0.0, 0.0));
    }
}
