"""Loads lsp-gnn training data (gzip JSON Lines written by `lsp-gnn gen-data`) into PyTorch
Geometric `Data` objects. Usage: python3 training/load_data.py FILE.jsonl.gz"""

import gzip
import json
import sys

import torch
from torch_geometric.data import Data

FORMAT_VERSION = 1


def load(path):
    """Every sample of `path` as a `Data` with x, local_x, edge_index, edge_attr, the subgoal
    mask, the labels ps/rs/re, the loss weights and node positions."""
    graphs = []
    with gzip.open(path, "rt") as lines:
        for number, line in enumerate(lines, 1):
            s = json.loads(line)
            if s["version"] != FORMAT_VERSION:
                raise ValueError(
                    f"{path}:{number}: format version {s['version']}, expected {FORMAT_VERSION}"
                )
            graphs.append(
                Data(
                    x=torch.tensor(s["x"], dtype=torch.float32),
                    local_x=torch.tensor(s["local_x"], dtype=torch.float32),
                    edge_index=torch.tensor(s["edge_index"], dtype=torch.long),
                    edge_attr=torch.tensor(s["edge_attr"], dtype=torch.float32).unsqueeze(1),
                    is_subgoal=torch.tensor(s["is_subgoal"], dtype=torch.bool),
                    ps=torch.tensor(s["ps"], dtype=torch.float32),
                    rs=torch.tensor(s["rs"], dtype=torch.float32),
                    re=torch.tensor(s["re"], dtype=torch.float32),
                    weight=torch.tensor(s["weight"], dtype=torch.float32),
                    pos=torch.tensor(s["pos"], dtype=torch.float32),
                    seed=s["seed"],
                    step=s["step"],
                )
            )
    return graphs


if __name__ == "__main__":
    graphs = load(sys.argv[1])
    sizes = sorted(g.num_nodes for g in graphs)
    subgoals = sum(int(g.is_subgoal.sum()) for g in graphs)
    positives = sum(int((g.ps[g.is_subgoal] > 0.5).sum()) for g in graphs)
    for g in graphs:
        g.validate(raise_on_error=True)
    print(
        f"{len(graphs)} graphs; nodes median {sizes[len(sizes) // 2]}, max {sizes[-1]}; "
        f"{subgoals} subgoal nodes, {positives} with ps = 1"
    )
