"""Re-exports saved weights (the `.pt` that train.py writes next to each model) to ONNX, without
training: for changes of the exported graph's form that keep its function.

python3 training/export.py --model gnn --weights models/hallway-gnn.pt --out models/hallway-gnn.onnx
"""

import argparse

import torch
from torch_geometric.data import Data
from train import export

from models import LspLocal, load_gnn, saved_inputs, saved_width


def example_graph(node_features=6):
    """A small graph with the data format's feature sizes (a ring of 5 nodes plus a chord), only
    to trace the model: the exported sizes stay symbolic, but for the node feature count."""
    src = [0, 1, 2, 3, 4, 0]
    dst = [1, 2, 3, 4, 0, 2]
    edge_index = torch.tensor([src + dst, dst + src], dtype=torch.long)
    return Data(
        x=torch.rand(5, node_features),
        local_x=torch.rand(5, 7),
        edge_index=edge_index,
        edge_attr=torch.rand(edge_index.shape[1], 1),
        num_nodes=5,
    )


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--model", choices=["gnn", "local"], required=True)
    p.add_argument("--weights", required=True)
    p.add_argument("--out", required=True)
    a = p.parse_args()
    weights = torch.load(a.weights)
    if a.model == "gnn":
        model = load_gnn(weights)
    else:
        model = LspLocal(width=saved_width(weights))
        model.load_state_dict(weights)
    export(model, a.model, example_graph(saved_inputs(weights) if a.model == "gnn" else 6), a.out)
    print(f"{a.weights} -> {a.out}")


if __name__ == "__main__":
    main()
