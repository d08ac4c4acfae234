"""Chooses a training run's checkpoint by planning cost instead of validation loss: exports each
checkpoint that `train.py --checkpoints DIR` kept (of one run or several), runs `lsp-gnn eval`
with it on validation seeds (never the evaluation seeds or held-out floors), and writes
the one with the lowest average cost.

python3 training/select_by_cost.py --model gnn --checkpoints /tmp/ck-gnn --env university \
    --seeds 20000..20100 --last 8 --out models/university-gnn.onnx
"""

import argparse
import glob
import json
import os
import shutil
import subprocess

import torch
from export import example_graph
from train import export, weights_path

from models import LspLocal, load_gnn, saved_inputs, saved_width


def planning_cost(cli, kind, onnx, env, seeds, threads, floor=None):
    """Average cost (cells) of LSP with this model over the seeds; every trial must succeed."""
    planner, flag = ("lsp-gnn", "--gnn-model") if kind == "gnn" else ("lsp-local", "--local-model")
    where = ["--env", env] + (["--floor", floor] if floor else [])
    out = subprocess.run(
        [
            cli,
            "eval",
            *where,
            "--planners",
            planner,
            flag,
            onnx,
            "--seeds",
            seeds,
            "--json",
            "--threads",
            str(threads),
        ],
        capture_output=True,
        text=True,
    )
    if out.returncode not in (0, 1) or not out.stdout.strip():
        raise SystemExit(f"{onnx}: lsp-gnn eval failed: {out.stderr.strip()}")
    result = json.loads(out.stdout)["planners"][planner]
    if result["successes"] != result["trials"]:
        raise SystemExit(
            f"{onnx}: {result['trials'] - result['successes']} trials failed: {result['failures']}"
        )
    return result["avg_cost_cells"], result["avg_cost_m"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--model", choices=["gnn", "local"], required=True)
    p.add_argument(
        "--checkpoints",
        required=True,
        nargs="+",
        help="directories of train.py --checkpoints (e.g. one per training seed)",
    )
    p.add_argument("--env", default="university")
    p.add_argument(
        "--floor",
        help="`lsp-gnn eval --floor` (e.g. mit-validation): embedded floors to evaluate on",
    )
    p.add_argument("--seeds", required=True, help="validation seeds A..B of `lsp-gnn eval`")
    p.add_argument(
        "--last", type=int, default=0, help="only the last K checkpoints of each directory (0: all)"
    )
    p.add_argument("--cli", default="./target/release/lsp-gnn")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument(
        "--out",
        required=True,
        help="where the chosen model goes (ONNX; its weights beside it as .pt)",
    )
    a = p.parse_args()
    weights = []
    for directory in a.checkpoints:
        found = sorted(glob.glob(os.path.join(directory, "step-*.pt")))
        if not found:
            raise SystemExit(f"no step-*.pt in {directory}")
        weights += found[-a.last :] if a.last else found
    results = []
    for path in weights:
        onnx = path[:-3] + ".onnx"
        if not os.path.exists(onnx):
            state = torch.load(path)
            if a.model == "gnn":
                model, example = load_gnn(state), example_graph(saved_inputs(state))
            else:
                model, example = LspLocal(width=saved_width(state)), example_graph()
                model.load_state_dict(state)
            export(model, a.model, example, onnx)
        cells, metres = planning_cost(a.cli, a.model, onnx, a.env, a.seeds, a.threads, a.floor)
        results.append({"checkpoint": path, "avg_cost_cells": cells, "avg_cost_m": metres})
        print(json.dumps(results[-1]), flush=True)
    best = min(results, key=lambda r: r["avg_cost_cells"])
    shutil.copyfile(best["checkpoint"][:-3] + ".onnx", a.out)
    shutil.copyfile(best["checkpoint"], weights_path(a.out))
    print(
        json.dumps({"chosen": best, "env": a.env, "floor": a.floor, "seeds": a.seeds, "out": a.out})
    )


if __name__ == "__main__":
    main()
