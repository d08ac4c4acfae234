"""How much the members of an ensemble GNN disagree on each subgoal's ps, on data from
`lsp-gnn gen-data` — a measure of how unlike its training data an input is. Prints, per file, the
mean and upper quantiles of |ps_a - ps_b| over every subgoal and pair of members, and the share
of subgoals where two members' ps differ by more than 0.5.

python3 training/disagreement.py models/university-gnn.pt VAL.jsonl.gz OTHER.jsonl.gz ...
"""

import argparse
import itertools
import json

import torch
from load_data import load

from models import load_gnn


def disagreements(members, graphs):
    """|ps_a - ps_b| for every subgoal of every graph and every pair of members."""
    gaps = []
    with torch.no_grad():
        for g in graphs:
            ps = [
                torch.sigmoid(m(g.x, g.edge_index, g.edge_attr)[g.is_subgoal, 0]) for m in members
            ]
            for a, b in itertools.combinations(ps, 2):
                gaps.append((a - b).abs())
    return torch.cat(gaps) if gaps else torch.zeros(0)


def main():
    p = argparse.ArgumentParser()
    p.add_argument(
        "weights", help="an ensemble's weights ({'members': [...]}, as ensemble.py saves)"
    )
    p.add_argument("data", nargs="+", help="gen-data files (.jsonl.gz)")
    a = p.parse_args()
    ensemble = load_gnn(torch.load(a.weights))
    members = [m.eval() for m in getattr(ensemble, "members", [])]
    if len(members) < 2:
        raise SystemExit(f"{a.weights}: not an ensemble of two or more members")
    for path in a.data:
        gaps = disagreements(members, load(path))
        if gaps.numel() == 0:
            print(json.dumps({"data": path, "subgoals": 0}))
            continue
        q = torch.quantile(gaps, torch.tensor([0.5, 0.9, 0.99]))
        print(
            json.dumps(
                {
                    "data": path,
                    "subgoal_pairs": gaps.numel(),
                    "mean": round(gaps.mean().item(), 4),
                    "median": round(q[0].item(), 4),
                    "p90": round(q[1].item(), 4),
                    "p99": round(q[2].item(), 4),
                    "over_0.5": round((gaps > 0.5).float().mean().item(), 4),
                }
            )
        )


if __name__ == "__main__":
    main()
