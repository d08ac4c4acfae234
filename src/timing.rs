//! Per-step timings of the planning stages, for `lsp-gnn bench` natively and in wasm.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use web_time::Instant;

/// A stage of one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Laser scan and partial-map update.
    Observe,
    /// Frontier update, grouping and subgoal tracking (with the robot's distance field).
    Frontiers,
    /// Skeleton graph of the partial map.
    Graph,
    /// The estimator: model inference, or the oracle's labels.
    Inference,
    /// Subgoal selection, subgoal-to-subgoal distances and the ordering search.
    Ordering,
    /// The path to follow (for Known and Optimistic: all their planning).
    Motion,
}

impl Stage {
    /// Every stage, in the order of a step.
    pub const ALL: [Stage; 6] = [
        Stage::Observe,
        Stage::Frontiers,
        Stage::Graph,
        Stage::Inference,
        Stage::Ordering,
        Stage::Motion,
    ];

    /// Name as reports spell it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Observe => "observe",
            Stage::Frontiers => "frontiers",
            Stage::Graph => "graph",
            Stage::Inference => "inference",
            Stage::Ordering => "ordering",
            Stage::Motion => "motion",
        }
    }
}

/// Milliseconds spent in each stage during one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes([f64; 6]);

impl StageTimes {
    /// Time of `stage`, ms.
    pub fn get(&self, stage: Stage) -> f64 {
        self.0[stage as usize]
    }

    /// Adds `ms` to `stage`.
    pub fn add(&mut self, stage: Stage, ms: f64) {
        self.0[stage as usize] += ms;
    }

    /// Adds every stage of `other`.
    pub fn merge(&mut self, other: &StageTimes) {
        for (a, b) in self.0.iter_mut().zip(other.0) {
            *a += b;
        }
    }

    /// Sum over stages, ms.
    pub fn total(&self) -> f64 {
        self.0.iter().sum()
    }
}

/// Measures consecutive laps.
#[derive(Clone, Copy, Debug)]
pub struct Stopwatch(Instant);

impl Stopwatch {
    /// Starts now.
    pub fn start() -> Self {
        Self(Instant::now())
    }

    /// Milliseconds since the start or the last lap; starts the next lap.
    pub fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let ms = now.duration_since(self.0).as_secs_f64() * 1e3;
        self.0 = now;
        ms
    }

    /// Adds the lap to `stage` of `times`.
    pub fn lap_into(&mut self, times: &mut StageTimes, stage: Stage) {
        let ms = self.lap();
        times.add(stage, ms);
    }
}

/// Median, 90th percentile and maximum of one stage's per-step times.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Median, ms.
    pub median_ms: f64,
    /// 90th percentile (nearest rank), ms.
    pub p90_ms: f64,
    /// Maximum, ms.
    pub max_ms: f64,
}

impl Spread {
    /// The spread of `values` (zeros for none).
    pub fn of(values: &[f64]) -> Spread {
        if values.is_empty() {
            return Spread {
                median_ms: 0.0,
                p90_ms: 0.0,
                max_ms: 0.0,
            };
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let rank = |q: f64| v[((q * v.len() as f64).ceil() as usize).clamp(1, v.len()) - 1];
        let median = if v.len() % 2 == 1 {
            v[v.len() / 2]
        } else {
            0.5 * (v[v.len() / 2 - 1] + v[v.len() / 2])
        };
        Spread {
            median_ms: median,
            p90_ms: rank(0.9),
            max_ms: v[v.len() - 1],
        }
    }
}

/// The `bench --json` object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchReport {
    /// Environment name.
    pub env: String,
    /// Planner name.
    pub planner: String,
    /// Steps measured (over all trials).
    pub steps: usize,
    /// Per stage and `total`.
    pub stages: BTreeMap<String, Spread>,
    /// Whole trials per second, one thread.
    pub trials_per_s: f64,
    /// Grid cells (width × height) of the trials' worlds, averaged over the trials.
    #[serde(default)]
    pub grid_cells: f64,
}

impl BenchReport {
    /// Summarises the per-step times of `trials` trials that took `seconds` in all.
    pub fn new(
        env: &str,
        planner: &str,
        per_step: &[StageTimes],
        trials: usize,
        seconds: f64,
        grid_cells: f64,
    ) -> BenchReport {
        let mut stages = BTreeMap::new();
        for stage in Stage::ALL {
            let values: Vec<f64> = per_step.iter().map(|t| t.get(stage)).collect();
            stages.insert(stage.name().to_string(), Spread::of(&values));
        }
        let totals: Vec<f64> = per_step.iter().map(StageTimes::total).collect();
        stages.insert("total".to_string(), Spread::of(&totals));
        BenchReport {
            env: env.to_string(),
            planner: planner.to_string(),
            steps: per_step.len(),
            stages,
            trials_per_s: if seconds > 0.0 {
                trials as f64 / seconds
            } else {
                0.0
            },
            grid_cells,
        }
    }
}

/// Per-step total median (filled) and p90 (open) against grid cells, one point pair per report
/// (`bench --per-floor --svg`); each point's tooltip names its floor.
pub fn scaling_svg(reports: &[BenchReport]) -> String {
    let (w, h, left, bottom, top, right) = (640.0, 400.0, 60.0, 50.0, 20.0, 20.0);
    let max_cells = reports.iter().map(|r| r.grid_cells).fold(1.0, f64::max);
    let max_ms = reports
        .iter()
        .map(|r| r.stages["total"].p90_ms)
        .fold(1e-3, f64::max);
    let x = |cells: f64| left + cells / max_cells * (w - left - right);
    let y = |ms: f64| h - bottom - ms / max_ms * (h - bottom - top);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"{w}\" height=\"{h}\" \
         fill=\"white\"/>\n<path d=\"M{left} {top} V{} H{}\" stroke=\"black\" fill=\"none\"/>\n",
        h - bottom,
        w - right
    );
    for k in 0..=4 {
        let f = k as f64 / 4.0;
        out += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{:.0}k</text>\n\
             <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{:.1}</text>\n",
            x(f * max_cells),
            h - bottom + 16.0,
            f * max_cells / 1000.0,
            left - 6.0,
            y(f * max_ms) + 4.0,
            f * max_ms
        );
    }
    for r in reports {
        let (cx, total) = (x(r.grid_cells), &r.stages["total"]);
        out += &format!(
            "<g><title>{}: {:.0} cells, median {:.2} ms, p90 {:.2} ms</title>\
             <circle cx=\"{cx:.1}\" cy=\"{:.1}\" r=\"3.5\" fill=\"#1f77b4\"/>\
             <circle cx=\"{cx:.1}\" cy=\"{:.1}\" r=\"3.5\" fill=\"none\" stroke=\"#d62728\"/></g>\n",
            r.env,
            r.grid_cells,
            total.median_ms,
            total.p90_ms,
            y(total.median_ms),
            y(total.p90_ms)
        );
    }
    out += &format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">grid cells (width × height)</text>\n\
         <text transform=\"translate(16 {:.1}) rotate(-90)\" text-anchor=\"middle\">ms per step \
         (● median, ○ p90)</text>\n</svg>\n",
        (left + w - right) / 2.0,
        h - 12.0,
        (top + h - bottom) / 2.0
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_by_hand() {
        let s = Spread::of(&[5.0, 1.0, 4.0, 2.0, 3.0, 10.0, 6.0, 7.0, 8.0, 9.0]);
        // Sorted 1..=10: median (5 + 6) / 2, p90 = 9th value (nearest rank), max 10.
        assert_eq!(
            s,
            Spread {
                median_ms: 5.5,
                p90_ms: 9.0,
                max_ms: 10.0
            }
        );
        assert_eq!(
            Spread::of(&[3.0]),
            Spread {
                median_ms: 3.0,
                p90_ms: 3.0,
                max_ms: 3.0
            }
        );
    }

    #[test]
    fn report_has_every_stage_and_the_total() {
        let mut a = StageTimes::default();
        a.add(Stage::Observe, 1.0);
        a.add(Stage::Ordering, 2.0);
        let mut b = a;
        b.merge(&a);
        assert_eq!(b.total(), 6.0);
        let r = BenchReport::new("e", "p", &[a, b], 2, 4.0, 100.0);
        assert_eq!(r.steps, 2);
        assert_eq!(r.stages.len(), Stage::ALL.len() + 1);
        assert_eq!(r.stages["total"].max_ms, 6.0);
        assert_eq!(r.stages["observe"].median_ms, 1.5);
        assert_eq!(r.trials_per_s, 0.5);
    }

    #[test]
    fn the_scaling_plot_places_the_largest_floor_at_the_right_edge() {
        let mut a = StageTimes::default();
        a.add(Stage::Graph, 2.0);
        let small = BenchReport::new("SMALL", "p", &[a], 1, 1.0, 1000.0);
        let large = BenchReport::new("LARGE", "p", &[a, a], 1, 1.0, 4000.0);
        let svg = scaling_svg(&[small, large]);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        // Plot area x from 60 to 620: 1000 of 4000 cells at 200, 4000 at 620; both medians 2 ms
        // are the top of the y axis (the largest p90), y = 20.
        assert!(svg.contains("<title>SMALL: 1000 cells, median 2.00 ms"));
        assert!(svg.contains("cx=\"200.0\" cy=\"20.0\""));
        assert!(svg.contains("cx=\"620.0\" cy=\"20.0\""));
    }
}
