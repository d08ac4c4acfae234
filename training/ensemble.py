"""Writes an ensemble of LSP-GNN checkpoints as one model: the mean of the members' outputs
(ps logit, rs, re), exported in the edge-list form (members named members.0., members.1., ...,
which the Rust runtime runs one fused pass per member), its weights beside it as
{"members": [...]}.

python3 training/ensemble.py --members A/step-024000.pt B/step-021600.pt \
    --out models/hallway-gnn.onnx
"""

import argparse

import torch
from export import example_graph
from train import export, weights_path

from models import GnnEnsemble, load_gnn, saved_inputs


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--members", nargs="+", required=True, help="LspGnn weights (.pt), in order")
    p.add_argument("--out", required=True)
    a = p.parse_args()
    states = [torch.load(path) for path in a.members]
    model = GnnEnsemble([load_gnn(state) for state in states]).eval()
    torch.save({"members": states}, weights_path(a.out))
    inputs = {saved_inputs(state) for state in states}
    if len(inputs) != 1:
        raise SystemExit(f"members take different node feature counts: {sorted(inputs)}")
    export(model, "gnn", example_graph(inputs.pop()), a.out)
    print(f"{len(states)} members -> {a.out}")


if __name__ == "__main__":
    main()
