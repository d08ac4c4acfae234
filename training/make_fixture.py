"""Writes tests/fixtures/model_parity.json: a few graphs with the outputs PyTorch (PyG's GATv2Conv)
gives for the committed J-Intersection models, so Rust (tract, native and wasm) can be checked
against them. python3 training/make_fixture.py VAL.jsonl.gz"""
import json
import sys

import torch

from load_data import load
from models import LspGnn, LspLocal

gnn, local = LspGnn(), LspLocal()
gnn.load_state_dict(torch.load("models/jintersection-gnn.pt"))
local.load_state_dict(torch.load("models/jintersection-local.pt"))
gnn.eval()
local.eval()
graphs = load(sys.argv[1])
chosen = [graphs[i] for i in range(0, len(graphs), max(1, len(graphs) // 6))][:6]
out = []
with torch.no_grad():
    for g in chosen:
        out.append({
            "x": g.x.tolist(),
            "local_x": g.local_x.tolist(),
            "edge_index": g.edge_index.tolist(),
            "edge_attr": g.edge_attr.reshape(-1).tolist(),
            "gnn_out": gnn(g.x, g.edge_index, g.edge_attr).tolist(),
            "local_out": local(g.local_x).tolist(),
        })
with open("tests/fixtures/model_parity.json", "w") as f:
    json.dump({"model": "jintersection", "graphs": out}, f)
print(f"{len(out)} graphs, nodes {[len(g['x']) for g in out]}")
