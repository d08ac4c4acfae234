"""Two planners or models on the same trials, paired: the mean per-trial cost difference with a
bootstrap 95 % interval, and how many trials each wins. Reads `lsp-gnn eval --json` files; file k
of A is paired with file k of B, which must hold the same environment and seeds.

python3 training/compare.py --a CAND-S1.json CAND-S2.json --b REF-S1.json REF-S2.json
python3 training/compare.py --a E.json --b E.json --planner-a lsp-gnn --planner-b optimistic
"""

import argparse
import json
import random


def trial_costs(run, planner):
    """The per-trial costs (cells) of `planner` in one parsed eval JSON; an error if any failed."""
    rows = run["planners"].get(planner)
    if rows is None:
        raise SystemExit(f"no planner {planner!r} in {run['env']} {run['seeds']}")
    if rows["successes"] != rows["trials"]:
        raise SystemExit(f"{planner} failed {rows['trials'] - rows['successes']} trials")
    return rows["costs_cells"]


def paired(runs_a, runs_b, planner_a, planner_b):
    """Costs of A and B trial by trial over pairs of runs of the same environment and seeds."""
    if len(runs_a) != len(runs_b):
        raise SystemExit(f"{len(runs_a)} files for A and {len(runs_b)} for B")
    a, b = [], []
    for run_a, run_b in zip(runs_a, runs_b, strict=True):
        if (run_a["env"], run_a["seeds"]) != (run_b["env"], run_b["seeds"]):
            raise SystemExit(f"not the same trials: {run_a['seeds']} and {run_b['seeds']}")
        a += trial_costs(run_a, planner_a)
        b += trial_costs(run_b, planner_b)
    return a, b


def summary(a, b, resamples=4000, seed=0):
    """Mean of A, mean of B, the mean of A - B with its bootstrap 95 % interval (percentiles of
    `resamples` means of trials drawn with replacement), and A's wins, ties and losses."""
    diff = [x - y for x, y in zip(a, b, strict=True)]
    n = len(diff)
    rng = random.Random(seed)
    means = sorted(sum(rng.choices(diff, k=n)) / n for _ in range(resamples))
    low, high = means[int(0.025 * resamples)], means[int(0.975 * resamples) - 1]
    return {
        "trials": n,
        "mean_a": sum(a) / n,
        "mean_b": sum(b) / n,
        "difference": sum(diff) / n,
        "interval": [low, high],
        "a_cheaper": sum(d < 0 for d in diff),
        "equal": sum(d == 0 for d in diff),
        "a_dearer": sum(d > 0 for d in diff),
    }


def load(paths):
    runs = []
    for path in paths:
        with open(path) as f:
            runs.append(json.load(f))
    return runs


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--a", nargs="+", required=True, help="eval --json files of A")
    p.add_argument("--b", nargs="+", required=True, help="eval --json files of B, in A's order")
    p.add_argument("--planner-a", default="lsp-gnn")
    p.add_argument("--planner-b", default="lsp-gnn")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    a = p.parse_args()
    s = summary(*paired(load(a.a), load(a.b), a.planner_a, a.planner_b))
    if a.json:
        print(json.dumps(s))
        return
    low, high = s["interval"]

    def pct(v):
        return 100 * v / s["mean_b"]

    print(
        f"{s['trials']} trials: A {s['mean_a']:.2f}, B {s['mean_b']:.2f} cells; A - B "
        f"{s['difference']:+.2f} ({pct(s['difference']):+.2f} %), 95 % interval "
        f"[{low:+.2f}, {high:+.2f}] ({pct(low):+.2f} to {pct(high):+.2f} %); A cheaper on "
        f"{s['a_cheaper']}, equal on {s['equal']}, dearer on {s['a_dearer']}"
    )


if __name__ == "__main__":
    main()
