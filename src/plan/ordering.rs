//! The LSP expected cost of visiting subgoals in an order (paper Eq. 2) and the exact search for
//! the cheapest order (branch and bound).
//!
//! Unrolled, Eq. 2 for the order s1, s2, …, sn is
//!
//! ```text
//! Q = Σ_k  [Π_{j<k} (1 − ps_j)] · ( D_k + ps_k·rs_k + (1 − ps_k)·re_k )
//! ```
//! with `D_1 = D(robot, s1)` and `D_k = D(s_{k−1}, s_k)`: each term is paid only if every earlier
//! subgoal failed.

use crate::estimate::SubgoalProperties;

/// An ordering problem: distances (cells) and properties of `n` subgoals.
#[derive(Clone, Debug, PartialEq)]
pub struct OrderingProblem {
    /// `D(robot, s_i)`.
    pub robot_distance: Vec<f64>,
    /// `D(s_i, s_j)`, row-major `n × n`.
    pub between: Vec<f64>,
    /// `ps, rs, re` of each subgoal.
    pub properties: Vec<SubgoalProperties>,
}

impl OrderingProblem {
    /// Number of subgoals.
    pub fn len(&self) -> usize {
        self.robot_distance.len()
    }
    /// True without subgoals.
    pub fn is_empty(&self) -> bool {
        self.robot_distance.is_empty()
    }

    fn distance(&self, from: Option<usize>, to: usize) -> f64 {
        match from {
            None => self.robot_distance[to],
            Some(i) => self.between[i * self.len() + to],
        }
    }

    /// The cost of trying `to` next (after `from`, or from the robot), given it is reached.
    fn term(&self, from: Option<usize>, to: usize) -> f64 {
        let p = &self.properties[to];
        let (ps, rs, re) = (p.ps as f64, p.rs as f64, p.re as f64);
        self.distance(from, to) + ps * rs + (1.0 - ps) * re
    }
}

/// Eq. 2 for `order` (indices into the problem).
///
/// ```
/// use lsp_gnn::estimate::SubgoalProperties;
/// use lsp_gnn::plan::ordering::{expected_cost, OrderingProblem};
/// // Two subgoals 10 cells away from the robot and 20 from each other.
/// let problem = OrderingProblem {
///     robot_distance: vec![10.0, 10.0],
///     between: vec![0.0, 20.0, 20.0, 0.0],
///     properties: vec![
///         SubgoalProperties { ps: 0.5, rs: 30.0, re: 8.0 },
///         SubgoalProperties { ps: 1.0, rs: 50.0, re: 0.0 },
///     ],
/// };
/// // 10 + 0.5·30 + 0.5·(8 + 20 + 50) = 64
/// assert_eq!(expected_cost(&problem, &[0, 1]), 64.0);
/// // 10 + 50: the sure subgoal first ends the search.
/// assert_eq!(expected_cost(&problem, &[1, 0]), 60.0);
/// ```
pub fn expected_cost(problem: &OrderingProblem, order: &[usize]) -> f64 {
    let mut cost = 0.0;
    let mut reach = 1.0;
    let mut last = None;
    for &s in order {
        cost += reach * problem.term(last, s);
        reach *= 1.0 - problem.properties[s].ps as f64;
        last = Some(s);
    }
    cost
}

/// The cheapest order of all subgoals and its cost, by exact branch and bound. Orders are
/// extended cheapest next term first; a branch is cut when its cost so far plus the cheapest
/// possible next term (weighted by the chance of getting there) cannot beat the best order found;
/// once every remaining branch has zero probability the order is complete. Returns `(0, [])` for
/// an empty problem. Ties go to the order found first.
pub fn best_ordering(problem: &OrderingProblem) -> (f64, Vec<usize>) {
    let n = problem.len();
    if n == 0 {
        return (0.0, Vec::new());
    }
    let mut search = Search {
        problem,
        best_cost: f64::INFINITY,
        best: Vec::new(),
        prefix: Vec::with_capacity(n),
        used: vec![false; n],
        children: vec![Vec::with_capacity(n); n],
        least_term: least_terms(problem),
    };
    search.extend(None, 0.0, 1.0);
    (search.best_cost, search.best)
}

/// The cheapest order that starts with `first`, and its cost (`first` must be an index of the
/// problem).
pub fn best_ordering_from(problem: &OrderingProblem, first: usize) -> (f64, Vec<usize>) {
    best_ordering_from_within(problem, first, f64::INFINITY)
}

/// [`best_ordering_from`] when only an order costing at most `limit` is of use: the same order
/// and cost if it costs at most `limit`, else `(∞, [])` (the bound prunes the search).
pub fn best_ordering_from_within(
    problem: &OrderingProblem,
    first: usize,
    limit: f64,
) -> (f64, Vec<usize>) {
    let n = problem.len();
    let mut search = Search {
        problem,
        // Orders are kept when strictly cheaper than the best so far: one step above `limit`
        // keeps an order that costs exactly `limit`.
        best_cost: if limit < f64::INFINITY {
            limit.next_up()
        } else {
            f64::INFINITY
        },
        best: Vec::new(),
        prefix: vec![first],
        used: vec![false; n],
        children: vec![Vec::with_capacity(n); n],
        least_term: least_terms(problem),
    };
    search.used[first] = true;
    let reach = 1.0 - problem.properties[first].ps as f64;
    search.extend(Some(first), problem.term(None, first), reach);
    if search.best.is_empty() {
        return (f64::INFINITY, Vec::new());
    }
    (search.best_cost, search.best)
}

/// Each subgoal's term (distance + expected cost past it) from the nearest place an order can
/// come from: a lower bound on the term it adds wherever it comes in an order.
fn least_terms(problem: &OrderingProblem) -> Vec<f64> {
    let n = problem.len();
    (0..n)
        .map(|t| {
            let nearest = (0..n)
                .filter(|&u| u != t)
                .map(|u| problem.between[u * n + t])
                .fold(problem.robot_distance[t], f64::min);
            let p = &problem.properties[t];
            let (ps, rs, re) = (p.ps as f64, p.rs as f64, p.re as f64);
            nearest + ps * rs + (1.0 - ps) * re
        })
        .collect()
}

struct Search<'a> {
    problem: &'a OrderingProblem,
    best_cost: f64,
    best: Vec<usize>,
    prefix: Vec<usize>,
    used: Vec<bool>,
    /// The candidates of each depth (`prefix.len()`), kept so the search allocates nothing.
    children: Vec<Vec<(f64, usize)>>,
    /// For each subgoal, the least its term can be from anywhere (robot or another subgoal).
    least_term: Vec<f64>,
}

impl Search<'_> {
    fn extend(&mut self, last: Option<usize>, cost: f64, reach: f64) {
        let n = self.problem.len();
        if self.prefix.len() == n || reach <= 0.0 {
            if cost < self.best_cost {
                self.best_cost = cost;
                self.best = self.prefix.clone();
                // The rest of the order does not change the cost: append it for completeness.
                self.best.extend((0..n).filter(|&s| !self.used[s]));
            }
            return;
        }
        let depth = self.prefix.len();
        let mut children = std::mem::take(&mut self.children[depth]);
        children.clear();
        children.extend(
            (0..n)
                .filter(|&s| !self.used[s])
                .map(|s| (self.problem.term(last, s), s)),
        );
        children.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        // The two least `least_term`s among the candidates: after child s, some other candidate
        // comes next unless the order ends, and adds at least the least of theirs.
        let (mut least, mut second) = ((f64::INFINITY, usize::MAX), f64::INFINITY);
        for &(_, s) in &children {
            let t = self.least_term[s];
            if t < least.0 {
                (least, second) = ((t, s), least.0);
            } else if t < second {
                second = t;
            }
        }
        if cost + reach * children[0].0 < self.best_cost {
            for &(term, s) in &children {
                let next_cost = cost + reach * term;
                if next_cost >= self.best_cost {
                    break; // children are sorted: no later one is cheaper
                }
                let next_reach = reach * (1.0 - self.problem.properties[s].ps as f64);
                if next_reach > 0.0 && children.len() > 1 {
                    // Rounding is monotone, so this never exceeds any completion's cost.
                    let rest = if s == least.1 { second } else { least.0 };
                    if next_cost + next_reach * rest >= self.best_cost {
                        continue;
                    }
                }
                self.used[s] = true;
                self.prefix.push(s);
                self.extend(Some(s), next_cost, next_reach);
                self.prefix.pop();
                self.used[s] = false;
            }
        }
        self.children[depth] = children;
    }
}

/// The cheapest order by trying every permutation (for tests; `n!` work).
pub fn brute_force(problem: &OrderingProblem) -> (f64, Vec<usize>) {
    fn permute(
        problem: &OrderingProblem,
        order: &mut Vec<usize>,
        k: usize,
        best: &mut (f64, Vec<usize>),
    ) {
        if k == order.len() {
            let c = expected_cost(problem, order);
            if c < best.0 {
                *best = (c, order.clone());
            }
            return;
        }
        for i in k..order.len() {
            order.swap(k, i);
            permute(problem, order, k + 1, best);
            order.swap(k, i);
        }
    }
    let mut order: Vec<usize> = (0..problem.len()).collect();
    let mut best = (
        if order.is_empty() { 0.0 } else { f64::INFINITY },
        Vec::new(),
    );
    permute(problem, &mut order, 0, &mut best);
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subgoals_cut_off_from_each_other_give_no_finite_order() {
        // Both reachable from the robot, unreachable from each other: every order that visits
        // both costs infinity, so the search returns no order and the planner falls back to the
        // nearest subgoal (src/plan/lsp.rs).
        let props = vec![
            SubgoalProperties {
                ps: 0.5,
                rs: 10.0,
                re: 10.0
            };
            2
        ];
        let problem = OrderingProblem {
            robot_distance: vec![3.0, 5.0],
            between: vec![0.0, f64::INFINITY, f64::INFINITY, 0.0],
            properties: props,
        };
        assert!(best_ordering(&problem).1.is_empty());
        assert!(best_ordering_from(&problem, 1).1.is_empty());
    }
    use rand::{Rng, SeedableRng};

    fn random_problem(rng: &mut impl Rng, n: usize) -> OrderingProblem {
        // Subgoals at random points; distances Euclidean (a metric, as grid distances are).
        let points: Vec<(f64, f64)> = (0..n)
            .map(|_| (rng.random_range(0.0..100.0), rng.random_range(0.0..100.0)))
            .collect();
        let robot = (50.0, 50.0);
        let d = |a: (f64, f64), b: (f64, f64)| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
        OrderingProblem {
            robot_distance: points.iter().map(|&p| d(robot, p)).collect(),
            between: points
                .iter()
                .flat_map(|&a| points.iter().map(move |&b| d(a, b)))
                .collect(),
            properties: (0..n)
                .map(|_| SubgoalProperties {
                    ps: if rng.random_bool(0.2) {
                        rng.random_range(0..2) as f32
                    } else {
                        rng.random_range(0.0..1.0)
                    },
                    rs: rng.random_range(0.0..200.0),
                    re: rng.random_range(0.0..100.0),
                })
                .collect(),
        }
    }

    #[test]
    fn branch_and_bound_equals_brute_force_up_to_7_subgoals() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2024);
        for trial in 0..400 {
            let n = 1 + trial % 7;
            let problem = random_problem(&mut rng, n);
            let (bb_cost, bb_order) = best_ordering(&problem);
            let (bf_cost, _) = brute_force(&problem);
            assert!(
                (bb_cost - bf_cost).abs() <= 1e-9 * bf_cost.max(1.0),
                "n={n}: {bb_cost} vs {bf_cost}"
            );
            assert_eq!(bb_order.len(), n);
            assert!(
                (expected_cost(&problem, &bb_order) - bb_cost).abs() <= 1e-9 * bb_cost.max(1.0)
            );
        }
    }

    #[test]
    fn constrained_search_equals_brute_force_over_orders_with_that_start_and_honours_a_limit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for trial in 0..100 {
            let n = 1 + trial % 6;
            let problem = random_problem(&mut rng, n);
            let first = trial % n;
            let (cost, order) = best_ordering_from(&problem, first);
            assert_eq!(order[0], first);
            // A limit at or above the cost keeps the same order; one just below refuses it.
            for limit in [cost, cost * 1.5, f64::INFINITY] {
                let within = best_ordering_from_within(&problem, first, limit);
                assert_eq!(within, (cost, order.clone()), "limit {limit}");
            }
            let below = best_ordering_from_within(&problem, first, cost.next_down());
            assert_eq!(below, (f64::INFINITY, vec![]));
            // Brute force over the orders of the rest.
            let rest: Vec<usize> = (0..n).filter(|&s| s != first).collect();
            let sub = OrderingProblem {
                robot_distance: rest
                    .iter()
                    .map(|&s| problem.between[first * n + s])
                    .collect(),
                between: rest
                    .iter()
                    .flat_map(|&a| {
                        rest.iter()
                            .map(|&b| problem.between[a * n + b])
                            .collect::<Vec<_>>()
                    })
                    .collect(),
                properties: rest.iter().map(|&s| problem.properties[s]).collect(),
            };
            let (sub_cost, _) = brute_force(&sub);
            let p = problem.properties[first];
            let expected = problem.robot_distance[first]
                + p.ps as f64 * p.rs as f64
                + (1.0 - p.ps as f64) * (p.re as f64 + sub_cost);
            assert!(
                (cost - expected).abs() <= 1e-9 * expected.max(1.0),
                "{cost} vs {expected}"
            );
        }
    }

    #[test]
    fn empty_problem_has_no_order() {
        let p = OrderingProblem {
            robot_distance: vec![],
            between: vec![],
            properties: vec![],
        };
        assert_eq!(best_ordering(&p), (0.0, vec![]));
    }
}
