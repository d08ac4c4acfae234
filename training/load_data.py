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
                    # Absent from data written before it (read as an empty tensor).
                    goal_sight=torch.tensor(s.get("goal_sight", []), dtype=torch.float32),
                    openness=torch.tensor(s.get("openness", []), dtype=torch.float32),
                    facing=torch.tensor(s.get("facing", []), dtype=torch.float32),
                    seed=s["seed"],
                    step=s["step"],
                )
            )
    return graphs


# The node features of the GNN input forms (src/graph/features.rs): the paper's 6, those and 3
# about the goal ("goal"), those 9 and the 2 of the straight line to the goal ("sight"), those
# 11 and the 3 of what lies around the node ("openness"), or those 14 and the 2 of where the
# unknown around it lies against the goal ("facing").
NODE_FEATURES = {"paper": 6, "goal": 9, "sight": 11, "openness": 14, "facing": 16}


def with_goal_features(g):
    """`g` with x extended by 3 features (as src/graph/features.rs computes them): the node's
    goal distance (local_x's last column, / 100 cells), its excess over the nearest subgoal's
    (over every node's when there is no subgoal) and the straight-line distance to the goal node
    (the last node) / 100 cells."""
    goal_distance = g.local_x[:, 6:7]
    pool = goal_distance[g.is_subgoal] if g.is_subgoal.any() else goal_distance
    straight = (g.pos - g.pos[-1]).norm(dim=1, keepdim=True) / 100.0
    g.x = torch.cat([g.x, goal_distance, goal_distance - pool.min(), straight], dim=1)
    return g


def with_data_columns(g, field, width):
    """`g` with the data's per-node `field` (`width` per node) appended to x; an error naming the
    sample when the data have none (written before the field)."""
    columns = getattr(g, field)
    if columns.shape != (g.num_nodes, width):
        raise ValueError(
            f"seed {g.seed} step {g.step}: no {field} per node in the data "
            "(written before it: run gen-data again)"
        )
    g.x = torch.cat([g.x, columns], dim=1)
    return g


def with_sight_features(g):
    """`g` with the goal features and then the data's goal_sight (2 per node) appended to x."""
    return with_data_columns(with_goal_features(g), "goal_sight", 2)


def with_openness_features(g):
    """`g` with the sight features and then the data's openness (3 per node) appended to x."""
    return with_data_columns(with_sight_features(g), "openness", 3)


def with_facing_features(g):
    """`g` with the openness features and then the data's facing (2 per node) appended to x."""
    return with_data_columns(with_openness_features(g), "facing", 2)


def with_node_features(graphs, form):
    """`graphs` with the node features of `form` (a key of NODE_FEATURES)."""
    extend = {
        "paper": lambda g: g,
        "goal": with_goal_features,
        "sight": with_sight_features,
        "openness": with_openness_features,
        "facing": with_facing_features,
    }[form]
    return [extend(g) for g in graphs]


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
