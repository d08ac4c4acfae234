"""Writes tests/fixtures/model_parity-ENV.json: a few graphs with the outputs PyTorch (PyG's
GATv2Conv) gives for the committed models of ENV (the GNN may be an ensemble), so Rust (native
and wasm) can be checked against them. python3 training/make_fixture.py ENV VAL.jsonl.gz"""

import json
import sys

import torch
from load_data import NODE_FEATURES, load, with_node_features

from models import LspLocal, load_gnn, saved_inputs, saved_width

env, val = sys.argv[1], sys.argv[2]
# Random maps use the university Local (src/estimate/models.rs).
local_env = {"random": "university"}.get(env, env)
gnn_weights, local_weights = (
    torch.load(f"models/{env}-gnn.pt"),
    torch.load(f"models/{local_env}-local.pt"),
)
gnn, local = load_gnn(gnn_weights), LspLocal(width=saved_width(local_weights))
local.load_state_dict(local_weights)
gnn.eval()
local.eval()
graphs = load(val)
first = gnn_weights["members"][0] if "members" in gnn_weights else gnn_weights
form = {n: name for name, n in NODE_FEATURES.items()}[saved_inputs(first)]
chosen = [graphs[i] for i in range(0, len(graphs), max(1, len(graphs) // 6))][:6]
out = []
with torch.no_grad():
    for g in chosen:
        x = with_node_features([g.clone()], form)[0].x
        out.append(
            {
                "x": x.tolist(),
                "local_x": g.local_x.tolist(),
                "edge_index": g.edge_index.tolist(),
                "edge_attr": g.edge_attr.reshape(-1).tolist(),
                "gnn_out": gnn(x, g.edge_index, g.edge_attr).tolist(),
                "local_out": local(g.local_x).tolist(),
            }
        )
with open(f"tests/fixtures/model_parity-{env}.json", "w") as f:
    json.dump({"model": env, "graphs": out}, f)
print(f"{len(out)} graphs, nodes {[len(g['x']) for g in out]}")
